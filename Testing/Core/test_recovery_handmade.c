/* pending_recovery_handmade.c -- the constrained mesher (fm_mesh_build, no lattice, no
 * improvement) on the hand-made models of issue 3, each checked by the independent mesh
 * checker (support_mesh_check.c) against region volumes the test computes from the
 * model's construction (box dimensions, tet volumes), not from the mesher:
 *   a cube; two cubes sharing a face; a box cut by an inclined plane; a box with a
 *   dangling square fault; Schonhardt's twisted prism (needs Steiner points); three tets
 *   around an axis whose edge is missing from the Delaunay tetrahedralization; a cube
 *   with a cube inside it (nested regions).
 * Named pending_ until the mesher lands; the lead renames it test_. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fragmesh.h"
#include "reference.h"
#include "support_mesh_check.h"

#define PI 3.14159265358979323846
#define MAXV 64
#define MAXF 64

typedef struct model {
    const char *name;
    double xyz[3 * MAXV];
    int64_t nv;
    int64_t offs[MAXF + 1], fv[4 * MAXF];
    int32_t frag[MAXF], rp[MAXF], rn[MAXF];
    int64_t nf;
    int n_regions;
    double volume[4];     /* expected, from the construction */
    int needs_steiner;    /* no tetrahedralization without Steiner points exists */
    int64_t missing_a, missing_b; /* an input edge absent from the Delaunay mesh, or -1 */
} model;

static void init(model *m, const char *name)
{
    memset(m, 0, sizeof *m);
    m->name = name;
    m->missing_a = m->missing_b = -1;
}

static int64_t vertex(model *m, double x, double y, double z)
{
    for (int64_t i = 0; i < m->nv; i++)
        if (m->xyz[3 * i] == x && m->xyz[3 * i + 1] == y && m->xyz[3 * i + 2] == z)
            return i;
    m->xyz[3 * m->nv] = x;
    m->xyz[3 * m->nv + 1] = y;
    m->xyz[3 * m->nv + 2] = z;
    return m->nv++;
}

/* A planar convex face through the given points, turned so that its normal points away
 * from the point `from` (a point of region rn, or the far side of a dangling face). */
static void face(model *m, const double (*p)[3], int n, const double *from, int32_t rp,
                 int32_t rn)
{
    int64_t v[8];
    double nw[3] = {0, 0, 0}, c[3] = {0, 0, 0};
    for (int k = 0; k < n; k++) {
        v[k] = vertex(m, p[k][0], p[k][1], p[k][2]);
        const double *a = p[k], *b = p[(k + 1) % n];
        nw[0] += (a[1] - b[1]) * (a[2] + b[2]);
        nw[1] += (a[2] - b[2]) * (a[0] + b[0]);
        nw[2] += (a[0] - b[0]) * (a[1] + b[1]);
        for (int i = 0; i < 3; i++)
            c[i] += a[i] / n;
    }
    const int flip = nw[0] * (c[0] - from[0]) + nw[1] * (c[1] - from[1]) +
                     nw[2] * (c[2] - from[2]) < 0;
    m->offs[m->nf + 1] = m->offs[m->nf] + n;
    for (int k = 0; k < n; k++)
        m->fv[m->offs[m->nf] + k] = v[flip ? n - 1 - k : k];
    m->frag[m->nf] = (int32_t)m->nf;
    m->rp[m->nf] = rp;
    m->rn[m->nf] = rn;
    m->nf++;
}

/* The 6 sides of the box lo..hi as quads, normals out of the box. */
static void box(model *m, const double *lo, const double *hi, int32_t out, int32_t in)
{
    const double mid[3] = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
    for (int axis = 0; axis < 3; axis++)
        for (int side = 0; side < 2; side++) {
            double q[4][3];
            static const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
            for (int k = 0; k < 4; k++) {
                q[k][axis] = side ? hi[axis] : lo[axis];
                const int a = (axis + 1) % 3, b = (axis + 2) % 3;
                q[k][a] = corner[k][0] ? hi[a] : lo[a];
                q[k][b] = corner[k][1] ? hi[b] : lo[b];
            }
            face(m, (const double(*)[3])q, 4, mid, out, in);
        }
}

static void make_cube(model *m)
{
    init(m, "cube");
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    box(m, lo, hi, FM_EXTERIOR, 0);
    m->n_regions = 1;
    m->volume[0] = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
}

static void make_two_cubes(model *m)
{
    init(m, "two_cubes");
    const double c0[3] = {0.5, 0.5, 0.5}, c1[3] = {1.5, 0.5, 0.5};
    for (int r = 0; r < 2; r++) {
        const double *c = r ? c1 : c0;
        for (int axis = 0; axis < 3; axis++)
            for (int side = 0; side < 2; side++) {
                if (axis == 0 && side == 1 - r)
                    continue; /* the shared face x = 1, once below */
                double q[4][3];
                static const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
                for (int k = 0; k < 4; k++) {
                    q[k][axis] = c[axis] + (side ? 0.5 : -0.5);
                    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
                    q[k][a] = c[a] + (corner[k][0] ? 0.5 : -0.5);
                    q[k][b] = c[b] + (corner[k][1] ? 0.5 : -0.5);
                }
                face(m, (const double(*)[3])q, 4, c, FM_EXTERIOR, r);
            }
    }
    const double shared[4][3] = {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}};
    face(m, shared, 4, c0, 1, 0);
    m->n_regions = 2;
    m->volume[0] = m->volume[1] = 1.0;
}

/* The box [0,2]x[0,1]x[0,1] cut by the plane x = CUT0 + (CUT1 - CUT0) z. */
#define CUT0 0.8
#define CUT1 1.2
static void make_box_cut_by_plane(model *m)
{
    init(m, "box_cut_by_plane");
    const double iw[3] = {0.4, 0.5, 0.5}, ie[3] = {1.6, 0.5, 0.5};
    for (int s = 0; s < 2; s++) {
        const double y = s;
        const double w[4][3] = {{0, y, 0}, {CUT0, y, 0}, {CUT1, y, 1}, {0, y, 1}};
        const double e[4][3] = {{CUT0, y, 0}, {2, y, 0}, {2, y, 1}, {CUT1, y, 1}};
        face(m, w, 4, iw, FM_EXTERIOR, 0);
        face(m, e, 4, ie, FM_EXTERIOR, 1);
    }
    const double bw[4][3] = {{0, 0, 0}, {CUT0, 0, 0}, {CUT0, 1, 0}, {0, 1, 0}};
    const double be[4][3] = {{CUT0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {CUT0, 1, 0}};
    const double tw[4][3] = {{0, 0, 1}, {CUT1, 0, 1}, {CUT1, 1, 1}, {0, 1, 1}};
    const double te[4][3] = {{CUT1, 0, 1}, {2, 0, 1}, {2, 1, 1}, {CUT1, 1, 1}};
    const double xw[4][3] = {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};
    const double xe[4][3] = {{2, 0, 0}, {2, 1, 0}, {2, 1, 1}, {2, 0, 1}};
    const double cut[4][3] = {{CUT0, 0, 0}, {CUT0, 1, 0}, {CUT1, 1, 1}, {CUT1, 0, 1}};
    face(m, bw, 4, iw, FM_EXTERIOR, 0);
    face(m, be, 4, ie, FM_EXTERIOR, 1);
    face(m, tw, 4, iw, FM_EXTERIOR, 0);
    face(m, te, 4, ie, FM_EXTERIOR, 1);
    face(m, xw, 4, iw, FM_EXTERIOR, 0);
    face(m, xe, 4, ie, FM_EXTERIOR, 1);
    face(m, cut, 4, iw, 1, 0);
    m->n_regions = 2;
    /* the west part is a prism over the trapezoid with parallel sides CUT0 and CUT1 */
    m->volume[0] = 0.5 * (CUT0 + CUT1) * 1.0 * 1.0;
    m->volume[1] = 2.0 * 1.0 * 1.0 - m->volume[0];
}

static void make_box_dangling_square(model *m)
{
    init(m, "box_dangling_square");
    const double lo[3] = {0, 0, 0}, hi[3] = {2, 2, 2};
    box(m, lo, hi, FM_EXTERIOR, 0);
    const double sq[4][3] = {{0.5, 0.5, 1}, {1.5, 0.5, 1}, {1.5, 1.5, 1}, {0.5, 1.5, 1}};
    const double below[3] = {1, 1, 0};
    face(m, sq, 4, below, 0, 0);
    m->n_regions = 1;
    m->volume[0] = 8.0;
}

/* Schonhardt's prism: the unit triangle at z = 0 and the same turned by 30 degrees at
 * z = 1; each side quad is split along its reflex diagonal. The test checks that the
 * diagonals it picks are reflex (the far vertex lies outside the first triangle's plane),
 * so the model really has no tetrahedralization without Steiner points. */
static void make_schonhardt(model *m)
{
    init(m, "schonhardt");
    const double tw = 30.0 * PI / 180.0;
    int64_t a[3], b[3];
    for (int i = 0; i < 3; i++)
        a[i] = vertex(m, cos(2 * PI * i / 3), sin(2 * PI * i / 3), 0.0);
    for (int i = 0; i < 3; i++)
        b[i] = vertex(m, cos(2 * PI * i / 3 + tw), sin(2 * PI * i / 3 + tw), 1.0);
    int64_t tris[8][3] = {{a[0], a[2], a[1]}, {b[0], b[1], b[2]}};
    int nt = 2, reflex = 0;
    for (int i = 0; i < 3; i++) {
        const int j = (i + 1) % 3;
        /* diagonal a_i b_j: (a_i a_j b_j), (a_i b_j b_i); else a_j b_i: (a_i a_j b_i), (a_j b_j b_i) */
        const int64_t c1[2][3] = {{a[i], a[j], b[j]}, {a[i], b[j], b[i]}};
        const int64_t c2[2][3] = {{a[i], a[j], b[i]}, {a[j], b[j], b[i]}};
        const double *X = m->xyz;
        const int64_t(*pick)[3] =
            ref_orient3d(X + 3 * c1[0][0], X + 3 * c1[0][1], X + 3 * c1[0][2], X + 3 * b[i]) > 0
                ? c1
                : c2;
        const int64_t far = pick == c1 ? b[i] : b[j];
        reflex += ref_orient3d(X + 3 * pick[0][0], X + 3 * pick[0][1], X + 3 * pick[0][2],
                               X + 3 * far) > 0;
        memcpy(tris[nt++], pick[0], sizeof pick[0]);
        memcpy(tris[nt++], pick[1], sizeof pick[1]);
    }
    CHECK(reflex == 3);
    for (int t = 0; t < nt; t++) {
        m->offs[m->nf + 1] = m->offs[m->nf] + 3;
        memcpy(m->fv + m->offs[m->nf], tris[t], 3 * sizeof(int64_t));
        m->frag[m->nf] = 0;
        m->rp[m->nf] = FM_EXTERIOR;
        m->rn[m->nf] = 0;
        m->nf++;
    }
    m->n_regions = 1;
    /* volume: the tets from the axis point (0, 0, 0.5) to each boundary triangle,
     * signed, with the reference code's exact tet volumes */
    const double o[3] = {0, 0, 0.5};
    double v6 = 0;
    for (int t = 0; t < nt; t++)
        v6 += ref_tet_volume6(o, m->xyz + 3 * tris[t][0], m->xyz + 3 * tris[t][1],
                              m->xyz + 3 * tris[t][2]);
    m->volume[0] = v6 / 6.0;
    m->needs_steiner = 1;
}

static void make_nested_cubes(model *m)
{
    init(m, "nested_cubes");
    const double lo[3] = {0, 0, 0}, hi[3] = {3, 3, 3}, ilo[3] = {1, 1, 1}, ihi[3] = {2, 2, 2};
    box(m, lo, hi, FM_EXTERIOR, 1);
    box(m, ilo, ihi, 1, 0);
    m->n_regions = 2;
    m->volume[0] = 1.0;
    m->volume[1] = 27.0 - 1.0;
}

/* Three tets (a, b, c_i, c_i+1) around the axis ab; every sphere through a and b holds an
 * equator point, so the edge ab is not Delaunay (the test also checks it on the
 * Delaunay tetrahedralization of the points). */
static void make_three_fins(model *m)
{
    init(m, "three_fins");
    const double A[3] = {0, 0, -1}, B[3] = {0, 0, 1};
    double C[3][3], in[3][3];
    for (int i = 0; i < 3; i++) {
        C[i][0] = 0.5 * cos(2 * PI * i / 3 + 0.1);
        C[i][1] = 0.5 * sin(2 * PI * i / 3 + 0.1);
        C[i][2] = 0.0;
    }
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            in[i][k] = (A[k] + B[k] + C[i][k] + C[(i + 1) % 3][k]) / 4;
    for (int i = 0; i < 3; i++) {
        const int j = (i + 1) % 3;
        const double low[3][3] = {{A[0], A[1], A[2]}, {C[i][0], C[i][1], C[i][2]},
                                  {C[j][0], C[j][1], C[j][2]}};
        const double up[3][3] = {{B[0], B[1], B[2]}, {C[i][0], C[i][1], C[i][2]},
                                 {C[j][0], C[j][1], C[j][2]}};
        const double fin[3][3] = {{A[0], A[1], A[2]}, {B[0], B[1], B[2]},
                                  {C[j][0], C[j][1], C[j][2]}};
        face(m, low, 3, in[i], FM_EXTERIOR, i);
        face(m, up, 3, in[i], FM_EXTERIOR, i);
        face(m, fin, 3, in[i], j, i); /* between region i and region j */
    }
    m->n_regions = 3;
    for (int i = 0; i < 3; i++)
        m->volume[i] = fabs(ref_tet_volume6(A, B, C[i], C[(i + 1) % 3])) / 6.0;
    m->missing_a = vertex(m, A[0], A[1], A[2]);
    m->missing_b = vertex(m, B[0], B[1], B[2]);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Is the edge ab an edge of the Delaunay tetrahedralization of the model's vertices? */
static int delaunay_has_edge(const model *m, int64_t a, int64_t b)
{
    fm_delaunay *d = NULL;
    fm_error err;
    if (fm_delaunay_create(m->xyz, m->nv, NULL, &d, &err) != FM_OK) {
        fprintf(stderr, "%s: fm_delaunay_create: %s\n", m->name, err.message);
        CHECK(0);
        return -1;
    }
    int found = 0;
    for (int64_t t = 0; t < fm_delaunay_num_tets(d); t++) {
        int32_t v[4];
        fm_delaunay_tet(d, t, v, NULL);
        int ha = 0, hb = 0;
        for (int i = 0; i < 4; i++) {
            ha |= v[i] == a;
            hb |= v[i] == b;
        }
        found |= ha && hb;
    }
    fm_delaunay_free(d);
    return found;
}

static void run(model *m)
{
    check_model cm = {m->nv, m->xyz, m->nf, m->offs, m->fv, m->frag, m->rp, m->rn};
    /* the checker's divergence volumes agree with the construction (tests the test) */
    double dv[4];
    CHECK(check_model_region_volumes(&cm, dv, m->n_regions) == m->n_regions);
    for (int r = 0; r < m->n_regions; r++)
        CHECK(fabs(dv[r] - m->volume[r]) <= 1e-12 * m->volume[r]);
    if (m->missing_a >= 0)
        CHECK(delaunay_has_edge(m, m->missing_a, m->missing_b) == 0);

    fm_model *fm = NULL;
    CHECK(check_model_to_fm(&cm, &fm) == FM_OK);
    if (!fm)
        return;
    fm_options opt;
    fm_options_default(&opt);
    opt.lattice = FM_LATTICE_NONE;
    opt.improve = 0;
    fm_mesh *mesh = NULL;
    fm_error err;
    const double t0 = now();
    const fm_status st = fm_mesh_build(fm, &opt, &mesh, &err);
    const double dt = now() - t0;
    fm_model_free(fm);
    if (st != FM_OK) {
        fprintf(stderr, "%s: fm_mesh_build failed: %s: %s\n", m->name, fm_status_name(st),
                err.message);
        CHECK(st == FM_OK);
        return;
    }
    fm_statistics s;
    fm_mesh_statistics(mesh, &s);
    const int64_t steiner = fm_mesh_num_points(mesh) - m->nv;
    printf("%-20s %8.4f s  %6lld points  %7lld tets  %5lld Steiner (edge %lld, face %lld, "
           "volume %lld)\n", m->name, dt, (long long)fm_mesh_num_points(mesh),
           (long long)fm_mesh_num_tets(mesh), (long long)steiner,
           (long long)s.steiner[FM_POINT_EDGE], (long long)s.steiner[FM_POINT_FACE],
           (long long)s.steiner[FM_POINT_VOLUME]);
    char report[4096];
    const int nfail = check_constrained_mesh(&cm, mesh, m->volume, m->n_regions, NULL, report,
                                             sizeof report);
    if (nfail != 0)
        fprintf(stderr, "%s:\n%s", m->name, report);
    CHECK(nfail == 0);
    if (m->needs_steiner)
        CHECK(steiner > 0);
    /* the point kinds: input vertices first, then Steiner points of a Steiner kind */
    const uint8_t *kind = fm_mesh_point_kinds(mesh);
    for (int64_t i = 0; i < fm_mesh_num_points(mesh); i++)
        CHECK((i < m->nv) == (kind[i] == FM_POINT_INPUT));
    fm_mesh_free(mesh);
}

int main(void)
{
    static model m;
    void (*makers[])(model *) = {make_cube, make_two_cubes, make_box_cut_by_plane,
                                 make_box_dangling_square, make_schonhardt, make_three_fins,
                                 make_nested_cubes};
    for (size_t k = 0; k < sizeof makers / sizeof makers[0]; k++) {
        makers[k](&m);
        run(&m);
    }
    return ref_report("recovery_handmade");
}
