/*
 * test_recovery_progress.c -- the progress and abort contract of fm_mesh_build
 * (fragmesh.h), as the stages report it:
 *   - a build reports VALIDATE first and DONE once, last, with fraction 1; every
 *     fraction is in [0, 1]; the stages come in the order of fm_stage, except that edge
 *     and face recovery may alternate; every stage that runs reports its start
 *     (fraction 0), the improvement only when it is on;
 *   - asking to stop at any one of those reports, whichever stage or pass makes it (the
 *     pipeline between stages, the Delaunay kernel, the lattice, the edge passes,
 *     classification, the improvement), gives FM_ERR_ABORTED, no mesh, and no
 *     further report. The one report left out is the improvement's closing one (fraction
 *     1), which it makes once it has finished and whose answer it does not read.
 * Models: Data/layered_fault_box.vtp and Data/nested_spheres.vtp (the project's own),
 * with the default options and again without lattice and improvement.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "reference.h"
#include "support_vtp_reader.h"

#define MAX_REPORTS 4096

typedef struct {
    int count;              /* reports received */
    int stop_at;            /* the report (0-based) that asks to stop; -1: never */
    int after_stop;         /* reports received after asking to stop */
    fm_stage stage[MAX_REPORTS];
    double fraction[MAX_REPORTS];
} recorder;

static int record(void *user, fm_stage stage, double fraction)
{
    recorder *r = user;
    if (r->stop_at >= 0 && r->count > r->stop_at)
        r->after_stop++;
    if (r->count < MAX_REPORTS) {
        r->stage[r->count] = stage;
        r->fraction[r->count] = fraction;
    }
    return r->count++ == r->stop_at;
}

/* The order of the stages, edge and face recovery sharing one rank (they alternate). */
static int rank(fm_stage s) { return s > FM_STAGE_EDGES ? (int)s - 1 : (int)s; }

static void check_sequence(const char *what, const recorder *r, const fm_options *o)
{
    CHECK(r->count >= 2 && r->count < MAX_REPORTS);
    if (r->count < 2 || r->count >= MAX_REPORTS)
        return;
    CHECK(r->stage[0] == FM_STAGE_VALIDATE);
    CHECK(r->stage[r->count - 1] == FM_STAGE_DONE && r->fraction[r->count - 1] == 1.0);
    int started[FM_STAGE_COUNT] = {0}, done = 0;
    for (int i = 0; i < r->count; i++) {
        CHECK(r->stage[i] >= 0 && r->stage[i] < FM_STAGE_COUNT);
        CHECK(r->fraction[i] >= 0 && r->fraction[i] <= 1);
        if (i > 0 && rank(r->stage[i]) < rank(r->stage[i - 1])) {
            printf("%s: report %d: %s after %s\n", what, i, fm_stage_name(r->stage[i]),
                   fm_stage_name(r->stage[i - 1]));
            CHECK(0);
        }
        done += r->stage[i] == FM_STAGE_DONE;
        if (r->fraction[i] == 0)
            started[r->stage[i]] = 1;
    }
    CHECK(done == 1);
    for (int s = FM_STAGE_VALIDATE; s <= FM_STAGE_CLASSIFY; s++)
        if (s != FM_STAGE_FACES) /* face recovery follows edge recovery in one stage */
            CHECK(started[s]);
    CHECK(started[FM_STAGE_IMPROVE] == (o->improve != 0));
}

static void check_build_reports(const char *name, const fm_model *m, const fm_options *base)
{
    fm_options o = *base;
    static recorder r;
    memset(&r, 0, sizeof r);
    r.stop_at = -1;
    o.progress = record;
    o.progress_user = &r;
    fm_mesh *mesh = NULL;
    fm_error e;
    fm_status s = fm_mesh_build(m, &o, &mesh, &e);
    CHECK(s == FM_OK && mesh != NULL);
    fm_mesh_free(mesh);
    check_sequence(name, &r, &o);
    int total = r.count, per_stage[FM_STAGE_COUNT] = {0};
    for (int i = 0; i < total && i < MAX_REPORTS; i++)
        per_stage[r.stage[i]]++;
    printf("%s (lattice %d, improve %d): %d reports:", name, (int)o.lattice, o.improve, total);
    for (int k = 0; k < FM_STAGE_COUNT; k++)
        printf(" %s %d%s", fm_stage_name((fm_stage)k), per_stage[k],
               k + 1 < FM_STAGE_COUNT ? "," : "\n");
    /* stop at every report but DONE (the build has succeeded by then) and the
     * improvement's closing report (fraction 1), whose answer the improvement does not
     * read: it has finished by then */
    int aborted = 0, tried = 0;
    for (int stop = 0; stop + 1 < total && stop < MAX_REPORTS; stop++) {
        fm_stage at = r.stage[stop];
        if (at == FM_STAGE_IMPROVE && r.fraction[stop] == 1)
            continue;
        tried++;
        static recorder a;
        memset(&a, 0, sizeof a);
        a.stop_at = stop;
        o.progress_user = &a;
        mesh = NULL;
        s = fm_mesh_build(m, &o, &mesh, &e);
        int ok = s == FM_ERR_ABORTED && mesh == NULL && a.after_stop == 0 &&
                 a.count == stop + 1 && a.stage[stop] == at;
        if (!ok)
            printf("%s: stop at report %d (%s): %s, %d reports, %d after the stop\n", name,
                   stop, fm_stage_name(at), fm_status_name(s), a.count, a.after_stop);
        CHECK(ok);
        aborted += ok;
        fm_mesh_free(mesh);
    }
    printf("    asked to stop at %d of the %d reports before DONE: %d aborted as asked\n",
           tried, total - 1, aborted);
    CHECK(tried >= total - 2);
    o.progress_user = &r;
}

int main(void)
{
    static const char *models[] = {"layered_fault_box", "nested_spheres"};
    for (size_t i = 0; i < sizeof models / sizeof *models; i++) {
        char path[1024], err[512];
        snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_DATA_DIR, models[i]);
        fm_model *m = NULL;
        if (read_fragment_vtp(path, &m, err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        fm_options o;
        fm_options_default(&o);
        check_build_reports(models[i], m, &o);
        o.lattice = FM_LATTICE_NONE;
        o.improve = 0;
        check_build_reports(models[i], m, &o);
        fm_model_free(m);
    }
    return ref_report("recovery_progress");
}
