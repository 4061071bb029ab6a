"""vtkFragmentMesher in pieces (UpdatePiece, as a distributed pipeline asks for them) in one
process, which cuts each piece from the whole mesh: the union of the pieces against the input
(fmtest.check_pieces: global ids, conformity, region volumes, interface triangles in both
pieces) and tet for tet against the one-piece mesh; more pieces than regions leaves pieces
empty, never an error. (Parts meshed alone, under MPI: test_pvbatch_mpi.py.)"""
import os

import numpy as np

import fmtest
from fmtest import check

import fragmesh
from vtkmodules.vtkCommonDataModel import vtkPolyData, vtkUnstructuredGrid
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def update(mesher, piece, pieces):
    mesher.UpdatePiece(piece, pieces, 0)
    check(mesher.GetLastStatus() == 0, "piece %d of %d: %s"
          % (piece, pieces, mesher.GetLastErrorMessage()))
    tets, tris = vtkUnstructuredGrid(), vtkPolyData()
    tets.DeepCopy(mesher.GetOutputDataObject(0))
    tris.DeepCopy(mesher.GetOutputDataObject(1))
    return tets, tris


args = fmtest.arguments(lambda p: p.add_argument("--shared"))
# (name, path, improve): the larger shared model without the improvement, which the split
# does not depend on, to keep the test short
models = [(n, os.path.join(args.data, n + ".vtp"), True) for n in ("layered_fault_box", "two_cubes")]
shared = os.path.join(args.shared or "", "layers_fault.vtp")
if args.shared and os.path.exists(shared):
    models.append(("layers_fault", shared, False))
else:
    print("shared/data/layers_fault.vtp is absent: only the Data/ models are split")

for name, path, improve in models:
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    expected = fmtest.model_volumes(reader.GetOutput())
    mesher = fragmesh.vtkFragmentMesher()
    mesher.SetInputConnection(reader.GetOutputPort())
    mesher.SetImprove(improve)
    whole = update(mesher, 0, 1)
    check(whole[0].GetPointData().GetArray("GlobalPointIds") is None,
          "%s: one piece carries global ids" % name)
    for pieces in (2, 3):
        parts = [update(mesher, p, pieces) for p in range(pieces)]
        union = fmtest.check_pieces("%s/%d" % (name, pieces), parts, expected)
        # one process cuts every piece from the whole mesh: the union is that mesh
        check(union == whole[0].GetNumberOfCells(), "%s/%d: %d tets in the pieces, %d in one"
              % (name, pieces, union, whole[0].GetNumberOfCells()))
        wp, wc = fmtest.vtk_points(whole[0]), fmtest.cells(whole[0], 4)
        for k, (t, _) in enumerate(parts):
            gp = fmtest.point_array(t, "GlobalPointIds")
            gc = fmtest.cell_array(t, "GlobalCellIds")
            if gp is None or gc is None:
                continue
            check(np.array_equal(wc[gc], gp[fmtest.cells(t, 4)]) and
                  np.array_equal(wp[gp], fmtest.vtk_points(t)),
                  "%s/%d piece %d: its tets or points differ from the one-piece mesh's"
                  % (name, pieces, k))
        cut = [fmtest.field_value(t, "MeshedInParts") for t, _ in parts]
        check(cut == [0] * pieces, "%s/%d: MeshedInParts %s in one process" % (name, pieces, cut))
        status = [fmtest.field_value(t, "FragmeshStatus") for t, _ in parts]
        check(status == [0] * pieces, "%s/%d: statuses %s" % (name, pieces, status))
        nonempty = sum(1 for t, _ in parts if t.GetNumberOfCells() > 0)
        check(nonempty == min(pieces, len(expected)), "%s/%d: %d pieces hold tets, expected %d"
              % (name, pieces, nonempty, min(pieces, len(expected))))
fmtest.finish("test_pieces")
