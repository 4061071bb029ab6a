#!/bin/bash
# Builds the libFuzzer harnesses with clang (-fsanitize=fuzzer,address,undefined) into
# BUILD_DIR (default $FRAGMESH_FUZZ_BUILD, else build-tests/fuzz beside the sources).
# Not part of the CMake build: it compiles the core's sources and the reader classes itself.
#   fuzz_c_api         fm_model_* + fm_mesh_build on models decoded from the bytes
#   fuzz_off_reader    vtkOFFFragmentReader
#   fuzz_tetgen_reader vtkTetGenPolyReader (.poly / .smesh, with or without a .node file)
#   fuzz_gmsh_reader   vtkGmshSurfaceReader
#   replay_c_api, replay_c_api_asan   C API inputs replayed without libFuzzer (replay_c_api.c)
# VTK 9.1 headers: /usr/include/vtk-9.1 (libvtk9-dev). When libvtk9-dev is not installed
# (installing it removes python3-paraview, the "ParaView state" of the machine), the
# headers are unpacked from its .deb (apt-get download) into BUILD_DIR/vtk9-dev, and the
# installed libvtk9.1 runtime libraries are linked by their full names.
# Usage: build_fuzz.sh [BUILD_DIR] [--c-only]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
out=${1:-${FRAGMESH_FUZZ_BUILD:-$src/build-tests/fuzz}}
c_only=0
[ "${2:-}" = "--c-only" ] && c_only=1
mkdir -p "$out/obj"
export DEBIAN_FRONTEND=noninteractive

# shellcheck source=need.sh
source "$src/Testing/need.sh"
need clang libgmp-dev

san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
common="-g -O1 -fno-omit-frame-pointer -ffp-contract=off -fno-fast-math"

# The core, instrumented (objects rebuilt only when a source is newer).
core_objs=()
while IFS= read -r f; do
  rel=${f#$src/Mesher/src/}
  o="$out/obj/core_${rel//\//_}.o"
  if [ ! -f "$o" ] || [ "$f" -nt "$o" ] || [ -n "$(find "$src/Mesher" -name '*.h' -newer "$o" -print -quit)" ]; then
    clang -std=c11 $common $san -I"$src/Mesher/include" -I"$src/Mesher/src" -c "$f" -o "$o"
  fi
  core_objs+=("$o")
done < <(find "$src/Mesher/src" -name '*.c' | sort)

# The C API harness also runs the core tests' independent mesh checker (its support files).
clang -std=c11 $common -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$src/Mesher/include" -I"$here" -I"$src/Testing/Core" "$here/fuzz_c_api.c" \
  "$src/Testing/Core/support_mesh_check.c" "$src/Testing/Core/reference.c" "${core_objs[@]}" \
  -lgmp -lm -o "$out/fuzz_c_api"
echo "build_fuzz: $out/fuzz_c_api"
# The replayer of C API inputs: with the sanitizers (the same core objects) and plain -O2
# (a hang under -O2 shows as a hang, not as the memory error ASan stops at first).
clang -std=c11 $common -fsanitize=address,undefined -fno-sanitize-recover=undefined \
  -DFRAGMESH_FUZZ_DIR="\"$here\"" -I"$src/Mesher/include" -I"$here" "$here/replay_c_api.c" \
  "${core_objs[@]}" -lgmp -lm -o "$out/replay_c_api_asan"
cc -std=c11 -O2 -ffp-contract=off -fno-fast-math -DFRAGMESH_FUZZ_DIR="\"$here\"" \
  -I"$src/Mesher/include" -I"$src/Mesher/src" -I"$here" "$here/replay_c_api.c" \
  $(find "$src/Mesher/src" -name '*.c' | sort) -lgmp -lm -o "$out/replay_c_api"
echo "build_fuzz: $out/replay_c_api $out/replay_c_api_asan"
[ $c_only = 1 ] && exit 0

# VTK 9.1
vtkinc=/usr/include/vtk-9.1
if [ ! -f "$vtkinc/vtkPolyDataAlgorithm.h" ]; then
  vtkinc="$out/vtk9-dev/root/usr/include/vtk-9.1"
  if [ ! -f "$vtkinc/vtkPolyDataAlgorithm.h" ]; then
    ver=$(dpkg-query -W -f='${Version}' libvtk9.1 2>/dev/null || true)
    if [ -z "$ver" ]; then need libvtk9.1; ver=$(dpkg-query -W -f='${Version}' libvtk9.1); fi
    mkdir -p "$out/vtk9-dev"
    (cd "$out/vtk9-dev" && rm -f libvtk9-dev_*.deb && apt-get download "libvtk9-dev=$ver" &&
      dpkg-deb -x libvtk9-dev_*.deb root)
  fi
fi
libdir=/usr/lib/x86_64-linux-gnu
vtklibs=()
for m in CommonExecutionModel CommonDataModel CommonMisc CommonSystem CommonTransforms CommonMath CommonCore sys; do
  lib=$(ls "$libdir"/libvtk$m-9.1.so "$libdir"/libvtk$m-9.1.so.1 2>/dev/null | head -1 || true)
  [ -n "$lib" ] || { echo "build_fuzz: libvtk$m-9.1 not found in $libdir" >&2; exit 1; }
  vtklibs+=("$lib")
done
# The readers include the module's generated export header; outside a VTK module build
# there is nothing to export.
mkdir -p "$out/include"
printf '#pragma once\n#define FRAGMESHFILTER_EXPORT\n' > "$out/include/fragmeshFilterModule.h"
cxxflags="-std=c++17 $common -I$out/include -I$src/Filter/Readers -I$src/Filter -I$vtkinc -I$here"
for cls in vtkOFFFragmentReader vtkTetGenPolyReader vtkGmshSurfaceReader; do
  o="$out/obj/$cls.o"
  f="$src/Filter/Readers/$cls.cxx"
  if [ ! -f "$o" ] || [ "$f" -nt "$o" ] || [ "$src/Filter/Readers/fragmeshReaderSupport.h" -nt "$o" ] ||
     [ "$src/Filter/Readers/$cls.h" -nt "$o" ]; then
    clang++ $cxxflags $san -c "$f" -o "$o"
  fi
done
for h in off:vtkOFFFragmentReader tetgen:vtkTetGenPolyReader gmsh:vtkGmshSurfaceReader; do
  name=${h%%:*}; cls=${h#*:}
  clang++ $cxxflags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    "$here/fuzz_${name}_reader.cxx" "$out/obj/$cls.o" "${vtklibs[@]}" \
    -Wl,-rpath,"$libdir" -o "$out/fuzz_${name}_reader"
  echo "build_fuzz: $out/fuzz_${name}_reader"
done
