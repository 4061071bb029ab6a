/*
 * balance.c -- the regions of an interface stage split into parts of about equal work
 * (fm_interfaces_balance).
 *
 * A region's work is estimated from what its part build will make: lattice tets in its
 * volume (a body-centred or cubic lattice of spacing h gives about 12 tets per h^3; the
 * adaptive lattice's floor overestimates, which only weights such regions more) and a few
 * tets per frozen triangle on its boundary. Volumes come from the interface triangles by
 * the divergence theorem, relative to the points' centre. The split is the longest-first
 * greedy rule: regions by decreasing weight, each to the lightest part, so that the
 * heaviest part is within 4/3 of the best split's.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "parts/parts.h"

/* Tets per h^3 of a lattice of spacing h, and per frozen triangle (estimates). */
#define TETS_PER_CUBE 12.0
#define TETS_PER_TRIANGLE 2.0

typedef struct {
    int32_t region;
    double weight;
} region_weight;

/* Heaviest first; equal weights by ascending region, so the order is total. */
static int compare_heaviest(const void *pa, const void *pb)
{
    const region_weight *a = pa, *b = pb;
    if (a->weight != b->weight)
        return a->weight < b->weight ? 1 : -1;
    return (a->region > b->region) - (a->region < b->region);
}

/* weight[r] for every region of ifc (num_regions entries); triangles: num_regions
 * entries of scratch. The volumes are summed in cubes of the spacing h, from coordinates
 * taken relative to the points' centre and divided by h: these stay within the lattice's
 * extent in spacings, so their cubes neither overflow nor underflow whatever the model's
 * units. Without a lattice (h = 0) only the triangles count. */
static void region_weights(const fm_interfaces *ifc, double *weight, int64_t *triangles)
{
    const int32_t nr = ifc->num_regions;
    const double h = ifc->spacing;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int64_t i = 0; i < ifc->num_points && h > 0; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], ifc->xyz[3 * i + k]);
            hi[k] = fmax(hi[k], ifc->xyz[3 * i + k]);
        }
    const double c[3] = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
    double *cubes = weight; /* the volumes first, turned into weights below */
    for (int32_t r = 0; r < nr; r++) {
        cubes[r] = 0;
        triangles[r] = 0;
    }
    for (int64_t t = 0; t < ifc->num_triangles; t++) {
        const int32_t pos = ifc->triangle_positive[t], neg = ifc->triangle_negative[t];
        if (pos == neg)
            continue; /* inside one region: no boundary of it */
        double det = 0;
        if (h > 0) {
            double p[3][3];
            for (int j = 0; j < 3; j++)
                for (int k = 0; k < 3; k++)
                    p[j][k] = (ifc->xyz[3 * ifc->triangles[3 * t + j] + k] - c[k]) / h;
            det = (p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
                   p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
                   p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0])) / 6.0;
        }
        if (neg >= 0 && neg < nr) {
            cubes[neg] += det;
            triangles[neg]++;
        }
        if (pos >= 0 && pos < nr) {
            cubes[pos] -= det;
            triangles[pos]++;
        }
    }
    for (int32_t r = 0; r < nr; r++)
        weight[r] = TETS_PER_CUBE * fmax(cubes[r], 0) + TETS_PER_TRIANGLE * (double)triangles[r];
}

fm_status fm_interfaces_balance(fm_interfaces *ifc, int32_t parts, fm_error *error)
{
    if (!ifc || parts < 1)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "fm_interfaces_balance needs interfaces and parts >= 1 (here %d)",
                       (int)parts);
    const int32_t nr = ifc->num_regions;
    double *weight = malloc((size_t)(nr ? nr : 1) * sizeof *weight);
    double *load = calloc((size_t)parts, sizeof *load);
    region_weight *order = malloc((size_t)(nr ? nr : 1) * sizeof *order);
    int64_t *triangles = malloc((size_t)(nr ? nr : 1) * sizeof *triangles);
    if (!weight || !load || !order || !triangles) {
        free(weight);
        free(load);
        free(order);
        free(triangles);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    region_weights(ifc, weight, triangles);
    for (int32_t r = 0; r < nr; r++)
        order[r] = (region_weight){r, weight[r]};
    qsort(order, (size_t)nr, sizeof *order, compare_heaviest);
    for (int32_t i = 0; i < nr; i++) {
        int32_t lightest = 0;
        for (int32_t p = 1; p < parts; p++)
            if (load[p] < load[lightest])
                lightest = p;
        ifc->part_of_region[order[i].region] = lightest;
        load[lightest] += order[i].weight;
    }
    ifc->num_parts = parts;
    free(weight);
    free(load);
    free(order);
    free(triangles);
    return FM_OK;
}
