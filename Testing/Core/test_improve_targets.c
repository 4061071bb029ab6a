/*
 * test_improve_targets.c -- the bad-tet thresholds work as targets past the defaults:
 * with bad_min_dihedral / bad_max_dihedral at 15 / 160 and 20 / 150 (and the defaults),
 * the default pipeline leaves no bad tet that the input does not excuse.
 *
 * Models: Data/twisted_extrusion.vtp, and shared/data compsolid and polyhedral_complex
 * at the three and t16 at 15 / 160, when ../shared/data is present
 * (skipped one by one otherwise). Through the public API;
 * the test recomputes from the output coordinates and the input triangles alone
 * (support_excuse.c, the rule of shared/tools/unforced_bad.py with the same threshold):
 *   - every tet positively oriented (exact reference orient3d);
 *   - per tet its dihedral range and whether it is bad for the thresholds of the run;
 *   - no bad tet without a point at a sharp input feature (an input vertex with a face
 *     angle below bad_min, or a point on an input edge whose faces meet at less);
 *   - the statistics' bad count is the recount.
 * And the polish (improve/polish.c) on fm_improve's arrays of the same models (improvement
 * off in the pipeline): with and without it the bad tets (10 / 165, recounted here) are the
 * same tets at the same coordinates, and the smallest dihedral with it is no lower; also
 * on Data/cad_needle_slot.vtp, whose needle triangles leave bad tets.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "fragmesh.h"
#include "improve/improve.h"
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
static int cmp_point(const void *a, const void *b)
{
    const double *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x[k] != y[k])
            return x[k] < y[k] ? -1 : 1;
    return 0;
}

static int cmp_tet(const void *a, const void *b)
{
    const double *x = a, *y = b;
    for (int k = 0; k < 12; k++)
        if (x[k] != y[k])
            return x[k] < y[k] ? -1 : 1;
    return 0;
}

/* The bad tets (10 / 165) of an improvement result as sorted 12-tuples of their sorted
 * corners' coordinates, their number into *n; the smallest dihedral of all its tets into
 * *lo_all. Caller frees. */
static double *bad_tets(const fm_improve_result *r, int64_t *n, long double *lo_all)
{
    double *b = malloc((size_t)(r->num_tets ? r->num_tets : 1) * 12 * sizeof *b);
    *n = 0;
    *lo_all = 180;
    for (int64_t t = 0; t < r->num_tets; t++) {
        const double *x[4];
        for (int i = 0; i < 4; i++)
            x[i] = &r->xyz[3 * r->tets[4 * t + i]];
        long double lo, hi;
        excuse_dihedral_range(x, &lo, &hi);
        *lo_all = fminl(*lo_all, lo);
        if (!(lo < 10 || hi > 165))
            continue;
        double *d = &b[12 * (*n)++];
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 3; k++)
                d[3 * i + k] = x[i][k];
        qsort(d, 4, 3 * sizeof *d, cmp_point);
    }
    qsort(b, (size_t)*n, 12 * sizeof *b, cmp_tet);
    return b;
}

/* The polish (improve/polish.c) on fm_improve's arrays: the constrained mesh of m
 * improved with and without it (the schedule before it is the same). The bad tets must be
 * the same tets at the same coordinates (and some, with expect_bad), and the smallest
 * dihedral no lower. */
static void check_polish(const char *name, const fm_model *m, int expect_bad)
{
    fm_options o;
    fm_options_default(&o);
    o.improve = 0;
    fm_mesh *mesh = NULL;
    fm_error e;
    CHECK(fm_mesh_build(m, &o, &mesh, &e) == FM_OK);
    if (!mesh)
        return;
    fm_improve_input in;
    fm_improve_input_default(&in);
    in.num_points = fm_mesh_num_points(mesh);
    in.xyz = fm_mesh_points(mesh);
    in.kind = fm_mesh_point_kinds(mesh);
    in.num_tets = fm_mesh_num_tets(mesh);
    in.tets = fm_mesh_tets(mesh);
    in.regions = fm_mesh_tet_regions(mesh);
    in.num_triangles = fm_mesh_num_triangles(mesh);
    in.triangles = fm_mesh_triangles(mesh);
    fm_improve_result r[2];
    int64_t nbad[2] = {0, 0};
    long double lo[2] = {0, 0};
    double *bad[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++) {
        in.polish = k;
        const fm_status s = fm_improve(&in, &r[k], &e);
        CHECK(s == FM_OK);
        if (s != FM_OK) {
            fprintf(stderr, "%s: fm_improve: %s\n", name, e.message);
            continue;
        }
        CHECK(!r[k].stats.budget_exhausted);
        bad[k] = bad_tets(&r[k], &nbad[k], &lo[k]);
    }
    printf("%s, fm_improve without / with the polish: %lld / %lld tets, bad %lld / %lld, "
           "smallest dihedral %.2Lf / %.2Lf\n",
           name, (long long)r[0].num_tets, (long long)r[1].num_tets, (long long)nbad[0],
           (long long)nbad[1], lo[0], lo[1]);
    CHECK(nbad[0] == nbad[1]);
    CHECK(!expect_bad || nbad[0] > 0);
    int64_t moved = 0;
    for (int64_t i = 0; i < nbad[0] && i < nbad[1] && bad[0] && bad[1]; i++)
        moved += cmp_tet(&bad[0][12 * i], &bad[1][12 * i]) != 0;
    CHECK(moved == 0);
    CHECK(lo[1] >= lo[0]);
    for (int k = 0; k < 2; k++) {
        free(bad[k]);
        fm_improve_result_free(&r[k]);
    }
    fm_mesh_free(mesh);
}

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
    if (n == 3)
        check_polish(name, m, 0);
    fm_model_free(m);
}

int main(void)
{
    /* needle triangles: bad tets stay, and the polish must leave them as they are */
    char path[1024], err[256];
    snprintf(path, sizeof path, "%s/cad_needle_slot.vtp", FRAGMESH_DATA_DIR);
    fm_model *needle = NULL;
    CHECK(read_fragment_vtp(path, &needle, err, sizeof err) == 0);
    if (needle)
        check_polish("cad_needle_slot", needle, 1);
    fm_model_free(needle);
    static const int all[3] = {0, 1, 2}, strict[1] = {1};
    check_model(FRAGMESH_DATA_DIR, "twisted_extrusion", all, 3);
    check_model(FRAGMESH_SHARED_DATA, "compsolid", all, 3);
    check_model(FRAGMESH_SHARED_DATA, "polyhedral_complex", all, 3);
    /* slivers that the strict thresholds' bad-count rule alone would keep */
    check_model(FRAGMESH_SHARED_DATA, "t16", strict, 1);
    return ref_report("test_improve_targets");
}
