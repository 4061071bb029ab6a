/*
 * exact.c -- the exact path of the predicates, in two stages.
 *
 * Stage 1: floating-point expansions (expansion.h). The coordinate differences are
 * taken exactly as two-component expansions (two-sum), and the determinant is expanded
 * over them with error-free products and sums, so the final expansion sums exactly to
 * the determinant. That holds when no intermediate overflows and no product loses bits
 * to underflow, which a magnitude guard on the differences ensures (GUARD below); its
 * sign is then read off the largest component, certified by fm_expansion_sign.
 *
 * Stage 2: GMP integers, for inputs outside the guard (and, defensively, for anything
 * stage 1 cannot certify). Every double is m * 2^k with an integer m of at most 53 bits.
 * A predicate's determinant is a homogeneous polynomial of its coordinates, so scaling
 * all of them by 2^-E (E the smallest exponent among them) turns them into integers
 * without changing the determinant's sign. Those integers, their differences and
 * products are then exact.
 */
#include <gmp.h>
#include <math.h>
#include <stdlib.h>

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
 *   insphere  k = 5: L = 160 (1060), U = 190 (990)
 */
#define O2D_LO 0x1p-480
#define O2D_HI 0x1p480
#define O3D_LO 0x1p-300
#define O3D_HI 0x1p300
#define ISP_LO 0x1p-160
#define ISP_HI 0x1p190

/* The value 2 returned by a stage-1 function means "not decided here, use GMP". */
enum { UNDECIDED = 2 };

/* Capacity (doubles) of the running sum of insphere's last stage. Its compressed length
 * cannot exceed the bit span of the values involved (< 2100 bits under the guard), and in
 * practice stays below 20; past the capacity GMP decides. */
enum { ISP_CAP = 1024, ISP_TERM = 384 };

enum { SCRATCH_SIZE = 48 };

struct fm_exact_scratch {
    mpz_t z[SCRATCH_SIZE];
    double sum[2][ISP_CAP + ISP_TERM]; /* insphere's running sum, ping-pong */
    double term[ISP_TERM];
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

/* acc (length *n, in buffer *cur of the ping-pong pair) += sign * e * b. Returns 0 when
 * the capacity would be exceeded. */
static int accumulate(fm_exact_scratch *s, int *cur, int *n, int ne, const double *e,
                      double b)
{
    if (ne == 0 || b == 0.0)
        return 1;
    if (*n + 2 * ne > ISP_CAP + ISP_TERM)
        return 0;
    const int nt = fm_scale_expansion(ne, e, b, s->term);
    double *out = s->sum[1 - *cur];
    *n = fm_expansion_sum(*n, s->sum[*cur], nt, s->term, out);
    if (*n > 64) /* keeps long sums short; short ones are cheaper to carry as they are */
        *n = fm_compress(*n, out);
    *cur = 1 - *cur;
    return *n <= ISP_CAP;
}

static int insphere_expansion(fm_predicates *p, const double *a, const double *b,
                              const double *c, const double *d, const double *e)
{
    const double *pts[4] = {a, b, c, d};
    diff2 r[4][3];
    int ok = 1;
    for (int k = 0; k < 4; k++)
        for (int m = 0; m < 3; m++)
            ok &= take_diff(pts[k][m], e[m], &r[k][m], ISP_LO, ISP_HI);
    if (!ok)
        return UNDECIDED;
    /* xy-minors m[k][l] = rk.x rl.y - rk.y rl.x for k < l */
    double mn[4][4][16];
    int nm[4][4];
    for (int k = 0; k < 4; k++)
        for (int l = k + 1; l < 4; l++)
            nm[k][l] = minor2(&r[k][0], &r[l][1], &r[k][1], &r[l][0], mn[k][l]);
    /* D[k] = det3 of the rows other than k, in order (o0 < o1 < o2), expanded along z:
     * z_o0 m(o1,o2) - z_o1 m(o0,o2) + z_o2 m(o0,o1). */
    double dk[4][192];
    int nd[4];
    for (int k = 0; k < 4; k++) {
        int o[3], q = 0;
        for (int m = 0; m < 4; m++)
            if (m != k)
                o[q++] = m;
        nd[k] = combine3(&r[o[0]][2], nm[o[1]][o[2]], mn[o[1]][o[2]], &r[o[1]][2],
                         nm[o[0]][o[2]], mn[o[0]][o[2]], &r[o[2]][2], nm[o[0]][o[1]],
                         mn[o[0]][o[1]], dk[k]);
    }
    /* Our insphere = sign(la D0 - lb D1 + lc D2 - ld D3), the lifts l = |r|^2. */
    fm_exact_scratch *s = scratch(p);
    int cur = 0, n = 0;
    for (int k = 0; k < 4; k++) {
        if (nd[k] == 0)
            continue;
        double sq[3][8], xy[16], lift[24], tmp[8];
        int ns[3];
        for (int m = 0; m < 3; m++)
            ns[m] = mul_short(r[k][m].n, r[k][m].v, &r[k][m], sq[m], tmp);
        const int nxy = fm_expansion_sum(ns[0], sq[0], ns[1], sq[1], xy);
        const int nl = fm_compress(fm_expansion_sum(nxy, xy, ns[2], sq[2], lift), lift);
        const double sign = (k % 2 == 0) ? 1.0 : -1.0;
        for (int m = 0; m < nl; m++)
            if (!accumulate(s, &cur, &n, nd[k], dk[k], sign * lift[m]))
                return UNDECIDED;
    }
    return fm_expansion_sign(n, s->sum[cur]);
}

/* ---- stage 2: GMP ----------------------------------------------------------------------- */

/* The smallest binary exponent (of the least significant mantissa bit) among n doubles;
 * zeros are ignored. */
static long min_exponent(const double *const *v, int n, int dims)
{
    long e = 0;
    int any = 0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < dims; k++) {
            double x = v[i][k];
            if (x == 0.0)
                continue;
            int ex;
            frexp(x, &ex);
            long lsb = (long)ex - 53;
            if (!any || lsb < e)
                e = lsb;
            any = 1;
        }
    return e;
}

/* z = x * 2^-e exactly (x is a finite double whose mantissa bits all lie at or above 2^e). */
static void set_scaled(mpz_t z, double x, long e)
{
    if (x == 0.0) {
        mpz_set_ui(z, 0);
        return;
    }
    int ex;
    const double m = frexp(x, &ex); /* x = m * 2^ex, 0.5 <= |m| < 1 */
    mpz_set_si(z, (long)ldexp(m, 53)); /* an exact integer of 53 bits (long has 64) */
    const long shift = (long)ex - 53 - e; /* >= 0 by the choice of e */
    mpz_mul_2exp(z, z, (mp_bitcnt_t)shift);
}

_Static_assert(sizeof(long) >= 8, "set_scaled keeps a 53-bit mantissa in a long");

static int orient2d_gmp(fm_predicates *p, const double *a, const double *b,
                        const double *c, int i, int j)
{
    mpz_t *z = scratch(p)->z;
    double sub[3][2] = {{a[i], a[j]}, {b[i], b[j]}, {c[i], c[j]}};
    const double *sp[3] = {sub[0], sub[1], sub[2]};
    long e = min_exponent(sp, 3, 2);
    /* z0..z5 = a, b, c (2 coordinates each) */
    for (int k = 0; k < 3; k++) {
        set_scaled(z[2 * k], sub[k][0], e);
        set_scaled(z[2 * k + 1], sub[k][1], e);
    }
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
    long e = min_exponent(pts, 4, 3);
    for (int k = 0; k < 4; k++)
        for (int m = 0; m < 3; m++)
            set_scaled(z[3 * k + m], pts[k][m], e);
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
    long ex = min_exponent(pts, 5, 3);
    for (int k = 0; k < 5; k++)
        for (int m = 0; m < 3; m++)
            set_scaled(z[3 * k + m], pts[k][m], ex);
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

int fm_orient3d_exact(fm_predicates *p, const double *a, const double *b, const double *c,
                      const double *d)
{
    p->counts.orient3d_exact++;
    const int s = orient3d_expansion(a, b, c, d);
    return s != UNDECIDED ? s : orient3d_gmp(p, a, b, c, d);
}

int fm_insphere_exact(fm_predicates *p, const double *a, const double *b, const double *c,
                      const double *d, const double *e)
{
    p->counts.insphere_exact++;
    const int s = insphere_expansion(p, a, b, c, d, e);
    return s != UNDECIDED ? s : insphere_gmp(p, a, b, c, d, e);
}
