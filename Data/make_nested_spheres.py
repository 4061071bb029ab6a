"""nested_spheres: two concentric icospheres, radius 0.5 (inner) and 1.0 (outer), 2 subdivisions
each (162 points, 320 triangles per sphere), vertices on the same rays. Region 0 is the inner ball,
region 1 the shell between the spheres. Run: /usr/bin/python3 Data/make_nested_spheres.py
"""
import sys

sys.dont_write_bytecode = True  # keep Data/ free of __pycache__
import fmdata  # noqa: E402

R_INNER, R_OUTER, SUBDIVISIONS = 0.5, 1.0, 2


def build():
    m = fmdata.Model()
    V, F = fmdata.icosphere(SUBDIVISIONS)
    # inner sphere, fragment 0: outward normals point into the shell
    for radius, fragment, rpos, rneg in ((R_INNER, 0, 1, 0), (R_OUTER, 1, -1, 1)):
        idx = [m.point(radius * v) for v in V]
        for a, b, c in F:
            m.add([idx[a], idx[b], idx[c]], fragment, rpos, rneg)
    return m


def main():
    side = fmdata.write(
        'nested_spheres', build(), 'multi-region',
        'Two concentric icospheres (radius %g and %g, %d subdivisions of the icosahedron, '
        'vertices projected on the sphere, so every vertex of a sphere is cospherical with the '
        'others up to rounding and the inner and outer vertices lie on common rays). Region 0 '
        'is the inner ball, region 1 the shell; the volumes are those of the polyhedra, a bit '
        'less than the balls\'.' % (R_INNER, R_OUTER, SUBDIVISIONS),
        'make_nested_spheres.py', region_names=['inner_ball', 'shell'])
    print('nested_spheres: %d points, %d triangles, volumes %s'
          % (side['n_points'], side['n_triangles'], side['region_volumes']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
