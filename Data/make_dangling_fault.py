"""dangling_fault: a 2 x 1 x 1 box (one region) with a planar rectangular fault inside it that
touches no box face: a dangling fragment, region 0 on both sides. The box faces are 0.25-spaced
grids; the fault is a 4 x 4 grid of a rectangle 1.0 x 0.6 dipping 30 degrees about the y axis,
centred at (1, 0.5, 0.5). The fault shares no vertex with the box.
Run: /usr/bin/python3 Data/make_dangling_fault.py
"""
import math
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep Data/ free of __pycache__
import fmdata  # noqa: E402

LX, LY, LZ, H = 2.0, 1.0, 1.0, 0.25
DIP = math.radians(30.0)


def build():
    m = fmdata.Model()
    frag_of = {}
    centre = np.array([LX / 2, LY / 2, LZ / 2])

    def grid(origin, du, dv, nu, nv, fragment, rpos, rneg, outward=None):
        """Quads origin + i du + j dv split into triangles; turned so that the normal points
        along outward when given."""
        node = [[m.point(origin + (i / nu) * du + (j / nv) * dv)
                 for j in range(nv + 1)] for i in range(nu + 1)]
        for i in range(nu):
            for j in range(nv):
                a, b, c, d = node[i][j], node[i + 1][j], node[i + 1][j + 1], node[i][j + 1]
                for t in ([a, b, c], [a, c, d]):
                    if outward is not None:
                        m.add_oriented(t, outward, rpos, rneg, fragment, frag_of)
                    else:
                        m.add(t, fragment, rpos, rneg)

    O = np.zeros(3)
    ex, ey, ez = np.eye(3)
    sides = [(O, LY * ey, LZ * ez, -ex), (LX * ex, LY * ey, LZ * ez, ex),
             (O, LX * ex, LZ * ez, -ey), (LY * ey, LX * ex, LZ * ez, ey),
             (O, LX * ex, LY * ey, -ez), (LZ * ez, LX * ex, LY * ey, ez)]
    for s, (origin, du, dv, out) in enumerate(sides):
        nu = int(round(np.linalg.norm(du) / H))
        nv = int(round(np.linalg.norm(dv) / H))
        # the normal points out of the box: exterior on the positive side
        grid(origin, du, dv, nu, nv, 'side%d' % s, -1, 0, outward=out)
    u = np.array([math.cos(DIP), 0.0, math.sin(DIP)])
    corner = centre - 0.5 * u - 0.3 * ey
    grid(corner, 1.0 * u, 0.6 * ey, 4, 4, 'fault', 0, 0,
         outward=np.cross(u, ey) * -1.0)
    return m


def main():
    side = fmdata.write(
        'dangling_fault', build(), 'dangling',
        'A 2 x 1 x 1 box (one region, each side a 0.25-spaced grid, one fragment per side) with '
        'a planar rectangular fault 1.0 x 0.6 inside it, dipping 30 degrees about the y axis and '
        'centred at (1, 0.5, 0.5), touching no box face: a dangling fragment with region 0 on '
        'both sides and a free border (every border edge used once). The fault shares no vertex '
        'with the box.', 'make_dangling_fault.py')
    print('dangling_fault: %d points, %d triangles, volumes %s'
          % (side['n_points'], side['n_triangles'], side['region_volumes']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
