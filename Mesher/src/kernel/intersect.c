/*
 * intersect.c -- see intersect.h.
 */
#include "kernel/intersect.h"

/* Whether x lies in the closed angle at v of the triangle (v, c, d) of orientation t
 * (its orient2d_axis sign), all coplanar: the angle is below 180°, so two half-plane
 * tests decide it. */
static int in_angle(fm_predicates *p, const double *v, const double *c, const double *d,
                    int t, const double *x, int axis)
{
    return fm_orient2d_axis(p, v, c, x, axis) * t >= 0 &&
           fm_orient2d_axis(p, v, x, d, axis) * t >= 0;
}

/* Whether triangle y lies strictly outside one edge line of triangle x (same plane). */
static int separated_by_edge_of(fm_predicates *p, const double *const x[3],
                                const double *const y[3], int axis)
{
    const int o = fm_orient2d_axis(p, x[0], x[1], x[2], axis);
    for (int i = 0; i < 3; i++) {
        int out = 1;
        for (int j = 0; j < 3 && out; j++)
            out = fm_orient2d_axis(p, x[i], x[(i + 1) % 3], y[j], axis) * o < 0;
        if (out)
            return 1;
    }
    return 0;
}

/* Coplanar closed triangles are disjoint exactly when a line through an edge of one
 * leaves the other strictly on its far side (separating axes of convex polygons). */
static int coplanar_disjoint_meet(fm_predicates *p, const double *const a[3],
                                  const double *const b[3])
{
    const int axis = fm_dominant_axis(p, a[0], a[1], a[2]);
    return !separated_by_edge_of(p, a, b, axis) && !separated_by_edge_of(p, b, a, axis);
}

static int same_strict_side(const int *o, int n)
{
    for (int i = 0; i < n; i++)
        if (o[i] == 0 || o[i] != o[0])
            return 0;
    return 1;
}

/* The exact orientations are the expensive part on planar patches (an exact zero always
 * takes the GMP path), so each is evaluated once and coplanarity, which is symmetric,
 * is established from one triangle's side only. */
int fm_triangles_intersect(fm_predicates *p, const double *const a[3], const int64_t ia[3],
                           const double *const b[3], const int64_t ib[3], int known_coplanar)
{
    int sa[3] = {-1, -1, -1}, sharedb[3] = {0, 0, 0}, k = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (ia[i] == ib[j]) {
                sa[i] = j;
                sharedb[j] = 1;
                k++;
            }
    if (k == 3)
        return 1;
    if (k == 2) {
        int x = 0, y = 0;
        while (sa[x] >= 0)
            x++;
        while (sharedb[y])
            y++;
        /* Off each other's plane they meet only in the shared edge; in one plane they
         * overlap exactly when they lie on the same side of it. */
        if (!known_coplanar && fm_orient3d(p, a[0], a[1], a[2], b[y]) != 0)
            return 0;
        const double *u = a[(x + 1) % 3], *w = a[(x + 2) % 3];
        const int axis = fm_dominant_axis(p, a[0], a[1], a[2]);
        return fm_orient2d_axis(p, u, w, a[x], axis) == fm_orient2d_axis(p, u, w, b[y], axis);
    }
    if (k == 1) {
        int i0 = 0;
        while (sa[i0] < 0)
            i0++;
        const int j0 = sa[i0];
        const double *v = a[i0];
        const double *a1 = a[(i0 + 1) % 3], *a2 = a[(i0 + 2) % 3];
        const double *b1 = b[(j0 + 1) % 3], *b2 = b[(j0 + 2) % 3];
        int oa[2] = {0, 0};
        if (!known_coplanar) {
            oa[0] = fm_orient3d(p, b[0], b[1], b[2], a1);
            oa[1] = fm_orient3d(p, b[0], b[1], b[2], a2);
        }
        if (oa[0] * oa[1] > 0)
            return 0; /* a meets the plane of b only at v */
        if (oa[0] == 0 && oa[1] == 0) {
            /* One plane: they overlap beyond v exactly when their angles at v overlap,
             * i.e. when a side of one angle lies in the other angle. */
            const int axis = fm_dominant_axis(p, a[0], a[1], a[2]);
            const int ta = fm_orient2d_axis(p, v, a1, a2, axis);
            const int tb = fm_orient2d_axis(p, v, b1, b2, axis);
            return in_angle(p, v, b1, b2, tb, a1, axis) || in_angle(p, v, b1, b2, tb, a2, axis) ||
                   in_angle(p, v, a1, a2, ta, b1, axis) || in_angle(p, v, a1, a2, ta, b2, axis);
        }
        const int ob[2] = {fm_orient3d(p, a[0], a[1], a[2], b1),
                           fm_orient3d(p, a[0], a[1], a[2], b2)};
        if (ob[0] * ob[1] > 0)
            return 0;
        /* Two planes through v: each triangle meets their common line in a segment from
         * v; the segments overlap exactly when the far end of the shorter one, which
         * lies on its opposite edge, lies in the other triangle. */
        return fm_segment_triangle(p, a1, a2, b[0], b[1], b[2]) != FM_ST_DISJOINT ||
               fm_segment_triangle(p, b1, b2, a[0], a[1], a[2]) != FM_ST_DISJOINT;
    }
    if (known_coplanar)
        return coplanar_disjoint_meet(p, a, b);
    int ob[3];
    for (int j = 0; j < 3; j++)
        ob[j] = fm_orient3d(p, a[0], a[1], a[2], b[j]);
    if (same_strict_side(ob, 3))
        return 0;
    if (ob[0] == 0 && ob[1] == 0 && ob[2] == 0)
        return coplanar_disjoint_meet(p, a, b);
    int oa[3];
    for (int i = 0; i < 3; i++)
        oa[i] = fm_orient3d(p, b[0], b[1], b[2], a[i]);
    if (same_strict_side(oa, 3))
        return 0;
    /* Two planes: the common part of two closed triangles, when not empty, has its ends
     * on edges, so some edge of one meets the other. */
    for (int i = 0; i < 3; i++) {
        if (fm_segment_triangle(p, a[i], a[(i + 1) % 3], b[0], b[1], b[2]) != FM_ST_DISJOINT)
            return 1;
        if (fm_segment_triangle(p, b[i], b[(i + 1) % 3], a[0], a[1], a[2]) != FM_ST_DISJOINT)
            return 1;
    }
    return 0;
}
