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
    # Boundary Steiner points carry the input edge / face they were created on, and lie on
    # it up to the rounding of their coordinates.
    kind = fmtest.point_array(mesh, "PointKind")
    cedge = fmtest.point_array(mesh, "ConstraintEdge")
    cface = fmtest.point_array(mesh, "ConstraintFace")
    check(kind is not None and cedge is not None and cface is not None,
          "%s: no PointKind / ConstraintEdge / ConstraintFace point arrays" % name)
    if kind is not None and cedge is not None and cface is not None:
        P, Q = fmtest.vtk_points(mesh), fmtest.vtk_points(model)
        scale = np.abs(Q).max()
        polys = fmtest.cells(model, 3)
        for v in np.nonzero(kind == 2)[0]:  # FM_POINT_EDGE
            a, b = cedge[v]
            if not check(a >= 0 and b >= 0, "%s: edge point %d has no input edge" % (name, v)):
                break
            d, t = P[v] - Q[a], np.dot(P[v] - Q[a], Q[b] - Q[a]) / np.dot(Q[b] - Q[a], Q[b] - Q[a])
            off = np.linalg.norm(d - t * (Q[b] - Q[a]))
            check(0 < t < 1 and off <= 1e-14 * scale,
                  "%s: edge point %d at t=%g, %g off input edge %d-%d" % (name, v, t, off, a, b))
        for v in np.nonzero(kind == 3)[0]:  # FM_POINT_FACE
            f = cface[v]
            if not check(f >= 0, "%s: face point %d has no input face" % (name, v)):
                break
            A, B, C = Q[polys[f]]
            n = np.cross(B - A, C - A)
            off = abs(np.dot(P[v] - A, n)) / np.linalg.norm(n)
            check(off <= 1e-14 * scale, "%s: face point %d %g off input face %d" % (name, v, off, f))
        others = (kind != 2) & (kind != 3)
        check((cedge[others] == -1).all() and (cface[others] == -1).all(),
              "%s: points not on a boundary carry a constraint" % name)
    tets_fd = mesh.GetFieldData().GetArray("Tets")
    check(tets_fd is not None and tets_fd.GetTuple1(0) == mesh.GetNumberOfCells(),
          "%s: field data Tets does not match" % name)

    tri = fmtest.read_vtp(boundary)
    frag_in = set(np.unique(fmtest.cell_array(model, "FragmentId")).tolist())
    frag_out = set(np.unique(fmtest.cell_array(tri, "FragmentId")).tolist())
    check(frag_in == frag_out, "%s: fragments %s in, %s out" % (name, frag_in, frag_out))
    print("%s: %d tets, regions %s" % (name, len(tets), {r: round(v, 6) for r, v in got.items()}))

fmtest.finish("test_python_pipeline")
