/*
 * expansion.h -- exact arithmetic on floating-point expansions (private to the kernel).
 *
 * An expansion is a sum of doubles stored in increasing order of magnitude, without
 * zeros; its value is the exact sum. The primitives below are error-free transformations:
 * their outputs sum exactly to the exact result of the operation, PROVIDED no operation
 * overflows and every value involved is a multiple of 2^-1074 representable without
 * loss (the caller guarantees this with a magnitude guard on the inputs; see exact.c).
 * With IEEE round-to-nearest-even the outputs are also nonoverlapping (the theory of
 * Priest and of Shewchuk, "Adaptive Precision Floating-Point Arithmetic", 1997), which
 * keeps them short; correctness of a sign read from them does not rely on that property
 * (fm_expansion_sign certifies it, and refuses an infinite or NaN result).
 *
 * Requires -ffp-contract=off: a contracted a*b-c would break the two-product.
 */
#ifndef FM_EXPANSION_H
#define FM_EXPANSION_H

#include <float.h>
#include <math.h>

/* s + e = a + b exactly (Knuth's branch-free two-sum; no magnitude precondition). */
static inline void fm_two_sum(double a, double b, double *s, double *e)
{
    const double x = a + b;
    const double bv = x - a;
    const double av = x - bv;
    *e = (a - av) + (b - bv);
    *s = x;
}

#if defined(__FMA__)
/* The hardware fused multiply-add is one correctly rounded operation, so
 * fma(a, b, -fl(a*b)) is the exact rounding error of the product. */
static inline void fm_two_product(double a, double b, double *x, double *y)
{
    const double p = a * b;
    *y = __builtin_fma(a, b, -p);
    *x = p;
}
#define FM_SPLIT_B(b, bhi, blo) ((void)0)
#define FM_TWO_PRODUCT_B(a, b, bhi, blo, x, y) fm_two_product((a), (b), (x), (y))
#else
/* Veltkamp's split: a = hi + lo exactly, each half with at most 26 significant bits,
 * so the four half products below are exact (Dekker's two-product). */
static inline void fm_split(double a, double *hi, double *lo)
{
    const double c = 134217729.0 * a; /* 2^27 + 1 */
    const double big = c - a;
    *hi = c - big;
    *lo = a - *hi;
}

/* x + y = a * b exactly, with b already split into bhi + blo. */
static inline void fm_two_product_split(double a, double b, double bhi, double blo,
                                        double *x, double *y)
{
    double ahi, alo;
    fm_split(a, &ahi, &alo);
    const double p = a * b;
    double t = ahi * bhi - p;
    t = t + ahi * blo;
    t = t + alo * bhi;
    *y = t + alo * blo;
    *x = p;
}

static inline void fm_two_product(double a, double b, double *x, double *y)
{
    double bhi, blo;
    fm_split(b, &bhi, &blo);
    fm_two_product_split(a, b, bhi, blo, x, y);
}
#define FM_SPLIT_B(b, bhi, blo) fm_split((b), &(bhi), &(blo))
#define FM_TWO_PRODUCT_B(a, b, bhi, blo, x, y) fm_two_product_split((a), (b), (bhi), (blo), (x), (y))
#endif

/* h = e + f. Merges the components by magnitude and runs a two-sum chain through them,
 * keeping the non-zero round-off terms. Returns the length of h (at most ne + nf).
 * h must not overlap e or f. Zero elimination is branch-free (a zero is written and then
 * overwritten): the branches would be unpredictable. */
static inline int fm_expansion_sum(int ne, const double *e, int nf, const double *f,
                                   double *h)
{
    int i = 0, j = 0, n = 0;
    if (ne == 0 || nf == 0) { /* a copy; also keeps the compiler's flow analysis simple */
        const double *src = ne ? e : f;
        for (n = 0; n < ne + nf; n++)
            h[n] = src[n];
        return n;
    }
    double q, s, r;
    if (fabs(e[0]) < fabs(f[0]))
        q = e[i++];
    else
        q = f[j++];
    while (i < ne && j < nf) {
        const double a = e[i], b = f[j];
        const int take_e = fabs(a) < fabs(b);
        const double g = take_e ? a : b;
        i += take_e;
        j += 1 - take_e;
        fm_two_sum(q, g, &s, &r);
        h[n] = r;
        n += (r != 0.0);
        q = s;
    }
    for (; i < ne; i++) {
        fm_two_sum(q, e[i], &s, &r);
        h[n] = r;
        n += (r != 0.0);
        q = s;
    }
    for (; j < nf; j++) {
        fm_two_sum(q, f[j], &s, &r);
        h[n] = r;
        n += (r != 0.0);
        q = s;
    }
    h[n] = q;
    n += (q != 0.0);
    return n;
}

/* h = e * b for a double b. Returns the length of h (at most 2 * ne); h must not
 * overlap e. */
static inline int fm_scale_expansion(int ne, const double *e, double b, double *h)
{
    if (ne == 0 || b == 0.0)
        return 0;
    double bhi = 0.0, blo = 0.0;
    FM_SPLIT_B(b, bhi, blo);
    (void)bhi;
    (void)blo;
    int n = 0;
    double q, r;
    FM_TWO_PRODUCT_B(e[0], b, bhi, blo, &q, &r);
    h[n] = r;
    n += (r != 0.0);
    for (int i = 1; i < ne; i++) {
        double hi, lo, s;
        FM_TWO_PRODUCT_B(e[i], b, bhi, blo, &hi, &lo);
        fm_two_sum(q, lo, &s, &r);
        h[n] = r;
        n += (r != 0.0);
        fm_two_sum(hi, s, &q, &r);
        h[n] = r;
        n += (r != 0.0);
    }
    h[n] = q;
    n += (q != 0.0);
    return n;
}

/* Rewrites the expansion h[0..n) in place with the same value and (usually far) fewer
 * components: a sweep from the largest component down gathers each run of components
 * into one double, and a sweep back up re-separates the round-off. Returns the new
 * length. */
static inline int fm_compress(int n, double *h)
{
    if (n <= 1)
        return n;
    int bottom = n - 1;
    double q = h[n - 1];
    for (int i = n - 2; i >= 0; i--) {
        double s, r;
        fm_two_sum(q, h[i], &s, &r);
        /* when r != 0, s is final: keep it and go on from r. bottom > i, so no unread
         * component is overwritten (a store with r == 0 is overwritten later). */
        const int keep = (r != 0.0);
        h[bottom] = s;
        bottom -= keep;
        q = keep ? r : s;
    }
    h[bottom] = q;
    int top = 0;
    for (int i = bottom + 1; i < n; i++) {
        double s, r;
        fm_two_sum(h[i], q, &s, &r);
        h[top] = r; /* top < i */
        top += (r != 0.0);
        q = s;
    }
    h[top] = q;
    top += (q != 0.0);
    return top;
}

/* The sign of the expansion h[0..n) (-1, 0, +1), or 2 when its largest component does
 * not provably dominate the others (never expected for the outputs above; the caller
 * then decides another way). The sum of the smaller magnitudes is computed with a
 * relative margin far above its rounding error, and is exact when subnormal. */
static inline int fm_expansion_sign(int n, const double *h)
{
    if (n == 0)
        return 0;
    double rest = 0.0;
    for (int i = 0; i < n - 1; i++)
        rest += fabs(h[i]);
    const double top = h[n - 1];
    if (rest * (1.0 + 0x1p-30) < fabs(top) && fabs(top) <= DBL_MAX) /* NaN/inf: not decided */
        return top > 0.0 ? 1 : -1;
    return 2;
}

#endif /* FM_EXPANSION_H */
