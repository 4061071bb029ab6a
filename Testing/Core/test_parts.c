/*
 * test_parts.c -- a mesh built in parts (fm_interfaces_build, fm_part_build,
 * fm_part_global_ids) is one valid, conforming mesh.
 *
 * Data/layered_fault_box (6 regions) and, when ../shared/data is present, layers_fault
 * (8 regions) are split into 2 and 3 parts (contiguous groups of region ids), every part
 * is built, and the test checks, without trusting the code under test's bookkeeping:
 *   - each part mesh with the independent checker (support_mesh_check.c) against the
 *     part's own model: the interface triangles that bound its regions, the regions of
 *     other parts exterior, and its regions' volumes the sidecar's;
 *   - the global ids: the same id <=> bit-identical coordinates, across all parts, and a
 *     shared point's id names the interface point with its coordinates;
 *   - every part triangle is an interface triangle (found by its three global ids), and
 *     an interface triangle between two parts is in both, an outer or inner one in its
 *     part only, exactly once;
 *   - the union (points merged by global id, triangles once) with the checker against
 *     the whole model's interface triangles and the sidecar's region volumes: one valid,
 *     conforming mesh;
 *   - the union's tet count against the one-process build's (printed; the parts keep the
 *     lattice farther from their frozen triangles, so the union has fewer tets: at least
 *     half is asserted).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "support_mesh_check.h"
#include "support_vtp_reader.h"

#ifndef FRAGMESH_SHARED_DATA
#define FRAGMESH_SHARED_DATA "../shared/data"
#endif
#ifndef FRAGMESH_DATA_DIR
#define FRAGMESH_DATA_DIR "Data"
#endif

static int failures = 0;
#define CHECK(cond, ...)                                                                  \
    do {                                                                                  \
        if (!(cond)) {                                                                    \
            failures++;                                                                   \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                                  \
            printf(__VA_ARGS__);                                                          \
            printf("\n");                                                                 \
        }                                                                                 \
    } while (0)

/* The sidecar's region_volumes (n of them, at most max). */
static int read_volumes(const char *path, double *v, int max)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    static char text[1 << 16];
    const size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = 0;
    const char *p = strstr(text, "\"region_volumes\"");
    if (!p || !(p = strchr(p, '[')))
        return -1;
    int n = 0;
    for (p++; n < max;) {
        char *end;
        const double x = strtod(p, &end);
        if (end == p)
            break;
        v[n++] = x;
        p = end;
        while (*p == ',' || *p == ' ' || *p == '\n' || *p == '\r' || *p == '\t')
            p++;
    }
    return n;
}

/* Interface triangles by their sorted global ids. */
typedef struct keyed {
    int64_t v[3];
    int64_t index;
} keyed;

static int compare_keyed(const void *a, const void *b)
{
    const keyed *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x->v[k] != y->v[k])
            return x->v[k] < y->v[k] ? -1 : 1;
    return 0;
}

static void sort3(int64_t *v)
{
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2 - i; j++)
            if (v[j] > v[j + 1]) {
                const int64_t t = v[j];
                v[j] = v[j + 1];
                v[j + 1] = t;
            }
}

typedef struct id_point {
    int64_t id;
    double x[3];
} id_point;

static int by_id(const void *a, const void *b)
{
    const id_point *x = a, *y = b;
    return (x->id > y->id) - (x->id < y->id);
}

static int by_xyz(const void *a, const void *b)
{
    const id_point *x = a, *y = b;
    const int c = memcmp(x->x, y->x, sizeof x->x);
    return c ? c : by_id(a, b);
}

/* The model of the triangles t with keep[t] as check_model arrays (faces in triangle
 * order, face_of[t] their index), with region map region_to[r] (-1: exterior); its
 * vertices are the nv points xyz, interface point v being vertex local[v] (NULL: the
 * identity). */
typedef struct tri_model {
    int64_t n, *offsets, *vertices;
    int32_t *fragment, *positive, *negative;
    check_model cm;
} tri_model;

static void tri_model_make(tri_model *m, const fm_interfaces *ifc, const uint8_t *keep,
                           const int32_t *region_to, int64_t *face_of, const int64_t *local,
                           int64_t nv, const double *xyz)
{
    const int64_t nt = fm_interfaces_num_triangles(ifc);
    const int64_t *tri = fm_interfaces_triangles(ifc);
    const int32_t *frag = fm_interfaces_triangle_fragments(ifc),
                  *pos = fm_interfaces_triangle_region_positive(ifc),
                  *neg = fm_interfaces_triangle_region_negative(ifc);
    m->offsets = malloc((size_t)(nt + 1) * sizeof *m->offsets);
    m->vertices = malloc((size_t)(3 * nt + 1) * sizeof *m->vertices);
    m->fragment = malloc((size_t)(nt + 1) * sizeof *m->fragment);
    m->positive = malloc((size_t)(nt + 1) * sizeof *m->positive);
    m->negative = malloc((size_t)(nt + 1) * sizeof *m->negative);
    m->n = 0;
    m->offsets[0] = 0;
    for (int64_t t = 0; t < nt; t++) {
        face_of[t] = -1;
        if (!keep[t])
            continue;
        face_of[t] = m->n;
        for (int k = 0; k < 3; k++)
            m->vertices[3 * m->n + k] = local ? local[tri[3 * t + k]] : tri[3 * t + k];
        m->fragment[m->n] = frag[t];
        m->positive[m->n] = pos[t] >= 0 ? region_to[pos[t]] : -1;
        m->negative[m->n] = neg[t] >= 0 ? region_to[neg[t]] : -1;
        m->n++;
        m->offsets[m->n] = 3 * m->n;
    }
    m->cm = (check_model){nv, xyz, m->n,
                          m->offsets, m->vertices, m->fragment, m->positive, m->negative};
}

static void tri_model_free(tri_model *m)
{
    free(m->offsets);
    free(m->vertices);
    free(m->fragment);
    free(m->positive);
    free(m->negative);
}

/* The one-process build's tet count for the model at vtp, with the options of run. */
static int64_t whole_tets(const char *vtp)
{
    fm_model *model = NULL;
    char err[512];
    if (read_fragment_vtp(vtp, &model, err, sizeof err) != 0)
        return 0;
    fm_options o;
    fm_options_default(&o);
    o.lattice = FM_LATTICE_HEXAGONAL;
    fm_mesh *whole = NULL;
    fm_error e;
    const fm_status s = fm_mesh_build(model, &o, &whole, &e);
    CHECK(s == FM_OK, "%s: one-process build: %s", vtp, e.message);
    const int64_t n = fm_mesh_num_tets(whole);
    fm_mesh_free(whole);
    fm_model_free(model);
    return n;
}

static void run(const char *name, const char *vtp, const char *json, int K, int64_t one)
{
    fm_model *model = NULL;
    char err[512];
    if (read_fragment_vtp(vtp, &model, err, sizeof err) != 0) {
        CHECK(0, "%s: %s", vtp, err);
        return;
    }
    double volumes[64];
    const int R = read_volumes(json, volumes, 64);
    CHECK(R >= 2, "%s: no region volumes", json);
    if (R < 2) {
        fm_model_free(model);
        return;
    }
    fm_options o;
    fm_options_default(&o);
    o.lattice = FM_LATTICE_HEXAGONAL;
    fm_error e;
    fm_status s;
    int32_t part_of[64];
    for (int r = 0; r < R; r++)
        part_of[r] = (int32_t)(r * K / R);
    fm_interfaces *ifc = NULL;
    s = fm_interfaces_build(model, &o, part_of, R, &ifc, &e);
    CHECK(s == FM_OK, "%s: interface stage: %s", name, e.message);
    if (s != FM_OK) {
        fm_model_free(model);
        return;
    }
    const int64_t ni = fm_interfaces_num_points(ifc), nt = fm_interfaces_num_triangles(ifc);
    const double *ixyz = fm_interfaces_points(ifc);
    const int64_t *itri = fm_interfaces_triangles(ifc);
    const int32_t *ipos = fm_interfaces_triangle_region_positive(ifc),
                  *ineg = fm_interfaces_triangle_region_negative(ifc);
    keyed *table = malloc((size_t)nt * sizeof *table);
    for (int64_t t = 0; t < nt; t++) {
        memcpy(table[t].v, &itri[3 * t], sizeof table[t].v);
        sort3(table[t].v);
        table[t].index = t;
    }
    qsort(table, (size_t)nt, sizeof *table, compare_keyed);

    fm_mesh *mesh[3] = {NULL, NULL, NULL};
    int64_t *ids[3] = {NULL, NULL, NULL}, first = ni, total_tets = 0, total_points = 0;
    int64_t *seen = calloc((size_t)nt * K, sizeof *seen); /* per (triangle, part) */
    int64_t *part_face = malloc((size_t)nt * sizeof *part_face);
    uint8_t *keep = malloc((size_t)nt);
    int attempts = 0;
    for (int p = 0; p < K; p++) {
        fm_part_report rep;
        s = fm_part_build(ifc, p, &o, &rep, &mesh[p], &e);
        CHECK(s == FM_OK, "%s, %d parts: part %d: %s", name, K, p, e.message);
        if (s != FM_OK)
            continue;
        attempts += rep.attempts;
        const int64_t np = fm_mesh_num_points(mesh[p]), shared = fm_part_num_shared_points(ifc, p);
        ids[p] = malloc((size_t)np * sizeof *ids[p]);
        s = fm_part_global_ids(ifc, p, mesh[p], first, ids[p], &e);
        CHECK(s == FM_OK, "%s: part %d: global ids: %s", name, p, e.message);
        first += np - shared;
        total_points += np;
        total_tets += fm_mesh_num_tets(mesh[p]);
        const double *x = fm_mesh_points(mesh[p]);
        for (int64_t i = 0; i < np; i++)
            if (ids[p][i] < ni)
                CHECK(!memcmp(&x[3 * i], &ixyz[3 * ids[p][i]], 3 * sizeof *x),
                      "%s: part %d point %lld is not interface point %lld", name, p,
                      (long long)i, (long long)ids[p][i]);

        /* the part's own model and the mesh in its terms */
        int32_t region_to[64], nlocal = 0;
        double local_volumes[64];
        for (int r = 0; r < R; r++) {
            region_to[r] = part_of[r] == p ? nlocal : -1;
            if (part_of[r] == p)
                local_volumes[nlocal++] = volumes[r];
        }
        for (int64_t t = 0; t < nt; t++)
            keep[t] = (ipos[t] >= 0 && part_of[ipos[t]] == p) || (ineg[t] >= 0 && part_of[ineg[t]] == p);
        /* the part's vertices: its shared points, by their ids */
        int64_t *local = malloc((size_t)ni * sizeof *local);
        for (int64_t v = 0; v < ni; v++)
            local[v] = -1;
        for (int64_t i = 0; i < shared; i++)
            local[ids[p][i]] = i;
        for (int64_t t = 0; t < nt; t++)
            for (int k = 0; k < 3 && keep[t]; k++)
                CHECK(local[itri[3 * t + k]] >= 0, "%s: part %d lacks point %lld of its "
                      "interface triangle %lld", name, p, (long long)itri[3 * t + k],
                      (long long)t);
        tri_model pm;
        tri_model_make(&pm, ifc, keep, region_to, part_face, local, shared, x);
        free(local);
        const int64_t ntri = fm_mesh_num_triangles(mesh[p]), ntet = fm_mesh_num_tets(mesh[p]);
        const int64_t *tri = fm_mesh_triangles(mesh[p]);
        int64_t *tri_face = malloc((size_t)(ntri + 1) * sizeof *tri_face);
        int32_t *tp = malloc((size_t)(ntri + 1) * sizeof *tp), *tn = malloc((size_t)(ntri + 1) * sizeof *tn);
        int32_t *tr = malloc((size_t)(ntet + 1) * sizeof *tr);
        for (int64_t i = 0; i < ntri; i++) {
            keyed k;
            for (int c = 0; c < 3; c++)
                k.v[c] = ids[p][tri[3 * i + c]];
            sort3(k.v);
            const keyed *hit = bsearch(&k, table, (size_t)nt, sizeof *table, compare_keyed);
            CHECK(hit != NULL, "%s: part %d triangle %lld (ids %lld %lld %lld) is no interface "
                  "triangle", name, p, (long long)i, (long long)k.v[0], (long long)k.v[1],
                  (long long)k.v[2]);
            const int64_t t = hit ? hit->index : 0;
            if (hit)
                seen[t * K + p]++;
            tri_face[i] = hit ? part_face[t] : -1;
            tp[i] = fm_mesh_triangle_region_positive(mesh[p])[i];
            tn[i] = fm_mesh_triangle_region_negative(mesh[p])[i];
            CHECK(!hit || (tp[i] == ipos[t] && tn[i] == ineg[t]),
                  "%s: part %d triangle %lld: sides %d %d, the interface's %d %d", name, p,
                  (long long)i, tp[i], tn[i], ipos[t], ineg[t]);
            tp[i] = tp[i] >= 0 ? region_to[tp[i]] : -1;
            tn[i] = tn[i] >= 0 ? region_to[tn[i]] : -1;
        }
        for (int64_t t = 0; t < ntet; t++)
            tr[t] = region_to[fm_mesh_tet_regions(mesh[p])[t]];
        check_mesh cmesh = {np, x, ntet, fm_mesh_tets(mesh[p]), tr, ntri, tri, tri_face,
                            fm_mesh_triangle_fragments(mesh[p]), tp, tn};
        char report[4096];
        const int bad = check_mesh_arrays(&pm.cm, &cmesh, local_volumes, nlocal, NULL, report,
                                          sizeof report);
        CHECK(bad == 0, "%s, %d parts: part %d fails the checker:\n%s", name, K, p, report);
        free(tri_face);
        free(tp);
        free(tn);
        free(tr);
        tri_model_free(&pm);
    }
    /* every interface triangle in the parts of its sides, once each */
    for (int64_t t = 0; t < nt; t++)
        for (int p = 0; p < K; p++) {
            const int want = (ipos[t] >= 0 && part_of[ipos[t]] == p) ||
                             (ineg[t] >= 0 && part_of[ineg[t]] == p);
            CHECK(!mesh[p] || seen[t * K + p] == want,
                  "%s, %d parts: interface triangle %lld is %lld times in part %d, expected %d",
                  name, K, (long long)t, (long long)seen[t * K + p], p, want);
        }
    /* global ids: the same id <=> the same coordinates */
    id_point *all = malloc((size_t)(total_points + 1) * sizeof *all);
    int64_t n = 0;
    for (int p = 0; p < K; p++)
        for (int64_t i = 0; mesh[p] && ids[p] && i < fm_mesh_num_points(mesh[p]); i++) {
            all[n].id = ids[p][i];
            memcpy(all[n].x, &fm_mesh_points(mesh[p])[3 * i], sizeof all[n].x);
            n++;
        }
    qsort(all, (size_t)n, sizeof *all, by_id);
    int64_t distinct = 0;
    for (int64_t i = 0; i < n; i++) {
        distinct += i == 0 || all[i].id != all[i - 1].id;
        if (i > 0 && all[i].id == all[i - 1].id)
            CHECK(!memcmp(all[i].x, all[i - 1].x, sizeof all[i].x),
                  "%s: id %lld has two positions", name, (long long)all[i].id);
    }
    CHECK(distinct == first, "%s: %lld distinct ids, %lld expected", name, (long long)distinct,
          (long long)first);
    qsort(all, (size_t)n, sizeof *all, by_xyz);
    for (int64_t i = 1; i < n; i++)
        if (!memcmp(all[i].x, all[i - 1].x, sizeof all[i].x))
            CHECK(all[i].id == all[i - 1].id, "%s: ids %lld and %lld at one position", name,
                  (long long)all[i - 1].id, (long long)all[i].id);
    free(all);

    /* the union against the whole model's interface triangles */
    if (mesh[0] && mesh[K - 1] && ids[0] && ids[K - 1]) {
        double *uxyz = malloc((size_t)first * 3 * sizeof *uxyz);
        int64_t *utets = malloc((size_t)(4 * total_tets + 1) * sizeof *utets);
        int32_t *uregion = malloc((size_t)(total_tets + 1) * sizeof *uregion);
        int64_t ut = 0;
        for (int p = 0; p < K; p++) {
            if (!mesh[p] || !ids[p])
                continue;
            for (int64_t i = 0; i < fm_mesh_num_points(mesh[p]); i++)
                memcpy(&uxyz[3 * ids[p][i]], &fm_mesh_points(mesh[p])[3 * i], 3 * sizeof *uxyz);
            for (int64_t t = 0; t < fm_mesh_num_tets(mesh[p]); t++, ut++) {
                for (int c = 0; c < 4; c++)
                    utets[4 * ut + c] = ids[p][fm_mesh_tets(mesh[p])[4 * t + c]];
                uregion[ut] = fm_mesh_tet_regions(mesh[p])[t];
            }
        }
        int32_t identity[64];
        for (int r = 0; r < R; r++)
            identity[r] = r;
        memset(keep, 1, (size_t)nt);
        tri_model whole_model;
        tri_model_make(&whole_model, ifc, keep, identity, part_face, NULL, ni, ixyz);
        int64_t *faces = malloc((size_t)nt * sizeof *faces);
        for (int64_t t = 0; t < nt; t++)
            faces[t] = t;
        check_mesh um = {first, uxyz, ut, utets, uregion, nt, itri, faces,
                         fm_interfaces_triangle_fragments(ifc), ipos, ineg};
        char report[4096];
        const int bad = check_mesh_arrays(&whole_model.cm, &um, volumes, R, NULL, report,
                                          sizeof report);
        CHECK(bad == 0, "%s, %d parts: the union fails the checker:\n%s", name, K, report);
        free(faces);
        tri_model_free(&whole_model);
        free(uxyz);
        free(utets);
        free(uregion);
    }
    printf("%s, %d parts: %lld interface points, %lld interface triangles; union %lld tets, "
           "one process %lld (ratio %.3f); %d builds for %d parts\n",
           name, K, (long long)ni, (long long)nt, (long long)total_tets, (long long)one,
           one ? (double)total_tets / (double)one : 0.0, attempts, K);
    CHECK(one > 0 && 2 * total_tets >= one, "%s: the union has %lld tets, the whole %lld", name,
          (long long)total_tets, (long long)one);
    for (int p = 0; p < K; p++) {
        fm_mesh_free(mesh[p]);
        free(ids[p]);
    }
    free(seen);
    free(part_face);
    free(keep);
    free(table);
    fm_interfaces_free(ifc);
    fm_model_free(model);
}

/* The refusals: a wrong region count, a negative part, a part out of range, the global
 * ids of another part's mesh. */
static void api_errors(void)
{
    fm_model *model = NULL;
    char err[512];
    if (read_fragment_vtp(FRAGMESH_DATA_DIR "/two_cubes.vtp", &model, err, sizeof err) != 0) {
        CHECK(0, "two_cubes: %s", err);
        return;
    }
    fm_options o;
    fm_options_default(&o);
    o.lattice = FM_LATTICE_HEXAGONAL;
    fm_interfaces *ifc = NULL;
    fm_error e;
    const int32_t one[1] = {0}, negative[2] = {0, -1}, two[2] = {0, 1};
    CHECK(fm_interfaces_build(model, &o, one, 1, &ifc, &e) == FM_ERR_ARGUMENT && !ifc,
          "one part for a two-region model was accepted");
    CHECK(fm_interfaces_build(model, &o, negative, 2, &ifc, &e) == FM_ERR_ARGUMENT && !ifc,
          "a negative part was accepted");
    CHECK(fm_interfaces_build(model, &o, two, 2, &ifc, &e) == FM_OK, "two_cubes: %s", e.message);
    fm_mesh *m = NULL;
    CHECK(fm_part_build(ifc, 2, &o, NULL, &m, &e) == FM_ERR_ARGUMENT && !m,
          "part 2 of 2 was built");
    CHECK(fm_part_build(ifc, 0, &o, NULL, &m, &e) == FM_OK, "two_cubes part 0: %s", e.message);
    int64_t *ids = malloc((size_t)(fm_mesh_num_points(m) + 1) * sizeof *ids);
    CHECK(fm_part_global_ids(ifc, 1, m, fm_interfaces_num_points(ifc), ids, &e) ==
              FM_ERR_ARGUMENT,
          "part 1's global ids were given to part 0's mesh");
    printf("api errors: %s\n", e.message);
    free(ids);
    fm_mesh_free(m);
    fm_interfaces_free(ifc);
    fm_model_free(model);
}

int main(void)
{
    api_errors();
    const int64_t box = whole_tets(FRAGMESH_DATA_DIR "/layered_fault_box.vtp");
    for (int K = 2; K <= 3; K++)
        run("layered_fault_box", FRAGMESH_DATA_DIR "/layered_fault_box.vtp",
            FRAGMESH_DATA_DIR "/layered_fault_box.json", K, box);
    FILE *f = fopen(FRAGMESH_SHARED_DATA "/layers_fault.vtp", "rb");
    if (f) {
        fclose(f);
        const int64_t layers = whole_tets(FRAGMESH_SHARED_DATA "/layers_fault.vtp");
        for (int K = 2; K <= 3; K++)
            run("layers_fault", FRAGMESH_SHARED_DATA "/layers_fault.vtp",
                FRAGMESH_SHARED_DATA "/layers_fault.json", K, layers);
    } else {
        printf("layers_fault: %s/layers_fault.vtp is absent, skipped\n", FRAGMESH_SHARED_DATA);
    }
    printf("%s: %d failures\n", failures ? "FAIL" : "PASS", failures);
    return failures ? 1 : 0;
}
