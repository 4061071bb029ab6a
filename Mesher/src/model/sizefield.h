/*
 * sizefield.h -- the local spacing of the lattice as a function of position (private).
 *
 * The boundary sizing (recover/sizing.h) places its points on the input edges and
 * triangles at the spacing the lattice has where they are, so that the boundary and the
 * lattice meet at one size. A uniform lattice has one spacing everywhere; the adaptive
 * lattice has the spacing of the graded octree's leaf that contains the point, which is
 * the floor times a power of two and changes by at most 2:1 between neighbouring leaves
 * (lattice.h). Floating point: the field only chooses where points go.
 */
#ifndef FM_SIZEFIELD_H
#define FM_SIZEFIELD_H

#include <stdint.h>

#include "fragmesh.h"
#include "model/octree.h"

typedef struct fm_size_field {
    double uniform;   /* > 0: the spacing everywhere (no leaves) */
    int64_t count;    /* leaves */
    double *leaf;     /* 4 per leaf: low corner x y z and edge */
    double *spacing;  /* per leaf */
    double largest;   /* the largest leaf spacing: the answer outside every leaf */
    fm_octree *tree;  /* the leaves' boxes */
} fm_size_field;

/* A field of spacing h > 0 everywhere. */
void fm_size_field_uniform(fm_size_field *f, double h);
/* The field of n leaves (cells: 4 per leaf, low corner and edge, as fm_lattice_points
 * cells; cells is taken over and freed with the field), each of spacing edge /
 * cell_scale. FM_ERR_MEMORY (the field is then empty and cells freed). */
fm_status fm_size_field_leaves(fm_size_field *f, double *cells, int64_t n, double cell_scale,
                               fm_error *e);
/* The spacing at x: the smallest spacing of the leaves whose closed box holds x (a point on
 * a face between two leaves gets the finer), the largest spacing outside all of them. */
double fm_size_field_at(const fm_size_field *f, const double x[3]);
void fm_size_field_free(fm_size_field *f);

#endif
