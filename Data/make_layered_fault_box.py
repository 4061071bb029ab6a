"""layered_fault_box: a 1000 x 1000 x 400 m box (z up, 0..400) with three layers separated
by two gently folded horizons and one planar fault crossing the whole box; the horizons are
offset across the fault (the east block is thrown down by THROW), so there are 6 regions.

Every surface is built from the same node functions, so the nodes two surfaces share (the
fault/horizon intersection curves, the box edges, the horizon traces on the box sides) come
out bit-identical and the triangulation is conforming. The fault/horizon intersections are
solved to full double precision on each y slice. The south and north sides (y = 0, 1000)
are triangulated in 2D by ear clipping of each region's cross-section.

Regions: 3 * block + layer, block 0 = west of the fault (footwall side x < XF(z)), 1 = east,
layer 0 = bottom. Run: /usr/bin/python3 Data/make_layered_fault_box.py
"""
import math
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep Data/ free of __pycache__
import fmdata  # noqa: E402

LX, LY, LZ = 1000.0, 1000.0, 400.0
NX, NY = 8, 8            # horizon / top / bottom columns per block, slices along y
BASE = (140.0, 270.0)    # mean horizon depths (west block)
FOLD = 12.0              # fold amplitude (m)
THROW = 40.0             # the east block's horizons are this much lower
GAP = 50.0               # target node spacing along the fault and the west/east sides


def xf(z):
    """The fault plane: x = 440 + 0.4 z (dip about 68 degrees towards -x, strike along y)."""
    return 440.0 + 0.4 * z


def horizon(i, x, y, block):
    return (BASE[i] + FOLD * math.sin(math.pi * x / LX) * math.cos(math.pi * y / LY)
            - (THROW if block == 1 else 0.0))


Y = [fmdata.lerp(0.0, LY, j / NY) for j in range(NY + 1)]
T = [k / NX for k in range(NX + 1)]
_zint = {}


def z_intersection(i, block, j):
    """z where horizon i of the block meets the fault on slice j (bisection to the last bit)."""
    key = (i, block, j)
    if key not in _zint:
        def g(z):
            return horizon(i, xf(z), Y[j], block) - z
        lo, hi = 0.0, LZ
        assert g(lo) > 0 > g(hi)
        while True:
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            if g(mid) > 0:
                lo = mid
            else:
                hi = mid
        _zint[key] = lo
    return _zint[key]


def horizon_node(i, block, j, k):
    zi = z_intersection(i, block, j)
    xi = xf(zi)
    if block == 0:
        if k == NX:
            return (xi, Y[j], zi)
        x = fmdata.lerp(0.0, xi, T[k])
    else:
        if k == 0:
            return (xi, Y[j], zi)
        x = fmdata.lerp(xi, LX, T[k])
    return (x, Y[j], horizon(i, x, Y[j], block))


def flat_node(block, j, k, z):
    """Nodes of the bottom (z = 0) and top (z = LZ) faces."""
    x = fmdata.lerp(0.0, xf(z), T[k]) if block == 0 else fmdata.lerp(xf(z), LX, T[k])
    return (x, Y[j], z)


def subdivide(levels, counts):
    """The values of levels with counts[g] - 1 extra values evenly inside gap g, plus the
    index of each level in the result."""
    out, where = [levels[0]], [0]
    for g in range(len(levels) - 1):
        for s in range(1, counts[g]):
            out.append(fmdata.lerp(levels[g], levels[g + 1], s / counts[g]))
        out.append(levels[g + 1])
        where.append(len(out) - 1)
    return out, where


def gap_counts(levels):
    return [max(1, round((levels[g + 1] - levels[g]) / GAP)) for g in range(len(levels) - 1)]


def fault_levels(j):
    """z levels where something meets the fault on slice j, bottom to top, with their
    (west layer, east layer) just above each level."""
    return [0.0, z_intersection(0, 1, j), z_intersection(0, 0, j), z_intersection(1, 1, j),
            z_intersection(1, 0, j), LZ]


FAULT_LAYERS = [(0, 0), (0, 1), (1, 1), (1, 2), (2, 2)]   # (west, east) per fault gap


def side_levels(block, j):
    x = 0.0 if block == 0 else LX
    return [0.0, horizon(0, x, Y[j], block), horizon(1, x, Y[j], block), LZ]


FAULT_COUNTS = gap_counts(fault_levels(0))
SIDE_COUNTS = [gap_counts(side_levels(b, 0)) for b in (0, 1)]


def fault_nodes(j):
    zs, where = subdivide(fault_levels(j), FAULT_COUNTS)
    return [(xf(z), Y[j], z) for z in zs], where


def side_nodes(block, j):
    x = 0.0 if block == 0 else LX
    zs, where = subdivide(side_levels(block, j), SIDE_COUNTS[block])
    return [(x, Y[j], z) for z in zs], where


def build():
    m = fmdata.Model()
    frag_of = {}

    def strip(grid, direction, labels, surface):
        """Quads between consecutive slices of node rows grid[j][k]; labels(k) gives the
        (rpos, rneg) of the quads between nodes k and k + 1."""
        for j in range(NY):
            a, b = grid[j], grid[j + 1]
            for k in range(len(a) - 1):
                p00, p01 = m.point(a[k]), m.point(a[k + 1])
                p10, p11 = m.point(b[k]), m.point(b[k + 1])
                rp, rn = labels(k)
                if (j + k) % 2 == 0:
                    quads = ([p00, p10, p11], [p00, p11, p01])
                else:
                    quads = ([p00, p10, p01], [p10, p11, p01])
                for t in quads:
                    m.add_oriented(t, direction, rp, rn, surface, frag_of)

    up = np.array([0.0, 0.0, 1.0])
    for i in range(2):
        for b in range(2):
            grid = [[horizon_node(i, b, j, k) for k in range(NX + 1)] for j in range(NY + 1)]
            strip(grid, up, lambda k, i=i, b=b: (3 * b + i + 1, 3 * b + i),
                  'horizon%d_%s' % (i, 'WE'[b]))
    for b in range(2):
        bottom = [[flat_node(b, j, k, 0.0) for k in range(NX + 1)] for j in range(NY + 1)]
        strip(bottom, up, lambda k, b=b: (3 * b, -1), 'bottom_%s' % 'WE'[b])
        top = [[flat_node(b, j, k, LZ) for k in range(NX + 1)] for j in range(NY + 1)]
        strip(top, up, lambda k, b=b: (-1, 3 * b + 2), 'top_%s' % 'WE'[b])

    rows = [fault_nodes(j) for j in range(NY + 1)]
    where = rows[0][1]

    def fault_labels(k):
        g = max(q for q in range(len(where) - 1) if where[q] <= k)
        w, e = FAULT_LAYERS[g]
        return (3 + e, w)
    strip([r[0] for r in rows], np.array([1.0, 0.0, -0.4]), fault_labels, 'fault')

    for b, direction in ((0, np.array([1.0, 0.0, 0.0])), (1, np.array([1.0, 0.0, 0.0]))):
        rows_b = [side_nodes(b, j) for j in range(NY + 1)]
        wb = rows_b[0][1]

        def side_labels(k, b=b, wb=wb):
            layer = max(q for q in range(len(wb) - 1) if wb[q] <= k)
            r = 3 * b + layer
            return (r, -1) if b == 0 else (-1, r)
        strip([r[0] for r in rows_b], direction, side_labels, 'side_%s' % 'WE'[b])

    # South (y = 0) and north (y = LY) sides: each region's cross-section, counter-clockwise
    # in (x, z), ear-clipped.
    for j, name in ((0, 'south'), (NY, 'north')):
        fnodes, fwhere = fault_nodes(j)
        snodes = [side_nodes(b, j) for b in range(2)]
        wlevel = [fwhere[0], fwhere[2], fwhere[4], fwhere[5]]   # bottom, L0, L1, top
        elevel = [fwhere[0], fwhere[1], fwhere[3], fwhere[5]]   # bottom, R0, R1, top
        for b in range(2):
            for layer in range(3):
                if layer == 0:
                    low = [flat_node(b, j, k, 0.0) for k in range(NX + 1)]
                else:
                    low = [horizon_node(layer - 1, b, j, k) for k in range(NX + 1)]
                if layer == 2:
                    high = [flat_node(b, j, k, LZ) for k in range(NX + 1)]
                else:
                    high = [horizon_node(layer, b, j, k) for k in range(NX + 1)]
                side, sw = snodes[b]
                side_part = side[sw[layer]:sw[layer + 1] + 1]
                if b == 0:
                    fpart = fnodes[wlevel[layer]:wlevel[layer + 1] + 1]
                    poly = low + fpart[1:-1] + high[::-1] + side_part[::-1][1:-1]
                else:
                    fpart = fnodes[elevel[layer]:elevel[layer + 1] + 1]
                    poly = low + side_part[1:-1] + high[::-1] + fpart[::-1][1:-1]
                idx = [m.point(p) for p in poly]
                assert len(set(idx)) == len(idx)
                uv = [(p[0], p[2]) for p in poly]
                r = 3 * b + layer
                rp, rn = (r, -1) if j == 0 else (-1, r)
                for t in fmdata.delaunay_flips(uv, fmdata.ear_clip(uv)):
                    m.add_oriented([idx[t[0]], idx[t[1]], idx[t[2]]],
                                   np.array([0.0, 1.0, 0.0]), rp, rn, '%s' % name, frag_of)
    return m


def main():
    m = build()
    names = ['%s_%s' % (block, layer) for block in ('west', 'east')
             for layer in ('bottom', 'middle', 'top')]
    side = fmdata.write(
        'layered_fault_box', m, 'multi-region',
        'A 1000 x 1000 x 400 m box (z = 0..400) with two gently folded horizons (mean z 140 and '
        '270 m, fold amplitude %g m) and one planar fault x = 440 + 0.4 z crossing the whole box '
        '(strike along y); the east block is thrown down by %g m, so the horizons are offset '
        'across the fault: 6 regions (3 layers x 2 fault blocks, region = 3 * block + layer). '
        'Conforming: the fault/horizon intersections are solved on each of %d y slices and '
        'shared by the fault, horizon and side triangles; non-manifold edges where horizons '
        'meet the fault and the box sides. The CLI default model.' % (FOLD, THROW, NY + 1),
        'make_layered_fault_box.py', region_names=names)
    print('layered_fault_box: %d points, %d triangles, %d fragments, %d regions, volumes %s'
          % (side['n_points'], side['n_triangles'], side['n_fragments'], side['n_regions'],
             side['region_volumes']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
