/*
 * smooth.c -- smart (optimisation-based) smoothing of one vertex.
 *
 * The objective is the worst smallest-sine quality over the vertex's star, a maximum of
 * minima, so it is not smooth where several tets tie. Each step takes the active set (the
 * tets within ACTIVE_BAND of the worst), their quality gradients with respect to the
 * vertex (forward differences, projected onto the plane or line the vertex may move in),
 * and the direction of steepest ascent of their minimum: the point of smallest norm in the
 * convex hull of the gradients (Gilbert's iteration). A line search along it, halving the
 * step, accepts the first position where the worst quality rises and every tet of the star
 * is positively oriented by the exact orient3d, and the star has no more bad tets than at
 * the start (the smallest sine and the angle thresholds disagree near 165 degrees, so a
 * higher worst sine alone could turn a good tet bad). The move is kept only if the worst
 * quality ends above where it started.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "improve/improve_mesh.h"

/* Tets whose quality is within this much (in sine) of the worst form the active set. */
#define ACTIVE_BAND 1e-3
/* Ascent steps per call and halvings per line search: a vertex is smoothed again whenever
 * a tet at it changes, so short climbs reach the bad-tet counts of longer ones (8 and 10)
 * on the shared models at about half the improvement's cost. */
#define MAX_STEPS 4
#define MAX_HALVINGS 6
/* Finite-difference step, relative to the shortest edge at the vertex. */
#define GRADIENT_STEP 1e-6
/* A step must raise the worst quality by at least this much (relative) to count, and a
 * whole call by CALL_GAIN relative plus CALL_GAIN_FLOOR absolute: smaller gains are not
 * worth their cost, and accepting them lets the schedule spin on micro-moves that keep
 * re-dirtying their neighbours. */
#define MIN_GAIN 1e-9
#define CALL_GAIN 1e-2
#define CALL_GAIN_FLOOR 1e-6

typedef struct {
    fm_im_mesh *m;
    int64_t v;
    int64_t n;
    const int64_t *star;
    double *x;          /* the trial position the star's tets see for v */
} star_view;

static double tet_quality_at(const star_view *s, int64_t k)
{
    const double *p[4];
    const int64_t t = s->star[k];
    for (int i = 0; i < 4; i++) {
        const int64_t w = fm_im_tv(s->m, t)[i];
        p[i] = w == s->v ? s->x : fm_im_x(s->m, w);
    }
    return fm_tet_min_sine(p);
}

static int star_valid_at(const star_view *s)
{
    for (int64_t k = 0; k < s->n; k++) {
        const double *p[4];
        const int64_t t = s->star[k];
        for (int i = 0; i < 4; i++) {
            const int64_t w = fm_im_tv(s->m, t)[i];
            p[i] = w == s->v ? s->x : fm_im_x(s->m, w);
        }
        if (fm_orient3d(&s->m->pred, p[0], p[1], p[2], p[3]) <= 0)
            return 0;
    }
    return 1;
}

/* Bad tets of the star with v at the trial position; q (may be NULL) holds the star's
 * qualities there, and a tet above m->sine_safe is not bad, which spares the test. */
static int64_t star_bad_at(const star_view *s, const double *q)
{
    int64_t bad = 0;
    for (int64_t k = 0; k < s->n; k++) {
        if (q && q[k] > s->m->sine_safe)
            continue;
        const double *p[4];
        const int64_t t = s->star[k];
        for (int i = 0; i < 4; i++) {
            const int64_t w = fm_im_tv(s->m, t)[i];
            p[i] = w == s->v ? s->x : fm_im_x(s->m, w);
        }
        bad += fm_tet_is_bad_cos(p, s->m->cos_min, s->m->cos_max);
    }
    return bad;
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Puts x back on the vertex's plane or line. Coordinates that the constraint fixes
 * exactly (an axis-aligned plane or line) are copied rather than computed, so that such
 * vertices stay exactly on their constraint. */
void fm_im_project(const fm_im_mesh *m, int64_t v, double *x)
{
    const double *g = &m->geom[6 * v];
    if (m->mode[v] == FM_IM_PLANE) {
        const double d[3] = {x[0] - g[0], x[1] - g[1], x[2] - g[2]};
        const double h = dot3(d, g + 3);
        for (int k = 0; k < 3; k++)
            x[k] -= h * g[3 + k];
        for (int k = 0; k < 3; k++)
            if (g[3 + (k + 1) % 3] == 0 && g[3 + (k + 2) % 3] == 0)
                x[k] = g[k];
    } else if (m->mode[v] == FM_IM_LINE) {
        const double u[3] = {g[3] - g[0], g[4] - g[1], g[5] - g[2]};
        const double d[3] = {x[0] - g[0], x[1] - g[1], x[2] - g[2]};
        const double s = dot3(d, u) / dot3(u, u);
        for (int k = 0; k < 3; k++)
            x[k] = u[k] == 0 ? g[k] : g[k] + s * u[k];
    }
}

static void project_direction(const fm_im_mesh *m, int64_t v, double *d)
{
    const double *g = &m->geom[6 * v];
    if (m->mode[v] == FM_IM_PLANE) {
        const double h = dot3(d, g + 3);
        for (int k = 0; k < 3; k++)
            d[k] -= h * g[3 + k];
    } else if (m->mode[v] == FM_IM_LINE) {
        const double u[3] = {g[3] - g[0], g[4] - g[1], g[5] - g[2]};
        const double s = dot3(d, u) / dot3(u, u);
        for (int k = 0; k < 3; k++)
            d[k] = s * u[k];
    }
}

/* The point of smallest norm in the convex hull of g[0..n) (Gilbert's iteration). */
static void min_norm_point(const double (*g)[3], int n, double *d)
{
    memcpy(d, g[0], 3 * sizeof *d);
    for (int it = 0; it < 64; it++) {
        int best = 0;
        double lo = dot3(g[0], d);
        for (int j = 1; j < n; j++) {
            const double x = dot3(g[j], d);
            if (x < lo) {
                lo = x;
                best = j;
            }
        }
        const double dd = dot3(d, d);
        if (lo >= dd * (1 - 1e-12))
            return;
        const double e[3] = {g[best][0] - d[0], g[best][1] - d[1], g[best][2] - d[2]};
        const double ee = dot3(e, e);
        if (ee == 0)
            return;
        double lambda = -dot3(d, e) / ee;
        lambda = lambda < 0 ? 0 : (lambda > 1 ? 1 : lambda);
        for (int k = 0; k < 3; k++)
            d[k] += lambda * e[k];
    }
}

#define MAX_ACTIVE 32

int fm_im_smooth_vertex(fm_im_mesh *m, int64_t v)
{
    if (m->mode[v] == FM_IM_FIXED || m->changed[v] <= m->smooth_tried[v])
        return 0;
    const int64_t n = fm_im_vertex_star(m, v);
    if (n <= 0)
        return (int)n;
    if (2 * n > m->qbuf_cap) {
        double *b = realloc(m->qbuf, (size_t)(4 * n) * sizeof *b);
        if (!b)
            return -1;
        m->qbuf = b;
        m->qbuf_cap = 4 * n;
    }
    double *q = m->qbuf, *qt = m->qbuf + n; /* qualities at x, at the trial position */
    double x[3], best[3];
    memcpy(x, fm_im_x(m, v), sizeof x);
    memcpy(best, x, sizeof best);
    star_view s = {m, v, n, m->star, x};
    /* the shortest edge at v sets the scale of the gradient step and of the line search */
    double shortest = HUGE_VAL;
    for (int64_t k = 0; k < n; k++)
        for (int i = 0; i < 4; i++) {
            const int64_t w = fm_im_tv(m, m->star[k])[i];
            if (w == v)
                continue;
            const double *p = fm_im_x(m, w);
            const double d[3] = {p[0] - x[0], p[1] - x[1], p[2] - x[2]};
            shortest = fmin(shortest, sqrt(dot3(d, d)));
        }
    double worst = HUGE_VAL;
    for (int64_t k = 0; k < n; k++) {
        q[k] = tet_quality_at(&s, k);
        worst = fmin(worst, q[k]);
    }
    const double start = worst;
    const int64_t bad_start = star_bad_at(&s, q);
    if (bad_start > 0 && m->keep_bad)
        return 0;
    const double h = GRADIENT_STEP * shortest;
    for (int step = 0; step < MAX_STEPS; step++) {
        double g[MAX_ACTIVE][3];
        int64_t act[MAX_ACTIVE];
        int na = 0;
        double second = HUGE_VAL; /* the best quality outside the active set */
        for (int64_t k = 0; k < n; k++) {
            if (q[k] > worst + ACTIVE_BAND || na == MAX_ACTIVE) {
                second = fmin(second, q[k]);
                continue;
            }
            const double keep[3] = {x[0], x[1], x[2]};
            for (int c = 0; c < 3; c++) { /* forward differences: a direction is enough */
                x[c] = keep[c] + h;
                const double up = tet_quality_at(&s, k);
                x[c] = keep[c];
                g[na][c] = (up - q[k]) / h;
            }
            project_direction(m, v, g[na]);
            act[na++] = k;
        }
        double d[3];
        min_norm_point((const double(*)[3])g, na, d);
        const double dn = sqrt(dot3(d, d));
        if (!(dn > 0) || !isfinite(dn))
            break;
        /* every active gradient has slope >= |d|^2 along d: step so that the linear model
         * reaches the next tet's quality, at most a quarter of the shortest edge */
        double alpha = 0.25 * shortest / dn;
        if (second < HUGE_VAL)
            alpha = fmin(alpha, (second - worst) / (dn * dn));
        alpha = fmax(alpha, 1e-3 * shortest / dn);
        int accepted = 0;
        const double here[3] = {x[0], x[1], x[2]};
        for (int half = 0; half < MAX_HALVINGS && !accepted; half++, alpha *= 0.5) {
            for (int c = 0; c < 3; c++)
                x[c] = here[c] + alpha * d[c];
            fm_im_project(m, v, x);
            /* the active tets first: a trial that fails usually fails on one of them */
            double w = HUGE_VAL;
            for (int a = 0; a < na && w > worst; a++)
                w = fmin(w, tet_quality_at(&s, act[a]));
            for (int64_t k = 0; k < n && w > worst; k++) {
                qt[k] = tet_quality_at(&s, k);
                w = fmin(w, qt[k]);
            }
            /* the loop ran to the end when w > worst, so qt is complete then */
            if (w > worst + MIN_GAIN * fabs(worst) && star_bad_at(&s, qt) <= bad_start &&
                star_valid_at(&s))
                accepted = 1;
        }
        if (!accepted) {
            memcpy(x, here, sizeof x);
            break;
        }
        worst = HUGE_VAL;
        for (int64_t k = 0; k < n; k++) {
            q[k] = qt[k];
            worst = fmin(worst, q[k]);
        }
        memcpy(best, x, sizeof best);
    }
    if (!(worst > start + CALL_GAIN * fabs(start) + CALL_GAIN_FLOOR) ||
        (best[0] == m->k->xyz[3 * v] && best[1] == m->k->xyz[3 * v + 1] &&
         best[2] == m->k->xyz[3 * v + 2])) {
        m->smooth_tried[v] = m->clock;
        return 0;
    }
    memcpy(&m->k->xyz[3 * v], best, sizeof best);
    m->clock++;
    for (int64_t k = 0; k < n; k++)
        fm_im_touch_tet(m, m->star[k]);
    return 1;
}
