# The VTK face of fragmesh: the fragmesh::fragmeshFilter module (vtkFragmentMesher, the readers in
# Readers/, vtkGmshMeshWriter), its Python package `fragmesh`, the ParaView plugin and the
# fragmesh CLI. Two flavours, one per build folder (they cannot share a configure, see
# shared/TOOLCHAIN.md): -DFRAGMESH_WITH_VTK=ON builds against Debian's VTK 9.1,
# -DFRAGMESH_WITH_PARAVIEW=ON against ParaView 5.11's VTK and adds the plugin.
set(FRAGMESH_FILTER_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
set(BUILD_SHARED_LIBS ON)
include(GNUInstallDirs)

# The readers come from Readers/readers.cmake (FRAGMESH_READER_CLASSES); a class whose files
# are not there (yet) is left out of the module, the CLI and the plugin XML.
include("${CMAKE_CURRENT_SOURCE_DIR}/Readers/readers.cmake" OPTIONAL)
set(_readers "")
foreach(reader IN LISTS FRAGMESH_READER_CLASSES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/Readers/${reader}.h"
      AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/Readers/${reader}.cxx")
    list(APPEND _readers ${reader})
  else()
    message(WARNING "fragmesh: reader ${reader} is listed in Readers/readers.cmake but its files are missing; left out")
  endif()
endforeach()
set(FRAGMESH_READER_CLASSES ${_readers})
set(FRAGMESH_READER_CLASSES ${_readers} CACHE INTERNAL "reader classes in this build")
message(STATUS "fragmesh: readers in this build: ${FRAGMESH_READER_CLASSES}")

include("${CMAKE_CURRENT_SOURCE_DIR}/fragmesh_find_vtk.cmake")
fragmesh_find_vtk()
foreach(component IN LISTS _fragmesh_vtk_components)
  if(NOT TARGET VTK::${component})
    message(FATAL_ERROR "fragmesh: this VTK lacks the module VTK::${component}")
  endif()
endforeach()
set(FRAGMESH_HAVE_EXODUS OFF)
if(TARGET VTK::IOExodus)
  set(FRAGMESH_HAVE_EXODUS ON)
endif()
set(FRAGMESH_FLAVOUR ${FRAGMESH_FLAVOUR} CACHE INTERNAL "vtk or paraview")
set(FRAGMESH_HAVE_EXODUS ${FRAGMESH_HAVE_EXODUS} CACHE INTERNAL "the Exodus II writer is built")

# The ParaView XML without the blocks of readers this build lacks.
set(_xml_source "${PROJECT_SOURCE_DIR}/paraview-plugin.xml")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_xml_source}")
file(READ "${_xml_source}" _xml)
string(REGEX MATCHALL "<!-- BEGIN vtk[A-Za-z0-9]+ -->" _blocks "${_xml}")
foreach(block IN LISTS _blocks)
  string(REGEX REPLACE "<!-- BEGIN (vtk[A-Za-z0-9]+) -->" "\\1" class "${block}")
  if(NOT class IN_LIST FRAGMESH_READER_CLASSES)
    string(REGEX REPLACE "<!-- BEGIN ${class} -->.*<!-- END ${class} -->" "" _xml "${_xml}")
  endif()
endforeach()
# (the copy needs a C identifier for a name: ParaView makes a symbol of it)
set(FRAGMESH_PLUGIN_XML "${CMAKE_CURRENT_BINARY_DIR}/FragmeshPlugin.xml")
file(WRITE "${FRAGMESH_PLUGIN_XML}.tmp" "${_xml}")
configure_file("${FRAGMESH_PLUGIN_XML}.tmp" "${FRAGMESH_PLUGIN_XML}" COPYONLY)

# The module (and, for ParaView, the plugin around it).
if(FRAGMESH_WITH_PARAVIEW)
  paraview_plugin_scan(
    PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
    PROVIDES_PLUGINS _plugins
    ENABLE_BY_DEFAULT ON)
  paraview_plugin_build(
    PLUGINS ${_plugins}
    AUTOLOAD ${_plugins}
    DISABLE_XML_DOCUMENTATION ON
    LIBRARY_SUBDIRECTORY "paraview-5.11/plugins"
    TARGET fragmesh_plugins)
else()
  vtk_module_scan(
    MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Module/vtk.module"
    REQUEST_MODULES fragmesh::fragmeshFilter
    PROVIDES_MODULES _modules
    ENABLE_TESTS OFF)
  vtk_module_build(
    MODULES ${_modules}
    PACKAGE fragmesh
    INSTALL_HEADERS OFF)
endif()

# Python package `fragmesh` (both flavours).
if(FRAGMESH_PYTHON)
  vtk_module_python_default_destination(_python_destination)
  vtk_module_wrap_python(
    MODULES fragmesh::fragmeshFilter
    PYTHON_PACKAGE fragmesh
    MODULE_DESTINATION "${_python_destination}"
    BUILD_STATIC OFF
    INSTALL_HEADERS OFF
    TARGET fragmesh_python)
  set(FRAGMESH_PYTHON_DIR "${CMAKE_BINARY_DIR}/${_python_destination}" CACHE INTERNAL
    "the folder to put on PYTHONPATH for `import fragmesh`")
  configure_file(python/__init__.py "${FRAGMESH_PYTHON_DIR}/fragmesh/__init__.py" COPYONLY)
endif()

# The command line.
add_executable(fragmesh fragmesh_cli.cxx)
target_link_libraries(fragmesh PRIVATE fragmesh::fragmeshFilter fragmesh_core
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel
  VTK::IOXML VTK::IOLegacy VTK::IOGeometry VTK::IOPLY)
if(FRAGMESH_HAVE_EXODUS)
  target_link_libraries(fragmesh PRIVATE VTK::IOExodus)
  target_compile_definitions(fragmesh PRIVATE FRAGMESH_HAVE_EXODUS=1)
endif()
foreach(reader IN LISTS FRAGMESH_READER_CLASSES)
  string(TOUPPER "${reader}" upper)
  target_compile_definitions(fragmesh PRIVATE FRAGMESH_HAVE_${upper}=1)
endforeach()
target_compile_definitions(fragmesh PRIVATE
  FRAGMESH_DATA_DIR="${PROJECT_SOURCE_DIR}/Data")
target_compile_options(fragmesh PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS fragmesh MODULES fragmesh::fragmeshFilter VTK::IOXML)
