/*
 * retri.c -- face recovery by local re-triangulation (retri.h): the entry point, the
 * gift-wrapping of each part and the replacement of the cavity; the cavity itself is
 * found in retri_cavity.c, the subfaces of a triangle with Steiner points are chosen in
 * retri_subfaces.c (their shared state: retri_state.h). Why the result is right:
 *
 * Crossing. Let abc be an input triangle whose edges are mesh edges and whose vertices
 * are its own corners (a plain triangle; triangles with Steiner points are at the end of
 * this comment), so every test below is exact on input coordinates. A tet's interior
 * meets the open triangle exactly when one of its edges crosses the open triangle
 * (FM_ST_CROSS), unless a mesh vertex lies on the open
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
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "recover/cover.h"
#include "recover/retri_state.h"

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
    free(s->cand_base);
    free(s->cand_apex);
    free(s->front_base);
    free(s->front_apex);
    free(s->front_contact);
    free(s->slots);
    free(s->own);
    free(s->bseg);
    free(s->sub);
    free(s->seeds);
}

static int same_set(const int32_t *x, const int32_t *y)
{
    int32_t p[3] = {x[0], x[1], x[2]}, q[3] = {y[0], y[1], y[2]};
    fm_sort3_i32(p);
    fm_sort3_i32(q);
    return p[0] == q[0] && p[1] == q[1] && p[2] == q[2];
}

/* ---------------------------------------------------------------------------------- */
/* Gift-wrapping one part                                                              */
/* ---------------------------------------------------------------------------------- */

/* The gift-wrapping tests each candidate tet against every cavity vertex and front face,
 * so one attempt costs up to (front faces) x (vertices) x (vertices + 18 front faces)
 * predicates; s->work adds (vertices + 18 front faces) per tested tet. The budget lies far
 * above what valid cavities need (well under 10^4 on the shared models, a few 10^5 on the
 * hardest regression inputs) and bounds an attempt on a degenerate cavity (a chain of
 * Steiner points nearly on a line, every predicate exact) to a fraction of a second. An
 * attempt over this budget is refused (the triangle is refined instead, as for any
 * refused attempt), so the bound never changes a mesh that succeeds within it. */
#define RT_WORK_MAX 1000000

static int bad_contact(fm_seg_tri st)
{
    return st == FM_ST_CROSS || st == FM_ST_ENDPOINT_IN || st == FM_ST_TOUCH_EDGE;
}

/* The index of vertex v among the part's candidates (sorted), -1 when it is not one. */
static int64_t cand_index(const rt *s, int32_t v)
{
    int64_t lo = 0, hi = s->ncand;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (s->cand[mid] < v)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < s->ncand && s->cand[lo] == v ? lo : -1;
}

/* orient3d(F, v) for face f of the tested tet: face 3 is the step's front face uvw and f
 * < 3 goes through the apex; each value is computed once per step (f = 3) or per apex. */
static int face_side(rt *s, int32_t F[4][3], int f, int32_t v)
{
    int64_t i = cand_index(s, v);
    int8_t *slot = i < 0 ? NULL : f == 3 ? &s->cand_base[i] : &s->cand_apex[3 * i + f];
    if (slot && *slot != 2)
        return *slot;
    int o = fm_orient3d(s->pred, P(s, F[f][0]), P(s, F[f][1]), P(s, F[f][2]), P(s, v));
    if (slot)
        *slot = (int8_t)o;
    return o;
}

/* orient3d(G, T[k]) for front face g: once per step for the corners of uvw (k < 3), once
 * per apex for the apex (k = 3). */
static int front_side(rt *s, int64_t g, const int32_t T[4], int k)
{
    int8_t *slot = k < 3 ? &s->front_base[3 * g + k] : &s->front_apex[g];
    if (*slot == 2) {
        const int32_t *G = s->front[g].v;
        *slot = (int8_t)fm_orient3d(s->pred, P(s, G[0]), P(s, G[1]), P(s, G[2]), P(s, T[k]));
    }
    return *slot;
}

/* Whether segment xy and triangle abc meet badly, from the orientations of x and y
 * against abc's plane. */
static int bad_sides(rt *s, int32_t x, int32_t y, const int32_t *abc, int ox, int oy)
{
    if (ox * oy > 0)
        return 0;
    return bad_contact(fm_segment_triangle_sides(s->pred, P(s, x), P(s, y), P(s, abc[0]),
                                                 P(s, abc[1]), P(s, abc[2]), ox, oy));
}

/* Whether the tet T (positively oriented) on front face `skip` has a part's vertex in it
 * or on its boundary, or meets a front face other than its own in its interior. Every
 * test is the exact predicate on the same points as when it is evaluated afresh; the
 * caches of the step and of the apex (retri_state.h) only keep its value. */
static int tet_valid(rt *s, const int32_t T[4], int64_t skip)
{
    int32_t F[4][3];
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 3; k++)
            F[i][k] = T[fm_inward_face[i][k]];
    memset(s->cand_apex, 2, (size_t)(3 * s->ncand));
    memset(s->front_apex, 2, (size_t)s->nfront);
    for (int64_t i = 0; i < s->ncand; i++) {
        int32_t x = s->cand[i];
        if (x == T[0] || x == T[1] || x == T[2] || x == T[3])
            continue;
        int inside = face_side(s, F, 3, x) >= 0;
        for (int f = 0; f < 3 && inside; f++)
            inside = face_side(s, F, f, x) >= 0;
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
        uint16_t *contact = &s->front_contact[g];
        for (int e = 0; e < 3; e++) {
            int32_t x = G[e], y = G[(e + 1) % 3];
            int xin = x == T[0] || x == T[1] || x == T[2] || x == T[3];
            int yin = y == T[0] || y == T[1] || y == T[2] || y == T[3];
            if (xin && yin)
                continue;
            if (!(*contact >> (2 * e) & 1)) { /* against uvw: the same for every apex */
                int bad = bad_contact(fm_segment_triangle(s->pred, P(s, x), P(s, y),
                                                          P(s, F[3][0]), P(s, F[3][1]),
                                                          P(s, F[3][2])));
                *contact |= (uint16_t)((1 | bad << 1) << (2 * e));
            }
            if (*contact >> (2 * e + 1) & 1)
                return 0;
            for (int f = 0; f < 3; f++)
                if (bad_sides(s, x, y, F[f], face_side(s, F, f, x), face_side(s, F, f, y)))
                    return 0;
        }
        for (int i = 0; i < 4; i++)
            for (int j = i + 1; j < 4; j++) {
                int32_t x = T[i], y = T[j];
                int xin = x == G[0] || x == G[1] || x == G[2];
                int yin = y == G[0] || y == G[1] || y == G[2];
                if (xin && yin)
                    continue;
                if (j < 3) { /* an edge of uvw: the same for every apex */
                    int bit = 6 + 2 * (i + j - 1);
                    if (!(*contact >> bit & 1)) {
                        int bad = bad_sides(s, x, y, G, front_side(s, g, T, i),
                                            front_side(s, g, T, j));
                        *contact |= (uint16_t)((1 | bad << 1) << bit);
                    }
                    if (*contact >> (bit + 1) & 1)
                        return 0;
                    continue;
                }
                if (bad_sides(s, x, y, G, front_side(s, g, T, i), front_side(s, g, T, j)))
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
    if (!fm_grow((void **)&s->cand_base, &s->cap_cand_base, s->ncand + 1, 1) ||
        !fm_grow((void **)&s->cand_apex, &s->cap_cand_apex, 3 * s->ncand + 3, 1))
        return RT_OOM;
    int64_t steps = 0, limit = 4 * (s->nfront + s->ncand) + 16;
    while (s->nfront > 0) {
        if (++steps > limit)
            return RT_REFUSE;
        if (!fm_grow((void **)&s->front_base, &s->cap_front_base, 3 * s->nfront + 3, 1) ||
            !fm_grow((void **)&s->front_apex, &s->cap_front_apex, s->nfront + 1, 1) ||
            !fm_grow((void **)&s->front_contact, &s->cap_front_contact, s->nfront + 1,
                     sizeof *s->front_contact))
            return RT_OOM;
        memset(s->cand_base, 2, (size_t)s->ncand);
        memset(s->front_base, 2, (size_t)(3 * s->nfront));
        memset(s->front_contact, 0, (size_t)s->nfront * sizeof *s->front_contact);
        int32_t u = s->front[0].v[0], v = s->front[0].v[1], w = s->front[0].v[2];
        /* The Delaunay apex d (the positive candidate whose sphere with uvw holds no
         * other one: spheres through uvw are ordered, the perturbed insphere is that
         * order) is what the scan below chooses whenever d is valid (it lies inside the
         * sphere of every other candidate, and no candidate lies inside its sphere): it
         * is tested first, and the scan runs only when it is not valid. */
        int32_t best = -1, d = -1;
        for (int64_t i = 0; i < s->ncand; i++) {
            int32_t x = s->cand[i];
            if (x == u || x == v || x == w)
                continue;
            if (s->cand_base[i] == 2)
                s->cand_base[i] =
                    (int8_t)fm_orient3d(s->pred, P(s, u), P(s, v), P(s, w), P(s, x));
            if (s->cand_base[i] <= 0)
                continue;
            if (d >= 0) {
                int64_t ids[5] = {fm_vertex_id(s->m, u), fm_vertex_id(s->m, v),
                                  fm_vertex_id(s->m, w), fm_vertex_id(s->m, d),
                                  fm_vertex_id(s->m, x)};
                if (fm_insphere_perturbed(s->pred, P(s, u), P(s, v), P(s, w), P(s, d),
                                          P(s, x), ids) <= 0)
                    continue;
            }
            d = x;
        }
        if (d >= 0) {
            int32_t T[4] = {u, v, w, d};
            s->work += s->ncand + 18 * s->nfront;
            if (s->work > RT_WORK_MAX)
                return RT_REFUSE;
            if (tet_valid(s, T, 0))
                best = d;
        }
        for (int64_t i = 0; d >= 0 && best != d && i < s->ncand; i++) {
            int32_t x = s->cand[i];
            if (x == u || x == v || x == w || s->cand_base[i] <= 0)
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
            fm_sort3_i32(sl->v);
            sl->who = 4 * k + f;
        }
    for (int64_t b = 0; b < s->nbfaces; b++) {
        if (!GROW(s->slots, s->nslots, s->capslots))
            return RT_OOM;
        rt_slot *sl = &s->slots[s->nslots++];
        memcpy(sl->v, s->bfaces[b].v, sizeof sl->v);
        fm_sort3_i32(sl->v);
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

/* Sets up the re-triangulation of triangle t in s (the subfaces, the cavity and its
 * checks): 0 when the cavity can be filled next, RT_REFUSE, RT_OOM, or 1 when t is
 * degenerate (refused by validation, never recovered here). */
static int setup(rt *s, fm_recovery *r, int64_t t)
{
    memset(s, 0, sizeof *s);
    if (!r->retri_index) {
        r->retri_index = fm_rt_index_build(r->con);
        if (!r->retri_index)
            return RT_OOM;
    }
    if (!fm_rt_side_cache_open(r))
        return RT_OOM;
    s->r = r;
    s->m = r->mesh;
    s->pred = &r->mesh->pred;
    s->t = t;
    s->clash[0] = -1;
    for (int k = 0; k < 3; k++)
        s->abc[k] = (int32_t)r->con->tri_vertices[3 * t + k];
    memcpy(s->A, P(s, s->abc[0]), sizeof s->A);
    memcpy(s->B, P(s, s->abc[1]), sizeof s->B);
    memcpy(s->C, P(s, s->abc[2]), sizeof s->C);
    s->axis = fm_dominant_axis(s->pred, s->A, s->B, s->C);
    s->tri_sign = s->axis >= 0 ? fm_orient2d_axis(s->pred, s->A, s->B, s->C, s->axis) : 0;
    if (s->tri_sign == 0)
        return 1;
    s->steiner = !fm_triangle_is_plain(r, t);
    int x = 0;
    if (s->steiner) {
        x = fm_rt_choose_subfaces(s);
    } else {
        if (!GROW(s->sub, s->nsub, s->capsub))
            x = RT_OOM;
        else
            s->sub[s->nsub++] = (rt_sub){{s->abc[0], s->abc[1], s->abc[2]}, 0};
    }
    if (x == 0)
        x = fm_rt_analyse(s);
    for (int64_t i = 0; i < s->ntested; i++)
        s->m->tet_mark[s->tested[i]] = 0;
    if (x == 0 && s->steiner)
        x = fm_rt_check_subfaces(s);
    return x;
}

fm_status fm_retriangulate_face(fm_recovery *r, int64_t t, int apply, int *done,
                                fm_error *error)
{
    *done = 0;
    rt s;
    int x = setup(&s, r, t);
    if (x == 1) {
        rt_free(&s);
        return FM_OK;
    }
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

fm_status fm_retri_crossing_point(fm_recovery *r, int64_t t, double xyz[3], int *found,
                                  fm_error *error)
{
    *found = 0;
    rt s;
    int x = setup(&s, r, t);
    if (x == RT_OOM) {
        rt_free(&s);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory re-triangulating around face %lld",
                       (long long)r->con->tri_face[t]);
    }
    double n[3], u[3], v[3];
    for (int k = 0; k < 3; k++) {
        u[k] = s.B[k] - s.A[k];
        v[k] = s.C[k] - s.A[k];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    if (x == RT_REFUSE && s.clash[0] >= 0 && !(n[s.axis] == 0)) {
        /* the crossing of the two mesh edges in the projection, lifted onto the plane */
        int c0 = (s.axis + 1) % 3, c1 = (s.axis + 2) % 3;
        const double *p = P(&s, s.clash[0]), *q = P(&s, s.clash[1]);
        const double *a = P(&s, s.clash[2]), *b = P(&s, s.clash[3]);
        double d0 = q[c0] - p[c0], d1 = q[c1] - p[c1], e0 = b[c0] - a[c0], e1 = b[c1] - a[c1];
        double den = d0 * e1 - d1 * e0;
        double lambda = ((a[c0] - p[c0]) * e1 - (a[c1] - p[c1]) * e0) / den;
        if (den != 0 && lambda > 0 && lambda < 1) {
            double c[3];
            c[c0] = p[c0] + lambda * d0;
            c[c1] = p[c1] + lambda * d1;
            c[s.axis] = s.A[s.axis] - (n[c0] * (c[c0] - s.A[c0]) + n[c1] * (c[c1] - s.A[c1])) /
                                          n[s.axis];
            if (isfinite(c[s.axis]) &&
                fm_orient2d_axis(s.pred, s.A, s.B, c, s.axis) == s.tri_sign &&
                fm_orient2d_axis(s.pred, s.B, s.C, c, s.axis) == s.tri_sign &&
                fm_orient2d_axis(s.pred, s.C, s.A, c, s.axis) == s.tri_sign) {
                memcpy(xyz, c, sizeof c);
                *found = 1;
            }
        }
    }
    double best_d2 = -1;
    for (int64_t i = 0; x == 0 && i < s.nxedges; i++) {
        const double *p = P(&s, (int32_t)(s.xedges[i] >> 32));
        const double *q = P(&s, (int32_t)(s.xedges[i] & 0xFFFFFFFFu));
        double dp = 0, dq = 0;
        for (int k = 0; k < 3; k++) {
            dp += n[k] * (p[k] - s.A[k]);
            dq += n[k] * (q[k] - s.A[k]);
        }
        if (!(dp != dq))
            continue;
        double c[3], lambda = dp / (dp - dq);
        for (int k = 0; k < 3; k++)
            c[k] = p[k] + lambda * (q[k] - p[k]);
        if (fm_orient2d_axis(s.pred, s.A, s.B, c, s.axis) != s.tri_sign ||
            fm_orient2d_axis(s.pred, s.B, s.C, c, s.axis) != s.tri_sign ||
            fm_orient2d_axis(s.pred, s.C, s.A, c, s.axis) != s.tri_sign)
            continue;
        /* the crossing farthest from the triangle's own vertices */
        double d2 = -1;
        for (int64_t j = 0; j < (s.steiner ? s.nown : 3); j++) {
            const double *o = P(&s, s.steiner ? s.own[j].v : s.abc[j]);
            double e = (c[0] - o[0]) * (c[0] - o[0]) + (c[1] - o[1]) * (c[1] - o[1]) +
                       (c[2] - o[2]) * (c[2] - o[2]);
            if (d2 < 0 || e < d2)
                d2 = e;
        }
        if (d2 > best_d2) {
            best_d2 = d2;
            memcpy(xyz, c, sizeof c);
            *found = 1;
        }
    }
    rt_free(&s);
    return FM_OK;
}

void fm_recovery_free_local(fm_recovery *r)
{
    free(r->refine_mark);
    free(r->steiner_tries);
    r->steiner_tries = NULL;
    free(r->retri_sig);
    r->retri_sig = NULL;
    free(r->deferred);
    fm_rt_index_free(r->retri_index);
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
