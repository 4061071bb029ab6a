/*
 * parts.c -- a result split into parts of whole regions (fm_mesh_region_parts).
 *
 * The regions are balanced by their tet counts with the longest-first greedy rule: taking
 * the regions by decreasing weight, each to the lightest part, gives a largest part within
 * 4/3 of the best possible one. Region ids need not be dense: they are looked up in a hash
 * table of the ids the tets use.
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"

typedef struct {
    int32_t id;
    int32_t part;
    int64_t tets;
} region_weight;

/* Heaviest first; equal weights by ascending id, so the order is total. */
static int compare_heaviest(const void *pa, const void *pb)
{
    const region_weight *a = pa, *b = pb;
    if (a->tets != b->tets)
        return a->tets < b->tets ? 1 : -1;
    return (a->id > b->id) - (a->id < b->id);
}

/* An open-addressing table from region id to its slot in the weights, sized to a power of
 * two at least twice the regions. */
typedef struct {
    int32_t *key;
    int64_t *slot; /* -1: empty */
    uint64_t mask;
} region_map;

static uint64_t region_hash(int32_t id)
{
    return (uint64_t)(uint32_t)id * 0x9E3779B97F4A7C15ull >> 17;
}

static int64_t *region_map_find(region_map *m, int32_t id)
{
    uint64_t h = region_hash(id) & m->mask;
    while (m->slot[h] >= 0 && m->key[h] != id)
        h = (h + 1) & m->mask;
    m->key[h] = id;
    return &m->slot[h];
}

static int region_map_grow(region_map *m, uint64_t size)
{
    region_map g = {malloc(size * sizeof *g.key), malloc(size * sizeof *g.slot), size - 1};
    if (!g.key || !g.slot) {
        free(g.key);
        free(g.slot);
        return 0;
    }
    for (uint64_t i = 0; i < size; i++)
        g.slot[i] = -1;
    for (uint64_t i = 0; m->slot && i <= m->mask; i++)
        if (m->slot[i] >= 0)
            *region_map_find(&g, m->key[i]) = m->slot[i];
    free(m->key);
    free(m->slot);
    *m = g;
    return 1;
}

fm_status fm_mesh_region_parts(const fm_mesh *mesh, int parts, int32_t *tet_part,
                               int64_t *part_tets, fm_error *error)
{
    if (!mesh || parts < 1 || (!tet_part && fm_mesh_num_tets(mesh) > 0))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "fm_mesh_region_parts needs a mesh, parts >= 1 (here %d) and an "
                       "output array", parts);
    const int64_t nt = fm_mesh_num_tets(mesh);
    const int32_t *region = fm_mesh_tet_regions(mesh);
    if (nt > 0 && !region)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "fm_mesh_region_parts: the tet regions were handed over already");
    region_map map = {NULL, NULL, 0};
    region_weight *r = NULL;
    int64_t n = 0, cap = 0;
    int64_t *load = calloc((size_t)parts, sizeof *load);
    if (!load || !region_map_grow(&map, 64))
        goto oom;
    for (int64_t t = 0; t < nt; t++) {
        int64_t *slot = region_map_find(&map, region[t]);
        if (*slot < 0) {
            if (n == cap) {
                cap = 2 * cap + 16;
                region_weight *g = realloc(r, (size_t)cap * sizeof *g);
                if (!g)
                    goto oom;
                r = g;
            }
            r[n] = (region_weight){region[t], 0, 0};
            *slot = n++;
            if ((uint64_t)(2 * n) > map.mask && !region_map_grow(&map, 2 * (map.mask + 1)))
                goto oom;
            slot = region_map_find(&map, region[t]);
        }
        r[*slot].tets++;
    }
    /* the regions are assigned in weight order from a sorted copy; the map still indexes
     * r, which receives each region's part */
    region_weight *sorted = malloc((size_t)(n ? n : 1) * sizeof *sorted);
    if (!sorted)
        goto oom;
    memcpy(sorted, r, (size_t)n * sizeof *sorted);
    qsort(sorted, (size_t)n, sizeof *sorted, compare_heaviest);
    for (int64_t i = 0; i < n; i++) {
        int lightest = 0;
        for (int p = 1; p < parts; p++)
            if (load[p] < load[lightest])
                lightest = p;
        r[*region_map_find(&map, sorted[i].id)].part = lightest;
        load[lightest] += sorted[i].tets;
    }
    free(sorted);
    for (int64_t t = 0; t < nt; t++)
        tet_part[t] = r[*region_map_find(&map, region[t])].part;
    if (part_tets)
        memcpy(part_tets, load, (size_t)parts * sizeof *part_tets);
    free(r);
    free(load);
    free(map.key);
    free(map.slot);
    return FM_OK;
oom:
    free(r);
    free(load);
    free(map.key);
    free(map.slot);
    return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
}
