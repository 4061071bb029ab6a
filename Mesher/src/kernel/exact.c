/*
 * exact.c -- the exact path of the predicates.
 *
 * orient3d and orient2d_axis run in two stages; insphere runs stage 2 only.
 *
 * Stage 1: floating-point expansions (expansion.h). The coordinate differences are
 * taken exactly as two-component expansions (two-sum), and the determinant is expanded
 * over them with error-free products and sums, so the final expansion sums exactly to
 * the determinant. That holds when no intermediate overflows and no product loses bits
 * to underflow, which a magnitude guard on the differences ensures (see below); its sign
 * is then read off the largest component, certified by fm_expansion_sign.
 *
 * Stage 2: GMP integers, for inputs outside the guard (and, defensively, for anything
 * stage 1 cannot certify). Every double is m * 2^k with an integer m of at most 53 bits
 * (read from its bits).
 * A predicate's determinant is a homogeneous polynomial of its coordinates, so scaling
 * all of them by 2^-E (E the smallest exponent among them) turns them into integers
 * without changing the determinant's sign. Those integers, their differences and
 * products are then exact.
 *
 * Why insphere has no stage 1: an expansion evaluation of it (same scheme: xy-minors,
 * 3x3 minors, lifts, lift x minor products) is slower than the GMP code below on the
 * exact zeros of cospherical lattices, the case the exact path exists for: its many tiny
 * expansion operations cost more than GMP's few calls on 5-limb integers.
 */
#include <gmp.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "kernel/expansion.h"
#include "kernel/predicates.h"

/* ---- the magnitude guard of stage 1 --------------------------------------------------
 * Let every non-zero component x of the coordinate differences (value and round-off)
 * satisfy 2^-L <= |x| <= 2^U, and let the determinant have degree k in the differences.
 * Then x is a multiple of 2^(-L-52), every product of k components (and every round-off
 * term the primitives form from them) is a multiple of 2^(-k(L+52)), so it is a
 * representable double and nothing is lost to underflow as long as k(L+52) <= 1074. Every
 * intermediate is bounded by a small multiple (< 2^12) of 2^(kU), and the Veltkamp split
 * multiplies by 2^27 + 1, so nothing overflows as long as kU + 40 < 1024.
 *   orient2d  k = 2: L = 480 (1064), U = 480 (1000)
 *   orient3d  k = 3: L = 300 (1056), U = 300 (940)
 * (insphere, k = 5, would need L = 160, U = 190.)
 */
#define O2D_LO 0x1p-480
#define O2D_HI 0x1p480
#define O3D_LO 0x1p-300
#define O3D_HI 0x1p300

/* The value 2 returned by a stage-1 function means "not decided here, use GMP". */
enum { UNDECIDED = 2 };

enum { SCRATCH_SIZE = 48 };

struct fm_exact_scratch {
    mpz_t z[SCRATCH_SIZE];
};

void fm_predicates_init(fm_predicates *p)
{
    p->counts = (fm_predicate_counts){0};
    p->scratch = NULL;
}

void fm_predicates_clear(fm_predicates *p)
{
    if (p->scratch) {
        for (int i = 0; i < SCRATCH_SIZE; i++)
            mpz_clear(p->scratch->z[i]);
        free(p->scratch);
        p->scratch = NULL;
    }
}

void fm_predicates_absorb(fm_predicates *into, fm_predicates *worker)
{
    fm_predicate_counts *a = &into->counts;
    const fm_predicate_counts *b = &worker->counts;
    a->orient3d_calls += b->orient3d_calls;
    a->orient3d_exact += b->orient3d_exact;
    a->insphere_calls += b->insphere_calls;
    a->insphere_exact += b->insphere_exact;
    a->other_calls += b->other_calls;
    a->other_exact += b->other_exact;
    a->perturbed += b->perturbed;
    fm_predicates_clear(worker);
    worker->counts = (fm_predicate_counts){0};
}

/* The scratch of p, created on first use. GMP itself aborts on exhausted memory, so a
 * failed malloc here is treated the same way GMP would treat it. */
static fm_exact_scratch *scratch(fm_predicates *p)
{
    if (!p->scratch) {
        p->scratch = malloc(sizeof *p->scratch);
        if (!p->scratch)
            abort(); /* unreachable in practice: GMP aborts on OOM in the same path */
        for (int i = 0; i < SCRATCH_SIZE; i++)
            mpz_init2(p->scratch->z[i], 320);
    }
    return p->scratch;
}

/* ---- stage 1: expansions --------------------------------------------------------------- */

/* A coordinate difference as an expansion of at most two components. */
typedef struct {
    int n;
    double v[2];
} diff2;

/* d = a - b exactly; returns whether each non-zero component lies in [lo, hi] (false for
 * an overflowed, infinite or NaN difference). */
static int take_diff(double a, double b, diff2 *d, double lo, double hi)
{
    double x, y;
    fm_two_sum(a, -b, &x, &y);
    d->n = 0;
    if (y != 0.0)
        d->v[d->n++] = y;
    if (x != 0.0)
        d->v[d->n++] = x;
    const double ax = fabs(x), ay = fabs(y);
    return (x == 0.0 || (ax >= lo && ax <= hi)) && (y == 0.0 || (ay >= lo && ay <= hi));
}

/* h = e * f for f of at most two components; h gets at most 4 ne components, tmp must
 * hold 4 ne. */
static int mul_short(int ne, const double *e, const diff2 *f, double *h, double *tmp)
{
    if (f->n == 0 || ne == 0)
        return 0;
    if (f->n == 1)
        return fm_scale_expansion(ne, e, f->v[0], h);
    const int na = fm_scale_expansion(ne, e, f->v[0], tmp);
    const int nb = fm_scale_expansion(ne, e, f->v[1], tmp + 2 * ne);
    return fm_expansion_sum(na, tmp, nb, tmp + 2 * ne, h);
}

static void negate(int n, double *h)
{
    for (int i = 0; i < n; i++)
        h[i] = -h[i];
}

/* h = a b - c d for doubles: the two exact products (two components each) are merged by
 * a fixed network of two-sums (no comparisons), then zeros are dropped. At most 4
 * components. */
static int product_difference(double a, double b, double c, double d, double *h)
{
    double x1, y1, x2, y2, q, t0, t1, t2;
    fm_two_product(a, b, &x1, &y1);
    fm_two_product(c, d, &x2, &y2);
    /* [y1, x1] + (-y2) -> [t0, t1, q]; then [t1, q] + (-x2) -> [t0, t1', t2', q'] */
    fm_two_sum(y1, -y2, &q, &t0);
    fm_two_sum(q, x1, &q, &t1);
    double u = q, v;
    fm_two_sum(t1, -x2, &q, &t1);
    fm_two_sum(q, u, &q, &t2);
    v = q;
    int n = 0;
    h[n] = t0;
    n += (t0 != 0.0);
    h[n] = t1;
    n += (t1 != 0.0);
    h[n] = t2;
    n += (t2 != 0.0);
    h[n] = v;
    n += (v != 0.0);
    return n;
}

/* h = p q - r s, compressed when long (at most 16 components). */
static int minor2(const diff2 *p, const diff2 *q, const diff2 *r, const diff2 *s, double *h)
{
    if ((p->n | q->n | r->n | s->n) <= 1) /* no round-off tails: the common case */
        return product_difference(p->n ? p->v[0] : 0.0, q->n ? q->v[0] : 0.0,
                                  r->n ? r->v[0] : 0.0, s->n ? s->v[0] : 0.0, h);
    double pq[8], rs[8], tmp[8];
    const int n1 = mul_short(p->n, p->v, q, pq, tmp);
    const int n2 = mul_short(r->n, r->v, s, rs, tmp);
    negate(n2, rs);
    return fm_compress(fm_expansion_sum(n1, pq, n2, rs, h), h);
}

/* h = x0 m0 - x1 m1 + x2 m2 for minors m (at most 16 components each), compressed when
 * long (at most 192 components). */
static int combine3(const diff2 *x0, int n0, const double *m0, const diff2 *x1, int n1,
                    const double *m1, const diff2 *x2, int n2, const double *m2, double *h)
{
    double t0[64], t1[64], t2[64], t01[128], tmp[64];
    const int k0 = mul_short(n0, m0, x0, t0, tmp);
    const int k1 = mul_short(n1, m1, x1, t1, tmp);
    negate(k1, t1);
    const int k2 = mul_short(n2, m2, x2, t2, tmp);
    const int k01 = fm_expansion_sum(k0, t0, k1, t1, t01);
    const int n = fm_expansion_sum(k01, t01, k2, t2, h);
    return n > 4 ? fm_compress(n, h) : n; /* short ones would not get shorter */
}

static int orient2d_expansion(const double *a, const double *b, const double *c, int i,
                              int j)
{
    diff2 acx, acy, bcx, bcy;
    int ok = take_diff(a[i], c[i], &acx, O2D_LO, O2D_HI);
    ok &= take_diff(a[j], c[j], &acy, O2D_LO, O2D_HI);
    ok &= take_diff(b[i], c[i], &bcx, O2D_LO, O2D_HI);
    ok &= take_diff(b[j], c[j], &bcy, O2D_LO, O2D_HI);
    if (!ok)
        return UNDECIDED;
    double h[16];
    return fm_expansion_sign(minor2(&acx, &bcy, &acy, &bcx, h), h);
}

static int orient3d_expansion(const double *a, const double *b, const double *c,
                              const double *d)
{
    diff2 ba[3], ca[3], da[3];
    int ok = 1;
    for (int k = 0; k < 3; k++) {
        ok &= take_diff(b[k], a[k], &ba[k], O3D_LO, O3D_HI);
        ok &= take_diff(c[k], a[k], &ca[k], O3D_LO, O3D_HI);
        ok &= take_diff(d[k], a[k], &da[k], O3D_LO, O3D_HI);
    }
    if (!ok)
        return UNDECIDED;
    /* Expansion along the first row, with the 2x2 minors of rows c-a, d-a (combine3
     * gives the minor of column 1 its minus sign). */
    double m0[16], m1[16], m2[16], h[192];
    const int n0 = minor2(&ca[1], &da[2], &ca[2], &da[1], m0);
    const int n1 = minor2(&ca[0], &da[2], &ca[2], &da[0], m1);
    const int n2 = minor2(&ca[0], &da[1], &ca[1], &da[0], m2);
    return fm_expansion_sign(combine3(&ba[0], n0, m0, &ba[1], n1, m1, &ba[2], n2, m2, h), h);
}

/* ---- stage 2: GMP ----------------------------------------------------------------------- */

/* x = m * 2^e exactly, with an integer |m| < 2^53 (read from the bits: frexp and ldexp
 * are library calls, and this runs 15 times per insphere). */
typedef struct {
    int64_t m;
    int e;
} scaled_double;

static scaled_double decompose(double x)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    const int field = (int)((bits >> 52) & 0x7ff);
    const int64_t frac = (int64_t)(bits & ((UINT64_C(1) << 52) - 1));
    scaled_double r;
    if (field == 0) { /* zero or subnormal */
        r.m = frac;
        r.e = -1074;
    } else {
        r.m = frac | ((int64_t)1 << 52);
        r.e = field - 1075;
    }
    if (bits >> 63)
        r.m = -r.m;
    return r;
}

/* Decomposes the n coordinates x[0..n) and returns the smallest exponent among the
 * non-zero ones (0 when all are zero). */
static int decompose_all(const double *x, int n, scaled_double *out)
{
    int e = 0, any = 0;
    for (int i = 0; i < n; i++) {
        out[i] = decompose(x[i]);
        if (out[i].m != 0 && (!any || out[i].e < e)) {
            e = out[i].e;
            any = 1;
        }
    }
    return e;
}

/* z = the coordinate times 2^-e exactly (e at most its exponent). */
static void set_scaled(mpz_t z, scaled_double v, int e)
{
    mpz_set_si(z, (long)v.m);
    if (v.m != 0)
        mpz_mul_2exp(z, z, (mp_bitcnt_t)(v.e - e));
}

_Static_assert(sizeof(long) >= 8, "set_scaled keeps a 53-bit mantissa in a long");

/* Loads n points of `dims` coordinates (the coordinates listed in `coords`) into
 * z[0 .. n*dims), all scaled by the same power of two into integers. */
static void load_points(mpz_t *z, const double *const *pts, int n, const int *coords,
                        int dims)
{
    double x[15];
    scaled_double v[15];
    for (int i = 0; i < n; i++)
        for (int k = 0; k < dims; k++)
            x[i * dims + k] = pts[i][coords[k]];
    const int e = decompose_all(x, n * dims, v);
    for (int i = 0; i < n * dims; i++)
        set_scaled(z[i], v[i], e);
}

static int orient2d_gmp(fm_predicates *p, const double *a, const double *b,
                        const double *c, int i, int j)
{
    mpz_t *z = scratch(p)->z;
    const double *pts[3] = {a, b, c};
    const int coords[2] = {i, j};
    load_points(z, pts, 3, coords, 2); /* z0..z5 = a, b, c (2 coordinates each) */
    mpz_sub(z[6], z[0], z[4]); /* acx */
    mpz_sub(z[7], z[1], z[5]); /* acy */
    mpz_sub(z[8], z[2], z[4]); /* bcx */
    mpz_sub(z[9], z[3], z[5]); /* bcy */
    mpz_mul(z[10], z[6], z[9]);
    mpz_submul(z[10], z[7], z[8]);
    return mpz_sgn(z[10]);
}

/* z[out..out+2] = q - r for 3-vectors already scaled into z[qi..], z[ri..]. */
static void sub3(mpz_t *z, int out, int qi, int ri)
{
    for (int k = 0; k < 3; k++)
        mpz_sub(z[out + k], z[qi + k], z[ri + k]);
}

/* z[out] = xy-minor of rows z[r0..], z[r1..]: r0.x r1.y - r0.y r1.x. */
static void minor_xy(mpz_t *z, int out, int r0, int r1)
{
    mpz_mul(z[out], z[r0], z[r1 + 1]);
    mpz_submul(z[out], z[r0 + 1], z[r1]);
}

/* z[out] = z[zc0] z[m0] - z[zc1] z[m1] + z[zc2] z[m2] (a 3x3 determinant expanded along
 * its z column from precomputed xy-minors). */
static void det3_from_minors(mpz_t *z, int out, int zc0, int m0, int zc1, int m1, int zc2,
                             int m2)
{
    mpz_mul(z[out], z[zc0], z[m0]);
    mpz_submul(z[out], z[zc1], z[m1]);
    mpz_addmul(z[out], z[zc2], z[m2]);
}

static int orient3d_gmp(fm_predicates *p, const double *a, const double *b, const double *c,
                        const double *d)
{
    mpz_t *z = scratch(p)->z;
    const double *pts[4] = {a, b, c, d};
    static const int xyz[3] = {0, 1, 2};
    load_points(z, pts, 4, xyz, 3);
    sub3(z, 12, 3, 0); /* b - a */
    sub3(z, 15, 6, 0); /* c - a */
    sub3(z, 18, 9, 0); /* d - a */
    minor_xy(z, 21, 15, 18); /* m(c-a, d-a) */
    minor_xy(z, 22, 12, 18); /* m(b-a, d-a) */
    minor_xy(z, 23, 12, 15); /* m(b-a, c-a) */
    det3_from_minors(z, 24, 14, 21, 17, 22, 20, 23);
    return mpz_sgn(z[24]);
}

static int insphere_gmp(fm_predicates *p, const double *a, const double *b, const double *c,
                        const double *d, const double *e)
{
    mpz_t *z = scratch(p)->z;
    const double *pts[5] = {a, b, c, d, e};
    static const int xyz[3] = {0, 1, 2};
    load_points(z, pts, 5, xyz, 3);
    /* rows 15.., 18.., 21.., 24..: a-e, b-e, c-e, d-e; lifts in 27..30 */
    for (int k = 0; k < 4; k++) {
        const int r = 15 + 3 * k;
        sub3(z, r, 3 * k, 12);
        mpz_mul(z[27 + k], z[r], z[r]);
        mpz_addmul(z[27 + k], z[r + 1], z[r + 1]);
        mpz_addmul(z[27 + k], z[r + 2], z[r + 2]);
    }
    /* xy-minors of row pairs: 31 ab, 32 ac, 33 ad, 34 bc, 35 bd, 36 cd */
    minor_xy(z, 31, 15, 18);
    minor_xy(z, 32, 15, 21);
    minor_xy(z, 33, 15, 24);
    minor_xy(z, 34, 18, 21);
    minor_xy(z, 35, 18, 24);
    minor_xy(z, 36, 21, 24);
    /* D_k = det3 of the rows other than k, in order; z components at r + 2. */
    det3_from_minors(z, 37, 20, 36, 23, 35, 26, 34); /* bcd */
    det3_from_minors(z, 38, 17, 36, 23, 33, 26, 32); /* acd */
    det3_from_minors(z, 39, 17, 35, 20, 33, 26, 31); /* abd */
    det3_from_minors(z, 40, 17, 34, 20, 32, 23, 31); /* abc */
    /* ours = sign(la D0 - lb D1 + lc D2 - ld D3) */
    mpz_mul(z[41], z[27], z[37]);
    mpz_submul(z[41], z[28], z[38]);
    mpz_addmul(z[41], z[29], z[39]);
    mpz_submul(z[41], z[30], z[40]);
    return mpz_sgn(z[41]);
}

/* ---- the exact predicates ---------------------------------------------------------------- */

int fm_orient2d_axis_exact(fm_predicates *p, const double *a, const double *b,
                           const double *c, int axis)
{
    p->counts.other_exact++;
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    const int s = orient2d_expansion(a, b, c, i, j);
    return s != UNDECIDED ? s : orient2d_gmp(p, a, b, c, i, j);
}

/* Whether a, b, c, d have integer coordinates below 2^52 in magnitude and every
 * difference from a is at most 2^16: then orient3d's double evaluation is exact (products
 * at most 2^32, minors 2^33, terms 2^49, their sum below 2^51). */
static int small_integer_tet(const double *a, const double *b, const double *c,
                             const double *d)
{
    const double *const pts[3] = {b, c, d};
    for (int k = 0; k < 3; k++) {
        const double ak = a[k];
        if (!(fabs(ak) < 0x1p52) || ak != (double)(int64_t)ak)
            return 0;
        for (int i = 0; i < 3; i++) {
            const double x = pts[i][k];
            if (!(fabs(x) < 0x1p52) || x != (double)(int64_t)x || !(fabs(x - ak) <= 0x1p16))
                return 0;
        }
    }
    return 1;
}

int fm_orient3d_exact(fm_predicates *p, const double *a, const double *b, const double *c,
                      const double *d)
{
    p->counts.orient3d_exact++;
    if (small_integer_tet(a, b, c, d)) {
        const double bax = b[0] - a[0], bay = b[1] - a[1], baz = b[2] - a[2];
        const double cax = c[0] - a[0], cay = c[1] - a[1], caz = c[2] - a[2];
        const double dax = d[0] - a[0], day = d[1] - a[1], daz = d[2] - a[2];
        const double det = bax * (cay * daz - caz * day) + bay * (caz * dax - cax * daz) +
                           baz * (cax * day - cay * dax);
        return (det > 0) - (det < 0);
    }
    const int s = orient3d_expansion(a, b, c, d);
    return s != UNDECIDED ? s : orient3d_gmp(p, a, b, c, d);
}

/* ---- small integer coordinates -------------------------------------------------------- */

/* Whether the 5 points have integer coordinates below 2^52 in magnitude and every
 * difference from e is at most 2^9. Then insphere's double evaluation is exact: the
 * differences are exact integers, the 2x2 minors at most 2^19, the 3x3 ones below 2^30,
 * the lifts below 2^20, the 4 terms of the determinant at most 2^50 and their partial
 * sums below 2^53. Cubic lattices (the degenerate case the exact path mostly serves)
 * take this way instead of GMP. */
static int small_integer_frame(const double *const pts[4], const double *e)
{
    for (int k = 0; k < 3; k++) {
        const double ek = e[k];
        if (!(fabs(ek) < 0x1p52) || ek != (double)(int64_t)ek)
            return 0;
        for (int i = 0; i < 4; i++) {
            const double x = pts[i][k];
            if (!(fabs(x) < 0x1p52) || x != (double)(int64_t)x || !(fabs(x - ek) <= 0x1p9))
                return 0;
        }
    }
    return 1;
}

/* insphere evaluated in doubles, exact under small_integer_frame (same expression as the
 * filter of predicates.h). */
static int insphere_small_integer(const double *a, const double *b, const double *c,
                                  const double *d, const double *e)
{
    double lift;
    const double det = fm_insphere_det(a, b, c, d, e, &lift);
    return (det > 0) - (det < 0);
}

int fm_insphere_exact(fm_predicates *p, const double *a, const double *b, const double *c,
                      const double *d, const double *e)
{
    p->counts.insphere_exact++;
    const double *const pts[4] = {a, b, c, d};
    if (small_integer_frame(pts, e))
        return insphere_small_integer(a, b, c, d, e);
    return insphere_gmp(p, a, b, c, d, e);
}
