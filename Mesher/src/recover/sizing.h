/*
 * sizing.h -- the boundary sizing pass: points on the input edges and inside the input
 * triangles, at about the lattice spacing, made before the Delaunay step so that the
 * boundary and the lattice have the same size where they meet.
 *
 * Without it a fine lattice meets input triangles many spacings wide: the lattice guard
 * keeps its points >= 0.5 h off the faces, and the tets between the first lattice layer
 * and a face whose only vertices are its corners are slivers the improvement cannot
 * remove without splitting the face.
 *
 * The points (h: the lattice's spacing where the point goes, fm_size_field_at; one
 * value for a uniform lattice, the leaf's for the adaptive one):
 *   - on every input edge of length L > FM_SIZING_EDGE_RATIO x h (the smallest h at its
 *     ends and midpoint): the first point from each end at the power-of-two distance
 *     nearest h there (the protecting shells of
 *     fm_split_subsegment, so that edges meeting at a small angle are split on the same
 *     spheres around their common vertex and recovery keeps terminating), the rest at
 *     steps of about the local h between them (equal steps of the integral of 1 / h);
 *     an edge too short for two shell points gets
 *     the one point fm_split_subsegment's first split would make;
 *   - inside every input triangle: the nodes of an equilateral grid of edge h in its
 *     plane, rows parallel to its longest edge, that are >= FM_SIZING_FACE_MARGIN x h
 *     from its three edges (graded: h is the smallest on the triangle, and where the
 *     local h is 2^k times that only the nodes of the grid of edge 2^k h are kept, with
 *     the margin of that grid) (a subsegment of length ~h then has no face point in its
 *     diametral ball, and no face point is near a corner);
 *   - a face point closer than FM_LATTICE_GUARD_FACTOR x h to an input triangle it does
 *     not lie on is dropped, as lattice points are (it would make a short edge to that
 *     triangle: a small feature); an edge gets none of its points when one of them would
 *     be that close to a triangle it does not lie on or to another edge of a triangle it
 *     does (a needle, edges meeting at a small angle): recovery protects those with its
 *     own shells, and a gap in the edge's points would put a subsegment next to an input
 *     vertex that does not end on a shell. Dropping points never breaks recovery.
 * Each point is recorded with its kind (FM_POINT_EDGE, owner the edge id of the
 * constraint record; FM_POINT_FACE, owner the input triangle) so that recovery and the
 * improvement treat it as lying on that edge or triangle. Coordinates are the rounded
 * doubles of the construction; membership is never re-decided from them.
 */
#ifndef FM_SIZING_H
#define FM_SIZING_H

#include <stdint.h>

#include "model/model.h"
#include "model/sizefield.h"
#include "recover/constraints.h"

/* An edge is split when longer than this many spacings: the pass is for input triangles
 * much larger than the lattice, and splitting edges of ~2 h once only perturbed meshes
 * that were good already (t16: 4 unforced bad tets after improvement at 1.5, 0 at 2). */
#define FM_SIZING_EDGE_RATIO 2.0
/* Face points keep this many spacings from their triangle's edges: above the 0.5 of a
 * subsegment's diametral ball, below the 0.87 of a grid row, so that the first row of an
 * edge is kept. */
#define FM_SIZING_FACE_MARGIN 0.6

typedef struct fm_sizing_points {
    int64_t count;
    double *xyz;     /* 3 per point */
    uint8_t *kind;   /* FM_POINT_EDGE or FM_POINT_FACE */
    int64_t *owner;  /* the edge (of con) or input triangle the point lies on */
} fm_sizing_points;

/* The sizing points of the input edges and triangles of con (built on the triangles of
 * model) for the spacing of field (h above: the field's spacing where the point goes),
 * edge points first (by edge), then face points (by
 * triangle); deterministic. The caller frees *out with fm_sizing_points_free (also after
 * a failure). FM_ERR_ARGUMENT when more than FM_LATTICE_MAX_CANDIDATES points would be
 * made (h is far too small for the model), FM_ERR_MEMORY. */
fm_status fm_boundary_sizing(const fm_model *model, const fm_constraints *con,
                             const fm_size_field *field, fm_sizing_points *out,
                             fm_error *error);
void fm_sizing_points_free(fm_sizing_points *p);

#endif
