/*
 * test_model_shared_data.c -- fm_model_validate on the real models of ../shared/data.
 *
 * Every model whose name does not start with "bad_" must validate; every "bad_" model
 * must be refused with the status its JSON sidecar's "problems" list describes (an open
 * surface -> FM_ERR_OPEN_REGION, a self-intersecting one -> FM_ERR_INTERSECTING_FACES),
 * and the sidecar's "closed" flag must agree. Prints the validation time of each model.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common.h"
#include "fragmesh.h"
#include "reference.h"
#include "support_vtp_reader.h"

static char *read_text(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return NULL;
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, fp) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s)
        s[n] = '\0';
    fclose(fp);
    return s;
}

/* The status the sidecar's "problems" list describes, or FM_OK when it names none we
 * know. Also returns the "closed" flag (-1 when absent). */
static fm_status expected_from_sidecar(const char *json, int *closed)
{
    *closed = -1;
    const char *c = strstr(json, "\"closed\"");
    if (c) {
        c = strchr(c, ':');
        while (c && (*c == ':' || *c == ' '))
            c++;
        if (c)
            *closed = strncmp(c, "true", 4) == 0 ? 1 : (strncmp(c, "false", 5) == 0 ? 0 : -1);
    }
    const char *p = strstr(json, "\"problems\"");
    if (!p)
        return FM_OK;
    const char *b = strchr(p, '['), *e = b ? strchr(b, ']') : NULL;
    if (!b || !e)
        return FM_OK;
    /* An open surface is the first thing the validator meets of these two (closure is
     * checked after intersections, but an open model here has no intersection). */
    for (const char *s = b; s < e; s++) {
        if (!strncmp(s, "open:", 5))
            return FM_ERR_OPEN_REGION;
    }
    for (const char *s = b; s < e; s++) {
        if (!strncmp(s, "self-intersecting", 17))
            return FM_ERR_INTERSECTING_FACES;
    }
    return FM_OK;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(void)
{
    const char *dir = FRAGMESH_SHARED_DATA;
    DIR *d = opendir(dir);
    if (!d) {
        printf("skipped: the shared data directory %s does not exist\n", dir);
        return 77;
    }
    char *names[256];
    int n = 0;
    struct dirent *de;
    while ((de = readdir(d)) && n < 256) {
        size_t l = strlen(de->d_name);
        if (l > 4 && !strcmp(de->d_name + l - 4, ".vtp"))
            names[n++] = strdup(de->d_name);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof *names, cmp_str);
    CHECK(n >= 15); /* README.md lists 15 models */
    for (int i = 0; i < n; i++) {
        char path[4096], err[512];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        fm_model *m = NULL;
        if (read_fragment_vtp(path, &m, err, sizeof err) != 0) {
            fprintf(stderr, "cannot read %s: %s\n", path, err);
            CHECK(0);
            free(names[i]);
            continue;
        }
        fm_error e;
        const double t0 = fm_seconds();
        const clock_t c0 = clock();
        fm_status st = fm_model_validate(m, &e);
        const clock_t c1 = clock();
        const double t1 = fm_seconds();
        const int bad = !strncmp(names[i], "bad_", 4);
        printf("%-28s %7lld faces %7lld vertices  validate %7.4f s (%7.4f s CPU) -> %s\n",
               names[i], (long long)fm_model_num_faces(m), (long long)fm_model_num_vertices(m),
               t1 - t0, (double)(c1 - c0) / CLOCKS_PER_SEC, fm_status_name(st));
        if (st != FM_OK)
            printf("    %s\n", e.message);
        if (!bad) {
            CHECK(st == FM_OK);
        } else {
            char jpath[4096];
            snprintf(jpath, sizeof jpath, "%s/%.*s.json", dir, (int)(strlen(names[i]) - 4),
                     names[i]);
            char *json = read_text(jpath);
            CHECK(json != NULL);
            if (json) {
                int closed;
                fm_status want = expected_from_sidecar(json, &closed);
                CHECK(want != FM_OK); /* the sidecar must name a problem we can check */
                CHECK(st == want);
                /* The sidecar's closure flag agrees with what the validator found. */
                CHECK(closed == (want == FM_ERR_OPEN_REGION ? 0 : 1));
                if (st == FM_ERR_OPEN_REGION)
                    CHECK(e.region == 0 && e.face >= 0 && e.vertex >= 0);
                if (st == FM_ERR_INTERSECTING_FACES)
                    CHECK(e.face >= 0 && e.other_face >= 0 && e.face < fm_model_num_faces(m) &&
                          e.other_face < fm_model_num_faces(m));
                printf("    sidecar expects: %s\n", fm_status_name(want));
                free(json);
            }
        }
        fm_model_free(m);
        free(names[i]);
    }
    return ref_report("test_model_shared_data");
}
