/*
 * support_excuse.h -- the dihedral angles of a tet and the excuse rule of
 * shared/tools/unforced_bad.py, recomputed from the input triangles alone in long double
 * (acos of normalised dot products, not the mesher's formulas), for any threshold.
 *
 * A bad tet is excused when one of its points is at the coordinates of a sharp input
 * vertex (a triangle corner angle below the threshold, or the end of a sharp edge) or
 * within eps of a sharp input edge (two of its triangles' half-planes less than the
 * threshold apart).
 */
#ifndef SUPPORT_EXCUSE_H
#define SUPPORT_EXCUSE_H

#include <stdint.h>

#include "model/model.h"

/* The smallest and largest dihedral angle of tet x in degrees. */
void excuse_dihedral_range(const double *const x[4], long double *lo, long double *hi);

typedef struct {
    int64_t a, b;         /* a < b */
    long double dihedral; /* smallest angle between two half-planes; 360: one triangle */
} excuse_edge;

typedef struct {
    const fm_model *m;
    long double threshold;   /* degrees */
    long double *corner;     /* per input vertex: its smallest corner angle */
    uint8_t *sharp_vertex;   /* the checker's sharp vertices */
    excuse_edge *edges;      /* sorted by (a, b) */
    int64_t ne;
    long double eps;         /* 1e-9 of the model's bounding-box diagonal */
} excuse_features;

/* The features of m's triangles (every face must be a triangle: CHECKed). */
void excuse_build(excuse_features *f, const fm_model *m, long double threshold);
void excuse_free(excuse_features *f);
/* The input edge (a, b), NULL when there is none. */
const excuse_edge *excuse_find_edge(const excuse_features *f, int64_t a, int64_t b);
/* Whether x is within eps of the segment of input edge e. */
int excuse_on_segment(const excuse_features *f, const excuse_edge *e, const double *x,
                      long double eps);
/* Whether point x is at a sharp vertex's coordinates or on a sharp edge. */
int excuse_point(const excuse_features *f, const double *x);

#endif
