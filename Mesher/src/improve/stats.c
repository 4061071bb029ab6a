/*
 * stats.c -- bad and forced tets, histograms and extremes of the quality.
 *
 * A bad tet is forced only by a sharp input feature at one of its vertices (forced.c);
 * the cause is decided per tet, so every forced tet carries its certificate. The tets are
 * measured on the mesh's workers in chunks of fixed size (parallel.h); each chunk sums
 * and takes extremes of its own tets, and the chunks are merged in chunk order, so every
 * figure is the same for any thread count.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "improve/improve_mesh.h"
#include "parallel.h"

/* Slots per chunk: enough work per chunk to outweigh handing it out. */
#define COLLECT_CHUNK 4096

/* The figures of one chunk of slots. */
typedef struct collect_part {
    int64_t hmin[FM_HISTOGRAM_BINS], hmax[FM_HISTOGRAM_BINS];
    int64_t nbad, by_cause[FM_FORCED_KIND_COUNT];
    double lo, hi, sine, lo_unforced;
} collect_part;

typedef struct collect_job {
    const fm_im_mesh *m;
    uint8_t *bad, *forced;
    int64_t *forced_ids;
    uint8_t *screen;
    double worth;
    int64_t chunk;
    collect_part *parts;   /* one per chunk */
} collect_job;

static void collect_range(void *context, int64_t begin, int64_t end, int worker)
{
    (void)worker;
    const collect_job *job = context;
    const fm_im_mesh *m = job->m;
    collect_part *part = &job->parts[begin / job->chunk];
    memset(part, 0, sizeof *part);
    part->lo = 180;
    part->hi = 0;
    part->sine = HUGE_VAL;
    part->lo_unforced = 180;
    for (int64_t t = begin; t < end; t++) {
        if (!fm_im_live(m, t))
            continue;
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = fm_im_x(m, fm_im_tv(m, t)[i]);
        fm_tet_measures q;
        fm_tet_measure(p, m->cos_min, m->cos_max, &q);
        const double a = q.min_deg, b = q.max_deg;
        part->sine = fm_fmin(part->sine, q.range_sine);
        const int is_bad = fm_dihedral_is_bad(a, b, m->bad_min, m->bad_max);
        if (job->screen)
            job->screen[t] = (uint8_t)((q.bad_cos ? FM_IM_SCREEN_BAD : 0) |
                                       (q.min_sine < job->worth ? FM_IM_SCREEN_WORTH : 0));
        int64_t ids[2] = {-1, -1};
        const int cause = is_bad ? fm_im_forced_cause(m, t, ids) : FM_FORCED_NONE;
        fm_dihedral_histogram_add(a, b, part->hmin, part->hmax);
        part->lo = fm_fmin(part->lo, a);
        part->hi = fm_fmax(part->hi, b);
        if (cause == FM_FORCED_NONE)
            part->lo_unforced = fm_fmin(part->lo_unforced, a);
        part->nbad += is_bad;
        part->by_cause[cause] += is_bad;
        if (job->bad)
            job->bad[t] = (uint8_t)is_bad;
        if (job->forced)
            job->forced[t] = (uint8_t)cause;
        if (job->forced_ids)
            memcpy(&job->forced_ids[2 * t], ids, sizeof ids);
    }
}

/* The figures of every slot, on the mesh's workers; without memory for the chunks'
 * figures, in one chunk on this thread (the same figures). */
static void collect_all(const fm_im_mesh *m, uint8_t *bad, uint8_t *forced,
                        int64_t *forced_ids, uint8_t *screen, double worth,
                        collect_part *total)
{
    const int64_t n = fm_im_slots(m), chunks = n / COLLECT_CHUNK + 1;
    collect_job job = {m, bad, forced, forced_ids, screen, worth, COLLECT_CHUNK,
                       malloc((size_t)chunks * sizeof *job.parts)};
    if (!job.parts) {
        job.chunk = n > 0 ? n : 1;
        job.parts = total;
        collect_range(&job, 0, n, 0);
        return;
    }
    fm_parallel_for(m->k->threads, n, COLLECT_CHUNK, collect_range, &job);
    memset(total, 0, sizeof *total);
    total->lo = 180;
    total->hi = 0;
    total->sine = HUGE_VAL;
    total->lo_unforced = 180;
    for (int64_t c = 0; c * COLLECT_CHUNK < n; c++) {
        const collect_part *part = &job.parts[c];
        for (int i = 0; i < FM_HISTOGRAM_BINS; i++) {
            total->hmin[i] += part->hmin[i];
            total->hmax[i] += part->hmax[i];
        }
        for (int i = 0; i < FM_FORCED_KIND_COUNT; i++)
            total->by_cause[i] += part->by_cause[i];
        total->nbad += part->nbad;
        total->lo = fm_fmin(total->lo, part->lo);
        total->hi = fm_fmax(total->hi, part->hi);
        total->sine = fm_fmin(total->sine, part->sine);
        total->lo_unforced = fm_fmin(total->lo_unforced, part->lo_unforced);
    }
    free(job.parts);
}

void fm_im_collect(const fm_im_mesh *m, fm_improve_stats *s, int after, uint8_t *bad,
                   uint8_t *forced, int64_t *forced_ids, uint8_t *screen, double worth)
{
    collect_part total;
    collect_all(m, bad, forced, forced_ids, screen, worth, &total);
    int64_t *hmin = after ? s->min_dihedral_hist_after : s->min_dihedral_hist_before;
    int64_t *hmax = after ? s->max_dihedral_hist_after : s->max_dihedral_hist_before;
    memcpy(hmin, total.hmin, sizeof total.hmin);
    memcpy(hmax, total.hmax, sizeof total.hmax);
    const double sine = total.sine == HUGE_VAL ? 0 : total.sine;
    if (after) {
        s->bad_after = total.nbad;
        s->forced_after = total.nbad - total.by_cause[FM_FORCED_NONE];
        memcpy(s->bad_by_cause_after, total.by_cause, sizeof total.by_cause);
        s->min_dihedral_unforced_after = total.lo_unforced;
        s->min_dihedral_after = total.lo;
        s->max_dihedral_after = total.hi;
        s->min_sine_after = sine;
    } else {
        s->bad_before = total.nbad;
        s->forced_before = total.nbad - total.by_cause[FM_FORCED_NONE];
        s->min_dihedral_before = total.lo;
        s->max_dihedral_before = total.hi;
        s->min_sine_before = sine;
    }
}
