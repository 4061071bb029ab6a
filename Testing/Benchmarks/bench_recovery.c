/*
 * bench_recovery.c -- times the constrained mesher (fm_mesh_build with no lattice and no
 * improvement, the rest as fm_options_default) on one fragment model, and writes the
 * same model as a TetGen .smesh so that `tetgen -pMA` can mesh the very same input.
 *
 *   bench_recovery MODEL.vtp [--smesh OUT.smesh] [--repeat N]
 *
 * Prints "key: value" lines (parsed by bench_recovery.sh): the counts of the model and of
 * the mesh, the Steiner points per kind, the local re-triangulation operator counters
 * ("local retriangulation: ..."), the exact-predicate counters, each region's
 * volume in our mesh, and per stage the median and the minimum over the N runs of the
 * seconds the core reports (fm_statistics, wall clock), plus the process CPU seconds of
 * the whole fm_mesh_build call ("seconds cpu").
 *
 * The .smesh holds the model's vertices (1-based), every input face as one facet polygon
 * with boundary marker FragmentId + 1, no holes, and one region point per region with
 * attribute region id + 1. The region point is the centroid of the largest-volume tet of
 * that region in OUR mesh: a centroid lies strictly inside its tet, and the tet lies inside
 * its region, so the point is strictly inside the region whatever tetgen's mesh is.
 *
 * Exit status: 0; 2 for bad usage; 1 when the file cannot be read, the core refuses the
 * model (its message is printed) or the .smesh cannot be written.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fragmesh.h"

/* ------------------------------------------------------------------------------------
 * Reading the model. The project's reader hands out an fm_model only, and the model has
 * no public face accessors, but the .smesh needs the faces. So the reader's source is
 * compiled here once more with the four model-building calls redirected into a tee that
 * builds the real model and also records the arrays (one parse, no second reader).
 * ---------------------------------------------------------------------------------- */
typedef struct bench_tee {
    fm_model *real;
    double *xyz;
    int64_t nv;
    int64_t *offs, *fv; /* face f has vertices fv[offs[f] .. offs[f+1]) */
    int32_t *frag;
    int64_t nf, cap_f, nfv, cap_fv;
} bench_tee;

static fm_status tee_create(fm_model **out)
{
    bench_tee *t = calloc(1, sizeof *t);
    *out = (fm_model *)t;
    if (!t)
        return FM_ERR_MEMORY;
    t->offs = calloc(1, sizeof(int64_t));
    if (!t->offs)
        return FM_ERR_MEMORY;
    return fm_model_create(&t->real);
}

static void tee_release_arrays(bench_tee *t)
{
    free(t->xyz);
    free(t->offs);
    free(t->fv);
    free(t->frag);
    free(t);
}

static void tee_free(fm_model *m)
{
    bench_tee *t = (bench_tee *)m;
    if (!t)
        return;
    fm_model_free(t->real);
    tee_release_arrays(t);
}

static fm_status tee_add_vertices(fm_model *m, const double *xyz, int64_t n)
{
    bench_tee *t = (bench_tee *)m;
    double *p = realloc(t->xyz, (size_t)(t->nv + n) * 3 * sizeof(double));
    if (!p)
        return FM_ERR_MEMORY;
    t->xyz = p;
    memcpy(t->xyz + 3 * t->nv, xyz, (size_t)n * 3 * sizeof(double));
    t->nv += n;
    return fm_model_add_vertices(t->real, xyz, n);
}

static fm_status tee_add_face(fm_model *m, const int64_t *v, int count, int32_t fragment,
                              int32_t rp, int32_t rn)
{
    bench_tee *t = (bench_tee *)m;
    if (t->nf + 1 >= t->cap_f) {
        const int64_t cap = 2 * (t->nf + 1) + 16;
        int64_t *o = realloc(t->offs, (size_t)(cap + 1) * sizeof(int64_t));
        if (o)
            t->offs = o;
        int32_t *a = realloc(t->frag, (size_t)cap * sizeof(int32_t));
        if (a)
            t->frag = a;
        if (!o || !a)
            return FM_ERR_MEMORY;
        t->cap_f = cap;
    }
    if (t->nfv + count > t->cap_fv) {
        const int64_t cap = 2 * (t->nfv + count) + 16;
        int64_t *p = realloc(t->fv, (size_t)cap * sizeof(int64_t));
        if (!p)
            return FM_ERR_MEMORY;
        t->fv = p;
        t->cap_fv = cap;
    }
    memcpy(t->fv + t->nfv, v, (size_t)count * sizeof(int64_t));
    t->nfv += count;
    t->frag[t->nf] = fragment;
    t->offs[++t->nf] = t->nfv;
    return fm_model_add_face(t->real, v, count, fragment, rp, rn);
}

#define fm_model_create tee_create
#define fm_model_free tee_free
#define fm_model_add_vertices tee_add_vertices
#define fm_model_add_face tee_add_face
#define read_fragment_vtp read_fragment_vtp_tee
#include "support_vtp_reader.c"
#undef fm_model_create
#undef fm_model_free
#undef fm_model_add_vertices
#undef fm_model_add_face
#undef read_fragment_vtp

/* ------------------------------------------------------------------------------------
 * Statistics over the runs
 * ---------------------------------------------------------------------------------- */
/* The core's stage times are wall-clock (fm_seconds); STAGE_CPU is the process CPU time
 * of the whole fm_mesh_build call, the clock tetgen's own -V timings use, so that the two
 * can be compared on a loaded machine. */
enum { STAGE_VALIDATE, STAGE_DELAUNAY, STAGE_EDGES, STAGE_FACES, STAGE_CLASSIFY, STAGE_TOTAL,
       STAGE_CPU, STAGE_COUNT };
static const char *const stage_names[STAGE_COUNT] = {"validate", "delaunay", "edges", "faces",
                                                     "classify", "total", "cpu"};

static double cpu_seconds(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void stage_seconds(const fm_statistics *s, double out[STAGE_COUNT])
{
    out[STAGE_VALIDATE] = s->seconds_validate;
    out[STAGE_DELAUNAY] = s->seconds_delaunay;
    out[STAGE_EDGES] = s->seconds_edges;
    out[STAGE_FACES] = s->seconds_faces;
    out[STAGE_CLASSIFY] = s->seconds_classify;
    out[STAGE_TOTAL] = s->seconds_total;
    out[STAGE_CPU] = 0.0;
}

static int compare_doubles(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The median of v[0..n) (mean of the middle two when n is even); sorts v. */
static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, compare_doubles);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* ------------------------------------------------------------------------------------
 * Region points and volumes from our mesh
 * ---------------------------------------------------------------------------------- */
static double tet_volume(const double *p, const int64_t *t)
{
    const double *a = p + 3 * t[0], *b = p + 3 * t[1], *c = p + 3 * t[2], *d = p + 3 * t[3];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
            u[2] * (v[0] * w[1] - v[1] * w[0])) / 6.0;
}

typedef struct region_summary {
    int32_t count;      /* regions 0 .. count-1 */
    int64_t *best_tet;  /* the largest tet of each region, -1 when it has none */
    double *best_vol, *volume, *compensation; /* Kahan sums: many small terms */
} region_summary;

static int summarise_regions(const fm_mesh *mesh, region_summary *r)
{
    const int64_t nt = fm_mesh_num_tets(mesh);
    const int64_t *tets = fm_mesh_tets(mesh);
    const int32_t *reg = fm_mesh_tet_regions(mesh);
    const double *p = fm_mesh_points(mesh);
    int32_t maxr = -1;
    for (int64_t t = 0; t < nt; t++)
        if (reg[t] > maxr)
            maxr = reg[t];
    r->count = maxr + 1;
    const size_t n = (size_t)(r->count > 0 ? r->count : 1);
    r->best_tet = malloc(n * sizeof(int64_t));
    r->best_vol = calloc(n, sizeof(double));
    r->volume = calloc(n, sizeof(double));
    r->compensation = calloc(n, sizeof(double));
    if (!r->best_tet || !r->best_vol || !r->volume || !r->compensation)
        return -1;
    for (int32_t k = 0; k < r->count; k++)
        r->best_tet[k] = -1;
    for (int64_t t = 0; t < nt; t++) {
        const int32_t k = reg[t];
        if (k < 0)
            continue;
        const double v = tet_volume(p, tets + 4 * t);
        if (r->best_tet[k] < 0 || v > r->best_vol[k]) {
            r->best_tet[k] = t;
            r->best_vol[k] = v;
        }
        const double y = v - r->compensation[k];
        const double s = r->volume[k] + y;
        r->compensation[k] = (s - r->volume[k]) - y;
        r->volume[k] = s;
    }
    return 0;
}

static void region_summary_free(region_summary *r)
{
    free(r->best_tet);
    free(r->best_vol);
    free(r->volume);
    free(r->compensation);
}

/* ------------------------------------------------------------------------------------
 * The .smesh
 * ---------------------------------------------------------------------------------- */
static int write_smesh(const char *path, const bench_tee *model, const fm_mesh *mesh,
                       const region_summary *r)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "bench_recovery: cannot write %s: %s\n", path, strerror(errno));
        return -1;
    }
    fprintf(f, "# fragment model written by bench_recovery: facet marker = FragmentId + 1,\n"
               "# region attribute = region id + 1\n");
    fprintf(f, "%lld 3 0 0\n", (long long)model->nv);
    for (int64_t i = 0; i < model->nv; i++)
        fprintf(f, "%lld %.17g %.17g %.17g\n", (long long)(i + 1), model->xyz[3 * i],
                model->xyz[3 * i + 1], model->xyz[3 * i + 2]);
    fprintf(f, "%lld 1\n", (long long)model->nf);
    for (int64_t k = 0; k < model->nf; k++) {
        fprintf(f, "%lld", (long long)(model->offs[k + 1] - model->offs[k]));
        for (int64_t j = model->offs[k]; j < model->offs[k + 1]; j++)
            fprintf(f, " %lld", (long long)(model->fv[j] + 1));
        fprintf(f, " %d\n", (int)model->frag[k] + 1);
    }
    fprintf(f, "0\n");
    int32_t with_tets = 0;
    for (int32_t k = 0; k < r->count; k++)
        with_tets += r->best_tet[k] >= 0;
    fprintf(f, "%d\n", (int)with_tets);
    const double *p = fm_mesh_points(mesh);
    const int64_t *tets = fm_mesh_tets(mesh);
    for (int32_t k = 0, line = 1; k < r->count; k++) {
        if (r->best_tet[k] < 0)
            continue;
        const int64_t *t = tets + 4 * r->best_tet[k];
        double c[3];
        for (int d = 0; d < 3; d++)
            c[d] = 0.25 * (p[3 * t[0] + d] + p[3 * t[1] + d] + p[3 * t[2] + d] + p[3 * t[3] + d]);
        /* region number, point, attribute, volume bound (-1: none; -a is not used) */
        fprintf(f, "%d %.17g %.17g %.17g %d -1\n", (int)line++, c[0], c[1], c[2], (int)k + 1);
    }
    if (fclose(f) != 0) {
        fprintf(stderr, "bench_recovery: cannot write %s\n", path);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------------------------ */
static int usage(void)
{
    fprintf(stderr, "usage: bench_recovery MODEL.vtp [--smesh OUT.smesh] [--repeat N]\n");
    return 2;
}

int main(int argc, char **argv)
{
    const char *input = NULL, *smesh = NULL;
    int repeat = 1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--smesh") && i + 1 < argc)
            smesh = argv[++i];
        else if (!strcmp(argv[i], "--repeat") && i + 1 < argc) {
            char *end;
            const long n = strtol(argv[++i], &end, 10);
            if (*end || n < 1 || n > 1000)
                return usage();
            repeat = (int)n;
        } else if (argv[i][0] == '-' || input)
            return usage();
        else
            input = argv[i];
    }
    if (!input)
        return usage();

    char err[1024];
    fm_model *handle = NULL;
    if (read_fragment_vtp_tee(input, &handle, err, sizeof err) != 0) {
        fprintf(stderr, "bench_recovery: %s\n", err);
        return 1;
    }
    bench_tee *model = (bench_tee *)handle;

    fm_options options;
    fm_options_default(&options);
    options.lattice = FM_LATTICE_NONE; /* the defaults have a lattice and the improvement */
    options.improve = 0;
    double(*seconds)[STAGE_COUNT] = calloc((size_t)repeat, sizeof *seconds);
    fm_mesh *mesh = NULL;
    fm_statistics stats;
    int rc = 0;
    for (int run = 0; run < repeat && seconds; run++) {
        fm_mesh_free(mesh);
        mesh = NULL;
        fm_error error;
        const double cpu0 = cpu_seconds();
        const fm_status status = fm_mesh_build(model->real, &options, &mesh, &error);
        const double cpu1 = cpu_seconds();
        if (status != FM_OK) {
            fprintf(stderr, "bench_recovery: %s: %s: %s\n", input, fm_status_name(status),
                    error.message);
            rc = 1;
            break;
        }
        fm_mesh_statistics(mesh, &stats);
        stage_seconds(&stats, seconds[run]);
        seconds[run][STAGE_CPU] = cpu1 - cpu0;
    }
    if (!seconds) {
        fprintf(stderr, "bench_recovery: out of memory\n");
        rc = 1;
    }
    region_summary regions = {0};
    if (rc == 0 && summarise_regions(mesh, &regions) != 0) {
        fprintf(stderr, "bench_recovery: out of memory\n");
        rc = 1;
    }
    if (rc == 0) {
        printf("model: %s\n", input);
        printf("input vertices: %lld\ninput faces: %lld\nfragments: %lld\nregions: %lld\n",
               (long long)stats.input_vertices, (long long)stats.input_faces,
               (long long)stats.fragments, (long long)stats.regions);
        printf("points: %lld\ntets: %lld\nconstrained triangles: %lld\n",
               (long long)stats.points, (long long)stats.tets,
               (long long)stats.constrained_triangles);
        const int64_t steiner = stats.steiner[FM_POINT_EDGE] + stats.steiner[FM_POINT_FACE] +
                                stats.steiner[FM_POINT_VOLUME];
        printf("steiner edge: %lld\nsteiner face: %lld\nsteiner volume: %lld\n"
               "steiner lattice: %lld\nsteiner total: %lld\n",
               (long long)stats.steiner[FM_POINT_EDGE], (long long)stats.steiner[FM_POINT_FACE],
               (long long)stats.steiner[FM_POINT_VOLUME],
               (long long)stats.steiner[FM_POINT_LATTICE], (long long)steiner);
        const int64_t *ops = stats.local_recoveries;
        printf("local retriangulation: tet-tet %lld tet-pyramid %lld tet-prism %lld "
               "prism-prism %lld general %lld restarts %lld\n",
               (long long)ops[0], (long long)ops[1], (long long)ops[2], (long long)ops[3],
               (long long)ops[4], (long long)stats.local_restarts);
        const fm_predicate_counts *c = &stats.predicates;
        printf("orient3d calls: %llu exact %llu\ninsphere calls: %llu exact %llu\n"
               "other calls: %llu exact %llu\nperturbed: %llu\n",
               (unsigned long long)c->orient3d_calls, (unsigned long long)c->orient3d_exact,
               (unsigned long long)c->insphere_calls, (unsigned long long)c->insphere_exact,
               (unsigned long long)c->other_calls, (unsigned long long)c->other_exact,
               (unsigned long long)c->perturbed);
        for (int32_t k = 0; k < regions.count; k++)
            printf("region %d volume: %.17g\n", (int)k, regions.volume[k]);
        printf("runs: %d\n", repeat);
        for (int s = 0; s < STAGE_COUNT; s++) {
            double v[1000];
            for (int run = 0; run < repeat; run++)
                v[run] = seconds[run][s];
            const double med = median(v, repeat);
            printf("seconds %s: median %.6f min %.6f\n", stage_names[s], med, v[0]);
        }
        if (smesh) {
            if (write_smesh(smesh, model, mesh, &regions) != 0)
                rc = 1;
            else
                printf("smesh: %s\n", smesh);
        }
    }
    region_summary_free(&regions);
    fm_mesh_free(mesh);
    free(seconds);
    tee_free(handle);
    return rc;
}
