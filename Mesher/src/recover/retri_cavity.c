/*
 * retri_cavity.c -- the cavity of a local re-triangulation (retri_state.h): which mesh
 * faces and edges are recovered constraints, the side of abc's plane of every vertex
 * (cached per triangle), and the crossed tets with their boundary (retri.c has the
 * argument).
 */
#include <stdlib.h>
#include <string.h>

#include "recover/retri_state.h"

/* Cavities larger than this are left to refinement: the gift-wrapping is quadratic in
 * the front, and such cavities are rare (the crossing of a few edges is the usual case). */
#define RT_MAX_CAVITY 512

static int cmp_u64(const void *x, const void *y)
{
    uint64_t p = *(const uint64_t *)x, q = *(const uint64_t *)y;
    return p < q ? -1 : (p > q);
}

static int64_t unique_u64(uint64_t *a, int64_t n)
{
    if (n > 1)
        qsort(a, (size_t)n, sizeof *a, cmp_u64);
    int64_t k = 0;
    for (int64_t i = 0; i < n; i++)
        if (k == 0 || a[k - 1] != a[i])
            a[k++] = a[i];
    return k;
}

static int csr(int64_t n, int64_t m, const int64_t *from, const int64_t *to, int64_t **off,
               int64_t **list)
{
    *off = calloc((size_t)n + 1, sizeof **off);
    *list = malloc((size_t)(m ? m : 1) * sizeof **list);
    if (!*off || !*list)
        return 0;
    for (int64_t i = 0; i < m; i++)
        (*off)[from[i] + 1]++;
    for (int64_t i = 0; i < n; i++)
        (*off)[i + 1] += (*off)[i];
    int64_t *fill = malloc((size_t)(n ? n : 1) * sizeof *fill);
    if (!fill)
        return 0;
    memcpy(fill, *off, (size_t)n * sizeof *fill);
    for (int64_t i = 0; i < m; i++)
        (*list)[fill[from[i]]++] = to[i];
    free(fill);
    return 1;
}

void fm_rt_index_free(struct fm_retri_index *x)
{
    if (!x)
        return;
    free(x->vt_off);
    free(x->vt);
    free(x->et_off);
    free(x->et);
    free(x->ve_off);
    free(x->ve);
    free(x);
}

struct fm_retri_index *fm_rt_index_build(const fm_constraints *c)
{
    struct fm_retri_index *x = calloc(1, sizeof *x);
    int64_t nt = c->num_triangles, ne = c->num_edges;
    int64_t *from = calloc((size_t)(3 * nt + 2 * ne + 1), sizeof *from);
    int64_t *to = calloc((size_t)(3 * nt + 2 * ne + 1), sizeof *to);
    int ok = x && from && to;
    if (ok) {
        int64_t nv = 0;
        for (int64_t i = 0; i < 3 * nt; i++)
            if (c->tri_vertices[i] + 1 > nv)
                nv = c->tri_vertices[i] + 1;
        x->nv = nv;
        for (int64_t i = 0; i < 3 * nt; i++) {
            from[i] = c->tri_vertices[i];
            to[i] = i / 3;
        }
        ok = csr(nv, 3 * nt, from, to, &x->vt_off, &x->vt);
        for (int64_t i = 0; ok && i < 3 * nt; i++) {
            from[i] = c->tri_edges[i];
            to[i] = i / 3;
        }
        ok = ok && csr(ne, 3 * nt, from, to, &x->et_off, &x->et);
        for (int64_t i = 0; ok && i < 2 * ne; i++) {
            from[i] = c->edge_vertices[i];
            to[i] = i / 2;
        }
        ok = ok && csr(nv, 2 * ne, from, to, &x->ve_off, &x->ve);
    }
    free(from);
    free(to);
    if (!ok) {
        fm_rt_index_free(x);
        return NULL;
    }
    return x;
}

static int on_triangle(const fm_constraints *c, int64_t v, int64_t t)
{
    switch (c->kind[v]) {
    case FM_POINT_INPUT:
        return c->tri_vertices[3 * t] == v || c->tri_vertices[3 * t + 1] == v ||
               c->tri_vertices[3 * t + 2] == v;
    case FM_POINT_EDGE:
        return c->tri_edges[3 * t] == c->owner[v] || c->tri_edges[3 * t + 1] == c->owner[v] ||
               c->tri_edges[3 * t + 2] == c->owner[v];
    case FM_POINT_FACE:
        return c->owner[v] == t;
    default:
        return 0;
    }
}

static int on_edge(const fm_constraints *c, int64_t v, int64_t e)
{
    if (c->kind[v] == FM_POINT_INPUT)
        return c->edge_vertices[2 * e] == v || c->edge_vertices[2 * e + 1] == v;
    return c->kind[v] == FM_POINT_EDGE && c->owner[v] == e;
}

/* Whether mesh face uvw lies on an input triangle other than s->t (all three vertices are
 * recorded on it, and it is convex): destroying it would undo that triangle's recovery. */
static int protected_face(const rt *s, int32_t u, int32_t v, int32_t w)
{
    const fm_constraints *c = s->r->con;
    const struct fm_retri_index *x = s->r->retri_index;
    const int64_t *list = NULL;
    int64_t n = 0, one;
    if (c->kind[u] == FM_POINT_INPUT && u < x->nv) {
        list = &x->vt[x->vt_off[u]];
        n = x->vt_off[u + 1] - x->vt_off[u];
    } else if (c->kind[u] == FM_POINT_EDGE) {
        list = &x->et[x->et_off[c->owner[u]]];
        n = x->et_off[c->owner[u] + 1] - x->et_off[c->owner[u]];
    } else if (c->kind[u] == FM_POINT_FACE) {
        one = c->owner[u];
        list = &one;
        n = 1;
    }
    for (int64_t i = 0; i < n; i++)
        if (list[i] != s->t && on_triangle(c, v, list[i]) && on_triangle(c, w, list[i]))
            return 1;
    return 0;
}

/* Whether mesh edge uv lies on an input edge (then it is one of its subsegments). */
static int protected_edge(const rt *s, int32_t u, int32_t v)
{
    const fm_constraints *c = s->r->con;
    const struct fm_retri_index *x = s->r->retri_index;
    if (c->kind[u] == FM_POINT_EDGE)
        return on_edge(c, v, c->owner[u]);
    if (c->kind[u] != FM_POINT_INPUT || u >= x->nv)
        return 0;
    for (int64_t i = x->ve_off[u]; i < x->ve_off[u + 1]; i++)
        if (on_edge(c, v, x->ve[i]))
            return 1;
    return 0;
}

/* ---------------------------------------------------------------------------------- */
/* The cavity                                                                          */
/* ---------------------------------------------------------------------------------- */

/* Whether v is one of the triangle's own vertices (a corner, or for a triangle with
 * Steiner points a vertex recorded on it or its edges, stamped SIDE_OWN with side 0 when
 * the triangle is set up): by the constraint record it lies on the triangle, whatever its
 * rounded coordinates say. */
static int is_own(const rt *s, int32_t v)
{
    if (is_corner(s, v))
        return 1;
    const fm_recovery *r = s->r;
    return s->steiner && v >= 0 && r->side_stamp[v] == r->side_epoch &&
           r->side_where[v] == SIDE_OWN;
}

static int side(rt *s, int32_t v)
{
    if (is_corner(s, v))
        return 0;
    fm_recovery *r = s->r;
    if (r->side_stamp[v] != r->side_epoch) {
        r->side_stamp[v] = r->side_epoch;
        r->side_sign[v] = (int8_t)fm_orient3d(s->pred, s->A, s->B, s->C, P(s, v));
        r->side_where[v] = SIDE_UNKNOWN;
    }
    return r->side_sign[v];
}

/* Where vertex v, not a corner and exactly on abc's plane (side 0), lies: projected
 * along the normal's dominant axis, which keeps every orientation of points of the
 * plane (up to one global sign, taken from abc's own), so the answer is exact. */
static int where_on_plane(rt *s, int32_t v)
{
    fm_recovery *r = s->r;
    if (r->side_where[v] == SIDE_UNKNOWN) {
        const double *x = P(s, v);
        int o0 = fm_orient2d_axis(s->pred, s->A, s->B, x, s->axis) * s->tri_sign;
        int o1 = fm_orient2d_axis(s->pred, s->B, s->C, x, s->axis) * s->tri_sign;
        int o2 = fm_orient2d_axis(s->pred, s->C, s->A, x, s->axis) * s->tri_sign;
        int w = SIDE_OUT;
        if (o0 >= 0 && o1 >= 0 && o2 >= 0) /* two zeros would make v a corner */
            w = o0 && o1 && o2 ? SIDE_IN : SIDE_ON_EDGE;
        r->side_where[v] = (int8_t)w;
    }
    return r->side_where[v];
}

/* Makes the side cache cover every mesh vertex and opens a new epoch. 0 on OOM. */
int fm_rt_side_cache_open(fm_recovery *r)
{
    int64_t n = r->mesh->num_vertices;
    if (n > r->side_cap) {
        int64_t cap = r->side_cap ? r->side_cap : 1024;
        while (cap < n)
            cap *= 2;
        uint32_t *stamp = realloc(r->side_stamp, (size_t)cap * sizeof *stamp);
        if (!stamp)
            return 0;
        r->side_stamp = stamp;
        int8_t *sign = realloc(r->side_sign, (size_t)cap * sizeof *sign);
        if (!sign)
            return 0;
        r->side_sign = sign;
        int8_t *where = realloc(r->side_where, (size_t)cap * sizeof *where);
        if (!where)
            return 0;
        r->side_where = where;
        memset(stamp + r->side_cap, 0, (size_t)(cap - r->side_cap) * sizeof *stamp);
        r->side_cap = cap;
    }
    if (++r->side_epoch == 0) { /* wrapped: forget every stamp */
        memset(r->side_stamp, 0, (size_t)r->side_cap * sizeof *r->side_stamp);
        r->side_epoch = 1;
    }
    return 1;
}

/* 1 when tet k's interior meets the open triangle, 0 when not, RT_REFUSE when the
 * triangle cannot be recovered this way (a vertex on it, or it would cross the hull). */
static int tet_crossed(rt *s, uint32_t k)
{
    const int32_t *tv = s->m->tets[k].v;
    int crossed = 0;
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++) {
            int32_t p = tv[i], q = tv[j];
            /* An edge at a corner meets the open triangle only if it lies in the plane
             * and then nothing is refused for it: only edges between other vertices
             * count. The same holds for an edge at any own vertex of a triangle with
             * Steiner points (the own vertices are on the triangle by record, side 0):
             * such an edge meets the triangle at its own end or lies in it, and one
             * between own vertices is a constraint of the subfaces. */
            if (p < 0 || q < 0 || is_own(s, p) || is_own(s, q))
                continue;
            int sp = side(s, p), sq = side(s, q);
            if (sp * sq > 0)
                continue; /* strictly on one side: disjoint */
            if ((sp == 0) != (sq == 0)) { /* the edge meets the plane at one endpoint */
                int w = where_on_plane(s, sp == 0 ? p : q);
                if (w == SIDE_IN || w == SIDE_ON_EDGE)
                    return RT_REFUSE; /* as FM_ST_ENDPOINT_IN / FM_ST_TOUCH_EDGE */
                continue;
            }
            fm_seg_tri st = fm_segment_triangle_sides(s->pred, P(s, p), P(s, q), s->A, s->B,
                                                      s->C, sp, sq);
            if (st == FM_ST_CROSS) {
                crossed = 1;
                if (!GROW(s->xedges, s->nxedges, s->capxedges))
                    return RT_OOM;
                s->xedges[s->nxedges++] = edge_key(p, q);
            } else if (st == FM_ST_ENDPOINT_IN || st == FM_ST_TOUCH_EDGE) {
                return RT_REFUSE;
            } else if (st == FM_ST_COPLANAR) {
                return RT_REFUSE;
            }
        }
    if (!crossed)
        return 0;
    if (fm_tet_is_infinite(s->m, k))
        return RT_REFUSE;
    for (int i = 0; i < 4; i++)
        if (!is_own(s, tv[i]) && side(s, tv[i]) == 0)
            return RT_REFUSE;
    return 1;
}

/* Tests tet k once (marks: 1 crossed, 2 not) and queues it when crossed. */
static int visit(rt *s, uint32_t k)
{
    uint8_t *mark = s->m->tet_mark;
    if (mark[k])
        return 0;
    if (!GROW(s->tested, s->ntested, s->captested))
        return RT_OOM;
    s->tested[s->ntested++] = k;
    int x = tet_crossed(s, k);
    if (x < 0) {
        mark[k] = 2;
        return x;
    }
    mark[k] = x ? 1 : 2;
    if (x) {
        if (s->ncavity >= RT_MAX_CAVITY)
            return RT_REFUSE;
        if (!GROW(s->cavity, s->ncavity, s->capcavity))
            return RT_OOM;
        s->cavity[s->ncavity++] = k;
    }
    return 0;
}

static int vert_side(const rt *s, int32_t v)
{
    for (int64_t i = 0; i < s->nverts; i++)
        if (s->verts[i].v == v)
            return s->verts[i].s;
    return 0; /* not reached: every cavity vertex is recorded */
}

static int add_vert(rt *s, int32_t v)
{
    for (int64_t i = 0; i < s->nverts; i++)
        if (s->verts[i].v == v)
            return 0;
    if (!GROW(s->verts, s->nverts, s->capverts))
        return RT_OOM;
    s->verts[s->nverts++] = (rt_vert){v, side(s, v)};
    return 0;
}

/* Finds the crossed tets, their boundary faces (with sides) and checks that removing
 * them loses no vertex and no recovered constraint. 0, RT_REFUSE or RT_OOM. */
int fm_rt_analyse(rt *s)
{
    fm_tetmesh *m = s->m;
    if (s->steiner) {
        /* the uncovered part of the triangle need not be connected (subfaces already in
         * the mesh may cut it): start from around every own vertex */
        for (int64_t i = 0; i < s->nseeds; i++) {
            int x = visit(s, s->seeds[i]);
            if (x < 0)
                return x;
        }
    } else {
        int64_t n = fm_vertex_star(m, s->abc[0], &s->r->star, &s->r->star_cap);
        if (n < 0)
            return RT_OOM;
        for (int64_t i = 0; i < n; i++) {
            int x = visit(s, s->r->star[i]);
            if (x < 0)
                return x;
        }
    }
    for (int64_t i = 0; i < s->ncavity; i++)
        for (int f = 0; f < 4; f++) {
            int x = visit(s, fm_ref_tet(m->tets[s->cavity[i]].n[f]));
            if (x < 0)
                return x;
        }
    if (s->ncavity == 0)
        return RT_REFUSE;
    s->nxedges = unique_u64(s->xedges, s->nxedges);
    s->crossed_edges = (int)s->nxedges;
    for (int64_t i = 0; i < s->ncavity; i++)
        for (int j = 0; j < 4; j++)
            if (add_vert(s, m->tets[s->cavity[i]].v[j]) < 0)
                return RT_OOM;
    s->nkeys = 0;
    for (int64_t i = 0; i < s->ncavity; i++) {
        uint32_t k = s->cavity[i];
        const int32_t *tv = m->tets[k].v;
        for (int a = 0; a < 4; a++)
            for (int b = a + 1; b < 4; b++) {
                if (!GROW(s->keys, s->nkeys, s->capkeys))
                    return RT_OOM;
                s->keys[s->nkeys++] = edge_key(tv[a], tv[b]);
            }
        for (int f = 0; f < 4; f++) {
            uint32_t nb = fm_ref_tet(m->tets[k].n[f]);
            int32_t fv[3] = {tv[fm_inward_face[f][0]], tv[fm_inward_face[f][1]],
                             tv[fm_inward_face[f][2]]};
            if (m->tet_mark[nb] == 1) { /* an interior face: it goes */
                if (k < nb && protected_face(s, fv[0], fv[1], fv[2]))
                    return RT_REFUSE;
                continue;
            }
            int up = 0, down = 0;
            for (int q = 0; q < 3; q++) {
                int sd = vert_side(s, fv[q]);
                up |= sd > 0;
                down |= sd < 0;
            }
            if (up == down) /* both sides, or flat on the plane: not a cavity of abc */
                return RT_REFUSE;
            if (!GROW(s->bfaces, s->nbfaces, s->capbfaces))
                return RT_OOM;
            s->bfaces[s->nbfaces++] =
                (rt_face){{fv[0], fv[1], fv[2]}, m->tets[k].n[f], up ? 1 : -1};
            for (int q = 0; q < 3; q++) {
                if (!GROW(s->bkeys, s->nbkeys, s->capbkeys))
                    return RT_OOM;
                s->bkeys[s->nbkeys++] = edge_key(fv[q], fv[(q + 1) % 3]);
            }
        }
    }
    /* every vertex must stay: it is on the boundary */
    for (int64_t i = 0; i < s->nverts; i++) {
        int found = 0;
        for (int64_t f = 0; f < s->nbfaces && !found; f++)
            found = s->bfaces[f].v[0] == s->verts[i].v || s->bfaces[f].v[1] == s->verts[i].v ||
                    s->bfaces[f].v[2] == s->verts[i].v;
        if (!found)
            return RT_REFUSE;
    }
    /* the edges inside the cavity go: none may be a subsegment of an input edge */
    s->nkeys = unique_u64(s->keys, s->nkeys);
    s->nbkeys = unique_u64(s->bkeys, s->nbkeys);
    for (int64_t i = 0; i < s->nkeys; i++) {
        if (bsearch(&s->keys[i], s->bkeys, (size_t)s->nbkeys, sizeof *s->bkeys, cmp_u64))
            continue;
        int32_t u = (int32_t)(s->keys[i] >> 32), v = (int32_t)(s->keys[i] & 0xFFFFFFFFu);
        if (protected_edge(s, u, v))
            return RT_REFUSE;
    }
    return 0;
}
