/*
 * test_improve_memory_limit.c -- the memory limit of fm_options reaches the improvement.
 *
 * For a shared model it finds by bisection the smallest limit under which the mesh builds
 * without improvement (success is monotone in the limit: every stage fails only when an
 * allocation it checks would exceed it). The improvement works on the same kernel mesh
 * and adds its own per-vertex and per-slot arrays, so with improvement on, that same
 * limit must be refused with FM_ERR_MEMORY_LIMIT by the improvement (its message names
 * it), while a limit with room to spare (four times as large) must give the same mesh as no
 * limit at all.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fragmesh.h"
#include "reference.h"
#include "support_vtp_reader.h"

static fm_status build(const fm_model *model, int improve, uint64_t limit, fm_mesh **mesh,
                       fm_error *e)
{
    fm_options o;
    fm_options_default(&o);
    o.improve = improve;
    o.memory_limit = limit;
    *mesh = NULL;
    return fm_mesh_build(model, &o, mesh, e);
}

static void check_model(const char *name)
{
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_SHARED_DATA, name);
    fm_model *model = NULL;
    CHECK(read_fragment_vtp(path, &model, err, sizeof err) == 0);
    if (!model) {
        fprintf(stderr, "%s: %s\n", name, err);
        return;
    }
    fm_mesh *mesh = NULL;
    fm_error e;
    /* bisection: lo fails, hi succeeds without improvement */
    uint64_t lo = 1, hi = (uint64_t)1 << 40;
    CHECK(build(model, 0, hi, &mesh, &e) == FM_OK);
    fm_mesh_free(mesh);
    while (hi - lo > 1) {
        const uint64_t mid = lo + (hi - lo) / 2;
        const fm_status s = build(model, 0, mid, &mesh, &e);
        fm_mesh_free(mesh);
        CHECK(s == FM_OK || s == FM_ERR_MEMORY_LIMIT);
        if (s == FM_OK)
            hi = mid;
        else
            lo = mid;
    }
    const fm_status s = build(model, 1, hi, &mesh, &e);
    fm_mesh_free(mesh);
    CHECK(s == FM_ERR_MEMORY_LIMIT);
    CHECK(s != FM_ERR_MEMORY_LIMIT || strstr(e.message, "improv") != NULL);
    printf("%-12s smallest limit without improvement %llu bytes; with improvement: %s (%s)\n",
           name, (unsigned long long)hi, fm_status_name(s), s ? e.message : "");
    /* room to spare: the same mesh as without a limit */
    fm_mesh *a = NULL, *b = NULL;
    CHECK(build(model, 1, 0, &a, &e) == FM_OK);
    CHECK(build(model, 1, 4 * hi, &b, &e) == FM_OK);
    if (a && b) {
        CHECK(fm_mesh_num_points(a) == fm_mesh_num_points(b));
        CHECK(fm_mesh_num_tets(a) == fm_mesh_num_tets(b));
        if (fm_mesh_num_points(a) == fm_mesh_num_points(b) &&
            fm_mesh_num_tets(a) == fm_mesh_num_tets(b)) {
            CHECK(memcmp(fm_mesh_points(a), fm_mesh_points(b),
                         (size_t)fm_mesh_num_points(a) * 3 * sizeof(double)) == 0);
            CHECK(memcmp(fm_mesh_tets(a), fm_mesh_tets(b),
                         (size_t)fm_mesh_num_tets(a) * 4 * sizeof(int64_t)) == 0);
        }
    }
    fm_mesh_free(a);
    fm_mesh_free(b);
    fm_model_free(model);
}

int main(void)
{
    struct stat sb;
    if (stat(FRAGMESH_SHARED_DATA, &sb) != 0) {
        printf("test_improve_memory_limit: %s is absent: skipped\n", FRAGMESH_SHARED_DATA);
        return 77;
    }
    check_model("simple4");
    check_model("baffles");
    return ref_report("test_improve_memory_limit");
}
