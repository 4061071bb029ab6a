/*
 * test_threads_identical.c -- the mesh does not depend on fm_options.threads.
 *
 * Each model is meshed with 1, 2, 3 and 8 threads; every result array (points, kinds,
 * tets, regions, forced flags, kinds and ids, point constraints, constrained triangles and
 * their labels) must be byte-identical to the one-thread mesh, and so must the statistics
 * other than the seconds and the predicate counters (which count the workers' calls, some
 * of which a worker may skip). The models: a representative subset of ../shared/data
 * with the default options (forced tets, Steiner points of every kind, dangling faces),
 * one of them without its labels (regions by flood fill), one with no lattice and no improvement (the result's own quality
 * measurement), and stress models of Data/.
 *
 * On one model the result operations (fm_mesh_tet_dihedral_range, fm_mesh_locate_points,
 * which run on the build's workers) must give the same answers for every thread count, and
 * every mesh vertex must be located in the lowest tet that has it as a corner.
 *
 * The validation error of a bad model must also be the same for every thread count:
 * the same status, entities and message. A synthetic model of many separate pairs of
 * crossing triangles, the first pair well after the start, checks that the error names
 * the first pair in face order (known from the construction) however the workers share
 * the pairs out; bad_cow of ../shared/data checks a real one.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "model/model.h"
#include "support_vtp_reader.h"

static const int THREADS[] = {1, 2, 3, 8};
#define NTHREADS ((int)(sizeof THREADS / sizeof *THREADS))

static int failures;

#define CHECK(cond, ...)                                                                   \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            printf("FAIL: " __VA_ARGS__);                                                  \
            printf("\n");                                                                  \
            failures++;                                                                    \
        }                                                                                  \
    } while (0)

/* Whether arrays a and b of n bytes are equal (both NULL counts as equal). */
static int same(const void *a, const void *b, size_t n)
{
    if (!a || !b)
        return a == b;
    return n == 0 || memcmp(a, b, n) == 0;
}

/* The statistics that must not depend on the thread count: all but the seconds and the
 * predicate counters. */
static fm_statistics comparable(const fm_mesh *r)
{
    fm_statistics s;
    fm_mesh_statistics(r, &s);
    s.seconds_validate = s.seconds_lattice = s.seconds_delaunay = s.seconds_edges =
        s.seconds_faces = s.seconds_classify = s.seconds_improve = s.seconds_total = 0;
    memset(&s.predicates, 0, sizeof s.predicates);
    return s;
}

/* Compares mesh b (built with `threads`) with the one-thread mesh a, array by array. */
static void compare_meshes(const char *name, int threads, const fm_mesh *a, const fm_mesh *b)
{
    const int64_t np = fm_mesh_num_points(a), nt = fm_mesh_num_tets(a),
                  nc = fm_mesh_num_triangles(a);
    CHECK(np == fm_mesh_num_points(b) && nt == fm_mesh_num_tets(b) &&
              nc == fm_mesh_num_triangles(b),
          "%s, %d threads: %lld/%lld/%lld points/tets/triangles, 1 thread %lld/%lld/%lld", name,
          threads, (long long)fm_mesh_num_points(b), (long long)fm_mesh_num_tets(b),
          (long long)fm_mesh_num_triangles(b), (long long)np, (long long)nt, (long long)nc);
    if (np != fm_mesh_num_points(b) || nt != fm_mesh_num_tets(b) ||
        nc != fm_mesh_num_triangles(b))
        return;
    const size_t P = (size_t)np, T = (size_t)nt, C = (size_t)nc;
    struct {
        const char *what;
        const void *x, *y;
        size_t bytes;
    } arrays[] = {
        {"points", fm_mesh_points(a), fm_mesh_points(b), P * 3 * sizeof(double)},
        {"point kinds", fm_mesh_point_kinds(a), fm_mesh_point_kinds(b), P},
        {"point edges", fm_mesh_point_edge(a), fm_mesh_point_edge(b), P * 2 * sizeof(int64_t)},
        {"point faces", fm_mesh_point_face(a), fm_mesh_point_face(b), P * sizeof(int64_t)},
        {"tets", fm_mesh_tets(a), fm_mesh_tets(b), T * 4 * sizeof(int64_t)},
        {"tet regions", fm_mesh_tet_regions(a), fm_mesh_tet_regions(b), T * sizeof(int32_t)},
        {"forced flags", fm_mesh_tet_forced(a), fm_mesh_tet_forced(b), T},
        {"forced kinds", fm_mesh_tet_forced_kind(a), fm_mesh_tet_forced_kind(b), T},
        {"forced ids", fm_mesh_tet_forced_ids(a), fm_mesh_tet_forced_ids(b),
         T * 2 * sizeof(int64_t)},
        {"triangles", fm_mesh_triangles(a), fm_mesh_triangles(b), C * 3 * sizeof(int64_t)},
        {"triangle faces", fm_mesh_triangle_faces(a), fm_mesh_triangle_faces(b),
         C * sizeof(int64_t)},
        {"triangle fragments", fm_mesh_triangle_fragments(a), fm_mesh_triangle_fragments(b),
         C * sizeof(int32_t)},
        {"positive regions", fm_mesh_triangle_region_positive(a),
         fm_mesh_triangle_region_positive(b), C * sizeof(int32_t)},
        {"negative regions", fm_mesh_triangle_region_negative(a),
         fm_mesh_triangle_region_negative(b), C * sizeof(int32_t)},
    };
    for (size_t i = 0; i < sizeof arrays / sizeof *arrays; i++)
        CHECK(same(arrays[i].x, arrays[i].y, arrays[i].bytes),
              "%s, %d threads: the %s differ from the one-thread mesh", name, threads,
              arrays[i].what);
    fm_statistics sa = comparable(a), sb = comparable(b);
    CHECK(memcmp(&sa, &sb, sizeof sa) == 0,
          "%s, %d threads: the statistics differ from the one-thread mesh (bad %lld/%lld, "
          "1 thread %lld/%lld)", name, threads, (long long)sb.bad_before,
          (long long)sb.bad_after, (long long)sa.bad_before, (long long)sa.bad_after);
}

/* The result operations on mesh r (built with `threads`): every tet's dihedral range
 * must be the one-thread mesh's (a), and each mesh vertex, located, must be in the lowest
 * tet that has it as a corner (a vertex lies in no other closed tet of a valid mesh). */
static void check_operations(const char *name, int threads, const fm_mesh *a, const fm_mesh *r)
{
    const int64_t nt = fm_mesh_num_tets(r), np = fm_mesh_num_points(r);
    double *lo_a = malloc((size_t)(nt + 1) * sizeof *lo_a);
    double *lo_r = malloc((size_t)(nt + 1) * sizeof *lo_r);
    double *hi_a = malloc((size_t)(nt + 1) * sizeof *hi_a);
    double *hi_r = malloc((size_t)(nt + 1) * sizeof *hi_r);
    int64_t *located = malloc((size_t)(np + 1) * sizeof *located);
    int64_t *lowest = malloc((size_t)(np + 1) * sizeof *lowest);
    if (!lo_a || !lo_r || !hi_a || !hi_r || !located || !lowest) {
        CHECK(0, "%s: out of memory", name);
    } else {
        fm_mesh_tet_dihedral_range(a, lo_a, hi_a);
        fm_mesh_tet_dihedral_range(r, lo_r, hi_r);
        CHECK(memcmp(lo_a, lo_r, (size_t)nt * sizeof *lo_a) == 0 &&
                  memcmp(hi_a, hi_r, (size_t)nt * sizeof *hi_a) == 0,
              "%s, %d threads: the tets' dihedral ranges differ from one thread's", name, threads);
        for (int64_t p = 0; p < np; p++)
            lowest[p] = -1;
        const int64_t *tv = fm_mesh_tets(r);
        for (int64_t t = nt - 1; t >= 0; t--)
            for (int i = 0; i < 4; i++)
                lowest[tv[4 * t + i]] = t;
        fm_error e;
        const fm_status s = fm_mesh_locate_points(r, fm_mesh_points(r), np, located, &e);
        CHECK(s == FM_OK, "%s, %d threads: location failed: %s", name, threads, e.message);
        int64_t wrong = 0, first = -1;
        for (int64_t p = 0; p < np && s == FM_OK; p++)
            if (located[p] != lowest[p] && wrong++ == 0)
                first = p;
        CHECK(wrong == 0,
              "%s, %d threads: %lld vertices located in another tet than the lowest with "
              "them (vertex %lld: tet %lld, expected %lld)", name, threads, (long long)wrong,
              (long long)first, first >= 0 ? (long long)located[first] : -1LL,
              first >= 0 ? (long long)lowest[first] : -1LL);
    }
    free(lo_a);
    free(lo_r);
    free(hi_a);
    free(hi_r);
    free(located);
    free(lowest);
}

/* Meshes the model with every thread count and compares with one thread (and, with
 * operations, the result operations too). */
static void check_model(const char *name, const fm_model *m, fm_lattice lattice, int improve,
                        int operations)
{
    fm_mesh *first = NULL;
    for (int k = 0; k < NTHREADS; k++) {
        fm_options o;
        fm_options_default(&o);
        o.lattice = lattice;
        o.improve = improve;
        o.threads = THREADS[k];
        fm_mesh *r = NULL;
        fm_error e;
        const fm_status s = fm_mesh_build(m, &o, &r, &e);
        CHECK(s == FM_OK, "%s, %d threads: status %d: %s", name, THREADS[k], (int)s, e.message);
        if (s != FM_OK)
            break;
        if (k == 0) {
            first = r;
            printf("%s: %lld tets, %lld bad after\n", name, (long long)fm_mesh_num_tets(r),
                   (long long)comparable(r).bad_after);
            continue;
        }
        compare_meshes(name, THREADS[k], first, r);
        if (operations)
            check_operations(name, THREADS[k], first, r);
        fm_mesh_free(r);
    }
    fm_mesh_free(first);
}

/* The build's error with every thread count; *first receives the one-thread error. */
static void check_error(const char *name, const fm_model *m, fm_error *first)
{
    for (int k = 0; k < NTHREADS; k++) {
        fm_options o;
        fm_options_default(&o);
        o.threads = THREADS[k];
        fm_mesh *r = NULL;
        fm_error e;
        memset(&e, 0, sizeof e);
        const fm_status s = fm_mesh_build(m, &o, &r, &e);
        fm_mesh_free(r);
        CHECK(s != FM_OK, "%s, %d threads: accepted", name, THREADS[k]);
        if (k == 0) {
            *first = e;
            printf("%s: status %d, faces %lld and %lld: %s\n", name, (int)e.status,
                   (long long)e.face, (long long)e.other_face, e.message);
            continue;
        }
        CHECK(e.status == first->status && e.face == first->face &&
                  e.other_face == first->other_face && e.vertex == first->vertex &&
                  e.fragment == first->fragment && e.region == first->region &&
                  strcmp(e.message, first->message) == 0,
              "%s, %d threads: error %d (faces %lld, %lld) \"%s\", 1 thread %d (faces %lld, "
              "%lld) \"%s\"",
              name, THREADS[k], (int)e.status, (long long)e.face, (long long)e.other_face,
              e.message, (int)first->status, (long long)first->face,
              (long long)first->other_face, first->message);
    }
}

/* Unlabelled triangles one per face along x, 10 apart: `alone` triangles in the plane
 * z = 0, then `pairs` pairs of such a triangle and one in the plane x = const whose edge
 * crosses its interior. The first intersecting pair is faces alone and alone + 1. */
static fm_model *crossing_pairs(int alone, int pairs)
{
    fm_model *m = NULL;
    if (fm_model_create(&m) != FM_OK)
        return NULL;
    int64_t next = 0;
    for (int k = 0; k < alone + pairs; k++) {
        const double x = 10.0 * k;
        const double flat[9] = {x, 0, 0, x + 1, 0, 0, x, 1, 0};
        const double cross[9] = {x + 0.25, 0.25, -0.5, x + 0.25, 0.25, 0.5, x + 0.25, -0.5, 0};
        fm_model_add_vertices(m, flat, 3);
        const int64_t a[3] = {next, next + 1, next + 2};
        fm_model_add_face(m, a, 3, 0, FM_UNLABELLED, FM_UNLABELLED);
        next += 3;
        if (k < alone)
            continue;
        fm_model_add_vertices(m, cross, 3);
        const int64_t b[3] = {next, next + 1, next + 2};
        fm_model_add_face(m, b, 3, 0, FM_UNLABELLED, FM_UNLABELLED);
        next += 3;
    }
    return m;
}

/* A copy of m without labels (FM_UNLABELLED on both sides of every face): its regions are
 * found by flood fill and each triangle's sides read from the tets beside it. */
static fm_model *unlabelled_copy(const fm_model *m)
{
    fm_model *u = NULL;
    if (fm_model_create(&u) != FM_OK)
        return NULL;
    fm_model_add_vertices(u, m->xyz, m->num_vertices);
    for (int64_t f = 0; f < m->num_faces; f++)
        fm_model_add_face(u, fm_model_face_vertices(m, f), (int)fm_model_face_size(m, f),
                          m->fragment[f], FM_UNLABELLED, FM_UNLABELLED);
    return u;
}

static fm_model *read_model(const char *dir, const char *name)
{
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/%s.vtp", dir, name);
    fm_model *m = NULL;
    if (read_fragment_vtp(path, &m, err, sizeof err) != 0) {
        printf("%s: not read (%s)\n", path, err);
        return NULL;
    }
    return m;
}

int main(void)
{
    /* the synthetic bad model: the error names the first crossing pair */
    const int alone = 3000, pairs = 400;
    fm_model *bad = crossing_pairs(alone, pairs);
    CHECK(bad != NULL, "the crossing-pairs model was not built");
    if (bad) {
        fm_error e;
        check_error("crossing pairs", bad, &e);
        CHECK(e.status == FM_ERR_INTERSECTING_FACES && e.face == alone &&
                  e.other_face == alone + 1,
              "crossing pairs: error %d on faces %lld and %lld, expected %d on faces %d and %d",
              (int)e.status, (long long)e.face, (long long)e.other_face,
              (int)FM_ERR_INTERSECTING_FACES, alone, alone + 1);
        fm_model_free(bad);
    }

    /* stress models of Data/ */
    static const char *const stress[] = {"twisted_extrusion", "graded_extrusion"};
    for (size_t i = 0; i < sizeof stress / sizeof *stress; i++) {
        fm_model *m = read_model(FRAGMESH_DATA_DIR, stress[i]);
        CHECK(m != NULL, "%s could not be read", stress[i]);
        if (m)
            check_model(stress[i], m, FM_LATTICE_HEXAGONAL, 1, 0);
        fm_model_free(m);
    }

    /* the shared models, when present */
    fm_model *probe = read_model(FRAGMESH_SHARED_DATA, "elephant");
    if (!probe) {
        printf("../shared/data absent: the shared models are not checked\n");
    } else {
        fm_model_free(probe);
        static const char *const shared[] = {"elephant", "couplingdown", "baffles",
                                             "polyhedral_complex", "knot1", "t16"};
        for (size_t i = 0; i < sizeof shared / sizeof *shared; i++) {
            fm_model *m = read_model(FRAGMESH_SHARED_DATA, shared[i]);
            CHECK(m != NULL, "%s could not be read", shared[i]);
            if (m)
                check_model(shared[i], m, FM_LATTICE_HEXAGONAL, 1, i == 0);
            if (m && i == 0) {
                fm_model *u = unlabelled_copy(m);
                CHECK(u != NULL, "the unlabelled copy of %s was not built", shared[i]);
                if (u)
                    check_model("elephant (unlabelled)", u, FM_LATTICE_HEXAGONAL, 1, 0);
                fm_model_free(u);
            }
            fm_model_free(m);
        }
        fm_model *m = read_model(FRAGMESH_SHARED_DATA, "fandisk");
        if (m)
            check_model("fandisk (no lattice, no improvement)", m, FM_LATTICE_NONE, 0, 0);
        fm_model_free(m);
        m = read_model(FRAGMESH_SHARED_DATA, "bad_cow");
        if (m) {
            fm_error e;
            check_error("bad_cow", m, &e);
            CHECK(e.status == FM_ERR_INTERSECTING_FACES, "bad_cow: status %d, expected %d",
                  (int)e.status, (int)FM_ERR_INTERSECTING_FACES);
        }
        fm_model_free(m);
    }
    printf("%s\n", failures ? "FAILED" : "OK");
    return failures ? 1 : 0;
}
