/* test_recovery_flips.c -- grid boxes whose input edges are all edges of some Delaunay
 * tetrahedralization of their (cospherical) vertices, but not all of the one the
 * Delaunay kernel's perturbation chooses: the constrained mesher (no lattice, no
 * improvement) must recover them without a Steiner point, and the mesh must pass the
 * independent checker (support_mesh_check.c, exact).
 *
 * The box [0,N]^3 of unit cubes (N = 3), cut into two regions by the plane z = 1, has its
 * unit squares split by one diagonal each, in a pattern that a tetrahedralization of the
 * cubes without new points has on its faces:
 * - "kuhn": every cube cut into the 6 tets around its diagonal along direction (sx, sy,
 *   sz) (Freudenthal-Kuhn): a square's diagonal is the projection of that direction.
 * - "parity": every cube cut into 5 tets around the regular tet of the corners with the
 *   parity p of x + y + z (the parity alternates from cube to cube, so neighbours agree):
 *   a square's diagonal joins its two corners of parity p.
 * Both are tetrahedralizations of the model, whose corners all lie on the circumspheres
 * of the cubes, so each is Delaunay: every input edge can be recovered by flips among
 * cospherical points. The test also checks that the kernel's own Delaunay
 * tetrahedralization misses input edges in some of the models (otherwise it would not
 * test the flips). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "reference.h"
#include "support_mesh_check.h"

#define N 3
#define CUT 1
#define MAXV ((N + 1) * (N + 1) * (N + 1))
#define MAXT (2 * (6 * N * N + N * N))

typedef struct model {
    char name[64];
    double xyz[3 * MAXV];
    int64_t nv;
    int64_t offs[MAXT + 1], fv[3 * MAXT];
    int32_t frag[MAXT], rp[MAXT], rn[MAXT];
    int64_t nf;
} model;

static int64_t vid(int x, int y, int z) { return (int64_t)(x * (N + 1) + y) * (N + 1) + z; }

/* The diagonal pattern: kuhn with direction s[3] (each +-1), or parity p (0 or 1). */
typedef struct pattern {
    int kuhn;
    int s[3];
    int parity;
} pattern;

/* The unit square at (i, j) of the plane axis = c: its corners in (a, b) = the next two
 * axes, cut into two triangles along the pattern's diagonal, normals towards +axis when
 * `up`, with the given regions on the +axis side (rp) and the other (rn). */
static void square(model *m, const pattern *p, int axis, int c, int i, int j, int32_t rp,
                   int32_t rn)
{
    int a = (axis + 1) % 3, b = (axis + 2) % 3;
    int64_t q[4];
    static const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    int par[4];
    for (int k = 0; k < 4; k++) {
        int x[3];
        x[axis] = c;
        x[a] = i + corner[k][0];
        x[b] = j + corner[k][1];
        q[k] = vid(x[0], x[1], x[2]);
        par[k] = (x[0] + x[1] + x[2]) & 1;
    }
    /* diagonal 0-2 or 1-3 */
    int d02;
    if (p->kuhn)
        d02 = p->s[a] == p->s[b]; /* 0-2 goes along (+a, +b) */
    else
        d02 = par[0] == p->parity;
    int64_t t[2][3];
    if (d02) {
        int64_t t0[3] = {q[0], q[1], q[2]}, t1[3] = {q[0], q[2], q[3]};
        memcpy(t[0], t0, sizeof t0);
        memcpy(t[1], t1, sizeof t1);
    } else {
        int64_t t0[3] = {q[0], q[1], q[3]}, t1[3] = {q[1], q[2], q[3]};
        memcpy(t[0], t0, sizeof t0);
        memcpy(t[1], t1, sizeof t1);
    }
    /* (a, b, axis) is right-handed: counter-clockwise in (a, b) has its normal along +axis */
    for (int k = 0; k < 2; k++) {
        m->offs[m->nf + 1] = m->offs[m->nf] + 3;
        for (int v = 0; v < 3; v++)
            m->fv[m->offs[m->nf] + v] = t[k][v];
        m->frag[m->nf] = (int32_t)m->nf;
        m->rp[m->nf] = rp;
        m->rn[m->nf] = rn;
        m->nf++;
    }
}

static void make(model *m, const pattern *p)
{
    memset(m, 0, sizeof *m);
    if (p->kuhn)
        snprintf(m->name, sizeof m->name, "kuhn(%+d,%+d,%+d)", p->s[0], p->s[1], p->s[2]);
    else
        snprintf(m->name, sizeof m->name, "parity%d", p->parity);
    for (int x = 0; x <= N; x++)
        for (int y = 0; y <= N; y++)
            for (int z = 0; z <= N; z++) {
                double *w = &m->xyz[3 * vid(x, y, z)];
                w[0] = x, w[1] = y, w[2] = z;
            }
    m->nv = MAXV;
    for (int axis = 0; axis < 3; axis++)
        for (int side = 0; side <= N; side += N)
            for (int i = 0; i < N; i++)
                for (int j = 0; j < N; j++) {
                    /* the region inside: 0 below the cut, 1 above */
                    int zc = axis == 2 ? (side ? N - 1 : 0) : (axis == 0 ? j : i);
                    int32_t in = zc < CUT ? 0 : 1;
                    if (side)
                        square(m, p, axis, side, i, j, FM_EXTERIOR, in);
                    else
                        square(m, p, axis, side, i, j, in, FM_EXTERIOR);
                }
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++)
            square(m, p, 2, CUT, i, j, 1, 0);
}

/* How many input edges are not edges of the Delaunay tetrahedralization of the vertices
 * (fm_delaunay_create: the kernel's choice among the cospherical configurations). */
static int64_t missing_from_delaunay(const model *m)
{
    fm_delaunay *d = NULL;
    fm_error err;
    if (fm_delaunay_create(m->xyz, m->nv, NULL, &d, &err) != FM_OK) {
        fprintf(stderr, "%s: fm_delaunay_create: %s\n", m->name, err.message);
        CHECK(0);
        return 0;
    }
    static uint8_t adj[MAXV][MAXV];
    memset(adj, 0, sizeof adj);
    for (int64_t t = 0; t < fm_delaunay_num_tets(d); t++) {
        int32_t v[4];
        fm_delaunay_tet(d, t, v, NULL);
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 4; k++)
                if (v[i] >= 0 && v[k] >= 0)
                    adj[v[i]][v[k]] = 1;
    }
    fm_delaunay_free(d);
    int64_t missing = 0;
    static uint8_t seen[MAXV][MAXV];
    memset(seen, 0, sizeof seen);
    for (int64_t f = 0; f < m->nf; f++)
        for (int k = 0; k < 3; k++) {
            int64_t a = m->fv[m->offs[f] + k], b = m->fv[m->offs[f] + (k + 1) % 3];
            if (!seen[a][b] && !adj[a][b])
                missing++;
            seen[a][b] = seen[b][a] = 1;
        }
    return missing;
}

static int64_t run(const pattern *p)
{
    static model m;
    make(&m, p);
    check_model cm = {m.nv, m.xyz, m.nf, m.offs, m.fv, m.frag, m.rp, m.rn};
    const double volume[2] = {(double)N * N * CUT, (double)N * N * (N - CUT)};
    double dv[2];
    CHECK(check_model_region_volumes(&cm, dv, 2) == 2);
    CHECK(dv[0] == volume[0] && dv[1] == volume[1]);
    const int64_t missing = missing_from_delaunay(&m);
    fm_model *fm = NULL;
    CHECK(check_model_to_fm(&cm, &fm) == FM_OK);
    if (!fm)
        return missing;
    fm_options opt;
    fm_options_default(&opt);
    opt.lattice = FM_LATTICE_NONE;
    opt.improve = 0;
    fm_mesh *mesh = NULL;
    fm_error err;
    const fm_status st = fm_mesh_build(fm, &opt, &mesh, &err);
    fm_model_free(fm);
    if (st != FM_OK) {
        fprintf(stderr, "%s: fm_mesh_build failed: %s: %s\n", m.name, fm_status_name(st),
                err.message);
        CHECK(st == FM_OK);
        return missing;
    }
    const int64_t steiner = fm_mesh_num_points(mesh) - m.nv;
    printf("%-16s %3lld input edges missing from the Delaunay mesh, %lld tets, %lld Steiner "
           "points\n",
           m.name, (long long)missing, (long long)fm_mesh_num_tets(mesh), (long long)steiner);
    CHECK(steiner == 0);
    char report[4096];
    const int nfail = check_constrained_mesh(&cm, mesh, volume, 2, NULL, report, sizeof report);
    if (nfail != 0)
        fprintf(stderr, "%s:\n%s", m.name, report);
    CHECK(nfail == 0);
    fm_mesh_free(mesh);
    return missing;
}

int main(void)
{
    int64_t missing = 0;
    for (int k = 0; k < 3; k++) {
        pattern p = {1, {1, 1, 1}, 0};
        p.s[k] = -1;
        missing += run(&p);
    }
    for (int par = 0; par < 2; par++) {
        pattern p = {0, {0, 0, 0}, par};
        missing += run(&p);
    }
    CHECK(missing > 0);
    return ref_report("recovery_flips");
}
