/*
 * test_bad_input_catalogue.c -- a catalogue of malformed models fed through the public
 * C API (fragmesh.h only), each with the answer the core must give.
 *
 * Every case is a row of the table at the end: a builder that fills plain caller-owned
 * arrays, the expected fm_status, the entity fields of fm_error that must be named (-1
 * where any value is accepted), and a substring the message must contain. For every case
 * the runner also asserts that
 *   - fm_mesh_build answers with the same status, entities and message as
 *     fm_model_validate (validation is the first thing it runs),
 *   - the output handle is NULL on failure (it is preset to a non-NULL value),
 *   - the caller's arrays are byte-for-byte unchanged (memcmp against a copy),
 *   - error->status agrees with the returned status.
 * An unlabelled face outside every closed surface is the one refusal that only
 * fm_mesh_build gives (its flood fill finds the exterior on both sides of the face);
 * validation accepts such a model. Models that are valid but unusual (a vertex pinching
 * a region, coordinates of 1e300 and 1e-300 magnitude) must mesh, and their meshes are
 * checked independently: exact orientation of every tet (reference.h), region volumes
 * recomputed from the tets after dividing out the scale, and the number of
 * face-connected components of the region.
 * One line per case is printed (name, status, message), so the run documents the
 * catalogue.
 *
 * Cases that failed when the catalogue was written, fixed in the core since: an unused
 * copy of a used vertex (now refused by validation as coincident, like any other pair),
 * cubes of size 1e-300 and 1e300 (the region volumes are now computed on coordinates
 * scaled by a power of two).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "reference.h"

/* ------------------------------------------------------------------------------------
 * The caller's arrays of one case
 * ---------------------------------------------------------------------------------- */

#define MAXV 64
#define MAXF 32
#define MAXFV 192

typedef struct input {
    int64_t nv, nf, nfv;
    double xyz[3 * MAXV];
    int64_t off[MAXF + 1];
    int64_t fv[MAXFV];
    int count[MAXF]; /* the count handed to fm_model_add_face (normally the face size) */
    int32_t frag[MAXF], rp[MAXF], rn[MAXF];
} input;

static int64_t add_v(input *in, double x, double y, double z)
{
    double *p = in->xyz + 3 * in->nv;
    p[0] = x;
    p[1] = y;
    p[2] = z;
    return in->nv++;
}

static int64_t add_f(input *in, int n, const int64_t *v, int32_t frag, int32_t rp, int32_t rn)
{
    const int64_t f = in->nf++;
    in->off[f] = in->nfv;
    memcpy(in->fv + in->nfv, v, (size_t)n * sizeof(int64_t));
    in->nfv += n;
    in->off[f + 1] = in->nfv;
    in->count[f] = n;
    in->frag[f] = frag;
    in->rp[f] = rp;
    in->rn[f] = rn;
    return f;
}

static int64_t tri(input *in, int64_t a, int64_t b, int64_t c, int32_t frag, int32_t rp,
                   int32_t rn)
{
    const int64_t v[3] = {a, b, c};
    return add_f(in, 3, v, frag, rp, rn);
}

/* The corners of the cube [o, o+s]^3: vertex base + i + 2j + 4k at o + s(i, j, k). */
static int64_t cube_vertices(input *in, double ox, double oy, double oz, double s)
{
    const int64_t base = in->nv;
    for (int k = 0; k < 2; k++)
        for (int j = 0; j < 2; j++)
            for (int i = 0; i < 2; i++)
                add_v(in, ox + s * i, oy + s * j, oz + s * k);
    return base;
}

/* The six quads of the cube at base, normals outward (z-, z+, y-, y+, x-, x+), all in
 * one fragment with `outside` on the positive side and `inside` on the negative side;
 * face `skip` (0..5) is left out, -1 keeps all six. Returns the first face. */
static const int64_t cube_quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                         {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};

static int64_t cube_faces_map(input *in, const int64_t map[8], int32_t frag, int32_t outside,
                              int32_t inside, int skip)
{
    const int64_t first = in->nf;
    for (int q = 0; q < 6; q++) {
        if (q == skip)
            continue;
        int64_t v[4];
        for (int i = 0; i < 4; i++)
            v[i] = map[cube_quads[q][i]];
        add_f(in, 4, v, frag, outside, inside);
    }
    return first;
}

static int64_t cube_faces(input *in, int64_t base, int32_t frag, int32_t outside,
                          int32_t inside, int skip)
{
    int64_t map[8];
    for (int i = 0; i < 8; i++)
        map[i] = base + i;
    return cube_faces_map(in, map, frag, outside, inside, skip);
}

/* The corners of a second cube at o, size s, where reuse[i] >= 0 names an existing
 * vertex (at the same place) to use for corner i instead of a new one. */
static void cube_vertices_reusing(input *in, double ox, double oy, double oz, double s,
                                  const int64_t reuse[8], int64_t map[8])
{
    for (int c = 0; c < 8; c++)
        map[c] = reuse[c] >= 0 ? reuse[c]
                               : add_v(in, ox + s * (c & 1), oy + s * ((c >> 1) & 1),
                                       oz + s * ((c >> 2) & 1));
}

static void unit_cube(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, 1), 0, FM_EXTERIOR, 0, -1);
}

/* Reverses face f's vertex order in place (its normal flips). */
static void reverse_face(input *in, int64_t f)
{
    int64_t *v = in->fv + in->off[f];
    const int64_t n = in->off[f + 1] - in->off[f];
    for (int64_t i = 0; i < n / 2; i++) {
        int64_t t = v[i];
        v[i] = v[n - 1 - i];
        v[n - 1 - i] = t;
    }
}

/* ------------------------------------------------------------------------------------
 * Builders: one malformed (or unusual) model each
 * ---------------------------------------------------------------------------------- */

static void b_empty(input *in)
{
    (void)in;
}

static void b_vertices_only(input *in)
{
    cube_vertices(in, 0, 0, 0, 1);
}

static void b_index_too_large(input *in)
{
    unit_cube(in);
    in->fv[in->off[5] + 2] = 8; /* face 5 (x+) names vertex 8 of 8 */
}

static void b_index_negative(input *in)
{
    unit_cube(in);
    in->fv[in->off[2] + 1] = -1;
}

static void b_repeated_quad(input *in)
{
    unit_cube(in);
    in->fv[in->off[3] + 3] = in->fv[in->off[3] + 1]; /* face 3: 2, 6, 7, 6 */
}

static void b_repeated_triangle(input *in)
{
    cube_vertices(in, 0, 0, 0, 1);
    tri(in, 0, 1, 0, 0, FM_EXTERIOR, 0);
}

static void b_zero_area_triangle(input *in)
{
    unit_cube(in);
    const int64_t a = add_v(in, 2, 0, 0), b = add_v(in, 3, 1, 0), c = add_v(in, 5, 3, 0);
    tri(in, a, b, c, 1, 0, 0);
}

static void b_zero_area_quad(input *in)
{
    const int64_t a = add_v(in, 0, 0, 0), b = add_v(in, 1, 1, 1), c = add_v(in, 2, 2, 2),
                  d = add_v(in, 3, 3, 3);
    const int64_t v[4] = {a, b, c, d};
    add_f(in, 4, v, 0, FM_EXTERIOR, 0);
}

static void b_nonplanar(input *in)
{
    unit_cube(in);
    in->xyz[3 * 6 + 2] = 1.25; /* lifts corner (0,1,1): faces 1, 3, 4 bend */
}

static void b_nonplanar_one_ulp(input *in)
{
    unit_cube(in);
    in->xyz[3 * 6 + 2] = nextafter(1.0, 2.0);
}

static void b_duplicate_same_order(input *in)
{
    unit_cube(in);
    add_f(in, 4, in->fv + in->off[0], 1, FM_EXTERIOR, 0);
}

static void b_duplicate_reversed(input *in)
{
    unit_cube(in);
    const int64_t f = add_f(in, 4, in->fv + in->off[2], 1, 0, FM_EXTERIOR);
    reverse_face(in, f);
}

static void b_coincident(input *in)
{
    unit_cube(in);
    const int64_t c = add_v(in, 1, 0, 0); /* a copy of vertex 1 */
    in->fv[in->off[5]] = c;               /* face 5 starts at vertex 1 */
}

static void b_two_cubes_unmerged(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, 1), 0, FM_EXTERIOR, 0, 5);
    cube_faces(in, cube_vertices(in, 1, 0, 0, 1), 1, FM_EXTERIOR, 1, 4);
    /* the shared wall x = 1, on cube 0's vertices */
    const int64_t v[4] = {1, 3, 7, 5};
    add_f(in, 4, v, 2, 1, 0);
}

static void b_face_pierces_cube(input *in)
{
    unit_cube(in);
    const int64_t a = add_v(in, 0.5, 0.2, 0.5), b = add_v(in, 0.5, 0.8, 0.5),
                  c = add_v(in, 0.5, 0.5, 1.5);
    tri(in, a, b, c, 1, 0, 0);
}

static void b_two_triangles_cross(input *in)
{
    const int64_t a = add_v(in, 0, 0, 0), b = add_v(in, 2, 0, 0), c = add_v(in, 0, 2, 0);
    const int64_t d = add_v(in, 0.5, 0.5, -1), e = add_v(in, 0.5, 0.5, 1),
                  f = add_v(in, 3, 3, 0.25);
    tri(in, a, b, c, 0, FM_UNLABELLED, FM_UNLABELLED);
    tri(in, d, e, f, 1, FM_UNLABELLED, FM_UNLABELLED);
}

static void b_t_junction(input *in)
{
    /* vertex m = (1,1,0) lies inside the edge b-c of face 0, which faces 1, 2 split */
    const int64_t a = add_v(in, 0, 0, 0), b = add_v(in, 2, 0, 0), c = add_v(in, 0, 2, 0);
    const int64_t d = add_v(in, 2, 2, 0), m = add_v(in, 1, 1, 0);
    tri(in, a, b, c, 0, FM_UNLABELLED, FM_UNLABELLED);
    tri(in, b, d, m, 0, FM_UNLABELLED, FM_UNLABELLED);
    tri(in, m, d, c, 0, FM_UNLABELLED, FM_UNLABELLED);
}

static void b_t_junction_box(input *in)
{
    /* A closed box whose top is split in two quads, but the side below the split keeps
     * its single edge: the split vertex sits inside that edge. */
    unit_cube(in);
    const int64_t p = add_v(in, 0.5, 0, 1), q = add_v(in, 0.5, 1, 1);
    /* replace the top (face 1: 4 5 7 6) by 4 p q 6 and p 5 7 q */
    int64_t *top = in->fv + in->off[1];
    top[0] = 4;
    top[1] = p;
    top[2] = q;
    top[3] = 6;
    const int64_t v[4] = {p, 5, 7, q};
    add_f(in, 4, v, 0, FM_EXTERIOR, 0);
}

static void b_coplanar_overlap(input *in)
{
    const int64_t a = add_v(in, 0, 0, 0), b = add_v(in, 2, 0, 0), c = add_v(in, 0, 2, 0);
    const int64_t d = add_v(in, 1, 0.25, 0), e = add_v(in, 3, 0.25, 0), f = add_v(in, 1, 2.25, 0);
    tri(in, a, b, c, 0, FM_UNLABELLED, FM_UNLABELLED);
    tri(in, d, e, f, 1, FM_UNLABELLED, FM_UNLABELLED);
}

static void b_patch_on_cube_face(input *in)
{
    unit_cube(in);
    const int64_t a = add_v(in, 0.25, 0.25, 0), b = add_v(in, 0.25, 0.75, 0),
                  c = add_v(in, 0.75, 0.75, 0), d = add_v(in, 0.75, 0.25, 0);
    const int64_t v[4] = {a, b, c, d};
    add_f(in, 4, v, 1, FM_EXTERIOR, 0);
}

static void b_open_region(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, 1), 0, FM_EXTERIOR, 0, 3);
}

static void b_region_one_side(input *in)
{
    unit_cube(in);
    in->rn[4] = 1; /* region 1 appears on face 4 only; region 0 loses that side */
    in->frag[4] = 1;
}

static void b_inverted(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, 1), 0, 0, FM_EXTERIOR, -1);
}

static void b_one_face_reversed(input *in)
{
    unit_cube(in);
    reverse_face(in, 1);
}

static void b_one_face_reversed_own_fragment(input *in)
{
    unit_cube(in);
    reverse_face(in, 1);
    in->frag[1] = 1;
}

static void b_nan(input *in)
{
    unit_cube(in);
    in->xyz[3 * 3 + 0] = NAN;
}

static void b_inf(input *in)
{
    unit_cube(in);
    in->xyz[3 * 5 + 2] = INFINITY;
}

static void b_minus_inf_unused(input *in)
{
    unit_cube(in);
    add_v(in, 0.5, -INFINITY, 0.5);
}

static void b_exterior_both(input *in)
{
    unit_cube(in);
    const int64_t a = add_v(in, 2, 0, 0), b = add_v(in, 3, 0, 0), c = add_v(in, 2, 1, 0);
    tri(in, a, b, c, 1, FM_EXTERIOR, FM_EXTERIOR);
}

static void b_unlabelled_one_side(input *in)
{
    unit_cube(in);
    in->rp[2] = FM_UNLABELLED;
}

static void b_mixed_last_unlabelled(input *in)
{
    unit_cube(in);
    in->rp[5] = in->rn[5] = FM_UNLABELLED;
    in->frag[5] = 1;
}

static void b_mixed_first_unlabelled(input *in)
{
    unit_cube(in);
    in->rp[0] = in->rn[0] = FM_UNLABELLED;
    in->frag[0] = 1;
}

static void b_region_below_unlabelled(input *in)
{
    unit_cube(in);
    in->rn[3] = -7;
}

static void b_negative_fragment(input *in)
{
    unit_cube(in);
    in->frag[4] = -1;
}

static void b_count_two(input *in)
{
    unit_cube(in);
    in->count[2] = 2;
}

static void b_count_zero(input *in)
{
    unit_cube(in);
    in->count[0] = 0;
}

static void b_count_negative(input *in)
{
    unit_cube(in);
    in->count[5] = -4;
}

static void b_one_labelled_face(input *in)
{
    const int64_t a = add_v(in, 0, 0, 0), b = add_v(in, 1, 0, 0), c = add_v(in, 0, 1, 0);
    tri(in, a, b, c, 0, FM_EXTERIOR, 0);
}

static void b_one_unlabelled_face(input *in)
{
    const int64_t a = add_v(in, 0, 0, 0), b = add_v(in, 1, 0, 0), c = add_v(in, 0, 1, 0);
    tri(in, a, b, c, 0, FM_UNLABELLED, FM_UNLABELLED);
}

static void b_unlabelled_open_box(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, 1), 0, FM_UNLABELLED, FM_UNLABELLED, 1);
}

/* A horizontal square sheet [x0, x0 + 0.5] x [0.25, 0.75] at height z, unlabelled. */
static void unlabelled_sheet(input *in, double x0, double z, int32_t frag)
{
    const int64_t v[4] = {add_v(in, x0, 0.25, z), add_v(in, x0 + 0.5, 0.25, z),
                          add_v(in, x0 + 0.5, 0.75, z), add_v(in, x0, 0.75, z)};
    add_f(in, 4, v, frag, FM_UNLABELLED, FM_UNLABELLED);
}

static void b_unlabelled_sheet_inside(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, 1), 0, FM_UNLABELLED, FM_UNLABELLED, -1);
    unlabelled_sheet(in, 0.25, 0.5, 1);
}

static void b_unlabelled_open_box_sheet(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, 1), 0, FM_UNLABELLED, FM_UNLABELLED, 1);
    unlabelled_sheet(in, 0.25, 0.5, 1);
}

static void b_unlabelled_sheet_outside(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, 1), 0, FM_UNLABELLED, FM_UNLABELLED, -1);
    unlabelled_sheet(in, 1.5, 0.5, 1);
}

static void b_encloses_nothing(input *in)
{
    /* a labelled fault patch with region 0 on both sides and nothing around it */
    const int64_t a = add_v(in, 0, 0, 0), b = add_v(in, 1, 0, 0), c = add_v(in, 1, 1, 0),
                  d = add_v(in, 0, 1, 0);
    tri(in, a, b, c, 0, 0, 0);
    tri(in, a, c, d, 0, 0, 0);
}

static void b_pinched_vertex(input *in)
{
    /* two unit cubes touching at corner (1,1,1) only (one shared vertex), one region */
    unit_cube(in);
    const int64_t reuse[8] = {7, -1, -1, -1, -1, -1, -1, -1};
    int64_t map[8];
    cube_vertices_reusing(in, 1, 1, 1, 1, reuse, map);
    cube_faces_map(in, map, 0, FM_EXTERIOR, 0, -1);
}

static void b_pinched_edge(input *in)
{
    /* two unit cubes sharing the edge x = y = 1 only (vertices 3 and 7), one region */
    unit_cube(in);
    const int64_t reuse[8] = {3, -1, -1, -1, 7, -1, -1, -1};
    int64_t map[8];
    cube_vertices_reusing(in, 1, 1, 0, 1, reuse, map);
    cube_faces_map(in, map, 0, FM_EXTERIOR, 0, -1);
}

static void b_pinched_vertex_unused_copy(input *in)
{
    /* the pinched pair as an exporter might write it: the second cube's corner was merged
     * into vertex 7, but its own copy (vertex 8) stays in the vertex list, unused */
    unit_cube(in);
    const int64_t copy = add_v(in, 1, 1, 1);
    const int64_t reuse[8] = {7, -1, -1, -1, -1, -1, -1, -1};
    int64_t map[8];
    cube_vertices_reusing(in, 1, 1, 1, 1, reuse, map);
    cube_faces_map(in, map, 0, FM_EXTERIOR, 0, -1);
    (void)copy;
}

static void b_unused_vertex(input *in)
{
    unit_cube(in);
    add_v(in, 1.5, 0.5, 0.5); /* used by no face */
}

/* An unused vertex (a well) on a face or an edge would have to split it: refused (found by
 * the C API fuzzer: face recovery read freed memory or looped, edge recovery failed). */
static void b_unused_vertex_on_face(input *in)
{
    unit_cube(in);
    add_v(in, 0.25, 0.5, 0); /* inside the face z = 0 */
}

static void b_unused_vertex_on_edge(input *in)
{
    unit_cube(in);
    add_v(in, 0.75, 0, 0); /* on the edge (0,0,0)-(1,0,0) */
}

/* An unused vertex where the default lattice has a point: the lattice point is dropped. */
static void b_unused_vertex_on_lattice(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, 4), 0, FM_EXTERIOR, 0, -1);
    add_v(in, 2, 2, 2);
}

#define HUGE_SCALE 1e300
#define TINY_SCALE 1e-300

static void b_huge_cube(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, HUGE_SCALE), 0, FM_EXTERIOR, 0, -1);
}

static void b_huge_offset_cube(input *in)
{
    cube_faces(in, cube_vertices(in, -HUGE_SCALE, -HUGE_SCALE, -HUGE_SCALE, HUGE_SCALE), 0,
               FM_EXTERIOR, 0, -1);
}

static void b_tiny_cube(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, TINY_SCALE), 0, FM_EXTERIOR, 0, -1);
}

static void b_huge_inverted(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, HUGE_SCALE), 0, 0, FM_EXTERIOR, -1);
}

static void b_tiny_inverted(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, TINY_SCALE), 0, 0, FM_EXTERIOR, -1);
}

static void b_tiny_open(input *in)
{
    cube_faces(in, cube_vertices(in, 0, 0, 0, TINY_SCALE), 0, FM_EXTERIOR, 0, 2);
}

/* ------------------------------------------------------------------------------------
 * Independent checks of the meshes of the valid-but-unusual models
 * ---------------------------------------------------------------------------------- */

/* 6 x the volume of tet t, coordinates divided by `scale` first (so that neither 1e300^3
 * overflows nor 1e-300^3 underflows). */
static double tet_volume6_scaled(const double *xyz, const int64_t *t, double scale)
{
    double q[4][3];
    for (int v = 0; v < 4; v++)
        for (int k = 0; k < 3; k++)
            q[v][k] = xyz[3 * t[v] + k] / scale;
    double a[3], b[3], c[3];
    for (int k = 0; k < 3; k++) {
        a[k] = q[1][k] - q[0][k];
        b[k] = q[2][k] - q[0][k];
        c[k] = q[3][k] - q[0][k];
    }
    return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
}

static int64_t uf_find(int64_t *parent, int64_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

typedef struct tet_face_key {
    int64_t v[3], tet;
} tet_face_key;

static int cmp_tet_face_key(const void *a, const void *b)
{
    const tet_face_key *x = a, *y = b;
    for (int i = 0; i < 3; i++)
        if (x->v[i] != y->v[i])
            return x->v[i] < y->v[i] ? -1 : 1;
    return (x->tet > y->tet) - (x->tet < y->tet);
}

/* The region-`region` tets grouped into face-connected components: returns the count and
 * the volume (6x, scaled) of each (up to max). */
static int region_components(const fm_mesh *mesh, int32_t region, double scale, double *vol6,
                             int max)
{
    const int64_t nt = fm_mesh_num_tets(mesh);
    const int64_t *tets = fm_mesh_tets(mesh);
    const int32_t *reg = fm_mesh_tet_regions(mesh);
    int64_t *parent = malloc((size_t)(nt + 1) * sizeof *parent);
    tet_face_key *keys = malloc((size_t)(4 * nt + 1) * sizeof *keys);
    if (!parent || !keys) {
        free(parent);
        free(keys);
        return -1;
    }
    int64_t nk = 0;
    for (int64_t t = 0; t < nt; t++) {
        parent[t] = t;
        if (reg[t] != region)
            continue;
        for (int f = 0; f < 4; f++) {
            tet_face_key k = {{0, 0, 0}, t};
            int n = 0;
            for (int i = 0; i < 4; i++)
                if (i != f)
                    k.v[n++] = tets[4 * t + i];
            for (int i = 1; i < 3; i++)
                for (int j = i; j > 0 && k.v[j - 1] > k.v[j]; j--) {
                    int64_t s = k.v[j];
                    k.v[j] = k.v[j - 1];
                    k.v[j - 1] = s;
                }
            keys[nk++] = k;
        }
    }
    qsort(keys, (size_t)nk, sizeof *keys, cmp_tet_face_key);
    for (int64_t i = 1; i < nk; i++)
        if (!memcmp(keys[i].v, keys[i - 1].v, sizeof keys[i].v))
            parent[uf_find(parent, keys[i].tet)] = uf_find(parent, keys[i - 1].tet);
    int ncomp = 0;
    int64_t roots[16];
    for (int64_t t = 0; t < nt; t++) {
        if (reg[t] != region)
            continue;
        const int64_t r = uf_find(parent, t);
        int c = 0;
        while (c < ncomp && roots[c] != r)
            c++;
        if (c == ncomp) {
            if (ncomp == 16)
                break;
            roots[ncomp] = r;
            if (c < max)
                vol6[c] = 0;
            ncomp++;
        }
        if (c < max)
            vol6[c] += tet_volume6_scaled(fm_mesh_points(mesh), tets + 4 * t, scale);
    }
    free(parent);
    free(keys);
    return ncomp;
}

/* Every tet positively oriented (exact), every tet in region 0, the mesh covering the
 * expected number of components each of scaled volume 1 (a unit cube). */
static int check_cubes_mesh(const fm_mesh *mesh, double scale, int expected_components)
{
    const int64_t nt = fm_mesh_num_tets(mesh);
    const int64_t *tets = fm_mesh_tets(mesh);
    const double *xyz = fm_mesh_points(mesh);
    const int32_t *reg = fm_mesh_tet_regions(mesh);
    int ok = nt > 0;
    int64_t negative = 0, other_region = 0;
    for (int64_t t = 0; t < nt; t++) {
        const int64_t *v = tets + 4 * t;
        if (ref_orient3d(xyz + 3 * v[0], xyz + 3 * v[1], xyz + 3 * v[2], xyz + 3 * v[3]) <= 0)
            negative++;
        if (reg[t] != 0)
            other_region++;
    }
    double vol6[16];
    const int nc = region_components(mesh, 0, scale, vol6, 16);
    printf("    mesh: %lld points, %lld tets, %lld not positive, %lld outside region 0, "
           "%d component(s) of region 0, volumes/scale^3:",
           (long long)fm_mesh_num_points(mesh), (long long)nt, (long long)negative,
           (long long)other_region, nc);
    for (int c = 0; c < nc && c < 16; c++)
        printf(" %.17g", vol6[c] / 6.0);
    printf("\n");
    CHECK(nt > 0);
    CHECK(negative == 0);
    CHECK(other_region == 0);
    CHECK(nc == expected_components);
    ok = ok && negative == 0 && other_region == 0 && nc == expected_components;
    for (int c = 0; c < nc && c < 16; c++) {
        CHECK(fabs(vol6[c] / 6.0 - 1.0) < 1e-12);
        ok = ok && fabs(vol6[c] / 6.0 - 1.0) < 1e-12;
    }
    /* every point of the mesh inside the union of the cubes' bounding box */
    for (int64_t p = 0; p < fm_mesh_num_points(mesh); p++)
        for (int k = 0; k < 3; k++) {
            const double x = xyz[3 * p + k] / scale;
            if (!(x >= -1.0 && x <= 2.0)) {
                CHECK(!"a mesh point outside the model's bounding box");
                ok = 0;
                p = fm_mesh_num_points(mesh);
                break;
            }
        }
    return ok;
}

/* Cases whose mesh or error needs more than the table's fields. Return 1 when it holds. */
typedef int (*extra_fn)(const input *in, const fm_error *e, const fm_mesh *mesh);

static int x_unit_scale_one(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)e;
    return check_cubes_mesh(mesh, 1.0, 1);
}

static int x_pinched(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)e;
    return check_cubes_mesh(mesh, 1.0, 2);
}

static int x_huge(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)e;
    return check_cubes_mesh(mesh, HUGE_SCALE, 1);
}

static int x_tiny(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)e;
    return check_cubes_mesh(mesh, TINY_SCALE, 1);
}

/* The unlabelled cube with a sheet inside (face 6): one unit cube of region 0, and every
 * triangle of the sheet region 0 on both sides. */
static int x_sheet_dangling(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)e;
    int ok = check_cubes_mesh(mesh, 1.0, 1);
    int64_t sheet = 0, wrong = 0;
    for (int64_t i = 0; i < fm_mesh_num_triangles(mesh); i++) {
        if (fm_mesh_triangle_faces(mesh)[i] != 6)
            continue;
        sheet++;
        wrong += fm_mesh_triangle_region_positive(mesh)[i] != 0 ||
                 fm_mesh_triangle_region_negative(mesh)[i] != 0;
    }
    CHECK(sheet > 0 && wrong == 0);
    return ok && sheet > 0 && wrong == 0;
}

/* The 4-cube with its centre vertex: a valid mesh of volume 64 in which vertex 8 (the
 * centre, where the lattice had a point) is a tet vertex, and no other point sits there. */
static int x_centre_vertex(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)e;
    if (!check_cubes_mesh(mesh, 4.0, 1))
        return 0;
    const int64_t *t = fm_mesh_tets(mesh);
    int used = 0;
    for (int64_t i = 0; i < 4 * fm_mesh_num_tets(mesh); i++)
        used |= t[i] == 8;
    const double *x = fm_mesh_points(mesh);
    for (int64_t v = 0; v < fm_mesh_num_points(mesh); v++)
        if (v != 8 && x[3 * v] == in->xyz[24] && x[3 * v + 1] == in->xyz[25] &&
            x[3 * v + 2] == in->xyz[26])
            return 0;
    return used;
}

/* The intersecting pair must be exactly {a, b}, in either order. */
static int pair_is(const fm_error *e, int64_t a, int64_t b)
{
    return (e->face == a && e->other_face == b) || (e->face == b && e->other_face == a);
}

static int x_pair_1_6(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)mesh;
    return pair_is(e, 1, 6);
}

static int x_pair_0_1(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)mesh;
    return pair_is(e, 0, 1);
}

static int x_pair_0_6(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)mesh;
    return pair_is(e, 0, 6);
}

/* T-junction: face 0 against one of the two faces that split its edge. */
static int x_t_junction(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)mesh;
    return pair_is(e, 0, 1) || pair_is(e, 0, 2);
}

/* T-junction in the box: the side y- (face 2) or y+ (face 3), whose top edge carries a
 * split vertex, against one of the two top halves (faces 1 and 6). */
static int x_t_junction_box(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)mesh;
    return pair_is(e, 2, 1) || pair_is(e, 2, 6) || pair_is(e, 3, 1) || pair_is(e, 3, 6);
}

/* Region 1 on one side only: the open region named is 0 or 1, and the face is 4 or one
 * of 4's neighbours. */
static int x_region_one_side(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)mesh;
    return (e->region == 0 || e->region == 1) && e->face >= 0 && e->face < 6;
}

/* One face turned over inside its fragment: face 1 is one of the pair. */
static int x_face1_in_pair(const input *in, const fm_error *e, const fm_mesh *mesh)
{
    (void)in;
    (void)mesh;
    return (e->face == 1 || e->other_face == 1) && e->face != e->other_face &&
           e->face >= 0 && e->other_face >= 0 && e->face < 6 && e->other_face < 6;
}

/* ------------------------------------------------------------------------------------
 * Direct calls: NULL arguments and the like
 * ---------------------------------------------------------------------------------- */

static fm_mesh *const PRESET = (fm_mesh *)&ref_failures; /* any non-NULL address */

static fm_model *valid_cube_model(void)
{
    static input in;
    memset(&in, 0, sizeof in);
    unit_cube(&in);
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    CHECK(fm_model_add_vertices(m, in.xyz, in.nv) == FM_OK);
    for (int64_t f = 0; f < in.nf; f++)
        CHECK(fm_model_add_face(m, in.fv + in.off[f], in.count[f], in.frag[f], in.rp[f],
                                in.rn[f]) == FM_OK);
    return m;
}

static fm_status d_build_null_model(fm_error *e)
{
    fm_mesh *out = PRESET;
    fm_status s = fm_mesh_build(NULL, NULL, &out, e);
    CHECK(out == NULL);
    return s;
}

static fm_status d_build_null_out(fm_error *e)
{
    fm_model *m = valid_cube_model();
    fm_status s = fm_mesh_build(m, NULL, NULL, e);
    fm_model_free(m);
    return s;
}

static fm_status d_validate_null(fm_error *e)
{
    return fm_model_validate(NULL, e);
}

static fm_status d_add_face_null_vertices(fm_error *e)
{
    (void)e;
    fm_model *m = valid_cube_model();
    fm_status s = fm_model_add_face(m, NULL, 3, 0, FM_EXTERIOR, 0);
    CHECK(fm_model_num_faces(m) == 6);
    fm_model_free(m);
    return s;
}

static fm_status d_add_face_null_model(fm_error *e)
{
    (void)e;
    const int64_t v[3] = {0, 1, 2};
    return fm_model_add_face(NULL, v, 3, 0, FM_EXTERIOR, 0);
}

static fm_status d_add_vertices_null_xyz(fm_error *e)
{
    (void)e;
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    fm_status s = fm_model_add_vertices(m, NULL, 4);
    CHECK(fm_model_num_vertices(m) == 0);
    fm_model_free(m);
    return s;
}

static fm_status d_add_vertices_negative(fm_error *e)
{
    (void)e;
    fm_model *m = NULL;
    const double xyz[3] = {0, 0, 0};
    CHECK(fm_model_create(&m) == FM_OK);
    fm_status s = fm_model_add_vertices(m, xyz, -1);
    CHECK(fm_model_num_vertices(m) == 0);
    fm_model_free(m);
    return s;
}

static fm_status d_add_vertices_null_model(fm_error *e)
{
    (void)e;
    const double xyz[3] = {0, 0, 0};
    return fm_model_add_vertices(NULL, xyz, 1);
}

static fm_status d_create_null(fm_error *e)
{
    (void)e;
    return fm_model_create(NULL);
}

/* A malformed model with no fm_error: the status alone comes back, nothing crashes. */
static fm_status d_build_without_error(fm_error *e)
{
    (void)e;
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    const double xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const int64_t v[3] = {0, 1, 2};
    CHECK(fm_model_add_vertices(m, xyz, 3) == FM_OK);
    CHECK(fm_model_add_face(m, v, 3, 0, FM_EXTERIOR, 0) == FM_OK);
    fm_mesh *out = PRESET;
    fm_status s = fm_mesh_build(m, NULL, &out, NULL);
    CHECK(out == NULL);
    CHECK(fm_model_validate(m, NULL) == s);
    fm_model_free(m);
    return s;
}

/* ------------------------------------------------------------------------------------
 * The catalogue
 * ---------------------------------------------------------------------------------- */

typedef enum stage {
    AT_VALIDATE, /* validation refuses it; fm_mesh_build must refuse it the same way */
    AT_ADD,      /* the builder API refuses one call (no fm_error there) */
    AT_BUILD,    /* valid, and fm_mesh_build refuses it (a decision of the flood fill) */
    MESHES,      /* valid: fm_mesh_build must succeed and the extra check must hold */
    DIRECT       /* the direct function makes the calls and returns the status */
} stage;

typedef struct bad_case {
    const char *name;
    void (*build)(input *in);
    stage stage;
    fm_status expect;
    int64_t face, other_face, vertex, fragment, region; /* -1: any */
    const char *substring;                              /* NULL: none required */
    extra_fn extra;
    fm_status (*direct)(fm_error *e);
} bad_case;

#define ANY (-1)

static const bad_case catalogue[] = {
    {"empty model", b_empty, AT_VALIDATE, FM_ERR_EMPTY_MODEL, ANY, ANY, ANY, ANY, ANY,
     "no faces", NULL, NULL},
    {"vertices without faces", b_vertices_only, AT_VALIDATE, FM_ERR_EMPTY_MODEL, ANY, ANY, ANY,
     ANY, ANY, "8 vertices", NULL, NULL},
    {"index past the end", b_index_too_large, AT_VALIDATE, FM_ERR_INDEX_RANGE, 5, ANY, 8, 0,
     ANY, "face 5", NULL, NULL},
    {"negative index", b_index_negative, AT_VALIDATE, FM_ERR_INDEX_RANGE, 2, ANY, ANY, 0, ANY,
     "vertex -1", NULL, NULL},
    {"repeated vertex in a quad", b_repeated_quad, AT_VALIDATE, FM_ERR_REPEATED_VERTEX, 3, ANY,
     6, 0, ANY, "vertex 6 more than once", NULL, NULL},
    {"repeated vertex in a triangle", b_repeated_triangle, AT_VALIDATE, FM_ERR_REPEATED_VERTEX,
     0, ANY, 0, 0, ANY, "face 0", NULL, NULL},
    {"zero-area triangle", b_zero_area_triangle, AT_VALIDATE, FM_ERR_ZERO_AREA, 6, ANY, ANY, 1,
     ANY, "face 6", NULL, NULL},
    {"zero-area quad (collinear)", b_zero_area_quad, AT_VALIDATE, FM_ERR_ZERO_AREA, 0, ANY,
     ANY, 0, ANY, "collinear", NULL, NULL},
    {"non-planar quad", b_nonplanar, AT_VALIDATE, FM_ERR_NONPLANAR, 1, ANY, 6, 0, ANY,
     "vertex 6", NULL, NULL},
    {"non-planar by one ulp", b_nonplanar_one_ulp, AT_VALIDATE, FM_ERR_NONPLANAR, 1, ANY, 6, 0,
     ANY, "face 1", NULL, NULL},
    {"duplicate face, same order", b_duplicate_same_order, AT_VALIDATE, FM_ERR_DUPLICATE_FACE,
     6, 0, ANY, 1, ANY, "faces 0 and 6", NULL, NULL},
    {"duplicate face, reversed", b_duplicate_reversed, AT_VALIDATE, FM_ERR_DUPLICATE_FACE, 6, 2,
     ANY, 1, ANY, "faces 2 and 6", NULL, NULL},
    {"coincident vertices not merged", b_coincident, AT_VALIDATE, FM_ERR_COINCIDENT_VERTICES,
     ANY, ANY, 8, ANY, ANY, "vertices 1 and 8", NULL, NULL},
    {"two cubes, shared wall not merged", b_two_cubes_unmerged, AT_VALIDATE,
     FM_ERR_COINCIDENT_VERTICES, ANY, ANY, 8, ANY, ANY, "vertices 1 and 8", NULL, NULL},
    {"a face piercing a cube face", b_face_pierces_cube, AT_VALIDATE, FM_ERR_INTERSECTING_FACES,
     ANY, ANY, ANY, ANY, ANY, "intersect", x_pair_1_6, NULL},
    {"two triangles crossing", b_two_triangles_cross, AT_VALIDATE, FM_ERR_INTERSECTING_FACES,
     ANY, ANY, ANY, ANY, ANY, "intersect", x_pair_0_1, NULL},
    {"T-junction (flat)", b_t_junction, AT_VALIDATE, FM_ERR_INTERSECTING_FACES, ANY, ANY, ANY,
     ANY, ANY, "intersect", x_t_junction, NULL},
    {"T-junction (box top split)", b_t_junction_box, AT_VALIDATE, FM_ERR_INTERSECTING_FACES,
     ANY, ANY, ANY, ANY, ANY, "intersect", x_t_junction_box, NULL},
    {"two fragments overlapping coplanarly", b_coplanar_overlap, AT_VALIDATE,
     FM_ERR_INTERSECTING_FACES, ANY, ANY, ANY, ANY, ANY, "intersect", x_pair_0_1, NULL},
    {"duplicate patch on a cube face", b_patch_on_cube_face, AT_VALIDATE,
     FM_ERR_INTERSECTING_FACES, ANY, ANY, ANY, ANY, ANY, "intersect", x_pair_0_6, NULL},
    {"open region (a face missing)", b_open_region, AT_VALIDATE, FM_ERR_OPEN_REGION, ANY, ANY,
     ANY, 0, 0, "region 0 is not closed", NULL, NULL},
    {"region id on one side only", b_region_one_side, AT_VALIDATE, FM_ERR_OPEN_REGION, ANY, ANY,
     ANY, ANY, ANY, "is not closed", x_region_one_side, NULL},
    {"inverted normals (negative volume)", b_inverted, AT_VALIDATE, FM_ERR_CONTRADICTING_LABELS,
     ANY, ANY, ANY, 0, 0, "region 0 has volume", NULL, NULL},
    {"one face turned over in its fragment", b_one_face_reversed, AT_VALIDATE,
     FM_ERR_CONTRADICTING_LABELS, ANY, ANY, ANY, 0, ANY, "oriented inconsistently",
     x_face1_in_pair, NULL},
    {"one face turned over, own fragment", b_one_face_reversed_own_fragment, AT_VALIDATE,
     FM_ERR_CONTRADICTING_LABELS, ANY, ANY, ANY, ANY, 0, "labels of region 0 contradict", NULL,
     NULL},
    {"NaN coordinate", b_nan, AT_VALIDATE, FM_ERR_NONFINITE, ANY, ANY, 3, ANY, ANY, "vertex 3",
     NULL, NULL},
    {"Inf coordinate", b_inf, AT_VALIDATE, FM_ERR_NONFINITE, ANY, ANY, 5, ANY, ANY, "vertex 5",
     NULL, NULL},
    {"-Inf on an unused vertex", b_minus_inf_unused, AT_VALIDATE, FM_ERR_NONFINITE, ANY, ANY, 8,
     ANY, ANY, "vertex 8", NULL, NULL},
    {"exterior on both sides", b_exterior_both, AT_VALIDATE, FM_ERR_REGION_LABEL, 6, ANY, ANY,
     1, ANY, "exterior (-1) on both sides", NULL, NULL},
    {"FM_UNLABELLED on one side only", b_unlabelled_one_side, AT_VALIDATE, FM_ERR_REGION_LABEL,
     2, ANY, ANY, 0, FM_UNLABELLED, "one side only", NULL, NULL},
    {"labelled, last face unlabelled", b_mixed_last_unlabelled, AT_VALIDATE,
     FM_ERR_REGION_LABEL, 5, 0, ANY, 1, ANY, "face 5", NULL, NULL},
    {"unlabelled first face, rest labelled", b_mixed_first_unlabelled, AT_VALIDATE,
     FM_ERR_REGION_LABEL, 1, 0, ANY, 0, ANY, "face 1", NULL, NULL},
    {"region id below FM_UNLABELLED", b_region_below_unlabelled, AT_VALIDATE,
     FM_ERR_REGION_LABEL, 3, ANY, ANY, 0, -7, "region -7", NULL, NULL},
    {"negative fragment", b_negative_fragment, AT_ADD, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY,
     NULL, NULL, NULL},
    {"count 2", b_count_two, AT_ADD, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY, NULL, NULL,
     NULL},
    {"count 0", b_count_zero, AT_ADD, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY, NULL, NULL,
     NULL},
    {"count negative", b_count_negative, AT_ADD, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY, NULL,
     NULL, NULL},
    {"a model of one labelled face", b_one_labelled_face, AT_VALIDATE, FM_ERR_OPEN_REGION, 0,
     ANY, ANY, 0, 0, "region 0 is not closed", NULL, NULL},
    {"a model of one unlabelled face", b_one_unlabelled_face, AT_VALIDATE, FM_ERR_OPEN_REGION,
     0, ANY, ANY, 0, ANY, "unlabelled model is not closed", NULL, NULL},
    {"unlabelled open surface", b_unlabelled_open_box, AT_VALIDATE, FM_ERR_OPEN_REGION, ANY,
     ANY, ANY, 0, ANY, "unlabelled model is not closed", NULL, NULL},
    {"unlabelled open surface around a sheet", b_unlabelled_open_box_sheet, AT_VALIDATE,
     FM_ERR_OPEN_REGION, ANY, ANY, ANY, 0, ANY, "unlabelled model is not closed", NULL, NULL},
    {"unlabelled sheet outside a cube", b_unlabelled_sheet_outside, AT_BUILD,
     FM_ERR_OPEN_REGION, 6, ANY, ANY, 1, ANY, "exterior on both sides", NULL, NULL},
    {"unlabelled sheet inside a cube", b_unlabelled_sheet_inside, MESHES, FM_OK, ANY, ANY, ANY,
     ANY, ANY, NULL, x_sheet_dangling, NULL},
    {"labelled faces enclosing nothing", b_encloses_nothing, AT_VALIDATE,
     FM_ERR_CONTRADICTING_LABELS, ANY, ANY, ANY, ANY, 0, "region 0 is bounded by no face", NULL,
     NULL},
    {"control: valid unit cube", unit_cube, MESHES, FM_OK, ANY, ANY, ANY, ANY, ANY, NULL,
     x_unit_scale_one, NULL},
    {"vertex pinching a region", b_pinched_vertex, MESHES, FM_OK, ANY, ANY, ANY, ANY, ANY, NULL,
     x_pinched, NULL},
    {"edge pinching a region", b_pinched_edge, MESHES, FM_OK, ANY, ANY, ANY, ANY, ANY, NULL,
     x_pinched, NULL},
    {"pinched vertex + unused copy of it", b_pinched_vertex_unused_copy, AT_VALIDATE,
     FM_ERR_COINCIDENT_VERTICES, ANY, ANY, 8, ANY, ANY, "vertices 7 and 8", NULL, NULL},
    {"unused vertex outside the model", b_unused_vertex, MESHES, FM_OK, ANY, ANY, ANY, ANY, ANY,
     NULL, x_unit_scale_one, NULL},
    {"unused vertex inside a face", b_unused_vertex_on_face, AT_VALIDATE,
     FM_ERR_INTERSECTING_FACES, ANY, ANY, 8, 0, ANY, "used by no face", NULL, NULL},
    {"unused vertex on an edge", b_unused_vertex_on_edge, AT_VALIDATE, FM_ERR_INTERSECTING_FACES,
     ANY, ANY, 8, 0, ANY, "used by no face", NULL, NULL},
    {"unused vertex on a lattice point", b_unused_vertex_on_lattice, MESHES, FM_OK, ANY, ANY, ANY,
     ANY, ANY, NULL, x_centre_vertex, NULL},
    {"cube of size 1e300", b_huge_cube, MESHES, FM_OK, ANY, ANY, ANY, ANY, ANY, NULL, x_huge,
     NULL},
    {"cube of size 1e300 at -1e300", b_huge_offset_cube, MESHES, FM_OK, ANY, ANY, ANY, ANY, ANY,
     NULL, x_huge, NULL},
    {"cube of size 1e-300", b_tiny_cube, MESHES, FM_OK, ANY, ANY, ANY, ANY, ANY, NULL, x_tiny,
     NULL},
    {"inverted cube of size 1e300", b_huge_inverted, AT_VALIDATE, FM_ERR_CONTRADICTING_LABELS,
     ANY, ANY, ANY, 0, 0, "region 0", NULL, NULL},
    {"inverted cube of size 1e-300", b_tiny_inverted, AT_VALIDATE, FM_ERR_CONTRADICTING_LABELS,
     ANY, ANY, ANY, 0, 0, "region 0", NULL, NULL},
    {"open cube of size 1e-300", b_tiny_open, AT_VALIDATE, FM_ERR_OPEN_REGION, ANY, ANY, ANY, 0,
     0, "region 0 is not closed", NULL, NULL},
    {"fm_mesh_build(NULL model)", NULL, DIRECT, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY,
     "no model", NULL, d_build_null_model},
    {"fm_mesh_build(NULL out)", NULL, DIRECT, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY,
     "no output", NULL, d_build_null_out},
    {"fm_model_validate(NULL)", NULL, DIRECT, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY, "NULL",
     NULL, d_validate_null},
    {"fm_model_add_face(NULL vertices)", NULL, DIRECT, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY,
     NULL, NULL, d_add_face_null_vertices},
    {"fm_model_add_face(NULL model)", NULL, DIRECT, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY,
     NULL, NULL, d_add_face_null_model},
    {"fm_model_add_vertices(NULL xyz)", NULL, DIRECT, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY,
     NULL, NULL, d_add_vertices_null_xyz},
    {"fm_model_add_vertices(n < 0)", NULL, DIRECT, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY,
     NULL, NULL, d_add_vertices_negative},
    {"fm_model_add_vertices(NULL model)", NULL, DIRECT, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY,
     NULL, NULL, d_add_vertices_null_model},
    {"fm_model_create(NULL)", NULL, DIRECT, FM_ERR_ARGUMENT, ANY, ANY, ANY, ANY, ANY, NULL,
     NULL, d_create_null},
    {"open model, no fm_error given", NULL, DIRECT, FM_ERR_OPEN_REGION, ANY, ANY, ANY, ANY, ANY,
     NULL, NULL, d_build_without_error},
};

/* ------------------------------------------------------------------------------------
 * The runner
 * ---------------------------------------------------------------------------------- */

static int entities_match(const bad_case *c, const fm_error *e)
{
    return (c->face == ANY || e->face == c->face) &&
           (c->other_face == ANY || e->other_face == c->other_face) &&
           (c->vertex == ANY || e->vertex == c->vertex) &&
           (c->fragment == ANY || e->fragment == c->fragment) &&
           (c->region == ANY || e->region == c->region);
}

static void print_error_fields(const char *who, fm_status s, const fm_error *e)
{
    printf("    %s: %s (face %lld, other %lld, vertex %lld, fragment %lld, region %lld)\n", who,
           fm_status_name(s), (long long)e->face, (long long)e->other_face,
           (long long)e->vertex, (long long)e->fragment, (long long)e->region);
}

/* Checks the table's expectations on one fm_error; returns 1 when they hold. */
static int expectations_hold(const bad_case *c, fm_status s, const fm_error *e,
                             const input *in, const fm_mesh *mesh)
{
    int ok = 1;
    CHECK(s == c->expect);
    ok = ok && s == c->expect;
    CHECK(e->status == s);
    ok = ok && e->status == s;
    CHECK(entities_match(c, e));
    ok = ok && entities_match(c, e);
    if (c->substring) {
        CHECK(strstr(e->message, c->substring) != NULL);
        ok = ok && strstr(e->message, c->substring) != NULL;
    }
    if (s != FM_OK) {
        CHECK(e->message[0] != '\0');
        ok = ok && e->message[0] != '\0';
    }
    if (c->extra && s == c->expect) {
        const int x = c->extra(in, e, mesh);
        CHECK(x);
        ok = ok && x;
    }
    return ok;
}

static int run_direct(const bad_case *c)
{
    fm_error e;
    memset(&e, 0x5a, sizeof e);
    e.message[sizeof e.message - 1] = '\0';
    const long before = ref_failures;
    const fm_status s = c->direct(&e);
    const int error_filled = c->substring != NULL;
    CHECK(s == c->expect);
    int ok = s == c->expect;
    if (error_filled) {
        CHECK(e.status == s);
        CHECK(strstr(e.message, c->substring) != NULL);
        ok = ok && e.status == s && strstr(e.message, c->substring) != NULL;
    }
    ok = ok && ref_failures == before;
    printf("[%s] %s: %s%s%s\n", ok ? "ok" : "FAIL", c->name, fm_status_name(s),
           error_filled ? ": " : "", error_filled ? e.message : "");
    return ok;
}

static int run_case(const bad_case *c)
{
    if (c->stage == DIRECT)
        return run_direct(c);
    const long before = ref_failures;
    input *in = calloc(1, sizeof *in), *copy = malloc(sizeof *copy);
    if (!in || !copy) {
        CHECK(!"out of memory in the test");
        free(in);
        free(copy);
        return 0;
    }
    c->build(in);
    memcpy(copy, in, sizeof *in);

    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    fm_status add = fm_model_add_vertices(m, in->xyz, in->nv);
    CHECK(add == FM_OK);
    int64_t added = 0;
    for (int64_t f = 0; f < in->nf && add == FM_OK; f++) {
        add = fm_model_add_face(m, in->fv + in->off[f], in->count[f], in->frag[f], in->rp[f],
                                in->rn[f]);
        if (add == FM_OK)
            added++;
    }
    /* a refused call leaves the model as it was */
    CHECK(fm_model_num_faces(m) == added);
    CHECK(fm_model_num_vertices(m) == in->nv);
    if (c->stage == AT_ADD) {
        CHECK(add == c->expect);
        CHECK(added < in->nf);
    } else {
        CHECK(add == FM_OK);
        CHECK(added == in->nf);
    }

    fm_error ev, eb;
    memset(&ev, 0x5a, sizeof ev);
    memset(&eb, 0x5a, sizeof eb);
    const fm_status sv = fm_model_validate(m, &ev);
    fm_mesh *out = PRESET;
    const fm_status sb = fm_mesh_build(m, NULL, &out, &eb);
    CHECK(ev.status == sv);
    CHECK(eb.status == sb);
    if (sb != FM_OK)
        CHECK(out == NULL);
    else
        CHECK(out != NULL && out != PRESET);
    /* fm_mesh_build validates first: it may not refuse the model with a validation status
     * that fm_model_validate did not give, but where the table says that the flood fill
     * decides (an unlabelled face outside every closed surface: FM_ERR_OPEN_REGION) */
    if (sv == FM_OK && c->stage != AT_BUILD)
        CHECK(!(sb >= FM_ERR_NONFINITE && sb <= FM_ERR_REGION_LABEL));
    /* what validation refuses, fm_mesh_build refuses identically */
    if (sv != FM_OK) {
        CHECK(sb == sv);
        CHECK(ev.face == eb.face && ev.other_face == eb.other_face && ev.vertex == eb.vertex &&
              ev.fragment == eb.fragment && ev.region == eb.region);
        CHECK(strcmp(ev.message, eb.message) == 0);
    }
    int ok = 1;
    const fm_status shown = c->stage == AT_ADD ? add : (sv != FM_OK ? sv : sb);
    const char *message = sv != FM_OK ? ev.message : (sb != FM_OK ? eb.message : "");
    if (c->stage == AT_VALIDATE)
        ok = expectations_hold(c, sv, &ev, in, NULL);
    else if (c->stage == AT_BUILD) {
        CHECK(sv == FM_OK);
        ok = sv == FM_OK && expectations_hold(c, sb, &eb, in, NULL);
    } else if (c->stage == MESHES) {
        CHECK(sv == FM_OK);
        CHECK(sb == FM_OK);
        ok = sv == FM_OK && sb == FM_OK;
        if (ok && out && out != PRESET && c->extra) {
            const int x = c->extra(in, &eb, out);
            CHECK(x);
            ok = x;
        }
    }
    /* the caller's arrays, byte for byte */
    CHECK(memcmp(in, copy, sizeof *in) == 0);
    ok = ok && ref_failures == before;
    if (c->stage == AT_ADD)
        printf("[%s] %s: %s (fm_model_add_face refused face %lld; the %lld faces before it: "
               "%s)\n",
               ok ? "ok" : "FAIL", c->name, fm_status_name(shown), (long long)added,
               (long long)added, fm_status_name(sv));
    else
        printf("[%s] %s: %s%s%s\n", ok ? "ok" : "FAIL", c->name, fm_status_name(shown),
               message[0] ? ": " : "", message);
    if (!ok) {
        print_error_fields("validate", sv, &ev);
        print_error_fields("build", sb, &eb);
    }
    if (out != PRESET)
        fm_mesh_free(out);
    fm_model_free(m);
    free(in);
    free(copy);
    return ok;
}

int main(void)
{
    const int n = (int)(sizeof catalogue / sizeof catalogue[0]);
    int failed = 0;
    printf("bad-input catalogue: %d cases\n", n);
    for (int i = 0; i < n; i++) {
        fflush(stdout);
        failed += !run_case(&catalogue[i]);
    }
    CHECK(n >= 30);
    printf("%d of %d cases answered as catalogued\n", n - failed, n);
    return ref_report("test_bad_input_catalogue");
}
