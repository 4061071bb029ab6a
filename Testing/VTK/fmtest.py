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
