/* pending_recovery_shared_data.c -- the constrained mesher (fm_mesh_build, no lattice, no
 * improvement) on every model of FRAGMESH_SHARED_DATA (../shared/data; exit 77 when it is
 * absent). A model not marked bad must mesh and pass every property of the independent
 * checker (support_mesh_check.c), with the region volumes and the region count of its
 * JSON sidecar (to 1e-9 relative). A bad model must be refused with the status its
 * sidecar implies: an open region (closed: false) -> FM_ERR_OPEN_REGION, a
 * self-intersecting surface -> FM_ERR_INTERSECTING_FACES.
 * Prints per model the time, points, tets and Steiner points.
 * Named pending_ until the mesher lands; the lead renames it test_. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fragmesh.h"
#include "reference.h"
#include "support_mesh_check.h"

#ifndef FRAGMESH_SHARED_DATA
#define FRAGMESH_SHARED_DATA "../shared/data"
#endif

/* ------------------------------------------------------------------------------------
 * The model's raw arrays. The project's VTP reader (support_vtp_reader.c) hands out an
 * fm_model only, and the model has no public face accessors, so the checker could not see
 * the faces. Rather than write a second reader, its source is compiled here once more
 * with the four model-building calls redirected into a recorder of the arrays.
 * (When the reader offers the arrays itself, this block can go.)
 * ---------------------------------------------------------------------------------- */
typedef struct recorder {
    double *xyz;
    int64_t nv, cap_v;
    int64_t *offs, *fv;
    int32_t *frag, *rp, *rn;
    int64_t nf, cap_f, nfv, cap_fv;
} recorder;

static fm_status rec_create(fm_model **out)
{
    *out = (fm_model *)calloc(1, sizeof(recorder));
    recorder *r = (recorder *)*out;
    if (!r)
        return FM_ERR_MEMORY;
    r->offs = calloc(1, sizeof(int64_t));
    return r->offs ? FM_OK : FM_ERR_MEMORY;
}

static void rec_free(fm_model *m)
{
    recorder *r = (recorder *)m;
    if (!r)
        return;
    free(r->xyz);
    free(r->offs);
    free(r->fv);
    free(r->frag);
    free(r->rp);
    free(r->rn);
    free(r);
}

static fm_status rec_add_vertices(fm_model *m, const double *xyz, int64_t n)
{
    recorder *r = (recorder *)m;
    if (r->nv + n > r->cap_v) {
        const int64_t cap = 2 * (r->nv + n);
        double *p = realloc(r->xyz, (size_t)cap * 3 * sizeof(double));
        if (!p)
            return FM_ERR_MEMORY;
        r->xyz = p;
        r->cap_v = cap;
    }
    memcpy(r->xyz + 3 * r->nv, xyz, (size_t)n * 3 * sizeof(double));
    r->nv += n;
    return FM_OK;
}

static fm_status rec_add_face(fm_model *m, const int64_t *v, int count, int32_t fragment,
                              int32_t rp, int32_t rn)
{
    recorder *r = (recorder *)m;
    if (r->nf + 1 >= r->cap_f) {
        const int64_t cap = 2 * (r->nf + 1) + 16;
        int64_t *o = realloc(r->offs, (size_t)(cap + 1) * sizeof(int64_t));
        if (o)
            r->offs = o;
        int32_t *a = realloc(r->frag, (size_t)cap * sizeof(int32_t));
        if (a)
            r->frag = a;
        int32_t *b = realloc(r->rp, (size_t)cap * sizeof(int32_t));
        if (b)
            r->rp = b;
        int32_t *c = realloc(r->rn, (size_t)cap * sizeof(int32_t));
        if (c)
            r->rn = c;
        if (!o || !a || !b || !c)
            return FM_ERR_MEMORY;
        r->cap_f = cap;
    }
    if (r->nfv + count > r->cap_fv) {
        const int64_t cap = 2 * (r->nfv + count);
        int64_t *p = realloc(r->fv, (size_t)cap * sizeof(int64_t));
        if (!p)
            return FM_ERR_MEMORY;
        r->fv = p;
        r->cap_fv = cap;
    }
    memcpy(r->fv + r->nfv, v, (size_t)count * sizeof(int64_t));
    r->nfv += count;
    r->frag[r->nf] = fragment;
    r->rp[r->nf] = rp;
    r->rn[r->nf] = rn;
    r->offs[++r->nf] = r->nfv;
    return FM_OK;
}

#define fm_model_create rec_create
#define fm_model_free rec_free
#define fm_model_add_vertices rec_add_vertices
#define fm_model_add_face rec_add_face
#define read_fragment_vtp read_fragment_vtp_recorded
#include "support_vtp_reader.c"
#undef fm_model_create
#undef fm_model_free
#undef fm_model_add_vertices
#undef fm_model_add_face
#undef read_fragment_vtp

/* ------------------------------------------------------------------------------------
 * The sidecar (only the keys this test needs, found in the JSON text)
 * ---------------------------------------------------------------------------------- */
typedef struct sidecar {
    int bad, closed, self_intersecting, n_regions, n_volumes;
    double volumes[64];
} sidecar;

static char *slurp_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    const long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s)
        s[n] = 0;
    fclose(f);
    return s;
}

/* The text just after "key": (spaces skipped), or NULL. */
static const char *json_value(const char *text, const char *key)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\"", key);
    const char *p = strstr(text, pat);
    if (!p)
        return NULL;
    p = strchr(p + strlen(pat), ':');
    if (!p)
        return NULL;
    p++;
    while (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r')
        p++;
    return p;
}

static int read_sidecar(const char *path, sidecar *s)
{
    memset(s, 0, sizeof *s);
    char *t = slurp_text(path);
    if (!t)
        return -1;
    const char *v;
    int rc = -1;
    if (!(v = json_value(t, "kind")))
        goto done;
    s->bad = strncmp(v, "\"bad\"", 5) == 0;
    if (!(v = json_value(t, "closed")))
        goto done;
    s->closed = strncmp(v, "true", 4) == 0;
    if (!(v = json_value(t, "n_regions")))
        goto done;
    s->n_regions = atoi(v);
    const char *problems = json_value(t, "problems");
    if (problems) {
        const char *end = strchr(problems, ']');
        const char *hit = strstr(problems, "self-intersecting");
        s->self_intersecting = hit && (!end || hit < end);
    }
    if (!(v = json_value(t, "region_volumes")) || *v != '[')
        goto done;
    v++;
    while (s->n_volumes < 64) {
        char *e;
        const double x = strtod(v, &e);
        if (e == v)
            break;
        s->volumes[s->n_volumes++] = x;
        v = e;
        while (*v == ' ' || *v == '\n' || *v == ',' || *v == '\r' || *v == '\t')
            v++;
        if (*v == ']')
            break;
    }
    rc = s->n_volumes == s->n_regions ? 0 : -1;
done:
    free(t);
    return rc;
}

static int name_cmp(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* --lattice K (0 none, 1 cubic, 2 hexagonal, 3 adaptive): lattice points are inserted and
 * the same properties must hold (with every lattice point inside a region: a point in no
 * tet of the result would be an exterior point that was inserted). */
static int lattice_kind = FM_LATTICE_NONE;

static void check_lattice_points(const char *name, const fm_mesh *mesh)
{
    const int64_t np = fm_mesh_num_points(mesh), nt = fm_mesh_num_tets(mesh);
    const uint8_t *kind = fm_mesh_point_kinds(mesh);
    const int64_t *tets = fm_mesh_tets(mesh);
    char *used = calloc((size_t)(np ? np : 1), 1);
    for (int64_t i = 0; i < 4 * nt; i++)
        used[tets[i]] = 1;
    int64_t lattice = 0, unused = 0;
    for (int64_t v = 0; v < np; v++)
        if (kind[v] == FM_POINT_LATTICE) {
            lattice++;
            unused += !used[v];
        }
    if (unused)
        fprintf(stderr, "%s: %lld of %lld lattice points are in no tet (exterior)\n", name,
                (long long)unused, (long long)lattice);
    CHECK(unused == 0);
    CHECK(lattice > 0);
    free(used);
}

static void run_model(const char *dir, const char *name)
{
    char vtp[1024], json[1024], err[512];
    snprintf(vtp, sizeof vtp, "%s/%s.vtp", dir, name);
    snprintf(json, sizeof json, "%s/%s.json", dir, name);
    sidecar sc;
    if (read_sidecar(json, &sc) != 0) {
        fprintf(stderr, "%s: cannot read kind/closed/n_regions/region_volumes\n", json);
        CHECK(0);
        return;
    }
    fm_model *rm = NULL;
    if (read_fragment_vtp_recorded(vtp, &rm, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        CHECK(0);
        return;
    }
    recorder *r = (recorder *)rm;
    check_model cm = {r->nv, r->xyz, r->nf, r->offs, r->fv, r->frag, r->rp, r->rn};
    fm_model *m = NULL;
    CHECK(check_model_to_fm(&cm, &m) == FM_OK);
    if (!m) {
        rec_free(rm);
        return;
    }
    fm_options opt;
    fm_options_default(&opt);
    opt.lattice = (fm_lattice)lattice_kind;
    opt.improve = 0;
    fm_mesh *mesh = NULL;
    fm_error e;
    const double t0 = now();
    const fm_status st = fm_mesh_build(m, &opt, &mesh, &e);
    const double dt = now() - t0;
    fm_model_free(m);
    if (sc.bad) {
        const fm_status want = !sc.closed ? FM_ERR_OPEN_REGION
                               : sc.self_intersecting ? FM_ERR_INTERSECTING_FACES
                                                      : FM_OK;
        printf("%-26s bad: %s (%s) in %.3f s\n", name, fm_status_name(st),
               st == FM_OK ? "" : e.message, dt);
        CHECK(want != FM_OK); /* the sidecar says why it is bad */
        if (st != want)
            fprintf(stderr, "%s: expected %s, got %s\n", name, fm_status_name(want),
                    fm_status_name(st));
        CHECK(st == want);
        fm_mesh_free(mesh);
        rec_free(rm);
        return;
    }
    if (st != FM_OK) {
        fprintf(stderr, "%s: fm_mesh_build failed: %s: %s\n", name, fm_status_name(st), e.message);
        CHECK(st == FM_OK);
        rec_free(rm);
        return;
    }
    fm_statistics s;
    fm_mesh_statistics(mesh, &s);
    printf("%-26s %8.3f s  %8lld points  %9lld tets  %7lld Steiner (edge %lld, face %lld, "
           "volume %lld)\n", name, dt, (long long)fm_mesh_num_points(mesh),
           (long long)fm_mesh_num_tets(mesh), (long long)(fm_mesh_num_points(mesh) - r->nv),
           (long long)s.steiner[FM_POINT_EDGE], (long long)s.steiner[FM_POINT_FACE],
           (long long)s.steiner[FM_POINT_VOLUME]);
    fflush(stdout);
    char report[8192];
    const double c0 = now();
    const int nfail = check_constrained_mesh(&cm, mesh, sc.volumes, sc.n_regions, NULL, report,
                                             sizeof report);
    printf("%-26s checked in %.2f s: %s", "", now() - c0,
           nfail == 0 ? "all properties hold\n" : "\n");
    if (nfail != 0)
        fprintf(stderr, "%s:\n%s", name, report);
    CHECK(nfail == 0);
    if (mesh && lattice_kind != FM_LATTICE_NONE)
        check_lattice_points(name, mesh);
    fm_mesh_free(mesh);
    rec_free(rm);
}

int main(int argc, char **argv)
{
    const char *dir = FRAGMESH_SHARED_DATA;
    DIR *d = opendir(dir);
    if (!d) {
        printf("skipped: the shared data folder %s is absent\n", dir);
        return 77;
    }
    char *names[256];
    int n = 0;
    struct dirent *ent;
    while ((ent = readdir(d)) && n < 256) {
        const size_t l = strlen(ent->d_name);
        if (l > 4 && strcmp(ent->d_name + l - 4, ".vtp") == 0) {
            names[n] = malloc(l - 3);
            memcpy(names[n], ent->d_name, l - 4);
            names[n][l - 4] = 0;
            n++;
        }
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], name_cmp);
    CHECK(n > 0);
    int first = 1;
    if (argc > 2 && strcmp(argv[1], "--lattice") == 0) {
        lattice_kind = atoi(argv[2]);
        first = 3;
    }
    for (int i = 0; i < n; i++) {
        /* optional arguments: only the models named */
        int wanted = argc <= first;
        for (int a = first; a < argc; a++)
            wanted |= strcmp(argv[a], names[i]) == 0;
        if (wanted)
            run_model(dir, names[i]);
        free(names[i]);
    }
    return ref_report("recovery_shared_data");
}
