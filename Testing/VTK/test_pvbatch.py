"""pvbatch: LoadPlugin, the Fragment Mesher on Data/ models through paraview.simple, SaveData,
read back; RegionId counts and volumes against the sidecars; the readers open their formats
through ParaView's reader factory; a bad model gives empty output, not a crash."""
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

import fmtest  # noqa: E402
from fmtest import check  # noqa: E402

from paraview.simple import (LoadPlugin, OpenDataFile, OutputPort, SaveData,  # noqa: E402
                             XMLPolyDataReader)
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader  # noqa: E402

args = fmtest.arguments()
S = args.scratch
LoadPlugin(args.plugin, remote=False, ns=globals())
check("FragmentMesher" in globals(), "the plugin did not define FragmentMesher")


def read_back(path):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def mesh_and_check(name, proxy, expected, seeds=None):
    mesher = FragmentMesher(Input=proxy) if seeds is None else \
        FragmentMesher(Input=proxy, SeedPoints=seeds)
    mesher.UpdatePipeline()
    out = os.path.join(S, name + ".vtu")
    boundary = os.path.join(S, name + ".boundary.vtp")
    SaveData(out, proxy=mesher)
    SaveData(boundary, proxy=OutputPort(mesher, 1))
    check(os.path.exists(out) and os.path.exists(boundary), "%s: SaveData wrote nothing" % name)
    mesh = read_back(out)
    region = fmtest.cell_array(mesh, "RegionId")
    if not check(region is not None and len(region) > 0, "%s: no RegionId / no tets" % name):
        return mesher
    regions, counts = np.unique(region, return_counts=True)
    check(sorted(regions.tolist()) == sorted(expected), "%s: regions %s, expected %s"
          % (name, regions.tolist(), sorted(expected)))
    check(counts.sum() == mesh.GetNumberOfCells() and (counts > 0).all(),
          "%s: RegionId counts %s for %d cells" % (name, counts.tolist(), mesh.GetNumberOfCells()))
    info = mesher.GetDataInformation()
    check(info.GetNumberOfCells() == mesh.GetNumberOfCells(),
          "%s: ParaView reports %d cells, the file has %d"
          % (name, info.GetNumberOfCells(), mesh.GetNumberOfCells()))
    volumes, _ = fmtest.tet_volumes(fmtest.vtk_points(mesh), fmtest.cells(mesh, 4), region)
    for r, v in expected.items():
        check(fmtest.near(volumes.get(r, 0.0), v), "%s: region %d volume %r, expected %r"
              % (name, r, volumes.get(r), v))
    tri = fmtest.read_vtp(boundary)
    check(tri.GetNumberOfCells() > 0 and fmtest.cell_array(tri, "FragmentId") is not None,
          "%s: the second output has no constrained triangles" % name)
    print("%s: %d tets, RegionId counts %s" % (name, mesh.GetNumberOfCells(),
                                               dict(zip(regions.tolist(), counts.tolist()))))
    return mesher


models = fmtest.data_models(args.data)
check(models, "no Data/ models")
for name, path, side in models:
    if name in ("layered_fault_box", "nested_spheres", "dangling_fault") or len(models) <= 3:
        mesh_and_check(name, XMLPolyDataReader(FileName=[path]),
                       {r: v for r, v in enumerate(side["region_volumes"])})

# Properties reach the filter through the proxy.
name, path, side = models[0]
m = FragmentMesher(Input=XMLPolyDataReader(FileName=[path]))
vtk_object = m.GetClientSideObject()  # the vtkFragmentMesher itself (builtin session)


def printed(obj):
    """The filter's PrintSelf as {name: text}: its Python class here is a generic base, since
    the plugin does not load the `fragmesh` Python package."""
    return dict(re.findall(r"^\s*(\w+): (.*)$", str(obj), re.M))


state = printed(vtk_object)
for prop, name in (("Improve", "Improve"), ("RelativeSpacing", "RelativeSpacing"),
                   ("BadMinDihedral", "BadMinDihedral"), ("ImprovePasses", "ImprovePasses"),
                   ("RandomSeed", "Seed"), ("Threads", "Threads")):
    check(name in state and float(state[name]) == float(m.GetPropertyValue(prop)),
          "proxy default %s = %s, the filter's %s" % (prop, m.GetPropertyValue(prop),
                                                      state.get(name)))
m.Lattice = "Hexagonal"
m.RelativeSpacing = 0.25
m.BadMaxDihedral = 150.0
m.UpdateVTKObjects()
state = printed(vtk_object)
check(state.get("Lattice") == "2" and float(state.get("RelativeSpacing", 0)) == 0.25 and
      float(state.get("BadMaxDihedral", 0)) == 150.0,
      "proxy properties do not reach the filter: %s" % state)

# The readers, through the reader factory (OpenDataFile picks by extension).
cube_v, cube_t = fmtest.write_off_cube(os.path.join(S, "cube.off"))
if "vtkOFFFragmentReader" in args.readers:
    r = OpenDataFile(os.path.join(S, "cube.off"))
    check(r is not None and r.GetXMLName() == "OFFFragmentReader",
          "cube.off opened with %s" % (r and r.GetXMLName()))
    if r is not None:
        r.UpdatePipeline()
        check(r.GetDataInformation().GetNumberOfCells() == 12, "OFF reader: cells")
        mesh_and_check("off", r, {0: 1.0})
if "vtkGmshSurfaceReader" in args.readers:
    pts = np.array(cube_v, float)
    with open(os.path.join(S, "cube.msh"), "w") as f:
        f.write("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n8\n")
        f.write("".join("%d %r %r %r\n" % ((i + 1,) + tuple(p)) for i, p in enumerate(pts)))
        f.write("$EndNodes\n$Elements\n12\n")
        f.write("".join("%d 2 2 1 1 %d %d %d\n" % ((k + 1,) + tuple(np.array(t) + 1))
                        for k, t in enumerate(cube_t)))
        f.write("$EndElements\n")
    r = OpenDataFile(os.path.join(S, "cube.msh"))
    check(r is not None and r.GetXMLName() == "GmshSurfaceReader",
          "cube.msh opened with %s" % (r and r.GetXMLName()))
    if r is not None:
        mesh_and_check("msh", r, {0: 1.0})
if "vtkTetGenPolyReader" in args.readers:
    # A cube with a region attribute point: the reader's second output seeds the mesher.
    with open(os.path.join(S, "cube.poly"), "w") as f:
        f.write("8 3 0 0\n" + "".join("%d %r %r %r\n" % ((i + 1,) + tuple(p))
                                      for i, p in enumerate(cube_v)))
        f.write("12 0\n" + "".join("1 0\n3 %d %d %d\n" % tuple(np.array(t) + 1) for t in cube_t))
        f.write("0\n1\n1 0.5 0.5 0.5 9 -1\n")
    r = OpenDataFile(os.path.join(S, "cube.poly"))
    check(r is not None and r.GetXMLName() == "TetGenPolyReader",
          "cube.poly opened with %s" % (r and r.GetXMLName()))
    if r is not None:
        mesh_and_check("poly", OutputPort(r, 0), {9: 1.0}, seeds=OutputPort(r, 1))

# A model the core rejects: an error message and empty output, and pvbatch carries on.
with open(os.path.join(S, "open.off"), "w") as f:
    f.write("OFF\n8 10 0\n" + "".join("%r %r %r\n" % p for p in cube_v) +
            "".join("3 %d %d %d\n" % t for t in cube_t[:10]))
if "vtkOFFFragmentReader" in args.readers:
    bad = FragmentMesher(Input=OpenDataFile(os.path.join(S, "open.off")))
    bad.UpdatePipeline()
    check(bad.GetDataInformation().GetNumberOfCells() == 0, "a bad model gave tets")

fmtest.finish("test_pvbatch")
