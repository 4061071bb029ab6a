/*
 * bench_parts.c -- a build in parts, run part after part on one machine, with the
 * figures of the distributed run it stands for (bench_parts.sh drives it).
 *
 *   bench_parts MODEL.vtp|grid:N --parts K [--lattice none|cubic|hexagonal|adaptive]
 *               [--spacing REL] [--improve 0|1] [--threads N] [--guard G] [--single 0|1]
 *
 * grid:N is the unit cube cut into N x N x N cells, one region each (conforming square
 * faces between them): a model with as many regions as 16 or 64 parts need, which no
 * shared model has.
 * The model's regions go to K parts in contiguous groups (region r to part r * K / R:
 * groups of neighbouring ids, which in the layered models are neighbouring layers); with
 * fewer regions than parts only R parts are made (the rest would need cut surfaces, which
 * the core does not make). The interface stage runs in this process; every part and the
 * one-process build (fm_mesh_build, same options) run each in a child process (fork), so
 * that each one's peak resident memory (ru_maxrss of the child, which counts the model and
 * the interfaces it inherits, as a rank would hold them) is its own. Times are CPU seconds
 * of the building thread (this machine's cores are shared). Prints one line per part and
 * a summary: critical path = interface stage + slowest part; expected speedup on P ranks
 * = one-process time / (interface + the largest sum of part times on one rank, parts
 * dealt to the ranks greedily, largest first); efficiency = speedup / P, and the same
 * with the work in parts (interface + every part) in place of the one-process time,
 * which tells the load balance and the serial interface stage apart from the parts doing
 * less (or more) work than the one-process build.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fragmesh.h"
#include "support_vtp_reader.h"

static double cpu_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef struct run_figures {
    int status;          /* fm_status */
    double cpu;          /* seconds */
    long max_rss_kb;
    int64_t tets, points, shared, bad, protected_edges;
    double seconds_improve, seconds_recovery;  /* the core's wall seconds of the stages */
    int attempts;
    char message[FM_ERROR_MESSAGE_SIZE];
} run_figures;

/* Runs one build (part >= 0, or the one-process build for part -1) in a child and
 * returns its figures through a pipe. */
static run_figures run_child(const fm_model *model, const fm_interfaces *ifc, int32_t part,
                             const fm_options *o)
{
    run_figures f;
    memset(&f, 0, sizeof f);
    int fd[2];
    if (pipe(fd) != 0) {
        f.status = FM_ERR_INTERNAL;
        return f;
    }
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        fm_mesh *m = NULL;
        fm_error e;
        const double c0 = cpu_seconds();
        fm_part_report rep;
        memset(&rep, 0, sizeof rep);
        f.status = part >= 0 ? fm_part_build(ifc, part, o, &rep, &m, &e)
                             : fm_mesh_build(model, o, &m, &e);
        f.cpu = cpu_seconds() - c0;
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        f.max_rss_kb = ru.ru_maxrss;
        f.attempts = rep.attempts;
        f.protected_edges = rep.protected_edges;
        if (f.status == FM_OK) {
            fm_statistics st;
            fm_mesh_statistics(m, &st);
            f.tets = st.tets;
            f.points = st.points;
            f.bad = st.bad_after;
            f.seconds_improve = st.seconds_improve;
            f.seconds_recovery = st.seconds_edges + st.seconds_faces;
            f.shared = part >= 0 ? fm_part_num_shared_points(ifc, part) : 0;
        } else {
            snprintf(f.message, sizeof f.message, "%s", e.message);
        }
        fm_mesh_free(m);
        if (write(fd[1], &f, sizeof f) != (ssize_t)sizeof f)
            _exit(2);
        _exit(0);
    }
    close(fd[1]);
    if (pid < 0 || read(fd[0], &f, sizeof f) != (ssize_t)sizeof f)
        f.status = FM_ERR_INTERNAL;
    close(fd[0]);
    if (pid > 0)
        waitpid(pid, NULL, 0);
    return f;
}

/* The unit cube in n^3 cubic regions: region (i, j, k) = i + n (j + n k). */
static fm_model *grid_model(int n)
{
    fm_model *m = NULL;
    if (fm_model_create(&m) != FM_OK)
        return NULL;
    const int q = n + 1;
    for (int k = 0; k <= n; k++)
        for (int j = 0; j <= n; j++)
            for (int i = 0; i <= n; i++) {
                const double x[3] = {(double)i / n, (double)j / n, (double)k / n};
                fm_model_add_vertices(m, x, 1);
            }
#define V(i, j, k) ((int64_t)(i) + q * ((int64_t)(j) + q * (int64_t)(k)))
#define R(i, j, k) ((i) < 0 || (j) < 0 || (k) < 0 || (i) >= n || (j) >= n || (k) >= n         \
                        ? FM_EXTERIOR                                                       \
                        : (int32_t)((i) + n * ((j) + n * (k))))
    int32_t fragment = 0;
    for (int k = 0; k <= n; k++)
        for (int j = 0; j <= n; j++)
            for (int i = 0; i <= n; i++) {
                /* the faces at x = i, y = j, z = k with the cell after them positive */
                if (j < n && k < n) {
                    const int64_t f[4] = {V(i, j, k), V(i, j + 1, k), V(i, j + 1, k + 1),
                                          V(i, j, k + 1)};
                    fm_model_add_face(m, f, 4, fragment++, R(i, j, k), R(i - 1, j, k));
                }
                if (i < n && k < n) {
                    const int64_t f[4] = {V(i, j, k), V(i, j, k + 1), V(i + 1, j, k + 1),
                                          V(i + 1, j, k)};
                    fm_model_add_face(m, f, 4, fragment++, R(i, j, k), R(i, j - 1, k));
                }
                if (i < n && j < n) {
                    const int64_t f[4] = {V(i, j, k), V(i + 1, j, k), V(i + 1, j + 1, k),
                                          V(i, j + 1, k)};
                    fm_model_add_face(m, f, 4, fragment++, R(i, j, k), R(i, j, k - 1));
                }
            }
#undef V
#undef R
    return m;
}

static int by_time_desc(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x < y) - (x > y);
}

/* The longest rank when the part times go greedily, largest first, to the least loaded
 * of `ranks` ranks. */
static double longest_rank(const double *times, int n, int ranks)
{
    double *sorted = malloc((size_t)n * sizeof *sorted), *load = calloc((size_t)ranks, sizeof *load);
    memcpy(sorted, times, (size_t)n * sizeof *sorted);
    qsort(sorted, (size_t)n, sizeof *sorted, by_time_desc);
    for (int i = 0; i < n; i++) {
        int least = 0;
        for (int r = 1; r < ranks; r++)
            least = load[r] < load[least] ? r : least;
        load[least] += sorted[i];
    }
    double longest = 0;
    for (int r = 0; r < ranks; r++)
        longest = load[r] > longest ? load[r] : longest;
    free(sorted);
    free(load);
    return longest;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_parts MODEL.vtp --parts K [--lattice KIND] [--spacing REL] "
                        "[--improve 0|1] [--threads N] [--single 0|1]\n");
        return 2;
    }
    fm_options o;
    fm_options_default(&o);
    o.lattice = FM_LATTICE_HEXAGONAL;
    o.threads = 1;
    int parts = 16, single = 1;
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--parts"))
            parts = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--spacing"))
            o.relative_spacing = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--improve"))
            o.improve = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--threads"))
            o.threads = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--guard"))
            o.lattice_guard = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--single"))
            single = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--lattice")) {
            const char *k = argv[i + 1];
            o.lattice = !strcmp(k, "none")    ? FM_LATTICE_NONE
                        : !strcmp(k, "cubic") ? FM_LATTICE_CUBIC
                        : !strcmp(k, "adaptive") ? FM_LATTICE_ADAPTIVE
                                                 : FM_LATTICE_HEXAGONAL;
        } else {
            fprintf(stderr, "bench_parts: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    fm_model *model = NULL;
    char err[512] = "cannot make the grid model";
    if (!strncmp(argv[1], "grid:", 5) ? !(model = grid_model(atoi(argv[1] + 5)))
                                      : read_fragment_vtp(argv[1], &model, err, sizeof err) != 0) {
        fprintf(stderr, "bench_parts: %s: %s\n", argv[1], err);
        return 1;
    }
    /* the regions, from a mesh without lattice: the interface stage wants one part each */
    fm_options probe = o;
    probe.lattice = FM_LATTICE_NONE;
    probe.improve = 0;
    fm_mesh *pm = NULL;
    fm_error e;
    if (fm_mesh_build(model, &probe, &pm, &e) != FM_OK) {
        fprintf(stderr, "bench_parts: %s: %s\n", argv[1], e.message);
        return 1;
    }
    fm_statistics pst;
    fm_mesh_statistics(pm, &pst);
    fm_mesh_free(pm);
    const int32_t regions = (int32_t)pst.regions;
    const int made = parts < regions ? parts : regions;
    int32_t *part_of = malloc((size_t)regions * sizeof *part_of);
    for (int32_t r = 0; r < regions; r++)
        part_of[r] = (int32_t)((int64_t)r * made / regions);
    printf("model: %s  regions: %d  parts asked: %d  made: %d%s\n", argv[1], (int)regions,
           parts, made,
           made < parts ? "  (fewer regions than parts: the rest need cut surfaces, which "
                          "the core does not make)"
                        : "");
    fm_interfaces *ifc = NULL;
    const double c0 = cpu_seconds();
    fm_status s = fm_interfaces_build(model, &o, part_of, regions, &ifc, &e);
    const double t_ifc = cpu_seconds() - c0;
    if (s != FM_OK) {
        fprintf(stderr, "bench_parts: interface stage: %s: %s\n", fm_status_name(s), e.message);
        return 1;
    }
    printf("interface stage: %.3f s CPU, %lld points, %lld triangles, spacing %.6g\n", t_ifc,
           (long long)fm_interfaces_num_points(ifc), (long long)fm_interfaces_num_triangles(ifc),
           fm_interfaces_spacing(ifc));
    double *times = calloc((size_t)made, sizeof *times), slowest = 0;
    int64_t total_tets = 0, failed = 0;
    long peak = 0;
    for (int32_t p = 0; p < made; p++) {
        run_figures f = run_child(model, ifc, p, &o);
        times[p] = f.cpu;
        if (f.status != FM_OK) {
            failed++;
            printf("part %3d: FAILED after %d attempts (%s): %s\n", (int)p, f.attempts,
                   fm_status_name((fm_status)f.status), f.message);
            continue;
        }
        total_tets += f.tets;
        slowest = f.cpu > slowest ? f.cpu : slowest;
        peak = f.max_rss_kb > peak ? f.max_rss_kb : peak;
        printf("part %3d: %9.3f s CPU  peak %7.1f MB  tets %10lld  points %9lld  shared %8lld  "
               "bad %lld  attempts %d  protected edges %lld\n",
               (int)p, f.cpu, f.max_rss_kb / 1024.0, (long long)f.tets, (long long)f.points,
               (long long)f.shared, (long long)f.bad, f.attempts, (long long)f.protected_edges);
    }
    double sum = 0;
    for (int p = 0; p < made; p++)
        sum += times[p];
    printf("parts: %d built, %lld failed; %lld tets in all; sum of part times %.3f s; slowest "
           "%.3f s; largest peak %.1f MB\n",
           made - (int)failed, (long long)failed, (long long)total_tets, sum, slowest,
           peak / 1024.0);
    printf("critical path (interface stage + slowest part): %.3f s\n", t_ifc + slowest);
    if (single) {
        run_figures f = run_child(model, NULL, -1, &o);
        if (f.status != FM_OK) {
            printf("one-process build FAILED: %s\n", f.message);
        } else {
            printf("one-process build: %.3f s CPU (recovery %.3f s, improvement %.3f s wall)  "
                   "peak %.1f MB  tets %lld (parts/one = %.4f)\n",
                   f.cpu, f.seconds_recovery, f.seconds_improve, f.max_rss_kb / 1024.0,
                   (long long)f.tets, (double)total_tets / (double)f.tets);
            printf("work in parts: interface stage + all parts = %.3f s (%.2f x the one-process "
                   "build)\n", t_ifc + sum, (t_ifc + sum) / f.cpu);
            const int ranks[] = {made, 16, 64};
            for (int i = 0; i < 3; i++) {
                if (i > 0 && ranks[i] == made)
                    continue;
                const double path = t_ifc + longest_rank(times, made, ranks[i]);
                printf("expected on %2d ranks: %.3f s, speedup %.2f, efficiency %.3f (of the "
                       "work in parts: %.3f)\n",
                       ranks[i], path, f.cpu / path, f.cpu / path / ranks[i],
                       (t_ifc + sum) / path / ranks[i]);
            }
        }
    }
    free(times);
    free(part_of);
    fm_interfaces_free(ifc);
    fm_model_free(model);
    return failed ? 1 : 0;
}
