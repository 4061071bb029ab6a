/*
 * faces.c -- face recovery: an input triangle is recovered when the mesh triangles whose
 * vertices all lie on it (by the constraint record) tile it; when they do not, one
 * Steiner point is added on it (or on its boundary) where the tiling has a gap.
 *
 * Tiling is decided combinatorially: the candidate mesh triangles must use every
 * boundary subsegment of the input triangle exactly once and every other edge exactly
 * twice. Their vertices lie in the input triangle, they cannot overlap (the mesh is a
 * valid tetrahedralization), so this is exactly "their union is the triangle".
 *
 * A missing plain triangle (no Steiner point on it or its edges) whose edges are mesh
 * edges is not refined when local re-triangulation (retri.c) can recover it: it is
 * deferred to Phase B, after the last Steiner point, because re-triangulation leaves the
 * mesh non-Delaunay and the insertion kernel needs a Delaunay mesh. With
 * r->local_steiner, so is a missing triangle with Steiner points (its edges are chains of
 * mesh edges after the edge passes): refining two such triangles that meet at a sharp
 * dihedral angle may never converge, their re-triangulation needs no new point.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "recover/classify.h"
#include "recover/recover.h"
#include "recover/retri.h"

/* A triangle left to refinement alone gets up to this many Steiner points in one face
 * pass while it has at most FM_REFINE_BATCH_OWN vertices (corners, edge chains, points
 * inside; see fm_recover_faces_pass), then one per pass: a triangle that refinement does
 * not converge on (a pinch) reaches the bound on rounds with at most about
 * FM_REFINE_BATCH_OWN more points than at one per pass, and each pass costs the more,
 * the more points it has. */
#define FM_REFINE_PER_PASS 8
#define FM_REFINE_BATCH_OWN 64

typedef struct {
    int64_t v;
    int edges; /* bit k: the vertex lies on edge k of the input triangle */
} member;

typedef struct {
    int64_t a, b;
    int count;
    int boundary; /* 1: a boundary subsegment of the input triangle */
    int64_t third; /* the third vertex of the first triangle that used it */
} edge_count;

/* Scratch for one triangle, sized on demand. */
typedef struct {
    member *set;
    int64_t set_len, set_cap;
    int64_t *tris;
    int64_t tri_len, tri_cap;
    edge_count *edges;
    int64_t edge_len, edge_cap;
    int64_t *boundary; /* 2 per boundary subsegment */
    int64_t boundary_len, boundary_cap;
    int64_t triangle;  /* the input triangle gathered */
} cover_scratch;

static int cmp_member(const void *x, const void *y)
{
    const member *p = x, *q = y;
    return p->v < q->v ? -1 : (p->v > q->v);
}

static int cmp_triple(const void *x, const void *y)
{
    const int64_t *p = x, *q = y;
    for (int i = 0; i < 3; i++)
        if (p[i] != q[i])
            return p[i] < q[i] ? -1 : 1;
    return 0;
}

static int cmp_edge_count(const void *x, const void *y)
{
    const edge_count *p = x, *q = y;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    return p->b < q->b ? -1 : (p->b > q->b);
}

static int reserve(void **a, int64_t *cap, int64_t need, size_t elem)
{
    if (need <= *cap)
        return 1;
    int64_t c = *cap ? *cap : 32;
    while (c < need)
        c *= 2;
    void *p = realloc(*a, (size_t)c * elem);
    if (!p)
        return 0;
    *a = p;
    *cap = c;
    return 1;
}

static const member *find_member(const cover_scratch *s, int64_t v)
{
    member key = {v, 0};
    return bsearch(&key, s->set, (size_t)s->set_len, sizeof key, cmp_member);
}

static void sort3(int64_t *v)
{
    if (v[0] > v[1]) { int64_t t = v[0]; v[0] = v[1]; v[1] = t; }
    if (v[1] > v[2]) { int64_t t = v[1]; v[1] = v[2]; v[2] = t; }
    if (v[0] > v[1]) { int64_t t = v[0]; v[0] = v[1]; v[1] = t; }
}

/* Gathers the vertex set and boundary subsegments of triangle t. 0 on OOM. */
static int gather(fm_recovery *r, cover_scratch *s, int64_t t)
{
    const fm_constraints *c = r->con;
    s->set_len = s->boundary_len = 0;
    s->triangle = t;
    for (int k = 0; k < 3; k++) {
        int64_t e = c->tri_edges[3 * t + k];
        int64_t n = fm_edge_chain(c, r->mesh, e, &r->chain, &r->chain_cap);
        if (n < 0 || !reserve((void **)&s->set, &s->set_cap, s->set_len + n, sizeof *s->set) ||
            !reserve((void **)&s->boundary, &s->boundary_cap, s->boundary_len + 2 * n,
                     sizeof *s->boundary))
            return 0;
        for (int64_t i = 0; i < n; i++) {
            s->set[s->set_len++] = (member){r->chain[i], 1 << k};
            if (i + 1 < n) {
                s->boundary[s->boundary_len++] = r->chain[i];
                s->boundary[s->boundary_len++] = r->chain[i + 1];
            }
        }
    }
    for (int64_t v = c->tri_first[t]; v >= 0; v = c->next_same_owner[v]) {
        if (!reserve((void **)&s->set, &s->set_cap, s->set_len + 1, sizeof *s->set))
            return 0;
        s->set[s->set_len++] = (member){v, 0};
    }
    /* merge duplicates (the corners appear in two chains) */
    qsort(s->set, (size_t)s->set_len, sizeof *s->set, cmp_member);
    int64_t n = 0;
    for (int64_t i = 0; i < s->set_len; i++) {
        if (n > 0 && s->set[n - 1].v == s->set[i].v)
            s->set[n - 1].edges |= s->set[i].edges;
        else
            s->set[n++] = s->set[i];
    }
    s->set_len = n;
    return 1;
}

/* Collects the mesh triangles with all vertices in the set (not on a single edge, not a
 * face of a tet flattened onto the triangle) and counts their edges. 0 on OOM. */
static int collect(fm_recovery *r, cover_scratch *s)
{
    fm_tetmesh *m = r->mesh;
    s->tri_len = 0;
    for (int64_t i = 0; i < s->set_len; i++) {
        int64_t sv = s->set[i].v;
        int64_t n = fm_vertex_star(m, (int32_t)sv, &r->star, &r->star_cap);
        if (n < 0)
            return 0;
        for (int64_t k = 0; k < n; k++) {
            const int32_t *tv = m->tets[r->star[k]].v;
            int in[4], mask[4], count = 0;
            for (int j = 0; j < 4; j++) {
                const member *mb = tv[j] >= 0 ? find_member(s, tv[j]) : NULL;
                in[j] = mb != NULL;
                mask[j] = mb ? mb->edges : 0;
                count += in[j];
            }
            if (count != 3)
                continue; /* no face on the set, or a tet flattened onto it */
            for (int f = 0; f < 4; f++) {
                if (in[f])
                    continue;
                int a = (f + 1) & 3, b = (f + 2) & 3, d = (f + 3) & 3;
                if (mask[a] & mask[b] & mask[d])
                    continue; /* three points of one edge's chain */
                /* A tet with all four vertices on the triangle is flattened onto it (its
                 * vertices were rounded onto the plane). It counts as lying on the
                 * positive side, so of its faces only those with a tet below them (on
                 * the negative side) belong to the tiling. */
                uint32_t nb = fm_ref_tet(m->tets[r->star[k]].n[f]);
                const int32_t *nv = m->tets[nb].v;
                int ncount = 0;
                for (int j = 0; j < 4; j++)
                    ncount += nv[j] >= 0 && find_member(s, nv[j]) != NULL;
                if (ncount == 4 && fm_side_of_triangle(r, r->star[k], f, s->triangle) > 0)
                    continue;
                if (!reserve((void **)&s->tris, &s->tri_cap, 3 * (s->tri_len + 1),
                             sizeof *s->tris))
                    return 0;
                int64_t *o = &s->tris[3 * s->tri_len++];
                o[0] = tv[a];
                o[1] = tv[b];
                o[2] = tv[d];
                sort3(o);
            }
        }
    }
    if (s->tri_len > 1)
        qsort(s->tris, (size_t)s->tri_len, 3 * sizeof *s->tris, cmp_triple);
    int64_t n = 0;
    for (int64_t i = 0; i < s->tri_len; i++)
        if (n == 0 || cmp_triple(&s->tris[3 * (n - 1)], &s->tris[3 * i]) != 0) {
            memmove(&s->tris[3 * n], &s->tris[3 * i], 3 * sizeof *s->tris);
            n++;
        }
    s->tri_len = n;
    /* edge counts: the triangles' edges plus the boundary subsegments (count 0) */
    s->edge_len = 0;
    if (!reserve((void **)&s->edges, &s->edge_cap, 3 * s->tri_len + s->boundary_len / 2,
                 sizeof *s->edges))
        return 0;
    for (int64_t i = 0; i < s->tri_len; i++)
        for (int k = 0; k < 3; k++) {
            int64_t a = s->tris[3 * i + k], b = s->tris[3 * i + (k + 1) % 3];
            s->edges[s->edge_len++] = (edge_count){a < b ? a : b, a < b ? b : a, 1, 0,
                                                   s->tris[3 * i + (k + 2) % 3]};
        }
    for (int64_t i = 0; i < s->boundary_len; i += 2) {
        int64_t a = s->boundary[i], b = s->boundary[i + 1];
        s->edges[s->edge_len++] = (edge_count){a < b ? a : b, a < b ? b : a, 0, 1, -1};
    }
    if (s->edge_len > 1)
        qsort(s->edges, (size_t)s->edge_len, sizeof *s->edges, cmp_edge_count);
    n = 0;
    for (int64_t i = 0; i < s->edge_len; i++) {
        if (n > 0 && cmp_edge_count(&s->edges[n - 1], &s->edges[i]) == 0) {
            edge_count *e = &s->edges[n - 1];
            e->count += s->edges[i].count;
            e->boundary |= s->edges[i].boundary;
            if (e->third < 0)
                e->third = s->edges[i].third;
        } else {
            s->edges[n++] = s->edges[i];
        }
    }
    s->edge_len = n;
    return 1;
}

static int tiles(const cover_scratch *s)
{
    if (s->tri_len == 0)
        return 0;
    for (int64_t i = 0; i < s->edge_len; i++) {
        const edge_count *e = &s->edges[i];
        if (e->count != (e->boundary ? 1 : 2))
            return 0;
    }
    return 1;
}

static void scratch_free(cover_scratch *s)
{
    free(s->set);
    free(s->tris);
    free(s->edges);
    free(s->boundary);
}

/* Whether the mesh has the face abc: a tet of a's star has b and c. */
static int mesh_has_face(fm_recovery *r, int64_t a, int64_t b, int64_t c)
{
    int64_t n = fm_vertex_star(r->mesh, (int32_t)a, &r->star, &r->star_cap);
    for (int64_t k = 0; k < n; k++) {
        const int32_t *tv = r->mesh->tets[r->star[k]].v;
        int hb = tv[0] == b || tv[1] == b || tv[2] == b || tv[3] == b;
        int hc = tv[0] == c || tv[1] == c || tv[2] == c || tv[3] == c;
        if (hb && hc)
            return 1;
    }
    return 0;
}

/* A triangle with no Steiner point is covered exactly when it is a mesh face. */
int fm_triangle_is_plain(const fm_recovery *r, int64_t t)
{
    const fm_constraints *c = r->con;
    if (c->tri_first[t] >= 0)
        return 0;
    for (int k = 0; k < 3; k++)
        if (c->edge_first[c->tri_edges[3 * t + k]] >= 0)
            return 0;
    return 1;
}

int64_t fm_triangle_cover(fm_recovery *r, int64_t t, int64_t **out, int64_t *capacity)
{
    if (fm_triangle_is_plain(r, t)) {
        const int64_t *v = &r->con->tri_vertices[3 * t];
        if (!mesh_has_face(r, v[0], v[1], v[2]))
            return -1;
        if (!reserve((void **)out, capacity, 3, sizeof **out))
            return -2;
        int64_t w[3] = {v[0], v[1], v[2]};
        sort3(w);
        memcpy(*out, w, sizeof w);
        return 1;
    }
    cover_scratch s = {0};
    int64_t result = -2;
    if (gather(r, &s, t) && collect(r, &s)) {
        result = -1;
        if (tiles(&s)) {
            if (reserve((void **)out, capacity, 3 * s.tri_len, sizeof **out)) {
                memcpy(*out, s.tris, (size_t)(3 * s.tri_len) * sizeof **out);
                result = s.tri_len;
            } else {
                result = -2;
            }
        }
    }
    scratch_free(&s);
    return result;
}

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
static int64_t subsegment_edge(fm_recovery *r, const cover_scratch *s, int64_t t, int64_t a,
                               int64_t b)
{
    const member *ma = find_member(s, a), *mb = find_member(s, b);
    int common = (ma ? ma->edges : 0) & (mb ? mb->edges : 0);
    for (int k = 0; k < 3; k++)
        if (common & (1 << k))
            return r->con->tri_edges[3 * t + k];
    return -1;
}

static fm_status split_boundary(fm_recovery *r, const cover_scratch *s, int64_t t, int64_t a,
                                int64_t b, int *inserted, fm_error *error)
{
    int64_t e = subsegment_edge(r, s, t, a, b);
    if (e < 0)
        return fm_fail(error, FM_ERR_INTERNAL, -1, -1, a, -1, -1,
                       "subsegment %lld-%lld is on no edge of its triangle", (long long)a,
                       (long long)b);
    return fm_split_subsegment(r, e, a, b, inserted, error);
}

/* Adds one Steiner point for the uncovered triangle t. */
static fm_status refine_triangle(fm_recovery *r, cover_scratch *s, int64_t t, fm_error *error)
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
    const edge_count *front = NULL;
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
                const member *mb = find_member(s, tv[k]);
                const member *ma = find_member(s, front->a), *mc = find_member(s, front->b);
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
             * boundary instead (the subsegment with the largest encroachment). */
            int64_t enc = -1;
            double enc_len = 0;
            for (int64_t i = 0; i < s->boundary_len; i += 2) {
                const double *p = P(r, s->boundary[i]), *q = P(r, s->boundary[i + 1]);
                double mid[3] = {0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])};
                double l2 = dist2(p, q);
                if (dist2(cc, mid) < 0.25 * l2 && l2 > enc_len) {
                    enc = i;
                    enc_len = l2;
                }
            }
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
    if (!reserve((void **)&r->deferred, &r->deferred_cap, r->num_deferred + 1,
                 sizeof *r->deferred))
        return 0;
    r->deferred[r->num_deferred++] = t;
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
    cover_scratch s = {0};
    fm_status st = FM_OK;
    for (int64_t t = 0; t < r->con->num_triangles && st == FM_OK; t++) {
        if (fm_triangle_is_plain(r, t)) {
            const int64_t *v = &r->con->tri_vertices[3 * t];
            if (mesh_has_face(r, v[0], v[1], v[2]))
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
        if (!gather(r, &s, t) || !collect(r, &s)) {
            st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
            break;
        }
        if (tiles(&s))
            continue;
        if (r->local_steiner && !r->refine_mark[t] &&
            r->steiner_tries[t] < FM_LOCAL_STEINER_TRIES && !fm_triangle_is_plain(r, t)) {
            int defer;
            uint64_t sig = r->retri_sig[t];
            st = fm_retriangulate_face(r, t, 0, &defer, error);
            if (st != FM_OK)
                break;
            /* a success with the signature unchanged reused the last filling */
            if (!defer || r->retri_sig[t] != sig)
                r->steiner_tries[t]++;
            if (defer) {
                if (!push_deferred(r, t)) {
                    st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
                    break;
                }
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
            if (!gather(r, &s, t) || !collect(r, &s)) {
                st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
                break;
            }
            if (s.set_len > FM_REFINE_BATCH_OWN || tiles(&s))
                break;
            st = refine_triangle(r, &s, t, error);
        }
        *insertions += r->mesh->num_vertices - before;
        if (st == FM_OK && r->progress && (t & 0xFFF) == 0 &&
            r->progress(r->progress_user, FM_STAGE_FACES,
                        (double)t / (double)(r->con->num_triangles + 1)))
            st = fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1,
                         "aborted during face recovery");
    }
    scratch_free(&s);
    return st;
}
