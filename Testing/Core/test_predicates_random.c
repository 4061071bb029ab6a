/*
 * test_predicates_random.c -- random near-degenerate inputs for the exact predicates,
 * each answer compared with the independent GMP references (reference.c and
 * support_pred_reference.c, which never call the core's predicates).
 *
 * Families: points on a common plane or sphere moved by a few ulps, points snapped to a
 * coarse grid (many exact zeros), integer points on a sphere (exactly cospherical),
 * nearly collinear triangles, the same over a wide range of magnitudes, and segment /
 * triangle configurations built to touch vertices and edges. Counts per family and the
 * time taken print at the end; the first failures print their inputs with %a.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common.h"
#include "kernel/predicates.h"
#include "reference.h"
#include "support_pred_reference.h"

static fm_predicates P;
static uint64_t rng = 0x5eed0f00dull;

/* ---- reporting -------------------------------------------------------------------- */

typedef struct {
    const char *name;
    long cases, zeros, mismatches;
    double seconds;
} tally;

static void report_mismatch(tally *t, const char *pred, int got, int want,
                            const double (*pts)[3], int n, const int64_t *ids, int axis)
{
    t->mismatches++;
    ref_failures++;
    if (t->mismatches > 3)
        return;
    fprintf(stderr, "FAIL %s / %s: got %d, reference %d", pred, t->name, got, want);
    if (axis >= 0)
        fprintf(stderr, " (axis %d)", axis);
    fprintf(stderr, "\n");
    for (int i = 0; i < n; i++)
        fprintf(stderr, "    p%d = (%a, %a, %a)\n", i, pts[i][0], pts[i][1], pts[i][2]);
    if (ids)
        fprintf(stderr, "    ids = %lld %lld %lld %lld %lld\n", (long long)ids[0],
                (long long)ids[1], (long long)ids[2], (long long)ids[3], (long long)ids[4]);
}

static void print_tally(const char *pred, const tally *t)
{
    printf("  %-18s %-26s %8ld cases %8ld exact zeros %6ld mismatches %7.2f s\n", pred,
           t->name, t->cases, t->zeros, t->mismatches, t->seconds);
}

/* ---- random numbers and point families ------------------------------------------- */

static double uniform(double lo, double hi)
{
    return lo + (hi - lo) * ref_rand_unit(&rng);
}

static long rand_int(long lo, long hi) /* inclusive */
{
    return lo + (long)(ref_rand_u64(&rng) % (uint64_t)(hi - lo + 1));
}

/* x moved by k ulps (k may be negative). */
static double ulps(double x, int k)
{
    for (; k > 0; k--)
        x = nextafter(x, INFINITY);
    for (; k < 0; k++)
        x = nextafter(x, -INFINITY);
    return x;
}

/* Moves each coordinate by -3..3 ulps with probability 1/2. */
static void jitter(double (*pts)[3], int n)
{
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            if (ref_rand_u64(&rng) & 1)
                pts[i][k] = ulps(pts[i][k], (int)rand_int(-3, 3));
}

/* A scale 2^k: moderate (|k| <= 20) unless wide, then anywhere from tiny to huge. */
static double random_scale(int wide)
{
    int k = wide ? (int)rand_int(-400, 400) : (int)rand_int(-20, 20);
    return ldexp(1.0, k);
}

typedef void (*gen_fn)(double (*pts)[3], int wide);

/* Five points of one plane: affine combinations of three random ones. Half of the time
 * the base points have 21-bit coordinates and the weights are multiples of 1/8, so the
 * combinations are exact (exact zeros); otherwise the combinations are rounded. Then,
 * half of the time, every coordinate is moved by a few ulps. */
static void gen_plane(double (*pts)[3], int wide)
{
    double s = random_scale(wide);
    int exact = (int)rand_int(0, 1);
    double off[3] = {uniform(-4, 4) * s, uniform(-4, 4) * s, uniform(-4, 4) * s};
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            pts[i][k] = exact ? (double)rand_int(-(1 << 20), 1 << 20) * 0x1p-20 * s
                              : off[k] + uniform(-1, 1) * s;
    for (int i = 3; i < 5; i++) {
        double u = exact ? (double)rand_int(-8, 16) / 8 : uniform(-1, 2);
        double v = exact ? (double)rand_int(-8, 16) / 8 : uniform(-1, 2);
        for (int k = 0; k < 3; k++)
            pts[i][k] = pts[0][k] + u * (pts[1][k] - pts[0][k]) + v * (pts[2][k] - pts[0][k]);
    }
    if (rand_int(0, 1))
        jitter(pts, 5);
}

/* Five points of one sphere, rounded, moved by ulps. */
static void gen_sphere(double (*pts)[3], int wide)
{
    double s = random_scale(wide);
    double c[3] = {uniform(-2, 2) * s, uniform(-2, 2) * s, uniform(-2, 2) * s};
    double r = uniform(0.1, 3) * s;
    for (int i = 0; i < 5; i++) {
        double u[3], n2;
        do {
            for (int k = 0; k < 3; k++)
                u[k] = uniform(-1, 1);
            n2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        } while (n2 < 0.01 || n2 > 1);
        double f = r / sqrt(n2);
        for (int k = 0; k < 3; k++)
            pts[i][k] = c[k] + f * u[k];
    }
    jitter(pts, 5);
}

/* Coordinates on the grid {0..3} * h: exact zeros of every kind. h is a power of two,
 * or (one time in four) an inexact decimal, which makes near-zeros instead. */
static void gen_grid(double (*pts)[3], int wide)
{
    double h = random_scale(wide);
    if (rand_int(0, 3) == 0)
        h *= 0.1;
    for (int i = 0; i < 5; i++)
        for (int k = 0; k < 3; k++)
            pts[i][k] = (double)rand_int(0, 3) * h;
}

/* Integer points with |v|^2 = 50 (a sphere with 84 lattice points) around an integer
 * centre, times a power of two: exactly cospherical, so insphere is 0 unless abcd is
 * flat, and the perturbation decides. */
static int sphere50[128][3], nsphere50;

static void init_sphere50(void)
{
    for (int x = -7; x <= 7; x++)
        for (int y = -7; y <= 7; y++)
            for (int z = -7; z <= 7; z++)
                if (x * x + y * y + z * z == 50 && nsphere50 < 128) {
                    sphere50[nsphere50][0] = x;
                    sphere50[nsphere50][1] = y;
                    sphere50[nsphere50][2] = z;
                    nsphere50++;
                }
}

static void gen_lattice_sphere(double (*pts)[3], int wide)
{
    double s = random_scale(wide);
    long c[3] = {rand_int(-50, 50), rand_int(-50, 50), rand_int(-50, 50)};
    int used[5];
    for (int i = 0; i < 5; i++) {
        int fresh;
        do {
            used[i] = (int)rand_int(0, nsphere50 - 1);
            fresh = 1;
            for (int m = 0; m < i; m++)
                fresh &= used[m] != used[i];
        } while (!fresh);
        for (int k = 0; k < 3; k++)
            pts[i][k] = (double)(sphere50[used[i]][k] + c[k]) * s;
    }
}

/* a, b random; c and d near the line ab (rounded affine combinations, moved by ulps);
 * e random. Triangles abc are nearly (or exactly) collinear. */
static void gen_collinear(double (*pts)[3], int wide)
{
    double s = random_scale(wide);
    for (int i = 0; i < 2; i++)
        for (int k = 0; k < 3; k++)
            pts[i][k] = uniform(-1, 1) * s;
    /* sometimes an axis-parallel line, so that projections are exactly degenerate */
    if (rand_int(0, 3) == 0)
        for (int k = 0; k < 3; k++)
            if (rand_int(0, 1))
                pts[1][k] = pts[0][k];
    for (int i = 2; i < 4; i++) {
        double t = rand_int(0, 1) ? uniform(-1, 2) : (double)rand_int(-4, 8) / 4;
        for (int k = 0; k < 3; k++)
            pts[i][k] = pts[0][k] + t * (pts[1][k] - pts[0][k]);
    }
    for (int k = 0; k < 3; k++)
        pts[4][k] = uniform(-1, 1) * s;
    jitter(pts + 2, 2);
}

/* Every coordinate with its own magnitude 2^k, k in [-560, 500]: products of
 * coordinates then span the whole double range and beyond. Zeros are mixed in so that
 * some products vanish exactly. */
static void gen_mixed(double (*pts)[3], int wide)
{
    (void)wide;
    for (int i = 0; i < 5; i++)
        for (int k = 0; k < 3; k++)
            pts[i][k] = rand_int(0, 5) == 0 ? 0.0
                                            : ldexp(uniform(-1, 1), (int)rand_int(-560, 500));
}

typedef struct {
    const char *name;
    gen_fn gen;
    int wide;
} family;

static const family FAMILIES[] = {
    {"plane+ulps", gen_plane, 0},
    {"sphere+ulps", gen_sphere, 0},
    {"grid {0..3}", gen_grid, 0},
    {"lattice sphere |v|^2=50", gen_lattice_sphere, 0},
    {"nearly collinear", gen_collinear, 0},
    {"plane+ulps, 2^+-400", gen_plane, 1},
    {"sphere+ulps, 2^+-400", gen_sphere, 1},
    {"grid, 2^+-400", gen_grid, 1},
    {"lattice sphere, 2^+-400", gen_lattice_sphere, 1},
    {"mixed magnitudes", gen_mixed, 1},
};
enum { NFAM = sizeof FAMILIES / sizeof FAMILIES[0] };

/* ---- the predicates against the references --------------------------------------- */

static void random_ids(int64_t ids[5])
{
    for (int i = 0; i < 5; i++) {
        ids[i] = (int64_t)(ref_rand_u64(&rng) >> 4) - ((int64_t)1 << 58);
        if (rand_int(0, 1))
            ids[i] = rand_int(0, 9); /* small ids collide often: make them distinct */
        for (int m = 0; m < i; m++)
            if (ids[m] == ids[i]) {
                ids[i] += 1000 + i;
                m = -1;
            }
    }
}

static void run_orient3d(long per_family)
{
    for (int f = 0; f < NFAM; f++) {
        tally t = {FAMILIES[f].name, 0, 0, 0, 0};
        double t0 = fm_seconds();
        for (long n = 0; n < per_family; n++) {
            double pts[5][3];
            FAMILIES[f].gen(pts, FAMILIES[f].wide);
            int want = ref_orient3d(pts[0], pts[1], pts[2], pts[3]);
            int got = fm_orient3d(&P, pts[0], pts[1], pts[2], pts[3]);
            t.cases++;
            t.zeros += want == 0;
            if (got != want)
                report_mismatch(&t, "orient3d", got, want, (const double(*)[3])pts, 4, NULL, -1);
        }
        t.seconds = fm_seconds() - t0;
        print_tally("orient3d", &t);
    }
}

static void run_orient2d(long per_family)
{
    for (int f = 0; f < NFAM; f++) {
        tally t = {FAMILIES[f].name, 0, 0, 0, 0};
        tally td = {FAMILIES[f].name, 0, 0, 0, 0};
        double t0 = fm_seconds();
        for (long n = 0; n < per_family; n++) {
            double pts[5][3];
            FAMILIES[f].gen(pts, FAMILIES[f].wide);
            int r[3];
            for (int axis = 0; axis < 3; axis++) {
                r[axis] = ref_orient2d_axis(pts[0], pts[1], pts[2], axis);
                int got = fm_orient2d_axis(&P, pts[0], pts[1], pts[2], axis);
                t.cases++;
                t.zeros += r[axis] == 0;
                if (got != r[axis])
                    report_mismatch(&t, "orient2d_axis", got, r[axis], (const double(*)[3])pts,
                                    3, NULL, axis);
            }
            /* the dominant axis: one whose exact normal component is non-zero, -1 when
             * (and only when) the triangle is exactly degenerate */
            int ax = fm_dominant_axis(&P, pts[0], pts[1], pts[2]);
            int flat = r[0] == 0 && r[1] == 0 && r[2] == 0;
            int ok = flat ? ax == -1 : (ax >= 0 && ax < 3 && r[ax] != 0);
            td.cases++;
            td.zeros += flat;
            if (!ok)
                report_mismatch(&td, "dominant_axis", ax, flat ? -1 : 99,
                                (const double(*)[3])pts, 3, NULL, -1);
        }
        t.seconds = td.seconds = fm_seconds() - t0;
        print_tally("orient2d_axis", &t);
        print_tally("dominant_axis", &td);
    }
}

/* insphere on every case; insphere_perturbed on every case whose insphere is 0 and on a
 * share of the others; the explicitly lifted reference on a smaller share. */
static void run_insphere(long per_family, long *perturbed_checked)
{
    for (int f = 0; f < NFAM; f++) {
        tally t = {FAMILIES[f].name, 0, 0, 0, 0};
        tally tp = {FAMILIES[f].name, 0, 0, 0, 0};
        double t0 = fm_seconds();
        for (long n = 0; n < per_family; n++) {
            double pts[5][3];
            FAMILIES[f].gen(pts, FAMILIES[f].wide);
            const double *a = pts[0], *b = pts[1], *c = pts[2], *d = pts[3], *e = pts[4];
            int want = ref_insphere(a, b, c, d, e);
            int got = fm_insphere(&P, a, b, c, d, e);
            t.cases++;
            t.zeros += want == 0;
            if (got != want)
                report_mismatch(&t, "insphere", got, want, (const double(*)[3])pts, 5, NULL, -1);
            /* perturbed on every case: where insphere is not 0 the perturbation must not
             * change it (the reference's definition), elsewhere ref decides */
            int64_t ids[5];
            random_ids(ids);
            int pw = want != 0 ? want : ref_insphere_perturbed(a, b, c, d, e, ids);
            int pg = fm_insphere_perturbed(&P, a, b, c, d, e, ids);
            tp.cases++;
            tp.zeros += want == 0;
            if (pg != pw)
                report_mismatch(&tp, "insphere_perturbed", pg, pw, (const double(*)[3])pts, 5,
                                ids, -1);
            if (want == 0) {
                int sg = fm_insphere_symbolic(&P, a, b, c, d, e, ids);
                if (sg != pw)
                    report_mismatch(&tp, "insphere_symbolic", sg, pw, (const double(*)[3])pts,
                                    5, ids, -1);
                if (pw == 0 && ref_orient3d(a, b, c, d) != 0)
                    report_mismatch(&tp, "perturbed is 0 for a non-flat tet", pw, 1,
                                    (const double(*)[3])pts, 5, ids, -1);
            }
            if (want == 0 && n % 16 == 0) {
                /* the cofactor-sign reference against explicitly lifted points */
                int sw = sref_insphere_lifted_ids(a, b, c, d, e, ids);
                if (sw != pw)
                    report_mismatch(&tp, "ref vs lifted points", pw, sw, (const double(*)[3])pts,
                                    5, ids, -1);
            }
        }
        t.seconds = tp.seconds = fm_seconds() - t0;
        print_tally("insphere", &t);
        print_tally("insphere_perturbed", &tp);
        *perturbed_checked += tp.cases;
    }
}

/* More insphere_perturbed cases from the families with many exact zeros, where the
 * perturbation actually decides; orderings and ids are fresh random. */
static void run_perturbed_extra(long per_family, long *perturbed_checked)
{
    static const int fams[] = {2, 3, 8};
    for (size_t i = 0; i < sizeof fams / sizeof fams[0]; i++) {
        const family *fam = &FAMILIES[fams[i]];
        tally tp = {fam->name, 0, 0, 0, 0};
        const uint64_t perturbed0 = P.counts.perturbed; /* for the printed statistics only */
        double t0 = fm_seconds();
        for (long n = 0; n < per_family; n++) {
            double pts[5][3];
            fam->gen(pts, fam->wide);
            const double *a = pts[0], *b = pts[1], *c = pts[2], *d = pts[3], *e = pts[4];
            int64_t ids[5];
            random_ids(ids);
            int pw = ref_insphere_perturbed(a, b, c, d, e, ids);
            int pg = fm_insphere_perturbed(&P, a, b, c, d, e, ids);
            tp.cases++;
            if (pg != pw)
                report_mismatch(&tp, "insphere_perturbed (extra)", pg, pw,
                                (const double(*)[3])pts, 5, ids, -1);
        }
        tp.seconds = fm_seconds() - t0;
        tp.zeros = (long)(P.counts.perturbed - perturbed0);
        print_tally("insphere_pert. +", &tp);
        *perturbed_checked += tp.cases;
    }
}

/* ---- segment / triangle ---------------------------------------------------------- */

/* Small integer points (many exact incidences), optionally moved by ulps. */
static void gen_seg_grid(double (*pts)[3], int wide)
{
    double s = random_scale(wide);
    for (int i = 0; i < 5; i++)
        for (int k = 0; k < 3; k++)
            pts[i][k] = (double)rand_int(-2, 2) * s;
    if (rand_int(0, 3) == 0)
        jitter(pts, 5);
}

/* A triangle with integer vertices, and a segment through (or ending at) a point with
 * dyadic barycentric weights (on a vertex, an edge, inside or outside): exact. With
 * probability 1/3, every coordinate is then moved by a few ulps. */
static void gen_seg_built(double (*pts)[3], int wide)
{
    double s = random_scale(wide);
    double *p = pts[0], *q = pts[1], *tri[3] = {pts[2], pts[3], pts[4]};
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            tri[i][k] = (double)rand_int(-8, 8);
    double w[3];
    do {
        w[0] = (double)rand_int(-1, 5) / 4;
        w[1] = (double)rand_int(-1, 5) / 4;
        w[2] = 1 - w[0] - w[1];
    } while (w[2] < -0.25);
    double x[3];
    for (int k = 0; k < 3; k++)
        x[k] = w[0] * tri[0][k] + w[1] * tri[1][k] + w[2] * tri[2][k];
    double r[3];
    for (int k = 0; k < 3; k++)
        r[k] = (double)rand_int(-8, 8);
    int mode = (int)rand_int(0, 3);
    for (int k = 0; k < 3; k++) {
        if (mode == 0) { /* through x */
            p[k] = r[k];
            q[k] = 2 * x[k] - r[k];
        } else if (mode == 1) { /* ending at x */
            p[k] = x[k];
            q[k] = r[k];
        } else if (mode == 2) { /* in the plane: from x towards another plane point */
            p[k] = x[k];
            q[k] = x[k] + (tri[1][k] - tri[0][k]) * (double)rand_int(-2, 2) / 2 +
                   (tri[2][k] - tri[0][k]) * (double)rand_int(-2, 2) / 2;
        } else { /* along the line of an edge */
            int e0 = (int)rand_int(0, 2), e1 = (e0 + 1) % 3;
            double t0 = (double)rand_int(-4, 8) / 4, t1 = (double)rand_int(-4, 8) / 4;
            p[k] = tri[e0][k] + t0 * (tri[e1][k] - tri[e0][k]);
            q[k] = tri[e0][k] + t1 * (tri[e1][k] - tri[e0][k]);
        }
    }
    for (int i = 0; i < 5; i++)
        for (int k = 0; k < 3; k++)
            pts[i][k] *= s;
    if (rand_int(0, 2) == 0)
        jitter(pts, 5);
}

static void run_segment_triangle(long per_family)
{
    const family SEG[] = {
        {"grid {-2..2}", gen_seg_grid, 0},
        {"built incidences", gen_seg_built, 0},
        {"plane+ulps", gen_plane, 0},
        {"built, 2^+-400", gen_seg_built, 1},
    };
    static const char *const class_name[6] = {"disjoint", "cross", "touch_vertex",
                                              "touch_edge", "endpoint_in", "coplanar"};
    for (size_t f = 0; f < sizeof SEG / sizeof SEG[0]; f++) {
        tally t = {SEG[f].name, 0, 0, 0, 0};
        long by_class[6] = {0}, degenerate = 0;
        double t0 = fm_seconds();
        for (long n = 0; n < per_family; n++) {
            double pts[5][3];
            SEG[f].gen(pts, SEG[f].wide);
            const double *p = pts[0], *q = pts[1], *a = pts[2], *b = pts[3], *c = pts[4];
            int want = sref_segment_triangle(p, q, a, b, c);
            if (want < 0) { /* flat triangle or p == q: the contract says nothing */
                degenerate++;
                continue;
            }
            /* a plausibility check of the constructive reference by ref_orient3d */
            int op = ref_orient3d(a, b, c, p), oq = ref_orient3d(a, b, c, q);
            if ((op * oq > 0 && want != FM_ST_DISJOINT) ||
                ((op == 0 && oq == 0) != (want == FM_ST_COPLANAR) && want != FM_ST_DISJOINT) ||
                (want == FM_ST_CROSS && op * oq >= 0) ||
                (want == FM_ST_ENDPOINT_IN && op != 0 && oq != 0))
                report_mismatch(&t, "reference self-check", want, -1, (const double(*)[3])pts, 5,
                                NULL, -1);
            int got = (int)fm_segment_triangle(&P, p, q, a, b, c);
            t.cases++;
            by_class[want]++;
            if (got != want)
                report_mismatch(&t, "segment_triangle", got, want, (const double(*)[3])pts, 5,
                                NULL, -1);
            /* the answer does not depend on the segment's direction */
            int rev = (int)fm_segment_triangle(&P, q, p, b, c, a);
            if (rev != want)
                report_mismatch(&t, "segment_triangle (q,p; b,c,a)", rev, want,
                                (const double(*)[3])pts, 5, NULL, -1);
        }
        t.seconds = fm_seconds() - t0;
        t.zeros = t.cases - by_class[FM_ST_DISJOINT] - by_class[FM_ST_CROSS];
        print_tally("segment_triangle", &t);
        printf("    classes:");
        for (int k = 0; k < 6; k++)
            printf(" %s %ld", class_name[k], by_class[k]);
        printf("; skipped as degenerate (flat triangle or p == q): %ld\n", degenerate);
        CHECK(t.cases > per_family / 2);
    }
}

int main(void)
{
    fm_predicates_init(&P);
    init_sphere50();
    CHECK(nsphere50 == 84);
    double t0 = fm_seconds();
    long perturbed = 0;
    /* 10 families each: >= 10^5 cases for orient3d and insphere, 3 * 10^5 for orient2d */
    run_orient3d(11000);
    run_orient2d(11000);
    run_insphere(11000, &perturbed);
    run_perturbed_extra(25000, &perturbed);
    run_segment_triangle(25000);
    printf("insphere_perturbed compared on %ld cases\n", perturbed);
    printf("exact paths: orient3d %llu/%llu insphere %llu/%llu other %llu/%llu perturbed %llu\n",
           (unsigned long long)P.counts.orient3d_exact, (unsigned long long)P.counts.orient3d_calls,
           (unsigned long long)P.counts.insphere_exact, (unsigned long long)P.counts.insphere_calls,
           (unsigned long long)P.counts.other_exact, (unsigned long long)P.counts.other_calls,
           (unsigned long long)P.counts.perturbed);
    printf("total %.2f s\n", fm_seconds() - t0);
    fm_predicates_clear(&P);
    return ref_report("test_predicates_random");
}
