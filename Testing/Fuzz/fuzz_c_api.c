/*
 * fuzz_c_api.c -- libFuzzer harness of the public C API: a small fragment model decoded
 * from the fuzz bytes (vertices on a small integer grid, so that coincident, collinear,
 * coplanar and cospherical configurations are frequent), run through fm_model_validate and
 * fm_mesh_build with small options (a lattice sometimes, improvement always on).
 *
 * What is checked, independently of the core's own checks:
 * - every call returns FM_OK or an error status in range with a non-empty message, and the
 *   fm_error's status is the returned one;
 * - fm_mesh_build fails with fm_model_validate's status whenever validation fails (the
 *   header says it validates the same way);
 * - on FM_OK: tet and triangle indices in range, finite points, the input vertices first and
 *   unchanged, every tet in a region >= 0, triangle faces in range, point kinds in range;
 * - on FM_OK for a labelled model: the independent checker of the core tests
 *   (Testing/Core/support_mesh_check.c, exact GMP predicates; the model decoded a second
 *   time by fuzz_c_api_layout.h) -- exact orientation, face sharing, every constrained
 *   triangle a tet face, conformity of every input face, no edge crossing an input face,
 *   region volumes from the input surfaces. Without it a mesh that lost a constrained face
 *   passed (regressions/README.md, c_api-improve-wall-in-cavity.bin);
 * - FM_ERR_RECOVERY_FAILED / FM_ERR_INTERNAL on a model that validates are bugs by the
 *   header's own words: abort when FRAGMESH_FUZZ_STRICT is set, else saved to
 *   $FRAGMESH_FUZZ_SAVE (when set) so they can be reported.
 * The decoder is shared with test_fuzz_regressions.c (fuzz_c_api_decode.h).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "fuzz_c_api_decode.h"
#include "fuzz_c_api_layout.h"

static void broken(const char *what, const fm_error *e)
{
    fprintf(stderr, "fuzz invariant broken: %s (%s)\n", what, e ? e->message : "");
    abort();
}

static void save_suspect(const uint8_t *data, size_t size, fm_status st)
{
    if (getenv("FRAGMESH_FUZZ_STRICT"))
        broken("a model that validates failed to mesh", NULL);
    const char *dir = getenv("FRAGMESH_FUZZ_SAVE");
    if (!dir)
        return;
    /* FNV-1a of the input names the file, so a suspect is saved once */
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < size; i++)
        h = (h ^ data[i]) * 1099511628211ull;
    char path[4096];
    snprintf(path, sizeof path, "%s/status%d-%016llx.bin", dir, (int)st, (unsigned long long)h);
    FILE *f = fopen(path, "wb");
    if (f) {
        fwrite(data, 1, size, f);
        fclose(f);
    }
}

static void check_error(fm_status st, const fm_error *e, const char *call)
{
    if (st == FM_OK)
        return;
    if ((int)st < 0 || st >= FM_STATUS_COUNT)
        broken(call, e);
    if (e->status != st)
        broken("fm_error.status differs from the returned status", e);
    if (e->message[0] == '\0')
        broken("an error without a message", e);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_model fm;
    fm_model *m = NULL;
    if (fuzz_decode(data, size, &fm, &m) != 0)
        return 0;

    fm_error ev, eb;
    fm_status sv = fm_model_validate(m, &ev);
    check_error(sv, &ev, "fm_model_validate");

    fm_mesh *mesh = NULL;
    fm_status sb = fm_mesh_build(m, &fm.options, &mesh, &eb);
    check_error(sb, &eb, "fm_mesh_build");
    if (sv != FM_OK && sb != sv)
        broken("fm_mesh_build and fm_model_validate disagree", &eb);
    if (sb != FM_OK && mesh)
        broken("a failed build returned a mesh", &eb);
    if (sv == FM_OK && (sb == FM_ERR_RECOVERY_FAILED || sb == FM_ERR_INTERNAL))
        save_suspect(data, size, sb);

    if (sb == FM_OK) {
        const char *why = fuzz_check_mesh(&fm, mesh);
        if (why)
            broken(why, NULL);
        static decoded d; /* large: not on libFuzzer's stack */
        decode_layout(data, size, &d);
        if (!d.unlabelled) {
            static char report[8192];
            if (layout_mesh_failures(&d, mesh, report, sizeof report) > 0) {
                fprintf(stderr, "%s", report);
                broken("the independent checker failed on the mesh", NULL);
            }
        }
        fm_mesh_free(mesh);
    }
    fm_model_free(m);
    return 0;
}
