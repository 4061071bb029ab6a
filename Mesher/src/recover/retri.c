/*
 * retri.c -- face recovery by local re-triangulation (retri.h).
 *
 * Crossing. Let abc be an input triangle whose edges are mesh edges and whose vertices
 * are its own corners (a plain triangle; triangles with Steiner points are at the end of
 * this comment), so every test below is exact on input coordinates. A tet's interior meets the open triangle exactly when one of its edges
 * crosses the open triangle (FM_ST_CROSS), unless a mesh vertex lies on the open
 * triangle: the cross-section of such a tet by abc's plane cannot leave abc (that would
 * put a mesh edge ab, bc or ca inside the tet), so its corners that are not tet vertices
 * are crossing points of tet edges inside abc. A vertex on the open triangle shows as an
 * edge with an endpoint in it (FM_ST_ENDPOINT_IN) and makes the triangle unrecoverable
 * without it: refused. The crossed tets are face-connected (the triangle passes from
 * one to the next through a face, or through a crossed edge all of whose tets are
 * crossed), so a search from a's star through faces finds them all.
 *
 * Filling. Every face of the cavity's boundary lies on one closed side of abc's plane
 * (a face with vertices strictly on both sides would have its crossing edge inside abc,
 * hence both its tets in the cavity). The part above is bounded by the boundary faces
 * above plus abc, the part below likewise; each is filled by gift-wrapping: take a face
 * of the front (the boundary of what is left to fill), choose among the part's vertices
 * the apexes that make a positive tet containing no vertex and crossing no front face,
 * the one whose circumsphere with the face holds no other (perturbed insphere, so the
 * choice is deterministic), and update the front (faces shared with it leave, the others
 * join). The part is filled when the front is empty: then the new tets, all positively
 * oriented, have as boundary chain exactly the part's boundary, so their union is the
 * part and their interiors are disjoint (the sum of their indicator functions is the
 * winding number of the boundary, 1 inside and 0 outside). This holds whatever the
 * choices were; the validity tests only make the filling succeed more often.
 *
 * Triangles with Steiner points. A missing triangle may carry Steiner points on its edges
 * (edge stitching) or inside (refinement); where two such triangles meet at a sharp
 * dihedral angle, refinement does not converge. When its edges are chains of mesh
 * edges, its own vertices (corners, chain vertices, the points recorded inside it) are
 * on it by the constraint record and get side 0 whatever their rounded coordinates say;
 * every other vertex is classified exactly against abc's plane as above. The subfaces are
 * a triangulation of the own vertices in abc's plane (projected on the dominant axis,
 * exact orient2d): the boundary subsegments and every mesh edge between own vertices are
 * kept (so the subfaces already in the mesh are among them), the rest is completed by
 * the shortest edges that fit, and the result must tile the triangle (counts of triangles
 * and edge uses). The crossing analysis is the one above with "corner" read as "own
 * vertex": edges at own vertices are skipped, a foreign vertex on the open triangle or
 * on its edges is still refused. A cavity tet has at most two own vertices (three would
 * make a face on the triangle, and its interior would not meet it), so no boundary face
 * is flat and each lies on one side; the search for crossed tets starts around every own
 * vertex, since subfaces already in the mesh may cut the uncovered part in pieces. The
 * front of each part is made of the missing subfaces (not abc), whose corners must all
 * be cavity vertices. Rounding makes the own vertices only nearly coplanar, which may make
 * a filling fail but not a wrong one succeed: the argument above uses only the
 * orientation of the new tets and the pairing of their faces with the cavity's
 * boundary, both exact, and Phase B checks afterwards that every input triangle is tiled.
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "recover/retri.h"

/* Cavities larger than this are left to refinement: the gift-wrapping is quadratic in
 * the front, and such cavities are rare (the crossing of a few edges is the usual case). */
#define RT_MAX_CAVITY 512

struct fm_retri_index {
    int64_t nv;              /* vertices 0..nv-1 are covered by vt */
    int64_t *vt_off, *vt;    /* input vertex -> the triangles using it */
    int64_t *et_off, *et;    /* input edge -> its triangles */
    int64_t *ve_off, *ve;    /* input vertex -> its edges */
};

typedef struct {
    int32_t v[3];            /* oriented: the right-hand normal points into the part */
    fm_ref outer;            /* across the face outside the cavity; FM_NOREF for new faces */
    int side;                /* +1 above abc, -1 below */
} rt_face;

typedef struct {
    int32_t v;
    int s;                   /* side of abc's plane: orient3d(a, b, c, v) */
} rt_vert;

typedef struct {
    int32_t v[4];            /* positively oriented */
} rt_tet;

typedef struct {
    int32_t v;               /* a mesh vertex on the triangle */
    int edges;               /* bit k: it is on the triangle's edge k (its chain) */
} rt_own;

typedef struct {
    int32_t v[3];            /* oriented as abc */
    int exists;              /* already a mesh face: not part of the front */
} rt_sub;

typedef struct {
    uint64_t key;            /* the three vertices, sorted, 21 bits each or a hash */
    int32_t v[3];
    int64_t who;             /* new tet * 4 + face, or -1 - boundary face index */
} rt_slot;

#define GROW(arr, len, cap)                                                               \
    ((len) < (cap) ? 1 : grow((void **)&(arr), &(cap), sizeof *(arr)))

typedef struct {
    fm_recovery *r;
    fm_tetmesh *m;
    fm_predicates *pred;
    int64_t t;
    int32_t abc[3];
    double A[3], B[3], C[3];
    uint32_t *tested;
    int64_t ntested, captested;
    uint32_t *cavity;
    int64_t ncavity, capcavity;
    uint64_t *xedges;        /* crossed edges */
    int64_t nxedges, capxedges;
    uint64_t *keys;          /* scratch edge keys */
    int64_t nkeys, capkeys;
    uint64_t *bkeys;         /* edges of boundary faces */
    int64_t nbkeys, capbkeys;
    rt_face *bfaces;
    int64_t nbfaces, capbfaces;
    rt_vert *verts;
    int64_t nverts, capverts;
    rt_face *front;
    int64_t nfront, capfront;
    rt_tet *tets;
    int64_t ntets, captets;
    int32_t *cand;
    int64_t ncand, capcand;
    rt_slot *slots;
    int64_t nslots, capslots;
    int crossed_edges;
    int64_t work;            /* predicate evaluations of the gift-wrapping (see RT_WORK_MAX) */
    int axis, tri_sign;      /* abc's dominant normal axis and its orientation there */
    /* A triangle with Steiner points (steiner = 1): its own vertices (corners, chains of
     * its edges, points recorded inside it, sorted by vertex), the subfaces chosen on
     * them and the tets around them where the search for crossed tets starts. A plain
     * triangle has its corners and the single subface abc. */
    int steiner;
    rt_own *own;
    int64_t nown, capown;
    int64_t *bseg;           /* boundary subsegments, 2 local indices each */
    int64_t nbseg, capbseg;
    rt_sub *sub;
    int64_t nsub, capsub;
    uint32_t *seeds;
    int64_t nseeds, capseeds;
} rt;

static int grow(void **arr, int64_t *cap, size_t elem)
{
    int64_t c = *cap ? 2 * *cap : 32;
    void *p = realloc(*arr, (size_t)c * elem);
    if (!p)
        return 0;
    *arr = p;
    *cap = c;
    return 1;
}

static void rt_free(rt *s)
{
    free(s->tested);
    free(s->cavity);
    free(s->xedges);
    free(s->keys);
    free(s->bkeys);
    free(s->bfaces);
    free(s->verts);
    free(s->front);
    free(s->tets);
    free(s->cand);
    free(s->slots);
    free(s->own);
    free(s->bseg);
    free(s->sub);
    free(s->seeds);
}

static const double *P(const rt *s, int32_t v) { return fm_vertex(s->m, v); }

static int is_corner(const rt *s, int32_t v)
{
    return v == s->abc[0] || v == s->abc[1] || v == s->abc[2];
}

static uint64_t edge_key(int32_t p, int32_t q)
{
    uint32_t lo = (uint32_t)(p < q ? p : q), hi = (uint32_t)(p < q ? q : p);
    return (uint64_t)lo << 32 | hi;
}

static int cmp_u64(const void *x, const void *y)
{
    uint64_t p = *(const uint64_t *)x, q = *(const uint64_t *)y;
    return p < q ? -1 : (p > q);
}

static int64_t unique_u64(uint64_t *a, int64_t n)
{
    if (n > 1)
        qsort(a, (size_t)n, sizeof *a, cmp_u64);
    int64_t k = 0;
    for (int64_t i = 0; i < n; i++)
        if (k == 0 || a[k - 1] != a[i])
            a[k++] = a[i];
    return k;
}

static void sort3i(int32_t *v)
{
    if (v[0] > v[1]) { int32_t t = v[0]; v[0] = v[1]; v[1] = t; }
    if (v[1] > v[2]) { int32_t t = v[1]; v[1] = v[2]; v[2] = t; }
    if (v[0] > v[1]) { int32_t t = v[0]; v[0] = v[1]; v[1] = t; }
}

static int same_set(const int32_t *x, const int32_t *y)
{
    int32_t p[3] = {x[0], x[1], x[2]}, q[3] = {y[0], y[1], y[2]};
    sort3i(p);
    sort3i(q);
    return p[0] == q[0] && p[1] == q[1] && p[2] == q[2];
}

/* ---------------------------------------------------------------------------------- */
/* Which mesh entities are recovered constraints                                      */
/* ---------------------------------------------------------------------------------- */

static int csr(int64_t n, int64_t m, const int64_t *from, const int64_t *to, int64_t **off,
               int64_t **list)
{
    *off = calloc((size_t)n + 1, sizeof **off);
    *list = malloc((size_t)(m ? m : 1) * sizeof **list);
    if (!*off || !*list)
        return 0;
    for (int64_t i = 0; i < m; i++)
        (*off)[from[i] + 1]++;
    for (int64_t i = 0; i < n; i++)
        (*off)[i + 1] += (*off)[i];
    int64_t *fill = malloc((size_t)(n ? n : 1) * sizeof *fill);
    if (!fill)
        return 0;
    memcpy(fill, *off, (size_t)n * sizeof *fill);
    for (int64_t i = 0; i < m; i++)
        (*list)[fill[from[i]]++] = to[i];
    free(fill);
    return 1;
}

static void index_free(struct fm_retri_index *x)
{
    if (!x)
        return;
    free(x->vt_off);
    free(x->vt);
    free(x->et_off);
    free(x->et);
    free(x->ve_off);
    free(x->ve);
    free(x);
}

static struct fm_retri_index *index_build(const fm_constraints *c)
{
    struct fm_retri_index *x = calloc(1, sizeof *x);
    int64_t nt = c->num_triangles, ne = c->num_edges;
    int64_t *from = calloc((size_t)(3 * nt + 2 * ne + 1), sizeof *from);
    int64_t *to = calloc((size_t)(3 * nt + 2 * ne + 1), sizeof *to);
    int ok = x && from && to;
    if (ok) {
        int64_t nv = 0;
        for (int64_t i = 0; i < 3 * nt; i++)
            if (c->tri_vertices[i] + 1 > nv)
                nv = c->tri_vertices[i] + 1;
        x->nv = nv;
        for (int64_t i = 0; i < 3 * nt; i++) {
            from[i] = c->tri_vertices[i];
            to[i] = i / 3;
        }
        ok = csr(nv, 3 * nt, from, to, &x->vt_off, &x->vt);
        for (int64_t i = 0; ok && i < 3 * nt; i++) {
            from[i] = c->tri_edges[i];
            to[i] = i / 3;
        }
        ok = ok && csr(ne, 3 * nt, from, to, &x->et_off, &x->et);
        for (int64_t i = 0; ok && i < 2 * ne; i++) {
            from[i] = c->edge_vertices[i];
            to[i] = i / 2;
        }
        ok = ok && csr(nv, 2 * ne, from, to, &x->ve_off, &x->ve);
    }
    free(from);
    free(to);
    if (!ok) {
        index_free(x);
        return NULL;
    }
    return x;
}

static int on_triangle(const fm_constraints *c, int64_t v, int64_t t)
{
    switch (c->kind[v]) {
    case FM_POINT_INPUT:
        return c->tri_vertices[3 * t] == v || c->tri_vertices[3 * t + 1] == v ||
               c->tri_vertices[3 * t + 2] == v;
    case FM_POINT_EDGE:
        return c->tri_edges[3 * t] == c->owner[v] || c->tri_edges[3 * t + 1] == c->owner[v] ||
               c->tri_edges[3 * t + 2] == c->owner[v];
    case FM_POINT_FACE:
        return c->owner[v] == t;
    default:
        return 0;
    }
}

static int on_edge(const fm_constraints *c, int64_t v, int64_t e)
{
    if (c->kind[v] == FM_POINT_INPUT)
        return c->edge_vertices[2 * e] == v || c->edge_vertices[2 * e + 1] == v;
    return c->kind[v] == FM_POINT_EDGE && c->owner[v] == e;
}

/* Whether mesh face uvw lies on an input triangle other than s->t (all three vertices are
 * recorded on it, and it is convex): destroying it would undo that triangle's recovery. */
static int protected_face(const rt *s, int32_t u, int32_t v, int32_t w)
{
    const fm_constraints *c = s->r->con;
    const struct fm_retri_index *x = s->r->retri_index;
    const int64_t *list = NULL;
    int64_t n = 0, one;
    if (c->kind[u] == FM_POINT_INPUT && u < x->nv) {
        list = &x->vt[x->vt_off[u]];
        n = x->vt_off[u + 1] - x->vt_off[u];
    } else if (c->kind[u] == FM_POINT_EDGE) {
        list = &x->et[x->et_off[c->owner[u]]];
        n = x->et_off[c->owner[u] + 1] - x->et_off[c->owner[u]];
    } else if (c->kind[u] == FM_POINT_FACE) {
        one = c->owner[u];
        list = &one;
        n = 1;
    }
    for (int64_t i = 0; i < n; i++)
        if (list[i] != s->t && on_triangle(c, v, list[i]) && on_triangle(c, w, list[i]))
            return 1;
    return 0;
}

/* Whether mesh edge uv lies on an input edge (then it is one of its subsegments). */
static int protected_edge(const rt *s, int32_t u, int32_t v)
{
    const fm_constraints *c = s->r->con;
    const struct fm_retri_index *x = s->r->retri_index;
    if (c->kind[u] == FM_POINT_EDGE)
        return on_edge(c, v, c->owner[u]);
    if (c->kind[u] != FM_POINT_INPUT || u >= x->nv)
        return 0;
    for (int64_t i = x->ve_off[u]; i < x->ve_off[u + 1]; i++)
        if (on_edge(c, v, x->ve[i]))
            return 1;
    return 0;
}

/* ---------------------------------------------------------------------------------- */
/* The cavity                                                                          */
/* ---------------------------------------------------------------------------------- */

enum { RT_OOM = -2, RT_REFUSE = -1 };

/* The gift-wrapping tests each candidate tet against every cavity vertex and front face,
 * so one attempt costs up to (front faces) x (vertices) x (vertices + 18 front faces)
 * predicates; s->work adds (vertices + 18 front faces) per tested tet. Measured maxima:
 * 796 over the shared models (lattice none, hexagonal, adaptive), 206,563 over the fuzz
 * regressions (c660ea3e6f79); a fuzz model with a chain of Steiner points at 1e-13 spent
 * 0.8 s per attempt in exact arithmetic (4e6 and more), 16 attempts before edge stitching
 * refused it, beyond libFuzzer's 30 s under ASan. An attempt over this budget is refused
 * (the triangle is refined instead, as for any refused attempt). */
#define RT_WORK_MAX 1000000

/* orient3d(a, b, c, v), computed once per vertex and triangle: a vertex is tested in
 * every tet around it, and a vertex exactly on the plane (common on planar horizons)
 * costs an exact evaluation each time. For a vertex on the plane the cache also keeps
 * where it lies relative to the triangle (SIDE_*), decided in 2D once. */
enum { SIDE_UNKNOWN = 0, SIDE_OUT = 1, SIDE_IN = 2, SIDE_ON_EDGE = 3, SIDE_OWN = 4 };

/* Whether v is one of the triangle's own vertices (a corner, or for a triangle with
 * Steiner points a vertex recorded on it or its edges, stamped SIDE_OWN with side 0 when
 * the triangle is set up): by the constraint record it lies on the triangle, whatever its
 * rounded coordinates say. */
static int is_own(const rt *s, int32_t v)
{
    if (is_corner(s, v))
        return 1;
    const fm_recovery *r = s->r;
    return s->steiner && v >= 0 && r->side_stamp[v] == r->side_epoch &&
           r->side_where[v] == SIDE_OWN;
}

static int side(rt *s, int32_t v)
{
    if (is_corner(s, v))
        return 0;
    fm_recovery *r = s->r;
    if (r->side_stamp[v] != r->side_epoch) {
        r->side_stamp[v] = r->side_epoch;
        r->side_sign[v] = (int8_t)fm_orient3d(s->pred, s->A, s->B, s->C, P(s, v));
        r->side_where[v] = SIDE_UNKNOWN;
    }
    return r->side_sign[v];
}

/* Where vertex v, not a corner and exactly on abc's plane (side 0), lies: projected
 * along the normal's dominant axis, which keeps every orientation of points of the
 * plane (up to one global sign, taken from abc's own), so the answer is exact. */
static int where_on_plane(rt *s, int32_t v)
{
    fm_recovery *r = s->r;
    if (r->side_where[v] == SIDE_UNKNOWN) {
        const double *x = P(s, v);
        int o0 = fm_orient2d_axis(s->pred, s->A, s->B, x, s->axis) * s->tri_sign;
        int o1 = fm_orient2d_axis(s->pred, s->B, s->C, x, s->axis) * s->tri_sign;
        int o2 = fm_orient2d_axis(s->pred, s->C, s->A, x, s->axis) * s->tri_sign;
        int w = SIDE_OUT;
        if (o0 >= 0 && o1 >= 0 && o2 >= 0) /* two zeros would make v a corner */
            w = o0 && o1 && o2 ? SIDE_IN : SIDE_ON_EDGE;
        r->side_where[v] = (int8_t)w;
    }
    return r->side_where[v];
}

/* Makes the side cache cover every mesh vertex and opens a new epoch. 0 on OOM. */
static int side_cache_open(fm_recovery *r)
{
    int64_t n = r->mesh->num_vertices;
    if (n > r->side_cap) {
        int64_t cap = r->side_cap ? r->side_cap : 1024;
        while (cap < n)
            cap *= 2;
        uint32_t *stamp = realloc(r->side_stamp, (size_t)cap * sizeof *stamp);
        if (!stamp)
            return 0;
        r->side_stamp = stamp;
        int8_t *sign = realloc(r->side_sign, (size_t)cap * sizeof *sign);
        if (!sign)
            return 0;
        r->side_sign = sign;
        int8_t *where = realloc(r->side_where, (size_t)cap * sizeof *where);
        if (!where)
            return 0;
        r->side_where = where;
        memset(stamp + r->side_cap, 0, (size_t)(cap - r->side_cap) * sizeof *stamp);
        r->side_cap = cap;
    }
    if (++r->side_epoch == 0) { /* wrapped: forget every stamp */
        memset(r->side_stamp, 0, (size_t)r->side_cap * sizeof *r->side_stamp);
        r->side_epoch = 1;
    }
    return 1;
}

/* 1 when tet k's interior meets the open triangle, 0 when not, RT_REFUSE when the
 * triangle cannot be recovered this way (a vertex on it, or it would cross the hull). */
static int tet_crossed(rt *s, uint32_t k)
{
    const int32_t *tv = s->m->tets[k].v;
    int crossed = 0;
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++) {
            int32_t p = tv[i], q = tv[j];
            /* An edge at a corner meets the open triangle only if it lies in the plane
             * and then nothing is refused for it: only edges between other vertices
             * count. The same holds for an edge at any own vertex of a triangle with
             * Steiner points (the own vertices are on the triangle by record, side 0):
             * such an edge meets the triangle at its own end or lies in it, and one
             * between own vertices is a constraint of the subfaces. */
            if (p < 0 || q < 0 || is_own(s, p) || is_own(s, q))
                continue;
            int sp = side(s, p), sq = side(s, q);
            if (sp * sq > 0)
                continue; /* strictly on one side: disjoint */
            if ((sp == 0) != (sq == 0)) { /* the edge meets the plane at one endpoint */
                int w = where_on_plane(s, sp == 0 ? p : q);
                if (w == SIDE_IN || w == SIDE_ON_EDGE)
                    return RT_REFUSE; /* as FM_ST_ENDPOINT_IN / FM_ST_TOUCH_EDGE */
                continue;
            }
            fm_seg_tri st = fm_segment_triangle_sides(s->pred, P(s, p), P(s, q), s->A, s->B,
                                                      s->C, sp, sq);
            if (st == FM_ST_CROSS) {
                crossed = 1;
                if (!GROW(s->xedges, s->nxedges, s->capxedges))
                    return RT_OOM;
                s->xedges[s->nxedges++] = edge_key(p, q);
            } else if (st == FM_ST_ENDPOINT_IN || st == FM_ST_TOUCH_EDGE) {
                return RT_REFUSE;
            } else if (st == FM_ST_COPLANAR) {
                return RT_REFUSE;
            }
        }
    if (!crossed)
        return 0;
    if (fm_tet_is_infinite(s->m, k))
        return RT_REFUSE;
    for (int i = 0; i < 4; i++)
        if (!is_own(s, tv[i]) && side(s, tv[i]) == 0)
            return RT_REFUSE;
    return 1;
}

/* Tests tet k once (marks: 1 crossed, 2 not) and queues it when crossed. */
static int visit(rt *s, uint32_t k)
{
    uint8_t *mark = s->m->tet_mark;
    if (mark[k])
        return 0;
    if (!GROW(s->tested, s->ntested, s->captested))
        return RT_OOM;
    s->tested[s->ntested++] = k;
    int x = tet_crossed(s, k);
    if (x < 0) {
        mark[k] = 2;
        return x;
    }
    mark[k] = x ? 1 : 2;
    if (x) {
        if (s->ncavity >= RT_MAX_CAVITY)
            return RT_REFUSE;
        if (!GROW(s->cavity, s->ncavity, s->capcavity))
            return RT_OOM;
        s->cavity[s->ncavity++] = k;
    }
    return 0;
}

static int vert_side(const rt *s, int32_t v)
{
    for (int64_t i = 0; i < s->nverts; i++)
        if (s->verts[i].v == v)
            return s->verts[i].s;
    return 0; /* not reached: every cavity vertex is recorded */
}

static int add_vert(rt *s, int32_t v)
{
    for (int64_t i = 0; i < s->nverts; i++)
        if (s->verts[i].v == v)
            return 0;
    if (!GROW(s->verts, s->nverts, s->capverts))
        return RT_OOM;
    s->verts[s->nverts++] = (rt_vert){v, side(s, v)};
    return 0;
}

/* Finds the crossed tets, their boundary faces (with sides) and checks that removing
 * them loses no vertex and no recovered constraint. 0, RT_REFUSE or RT_OOM. */
static int analyse(rt *s)
{
    fm_tetmesh *m = s->m;
    if (s->steiner) {
        /* the uncovered part of the triangle need not be connected (subfaces already in
         * the mesh may cut it): start from around every own vertex */
        for (int64_t i = 0; i < s->nseeds; i++) {
            int x = visit(s, s->seeds[i]);
            if (x < 0)
                return x;
        }
    } else {
        int64_t n = fm_vertex_star(m, s->abc[0], &s->r->star, &s->r->star_cap);
        if (n < 0)
            return RT_OOM;
        for (int64_t i = 0; i < n; i++) {
            int x = visit(s, s->r->star[i]);
            if (x < 0)
                return x;
        }
    }
    for (int64_t i = 0; i < s->ncavity; i++)
        for (int f = 0; f < 4; f++) {
            int x = visit(s, fm_ref_tet(m->tets[s->cavity[i]].n[f]));
            if (x < 0)
                return x;
        }
    if (s->ncavity == 0)
        return RT_REFUSE;
    s->nxedges = unique_u64(s->xedges, s->nxedges);
    s->crossed_edges = (int)s->nxedges;
    for (int64_t i = 0; i < s->ncavity; i++)
        for (int j = 0; j < 4; j++)
            if (add_vert(s, m->tets[s->cavity[i]].v[j]) < 0)
                return RT_OOM;
    s->nkeys = 0;
    for (int64_t i = 0; i < s->ncavity; i++) {
        uint32_t k = s->cavity[i];
        const int32_t *tv = m->tets[k].v;
        for (int a = 0; a < 4; a++)
            for (int b = a + 1; b < 4; b++) {
                if (!GROW(s->keys, s->nkeys, s->capkeys))
                    return RT_OOM;
                s->keys[s->nkeys++] = edge_key(tv[a], tv[b]);
            }
        for (int f = 0; f < 4; f++) {
            uint32_t nb = fm_ref_tet(m->tets[k].n[f]);
            int32_t fv[3] = {tv[fm_inward_face[f][0]], tv[fm_inward_face[f][1]],
                             tv[fm_inward_face[f][2]]};
            if (m->tet_mark[nb] == 1) { /* an interior face: it goes */
                if (k < nb && protected_face(s, fv[0], fv[1], fv[2]))
                    return RT_REFUSE;
                continue;
            }
            int up = 0, down = 0;
            for (int q = 0; q < 3; q++) {
                int sd = vert_side(s, fv[q]);
                up |= sd > 0;
                down |= sd < 0;
            }
            if (up == down) /* both sides, or flat on the plane: not a cavity of abc */
                return RT_REFUSE;
            if (!GROW(s->bfaces, s->nbfaces, s->capbfaces))
                return RT_OOM;
            s->bfaces[s->nbfaces++] =
                (rt_face){{fv[0], fv[1], fv[2]}, m->tets[k].n[f], up ? 1 : -1};
            for (int q = 0; q < 3; q++) {
                if (!GROW(s->bkeys, s->nbkeys, s->capbkeys))
                    return RT_OOM;
                s->bkeys[s->nbkeys++] = edge_key(fv[q], fv[(q + 1) % 3]);
            }
        }
    }
    /* every vertex must stay: it is on the boundary */
    for (int64_t i = 0; i < s->nverts; i++) {
        int found = 0;
        for (int64_t f = 0; f < s->nbfaces && !found; f++)
            found = s->bfaces[f].v[0] == s->verts[i].v || s->bfaces[f].v[1] == s->verts[i].v ||
                    s->bfaces[f].v[2] == s->verts[i].v;
        if (!found)
            return RT_REFUSE;
    }
    /* the edges inside the cavity go: none may be a subsegment of an input edge */
    s->nkeys = unique_u64(s->keys, s->nkeys);
    s->nbkeys = unique_u64(s->bkeys, s->nbkeys);
    for (int64_t i = 0; i < s->nkeys; i++) {
        if (bsearch(&s->keys[i], s->bkeys, (size_t)s->nbkeys, sizeof *s->bkeys, cmp_u64))
            continue;
        int32_t u = (int32_t)(s->keys[i] >> 32), v = (int32_t)(s->keys[i] & 0xFFFFFFFFu);
        if (protected_edge(s, u, v))
            return RT_REFUSE;
    }
    return 0;
}

/* ---------------------------------------------------------------------------------- */
/* The subfaces of a triangle with Steiner points                                     */
/* ---------------------------------------------------------------------------------- */

/* More own vertices than this are left to refinement: the choice of subfaces below is
 * cubic in their number. */
#define RT_MAX_OWN 64

static int cmp_own(const void *x, const void *y)
{
    const rt_own *p = x, *q = y;
    return p->v < q->v ? -1 : (p->v > q->v);
}

/* The local index of mesh vertex v among the own vertices, or -1. */
static int64_t own_index(const rt *s, int32_t v)
{
    rt_own key = {v, 0};
    const rt_own *o = bsearch(&key, s->own, (size_t)s->nown, sizeof key, cmp_own);
    return o ? o - s->own : -1;
}

/* Orientation of own vertices i, j, k in abc's plane, projected along the dominant axis
 * (exact on the projected coordinates), positive when it is abc's. */
static int o2(rt *s, int64_t i, int64_t j, int64_t k)
{
    return fm_orient2d_axis(s->pred, P(s, s->own[i].v), P(s, s->own[j].v), P(s, s->own[k].v),
                            s->axis) * s->tri_sign;
}

/* Whether the projections of own vertex w and segment ij are such that w lies on the
 * closed segment's line strictly between i and j (the coordinate boxes, exact). */
static int between(rt *s, int64_t i, int64_t j, int64_t w)
{
    const double *a = P(s, s->own[i].v), *b = P(s, s->own[j].v), *x = P(s, s->own[w].v);
    int c0 = (s->axis + 1) % 3, c1 = (s->axis + 2) % 3;
    int in0 = (a[c0] < x[c0] && x[c0] < b[c0]) || (b[c0] < x[c0] && x[c0] < a[c0]);
    int in1 = (a[c1] < x[c1] && x[c1] < b[c1]) || (b[c1] < x[c1] && x[c1] < a[c1]);
    int eq0 = a[c0] == x[c0] && x[c0] == b[c0], eq1 = a[c1] == x[c1] && x[c1] == b[c1];
    return (in0 || eq0) && (in1 || eq1) && !(eq0 && eq1);
}

/* Whether segments ij and kl (projected) meet other than at a shared endpoint, exactly. */
static int conflict(rt *s, int64_t i, int64_t j, int64_t k, int64_t l)
{
    if ((i == k && j == l) || (i == l && j == k))
        return 1;
    if (i == k || i == l || j == k || j == l) { /* shared endpoint: overlap if collinear */
        int64_t p = (i == k || i == l) ? i : j;
        int64_t q = p == i ? j : i, r = p == k ? l : k;
        if (o2(s, p, q, r) != 0)
            return 0;
        return between(s, p, q, r) || between(s, p, r, q);
    }
    int a = o2(s, i, j, k), b = o2(s, i, j, l), c = o2(s, k, l, i), d = o2(s, k, l, j);
    if (a == 0 && b == 0) /* collinear: overlap when an endpoint is inside the other */
        return between(s, i, j, k) || between(s, i, j, l) || between(s, k, l, i) ||
               between(s, k, l, j);
    if (a == 0)
        return between(s, i, j, k);
    if (b == 0)
        return between(s, i, j, l);
    if (c == 0)
        return between(s, k, l, i);
    if (d == 0)
        return between(s, k, l, j);
    return a != b && c != d;
}

typedef struct {
    double len;
    int32_t i, j;
} rt_cand_edge;

static int cmp_cand_edge(const void *x, const void *y)
{
    const rt_cand_edge *p = x, *q = y;
    if (p->len != q->len)
        return p->len < q->len ? -1 : 1;
    if (p->i != q->i)
        return p->i < q->i ? -1 : 1;
    return p->j < q->j ? -1 : (p->j > q->j);
}

/* Adds edge ij to the planar graph (adj, list) unless it meets an edge already there or
 * passes through an own vertex. 1 added, 0 not. */
static int try_edge(rt *s, int64_t n, uint8_t *adj, int32_t *list, int64_t *nlist, int64_t i,
                    int64_t j)
{
    if (adj[i * n + j])
        return 1;
    for (int64_t w = 0; w < n; w++)
        if (w != i && w != j && o2(s, i, j, w) == 0 && between(s, i, j, w))
            return 0;
    for (int64_t e = 0; e < *nlist; e++)
        if (conflict(s, i, j, list[2 * e], list[2 * e + 1]))
            return 0;
    adj[i * n + j] = adj[j * n + i] = 1;
    list[2 * *nlist] = (int32_t)i;
    list[2 * *nlist + 1] = (int32_t)j;
    (*nlist)++;
    return 1;
}

/* Chooses the subfaces of triangle t: a triangulation of its own vertices (projected on
 * the dominant axis' plane) that keeps the boundary subsegments and every mesh edge
 * between own vertices (so the subfaces already in the mesh are among them), completed
 * by the shortest edges that fit (greedy). It must tile the triangle: as many triangles
 * as a triangulation of a polygon with h boundary and n - h inner vertices has
 * (2n - h - 2), all positive, every boundary subsegment used once and every other edge
 * twice. Also collects the tets around the own vertices (the seeds of the search).
 * 0, RT_REFUSE or RT_OOM. Runs before any tet mark is set (fm_vertex_star uses them). */
static int choose_subfaces(rt *s)
{
    fm_recovery *r = s->r;
    const fm_constraints *c = r->con;
    int64_t t = s->t;
    s->nown = s->nbseg = s->nsub = s->nseeds = 0;
    for (int k = 0; k < 3; k++) {
        int64_t n = fm_edge_chain(c, s->m, c->tri_edges[3 * t + k], &r->chain, &r->chain_cap);
        if (n < 0)
            return RT_OOM;
        for (int64_t i = 0; i < n; i++) {
            if (!GROW(s->own, s->nown, s->capown))
                return RT_OOM;
            s->own[s->nown++] = (rt_own){(int32_t)r->chain[i], 1 << k};
        }
        for (int64_t i = 0; i + 1 < n; i++) {
            if (s->nbseg + 2 > s->capbseg && !grow((void **)&s->bseg, &s->capbseg, sizeof *s->bseg))
                return RT_OOM;
            s->bseg[s->nbseg++] = r->chain[i];
            s->bseg[s->nbseg++] = r->chain[i + 1];
        }
    }
    for (int64_t v = c->tri_first[t]; v >= 0; v = c->next_same_owner[v]) {
        if (!GROW(s->own, s->nown, s->capown))
            return RT_OOM;
        s->own[s->nown++] = (rt_own){(int32_t)v, 0};
    }
    qsort(s->own, (size_t)s->nown, sizeof *s->own, cmp_own);
    int64_t n = 0, h = 0;
    for (int64_t i = 0; i < s->nown; i++) {
        if (n > 0 && s->own[n - 1].v == s->own[i].v)
            s->own[n - 1].edges |= s->own[i].edges;
        else
            s->own[n++] = s->own[i];
    }
    s->nown = n;
    if (n > RT_MAX_OWN)
        return RT_REFUSE;
    for (int64_t b = 0; b < s->nbseg; b += 2)
        if (!fm_mesh_has_edge(s->m, (int32_t)s->bseg[b], (int32_t)s->bseg[b + 1]))
            return RT_REFUSE; /* the edge is not recovered yet */
    for (int64_t i = 0; i < n; i++) {
        int32_t v = s->own[i].v;
        h += s->own[i].edges != 0;
        r->side_stamp[v] = r->side_epoch;
        r->side_sign[v] = 0;
        r->side_where[v] = SIDE_OWN;
    }
    /* the planar graph: constraints first, refused when they meet */
    int ret = RT_OOM;
    uint8_t *adj = calloc((size_t)(n * n), 1);
    uint8_t *use = calloc((size_t)(n * n), 1);
    int32_t *list = malloc((size_t)(n * n + 2) * sizeof *list);
    rt_cand_edge *cand = malloc((size_t)(n * n / 2 + 1) * sizeof *cand);
    if (!adj || !use || !list || !cand)
        goto out;
    int64_t nlist = 0, ncand = 0;
    ret = RT_REFUSE;
    for (int64_t b = 0; b < s->nbseg; b += 2) {
        int64_t i = own_index(s, (int32_t)s->bseg[b]), j = own_index(s, (int32_t)s->bseg[b + 1]);
        if (!try_edge(s, n, adj, list, &nlist, i, j))
            goto out;
    }
    for (int64_t i = 0; i < n; i++) {
        int64_t ns = fm_vertex_star(s->m, s->own[i].v, &r->star, &r->star_cap);
        if (ns < 0) {
            ret = RT_OOM;
            goto out;
        }
        for (int64_t k = 0; k < ns; k++) {
            if (!GROW(s->seeds, s->nseeds, s->capseeds)) {
                ret = RT_OOM;
                goto out;
            }
            s->seeds[s->nseeds++] = r->star[k];
            const int32_t *tv = s->m->tets[r->star[k]].v;
            for (int q = 0; q < 4; q++) {
                int64_t j = tv[q] > s->own[i].v ? own_index(s, tv[q]) : -1;
                if (j < 0 || adj[i * n + j])
                    continue;
                if ((s->own[i].edges & s->own[j].edges) || !try_edge(s, n, adj, list, &nlist, i, j))
                    goto out; /* along an edge but not a subsegment, or crossing */
            }
        }
    }
    /* the rest, shortest first, until the graph has a triangulation's 3n - h - 3 edges */
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = i + 1; j < n; j++) {
            if (adj[i * n + j] || (s->own[i].edges & s->own[j].edges))
                continue;
            const double *a = P(s, s->own[i].v), *b = P(s, s->own[j].v);
            double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
            cand[ncand++] = (rt_cand_edge){d[0] * d[0] + d[1] * d[1] + d[2] * d[2], (int32_t)i,
                                           (int32_t)j};
        }
    qsort(cand, (size_t)ncand, sizeof *cand, cmp_cand_edge);
    for (int64_t e = 0; e < ncand && nlist < 3 * n - h - 3; e++)
        try_edge(s, n, adj, list, &nlist, cand[e].i, cand[e].j);
    if (nlist != 3 * n - h - 3)
        goto out;
    /* its triangles: the empty 3-cycles */
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = i + 1; j < n; j++) {
            if (!adj[i * n + j])
                continue;
            for (int64_t k = j + 1; k < n; k++) {
                if (!adj[i * n + k] || !adj[j * n + k])
                    continue;
                int o = o2(s, i, j, k);
                if (o == 0)
                    continue;
                int64_t p = i, q = o > 0 ? j : k, w = o > 0 ? k : j;
                int empty = 1;
                for (int64_t x = 0; x < n && empty; x++)
                    if (x != p && x != q && x != w)
                        empty = !(o2(s, p, q, x) >= 0 && o2(s, q, w, x) >= 0 &&
                                  o2(s, w, p, x) >= 0);
                if (!empty)
                    continue;
                if (!GROW(s->sub, s->nsub, s->capsub)) {
                    ret = RT_OOM;
                    goto out;
                }
                s->sub[s->nsub++] = (rt_sub){{s->own[p].v, s->own[q].v, s->own[w].v}, 0};
                use[p * n + q]++;
                use[q * n + w]++;
                use[w * n + p]++;
            }
        }
    if (s->nsub != 2 * n - h - 2)
        goto out;
    /* every edge once in each direction, a boundary subsegment once in abc's direction */
    for (int64_t e = 0; e < nlist; e++) {
        int64_t i = list[2 * e], j = list[2 * e + 1];
        int boundary = (s->own[i].edges & s->own[j].edges) != 0;
        if (boundary ? use[i * n + j] + use[j * n + i] != 1
                     : use[i * n + j] != 1 || use[j * n + i] != 1)
            goto out;
    }
    for (int64_t f = 0; f < s->nsub; f++) {
        const int32_t *v = s->sub[f].v;
        int64_t ns = fm_vertex_star(s->m, v[0], &r->star, &r->star_cap);
        if (ns < 0) {
            ret = RT_OOM;
            goto out;
        }
        for (int64_t k = 0; k < ns && !s->sub[f].exists; k++) {
            const int32_t *tv = s->m->tets[r->star[k]].v;
            int hb = 0, hc = 0;
            for (int q = 0; q < 4; q++) {
                hb |= tv[q] == v[1];
                hc |= tv[q] == v[2];
            }
            s->sub[f].exists = hb && hc;
        }
    }
    ret = 0;
out:
    free(adj);
    free(use);
    free(list);
    free(cand);
    return ret;
}

/* For a triangle with Steiner points: some subface must be missing, and the missing ones
 * must have their corners among the cavity's vertices (else the cavity does not reach
 * all of them and the filling could not close). 0 or RT_REFUSE. */
static int check_subfaces(rt *s)
{
    int missing = 0;
    for (int64_t f = 0; f < s->nsub; f++) {
        if (s->sub[f].exists)
            continue;
        missing = 1;
        for (int q = 0; q < 3; q++) {
            int found = 0;
            for (int64_t i = 0; i < s->nverts && !found; i++)
                found = s->verts[i].v == s->sub[f].v[q];
            if (!found)
                return RT_REFUSE;
        }
    }
    return missing ? 0 : RT_REFUSE;
}

/* ---------------------------------------------------------------------------------- */
/* Gift-wrapping one part                                                              */
/* ---------------------------------------------------------------------------------- */

static int bad_contact(fm_seg_tri st)
{
    return st == FM_ST_CROSS || st == FM_ST_ENDPOINT_IN || st == FM_ST_TOUCH_EDGE;
}

/* Whether the tet T (positively oriented) on front face `skip` has a part's vertex in it
 * or on its boundary, or meets a front face other than its own in its interior. */
static int tet_valid(rt *s, const int32_t T[4], int64_t skip)
{
    int32_t F[4][3];
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 3; k++)
            F[i][k] = T[fm_inward_face[i][k]];
    for (int64_t i = 0; i < s->ncand; i++) {
        int32_t x = s->cand[i];
        if (x == T[0] || x == T[1] || x == T[2] || x == T[3])
            continue;
        int inside = 1;
        for (int f = 0; f < 4 && inside; f++)
            inside = fm_orient3d(s->pred, P(s, F[f][0]), P(s, F[f][1]), P(s, F[f][2]),
                                 P(s, x)) >= 0;
        if (inside)
            return 0;
    }
    for (int64_t g = 0; g < s->nfront; g++) {
        if (g == skip)
            continue;
        const int32_t *G = s->front[g].v;
        int own = 0;
        for (int f = 0; f < 4 && !own; f++)
            own = same_set(G, F[f]);
        if (own)
            continue;
        for (int e = 0; e < 3; e++) {
            int32_t x = G[e], y = G[(e + 1) % 3];
            int xin = x == T[0] || x == T[1] || x == T[2] || x == T[3];
            int yin = y == T[0] || y == T[1] || y == T[2] || y == T[3];
            if (xin && yin)
                continue;
            for (int f = 0; f < 4; f++)
                if (bad_contact(fm_segment_triangle(s->pred, P(s, x), P(s, y), P(s, F[f][0]),
                                                    P(s, F[f][1]), P(s, F[f][2]))))
                    return 0;
        }
        for (int i = 0; i < 4; i++)
            for (int j = i + 1; j < 4; j++) {
                int32_t x = T[i], y = T[j];
                int xin = x == G[0] || x == G[1] || x == G[2];
                int yin = y == G[0] || y == G[1] || y == G[2];
                if (xin && yin)
                    continue;
                if (bad_contact(fm_segment_triangle(s->pred, P(s, x), P(s, y), P(s, G[0]),
                                                    P(s, G[1]), P(s, G[2]))))
                    return 0;
            }
    }
    return 1;
}

static int64_t find_front(const rt *s, const int32_t *v)
{
    for (int64_t g = 0; g < s->nfront; g++)
        if (same_set(s->front[g].v, v))
            return g;
    return -1;
}

static void remove_front(rt *s, int64_t g)
{
    memmove(&s->front[g], &s->front[g + 1], (size_t)(s->nfront - g - 1) * sizeof *s->front);
    s->nfront--;
}

/* Fills the part on `side` of abc. 0, RT_REFUSE (cannot be filled) or RT_OOM. */
static int fill_part(rt *s, int side)
{
    s->nfront = s->ncand = 0;
    if (!GROW(s->front, s->nfront, s->capfront))
        return RT_OOM;
    s->nfront = 0;
    for (int64_t f = 0; f < s->nsub; f++) {
        const int32_t *v = s->sub[f].v;
        if (s->sub[f].exists)
            continue;
        if (!GROW(s->front, s->nfront, s->capfront))
            return RT_OOM;
        s->front[s->nfront++] = side > 0 ? (rt_face){{v[0], v[1], v[2]}, FM_NOREF, side}
                                         : (rt_face){{v[0], v[2], v[1]}, FM_NOREF, side};
    }
    for (int64_t f = 0; f < s->nbfaces; f++) {
        if (s->bfaces[f].side != side)
            continue;
        if (!GROW(s->front, s->nfront, s->capfront))
            return RT_OOM;
        s->front[s->nfront++] = s->bfaces[f];
    }
    for (int64_t i = 0; i < s->nverts; i++) {
        if (s->verts[i].s == -side)
            continue;
        if (!GROW(s->cand, s->ncand, s->capcand))
            return RT_OOM;
        s->cand[s->ncand++] = s->verts[i].v;
    }
    /* candidates in index order: the choice does not depend on how they were found */
    for (int64_t i = 1; i < s->ncand; i++)
        for (int64_t j = i; j > 0 && s->cand[j - 1] > s->cand[j]; j--) {
            int32_t x = s->cand[j];
            s->cand[j] = s->cand[j - 1];
            s->cand[j - 1] = x;
        }
    int64_t steps = 0, limit = 4 * (s->nfront + s->ncand) + 16;
    while (s->nfront > 0) {
        if (++steps > limit)
            return RT_REFUSE;
        int32_t u = s->front[0].v[0], v = s->front[0].v[1], w = s->front[0].v[2];
        int32_t best = -1;
        for (int64_t i = 0; i < s->ncand; i++) {
            int32_t x = s->cand[i];
            if (x == u || x == v || x == w ||
                fm_orient3d(s->pred, P(s, u), P(s, v), P(s, w), P(s, x)) <= 0)
                continue;
            if (best >= 0) {
                int64_t ids[5] = {fm_vertex_id(s->m, u), fm_vertex_id(s->m, v),
                                  fm_vertex_id(s->m, w), fm_vertex_id(s->m, best),
                                  fm_vertex_id(s->m, x)};
                if (fm_insphere_perturbed(s->pred, P(s, u), P(s, v), P(s, w), P(s, best),
                                          P(s, x), ids) <= 0)
                    continue; /* x is outside best's sphere: best stays */
            }
            int32_t T[4] = {u, v, w, x};
            s->work += s->ncand + 18 * s->nfront;
            if (s->work > RT_WORK_MAX)
                return RT_REFUSE;
            if (tet_valid(s, T, 0))
                best = x;
        }
        if (best < 0)
            return RT_REFUSE;
        int32_t T[4] = {u, v, w, best};
        if (!GROW(s->tets, s->ntets, s->captets))
            return RT_OOM;
        s->tets[s->ntets++] = (rt_tet){{u, v, w, best}};
        remove_front(s, 0);
        for (int f = 0; f < 3; f++) { /* faces 0..2 of T: those through the apex */
            int32_t in[3] = {T[fm_inward_face[f][0]], T[fm_inward_face[f][1]],
                             T[fm_inward_face[f][2]]};
            int64_t g = find_front(s, in);
            if (g >= 0) {
                if (!(s->front[g].v[0] == in[0] && s->front[g].v[1] == in[1] &&
                      s->front[g].v[2] == in[2]) &&
                    !(s->front[g].v[0] == in[1] && s->front[g].v[1] == in[2] &&
                      s->front[g].v[2] == in[0]) &&
                    !(s->front[g].v[0] == in[2] && s->front[g].v[1] == in[0] &&
                      s->front[g].v[2] == in[1]))
                    return RT_REFUSE; /* the same face facing away from T: overlap */
                remove_front(s, g);
                continue;
            }
            if (!GROW(s->front, s->nfront, s->capfront))
                return RT_OOM;
            rt_face nf = {{in[0], in[2], in[1]}, FM_NOREF, side}; /* facing away from T */
            s->front[s->nfront++] = nf;
        }
    }
    return 0;
}

/* ---------------------------------------------------------------------------------- */
/* Replacing the cavity                                                                */
/* ---------------------------------------------------------------------------------- */

static int cmp_slot(const void *x, const void *y)
{
    const rt_slot *p = x, *q = y;
    for (int k = 0; k < 3; k++)
        if (p->v[k] != q->v[k])
            return p->v[k] < q->v[k] ? -1 : 1;
    return p->who < q->who ? -1 : (p->who > q->who);
}

/* Pairs every face of the new tets with its twin (another new tet or the tet outside the
 * boundary face): each must occur exactly twice. 0, RT_REFUSE or RT_OOM. */
static int pair_faces(rt *s)
{
    s->nslots = 0;
    for (int64_t k = 0; k < s->ntets; k++)
        for (int f = 0; f < 4; f++) {
            if (!GROW(s->slots, s->nslots, s->capslots))
                return RT_OOM;
            rt_slot *sl = &s->slots[s->nslots++];
            for (int q = 0; q < 3; q++)
                sl->v[q] = s->tets[k].v[fm_inward_face[f][q]];
            sort3i(sl->v);
            sl->who = 4 * k + f;
        }
    for (int64_t b = 0; b < s->nbfaces; b++) {
        if (!GROW(s->slots, s->nslots, s->capslots))
            return RT_OOM;
        rt_slot *sl = &s->slots[s->nslots++];
        memcpy(sl->v, s->bfaces[b].v, sizeof sl->v);
        sort3i(sl->v);
        sl->who = -1 - b;
    }
    qsort(s->slots, (size_t)s->nslots, sizeof *s->slots, cmp_slot);
    if (s->nslots % 2)
        return RT_REFUSE;
    for (int64_t i = 0; i < s->nslots; i += 2) {
        const rt_slot *x = &s->slots[i], *y = &s->slots[i + 1];
        if (x->v[0] != y->v[0] || x->v[1] != y->v[1] || x->v[2] != y->v[2] ||
            (x->who < 0 && y->who < 0) ||
            (i + 2 < s->nslots && y->v[0] == s->slots[i + 2].v[0] &&
             y->v[1] == s->slots[i + 2].v[1] && y->v[2] == s->slots[i + 2].v[2]))
            return RT_REFUSE;
    }
    return 0;
}

static fm_status replace_cavity(rt *s, fm_error *error)
{
    fm_tetmesh *m = s->m;
    for (int64_t i = 0; i < s->ncavity; i++)
        fm_tetmesh_free_tet(m, s->cavity[i]);
    uint32_t *ids = malloc((size_t)s->ntets * sizeof *ids);
    if (!ids)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t k = 0; k < s->ntets; k++) {
        fm_status st = fm_tetmesh_new_tet(m, &ids[k], error);
        if (st != FM_OK) {
            free(ids);
            return st;
        }
        for (int q = 0; q < 4; q++) {
            m->tets[ids[k]].v[q] = s->tets[k].v[q];
            m->tets[ids[k]].n[q] = FM_NOREF;
        }
    }
    for (int64_t i = 0; i < s->nslots; i += 2) {
        const rt_slot *x = &s->slots[i], *y = &s->slots[i + 1];
        if (x->who < 0) { /* sorted: a boundary face comes first */
            fm_tet_link(m, fm_make_ref(ids[y->who / 4], (int)(y->who % 4)),
                        s->bfaces[-1 - x->who].outer);
        } else {
            fm_tet_link(m, fm_make_ref(ids[x->who / 4], (int)(x->who % 4)),
                        fm_make_ref(ids[y->who / 4], (int)(y->who % 4)));
        }
    }
    for (int64_t k = 0; k < s->ntets; k++)
        for (int q = 0; q < 4; q++)
            m->vertex_tet[s->tets[k].v[q]] = ids[k];
    if (s->r->dt)
        s->r->dt->hint = ids[0];
    free(ids);
    return FM_OK;
}

/* FNV-1a over what the filling of the parts reads (the subfaces and whether they exist,
 * the boundary faces with their sides, the vertices with their sides, in the order the
 * filling sees them): two cavities of a triangle with the same signature are filled the
 * same way (the coordinates of a vertex never change). Never 0, which means "none". A
 * collision could only defer a triangle whose re-triangulation fails, which Phase B
 * detects and undoes like any failure. */
static uint64_t cavity_signature(const rt *s)
{
    uint64_t h = 0xcbf29ce484222325u;
#define MIX(x) (h = (h ^ (uint64_t)(uint32_t)(x)) * 0x100000001b3u)
    MIX(s->t);
    MIX(s->nsub);
    for (int64_t f = 0; f < s->nsub; f++) {
        for (int q = 0; q < 3; q++)
            MIX(s->sub[f].v[q]);
        MIX(s->sub[f].exists);
    }
    MIX(s->nbfaces);
    for (int64_t f = 0; f < s->nbfaces; f++) {
        for (int q = 0; q < 3; q++)
            MIX(s->bfaces[f].v[q]);
        MIX(s->bfaces[f].side);
    }
    MIX(s->nverts);
    for (int64_t i = 0; i < s->nverts; i++) {
        MIX(s->verts[i].v);
        MIX(s->verts[i].s);
    }
#undef MIX
    return h ? h : 1;
}

fm_status fm_retriangulate_face(fm_recovery *r, int64_t t, int apply, int *done,
                                fm_error *error)
{
    *done = 0;
    if (!r->retri_index) {
        r->retri_index = index_build(r->con);
        if (!r->retri_index)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    if (!side_cache_open(r))
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    rt s;
    memset(&s, 0, sizeof s);
    s.r = r;
    s.m = r->mesh;
    s.pred = &r->mesh->pred;
    s.t = t;
    for (int k = 0; k < 3; k++)
        s.abc[k] = (int32_t)r->con->tri_vertices[3 * t + k];
    memcpy(s.A, P(&s, s.abc[0]), sizeof s.A);
    memcpy(s.B, P(&s, s.abc[1]), sizeof s.B);
    memcpy(s.C, P(&s, s.abc[2]), sizeof s.C);
    s.axis = fm_dominant_axis(s.pred, s.A, s.B, s.C);
    s.tri_sign = s.axis >= 0 ? fm_orient2d_axis(s.pred, s.A, s.B, s.C, s.axis) : 0;
    if (s.tri_sign == 0) /* degenerate: refused by validation, never recovered here */
        return FM_OK;
    s.steiner = !fm_triangle_is_plain(r, t);
    int x = 0;
    if (s.steiner) {
        x = choose_subfaces(&s);
    } else {
        if (!GROW(s.sub, s.nsub, s.capsub))
            x = RT_OOM;
        else
            s.sub[s.nsub++] = (rt_sub){{s.abc[0], s.abc[1], s.abc[2]}, 0};
    }
    if (x == 0)
        x = analyse(&s);
    for (int64_t i = 0; i < s.ntested; i++)
        s.m->tet_mark[s.tested[i]] = 0;
    if (x == 0 && s.steiner)
        x = check_subfaces(&s);
    /* a dry run on the cavity of the last successful one: the same answer, no filling */
    uint64_t sig = x == 0 && !apply && r->retri_sig ? cavity_signature(&s) : 0;
    int reused = sig != 0 && r->retri_sig[t] == sig;
    if (x == 0 && !reused)
        x = fill_part(&s, 1);
    if (x == 0 && !reused)
        x = fill_part(&s, -1);
    if (x == 0 && !reused)
        x = pair_faces(&s);
    if (sig && x != RT_OOM)
        r->retri_sig[t] = x == 0 ? sig : 0;
    fm_status st = FM_OK;
    if (x == RT_OOM)
        st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                     "out of memory re-triangulating around face %lld",
                     (long long)r->con->tri_face[t]);
    if (x == 0) {
        *done = 1;
        if (apply) {
            st = replace_cavity(&s, error);
            int kind = s.crossed_edges < FM_RETRI_OPERATORS ? s.crossed_edges - 1
                                                             : FM_RETRI_OPERATORS - 1;
            r->retri_stats[kind < 0 ? 0 : kind]++;
            if (s.steiner)
                r->retri_stats[FM_RETRI_STEINER]++;
        }
    }
    rt_free(&s);
    return st;
}

/* ---------------------------------------------------------------------------------- */
/* Phase B                                                                             */
/* ---------------------------------------------------------------------------------- */

static int has_face(fm_recovery *r, int64_t t)
{
    const int64_t *v = &r->con->tri_vertices[3 * t];
    int64_t n = fm_vertex_star(r->mesh, (int32_t)v[0], &r->star, &r->star_cap);
    for (int64_t k = 0; k < n; k++) {
        const int32_t *tv = r->mesh->tets[r->star[k]].v;
        int hb = 0, hc = 0;
        for (int q = 0; q < 4; q++) {
            hb |= tv[q] == v[1];
            hc |= tv[q] == v[2];
        }
        if (hb && hc)
            return 1;
    }
    return 0;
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

fm_status fm_recover_faces_local(fm_recovery *r, int *restart, fm_error *error)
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

void fm_recovery_free_local(fm_recovery *r)
{
    free(r->refine_mark);
    free(r->steiner_tries);
    r->steiner_tries = NULL;
    free(r->retri_sig);
    r->retri_sig = NULL;
    free(r->deferred);
    index_free(r->retri_index);
    free(r->side_stamp);
    free(r->side_sign);
    free(r->side_where);
    r->side_stamp = NULL;
    r->side_sign = NULL;
    r->side_where = NULL;
    r->side_cap = 0;
    r->side_epoch = 0;
    r->refine_mark = NULL;
    r->deferred = NULL;
    r->retri_index = NULL;
    r->num_deferred = r->deferred_cap = 0;
}
