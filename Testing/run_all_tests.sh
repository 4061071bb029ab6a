#!/bin/bash
# Runs every test of fragmesh on a Debian 12 machine, installing what is missing:
#   1. the C core and its tests (Release), with the fragmesh-delaunay driver check;
#   2. the C tests again under AddressSanitizer + UndefinedBehaviorSanitizer;
#   3. valgrind memcheck on the whole pipeline (adaptive lattice + improvement) of bundled
#      models: no invalid access, no definite or indirect leak (Testing/valgrind_pipeline.sh);
#   4. the VTK 9.1 flavour: the VTK module, Python package, CLI and their tests (.ci/vtk.sh);
#   5. the C++ tests of the VTK flavour (filter, readers) and the CLI test again, built with
#      ASan+UBSan (.ci/vtk.sh DIR sanitize);
#   6. the ParaView 5.11 flavour: the plugin and its pvbatch tests (.ci/paraview.sh).
# python3-vtk9 and python3-paraview conflict in Debian, so step 6 swaps the packages.
# Build folders: build-tests/{core,asan,valgrind,vtk,vtk-asan,paraview} beside the sources
# (or $FRAGMESH_BUILD_ROOT).
# Usage: Testing/run_all_tests.sh [core|asan|valgrind|vtk|vtk-asan|paraview ...]
#        (default: all six, in order)
# Fuzzing is not a step (it runs for a chosen time): Testing/Fuzz/run_fuzz.sh [SECONDS].
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
root=${FRAGMESH_BUILD_ROOT:-$src/build-tests}
steps=("$@")
[ ${#steps[@]} -gt 0 ] || steps=(core asan valgrind vtk vtk-asan paraview)
export DEBIAN_FRONTEND=noninteractive

# shellcheck source=need.sh
source "$src/Testing/need.sh"

jobs=$(nproc)
for step in "${steps[@]}"; do
  echo "=== fragmesh tests: $step ==="
  case "$step" in
    core)
      need build-essential cmake libgmp-dev
      cmake -S "$src" -B "$root/core" -DCMAKE_BUILD_TYPE=Release
      cmake --build "$root/core" -j"$jobs"
      (cd "$root/core" && ctest --output-on-failure -j"$jobs")
      ;;
    asan)
      need build-essential cmake libgmp-dev
      cmake -S "$src" -B "$root/asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFRAGMESH_SANITIZE=ON
      cmake --build "$root/asan" -j"$jobs"
      (cd "$root/asan" && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j"$jobs" -L core)
      ;;
    valgrind)
      need build-essential libgmp-dev valgrind
      bash "$src/Testing/valgrind_pipeline.sh" "$root/valgrind"
      ;;
    vtk) bash "$src/.ci/vtk.sh" "$root/vtk" ;;
    vtk-asan) bash "$src/.ci/vtk.sh" "$root/vtk-asan" sanitize ;;
    paraview) bash "$src/.ci/paraview.sh" "$root/paraview" ;;
    *) echo "unknown step: $step" >&2; exit 2 ;;
  esac
done
echo "=== fragmesh tests: all steps passed (${steps[*]}) ==="
