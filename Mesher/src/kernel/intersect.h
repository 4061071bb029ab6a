/*
 * intersect.h -- the exact test whether two triangles meet beyond what they share.
 */
#ifndef FM_INTERSECT_H
#define FM_INTERSECT_H

#include <stdint.h>

#include "kernel/predicates.h"

/* Whether the closed non-degenerate triangles (a0,a1,a2) and (b0,b1,b2), whose vertex
 * ids are ia and ib, meet other than in what they are allowed to share: nothing when
 * they share no vertex id, the shared vertex when they share one, the shared edge when
 * they share two. Equal ids must mean equal coordinates and distinct ids distinct
 * coordinates. Triangles with all three ids in common count as intersecting.
 * known_coplanar = 1 promises that the two triangles lie in one plane (the caller has
 * established it exactly, e.g. through a chain of coplanar neighbours) and skips the
 * orientation tests that would find it again; pass 0 otherwise.
 * Returns 1 when they intersect, 0 when not. Exact (every decision is a predicate of
 * predicates.h). */
int fm_triangles_intersect(fm_predicates *p, const double *const a[3], const int64_t ia[3],
                           const double *const b[3], const int64_t ib[3], int known_coplanar);

#endif
