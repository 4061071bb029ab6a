/* test_recovery_local.c -- face recovery by local re-triangulation (issue 3).
 *
 * Each model is two convex regions glued along one input triangle abc: region 0 is the
 * convex hull of abc and points above abc's plane, region 1 that of abc and points below.
 * The test builds the models' faces itself (brute-force convex hulls with the reference
 * predicates of reference.h) and checks on the Delaunay tetrahedralization of the points
 * (fm_delaunay_create, the plain kernel) that abc's three edges are Delaunay edges, that
 * abc is not a Delaunay face, and how many Delaunay edges cross the open triangle abc
 * (exact, reference predicates). Refinement alone needs a Steiner point for such a face
 * (a triangle without one is recovered only as a mesh face); local re-triangulation
 * needs none. So for each model it asserts, on fm_mesh_build without lattice or
 * improvement:
 *   - the independent mesh checker (support_mesh_check.c) passes: exact orientation,
 *     face sharing, conformity, no crossing, region volumes equal to the convex hulls'
 *     volumes computed here from the hull faces;
 *   - zero Steiner points (the result's point kinds and statistics);
 *   - the operator counter of the number of crossed edges found above (1: tet-tet,
 *     2: tet-pyramid, 3: tet-prism, 4: prism-prism) counted the face.
 * Schonhardt's twisted prism (no tetrahedralization without Steiner points) must still
 * mesh correctly and get at least one Steiner point.
 *
 * `test_recovery_local --search N` searches N random configurations and prints those
 * with each crossed-edge count (how the coordinates below were found). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "recover/retri.h"
#include "reference.h"
#include "support_mesh_check.h"

#define PI 3.14159265358979323846
#define MAXP 16
#define MAXF 96

typedef struct model {
    const char *name;
    double xyz[3 * MAXP];
    int64_t nv;
    int64_t offs[MAXF + 1], fv[3 * MAXF];
    int32_t frag[MAXF], rp[MAXF], rn[MAXF];
    int64_t nf;
    double volume[2];
    int n_regions;
} model;

/* The triangle abc (vertices 0, 1, 2) lies in the plane z = 0. */
static const double TRI[3][3] = {{0, 0, 0}, {1, 0, 0}, {0.25, 0.875, 0}};

static void add_face(model *m, int64_t i, int64_t j, int64_t k, int32_t rp, int32_t rn)
{
    m->offs[m->nf + 1] = m->offs[m->nf] + 3;
    m->fv[3 * m->nf] = i;
    m->fv[3 * m->nf + 1] = j;
    m->fv[3 * m->nf + 2] = k;
    m->frag[m->nf] = (int32_t)m->nf;
    m->rp[m->nf] = rp;
    m->rn[m->nf] = rn;
    m->nf++;
}

/* The hull faces of region `reg` (the points in ids), outward, except abc; adds the
 * six-times volume of the hull to *v6. Returns 0 when some four points are coplanar
 * (the brute-force hull needs general position off abc). */
static int hull(model *m, const int64_t *ids, int n, int32_t reg, double *v6)
{
    double c[3] = {0, 0, 0};
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            c[k] += m->xyz[3 * ids[i] + k] / n;
    *v6 = 0;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            for (int k = j + 1; k < n; k++) {
                const double *A = m->xyz + 3 * ids[i], *B = m->xyz + 3 * ids[j],
                             *C = m->xyz + 3 * ids[k];
                int pos = 0, neg = 0, zero = 0;
                for (int l = 0; l < n; l++) {
                    if (l == i || l == j || l == k)
                        continue;
                    int o = ref_orient3d(A, B, C, m->xyz + 3 * ids[l]);
                    pos += o > 0;
                    neg += o < 0;
                    zero += o == 0;
                }
                int is_abc = ids[i] < 3 && ids[j] < 3 && ids[k] < 3;
                if (zero && !is_abc)
                    return 0;
                if (pos && neg)
                    continue;
                /* outward: the other points on the negative side */
                int64_t f[3] = {ids[i], pos ? ids[k] : ids[j], pos ? ids[j] : ids[k]};
                *v6 += ref_tet_volume6(c, m->xyz + 3 * f[0], m->xyz + 3 * f[1],
                                       m->xyz + 3 * f[2]);
                if (!is_abc)
                    add_face(m, f[0], f[1], f[2], FM_EXTERIOR, reg);
            }
    return 1;
}

/* Region 0 = hull(abc + up), region 1 = hull(abc + down). 0 when not in general position. */
static int build(model *m, const char *name, const double (*up)[3], int nup,
                 const double (*down)[3], int ndown)
{
    memset(m, 0, sizeof *m);
    m->name = name;
    for (int i = 0; i < 3; i++)
        memcpy(m->xyz + 3 * m->nv++, TRI[i], sizeof TRI[i]);
    int64_t r0[MAXP] = {0, 1, 2}, r1[MAXP] = {0, 1, 2};
    for (int i = 0; i < nup; i++) {
        r0[3 + i] = m->nv;
        memcpy(m->xyz + 3 * m->nv++, up[i], sizeof up[i]);
    }
    for (int i = 0; i < ndown; i++) {
        r1[3 + i] = m->nv;
        memcpy(m->xyz + 3 * m->nv++, down[i], sizeof down[i]);
    }
    /* abc's normal (0, 0, 1) points up into region 0 */
    add_face(m, 0, 1, 2, 0, 1);
    double v6[2];
    if (!hull(m, r0, 3 + nup, 0, &v6[0]) || !hull(m, r1, 3 + ndown, 1, &v6[1]))
        return 0;
    m->n_regions = 2;
    m->volume[0] = v6[0] / 6;
    m->volume[1] = v6[1] / 6;
    return 1;
}

/* The Delaunay tetrahedralization of the points: whether it has abc's edges and the face
 * abc, and how many of its edges cross the open triangle abc (exact). */
typedef struct {
    int edges, face;
    int crossing;
} dt_facts;

static int crosses(const double *p, const double *q)
{
    const double *a = TRI[0], *b = TRI[1], *c = TRI[2];
    int op = ref_orient3d(a, b, c, p), oq = ref_orient3d(a, b, c, q);
    if (op * oq >= 0)
        return 0;
    int s0 = ref_orient3d(p, q, a, b), s1 = ref_orient3d(p, q, b, c), s2 = ref_orient3d(p, q, c, a);
    return (s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0);
}

static int delaunay_facts(const model *m, dt_facts *f)
{
    memset(f, 0, sizeof *f);
    fm_delaunay *d = NULL;
    fm_error err;
    if (fm_delaunay_create(m->xyz, m->nv, NULL, &d, &err) != FM_OK)
        return 0;
    int has[3] = {0, 0, 0};
    static uint8_t seen[MAXP][MAXP];
    memset(seen, 0, sizeof seen);
    for (int64_t t = 0; t < fm_delaunay_num_tets(d); t++) {
        int32_t v[4];
        fm_delaunay_tet(d, t, v, NULL);
        int corners = 0;
        for (int i = 0; i < 4; i++)
            corners += v[i] < 3;
        f->face |= corners == 3;
        for (int i = 0; i < 4; i++)
            for (int j = i + 1; j < 4; j++) {
                int p = v[i] < v[j] ? v[i] : v[j], q = v[i] < v[j] ? v[j] : v[i];
                if (q < 3)
                    has[p + q - 1] = 1; /* 01 -> 0, 02 -> 1, 12 -> 2 */
                if (!seen[p][q] && crosses(m->xyz + 3 * p, m->xyz + 3 * q))
                    f->crossing++;
                seen[p][q] = 1;
            }
    }
    f->edges = has[0] && has[1] && has[2];
    fm_delaunay_free(d);
    return 1;
}

/* Meshes the model; returns the number of Steiner points (-1 on failure) and the
 * operator counters. */
static int64_t mesh_model(const model *m, int64_t counts[FM_RETRI_STATS], int verbose)
{
    check_model cm = {m->nv, m->xyz, m->nf, m->offs, m->fv, m->frag, m->rp, m->rn};
    fm_model *fm = NULL;
    if (check_model_to_fm(&cm, &fm) != FM_OK)
        return -1;
    fm_options opt;
    fm_options_default(&opt);
    opt.lattice = FM_LATTICE_NONE;
    opt.improve = 0;
    fm_mesh *mesh = NULL;
    fm_error err;
    fm_status st = fm_mesh_build(fm, &opt, &mesh, &err);
    fm_model_free(fm);
    if (st != FM_OK) {
        if (verbose)
            fprintf(stderr, "%s: fm_mesh_build failed: %s: %s\n", m->name, fm_status_name(st),
                    err.message);
        return -1;
    }
    char report[4096];
    int nfail = check_constrained_mesh(&cm, mesh, m->volume, m->n_regions, NULL, report,
                                       sizeof report);
    if (nfail != 0 && verbose)
        fprintf(stderr, "%s:\n%s", m->name, report);
    fm_statistics s;
    fm_mesh_statistics(mesh, &s);
    for (int k = 0; k < FM_RETRI_OPERATORS; k++)
        counts[k] = s.local_recoveries[k];
    counts[FM_RETRI_DEFERRED] = -1; /* not reported outside the core */
    counts[FM_RETRI_RESTARTS] = s.local_restarts;
    int64_t steiner = 0;
    const uint8_t *kind = fm_mesh_point_kinds(mesh);
    for (int64_t i = 0; i < fm_mesh_num_points(mesh); i++)
        steiner += kind[i] != FM_POINT_INPUT;
    if (steiner != fm_mesh_num_points(mesh) - m->nv ||
        steiner != s.steiner[FM_POINT_EDGE] + s.steiner[FM_POINT_FACE] + s.steiner[FM_POINT_VOLUME])
        nfail++;
    if (verbose)
        printf("%-16s %3lld points %3lld tets  Steiner %lld  operators 1:%lld 2:%lld 3:%lld "
               "4:%lld more:%lld  restarts %lld\n",
               m->name, (long long)fm_mesh_num_points(mesh), (long long)fm_mesh_num_tets(mesh),
               (long long)steiner, (long long)counts[0], (long long)counts[1],
               (long long)counts[2], (long long)counts[3], (long long)counts[4],
               (long long)counts[FM_RETRI_RESTARTS]);
    fm_mesh_free(mesh);
    return nfail ? -1 : steiner;
}

/* A model of the local kind: asserts the Delaunay facts, zero Steiner points and the
 * operator counter of `expect` crossed edges. */
static void run_local(const char *name, const double (*up)[3], int nup,
                      const double (*down)[3], int ndown, int expect)
{
    static model m;
    CHECK(build(&m, name, up, nup, down, ndown));
    check_model cm = {m.nv, m.xyz, m.nf, m.offs, m.fv, m.frag, m.rp, m.rn};
    double dv[2];
    CHECK(check_model_region_volumes(&cm, dv, 2) == 2);
    for (int r = 0; r < 2; r++)
        CHECK(fabs(dv[r] - m.volume[r]) <= 1e-12 * m.volume[r]);
    dt_facts f;
    CHECK(delaunay_facts(&m, &f));
    CHECK(f.edges);
    CHECK(!f.face);
    CHECK(f.crossing == expect);
    int64_t counts[FM_RETRI_STATS];
    int64_t steiner = mesh_model(&m, counts, 1);
    CHECK(steiner == 0);
    CHECK(counts[expect - 1] >= 1);
}

static void run_schonhardt(void)
{
    static model m;
    memset(&m, 0, sizeof m);
    m.name = "schonhardt";
    const double tw = 30.0 * PI / 180.0;
    int64_t a[3], b[3];
    for (int i = 0; i < 3; i++) {
        double *p = m.xyz + 3 * m.nv;
        p[0] = cos(2 * PI * i / 3);
        p[1] = sin(2 * PI * i / 3);
        p[2] = 0;
        a[i] = m.nv++;
    }
    for (int i = 0; i < 3; i++) {
        double *p = m.xyz + 3 * m.nv;
        p[0] = cos(2 * PI * i / 3 + tw);
        p[1] = sin(2 * PI * i / 3 + tw);
        p[2] = 1;
        b[i] = m.nv++;
    }
    add_face(&m, a[0], a[2], a[1], FM_EXTERIOR, 0);
    add_face(&m, b[0], b[1], b[2], FM_EXTERIOR, 0);
    int reflex = 0;
    for (int i = 0; i < 3; i++) {
        const int j = (i + 1) % 3;
        const double *X = m.xyz;
        /* the diagonal a_i b_j when it is reflex (b_i outside the plane of a_i a_j b_j) */
        if (ref_orient3d(X + 3 * a[i], X + 3 * a[j], X + 3 * b[j], X + 3 * b[i]) > 0) {
            add_face(&m, a[i], a[j], b[j], FM_EXTERIOR, 0);
            add_face(&m, a[i], b[j], b[i], FM_EXTERIOR, 0);
            reflex++;
        } else {
            add_face(&m, a[i], a[j], b[i], FM_EXTERIOR, 0);
            add_face(&m, a[j], b[j], b[i], FM_EXTERIOR, 0);
        }
    }
    for (int f = 0; f < m.nf; f++)
        m.frag[f] = 0;
    CHECK(reflex == 3);
    const double o[3] = {0, 0, 0.5};
    double v6 = 0;
    for (int f = 0; f < m.nf; f++)
        v6 += ref_tet_volume6(o, m.xyz + 3 * m.fv[3 * f], m.xyz + 3 * m.fv[3 * f + 1],
                              m.xyz + 3 * m.fv[3 * f + 2]);
    m.volume[0] = v6 / 6;
    m.n_regions = 1;
    int64_t counts[FM_RETRI_STATS];
    int64_t steiner = mesh_model(&m, counts, 1);
    CHECK(steiner > 0);
}

/* Meshes n random configurations; prints (when verbose) two of each crossed-edge count
 * that got no Steiner point, and the tally. Returns 1 when one failed. */
static int search(long n, int verbose)
{
    uint64_t rng = 12345;
    int found[8] = {0};
    long tally[3] = {0, 0, 0}; /* zero Steiner points, some, failed */
    for (long it = 0; it < n; it++) {
        double up[4][3], down[4][3];
        int nup = 1 + (int)(ref_rand_u64(&rng) % 2), ndown = 1 + (int)(ref_rand_u64(&rng) % 3);
        for (int i = 0; i < nup + ndown; i++) {
            double *p = i < nup ? up[i] : down[i - nup];
            p[0] = round(4096 * (-0.2 + 1.4 * ref_rand_unit(&rng))) / 4096;
            p[1] = round(4096 * (-0.2 + 1.2 * ref_rand_unit(&rng))) / 4096;
            p[2] = round(4096 * (0.02 + 0.3 * ref_rand_unit(&rng))) / 4096 * (i < nup ? 1 : -1);
        }
        static model m;
        if (!build(&m, "search", (const double(*)[3])up, nup, (const double(*)[3])down, ndown))
            continue;
        dt_facts f;
        if (!delaunay_facts(&m, &f) || !f.edges || f.face || f.crossing < 1 || f.crossing > 6)
            continue;
        int64_t counts[FM_RETRI_STATS];
        int64_t steiner = mesh_model(&m, counts, 0);
        tally[steiner < 0 ? 2 : steiner > 0]++;
        if (steiner < 0)
            mesh_model(&m, counts, 1); /* prints why */
        if (!verbose || steiner != 0 || found[f.crossing]++ > 1)
            continue;
        printf("crossing %d:", f.crossing);
        for (int i = 0; i < nup + ndown; i++) {
            const double *p = i < nup ? up[i] : down[i - nup];
            printf(" %s{%.17g, %.17g, %.17g}", i == nup ? "| " : "", p[0], p[1], p[2]);
        }
        printf("\n");
    }
    printf("configurations: %ld without Steiner points, %ld with, %ld failed\n", tally[0],
           tally[1], tally[2]);
    return tally[2] != 0;
}

int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--search"))
        return search(atol(argv[2]), 1);
    /* tet-tet: p just above and q just below abc's centroid, so the Delaunay edge pq
     * crosses abc (the 3-2 flip) */
    const double g[3] = {(TRI[0][0] + TRI[1][0] + TRI[2][0]) / 3,
                         (TRI[0][1] + TRI[1][1] + TRI[2][1]) / 3, 0};
    const double p1[1][3] = {{g[0], g[1], 0.0625}}, q1[1][3] = {{g[0] + 0.015625, g[1], -0.046875}};
    run_local("tet_tet", p1, 1, q1, 1, 1);
    /* the others were found by --search (dyadic coordinates, exact in any format) */
    const double p2[1][3] = {{0.235595703125, 0.15673828125, 0.264404296875}};
    const double q2[2][3] = {{0.4345703125, 0.013427734375, -0.245849609375},
                             {0.520751953125, 0.61328125, -0.113037109375}};
    run_local("tet_pyramid", p2, 1, q2, 2, 2);
    const double p3[1][3] = {{0.195556640625, 0.42919921875, 0.082275390625}};
    const double q3[3][3] = {{0.999755859375, 0.3349609375, -0.086181640625},
                             {0.452392578125, 0.3271484375, -0.214111328125},
                             {0.4873046875, 0.107177734375, -0.182861328125}};
    run_local("tet_prism", p3, 1, q3, 3, 3);
    const double p4[2][3] = {{0.5654296875, 0.205322265625, 0.042724609375},
                             {0.30615234375, 0.514892578125, 0.240234375}};
    const double q4[2][3] = {{-0.033203125, 0.21533203125, -0.2578125},
                             {0.694580078125, 0.336181640625, -0.152587890625}};
    run_local("prism_prism", p4, 2, q4, 2, 4);
    const double p5[2][3] = {{0.34814453125, 0.09765625, 0.11083984375},
                             {0.460205078125, 0.31787109375, 0.10400390625}};
    const double q5[3][3] = {{0.35498046875, 0.50537109375, -0.157958984375},
                             {-0.1015625, 0.52197265625, -0.24560546875},
                             {0.67236328125, 0.453369140625, -0.2958984375}};
    run_local("general_5", p5, 2, q5, 3, 5);
    run_schonhardt();
    /* random configurations of the same kind: every one must mesh and pass the checker
     * (with or without Steiner points) */
    CHECK(search(1500, 0) == 0);
    return ref_report("recovery_local");
}
