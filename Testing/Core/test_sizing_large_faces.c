/* test_sizing_large_faces.c -- the boundary sizing pass on a model whose input triangles
 * are 30 times larger than the lattice spacing (Data/box_fine_sheets.vtp: a box of 12
 * triangles around fine dangling sheets and a fine sphere).
 *
 * 1. The sizing points themselves (fm_boundary_sizing at the spacing the default lattice
 *    chooses): each lies on the input edge or triangle it is recorded on, within
 *    POINT_TOLERANCE_ULPS (exact rational distance from the rounded doubles), strictly
 *    inside it, and a face point is >= FM_SIZING_FACE_MARGIN x h from its triangle's edges.
 *    The same at the spacing of the adaptive lattice (graded from the sheets' size to the
 *    box's): the spacing the sizing reads at each point (fm_size_field_at) is the one of
 *    the finest lattice leaf holding it, found here by brute force over the leaves, and
 *    some points are coarser than the floor (the sizing follows the grading).
 * 2. The default mesh (hexagonal lattice, improvement): the independent checker's
 *    properties (validity, conformity, region volumes of the JSON sidecar), Steiner points
 *    on the box faces and edges, every FACE / EDGE point a vertex of a constrained
 *    triangle and on that triangle's input face / on an edge of it (exact, in ulps), and
 *    the bad tets (dihedral angles counted here) below BAD_BOUND and the tets below
 *    TET_BOUND. Without the sizing the box faces get no Steiner point and ~10^4 tets stay
 *    bad, so each of these fails when the pass is off. The same with the adaptive
 *    lattice, whose tets stay below ADAPTIVE_TET_BOUND (the uniform lattice's count is 3
 *    times that). */
#include <gmp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "model/lattice.h"
#include "model/model.h"
#include "recover/constraints.h"
#include "recover/sizing.h"
#include "reference.h"
#include "support_mesh_check.h"
#include "support_vtp_reader.h"

#ifndef FRAGMESH_DATA_DIR
#define FRAGMESH_DATA_DIR "Data"
#endif

/* A point is rounded once from its construction: each coordinate moves by half an ulp of
 * its magnitude, and the construction itself (a few products and sums in double) by a few
 * more; 8 ulps of the largest coordinate magnitude is still 10^12 times below the
 * model's features. */
#define POINT_TOLERANCE_ULPS 8.0
/* Measured with the sizing: 0 bad tets of 454,504 (without it 10,713 of 407,547). */
#define BAD_BOUND 200
#define TET_BOUND 650000
/* The adaptive lattice, graded from the sheets' 0.05 to the box's size, with the sizing
 * at its local spacing: measured 0 bad of 11,594 tets (tetgen -pq1.414M: 10,919). Without
 * the sizing 30 stay bad; the uniform lattice makes 37,337 tets. */
#define ADAPTIVE_BAD_BOUND 10
#define ADAPTIVE_TET_BOUND 16000

/* ulp(M) = DBL_EPSILON * M for the largest coordinate magnitude M of the points. */
static double ulp_of(const double *const *pts, int n)
{
    double m = 0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            m = fmax(m, fabs(pts[i][k]));
    return 2.220446049250313e-16 * m;
}

static void sub(mpq_t out[3], const double *a, const double *b)
{
    mpq_t t;
    mpq_init(t);
    for (int k = 0; k < 3; k++) {
        mpq_set_d(out[k], a[k]);
        mpq_set_d(t, b[k]);
        mpq_sub(out[k], out[k], t);
    }
    mpq_clear(t);
}

static void cross(mpq_t out[3], mpq_t u[3], mpq_t v[3])
{
    mpq_t t;
    mpq_init(t);
    for (int k = 0; k < 3; k++) {
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        mpq_mul(out[k], u[i], v[j]);
        mpq_mul(t, u[j], v[i]);
        mpq_sub(out[k], out[k], t);
    }
    mpq_clear(t);
}

static void dot(mpq_t out, mpq_t u[3], mpq_t v[3])
{
    mpq_t t;
    mpq_init(t);
    mpq_set_ui(out, 0, 1);
    for (int k = 0; k < 3; k++) {
        mpq_mul(t, u[k], v[k]);
        mpq_add(out, out, t);
    }
    mpq_clear(t);
}

/* Whether num / den <= tol^2 (den > 0), exactly. */
static int within(mpq_t num, mpq_t den, double tol)
{
    mpq_t t;
    mpq_init(t);
    mpq_set_d(t, tol);
    mpq_mul(t, t, t);
    mpq_mul(t, t, den);
    const int ok = mpq_cmp(num, t) <= 0;
    mpq_clear(t);
    return ok;
}

/* Whether x is within tol of segment ab and projects strictly between a and b (exact). */
static int on_segment(const double *x, const double *a, const double *b, double tol)
{
    mpq_t d[3], w[3], c[3], num, den, par;
    for (int k = 0; k < 3; k++) {
        mpq_init(d[k]);
        mpq_init(w[k]);
        mpq_init(c[k]);
    }
    mpq_inits(num, den, par, NULL);
    sub(d, b, a);
    sub(w, x, a);
    cross(c, w, d);
    dot(num, c, c); /* |w x d|^2 = dist^2 |d|^2 */
    dot(den, d, d);
    dot(par, w, d);
    int ok = within(num, den, tol) && mpq_sgn(par) > 0 && mpq_cmp(par, den) < 0;
    for (int k = 0; k < 3; k++) {
        mpq_clear(d[k]);
        mpq_clear(w[k]);
        mpq_clear(c[k]);
    }
    mpq_clears(num, den, par, NULL);
    return ok;
}

/* Whether x is within tol of the plane of abc (exact); with inside, also whether its
 * projection along the dominant axis is strictly inside abc (exact orient2d). */
static int on_triangle(const double *x, const double *a, const double *b, const double *c,
                       double tol, int inside)
{
    mpq_t u[3], v[3], w[3], n[3], num, den;
    for (int k = 0; k < 3; k++) {
        mpq_init(u[k]);
        mpq_init(v[k]);
        mpq_init(w[k]);
        mpq_init(n[k]);
    }
    mpq_inits(num, den, NULL);
    sub(u, b, a);
    sub(v, c, a);
    sub(w, x, a);
    cross(n, u, v);
    dot(num, n, w);
    mpq_mul(num, num, num); /* (n.w)^2 = dist^2 |n|^2 */
    dot(den, n, n);
    int ok = within(num, den, tol);
    int axis = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(mpq_get_d(n[k])) > fabs(mpq_get_d(n[axis])))
            axis = k;
    for (int k = 0; k < 3; k++) {
        mpq_clear(u[k]);
        mpq_clear(v[k]);
        mpq_clear(w[k]);
        mpq_clear(n[k]);
    }
    mpq_clears(num, den, NULL);
    if (ok && inside) {
        const int s = ref_orient2d_axis(a, b, c, axis);
        ok = s != 0 && ref_orient2d_axis(a, b, x, axis) == s &&
             ref_orient2d_axis(b, c, x, axis) == s && ref_orient2d_axis(c, a, x, axis) == s;
    }
    return ok;
}

/* Distance from x to the line through a and b, in double (for the margin only). */
static double line_distance(const double *x, const double *a, const double *b)
{
    double d[3], w[3];
    for (int k = 0; k < 3; k++) {
        d[k] = b[k] - a[k];
        w[k] = x[k] - a[k];
    }
    const double c[3] = {w[1] * d[2] - w[2] * d[1], w[2] * d[0] - w[0] * d[2],
                         w[0] * d[1] - w[1] * d[0]};
    return sqrt((c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) /
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
}

/* The spacing of the adaptive lattice at x, by brute force over its leaves (4 doubles
 * each: low corner and edge 2^(1/3) x spacing): the finest leaf whose closed box holds x,
 * the coarsest leaf's when none does. */
static double leaf_spacing_at(const double *cells, int64_t n, const double x[3])
{
    double best = INFINITY, largest = 0;
    for (int64_t i = 0; i < n; i++) {
        const double *c = &cells[4 * i], s = c[3] / cbrt(2.0);
        largest = fmax(largest, s);
        if (x[0] >= c[0] && x[0] <= c[0] + c[3] && x[1] >= c[1] && x[1] <= c[1] + c[3] &&
            x[2] >= c[2] && x[2] <= c[2] + c[3])
            best = fmin(best, s);
    }
    return best < INFINITY ? best : largest;
}

/* The sizing at the spacing of the default lattice, or (adaptive) of the adaptive one. */
static void check_sizing_points(const fm_model *model, int adaptive)
{
    fm_predicates pred;
    fm_predicates_init(&pred);
    fm_model_triangles tris;
    fm_constraints con;
    fm_sizing_points sp;
    fm_error err;
    memset(&tris, 0, sizeof tris);
    memset(&con, 0, sizeof con);
    memset(&sp, 0, sizeof sp);
    fm_options o;
    fm_options_default(&o);
    if (adaptive)
        o.lattice = FM_LATTICE_ADAPTIVE;
    double *lattice = NULL;
    int64_t nl = 0;
    fm_lattice_stats ls;
    CHECK(fm_model_triangulate(model, &pred, &tris, &err) == FM_OK);
    fm_size_field field;
    CHECK(fm_lattice_generate(model, &tris, &o, &pred, &lattice, &nl, &ls, &field, &err) ==
          FM_OK);
    const double h = ls.spacing; /* adaptive: the floor, the smallest spacing */
    fm_lattice_points leaves;
    memset(&leaves, 0, sizeof leaves);
    if (o.lattice == FM_LATTICE_ADAPTIVE) {
        fm_lattice_params par;
        fm_lattice_params_from_options(&o, &par);
        par.keep_cells = 1;
        CHECK(fm_lattice_build(model, &tris, &par, &pred, &leaves, NULL, &err) == FM_OK);
        CHECK(leaves.num_cells > 0 && field.uniform == 0 && field.count == leaves.num_cells);
    }
    CHECK(fm_constraints_init(&con, tris.count, tris.vertices, tris.face, model->num_vertices,
                              &err) == FM_OK);
    if (o.lattice != FM_LATTICE_ADAPTIVE)
        CHECK(field.uniform == h);
    CHECK(fm_boundary_sizing(model, &con, &field, &sp, &err) == FM_OK);
    int64_t field_wrong = 0, graded = 0;
    for (int64_t i = 0; i < sp.count && o.lattice == FM_LATTICE_ADAPTIVE; i++) {
        const double *x = &sp.xyz[3 * i];
        const double want = leaf_spacing_at(leaves.cells, leaves.num_cells, x);
        field_wrong += fm_size_field_at(&field, x) != want;
        graded += want > h;
    }
    CHECK(field_wrong == 0);
    if (o.lattice == FM_LATTICE_ADAPTIVE)
        CHECK(graded > 0);
    fm_lattice_points_free(&leaves);
    fm_size_field_free(&field);
    int64_t edge_points = 0, face_points = 0, off = 0, near_edge = 0;
    for (int64_t i = 0; i < sp.count; i++) {
        const double *x = &sp.xyz[3 * i];
        if (sp.kind[i] == FM_POINT_EDGE) {
            edge_points++;
            const double *a = fm_model_vertex(model, con.edge_vertices[2 * sp.owner[i]]);
            const double *b = fm_model_vertex(model, con.edge_vertices[2 * sp.owner[i] + 1]);
            const double *pts[3] = {x, a, b};
            off += !on_segment(x, a, b, POINT_TOLERANCE_ULPS * ulp_of(pts, 3));
        } else {
            CHECK(sp.kind[i] == FM_POINT_FACE);
            face_points++;
            const int64_t *tv = &con.tri_vertices[3 * sp.owner[i]];
            const double *a = fm_model_vertex(model, tv[0]), *b = fm_model_vertex(model, tv[1]),
                         *c = fm_model_vertex(model, tv[2]);
            const double *pts[4] = {x, a, b, c};
            off += !on_triangle(x, a, b, c, POINT_TOLERANCE_ULPS * ulp_of(pts, 4), 1);
            const double m = fmin(line_distance(x, a, b),
                                  fmin(line_distance(x, b, c), line_distance(x, c, a)));
            near_edge += m < FM_SIZING_FACE_MARGIN * h * (1 - 1e-9);
        }
    }
    fprintf(stderr, "%s sizing at h = %.6g: %lld edge points, %lld face points; %lld off their "
                    "record, %lld face points within the margin of an edge\n",
            adaptive ? "adaptive" : "default", h, (long long)edge_points,
            (long long)face_points, (long long)off,
            (long long)near_edge);
    CHECK(edge_points > 0);
    CHECK(face_points > 0);
    CHECK(off == 0);
    CHECK(near_edge == 0);
    free(lattice);
    fm_sizing_points_free(&sp);
    fm_constraints_clear(&con);
    fm_model_triangles_free(&tris);
    fm_predicates_clear(&pred);
}

/* The region volumes of the JSON sidecar ("region_volumes": [ ... ]). */
static int read_volumes(const char *path, double *v, int max)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    char text[8192];
    const size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = 0;
    const char *p = strstr(text, "\"region_volumes\"");
    p = p ? strchr(p, '[') : NULL;
    int count = 0;
    while (p && *p != ']' && count < max) {
        char *e;
        v[count] = strtod(p + 1, &e);
        if (e == p + 1)
            break;
        count++;
        p = e;
    }
    return count;
}

/* Tets with a dihedral angle below lo or above hi degrees (double). */
static int64_t bad_tets(const fm_mesh *mesh, double lo, double hi)
{
    static const int E[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    const double *x = fm_mesh_points(mesh);
    const int64_t *tv = fm_mesh_tets(mesh);
    int64_t bad = 0;
    for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++) {
        double amin = 180, amax = 0;
        for (int e = 0; e < 6; e++) {
            const double *a = &x[3 * tv[4 * t + E[e][0]]], *b = &x[3 * tv[4 * t + E[e][1]]],
                         *c = &x[3 * tv[4 * t + E[e][2]]], *d = &x[3 * tv[4 * t + E[e][3]]];
            /* the angle between the faces abc and abd along ab */
            double u[3], p[3], q[3];
            for (int k = 0; k < 3; k++) {
                u[k] = b[k] - a[k];
                p[k] = c[k] - a[k];
                q[k] = d[k] - a[k];
            }
            const double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
            const double pu = p[0] * u[0] + p[1] * u[1] + p[2] * u[2];
            const double qu = q[0] * u[0] + q[1] * u[1] + q[2] * u[2];
            for (int k = 0; k < 3; k++) {
                p[k] -= pu / uu * u[k];
                q[k] -= qu / uu * u[k];
            }
            const double c0 = (p[0] * q[0] + p[1] * q[1] + p[2] * q[2]) /
                              sqrt((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) *
                                   (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]));
            const double ang = acos(fmax(-1, fmin(1, c0))) * 57.29577951308232;
            amin = fmin(amin, ang);
            amax = fmax(amax, ang);
        }
        bad += amin < lo || amax > hi;
    }
    return bad;
}

/* Every FACE point is a vertex of a constrained triangle and on that triangle's input
 * face; every EDGE point is a vertex of one and on an edge of its input face (the faces of
 * this model are triangles). Returns the number of points that are not. */
static int64_t check_boundary_points(const fm_model *model, const fm_mesh *mesh)
{
    const int64_t np = fm_mesh_num_points(mesh), nc = fm_mesh_num_triangles(mesh);
    const uint8_t *kind = fm_mesh_point_kinds(mesh);
    const double *x = fm_mesh_points(mesh);
    const int64_t *tri = fm_mesh_triangles(mesh), *face = fm_mesh_triangle_faces(mesh);
    uint8_t *ok = calloc((size_t)(np ? np : 1), 1);
    for (int64_t i = 0; i < nc; i++) {
        const int64_t f = face[i];
        CHECK(fm_model_face_size(model, f) == 3);
        const int64_t *fv = fm_model_face_vertices(model, f);
        const double *a = fm_model_vertex(model, fv[0]), *b = fm_model_vertex(model, fv[1]),
                     *c = fm_model_vertex(model, fv[2]);
        for (int k = 0; k < 3; k++) {
            const int64_t v = tri[3 * i + k];
            const double *p = &x[3 * v];
            const double *pts[4] = {p, a, b, c};
            const double tol = POINT_TOLERANCE_ULPS * ulp_of(pts, 4);
            if (ok[v] || kind[v] == FM_POINT_INPUT)
                continue;
            if (kind[v] == FM_POINT_FACE)
                ok[v] = on_triangle(p, a, b, c, tol, 1);
            else if (kind[v] == FM_POINT_EDGE)
                ok[v] = on_segment(p, a, b, tol) || on_segment(p, b, c, tol) ||
                        on_segment(p, c, a, tol);
        }
    }
    int64_t wrong = 0;
    for (int64_t v = 0; v < np; v++)
        if ((kind[v] == FM_POINT_FACE || kind[v] == FM_POINT_EDGE) && !ok[v]) {
            if (wrong++ < 5)
                fprintf(stderr, "point %lld (kind %d) at (%.17g, %.17g, %.17g) is on no "
                                "constrained triangle's input face or edge\n",
                        (long long)v, kind[v], x[3 * v], x[3 * v + 1], x[3 * v + 2]);
        }
    free(ok);
    return wrong;
}

/* The mesh with the default options, or (adaptive) with the adaptive lattice. */
static void mesh_and_check(const fm_model *model, const double *volumes, int nr, int adaptive,
                           int64_t bad_bound, int64_t tet_bound)
{
    fm_options o;
    fm_options_default(&o);
    if (adaptive)
        o.lattice = FM_LATTICE_ADAPTIVE;
    fm_mesh *mesh = NULL;
    fm_error e;
    const fm_status s = fm_mesh_build(model, &o, &mesh, &e);
    CHECK(s == FM_OK);
    if (s != FM_OK) {
        fprintf(stderr, "fm_mesh_build: %s\n", e.message);
        return;
    }
    const check_model cm = {model->num_vertices, model->xyz,         model->num_faces,
                            model->face_offsets, model->face_vertices, model->fragment,
                            model->region_positive, model->region_negative};
    char report[4096];
    const int failed = check_constrained_mesh(&cm, mesh, volumes, nr, NULL, report,
                                              sizeof report);
    if (failed)
        fprintf(stderr, "%s", report);
    CHECK(failed == 0);
    fm_statistics st;
    fm_mesh_statistics(mesh, &st);
    const int64_t bad = bad_tets(mesh, o.bad_min_dihedral, o.bad_max_dihedral);
    fprintf(stderr, "%s mesh: %lld tets, Steiner edge %lld face %lld volume %lld, bad "
                    "%lld (counted here %lld), forced %lld, improvement %.2f s\n",
            adaptive ? "adaptive" : "default", (long long)st.tets,
            (long long)st.steiner[FM_POINT_EDGE],
            (long long)st.steiner[FM_POINT_FACE], (long long)st.steiner[FM_POINT_VOLUME],
            (long long)st.bad_after, (long long)bad, (long long)st.bad_forced,
            st.seconds_improve);
    CHECK(st.steiner[FM_POINT_FACE] > 0);
    CHECK(st.steiner[FM_POINT_EDGE] > 0);
    CHECK(bad <= bad_bound);
    CHECK(st.bad_after - st.bad_forced <= bad_bound);
    CHECK(st.tets > 0 && st.tets <= tet_bound);
    CHECK(check_boundary_points(model, mesh) == 0);
    fm_mesh_free(mesh);
}

int main(void)
{
    const char *vtp = FRAGMESH_DATA_DIR "/box_fine_sheets.vtp";
    const char *json = FRAGMESH_DATA_DIR "/box_fine_sheets.json";
    fm_model *model = NULL;
    char err[512];
    if (read_fragment_vtp(vtp, &model, err, sizeof err) != 0) {
        fprintf(stderr, "%s: %s\n", vtp, err);
        CHECK(0);
        return ref_report("test_sizing_large_faces");
    }
    double volumes[8];
    const int nr = read_volumes(json, volumes, 8);
    CHECK(nr == 2);

    check_sizing_points(model, 0);
    check_sizing_points(model, 1);

    mesh_and_check(model, volumes, nr, 0, BAD_BOUND, TET_BOUND);
    mesh_and_check(model, volumes, nr, 1, ADAPTIVE_BAD_BOUND, ADAPTIVE_TET_BOUND);
    fm_model_free(model);
    return ref_report("test_sizing_large_faces");
}
