/*
 * test_improve_ops.c -- the improvement stage (Mesher/src/improve) on hand-made
 * configurations with a known defect and on bigger meshes, checked against properties
 * computed here independently of the code under test:
 *   - every tet positively oriented (exact reference orient3d);
 *   - the meshed volume of every region unchanged, as an exact rational sum of the tets'
 *     determinants (exactly equal when the constraints are axis-aligned, to 1e-12 otherwise);
 *   - the mesh conforming (no face in more than two tets) with the same boundary faces;
 *   - every constrained triangle still a face of the mesh;
 *   - INPUT points unmoved; FACE points on their plane and EDGE points on their line to a
 *     few ulps (exactly for axis-aligned ones);
 *   - the worst smallest sine (computed here by a different formula) never lower;
 *   - the operation expected on the configuration is the one that happened, and the bad
 *     tets (counted here) do not increase.
 */
#include <gmp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "improve/improve.h"
#include "reference.h"
#include "support_improve_check.h"

/* ------------------------------------------------------------------ configurations */
typedef struct {
    int64_t np, nt, ntri;
    double xyz[3 * 4096];
    uint8_t kind[4096];
    double geom[9 * 4096];     /* the test's own expectation: plane / line per point */
    /* the constraint record handed to the improvement */
    int64_t owner[4096];
    int64_t nit, corners[3 * 64];  /* input triangles */
    int64_t nie, ends[2 * 64];     /* input edges */
    int64_t tedges[3 * 64];        /* per input triangle its edges (with_edges set) */
    int with_edges;
    int64_t tri_input_now;          /* the input triangle add_tri records */
    int64_t *tets;
    int32_t *reg;
    int64_t *tri, *tri_input;
    int64_t tcap, tricap;
} config;

static config *config_new(void)
{
    config *c = calloc(1, sizeof *c);
    c->tcap = 64;
    c->tricap = 64;
    c->tets = malloc((size_t)c->tcap * 4 * sizeof *c->tets);
    c->reg = malloc((size_t)c->tcap * sizeof *c->reg);
    c->tri = malloc((size_t)c->tricap * 3 * sizeof *c->tri);
    c->tri_input = malloc((size_t)c->tricap * sizeof *c->tri_input);
    return c;
}

static void config_free(config *c)
{
    free(c->tets);
    free(c->reg);
    free(c->tri);
    free(c->tri_input);
    free(c);
}

static int64_t add_point(config *c, double x, double y, double z, int kind)
{
    c->xyz[3 * c->np] = x;
    c->xyz[3 * c->np + 1] = y;
    c->xyz[3 * c->np + 2] = z;
    c->kind[c->np] = (uint8_t)kind;
    return c->np++;
}

/* The input triangle with these corners (added when new); the next add_tri calls record
 * their triangles as parts of it. */
static int64_t input_triangle(config *c, int64_t a, int64_t b, int64_t d)
{
    for (int64_t i = 0; i < c->nit; i++)
        if (c->corners[3 * i] == a && c->corners[3 * i + 1] == b && c->corners[3 * i + 2] == d)
            return c->tri_input_now = i;
    c->corners[3 * c->nit] = a;
    c->corners[3 * c->nit + 1] = b;
    c->corners[3 * c->nit + 2] = d;
    return c->tri_input_now = c->nit++;
}

static int64_t input_edge(config *c, int64_t a, int64_t b)
{
    for (int64_t i = 0; i < c->nie; i++)
        if ((c->ends[2 * i] == a && c->ends[2 * i + 1] == b) ||
            (c->ends[2 * i] == b && c->ends[2 * i + 1] == a))
            return i;
    c->ends[2 * c->nie] = a;
    c->ends[2 * c->nie + 1] = b;
    return c->nie++;
}

/* The edges of every input triangle so far, (0,1) (1,2) (2,0), for the forced causes. */
static void record_triangle_edges(config *c)
{
    for (int64_t i = 0; i < c->nit; i++)
        for (int k = 0; k < 3; k++)
            c->tedges[3 * i + k] =
                input_edge(c, c->corners[3 * i + k], c->corners[3 * i + (k + 1) % 3]);
    c->with_edges = 1;
}

/* FACE point v lies in input triangle tri: the expectation is the plane of its corners. */
static void set_face(config *c, int64_t v, int64_t tri)
{
    c->owner[v] = tri;
    for (int q = 0; q < 3; q++)
        memcpy(&c->geom[9 * v + 3 * q], &c->xyz[3 * c->corners[3 * tri + q]], 3 * sizeof(double));
}

/* EDGE point v lies on the input edge (a, b). */
static void set_edge(config *c, int64_t v, int64_t a, int64_t b)
{
    c->owner[v] = input_edge(c, a, b);
    memcpy(&c->geom[9 * v], &c->xyz[3 * a], 3 * sizeof(double));
    memcpy(&c->geom[9 * v + 3], &c->xyz[3 * b], 3 * sizeof(double));
    memset(&c->geom[9 * v + 6], 0, 3 * sizeof(double));
}

/* Appends the tet, ordered to be positively oriented (checked exactly). */
static void add_tet(config *c, int64_t a, int64_t b, int64_t d, int64_t e, int32_t region)
{
    if (c->nt == c->tcap) {
        c->tcap *= 2;
        c->tets = realloc(c->tets, (size_t)c->tcap * 4 * sizeof *c->tets);
        c->reg = realloc(c->reg, (size_t)c->tcap * sizeof *c->reg);
    }
    const int o = ref_orient3d(&c->xyz[3 * a], &c->xyz[3 * b], &c->xyz[3 * d], &c->xyz[3 * e]);
    CHECK(o != 0);
    int64_t *t = &c->tets[4 * c->nt];
    t[0] = a;
    t[1] = o > 0 ? b : d;
    t[2] = o > 0 ? d : b;
    t[3] = e;
    c->reg[c->nt++] = region;
}

static void add_tri(config *c, int64_t a, int64_t b, int64_t d)
{
    if (c->ntri == c->tricap) {
        c->tricap *= 2;
        c->tri = realloc(c->tri, (size_t)c->tricap * 3 * sizeof *c->tri);
        c->tri_input = realloc(c->tri_input, (size_t)c->tricap * sizeof *c->tri_input);
    }
    c->tri_input[c->ntri] = c->tri_input_now;
    c->tri[3 * c->ntri] = a;
    c->tri[3 * c->ntri + 1] = b;
    c->tri[3 * c->ntri + 2] = d;
    c->ntri++;
}

/* ------------------------------------------------------------------ independent quality */
/* The dihedral angle at edge (p, q) between the half-planes towards r and s, from the
 * components of r - p and s - p perpendicular to the edge (not the area-vector formula
 * of quality.c). */
static void edge_angle(const double *p, const double *q, const double *r, const double *s,
                       double *deg, double *sine)
{
    double e[3], u[3], w[3];
    for (int k = 0; k < 3; k++) {
        e[k] = q[k] - p[k];
        u[k] = r[k] - p[k];
        w[k] = s[k] - p[k];
    }
    const double ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    const double ue = (u[0] * e[0] + u[1] * e[1] + u[2] * e[2]) / ee;
    const double we = (w[0] * e[0] + w[1] * e[1] + w[2] * e[2]) / ee;
    for (int k = 0; k < 3; k++) {
        u[k] -= ue * e[k];
        w[k] -= we * e[k];
    }
    const double uu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    const double ww = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    const double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                         u[0] * w[1] - u[1] * w[0]};
    const double cr = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    const double dt = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
    *sine = cr / (uu * ww);
    *deg = atan2(cr, dt) * (180.0 / 3.14159265358979323846);
}

static void tet_quality(const double *xyz, const int64_t *t, double *sine, double *lo, double *hi)
{
    static const int E[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    *sine = 2;
    *lo = 180;
    *hi = 0;
    for (int e = 0; e < 6; e++) {
        double d, s;
        edge_angle(&xyz[3 * t[E[e][0]]], &xyz[3 * t[E[e][1]]], &xyz[3 * t[E[e][2]]],
                   &xyz[3 * t[E[e][3]]], &d, &s);
        *sine = fmin(*sine, s);
        *lo = fmin(*lo, d);
        *hi = fmax(*hi, d);
    }
}

typedef struct {
    double worst_sine;
    int64_t bad;
} quality_summary;

static quality_summary summarize(const double *xyz, const int64_t *tets, int64_t nt)
{
    quality_summary q = {2, 0};
    for (int64_t t = 0; t < nt; t++) {
        double s, lo, hi;
        tet_quality(xyz, &tets[4 * t], &s, &lo, &hi);
        q.worst_sine = fmin(q.worst_sine, s);
        q.bad += lo < 10.0 || hi > 165.0;
    }
    return q;
}

/* ------------------------------------------------------------------ exact volumes */
static void det6(mpq_t out, const double *a, const double *b, const double *c, const double *d)
{
    mpq_t m[9], t, u;
    for (int k = 0; k < 9; k++)
        mpq_init(m[k]);
    mpq_init(t);
    mpq_init(u);
    const double *q[3] = {b, c, d};
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++) {
            mpq_set_d(m[3 * r + k], q[r][k]);
            mpq_set_d(t, a[k]);
            mpq_sub(m[3 * r + k], m[3 * r + k], t);
        }
    mpq_set_ui(out, 0, 1);
    for (int k = 0; k < 3; k++) { /* cofactor expansion along the first row */
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        mpq_mul(t, m[3 + k1], m[6 + k2]);
        mpq_mul(u, m[3 + k2], m[6 + k1]);
        mpq_sub(t, t, u);
        mpq_mul(t, t, m[k]);
        mpq_add(out, out, t);
    }
    for (int k = 0; k < 9; k++)
        mpq_clear(m[k]);
    mpq_clear(t);
    mpq_clear(u);
}

#define MAX_REGIONS 8
static void region_volumes(const double *xyz, const int64_t *tets, const int32_t *reg, int64_t nt,
                           mpq_t *vol)
{
    mpq_t d;
    mpq_init(d);
    for (int r = 0; r < MAX_REGIONS; r++)
        mpq_set_ui(vol[r], 0, 1);
    for (int64_t t = 0; t < nt; t++) {
        const int64_t *v = &tets[4 * t];
        det6(d, &xyz[3 * v[0]], &xyz[3 * v[1]], &xyz[3 * v[2]], &xyz[3 * v[3]]);
        const int r = reg ? reg[t] : 0;
        CHECK(r >= 0 && r < MAX_REGIONS);
        if (r >= 0 && r < MAX_REGIONS)
            mpq_add(vol[r], vol[r], d);
    }
    mpq_clear(d);
}

/* ------------------------------------------------------------------ the checks */
typedef struct {
    int exact_volume;   /* constraints axis-aligned: volumes must be exactly equal */
    int same_boundary;  /* no peel-off: the boundary faces are unchanged */
    int wrong_record;   /* the record disagrees with the walls: constrained points stay */
} expectations;

static void check_result(const config *c, const fm_improve_result *r, expectations ex,
                         const char *name)
{
    int64_t fails0 = ref_failures;
    /* point insertion renumbers: compare through the map */
    int64_t *map = check_improve_points(c->np, c->xyz, c->kind, r);
    int64_t *tri0 = remap_indices(c->tri, 3 * c->ntri, map);
    /* orientation */
    for (int64_t t = 0; t < r->num_tets; t++) {
        const int64_t *v = &r->tets[4 * t];
        CHECK(ref_orient3d(&r->xyz[3 * v[0]], &r->xyz[3 * v[1]], &r->xyz[3 * v[2]],
                           &r->xyz[3 * v[3]]) > 0);
    }
    /* volumes per region */
    if (ex.same_boundary) {
        mpq_t before[MAX_REGIONS], after[MAX_REGIONS], diff;
        for (int k = 0; k < MAX_REGIONS; k++) {
            mpq_init(before[k]);
            mpq_init(after[k]);
        }
        mpq_init(diff);
        region_volumes(c->xyz, c->tets, c->reg, c->nt, before);
        region_volumes(r->xyz, r->tets, r->regions, r->num_tets, after);
        for (int k = 0; k < MAX_REGIONS; k++) {
            if (ex.exact_volume) {
                CHECK(mpq_equal(before[k], after[k]));
            } else {
                mpq_sub(diff, before[k], after[k]);
                const double d = fabs(mpq_get_d(diff)), v = fabs(mpq_get_d(before[k]));
                CHECK(d <= 1e-12 * (v + 1e-300) || (d == 0 && v == 0));
            }
        }
        for (int k = 0; k < MAX_REGIONS; k++) {
            mpq_clear(before[k]);
            mpq_clear(after[k]);
        }
        mpq_clear(diff);
    }
    /* conformity and boundary */
    int64_t nb0, nb1;
    triple *b0 = mapped_boundary(c->tets, c->nt, map, &nb0);
    triple *b1 = boundary_faces(r->tets, r->num_tets, &nb1);
    if (ex.same_boundary) {
        CHECK(nb0 == nb1);
        for (int64_t i = 0; i < nb0 && i < nb1; i++)
            CHECK(cmp_triple(&b0[i], &b1[i]) == 0);
    }
    free(b0);
    free(b1);
    /* constrained triangles still faces */
    int64_t nf;
    triple *faces = all_faces(r->tets, r->num_tets, &nf);
    for (int64_t i = 0; i < c->ntri; i++) {
        triple k = make_triple(tri0[3 * i], tri0[3 * i + 1], tri0[3 * i + 2]);
        CHECK(bsearch(&k, faces, (size_t)nf, sizeof *faces, cmp_triple) != NULL);
    }
    free(faces);
    /* points on their constraints */
    for (int64_t v = 0; v < c->np; v++) {
        if (!map || map[v] < 0)
            continue; /* removed (checked to be a free point) */
        const double *p = &r->xyz[3 * map[v]], *p0 = &c->xyz[3 * v], *g = &c->geom[9 * v];
        const double scale = fabs(p[0]) + fabs(p[1]) + fabs(p[2]) + fabs(g[0]) + fabs(g[1]) +
                             fabs(g[2]) + 1e-300;
        if (c->kind[v] == FM_POINT_INPUT) {
            CHECK(p[0] == p0[0] && p[1] == p0[1] && p[2] == p0[2]);
        } else if (ex.wrong_record) {
            CHECK(p[0] == p0[0] && p[1] == p0[1] && p[2] == p0[2]);
        } else if (c->kind[v] == FM_POINT_FACE) {
            double u[3], w[3], n[3], d[3];
            for (int k = 0; k < 3; k++) {
                u[k] = g[3 + k] - g[k];
                w[k] = g[6 + k] - g[k];
                d[k] = p[k] - g[k];
            }
            n[0] = u[1] * w[2] - u[2] * w[1];
            n[1] = u[2] * w[0] - u[0] * w[2];
            n[2] = u[0] * w[1] - u[1] * w[0];
            const double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            const double dist = fabs(n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / nl;
            CHECK(dist <= 16 * 2.220446049250313e-16 * scale);
            if (ex.exact_volume) /* axis-aligned plane: exactly on it */
                CHECK(ref_orient3d(g, g + 3, g + 6, p) == 0);
        } else if (c->kind[v] == FM_POINT_EDGE) {
            double u[3], d[3];
            for (int k = 0; k < 3; k++) {
                u[k] = g[3 + k] - g[k];
                d[k] = p[k] - g[k];
            }
            const double x[3] = {u[1] * d[2] - u[2] * d[1], u[2] * d[0] - u[0] * d[2],
                                 u[0] * d[1] - u[1] * d[0]};
            const double dist = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) /
                                sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
            CHECK(dist <= 16 * 2.220446049250313e-16 * scale);
            for (int k = 0; k < 3 && ex.exact_volume; k++)
                if (u[k] == 0)
                    CHECK(p[k] == g[k]);
        }
    }
    /* quality never lower; bad tets not more */
    const quality_summary q0 = summarize(c->xyz, c->tets, c->nt);
    const quality_summary q1 = summarize(r->xyz, r->tets, r->num_tets);
    CHECK(q1.worst_sine >= q0.worst_sine - 1e-12);
    CHECK(q1.bad <= q0.bad);
    CHECK(r->stats.bad_before == q0.bad);
    CHECK(r->stats.bad_after == q1.bad);
    free(map);
    free(tri0);
    printf("%-28s tets %4lld -> %4lld  bad %3lld -> %3lld (forced %lld -> %lld)  worst sine "
           "%.4f -> %.4f  smooth %lld 2-3 %lld 3-2 %lld 4-4 %lld ins %lld peel %lld  %.3f s%s\n",
           name, (long long)c->nt, (long long)r->num_tets, (long long)q0.bad, (long long)q1.bad,
           (long long)r->stats.forced_before, (long long)r->stats.forced_after, q0.worst_sine,
           q1.worst_sine, (long long)r->stats.smoothed, (long long)r->stats.flips23,
           (long long)r->stats.flips32, (long long)r->stats.flips44,
           (long long)r->stats.inserted, (long long)r->stats.peeled, r->stats.seconds, ref_failures > fails0 ? "  FAILED" : "");
}

static fm_improve_input input_of(const config *c)
{
    fm_improve_input in;
    fm_improve_input_default(&in);
    in.num_points = c->np;
    in.xyz = c->xyz;
    in.kind = c->kind;
    if (c->nit > 0) { /* the record; without it FACE and EDGE points are fixed */
        in.owner = c->owner;
        in.num_input_triangles = c->nit;
        in.input_triangle_corners = c->corners;
        in.num_input_edges = c->nie;
        in.input_edge_ends = c->ends;
        in.triangle_input = c->tri_input;
        if (c->with_edges)
            in.input_triangle_edges = c->tedges;
    }
    in.num_tets = c->nt;
    in.tets = c->tets;
    in.regions = c->reg;
    in.num_triangles = c->ntri;
    in.triangles = c->tri;
    in.smooth_worth = 2; /* the operations are under test: smooth every movable vertex */
    return in;
}

static int run(const config *c, fm_improve_input *in, fm_improve_result *r, expectations ex,
               const char *name)
{
    fm_error e;
    const fm_status s = fm_improve(in, r, &e);
    CHECK(s == FM_OK);
    if (s != FM_OK) {
        fprintf(stderr, "%s: %s\n", name, e.message);
        return 0;
    }
    check_result(c, r, ex, name);
    return 1;
}

/* ------------------------------------------------------------------ hand-made cases */
/* Two flat tets on an equilateral triangle: the 2-3 flip makes three good tets. With the
 * shared face constrained, or the two tets in different regions, nothing may change. */
static void test_flip23(void)
{
    for (int variant = 0; variant < 3; variant++) {
        config *c = config_new();
        const int64_t a = add_point(c, 0, 0, 0, FM_POINT_INPUT);
        const int64_t b = add_point(c, 1, 0, 0, FM_POINT_INPUT);
        const int64_t d = add_point(c, 0.5, 0.8660254037844386, 0, FM_POINT_INPUT);
        const int64_t p = add_point(c, 0.5, 0.2886751345948129, 0.05, FM_POINT_INPUT);
        const int64_t q = add_point(c, 0.52, 0.27, -0.06, FM_POINT_INPUT);
        add_tet(c, a, b, d, p, 0);
        add_tet(c, a, b, d, q, variant == 2 ? 1 : 0);
        if (variant == 1)
            add_tri(c, a, b, d);
        fm_improve_input in = input_of(c);
        fm_improve_result r;
        static const char *names[3] = {"flip 2-3", "flip 2-3 blocked (face)",
                                       "flip 2-3 blocked (regions)"};
        if (run(c, &in, &r, (expectations){1, 1, 0}, names[variant])) {
            if (variant == 0) {
                CHECK(r.stats.flips23 == 1);
                CHECK(r.num_tets == 3);
                CHECK(r.stats.bad_after < r.stats.bad_before);
            } else {
                CHECK(r.stats.flips23 == 0);
                CHECK(r.num_tets == 2);
            }
            fm_improve_result_free(&r);
        }
        config_free(c);
    }
}

/* Three needles around a long edge: the 3-2 flip makes two good tets. */
static void test_flip32(void)
{
    config *c = config_new();
    const int64_t a = add_point(c, 0, 0, 0, FM_POINT_INPUT);
    const int64_t b = add_point(c, 1, 0, 0, FM_POINT_INPUT);
    const int64_t d = add_point(c, 0.5, 0.8660254037844386, 0, FM_POINT_INPUT);
    const int64_t p = add_point(c, 0.5, 0.2886751345948129, 3, FM_POINT_INPUT);
    const int64_t q = add_point(c, 0.49, 0.3, -3, FM_POINT_INPUT);
    add_tet(c, p, q, a, b, 0);
    add_tet(c, p, q, b, d, 0);
    add_tet(c, p, q, d, a, 0);
    fm_improve_input in = input_of(c);
    fm_improve_result r;
    if (run(c, &in, &r, (expectations){1, 1, 0}, "flip 3-2")) {
        CHECK(r.stats.flips32 == 1);
        CHECK(r.num_tets == 2);
        fm_improve_result_free(&r);
    }
    config_free(c);
}

/* Four tets around the long axis of an elongated octahedron: 4-4 to a short diagonal. */
static void test_flip44(void)
{
    config *c = config_new();
    const int64_t a = add_point(c, 0, 0, -6, FM_POINT_INPUT);
    const int64_t b = add_point(c, 0, 0, 6, FM_POINT_INPUT);
    const int64_t r0 = add_point(c, 1, 0, 0, FM_POINT_INPUT);
    const int64_t r1 = add_point(c, 0, 1.1, 0, FM_POINT_INPUT);
    const int64_t r2 = add_point(c, -1, 0, 0, FM_POINT_INPUT);
    const int64_t r3 = add_point(c, 0, -1.1, 0, FM_POINT_INPUT);
    add_tet(c, a, b, r0, r1, 0);
    add_tet(c, a, b, r1, r2, 0);
    add_tet(c, a, b, r2, r3, 0);
    add_tet(c, a, b, r3, r0, 0);
    fm_improve_input in = input_of(c);
    fm_improve_result r;
    if (run(c, &in, &r, (expectations){1, 1, 0}, "flip 4-4")) {
        CHECK(r.stats.flips44 >= 1);
        CHECK(r.num_tets == 4);
        fm_improve_result_free(&r);
    }
    config_free(c);
}

/* The octahedron a b r0..r3 (poles on z, square on z = 0) with one extra vertex v joined
 * to all eight faces. */
static void octahedron_star(config *c, int64_t v, const int64_t *o, const int32_t *region_of_face)
{
    /* o: a (z-), b (z+), r0 (+x), r1 (+y), r2 (-x), r3 (-y) */
    for (int i = 0; i < 4; i++) {
        add_tet(c, v, o[2 + i], o[2 + (i + 1) % 4], o[1], region_of_face[i]);
        add_tet(c, v, o[2 + i], o[2 + (i + 1) % 4], o[0], region_of_face[4 + i]);
        add_tri(c, o[2 + i], o[2 + (i + 1) % 4], o[1]);
        add_tri(c, o[2 + i], o[2 + (i + 1) % 4], o[0]);
    }
}

static void rotate(double *p, int oblique)
{
    if (!oblique)
        return;
    /* a fixed rotation (about (1, 2, 3) by 0.7 rad), so that the planes are oblique */
    const double k[3] = {1 / sqrt(14.0), 2 / sqrt(14.0), 3 / sqrt(14.0)};
    const double th = 0.7, cs = cos(th), sn = sin(th);
    const double kd = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
    const double x[3] = {k[1] * p[2] - k[2] * p[1], k[2] * p[0] - k[0] * p[2],
                         k[0] * p[1] - k[1] * p[0]};
    double q[3];
    for (int i = 0; i < 3; i++)
        q[i] = p[i] * cs + x[i] * sn + k[i] * kd * (1 - cs);
    memcpy(p, q, sizeof q);
}

/* Free, FACE and EDGE vertex smoothing in the octahedron. */
static void test_smooth(int what, int oblique)
{
    config *c = config_new();
    double P[7][3] = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0},
                      {0.31, 0.22, 0.27}};
    if (what == 1)
        P[6][2] = 0; /* on the plane z = 0 */
    if (what == 2)
        P[6][1] = P[6][2] = 0; /* on the line y = z = 0 */
    if (what == 2)
        P[6][0] = 0.83;
    for (int i = 0; i < 7; i++)
        rotate(P[i], oblique);
    int64_t o[6];
    for (int i = 0; i < 6; i++)
        o[i] = add_point(c, P[i][0], P[i][1], P[i][2], FM_POINT_INPUT);
    static const int kinds[3] = {FM_POINT_VOLUME, FM_POINT_FACE, FM_POINT_EDGE};
    const int64_t v = add_point(c, P[6][0], P[6][1], P[6][2], kinds[what]);
    int32_t regions[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    if (what == 1) {
        /* upper and lower half: the square is a constrained plane; the record names one
         * input triangle for all of it (the improvement uses its plane only) */
        for (int i = 0; i < 4; i++)
            regions[4 + i] = 1;
        set_face(c, v, input_triangle(c, o[2], o[3], o[4]));
    } else if (what == 2) {
        /* quadrants in (y, z): the planes z = 0 and y = 0 are constrained, meeting in the
         * line of r0 and r2, which v lies on; each plane is a square cut along that line
         * into two input triangles */
        const int32_t q[8] = {0, 0, 1, 1, 2, 2, 3, 3};
        memcpy(regions, q, sizeof q);
        set_edge(c, v, o[2], o[4]);
    }
    octahedron_star(c, v, o, regions);
    if (what == 1)
        for (int i = 0; i < 4; i++)
            add_tri(c, v, o[2 + i], o[2 + (i + 1) % 4]);
    if (what == 2) {
        input_triangle(c, o[2], o[3], o[4]);
        add_tri(c, v, o[2], o[3]);
        add_tri(c, v, o[3], o[4]);
        input_triangle(c, o[2], o[4], o[5]);
        add_tri(c, v, o[4], o[5]);
        add_tri(c, v, o[5], o[2]);
        input_triangle(c, o[2], o[1], o[4]);
        add_tri(c, v, o[2], o[1]);
        add_tri(c, v, o[1], o[4]);
        input_triangle(c, o[2], o[4], o[0]);
        add_tri(c, v, o[4], o[0]);
        add_tri(c, v, o[0], o[2]);
    }
    fm_improve_input in = input_of(c);
    in.flip = 0; /* smoothing alone */
    fm_improve_result r;
    char name[64];
    static const char *wn[3] = {"free", "face", "edge"};
    snprintf(name, sizeof name, "smooth %s vertex%s", wn[what], oblique ? " (oblique)" : "");
    if (run(c, &in, &r, (expectations){!oblique, 1, 0}, name)) {
        CHECK(r.stats.smoothed >= 1);
        CHECK(r.stats.movable_vertices == 1);
        const double *x = &r.xyz[3 * v];
        CHECK(x[0] != c->xyz[3 * v] || x[1] != c->xyz[3 * v + 1] || x[2] != c->xyz[3 * v + 2]);
        /* the star of the octahedron's centre is best with v near the centre */
        double d0 = 0, d1 = 0;
        for (int k = 0; k < 3; k++) {
            d0 += c->xyz[3 * v + k] * c->xyz[3 * v + k];
            d1 += x[k] * x[k];
        }
        CHECK(d1 < d0);
        fm_improve_result_free(&r);
    }
    config_free(c);
}

/* A FACE vertex whose walls are parts of another input triangle than the one the record
 * puts it in must stay fixed, so must an EDGE vertex whose walls are parts of an input
 * triangle without its edge, and a free vertex on a wall. */
static void test_fixed_by_walls(void)
{
    config *c = config_new();
    double P[7][3] = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0},
                      {0.31, 0.22, 0}};
    int64_t o[6];
    for (int i = 0; i < 6; i++)
        o[i] = add_point(c, P[i][0], P[i][1], P[i][2], FM_POINT_INPUT);
    const int64_t v = add_point(c, P[6][0], P[6][1], P[6][2], FM_POINT_FACE);
    const int64_t own = input_triangle(c, o[2], o[3], o[4]);
    set_face(c, v, own);
    const int32_t regions[8] = {0, 0, 0, 0, 1, 1, 1, 1};
    octahedron_star(c, v, o, regions);
    input_triangle(c, o[2], o[4], o[5]); /* coplanar, but another input triangle */
    for (int i = 0; i < 4; i++)
        add_tri(c, v, o[2 + i], o[2 + (i + 1) % 4]);
    fm_improve_input in = input_of(c);
    fm_improve_result r;
    if (run(c, &in, &r, (expectations){1, 1, 1}, "face vertex, other triangle")) {
        CHECK(r.stats.movable_vertices == 0);
        CHECK(memcmp(r.xyz, c->xyz, (size_t)c->np * 3 * sizeof(double)) == 0);
        fm_improve_result_free(&r);
    }
    /* half of the walls its own: still fixed */
    for (int64_t i = 0; i < 2; i++)
        c->tri_input[i] = own;
    in = input_of(c);
    if (run(c, &in, &r, (expectations){1, 1, 1}, "face vertex, half its triangle")) {
        CHECK(r.stats.movable_vertices == 0);
        fm_improve_result_free(&r);
    }
    /* every wall its own: it moves (the control of the two cases above) */
    for (int64_t i = 0; i < c->ntri; i++)
        c->tri_input[i] = own;
    in = input_of(c);
    if (run(c, &in, &r, (expectations){1, 1, 0}, "face vertex, its triangle")) {
        CHECK(r.stats.movable_vertices == 1);
        fm_improve_result_free(&r);
    }
    /* an EDGE point on (o2, o3), whose input triangle (o2, o3, o4) is not the walls' */
    c->kind[v] = FM_POINT_EDGE;
    set_edge(c, v, o[2], o[3]);
    for (int64_t i = 0; i < c->ntri; i++)
        c->tri_input[i] = 1;
    in = input_of(c);
    if (run(c, &in, &r, (expectations){1, 1, 1}, "edge vertex, not its edge")) {
        CHECK(r.stats.movable_vertices == 0);
        CHECK(memcmp(r.xyz, c->xyz, (size_t)c->np * 3 * sizeof(double)) == 0);
        fm_improve_result_free(&r);
    }
    c->kind[v] = FM_POINT_VOLUME; /* a free vertex on a region interface */
    in = input_of(c);
    if (run(c, &in, &r, (expectations){1, 1, 0}, "free vertex on a wall")) {
        CHECK(r.stats.movable_vertices == 0);
        CHECK(memcmp(r.xyz, c->xyz, (size_t)c->np * 3 * sizeof(double)) == 0);
        fm_improve_result_free(&r);
    }
    config_free(c);
}

/* A 5-degree wedge between a constrained boundary triangle and a region interface holds
 * one tet: bad and forced by the input dihedral along their common edge (a, b), once the
 * two input triangles are in the record; without the record nothing is forced. The flat
 * pair of test_flip23 is bad but not forced. */
static void test_forced(void)
{
    config *c = config_new();
    const double ang = 5.0 * 3.14159265358979323846 / 180.0;
    const int64_t a = add_point(c, 0, 0, 0, FM_POINT_INPUT);
    const int64_t b = add_point(c, 1, 0, 0, FM_POINT_INPUT);
    const int64_t p = add_point(c, 0.5, 1, 0, FM_POINT_INPUT);
    const int64_t q = add_point(c, 0.4, cos(ang), sin(ang), FM_POINT_INPUT);
    const int64_t s = add_point(c, 0.6, 0.5, 0.9, FM_POINT_INPUT);
    add_tet(c, a, b, p, q, 0);
    add_tet(c, a, b, q, s, 1);
    for (int64_t t = 0; t < c->nt; t++) /* every boundary face is constrained */
        for (int i = 0; i < 4; i++)
            add_tri(c, c->tets[4 * t + (i + 1) % 4], c->tets[4 * t + (i + 2) % 4],
                    c->tets[4 * t + (i + 3) % 4]);
    fm_improve_input in = input_of(c);
    fm_improve_result r;
    if (run(c, &in, &r, (expectations){1, 1, 0}, "wedge without the input triangles")) {
        CHECK(r.stats.bad_before >= 1);
        CHECK(r.stats.forced_before == 0 && r.stats.forced_after == 0);
        fm_improve_result_free(&r);
    }
    /* the boundary triangle and the interface as input triangles (every other angle of
     * them is above 50 degrees) */
    input_triangle(c, a, b, p);
    input_triangle(c, a, b, q);
    record_triangle_edges(c);
    for (int64_t i = 0; i < c->ntri; i++)
        c->tri_input[i] = 0;
    in = input_of(c);
    if (run(c, &in, &r, (expectations){1, 1, 0}, "forced wedge")) {
        CHECK(r.stats.forced_before == 1);
        CHECK(r.stats.forced_after == 1);
        CHECK(r.stats.bad_by_cause_after[FM_FORCED_DIHEDRAL] == 1);
        int64_t flagged = 0;
        for (int64_t t = 0; t < r.num_tets; t++) {
            flagged += r.forced[t] != 0;
            if (r.forced[t]) { /* the flagged tet is the one in region 0, by edge (a, b) */
                CHECK(r.regions[t] == 0 && r.bad[t]);
                CHECK(r.forced[t] == FM_FORCED_DIHEDRAL);
                CHECK(r.forced_ids[2 * t] == a && r.forced_ids[2 * t + 1] == b);
            } else {
                CHECK(r.forced_ids[2 * t] == -1 && r.forced_ids[2 * t + 1] == -1);
            }
        }
        CHECK(flagged == 1);
        fm_improve_result_free(&r);
    }
    config_free(c);
    /* not forced: the 2-3 pair before its flip */
    c = config_new();
    const int64_t a2 = add_point(c, 0, 0, 0, FM_POINT_INPUT);
    const int64_t b2 = add_point(c, 1, 0, 0, FM_POINT_INPUT);
    const int64_t d2 = add_point(c, 0.5, 0.8660254037844386, 0, FM_POINT_INPUT);
    const int64_t p2 = add_point(c, 0.5, 0.2886751345948129, 0.05, FM_POINT_INPUT);
    const int64_t q2 = add_point(c, 0.52, 0.27, -0.06, FM_POINT_INPUT);
    add_tet(c, a2, b2, d2, p2, 0);
    add_tet(c, a2, b2, d2, q2, 0);
    in = input_of(c);
    in.flip = 0;
    if (run(c, &in, &r, (expectations){1, 1, 0}, "bad, not forced")) {
        CHECK(r.stats.bad_before >= 1);
        CHECK(r.stats.forced_before == 0);
        fm_improve_result_free(&r);
    }
    config_free(c);
}

/* Peel-off: a sliver on the boundary whose boundary faces are not constrained is removed
 * when peel is on; with its boundary faces constrained, it stays. */
static void test_peel(void)
{
    for (int constrained = 0; constrained < 2; constrained++) {
        config *c = config_new();
        /* a good tet plus a sliver glued to its face (a, b, d) */
        const int64_t a = add_point(c, 0, 0, 0, FM_POINT_INPUT);
        const int64_t b = add_point(c, 1, 0, 0, FM_POINT_INPUT);
        const int64_t d = add_point(c, 0.5, 0.8660254037844386, 0, FM_POINT_INPUT);
        const int64_t top = add_point(c, 0.5, 0.2886751345948129, 0.8, FM_POINT_INPUT);
        const int64_t s = add_point(c, 0.5, 0.2886751345948129, -0.02, FM_POINT_INPUT);
        add_tet(c, a, b, d, top, 0);
        add_tet(c, a, b, d, s, 0);
        if (constrained) {
            add_tri(c, a, b, s);
            add_tri(c, b, d, s);
            add_tri(c, d, a, s);
        }
        fm_improve_input in = input_of(c);
        in.peel = 1;
        in.flip = 0;
        fm_improve_result r;
        fm_error e;
        const fm_status st = fm_improve(&in, &r, &e);
        CHECK(st == FM_OK);
        if (st != FM_OK)
            continue;
        if (!constrained) {
            /* the sliver has 3 boundary faces, so its vertex s would lose its last tet:
             * refused. */
            CHECK(r.stats.peeled == 0);
        }
        fm_improve_result_free(&r);
        config_free(c);
    }
    /* a sliver with one boundary face: the flat tet (a, b, d, s) under a fan of three good
     * tets from an apex below, peeled when its boundary face is not constrained */
    for (int constrained = 0; constrained < 2; constrained++) {
        config *c = config_new();
        const int64_t a = add_point(c, 0, 0, 0, FM_POINT_INPUT);
        const int64_t b = add_point(c, 1, 0, 0, FM_POINT_INPUT);
        const int64_t d = add_point(c, 0.5, 0.8660254037844386, 0, FM_POINT_INPUT);
        const int64_t s = add_point(c, 0.5, 0.2886751345948129, -0.03, FM_POINT_INPUT);
        const int64_t low = add_point(c, 0.5, 0.2886751345948129, -0.9, FM_POINT_INPUT);
        add_tet(c, a, b, d, s, 0);       /* the sliver: boundary face (a, b, d) */
        add_tet(c, a, b, s, low, 0);
        add_tet(c, b, d, s, low, 0);
        add_tet(c, d, a, s, low, 0);
        if (constrained)
            add_tri(c, a, b, d);
        fm_improve_input in = input_of(c);
        in.peel = 1;
        in.flip = 0;
        fm_improve_result r;
        fm_error e;
        const fm_status st = fm_improve(&in, &r, &e);
        CHECK(st == FM_OK);
        if (st != FM_OK)
            continue;
        char name[64];
        snprintf(name, sizeof name, "peel%s", constrained ? " blocked (constrained)" : "");
        check_result(c, &r, (expectations){1, constrained, 0}, name);
        if (constrained) {
            CHECK(r.stats.peeled == 0);
            CHECK(r.num_tets == 4);
        } else {
            CHECK(r.stats.peeled == 1);
            CHECK(r.num_tets == 3);
            for (int64_t t = 0; t < r.num_tets; t++) { /* the sliver is the one gone */
                int has_low = 0;
                for (int i = 0; i < 4; i++)
                    has_low |= r.tets[4 * t + i] == low;
                CHECK(has_low);
            }
        }
        fm_improve_result_free(&r);
        config_free(c);
    }
}

/* Bad input is refused with a message. */
static void test_bad_input(void)
{
    config *c = config_new();
    const int64_t a = add_point(c, 0, 0, 0, FM_POINT_INPUT);
    const int64_t b = add_point(c, 1, 0, 0, FM_POINT_INPUT);
    const int64_t d = add_point(c, 0, 1, 0, FM_POINT_INPUT);
    const int64_t p = add_point(c, 0, 0, 1, FM_POINT_INPUT);
    add_tet(c, a, b, d, p, 0);
    add_tri(c, a, b, 3 + 1); /* vertex 4 does not exist */
    fm_improve_input in = input_of(c);
    fm_improve_result r;
    fm_error e;
    CHECK(fm_improve(&in, &r, &e) == FM_ERR_ARGUMENT);
    CHECK(r.tets == NULL);
    c->tri[2] = d;
    c->ntri = 1;
    in = input_of(c);
    const int64_t swap = c->tets[1]; /* negatively oriented */
    c->tets[1] = c->tets[2];
    c->tets[2] = swap;
    CHECK(fm_improve(&in, &r, &e) == FM_ERR_ARGUMENT);
    CHECK(strstr(e.message, "oriented") != NULL);
    c->tets[2] = c->tets[1];
    c->tets[1] = swap;
    in = input_of(c);
    CHECK(fm_improve(&in, &r, &e) == FM_OK); /* the control of the limit below */
    fm_improve_result_free(&r);
    in.memory_limit = 100; /* bytes: less than one tet and four points take */
    CHECK(fm_improve(&in, &r, &e) == FM_ERR_MEMORY_LIMIT);
    CHECK(strstr(e.message, "memory limit") != NULL);
    CHECK(r.tets == NULL);
    /* a record naming an input triangle out of range */
    c->kind[p] = FM_POINT_FACE;
    c->owner[p] = 5;
    input_triangle(c, a, b, d);
    in = input_of(c);
    CHECK(fm_improve(&in, &r, &e) == FM_ERR_ARGUMENT);
    CHECK(strstr(e.message, "out of range") != NULL);
    config_free(c);
}

/* ------------------------------------------------------------------ bigger meshes */
/* The Delaunay tetrahedralization of random points in a cube, one region, no
 * constraints: the hull vertices are fixed (boundary), the others free. */
static void test_random_delaunay(int n, uint64_t seed, int only_insert)
{
    uint64_t st = seed;
    double *xyz = malloc((size_t)n * 3 * sizeof *xyz);
    for (int i = 0; i < 3 * n; i++)
        xyz[i] = ref_rand_unit(&st);
    fm_delaunay *dt = NULL;
    fm_error e;
    CHECK(fm_delaunay_create(xyz, n, NULL, &dt, &e) == FM_OK);
    if (!dt) {
        free(xyz);
        return;
    }
    config *c = config_new();
    CHECK(n <= 4096);
    for (int i = 0; i < n; i++)
        add_point(c, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], FM_POINT_VOLUME);
    const int64_t nt = fm_delaunay_num_tets(dt);
    c->tcap = nt + 1;
    c->tets = realloc(c->tets, (size_t)c->tcap * 4 * sizeof *c->tets);
    c->reg = realloc(c->reg, (size_t)c->tcap * sizeof *c->reg);
    for (int64_t t = 0; t < nt; t++) {
        int32_t v[4];
        fm_delaunay_tet(dt, t, v, NULL);
        for (int i = 0; i < 4; i++)
            c->tets[4 * t + i] = v[i];
        c->reg[t] = 0;
    }
    c->nt = nt;
    fm_delaunay_free(dt);
    fm_improve_input in = input_of(c);
    if (only_insert) /* point insertion alone: nothing else may change the mesh */
        in.smooth = in.flip = 0;
    fm_improve_result r;
    char name[64];
    snprintf(name, sizeof name, "random Delaunay n=%d%s", n, only_insert ? " ins." : "");
    if (run(c, &in, &r, (expectations){1, 1, 0}, name)) {
        CHECK(r.stats.bad_after < r.stats.bad_before);
        if (only_insert) {
            CHECK(r.stats.smoothed == 0 && r.stats.flips23 + r.stats.flips32 + r.stats.flips44 == 0);
            CHECK(r.stats.inserted > 0);
            printf("    inserted %lld, removed %lld\n", (long long)r.stats.inserted,
                   (long long)r.stats.removed);
        }
        /* hull vertices stayed, unmoved (their boundary faces are walls) */
        int64_t nb;
        triple *b = boundary_faces(c->tets, c->nt, &nb);
        for (int64_t i = 0; i < nb; i++)
            for (int k = 0; k < 3; k++) {
                const int64_t v = b[i].v[k], w = r.point_map[v];
                CHECK(w >= 0);
                if (w >= 0)
                    CHECK(memcmp(&r.xyz[3 * w], &c->xyz[3 * v], 3 * sizeof(double)) == 0);
            }
        free(b);
        fm_improve_result_free(&r);
    }
    config_free(c);
    free(xyz);
}

/* A Kuhn-triangulated grid of the unit cube with its boundary constrained: each square
 * side is an input polygon cut along its diagonal from the corner nearest the origin (the
 * direction the Kuhn tets' face diagonals take, so it is a chain of mesh edges) into two
 * input triangles. Every vertex is perturbed within its constraint: volume points in 3D,
 * face points in their plane, edge points along their side edge or diagonal. */
static void test_constrained_grid(int n, uint64_t seed, int oblique)
{
    config *c = config_new();
    const double h = 1.0 / n;
    uint64_t st = seed;
    int64_t id[16][16][16];
    static double free_dir[3 * 3 * 4096]; /* up to three free directions per point */
    memset(free_dir, 0, sizeof free_dir);
    for (int i = 0; i <= n; i++)
        for (int j = 0; j <= n; j++)
            for (int k = 0; k <= n; k++)
                id[i][j][k] = add_point(c, i * h, j * h, k * h, FM_POINT_INPUT);
    /* the input triangles of side (axis a, value s): corners in the plane's own axes
     * (u, w) = the other two in increasing order, T0 = (00, 10, 11) below the diagonal
     * (index of u > index of w), T1 = (00, 11, 01) above it */
    int64_t side_tri[3][2][2];
    for (int a = 0; a < 3; a++)
        for (int sv = 0; sv < 2; sv++) {
            const int u = (a + 1) % 3 < (a + 2) % 3 ? (a + 1) % 3 : (a + 2) % 3;
            const int w = 3 - a - u;
            int64_t corner[2][2];
            for (int cu = 0; cu < 2; cu++)
                for (int cw = 0; cw < 2; cw++) {
                    int x[3];
                    x[a] = sv * n;
                    x[u] = cu * n;
                    x[w] = cw * n;
                    corner[cu][cw] = id[x[0]][x[1]][x[2]];
                }
            side_tri[a][sv][0] = input_triangle(c, corner[0][0], corner[1][0], corner[1][1]);
            side_tri[a][sv][1] = input_triangle(c, corner[0][0], corner[1][1], corner[0][1]);
        }
    for (int i = 0; i <= n; i++)
        for (int j = 0; j <= n; j++)
            for (int k = 0; k <= n; k++) {
                const int x[3] = {i, j, k};
                const int on[3] = {i == 0 || i == n, j == 0 || j == n, k == 0 || k == n};
                const int planes = on[0] + on[1] + on[2];
                const int64_t v = id[i][j][k];
                double *dir = &free_dir[9 * v];
                if (planes == 0) {
                    c->kind[v] = FM_POINT_VOLUME;
                    for (int q = 0; q < 3; q++)
                        dir[3 * q + q] = 1;
                } else if (planes == 1) {
                    const int a = on[0] ? 0 : on[1] ? 1 : 2;
                    const int u = (a + 1) % 3 < (a + 2) % 3 ? (a + 1) % 3 : (a + 2) % 3;
                    const int w = 3 - a - u;
                    const int sv = x[a] == n;
                    if (x[u] == x[w]) { /* on the diagonal */
                        int e0[3], e1[3];
                        e0[a] = e1[a] = x[a];
                        e0[u] = e0[w] = 0;
                        e1[u] = e1[w] = n;
                        c->kind[v] = FM_POINT_EDGE;
                        set_edge(c, v, id[e0[0]][e0[1]][e0[2]], id[e1[0]][e1[1]][e1[2]]);
                        dir[u] = dir[w] = 1;
                    } else {
                        c->kind[v] = FM_POINT_FACE;
                        set_face(c, v, side_tri[a][sv][x[u] > x[w] ? 0 : 1]);
                        dir[u] = 1;
                        dir[3 + w] = 1;
                    }
                } else if (planes == 2) {
                    const int f = !on[0] ? 0 : !on[1] ? 1 : 2; /* the free axis */
                    int e0[3] = {i, j, k}, e1[3] = {i, j, k};
                    e0[f] = 0;
                    e1[f] = n;
                    c->kind[v] = FM_POINT_EDGE;
                    set_edge(c, v, id[e0[0]][e0[1]][e0[2]], id[e1[0]][e1[1]][e1[2]]);
                    dir[f] = 1;
                }
            }
    static const int perm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int k = 0; k < n; k++)
                for (int s = 0; s < 6; s++) {
                    int x[3] = {i, j, k};
                    int64_t v[4];
                    v[0] = id[x[0]][x[1]][x[2]];
                    for (int q = 0; q < 3; q++) {
                        x[perm[s][q]]++;
                        v[q + 1] = id[x[0]][x[1]][x[2]];
                    }
                    add_tet(c, v[0], v[1], v[2], v[3], 0);
                }
    /* perturb within the constraints, as much as keeps every tet positively oriented */
    static double grid[3 * 4096];
    memcpy(grid, c->xyz, (size_t)c->np * 3 * sizeof(double));
    for (double amp = 0.5 * h;; amp *= 0.5) {
        for (int64_t v = 0; v < c->np; v++) {
            double *p = &c->xyz[3 * v];
            memcpy(p, &grid[3 * v], 3 * sizeof(double));
            for (int q = 0; q < 3; q++) {
                const double *d = &free_dir[9 * v + 3 * q];
                if (d[0] == 0 && d[1] == 0 && d[2] == 0)
                    continue;
                const double r = (ref_rand_unit(&st) - 0.5) * amp;
                for (int a = 0; a < 3; a++)
                    p[a] += d[a] * r;
            }
        }
        int valid = 1;
        for (int64_t t = 0; t < c->nt && valid; t++) {
            const int64_t *v = &c->tets[4 * t];
            valid = ref_orient3d(&c->xyz[3 * v[0]], &c->xyz[3 * v[1]], &c->xyz[3 * v[2]],
                                 &c->xyz[3 * v[3]]) > 0;
        }
        if (valid)
            break;
    }
    if (oblique) /* rotate everything */
        for (int64_t v = 0; v < c->np; v++)
            rotate(&c->xyz[3 * v], 1);
    for (int64_t v = 0; v < c->np; v++) { /* the expectation from the (final) corners */
        if (c->kind[v] == FM_POINT_FACE)
            set_face(c, v, c->owner[v]);
        else if (c->kind[v] == FM_POINT_EDGE)
            set_edge(c, v, c->ends[2 * c->owner[v]], c->ends[2 * c->owner[v] + 1]);
    }
    /* constrained: the boundary faces, each recorded as part of the input triangle of its
     * side and half (from the grid indices of its vertices) */
    int64_t nb;
    triple *b = boundary_faces(c->tets, c->nt, &nb);
    for (int64_t i = 0; i < nb; i++) {
        int lo[3] = {n, n, n}, hi[3] = {0, 0, 0}, sum[3] = {0, 0, 0};
        for (int q = 0; q < 3; q++) {
            const int64_t v = b[i].v[q];
            const int x[3] = {(int)(v / ((n + 1) * (n + 1))), (int)(v / (n + 1) % (n + 1)),
                              (int)(v % (n + 1))};
            for (int a = 0; a < 3; a++) {
                lo[a] = x[a] < lo[a] ? x[a] : lo[a];
                hi[a] = x[a] > hi[a] ? x[a] : hi[a];
                sum[a] += x[a];
            }
        }
        const int a = lo[0] == hi[0] ? 0 : lo[1] == hi[1] ? 1 : 2;
        const int u = (a + 1) % 3 < (a + 2) % 3 ? (a + 1) % 3 : (a + 2) % 3;
        const int w = 3 - a - u;
        c->tri_input_now = side_tri[a][lo[a] == n][sum[u] > sum[w] ? 0 : 1];
        add_tri(c, b[i].v[0], b[i].v[1], b[i].v[2]);
    }
    free(b);
    fm_improve_input in = input_of(c);
    fm_improve_result r;
    char name[64];
    snprintf(name, sizeof name, "constrained grid n=%d%s", n, oblique ? " obl." : "");
    if (run(c, &in, &r, (expectations){!oblique, 1, 0}, name)) {
        CHECK(r.stats.smoothed > 0);
        int64_t moved[FM_POINT_KIND_COUNT] = {0}, diagonal_moved = 0;
        for (int64_t v = 0; v < c->np; v++) {
            const int m = memcmp(&r.xyz[3 * v], &c->xyz[3 * v], 3 * sizeof(double)) != 0;
            moved[c->kind[v]] += m;
            /* a diagonal: its input edge is no side edge of the cube (both ends differ in
             * two axes) */
            if (c->kind[v] == FM_POINT_EDGE && m) {
                const double *e0 = &grid[3 * c->ends[2 * c->owner[v]]],
                             *e1 = &grid[3 * c->ends[2 * c->owner[v] + 1]];
                diagonal_moved += (e0[0] != e1[0]) + (e0[1] != e1[1]) + (e0[2] != e1[2]) == 2;
            }
        }
        printf("    moved: volume %lld, face %lld, edge %lld (diagonal %lld), input %lld\n",
               (long long)moved[FM_POINT_VOLUME], (long long)moved[FM_POINT_FACE],
               (long long)moved[FM_POINT_EDGE], (long long)diagonal_moved,
               (long long)moved[FM_POINT_INPUT]);
        CHECK(moved[FM_POINT_FACE] > 0 && moved[FM_POINT_EDGE] > 0 && diagonal_moved > 0);
        CHECK(moved[FM_POINT_INPUT] == 0);
        fm_improve_result_free(&r);
    }
    config_free(c);
}

int main(void)
{
    test_flip23();
    test_flip32();
    test_flip44();
    for (int what = 0; what < 3; what++)
        for (int oblique = 0; oblique < 2; oblique++)
            test_smooth(what, oblique);
    test_fixed_by_walls();
    test_forced();
    test_peel();
    test_bad_input();
    test_random_delaunay(500, 7, 0);
    test_random_delaunay(500, 7, 1);
    test_random_delaunay(3000, 11, 0);
    test_constrained_grid(6, 3, 0);
    test_constrained_grid(8, 5, 1);
    return ref_report("test_improve_ops");
}
