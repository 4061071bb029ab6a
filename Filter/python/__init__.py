"""fragmesh: constrained, region-classified tetrahedral meshes of fragment models for VTK.

    import fragmesh
    mesher = fragmesh.vtkFragmentMesher()
    mesher.SetInputConnection(reader.GetOutputPort())

Output 0 is the tet mesh (cell data RegionId, MinDihedralAngle, MaxDihedralAngle, ForcedCause,
ForcedCauseIds), output 1 the constrained triangles (FragmentId, RegionPositive, RegionNegative,
InputFaceId). The quality report of a run, the page `fragmesh --report` writes:

    mesher.Update()
    fragmesh.vtkFragmentMeshReport().Write(mesher, "report.html")

The readers of the formats VTK lacks (OFF, TetGen .poly/.smesh, Gmsh .msh) and
vtkGmshMeshWriter are here too.
"""
# The wrapped classes derive from these VTK modules; load them first so that the base
# classes are known to Python whichever VTK (system VTK or ParaView's) provides them.
from vtkmodules import vtkCommonCore as _vtkCommonCore  # noqa: F401
from vtkmodules import vtkCommonDataModel as _vtkCommonDataModel  # noqa: F401
from vtkmodules import vtkCommonExecutionModel as _vtkCommonExecutionModel  # noqa: F401
from vtkmodules import vtkIOCore as _vtkIOCore  # noqa: F401

from .fragmeshFilter import *  # noqa: F401,F403
