/*
 * test_mesh_seeds.c -- exact point location in the result, region seeds and holes, and
 * the per-tet dihedral range (fm_mesh_locate_points, fm_mesh_apply_region_seeds,
 * fm_mesh_tet_dihedral_range).
 *
 *  - location: for random points, mesh vertices, face and edge midpoints and points
 *    outside, the tet reported is the lowest-index tet that contains the point by the
 *    reference's all-GMP orient3d, and -1 exactly when no tet contains it;
 *  - seeds on a labelled model: every outcome (applied, other region, repeated,
 *    outside, on an interface) against the regions found with the reference location;
 *    the mesh is not changed;
 *  - a hole: the tets of the hole's region are gone and the rest are the same tets in the
 *    same order, triangles exterior on both sides are gone and the others keep their
 *    order with the hole's side exterior, the volume left is the shell's (exact tet
 *    volumes), the statistics count what is left;
 *  - renaming on an unlabelled model: every tet's region is the seed's id by where its
 *    centroid lies, the unseeded region follows the largest id, and every triangle's
 *    sides are the regions of the two tets on its sides (orientation by the reference);
 *  - two seeds giving one id: one region, one seed applied, the other told so;
 *  - the dihedral range per tet against an independent long-double computation.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "model/model.h"
#include "reference.h"
#include "support_vtp_reader.h"

static fm_model *read_model(const char *name, int labelled)
{
    char path[1024], err[256];
    snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_DATA_DIR, name);
    fm_model *m = NULL;
    if (read_fragment_vtp(path, &m, err, sizeof err) != 0) {
        fprintf(stderr, "cannot read %s: %s\n", path, err);
        return NULL;
    }
    if (labelled)
        return m;
    /* the same faces without region labels */
    fm_model *u = NULL;
    CHECK(fm_model_create(&u) == FM_OK);
    CHECK(fm_model_add_vertices(u, m->xyz, m->num_vertices) == FM_OK);
    for (int64_t f = 0; f < m->num_faces; f++)
        CHECK(fm_model_add_face(u, fm_model_face_vertices(m, f), (int)fm_model_face_size(m, f),
                                m->fragment[f], FM_UNLABELLED, FM_UNLABELLED) == FM_OK);
    fm_model_free(m);
    return u;
}

static fm_mesh *build(const char *name, int labelled, fm_lattice lattice)
{
    fm_model *m = read_model(name, labelled);
    if (!m)
        return NULL;
    fm_options o;
    fm_options_default(&o);
    o.lattice = lattice;
    fm_mesh *mesh = NULL;
    fm_error e;
    fm_status s = fm_mesh_build(m, &o, &mesh, &e);
    if (s != FM_OK)
        fprintf(stderr, "building %s: %s\n", name, e.message);
    CHECK(s == FM_OK && mesh);
    fm_model_free(m);
    return mesh;
}

static const double *tet_point(const fm_mesh *mesh, int64_t t, int i)
{
    return &fm_mesh_points(mesh)[3 * fm_mesh_tets(mesh)[4 * t + i]];
}

/* Whether the closed tet t contains x, by the reference orient3d (tets are positive). */
static int ref_contains(const fm_mesh *mesh, int64_t t, const double *x)
{
    const double *v[4];
    for (int i = 0; i < 4; i++)
        v[i] = tet_point(mesh, t, i);
    for (int k = 0; k < 3; k++) { /* outside the bounding box: outside (no rounding) */
        double lo = v[0][k], hi = v[0][k];
        for (int i = 1; i < 4; i++) {
            lo = fmin(lo, v[i][k]);
            hi = fmax(hi, v[i][k]);
        }
        if (x[k] < lo || x[k] > hi)
            return 0;
    }
    for (int i = 0; i < 4; i++) {
        const double *w[4] = {v[0], v[1], v[2], v[3]};
        w[i] = x;
        if (ref_orient3d(w[0], w[1], w[2], w[3]) < 0)
            return 0;
    }
    return 1;
}

/* The lowest tet containing x, and whether the tets containing it have one region. */
static int64_t ref_locate(const fm_mesh *mesh, const double *x, int *one_region)
{
    int64_t first = -1;
    *one_region = 1;
    const int32_t *regions = fm_mesh_tet_regions(mesh);
    for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++)
        if (ref_contains(mesh, t, x)) {
            if (first < 0)
                first = t;
            else if (regions[t] != regions[first])
                *one_region = 0;
        }
    return first;
}

static void test_locate(void)
{
    fm_mesh *mesh = build("two_cubes", 1, FM_LATTICE_HEXAGONAL);
    if (!mesh)
        return;
    enum { RANDOM = 60 };
    const int64_t nt = fm_mesh_num_tets(mesh);
    const int64_t n = RANDOM + 3 * 12 + 2;
    double *xyz = malloc((size_t)n * 3 * sizeof *xyz);
    uint64_t state = 12345;
    int64_t k = 0;
    for (; k < RANDOM; k++) { /* the box [-0.5, 2.5] x [-0.5, 1.5]^2 around [0,2] x [0,1]^2 */
        xyz[3 * k] = -0.5 + 3.0 * ref_rand_unit(&state);
        xyz[3 * k + 1] = -0.5 + 2.0 * ref_rand_unit(&state);
        xyz[3 * k + 2] = -0.5 + 2.0 * ref_rand_unit(&state);
    }
    for (int i = 0; i < 12; i++, k += 3) { /* a vertex, an edge midpoint, a face centroid */
        const int64_t t = (int64_t)(ref_rand_u64(&state) % (uint64_t)nt);
        const double *a = tet_point(mesh, t, 0), *b = tet_point(mesh, t, 1),
                     *c = tet_point(mesh, t, 2);
        for (int d = 0; d < 3; d++) {
            xyz[3 * k + d] = a[d];
            xyz[3 * (k + 1) + d] = 0.5 * (a[d] + b[d]);
            xyz[3 * (k + 2) + d] = (a[d] + b[d] + c[d]) / 3.0;
        }
    }
    const double far[2][3] = {{5, 5, 5}, {2.0, 1.0, nextafter(1.0, 2.0)}}; /* by a corner */
    memcpy(&xyz[3 * k], far, sizeof far);
    int64_t *tet = malloc((size_t)n * sizeof *tet);
    fm_error e;
    CHECK(fm_mesh_locate_points(mesh, xyz, n, tet, &e) == FM_OK);
    int inside = 0;
    for (int64_t i = 0; i < n; i++) {
        int one;
        const int64_t want = ref_locate(mesh, &xyz[3 * i], &one);
        if (tet[i] != want)
            fprintf(stderr, "point %lld: tet %lld, reference %lld\n", (long long)i,
                    (long long)tet[i], (long long)want);
        CHECK(tet[i] == want);
        inside += want >= 0;
    }
    CHECK(tet[n - 2] == -1 && tet[n - 1] == -1);
    CHECK(inside > RANDOM / 4); /* the sample is not all outside */
    free(tet);
    free(xyz);
    fm_mesh_free(mesh);
}

/* The region the reference finds at x; -2 when x is on an interface of two regions. */
static int32_t ref_region(const fm_mesh *mesh, const double *x)
{
    int one;
    const int64_t t = ref_locate(mesh, x, &one);
    return t < 0 ? FM_EXTERIOR : (one ? fm_mesh_tet_regions(mesh)[t] : -2);
}

static void test_seeds_labelled(void)
{
    fm_mesh *mesh = build("two_cubes", 1, FM_LATTICE_HEXAGONAL);
    if (!mesh)
        return;
    const double seeds[6][3] = {{0.5, 0.5, 0.5}, {1.5, 0.5, 0.5}, {0.6, 0.5, 0.5},
                                {5, 5, 5},       {1.0, 0.3, 0.7}, {1.25, 0.5, 0.5}};
    const int32_t ids[6] = {5, 1, 0, 2, 4, 1};
    int32_t where[6];
    for (int s = 0; s < 6; s++)
        where[s] = ref_region(mesh, seeds[s]);
    CHECK(where[0] >= 0 && where[1] >= 0 && where[0] != where[1] && where[2] == where[0]);
    CHECK(where[3] == FM_EXTERIOR && where[4] == -2 && where[5] == where[1]);
    const int64_t nt = fm_mesh_num_tets(mesh);
    int32_t *before = malloc((size_t)nt * sizeof *before);
    memcpy(before, fm_mesh_tet_regions(mesh), (size_t)nt * sizeof *before);
    fm_seed_result r[6];
    fm_error e;
    CHECK(fm_mesh_apply_region_seeds(mesh, &seeds[0][0], ids, 6, 0, r, &e) == FM_OK);
    /* seed 0 says 5 but lies in where[0]; seed 1 names its own region when ids match */
    CHECK(r[0].outcome == (ids[0] == where[0] ? FM_SEED_APPLIED : FM_SEED_OTHER_REGION));
    CHECK(r[1].outcome == (ids[1] == where[1] ? FM_SEED_APPLIED : FM_SEED_OTHER_REGION));
    CHECK(r[2].outcome == FM_SEED_REPEATED && r[2].other_seed == 0);
    CHECK(r[3].outcome == FM_SEED_OUTSIDE && r[3].region == FM_EXTERIOR);
    CHECK(r[4].outcome == FM_SEED_ON_INTERFACE && r[4].region == FM_EXTERIOR);
    CHECK((r[4].found_region == where[0] && r[4].other_region == where[1]) ||
          (r[4].found_region == where[1] && r[4].other_region == where[0]));
    CHECK(r[5].outcome == FM_SEED_REPEATED && r[5].other_seed == 1);
    for (int s = 0; s < 6; s++)
        if (where[s] >= 0) {
            CHECK(r[s].found_region == where[s]);
            CHECK(r[s].region == where[s]); /* no rename */
        }
    CHECK(fm_mesh_num_tets(mesh) == nt);
    CHECK(!memcmp(before, fm_mesh_tet_regions(mesh), (size_t)nt * sizeof *before));
    free(before);
    fm_mesh_free(mesh);
}

static double tets_volume(const fm_mesh *mesh)
{
    double v = 0;
    for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++)
        v += ref_tet_volume6(tet_point(mesh, t, 0), tet_point(mesh, t, 1), tet_point(mesh, t, 2),
                             tet_point(mesh, t, 3)) / 6.0;
    return v;
}

static void test_hole(void)
{
    fm_mesh *mesh = build("nested_cubes", 1, FM_LATTICE_HEXAGONAL);
    if (!mesh)
        return;
    const double seed[2][3] = {{1.5, 1.5, 1.5}, {1.4, 1.6, 1.5}};
    const int32_t ids[2] = {4, -1}; /* the hole comes second: seed 0 is then in a hole */
    const int32_t inner = ref_region(mesh, seed[0]);
    CHECK(inner >= 0);
    /* what should remain, computed before the call */
    const int64_t nt = fm_mesh_num_tets(mesh), nc = fm_mesh_num_triangles(mesh);
    int64_t *tets = malloc((size_t)nt * 4 * sizeof *tets), kept = 0;
    for (int64_t t = 0; t < nt; t++)
        if (fm_mesh_tet_regions(mesh)[t] != inner)
            memcpy(&tets[4 * kept++], &fm_mesh_tets(mesh)[4 * t], 4 * sizeof *tets);
    int64_t *tris = malloc((size_t)nc * 3 * sizeof *tris), kept_tris = 0;
    int32_t *sides = malloc((size_t)nc * 2 * sizeof *sides);
    for (int64_t t = 0; t < nc; t++) {
        int32_t p = fm_mesh_triangle_region_positive(mesh)[t];
        int32_t q = fm_mesh_triangle_region_negative(mesh)[t];
        p = p == inner ? FM_EXTERIOR : p;
        q = q == inner ? FM_EXTERIOR : q;
        if (p < 0 && q < 0)
            continue;
        memcpy(&tris[3 * kept_tris], &fm_mesh_triangles(mesh)[3 * t], 3 * sizeof *tris);
        sides[2 * kept_tris] = p;
        sides[2 * kept_tris++ + 1] = q;
    }
    CHECK(kept < nt && kept_tris == nc); /* the inner cube's faces now have the shell outside */
    const int64_t np = fm_mesh_num_points(mesh);

    fm_seed_result r[2];
    fm_error e;
    CHECK(fm_mesh_apply_region_seeds(mesh, &seed[0][0], ids, 2, 0, r, &e) == FM_OK);
    CHECK(r[0].outcome == FM_SEED_IN_HOLE && r[0].other_seed == 1);
    CHECK(r[1].outcome == FM_SEED_HOLE && r[1].region == FM_EXTERIOR);
    CHECK(fm_mesh_num_points(mesh) == np);
    CHECK(fm_mesh_num_tets(mesh) == kept);
    CHECK(!memcmp(tets, fm_mesh_tets(mesh), (size_t)kept * 4 * sizeof *tets));
    for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++)
        CHECK(fm_mesh_tet_regions(mesh)[t] >= 0 && fm_mesh_tet_regions(mesh)[t] != inner);
    CHECK(fm_mesh_num_triangles(mesh) == kept_tris);
    CHECK(!memcmp(tris, fm_mesh_triangles(mesh), (size_t)kept_tris * 3 * sizeof *tris));
    for (int64_t t = 0; t < kept_tris; t++) {
        CHECK(fm_mesh_triangle_region_positive(mesh)[t] == sides[2 * t]);
        CHECK(fm_mesh_triangle_region_negative(mesh)[t] == sides[2 * t + 1]);
    }
    CHECK(fabs(tets_volume(mesh) - 26.0) < 1e-9);
    fm_statistics st;
    fm_mesh_statistics(mesh, &st);
    CHECK(st.tets == kept && st.constrained_triangles == kept_tris && st.regions == 1);
    free(tets);
    free(tris);
    free(sides);
    fm_mesh_free(mesh);
}

/* Every triangle's sides are the regions of the tets on its sides (FM_EXTERIOR where no
 * tet is), each found by its vertex set and oriented with the reference orient3d. */
static void check_sides(const fm_mesh *mesh)
{
    const int64_t *tri = fm_mesh_triangles(mesh);
    for (int64_t c = 0; c < fm_mesh_num_triangles(mesh); c++) {
        int32_t side[2] = {FM_EXTERIOR, FM_EXTERIOR}; /* negative, positive */
        const double *a = &fm_mesh_points(mesh)[3 * tri[3 * c]];
        const double *b = &fm_mesh_points(mesh)[3 * tri[3 * c + 1]];
        const double *d = &fm_mesh_points(mesh)[3 * tri[3 * c + 2]];
        for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++) {
            const int64_t *v = &fm_mesh_tets(mesh)[4 * t];
            int hits = 0, apex = -1;
            for (int i = 0; i < 4; i++) {
                if (v[i] == tri[3 * c] || v[i] == tri[3 * c + 1] || v[i] == tri[3 * c + 2])
                    hits++;
                else
                    apex = i;
            }
            if (hits != 3)
                continue;
            const int o = ref_orient3d(a, b, d, tet_point(mesh, t, apex));
            side[o > 0] = fm_mesh_tet_regions(mesh)[t];
        }
        CHECK(fm_mesh_triangle_region_negative(mesh)[c] == side[0]);
        CHECK(fm_mesh_triangle_region_positive(mesh)[c] == side[1]);
    }
}

static void test_rename(void)
{
    fm_mesh *mesh = build("nested_cubes", 0, FM_LATTICE_NONE);
    if (!mesh)
        return;
    const double seed[1][3] = {{1.5, 1.5, 1.5}};
    const int32_t ids[1] = {7};
    fm_seed_result r[1];
    fm_error e;
    CHECK(fm_mesh_apply_region_seeds(mesh, &seed[0][0], ids, 1, 1, r, &e) == FM_OK);
    CHECK(r[0].outcome == FM_SEED_APPLIED && r[0].region == 7);
    for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++) {
        double c[3] = {0, 0, 0};
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 3; k++)
                c[k] += tet_point(mesh, t, i)[k] / 4;
        const int in = c[0] > 1 && c[0] < 2 && c[1] > 1 && c[1] < 2 && c[2] > 1 && c[2] < 2;
        CHECK(fm_mesh_tet_regions(mesh)[t] == (in ? 7 : 8));
    }
    check_sides(mesh);
    fm_statistics st;
    fm_mesh_statistics(mesh, &st);
    CHECK(st.regions == 2 && st.tets == fm_mesh_num_tets(mesh));
    fm_mesh_free(mesh);
}

static void test_shared_id(void)
{
    fm_mesh *mesh = build("two_cubes", 0, FM_LATTICE_NONE);
    if (!mesh)
        return;
    const double seed[2][3] = {{0.5, 0.5, 0.5}, {1.5, 0.5, 0.5}};
    const int32_t ids[2] = {3, 3};
    const int32_t lower = ref_region(mesh, seed[0]), upper = ref_region(mesh, seed[1]);
    CHECK(lower >= 0 && upper >= 0 && lower != upper);
    fm_seed_result r[2];
    fm_error e;
    CHECK(fm_mesh_apply_region_seeds(mesh, &seed[0][0], ids, 2, 1, r, &e) == FM_OK);
    /* the seed of the higher-numbered region names the merged region */
    const int win = upper > lower ? 1 : 0;
    CHECK(r[win].outcome == FM_SEED_APPLIED && r[win].region == 3);
    CHECK(r[1 - win].outcome == FM_SEED_SHARED_ID && r[1 - win].other_seed == win);
    for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++)
        CHECK(fm_mesh_tet_regions(mesh)[t] == 3);
    check_sides(mesh);
    fm_statistics st;
    fm_mesh_statistics(mesh, &st);
    CHECK(st.regions == 1);
    fm_mesh_free(mesh);
}

/* The dihedral angle at each edge from the two faces' normals, in long double. */
static void ref_dihedral_range(const double *const p[4], double *lo, double *hi)
{
    static const int E[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    *lo = 180;
    *hi = 0;
    for (int e = 0; e < 6; e++) {
        const double *a = p[E[e][0]], *b = p[E[e][1]], *c = p[E[e][2]], *d = p[E[e][3]];
        long double u[3], v[3], w[3], n1[3], n2[3];
        for (int k = 0; k < 3; k++) {
            u[k] = (long double)b[k] - a[k];
            v[k] = (long double)c[k] - a[k];
            w[k] = (long double)d[k] - a[k];
        }
        /* normals of the planes (a, b, c) and (a, b, d), each with its apex removed from
         * the edge direction: the angle between them is the dihedral angle at ab */
        for (int k = 0; k < 3; k++) {
            n1[k] = u[(k + 1) % 3] * v[(k + 2) % 3] - u[(k + 2) % 3] * v[(k + 1) % 3];
            n2[k] = u[(k + 1) % 3] * w[(k + 2) % 3] - u[(k + 2) % 3] * w[(k + 1) % 3];
        }
        const long double dot = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2];
        const long double len = sqrtl((n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2]) *
                                      (n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2]));
        const double deg = (double)(acosl(dot / len) * 180.0L / 3.14159265358979323846264L);
        *lo = fmin(*lo, deg);
        *hi = fmax(*hi, deg);
    }
}

static void test_dihedral_range(void)
{
    fm_mesh *mesh = build("layered_fault_box", 1, FM_LATTICE_HEXAGONAL);
    if (!mesh)
        return;
    const int64_t nt = fm_mesh_num_tets(mesh);
    double *lo = malloc((size_t)nt * sizeof *lo), *hi = malloc((size_t)nt * sizeof *hi);
    fm_mesh_tet_dihedral_range(mesh, lo, hi);
    double worst = 0;
    for (int64_t t = 0; t < nt; t++) {
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = tet_point(mesh, t, i);
        double rlo, rhi;
        ref_dihedral_range(p, &rlo, &rhi);
        worst = fmax(worst, fmax(fabs(lo[t] - rlo), fabs(hi[t] - rhi)));
    }
    /* acos near 0 or 180 degrees loses half the digits: 1e-6 degrees is far above the
     * rounding of either computation for these tets and far below a wrong angle */
    CHECK(worst < 1e-6);
    printf("dihedral range: %lld tets, largest difference %.3g degrees\n", (long long)nt, worst);
    double *only = malloc((size_t)nt * sizeof *only); /* one output alone is the same */
    fm_mesh_tet_dihedral_range(mesh, only, NULL);
    CHECK(!memcmp(only, lo, (size_t)nt * sizeof *lo));
    free(only);
    free(lo);
    free(hi);
    fm_mesh_free(mesh);
}

/* fm_mesh_take_array hands over the very arrays the accessors show, once, keeps the rest of
 * the mesh, and the operations that need a taken array refuse instead of reading it. One
 * fresh mesh per array, so that each refusal is that array's. */
static void test_take_arrays(void)
{
    const fm_mesh_array uses_locate[] = { FM_ARRAY_POINTS, FM_ARRAY_TETS, FM_ARRAY_TET_REGIONS };
    CHECK(fm_mesh_take_array(NULL, FM_ARRAY_POINTS) == NULL);
    for (int k = 0; k < FM_ARRAY_COUNT; k++) {
        fm_mesh *mesh = build("two_cubes", 1, FM_LATTICE_HEXAGONAL);
        if (!mesh)
            return;
        const int64_t np = fm_mesh_num_points(mesh), nt = fm_mesh_num_tets(mesh);
        const int64_t nc = fm_mesh_num_triangles(mesh);
        const void *shown[FM_ARRAY_COUNT] = {
            fm_mesh_points(mesh), fm_mesh_point_kinds(mesh), fm_mesh_tets(mesh),
            fm_mesh_tet_regions(mesh), fm_mesh_triangles(mesh), fm_mesh_triangle_fragments(mesh),
            fm_mesh_triangle_region_positive(mesh), fm_mesh_triangle_region_negative(mesh),
            fm_mesh_point_edge(mesh), fm_mesh_point_face(mesh), fm_mesh_tet_forced_kind(mesh),
            fm_mesh_tet_forced_ids(mesh), fm_mesh_triangle_faces(mesh),
        };
        const size_t bytes[FM_ARRAY_COUNT] = {
            (size_t)np * 3 * sizeof(double), (size_t)np, (size_t)nt * 4 * sizeof(int64_t),
            (size_t)nt * sizeof(int32_t), (size_t)nc * 3 * sizeof(int64_t),
            (size_t)nc * sizeof(int32_t), (size_t)nc * sizeof(int32_t), (size_t)nc * sizeof(int32_t),
            (size_t)np * 2 * sizeof(int64_t), (size_t)np * sizeof(int64_t), (size_t)nt,
            (size_t)nt * 2 * sizeof(int64_t), (size_t)nc * sizeof(int64_t),
        };
        CHECK(shown[k] != NULL && fm_mesh_take_array(mesh, FM_ARRAY_COUNT) == NULL);
        void *copy = malloc(bytes[k]);
        memcpy(copy, shown[k], bytes[k]);
        void *taken = fm_mesh_take_array(mesh, (fm_mesh_array)k);
        CHECK(taken == shown[k] && !memcmp(taken, copy, bytes[k]));
        CHECK(fm_mesh_take_array(mesh, (fm_mesh_array)k) == NULL); /* once */
        CHECK(fm_mesh_num_points(mesh) == np && fm_mesh_num_tets(mesh) == nt &&
              fm_mesh_num_triangles(mesh) == nc);
        int locates = 1;
        for (size_t u = 0; u < sizeof uses_locate / sizeof uses_locate[0]; u++)
            locates &= k != (int)uses_locate[u];
        const double x[3] = { 0.5, 0.5, 0.5 };
        int64_t where = -1;
        fm_seed_result r;
        fm_error e;
        CHECK((fm_mesh_locate_points(mesh, x, 1, &where, &e) == FM_OK) == locates);
        CHECK(locates ? where >= 0 : e.status == FM_ERR_ARGUMENT);
        /* seeds need the points, tets, regions and triangle arrays; they drop taken
         * point-constraint and forced-tet arrays */
        const int seeds = k == FM_ARRAY_POINT_KINDS || k == FM_ARRAY_POINT_EDGE ||
                          k == FM_ARRAY_POINT_FACE || k == FM_ARRAY_TET_FORCED_KIND ||
                          k == FM_ARRAY_TET_FORCED_IDS;
        CHECK((fm_mesh_apply_region_seeds(mesh, x, NULL, 1, 0, &r, &e) == FM_OK) == seeds);
        CHECK(seeds || e.status == FM_ERR_ARGUMENT);
        double *lo = malloc((size_t)nt * sizeof *lo); /* one per tet */
        fm_mesh_tet_dihedral_range(mesh, lo, NULL);
        CHECK((k == FM_ARRAY_POINTS || k == FM_ARRAY_TETS) ? lo[0] != lo[0]
                                                            : lo[0] > 0 && lo[0] < 90);
        free(lo);
        free(copy);
        free(taken);
        fm_mesh_free(mesh); /* frees only what it still holds */
    }
}

int main(void)
{
    test_locate();
    test_seeds_labelled();
    test_hole();
    test_rename();
    test_shared_id();
    test_dihedral_range();
    test_take_arrays();
    return ref_report("test_mesh_seeds");
}
