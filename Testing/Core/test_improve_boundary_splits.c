/*
 * test_improve_boundary_splits.c -- Steiner points that the improvement puts on
 * constrained edges and faces, on the two classes where interior operations are not
 * enough: a box of large triangles around fine dangling sheets (Data/box_fine_sheets.vtp,
 * at 20 / 150 degrees) and CAD-like solids with needle triangles and a thin slot or
 * graded slivers (Data/cad_needle_slot.vtp and Data/cad_fillet_slot.vtp at the defaults,
 * Data/graded_extrusion.vtp at 15 / 160 degrees), through the public API. Per model,
 * independently of the mesher:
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
 *     extrusion every bad tet has a cause (the causes' truth is test_forced_certificates');
 *   - the unforced bad tets recounted by the rule of shared/tools/unforced_bad.py from the
 *     input triangles alone (a bad tet is excused when a vertex is an input vertex with a
 *     corner angle below the threshold, or lies within 1e-9 of the diagonal of an input
 *     edge whose half-planes meet at less than it, by coordinates) are the statistics'
 *     unforced count, and no tet the mesher calls forced is one the rule does not excuse.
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

/* ---------------------------------------------------------------- the checker's rule */

/* The angle between u and v in degrees (acos of the normalised dot product). */
static long double angle_deg(const long double *u, const long double *v)
{
    const long double uv = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    const long double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    const long double vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    long double c = uu > 0 && vv > 0 ? uv / sqrtl(uu * vv) : 1;
    c = c > 1 ? 1 : (c < -1 ? -1 : c);
    return acosl(c) * 180 / 3.14159265358979323846264338327950288L;
}

/* One use of an input edge by a triangle: its ends (smaller first) and the third corner. */
typedef struct {
    int64_t lo, hi, opp;
} edge_use;

static int cmp_use(const void *a, const void *b)
{
    const edge_use *x = a, *y = b;
    if (x->lo != y->lo)
        return x->lo < y->lo ? -1 : 1;
    if (x->hi != y->hi)
        return x->hi < y->hi ? -1 : 1;
    return x->opp < y->opp ? -1 : x->opp > y->opp;
}

/* The sharp features of a model of triangles at threshold lo (shared/tools/unforced_bad.py):
 * an input vertex is sharp when a triangle's corner angle there is below lo or it ends a
 * sharp edge; an edge is sharp when two of its triangles' half-planes are less than lo
 * apart. sharp_v gets 1 per sharp vertex; *edges the sharp edges (2 ends each), *ne their
 * number (the caller frees *edges). 0 when a face is not a triangle. */
static int sharp_features(const fm_model *model, long double lo, uint8_t *sharp_v,
                          int64_t **edges, int64_t *ne)
{
    const int64_t nf = model->num_faces;
    edge_use *use = malloc((size_t)(3 * nf + 1) * sizeof *use);
    *edges = malloc((size_t)(6 * nf + 2) * sizeof **edges);
    *ne = 0;
    if (!use || !*edges) {
        free(use);
        return 0;
    }
    for (int64_t f = 0; f < nf; f++) {
        if (fm_model_face_size(model, f) != 3) {
            free(use);
            return 0;
        }
        const int64_t *v = fm_model_face_vertices(model, f);
        for (int k = 0; k < 3; k++) {
            const double *x = fm_model_vertex(model, v[k]);
            const double *y = fm_model_vertex(model, v[(k + 1) % 3]);
            const double *z = fm_model_vertex(model, v[(k + 2) % 3]);
            long double u[3], w[3];
            for (int i = 0; i < 3; i++) {
                u[i] = (long double)y[i] - x[i];
                w[i] = (long double)z[i] - x[i];
            }
            if (angle_deg(u, w) < lo)
                sharp_v[v[k]] = 1;
            const int64_t a = v[k], b = v[(k + 1) % 3];
            use[3 * f + k] = (edge_use){a < b ? a : b, a < b ? b : a, v[(k + 2) % 3]};
        }
    }
    qsort(use, (size_t)(3 * nf), sizeof *use, cmp_use);
    for (int64_t i = 0, j; i < 3 * nf; i = j) {
        for (j = i; j < 3 * nf && use[j].lo == use[i].lo && use[j].hi == use[i].hi; j++)
            ;
        const double *a = fm_model_vertex(model, use[i].lo), *b = fm_model_vertex(model, use[i].hi);
        long double e[3], ee = 0;
        for (int k = 0; k < 3; k++) {
            e[k] = (long double)b[k] - a[k];
            ee += e[k] * e[k];
        }
        int sharp = 0;
        for (int64_t p = i; p < j && !sharp; p++)
            for (int64_t q = p + 1; q < j && !sharp; q++) {
                long double hp[3], hq[3], sp = 0, sq = 0;
                const double *zp = fm_model_vertex(model, use[p].opp);
                const double *zq = fm_model_vertex(model, use[q].opp);
                for (int k = 0; k < 3; k++) {
                    hp[k] = (long double)zp[k] - a[k];
                    hq[k] = (long double)zq[k] - a[k];
                    sp += hp[k] * e[k];
                    sq += hq[k] * e[k];
                }
                for (int k = 0; k < 3; k++) {
                    hp[k] -= sp / ee * e[k];
                    hq[k] -= sq / ee * e[k];
                }
                sharp = angle_deg(hp, hq) < lo;
            }
        if (sharp) {
            (*edges)[2 * *ne] = use[i].lo;
            (*edges)[2 * *ne + 1] = use[i].hi;
            ++*ne;
            sharp_v[use[i].lo] = sharp_v[use[i].hi] = 1;
        }
    }
    free(use);
    return 1;
}

/* Whether mesh point x is a sharp input vertex (equal coordinates) or within eps of a
 * sharp input edge (the checker's test, by coordinates only). */
static int on_sharp(const fm_model *model, const uint8_t *sharp_v, const int64_t *edges,
                    int64_t ne, double eps, const double *x)
{
    for (int64_t v = 0; v < model->num_vertices; v++) {
        const double *p = fm_model_vertex(model, v);
        if (sharp_v[v] && p[0] == x[0] && p[1] == x[1] && p[2] == x[2])
            return 1;
    }
    for (int64_t e = 0; e < ne; e++) {
        const double *a = fm_model_vertex(model, edges[2 * e]);
        const double *b = fm_model_vertex(model, edges[2 * e + 1]);
        long double d[3], w[3], dd = 0, wd = 0;
        for (int k = 0; k < 3; k++) {
            d[k] = (long double)b[k] - a[k];
            w[k] = (long double)x[k] - a[k];
            dd += d[k] * d[k];
            wd += w[k] * d[k];
        }
        long double t = dd > 0 ? wd / dd : 0, r = 0;
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        for (int k = 0; k < 3; k++)
            r += (w[k] - t * d[k]) * (w[k] - t * d[k]);
        if (sqrtl(r) <= eps)
            return 1;
    }
    return 0;
}

/* The bad tets (dihedral below bad_min or above bad_max) that the checker's rule does not
 * excuse, recomputed from the input triangles; *looser receives the number of tets the
 * mesher calls forced that the rule does not excuse (it must be 0: causes may be finer than
 * the rule, never looser). -1 when the model is not one of triangles. */
static int64_t recount_unforced(const fm_model *model, const fm_mesh *mesh, double bad_min,
                                double bad_max, int64_t *looser)
{
    uint8_t *sharp_v = calloc((size_t)(model->num_vertices + 1), 1);
    int64_t *edges = NULL, ne = 0;
    *looser = 0;
    if (!sharp_v || !sharp_features(model, bad_min, sharp_v, &edges, &ne)) {
        free(sharp_v);
        free(edges);
        return -1;
    }
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = model->xyz[k];
    for (int64_t v = 0; v < model->num_vertices; v++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], model->xyz[3 * v + k]);
            hi[k] = fmax(hi[k], model->xyz[3 * v + k]);
        }
    const double eps = 1e-9 * sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) +
                                   (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
    const double *x = fm_mesh_points(mesh);
    const int64_t *t = fm_mesh_tets(mesh);
    const uint8_t *forced = fm_mesh_tet_forced(mesh);
    int64_t unforced = 0;
    for (int64_t i = 0; i < fm_mesh_num_tets(mesh); i++) {
        const double *p[4];
        for (int k = 0; k < 4; k++)
            p[k] = &x[3 * t[4 * i + k]];
        long double dlo, dhi;
        dihedral_range(p, &dlo, &dhi);
        if (!(dlo < bad_min || dhi > bad_max))
            continue;
        int excused = 0;
        for (int k = 0; k < 4 && !excused; k++)
            excused = on_sharp(model, sharp_v, edges, ne, eps, p[k]);
        unforced += !excused;
        *looser += forced[i] && !excused;
    }
    free(sharp_v);
    free(edges);
    return unforced;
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
    int64_t looser = 0;
    const int64_t unforced = recount_unforced(model, r, bad_min, bad_max, &looser);
    printf("%-18s %g/%g: %lld tets, %lld boundary splits, bad %lld (statistics %lld, forced "
           "%lld, unforced %lld, by the checker's rule %lld), boundary points within %.2f "
           "ulp, checker %s\n",
           name, bad_min, bad_max, (long long)st.tets, (long long)splits, (long long)bad,
           (long long)st.bad_after, (long long)st.bad_forced,
           (long long)st.bad_by_cause[FM_FORCED_NONE], (long long)unforced, ulps,
           failed ? "FAILED" : "ok");
    CHECK(splits > 0);
    CHECK(failed == 0);
    CHECK(ulps >= 0 && ulps <= MAX_ULPS);
    CHECK(bad == st.bad_after);
    /* the statistics' unforced count is the checker's: no forced tet the rule does not
     * excuse, and on these models no excused tet without a cause */
    CHECK(unforced >= 0);
    CHECK(looser == 0);
    CHECK(unforced == st.bad_by_cause[FM_FORCED_NONE]);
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
    check_model_splits("cad_fillet_slot", 10, 165, REACH_NONE);
    return ref_report("test_improve_boundary_splits");
}
