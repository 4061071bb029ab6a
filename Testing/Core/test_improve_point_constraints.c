/*
 * test_improve_point_constraints.c -- the per-point constraint of the result
 * (fm_mesh_point_edge, fm_mesh_point_face), with the improvement off and on, on the
 * shared models.
 *
 * For every EDGE and FACE point of the result it checks, independently of the mesher:
 * - the record is consistent with the constrained triangles around the point: a FACE
 *   point's triangles all belong to its recorded face; an EDGE point's recorded ends are
 *   input points that are both vertices of the face of every triangle at it, and when a
 *   face is recorded for it (a polygon's diagonal) every triangle at it belongs to that
 *   face; every such point is a vertex of at least one constrained triangle;
 * - the point lies on its constraint: its distance to the recorded input edge's line, or
 *   to the plane of the recorded face (the nearest of the face's fan triangles), computed
 *   from exact rationals and rounded once, measured in ulps of the point's largest
 *   coordinate, stays below MAX_ULPS. The improvement projects a moved point from the
 *   recorded input corners, so the bound holds for moved points as for unmoved ones.
 */
#include <gmp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fragmesh.h"
#include "model/model.h"
#include "reference.h"
#include "support_vtp_reader.h"

/* The largest distance is printed per run. Measured on the twelve shared models
 * (improvement off and on, default hexagonal lattice): 1.31 ulp (couplingdown, edge
 * points; the shared models have no FACE points with these options). A point rounded
 * once from its exact position is within 0.5 ulp per coordinate, about 0.87 ulp in
 * distance; the bound leaves room for the rounding of the intersection that made it. */
#define MAX_ULPS 4.0

static double ulp_of(const double *p)
{
    const double m = fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
    return m > 0 ? nextafter(m, INFINITY) - m : 4.9406564584124654e-324;
}

/* |(b - a) x (p - a)| / |b - a| with the cross product exact, rounded once per component. */
static double line_distance(const double *a, const double *b, const double *p)
{
    mpq_t u[3], w[3], x, y;
    for (int k = 0; k < 3; k++) {
        mpq_init(u[k]);
        mpq_init(w[k]);
        mpq_set_d(u[k], b[k]);
        mpq_set_d(w[k], p[k]);
    }
    mpq_init(x);
    mpq_init(y);
    for (int k = 0; k < 3; k++) {
        mpq_set_d(x, a[k]);
        mpq_sub(u[k], u[k], x);
        mpq_sub(w[k], w[k], x);
    }
    double c[3], len = 0;
    for (int k = 0; k < 3; k++) {
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        mpq_mul(x, u[k1], w[k2]);
        mpq_mul(y, u[k2], w[k1]);
        mpq_sub(x, x, y);
        c[k] = mpq_get_d(x);
        len += (b[k] - a[k]) * (b[k] - a[k]);
    }
    for (int k = 0; k < 3; k++) {
        mpq_clear(u[k]);
        mpq_clear(w[k]);
    }
    mpq_clear(x);
    mpq_clear(y);
    return sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) / sqrt(len);
}

/* The distance of p to the plane of the fan triangle of face f nearest to it (the exact
 * six-fold volume over twice the area). */
static double face_distance(const fm_model *model, int64_t f, const double *p)
{
    const int64_t n = fm_model_face_size(model, f);
    const int64_t *v = fm_model_face_vertices(model, f);
    const double *a = fm_model_vertex(model, v[0]);
    double best = HUGE_VAL;
    for (int64_t i = 1; i + 1 < n; i++) {
        const double *b = fm_model_vertex(model, v[i]), *c = fm_model_vertex(model, v[i + 1]);
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const double nx = u[1] * w[2] - u[2] * w[1], ny = u[2] * w[0] - u[0] * w[2],
                     nz = u[0] * w[1] - u[1] * w[0];
        const double area2 = sqrt(nx * nx + ny * ny + nz * nz);
        if (!(area2 > 0))
            continue;
        best = fmin(best, fabs(ref_tet_volume6(a, b, c, p)) / area2);
    }
    return best;
}

static int face_has_vertex(const fm_model *model, int64_t f, int64_t x)
{
    const int64_t n = fm_model_face_size(model, f);
    const int64_t *v = fm_model_face_vertices(model, f);
    for (int64_t i = 0; i < n; i++)
        if (v[i] == x)
            return 1;
    return 0;
}

static void check_run(const char *name, const fm_model *model, int improve, double *worst)
{
    fm_options o;
    fm_options_default(&o);
    o.improve = improve;
    fm_mesh *mesh = NULL;
    fm_error e;
    const fm_status bs = fm_mesh_build(model, &o, &mesh, &e);
    CHECK(bs == FM_OK);
    if (bs != FM_OK) {
        fprintf(stderr, "%s: fm_mesh_build: %s\n", name, e.message);
        return;
    }
    const long fails0 = ref_failures;
    const int64_t np = fm_mesh_num_points(mesh), ntri = fm_mesh_num_triangles(mesh);
    const double *xyz = fm_mesh_points(mesh);
    const uint8_t *kind = fm_mesh_point_kinds(mesh);
    const int64_t *pe = fm_mesh_point_edge(mesh), *pf = fm_mesh_point_face(mesh);
    const int64_t *tri = fm_mesh_triangles(mesh), *tface = fm_mesh_triangle_faces(mesh);
    CHECK(pe != NULL && pf != NULL);
    if (!pe || !pf) {
        fm_mesh_free(mesh);
        return;
    }
    int64_t *at = calloc((size_t)(np ? np : 1), sizeof *at); /* triangles at each point */
    for (int64_t t = 0; t < ntri; t++)
        for (int k = 0; k < 3; k++) {
            const int64_t v = tri[3 * t + k], f = tface[t];
            at[v]++;
            if (kind[v] == FM_POINT_FACE)
                CHECK(f == pf[v]);
            if (kind[v] == FM_POINT_EDGE) {
                CHECK(pf[v] < 0 || f == pf[v]);
                CHECK(face_has_vertex(model, f, pe[2 * v]) &&
                      face_has_vertex(model, f, pe[2 * v + 1]));
            }
        }
    double face_max = 0, edge_max = 0;
    int64_t counted[2] = {0, 0};
    for (int64_t v = 0; v < np; v++) {
        const double *p = &xyz[3 * v];
        if (kind[v] == FM_POINT_FACE) {
            CHECK(pe[2 * v] == -1 && pe[2 * v + 1] == -1);
            CHECK(pf[v] >= 0 && pf[v] < fm_model_num_faces(model));
            CHECK(at[v] > 0);
            if (pf[v] < 0 || pf[v] >= fm_model_num_faces(model))
                continue;
            face_max = fmax(face_max, face_distance(model, pf[v], p) / ulp_of(p));
            counted[0]++;
        } else if (kind[v] == FM_POINT_EDGE) {
            const int64_t a = pe[2 * v], b = pe[2 * v + 1];
            CHECK(a >= 0 && a < np && b >= 0 && b < np && a != b);
            CHECK(at[v] > 0);
            if (!(a >= 0 && a < np && b >= 0 && b < np && a != b))
                continue;
            CHECK(kind[a] == FM_POINT_INPUT && kind[b] == FM_POINT_INPUT);
            edge_max = fmax(edge_max, line_distance(&xyz[3 * a], &xyz[3 * b], p) / ulp_of(p));
            counted[1]++;
        } else {
            CHECK(pe[2 * v] == -1 && pe[2 * v + 1] == -1 && pf[v] == -1);
        }
    }
    CHECK(face_max <= MAX_ULPS && edge_max <= MAX_ULPS);
    worst[0] = fmax(worst[0], face_max);
    worst[1] = fmax(worst[1], edge_max);
    printf("%-20s improve %d  face points %7lld max %5.2f ulp  edge points %6lld max %5.2f "
           "ulp%s\n",
           name, improve, (long long)counted[0], face_max, (long long)counted[1], edge_max,
           ref_failures > fails0 ? "  FAILED" : "");
    free(at);
    fm_mesh_free(mesh);
}

int main(int argc, char **argv)
{
    struct stat sb;
    if (stat(FRAGMESH_SHARED_DATA, &sb) != 0) {
        printf("test_improve_point_constraints: %s is absent: skipped\n", FRAGMESH_SHARED_DATA);
        return 77;
    }
    static const char *models[] = {"elephant", "fandisk", "polyhedral_complex", "layers_fault",
                                   "baffles", "compsolid", "simple4", "t16", "knot1",
                                   "ellipe0.003"};
    const char *const *list = argc > 1 ? (const char *const *)argv + 1 : models;
    const size_t count = argc > 1 ? (size_t)(argc - 1) : sizeof models / sizeof *models;
    double worst[2] = {0, 0};
    for (size_t i = 0; i < count; i++) {
        char path[1024], err[512];
        snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_SHARED_DATA, list[i]);
        fm_model *model = NULL;
        CHECK(read_fragment_vtp(path, &model, err, sizeof err) == 0);
        if (!model) {
            fprintf(stderr, "%s: %s\n", list[i], err);
            continue;
        }
        for (int improve = 0; improve < 2; improve++)
            check_run(list[i], model, improve, worst);
        fm_model_free(model);
    }
    printf("largest distance: face %.2f ulp, edge %.2f ulp (bound %.0f)\n", worst[0], worst[1],
           MAX_ULPS);
    return ref_report("test_improve_point_constraints");
}
