"""Distributed meshing in ParaView's MPI: every rank writes its piece of the mesh.

    mpirun -np K pvbatch --symmetric fragmesh_pvbatch.py --plugin FragmeshPlugin.so \\
        MODEL OUT.pvtu [--Property value ...]

MODEL is any file ParaView opens as a fragment model (.vtp, or a format of the plugin's
readers). Writes OUT.pvtu (the tets, one .vtu per rank, with GlobalPointIds and
GlobalCellIds) and OUT.boundary.pvtp (the constrained triangles; a triangle between two ranks'
regions is in both pieces). --Property value sets a Fragment Mesher property (Lattice,
RelativeSpacing, Improve, Threads, ...: the names of the plugin's XML). Each rank holds whole
regions (vtkFragmentMesher.h: Pieces). Exit status 1 when the mesher failed on any rank (the
error is in that rank's output).
"""
import argparse
import os
import sys

import paraview.simple as simple
from paraview.simple import LoadPlugin, OpenDataFile, OutputPort, SaveData
from vtkmodules.vtkCommonCore import vtkIdTypeArray
from vtkmodules.vtkParallelCore import vtkCommunicator, vtkMultiProcessController


def summed(value):
    """value summed over the ranks (every rank gets the sum)."""
    controller = vtkMultiProcessController.GetGlobalController()
    send, recv = vtkIdTypeArray(), vtkIdTypeArray()
    send.InsertNextValue(value)
    recv.SetNumberOfValues(1)
    controller.AllReduce(send, recv, vtkCommunicator.SUM_OP)
    return recv.GetValue(0)


def mesh(plugin, model, out, properties):
    """Meshes model on every rank and writes out (.pvtu) and its .boundary.pvtp; returns
    (the mesher proxy, the tets over all ranks, the number of ranks whose mesher failed)."""
    LoadPlugin(plugin, remote=False)  # defines paraview.simple.FragmentMesher
    source = OpenDataFile(model)
    if source is None:
        raise SystemExit("fragmesh_pvbatch: ParaView cannot open %s" % model)
    mesher = simple.FragmentMesher(Input=source)
    for key, value in properties.items():
        mesher.SetPropertyWithName(key, value)
    if not out.endswith(".pvtu"):
        raise SystemExit("fragmesh_pvbatch: the output must be a .pvtu file: %s" % out)
    SaveData(out, proxy=mesher)
    SaveData(out[:-len(".pvtu")] + ".boundary.pvtp", proxy=OutputPort(mesher, 1))
    # each piece carries its status as field data (FragmeshStatus, 0: ok); one process
    # meshing alone writes the run's statistics instead, which a failed run lacks
    field = mesher.FieldData
    if "FragmeshStatus" in field.keys():
        ok = field["FragmeshStatus"].GetRange()[1] == 0
    else:
        ok = "Tets" in field.keys()
    failed = summed(0 if ok else 1)
    return mesher, summed(mesher.GetDataInformation().GetNumberOfCells()), failed


def number(text):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--plugin", required=True, help="path of the FragmeshPlugin shared library")
    p.add_argument("model")
    p.add_argument("out", help="OUT.pvtu")
    args, rest = p.parse_known_args(argv)
    if len(rest) % 2 or any(not k.startswith("--") for k in rest[::2]):
        raise SystemExit("fragmesh_pvbatch: properties come as --Name value pairs: %s" % rest)
    properties = {k[2:]: number(v) for k, v in zip(rest[::2], rest[1::2])}
    _, tets, failed = mesh(args.plugin, args.model, args.out, properties)
    controller = vtkMultiProcessController.GetGlobalController()
    if controller.GetLocalProcessId() == 0:
        print("fragmesh_pvbatch: %d tets on %d ranks -> %s" % (
            tets, controller.GetNumberOfProcesses(), os.path.abspath(args.out)))
    return 1 if failed else 0


if __name__ == "__main__":
    # pvbatch finalizes MPI when the script ends; sys.exit(0) would skip that and make
    # mpirun report an abnormal termination
    if main(sys.argv[1:]):
        sys.exit(1)
