/*
 * test_improve_shared_data.c -- the improvement stage on the constrained meshes of the
 * shared/data models (fm_mesh_build with improvement off, then fm_improve on its arrays),
 * checked here independently of the code under test:
 *   - every tet positively oriented (exact reference orient3d);
 *   - every region's volume exactly unchanged (rational sum of the tets' determinants);
 *   - conforming (no face in three tets), the boundary faces unchanged, every constrained
 *     triangle still a face of the mesh;
 *   - no point moved (the public result has no constraint geometry, so FACE and EDGE
 *     points are fixed, and these meshes have no volume points);
 *   - the bad tets (counted here, 10 / 165 degrees) do not increase.
 * Exits 77 when ../shared/data is absent.
 */
#include <gmp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fragmesh.h"
#include "improve/improve.h"
#include "reference.h"
#include "support_improve_check.h"
#include "support_vtp_reader.h"

/* Bad by the dihedral angles from the edge-perpendicular components (not quality.c). */
static int64_t count_bad(const double *xyz, const int64_t *tets, int64_t nt)
{
    static const int E[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    int64_t bad = 0;
    for (int64_t t = 0; t < nt; t++) {
        double lo = 180, hi = 0;
        for (int e = 0; e < 6; e++) {
            const double *p = &xyz[3 * tets[4 * t + E[e][0]]], *q = &xyz[3 * tets[4 * t + E[e][1]]];
            const double *r = &xyz[3 * tets[4 * t + E[e][2]]], *s = &xyz[3 * tets[4 * t + E[e][3]]];
            double d[3], u[3], w[3];
            for (int k = 0; k < 3; k++) {
                d[k] = q[k] - p[k];
                u[k] = r[k] - p[k];
                w[k] = s[k] - p[k];
            }
            const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            const double ud = (u[0] * d[0] + u[1] * d[1] + u[2] * d[2]) / dd;
            const double wd = (w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dd;
            for (int k = 0; k < 3; k++) {
                u[k] -= ud * d[k];
                w[k] -= wd * d[k];
            }
            const double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                                 u[0] * w[1] - u[1] * w[0]};
            const double a = atan2(sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]),
                                   u[0] * w[0] + u[1] * w[1] + u[2] * w[2]) *
                             (180.0 / 3.14159265358979323846);
            lo = fmin(lo, a);
            hi = fmax(hi, a);
        }
        bad += lo < 10 || hi > 165;
    }
    return bad;
}

static void det6(mpq_t out, const double *a, const double *b, const double *c, const double *d,
                 mpq_t *m, mpq_t t, mpq_t u)
{
    const double *q[3] = {b, c, d};
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++) {
            mpq_set_d(m[3 * r + k], q[r][k]);
            mpq_set_d(t, a[k]);
            mpq_sub(m[3 * r + k], m[3 * r + k], t);
        }
    mpq_set_ui(out, 0, 1);
    for (int k = 0; k < 3; k++) {
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        mpq_mul(t, m[3 + k1], m[6 + k2]);
        mpq_mul(u, m[3 + k2], m[6 + k1]);
        mpq_sub(t, t, u);
        mpq_mul(t, t, m[k]);
        mpq_add(out, out, t);
    }
}

/* Region volumes (x6) as exact rationals; regions must be < max_regions. */
static void volumes(const double *xyz, const int64_t *tets, const int32_t *reg, int64_t nt,
                    mpq_t *vol, int max_regions)
{
    mpq_t m[9], t, u, d;
    for (int k = 0; k < 9; k++)
        mpq_init(m[k]);
    mpq_init(t);
    mpq_init(u);
    mpq_init(d);
    for (int r = 0; r < max_regions; r++)
        mpq_set_ui(vol[r], 0, 1);
    for (int64_t i = 0; i < nt; i++) {
        const int64_t *v = &tets[4 * i];
        det6(d, &xyz[3 * v[0]], &xyz[3 * v[1]], &xyz[3 * v[2]], &xyz[3 * v[3]], m, t, u);
        CHECK(reg[i] >= 0 && reg[i] < max_regions);
        if (reg[i] >= 0 && reg[i] < max_regions)
            mpq_add(vol[reg[i]], vol[reg[i]], d);
    }
    for (int k = 0; k < 9; k++)
        mpq_clear(m[k]);
    mpq_clear(t);
    mpq_clear(u);
    mpq_clear(d);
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
    fm_options o;
    fm_options_default(&o);
    o.improve = 0;
    fm_mesh *mesh = NULL;
    fm_error e;
    const fm_status bs = fm_mesh_build(model, &o, &mesh, &e);
    CHECK(bs == FM_OK);
    if (bs != FM_OK) {
        fprintf(stderr, "%s: fm_mesh_build: %s\n", name, e.message);
        fm_model_free(model);
        return;
    }
    const int64_t np = fm_mesh_num_points(mesh), nt = fm_mesh_num_tets(mesh);
    const int64_t ntri = fm_mesh_num_triangles(mesh);
    const double *xyz = fm_mesh_points(mesh);
    const int64_t *tets = fm_mesh_tets(mesh);
    const int32_t *reg = fm_mesh_tet_regions(mesh);
    const int64_t *tri = fm_mesh_triangles(mesh);
    fm_improve_input in;
    fm_improve_input_default(&in);
    in.num_points = np;
    in.xyz = xyz;
    in.kind = fm_mesh_point_kinds(mesh);
    in.num_tets = nt;
    in.tets = tets;
    in.regions = reg;
    in.num_triangles = ntri;
    in.triangles = tri;
    fm_improve_result r;
    const fm_status is = fm_improve(&in, &r, &e);
    CHECK(is == FM_OK);
    if (is != FM_OK) {
        fprintf(stderr, "%s: fm_improve: %s\n", name, e.message);
        fm_mesh_free(mesh);
        fm_model_free(model);
        return;
    }
    const long fails0 = ref_failures;
    int64_t *map = check_improve_points(np, xyz, in.kind, &r);
    int64_t *tri0 = remap_indices(tri, 3 * ntri, map);
    for (int64_t t = 0; t < r.num_tets; t++) {
        const int64_t *v = &r.tets[4 * t];
        CHECK(ref_orient3d(&r.xyz[3 * v[0]], &r.xyz[3 * v[1]], &r.xyz[3 * v[2]],
                           &r.xyz[3 * v[3]]) > 0);
    }
    int32_t nreg = 0;
    for (int64_t t = 0; t < nt; t++)
        nreg = reg[t] + 1 > nreg ? reg[t] + 1 : nreg;
    mpq_t *v0 = malloc((size_t)(nreg + 1) * sizeof *v0), *v1 = malloc((size_t)(nreg + 1) * sizeof *v1);
    for (int k = 0; k < nreg; k++) {
        mpq_init(v0[k]);
        mpq_init(v1[k]);
    }
    volumes(xyz, tets, reg, nt, v0, nreg);
    volumes(r.xyz, r.tets, r.regions, r.num_tets, v1, nreg);
    for (int k = 0; k < nreg; k++) {
        CHECK(mpq_equal(v0[k], v1[k]));
        mpq_clear(v0[k]);
        mpq_clear(v1[k]);
    }
    free(v0);
    free(v1);
    int64_t nb0, nb1;
    /* the input's boundary renumbered as the result numbers points */
    triple *b0 = mapped_boundary(tets, nt, map, &nb0), *b1 = boundary_faces(r.tets, r.num_tets, &nb1);
    CHECK(nb0 == nb1);
    for (int64_t i = 0; i < nb0 && i < nb1; i++)
        CHECK(cmp_triple(&b0[i], &b1[i]) == 0);
    free(b0);
    free(b1);
    int64_t nf;
    triple *faces = all_faces(r.tets, r.num_tets, &nf);
    for (int64_t i = 0; i < ntri; i++) {
        const triple k = make_triple(tri0[3 * i], tri0[3 * i + 1], tri0[3 * i + 2]);
        CHECK(bsearch(&k, faces, (size_t)nf, sizeof *faces, cmp_triple) != NULL);
    }
    free(faces);
    /* without constraint geometry, points on faces and edges stay where they are */
    for (int64_t v = 0; v < np && map; v++)
        if (in.kind[v] == FM_POINT_FACE || in.kind[v] == FM_POINT_EDGE)
            CHECK(map[v] >= 0 && memcmp(&r.xyz[3 * map[v]], &xyz[3 * v], 3 * sizeof *xyz) == 0);
    free(map);
    free(tri0);
    const int64_t bad0 = count_bad(xyz, tets, nt), bad1 = count_bad(r.xyz, r.tets, r.num_tets);
    CHECK(bad1 <= bad0);
    CHECK(r.stats.bad_before == bad0 && r.stats.bad_after == bad1);
    printf("%-20s tets %7lld -> %7lld  bad %6lld -> %6lld  forced %lld  min dihedral %.2f -> "
           "%.2f  max %.2f -> %.2f  %.2f s%s\n",
           name, (long long)nt, (long long)r.num_tets, (long long)bad0, (long long)bad1,
           (long long)r.stats.forced_after, r.stats.min_dihedral_before,
           r.stats.min_dihedral_after, r.stats.max_dihedral_before, r.stats.max_dihedral_after,
           r.stats.seconds, ref_failures > fails0 ? "  FAILED" : "");
    fm_improve_result_free(&r);
    fm_mesh_free(mesh);
    fm_model_free(model);
}

int main(void)
{
    struct stat sb;
    if (stat(FRAGMESH_SHARED_DATA, &sb) != 0) {
        printf("test_improve_shared_data: %s is absent: skipped\n", FRAGMESH_SHARED_DATA);
        return 77;
    }
    static const char *models[] = {"elephant", "fandisk", "polyhedral_complex", "layers_fault",
                                   "baffles", "compsolid", "simple4", "t16", "knot1",
                                   "ellipe0.003", "couplingdown", "bear"};
    for (size_t i = 0; i < sizeof models / sizeof *models; i++)
        check_model(models[i]);
    return ref_report("test_improve_shared_data");
}
