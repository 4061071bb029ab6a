/*
 * stats.c -- bad and forced tets, histograms and extremes of the quality.
 *
 * A small dihedral angle of tet t at edge (A, B) is forced when the wedge around (A, B)
 * that contains t, bounded on both sides by walls (constrained triangles, faces between
 * regions, the boundary), is itself narrower than the threshold: every tet in that wedge
 * has an angle at (A, B) no larger than the wedge, whatever the improvement does, since
 * the improvement never removes a wall. The wedge is the sum of the dihedral angles at
 * (A, B) of the tets met walking around the edge from t both ways until a wall.
 */
#include <math.h>
#include <string.h>

#include "improve/improve_mesh.h"

static const int EDGE[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                               {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};

/* Guards the walk on a corrupted mesh; real rings are far shorter. */
#define MAX_WEDGE_TETS 1000

static double angle_at(const fm_im_mesh *m, int64_t t, int64_t a, int64_t b)
{
    const double *p[4];
    for (int i = 0; i < 4; i++)
        p[i] = fm_im_x(m, fm_im_tv(m, t)[i]);
    double ang[6];
    fm_tet_dihedral_angles(p, ang);
    for (int e = 0; e < 6; e++) {
        const int64_t x = fm_im_tv(m, t)[EDGE[e][0]], y = fm_im_tv(m, t)[EDGE[e][1]];
        if ((x == a && y == b) || (x == b && y == a))
            return ang[e];
    }
    return 0;
}

static int local_index(const fm_im_mesh *m, int64_t t, int64_t v)
{
    for (int i = 0; i < 4; i++)
        if (fm_im_tv(m, t)[i] == v)
            return i;
    return -1;
}

/* The wedge angle (degrees) at edge e of t between walls; 360 when no wall bounds it. */
static double wedge_angle(const fm_im_mesh *m, int64_t t, int e, double first)
{
    const int64_t a = fm_im_tv(m, t)[EDGE[e][0]], b = fm_im_tv(m, t)[EDGE[e][1]];
    double total = first;
    for (int side = 0; side < 2; side++) {
        int64_t cur = t;
        int64_t c = fm_im_tv(m, t)[EDGE[e][2 + side]], d = fm_im_tv(m, t)[EDGE[e][3 - side]];
        for (int steps = 0;; steps++) {
            const int f = local_index(m, cur, c);
            if (f < 0 || steps > MAX_WEDGE_TETS)
                return 360;
            if (fm_im_is_wall(m, cur, f))
                break;
            const int64_t next = fm_im_nb(m, 4 * cur + f) >> 2;
            if (next == t)
                return 360;
            int64_t w = -1;
            for (int i = 0; i < 4; i++) {
                const int64_t x = fm_im_tv(m, next)[i];
                if (x != a && x != b && x != d)
                    w = x;
            }
            total += angle_at(m, next, a, b);
            cur = next;
            c = d;
            d = w;
        }
    }
    return total;
}

int fm_im_is_forced(const fm_im_mesh *m, int64_t t)
{
    const double *p[4];
    for (int i = 0; i < 4; i++)
        p[i] = fm_im_x(m, fm_im_tv(m, t)[i]);
    double ang[6];
    fm_tet_dihedral_angles(p, ang);
    for (int e = 0; e < 6; e++)
        if (ang[e] < m->bad_min && wedge_angle(m, t, e, ang[e]) < m->bad_min)
            return 1;
    return 0;
}

void fm_im_collect(const fm_im_mesh *m, fm_improve_stats *s, int after, uint8_t *bad,
                   uint8_t *forced)
{
    int64_t *hmin = after ? s->min_dihedral_hist_after : s->min_dihedral_hist_before;
    int64_t *hmax = after ? s->max_dihedral_hist_after : s->max_dihedral_hist_before;
    memset(hmin, 0, FM_HISTOGRAM_BINS * sizeof *hmin);
    memset(hmax, 0, FM_HISTOGRAM_BINS * sizeof *hmax);
    int64_t nbad = 0, nforced = 0;
    double lo = 180, hi = 0, sine = HUGE_VAL;
    for (int64_t t = 0; t < fm_im_slots(m); t++) {
        if (!fm_im_live(m, t))
            continue;
        double a, b;
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = fm_im_x(m, fm_im_tv(m, t)[i]);
        sine = fmin(sine, fm_tet_quality_range(p, &a, &b));
        const int is_bad = fm_dihedral_is_bad(a, b, m->bad_min, m->bad_max);
        const int is_forced = is_bad && fm_im_is_forced(m, t);
        fm_dihedral_histogram_add(a, b, hmin, hmax);
        lo = fmin(lo, a);
        hi = fmax(hi, b);
        nbad += is_bad;
        nforced += is_forced;
        if (bad)
            bad[t] = (uint8_t)is_bad;
        if (forced)
            forced[t] = (uint8_t)is_forced;
    }
    if (sine == HUGE_VAL)
        sine = 0;
    if (after) {
        s->bad_after = nbad;
        s->forced_after = nforced;
        s->min_dihedral_after = lo;
        s->max_dihedral_after = hi;
        s->min_sine_after = sine;
    } else {
        s->bad_before = nbad;
        s->forced_before = nforced;
        s->min_dihedral_before = lo;
        s->max_dihedral_before = hi;
        s->min_sine_before = sine;
    }
}
