/*
 * polish.c -- after the bad tets: raising the worst good tets past the thresholds.
 *
 * The schedule stops once every tet it can fix passes the thresholds, so the smallest
 * dihedral of the mesh ends just above bad_min. The polish takes the good tets whose
 * quality (smallest sine) is below that of POLISH_MARGIN degrees above bad_min, and in
 * rounds, worst first, tries on each the operators that keep the boundary: smoothing of
 * its vertices, flips 3-2, 4-4 and 2-3, point insertion (no boundary split, no peel-off).
 * While it runs the working mesh refuses every change that touches a bad tet
 * (m->keep_bad: a replacement whose old tets include one, and with none among the old the
 * bad-count rule allows none among the new; a vertex move whose star has one), so the
 * bad tets, and with them the bad and the unforced counts, are exactly the same after the
 * polish as before; every accepted change still raises the worst quality of the tets it
 * touches. The work is bounded by the mesh's size: attempts proportional to the live
 * tets, one scan of the mesh, then only the candidates left and the tets changed.
 */
#include <math.h>
#include <stdlib.h>

#include "common.h"
#include "improve/improve_mesh.h"
#include "kernel/tet.h"

/* Attempts over the whole polish: one per POLISH_WORK live tets plus WORK_FLOOR, so that
 * the polish costs a fraction of a pass of the schedule over the mesh. */
#define POLISH_WORK 16
#define WORK_FLOOR 1024
/* Per round the worst 1 / POLISH_SHARE of the candidates plus POLISH_FLOOR are tried, so
 * that the attempts go to the worst tets first. */
#define POLISH_SHARE 4
#define POLISH_FLOOR 64
/* The candidates are the tets whose smallest sine is below sin(bad_min + POLISH_MARGIN):
 * past it (every dihedral within [bad_min + 10, 170 - bad_min] degrees) the gain in the
 * worst tet is not worth the attempts. */
#define POLISH_MARGIN 10.0
/* Rounds; the first scans the mesh, the others look at the candidates left and the tets
 * changed. */
#define POLISH_ROUNDS 64

typedef struct {
    double q;
    int64_t t;
} ranked;

static int by_quality(const void *a, const void *b)
{
    const ranked *x = a, *y = b;
    if (x->q != y->q)
        return x->q < y->q ? -1 : 1;
    return x->t < y->t ? -1 : (x->t > y->t);
}

int fm_im_interior_ops(fm_im_mesh *m, const fm_improve_input *in, int64_t t)
{
    int r;
    if (in->smooth) {
        int64_t v[4];
        for (int i = 0; i < 4; i++)
            v[i] = fm_im_tv(m, t)[i];
        for (int i = 0; i < 4; i++)
            if ((r = fm_im_smooth_vertex(m, v[i])) != 0) {
                if (r > 0)
                    m->stats->smoothed++;
                return r;
            }
    }
    if (in->flip) {
        for (int e = 0; e < 6; e++)
            if ((r = fm_im_flip32(m, t, fm_tet_edge[e][0], fm_tet_edge[e][1])) != 0) {
                if (r > 0)
                    m->stats->flips32++;
                return r;
            }
        for (int e = 0; e < 6; e++)
            if ((r = fm_im_flip44(m, t, fm_tet_edge[e][0], fm_tet_edge[e][1])) != 0) {
                if (r > 0)
                    m->stats->flips44++;
                return r;
            }
        for (int f = 0; f < 4; f++)
            if ((r = fm_im_flip23(m, t, f)) != 0) {
                if (r > 0)
                    m->stats->flips23++;
                return r;
            }
    }
    if (in->insert && (r = fm_im_insert(m, t)) != 0) {
        if (r > 0)
            m->stats->inserted++;
        return r;
    }
    return 0;
}

/* Whether live tet t is worth an attempt: not tried in vain since its vertices last
 * changed. */
static int eligible(const fm_im_mesh *m, int64_t t)
{
    if (!m->tried[t])
        return 1;
    for (int j = 0; j < 4; j++)
        if (m->changed[fm_im_tv(m, t)[j]] > m->tried[t])
            return 1;
    return 0;
}

/* Whether tet t is a candidate: live, eligible, good, and of quality below target (into
 * *q). */
static int candidate(const fm_im_mesh *m, int64_t t, double target, double *q)
{
    if (!fm_im_live(m, t) || !eligible(m, t))
        return 0;
    *q = fm_im_quality(m, t);
    return *q < target && !fm_im_is_bad(m, t, NULL, NULL);
}

/* The candidates, worst first, into *list: with full those of the whole mesh, else those
 * among the first n entries of *list and the tets changed since the last call (nothing
 * else can have become one). Their number, -1 when out of memory. */
static int64_t candidates(fm_im_mesh *m, int full, int64_t n, double target, ranked **list,
                          int64_t *cap)
{
    const int64_t slots = fm_im_slots(m);
    int64_t need = n + m->ndirty;
    if (full) { /* counted first: the candidates are a small share of the slots */
        need = 0;
        for (int64_t t = 0; t < slots; t++) {
            double q;
            need += candidate(m, t, target, &q);
        }
    }
    if (need > *cap) {
        ranked *l = realloc(*list, (size_t)(need ? need : 1) * sizeof *l);
        if (!l)
            return -1;
        *list = l;
        *cap = need;
    }
    const uint32_t seen = fm_im_next_stamp(m);
    int64_t k = 0;
    for (int64_t i = 0; i < (full ? slots : need); i++) {
        const int64_t t = full ? i : (i < n ? (*list)[i].t : m->dirty[i - n]);
        double q;
        if (m->stamp[t] == seen || !candidate(m, t, target, &q))
            continue;
        m->stamp[t] = seen;
        (*list)[k++] = (ranked){q, t}; /* k <= i: the entries still to be read stay */
    }
    m->ndirty = 0;
    m->dirty_lost = 0;
    if (k > 1)
        qsort(*list, (size_t)k, sizeof **list, by_quality);
    return k;
}

fm_status fm_im_polish(fm_im_mesh *m, const fm_improve_input *in, double t_start,
                       fm_error *error)
{
    if (!in->polish)
        return FM_OK;
    ranked *list = NULL;
    int64_t cap = 0, n = 0;
    int64_t work = m->live / POLISH_WORK + WORK_FLOOR;
    int r = 0;
    const double target =
        sin(fmin(m->bad_min + POLISH_MARGIN, 90.0) * (3.14159265358979323846 / 180.0));
    m->keep_bad = 1;
    for (int round = 0; round < POLISH_ROUNDS && work > 0; round++) {
        n = candidates(m, round == 0 || m->dirty_lost, n, target, &list, &cap);
        if (n <= 0) {
            r = n < 0 ? -1 : 0;
            break;
        }
        /* the worst share of them: the others stay in the list for the next round */
        const int64_t k = n / POLISH_SHARE + POLISH_FLOOR < n ? n / POLISH_SHARE + POLISH_FLOOR
                                                              : n;
        int changed = 0;
        for (int64_t i = 0; i < k && work > 0; i++) {
            const int64_t t = list[i].t;
            double q;
            /* replaced, moved or tried in vain since the scan */
            if (!candidate(m, t, target, &q))
                continue;
            work--;
            const int s = fm_im_interior_ops(m, in, t);
            if (s < 0) {
                r = -1;
                break;
            }
            if (s == 0)
                m->tried[t] = m->clock;
            changed |= s;
            if ((work & 255) == 0 && in->seconds_budget > 0 &&
                fm_seconds() - t_start > in->seconds_budget)
                work = 0;
        }
        if (r < 0 || (!changed && k == n))
            break;
    }
    m->keep_bad = 0;
    free(list);
    if (r < 0)
        return m->limit_hit
                   ? fm_fail(error, FM_ERR_MEMORY_LIMIT, -1, -1, -1, -1, -1,
                             "polishing the mesh would take the working mesh over the memory "
                             "limit of %.3g MB", m->memory_limit / 1e6)
                   : fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                             "out of memory polishing the mesh");
    return FM_OK;
}
