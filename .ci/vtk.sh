#!/bin/bash
# Builds and tests fragmesh against Debian 12's VTK 9.1 (the VTK flavour: the core, the
# fragmesh::fragmeshFilter module, the Python package `fragmesh`, the fragmesh CLI).
#   .ci/vtk.sh BUILD_DIR [sanitize]
# Installs what is missing (this swaps python3-paraview out if it is there: the two VTKs
# conflict, see shared/TOOLCHAIN.md), configures, builds and runs every test.
# With "sanitize": the same build under AddressSanitizer + UndefinedBehaviorSanitizer (leak
# detection on), running the C++ tests of the filter and the readers and the CLI test (the
# CLI is a sanitized executable driven by Python); the Python package is not built, since an
# uninstrumented python3 cannot load instrumented modules.
set -euo pipefail
build=${1:?usage: .ci/vtk.sh BUILD_DIR [sanitize]}
mode=${2:-}
case "$mode" in
  "") ;;
  sanitize) ;;
  *) echo "vtk.sh: unknown mode '$mode' (expected: sanitize)" >&2; exit 2 ;;
esac
source_dir=$(cd "$(dirname "$0")/.." && pwd)
export DEBIAN_FRONTEND=noninteractive

packages=(build-essential cmake libgmp-dev libvtk9-dev python3-vtk9 python3-numpy gmsh)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg -s "$p" 2>/dev/null | grep -q '^Status: install ok installed'; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "vtk.sh: installing ${missing[*]}"
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

if [ "$mode" = sanitize ]; then
  cmake -S "$source_dir" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFRAGMESH_SANITIZE=ON \
    -DFRAGMESH_PYTHON=OFF -DFRAGMESH_WITH_VTK=ON -DFRAGMESH_WITH_PARAVIEW=OFF \
    -DPython3_EXECUTABLE=/usr/bin/python3
  cmake --build "$build" -j"$(nproc)"
  cd "$build"
  ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -L 'vtk|readers|cli'
else
  cmake -S "$source_dir" -B "$build" -DCMAKE_BUILD_TYPE=Release \
    -DFRAGMESH_WITH_VTK=ON -DFRAGMESH_WITH_PARAVIEW=OFF -DPython3_EXECUTABLE=/usr/bin/python3
  cmake --build "$build" -j"$(nproc)"
  cd "$build"
  ctest --output-on-failure
fi
