/*
 * sizefield.c -- the local spacing of the lattice as a function of position (sizefield.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "model/sizefield.h"

void fm_size_field_uniform(fm_size_field *f, double h)
{
    memset(f, 0, sizeof *f);
    f->uniform = h;
    f->largest = h;
}

fm_status fm_size_field_leaves(fm_size_field *f, double *cells, int64_t n, double cell_scale,
                               fm_error *e)
{
    memset(f, 0, sizeof *f);
    double *boxes = malloc((size_t)(n > 0 ? n : 1) * 6 * sizeof *boxes);
    f->spacing = malloc((size_t)(n > 0 ? n : 1) * sizeof *f->spacing);
    if (!boxes || !f->spacing) {
        free(boxes);
        free(cells);
        free(f->spacing);
        memset(f, 0, sizeof *f);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory indexing %lld lattice cells", (long long)n);
    }
    f->leaf = cells;
    f->count = n;
    for (int64_t i = 0; i < n; i++) {
        const double *c = &cells[4 * i];
        for (int a = 0; a < 3; a++) {
            boxes[6 * i + a] = c[a];
            boxes[6 * i + 3 + a] = c[a] + c[3];
        }
        f->spacing[i] = c[3] / cell_scale;
        f->largest = fmax(f->largest, f->spacing[i]);
    }
    fm_status s = fm_octree_build(boxes, n, FM_OCTREE_LEAF_SIZE, FM_OCTREE_MAX_DEPTH, &f->tree);
    free(boxes);
    if (s != FM_OK) {
        fm_size_field_free(f);
        return fm_fail(e, s, -1, -1, -1, -1, -1, "could not index %lld lattice cells",
                       (long long)n);
    }
    return FM_OK;
}

typedef struct probe {
    const fm_size_field *f;
    double best;
} probe;

static int visit(void *user, int64_t i)
{
    probe *p = user;
    if (p->f->spacing[i] < p->best)
        p->best = p->f->spacing[i];
    return 0;
}

double fm_size_field_at(const fm_size_field *f, const double x[3])
{
    if (f->uniform > 0 || !f->tree)
        return f->largest;
    probe p = {f, INFINITY};
    fm_octree_query(f->tree, x, x, visit, &p);
    return p.best < INFINITY ? p.best : f->largest;
}

void fm_size_field_free(fm_size_field *f)
{
    if (!f)
        return;
    fm_octree_free(f->tree);
    free(f->leaf);
    free(f->spacing);
    memset(f, 0, sizeof *f);
}
