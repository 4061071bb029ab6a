/*
 * support_grid_model.h -- models for the lattice tests: a grid of labelled cells whose
 * label changes become triangles (with fragments per side pair), plus dangling faults.
 * Built with the public model API; the triangles are also kept as coordinates for the
 * tests' brute-force checks.
 */
#ifndef FRAGMESH_TEST_GRID_MODEL_H
#define FRAGMESH_TEST_GRID_MODEL_H

#include <stdint.h>

#include "fragmesh.h"

typedef struct test_model {
    int n[3];
    double origin[3], size[3];
    int *label; /* per cell, -1 outside */
    fm_model *m;
    int64_t *vid;  /* grid vertex -> model vertex, -1 when unused */
    double *tri;   /* 9 doubles per triangle, for the brute-force checks */
    int64_t ntri, captri;
    int unlabelled;
    int32_t pairs[64][2]; /* one fragment per (positive, negative) pair */
    int npairs;
} test_model;

int32_t fragment_of(test_model *t, int32_t rp, int32_t rn);
int cell_label(const test_model *t, int i, int j, int k);
void grid_point(const test_model *t, const int g[3], double p[3]);
int64_t vertex_of(test_model *t, const int g[3]);
void record_triangle(test_model *t, const double *a, const double *b, const double *c);
void add_tri(test_model *t, const int64_t v[3], int32_t frag, int32_t rp, int32_t rn);
void build_grid_model(test_model *t, const int n[3], const double origin[3],
                      const double size[3], const int *label, int unlabelled);
void add_fault(test_model *t, double fx, double y0, double y1, double z0, double z1,
               int m, int32_t region);
void free_test_model(test_model *t);

/* The tests' own distance from point p to the triangle of 9 coordinates t9 (independent of
 * the core: the plane distance when the projection falls inside, else the nearest edge). */
double tri_dist(const double *p, const double *t9);

/* The lattice index g nearest to point p of the lattice origin + unit * g, and the largest
 * per-axis distance of p from that ideal position, relative to s (a point's local
 * spacing): lattice points lie within FM_LATTICE_JITTER of it. */
double lattice_offset(const double p[3], const double origin[3], double unit, double s,
                      int64_t g[3]);

#endif
