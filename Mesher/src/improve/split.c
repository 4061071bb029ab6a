/*
 * split.c -- Steiner points on the constraints, for a bad tet at a wall that smoothing,
 * flips and interior insertion leave bad.
 *
 * The point p goes on a simplex s of the bad tet that lies in the constraints: an edge on
 * an input edge (p an FM_POINT_EDGE point of that edge), an edge between two constrained
 * triangles of one input triangle, or a constrained face (p an FM_POINT_FACE point of its
 * input triangle). Its coordinates are projected onto the recorded plane or line, as
 * smoothing does, so that p is its constraint's exact geometry rounded once.
 *
 * The cavity is the union of the tets around s (the star, on every side of every wall
 * through s, region -1 tets included) and, per live side, the tets of p's Delaunay cavity
 * reached through non-wall faces, made star-shaped from p and grown greedily behind the
 * worst new tet, as insert.c does within one region. Every tet of the cavity gets a side:
 * the sector of the star it grew from (walls through s separate the sectors). The new tets
 * join p to the cavity's boundary faces, each keeping the region of the tet it replaces.
 * The change is refused unless
 *   - the only walls inside the cavity are constrained triangles through s (with their
 *     input triangle known);
 *   - every boundary edge has exactly two boundary faces; the two lie on different sides
 *     exactly when the edge is the base of a piece of a split constrained triangle (p
 *     joined to an edge of that triangle not in s), and every such base is a boundary
 *     edge: so each split triangle's pieces are faces of the new mesh, between the same
 *     sides, and no other face between two sides appears;
 *   - every vertex inside the cavity is a free lattice or volume point (it disappears);
 *   - every new live tet is positively oriented (exact orient3d): with the pairing above
 *     the live new tets form, with the pieces, a closed surface, so they tile the live
 *     part of the cavity (the degree argument of fm_im_replace);
 *   - the worst quality of the new live tets is above that of the live tets replaced, and
 *     there are no more bad ones among them, nor more unforced bad ones (no sharp input
 *     feature at a vertex, fm_im_forced_cause): trading a forced bad tet for a better
 *     unforced one would make the mesh worse by the measure that counts.
 * Region -1 tets (the exterior, closing the hull) are re-triangulated combinatorially
 * only, like the boundary that smoothing moves: no operation reads their orientation.
 * A mesh built from arrays has no tet beyond its outer boundary: there a simplex with a
 * missing side is not split.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "improve/improve_mesh.h"
#include "improve/split.h"

/* Size limits of a split cavity: tets, boundary faces. */
#define SPLIT_MAX_OLD 96
#define SPLIT_MAX_FACES 192
/* Greedy growth steps beyond the star-shaped cavity, per candidate. */
#define GROW_STEPS 8
/* Tets of p's Delaunay cavity taken in per candidate, beyond the star. */
#define DELAUNAY_MAX 48

typedef struct {
    int64_t t[SPLIT_MAX_OLD];
    int side[SPLIT_MAX_OLD];
    int n;
    uint32_t mark;
} ucav;


typedef struct {
    int64_t t;
    int f;
    int side;
    int live;
    double q;
} bface;

static int in_ucav(const fm_im_mesh *m, const ucav *c, int64_t t)
{
    return m->stamp[t] == c->mark;
}

static int ucav_add(fm_im_mesh *m, ucav *c, int64_t t, int side)
{
    if (in_ucav(m, c, t))
        return 1;
    if (c->n == SPLIT_MAX_OLD)
        return 0;
    m->stamp[t] = c->mark;
    c->t[c->n] = t;
    c->side[c->n++] = side;
    return 1;
}


/* Whether face (a, b, c) (any order) contains every vertex of the simplex. */
static int face_through(const simplex *s, const int64_t *f)
{
    for (int i = 0; i < s->nv; i++)
        if (!fm_im_has_vertex(f, 3, s->s[i]))
            return 0;
    return 1;
}

/* Whether edge (x, y) is the base of a piece of a split triangle: an edge of one of the
 * walls through s that is not an edge of s. */
static int piece_base(const simplex *s, int64_t x, int64_t y)
{
    if (fm_im_has_vertex(s->s, s->nv, x) && fm_im_has_vertex(s->s, s->nv, y) && s->nv == 2)
        return 0;
    for (int w = 0; w < s->nwalls; w++)
        if (fm_im_has_vertex(s->walls[w], 3, x) && fm_im_has_vertex(s->walls[w], 3, y))
            return s->nv == 3 || !(fm_im_has_vertex(s->s, 2, x) && fm_im_has_vertex(s->s, 2, y));
    return 0;
}

static int64_t edge_key_lo(int64_t x, int64_t y) { return x < y ? x : y; }
static int64_t edge_key_hi(int64_t x, int64_t y) { return x < y ? y : x; }

typedef struct {
    int64_t lo, hi;
    int face;      /* index into the boundary faces */
    int opp;       /* local index (0..2) in the face of the vertex not on the edge */
} bedge;

static int cmp_bedge(const void *a, const void *b)
{
    const bedge *x = a, *y = b;
    if (x->lo != y->lo)
        return x->lo < y->lo ? -1 : 1;
    if (x->hi != y->hi)
        return x->hi < y->hi ? -1 : 1;
    return x->face < y->face ? -1 : x->face > y->face;
}

/* The cavity's boundary faces and their edge pairing; checks the conditions of the file
 * comment except quality. Returns the number of boundary faces, or -1 when the cavity is
 * not acceptable; *hidden receives a live boundary face p does not see strictly (-1 if
 * none), which growth may take in. */
static int evaluate(fm_im_mesh *m, const ucav *c, const simplex *s, const double *p,
                    bface *bf, bedge *be, int *hidden)
{
    int nb = 0;
    *hidden = -1;
    for (int i = 0; i < c->n; i++) {
        const int64_t t = c->t[i];
        for (int f = 0; f < 4; f++) {
            const int64_t r = fm_im_nb(m, 4 * t + f);
            int64_t fv[3];
            if (r >= 0 && in_ucav(m, c, r >> 2)) {
                if ((r >> 2) < t)
                    continue; /* looked at from the other side */
                fm_im_face_out(m, t, f, fv);
                const int64_t input = fm_im_constrained_input(m, fv[0], fv[1], fv[2]);
                const int wall = m->reg[r >> 2] != m->reg[t] || input != -1;
                if (wall && !(face_through(s, fv) && input >= 0)) {
                    *hidden = -1;
                    return -1;
                }
                continue;
            }
            if (r < 0 || nb == SPLIT_MAX_FACES) {
                *hidden = -1;
                return -1;
            }
            fm_im_face_out(m, t, f, fv);
            bface *b = &bf[nb];
            b->t = t;
            b->f = f;
            b->side = c->side[i];
            b->live = m->reg[t] >= 0;
            b->q = HUGE_VAL;
            if (b->live && fm_orient3d(&m->pred, fm_im_x(m, fv[0]), fm_im_x(m, fv[2]),
                                       fm_im_x(m, fv[1]), p) <= 0) {
                *hidden = nb; /* the first one: growth takes the tet behind it */
                return -1;
            }
            for (int k = 0; k < 3; k++) {
                bedge *e = &be[3 * nb + k];
                const int64_t x = fv[(k + 1) % 3], y = fv[(k + 2) % 3];
                e->lo = edge_key_lo(x, y);
                e->hi = edge_key_hi(x, y);
                e->face = nb;
                e->opp = k;
            }
            nb++;
        }
    }
    qsort(be, (size_t)(3 * nb), sizeof *be, cmp_bedge);
    int bases = 0;
    for (int i = 0; i < 3 * nb; i += 2) {
        if (i + 1 >= 3 * nb || be[i].lo != be[i + 1].lo || be[i].hi != be[i + 1].hi ||
            (i + 2 < 3 * nb && be[i + 2].lo == be[i].lo && be[i + 2].hi == be[i].hi))
            return -1;
        const int base = piece_base(s, be[i].lo, be[i].hi);
        if (base != (bf[be[i].face].side != bf[be[i + 1].face].side))
            return -1;
        bases += base;
    }
    /* every piece's base is on the boundary: a face split has 3 pieces, an edge split 2
     * per wall */
    if (bases != (s->nv == 3 ? 3 : 2 * s->nwalls))
        return -1;
    /* the vertices inside the cavity must be free lattice or volume points */
    if (++m->vmark_now == 0) {
        memset(m->vmark, 0, (size_t)m->nv * sizeof *m->vmark);
        m->vmark_now = 1;
    }
    const uint32_t mark = m->vmark_now;
    for (int i = 0; i < nb; i++)
        for (int x = 0; x < 4; x++) {
            const int64_t w = fm_im_tv(m, bf[i].t)[x];
            if (x != bf[i].f && w >= 0)
                m->vmark[w] = mark;
        }
    for (int i = 0; i < c->n; i++)
        for (int j = 0; j < 4; j++) {
            const int64_t v = fm_im_tv(m, c->t[i])[j];
            if (v < 0 || m->vmark[v] == mark)
                continue;
            if (m->mode[v] != FM_IM_FREE ||
                (m->kind[v] != FM_POINT_LATTICE && m->kind[v] != FM_POINT_VOLUME))
                return -1;
        }
    for (int i = 0; i < nb; i++) {
        if (!bf[i].live)
            continue;
        int64_t fv[3];
        fm_im_face_out(m, bf[i].t, bf[i].f, fv);
        const double *q[4] = {fm_im_x(m, fv[0]), fm_im_x(m, fv[2]), fm_im_x(m, fv[1]), p};
        bf[i].q = fm_tet_min_sine(q);
    }
    return nb;
}

/* The worst quality of the new live tets (HUGE_VAL when there are none) and the index of
 * the face that makes it. */
static double worst_face(const bface *bf, int nb, int *worst)
{
    double q = HUGE_VAL;
    *worst = -1;
    for (int i = 0; i < nb; i++)
        if (bf[i].live && bf[i].q < q) {
            q = bf[i].q;
            *worst = i;
        }
    return q;
}

/* Takes in the live tet behind live boundary face b (not a wall); 0 when it cannot. */
static int take_behind(fm_im_mesh *m, ucav *c, const bface *b)
{
    if (!b->live || fm_im_is_wall(m, b->t, b->f))
        return 0;
    return ucav_add(m, c, fm_im_nb(m, 4 * b->t + b->f) >> 2, b->side);
}

/* Whether every piece of every wall through s, with p, is a triangle of the wall's
 * orientation in the projection along the wall's dominant axis (exact): the pieces then
 * tile the wall without folding, whatever lies on the wall's region -1 side. */
static int pieces_unfolded(fm_im_mesh *m, const simplex *s, const double *p)
{
    for (int w = 0; w < s->nwalls; w++) {
        const int64_t *v = s->walls[w];
        const double *x[3] = {fm_im_x(m, v[0]), fm_im_x(m, v[1]), fm_im_x(m, v[2])};
        const int axis = fm_dominant_axis(&m->pred, x[0], x[1], x[2]);
        const int ref = fm_orient2d_axis(&m->pred, x[0], x[1], x[2], axis);
        if (ref == 0)
            return 0;
        for (int k = 0; k < 3; k++) {
            /* the piece replacing corner k by p, unless corner k is kept by an edge split
             * (the pieces of an edge split replace one end of the edge each) */
            if (s->nv == 2 && !fm_im_has_vertex(s->s, 2, v[k]))
                continue;
            const double *y[3] = {x[0], x[1], x[2]};
            y[k] = p;
            if (fm_orient2d_axis(&m->pred, y[0], y[1], y[2], axis) != ref)
                return 0;
        }
    }
    return 1;
}

/* The star of the simplex with p's Delaunay cavity on the live sides. */
static void start_cavity(fm_im_mesh *m, ucav *c, const simplex *s, const double *p, int delaunay)
{
    c->n = 0;
    c->mark = fm_im_next_stamp(m);
    for (int i = 0; i < s->nstar; i++)
        ucav_add(m, c, s->star[i], s->side[i]);
    int taken = 0;
    for (int i = 0; i < c->n && delaunay; i++) {
        const int64_t t = c->t[i];
        if (m->reg[t] < 0)
            continue;
        for (int f = 0; f < 4; f++) {
            const int64_t r = fm_im_nb(m, 4 * t + f);
            if (r < 0 || fm_im_is_wall(m, t, f) || in_ucav(m, c, r >> 2) || taken == DELAUNAY_MAX)
                continue;
            const int32_t *w = fm_im_tv(m, r >> 2);
            if (fm_insphere(&m->pred, fm_im_x(m, w[0]), fm_im_x(m, w[1]), fm_im_x(m, w[2]),
                            fm_im_x(m, w[3]), p) > 0 &&
                ucav_add(m, c, r >> 2, c->side[i]))
                taken++;
        }
    }
}

/* The worst quality of the cavity's live tets, their bad count and, of those, the
 * unforced ones (no sharp input feature at a vertex: fm_im_forced_cause). */
static double old_worst(const fm_im_mesh *m, const ucav *c, int *bad, int *unforced)
{
    double q = HUGE_VAL;
    *bad = *unforced = 0;
    for (int i = 0; i < c->n; i++)
        if (m->reg[c->t[i]] >= 0) {
            q = fmin(q, fm_im_quality(m, c->t[i]));
            if (fm_im_is_bad(m, c->t[i], NULL, NULL)) {
                int64_t ids[2];
                ++*bad;
                *unforced += fm_im_forced_cause(m, c->t[i], ids) == FM_FORCED_NONE;
            }
        }
    return q;
}

/* The bad new live tets (p joined to the boundary faces; p, a new point, lies on no input
 * feature) and, of those, the unforced ones. */
static int new_bad(const fm_im_mesh *m, const bface *bf, int nb, const double *p, int *unforced)
{
    int bad = 0;
    *unforced = 0;
    for (int i = 0; i < nb; i++) {
        if (!bf[i].live || bf[i].q > m->sine_safe)
            continue;
        int64_t fv[3];
        fm_im_face_out(m, bf[i].t, bf[i].f, fv);
        const double *q[4] = {fm_im_x(m, fv[0]), fm_im_x(m, fv[2]), fm_im_x(m, fv[1]), p};
        if (fm_tet_is_bad_cos(q, m->cos_min, m->cos_max)) {
            const int64_t v[4] = {fv[0], fv[1], fv[2], -1};
            int64_t ids[2];
            bad++;
            *unforced += fm_im_forced_cause_of(m, v, ids) == FM_FORCED_NONE;
        }
    }
    return bad;
}

/* The best acceptable cavity for p (into *best), its worst new quality, or -HUGE_VAL. */
static double best_cavity(fm_im_mesh *m, const simplex *s, const double *p, ucav *best,
                          bface *bf, bedge *be)
{
    double q_best = -HUGE_VAL;
    if (!pieces_unfolded(m, s, p))
        return q_best;
    for (int delaunay = 0; delaunay < 2; delaunay++) {
        ucav c;
        start_cavity(m, &c, s, p, delaunay);
        for (int step = 0; step <= GROW_STEPS + SPLIT_MAX_OLD; step++) {
            int hidden;
            const int nb = evaluate(m, &c, s, p, bf, be, &hidden);
            if (nb < 0) {
                if (hidden < 0 || !take_behind(m, &c, &bf[hidden]))
                    break;
                continue; /* made visible; not a growth step */
            }
            int w, bad_old, unforced_old, unforced_new;
            const double q = worst_face(bf, nb, &w);
            const double q_old = old_worst(m, &c, &bad_old, &unforced_old);
            /* a forced bad tet traded for a better unforced one is no gain */
            if (q > q_old && q > q_best && new_bad(m, bf, nb, p, &unforced_new) <= bad_old &&
                unforced_new <= unforced_old) {
                q_best = q;
                *best = c;
            }
            if (w < 0 || step >= GROW_STEPS || !take_behind(m, &c, &bf[w]))
                break;
        }
    }
    return q_best;
}

/* ---------------------------------------------------------------- commit */

/* Replaces the cavity by p (vertex pv) joined to its boundary faces bf[0..nb) with the
 * pairing be, and the walls through s by their pieces. -1 when out of memory (the mesh is
 * then unchanged). */
static int commit(fm_im_mesh *m, const ucav *c, const simplex *s, int64_t pv, const bface *bf,
                  int nb, const bedge *be)
{
    /* the constrained set and the record of made triangles first: growth can fail */
    const int pieces = s->nv == 3 ? 3 : 2 * s->nwalls;
    if (!fm_grow((void **)&m->made, &m->made_cap, 4 * (m->nmade + pieces), sizeof *m->made))
        return -1;
    int64_t id[SPLIT_MAX_FACES];
    for (int i = 0; i < nb; i++) {
        id[i] = fm_im_new_slot(m);
        if (id[i] < 0) {
            for (int j = 0; j < i; j++)
                fm_tetmesh_free_tet(m->k, (uint32_t)id[j]);
            return -1;
        }
        fm_im_tv(m, id[i])[0] = FM_VDEAD; /* not live until linked below */
    }
    int added = 0;
    int64_t piece[2 * SPLIT_MAX_RING + 3][3];
    int64_t piece_in[2 * SPLIT_MAX_RING + 3], piece_origin[2 * SPLIT_MAX_RING + 3];
    for (int w = 0; w < s->nwalls; w++)
        for (int k = 0; k < 3; k++) {
            const int64_t x = s->walls[w][(k + 1) % 3], y = s->walls[w][(k + 2) % 3];
            if (s->nv == 2 && fm_im_has_vertex(s->s, 2, x) && fm_im_has_vertex(s->s, 2, y))
                continue;
            piece[added][0] = x;
            piece[added][1] = y;
            piece[added][2] = pv;
            piece_in[added] = s->wall_input[w];
            piece_origin[added++] = s->wall_origin[w];
        }
    for (int i = 0; i < added; i++)
        if (!fm_im_constrained_add(m, piece[i][0], piece[i][1], piece[i][2], piece_in[i],
                                   piece_origin[i])) {
            for (int j = 0; j < i; j++)
                fm_im_constrained_remove(m, piece[j][0], piece[j][1], piece[j][2]);
            for (int j = 0; j < nb; j++)
                fm_tetmesh_free_tet(m->k, (uint32_t)id[j]);
            return -1;
        }
    for (int w = 0; w < s->nwalls; w++)
        fm_im_constrained_remove(m, s->walls[w][0], s->walls[w][1], s->walls[w][2]);
    for (int i = 0; i < added; i++) {
        int64_t *r = &m->made[4 * m->nmade++];
        r[0] = piece[i][0];
        r[1] = piece[i][1];
        r[2] = piece[i][2];
        r[3] = piece_origin[i];
    }
    /* the cavity's vertices: those on no boundary face disappear */
    int64_t inner[4 * SPLIT_MAX_OLD];
    int ni = 0;
    int live_old = 0;
    for (int i = 0; i < c->n; i++) {
        live_old += m->reg[c->t[i]] >= 0;
        for (int j = 0; j < 4; j++)
            inner[ni++] = fm_im_tv(m, c->t[i])[j];
    }
    int64_t fvs[SPLIT_MAX_FACES][3], across[SPLIT_MAX_FACES];
    int32_t region[SPLIT_MAX_FACES];
    for (int i = 0; i < nb; i++) {
        fm_im_face_out(m, bf[i].t, bf[i].f, fvs[i]);
        across[i] = fm_im_nb(m, 4 * bf[i].t + bf[i].f);
        region[i] = m->reg[bf[i].t];
    }
    for (int i = 0; i < c->n; i++) {
        const int64_t t = c->t[i];
        for (int j = 0; j < 4; j++) {
            const int64_t v = fm_im_tv(m, t)[j];
            if (v >= 0 && m->vtet[v] == t)
                m->vtet[v] = -1;
        }
        fm_tetmesh_free_tet(m->k, (uint32_t)t);
    }
    int live_new = 0;
    for (int i = 0; i < nb; i++) {
        const int64_t t = id[i];
        int32_t *v = fm_im_tv(m, t);
        /* (x, z, y, p) is positive when p lies behind the outward face (x, y, z) */
        v[0] = (int32_t)fvs[i][0];
        v[1] = (int32_t)fvs[i][2];
        v[2] = (int32_t)fvs[i][1];
        v[3] = (int32_t)pv;
        m->reg[t] = region[i];
        m->tried[t] = 0;
        fm_im_set_nb(m, 4 * t + 3, across[i]);
        fm_im_set_nb(m, across[i], 4 * t + 3);
        if (region[i] >= 0) {
            live_new++;
            for (int j = 0; j < 4; j++)
                m->vtet[v[j]] = t;
        }
    }
    /* face opp of boundary face i (its vertex opp left out) is (p, the other two): it
     * meets the new tet of the other face on that edge. Local index in the new tet of
     * the face's vertex k: 0 -> 0, 1 -> 2, 2 -> 1. */
    static const int local[3] = {0, 2, 1};
    for (int i = 0; i < 3 * nb; i += 2) {
        const int64_t x = 4 * id[be[i].face] + local[be[i].opp];
        const int64_t y = 4 * id[be[i + 1].face] + local[be[i + 1].opp];
        fm_im_set_nb(m, x, y);
        fm_im_set_nb(m, y, x);
    }
    m->clock++;
    for (int i = 0; i < nb; i++)
        if (region[i] >= 0)
            fm_im_touch_tet(m, id[i]);
    for (int i = 0; i < nb; i++) /* a vertex no live new tet uses keeps a hint outside */
        for (int k = 0; k < 3; k++) {
            const int64_t v = fvs[i][k];
            if (v >= 0 && m->vtet[v] < 0 && m->reg[across[i] >> 2] >= 0)
                m->vtet[v] = across[i] >> 2;
        }
    for (int i = 0; i < ni; i++) {
        const int64_t v = inner[i];
        if (v >= 0 && m->vtet[v] < 0 && !m->removed[v] && m->mode[v] == FM_IM_FREE) {
            m->removed[v] = 1;
            m->mode[v] = FM_IM_FIXED;
            m->stats->removed++;
        }
    }
    m->live += live_new - live_old;
    return 1;
}

/* ---------------------------------------------------------------- the operator */

/* Tries the candidates of simplex s for bad tet t; 1 applied, 0 not, -1 out of memory. */
static int try_simplex(fm_im_mesh *m, int64_t t, const simplex *s)
{
    double cand[6][3];
    const int nc = fm_im_split_candidates(m, t, s, cand);
    const double origin[3] = {0, 0, 0};
    const int64_t pv = fm_im_add_vertex(m, origin, (uint8_t)s->kind);
    if (pv < 0)
        return -1;
    m->owner[pv] = s->owner;
    fm_im_constraint_mode(m, pv);
    if (m->mode[pv] == FM_IM_FIXED) {
        fm_im_pop_vertex(m);
        return 0;
    }
    bface bf[SPLIT_MAX_FACES];
    bedge be[3 * SPLIT_MAX_FACES];
    ucav best, c;
    double q_best = -HUGE_VAL, at[3];
    for (int i = 0; i < nc; i++) {
        double x[3] = {cand[i][0], cand[i][1], cand[i][2]};
        fm_im_project(m, pv, x);
        if (!isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2]))
            continue;
        const double q = best_cavity(m, s, x, &c, bf, be);
        if (q > q_best) {
            q_best = q;
            best = c;
            memcpy(at, x, sizeof at);
        }
    }
    if (q_best == -HUGE_VAL) {
        fm_im_pop_vertex(m);
        return 0;
    }
    memcpy(&m->k->xyz[3 * pv], at, sizeof at);
    /* the stamps of the best cavity are stale: mark it again for evaluate */
    best.mark = fm_im_next_stamp(m);
    for (int i = 0; i < best.n; i++)
        m->stamp[best.t[i]] = best.mark;
    int hidden;
    const int nb = evaluate(m, &best, s, at, bf, be, &hidden);
    if (nb < 0) { /* cannot happen: the same cavity was acceptable */
        fm_im_pop_vertex(m);
        return 0;
    }
    const int r = commit(m, &best, s, pv, bf, nb, be);
    if (r < 0) {
        fm_im_pop_vertex(m);
        return -1;
    }
    /* p moves only when its live tets are connected through faces (as assign_modes
     * requires of every vertex): live sectors apart around a split edge would otherwise
     * hide tets from its smoothing */
    int live_new = 0;
    for (int i = 0; i < nb; i++)
        live_new += bf[i].live;
    const int64_t star = fm_im_vertex_star(m, pv);
    if (star < 0)
        return -1;
    if (star != live_new)
        m->mode[pv] = FM_IM_FIXED;
    if (fm_im_smooth_vertex(m, pv) < 0)
        return -1;
    return 1;
}

int fm_im_split_boundary(fm_im_mesh *m, int64_t t, int *kind)
{
    static const int edges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    simplex s;
    int r;
    /* the longest constrained simplex first: splitting it helps the most */
    int order[6];
    double len[6];
    for (int e = 0; e < 6; e++) {
        const double *a = fm_im_x(m, fm_im_tv(m, t)[edges[e][0]]);
        const double *b = fm_im_x(m, fm_im_tv(m, t)[edges[e][1]]);
        len[e] = (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                 (a[2] - b[2]) * (a[2] - b[2]);
        order[e] = e;
    }
    for (int i = 1; i < 6; i++) /* insertion sort, longest first, ties by index */
        for (int j = i; j > 0 && len[order[j]] > len[order[j - 1]]; j--) {
            const int x = order[j];
            order[j] = order[j - 1];
            order[j - 1] = x;
        }
    for (int k = 0; k < 6; k++) {
        const int e = order[k];
        if (!fm_im_edge_simplex(m, t, edges[e][0], edges[e][1], &s))
            continue;
        if ((r = try_simplex(m, t, &s)) != 0) {
            if (kind)
                *kind = s.kind;
            return r;
        }
    }
    for (int f = 0; f < 4; f++) {
        if (!fm_im_live(m, t) || !fm_im_face_simplex(m, t, f, &s))
            continue;
        if ((r = try_simplex(m, t, &s)) != 0) {
            if (kind)
                *kind = s.kind;
            return r;
        }
    }
    return 0;
}
