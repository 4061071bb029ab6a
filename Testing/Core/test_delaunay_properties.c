/*
 * test_delaunay_properties.c -- the Delaunay tetrahedralization of uniform, clustered,
 * spherical-shell and cubic-lattice point sets (the lattice is entirely cospherical),
 * checked against properties computed here independently of the kernel:
 *   - every tet positively oriented (exact, reference predicate);
 *   - neighbours symmetric; every face shared by two tets or on the hull;
 *   - the hull faces bound a convex set that contains every point (so the union of the
 *     tets is the convex hull, and its volume is the hull's);
 *   - every point is a vertex, except reported duplicates, which coincide with their twin;
 *   - the local empty-sphere test on every interior face with the reference perturbed
 *     insphere (same perturbation convention);
 *   - the same input gives the same output bit for bit.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "reference.h"

typedef struct {
    int32_t v[3];
    int64_t tet;
    int face;
} face_rec;

static int cmp_face(const void *a, const void *b)
{
    const face_rec *x = a, *y = b;
    for (int i = 0; i < 3; i++)
        if (x->v[i] != y->v[i])
            return x->v[i] < y->v[i] ? -1 : 1;
    return 0;
}

static void sort3(int32_t *v)
{
    for (int i = 1; i < 3; i++)
        for (int j = i; j > 0 && v[j] < v[j - 1]; j--) {
            int32_t t = v[j];
            v[j] = v[j - 1];
            v[j - 1] = t;
        }
}

/* A deliberately loose double-precision shortcut for the reference predicates: it answers
 * only when the determinant exceeds 1e-9 of its permanent (a margin many orders of
 * magnitude above the rounding error), and otherwise asks the exact reference. */
static int orient_checked(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = d[k] - a[k];
    }
    double t1 = u[0] * (v[1] * w[2] - v[2] * w[1]), t2 = u[1] * (v[2] * w[0] - v[0] * w[2]),
           t3 = u[2] * (v[0] * w[1] - v[1] * w[0]);
    double det = t1 + t2 + t3;
    double perm = fabs(u[0]) * (fabs(v[1] * w[2]) + fabs(v[2] * w[1])) +
                  fabs(u[1]) * (fabs(v[2] * w[0]) + fabs(v[0] * w[2])) +
                  fabs(u[2]) * (fabs(v[0] * w[1]) + fabs(v[1] * w[0]));
    if (fabs(det) > 1e-9 * perm)
        return det > 0 ? 1 : -1;
    return ref_orient3d(a, b, c, d);
}

static int insphere_checked(const double *a, const double *b, const double *c, const double *d,
                            const double *e, const int64_t ids[5])
{
    const double *p[4] = {a, b, c, d};
    double m[4][4], perm = 0;
    for (int i = 0; i < 4; i++) {
        double l = 0;
        for (int k = 0; k < 3; k++) {
            m[i][k] = p[i][k] - e[k];
            l += m[i][k] * m[i][k];
        }
        m[i][3] = l;
    }
    /* 4x4 determinant by cofactors along the lift column */
    double det = 0;
    for (int i = 0; i < 4; i++) {
        int r[3], n = 0;
        for (int j = 0; j < 4; j++)
            if (j != i)
                r[n++] = j;
        double minor = m[r[0]][0] * (m[r[1]][1] * m[r[2]][2] - m[r[1]][2] * m[r[2]][1]) -
                       m[r[0]][1] * (m[r[1]][0] * m[r[2]][2] - m[r[1]][2] * m[r[2]][0]) +
                       m[r[0]][2] * (m[r[1]][0] * m[r[2]][1] - m[r[1]][1] * m[r[2]][0]);
        double pm = fabs(m[r[0]][0]) * (fabs(m[r[1]][1] * m[r[2]][2]) + fabs(m[r[1]][2] * m[r[2]][1])) +
                    fabs(m[r[0]][1]) * (fabs(m[r[1]][0] * m[r[2]][2]) + fabs(m[r[1]][2] * m[r[2]][0])) +
                    fabs(m[r[0]][2]) * (fabs(m[r[1]][0] * m[r[2]][1]) + fabs(m[r[1]][1] * m[r[2]][0]));
        det += ((i + 3) % 2 == 0 ? 1 : -1) * m[i][3] * minor;
        perm += m[i][3] * pm;
    }
    if (fabs(det) > 1e-9 * perm)
        return det > 0 ? -1 : 1; /* ours is minus this determinant */
    return ref_insphere_perturbed(a, b, c, d, e, ids);
}

static void check_set(const char *name, const double *xyz, int64_t n, double known_volume)
{
    fm_delaunay *d = NULL;
    fm_error err;
    fm_status s = fm_delaunay_create(xyz, n, NULL, &d, &err);
    CHECK(s == FM_OK);
    if (s != FM_OK) {
        fprintf(stderr, "%s: %s\n", name, err.message);
        return;
    }
    int64_t nt = fm_delaunay_num_tets(d);
    int32_t *tv = malloc((size_t)nt * 4 * sizeof *tv);
    int64_t *tn = malloc((size_t)nt * 4 * sizeof *tn);
    for (int64_t t = 0; t < nt; t++)
        fm_delaunay_tet(d, t, &tv[4 * t], &tn[4 * t]);

    /* orientation and volume */
    long negative = 0, bad_index = 0;
    double volume = 0.0, comp = 0.0;
    for (int64_t t = 0; t < nt; t++) {
        const int32_t *v = &tv[4 * t];
        int ok = 1;
        for (int i = 0; i < 4; i++)
            if (v[i] < 0 || v[i] >= n)
                ok = 0;
        if (!ok) {
            bad_index++;
            continue;
        }
        if (orient_checked(&xyz[3 * v[0]], &xyz[3 * v[1]], &xyz[3 * v[2]], &xyz[3 * v[3]]) <= 0)
            negative++;
        /* Kahan sum of exact-rounded volumes */
        double y = ref_tet_volume6(&xyz[3 * v[0]], &xyz[3 * v[1]], &xyz[3 * v[2]],
                                   &xyz[3 * v[3]]) / 6.0 - comp;
        double s2 = volume + y;
        comp = (s2 - volume) - y;
        volume = s2;
    }
    CHECK(bad_index == 0);
    CHECK(negative == 0);

    /* faces: shared by two tets (neighbours symmetric) or hull */
    face_rec *f = malloc((size_t)nt * 4 * sizeof *f);
    for (int64_t t = 0; t < nt; t++)
        for (int i = 0; i < 4; i++) {
            face_rec *r = &f[4 * t + i];
            int c = 0;
            for (int k = 0; k < 4; k++)
                if (k != i)
                    r->v[c++] = tv[4 * t + k];
            sort3(r->v);
            r->tet = t;
            r->face = i;
        }
    qsort(f, (size_t)nt * 4, sizeof *f, cmp_face);
    long over_shared = 0, asym = 0, hull_mismatch = 0, hull_faces = 0, not_empty = 0;
    int64_t nf = nt * 4;
    for (int64_t i = 0; i < nf;) {
        int64_t j = i + 1;
        while (j < nf && cmp_face(&f[i], &f[j]) == 0)
            j++;
        if (j - i > 2)
            over_shared++;
        else if (j - i == 2) {
            int64_t a = f[i].tet, b = f[i + 1].tet;
            if (tn[4 * a + f[i].face] != b || tn[4 * b + f[i + 1].face] != a)
                asym++;
            /* local empty sphere: the apex of b is not inside a's perturbed sphere */
            const int32_t *va = &tv[4 * a];
            int32_t apex = tv[4 * b + f[i + 1].face];
            const int64_t ids[5] = {va[0], va[1], va[2], va[3], apex};
            if (insphere_checked(&xyz[3 * va[0]], &xyz[3 * va[1]], &xyz[3 * va[2]],
                                 &xyz[3 * va[3]], &xyz[3 * apex], ids) >= 0) {
                if (not_empty < 3)
                    fprintf(stderr, "%s: face %lld-%lld: apex %d inside tet %d %d %d %d "
                            "(plain insphere %d)\n", name, (long long)a, (long long)b, apex,
                            va[0], va[1], va[2], va[3],
                            ref_insphere(&xyz[3 * va[0]], &xyz[3 * va[1]], &xyz[3 * va[2]],
                                         &xyz[3 * va[3]], &xyz[3 * apex]));
                not_empty++;
            }
        } else {
            hull_faces++;
            if (tn[4 * f[i].tet + f[i].face] != -1)
                hull_mismatch++;
        }
        i = j;
    }
    CHECK(over_shared == 0);
    CHECK(asym == 0);
    CHECK(hull_mismatch == 0);
    CHECK(not_empty == 0);

    /* hull faces: every point on the inner side (convexity and containment) */
    long outside = 0;
    for (int64_t t = 0; t < nt; t++)
        for (int i = 0; i < 4; i++) {
            if (tn[4 * t + i] != -1)
                continue;
            /* face opposite i, oriented so that vertex i is on its positive side */
            const double *q[4];
            for (int k = 0; k < 4; k++)
                q[k] = &xyz[3 * tv[4 * t + k]];
            for (int64_t p = 0; p < n; p++) {
                const double *saved = q[i];
                q[i] = &xyz[3 * p];
                if (orient_checked(q[0], q[1], q[2], q[3]) < 0)
                    outside++;
                q[i] = saved;
            }
        }
    CHECK(outside == 0);

    /* every point a vertex, or a duplicate of one */
    char *used = calloc((size_t)n, 1);
    for (int64_t t = 0; t < nt * 4; t++)
        if (tv[t] >= 0 && tv[t] < n)
            used[tv[t]] = 1;
    long missing = 0, wrong_dup = 0, ndup = 0;
    for (int64_t i = 0; i < n; i++) {
        int64_t j = fm_delaunay_duplicate_of(d, i);
        if (j == i) {
            if (!used[i])
                missing++;
        } else {
            ndup++;
            if (j < 0 || j >= n || !used[j] || used[i] || memcmp(&xyz[3 * i], &xyz[3 * j], 24))
                wrong_dup++;
        }
    }
    CHECK(missing == 0);
    CHECK(wrong_dup == 0);
    CHECK(ndup == fm_delaunay_num_duplicates(d));
    if (known_volume > 0)
        CHECK(fabs(volume - known_volume) <= 1e-12 * known_volume);

    /* determinism: a second run gives identical arrays */
    fm_delaunay *d2 = NULL;
    CHECK(fm_delaunay_create(xyz, n, NULL, &d2, &err) == FM_OK);
    int identical = d2 && fm_delaunay_num_tets(d2) == nt;
    for (int64_t t = 0; identical && t < nt; t++) {
        int32_t v[4];
        int64_t nb[4];
        fm_delaunay_tet(d2, t, v, nb);
        identical = !memcmp(v, &tv[4 * t], sizeof v) && !memcmp(nb, &tn[4 * t], sizeof nb);
    }
    CHECK(identical);
    fm_predicate_counts pc;
    fm_delaunay_predicate_counts(d, &pc);
    printf("%-16s points %7lld tets %8lld hull faces %6ld duplicates %ld volume %.15g "
           "exact orient3d %llu/%llu insphere %llu/%llu perturbed %llu\n",
           name, (long long)n, (long long)nt, hull_faces, ndup, volume,
           (unsigned long long)pc.orient3d_exact, (unsigned long long)pc.orient3d_calls,
           (unsigned long long)pc.insphere_exact, (unsigned long long)pc.insphere_calls,
           (unsigned long long)pc.perturbed);
    fm_delaunay_free(d2);
    fm_delaunay_free(d);
    free(used);
    free(f);
    free(tv);
    free(tn);
}

int main(void)
{
    uint64_t seed = 12345;
    enum { N = 4000 };
    double *xyz = malloc((size_t)(N + 8) * 3 * sizeof *xyz);

    /* uniform in the unit cube, with its 8 corners: hull volume exactly 1 */
    for (int i = 0; i < 8; i++)
        for (int k = 0; k < 3; k++)
            xyz[3 * i + k] = (i >> k) & 1;
    for (int i = 8; i < N + 8; i++)
        for (int k = 0; k < 3; k++)
            xyz[3 * i + k] = ref_rand_unit(&seed);
    check_set("uniform", xyz, N + 8, 1.0);

    /* clustered: 10 tight gaussian-ish clusters, plus duplicates of a few points */
    for (int i = 0; i < N; i++) {
        int c = i % 10;
        for (int k = 0; k < 3; k++) {
            double centre = (double)((c * 37 + k * 11) % 10) / 10.0;
            double r = (ref_rand_unit(&seed) + ref_rand_unit(&seed) + ref_rand_unit(&seed) -
                        1.5) * 1e-3;
            xyz[3 * i + k] = centre + r;
        }
    }
    for (int i = 0; i < 20; i++)
        memcpy(&xyz[3 * (N - 1 - i)], &xyz[3 * (i * 7)], 24);
    check_set("clustered+dups", xyz, N, 0.0);

    /* spherical shell: points on the unit sphere (rounded) */
    for (int i = 0; i < N; i++) {
        double u = 2 * ref_rand_unit(&seed) - 1, phi = 6.283185307179586 * ref_rand_unit(&seed);
        double r = sqrt(1 - u * u);
        xyz[3 * i] = r * cos(phi);
        xyz[3 * i + 1] = r * sin(phi);
        xyz[3 * i + 2] = u;
    }
    check_set("sphere", xyz, N, 0.0);

    /* cubic lattice 15^3: every cube's 8 corners cospherical; hull volume 14^3 * h^3 */
    int L = 15, n = 0;
    double h = 0.1;
    double *lat = malloc((size_t)L * L * L * 3 * sizeof *lat);
    for (int i = 0; i < L; i++)
        for (int j = 0; j < L; j++)
            for (int k = 0; k < L; k++) {
                lat[3 * n] = i;
                lat[3 * n + 1] = j;
                lat[3 * n + 2] = k;
                n++;
            }
    check_set("lattice-int", lat, n, (double)(L - 1) * (L - 1) * (L - 1));
    for (int i = 0; i < 3 * n; i++)
        lat[i] *= h; /* rounded coordinates: nearly but not always exactly cospherical */
    check_set("lattice-0.1", lat, n, 0.0);
    free(lat);
    free(xyz);
    return ref_report("test_delaunay_properties");
}
