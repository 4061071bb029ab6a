/*
 * exact.c -- the exact path of the predicates: determinants of doubles evaluated with
 * GMP integers.
 *
 * Every double is m * 2^k with an integer m of at most 53 bits. A predicate's
 * determinant is a homogeneous polynomial of its coordinates, so scaling all of them by
 * 2^-E (E the smallest exponent among them) turns them into integers without changing
 * the determinant's sign. Those integers, their differences and products are then exact.
 */
#include <gmp.h>
#include <math.h>
#include <stdlib.h>

#include "kernel/predicates.h"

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

/* The scratch of p, created on first use. GMP itself aborts on exhausted memory, so a
 * failed malloc here is treated the same way GMP would treat it. */
static mpz_t *scratch(fm_predicates *p)
{
    if (!p->scratch) {
        p->scratch = malloc(sizeof *p->scratch);
        if (!p->scratch)
            abort(); /* unreachable in practice: GMP aborts on OOM in the same path */
        for (int i = 0; i < SCRATCH_SIZE; i++)
            mpz_init2(p->scratch->z[i], 256);
    }
    return p->scratch->z;
}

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
    double m = frexp(x, &ex);          /* x = m * 2^ex, 0.5 <= |m| < 1 */
    mpz_set_d(z, ldexp(m, 53));        /* an exact integer of 53 bits */
    long shift = (long)ex - 53 - e;    /* >= 0 by the choice of e */
    mpz_mul_2exp(z, z, (mp_bitcnt_t)shift);
}

int fm_orient2d_axis_exact(fm_predicates *p, const double *a, const double *b,
                           const double *c, int axis)
{
    p->counts.other_exact++;
    mpz_t *z = scratch(p);
    const double *pts[3] = {a, b, c};
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    double sub[3][2] = {{a[i], a[j]}, {b[i], b[j]}, {c[i], c[j]}};
    const double *sp[3] = {sub[0], sub[1], sub[2]};
    (void)pts;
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
    mpz_mul(z[11], z[7], z[8]);
    mpz_sub(z[10], z[10], z[11]);
    return mpz_sgn(z[10]);
}

/* z[out..out+2] = q - r for 3-vectors already scaled into z[qi..], z[ri..]. */
static void sub3(mpz_t *z, int out, int qi, int ri)
{
    for (int k = 0; k < 3; k++)
        mpz_sub(z[out + k], z[qi + k], z[ri + k]);
}

/* z[out] = det of the 3x3 rows z[r0..r0+2], z[r1..], z[r2..]; uses z[tmp], z[tmp+1]. */
static void det3(mpz_t *z, int out, int r0, int r1, int r2, int tmp)
{
    mpz_t *t0 = &z[tmp], *t1 = &z[tmp + 1];
    /* r0.x * (r1.y r2.z - r1.z r2.y) */
    mpz_mul(*t0, z[r1 + 1], z[r2 + 2]);
    mpz_submul(*t0, z[r1 + 2], z[r2 + 1]);
    mpz_mul(z[out], z[r0], *t0);
    /* - r0.y * (r1.x r2.z - r1.z r2.x) */
    mpz_mul(*t0, z[r1], z[r2 + 2]);
    mpz_submul(*t0, z[r1 + 2], z[r2]);
    mpz_submul(z[out], z[r0 + 1], *t0);
    /* + r0.z * (r1.x r2.y - r1.y r2.x) */
    mpz_mul(*t1, z[r1], z[r2 + 1]);
    mpz_submul(*t1, z[r1 + 1], z[r2]);
    mpz_addmul(z[out], z[r0 + 2], *t1);
}

int fm_orient3d_exact(fm_predicates *p, const double *a, const double *b, const double *c,
                      const double *d)
{
    p->counts.orient3d_exact++;
    mpz_t *z = scratch(p);
    const double *pts[4] = {a, b, c, d};
    long e = min_exponent(pts, 4, 3);
    for (int k = 0; k < 4; k++)
        for (int m = 0; m < 3; m++)
            set_scaled(z[3 * k + m], pts[k][m], e);
    sub3(z, 12, 3, 0); /* b - a */
    sub3(z, 15, 6, 0); /* c - a */
    sub3(z, 18, 9, 0); /* d - a */
    det3(z, 21, 12, 15, 18, 22);
    return mpz_sgn(z[21]);
}

int fm_insphere_exact(fm_predicates *p, const double *a, const double *b, const double *c,
                      const double *d, const double *e)
{
    p->counts.insphere_exact++;
    mpz_t *z = scratch(p);
    const double *pts[5] = {a, b, c, d, e};
    long ex = min_exponent(pts, 5, 3);
    for (int k = 0; k < 5; k++)
        for (int m = 0; m < 3; m++)
            set_scaled(z[3 * k + m], pts[k][m], ex);
    /* rows 15.., 18.., 21.., 24..: a-e, b-e, c-e, d-e; lifts in 27..30 */
    for (int k = 0; k < 4; k++) {
        sub3(z, 15 + 3 * k, 3 * k, 12);
        int r = 15 + 3 * k;
        mpz_mul(z[27 + k], z[r], z[r]);
        mpz_addmul(z[27 + k], z[r + 1], z[r + 1]);
        mpz_addmul(z[27 + k], z[r + 2], z[r + 2]);
    }
    /* det [[a-e, la],[b-e, lb],[c-e, lc],[d-e, ld]] by expansion along the lift column:
     * sum_k (-1)^(k+4) l_k * det3(other rows). Ours is minus that determinant. */
    const int rows[4] = {15, 18, 21, 24};
    mpz_set_ui(z[31], 0);
    for (int k = 0; k < 4; k++) {
        int o[3], n = 0;
        for (int m = 0; m < 4; m++)
            if (m != k)
                o[n++] = rows[m];
        det3(z, 32, o[0], o[1], o[2], 33);
        mpz_mul(z[35], z[32], z[27 + k]);
        /* 0-based k: sign (-1)^(k+3) for the 4th column */
        if ((k + 3) % 2 == 0)
            mpz_add(z[31], z[31], z[35]);
        else
            mpz_sub(z[31], z[31], z[35]);
    }
    return -mpz_sgn(z[31]);
}
