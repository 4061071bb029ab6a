"""Small helpers shared by the Data/ generator scripts: a fragment-model builder that
merges exactly equal points, orients and labels triangles from a region function, and
writes the .vtp (the layout of shared/data/README.md section 1.1) and the .json sidecar.

numpy and the standard library only; run with /usr/bin/python3.
"""
import json
import math
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def lerp(a, b, t):
    """a + t (b - a) that returns a and b exactly at t = 0 and t = 1, so that the nodes
    two surfaces share come out bit-identical from either side."""
    if t == 0.0:
        return a
    if t == 1.0:
        return b
    return (1.0 - t) * a + t * b


class Model:
    """Points merged by exact coordinates, triangles with fragment and side regions."""

    def __init__(self):
        self.points = []
        self.index = {}
        self.tris = []       # [i, j, k]
        self.frag = []
        self.rpos = []
        self.rneg = []

    def point(self, p):
        key = (float(p[0]), float(p[1]), float(p[2]))
        i = self.index.get(key)
        if i is None:
            i = len(self.points)
            self.index[key] = i
            self.points.append(key)
        return i

    def add(self, tri, fragment, rpos, rneg):
        """Adds one triangle (three point indices, right-hand-rule normal towards rpos)."""
        self.tris.append(list(tri))
        self.frag.append(fragment)
        self.rpos.append(rpos)
        self.rneg.append(rneg)

    def add_polygon_fan(self, poly, fragment, rpos, rneg):
        """A convex planar polygon (point indices, counter-clockwise seen from rpos) as a fan."""
        for k in range(1, len(poly) - 1):
            self.add([poly[0], poly[k], poly[k + 1]], fragment, rpos, rneg)

    def add_oriented(self, tri, direction, rpos, rneg, surface, frag_of):
        """Adds a triangle of the named surface, turned so that its normal has a positive
        component along direction (a surface that is a graph over that direction thus comes
        out coherently oriented); rpos is the region on the direction's side. The fragment
        is frag_of[(surface, rpos, rneg)], allocated in order of first appearance."""
        P = np.array([self.points[i] for i in tri])
        n = np.cross(P[1] - P[0], P[2] - P[0])
        d = float(np.dot(n, direction))
        if d == 0.0:
            raise ValueError('triangle of %s is edge-on to its direction' % surface)
        if d < 0:
            tri = [tri[0], tri[2], tri[1]]
        key = (surface, rpos, rneg)
        if key not in frag_of:
            frag_of[key] = len(frag_of)
        self.add(tri, frag_of[key], rpos, rneg)

    def arrays(self):
        return (np.array(self.points, dtype=np.float64),
                np.array(self.tris, dtype=np.int64).reshape(-1, 3),
                np.array(self.frag, dtype=np.int64), np.array(self.rpos, dtype=np.int64),
                np.array(self.rneg, dtype=np.int64))


def region_volumes(P, T, rpos, rneg, nregions):
    """V_r by the divergence theorem (shared/data/README.md 1.2), bbox centre subtracted,
    summed with math.fsum."""
    c = 0.5 * (P.min(axis=0) + P.max(axis=0))
    Q = P - c
    terms = [[] for _ in range(nregions)]
    for t, rp, rn in zip(T, rpos, rneg):
        if rp == rn:
            continue
        d = float(np.dot(Q[t[0]], np.cross(Q[t[1]], Q[t[2]]))) / 6.0
        if rn >= 0:
            terms[rn].append(d)
        if rp >= 0:
            terms[rp].append(-d)
    return [math.fsum(x) for x in terms]


def closed(T, rpos, rneg, nregions):
    """Every region boundary (dangling triangles counted from both sides) and the exterior
    surface use each edge an even number of times."""
    def even(tris):
        count = {}
        for t in tris:
            for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                k = (min(a, b), max(a, b))
                count[k] = count.get(k, 0) + 1
        return all(v % 2 == 0 for v in count.values())
    for r in range(nregions):
        tris = []
        for t, rp, rn in zip(T, rpos, rneg):
            if rp == r and rn == r:
                tris += [t, t]
            elif rp == r or rn == r:
                tris.append(t)
        if not even(tris):
            return False
    return even([t for t, rp, rn in zip(T, rpos, rneg) if rp == -1 or rn == -1])


def write(name, model, kind, notes, script, region_names=None):
    """Writes Data/NAME.vtp and Data/NAME.json; returns the sidecar dict."""
    P, T, frag, rpos, rneg = model.arrays()
    nregions = int(max(rpos.max(), rneg.max())) + 1
    nfrag = int(frag.max()) + 1
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">',
             '  <PolyData>',
             '    <Piece NumberOfPoints="%d" NumberOfVerts="0" NumberOfLines="0" '
             'NumberOfStrips="0" NumberOfPolys="%d">' % (len(P), len(T)),
             '      <Points>',
             '        <DataArray type="Float64" Name="Points" NumberOfComponents="3" '
             'format="ascii">']
    lines += ['%r %r %r' % (float(p[0]), float(p[1]), float(p[2])) for p in P]
    lines += ['        </DataArray>', '      </Points>', '      <CellData Scalars="FragmentId">']

    def int_array(name_, type_, values):
        out = ['        <DataArray type="%s" Name="%s" format="ascii">' % (type_, name_)]
        vals = [str(int(v)) for v in values]
        out += [' '.join(vals[k:k + 20]) for k in range(0, len(vals), 20)]
        out.append('        </DataArray>')
        return out
    lines += int_array('FragmentId', 'Int32', frag)
    lines += int_array('RegionPositive', 'Int32', rpos)
    lines += int_array('RegionNegative', 'Int32', rneg)
    lines += ['      </CellData>', '      <Polys>',
              '        <DataArray type="Int64" Name="connectivity" format="ascii">']
    lines += ['%d %d %d' % tuple(t) for t in T]
    lines.append('        </DataArray>')
    lines += int_array('offsets', 'Int64', [3 * (k + 1) for k in range(len(T))])
    lines += ['      </Polys>', '    </Piece>', '  </PolyData>', '</VTKFile>']
    with open(os.path.join(HERE, name + '.vtp'), 'w') as fh:
        fh.write('\n'.join(lines) + '\n')
    side = {
        'source': 'fragmesh Data/, generated by Data/%s (CC0)' % script,
        'kind': kind,
        'n_points': int(len(P)),
        'n_triangles': int(len(T)),
        'n_fragments': nfrag,
        'n_regions': nregions,
        'region_volumes': region_volumes(P, T, rpos, rneg, nregions),
        'closed': closed(T, rpos, rneg, nregions),
        'notes': notes,
    }
    if region_names is not None:
        side['region_names'] = region_names
    with open(os.path.join(HERE, name + '.json'), 'w') as fh:
        json.dump(side, fh, indent=2)
        fh.write('\n')
    return side


def icosphere(subdivisions):
    """Unit icosphere: (list of unit vectors, list of outward-oriented triangles)."""
    t = (1.0 + math.sqrt(5.0)) / 2.0
    V = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    V = [np.array(v, dtype=float) / math.sqrt(1 + t * t) for v in V]
    F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        mid = {}

        def m(a, b):
            k = (min(a, b), max(a, b))
            if k not in mid:
                v = V[a] + V[b]
                V.append(v / np.linalg.norm(v))
                mid[k] = len(V) - 1
            return mid[k]
        G = []
        for a, b, c in F:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            G += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        F = G
    return V, F


def ear_clip(uv):
    """Triangulates a simple polygon given by its 2D vertices (counter-clockwise) by ear
    clipping, choosing at each step the ear with the largest smallest angle. Vertices on
    straight runs (collinear neighbours) are never clipped as ears, so no sliver of zero
    area is made. Returns triangles as index triples into uv, counter-clockwise."""
    n = len(uv)
    P = [np.array(p, dtype=float) for p in uv]
    scale = max(np.ptp(np.array(uv), axis=0))
    min_cross = 1e-9 * scale * scale
    area2 = sum(P[i][0] * P[(i + 1) % n][1] - P[(i + 1) % n][0] * P[i][1] for i in range(n))
    if area2 <= 0:
        raise ValueError('polygon is not counter-clockwise')

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def min_angle(a, b, c):
        out = math.pi
        for p, q, r in ((a, b, c), (b, c, a), (c, a, b)):
            u, v = q - p, r - p
            cosv = np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))
            out = min(out, math.acos(max(-1.0, min(1.0, cosv))))
        return out

    ring = list(range(n))
    tris = []
    while len(ring) > 3:
        best = None
        m = len(ring)
        for s in range(m):
            i, j, k = ring[s - 1], ring[s], ring[(s + 1) % m]
            if cross(P[i], P[j], P[k]) <= min_cross:
                continue
            blocked = False
            for q in ring:
                if q in (i, j, k):
                    continue
                # closed triangle: a vertex on the new diagonal blocks the ear as well
                if (cross(P[i], P[j], P[q]) >= 0 and cross(P[j], P[k], P[q]) >= 0
                        and cross(P[k], P[i], P[q]) >= 0):
                    blocked = True
                    break
            if blocked:
                continue
            a = min_angle(P[i], P[j], P[k])
            if best is None or a > best[0]:
                best = (a, s)
        if best is None:
            raise ValueError('ear clipping found no ear')
        s = best[1]
        m = len(ring)
        tris.append((ring[s - 1], ring[s], ring[(s + 1) % m]))
        del ring[s]
    if cross(P[ring[0]], P[ring[1]], P[ring[2]]) <= min_cross:
        raise ValueError('ear clipping left a degenerate last triangle')
    tris.append(tuple(ring))
    return tris


def delaunay_flips(uv, tris):
    """Lawson flips of the interior edges of a 2D triangulation (counter-clockwise index
    triples into uv) until every interior edge is locally Delaunay: the constrained
    Delaunay triangulation of the polygon, which avoids ear clipping's slivers."""
    P = [np.array(p, dtype=float) for p in uv]
    tris = [list(t) for t in tris]

    def in_circle(a, b, c, d):
        m = np.array([[P[q][0] - P[d][0], P[q][1] - P[d][1],
                       (P[q][0] - P[d][0]) ** 2 + (P[q][1] - P[d][1]) ** 2] for q in (a, b, c)])
        return np.linalg.det(m)

    def cross(o, a, b):
        return (P[a][0] - P[o][0]) * (P[b][1] - P[o][1]) - (P[a][1] - P[o][1]) * (P[b][0] - P[o][0])

    changed = True
    while changed:
        changed = False
        owner = {}
        for ti, t in enumerate(tris):
            for e in range(3):
                owner[(t[e], t[(e + 1) % 3])] = ti
        for (a, b), ti in list(owner.items()):
            tj = owner.get((b, a))
            if tj is None or ti > tj:
                continue
            c = [v for v in tris[ti] if v not in (a, b)][0]
            d = [v for v in tris[tj] if v not in (a, b)][0]
            # d inside the circumcircle of (a, b, c) clearly (relative margin) and the quad
            # convex: flip ab to cd.
            scale = max(np.ptp(np.array([P[a], P[b], P[c], P[d]]), axis=0)) ** 4
            if in_circle(a, b, c, d) > 1e-12 * scale and cross(c, d, b) > 0 and cross(d, c, a) > 0:
                tris[ti] = [c, a, d]
                tris[tj] = [d, b, c]
                changed = True
                break
    return [tuple(t) for t in tris]
