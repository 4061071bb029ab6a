# The fragmesh::fragmeshFilter VTK module (added by vtk_module_build or paraview_add_plugin). The
# sources live one folder up, beside the readers in ../Readers; this folder exists because
# the module build needs a directory of its own.
set(classes ../vtkFragmentMesher ../vtkFragmentMeshReport ../vtkGmshMeshWriter
  ../Readers/vtkFragmentFileReader)
foreach(reader IN LISTS FRAGMESH_READER_CLASSES)
  list(APPEND classes ../Readers/${reader})
endforeach()
vtk_module_add_module(fragmesh::fragmeshFilter
  CLASSES ${classes}
  SOURCES ../fragmeshPiece.cxx
  PRIVATE_HEADERS ../fragmeshArrayNames.h ../fragmeshRegionVolumes.h ../fragmeshPiece.h)
vtk_module_include(fragmesh::fragmeshFilter PUBLIC
  "$<BUILD_INTERFACE:${FRAGMESH_FILTER_SOURCE_DIR}>"
  "$<BUILD_INTERFACE:${FRAGMESH_FILTER_SOURCE_DIR}/Readers>")
vtk_module_link(fragmesh::fragmeshFilter PRIVATE fragmesh_core)
# -Wpedantic is left out: VTK's own macros (vtkTypeMacro;) trip its extra-semicolon check.
vtk_module_compile_options(fragmesh::fragmeshFilter PRIVATE -Wall -Wextra)
