/*
 * support_grid_model.c -- see support_grid_model.h.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/model.h"
#include "reference.h"
#include "support_grid_model.h"


int32_t fragment_of(test_model *t, int32_t rp, int32_t rn)
{
    for (int i = 0; i < t->npairs; i++)
        if (t->pairs[i][0] == rp && t->pairs[i][1] == rn)
            return i;
    t->pairs[t->npairs][0] = rp;
    t->pairs[t->npairs][1] = rn;
    return t->npairs++;
}

int cell_label(const test_model *t, int i, int j, int k)
{
    if (i < 0 || j < 0 || k < 0 || i >= t->n[0] || j >= t->n[1] || k >= t->n[2])
        return -1;
    return t->label[i + t->n[0] * (j + t->n[1] * k)];
}

void grid_point(const test_model *t, const int g[3], double p[3])
{
    for (int a = 0; a < 3; a++)
        p[a] = t->origin[a] + t->size[a] * g[a];
}

int64_t vertex_of(test_model *t, const int g[3])
{
    const int64_t id = g[0] + (int64_t)(t->n[0] + 1) * (g[1] + (int64_t)(t->n[1] + 1) * g[2]);
    if (t->vid[id] < 0) {
        double p[3];
        grid_point(t, g, p);
        t->vid[id] = fm_model_num_vertices(t->m);
        CHECK(fm_model_add_vertices(t->m, p, 1) == FM_OK);
    }
    return t->vid[id];
}

void record_triangle(test_model *t, const double *a, const double *b, const double *c)
{
    if (t->ntri == t->captri) {
        t->captri = t->captri ? 2 * t->captri : 256;
        t->tri = realloc(t->tri, (size_t)t->captri * 9 * sizeof(double));
    }
    memcpy(t->tri + 9 * t->ntri, a, 3 * sizeof(double));
    memcpy(t->tri + 9 * t->ntri + 3, b, 3 * sizeof(double));
    memcpy(t->tri + 9 * t->ntri + 6, c, 3 * sizeof(double));
    t->ntri++;
}

void add_tri(test_model *t, const int64_t v[3], int32_t frag, int32_t rp, int32_t rn)
{
    if (t->unlabelled)
        rp = rn = FM_UNLABELLED;
    CHECK(fm_model_add_face(t->m, v, 3, frag, rp, rn) == FM_OK);
    record_triangle(t, fm_model_vertex(t->m, v[0]), fm_model_vertex(t->m, v[1]),
                    fm_model_vertex(t->m, v[2]));
}

/* Every cell face between two labels becomes two triangles, normal along +axis, the
 * upper cell's label on the positive side. */
void build_grid_model(test_model *t, const int n[3], const double origin[3],
                             const double size[3], const int *label, int unlabelled)
{
    memset(t, 0, sizeof *t);
    memcpy(t->n, n, sizeof t->n);
    memcpy(t->origin, origin, sizeof t->origin);
    memcpy(t->size, size, sizeof t->size);
    const int64_t nc = (int64_t)n[0] * n[1] * n[2];
    t->label = malloc((size_t)nc * sizeof *t->label);
    memcpy(t->label, label, (size_t)nc * sizeof *label);
    t->unlabelled = unlabelled;
    CHECK(fm_model_create(&t->m) == FM_OK);
    const int64_t nv = (int64_t)(n[0] + 1) * (n[1] + 1) * (n[2] + 1);
    t->vid = malloc((size_t)nv * sizeof *t->vid);
    for (int64_t i = 0; i < nv; i++)
        t->vid[i] = -1;
    for (int a = 0; a < 3; a++) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        int g[3];
        for (g[a] = 0; g[a] <= n[a]; g[a]++)
            for (g[b] = 0; g[b] < n[b]; g[b]++)
                for (g[c] = 0; g[c] < n[c]; g[c]++) {
                    int lower[3] = {g[0], g[1], g[2]};
                    lower[a]--;
                    const int lo = cell_label(t, lower[0], lower[1], lower[2]);
                    const int up = cell_label(t, g[0], g[1], g[2]);
                    if (lo == up)
                        continue;
                    /* corners (u, v) along b, c: e_b x e_c = e_a, so this order has
                     * normal +e_a */
                    int q[4][3];
                    for (int k = 0; k < 4; k++) {
                        memcpy(q[k], g, sizeof g);
                        q[k][b] += (k == 1 || k == 2);
                        q[k][c] += (k == 2 || k == 3);
                    }
                    int64_t v[4];
                    for (int k = 0; k < 4; k++)
                        v[k] = vertex_of(t, q[k]);
                    const int64_t t0[3] = {v[0], v[1], v[2]}, t1[3] = {v[0], v[2], v[3]};
                    add_tri(t, t0, fragment_of(t, up, lo), up, lo);
                    add_tri(t, t1, fragment_of(t, up, lo), up, lo);
                }
    }
}

/* A square dangling fault at x = fx over [y0, y1] x [z0, z1], region r on both sides,
 * split into 2 m^2 triangles. */
void add_fault(test_model *t, double fx, double y0, double y1, double z0, double z1,
                      int m, int32_t region)
{
    /* its own fragment (after every grid fragment) */
    const int64_t base = fm_model_num_vertices(t->m);
    for (int k = 0; k <= m; k++)
        for (int j = 0; j <= m; j++) {
            const double p[3] = {fx, y0 + (y1 - y0) * j / m, z0 + (z1 - z0) * k / m};
            CHECK(fm_model_add_vertices(t->m, p, 1) == FM_OK);
        }
    for (int k = 0; k < m; k++)
        for (int j = 0; j < m; j++) {
            const int64_t v00 = base + j + (m + 1) * k, v10 = v00 + 1, v01 = v00 + m + 1,
                          v11 = v01 + 1;
            const int64_t a[3] = {v00, v10, v11}, b[3] = {v00, v11, v01};
            add_tri(t, a, t->npairs, region, region);
            add_tri(t, b, t->npairs, region, region);
        }
}

void free_test_model(test_model *t)
{
    fm_model_free(t->m);
    free(t->label);
    free(t->vid);
    free(t->tri);
}

/* ------------------------------------------------------------------------------------
 * The test's own point-triangle distance: the plane distance when the projection falls
 * inside (same-side tests with the normal), else the nearest of the three edges.
 * ---------------------------------------------------------------------------------- */
static double seg_dist2(const double *p, const double *a, const double *b)
{
    double ab[3], ap[3], l2 = 0, t = 0;
    for (int k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k];
        ap[k] = p[k] - a[k];
        l2 += ab[k] * ab[k];
        t += ab[k] * ap[k];
    }
    t = l2 > 0 ? t / l2 : 0;
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
        const double d = ap[k] - t * ab[k];
        d2 += d * d;
    }
    return d2;
}

static void cross(const double *u, const double *v, double *w)
{
    w[0] = u[1] * v[2] - u[2] * v[1];
    w[1] = u[2] * v[0] - u[0] * v[2];
    w[2] = u[0] * v[1] - u[1] * v[0];
}

double tri_dist(const double *p, const double *t9)
{
    const double *v[3] = {t9, t9 + 3, t9 + 6};
    double e1[3], e2[3], n[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = v[1][k] - v[0][k];
        e2[k] = v[2][k] - v[0][k];
    }
    cross(e1, e2, n);
    const double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    int inside = 1;
    for (int i = 0; i < 3; i++) {
        const double *a = v[i], *b = v[(i + 1) % 3];
        double ab[3], ap[3], w[3];
        for (int k = 0; k < 3; k++) {
            ab[k] = b[k] - a[k];
            ap[k] = p[k] - a[k];
        }
        cross(ab, ap, w);
        if (w[0] * n[0] + w[1] * n[1] + w[2] * n[2] < 0)
            inside = 0;
    }
    if (inside)
        return fabs(n[0] * (p[0] - v[0][0]) + n[1] * (p[1] - v[0][1]) + n[2] * (p[2] - v[0][2])) /
               nn;
    double d2 = seg_dist2(p, v[0], v[1]);
    d2 = fmin(d2, seg_dist2(p, v[1], v[2]));
    d2 = fmin(d2, seg_dist2(p, v[2], v[0]));
    return sqrt(d2);
}

double lattice_offset(const double p[3], const double origin[3], double unit, double s,
                      int64_t g[3])
{
    double worst = 0;
    for (int a = 0; a < 3; a++) {
        g[a] = llround((p[a] - origin[a]) / unit);
        worst = fmax(worst, fabs(p[a] - (origin[a] + unit * (double)g[a])) / s);
    }
    return worst;
}
