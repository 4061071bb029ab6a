/* support_pred_reference.c -- see support_pred_reference.h. Slow and simple on purpose. */
#include <gmp.h>
#include <math.h>

#include "support_pred_reference.h"

/* Sign of the determinant of the n x n rational matrix m (row-major, destroyed). */
static int sref_det_sign(mpq_t *m, int n)
{
    int sign = 1;
    mpq_t f, t;
    mpq_init(f);
    mpq_init(t);
    for (int col = 0; col < n && sign != 0; col++) {
        int piv = col;
        while (piv < n && mpq_sgn(m[piv * n + col]) == 0)
            piv++;
        if (piv == n) {
            sign = 0;
            break;
        }
        if (piv != col) {
            for (int k = 0; k < n; k++)
                mpq_swap(m[piv * n + k], m[col * n + k]);
            sign = -sign;
        }
        sign *= mpq_sgn(m[col * n + col]);
        for (int r = col + 1; r < n; r++) {
            mpq_div(f, m[r * n + col], m[col * n + col]);
            for (int k = col; k < n; k++) {
                mpq_mul(t, f, m[col * n + k]);
                mpq_sub(m[r * n + k], m[r * n + k], t);
            }
        }
    }
    mpq_clear(f);
    mpq_clear(t);
    return sign;
}

/* K such that eps = 2^-K makes the concrete perturbation decide like the symbolic one.
 * With all coordinates multiples of 2^E (E <= 0) and below 2^L in magnitude (L >= 0):
 * a non-zero unperturbed det5 is at least 2^(5E), a non-zero cofactor of a lift entry
 * (a 4x4 [x y z 1] determinant) is at least 2^(3E) and at most 24 * 2^(3L). So
 * K = 3L + 10 - 5E makes the first non-zero term dominate the sum of all later ones. */
long sref_lift_exponent(const double *const *pts, int n)
{
    long e = 0, l = 0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) {
            double x = pts[i][k];
            if (x == 0.0)
                continue;
            int ex;
            frexp(x, &ex);
            if ((long)ex - 53 < e)
                e = (long)ex - 53;
            if (ex > l)
                l = ex;
        }
    return 3 * l + 10 - 5 * e;
}

int sref_insphere_lifted(const double *const pts[5], const int ranks[5], long K)
{
    if (K <= 0)
        K = sref_lift_exponent(pts, 5);
    mpq_t m[25], t;
    mpq_init(t);
    for (int i = 0; i < 25; i++)
        mpq_init(m[i]);
    for (int r = 0; r < 5; r++) {
        mpq_t *row = &m[r * 5];
        for (int k = 0; k < 3; k++) {
            mpq_set_d(row[k], pts[r][k]);
            mpq_mul(t, row[k], row[k]);
            mpq_add(row[3], row[3], t);
        }
        /* + 2^(-K * rank) */
        mpz_set_ui(mpq_numref(t), 1);
        mpz_set_ui(mpq_denref(t), 1);
        mpz_mul_2exp(mpq_denref(t), mpq_denref(t), (mp_bitcnt_t)(K * ranks[r]));
        mpq_add(row[3], row[3], t);
        mpq_set_ui(row[4], 1, 1);
    }
    int s = -sref_det_sign(m, 5);
    for (int i = 0; i < 25; i++)
        mpq_clear(m[i]);
    mpq_clear(t);
    return s;
}

int sref_insphere_lifted_ids(const double *a, const double *b, const double *c,
                             const double *d, const double *e, const int64_t ids[5])
{
    const double *pts[5] = {a, b, c, d, e};
    int ranks[5];
    for (int i = 0; i < 5; i++) {
        ranks[i] = 1;
        for (int j = 0; j < 5; j++)
            if (ids[j] > ids[i])
                ranks[i]++;
    }
    return sref_insphere_lifted(pts, ranks, 0);
}

/* ---- segment / triangle by construction ----------------------------------------- */

typedef struct {
    mpq_t x[3];
} qvec;

static void qv_init_d(qvec *v, const double *p)
{
    for (int k = 0; k < 3; k++) {
        mpq_init(v->x[k]);
        mpq_set_d(v->x[k], p[k]);
    }
}

static void qv_init(qvec *v)
{
    for (int k = 0; k < 3; k++)
        mpq_init(v->x[k]);
}

static void qv_clear(qvec *v)
{
    for (int k = 0; k < 3; k++)
        mpq_clear(v->x[k]);
}

static void qv_sub(qvec *r, const qvec *u, const qvec *v)
{
    for (int k = 0; k < 3; k++)
        mpq_sub(r->x[k], u->x[k], v->x[k]);
}

/* out = det[u; v; w] */
static void q_det3(mpq_t out, const qvec *u, const qvec *v, const qvec *w)
{
    mpq_t t, s;
    mpq_init(t);
    mpq_init(s);
    mpq_set_ui(out, 0, 1);
    for (int k = 0; k < 3; k++) {
        int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        mpq_mul(t, v->x[k1], w->x[k2]);
        mpq_mul(s, v->x[k2], w->x[k1]);
        mpq_sub(t, t, s);
        mpq_mul(t, t, u->x[k]);
        mpq_add(out, out, t);
    }
    mpq_clear(t);
    mpq_clear(s);
}

/* out = (u - w) x (v - w) . e_axis, i.e. the 2D orientation of uvw dropping `axis`. */
static void q_area(mpq_t out, const qvec *u, const qvec *v, const qvec *w, int axis)
{
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    mpq_t a, b, t;
    mpq_inits(a, b, t, NULL);
    mpq_sub(a, u->x[i], w->x[i]);
    mpq_sub(b, v->x[j], w->x[j]);
    mpq_mul(out, a, b);
    mpq_sub(a, u->x[j], w->x[j]);
    mpq_sub(b, v->x[i], w->x[i]);
    mpq_mul(t, a, b);
    mpq_sub(out, out, t);
    mpq_clears(a, b, t, NULL);
}

/* The segment p + t (q - p), t in [0,1], clipped against the closed triangle abc in the
 * projection `axis` (all five points coplanar): whether something remains. */
static int clip_coplanar(const qvec *p, const qvec *q, const qvec *tri[3], int axis, int orient)
{
    mpq_t lo, hi, fp, fq, r, den;
    mpq_inits(lo, hi, fp, fq, r, den, NULL);
    mpq_set_ui(lo, 0, 1);
    mpq_set_ui(hi, 1, 1);
    int empty = 0;
    for (int k = 0; k < 3 && !empty; k++) {
        const qvec *u = tri[k], *v = tri[(k + 1) % 3];
        q_area(fp, u, v, p, axis); /* >= 0 (times orient) on the triangle's side */
        q_area(fq, u, v, q, axis);
        if (orient < 0) {
            mpq_neg(fp, fp);
            mpq_neg(fq, fq);
        }
        int sp = mpq_sgn(fp), sq = mpq_sgn(fq);
        if (sp < 0 && sq < 0) {
            empty = 1;
        } else if (sp < 0 || sq < 0) {
            mpq_sub(den, fp, fq);
            mpq_div(r, fp, den); /* where the edge line is crossed */
            if (sp < 0) {
                if (mpq_cmp(r, lo) > 0)
                    mpq_set(lo, r);
            } else if (mpq_cmp(r, hi) < 0) {
                mpq_set(hi, r);
            }
        }
    }
    int meet = !empty && mpq_cmp(lo, hi) <= 0;
    mpq_clears(lo, hi, fp, fq, r, den, NULL);
    return meet;
}

int sref_segment_triangle(const double *pd, const double *qd, const double *ad,
                          const double *bd, const double *cd)
{
    if (pd[0] == qd[0] && pd[1] == qd[1] && pd[2] == qd[2])
        return -1;
    qvec p, q, a, b, c, ba, ca, pa, qa, x;
    qv_init_d(&p, pd);
    qv_init_d(&q, qd);
    qv_init_d(&a, ad);
    qv_init_d(&b, bd);
    qv_init_d(&c, cd);
    qv_init(&ba);
    qv_init(&ca);
    qv_init(&pa);
    qv_init(&qa);
    qv_init(&x);
    mpq_t vp, vq, t, w[3], tri_area, tmp;
    mpq_inits(vp, vq, t, w[0], w[1], w[2], tri_area, tmp, NULL);
    int result;

    /* an axis along which the triangle's normal is not zero */
    int axis = -1, orient = 0;
    for (int k = 0; k < 3 && axis < 0; k++) {
        q_area(tri_area, &a, &b, &c, k);
        if (mpq_sgn(tri_area) != 0) {
            axis = k;
            orient = mpq_sgn(tri_area);
        }
    }
    if (axis < 0) {
        result = -1;
        goto done;
    }
    qv_sub(&ba, &b, &a);
    qv_sub(&ca, &c, &a);
    qv_sub(&pa, &p, &a);
    qv_sub(&qa, &q, &a);
    q_det3(vp, &ba, &ca, &pa);
    q_det3(vq, &ba, &ca, &qa);
    int sp = mpq_sgn(vp), sq = mpq_sgn(vq);
    if (sp * sq > 0) {
        result = 0;
        goto done;
    }
    const qvec *tri[3] = {&a, &b, &c};
    if (sp == 0 && sq == 0) {
        result = clip_coplanar(&p, &q, tri, axis, orient) ? 5 : 0;
        goto done;
    }
    /* x = p + t (q - p) with t = vp / (vp - vq), the point of the line on the plane */
    mpq_sub(t, vp, vq);
    mpq_div(t, vp, t);
    for (int k = 0; k < 3; k++) {
        mpq_sub(tmp, q.x[k], p.x[k]);
        mpq_mul(tmp, tmp, t);
        mpq_add(x.x[k], p.x[k], tmp);
    }
    /* barycentric weights of x (times the triangle's projected area) */
    q_area(w[0], &x, &b, &c, axis);
    q_area(w[1], &a, &x, &c, axis);
    q_area(w[2], &a, &b, &x, axis);
    int zeros = 0, outside = 0;
    for (int k = 0; k < 3; k++) {
        int s = mpq_sgn(w[k]) * orient;
        zeros += s == 0;
        outside |= s < 0;
    }
    if (outside)
        result = 0;
    else if (zeros == 2)
        result = 2;
    else if (zeros == 1)
        result = 3;
    else
        result = (sp == 0 || sq == 0) ? 4 : 1;
done:
    mpq_clears(vp, vq, t, w[0], w[1], w[2], tri_area, tmp, NULL);
    qv_clear(&p);
    qv_clear(&q);
    qv_clear(&a);
    qv_clear(&b);
    qv_clear(&c);
    qv_clear(&ba);
    qv_clear(&ca);
    qv_clear(&pa);
    qv_clear(&qa);
    qv_clear(&x);
    return result;
}
