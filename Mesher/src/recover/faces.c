/*
 * faces.c -- face recovery: an input triangle is recovered when the mesh triangles whose
 * vertices all lie on it (by the constraint record) tile it; when they do not, one
 * Steiner point is added on it (or on its boundary) where the tiling has a gap.
 *
 * Tiling is decided combinatorially (cover.h); the gap is read from its edge counts.
 *
 * A missing plain triangle (no Steiner point on it or its edges) whose edges are mesh
 * edges is not refined when local re-triangulation (retri.c) can recover it: it is
 * deferred to Phase B, after the last Steiner point, because re-triangulation leaves the
 * mesh non-Delaunay and the insertion kernel needs a Delaunay mesh. With
 * r->local_steiner, so is a missing triangle with Steiner points (its edges are chains of
 * mesh edges after the edge passes): refining two such triangles that meet at a sharp
 * dihedral angle may never converge, their re-triangulation needs no new point. When its
 * re-triangulation fails, its Steiner point goes where a mesh edge that made it fail
 * crosses it (fm_retri_crossing_point) rather than into the tiling's gap, which may be far
 * from the crossing edges and leave them in place pass after pass. A triangle whose edges
 * are not all chains of mesh edges after a point of this pass waits for the next round's
 * edge passes.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "recover/cover.h"
#include "recover/retri.h"

/* A triangle left to refinement alone gets up to this many Steiner points in one face
 * pass while it has at most FM_REFINE_BATCH_OWN vertices (corners, edge chains, points
 * inside; see fm_recover_faces_pass), then one per pass: a triangle that refinement does
 * not converge on (a pinch) reaches the bound on rounds with at most about
 * FM_REFINE_BATCH_OWN more points than at one per pass, and each pass costs the more,
 * the more points it has. */
#define FM_REFINE_PER_PASS 8
#define FM_REFINE_BATCH_OWN 64

/* ---------------------------------------------------------------------------------- */
/* Where to put the Steiner point                                                      */
/* ---------------------------------------------------------------------------------- */

static const double *P(fm_recovery *r, int64_t v) { return fm_vertex(r->mesh, (int32_t)v); }

static double dist2(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return dx * dx + dy * dy + dz * dz;
}

/* The circumcentre of the 3D triangle abc (in its plane); 0 when it is degenerate. */
static int circumcentre(const double *a, const double *b, const double *c, double out[3])
{
    double u[3], v[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
    }
    w[0] = u[1] * v[2] - u[2] * v[1];
    w[1] = u[2] * v[0] - u[0] * v[2];
    w[2] = u[0] * v[1] - u[1] * v[0];
    double ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    if (!(ww > 0))
        return 0;
    double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    double vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    /* c = a + (|u|^2 (v x w) + |v|^2 (w x u)) / (2 |w|^2) */
    double vxw[3] = {v[1] * w[2] - v[2] * w[1], v[2] * w[0] - v[0] * w[2], v[0] * w[1] - v[1] * w[0]};
    double wxu[3] = {w[1] * u[2] - w[2] * u[1], w[2] * u[0] - w[0] * u[2], w[0] * u[1] - w[1] * u[0]};
    for (int k = 0; k < 3; k++)
        out[k] = a[k] + (uu * vxw[k] + vv * wxu[k]) / (2 * ww);
    return isfinite(out[0]) && isfinite(out[1]) && isfinite(out[2]);
}

/* The edge of the input triangle that a boundary subsegment (a, b) lies on. */
static int64_t subsegment_edge(fm_recovery *r, const fm_cover_scratch *s, int64_t t, int64_t a,
                               int64_t b)
{
    const fm_cover_member *ma = fm_cover_find_member(s, a), *mb = fm_cover_find_member(s, b);
    int common = (ma ? ma->edges : 0) & (mb ? mb->edges : 0);
    for (int k = 0; k < 3; k++)
        if (common & (1 << k))
            return r->con->tri_edges[3 * t + k];
    return -1;
}

static fm_status split_boundary(fm_recovery *r, const fm_cover_scratch *s, int64_t t, int64_t a,
                                int64_t b, int *inserted, fm_error *error)
{
    int64_t e = subsegment_edge(r, s, t, a, b);
    if (e < 0)
        return fm_fail(error, FM_ERR_INTERNAL, -1, -1, a, -1, -1,
                       "subsegment %lld-%lld is on no edge of its triangle", (long long)a,
                       (long long)b);
    return fm_split_subsegment(r, e, a, b, inserted, error);
}

/* The boundary subsegment of the gathered triangle whose diametral ball holds x (the
 * longest of them; its first index in s->boundary), -1 when none does. */
static int64_t encroached(fm_recovery *r, const fm_cover_scratch *s, const double *x)
{
    int64_t enc = -1;
    double enc_len = 0;
    for (int64_t i = 0; i < s->boundary_len; i += 2) {
        const double *p = P(r, s->boundary[i]), *q = P(r, s->boundary[i + 1]);
        double mid[3] = {0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])};
        double l2 = dist2(p, q);
        if (dist2(x, mid) < 0.25 * l2 && l2 > enc_len) {
            enc = i;
            enc_len = l2;
        }
    }
    return enc;
}

/* Adds one Steiner point for the uncovered triangle t. */
static fm_status refine_triangle(fm_recovery *r, fm_cover_scratch *s, int64_t t, fm_error *error)
{
    fm_predicates *pred = &r->mesh->pred;
    const int64_t *tv = &r->con->tri_vertices[3 * t];
    /* copies: an insertion may move the mesh's coordinate array */
    double A[3], B[3], C[3];
    memcpy(A, P(r, tv[0]), sizeof A);
    memcpy(B, P(r, tv[1]), sizeof B);
    memcpy(C, P(r, tv[2]), sizeof C);
    int axis = fm_dominant_axis(pred, A, B, C);
    int tri_sign = axis >= 0 ? fm_orient2d_axis(pred, A, B, C, axis) : 0;
    int64_t face = r->con->tri_face[t];
    if (tri_sign == 0)
        return fm_fail(error, FM_ERR_ZERO_AREA, face, -1, -1, -1, -1,
                       "face %lld has a degenerate triangle", (long long)face);
    /* The frontier: a boundary subsegment no mesh triangle uses, else an inner edge used
     * once; the gap is on its open side. */
    const fm_cover_edge *front = NULL;
    for (int64_t i = 0; i < s->edge_len && !front; i++)
        if (s->edges[i].boundary && s->edges[i].count == 0)
            front = &s->edges[i];
    for (int64_t i = 0; i < s->edge_len && !front; i++)
        if (!s->edges[i].boundary && s->edges[i].count == 1)
            front = &s->edges[i];
    int inserted = 0;
    fm_status st = FM_OK;
    if (front) {
        double u[3], v[3];
        memcpy(u, P(r, front->a), sizeof u);
        memcpy(v, P(r, front->b), sizeof v);
        int open;
        if (front->boundary) { /* the open side is the triangle's interior */
            const double *inner = NULL;
            for (int k = 0; k < 3 && !inner; k++) {
                const fm_cover_member *mb = fm_cover_find_member(s, tv[k]);
                const fm_cover_member *ma = fm_cover_find_member(s, front->a);
                const fm_cover_member *mc = fm_cover_find_member(s, front->b);
                if (!(mb->edges & ma->edges & mc->edges))
                    inner = P(r, tv[k]);
            }
            open = inner ? fm_orient2d_axis(pred, u, v, inner, axis) : 0;
        } else {
            open = -fm_orient2d_axis(pred, u, v, P(r, front->third), axis);
        }
        int64_t best = -1;
        double best_cos = 2;
        for (int64_t i = 0; open != 0 && i < s->set_len; i++) {
            int64_t w = s->set[i].v;
            if (w == front->a || w == front->b)
                continue;
            const double *pw = P(r, w);
            if (fm_orient2d_axis(pred, u, v, pw, axis) != open)
                continue;
            double x[3], y[3];
            for (int k = 0; k < 3; k++) {
                x[k] = u[k] - pw[k];
                y[k] = v[k] - pw[k];
            }
            double cosv = (x[0] * y[0] + x[1] * y[1] + x[2] * y[2]) /
                          sqrt((x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) *
                               (y[0] * y[0] + y[1] * y[1] + y[2] * y[2]));
            if (cosv < best_cos) {
                best_cos = cosv;
                best = w;
            }
        }
        double cc[3];
        if (best >= 0 && circumcentre(u, v, P(r, best), cc)) {
            /* A circumcentre that encroaches on the triangle's boundary splits the
             * boundary instead. */
            int64_t enc = encroached(r, s, cc);
            if (enc >= 0)
                return split_boundary(r, s, t, s->boundary[enc], s->boundary[enc + 1],
                                      &inserted, error);
            int in = fm_orient2d_axis(pred, A, B, cc, axis) == tri_sign &&
                     fm_orient2d_axis(pred, B, C, cc, axis) == tri_sign &&
                     fm_orient2d_axis(pred, C, A, cc, axis) == tri_sign;
            if (in) {
                st = fm_recovery_insert(r, cc, FM_POINT_FACE, t, &inserted, error);
                if (st != FM_OK || inserted)
                    return st;
            }
            double pw[3];
            memcpy(pw, P(r, best), sizeof pw);
            double g[3];
            for (int k = 0; k < 3; k++)
                g[k] = (u[k] + v[k] + pw[k]) / 3.0;
            st = fm_recovery_insert(r, g, FM_POINT_FACE, t, &inserted, error);
            if (st != FM_OK || inserted)
                return st;
        }
        if (front->boundary) {
            st = split_boundary(r, s, t, front->a, front->b, &inserted, error);
            if (st != FM_OK || inserted)
                return st;
        }
    }
    /* No usable frontier: split the longest boundary subsegment. */
    int64_t longest = -1;
    double longest_len = -1;
    for (int64_t i = 0; i < s->boundary_len; i += 2) {
        double l2 = dist2(P(r, s->boundary[i]), P(r, s->boundary[i + 1]));
        if (l2 > longest_len) {
            longest_len = l2;
            longest = i;
        }
    }
    if (longest >= 0) {
        st = split_boundary(r, s, t, s->boundary[longest], s->boundary[longest + 1], &inserted,
                            error);
        if (st != FM_OK || inserted)
            return st;
    }
    return fm_fail(error, FM_ERR_RECOVERY_FAILED, face, -1, tv[0], -1, -1,
                   "face %lld (triangle %lld-%lld-%lld) could not be recovered: no Steiner "
                   "point could be placed on it",
                   (long long)face, (long long)tv[0], (long long)tv[1], (long long)tv[2]);
}

/* Whether plain triangle t can wait for Phase B: its edges are mesh edges and a dry run
 * of the local re-triangulation succeeds on the current mesh. */
static fm_status can_defer(fm_recovery *r, int64_t t, int *defer, fm_error *error)
{
    *defer = 0;
    const int64_t *v = &r->con->tri_vertices[3 * t];
    if (r->refine_mark[t])
        return FM_OK;
    for (int k = 0; k < 3; k++)
        if (!fm_mesh_has_edge(r->mesh, (int32_t)v[k], (int32_t)v[(k + 1) % 3]))
            return FM_OK;
    return fm_retriangulate_face(r, t, 0, defer, error);
}

/* Appends triangle t to the ones Phase B re-triangulates; 0 when out of memory. */
static int push_deferred(fm_recovery *r, int64_t t)
{
    if (r->num_deferred == r->deferred_cap) {
        int64_t cap = r->deferred_cap ? 2 * r->deferred_cap : 32;
        int64_t *d = realloc(r->deferred, (size_t)cap * sizeof *d);
        if (!d)
            return 0;
        r->deferred = d;
        r->deferred_cap = cap;
    }
    r->deferred[r->num_deferred++] = t;
    return 1;
}

/* Whether every edge of input triangle t is a chain of mesh edges. 1 yes, 0 no, -1 out of
 * memory. */
static int edges_recovered(fm_recovery *r, int64_t t)
{
    for (int k = 0; k < 3; k++) {
        int64_t n = fm_edge_chain(r->con, r->mesh, r->con->tri_edges[3 * t + k], &r->chain,
                                  &r->chain_cap);
        if (n < 0)
            return -1;
        for (int64_t i = 0; i + 1 < n; i++)
            if (!fm_mesh_has_edge(r->mesh, (int32_t)r->chain[i], (int32_t)r->chain[i + 1]))
                return 0;
    }
    return 1;
}

fm_status fm_recover_faces_pass(fm_recovery *r, int64_t *insertions, fm_error *error)
{
    *insertions = 0;
    r->num_deferred = 0;
    if (!r->refine_mark) {
        size_t n = (size_t)(r->con->num_triangles ? r->con->num_triangles : 1);
        r->refine_mark = calloc(n, 1);
        r->steiner_tries = calloc(n, 1);
        r->retri_sig = calloc(n, sizeof *r->retri_sig);
        if (!r->refine_mark || !r->steiner_tries || !r->retri_sig)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    fm_cover_scratch s = {0};
    fm_status st = FM_OK;
    for (int64_t t = 0; t < r->con->num_triangles && st == FM_OK; t++) {
        if (fm_triangle_is_plain(r, t)) {
            const int64_t *v = &r->con->tri_vertices[3 * t];
            if (fm_mesh_has_face(r->mesh, (int32_t)v[0], (int32_t)v[1], (int32_t)v[2], &r->star,
                                 &r->star_cap))
                continue;
            int defer;
            st = can_defer(r, t, &defer, error);
            if (st != FM_OK)
                break;
            if (defer) {
                if (!push_deferred(r, t)) {
                    st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
                    break;
                }
                continue;
            }
        }
        if (!fm_cover_gather(r, &s, t) || !fm_cover_collect(r, &s)) {
            st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
            break;
        }
        if (fm_cover_tiles(&s))
            continue;
        /* The edge passes before this pass left every input edge a chain of mesh edges:
         * a triangle with an edge that is not is next to a point this pass inserted, and
         * waits for the next round's edge passes (which this insertion guarantees) rather
         * than being refined, or failing a re-triangulation, on edges about to change. */
        if (*insertions > 0) {
            int rec = edges_recovered(r, t);
            if (rec < 0) {
                st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
                break;
            }
            if (!rec)
                continue;
        }
        if (r->local_steiner && !r->refine_mark[t] &&
            r->steiner_tries[t] < FM_LOCAL_STEINER_TRIES && !fm_triangle_is_plain(r, t)) {
            int defer;
            st = fm_retriangulate_face(r, t, 0, &defer, error);
            if (st != FM_OK)
                break;
            /* only a refused filling counts: a triangle that stays fillable stays
             * deferred, however often its cavity changes */
            if (!defer)
                r->steiner_tries[t]++;
            if (defer) {
                if (!push_deferred(r, t)) {
                    st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
                    break;
                }
                continue;
            }
        }
        if (r->local_steiner && !fm_triangle_is_plain(r, t)) {
            /* The cavity could not be filled: a point where an edge crosses the triangle
             * removes that edge (it is strictly inside the circumsphere of every tet
             * around it) and the next cavity is smaller, where a point chosen from the
             * tiling's gap alone may leave the crossing edges in place. */
            int64_t before = r->mesh->num_vertices;
            int crossing = 0, inserted = 0;
            double x[3];
            st = fm_retri_crossing_point(r, t, x, &crossing, error);
            if (st == FM_OK && crossing) {
                int64_t enc = encroached(r, &s, x);
                r->last_refined = t;
                st = enc >= 0 ? split_boundary(r, &s, t, s.boundary[enc], s.boundary[enc + 1],
                                               &inserted, error)
                              : fm_recovery_insert(r, x, FM_POINT_FACE, t, &inserted, error);
            }
            if (st != FM_OK)
                break;
            if (inserted) {
                *insertions += r->mesh->num_vertices - before;
                continue;
            }
        }
        int64_t before = r->mesh->num_vertices, inside = r->steiner[FM_POINT_FACE];
        r->last_refined = t;
        st = refine_triangle(r, &s, t, error);
        /* A triangle left to refinement alone whose last point went inside it gets its
         * next points in this pass (a bounded number), until it is covered, instead of
         * one per round: each round is a pass over every triangle. A split of its
         * boundary changes its neighbours' edges and waits for the edge passes. */
        for (int k = 1; k < FM_REFINE_PER_PASS && st == FM_OK &&
                        r->steiner[FM_POINT_FACE] > inside &&
                        !(r->local_steiner && !r->refine_mark[t] &&
                          r->steiner_tries[t] < FM_LOCAL_STEINER_TRIES);
             k++) {
            inside = r->steiner[FM_POINT_FACE];
            if (!fm_cover_gather(r, &s, t) || !fm_cover_collect(r, &s)) {
                st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
                break;
            }
            if (s.set_len > FM_REFINE_BATCH_OWN || fm_cover_tiles(&s))
                break;
            st = refine_triangle(r, &s, t, error);
        }
        *insertions += r->mesh->num_vertices - before;
        if (st == FM_OK && (t & 0xFFF) == 0 &&
            fm_report(r->options, FM_STAGE_FACES,
                      (double)t / (double)(r->con->num_triangles + 1)))
            st = fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1,
                         "aborted during face recovery");
    }
    fm_cover_scratch_free(&s);
    return st;
}
