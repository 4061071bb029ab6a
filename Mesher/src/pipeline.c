/*
 * pipeline.c -- fm_mesh_build: the stages in order (validate, points, Delaunay, recovery,
 * classification, improvement; each one entry point in its folder), the timing, progress
 * and abort plumbing between them, and the result arrays.
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "kernel/delaunay.h"
#include "improve/improve.h"
#include "model/lattice.h"
#include "model/model.h"
#include "model/validate.h"
#include "parallel.h"
#include "parts/frozen.h"
#include "pipeline.h"
#include "recover/classify.h"
#include "recover/sizing.h"

struct fm_mesh {
    int64_t num_points;
    double *points;
    uint8_t *kinds;
    int64_t num_tets;
    int64_t *tets;
    int32_t *tet_regions;
    uint8_t *tet_forced, *tet_forced_kind;
    int64_t *tet_forced_ids;      /* 2 per tet */
    int64_t num_triangles;
    int64_t *triangles, *triangle_faces;
    int32_t *triangle_fragments, *triangle_positive, *triangle_negative;
    int64_t *triangle_inputs;     /* per constrained triangle: its input triangle */
    int64_t *point_edge, *point_face;
    fm_statistics stats;
    int threads;                  /* the build's workers, for the result operations */
};

void fm_mesh_free(fm_mesh *mesh)
{
    if (!mesh)
        return;
    free(mesh->points);
    free(mesh->kinds);
    free(mesh->tets);
    free(mesh->tet_regions);
    free(mesh->tet_forced);
    free(mesh->tet_forced_kind);
    free(mesh->tet_forced_ids);
    free(mesh->triangles);
    free(mesh->triangle_faces);
    free(mesh->triangle_fragments);
    free(mesh->triangle_positive);
    free(mesh->triangle_negative);
    free(mesh->triangle_inputs);
    free(mesh->point_edge);
    free(mesh->point_face);
    free(mesh);
}

/* Result tets per chunk of the quality measurement on the workers. */
#define QUALITY_CHUNK 4096

/* The figures of one chunk of result tets. */
typedef struct quality_part {
    int64_t bad, min_hist[FM_HISTOGRAM_BINS], max_hist[FM_HISTOGRAM_BINS];
    double smallest;
} quality_part;

typedef struct quality_job {
    const fm_mesh *r;
    double bad_min, bad_max;
    quality_part *parts;   /* one per chunk */
} quality_job;

static void quality_range(void *context, int64_t begin, int64_t end, int worker)
{
    (void)worker;
    const quality_job *job = context;
    const fm_mesh *r = job->r;
    quality_part *part = &job->parts[begin / QUALITY_CHUNK];
    memset(part, 0, sizeof *part);
    part->smallest = 180;
    for (int64_t t = begin; t < end; t++) {
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = &r->points[3 * r->tets[4 * t + i]];
        double lo, hi;
        fm_tet_dihedral_range(p, &lo, &hi);
        part->bad += fm_dihedral_is_bad(lo, hi, job->bad_min, job->bad_max);
        fm_dihedral_histogram_add(lo, hi, part->min_hist, part->max_hist);
        part->smallest = fmin(part->smallest, lo);
    }
}

/* The dihedral-angle histograms of the result and its bad-tet count, measured by the
 * improvement's own quality function, so that a count does not depend on whether the
 * improvement ran. The tets are measured on the workers in fixed chunks, merged in chunk
 * order: the figures do not depend on the thread count. -1 when out of memory. */
static int64_t dihedral_histograms(const fm_mesh *r, int threads, int64_t *min_hist,
                                   int64_t *max_hist, double bad_min, double bad_max,
                                   double *smallest)
{
    const int64_t chunks = r->num_tets / QUALITY_CHUNK + 1;
    quality_job job = {r, bad_min, bad_max, malloc((size_t)chunks * sizeof *job.parts)};
    if (!job.parts)
        return -1;
    fm_parallel_for(threads, r->num_tets, QUALITY_CHUNK, quality_range, &job);
    int64_t bad = 0;
    *smallest = 180;
    for (int64_t c = 0; c * QUALITY_CHUNK < r->num_tets; c++) {
        const quality_part *part = &job.parts[c];
        bad += part->bad;
        for (int i = 0; i < FM_HISTOGRAM_BINS; i++) {
            min_hist[i] += part->min_hist[i];
            max_hist[i] += part->max_hist[i];
        }
        *smallest = fmin(*smallest, part->smallest);
    }
    free(job.parts);
    return bad;
}

/* The per-point constraint of the result from the record: for an EDGE point the ends of
 * its input edge, for a FACE point its input face, for an EDGE point on a polygon's
 * diagonal (an edge whose input triangles, two or more, all belong to one face) that
 * face. point_map (NULL: the identity) takes vertices [0, num_mapped) to the result's
 * points. After boundary splits (imp->owner) each vertex has its kind and owner in imp;
 * otherwise the record's vertices are looked at, and a result point that none maps to is
 * a point the improvement inserted. */
static fm_status record_point_constraints(fm_mesh *r, const fm_constraints *con,
                                          const int64_t *point_map, int64_t num_mapped,
                                          const fm_improve_tetmesh_result *imp, fm_error *error)
{
    const size_t np = (size_t)(r->num_points ? r->num_points : 1);
    const size_t ne = (size_t)(con->num_edges ? con->num_edges : 1);
    r->point_edge = malloc(np * 2 * sizeof *r->point_edge);
    r->point_face = malloc(np * sizeof *r->point_face);
    int64_t *origin = malloc(np * sizeof *origin), *edge_face = malloc(ne * sizeof *edge_face);
    int64_t *edge_uses = calloc(ne, sizeof *edge_uses);
    if (!r->point_edge || !r->point_face || !origin || !edge_face || !edge_uses) {
        free(origin);
        free(edge_face);
        free(edge_uses);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory for the point constraints of %lld points",
                       (long long)r->num_points);
    }
    for (int64_t e = 0; e < con->num_edges; e++)
        edge_face[e] = -1;
    for (int64_t t = 0; t < con->num_triangles; t++)
        for (int k = 0; k < 3; k++) {
            const int64_t e = con->tri_edges[3 * t + k], f = con->tri_face[t];
            edge_face[e] = edge_uses[e]++ == 0 || edge_face[e] == f ? f : -2;
        }
    for (int64_t e = 0; e < con->num_edges; e++)
        if (edge_uses[e] < 2 || edge_face[e] < 0)
            edge_face[e] = -1;
    for (int64_t p = 0; p < r->num_points; p++)
        origin[p] = -1;
    /* the boundary splits of the improvement extend the record (imp->kind, imp->owner) */
    const int64_t nrec = imp && imp->owner ? num_mapped : con->num_vertices;
    for (int64_t v = 0; v < nrec; v++) {
        const int64_t p = point_map ? point_map[v] : v;
        if (p >= 0 && p < r->num_points)
            origin[p] = v;
    }
    for (int64_t p = 0; p < r->num_points; p++) {
        const int64_t v = origin[p];
        const int split = imp && imp->owner && v >= 0;
        const int kind = split ? imp->kind[v] : v >= 0 ? con->kind[v] : FM_POINT_VOLUME;
        const int64_t owner = split ? imp->owner[v] : v >= 0 ? con->owner[v] : -1;
        r->point_edge[2 * p] = r->point_edge[2 * p + 1] = -1;
        r->point_face[p] = -1;
        if (kind == FM_POINT_FACE) {
            r->point_face[p] = con->tri_face[owner];
        } else if (kind == FM_POINT_EDGE) {
            const int64_t e = owner;
            for (int k = 0; k < 2; k++) {
                const int64_t end = con->edge_vertices[2 * e + k];
                r->point_edge[2 * p + k] = point_map ? point_map[end] : end;
            }
            r->point_face[p] = edge_face[e];
        }
    }
    free(origin);
    free(edge_face);
    free(edge_uses);
    return FM_OK;
}

/* Runs the improvement in place on the classified kernel mesh with the constraint record
 * of recovery: Steiner points on an input triangle move in its plane, those on an input
 * edge along it, input points never. Point insertion appends volume points and marks the
 * free lattice/volume points it swallows in imp->removed; *region grows with the slots. */
static fm_status improve_result(fm_recovery *rec, const fm_constrained *cons, int32_t **region,
                                const fm_options *o, int frozen, fm_statistics *st,
                                fm_improve_tetmesh_result *imp, fm_error *error)
{
    const fm_constraints *con = rec->con;
    fm_improve_input in;
    fm_improve_input_default(&in);
    in.kind = con->kind;
    in.owner = con->owner;
    in.num_input_triangles = con->num_triangles;
    in.input_triangle_corners = con->tri_vertices;
    in.num_input_edges = con->num_edges;
    in.input_edge_ends = con->edge_vertices;
    in.input_triangle_edges = con->tri_edges;
    in.input_triangle_face = con->tri_face;
    in.num_triangles = cons->count;
    in.triangles = cons->vertices;
    in.triangle_input = cons->triangle;
    in.bad_min_dihedral = o->bad_min_dihedral;
    in.bad_max_dihedral = o->bad_max_dihedral;
    in.seconds_budget = o->improve_seconds;
    if (o->improve_passes > 0)
        in.max_passes = o->improve_passes;
    in.memory_limit = o->memory_limit;
    in.split = !frozen;
    in.progress = o->progress;
    in.progress_user = o->progress_user;
    fm_status s = fm_improve_tetmesh(rec->mesh, region, &in, imp, error);
    if (s != FM_OK)
        return s;
    const fm_improve_stats *is = &imp->stats;
    st->bad_before = is->bad_before;
    st->bad_after = is->bad_after;
    st->bad_forced = is->forced_after;
    memcpy(st->bad_by_cause, is->bad_by_cause_after, sizeof st->bad_by_cause);
    st->min_dihedral_unforced = is->min_dihedral_unforced_after;
    st->seconds_improve = is->seconds;
    memcpy(st->min_dihedral_before, is->min_dihedral_hist_before, sizeof st->min_dihedral_before);
    memcpy(st->min_dihedral_after, is->min_dihedral_hist_after, sizeof st->min_dihedral_after);
    memcpy(st->max_dihedral_before, is->max_dihedral_hist_before, sizeof st->max_dihedral_before);
    memcpy(st->max_dihedral_after, is->max_dihedral_hist_after, sizeof st->max_dihedral_after);
    return FM_OK;
}

/* Writes the result arrays once, from the classified (and, with imp, improved) kernel
 * mesh: the points except those the improvement swallowed, in vertex order, the tets of a
 * region, the constrained triangles renumbered alike, and the per-point constraints. */
static fm_status make_result(fm_recovery *r, const fm_constrained *con, const fm_model *model,
                             const int32_t *region, const fm_improve_tetmesh_result *imp,
                             fm_mesh *out, fm_error *error)
{
    fm_tetmesh *m = r->mesh;
    const size_t nv = (size_t)(m->num_vertices ? m->num_vertices : 1);
    int64_t *map = malloc(nv * sizeof *map);
    if (!map)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    int64_t np = 0;
    for (int64_t v = 0; v < m->num_vertices; v++)
        map[v] = imp && imp->removed[v] ? -1 : np++;
    out->num_points = np;
    out->points = malloc((size_t)(np ? np : 1) * 3 * sizeof(double));
    out->kinds = malloc((size_t)(np ? np : 1));
    int64_t nt = 0;
    for (uint32_t t = 0; t < m->num_slots; t++)
        nt += !fm_tet_is_dead(m, t) && !fm_tet_is_infinite(m, t) && region[t] >= 0;
    out->num_tets = nt;
    out->tet_regions = malloc((size_t)(nt ? nt : 1) * sizeof *out->tet_regions);
    out->tet_forced = calloc((size_t)(nt ? nt : 1), 1);
    out->tet_forced_kind = calloc((size_t)(nt ? nt : 1), 1);
    if (!out->points || !out->kinds || !out->tet_regions || !out->tet_forced ||
        !out->tet_forced_kind) {
        free(map);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory writing the result (%lld tets)", (long long)nt);
    }
    for (int64_t v = 0; v < m->num_vertices; v++) {
        if (map[v] < 0)
            continue;
        memcpy(&out->points[3 * map[v]], fm_vertex(m, (int32_t)v), 3 * sizeof(double));
        out->kinds[map[v]] = imp ? imp->kind[v] : r->con->kind[v];
    }
    /* the forced tets (few) as (result tet, slot) pairs, for their causes' ids below */
    int64_t *forced = NULL, nforced = 0, forced_cap = 0;
    /* The result's tets are written over the kernel's, in place (fm_tetmesh_tets_block):
     * a slot is read before the record written at its place, and the records are no larger
     * than the slots, so the mesh is never held twice. */
    _Static_assert(4 * sizeof(int64_t) <= sizeof(fm_tet), "a result tet fits in its slot");
    int64_t *tets = fm_tetmesh_tets_block(m);
    int64_t k = 0;
    for (uint32_t t = 0; t < m->num_slots; t++) {
        if (fm_tet_is_dead(m, t) || fm_tet_is_infinite(m, t) || region[t] < 0)
            continue;
        int32_t v[4];
        memcpy(v, m->tets[t].v, sizeof v);
        for (int i = 0; i < 4; i++)
            tets[4 * k + i] = map[v[i]];
        out->tet_forced_kind[k] = imp ? imp->forced[t] : FM_FORCED_NONE;
        out->tet_forced[k] = out->tet_forced_kind[k] != FM_FORCED_NONE;
        if (out->tet_forced[k]) {
            if (!fm_grow((void **)&forced, &forced_cap, 2 * (nforced + 1), sizeof *forced)) {
                free(map);
                free(forced);
                return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
            }
            forced[2 * nforced] = k;
            forced[2 * nforced++ + 1] = t;
        }
        out->tet_regions[k++] = region[t];
    }
    /* Nothing reads the kernel's tets past this point: their block becomes the result's
     * tets, cut to size, before the rest of the result is allocated. */
    tets = fm_tetmesh_detach_tets(m);
    out->tets = tets ? realloc(tets, (size_t)(nt ? nt : 1) * 4 * sizeof *out->tets) : NULL;
    if (!out->tets)
        out->tets = tets ? tets : malloc(4 * sizeof *out->tets);
    if (!out->tets) {
        free(map);
        free(forced);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    int64_t nc = con->count;
    out->num_triangles = nc;
    out->tet_forced_ids = malloc((size_t)(nt ? nt : 1) * 2 * sizeof *out->tet_forced_ids);
    out->triangles = malloc((size_t)(nc ? nc : 1) * 3 * sizeof *out->triangles);
    out->triangle_faces = malloc((size_t)(nc ? nc : 1) * sizeof *out->triangle_faces);
    out->triangle_fragments = malloc((size_t)(nc ? nc : 1) * sizeof(int32_t));
    out->triangle_positive = malloc((size_t)(nc ? nc : 1) * sizeof(int32_t));
    out->triangle_negative = malloc((size_t)(nc ? nc : 1) * sizeof(int32_t));
    out->triangle_inputs = malloc((size_t)(nc ? nc : 1) * sizeof *out->triangle_inputs);
    if (!out->tet_forced_ids || !out->triangles || !out->triangle_faces ||
        !out->triangle_fragments || !out->triangle_positive || !out->triangle_negative ||
        !out->triangle_inputs) {
        free(map);
        free(forced);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory writing the result (%lld tets)", (long long)nt);
    }
    for (int64_t i = 0; i < 2 * nt; i++)
        out->tet_forced_ids[i] = -1;
    /* the certificate: a cause's points are input vertices or edge ends, never swallowed
     * by the improvement */
    for (int64_t f = 0, j = 0; f < nforced; f++) {
        /* both lists are in slot order */
        while (j < imp->num_forced && imp->forced_at[j] < forced[2 * f + 1])
            j++;
        if (j == imp->num_forced || imp->forced_at[j] != forced[2 * f + 1])
            continue; /* cannot happen: every forced slot is listed */
        for (int i = 0; i < 2; i++) {
            const int64_t id = imp->forced_ids[2 * j + i];
            out->tet_forced_ids[2 * forced[2 * f] + i] = id < 0 ? -1 : map[id];
        }
    }
    free(forced);
    for (int64_t i = 0; i < nc; i++) {
        int64_t tri = con->triangle[i];
        int64_t face = r->con->tri_face[tri];
        const int64_t *v = &con->vertices[3 * i];
        const int64_t *iv = &r->con->tri_vertices[3 * tri];
        const double *A = fm_vertex(m, (int32_t)iv[0]), *B = fm_vertex(m, (int32_t)iv[1]),
                     *C = fm_vertex(m, (int32_t)iv[2]);
        int axis = fm_dominant_axis(&m->pred, A, B, C);
        int ref = fm_orient2d_axis(&m->pred, A, B, C, axis);
        int o = fm_orient2d_axis(&m->pred, fm_vertex(m, (int32_t)v[0]),
                                 fm_vertex(m, (int32_t)v[1]), fm_vertex(m, (int32_t)v[2]), axis);
        int64_t *w = &out->triangles[3 * i];
        w[0] = map[v[0]];
        w[1] = map[o * ref > 0 ? v[1] : v[2]];
        w[2] = map[o * ref > 0 ? v[2] : v[1]];
        out->triangle_faces[i] = face;
        out->triangle_inputs[i] = tri;
        out->triangle_fragments[i] = model->fragment[face];
        out->triangle_positive[i] = model->region_positive[face];
        out->triangle_negative[i] = model->region_negative[face];
    }
    fm_status s = record_point_constraints(out, r->con, map, m->num_vertices, imp, error);
    free(map);
    return s;
}

/* The region on each side of every constrained triangle, as classification found them. */
static void copy_sides(const fm_classification *cls, fm_mesh *r)
{
    size_t n = (size_t)cls->triangles.count;
    memcpy(r->triangle_negative, cls->side_negative, n * sizeof *r->triangle_negative);
    memcpy(r->triangle_positive, cls->side_positive, n * sizeof *r->triangle_positive);
}

static int cmp_xyz(const void *a, const void *b)
{
    const double *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x[k] != y[k])
            return x[k] < y[k] ? -1 : 1;
    return 0;
}

/* The lattice guard keeps lattice points off the faces, not off the vertices no face uses
 * (wells, sensors): a lattice point on such a vertex is dropped (it would be a duplicate). */
static fm_status drop_lattice_on_unused(const fm_model *model, const fm_model_triangles *tris,
                                        double *lattice, int64_t *nl, fm_error *error)
{
    const int64_t nv = model->num_vertices;
    uint8_t *used = calloc((size_t)(nv ? nv : 1), 1);
    if (!used)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t i = 0; i < 3 * tris->count; i++)
        used[tris->vertices[i]] = 1;
    int64_t nu = 0;
    for (int64_t v = 0; v < nv; v++)
        nu += !used[v];
    double *unused = nu ? malloc((size_t)nu * 3 * sizeof *unused) : NULL;
    if (nu && !unused) {
        free(used);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    nu = 0;
    for (int64_t v = 0; v < nv; v++)
        if (!used[v])
            memcpy(&unused[3 * nu++], &model->xyz[3 * v], 3 * sizeof(double));
    free(used);
    if (nu) {
        qsort(unused, (size_t)nu, 3 * sizeof *unused, cmp_xyz);
        int64_t kept = 0;
        for (int64_t i = 0; i < *nl; i++) {
            if (bsearch(&lattice[3 * i], unused, (size_t)nu, 3 * sizeof *unused, cmp_xyz))
                continue;
            memmove(&lattice[3 * kept++], &lattice[3 * i], 3 * sizeof *lattice);
        }
        *nl = kept;
    }
    free(unused);
    return FM_OK;
}

/* The state of one build, handed from stage to stage. The mesh, the Delaunay kernel and
 * the recovery keep pointers into it: it does not move during the build. */
typedef struct build {
    const fm_model *model;
    const fm_options *options;
    fm_build_mode mode;        /* zero: the default build */
    fm_statistics st;
    fm_model_triangles tris;   /* the model's faces cut into triangles */
    fm_constraints con;        /* borrows tris; kept to the end for the improvement */
    fm_sizing_points sizing;   /* the boundary sizing points, on edges and triangles of con */
    double *lattice_xyz;
    int64_t num_lattice;
    fm_tetmesh mesh;           /* model vertices, sizing points, lattice points, then
                                * Steiner points */
    fm_dt dt;
    fm_recovery rec;
    fm_classification cls;
    fm_improve_tetmesh_result improved;
    fm_mesh *result;
} build;

/* The model checks, with the build's predicates (so the statistics count every predicate
 * of the build); their by-product, the model's faces cut into triangles, is the one
 * triangulation the later stages use. */
static fm_status stage_validate(build *b, fm_error *error)
{
    return fm_model_check(b->model, &b->mesh.pred, b->mesh.threads, &b->tris, error);
}

/* The point set: the constraint record of the model's triangles (from stage_validate),
 * the lattice points, and the boundary sizing points at the lattice's local spacing
 * (uniform or adaptive). Without a lattice there is nothing for the boundary to match. */
static fm_status stage_points(build *b, fm_error *error)
{
    const fm_model *model = b->model;
    const fm_options *options = b->options;
    fm_status s = fm_constraints_init(&b->con, b->tris.count, b->tris.vertices, b->tris.face,
                                      model->num_vertices, error);
    if (s != FM_OK || options->lattice == FM_LATTICE_NONE)
        return s;
    fm_lattice_stats ls;
    memset(&ls, 0, sizeof ls);
    fm_size_field field;
    s = fm_lattice_generate(model, &b->tris, options, &b->mesh.pred, &b->lattice_xyz,
                            &b->num_lattice, &ls, &field, error);
    if (b->mode.lattice)
        *b->mode.lattice = ls;
    if (b->mode.sizing_only)
        b->num_lattice = 0;
    if (s == FM_OK)
        s = drop_lattice_on_unused(model, &b->tris, b->lattice_xyz, &b->num_lattice, error);
    if (s == FM_OK && b->mode.frozen)
        s = fm_frozen_clear_edge_balls(&b->con, model->xyz, b->mode.protect, b->lattice_xyz,
                                       &b->num_lattice, error);
    if (s == FM_OK) {
        b->st.lattice_proposed = ls.proposed;
        b->st.lattice_rejected = ls.proposed - b->num_lattice;
        b->st.lattice_inserted = b->num_lattice;
        if (!b->mode.frozen)
            s = fm_boundary_sizing(model, &b->con, &field, &b->sizing, error);
    }
    fm_size_field_free(&field);
    return s;
}

/* The Delaunay kernel takes a bare callback: this one reports through the options. */
static int delaunay_progress(void *options, fm_stage stage, double fraction)
{
    return fm_report(options, stage, fraction);
}

/* The Delaunay tetrahedralization of the model vertices, the sizing points and the
 * lattice points; two model vertices with the same coordinates are refused. */
static fm_status stage_delaunay(build *b, fm_error *error)
{
    const fm_model *model = b->model;
    const int64_t nv = model->num_vertices, ns = b->sizing.count, nl = b->num_lattice;
    if (nv + ns + nl > INT32_MAX / 2)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "the model has %lld vertices and needs %lld sizing and lattice "
                       "points; at most %d points are supported", (long long)nv,
                       (long long)(ns + nl), INT32_MAX / 2);
    const int64_t np = nv + ns + nl; /* model vertices, sizing points, lattice points */
    fm_tetmesh *mesh = &b->mesh;
    fm_status s = fm_tetmesh_reserve(mesh, np + np / 2 + 64, 7 * np + 64, error);
    if (s != FM_OK)
        return s;
    memcpy(mesh->xyz, model->xyz, (size_t)nv * 3 * sizeof(double));
    if (ns)
        memcpy(mesh->xyz + 3 * nv, b->sizing.xyz, (size_t)ns * 3 * sizeof(double));
    if (nl)
        memcpy(mesh->xyz + 3 * (nv + ns), b->lattice_xyz, (size_t)nl * 3 * sizeof(double));
    mesh->num_vertices = np;
    int32_t *dup_of = malloc((size_t)(np ? np : 1) * sizeof *dup_of);
    if (!dup_of)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    s = fm_dt_build(&b->dt, np, b->options->seed, 0, delaunay_progress, (void *)b->options,
                    dup_of, error);
    for (int64_t i = 0; i < np && s == FM_OK; i++) {
        if (dup_of[i] == i)
            continue;
        if (i >= nv || dup_of[i] >= nv) { /* the guards keep them apart */
            const int64_t j = i >= nv ? i : dup_of[i];
            s = fm_fail(error, FM_ERR_INTERNAL, -1, -1, i, -1, -1,
                        "%s point %lld coincides with point %lld",
                        j < nv + ns ? "boundary sizing" : "lattice", (long long)j,
                        (long long)(j == i ? dup_of[i] : i));
        } else {
            const double *x = &model->xyz[3 * i];
            s = fm_fail(error, FM_ERR_COINCIDENT_VERTICES, -1, -1, i, -1, -1,
                        "vertices %lld and %d have the same coordinates (%.17g, %.17g, %.17g)",
                        (long long)i, dup_of[i], x[0], x[1], x[2]);
        }
    }
    free(dup_of);
    return s;
}

/* The sizing and lattice points in the constraint record (which holds the model
 * vertices), then recovery. */
static fm_status stage_recover(build *b, fm_error *error)
{
    const int64_t nv = b->model->num_vertices, ns = b->sizing.count,
                  np = b->mesh.num_vertices;
    fm_status s = FM_OK;
    for (int64_t i = nv; i < np && s == FM_OK; i++)
        s = i < nv + ns ? fm_constraints_add_vertex(&b->con, i, b->sizing.kind[i - nv],
                                                    b->sizing.owner[i - nv], error)
                        : fm_constraints_add_vertex(&b->con, i, FM_POINT_LATTICE, -1, error);
    if (s != FM_OK)
        return s;
    fm_recovery_init(&b->rec, &b->mesh, &b->dt, &b->con);
    s = fm_recover(&b->rec, b->options, &b->st, error);
    if (s == FM_OK && b->mode.frozen)
        s = fm_frozen_check(&b->con, &b->mesh, b->model->num_vertices, b->mode.protect,
                            error);
    return s;
}

/* What the Delaunay, recovery and classification stages built and the result no longer
 * needs: the constraint record (con) and the model's triangles it borrows stay. */
static void release_recovery(build *b)
{
    fm_dt_clear(&b->dt);
    fm_tetmesh_clear(&b->mesh);
    fm_classification_free(&b->cls);
    free(b->lattice_xyz);
    b->lattice_xyz = NULL;
    fm_sizing_points_free(&b->sizing);
    fm_recovery_free(&b->rec);
}

/* Classification: every tet slot's region, the constrained triangles and their sides. */
static fm_status stage_classify(build *b, fm_error *error)
{
    fm_status s = fm_classify(&b->rec, b->model, b->options, &b->cls, &b->st, error);
    b->st.predicates = b->mesh.pred.counts;
    /* nothing after this inserts with the Delaunay kernel or reads the lattice points: their
     * memory goes before the improvement grows the mesh */
    fm_dt_clear(&b->dt);
    free(b->lattice_xyz);
    b->lattice_xyz = NULL;
    return s;
}

/* After boundary splits, the constrained triangles of the classification become the
 * improvement's, each with the input triangle and sides of the one it was split from. */
static fm_status adopt_split_triangles(fm_classification *cls, fm_improve_tetmesh_result *imp,
                                       fm_error *error)
{
    const int64_t n = imp->num_triangles;
    int64_t *input = malloc((size_t)(n ? n : 1) * sizeof *input);
    int32_t *neg = malloc((size_t)(n ? n : 1) * sizeof *neg);
    int32_t *pos = malloc((size_t)(n ? n : 1) * sizeof *pos);
    if (!input || !neg || !pos) {
        free(input);
        free(neg);
        free(pos);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    for (int64_t i = 0; i < n; i++) {
        const int64_t o = imp->triangle_origin[i];
        input[i] = cls->triangles.triangle[o];
        neg[i] = cls->side_negative[o];
        pos[i] = cls->side_positive[o];
    }
    fm_constrained *t = &cls->triangles;
    free(t->vertices);
    free(t->triangle);
    free(t->slots); /* nothing looks triangles up after the improvement */
    free(cls->side_negative);
    free(cls->side_positive);
    t->vertices = imp->triangles;
    t->triangle = input;
    t->count = t->capacity = n;
    t->slots = NULL;
    t->slot_count = 0;
    cls->side_negative = neg;
    cls->side_positive = pos;
    imp->triangles = NULL;
    return FM_OK;
}

/* The improvement, in place on the classified kernel mesh (it may grow cls.region). */
static fm_status stage_improve(build *b, fm_error *error)
{
    fm_status s = improve_result(&b->rec, &b->cls.triangles, &b->cls.region, b->options,
                                 b->mode.frozen, &b->st, &b->improved, error);
    if (s == FM_OK && b->improved.triangles)
        s = adopt_split_triangles(&b->cls, &b->improved, error);
    return s;
}

/* The result arrays, written once from the classified (and improved) kernel mesh; then
 * everything but the result goes. */
static fm_status make_output(build *b, fm_error *error)
{
    b->result = calloc(1, sizeof *b->result);
    if (!b->result)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    b->result->threads = b->mesh.threads;
    fm_status s = make_result(&b->rec, &b->cls.triangles, b->model, b->cls.region,
                              b->options->improve ? &b->improved : NULL, b->result, error);
    if (s == FM_OK)
        copy_sides(&b->cls, b->result);
    fm_improve_tetmesh_result_free(&b->improved);
    release_recovery(b);
    return s;
}

static int improves(const fm_options *options) { return options->improve; }

/* The statistics counted on the result (the improvement adds and removes points); without
 * the improvement, which measures before and after itself, the quality is measured here. */
static fm_status finish_statistics(build *b, fm_error *error)
{
    const fm_options *options = b->options;
    const fm_mesh *result = b->result;
    fm_statistics *st = &b->st;
    if (!options->improve) {
        st->bad_before = st->bad_after = dihedral_histograms(
            b->result, fm_threads_resolve(options->threads), st->min_dihedral_before,
            st->max_dihedral_before, options->bad_min_dihedral, options->bad_max_dihedral,
            &st->min_dihedral_unforced);
        if (st->bad_after < 0)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                           "out of memory measuring the quality of %lld tets",
                           (long long)result->num_tets);
        memcpy(st->min_dihedral_after, st->min_dihedral_before, sizeof st->min_dihedral_after);
        memcpy(st->max_dihedral_after, st->max_dihedral_before, sizeof st->max_dihedral_after);
        /* no certificate without the improvement: every bad tet is unforced */
        st->bad_by_cause[FM_FORCED_NONE] = st->bad_after;
    }
    int32_t max_fragment = -1;
    for (int64_t f = 0; f < b->model->num_faces; f++)
        if (b->model->fragment[f] > max_fragment)
            max_fragment = b->model->fragment[f];
    st->fragments = max_fragment + 1;
    st->points = result->num_points;
    st->tets = result->num_tets;
    st->constrained_triangles = result->num_triangles;
    memset(st->steiner, 0, sizeof st->steiner);
    for (int64_t v = 0; v < result->num_points; v++)
        st->steiner[result->kinds[v] < FM_POINT_KIND_COUNT ? result->kinds[v]
                                                           : FM_POINT_VOLUME]++;
    return FM_OK;
}

/* A stage timed by recovery or the improvement itself (they split or measure their own
 * time). */
#define SELF_TIMED ((size_t)-1)

/* Appends to a memory-limit message the stage that stopped: the caller learns where the
 * limit was met, not only by how much (edge and face recovery are one stage). */
static void name_stage(fm_error *error, fm_stage stage)
{
    if (!error)
        return;
    const char *name = stage == FM_STAGE_EDGES ? "Recovering edges and faces"
                                               : fm_stage_name(stage);
    size_t used = strlen(error->message);
    if (used + 1 < sizeof error->message)
        snprintf(error->message + used, sizeof error->message - used, " (stage: %s)", name);
}

/* The stages in the order they run. Each reports its start (an abort asked for there
 * stops the build before the stage), and its time goes to its field of fm_statistics. */
static const struct {
    fm_stage stage;
    fm_status (*run)(build *b, fm_error *error);
    int (*runs)(const fm_options *options);  /* NULL: always */
    size_t seconds;                          /* offsetof(fm_statistics, seconds_x) */
} STAGES[] = {
    {FM_STAGE_VALIDATE, stage_validate, NULL, offsetof(fm_statistics, seconds_validate)},
    {FM_STAGE_LATTICE, stage_points, NULL, offsetof(fm_statistics, seconds_lattice)},
    {FM_STAGE_DELAUNAY, stage_delaunay, NULL, offsetof(fm_statistics, seconds_delaunay)},
    {FM_STAGE_EDGES, stage_recover, NULL, SELF_TIMED},
    {FM_STAGE_CLASSIFY, stage_classify, NULL, offsetof(fm_statistics, seconds_classify)},
    {FM_STAGE_IMPROVE, stage_improve, improves, SELF_TIMED},
};

fm_status fm_mesh_build(const fm_model *model, const fm_options *options, fm_mesh **out,
                        fm_error *error)
{
    return fm_mesh_build_mode(model, options, NULL, out, error);
}

fm_status fm_mesh_build_mode(const fm_model *model, const fm_options *options,
                             const fm_build_mode *mode, fm_mesh **out, fm_error *error)
{
    fm_error_clear(error);
    if (!out)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no output handle given");
    *out = NULL;
    if (!model)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no model given");
    fm_options defaults;
    if (!options) {
        fm_options_default(&defaults);
        options = &defaults;
    }
    double t_start = fm_seconds();
    build b;
    memset(&b, 0, sizeof b);
    b.model = model;
    b.options = options;
    if (mode)
        b.mode = *mode;
    b.st.input_vertices = model->num_vertices;
    b.st.input_faces = model->num_faces;
    fm_tetmesh_init(&b.mesh);
    b.mesh.memory_limit = options->memory_limit;
    b.mesh.threads = fm_threads_resolve(options->threads);
    fm_dt_init(&b.dt, &b.mesh);

    fm_status s = FM_OK;
    for (size_t i = 0; i < sizeof STAGES / sizeof *STAGES && s == FM_OK; i++) {
        if (STAGES[i].runs && !STAGES[i].runs(options))
            continue;
        if (fm_report(options, STAGES[i].stage, 0)) {
            s = fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
            break;
        }
        double t0 = fm_seconds();
        s = STAGES[i].run(&b, error);
        if (s == FM_ERR_MEMORY_LIMIT)
            name_stage(error, STAGES[i].stage);
        if (STAGES[i].seconds != SELF_TIMED)
            *(double *)((char *)&b.st + STAGES[i].seconds) = fm_seconds() - t0;
    }
    if (s == FM_OK)
        s = make_output(&b, error);
    if (s == FM_OK)
        s = finish_statistics(&b, error);
    if (s == FM_OK) {
        b.st.seconds_total = fm_seconds() - t_start;
        b.result->stats = b.st;
        fm_report(options, FM_STAGE_DONE, 1);
    } else {
        fm_mesh_free(b.result);
        b.result = NULL;
    }
    fm_improve_tetmesh_result_free(&b.improved);
    release_recovery(&b);
    fm_constraints_clear(&b.con);
    fm_model_triangles_free(&b.tris);
    *out = b.result;
    return s;
}

int64_t fm_mesh_num_points(const fm_mesh *m) { return m ? m->num_points : 0; }
const double *fm_mesh_points(const fm_mesh *m) { return m ? m->points : NULL; }
const uint8_t *fm_mesh_point_kinds(const fm_mesh *m) { return m ? m->kinds : NULL; }
int64_t fm_mesh_num_tets(const fm_mesh *m) { return m ? m->num_tets : 0; }
const int64_t *fm_mesh_tets(const fm_mesh *m) { return m ? m->tets : NULL; }
const int32_t *fm_mesh_tet_regions(const fm_mesh *m) { return m ? m->tet_regions : NULL; }
const uint8_t *fm_mesh_tet_forced(const fm_mesh *m) { return m ? m->tet_forced : NULL; }
const uint8_t *fm_mesh_tet_forced_kind(const fm_mesh *m) { return m ? m->tet_forced_kind : NULL; }
const int64_t *fm_mesh_tet_forced_ids(const fm_mesh *m) { return m ? m->tet_forced_ids : NULL; }
const int64_t *fm_mesh_point_edge(const fm_mesh *m) { return m ? m->point_edge : NULL; }
const int64_t *fm_mesh_point_face(const fm_mesh *m) { return m ? m->point_face : NULL; }
int64_t fm_mesh_num_triangles(const fm_mesh *m) { return m ? m->num_triangles : 0; }
const int64_t *fm_mesh_triangles(const fm_mesh *m) { return m ? m->triangles : NULL; }
const int64_t *fm_mesh_triangle_faces(const fm_mesh *m) { return m ? m->triangle_faces : NULL; }
const int32_t *fm_mesh_triangle_fragments(const fm_mesh *m)
{
    return m ? m->triangle_fragments : NULL;
}
const int32_t *fm_mesh_triangle_region_positive(const fm_mesh *m)
{
    return m ? m->triangle_positive : NULL;
}
const int32_t *fm_mesh_triangle_region_negative(const fm_mesh *m)
{
    return m ? m->triangle_negative : NULL;
}
void fm_mesh_statistics(const fm_mesh *m, fm_statistics *stats)
{
    if (m && stats)
        *stats = m->stats;
}

void *fm_mesh_take_array(fm_mesh *m, fm_mesh_array which)
{
    if (!m)
        return NULL;
    void **slot[FM_ARRAY_COUNT] = {
        [FM_ARRAY_POINTS] = (void **)&m->points,
        [FM_ARRAY_POINT_KINDS] = (void **)&m->kinds,
        [FM_ARRAY_TETS] = (void **)&m->tets,
        [FM_ARRAY_TET_REGIONS] = (void **)&m->tet_regions,
        [FM_ARRAY_TRIANGLES] = (void **)&m->triangles,
        [FM_ARRAY_TRIANGLE_FRAGMENTS] = (void **)&m->triangle_fragments,
        [FM_ARRAY_TRIANGLE_REGION_POSITIVE] = (void **)&m->triangle_positive,
        [FM_ARRAY_TRIANGLE_REGION_NEGATIVE] = (void **)&m->triangle_negative,
        [FM_ARRAY_POINT_EDGE] = (void **)&m->point_edge,
        [FM_ARRAY_POINT_FACE] = (void **)&m->point_face,
        [FM_ARRAY_TET_FORCED_KIND] = (void **)&m->tet_forced_kind,
        [FM_ARRAY_TET_FORCED_IDS] = (void **)&m->tet_forced_ids,
        [FM_ARRAY_TRIANGLE_FACES] = (void **)&m->triangle_faces,
    };
    if ((int)which < 0 || which >= FM_ARRAY_COUNT)
        return NULL;
    void *array = *slot[which];
    *slot[which] = NULL;
    return array;
}

/* ---- The result operations' view (result/result.h): the arrays and counts by address.
 * Kept next to the struct so that result/ never depends on its layout. ---- */
#include "result/result.h"

int fm_mesh_threads(const fm_mesh *m)
{
    return m->threads > 0 ? m->threads : 1;
}

void fm_mesh_arrays_of(fm_mesh *m, fm_mesh_arrays *a)
{
    a->num_tets = &m->num_tets;
    a->tets = m->tets;
    a->tet_regions = m->tet_regions;
    a->tet_forced = m->tet_forced;
    a->tet_forced_kind = m->tet_forced_kind;
    a->tet_forced_ids = m->tet_forced_ids;
    a->num_triangles = &m->num_triangles;
    a->triangles = m->triangles;
    a->triangle_faces = m->triangle_faces;
    a->triangle_fragments = m->triangle_fragments;
    a->triangle_positive = m->triangle_positive;
    a->triangle_negative = m->triangle_negative;
    a->num_points = m->num_points;
    a->kinds = m->kinds;
    a->point_edge = m->point_edge;
    a->point_face = m->point_face;
    a->stats = &m->stats;
}
