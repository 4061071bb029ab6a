/*
 * test_fuzz_conformity.c -- every fuzz regression model that validates and meshes gets a
 * mesh that passes the independent checker, with the fuzzer's options and with mesh
 * improvement forced on.
 *
 * test_fuzz_regressions replays Testing/Fuzz/regressions/c_api through the harness's own
 * checks, which look only at indices, finiteness and input vertices: a mesh that lost a
 * constrained face passed them. Here each input is decoded twice -- by the harness's
 * decoder into the model and options, and independently by the documented layout
 * (fuzz_c_api_layout.h) into the checker's arrays -- and each mesh must pass
 * support_mesh_check.h: exact orientation, face sharing, every constrained triangle a tet
 * face, conformity of every input face, no mesh edge crossing an input face, region
 * volumes from the input surfaces (area allowance only for faces too thin for it).
 * Unlabelled models (no regions to check) and models that do not validate (their error is
 * test_fuzz_regressions' business) are listed and counted, not checked; at least one model
 * must be checked. c_api-improve-wall-in-cavity.bin (session 4) lost a face of a dangling
 * fragment to an improvement cavity that reached around the face's free edge.
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_c_api_decode.h"
#include "fuzz_c_api_layout.h"
#include "reference.h"

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int check_one(const char *name, const decoded *d, const fm_model *m,
                     const fm_options *options)
{
    fm_error e;
    fm_mesh *mesh = NULL;
    fm_status st = fm_mesh_build(m, options, &mesh, &e);
    if (st != FM_OK) { /* refusals are test_fuzz_regressions' and test_recovery_limits' */
        printf("%-48s improve %d: %s\n", name, options->improve, fm_status_name(st));
        return 0;
    }
    char report[4096];
    int failed = layout_mesh_failures(d, mesh, report, sizeof report);
    printf("%-48s improve %d: %lld tets, %s\n", name, options->improve,
           (long long)fm_mesh_num_tets(mesh), failed == 0 ? "checker passed" : "CHECKER FAILED");
    if (failed != 0)
        printf("%s", report);
    CHECK(failed == 0);
    fm_mesh_free(mesh);
    return 1;
}

int main(void)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/regressions/c_api", FRAGMESH_FUZZ_DIR);
    DIR *h = opendir(dir);
    CHECK(h != NULL);
    char *names[256];
    int n = 0;
    for (struct dirent *de; h && (de = readdir(h)) != NULL && n < 256;) {
        size_t len = strlen(de->d_name);
        if (len > 4 && strcmp(de->d_name + len - 4, ".bin") == 0) {
            names[n] = malloc(len + 1);
            CHECK(names[n] != NULL);
            if (names[n])
                memcpy(names[n++], de->d_name, len + 1);
        }
    }
    if (h)
        closedir(h);
    qsort(names, (size_t)n, sizeof *names, by_name);
    int checked = 0;
    for (int i = 0; i < n; i++) {
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        fuzz_model fm;
        static decoded d;
        fm_model *m = layout_load(path, &fm, &d);
        if (!m) {
            printf("%-48s not a model\n", names[i]);
            free(names[i]);
            continue;
        }
        CHECK(d.nv == fm.num_vertices && d.nf == fm.num_faces);
        fm_error e;
        if (d.unlabelled || fm_model_validate(m, &e) != FM_OK) {
            printf("%-48s %s: not checked\n", names[i],
                   d.unlabelled ? "unlabelled" : fm_status_name(e.status));
        } else {
            checked += check_one(names[i], &d, m, &fm.options);
            fm_options improved = fm.options;
            improved.improve = 1;
            if (!fm.options.improve)
                checked += check_one(names[i], &d, m, &improved);
        }
        fm_model_free(m);
        free(names[i]);
    }
    printf("%d meshes checked\n", checked);
    CHECK(checked >= 1);
    return ref_report("fuzz_conformity");
}
