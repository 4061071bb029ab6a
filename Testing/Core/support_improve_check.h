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

/* Mesh faces as sorted vertex triples, for comparing face sets independently of the core. */
typedef struct {
    int64_t v[3];
} triple;

int cmp_triple(const void *a, const void *b);
/* The triple of a, b, c in increasing order. */
triple make_triple(int64_t a, int64_t b, int64_t c);
/* All faces of the tets, sorted (with repetition); *n receives their number (4 nt). */
triple *all_faces(const int64_t *tets, int64_t nt, int64_t *n);
/* The faces that occur once (the boundary), sorted; CHECKs that none occurs thrice. */
triple *boundary_faces(const int64_t *tets, int64_t nt, int64_t *nb);
/* boundary_faces renumbered through map (NULL: unchanged) and sorted again: a removed
 * boundary vertex becomes -1 and fails any comparison. */
triple *mapped_boundary(const int64_t *tets, int64_t nt, const int64_t *map, int64_t *nb);

#endif
