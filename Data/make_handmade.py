"""The small hand-made models of issue 3, for the CLI and filter tests:
cube, two_cubes, box_cut_by_plane, box_dangling_square, schonhardt, nested_cubes, three_fins.
Planar polygons are written as fans of triangles (the encoding has triangles only).
The same geometry is built in C by Testing/Core/pending_recovery_handmade.c.
Run: /usr/bin/python3 Data/make_handmade.py
"""
import math
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep Data/ free of __pycache__
import fmdata  # noqa: E402


def box_corners(lo, hi):
    return [np.array([(hi if (k >> a) & 1 else lo)[a] for a in range(3)], dtype=float)
            for k in range(8)]


class Builder:
    def __init__(self):
        self.m = fmdata.Model()
        self.frag = 0

    def face(self, pts, rpos, rneg, inside, fragment=None):
        """A convex planar polygon (points in boundary order), turned so that its normal
        points away from `inside`, a point of the region on the negative side rneg."""
        P = [np.array(p, dtype=float) for p in pts]
        n = sum(np.cross(P[k], P[(k + 1) % len(P)]) for k in range(len(P)))
        c = sum(P) / len(P)
        if np.dot(n, c - np.asarray(inside, dtype=float)) < 0:
            P = P[::-1]
        idx = [self.m.point(p) for p in P]
        if fragment is None:
            fragment = self.frag
            self.frag += 1
        self.m.add_polygon_fan(idx, fragment, rpos, rneg)

    def box(self, lo, hi, rpos_out, rneg_in, inside=None):
        """The 6 sides of an axis-aligned box, normals pointing out of it."""
        lo, hi = np.array(lo, float), np.array(hi, float)
        inside = (lo + hi) / 2 if inside is None else inside
        C = box_corners(lo, hi)
        for axis in range(3):
            for side in (0, 1):
                quad = [k for k in range(8) if ((k >> axis) & 1) == side]
                a, b = [q for q in range(3) if q != axis]
                # boundary order around the quad
                order = sorted(quad, key=lambda k: math.atan2(
                    C[k][b] - inside[b], C[k][a] - inside[a]))
                self.face([C[k] for k in order], rpos_out, rneg_in, inside)


def cube():
    b = Builder()
    b.box((0, 0, 0), (1, 1, 1), -1, 0)
    return b.m, 'single-region', 'The unit cube [0,1]^3, 6 fragments (one per side).'


def two_cubes():
    b = Builder()
    lo0, hi0, lo1, hi1 = (0, 0, 0), (1, 1, 1), (1, 0, 0), (2, 1, 1)
    C0, C1 = box_corners(np.array(lo0, float), np.array(hi0, float)), \
        box_corners(np.array(lo1, float), np.array(hi1, float))
    i0, i1 = np.array([0.5, 0.5, 0.5]), np.array([1.5, 0.5, 0.5])
    for C, inside, r in ((C0, i0, 0), (C1, i1, 1)):
        for axis in range(3):
            for side in (0, 1):
                if axis == 0 and ((r == 0 and side == 1) or (r == 1 and side == 0)):
                    continue   # the shared face x = 1, added once below
                quad = [C[k] for k in range(8) if ((k >> axis) & 1) == side]
                a, c = [q for q in range(3) if q != axis]
                quad.sort(key=lambda p: math.atan2(p[c] - inside[c], p[a] - inside[a]))
                b.face(quad, -1, r, inside)
    shared = [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)]
    b.face(shared, 1, 0, i0)   # normal +x, towards region 1
    return b.m, 'multi-region', 'Two unit cubes sharing the face x = 1: region 0 = [0,1]^3, ' \
        'region 1 = [1,2]x[0,1]^2; the shared face is one interface fragment.'


# box [0,2]x[0,1]x[0,1] cut by the plane x = CUT0 + (CUT1 - CUT0) z
CUT0, CUT1 = 0.8, 1.2


def box_cut_by_plane():
    b = Builder()
    w = [np.array(p, float) for p in
         [(0, 0, 0), (CUT0, 0, 0), (CUT1, 0, 1), (0, 0, 1)]]
    iw, ie = np.array([0.4, 0.5, 0.5]), np.array([1.6, 0.5, 0.5])
    ywest = lambda y: [np.array([p[0], y, p[2]]) for p in w]
    yeast = lambda y: [np.array(p, float) for p in
                       [(CUT0, y, 0), (2, y, 0), (2, y, 1), (CUT1, y, 1)]]
    for y in (0.0, 1.0):
        b.face(ywest(y), -1, 0, iw)
        b.face(yeast(y), -1, 1, ie)
    b.face([(0, 0, 0), (CUT0, 0, 0), (CUT0, 1, 0), (0, 1, 0)], -1, 0, iw)      # bottom west
    b.face([(CUT0, 0, 0), (2, 0, 0), (2, 1, 0), (CUT0, 1, 0)], -1, 1, ie)      # bottom east
    b.face([(0, 0, 1), (CUT1, 0, 1), (CUT1, 1, 1), (0, 1, 1)], -1, 0, iw)      # top west
    b.face([(CUT1, 0, 1), (2, 0, 1), (2, 1, 1), (CUT1, 1, 1)], -1, 1, ie)      # top east
    b.face([(0, 0, 0), (0, 1, 0), (0, 1, 1), (0, 0, 1)], -1, 0, iw)            # x = 0
    b.face([(2, 0, 0), (2, 1, 0), (2, 1, 1), (2, 0, 1)], -1, 1, ie)            # x = 2
    b.face([(CUT0, 0, 0), (CUT0, 1, 0), (CUT1, 1, 1), (CUT1, 0, 1)], 1, 0, iw)  # the cut
    return b.m, 'multi-region', 'The box [0,2]x[0,1]x[0,1] cut by the inclined plane ' \
        'x = %g + %g z into region 0 (west) and region 1 (east); side faces are convex ' \
        'polygons written as fans.' % (CUT0, CUT1 - CUT0)


def box_dangling_square():
    b = Builder()
    b.box((0, 0, 0), (2, 2, 2), -1, 0)
    sq = [(0.5, 0.5, 1.0), (1.5, 0.5, 1.0), (1.5, 1.5, 1.0), (0.5, 1.5, 1.0)]
    b.face(sq, 0, 0, (1.0, 1.0, 0.0))
    return b.m, 'dangling', 'The box [0,2]^3 (region 0) with the dangling square ' \
        '[0.5,1.5]^2 x {1} inside it, touching no box face (region 0 on both sides).'


TWIST = math.radians(30.0)


def schonhardt_geometry():
    """Schonhardt's twisted prism: bottom triangle at z = 0, the top one turned by TWIST at
    z = 1; each side quad split along the diagonal that makes it reflex (so the polyhedron has
    no tetrahedralization without Steiner points). Returns (points, outward triangles)."""
    A = [np.array([math.cos(2 * math.pi * i / 3), math.sin(2 * math.pi * i / 3), 0.0])
         for i in range(3)]
    B = [np.array([math.cos(2 * math.pi * i / 3 + TWIST), math.sin(2 * math.pi * i / 3 + TWIST),
                   1.0]) for i in range(3)]
    P = A + B
    tris = [(0, 2, 1), (3, 4, 5)]          # bottom (normal -z), top (normal +z)
    for i in range(3):
        a0, a1, b0, b1 = i, (i + 1) % 3, 3 + i, 3 + (i + 1) % 3
        # choice 1: diagonal a0-b1; choice 2: diagonal a1-b0 (triangles outward for a
        # quad a0 a1 b1 b0 seen from outside counter-clockwise)
        for t1, t2, far in (((a0, a1, b1), (a0, b1, b0), b0), ((a0, a1, b0), (a1, b1, b0), b1)):
            p = [P[k] for k in t1]
            n = np.cross(p[1] - p[0], p[2] - p[0])
            if np.dot(n, P[far] - p[0]) > 0:    # far vertex outside t1's plane: reflex
                tris += [t1, t2]
                break
        else:
            raise ValueError('no reflex diagonal on side %d' % i)
    return P, tris


def schonhardt():
    b = Builder()
    P, tris = schonhardt_geometry()
    idx = [b.m.point(p) for p in P]
    for t in tris:
        b.m.add([idx[k] for k in t], 0, -1, 0)
    return b.m, 'single-region', "Schonhardt's twisted prism (unit triangles at z = 0 and 1, " \
        'the top turned by 30 degrees, side quads split along their reflex diagonals): it has ' \
        'no tetrahedralization without Steiner points.'


def nested_cubes():
    b = Builder()
    b.box((0, 0, 0), (3, 3, 3), -1, 1, inside=np.array([0.5, 0.5, 0.5]))
    b.box((1, 1, 1), (2, 2, 2), 1, 0)
    return b.m, 'multi-region', 'The cube [0,3]^3 with the cube [1,2]^3 inside it: region 0 ' \
        'is the inner cube, region 1 the shell around it (a region with a cavity).'


def three_fins():
    """A bipyramid with apexes a = (0,0,-1), b = (0,0,1) and an equator of 3 points at radius
    0.5 around the axis, split by three fins (a, b, c_i) into 3 tet regions. Every sphere
    through a and b contains an equator point, so the input edge ab is not Delaunay."""
    b = Builder()
    a, t = np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0])
    C = [np.array([0.5 * math.cos(2 * math.pi * i / 3 + 0.1),
                   0.5 * math.sin(2 * math.pi * i / 3 + 0.1), 0.0]) for i in range(3)]
    inside = [(a + t + C[i] + C[(i + 1) % 3]) / 4 for i in range(3)]
    for i in range(3):
        j = (i + 1) % 3
        b.face([a, C[i], C[j]], -1, i, inside[i])
        b.face([t, C[i], C[j]], -1, i, inside[i])
        # fin through c_j between region i and region j
        b.face([a, t, C[j]], j, i, inside[i])
    return b.m, 'multi-region', 'Three tetrahedra (a, b, c_i, c_i+1) around the axis ' \
        'a = (0,0,-1), b = (0,0,1), equator points at radius 0.5: every sphere through a and b ' \
        'contains an equator point, so the input edge ab and the three fins are missing ' \
        'from the Delaunay tetrahedralization of the 5 points.'


MODELS = [cube, two_cubes, box_cut_by_plane, box_dangling_square, schonhardt, nested_cubes,
          three_fins]


def main():
    for make in MODELS:
        m, kind, notes = make()
        side = fmdata.write(make.__name__, m, kind, notes, 'make_handmade.py')
        print('%s: %d points, %d triangles, %d fragments, volumes %s'
              % (make.__name__, side['n_points'], side['n_triangles'], side['n_fragments'],
                 side['region_volumes']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
