"""vtkFragmentMesher in pieces (UpdatePiece, as a distributed pipeline asks for them): the
union of the pieces against the one-piece mesh and against the input (fmtest.check_pieces);
more pieces than regions leaves pieces empty, never an error."""
import os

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
        fmtest.check_pieces("%s/%d" % (name, pieces), parts, expected, whole)
        nonempty = sum(1 for t, _ in parts if t.GetNumberOfCells() > 0)
        check(nonempty == min(pieces, len(expected)), "%s/%d: %d pieces hold tets, expected %d"
              % (name, pieces, nonempty, min(pieces, len(expected))))
fmtest.finish("test_pieces")
