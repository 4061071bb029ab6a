# The fragmesh core: C11, GMP and libm only.
find_path(GMP_INCLUDE_DIR gmp.h REQUIRED)
find_library(GMP_LIBRARY gmp REQUIRED)

# One stage or operator per file, in the order of the pipeline (shared/DESIGN.md).
set(FRAGMESH_CORE_SOURCES
  src/api.c
  src/parallel.c
  src/kernel/predicates.c
  src/kernel/exact.c
  src/kernel/mesh.c
  src/kernel/topology.c
  src/kernel/radix.c
  src/kernel/hilbert.c
  src/kernel/intersect.c
  src/kernel/delaunay.c
  src/kernel/delaunay_api.c
  src/model/model.c
  src/model/prepare.c
  src/model/validate.c
  src/model/validate_intersect.c
  src/model/validate_regions.c
  src/model/octree.c
  src/model/lattice.c
  src/model/lattice_uniform.c
  src/model/lattice_octree.c
  src/model/lattice_adaptive.c
  src/model/lattice_guard.c
  src/model/lattice_inside.c
  src/model/sizefield.c
  src/recover/constraints.c
  src/recover/sizing.c
  src/recover/edges.c
  src/recover/edge_flips.c
  src/recover/cover.c
  src/recover/faces.c
  src/recover/retri_cavity.c
  src/recover/retri_subfaces.c
  src/recover/retri.c
  src/recover/recover.c
  src/recover/classify.c
  src/improve/quality.c
  src/improve/smooth.c
  src/improve/flip.c
  src/improve/peel.c
  src/improve/polish.c
  src/improve/split.c
  src/improve/split_simplex.c
  src/improve/insert.c
  src/improve/schedule.c
  src/improve/working_mesh.c
  src/improve/working_mesh_build.c
  src/improve/stats.c
  src/improve/forced.c
  src/pipeline.c
  src/parts/frozen.c
  src/parts/interfaces.c
  src/parts/part.c
  src/parts/balance.c
  src/result/locate.c
  src/result/seeds.c
)

add_library(fragmesh_core STATIC ${FRAGMESH_CORE_SOURCES})
target_include_directories(fragmesh_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${GMP_INCLUDE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(fragmesh_core PUBLIC ${GMP_LIBRARY} m Threads::Threads)
set_target_properties(fragmesh_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(fragmesh_core PRIVATE -Wall -Wextra -Wpedantic -Wshadow
  $<$<CONFIG:Release>:-O2>)
# The predicates' error bounds assume IEEE double arithmetic without contraction or
# extended precision: no FMA contraction, no fast-math.
# PUBLIC: the filters are inline in predicates.h, so every consumer compiles them too.
target_compile_options(fragmesh_core PUBLIC -ffp-contract=off -fno-fast-math)

add_executable(fragmesh-delaunay tools/fragmesh_delaunay.c)
target_link_libraries(fragmesh-delaunay PRIVATE fragmesh_core)
target_compile_options(fragmesh-delaunay PRIVATE -Wall -Wextra -Wpedantic)
