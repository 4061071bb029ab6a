/*
 * stats.c -- bad and forced tets, histograms and extremes of the quality.
 *
 * A bad tet is forced only by a sharp input feature at one of its vertices (forced.c);
 * the cause is decided per tet, so every forced tet carries its certificate.
 */
#include <math.h>
#include <string.h>

#include "improve/improve_mesh.h"

void fm_im_collect(const fm_im_mesh *m, fm_improve_stats *s, int after, uint8_t *bad,
                   uint8_t *forced, int64_t *forced_ids)
{
    int64_t *hmin = after ? s->min_dihedral_hist_after : s->min_dihedral_hist_before;
    int64_t *hmax = after ? s->max_dihedral_hist_after : s->max_dihedral_hist_before;
    memset(hmin, 0, FM_HISTOGRAM_BINS * sizeof *hmin);
    memset(hmax, 0, FM_HISTOGRAM_BINS * sizeof *hmax);
    int64_t nbad = 0, by_cause[FM_FORCED_KIND_COUNT] = {0};
    double lo = 180, hi = 0, sine = HUGE_VAL, lo_unforced = 180;
    for (int64_t t = 0; t < fm_im_slots(m); t++) {
        if (!fm_im_live(m, t))
            continue;
        double a, b;
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = fm_im_x(m, fm_im_tv(m, t)[i]);
        sine = fmin(sine, fm_tet_quality_range(p, &a, &b));
        const int is_bad = fm_dihedral_is_bad(a, b, m->bad_min, m->bad_max);
        int64_t ids[2] = {-1, -1};
        const int cause = is_bad ? fm_im_forced_cause(m, t, ids) : FM_FORCED_NONE;
        fm_dihedral_histogram_add(a, b, hmin, hmax);
        lo = fmin(lo, a);
        hi = fmax(hi, b);
        if (cause == FM_FORCED_NONE)
            lo_unforced = fmin(lo_unforced, a);
        nbad += is_bad;
        by_cause[cause] += is_bad;
        if (bad)
            bad[t] = (uint8_t)is_bad;
        if (forced)
            forced[t] = (uint8_t)cause;
        if (forced_ids)
            memcpy(&forced_ids[2 * t], ids, sizeof ids);
    }
    if (sine == HUGE_VAL)
        sine = 0;
    if (after) {
        s->bad_after = nbad;
        s->forced_after = nbad - by_cause[FM_FORCED_NONE];
        memcpy(s->bad_by_cause_after, by_cause, sizeof by_cause);
        s->min_dihedral_unforced_after = lo_unforced;
        s->min_dihedral_after = lo;
        s->max_dihedral_after = hi;
        s->min_sine_after = sine;
    } else {
        s->bad_before = nbad;
        s->forced_before = nbad - by_cause[FM_FORCED_NONE];
        s->min_dihedral_before = lo;
        s->max_dihedral_before = hi;
        s->min_sine_before = sine;
    }
}
