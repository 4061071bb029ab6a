/* support_mesh_check.c -- see support_mesh_check.h. Slow where it must be exact, linear
 * (after sorting) elsewhere, so that a mesh of ~10^5 tets is checked in seconds. */
#include <float.h>
#include <gmp.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reference.h"
#include "support_mesh_check.h"

/* ------------------------------------------------------------------------------------
 * Exact arithmetic: orient3d and orient2d on doubles, a floating-point filter with a
 * conservative error bound first, mpq when it cannot decide.
 * ---------------------------------------------------------------------------------- */
typedef struct exact {
    mpq_t d[9], t, u, acc;
} exact;

static void exact_init(exact *x)
{
    for (int i = 0; i < 9; i++)
        mpq_init(x->d[i]);
    mpq_init(x->t);
    mpq_init(x->u);
    mpq_init(x->acc);
}

static void exact_clear(exact *x)
{
    for (int i = 0; i < 9; i++)
        mpq_clear(x->d[i]);
    mpq_clear(x->t);
    mpq_clear(x->u);
    mpq_clear(x->acc);
}

/* x->acc = det[b-a; c-a; d-a] exactly. */
static void det3_exact(exact *x, const double *a, const double *b, const double *c,
                       const double *d)
{
    const double *r[3] = {b, c, d};
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) {
            mpq_set_d(x->t, a[k]);
            mpq_set_d(x->d[3 * i + k], r[i][k]);
            mpq_sub(x->d[3 * i + k], x->d[3 * i + k], x->t);
        }
    mpq_t *m = x->d;
    mpq_set_ui(x->acc, 0, 1);
    static const int cof[3][3] = {{0, 4, 8}, {1, 5, 6}, {2, 3, 7}};
    static const int neg[3][3] = {{0, 5, 7}, {1, 3, 8}, {2, 4, 6}};
    for (int s = 0; s < 3; s++) {
        mpq_mul(x->t, m[cof[s][0]], m[cof[s][1]]);
        mpq_mul(x->t, x->t, m[cof[s][2]]);
        mpq_add(x->acc, x->acc, x->t);
        mpq_mul(x->t, m[neg[s][0]], m[neg[s][1]]);
        mpq_mul(x->t, x->t, m[neg[s][2]]);
        mpq_sub(x->acc, x->acc, x->t);
    }
}

/* sign det[b-a; c-a; d-a]. The filter's bound 8 eps * permanent is more than twice the
 * proven bound of the plain evaluation (Shewchuk's o3derrboundA, about 7.8e-16 times
 * the permanent, which includes the rounding of the differences). */
static int orient3d(exact *x, const double *a, const double *b, const double *c,
                    const double *d)
{
    const double ax = b[0] - a[0], ay = b[1] - a[1], az = b[2] - a[2];
    const double bx = c[0] - a[0], by = c[1] - a[1], bz = c[2] - a[2];
    const double cx = d[0] - a[0], cy = d[1] - a[1], cz = d[2] - a[2];
    const double det = ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) +
                       az * (bx * cy - by * cx);
    const double perm = fabs(ax) * (fabs(by * cz) + fabs(bz * cy)) +
                        fabs(ay) * (fabs(bx * cz) + fabs(bz * cx)) +
                        fabs(az) * (fabs(bx * cy) + fabs(by * cx));
    const double bound = 8.0 * DBL_EPSILON * perm;
    if (perm > 1e-250 && (det > bound || -det > bound))
        return det > 0 ? 1 : -1;
    det3_exact(x, a, b, c, d);
    return mpq_sgn(x->acc);
}

/* The two coordinates kept when axis is dropped, in cyclic order, so that orient2d in
 * the projection has the sign of the normal's component along axis. */
static void axis_pair(int axis, int *u, int *v)
{
    *u = (axis + 1) % 3;
    *v = (axis + 2) % 3;
}

/* sign of the 2D orientation of a, b, c after dropping coordinate axis. */
static int orient2d(exact *x, const double *a, const double *b, const double *c, int axis)
{
    int u, v;
    axis_pair(axis, &u, &v);
    const double l = (b[u] - a[u]) * (c[v] - a[v]), r = (b[v] - a[v]) * (c[u] - a[u]);
    const double det = l - r, bound = 4.0 * DBL_EPSILON * (fabs(l) + fabs(r));
    if (fabs(l) + fabs(r) > 1e-250 && (det > bound || -det > bound))
        return det > 0 ? 1 : -1;
    /* exact: (bu-au)(cv-av) - (bv-av)(cu-au) */
    mpq_t *m = x->d;
    const double *p[2] = {b, c};
    for (int i = 0; i < 2; i++) {
        mpq_set_d(x->t, a[u]);
        mpq_set_d(m[2 * i], p[i][u]);
        mpq_sub(m[2 * i], m[2 * i], x->t);
        mpq_set_d(x->t, a[v]);
        mpq_set_d(m[2 * i + 1], p[i][v]);
        mpq_sub(m[2 * i + 1], m[2 * i + 1], x->t);
    }
    mpq_mul(x->acc, m[0], m[3]);
    mpq_mul(x->t, m[1], m[2]);
    mpq_sub(x->acc, x->acc, x->t);
    return mpq_sgn(x->acc);
}

/* ------------------------------------------------------------------------------------
 * Small helpers
 * ---------------------------------------------------------------------------------- */
static void sub3(const double *a, const double *b, double *r)
{
    r[0] = a[0] - b[0];
    r[1] = a[1] - b[1];
    r[2] = a[2] - b[2];
}

static void cross3(const double *a, const double *b, double *r)
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm3(const double *a)
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

static double max_abs3(const double *a)
{
    double m = fabs(a[0]);
    if (fabs(a[1]) > m)
        m = fabs(a[1]);
    if (fabs(a[2]) > m)
        m = fabs(a[2]);
    return m;
}

/* Neumaier's compensated sum. */
typedef struct ksum {
    double s, c;
} ksum;

static void ksum_add(ksum *k, double x)
{
    const double t = k->s + x;
    if (fabs(k->s) >= fabs(x))
        k->c += (k->s - t) + x;
    else
        k->c += (x - t) + k->s;
    k->s = t;
}

/* Distance from p to the segment ab (3D, doubles: used against tolerances only). */
static double point_segment_distance(const double *p, const double *a, const double *b)
{
    double ab[3], ap[3];
    sub3(b, a, ab);
    sub3(p, a, ap);
    const double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    double t = l2 > 0 ? (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / l2 : 0.0;
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    const double d[3] = {ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]};
    return norm3(d);
}

/* ------------------------------------------------------------------------------------
 * The report: per property a failure count and the first failure's message.
 * ---------------------------------------------------------------------------------- */
typedef struct tally {
    int64_t count[CHECK_PROPERTY_COUNT];
    char first[CHECK_PROPERTY_COUNT][320];
} tally;

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void
fail(tally *t, check_property p, const char *fmt, ...)
{
    if (t->count[p]++ == 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(t->first[p], sizeof t->first[p], fmt, ap);
        va_end(ap);
    }
}

static const char *const property_names[CHECK_PROPERTY_COUNT] = {
    "indices", "orientation", "face sharing", "outer boundary", "triangle is a tet face",
    "triangle record", "conformity: area", "conformity: plane", "conformity: inside",
    "crossing", "region volumes", "region count", "separating", "sides"};

const char *check_property_name(check_property p)
{
    return (p >= 0 && p < CHECK_PROPERTY_COUNT) ? property_names[p] : "?";
}

/* ------------------------------------------------------------------------------------
 * Tet faces and constrained triangles, keyed by their sorted vertex triple
 * ---------------------------------------------------------------------------------- */
typedef struct face_rec {
    int64_t v[3]; /* sorted */
    int64_t owner; /* tet, or constrained triangle */
    int local;     /* the local face (opposite vertex) of the tet */
} face_rec;

static int face_cmp(const void *pa, const void *pb)
{
    const face_rec *a = pa, *b = pb;
    for (int i = 0; i < 3; i++)
        if (a->v[i] != b->v[i])
            return a->v[i] < b->v[i] ? -1 : 1;
    return (a->owner > b->owner) - (a->owner < b->owner);
}

static int key_cmp(const int64_t *k, const face_rec *r)
{
    for (int i = 0; i < 3; i++)
        if (k[i] != r->v[i])
            return k[i] < r->v[i] ? -1 : 1;
    return 0;
}

static void sort3(const int64_t *in, int64_t *out)
{
    int64_t a = in[0], b = in[1], c = in[2], t;
    if (a > b) { t = a; a = b; b = t; }
    if (b > c) { t = b; b = c; c = t; }
    if (a > b) { t = a; a = b; b = t; }
    out[0] = a;
    out[1] = b;
    out[2] = c;
}

/* The first record with key k in the sorted array r[0..n), or -1. */
static int64_t find_first(const face_rec *r, int64_t n, const int64_t *k)
{
    int64_t lo = 0, hi = n;
    while (lo < hi) {
        const int64_t mid = lo + (hi - lo) / 2;
        if (key_cmp(k, &r[mid]) > 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return (lo < n && key_cmp(k, &r[lo]) == 0) ? lo : -1;
}

/* +1 when the permutation taking (t[0..3]) to (a, b, c, d) is even, -1 when odd: for a
 * positively oriented tet t this is the sign of orient3d(a, b, c, d), i.e. +1 when the
 * apex d lies on the side the normal of (a, b, c) points to. */
static int apex_side(const int64_t *t, int64_t a, int64_t b, int64_t c, int64_t d)
{
    const int64_t q[4] = {a, b, c, d};
    int pos[4];
    for (int i = 0; i < 4; i++) {
        pos[i] = -1;
        for (int k = 0; k < 4; k++)
            if (t[k] == q[i])
                pos[i] = k;
    }
    int inv = 0;
    for (int i = 0; i < 4; i++)
        for (int k = i + 1; k < 4; k++)
            inv += pos[i] > pos[k];
    return (inv & 1) ? -1 : 1;
}

/* ------------------------------------------------------------------------------------
 * The input faces' geometry
 * ---------------------------------------------------------------------------------- */
typedef struct face_geom {
    double normal[3]; /* Newell vector: twice the vector area */
    double area;
    int axis;          /* the normal's dominant component */
    int sign;          /* sign of normal[axis] */
    int64_t plane[3];  /* three vertices spanning the plane (the largest fan triangle) */
    double scale;      /* largest coordinate magnitude of the face */
} face_geom;

static void face_geometry(const check_model *m, int64_t f, face_geom *g)
{
    const int64_t *fv = m->face_vertices + m->face_offsets[f];
    const int64_t n = m->face_offsets[f + 1] - m->face_offsets[f];
    double nw[3] = {0, 0, 0}, best = -1;
    g->scale = 0;
    g->plane[0] = fv[0];
    g->plane[1] = fv[1];
    g->plane[2] = fv[n > 2 ? 2 : 1];
    for (int64_t k = 0; k < n; k++) {
        const double *p = m->xyz + 3 * fv[k], *q = m->xyz + 3 * fv[(k + 1) % n];
        nw[0] += (p[1] - q[1]) * (p[2] + q[2]);
        nw[1] += (p[2] - q[2]) * (p[0] + q[0]);
        nw[2] += (p[0] - q[0]) * (p[1] + q[1]);
        if (max_abs3(p) > g->scale)
            g->scale = max_abs3(p);
    }
    for (int64_t k = 1; k + 1 < n; k++) {
        double u[3], w[3], c[3];
        sub3(m->xyz + 3 * fv[k], m->xyz + 3 * fv[0], u);
        sub3(m->xyz + 3 * fv[k + 1], m->xyz + 3 * fv[0], w);
        cross3(u, w, c);
        if (norm3(c) > best) {
            best = norm3(c);
            g->plane[1] = fv[k];
            g->plane[2] = fv[k + 1];
        }
    }
    memcpy(g->normal, nw, sizeof nw);
    g->area = 0.5 * norm3(nw);
    /* The dominant axis and its sign from the Newell components computed exactly
     * (component a = sum of p_u q_v - q_u p_v, u = a+1, v = a+2): in doubles a face
     * 1e-300 thin beside unit coordinates cancels to 0 and took the wrong sign. */
    mpq_t A[3], t, x, y;
    for (int a = 0; a < 3; a++)
        mpq_init(A[a]);
    mpq_init(t);
    mpq_init(x);
    mpq_init(y);
    for (int64_t k = 0; k < n; k++) {
        const double *p = m->xyz + 3 * fv[k], *q = m->xyz + 3 * fv[(k + 1) % n];
        for (int a = 0; a < 3; a++) {
            const int u = (a + 1) % 3, v = (a + 2) % 3;
            mpq_set_d(x, p[u]);
            mpq_set_d(y, q[v]);
            mpq_mul(t, x, y);
            mpq_add(A[a], A[a], t);
            mpq_set_d(x, q[u]);
            mpq_set_d(y, p[v]);
            mpq_mul(t, x, y);
            mpq_sub(A[a], A[a], t);
        }
    }
    g->axis = 0;
    for (int a = 1; a < 3; a++) {
        mpq_abs(x, A[a]);
        mpq_abs(y, A[g->axis]);
        if (mpq_cmp(x, y) > 0)
            g->axis = a;
    }
    g->sign = mpq_sgn(A[g->axis]);
    for (int a = 0; a < 3; a++)
        mpq_clear(A[a]);
    mpq_clear(t);
    mpq_clear(x);
    mpq_clear(y);
}

/* Is p inside the (closed) polygon of face f in its dominant projection (crossing
 * number, doubles), or within tol of its border in 3D? */
static int inside_face(const check_model *m, int64_t f, const face_geom *g, const double *p,
                       double tol, double *border_distance)
{
    const int64_t *fv = m->face_vertices + m->face_offsets[f];
    const int64_t n = m->face_offsets[f + 1] - m->face_offsets[f];
    int u, v, in = 0;
    axis_pair(g->axis, &u, &v);
    double dmin = INFINITY;
    for (int64_t k = 0; k < n; k++) {
        const double *a = m->xyz + 3 * fv[k], *b = m->xyz + 3 * fv[(k + 1) % n];
        if ((a[v] > p[v]) != (b[v] > p[v])) {
            const double x = a[u] + (p[v] - a[v]) * (b[u] - a[u]) / (b[v] - a[v]);
            if (x > p[u])
                in = !in;
        }
        const double d = point_segment_distance(p, a, b);
        if (d < dmin)
            dmin = d;
    }
    if (border_distance)
        *border_distance = dmin;
    return in || dmin <= tol;
}

/* The border edges of face f that are sides of its fan triangle k (vertices 0, k, k+1). */
static int fan_border_edges(const int64_t *fv, int64_t n, int64_t k, int64_t e[3][2])
{
    int c = 0;
    e[c][0] = fv[k];
    e[c][1] = fv[k + 1];
    c++;
    if (k == 1) {
        e[c][0] = fv[0];
        e[c][1] = fv[1];
        c++;
    }
    if (k + 2 == n) {
        e[c][0] = fv[n - 1];
        e[c][1] = fv[0];
        c++;
    }
    return c;
}

/* ------------------------------------------------------------------------------------
 * Spatial grid over the input faces' fan triangles (for the crossing test)
 * ---------------------------------------------------------------------------------- */
typedef struct fan_tri {
    int64_t face, k; /* face f, triangle (0, k, k+1) of its fan */
    double lo[3], hi[3];
} fan_tri;

typedef struct grid {
    int res;
    double lo[3], cell[3];
    int64_t *start; /* res^3 + 1 */
    int64_t *items;
} grid;

static void grid_range(const grid *g, const double *lo, const double *hi, int *a, int *b)
{
    for (int k = 0; k < 3; k++) {
        int i0 = (int)floor((lo[k] - g->lo[k]) / g->cell[k]);
        int i1 = (int)floor((hi[k] - g->lo[k]) / g->cell[k]);
        a[k] = i0 < 0 ? 0 : (i0 >= g->res ? g->res - 1 : i0);
        b[k] = i1 < 0 ? 0 : (i1 >= g->res ? g->res - 1 : i1);
    }
}

static int grid_build(grid *g, const fan_tri *t, int64_t n, const double *lo, const double *hi)
{
    int res = (int)ceil(cbrt((double)n / 2.0));
    g->res = res < 1 ? 1 : (res > 96 ? 96 : res);
    for (int k = 0; k < 3; k++) {
        const double ext = hi[k] - lo[k] > 0 ? hi[k] - lo[k] : 1.0;
        g->lo[k] = lo[k] - 1e-6 * ext;
        g->cell[k] = ext * (1 + 2e-6) / g->res;
    }
    const int64_t ncell = (int64_t)g->res * g->res * g->res;
    g->start = calloc((size_t)ncell + 1, sizeof(int64_t));
    if (!g->start)
        return -1;
    int a[3], b[3];
    for (int pass = 0; pass < 2; pass++) {
        for (int64_t i = 0; i < n; i++) {
            grid_range(g, t[i].lo, t[i].hi, a, b);
            for (int x = a[0]; x <= b[0]; x++)
                for (int y = a[1]; y <= b[1]; y++)
                    for (int z = a[2]; z <= b[2]; z++) {
                        const int64_t c = ((int64_t)x * g->res + y) * g->res + z;
                        if (pass == 0)
                            g->start[c + 1]++;
                        else
                            g->items[g->start[c]++] = i;
                    }
        }
        if (pass == 0) {
            for (int64_t c = 0; c < ncell; c++)
                g->start[c + 1] += g->start[c];
            g->items = malloc((size_t)(g->start[ncell] + 1) * sizeof(int64_t));
            if (!g->items)
                return -1;
        } else {
            for (int64_t c = ncell; c > 0; c--)
                g->start[c] = g->start[c - 1];
            g->start[0] = 0;
        }
    }
    return 0;
}

static int i64_cmp(const void *pa, const void *pb)
{
    const int64_t a = *(const int64_t *)pa, b = *(const int64_t *)pb;
    return (a > b) - (a < b);
}

static int contains_i64(const int64_t *s, int64_t n, int64_t key)
{
    int64_t lo = 0, hi = n;
    while (lo < hi) {
        const int64_t mid = lo + (hi - lo) / 2;
        if (s[mid] < key)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && s[lo] == key;
}

/* ------------------------------------------------------------------------------------
 * The checks
 * ---------------------------------------------------------------------------------- */
typedef struct ctx {
    const check_model *m;
    const check_mesh *h;
    exact x;
    tally t;
    int n_regions; /* the model's */
    face_geom *geom;
    face_rec *tf;  /* tet faces, sorted */
    int64_t ntf;
    face_rec *ct;  /* constrained triangles, sorted */
} ctx;

static const double *P(const ctx *c, int64_t i)
{
    return c->h->xyz + 3 * i;
}

static const double *V(const ctx *c, int64_t i)
{
    return c->m->xyz + 3 * i;
}

static int check_indices(ctx *c)
{
    const check_model *m = c->m;
    const check_mesh *h = c->h;
    int ok = 1;
    for (int64_t f = 0; f < m->n_faces; f++)
        for (int64_t k = m->face_offsets[f]; k < m->face_offsets[f + 1]; k++)
            if (m->face_vertices[k] < 0 || m->face_vertices[k] >= m->n_vertices) {
                fail(&c->t, CHECK_INDICES, "model face %lld uses vertex %lld of %lld",
                     (long long)f, (long long)m->face_vertices[k], (long long)m->n_vertices);
                ok = 0;
            }
    if (h->n_points < m->n_vertices) {
        fail(&c->t, CHECK_INDICES, "the mesh has %lld points, fewer than the %lld input vertices",
             (long long)h->n_points, (long long)m->n_vertices);
        ok = 0;
    } else {
        for (int64_t i = 0; i < m->n_vertices; i++)
            if (memcmp(P(c, i), V(c, i), 3 * sizeof(double)) != 0) {
                fail(&c->t, CHECK_INDICES, "mesh point %lld is not input vertex %lld",
                     (long long)i, (long long)i);
                ok = 0;
                break;
            }
    }
    for (int64_t t = 0; t < h->n_tets; t++) {
        const int64_t *v = h->tets + 4 * t;
        int bad = 0;
        for (int i = 0; i < 4; i++) {
            if (v[i] < 0 || v[i] >= h->n_points)
                bad = 1;
            for (int k = 0; k < i; k++)
                if (v[i] == v[k])
                    bad = 1;
        }
        if (bad) {
            fail(&c->t, CHECK_INDICES, "tet %lld has vertices %lld %lld %lld %lld (out of range "
                 "or repeated)", (long long)t, (long long)v[0], (long long)v[1],
                 (long long)v[2], (long long)v[3]);
            ok = 0;
        }
        if (h->tet_regions[t] < 0 || h->tet_regions[t] >= c->n_regions) {
            fail(&c->t, CHECK_INDICES, "tet %lld has region %d, outside 0..%d", (long long)t,
                 (int)h->tet_regions[t], c->n_regions - 1);
            ok = 0;
        }
    }
    for (int64_t k = 0; k < h->n_triangles; k++) {
        const int64_t *v = h->triangles + 3 * k;
        if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= h->n_points || v[1] >= h->n_points ||
            v[2] >= h->n_points || v[0] == v[1] || v[1] == v[2] || v[0] == v[2] ||
            h->triangle_faces[k] < 0 || h->triangle_faces[k] >= m->n_faces) {
            fail(&c->t, CHECK_INDICES, "constrained triangle %lld (%lld %lld %lld, face %lld) "
                 "has an index out of range or repeated", (long long)k, (long long)v[0],
                 (long long)v[1], (long long)v[2], (long long)h->triangle_faces[k]);
            ok = 0;
        }
    }
    return ok;
}

static void check_orientation(ctx *c)
{
    for (int64_t t = 0; t < c->h->n_tets; t++) {
        const int64_t *v = c->h->tets + 4 * t;
        if (ref_orient3d(P(c, v[0]), P(c, v[1]), P(c, v[2]), P(c, v[3])) <= 0)
            fail(&c->t, CHECK_ORIENTATION, "tet %lld (%lld %lld %lld %lld) is not positively "
                 "oriented", (long long)t, (long long)v[0], (long long)v[1], (long long)v[2],
                 (long long)v[3]);
    }
}

/* Builds the sorted tet faces and constrained triangles. */
static int build_keys(ctx *c)
{
    const check_mesh *h = c->h;
    c->ntf = 4 * h->n_tets;
    c->tf = malloc((size_t)(c->ntf + 1) * sizeof(face_rec));
    c->ct = malloc((size_t)(h->n_triangles + 1) * sizeof(face_rec));
    if (!c->tf || !c->ct)
        return -1;
    for (int64_t t = 0; t < h->n_tets; t++)
        for (int i = 0; i < 4; i++) {
            int64_t tri[3], k = 0;
            for (int j = 0; j < 4; j++)
                if (j != i)
                    tri[k++] = h->tets[4 * t + j];
            face_rec *r = &c->tf[4 * t + i];
            sort3(tri, r->v);
            r->owner = t;
            r->local = i;
        }
    qsort(c->tf, (size_t)c->ntf, sizeof(face_rec), face_cmp);
    for (int64_t k = 0; k < h->n_triangles; k++) {
        sort3(h->triangles + 3 * k, c->ct[k].v);
        c->ct[k].owner = k;
        c->ct[k].local = 0;
    }
    qsort(c->ct, (size_t)h->n_triangles, sizeof(face_rec), face_cmp);
    return 0;
}

/* Face sharing, outer boundary and the separating property, over the tet faces. */
static void check_tet_faces(ctx *c)
{
    const check_mesh *h = c->h;
    const check_model *m = c->m;
    for (int64_t i = 0; i < c->ntf;) {
        int64_t j = i + 1;
        while (j < c->ntf && key_cmp(c->tf[i].v, &c->tf[j]) == 0)
            j++;
        const int64_t *k = c->tf[i].v;
        const int64_t ct = find_first(c->ct, h->n_triangles, k);
        if (j - i > 2) {
            fail(&c->t, CHECK_FACE_SHARING, "face (%lld %lld %lld) is in %lld tets",
                 (long long)k[0], (long long)k[1], (long long)k[2], (long long)(j - i));
        } else if (j - i == 2) {
            const face_rec *a = &c->tf[i], *b = &c->tf[i + 1];
            const int64_t *ta = h->tets + 4 * a->owner, *tb = h->tets + 4 * b->owner;
            const int sa = apex_side(ta, k[0], k[1], k[2], ta[a->local]);
            const int sb = apex_side(tb, k[0], k[1], k[2], tb[b->local]);
            if (sa == sb)
                fail(&c->t, CHECK_FACE_SHARING, "tets %lld and %lld lie on the same side of their "
                     "common face (%lld %lld %lld)", (long long)a->owner, (long long)b->owner,
                     (long long)k[0], (long long)k[1], (long long)k[2]);
            if (h->tet_regions[a->owner] != h->tet_regions[b->owner] && ct < 0)
                fail(&c->t, CHECK_SEPARATING, "face (%lld %lld %lld) between tet %lld (region %d) "
                     "and tet %lld (region %d) is not a constrained triangle", (long long)k[0],
                     (long long)k[1], (long long)k[2], (long long)a->owner,
                     (int)h->tet_regions[a->owner], (long long)b->owner,
                     (int)h->tet_regions[b->owner]);
        } else {
            int ok = 0;
            if (ct >= 0) {
                const int64_t f = h->triangle_faces[c->ct[ct].owner];
                ok = m->region_positive[f] == FM_EXTERIOR || m->region_negative[f] == FM_EXTERIOR;
            }
            if (!ok)
                fail(&c->t, CHECK_OUTER_BOUNDARY, "face (%lld %lld %lld) of tet %lld (region %d) "
                     "has no neighbour but is %s", (long long)k[0], (long long)k[1],
                     (long long)k[2], (long long)c->tf[i].owner,
                     (int)h->tet_regions[c->tf[i].owner],
                     ct < 0 ? "not a constrained triangle"
                            : "a constrained triangle of a face with no exterior side");
        }
        i = j;
    }
}

/* Each constrained triangle: a tet face once, its record, its sides. */
static void check_triangles(ctx *c)
{
    const check_mesh *h = c->h;
    const check_model *m = c->m;
    for (int64_t q = 0; q < h->n_triangles; q++)
        if (q > 0 && key_cmp(c->ct[q - 1].v, &c->ct[q]) == 0)
            fail(&c->t, CHECK_TRIANGLE_IS_FACE, "constrained triangles %lld and %lld have the "
                 "same vertices (%lld %lld %lld)", (long long)c->ct[q - 1].owner,
                 (long long)c->ct[q].owner, (long long)c->ct[q].v[0], (long long)c->ct[q].v[1],
                 (long long)c->ct[q].v[2]);
    for (int64_t k = 0; k < h->n_triangles; k++) {
        const int64_t *tv = h->triangles + 3 * k, f = h->triangle_faces[k];
        const int32_t rp = h->triangle_region_positive[k], rn = h->triangle_region_negative[k];
        if (h->triangle_fragments[k] != m->fragment[f] || rp != m->region_positive[f] ||
            rn != m->region_negative[f])
            fail(&c->t, CHECK_TRIANGLE_RECORD, "constrained triangle %lld of face %lld says "
                 "fragment %d, sides %d/%d; the face has fragment %d, sides %d/%d",
                 (long long)k, (long long)f, (int)h->triangle_fragments[k], (int)rp, (int)rn,
                 (int)m->fragment[f], (int)m->region_positive[f], (int)m->region_negative[f]);
        const face_geom *g = &c->geom[f];
        const int o = orient2d(&c->x, P(c, tv[0]), P(c, tv[1]), P(c, tv[2]), g->axis);
        if (o != g->sign)
            fail(&c->t, CHECK_TRIANGLE_RECORD, "constrained triangle %lld (%lld %lld %lld) of "
                 "face %lld is %s", (long long)k, (long long)tv[0], (long long)tv[1],
                 (long long)tv[2], (long long)f,
                 o == 0 ? "degenerate in the face's projection" : "oriented against its face");
        int64_t key[3];
        sort3(tv, key);
        const int64_t first = find_first(c->tf, c->ntf, key);
        if (first < 0) {
            fail(&c->t, CHECK_TRIANGLE_IS_FACE, "constrained triangle %lld (%lld %lld %lld) of "
                 "face %lld is not a face of any tet", (long long)k, (long long)tv[0],
                 (long long)tv[1], (long long)tv[2], (long long)f);
            continue;
        }
        int have[2] = {0, 0}; /* [0]: a tet on the negative side, [1]: positive */
        for (int64_t i = first; i < c->ntf && key_cmp(key, &c->tf[i]) == 0; i++) {
            const int64_t *tt = h->tets + 4 * c->tf[i].owner;
            const int s = apex_side(tt, tv[0], tv[1], tv[2], tt[c->tf[i].local]);
            const int32_t want = s > 0 ? rp : rn, got = h->tet_regions[c->tf[i].owner];
            have[s > 0] = 1;
            if (want != got)
                fail(&c->t, CHECK_SIDES, "constrained triangle %lld of face %lld claims region %d "
                     "on its %s side; tet %lld there has region %d", (long long)k, (long long)f,
                     (int)want, s > 0 ? "positive" : "negative", (long long)c->tf[i].owner,
                     (int)got);
        }
        for (int s = 0; s < 2; s++)
            if (!have[s] && (s ? rp : rn) != FM_EXTERIOR)
                fail(&c->t, CHECK_SIDES, "constrained triangle %lld of face %lld claims region %d "
                     "on its %s side, where there is no tet", (long long)k, (long long)f,
                     (int)(s ? rp : rn), s ? "positive" : "negative");
    }
}

/* Conformity: area sums, plane and inside tests. */
static int check_conformity(ctx *c)
{
    const check_mesh *h = c->h;
    const check_model *m = c->m;
    ksum *area = calloc((size_t)m->n_faces + 1, sizeof(ksum));
    /* per face the sum of 0.5 |u| |w| over its triangles: the rounding of a triangle's
     * area from its edge vectors u, w is relative to that, not to the area (a needle's
     * cross product cancels) */
    double *scale = calloc((size_t)m->n_faces + 1, sizeof *scale);
    if (!area || !scale) {
        free(area);
        free(scale);
        return -1;
    }
    for (int64_t k = 0; k < h->n_triangles; k++) {
        const int64_t *tv = h->triangles + 3 * k, f = h->triangle_faces[k];
        const face_geom *g = &c->geom[f];
        double u[3], w[3], n[3];
        sub3(P(c, tv[1]), P(c, tv[0]), u);
        sub3(P(c, tv[2]), P(c, tv[0]), w);
        cross3(u, w, n);
        ksum_add(&area[f], 0.5 * norm3(n));
        scale[f] += 0.5 * norm3(u) * norm3(w);
        const double *a = V(c, g->plane[0]), *b = V(c, g->plane[1]), *cc = V(c, g->plane[2]);
        /* Lengths measured in units of 2^e ~ the face's scale (exact power-of-two
         * scaling), so that neither the normal's norm nor the determinant underflows or
         * overflows on models of size 1e-300 or 1e300 (0/0 made the test fail there). */
        const int e = g->scale > 0 ? ilogb(g->scale) : 0;
        double pu[3], pw[3], pn[3];
        sub3(b, a, pu);
        sub3(cc, a, pw);
        for (int j = 0; j < 3; j++) {
            pu[j] = ldexp(pu[j], -e);
            pw[j] = ldexp(pw[j], -e);
        }
        cross3(pu, pw, pn);
        /* the norm without squaring underflow (a face 1e-300 thin has a tiny normal) */
        const double pmax = max_abs3(pn);
        const double pnorm = pmax > 0 ? pmax * hypot(hypot(pn[0] / pmax, pn[1] / pmax),
                                                     pn[2] / pmax)
                                      : 0.0;
        for (int i = 0; i < 3; i++) {
            const double *p = P(c, tv[i]);
            const double M = fmax(g->scale, max_abs3(p));
            const double ulp = DBL_EPSILON * M, ulp_scaled = ldexp(ulp, -e);
            /* distance to the plane = |det[b-a; c-a; p-a]| / |(b-a) x (c-a)| */
            det3_exact(&c->x, a, b, cc, p);
            if (e > 0)
                mpq_div_2exp(c->x.acc, c->x.acc, (mp_bitcnt_t)(3 * e));
            else if (e < 0)
                mpq_mul_2exp(c->x.acc, c->x.acc, (mp_bitcnt_t)(-3 * e));
            const double dist = fabs(mpq_get_d(c->x.acc)) / pnorm; /* scaled by 2^-e */
            if (!(dist <= CHECK_PLANE_TOLERANCE_ULPS * ulp_scaled))
                fail(&c->t, CHECK_CONFORM_PLANE, "vertex %lld (%.17g, %.17g, %.17g) of constrained "
                     "triangle %lld is %.3g (%.1f ulps) off the plane of face %lld",
                     (long long)tv[i], p[0], p[1], p[2], (long long)k, ldexp(dist, e),
                     dist / ulp_scaled, (long long)f);
            double bd;
            if (!inside_face(m, f, g, p, CHECK_INSIDE_TOLERANCE_ULPS * ulp, &bd))
                fail(&c->t, CHECK_CONFORM_INSIDE, "vertex %lld (%.17g, %.17g, %.17g) of constrained "
                     "triangle %lld lies outside face %lld (%.3g from its border)",
                     (long long)tv[i], p[0], p[1], p[2], (long long)k, (long long)f, bd);
        }
    }
    for (int64_t f = 0; f < m->n_faces; f++) {
        const double sum = area[f].s + area[f].c, want = c->geom[f].area;
        if (!(fabs(sum - want) <= CHECK_AREA_RELATIVE * fmax(want, scale[f])))
            fail(&c->t, CHECK_CONFORM_AREA, "face %lld (fragment %d) has area %.17g; its "
                 "constrained triangles sum to %.17g (relative error %.3g)", (long long)f,
                 (int)m->fragment[f], want, sum, fabs(sum - want) / want);
    }
    free(area);
    free(scale);
    return 0;
}

typedef struct edge {
    int64_t a, b;
} edge;

static int edge_cmp(const void *pa, const void *pb)
{
    const edge *x = pa, *y = pb;
    if (x->a != y->a)
        return x->a < y->a ? -1 : 1;
    return (x->b > y->b) - (x->b < y->b);
}

/* Does the mesh edge pq cross fan triangle k of face f (exactly)? Returns 1 for a
 * crossing, 2 for one forgiven near the face's border, 0 otherwise. */
static int edge_crosses(ctx *c, const double *p, const double *q, int64_t f, int64_t k,
                        double *where)
{
    const check_model *m = c->m;
    const int64_t *fv = m->face_vertices + m->face_offsets[f];
    const int64_t n = m->face_offsets[f + 1] - m->face_offsets[f];
    const double *a = V(c, fv[0]), *b = V(c, fv[k]), *d = V(c, fv[k + 1]);
    const int op = orient3d(&c->x, a, b, d, p), oq = orient3d(&c->x, a, b, d, q);
    const face_geom *g = &c->geom[f];
    if (op * oq < 0) {
        const int s1 = orient3d(&c->x, p, q, a, b), s2 = orient3d(&c->x, p, q, b, d),
                  s3 = orient3d(&c->x, p, q, d, a);
        if (!((s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0)))
            return 0;
        /* the crossing point, approximately, to forgive crossings at rounding distance
         * from the border */
        double u[3], w[3], nn[3], pa[3], qa[3];
        sub3(b, a, u);
        sub3(d, a, w);
        cross3(u, w, nn);
        sub3(p, a, pa);
        sub3(q, a, qa);
        const double dp = nn[0] * pa[0] + nn[1] * pa[1] + nn[2] * pa[2];
        const double dq = nn[0] * qa[0] + nn[1] * qa[1] + nn[2] * qa[2];
        const double t = dp / (dp - dq);
        for (int i = 0; i < 3; i++)
            where[i] = p[i] + t * (q[i] - p[i]);
        double bd;
        const int in = inside_face(m, f, g, where, 0.0, &bd);
        const double M = fmax(g->scale, fmax(max_abs3(p), max_abs3(q)));
        if (bd <= CHECK_CROSSING_BORDER_TOLERANCE_ULPS * DBL_EPSILON * M)
            return 2;
        /* A fan triangle of a non-convex polygon covers points outside it (a dart's notch):
         * a crossing there, clear of the border, is no crossing of the face. */
        return in;
    }
    if (op == 0 && oq == 0) {
        /* in the face's plane: a proper crossing of one of its border edges */
        int64_t e[3][2];
        const int ne = fan_border_edges(fv, n, k, e);
        for (int i = 0; i < ne; i++) {
            const double *u = V(c, e[i][0]), *w = V(c, e[i][1]);
            const int o1 = orient2d(&c->x, p, q, u, g->axis), o2 = orient2d(&c->x, p, q, w, g->axis);
            const int o3 = orient2d(&c->x, u, w, p, g->axis), o4 = orient2d(&c->x, u, w, q, g->axis);
            if (o1 * o2 < 0 && o3 * o4 < 0) {
                for (int j = 0; j < 3; j++)
                    where[j] = 0.5 * (p[j] + q[j]);
                return 1;
            }
        }
    }
    return 0;
}

static int check_crossings(ctx *c, int64_t *forgiven)
{
    const check_mesh *h = c->h;
    const check_model *m = c->m;
    int rc = -1;
    edge *E = malloc((size_t)(6 * h->n_tets + 1) * sizeof(edge));
    int64_t nfan = 0;
    for (int64_t f = 0; f < m->n_faces; f++)
        nfan += m->face_offsets[f + 1] - m->face_offsets[f] - 2;
    fan_tri *T = malloc((size_t)(nfan + 1) * sizeof(fan_tri));
    /* (face, vertex) pairs of the vertices that lie on each face: its own and those of
     * the constrained triangles that record it; edges at such vertices touch the face
     * there by construction and their rounding must not count as a crossing */
    int64_t non = h->n_triangles * 3;
    for (int64_t f = 0; f < m->n_faces; f++)
        non += m->face_offsets[f + 1] - m->face_offsets[f];
    int64_t *on = malloc((size_t)(non + 1) * sizeof(int64_t));
    int64_t *stamp = malloc((size_t)(nfan + 1) * sizeof(int64_t));
    grid g = {0};
    if (!E || !T || !on || !stamp)
        goto done;
    int64_t ne = 0;
    static const int pairs[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    for (int64_t t = 0; t < h->n_tets; t++)
        for (int i = 0; i < 6; i++) {
            int64_t a = h->tets[4 * t + pairs[i][0]], b = h->tets[4 * t + pairs[i][1]];
            E[ne].a = a < b ? a : b;
            E[ne].b = a < b ? b : a;
            ne++;
        }
    qsort(E, (size_t)ne, sizeof(edge), edge_cmp);
    int64_t nu = 0;
    for (int64_t i = 0; i < ne; i++)
        if (nu == 0 || edge_cmp(&E[nu - 1], &E[i]) != 0)
            E[nu++] = E[i];
    const int64_t np = h->n_points;
    non = 0;
    for (int64_t k = 0; k < h->n_triangles; k++)
        for (int i = 0; i < 3; i++)
            on[non++] = h->triangle_faces[k] * np + h->triangles[3 * k + i];
    for (int64_t f = 0; f < m->n_faces; f++)
        for (int64_t k = m->face_offsets[f]; k < m->face_offsets[f + 1]; k++)
            on[non++] = f * np + m->face_vertices[k];
    qsort(on, (size_t)non, sizeof(int64_t), i64_cmp);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    int64_t q = 0;
    for (int64_t f = 0; f < m->n_faces; f++) {
        const int64_t *fv = m->face_vertices + m->face_offsets[f];
        const int64_t n = m->face_offsets[f + 1] - m->face_offsets[f];
        for (int64_t k = 1; k + 1 < n; k++, q++) {
            T[q].face = f;
            T[q].k = k;
            const int64_t vv[3] = {fv[0], fv[k], fv[k + 1]};
            for (int a = 0; a < 3; a++) {
                T[q].lo[a] = INFINITY;
                T[q].hi[a] = -INFINITY;
                for (int i = 0; i < 3; i++) {
                    T[q].lo[a] = fmin(T[q].lo[a], V(c, vv[i])[a]);
                    T[q].hi[a] = fmax(T[q].hi[a], V(c, vv[i])[a]);
                }
                lo[a] = fmin(lo[a], T[q].lo[a]);
                hi[a] = fmax(hi[a], T[q].hi[a]);
            }
        }
    }
    if (nfan > 0 && grid_build(&g, T, nfan, lo, hi) != 0)
        goto done;
    for (int64_t i = 0; i < nfan; i++)
        stamp[i] = -1;
    for (int64_t e = 0; e < nu && nfan > 0; e++) {
        const double *p = P(c, E[e].a), *qq = P(c, E[e].b);
        double elo[3], ehi[3];
        for (int a = 0; a < 3; a++) {
            elo[a] = fmin(p[a], qq[a]);
            ehi[a] = fmax(p[a], qq[a]);
        }
        int A[3], B[3];
        grid_range(&g, elo, ehi, A, B);
        for (int x = A[0]; x <= B[0]; x++)
            for (int y = A[1]; y <= B[1]; y++)
                for (int z = A[2]; z <= B[2]; z++) {
                    const int64_t cell = ((int64_t)x * g.res + y) * g.res + z;
                    for (int64_t s = g.start[cell]; s < g.start[cell + 1]; s++) {
                        const int64_t ti = g.items[s];
                        if (stamp[ti] == e)
                            continue;
                        stamp[ti] = e;
                        const fan_tri *tr = &T[ti];
                        int apart = 0;
                        for (int a = 0; a < 3; a++)
                            if (ehi[a] < tr->lo[a] || elo[a] > tr->hi[a])
                                apart = 1;
                        if (apart || contains_i64(on, non, tr->face * np + E[e].a) ||
                            contains_i64(on, non, tr->face * np + E[e].b))
                            continue;
                        double w[3];
                        const int r = edge_crosses(c, p, qq, tr->face, tr->k, w);
                        if (r == 2)
                            (*forgiven)++;
                        else if (r == 1)
                            fail(&c->t, CHECK_CROSSING, "mesh edge %lld-%lld crosses face %lld "
                                 "(fragment %d) at about (%.17g, %.17g, %.17g)",
                                 (long long)E[e].a, (long long)E[e].b, (long long)tr->face,
                                 (int)m->fragment[tr->face], w[0], w[1], w[2]);
                    }
                }
    }
    rc = 0;
done:
    free(E);
    free(T);
    free(on);
    free(stamp);
    free(g.start);
    free(g.items);
    return rc;
}

/* Exact 6 x volume sums: the mesh's per tet region, the model's per divergence theorem. */
static int check_volumes(ctx *c, const double *expected, int n_expected)
{
    const int R = c->n_regions;
    mpq_t *mesh = malloc((size_t)(R + 1) * sizeof(mpq_t));
    mpq_t *model = malloc((size_t)(R + 1) * sizeof(mpq_t));
    if (!mesh || !model) {
        free(mesh);
        free(model);
        return -1;
    }
    for (int r = 0; r < R; r++) {
        mpq_init(mesh[r]);
        mpq_init(model[r]);
    }
    int64_t *ntets = calloc((size_t)R + 1, sizeof(int64_t));
    for (int64_t t = 0; t < c->h->n_tets; t++) {
        const int32_t r = c->h->tet_regions[t];
        if (r < 0 || r >= R)
            continue;
        const int64_t *v = c->h->tets + 4 * t;
        det3_exact(&c->x, P(c, v[0]), P(c, v[1]), P(c, v[2]), P(c, v[3]));
        mpq_add(mesh[r], mesh[r], c->x.acc);
        if (ntets)
            ntets[r]++;
    }
    const check_model *m = c->m;
    const double zero[3] = {0, 0, 0};
    for (int64_t f = 0; f < m->n_faces; f++) {
        const int32_t rp = m->region_positive[f], rn = m->region_negative[f];
        if (rp == rn)
            continue;
        const int64_t *fv = m->face_vertices + m->face_offsets[f];
        const int64_t n = m->face_offsets[f + 1] - m->face_offsets[f];
        for (int64_t k = 1; k + 1 < n; k++) {
            /* det(p0, p1, p2) = det[p0 - 0; p1 - 0; p2 - 0] */
            det3_exact(&c->x, zero, V(c, fv[0]), V(c, fv[k]), V(c, fv[k + 1]));
            if (rn >= 0 && rn < R)
                mpq_add(model[rn], model[rn], c->x.acc);
            if (rp >= 0 && rp < R)
                mpq_sub(model[rp], model[rp], c->x.acc);
        }
    }
    int present = 0;
    for (int r = 0; r < R; r++) {
        const double vm = mpq_get_d(mesh[r]) / 6.0, vi = mpq_get_d(model[r]) / 6.0;
        if (ntets && ntets[r] > 0)
            present++;
        if (!(fabs(vm - vi) <= CHECK_VOLUME_RELATIVE * fabs(vi)))
            fail(&c->t, CHECK_VOLUME, "region %d: the tets' volume is %.17g, the model's %.17g "
                 "(relative error %.3g)", r, vm, vi, fabs(vm - vi) / fabs(vi));
        if (expected && r < n_expected && !(fabs(vm - expected[r]) <= CHECK_VOLUME_RELATIVE *
                                                                       fabs(expected[r])))
            fail(&c->t, CHECK_VOLUME, "region %d: the tets' volume is %.17g, expected %.17g "
                 "(relative error %.3g)", r, vm, expected[r],
                 fabs(vm - expected[r]) / fabs(expected[r]));
    }
    if (R != n_expected || present != n_expected)
        fail(&c->t, CHECK_REGION_COUNT, "expected %d regions; the model labels %d, the tets "
             "have %d", n_expected, R, present);
    for (int r = 0; r < R; r++) {
        mpq_clear(mesh[r]);
        mpq_clear(model[r]);
    }
    free(mesh);
    free(model);
    free(ntets);
    return 0;
}

static int model_regions(const check_model *m)
{
    int R = 0;
    for (int64_t f = 0; f < m->n_faces; f++) {
        if (m->region_positive[f] + 1 > R)
            R = m->region_positive[f] + 1;
        if (m->region_negative[f] + 1 > R)
            R = m->region_negative[f] + 1;
    }
    return R;
}

int check_mesh_arrays(const check_model *model, const check_mesh *mesh,
                      const double *expected_volumes, int n_expected,
                      int64_t counts[CHECK_PROPERTY_COUNT], char *report, size_t len)
{
    ctx c;
    memset(&c, 0, sizeof c);
    c.m = model;
    c.h = mesh;
    c.n_regions = model_regions(model);
    exact_init(&c.x);
    int rc = -1;
    int64_t forgiven = 0;
    c.geom = malloc((size_t)(model->n_faces + 1) * sizeof(face_geom));
    if (!c.geom)
        goto done;
    if (!check_indices(&c)) {
        /* nothing else can be trusted to stay within the arrays */
        rc = 0;
        goto summary;
    }
    for (int64_t f = 0; f < model->n_faces; f++)
        face_geometry(model, f, &c.geom[f]);
    check_orientation(&c);
    if (build_keys(&c) != 0)
        goto done;
    check_tet_faces(&c);
    check_triangles(&c);
    if (check_conformity(&c) != 0 || check_crossings(&c, &forgiven) != 0 ||
        check_volumes(&c, expected_volumes, n_expected) != 0)
        goto done;
    rc = 0;
summary:
    if (report && len) {
        size_t used = 0;
        report[0] = 0;
        int nfail = 0;
        for (int p = 0; p < CHECK_PROPERTY_COUNT; p++) {
            if (!c.t.count[p])
                continue;
            nfail++;
            int w = snprintf(report + used, len - used, "FAIL %s (%lld): %s\n",
                             property_names[p], (long long)c.t.count[p], c.t.first[p]);
            if (w > 0)
                used += (size_t)w < len - used ? (size_t)w : len - used - 1;
        }
        snprintf(report + used, len - used,
                 "%d of %d properties failed; %lld tets, %lld constrained triangles, %lld "
                 "border-grazing crossings forgiven\n",
                 nfail, (int)CHECK_PROPERTY_COUNT, (long long)mesh->n_tets,
                 (long long)mesh->n_triangles, (long long)forgiven);
    }
done:
    if (rc == 0) {
        rc = 0;
        for (int p = 0; p < CHECK_PROPERTY_COUNT; p++)
            rc += c.t.count[p] != 0;
    } else if (report && len) {
        snprintf(report, len, "check_mesh_arrays: out of memory\n");
    }
    if (counts)
        for (int p = 0; p < CHECK_PROPERTY_COUNT; p++)
            counts[p] = c.t.count[p];
    exact_clear(&c.x);
    free(c.geom);
    free(c.tf);
    free(c.ct);
    return rc;
}

int check_model_region_volumes(const check_model *model, double *volumes, int n_regions)
{
    const int R = model_regions(model);
    exact x;
    exact_init(&x);
    mpq_t acc;
    mpq_init(acc);
    const double zero[3] = {0, 0, 0};
    for (int r = 0; r < n_regions && r < R; r++) {
        mpq_set_ui(acc, 0, 1);
        for (int64_t f = 0; f < model->n_faces; f++) {
            const int32_t rp = model->region_positive[f], rn = model->region_negative[f];
            if (rp == rn || (rp != r && rn != r))
                continue;
            const int64_t *fv = model->face_vertices + model->face_offsets[f];
            const int64_t n = model->face_offsets[f + 1] - model->face_offsets[f];
            for (int64_t k = 1; k + 1 < n; k++) {
                det3_exact(&x, zero, model->xyz + 3 * fv[0], model->xyz + 3 * fv[k],
                           model->xyz + 3 * fv[k + 1]);
                if (rn == r)
                    mpq_add(acc, acc, x.acc);
                else
                    mpq_sub(acc, acc, x.acc);
            }
        }
        volumes[r] = mpq_get_d(acc) / 6.0;
    }
    mpq_clear(acc);
    exact_clear(&x);
    return R;
}

fm_status check_model_to_fm(const check_model *model, fm_model **out)
{
    fm_status st = fm_model_create(out);
    if (st != FM_OK)
        return st;
    st = fm_model_add_vertices(*out, model->xyz, model->n_vertices);
    for (int64_t f = 0; st == FM_OK && f < model->n_faces; f++)
        st = fm_model_add_face(*out, model->face_vertices + model->face_offsets[f],
                               (int)(model->face_offsets[f + 1] - model->face_offsets[f]),
                               model->fragment[f], model->region_positive[f],
                               model->region_negative[f]);
    if (st != FM_OK) {
        fm_model_free(*out);
        *out = NULL;
    }
    return st;
}
