/*
 * test_improve_targets.c -- the bad-tet thresholds work as targets past the defaults:
 * with bad_min_dihedral / bad_max_dihedral at 15 / 160 and 20 / 150 (and the defaults),
 * the default pipeline leaves no bad tet that the input does not excuse.
 *
 * Models: Data/twisted_extrusion.vtp, and shared/data compsolid and polyhedral_complex
 * at the three, t16 at 15 / 160 and elephant at 20 / 150, when ../shared/data is present
 * (skipped one by one otherwise). Through the public API;
 * the test recomputes from the output coordinates and the input triangles alone
 * (support_excuse.c, the rule of shared/tools/unforced_bad.py with the same threshold):
 *   - every tet positively oriented (exact reference orient3d);
 *   - per tet its dihedral range and whether it is bad for the thresholds of the run;
 *   - no bad tet without a point at a sharp input feature (an input vertex with a face
 *     angle below bad_min, or a point on an input edge whose faces meet at less);
 *   - the statistics' bad count is the recount.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "fragmesh.h"
#include "model/model.h"
#include "reference.h"
#include "support_excuse.h"
#include "support_vtp_reader.h"

static void check_run(const char *name, const fm_model *m, double bad_min, double bad_max)
{
    fm_options o;
    fm_options_default(&o);
    o.bad_min_dihedral = bad_min;
    o.bad_max_dihedral = bad_max;
    fm_mesh *mesh = NULL;
    fm_error e;
    const fm_status s = fm_mesh_build(m, &o, &mesh, &e);
    CHECK(s == FM_OK);
    if (s != FM_OK) {
        fprintf(stderr, "%s at %g / %g: %s\n", name, bad_min, bad_max, e.message);
        return;
    }
    excuse_features f;
    excuse_build(&f, m, bad_min);
    const int64_t nt = fm_mesh_num_tets(mesh), *tets = fm_mesh_tets(mesh);
    const double *xyz = fm_mesh_points(mesh);
    int64_t bad = 0, unexcused = 0, negative = 0;
    long double lo_all = 180, hi_all = 0;
    for (int64_t t = 0; t < nt; t++) {
        const double *x[4];
        for (int i = 0; i < 4; i++)
            x[i] = &xyz[3 * tets[4 * t + i]];
        negative += ref_orient3d(x[0], x[1], x[2], x[3]) <= 0;
        long double lo, hi;
        excuse_dihedral_range(x, &lo, &hi);
        lo_all = fminl(lo_all, lo);
        hi_all = fmaxl(hi_all, hi);
        if (!(lo < bad_min || hi > bad_max))
            continue;
        bad++;
        int excused = 0;
        for (int i = 0; i < 4 && !excused; i++)
            excused = excuse_point(&f, x[i]);
        unexcused += !excused;
    }
    fm_statistics st;
    fm_mesh_statistics(mesh, &st);
    printf("%s at %g / %g: %lld tets, dihedrals %.2Lf..%.2Lf, bad %lld, unexcused %lld, "
           "improvement %.3f s\n",
           name, bad_min, bad_max, (long long)nt, lo_all, hi_all, (long long)bad,
           (long long)unexcused, st.seconds_improve);
    CHECK(negative == 0);
    CHECK(unexcused == 0);
    CHECK(st.bad_after == bad);
    excuse_free(&f);
    fm_mesh_free(mesh);
}

/* The threshold pairs of the runs. */
static const double thresholds[3][2] = {{10, 165}, {15, 160}, {20, 150}};

/* Meshes model dir/name at the thresholds pairs[0..n) (indices into thresholds). */
static void check_model(const char *dir, const char *name, const int *pairs, int n)
{
    char path[1024], err[256];
    snprintf(path, sizeof path, "%s/%s.vtp", dir, name);
    struct stat sb;
    if (stat(path, &sb) != 0) {
        printf("%s: %s absent, skipped\n", name, path);
        return;
    }
    fm_model *m = NULL;
    if (read_fragment_vtp(path, &m, err, sizeof err) != 0) {
        fprintf(stderr, "cannot read %s: %s\n", path, err);
        CHECK(0);
        return;
    }
    for (int k = 0; k < n; k++)
        check_run(name, m, thresholds[pairs[k]][0], thresholds[pairs[k]][1]);
    fm_model_free(m);
}

int main(void)
{
    static const int all[3] = {0, 1, 2}, strict[1] = {1}, strictest[1] = {2};
    check_model(FRAGMESH_DATA_DIR, "twisted_extrusion", all, 3);
    check_model(FRAGMESH_SHARED_DATA, "compsolid", all, 3);
    check_model(FRAGMESH_SHARED_DATA, "polyhedral_complex", all, 3);
    /* slivers that the strict thresholds' bad-count rule alone would keep */
    check_model(FRAGMESH_SHARED_DATA, "t16", strict, 1);
    check_model(FRAGMESH_SHARED_DATA, "elephant", strictest, 1);
    return ref_report("test_improve_targets");
}
