/*
 * validate_intersect.c -- the validation's intersection check (see validate_internal.h):
 * triangles of the model's faces that meet beyond what they share, and unused vertices
 * lying on a face. Every decision is an exact predicate.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kernel/intersect.h"
#include "model/octree.h"
#include "model/validate_internal.h"
#include "parallel.h"

static void triangle_points(const fm_check_ctx *c, const fm_model_triangles *t, int64_t i,
                            const double *out[3])
{
    for (int k = 0; k < 3; k++)
        out[k] = X(c, t->vertices[3 * i + k]);
}

static int64_t group_find(int64_t *parent, int64_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]]; /* path halving */
        x = parent[x];
    }
    return x;
}

/* One side of a triangle edge while grouping: the higher endpoint, the triangle, and
 * the triangle's vertex opposite the edge. */
typedef struct tri_edge {
    int64_t hi, tri, opposite;
} tri_edge;

static int cmp_tri_edge(const void *a, const void *b)
{
    const tri_edge *x = a, *y = b;
    if (x->hi != y->hi)
        return x->hi < y->hi ? -1 : 1;
    return (x->tri > y->tri) - (x->tri < y->tri);
}

/* Sorts r[0 .. n) by cmp_tri_edge. The lists are short (the edges at one vertex), where
 * insertion sort costs less than qsort's calls; the (hi, tri) keys are distinct (two edges
 * of one triangle at a vertex have different other ends), so every sort gives the same
 * order. */
static void sort_tri_edges(tri_edge *r, int64_t n)
{
    if (n > 16) {
        qsort(r, (size_t)n, sizeof *r, cmp_tri_edge);
        return;
    }
    for (int64_t i = 1; i < n; i++) {
        const tri_edge x = r[i];
        int64_t j = i;
        for (; j > 0 && cmp_tri_edge(&r[j - 1], &x) > 0; j--)
            r[j] = r[j - 1];
        r[j] = x;
    }
}

/* Sorts group[i] so that triangles in one exactly coplanar patch (connected through
 * shared edges whose two triangles lie in one plane) get the same id. Coplanar
 * neighbours are the common case on CAD-like and box-like models, and knowing their
 * coplanarity combinatorially spares every pair of the patch the exact orientation
 * tests that end in an exact zero, i.e. in the slow GMP path. One exact test per
 * shared edge is spent here instead. */
static fm_status plane_groups(fm_check_ctx *c, const fm_model_triangles *t, int64_t *group)
{
    const int64_t nv = c->m->num_vertices, ne = 3 * t->count;
    int64_t *start = calloc((size_t)nv + 2, sizeof(int64_t));
    tri_edge *rec = malloc((size_t)(ne + 1) * sizeof *rec);
    if (!start || !rec) {
        free(start);
        free(rec);
        return no_memory(c, "coplanar patches");
    }
    for (int64_t i = 0; i < t->count; i++) {
        group[i] = i;
        const int64_t *v = t->vertices + 3 * i;
        for (int k = 0; k < 3; k++) {
            const int64_t a = v[k], b = v[(k + 1) % 3];
            start[(a < b ? a : b) + 2]++;
        }
    }
    for (int64_t i = 0; i < nv; i++)
        start[i + 2] += start[i + 1];
    for (int64_t i = 0; i < t->count; i++) {
        const int64_t *v = t->vertices + 3 * i;
        for (int k = 0; k < 3; k++) {
            const int64_t a = v[k], b = v[(k + 1) % 3];
            rec[start[(a < b ? a : b) + 1]++] = (tri_edge){a < b ? b : a, i, v[(k + 2) % 3]};
        }
    }
    for (int64_t lo = 0; lo < nv; lo++) {
        tri_edge *r = rec + start[lo];
        const int64_t n = start[lo + 1] - start[lo];
        sort_tri_edges(r, n);
        for (int64_t i = 0; i < n;) {
            int64_t j = i + 1;
            while (j < n && r[j].hi == r[i].hi)
                j++;
            const double *a[3];
            triangle_points(c, t, r[i].tri, a);
            for (int64_t k = i + 1; k < j; k++) {
                const int64_t gi = group_find(group, r[i].tri), gk = group_find(group, r[k].tri);
                if (gi != gk && fm_orient3d(c->p, a[0], a[1], a[2], X(c, r[k].opposite)) == 0)
                    group[gk > gi ? gk : gi] = gk > gi ? gi : gk;
            }
            i = j;
        }
    }
    for (int64_t i = 0; i < t->count; i++)
        group[i] = group_find(group, i);
    free(start);
    free(rec);
    return FM_OK;
}

/* The triangles to test for intersection, by runs of consecutive triangles: one octree
 * query over the union of the run's boxes gathers every triangle whose box touches one of
 * them, and each triangle of the run then tests those of the gathered list whose boxes
 * touch its own. That is the sequence its own query would visit, in the same order: the
 * query visits the tree depth first in one fixed order, which a smaller box only prunes,
 * and the box test is the query's. A run ends after RUN_TRIANGLES, or when its union box
 * would span more than RUN_SPREAD times the largest extent of its boxes along an axis:
 * beyond that the gathered triangles would mostly be far from each one. */
#define RUN_TRIANGLES 32
#define RUN_SPREAD 3.0

typedef struct gathered {
    int64_t *v;
    int64_t n, cap;
    int oom;
} gathered;

static int gather(void *user, int64_t j)
{
    gathered *g = user;
    if (g->n == g->cap) {
        const int64_t cap = g->cap ? 2 * g->cap : 256;
        int64_t *w = realloc(g->v, (size_t)cap * sizeof *w);
        if (!w) {
            g->oom = 1;
            return 1;
        }
        g->v = w;
        g->cap = cap;
    }
    g->v[g->n++] = j;
    return 0;
}

/* The closed boxes touch (the octree's test). */
static int boxes_touch(const double *a, const double *b)
{
    return a[0] <= b[3] && a[3] >= b[0] && a[1] <= b[4] && a[4] >= b[1] && a[2] <= b[5] &&
           a[5] >= b[2];
}

/* The end of the run of triangles that starts at i0 (see RUN_TRIANGLES), and its union
 * box in u. */
static int64_t run_end(const double *boxes, int64_t i0, int64_t n, double u[6])
{
    memcpy(u, boxes + 6 * i0, 6 * sizeof *u);
    double largest = 0;
    for (int k = 0; k < 3; k++)
        largest = fmax(largest, u[3 + k] - u[k]);
    int64_t i = i0 + 1;
    for (; i < n && i - i0 < RUN_TRIANGLES; i++) {
        const double *b = boxes + 6 * i;
        double w[6], big = largest;
        for (int k = 0; k < 3; k++) {
            w[k] = fmin(u[k], b[k]);
            w[3 + k] = fmax(u[3 + k], b[3 + k]);
            big = fmax(big, b[3 + k] - b[k]);
        }
        int spread = 0;
        for (int k = 0; k < 3; k++)
            spread |= w[3 + k] - w[k] > RUN_SPREAD * big;
        if (spread)
            break;
        memcpy(u, w, sizeof w);
        largest = big;
    }
    return i;
}

/* The first triangle j > i, in the order of i's octree query, that intersects triangle i,
 * among the gathered ones; -1 when none. */
static int64_t first_hit(fm_check_ctx *c, const fm_model_triangles *t, const int64_t *group,
                         const double *boxes, const gathered *g, int64_t i)
{
    const double *a[3], *b[3];
    triangle_points(c, t, i, a);
    const double *bi = boxes + 6 * i;
    for (int64_t k = 0; k < g->n; k++) {
        const int64_t j = g->v[k];
        if (j <= i || !boxes_touch(boxes + 6 * j, bi))
            continue;
        triangle_points(c, t, j, b);
        if (fm_triangles_intersect(c->p, a, t->vertices + 3 * i, b, t->vertices + 3 * j,
                                   group[i] == group[j]))
            return j;
    }
    return -1;
}

static const char *contact_words(fm_seg_tri r)
{
    switch (r) {
    case FM_ST_CROSS: return "crosses";
    case FM_ST_TOUCH_VERTEX: return "passes through a vertex of";
    case FM_ST_TOUCH_EDGE: return "touches an edge of";
    case FM_ST_ENDPOINT_IN: return "ends inside (a T-junction)";
    case FM_ST_COPLANAR: return "lies in the plane of and overlaps";
    default: return "meets";
    }
}

/* A point near where segment pq meets the plane of triangle t (for the message only). */
static void plane_point(const double *pp, const double *q, const double *const t[3],
                        double out[3])
{
    double u[3], w[3], n[3];
    for (int k = 0; k < 3; k++) {
        u[k] = t[1][k] - t[0][k];
        w[k] = t[2][k] - t[0][k];
    }
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    double dp = 0, dq = 0;
    for (int k = 0; k < 3; k++) {
        dp += n[k] * (pp[k] - t[0][k]);
        dq += n[k] * (q[k] - t[0][k]);
    }
    const double s = (dp != dq) ? dp / (dp - dq) : 0.5;
    const double tt = (s >= 0 && s <= 1) ? s : 0.5;
    for (int k = 0; k < 3; k++)
        out[k] = pp[k] + tt * (q[k] - pp[k]);
}

/* Reports the intersecting pair of triangles i < j with a witness edge. */
static fm_status report_intersection(fm_check_ctx *c, const fm_model_triangles *t, int64_t i, int64_t j)
{
    const int64_t fi = t->face[i], fj = t->face[j];
    const int64_t *vi = t->vertices + 3 * i, *vj = t->vertices + 3 * j;
    const double *a[3], *b[3];
    triangle_points(c, t, i, a);
    triangle_points(c, t, j, b);
    char what[256];
    double at[3] = {a[0][0], a[0][1], a[0][2]};
    snprintf(what, sizeof what, "triangle (%lld, %lld, %lld) of face %lld overlaps triangle "
             "(%lld, %lld, %lld) of face %lld",
             (long long)vi[0], (long long)vi[1], (long long)vi[2], (long long)fi,
             (long long)vj[0], (long long)vj[1], (long long)vj[2], (long long)fj);
    /* Look for an edge of one triangle, not made of shared vertices only, whose contact
     * with the other is not merely a shared vertex. */
    for (int side = 0; side < 2; side++) {
        const int64_t *ve = side ? vj : vi, *vo = side ? vi : vj;
        const double *const *pe = side ? b : a, *const *po = side ? a : b;
        const int64_t fe = side ? fj : fi, fo = side ? fi : fj;
        for (int e = 0; e < 3; e++) {
            const int64_t p0 = ve[e], p1 = ve[(e + 1) % 3];
            int sh0 = 0, sh1 = 0;
            for (int k = 0; k < 3; k++) {
                sh0 |= vo[k] == p0;
                sh1 |= vo[k] == p1;
            }
            if (sh0 || sh1)
                continue;
            fm_seg_tri r = fm_segment_triangle(c->p, pe[e], pe[(e + 1) % 3], po[0], po[1], po[2]);
            if (r == FM_ST_DISJOINT)
                continue;
            if (r == FM_ST_COPLANAR) {
                for (int k = 0; k < 3; k++)
                    at[k] = 0.5 * (pe[e][k] + pe[(e + 1) % 3][k]);
            } else {
                plane_point(pe[e], pe[(e + 1) % 3], po, at);
            }
            snprintf(what, sizeof what, "edge %lld-%lld of face %lld %s face %lld",
                     (long long)p0, (long long)p1, (long long)fe, contact_words(r),
                     (long long)fo);
            side = 2;
            break;
        }
    }
    if (fi == fj)
        return fm_fail(c->error, FM_ERR_INTERSECTING_FACES, fi, fj, -1, frag(c, fi), -1,
                       "face %lld (fragment %d) intersects itself: %s near (%.9g, %.9g, %.9g)",
                       (long long)fi, frag(c, fi), what, at[0], at[1], at[2]);
    return fm_fail(c->error, FM_ERR_INTERSECTING_FACES, fi, fj, -1, frag(c, fi), -1,
                   "faces %lld and %lld (fragments %d and %d) intersect: %s near (%.9g, %.9g, "
                   "%.9g)",
                   (long long)fi, (long long)fj, frag(c, fi), frag(c, fj), what, at[0], at[1],
                   at[2]);
}

/* The runs' tests run on the workers, RUNS_PER_CHUNK runs per chunk, each worker with its
 * own gathered list and predicates. Each run keeps its own first hit; the failure reported
 * is that of the first run with one (its first triangle with a hit, and that triangle's
 * first hit), which is the one the runs taken in order would find first. A worker skips
 * the runs after the first run known to fail: none of them can be the first. */
#define RUNS_PER_CHUNK 4

typedef struct run_job {
    fm_check_ctx *c;
    const fm_model_triangles *t;
    const int64_t *group;
    const double *boxes;
    const fm_octree *tree;
    const int64_t *run_start;       /* num_runs + 1 */
    int64_t *hit;                   /* per run: 2 (i, j), -1 -1 without a hit; -2 -2: out
                                       of memory */
    atomic_int_fast64_t first_failed;   /* the smallest run known to fail */
    gathered g[FM_MAX_THREADS];
    fm_predicates p[FM_MAX_THREADS];
} run_job;

static void run_range(void *context, int64_t begin, int64_t end, int worker)
{
    run_job *job = context;
    gathered *g = &job->g[worker];
    fm_check_ctx c = *job->c;
    c.p = &job->p[worker];
    for (int64_t run = begin; run < end; run++) {
        int64_t *hit = &job->hit[2 * run];
        hit[0] = hit[1] = -1;
        if (run > atomic_load(&job->first_failed))
            continue;
        const int64_t i0 = job->run_start[run], i1 = job->run_start[run + 1];
        double u[6];
        run_end(job->boxes, i0, i1, u);
        g->n = 0;
        fm_octree_query(job->tree, u, u + 3, gather, g);
        if (g->oom) {
            g->oom = 0;
            hit[0] = hit[1] = -2;
        }
        for (int64_t i = i0; i < i1 && hit[0] == -1; i++) {
            const int64_t j = first_hit(&c, job->t, job->group, job->boxes, g, i);
            if (j >= 0) {
                hit[0] = i;
                hit[1] = j;
            }
        }
        if (hit[0] != -1) {
            int_fast64_t known = atomic_load(&job->first_failed);
            while (run < known && !atomic_compare_exchange_weak(&job->first_failed, &known, run))
                ;
        }
    }
}

/* The runs of triangles (run_end), cut in order; the number of runs, -1 when out of
 * memory. */
static int64_t cut_runs(const double *boxes, int64_t n, int64_t **run_start)
{
    int64_t *start = malloc((size_t)(n + 1) * sizeof *start), runs = 0;
    if (!start)
        return -1;
    for (int64_t i0 = 0; i0 < n;) {
        double u[6];
        start[runs++] = i0;
        i0 = run_end(boxes, i0, n, u);
    }
    start[runs] = n;
    *run_start = start;
    return runs;
}

/* The first intersecting pair in the order of the triangles and of their queries,
 * reported; FM_OK when there is none. */
static fm_status first_intersection(fm_check_ctx *c, const fm_model_triangles *t,
                                    const int64_t *group, const double *boxes,
                                    const fm_octree *tree)
{
    int64_t *run_start = NULL;
    const int64_t runs = cut_runs(boxes, t->count, &run_start);
    run_job *job = calloc(1, sizeof *job);
    int64_t *hit = runs >= 0 ? malloc((size_t)(2 * runs + 1) * sizeof *hit) : NULL;
    if (!job || !hit) {
        free(run_start);
        free(job);
        free(hit);
        return no_memory(c, "intersections");
    }
    *job = (run_job){.c = c, .t = t, .group = group, .boxes = boxes, .tree = tree,
                     .run_start = run_start, .hit = hit};
    atomic_init(&job->first_failed, INT_FAST64_MAX);
    for (int w = 0; w < FM_MAX_THREADS; w++)
        fm_predicates_init(&job->p[w]);
    fm_parallel_for(c->threads, runs, RUNS_PER_CHUNK, run_range, job);
    for (int w = 0; w < FM_MAX_THREADS; w++) {
        fm_predicates_absorb(c->p, &job->p[w]);
        free(job->g[w].v);
    }
    fm_status st = FM_OK;
    for (int64_t run = 0; run < runs && st == FM_OK; run++)
        if (hit[2 * run] == -2)
            st = no_memory(c, "intersections");
        else if (hit[2 * run] >= 0)
            st = report_intersection(c, t, hit[2 * run], hit[2 * run + 1]);
    free(run_start);
    free(job);
    free(hit);
    return st;
}

/* An unused vertex (a well, a sensor) becomes a mesh vertex; on an input face or edge it
 * would have to split that face, which the model does not say: it must be a corner of the
 * face's polygon instead. */
typedef struct {
    fm_check_ctx *c;
    const fm_model_triangles *tri;
    const double *p;
    int64_t hit;
} point_ctx;

static int point_on_triangle(void *user, int64_t j)
{
    point_ctx *s = user;
    const double *a[3];
    triangle_points(s->c, s->tri, j, a);
    if (fm_orient3d(s->c->p, a[0], a[1], a[2], s->p) != 0)
        return 0;
    const int axis = fm_dominant_axis(s->c->p, a[0], a[1], a[2]);
    if (axis < 0)
        return 0;
    const int o = fm_orient2d_axis(s->c->p, a[0], a[1], a[2], axis);
    for (int k = 0; k < 3; k++)
        if (fm_orient2d_axis(s->c->p, a[k], a[(k + 1) % 3], s->p, axis) == -o)
            return 0;
    s->hit = j;
    return 1;
}

static fm_status check_unused_on_faces(fm_check_ctx *c, const fm_model_triangles *t, fm_octree *tree)
{
    const fm_model *m = c->m;
    uint8_t *used = calloc((size_t)(m->num_vertices ? m->num_vertices : 1), 1);
    if (!used)
        return no_memory(c, "unused vertices");
    for (int64_t i = 0; i < 3 * t->count; i++)
        used[t->vertices[i]] = 1;
    fm_status st = FM_OK;
    for (int64_t v = 0; v < m->num_vertices && st == FM_OK; v++) {
        if (used[v])
            continue;
        const double *x = X(c, v);
        point_ctx s = {.c = c, .tri = t, .p = x, .hit = -1};
        if (fm_octree_query(tree, x, x, point_on_triangle, &s)) {
            const int64_t f = t->face[s.hit];
            st = fm_fail(c->error, FM_ERR_INTERSECTING_FACES, f, -1, v, frag(c, f), -1,
                         "vertex %lld at (%.17g, %.17g, %.17g) is used by no face but lies on "
                         "face %lld of fragment %d (inside or on its boundary): a vertex on a "
                         "face must be a corner of that face's polygon",
                         (long long)v, x[0], x[1], x[2], (long long)f, frag(c, f));
        }
    }
    free(used);
    return st;
}

fm_status fm_check_intersections(fm_check_ctx *c, const fm_model_triangles *t)
{
    double *boxes = malloc((size_t)(6 * t->count + 1) * sizeof(double));
    if (!boxes)
        return no_memory(c, "intersections");
    for (int64_t i = 0; i < t->count; i++) {
        double *box = boxes + 6 * i;
        const double *x = X(c, t->vertices[3 * i]);
        for (int k = 0; k < 3; k++)
            box[k] = box[3 + k] = x[k];
        for (int v = 1; v < 3; v++) {
            x = X(c, t->vertices[3 * i + v]);
            for (int k = 0; k < 3; k++) {
                box[k] = fmin(box[k], x[k]);
                box[3 + k] = fmax(box[3 + k], x[k]);
            }
        }
    }
    int64_t *group = malloc((size_t)(t->count + 1) * sizeof(int64_t));
    if (!group) {
        free(boxes);
        return no_memory(c, "intersections");
    }
    fm_status st = plane_groups(c, t, group);
    if (st != FM_OK) {
        free(boxes);
        free(group);
        return st;
    }
    fm_octree *tree = NULL;
    st = fm_octree_build(boxes, t->count, FM_OCTREE_LEAF_SIZE, FM_OCTREE_MAX_DEPTH, &tree);
    if (st != FM_OK) {
        free(boxes);
        free(group);
        return no_memory(c, "intersections (octree)");
    }
    st = first_intersection(c, t, group, boxes, tree);
    if (st == FM_OK)
        st = check_unused_on_faces(c, t, tree);
    fm_octree_free(tree);
    free(boxes);
    free(group);
    return st;
}
