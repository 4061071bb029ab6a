/*
 * model.c -- building a fragment model, its triangulation and its unique edges.
 */
#include <stdlib.h>
#include <string.h>

#include "model/model.h"

/* ------------------------------------------------------------------------------------
 * Builder
 * ---------------------------------------------------------------------------------- */

fm_status fm_model_create(fm_model **out)
{
    if (!out)
        return FM_ERR_ARGUMENT;
    *out = NULL;
    fm_model *m = calloc(1, sizeof *m);
    if (!m)
        return FM_ERR_MEMORY;
    m->face_offsets = malloc(sizeof *m->face_offsets);
    if (!m->face_offsets) {
        free(m);
        return FM_ERR_MEMORY;
    }
    m->face_offsets[0] = 0;
    *out = m;
    return FM_OK;
}

void fm_model_free(fm_model *m)
{
    if (!m)
        return;
    free(m->xyz);
    free(m->face_offsets);
    free(m->fragment);
    free(m->region_positive);
    free(m->region_negative);
    free(m->face_vertices);
    free(m);
}

fm_status fm_model_add_vertices(fm_model *m, const double *xyz, int64_t n)
{
    if (!m || n < 0 || (n > 0 && !xyz))
        return FM_ERR_ARGUMENT;
    if (n == 0)
        return FM_OK;
    if (n > INT64_MAX / 3 - m->num_vertices)
        return FM_ERR_MEMORY;
    int64_t cap3 = 3 * m->cap_vertices;
    if (!fm_grow((void **)&m->xyz, &cap3, 3 * (m->num_vertices + n), sizeof(double)))
        return FM_ERR_MEMORY;
    m->cap_vertices = cap3 / 3;
    memcpy(m->xyz + 3 * m->num_vertices, xyz, (size_t)(3 * n) * sizeof(double));
    m->num_vertices += n;
    return FM_OK;
}

fm_status fm_model_add_face(fm_model *m, const int64_t *vertices, int count, int32_t fragment,
                            int32_t region_positive, int32_t region_negative)
{
    if (!m || !vertices || count < 3 || fragment < 0)
        return FM_ERR_ARGUMENT;
    const int64_t nf = m->num_faces;
    int64_t cap = m->cap_faces;
    /* The four per-face arrays share one capacity: grow each to the same size. */
    if (nf + 1 > cap) {
        int64_t c = cap;
        if (!fm_grow((void **)&m->fragment, &c, nf + 1, sizeof(int32_t)))
            return FM_ERR_MEMORY;
        c = cap;
        if (!fm_grow((void **)&m->region_positive, &c, nf + 1, sizeof(int32_t)))
            return FM_ERR_MEMORY;
        c = cap;
        if (!fm_grow((void **)&m->region_negative, &c, nf + 1, sizeof(int32_t)))
            return FM_ERR_MEMORY;
        int64_t c2 = cap + 1;
        if (!fm_grow((void **)&m->face_offsets, &c2, c + 1, sizeof(int64_t)))
            return FM_ERR_MEMORY;
        m->cap_faces = c;
    }
    if (!fm_grow((void **)&m->face_vertices, &m->cap_face_vertices, m->num_face_vertices + count,
              sizeof(int64_t)))
        return FM_ERR_MEMORY;
    memcpy(m->face_vertices + m->num_face_vertices, vertices, (size_t)count * sizeof(int64_t));
    m->num_face_vertices += count;
    m->fragment[nf] = fragment;
    m->region_positive[nf] = region_positive;
    m->region_negative[nf] = region_negative;
    m->face_offsets[nf + 1] = m->num_face_vertices;
    m->num_faces = nf + 1;
    return FM_OK;
}

int64_t fm_model_num_vertices(const fm_model *m)
{
    return m ? m->num_vertices : 0;
}

int64_t fm_model_num_faces(const fm_model *m)
{
    return m ? m->num_faces : 0;
}

/* ------------------------------------------------------------------------------------
 * Triangulation
 * ---------------------------------------------------------------------------------- */

void fm_model_triangles_free(fm_model_triangles *t)
{
    if (!t)
        return;
    free(t->vertices);
    free(t->face);
    t->vertices = t->face = NULL;
    t->count = 0;
}

/* Projected coordinates used for the lexicographic minimum (the same pair of
 * coordinates as orient2d_axis). */
static int lex_less(const double *a, const double *b, int axis)
{
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    return a[i] < b[i] || (a[i] == b[i] && a[j] < b[j]);
}

/* Ear clipping state of one polygon: a circular doubly linked list over local indices. */
typedef struct ear_state {
    const fm_model *m;
    const int64_t *v; /* the polygon's vertex ids */
    int64_t *next, *prev;
    unsigned char *ear;
    int axis, sign;   /* projection axis and the polygon's orientation in it */
} ear_state;

static const double *ear_point(const ear_state *s, int64_t i)
{
    return fm_model_vertex(s->m, s->v[i]);
}

/* Vertex i is an ear when its corner is strictly convex and no other remaining vertex
 * lies in the closed triangle (prev, i, next): a vertex on the cutting diagonal would
 * otherwise become a T-junction of the triangulation. */
static int is_ear(fm_predicates *p, const ear_state *s, int64_t i)
{
    const int64_t a = s->prev[i], c = s->next[i];
    const double *pa = ear_point(s, a), *pb = ear_point(s, i), *pc = ear_point(s, c);
    if (fm_orient2d_axis(p, pa, pb, pc, s->axis) * s->sign <= 0)
        return 0;
    for (int64_t w = s->next[c]; w != a; w = s->next[w]) {
        const double *pw = ear_point(s, w);
        if (fm_orient2d_axis(p, pa, pb, pw, s->axis) * s->sign >= 0 &&
            fm_orient2d_axis(p, pb, pc, pw, s->axis) * s->sign >= 0 &&
            fm_orient2d_axis(p, pc, pa, pw, s->axis) * s->sign >= 0)
            return 0;
    }
    return 1;
}

/* Finds three vertices of face f that are not collinear; returns an axis along which
 * their plane projects non-degenerately, or -1 when every vertex is collinear. */
static int polygon_axis(fm_predicates *p, const fm_model *m, int64_t f)
{
    const int64_t n = fm_model_face_size(m, f);
    const int64_t *v = fm_model_face_vertices(m, f);
    const double *a = fm_model_vertex(m, v[0]);
    int64_t j = 1;
    while (j < n) {
        const double *b = fm_model_vertex(m, v[j]);
        if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2])
            break;
        j++;
    }
    for (int64_t k = j + 1; k < n; k++) {
        int axis = fm_dominant_axis(p, a, fm_model_vertex(m, v[j]), fm_model_vertex(m, v[k]));
        if (axis >= 0)
            return axis;
    }
    return -1;
}

static fm_status not_simple(const fm_model *m, int64_t f, fm_error *error)
{
    return fm_fail(error, FM_ERR_INTERSECTING_FACES, f, f, -1, m->fragment[f], -1,
                   "face %lld (fragment %d) is not a simple polygon: its %lld vertices cannot "
                   "be cut into triangles without the polygon crossing or touching itself",
                   (long long)f, (int)m->fragment[f], (long long)fm_model_face_size(m, f));
}

/* Ear-clips polygon f (n > 3) and appends its n - 2 triangles at tv/tf. */
static fm_status clip_polygon(fm_predicates *p, const fm_model *m, int64_t f, int64_t *tv,
                              int64_t *tf, ear_state *s, fm_error *error)
{
    const int64_t n = fm_model_face_size(m, f);
    s->v = fm_model_face_vertices(m, f);
    s->axis = polygon_axis(p, m, f);
    if (s->axis < 0)
        return fm_fail(error, FM_ERR_ZERO_AREA, f, -1, -1, m->fragment[f], -1,
                       "face %lld (fragment %d) has zero area: its vertices are collinear",
                       (long long)f, (int)m->fragment[f]);
    int64_t low = 0;
    for (int64_t i = 0; i < n; i++) {
        s->next[i] = (i + 1) % n;
        s->prev[i] = (i + n - 1) % n;
        if (lex_less(ear_point(s, i), ear_point(s, low), s->axis))
            low = i;
    }
    /* The lexicographically lowest vertex of a simple polygon is a strictly convex
     * corner, so its turn gives the polygon's orientation in the projection. */
    s->sign = fm_orient2d_axis(p, ear_point(s, s->prev[low]), ear_point(s, low),
                               ear_point(s, s->next[low]), s->axis);
    if (s->sign == 0)
        return not_simple(m, f, error);
    for (int64_t i = 0; i < n; i++)
        s->ear[i] = (unsigned char)is_ear(p, s, i);
    int64_t remaining = n, cur = 0, out = 0;
    while (remaining > 3) {
        int64_t tried = 0;
        while (!s->ear[cur] && tried < remaining) {
            cur = s->next[cur];
            tried++;
        }
        if (!s->ear[cur])
            return not_simple(m, f, error);
        const int64_t a = s->prev[cur], c = s->next[cur];
        tv[3 * out] = s->v[a];
        tv[3 * out + 1] = s->v[cur];
        tv[3 * out + 2] = s->v[c];
        tf[out++] = f;
        s->next[a] = c;
        s->prev[c] = a;
        remaining--;
        s->ear[a] = (unsigned char)is_ear(p, s, a);
        s->ear[c] = (unsigned char)is_ear(p, s, c);
        cur = c;
    }
    const int64_t a = s->prev[cur], c = s->next[cur];
    if (fm_orient2d_axis(p, ear_point(s, a), ear_point(s, cur), ear_point(s, c), s->axis) *
            s->sign <= 0)
        return not_simple(m, f, error);
    tv[3 * out] = s->v[a];
    tv[3 * out + 1] = s->v[cur];
    tv[3 * out + 2] = s->v[c];
    tf[out] = f;
    return FM_OK;
}

fm_status fm_model_triangulate(const fm_model *m, fm_predicates *p, fm_model_triangles *out,
                               fm_error *error)
{
    if (!out)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no output triangles");
    out->count = 0;
    out->vertices = out->face = NULL;
    if (!m || !p)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no model to triangulate");
    int64_t total = 0, largest = 0;
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int64_t n = fm_model_face_size(m, f);
        total += n - 2;
        if (n > largest)
            largest = n;
    }
    out->vertices = malloc((size_t)(3 * total + 1) * sizeof(int64_t));
    out->face = malloc((size_t)(total + 1) * sizeof(int64_t));
    ear_state s = {.m = m};
    if (largest > 3) {
        s.next = malloc((size_t)largest * sizeof(int64_t));
        s.prev = malloc((size_t)largest * sizeof(int64_t));
        s.ear = malloc((size_t)largest);
    }
    fm_status st = FM_OK;
    if (!out->vertices || !out->face || (largest > 3 && (!s.next || !s.prev || !s.ear))) {
        st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                     "out of memory triangulating %lld faces", (long long)m->num_faces);
        goto done;
    }
    int64_t t = 0;
    for (int64_t f = 0; f < m->num_faces && st == FM_OK; f++) {
        const int64_t n = fm_model_face_size(m, f);
        if (n == 3) {
            memcpy(out->vertices + 3 * t, fm_model_face_vertices(m, f), 3 * sizeof(int64_t));
            out->face[t] = f;
        } else {
            st = clip_polygon(p, m, f, out->vertices + 3 * t, out->face + t, &s, error);
        }
        t += n - 2;
    }
    if (st == FM_OK)
        out->count = total;
done:
    free(s.next);
    free(s.prev);
    free(s.ear);
    if (st != FM_OK)
        fm_model_triangles_free(out);
    return st;
}

/* ------------------------------------------------------------------------------------
 * Unique edges
 * ---------------------------------------------------------------------------------- */

void fm_model_edges_free(fm_model_edges *e)
{
    if (!e)
        return;
    free(e->vertices);
    free(e->use_offsets);
    free(e->use_faces);
    free(e->use_direction);
    memset(e, 0, sizeof *e);
}

/* One use of an edge while sorting: the other endpoint, the face, the direction. */
typedef struct edge_use {
    int64_t hi, face;
    int8_t dir;
} edge_use;

static int use_less(const edge_use *a, const edge_use *b)
{
    return a->hi < b->hi || (a->hi == b->hi && a->face < b->face);
}

fm_status fm_model_edges_build(const fm_model *m, fm_model_edges *out, fm_error *error)
{
    if (!out)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no output edges");
    memset(out, 0, sizeof *out);
    if (!m)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no model");
    const int64_t nv = m->num_vertices, nu = m->num_face_vertices;
    /* Bucket the uses by their lower endpoint (a counting sort), then sort each bucket,
     * which holds about a vertex's valence of uses, by insertion. */
    int64_t *start = calloc((size_t)nv + 2, sizeof(int64_t));
    edge_use *uses = malloc((size_t)(nu + 1) * sizeof(edge_use));
    fm_status st = FM_OK;
    if (!start || !uses) {
        st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory collecting edges");
        goto done;
    }
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int64_t n = fm_model_face_size(m, f);
        const int64_t *v = fm_model_face_vertices(m, f);
        for (int64_t i = 0; i < n; i++) {
            int64_t a = v[i], b = v[(i + 1) % n];
            start[(a < b ? a : b) + 2]++;
        }
    }
    for (int64_t i = 0; i < nv; i++)
        start[i + 2] += start[i + 1];
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int64_t n = fm_model_face_size(m, f);
        const int64_t *v = fm_model_face_vertices(m, f);
        for (int64_t i = 0; i < n; i++) {
            int64_t a = v[i], b = v[(i + 1) % n];
            int64_t lo = a < b ? a : b;
            edge_use u = {a < b ? b : a, f, (int8_t)(a < b ? 1 : -1)};
            uses[start[lo + 1]++] = u;
        }
    }
    /* start[lo] .. start[lo+1] is now bucket lo. */
    int64_t unique = 0;
    for (int64_t lo = 0; lo < nv; lo++) {
        for (int64_t i = start[lo] + 1; i < start[lo + 1]; i++) {
            edge_use u = uses[i];
            int64_t j = i;
            while (j > start[lo] && use_less(&u, &uses[j - 1])) {
                uses[j] = uses[j - 1];
                j--;
            }
            uses[j] = u;
        }
        for (int64_t i = start[lo]; i < start[lo + 1]; i++)
            if (i == start[lo] || uses[i].hi != uses[i - 1].hi)
                unique++;
    }
    out->vertices = malloc((size_t)(2 * unique + 1) * sizeof(int64_t));
    out->use_offsets = malloc((size_t)(unique + 1) * sizeof(int64_t));
    out->use_faces = malloc((size_t)(nu + 1) * sizeof(int64_t));
    out->use_direction = malloc((size_t)nu + 1);
    if (!out->vertices || !out->use_offsets || !out->use_faces || !out->use_direction) {
        st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory collecting edges");
        goto done;
    }
    int64_t e = 0;
    for (int64_t lo = 0; lo < nv; lo++)
        for (int64_t i = start[lo]; i < start[lo + 1]; i++) {
            if (i == start[lo] || uses[i].hi != uses[i - 1].hi) {
                out->vertices[2 * e] = lo;
                out->vertices[2 * e + 1] = uses[i].hi;
                out->use_offsets[e++] = i;
            }
            out->use_faces[i] = uses[i].face;
            out->use_direction[i] = uses[i].dir;
        }
    out->use_offsets[unique] = nu;
    out->count = unique;
done:
    free(start);
    free(uses);
    if (st != FM_OK)
        fm_model_edges_free(out);
    return st;
}

int64_t fm_model_edge_find(const fm_model_edges *e, int64_t a, int64_t b)
{
    if (a > b) {
        int64_t t = a;
        a = b;
        b = t;
    }
    int64_t lo = 0, hi = e->count;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        const int64_t *v = e->vertices + 2 * mid;
        if (v[0] < a || (v[0] == a && v[1] < b))
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo < e->count && e->vertices[2 * lo] == a && e->vertices[2 * lo + 1] == b)
        return lo;
    return -1;
}
