/*
 * cover.c -- whether an input triangle is tiled by mesh triangles (cover.h).
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "recover/cover.h"

static int cmp_member(const void *x, const void *y)
{
    const fm_cover_member *p = x, *q = y;
    return p->v < q->v ? -1 : (p->v > q->v);
}

static int cmp_triple(const void *x, const void *y)
{
    const int64_t *p = x, *q = y;
    for (int i = 0; i < 3; i++)
        if (p[i] != q[i])
            return p[i] < q[i] ? -1 : 1;
    return 0;
}

static int cmp_edge_count(const void *x, const void *y)
{
    const fm_cover_edge *p = x, *q = y;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    return p->b < q->b ? -1 : (p->b > q->b);
}

const fm_cover_member *fm_cover_find_member(const fm_cover_scratch *s, int64_t v)
{
    fm_cover_member key = {v, 0};
    return bsearch(&key, s->set, (size_t)s->set_len, sizeof key, cmp_member);
}

/* Gathers the vertex set and boundary subsegments of triangle t. 0 on OOM. */
int fm_cover_gather(fm_recovery *r, fm_cover_scratch *s, int64_t t)
{
    const fm_constraints *c = r->con;
    s->set_len = s->boundary_len = 0;
    s->triangle = t;
    for (int k = 0; k < 3; k++) {
        int64_t e = c->tri_edges[3 * t + k];
        int64_t n = fm_edge_chain(c, r->mesh, e, &r->chain, &r->chain_cap);
        if (n < 0 || !fm_grow((void **)&s->set, &s->set_cap, s->set_len + n, sizeof *s->set) ||
            !fm_grow((void **)&s->boundary, &s->boundary_cap, s->boundary_len + 2 * n,
                      sizeof *s->boundary))
            return 0;
        for (int64_t i = 0; i < n; i++) {
            s->set[s->set_len++] = (fm_cover_member){r->chain[i], 1 << k};
            if (i + 1 < n) {
                s->boundary[s->boundary_len++] = r->chain[i];
                s->boundary[s->boundary_len++] = r->chain[i + 1];
            }
        }
    }
    for (int64_t v = c->tri_first[t]; v >= 0; v = c->next_same_owner[v]) {
        if (!fm_grow((void **)&s->set, &s->set_cap, s->set_len + 1, sizeof *s->set))
            return 0;
        s->set[s->set_len++] = (fm_cover_member){v, 0};
    }
    /* merge duplicates (the corners appear in two chains) */
    qsort(s->set, (size_t)s->set_len, sizeof *s->set, cmp_member);
    int64_t n = 0;
    for (int64_t i = 0; i < s->set_len; i++) {
        if (n > 0 && s->set[n - 1].v == s->set[i].v)
            s->set[n - 1].edges |= s->set[i].edges;
        else
            s->set[n++] = s->set[i];
    }
    s->set_len = n;
    return 1;
}

/* Collects the mesh triangles with all vertices in the set (not on a single edge, not a
 * face of a tet flattened onto the triangle) and counts their edges. 0 on OOM. */
int fm_cover_collect(fm_recovery *r, fm_cover_scratch *s)
{
    fm_tetmesh *m = r->mesh;
    s->tri_len = 0;
    for (int64_t i = 0; i < s->set_len; i++) {
        int64_t sv = s->set[i].v;
        int64_t n = fm_vertex_star(m, (int32_t)sv, &r->star, &r->star_cap);
        if (n < 0)
            return 0;
        for (int64_t k = 0; k < n; k++) {
            const int32_t *tv = m->tets[r->star[k]].v;
            int in[4], mask[4], count = 0;
            for (int j = 0; j < 4; j++) {
                const fm_cover_member *mb = tv[j] >= 0 ? fm_cover_find_member(s, tv[j]) : NULL;
                in[j] = mb != NULL;
                mask[j] = mb ? mb->edges : 0;
                count += in[j];
            }
            if (count != 3)
                continue; /* no face on the set, or a tet flattened onto it */
            for (int f = 0; f < 4; f++) {
                if (in[f])
                    continue;
                int a = (f + 1) & 3, b = (f + 2) & 3, d = (f + 3) & 3;
                if (mask[a] & mask[b] & mask[d])
                    continue; /* three points of one edge's chain */
                /* A tet with all four vertices on the triangle is flattened onto it (its
                 * vertices were rounded onto the plane). It counts as lying on the
                 * positive side, so of its faces only those with a tet below them (on
                 * the negative side) belong to the tiling. */
                uint32_t nb = fm_ref_tet(m->tets[r->star[k]].n[f]);
                const int32_t *nv = m->tets[nb].v;
                int ncount = 0;
                for (int j = 0; j < 4; j++)
                    ncount += nv[j] >= 0 && fm_cover_find_member(s, nv[j]) != NULL;
                if (ncount == 4 && fm_side_of_triangle(m, r->con, r->star[k], f, s->triangle) > 0)
                    continue;
                if (!fm_grow((void **)&s->tris, &s->tri_cap, 3 * (s->tri_len + 1),
                              sizeof *s->tris))
                    return 0;
                int64_t *o = &s->tris[3 * s->tri_len++];
                o[0] = tv[a];
                o[1] = tv[b];
                o[2] = tv[d];
                fm_sort3(o);
            }
        }
    }
    if (s->tri_len > 1)
        qsort(s->tris, (size_t)s->tri_len, 3 * sizeof *s->tris, cmp_triple);
    int64_t n = 0;
    for (int64_t i = 0; i < s->tri_len; i++)
        if (n == 0 || cmp_triple(&s->tris[3 * (n - 1)], &s->tris[3 * i]) != 0) {
            memmove(&s->tris[3 * n], &s->tris[3 * i], 3 * sizeof *s->tris);
            n++;
        }
    s->tri_len = n;
    /* edge counts: the triangles' edges plus the boundary subsegments (count 0) */
    s->edge_len = 0;
    if (!fm_grow((void **)&s->edges, &s->edge_cap, 3 * s->tri_len + s->boundary_len / 2,
                 sizeof *s->edges))
        return 0;
    for (int64_t i = 0; i < s->tri_len; i++)
        for (int k = 0; k < 3; k++) {
            int64_t a = s->tris[3 * i + k], b = s->tris[3 * i + (k + 1) % 3];
            s->edges[s->edge_len++] = (fm_cover_edge){a < b ? a : b, a < b ? b : a, 1, 0,
                                                   s->tris[3 * i + (k + 2) % 3]};
        }
    for (int64_t i = 0; i < s->boundary_len; i += 2) {
        int64_t a = s->boundary[i], b = s->boundary[i + 1];
        s->edges[s->edge_len++] = (fm_cover_edge){a < b ? a : b, a < b ? b : a, 0, 1, -1};
    }
    if (s->edge_len > 1)
        qsort(s->edges, (size_t)s->edge_len, sizeof *s->edges, cmp_edge_count);
    n = 0;
    for (int64_t i = 0; i < s->edge_len; i++) {
        if (n > 0 && cmp_edge_count(&s->edges[n - 1], &s->edges[i]) == 0) {
            fm_cover_edge *e = &s->edges[n - 1];
            e->count += s->edges[i].count;
            e->boundary |= s->edges[i].boundary;
            if (e->third < 0)
                e->third = s->edges[i].third;
        } else {
            s->edges[n++] = s->edges[i];
        }
    }
    s->edge_len = n;
    return 1;
}

int fm_cover_tiles(const fm_cover_scratch *s)
{
    if (s->tri_len == 0)
        return 0;
    for (int64_t i = 0; i < s->edge_len; i++) {
        const fm_cover_edge *e = &s->edges[i];
        if (e->count != (e->boundary ? 1 : 2))
            return 0;
    }
    return 1;
}

void fm_cover_scratch_free(fm_cover_scratch *s)
{
    free(s->set);
    free(s->tris);
    free(s->edges);
    free(s->boundary);
}

/* A triangle with no Steiner point is covered exactly when it is a mesh face. */
int fm_triangle_is_plain(const fm_recovery *r, int64_t t)
{
    const fm_constraints *c = r->con;
    if (c->tri_first[t] >= 0)
        return 0;
    for (int k = 0; k < 3; k++)
        if (c->edge_first[c->tri_edges[3 * t + k]] >= 0)
            return 0;
    return 1;
}

int64_t fm_triangle_cover(fm_recovery *r, int64_t t, int64_t **out, int64_t *capacity)
{
    if (fm_triangle_is_plain(r, t)) {
        const int64_t *v = &r->con->tri_vertices[3 * t];
        if (!fm_recovery_has_face(r, v[0], v[1], v[2]))
            return -1;
        if (!fm_grow((void **)out, capacity, 3, sizeof **out))
            return -2;
        int64_t w[3] = {v[0], v[1], v[2]};
        fm_sort3(w);
        memcpy(*out, w, sizeof w);
        return 1;
    }
    fm_cover_scratch s = {0};
    int64_t result = -2;
    if (fm_cover_gather(r, &s, t) && fm_cover_collect(r, &s)) {
        result = -1;
        if (fm_cover_tiles(&s)) {
            if (fm_grow((void **)out, capacity, 3 * s.tri_len, sizeof **out)) {
                memcpy(*out, s.tris, (size_t)(3 * s.tri_len) * sizeof **out);
                result = s.tri_len;
            } else {
                result = -2;
            }
        }
    }
    fm_cover_scratch_free(&s);
    return result;
}
