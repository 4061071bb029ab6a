/*
 * insert.c -- point insertion for a bad tet.
 *
 * Smoothing and flips only rearrange the vertices there are; a sliver squeezed between
 * surface vertices, or a tet whose four vertices all lie on the boundary, needs a new
 * vertex. For bad tet t we try a few candidate points p: the circumcentre of t, its
 * centroid, and for each face of t the apex of the regular tet on that face on t's side
 * (which is where a vertex should be for a good tet on a wall face). For each candidate:
 *   1. locate p by a visibility walk from t that never crosses a wall (a candidate
 *      beyond a wall is dropped: p must stay in t's region);
 *   2. start from the Delaunay cavity of p (the tets, connected through non-wall faces,
 *      whose circumsphere contains p), plus t itself;
 *   3. make it star-shaped from p: while a boundary face is not strictly visible from p,
 *      take in the tet behind it (a wall there ends the candidate);
 *   4. search for a better cavity: take in the tet behind the boundary face that makes
 *      the worst new tet with p (and repair visibility), a few times, keeping the cavity
 *      whose worst new tet is best -- a greedy walk in the visibility graph from p.
 * A cavity may swallow vertices (all their tets inside it): allowed only for free lattice
 * and volume vertices, which then disappear. The best cavity over the candidates is
 * replaced by p joined to its boundary through fm_im_replace, which checks exactly that
 * the new tets tile the cavity and are positive, and refuses unless the worst quality
 * rises and no bad tet is added. The new vertex is then smoothed.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "improve/improve_mesh.h"

/* Cavity size limits: FM_IM_MAX_OLD tets, and at most FM_IM_MAX_NEW boundary faces. */
#define CAVITY_MAX FM_IM_MAX_OLD
/* Greedy growth steps beyond the star-shaped starting cavity. */
#define GROW_STEPS 10
/* Steps of the visibility walk that locates a candidate. */
#define WALK_STEPS 64

typedef struct {
    int64_t t;
    int f;
    int visible;   /* p lies strictly inside, behind this outward face */
    double q;      /* quality of the new tet (face, p) */
} face_ref;

/* A cavity with its boundary kept up to date as tets are added. Membership is the tet
 * stamp `mark`, valid only while this cavity is the one being grown: a copy keeps its
 * tets and boundary, which is all that the replacement needs. */
typedef struct {
    int64_t t[CAVITY_MAX];
    int n;
    face_ref b[FM_IM_MAX_NEW];
    int nb;
    uint32_t mark;
} cavity;

static void cavity_init(fm_im_mesh *m, cavity *c)
{
    c->n = 0;
    c->nb = 0;
    c->mark = fm_im_next_stamp(m);
}

static int in_cavity(const fm_im_mesh *m, const cavity *c, int64_t t)
{
    return m->stamp[t] == c->mark;
}

/* Adds tet t: its faces against the cavity leave the boundary, the others join it with
 * their visibility from p and new-tet quality. 0 when a size limit is reached. */
static int cavity_add(fm_im_mesh *m, cavity *c, int64_t t, const double *p)
{
    if (in_cavity(m, c, t))
        return 1;
    if (c->n == CAVITY_MAX)
        return 0;
    c->t[c->n++] = t;
    m->stamp[t] = c->mark;
    for (int f = 0; f < 4; f++) {
        const int64_t r = fm_im_nb(m, 4 * t + f);
        if (r >= 0 && in_cavity(m, c, r >> 2)) {
            for (int i = 0; i < c->nb; i++)
                if (c->b[i].t == (r >> 2) && c->b[i].f == (int)(r & 3)) {
                    c->b[i] = c->b[--c->nb];
                    break;
                }
            continue;
        }
        if (c->nb == FM_IM_MAX_NEW)
            return 0;
        int64_t v[3];
        fm_im_face_out(m, t, f, v);
        const double *q[4] = {fm_im_x(m, v[0]), fm_im_x(m, v[2]), fm_im_x(m, v[1]), p};
        face_ref *b = &c->b[c->nb++];
        b->t = t;
        b->f = f;
        b->visible = fm_orient3d(&m->pred, q[0], q[1], q[2], q[3]) > 0;
        b->q = fm_tet_min_sine(q);
    }
    return 1;
}

/* The tet containing p, walking from t without crossing a wall; -1 when the walk meets a
 * wall or does not end. */
static int64_t locate(fm_im_mesh *m, int64_t t, const double *p)
{
    for (int step = 0; step < WALK_STEPS; step++) {
        int moved = 0;
        for (int k = 0; k < 4 && !moved; k++) {
            const int f = (k + step) & 3; /* rotate the start so the walk cannot cycle */
            int64_t v[3];
            fm_im_face_out(m, t, f, v);
            if (fm_orient3d(&m->pred, fm_im_x(m, v[0]), fm_im_x(m, v[1]), fm_im_x(m, v[2]),
                            p) > 0) {
                if (fm_im_is_wall(m, t, f))
                    return -1;
                t = fm_im_nb(m, 4 * t + f) >> 2;
                moved = 1;
            }
        }
        if (!moved)
            return t;
    }
    return -1;
}

/* Takes in the tet behind every boundary face that p does not see. 0 when a wall or a
 * size limit is in the way. */
static int make_visible(fm_im_mesh *m, cavity *c, const double *p)
{
    for (;;) {
        int i = 0;
        while (i < c->nb && c->b[i].visible)
            i++;
        if (i == c->nb)
            return 1;
        const face_ref b = c->b[i];
        if (fm_im_is_wall(m, b.t, b.f) || !cavity_add(m, c, fm_im_nb(m, 4 * b.t + b.f) >> 2, p))
            return 0;
    }
}

/* Whether every vertex of the cavity's tets that is not on its boundary may disappear. */
static int swallow_ok(fm_im_mesh *m, const cavity *c)
{
    if (++m->vmark_now == 0) {
        memset(m->vmark, 0, (size_t)m->nv * sizeof *m->vmark);
        m->vmark_now = 1;
    }
    const uint32_t mark = m->vmark_now;
    for (int i = 0; i < c->nb; i++)
        for (int x = 0; x < 4; x++)
            if (x != c->b[i].f)
                m->vmark[fm_im_tv(m, c->b[i].t)[x]] = mark;
    for (int i = 0; i < c->n; i++)
        for (int j = 0; j < 4; j++) {
            const int64_t v = fm_im_tv(m, c->t[i])[j];
            if (m->vmark[v] != mark &&
                (m->mode[v] != FM_IM_FREE ||
                 (m->kind[v] != FM_POINT_LATTICE && m->kind[v] != FM_POINT_VOLUME)))
                return 0;
        }
    return 1;
}

/* The worst new tet's quality for the cavity (-HUGE_VAL when not star-shaped) and the
 * index of its boundary face. */
static double worst_new(const cavity *c, int *worst)
{
    double q = HUGE_VAL;
    *worst = -1;
    for (int i = 0; i < c->nb; i++) {
        if (!c->b[i].visible)
            return -HUGE_VAL;
        if (c->b[i].q < q) {
            q = c->b[i].q;
            *worst = i;
        }
    }
    return *worst < 0 ? -HUGE_VAL : q;
}

/* Greedy growth from cavity c (star-shaped from p): the best cavity met on the way into
 * *best (if better than q_best); returns the best quality so far. */
static double grow(fm_im_mesh *m, cavity *c, const double *p, cavity *best, double q_best)
{
    for (int step = 0; step <= GROW_STEPS; step++) {
        int w;
        const double q = worst_new(c, &w);
        if (q > q_best && swallow_ok(m, c)) {
            q_best = q;
            *best = *c;
        }
        if (w < 0)
            break;
        const face_ref b = c->b[w];
        if (fm_im_is_wall(m, b.t, b.f) || !cavity_add(m, c, fm_im_nb(m, 4 * b.t + b.f) >> 2, p) ||
            !make_visible(m, c, p))
            break;
    }
    return q_best;
}

/* The best cavity for p found from bad tet t, growing from the smallest cavity (the tet
 * containing p, and t) and from the Delaunay cavity of p; its worst new quality, or
 * -HUGE_VAL (then *best is untouched). */
static double best_cavity(fm_im_mesh *m, int64_t t, const double *p, cavity *best)
{
    const int64_t start = locate(m, t, p);
    if (start < 0)
        return -HUGE_VAL;
    cavity c;
    double q = -HUGE_VAL;
    cavity_init(m, &c);
    if (cavity_add(m, &c, start, p) && cavity_add(m, &c, t, p) && make_visible(m, &c, p))
        q = grow(m, &c, p, best, q);
    cavity_init(m, &c);
    if (!cavity_add(m, &c, start, p) || !cavity_add(m, &c, t, p))
        return q;
    for (int i = 0; i < c.n; i++) /* the Delaunay cavity, within the region's walls */
        for (int f = 0; f < 4; f++) {
            const int64_t r = fm_im_nb(m, 4 * c.t[i] + f);
            if (r < 0 || fm_im_is_wall(m, c.t[i], f) || in_cavity(m, &c, r >> 2))
                continue;
            const int32_t *w = fm_im_tv(m, (r >> 2));
            if (fm_insphere(&m->pred, fm_im_x(m, w[0]), fm_im_x(m, w[1]), fm_im_x(m, w[2]),
                            fm_im_x(m, w[3]), p) > 0 &&
                !cavity_add(m, &c, r >> 2, p))
                return q;
        }
    if (make_visible(m, &c, p))
        q = grow(m, &c, p, best, q);
    return q;
}

static double cavity_worst(const fm_im_mesh *m, const cavity *c)
{
    double q = HUGE_VAL;
    for (int i = 0; i < c->n; i++)
        q = fmin(q, fm_im_quality(m, c->t[i]));
    return q;
}

/* The candidate points for tet t: circumcentre, centroid, and the apex of the regular
 * tet on each face on t's side. Returns their number. */
static int candidates(const fm_im_mesh *m, int64_t t, double (*c)[3])
{
    const double *p[4];
    for (int i = 0; i < 4; i++)
        p[i] = fm_im_x(m, fm_im_tv(m, t)[i]);
    int n = 0;
    /* circumcentre: solve 2 (p_i - p_0) . x = |p_i|^2 - |p_0|^2 relative to p_0 */
    double a[3][3], r[3];
    for (int i = 0; i < 3; i++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++) {
            a[i][k] = p[i + 1][k] - p[0][k];
            d2 += a[i][k] * a[i][k];
        }
        r[i] = 0.5 * d2;
    }
    const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                       a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                       a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if (det != 0 && isfinite(det)) {
        double x[3];
        for (int k = 0; k < 3; k++) { /* Cramer's rule, column k replaced by r */
            double b[3][3];
            memcpy(b, a, sizeof b);
            for (int i = 0; i < 3; i++)
                b[i][k] = r[i];
            x[k] = (b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) -
                    b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) +
                    b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0])) / det;
        }
        if (isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2])) {
            for (int k = 0; k < 3; k++)
                c[n][k] = p[0][k] + x[k];
            n++;
        }
    }
    for (int k = 0; k < 3; k++)
        c[n][k] = 0.25 * (p[0][k] + p[1][k] + p[2][k] + p[3][k]);
    n++;
    for (int f = 0; f < 4; f++) {
        int64_t v[3];
        fm_im_face_out(m, t, f, v);
        const double *A = fm_im_x(m, v[0]), *B = fm_im_x(m, v[1]), *C = fm_im_x(m, v[2]);
        const double u[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]};
        const double w[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
        const double nn[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                              u[0] * w[1] - u[1] * w[0]};
        const double len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
        const double e = (sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) +
                          sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) +
                          sqrt((C[0] - B[0]) * (C[0] - B[0]) + (C[1] - B[1]) * (C[1] - B[1]) +
                               (C[2] - B[2]) * (C[2] - B[2]))) / 3;
        if (!(len > 0) || !isfinite(len))
            continue;
        /* the outward normal points away from t: the apex goes the other way */
        const double h = -sqrt(2.0 / 3.0) * e / len;
        for (int k = 0; k < 3; k++)
            c[n][k] = (A[k] + B[k] + C[k]) / 3 + h * nn[k];
        n++;
    }
    return n;
}

int fm_im_insert(fm_im_mesh *m, int64_t t)
{
    double cand[6][3];
    const int nc = candidates(m, t, cand);
    cavity best, c;
    double q_best = -HUGE_VAL;
    int which = -1;
    for (int i = 0; i < nc; i++) {
        const double q = best_cavity(m, t, cand[i], &c);
        if (q == -HUGE_VAL || !(q > cavity_worst(m, &c)))
            continue;
        if (which < 0 || q > q_best) {
            q_best = q;
            best = c;
            which = i;
        }
    }
    if (which < 0)
        return 0;
    /* remember the cavity's vertices: those not on the boundary disappear */
    int64_t inner[4 * CAVITY_MAX];
    int ni = 0;
    for (int i = 0; i < best.n; i++)
        for (int j = 0; j < 4; j++)
            inner[ni++] = fm_im_tv(m, best.t[i])[j];
    const int64_t pv = fm_im_add_vertex(m, cand[which], FM_POINT_VOLUME);
    if (pv < 0)
        return -1;
    int64_t nv[FM_IM_MAX_NEW][4];
    for (int i = 0; i < best.nb; i++) {
        int64_t v[3];
        fm_im_face_out(m, best.b[i].t, best.b[i].f, v);
        nv[i][0] = v[0];
        nv[i][1] = v[1];
        nv[i][2] = v[2];
        nv[i][3] = pv;
    }
    const int r = fm_im_replace(m, best.t, best.n, (const int64_t(*)[4])nv, best.nb,
                                cavity_worst(m, &best), 1, NULL);
    if (r <= 0) {
        fm_im_pop_vertex(m);
        return r;
    }
    for (int i = 0; i < ni; i++) {
        const int64_t v = inner[i];
        if (m->vtet[v] < 0 && !m->removed[v]) {
            m->removed[v] = 1;
            m->mode[v] = FM_IM_FIXED;
            m->stats->removed++;
        }
    }
    if (fm_im_smooth_vertex(m, pv) < 0)
        return -1;
    return 1;
}
