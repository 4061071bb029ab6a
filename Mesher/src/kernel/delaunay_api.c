/*
 * delaunay_api.c -- the public fm_delaunay handle of fragmesh.h: the Delaunay
 * tetrahedralization of a caller's point set, compacted to its finite tets.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "kernel/delaunay.h"
#include "kernel/hilbert.h"


struct fm_delaunay {
    fm_tetmesh mesh;
    int32_t *dup_of;
    int64_t num_points, num_duplicates;
    double seconds, cpu_seconds;
};

void fm_delaunay_options_default(fm_delaunay_options *options)
{
    options->seed = 1;
    options->progress = NULL;
    options->progress_user = NULL;
}

fm_status fm_delaunay_create(const double *xyz, int64_t n, const fm_delaunay_options *options,
                             fm_delaunay **out, fm_error *error)
{
    fm_error_clear(error);
    if (!out)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no output handle given");
    *out = NULL;
    if (!xyz && n > 0)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no point array given");
    if (n < 4)
        return fm_fail(error, FM_ERR_DEGENERATE_INPUT, -1, -1, -1, -1, -1,
                       "%lld points given; a tetrahedralization needs at least 4",
                       (long long)n);
    if (n > INT32_MAX)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "%lld points given; at most %d are supported", (long long)n, INT32_MAX);
    for (int64_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(xyz[3 * i + k]))
                return fm_fail(error, FM_ERR_NONFINITE, -1, -1, i, -1, -1,
                               "point %lld has a non-finite coordinate (%g, %g, %g)",
                               (long long)i, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    fm_delaunay_options defaults;
    if (!options) {
        fm_delaunay_options_default(&defaults);
        options = &defaults;
    }
    double start = fm_seconds(), cpu_start = fm_cpu_seconds();
    fm_delaunay *d = calloc(1, sizeof *d);
    if (!d)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    fm_tetmesh *m = &d->mesh;
    fm_tetmesh_init(m);
    d->num_points = n;
    d->dup_of = fm_big_malloc((size_t)n * sizeof *d->dup_of);
    m->vertex_id = fm_big_malloc((size_t)n * sizeof *m->vertex_id);
    /* About 6.75 tets per point for uniform points, plus the hull's infinite ones: 7 per
     * point avoids growing (a copy) in that case; growth covers the rest. */
    fm_status s = d->dup_of && m->vertex_id
                      ? fm_tetmesh_reserve(m, n, 7 * n + 64, error)
                      : fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                                "out of memory for %lld points", (long long)n);
    if (s == FM_OK) {
        /* The handle reads only tets and neighbours: no vertex hints (the insertion and
         * the compaction skip them when the array is absent). */
        free(m->vertex_tet);
        m->vertex_tet = NULL;
        /* Every temporary of the ordering lives in the tet array, which no tet uses yet
         * and whose pages the insertion touches anyway: fresh scratch memory would cost
         * its first-touch page faults on top (7 n tet slots of 32 bytes hold the 24 n
         * bytes). The vertices are stored in insertion order straight from the caller's
         * array (much better memory locality), and each keeps the caller's index as its
         * id, which is also its id for the symbolic perturbation. */
        char *scratch = (char *)m->tets;
        size_t scratch_bytes = (size_t)m->slot_capacity * sizeof(fm_tet);
        int32_t *order = (int32_t *)(void *)scratch;
        size_t order_bytes = ((size_t)n * sizeof *order + 63) & ~(size_t)63;
        s = fm_brio_hilbert_order_in(xyz, n, options->seed, order, scratch + order_bytes,
                                     scratch_bytes - order_bytes, error);
        if (s == FM_OK) {
            double *dst = m->xyz;
            for (int64_t i = 0; i < n; i++) {
                const double *src = &xyz[3 * (size_t)order[i]];
                dst[3 * i] = src[0];
                dst[3 * i + 1] = src[1];
                dst[3 * i + 2] = src[2];
                m->vertex_id[i] = order[i];
                d->dup_of[i] = (int32_t)i;
            }
            m->num_vertices = n;
            fm_dt dt;
            fm_dt_init(&dt, m);
            dt.skip_final_hints = 1;
            s = fm_dt_insert_points(&dt, n, options->progress, options->progress_user,
                                    d->dup_of, m->vertex_id, error);
            fm_dt_clear(&dt);
        }
    }
    if (s == FM_OK)
        s = fm_tetmesh_compact_finite(m, error); /* (borrows the marks as scratch) */
    if (s != FM_OK) {
        fm_delaunay_free(d);
        return s;
    }
    free(m->tet_mark);
    m->tet_mark = NULL;
    for (int64_t i = 0; i < n; i++)
        d->num_duplicates += d->dup_of[i] != i;
    d->seconds = fm_seconds() - start;
    d->cpu_seconds = fm_cpu_seconds() - cpu_start;
    *out = d;
    return FM_OK;
}

void fm_delaunay_free(fm_delaunay *d)
{
    if (!d)
        return;
    fm_tetmesh_clear(&d->mesh);
    free(d->dup_of);
    free(d);
}

int64_t fm_delaunay_num_points(const fm_delaunay *d) { return d ? d->num_points : 0; }
int64_t fm_delaunay_num_tets(const fm_delaunay *d) { return d ? (int64_t)d->mesh.num_slots : 0; }
int64_t fm_delaunay_num_duplicates(const fm_delaunay *d) { return d ? d->num_duplicates : 0; }

int64_t fm_delaunay_duplicate_of(const fm_delaunay *d, int64_t i)
{
    if (!d || i < 0 || i >= d->num_points)
        return -1;
    return d->dup_of[i];
}

void fm_delaunay_tet(const fm_delaunay *d, int64_t t, int32_t v[4], int64_t nb[4])
{
    if (!d || t < 0 || t >= (int64_t)d->mesh.num_slots)
        return;
    for (int i = 0; i < 4; i++) {
        if (v)
            v[i] = (int32_t)fm_vertex_id(&d->mesh, d->mesh.tets[t].v[i]);
        if (nb) {
            fm_ref r = d->mesh.tets[t].n[i];
            nb[i] = r == FM_NOREF ? -1 : (int64_t)fm_ref_tet(r);
        }
    }
}

void fm_delaunay_predicate_counts(const fm_delaunay *d, fm_predicate_counts *counts)
{
    if (d && counts)
        *counts = d->mesh.pred.counts;
}

double fm_delaunay_seconds(const fm_delaunay *d) { return d ? d->seconds : 0.0; }
double fm_delaunay_cpu_seconds(const fm_delaunay *d) { return d ? d->cpu_seconds : 0.0; }
