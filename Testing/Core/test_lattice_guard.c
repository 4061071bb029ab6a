/*
 * test_lattice_guard.c -- the lattice points of fm_lattice_build on small models.
 *
 * Models (built with the public API from labelled grids of cells, so that the region of
 * any point is known from its coordinates): a cube as 12 triangles, a cube of 3x3x3
 * cells, a box with an internal horizon (two regions), a cube with a cavity (region 0
 * around an exterior inner cube), a box with a dangling fault (a square inside it with
 * region 0 on both sides), and an unlabelled cube (parity path).
 * For each, with the cubic, hexagonal (bcc) and adaptive lattices and several spacings:
 *  - no returned point is closer to an input triangle than guard_factor x its local
 *    spacing (brute force over all triangles, with the test's own distance routine);
 *  - none lies in the exterior, and the region reported is the cell label;
 *  - every point is origin + unit * integer vector (origin = bounding-box centre, unit
 *    from the spacing), with the bcc parity rule; bcc points offset from it by at most
 *    FM_LATTICE_JITTER x the spacing per axis, and offset indeed (the largest offset is
 *    over a quarter of that bound);
 *  - cubic and bcc: the result is exactly the independently enumerated lattice points
 *    inside a region and farther than the threshold from every triangle (points within
 *    1e-9 of the threshold, plus for bcc the offset bound sqrt(3) x FM_LATTICE_JITTER x h,
 *    may go either way), and `proposed` is the count in the box;
 *  - the stats add up, and two runs are bit-identical.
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

/* The label of the cell holding p (points on cell boundaries: any neighbouring cell of
 * the same label would do; the guard keeps points away from label changes). */
static int label_at(const test_model *t, const double p[3])
{
    int g[3];
    for (int a = 0; a < 3; a++) {
        const double u = (p[a] - t->origin[a]) / t->size[a];
        if (u < 0 || u > t->n[a])
            return -1;
        g[a] = (int)floor(u);
        if (g[a] == t->n[a])
            g[a]--;
    }
    return cell_label(t, g[0], g[1], g[2]);
}


static double min_dist(const test_model *t, const double *p)
{
    double d = INFINITY;
    for (int64_t i = 0; i < t->ntri; i++)
        d = fmin(d, tri_dist(p, t->tri + 9 * i));
    return d;
}

/* ------------------------------------------------------------------------------------
 * Checks
 * ---------------------------------------------------------------------------------- */
static void bbox(const test_model *t, double lo[3], double hi[3])
{
    for (int a = 0; a < 3; a++) {
        lo[a] = INFINITY;
        hi[a] = -INFINITY;
    }
    for (int64_t i = 0; i < 3 * t->ntri; i++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], t->tri[3 * i + a]);
            hi[a] = fmax(hi[a], t->tri[3 * i + a]);
        }
}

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

/* Points whose lattice-line ray was inconclusive (through an edge of the triangulated box
 * faces): summed to show that the re-cast path ran and was checked too. */
static int64_t total_recast = 0;

typedef struct key3 {
    int64_t i[3];
} key3;

static int cmp_key3(const void *x, const void *y)
{
    const key3 *a = x, *b = y;
    for (int k = 2; k >= 0; k--)
        if (a->i[k] != b->i[k])
            return a->i[k] < b->i[k] ? -1 : 1;
    return 0;
}

static void check_model(const char *name, const test_model *t, fm_lattice kind, double spacing,
                        double relative)
{
    fm_lattice_params par;
    fm_lattice_params_from_options(NULL, &par);
    par.kind = kind;
    par.spacing = spacing;
    par.relative_spacing = relative;
    fm_lattice_points pts, again;
    fm_lattice_stats st, st2;
    if (!run(t, &par, &pts, &st))
        return;
    if (!run(t, &par, &again, &st2)) {
        fm_lattice_points_free(&pts);
        return;
    }
    const long failures_before = ref_failures;
    /* determinism */
    CHECK(pts.count == again.count);
    if (pts.count == again.count) {
        CHECK(memcmp(pts.xyz, again.xyz, (size_t)pts.count * 3 * sizeof(double)) == 0);
        CHECK(memcmp(pts.spacing, again.spacing, (size_t)pts.count * sizeof(double)) == 0);
        CHECK(memcmp(pts.region, again.region, (size_t)pts.count * sizeof(int32_t)) == 0);
    }
    /* the spacing and lattice, derived here from the documented definitions */
    double lo[3], hi[3], origin[3], d2 = 0;
    bbox(t, lo, hi);
    for (int a = 0; a < 3; a++) {
        origin[a] = 0.5 * (lo[a] + hi[a]);
        d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
    }
    /* the spacing rule of lattice.h; automatic: the median of the triangles' mean edge
     * lengths (from the test's own triangles), at least the floor */
    const double floor_auto = FM_LATTICE_FLOOR_RELATIVE * sqrt(d2);
    double h = spacing > 0 ? spacing : relative * sqrt(d2);
    double *len = malloc((size_t)t->ntri * sizeof *len);
    for (int64_t i = 0; i < t->ntri; i++) {
        const double *t9 = t->tri + 9 * i;
        len[i] = 0;
        for (int k = 0; k < 3; k++) {
            const double *a = t9 + 3 * k, *b = t9 + 3 * ((k + 1) % 3);
            len[i] += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                           (a[2] - b[2]) * (a[2] - b[2])) / 3;
        }
    }
    /* the median by selection: the element with count(<) <= n/2 < count(<=) */
    double median = 0;
    for (int64_t i = 0; i < t->ntri; i++) {
        int64_t less = 0, leq = 0;
        for (int64_t j = 0; j < t->ntri; j++) {
            less += len[j] < len[i];
            leq += len[j] <= len[i];
        }
        if (less <= t->ntri / 2 && t->ntri / 2 < leq)
            median = len[i];
    }
    free(len);
    CHECK(fabs(st.median_edge - median) <= 1e-12 * median);
    if (spacing <= 0 && relative <= 0) {
        /* adaptive: the largest median / 2^k (k >= 0) still at least the floor */
        h = fmax(floor_auto, median);
        while (kind == FM_LATTICE_ADAPTIVE && h / 2 >= floor_auto)
            h /= 2;
    }
    /* automatic coarse limit: at least the median edge */
    const double coarse = fmax(fmax(h, FM_LATTICE_COARSE_RELATIVE * sqrt(d2)), median);
    if (kind == FM_LATTICE_ADAPTIVE)
        CHECK(fabs(st.coarse - coarse) <= 1e-12 * coarse);
    /* the bcc cube edge is 2^(1/3) h: one point per h^3, as the cubic lattice */
    const double unit = kind == FM_LATTICE_CUBIC ? h : cbrt(2.0) * h / 2;
    const double factor = FM_LATTICE_GUARD_FACTOR;
    const int hex = kind == FM_LATTICE_HEXAGONAL;
    CHECK(fabs(st.spacing - h) <= 1e-12 * h);
    CHECK(fabs(st.threshold - factor * h) <= 1e-12 * h);
    CHECK(st.proposed == st.rejected_guard + st.rejected_exterior + st.rejected_unresolved +
                             st.inserted);
    CHECK(st.inserted == pts.count);
    CHECK(st.rejected_unresolved == 0);
    total_recast += st.recast;
    /* adaptive cells near 12 big triangles are coarse; an automatic spacing of the order
     * of the model (12 triangles) leaves no room for a point */
    if (kind != FM_LATTICE_ADAPTIVE && h <= 0.2 * sqrt(d2))
        CHECK(pts.count > 0);
    key3 *keys = malloc((size_t)(pts.count + 1) * sizeof *keys);
    double closest = INFINITY, offset = 0;
    for (int64_t i = 0; i < pts.count; i++) {
        const double *p = pts.xyz + 3 * i;
        const double s = pts.spacing[i];
        /* local spacing: h for uniform lattices, h * 2^k <= coarse for adaptive */
        if (kind == FM_LATTICE_ADAPTIVE) {
            const double r = log2(s / h);
            CHECK(fabs(r - round(r)) < 1e-9 && r > -1e-9 && s <= coarse * (1 + 1e-12));
        } else {
            CHECK(s == h);
        }
        const double d = min_dist(t, p);
        CHECK(d >= factor * s * (1 - 1e-9));
        closest = fmin(closest, d / s);
        const int lab = label_at(t, p);
        CHECK(lab >= 0);
        if (!t->unlabelled)
            CHECK(pts.region[i] == lab);
        int par_bits = 0;
        const double off = lattice_offset(p, origin, unit, s, keys[i].i);
        CHECK(off <= (hex ? FM_LATTICE_JITTER * (1 + 1e-6) : 1e-6 * unit / s));
        offset = fmax(offset, off);
        for (int a = 0; a < 3; a++) {
            CHECK(p[a] >= lo[a] && p[a] <= hi[a]);
            par_bits |= (int)(keys[i].i[a] & 1) << a;
        }
        if (kind == FM_LATTICE_HEXAGONAL)
            CHECK(par_bits == 0 || par_bits == 7);
    }
    if (hex && pts.count >= 20)
        CHECK(offset > 0.25 * FM_LATTICE_JITTER);
    /* output order: lexicographic (K, J, I), so no duplicates */
    for (int64_t i = 1; i < pts.count; i++)
        CHECK(cmp_key3(&keys[i - 1], &keys[i]) < 0);
    if (kind != FM_LATTICE_ADAPTIVE) {
        /* independent enumeration of the expected set */
        int64_t n[3], in_box = 0, expected = 0, missing = 0, extra = 0;
        for (int a = 0; a < 3; a++)
            n[a] = (int64_t)ceil(0.5 * (hi[a] - lo[a]) / unit) + 2;
        for (int64_t k = -n[2]; k <= n[2]; k++)
            for (int64_t j = -n[1]; j <= n[1]; j++)
                for (int64_t i = -n[0]; i <= n[0]; i++) {
                    if (kind == FM_LATTICE_HEXAGONAL && !(((i & 1) == (j & 1)) && ((j & 1) == (k & 1))))
                        continue;
                    const int64_t g[3] = {i, j, k};
                    double p[3];
                    int inside = 1;
                    for (int a = 0; a < 3; a++) {
                        p[a] = origin[a] + unit * (double)g[a];
                        inside &= p[a] >= lo[a] && p[a] <= hi[a];
                    }
                    if (!inside)
                        continue;
                    in_box++;
                    const double d = min_dist(t, p);
                    const double thr = factor * h;
                    const double moved = hex ? sqrt(3.0) * FM_LATTICE_JITTER * h : 0;
                    const int lab = label_at(t, p);
                    key3 kk = {{i, j, k}};
                    const int found =
                        bsearch(&kk, keys, (size_t)pts.count, sizeof *keys, cmp_key3) != NULL;
                    if (lab >= 0 && d > thr * (1 + 1e-9) + moved) {
                        expected++;
                        missing += !found;
                    } else if (lab < 0 || d < thr * (1 - 1e-9) - moved) {
                        extra += found;
                    }
                }
        CHECK(in_box == st.proposed);
        CHECK(missing == 0);
        CHECK(extra == 0);
        if (missing || extra || in_box != st.proposed)
            fprintf(stderr, "  %s: box %lld proposed %lld expected %lld missing %lld extra %lld\n",
                    name, (long long)in_box, (long long)st.proposed, (long long)expected,
                    (long long)missing, (long long)extra);
    }
    printf("%-22s %-9s h=%-8.4g proposed %6lld guard %6lld exterior %6lld inserted %6lld "
           "closest %.3f h %s\n",
           name, kind == FM_LATTICE_CUBIC ? "cubic" : (kind == FM_LATTICE_HEXAGONAL ? "bcc" : "adaptive"),
           h, (long long)st.proposed, (long long)st.rejected_guard,
           (long long)st.rejected_exterior, (long long)st.inserted, closest,
           ref_failures == failures_before ? "ok" : "FAILED");
    free(keys);
    fm_lattice_points_free(&pts);
    fm_lattice_points_free(&again);
}

static void check_all_kinds(const char *name, const test_model *t)
{
    fm_error err;
    CHECK(fm_model_validate(t->m, &err) == FM_OK);
    const fm_lattice kinds[3] = {FM_LATTICE_CUBIC, FM_LATTICE_HEXAGONAL, FM_LATTICE_ADAPTIVE};
    for (int k = 0; k < 3; k++) {
        check_model(name, t, kinds[k], 0.1, 0);
        check_model(name, t, kinds[k], 0.0713, 0);
        check_model(name, t, kinds[k], 0, 0.05);
        check_model(name, t, kinds[k], 0, 0); /* automatic */
    }
}

static int stop_at_once(void *user, fm_stage stage, double fraction)
{
    (void)fraction;
    CHECK(stage == FM_STAGE_LATTICE);
    ++*(int *)user;
    return 1;
}

/* The entry point the pipeline uses, errors, abort, and kind none. */
static void check_api(const test_model *t)
{
    fm_predicates pred;
    fm_predicates_init(&pred);
    fm_model_triangles tris = {0};
    fm_error err;
    CHECK(fm_model_triangulate(t->m, &pred, &tris, &err) == FM_OK);
    fm_options o;
    fm_options_default(&o);
    o.lattice = FM_LATTICE_HEXAGONAL;
    o.spacing = 0.1;
    double *xyz = NULL;
    int64_t count = -1;
    fm_lattice_stats st;
    CHECK(fm_lattice_generate(t->m, &tris, &o, &pred, &xyz, &count, &st, NULL, &err) ==
          FM_OK);
    fm_lattice_params par;
    fm_lattice_params_from_options(&o, &par);
    fm_lattice_points pts;
    CHECK(fm_lattice_build(t->m, &tris, &par, &pred, &pts, NULL, &err) == FM_OK);
    CHECK(count == pts.count && count > 0 && st.inserted == count);
    if (count == pts.count && count > 0)
        CHECK(memcmp(xyz, pts.xyz, (size_t)count * 3 * sizeof(double)) == 0);
    free(xyz);
    fm_lattice_points_free(&pts);
    /* no lattice: no points */
    o.lattice = FM_LATTICE_NONE;
    CHECK(fm_lattice_generate(t->m, &tris, &o, &pred, &xyz, &count, &st, NULL, &err) ==
          FM_OK);
    CHECK(count == 0 && xyz == NULL);
    /* a spacing far too small for the model is refused, naming the spacing */
    o.lattice = FM_LATTICE_CUBIC;
    o.spacing = 1e-9;
    CHECK(fm_lattice_generate(t->m, &tris, &o, &pred, &xyz, &count, &st, NULL, &err) ==
          FM_ERR_ARGUMENT);
    CHECK(xyz == NULL && strstr(err.message, "spacing") != NULL);
    o.spacing = 1e-4; /* 10^12 candidates */
    CHECK(fm_lattice_generate(t->m, &tris, &o, &pred, &xyz, &count, &st, NULL, &err) ==
          FM_ERR_ARGUMENT);
    CHECK(xyz == NULL);
    o.lattice = FM_LATTICE_ADAPTIVE;
    o.spacing = 1e-6;
    CHECK(fm_lattice_generate(t->m, &tris, &o, &pred, &xyz, &count, &st, NULL, &err) ==
          FM_ERR_ARGUMENT);
    CHECK(strstr(err.message, "spacing") != NULL);
    CHECK(xyz == NULL);
    /* the progress callback stops it */
    int calls = 0;
    o.spacing = 0.1;
    o.progress = stop_at_once;
    o.progress_user = &calls;
    CHECK(fm_lattice_generate(t->m, &tris, &o, &pred, &xyz, &count, &st, NULL, &err) ==
          FM_ERR_ABORTED);
    CHECK(calls == 1 && xyz == NULL && count == 0);
    fm_model_triangles_free(&tris);
    fm_predicates_clear(&pred);
}

int main(void)
{
    const double origin[3] = {0, 0, 0};
    {
        const int n[3] = {1, 1, 1}, lab[1] = {0};
        const double size[3] = {1, 1, 1};
        test_model t;
        build_grid_model(&t, n, origin, size, lab, 0);
        check_all_kinds("cube (12 triangles)", &t);
        check_api(&t);
        free_test_model(&t);
        build_grid_model(&t, n, origin, size, lab, 1);
        check_all_kinds("unlabelled cube", &t);
        free_test_model(&t);
    }
    {
        const int n[3] = {3, 3, 3};
        int lab[27] = {0};
        const double size[3] = {1.0 / 3, 1.0 / 3, 1.0 / 3};
        test_model t;
        build_grid_model(&t, n, origin, size, lab, 0);
        check_all_kinds("cube (3x3x3 cells)", &t);
        free_test_model(&t);
        lab[13] = -1; /* the centre cell: a cavity */
        build_grid_model(&t, n, origin, size, lab, 0);
        check_all_kinds("cube with cavity", &t);
        free_test_model(&t);
    }
    {
        const int n[3] = {2, 3, 4};
        int lab[24];
        for (int i = 0; i < 24; i++)
            lab[i] = i / 6 >= 2; /* k = i / (2*3): lower half region 0, upper region 1 */
        const double size[3] = {0.6, 0.4, 0.3};
        test_model t;
        build_grid_model(&t, n, origin, size, lab, 0);
        check_all_kinds("box with horizon", &t);
        free_test_model(&t);
    }
    {
        const int n[3] = {2, 2, 2};
        int lab[8] = {0};
        const double size[3] = {0.5, 0.5, 0.5};
        test_model t;
        build_grid_model(&t, n, origin, size, lab, 0);
        add_fault(&t, 0.4, 0.2, 0.8, 0.15, 0.7, 3, 0);
        check_all_kinds("box with dangling fault", &t);
        free_test_model(&t);
    }
    printf("points re-cast after an inconclusive lattice-line ray: %lld\n",
           (long long)total_recast);
    CHECK(total_recast > 0);
    return ref_report("test_lattice_guard");
}
