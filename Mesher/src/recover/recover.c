/*
 * recover.c -- the recovery stage (recover.h): rounds of edge passes and a face pass until
 * nothing is missing, with Phase B (local re-triangulation) once a face pass inserts no
 * point, and the bounds that turn a recovery that does not converge into an error.
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "recover/cover.h"
#include "recover/retri.h"

/* The bound on recovery rounds (edge passes then one face pass; see fm_recover). Valid
 * models need a handful of rounds (each refines every missing triangle once), and the
 * hardest valid regression inputs a few hundred; rounds beyond this bound mean refinement
 * that does not converge (two faces at a sharp fold or pinch ping-pong their points
 * towards a common vertex), which would otherwise run up to the Steiner-point bound, a
 * full pass per round. */
#define FM_MAX_RECOVERY_ROUNDS 512

void fm_recovery_init(fm_recovery *r, fm_tetmesh *mesh, fm_dt *dt, fm_constraints *con)
{
    memset(r, 0, sizeof *r);
    r->mesh = mesh;
    r->dt = dt;
    r->con = con;
    r->last_refined = -1;
    r->local_steiner = 1;
}

void fm_recovery_free(fm_recovery *r)
{
    free(r->chain);
    r->chain = NULL;
    r->chain_cap = 0;
    free(r->star);
    r->star = NULL;
    r->star_cap = 0;
    free(r->edge_keys);
    r->edge_keys = NULL;
    fm_recovery_free_local(r);
}

static int has_face(fm_recovery *r, int64_t t)
{
    const int64_t *v = &r->con->tri_vertices[3 * t];
    return fm_recovery_has_face(r, v[0], v[1], v[2]);
}

/* Whether input triangle t (with Steiner points) is tiled by mesh triangles. */
static int covered(fm_recovery *r, int64_t t, fm_status *st, fm_error *error)
{
    int64_t *cover = NULL, cap = 0;
    int64_t n = fm_triangle_cover(r, t, &cover, &cap);
    free(cover);
    if (n == -2)
        *st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    return n >= 0;
}

/* Whether every input edge is a chain of mesh edges and every input triangle is tiled.
 * 1 yes, 0 no, -1 out of memory. */
static int all_recovered(fm_recovery *r)
{
    for (int64_t e = 0; e < r->con->num_edges; e++) {
        int64_t n = fm_edge_chain(r->con, r->mesh, e, &r->chain, &r->chain_cap);
        if (n < 0)
            return -1;
        for (int64_t i = 0; i + 1 < n; i++)
            if (!fm_mesh_has_edge(r->mesh, (int32_t)r->chain[i], (int32_t)r->chain[i + 1]))
                return 0;
    }
    int64_t *cover = NULL, cap = 0;
    int ok = 1;
    for (int64_t t = 0; t < r->con->num_triangles && ok == 1; t++) {
        int64_t n = fm_triangle_cover(r, t, &cover, &cap);
        ok = n == -2 ? -1 : n >= 0;
    }
    free(cover);
    return ok;
}

/* Phase B: applies the re-triangulations of the triangles deferred by the last face pass
 * (r->deferred). When one fails, or when afterwards an input triangle or edge is no
 * longer recovered, the mesh is restored as it was, the culprit (when unknown, every
 * deferred triangle) is marked for refinement and *restart = 1: the caller goes back to
 * Phase A. FM_ERR_RECOVERY_FAILED when restarts exceed the number of triangles. */
static fm_status recover_faces_local(fm_recovery *r, int *restart, fm_error *error)
{
    *restart = 0;
    if (r->num_deferred == 0)
        return FM_OK;
    fm_tetmesh *m = r->mesh;
    /* the snapshot: Phase A resumes on the Delaunay mesh if anything goes wrong */
    uint32_t slots = m->num_slots, free_head = m->free_head, num_free = m->num_free;
    uint32_t hint = r->dt ? r->dt->hint : 0;
    int64_t nv = m->num_vertices;
    int64_t stats[FM_RETRI_STATS];
    memcpy(stats, r->retri_stats, sizeof stats);
    fm_tet *tets = malloc((size_t)(slots ? slots : 1) * sizeof *tets);
    uint32_t *hints = malloc((size_t)(nv ? nv : 1) * sizeof *hints);
    if (!tets || !hints) {
        free(tets);
        free(hints);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory saving the mesh before local re-triangulation");
    }
    memcpy(tets, m->tets, (size_t)slots * sizeof *tets);
    memcpy(hints, m->vertex_tet, (size_t)nv * sizeof *hints);
    fm_status st = FM_OK;
    int64_t culprit = -1;
    for (int64_t i = 0; i < r->num_deferred && st == FM_OK && culprit < 0; i++) {
        int64_t t = r->deferred[i];
        if (fm_triangle_is_plain(r, t) ? has_face(r, t) : covered(r, t, &st, error))
            continue; /* made by an earlier re-triangulation */
        if (st != FM_OK)
            break;
        int done;
        st = fm_retriangulate_face(r, t, 1, &done, error);
        if (st == FM_OK && !done)
            culprit = t;
    }
    int ok = 0;
    if (st == FM_OK && culprit < 0) {
        ok = all_recovered(r);
        if (ok < 0)
            st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    if (st == FM_OK && !ok) {
        memcpy(m->tets, tets, (size_t)slots * sizeof *tets);
        memcpy(m->vertex_tet, hints, (size_t)nv * sizeof *hints);
        m->num_slots = slots;
        m->free_head = free_head;
        m->num_free = num_free;
        if (r->dt)
            r->dt->hint = hint;
        memcpy(r->retri_stats, stats, sizeof stats);
        /* each restart marks at least one triangle that was not marked: at most as many
         * restarts as triangles */
        if (culprit >= 0) {
            r->refine_mark[culprit] = 1;
        } else {
            for (int64_t i = 0; i < r->num_deferred; i++)
                r->refine_mark[r->deferred[i]] = 1;
        }
        r->retri_stats[FM_RETRI_RESTARTS]++;
        if (r->retri_stats[FM_RETRI_RESTARTS] > r->con->num_triangles + 1) {
            int64_t tt = culprit >= 0 ? culprit : r->deferred[0];
            st = fm_fail(error, FM_ERR_RECOVERY_FAILED, r->con->tri_face[tt], -1,
                         r->con->tri_vertices[3 * tt], -1, -1,
                         "face recovery did not converge: local re-triangulation was "
                         "undone %lld times (last at face %lld)",
                         (long long)r->retri_stats[FM_RETRI_RESTARTS],
                         (long long)r->con->tri_face[tt]);
        } else {
            *restart = 1;
        }
    }
    r->num_deferred = 0;
    free(tets);
    free(hints);
    return st;
}

/* The error of a recovery that did not converge in FM_MAX_RECOVERY_ROUNDS rounds, at the
 * triangle refined last. */
static fm_status not_converged(const fm_recovery *r, fm_error *error)
{
    int64_t t = r->last_refined;
    const fm_constraints *c = r->con;
    const double *x = t >= 0 ? fm_vertex(r->mesh, (int32_t)c->tri_vertices[3 * t]) : NULL;
    return fm_fail(error, FM_ERR_RECOVERY_FAILED, t >= 0 ? c->tri_face[t] : -1, -1,
                   t >= 0 ? c->tri_vertices[3 * t] : -1, -1, -1,
                   "face recovery did not converge in %d rounds of refinement: face "
                   "%lld (near (%.17g, %.17g, %.17g)) was still missing; faces probably "
                   "meet at a very sharp angle there",
                   FM_MAX_RECOVERY_ROUNDS, (long long)(t >= 0 ? c->tri_face[t] : -1),
                   x ? x[0] : 0.0, x ? x[1] : 0.0, x ? x[2] : 0.0);
}

fm_status fm_recover(fm_recovery *r, const fm_options *options, fm_statistics *stats,
                     fm_error *error)
{
    r->options = options;
    /* The Steiner-point bound scales with the input (model vertices and triangles; lattice
     * points do not count): far beyond what any valid model needs, it turns refinement
     * that runs away into an error instead of an exhausted memory. */
    int64_t input_vertices = 0;
    for (int64_t v = 0; v < r->con->num_vertices; v++)
        input_vertices += r->con->kind[v] == FM_POINT_INPUT;
    r->max_steiner = 50 * (input_vertices + r->con->num_triangles) + 100000;
    fm_status s = FM_OK;
    double seconds_edges = 0, seconds_faces = 0;
    for (int round = 0;; round++) {
        double t0 = fm_seconds();
        int64_t splits = 1;
        while (splits > 0 && s == FM_OK)
            s = fm_recover_edges_pass(r, &splits, error);
        double t1 = fm_seconds();
        seconds_edges += t1 - t0;
        if (s != FM_OK)
            break;
        int64_t added = 0;
        s = fm_recover_faces_pass(r, &added, error);
        if (s == FM_OK && added == 0) {
            /* Phase B: nothing more to insert, so the mesh may stop being Delaunay. The
             * deferred triangles (plain ones, and with r->local_steiner also those with
             * Steiner points) are re-triangulated; when that fails, the mesh is back to
             * what it was, one more triangle is marked for refinement and Phase A resumes
             * (bounded: each restart marks a new triangle). */
            r->retri_stats[FM_RETRI_DEFERRED] += r->num_deferred;
            int restart = 0;
            s = recover_faces_local(r, &restart, error);
            added = restart;
        }
        seconds_faces += fm_seconds() - t1;
        if (s != FM_OK || added == 0)
            break;
        if (round + 1 >= FM_MAX_RECOVERY_ROUNDS) {
            s = not_converged(r, error);
            break;
        }
        if (fm_report(options, FM_STAGE_FACES, 0.5)) {
            s = fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
            break;
        }
    }
    if (stats) {
        stats->seconds_edges = seconds_edges;
        stats->seconds_faces = seconds_faces;
        for (int k = 0; k < FM_RETRI_OPERATORS; k++)
            stats->local_recoveries[k] = r->retri_stats[k];
        stats->local_restarts = r->retri_stats[FM_RETRI_RESTARTS];
    }
    return s;
}
