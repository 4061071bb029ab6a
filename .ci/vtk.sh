#!/bin/bash
# Builds and tests fragmesh against Debian 12's VTK 9.1 (the VTK flavour: the core, the
# fragmesh::fragmeshFilter module, the Python package `fragmesh`, the fragmesh CLI).
#   .ci/vtk.sh BUILD_DIR
# Installs what is missing (this swaps python3-paraview out if it is there: the two VTKs
# conflict, see shared/TOOLCHAIN.md), configures, builds and runs every test.
set -euo pipefail
build=${1:?usage: .ci/vtk.sh BUILD_DIR}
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

cmake -S "$source_dir" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DFRAGMESH_WITH_VTK=ON -DFRAGMESH_WITH_PARAVIEW=OFF -DPython3_EXECUTABLE=/usr/bin/python3
cmake --build "$build" -j"$(nproc)"
cd "$build"
ctest --output-on-failure
