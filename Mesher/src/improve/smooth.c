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
#include "parallel.h"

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
    const fm_im_mesh *m;
    int64_t v;
    int64_t n;
    const int64_t *star;
    double *x;          /* the trial position the star's tets see for v */
    fm_predicates *pred;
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
        if (fm_orient3d(s->pred, p[0], p[1], p[2], p[3]) <= 0)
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

/* The smoothing of v over its star (n tets; qbuf: 2n doubles of scratch), reading the
 * mesh only: 1 with the new position in out, 0 when v stays. */
static int smooth_position(const fm_im_mesh *m, int64_t v, const int64_t *star, int64_t n,
                           double *qbuf, fm_predicates *pred, double out[3])
{
    double *q = qbuf, *qt = qbuf + n; /* qualities at x, at the trial position */
    double x[3], best[3];
    memcpy(x, fm_im_x(m, v), sizeof x);
    memcpy(best, x, sizeof best);
    star_view s = {m, v, n, star, x, pred};
    /* the shortest edge at v sets the scale of the gradient step and of the line search */
    double shortest = HUGE_VAL;
    for (int64_t k = 0; k < n; k++)
        for (int i = 0; i < 4; i++) {
            const int64_t w = fm_im_tv(m, star[k])[i];
            if (w == v)
                continue;
            const double *p = fm_im_x(m, w);
            const double d[3] = {p[0] - x[0], p[1] - x[1], p[2] - x[2]};
            shortest = fm_fmin(shortest, sqrt(dot3(d, d)));
        }
    double worst = HUGE_VAL;
    for (int64_t k = 0; k < n; k++) {
        q[k] = tet_quality_at(&s, k);
        worst = fm_fmin(worst, q[k]);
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
                second = fm_fmin(second, q[k]);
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
            alpha = fm_fmin(alpha, (second - worst) / (dn * dn));
        alpha = fm_fmax(alpha, 1e-3 * shortest / dn);
        int accepted = 0;
        const double here[3] = {x[0], x[1], x[2]};
        for (int half = 0; half < MAX_HALVINGS && !accepted; half++, alpha *= 0.5) {
            for (int c = 0; c < 3; c++)
                x[c] = here[c] + alpha * d[c];
            fm_im_project(m, v, x);
            /* the active tets first: a trial that fails usually fails on one of them */
            double w = HUGE_VAL;
            for (int a = 0; a < na && w > worst; a++)
                w = fm_fmin(w, tet_quality_at(&s, act[a]));
            for (int64_t k = 0; k < n && w > worst; k++) {
                qt[k] = tet_quality_at(&s, k);
                w = fm_fmin(w, qt[k]);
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
            worst = fm_fmin(worst, q[k]);
        }
        memcpy(best, x, sizeof best);
    }
    if (!(worst > start + CALL_GAIN * fabs(start) + CALL_GAIN_FLOOR) ||
        (best[0] == m->k->xyz[3 * v] && best[1] == m->k->xyz[3 * v + 1] &&
         best[2] == m->k->xyz[3 * v + 2]))
        return 0;
    memcpy(out, best, sizeof best);
    return 1;
}

/* A move of a vertex whose star is m->star[0..n): the change is recorded on its tets. */
static void record_move(fm_im_mesh *m, int64_t n)
{
    m->clock++;
    for (int64_t k = 0; k < n; k++)
        fm_im_touch_tet(m, m->star[k]);
}

/* Grows a quality buffer to 2n doubles at least; 0 when out of memory. */
static int grow_qbuf(double **qbuf, int64_t *cap, int64_t n)
{
    if (2 * n <= *cap)
        return 1;
    double *b = realloc(*qbuf, (size_t)(4 * n) * sizeof *b);
    if (!b)
        return 0;
    *qbuf = b;
    *cap = 4 * n;
    return 1;
}

int fm_im_smooth_vertex(fm_im_mesh *m, int64_t v)
{
    if (m->mode[v] == FM_IM_FIXED || m->changed[v] <= m->smooth_tried[v])
        return 0;
    const int64_t n = fm_im_vertex_star(m, v);
    if (n <= 0)
        return (int)n;
    if (!grow_qbuf(&m->qbuf, &m->qbuf_cap, n))
        return -1;
    double x[3];
    if (!smooth_position(m, v, m->star, n, m->qbuf, &m->pred, x)) {
        m->smooth_tried[v] = m->clock;
        return 0;
    }
    memcpy(&m->k->xyz[3 * v], x, sizeof x);
    record_move(m, n);
    return 1;
}

int fm_im_smooth_compute(const fm_im_mesh *m, int64_t v, fm_im_smooth_scratch *s,
                         double x[3])
{
    const int64_t n = fm_im_vertex_star_scratch(m, v, 0, &s->star);
    if (n <= 0)
        return (int)n;
    if (!grow_qbuf(&s->qbuf, &s->qbuf_cap, n))
        return -1;
    return 1 + smooth_position(m, v, s->star.tets, n, s->qbuf, &s->pred, x);
}

int fm_im_smooth_record(fm_im_mesh *m, int64_t v, int moved)
{
    if (!moved) {
        m->smooth_tried[v] = m->clock;
        return 0;
    }
    const int64_t n = fm_im_vertex_star(m, v);
    if (n < 0)
        return -1;
    record_move(m, n);
    return 1;
}

/* ---------------------------------------------------------------- a round on the workers */

/* Vertices per chunk of a wave: one smoothing is long enough to be handed out alone. */
#define WAVE_CHUNK 1

typedef struct round_job {
    fm_im_mesh *m;
    const int64_t *order;   /* the vertices of the current wave */
    int8_t *status;         /* per vertex of the round (by its place in verts) */
    const int64_t *place;   /* per entry of order: its place in verts */
    fm_im_smooth_scratch scratch[FM_MAX_THREADS];
} round_job;

/* Smooths the vertices [begin, end) of the wave; a vertex that moves is written to the
 * mesh at once: no other vertex of the wave has it in its star. */
static void wave_range(void *context, int64_t begin, int64_t end, int worker)
{
    round_job *job = context;
    for (int64_t i = begin; i < end; i++) {
        const int64_t v = job->order[i];
        double x[3];
        const int r = fm_im_smooth_compute(job->m, v, &job->scratch[worker], x);
        if (r == 2)
            memcpy(&job->m->k->xyz[3 * v], x, sizeof x);
        job->status[job->place[i]] = (int8_t)r;
    }
}

/* The wave of each vertex of verts (ascending): one more than the latest wave of the
 * earlier vertices of verts that share a tet with it, 0 without any. Into wave (per
 * place in verts) with at (per vertex, -1 outside verts, scratch of the caller's);
 * returns the number of waves, -1 out of memory. */
static int64_t assign_waves(fm_im_mesh *m, const int64_t *verts, int64_t n, int64_t *wave,
                            int64_t *at)
{
    int64_t waves = 0;
    for (int64_t i = 0; i < n; i++)
        at[verts[i]] = i;
    for (int64_t i = 0; i < n; i++) {
        const int64_t v = verts[i], ns = fm_im_vertex_star(m, v);
        if (ns < 0)
            return -1;
        int64_t w = 0;
        for (int64_t k = 0; k < ns; k++)
            for (int c = 0; c < 4; c++) {
                const int64_t u = fm_im_tv(m, m->star[k])[c], j = at[u];
                if (j >= 0 && j < i && wave[j] + 1 > w)
                    w = wave[j] + 1;
            }
        wave[i] = w;
        waves = w + 1 > waves ? w + 1 : waves;
    }
    for (int64_t i = 0; i < n; i++)
        at[verts[i]] = -1;
    return waves;
}

int fm_im_smooth_round(fm_im_mesh *m, const int64_t *verts, int64_t n, int64_t *smoothed,
                       int64_t *failed_at)
{
    *failed_at = -1;
    if (n == 0)
        return 0;
    /* vertex v of a wave sees the final positions of the earlier vertices of verts around
     * it (earlier waves) and the first ones of the later (later waves, none of which is
     * its neighbour in the same wave): what the serial loop in the order of verts sees */
    int64_t *wave = malloc((size_t)n * sizeof *wave), *at = malloc((size_t)m->nv * sizeof *at);
    int64_t *order = malloc((size_t)n * sizeof *order), *place = malloc((size_t)n * sizeof *place);
    int8_t *status = malloc((size_t)n);
    round_job *job = calloc(1, sizeof *job);
    int64_t waves = -1, *start = NULL;
    if (wave && at && order && place && status && job) {
        for (int64_t v = 0; v < m->nv; v++)
            at[v] = -1;
        waves = assign_waves(m, verts, n, wave, at);
    }
    if (waves >= 0)
        start = calloc((size_t)waves + 1, sizeof *start);
    int r = 0;
    if (!start) {
        r = -1;
        goto done;
    }
    for (int64_t i = 0; i < n; i++) /* the vertices by wave, each wave ascending */
        start[wave[i] + 1]++;
    for (int64_t w = 0; w < waves; w++)
        start[w + 1] += start[w];
    for (int64_t i = 0; i < n; i++) {
        const int64_t k = start[wave[i]]++;
        order[k] = verts[i];
        place[k] = i;
    }
    for (int64_t w = waves; w > 0; w--)
        start[w] = start[w - 1];
    start[0] = 0;
    job->m = m;
    job->status = status;
    for (int w = 0; w < FM_MAX_THREADS; w++)
        fm_predicates_init(&job->scratch[w].pred);
    for (int64_t w = 0; w < waves; w++) {
        job->order = order + start[w];
        job->place = place + start[w];
        fm_parallel_for(m->k->threads, start[w + 1] - start[w], WAVE_CHUNK, wave_range, job);
    }
    /* the records in the serial order: the change clock as the serial loop advances it */
    for (int64_t i = 0; i < n && r == 0; i++) {
        if (status[i] < 0 || (status[i] > 0 && fm_im_smooth_record(m, verts[i], status[i] == 2) < 0)) {
            *failed_at = verts[i];
            r = -1;
        }
        *smoothed += status[i] == 2;
    }
    for (int w = 0; w < FM_MAX_THREADS; w++) {
        fm_predicates_absorb(&m->pred, &job->scratch[w].pred);
        fm_predicates_clear(&job->scratch[w].pred);
        fm_im_star_scratch_clear(&job->scratch[w].star);
        free(job->scratch[w].qbuf);
    }
done:
    free(wave);
    free(at);
    free(order);
    free(place);
    free(status);
    free(start);
    free(job);
    return r;
}
