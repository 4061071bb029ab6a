"""Shared helpers of the Python tests of the VTK face (run with /usr/bin/python3).

Every expected value is computed here from the input (numpy), never taken from fragmesh.
"""
import argparse
import json
import math
import os
import shutil
import sys

import numpy as np

FAILURES = []


def check(condition, message):
    if not condition:
        FAILURES.append(message)
        print("FAIL:", message, flush=True)
    return condition


def finish(name):
    if FAILURES:
        print("%s: %d failure(s)" % (name, len(FAILURES)))
        sys.exit(1)
    print("%s: ok" % name)
    sys.exit(0)


def arguments(extra=None):
    p = argparse.ArgumentParser()
    p.add_argument("--data", required=True)
    p.add_argument("--scratch", required=True)
    p.add_argument("--xml")
    p.add_argument("--exodus", default="OFF")
    p.add_argument("--fragmesh")
    p.add_argument("--plugin")
    p.add_argument("--readers", default="")
    if extra:
        extra(p)
    args = p.parse_args()
    shutil.rmtree(args.scratch, ignore_errors=True)
    os.makedirs(args.scratch)
    args.exodus = args.exodus.upper() in ("ON", "1", "TRUE", "YES")
    args.readers = [r for r in args.readers.split(",") if r]
    return args


def data_models(data_dir):
    """(name, vtp path, sidecar dict) of every Data/ model that has a sidecar."""
    out = []
    for name in sorted(os.listdir(data_dir)):
        if name.endswith(".vtp"):
            sidecar = os.path.join(data_dir, name[:-4] + ".json")
            if os.path.exists(sidecar):
                with open(sidecar) as f:
                    out.append((name[:-4], os.path.join(data_dir, name), json.load(f)))
    return out


def vtk_points(dataset):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    return vtk_to_numpy(dataset.GetPoints().GetData()).astype(float)


def cell_array(dataset, name):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    a = dataset.GetCellData().GetArray(name)
    return None if a is None else vtk_to_numpy(a)


def point_array(dataset, name):
    """A point-data array as numpy (tuples as rows), None when absent."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    a = dataset.GetPointData().GetArray(name)
    return None if a is None else vtk_to_numpy(a)


def cells(dataset, size):
    """Connectivity of a data set whose cells all have `size` points, as an (n, size) array."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    if dataset.IsA("vtkPolyData"):
        conn = vtk_to_numpy(dataset.GetPolys().GetConnectivityArray())
    else:
        conn = vtk_to_numpy(dataset.GetCells().GetConnectivityArray())
    return conn.reshape(-1, size).astype(np.int64)


def divergence_volumes(points, triangles, positive, negative):
    """V_r of shared/data/README.md 1.2, with math.fsum."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    p = points - (lo + hi) / 2
    det = np.einsum("ij,ij->i", p[triangles[:, 0]],
                    np.cross(p[triangles[:, 1]], p[triangles[:, 2]])) / 6.0
    volumes = {}
    for d, pos, neg in zip(det, positive, negative):
        if pos == neg:
            continue
        if neg >= 0:
            volumes.setdefault(int(neg), []).append(d)
        if pos >= 0:
            volumes.setdefault(int(pos), []).append(-d)
    return {r: math.fsum(v) for r, v in volumes.items()}


def tet_volumes(points, tets, region):
    a, b, c, d = (points[tets[:, i]] for i in range(4))
    vol = np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a)) / 6.0
    return {int(r): math.fsum(vol[region == r]) for r in np.unique(region)}, vol


def dihedral_range(points, tets):
    """Per tet its smallest and largest dihedral angle in degrees: at each edge, the angle
    between the other two vertices projected onto the plane normal to the edge."""
    lo, hi = np.full(len(tets), 180.0), np.zeros(len(tets))
    for a, b, c, d in ((0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2),
                       (2, 3, 0, 1)):
        pa, pb = points[tets[:, a]], points[tets[:, b]]
        axis = (pb - pa) / np.linalg.norm(pb - pa, axis=1)[:, None]
        u, w = points[tets[:, c]] - pa, points[tets[:, d]] - pa
        u = u - np.einsum("ij,ij->i", u, axis)[:, None] * axis
        w = w - np.einsum("ij,ij->i", w, axis)[:, None] * axis
        ang = np.degrees(np.arctan2(np.linalg.norm(np.cross(u, w), axis=1),
                                    np.einsum("ij,ij->i", u, w)))
        lo, hi = np.minimum(lo, ang), np.maximum(hi, ang)
    return lo, hi


def field_value(dataset, name):
    """The first value of a field-data array, None when absent."""
    a = dataset.GetFieldData().GetArray(name)
    return None if a is None else a.GetTuple1(0)


def near(a, b, rel=1e-9):
    return abs(a - b) <= rel * max(1.0, abs(a), abs(b))


def read_vtp(path):
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def model_volumes(polydata):
    return divergence_volumes(vtk_points(polydata), cells(polydata, 3),
                              cell_array(polydata, "RegionPositive"),
                              cell_array(polydata, "RegionNegative"))


def write_off_cube(path, size=1.0):
    """A closed cube as OFF (outward quads split into triangles): volume size^3."""
    v = [(x, y, z) for z in (0, size) for y in (0, size) for x in (0, size)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    with open(path, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(v), len(tris)))
        for p in v:
            f.write("%r %r %r\n" % p)
        for t in tris:
            f.write("3 %d %d %d\n" % t)
    return v, tris


def check_pieces(name, pieces, expected):
    """The pieces of a distributed mesh, [(tets, triangles)] (vtkUnstructuredGrid, vtkPolyData
    with GlobalPointIds, GlobalCellIds), against properties computed here: the tets' global
    ids are unique over the union; a global point id means one coordinate triple in every
    piece; the union is conforming (a tet face is shared by at most two tets, and a face of
    only one is a constrained triangle); every region lies in one piece and has the input's
    volume `expected` {region: volume}; a constrained triangle is in a piece exactly when
    one of its sides is a region of that piece, with the same coordinates in each.
    Returns the union's tet count."""
    coord = {}
    gid_tets, regions_of, tri_keys = [], [], []
    volumes = {}
    for k, (tets, tris) in enumerate(pieces):
        gp, gc = point_array(tets, "GlobalPointIds"), cell_array(tets, "GlobalCellIds")
        if not check(gp is not None and gc is not None, "%s piece %d: no global ids" % (name, k)):
            return
        pts = vtk_points(tets)
        for g, p in zip(gp.tolist(), map(tuple, pts.tolist())):
            if not check(coord.setdefault(g, p) == p,
                         "%s piece %d: global point %d at %r here, %r elsewhere"
                         % (name, k, g, p, coord[g])):
                return
        t = cells(tets, 4)
        region = cell_array(tets, "RegionId")
        if region is None and len(t) == 0:  # an empty piece may lack the cell arrays
            region = np.zeros(0, dtype=np.int32)
        gid_tets.append((gc, gp[t]))
        regions_of.append(set(np.unique(region).tolist()))
        for r, v in tet_volumes(pts, t, region)[0].items():
            volumes[r] = volumes.get(r, 0.0) + v
        tp = point_array(tris, "GlobalPointIds")
        check(tp is not None and np.array_equal(tp, gp),
              "%s piece %d: the triangles' points are not the tets' points" % (name, k))
        if tris.GetNumberOfCells() == 0:
            tri_keys.append({})
            continue
        tri = np.sort(gp[cells(tris, 3)], axis=1)
        side = np.stack([cell_array(tris, "RegionPositive"), cell_array(tris, "RegionNegative")], 1)
        tri_keys.append({tuple(x): tuple(s) for x, s in zip(tri.tolist(), side.tolist())})
    for a in range(len(pieces)):
        for b in range(a + 1, len(pieces)):
            check(not (regions_of[a] & regions_of[b]), "%s: regions %s in pieces %d and %d"
                  % (name, sorted(regions_of[a] & regions_of[b]), a, b))
    cell_ids = np.concatenate([g for g, _ in gid_tets])
    check(len(np.unique(cell_ids)) == len(cell_ids),
          "%s: %d of the pieces' GlobalCellIds repeat" % (name, len(cell_ids) - len(np.unique(cell_ids))))
    for r, v in expected.items():
        check(near(volumes.get(r, 0.0), v), "%s: region %d volume %r over the pieces, input %r"
              % (name, r, volumes.get(r), v))
    # conformity of the union, by global point ids
    union = np.concatenate([t for _, t in gid_tets])
    faces = np.sort(np.concatenate([union[:, [1, 2, 3]], union[:, [0, 2, 3]], union[:, [0, 1, 3]],
                                    union[:, [0, 1, 2]]]), axis=1)
    uniq, count = np.unique(faces, axis=0, return_counts=True)
    check(count.max() <= 2, "%s: a face is shared by %d tets" % (name, count.max()))
    constrained = set().union(*[set(keys) for keys in tri_keys])
    open_faces = [tuple(f) for f in uniq[count == 1].tolist()]
    missing = [f for f in open_faces if f not in constrained]
    check(not missing, "%s: %d faces of one tet are no constrained triangle (first %s)"
          % (name, len(missing), missing[:1]))
    # each constrained triangle in exactly the pieces of its sides' regions
    all_tris = {}
    for keys in tri_keys:
        all_tris.update(keys)
    for key, (pos, neg) in all_tris.items():
        holders = {k for k, regs in enumerate(regions_of) if pos in regs or neg in regs}
        found = {k for k, keys in enumerate(tri_keys) if key in keys}
        if not check(holders == found, "%s: triangle %s (regions %d/%d) in pieces %s, expected %s"
                     % (name, key, pos, neg, sorted(found), sorted(holders))):
            break
    print("%s: %d pieces, tets %s, regions %s" % (name, len(pieces),
          [len(g) for g, _ in gid_tets], [sorted(r) for r in regions_of]), flush=True)
    return len(cell_ids)
