/*
 * predicates.c -- the predicates built on the filtered determinants of predicates.h:
 * symbolic perturbation of insphere and the segment-triangle classification.
 */
#include "kernel/predicates.h"

int fm_insphere_perturbed(fm_predicates *p, const double *a, const double *b, const double *c,
                          const double *d, const double *e, const int64_t ids[5])
{
    int s = fm_insphere(p, a, b, c, d, e);
    if (s != 0)
        return s;
    return fm_insphere_symbolic(p, a, b, c, d, e, ids);
}

int fm_insphere_symbolic(fm_predicates *p, const double *a, const double *b, const double *c,
                         const double *d, const double *e, const int64_t ids[5])
{
    p->counts.perturbed++;
    /* Raising the lift of point i (0-based position) by delta_i adds -delta_i * C_i to our
     * insphere (= -det[x y z |x|^2 1]), where C_i = (-1)^i orient3d(the other four, in
     * order) is the cofactor of the lift entry; so the term's sign is (-1)^(i+1) orient3d.
     * The deltas are infinitesimals of different orders, largest for the largest id, so
     * the sign is that of the first non-zero term in decreasing id order. */
    const double *pts[5] = {a, b, c, d, e};
    int order[5] = {0, 1, 2, 3, 4};
    for (int i = 1; i < 5; i++) /* insertion sort, decreasing id */
        for (int j = i; j > 0 && ids[order[j]] > ids[order[j - 1]]; j--) {
            int t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    for (int k = 0; k < 5; k++) {
        int i = order[k];
        const double *o[4];
        int n = 0;
        for (int m = 0; m < 5; m++)
            if (m != i)
                o[n++] = pts[m];
        int s3 = fm_orient3d(p, o[0], o[1], o[2], o[3]);
        if (s3 != 0)
            return (i % 2 == 0) ? -s3 : s3; /* (-1)^(i+1) orient3d for the 0-based i */
    }
    return 0; /* all five points coplanar: abcd was degenerate */
}

int fm_dominant_axis(fm_predicates *p, const double *a, const double *b, const double *c)
{
    /* Largest |normal component| by the double estimate, confirmed non-zero exactly. */
    const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
    const double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    const double n[3] = {fabs(uy * vz - uz * vy), fabs(uz * vx - ux * vz), fabs(ux * vy - uy * vx)};
    int order[3] = {0, 1, 2};
    for (int i = 1; i < 3; i++)
        for (int j = i; j > 0 && n[order[j]] > n[order[j - 1]]; j--) {
            int t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    for (int k = 0; k < 3; k++)
        if (fm_orient2d_axis(p, a, b, c, order[k]) != 0)
            return order[k];
    return -1;
}

/* Whether point x, coplanar with triangle abc, lies in the closed triangle, and where:
 * 0 outside, 1 open interior, 2 on an edge's relative interior, 3 at a vertex. */
static int locate_in_triangle(fm_predicates *p, const double *x, const double *a,
                              const double *b, const double *c, int axis)
{
    int s0 = fm_orient2d_axis(p, a, b, x, axis);
    int s1 = fm_orient2d_axis(p, b, c, x, axis);
    int s2 = fm_orient2d_axis(p, c, a, x, axis);
    int t = fm_orient2d_axis(p, a, b, c, axis);
    if (s0 * t < 0 || s1 * t < 0 || s2 * t < 0)
        return 0;
    int zeros = (s0 == 0) + (s1 == 0) + (s2 == 0);
    return zeros == 0 ? 1 : (zeros == 1 ? 2 : 3);
}

/* Whether the closed segments pq and ab, collinear-plane in projection `axis`, meet. */
static int segments_meet_2d(fm_predicates *p, const double *pp, const double *q,
                            const double *a, const double *b, int axis)
{
    int s1 = fm_orient2d_axis(p, pp, q, a, axis), s2 = fm_orient2d_axis(p, pp, q, b, axis);
    int s3 = fm_orient2d_axis(p, a, b, pp, axis), s4 = fm_orient2d_axis(p, a, b, q, axis);
    if (s1 * s2 > 0 || s3 * s4 > 0)
        return 0;
    if (s1 == 0 && s2 == 0) { /* collinear: overlap of the projections on a coordinate */
        int i = (axis + 1) % 3, j = (axis + 2) % 3;
        int k = (pp[i] != q[i]) ? i : j;
        double lo1 = fmin(pp[k], q[k]), hi1 = fmax(pp[k], q[k]);
        double lo2 = fmin(a[k], b[k]), hi2 = fmax(a[k], b[k]);
        return !(hi1 < lo2 || hi2 < lo1);
    }
    return 1;
}

/* Whether the bounding boxes of segment pq and triangle abc are disjoint: then so are
 * the segment and the triangle (exact: comparisons only). */
static int boxes_apart(const double *pp, const double *q, const double *a, const double *b,
                       const double *c)
{
    for (int k = 0; k < 3; k++) {
        double slo = pp[k] < q[k] ? pp[k] : q[k], shi = pp[k] < q[k] ? q[k] : pp[k];
        double tlo = a[k], thi = a[k];
        if (b[k] < tlo) tlo = b[k];
        if (b[k] > thi) thi = b[k];
        if (c[k] < tlo) tlo = c[k];
        if (c[k] > thi) thi = c[k];
        if (shi < tlo || slo > thi)
            return 1;
    }
    return 0;
}

fm_seg_tri fm_segment_triangle(fm_predicates *p, const double *pp, const double *q,
                               const double *a, const double *b, const double *c)
{
    if (boxes_apart(pp, q, a, b, c))
        return FM_ST_DISJOINT;
    return fm_segment_triangle_sides(p, pp, q, a, b, c, fm_orient3d(p, a, b, c, pp),
                                     fm_orient3d(p, a, b, c, q));
}

fm_seg_tri fm_segment_triangle_sides(fm_predicates *p, const double *pp, const double *q,
                                     const double *a, const double *b, const double *c,
                                     int op, int oq)
{
    if (op * oq > 0 || boxes_apart(pp, q, a, b, c))
        return FM_ST_DISJOINT;
    if (op == 0 && oq == 0) {
        int axis = fm_dominant_axis(p, a, b, c);
        if (axis < 0)
            return FM_ST_DISJOINT; /* degenerate triangle: no meaningful answer */
        if (locate_in_triangle(p, pp, a, b, c, axis) || locate_in_triangle(p, q, a, b, c, axis) ||
            segments_meet_2d(p, pp, q, a, b, axis) || segments_meet_2d(p, pp, q, b, c, axis) ||
            segments_meet_2d(p, pp, q, c, a, axis))
            return FM_ST_COPLANAR;
        return FM_ST_DISJOINT;
    }
    /* The line pq meets the plane in one point X; the signs of the tets (p,q,edge) say
     * where X lies relative to the triangle's edges. */
    int s0 = fm_orient3d(p, pp, q, a, b), s1 = fm_orient3d(p, pp, q, b, c);
    int s2 = fm_orient3d(p, pp, q, c, a);
    if ((s0 > 0 || s1 > 0 || s2 > 0) && (s0 < 0 || s1 < 0 || s2 < 0))
        return FM_ST_DISJOINT;
    int zeros = (s0 == 0) + (s1 == 0) + (s2 == 0);
    if (op == 0 || oq == 0) { /* X is the endpoint on the plane */
        if (zeros == 0)
            return FM_ST_ENDPOINT_IN;
        return zeros == 1 ? FM_ST_TOUCH_EDGE : FM_ST_TOUCH_VERTEX;
    }
    if (zeros == 0)
        return FM_ST_CROSS;
    return zeros == 1 ? FM_ST_TOUCH_EDGE : FM_ST_TOUCH_VERTEX;
}
