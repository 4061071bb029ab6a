/*
 * model.h -- the fragment model inside the core (private).
 *
 * fm_model stores exactly what the caller passed to the builder functions, in flat
 * arrays, and is never modified by the later stages: they derive what they need from it
 * (its triangulation, its unique edges) into structures they own.
 *
 * Vertex indices are int64 everywhere. Face f uses the vertex indices
 * face_vertices[face_offsets[f] .. face_offsets[f+1]) in right-hand-rule order: the
 * normal of the polygon points to region_positive[f].
 */
#ifndef FM_MODEL_H
#define FM_MODEL_H

#include <stdint.h>

#include "common.h"
#include "kernel/predicates.h"

struct fm_model {
    int64_t num_vertices, cap_vertices;
    double *xyz; /* 3 per vertex */

    int64_t num_faces, cap_faces;
    int64_t *face_offsets; /* num_faces + 1 entries, face_offsets[0] = 0 */
    int32_t *fragment, *region_positive, *region_negative; /* 1 per face */

    int64_t num_face_vertices, cap_face_vertices;
    int64_t *face_vertices;
};

/* Accessors (no checks: f and v must be in range). */
static inline const double *fm_model_vertex(const fm_model *m, int64_t v)
{
    return m->xyz + 3 * v;
}
static inline int64_t fm_model_face_size(const fm_model *m, int64_t f)
{
    return m->face_offsets[f + 1] - m->face_offsets[f];
}
static inline const int64_t *fm_model_face_vertices(const fm_model *m, int64_t f)
{
    return m->face_vertices + m->face_offsets[f];
}

/* ------------------------------------------------------------------------------------
 * The triangulation of the model's faces
 * ---------------------------------------------------------------------------------- */
typedef struct fm_model_triangles {
    int64_t count;
    int64_t *vertices; /* 3 per triangle, model vertex indices */
    int64_t *face;     /* the input face each triangle comes from */
} fm_model_triangles;

/* Triangulates every face of m into out (which the caller frees with
 * fm_model_triangles_free, also after a failure). Triangles of face f are contiguous,
 * in face order, and each has the right-hand-rule orientation of its polygon, so its
 * normal also points to region_positive[f]. A triangle passes through unchanged; a
 * polygon with more than 3 vertices is cut by ear clipping in its own plane, with
 * exact orient2d_axis on an axis along which the plane does not project degenerately;
 * it needs no new vertex and every triangle it makes is non-degenerate.
 * Requires the checks of fm_model_validate up to coincident vertices to hold (indices in
 * range, no repeated vertex, non-zero area, planar, no two vertices of a face at the
 * same point). A polygon that ear clipping cannot cut
 * (it is not simple) gives FM_ERR_INTERSECTING_FACES naming the face (face ==
 * other_face). FM_ERR_MEMORY on allocation failure. */
fm_status fm_model_triangulate(const fm_model *m, fm_predicates *p, fm_model_triangles *out,
                               fm_error *error);
void fm_model_triangles_free(fm_model_triangles *t);

/* ------------------------------------------------------------------------------------
 * The unique input edges
 * ---------------------------------------------------------------------------------- */
typedef struct fm_model_edges {
    int64_t count;
    int64_t *vertices;     /* 2 per edge, vertices[2e] < vertices[2e+1]; edges sorted by them */
    int64_t *use_offsets;  /* count + 1: the uses of edge e are use_offsets[e] .. [e+1] */
    int64_t *use_faces;    /* the face of each use, ascending within an edge */
    int8_t *use_direction; /* +1 when the face runs vertices[2e] -> vertices[2e+1], else -1 */
} fm_model_edges;

/* Collects the polygon edges (consecutive vertices of a face, the last to the first;
 * not the diagonals of the triangulation) of every face, once per vertex pair, with the
 * faces that use each. Requires indices in range and no repeated vertex in a face, so
 * that a face uses an edge at most once. The caller frees out with fm_model_edges_free
 * (also after a failure). Runs in O(V + total face size) plus small per-vertex sorts. */
fm_status fm_model_edges_build(const fm_model *m, fm_model_edges *out, fm_error *error);
void fm_model_edges_free(fm_model_edges *e);
/* The index of edge {a, b} (either order), or -1 when no face uses it. O(log E). */
int64_t fm_model_edge_find(const fm_model_edges *e, int64_t a, int64_t b);

#endif
