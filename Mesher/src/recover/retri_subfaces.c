/*
 * retri_subfaces.c -- the subfaces of an input triangle with Steiner points: a
 * triangulation of its own vertices in its plane (retri_state.h; retri.c has the
 * argument).
 */
#include <stdlib.h>
#include <string.h>

#include "recover/retri_state.h"

/* More own vertices than this are left to refinement: the choice of subfaces below is
 * cubic in their number. */
#define RT_MAX_OWN 64

static int cmp_own(const void *x, const void *y)
{
    const rt_own *p = x, *q = y;
    return p->v < q->v ? -1 : (p->v > q->v);
}

/* The local index of mesh vertex v among the own vertices, or -1. */
static int64_t own_index(const rt *s, int32_t v)
{
    rt_own key = {v, 0};
    const rt_own *o = bsearch(&key, s->own, (size_t)s->nown, sizeof key, cmp_own);
    return o ? o - s->own : -1;
}

/* Orientation of own vertices i, j, k in abc's plane, projected along the dominant axis
 * (exact on the projected coordinates), positive when it is abc's. */
static int o2(rt *s, int64_t i, int64_t j, int64_t k)
{
    return fm_orient2d_axis(s->pred, P(s, s->own[i].v), P(s, s->own[j].v), P(s, s->own[k].v),
                            s->axis) * s->tri_sign;
}

/* Whether the projections of own vertex w and segment ij are such that w lies on the
 * closed segment's line strictly between i and j (the coordinate boxes, exact). */
static int between(rt *s, int64_t i, int64_t j, int64_t w)
{
    const double *a = P(s, s->own[i].v), *b = P(s, s->own[j].v), *x = P(s, s->own[w].v);
    int c0 = (s->axis + 1) % 3, c1 = (s->axis + 2) % 3;
    int in0 = (a[c0] < x[c0] && x[c0] < b[c0]) || (b[c0] < x[c0] && x[c0] < a[c0]);
    int in1 = (a[c1] < x[c1] && x[c1] < b[c1]) || (b[c1] < x[c1] && x[c1] < a[c1]);
    int eq0 = a[c0] == x[c0] && x[c0] == b[c0], eq1 = a[c1] == x[c1] && x[c1] == b[c1];
    return (in0 || eq0) && (in1 || eq1) && !(eq0 && eq1);
}

/* Whether segments ij and kl (projected) meet other than at a shared endpoint, exactly. */
static int conflict(rt *s, int64_t i, int64_t j, int64_t k, int64_t l)
{
    if ((i == k && j == l) || (i == l && j == k))
        return 1;
    if (i == k || i == l || j == k || j == l) { /* shared endpoint: overlap if collinear */
        int64_t p = (i == k || i == l) ? i : j;
        int64_t q = p == i ? j : i, r = p == k ? l : k;
        if (o2(s, p, q, r) != 0)
            return 0;
        return between(s, p, q, r) || between(s, p, r, q);
    }
    int a = o2(s, i, j, k), b = o2(s, i, j, l), c = o2(s, k, l, i), d = o2(s, k, l, j);
    if (a == 0 && b == 0) /* collinear: overlap when an endpoint is inside the other */
        return between(s, i, j, k) || between(s, i, j, l) || between(s, k, l, i) ||
               between(s, k, l, j);
    if (a == 0)
        return between(s, i, j, k);
    if (b == 0)
        return between(s, i, j, l);
    if (c == 0)
        return between(s, k, l, i);
    if (d == 0)
        return between(s, k, l, j);
    return a != b && c != d;
}

typedef struct {
    double len;
    int32_t i, j;
} rt_cand_edge;

static int cmp_cand_edge(const void *x, const void *y)
{
    const rt_cand_edge *p = x, *q = y;
    if (p->len != q->len)
        return p->len < q->len ? -1 : 1;
    if (p->i != q->i)
        return p->i < q->i ? -1 : 1;
    return p->j < q->j ? -1 : (p->j > q->j);
}

/* Adds edge ij to the planar graph (adj, list) unless it meets an edge already there or
 * passes through an own vertex. 1 added, 0 not. */
static int try_edge(rt *s, int64_t n, uint8_t *adj, int32_t *list, int64_t *nlist, int64_t i,
                    int64_t j)
{
    if (adj[i * n + j])
        return 1;
    for (int64_t w = 0; w < n; w++)
        if (w != i && w != j && o2(s, i, j, w) == 0 && between(s, i, j, w))
            return 0;
    for (int64_t e = 0; e < *nlist; e++)
        if (conflict(s, i, j, list[2 * e], list[2 * e + 1]))
            return 0;
    adj[i * n + j] = adj[j * n + i] = 1;
    list[2 * *nlist] = (int32_t)i;
    list[2 * *nlist + 1] = (int32_t)j;
    (*nlist)++;
    return 1;
}

/* Chooses the subfaces of triangle t: a triangulation of its own vertices (projected on
 * the dominant axis' plane) that keeps the boundary subsegments and every mesh edge
 * between own vertices (so the subfaces already in the mesh are among them), completed
 * by the shortest edges that fit (greedy). It must tile the triangle: as many triangles
 * as a triangulation of a polygon with h boundary and n - h inner vertices has
 * (2n - h - 2), all positive, every boundary subsegment used once and every other edge
 * twice. Also collects the tets around the own vertices (the seeds of the search).
 * 0, RT_REFUSE or RT_OOM. Runs before any tet mark is set (fm_vertex_star uses them). */
int fm_rt_choose_subfaces(rt *s)
{
    fm_recovery *r = s->r;
    const fm_constraints *c = r->con;
    int64_t t = s->t;
    s->nown = s->nbseg = s->nsub = s->nseeds = 0;
    for (int k = 0; k < 3; k++) {
        int64_t n = fm_edge_chain(c, s->m, c->tri_edges[3 * t + k], &r->chain, &r->chain_cap);
        if (n < 0)
            return RT_OOM;
        for (int64_t i = 0; i < n; i++) {
            if (!GROW(s->own, s->nown, s->capown))
                return RT_OOM;
            s->own[s->nown++] = (rt_own){(int32_t)r->chain[i], 1 << k};
        }
        for (int64_t i = 0; i + 1 < n; i++) {
            if (s->nbseg + 2 > s->capbseg && !fm_grow((void **)&s->bseg, &s->capbseg, s->nbseg + 2, sizeof *s->bseg))
                return RT_OOM;
            s->bseg[s->nbseg++] = r->chain[i];
            s->bseg[s->nbseg++] = r->chain[i + 1];
        }
    }
    for (int64_t v = c->tri_first[t]; v >= 0; v = c->next_same_owner[v]) {
        if (!GROW(s->own, s->nown, s->capown))
            return RT_OOM;
        s->own[s->nown++] = (rt_own){(int32_t)v, 0};
    }
    qsort(s->own, (size_t)s->nown, sizeof *s->own, cmp_own);
    int64_t n = 0, h = 0;
    for (int64_t i = 0; i < s->nown; i++) {
        if (n > 0 && s->own[n - 1].v == s->own[i].v)
            s->own[n - 1].edges |= s->own[i].edges;
        else
            s->own[n++] = s->own[i];
    }
    s->nown = n;
    if (n > RT_MAX_OWN)
        return RT_REFUSE;
    for (int64_t b = 0; b < s->nbseg; b += 2)
        if (!fm_mesh_has_edge(s->m, (int32_t)s->bseg[b], (int32_t)s->bseg[b + 1]))
            return RT_REFUSE; /* the edge is not recovered yet */
    for (int64_t i = 0; i < n; i++) {
        int32_t v = s->own[i].v;
        h += s->own[i].edges != 0;
        r->side_stamp[v] = r->side_epoch;
        r->side_sign[v] = 0;
        r->side_where[v] = SIDE_OWN;
    }
    /* the planar graph: constraints first, refused when they meet */
    int ret = RT_OOM;
    uint8_t *adj = calloc((size_t)(n * n), 1);
    uint8_t *use = calloc((size_t)(n * n), 1);
    int32_t *list = malloc((size_t)(n * n + 2) * sizeof *list);
    rt_cand_edge *cand = malloc((size_t)(n * n / 2 + 1) * sizeof *cand);
    if (!adj || !use || !list || !cand)
        goto out;
    int64_t nlist = 0, ncand = 0;
    ret = RT_REFUSE;
    for (int64_t b = 0; b < s->nbseg; b += 2) {
        int64_t i = own_index(s, (int32_t)s->bseg[b]), j = own_index(s, (int32_t)s->bseg[b + 1]);
        if (!try_edge(s, n, adj, list, &nlist, i, j))
            goto out;
    }
    for (int64_t i = 0; i < n; i++) {
        int64_t ns = fm_vertex_star(s->m, s->own[i].v, &r->star, &r->star_cap);
        if (ns < 0) {
            ret = RT_OOM;
            goto out;
        }
        for (int64_t k = 0; k < ns; k++) {
            if (!GROW(s->seeds, s->nseeds, s->capseeds)) {
                ret = RT_OOM;
                goto out;
            }
            s->seeds[s->nseeds++] = r->star[k];
            const int32_t *tv = s->m->tets[r->star[k]].v;
            for (int q = 0; q < 4; q++) {
                int64_t j = tv[q] > s->own[i].v ? own_index(s, tv[q]) : -1;
                if (j < 0 || adj[i * n + j])
                    continue;
                if (s->own[i].edges & s->own[j].edges)
                    goto out; /* along an edge but not a subsegment */
                if (!try_edge(s, n, adj, list, &nlist, i, j)) {
                    /* crossing a kept edge (in the projection): kept for the caller */
                    for (int64_t e = 0; e < nlist && s->clash[0] < 0; e++) {
                        int64_t a = list[2 * e], b = list[2 * e + 1];
                        if (i != a && i != b && j != a && j != b && conflict(s, i, j, a, b)) {
                            s->clash[0] = s->own[i].v;
                            s->clash[1] = s->own[j].v;
                            s->clash[2] = s->own[a].v;
                            s->clash[3] = s->own[b].v;
                        }
                    }
                    goto out;
                }
            }
        }
    }
    /* the rest, shortest first, until the graph has a triangulation's 3n - h - 3 edges */
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = i + 1; j < n; j++) {
            if (adj[i * n + j] || (s->own[i].edges & s->own[j].edges))
                continue;
            const double *a = P(s, s->own[i].v), *b = P(s, s->own[j].v);
            double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
            cand[ncand++] = (rt_cand_edge){d[0] * d[0] + d[1] * d[1] + d[2] * d[2], (int32_t)i,
                                           (int32_t)j};
        }
    qsort(cand, (size_t)ncand, sizeof *cand, cmp_cand_edge);
    for (int64_t e = 0; e < ncand && nlist < 3 * n - h - 3; e++)
        try_edge(s, n, adj, list, &nlist, cand[e].i, cand[e].j);
    if (nlist != 3 * n - h - 3)
        goto out;
    /* its triangles: the empty 3-cycles */
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = i + 1; j < n; j++) {
            if (!adj[i * n + j])
                continue;
            for (int64_t k = j + 1; k < n; k++) {
                if (!adj[i * n + k] || !adj[j * n + k])
                    continue;
                int o = o2(s, i, j, k);
                if (o == 0)
                    continue;
                int64_t p = i, q = o > 0 ? j : k, w = o > 0 ? k : j;
                int empty = 1;
                for (int64_t x = 0; x < n && empty; x++)
                    if (x != p && x != q && x != w)
                        empty = !(o2(s, p, q, x) >= 0 && o2(s, q, w, x) >= 0 &&
                                  o2(s, w, p, x) >= 0);
                if (!empty)
                    continue;
                if (!GROW(s->sub, s->nsub, s->capsub)) {
                    ret = RT_OOM;
                    goto out;
                }
                s->sub[s->nsub++] = (rt_sub){{s->own[p].v, s->own[q].v, s->own[w].v}, 0};
                use[p * n + q]++;
                use[q * n + w]++;
                use[w * n + p]++;
            }
        }
    if (s->nsub != 2 * n - h - 2)
        goto out;
    /* every edge once in each direction, a boundary subsegment once in abc's direction */
    for (int64_t e = 0; e < nlist; e++) {
        int64_t i = list[2 * e], j = list[2 * e + 1];
        int boundary = (s->own[i].edges & s->own[j].edges) != 0;
        if (boundary ? use[i * n + j] + use[j * n + i] != 1
                     : use[i * n + j] != 1 || use[j * n + i] != 1)
            goto out;
    }
    for (int64_t f = 0; f < s->nsub; f++) {
        const int32_t *v = s->sub[f].v;
        int64_t ns = fm_vertex_star(s->m, v[0], &r->star, &r->star_cap);
        if (ns < 0) {
            ret = RT_OOM;
            goto out;
        }
        for (int64_t k = 0; k < ns && !s->sub[f].exists; k++) {
            const int32_t *tv = s->m->tets[r->star[k]].v;
            int hb = 0, hc = 0;
            for (int q = 0; q < 4; q++) {
                hb |= tv[q] == v[1];
                hc |= tv[q] == v[2];
            }
            s->sub[f].exists = hb && hc;
        }
    }
    ret = 0;
out:
    free(adj);
    free(use);
    free(list);
    free(cand);
    return ret;
}

/* For a triangle with Steiner points: some subface must be missing, and the missing ones
 * must have their corners among the cavity's vertices (else the cavity does not reach
 * all of them and the filling could not close). 0 or RT_REFUSE. */
int fm_rt_check_subfaces(rt *s)
{
    int missing = 0;
    for (int64_t f = 0; f < s->nsub; f++) {
        if (s->sub[f].exists)
            continue;
        missing = 1;
        for (int q = 0; q < 3; q++) {
            int found = 0;
            for (int64_t i = 0; i < s->nverts && !found; i++)
                found = s->verts[i].v == s->sub[f].v[q];
            if (!found)
                return RT_REFUSE;
        }
    }
    return missing ? 0 : RT_REFUSE;
}
