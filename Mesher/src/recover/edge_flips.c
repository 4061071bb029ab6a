/*
 * edge_flips.c -- recovery of a missing subsegment by one flip that keeps the mesh
 * Delaunay (edge_flips.h).
 *
 * Where the vertices are cospherical (grid squares, cubes), the Delaunay kernel chooses
 * one of several Delaunay triangulations by its symbolic perturbation, and a subsegment
 * can be missing only because the perturbation chose the other diagonal of a square. Such
 * a subsegment is an edge of another Delaunay triangulation of the same points: a flip
 * that removes the one face or the one edge the subsegment crosses makes it appear, and
 * when every new tet's circumsphere holds no vertex of the flipped region or across its
 * boundary strictly inside (exact insphere), every face stays locally Delaunay, so the
 * mesh stays Delaunay (empty circumspheres, ties allowed) and the stage can go on inserting
 * points with the Delaunay kernel. No point, no rounding.
 *
 * The flips:
 * - uv crosses the open face abc shared by tets uabc and vabc: the 2-3 flip, tets
 *   uvab, uvbc, uvca.
 * - uv crosses the open edge ab, whose ring of tets (a, b, r_i, r_i+1) has u and v among
 *   its ring vertices r_0..r_k-1 (k <= FM_FLIP_MAX_RING): the edge removal; the ring
 *   polygon is triangulated with uv as a diagonal (each side of uv by a fan), and each
 *   triangle rst gives the tets rstb and srta. k = 3 is the 3-2 flip, k = 4 the 4-4 flip.
 * - uv crosses the open edge ab and no such triangulation is valid (ring triangles
 *   coplanar with a or b: the cubes of a grid): on each side of the plane of the
 *   quadrilateral uavb, the tets inscribed in the sphere of the crossed tets there (the
 *   whole convex polytope of those cospherical vertices, at most FM_FLIP_MAX_CAVITY tets)
 *   are re-filled by pulling from one of their vertices, with uv in place of ab on the
 *   quadrilateral; on the hull the two infinite tets over it are turned likewise. Every
 *   new tet is inscribed in the same empty sphere, so no insphere test is needed; an
 *   edge the re-filling removes must be no input edge and no possible subsegment.
 */
#include <string.h>
#include <stdlib.h>

#include "common.h"
#include "recover/edge_flips.h"

/* Edge removal handles rings up to this many tets (fans of up to 7 triangles a side). */
#define FM_FLIP_MAX_RING 10
/* A cospherical cavity (one side of the crossed edge) has at most this many tets. */
#define FM_FLIP_MAX_CAVITY 32
#define FM_FLIP_MAX_OLD (2 * FM_FLIP_MAX_CAVITY)
#define FM_FLIP_MAX_NEW (4 * FM_FLIP_MAX_CAVITY + 8)

/* Whether mesh edge ab may be a subsegment of an input edge: both ends recorded on one
 * edge, or a point recorded on an edge and an end of that edge. Two input vertices are
 * not: an input edge between them crossed by another input edge would make the model
 * self-intersecting, which validation refuses. */
static int may_be_subsegment(const fm_constraints *c, int32_t a, int32_t b)
{
    int ea = c->kind[a] == FM_POINT_EDGE, eb = c->kind[b] == FM_POINT_EDGE;
    if (ea && eb)
        return c->owner[a] == c->owner[b];
    if (!ea && !eb)
        return 0;
    int64_t e = c->owner[ea ? a : b], other = ea ? b : a;
    return c->edge_vertices[2 * e] == other || c->edge_vertices[2 * e + 1] == other;
}

static int has_vertex(const int32_t *t, int32_t x)
{
    return t[0] == x || t[1] == x || t[2] == x || t[3] == x;
}

/* The flip being built: the tets it removes and the vertex quadruples of those it makes
 * (each positively oriented). */
typedef struct flip {
    uint32_t old[FM_FLIP_MAX_OLD];
    int num_old;
    int32_t made[FM_FLIP_MAX_NEW][4];
    int num_made;
} flip;

static int in_old(const flip *f, uint32_t t)
{
    for (int i = 0; i < f->num_old; i++)
        if (f->old[i] == t)
            return 1;
    return 0;
}

/* Whether no vertex of the removed tets and no vertex across their outer faces lies
 * strictly inside the circumsphere of a new tet (exact insphere): every face of the
 * flipped region is then locally Delaunay. */
static int stays_delaunay(fm_tetmesh *m, const flip *f)
{
    int32_t w[8 * FM_FLIP_MAX_OLD];
    int nw = 0;
    for (int i = 0; i < f->num_old; i++) {
        const fm_tet *t = &m->tets[f->old[i]];
        for (int k = 0; k < 4; k++) {
            w[nw++] = t->v[k];
            uint32_t n = fm_ref_tet(t->n[k]);
            if (!in_old(f, n))
                w[nw++] = m->tets[n].v[fm_ref_face(t->n[k])];
        }
    }
    for (int j = 0; j < f->num_made; j++) {
        const int32_t *q = f->made[j];
        if (has_vertex(q, FM_VINF))
            continue; /* its "sphere" is the half-space beyond its face: valid() */
        for (int i = 0; i < nw; i++) {
            if (w[i] == FM_VINF || has_vertex(q, w[i]))
                continue;
            if (fm_insphere(&m->pred, fm_vertex(m, q[0]), fm_vertex(m, q[1]),
                            fm_vertex(m, q[2]), fm_vertex(m, q[3]), fm_vertex(m, w[i])) > 0)
                return 0;
        }
    }
    return 1;
}

static int positive(fm_tetmesh *m, const int32_t *q)
{
    return fm_orient3d(&m->pred, fm_vertex(m, q[0]), fm_vertex(m, q[1]), fm_vertex(m, q[2]),
                       fm_vertex(m, q[3])) > 0;
}

/* Whether new tet q is valid: positive when finite; when infinite (a hull face and the
 * infinite vertex), no vertex of the removed tets beyond its face and one strictly
 * behind it, which is the orientation convention of the kernel's infinite tets (the
 * point in the infinite vertex's place gives a positive tet when it sees the face). */
static int valid(fm_tetmesh *m, const flip *f, const int32_t *q)
{
    int k = 0;
    while (k < 4 && q[k] != FM_VINF)
        k++;
    if (k == 4)
        return positive(m, q);
    int behind = 0;
    for (int i = 0; i < f->num_old; i++) {
        const int32_t *t = m->tets[f->old[i]].v;
        for (int j = 0; j < 4; j++) {
            if (t[j] == FM_VINF || has_vertex(q, t[j]))
                continue;
            int32_t w[4] = {q[0], q[1], q[2], q[3]};
            w[k] = t[j];
            int o = fm_orient3d(&m->pred, fm_vertex(m, w[0]), fm_vertex(m, w[1]),
                                fm_vertex(m, w[2]), fm_vertex(m, w[3]));
            if (o > 0)
                return 0;
            behind |= o < 0;
        }
    }
    return behind;
}

/* The three vertices of face k of quadruple q, sorted: the key that matches a face of
 * one tet with the same face of another. */
static void face_key(const int32_t *q, int k, int32_t *key)
{
    int n = 0;
    for (int i = 0; i < 4; i++)
        if (i != k)
            key[n++] = q[i];
    fm_sort3_i32(key);
}

/* Replaces the removed tets by the new ones: the old slots are reused, further ones come
 * from the mesh, every face is linked to the new tet or the outer tet with the same three
 * vertices, and the hints of the vertices point at new tets. Fails when a face finds no
 * partner (the new tets would not fill the region: never for the flips built here) with
 * the mesh unchanged, or when no slot can be had. */
static fm_status apply_flip(fm_recovery *r, const flip *f, fm_error *error)
{
    fm_tetmesh *m = r->mesh;
    /* partner of face k of new tet j: 4 * (index of new tet) + face, or the outer ref
     * with bit 31 of `outer` set */
    int link[FM_FLIP_MAX_NEW][4];
    fm_ref outer[FM_FLIP_MAX_NEW][4];
    for (int j = 0; j < f->num_made; j++) {
        for (int k = 0; k < 4; k++) {
            int32_t key[3], other[3];
            face_key(f->made[j], k, key);
            link[j][k] = -1;
            outer[j][k] = FM_NOREF;
            for (int jj = 0; jj < f->num_made && link[j][k] < 0; jj++)
                for (int kk = 0; kk < 4 && jj != j; kk++) {
                    face_key(f->made[jj], kk, other);
                    if (!memcmp(key, other, sizeof key)) {
                        link[j][k] = 4 * jj + kk;
                        break;
                    }
                }
            for (int i = 0; i < f->num_old && link[j][k] < 0 && outer[j][k] == FM_NOREF; i++) {
                const fm_tet *t = &m->tets[f->old[i]];
                for (int kk = 0; kk < 4; kk++) {
                    if (in_old(f, fm_ref_tet(t->n[kk])))
                        continue;
                    face_key(t->v, kk, other);
                    if (!memcmp(key, other, sizeof key)) {
                        outer[j][k] = t->n[kk];
                        break;
                    }
                }
            }
            if (link[j][k] < 0 && outer[j][k] == FM_NOREF)
                return fm_fail(error, FM_ERR_INTERNAL, -1, -1, f->made[j][0], -1, -1,
                               "a flip of edge recovery left a face of tet (%d, %d, %d, %d) "
                               "without a neighbour",
                               f->made[j][0], f->made[j][1], f->made[j][2], f->made[j][3]);
        }
    }
    uint32_t slot[FM_FLIP_MAX_NEW];
    for (int j = 0; j < f->num_made; j++) {
        if (j < f->num_old) {
            slot[j] = f->old[j];
        } else {
            fm_status s = fm_tetmesh_new_tet(m, &slot[j], error);
            if (s != FM_OK)
                return s; /* the mesh is unchanged: the old tets are still in place */
        }
    }
    for (int j = f->num_made; j < f->num_old; j++)
        fm_tetmesh_free_tet(m, f->old[j]);
    for (int j = 0; j < f->num_made; j++) {
        fm_tet *t = &m->tets[slot[j]];
        memcpy(t->v, f->made[j], sizeof t->v);
        for (int k = 0; k < 4; k++) {
            if (link[j][k] >= 0) {
                t->n[k] = fm_make_ref(slot[link[j][k] >> 2], link[j][k] & 3);
            } else {
                t->n[k] = outer[j][k];
                m->tets[fm_ref_tet(outer[j][k])].n[fm_ref_face(outer[j][k])] =
                    fm_make_ref(slot[j], k);
            }
        }
        for (int k = 0; k < 4; k++)
            if (t->v[k] != FM_VINF)
                m->vertex_tet[t->v[k]] = slot[j];
    }
    if (r->dt)
        r->dt->hint = slot[0];
    return FM_OK;
}

/* The 2-3 flip of face abc (tet t = uabc, the tet across is vabc): uv crosses the open
 * face, so the three new tets are positive up to one common orientation. */
static int build_face_flip(fm_tetmesh *m, uint32_t t, int iu, int32_t v, flip *f)
{
    const fm_tet *tt = &m->tets[t];
    uint32_t across = fm_ref_tet(tt->n[iu]);
    const int32_t *av = m->tets[across].v;
    if (!has_vertex(av, v) || has_vertex(av, FM_VINF))
        return 0;
    int32_t u = tt->v[iu], abc[3];
    for (int i = 0, n = 0; i < 4; i++)
        if (i != iu)
            abc[n++] = tt->v[i];
    f->old[0] = t;
    f->old[1] = across;
    f->num_old = 2;
    f->num_made = 3;
    for (int i = 0; i < 3; i++) {
        int32_t *q = f->made[i];
        q[0] = u;
        q[1] = v;
        q[2] = abc[i];
        q[3] = abc[(i + 1) % 3];
        if (!positive(m, q)) {
            q[0] = v;
            q[1] = u;
            if (!positive(m, q))
                return 0;
        }
    }
    return 1;
}

/* Fans the part of the ring polygon from ring[from] forward to ring[to] (closed by the
 * diagonal uv) from its vertex number `apex`, and appends the tets over a and under b. */
static int fan(fm_tetmesh *m, const int32_t *ring, int k, int from, int to, int apex,
               int32_t a, int32_t b, flip *f)
{
    int len = (to - from + k) % k + 1; /* the polygon's vertices; its last edge is vu */
    for (int i = 0; i < len; i++) {
        int i2 = (i + 1) % len;
        if (i == apex || i2 == apex)
            continue;
        /* the triangle's vertices in ring order: their numbers along the part, sorted */
        int idx[3] = {apex, i, i2};
        for (int x = 0; x < 2; x++)
            for (int y = 0; y + 1 < 3 - x; y++)
                if (idx[y] > idx[y + 1]) {
                    int w = idx[y];
                    idx[y] = idx[y + 1];
                    idx[y + 1] = w;
                }
        int32_t x = ring[(from + idx[0]) % k], y = ring[(from + idx[1]) % k],
                z = ring[(from + idx[2]) % k];
        int32_t *p = f->made[f->num_made], *q = f->made[f->num_made + 1];
        p[0] = x, p[1] = y, p[2] = z, p[3] = b;
        q[0] = y, q[1] = x, q[2] = z, q[3] = a;
        if (!valid(m, f, p) || !valid(m, f, q))
            return 0;
        f->num_made += 2;
    }
    return 1;
}

static int cmp_u64(const void *x, const void *y)
{
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return (a > b) - (a < b);
}

/* Whether input edge ab exists: binary search in the sorted keys, built on first use. */
static int is_input_edge(fm_recovery *r, int32_t a, int32_t b, int *oom)
{
    const fm_constraints *c = r->con;
    if (!r->edge_keys) {
        r->edge_keys = malloc((size_t)(c->num_edges ? c->num_edges : 1) * sizeof *r->edge_keys);
        if (!r->edge_keys) {
            *oom = 1;
            return 1;
        }
        for (int64_t e = 0; e < c->num_edges; e++) {
            uint64_t x = (uint64_t)c->edge_vertices[2 * e], y = (uint64_t)c->edge_vertices[2 * e + 1];
            r->edge_keys[e] = x < y ? x << 32 | y : y << 32 | x;
        }
        qsort(r->edge_keys, (size_t)c->num_edges, sizeof *r->edge_keys, cmp_u64);
    }
    uint64_t x = (uint64_t)a, y = (uint64_t)b, key = x < y ? x << 32 | y : y << 32 | x;
    int64_t lo = 0, hi = r->con->num_edges;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (r->edge_keys[mid] < key)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < r->con->num_edges && r->edge_keys[lo] == key;
}

static int edge_in(const flip *f, int from, int to, int32_t x, int32_t y)
{
    for (int j = from; j < to; j++)
        if (has_vertex(f->made[j], x) && has_vertex(f->made[j], y))
            return 1;
    return 0;
}

/* Whether every edge of the removed tets that no new tet has, but ab, is free: neither
 * an input edge nor possibly a subsegment. */
static int removes_no_constraint(fm_recovery *r, const flip *f, int32_t a, int32_t b, int *oom)
{
    fm_tetmesh *m = r->mesh;
    for (int i = 0; i < f->num_old; i++) {
        const int32_t *t = m->tets[f->old[i]].v;
        for (int e = 0; e < 6; e++) {
            int32_t x = t[fm_tet_edge[e][0]], y = t[fm_tet_edge[e][1]];
            if (x == FM_VINF || y == FM_VINF || ((x == a || x == b) && (y == a || y == b)))
                continue;
            if (edge_in(f, 0, f->num_made, x, y))
                continue;
            if (may_be_subsegment(r->con, x, y) || is_input_edge(r, x, y, oom))
                return 0;
        }
    }
    return 1;
}

/* Appends to c (n tets so far, all inscribed in the sphere of c[0]) the finite tets
 * reachable across faces whose apex lies exactly on that sphere. 0 when more than
 * FM_FLIP_MAX_CAVITY. */
static int cospherical(fm_tetmesh *m, uint32_t *c, int *n)
{
    for (int i = 0; i < *n; i++) {
        const fm_tet *t = &m->tets[c[i]];
        for (int k = 0; k < 4; k++) {
            uint32_t nb = fm_ref_tet(t->n[k]);
            int32_t w = m->tets[nb].v[fm_ref_face(t->n[k])];
            int known = 0;
            for (int j = 0; j < *n && !known; j++)
                known = c[j] == nb;
            if (known || has_vertex(m->tets[nb].v, FM_VINF))
                continue;
            const int32_t *q = m->tets[c[0]].v;
            if (fm_insphere(&m->pred, fm_vertex(m, q[0]), fm_vertex(m, q[1]), fm_vertex(m, q[2]),
                            fm_vertex(m, q[3]), fm_vertex(m, w)) != 0)
                continue;
            if (*n == FM_FLIP_MAX_CAVITY)
                return 0;
            c[(*n)++] = nb;
        }
    }
    return 1;
}

/* Re-triangulates the cospherical cavity c (n tets) by pulling from one of its vertices:
 * the tets from that vertex to every boundary face not containing it, where the boundary
 * faces {a,b,u} and {a,b,v} are replaced by {u,v,a} and {u,v,b} (the other diagonal of
 * the planar quadrilateral uavb; none when the cavity holds both sides of it). Appends the
 * tets to f->made. Every new tet is inscribed in the cavity's sphere, which is empty, so
 * the mesh stays Delaunay. 0 when no vertex gives positive tets only. */
static int pull(fm_tetmesh *m, const uint32_t *c, int n, int32_t a, int32_t b, int32_t u,
                int32_t v, flip *f)
{
    int32_t face[FM_FLIP_MAX_NEW][3]; /* outward oriented */
    int nf = 0, swapped = 0;
    int32_t inside = FM_VINF; /* a vertex of the cavity off the plane of uavb */
    for (int i = 0; i < n; i++) {
        const fm_tet *t = &m->tets[c[i]];
        for (int k = 0; k < 4; k++) {
            int32_t x = t->v[k];
            if (inside == FM_VINF && x != a && x != b && x != u && x != v)
                inside = x;
            uint32_t nb = fm_ref_tet(t->n[k]);
            int in = 0;
            for (int j = 0; j < n && !in; j++)
                in = c[j] == nb;
            if (in)
                continue;
            if (nf == FM_FLIP_MAX_NEW - 2)
                return 0;
            const int *o = fm_tet_out_face[k];
            int32_t *g = face[nf++];
            g[0] = t->v[o[0]], g[1] = t->v[o[1]], g[2] = t->v[o[2]];
            int on_ab = (g[0] == a || g[1] == a || g[2] == a) && (g[0] == b || g[1] == b || g[2] == b);
            int on_u = g[0] == u || g[1] == u || g[2] == u, on_v = g[0] == v || g[1] == v || g[2] == v;
            if (on_ab && (on_u || on_v)) {
                nf--; /* replaced below */
                swapped++;
            }
        }
    }
    if (swapped != 0 && swapped != 2)
        return 0;
    if (swapped == 2) {
        if (inside == FM_VINF)
            return 0;
        for (int h = 0; h < 2; h++) {
            int32_t *g = face[nf++];
            g[0] = u, g[1] = v, g[2] = h ? b : a;
            const int32_t q[4] = {g[0], g[2], g[1], inside};
            if (!positive(m, q)) {
                g[0] = v;
                g[1] = u;
            }
        }
    }
    int base = f->num_made;
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < 4; k++) {
            int32_t w = m->tets[c[i]].v[k];
            f->num_made = base;
            int ok = 1;
            for (int j = 0; j < nf && ok; j++) {
                const int32_t *g = face[j];
                if (g[0] == w || g[1] == w || g[2] == w)
                    continue;
                int32_t *q = f->made[f->num_made++];
                q[0] = g[0], q[1] = g[2], q[2] = g[1], q[3] = w;
                ok = positive(m, q);
            }
            if (ok && f->num_made > base && (swapped == 2 || edge_in(f, base, f->num_made, u, v)))
                return 1;
        }
    }
    f->num_made = base;
    return 0;
}

/* The edge ab crossed by uv, whose ring r (k vertices, (a, b, r_i, r_i+1) positive, u at
 * iu, v at iv) did not allow an edge removal: each side of the plane uavb is re-filled
 * as a whole cospherical cavity (or, on the hull, the two infinite tets there become
 * the two on the other diagonal). */
static int build_cavity_flip(fm_recovery *r, const uint32_t *ring_tets, int k, int iu,
                             int iv, int32_t a, int32_t b, int32_t u, int32_t v, flip *f,
                             int *oom)
{
    fm_tetmesh *m = r->mesh;
    uint32_t side[2][FM_FLIP_MAX_CAVITY];
    int ns[2] = {0, 0}, infinite[2] = {0, 0};
    for (int h = 0; h < 2; h++) {
        int from = h ? iv : iu, len = ((h ? iu - iv : iv - iu) + k) % k; /* tets of the side */
        for (int i = 0; i < len; i++) {
            uint32_t t = ring_tets[(from + i) % k];
            if (has_vertex(m->tets[t].v, FM_VINF))
                infinite[h]++;
        }
        if (infinite[h]) {
            if (infinite[h] != 2 || len != 2)
                return 0;
            side[h][0] = ring_tets[from % k];
            side[h][1] = ring_tets[(from + 1) % k];
            ns[h] = 2;
            continue;
        }
        side[h][0] = ring_tets[from % k];
        ns[h] = 1;
        if (!cospherical(m, side[h], &ns[h]))
            return 0;
        for (int i = 0; i < len; i++) { /* the whole side is on one sphere */
            uint32_t t = ring_tets[(from + i) % k];
            int in = 0;
            for (int j = 0; j < ns[h] && !in; j++)
                in = side[h][j] == t;
            if (!in)
                return 0;
        }
    }
    if (infinite[0] && infinite[1])
        return 0;
    /* both sides in one cavity: uavb is inside one cospherical polytope */
    int one = 0;
    for (int j = 0; j < ns[1] && !infinite[0] && !infinite[1]; j++)
        one |= side[1][j] == side[0][0];
    f->num_old = 0;
    for (int h = 0; h < (one ? 1 : 2); h++)
        for (int j = 0; j < ns[h]; j++)
            f->old[f->num_old++] = side[h][j];
    f->num_made = 0;
    for (int h = 0; h < (one ? 1 : 2); h++) {
        if (infinite[h]) {
            for (int g = 0; g < 2; g++) {
                int32_t *q = f->made[f->num_made];
                q[0] = u, q[1] = v, q[2] = g ? b : a, q[3] = FM_VINF;
                if (!valid(m, f, q)) {
                    q[0] = v, q[1] = u;
                    if (!valid(m, f, q))
                        return 0;
                }
                f->num_made++;
            }
        } else if (!pull(m, side[h], ns[h], a, b, u, v, f)) {
            return 0;
        }
    }
    return removes_no_constraint(r, f, a, b, oom);
}

/* The edge removal of ab (crossed by uv at an interior point), tet t containing ab:
 * its ring, and a triangulation of the ring polygon with diagonal uv whose tets are
 * positive and keep the mesh Delaunay. */
static int build_edge_flip(fm_recovery *r, uint32_t t, int32_t a, int32_t b, int32_t u,
                           int32_t v, flip *f, int *oom)
{
    fm_tetmesh *m = r->mesh;
    if (may_be_subsegment(r->con, a, b))
        return 0;
    int32_t ring[FM_FLIP_MAX_RING];
    const int32_t *tv = m->tets[t].v;
    int k = 0;
    for (int i = 0; i < 4; i++)
        if (tv[i] != a && tv[i] != b)
            ring[k++] = tv[i];
    f->num_old = 0;
    f->old[f->num_old++] = t;
    /* walk: from the current tet, cross its face opposite the previous ring vertex */
    uint32_t cur = t;
    for (;;) {
        const int32_t *cv = m->tets[cur].v;
        int opp = 0;
        while (cv[opp] != ring[k - 2])
            opp++;
        uint32_t next = fm_ref_tet(m->tets[cur].n[opp]);
        if (next == t)
            break;
        if (k == FM_FLIP_MAX_RING)
            return 0;
        const int32_t *nv = m->tets[next].v;
        int32_t z = FM_VINF;
        for (int i = 0; i < 4; i++)
            if (nv[i] != a && nv[i] != b && nv[i] != ring[k - 1])
                z = nv[i];
        f->old[f->num_old++] = next;
        ring[k++] = z;
        cur = next;
    }
    /* the walk appended the first ring vertex again as the last: drop it */
    if (ring[k - 1] != ring[0])
        return 0;
    k--;
    int iu = -1, iv = -1;
    for (int i = 0; i < k; i++) {
        if (ring[i] == u)
            iu = i;
        if (ring[i] == v)
            iv = i;
    }
    if (iu < 0 || iv < 0 || k != f->num_old)
        return 0;
    /* ring order such that (a, b, r_i, r_i+1) is positive */
    const int32_t first[4] = {a, b, ring[0], ring[1]};
    if (!positive(m, first)) {
        int32_t x = a;
        a = b;
        b = x;
    }
    int len1 = (iv - iu + k) % k + 1, len2 = (iu - iv + k) % k + 1;
    if (len1 < 3 || len2 < 3)
        return 0;
    for (int p1 = 0; p1 < len1; p1++) {
        for (int p2 = 0; p2 < len2; p2++) {
            f->num_made = 0;
            if (fan(m, ring, k, iu, iv, p1, a, b, f) && fan(m, ring, k, iv, iu, p2, a, b, f) &&
                stays_delaunay(m, f))
                return 1;
        }
    }
    uint32_t ring_tets[FM_FLIP_MAX_RING];
    memcpy(ring_tets, f->old, (size_t)k * sizeof *ring_tets);
    if (build_cavity_flip(r, ring_tets, k, iu, iv, a, b, u, v, f, oom))
        return 1;
    return 0;
}

/* The flip that uv needs where it leaves the star of u. *found = 1 when uv leaves the
 * star through the open face or edge opposite u of a finite tet (then the flip, if any,
 * is the one there: from v the same face or edge is found, with the same tie); 0 when
 * it leaves through a vertex or only through infinite tets. */
static fm_status flip_from(fm_recovery *r, int32_t u, int32_t v, int *done, int *found,
                           fm_error *error)
{
    *done = 0;
    *found = 0;
    fm_tetmesh *m = r->mesh;
    int64_t n = fm_vertex_star(m, u, &r->star, &r->star_cap);
    if (n < 0)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    const double *pu = fm_vertex(m, u), *pv = fm_vertex(m, v);
    flip f;
    int oom = 0;
    for (int64_t i = 0; i < n; i++) {
        uint32_t t = r->star[i];
        const int32_t *tv = m->tets[t].v;
        if (has_vertex(tv, FM_VINF))
            continue;
        int iu = 0;
        while (tv[iu] != u)
            iu++;
        const int *fc = fm_tet_out_face[iu];
        const double *pa = fm_vertex(m, tv[fc[0]]), *pb = fm_vertex(m, tv[fc[1]]),
                     *pc = fm_vertex(m, tv[fc[2]]);
        fm_seg_tri where = fm_segment_triangle(&m->pred, pu, pv, pa, pb, pc);
        if (where != FM_ST_CROSS && where != FM_ST_TOUCH_EDGE)
            continue; /* uv leaves this tet elsewhere, or through a vertex */
        *found = 1;
        /* Only ties allow a flip that keeps the mesh Delaunay: past the face abc, v is on
         * the sphere of uabc (the 2-3 flip of a convex pair is Delaunay only then); past
         * the edge ab, uavb is a planar quadrilateral whose two diagonals can both be
         * Delaunay edges only when it is cyclic, i.e. v (in the plane of abu) is on the
         * sphere of this tet. One insphere then settles every generic case. */
        if (fm_insphere(&m->pred, fm_vertex(m, tv[0]), fm_vertex(m, tv[1]), fm_vertex(m, tv[2]),
                        fm_vertex(m, tv[3]), pv) != 0)
            return FM_OK;
        int ok = 0;
        if (where == FM_ST_CROSS) {
            ok = build_face_flip(m, t, iu, v, &f) && stays_delaunay(m, &f);
        } else if (where == FM_ST_TOUCH_EDGE) {
            /* the edge of abc coplanar with uv is the one crossed */
            for (int e = 0; e < 3 && !ok; e++) {
                int32_t a = tv[fc[e]], b = tv[fc[(e + 1) % 3]];
                if (fm_orient3d(&m->pred, pu, pv, fm_vertex(m, a), fm_vertex(m, b)) == 0) {
                    ok = build_edge_flip(r, t, a, b, u, v, &f, &oom);
                    break;
                }
            }
        }
        if (oom)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        if (!ok)
            return FM_OK; /* uv leaves u's star through this face or edge: no flip does it */
        fm_status s = apply_flip(r, &f, error);
        if (s != FM_OK)
            return s;
        r->flips++;
        *done = 1;
        return FM_OK;
    }
    return FM_OK;
}

fm_status fm_flip_subsegment(fm_recovery *r, int32_t u, int32_t v, int *done,
                             fm_error *error)
{
    int found;
    fm_status s = flip_from(r, u, v, done, &found, error);
    if (s == FM_OK && !*done && !found)
        s = flip_from(r, v, u, done, &found, error);
    return s;
}

fm_status fm_check_star(fm_recovery *r, int32_t v, fm_error *error)
{
    fm_tetmesh *m = r->mesh;
    int64_t n = fm_vertex_star(m, v, &r->star, &r->star_cap);
    if (n < 0)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t i = 0; i < n; i++) {
        const int32_t *q = m->tets[r->star[i]].v;
        if (!has_vertex(q, FM_VINF) && !positive(m, q)) {
            const double *x = fm_vertex(m, v);
            return fm_fail(error, FM_ERR_INTERNAL, -1, -1, -1, -1, -1,
                           "inserting recovery point %d at (%.17g, %.17g, %.17g) into the "
                           "mesh after flips made tet (%d, %d, %d, %d) inverted or flat",
                           v, x[0], x[1], x[2], q[0], q[1], q[2], q[3]);
        }
    }
    return FM_OK;
}
