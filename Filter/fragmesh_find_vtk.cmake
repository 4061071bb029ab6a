# fragmesh_find_vtk(): finds the flavour's VTK (Debian's VTK 9.1, or ParaView 5.11 with its
# VTK 9.2) with the modules fragmesh uses. A macro, so that the imported targets land in the
# calling directory: Filter/ calls it, and Testing/VTK calls it again for its tests (ParaView's
# imported targets cannot be made global: some refer to HDF5/NetCDF targets it does not load).
macro(fragmesh_find_vtk)
  set(_fragmesh_vtk_components
    CommonCore CommonDataModel CommonExecutionModel CommonMisc IOCore ParallelCore
    IOXML IOLegacy IOGeometry IOPLY vtksys)
  if(FRAGMESH_WITH_PARAVIEW)
    set(FRAGMESH_FLAVOUR paraview)
    find_package(ParaView 5.11 REQUIRED
      COMPONENTS RemotingCore RemotingServerManager WrapClientServer ProcessXML)
    # ParaView loads its VTK with CommonCore only; ask for our modules so that their
    # dependencies (HDF5 and NetCDF behind IOExodus, ...) are found too.
    find_package(VTK REQUIRED
      COMPONENTS ${_fragmesh_vtk_components}
      OPTIONAL_COMPONENTS IOExodus
      PATHS "${ParaView_DIR}/vtk" NO_DEFAULT_PATH)
    find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
  else()
    set(FRAGMESH_FLAVOUR vtk)
    find_package(VTK 9.1 REQUIRED
      COMPONENTS ${_fragmesh_vtk_components} WrappingPythonCore
      OPTIONAL_COMPONENTS IOExodus)
  endif()
endmacro()
