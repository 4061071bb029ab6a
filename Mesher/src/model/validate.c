/*
 * validate.c -- fm_model_check and fm_model_validate: every check a model must pass
 * before meshing (the later checks are in validate_intersect.c and validate_regions.c).
 *
 * The checks run in a fixed order, each assuming the earlier ones hold, and the first
 * failure is reported with the entity that caused it:
 *   empty model, non-finite coordinates, index range, repeated vertex in a face,
 *   zero-area faces, non-planar polygons, region labels, duplicate faces, coincident
 *   vertices, intersecting faces, open regions, contradicting labels.
 * Every geometric decision is an exact predicate; only the region volume (a sign that
 * the exact topology checks before it have already made meaningful) and the points
 * quoted in messages are computed in floating point.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kernel/radix.h"
#include "model/validate.h"
#include "model/validate_internal.h"
#include "parallel.h"

/* ------------------------------------------------------------------------------------
 * Per-face and per-vertex checks
 * ---------------------------------------------------------------------------------- */

static fm_status check_finite(fm_check_ctx *c)
{
    for (int64_t v = 0; v < c->m->num_vertices; v++) {
        const double *x = X(c, v);
        if (!isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2]))
            return fm_fail(c->error, FM_ERR_NONFINITE, -1, -1, v, -1, -1,
                           "vertex %lld has a non-finite coordinate (%g, %g, %g)",
                           (long long)v, x[0], x[1], x[2]);
    }
    return FM_OK;
}

static fm_status check_indices(fm_check_ctx *c)
{
    const fm_model *m = c->m;
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int64_t n = fm_model_face_size(m, f), *v = fm_model_face_vertices(m, f);
        for (int64_t i = 0; i < n; i++)
            if (v[i] < 0 || v[i] >= m->num_vertices)
                return fm_fail(c->error, FM_ERR_INDEX_RANGE, f, -1, v[i], frag(c, f), -1,
                               "face %lld (fragment %d) uses vertex %lld which does not exist "
                               "(the model has %lld vertices)",
                               (long long)f, frag(c, f), (long long)v[i],
                               (long long)m->num_vertices);
    }
    return FM_OK;
}

static int cmp_i64(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

static fm_status repeated(fm_check_ctx *c, int64_t f, int64_t v)
{
    return fm_fail(c->error, FM_ERR_REPEATED_VERTEX, f, -1, v, frag(c, f), -1,
                   "face %lld (fragment %d) uses vertex %lld more than once", (long long)f,
                   frag(c, f), (long long)v);
}

static fm_status check_repeated(fm_check_ctx *c)
{
    const fm_model *m = c->m;
    int64_t *scratch = NULL, cap = 0;
    fm_status st = FM_OK;
    for (int64_t f = 0; f < m->num_faces && st == FM_OK; f++) {
        const int64_t n = fm_model_face_size(m, f), *v = fm_model_face_vertices(m, f);
        if (n <= 16) { /* small faces: the quadratic scan is cheaper than sorting */
            for (int64_t i = 1; i < n && st == FM_OK; i++)
                for (int64_t j = 0; j < i; j++)
                    if (v[i] == v[j]) {
                        st = repeated(c, f, v[i]);
                        break;
                    }
            continue;
        }
        if (n > cap) {
            free(scratch);
            cap = n;
            scratch = malloc((size_t)n * sizeof(int64_t));
            if (!scratch) {
                st = no_memory(c, "repeated vertices");
                break;
            }
        }
        memcpy(scratch, v, (size_t)n * sizeof(int64_t));
        qsort(scratch, (size_t)n, sizeof(int64_t), cmp_i64);
        for (int64_t i = 1; i < n; i++)
            if (scratch[i] == scratch[i - 1]) {
                st = repeated(c, f, scratch[i]);
                break;
            }
    }
    free(scratch);
    return st;
}

/* Finds j, k such that vertices 0, j, k of face f are not collinear (exactly). Returns 0
 * when every vertex of the face lies on one line (or all coincide). */
static int independent_triple(fm_check_ctx *c, int64_t f, int64_t *jout, int64_t *kout)
{
    const int64_t n = fm_model_face_size(c->m, f), *v = fm_model_face_vertices(c->m, f);
    const double *a = X(c, v[0]);
    int64_t j = 1;
    for (; j < n; j++) {
        const double *b = X(c, v[j]);
        if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2])
            break;
    }
    for (int64_t k = j + 1; k < n; k++)
        if (fm_dominant_axis(c->p, a, X(c, v[j]), X(c, v[k])) >= 0) {
            *jout = j;
            *kout = k;
            return 1;
        }
    return 0;
}

static fm_status check_zero_area(fm_check_ctx *c)
{
    const fm_model *m = c->m;
    for (int64_t f = 0; f < m->num_faces; f++) {
        int64_t j, k;
        if (independent_triple(c, f, &j, &k))
            continue;
        const int64_t *v = fm_model_face_vertices(m, f);
        const double *a = X(c, v[0]);
        return fm_fail(c->error, FM_ERR_ZERO_AREA, f, -1, -1, frag(c, f), -1,
                       "face %lld (fragment %d) has zero area: its %lld vertices (%lld, %lld, "
                       "%lld%s) are collinear, starting at (%.17g, %.17g, %.17g)",
                       (long long)f, frag(c, f), (long long)fm_model_face_size(m, f),
                       (long long)v[0], (long long)v[1], (long long)v[2],
                       fm_model_face_size(m, f) > 3 ? ", ..." : "", a[0], a[1], a[2]);
    }
    return FM_OK;
}

static fm_status check_planar(fm_check_ctx *c)
{
    const fm_model *m = c->m;
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int64_t n = fm_model_face_size(m, f), *v = fm_model_face_vertices(m, f);
        if (n == 3)
            continue;
        int64_t j, k;
        independent_triple(c, f, &j, &k);
        const double *a = X(c, v[0]), *b = X(c, v[j]), *d = X(c, v[k]);
        for (int64_t i = 1; i < n; i++) {
            if (i == j || i == k || fm_orient3d(c->p, a, b, d, X(c, v[i])) == 0)
                continue;
            const double *x = X(c, v[i]);
            return fm_fail(c->error, FM_ERR_NONPLANAR, f, -1, v[i], frag(c, f), -1,
                           "face %lld (fragment %d) is not planar: its vertex %lld at (%.17g, "
                           "%.17g, %.17g) is off the plane of its vertices %lld, %lld, %lld",
                           (long long)f, frag(c, f), (long long)v[i], x[0], x[1], x[2],
                           (long long)v[0], (long long)v[j], (long long)v[k]);
        }
    }
    return FM_OK;
}

/* Returns 1 when the whole model is unlabelled (FM_UNLABELLED on both sides of every
 * face), 0 when it is labelled, after checking that every label is legal. */
static fm_status check_labels(fm_check_ctx *c, int *unlabelled)
{
    const fm_model *m = c->m;
    const int first_unlabelled = m->region_positive[0] == FM_UNLABELLED;
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int32_t rp = m->region_positive[f], rn = m->region_negative[f];
        const int32_t bad = rp < FM_UNLABELLED ? rp : (rn < FM_UNLABELLED ? rn : 0);
        if (bad < 0)
            return fm_fail(c->error, FM_ERR_REGION_LABEL, f, -1, -1, frag(c, f), bad,
                           "face %lld (fragment %d) has region %d on its %s side; a region is "
                           ">= 0, FM_EXTERIOR (-1), or FM_UNLABELLED (-2) on both sides",
                           (long long)f, frag(c, f), (int)bad,
                           rp == bad ? "positive" : "negative");
        if (rp == FM_EXTERIOR && rn == FM_EXTERIOR)
            return fm_fail(c->error, FM_ERR_REGION_LABEL, f, -1, -1, frag(c, f), FM_EXTERIOR,
                           "face %lld (fragment %d) has the exterior (-1) on both sides; a face "
                           "must bound at least one region",
                           (long long)f, frag(c, f));
        if ((rp == FM_UNLABELLED) != (rn == FM_UNLABELLED))
            return fm_fail(c->error, FM_ERR_REGION_LABEL, f, -1, -1, frag(c, f), FM_UNLABELLED,
                           "face %lld (fragment %d) is unlabelled (-2) on one side only (regions "
                           "%d and %d); FM_UNLABELLED must be on both sides",
                           (long long)f, frag(c, f), (int)rp, (int)rn);
        if ((rp == FM_UNLABELLED) != first_unlabelled)
            return fm_fail(c->error, FM_ERR_REGION_LABEL, f, 0, -1, frag(c, f), FM_UNLABELLED,
                           "face %lld (fragment %d) is %s but face 0 is %s: a model is either "
                           "labelled everywhere or unlabelled everywhere",
                           (long long)f, frag(c, f), first_unlabelled ? "labelled" : "unlabelled",
                           first_unlabelled ? "unlabelled" : "labelled");
    }
    *unlabelled = first_unlabelled;
    return FM_OK;
}

/* ------------------------------------------------------------------------------------
 * Duplicate faces and coincident vertices (by sorting)
 * ---------------------------------------------------------------------------------- */

typedef struct face_key {
    uint64_t hash;
    int64_t face;
} face_key;

static int cmp_face_key(const void *a, const void *b)
{
    const face_key *x = a, *y = b;
    if (x->hash != y->hash)
        return x->hash < y->hash ? -1 : 1;
    return (x->face > y->face) - (x->face < y->face);
}

static uint64_t mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* Copies face f's vertex ids into out, sorted ascending. */
static void sorted_face(const fm_model *m, int64_t f, int64_t *out)
{
    const int64_t n = fm_model_face_size(m, f);
    memcpy(out, fm_model_face_vertices(m, f), (size_t)n * sizeof(int64_t));
    for (int64_t i = 1; i < n; i++) {
        int64_t x = out[i], j = i;
        while (j > 0 && out[j - 1] > x) {
            out[j] = out[j - 1];
            j--;
        }
        out[j] = x;
    }
}

/* Sorts keys[0 .. n), given in face order, by (hash, face) with a stable radix sort by
 * hash: the order cmp_face_key gives. 0 when it cannot (more than INT32_MAX faces or no
 * memory), leaving keys as they are. */
static int sort_face_keys(face_key *keys, int64_t n)
{
    if (n > INT32_MAX)
        return 0;
    uint64_t *h = malloc((size_t)(2 * n + 1) * sizeof *h);
    int32_t *f = malloc((size_t)(2 * n + 1) * sizeof *f);
    if (!h || !f) {
        free(h);
        free(f);
        return 0;
    }
    for (int64_t i = 0; i < n; i++) {
        h[i] = keys[i].hash;
        f[i] = (int32_t)keys[i].face;
    }
    fm_radix_sort_pairs(h, f, h + n, f + n, n, 64);
    for (int64_t i = 0; i < n; i++)
        keys[i] = (face_key){h[i], f[i]};
    free(h);
    free(f);
    return 1;
}

static fm_status check_duplicates(fm_check_ctx *c)
{
    const fm_model *m = c->m;
    int64_t largest = 3;
    for (int64_t f = 0; f < m->num_faces; f++)
        if (fm_model_face_size(m, f) > largest)
            largest = fm_model_face_size(m, f);
    face_key *keys = malloc((size_t)m->num_faces * sizeof *keys);
    int64_t *s1 = malloc((size_t)(2 * largest) * sizeof(int64_t));
    fm_status st = FM_OK;
    if (!keys || !s1) {
        st = no_memory(c, "duplicate faces");
        goto done;
    }
    int64_t *s2 = s1 + largest;
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int64_t n = fm_model_face_size(m, f);
        sorted_face(m, f, s1);
        uint64_t h = mix64((uint64_t)n);
        for (int64_t i = 0; i < n; i++)
            h = mix64(h ^ (uint64_t)s1[i]);
        keys[f].hash = h;
        keys[f].face = f;
    }
    if (!sort_face_keys(keys, m->num_faces))
        qsort(keys, (size_t)m->num_faces, sizeof *keys, cmp_face_key);
    for (int64_t i = 0; i < m->num_faces && st == FM_OK; i++) {
        /* Within a run of equal hashes compare the actual vertex sets. */
        for (int64_t j = i + 1; j < m->num_faces && keys[j].hash == keys[i].hash; j++) {
            const int64_t f = keys[i].face, g = keys[j].face;
            const int64_t n = fm_model_face_size(m, f);
            if (fm_model_face_size(m, g) != n)
                continue;
            sorted_face(m, f, s1);
            sorted_face(m, g, s2);
            if (memcmp(s1, s2, (size_t)n * sizeof(int64_t)) != 0)
                continue;
            st = fm_fail(c->error, FM_ERR_DUPLICATE_FACE, g, f, s1[0], frag(c, g), -1,
                         "faces %lld and %lld (fragments %d and %d) have the same %lld vertices "
                         "(%lld, %lld, %lld%s)",
                         (long long)f, (long long)g, frag(c, f), frag(c, g), (long long)n,
                         (long long)s1[0], (long long)s1[1], (long long)s1[2],
                         n > 3 ? ", ..." : "");
            break;
        }
    }
done:
    free(keys);
    free(s1);
    return st;
}

typedef struct vertex_key {
    double x[3];
    int64_t v;
} vertex_key;

static int cmp_vertex_key(const void *a, const void *b)
{
    const vertex_key *p = a, *q = b;
    for (int i = 0; i < 3; i++)
        if (p->x[i] != q->x[i])
            return p->x[i] < q->x[i] ? -1 : 1;
    return (p->v > q->v) - (p->v < q->v);
}

/* Every vertex becomes a mesh vertex (unused ones too: they may be wells, sensors...),
 * so no two vertices may share coordinates, used by a face or not. */
static fm_status check_coincident(fm_check_ctx *c)
{
    const fm_model *m = c->m;
    const int64_t n = m->num_vertices;
    vertex_key *keys = malloc((size_t)(n + 1) * sizeof *keys);
    fm_status st = FM_OK;
    if (!keys)
        return no_memory(c, "coincident vertices");
    for (int64_t v = 0; v < n; v++) {
        memcpy(keys[v].x, X(c, v), sizeof keys[v].x);
        keys[v].v = v;
    }
    qsort(keys, (size_t)n, sizeof *keys, cmp_vertex_key);
    for (int64_t i = 1; i < n; i++) {
        const vertex_key *a = &keys[i - 1], *b = &keys[i];
        if (a->x[0] == b->x[0] && a->x[1] == b->x[1] && a->x[2] == b->x[2]) {
            st = fm_fail(c->error, FM_ERR_COINCIDENT_VERTICES, -1, -1, b->v, -1, -1,
                         "vertices %lld and %lld have the same coordinates (%.17g, %.17g, "
                         "%.17g); merge them so that faces share one vertex",
                         (long long)a->v, (long long)b->v, a->x[0], a->x[1], a->x[2]);
            break;
        }
    }
    free(keys);
    return st;
}

/* ------------------------------------------------------------------------------------
 * The entry point
 * ---------------------------------------------------------------------------------- */

fm_status fm_model_check(const fm_model *m, fm_predicates *p, int threads,
                         fm_model_triangles *out, fm_error *error)
{
    fm_error_clear(error);
    if (out)
        memset(out, 0, sizeof *out);
    if (!m)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no model (NULL)");
    if (m->num_faces == 0)
        return fm_fail(error, FM_ERR_EMPTY_MODEL, -1, -1, -1, -1, -1,
                       "the model has no faces (%lld vertices)", (long long)m->num_vertices);
    fm_check_ctx c = {.m = m, .p = p, .error = error, .threads = threads > 1 ? threads : 1};
    fm_model_triangles tri = {0};
    fm_model_edges edges = {0};
    int unlabelled = 0;
    fm_status st = check_finite(&c);
    if (st == FM_OK)
        st = check_indices(&c);
    if (st == FM_OK)
        st = check_repeated(&c);
    if (st == FM_OK)
        st = check_zero_area(&c);
    if (st == FM_OK)
        st = check_planar(&c);
    if (st == FM_OK)
        st = check_labels(&c, &unlabelled);
    if (st == FM_OK)
        st = check_duplicates(&c);
    if (st == FM_OK)
        st = check_coincident(&c);
    if (st == FM_OK)
        st = fm_model_triangulate(m, p, &tri, error);
    if (st == FM_OK)
        st = fm_check_intersections(&c, &tri);
    if (st == FM_OK)
        st = fm_model_edges_build(m, &edges, error);
    if (st == FM_OK)
        st = fm_check_closure(&c, &edges, unlabelled);
    if (st == FM_OK && !unlabelled)
        st = fm_check_fragment_pairs(&c);
    if (st == FM_OK && !unlabelled)
        st = fm_check_fragment_orientation(&c, &edges);
    if (st == FM_OK && !unlabelled)
        st = fm_check_region_orientation(&c, &edges);
    if (st == FM_OK && !unlabelled)
        st = fm_check_volumes(&c, &tri);
    fm_model_edges_free(&edges);
    if (st == FM_OK && out)
        *out = tri;
    else
        fm_model_triangles_free(&tri);
    return st;
}

fm_status fm_model_validate(const fm_model *m, fm_error *error)
{
    fm_predicates p;
    fm_predicates_init(&p);
    const fm_status st = fm_model_check(m, &p, fm_threads_resolve(0), NULL, error);
    fm_predicates_clear(&p);
    return st;
}
