/*
 * split_simplex.c -- for the boundary splits (split.c): which simplex of a bad tet lies in
 * the constraints (an edge on an input edge or inside one input triangle, a constrained
 * face), what its point would be recorded on, the tets around it with their sides and the
 * walls through it, and the candidate points.
 */
#include <math.h>
#include <string.h>

#include "improve/improve_mesh.h"
#include "improve/split.h"

/* The tets around edge (a, b) of tet t in order, with their sectors (a wall through the
 * edge starts a new one), and the walls; 0 when the ring is open, too long, or has a wall
 * that is not a constrained triangle of known input. */
static int edge_star(fm_im_mesh *m, int64_t t, int64_t a, int64_t b, simplex *s)
{
    s->nstar = 0;
    s->nwalls = 0;
    int64_t cur = t, prev = -1;
    int side = 0;
    for (;;) {
        if (s->nstar == SPLIT_MAX_RING)
            return 0;
        s->star[s->nstar] = cur;
        s->side[s->nstar++] = side;
        const int32_t *v = fm_im_tv(m, cur);
        int ia = -1, ib = -1;
        for (int i = 0; i < 4; i++) {
            if (v[i] == a)
                ia = i;
            if (v[i] == b)
                ib = i;
        }
        if (ia < 0 || ib < 0)
            return 0;
        /* leave through the face containing a and b (opposite k or l) that does not lead
         * back to the tet we came from; from t the face opposite k */
        int k = -1, l = -1;
        for (int i = 0; i < 4; i++)
            if (i != ia && i != ib) {
                if (k < 0)
                    k = i;
                else
                    l = i;
            }
        if (prev >= 0 && fm_im_nb(m, 4 * cur + k) >= 0 && (fm_im_nb(m, 4 * cur + k) >> 2) == prev)
            k = l;
        const int64_t r = fm_im_nb(m, 4 * cur + k);
        if (r < 0)
            return 0;
        int64_t fv[3];
        fm_im_face_out(m, cur, k, fv);
        const int wall = m->reg[r >> 2] != m->reg[cur] || fm_im_is_constrained(m, fv[0], fv[1], fv[2]);
        if (wall) {
            const int64_t in = fm_im_constrained_input(m, fv[0], fv[1], fv[2]);
            if (in < 0 || s->nwalls == SPLIT_MAX_RING)
                return 0;
            memcpy(s->walls[s->nwalls], fv, sizeof fv);
            s->wall_input[s->nwalls] = in;
            s->wall_origin[s->nwalls++] = fm_im_constrained_origin(m, fv[0], fv[1], fv[2]);
            side++;
        }
        prev = cur;
        cur = r >> 2;
        if (cur == t)
            break;
    }
    /* the last sector wraps around to the first unless a wall lies between them */
    if (s->nwalls == 0)
        return 0;
    const int last = s->side[s->nstar - 1];
    /* the face from the last tet back to t was the last one crossed: when it is a wall,
     * side was incremented past `last`, and sector `last + 1` is the first one (0) */
    if (side == last) /* no wall between the last tet and t: they share the first sector */
        for (int i = 0; i < s->nstar; i++)
            if (s->side[i] == last)
                s->side[i] = 0;
    return 1;
}

/* The input edge that edge (a, b) lies on, by the record: -1 when none. */
static int64_t edge_on_input_edge(const fm_im_mesh *m, int64_t a, int64_t b, const simplex *s)
{
    const fm_improve_input *in = m->rec;
    if (!in->owner || !in->triangle_input || !in->input_edge_ends)
        return -1;
    for (int w = 0; w < 2; w++) {
        const int64_t x = w ? b : a, y = w ? a : b;
        if (m->kind[x] != FM_POINT_EDGE || m->owner[x] < 0)
            continue;
        const int64_t e = m->owner[x];
        const int64_t *ends = &in->input_edge_ends[2 * e];
        if ((m->kind[y] == FM_POINT_EDGE && m->owner[y] == e) || y == ends[0] || y == ends[1])
            return e;
        return -1;
    }
    if (m->kind[a] != FM_POINT_INPUT || m->kind[b] != FM_POINT_INPUT || !in->input_triangle_edges)
        return -1;
    for (int w = 0; w < s->nwalls; w++) {
        const int64_t tri = s->wall_input[w];
        for (int k = 0; k < 3; k++) {
            const int64_t e = in->input_triangle_edges[3 * tri + k];
            const int64_t *ends = &in->input_edge_ends[2 * e];
            if ((ends[0] == a && ends[1] == b) || (ends[0] == b && ends[1] == a))
                return e;
        }
    }
    return -1;
}

/* The simplex of edge (local i, j) of t, when splitting it is possible. */
int fm_im_edge_simplex(fm_im_mesh *m, int64_t t, int i, int j, simplex *s)
{
    const int64_t a = fm_im_tv(m, t)[i], b = fm_im_tv(m, t)[j];
    if (!edge_star(m, t, a, b, s))
        return 0;
    s->nv = 2;
    s->s[0] = a;
    s->s[1] = b;
    const int64_t e = edge_on_input_edge(m, a, b, s);
    if (e >= 0) {
        /* a point on a sharp input edge would force its bad tets; those tets are forced
         * by the edge's other points already, and the forced causes cover the points of
         * the record only */
        if (m->sharp && e < m->sharp->num_edges && m->sharp->edge_angle[e] < m->bad_min)
            return 0;
        for (int w = 0; w < s->nwalls; w++)
            if (!fm_im_triangle_has_edge(m->rec, s->wall_input[w], e))
                return 0;
        s->kind = FM_POINT_EDGE;
        s->owner = e;
        return 1;
    }
    /* an edge inside one input triangle: exactly two walls, both of it */
    if (s->nwalls != 2 || s->wall_input[0] != s->wall_input[1] || !m->rec->owner)
        return 0;
    s->kind = FM_POINT_FACE;
    s->owner = s->wall_input[0];
    return 1;
}

/* The simplex of face f of t, when it is a constrained triangle of known input. */
int fm_im_face_simplex(fm_im_mesh *m, int64_t t, int f, simplex *s)
{
    int64_t fv[3];
    fm_im_face_out(m, t, f, fv);
    const int64_t in = fm_im_constrained_input(m, fv[0], fv[1], fv[2]);
    const int64_t r = fm_im_nb(m, 4 * t + f);
    if (in < 0 || r < 0 || !m->rec->owner)
        return 0;
    s->nv = 3;
    memcpy(s->s, fv, sizeof fv);
    s->kind = FM_POINT_FACE;
    s->owner = in;
    s->nwalls = 1;
    memcpy(s->walls[0], fv, sizeof fv);
    s->wall_input[0] = in;
    s->wall_origin[0] = fm_im_constrained_origin(m, fv[0], fv[1], fv[2]);
    s->nstar = 2;
    s->star[0] = t;
    s->side[0] = 0;
    s->star[1] = r >> 2;
    s->side[1] = 1;
    return 1;
}

/* ---------------------------------------------------------------- candidates */

/* The candidate points for the simplex (before projection): for an edge its midpoint and
 * the feet of t's other two vertices; for a face its circumcentre, its centroid and the
 * foot of t's fourth vertex. Returns their number. */
int fm_im_split_candidates(const fm_im_mesh *m, int64_t t, const simplex *s, double (*c)[3])
{
    const double *a = fm_im_x(m, s->s[0]), *b = fm_im_x(m, s->s[1]);
    int n = 0;
    if (s->nv == 2) {
        for (int k = 0; k < 3; k++)
            c[n][k] = 0.5 * (a[k] + b[k]);
        n++;
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        for (int i = 0; i < 4 && uu > 0; i++) {
            const int64_t w = fm_im_tv(m, t)[i];
            if (w == s->s[0] || w == s->s[1])
                continue;
            const double *x = fm_im_x(m, w);
            const double h = ((x[0] - a[0]) * u[0] + (x[1] - a[1]) * u[1] + (x[2] - a[2]) * u[2]) / uu;
            if (!(h > 0.2 && h < 0.8))
                continue;
            for (int k = 0; k < 3; k++)
                c[n][k] = a[k] + h * u[k];
            n++;
        }
        return n;
    }
    const double *d = fm_im_x(m, s->s[2]);
    for (int k = 0; k < 3; k++)
        c[n][k] = (a[k] + b[k] + d[k]) / 3;
    n++;
    /* circumcentre of the triangle: a + (|v|^2 (u x v) x u + |u|^2 v x (u x v)) / (2 |u x v|^2) */
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const double w[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]};
    const double ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    const double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    const double vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (ww > 0 && isfinite(ww)) {
        const double wu[3] = {w[1] * u[2] - w[2] * u[1], w[2] * u[0] - w[0] * u[2],
                              w[0] * u[1] - w[1] * u[0]};
        const double vw[3] = {v[1] * w[2] - v[2] * w[1], v[2] * w[0] - v[0] * w[2],
                              v[0] * w[1] - v[1] * w[0]};
        for (int k = 0; k < 3; k++)
            c[n][k] = a[k] + (vv * wu[k] + uu * vw[k]) / (2 * ww);
        n++;
        for (int i = 0; i < 4; i++) { /* the foot of t's fourth vertex */
            const int64_t x = fm_im_tv(m, t)[i];
            if (fm_im_has_vertex(s->s, 3, x))
                continue;
            const double *q = fm_im_x(m, x);
            const double h = ((q[0] - a[0]) * w[0] + (q[1] - a[1]) * w[1] + (q[2] - a[2]) * w[2]) / ww;
            for (int k = 0; k < 3; k++)
                c[n][k] = q[k] - h * w[k];
            n++;
        }
    }
    return n;
}

