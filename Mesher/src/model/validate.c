/*
 * validate.c -- fm_model_validate: every check a model must pass before meshing.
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

#include "model/model.h"
#include "model/octree.h"

typedef struct vctx {
    const fm_model *m;
    fm_predicates p;
    fm_error *error;
} vctx;

static const double *X(const vctx *c, int64_t v)
{
    return fm_model_vertex(c->m, v);
}

static int frag(const vctx *c, int64_t f)
{
    return (int)c->m->fragment[f];
}

static fm_status no_memory(vctx *c, const char *what)
{
    return fm_fail(c->error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                   "out of memory while checking %s", what);
}

/* ------------------------------------------------------------------------------------
 * Per-face and per-vertex checks
 * ---------------------------------------------------------------------------------- */

static fm_status check_finite(vctx *c)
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

static fm_status check_indices(vctx *c)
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

static fm_status repeated(vctx *c, int64_t f, int64_t v)
{
    return fm_fail(c->error, FM_ERR_REPEATED_VERTEX, f, -1, v, frag(c, f), -1,
                   "face %lld (fragment %d) uses vertex %lld more than once", (long long)f,
                   frag(c, f), (long long)v);
}

static fm_status check_repeated(vctx *c)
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
static int independent_triple(vctx *c, int64_t f, int64_t *jout, int64_t *kout)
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
        if (fm_dominant_axis(&c->p, a, X(c, v[j]), X(c, v[k])) >= 0) {
            *jout = j;
            *kout = k;
            return 1;
        }
    return 0;
}

static fm_status check_zero_area(vctx *c)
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

static fm_status check_planar(vctx *c)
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
            if (i == j || i == k || fm_orient3d(&c->p, a, b, d, X(c, v[i])) == 0)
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
static fm_status check_labels(vctx *c, int *unlabelled)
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

static fm_status check_duplicates(vctx *c)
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
static fm_status check_coincident(vctx *c)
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
 * The exact triangle-pair test
 * ---------------------------------------------------------------------------------- */

/* Whether x lies in the closed angle at v of the triangle (v, c, d) of orientation t
 * (its orient2d_axis sign), all coplanar: the angle is below 180°, so two half-plane
 * tests decide it. */
static int in_angle(fm_predicates *p, const double *v, const double *c, const double *d,
                    int t, const double *x, int axis)
{
    return fm_orient2d_axis(p, v, c, x, axis) * t >= 0 &&
           fm_orient2d_axis(p, v, x, d, axis) * t >= 0;
}

/* Whether triangle y lies strictly outside one edge line of triangle x (same plane). */
static int separated_by_edge_of(fm_predicates *p, const double *const x[3],
                                const double *const y[3], int axis)
{
    const int o = fm_orient2d_axis(p, x[0], x[1], x[2], axis);
    for (int i = 0; i < 3; i++) {
        int out = 1;
        for (int j = 0; j < 3 && out; j++)
            out = fm_orient2d_axis(p, x[i], x[(i + 1) % 3], y[j], axis) * o < 0;
        if (out)
            return 1;
    }
    return 0;
}

/* Coplanar closed triangles are disjoint exactly when a line through an edge of one
 * leaves the other strictly on its far side (separating axes of convex polygons). */
static int coplanar_disjoint_meet(fm_predicates *p, const double *const a[3],
                                  const double *const b[3])
{
    const int axis = fm_dominant_axis(p, a[0], a[1], a[2]);
    return !separated_by_edge_of(p, a, b, axis) && !separated_by_edge_of(p, b, a, axis);
}

static int same_strict_side(const int *o, int n)
{
    for (int i = 0; i < n; i++)
        if (o[i] == 0 || o[i] != o[0])
            return 0;
    return 1;
}

/* The exact orientations are the expensive part on planar patches (an exact zero always
 * takes the GMP path), so each is evaluated once and coplanarity, which is symmetric,
 * is established from one triangle's side only. */
int fm_triangles_intersect(fm_predicates *p, const double *const a[3], const int64_t ia[3],
                           const double *const b[3], const int64_t ib[3], int known_coplanar)
{
    int sa[3] = {-1, -1, -1}, sharedb[3] = {0, 0, 0}, k = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (ia[i] == ib[j]) {
                sa[i] = j;
                sharedb[j] = 1;
                k++;
            }
    if (k == 3)
        return 1;
    if (k == 2) {
        int x = 0, y = 0;
        while (sa[x] >= 0)
            x++;
        while (sharedb[y])
            y++;
        /* Off each other's plane they meet only in the shared edge; in one plane they
         * overlap exactly when they lie on the same side of it. */
        if (!known_coplanar && fm_orient3d(p, a[0], a[1], a[2], b[y]) != 0)
            return 0;
        const double *u = a[(x + 1) % 3], *w = a[(x + 2) % 3];
        const int axis = fm_dominant_axis(p, a[0], a[1], a[2]);
        return fm_orient2d_axis(p, u, w, a[x], axis) == fm_orient2d_axis(p, u, w, b[y], axis);
    }
    if (k == 1) {
        int i0 = 0;
        while (sa[i0] < 0)
            i0++;
        const int j0 = sa[i0];
        const double *v = a[i0];
        const double *a1 = a[(i0 + 1) % 3], *a2 = a[(i0 + 2) % 3];
        const double *b1 = b[(j0 + 1) % 3], *b2 = b[(j0 + 2) % 3];
        int oa[2] = {0, 0};
        if (!known_coplanar) {
            oa[0] = fm_orient3d(p, b[0], b[1], b[2], a1);
            oa[1] = fm_orient3d(p, b[0], b[1], b[2], a2);
        }
        if (oa[0] * oa[1] > 0)
            return 0; /* a meets the plane of b only at v */
        if (oa[0] == 0 && oa[1] == 0) {
            /* One plane: they overlap beyond v exactly when their angles at v overlap,
             * i.e. when a side of one angle lies in the other angle. */
            const int axis = fm_dominant_axis(p, a[0], a[1], a[2]);
            const int ta = fm_orient2d_axis(p, v, a1, a2, axis);
            const int tb = fm_orient2d_axis(p, v, b1, b2, axis);
            return in_angle(p, v, b1, b2, tb, a1, axis) || in_angle(p, v, b1, b2, tb, a2, axis) ||
                   in_angle(p, v, a1, a2, ta, b1, axis) || in_angle(p, v, a1, a2, ta, b2, axis);
        }
        const int ob[2] = {fm_orient3d(p, a[0], a[1], a[2], b1),
                           fm_orient3d(p, a[0], a[1], a[2], b2)};
        if (ob[0] * ob[1] > 0)
            return 0;
        /* Two planes through v: each triangle meets their common line in a segment from
         * v; the segments overlap exactly when the far end of the shorter one, which
         * lies on its opposite edge, lies in the other triangle. */
        return fm_segment_triangle(p, a1, a2, b[0], b[1], b[2]) != FM_ST_DISJOINT ||
               fm_segment_triangle(p, b1, b2, a[0], a[1], a[2]) != FM_ST_DISJOINT;
    }
    if (known_coplanar)
        return coplanar_disjoint_meet(p, a, b);
    int ob[3];
    for (int j = 0; j < 3; j++)
        ob[j] = fm_orient3d(p, a[0], a[1], a[2], b[j]);
    if (same_strict_side(ob, 3))
        return 0;
    if (ob[0] == 0 && ob[1] == 0 && ob[2] == 0)
        return coplanar_disjoint_meet(p, a, b);
    int oa[3];
    for (int i = 0; i < 3; i++)
        oa[i] = fm_orient3d(p, b[0], b[1], b[2], a[i]);
    if (same_strict_side(oa, 3))
        return 0;
    /* Two planes: the common part of two closed triangles, when not empty, has its ends
     * on edges, so some edge of one meets the other. */
    for (int i = 0; i < 3; i++) {
        if (fm_segment_triangle(p, a[i], a[(i + 1) % 3], b[0], b[1], b[2]) != FM_ST_DISJOINT)
            return 1;
        if (fm_segment_triangle(p, b[i], b[(i + 1) % 3], a[0], a[1], a[2]) != FM_ST_DISJOINT)
            return 1;
    }
    return 0;
}

/* ------------------------------------------------------------------------------------
 * Intersections
 * ---------------------------------------------------------------------------------- */

static void triangle_points(const vctx *c, const fm_model_triangles *t, int64_t i,
                            const double *out[3])
{
    for (int k = 0; k < 3; k++)
        out[k] = X(c, t->vertices[3 * i + k]);
}

typedef struct isect_ctx {
    vctx *c;
    const fm_model_triangles *tri;
    const int64_t *group; /* coplanar patch of each triangle */
    int64_t current, hit;
} isect_ctx;

static int64_t group_find(int64_t *parent, int64_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]]; /* path halving */
        x = parent[x];
    }
    return x;
}

/* One side of a triangle edge while grouping: the higher endpoint, the triangle, and
 * the triangle's vertex opposite the edge. */
typedef struct tri_edge {
    int64_t hi, tri, opposite;
} tri_edge;

static int cmp_tri_edge(const void *a, const void *b)
{
    const tri_edge *x = a, *y = b;
    if (x->hi != y->hi)
        return x->hi < y->hi ? -1 : 1;
    return (x->tri > y->tri) - (x->tri < y->tri);
}

/* Sorts group[i] so that triangles in one exactly coplanar patch (connected through
 * shared edges whose two triangles lie in one plane) get the same id. Coplanar
 * neighbours are the common case on CAD-like and box-like models, and knowing their
 * coplanarity combinatorially spares every pair of the patch the exact orientation
 * tests that end in an exact zero, i.e. in the slow GMP path. One exact test per
 * shared edge is spent here instead. */
static fm_status plane_groups(vctx *c, const fm_model_triangles *t, int64_t *group)
{
    const int64_t nv = c->m->num_vertices, ne = 3 * t->count;
    int64_t *start = calloc((size_t)nv + 2, sizeof(int64_t));
    tri_edge *rec = malloc((size_t)(ne + 1) * sizeof *rec);
    if (!start || !rec) {
        free(start);
        free(rec);
        return no_memory(c, "coplanar patches");
    }
    for (int64_t i = 0; i < t->count; i++) {
        group[i] = i;
        const int64_t *v = t->vertices + 3 * i;
        for (int k = 0; k < 3; k++) {
            const int64_t a = v[k], b = v[(k + 1) % 3];
            start[(a < b ? a : b) + 2]++;
        }
    }
    for (int64_t i = 0; i < nv; i++)
        start[i + 2] += start[i + 1];
    for (int64_t i = 0; i < t->count; i++) {
        const int64_t *v = t->vertices + 3 * i;
        for (int k = 0; k < 3; k++) {
            const int64_t a = v[k], b = v[(k + 1) % 3];
            rec[start[(a < b ? a : b) + 1]++] = (tri_edge){a < b ? b : a, i, v[(k + 2) % 3]};
        }
    }
    for (int64_t lo = 0; lo < nv; lo++) {
        tri_edge *r = rec + start[lo];
        const int64_t n = start[lo + 1] - start[lo];
        qsort(r, (size_t)n, sizeof *r, cmp_tri_edge);
        for (int64_t i = 0; i < n;) {
            int64_t j = i + 1;
            while (j < n && r[j].hi == r[i].hi)
                j++;
            const double *a[3];
            triangle_points(c, t, r[i].tri, a);
            for (int64_t k = i + 1; k < j; k++) {
                const int64_t gi = group_find(group, r[i].tri), gk = group_find(group, r[k].tri);
                if (gi != gk && fm_orient3d(&c->p, a[0], a[1], a[2], X(c, r[k].opposite)) == 0)
                    group[gk > gi ? gk : gi] = gk > gi ? gi : gk;
            }
            i = j;
        }
    }
    for (int64_t i = 0; i < t->count; i++)
        group[i] = group_find(group, i);
    free(start);
    free(rec);
    return FM_OK;
}

static int visit_candidate(void *user, int64_t j)
{
    isect_ctx *s = user;
    if (j <= s->current)
        return 0;
    const double *a[3], *b[3];
    triangle_points(s->c, s->tri, s->current, a);
    triangle_points(s->c, s->tri, j, b);
    if (fm_triangles_intersect(&s->c->p, a, s->tri->vertices + 3 * s->current, b,
                               s->tri->vertices + 3 * j, s->group[s->current] == s->group[j])) {
        s->hit = j;
        return 1;
    }
    return 0;
}

static const char *contact_words(fm_seg_tri r)
{
    switch (r) {
    case FM_ST_CROSS: return "crosses";
    case FM_ST_TOUCH_VERTEX: return "passes through a vertex of";
    case FM_ST_TOUCH_EDGE: return "touches an edge of";
    case FM_ST_ENDPOINT_IN: return "ends inside (a T-junction)";
    case FM_ST_COPLANAR: return "lies in the plane of and overlaps";
    default: return "meets";
    }
}

/* A point near where segment pq meets the plane of triangle t (for the message only). */
static void plane_point(const double *pp, const double *q, const double *const t[3],
                        double out[3])
{
    double u[3], w[3], n[3];
    for (int k = 0; k < 3; k++) {
        u[k] = t[1][k] - t[0][k];
        w[k] = t[2][k] - t[0][k];
    }
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    double dp = 0, dq = 0;
    for (int k = 0; k < 3; k++) {
        dp += n[k] * (pp[k] - t[0][k]);
        dq += n[k] * (q[k] - t[0][k]);
    }
    const double s = (dp != dq) ? dp / (dp - dq) : 0.5;
    const double tt = (s >= 0 && s <= 1) ? s : 0.5;
    for (int k = 0; k < 3; k++)
        out[k] = pp[k] + tt * (q[k] - pp[k]);
}

/* Reports the intersecting pair of triangles i < j with a witness edge. */
static fm_status report_intersection(vctx *c, const fm_model_triangles *t, int64_t i, int64_t j)
{
    const int64_t fi = t->face[i], fj = t->face[j];
    const int64_t *vi = t->vertices + 3 * i, *vj = t->vertices + 3 * j;
    const double *a[3], *b[3];
    triangle_points(c, t, i, a);
    triangle_points(c, t, j, b);
    char what[256];
    double at[3] = {a[0][0], a[0][1], a[0][2]};
    snprintf(what, sizeof what, "triangle (%lld, %lld, %lld) of face %lld overlaps triangle "
             "(%lld, %lld, %lld) of face %lld",
             (long long)vi[0], (long long)vi[1], (long long)vi[2], (long long)fi,
             (long long)vj[0], (long long)vj[1], (long long)vj[2], (long long)fj);
    /* Look for an edge of one triangle, not made of shared vertices only, whose contact
     * with the other is not merely a shared vertex. */
    for (int side = 0; side < 2; side++) {
        const int64_t *ve = side ? vj : vi, *vo = side ? vi : vj;
        const double *const *pe = side ? b : a, *const *po = side ? a : b;
        const int64_t fe = side ? fj : fi, fo = side ? fi : fj;
        for (int e = 0; e < 3; e++) {
            const int64_t p0 = ve[e], p1 = ve[(e + 1) % 3];
            int sh0 = 0, sh1 = 0;
            for (int k = 0; k < 3; k++) {
                sh0 |= vo[k] == p0;
                sh1 |= vo[k] == p1;
            }
            if (sh0 || sh1)
                continue;
            fm_seg_tri r = fm_segment_triangle(&c->p, pe[e], pe[(e + 1) % 3], po[0], po[1], po[2]);
            if (r == FM_ST_DISJOINT)
                continue;
            if (r == FM_ST_COPLANAR) {
                for (int k = 0; k < 3; k++)
                    at[k] = 0.5 * (pe[e][k] + pe[(e + 1) % 3][k]);
            } else {
                plane_point(pe[e], pe[(e + 1) % 3], po, at);
            }
            snprintf(what, sizeof what, "edge %lld-%lld of face %lld %s face %lld",
                     (long long)p0, (long long)p1, (long long)fe, contact_words(r),
                     (long long)fo);
            side = 2;
            break;
        }
    }
    if (fi == fj)
        return fm_fail(c->error, FM_ERR_INTERSECTING_FACES, fi, fj, -1, frag(c, fi), -1,
                       "face %lld (fragment %d) intersects itself: %s near (%.9g, %.9g, %.9g)",
                       (long long)fi, frag(c, fi), what, at[0], at[1], at[2]);
    return fm_fail(c->error, FM_ERR_INTERSECTING_FACES, fi, fj, -1, frag(c, fi), -1,
                   "faces %lld and %lld (fragments %d and %d) intersect: %s near (%.9g, %.9g, "
                   "%.9g)",
                   (long long)fi, (long long)fj, frag(c, fi), frag(c, fj), what, at[0], at[1],
                   at[2]);
}

/* An unused vertex (a well, a sensor) becomes a mesh vertex; on an input face or edge it
 * would have to split that face, which the model does not say: it must be a corner of the
 * face's polygon instead. */
typedef struct {
    vctx *c;
    const fm_model_triangles *tri;
    const double *p;
    int64_t hit;
} point_ctx;

static int point_on_triangle(void *user, int64_t j)
{
    point_ctx *s = user;
    const double *a[3];
    triangle_points(s->c, s->tri, j, a);
    if (fm_orient3d(&s->c->p, a[0], a[1], a[2], s->p) != 0)
        return 0;
    const int axis = fm_dominant_axis(&s->c->p, a[0], a[1], a[2]);
    if (axis < 0)
        return 0;
    const int o = fm_orient2d_axis(&s->c->p, a[0], a[1], a[2], axis);
    for (int k = 0; k < 3; k++)
        if (fm_orient2d_axis(&s->c->p, a[k], a[(k + 1) % 3], s->p, axis) == -o)
            return 0;
    s->hit = j;
    return 1;
}

static fm_status check_unused_on_faces(vctx *c, const fm_model_triangles *t, fm_octree *tree)
{
    const fm_model *m = c->m;
    uint8_t *used = calloc((size_t)(m->num_vertices ? m->num_vertices : 1), 1);
    if (!used)
        return no_memory(c, "unused vertices");
    for (int64_t i = 0; i < 3 * t->count; i++)
        used[t->vertices[i]] = 1;
    fm_status st = FM_OK;
    for (int64_t v = 0; v < m->num_vertices && st == FM_OK; v++) {
        if (used[v])
            continue;
        const double *x = X(c, v);
        point_ctx s = {.c = c, .tri = t, .p = x, .hit = -1};
        if (fm_octree_query(tree, x, x, point_on_triangle, &s)) {
            const int64_t f = t->face[s.hit];
            st = fm_fail(c->error, FM_ERR_INTERSECTING_FACES, f, -1, v, frag(c, f), -1,
                         "vertex %lld at (%.17g, %.17g, %.17g) is used by no face but lies on "
                         "face %lld of fragment %d (inside or on its boundary): a vertex on a "
                         "face must be a corner of that face's polygon",
                         (long long)v, x[0], x[1], x[2], (long long)f, frag(c, f));
        }
    }
    free(used);
    return st;
}

static fm_status check_intersections(vctx *c, const fm_model_triangles *t)
{
    double *boxes = malloc((size_t)(6 * t->count + 1) * sizeof(double));
    if (!boxes)
        return no_memory(c, "intersections");
    for (int64_t i = 0; i < t->count; i++) {
        double *box = boxes + 6 * i;
        const double *x = X(c, t->vertices[3 * i]);
        for (int k = 0; k < 3; k++)
            box[k] = box[3 + k] = x[k];
        for (int v = 1; v < 3; v++) {
            x = X(c, t->vertices[3 * i + v]);
            for (int k = 0; k < 3; k++) {
                box[k] = fmin(box[k], x[k]);
                box[3 + k] = fmax(box[3 + k], x[k]);
            }
        }
    }
    int64_t *group = malloc((size_t)(t->count + 1) * sizeof(int64_t));
    if (!group) {
        free(boxes);
        return no_memory(c, "intersections");
    }
    fm_status st = plane_groups(c, t, group);
    if (st != FM_OK) {
        free(boxes);
        free(group);
        return st;
    }
    fm_octree *tree = NULL;
    st = fm_octree_build(boxes, t->count, FM_OCTREE_LEAF_SIZE, FM_OCTREE_MAX_DEPTH, &tree);
    if (st != FM_OK) {
        free(boxes);
        free(group);
        return no_memory(c, "intersections (octree)");
    }
    isect_ctx s = {.c = c, .tri = t, .group = group, .hit = -1};
    for (int64_t i = 0; i < t->count; i++) {
        s.current = i;
        if (fm_octree_query(tree, boxes + 6 * i, boxes + 6 * i + 3, visit_candidate, &s)) {
            st = report_intersection(c, t, i, s.hit);
            break;
        }
    }
    if (st == FM_OK)
        st = check_unused_on_faces(c, t, tree);
    fm_octree_free(tree);
    free(boxes);
    free(group);
    return st;
}

/* ------------------------------------------------------------------------------------
 * Closure and orientation of region boundaries
 * ---------------------------------------------------------------------------------- */

/* What one region sees of one edge: how often its boundary uses it, the balance of
 * directions once every face is turned to face out of the region, and a face. */
typedef struct region_use {
    int32_t region;
    int64_t count, balance, face;
} region_use;

/* Gathers, for edge e, the per-region uses of the labelled model into r (capacity at
 * least twice the edge's uses). Dangling faces are skipped: counted from both sides
 * they add nothing to the count's parity nor to the balance. */
static int64_t edge_region_uses(const fm_model *m, const fm_model_edges *e, int64_t edge,
                                region_use *r)
{
    int64_t nr = 0;
    for (int64_t u = e->use_offsets[edge]; u < e->use_offsets[edge + 1]; u++) {
        const int64_t f = e->use_faces[u];
        const int32_t rp = m->region_positive[f], rn = m->region_negative[f];
        if (rp == rn)
            continue;
        /* The normal points to rp: as seen from rn it already faces out, as seen from
         * rp it must be reversed. */
        const int32_t side_region[2] = {rn, rp};
        const int side_dir[2] = {e->use_direction[u], -e->use_direction[u]};
        for (int s = 0; s < 2; s++) {
            if (side_region[s] < 0)
                continue;
            int64_t k = 0;
            while (k < nr && r[k].region != side_region[s])
                k++;
            if (k == nr)
                r[nr++] = (region_use){side_region[s], 0, 0, f};
            r[k].count++;
            r[k].balance += side_dir[s];
        }
    }
    return nr;
}

static int64_t max_uses(const fm_model_edges *e)
{
    int64_t mu = 1;
    for (int64_t i = 0; i < e->count; i++)
        if (e->use_offsets[i + 1] - e->use_offsets[i] > mu)
            mu = e->use_offsets[i + 1] - e->use_offsets[i];
    return mu;
}

static fm_status open_edge(vctx *c, const fm_model_edges *e, int64_t edge, int64_t region,
                           int64_t count, int64_t face)
{
    const int64_t a = e->vertices[2 * edge], b = e->vertices[2 * edge + 1];
    const double *pa = X(c, a), *pb = X(c, b);
    char who[64];
    if (region >= 0)
        snprintf(who, sizeof who, "region %lld is not closed: its boundary", (long long)region);
    else
        snprintf(who, sizeof who, "the unlabelled model is not closed: it");
    return fm_fail(c->error, FM_ERR_OPEN_REGION, face, -1, a, frag(c, face), region,
                   "%s uses edge %lld-%lld (vertex %lld at (%.17g, %.17g, %.17g), vertex %lld at "
                   "(%.17g, %.17g, %.17g)) %lld time%s, an odd number (face %lld of fragment %d "
                   "is one of them): a face is missing or a hole is there",
                   who, (long long)a, (long long)b, (long long)a, pa[0], pa[1], pa[2],
                   (long long)b, pb[0], pb[1], pb[2], (long long)count, count == 1 ? "" : "s",
                   (long long)face, frag(c, face));
}

static fm_status check_closure(vctx *c, const fm_model_edges *e, int unlabelled)
{
    /* Unlabelled: the regions are whatever the faces enclose, found by flood fill. An
     * edge may then be used by any number of faces but one (3 where two boxes share a
     * face): an edge of one face only is a hole in the surface (a fault needs labels). */
    if (unlabelled) {
        for (int64_t i = 0; i < e->count; i++) {
            const int64_t n = e->use_offsets[i + 1] - e->use_offsets[i];
            if (n == 1)
                return open_edge(c, e, i, -1, n, e->use_faces[e->use_offsets[i]]);
        }
        return FM_OK;
    }
    region_use *r = malloc((size_t)(2 * max_uses(e)) * sizeof *r);
    if (!r)
        return no_memory(c, "region closure");
    fm_status st = FM_OK;
    for (int64_t i = 0; i < e->count && st == FM_OK; i++) {
        const int64_t nr = edge_region_uses(c->m, e, i, r);
        for (int64_t k = 0; k < nr; k++)
            if (r[k].count % 2) {
                st = open_edge(c, e, i, r[k].region, r[k].count, r[k].face);
                break;
            }
    }
    free(r);
    return st;
}

typedef struct frag_key {
    int32_t fragment;
    int64_t face;
} frag_key;

static int cmp_frag_key(const void *a, const void *b)
{
    const frag_key *x = a, *y = b;
    if (x->fragment != y->fragment)
        return x->fragment < y->fragment ? -1 : 1;
    return (x->face > y->face) - (x->face < y->face);
}

static fm_status check_fragment_pairs(vctx *c)
{
    const fm_model *m = c->m;
    frag_key *k = malloc((size_t)m->num_faces * sizeof *k);
    if (!k)
        return no_memory(c, "fragment labels");
    for (int64_t f = 0; f < m->num_faces; f++)
        k[f] = (frag_key){m->fragment[f], f};
    qsort(k, (size_t)m->num_faces, sizeof *k, cmp_frag_key);
    fm_status st = FM_OK;
    int64_t first = 0;
    for (int64_t i = 1; i < m->num_faces; i++) {
        if (k[i].fragment != k[i - 1].fragment) {
            first = i;
            continue;
        }
        const int64_t f0 = k[first].face, f = k[i].face;
        if (m->region_positive[f] == m->region_positive[f0] &&
            m->region_negative[f] == m->region_negative[f0])
            continue;
        st = fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, f, f0, -1, frag(c, f), -1,
                     "face %lld of fragment %d has regions (positive %d, negative %d) but face "
                     "%lld of the same fragment has (%d, %d): every face of a fragment carries "
                     "the same pair",
                     (long long)f, frag(c, f), (int)m->region_positive[f],
                     (int)m->region_negative[f], (long long)f0, (int)m->region_positive[f0],
                     (int)m->region_negative[f0]);
        break;
    }
    free(k);
    return st;
}

static fm_status check_fragment_orientation(vctx *c, const fm_model_edges *e)
{
    const fm_model *m = c->m;
    for (int64_t i = 0; i < e->count; i++) {
        const int64_t u0 = e->use_offsets[i], u1 = e->use_offsets[i + 1];
        for (int64_t u = u0; u < u1; u++) {
            const int64_t f = e->use_faces[u];
            /* Only a fragment that uses the edge exactly twice (a manifold seam inside the
             * fragment) has a defined coherent orientation there. */
            int64_t same = 0, other = -1;
            for (int64_t w = u0; w < u1; w++)
                if (w != u && m->fragment[e->use_faces[w]] == m->fragment[f]) {
                    same++;
                    other = w;
                }
            if (same != 1 || other < u || e->use_direction[other] != e->use_direction[u])
                continue;
            const int64_t g = e->use_faces[other];
            const int64_t a = e->vertices[2 * i + (e->use_direction[u] > 0 ? 0 : 1)];
            const int64_t b = e->vertices[2 * i + (e->use_direction[u] > 0 ? 1 : 0)];
            return fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, f, g, a, frag(c, f), -1,
                           "faces %lld and %lld of fragment %d are oriented inconsistently: both "
                           "run along edge %lld -> %lld in the same direction, so their normals "
                           "(and region sides) disagree",
                           (long long)f, (long long)g, frag(c, f), (long long)a, (long long)b);
        }
    }
    return FM_OK;
}

static fm_status check_region_orientation(vctx *c, const fm_model_edges *e)
{
    region_use *r = malloc((size_t)(2 * max_uses(e)) * sizeof *r);
    if (!r)
        return no_memory(c, "region orientation");
    fm_status st = FM_OK;
    for (int64_t i = 0; i < e->count && st == FM_OK; i++) {
        const int64_t nr = edge_region_uses(c->m, e, i, r);
        for (int64_t k = 0; k < nr; k++) {
            if (r[k].balance == 0)
                continue;
            const int64_t a = e->vertices[2 * i], b = e->vertices[2 * i + 1];
            const int64_t fwd = (r[k].count + r[k].balance) / 2, back = r[k].count - fwd;
            const double *pa = X(c, a);
            st = fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, r[k].face, -1, a,
                         frag(c, r[k].face), r[k].region,
                         "the labels of region %d contradict each other at edge %lld-%lld (vertex "
                         "%lld at (%.17g, %.17g, %.17g)): turned to face out of the region, its "
                         "boundary runs %lld time%s %lld -> %lld and %lld time%s back; a face "
                         "there (e.g. face %lld of fragment %d) has its regions on the wrong sides",
                         (int)r[k].region, (long long)a, (long long)b, (long long)a, pa[0], pa[1],
                         pa[2], (long long)fwd, fwd == 1 ? "" : "s", (long long)a, (long long)b,
                         (long long)back, back == 1 ? "" : "s", (long long)r[k].face,
                         frag(c, r[k].face));
            break;
        }
    }
    free(r);
    return st;
}

static int cmp_i32(const void *a, const void *b)
{
    const int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

static int64_t region_slot(const int32_t *ids, int64_t n, int32_t r)
{
    int64_t lo = 0, hi = n;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (ids[mid] < r)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* Adds x to the compensated sum (s, comp) (Neumaier), so that the volume of a small
 * region inside a large model is not lost to cancellation. */
static void add_compensated(double *s, double *comp, double x)
{
    const double t = *s + x;
    if (fabs(*s) >= fabs(x))
        *comp += (*s - t) + x;
    else
        *comp += (x - t) + *s;
    *s = t;
}

static fm_status check_volumes(vctx *c, const fm_model_triangles *t)
{
    const fm_model *m = c->m;
    int32_t *ids = malloc((size_t)(2 * m->num_faces) * sizeof(int32_t));
    double *vol = NULL;
    int64_t *bounding = NULL;
    fm_status st = FM_OK;
    if (!ids) {
        st = no_memory(c, "region volumes");
        goto done;
    }
    int64_t n = 0;
    for (int64_t f = 0; f < m->num_faces; f++) {
        if (m->region_positive[f] >= 0)
            ids[n++] = m->region_positive[f];
        if (m->region_negative[f] >= 0)
            ids[n++] = m->region_negative[f];
    }
    qsort(ids, (size_t)n, sizeof(int32_t), cmp_i32);
    int64_t nr = 0;
    for (int64_t i = 0; i < n; i++)
        if (i == 0 || ids[i] != ids[i - 1])
            ids[nr++] = ids[i];
    vol = calloc((size_t)(2 * nr + 1), sizeof(double));
    bounding = malloc((size_t)(nr + 1) * sizeof(int64_t));
    if (!vol || !bounding) {
        st = no_memory(c, "region volumes");
        goto done;
    }
    for (int64_t r = 0; r < nr; r++)
        bounding[r] = -1;
    /* Centre the coordinates on the bounding box for accuracy; the exact sum does not
     * depend on the translation because every region boundary is closed. */
    double lo[3], hi[3], centre[3];
    for (int k = 0; k < 3; k++) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (int64_t i = 0; i < m->num_face_vertices; i++) {
        const double *x = X(c, m->face_vertices[i]);
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], x[k]);
            hi[k] = fmax(hi[k], x[k]);
        }
    }
    double extent = 0;
    for (int k = 0; k < 3; k++) {
        centre[k] = 0.5 * lo[k] + 0.5 * hi[k];
        extent = fmax(extent, hi[k] - lo[k]);
    }
    /* Scale by a power of two (exact) so that the model's extent is about 1: the cubes of
     * coordinates of 1e300 would overflow and those of 1e-300 underflow. */
    int scale_exp = 0;
    if (extent > 0 && isfinite(extent))
        frexp(extent, &scale_exp);
    for (int64_t i = 0; i < t->count; i++) {
        const int64_t f = t->face[i];
        const int32_t rp = m->region_positive[f], rn = m->region_negative[f];
        if (rp == rn)
            continue;
        double q[3][3];
        for (int v = 0; v < 3; v++)
            for (int k = 0; k < 3; k++)
                q[v][k] = ldexp(X(c, t->vertices[3 * i + v])[k] - centre[k], -scale_exp);
        const double det = q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1]) +
                           q[0][1] * (q[1][2] * q[2][0] - q[1][0] * q[2][2]) +
                           q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]);
        if (rn >= 0) {
            const int64_t s = region_slot(ids, nr, rn);
            add_compensated(&vol[2 * s], &vol[2 * s + 1], det / 6.0);
            if (bounding[s] < 0)
                bounding[s] = f;
        }
        if (rp >= 0) {
            const int64_t s = region_slot(ids, nr, rp);
            add_compensated(&vol[2 * s], &vol[2 * s + 1], -det / 6.0);
            if (bounding[s] < 0)
                bounding[s] = f;
        }
    }
    for (int64_t s = 0; s < nr; s++) {
        const double v = vol[2 * s] + vol[2 * s + 1];
        if (bounding[s] < 0) {
            st = fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, -1, -1, -1, -1, ids[s],
                         "region %d is bounded by no face: it appears only on dangling faces "
                         "(the same region on both sides), so it encloses no volume",
                         (int)ids[s]);
            break;
        }
        if (v <= 0) {
            const int64_t f = bounding[s];
            st = fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, f, -1, -1, frag(c, f), ids[s],
                         "region %d has volume %.9g <= 0 by the divergence theorem: its labels "
                         "are on the wrong sides (the normal of a face points to RegionPositive; "
                         "e.g. face %lld of fragment %d names region %d on its %s side)",
                         (int)ids[s], ldexp(v, 3 * scale_exp), (long long)f, frag(c, f),
                         (int)ids[s],
                         m->region_positive[f] == ids[s] ? "positive" : "negative");
            break;
        }
    }
done:
    free(ids);
    free(vol);
    free(bounding);
    return st;
}

/* ------------------------------------------------------------------------------------
 * The entry point
 * ---------------------------------------------------------------------------------- */

fm_status fm_model_validate(const fm_model *m, fm_error *error)
{
    fm_error_clear(error);
    if (!m)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no model (NULL)");
    if (m->num_faces == 0)
        return fm_fail(error, FM_ERR_EMPTY_MODEL, -1, -1, -1, -1, -1,
                       "the model has no faces (%lld vertices)", (long long)m->num_vertices);
    vctx c = {.m = m, .error = error};
    fm_predicates_init(&c.p);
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
        st = fm_model_triangulate(m, &c.p, &tri, error);
    if (st == FM_OK)
        st = check_intersections(&c, &tri);
    if (st == FM_OK)
        st = fm_model_edges_build(m, &edges, error);
    if (st == FM_OK)
        st = check_closure(&c, &edges, unlabelled);
    if (st == FM_OK && !unlabelled)
        st = check_fragment_pairs(&c);
    if (st == FM_OK && !unlabelled)
        st = check_fragment_orientation(&c, &edges);
    if (st == FM_OK && !unlabelled)
        st = check_region_orientation(&c, &edges);
    if (st == FM_OK && !unlabelled)
        st = check_volumes(&c, &tri);
    fm_model_triangles_free(&tri);
    fm_model_edges_free(&edges);
    fm_predicates_clear(&c.p);
    return st;
}
