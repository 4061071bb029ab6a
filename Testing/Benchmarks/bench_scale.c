/*
 * bench_scale.c -- one size of the scale benchmark of issue 7 (driven by bench_scale.sh):
 * reads a fragment model (.vtp), meshes it with a hexagonal or cubic lattice of the given
 * relative spacing and improvement on, and prints `key: value` lines.
 *
 *   bench_scale MODEL.vtp --spacing REL [--lattice hexagonal|cubic|adaptive]
 *               [--improve 0|1] [--passes N]
 *
 * (adaptive is there for Testing/valgrind_pipeline.sh, which runs this driver under
 * valgrind; the scale figures use hexagonal, whose grading does not change.)
 *
 * Memory: the process' peak resident set (VmHWM of /proc/self/status, which is what
 * getrusage's ru_maxrss reports too) after the model is read and after fm_mesh_build, and
 * the peak reached by the end of each stage (sampled in the progress callback, which the
 * core calls between and inside stages), so that the growth of the peak can be put on a
 * stage. Times: the core's seconds per stage (fm_statistics) and the wall and CPU time of
 * the fm_mesh_build call measured here.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "fragmesh.h"
#include "support_vtp_reader.h"

/* A field of /proc/self/status in kB ("VmHWM:", "VmRSS:"), -1 when unreadable. */
static long status_kb(const char *key)
{
    FILE *f = fopen("/proc/self/status", "r");
    if (!f)
        return -1;
    char line[256];
    long v = -1;
    size_t k = strlen(key);
    while (fgets(line, sizeof line, f))
        if (strncmp(line, key, k) == 0) {
            v = strtol(line + k, NULL, 10);
            break;
        }
    fclose(f);
    return v;
}

static double now(clockid_t c)
{
    struct timespec ts;
    clock_gettime(c, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define MAX_STAGES 32
typedef struct stage_record {
    char name[64];
    long hwm_kb;     /* the peak at the stage's last progress call */
    double last;     /* wall clock of its last call */
    double seconds;  /* summed spans between its consecutive calls */
} stage_record;

typedef struct progress_log {
    stage_record s[MAX_STAGES];
    int n, current;
} progress_log;

/* One record per stage name (edge and face recovery alternate: their calls are merged),
 * in the order of first appearance; the time is the span of the stage's calls summed
 * over its stretches. */
static int on_progress(void *user, fm_stage stage, double fraction)
{
    (void)fraction;
    progress_log *log = user;
    double t = now(CLOCK_MONOTONIC);
    const char *name = fm_stage_name(stage);
    if (log->current >= 0 && strcmp(log->s[log->current].name, name) == 0) {
        stage_record *r = &log->s[log->current];
        r->seconds += t - r->last;
        r->last = t;
        r->hwm_kb = status_kb("VmHWM:");
        return 0;
    }
    int i = 0;
    while (i < log->n && strcmp(log->s[i].name, name) != 0)
        i++;
    if (i == log->n) {
        if (log->n == MAX_STAGES)
            return 0;
        snprintf(log->s[i].name, sizeof log->s[i].name, "%s", name);
        log->n++;
    }
    log->current = i;
    log->s[i].last = t;
    log->s[i].hwm_kb = status_kb("VmHWM:");
    return 0;
}

int main(int argc, char **argv)
{
    const char *path = NULL;
    double spacing = 0;
    int improve = 1, passes = -1;
    fm_lattice lattice = FM_LATTICE_HEXAGONAL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--spacing") == 0 && i + 1 < argc)
            spacing = atof(argv[++i]);
        else if (strcmp(argv[i], "--improve") == 0 && i + 1 < argc)
            improve = atoi(argv[++i]);
        else if (strcmp(argv[i], "--passes") == 0 && i + 1 < argc)
            passes = atoi(argv[++i]);
        else if (strcmp(argv[i], "--lattice") == 0 && i + 1 < argc) {
            const char *l = argv[++i];
            if (strcmp(l, "hexagonal") == 0)
                lattice = FM_LATTICE_HEXAGONAL;
            else if (strcmp(l, "cubic") == 0)
                lattice = FM_LATTICE_CUBIC;
            else if (strcmp(l, "adaptive") == 0)
                lattice = FM_LATTICE_ADAPTIVE;
            else {
                fprintf(stderr, "bench_scale: unknown lattice %s\n", l);
                return 2;
            }
        } else if (argv[i][0] != '-' && !path)
            path = argv[i];
        else {
            fprintf(stderr, "usage: bench_scale MODEL.vtp --spacing REL [--lattice hexagonal|cubic|adaptive]"
                            " [--improve 0|1] [--passes N]\n");
            return 2;
        }
    }
    if (!path || spacing <= 0) {
        fprintf(stderr, "bench_scale: a model and --spacing > 0 are required\n");
        return 2;
    }

    char err[512];
    fm_model *model = NULL;
    if (read_fragment_vtp(path, &model, err, sizeof err) != 0) {
        fprintf(stderr, "bench_scale: %s\n", err);
        return 1;
    }
    long hwm_model = status_kb("VmHWM:");

    fm_options o;
    fm_options_default(&o);
    o.lattice = lattice;
    o.spacing = 0;
    o.relative_spacing = spacing;
    o.improve = improve;
    if (passes >= 0)
        o.improve_passes = passes;
    progress_log log;
    memset(&log, 0, sizeof log);
    log.current = -1;
    o.progress = on_progress;
    o.progress_user = &log;

    fm_mesh *mesh = NULL;
    fm_error e;
    double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID);
    fm_status st = fm_mesh_build(model, &o, &mesh, &e);
    double wall = now(CLOCK_MONOTONIC) - w0, cpu = now(CLOCK_PROCESS_CPUTIME_ID) - c0;
    if (st != FM_OK) {
        fprintf(stderr, "bench_scale: fm_mesh_build: %s: %s\n", fm_status_name(st), e.message);
        fm_model_free(model);
        return 1;
    }
    long hwm_build = status_kb("VmHWM:"), rss_result = status_kb("VmRSS:");
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);

    fm_statistics s;
    fm_mesh_statistics(mesh, &s);
    const double tets = (double)s.tets;
    printf("model: %s\n", path);
    printf("lattice: %s\n", lattice == FM_LATTICE_CUBIC      ? "cubic"
                             : lattice == FM_LATTICE_ADAPTIVE ? "adaptive"
                                                              : "hexagonal");
    printf("relative spacing: %.6g\n", spacing);
    printf("improve: %d passes %d\n", improve, o.improve_passes);
    printf("points: %lld\n", (long long)s.points);
    printf("tets: %lld\n", (long long)s.tets);
    printf("constrained triangles: %lld\n", (long long)s.constrained_triangles);
    printf("lattice inserted: %lld of %lld proposed\n", (long long)s.lattice_inserted,
           (long long)s.lattice_proposed);
    printf("bad tets: %lld before, %lld after, %lld forced\n", (long long)s.bad_before,
           (long long)s.bad_after, (long long)s.bad_forced);
    printf("seconds validate: %.3f\n", s.seconds_validate);
    printf("seconds lattice: %.3f\n", s.seconds_lattice);
    printf("seconds delaunay: %.3f\n", s.seconds_delaunay);
    printf("seconds edges: %.3f\n", s.seconds_edges);
    printf("seconds faces: %.3f\n", s.seconds_faces);
    printf("seconds classify: %.3f\n", s.seconds_classify);
    printf("seconds improve: %.3f\n", s.seconds_improve);
    printf("seconds total: %.3f\n", s.seconds_total);
    printf("seconds wall: %.3f\n", wall);
    printf("seconds cpu: %.3f\n", cpu);
    printf("tets per second: %.0f\n", tets / wall);
    printf("peak rss kB after reading: %ld\n", hwm_model);
    printf("peak rss kB: %ld\n", hwm_build);
    printf("ru_maxrss kB: %ld\n", ru.ru_maxrss);
    printf("rss kB holding the result: %ld\n", rss_result);
    printf("bytes per tet: %.1f\n", 1024.0 * (double)hwm_build / tets);
    printf("bytes per tet above the model: %.1f\n", 1024.0 * (double)(hwm_build - hwm_model) / tets);
    long prev = hwm_model;
    for (int i = 0; i < log.n; i++) {
        printf("stage %s: %.3f s between its progress calls, peak rss kB %ld (+%ld)\n",
               log.s[i].name, log.s[i].seconds, log.s[i].hwm_kb, log.s[i].hwm_kb - prev);
        if (log.s[i].hwm_kb > prev)
            prev = log.s[i].hwm_kb;
    }
    fm_mesh_free(mesh);
    fm_model_free(model);
    return 0;
}
