/*
 * frozen.h -- the check that a build with frozen input faces left them as they were
 * (private; the pipeline runs it after recovery in that mode, pipeline.h).
 */
#ifndef FM_FROZEN_H
#define FM_FROZEN_H

#include <stdint.h>

#include "fragmesh.h"
#include "kernel/mesh.h"
#include "recover/constraints.h"

/* The frozen edges a failed attempt split, for the next attempt to keep the lattice
 * farther from: edge i (its two model vertices, smaller first) gets a ball of radius
 * 2^level[i] x its length around its midpoint, the level growing each time it is split
 * again. */
typedef struct fm_frozen_protect {
    int64_t count, capacity;
    int64_t *ends;     /* 2 per edge */
    int *level;
    int64_t grown;     /* edges added or grown by the last check */
} fm_frozen_protect;

void fm_frozen_protect_free(fm_frozen_protect *p);

/* FM_ERR_RECOVERY_FAILED when recovery recorded a Steiner point on an input edge or
 * triangle (the vertices from num_model_vertices on, of kind FM_POINT_EDGE or
 * FM_POINT_FACE): a frozen triangle could not be recovered without a split. The error
 * names the input face of the first such point (error->face), the point and its
 * coordinates, and the message counts the frozen triangles and edges split; the edges
 * split (and those of the triangles split) go to protect when it is not NULL. */
fm_status fm_frozen_check(const fm_constraints *con, const fm_tetmesh *mesh,
                          int64_t num_model_vertices, fm_frozen_protect *protect,
                          fm_error *error);

/* A frozen edge must stay an edge of the Delaunay tetrahedralization, so no lattice point
 * may enter the ball it needs empty: its diametral ball, grown by this factor for the
 * spheres through its ends that are a little larger. The lattice guard keeps points off
 * the ball of an edge much shorter than the spacing; the balls of the long ones (which
 * the boundary sizing leaves where its points would come close to another face) are
 * cleared here. */
#define FM_FROZEN_BALL 1.1

/* Removes from the count lattice points (3 doubles each, kept in order) those inside the
 * grown diametral ball of an edge of con (its ends are points of xyz) or in the ball of a
 * protected edge (protect may be NULL). FM_ERR_MEMORY. */
fm_status fm_frozen_clear_edge_balls(const fm_constraints *con, const double *xyz,
                                     const fm_frozen_protect *protect, double *lattice,
                                     int64_t *count, fm_error *error);

#endif
