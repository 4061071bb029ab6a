/*
 * support_improve_check.h -- checks of an improvement result's point numbering, shared by
 * the improvement tests.
 */
#ifndef SUPPORT_IMPROVE_CHECK_H
#define SUPPORT_IMPROVE_CHECK_H

#include <stdint.h>

#include "improve/improve.h"

/* Checks (with CHECK) the point numbering of result r of an improvement whose input had
 * np points xyz with kinds kind (NULL: all fixed input points):
 *  - point_map sends the kept input points, in input order, to 0, 1, 2, ...; only free
 *    lattice/volume points (kind given and FM_POINT_LATTICE or FM_POINT_VOLUME) are
 *    removed, and no tet uses a removed point's old index;
 *  - the points after the kept ones are the inserted ones: FM_POINT_VOLUME, each used by
 *    some tet, and their number matches stats.inserted - stats.removed;
 *  - an FM_POINT_INPUT point (every point when kind is NULL) keeps its coordinates
 *    bit for bit;
 *  - every result tet index is in range.
 * Returns a fresh copy of the index map (caller frees) with -1 for removed points, or
 * NULL when r has no map. */
int64_t *check_improve_points(int64_t np, const double *xyz, const uint8_t *kind,
                              const fm_improve_result *r);

/* The input's vertex-index array a[0..n) renumbered through map (entries of removed
 * points become -1). Caller frees. */
int64_t *remap_indices(const int64_t *a, int64_t n, const int64_t *map);

#endif
