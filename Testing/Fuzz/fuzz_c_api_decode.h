/*
 * fuzz_c_api_decode.h -- the byte-to-model decoder of fuzz_c_api.c and the output checks,
 * header-only so that the regression test replays saved inputs exactly as the harness
 * decoded them.
 *
 * Layout (missing bytes read as 0):
 *   byte 0: options: bits 0-1 lattice (none, cubic, hexagonal, adaptive), bit 2 a template
 *           box [0,G]^3 first (12 triangles, region 0 inside), bit 3 unlabelled regions,
 *           bits 4-7 seed
 *   byte 1: grid size G = 2 + (b % 5) and relative lattice spacing 0.2 + 0.1 * (b / 5 % 4)
 *   byte 2: extra vertices (b % 24)
 *   then 3 bytes per vertex: each coordinate b % (G + 1), except b = 255 (NaN), 254 (1e300),
 *        253 (1e-300), 252 (G / 2 + 1e-9: nearly on a grid plane)
 *   then per face until the bytes end (at most 32 faces):
 *        count (3 + b % 3), that many vertex bytes (index b % (V + 1): V is out of range),
 *        fragment (b % 4), positive and negative region (kRegion[b % 8]).
 */
#ifndef FRAGMESH_FUZZ_C_API_DECODE_H
#define FRAGMESH_FUZZ_C_API_DECODE_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "fragmesh.h"

#define FUZZ_MAX_VERTICES 32
#define FUZZ_MAX_FACES 48

typedef struct fuzz_model {
    fm_options options;
    int64_t num_vertices, num_faces;
    double xyz[3 * FUZZ_MAX_VERTICES];
} fuzz_model;

typedef struct fuzz_bytes {
    const uint8_t *p;
    size_t n, at;
} fuzz_bytes;

static inline unsigned fuzz_next(fuzz_bytes *b)
{
    return b->at < b->n ? b->p[b->at++] : 0u;
}

static inline double fuzz_coordinate(unsigned b, int g)
{
    switch (b) {
    case 255: return NAN;
    case 254: return 1e300;
    case 253: return 1e-300;
    case 252: return g / 2 + 1e-9;
    default: return (double)(b % (unsigned)(g + 1));
    }
}

/* Decodes data into *fm and a new model *out; 0 on success, -1 when the core refused to
 * build the model (an allocation failure: nothing to fuzz). */
static inline int fuzz_decode(const uint8_t *data, size_t size, fuzz_model *fm, fm_model **out)
{
    static const int32_t kRegion[8] = {FM_EXTERIOR, 0, 0, 1, FM_EXTERIOR, 2, FM_UNLABELLED, 7};
    fuzz_bytes b = {data, size, 0};
    unsigned flags = fuzz_next(&b), shape = fuzz_next(&b);
    int g = 2 + (int)(shape % 5);
    fm_options_default(&fm->options);
    fm->options.lattice = (fm_lattice)(flags & 3);
    fm->options.relative_spacing = 0.2 + 0.1 * (double)(shape / 5 % 4);
    fm->options.improve = 1;
    fm->options.improve_passes = 3;
    fm->options.seed = 1 + (flags >> 4);
    const int box = (flags >> 2) & 1, unlabelled = (flags >> 3) & 1;

    int64_t nv = 0;
    if (box)
        for (int i = 0; i < 8; i++) {
            fm->xyz[3 * nv + 0] = (i & 1) ? g : 0;
            fm->xyz[3 * nv + 1] = (i & 2) ? g : 0;
            fm->xyz[3 * nv + 2] = (i & 4) ? g : 0;
            nv++;
        }
    int64_t extra = fuzz_next(&b) % 24;
    for (int64_t i = 0; i < extra && nv < FUZZ_MAX_VERTICES; i++, nv++)
        for (int k = 0; k < 3; k++)
            fm->xyz[3 * nv + k] = fuzz_coordinate(fuzz_next(&b), g);
    fm->num_vertices = nv;

    fm_model *m = NULL;
    if (fm_model_create(&m) != FM_OK)
        return -1;
    if (nv > 0 && fm_model_add_vertices(m, fm->xyz, nv) != FM_OK) {
        fm_model_free(m);
        return -1;
    }
    int nf = 0;
    if (box) {
        /* the cube's 12 triangles, outward normals, region 0 inside */
        static const int64_t T[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                                         {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                                         {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
        for (int t = 0; t < 12; t++, nf++)
            fm_model_add_face(m, T[t], 3, t / 2, unlabelled ? FM_UNLABELLED : FM_EXTERIOR,
                              unlabelled ? FM_UNLABELLED : 0);
    }
    while (b.at < b.n && nf < FUZZ_MAX_FACES) {
        int count = 3 + (int)(fuzz_next(&b) % 3);
        int64_t v[5];
        for (int k = 0; k < count; k++)
            v[k] = (int64_t)(fuzz_next(&b) % (unsigned)(nv + 1));
        int32_t frag = (int32_t)(fuzz_next(&b) % 4) + 6;
        int32_t rp = kRegion[fuzz_next(&b) % 8], rn = kRegion[fuzz_next(&b) % 8];
        if (unlabelled)
            rp = rn = FM_UNLABELLED;
        fm_model_add_face(m, v, count, frag, rp, rn);
        nf++;
    }
    fm->num_faces = nf;
    *out = m;
    return 0;
}

/* The cheap invariants of a successful build; NULL when they hold, else what broke. */
static inline const char *fuzz_check_mesh(const fuzz_model *fm, const fm_mesh *mesh)
{
    const int64_t np = fm_mesh_num_points(mesh), nt = fm_mesh_num_tets(mesh);
    const int64_t ntri = fm_mesh_num_triangles(mesh);
    const double *xyz = fm_mesh_points(mesh);
    const uint8_t *kind = fm_mesh_point_kinds(mesh);
    const int64_t *tets = fm_mesh_tets(mesh), *tri = fm_mesh_triangles(mesh);
    const int32_t *reg = fm_mesh_tet_regions(mesh);
    const int64_t *tface = fm_mesh_triangle_faces(mesh);
    if (np < fm->num_vertices)
        return "fewer mesh points than input vertices";
    if (nt < 1)
        return "a successful build without tets";
    for (int64_t i = 0; i < np; i++) {
        if (!isfinite(xyz[3 * i]) || !isfinite(xyz[3 * i + 1]) || !isfinite(xyz[3 * i + 2]))
            return "a non-finite mesh point";
        if (kind[i] >= FM_POINT_KIND_COUNT)
            return "a point kind out of range";
        if ((i < fm->num_vertices) != (kind[i] == FM_POINT_INPUT))
            return "input vertices are not exactly the first points";
    }
    if (memcmp(xyz, fm->xyz, (size_t)fm->num_vertices * 3 * sizeof(double)) != 0)
        return "an input vertex moved";
    for (int64_t t = 0; t < nt; t++) {
        for (int k = 0; k < 4; k++)
            if (tets[4 * t + k] < 0 || tets[4 * t + k] >= np)
                return "a tet vertex index out of range";
        if (reg[t] < 0)
            return "a tet without a region";
    }
    for (int64_t t = 0; t < ntri; t++) {
        for (int k = 0; k < 3; k++)
            if (tri[3 * t + k] < 0 || tri[3 * t + k] >= np)
                return "a triangle vertex index out of range";
        if (tface[t] < 0 || tface[t] >= fm->num_faces)
            return "a triangle's input face out of range";
    }
    return NULL;
}

#endif
