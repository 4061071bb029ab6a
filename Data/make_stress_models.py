"""Test models of the failure classes that shared/data does not hold: inputs whose triangles are
much larger or much thinner than the mesh around them, the cases where boundary recovery and
quality improvement have to work hardest.

- box_fine_sheets: a closed unit box of 12 large triangles around two fine dangling sheets
  0.022 apart (edges 0.0625) and a fine closed interface (an icosphere of edge ~0.05 holding
  region 1): large input faces meeting a fine mesh.
- cad_needle_slot: a CAD-like extruded profile with a filleted edge tessellated as long strips
  (triangles with angles of 0.3 degrees) and a slot 0.01 wide and 0.2 deep.
- cad_fillet_slot: an extruded profile whose thin slot (0.006 wide) opens into a fillet of
  the top face (radius 0.03, 16 strips) beside an outer fillet (radius 0.05, 40 strips): strip
  triangles 0.8 long with angles of 0.1 to 0.2 degrees meeting the slot's walls.
- twisted_extrusion: three regions of a square section extruded with a twist of 4 degrees per
  step; the side quads are not planar and are split into triangle pairs that are nearly
  coplanar.
- graded_extrusion: four regions of graded extrusion layers (thickness ratio 0.6 per step)
  whose quads are split along alternating diagonals: long thin faces meeting short edges.
- drilled_plate: a plate with 2 x 6 drilled holes (32-gons), the drilled "cheese" class.

Run with /usr/bin/python3 (numpy only). Output is deterministic.
"""
import math

import numpy as np

import fmdata

SCRIPT = 'make_stress_models.py'
EXT = -1


def orient(model, tri, direction, rpos, rneg, fragment):
    """Adds tri turned so that its normal has a positive component along direction; rpos is
    the region on that side."""
    P = np.array([model.points[i] for i in tri])
    n = np.cross(P[1] - P[0], P[2] - P[0])
    d = float(np.dot(n, direction))
    if d == 0.0:
        raise ValueError('triangle edge-on to its orientation direction')
    if d < 0:
        tri = [tri[0], tri[2], tri[1]]
    model.add(list(tri), fragment, rpos, rneg)


def box_triangles(model, lo, hi, fragment_base, inside):
    """The 6 faces of the box [lo, hi] as 2 triangles each, normals out (exterior outside)."""
    c = [[lo[0], lo[1], lo[2]], [hi[0], lo[1], lo[2]], [hi[0], hi[1], lo[2]], [lo[0], hi[1], lo[2]],
         [lo[0], lo[1], hi[2]], [hi[0], lo[1], hi[2]], [hi[0], hi[1], hi[2]], [lo[0], hi[1], hi[2]]]
    ids = [model.point(p) for p in c]
    faces = [((0, 3, 2, 1), (0, 0, -1)), ((4, 5, 6, 7), (0, 0, 1)), ((0, 1, 5, 4), (0, -1, 0)),
             ((2, 3, 7, 6), (0, 1, 0)), ((1, 2, 6, 5), (1, 0, 0)), ((0, 4, 7, 3), (-1, 0, 0))]
    for k, (q, n) in enumerate(faces):
        a, b, cc, d = (ids[i] for i in q)
        for tri in ((a, b, cc), (a, cc, d)):
            orient(model, tri, np.array(n, dtype=float), EXT, inside, fragment_base + k)


def grid_sheet(model, x0, x1, y0, y1, z, cells, fragment, region):
    """A dangling square sheet z = const as a cells x cells grid of right triangles."""
    ids = [[model.point([fmdata.lerp(x0, x1, i / cells), fmdata.lerp(y0, y1, j / cells), z])
            for j in range(cells + 1)] for i in range(cells + 1)]
    up = np.array([0.0, 0.0, 1.0])
    for i in range(cells):
        for j in range(cells):
            a, b, c, d = ids[i][j], ids[i + 1][j], ids[i + 1][j + 1], ids[i][j + 1]
            diag = (i + j) % 2 == 0
            tris = ((a, b, c), (a, c, d)) if diag else ((a, b, d), (b, c, d))
            for t in tris:
                orient(model, t, up, region, region, fragment)


def box_fine_sheets():
    m = fmdata.Model()
    box_triangles(m, [0.0, 0.0, 0.0], [1.0, 1.0, 1.0], 0, 0)
    grid_sheet(m, 0.25, 0.75, 0.25, 0.75, 0.5 - 0.011, 8, 6, 0)
    grid_sheet(m, 0.25, 0.75, 0.25, 0.75, 0.5 + 0.011, 8, 7, 0)
    V, F = fmdata.icosphere(2)
    centre = np.array([0.5, 0.5, 0.22])
    ids = [m.point(centre + 0.17 * v) for v in V]
    for a, b, c in F:
        # icosphere triangles are outward: region 1 inside, region 0 outside
        m.add([ids[a], ids[b], ids[c]], 8, 0, 1)
    return m, 'multi-region', (
        'A unit box of 12 triangles (region 0) around two dangling square sheets (8 x 8 grids, '
        'edge 0.0625) 0.022 apart at z = 0.5 -+ 0.011 and an icosphere of radius 0.17 (2 '
        'subdivisions, edge ~0.05) holding region 1: large input triangles around fine '
        'features.')


def cad_needle_slot():
    """A profile in the xz plane extruded along y: outer rectangle 1 x 0.3 whose top-left
    edge is filleted (radius 0.05, 24 segments) and a slot 0.01 wide and 0.2 deep from the
    top. The fillet strips are 0.6 long and 0.0033 wide."""
    prof = [(0.0, 0.0), (1.0, 0.0), (1.0, 0.3), (0.505, 0.3), (0.505, 0.1), (0.495, 0.1),
            (0.495, 0.3)]
    r, cx, cz = 0.05, 0.05, 0.25
    arc = [(cx + r * math.cos(math.pi / 2 + 0.5 * math.pi * k / 24),
            cz + r * math.sin(math.pi / 2 + 0.5 * math.pi * k / 24)) for k in range(25)]
    prof += arc  # from (0.05, 0.3) to (0.0, 0.25); closes to (0, 0)
    # counter-clockwise in (x, z)
    length = 0.6
    m = fmdata.Model()
    lo = [m.point([p[0], 0.0, p[1]]) for p in prof]
    hi = [m.point([p[0], length, p[1]]) for p in prof]
    n = len(prof)
    frag = 0
    for k in range(n):
        a, b = prof[k], prof[(k + 1) % n]
        out = np.array([b[1] - a[1], 0.0, -(b[0] - a[0])])  # right of a->b in (x, z): outward
        # strips: one quad per profile segment, split along one diagonal
        q = (lo[k], lo[(k + 1) % n], hi[(k + 1) % n], hi[k])
        f = frag if k < 7 else 7  # the fillet strips are one fragment
        for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
            orient(m, t, out, EXT, 0, f)
        if k < 7:
            frag += 1
    uv = [(p[0], p[1]) for p in prof]
    tris = fmdata.delaunay_flips(uv, fmdata.ear_clip(uv))
    for t in tris:
        orient(m, [lo[i] for i in t], np.array([0.0, -1.0, 0.0]), EXT, 0, 8)
        orient(m, [hi[i] for i in t], np.array([0.0, 1.0, 0.0]), EXT, 0, 9)
    return m, 'single-region', (
        'CAD-like solid: a 1 x 0.6 x 0.3 extruded profile with a filleted edge (radius 0.05, '
        '24 strips of 0.6 x 0.0033: triangle angles of 0.3 degrees) and a slot 0.01 wide and '
        '0.2 deep; end caps by ear clipping and Delaunay flips.')


def arc(cx, cz, r, a0, a1, segments):
    """The points of a circular arc in the (x, z) plane from angle a0 to a1 (radians)."""
    return [(cx + r * math.cos(a0 + (a1 - a0) * k / segments),
             cz + r * math.sin(a0 + (a1 - a0) * k / segments)) for k in range(segments + 1)]


def extruded_profile(prof, length, fillet_fragment):
    """A closed counter-clockwise profile in (x, z) extruded along y from 0 to length: one
    quad per profile segment split along one diagonal, end caps by ear clipping and Delaunay
    flips. fillet_fragment(k) is the fragment of segment k's quad (the caps come after)."""
    m = fmdata.Model()
    lo = [m.point([p[0], 0.0, p[1]]) for p in prof]
    hi = [m.point([p[0], length, p[1]]) for p in prof]
    n = len(prof)
    for k in range(n):
        a, b = prof[k], prof[(k + 1) % n]
        out = np.array([b[1] - a[1], 0.0, -(b[0] - a[0])])  # right of a->b in (x, z): outward
        q = (lo[k], lo[(k + 1) % n], hi[(k + 1) % n], hi[k])
        for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
            orient(m, t, out, EXT, 0, fillet_fragment(k))
    caps = max(fillet_fragment(k) for k in range(n)) + 1
    uv = [(p[0], p[1]) for p in prof]
    tris = fmdata.delaunay_flips(uv, fmdata.ear_clip(uv))
    for t in tris:
        orient(m, [lo[i] for i in t], np.array([0.0, -1.0, 0.0]), EXT, 0, caps)
        orient(m, [hi[i] for i in t], np.array([0.0, 1.0, 0.0]), EXT, 0, caps + 1)
    return m


def cad_fillet_slot():
    """A profile in the xz plane extruded 0.8 along y: a 1 x 0.3 block with a slot 0.006
    wide and 0.25 deep whose left wall meets the top face through a fillet of radius 0.03
    (16 strips 0.0029 wide), and an outer top-right fillet of radius 0.05 (40 strips 0.002
    wide): every strip is two needle triangles with angles of 0.14 to 0.21 degrees, and the
    small fillet ends at the slot's wall."""
    half = 0.5 * math.pi
    inner = arc(0.27, 0.27, 0.03, half, 0.0, 16)       # from (0.27, 0.3) down to (0.3, 0.27)
    outer = arc(0.95, 0.25, 0.05, 0.0, half, 40)       # from (1.0, 0.25) up to (0.95, 0.3)
    prof = [(0.0, 0.0), (1.0, 0.0)] + outer + [(0.306, 0.3), (0.306, 0.05), (0.3, 0.05)]
    prof += inner[::-1] + [(0.0, 0.3)]
    # counter-clockwise in (x, z); each fillet's strips are one fragment (0: outer, 1: the
    # slot's), every other segment its own
    first_inner = prof.index(inner[-1])
    frag, next_id = [], 2
    for k in range(len(prof)):
        if 2 <= k < 2 + 40:
            frag.append(0)
        elif first_inner <= k < first_inner + 16:
            frag.append(1)
        else:
            frag.append(next_id)
            next_id += 1
    m = extruded_profile(prof, 0.8, lambda k: frag[k])
    return m, 'single-region', (
        'CAD-like solid: a 1 x 0.8 x 0.3 extruded block with a slot 0.006 wide and 0.25 deep '
        'whose wall meets the top face through a fillet of radius 0.03 (16 strips of 0.8 x '
        '0.0029: triangle angles of 0.21 degrees) and an outer fillet of radius 0.05 (40 '
        'strips of 0.8 x 0.002: 0.14 degrees); end caps by ear clipping and Delaunay flips.')


def extrusion(layers, steps, step_heights, twist_deg, cells, alternate):
    """A square section [-0.5, 0.5]^2 (cells x cells quads) extruded along z through the given
    layers (regions 0..layers-1), each of `steps` steps of the given heights; every step turns
    the section by twist_deg about the z axis. The side quads are split into two triangles
    (alternating diagonals when asked); the caps and the interfaces between layers are the
    turned section's quads split the same way."""
    m = fmdata.Model()
    # the section's boundary as grid indices, counter-clockwise seen from +z
    ring = [(i, 0) for i in range(cells)] + [(cells, j) for j in range(cells)]
    ring += [(cells - i, cells) for i in range(cells)] + [(0, cells - j) for j in range(cells)]

    def turn(ij, level):
        p = (-0.5 + ij[0] / cells, -0.5 + ij[1] / cells)
        a = math.radians(twist_deg * level)
        ca, sa = math.cos(a), math.sin(a)
        return (ca * p[0] - sa * p[1], sa * p[0] + ca * p[1])

    z = [0.0]
    for layer in range(layers):
        for s in range(steps):
            z.append(z[-1] + step_heights[s])
    levels = layers * steps

    def section(level, fragment, rpos, rneg):
        ids = [[m.point(list(turn((i, j), level)) + [z[level]])
                for j in range(cells + 1)] for i in range(cells + 1)]
        up = np.array([0.0, 0.0, 1.0])
        for i in range(cells):
            for j in range(cells):
                a, b, c, d = ids[i][j], ids[i + 1][j], ids[i + 1][j + 1], ids[i][j + 1]
                diag = (i + j) % 2 == 0 if alternate else True
                tris = ((a, b, c), (a, c, d)) if diag else ((a, b, d), (b, c, d))
                for t in tris:
                    orient(m, t, up, rpos, rneg, fragment)

    section(0, 0, 0, EXT)
    for layer in range(1, layers):
        section(layer * steps, layer, layer, layer - 1)
    section(levels, layers, EXT, layers - 1)
    frag = layers + 1
    nr = len(ring)
    for level in range(levels):
        region = level // steps
        lo = [m.point(list(turn(p, level)) + [z[level]]) for p in ring]
        hi = [m.point(list(turn(p, level + 1)) + [z[level + 1]]) for p in ring]
        for k in range(nr):
            a, b = lo[k], lo[(k + 1) % nr]
            c, d = hi[(k + 1) % nr], hi[k]
            mid = np.mean([m.points[i] for i in (a, b, c, d)], axis=0)
            out = np.array([mid[0], mid[1], 0.0])
            diag = (k + level) % 2 == 0 if alternate else True
            tris = ((a, b, c), (a, c, d)) if diag else ((a, b, d), (b, c, d))
            for t in tris:
                orient(m, t, out, EXT, region, frag + region)
    return m


def twisted_extrusion():
    m = extrusion(3, 8, [0.125] * 8, 4.0, 6, False)
    return m, 'multi-region', (
        'Three regions of a unit square section (6 x 6 quads) extruded along z in 3 layers of '
        '8 steps of 0.125, turned by 4 degrees per step (96 degrees in all): the side quads '
        'are not planar, and their triangle pairs are nearly coplanar.')


def graded_extrusion():
    h = [0.4 * 0.6 ** s for s in range(6)]
    m = extrusion(4, 6, h, 0.5, 5, True)
    return m, 'multi-region', (
        'Four regions of a unit square section (5 x 5 quads) extruded along z in 4 layers of 6 '
        'steps graded by 0.6 (0.4 down to 0.031), turned by 0.5 degrees per step, quads split '
        'along alternating diagonals: long thin faces meeting short edges, nearly coplanar '
        'pairs.')


def drilled_plate():
    """A plate [0, 3] x [0, 1] x [0, 0.1] drilled by 2 x 6 holes of radius 0.15, one per
    0.5 x 0.5 cell. Each cell's top and bottom faces are the ring between the cell square (4
    points per side) and the hole's 32-gon, triangulated by merging the two rings by angle."""
    m = fmdata.Model()
    cell, nx, ny, t, r, seg, side = 0.5, 6, 2, 0.1, 0.15, 32, 4
    frag_top, frag_bottom, frag_sides, frag_holes = 0, 1, 2, 6
    for zlev, frag, up in ((t, frag_top, 1.0), (0.0, frag_bottom, -1.0)):
        for ci in range(nx):
            for cj in range(ny):
                x0, y0 = ci * cell, cj * cell
                cxy = (x0 + cell / 2, y0 + cell / 2)
                sq = []
                for k in range(side):
                    sq.append((x0 + cell * k / side, y0))
                for k in range(side):
                    sq.append((x0 + cell, y0 + cell * k / side))
                for k in range(side):
                    sq.append((x0 + cell - cell * k / side, y0 + cell))
                for k in range(side):
                    sq.append((x0, y0 + cell - cell * k / side))
                circ = [(cxy[0] + r * math.cos(2 * math.pi * k / seg - 0.75 * math.pi),
                         cxy[1] + r * math.sin(2 * math.pi * k / seg - 0.75 * math.pi))
                        for k in range(seg)]
                sq_ids = [m.point([p[0], p[1], zlev]) for p in sq]
                ci_ids = [m.point([p[0], p[1], zlev]) for p in circ]

                def ang(p):
                    a = math.atan2(p[1] - cxy[1], p[0] - cxy[0]) + 0.75 * math.pi
                    return a % (2 * math.pi)
                i = j = 0
                ns, nc = len(sq), len(circ)
                while i < ns or j < nc:
                    a_next = ang(sq[(i + 1) % ns]) if i + 1 < ns else 2 * math.pi
                    c_next = ang(circ[(j + 1) % nc]) if j + 1 < nc else 2 * math.pi
                    if i < ns and (j >= nc or a_next <= c_next):
                        tri = (sq_ids[i % ns], sq_ids[(i + 1) % ns], ci_ids[j % nc])
                        i += 1
                    else:
                        tri = (sq_ids[i % ns], ci_ids[(j + 1) % nc], ci_ids[j % nc])
                        j += 1
                    orient(m, tri, np.array([0.0, 0.0, up]), EXT, 0, frag)
    # hole walls: normals towards the hole's axis (the exterior)
    for ci in range(nx):
        for cj in range(ny):
            cxy = (ci * cell + cell / 2, cj * cell + cell / 2)
            ring = [(cxy[0] + r * math.cos(2 * math.pi * k / seg - 0.75 * math.pi),
                     cxy[1] + r * math.sin(2 * math.pi * k / seg - 0.75 * math.pi))
                    for k in range(seg)]
            lo = [m.point([p[0], p[1], 0.0]) for p in ring]
            hi = [m.point([p[0], p[1], t]) for p in ring]
            for k in range(seg):
                a, b, c, d = lo[k], lo[(k + 1) % seg], hi[(k + 1) % seg], hi[k]
                mid = np.mean([m.points[q] for q in (a, b, c, d)], axis=0)
                inward = np.array([cxy[0] - mid[0], cxy[1] - mid[1], 0.0])
                for tri in ((a, b, c), (a, c, d)):
                    orient(m, tri, inward, EXT, 0, frag_holes)
    # plate sides: strips between the bottom and top boundary points
    W, H = nx * cell, ny * cell
    n_x, n_y = nx * side, ny * side
    sides = [([(W * k / n_x, 0.0) for k in range(n_x + 1)], (0.0, -1.0, 0.0)),
             ([(W * k / n_x, H) for k in range(n_x + 1)], (0.0, 1.0, 0.0)),
             ([(0.0, H * k / n_y) for k in range(n_y + 1)], (-1.0, 0.0, 0.0)),
             ([(W, H * k / n_y) for k in range(n_y + 1)], (1.0, 0.0, 0.0))]
    for s, (pts, out) in enumerate(sides):
        lo = [m.point([p[0], p[1], 0.0]) for p in pts]
        hi = [m.point([p[0], p[1], t]) for p in pts]
        for k in range(len(pts) - 1):
            for tri in ((lo[k], lo[k + 1], hi[k + 1]), (lo[k], hi[k + 1], hi[k])):
                orient(m, tri, np.array(out), EXT, 0, frag_sides + s)
    return m, 'single-region', (
        'A 3 x 1 x 0.1 plate drilled by 2 x 6 holes of radius 0.15 (32-gons): the drilled '
        '"cheese" class (many holes, thin walls between the holes and the plate sides).')


MODELS = {
    'box_fine_sheets': box_fine_sheets,
    'cad_needle_slot': cad_needle_slot,
    'cad_fillet_slot': cad_fillet_slot,
    'twisted_extrusion': twisted_extrusion,
    'graded_extrusion': graded_extrusion,
    'drilled_plate': drilled_plate,
}


def main():
    for name, make in MODELS.items():
        m, kind, notes = make()
        side = fmdata.write(name, m, kind, notes, SCRIPT)
        print('%s: %d points, %d triangles, %d fragments, %d regions, closed %s' % (
            name, side['n_points'], side['n_triangles'], side['n_fragments'],
            side['n_regions'], side['closed']))


if __name__ == '__main__':
    main()
