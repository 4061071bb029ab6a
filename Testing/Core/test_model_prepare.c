/*
 * test_model_prepare.c -- merging coincident vertices and numbering patch fragments
 * (fm_model_merge_coincident_vertices, fm_model_assign_patch_fragments).
 *
 *  - merging: random points drawn from a few coordinate values (with -0.0 and 0.0, and
 *    NaN) against a brute-force merge: the same classes, numbered by first occurrence,
 *    the first occurrence's coordinates bit for bit, every face rewritten, an index out
 *    of range left alone;
 *  - a cube given as six quads with their own corners merges to 8 vertices and meshes
 *    (volume 1 by exact tet volumes);
 *  - patches: on the bundled and shared models (labels kept, and labels dropped) the
 *    fragments are the connected components of the relation "share an edge that exactly
 *    these two faces use, with the same region pair", found by a flood fill over a
 *    brute-force edge table and numbered by their first face; a face with a vertex out
 *    of range is named.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "model/model.h"
#include "reference.h"
#include "support_vtp_reader.h"

static void test_merge_random(uint64_t seed)
{
    const double values[5] = {0.0, -0.0, 1.5, -2.25, NAN};
    enum { N = 400, FACES = 150 };
    uint64_t state = seed;
    double xyz[3 * N];
    for (int i = 0; i < 3 * N; i++) {
        const uint64_t r = ref_rand_u64(&state) % 100;
        xyz[i] = values[r < 2 ? 4 : r % 4]; /* NaN rarely */
    }
    int64_t faces[3 * FACES];
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    CHECK(fm_model_add_vertices(m, xyz, N) == FM_OK);
    for (int f = 0; f < FACES; f++) {
        for (int k = 0; k < 3; k++)
            faces[3 * f + k] = (int64_t)(ref_rand_u64(&state) % N);
        if (f == 7)
            faces[3 * f + 1] = N + 5; /* out of range: stays */
        CHECK(fm_model_add_face(m, &faces[3 * f], 3, 0, 0, FM_EXTERIOR) == FM_OK);
    }
    int64_t map[N];
    fm_error e;
    CHECK(fm_model_merge_coincident_vertices(m, map, &e) == FM_OK);

    /* brute force: the first earlier point with == coordinates (NaN equals nothing) */
    int64_t want[N], first_of[N], count = 0;
    for (int i = 0; i < N; i++) {
        int j = 0;
        while (j < i && !(xyz[3 * j] == xyz[3 * i] && xyz[3 * j + 1] == xyz[3 * i + 1] &&
                          xyz[3 * j + 2] == xyz[3 * i + 2]))
            j++;
        if (j == i) {
            first_of[count] = i;
            want[i] = count++;
        } else {
            want[i] = want[j];
        }
    }
    CHECK(fm_model_num_vertices(m) == count);
    for (int i = 0; i < N; i++)
        CHECK(map[i] == want[i]);
    for (int64_t v = 0; v < count; v++)
        CHECK(!memcmp(fm_model_vertex(m, v), &xyz[3 * first_of[v]], 3 * sizeof(double)));
    for (int f = 0; f < FACES; f++)
        for (int k = 0; k < 3; k++) {
            const int64_t old = faces[3 * f + k];
            CHECK(fm_model_face_vertices(m, f)[k] == (old < N ? want[old] : old));
        }
    /* a second merge changes nothing */
    int64_t again[N];
    CHECK(fm_model_merge_coincident_vertices(m, again, &e) == FM_OK);
    CHECK(fm_model_num_vertices(m) == count);
    for (int64_t v = 0; v < count; v++)
        CHECK(again[v] == v);
    fm_model_free(m);
}

static void test_merge_cube(void)
{
    /* each face of the unit cube with its own four corners, outward */
    static const int quads[6][4][3] = {
        {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
        {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}, {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}},
        {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}, {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}};
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    for (int f = 0; f < 6; f++) {
        double xyz[12];
        int64_t v[4];
        for (int k = 0; k < 4; k++) {
            for (int d = 0; d < 3; d++)
                xyz[3 * k + d] = quads[f][k][d] ? 1.0 : (f % 2 ? -0.0 : 0.0); /* some -0.0 */
            v[k] = 4 * f + k;
        }
        CHECK(fm_model_add_vertices(m, xyz, 4) == FM_OK);
        CHECK(fm_model_add_face(m, v, 4, f, FM_EXTERIOR, 0) == FM_OK);
    }
    fm_error e;
    fm_mesh *mesh = NULL;
    CHECK(fm_mesh_build(m, NULL, &mesh, &e) != FM_OK); /* not conforming before the merge */
    CHECK(fm_model_merge_coincident_vertices(m, NULL, &e) == FM_OK);
    CHECK(fm_model_num_vertices(m) == 8);
    const fm_status s = fm_mesh_build(m, NULL, &mesh, &e);
    if (s != FM_OK)
        fprintf(stderr, "merged cube: %s\n", e.message);
    CHECK(s == FM_OK);
    double volume = 0;
    const double *p = fm_mesh_points(mesh);
    const int64_t *t = fm_mesh_tets(mesh);
    for (int64_t k = 0; k < fm_mesh_num_tets(mesh); k++)
        volume += ref_tet_volume6(&p[3 * t[4 * k]], &p[3 * t[4 * k + 1]], &p[3 * t[4 * k + 2]],
                                  &p[3 * t[4 * k + 3]]) / 6.0;
    CHECK(fabs(volume - 1.0) < 1e-12);
    fm_mesh_free(mesh);
    fm_model_free(m);
}

typedef struct {
    int64_t a, b, face;
} edge_use;

static int compare_use(const void *pa, const void *pb)
{
    const edge_use *x = pa, *y = pb;
    if (x->a != y->a)
        return x->a < y->a ? -1 : 1;
    if (x->b != y->b)
        return x->b < y->b ? -1 : 1;
    return x->face < y->face ? -1 : (x->face > y->face);
}

/* The expected patch of every face: a flood fill from each face in order over the
 * neighbours through edges that exactly two uses share, with equal region pairs. */
static void reference_patches(const fm_model *m, int32_t *patch)
{
    int64_t nu = 0;
    for (int64_t f = 0; f < m->num_faces; f++)
        nu += fm_model_face_size(m, f);
    edge_use *uses = malloc((size_t)(nu ? nu : 1) * sizeof *uses);
    nu = 0;
    for (int64_t f = 0; f < m->num_faces; f++) {
        const int64_t n = fm_model_face_size(m, f), *v = fm_model_face_vertices(m, f);
        for (int64_t i = 0; i < n; i++) {
            const int64_t a = v[i], b = v[(i + 1) % n];
            uses[nu++] = (edge_use){a < b ? a : b, a < b ? b : a, f};
        }
    }
    qsort(uses, (size_t)nu, sizeof *uses, compare_use);
    /* neighbour lists: for a group of exactly two uses, each face lists the other */
    int64_t *adj = malloc((size_t)(2 * nu + 1) * sizeof *adj), na = 0;
    for (int64_t i = 0; i < nu;) {
        int64_t j = i;
        while (j < nu && uses[j].a == uses[i].a && uses[j].b == uses[i].b)
            j++;
        const int64_t f = uses[i].face, g = uses[i + 1 < nu ? i + 1 : i].face;
        if (j - i == 2 && m->region_positive[f] == m->region_positive[g] &&
            m->region_negative[f] == m->region_negative[g]) {
            adj[na++] = f;
            adj[na++] = g;
        }
        i = j;
    }
    /* the pairs as neighbour lists per face */
    const int64_t nf = m->num_faces;
    int64_t *start = calloc((size_t)nf + 2, sizeof *start);
    int64_t *next_of = malloc((size_t)(na + 1) * sizeof *next_of);
    for (int64_t k = 0; k < na; k++)
        start[adj[k] + 2]++;
    for (int64_t f = 0; f < nf; f++)
        start[f + 2] += start[f + 1];
    for (int64_t k = 0; k < na; k += 2) {
        next_of[start[adj[k] + 1]++] = adj[k + 1];
        next_of[start[adj[k + 1] + 1]++] = adj[k];
    }
    int64_t *stack = malloc((size_t)(nf + 1) * sizeof *stack);
    for (int64_t f = 0; f < nf; f++)
        patch[f] = -1;
    int32_t next = 0;
    for (int64_t f = 0; f < nf; f++) {
        if (patch[f] >= 0)
            continue;
        int64_t top = 0;
        stack[top++] = f;
        patch[f] = next;
        while (top > 0) {
            const int64_t g = stack[--top];
            for (int64_t k = start[g]; k < start[g + 1]; k++) {
                const int64_t h = next_of[k];
                if (patch[h] < 0) {
                    patch[h] = next;
                    stack[top++] = h;
                }
            }
        }
        next++;
    }
    free(start);
    free(next_of);
    free(stack);
    free(adj);
    free(uses);
}

static void test_patches(const char *path, int drop_labels)
{
    char err[256];
    fm_model *m = NULL;
    if (read_fragment_vtp(path, &m, err, sizeof err) != 0) {
        fprintf(stderr, "cannot read %s: %s\n", path, err);
        return;
    }
    if (drop_labels)
        for (int64_t f = 0; f < m->num_faces; f++)
            m->region_positive[f] = m->region_negative[f] = FM_UNLABELLED;
    int32_t *want = malloc((size_t)(m->num_faces + 1) * sizeof *want);
    reference_patches(m, want);
    fm_error e;
    CHECK(fm_model_assign_patch_fragments(m, &e) == FM_OK);
    int64_t wrong = 0;
    int32_t count = 0;
    for (int64_t f = 0; f < m->num_faces; f++) {
        wrong += m->fragment[f] != want[f];
        count = want[f] + 1 > count ? want[f] + 1 : count;
    }
    if (wrong)
        fprintf(stderr, "%s: %lld faces in the wrong patch\n", path, (long long)wrong);
    CHECK(wrong == 0);
    printf("%s%s: %lld faces, %d patches\n", path, drop_labels ? " (unlabelled)" : "",
           (long long)m->num_faces, count);
    free(want);
    fm_model_free(m);
}

static void test_patch_errors(void)
{
    fm_model *m = NULL;
    const double xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const int64_t good[3] = {0, 1, 2}, bad[3] = {0, 1, 3};
    CHECK(fm_model_create(&m) == FM_OK);
    CHECK(fm_model_add_vertices(m, xyz, 3) == FM_OK);
    CHECK(fm_model_add_face(m, good, 3, 0, 0, FM_EXTERIOR) == FM_OK);
    CHECK(fm_model_add_face(m, bad, 3, 0, 0, FM_EXTERIOR) == FM_OK);
    fm_error e;
    CHECK(fm_model_assign_patch_fragments(m, &e) == FM_ERR_INDEX_RANGE);
    CHECK(e.face == 1 && e.vertex == 3 && strstr(e.message, "face 1"));
    fm_model_free(m);
    CHECK(fm_model_assign_patch_fragments(NULL, &e) == FM_ERR_ARGUMENT);
    CHECK(fm_model_merge_coincident_vertices(NULL, NULL, &e) == FM_ERR_ARGUMENT);
}

int main(void)
{
    for (uint64_t s = 1; s <= 20; s++)
        test_merge_random(s);
    test_merge_cube();
    static const char *bundled[] = {"two_cubes",  "nested_cubes", "layered_fault_box",
                                    "three_fins", "box_dangling_square", "dangling_fault"};
    char path[1024];
    for (size_t i = 0; i < sizeof bundled / sizeof *bundled; i++) {
        snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_DATA_DIR, bundled[i]);
        test_patches(path, 0);
        test_patches(path, 1);
    }
    static const char *shared[] = {"layers_fault", "baffles", "t16", "polyhedral_complex"};
    for (size_t i = 0; i < sizeof shared / sizeof *shared; i++) {
        snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_SHARED_DATA, shared[i]);
        FILE *f = fopen(path, "r");
        if (!f)
            continue; /* the bundled models above still ran */
        fclose(f);
        test_patches(path, 0);
    }
    test_patch_errors();
    return ref_report("test_model_prepare");
}
