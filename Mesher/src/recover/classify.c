/*
 * classify.c -- the classification stage (classify.h): the constrained faces, the regions
 * by flood fill between them (the exterior carved away), and the region on each side of
 * every constrained triangle.
 */
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "recover/classify.h"
#include "model/model.h"
#include "recover/cover.h"
#include "parallel.h"

static uint64_t triple_hash(int64_t a, int64_t b, int64_t c)
{
    uint64_t h = (uint64_t)a * 0x9E3779B97F4A7C15ull;
    h ^= (uint64_t)b * 0xC2B2AE3D27D4EB4Full + (h >> 29);
    h ^= (uint64_t)c * 0x165667B19E3779F9ull + (h >> 31);
    return h ^ (h >> 33);
}

static void sort3(int64_t *v)
{
    if (v[0] > v[1]) { int64_t t = v[0]; v[0] = v[1]; v[1] = t; }
    if (v[1] > v[2]) { int64_t t = v[1]; v[1] = v[2]; v[2] = t; }
    if (v[0] > v[1]) { int64_t t = v[0]; v[0] = v[1]; v[1] = t; }
}

/* The index of the constrained triangle with these vertices (any order), or -1. */
static int64_t constrained_find(const fm_constrained *c, int64_t a, int64_t b, int64_t d)
{
    if (!c->slot_count)
        return -1;
    int64_t v[3] = {a, b, d};
    sort3(v);
    uint64_t mask = (uint64_t)c->slot_count - 1;
    for (uint64_t h = triple_hash(v[0], v[1], v[2]) & mask;; h = (h + 1) & mask) {
        int64_t i = c->slots[h];
        if (i < 0)
            return -1;
        const int64_t *w = &c->vertices[3 * i];
        if (w[0] == v[0] && w[1] == v[1] && w[2] == v[2])
            return i;
    }
}

static void constrained_free(fm_constrained *c)
{
    free(c->vertices);
    free(c->triangle);
    free(c->slots);
    memset(c, 0, sizeof *c);
}

/* Input triangles per chunk of the cover collection on the workers. */
#define COVER_CHUNK 256

/* The covers of one chunk of input triangles, in triangle order, or its first failure. */
typedef struct cover_part {
    int64_t *vertices, *triangle;   /* 3 per mesh triangle; its input triangle */
    int64_t count, vertices_cap, triangle_cap;
    int64_t failed;                 /* the first input triangle that failed, -1: none */
    int64_t failure;                /* fm_triangle_cover's answer for it: -1 or -2 */
} cover_part;

/* What a worker reads the mesh through. fm_triangle_cover marks tets (tet_mark), keeps
 * scratch in the recovery and may renew a stale vertex hint: worker 0 (the calling thread)
 * uses the recovery itself; every other worker a copy of the recovery and of the mesh
 * header with marks, hints, predicates and scratch of its own, the tets and coordinates
 * shared and only read. */
typedef struct cover_view {
    fm_recovery rec;
    fm_tetmesh mesh;
} cover_view;

typedef struct cover_job {
    fm_recovery *r;
    cover_view *view;               /* per worker; [0] unused */
    cover_part *parts;              /* per chunk */
    atomic_int_fast64_t first_failed;   /* the smallest chunk known to fail */
} cover_job;

static void cover_range(void *context, int64_t begin, int64_t end, int worker)
{
    cover_job *job = context;
    const int64_t chunk = begin / COVER_CHUNK;
    cover_part *part = &job->parts[chunk];
    part->failed = -1;
    if (chunk > atomic_load(&job->first_failed))
        return; /* a chunk before it fails: this one cannot hold the first failure */
    fm_recovery *r = worker == 0 ? job->r : &job->view[worker].rec;
    int64_t *cover = NULL, cap = 0;
    for (int64_t t = begin; t < end && part->failed < 0; t++) {
        int64_t n = fm_triangle_cover(r, t, &cover, &cap);
        if (n >= 0 && !(fm_grow((void **)&part->vertices, &part->vertices_cap, part->count + n,
                                3 * sizeof *part->vertices) &&
                        fm_grow((void **)&part->triangle, &part->triangle_cap, part->count + n,
                                sizeof *part->triangle)))
            n = -2;
        if (n < 0) {
            part->failed = t;
            part->failure = n;
            break;
        }
        memcpy(&part->vertices[3 * part->count], cover, (size_t)(3 * n) * sizeof *cover);
        for (int64_t i = 0; i < n; i++)
            part->triangle[part->count + i] = t;
        part->count += n;
    }
    free(cover);
    if (part->failed >= 0) {
        int_fast64_t known = atomic_load(&job->first_failed);
        while (chunk < known && !atomic_compare_exchange_weak(&job->first_failed, &known, chunk))
            ;
    }
}

/* The workers' views of r (cover_view); 0 when out of memory. */
static int open_views(fm_recovery *r, cover_view *view, int workers)
{
    const fm_tetmesh *m = r->mesh;
    for (int w = 1; w < workers; w++) {
        cover_view *v = &view[w];
        v->mesh = *m;
        fm_predicates_init(&v->mesh.pred);
        v->mesh.tet_mark = calloc((size_t)(m->slot_capacity ? m->slot_capacity : 1), 1);
        v->mesh.vertex_tet = malloc((size_t)(m->vertex_capacity ? m->vertex_capacity : 1) *
                                    sizeof *m->vertex_tet);
        v->rec = *r;
        v->rec.mesh = &v->mesh;
        v->rec.chain = NULL;
        v->rec.chain_cap = 0;
        v->rec.star = NULL;
        v->rec.star_cap = 0;
        if (!v->mesh.tet_mark || !v->mesh.vertex_tet)
            return 0;
        memcpy(v->mesh.vertex_tet, m->vertex_tet, (size_t)m->num_vertices * sizeof *m->vertex_tet);
    }
    return 1;
}

/* Whether tet slot t is a live tet with vertex v. */
static int hint_holds(const fm_tetmesh *m, int64_t v, uint32_t t)
{
    if (t == FM_NOREF || t >= m->num_slots || fm_tet_is_dead(m, t))
        return 0;
    const int32_t *tv = m->tets[t].v;
    return tv[0] == v || tv[1] == v || tv[2] == v || tv[3] == v;
}

/* Hands the views back: their predicate counts go to the mesh's, and a stale vertex hint
 * that a worker renewed is renewed in the mesh (to the same tet, the first slot with the
 * vertex, whichever worker found it), as one thread doing every triangle would have. */
static void close_views(fm_recovery *r, cover_view *view, int workers)
{
    fm_tetmesh *m = r->mesh;
    for (int w = 1; w < workers; w++) {
        cover_view *v = &view[w];
        if (v->mesh.vertex_tet && v->mesh.tet_mark)
            for (int64_t x = 0; x < m->num_vertices; x++)
                if (v->mesh.vertex_tet[x] != m->vertex_tet[x] && !hint_holds(m, x, m->vertex_tet[x]))
                    m->vertex_tet[x] = v->mesh.vertex_tet[x];
        fm_predicates_absorb(&m->pred, &v->mesh.pred);
        free(v->mesh.tet_mark);
        free(v->mesh.vertex_tet);
        free(v->rec.chain);
        free(v->rec.star);
    }
}

/* The workers for chunks chunks on r's mesh (as fm_parallel_for would start them). */
static int view_workers(const fm_recovery *r, int64_t chunks)
{
    int workers = r->mesh->threads;
    if (workers > FM_MAX_THREADS)
        workers = FM_MAX_THREADS;
    if ((int64_t)workers > chunks)
        workers = chunks > 0 ? (int)chunks : 1;
    return workers;
}

/* The chunks' covers, in chunk order, into out; or the first failure, in triangle order. */
static fm_status merge_covers(fm_recovery *r, cover_part *parts, int64_t chunks,
                              fm_constrained *out, fm_error *error)
{
    int64_t total = 0;
    for (int64_t c = 0; c < chunks; c++) {
        if (parts[c].failed >= 0) {
            const int64_t t = parts[c].failed;
            if (parts[c].failure == -2)
                return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                               "out of memory collecting the constrained triangles");
            const int64_t face = r->con->tri_face[t];
            const int64_t *tv = &r->con->tri_vertices[3 * t];
            return fm_fail(error, FM_ERR_RECOVERY_FAILED, face, -1, tv[0], -1, -1,
                           "face %lld (triangle %lld-%lld-%lld) is not covered by mesh "
                           "triangles after recovery",
                           (long long)face, (long long)tv[0], (long long)tv[1],
                           (long long)tv[2]);
        }
        total += parts[c].count;
    }
    out->vertices = malloc((size_t)(total ? total : 1) * 3 * sizeof *out->vertices);
    out->triangle = malloc((size_t)(total ? total : 1) * sizeof *out->triangle);
    if (!out->vertices || !out->triangle)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory collecting the constrained triangles");
    out->capacity = total ? total : 1;
    for (int64_t c = 0; c < chunks; c++) {
        const cover_part *p = &parts[c];
        memcpy(&out->vertices[3 * out->count], p->vertices,
               (size_t)(3 * p->count) * sizeof *p->vertices);
        memcpy(&out->triangle[out->count], p->triangle, (size_t)p->count * sizeof *p->triangle);
        out->count += p->count;
    }
    return FM_OK;
}

/* The mesh triangles covering every input triangle, in input-triangle order, collected on
 * the mesh's workers by chunks of input triangles. FM_ERR_RECOVERY_FAILED for the first
 * input triangle that is not covered (recovery must have finished). */
static fm_status gather_covers(fm_recovery *r, fm_constrained *out, fm_error *error)
{
    const int64_t nt = r->con->num_triangles, chunks = (nt + COVER_CHUNK - 1) / COVER_CHUNK;
    const int workers = view_workers(r, chunks);
    cover_job job = {.r = r};
    job.parts = calloc((size_t)(chunks ? chunks : 1), sizeof *job.parts);
    job.view = calloc((size_t)workers, sizeof *job.view);
    atomic_init(&job.first_failed, INT_FAST64_MAX);
    fm_status st = FM_OK;
    if (!job.parts || !job.view || !open_views(r, job.view, workers))
        st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                     "out of memory collecting the constrained triangles");
    if (st == FM_OK) {
        fm_parallel_for(workers, nt, COVER_CHUNK, cover_range, &job);
        st = merge_covers(r, job.parts, chunks, out, error);
    }
    if (job.view)
        close_views(r, job.view, workers);
    for (int64_t c = 0; job.parts && c < chunks; c++) {
        free(job.parts[c].vertices);
        free(job.parts[c].triangle);
    }
    free(job.parts);
    free(job.view);
    return st;
}

/* Collects the mesh triangles covering every input triangle. FM_ERR_RECOVERY_FAILED
 * when one is not covered (recovery must have finished). */
static fm_status collect_constrained(fm_recovery *r, fm_constrained *out, fm_error *error)
{
    memset(out, 0, sizeof *out);
    fm_status st = gather_covers(r, out, error);
    if (st != FM_OK) {
        constrained_free(out);
        return st;
    }
    int64_t slots = 16;
    while (slots < 2 * out->count + 16)
        slots *= 2;
    out->slots = malloc((size_t)slots * sizeof *out->slots);
    if (!out->slots)
        goto oom;
    out->slot_count = slots;
    for (int64_t i = 0; i < slots; i++)
        out->slots[i] = -1;
    uint64_t mask = (uint64_t)slots - 1;
    for (int64_t i = 0; i < out->count; i++) {
        const int64_t *v = &out->vertices[3 * i];
        uint64_t h = triple_hash(v[0], v[1], v[2]) & mask;
        int dup = 0;
        while (out->slots[h] >= 0) {
            const int64_t *w = &out->vertices[3 * out->slots[h]];
            if (w[0] == v[0] && w[1] == v[1] && w[2] == v[2])
                dup = 1;
            h = (h + 1) & mask;
        }
        if (dup) {
            int64_t other = constrained_find(out, v[0], v[1], v[2]);
            int64_t fa = r->con->tri_face[out->triangle[other]];
            int64_t fb = r->con->tri_face[out->triangle[i]];
            constrained_free(out);
            return fm_fail(error, FM_ERR_INTERSECTING_FACES, fa, fb, v[0], -1, -1,
                           "faces %lld and %lld overlap: both contain mesh triangle "
                           "%lld-%lld-%lld",
                           (long long)fa, (long long)fb, (long long)v[0], (long long)v[1],
                           (long long)v[2]);
        }
        out->slots[h] = i;
    }
    return FM_OK;
oom:
    constrained_free(out);
    return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                   "out of memory collecting the constrained triangles");
}

typedef struct {
    int32_t label;       /* region, FM_EXTERIOR, or FM_UNLABELLED while unknown */
    int infinite;        /* contains infinite tets */
    int64_t face;        /* an input face that gave the label, -1 */
} component;

/* Per input face: its labels (FM_EXTERIOR, region ids, or FM_UNLABELLED). */
typedef struct {
    const int32_t *region_positive, *region_negative;
    int labelled;            /* 0: regions are the components found by flood fill */
} face_labels;

/* Slots per chunk of the constrained-face marks. */
#define MARK_CHUNK 4096

typedef struct mark_job {
    const fm_tetmesh *m;
    const fm_constrained *con;
    uint8_t *constrained;   /* per slot: bit f set when face f is a constrained triangle */
} mark_job;

static void mark_range(void *context, int64_t begin, int64_t end, int worker)
{
    (void)worker;
    const mark_job *job = context;
    for (int64_t t = begin; t < end; t++) {
        uint8_t bits = 0;
        if (!fm_tet_is_dead(job->m, (uint32_t)t)) {
            const int32_t *tv = job->m->tets[t].v;
            for (int f = 0; f < 4; f++) {
                const int32_t a = tv[(f + 1) & 3], b = tv[(f + 2) & 3], d = tv[(f + 3) & 3];
                /* faces through the infinite vertex are free */
                if (a >= 0 && b >= 0 && d >= 0 && constrained_find(job->con, a, b, d) >= 0)
                    bits |= (uint8_t)(1u << f);
            }
        }
        job->constrained[t] = bits;
    }
}

/* Flood-fills the tets between constrained faces and labels each component: from the
 * labels of the constrained faces that bound it (checked to agree), or, unlabelled,
 * by discovery order. The component of the infinite tets is the exterior.
 * region[t] receives the region of slot t (-1 exterior or dead); *num_regions the count. */
static fm_status flood_fill(fm_recovery *r, const fm_constrained *con, const face_labels *labels,
                            int32_t *region, int32_t *num_regions, fm_error *error)
{
    fm_tetmesh *m = r->mesh;
    uint32_t n = m->num_slots;
    int32_t *comp = malloc((size_t)(n ? n : 1) * sizeof *comp);
    uint32_t *stack = malloc((size_t)(n ? n : 1) * sizeof *stack);
    uint8_t *constrained = malloc((size_t)(n ? n : 1));
    component *cs = NULL;
    int64_t ncomp = 0, ccap = 0;
    fm_status st = FM_OK;
    if (!comp || !stack || !constrained)
        goto oom;
    /* which faces are constrained, on the workers: the fill below looks each face up once
     * from each side, and only the constrained ones need their triangle */
    mark_job marks = {m, con, constrained};
    fm_parallel_for(m->threads, n, MARK_CHUNK, mark_range, &marks);
    for (uint32_t t = 0; t < n; t++)
        comp[t] = -1;
    for (uint32_t seed = 0; seed < n && st == FM_OK; seed++) {
        if (comp[seed] >= 0 || fm_tet_is_dead(m, seed))
            continue;
        if (ncomp == ccap) {
            ccap = ccap * 2 + 16;
            component *c = realloc(cs, (size_t)ccap * sizeof *c);
            if (!c)
                goto oom;
            cs = c;
        }
        component *c = &cs[ncomp];
        *c = (component){FM_UNLABELLED, 0, -1};
        int64_t top = 0;
        stack[top++] = seed;
        comp[seed] = (int32_t)ncomp;
        while (top > 0 && st == FM_OK) {
            uint32_t t = stack[--top];
            const int32_t *tv = m->tets[t].v;
            int inf = tv[0] < 0 || tv[1] < 0 || tv[2] < 0 || tv[3] < 0;
            if (inf)
                c->infinite = 1;
            for (int f = 0; f < 4; f++) {
                if (!(constrained[t] >> f & 1)) {
                    uint32_t nb = fm_ref_tet(m->tets[t].n[f]);
                    if (comp[nb] < 0) {
                        comp[nb] = (int32_t)ncomp;
                        stack[top++] = nb;
                    }
                    continue;
                }
                if (!labels->labelled)
                    continue;
                const int64_t k = constrained_find(con, tv[(f + 1) & 3], tv[(f + 2) & 3],
                                                   tv[(f + 3) & 3]);
                int64_t tri = con->triangle[k];
                int64_t face = r->con->tri_face[tri];
                int side = fm_side_of_triangle(m, r->con, t, f, tri);
                int32_t lab = side > 0 ? labels->region_positive[face]
                                       : labels->region_negative[face];
                if (c->label == FM_UNLABELLED) {
                    c->label = lab;
                    c->face = face;
                } else if (c->label != lab) {
                    st = fm_fail(error, FM_ERR_CONTRADICTING_LABELS, c->face, face, -1, -1,
                                 lab,
                                 "faces %lld and %lld bound the same part of space but say it "
                                 "is region %d and region %d",
                                 (long long)c->face, (long long)face, c->label, lab);
                    break;
                }
            }
        }
        ncomp++;
    }
    if (st != FM_OK)
        goto done;
    int32_t next = 0;
    for (int64_t i = 0; i < ncomp && st == FM_OK; i++) {
        component *c = &cs[i];
        if (!labels->labelled) {
            c->label = c->infinite ? FM_EXTERIOR : next++;
        } else if (c->infinite && c->label >= 0) {
            st = fm_fail(error, FM_ERR_OPEN_REGION, c->face, -1, -1, -1, c->label,
                         "region %d is not closed: it reaches the outside of the model "
                         "(seen from face %lld)",
                         c->label, (long long)c->face);
        } else if (c->label == FM_UNLABELLED) {
            c->label = FM_EXTERIOR; /* a pocket bounded by nothing labelled */
        }
        if (c->label >= next)
            next = c->label + 1;
    }
    if (st != FM_OK)
        goto done;
    for (uint32_t t = 0; t < n; t++)
        region[t] = comp[t] >= 0 && !fm_tet_is_infinite(m, t) ? cs[comp[t]].label : FM_EXTERIOR;
    *num_regions = next;
    goto done;
oom:
    st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory classifying regions");
done:
    free(comp);
    free(stack);
    free(constrained);
    free(cs);
    return st;
}

typedef struct sides_job {
    fm_recovery *r;
    cover_view *view;        /* per worker; [0] unused */
    fm_classification *c;
    atomic_int oom;
} sides_job;

static void sides_range(void *context, int64_t begin, int64_t end, int worker)
{
    sides_job *job = context;
    fm_recovery *rec = worker == 0 ? job->r : &job->view[worker].rec;
    fm_tetmesh *m = rec->mesh;
    fm_classification *c = job->c;
    const fm_constrained *con = &c->triangles;
    for (int64_t i = begin; i < end; i++) {
        const int64_t *v = &con->vertices[3 * i];
        int32_t side[2] = {FM_EXTERIOR, FM_EXTERIOR}; /* negative, positive */
        int64_t n = fm_vertex_star(m, (int32_t)v[0], &rec->star, &rec->star_cap);
        if (n < 0) {
            atomic_store(&job->oom, 1);
            return;
        }
        for (int64_t k = 0; k < n; k++) {
            uint32_t t = rec->star[k];
            const int32_t *tv = m->tets[t].v;
            int f = -1, hits = 0;
            for (int j = 0; j < 4; j++) {
                if (tv[j] == v[0] || tv[j] == v[1] || tv[j] == v[2])
                    hits++;
                else
                    f = j;
            }
            if (hits == 3 && f >= 0) {
                int sgn = fm_side_of_triangle(m, rec->con, t, f, con->triangle[i]);
                side[sgn > 0] = fm_tet_is_infinite(m, t) ? FM_EXTERIOR : c->region[t];
            }
        }
        c->side_negative[i] = side[0];
        c->side_positive[i] = side[1];
    }
}

/* For an unlabelled model: the region on each side of every constrained triangle, read
 * from the two tets that share it; on the mesh's workers (each triangle writes its own
 * sides), through views as the cover collection. */
static fm_status sides_from_regions(fm_recovery *rec, fm_classification *c, fm_error *error)
{
    const int64_t n = c->triangles.count, chunks = (n + COVER_CHUNK - 1) / COVER_CHUNK;
    const int workers = view_workers(rec, chunks);
    sides_job job = {.r = rec, .c = c};
    atomic_init(&job.oom, 0);
    job.view = calloc((size_t)workers, sizeof *job.view);
    int ok = job.view && open_views(rec, job.view, workers);
    if (ok)
        fm_parallel_for(workers, n, COVER_CHUNK, sides_range, &job);
    if (job.view)
        close_views(rec, job.view, workers);
    free(job.view);
    if (!ok || atomic_load(&job.oom))
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    return FM_OK;
}

/* For an unlabelled model, once the sides are known: FM_ERR_OPEN_REGION when a
 * constrained triangle has the exterior on both sides. Its face lies outside every
 * closed surface (validation accepts it because other faces do enclose a region): a
 * closed surface with a gap, through which the outside reaches both sides of all its
 * faces, or a sheet outside the model. Names the lowest free edge (used by one face) of
 * such a face, where the surface is open, or else the lowest such face. */
static fm_status check_enclosed(const fm_recovery *rec, const fm_model *model,
                                const fm_classification *c, fm_error *error)
{
    int64_t first = -1;
    for (int64_t i = 0; i < c->triangles.count; i++)
        if (c->side_negative[i] == FM_EXTERIOR && c->side_positive[i] == FM_EXTERIOR) {
            const int64_t face = rec->con->tri_face[c->triangles.triangle[i]];
            if (first < 0 || face < first)
                first = face;
        }
    if (first < 0)
        return FM_OK;
    unsigned char *outside = calloc((size_t)model->num_faces, 1);
    if (!outside)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory naming a face outside every region");
    fm_model_edges edges = {0};
    fm_status st = fm_model_edges_build(model, &edges, error);
    if (st != FM_OK) {
        free(outside);
        fm_model_edges_free(&edges);
        return st;
    }
    for (int64_t i = 0; i < c->triangles.count; i++)
        if (c->side_negative[i] == FM_EXTERIOR && c->side_positive[i] == FM_EXTERIOR)
            outside[rec->con->tri_face[c->triangles.triangle[i]]] = 1;
    int64_t edge = -1;
    for (int64_t k = 0; k < edges.count && edge < 0; k++)
        if (edges.use_offsets[k + 1] - edges.use_offsets[k] == 1 &&
            outside[edges.use_faces[edges.use_offsets[k]]])
            edge = k;
    if (edge < 0) {
        st = fm_fail(error, FM_ERR_OPEN_REGION, first, -1, -1, model->fragment[first], -1,
                     "face %lld of fragment %d has the exterior on both sides: it lies "
                     "outside every closed surface of the unlabelled model and bounds no "
                     "region",
                     (long long)first, (int)model->fragment[first]);
    } else {
        const int64_t face = edges.use_faces[edges.use_offsets[edge]];
        const int64_t a = edges.vertices[2 * edge], b = edges.vertices[2 * edge + 1];
        const double *pa = fm_model_vertex(model, a), *pb = fm_model_vertex(model, b);
        st = fm_fail(error, FM_ERR_OPEN_REGION, face, -1, a, model->fragment[face], -1,
                     "face %lld of fragment %d has the exterior on both sides: it lies "
                     "outside every closed surface of the unlabelled model, and its surface "
                     "is open at edge %lld-%lld (vertex %lld at (%.17g, %.17g, %.17g), "
                     "vertex %lld at (%.17g, %.17g, %.17g)), which no other face uses: a "
                     "face is missing, a hole is there, or the face is a sheet outside the "
                     "model",
                     (long long)face, (int)model->fragment[face], (long long)a, (long long)b,
                     (long long)a, pa[0], pa[1], pa[2], (long long)b, pb[0], pb[1], pb[2]);
    }
    free(outside);
    fm_model_edges_free(&edges);
    return st;
}

void fm_classification_free(fm_classification *c)
{
    constrained_free(&c->triangles);
    free(c->region);
    free(c->side_negative);
    free(c->side_positive);
    memset(c, 0, sizeof *c);
}

fm_status fm_classify(fm_recovery *r, const fm_model *model, const fm_options *options,
                      fm_classification *out, fm_statistics *stats, fm_error *error)
{
    memset(out, 0, sizeof *out);
    fm_status s = collect_constrained(r, &out->triangles, error);
    if (s != FM_OK)
        return s;
    if (fm_report(options, FM_STAGE_CLASSIFY, 0.5)) {
        fm_classification_free(out);
        return fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
    }
    const fm_tetmesh *m = r->mesh;
    const int64_t nc = out->triangles.count;
    out->region = malloc((size_t)(m->num_slots ? m->num_slots : 1) * sizeof *out->region);
    out->side_negative = malloc((size_t)(nc ? nc : 1) * sizeof *out->side_negative);
    out->side_positive = malloc((size_t)(nc ? nc : 1) * sizeof *out->side_positive);
    if (!out->region || !out->side_negative || !out->side_positive) {
        fm_classification_free(out);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory classifying regions");
    }
    int labelled = model->num_faces > 0 && model->region_positive[0] != FM_UNLABELLED;
    face_labels labels = {model->region_positive, model->region_negative, labelled};
    s = flood_fill(r, &out->triangles, &labels, out->region, &out->num_regions, error);
    if (s == FM_OK && labelled) {
        for (int64_t i = 0; i < nc; i++) {
            int64_t face = r->con->tri_face[out->triangles.triangle[i]];
            out->side_negative[i] = model->region_negative[face];
            out->side_positive[i] = model->region_positive[face];
        }
    } else if (s == FM_OK) { /* the triangles' sides are the regions found by flood fill */
        s = sides_from_regions(r, out, error);
        if (s == FM_OK)
            s = check_enclosed(r, model, out, error);
    }
    if (s == FM_OK && out->num_regions == 0)
        s = fm_fail(error, FM_ERR_OPEN_REGION, -1, -1, -1, -1, -1,
                    "the faces enclose no region: every tet is outside (is the surface "
                    "closed? are the region labels on the right sides?)");
    if (s != FM_OK) {
        fm_classification_free(out);
        return s;
    }
    if (stats)
        stats->regions = out->num_regions;
    return FM_OK;
}
