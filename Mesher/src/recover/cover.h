/*
 * cover.h -- whether an input triangle is recovered: the mesh triangles whose vertices all
 * lie on it (by the constraint record) tile it.
 *
 * Tiling is decided combinatorially: the candidate mesh triangles must use every
 * boundary subsegment of the input triangle exactly once and every other edge exactly
 * twice. Their vertices lie in the input triangle, they cannot overlap (the mesh is a
 * valid tetrahedralization), so this is exactly "their union is the triangle". The
 * scratch of the test is exposed for face refinement (faces.c), which reads the gap from
 * the edge counts.
 */
#ifndef FM_COVER_H
#define FM_COVER_H

#include "recover/recover.h"

typedef struct {
    int64_t v;
    int edges; /* bit k: the vertex lies on edge k of the input triangle */
} fm_cover_member;

typedef struct {
    int64_t a, b;
    int count;
    int boundary; /* 1: a boundary subsegment of the input triangle */
    int64_t third; /* the third vertex of the first triangle that used it */
} fm_cover_edge;

/* Scratch for one triangle, sized on demand. */
typedef struct {
    fm_cover_member *set;
    int64_t set_len, set_cap;
    int64_t *tris;
    int64_t tri_len, tri_cap;
    fm_cover_edge *edges;
    int64_t edge_len, edge_cap;
    int64_t *boundary; /* 2 per boundary subsegment */
    int64_t boundary_len, boundary_cap;
    int64_t triangle;  /* the input triangle gathered */
} fm_cover_scratch;

/* Gathers the vertex set and boundary subsegments of input triangle t into s. 0 on
 * allocation failure. */
int fm_cover_gather(fm_recovery *r, fm_cover_scratch *s, int64_t t);
/* Collects the mesh triangles with all vertices in the gathered set (not on a single
 * edge, not a face of a tet flattened onto the triangle) and counts their edges, the
 * boundary subsegments included. 0 on allocation failure. */
int fm_cover_collect(fm_recovery *r, fm_cover_scratch *s);
/* Whether the collected mesh triangles tile the gathered triangle. */
int fm_cover_tiles(const fm_cover_scratch *s);
/* The gathered vertex v with its edge bits, or NULL when v is not in the set. */
const fm_cover_member *fm_cover_find_member(const fm_cover_scratch *s, int64_t v);
void fm_cover_scratch_free(fm_cover_scratch *s);

/* Whether input triangle t is plain: no Steiner point recorded on it or on its edges. A
 * plain triangle is covered exactly when it is a mesh face. */
int fm_triangle_is_plain(const fm_recovery *r, int64_t t);

/* The mesh triangles covering input triangle t (sorted vertex triples, 3 per triangle,
 * written to *out), or -1 when t is not covered; -2 on allocation failure. */
int64_t fm_triangle_cover(fm_recovery *r, int64_t t, int64_t **out, int64_t *capacity);

#endif
