/*
 * frozen.c -- a frozen input face may not be split: the check after recovery.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "model/octree.h"
#include "parts/frozen.h"

void fm_frozen_protect_free(fm_frozen_protect *p)
{
    free(p->ends);
    free(p->level);
    memset(p, 0, sizeof *p);
}

/* Adds edge (a, b) to p at level 0, or raises its level; 0 when out of memory. */
static int protect_edge(fm_frozen_protect *p, int64_t a, int64_t b)
{
    const int64_t lo = a < b ? a : b, hi = a < b ? b : a;
    p->grown++;
    for (int64_t i = 0; i < p->count; i++)
        if (p->ends[2 * i] == lo && p->ends[2 * i + 1] == hi) {
            p->level[i]++;
            return 1;
        }
    if (p->count == p->capacity) {
        int64_t cap = p->capacity, cap2 = p->capacity;
        void *ends = p->ends, *level = p->level;
        if (!fm_grow(&ends, &cap, p->count + 1, 2 * sizeof *p->ends))
            return 0;
        p->ends = ends;
        if (!fm_grow(&level, &cap2, p->count + 1, sizeof *p->level))
            return 0;
        p->level = level;
        p->capacity = cap < cap2 ? cap : cap2;
    }
    p->ends[2 * p->count] = lo;
    p->ends[2 * p->count + 1] = hi;
    p->level[p->count++] = 0;
    return 1;
}

fm_status fm_frozen_check(const fm_constraints *con, const fm_tetmesh *mesh,
                          int64_t num_model_vertices, fm_frozen_protect *protect,
                          fm_error *error)
{
    int64_t first = -1, split_triangles = 0, split_edges = 0;
    for (int64_t v = num_model_vertices; v < con->num_vertices && first < 0; v++)
        if (con->kind[v] == FM_POINT_EDGE || con->kind[v] == FM_POINT_FACE)
            first = v;
    if (first < 0)
        return FM_OK;
    /* the owners with a Steiner point each: their lists start at a recorded point */
    int ok = 1;
    if (protect)
        protect->grown = 0;
    for (int64_t t = 0; t < con->num_triangles; t++) {
        if (con->tri_first[t] < 0)
            continue;
        split_triangles++;
        for (int k = 0; k < 3 && protect; k++) {
            const int64_t e = con->tri_edges[3 * t + k];
            ok &= protect_edge(protect, con->edge_vertices[2 * e], con->edge_vertices[2 * e + 1]);
        }
    }
    for (int64_t e = 0; e < con->num_edges; e++) {
        if (con->edge_first[e] < 0)
            continue;
        split_edges++;
        if (protect)
            ok &= protect_edge(protect, con->edge_vertices[2 * e], con->edge_vertices[2 * e + 1]);
    }
    if (!ok)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    const int64_t owner = con->owner[first];
    int64_t tri = owner;
    if (con->kind[first] == FM_POINT_EDGE) /* a triangle that has the edge */
        for (tri = 0; tri < con->num_triangles; tri++)
            if (con->tri_edges[3 * tri] == owner || con->tri_edges[3 * tri + 1] == owner ||
                con->tri_edges[3 * tri + 2] == owner)
                break;
    const int64_t face = tri < con->num_triangles ? con->tri_face[tri] : -1;
    const double *x = fm_vertex(mesh, (int32_t)first);
    return fm_fail(error, FM_ERR_RECOVERY_FAILED, face, -1, first, -1, -1,
                   "frozen face %lld cannot be recovered without a split: recovery put "
                   "Steiner point %lld at (%.17g, %.17g, %.17g) on its %s (%lld frozen "
                   "triangles and %lld frozen edges split in all)",
                   (long long)face, (long long)first, x[0], x[1], x[2],
                   con->kind[first] == FM_POINT_EDGE ? "edge" : "interior",
                   (long long)split_triangles, (long long)split_edges);
}

typedef struct ball_query {
    const double *x;       /* the lattice point */
    const double *balls;   /* 4 per edge: centre and squared radius */
} ball_query;

static int inside_ball(void *user, int64_t item)
{
    const ball_query *q = user;
    const double *b = &q->balls[4 * item];
    double d = 0;
    for (int k = 0; k < 3; k++)
        d += (q->x[k] - b[k]) * (q->x[k] - b[k]);
    return d < b[3];
}

/* The ball of edge (a, b): centre, squared radius r = factor x half its length, and its
 * box. */
static void edge_ball(const double *a, const double *b, double factor, double *ball,
                      double *box)
{
    double r2 = 0;
    for (int k = 0; k < 3; k++) {
        ball[k] = 0.5 * (a[k] + b[k]);
        r2 += 0.25 * (a[k] - b[k]) * (a[k] - b[k]);
    }
    const double r = factor * sqrt(r2);
    ball[3] = r * r;
    for (int k = 0; k < 3; k++) {
        box[k] = ball[k] - r;
        box[3 + k] = ball[k] + r;
    }
}

fm_status fm_frozen_clear_edge_balls(const fm_constraints *con, const double *xyz,
                                     const fm_frozen_protect *protect, double *lattice,
                                     int64_t *count, fm_error *error)
{
    const int64_t ne = con->num_edges + (protect ? protect->count : 0);
    double *balls = malloc((size_t)(ne ? ne : 1) * 4 * sizeof *balls);
    double *boxes = malloc((size_t)(ne ? ne : 1) * 6 * sizeof *boxes);
    fm_octree *tree = NULL;
    if (!balls || !boxes) {
        free(balls);
        free(boxes);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    for (int64_t e = 0; e < con->num_edges; e++)
        edge_ball(&xyz[3 * con->edge_vertices[2 * e]], &xyz[3 * con->edge_vertices[2 * e + 1]],
                  FM_FROZEN_BALL, &balls[4 * e], &boxes[6 * e]);
    for (int64_t i = 0; protect && i < protect->count; i++) {
        const int64_t e = con->num_edges + i;
        edge_ball(&xyz[3 * protect->ends[2 * i]], &xyz[3 * protect->ends[2 * i + 1]],
                  2.0 * (double)(1 << (protect->level[i] < 20 ? protect->level[i] : 20)),
                  &balls[4 * e], &boxes[6 * e]);
    }
    fm_status s = fm_octree_build(boxes, ne, FM_OCTREE_LEAF_SIZE, FM_OCTREE_MAX_DEPTH, &tree);
    free(boxes);
    if (s != FM_OK) {
        free(balls);
        return fm_fail(error, s, -1, -1, -1, -1, -1, "out of memory");
    }
    int64_t kept = 0;
    for (int64_t i = 0; i < *count; i++) {
        const double *p = &lattice[3 * i];
        ball_query q = {p, balls};
        if (fm_octree_query(tree, p, p, inside_ball, &q))
            continue;
        memmove(&lattice[3 * kept++], p, 3 * sizeof *p);
    }
    *count = kept;
    fm_octree_free(tree);
    free(balls);
    return FM_OK;
}
