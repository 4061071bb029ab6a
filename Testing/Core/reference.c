/* reference.c -- see reference.h. Deliberately simple and slow. */
#include <gmp.h>
#include <stdio.h>

#include "reference.h"

long ref_failures = 0;

int ref_report(const char *test_name)
{
    if (ref_failures) {
        fprintf(stderr, "%s: %ld check(s) failed\n", test_name, ref_failures);
        return 1;
    }
    printf("%s: all checks passed\n", test_name);
    return 0;
}

/* Sign of the determinant of the n x n rational matrix m (row-major), by Gaussian
 * elimination with exact pivot search; m is destroyed. */
static int det_sign(mpq_t *m, int n)
{
    int sign = 1;
    mpq_t f, t;
    mpq_init(f);
    mpq_init(t);
    for (int col = 0; col < n; col++) {
        int piv = -1;
        for (int r = col; r < n; r++)
            if (mpq_sgn(m[r * n + col]) != 0) {
                piv = r;
                break;
            }
        if (piv < 0) {
            sign = 0;
            break;
        }
        if (piv != col) {
            for (int k = 0; k < n; k++)
                mpq_swap(m[piv * n + k], m[col * n + k]);
            sign = -sign;
        }
        if (mpq_sgn(m[col * n + col]) < 0)
            sign = -sign;
        for (int r = col + 1; r < n; r++) {
            if (mpq_sgn(m[r * n + col]) == 0)
                continue;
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

/* Sign of det of rows [p_i, 1] (n = 4 points of 3 coordinates, or with a lift column). */
static int homogeneous_sign(const double *const *pts, int npts, int lift)
{
    int n = npts; /* 4 + lift columns... matrix is n x n with n = 3 + lift + 1 */
    mpq_t m[25], t;
    mpq_init(t);
    for (int i = 0; i < n * n; i++)
        mpq_init(m[i]);
    for (int r = 0; r < n; r++) {
        int c = 0;
        for (int k = 0; k < 3; k++)
            mpq_set_d(m[r * n + c++], pts[r][k]);
        if (lift) {
            mpq_set_ui(m[r * n + c], 0, 1);
            for (int k = 0; k < 3; k++) {
                mpq_mul(t, m[r * n + k], m[r * n + k]);
                mpq_add(m[r * n + c], m[r * n + c], t);
            }
            c++;
        }
        mpq_set_ui(m[r * n + c], 1, 1);
    }
    int s = det_sign(m, n);
    for (int i = 0; i < n * n; i++)
        mpq_clear(m[i]);
    mpq_clear(t);
    return s;
}

int ref_orient3d(const double *a, const double *b, const double *c, const double *d)
{
    /* det[[a,1],[b,1],[c,1],[d,1]] = -det[b-a; c-a; d-a] */
    const double *p[4] = {a, b, c, d};
    return -homogeneous_sign(p, 4, 0);
}

int ref_insphere(const double *a, const double *b, const double *c, const double *d,
                 const double *e)
{
    const double *p[5] = {a, b, c, d, e};
    return -homogeneous_sign(p, 5, 1);
}

int ref_insphere_perturbed(const double *a, const double *b, const double *c,
                           const double *d, const double *e, const int64_t ids[5])
{
    int s = ref_insphere(a, b, c, d, e);
    if (s)
        return s;
    /* d/d(delta_i) of -det5 = -(cofactor of the lift entry of row i)
     *   = -(-1)^(i+4) det of the 4x4 [x y z 1] of the other rows (0-based i, column 3). */
    const double *p[5] = {a, b, c, d, e};
    int used[5] = {0};
    for (int round = 0; round < 5; round++) {
        int best = -1;
        for (int i = 0; i < 5; i++)
            if (!used[i] && (best < 0 || ids[i] > ids[best]))
                best = i;
        used[best] = 1;
        const double *o[4];
        int n = 0;
        for (int k = 0; k < 5; k++)
            if (k != best)
                o[n++] = p[k];
        int minor = homogeneous_sign(o, 4, 0);
        int cof = ((best + 3) % 2 == 0) ? minor : -minor;
        if (cof)
            return -cof;
    }
    return 0;
}

int ref_orient2d_axis(const double *a, const double *b, const double *c, int axis)
{
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    mpq_t m[9];
    for (int k = 0; k < 9; k++)
        mpq_init(m[k]);
    const double *p[3] = {a, b, c};
    for (int r = 0; r < 3; r++) {
        mpq_set_d(m[r * 3], p[r][i]);
        mpq_set_d(m[r * 3 + 1], p[r][j]);
        mpq_set_ui(m[r * 3 + 2], 1, 1);
    }
    int s = det_sign(m, 3);
    for (int k = 0; k < 9; k++)
        mpq_clear(m[k]);
    return s;
}

double ref_tet_volume6(const double *a, const double *b, const double *c, const double *d)
{
    mpq_t u[9], t, r;
    mpq_init(t);
    mpq_init(r);
    const double *q[3] = {b, c, d};
    for (int k = 0; k < 9; k++)
        mpq_init(u[k]);
    for (int row = 0; row < 3; row++)
        for (int k = 0; k < 3; k++) {
            mpq_set_d(u[row * 3 + k], q[row][k]);
            mpq_set_d(t, a[k]);
            mpq_sub(u[row * 3 + k], u[row * 3 + k], t);
        }
    /* rule of Sarrus */
    static const int P[6][3] = {{0, 4, 8}, {1, 5, 6}, {2, 3, 7}, {2, 4, 6}, {0, 5, 7}, {1, 3, 8}};
    mpq_set_ui(r, 0, 1);
    for (int k = 0; k < 6; k++) {
        mpq_mul(t, u[P[k][0]], u[P[k][1]]);
        mpq_mul(t, t, u[P[k][2]]);
        if (k < 3)
            mpq_add(r, r, t);
        else
            mpq_sub(r, r, t);
    }
    double v = mpq_get_d(r);
    for (int k = 0; k < 9; k++)
        mpq_clear(u[k]);
    mpq_clear(t);
    mpq_clear(r);
    return v;
}

uint64_t ref_rand_u64(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double ref_rand_unit(uint64_t *state)
{
    return (double)(ref_rand_u64(state) >> 11) * (1.0 / 9007199254740992.0);
}
