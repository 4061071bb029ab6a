/*
 * support_improve_check.c -- see support_improve_check.h.
 */
#include "support_improve_check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reference.h"

int64_t *check_improve_points(int64_t np, const double *xyz, const uint8_t *kind,
                              const fm_improve_result *r)
{
    CHECK(r->point_map != NULL || np == 0);
    if (!r->point_map)
        return NULL;
    int64_t *map = malloc((size_t)(np ? np : 1) * sizeof *map);
    memcpy(map, r->point_map, (size_t)np * sizeof *map);
    int64_t kept = 0, removed = 0;
    for (int64_t v = 0; v < np; v++) {
        if (map[v] < 0) {
            removed++;
            CHECK(kind && (kind[v] == FM_POINT_LATTICE || kind[v] == FM_POINT_VOLUME));
            continue;
        }
        CHECK(map[v] == kept);
        if (map[v] != kept)
            continue;
        const int k = kind ? kind[v] : FM_POINT_INPUT;
        CHECK(r->kind[kept] == k);
        if (k == FM_POINT_INPUT)
            CHECK(memcmp(&r->xyz[3 * kept], &xyz[3 * v], 3 * sizeof *xyz) == 0);
        kept++;
    }
    CHECK(r->num_points >= kept);
    CHECK(r->num_points - kept == r->stats.inserted - (r->stats.removed - removed));
    uint8_t *used = calloc((size_t)(r->num_points ? r->num_points : 1), 1);
    for (int64_t i = 0; i < 4 * r->num_tets; i++) {
        const int64_t w = r->tets[i];
        CHECK(w >= 0 && w < r->num_points);
        if (w >= 0 && w < r->num_points)
            used[w] = 1;
    }
    for (int64_t w = kept; w < r->num_points; w++) {
        CHECK(r->kind[w] == FM_POINT_VOLUME);
        CHECK(used[w]);
    }
    free(used);
    return map;
}

int64_t *remap_indices(const int64_t *a, int64_t n, const int64_t *map)
{
    int64_t *b = malloc((size_t)(n ? n : 1) * sizeof *b);
    for (int64_t i = 0; i < n; i++)
        b[i] = map ? map[a[i]] : a[i];
    return b;
}
