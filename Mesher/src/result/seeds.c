/*
 * seeds.c -- region seeds on the result: which region each seed point lies in, holes made
 * exterior and removed, regions renamed after their seeds, the statistics made final.
 *
 * Regions are looked up in a sorted table of the ids the mesh uses (tets and triangle
 * sides), so that ids need not be dense: a second call sees the ids the first one gave.
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "result/locate.h"
#include "result/result.h"

typedef struct {
    int32_t *id;       /* the region ids the mesh uses, ascending */
    int64_t count;
    int64_t *first;    /* per region: its first seed with an id >= 0, or -1 */
    int64_t *hole;     /* per region: its first seed with a negative id, or -1 */
    int32_t *final;    /* per region: its id after the call, valid where named[] is set */
    uint8_t *named;
} region_table;

static int compare_int32(const void *pa, const void *pb)
{
    const int32_t a = *(const int32_t *)pa, b = *(const int32_t *)pb;
    return (a > b) - (a < b);
}

static int64_t region_index(const region_table *r, int32_t id)
{
    int64_t a = 0, b = r->count;
    while (a < b) {
        const int64_t mid = a + (b - a) / 2;
        if (r->id[mid] < id)
            a = mid + 1;
        else
            b = mid;
    }
    return a; /* every id looked up is in the table */
}

static void region_table_free(region_table *r)
{
    free(r->id);
    free(r->first);
    free(r->hole);
    free(r->final);
    free(r->named);
}

static fm_status region_table_build(const fm_mesh_arrays *a, region_table *r, fm_error *error)
{
    memset(r, 0, sizeof *r);
    const int64_t nt = *a->num_tets, nc = *a->num_triangles, all = nt + 2 * nc;
    r->id = malloc((size_t)(all ? all : 1) * sizeof *r->id);
    if (!r->id)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    int64_t n = 0;
    for (int64_t t = 0; t < nt; t++)
        r->id[n++] = a->tet_regions[t];
    for (int64_t t = 0; t < nc; t++) {
        if (a->triangle_positive[t] >= 0)
            r->id[n++] = a->triangle_positive[t];
        if (a->triangle_negative[t] >= 0)
            r->id[n++] = a->triangle_negative[t];
    }
    qsort(r->id, (size_t)n, sizeof *r->id, compare_int32);
    int64_t unique = 0;
    for (int64_t i = 0; i < n; i++)
        if (i == 0 || r->id[i] != r->id[unique - 1])
            r->id[unique++] = r->id[i];
    r->count = unique;
    const size_t k = (size_t)(unique ? unique : 1);
    r->first = malloc(k * sizeof *r->first);
    r->hole = malloc(k * sizeof *r->hole);
    r->final = malloc(k * sizeof *r->final);
    r->named = calloc(k, 1);
    if (!r->first || !r->hole || !r->final || !r->named)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t i = 0; i < unique; i++)
        r->first[i] = r->hole[i] = -1;
    return FM_OK;
}

/* Where each seed lies and what it does, in seed order; the regions' first seeds and
 * holes into the table. */
static void classify_seeds(const fm_mesh_arrays *a, const int64_t *tet, const int64_t *other,
                           const int32_t *ids, int64_t n, int rename, region_table *r,
                           fm_seed_result *out)
{
    for (int64_t s = 0; s < n; s++) {
        fm_seed_result *o = &out[s];
        o->found_region = o->region = FM_EXTERIOR;
        o->other_region = FM_EXTERIOR;
        o->other_seed = -1;
        if (tet[s] < 0) {
            o->outcome = FM_SEED_OUTSIDE;
            continue;
        }
        o->found_region = a->tet_regions[tet[s]];
        if (other[s] >= 0) {
            o->other_region = a->tet_regions[other[s]];
            o->outcome = FM_SEED_ON_INTERFACE;
            continue;
        }
        const int64_t k = region_index(r, o->found_region);
        const int32_t wanted = ids ? ids[s] : 0;
        if (wanted < 0) {
            o->outcome = FM_SEED_HOLE;
            if (r->hole[k] < 0)
                r->hole[k] = s;
        } else if (r->first[k] >= 0) {
            o->outcome = FM_SEED_REPEATED;
            o->other_seed = r->first[k];
        } else {
            r->first[k] = s;
            o->outcome = !rename && ids && wanted != o->found_region ? FM_SEED_OTHER_REGION
                                                                     : FM_SEED_APPLIED;
        }
    }
}

/* The id a region ends with; regions first met here are numbered from *next when the
 * seeds rename (in the order they are met), else keep their id. */
static int32_t final_id(region_table *r, int32_t id, int renumber, int64_t *next)
{
    if (id < 0)
        return id;
    const int64_t k = region_index(r, id);
    if (!r->named[k]) {
        r->final[k] = renumber ? (int32_t)(*next)++ : id;
        r->named[k] = 1;
    }
    return r->final[k];
}

static int compare_pair(const void *pa, const void *pb)
{
    const int64_t *a = pa, *b = pb;
    return a[0] != b[0] ? (a[0] > b[0]) - (a[0] < b[0]) : (a[1] > b[1]) - (a[1] < b[1]);
}

/* Seeds whose regions end with one id (two seeds gave it): the seed of the highest region
 * of them names the merged region, the others say so. */
static fm_status resolve_shared_ids(const region_table *r, int64_t n, fm_seed_result *out,
                                    fm_error *error)
{
    int64_t *pairs = malloc((size_t)(n ? n : 1) * 2 * sizeof *pairs); /* final id, seed */
    if (!pairs)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    int64_t np = 0;
    for (int64_t k = 0; k < r->count; k++)
        if (r->first[k] >= 0 && r->hole[k] < 0) {
            pairs[2 * np] = r->final[k];
            pairs[2 * np + 1] = k;
            np++;
        }
    qsort(pairs, (size_t)np, 2 * sizeof *pairs, compare_pair);
    for (int64_t i = 0; i + 1 < np; i++)
        if (pairs[2 * i] == pairs[2 * i + 2]) {
            int64_t last = i + 1;
            while (last + 1 < np && pairs[2 * last + 2] == pairs[2 * i])
                last++;
            const int64_t winner = r->first[pairs[2 * last + 1]];
            for (int64_t j = i; j < last; j++) {
                fm_seed_result *o = &out[r->first[pairs[2 * j + 1]]];
                o->outcome = FM_SEED_SHARED_ID;
                o->other_seed = winner;
            }
            i = last;
        }
    free(pairs);
    return FM_OK;
}

/* Drops the tets of exterior regions and the triangles exterior on both sides, keeping
 * the order of the rest; the points stay, so point indices do not change. */
static void remove_exterior(fm_mesh_arrays *a)
{
    int64_t kept = 0;
    for (int64_t t = 0; t < *a->num_tets; t++) {
        if (a->tet_regions[t] < 0)
            continue;
        memmove(&a->tets[4 * kept], &a->tets[4 * t], 4 * sizeof *a->tets);
        a->tet_regions[kept] = a->tet_regions[t];
        if (a->tet_forced)
            a->tet_forced[kept] = a->tet_forced[t];
        if (a->tet_forced_kind)
            a->tet_forced_kind[kept] = a->tet_forced_kind[t];
        if (a->tet_forced_ids)
            memmove(&a->tet_forced_ids[2 * kept], &a->tet_forced_ids[2 * t],
                    2 * sizeof *a->tet_forced_ids);
        kept++;
    }
    *a->num_tets = kept;
    kept = 0;
    for (int64_t t = 0; t < *a->num_triangles; t++) {
        if (a->triangle_positive[t] < 0 && a->triangle_negative[t] < 0)
            continue;
        memmove(&a->triangles[3 * kept], &a->triangles[3 * t], 3 * sizeof *a->triangles);
        a->triangle_faces[kept] = a->triangle_faces[t];
        a->triangle_fragments[kept] = a->triangle_fragments[t];
        a->triangle_positive[kept] = a->triangle_positive[t];
        a->triangle_negative[kept] = a->triangle_negative[t];
        kept++;
    }
    *a->num_triangles = kept;
}

/* The statistics of the counts the seeds change. */
static fm_status final_statistics(fm_mesh_arrays *a, fm_error *error)
{
    a->stats->tets = *a->num_tets;
    a->stats->constrained_triangles = *a->num_triangles;
    const int64_t nt = *a->num_tets;
    int32_t *ids = malloc((size_t)(nt ? nt : 1) * sizeof *ids);
    if (!ids)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    memcpy(ids, a->tet_regions, (size_t)nt * sizeof *ids);
    qsort(ids, (size_t)nt, sizeof *ids, compare_int32);
    int64_t regions = 0;
    for (int64_t t = 0; t < nt; t++)
        regions += t == 0 || ids[t] != ids[t - 1];
    free(ids);
    a->stats->regions = regions;
    return FM_OK;
}

fm_status fm_mesh_apply_region_seeds(fm_mesh *mesh, const double *xyz, const int32_t *region_ids,
                                     int64_t n, int rename, fm_seed_result *results,
                                     fm_error *error)
{
    fm_error_clear(error);
    if (!mesh || n < 0 || (n > 0 && (!xyz || !results)))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "region seeds need a mesh, the seed points and a result array");
    if (n == 0)
        return FM_OK;
    fm_mesh_arrays a;
    fm_mesh_arrays_of(mesh, &a);
    if ((*a.num_tets > 0 && (!a.tets || !a.tet_regions)) ||
        (*a.num_triangles > 0 && (!a.triangles || !a.triangle_faces || !a.triangle_fragments ||
                                  !a.triangle_positive || !a.triangle_negative)))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "region seeds need the mesh's tets, tet regions and constrained "
                       "triangles, and one of their arrays was handed over "
                       "(fm_mesh_take_array)");
    int64_t *tet = malloc((size_t)n * 2 * sizeof *tet); /* the seed's tet, then other[] */
    region_table r;
    fm_status s = region_table_build(&a, &r, error);
    if (s == FM_OK && !tet)
        s = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    if (s == FM_OK)
        s = fm_locate_points(mesh, xyz, n, tet, tet + n, error);
    if (s != FM_OK) {
        free(tet);
        region_table_free(&r);
        return s;
    }
    const int renumber = rename && region_ids;
    classify_seeds(&a, tet, tet + n, region_ids, n, renumber, &r, results);
    free(tet);

    /* Holes first; then, when the seeds rename, each seeded region takes its seed's id
     * and the others follow the largest of them in the order the mesh meets them. */
    int64_t next = 0;
    for (int64_t k = 0; k < r.count; k++) {
        if (r.hole[k] >= 0) {
            r.final[k] = FM_EXTERIOR;
            r.named[k] = 1;
        }
        if (renumber && r.first[k] >= 0) {
            const int32_t id = region_ids[r.first[k]];
            if (!r.named[k]) {
                r.final[k] = id;
                r.named[k] = 1;
            }
            next = id + (int64_t)1 > next ? id + (int64_t)1 : next;
        }
    }
    int64_t unnamed = 0;
    for (int64_t k = 0; k < r.count; k++)
        unnamed += !r.named[k];
    if (next + unnamed > (int64_t)INT32_MAX + 1) {
        region_table_free(&r);
        return fm_fail(error, FM_ERR_REGION_LABEL, -1, -1, -1, -1, -1,
                       "%lld regions without a seed cannot be numbered after the largest "
                       "seed id %lld",
                       (long long)unnamed, (long long)(next - 1));
    }
    for (int64_t t = 0; t < *a.num_tets; t++)
        a.tet_regions[t] = final_id(&r, a.tet_regions[t], renumber, &next);
    for (int64_t t = 0; t < *a.num_triangles; t++)
        a.triangle_positive[t] = final_id(&r, a.triangle_positive[t], renumber, &next);
    for (int64_t t = 0; t < *a.num_triangles; t++)
        a.triangle_negative[t] = final_id(&r, a.triangle_negative[t], renumber, &next);

    for (int64_t i = 0; i < n; i++) {
        fm_seed_result *o = &results[i];
        if (o->outcome == FM_SEED_OUTSIDE || o->outcome == FM_SEED_ON_INTERFACE)
            continue;
        const int64_t k = region_index(&r, o->found_region);
        o->region = r.final[k];
        if (r.hole[k] >= 0 && (o->outcome == FM_SEED_APPLIED || o->outcome == FM_SEED_OTHER_REGION)) {
            o->outcome = FM_SEED_IN_HOLE;
            o->other_seed = r.hole[k];
        }
    }
    s = resolve_shared_ids(&r, n, results, error);
    int holes = 0;
    for (int64_t k = 0; k < r.count; k++)
        holes |= r.hole[k] >= 0;
    region_table_free(&r);
    if (s != FM_OK)
        return s;
    if (holes)
        remove_exterior(&a);
    return final_statistics(&a, error);
}
