/*
 * test_predicates_degenerate.c -- hand-made degenerate inputs for the exact predicates.
 *
 * The expected answers come from geometry that is known by construction (cospherical
 * cube corners and Pythagorean points, coplanar dyadic points, one-ulp moves whose
 * direction is known, the documented perturbation rule), from small-integer
 * determinants evaluated in int64, and from the independent GMP references
 * (reference.c: cofactor signs; support_pred_reference.c: explicitly lifted points and a
 * constructive segment/triangle classification). Inputs of every failure print with %a.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "kernel/predicates.h"
#include "reference.h"
#include "support_pred_reference.h"

static fm_predicates P;

/* ---- reporting ------------------------------------------------------------------ */

static void print_points(const double *const *pts, int n)
{
    for (int i = 0; i < n; i++)
        fprintf(stderr, "    p%d = (%a, %a, %a)\n", i, pts[i][0], pts[i][1], pts[i][2]);
}

/* Failures are grouped by kind: the text after the last ": " of the message. The first
 * two failures of each kind print in full, with their inputs. */
enum { MAX_KINDS = 64 };
static char kinds[MAX_KINDS][96];
static long kind_fails[MAX_KINDS];
static int nkinds;

static void expect(int got, int want, const char *what, const double *const *pts, int n,
                   const int64_t *ids)
{
    if (got == want)
        return;
    ref_failures++;
    const char *kind = strrchr(what, ':');
    kind = kind ? kind + 2 : what;
    int k = 0;
    while (k < nkinds && strcmp(kinds[k], kind) != 0)
        k++;
    if (k == nkinds && nkinds < MAX_KINDS)
        snprintf(kinds[nkinds++], sizeof kinds[0], "%s", kind);
    if (k < MAX_KINDS && kind_fails[k]++ >= 2)
        return;
    fprintf(stderr, "FAIL %s: got %d, expected %d\n", what, got, want);
    print_points(pts, n);
    if (ids)
        fprintf(stderr, "    ids = %lld %lld %lld %lld %lld\n", (long long)ids[0],
                (long long)ids[1], (long long)ids[2], (long long)ids[3], (long long)ids[4]);
}

static void print_failure_summary(void)
{
    for (int k = 0; k < nkinds; k++)
        fprintf(stderr, "  %6ld failures: %s\n", kind_fails[k], kinds[k]);
}

static int sgn_ll(long long x)
{
    return (x > 0) - (x < 0);
}

/* det[b-a; c-a; d-a] of small integer points, exactly in int64. */
static long long int_orient3d(const long long *a, const long long *b, const long long *c,
                              const long long *d)
{
    long long u[3], v[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = d[k] - a[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

/* ---- permutations of 5 ---------------------------------------------------------- */

static int perms[120][5], perm_parity[120], nperms;

static void make_perms(int *cur, int depth, int used)
{
    if (depth == 5) {
        memcpy(perms[nperms], cur, sizeof perms[0]);
        int inv = 0;
        for (int i = 0; i < 5; i++)
            for (int j = i + 1; j < 5; j++)
                inv += cur[i] > cur[j];
        perm_parity[nperms++] = (inv % 2) ? -1 : 1;
        return;
    }
    for (int v = 0; v < 5; v++)
        if (!(used & (1 << v))) {
            cur[depth] = v;
            make_perms(cur, depth + 1, used | (1 << v));
        }
}

/* ---- checks of one set of five points ------------------------------------------- */

/* Everything that must hold for five points p[0..4] with distinct ids, whatever they are:
 * agreement of both insphere flavours with both references, never 0 for a non-degenerate
 * tet, the swap rule of the brief, and (when all_perms) the full alternation: the
 * perturbed determinant is a function of the lifted point set, so reordering points
 * (with their ids) multiplies the answer by the permutation's sign. */
static void check_five(const double *const p[5], const int64_t ids[5], int all_perms,
                       int known_insphere, const char *what)
{
    char msg[160];
    int ri = ref_insphere(p[0], p[1], p[2], p[3], p[4]);
    int fi = fm_insphere(&P, p[0], p[1], p[2], p[3], p[4]);
    snprintf(msg, sizeof msg, "%s: fm_insphere vs ref_insphere", what);
    expect(fi, ri, msg, p, 5, NULL);
    if (known_insphere != 2) {
        snprintf(msg, sizeof msg, "%s: ref_insphere vs known", what);
        expect(ri, known_insphere, msg, p, 5, NULL);
    }

    int rp = ref_insphere_perturbed(p[0], p[1], p[2], p[3], p[4], ids);
    int sp = sref_insphere_lifted_ids(p[0], p[1], p[2], p[3], p[4], ids);
    int fp = fm_insphere_perturbed(&P, p[0], p[1], p[2], p[3], p[4], ids);
    snprintf(msg, sizeof msg, "%s: ref_insphere_perturbed vs explicitly lifted points", what);
    expect(rp, sp, msg, p, 5, ids);
    snprintf(msg, sizeof msg, "%s: fm_insphere_perturbed vs ref_insphere_perturbed", what);
    expect(fp, rp, msg, p, 5, ids);
    if (ri != 0) {
        snprintf(msg, sizeof msg, "%s: perturbation changed a non-zero insphere", what);
        expect(fp, ri, msg, p, 5, ids);
    } else {
        snprintf(msg, sizeof msg, "%s: fm_insphere_symbolic vs fm_insphere_perturbed", what);
        expect(fm_insphere_symbolic(&P, p[0], p[1], p[2], p[3], p[4], ids), fp, msg, p, 5, ids);
    }
    int o = ref_orient3d(p[0], p[1], p[2], p[3]);
    if (o != 0 && fp == 0) {
        snprintf(msg, sizeof msg, "%s: fm_insphere_perturbed is 0 for a non-degenerate tet",
                 what);
        expect(fp, 1, msg, p, 5, ids);
    }
    /* The documented rule, derived by hand: when e has the largest id it is raised the
     * most, so a cospherical e ends up outside: -orient3d(abcd). */
    if (ri == 0 && o != 0 && ids[4] > ids[0] && ids[4] > ids[1] && ids[4] > ids[2] &&
        ids[4] > ids[3]) {
        snprintf(msg, sizeof msg, "%s: e has the largest id, must be outside", what);
        expect(fp, -o, msg, p, 5, ids);
    }

    /* swap a and b (an odd permutation of the tet, which flips its orientation) */
    {
        const double *q[5] = {p[1], p[0], p[2], p[3], p[4]};
        const int64_t qi[5] = {ids[1], ids[0], ids[2], ids[3], ids[4]};
        snprintf(msg, sizeof msg, "%s: orient3d(b,a,c,d) == -orient3d(a,b,c,d)", what);
        expect(fm_orient3d(&P, q[0], q[1], q[2], q[3]), -o, msg, q, 4, NULL);
        snprintf(msg, sizeof msg, "%s: insphere_perturbed(b,a,c,d,e) == -(a,b,c,d,e)", what);
        expect(fm_insphere_perturbed(&P, q[0], q[1], q[2], q[3], q[4], qi), -fp, msg, q, 5,
               qi);
    }
    if (!all_perms)
        return;
    for (int k = 0; k < nperms; k++) {
        const double *q[5];
        int64_t qi[5];
        for (int m = 0; m < 5; m++) {
            q[m] = p[perms[k][m]];
            qi[m] = ids[perms[k][m]];
        }
        snprintf(msg, sizeof msg, "%s, perm %d: alternation of insphere_perturbed", what, k);
        expect(fm_insphere_perturbed(&P, q[0], q[1], q[2], q[3], q[4], qi),
               perm_parity[k] * fp, msg, q, 5, qi);
        snprintf(msg, sizeof msg, "%s, perm %d: alternation of insphere", what, k);
        expect(fm_insphere(&P, q[0], q[1], q[2], q[3], q[4]), perm_parity[k] * fi, msg, q, 5,
               NULL);
    }
}

/* ---- the cube ------------------------------------------------------------------- */

typedef struct {
    const char *name;
    double scale[3], offset[3];
    int isotropic; /* a similarity keeps spheres spheres */
} transform;

static void apply(const transform *t, const long long *in, double *out)
{
    for (int k = 0; k < 3; k++)
        out[k] = (double)in[k] * t->scale[k] + t->offset[k]; /* exact for these choices */
}

static void test_cube(void)
{
    const transform T[] = {
        {"unit cube", {1, 1, 1}, {0, 0, 0}, 1},
        {"cube x 2^500", {0x1p500, 0x1p500, 0x1p500}, {0, 0, 0}, 1},
        {"cube x 2^-500", {0x1p-500, 0x1p-500, 0x1p-500}, {0, 0, 0}, 1},
        {"cube x 2^-1070 (subnormal)", {0x1p-1070, 0x1p-1070, 0x1p-1070}, {0, 0, 0}, 1},
        {"cube x 3 + 2^40", {3, 3, 3}, {0x1p40, -0x1p40, 0x1p40}, 1},
        {"cube x 1e150", {1e150, 1e150, 1e150}, {0, 0, 0}, 1},
        {"cube x 1e-150", {1e-150, 1e-150, 1e-150}, {0, 0, 0}, 1},
        {"box 2^300 x 1 x 2^-300", {0x1p300, 1, 0x1p-300}, {0, 0, 0}, 0},
    };
    long long ic[8][3];
    for (int i = 0; i < 8; i++) {
        ic[i][0] = i & 1;
        ic[i][1] = (i >> 1) & 1;
        ic[i][2] = (i >> 2) & 1;
    }
    for (size_t t = 0; t < sizeof T / sizeof T[0]; t++) {
        double c[8][3];
        const double *cp[8];
        for (int i = 0; i < 8; i++) {
            apply(&T[t], ic[i], c[i]);
            cp[i] = c[i];
        }
        char msg[160];
        /* all 4-subsets, in two orders: the int64 determinant of the corners is the
         * answer, since a positive diagonal scaling and a translation keep signs */
        for (int a = 0; a < 8; a++)
            for (int b = a + 1; b < 8; b++)
                for (int cc = b + 1; cc < 8; cc++)
                    for (int d = cc + 1; d < 8; d++) {
                        int want = sgn_ll(int_orient3d(ic[a], ic[b], ic[cc], ic[d]));
                        const double *q[4] = {c[a], c[b], c[cc], c[d]};
                        snprintf(msg, sizeof msg, "%s, corners %d%d%d%d: orient3d of cube corners",
                                 T[t].name, a, b, cc, d);
                        expect(fm_orient3d(&P, q[0], q[1], q[2], q[3]), want, msg, q, 4, NULL);
                        expect(ref_orient3d(q[0], q[1], q[2], q[3]), want, msg, q, 4, NULL);
                        const double *r[4] = {c[d], c[b], c[cc], c[a]};
                        expect(fm_orient3d(&P, r[0], r[1], r[2], r[3]), -want, msg, r, 4, NULL);
                    }
        if (!T[t].isotropic) {
            /* not cospherical any more: compare with the references only */
            for (int a = 0; a < 4; a++) {
                const double *q[5] = {c[a], c[a + 1], c[a + 2], c[a + 4], c[a + 3]};
                const int64_t ids[5] = {a, a + 1, a + 2, a + 4, a + 3};
                check_five(q, ids, 0, 2, T[t].name);
            }
            continue;
        }
        /* all 5-subsets: cospherical, so insphere is 0; ids = corner numbers */
        long K = sref_lift_exponent(cp, 8);
        for (int a = 0; a < 8; a++)
            for (int b = a + 1; b < 8; b++)
                for (int cc = b + 1; cc < 8; cc++)
                    for (int d = cc + 1; d < 8; d++)
                        for (int e = d + 1; e < 8; e++) {
                            const int idx[5] = {a, b, cc, d, e};
                            const double *q[5];
                            int64_t ids[5];
                            int ranks[5];
                            for (int k = 0; k < 5; k++) {
                                q[k] = c[idx[k]];
                                ids[k] = idx[k];
                                ranks[k] = 8 - idx[k]; /* corner 7: the largest raise */
                            }
                            snprintf(msg, sizeof msg, "%s, corners %d%d%d%d%d", T[t].name, a, b,
                                     cc, d, e);
                            check_five(q, ids, 1, 0, msg);
                            /* One concrete lift of all 8 corners realises every answer. */
                            snprintf(msg, sizeof msg, "%s, corners %d%d%d%d%d: vs one lifted cube",
                                     T[t].name, a, b, cc, d, e);
                            expect(fm_insphere_perturbed(&P, q[0], q[1], q[2], q[3], q[4], ids),
                                   sref_insphere_lifted(q, ranks, K), msg, q, 5, ids);
                        }
    }
}

/* ---- points on a sphere of radius 3 with integer coordinates -------------------- */

static int sphere_points(long long out[][3])
{
    int n = 0;
    for (int x = -3; x <= 3; x++)
        for (int y = -3; y <= 3; y++)
            for (int z = -3; z <= 3; z++)
                if (x * x + y * y + z * z == 9) {
                    out[n][0] = x;
                    out[n][1] = y;
                    out[n][2] = z;
                    n++;
                }
    return n;
}

static void test_pythagorean(void)
{
    long long ip[64][3];
    int n = sphere_points(ip);
    CHECK(n == 30); /* 6 axis points and the 24 signed permutations of (1,2,2) */
    const transform T[] = {
        {"radius-3 sphere", {1, 1, 1}, {0, 0, 0}, 1},
        {"radius-3 sphere x 2^-3 + (0.5,-1.25,3)", {0.125, 0.125, 0.125}, {0.5, -1.25, 3}, 1},
        {"radius-3 sphere x 2^600", {0x1p600, 0x1p600, 0x1p600}, {0, 0, 0}, 1},
        {"radius-3 sphere x 2^-600", {0x1p-600, 0x1p-600, 0x1p-600}, {0, 0, 0}, 1},
        {"radius-3 sphere + 2^45", {1, 1, 1}, {0x1p45, 0x1p45, -0x1p45}, 1},
        /* exactly representable non-power-of-two scalings, in the range where the
         * filter's products of degree 5 are subnormal */
        {"radius-3 sphere x 3*2^-214", {0x3p-214, 0x3p-214, 0x3p-214}, {0, 0, 0}, 1},
        {"radius-3 sphere x 5*2^-215", {0x5p-215, 0x5p-215, 0x5p-215}, {0, 0, 0}, 1},
        {"radius-3 sphere x 7*2^-216", {0x7p-216, 0x7p-216, 0x7p-216}, {0, 0, 0}, 1},
        {"radius-3 sphere x 0x1.efcp-214", {0x1.efcp-214, 0x1.efcp-214, 0x1.efcp-214}, {0, 0, 0},
         1},
    };
    uint64_t rng = 12345;
    for (size_t t = 0; t < sizeof T / sizeof T[0]; t++) {
        double s[64][3];
        for (int i = 0; i < n; i++)
            apply(&T[t], ip[i], s[i]);
        for (int draw = 0; draw < 400; draw++) {
            int idx[5];
            for (int k = 0; k < 5; k++) {
                int fresh;
                do {
                    idx[k] = (int)(ref_rand_u64(&rng) % (uint64_t)n);
                    fresh = 1;
                    for (int m = 0; m < k; m++)
                        fresh &= idx[m] != idx[k];
                } while (!fresh);
            }
            const double *q[5];
            int64_t ids[5];
            for (int k = 0; k < 5; k++) {
                q[k] = s[idx[k]];
                /* distinct ids of any sign and size, not in the order of the points */
                ids[k] = (int64_t)(ref_rand_u64(&rng) >> 2) - ((int64_t)1 << 60);
                for (int m = 0; m < k; m++)
                    if (ids[m] == ids[k])
                        ids[k]++;
            }
            check_five(q, ids, draw < 20, 0, T[t].name);
        }
    }

    /* Five cocircular, coplanar points on the radius-5 circle of z = 0: every tet is flat
     * and the perturbation cannot decide (documented: 0). */
    const double c5[5][3] = {{3, 4, 0}, {4, 3, 0}, {5, 0, 0}, {0, 5, 0}, {-3, 4, 0}};
    const double *q[5] = {c5[0], c5[1], c5[2], c5[3], c5[4]};
    const int64_t ids[5] = {4, 0, 3, 1, 2};
    expect(fm_insphere(&P, q[0], q[1], q[2], q[3], q[4]), 0, "coplanar circle insphere", q, 5,
           NULL);
    expect(fm_insphere_perturbed(&P, q[0], q[1], q[2], q[3], q[4], ids), 0,
           "coplanar circle insphere_perturbed", q, 5, ids);
    expect(ref_insphere_perturbed(q[0], q[1], q[2], q[3], q[4], ids), 0,
           "coplanar circle ref_insphere_perturbed", q, 5, ids);
    /* A flat abcd with e off the plane: cospherical with the circle, and decided. */
    const double e[3] = {0, 0, 5}, f[3] = {0, 0, -5};
    const double *q2[5] = {c5[0], c5[1], c5[2], c5[3], e};
    check_five(q2, ids, 1, 0, "flat abcd, e on the sphere above");
    const double *q3[5] = {c5[0], c5[1], c5[2], c5[3], f};
    check_five(q3, ids, 1, 0, "flat abcd, e on the sphere below");
}

/* ---- coplanar points and one-ulp moves ------------------------------------------ */

static double ulp_move(double x, int dir)
{
    return nextafter(x, dir > 0 ? INFINITY : -INFINITY);
}

static void test_coplanar_and_ulps(void)
{
    uint64_t rng = 777;
    char msg[160];
    /* Points of the plane x + 2y + 4z = 8 with dyadic y, z (exact), translated by
     * multiples of 2^30 (still exact: the coordinates need at most 44 bits). */
    for (int draw = 0; draw < 600; draw++) {
        double off = (double)(draw % 3) * 0x1p30;
        double pt[4][3];
        for (int k = 0; k < 4; k++) {
            double y = (double)((int64_t)(ref_rand_u64(&rng) % 2049) - 1024) / 64.0;
            double z = (double)((int64_t)(ref_rand_u64(&rng) % 2049) - 1024) / 256.0;
            pt[k][0] = 8 - 2 * y - 4 * z + off;
            pt[k][1] = y - off;
            pt[k][2] = z + off;
        }
        const double *q[4] = {pt[0], pt[1], pt[2], pt[3]};
        expect(fm_orient3d(&P, q[0], q[1], q[2], q[3]), 0, "coplanar dyadic points", q, 4, NULL);
        expect(ref_orient3d(q[0], q[1], q[2], q[3]), 0, "coplanar (ref)", q, 4, NULL);
        /* Moving d along axis k changes orient3d by (its move) * n_k, where n = (b-a) x
         * (c-a) and sign(n_k) is the projected orientation of abc. */
        for (int k = 0; k < 3; k++) {
            int nk = ref_orient2d_axis(pt[0], pt[1], pt[2], k);
            expect(fm_orient2d_axis(&P, pt[0], pt[1], pt[2], k), nk, "orient2d_axis of abc",
                   q, 3, NULL);
            for (int dir = -1; dir <= 1; dir += 2) {
                double moved[3] = {pt[3][0], pt[3][1], pt[3][2]};
                moved[k] = ulp_move(moved[k], dir);
                const double *r[4] = {pt[0], pt[1], pt[2], moved};
                snprintf(msg, sizeof msg, "d moved by one ulp along axis %d, dir %d", k, dir);
                expect(fm_orient3d(&P, r[0], r[1], r[2], r[3]), dir * nk, msg, r, 4, NULL);
            }
        }
        int ax = fm_dominant_axis(&P, pt[0], pt[1], pt[2]);
        int flat = ref_orient2d_axis(pt[0], pt[1], pt[2], 0) == 0 &&
                   ref_orient2d_axis(pt[0], pt[1], pt[2], 1) == 0 &&
                   ref_orient2d_axis(pt[0], pt[1], pt[2], 2) == 0;
        if (flat)
            expect(ax, -1, "dominant axis of a collinear triangle", q, 3, NULL);
        else
            expect(ax >= 0 && ref_orient2d_axis(pt[0], pt[1], pt[2], ax) != 0, 1,
                   "dominant axis has a non-zero normal component", q, 3, NULL);
    }

    /* A cospherical point moved by one ulp towards / away from the centre: inside gives
     * +orient3d(abcd), outside -orient3d(abcd). Radius-3 sphere around c. */
    long long ip[64][3];
    int n = sphere_points(ip);
    const double centre[3][3] = {{0, 0, 0}, {0x1p20, -0x1p20, 3}, {0.5, -0.25, 0.75}};
    for (int ci = 0; ci < 3; ci++)
        for (int draw = 0; draw < 300; draw++) {
            double s[5][3];
            int idx[5];
            for (int k = 0; k < 5; k++) {
                int fresh;
                do {
                    idx[k] = (int)(ref_rand_u64(&rng) % (uint64_t)n);
                    fresh = 1;
                    for (int m = 0; m < k; m++)
                        fresh &= idx[m] != idx[k];
                } while (!fresh);
                for (int m = 0; m < 3; m++)
                    s[k][m] = (double)ip[idx[k]][m] + centre[ci][m];
            }
            int o = ref_orient3d(s[0], s[1], s[2], s[3]);
            if (o == 0)
                continue; /* no inside for a flat tet */
            int k = 0;
            while (ip[idx[4]][k] == 0)
                k++; /* an axis along which e is off the centre */
            int towards = ip[idx[4]][k] > 0 ? -1 : 1;
            for (int dir = -1; dir <= 1; dir += 2) {
                double e[3] = {s[4][0], s[4][1], s[4][2]};
                e[k] = ulp_move(e[k], dir * towards);
                const double *q[5] = {s[0], s[1], s[2], s[3], e};
                snprintf(msg, sizeof msg, "sphere point moved one ulp %s",
                         dir > 0 ? "inwards" : "outwards");
                expect(fm_insphere(&P, q[0], q[1], q[2], q[3], q[4]), dir * o, msg, q, 5, NULL);
                const int64_t ids[5] = {0, 1, 2, 3, 4};
                expect(fm_insphere_perturbed(&P, q[0], q[1], q[2], q[3], q[4], ids), dir * o, msg,
                       q, 5, ids);
            }
        }
}

/* ---- magnitudes ------------------------------------------------------------------ */

static void test_magnitudes(void)
{
    const double scales[] = {1e150, 1e-150, 0x1p1000, 0x1p-1000, 1e300, 1e-300, 1.0};
    for (size_t si = 0; si < sizeof scales / sizeof scales[0]; si++) {
        double s = scales[si];
        /* The standard tet (0, s e_x, s e_y, s e_z) is positive; a point at a quarter of
         * each axis is inside its circumsphere, one at three times outside. The values
         * are the rounded products, but their positions relative to the sphere centred
         * at (s/2, s/2, s/2) cannot change by rounding of half an ulp. */
        const double a[3] = {0, 0, 0}, b[3] = {s, 0, 0}, c[3] = {0, s, 0}, d[3] = {0, 0, s};
        const double in[3] = {0.25 * s, 0.25 * s, 0.25 * s};
        const double out[3] = {3 * s, 3 * s, 3 * s};
        const double on[3] = {s, s, s}; /* a corner of the cube: on the sphere */
        const double *q[5] = {a, b, c, d, in};
        expect(fm_orient3d(&P, a, b, c, d), 1, "standard tet orientation", q, 4, NULL);
        expect(fm_insphere(&P, a, b, c, d, in), 1, "point inside, scaled", q, 5, NULL);
        q[4] = out;
        expect(fm_insphere(&P, a, b, c, d, out), -1, "point outside, scaled", q, 5, NULL);
        q[4] = on;
        expect(fm_insphere(&P, a, b, c, d, on), 0, "cube corner, scaled", q, 5, NULL);
        const int64_t ids[5] = {0, 1, 2, 3, 4};
        expect(fm_insphere_perturbed(&P, a, b, c, d, on, ids), -1,
               "cube corner with the largest id, scaled", q, 5, ids);
        expect(fm_orient2d_axis(&P, a, b, c, 2), 1, "orient2d xy, scaled", q, 3, NULL);
        expect(fm_orient2d_axis(&P, a, b, c, 0), 0, "orient2d yz (flat), scaled", q, 3, NULL);
    }
    /* Mixed magnitudes: triangular matrices, so the sign is the product of the diagonal. */
    const double vals[] = {1e150, 1e-150, 1.0, 0x1p-1074, -0x1p-1074, 1e300, -3e-300};
    for (size_t i = 0; i < 7; i++)
        for (size_t j = 0; j < 7; j++)
            for (size_t k = 0; k < 7; k++) {
                const double a[3] = {0, 0, 0}, b[3] = {vals[i], 0, 0};
                const double c[3] = {vals[j] * 0.5, vals[j], 0};
                const double d[3] = {vals[k], -vals[k], vals[k]};
                const double *q[4] = {a, b, c, d};
                int want = (vals[i] > 0 ? 1 : -1) * (vals[j] > 0 ? 1 : -1) * (vals[k] > 0 ? 1 : -1);
                expect(fm_orient3d(&P, a, b, c, d), want, "mixed magnitudes, triangular", q, 4,
                       NULL);
                const double e[3] = {vals[k], vals[i], vals[j]};
                const double *r[5] = {a, b, c, d, e};
                expect(fm_insphere(&P, a, b, c, d, e), ref_insphere(a, b, c, d, e),
                       "mixed magnitudes, insphere vs ref", r, 5, NULL);
                expect(fm_orient2d_axis(&P, b, c, e, (int)(i + j + k) % 3),
                       ref_orient2d_axis(b, c, e, (int)(i + j + k) % 3),
                       "mixed magnitudes, orient2d_axis vs ref", r + 1, 4, NULL);
            }
    /* Coplanar points of x + y + z = 0 with coordinates 3*2^-359 * (small integers): the
     * filter's terms of degree 3 are subnormal there. d == b: zero by any definition. */
    const double s = 0x3p-359;
    const double a[3] = {0, 0, 0}, b[3] = {-2 * s, -2 * s, 4 * s}, c[3] = {-1 * s, -2 * s, 3 * s};
    const double *q[4] = {a, b, c, b};
    expect(fm_orient3d(&P, a, b, c, b), 0, "repeated vertex at 3*2^-359 scale", q, 4, NULL);
    uint64_t rng = 99;
    for (int draw = 0; draw < 2000; draw++) {
        double pt[4][3];
        double sc = ldexp(1.0 + 2.0 * (double)(ref_rand_u64(&rng) % 8), -(int)(340 + draw % 25));
        for (int m = 0; m < 4; m++) {
            int u = (int)(ref_rand_u64(&rng) % 9) - 4, v = (int)(ref_rand_u64(&rng) % 9) - 4;
            pt[m][0] = u * sc;
            pt[m][1] = v * sc;
            pt[m][2] = -(u + v) * sc;
        }
        const double *r[4] = {pt[0], pt[1], pt[2], pt[3]};
        expect(fm_orient3d(&P, r[0], r[1], r[2], r[3]), 0, "coplanar points, subnormal products",
               r, 4, NULL);
    }

    /* Normal doubles whose products underflow: a = 0, b = (2^1000, 2^540, 0),
     * c = (2^-81, 2^-540, 0), d = (0, 0, 2^-540). By hand, det[b-a; c-a; d-a] =
     * 2^1000 (2^-540 2^-540) - 2^540 (2^-81 2^-540) = 2^-80 - 2^-81 > 0. */
    {
        const double ma[3] = {0, 0, 0}, mb[3] = {0x1p1000, 0x1p540, 0};
        const double mc[3] = {0x1p-81, 0x1p-540, 0}, md[3] = {0, 0, 0x1p-540};
        const double *r[4] = {ma, mb, mc, md};
        expect(fm_orient3d(&P, ma, mb, mc, md), 1, "underflowing product, known sign", r, 4,
               NULL);
    }

    /* Scaling by 2^k keeps every sign (the determinants are homogeneous), so small-grid
     * points scaled through the whole exponent range must keep the answer they have at
     * scale 1. */
    for (int draw = 0; draw < 300; draw++) {
        double g[5][3];
        for (int m = 0; m < 5; m++)
            for (int k = 0; k < 3; k++)
                g[m][k] = (double)(ref_rand_u64(&rng) % 4);
        int o = ref_orient3d(g[0], g[1], g[2], g[3]);
        int in = ref_insphere(g[0], g[1], g[2], g[3], g[4]);
        int o2[3];
        for (int axis = 0; axis < 3; axis++)
            o2[axis] = ref_orient2d_axis(g[0], g[1], g[2], axis);
        for (int e = -1070; e <= 1010; e += 3) {
            double h[5][3];
            for (int m = 0; m < 5; m++)
                for (int k = 0; k < 3; k++)
                    h[m][k] = ldexp(g[m][k], e);
            const double *r[5] = {h[0], h[1], h[2], h[3], h[4]};
            expect(fm_orient3d(&P, r[0], r[1], r[2], r[3]), o, "grid points scaled by 2^k (orient3d)",
                   r, 4, NULL);
            expect(fm_insphere(&P, r[0], r[1], r[2], r[3], r[4]), in,
                   "grid points scaled by 2^k (insphere)", r, 5, NULL);
            for (int axis = 0; axis < 3; axis++)
                expect(fm_orient2d_axis(&P, r[0], r[1], r[2], axis), o2[axis],
                       "grid points scaled by 2^k (orient2d_axis)", r, 3, NULL);
        }
    }
}

/* ---- segment / triangle with known answers -------------------------------------- */

static void test_segment_triangle(void)
{
    /* Triangle (0,0,0) (4,0,0) (0,4,0) and segments whose class is plain geometry. */
    const long long tri[3][3] = {{0, 0, 0}, {4, 0, 0}, {0, 4, 0}};
    const struct {
        long long p[3], q[3];
        int want;
    } cases[] = {
        {{1, 1, -1}, {1, 1, 1}, FM_ST_CROSS},
        {{1, 1, 1}, {1, 1, 2}, FM_ST_DISJOINT},
        {{5, 5, -1}, {5, 5, 1}, FM_ST_DISJOINT},
        {{1, 1, 0}, {1, 1, 1}, FM_ST_ENDPOINT_IN},
        {{1, 1, 0}, {3, -2, 7}, FM_ST_ENDPOINT_IN},
        {{2, 0, -1}, {2, 0, 1}, FM_ST_TOUCH_EDGE},
        {{2, 2, -1}, {2, 2, 1}, FM_ST_TOUCH_EDGE},
        {{-1, 2, 1}, {1, 2, -1}, FM_ST_TOUCH_EDGE},
        {{2, 0, 0}, {3, 3, 3}, FM_ST_TOUCH_EDGE},
        {{0, 0, -1}, {0, 0, 1}, FM_ST_TOUCH_VERTEX},
        {{-1, -1, -1}, {1, 1, 1}, FM_ST_TOUCH_VERTEX},
        {{4, 0, 0}, {5, 5, 5}, FM_ST_TOUCH_VERTEX},
        {{1, 1, 0}, {2, 1, 0}, FM_ST_COPLANAR},
        {{-1, 2, 0}, {5, 2, 0}, FM_ST_COPLANAR},
        {{-1, 0, 0}, {5, 0, 0}, FM_ST_COPLANAR},
        {{4, 0, 0}, {5, -1, 0}, FM_ST_COPLANAR},
        {{3, 3, 0}, {1, 5, 0}, FM_ST_DISJOINT},
        {{5, 5, 0}, {6, 6, 0}, FM_ST_DISJOINT},
        {{5, 0, 0}, {6, 0, 0}, FM_ST_DISJOINT},
        {{-1, -1, 0}, {-2, -5, 0}, FM_ST_DISJOINT},
        {{-1, 5, 0}, {5, -1, 0}, FM_ST_COPLANAR}, /* contains edge bc */
        {{-1, 6, 0}, {6, -1, 0}, FM_ST_DISJOINT},
        {{3, 3, 0}, {-1, -1, 0}, FM_ST_COPLANAR},
    };
    /* Exact integer affine maps keep every incidence, so the known class survives. */
    const long long maps[4][3][3] = {
        {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
        {{1, 1, 0}, {0, 1, 1}, {1, 0, 1}},
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},
        {{2, -1, 3}, {1, 4, -2}, {-3, 1, 1}},
    };
    const double scales[] = {1.0, 0x1p-600, 0x1p600, 0.1};
    char msg[160];
    for (int mi = 0; mi < 4; mi++)
        for (int si = 0; si < 4; si++)
            for (size_t ci = 0; ci < sizeof cases / sizeof cases[0]; ci++) {
                double pts[5][3];
                const long long *src[5] = {cases[ci].p, cases[ci].q, tri[0], tri[1], tri[2]};
                for (int k = 0; k < 5; k++)
                    for (int r = 0; r < 3; r++) {
                        long long v = 0;
                        for (int m = 0; m < 3; m++)
                            v += maps[mi][r][m] * src[k][m];
                        pts[k][r] = (double)v * scales[si] + (mi == 3 ? 0x1p35 * scales[si] : 0);
                    }
                const double *q[5] = {pts[0], pts[1], pts[2], pts[3], pts[4]};
                /* 0.1 is inexact: only the references decide there */
                int want = si == 3 ? sref_segment_triangle(q[0], q[1], q[2], q[3], q[4])
                                   : cases[ci].want;
                snprintf(msg, sizeof msg, "case %zu map %d scale %d: segment/triangle class", ci, mi,
                         si);
                expect(sref_segment_triangle(q[0], q[1], q[2], q[3], q[4]), want, msg, q, 5, NULL);
                /* every vertex order of the triangle and both directions of the segment */
                static const int tp[6][3] = {{2, 3, 4}, {3, 4, 2}, {4, 2, 3},
                                             {3, 2, 4}, {2, 4, 3}, {4, 3, 2}};
                for (int o = 0; o < 6; o++)
                    for (int rev = 0; rev < 2; rev++) {
                        const double *r[5] = {q[rev], q[1 - rev], q[tp[o][0]], q[tp[o][1]],
                                              q[tp[o][2]]};
                        expect((int)fm_segment_triangle(&P, r[0], r[1], r[2], r[3], r[4]), want,
                               msg, r, 5, NULL);
                    }
            }
}

/* ---- exact-path counters ------------------------------------------------------- */

static void test_counters(void)
{
    const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0}, d[3] = {0, 0, 1};
    const double in[3] = {0.25, 0.25, 0.25}, on[3] = {1, 1, 1}, flat[3] = {0.5, 0.25, 0};
    const int64_t ids[5] = {0, 1, 2, 3, 4};
    fm_predicate_counts c0 = P.counts;

    /* well-conditioned: the filter decides */
    CHECK(fm_orient3d(&P, a, b, c, d) == 1);
    CHECK(fm_insphere(&P, a, b, c, d, in) == 1);
    CHECK(fm_orient2d_axis(&P, a, b, c, 2) == 1);
    CHECK(fm_insphere_perturbed(&P, a, b, c, d, in, ids) == 1);
    fm_predicate_counts c1 = P.counts;
    CHECK(c1.orient3d_calls == c0.orient3d_calls + 1);
    CHECK(c1.insphere_calls == c0.insphere_calls + 2);
    CHECK(c1.other_calls == c0.other_calls + 1);
    CHECK(c1.orient3d_exact == c0.orient3d_exact);
    CHECK(c1.insphere_exact == c0.insphere_exact);
    CHECK(c1.other_exact == c0.other_exact);
    CHECK(c1.perturbed == c0.perturbed);

    /* exact zeros: the filter cannot certify a sign, so the exact path must run */
    CHECK(fm_orient3d(&P, a, b, c, flat) == 0);
    fm_predicate_counts c2 = P.counts;
    CHECK(c2.orient3d_exact == c1.orient3d_exact + 1);
    CHECK(fm_insphere(&P, a, b, c, d, on) == 0);
    fm_predicate_counts c3 = P.counts;
    CHECK(c3.insphere_exact == c2.insphere_exact + 1);
    CHECK(fm_orient2d_axis(&P, a, b, flat, 2) == 1 && fm_orient2d_axis(&P, a, b, flat, 0) == 0);
    fm_predicate_counts c4 = P.counts;
    CHECK(c4.other_exact == c3.other_exact + 1);
    /* perturbed: one insphere on the exact path, then the perturbation is counted */
    CHECK(fm_insphere_perturbed(&P, a, b, c, d, on, ids) != 0);
    fm_predicate_counts c5 = P.counts;
    CHECK(c5.insphere_exact == c4.insphere_exact + 1);
    CHECK(c5.perturbed == c4.perturbed + 1);
}

int main(void)
{
    int cur[5];
    make_perms(cur, 0, 0);
    fm_predicates_init(&P);
    test_counters();
    test_cube();
    test_pythagorean();
    test_coplanar_and_ulps();
    test_magnitudes();
    test_segment_triangle();
    printf("exact paths: orient3d %llu/%llu insphere %llu/%llu other %llu/%llu perturbed %llu\n",
           (unsigned long long)P.counts.orient3d_exact, (unsigned long long)P.counts.orient3d_calls,
           (unsigned long long)P.counts.insphere_exact, (unsigned long long)P.counts.insphere_calls,
           (unsigned long long)P.counts.other_exact, (unsigned long long)P.counts.other_calls,
           (unsigned long long)P.counts.perturbed);
    print_failure_summary();
    fm_predicates_clear(&P);
    return ref_report("test_predicates_degenerate");
}
