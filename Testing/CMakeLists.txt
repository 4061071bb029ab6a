# C unit and integration tests of the core (C compiler + GMP only).
add_subdirectory(Core)
# Tests of the VTK module, the CLI, Python pipelines and the ParaView plugin.
if(FRAGMESH_WITH_VTK OR FRAGMESH_WITH_PARAVIEW)
  add_subdirectory(VTK)
endif()
