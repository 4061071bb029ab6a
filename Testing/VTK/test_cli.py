"""The fragmesh command line: exit codes, --stats-json against the written files and the
input, every input format on a small file, malformed files, output formats, progress."""
import json
import os
import pty
import re
import subprocess

import numpy as np

import fmtest
from fmtest import check

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

args = fmtest.arguments()
S = args.scratch
HAS = set(args.readers)


def run(argv, cwd=S, code=None, what=""):
    p = subprocess.run([args.fragmesh] + argv, cwd=cwd, capture_output=True, text=True,
                       timeout=900)
    if code is not None:
        check(p.returncode == code, "%s: exit %d, expected %d\nstdout: %s\nstderr: %s"
              % (what or " ".join(argv), p.returncode, code, p.stdout[-1500:], p.stderr[-1500:]))
    return p


def write(name, text):
    path = os.path.join(S, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def read_vtu(path):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def check_run(name, argv, expected_volumes, cwd=S):
    """Runs fragmesh with --stats-json and checks the JSON against the written mesh and the
    expected {region: volume}; returns the JSON."""
    stats = os.path.join(S, name + ".stats.json")
    p = run(argv + ["--stats-json", stats], cwd=cwd, code=0, what=name)
    if p.returncode != 0:
        return None
    with open(stats) as f:
        js = json.load(f)
    check(js["status"] == "ok", "%s: status %s" % (name, js["status"]))
    mesh_path = os.path.join(cwd, js["mesh"])
    boundary = os.path.join(cwd, js["boundary"])
    check(os.path.exists(boundary), "%s: no boundary file %s" % (name, boundary))
    check(js["boundary"].endswith(".boundary.vtp"), "%s: boundary name %s" % (name, js["boundary"]))
    if js["format"] == "vtu":
        mesh = read_vtu(mesh_path)
        pts, tets = fmtest.vtk_points(mesh), fmtest.cells(mesh, 4)
        check(js["tets"] == len(tets) == js["statistics"]["Tets"],
              "%s: tets %s (json) %d (file) %s (stats)" % (name, js["tets"], len(tets),
                                                          js["statistics"]["Tets"]))
        check(sum(js["min_dihedral_histogram"]["counts"]) == len(tets), "%s: histogram sum" % name)
        if len(tets):
            angles = fmtest.dihedral_range(pts, tets)[0]
            check(abs(js["min_dihedral_angle"] - angles.min()) < 1e-6,
                  "%s: min dihedral %s, computed %s" % (name, js["min_dihedral_angle"], angles.min()))
            width = js["min_dihedral_histogram"]["bin_degrees"]
            hist = np.bincount(np.minimum((angles / width).astype(int),
                                          len(js["min_dihedral_histogram"]["counts"]) - 1),
                               minlength=len(js["min_dihedral_histogram"]["counts"]))
            # Angles within 1e-9 of a bin edge may fall either way; allow that many moves.
            edge = np.abs(angles / width - np.round(angles / width)) < 1e-9
            check(np.abs(hist - js["min_dihedral_histogram"]["counts"]).sum() <= 2 * edge.sum(),
                  "%s: histogram %s, computed %s" % (name, js["min_dihedral_histogram"]["counts"],
                                                    hist.tolist()))
    got = {r["region"]: r["volume"] for r in js["regions"]}
    check(sorted(got) == sorted(expected_volumes), "%s: regions %s, expected %s"
          % (name, sorted(got), sorted(expected_volumes)))
    for r, v in expected_volumes.items():
        check(fmtest.near(got.get(r, 0.0), v), "%s: region %d volume %r, expected %r"
              % (name, r, got.get(r), v))
    if "-q" not in argv:
        check("min dihedral angle" in p.stdout and "statistic" in p.stdout,
              "%s: no statistics table / histogram on stdout" % name)
    return js


# --- usage ------------------------------------------------------------------------------
p = run(["--help"], code=0)
for flag in ("--lattice", "--spacing", "--relative-spacing", "--no-improve", "--bad-min-dihedral",
             "--bad-max-dihedral", "--stats-json", "--seed", "--memory-limit",
             "--improve-seconds", "--improve-passes", "--lattice-coarse", "--lattice-guard",
             "--format", "-o", "--compress", "--threads"):
    check(flag in p.stdout, "--help does not mention %s" % flag)
for a, what in ((["--no-such-flag"], "unknown option"), (["--lattice", "square"], "bad value"),
                (["--bad-min-dihedral", "abc"], "bad value"), (["--spacing"], "needs a value"),
                (["--format", "xyz"], "--format"), (["a.vtp", "b.vtp"], "more than one INPUT")):
    p = run(a, code=2)
    check(what in p.stderr, "%s: stderr lacks '%s': %s" % (a, what, p.stderr))

# --- input file errors ------------------------------------------------------------------
p = run([os.path.join(S, "missing.vtp")], code=2)
check("missing.vtp" in p.stderr, "missing file not named: %s" % p.stderr)
p = run([write("model.xyz", "1 2 3\n")], code=2)
check("unknown extension" in p.stderr, "unknown extension: %s" % p.stderr)
p = run([write("garbage.vtp", "<VTKFile type='PolyData'><PolyData><Piece NumberOf")], code=2)
check("garbage.vtp" in p.stderr, "malformed vtp not named: %s" % p.stderr)
p = run([write("empty.vtk", "# vtk DataFile Version 3.0\nempty\nASCII\nDATASET POLYDATA\n"
               "POINTS 0 double\n")], code=2)
check("empty.vtk" in p.stderr, "empty vtk not named: %s" % p.stderr)
malformed = {"vtkOFFFragmentReader": ("bad.off", "OFF\n8 12 0\n0 0 0\n1 0\n"),
             "vtkTetGenPolyReader": ("bad.poly", "4 3 0 0\n1 0 0 0\n2 1 0 x\n"),
             "vtkGmshSurfaceReader": ("bad.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n"
                                                 "1 3 1 3\n2 1 0 3\n1\n2\n")}
for cls, (name, text) in malformed.items():
    if cls in HAS:
        p = run([write(name, text)], code=2, what="malformed " + name)
        check(name in p.stderr, "malformed %s not named in: %s" % (name, p.stderr))

# --- a model the mesher rejects ---------------------------------------------------------
open_cube = write("open_cube.vtk", """# vtk DataFile Version 3.0
open cube
ASCII
DATASET POLYDATA
POINTS 8 double
0 0 0  1 0 0  0 1 0  1 1 0  0 0 1  1 0 1  0 1 1  1 1 1
POLYGONS 10 40
3 0 2 3
3 0 3 1
3 4 5 7
3 4 7 6
3 0 1 5
3 0 5 4
3 2 6 7
3 2 7 3
3 0 4 6
3 0 6 2
CELL_DATA 10
FIELD FieldData 2
RegionPositive 1 10 int
-1 -1 -1 -1 -1 -1 -1 -1 -1 -1
RegionNegative 1 10 int
0 0 0 0 0 0 0 0 0 0
""")
stats = os.path.join(S, "open.stats.json")
p = run([open_cube, "--stats-json", stats], code=1, what="open cube")
check("fragmesh core" in p.stderr, "the core's message is not on stderr: %s" % p.stderr)
if os.path.exists(stats):
    with open(stats) as f:
        js = json.load(f)
    check(js["status"] == "error" and js["message"] and js["message"] in p.stderr,
          "error JSON %s" % js)
    check(js["core_status"] != 0, "error JSON core_status %s" % js)
else:
    check(False, "no --stats-json on a meshing error")
check(not os.path.exists(os.path.join(S, "open_cube.vtu")), "a mesh was written on error")

# --- the bundled default model, with no INPUT -------------------------------------------
cwd = os.path.join(S, "default")
os.makedirs(cwd)
models = {name: (path, side) for name, path, side in fmtest.data_models(args.data)}
default = "layered_fault_box" if "layered_fault_box" in models else sorted(models)[0]
p = run([], cwd=cwd, code=0, what="no INPUT")
check(os.path.exists(os.path.join(cwd, default + ".vtu")) and
      os.path.exists(os.path.join(cwd, default + ".boundary.vtp")),
      "no INPUT: %s.vtu / .boundary.vtp not written in the working folder" % default)
check(re.search(r"wrote .*%s\.vtu" % re.escape(default), p.stderr) is not None,
      "no INPUT: does not say where it wrote: %s" % p.stderr)
check("min dihedral angle" in p.stdout and "statistic" in p.stdout and "region" in p.stdout,
      "no INPUT: no statistics table / histogram on stdout: %s" % p.stdout[-500:])
check(re.search(r"fragmesh: \[ *[0-9.]+ s\] \S", p.stderr) is not None,
      "no stage lines on a non-terminal stderr: %s" % p.stderr[-500:])

# --- the Data/ models against their sidecars --------------------------------------------
for name, (path, side) in sorted(models.items()):
    expected = {r: v for r, v in enumerate(side["region_volumes"])}
    check_run(name, [path, "-o", os.path.join(S, "data_" + name + ".vtu"), "-q"], expected)

# --- the certificates of the forced bad tets: cell arrays, statistics, table ------------
def check_certificates(name, model_path, mesh_path, js):
    """ForcedCause / ForcedCauseIds against the statistics, and each face-angle cause against
    the input's triangle corner angles (numpy, from the .vtp alone)."""
    mesh = read_vtu(mesh_path)
    st = js["statistics"]
    kind_array = mesh.GetCellData().GetArray("ForcedCause")
    ids_array = mesh.GetCellData().GetArray("ForcedCauseIds")
    check(kind_array is not None and ids_array is not None, "%s: no ForcedCause arrays" % name)
    if kind_array is None or ids_array is None:
        return
    check(kind_array.GetDataTypeAsString() in ("signed char", "char") and
          kind_array.GetNumberOfComponents() == 1, "%s: ForcedCause is %s x%d" % (
              name, kind_array.GetDataTypeAsString(), kind_array.GetNumberOfComponents()))
    check(ids_array.GetNumberOfComponents() == 2 and ids_array.GetDataTypeSize() == 8,
          "%s: ForcedCauseIds is not 2-component 64-bit" % name)
    kind, ids = fmtest.cell_array(mesh, "ForcedCause"), fmtest.cell_array(mesh, "ForcedCauseIds")
    for key in ("BadTetsForcedFaceAngle", "BadTetsForcedDihedral", "BadTetsUnforced",
                "MinDihedralUnforced"):
        check(key in st, "%s: statistics lack %s" % (name, key))
    check(st["BadTetsAfter"] - st["BadTetsForced"] == st["BadTetsUnforced"],
          "%s: after %s - forced %s != unforced %s" % (name, st["BadTetsAfter"],
                                                      st["BadTetsForced"], st["BadTetsUnforced"]))
    check(int((kind != 0).sum()) == st["BadTetsForced"] and
          int((kind == 1).sum()) == st["BadTetsForcedFaceAngle"] and
          int((kind == 2).sum()) == st["BadTetsForcedDihedral"],
          "%s: ForcedCause counts %s disagree with the statistics" % (name, np.bincount(kind)))
    check(bool((ids[kind == 0] == -1).all()), "%s: ids on a tet without a cause" % name)
    model = fmtest.read_vtp(model_path)
    P, F = fmtest.vtk_points(model), fmtest.cells(model, 3)
    corner = np.full(len(P), 360.0)
    for i in range(3):
        u, w = P[F[:, (i + 1) % 3]] - P[F[:, i]], P[F[:, (i + 2) % 3]] - P[F[:, i]]
        c = np.einsum("ij,ij->i", u, w) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
        np.minimum.at(corner, F[:, i], np.degrees(np.arccos(np.clip(c, -1, 1))))
    vid = vtk_to_numpy(mesh.GetPointData().GetArray("InputVertexId"))
    tets = fmtest.cells(mesh, 4)
    for t in np.nonzero(kind == 1)[0]:
        v = ids[t, 0]
        check(ids[t, 1] == -1 and v in vid[tets[t]] and corner[v] < 10,
              "%s: tet %d: face-angle cause %s false (corner %s, tet input ids %s)"
              % (name, t, ids[t].tolist(), corner[v] if v >= 0 else None, vid[tets[t]].tolist()))
    for t in np.nonzero(kind == 2)[0]:
        check(0 <= ids[t, 0] < ids[t, 1] < len(P), "%s: tet %d: dihedral cause %s"
              % (name, t, ids[t].tolist()))


for name in ("cad_needle_slot", "graded_extrusion"):
    if name in models:
        js = check_run(name + "_table", [models[name][0], "-o", os.path.join(S, name + ".vtu")],
                       {r: v for r, v in enumerate(models[name][1]["region_volumes"])})
        if js:
            # the needle class keeps forced tets (its input angles are below the threshold),
            # so the certificates below are exercised; the extrusion's are all removed
            if name == "cad_needle_slot":
                check(js["statistics"]["BadTetsForced"] > 0, "%s: no forced tet" % name)
            else:
                check(js["statistics"]["BadTetsUnforced"] == 0, "%s: unforced bad tets" % name)
            check_certificates(name, models[name][0], os.path.join(S, name + ".vtu"), js)
p = run([models["cad_needle_slot"][0], "-o", os.path.join(S, "needle_table.vtu")], code=0)
for line in ("BadTetsForcedFaceAngle", "BadTetsForcedDihedral", "BadTetsUnforced",
             "MinDihedralUnforced"):
    check(re.search(r"^%s +[0-9.]+" % line, p.stdout, re.M) is not None,
          "the table lacks %s:\n%s" % (line, p.stdout[:3000]))

# --- every input format on a small file -------------------------------------------------
fmtest.write_off_cube(os.path.join(S, "cube.off"))
cube_v, cube_t = fmtest.write_off_cube(os.path.join(S, "cube_tmp.off"))
tri = np.array(cube_t)
pts = np.array(cube_v, float)
write("cube.obj", "".join("v %r %r %r\n" % tuple(p) for p in pts) +
      "".join("f %d %d %d\n" % tuple(t + 1) for t in tri))
write("cube.ply", "ply\nformat ascii 1.0\nelement vertex 8\nproperty double x\nproperty double y\n"
      "property double z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n" +
      "".join("%r %r %r\n" % tuple(p) for p in pts) +
      "".join("3 %d %d %d\n" % tuple(t) for t in tri))
stl = "solid cube\n"
for t in tri:
    n = np.cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]])
    stl += " facet normal %r %r %r\n  outer loop\n" % tuple(n)
    stl += "".join("   vertex %r %r %r\n" % tuple(pts[i]) for i in t)
    stl += "  endloop\n endfacet\n"
write("cube.stl", stl + "endsolid cube\n")
write("cube.vtk", "# vtk DataFile Version 3.0\ncube\nASCII\nDATASET POLYDATA\nPOINTS 8 double\n" +
      "".join("%r %r %r\n" % tuple(p) for p in pts) + "POLYGONS 12 48\n" +
      "".join("3 %d %d %d\n" % tuple(t) for t in tri))
formats = [("obj", "cube.obj"), ("ply", "cube.ply"), ("stl", "cube.stl"), ("vtk", "cube.vtk")]
if "vtkOFFFragmentReader" in HAS:
    formats.append(("off", "cube.off"))
if "vtkGmshSurfaceReader" in HAS:
    nodes = "".join("%d %r %r %r\n" % ((i + 1,) + tuple(p)) for i, p in enumerate(pts))
    write("cube22.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n8\n" + nodes +
          "$EndNodes\n$Elements\n12\n" +
          "".join("%d 2 2 1 1 %d %d %d\n" % ((k + 1,) + tuple(t + 1)) for k, t in enumerate(tri)) +
          "$EndElements\n")
    write("cube41.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n"
          "1 0 0 0 1 1 1 0 0\n$EndEntities\n$Nodes\n1 8 1 8\n2 1 0 8\n" +
          "".join("%d\n" % (i + 1) for i in range(8)) +
          "".join("%r %r %r\n" % tuple(p) for p in pts) +
          "$EndNodes\n$Elements\n1 12 1 12\n2 1 2 12\n" +
          "".join("%d %d %d %d\n" % ((k + 1,) + tuple(t + 1)) for k, t in enumerate(tri)) +
          "$EndElements\n")
    formats += [("msh 2.2", "cube22.msh"), ("msh 4.1", "cube41.msh")]
if "vtkTetGenPolyReader" in HAS:
    # A box [0,3]^3 around a cavity [1,2]^3: the hole point empties the cavity, the region
    # attribute point names the shell 4.
    P = [(x, y, z) for z in (0, 3) for y in (0, 3) for x in (0, 3)] + \
        [(x, y, z) for z in (1, 2) for y in (1, 2) for x in (1, 2)]
    idx = {p: i + 1 for i, p in enumerate(P)}

    def box_facets(lo, hi):
        c = lambda x, y, z: idx[(lo if x == 0 else hi, lo if y == 0 else hi, lo if z == 0 else hi)]
        quads = [((0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)), ((0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)),
                 ((0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)), ((0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)),
                 ((0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)), ((1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1))]
        return ["1 0\n4 %s\n" % " ".join(str(c(*q)) for q in quad) for quad in quads]
    facets = box_facets(0, 3) + box_facets(1, 2)
    write("cavity.poly", "%d 3 0 0\n" % len(P) +
          "".join("%d %r %r %r\n" % ((idx[p],) + p) for p in P) +
          "%d 0\n" % len(facets) + "".join(facets) +
          "1\n1 1.5 1.5 1.5\n1\n1 0.5 0.5 0.5 4 -1\n")
    check_run("poly", [os.path.join(S, "cavity.poly"), "-o", os.path.join(S, "poly.vtu"), "-q"],
              {4: 26.0})
for what, name in formats:
    check_run(what.replace(" ", ""), [os.path.join(S, name), "-o",
                                      os.path.join(S, "fmt_%s.vtu" % what.replace(" ", "")), "-q"],
              {0: 1.0})

# A .vtm of two blocks (the two boxes, each with its own copy of the shared points) is
# appended into one model of two regions.
from vtkmodules.vtkCommonCore import vtkPoints, vtkIntArray
from vtkmodules.vtkCommonDataModel import vtkPolyData, vtkCellArray, vtkMultiBlockDataSet
from vtkmodules.vtkIOXML import vtkXMLMultiBlockDataWriter


def box_block(z0, inside, below, skip_bottom):
    pd, points, polys = vtkPolyData(), vtkPoints(), vtkCellArray()
    for p in pts:
        points.InsertNextPoint(p[0], p[1], p[2] + z0)
    # No FragmentId: the mesher makes each connected patch a fragment.
    arrays = {n: vtkIntArray() for n in ("RegionPositive", "RegionNegative")}
    for k, t in enumerate(tri):
        z = pts[t][:, 2]
        if skip_bottom and (z == 0).all():
            continue
        polys.InsertNextCell(3, [int(i) for i in t])
        bottom = (z == 0).all()
        arrays["RegionPositive"].InsertNextValue(below if bottom else -1)
        arrays["RegionNegative"].InsertNextValue(inside)
    pd.SetPoints(points)
    pd.SetPolys(polys)
    for n, a in arrays.items():
        a.SetName(n)
        pd.GetCellData().AddArray(a)
    return pd


mb = vtkMultiBlockDataSet()
mb.SetNumberOfBlocks(2)
lower = box_block(0.0, 0, -1, False)
upper = box_block(1.0, 1, -1, True)
# The lower box's top is the interface: region 1 above it.
rp = lower.GetCellData().GetArray("RegionPositive")
for c in range(lower.GetNumberOfCells()):
    ids = [lower.GetCell(c).GetPointId(i) for i in range(3)]
    if all(lower.GetPoint(i)[2] == 1.0 for i in ids):
        rp.SetValue(c, 1)
mb.SetBlock(0, lower)
mb.SetBlock(1, upper)
w = vtkXMLMultiBlockDataWriter()
w.SetInputData(mb)
w.SetFileName(os.path.join(S, "boxes.vtm"))
w.Write()
check_run("vtm", [os.path.join(S, "boxes.vtm"), "-o", os.path.join(S, "vtm.vtu"), "-q"],
          {0: 1.0, 1: 1.0})

# --- output formats ---------------------------------------------------------------------
cube = os.path.join(S, "cube.vtk")
js = check_run("msh", [cube, "-o", os.path.join(S, "out_msh.msh"), "-q"], {0: 1.0})
if js:
    check(js["format"] == "msh", "format from the -o extension: %s" % js["format"])
    with open(os.path.join(S, "out_msh.msh")) as f:
        check(f.readline().strip() == "$MeshFormat" and f.readline().split()[0] == "4.1",
              "msh header")
    check(os.path.exists(os.path.join(S, "out_msh.boundary.vtp")), "msh: no boundary beside it")
if args.exodus:
    js = check_run("exo", [cube, "--format", "exo", "-o", os.path.join(S, "out_exo"), "-q"],
                   {0: 1.0})
    if js:
        from vtkmodules.vtkIOExodus import vtkExodusIIReader
        r = vtkExodusIIReader()
        r.SetFileName(os.path.join(S, js["mesh"]))
        r.UpdateInformation()
        r.SetAllArrayStatus(vtkExodusIIReader.ELEM_BLOCK, 1)
        r.Update()
        out = r.GetOutput()
        cells = sum(out.GetBlock(0).GetBlock(b).GetNumberOfCells()
                    for b in range(out.GetBlock(0).GetNumberOfBlocks()))
        check(cells == js["tets"], "exodus: %d cells, %d tets" % (cells, js["tets"]))
else:
    run([cube, "--format", "exo"], code=2, what="exo without IOExodus")
run([cube, "-o", os.path.join(S, "no_such_dir", "x.vtu"), "-q"], code=2, what="unwritable -o")

# --- the written files: same bytes run after run, any compressor, no timings in them -----
def read_any(path):
    if path.endswith(".vtu"):
        return read_vtu(path)
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def file_arrays(path):
    """Points, cells and every point/cell/field array of a VTK XML file, as numpy arrays."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    d = read_any(path)
    out = {"points": vtk_to_numpy(d.GetPoints().GetData()).copy()}
    cells = d.GetCells() if path.endswith(".vtu") else d.GetPolys()
    out["cells"] = vtk_to_numpy(cells.GetConnectivityArray()).copy()
    for kind, fd in (("point", d.GetPointData()), ("cell", d.GetCellData()),
                     ("field", d.GetFieldData())):
        for i in range(fd.GetNumberOfArrays()):
            a = fd.GetArray(i)
            if a is not None:
                out[kind + ":" + a.GetName()] = vtk_to_numpy(a).copy()
    return out


# --- unlabelled models with dangling sheets (.smesh, .msh: no region arrays) --------------
# The unit box with two horizontal sheets inside, free along all their edges: tetgen -p and
# Gmsh ("Surface In Volume") mesh such inputs, and so must fragmesh, each sheet with region
# 0 on both sides. The same box without its top, and with a sheet outside it, are refused
# with the free edge named.
SHEETS = [[(0.2, 0.2, 0.3), (0.7, 0.2, 0.3), (0.7, 0.8, 0.3), (0.2, 0.8, 0.3)],
          [(0.3, 0.1, 0.6), (0.9, 0.1, 0.6), (0.9, 0.6, 0.6), (0.3, 0.6, 0.6)]]
BOX_P = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
BOX_Q = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]


def sheet_model(sheets, skip_top=False):
    """Points and (quad, marker) facets of the box with the given sheets."""
    P, facets = list(BOX_P), [(q, 1) for k, q in enumerate(BOX_Q) if not (skip_top and k == 1)]
    for m, sh in enumerate(sheets):
        facets.append((tuple(range(len(P), len(P) + 4)), 2 + m))
        P += sh
    return P, facets


def write_smesh(name, P, facets):
    return write(name, "%d 3 0 0\n" % len(P) +
                 "".join("%d %r %r %r\n" % ((i,) + tuple(p)) for i, p in enumerate(P)) +
                 "%d 1\n" % len(facets) +
                 "".join("4 %s %d\n" % (" ".join(map(str, q)), m) for q, m in facets) + "0\n0\n")


def write_msh41(name, P, facets):
    """Triangles (each quad split along 0-2), one surface entity per marker."""
    ents = sorted(set(m for _, m in facets))
    text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 %d 0\n" % len(ents)
    text += "".join("%d 0 0 0 1 1 1 0 0\n" % e for e in ents) + "$EndEntities\n"
    text += "$Nodes\n1 %d 1 %d\n2 1 0 %d\n" % (len(P), len(P), len(P))
    text += "".join("%d\n" % (i + 1) for i in range(len(P)))
    text += "".join("%r %r %r\n" % tuple(p) for p in P) + "$EndNodes\n"
    n = 2 * len(facets)
    text += "$Elements\n%d %d 1 %d\n" % (len(ents), n, n)
    k = 0
    for e in ents:
        quads = [q for q, m in facets if m == e]
        text += "2 %d 2 %d\n" % (e, 2 * len(quads))
        for a, b, c, d in quads:
            text += "%d %d %d %d\n%d %d %d %d\n" % (k + 1, a + 1, b + 1, c + 1, k + 2, a + 1,
                                                      c + 1, d + 1)
            k += 2
    return write(name, text + "$EndElements\n")


def check_sheets_dangling(name, js):
    """Every boundary triangle on a sheet has region 0 on both sides, and they cover the
    sheets' areas; the box's triangles have the exterior on one side."""
    if js is None:
        return
    b = file_arrays(os.path.join(S, js["boundary"]))
    pts, tri = b["points"], b["cells"].reshape(-1, 3)
    pos, neg = b["cell:RegionPositive"], b["cell:RegionNegative"]
    area = np.linalg.norm(np.cross(pts[tri[:, 1]] - pts[tri[:, 0]],
                                   pts[tri[:, 2]] - pts[tri[:, 0]]), axis=1) / 2
    z = pts[tri][:, :, 2]
    for sh in SHEETS:
        lo, hi = np.min(sh, axis=0), np.max(sh, axis=0)
        c = pts[tri].mean(axis=1)
        on = (z == sh[0][2]).all(axis=1) & (c[:, 0] > lo[0]) & (c[:, 0] < hi[0]) & \
             (c[:, 1] > lo[1]) & (c[:, 1] < hi[1])
        want = (hi[0] - lo[0]) * (hi[1] - lo[1])
        check(abs(area[on].sum() - want) < 1e-12, "%s: sheet at z=%r covered by area %r, not %r"
              % (name, sh[0][2], area[on].sum(), want))
        check(on.any() and (pos[on] == 0).all() and (neg[on] == 0).all(),
              "%s: sheet at z=%r sides %s / %s" % (name, sh[0][2], set(pos[on]), set(neg[on])))
    box = ~((z == 0.3) | (z == 0.6)).all(axis=1)
    check(abs(area[box].sum() - 6.0) < 1e-12 and ((pos[box] == -1) != (neg[box] == -1)).all(),
          "%s: box sides area %r, exterior on one side of each" % (name, area[box].sum()))


def check_refused(name, path, words):
    p = run([path, "-o", os.path.join(S, name + ".vtu"), "-q"], code=1, what=name)
    m = re.search(r"edge (\d+)-(\d+)", p.stderr)
    check(m is not None and all(w in p.stderr for w in words),
          "%s: the refusal names no edge or lacks %s: %s" % (name, words, p.stderr))


sheet_inputs = []
if "vtkTetGenPolyReader" in HAS:
    sheet_inputs.append(("smesh_sheets", write_smesh("box_sheets.smesh", *sheet_model(SHEETS))))
    check_refused("smesh_open_box", write_smesh("open_box.smesh", *sheet_model(SHEETS, True)),
                  ["not closed"])
    outside = [[(x + 1.0, y, z) for x, y, z in SHEETS[0]]]
    check_refused("smesh_sheet_outside", write_smesh("sheet_outside.smesh", *sheet_model(outside)),
                  ["exterior on both sides"])
if "vtkGmshSurfaceReader" in HAS:
    sheet_inputs.append(("msh_sheets", write_msh41("box_sheets.msh", *sheet_model(SHEETS))))
    check_refused("msh_open_box", write_msh41("open_box.msh", *sheet_model(SHEETS, True)),
                  ["not closed"])
for name, path in sheet_inputs:
    for extra in ([], ["--lattice", "none", "--no-improve"]):
        tag = name + ("_plain" if extra else "")
        js = check_run(tag, [path, "-o", os.path.join(S, tag + ".vtu"), "-q"] + extra, {0: 1.0})
        check_sheets_dangling(tag, js)


det = {}
for tag, extra in (("lz4a", []), ("lz4b", ["--compress", "lz4"]), ("zlib", ["--compress", "zlib"]),
                   ("none", ["--compress", "none"])):
    base = os.path.join(S, "det_" + tag)
    js = check_run("det_" + tag, [cube, "-o", base + ".vtu", "-q"] + extra, {0: 1.0})
    check(js is not None and "SecondsRead" in js["statistics"] and "SecondsWrite" in js["statistics"],
          "det_%s: the JSON lacks the input/output timings" % tag)
    det[tag] = base
for ext in (".vtu", ".boundary.vtp"):
    a, b = det["lz4a"] + ext, det["lz4b"] + ext
    check(open(a, "rb").read() == open(b, "rb").read(), "two runs wrote different bytes: %s %s" % (a, b))
    ref = file_arrays(a)
    check(not any(k.startswith("field:Seconds") for k in ref),
          "%s holds timings: %s" % (a, sorted(k for k in ref if k.startswith("field:Seconds"))))
    with open(a, "rb") as f:
        raw = f.read()
    check(b'format="appended"' in raw[:4096] and b'compressor="vtkLZ4DataCompressor"' in raw[:4096]
          and b'<AppendedData encoding="raw">' in raw, "%s is not appended raw LZ4" % a)
    for tag in ("zlib", "none"):
        other = file_arrays(det[tag] + ext)
        check(sorted(other) == sorted(ref), "%s%s arrays %s vs %s" % (tag, ext, sorted(other), sorted(ref)))
        for k in ref:
            check(k in other and np.array_equal(ref[k], other[k]), "%s%s: %s differs from lz4" % (tag, ext, k))
run([cube, "--compress", "bzip"], code=2, what="bad --compress")

# --- progress bar on a terminal ---------------------------------------------------------
master, slave = pty.openpty()
proc = subprocess.Popen([args.fragmesh, cube, "-o", os.path.join(S, "tty.vtu")], cwd=S,
                        stdout=subprocess.DEVNULL, stderr=slave)
os.close(slave)
seen = b""
while True:
    try:
        chunk = os.read(master, 4096)
    except OSError:
        break
    if not chunk:
        break
    seen += chunk
proc.wait(timeout=600)
os.close(master)
text = seen.decode(errors="replace")
check(proc.returncode == 0, "tty run exit %d" % proc.returncode)
check(re.search(r"\r\[[# ]+\] +\d+%", text) is not None and " s" in text,
      "no progress bar on a terminal: %r" % text[-300:])

fmtest.finish("test_cli")
