/*
 * test_recovery_extrusion.c -- the twisted, graded extrusion class: thin layers of side
 * quads, each split into two triangles, whose long edges run a small fraction of their
 * length apart and meet at input vertices under angles far below a degree.
 *
 * A square section [-0.5, 0.5]^2 of cells x cells quads is extruded along z through three
 * layers (regions 0, 1, 2) of `steps` steps whose heights shrink geometrically (ratio r),
 * and every step turns the section by `twist` degrees about z (the construction of
 * Data/make_stress_models.py's extrusion, built here in C). The caps and the two
 * interfaces are the turned section's quads split along one diagonal. Each model must
 * mesh with no lattice and no improvement, and with the default options, into a mesh the
 * independent checker accepts exactly (support_mesh_check.h) with the region volumes
 * computed exactly from the input (check_model_region_volumes). A split sequence that
 * does not terminate shows as a refusal (the Steiner-point bound) or the ctest TIMEOUT;
 * the Steiner points and run times are printed, not asserted.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fragmesh.h"
#include "reference.h"
#include "support_mesh_check.h"

#define LAYERS 3
#define EXTERIOR (-1)

typedef struct model {
    double *xyz;
    int64_t nv, cap_v;
    int64_t *tri; /* 3 per triangle */
    int32_t *frag, *rp, *rn;
    int64_t nt, cap_t;
} model;

/* The index of point p, added when no earlier point has exactly its coordinates (the
 * section's ring and the sides share their points bit for bit). */
static int64_t point(model *m, const double p[3])
{
    for (int64_t i = 0; i < m->nv; i++)
        if (m->xyz[3 * i] == p[0] && m->xyz[3 * i + 1] == p[1] && m->xyz[3 * i + 2] == p[2])
            return i;
    if (m->nv == m->cap_v) {
        m->cap_v = 2 * m->cap_v + 64;
        m->xyz = realloc(m->xyz, (size_t)m->cap_v * 3 * sizeof *m->xyz);
        if (!m->xyz)
            abort();
    }
    memcpy(&m->xyz[3 * m->nv], p, 3 * sizeof *p);
    return m->nv++;
}

/* Adds triangle abc turned so that its normal has a positive component along dir; rpos is
 * the region on that side. */
static void triangle(model *m, int64_t a, int64_t b, int64_t c, const double dir[3],
                     int32_t fragment, int32_t rpos, int32_t rneg)
{
    const double *A = &m->xyz[3 * a], *B = &m->xyz[3 * b], *C = &m->xyz[3 * c];
    double u[3], v[3];
    for (int k = 0; k < 3; k++) {
        u[k] = B[k] - A[k];
        v[k] = C[k] - A[k];
    }
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]};
    if (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] < 0) {
        const int64_t t = b;
        b = c;
        c = t;
    }
    if (m->nt == m->cap_t) {
        m->cap_t = 2 * m->cap_t + 64;
        m->tri = realloc(m->tri, (size_t)m->cap_t * 3 * sizeof *m->tri);
        m->frag = realloc(m->frag, (size_t)m->cap_t * sizeof *m->frag);
        m->rp = realloc(m->rp, (size_t)m->cap_t * sizeof *m->rp);
        m->rn = realloc(m->rn, (size_t)m->cap_t * sizeof *m->rn);
        if (!m->tri || !m->frag || !m->rp || !m->rn)
            abort();
    }
    m->tri[3 * m->nt] = a;
    m->tri[3 * m->nt + 1] = b;
    m->tri[3 * m->nt + 2] = c;
    m->frag[m->nt] = fragment;
    m->rp[m->nt] = rpos;
    m->rn[m->nt] = rneg;
    m->nt++;
}

typedef struct shape {
    int cells, steps;
    double twist, ratio;
} shape;

/* Grid point (i, j) of the section turned to `level`, at height z. */
static void turned(const shape *s, int i, int j, int level, double z, double out[3])
{
    const double x = -0.5 + (double)i / s->cells, y = -0.5 + (double)j / s->cells;
    const double a = s->twist * level * (3.14159265358979323846 / 180.0);
    out[0] = cos(a) * x - sin(a) * y;
    out[1] = sin(a) * x + cos(a) * y;
    out[2] = z;
}

static void section(model *m, const shape *s, int level, double z, int32_t fragment,
                    int32_t rpos, int32_t rneg)
{
    static const double up[3] = {0, 0, 1};
    for (int i = 0; i < s->cells; i++)
        for (int j = 0; j < s->cells; j++) {
            double p[4][3];
            turned(s, i, j, level, z, p[0]);
            turned(s, i + 1, j, level, z, p[1]);
            turned(s, i + 1, j + 1, level, z, p[2]);
            turned(s, i, j + 1, level, z, p[3]);
            int64_t v[4];
            for (int k = 0; k < 4; k++)
                v[k] = point(m, p[k]);
            triangle(m, v[0], v[1], v[2], up, fragment, rpos, rneg);
            triangle(m, v[0], v[2], v[3], up, fragment, rpos, rneg);
        }
}

/* The ring of the section's boundary as grid indices, counter-clockwise seen from +z. */
static void ring_point(const shape *s, int k, int *i, int *j)
{
    const int n = s->cells, side = k / n, o = k % n;
    switch (side) {
    case 0: *i = o; *j = 0; break;
    case 1: *i = n; *j = o; break;
    case 2: *i = n - o; *j = n; break;
    default: *i = 0; *j = n - o; break;
    }
}

static void build(model *m, const shape *s)
{
    memset(m, 0, sizeof *m);
    const int levels = LAYERS * s->steps;
    double *z = malloc((size_t)(levels + 1) * sizeof *z);
    if (!z)
        abort();
    z[0] = 0;
    for (int l = 0; l < levels; l++)
        z[l + 1] = z[l] + 0.5 / s->steps * pow(s->ratio, l % s->steps);
    section(m, s, 0, z[0], 0, 0, EXTERIOR);
    for (int layer = 1; layer < LAYERS; layer++)
        section(m, s, layer * s->steps, z[layer * s->steps], layer, layer, layer - 1);
    section(m, s, levels, z[levels], LAYERS, EXTERIOR, LAYERS - 1);
    const int nr = 4 * s->cells;
    for (int level = 0; level < levels; level++) {
        const int32_t region = level / s->steps;
        for (int k = 0; k < nr; k++) {
            int i0, j0, i1, j1;
            ring_point(s, k, &i0, &j0);
            ring_point(s, (k + 1) % nr, &i1, &j1);
            double p[4][3];
            turned(s, i0, j0, level, z[level], p[0]);
            turned(s, i1, j1, level, z[level], p[1]);
            turned(s, i1, j1, level + 1, z[level + 1], p[2]);
            turned(s, i0, j0, level + 1, z[level + 1], p[3]);
            int64_t v[4];
            for (int q = 0; q < 4; q++)
                v[q] = point(m, p[q]);
            const double out[3] = {0.25 * (p[0][0] + p[1][0] + p[2][0] + p[3][0]),
                                   0.25 * (p[0][1] + p[1][1] + p[2][1] + p[3][1]), 0};
            triangle(m, v[0], v[1], v[2], out, LAYERS + 1 + region, EXTERIOR, region);
            triangle(m, v[0], v[2], v[3], out, LAYERS + 1 + region, EXTERIOR, region);
        }
    }
    free(z);
}

static void release(model *m)
{
    free(m->xyz);
    free(m->tri);
    free(m->frag);
    free(m->rp);
    free(m->rn);
}

static void mesh_and_check(const shape *s)
{
    model m;
    build(&m, s);
    int64_t *offs = malloc((size_t)(m.nt + 1) * sizeof *offs);
    if (!offs)
        abort();
    for (int64_t t = 0; t <= m.nt; t++)
        offs[t] = 3 * t;
    const check_model cm = {m.nv, m.xyz, m.nt, offs, m.tri, m.frag, m.rp, m.rn};
    double volumes[LAYERS];
    CHECK(check_model_region_volumes(&cm, volumes, LAYERS) == LAYERS);
    fm_model *fm = NULL;
    CHECK(check_model_to_fm(&cm, &fm) == FM_OK);
    fm_error e;
    CHECK(fm != NULL && fm_model_validate(fm, &e) == FM_OK);
    for (int run = 0; run < 2 && fm; run++) {
        fm_options o;
        fm_options_default(&o);
        if (run == 0) {
            o.lattice = FM_LATTICE_NONE;
            o.improve = 0;
        }
        fm_mesh *mesh = NULL;
        const clock_t c0 = clock();
        const fm_status st = fm_mesh_build(fm, &o, &mesh, &e);
        const double seconds = (double)(clock() - c0) / CLOCKS_PER_SEC;
        printf("cells %d, steps %d, twist %g, ratio %g, %s: %lld points, %lld triangles: "
               "%s in %.2f s",
               s->cells, s->steps, s->twist, s->ratio, run ? "default options" : "no lattice",
               (long long)m.nv, (long long)m.nt, fm_status_name(st), seconds);
        if (st != FM_OK) {
            printf(": %s\n", e.message);
            CHECK(0);
            continue;
        }
        fm_statistics stats;
        fm_mesh_statistics(mesh, &stats);
        printf(", Steiner points edge %lld, face %lld, volume %lld\n",
               (long long)stats.steiner[FM_POINT_EDGE], (long long)stats.steiner[FM_POINT_FACE],
               (long long)stats.steiner[FM_POINT_VOLUME]);
        char report[4096];
        const int failed =
            check_constrained_mesh(&cm, mesh, volumes, LAYERS, NULL, report, sizeof report);
        if (failed)
            fprintf(stderr, "%s\n", report);
        CHECK(failed == 0);
        fm_mesh_free(mesh);
    }
    fm_model_free(fm);
    free(offs);
    release(&m);
}

int main(void)
{
    /* thin layers (the last step of each layer 0.5 / steps x ratio^(steps - 1) high, the
     * section's edges 0.5 long) under small twists, graded layers without twist, and a
     * strong twist over graded layers, where the side triangles of one stack are nearly
     * coplanar with each other and lean over the interfaces: their re-triangulations
     * fail on mesh edges between rounded Steiner points of a triangle that cross in its
     * plane, and on cavities crossed by the next layer's edges */
    static const shape shapes[] = {
        {2, 3, 2.0, 0.5}, {2, 3, 10.0, 0.6}, {2, 4, 0.0, 0.5}, {2, 4, 30.0, 0.7}};
    setvbuf(stdout, NULL, _IOLBF, 0);
    for (size_t k = 0; k < sizeof shapes / sizeof shapes[0]; k++)
        mesh_and_check(&shapes[k]);
    return ref_report("test_recovery_extrusion");
}
