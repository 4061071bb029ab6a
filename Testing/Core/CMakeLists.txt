# Every test_*.c here is one test program and one ctest. They share the independent
# reference code in reference.c (slow, all-GMP; it never calls the code under test's
# predicates) and may read ../shared/data when it exists (FRAGMESH_SHARED_DATA).
get_filename_component(FRAGMESH_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
find_package(Threads REQUIRED)
file(GLOB FRAGMESH_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
file(GLOB FRAGMESH_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support_*.c)
add_library(fragmesh_test_support STATIC reference.c ${FRAGMESH_TEST_SUPPORT})
target_include_directories(fragmesh_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/Mesher/src)
target_link_libraries(fragmesh_test_support PUBLIC fragmesh_core)
target_compile_options(fragmesh_test_support PRIVATE -Wall -Wextra)
foreach(src IN LISTS FRAGMESH_CORE_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE fragmesh_test_support Threads::Threads)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_compile_definitions(${name} PRIVATE
    FRAGMESH_SHARED_DATA="${FRAGMESH_SHARED_DATA}"
    FRAGMESH_DATA_DIR="${PROJECT_SOURCE_DIR}/Data"
    FRAGMESH_FUZZ_DIR="${PROJECT_SOURCE_DIR}/Testing/Fuzz")
  # the fuzz regression test includes the replay program of Testing/Fuzz
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Fuzz)
  add_test(NAME core.${name} COMMAND ${name})
  # A test that finds ../shared/data absent prints why and exits 77: reported as skipped.
  set_tests_properties(core.${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS core)
endforeach()

# fragmesh-delaunay as a black box: well-formed and malformed .node files, exit codes, output.
add_test(NAME core.driver_check
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/driver_check.sh $<TARGET_FILE:fragmesh-delaunay>)
set_tests_properties(core.driver_check PROPERTIES TIMEOUT 120 LABELS core)

# The constrained-mesh properties again with each auxiliary lattice inserted.
foreach(kind 1 2 3)
  add_test(NAME core.test_recovery_shared_data.lattice${kind}
    COMMAND test_recovery_shared_data --lattice ${kind} elephant fandisk polyhedral_complex
            layers_fault baffles t16)
  set_tests_properties(core.test_recovery_shared_data.lattice${kind} PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS core)
endforeach()
