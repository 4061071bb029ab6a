/*
 * test_lattice_timing.c -- the lattice on large models, with its time printed (never
 * asserted).
 *
 *  - a unit box whose faces are 91 x 91 grids (99 372 triangles), with the cubic lattice
 *    at the default relative spacing and at spacing 0.01 (10^6 candidates), the bcc
 *    lattice at 0.01 and the adaptive one at fine size 1/91 (the input edge length):
 *    every point inside the box, at least the threshold from its faces (distance to a
 *    box computed from coordinates), on the stats' lattice, the stats adding up;
 *  - when ../shared/data is present, elephant, fandisk and layers_fault with each lattice
 *    at the default spacing: a sample of the points checked by brute force against all
 *    triangles, regions in range, stats adding up. (Without the data only that part is
 *    left out, and the output says so.)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "fragmesh.h"
#include "model/lattice.h"
#include "model/model.h"
#include "reference.h"
#include "support_grid_model.h"
#include "support_vtp_reader.h"

/* The grid models and the distance check are in support_grid_model.c. */

static const char *kind_name(fm_lattice k)
{
    return k == FM_LATTICE_CUBIC ? "cubic" : (k == FM_LATTICE_HEXAGONAL ? "bcc" : "adaptive");
}

static int build(const fm_model *m, const fm_lattice_params *par, fm_lattice_points *pts,
                 fm_lattice_stats *st, double *tri_seconds)
{
    fm_predicates pred;
    fm_predicates_init(&pred);
    fm_model_triangles tris = {0};
    fm_error err;
    const double t0 = fm_seconds();
    fm_status s = fm_model_triangulate(m, &pred, &tris, &err);
    *tri_seconds = fm_seconds() - t0;
    CHECK(s == FM_OK);
    if (s == FM_OK) {
        s = fm_lattice_build(m, &tris, par, &pred, pts, st, &err);
        if (s != FM_OK)
            fprintf(stderr, "fm_lattice_build: %s\n", err.message);
        CHECK(s == FM_OK);
    }
    fm_model_triangles_free(&tris);
    fm_predicates_clear(&pred);
    return s == FM_OK;
}

/* The stats add up, and every point lies at origin + unit * integer vector, the bcc
 * (hexagonal) points within their offset bound of it. */
static void check_stats(fm_lattice kind, const fm_lattice_points *pts,
                        const fm_lattice_stats *st)
{
    CHECK(st->proposed == st->rejected_guard + st->rejected_exterior + st->rejected_unresolved +
                              st->inserted);
    CHECK(st->inserted == pts->count);
    CHECK(st->rejected_unresolved == 0);
    for (int64_t i = 0; i < pts->count; i++) {
        int64_t g[3];
        const double s = pts->spacing[i];
        const double bound =
            kind == FM_LATTICE_HEXAGONAL ? FM_LATTICE_JITTER * (1 + 1e-6) : 1e-6 * st->unit / s;
        CHECK(lattice_offset(pts->xyz + 3 * i, st->origin, st->unit, s, g) <= bound);
    }
}

static void print_row(const char *model, int64_t ntri, fm_lattice kind, const fm_lattice_stats *st)
{
    printf("%-14s %7lld tris %-8s h=%-9.4g proposed %8lld guard %8lld exterior %8lld "
           "inserted %8lld recast %6lld  %.3f s\n",
           model, (long long)ntri, kind_name(kind), st->spacing, (long long)st->proposed,
           (long long)st->rejected_guard, (long long)st->rejected_exterior,
           (long long)st->inserted, (long long)st->recast, st->seconds);
}

static void synthetic(void)
{
    const int N = 91;
    const int n[3] = {N, N, N};
    const double origin[3] = {0, 0, 0}, size[3] = {1.0 / N, 1.0 / N, 1.0 / N};
    int *lab = calloc((size_t)N * N * N, sizeof *lab);
    test_model t;
    build_grid_model(&t, n, origin, size, lab, 0);
    free(lab);
    const struct {
        fm_lattice kind;
        double spacing;
    } runs[4] = {{FM_LATTICE_CUBIC, 0}, {FM_LATTICE_CUBIC, 0.01}, {FM_LATTICE_HEXAGONAL, 0.01},
                 {FM_LATTICE_ADAPTIVE, 1.0 / N}};
    for (int r = 0; r < 4; r++) {
        fm_lattice_params par;
        fm_lattice_params_from_options(NULL, &par);
        par.kind = runs[r].kind;
        par.spacing = runs[r].spacing;
        fm_lattice_points pts;
        fm_lattice_stats st;
        double tri_s;
        if (!build(t.m, &par, &pts, &st, &tri_s))
            continue;
        check_stats(par.kind, &pts, &st);
        int64_t bad = 0;
        for (int64_t i = 0; i < pts.count; i++) {
            const double *p = pts.xyz + 3 * i;
            double d = INFINITY;
            for (int a = 0; a < 3; a++) {
                bad += !(p[a] >= 0 && p[a] <= 1);
                d = fmin(d, fmin(p[a], 1 - p[a]));
            }
            bad += d < FM_LATTICE_GUARD_FACTOR * pts.spacing[i] * (1 - 1e-9);
        }
        CHECK(bad == 0);
        CHECK(pts.count > 0);
        print_row("box 91^2 x 6", t.ntri, runs[r].kind, &st);
        fm_lattice_points_free(&pts);
    }
    free_test_model(&t);
}

static void shared_model(const char *file)
{
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_SHARED_DATA, file);
    fm_model *m = NULL;
    if (read_fragment_vtp(path, &m, err, sizeof err) != 0) {
        printf("%s: not read (%s): left out\n", file, err);
        return;
    }
    const int64_t nf = fm_model_num_faces(m);
    int32_t nreg = 0;
    for (int64_t f = 0; f < nf; f++)
        nreg = m->region_positive[f] + 1 > nreg ? m->region_positive[f] + 1 : nreg,
        nreg = m->region_negative[f] + 1 > nreg ? m->region_negative[f] + 1 : nreg;
    fm_predicates pred;
    fm_predicates_init(&pred);
    fm_model_triangles tris = {0};
    fm_error e;
    CHECK(fm_model_triangulate(m, &pred, &tris, &e) == FM_OK);
    fm_predicates_clear(&pred);
    double *tri9 = malloc((size_t)(tris.count ? tris.count : 1) * 9 * sizeof *tri9);
    for (int64_t t = 0; t < tris.count; t++)
        for (int k = 0; k < 3; k++)
            memcpy(tri9 + 9 * t + 3 * k, fm_model_vertex(m, tris.vertices[3 * t + k]),
                   3 * sizeof(double));
    const fm_lattice kinds[3] = {FM_LATTICE_CUBIC, FM_LATTICE_HEXAGONAL, FM_LATTICE_ADAPTIVE};
    for (int k = 0; k < 3; k++) {
        fm_lattice_params par;
        fm_lattice_params_from_options(NULL, &par);
        par.kind = kinds[k];
        fm_lattice_points pts;
        fm_lattice_stats st;
        double tri_s;
        if (!build(m, &par, &pts, &st, &tri_s))
            continue;
        check_stats(par.kind, &pts, &st);
        CHECK(pts.count > 0);
        uint64_t rng = 12345 + (uint64_t)k;
        int64_t bad = 0;
        for (int sample = 0; sample < 300 && pts.count > 0; sample++) {
            const int64_t i = (int64_t)(ref_rand_unit(&rng) * (double)pts.count);
            const double *p = pts.xyz + 3 * i;
            double d = INFINITY;
            for (int64_t t = 0; t < tris.count; t++)
                d = fmin(d, tri_dist(p, tri9 + 9 * t));
            bad += d < FM_LATTICE_GUARD_FACTOR * pts.spacing[i] * (1 - 1e-9);
            bad += pts.region[i] < 0 || pts.region[i] >= nreg;
        }
        CHECK(bad == 0);
        print_row(file, tris.count, kinds[k], &st);
        fm_lattice_points_free(&pts);
    }
    free(tri9);
    fm_model_triangles_free(&tris);
    fm_model_free(m);
}

int main(void)
{
    synthetic();
    shared_model("elephant");
    shared_model("fandisk");
    shared_model("layers_fault");
    return ref_report("test_lattice_timing");
}
