/*
 * locate.c -- exact point location in the result mesh, and the quality of its tets.
 *
 * A point lies in the closed tet (a, b, c, d), positively oriented, exactly when each of
 * orient3d(p,b,c,d), orient3d(a,p,c,d), orient3d(a,b,p,d), orient3d(a,b,c,p) is >= 0:
 * each is the tet's orientation with one vertex moved to p, i.e. the sign of p's
 * barycentric coordinate of that vertex. The predicates are exact, so a point on a face,
 * edge or vertex is in every tet that shares it, and in no other. The tets are tested on
 * the build's workers in chunks, each chunk listing its (point, tet) pairs in tet order;
 * the answers are read from the lists in chunk order, so they are those of one pass in tet
 * order for any thread count.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "common.h"
#include "improve/improve.h"
#include "kernel/predicates.h"
#include "parallel.h"
#include "result/locate.h"
#include "result/result.h"

static int in_closed_tet(fm_predicates *p, const double *x, const double *const v[4])
{
    return fm_orient3d(p, x, v[1], v[2], v[3]) >= 0 && fm_orient3d(p, v[0], x, v[2], v[3]) >= 0 &&
           fm_orient3d(p, v[0], v[1], x, v[3]) >= 0 && fm_orient3d(p, v[0], v[1], v[2], x) >= 0;
}

typedef struct {
    double x;
    int64_t point;
} by_x;

static int compare_by_x(const void *pa, const void *pb)
{
    const by_x *a = pa, *b = pb;
    if (a->x != b->x)
        return a->x < b->x ? -1 : 1;
    return a->point < b->point ? -1 : (a->point > b->point);
}

/* Tets per chunk of the location on the workers. */
#define LOCATE_CHUNK 4096

/* The (point, tet) pairs of one chunk of tets, the point in the closed tet, in tet order. */
typedef struct locate_part {
    int64_t *hit;   /* 2 per pair */
    int64_t count, cap;
} locate_part;

typedef struct locate_job {
    const fm_mesh *mesh;
    const double *xyz;
    const by_x *order;      /* the located points by x */
    int64_t m;              /* their count */
    locate_part *parts;     /* per chunk */
    fm_predicates pred[FM_MAX_THREADS];
    atomic_int oom;
} locate_job;

/* Every pair of a tet of [begin, end) and a point in its closed volume. */
static void locate_range(void *context, int64_t begin, int64_t end, int worker)
{
    locate_job *job = context;
    locate_part *part = &job->parts[begin / LOCATE_CHUNK];
    const double *points = fm_mesh_points(job->mesh);
    const int64_t *tets = fm_mesh_tets(job->mesh);
    const by_x *order = job->order;
    for (int64_t t = begin; t < end; t++) {
        const double *v[4];
        double lo[3], hi[3];
        for (int i = 0; i < 4; i++)
            v[i] = &points[3 * tets[4 * t + i]];
        for (int k = 0; k < 3; k++) {
            lo[k] = hi[k] = v[0][k];
            for (int i = 1; i < 4; i++) {
                lo[k] = v[i][k] < lo[k] ? v[i][k] : lo[k];
                hi[k] = v[i][k] > hi[k] ? v[i][k] : hi[k];
            }
        }
        /* the first candidate: the lowest position whose x is >= lo[0] */
        int64_t a = 0, b = job->m;
        while (a < b) {
            const int64_t mid = a + (b - a) / 2;
            if (order[mid].x < lo[0])
                a = mid + 1;
            else
                b = mid;
        }
        /* A point inside the tet is inside its bounding box; comparing doubles is exact. */
        for (int64_t k = a; k < job->m && order[k].x <= hi[0]; k++) {
            const int64_t i = order[k].point;
            const double *x = &job->xyz[3 * i];
            if (x[1] < lo[1] || x[1] > hi[1] || x[2] < lo[2] || x[2] > hi[2])
                continue;
            if (!in_closed_tet(&job->pred[worker], x, v))
                continue;
            if (!fm_grow((void **)&part->hit, &part->cap, 2 * (part->count + 1),
                         sizeof *part->hit)) {
                atomic_store(&job->oom, 1);
                return;
            }
            part->hit[2 * part->count] = i;
            part->hit[2 * part->count++ + 1] = t;
        }
    }
}

fm_status fm_locate_points(const fm_mesh *mesh, const double *xyz, int64_t n, int64_t *tet,
                           int64_t *other, fm_error *error)
{
    fm_error_clear(error);
    if (!mesh || (n > 0 && (!xyz || !tet)) || n < 0)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "point location needs a mesh, the points and an output array");
    if ((fm_mesh_num_points(mesh) > 0 && !fm_mesh_points(mesh)) ||
        (fm_mesh_num_tets(mesh) > 0 && (!fm_mesh_tets(mesh) || !fm_mesh_tet_regions(mesh))))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "point location needs the mesh's points, tets and tet regions, and one "
                       "of them was handed over (fm_mesh_take_array)");
    by_x *order = malloc((size_t)(n ? n : 1) * sizeof *order);
    if (!order)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory locating %lld points", (long long)n);
    /* The points sorted by x: a tet's candidates are a contiguous run of them. A point
     * with a NaN coordinate is in no tet and is left out of the sort. */
    int64_t m = 0;
    for (int64_t i = 0; i < n; i++) {
        tet[i] = -1;
        if (other)
            other[i] = -1;
        const double *x = &xyz[3 * i];
        if (x[0] == x[0] && x[1] == x[1] && x[2] == x[2])
            order[m++] = (by_x){x[0], i};
    }
    qsort(order, (size_t)m, sizeof *order, compare_by_x);

    locate_job job = {.mesh = mesh, .xyz = xyz, .order = order, .m = m};
    const int64_t nt = fm_mesh_num_tets(mesh), chunks = (nt + LOCATE_CHUNK - 1) / LOCATE_CHUNK;
    job.parts = calloc((size_t)(chunks ? chunks : 1), sizeof *job.parts);
    if (!job.parts) {
        free(order);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory locating %lld points", (long long)n);
    }
    for (int w = 0; w < FM_MAX_THREADS; w++)
        fm_predicates_init(&job.pred[w]);
    atomic_init(&job.oom, 0);
    if (m > 0)
        fm_parallel_for(fm_mesh_threads(mesh), nt, LOCATE_CHUNK, locate_range, &job);
    for (int w = 0; w < FM_MAX_THREADS; w++)
        fm_predicates_clear(&job.pred[w]);
    /* the hits in tet order: the lowest tet, then the lowest of another region */
    const int32_t *regions = fm_mesh_tet_regions(mesh);
    for (int64_t c = 0; c < chunks && !atomic_load(&job.oom); c++)
        for (int64_t h = 0; h < job.parts[c].count; h++) {
            const int64_t i = job.parts[c].hit[2 * h], t = job.parts[c].hit[2 * h + 1];
            if (tet[i] < 0)
                tet[i] = t;
            else if (other && other[i] < 0 && regions[tet[i]] != regions[t])
                other[i] = t;
        }
    for (int64_t c = 0; c < chunks; c++)
        free(job.parts[c].hit);
    free(job.parts);
    free(order);
    if (atomic_load(&job.oom))
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory locating %lld points", (long long)n);
    return FM_OK;
}

fm_status fm_mesh_locate_points(const fm_mesh *mesh, const double *xyz, int64_t n, int64_t *tet,
                                fm_error *error)
{
    return fm_locate_points(mesh, xyz, n, tet, NULL, error);
}

/* Tets per chunk of the quality on the workers; each tet writes its own angles. */
#define QUALITY_CHUNK 4096

typedef struct quality_job {
    const fm_mesh *mesh;
    double *min_degrees, *max_degrees;
} quality_job;

static void quality_range(void *context, int64_t begin, int64_t end, int worker)
{
    (void)worker;
    const quality_job *job = context;
    const double *points = fm_mesh_points(job->mesh);
    const int64_t *tets = fm_mesh_tets(job->mesh);
    for (int64_t t = begin; t < end; t++) {
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = &points[3 * tets[4 * t + i]];
        double lo, hi;
        fm_tet_dihedral_range(p, &lo, &hi);
        if (job->min_degrees)
            job->min_degrees[t] = lo;
        if (job->max_degrees)
            job->max_degrees[t] = hi;
    }
}

void fm_mesh_tet_dihedral_range(const fm_mesh *mesh, double *min_degrees, double *max_degrees)
{
    if (!fm_mesh_points(mesh) || !fm_mesh_tets(mesh)) {
        for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++) {
            if (min_degrees)
                min_degrees[t] = NAN;
            if (max_degrees)
                max_degrees[t] = NAN;
        }
        return;
    }
    quality_job job = {mesh, min_degrees, max_degrees};
    fm_parallel_for(fm_mesh_threads(mesh), fm_mesh_num_tets(mesh), QUALITY_CHUNK, quality_range,
                    &job);
}
