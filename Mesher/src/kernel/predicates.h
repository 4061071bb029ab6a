/*
 * predicates.h -- exact geometric predicates on double coordinates.
 *
 * Each predicate first evaluates its determinant in double precision together with a
 * proven bound on the rounding error (the "filter"); when the bound cannot certify the
 * sign, the determinant is evaluated exactly with GMP integers (exact.c). The answer is
 * therefore always the sign of the exact determinant of the given doubles.
 *
 * Conventions (used everywhere in the core):
 *   orient3d(a,b,c,d) = det[b-a; c-a; d-a]: > 0 when d lies on the side of the plane abc
 *       that (b-a) x (c-a) points to. A tet (v0,v1,v2,v3) is positively oriented when
 *       orient3d(v0,v1,v2,v3) > 0.
 *   insphere(a,b,c,d,e): for a positively oriented tet abcd, > 0 when e lies strictly
 *       inside its circumsphere, < 0 when strictly outside, 0 when on it.
 *   orient2d_axis(a,b,c,axis): the orientation of the triangle abc projected on the
 *       coordinate plane that drops coordinate `axis` (0 = x, 1 = y, 2 = z), with the
 *       remaining two coordinates taken in cyclic order (axis 0: (y,z); 1: (z,x); 2: (x,y)).
 *       > 0 when counter-clockwise. Projection is exact, so for coplanar points it decides
 *       the in-plane orientation: sign(orient2d_axis) = sign(n[axis]) * in-plane sign,
 *       where n is the plane normal that defines "counter-clockwise".
 *
 * The context holds the counters (how often the exact path ran) and GMP scratch space,
 * so that predicates allocate nothing in the hot path and two meshes built in two threads
 * never share state.
 */
#ifndef FM_PREDICATES_H
#define FM_PREDICATES_H

#include <math.h>
#include <stdint.h>

#include "fragmesh.h"

typedef struct fm_exact_scratch fm_exact_scratch;

typedef struct fm_predicates {
    fm_predicate_counts counts;
    fm_exact_scratch *scratch; /* GMP temporaries, created lazily by the exact path */
} fm_predicates;

/* Initialises a context (no allocation) and releases its scratch. */
void fm_predicates_init(fm_predicates *p);
void fm_predicates_clear(fm_predicates *p);
/* A worker's context (parallel.h: one per worker, since contexts are not shared) handed
 * back: its counters are added to into's, its scratch released, its counters zeroed. */
void fm_predicates_absorb(fm_predicates *into, fm_predicates *worker);

/* Exact signs (-1, 0, +1) by GMP; the filtered versions below call these. */
int fm_orient3d_exact(fm_predicates *p, const double *a, const double *b, const double *c,
                      const double *d);
int fm_insphere_exact(fm_predicates *p, const double *a, const double *b, const double *c,
                      const double *d, const double *e);
int fm_orient2d_axis_exact(fm_predicates *p, const double *a, const double *b,
                           const double *c, int axis);

/* Error-bound constants of the filters, with eps = 2^-53 (the unit roundoff). They bound
 * the absolute error of the double evaluation below by constant * permanent, where the
 * permanent is the same expression with every term replaced by its absolute value.
 * These are the "stage A" bounds of Shewchuk's analysis (Adaptive Precision
 * Floating-Point Arithmetic and Fast Robust Geometric Predicates, 1997), which also
 * account for the rounding of the coordinate differences. */
#define FM_EPS (1.1102230246251565404e-16)
#define FM_O2D_BOUND ((3.0 + 16.0 * FM_EPS) * FM_EPS)
#define FM_O3D_BOUND ((7.0 + 56.0 * FM_EPS) * FM_EPS)
#define FM_ISP_BOUND ((16.0 + 224.0 * FM_EPS) * FM_EPS)
#define FM_ISP_SQRT (24.0 * FM_ISP_BOUND * (1.0 + 0x1p-44))

/* Underflow. The bounds above model every product as x*y*(1+d), |d| <= eps, which fails
 * when the product is subnormal or flushes to 0: then it is x*y*(1+d) + h with
 * |h| <= 2^-1075 (sums and differences of doubles stay exact in that range). Each h is
 * carried to the determinant multiplied by at most the other factors of its term:
 * with M the largest |coordinate difference|, orient3d has 9 products whose h reaches the
 * result multiplied by at most 2M+1, insphere about 60 whose h is multiplied by at most
 * 11 (M^3 + 1) (the lifts are at most 3M^2, the 3x3 minors at most 6M^3). The filters
 * therefore add 2^-1065 (M + 1), resp. 2^-1060 (M^3 + 1), to their bound -- generous
 * constants (the counts above give 2^-1069 and 2^-1065). This costs nothing for inputs of
 * ordinary magnitude; the rare inputs near the underflow range go to the exact path, and so
 * do inputs so large that M^3 overflows (the bound becomes infinite). */
#define FM_O3D_UNDERFLOW 0x1p-1065
/* max of two non-NaN doubles in one instruction (fmax must also handle NaN: a call). */
static inline double fm_max_(double a, double b) { return a > b ? a : b; }
#define FM_ISP_UNDERFLOW 0x1p-1060

static inline int fm_orient3d(fm_predicates *p, const double *a, const double *b,
                              const double *c, const double *d)
{
    p->counts.orient3d_calls++;
    const double bax = b[0] - a[0], bay = b[1] - a[1], baz = b[2] - a[2];
    const double cax = c[0] - a[0], cay = c[1] - a[1], caz = c[2] - a[2];
    const double dax = d[0] - a[0], day = d[1] - a[1], daz = d[2] - a[2];
    const double m1 = cay * daz, m2 = caz * day;
    const double m3 = caz * dax, m4 = cax * daz;
    const double m5 = cax * day, m6 = cay * dax;
    const double det = bax * (m1 - m2) + bay * (m3 - m4) + baz * (m5 - m6);
    const double perm = fabs(bax) * (fabs(m1) + fabs(m2)) + fabs(bay) * (fabs(m3) + fabs(m4)) +
                        fabs(baz) * (fabs(m5) + fabs(m6));
    const double mx = fm_max_(fm_max_(fabs(bax), fabs(cax)), fabs(dax));
    const double my = fm_max_(fm_max_(fabs(bay), fabs(cay)), fabs(day));
    const double mz = fm_max_(fm_max_(fabs(baz), fabs(caz)), fabs(daz));
    const double big = fm_max_(fm_max_(mx, my), mz);
    const double bound = FM_O3D_BOUND * perm + FM_O3D_UNDERFLOW * (big + 1.0);
    if (det > bound)
        return 1;
    if (-det > bound)
        return -1;
    return fm_orient3d_exact(p, a, b, c, d);
}

/* The insphere determinant of a, b, c, d, e in doubles (the sign convention of fm_insphere)
 * and, through *lift, the largest squared distance of a, b, c, d from e. Every filter of the
 * insphere sign evaluates it with these operations in this order, so that their error
 * bounds hold alike and their decisions agree. */
static inline double fm_insphere_det(const double *a, const double *b, const double *c,
                                     const double *d, const double *e, double *lift)
{
    const double aex = a[0] - e[0], aey = a[1] - e[1], aez = a[2] - e[2];
    const double bex = b[0] - e[0], bey = b[1] - e[1], bez = b[2] - e[2];
    const double cex = c[0] - e[0], cey = c[1] - e[1], cez = c[2] - e[2];
    const double dex = d[0] - e[0], dey = d[1] - e[1], dez = d[2] - e[2];
    const double ab = aex * bey - bex * aey;
    const double bc = bex * cey - cex * bey;
    const double cd = cex * dey - dex * cey;
    const double da = dex * aey - aex * dey;
    const double ac = aex * cey - cex * aey;
    const double bd = bex * dey - dex * bey;
    const double abc = aez * bc - bez * ac + cez * ab;
    const double bcd = bez * cd - cez * bd + dez * bc;
    const double cda = cez * da + dez * ac + aez * cd;
    const double dab = dez * ab + aez * bd + bez * da;
    const double alift = aex * aex + aey * aey + aez * aez;
    const double blift = bex * bex + bey * bey + bez * bez;
    const double clift = cex * cex + cey * cey + cez * cez;
    const double dlift = dex * dex + dey * dey + dez * dez;
    *lift = fm_max_(fm_max_(alift, blift), fm_max_(clift, dlift));
    /* Shewchuk's sign convention is the opposite of ours (his orient3d is -ours). */
    return -((dlift * abc - clift * dab) + (blift * cda - alift * bcd));
}

static inline int fm_insphere(fm_predicates *p, const double *a, const double *b,
                              const double *c, const double *d, const double *e)
{
    p->counts.insphere_calls++;
    double lift;
    const double det = fm_insphere_det(a, b, c, d, e, &lift);
    /* Shewchuk's permanent is a sum over the 4 lifts of 6 products |x||y||z| each, so it is
     * at most 24 * L * mx * my * mz with L the largest lift and mx, my, mz the largest
     * |coordinate differences|. Each of mx, my, mz is at most sqrt(L) (up to the rounding
     * of L), so the permanent is at most 24 * L^2 * sqrt(L): a looser bound than the
     * per-axis maxima, but 6 operations instead of 30 and no absolute values.
     * FM_ISP_SQRT carries a 2^-44 relative margin for the rounding of L (3 operations),
     * of the square root and of the 3 products here, all far below 2^-44. Likewise the
     * underflow term's M^3 is at most L * sqrt(L) (same margin, absorbed by its 2^5
     * generous factor). When L itself underflows (differences below 2^-511) the first
     * term is below 2^-2500 and the underflow term's "+ 1" covers it. */
    const double root = sqrt(lift);
    const double bound = FM_ISP_SQRT * ((lift * lift) * root) +
                         FM_ISP_UNDERFLOW * (lift * root + 1.0);
    if (det > bound)
        return 1;
    if (-det > bound)
        return -1;
    return fm_insphere_exact(p, a, b, c, d, e);
}

static inline int fm_orient2d_axis(fm_predicates *p, const double *a, const double *b,
                                   const double *c, int axis)
{
    p->counts.other_calls++;
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    const double l = (a[i] - c[i]) * (b[j] - c[j]);
    const double r = (a[j] - c[j]) * (b[i] - c[i]);
    const double det = l - r;
    const double bound = FM_O2D_BOUND * (fabs(l) + fabs(r));
    if (det > bound)
        return 1;
    if (-det > bound)
        return -1;
    return fm_orient2d_axis_exact(p, a, b, c, axis);
}

/* insphere with symbolic perturbation: never 0 for a non-degenerate tet abcd. The
 * lifted coordinate |x|^2 of every point is raised by an infinitesimal that grows with
 * the point's id (ids must be distinct), so exactly cospherical inputs get the
 * deterministic answer of a fixed, consistent perturbation. ids[0..4] belong to a..e. */
int fm_insphere_perturbed(fm_predicates *p, const double *a, const double *b, const double *c,
                          const double *d, const double *e, const int64_t ids[5]);
/* The perturbation alone: the answer of fm_insphere_perturbed for points whose exact
 * insphere is known to be 0 (callers that already ran fm_insphere use this). */
int fm_insphere_symbolic(fm_predicates *p, const double *a, const double *b, const double *c,
                         const double *d, const double *e, const int64_t ids[5]);

/* The axis along which the normal of triangle abc has its largest component (exact
 * comparison of the doubles computed from the exact determinants' signs is not needed:
 * any axis with a non-zero exact normal component works; this returns one such axis, or
 * -1 when abc is exactly degenerate). */
int fm_dominant_axis(fm_predicates *p, const double *a, const double *b, const double *c);

/* Where segment pq meets triangle abc (exact classification). */
typedef enum fm_seg_tri {
    FM_ST_DISJOINT = 0,      /* no common point */
    FM_ST_CROSS = 1,         /* the open segment crosses the open triangle at one point */
    FM_ST_TOUCH_VERTEX = 2,  /* they share only points that are vertices of the triangle */
    FM_ST_TOUCH_EDGE = 3,    /* the segment meets the relative interior of a triangle edge */
    FM_ST_ENDPOINT_IN = 4,   /* an endpoint lies in the open triangle (segment not in its plane) */
    FM_ST_COPLANAR = 5       /* the segment lies in the triangle's plane and meets it */
} fm_seg_tri;
fm_seg_tri fm_segment_triangle(fm_predicates *p, const double *pp, const double *q,
                               const double *a, const double *b, const double *c);
/* The same, given op = orient3d(a, b, c, pp) and oq = orient3d(a, b, c, q) (callers that
 * test many segments against one triangle compute each vertex's side once). */
fm_seg_tri fm_segment_triangle_sides(fm_predicates *p, const double *pp, const double *q,
                                     const double *a, const double *b, const double *c,
                                     int op, int oq);

#endif /* FM_PREDICATES_H */
