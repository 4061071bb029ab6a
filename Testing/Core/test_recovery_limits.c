/*
 * test_recovery_limits.c -- the models recovery cannot mesh yet end with a clear error,
 * quickly, instead of refining up to the Steiner-point bound.
 *
 * The inputs are the fuzzer's finds kept in Testing/Fuzz/known (README there), decoded by the
 * harness's own decoder: a valid model (it validates) where two faces meet at a pinch 1e-300
 * wide, so that neither conforming refinement of the triangles that carry Steiner points
 * nor their local re-triangulation recovers them and the bound on recovery rounds ends it
 * (the sharp fold that used to be here now meshes by local re-triangulation and moved to
 * test_recovery_steiner_faces and the regressions), and one where two input edges nearly
 * touch (1e-300 apart beside unit-size features) and edge stitching reaches the split floor
 * (FM_MIN_SPLIT_RELATIVE), and one with two vertices 1e-300 apart, so that two input edges
 * from a common vertex to them are the same edge in double precision and the split point
 * of one rounds onto the other's (edges.c refuses it). Each must fail with FM_ERR_RECOVERY_FAILED, an error that names
 * an input face (the last one: an input vertex, an end of that edge) and whose message says
 * where, and leave no mesh. A hang would show as the ctest TIMEOUT; the run times are
 * printed, not asserted.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fuzz_c_api_decode.h"
#include "fuzz_c_api_layout.h"
#include "reference.h"

/* by_face: the error names an input face (face refinement gave up); else an input vertex, the
 * end of the input edge that could not be split (edge stitching reached the split floor). */
static void check_refused(const char *name, int by_face)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/known/%s", FRAGMESH_FUZZ_DIR, name);
    fuzz_model fm;
    fm_model *m = layout_load(path, &fm, NULL);
    CHECK(m != NULL);
    if (!m)
        return;
    fm_error e;
    CHECK(fm_model_validate(m, &e) == FM_OK); /* a valid model: the limit is ours */
    fm_mesh *mesh = NULL;
    clock_t c0 = clock();
    fm_status st = fm_mesh_build(m, &fm.options, &mesh, &e);
    double seconds = (double)(clock() - c0) / CLOCKS_PER_SEC;
    printf("%-26s %s in %.2f s: %s\n", name, fm_status_name(st), seconds, e.message);
    CHECK(st == FM_ERR_RECOVERY_FAILED);
    CHECK(e.status == st);
    CHECK(mesh == NULL);
    if (by_face) {
        CHECK(e.face >= 0 && e.face < fm.num_faces);
        CHECK(strstr(e.message, "face") != NULL && strstr(e.message, "(") != NULL);
    } else {
        CHECK(e.vertex >= 0 && e.vertex < fm.num_vertices);
        CHECK(strstr(e.message, "input edge") != NULL && strstr(e.message, "(") != NULL);
    }
    fm_mesh_free(mesh);
    fm_model_free(m);
}

int main(void)
{
    check_refused("c_api_pinch_1e-300.bin", 1);
    check_refused("c_api_near_edge_1e-300.bin", 0);
    check_refused("c_api_twin_edges_1e-300.bin", 0);
    return ref_report("recovery_limits");
}
