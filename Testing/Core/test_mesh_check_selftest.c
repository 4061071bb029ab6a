/* test_mesh_check_selftest.c -- the mesh checker (support_mesh_check.c) on meshes built by
 * hand: correct ones must pass every property, and each planted defect (a flipped tet, a
 * missing tet, a wrong label, a missing or mislabelled constrained triangle, a Steiner
 * point off its face, an edge through a fault) must fail the property it breaks. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "reference.h"
#include "support_mesh_check.h"

#define MAXP 16384
#define MAXF 64
#define MAXT 65536

/* A model and a mesh in fixed arrays, filled by the builders below. */
typedef struct fixture {
    double xyz[3 * MAXP];
    int64_t nv;
    int64_t offs[MAXF + 1], fverts[4 * MAXF];
    int32_t frag[MAXF], rpos[MAXF], rneg[MAXF];
    int64_t nf;
    double pts[3 * MAXP];
    int64_t np;
    int64_t tets[4 * MAXT];
    int32_t treg[MAXT];
    int64_t nt;
    int64_t tris[3 * 4 * MAXT], tface[4 * MAXT];
    int32_t tfrag[4 * MAXT], trp[4 * MAXT], trn[4 * MAXT];
    int64_t ntri;
} fixture;

static int64_t add_vertex(fixture *x, double a, double b, double c)
{
    x->xyz[3 * x->nv] = a;
    x->xyz[3 * x->nv + 1] = b;
    x->xyz[3 * x->nv + 2] = c;
    return x->nv++;
}

/* A face with the given corners, turned so that its normal has a positive component along
 * dir (rpos lies that way). */
static void add_face(fixture *x, const int64_t *v, int n, const double *dir, int32_t frag,
                     int32_t rp, int32_t rn)
{
    double nw[3] = {0, 0, 0};
    for (int k = 0; k < n; k++) {
        const double *p = x->xyz + 3 * v[k], *q = x->xyz + 3 * v[(k + 1) % n];
        nw[0] += (p[1] - q[1]) * (p[2] + q[2]);
        nw[1] += (p[2] - q[2]) * (p[0] + q[0]);
        nw[2] += (p[0] - q[0]) * (p[1] + q[1]);
    }
    const int flip = nw[0] * dir[0] + nw[1] * dir[1] + nw[2] * dir[2] < 0;
    x->offs[x->nf + 1] = x->offs[x->nf] + n;
    for (int k = 0; k < n; k++)
        x->fverts[x->offs[x->nf] + k] = v[flip ? n - 1 - k : k];
    x->frag[x->nf] = frag;
    x->rpos[x->nf] = rp;
    x->rneg[x->nf] = rn;
    x->nf++;
}

static void add_tet(fixture *x, int64_t a, int64_t b, int64_t c, int64_t d, int32_t region)
{
    if (ref_orient3d(x->pts + 3 * a, x->pts + 3 * b, x->pts + 3 * c, x->pts + 3 * d) < 0) {
        int64_t t = a;
        a = b;
        b = t;
    }
    int64_t *t = x->tets + 4 * x->nt;
    t[0] = a;
    t[1] = b;
    t[2] = c;
    t[3] = d;
    x->treg[x->nt++] = region;
}

/* The 6 Kuhn tets of the grid cube with corner index function idx(dx, dy, dz). */
static void kuhn_cube(fixture *x, int64_t (*idx)(int, int, int, int, int, int), int i, int j,
                      int k, int32_t region)
{
    static const int perm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int p = 0; p < 6; p++) {
        int c[3] = {0, 0, 0};
        int64_t v[4];
        v[0] = idx(i, j, k, 0, 0, 0);
        for (int s = 0; s < 3; s++) {
            c[perm[p][s]] = 1;
            v[s + 1] = idx(i, j, k, c[0], c[1], c[2]);
        }
        add_tet(x, v[0], v[1], v[2], v[3], region);
    }
}

/* The constrained triangles: every tet face whose vertices are all corners of one model
 * face (true for these grid meshes, whose face triangles use face corners or points the
 * caller lists as on_face), oriented like the face, recorded once. */
static int on_face(const fixture *x, int64_t f, int64_t v, const int64_t *extra, int nextra)
{
    for (int64_t k = x->offs[f]; k < x->offs[f + 1]; k++)
        if (x->fverts[k] == v)
            return 1;
    for (int e = 0; e < nextra; e++)
        if (extra[2 * e] == f && extra[2 * e + 1] == v)
            return 1;
    return 0;
}

static void make_triangles(fixture *x, const int64_t *extra, int nextra,
                           int (*coplanar)(const fixture *, int64_t, const int64_t *))
{
    x->ntri = 0;
    for (int64_t t = 0; t < x->nt; t++)
        for (int i = 0; i < 4; i++) {
            int64_t tri[3], n = 0;
            for (int j = 0; j < 4; j++)
                if (j != i)
                    tri[n++] = x->tets[4 * t + j];
            for (int64_t f = 0; f < x->nf; f++) {
                if (coplanar ? !coplanar(x, f, tri)
                             : !(on_face(x, f, tri[0], extra, nextra) &&
                                 on_face(x, f, tri[1], extra, nextra) &&
                                 on_face(x, f, tri[2], extra, nextra)))
                    continue;
                int dup = 0;
                for (int64_t q = 0; q < x->ntri && !dup; q++) {
                    int same = 0;
                    for (int a = 0; a < 3; a++)
                        for (int b = 0; b < 3; b++)
                            same += x->tris[3 * q + a] == tri[b];
                    dup = same == 3;
                }
                if (dup)
                    continue;
                /* orient like the face: compare with the face's first three corners */
                const int64_t *fv = x->fverts + x->offs[f];
                double u[3], w[3], nf[3], nt[3];
                for (int a = 0; a < 3; a++) {
                    u[a] = x->xyz[3 * fv[1] + a] - x->xyz[3 * fv[0] + a];
                    w[a] = x->xyz[3 * fv[2] + a] - x->xyz[3 * fv[0] + a];
                }
                nf[0] = u[1] * w[2] - u[2] * w[1];
                nf[1] = u[2] * w[0] - u[0] * w[2];
                nf[2] = u[0] * w[1] - u[1] * w[0];
                for (int a = 0; a < 3; a++) {
                    u[a] = x->pts[3 * tri[1] + a] - x->pts[3 * tri[0] + a];
                    w[a] = x->pts[3 * tri[2] + a] - x->pts[3 * tri[0] + a];
                }
                nt[0] = u[1] * w[2] - u[2] * w[1];
                nt[1] = u[2] * w[0] - u[0] * w[2];
                nt[2] = u[0] * w[1] - u[1] * w[0];
                const int flip = nf[0] * nt[0] + nf[1] * nt[1] + nf[2] * nt[2] < 0;
                int64_t *o = x->tris + 3 * x->ntri;
                o[0] = tri[0];
                o[1] = flip ? tri[2] : tri[1];
                o[2] = flip ? tri[1] : tri[2];
                x->tface[x->ntri] = f;
                x->tfrag[x->ntri] = x->frag[f];
                x->trp[x->ntri] = x->rpos[f];
                x->trn[x->ntri] = x->rneg[f];
                x->ntri++;
            }
        }
}

static check_model model_of(const fixture *x)
{
    check_model m = {x->nv, x->xyz, x->nf, x->offs, x->fverts, x->frag, x->rpos, x->rneg};
    return m;
}

static check_mesh mesh_of(const fixture *x)
{
    check_mesh h = {x->np, x->pts, x->nt, x->tets, x->treg, x->ntri, x->tris, x->tface,
                    x->tfrag, x->trp, x->trn};
    return h;
}

/* Runs the checker; returns its failure counts in c and prints the report. */
static int run(const char *label, const fixture *x, const double *vol, int nreg, int64_t *c)
{
    check_model m = model_of(x);
    check_mesh h = mesh_of(x);
    char report[4096];
    const int nfail = check_mesh_arrays(&m, &h, vol, nreg, c, report, sizeof report);
    printf("-- %s: %d failed\n%s", label, nfail, report);
    return nfail;
}

/* ---- two unit cubes sharing the face x = 1, Kuhn-split, regions 0 and 1 ---- */
static int64_t idx2(int i, int j, int k, int dx, int dy, int dz)
{
    return (i + dx) + 3 * ((j + dy) + 2 * (k + dz));
}

static void two_cubes(fixture *x)
{
    memset(x, 0, sizeof *x);
    for (int z = 0; z < 2; z++)
        for (int y = 0; y < 2; y++)
            for (int xx = 0; xx < 3; xx++)
                add_vertex(x, xx, y, z);
    memcpy(x->pts, x->xyz, sizeof(double) * 3 * (size_t)x->nv);
    x->np = x->nv;
    int32_t frag = 0;
    for (int r = 0; r < 2; r++) {
        for (int axis = 0; axis < 3; axis++)
            for (int side = 0; side < 2; side++) {
                if (axis == 0 && side == 1 - r)
                    continue; /* the shared face, added once below */
                int64_t v[4];
                int n = 0;
                for (int b = 0; b < 2; b++)
                    for (int a = 0; a < 2; a++) {
                        int c[3];
                        c[axis] = side;
                        c[(axis + 1) % 3] = (b ? 1 - a : a);
                        c[(axis + 2) % 3] = b;
                        v[n++] = idx2(r, 0, 0, c[0], c[1], c[2]);
                    }
                double dir[3] = {0, 0, 0};
                dir[axis] = side ? 1 : -1;
                add_face(x, v, 4, dir, frag++, -1, r);
            }
        kuhn_cube(x, idx2, r, 0, 0, r);
    }
    const int64_t shared[4] = {idx2(1, 0, 0, 0, 0, 0), idx2(1, 0, 0, 0, 1, 0),
                               idx2(1, 0, 0, 0, 1, 1), idx2(1, 0, 0, 0, 0, 1)};
    const double px[3] = {1, 0, 0};
    add_face(x, shared, 4, px, frag, 1, 0);
    make_triangles(x, NULL, 0, NULL);
}

/* ---- the unit cube coned from its centre, face z = 0 split at a Steiner point S ---- */
static int coplanar_z0_or_corners(const fixture *x, int64_t f, const int64_t *tri)
{
    /* S (point 8) lies on face f when f is the face z = 0 */
    for (int i = 0; i < 3; i++) {
        if (tri[i] == 8) {
            const int64_t *fv = x->fverts + x->offs[f];
            if (!(x->xyz[3 * fv[0] + 2] == 0 && x->xyz[3 * fv[1] + 2] == 0 &&
                  x->xyz[3 * fv[2] + 2] == 0))
                return 0;
            continue;
        }
        if (tri[i] == 9)
            return 0;
        int found = 0;
        for (int64_t k = x->offs[f]; k < x->offs[f + 1]; k++)
            found |= x->fverts[k] == tri[i];
        if (!found)
            return 0;
    }
    return 1;
}

static void coned_cube(fixture *x, double sz)
{
    memset(x, 0, sizeof *x);
    for (int k = 0; k < 8; k++)
        add_vertex(x, k & 1, (k >> 1) & 1, (k >> 2) & 1);
    for (int axis = 0; axis < 3; axis++)
        for (int side = 0; side < 2; side++) {
            int64_t v[4];
            int n = 0;
            for (int b = 0; b < 2; b++)
                for (int a = 0; a < 2; a++) {
                    int c[3];
                    c[axis] = side;
                    c[(axis + 1) % 3] = (b ? 1 - a : a);
                    c[(axis + 2) % 3] = b;
                    v[n++] = c[0] + 2 * c[1] + 4 * c[2];
                }
            double dir[3] = {0, 0, 0};
            dir[axis] = side ? 1 : -1;
            add_face(x, v, 4, dir, (int32_t)x->nf, -1, 0);
        }
    memcpy(x->pts, x->xyz, sizeof(double) * 3 * 8);
    const double S[3] = {0.5, 0.5, sz}, C[3] = {0.5, 0.5, 0.5};
    memcpy(x->pts + 24, S, sizeof S);
    memcpy(x->pts + 27, C, sizeof C);
    x->np = 10;
    /* the surface: face z = 0 as 4 triangles around S, the other faces by a diagonal */
    for (int64_t f = 0; f < x->nf; f++) {
        const int64_t *fv = x->fverts + x->offs[f];
        const int z0 = x->xyz[3 * fv[0] + 2] == 0 && x->xyz[3 * fv[1] + 2] == 0 &&
                       x->xyz[3 * fv[2] + 2] == 0;
        if (z0)
            for (int k = 0; k < 4; k++)
                add_tet(x, fv[k], fv[(k + 1) % 4], 8, 9, 0);
        else {
            add_tet(x, fv[0], fv[1], fv[2], 9, 0);
            add_tet(x, fv[0], fv[2], fv[3], 9, 0);
        }
    }
    make_triangles(x, NULL, 0, coplanar_z0_or_corners);
}

/* ---- the unit cube (Kuhn) with a dangling square at z = 0.5 that the mesh ignores ---- */
static int64_t idx1(int i, int j, int k, int dx, int dy, int dz)
{
    return (i + dx) + 2 * ((j + dy) + 2 * (k + dz));
}

static void cube_ignoring_fault(fixture *x)
{
    memset(x, 0, sizeof *x);
    for (int k = 0; k < 8; k++)
        add_vertex(x, k & 1, (k >> 1) & 1, (k >> 2) & 1);
    for (int axis = 0; axis < 3; axis++)
        for (int side = 0; side < 2; side++) {
            int64_t v[4];
            int n = 0;
            for (int b = 0; b < 2; b++)
                for (int a = 0; a < 2; a++) {
                    int c[3];
                    c[axis] = side;
                    c[(axis + 1) % 3] = (b ? 1 - a : a);
                    c[(axis + 2) % 3] = b;
                    v[n++] = c[0] + 2 * c[1] + 4 * c[2];
                }
            double dir[3] = {0, 0, 0};
            dir[axis] = side ? 1 : -1;
            add_face(x, v, 4, dir, (int32_t)x->nf, -1, 0);
        }
    int64_t sq[4];
    sq[0] = add_vertex(x, 0.25, 0.25, 0.5);
    sq[1] = add_vertex(x, 0.75, 0.25, 0.5);
    sq[2] = add_vertex(x, 0.75, 0.75, 0.5);
    sq[3] = add_vertex(x, 0.25, 0.75, 0.5);
    const double up[3] = {0, 0, 1};
    add_face(x, sq, 4, up, (int32_t)x->nf, 0, 0);
    memcpy(x->pts, x->xyz, sizeof(double) * 3 * (size_t)x->nv);
    x->np = x->nv;
    kuhn_cube(x, idx1, 0, 0, 0, 0);
    make_triangles(x, NULL, 0, NULL);
}

/* ---- an n^3 Kuhn grid of the unit cube, one region, 6 quad faces: scale test ---- */
static int grid_n;
static const int64_t *grid_renumber;
static int64_t idxg(int i, int j, int k, int dx, int dy, int dz)
{
    return (i + dx) + (grid_n + 1) * ((j + dy) + (grid_n + 1) * (k + dz));
}
static int64_t idxr(int i, int j, int k, int dx, int dy, int dz)
{
    return grid_renumber[idxg(i, j, k, dx, dy, dz)];
}

static int coplanar_box_side(const fixture *x, int64_t f, const int64_t *tri)
{
    /* face f is a side of the unit cube: all its corners share one coordinate value */
    const int64_t *fv = x->fverts + x->offs[f];
    for (int a = 0; a < 3; a++) {
        const double c = x->xyz[3 * fv[0] + a];
        if (x->xyz[3 * fv[1] + a] == c && x->xyz[3 * fv[2] + a] == c)
            return x->pts[3 * tri[0] + a] == c && x->pts[3 * tri[1] + a] == c &&
                   x->pts[3 * tri[2] + a] == c;
    }
    return 0;
}

static fixture *big_grid(int n)
{
    fixture *x = calloc(1, sizeof *x);
    grid_n = n;
    const int64_t corner[8] = {idxg(0, 0, 0, 0, 0, 0), idxg(n - 1, 0, 0, 1, 0, 0),
                               idxg(0, n - 1, 0, 0, 1, 0), idxg(n - 1, n - 1, 0, 1, 1, 0),
                               idxg(0, 0, n - 1, 0, 0, 1), idxg(n - 1, 0, n - 1, 1, 0, 1),
                               idxg(0, n - 1, n - 1, 0, 1, 1), idxg(n - 1, n - 1, n - 1, 1, 1, 1)};
    /* the model's vertices are the 8 corners; the mesh's points start with them */
    for (int k = 0; k < 8; k++)
        add_vertex(x, k & 1, (k >> 1) & 1, (k >> 2) & 1);
    for (int axis = 0; axis < 3; axis++)
        for (int side = 0; side < 2; side++) {
            int64_t v[4];
            int m = 0;
            for (int b = 0; b < 2; b++)
                for (int a = 0; a < 2; a++) {
                    int c[3];
                    c[axis] = side;
                    c[(axis + 1) % 3] = (b ? 1 - a : a);
                    c[(axis + 2) % 3] = b;
                    v[m++] = c[0] + 2 * c[1] + 4 * c[2];
                }
            double dir[3] = {0, 0, 0};
            dir[axis] = side ? 1 : -1;
            add_face(x, v, 4, dir, (int32_t)x->nf, -1, 0);
        }
    /* grid points, renumbered so that the 8 corners come first */
    const int64_t ng = (int64_t)(n + 1) * (n + 1) * (n + 1);
    int64_t *ren = malloc((size_t)ng * sizeof(int64_t));
    for (int64_t g = 0; g < ng; g++)
        ren[g] = -1;
    for (int k = 0; k < 8; k++)
        ren[corner[k]] = k;
    int64_t next = 8;
    for (int64_t g = 0; g < ng; g++) {
        if (ren[g] < 0)
            ren[g] = next++;
        const int64_t i = g % (n + 1), j = (g / (n + 1)) % (n + 1), k = g / ((n + 1) * (n + 1));
        x->pts[3 * ren[g]] = (double)i / n;
        x->pts[3 * ren[g] + 1] = (double)j / n;
        x->pts[3 * ren[g] + 2] = (double)k / n;
    }
    x->np = ng;
    grid_renumber = ren;
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++)
                kuhn_cube(x, idxr, i, j, k, 0);
    free(ren);
    /* boundary triangles directly (faster than make_triangles' quadratic dedupe) */
    x->ntri = 0;
    for (int64_t t = 0; t < x->nt; t++)
        for (int i = 0; i < 4; i++) {
            int64_t tri[3], m = 0;
            for (int j = 0; j < 4; j++)
                if (j != i)
                    tri[m++] = x->tets[4 * t + j];
            for (int64_t f = 0; f < x->nf; f++)
                if (coplanar_box_side(x, f, tri)) {
                    /* outward: the apex is inside, so orient so that it is on the negative
                     * side: (tri) with apex side < 0 */
                    const double *A = x->pts + 3 * x->tets[4 * t + i];
                    if (ref_orient3d(x->pts + 3 * tri[0], x->pts + 3 * tri[1], x->pts + 3 * tri[2],
                                     A) > 0) {
                        const int64_t s = tri[1];
                        tri[1] = tri[2];
                        tri[2] = s;
                    }
                    memcpy(x->tris + 3 * x->ntri, tri, sizeof tri);
                    x->tface[x->ntri] = f;
                    x->tfrag[x->ntri] = x->frag[f];
                    x->trp[x->ntri] = -1;
                    x->trn[x->ntri] = 0;
                    x->ntri++;
                }
        }
    return x;
}

int main(void)
{
    static fixture x;
    int64_t c[CHECK_PROPERTY_COUNT];
    double vol[2];

    /* the expected volumes come from the construction: unit cubes */
    vol[0] = vol[1] = 1.0;
    two_cubes(&x);
    CHECK(x.nt == 12);
    CHECK(x.ntri == 22); /* 10 exterior quads x 2 + the shared quad x 2 */
    CHECK(run("two cubes, correct", &x, vol, 2, c) == 0);

    /* the checker's own volumes agree with the construction */
    {
        check_model m = model_of(&x);
        double mv[2];
        CHECK(check_model_region_volumes(&m, mv, 2) == 2);
        CHECK(mv[0] == 1.0 && mv[1] == 1.0);
    }

    two_cubes(&x);
    {
        int64_t t = x.tets[0];
        x.tets[0] = x.tets[1];
        x.tets[1] = t;
    }
    CHECK(run("a flipped tet", &x, vol, 2, c) > 0);
    CHECK(c[CHECK_ORIENTATION] == 1);

    two_cubes(&x);
    x.nt--;
    CHECK(run("a missing tet", &x, vol, 2, c) > 0);
    CHECK(c[CHECK_OUTER_BOUNDARY] > 0);
    CHECK(c[CHECK_VOLUME] > 0);
    CHECK(c[CHECK_ORIENTATION] == 0);

    two_cubes(&x);
    for (int64_t t = 0; t < x.nt; t++)
        if (x.treg[t] == 0) {
            x.treg[t] = 1; /* one tet of cube 0 labelled as region 1 */
            break;
        }
    CHECK(run("a wrong tet label", &x, vol, 2, c) > 0);
    CHECK(c[CHECK_SEPARATING] > 0 || c[CHECK_SIDES] > 0);
    CHECK(c[CHECK_VOLUME] > 0);

    two_cubes(&x);
    {
        /* drop one triangle of the shared face */
        int64_t k = 0;
        while (x.trp[k] != 1)
            k++;
        for (int64_t q = k + 1; q < x.ntri; q++) {
            memcpy(x.tris + 3 * (q - 1), x.tris + 3 * q, 3 * sizeof(int64_t));
            x.tface[q - 1] = x.tface[q];
            x.tfrag[q - 1] = x.tfrag[q];
            x.trp[q - 1] = x.trp[q];
            x.trn[q - 1] = x.trn[q];
        }
        x.ntri--;
    }
    CHECK(run("a missing constrained triangle", &x, vol, 2, c) > 0);
    CHECK(c[CHECK_CONFORM_AREA] == 1);
    CHECK(c[CHECK_SEPARATING] == 1);

    two_cubes(&x);
    {
        int64_t k = 0;
        while (x.trp[k] != 1)
            k++;
        x.trp[k] = 0; /* claims region 0 on both sides */
    }
    CHECK(run("a constrained triangle with a wrong side", &x, vol, 2, c) > 0);
    CHECK(c[CHECK_TRIANGLE_RECORD] > 0);
    CHECK(c[CHECK_SIDES] > 0);

    two_cubes(&x);
    {
        int64_t k = 0;
        while (x.trp[k] != 1)
            k++;
        const int64_t s = x.tris[3 * k + 1]; /* turned against its face */
        x.tris[3 * k + 1] = x.tris[3 * k + 2];
        x.tris[3 * k + 2] = s;
    }
    CHECK(run("a constrained triangle turned over", &x, vol, 2, c) > 0);
    CHECK(c[CHECK_TRIANGLE_RECORD] > 0);

    vol[0] = vol[1] = 1.0;
    two_cubes(&x);
    vol[1] = 1.0 + 1e-6;
    CHECK(run("a wrong expected volume", &x, vol, 2, c) == 1);
    CHECK(c[CHECK_VOLUME] == 1);
    vol[1] = 1.0;
    CHECK(run("a wrong region count", &x, vol, 3, c) == 1);
    CHECK(c[CHECK_REGION_COUNT] == 1);

    /* a Steiner point on a face: on it exactly, within the rounding tolerance, and off it */
    coned_cube(&x, 0.0);
    CHECK(x.nt == 14 && x.ntri == 14);
    CHECK(run("coned cube, Steiner point on its face", &x, vol, 1, c) == 0);
    coned_cube(&x, 1e-16); /* half an ulp of 1: what rounding can do */
    CHECK(run("coned cube, Steiner point 1e-16 off its face", &x, vol, 1, c) == 0);
    coned_cube(&x, 1e-12);
    CHECK(run("coned cube, Steiner point 1e-12 off its face", &x, vol, 1, c) > 0);
    CHECK(c[CHECK_CONFORM_PLANE] > 0);

    /* a fault the mesh ignores: the cube's diagonal goes through it */
    cube_ignoring_fault(&x);
    CHECK(run("a mesh edge through a dangling square", &x, vol, 1, c) > 0);
    CHECK(c[CHECK_CROSSING] >= 1);
    CHECK(c[CHECK_CONFORM_AREA] == 1);

    /* scale: a 20^3 Kuhn grid (48000 tets) checks in seconds */
    {
        fixture *g = big_grid(20);
        const double t0 = (double)clock() / CLOCKS_PER_SEC;
        CHECK(run("20^3 Kuhn grid", g, vol, 1, c) == 0);
        printf("   (%lld tets, %lld points checked in %.2f s CPU)\n", (long long)g->nt,
               (long long)g->np, (double)clock() / CLOCKS_PER_SEC - t0);
        free(g);
    }
    return ref_report("test_mesh_check_selftest");
}
