/*
 * prepare.c -- the model-side decisions a caller may ask for before fm_mesh_build: merging
 * exactly coincident vertices, and numbering the connected patches of faces as fragments.
 *
 * Both are exact (they compare doubles and indices, never measure), deterministic, and
 * rewrite the model the caller built; the stages after them only read it.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/model.h"

/* A vertex with its coordinates, -0.0 turned into 0.0 so that both compare equal. */
typedef struct {
    double x[3];
    int64_t index;
} keyed_vertex;

static int compare_keyed(const void *pa, const void *pb)
{
    const keyed_vertex *a = pa, *b = pb;
    for (int k = 0; k < 3; k++)
        if (a->x[k] != b->x[k])
            return a->x[k] < b->x[k] ? -1 : 1;
    return a->index < b->index ? -1 : (a->index > b->index);
}

static int has_nan(const double *x)
{
    return isnan(x[0]) || isnan(x[1]) || isnan(x[2]);
}

fm_status fm_model_merge_coincident_vertices(fm_model *m, int64_t *vertex_map, fm_error *error)
{
    fm_error_clear(error);
    if (!m)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no model given");
    const int64_t n = m->num_vertices;
    keyed_vertex *sorted = malloc((size_t)(n ? n : 1) * sizeof *sorted);
    int64_t *first = malloc((size_t)(n ? n : 1) * sizeof *first); /* of its coincidence class */
    int64_t *map = malloc((size_t)(n ? n : 1) * sizeof *map);
    if (!sorted || !first || !map) {
        free(sorted);
        free(first);
        free(map);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory merging %lld vertices", (long long)n);
    }
    /* NaN compares unequal to everything: such a vertex stays alone (and the validation
     * names it), which also keeps the sort's order total. */
    int64_t ns = 0;
    for (int64_t v = 0; v < n; v++) {
        const double *x = fm_model_vertex(m, v);
        first[v] = v;
        if (has_nan(x))
            continue;
        keyed_vertex *k = &sorted[ns++];
        for (int c = 0; c < 3; c++)
            k->x[c] = x[c] == 0.0 ? 0.0 : x[c];
        k->index = v;
    }
    qsort(sorted, (size_t)ns, sizeof *sorted, compare_keyed);
    for (int64_t i = 1; i < ns; i++)
        if (!memcmp(sorted[i].x, sorted[i - 1].x, sizeof sorted[i].x))
            first[sorted[i].index] = first[sorted[i - 1].index]; /* ascending index in a class */
    free(sorted);

    /* Merged vertices in the order of their first occurrence: a first occurrence gets the
     * next number and moves down to it (it never moves up, so the copy is in place). */
    int64_t merged = 0;
    for (int64_t v = 0; v < n; v++) {
        if (first[v] == v) {
            memmove(&m->xyz[3 * merged], &m->xyz[3 * v], 3 * sizeof(double));
            map[v] = merged++;
        } else {
            map[v] = map[first[v]];
        }
    }
    free(first);
    for (int64_t k = 0; k < m->num_face_vertices; k++) {
        const int64_t v = m->face_vertices[k];
        if (v >= 0 && v < n) /* an index out of range stays so: the validation reports it */
            m->face_vertices[k] = map[v];
    }
    m->num_vertices = merged;
    if (vertex_map)
        memcpy(vertex_map, map, (size_t)n * sizeof *map);
    free(map);
    return FM_OK;
}

static int64_t find_root(int64_t *parent, int64_t a)
{
    while (parent[a] != a)
        a = parent[a] = parent[parent[a]];
    return a;
}

fm_status fm_model_assign_patch_fragments(fm_model *m, fm_error *error)
{
    fm_error_clear(error);
    if (!m)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no model given");
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int64_t *v = fm_model_face_vertices(m, f);
        for (int64_t i = 0; i < fm_model_face_size(m, f); i++)
            if (v[i] < 0 || v[i] >= m->num_vertices)
                return fm_fail(error, FM_ERR_INDEX_RANGE, f, -1, v[i], m->fragment[f], -1,
                               "face %lld uses vertex %lld which does not exist (the model "
                               "has %lld vertices)",
                               (long long)f, (long long)v[i], (long long)m->num_vertices);
    }
    fm_model_edges edges;
    fm_status s = fm_model_edges_build(m, &edges, error);
    int64_t *parent = malloc((size_t)(m->num_faces ? m->num_faces : 1) * sizeof *parent);
    int32_t *number = malloc((size_t)(m->num_faces ? m->num_faces : 1) * sizeof *number);
    if (s == FM_OK && (!parent || !number))
        s = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory numbering patches");
    if (s != FM_OK) {
        fm_model_edges_free(&edges);
        free(parent);
        free(number);
        return s;
    }
    for (int64_t f = 0; f < m->num_faces; f++) {
        parent[f] = f;
        number[f] = -1;
    }
    /* An edge used by exactly two faces with the same region pair joins them; an edge of
     * three or more uses is where fragments meet, and a border edge joins nothing. */
    for (int64_t e = 0; e < edges.count; e++) {
        const int64_t u = edges.use_offsets[e];
        if (edges.use_offsets[e + 1] - u != 2)
            continue;
        const int64_t a = edges.use_faces[u], b = edges.use_faces[u + 1];
        if (m->region_positive[a] == m->region_positive[b] &&
            m->region_negative[a] == m->region_negative[b])
            parent[find_root(parent, a)] = find_root(parent, b);
    }
    fm_model_edges_free(&edges);
    /* Patches numbered in the order of their first face, whatever the union order. */
    int32_t patches = 0;
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int64_t r = find_root(parent, f);
        if (number[r] < 0) {
            if (patches == INT32_MAX) {
                free(parent);
                free(number);
                return fm_fail(error, FM_ERR_ARGUMENT, f, -1, -1, -1, -1,
                               "face %lld starts patch %d: more than %d fragments",
                               (long long)f, INT32_MAX, INT32_MAX);
            }
            number[r] = patches++;
        }
        m->fragment[f] = number[r];
    }
    free(parent);
    free(number);
    return FM_OK;
}
