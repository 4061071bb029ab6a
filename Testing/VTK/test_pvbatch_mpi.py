"""pvbatch --symmetric under MPI (mpirun -np K): the Fragment Mesher as a distributed filter,
run by the documented script (Filter/fragmesh_pvbatch.py). Every rank writes its piece of the
mesh and of the constrained triangles (.pvtu, .pvtp); rank 0 reads
the K pieces back and checks their union against the input (fmtest.check_pieces: global ids,
conformity, region volumes, interface triangles on both sides); RedistributeDataSet keeps
every tet."""
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

import fmtest  # noqa: E402
from fmtest import check  # noqa: E402

from paraview.simple import RedistributeDataSet  # noqa: E402
from vtkmodules.vtkIOXML import (vtkXMLPPolyDataReader,  # noqa: E402
                                 vtkXMLPUnstructuredGridReader)
from vtkmodules.vtkParallelCore import vtkMultiProcessController  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkPolyData, vtkUnstructuredGrid  # noqa: E402

import argparse  # noqa: E402
p = argparse.ArgumentParser()
for a in ("--plugin", "--data", "--scratch", "--script"):
    p.add_argument(a, required=True)
args = p.parse_args()
sys.path.insert(0, os.path.dirname(os.path.abspath(args.script)))
import fragmesh_pvbatch  # noqa: E402 (the documented script, Filter/fragmesh_pvbatch.py)

controller = vtkMultiProcessController.GetGlobalController()
rank, ranks = controller.GetLocalProcessId(), controller.GetNumberOfProcesses()
if rank == 0:
    shutil.rmtree(args.scratch, ignore_errors=True)
    os.makedirs(args.scratch)
controller.Barrier()

name = "layered_fault_box"
model = os.path.join(args.data, name + ".vtp")
tets_file = os.path.join(args.scratch, name + ".pvtu")
tris_file = os.path.join(args.scratch, name + ".boundary.pvtp")
mesher, total, failed = fragmesh_pvbatch.mesh(args.plugin, model, tets_file, {"Threads": 1})
check(failed == 0, "the mesher failed on %d ranks" % failed)
redistributed = RedistributeDataSet(Input=mesher)
redistributed.UpdatePipeline()
moved = fragmesh_pvbatch.summed(redistributed.GetDataInformation().GetNumberOfCells())
check(moved == total, "RedistributeDataSet: %d cells of %d" % (moved, total))

# a model the core refuses (a NaN coordinate): every rank reports the failure
bad = os.path.join(args.scratch, "nan_vertex.vtp")
if rank == 0:
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter
    pts, polys = vtkPoints(), vtkCellArray()
    for xyz in ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, float("nan"))):
        pts.InsertNextPoint(xyz)
    for tri in ((0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)):
        polys.InsertNextCell(3, tri)
    pd = vtkPolyData()
    pd.SetPoints(pts)
    pd.SetPolys(polys)
    w = vtkXMLPolyDataWriter()
    w.SetFileName(bad)
    w.SetInputData(pd)
    w.Write()
controller.Barrier()
_, bad_tets, bad_failed = fragmesh_pvbatch.mesh(args.plugin, bad, bad[:-4] + ".pvtu", {})
check(bad_failed == ranks and bad_tets == 0, "a NaN vertex: %d ranks failed, %d tets"
      % (bad_failed, bad_tets))
controller.Barrier()

if rank == 0:
    model_reader = fmtest.read_vtp(model)
    expected = fmtest.model_volumes(model_reader)
    pieces = []
    for piece in range(ranks):
        parts = []
        for cls, kind in ((vtkXMLPUnstructuredGridReader, vtkUnstructuredGrid),
                          (vtkXMLPPolyDataReader, vtkPolyData)):
            r = cls()
            r.SetFileName(tets_file if kind is vtkUnstructuredGrid else tris_file)
            r.UpdatePiece(piece, ranks, 0)
            d = kind()
            d.DeepCopy(r.GetOutputDataObject(0))
            parts.append(d)
        pieces.append(tuple(parts))
    check(sum(t.GetNumberOfCells() for t, _ in pieces) == total,
          "the pieces hold %d tets, ParaView reported %d"
          % (sum(t.GetNumberOfCells() for t, _ in pieces), total))
    print("%d ranks: %d tets in all" % (ranks, total))
    fmtest.check_pieces("%s on %d ranks" % (name, ranks), pieces, expected)
    print("meshed in parts (1) or cut from the whole mesh (0), per rank: %s"
          % [fmtest.field_value(t, "MeshedInParts") for t, _ in pieces])
    # the ids are dense either way: 0..n-1 over the union
    cell_ids = np.concatenate([fmtest.cell_array(t, "GlobalCellIds") for t, _ in pieces])
    point_ids = np.unique(np.concatenate([fmtest.point_array(t, "GlobalPointIds")
                                          for t, _ in pieces]))
    check(np.array_equal(np.sort(cell_ids), np.arange(len(cell_ids))),
          "the GlobalCellIds are not 0..%d" % (len(cell_ids) - 1))
    check(np.array_equal(point_ids, np.arange(len(point_ids))),
          "the GlobalPointIds are not 0..%d" % (len(point_ids) - 1))
    check(all(t.GetNumberOfCells() > 0 for t, _ in pieces), "a rank got no tets")
failed = 1 if fmtest.FAILURES else 0
# every rank exits with the same code, so mpirun reports the failure of any of them
if fragmesh_pvbatch.summed(failed):
    print("test_pvbatch_mpi (rank %d of %d): failed" % (rank, ranks))
    sys.exit(1)
print("test_pvbatch_mpi (rank %d of %d): ok" % (rank, ranks))
