/*
 * test_model_validation.c -- the fragment model builder, its triangulation and
 * fm_model_validate.
 *
 *  - valid models pass: a cube (triangles and quads), two cubes sharing a face, a box
 *    with a dangling fault, a non-convex (L-shaped) prism, an unlabelled cube (alone,
 *    with a sheet inside, with a sheet outside), and a 10^5-triangle box (its
 *    validation time is printed, not asserted);
 *  - one hand-made model per error, checking the status and that the entity fields
 *    name the right face / other face / vertex / fragment / region;
 *  - the caller's arrays are unchanged by every call;
 *  - the triangulation covers each polygon (area by the shoelace formula) with
 *    triangles of the polygon's orientation;
 *  - the octree reports exactly the boxes that touch a query box, each once;
 *  - fm_triangles_intersect agrees with an independent brute-force test (exact integer
 *    arithmetic, intersection computed as a set of points) on every pair of triangles
 *    of small grids and on random small-integer triangles.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common.h"
#include "fragmesh.h"
#include "kernel/intersect.h"
#include "model/model.h"
#include "model/octree.h"
#include "reference.h"

/* ------------------------------------------------------------------------------------
 * Model construction helpers
 * ---------------------------------------------------------------------------------- */

/* A model made of unit cells of an nx x ny x nz grid: cell[i + nx*(j + ny*k)] is a
 * region id or -1 (outside). Every cell face between two different labels becomes a
 * quad (or two triangles when split), oriented along +axis, with the upper cell's
 * label positive; each quad is its own fragment. Grid vertex (i,j,k) has index
 * i + (nx+1)*(j + (ny+1)*k), scaled by `scale`. */
typedef struct grid_model {
    int nx, ny, nz;
    int split;
    double scale;
    const int *cell;
} grid_model;

static int cell_label(const grid_model *g, int i, int j, int k)
{
    if (i < 0 || j < 0 || k < 0 || i >= g->nx || j >= g->ny || k >= g->nz)
        return -1;
    return g->cell[i + g->nx * (j + g->ny * k)];
}

static int64_t gv(const grid_model *g, int i, int j, int k)
{
    return i + (int64_t)(g->nx + 1) * (j + (int64_t)(g->ny + 1) * k);
}

static void add_quad(fm_model *m, const int64_t q[4], int split, int32_t frag, int32_t rp,
                     int32_t rn)
{
    if (split) {
        const int64_t t1[3] = {q[0], q[1], q[2]}, t2[3] = {q[0], q[2], q[3]};
        CHECK(fm_model_add_face(m, t1, 3, frag, rp, rn) == FM_OK);
        CHECK(fm_model_add_face(m, t2, 3, frag, rp, rn) == FM_OK);
    } else {
        CHECK(fm_model_add_face(m, q, 4, frag, rp, rn) == FM_OK);
    }
}

static fm_model *build_grid(const grid_model *g, double dx, double dy, double dz)
{
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    const int64_t nv = (int64_t)(g->nx + 1) * (g->ny + 1) * (g->nz + 1);
    double *xyz = malloc((size_t)nv * 3 * sizeof(double));
    for (int k = 0; k <= g->nz; k++)
        for (int j = 0; j <= g->ny; j++)
            for (int i = 0; i <= g->nx; i++) {
                double *x = xyz + 3 * gv(g, i, j, k);
                x[0] = dx + g->scale * i;
                x[1] = dy + g->scale * j;
                x[2] = dz + g->scale * k;
            }
    CHECK(fm_model_add_vertices(m, xyz, nv) == FM_OK);
    free(xyz);
    int32_t frag = 0;
    for (int k = 0; k <= g->nz; k++)
        for (int j = 0; j <= g->ny; j++)
            for (int i = 0; i <= g->nx; i++) {
                const int here = cell_label(g, i, j, k);
                /* +x face at x = i between cells (i-1,j,k) and (i,j,k). */
                if (j < g->ny && k < g->nz) {
                    const int lower = cell_label(g, i - 1, j, k);
                    if (lower != here) {
                        int64_t q[4] = {gv(g, i, j, k), gv(g, i, j + 1, k), gv(g, i, j + 1, k + 1),
                                        gv(g, i, j, k + 1)};
                        add_quad(m, q, g->split, frag++, here, lower);
                    }
                }
                if (i < g->nx && k < g->nz) {
                    const int lower = cell_label(g, i, j - 1, k);
                    if (lower != here) {
                        int64_t q[4] = {gv(g, i, j, k), gv(g, i, j, k + 1), gv(g, i + 1, j, k + 1),
                                        gv(g, i + 1, j, k)};
                        add_quad(m, q, g->split, frag++, here, lower);
                    }
                }
                if (i < g->nx && j < g->ny) {
                    const int lower = cell_label(g, i, j, k - 1);
                    if (lower != here) {
                        int64_t q[4] = {gv(g, i, j, k), gv(g, i + 1, j, k), gv(g, i + 1, j + 1, k),
                                        gv(g, i, j + 1, k)};
                        add_quad(m, q, g->split, frag++, here, lower);
                    }
                }
            }
    return m;
}

static fm_model *unit_cube(int split)
{
    static const int one[1] = {0};
    grid_model g = {1, 1, 1, split, 1.0, one};
    return build_grid(&g, 0, 0, 0);
}

/* A model from flat arrays: nf faces of `size` vertices each. */
static fm_model *from_arrays(const double *xyz, int64_t nv, const int64_t *faces, int nf,
                             int size, const int32_t *frag, const int32_t *rp, const int32_t *rn)
{
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    CHECK(fm_model_add_vertices(m, xyz, nv) == FM_OK);
    for (int f = 0; f < nf; f++)
        CHECK(fm_model_add_face(m, faces + (int64_t)size * f, size, frag[f], rp[f], rn[f]) ==
              FM_OK);
    return m;
}

static double cube_xyz[8 * 3];
static int64_t cube_tris[12 * 3];
/* The unit cube as 12 outward triangles (vertex i = x + 2y + 4z); triangle t comes
 * from side t / 2. */
static void make_cube_arrays(void)
{
    for (int v = 0; v < 8; v++) {
        cube_xyz[3 * v] = v & 1;
        cube_xyz[3 * v + 1] = (v >> 1) & 1;
        cube_xyz[3 * v + 2] = (v >> 2) & 1;
    }
    static const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (int s = 0; s < 6; s++) {
        const int *q = quads[s];
        int64_t *t = cube_tris + 6 * s;
        t[0] = q[0], t[1] = q[1], t[2] = q[2];
        t[3] = q[0], t[4] = q[2], t[5] = q[3];
    }
}

/* The cube's 12 triangles (all but triangle `skip`; -1 keeps all), fragment = side
 * (t / 2), outward normals (RegionPositive -1, RegionNegative 0), plus extra vertices
 * (numbered from 8) for the caller's extra faces. */
static fm_model *cube_plus(const double *extra_xyz, int extra_nv, int skip)
{
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
    if (extra_nv)
        CHECK(fm_model_add_vertices(m, extra_xyz, extra_nv) == FM_OK);
    for (int t = 0; t < 12; t++)
        if (t != skip)
            CHECK(fm_model_add_face(m, cube_tris + 3 * t, 3, t / 2, -1, 0) == FM_OK);
    return m;
}

static fm_status validate(const fm_model *m, fm_error *e)
{
    fm_status st = fm_model_validate(m, e);
    if (st != FM_OK)
        printf("  [%s] %s\n", fm_status_name(st), e->message);
    return st;
}

static int mentions(const fm_error *e, const char *s)
{
    return strstr(e->message, s) != NULL;
}

/* ------------------------------------------------------------------------------------
 * Valid models
 * ---------------------------------------------------------------------------------- */

static void test_valid_models(void)
{
    fm_error e;
    for (int split = 0; split < 2; split++) {
        fm_model *m = unit_cube(split);
        CHECK(fm_model_num_faces(m) == (split ? 12 : 6));
        CHECK(validate(m, &e) == FM_OK);
        CHECK(e.status == FM_OK && e.face == -1 && e.region == -1);
        fm_model_free(m);
    }
    { /* two cubes sharing a face, two regions */
        static const int cells[2] = {0, 1};
        for (int split = 0; split < 2; split++) {
            grid_model g = {2, 1, 1, split, 1.0, cells};
            fm_model *m = build_grid(&g, 0, 0, 0);
            CHECK(validate(m, &e) == FM_OK);
            fm_model_free(m);
        }
    }
    { /* a 3 x 2 x 2 block of 5 regions with one empty cell (a notch) */
        static const int cells[12] = {0, 0, 1, 2, 2, 1, 3, 3, 4, -1, 3, 4};
        grid_model g = {3, 2, 2, 1, 0.5, cells};
        fm_model *m = build_grid(&g, -3.25, 7.0, 1e3);
        CHECK(validate(m, &e) == FM_OK);
        fm_model_free(m);
    }
    { /* a box of two cells, one region, with a dangling fault on the middle plane
       * sharing the bottom edge x = 1 and free elsewhere, and a floating dangling
       * triangle */
        static const int cells[2] = {0, 0};
        grid_model g = {2, 1, 1, 1, 1.0, cells};
        fm_model *m = build_grid(&g, 0, 0, 0);
        const int64_t base = fm_model_num_vertices(m);
        const double extra[] = {1, 0.5, 0.5, 0.4, 0.3, 0.5, 0.6, 0.3, 0.5, 0.5, 0.7, 0.6};
        CHECK(fm_model_add_vertices(m, extra, 4) == FM_OK);
        /* grid vertices (1,0,0) and (1,1,0) */
        const int64_t fault[3] = {gv(&g, 1, 0, 0), gv(&g, 1, 1, 0), base};
        const int64_t floating[3] = {base + 1, base + 2, base + 3};
        CHECK(fm_model_add_face(m, fault, 3, 100, 0, 0) == FM_OK);
        CHECK(fm_model_add_face(m, floating, 3, 101, 0, 0) == FM_OK);
        CHECK(validate(m, &e) == FM_OK);
        fm_model_free(m);
    }
    { /* an L-shaped prism: non-convex hexagons on top and bottom */
        const double xyz[] = {0, 0, 0, 2, 0, 0, 2, 1, 0, 1, 1, 0, 1, 2, 0, 0, 2, 0,
                              0, 0, 1, 2, 0, 1, 2, 1, 1, 1, 1, 1, 1, 2, 1, 0, 2, 1};
        fm_model *m = NULL;
        CHECK(fm_model_create(&m) == FM_OK);
        CHECK(fm_model_add_vertices(m, xyz, 12) == FM_OK);
        const int64_t top[6] = {6, 7, 8, 9, 10, 11}, bottom[6] = {5, 4, 3, 2, 1, 0};
        CHECK(fm_model_add_face(m, top, 6, 0, -1, 0) == FM_OK);
        CHECK(fm_model_add_face(m, bottom, 6, 1, -1, 0) == FM_OK);
        for (int i = 0; i < 6; i++) { /* side quad over the bottom edge i -> i+1 */
            const int64_t q[4] = {i, (i + 1) % 6, 6 + (i + 1) % 6, 6 + i};
            CHECK(fm_model_add_face(m, q, 4, 2 + i, -1, 0) == FM_OK);
        }
        CHECK(validate(m, &e) == FM_OK);
        fm_model_free(m);
    }
    { /* an unlabelled cube with a sheet inside it, and with one outside it (valid too:
       * the flood fill of fm_mesh_build decides where a face with a free edge lies) */
        for (int outside = 0; outside < 2; outside++) {
            fm_model *m = NULL;
            CHECK(fm_model_create(&m) == FM_OK);
            CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
            for (int t = 0; t < 12; t++)
                CHECK(fm_model_add_face(m, cube_tris + 3 * t, 3, 0, FM_UNLABELLED,
                                        FM_UNLABELLED) == FM_OK);
            const double x0 = outside ? 1.5 : 0.2;
            const double sheet[9] = {x0, 0.2, 0.5, x0 + 0.4, 0.2, 0.5, x0 + 0.2, 0.8, 0.5};
            const int64_t v[3] = {8, 9, 10};
            CHECK(fm_model_add_vertices(m, sheet, 3) == FM_OK);
            CHECK(fm_model_add_face(m, v, 3, 1, FM_UNLABELLED, FM_UNLABELLED) == FM_OK);
            CHECK(validate(m, &e) == FM_OK);
            fm_model_free(m);
        }
    }
    { /* an unlabelled cube, and an unlabelled pair of cubes with the shared face */
        fm_model *m = NULL;
        CHECK(fm_model_create(&m) == FM_OK);
        CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
        for (int t = 0; t < 12; t++)
            CHECK(fm_model_add_face(m, cube_tris + 3 * t, 3, 0, FM_UNLABELLED, FM_UNLABELLED) ==
                  FM_OK);
        CHECK(validate(m, &e) == FM_OK);
        fm_model_free(m);
    }
    { /* a cube with its outward normals labelled the inside-out way is also valid when
       * the labels follow: normals inward, region 0 on the positive side */
        fm_model *m = NULL;
        CHECK(fm_model_create(&m) == FM_OK);
        CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
        for (int t = 0; t < 12; t++) {
            const int64_t *q = cube_tris + 3 * t;
            const int64_t r[3] = {q[0], q[2], q[1]};
            CHECK(fm_model_add_face(m, r, 3, t / 2, 0, -1) == FM_OK);
        }
        CHECK(validate(m, &e) == FM_OK);
        fm_model_free(m);
    }
    { /* every vertex goes into the mesh, so an unused copy of a vertex is refused too */
        const double dup[3] = {1, 1, 0};
        fm_model *m = cube_plus(dup, 1, -1);
        CHECK(validate(m, &e) == FM_ERR_COINCIDENT_VERTICES);
        CHECK(e.vertex == 8);
        fm_model_free(m);
    }
}

/* ------------------------------------------------------------------------------------
 * One model per error
 * ---------------------------------------------------------------------------------- */

static void test_arguments(void)
{
    fm_model *m = NULL;
    fm_error e;
    CHECK(fm_model_create(NULL) == FM_ERR_ARGUMENT);
    CHECK(fm_model_create(&m) == FM_OK && m);
    const double x[3] = {0, 0, 0};
    const int64_t f[3] = {0, 1, 2};
    CHECK(fm_model_add_vertices(NULL, x, 1) == FM_ERR_ARGUMENT);
    CHECK(fm_model_add_vertices(m, x, -1) == FM_ERR_ARGUMENT);
    CHECK(fm_model_add_vertices(m, NULL, 1) == FM_ERR_ARGUMENT);
    CHECK(fm_model_add_vertices(m, NULL, 0) == FM_OK);
    CHECK(fm_model_add_face(NULL, f, 3, 0, 0, -1) == FM_ERR_ARGUMENT);
    CHECK(fm_model_add_face(m, NULL, 3, 0, 0, -1) == FM_ERR_ARGUMENT);
    CHECK(fm_model_add_face(m, f, 2, 0, 0, -1) == FM_ERR_ARGUMENT);
    CHECK(fm_model_add_face(m, f, -3, 0, 0, -1) == FM_ERR_ARGUMENT);
    CHECK(fm_model_add_face(m, f, 3, -1, 0, -1) == FM_ERR_ARGUMENT);
    CHECK(fm_model_num_vertices(m) == 0 && fm_model_num_faces(m) == 0);
    CHECK(fm_model_validate(NULL, &e) == FM_ERR_ARGUMENT);
    /* no faces */
    CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
    CHECK(validate(m, &e) == FM_ERR_EMPTY_MODEL);
    CHECK(e.status == FM_ERR_EMPTY_MODEL && e.face == -1 && e.vertex == -1);
    CHECK(fm_model_validate(m, NULL) == FM_ERR_EMPTY_MODEL);
    fm_model_free(m);
    fm_model_free(NULL);
}

static void test_nonfinite(void)
{
    const double bad[3] = {NAN, INFINITY, -INFINITY};
    for (int k = 0; k < 3; k++) {
        double xyz[24];
        memcpy(xyz, cube_xyz, sizeof xyz);
        xyz[3 * 5 + k] = bad[k];
        int32_t fr[12], rp[12], rn[12];
        for (int t = 0; t < 12; t++)
            fr[t] = t / 2, rp[t] = -1, rn[t] = 0;
        fm_model *m = from_arrays(xyz, 8, cube_tris, 12, 3, fr, rp, rn);
        fm_error e;
        CHECK(validate(m, &e) == FM_ERR_NONFINITE);
        CHECK(e.vertex == 5 && e.face == -1);
        CHECK(mentions(&e, "vertex 5"));
        fm_model_free(m);
    }
}

static void test_index_range(void)
{
    fm_error e;
    for (int variant = 0; variant < 2; variant++) {
        fm_model *m = cube_plus(NULL, 0, -1);
        const int64_t f[3] = {0, variant ? 99 : -1, 1};
        CHECK(fm_model_add_face(m, f, 3, 7, -1, 0) == FM_OK);
        CHECK(validate(m, &e) == FM_ERR_INDEX_RANGE);
        CHECK(e.face == 12 && e.fragment == 7 && e.vertex == (variant ? 99 : -1));
        CHECK(mentions(&e, "face 12") && mentions(&e, "8 vertices"));
        fm_model_free(m);
    }
}

static void test_repeated_vertex(void)
{
    fm_error e;
    fm_model *m = cube_plus(NULL, 0, -1);
    const int64_t f[3] = {0, 3, 3};
    CHECK(fm_model_add_face(m, f, 3, 6, -1, 0) == FM_OK);
    CHECK(validate(m, &e) == FM_ERR_REPEATED_VERTEX);
    CHECK(e.face == 12 && e.vertex == 3 && e.fragment == 6);
    fm_model_free(m);
    /* in a long polygon (the sorting path) */
    m = cube_plus(NULL, 0, -1);
    int64_t big[40];
    for (int i = 0; i < 40; i++)
        big[i] = i % 8 == 0 ? i / 8 : 8 + i;
    big[37] = 2; /* vertex 2 appears at 16 (i / 8 == 2) and at 37 */
    CHECK(fm_model_add_face(m, big, 40, 9, -1, 0) == FM_OK);
    double *xyz = calloc(3 * 50, sizeof(double));
    CHECK(fm_model_add_vertices(m, xyz, 50) == FM_OK);
    free(xyz);
    CHECK(validate(m, &e) == FM_ERR_REPEATED_VERTEX);
    CHECK(e.face == 12 && e.vertex == 2 && e.fragment == 9);
    fm_model_free(m);
}

static void test_zero_area(void)
{
    fm_error e;
    const double extra[6] = {2, 0, 0, 3, 0, 0}; /* vertices 8, 9 on the line of 0-1 */
    fm_model *m = cube_plus(extra, 2, -1);
    const int64_t tri[3] = {0, 1, 8};
    CHECK(fm_model_add_face(m, tri, 3, 4, -1, 0) == FM_OK);
    CHECK(validate(m, &e) == FM_ERR_ZERO_AREA);
    CHECK(e.face == 12 && e.fragment == 4);
    fm_model_free(m);
    m = cube_plus(extra, 2, -1);
    const int64_t quad[4] = {0, 1, 8, 9};
    CHECK(fm_model_add_face(m, quad, 4, 5, -1, 0) == FM_OK);
    CHECK(validate(m, &e) == FM_ERR_ZERO_AREA);
    CHECK(e.face == 12 && e.fragment == 5);
    fm_model_free(m);
}

static void test_nonplanar(void)
{
    fm_error e;
    /* The cube of quads with a pentagon: its first four vertices lie in z = 0, the
     * last one does not (by 2^-40: only an exact test sees it). */
    fm_model *m = unit_cube(0);
    const double extra[3] = {0.5, -0.5, 0x1p-40};
    CHECK(fm_model_add_vertices(m, extra, 1) == FM_OK);
    const int64_t pent[5] = {0, 2, 3, 1, 8};
    CHECK(fm_model_add_face(m, pent, 5, 3, -1, 0) == FM_OK);
    CHECK(validate(m, &e) == FM_ERR_NONPLANAR);
    CHECK(e.face == 6 && e.vertex == 8 && e.fragment == 3);
    fm_model_free(m);
}

static void test_region_labels(void)
{
    fm_error e;
    struct {
        int32_t rp, rn;
        int64_t region;
    } cases[] = {{-1, -1, -1}, {-5, 0, -5}, {0, -7, -7}, {FM_UNLABELLED, 0, FM_UNLABELLED},
                 {-1, FM_UNLABELLED, FM_UNLABELLED}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fm_model *m = NULL;
        CHECK(fm_model_create(&m) == FM_OK);
        CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
        for (int t = 0; t < 12; t++)
            CHECK(fm_model_add_face(m, cube_tris + 3 * t, 3, t / 2, t == 7 ? cases[i].rp : -1,
                                    t == 7 ? cases[i].rn : 0) == FM_OK);
        CHECK(validate(m, &e) == FM_ERR_REGION_LABEL);
        CHECK(e.face == 7 && e.fragment == 3 && e.region == cases[i].region);
        fm_model_free(m);
    }
    /* mixing: face 0 unlabelled, the others labelled */
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
    for (int t = 0; t < 12; t++)
        CHECK(fm_model_add_face(m, cube_tris + 3 * t, 3, t / 2, t ? -1 : FM_UNLABELLED,
                                t ? 0 : FM_UNLABELLED) == FM_OK);
    CHECK(validate(m, &e) == FM_ERR_REGION_LABEL);
    CHECK(e.face == 1 && e.other_face == 0);
    fm_model_free(m);
}

static void test_duplicate_face(void)
{
    fm_error e;
    fm_model *m = cube_plus(NULL, 0, -1);
    const int64_t *t5 = cube_tris + 3 * 5;
    const int64_t rev[3] = {t5[2], t5[1], t5[0]};
    CHECK(fm_model_add_face(m, rev, 3, 11, 0, -1) == FM_OK);
    CHECK(validate(m, &e) == FM_ERR_DUPLICATE_FACE);
    CHECK(e.face == 12 && e.other_face == 5 && e.fragment == 11);
    fm_model_free(m);
    /* polygons: the same quad twice, rotated */
    m = unit_cube(0);
    const int64_t q[4] = {3, 1, 0, 2}; /* the bottom quad 0 2 3 1, rotated */
    CHECK(fm_model_add_face(m, q, 4, 12, -1, 0) == FM_OK);
    CHECK(validate(m, &e) == FM_ERR_DUPLICATE_FACE);
    fm_model *ref = unit_cube(0);
    int64_t bottom = -1; /* find the cube's bottom quad independently */
    for (int64_t f = 0; f < fm_model_num_faces(ref); f++) {
        const int64_t *v = fm_model_face_vertices(ref, f);
        int has[4] = {0, 0, 0, 0};
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 4; k++)
                has[k] |= v[i] == q[k];
        if (has[0] && has[1] && has[2] && has[3])
            bottom = f;
    }
    CHECK(bottom >= 0 && e.face == 6 && e.other_face == bottom && e.fragment == 12);
    fm_model_free(ref);
    fm_model_free(m);
}

static void test_coincident(void)
{
    fm_error e;
    const double dup[3] = {1, 1, 0}; /* vertex 8 = vertex 3 */
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
    CHECK(fm_model_add_vertices(m, dup, 1) == FM_OK);
    for (int t = 0; t < 12; t++) {
        int64_t f[3];
        memcpy(f, cube_tris + 3 * t, sizeof f);
        if (t == 0)
            for (int k = 0; k < 3; k++)
                if (f[k] == 3)
                    f[k] = 8;
        CHECK(fm_model_add_face(m, f, 3, t / 2, -1, 0) == FM_OK);
    }
    CHECK(validate(m, &e) == FM_ERR_COINCIDENT_VERTICES);
    CHECK(e.vertex == 8 && mentions(&e, "vertices 3 and 8"));
    fm_model_free(m);
    /* -0.0 and 0.0 are the same point */
    const double negzero[3] = {-0.0, 0, 0};
    m = cube_plus(negzero, 1, -1);
    const int64_t f[3] = {8, 1, 2};
    CHECK(fm_model_add_face(m, f, 3, 9, 0, 0) == FM_OK);
    CHECK(validate(m, &e) == FM_ERR_COINCIDENT_VERTICES);
    CHECK(e.vertex == 8);
    fm_model_free(m);
}

/* An independent check that two input faces do intersect: some triangle of the fan
 * triangulation of one meets some triangle of the other beyond their shared ids
 * (declared below, brute force). */
static int brute_intersect(const double *const a[3], const int64_t ia[3],
                           const double *const b[3], const int64_t ib[3]);

static int faces_really_intersect(const fm_model *m, int64_t f, int64_t g)
{
    const int64_t nf = fm_model_face_size(m, f), ng = fm_model_face_size(m, g);
    const int64_t *vf = fm_model_face_vertices(m, f), *vg = fm_model_face_vertices(m, g);
    /* Convex polygons only (fans), which is what the tests below use. */
    for (int64_t i = 1; i + 1 < nf; i++)
        for (int64_t j = 1; j + 1 < ng; j++) {
            const int64_t ia[3] = {vf[0], vf[i], vf[i + 1]}, ib[3] = {vg[0], vg[j], vg[j + 1]};
            const double *a[3], *b[3];
            for (int k = 0; k < 3; k++) {
                a[k] = fm_model_vertex(m, ia[k]);
                b[k] = fm_model_vertex(m, ib[k]);
            }
            if (brute_intersect(a, ia, b, ib))
                return 1;
        }
    return 0;
}

static void test_intersections(void)
{
    fm_error e;
    { /* two interpenetrating cubes */
        fm_model *m = cube_plus(NULL, 0, -1);
        const int64_t n0 = fm_model_num_faces(m);
        double xyz[24];
        for (int i = 0; i < 24; i++)
            xyz[i] = cube_xyz[i] + 0.5;
        CHECK(fm_model_add_vertices(m, xyz, 8) == FM_OK);
        for (int t = 0; t < 12; t++) {
            int64_t f[3];
            for (int k = 0; k < 3; k++)
                f[k] = cube_tris[3 * t + k] + 8;
            CHECK(fm_model_add_face(m, f, 3, 6 + t / 2, -1, 1) == FM_OK);
        }
        CHECK(validate(m, &e) == FM_ERR_INTERSECTING_FACES);
        CHECK(e.face >= 0 && e.face < n0 && e.other_face >= n0 && e.other_face < 24);
        CHECK(e.fragment == e.face / 2);
        CHECK(faces_really_intersect(m, e.face, e.other_face));
        fm_model_free(m);
    }
    { /* a T-junction: the bottom of cube 1 is a pentagon with a vertex in the middle
       * of the edge x = 1 of cube 0's bottom */
        static const int cells[2] = {0, 1};
        grid_model g = {2, 1, 1, 0, 1.0, cells};
        fm_model *src = build_grid(&g, 0, 0, 0);
        fm_model *m = NULL;
        CHECK(fm_model_create(&m) == FM_OK);
        CHECK(fm_model_add_vertices(m, src->xyz, src->num_vertices) == FM_OK);
        const double mid[3] = {1, 0.5, 0};
        CHECK(fm_model_add_vertices(m, mid, 1) == FM_OK);
        const int64_t vmid = src->num_vertices;
        int64_t pent_face = -1, cube0_bottom = -1, interface = -1;
        for (int64_t f = 0; f < src->num_faces; f++) {
            const int64_t *v = fm_model_face_vertices(src, f);
            double cz = 0, cx = 0, nxs = 0;
            for (int k = 0; k < 4; k++) {
                cz += fm_model_vertex(src, v[k])[2] / 4;
                cx += fm_model_vertex(src, v[k])[0] / 4;
                nxs += fm_model_vertex(src, v[k])[0] == 1.0;
            }
            if (cz == 0 && cx > 1) {
                /* cube 1's bottom a b c d (normal +z, as the grid orients it), with vmid
                 * on its edge d -> a */
                const int64_t q[5] = {gv(&g, 1, 0, 0), gv(&g, 2, 0, 0), gv(&g, 2, 1, 0),
                                      gv(&g, 1, 1, 0), vmid};
                pent_face = fm_model_num_faces(m);
                CHECK(fm_model_add_face(m, q, 5, src->fragment[f], src->region_positive[f],
                                        src->region_negative[f]) == FM_OK);
                continue;
            }
            if (cz == 0 && cx < 1)
                cube0_bottom = fm_model_num_faces(m);
            if (nxs == 4)
                interface = fm_model_num_faces(m);
            CHECK(fm_model_add_face(m, v, 4, src->fragment[f], src->region_positive[f],
                                    src->region_negative[f]) == FM_OK);
        }
        CHECK(validate(m, &e) == FM_ERR_INTERSECTING_FACES);
        CHECK(pent_face >= 0 && cube0_bottom >= 0 && interface >= 0);
        const int64_t lo = e.face < e.other_face ? e.face : e.other_face;
        const int64_t hi = e.face < e.other_face ? e.other_face : e.face;
        CHECK((lo == cube0_bottom || lo == interface || hi == cube0_bottom || hi == interface) &&
              (lo == pent_face || hi == pent_face));
        fm_model_free(m);
        fm_model_free(src);
    }
    { /* a triangle lying in the cube's bottom face, overlapping it */
        const double extra[9] = {0.2, 0.2, 0, 0.6, 0.2, 0, 0.2, 0.6, 0};
        fm_model *m = cube_plus(extra, 3, -1);
        const int64_t f[3] = {8, 10, 9};
        CHECK(fm_model_add_face(m, f, 3, 6, -1, 0) == FM_OK);
        CHECK(validate(m, &e) == FM_ERR_INTERSECTING_FACES);
        CHECK((e.face == 12 || e.other_face == 12) &&
              (e.face < 2 || e.other_face < 2)); /* triangles 0, 1 are the bottom */
        fm_model_free(m);
    }
    { /* a triangle sharing vertex 0 and poking through the cube's side x = 0 */
        const double extra[6] = {-0.5, 0.75, 0.625, 0.375, 0.875, 0.75};
        fm_model *m = cube_plus(extra, 2, -1);
        const int64_t f[3] = {0, 8, 9};
        CHECK(fm_model_add_face(m, f, 3, 6, 0, 0) == FM_OK);
        CHECK(validate(m, &e) == FM_ERR_INTERSECTING_FACES);
        CHECK(e.face == 12 || e.other_face == 12);
        const int64_t other = e.face == 12 ? e.other_face : e.face;
        CHECK(other == 8 || other == 9); /* side x = 0 */
        CHECK(faces_really_intersect(m, 12, other));
        fm_model_free(m);
    }
    { /* a self-intersecting (bow-tie) planar quad */
        const double xyz[12] = {0, 0, 0, 1, 1, 0, 1, 0, 0, 0, 1, 0};
        const int64_t q[4] = {0, 1, 2, 3};
        const int32_t fr[1] = {4}, rp[1] = {0}, rn[1] = {0};
        fm_model *m = from_arrays(xyz, 4, q, 1, 4, fr, rp, rn);
        CHECK(validate(m, &e) == FM_ERR_INTERSECTING_FACES);
        CHECK(e.face == 0 && e.other_face == 0 && e.fragment == 4);
        fm_model_free(m);
    }
}

static void test_open_regions(void)
{
    fm_error e;
    /* the cube without triangle 7 (side 3, y = 1) */
    fm_model *m = cube_plus(NULL, 0, 7);
    CHECK(validate(m, &e) == FM_ERR_OPEN_REGION);
    CHECK(e.region == 0);
    {
        const int64_t *hole = cube_tris + 3 * 7;
        const int64_t vtx_ok = e.vertex == hole[0] || e.vertex == hole[1] || e.vertex == hole[2];
        CHECK(vtx_ok);
        /* the named face (model index; faces after 7 shifted by one) shares an edge with
         * the hole */
        CHECK(e.face >= 0 && e.face < 11);
        const int64_t *v = fm_model_face_vertices(m, e.face);
        int common = 0;
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                common += v[i] == hole[k];
        CHECK(common == 2);
        CHECK(e.fragment == m->fragment[e.face]);
    }
    fm_model_free(m);
    /* unlabelled, without triangle 11, and the same with a sheet inside (its free edges
     * do not close the hole): the named edge is one of the hole's, the face beside it */
    for (int with_sheet = 0; with_sheet < 2; with_sheet++) {
        CHECK(fm_model_create(&m) == FM_OK);
        CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
        for (int t = 0; t < 11; t++)
            CHECK(fm_model_add_face(m, cube_tris + 3 * t, 3, 0, FM_UNLABELLED,
                                    FM_UNLABELLED) == FM_OK);
        if (with_sheet) {
            const double sheet[9] = {0.2, 0.2, 0.5, 0.8, 0.2, 0.5, 0.5, 0.8, 0.5};
            const int64_t v[3] = {8, 9, 10};
            CHECK(fm_model_add_vertices(m, sheet, 3) == FM_OK);
            CHECK(fm_model_add_face(m, v, 3, 1, FM_UNLABELLED, FM_UNLABELLED) == FM_OK);
        }
        CHECK(validate(m, &e) == FM_ERR_OPEN_REGION);
        CHECK(e.region == -1 && e.face >= 0 && e.face < 11 && e.fragment == 0);
        const int64_t *hole = cube_tris + 3 * 11;
        CHECK(e.vertex == hole[0] || e.vertex == hole[1] || e.vertex == hole[2]);
        if (e.face >= 0 && e.face < 11) {
            const int64_t *v = fm_model_face_vertices(m, e.face);
            int common = 0;
            for (int i = 0; i < 3; i++)
                for (int k = 0; k < 3; k++)
                    common += v[i] == hole[k];
            CHECK(common == 2);
        }
        fm_model_free(m);
    }
    /* two regions whose interface is labelled exterior on one side: region 1 open */
    static const int cells[2] = {0, 1};
    grid_model g = {2, 1, 1, 0, 1.0, cells};
    m = build_grid(&g, 0, 0, 0);
    int64_t interface = -1;
    for (int64_t f = 0; f < m->num_faces; f++)
        if (m->region_positive[f] == 1 && m->region_negative[f] == 0)
            interface = f;
    CHECK(interface >= 0);
    m->region_positive[interface] = -1; /* test-only edit of the model's own copy */
    CHECK(validate(m, &e) == FM_ERR_OPEN_REGION);
    CHECK(e.region == 1);
    fm_model_free(m);
}

static void test_contradicting_labels(void)
{
    fm_error e;
    { /* one fragment, two pairs: two separate cubes of regions 0 and 1, all fragment 0 */
        fm_model *m = NULL;
        CHECK(fm_model_create(&m) == FM_OK);
        CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
        double xyz[24];
        for (int i = 0; i < 24; i++)
            xyz[i] = cube_xyz[i] + (i % 3 == 0 ? 5.0 : 0.0);
        CHECK(fm_model_add_vertices(m, xyz, 8) == FM_OK);
        for (int c = 0; c < 2; c++)
            for (int t = 0; t < 12; t++) {
                int64_t f[3];
                for (int k = 0; k < 3; k++)
                    f[k] = cube_tris[3 * t + k] + 8 * c;
                CHECK(fm_model_add_face(m, f, 3, 0, -1, c) == FM_OK);
            }
        CHECK(validate(m, &e) == FM_ERR_CONTRADICTING_LABELS);
        CHECK(e.face == 12 && e.other_face == 0 && e.fragment == 0);
        fm_model_free(m);
    }
    { /* one triangle of side 2 (fragment 2) flipped, labels kept */
        fm_model *m = NULL;
        CHECK(fm_model_create(&m) == FM_OK);
        CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
        for (int t = 0; t < 12; t++) {
            const int64_t *q = cube_tris + 3 * t;
            const int64_t f[3] = {q[0], t == 5 ? q[2] : q[1], t == 5 ? q[1] : q[2]};
            CHECK(fm_model_add_face(m, f, 3, t / 2, -1, 0) == FM_OK);
        }
        CHECK(validate(m, &e) == FM_ERR_CONTRADICTING_LABELS);
        CHECK(((e.face == 4 && e.other_face == 5) || (e.face == 5 && e.other_face == 4)) &&
              e.fragment == 2);
        fm_model_free(m);
    }
    { /* labels on the wrong sides: outward normals but region 0 on the positive side */
        fm_model *m = NULL;
        CHECK(fm_model_create(&m) == FM_OK);
        CHECK(fm_model_add_vertices(m, cube_xyz, 8) == FM_OK);
        for (int t = 0; t < 12; t++)
            CHECK(fm_model_add_face(m, cube_tris + 3 * t, 3, t / 2, 0, -1) == FM_OK);
        CHECK(validate(m, &e) == FM_ERR_CONTRADICTING_LABELS);
        CHECK(e.region == 0 && mentions(&e, "volume"));
        fm_model_free(m);
    }
    { /* two cubes; the interface quad (its own fragment) reversed with its labels kept */
        static const int cells[2] = {0, 1};
        grid_model g = {2, 1, 1, 0, 1.0, cells};
        fm_model *m = build_grid(&g, 0, 0, 0);
        int64_t interface = -1;
        for (int64_t f = 0; f < m->num_faces; f++)
            if (m->region_positive[f] == 1 && m->region_negative[f] == 0)
                interface = f;
        CHECK(interface >= 0);
        int64_t *v = m->face_vertices + m->face_offsets[interface];
        int64_t t = v[1];
        v[1] = v[3];
        v[3] = t;
        CHECK(validate(m, &e) == FM_ERR_CONTRADICTING_LABELS);
        CHECK(e.region == 0 || e.region == 1);
        CHECK(e.face >= 0 && e.vertex >= 0);
        fm_model_free(m);
    }
    { /* region 5 appears only on a dangling triangle */
        const double extra[9] = {0.2, 0.2, 0.5, 0.6, 0.2, 0.5, 0.2, 0.6, 0.5};
        fm_model *m = cube_plus(extra, 3, -1);
        const int64_t f[3] = {8, 9, 10};
        CHECK(fm_model_add_face(m, f, 3, 6, 5, 5) == FM_OK);
        CHECK(validate(m, &e) == FM_ERR_CONTRADICTING_LABELS);
        CHECK(e.region == 5);
        fm_model_free(m);
    }
}

/* ------------------------------------------------------------------------------------
 * The caller's arrays, the triangulation
 * ---------------------------------------------------------------------------------- */

static void test_caller_arrays_unchanged(void)
{
    /* the L prism again, from caller arrays that are compared with copies afterwards */
    double xyz[] = {0, 0, 0, 2, 0, 0, 2, 1, 0, 1, 1, 0, 1, 2, 0, 0, 2, 0,
                    0, 0, 1, 2, 0, 1, 2, 1, 1, 1, 1, 1, 1, 2, 1, 0, 2, 1};
    int64_t faces[8][6] = {{6, 7, 8, 9, 10, 11}, {5, 4, 3, 2, 1, 0}};
    for (int i = 0; i < 6; i++) {
        faces[2 + i][0] = i;
        faces[2 + i][1] = (i + 1) % 6;
        faces[2 + i][2] = 6 + (i + 1) % 6;
        faces[2 + i][3] = 6 + i;
    }
    double xyz_copy[sizeof xyz / sizeof xyz[0]];
    int64_t faces_copy[8][6];
    memcpy(xyz_copy, xyz, sizeof xyz);
    memcpy(faces_copy, faces, sizeof faces);
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    CHECK(fm_model_add_vertices(m, xyz, 12) == FM_OK);
    for (int f = 0; f < 8; f++)
        CHECK(fm_model_add_face(m, faces[f], f < 2 ? 6 : 4, f, -1, 0) == FM_OK);
    fm_error e;
    CHECK(validate(m, &e) == FM_OK);
    fm_predicates p;
    fm_predicates_init(&p);
    fm_model_triangles t;
    CHECK(fm_model_triangulate(m, &p, &t, &e) == FM_OK);
    fm_model_edges ed;
    CHECK(fm_model_edges_build(m, &ed, &e) == FM_OK);
    CHECK(memcmp(xyz, xyz_copy, sizeof xyz) == 0);
    CHECK(memcmp(faces, faces_copy, sizeof faces) == 0);
    /* the model's own copy is also what was passed, not an alias */
    xyz[0] = 42;
    CHECK(fm_model_vertex(m, 0)[0] == 0);
    CHECK(validate(m, &e) == FM_OK);
    /* edges: a prism over a hexagon has 18 edges, each used by exactly 2 faces */
    CHECK(ed.count == 18);
    for (int64_t i = 0; i < ed.count; i++) {
        CHECK(ed.use_offsets[i + 1] - ed.use_offsets[i] == 2);
        CHECK(ed.vertices[2 * i] < ed.vertices[2 * i + 1]);
        CHECK(fm_model_edge_find(&ed, ed.vertices[2 * i + 1], ed.vertices[2 * i]) == i);
        /* the two uses run in opposite directions (a closed, coherent surface) */
        CHECK(ed.use_direction[ed.use_offsets[i]] == -ed.use_direction[ed.use_offsets[i] + 1]);
    }
    CHECK(fm_model_edge_find(&ed, 0, 7) == -1);
    fm_model_edges_free(&ed);
    fm_model_triangles_free(&t);
    fm_predicates_clear(&p);
    fm_model_free(m);
}

/* Area vector of a polygon, computed by the shoelace formula (exact for these small
 * dyadic coordinates). */
static void polygon_area_vector(const fm_model *m, int64_t f, double out[3])
{
    out[0] = out[1] = out[2] = 0;
    const int64_t n = fm_model_face_size(m, f), *v = fm_model_face_vertices(m, f);
    for (int64_t i = 0; i < n; i++) {
        const double *a = fm_model_vertex(m, v[i]), *b = fm_model_vertex(m, v[(i + 1) % n]);
        out[0] += 0.5 * (a[1] * b[2] - a[2] * b[1]);
        out[1] += 0.5 * (a[2] * b[0] - a[0] * b[2]);
        out[2] += 0.5 * (a[0] * b[1] - a[1] * b[0]);
    }
}

static void test_triangulation(void)
{
    /* non-convex and collinear-vertex polygons in tilted planes */
    const double poly2d[][2] = {{0, 0}, {4, 0}, {4, 3}, {3, 1}, {2, 3}, {1, 1}, {0, 3}};
    const double tri_side[][2] = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 1}};
    const double comb[][2] = {{0, 0}, {5, 0}, {5, 4}, {4, 4}, {4, 1}, {3, 1}, {3, 4},
                              {2, 4}, {2, 1}, {1, 1}, {1, 4}, {0, 4}};
    const struct {
        const double (*pts)[2];
        int n;
    } polys[] = {{poly2d, 7}, {tri_side, 6}, {comb, 12}};
    const double frames[3][2][3] = {{{1, 0, 0}, {0, 1, 0}},
                                    {{0, 0, 1}, {1, 0, 0}},
                                    {{1, 1, 0}, {0, 0.5, 2}}};
    for (size_t pi = 0; pi < 3; pi++)
        for (int fr = 0; fr < 3; fr++)
            for (int reverse = 0; reverse < 2; reverse++) {
                const int n = polys[pi].n;
                double xyz[3 * 12];
                int64_t idx[12];
                for (int i = 0; i < n; i++) {
                    const double *q = polys[pi].pts[reverse ? n - 1 - i : i];
                    for (int k = 0; k < 3; k++)
                        xyz[3 * i + k] = 0.25 + q[0] * frames[fr][0][k] + q[1] * frames[fr][1][k];
                    idx[i] = i;
                }
                fm_model *m = NULL;
                CHECK(fm_model_create(&m) == FM_OK);
                CHECK(fm_model_add_vertices(m, xyz, n) == FM_OK);
                CHECK(fm_model_add_face(m, idx, n, 0, 0, 0) == FM_OK);
                fm_error e;
                fm_predicates p;
                fm_predicates_init(&p);
                fm_model_triangles t;
                CHECK(fm_model_triangulate(m, &p, &t, &e) == FM_OK);
                CHECK(t.count == n - 2);
                double want[3], got[3] = {0, 0, 0};
                polygon_area_vector(m, 0, want);
                for (int64_t i = 0; i < t.count; i++) {
                    CHECK(t.face[i] == 0);
                    double a[3];
                    const double *p0 = fm_model_vertex(m, t.vertices[3 * i]);
                    const double *p1 = fm_model_vertex(m, t.vertices[3 * i + 1]);
                    const double *p2 = fm_model_vertex(m, t.vertices[3 * i + 2]);
                    double u[3], w[3];
                    for (int k = 0; k < 3; k++) {
                        u[k] = p1[k] - p0[k];
                        w[k] = p2[k] - p0[k];
                    }
                    a[0] = 0.5 * (u[1] * w[2] - u[2] * w[1]);
                    a[1] = 0.5 * (u[2] * w[0] - u[0] * w[2]);
                    a[2] = 0.5 * (u[0] * w[1] - u[1] * w[0]);
                    /* same orientation as the polygon, non-degenerate */
                    CHECK(a[0] * want[0] + a[1] * want[1] + a[2] * want[2] > 0);
                    for (int k = 0; k < 3; k++)
                        got[k] += a[k];
                }
                for (int k = 0; k < 3; k++)
                    CHECK(fabs(got[k] - want[k]) <= 1e-12 * (1 + fabs(want[k])));
                fm_model_triangles_free(&t);
                fm_predicates_clear(&p);
                fm_model_free(m);
            }
}

/* ------------------------------------------------------------------------------------
 * The octree against a linear scan
 * ---------------------------------------------------------------------------------- */

typedef struct hits {
    int *count;
} hits;

static int count_hit(void *user, int64_t item)
{
    ((hits *)user)->count[item]++;
    return 0;
}

static int stop_at_first(void *user, int64_t item)
{
    *(int64_t *)user = item;
    return 7;
}

static void test_octree(void)
{
    enum { N = 3000, Q = 400 };
    double *boxes = malloc(sizeof(double) * 6 * N);
    int *count = malloc(sizeof(int) * N);
    uint64_t seed = 99;
    for (int i = 0; i < N; i++) {
        double *b = boxes + 6 * i;
        /* mostly small boxes, some flat, some huge, some repeated */
        const int kind = (int)(ref_rand_u64(&seed) % 10);
        for (int a = 0; a < 3; a++) {
            const double c = ref_rand_unit(&seed) * 10 - 5;
            const double w = kind == 0 ? 6 * ref_rand_unit(&seed)
                                       : (kind == 1 && a == 2 ? 0 : 0.2 * ref_rand_unit(&seed));
            b[a] = c;
            b[3 + a] = c + w;
        }
        if (kind == 2 && i > 0)
            memcpy(b, boxes + 6 * (i - 1), 6 * sizeof(double));
    }
    const int leaf_sizes[3] = {1, FM_OCTREE_LEAF_SIZE, 64}, depths[3] = {0, 5, FM_OCTREE_MAX_DEPTH};
    for (int v = 0; v < 3; v++) {
        fm_octree *t = NULL;
        CHECK(fm_octree_build(boxes, N, leaf_sizes[v], depths[v], &t) == FM_OK);
        CHECK(fm_octree_num_items(t) == N);
        for (int q = 0; q < Q; q++) {
            double lo[3], hi[3];
            for (int a = 0; a < 3; a++) {
                lo[a] = ref_rand_unit(&seed) * 12 - 6;
                hi[a] = lo[a] + (q % 4 == 0 ? 0 : 2 * ref_rand_unit(&seed));
            }
            if (q % 5 == 0) /* a query equal to an item's box: touching counts */
                for (int a = 0; a < 3; a++) {
                    lo[a] = boxes[6 * q + a];
                    hi[a] = boxes[6 * q + 3 + a];
                }
            memset(count, 0, sizeof(int) * N);
            hits h = {count};
            CHECK(fm_octree_query(t, lo, hi, count_hit, &h) == 0);
            for (int i = 0; i < N; i++) {
                const double *b = boxes + 6 * i;
                const int want = b[0] <= hi[0] && b[3] >= lo[0] && b[1] <= hi[1] &&
                                 b[4] >= lo[1] && b[2] <= hi[2] && b[5] >= lo[2];
                CHECK(count[i] == want);
            }
        }
        int64_t first = -1;
        const double all_lo[3] = {-100, -100, -100}, all_hi[3] = {100, 100, 100};
        CHECK(fm_octree_query(t, all_lo, all_hi, stop_at_first, &first) == 7);
        CHECK(first >= 0 && first < N);
        double blo[3], bhi[3];
        fm_octree_bounds(t, blo, bhi);
        for (int i = 0; i < N; i++)
            for (int a = 0; a < 3; a++)
                CHECK(blo[a] <= boxes[6 * i + a] && boxes[6 * i + 3 + a] <= bhi[a]);
        CHECK(fm_octree_item_box(t, 17)[4] == boxes[6 * 17 + 4]);
        fm_octree_free(t);
    }
    fm_octree *t = NULL;
    CHECK(fm_octree_build(boxes, N, 0, 5, &t) == FM_ERR_ARGUMENT && !t);
    CHECK(fm_octree_build(boxes, N, 8, FM_OCTREE_MAX_DEPTH + 1, &t) == FM_ERR_ARGUMENT);
    CHECK(fm_octree_build(NULL, 0, 8, 5, &t) == FM_OK && fm_octree_num_items(t) == 0);
    fm_octree_free(t);
    free(boxes);
    free(count);
}

/* ------------------------------------------------------------------------------------
 * Brute-force triangle pair test (exact integers; no predicate of the core)
 * ---------------------------------------------------------------------------------- */

typedef long long ll;

typedef struct qpoint { /* (x, y, z) / d with d > 0 */
    ll x[3], d;
} qpoint;

static void isub(const ll *a, const ll *b, ll *o)
{
    for (int k = 0; k < 3; k++)
        o[k] = a[k] - b[k];
}
static void icross(const ll *a, const ll *b, ll *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}
static ll idot(const ll *a, const ll *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Whether the rational point X (coplanar with triangle t) is in the closed triangle. */
static int q_in_triangle(ll t[3][3], const qpoint *X)
{
    ll u[3], w[3], n[3];
    isub(t[1], t[0], u);
    isub(t[2], t[0], w);
    icross(u, w, n);
    for (int i = 0; i < 3; i++) {
        ll e[3], r[3], c[3], s[3];
        isub(t[(i + 1) % 3], t[i], e);
        for (int k = 0; k < 3; k++)
            r[k] = X->x[k] - t[i][k] * X->d;
        icross(e, r, c);
        (void)s;
        if (idot(c, n) < 0)
            return 0;
    }
    return 1;
}

static ll plane_side(ll t[3][3], const ll *p)
{
    ll u[3], w[3], n[3], r[3];
    isub(t[1], t[0], u);
    isub(t[2], t[0], w);
    icross(u, w, n);
    isub(p, t[0], r);
    return idot(n, r);
}

static qpoint q_of(const ll *p)
{
    qpoint q = {{p[0], p[1], p[2]}, 1};
    return q;
}

/* Collects the candidate points of s ∩ t (see the header comment). */
static int candidates(ll a[3][3], ll b[3][3], qpoint *out)
{
    int n = 0;
    const int coplanar = plane_side(a, b[0]) == 0 && plane_side(a, b[1]) == 0 &&
                         plane_side(a, b[2]) == 0;
    for (int side = 0; side < 2; side++) {
        ll(*s)[3] = side ? b : a;
        ll(*t)[3] = side ? a : b;
        for (int i = 0; i < 3; i++) {
            const ll *p = s[i], *q = s[(i + 1) % 3];
            if (!coplanar) {
                const ll dp = plane_side(t, p), dq = plane_side(t, q);
                if (dp == 0) {
                    qpoint X = q_of(p);
                    if (q_in_triangle(t, &X))
                        out[n++] = X;
                }
                if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0)) {
                    qpoint X;
                    X.d = dp - dq;
                    for (int k = 0; k < 3; k++)
                        X.x[k] = -dq * p[k] + dp * q[k];
                    if (X.d < 0) {
                        X.d = -X.d;
                        for (int k = 0; k < 3; k++)
                            X.x[k] = -X.x[k];
                    }
                    if (q_in_triangle(t, &X))
                        out[n++] = X;
                }
            } else {
                qpoint X = q_of(p);
                if (q_in_triangle(t, &X))
                    out[n++] = X;
                if (side)
                    continue;
                /* edge-edge crossings, once */
                ll nrm[3], u[3], w[3];
                isub(t[1], t[0], u);
                isub(t[2], t[0], w);
                icross(u, w, nrm);
                for (int j = 0; j < 3; j++) {
                    const ll *r = t[j], *sv = t[(j + 1) % 3];
                    ll d1[3], d2[3], rp[3], c[3];
                    isub(q, p, d1);
                    isub(sv, r, d2);
                    isub(r, p, rp);
                    icross(d1, d2, c);
                    const ll den = idot(c, nrm);
                    if (den == 0)
                        continue;
                    icross(rp, d2, c);
                    ll tn = idot(c, nrm);
                    icross(rp, d1, c);
                    ll un = idot(c, nrm);
                    ll dd = den;
                    if (dd < 0) {
                        dd = -dd;
                        tn = -tn;
                        un = -un;
                    }
                    if (tn < 0 || tn > dd || un < 0 || un > dd)
                        continue;
                    qpoint Y;
                    Y.d = dd;
                    for (int k = 0; k < 3; k++)
                        Y.x[k] = p[k] * dd + tn * d1[k];
                    out[n++] = Y;
                }
            }
        }
    }
    return n;
}

static int brute_intersect_ll(ll a[3][3], const int64_t ia[3], ll b[3][3],
                              const int64_t ib[3])
{
    int shared[3], k = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (ia[i] == ib[j])
                shared[k++] = i;
    if (k == 3)
        return 1;
    qpoint c[64];
    const int n = candidates(a, b, c);
    for (int i = 0; i < n; i++) {
        const qpoint *X = &c[i];
        if (k == 0)
            return 1;
        if (k == 1) {
            const ll *v = a[shared[0]];
            if (X->x[0] != v[0] * X->d || X->x[1] != v[1] * X->d || X->x[2] != v[2] * X->d)
                return 1;
            continue;
        }
        const ll *u = a[shared[0]], *w = a[shared[1]];
        ll e[3], r[3], cr[3];
        isub(w, u, e);
        for (int q = 0; q < 3; q++)
            r[q] = X->x[q] - u[q] * X->d;
        icross(e, r, cr);
        if (cr[0] || cr[1] || cr[2])
            return 1;
        const ll t = idot(r, e);
        if (t < 0 || t > X->d * idot(e, e))
            return 1;
    }
    return 0;
}

static int brute_intersect(const double *const a[3], const int64_t ia[3],
                           const double *const b[3], const int64_t ib[3])
{
    /* Scale the model's coordinates (multiples of 1/4 within a few units) to integers. */
    ll A[3][3], B[3][3];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) {
            A[i][k] = (ll)llround(a[i][k] * 8);
            B[i][k] = (ll)llround(b[i][k] * 8);
            CHECK((double)A[i][k] == a[i][k] * 8 && (double)B[i][k] == b[i][k] * 8);
        }
    return brute_intersect_ll(A, ia, B, ib);
}

static int degenerate_ll(ll t[3][3])
{
    ll u[3], w[3], n[3];
    isub(t[1], t[0], u);
    isub(t[2], t[0], w);
    icross(u, w, n);
    return n[0] == 0 && n[1] == 0 && n[2] == 0;
}

static long compare_pair(fm_predicates *p, const ll (*pts)[3], const int64_t ia[3],
                         const int64_t ib[3], long *positives)
{
    ll A[3][3], B[3][3];
    double da[3][3], db[3][3];
    const double *pa[3], *pb[3];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) {
            A[i][k] = pts[ia[i]][k];
            B[i][k] = pts[ib[i]][k];
            da[i][k] = (double)A[i][k];
            db[i][k] = (double)B[i][k];
        }
    if (degenerate_ll(A) || degenerate_ll(B))
        return 0;
    for (int i = 0; i < 3; i++) {
        pa[i] = da[i];
        pb[i] = db[i];
    }
    const int want = brute_intersect_ll(A, ia, B, ib);
    const int got = fm_triangles_intersect(p, pa, ia, pb, ib, 0);
    const int got_swapped = fm_triangles_intersect(p, pb, ib, pa, ia, 0);
    /* the path for pairs known to be coplanar, when they are (decided here by integers) */
    const int coplanar = plane_side(A, B[0]) == 0 && plane_side(A, B[1]) == 0 &&
                         plane_side(A, B[2]) == 0;
    const int got_coplanar = coplanar ? fm_triangles_intersect(p, pa, ia, pb, ib, 1) : want;
    *positives += want;
    if (want != got || want != got_swapped || want != got_coplanar) {
        if (ref_failures < 10)
            fprintf(stderr,
                    "triangle pair (%lld %lld %lld | %lld %lld %lld): brute %d, core %d/%d/%d\n",
                    (long long)ia[0], (long long)ia[1], (long long)ia[2], (long long)ib[0],
                    (long long)ib[1], (long long)ib[2], want, got, got_swapped, got_coplanar);
        CHECK(want == got && want == got_swapped && want == got_coplanar);
    }
    return 1;
}

static void exhaustive(fm_predicates *p, const ll (*pts)[3], int npts, const char *name)
{
    long pairs = 0, positives = 0;
    for (int a0 = 0; a0 < npts; a0++)
        for (int a1 = a0 + 1; a1 < npts; a1++)
            for (int a2 = a1 + 1; a2 < npts; a2++)
                for (int b0 = 0; b0 < npts; b0++)
                    for (int b1 = b0 + 1; b1 < npts; b1++)
                        for (int b2 = b1 + 1; b2 < npts; b2++) {
                            const int64_t ia[3] = {a0, a1, a2}, ib[3] = {b0, b2, b1};
                            pairs += compare_pair(p, pts, ia, ib, &positives);
                        }
    printf("  %s: %ld triangle pairs compared, %ld intersecting\n", name, pairs, positives);
    CHECK(positives > 0 && positives < pairs);
}

static void test_triangle_pairs(void)
{
    fm_predicates p;
    fm_predicates_init(&p);
    /* the 3 x 2 x 2 grid of points: every pair of its triangles */
    ll grid3[12][3];
    for (int i = 0; i < 12; i++) {
        grid3[i][0] = i % 3;
        grid3[i][1] = (i / 3) % 2;
        grid3[i][2] = i / 6;
    }
    exhaustive(&p, (const ll(*)[3])grid3, 12, "3x2x2 grid");
    /* a 3 x 3 planar grid in a tilted plane z = x + 2y: every coplanar pair */
    ll plane[9][3];
    for (int i = 0; i < 9; i++) {
        plane[i][0] = i % 3;
        plane[i][1] = i / 3;
        plane[i][2] = plane[i][0] + 2 * plane[i][1];
    }
    exhaustive(&p, (const ll(*)[3])plane, 9, "3x3 tilted planar grid");
    /* random small-integer triangles drawing from a pool of 7 points, so that shared
     * vertices (and, in the flat rounds, coplanar pairs) are frequent */
    uint64_t seed = 12345;
    long pairs = 0, positives = 0;
    for (int round = 0; round < 40000; round++) {
        ll pool[7][3];
        const int flat = round % 3 == 0;
        for (int i = 0; i < 7; i++) {
        again:
            for (int k = 0; k < 3; k++)
                pool[i][k] = (ll)(ref_rand_u64(&seed) % 5) - 2;
            if (flat)
                pool[i][2] = pool[i][0] - pool[i][1];
            for (int j = 0; j < i; j++)
                if (pool[j][0] == pool[i][0] && pool[j][1] == pool[i][1] &&
                    pool[j][2] == pool[i][2])
                    goto again;
        }
        for (int rep = 0; rep < 4; rep++) {
            int64_t ia[3], ib[3];
            for (int s = 0; s < 2; s++) {
                int64_t *t = s ? ib : ia;
                do {
                    for (int k = 0; k < 3; k++)
                        t[k] = (int64_t)(ref_rand_u64(&seed) % 7);
                } while (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]);
            }
            pairs += compare_pair(&p, (const ll(*)[3])pool, ia, ib, &positives);
        }
    }
    printf("  random: %ld triangle pairs compared, %ld intersecting\n", pairs, positives);
    CHECK(positives > 0 && positives < pairs);
    fm_predicates_clear(&p);
}

/* ------------------------------------------------------------------------------------
 * A large model
 * ---------------------------------------------------------------------------------- */

static void test_large_model(void)
{
    /* a box of 92 x 92 x 92 unit quads per side... only the surface: 6 * 2 * 92^2 =
     * 101568 triangles; build it as one region of a grid with all inner cells in it,
     * but without creating the interior vertices' faces (cells all region 0) */
    enum { N = 92 };
    int *cells = malloc(sizeof(int) * N * N * N);
    for (int i = 0; i < N * N * N; i++)
        cells[i] = 0;
    grid_model g = {N, N, N, 1, 1.0 / 64, cells};
    fm_model *m = build_grid(&g, 0.1, -0.3, 0.7);
    fm_error e;
    const double t0 = fm_seconds();
    const clock_t c0 = clock();
    const fm_status st = validate(m, &e);
    const clock_t c1 = clock();
    const double t1 = fm_seconds();
    printf("  large box: %lld triangles, %lld vertices, validated in %.3f s (%.3f s CPU)\n",
           (long long)fm_model_num_faces(m), (long long)fm_model_num_vertices(m), t1 - t0,
           (double)(c1 - c0) / CLOCKS_PER_SEC);
    CHECK(st == FM_OK);
    CHECK(fm_model_num_faces(m) == 6LL * 2 * N * N);
    fm_model_free(m);
    free(cells);
}

int main(void)
{
    make_cube_arrays();
    printf("valid models\n");
    test_valid_models();
    printf("arguments and empty model\n");
    test_arguments();
    printf("errors\n");
    test_nonfinite();
    test_index_range();
    test_repeated_vertex();
    test_zero_area();
    test_nonplanar();
    test_region_labels();
    test_duplicate_face();
    test_coincident();
    test_intersections();
    test_open_regions();
    test_contradicting_labels();
    printf("caller arrays, triangulation\n");
    test_caller_arrays_unchanged();
    test_triangulation();
    printf("octree against a linear scan\n");
    test_octree();
    printf("triangle pairs against brute force\n");
    test_triangle_pairs();
    printf("large model\n");
    test_large_model();
    return ref_report("test_model_validation");
}
