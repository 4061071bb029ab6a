/*
 * test_recovery_steiner_faces.c -- input triangles that carry Steiner points (on their
 * edges from edge stitching, or inside from refinement) recovered by local
 * re-triangulation.
 *
 * The models are fuzz finds (Testing/Fuzz/regressions/c_api, README there): valid models
 * with small integer coordinates where two faces meet at a very sharp dihedral angle
 * along an edge that has to be split, so that conforming refinement of the two faces
 * never converged (FM_ERR_RECOVERY_FAILED after the bound on recovery rounds). Each one
 * is decoded by the harness's own decoder (fuzz_c_api_decode.h) into the model and the
 * options the fuzzer used; the test decodes the same bytes once more by the documented
 * layout (below) into the arrays of the independent checker. For each model it asserts:
 *   - the new path is used: the recovery stage run alone as the pipeline runs it (no
 *     lattice), through the internal recovery API, ends with every input triangle tiled
 *     and its internal counter (FM_RETRI_STEINER; fm_statistics has no field for it)
 *     says that a triangle with Steiner points was re-triangulated, in every model but
 *     at most one (where edge stitching's split points leave the folded faces Delaunay,
 *     they need no re-triangulation: sharp-fold does, with 5 edge points);
 *   - the model validates and meshes (fm_mesh_build), with the encoded options and again
 *     without lattice and improvement (the run above), and the statistics of the run
 *     without lattice count a local recovery where the recovery alone used one (with a
 *     cubic or hexagonal lattice the boundary sizing splits the folded faces before
 *     recovery, which may then need none);
 *   - the independent checker (support_mesh_check.h) passes on both meshes: exact
 *     orientation, face sharing, every constrained triangle a tet face, conformity of
 *     every input face (on its plane, inside it, areas), no mesh edge crossing an input
 *     face, region volumes equal to the model's own (divergence theorem, computed by the
 *     checker from the input faces). The one allowance: the area test on faces too thin
 *     for it (sliver_faces below; one face of one model).
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_c_api_decode.h"
#include "fuzz_c_api_layout.h"
#include "kernel/delaunay.h"
#include "model/model.h"
#include "recover/cover.h"
#include "reference.h"
#include "support_mesh_check.h"

/* The recovery stage alone (fm_recover, the entry point the pipeline calls) without
 * lattice points, on the Delaunay mesh of the model's vertices: returns how many input
 * triangles with Steiner points local re-triangulation recovered (its internal counter),
 * or -1 when recovery failed; *covered receives whether every input triangle ended tiled
 * by mesh triangles. */
static int64_t recover_only(const fm_model *model, const double *xyz, int64_t nv,
                            uint64_t seed, int *covered)
{
    fm_error e;
    fm_tetmesh mesh;
    fm_tetmesh_init(&mesh);
    fm_dt dt;
    fm_dt_init(&dt, &mesh);
    fm_model_triangles tris = {0};
    fm_constraints con;
    memset(&con, 0, sizeof con);
    fm_recovery rec;
    memset(&rec, 0, sizeof rec);
    int32_t *dup = malloc((size_t)nv * sizeof *dup);
    int64_t result = -1;
    *covered = 0;
    fm_status s = dup ? fm_model_triangulate(model, &mesh.pred, &tris, &e) : FM_ERR_MEMORY;
    if (s == FM_OK)
        s = fm_tetmesh_reserve(&mesh, 2 * nv + 64, 7 * nv + 64, &e);
    if (s == FM_OK) {
        memcpy(mesh.xyz, xyz, (size_t)nv * 3 * sizeof *xyz);
        mesh.num_vertices = nv;
        s = fm_dt_build(&dt, nv, seed, 0, NULL, NULL, dup, &e);
    }
    if (s == FM_OK)
        s = fm_constraints_init(&con, tris.count, tris.vertices, tris.face, nv, &e);
    if (s == FM_OK) {
        fm_recovery_init(&rec, &mesh, &dt, &con);
        if (fm_recover(&rec, NULL, NULL, &e) == FM_OK)
            result = rec.retri_stats[FM_RETRI_STEINER];
    }
    if (result >= 0) {
        int64_t *cover = NULL, cap = 0;
        *covered = 1;
        for (int64_t t = 0; t < con.num_triangles && *covered; t++)
            *covered = fm_triangle_cover(&rec, t, &cover, &cap) >= 1;
        free(cover);
    }
    free(dup);
    fm_recovery_free(&rec);
    fm_constraints_clear(&con);
    fm_model_triangles_free(&tris);
    fm_dt_clear(&dt);
    fm_tetmesh_clear(&mesh);
    return result;
}

static void check_build(const char *name, const decoded *d, const fm_model *m,
                        const fm_options *options, int needs_local);

/* the models whose recovery alone re-triangulated no triangle with Steiner points */
static int models_without_local;

static void check_model_file(const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/regressions/c_api/%s", FRAGMESH_FUZZ_DIR, name);
    fuzz_model fm;
    static decoded d;
    fm_model *m = layout_load(path, &fm, &d);
    CHECK(m != NULL);
    if (!m)
        return;
    CHECK(d.nv == fm.num_vertices && d.nf == fm.num_faces);
    CHECK(memcmp(d.xyz, fm.xyz, (size_t)d.nv * 3 * sizeof(double)) == 0);
    CHECK(!d.unlabelled); /* the checker needs region labels */
    fm_error e;
    CHECK(fm_model_validate(m, &e) == FM_OK);
    int covered = 0;
    int64_t local_steiner = recover_only(m, fm.xyz, fm.num_vertices, fm.options.seed, &covered);
    printf("%s: recovery alone: %lld triangle(s) with Steiner points recovered locally\n",
           name, (long long)local_steiner);
    models_without_local += local_steiner < 1;
    CHECK(covered);
    /* the options the fuzzer used, then the same without lattice or improvement (the
     * recovery above) */
    fm_options plain = fm.options;
    plain.lattice = FM_LATTICE_NONE;
    plain.improve = 0;
    check_build(name, &d, m, &fm.options,
                fm.options.lattice == FM_LATTICE_NONE && local_steiner >= 1);
    check_build(name, &d, m, &plain, local_steiner >= 1);
    fm_model_free(m);
}

static void check_build(const char *name, const decoded *d, const fm_model *m,
                        const fm_options *options, int needs_local)
{
    fm_error e;
    fm_mesh *mesh = NULL;
    fm_status st = fm_mesh_build(m, options, &mesh, &e);
    printf("%s (lattice %d, improve %d): %s%s%s\n", name, (int)options->lattice,
           options->improve, fm_status_name(st), st ? ": " : "", st ? e.message : "");
    CHECK(st == FM_OK && mesh != NULL);
    if (st != FM_OK || !mesh)
        return;
    char report[4096];
    int failed = layout_mesh_failures(d, mesh, report, sizeof report);
    if (failed != 0)
        printf("%s", report);
    CHECK(failed == 0);

    fm_statistics stats;
    fm_mesh_statistics(mesh, &stats);
    int64_t local = 0;
    for (int k = 0; k < 5; k++)
        local += stats.local_recoveries[k];
    printf("    %lld points (Steiner: %lld on edges, %lld on faces), %lld local recoveries\n",
           (long long)fm_mesh_num_points(mesh), (long long)stats.steiner[FM_POINT_EDGE],
           (long long)stats.steiner[FM_POINT_FACE], (long long)local);
    CHECK(local >= 1 || !needs_local);
    fm_mesh_free(mesh);
}

int main(void)
{
    static const char *models[] = {
        "c_api-faces-steiner-sharp-fold.bin",
        "c_api-faces-steiner-fold-13690b76df30.bin",
        "c_api-faces-steiner-fold-70aedbeb95e7.bin",
        "c_api-faces-steiner-fold-bcc9ab90840b.bin",
        "c_api-faces-steiner-fold-c660ea3e6f79.bin",
        "c_api-faces-steiner-fold-d39512a47dca.bin",
    };
    for (size_t i = 0; i < sizeof models / sizeof *models; i++)
        check_model_file(models[i]);
    CHECK(models_without_local <= 1);
    return ref_report("recovery_steiner_faces");
}
