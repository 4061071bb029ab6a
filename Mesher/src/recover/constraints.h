/*
 * constraints.h -- the constraint record: which mesh vertices lie on which input edge or
 * input triangle.
 *
 * Membership is combinatorial: a Steiner point created on an input edge or triangle is
 * recorded as lying on it when it is created, and never re-decided from its (rounded)
 * coordinates. The chain of an input edge is its two input vertices plus the Steiner
 * points recorded on it, ordered along the edge; consecutive chain vertices are the
 * edge's subsegments. The vertex set of an input triangle is its corners, the chains of
 * its three edges and the Steiner points recorded on the triangle itself.
 */
#ifndef FM_CONSTRAINTS_H
#define FM_CONSTRAINTS_H

#include <stdint.h>

#include "fragmesh.h"
#include "kernel/delaunay.h"

typedef struct fm_constraints {
    /* the input triangles (the model's faces, polygons cut into triangles) */
    int64_t num_triangles;
    const int64_t *tri_vertices;   /* 3 per triangle (model vertex ids) */
    const int64_t *tri_face;       /* the input face of each triangle */
    int64_t *tri_edges;            /* 3 per triangle: edge of (v0,v1), (v1,v2), (v2,v0) */
    /* the unique edges of the triangles (polygon diagonals included) */
    int64_t num_edges;
    int64_t *edge_vertices;        /* 2 per edge */
    /* per mesh vertex: kind (fm_point_kind), owner (edge or triangle id, -1 for input and
     * lattice points) and the next vertex with the same owner (-1 ends the list) */
    int64_t num_vertices, vertex_capacity;
    uint8_t *kind;
    int64_t *owner;
    int64_t *next_same_owner;
    int64_t *edge_first;           /* per edge: its first Steiner point, -1 if none */
    int64_t *tri_first;            /* per triangle: its first Steiner point, -1 if none */
} fm_constraints;

/* Builds the edge list of the triangles and an empty Steiner record for a mesh whose
 * vertices 0..num_vertices-1 are model (or lattice) vertices. The triangle arrays are
 * borrowed, not copied. */
fm_status fm_constraints_init(fm_constraints *c, int64_t num_triangles,
                              const int64_t *tri_vertices, const int64_t *tri_face,
                              int64_t num_vertices, fm_error *error);
void fm_constraints_clear(fm_constraints *c);

/* Records mesh vertex v (== c->num_vertices) with its kind and owner. */
fm_status fm_constraints_add_vertex(fm_constraints *c, int64_t v, fm_point_kind kind,
                                    int64_t owner, fm_error *error);

/* The chain of edge e from edge_vertices[2e] to edge_vertices[2e+1], written into
 * *chain (grown with realloc as needed); returns its length, or -1 on allocation failure. */
int64_t fm_edge_chain(const fm_constraints *c, const fm_tetmesh *m, int64_t e,
                      int64_t **chain, int64_t *capacity);

/* +1 when tet t of mesh m lies on the positive side of input triangle tri through its
 * face f (a mesh face on tri), -1 on the negative side. Exact: the face and the input
 * triangle are projected on tri's dominant axis. */
int fm_side_of_triangle(fm_tetmesh *m, const fm_constraints *c, uint32_t t, int f,
                        int64_t tri);

#endif
