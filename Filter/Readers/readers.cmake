# Reader classes for the formats VTK 9.1 lacks. Each name has a .h and a .cxx in this folder;
# fragmeshReaderSupport.h is a private header-only helper they include (nothing to compile).
set(FRAGMESH_READER_CLASSES
  vtkOFFFragmentReader
  vtkTetGenPolyReader
  vtkGmshSurfaceReader
)
