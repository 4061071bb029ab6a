"""A plain VTK pipeline in Python: vtkXMLPolyDataReader -> fragmesh.vtkFragmentMesher ->
vtkXMLUnstructuredGridWriter, read back; region volumes against the input's."""
import os

import numpy as np

import fmtest
from fmtest import check

import fragmesh
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkIOXML import (vtkXMLPolyDataReader, vtkXMLPolyDataWriter,
                                 vtkXMLUnstructuredGridReader, vtkXMLUnstructuredGridWriter)

args = fmtest.arguments()
models = fmtest.data_models(args.data)
check(len(models) >= 3, "expected the three Data/ models, found %d" % len(models))

for name, path, sidecar in models:
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    mesher = fragmesh.vtkFragmentMesher()
    mesher.SetInputConnection(reader.GetOutputPort())
    progress = []
    mesher.AddObserver(vtkCommand.ProgressEvent,
                       lambda caller, event: progress.append(caller.GetProgress()))
    out = os.path.join(args.scratch, name + ".vtu")
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetInputConnection(mesher.GetOutputPort(0))
    writer.SetFileName(out)
    ok = writer.Write()
    if not check(mesher.GetLastStatus() == 0 and ok == 1,
                 "%s: meshing/writing failed: %s" % (name, mesher.GetLastErrorMessage())):
        continue
    boundary = os.path.join(args.scratch, name + ".boundary.vtp")
    bw = vtkXMLPolyDataWriter()
    bw.SetInputConnection(mesher.GetOutputPort(1))
    bw.SetFileName(boundary)
    check(bw.Write() == 1, "%s: boundary not written" % name)
    check(progress and progress[-1] == 1.0, "%s: progress did not reach 1" % name)

    back = vtkXMLUnstructuredGridReader()
    back.SetFileName(out)
    back.Update()
    mesh = back.GetOutput()
    model = reader.GetOutput()
    tets = fmtest.cells(mesh, 4)
    region = fmtest.cell_array(mesh, "RegionId")
    check(region is not None and region.dtype == np.int32, "%s: RegionId is not Int32" % name)
    check(mesh.GetNumberOfCells() > 0 and all(mesh.GetCellType(i) == 10
                                               for i in range(mesh.GetNumberOfCells())),
          "%s: not all cells are VTK_TETRA" % name)
    got, per_tet = fmtest.tet_volumes(fmtest.vtk_points(mesh), tets, region)
    check((per_tet > 0).all(), "%s: %d tets with volume <= 0" % (name, (per_tet <= 0).sum()))
    expected = fmtest.model_volumes(model)
    check(sorted(got) == sorted(expected), "%s: regions %s, expected %s"
          % (name, sorted(got), sorted(expected)))
    for r, v in expected.items():
        check(fmtest.near(got.get(r, 0.0), v), "%s: region %d volume %.17g, input %.17g"
              % (name, r, got.get(r, 0.0), v))
        check(fmtest.near(v, sidecar["region_volumes"][r], 1e-6),
              "%s: the test's own volume %g disagrees with the sidecar %g"
              % (name, v, sidecar["region_volumes"][r]))
    check(mesh.GetCellData().GetArray("MinDihedralAngle") is not None,
          "%s: no MinDihedralAngle" % name)
    vid = mesh.GetPointData().GetArray("InputVertexId")
    check(vid is not None, "%s: no InputVertexId" % name)
    tets_fd = mesh.GetFieldData().GetArray("Tets")
    check(tets_fd is not None and tets_fd.GetTuple1(0) == mesh.GetNumberOfCells(),
          "%s: field data Tets does not match" % name)

    tri = fmtest.read_vtp(boundary)
    frag_in = set(np.unique(fmtest.cell_array(model, "FragmentId")).tolist())
    frag_out = set(np.unique(fmtest.cell_array(tri, "FragmentId")).tolist())
    check(frag_in == frag_out, "%s: fragments %s in, %s out" % (name, frag_in, frag_out))
    print("%s: %d tets, regions %s" % (name, len(tets), {r: round(v, 6) for r, v in got.items()}))

fmtest.finish("test_python_pipeline")
