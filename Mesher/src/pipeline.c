/*
 * pipeline.c -- fm_mesh_build: the stages in order (validate, Delaunay, recover edges and
 * faces, classify), the progress/abort plumbing, and the result arrays.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "kernel/delaunay.h"
#include "improve/improve.h"
#include "model/lattice.h"
#include "model/model.h"
#include "recover/classify.h"
#include "recover/retri.h"

/* The bound on recovery rounds (edge passes then one face pass; see the loop). */
#define FM_MAX_RECOVERY_ROUNDS 512

struct fm_mesh {
    int64_t num_points;
    double *points;
    uint8_t *kinds;
    int64_t num_tets;
    int64_t *tets;
    int32_t *tet_regions;
    uint8_t *tet_forced;
    int64_t num_triangles;
    int64_t *triangles, *triangle_faces;
    int32_t *triangle_fragments, *triangle_positive, *triangle_negative;
    int64_t *triangle_inputs;     /* per constrained triangle: its input triangle */
    int64_t *point_edge, *point_face;
    fm_statistics stats;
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

/* The dihedral-angle histograms of the result (10-degree bins). */
static int64_t dihedral_histograms(fm_mesh *r, int64_t *min_hist, int64_t *max_hist,
                                   double bad_min, double bad_max)
{
    int64_t bad = 0;
    for (int64_t t = 0; t < r->num_tets; t++) {
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = &r->points[3 * r->tets[4 * t + i]];
        double lo = 180, hi = 0;
        /* the dihedral angle at edge (i, j) between faces opposite k and l */
        static const int E[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                    {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
        for (int e = 0; e < 6; e++) {
            const double *a = p[E[e][0]], *b = p[E[e][1]], *c = p[E[e][2]], *d = p[E[e][3]];
            double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
            double n1[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                            u[0] * v[1] - u[1] * v[0]};
            double n2[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                            u[0] * w[1] - u[1] * w[0]};
            double l = sqrt((n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2]) *
                            (n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2]));
            double cosang = l > 0 ? (n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2]) / l : 1;
            if (cosang > 1)
                cosang = 1;
            if (cosang < -1)
                cosang = -1;
            double ang = acos(cosang) * (180.0 / 3.14159265358979323846);
            if (ang < lo)
                lo = ang;
            if (ang > hi)
                hi = ang;
        }
        bad += lo < bad_min || hi > bad_max;
        int bl = (int)(lo / 10), bh = (int)(hi / 10);
        min_hist[bl < 0 ? 0 : (bl >= FM_HISTOGRAM_BINS ? FM_HISTOGRAM_BINS - 1 : bl)]++;
        max_hist[bh < 0 ? 0 : (bh >= FM_HISTOGRAM_BINS ? FM_HISTOGRAM_BINS - 1 : bh)]++;
    }
    return bad;
}

static int stage_progress(void *user, fm_stage stage, double fraction)
{
    return fm_report(user, stage, fraction);
}

/* The per-point constraint of the result from the record: for an EDGE point the ends of
 * its input edge, for a FACE point its input face, for an EDGE point on a polygon's
 * diagonal (an edge whose input triangles, two or more, all belong to one face) that
 * face. point_map (NULL: the identity) takes the record's points to the result's; a
 * result point that no record point maps to is a point the improvement inserted. */
static fm_status record_point_constraints(fm_mesh *r, const fm_constraints *con,
                                          const int64_t *point_map, fm_error *error)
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
    for (int64_t v = 0; v < con->num_vertices; v++) {
        const int64_t p = point_map ? point_map[v] : v;
        if (p >= 0 && p < r->num_points)
            origin[p] = v;
    }
    for (int64_t p = 0; p < r->num_points; p++) {
        const int64_t v = origin[p];
        const int kind = v >= 0 ? con->kind[v] : FM_POINT_VOLUME;
        r->point_edge[2 * p] = r->point_edge[2 * p + 1] = -1;
        r->point_face[p] = -1;
        if (kind == FM_POINT_FACE) {
            r->point_face[p] = con->tri_face[con->owner[v]];
        } else if (kind == FM_POINT_EDGE) {
            const int64_t e = con->owner[v];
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
                                const fm_options *o, fm_statistics *st,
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
    in.num_triangles = cons->count;
    in.triangles = cons->vertices;
    in.triangle_input = cons->triangle;
    in.bad_min_dihedral = o->bad_min_dihedral;
    in.bad_max_dihedral = o->bad_max_dihedral;
    in.seconds_budget = o->improve_seconds;
    if (o->improve_passes > 0)
        in.max_passes = o->improve_passes;
    in.memory_limit = o->memory_limit;
    in.progress = o->progress;
    in.progress_user = o->progress_user;
    fm_status s = fm_improve_tetmesh(rec->mesh, region, &in, imp, error);
    if (s != FM_OK)
        return s;
    const fm_improve_stats *is = &imp->stats;
    st->bad_before = is->bad_before;
    st->bad_after = is->bad_after;
    st->bad_forced = is->forced_after;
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
    out->tets = malloc((size_t)(nt ? nt : 1) * 4 * sizeof *out->tets);
    out->tet_regions = malloc((size_t)(nt ? nt : 1) * sizeof *out->tet_regions);
    out->tet_forced = calloc((size_t)(nt ? nt : 1), 1);
    int64_t nc = con->count;
    out->num_triangles = nc;
    out->triangles = malloc((size_t)(nc ? nc : 1) * 3 * sizeof *out->triangles);
    out->triangle_faces = malloc((size_t)(nc ? nc : 1) * sizeof *out->triangle_faces);
    out->triangle_fragments = malloc((size_t)(nc ? nc : 1) * sizeof(int32_t));
    out->triangle_positive = malloc((size_t)(nc ? nc : 1) * sizeof(int32_t));
    out->triangle_negative = malloc((size_t)(nc ? nc : 1) * sizeof(int32_t));
    out->triangle_inputs = malloc((size_t)(nc ? nc : 1) * sizeof *out->triangle_inputs);
    if (!out->points || !out->kinds || !out->tets || !out->tet_regions || !out->tet_forced ||
        !out->triangles || !out->triangle_faces || !out->triangle_fragments ||
        !out->triangle_positive || !out->triangle_negative || !out->triangle_inputs) {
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
    int64_t k = 0;
    for (uint32_t t = 0; t < m->num_slots; t++) {
        if (fm_tet_is_dead(m, t) || fm_tet_is_infinite(m, t) || region[t] < 0)
            continue;
        for (int i = 0; i < 4; i++)
            out->tets[4 * k + i] = map[m->tets[t].v[i]];
        out->tet_forced[k] = imp ? imp->forced[t] : 0;
        out->tet_regions[k++] = region[t];
    }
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
    fm_status s = record_point_constraints(out, r->con, map, error);
    free(map);
    return s;
}

/* For an unlabelled model: the region on each side of every constrained triangle, read
 * from the two tets that share it. */
static fm_status unlabelled_sides(fm_recovery *rec, const fm_constrained *con,
                                  const int32_t *region, fm_mesh *r, fm_error *error)
{
    fm_tetmesh *m = rec->mesh;
    for (int64_t i = 0; i < con->count; i++) {
        const int64_t *v = &con->vertices[3 * i];
        int32_t side[2] = {FM_EXTERIOR, FM_EXTERIOR}; /* negative, positive */
        int64_t n = fm_vertex_star(m, (int32_t)v[0], &rec->star, &rec->star_cap);
        if (n < 0)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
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
                int sgn = fm_side_of_triangle(rec, t, f, con->triangle[i]);
                side[sgn > 0] = fm_tet_is_infinite(m, t) ? FM_EXTERIOR : region[t];
            }
        }
        r->triangle_negative[i] = side[0];
        r->triangle_positive[i] = side[1];
    }
    return FM_OK;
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

fm_status fm_mesh_build(const fm_model *model, const fm_options *options, fm_mesh **out,
                        fm_error *error)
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
    fm_statistics st;
    memset(&st, 0, sizeof st);
    st.input_vertices = model->num_vertices;
    st.input_faces = model->num_faces;

    if (fm_report(options, FM_STAGE_VALIDATE, 0))
        return fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
    fm_status s = fm_model_validate(model, error);
    if (s != FM_OK)
        return s;
    double t_valid = fm_seconds();
    st.seconds_validate = t_valid - t_start;

    fm_tetmesh mesh;
    fm_tetmesh_init(&mesh);
    mesh.memory_limit = options->memory_limit;
    fm_dt dt;
    fm_dt_init(&dt, &mesh);
    fm_model_triangles tris = {0};
    fm_constraints con;
    memset(&con, 0, sizeof con);
    fm_constrained cons;
    memset(&cons, 0, sizeof cons);
    int32_t *dup_of = NULL, *region = NULL;
    fm_improve_tetmesh_result improved;
    memset(&improved, 0, sizeof improved);
    double *lattice_xyz = NULL;
    int64_t nl = 0;
    fm_mesh *result = NULL;
    fm_recovery rec;
    memset(&rec, 0, sizeof rec);

    s = fm_model_triangulate(model, &mesh.pred, &tris, error);
    if (s != FM_OK)
        goto done;
    int64_t nv = model->num_vertices;
    double t_lattice = fm_seconds();
    if (options->lattice != FM_LATTICE_NONE) {
        fm_lattice_stats ls;
        memset(&ls, 0, sizeof ls);
        s = fm_lattice_generate(model, &tris, options, &mesh.pred, &lattice_xyz, &nl, &ls, error);
        if (s != FM_OK)
            goto done;
        s = drop_lattice_on_unused(model, &tris, lattice_xyz, &nl, error);
        if (s != FM_OK)
            goto done;
        st.lattice_proposed = ls.proposed;
        st.lattice_rejected = ls.proposed - nl;
        st.lattice_inserted = nl;
    }
    st.seconds_lattice = fm_seconds() - t_lattice;
    if (nv + nl > INT32_MAX / 2) {
        s = fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                    "the model has %lld vertices; at most %d are supported", (long long)nv,
                    INT32_MAX / 2);
        goto done;
    }
    int64_t np = nv + nl; /* model vertices, then lattice points */
    s = fm_tetmesh_reserve(&mesh, np + np / 2 + 64, 7 * np + 64, error);
    if (s != FM_OK)
        goto done;
    memcpy(mesh.xyz, model->xyz, (size_t)nv * 3 * sizeof(double));
    if (nl)
        memcpy(mesh.xyz + 3 * nv, lattice_xyz, (size_t)nl * 3 * sizeof(double));
    mesh.num_vertices = np;
    dup_of = malloc((size_t)(np ? np : 1) * sizeof *dup_of);
    if (!dup_of) {
        s = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        goto done;
    }
    s = fm_dt_build(&dt, np, options->seed, 0, stage_progress, (void *)options, dup_of, error);
    if (s != FM_OK)
        goto done;
    for (int64_t i = 0; i < np; i++)
        if (dup_of[i] != i) {
            if (i >= nv || dup_of[i] >= nv) {
                s = fm_fail(error, FM_ERR_INTERNAL, -1, -1, i, -1, -1,
                            "lattice point %lld coincides with point %d", (long long)i,
                            dup_of[i]);
                goto done;
            }
            const double *x = &model->xyz[3 * i];
            s = fm_fail(error, FM_ERR_COINCIDENT_VERTICES, -1, -1, i, -1, -1,
                        "vertices %lld and %d have the same coordinates (%.17g, %.17g, %.17g)",
                        (long long)i, dup_of[i], x[0], x[1], x[2]);
            goto done;
        }
    double t_delaunay = fm_seconds();
    st.seconds_delaunay = t_delaunay - t_valid;

    s = fm_constraints_init(&con, tris.count, tris.vertices, tris.face, np, error);
    if (s != FM_OK)
        goto done;
    for (int64_t i = nv; i < np; i++)
        con.kind[i] = FM_POINT_LATTICE;
    rec.mesh = &mesh;
    rec.dt = &dt;
    rec.con = &con;
    rec.max_steiner = 50 * (nv + tris.count) + 100000;
    rec.last_refined = -1;
    rec.progress = stage_progress;
    rec.progress_user = (void *)options;
    double t_edges_total = 0, t_faces_total = 0;
    for (int round = 0;; round++) {
        double t0 = fm_seconds();
        rec.local_steiner = round >= FM_LOCAL_STEINER_ROUND;
        int64_t splits = 1;
        while (splits > 0 && s == FM_OK)
            s = fm_recover_edges_pass(&rec, &splits, error);
        double t1 = fm_seconds();
        t_edges_total += t1 - t0;
        if (s != FM_OK)
            goto done;
        int64_t added = 0;
        s = fm_recover_faces_pass(&rec, &added, error);
        if (s == FM_OK && added == 0) {
            /* Phase B: nothing more to insert, so the mesh may stop being Delaunay. The
             * deferred triangles (plain ones, and from round FM_LOCAL_STEINER_ROUND on
             * also those with Steiner points) are re-triangulated; when that fails, the
             * mesh is back to what it was, one more triangle is marked for refinement and
             * Phase A resumes (bounded: each restart marks a new triangle). */
            rec.retri_stats[FM_RETRI_DEFERRED] += rec.num_deferred;
            int restart = 0;
            s = fm_recover_faces_local(&rec, &restart, error);
            added = restart;
        }
        t_faces_total += fm_seconds() - t1;
        if (s != FM_OK)
            goto done;
        if (added == 0)
            break;
        /* Every shared model needs at most 5 rounds (each refines every missing triangle
         * once), the slowest valid model the fuzzer made 382; rounds beyond this bound mean
         * refinement that does not converge (two faces at a sharp fold or pinch ping-pong
         * their points towards a common vertex), which would otherwise run up to the
         * Steiner-point bound, a full pass per round. */
        if (round + 1 >= FM_MAX_RECOVERY_ROUNDS) {
            int64_t t = rec.last_refined;
            const double *x = t >= 0 ? fm_vertex(&mesh, (int32_t)tris.vertices[3 * t]) : NULL;
            s = fm_fail(error, FM_ERR_RECOVERY_FAILED, t >= 0 ? tris.face[t] : -1, -1,
                        t >= 0 ? tris.vertices[3 * t] : -1, -1, -1,
                        "face recovery did not converge in %d rounds of refinement: face "
                        "%lld (near (%.17g, %.17g, %.17g)) was still missing; faces probably "
                        "meet at a very sharp angle there",
                        FM_MAX_RECOVERY_ROUNDS, (long long)(t >= 0 ? tris.face[t] : -1),
                        x ? x[0] : 0.0, x ? x[1] : 0.0, x ? x[2] : 0.0);
            goto done;
        }
        if (fm_report(options, FM_STAGE_FACES, 0.5)) {
            s = fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
            goto done;
        }
    }
    st.seconds_edges = t_edges_total;
    st.seconds_faces = t_faces_total;

    double t_classify = fm_seconds();
    if (fm_report(options, FM_STAGE_CLASSIFY, 0)) {
        s = fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
        goto done;
    }
    s = fm_collect_constrained(&rec, &cons, error);
    if (s != FM_OK)
        goto done;
    region = malloc((size_t)(mesh.num_slots ? mesh.num_slots : 1) * sizeof *region);
    if (!region) {
        s = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        goto done;
    }
    int labelled = model->num_faces > 0 && model->region_positive[0] != FM_UNLABELLED;
    fm_face_labels labels = {model->region_positive, model->region_negative, labelled};
    int32_t num_regions = 0;
    s = fm_classify(&rec, &cons, &labels, region, &num_regions, error);
    if (s != FM_OK)
        goto done;
    result = calloc(1, sizeof *result);
    if (!result) {
        s = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        goto done;
    }
    if (num_regions == 0) {
        s = fm_fail(error, FM_ERR_OPEN_REGION, -1, -1, -1, -1, -1,
                    "the faces enclose no region: every tet is outside (is the surface "
                    "closed? are the region labels on the right sides?)");
        goto done;
    }
    st.seconds_classify = fm_seconds() - t_classify;
    st.predicates = mesh.pred.counts;
    for (int k = 0; k < FM_RETRI_OPERATORS; k++)
        st.local_recoveries[k] = rec.retri_stats[k];
    st.local_restarts = rec.retri_stats[FM_RETRI_RESTARTS];
    /* The kernel mesh is the improvement's mesh and then the result's source: only the
     * Delaunay stage's helpers go now. */
    fm_dt_clear(&dt);
    free(dup_of);
    dup_of = NULL;
    free(lattice_xyz);
    lattice_xyz = NULL;
    free(rec.chain);
    rec.chain = NULL;
    if (options->improve) {
        if (fm_report(options, FM_STAGE_IMPROVE, 0)) {
            s = fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
            goto done;
        }
        s = improve_result(&rec, &cons, &region, options, &st, &improved, error);
        if (s != FM_OK)
            goto done;
    }
    s = make_result(&rec, &cons, model, region, options->improve ? &improved : NULL, result,
                    error);
    fm_improve_tetmesh_result_free(&improved);
    if (s != FM_OK)
        goto done;
    if (!labelled) { /* the triangles' sides are the regions found by flood fill */
        s = unlabelled_sides(&rec, &cons, region, result, error);
        if (s != FM_OK)
            goto done;
    }
    if (!options->improve) { /* the improvement measures before and after itself */
        st.bad_before = st.bad_after = dihedral_histograms(
            result, st.min_dihedral_before, st.max_dihedral_before, options->bad_min_dihedral,
            options->bad_max_dihedral);
        memcpy(st.min_dihedral_after, st.min_dihedral_before, sizeof st.min_dihedral_after);
        memcpy(st.max_dihedral_after, st.max_dihedral_before, sizeof st.max_dihedral_after);
    }
    int32_t max_fragment = -1;
    for (int64_t f = 0; f < model->num_faces; f++)
        if (model->fragment[f] > max_fragment)
            max_fragment = model->fragment[f];
    st.fragments = max_fragment + 1;
    st.regions = num_regions;
    st.points = result->num_points;
    st.tets = result->num_tets;
    st.constrained_triangles = result->num_triangles;
    /* counted on the result: the improvement adds and removes points */
    memset(st.steiner, 0, sizeof st.steiner);
    for (int64_t v = 0; v < result->num_points; v++)
        st.steiner[result->kinds[v] < FM_POINT_KIND_COUNT ? result->kinds[v] : FM_POINT_VOLUME]++;
    st.seconds_total = fm_seconds() - t_start;
    result->stats = st;
    fm_report(options, FM_STAGE_DONE, 1);
done:
    if (s != FM_OK) {
        fm_mesh_free(result);
        result = NULL;
    }
    free(region);
    fm_improve_tetmesh_result_free(&improved);
    free(dup_of);
    free(lattice_xyz);
    free(rec.chain);
    free(rec.star);
    fm_recovery_free_local(&rec);
    fm_constrained_free(&cons);
    fm_constraints_clear(&con);
    fm_model_triangles_free(&tris);
    fm_dt_clear(&dt);
    fm_tetmesh_clear(&mesh);
    *out = result;
    return s;
}

int64_t fm_mesh_num_points(const fm_mesh *m) { return m ? m->num_points : 0; }
const double *fm_mesh_points(const fm_mesh *m) { return m ? m->points : NULL; }
const uint8_t *fm_mesh_point_kinds(const fm_mesh *m) { return m ? m->kinds : NULL; }
int64_t fm_mesh_num_tets(const fm_mesh *m) { return m ? m->num_tets : 0; }
const int64_t *fm_mesh_tets(const fm_mesh *m) { return m ? m->tets : NULL; }
const int32_t *fm_mesh_tet_regions(const fm_mesh *m) { return m ? m->tet_regions : NULL; }
const uint8_t *fm_mesh_tet_forced(const fm_mesh *m) { return m ? m->tet_forced : NULL; }
int64_t fm_mesh_num_triangles(const fm_mesh *m) { return m ? m->num_triangles : 0; }
const int64_t *fm_mesh_triangles(const fm_mesh *m) { return m ? m->triangles : NULL; }
const int64_t *fm_mesh_triangle_faces(const fm_mesh *m) { return m ? m->triangle_faces : NULL; }
const int64_t *fm_mesh_point_edge(const fm_mesh *m) { return m ? m->point_edge : NULL; }
const int64_t *fm_mesh_point_face(const fm_mesh *m) { return m ? m->point_face : NULL; }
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
