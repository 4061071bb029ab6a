/*
 * fuzz_c_api_layout.h -- the fuzz C API input layout (fuzz_c_api_decode.h's header comment)
 * decoded a second time, independently of the harness's decoder, into the arrays of the
 * independent mesh checker (Testing/Core/support_mesh_check.h); and the input faces too
 * thin for the checker's relative area test. Used by the core tests that check fuzz
 * regression meshes (test_recovery_steiner_faces, test_fuzz_conformity).
 */
#ifndef FRAGMESH_FUZZ_C_API_LAYOUT_H
#define FRAGMESH_FUZZ_C_API_LAYOUT_H

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fuzz_c_api_decode.h"
#include "support_mesh_check.h"

/* The layout of fuzz_c_api_decode.h's header comment, decoded independently. */
typedef struct decoded {
    int64_t nv, nf;
    double xyz[3 * FUZZ_MAX_VERTICES];
    int64_t offs[FUZZ_MAX_FACES + 1], fv[5 * FUZZ_MAX_FACES];
    int32_t frag[FUZZ_MAX_FACES], rp[FUZZ_MAX_FACES], rn[FUZZ_MAX_FACES];
    int unlabelled;
} decoded;

static inline void decode_layout(const uint8_t *p, size_t n, decoded *d)
{
    static const int32_t region[8] = {FM_EXTERIOR, 0, 0, 1, FM_EXTERIOR, 2, FM_UNLABELLED, 7};
    size_t at = 0;
#define NEXT() (at < n ? (unsigned)p[at++] : 0u)
    unsigned flags = NEXT(), shape = NEXT();
    int g = 2 + (int)(shape % 5);
    int box = (flags >> 2) & 1;
    d->unlabelled = (flags >> 3) & 1;
    d->nv = d->nf = 0;
    d->offs[0] = 0;
    if (box)
        for (int i = 0; i < 8; i++, d->nv++) {
            d->xyz[3 * d->nv] = (i & 1) ? g : 0;
            d->xyz[3 * d->nv + 1] = (i & 2) ? g : 0;
            d->xyz[3 * d->nv + 2] = (i & 4) ? g : 0;
        }
    unsigned extra = NEXT() % 24;
    for (unsigned i = 0; i < extra && d->nv < FUZZ_MAX_VERTICES; i++, d->nv++)
        for (int k = 0; k < 3; k++) {
            unsigned b = NEXT();
            /* the special bytes (NaN, 1e300, 1e-300, near a grid plane) are kept apart */
            d->xyz[3 * d->nv + k] = b == 255 ? NAN : b == 254 ? 1e300 : b == 253 ? 1e-300
                                  : b == 252 ? g / 2 + 1e-9 : (double)(b % (unsigned)(g + 1));
        }
    if (box) {
        static const int64_t T[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                                         {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                                         {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
        for (int t = 0; t < 12; t++, d->nf++) {
            memcpy(&d->fv[d->offs[d->nf]], T[t], sizeof T[t]);
            d->offs[d->nf + 1] = d->offs[d->nf] + 3;
            d->frag[d->nf] = t / 2;
            d->rp[d->nf] = d->unlabelled ? FM_UNLABELLED : FM_EXTERIOR;
            d->rn[d->nf] = d->unlabelled ? FM_UNLABELLED : 0;
        }
    }
    while (at < n && d->nf < FUZZ_MAX_FACES) {
        int count = 3 + (int)(NEXT() % 3);
        for (int k = 0; k < count; k++)
            d->fv[d->offs[d->nf] + k] = (int64_t)(NEXT() % (unsigned)(d->nv + 1));
        d->offs[d->nf + 1] = d->offs[d->nf] + count;
        d->frag[d->nf] = (int32_t)(NEXT() % 4) + 6;
        d->rp[d->nf] = region[NEXT() % 8];
        d->rn[d->nf] = region[NEXT() % 8];
        if (d->unlabelled)
            d->rp[d->nf] = d->rn[d->nf] = FM_UNLABELLED;
        d->nf++;
    }
#undef NEXT
}

/* The input faces whose area is too small for the checker's relative area test: a
 * Steiner point on a face's border is rounded off it by up to CHECK_PLANE_TOLERANCE_ULPS
 * ulps of the coordinates' magnitude M, which changes the area of the triangles that tile
 * the face by up to that distance times the border's length; a face thinner than that
 * allows (bcc9ab90840b's face 3 is 1e-9 wide and 6 long: an area of 3e-9 against a
 * rounding of ~1e-14) cannot meet CHECK_AREA_RELATIVE whatever the tiling. All its other
 * properties (on the plane, inside, no crossing, volumes) are still checked. */
static inline int64_t sliver_faces(const decoded *d)
{
    int64_t n = 0;
    for (int64_t f = 0; f < d->nf; f++) {
        int64_t o = d->offs[f], k = d->offs[f + 1] - o;
        const double *a = &d->xyz[3 * d->fv[o]];
        double area = 0, perimeter = 0, M = 0;
        for (int64_t i = 0; i < k; i++) {
            const double *p = &d->xyz[3 * d->fv[o + i]], *q = &d->xyz[3 * d->fv[o + (i + 1) % k]];
            double e[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
            perimeter += sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
            for (int c = 0; c < 3; c++)
                M = fabs(p[c]) > M ? fabs(p[c]) : M;
            if (i >= 1 && i + 1 < k) {
                double u[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
                double v[3] = {q[0] - a[0], q[1] - a[1], q[2] - a[2]};
                double w[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                               u[0] * v[1] - u[1] * v[0]};
                area += 0.5 * sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
            }
        }
        n += CHECK_AREA_RELATIVE * area < CHECK_PLANE_TOLERANCE_ULPS * DBL_EPSILON * M * perimeter;
    }
    return n;
}

/* Runs the independent checker on a mesh of the decoded model: returns how many
 * properties failed beyond the area allowance for the sliver faces, or -1 when the checker
 * could not run (no region, more than 16). The checker's report goes to report.
 * The checker sums areas and volumes in plain doubles: with a coordinate of magnitude
 * LAYOUT_FLOAT_LIMIT or more (the decoder's 1e300) they overflow to inf, so for such models
 * those two properties are not counted; every exact property still is. */
#define LAYOUT_FLOAT_LIMIT 1e75
static inline int layout_mesh_failures(const decoded *d, const fm_mesh *mesh, char *report,
                                       size_t len)
{
    check_model cm = {d->nv, d->xyz, d->nf, d->offs, d->fv, d->frag, d->rp, d->rn};
    double volumes[16];
    int nreg = check_model_region_volumes(&cm, volumes, 16);
    if (nreg < 1 || nreg > 16)
        return -1;
    int64_t counts[CHECK_PROPERTY_COUNT] = {0};
    report[0] = '\0';
    if (check_constrained_mesh(&cm, mesh, volumes, nreg, counts, report, len) < 0)
        return -1;
    const int64_t slivers = sliver_faces(d);
    int huge = 0;
    for (int64_t i = 0; i < 3 * d->nv; i++)
        huge |= fabs(d->xyz[i]) >= LAYOUT_FLOAT_LIMIT;
    int failed = 0;
    for (int p = 0; p < CHECK_PROPERTY_COUNT; p++) {
        if (huge && (p == CHECK_CONFORM_AREA || p == CHECK_VOLUME))
            continue;
        failed += p == CHECK_CONFORM_AREA ? counts[p] > slivers : counts[p] != 0;
    }
    return failed;
}

/* Reads the fuzz input at path and decodes it with the harness's decoder into *fm (the
 * model is returned, NULL when the file is missing or does not decode) and, when d is not
 * NULL, independently by the layout into *d. */
static inline fm_model *layout_load(const char *path, fuzz_model *fm, decoded *d)
{
    static uint8_t buf[4096];
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t size = fread(buf, 1, sizeof buf, f);
    fclose(f);
    fm_model *m = NULL;
    if (size == 0 || fuzz_decode(buf, size, fm, &m) != 0)
        return NULL;
    if (d)
        decode_layout(buf, size, d);
    return m;
}

#endif
