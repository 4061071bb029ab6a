/*
 * support_excuse.c -- the excuse rule of shared/tools/unforced_bad.py (support_excuse.h).
 */
#include "support_excuse.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reference.h"

static const long double DEG = 57.295779513082320876798154814105170332L;

static void diff(const double *a, const double *b, long double *out)
{
    for (int k = 0; k < 3; k++)
        out[k] = (long double)a[k] - (long double)b[k];
}

static long double dotl(const long double *u, const long double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

/* The angle between u and v in degrees, by acos of the normalised dot product. */
static long double angle(const long double *u, const long double *v)
{
    long double c = dotl(u, v) / sqrtl(dotl(u, u) * dotl(v, v));
    return acosl(c > 1 ? 1 : (c < -1 ? -1 : c)) * DEG;
}

void excuse_dihedral_range(const double *const x[4], long double *lo, long double *hi)
{
    static const int E[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    *lo = 180;
    *hi = 0;
    for (int e = 0; e < 6; e++) {
        long double d[3], u[3], w[3];
        diff(x[E[e][1]], x[E[e][0]], d);
        diff(x[E[e][2]], x[E[e][0]], u);
        diff(x[E[e][3]], x[E[e][0]], w);
        const long double su = dotl(u, d) / dotl(d, d), sw = dotl(w, d) / dotl(d, d);
        for (int k = 0; k < 3; k++) {
            u[k] -= su * d[k];
            w[k] -= sw * d[k];
        }
        const long double a = angle(u, w);
        *lo = fminl(*lo, a);
        *hi = fmaxl(*hi, a);
    }
}

static int cmp_edge(const void *x, const void *y)
{
    const int64_t *p = x, *q = y;
    if (p[0] != q[0])
        return p[0] < q[0] ? -1 : 1;
    return (p[1] > q[1]) - (p[1] < q[1]);
}

void excuse_build(excuse_features *f, const fm_model *m, long double threshold)
{
    const int64_t nv = m->num_vertices, nf = m->num_faces;
    f->m = m;
    f->threshold = threshold;
    f->corner = malloc((size_t)(nv ? nv : 1) * sizeof *f->corner);
    f->sharp_vertex = calloc((size_t)(nv ? nv : 1), 1);
    for (int64_t v = 0; v < nv; v++)
        f->corner[v] = 360;
    /* (a, b, opposite vertex) per triangle side, sorted by the edge */
    int64_t *uses = malloc((size_t)(nf ? nf : 1) * 3 * 3 * sizeof *uses);
    for (int64_t t = 0; t < nf; t++) {
        CHECK(fm_model_face_size(m, t) == 3);
        const int64_t *c = fm_model_face_vertices(m, t);
        for (int k = 0; k < 3; k++) {
            const int64_t v = c[k], p = c[(k + 1) % 3], q = c[(k + 2) % 3];
            long double u[3], w[3];
            diff(fm_model_vertex(m, p), fm_model_vertex(m, v), u);
            diff(fm_model_vertex(m, q), fm_model_vertex(m, v), w);
            f->corner[v] = fminl(f->corner[v], angle(u, w));
            int64_t *e = &uses[3 * (3 * t + k)];
            e[0] = v < p ? v : p;
            e[1] = v < p ? p : v;
            e[2] = q;
        }
    }
    for (int64_t v = 0; v < nv; v++)
        f->sharp_vertex[v] = f->corner[v] < threshold;
    qsort(uses, (size_t)nf * 3, 3 * sizeof *uses, cmp_edge);
    f->edges = malloc((size_t)(nf ? nf : 1) * 3 * sizeof *f->edges);
    f->ne = 0;
    for (int64_t i = 0, j; i < 3 * nf; i = j) {
        for (j = i; j < 3 * nf && uses[3 * j] == uses[3 * i] && uses[3 * j + 1] == uses[3 * i + 1];)
            j++;
        excuse_edge *e = &f->edges[f->ne++];
        e->a = uses[3 * i];
        e->b = uses[3 * i + 1];
        e->dihedral = 360;
        const double *A = fm_model_vertex(m, e->a), *B = fm_model_vertex(m, e->b);
        long double d[3];
        diff(B, A, d);
        for (int64_t x = i; x < j; x++)
            for (int64_t y = x + 1; y < j; y++) {
                long double u[3], w[3];
                diff(fm_model_vertex(m, uses[3 * x + 2]), A, u);
                diff(fm_model_vertex(m, uses[3 * y + 2]), A, w);
                const long double su = dotl(u, d) / dotl(d, d), sw = dotl(w, d) / dotl(d, d);
                for (int k = 0; k < 3; k++) {
                    u[k] -= su * d[k];
                    w[k] -= sw * d[k];
                }
                e->dihedral = fminl(e->dihedral, angle(u, w));
            }
        if (e->dihedral < threshold)
            f->sharp_vertex[e->a] = f->sharp_vertex[e->b] = 1;
    }
    free(uses);
    long double diag = 0;
    for (int k = 0; k < 3; k++) {
        long double lo = HUGE_VALL, hi = -HUGE_VALL;
        for (int64_t v = 0; v < nv; v++) {
            lo = fminl(lo, fm_model_vertex(m, v)[k]);
            hi = fmaxl(hi, fm_model_vertex(m, v)[k]);
        }
        diag += nv ? (hi - lo) * (hi - lo) : 0;
    }
    f->eps = 1e-9L * sqrtl(diag);
}

void excuse_free(excuse_features *f)
{
    free(f->corner);
    free(f->sharp_vertex);
    free(f->edges);
    memset(f, 0, sizeof *f);
}

const excuse_edge *excuse_find_edge(const excuse_features *f, int64_t a, int64_t b)
{
    const int64_t key[2] = {a < b ? a : b, a < b ? b : a};
    for (int64_t lo = 0, hi = f->ne; lo < hi;) {
        const int64_t mid = (lo + hi) / 2;
        const int c = cmp_edge(&f->edges[mid].a, key);
        if (c == 0)
            return &f->edges[mid];
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return NULL;
}

int excuse_on_segment(const excuse_features *f, const excuse_edge *e, const double *x,
                      long double eps)
{
    long double d[3], w[3];
    diff(fm_model_vertex(f->m, e->b), fm_model_vertex(f->m, e->a), d);
    diff(x, fm_model_vertex(f->m, e->a), w);
    long double s = dotl(w, d) / dotl(d, d);
    s = s < 0 ? 0 : (s > 1 ? 1 : s);
    for (int k = 0; k < 3; k++)
        w[k] -= s * d[k];
    return sqrtl(dotl(w, w)) <= eps;
}

int excuse_point(const excuse_features *f, const double *x)
{
    for (int64_t v = 0; v < f->m->num_vertices; v++)
        if (f->sharp_vertex[v] && memcmp(x, fm_model_vertex(f->m, v), 3 * sizeof *x) == 0)
            return 1;
    for (int64_t i = 0; i < f->ne; i++)
        if (f->edges[i].dihedral < f->threshold && excuse_on_segment(f, &f->edges[i], x, f->eps))
            return 1;
    return 0;
}
