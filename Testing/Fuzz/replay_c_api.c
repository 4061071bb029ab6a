/*
 * replay_c_api.c -- replays C API fuzz inputs without libFuzzer, through the decoder of the
 * harness (fuzz_c_api_decode.h), so that each is decoded exactly as when it was found, and
 * says what each does. Built by build_fuzz.sh (plain, and as replay_c_api_asan).
 * Testing/Core/test_fuzz_regressions.c includes this file as the ctest that replays
 * Testing/Fuzz/regressions/c_api (FRAGMESH_FUZZ_DIR is then an absolute path).
 *
 * For every file named on the command line (default: Testing/Fuzz/regressions/c_api):
 * fm_model_validate and fm_mesh_build return FM_OK or an error with a non-empty message and a
 * matching fm_error.status; a model that validates meshes (FM_ERR_RECOVERY_FAILED and
 * FM_ERR_INTERNAL are bugs by fragmesh.h's own words); a model that does not validate fails
 * to mesh with the same status; a mesh has its indices in range, finite points, the input
 * vertices first and unmoved, and a region >= 0 on every tet. Run under ASan (the asan step
 * of run_all_tests.sh) it also catches the memory errors the fuzzer found.
 * Usage: replay_c_api [FILE ...]   (exit 0 when every check held)
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_c_api_decode.h"

#ifndef FRAGMESH_FUZZ_DIR
#define FRAGMESH_FUZZ_DIR "Testing/Fuzz"
#endif
static long failures;
#define CHECK(cond)                                                                        \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            failures++;                                                                    \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);       \
        }                                                                                  \
    } while (0)

static int replay(const char *path)
{
    FILE *f = fopen(path, "rb");
    CHECK(f != NULL);
    if (!f)
        return 0;
    uint8_t buf[4096];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);

    fuzz_model fm;
    fm_model *m = NULL;
    CHECK(fuzz_decode(buf, n, &fm, &m) == 0);
    if (!m)
        return 0;
    fm_error ev, eb;
    memset(&ev, 0, sizeof ev);
    memset(&eb, 0, sizeof eb);
    fm_status sv = fm_model_validate(m, &ev);
    fm_mesh *mesh = NULL;
    fm_status sb = fm_mesh_build(m, &fm.options, &mesh, &eb);
    printf("%s: validate %s, build %s%s%s\n", path, fm_status_name(sv), fm_status_name(sb),
           sb != FM_OK ? ": " : "", sb != FM_OK ? eb.message : "");
    if (sv != FM_OK) {
        CHECK(ev.status == sv && ev.message[0] != '\0');
        CHECK(sb == sv);
    } else {
        CHECK(sb == FM_OK);
    }
    if (sb != FM_OK) {
        CHECK(eb.status == sb && eb.message[0] != '\0');
        CHECK(mesh == NULL);
    } else {
        const char *why = fuzz_check_mesh(&fm, mesh);
        if (why)
            fprintf(stderr, "%s: %s\n", path, why);
        CHECK(why == NULL);
    }
    fm_mesh_free(mesh);
    fm_model_free(m);
    return 1;
}

int main(int argc, char **argv)
{
    int replayed = 0;
    if (argc > 1) {
        for (int i = 1; i < argc; i++)
            replayed += replay(argv[i]);
    } else {
        const char *dir = FRAGMESH_FUZZ_DIR "/regressions/c_api";
        DIR *d = opendir(dir);
        CHECK(d != NULL);
        struct dirent *e;
        while (d && (e = readdir(d)) != NULL) {
            if (e->d_name[0] == '.')
                continue;
            char path[4096];
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            replayed += replay(path);
        }
        if (d)
            closedir(d);
    }
    /* an empty regression folder would make this test pass without testing anything */
    CHECK(replayed > 0);
    printf("replay_c_api: %d input(s), %ld failed check(s)\n", replayed, failures);
    return failures ? 1 : 0;
}
