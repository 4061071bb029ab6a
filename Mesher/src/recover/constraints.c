/*
 * constraints.c -- the constraint record (constraints.h).
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "kernel/topology.h"
#include "recover/constraints.h"

typedef struct {
    int64_t a, b; /* a < b */
    int64_t slot; /* triangle * 3 + side */
} edge_use;

static int cmp_edge_use(const void *x, const void *y)
{
    const edge_use *p = x, *q = y;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    if (p->b != q->b)
        return p->b < q->b ? -1 : 1;
    return p->slot < q->slot ? -1 : (p->slot > q->slot);
}

fm_status fm_constraints_init(fm_constraints *c, int64_t num_triangles,
                              const int64_t *tri_vertices, const int64_t *tri_face,
                              int64_t num_vertices, fm_error *error)
{
    memset(c, 0, sizeof *c);
    c->num_triangles = num_triangles;
    c->tri_vertices = tri_vertices;
    c->tri_face = tri_face;
    size_t uses = (size_t)num_triangles * 3;
    edge_use *u = malloc((uses ? uses : 1) * sizeof *u);
    c->tri_edges = malloc((uses ? uses : 1) * sizeof *c->tri_edges);
    c->edge_vertices = malloc((uses ? uses : 1) * 2 * sizeof *c->edge_vertices);
    c->tri_first = malloc((size_t)(num_triangles ? num_triangles : 1) * sizeof *c->tri_first);
    if (!u || !c->tri_edges || !c->edge_vertices || !c->tri_first) {
        free(u);
        goto oom;
    }
    for (int64_t t = 0; t < num_triangles; t++) {
        c->tri_first[t] = -1;
        for (int k = 0; k < 3; k++) {
            int64_t a = tri_vertices[3 * t + k], b = tri_vertices[3 * t + (k + 1) % 3];
            edge_use *e = &u[3 * t + k];
            e->a = a < b ? a : b;
            e->b = a < b ? b : a;
            e->slot = 3 * t + k;
        }
    }
    qsort(u, uses, sizeof *u, cmp_edge_use);
    int64_t n = 0;
    for (size_t i = 0; i < uses; i++) {
        if (i == 0 || u[i].a != u[i - 1].a || u[i].b != u[i - 1].b) {
            c->edge_vertices[2 * n] = u[i].a;
            c->edge_vertices[2 * n + 1] = u[i].b;
            n++;
        }
        c->tri_edges[u[i].slot] = n - 1;
    }
    free(u);
    c->num_edges = n;
    c->edge_first = malloc((size_t)(n ? n : 1) * sizeof *c->edge_first);
    if (!c->edge_first)
        goto oom;
    for (int64_t e = 0; e < n; e++)
        c->edge_first[e] = -1;
    int64_t cap = num_vertices + num_vertices / 2 + 64;
    c->kind = malloc((size_t)cap * sizeof *c->kind);
    c->owner = malloc((size_t)cap * sizeof *c->owner);
    c->next_same_owner = malloc((size_t)cap * sizeof *c->next_same_owner);
    if (!c->kind || !c->owner || !c->next_same_owner)
        goto oom;
    c->vertex_capacity = cap;
    for (int64_t v = 0; v < num_vertices; v++) {
        c->kind[v] = FM_POINT_INPUT;
        c->owner[v] = -1;
        c->next_same_owner[v] = -1;
    }
    c->num_vertices = num_vertices;
    return FM_OK;
oom:
    fm_constraints_clear(c);
    return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                   "out of memory recording the constraints of %lld triangles",
                   (long long)num_triangles);
}

void fm_constraints_clear(fm_constraints *c)
{
    free(c->tri_edges);
    free(c->edge_vertices);
    free(c->kind);
    free(c->owner);
    free(c->next_same_owner);
    free(c->edge_first);
    free(c->tri_first);
    memset(c, 0, sizeof *c);
}

fm_status fm_constraints_add_vertex(fm_constraints *c, int64_t v, fm_point_kind kind,
                                    int64_t owner, fm_error *error)
{
    if (v != c->num_vertices)
        return fm_fail(error, FM_ERR_INTERNAL, -1, -1, v, -1, -1,
                       "Steiner point %lld recorded out of order", (long long)v);
    if (c->num_vertices == c->vertex_capacity) {
        int64_t cap = c->vertex_capacity * 2 + 64;
        uint8_t *k = realloc(c->kind, (size_t)cap * sizeof *k);
        if (k)
            c->kind = k;
        int64_t *o = realloc(c->owner, (size_t)cap * sizeof *o);
        if (o)
            c->owner = o;
        int64_t *nx = realloc(c->next_same_owner, (size_t)cap * sizeof *nx);
        if (nx)
            c->next_same_owner = nx;
        if (!k || !o || !nx)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, v, -1, -1,
                           "out of memory recording Steiner point %lld", (long long)v);
        c->vertex_capacity = cap;
    }
    c->kind[v] = (uint8_t)kind;
    c->owner[v] = owner;
    c->next_same_owner[v] = -1;
    if (kind == FM_POINT_EDGE) {
        c->next_same_owner[v] = c->edge_first[owner];
        c->edge_first[owner] = v;
    } else if (kind == FM_POINT_FACE) {
        c->next_same_owner[v] = c->tri_first[owner];
        c->tri_first[owner] = v;
    }
    c->num_vertices++;
    return FM_OK;
}

typedef struct {
    double t;
    int64_t v;
} chain_item;

static int cmp_chain_item(const void *x, const void *y)
{
    const chain_item *a = x, *b = y;
    if (a->t != b->t)
        return a->t < b->t ? -1 : 1;
    return (a->v > b->v) - (a->v < b->v);
}

/* Chains longer than this are sorted by qsort on precomputed parameters; shorter ones by
 * insertion (the common case: a few points per edge). An edge split into thousands of
 * pieces made the insertion sort, rerun after every split, the cost of the whole run. */
#define CHAIN_INSERTION_MAX 32

int64_t fm_edge_chain(const fm_constraints *c, const fm_tetmesh *m, int64_t e,
                      int64_t **chain, int64_t *capacity)
{
    int64_t a = c->edge_vertices[2 * e], b = c->edge_vertices[2 * e + 1];
    int64_t n = 2;
    for (int64_t v = c->edge_first[e]; v >= 0; v = c->next_same_owner[v])
        n++;
    if (n > *capacity) {
        int64_t cap = n * 2;
        int64_t *p = realloc(*chain, (size_t)cap * sizeof *p);
        if (!p)
            return -1;
        *chain = p;
        *capacity = cap;
    }
    int64_t *out = *chain;
    out[0] = a;
    int64_t k = 1;
    for (int64_t v = c->edge_first[e]; v >= 0; v = c->next_same_owner[v])
        out[k++] = v;
    out[k] = b;
    const double *pa = fm_vertex(m, (int32_t)a), *pb = fm_vertex(m, (int32_t)b);
    const double d[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
    if (n - 2 > CHAIN_INSERTION_MAX) {
        chain_item *items = malloc((size_t)(n - 2) * sizeof *items);
        if (!items)
            return -1;
        for (int64_t i = 1; i < n - 1; i++) {
            const double *pv = fm_vertex(m, (int32_t)out[i]);
            items[i - 1].t = (pv[0] - pa[0]) * d[0] + (pv[1] - pa[1]) * d[1] +
                             (pv[2] - pa[2]) * d[2];
            items[i - 1].v = out[i];
        }
        qsort(items, (size_t)(n - 2), sizeof *items, cmp_chain_item);
        for (int64_t i = 1; i < n - 1; i++)
            out[i] = items[i - 1].v;
        free(items);
    } else if (n > 3) {
        /* Order the Steiner points by their parameter along a->b. They were created
         * strictly inside distinct subsegments, so their parameters are distinct. */
        for (int64_t i = 2; i < n - 1; i++) {
            int64_t v = out[i];
            const double *pv = fm_vertex(m, (int32_t)v);
            double tv = (pv[0] - pa[0]) * d[0] + (pv[1] - pa[1]) * d[1] + (pv[2] - pa[2]) * d[2];
            int64_t j = i;
            for (; j > 1; j--) {
                const double *pu = fm_vertex(m, (int32_t)out[j - 1]);
                double tu = (pu[0] - pa[0]) * d[0] + (pu[1] - pa[1]) * d[1] +
                            (pu[2] - pa[2]) * d[2];
                if (tu <= tv)
                    break;
                out[j] = out[j - 1];
            }
            out[j] = v;
        }
    }
    return n;
}

int fm_side_of_triangle(fm_tetmesh *m, const fm_constraints *c, uint32_t t, int f, int64_t tri)
{
    const int32_t *tv = m->tets[t].v;
    const int64_t *iv = &c->tri_vertices[3 * tri];
    const double *A = fm_vertex(m, (int32_t)iv[0]), *B = fm_vertex(m, (int32_t)iv[1]),
                 *C = fm_vertex(m, (int32_t)iv[2]);
    int axis = fm_dominant_axis(&m->pred, A, B, C);
    int ref = fm_orient2d_axis(&m->pred, A, B, C, axis);
    /* The face in the order whose normal points into the tet: the tet is on the side of
     * the input triangle that this normal points to. */
    const double *p = fm_vertex(m, tv[fm_inward_face[f][0]]),
                 *q = fm_vertex(m, tv[fm_inward_face[f][1]]),
                 *s = fm_vertex(m, tv[fm_inward_face[f][2]]);
    int o = fm_orient2d_axis(&m->pred, p, q, s, axis);
    return o * ref > 0 ? 1 : -1;
}
