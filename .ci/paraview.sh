#!/bin/bash
# Builds and tests fragmesh against Debian 12's ParaView 5.11 (its own VTK 9.2): the module,
# the ParaView plugin, the Python package `fragmesh` for python3-paraview, the CLI.
#   .ci/paraview.sh BUILD_DIR
# Installs what is missing; python3-paraview replaces python3-vtk9 and libvtk9-dev (they
# conflict, see shared/TOOLCHAIN.md), so run .ci/vtk.sh first when testing both flavours.
set -euo pipefail
build=${1:?usage: .ci/paraview.sh BUILD_DIR}
source_dir=$(cd "$(dirname "$0")/.." && pwd)
export DEBIAN_FRONTEND=noninteractive

packages=(build-essential cmake libgmp-dev paraview paraview-dev python3-paraview libopenmpi-dev
  python3-numpy gmsh)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg -s "$p" 2>/dev/null | grep -q '^Status: install ok installed'; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "paraview.sh: installing ${missing[*]}"
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake -S "$source_dir" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DFRAGMESH_WITH_PARAVIEW=ON -DFRAGMESH_WITH_VTK=OFF -DPython3_EXECUTABLE=/usr/bin/python3
cmake --build "$build" -j"$(nproc)"
cd "$build"
ctest --output-on-failure
