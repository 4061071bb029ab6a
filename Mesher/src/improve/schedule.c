/*
 * schedule.c -- fm_improve: the schedule over the working mesh (working_mesh.c, built by
 * working_mesh_build.c): smoothing of every movable vertex, then passes over the bad tets
 * trying smoothing, flip 3-2, flip 4-4, flip 2-3, point insertion (and peel-off when
 * allowed) until nothing helps or the budget is spent, and the result arrays. The
 * statistics, the working mesh's walls and pinches and the first smoothing round run on
 * the mesh's workers with the results of the serial order (parallel.h); the passes are
 * serial.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "improve/improve_mesh.h"
#include "kernel/tet.h"

/* The first smoothing round visits only the vertices of tets whose smallest sine is below
 * this (about 17.5 degrees, just above the 15 degrees that the default thresholds make
 * safe): it lifts the bad and near-bad tets and leaves alone the near-regular bulk of a
 * lattice mesh, where smoothing costs time and removes no bad tet. */
#define SMOOTH_WORTH 0.3
/* The Steiner points put on the constraints in one run: at most one per SPLIT_SHARE
 * vertices of the mesh plus SPLIT_FLOOR, so that a model whose bad tets no split helps
 * cannot grow its boundary without end. */
#define SPLIT_SHARE 8
#define SPLIT_FLOOR 256
/* Failed split attempts allowed per split of the budget: an attempt grows cavities on
 * every side for a few candidates on each constrained edge and face of the tet, and on
 * a model whose bad tets splits cannot fix (needles that need many points) the attempts
 * would cost many times the rest of the improvement. */
#define SPLIT_TRIES 4

void fm_improve_input_default(fm_improve_input *in)
{
    memset(in, 0, sizeof *in);
    /* the thresholds and bounds are the library's defaults (fm_options_default) */
    fm_options o;
    fm_options_default(&o);
    in->bad_min_dihedral = o.bad_min_dihedral;
    in->bad_max_dihedral = o.bad_max_dihedral;
    in->seconds_budget = o.improve_seconds;
    in->max_passes = o.improve_passes;
    in->smooth = 1;
    in->flip = 1;
    in->insert = 1;
    in->smooth_worth = SMOOTH_WORTH;
    in->peel = 0;
    in->split = 1;
    in->polish = 1;
}

void fm_improve_result_free(fm_improve_result *out)
{
    if (!out)
        return;
    free(out->xyz);
    free(out->kind);
    free(out->tets);
    free(out->regions);
    free(out->bad);
    free(out->forced);
    free(out->forced_ids);
    free(out->point_map);
    memset(out, 0, sizeof *out);
}

/* ---------------------------------------------------------------- schedule */

typedef struct {
    const fm_improve_input *in;
    double t_start;
    int stopped;  /* by the time budget */
} run_state;

static int out_of_time(run_state *rs)
{
    if (rs->in->seconds_budget > 0 && fm_seconds() - rs->t_start > rs->in->seconds_budget)
        rs->stopped = 1;
    return rs->stopped;
}

/* One attempt on bad tet t: the interior operators (smoothing, flips 3-2, 4-4 and 2-3,
 * point insertion: fm_im_interior_ops), a Steiner point on the constraints (after them: it
 * adds boundary points, and a split is worth it only where they fail), and last peel-off
 * (it changes the meshed volume). Returns 1 when something was applied, 0 when nothing
 * helped, -1 out of memory. */
static int improve_tet(fm_im_mesh *m, const fm_improve_input *in, int64_t t)
{
    int r = fm_im_interior_ops(m, in, t);
    if (r != 0)
        return r;
    if (m->splits_left > 0 && m->split_tries_left > 0) {
        int kind = 0;
        if ((r = fm_im_split_boundary(m, t, &kind)) == 0)
            m->split_tries_left--;
        if (r != 0) {
            if (r > 0) {
                m->splits_left--;
                if (kind == FM_POINT_EDGE)
                    m->stats->split_edges++;
                else
                    m->stats->split_faces++;
            }
            return r;
        }
    }
    if (in->peel && (r = fm_im_peel(m, t)) != 0) {
        if (r > 0)
            m->stats->peeled++;
        return r;
    }
    return 0;
}

/* The schedule; screen (may be NULL) holds the FM_IM_SCREEN_ bits of every slot as the
 * statistics before measured them, so that the first smoothing round and the first pass
 * evaluate again only the tets changed since. */
static fm_status run(fm_im_mesh *m, const fm_improve_input *in, run_state *rs,
                     const uint8_t *screen, fm_error *error)
{
    const fm_status oom = FM_ERR_MEMORY;
    const int passes = in->max_passes > 0 ? in->max_passes : 1;
    if (in->progress && in->progress(in->progress_user, FM_STAGE_IMPROVE, 0))
        return fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
    /* the first round smooths every movable vertex of a tet worse than smooth_worth */
    uint8_t *worth = in->smooth ? calloc((size_t)(m->nv ? m->nv : 1), 1) : NULL;
    if (in->smooth && !worth)
        return fm_fail(error, oom, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t t = 0; t < fm_im_slots(m) && worth; t++)
        if (fm_im_live(m, t) &&
            (screen ? (screen[t] & FM_IM_SCREEN_WORTH) != 0 : fm_im_quality(m, t) < in->smooth_worth))
            for (int i = 0; i < 4; i++)
                worth[fm_im_tv(m, t)[i]] = 1;
    /* on the workers unless a time budget may cut the round short (the serial loop
     * checks the clock between vertices); both give the same mesh */
    int64_t *verts = NULL, nverts = 0;
    if (in->smooth && m->k->threads > 1 && !(in->seconds_budget > 0)) {
        for (int64_t v = 0; v < m->nv; v++)
            nverts += m->mode[v] != FM_IM_FIXED && worth[v];
        verts = malloc((size_t)(nverts ? nverts : 1) * sizeof *verts);
    }
    if (verts) {
        nverts = 0;
        for (int64_t v = 0; v < m->nv; v++)
            if (m->mode[v] != FM_IM_FIXED && worth[v])
                verts[nverts++] = v;
        int64_t failed;
        const int r = fm_im_smooth_round(m, verts, nverts, &m->stats->smoothed, &failed);
        free(verts);
        if (r < 0) {
            free(worth);
            return failed >= 0 ? fm_fail(error, oom, -1, -1, failed, -1, -1,
                                         "out of memory smoothing vertex %lld", (long long)failed)
                               : fm_fail(error, oom, -1, -1, -1, -1, -1,
                                         "out of memory ordering the first smoothing round");
        }
    } else if (in->smooth)
        for (int64_t v = 0; v < m->nv; v++) {
            if (m->mode[v] == FM_IM_FIXED || !worth[v])
                continue;
            const int r = fm_im_smooth_vertex(m, v);
            if (r < 0) {
                free(worth);
                return fm_fail(error, oom, -1, -1, v, -1, -1, "out of memory smoothing vertex %lld",
                               (long long)v);
            }
            m->stats->smoothed += r;
            if ((v & 1023) == 0 && out_of_time(rs)) {
                free(worth);
                return FM_OK;
            }
        }
    free(worth);
    int64_t *list = NULL, cap = 0, n = 0;
    fm_status st = FM_OK;
    int changed = 1;
    for (int pass = 0; pass < passes && changed && !rs->stopped; pass++) {
        /* the bad tets: all of them in the first pass, then those of the last pass and
         * the changed ones (nothing else can have turned bad) */
        const int full = pass == 0 || m->dirty_lost;
        const int64_t from_list = full ? 0 : n, from_dirty = full ? 0 : m->ndirty;
        const int64_t total = full ? fm_im_slots(m) : from_list + from_dirty;
        if (total > cap) {
            int64_t *l = realloc(list, (size_t)total * sizeof *l);
            if (!l) {
                free(list);
                return fm_fail(error, oom, -1, -1, -1, -1, -1, "out of memory");
            }
            list = l;
            cap = total;
        }
        /* the first pass takes the screen's answer for every tet the smoothing round did
         * not change (those are marked with moved) */
        const int screened = pass == 0 && screen && !m->dirty_lost;
        const uint32_t moved = screened ? fm_im_next_stamp(m) : 0;
        for (int64_t i = 0; i < m->ndirty && screened; i++)
            m->stamp[m->dirty[i]] = moved;
        const uint32_t seen = fm_im_next_stamp(m);
        n = 0;
        for (int64_t i = 0; i < total; i++) {
            const int64_t t = full ? i : (i < from_list ? list[i] : m->dirty[i - from_list]);
            if (!fm_im_live(m, t) || m->stamp[t] == seen)
                continue;
            if (screened && m->stamp[t] != moved ? !(screen[t] & FM_IM_SCREEN_BAD)
                                                 : !fm_im_is_bad(m, t, NULL, NULL))
                continue;
            m->stamp[t] = seen;
            list[n++] = t; /* n <= i: the entries still to be read are not overwritten */
        }
        m->ndirty = 0;
        m->dirty_lost = 0;
        if (n == 0)
            break;
        m->stats->passes++;
        changed = 0;
        for (int64_t k = 0; k < n; k++) {
            const int64_t t = list[k];
            if (!fm_im_live(m, t) || !fm_im_is_bad(m, t, NULL, NULL))
                continue;
            if (m->tried[t]) { /* tried in vain before: only worth it if something changed */
                int fresh = 0;
                for (int i = 0; i < 4; i++)
                    fresh |= m->changed[fm_im_tv(m, t)[i]] > m->tried[t];
                if (!fresh)
                    continue;
            }
            const int r = improve_tet(m, in, t);
            if (r == 0)
                m->tried[t] = m->clock;
            if (r < 0) {
                st = m->limit_hit
                         ? fm_fail(error, FM_ERR_MEMORY_LIMIT, -1, -1, -1, -1, m->reg[t],
                                   "improving tet %lld would take the working mesh over the "
                                   "memory limit of %.3g MB",
                                   (long long)t, m->memory_limit / 1e6)
                         : fm_fail(error, oom, -1, -1, -1, -1, m->reg[t],
                                   "out of memory improving tet %lld", (long long)t);
                goto done;
            }
            changed |= r;
            if ((k & 255) == 255) {
                if (out_of_time(rs))
                    break;
                if (in->progress &&
                    in->progress(in->progress_user, FM_STAGE_IMPROVE,
                                 (pass + (double)k / (double)n) / passes)) {
                    st = fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
                    goto done;
                }
            }
        }
        if (changed && pass + 1 == passes)
            rs->stopped = 1;
    }
done:
    free(list);
    return st;
}

static fm_status make_output(fm_im_mesh *m, int64_t num_input, fm_improve_result *out,
                             fm_error *error)
{
    const size_t nv = (size_t)(m->nv ? m->nv : 1), nt = (size_t)(m->live ? m->live : 1);
    out->xyz = malloc(nv * 3 * sizeof *out->xyz);
    out->kind = malloc(nv);
    int64_t *map = malloc(nv * sizeof *map);
    out->point_map = malloc((size_t)(num_input ? num_input : 1) * sizeof *out->point_map);
    out->tets = malloc(nt * 4 * sizeof *out->tets);
    out->regions = malloc(nt * sizeof *out->regions);
    out->bad = calloc(nt, 1);
    out->forced = calloc(nt, 1);
    out->forced_ids = malloc(nt * 2 * sizeof *out->forced_ids);
    const size_t slots = (size_t)fm_im_slots(m) + 1;
    uint8_t *bad = calloc(slots, 1), *forced = calloc(slots, 1);
    int64_t *ids = malloc(slots * 2 * sizeof *ids);
    if (!out->xyz || !out->kind || !map || !out->point_map || !out->tets || !out->regions ||
        !out->bad || !out->forced || !out->forced_ids || !bad || !forced || !ids) {
        free(bad);
        free(forced);
        free(ids);
        free(map);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    /* the points insertion swallowed go; the others keep their order */
    int64_t np = 0;
    for (int64_t v = 0; v < m->nv; v++) {
        map[v] = m->removed[v] ? -1 : np;
        if (m->removed[v])
            continue;
        memcpy(&out->xyz[3 * np], fm_im_x(m, v), 3 * sizeof *out->xyz);
        out->kind[np++] = m->kind[v];
    }
    out->num_points = np;
    memcpy(out->point_map, map, (size_t)num_input * sizeof *map);
    fm_im_collect(m, m->stats, 1, bad, forced, ids, NULL, 0);
    int64_t k = 0;
    for (int64_t t = 0; t < fm_im_slots(m); t++) {
        if (!fm_im_live(m, t))
            continue;
        for (int i = 0; i < 4; i++)
            out->tets[4 * k + i] = map[fm_im_tv(m, t)[i]];
        out->regions[k] = m->reg[t];
        out->bad[k] = bad[t];
        out->forced[k] = forced[t];
        for (int i = 0; i < 2; i++) /* the cause's points renumbered like the tets' */
            out->forced_ids[2 * k + i] = ids[2 * t + i] < 0 ? -1 : map[ids[2 * t + i]];
        k++;
    }
    out->num_tets = k;
    free(bad);
    free(forced);
    free(ids);
    free(map);
    return FM_OK;
}

static fm_status check_options(const fm_improve_input *in, fm_error *error)
{
    if (!(in->bad_min_dihedral >= 0 && in->bad_max_dihedral <= 180 &&
          in->bad_min_dihedral < in->bad_max_dihedral))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "bad-tet thresholds %g and %g degrees are not 0 <= min < max <= 180",
                       in->bad_min_dihedral, in->bad_max_dihedral);
    return FM_OK;
}

/* Thresholds stricter than the defaults are approached in stages of at most STAGE_STEP
 * degrees (on either threshold) from the defaults. */
#define STAGE_STEP 2.0

/* Whether a live tet is bad without a forced cause. */
static int unforced_left(const fm_im_mesh *m)
{
    for (int64_t t = 0; t < fm_im_slots(m); t++) {
        int64_t ids[2];
        if (fm_im_live(m, t) && fm_im_is_bad(m, t, NULL, NULL) &&
            fm_im_forced_cause(m, t, ids) == FM_FORCED_NONE)
            return 1;
    }
    return 0;
}

/* The schedule. When it converges at thresholds stricter than the defaults
 * (fm_options_default) but leaves unforced bad tets, again from the defaults and in steps
 * of STAGE_STEP to the thresholds: every operation refuses to add bad tets, so at strict
 * thresholds it does not lift a sliver into tets that are merely below them, and each
 * stage starts from a mesh whose tets pass the previous stage's thresholds. The attempts
 * made in vain are forgotten between stages (a tet good for one may be bad for the next);
 * the time budget spans all of them, the pass budget is per stage. A run that converges
 * without unforced bad tets, or ends on a budget, is kept as it is. */
static fm_status run_staged(fm_im_mesh *m, const fm_improve_input *in, run_state *rs,
                            const uint8_t *screen, fm_error *error)
{
    fm_status s = run(m, in, rs, screen, error);
    fm_options o;
    fm_options_default(&o);
    const double lo = in->bad_min_dihedral, hi = in->bad_max_dihedral;
    const double lo0 = fmin(lo, o.bad_min_dihedral), hi0 = fmax(hi, o.bad_max_dihedral);
    const int stages = (int)ceil(fmax(lo - lo0, hi0 - hi) / STAGE_STEP);
    for (int k = 0; k <= stages && stages > 0 && s == FM_OK; k++) {
        if ((in->seconds_budget > 0 && fm_seconds() - rs->t_start > in->seconds_budget) ||
            (k == 0 && (rs->stopped || !unforced_left(m))))
            return s;
        rs->stopped = 0;
        memset(m->tried, 0, (size_t)fm_im_slots(m) * sizeof *m->tried);
        memset(m->smooth_tried, 0, (size_t)m->nv * sizeof *m->smooth_tried);
        const double f = (double)k / stages;
        fm_im_set_thresholds(m, lo0 + f * (lo - lo0), hi0 + f * (hi - hi0));
        s = run(m, in, rs, NULL, error); /* the screen describes the mesh before the first run */
        fm_im_set_thresholds(m, lo, hi);
    }
    return s;
}

/* The input features of the forced causes (into *sharp, which m points to until the
 * caller clears it), the statistics before, the schedule, and the statistics' remaining
 * fields. */
static fm_status improve_built(fm_im_mesh *m, const fm_improve_input *in, run_state *rs,
                               fm_improve_stats *stats, fm_im_sharp *sharp, int split,
                               fm_error *error)
{
    m->stats = stats;
    fm_status s = fm_im_sharp_build(sharp, m, in, error);
    if (s != FM_OK)
        return s;
    m->sharp = sharp;
    m->splits_left = split ? m->nv / SPLIT_SHARE + SPLIT_FLOOR : 0;
    m->split_tries_left = SPLIT_TRIES * m->splits_left;
    for (int64_t v = 0; v < m->nv; v++)
        stats->movable_vertices += m->mode[v] != FM_IM_FIXED;
    /* without memory for the screen (a byte per slot, within the limit) the schedule
     * evaluates the tets itself, with the same answers */
    const uint64_t slots = (uint64_t)fm_im_slots(m) + 1;
    uint8_t *screen = !m->memory_limit || fm_im_bytes(m, m->vcap, m->scap) + slots <= m->memory_limit
                          ? calloc(slots, 1)
                          : NULL;
    fm_im_collect(m, stats, 0, NULL, NULL, NULL, screen, in->smooth_worth);
    s = run_staged(m, in, rs, screen, error);
    free(screen);
    if (s != FM_OK || rs->stopped)
        return s;
    return fm_im_polish(m, in, rs->t_start, error);
}

/* The statistics known only at the end of a run. */
static void finish_stats(fm_improve_stats *stats, const run_state *rs, int64_t points,
                         int64_t tets)
{
    stats->budget_exhausted = rs->stopped;
    stats->points = points;
    stats->tets = tets;
    stats->seconds = fm_seconds() - rs->t_start;
}

/* The last progress report of a successful run. */
static fm_status report_done(const fm_improve_input *in)
{
    if (in->progress)
        in->progress(in->progress_user, FM_STAGE_IMPROVE, 1);
    return FM_OK;
}

fm_status fm_improve(const fm_improve_input *in, fm_improve_result *out, fm_error *error)
{
    fm_error_clear(error);
    if (!out)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no result given");
    memset(out, 0, sizeof *out);
    if (!in || in->num_points < 0 || in->num_tets < 0 || in->num_triangles < 0 ||
        (in->num_points && !in->xyz) || (in->num_tets && !in->tets) ||
        (in->num_triangles && !in->triangles))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "improvement input missing or with negative counts");
    fm_status s = check_options(in, error);
    if (s != FM_OK)
        return s;
    run_state rs = {in, fm_seconds(), 0};
    fm_im_mesh m;
    fm_im_sharp sharp;
    fm_improve_stats stats;
    memset(&stats, 0, sizeof stats);
    memset(&sharp, 0, sizeof sharp);
    s = fm_im_mesh_build(&m, in, error);
    if (s == FM_OK)
        s = improve_built(&m, in, &rs, &stats, &sharp, 0, error);
    if (s == FM_OK)
        s = make_output(&m, in->num_points, out, error);
    fm_im_sharp_clear(&sharp);
    finish_stats(&stats, &rs, out->num_points, m.live);
    fm_im_mesh_clear(&m);
    if (s != FM_OK) {
        fm_improve_result_free(out);
        return s;
    }
    out->stats = stats;
    return report_done(in);
}

void fm_improve_tetmesh_result_free(fm_improve_tetmesh_result *out)
{
    if (!out)
        return;
    free(out->kind);
    free(out->removed);
    free(out->forced);
    free(out->forced_at);
    free(out->forced_ids);
    free(out->owner);
    free(out->triangles);
    free(out->triangle_origin);
    memset(out, 0, sizeof *out);
}

/* After boundary splits: the constrained triangles of the mesh, those of the input that
 * remain in input order, then the pieces made by the splits that remain, in the order they
 * were made, each with the index of the input triangle it comes from; and the per-vertex
 * owners. Nothing when no split happened. */
static fm_status split_triangles(fm_im_mesh *m, const fm_improve_input *in,
                                 fm_improve_tetmesh_result *out, fm_error *error)
{
    if (m->nmade == 0)
        return FM_OK;
    int64_t n = 0;
    for (int64_t i = 0; i < in->num_triangles; i++)
        n += fm_im_constrained_origin(m, in->triangles[3 * i], in->triangles[3 * i + 1],
                                      in->triangles[3 * i + 2]) == i;
    for (int64_t i = 0; i < m->nmade; i++)
        n += fm_im_constrained_origin(m, m->made[4 * i], m->made[4 * i + 1], m->made[4 * i + 2]) >= 0;
    out->triangles = malloc((size_t)(n ? n : 1) * 3 * sizeof *out->triangles);
    out->triangle_origin = malloc((size_t)(n ? n : 1) * sizeof *out->triangle_origin);
    out->owner = malloc((size_t)(m->nv ? m->nv : 1) * sizeof *out->owner);
    if (!out->triangles || !out->triangle_origin || !out->owner)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    int64_t k = 0;
    for (int64_t i = 0; i < in->num_triangles + m->nmade; i++) {
        const int64_t *v = i < in->num_triangles ? &in->triangles[3 * i]
                                                 : &m->made[4 * (i - in->num_triangles)];
        const int64_t origin = fm_im_constrained_origin(m, v[0], v[1], v[2]);
        if (origin < 0 || (i < in->num_triangles && origin != i))
            continue;
        int64_t *w = &out->triangles[3 * k];
        w[0] = v[0];
        w[1] = v[1];
        w[2] = v[2];
        fm_sort3(w);
        out->triangle_origin[k++] = origin;
    }
    out->num_triangles = k;
    memcpy(out->owner, m->owner, (size_t)m->nv * sizeof *out->owner);
    return FM_OK;
}

fm_status fm_improve_tetmesh(fm_tetmesh *mesh, int32_t **region, const fm_improve_input *in,
                             fm_improve_tetmesh_result *out, fm_error *error)
{
    fm_error_clear(error);
    memset(out, 0, sizeof *out);
    if (!mesh || !region || !*region || !in || !in->kind || in->num_triangles < 0 ||
        (in->num_triangles && !in->triangles))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "improvement input missing or with negative counts");
    fm_status s = check_options(in, error);
    if (s != FM_OK)
        return s;
    fm_improve_input local = *in; /* the points are the mesh's vertices */
    local.num_points = mesh->num_vertices;
    in = &local;
    run_state rs = {in, fm_seconds(), 0};
    fm_im_mesh m;
    fm_im_sharp sharp;
    fm_improve_stats stats;
    memset(&stats, 0, sizeof stats);
    memset(&sharp, 0, sizeof sharp);
    s = fm_im_mesh_attach(&m, mesh, *region, in, error);
    if (s == FM_OK)
        s = improve_built(&m, in, &rs, &stats, &sharp, in->split, error);
    if (s == FM_OK)
        s = split_triangles(&m, in, out, error);
    if (s == FM_OK) {
        const size_t slots = (size_t)fm_im_slots(&m) + 1;
        out->forced = calloc(slots, 1);
        if (!out->forced)
            s = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        else
            fm_im_collect(&m, &stats, 1, NULL, out->forced, NULL, NULL, 0);
    }
    /* the causes' ids of the (few) forced tets only: per slot they would cost 16 bytes */
    for (int64_t t = 0; t < fm_im_slots(&m) && s == FM_OK; t++)
        out->num_forced += out->forced[t] != 0;
    if (s == FM_OK && out->num_forced) {
        out->forced_at = malloc((size_t)out->num_forced * sizeof *out->forced_at);
        out->forced_ids = malloc((size_t)out->num_forced * 2 * sizeof *out->forced_ids);
        if (!out->forced_at || !out->forced_ids)
            s = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        for (int64_t t = 0, k = 0; t < fm_im_slots(&m) && s == FM_OK; t++)
            if (out->forced[t]) {
                out->forced_at[k] = t;
                fm_im_forced_cause(&m, t, &out->forced_ids[2 * k]);
                k++;
            }
    }
    fm_im_sharp_clear(&sharp);
    int64_t points = 0;
    for (int64_t v = 0; v < m.nv && s == FM_OK; v++)
        points += !m.removed[v];
    /* the region array may have grown with the mesh; kinds and removals go to the caller */
    *region = m.reg;
    out->kind = m.kind;
    out->removed = m.removed;
    m.kind = NULL;
    m.removed = NULL;
    finish_stats(&stats, &rs, points, m.live);
    fm_im_mesh_clear(&m);
    fm_tetmesh_rebuild_hints(mesh);
    if (s != FM_OK) {
        fm_improve_tetmesh_result_free(out);
        return s;
    }
    out->stats = stats;
    return report_done(in);
}
