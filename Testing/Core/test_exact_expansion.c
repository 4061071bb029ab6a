/*
 * test_exact_expansion.c -- the exact path of the predicates (fm_orient3d_exact,
 * fm_insphere_exact, fm_orient2d_axis_exact) called directly, on inputs that are
 * degenerate by construction or a few ulps away from degenerate, each answer compared
 * with the independent mpq references of reference.c.
 *
 * orient3d and orient2d_axis have two exact stages: floating-point expansions inside a
 * magnitude guard on the coordinate differences, GMP outside it; insphere has GMP only.
 * The inputs therefore sweep the whole double range, and a quarter of them are scaled so
 * that the largest difference, or the smallest non-zero difference component (value or
 * round-off tail), sits within a few binades of a guard bound (GUARD_* below mirror
 * exact.c; if those change, these cases only move off the edge, they do not become
 * wrong). For insphere the same bounds (those an expansion stage of degree 5 would need)
 * give GMP inputs of extreme magnitude.
 *
 * Configurations (integers, then scaled by 2^s, which is exact away from overflow and
 * below-subnormal underflow, and keeps degeneracy):
 *   cospherical: signed permutations of one integer triple (p, q, r) around a centre;
 *   coplanar:    points with z = c - n1 x - n2 y for small integers n1, n2;
 *   collinear:   projected points with v = c + n1 u (the dropped coordinate free).
 * Coordinates mix "big" integers (53 significant bits shifted left by up to 9 bits) with
 * small ones, so that many differences are not representable and have round-off tails.
 * A coordinate that cannot be represented is rounded: the case is then simply not
 * degenerate, and still compared.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "kernel/predicates.h"
#include "reference.h"

/* exact.c's guard: non-zero difference components in [2^-lo, 2^hi] use expansions
 * (orient2d, orient3d); the insphere pair is the guard of a degree-5 expansion stage. */
#define GUARD_O2D_LO 480
#define GUARD_O2D_HI 480
#define GUARD_O3D_LO 300
#define GUARD_O3D_HI 300
#define GUARD_ISP_LO 160
#define GUARD_ISP_HI 190

enum { CASES = 120000 };

static fm_predicates P;
static uint64_t rng = 0xe4a17c0ffee5ull;

static int64_t rand_range(int64_t lo, int64_t hi)
{
    return lo + (int64_t)(ref_rand_u64(&rng) % (uint64_t)(hi - lo + 1));
}

/* A random integer coordinate, exactly representable: small (|v| < 2^20), medium
 * (< 2^40) or big (53 significant bits shifted left by 0..9). */
static double rand_coord(void)
{
    switch (ref_rand_u64(&rng) % 4) {
    case 0:
        return (double)rand_range(-(1 << 20), 1 << 20);
    case 1:
        return (double)rand_range(-5, 5);
    case 2:
        return (double)rand_range(-(1LL << 40), 1LL << 40);
    default: {
        const double m = (double)rand_range(-(1LL << 53) + 1, (1LL << 53) - 1);
        return ldexp(m, (int)rand_range(0, 9));
    }
    }
}

/* Round-off tail of a - b (Knuth's two-sum; used only to place the scale). */
static double diff_tail(double a, double b)
{
    const double x = a - b, bv = a - x, av = x + bv;
    return (a - av) + (bv - b);
}

/* The scale exponent for a case whose relevant coordinate differences have largest
 * magnitude 2^emax (binade) and smallest non-zero component 2^emin, and whose largest
 * coordinate is 2^cmax: plain, uniform over the double range, or at a guard bound.
 * Clamped so that scaling neither overflows nor drops below 2^-1074 (coordinates are
 * integers). */
static int pick_scale(int emax, int emin, int cmax, int guard_lo, int guard_hi, int *mode)
{
    int s;
    *mode = (int)(ref_rand_u64(&rng) % 8);
    switch (*mode) {
    case 0:
    case 1:
        s = 0;
        break;
    case 2:
    case 3:
    case 4:
    case 5:
        s = (int)rand_range(-1074, 1023);
        break;
    case 6:
        s = guard_hi - emax + (int)rand_range(-3, 3);
        break;
    default:
        s = -guard_lo - emin + (int)rand_range(-3, 3);
        break;
    }
    if (s < -1074)
        s = -1074;
    if (s > 1022 - cmax)
        s = 1022 - cmax;
    return s;
}

/* Statistics of the differences q[i] - q[0] (i = 1..n-1) over the coordinates listed. */
static void diff_range(double (*q)[3], int n, const int *coords, int nc, int *emax, int *emin,
                       int *cmax)
{
    double big = 0.0, small = INFINITY, cbig = 1.0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < nc; k++) {
            const int c = coords[k];
            cbig = fmax(cbig, fabs(q[i][c]));
            if (i == 0)
                continue;
            const double x = q[i][c] - q[0][c], t = diff_tail(q[i][c], q[0][c]);
            big = fmax(big, fabs(x));
            if (x != 0.0)
                small = fmin(small, fabs(x));
            if (t != 0.0)
                small = fmin(small, fabs(t));
        }
    *emax = big > 0.0 ? ilogb(big) : 0;
    *emin = isfinite(small) ? ilogb(small) : 0;
    *cmax = ilogb(cbig);
}

static void scale_points(double (*q)[3], int n, int s)
{
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            q[i][k] = ldexp(q[i][k], s);
}

/* Moves one coordinate of one point by 1..3 ulps, in a quarter of the cases. */
static void maybe_perturb(double (*q)[3], int n)
{
    if (ref_rand_u64(&rng) % 4 != 0)
        return;
    double *x = &q[ref_rand_u64(&rng) % (uint64_t)n][ref_rand_u64(&rng) % 3];
    const int steps = (int)rand_range(1, 3);
    const double to = (ref_rand_u64(&rng) & 1) ? INFINITY : -INFINITY;
    for (int k = 0; k < steps; k++)
        *x = nextafter(*x, to);
}

typedef struct {
    const char *name;
    long cases, zeros, positive, negative, mismatches, at_guard;
} tally;

static void record(tally *t, int got, int want, double (*q)[3], int n, int mode, int extra)
{
    t->cases++;
    t->zeros += (want == 0);
    t->positive += (want > 0);
    t->negative += (want < 0);
    t->at_guard += (mode >= 6);
    if (got == want)
        return;
    t->mismatches++;
    ref_failures++;
    if (t->mismatches > 5)
        return;
    fprintf(stderr, "FAIL %s: got %d, reference %d (axis %d):", t->name, got, want, extra);
    for (int i = 0; i < n; i++)
        fprintf(stderr, " (%a, %a, %a)", q[i][0], q[i][1], q[i][2]);
    fprintf(stderr, "\n");
}

/* ---- insphere: cospherical points ---------------------------------------------------- */

static void test_insphere(tally *t)
{
    static const int all[3] = {0, 1, 2};
    for (long it = 0; it < CASES; it++) {
        const double pqr[3] = {rand_coord(), rand_coord(), rand_coord()};
        double centre[3] = {0, 0, 0};
        if (ref_rand_u64(&rng) & 1)
            for (int k = 0; k < 3; k++)
                centre[k] = (double)rand_range(-1000, 1000);
        double q[5][3];
        for (int i = 0; i < 5; i++) {
            /* one of the 48 signed permutations of (p, q, r) */
            static const int perm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                           {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
            const int pm = (int)(ref_rand_u64(&rng) % 6);
            const unsigned sg = (unsigned)(ref_rand_u64(&rng) % 8);
            for (int k = 0; k < 3; k++)
                q[i][k] = centre[k] + ((sg >> k) & 1 ? -1.0 : 1.0) * pqr[perm[pm][k]];
        }
        int emax, emin, cmax, mode;
        diff_range(q, 5, all, 3, &emax, &emin, &cmax);
        scale_points(q, 5, pick_scale(emax, emin, cmax, GUARD_ISP_LO, GUARD_ISP_HI, &mode));
        maybe_perturb(q, 5);
        const int got = fm_insphere_exact(&P, q[0], q[1], q[2], q[3], q[4]);
        const int want = ref_insphere(q[0], q[1], q[2], q[3], q[4]);
        record(t, got, want, q, 5, mode, -1);
    }
}

/* ---- orient3d: coplanar points ------------------------------------------------------- */

/* Point on the plane z = c - n1 x - n2 y; z rounded when not representable. */
static void plane_point(double *pt, const int64_t n[2], double c)
{
    pt[0] = rand_coord();
    pt[1] = rand_coord();
    /* |n| <= 3 and |x| < 2^63, so the products and the sum fit in long double's
     * 64-bit mantissa only approximately; exactness is not required (see above). */
    const long double z = (long double)c - (long double)n[0] * pt[0] - (long double)n[1] * pt[1];
    pt[2] = (double)z;
}

static void test_orient3d(tally *t)
{
    static const int all[3] = {0, 1, 2};
    for (long it = 0; it < CASES; it++) {
        const int64_t n[2] = {rand_range(-3, 3), rand_range(-3, 3)};
        const double c = (double)rand_range(-1000, 1000);
        double q[4][3];
        for (int i = 0; i < 4; i++)
            plane_point(q[i], n, c);
        if (ref_rand_u64(&rng) % 8 == 0) /* a repeated point or a collinear triple */
            for (int k = 0; k < 3; k++)
                q[3][k] = q[ref_rand_u64(&rng) % 3][k];
        const int perm = (int)(ref_rand_u64(&rng) % 3); /* the plane's normal axis */
        for (int i = 0; i < 4; i++) {
            const double x = q[i][0], y = q[i][1], z = q[i][2];
            const double r[3][3] = {{x, y, z}, {z, x, y}, {y, z, x}};
            for (int k = 0; k < 3; k++)
                q[i][k] = r[perm][k];
        }
        int emax, emin, cmax, mode;
        diff_range(q, 4, all, 3, &emax, &emin, &cmax);
        scale_points(q, 4, pick_scale(emax, emin, cmax, GUARD_O3D_LO, GUARD_O3D_HI, &mode));
        maybe_perturb(q, 4);
        const int got = fm_orient3d_exact(&P, q[0], q[1], q[2], q[3]);
        const int want = ref_orient3d(q[0], q[1], q[2], q[3]);
        record(t, got, want, q, 4, mode, -1);
    }
}

/* ---- orient2d_axis: collinear projections ---------------------------------------------- */

static void test_orient2d(tally *t)
{
    for (long it = 0; it < CASES; it++) {
        const int axis = (int)(ref_rand_u64(&rng) % 3);
        const int i = (axis + 1) % 3, j = (axis + 2) % 3;
        const int64_t slope = rand_range(-4, 4);
        const double c = (double)rand_range(-1000, 1000);
        double q[3][3];
        for (int m = 0; m < 3; m++) {
            q[m][axis] = rand_coord();
            q[m][i] = rand_coord();
            q[m][j] = (double)((long double)c + (long double)slope * q[m][i]);
            if (ref_rand_u64(&rng) % 4 == 0) /* a vertical line instead */
                q[m][i] = q[0][i];
        }
        const int coords[2] = {i, j};
        int emax, emin, cmax, mode;
        diff_range(q, 3, coords, 2, &emax, &emin, &cmax);
        for (int m = 0; m < 3; m++) /* the dropped coordinate must not overflow either */
            cmax = q[m][axis] != 0.0 && ilogb(q[m][axis]) > cmax ? ilogb(q[m][axis]) : cmax;
        scale_points(q, 3, pick_scale(emax, emin, cmax, GUARD_O2D_LO, GUARD_O2D_HI, &mode));
        maybe_perturb(q, 3);
        const int got = fm_orient2d_axis_exact(&P, q[0], q[1], q[2], axis);
        const int want = ref_orient2d_axis(q[0], q[1], q[2], axis);
        record(t, got, want, q, 3, mode, axis);
    }
}

int main(void)
{
    fm_predicates_init(&P);
    tally t[3] = {{.name = "insphere (cospherical)"},
                  {.name = "orient3d (coplanar)"},
                  {.name = "orient2d_axis (collinear)"}};
    test_insphere(&t[0]);
    test_orient3d(&t[1]);
    test_orient2d(&t[2]);
    for (int k = 0; k < 3; k++) {
        printf("%-26s cases %6ld  zero %6ld  +%6ld  -%6ld  near a guard bound %6ld  "
               "mismatches %ld\n",
               t[k].name, t[k].cases, t[k].zeros, t[k].positive, t[k].negative,
               t[k].at_guard, t[k].mismatches);
        /* The generators must produce both exact zeros and both signs in quantity, or
         * the comparison above proves little. */
        CHECK(t[k].zeros >= t[k].cases / 10);
        CHECK(t[k].positive >= t[k].cases / 20 && t[k].negative >= t[k].cases / 20);
        CHECK(t[k].at_guard >= t[k].cases / 8);
    }
    /* The counters say "the filter could not decide": one per direct call here. */
    CHECK(P.counts.insphere_exact == CASES);
    CHECK(P.counts.orient3d_exact == CASES);
    CHECK(P.counts.other_exact == CASES);
    fm_predicates_clear(&P);
    return ref_report("test_exact_expansion");
}
