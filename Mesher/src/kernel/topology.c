/*
 * topology.c -- combinatorial queries on a tetrahedral mesh (topology.h).
 */
#include <stdlib.h>

#include "kernel/topology.h"

const int fm_tet_out_face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
const int fm_inward_face[4][3] = {{1, 3, 2}, {0, 2, 3}, {0, 3, 1}, {0, 1, 2}};
const int fm_tet_edge[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                               {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};

int64_t fm_vertex_star(fm_tetmesh *m, int32_t v, uint32_t **star, int64_t *capacity)
{
    uint32_t start = m->vertex_tet[v];
    int ok = start != FM_NOREF && start < m->num_slots && !fm_tet_is_dead(m, start);
    if (ok) {
        const int32_t *tv = m->tets[start].v;
        ok = tv[0] == v || tv[1] == v || tv[2] == v || tv[3] == v;
    }
    if (!ok) { /* stale hint: find any tet with v */
        start = FM_NOREF;
        for (uint32_t t = 0; t < m->num_slots && start == FM_NOREF; t++) {
            if (fm_tet_is_dead(m, t))
                continue;
            const int32_t *tv = m->tets[t].v;
            if (tv[0] == v || tv[1] == v || tv[2] == v || tv[3] == v)
                start = t;
        }
        if (start == FM_NOREF)
            return 0;
        m->vertex_tet[v] = start;
    }
    int64_t n = 0;
    if (*capacity < 64) {
        uint32_t *s = realloc(*star, 64 * sizeof *s);
        if (!s)
            return -1;
        *star = s;
        *capacity = 64;
    }
    (*star)[n++] = start;
    m->tet_mark[start] = 1;
    for (int64_t i = 0; i < n; i++) {
        uint32_t t = (*star)[i];
        for (int f = 0; f < 4; f++) {
            if (m->tets[t].v[f] == v)
                continue; /* the face opposite v does not contain v */
            uint32_t nb = fm_ref_tet(m->tets[t].n[f]);
            if (m->tet_mark[nb])
                continue;
            if (n == *capacity) {
                int64_t cap = *capacity * 2;
                uint32_t *s = realloc(*star, (size_t)cap * sizeof *s);
                if (!s) {
                    for (int64_t k = 0; k < n; k++)
                        m->tet_mark[(*star)[k]] = 0;
                    return -1;
                }
                *star = s;
                *capacity = cap;
            }
            m->tet_mark[nb] = 1;
            (*star)[n++] = nb;
        }
    }
    for (int64_t k = 0; k < n; k++)
        m->tet_mark[(*star)[k]] = 0;
    return n;
}

int fm_mesh_has_edge(fm_tetmesh *m, int32_t a, int32_t b)
{
    /* Walk a's star without allocating: a bounded local stack, then fall back. */
    uint32_t stack[512];
    int64_t n = 0;
    uint32_t start = m->vertex_tet[a];
    if (start == FM_NOREF || start >= m->num_slots || fm_tet_is_dead(m, start))
        goto fallback;
    {
        const int32_t *tv = m->tets[start].v;
        if (tv[0] != a && tv[1] != a && tv[2] != a && tv[3] != a)
            goto fallback;
    }
    int found = 0, overflow = 0;
    stack[n++] = start;
    m->tet_mark[start] = 1;
    for (int64_t i = 0; i < n && !found; i++) {
        uint32_t t = stack[i];
        const int32_t *tv = m->tets[t].v;
        if (tv[0] == b || tv[1] == b || tv[2] == b || tv[3] == b) {
            found = 1;
            break;
        }
        for (int f = 0; f < 4; f++) {
            if (tv[f] == a)
                continue;
            uint32_t nb = fm_ref_tet(m->tets[t].n[f]);
            if (m->tet_mark[nb])
                continue;
            if (n == (int64_t)(sizeof stack / sizeof *stack)) {
                overflow = 1;
                break;
            }
            m->tet_mark[nb] = 1;
            stack[n++] = nb;
        }
        if (overflow)
            break;
    }
    for (int64_t k = 0; k < n; k++)
        m->tet_mark[stack[k]] = 0;
    if (!overflow)
        return found;
fallback:;
    uint32_t *star = NULL;
    int64_t cap = 0;
    int64_t count = fm_vertex_star(m, a, &star, &cap);
    int has = 0;
    for (int64_t i = 0; i < count && !has; i++) {
        const int32_t *tv = m->tets[star[i]].v;
        has = tv[0] == b || tv[1] == b || tv[2] == b || tv[3] == b;
    }
    free(star);
    return has;
}

int fm_mesh_has_face(fm_tetmesh *m, int32_t a, int32_t b, int32_t c, uint32_t **star,
                     int64_t *capacity)
{
    int64_t n = fm_vertex_star(m, a, star, capacity);
    for (int64_t k = 0; k < n; k++) {
        const int32_t *tv = m->tets[(*star)[k]].v;
        int hb = tv[0] == b || tv[1] == b || tv[2] == b || tv[3] == b;
        int hc = tv[0] == c || tv[1] == c || tv[2] == c || tv[3] == c;
        if (hb && hc)
            return 1;
    }
    return 0;
}
