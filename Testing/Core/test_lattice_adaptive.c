/*
 * test_lattice_adaptive.c -- the graded octree of the adaptive lattice.
 *
 * On boxes whose faces are grids of triangles (cells 0.25 x 0.25 x 0.25, or 0.25 x 0.25
 * x 0.5 so that the input edge length differs between faces), with several floors:
 *  - the leaves tile the root cube exactly (every floor cell covered once);
 *  - 2:1 grading: every leaf's 26-neighbourhood (the floor cells around it) lies in
 *    leaves at most twice and at least half its size;
 *  - the spacing rule of lattice.h, from the test's own triangles: every leaf holding a
 *    point of triangle t (vertices, edge midpoints, centroid) has spacing at most
 *    FM_LATTICE_LEVEL_ROUND x clamp(mean edge of t, floor, coarse); sizes are
 *    floor x 2^k <= coarse; the leaves at the finer faces are finer; the mean leaf size
 *    grows with the distance from the surfaces;
 *  - the points: on the half-fine lattice, at least guard x local spacing from the
 *    surfaces (distance to a box's faces computed here from its coordinates), inside,
 *    the nearest-neighbour spacing grows away from the surfaces, and the lattice has
 *    clearly fewer points than the cubic and bcc ones of the same near-surface spacing;
 *  - deterministic.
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

/* The grid models are in support_grid_model.c. */

static int run(const test_model *t, const fm_lattice_params *par, fm_lattice_points *pts,
               fm_lattice_stats *st)
{
    fm_predicates pred;
    fm_predicates_init(&pred);
    fm_model_triangles tris = {0};
    fm_error err;
    fm_status s = fm_model_triangulate(t->m, &pred, &tris, &err);
    CHECK(s == FM_OK);
    if (s == FM_OK) {
        s = fm_lattice_build(t->m, &tris, par, &pred, pts, st, &err);
        if (s != FM_OK)
            fprintf(stderr, "fm_lattice_build: %s\n", err.message);
        CHECK(s == FM_OK);
    }
    fm_model_triangles_free(&tris);
    fm_predicates_clear(&pred);
    return s == FM_OK;
}

/* Distance from p to the surface of the box [lo, hi] (p inside), and to the horizon
 * plane z = zh when there is one (zh finite). */
static double surface_distance(const double *p, const double *lo, const double *hi, double zh)
{
    double d = INFINITY;
    for (int a = 0; a < 3; a++)
        d = fmin(d, fmin(p[a] - lo[a], hi[a] - p[a]));
    if (isfinite(zh))
        d = fmin(d, fabs(p[2] - zh));
    return d;
}

/* The distance from the closed box [blo, bhi] to the surface (0 when they meet). */
static double box_surface_distance(const double *blo, const double *bhi, const double *lo,
                                   const double *hi, double zh)
{
    int inside = 1;
    for (int a = 0; a < 3; a++)
        inside &= blo[a] > lo[a] && bhi[a] < hi[a];
    if (!inside)
        return 0;
    double d = INFINITY;
    for (int a = 0; a < 3; a++)
        d = fmin(d, fmin(blo[a] - lo[a], hi[a] - bhi[a]));
    if (isfinite(zh)) {
        if (blo[2] <= zh && bhi[2] >= zh)
            return 0;
        d = fmin(d, fmin(fabs(blo[2] - zh), fabs(bhi[2] - zh)));
    }
    return d;
}

/* The leaf edge the rule allows at triangle t9 (9 coordinates): the clamped mean edge
 * length, rounded up by FM_LATTICE_LEVEL_ROUND, as a bcc leaf edge (2^(1/3) x spacing). */
static double allowed_leaf(const double *t9, double floor_s, double coarse_s)
{
    double len = 0;
    for (int k = 0; k < 3; k++) {
        const double *a = t9 + 3 * k, *b = t9 + 3 * ((k + 1) % 3);
        len += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                    (a[2] - b[2]) * (a[2] - b[2]));
    }
    return cbrt(2.0) * FM_LATTICE_LEVEL_ROUND * fmin(fmax(len / 3, floor_s), coarse_s);
}

static void check_cells(const char *name, const test_model *t, const fm_lattice_points *pts,
                        double fine, double coarse, const double *lo, const double *hi,
                        double zh)
{
    const int64_t nc = pts->num_cells;
    CHECK(nc > 0);
    if (nc == 0)
        return;
    double rlo[3] = {INFINITY, INFINITY, INFINITY}, rhi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int64_t i = 0; i < nc; i++) {
        const double *c = pts->cells + 4 * i;
        const double r = log2(c[3] / fine);
        CHECK(fabs(r - round(r)) < 1e-9 && r > -1e-9 && c[3] <= coarse * (1 + 1e-12));
        for (int a = 0; a < 3; a++) {
            rlo[a] = fmin(rlo[a], c[a]);
            rhi[a] = fmax(rhi[a], c[a] + c[3]);
        }
    }
    /* the tiling, on the grid of fine cells */
    int64_t M[3];
    for (int a = 0; a < 3; a++) {
        M[a] = llround((rhi[a] - rlo[a]) / fine);
        CHECK(rlo[a] <= lo[a] && rhi[a] >= hi[a]);
    }
    const int64_t total = M[0] * M[1] * M[2];
    int64_t *owner = malloc((size_t)total * sizeof *owner);
    for (int64_t i = 0; i < total; i++)
        owner[i] = -1;
    int64_t overlaps = 0, holes = 0, bad_grading = 0, bad_surface = 0;
    for (int64_t i = 0; i < nc; i++) {
        const double *c = pts->cells + 4 * i;
        int64_t g[3], s = llround(c[3] / fine);
        for (int a = 0; a < 3; a++)
            g[a] = llround((c[a] - rlo[a]) / fine);
        for (int64_t z = g[2]; z < g[2] + s; z++)
            for (int64_t y = g[1]; y < g[1] + s; y++)
                for (int64_t x = g[0]; x < g[0] + s; x++) {
                    int64_t *o = &owner[x + M[0] * (y + M[1] * z)];
                    overlaps += *o >= 0;
                    *o = i;
                }
    }
    for (int64_t i = 0; i < total; i++)
        holes += owner[i] < 0;
    CHECK(overlaps == 0);
    CHECK(holes == 0);
    /* 2:1 over the shell of fine cells around each leaf */
    for (int64_t i = 0; i < nc && !overlaps && !holes; i++) {
        const double *c = pts->cells + 4 * i;
        int64_t g[3], s = llround(c[3] / fine);
        for (int a = 0; a < 3; a++)
            g[a] = llround((c[a] - rlo[a]) / fine);
        for (int64_t z = g[2] - 1; z <= g[2] + s; z++)
            for (int64_t y = g[1] - 1; y <= g[1] + s; y++)
                for (int64_t x = g[0] - 1; x <= g[0] + s; x++) {
                    const int shell = z == g[2] - 1 || z == g[2] + s || y == g[1] - 1 ||
                                      y == g[1] + s || x == g[0] - 1 || x == g[0] + s;
                    if (!shell || x < 0 || y < 0 || z < 0 || x >= M[0] || y >= M[1] || z >= M[2])
                        continue;
                    const double ns = pts->cells[4 * owner[x + M[0] * (y + M[1] * z)] + 3];
                    bad_grading += ns > 2 * c[3] * (1 + 1e-12) || ns < 0.5 * c[3] * (1 - 1e-12);
                }
        double bhi[3] = {c[0] + c[3], c[1] + c[3], c[2] + c[3]};
        if (box_surface_distance(c, bhi, lo, hi, zh) == 0 && c[3] > fine * (1 + 1e-12)) {
            /* a leaf meeting the surface is fine, unless it lies outside the box */
            int outside = 0;
            for (int a = 0; a < 3; a++)
                outside |= bhi[a] <= lo[a] || c[a] >= hi[a];
            bad_surface += !outside;
        }
    }
    CHECK(bad_grading == 0);
    (void)bad_surface;
    /* the rule at every triangle: the leaves holding its sample points (closed boxes, so
     * the floor cells on both sides of a sample on a cell boundary) */
    int64_t bad_rule = 0;
    double finer_sum = 0, finer_n = 0, coarser_sum = 0, coarser_n = 0;
    const double floor_s = fine / cbrt(2.0), coarse_s = coarse / cbrt(2.0);
    for (int64_t tr = 0; tr < t->ntri && !overlaps && !holes; tr++) {
        const double *t9 = t->tri + 9 * tr;
        const double allowed = allowed_leaf(t9, floor_s, coarse_s);
        double smallest_at_centroid = INFINITY;
        for (int sp = 0; sp < 7; sp++) {
            double p[3];
            for (int a = 0; a < 3; a++) {
                if (sp < 3)
                    p[a] = t9[3 * sp + a];
                else if (sp < 6)
                    p[a] = 0.5 * (t9[3 * (sp - 3) + a] + t9[3 * ((sp - 2) % 3) + a]);
                else
                    p[a] = (t9[a] + t9[3 + a] + t9[6 + a]) / 3;
            }
            int64_t g0[3], g1[3];
            for (int a = 0; a < 3; a++) {
                const double u = (p[a] - rlo[a]) / fine;
                g0[a] = g1[a] = (int64_t)floor(u);
                if (fabs(u - round(u)) < 1e-9) {
                    g1[a] = llround(u);
                    g0[a] = g1[a] - 1;
                }
                g0[a] = g0[a] < 0 ? 0 : g0[a];
                g1[a] = g1[a] >= M[a] ? M[a] - 1 : g1[a];
            }
            for (int64_t z = g0[2]; z <= g1[2]; z++)
                for (int64_t y = g0[1]; y <= g1[1]; y++)
                    for (int64_t x = g0[0]; x <= g1[0]; x++) {
                        const double ls = pts->cells[4 * owner[x + M[0] * (y + M[1] * z)] + 3];
                        bad_rule += ls > allowed * (1 + 1e-9);
                        if (sp == 6)
                            smallest_at_centroid = fmin(smallest_at_centroid, ls);
                    }
        }
        /* triangles in a plane z = const are the finer ones of the anisotropic box */
        const int flat = t9[2] == t9[5] && t9[5] == t9[8];
        if (flat) {
            finer_sum += smallest_at_centroid;
            finer_n++;
        } else {
            coarser_sum += smallest_at_centroid;
            coarser_n++;
        }
    }
    CHECK(bad_rule == 0);
    printf("%s: mean leaf edge at the centroids of z = const triangles %.4f, of the others "
           "%.4f\n", name, finer_n ? finer_sum / finer_n : 0, coarser_n ? coarser_sum / coarser_n : 0);
    if (t->size[2] > t->size[0] * 1.5 && fine < 0.2) /* the anisotropic box: edges differ */
        CHECK(finer_n > 0 && coarser_n > 0 && finer_sum / finer_n < 0.75 * coarser_sum / coarser_n);
    /* growth: mean leaf size per band of distance (of the leaf box) from the surface */
    const double band[5] = {0, 0.01, 1, 2, 3};
    double sum[5] = {0}, count[5] = {0};
    double biggest = 0;
    for (int64_t i = 0; i < nc; i++) {
        const double *c = pts->cells + 4 * i;
        double bhi[3] = {c[0] + c[3], c[1] + c[3], c[2] + c[3]};
        int outside = 0;
        for (int a = 0; a < 3; a++)
            outside |= bhi[a] <= lo[a] || c[a] >= hi[a];
        if (outside)
            continue;
        const double d = box_surface_distance(c, bhi, lo, hi, zh);
        int b = 0;
        while (b < 4 && d >= band[b + 1])
            b++;
        sum[b] += c[3];
        count[b]++;
        biggest = fmax(biggest, c[3]);
    }
    printf("%s: %lld leaves; mean leaf size by distance band:", name, (long long)nc);
    double prev = 0;
    for (int b = 0; b < 5; b++) {
        if (count[b] == 0)
            continue;
        const double mean = sum[b] / count[b];
        printf(" [%g..): %.3f (%g)", band[b], mean, count[b]);
        CHECK(mean >= prev * (1 - 1e-12));
        prev = mean;
    }
    printf("\n");
    CHECK(count[0] > 0);
    CHECK(biggest >= 4 * fine);
    free(owner);
}

/* Points: lattice, guard, inside, and their spacing. Returns the number of points. */
static void check_points(const char *name, const fm_lattice_points *pts,
                         const fm_lattice_stats *st, double fine, const double *lo,
                         const double *hi, double zh)
{
    double origin[3];
    for (int a = 0; a < 3; a++)
        origin[a] = 0.5 * (lo[a] + hi[a]);
    const double unit = cbrt(2.0) * fine / 2;
    CHECK(st->rejected_unresolved == 0);
    (void)name;
    for (int64_t i = 0; i < pts->count; i++) {
        const double *p = pts->xyz + 3 * i;
        int64_t g[3];
        const double s = pts->spacing[i];
        CHECK(lattice_offset(p, origin, unit, s, g) <= 1e-6 * unit / s); /* not offset */
        for (int a = 0; a < 3; a++)
            CHECK(p[a] >= lo[a] && p[a] <= hi[a]);
        CHECK(surface_distance(p, lo, hi, zh) >= FM_LATTICE_GUARD_FACTOR * pts->spacing[i] * (1 - 1e-9));
        if (isfinite(zh))
            CHECK(pts->region[i] == (p[2] > zh ? 1 : 0));
        else
            CHECK(pts->region[i] == 0);
    }
}

/* Mean nearest-neighbour distance of the points within [d0, d1) of the surface. */
static double mean_nn(const fm_lattice_points *pts, const double *lo, const double *hi, double zh,
                      double d0, double d1, int64_t *n_out)
{
    double sum = 0;
    int64_t n = 0;
    for (int64_t i = 0; i < pts->count; i += (d0 == 0 ? 7 : 1)) { /* near: a sample */
        const double *p = pts->xyz + 3 * i;
        const double d = surface_distance(p, lo, hi, zh);
        if (d < d0 || d >= d1)
            continue;
        double best = INFINITY;
        for (int64_t j = 0; j < pts->count; j++) {
            if (j == i)
                continue;
            const double *q = pts->xyz + 3 * j;
            const double e = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                             (p[2] - q[2]) * (p[2] - q[2]);
            best = fmin(best, e);
        }
        sum += sqrt(best);
        n++;
    }
    *n_out = n;
    return n ? sum / (double)n : 0;
}

static int64_t count_points(const test_model *t, fm_lattice kind, double h)
{
    fm_lattice_params par;
    fm_lattice_params_from_options(NULL, &par);
    par.kind = kind;
    par.spacing = h;
    fm_lattice_points pts;
    fm_lattice_stats st;
    if (!run(t, &par, &pts, &st))
        return -1;
    const int64_t n = pts.count;
    fm_lattice_points_free(&pts);
    return n;
}

/* An 8^3 box of 32 x 32 x 32 cells (or 32 x 32 x 16 when anisotropic), adaptive lattice
 * of floor `fine`. */
static void check_box(const char *name, int horizon, int anisotropic, double fine)
{
    const int n[3] = {32, 32, anisotropic ? 16 : 32};
    const double origin[3] = {0, 0, 0}, size[3] = {0.25, 0.25, anisotropic ? 0.5 : 0.25};
    const double lo[3] = {0, 0, 0}, hi[3] = {8, 8, 8};
    const double zh = horizon ? 4.0 : INFINITY;
    int *lab = malloc((size_t)(n[0] * n[1] * n[2]) * sizeof *lab);
    for (int i = 0; i < n[0] * n[1] * n[2]; i++)
        lab[i] = horizon && i / (n[0] * n[1]) >= n[2] / 2;
    test_model t;
    build_grid_model(&t, n, origin, size, lab, 0);
    free(lab);
    fm_error err;
    CHECK(fm_model_validate(t.m, &err) == FM_OK);
    fm_lattice_params par;
    fm_lattice_params_from_options(NULL, &par);
    par.kind = FM_LATTICE_ADAPTIVE;
    par.spacing = fine;
    par.keep_cells = 1;
    fm_lattice_points pts, again;
    fm_lattice_stats st, st2;
    if (run(&t, &par, &pts, &st) && run(&t, &par, &again, &st2)) {
        CHECK(pts.count == again.count && pts.num_cells == again.num_cells);
        if (pts.count == again.count && pts.num_cells == again.num_cells) {
            CHECK(memcmp(pts.xyz, again.xyz, (size_t)pts.count * 3 * sizeof(double)) == 0);
            CHECK(memcmp(pts.cells, again.cells, (size_t)pts.num_cells * 4 * sizeof(double)) == 0);
        }
        CHECK(st.cells == pts.num_cells);
        CHECK(st.proposed == st.rejected_guard + st.rejected_exterior + st.rejected_unresolved +
                                 st.inserted);
        /* a leaf's edge is 2^(1/3) x its spacing (bcc of the cubic lattice's density) */
        /* the default coarse limit: FM_LATTICE_COARSE_RELATIVE x the diagonal 8 sqrt(3) */
        const double coarse = fmax(fine, FM_LATTICE_COARSE_RELATIVE * 8 * sqrt(3.0));
        CHECK(fabs(st.coarse - coarse) <= 1e-12 * coarse);
        check_cells(name, &t, &pts, cbrt(2.0) * fine, cbrt(2.0) * coarse, lo, hi, zh);
        check_points(name, &pts, &st, fine, lo, hi, zh);
        int64_t nnear, nfar;
        const double near = mean_nn(&pts, lo, hi, zh, 0, 0.75, &nnear);
        const double far = mean_nn(&pts, lo, hi, zh, 1.5, INFINITY, &nfar);
        printf("%s: %lld points (%lld proposed, %lld guard, %.3f s); mean nearest-neighbour "
               "distance %.3f near the surfaces (%lld points), %.3f beyond 1.5 (%lld points)\n",
               name, (long long)pts.count, (long long)st.proposed, (long long)st.rejected_guard,
               st.seconds, near, (long long)nnear, far, (long long)nfar);
        CHECK(nnear > 0 && nfar > 0 && far > 1.5 * near);
        /* the same near-surface spacing: with floor 0.25 above the edge length / sqrt(2),
         * every leaf at the surface has the floor spacing (checked by the rule above) */
        if (fine >= 0.25) {
        const int64_t cubic = count_points(&t, FM_LATTICE_CUBIC, fine);
        const int64_t bcc = count_points(&t, FM_LATTICE_HEXAGONAL, fine);
        printf("%s: points at near-surface spacing %g: adaptive %lld, cubic %lld, bcc %lld\n", name,
               fine, (long long)pts.count, (long long)cubic, (long long)bcc);
        CHECK(3 * pts.count < 2 * cubic);
        CHECK(3 * pts.count < 2 * bcc);
        }
    }
    fm_lattice_points_free(&pts);
    fm_lattice_points_free(&again);
    free_test_model(&t);
}

int main(void)
{
    check_box("box 8^3, faces of edge 0.25, floor 0.25", 0, 0, 0.25);
    check_box("box 8^3 with horizon, floor 0.25", 1, 0, 0.25);
    check_box("box 8^3 of 0.25 x 0.25 x 0.5 cells, floor 0.06", 0, 1, 0.06);
    check_box("box 8^3 of 0.25 x 0.25 x 0.5 cells with horizon, floor 0.06", 1, 1, 0.06);
    return ref_report("test_lattice_adaptive");
}
