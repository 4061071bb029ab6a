/*
 * test_improve_boundary_splits.c -- Steiner points that the improvement puts on
 * constrained edges and faces, on the two classes where interior operations are not
 * enough: a box of large triangles around fine dangling sheets (Data/box_fine_sheets.vtp,
 * at 20 / 150 degrees) and CAD-like solids with needle triangles and a thin slot or
 * graded slivers (Data/cad_needle_slot.vtp at the defaults, Data/graded_extrusion.vtp at
 * 15 / 160 degrees), through the public API. Per model, independently of the mesher:
 *   - splits happen: the result has more FACE and EDGE points with the improvement than
 *     without (nothing else in the improvement adds such points);
 *   - the independent checker (support_mesh_check.h): exact validity, conformity, every
 *     constrained triangle a face and on its input face, region volumes;
 *   - every FACE / EDGE point lies on its recorded input face / input edge (exact rational
 *     distance from the written doubles, in ulps of its largest coordinate; the points the
 *     improvement adds are projected from the recorded input corners like moved ones);
 *   - the bad tets recounted here (dihedral angles in long double) are the statistics'
 *     bad_after, and where the improvement reaches it there is no unforced bad tet: on the
 *     box none is bad at all (it has no sharp input feature at 20 degrees), on the graded
 *     extrusion every bad tet has a cause (the causes' truth is test_forced_certificates').
 */
#include <gmp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "model/model.h"
#include "reference.h"
#include "support_mesh_check.h"
#include "support_vtp_reader.h"

#ifndef FRAGMESH_DATA_DIR
#define FRAGMESH_DATA_DIR "Data"
#endif

/* The bound of test_improve_point_constraints (its comment gives the reasoning). */
#define MAX_ULPS 4.0

static double ulp_of(const double *p)
{
    const double m = fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
    return m > 0 ? nextafter(m, INFINITY) - m : 4.9406564584124654e-324;
}

/* |n . (p - a)| / |n| for n = (b - a) x (c - a) when line is 0, |(b - a) x (p - a)| /
 * |b - a| when it is 1; the vectors exact (mpq), the result rounded at the end. */
static double distance(const double *a, const double *b, const double *c, const double *p,
                       int line)
{
    mpq_t u[3], w[3], x[3], t, s;
    for (int k = 0; k < 3; k++) {
        mpq_inits(u[k], w[k], x[k], NULL);
        mpq_set_d(u[k], b[k]);
        mpq_set_d(w[k], line ? p[k] : c[k]);
        mpq_set_d(x[k], p[k]);
    }
    mpq_inits(t, s, NULL);
    for (int k = 0; k < 3; k++) {
        mpq_set_d(t, a[k]);
        mpq_sub(u[k], u[k], t);
        mpq_sub(w[k], w[k], t);
        mpq_sub(x[k], x[k], t);
    }
    double n[3], ud[3];
    for (int k = 0; k < 3; k++) { /* n = u x w */
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        mpq_mul(t, u[i], w[j]);
        mpq_mul(s, u[j], w[i]);
        mpq_sub(t, t, s);
        n[k] = mpq_get_d(t);
        ud[k] = mpq_get_d(u[k]);
    }
    double d;
    if (line) {
        d = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) /
            sqrt(ud[0] * ud[0] + ud[1] * ud[1] + ud[2] * ud[2]);
    } else { /* n . x exactly */
        mpq_t dot;
        mpq_init(dot);
        for (int k = 0; k < 3; k++) {
            const int i = (k + 1) % 3, j = (k + 2) % 3;
            mpq_mul(t, u[i], w[j]);
            mpq_mul(s, u[j], w[i]);
            mpq_sub(t, t, s);
            mpq_mul(t, t, x[k]);
            mpq_add(dot, dot, t);
        }
        d = fabs(mpq_get_d(dot)) / sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        mpq_clear(dot);
    }
    for (int k = 0; k < 3; k++)
        mpq_clears(u[k], w[k], x[k], NULL);
    mpq_clears(t, s, NULL);
    return d;
}

/* The largest distance, in ulps, of a FACE point from its recorded face's plane (the
 * nearest of the face's fan triangles, for polygons) or of an EDGE point from its
 * recorded edge's line; -1 when a record is missing or out of range. */
static double worst_ulps(const fm_model *model, const fm_mesh *mesh)
{
    const int64_t np = fm_mesh_num_points(mesh);
    const double *x = fm_mesh_points(mesh);
    const uint8_t *kind = fm_mesh_point_kinds(mesh);
    const int64_t *pe = fm_mesh_point_edge(mesh), *pf = fm_mesh_point_face(mesh);
    double worst = 0;
    for (int64_t v = 0; v < np; v++) {
        const double *p = &x[3 * v];
        double d;
        if (kind[v] == FM_POINT_FACE) {
            if (pf[v] < 0 || pf[v] >= fm_model_num_faces(model))
                return -1;
            const int64_t *fv = fm_model_face_vertices(model, pf[v]);
            d = HUGE_VAL;
            for (int64_t k = 1; k + 1 < fm_model_face_size(model, pf[v]); k++)
                d = fmin(d, distance(fm_model_vertex(model, fv[0]), fm_model_vertex(model, fv[k]),
                                     fm_model_vertex(model, fv[k + 1]), p, 0));
        } else if (kind[v] == FM_POINT_EDGE) {
            const int64_t a = pe[2 * v], b = pe[2 * v + 1];
            if (a < 0 || b < 0 || a >= np || b >= np || a == b)
                return -1;
            d = distance(&x[3 * a], &x[3 * b], NULL, p, 1);
        } else {
            continue;
        }
        worst = fmax(worst, d / ulp_of(p));
    }
    return worst;
}

/* The smallest and largest dihedral angle of tet p (long double, from normals). */
static void dihedral_range(const double *const p[4], long double *lo, long double *hi)
{
    static const int e[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    *lo = 180;
    *hi = 0;
    for (int k = 0; k < 6; k++) {
        const double *a = p[e[k][0]], *b = p[e[k][1]], *c = p[e[k][2]], *d = p[e[k][3]];
        long double u[3], v[3], w[3], n1[3], n2[3];
        for (int i = 0; i < 3; i++) {
            u[i] = (long double)b[i] - a[i];
            v[i] = (long double)c[i] - a[i];
            w[i] = (long double)d[i] - a[i];
        }
        for (int i = 0; i < 3; i++) {
            const int j = (i + 1) % 3, l = (i + 2) % 3;
            n1[i] = u[j] * v[l] - u[l] * v[j];
            n2[i] = u[j] * w[l] - u[l] * w[j];
        }
        const long double dot = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2];
        const long double len = sqrtl(n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2]) *
                                sqrtl(n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2]);
        long double c0 = len > 0 ? dot / len : 1;
        c0 = c0 > 1 ? 1 : (c0 < -1 ? -1 : c0);
        const long double angle = acosl(c0) * 180 / 3.14159265358979323846264338327950288L;
        *lo = fminl(*lo, angle);
        *hi = fmaxl(*hi, angle);
    }
}

static int64_t count_bad(const fm_mesh *mesh, double bad_min, double bad_max)
{
    const double *x = fm_mesh_points(mesh);
    const int64_t *t = fm_mesh_tets(mesh);
    int64_t bad = 0;
    for (int64_t i = 0; i < fm_mesh_num_tets(mesh); i++) {
        const double *p[4];
        for (int k = 0; k < 4; k++)
            p[k] = &x[3 * t[4 * i + k]];
        long double lo, hi;
        dihedral_range(p, &lo, &hi);
        bad += lo < bad_min || hi > bad_max;
    }
    return bad;
}

static int64_t boundary_points(const fm_mesh *mesh)
{
    int64_t n = 0;
    for (int64_t v = 0; v < fm_mesh_num_points(mesh); v++)
        n += fm_mesh_point_kinds(mesh)[v] == FM_POINT_FACE ||
             fm_mesh_point_kinds(mesh)[v] == FM_POINT_EDGE;
    return n;
}

/* What a model must reach: no bad tet at all, or no unforced one. */
enum { REACH_NONE, REACH_NO_BAD, REACH_NO_UNFORCED };

static void check_model_splits(const char *name, double bad_min, double bad_max, int reach)
{
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_DATA_DIR, name);
    fm_model *model = NULL;
    CHECK(read_fragment_vtp(path, &model, err, sizeof err) == 0);
    if (!model) {
        fprintf(stderr, "%s: %s\n", path, err);
        return;
    }
    fm_mesh *mesh[2] = {NULL, NULL};
    fm_options o;
    fm_options_default(&o);
    o.bad_min_dihedral = bad_min;
    o.bad_max_dihedral = bad_max;
    for (int improve = 0; improve < 2; improve++) {
        fm_error e;
        o.improve = improve;
        const fm_status s = fm_mesh_build(model, &o, &mesh[improve], &e);
        CHECK(s == FM_OK);
        if (s != FM_OK) {
            fprintf(stderr, "%s: fm_mesh_build: %s\n", name, e.message);
            fm_mesh_free(mesh[0]);
            fm_model_free(model);
            return;
        }
    }
    const fm_mesh *r = mesh[1];
    const int64_t splits = boundary_points(r) - boundary_points(mesh[0]);
    const check_model cm = {model->num_vertices, model->xyz,           model->num_faces,
                            model->face_offsets, model->face_vertices, model->fragment,
                            model->region_positive, model->region_negative};
    double volumes[16];
    const int nr = check_model_region_volumes(&cm, volumes, 16);
    char report[4096];
    const int failed = check_constrained_mesh(&cm, r, volumes, nr, NULL, report, sizeof report);
    if (failed)
        fprintf(stderr, "%s: %s", name, report);
    const double ulps = worst_ulps(model, r);
    fm_statistics st;
    fm_mesh_statistics(r, &st);
    const int64_t bad = count_bad(r, bad_min, bad_max);
    printf("%-18s %g/%g: %lld tets, %lld boundary splits, bad %lld (statistics %lld, forced "
           "%lld, unforced %lld), boundary points within %.2f ulp, checker %s\n",
           name, bad_min, bad_max, (long long)st.tets, (long long)splits, (long long)bad,
           (long long)st.bad_after, (long long)st.bad_forced,
           (long long)st.bad_by_cause[FM_FORCED_NONE], ulps, failed ? "FAILED" : "ok");
    CHECK(splits > 0);
    CHECK(failed == 0);
    CHECK(ulps >= 0 && ulps <= MAX_ULPS);
    CHECK(bad == st.bad_after);
    if (reach == REACH_NO_BAD)
        CHECK(bad == 0);
    if (reach == REACH_NO_UNFORCED)
        CHECK(st.bad_by_cause[FM_FORCED_NONE] == 0);
    fm_mesh_free(mesh[0]);
    fm_mesh_free(mesh[1]);
    fm_model_free(model);
}

int main(void)
{
    check_model_splits("box_fine_sheets", 20, 150, REACH_NO_BAD);
    check_model_splits("graded_extrusion", 15, 160, REACH_NO_UNFORCED);
    check_model_splits("cad_needle_slot", 10, 165, REACH_NONE);
    return ref_report("test_improve_boundary_splits");
}
