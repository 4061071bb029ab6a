/*
 * delaunay_faces.c -- the interface triangles flipped to a Delaunay triangulation within
 * each input face (fm_interfaces_make_delaunay, parts.h).
 *
 * Recovery re-triangulates the tets a face crosses, so the recovered triangles inside an
 * input face need not be Delaunay in its plane. A whole build never asks for those
 * triangles again; a part does, as frozen triangles: every edge of theirs must be an edge
 * of the part's Delaunay tetrahedralization, and a non-Delaunay edge inside a face is
 * not (the circle of any sphere through its ends contains a corner of the quadrilateral
 * around it). So each edge inside a face (two triangles of one face use it) is flipped
 * while the far corner of one triangle is inside the other's circumcircle and the
 * quadrilateral is convex (both new triangles turn like the old ones, by a margin): the
 * flipped triangles stay inside the face, keep its orientation and record, and the edges
 * on input edges are never touched. Floating point: a flip is a choice between two valid
 * triangulations of a convex quadrilateral, and the margin keeps a near-cocircular one
 * from being flipped back and forth. Deterministic: passes over the edges in sorted
 * order, each triangle flipped at most once per pass.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "parts/parts.h"

/* Relative margins of the Delaunay test (squared distances) and the convexity test. */
#define INCIRCLE_MARGIN 1e-9
#define CONVEX_MARGIN 1e-9
#define MAX_PASSES 64

typedef struct edge_use {
    int64_t a, b;  /* a < b */
    int64_t tri;
    int slot;      /* the triangle's edge (v[slot], v[slot + 1 mod 3]) */
} edge_use;

static int compare_use(const void *x, const void *y)
{
    const edge_use *u = x, *v = y;
    if (u->a != v->a)
        return u->a < v->a ? -1 : 1;
    if (u->b != v->b)
        return u->b < v->b ? -1 : 1;
    return (u->tri > v->tri) - (u->tri < v->tri);
}

static void sub(const double *p, const double *q, double *d)
{
    for (int k = 0; k < 3; k++)
        d[k] = p[k] - q[k];
}

static void cross(const double *u, const double *v, double *w)
{
    w[0] = u[1] * v[2] - u[2] * v[1];
    w[1] = u[2] * v[0] - u[0] * v[2];
    w[2] = u[0] * v[1] - u[1] * v[0];
}

static double dot(const double *u, const double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

/* Whether d is inside the circumcircle of triangle abc (d in its plane). */
static int in_circumcircle(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], n[3], t1[3], t2[3], w[3], centre[3];
    sub(b, a, u);
    sub(c, a, v);
    cross(u, v, n);
    const double nn = dot(n, n);
    if (!(nn > 0))
        return 0;
    /* centre = a + (|u|^2 (v x n) + |v|^2 (n x u)) / (2 |n|^2) */
    cross(v, n, t1);
    cross(n, u, t2);
    const double uu = dot(u, u), vv = dot(v, v);
    for (int k = 0; k < 3; k++)
        centre[k] = a[k] + (uu * t1[k] + vv * t2[k]) / (2 * nn);
    sub(a, centre, w);
    const double r2 = dot(w, w);
    sub(d, centre, w);
    return dot(w, w) < r2 * (1 - INCIRCLE_MARGIN);
}

/* Whether triangle pqr turns like normal n, by the margin (relative to the areas). */
static int turns_like(const double *p, const double *q, const double *r, const double *n)
{
    double u[3], v[3], m[3];
    sub(q, p, u);
    sub(r, p, v);
    cross(u, v, m);
    return dot(m, n) > CONVEX_MARGIN * sqrt(dot(m, m) * dot(n, n));
}

fm_status fm_interfaces_make_delaunay(fm_interfaces *ifc, fm_error *error)
{
    const int64_t nt = ifc->num_triangles;
    edge_use *use = malloc((size_t)(nt ? 3 * nt : 1) * sizeof *use);
    uint8_t *flipped = malloc((size_t)(nt ? nt : 1));
    if (!use || !flipped) {
        free(use);
        free(flipped);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    int64_t *tri = ifc->triangles;
    for (int pass = 0, flips = 1; pass < MAX_PASSES && flips; pass++) {
        flips = 0;
        memset(flipped, 0, (size_t)nt);
        for (int64_t t = 0; t < nt; t++)
            for (int k = 0; k < 3; k++) {
                const int64_t p = tri[3 * t + k], q = tri[3 * t + (k + 1) % 3];
                use[3 * t + k] = (edge_use){p < q ? p : q, p < q ? q : p, t, k};
            }
        qsort(use, (size_t)(3 * nt), sizeof *use, compare_use);
        for (int64_t i = 0, j; i < 3 * nt; i = j) {
            for (j = i + 1; j < 3 * nt && use[j].a == use[i].a && use[j].b == use[i].b; j++)
                ;
            const int64_t t1 = use[i].tri, t2 = use[i + (j - i > 1)].tri;
            if (j - i != 2 || ifc->triangle_face[t1] != ifc->triangle_face[t2] ||
                flipped[t1] || flipped[t2])
                continue;
            /* t1 = (a, b, c) from its slot, t2 = (b, a, d) */
            const int s1 = use[i].slot, s2 = use[i + 1].slot;
            const int64_t a = tri[3 * t1 + s1], b = tri[3 * t1 + (s1 + 1) % 3],
                          c = tri[3 * t1 + (s1 + 2) % 3], d = tri[3 * t2 + (s2 + 2) % 3];
            if (tri[3 * t2 + s2] != b) /* the two do not turn alike: leave them */
                continue;
            const double *A = &ifc->xyz[3 * a], *B = &ifc->xyz[3 * b], *C = &ifc->xyz[3 * c],
                         *D = &ifc->xyz[3 * d];
            if (!in_circumcircle(A, B, C, D))
                continue;
            double u[3], v[3], n[3];
            sub(B, A, u);
            sub(C, A, v);
            cross(u, v, n);
            if (!turns_like(A, D, C, n) || !turns_like(D, B, C, n))
                continue;
            tri[3 * t1] = a, tri[3 * t1 + 1] = d, tri[3 * t1 + 2] = c;
            tri[3 * t2] = d, tri[3 * t2 + 1] = b, tri[3 * t2 + 2] = c;
            flipped[t1] = flipped[t2] = 1;
            flips++;
        }
    }
    free(use);
    free(flipped);
    return FM_OK;
}
