# Tests of the VTK face: the filter in C++ (label vtk), Python pipelines (python), the
# ParaView plugin in pvbatch (paraview) and the fragmesh CLI (cli).
fragmesh_find_vtk() # the VTK targets, here and in Readers/ (see Filter/fragmesh_find_vtk.cmake)
set(FRAGMESH_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH
  "The Python that has the flavour's vtkmodules (Debian's python3-vtk9 or python3-paraview)")
set(_data "${PROJECT_SOURCE_DIR}/Data")
set(_scratch "${CMAKE_CURRENT_BINARY_DIR}/scratch")
file(MAKE_DIRECTORY "${_scratch}")
set(_python_env "PYTHONPATH=${FRAGMESH_PYTHON_DIR}")
string(REPLACE ";" "," _readers "${FRAGMESH_READER_CLASSES}")

# C++: hand-made models, one ctest per case.
add_executable(TestFragmentMesher TestFragmentMesher.cxx)
target_link_libraries(TestFragmentMesher PRIVATE fragmesh::fragmeshFilter fragmesh_core
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::IOXML)
vtk_module_autoinit(TARGETS TestFragmentMesher MODULES fragmesh::fragmeshFilter)
foreach(case IN ITEMS one_region several_regions dangling_face seeds_labelled seeds_unlabelled
    seed_hole seed_warnings unlabelled unlabelled_interface several_connections bad_input progress_abort
    properties)
  add_test(NAME vtk_filter_${case} COMMAND TestFragmentMesher ${case})
  set_tests_properties(vtk_filter_${case} PROPERTIES LABELS vtk)
endforeach()

# Python: reader -> vtkFragmentMesher -> writer -> read back; the writers; the plugin XML.
# (Not in a build without the Python package: the sanitized build of CI.)
if(FRAGMESH_PYTHON)
  foreach(script IN ITEMS test_python_pipeline test_writers test_plugin_xml)
    add_test(NAME python_${script}
      COMMAND ${FRAGMESH_TEST_PYTHON} "${CMAKE_CURRENT_SOURCE_DIR}/${script}.py"
        --data "${_data}" --scratch "${_scratch}/${script}"
        --xml "${PROJECT_SOURCE_DIR}/paraview-plugin.xml"
        --exodus "${FRAGMESH_HAVE_EXODUS}" --readers "${_readers}")
    set_tests_properties(python_${script} PROPERTIES LABELS python ENVIRONMENT "${_python_env}")
  endforeach()
endif()

# The quality report, from Python and from the CLI, against the written .vtu and the input.
if(FRAGMESH_PYTHON)
  get_filename_component(_shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
  add_test(NAME python_test_report
    COMMAND ${FRAGMESH_TEST_PYTHON} "${CMAKE_CURRENT_SOURCE_DIR}/test_report.py"
      --fragmesh "$<TARGET_FILE:fragmesh>" --data "${_data}" --shared "${_shared_data}"
      --scratch "${_scratch}/report")
  set_tests_properties(python_test_report PROPERTIES LABELS "python;cli" ENVIRONMENT "${_python_env}")
endif()

# Pieces of a distributed output, through UpdatePiece.
if(FRAGMESH_PYTHON)
  add_test(NAME python_test_pieces
    COMMAND ${FRAGMESH_TEST_PYTHON} "${CMAKE_CURRENT_SOURCE_DIR}/test_pieces.py"
      --data "${_data}" --shared "${_shared_data}" --scratch "${_scratch}/pieces")
  set_tests_properties(python_test_pieces PROPERTIES LABELS python ENVIRONMENT "${_python_env}")
endif()

# The CLI.
add_test(NAME cli_fragmesh
  COMMAND ${FRAGMESH_TEST_PYTHON} "${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py"
    --fragmesh "$<TARGET_FILE:fragmesh>" --data "${_data}" --scratch "${_scratch}/cli"
    --readers "${_readers}" --exodus "${FRAGMESH_HAVE_EXODUS}")
set_tests_properties(cli_fragmesh PROPERTIES LABELS cli ENVIRONMENT "${_python_env}")

# ParaView: the plugin in pvbatch.
if(FRAGMESH_WITH_PARAVIEW)
  find_program(FRAGMESH_PVBATCH pvbatch REQUIRED)
  add_test(NAME paraview_pvbatch
    COMMAND "${FRAGMESH_PVBATCH}" "${CMAKE_CURRENT_SOURCE_DIR}/test_pvbatch.py"
      --plugin "$<TARGET_FILE:FragmeshPlugin>" --data "${_data}" --scratch "${_scratch}/pvbatch"
      --readers "${_readers}")
  set_tests_properties(paraview_pvbatch PROPERTIES LABELS paraview)
  # The distributed filter on 2 and 3 MPI ranks (oversubscribed: the test machine may have
  # fewer cores than ranks).
  find_program(FRAGMESH_MPIRUN mpirun REQUIRED)
  foreach(ranks IN ITEMS 2 3)
    add_test(NAME paraview_pvbatch_mpi_${ranks}
      COMMAND "${FRAGMESH_MPIRUN}" --oversubscribe -np ${ranks} "${FRAGMESH_PVBATCH}" --symmetric
        "${CMAKE_CURRENT_SOURCE_DIR}/test_pvbatch_mpi.py" --plugin "$<TARGET_FILE:FragmeshPlugin>"
        --data "${_data}" --scratch "${_scratch}/pvbatch_mpi_${ranks}"
        --script "${PROJECT_SOURCE_DIR}/Filter/fragmesh_pvbatch.py")
    set_tests_properties(paraview_pvbatch_mpi_${ranks} PROPERTIES LABELS paraview
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endforeach()
endif()

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/Readers/CMakeLists.txt")
  add_subdirectory(Readers)
endif()
