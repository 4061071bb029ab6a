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

/* ------------------------------------------------------------------ faces */
int cmp_triple(const void *a, const void *b)
{
    const triple *x = a, *y = b;
    for (int i = 0; i < 3; i++)
        if (x->v[i] != y->v[i])
            return x->v[i] < y->v[i] ? -1 : 1;
    return 0;
}

triple make_triple(int64_t a, int64_t b, int64_t c)
{
    triple t = {{a, b, c}};
    for (int i = 1; i < 3; i++)
        for (int j = i; j > 0 && t.v[j] < t.v[j - 1]; j--) {
            int64_t s = t.v[j];
            t.v[j] = t.v[j - 1];
            t.v[j - 1] = s;
        }
    return t;
}

/* All faces, sorted (with repetition); *n receives their number. */
triple *all_faces(const int64_t *tets, int64_t nt, int64_t *n)
{
    triple *f = malloc((size_t)(4 * nt + 1) * sizeof *f);
    for (int64_t t = 0; t < nt; t++)
        for (int i = 0; i < 4; i++)
            f[4 * t + i] = make_triple(tets[4 * t + (i + 1) % 4], tets[4 * t + (i + 2) % 4],
                                       tets[4 * t + (i + 3) % 4]);
    qsort(f, (size_t)(4 * nt), sizeof *f, cmp_triple);
    *n = 4 * nt;
    return f;
}

/* The faces that occur once (the boundary), sorted; checks none occurs thrice. */
triple *boundary_faces(const int64_t *tets, int64_t nt, int64_t *nb)
{
    int64_t n;
    triple *f = all_faces(tets, nt, &n);
    triple *b = malloc((size_t)(n + 1) * sizeof *b);
    *nb = 0;
    for (int64_t i = 0; i < n;) {
        int64_t j = i;
        while (j < n && cmp_triple(&f[i], &f[j]) == 0)
            j++;
        CHECK(j - i <= 2);
        if (j - i == 1)
            b[(*nb)++] = f[i];
        i = j;
    }
    free(f);
    return b;
}

/* The boundary faces of the input, renumbered through map (a boundary vertex is never
 * removed: one that is becomes -1 and fails the comparison), sorted. */
triple *mapped_boundary(const int64_t *tets, int64_t nt, const int64_t *map, int64_t *nb)
{
    triple *b = boundary_faces(tets, nt, nb);
    for (int64_t i = 0; i < *nb && map; i++)
        b[i] = make_triple(map[b[i].v[0]], map[b[i].v[1]], map[b[i].v[2]]);
    qsort(b, (size_t)*nb, sizeof *b, cmp_triple);
    return b;
}
