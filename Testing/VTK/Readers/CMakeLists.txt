# C++ tests of the reader classes of Filter/Readers/ (ctest label "readers").
# Needs: the target fragmeshFilter (the module that holds the readers; fragmesh::fragmeshFilter
# is accepted too) and VTK::IOXML, which the shared-data test uses to read the reference .vtp.
# Each test writes its malformed variants into its own scratch folder in the build tree.
if(TARGET fragmeshFilter)
  set(_fragmesh_readers_lib fragmeshFilter)
elseif(TARGET fragmesh::fragmeshFilter)
  set(_fragmesh_readers_lib fragmesh::fragmeshFilter)
else()
  message(FATAL_ERROR "Testing/VTK/Readers needs the target fragmeshFilter")
endif()
get_filename_component(_fragmesh_shared_data "${CMAKE_CURRENT_SOURCE_DIR}/../../../../shared/data" ABSOLUTE)

set(_fragmesh_reader_tests
  TestOFFFragmentReader
  TestTetGenPolyReader
  TestGmshSurfaceReader
  TestOFFFragmentReaderSharedData
)
foreach(name IN LISTS _fragmesh_reader_tests)
  add_executable(${name} ${name}.cxx)
  target_link_libraries(${name} PRIVATE ${_fragmesh_readers_lib} VTK::CommonCore
    VTK::CommonDataModel VTK::CommonExecutionModel)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  set(_scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch/${name})
  file(MAKE_DIRECTORY ${_scratch})
  if(name STREQUAL "TestOFFFragmentReaderSharedData")
    target_link_libraries(${name} PRIVATE VTK::IOXML)
    # Exits 77 (skipped) with a message when ../shared/data is absent.
    add_test(NAME readers.${name} COMMAND ${name} ${_fragmesh_shared_data})
  else()
    add_test(NAME readers.${name} COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/data ${_scratch})
  endif()
  set_tests_properties(readers.${name} PROPERTIES LABELS readers SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
