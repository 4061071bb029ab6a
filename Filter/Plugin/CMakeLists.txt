# The ParaView plugin: the fragmesh module plus the server-manager XML (with the readers
# that this build has; see Filter/CMakeLists.txt).
paraview_add_plugin(FragmeshPlugin
  VERSION "${PROJECT_VERSION}"
  MODULES fragmesh::fragmeshFilter
  MODULE_FILES "${FRAGMESH_FILTER_SOURCE_DIR}/Module/vtk.module"
  SERVER_MANAGER_XML "${FRAGMESH_PLUGIN_XML}")
