/*
 * working_mesh_build.c -- the working mesh built from the arrays of fm_improve_input:
 * face adjacency, the constrained-triangle set, the check of the constraint record and
 * the movement mode of every vertex, decided combinatorially from that record.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "improve/improve_mesh.h"
#include "parallel.h"

/* ---------------------------------------------------------------- building */
/* Face adjacency through the tets around each vertex (compressed lists, 16 bytes per tet):
 * the partner of face f of tet t is among the tets of the face's first vertex. A hash of
 * all faces would need 2 x 4 slots of 8 bytes per tet at its peak, the largest single
 * allocation of the whole pipeline at 10^7 tets. */
static fm_status build_adjacency(fm_im_mesh *m, fm_error *error)
{
    const int64_t nv = m->nv, nt = fm_im_slots(m);
    int64_t *start = calloc((size_t)nv + 1, sizeof *start);
    int32_t *inc = malloc((size_t)(nt ? 4 * nt : 1) * sizeof *inc);
    if (!start || !inc) {
        free(start);
        free(inc);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory building the adjacency of %lld tets", (long long)nt);
    }
    for (int64_t k = 0; k < 4 * nt; k++)
        start[fm_im_tv(m, k >> 2)[k & 3] + 1]++;
    for (int64_t v = 0; v < nv; v++)
        start[v + 1] += start[v];
    for (int64_t k = 0; k < 4 * nt; k++)
        inc[start[fm_im_tv(m, k >> 2)[k & 3]]++] = (int32_t)(k >> 2);
    for (int64_t v = nv; v > 0; v--) /* back to the list starts */
        start[v] = start[v - 1];
    start[0] = 0;
    for (int64_t k = 0; k < 4 * nt; k++)
        fm_im_set_nb(m, k, -1);
    fm_status st = FM_OK;
    for (int64_t t = 0; t < nt && st == FM_OK; t++)
        for (int f = 0; f < 4 && st == FM_OK; f++) {
            if (fm_im_nb(m, 4 * t + f) >= 0)
                continue;
            const int32_t a = fm_im_tv(m, t)[((f + 1) & 3)], b = fm_im_tv(m, t)[((f + 2) & 3)],
                          c = fm_im_tv(m, t)[((f + 3) & 3)];
            int64_t partner = -1;
            for (int64_t q = start[a]; q < start[a + 1] && st == FM_OK; q++) {
                const int64_t u = inc[q];
                if (u == t)
                    continue;
                int hits = 0, g = -1;
                for (int i = 0; i < 4; i++) {
                    const int32_t w = fm_im_tv(m, u)[i];
                    if (w == a || w == b || w == c)
                        hits++;
                    else
                        g = i;
                }
                if (hits != 3)
                    continue;
                if (partner >= 0 || fm_im_nb(m, 4 * u + g) >= 0) {
                    const int64_t third = partner >= 0 ? partner >> 2 : fm_im_nb(m, 4 * u + g) >> 2;
                    st = fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, m->reg[t],
                                 "face (%lld, %lld, %lld) is shared by more than two tets "
                                 "(tets %lld, %lld, %lld)",
                                 (long long)a, (long long)b, (long long)c, (long long)t,
                                 (long long)u, (long long)third);
                    break;
                }
                partner = 4 * u + g;
            }
            if (st == FM_OK && partner >= 0) {
                fm_im_set_nb(m, 4 * t + f, partner);
                fm_im_set_nb(m, partner, 4 * t + f);
            }
        }
    free(start);
    free(inc);
    return st;
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The record must name points and input entities that exist, and the corners and ends
 * must be input points (which never move, so the planes and lines are fixed). */
static fm_status check_record(const fm_improve_input *in, fm_error *error)
{
    if (!in->owner || !in->triangle_input)
        return FM_OK;
    const int64_t *ids[2] = {in->input_triangle_corners, in->input_edge_ends};
    const int64_t count[2] = {3 * in->num_input_triangles, 2 * in->num_input_edges};
    static const char *what[2] = {"input triangle", "input edge"};
    for (int w = 0; w < 2; w++) {
        if (count[w] > 0 && !ids[w])
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no %s vertices given",
                           what[w]);
        for (int64_t i = 0; i < count[w]; i++) {
            const int64_t v = ids[w][i];
            if (v < 0 || v >= in->num_points || (in->kind && in->kind[v] != FM_POINT_INPUT))
                return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, v, -1, -1,
                               "%s %lld has vertex %lld, which is not an input point",
                               what[w], (long long)(i / (3 - w)), (long long)v);
        }
    }
    for (int64_t v = 0; v < in->num_points && in->kind; v++) {
        const int kind = in->kind[v];
        const int64_t limit = kind == FM_POINT_FACE   ? in->num_input_triangles
                              : kind == FM_POINT_EDGE ? in->num_input_edges
                                                      : -1;
        if (limit >= 0 && (in->owner[v] < 0 || in->owner[v] >= limit))
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, v, -1, -1,
                           "%s point %lld lies on %s %lld, out of range [0, %lld)",
                           kind == FM_POINT_FACE ? "face" : "edge", (long long)v,
                           what[kind == FM_POINT_EDGE], (long long)in->owner[v],
                           (long long)limit);
    }
    return FM_OK;
}

/* Whether input triangle tri has the input edge e as one of its edges (edges are unique
 * by their end points). */
int fm_im_triangle_has_edge(const fm_improve_input *in, int64_t tri, int64_t e)
{
    const int64_t *c = &in->input_triangle_corners[3 * tri], *x = &in->input_edge_ends[2 * e];
    int hits = 0;
    for (int i = 0; i < 3; i++)
        hits += c[i] == x[0] || c[i] == x[1];
    return hits == 2;
}

void fm_im_constraint_mode(fm_im_mesh *m, int64_t v)
{
    const fm_improve_input *in = m->rec;
    const int record = in->owner && in->triangle_input;
    const int kind = m->kind[v];
    uint8_t mode = FM_IM_FIXED;
    double *g = &m->geom[6 * v];
    if (kind == FM_POINT_VOLUME || kind == FM_POINT_LATTICE) {
        mode = FM_IM_FREE;
    } else if (kind == FM_POINT_FACE && record && m->owner[v] >= 0) {
        const int64_t *c = &in->input_triangle_corners[3 * m->owner[v]];
        const double *a = fm_im_x(m, c[0]), *b = fm_im_x(m, c[1]), *d = fm_im_x(m, c[2]);
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
        double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        const double len = sqrt(dot3(n, n));
        if (len > 0 && isfinite(len)) {
            for (int k = 0; k < 3; k++) {
                g[k] = a[k];
                g[3 + k] = n[k] / len;
            }
            mode = FM_IM_PLANE;
        }
    } else if (kind == FM_POINT_EDGE && record && m->owner[v] >= 0) {
        const int64_t *e = &in->input_edge_ends[2 * m->owner[v]];
        const double *a = fm_im_x(m, e[0]), *b = fm_im_x(m, e[1]);
        if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2]) {
            memcpy(g, a, 3 * sizeof *g);
            memcpy(g + 3, b, 3 * sizeof *g);
            mode = FM_IM_LINE;
        }
    }
    m->mode[v] = mode;
}

/* Slots per chunk of the wall scan and vertices per chunk of the star check: enough work
 * per chunk to outweigh handing it out; fixed, so the chunks do not depend on the thread
 * count (parallel.h). */
#define WALL_CHUNK 4096
#define STAR_CHUNK 1024

/* A wall face: face f of live tet t, and the slot of its constrained triangle in m->ckey
 * (-1 when it is not one). */
typedef struct wall_face {
    int64_t t, slot;
    int f;
} wall_face;

/* The walls of one chunk of slots, in slot and face order. */
typedef struct wall_part {
    wall_face *faces;
    int64_t n, cap;
    int failed;     /* out of memory */
} wall_part;

typedef struct wall_job {
    const fm_im_mesh *m;
    wall_part *parts;   /* one per chunk */
} wall_job;

/* Lists the wall faces of the live tets of [begin, end), each face once: a face between
 * two live tets is listed by the lower of them (both see the same vertices, the same
 * regions and the same constrained triangle), as fm_im_is_wall decides it. */
static void wall_range(void *context, int64_t begin, int64_t end, int worker)
{
    (void)worker;
    const wall_job *job = context;
    const fm_im_mesh *m = job->m;
    wall_part *part = &job->parts[begin / WALL_CHUNK];
    for (int64_t t = begin; t < end; t++)
        for (int f = 0; f < 4 && fm_im_live(m, t); f++) {
            const int64_t r = fm_im_nb(m, 4 * t + f);
            const int other = r >= 0 && fm_im_live(m, r >> 2);
            if (other && (r >> 2) < t)
                continue;
            const int32_t *v = fm_im_tv(m, t);
            const int64_t slot =
                fm_im_constrained_slot(m, v[(f + 1) & 3], v[(f + 2) & 3], v[(f + 3) & 3]);
            if (r >= 0 && m->reg[r >> 2] == m->reg[t] && slot < 0)
                continue;
            if (!fm_grow((void **)&part->faces, &part->cap, part->n + 1, sizeof *part->faces)) {
                part->failed = 1;
                return;
            }
            part->faces[part->n++] = (wall_face){t, slot, f};
        }
}

/* The walls of the mesh on the workers, in chunks merged in slot order; seen (per slot of
 * m->ckey, may be NULL without constrained triangles) marks the constrained triangles
 * among them. Applies the wall rule of the vertex modes: a free vertex on a wall is
 * fixed; a constrained one keeps its mode only when the wall is part of its own input
 * triangle (FACE) or of one bounded by its input edge (EDGE). The rule only ever fixes a
 * vertex, by a condition on its mode from fm_im_constraint_mode, so the order of the
 * walls does not matter. */
static fm_status scan_walls(fm_im_mesh *m, const fm_improve_input *in, uint8_t *seen,
                            fm_error *error)
{
    const int64_t n = fm_im_slots(m), chunks = n / WALL_CHUNK + 1;
    wall_job job = {m, calloc((size_t)chunks, sizeof *job.parts)};
    if (!job.parts)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    fm_parallel_for(m->k->threads, n, WALL_CHUNK, wall_range, &job);
    fm_status st = FM_OK;
    for (int64_t c = 0; c < chunks; c++)
        if (job.parts[c].failed)
            st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t c = 0; c < chunks && st == FM_OK; c++)
        for (int64_t i = 0; i < job.parts[c].n; i++) {
            const wall_face *w = &job.parts[c].faces[i];
            const int64_t input = w->slot < 0 ? -1 : m->cinput[w->slot];
            if (w->slot >= 0)
                seen[w->slot] = 1;
            const int32_t *tv = fm_im_tv(m, w->t);
            for (int k = 1; k < 4; k++) {
                const int64_t v = tv[(w->f + k) & 3];
                if (m->mode[v] == FM_IM_FREE || input < 0)
                    m->mode[v] = FM_IM_FIXED;
                else if (m->mode[v] == FM_IM_PLANE && input != in->owner[v])
                    m->mode[v] = FM_IM_FIXED;
                else if (m->mode[v] == FM_IM_LINE && !fm_im_triangle_has_edge(in, input, in->owner[v]))
                    m->mode[v] = FM_IM_FIXED;
            }
        }
    for (int64_t c = 0; c < chunks; c++)
        free(job.parts[c].faces);
    free(job.parts);
    return st;
}

typedef struct star_job {
    fm_im_mesh *m;
    const int64_t *count;   /* per vertex: the live tets with it as a corner */
    fm_im_star_scratch scratch[FM_MAX_THREADS];
    int failed[FM_MAX_THREADS];
} star_job;

/* Fixes each movable vertex of [begin, end) whose star is not connected through faces;
 * writes only the modes of its own vertices. */
static void star_range(void *context, int64_t begin, int64_t end, int worker)
{
    star_job *job = context;
    fm_im_mesh *m = job->m;
    fm_im_star_scratch *s = &job->scratch[worker];
    for (int64_t v = begin; v < end && !job->failed[worker]; v++) {
        if (m->mode[v] == FM_IM_FIXED)
            continue;
        const int64_t n = fm_im_vertex_star_scratch(m, v, job->count[v], s);
        if (n < 0)
            job->failed[worker] = 1;
        else if (n != job->count[v] || n == 0)
            m->mode[v] = FM_IM_FIXED;
    }
}

/* A vertex whose star is not connected through faces (a pinch) is fixed: its star as
 * found from one tet would miss tets that a move could invert. On the workers, a chunk
 * of vertices each. */
static fm_status fix_pinches(fm_im_mesh *m, fm_error *error)
{
    int64_t *count = calloc((size_t)(m->nv ? m->nv : 1), sizeof *count);
    star_job *job = calloc(1, sizeof *job);
    if (!count || !job) {
        free(count);
        free(job);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    for (int64_t t = 0; t < fm_im_slots(m); t++)
        for (int i = 0; i < 4 && fm_im_live(m, t); i++)
            count[fm_im_tv(m, t)[i]]++;
    job->m = m;
    job->count = count;
    fm_parallel_for(m->k->threads, m->nv, STAR_CHUNK, star_range, job);
    fm_status st = FM_OK;
    for (int w = 0; w < FM_MAX_THREADS; w++) {
        if (job->failed[w] && st == FM_OK)
            st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        fm_im_star_scratch_clear(&job->scratch[w]);
    }
    free(job);
    free(count);
    return st;
}

void fm_im_mesh_clear(fm_im_mesh *m)
{
    if (m->owns_k) {
        fm_tetmesh_clear(m->k);
        free(m->k);
        free(m->reg);
    }
    free(m->kind);
    free(m->mode);
    free(m->removed);
    free(m->vmark);
    free(m->geom);
    free(m->vtet);
    free(m->stamp);
    free(m->changed);
    free(m->tried);
    free(m->smooth_tried);
    free(m->ckey);
    free(m->cinput);
    free(m->corigin);
    free(m->made);
    free(m->owner);
    free(m->star);
    free(m->qbuf);
    free(m->dirty);
    fm_predicates_clear(&m->pred);
    memset(m, 0, sizeof *m);
}

void fm_im_set_thresholds(fm_im_mesh *m, double bad_min, double bad_max)
{
    m->bad_min = bad_min;
    m->bad_max = bad_max;
    m->cos_min = cos(bad_min * (3.14159265358979323846 / 180.0));
    m->cos_max = cos(bad_max * (3.14159265358979323846 / 180.0));
    /* sin(angle) >= sin(bad_min) keeps every angle within [bad_min, 180 - bad_min] and
     * sin(angle) >= sin(180 - bad_max) within [180 - bad_max, bad_max]; the margin covers
     * the rounding of the two computations */
    m->sine_safe = fmax(sin(bad_min * (3.14159265358979323846 / 180.0)),
                        sin((180.0 - bad_max) * (3.14159265358979323846 / 180.0))) +
                   1e-9;
}

/* The thresholds and the per-vertex arrays for the m->nv vertices of m->k (kinds from
 * in->kind), and the per-slot arrays beside the region array m->reg of m->scap slots. */
static fm_status init_common(fm_im_mesh *m, const fm_improve_input *in, fm_error *error)
{
    fm_predicates_init(&m->pred);
    fm_im_set_thresholds(m, in->bad_min_dihedral, in->bad_max_dihedral);
    m->memory_limit = in->memory_limit;
    const int64_t slots = m->scap;
    if (m->memory_limit && fm_im_bytes(m, m->nv, slots) > m->memory_limit)
        return fm_fail(error, FM_ERR_MEMORY_LIMIT, -1, -1, -1, -1, -1,
                       "the improvement of %lld tet slots and %lld points needs %.3g MB, more "
                       "than the memory limit of %.3g MB", (long long)slots, (long long)m->nv,
                       fm_im_bytes(m, m->nv, slots) / 1e6, m->memory_limit / 1e6);
    const size_t nv = (size_t)(m->nv ? m->nv : 1), tc = (size_t)(slots ? slots : 1);
    m->vcap = (int64_t)nv;
    m->kind = malloc(nv);
    m->mode = calloc(nv, 1);
    m->removed = calloc(nv, 1);
    m->vmark = calloc(nv, sizeof *m->vmark);
    m->geom = calloc(nv * 6, sizeof *m->geom);
    m->vtet = malloc(nv * sizeof *m->vtet);
    m->owner = malloc(nv * sizeof *m->owner);
    m->stamp = calloc(tc, sizeof *m->stamp);
    m->tried = calloc(tc, sizeof *m->tried);
    m->changed = malloc(nv * sizeof *m->changed);
    m->smooth_tried = calloc(nv, sizeof *m->smooth_tried);
    if (!m->kind || !m->mode || !m->removed || !m->vmark || !m->geom || !m->vtet || !m->owner ||
        !m->stamp || !m->tried || !m->changed || !m->smooth_tried)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory for the improvement of %lld tet slots", (long long)slots);
    m->clock = 1; /* everything is new: changed (1) after any attempt (0) */
    for (int64_t v = 0; v < m->nv; v++) {
        m->changed[v] = 1;
        m->kind[v] = in->kind ? in->kind[v] : FM_POINT_INPUT;
        m->vtet[v] = -1;
        m->owner[v] = in->owner && in->triangle_input &&
                              (m->kind[v] == FM_POINT_FACE || m->kind[v] == FM_POINT_EDGE)
                          ? in->owner[v]
                          : -1;
    }
    m->rec = in;
    m->live = 0;
    for (int64_t t = 0; t < fm_im_slots(m); t++) {
        if (!fm_im_live(m, t))
            continue;
        m->live++;
        for (int i = 0; i < 4; i++)
            m->vtet[fm_im_tv(m, t)[i]] = t;
    }
    return FM_OK;
}

/* The constrained set, the record check and the modes. */
static fm_status finish(fm_im_mesh *m, const fm_improve_input *in, fm_error *error)
{
    fm_status s = check_record(in, error);
    if (s == FM_OK)
        s = fm_im_build_constrained(m, in, error);
    if (s != FM_OK)
        return s;
    /* the movement mode of every vertex from its kind, its recorded constraint and the
     * walls at it: the decision is combinatorial, from the record alone */
    for (int64_t v = 0; v < m->nv; v++)
        fm_im_constraint_mode(m, v);
    uint8_t *seen = calloc((size_t)(m->ckey ? m->cmask + 1 : 1), 1);
    if (!seen)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    s = scan_walls(m, in, seen, error);
    if (s == FM_OK)
        s = fm_im_check_constrained_present(m, in, seen, error);
    free(seen);
    return s == FM_OK ? fix_pinches(m, error) : s;
}

fm_status fm_im_mesh_attach(fm_im_mesh *m, fm_tetmesh *k, int32_t *region,
                            const fm_improve_input *in, fm_error *error)
{
    memset(m, 0, sizeof *m);
    m->k = k;
    m->reg = region;
    m->scap = (int64_t)k->num_slots;
    m->nv = k->num_vertices;
    if (m->nv >= INT32_MAX)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "the improvement takes fewer than %d points (%lld given)", INT32_MAX,
                       (long long)m->nv);
    for (uint32_t t = 0; t < k->num_slots; t++) /* the closing tets belong to no region */
        if (!fm_tet_is_dead(k, t) && fm_tet_is_infinite(k, t))
            region[t] = -1;
    fm_status s = init_common(m, in, error);
    return s == FM_OK ? finish(m, in, error) : s;
}

fm_status fm_im_mesh_build(fm_im_mesh *m, const fm_improve_input *in, fm_error *error)
{
    memset(m, 0, sizeof *m);
    m->k = malloc(sizeof *m->k);
    if (!m->k)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    fm_tetmesh_init(m->k);
    m->owns_k = 1;
    m->k->memory_limit = in->memory_limit;
    if (in->num_tets > (int64_t)FM_MAX_TETS / 2 || in->num_points >= INT32_MAX)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "the improvement takes at most %lld tets and %d points (%lld tets, %lld "
                       "points given)", (long long)(FM_MAX_TETS / 2), INT32_MAX,
                       (long long)in->num_tets, (long long)in->num_points);
    m->nv = in->num_points;
    const int64_t nt = in->num_tets;
    m->scap = nt + nt / 8 + 16;
    m->reg = malloc((size_t)m->scap * sizeof *m->reg);
    if (!m->reg)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    fm_status s = fm_tetmesh_reserve(m->k, m->nv ? m->nv : 1, m->scap, error);
    if (s != FM_OK)
        return s;
    for (int64_t v = 0; v < m->nv; v++) {
        for (int k = 0; k < 3; k++)
            if (!isfinite(in->xyz[3 * v + k]))
                return fm_fail(error, FM_ERR_NONFINITE, -1, -1, v, -1, -1,
                               "point %lld has a non-finite coordinate", (long long)v);
        int64_t index;
        if ((s = fm_tetmesh_add_vertex(m->k, &in->xyz[3 * v], &index, error)) != FM_OK)
            return s;
    }
    for (int64_t t = 0; t < nt; t++) {
        uint32_t slot;
        if ((s = fm_tetmesh_new_tet(m->k, &slot, error)) != FM_OK)
            return s;
        m->reg[t] = in->regions ? in->regions[t] : 0;
        for (int i = 0; i < 4; i++) {
            const int64_t v = in->tets[4 * t + i];
            if (v < 0 || v >= m->nv)
                return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, v, -1, m->reg[t],
                               "tet %lld has vertex %lld out of range [0, %lld)", (long long)t,
                               (long long)v, (long long)m->nv);
            fm_im_tv(m, t)[i] = (int32_t)v;
        }
        const int32_t *w = fm_im_tv(m, t);
        if (fm_orient3d(&m->k->pred, fm_im_x(m, w[0]), fm_im_x(m, w[1]), fm_im_x(m, w[2]),
                        fm_im_x(m, w[3])) <= 0)
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, m->reg[t],
                           "tet %lld (%lld, %lld, %lld, %lld) of region %d is not positively "
                           "oriented", (long long)t, (long long)w[0], (long long)w[1],
                           (long long)w[2], (long long)w[3], m->reg[t]);
        if (m->reg[t] < 0)
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, m->reg[t],
                           "tet %lld has the negative region %d", (long long)t, m->reg[t]);
    }
    s = build_adjacency(m, error);
    if (s == FM_OK)
        s = init_common(m, in, error);
    return s == FM_OK ? finish(m, in, error) : s;
}
