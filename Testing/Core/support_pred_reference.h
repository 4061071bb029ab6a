/*
 * support_pred_reference.h -- more independent reference geometry for the predicate
 * tests, all-GMP (mpq) and never calling the core's predicates.
 *
 * Where reference.c derives the perturbed insphere from cofactor signs, the functions
 * here construct the perturbed points themselves: the lifts are raised by actual (tiny,
 * exactly representable) rationals and the 5x5 determinant is evaluated exactly. The
 * segment-triangle classification is obtained by constructing the intersection point
 * and clipping the segment, not by combining orientation signs.
 */
#ifndef FRAGMESH_TEST_SUPPORT_PRED_REFERENCE_H
#define FRAGMESH_TEST_SUPPORT_PRED_REFERENCE_H

#include <stdint.h>

/* The largest rank accepted by sref_insphere_lifted. */
#define SREF_MAX_RANK 16

/* A K for which eps = 2^-K is small enough for every 5 of the n points (see the .c). */
long sref_lift_exponent(const double *const *pts, int n);

/* Sign of -det[[x y z (x^2+y^2+z^2 + eps^rank_i) 1]] over the rows pts[0..4] (the
 * insphere convention of reference.h) for the concrete eps = 2^-K, so that the sign equals
 * that of the infinitesimal perturbation: a smaller rank means an infinitely larger
 * raise. ranks must be distinct, in 1..SREF_MAX_RANK. K <= 0 means
 * sref_lift_exponent(pts, 5); a larger K (e.g. one computed for a superset of points, so
 * that several calls describe one concrete lifted point set) is also valid. */
int sref_insphere_lifted(const double *const pts[5], const int ranks[5], long K);

/* The same with the ranks given by ids (distinct): the largest id gets rank 1, i.e. the
 * largest raise, as documented for fm_insphere_perturbed. */
int sref_insphere_lifted_ids(const double *a, const double *b, const double *c,
                             const double *d, const double *e, const int64_t ids[5]);

/* Where segment pq meets triangle abc, as the values of fm_seg_tri (0 disjoint, 1 cross,
 * 2 touch vertex, 3 touch edge, 4 endpoint in the open triangle, 5 coplanar and
 * meeting); -1 when abc is degenerate (collinear) or p == q. */
int sref_segment_triangle(const double *p, const double *q, const double *a,
                          const double *b, const double *c);

#endif
