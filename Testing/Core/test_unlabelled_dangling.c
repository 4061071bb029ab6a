/*
 * test_unlabelled_dangling.c -- unlabelled models (FM_UNLABELLED on every face, the
 * regions found by flood fill) with faces that have free edges (edges no other face uses).
 *
 *  - a unit box with two dangling horizontal sheets inside it, and the same box with a
 *    tilted sheet of six triangles around an inner vertex: each validates and meshes
 *    (no lattice without improvement, and the cubic, hexagonal and adaptive lattices with
 *    improvement) into a mesh the independent checker accepts against the labels the
 *    test gives from the construction (the box's sides exterior outside and region 0
 *    inside, every sheet region 0 on both sides) and the box's volume; every triangle of
 *    a sheet has region 0 on both sides, every sheet face is covered, and every point
 *    lies in some tet; a notched box (not convex) with a tilted sheet, the same checks
 *    but the last (the lattices' inside test counts the sheet's crossings, and the
 *    number of lattice points it leaves outside every tet is printed);
 *  - the box with one side missing, alone and with a sheet inside it, is refused by the
 *    validation (FM_ERR_OPEN_REGION) naming an edge that the test finds, by counting the
 *    faces' sides, to be used by one face only, and that face;
 *  - a closed box with a sheet outside it validates (the box encloses a region) and is
 *    refused by fm_mesh_build naming a sheet face and a free edge of the sheet;
 *  - a closed box next to an open one: the same, naming a free edge of the open box (an
 *    edge of its missing side); and an open box sharing a side with a closed one;
 *  - the shared model baffles (two boxes, dangling baffles with free edges) with its
 *    labels removed meshes, and every triangle's sides are its face's labels up to one
 *    renumbering of the regions.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "model/model.h"
#include "reference.h"
#include "support_mesh_check.h"
#include "support_vtp_reader.h"

#define MAXV 64
#define MAXF 64

typedef struct model {
    double xyz[3 * MAXV];
    int64_t nv;
    int64_t offs[MAXF + 1], fv[4 * MAXF];
    int32_t frag[MAXF], rp[MAXF], rn[MAXF]; /* the labels the construction implies */
    int64_t nf;
    int64_t first_sheet; /* faces from here on are sheets (dangling or outside) */
} model;

static int64_t vertex(model *m, double x, double y, double z)
{
    for (int64_t i = 0; i < m->nv; i++)
        if (m->xyz[3 * i] == x && m->xyz[3 * i + 1] == y && m->xyz[3 * i + 2] == z)
            return i;
    m->xyz[3 * m->nv] = x;
    m->xyz[3 * m->nv + 1] = y;
    m->xyz[3 * m->nv + 2] = z;
    return m->nv++;
}

static void face(model *m, const int64_t *v, int n, int32_t rp, int32_t rn)
{
    m->offs[m->nf + 1] = m->offs[m->nf] + n;
    memcpy(&m->fv[m->offs[m->nf]], v, (size_t)n * sizeof *v);
    m->frag[m->nf] = (int32_t)m->nf;
    m->rp[m->nf] = rp;
    m->rn[m->nf] = rn;
    m->nf++;
}

/* The sides of the box lo..hi as quads with outward normals (exterior positive, region
 * `in` negative), but the sides in the mask `skip` (bit 2 * axis + (0 low, 1 high)). */
static void box(model *m, const double *lo, const double *hi, int32_t in, unsigned skip)
{
    for (int axis = 0; axis < 3; axis++)
        for (int side = 0; side < 2; side++) {
            if (skip >> (2 * axis + side) & 1)
                continue;
            const int a = (axis + 1) % 3, b = (axis + 2) % 3;
            static const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
            int64_t v[4];
            for (int k = 0; k < 4; k++) {
                double p[3];
                p[axis] = side ? hi[axis] : lo[axis];
                p[a] = corner[k][0] ? hi[a] : lo[a];
                p[b] = corner[k][1] ? hi[b] : lo[b];
                v[side ? k : 3 - k] = vertex(m, p[0], p[1], p[2]);
            }
            face(m, v, 4, FM_EXTERIOR, in);
        }
}

/* A horizontal rectangular sheet [x0, x1] x [y0, y1] at height z. */
static void sheet(model *m, double x0, double x1, double y0, double y1, double z, int32_t r)
{
    const int64_t v[4] = {vertex(m, x0, y0, z), vertex(m, x1, y0, z), vertex(m, x1, y1, z),
                          vertex(m, x0, y1, z)};
    face(m, v, 4, r, r);
}

static void init(model *m)
{
    memset(m, 0, sizeof *m);
}

static const double unit_lo[3] = {0, 0, 0}, unit_hi[3] = {1, 1, 1};

static void make_two_sheets(model *m)
{
    init(m);
    box(m, unit_lo, unit_hi, 0, 0);
    m->first_sheet = m->nf;
    sheet(m, 0.2, 0.7, 0.2, 0.8, 0.3, 0);
    sheet(m, 0.3, 0.9, 0.1, 0.6, 0.6, 0);
}

/* A tilted hexagonal sheet of six triangles around an inner vertex: its inner edges are
 * used twice, its border edges once. */
static void make_tilted_sheet(model *m)
{
    init(m);
    box(m, unit_lo, unit_hi, 0, 0);
    m->first_sheet = m->nf;
    const int64_t c = vertex(m, 0.5, 0.45, 0.5);
    static const double ring[6][3] = {{0.8, 0.45, 0.62}, {0.65, 0.75, 0.56}, {0.35, 0.75, 0.44},
                                      {0.2, 0.45, 0.38}, {0.35, 0.15, 0.44}, {0.65, 0.15, 0.56}};
    int64_t rv[6];
    for (int k = 0; k < 6; k++)
        rv[k] = vertex(m, ring[k][0], ring[k][1], ring[k][2]);
    for (int k = 0; k < 6; k++) {
        const int64_t t[3] = {c, rv[k], rv[(k + 1) % 6]};
        face(m, t, 3, 0, 0);
    }
}

/* A planar polygon through the points, turned so that its normal (Newell's) has a
 * positive component along `out`; the exterior on that side, region `in` on the other. */
static void face_out(model *m, const double (*p)[3], int n, const double *out, int32_t in)
{
    int64_t v[8];
    double nw[3] = {0, 0, 0};
    for (int k = 0; k < n; k++) {
        v[k] = vertex(m, p[k][0], p[k][1], p[k][2]);
        const double *a = p[k], *b = p[(k + 1) % n];
        nw[0] += (a[1] - b[1]) * (a[2] + b[2]);
        nw[1] += (a[2] - b[2]) * (a[0] + b[0]);
        nw[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    int64_t w[8];
    const int flip = nw[0] * out[0] + nw[1] * out[1] + nw[2] * out[2] < 0;
    for (int k = 0; k < n; k++)
        w[k] = v[flip ? n - 1 - k : k];
    face(m, w, n, FM_EXTERIOR, in);
}

/* The box [0,3] x [0,1] x [0,1] without the notch [1,2] x [0,1] x [0.5,1] (volume 2.5),
 * with a tilted sheet in its right part that a ray along +x from the notch crosses. */
static void make_notched(model *m)
{
    init(m);
    static const double xm[3] = {-1, 0, 0}, xp[3] = {1, 0, 0}, ym[3] = {0, -1, 0},
                        yp[3] = {0, 1, 0}, zm[3] = {0, 0, -1}, zp[3] = {0, 0, 1};
    for (int side = 0; side < 2; side++) { /* the U-shaped front (y = 0) and back (y = 1) */
        const double y = side;
        const double u[8][3] = {{0, y, 0}, {3, y, 0},   {3, y, 1},   {2, y, 1},
                                {2, y, 0.5}, {1, y, 0.5}, {1, y, 1}, {0, y, 1}};
        face_out(m, u, 8, side ? yp : ym, 0);
    }
    const double bottom[4][3] = {{0, 0, 0}, {3, 0, 0}, {3, 1, 0}, {0, 1, 0}};
    const double left[4][3] = {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};
    const double right[4][3] = {{3, 0, 0}, {3, 1, 0}, {3, 1, 1}, {3, 0, 1}};
    const double top0[4][3] = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const double top1[4][3] = {{2, 0, 1}, {3, 0, 1}, {3, 1, 1}, {2, 1, 1}};
    const double wall0[4][3] = {{1, 0, 0.5}, {1, 1, 0.5}, {1, 1, 1}, {1, 0, 1}};
    const double wall1[4][3] = {{2, 0, 0.5}, {2, 1, 0.5}, {2, 1, 1}, {2, 0, 1}};
    const double floor[4][3] = {{1, 0, 0.5}, {2, 0, 0.5}, {2, 1, 0.5}, {1, 1, 0.5}};
    face_out(m, bottom, 4, zm, 0);
    face_out(m, left, 4, xm, 0);
    face_out(m, right, 4, xp, 0);
    face_out(m, top0, 4, zp, 0);
    face_out(m, top1, 4, zp, 0);
    face_out(m, wall0, 4, xp, 0);
    face_out(m, wall1, 4, xm, 0);
    face_out(m, floor, 4, zp, 0);
    m->first_sheet = m->nf;
    const int64_t v[4] = {vertex(m, 2.2, 0.2, 0.3), vertex(m, 2.8, 0.2, 0.7),
                          vertex(m, 2.8, 0.8, 0.7), vertex(m, 2.2, 0.8, 0.3)};
    face(m, v, 4, 0, 0);
}

static check_model as_check_model(const model *m)
{
    return (check_model){m->nv, m->xyz, m->nf, m->offs, m->fv, m->frag, m->rp, m->rn};
}

/* The model without labels (FM_UNLABELLED on both sides of every face). */
static fm_model *unlabelled(const model *m)
{
    fm_model *u = NULL;
    CHECK(fm_model_create(&u) == FM_OK);
    CHECK(fm_model_add_vertices(u, m->xyz, m->nv) == FM_OK);
    for (int64_t f = 0; f < m->nf; f++)
        CHECK(fm_model_add_face(u, &m->fv[m->offs[f]], (int)(m->offs[f + 1] - m->offs[f]),
                                m->frag[f], FM_UNLABELLED, FM_UNLABELLED) == FM_OK);
    return u;
}

/* How many faces of m run along edge a-b, in either direction (by the faces' sides). */
static int edge_uses(const model *m, int64_t a, int64_t b)
{
    int n = 0;
    for (int64_t f = 0; f < m->nf; f++) {
        const int64_t k = m->offs[f + 1] - m->offs[f];
        for (int64_t i = 0; i < k; i++) {
            const int64_t p = m->fv[m->offs[f] + i], q = m->fv[m->offs[f] + (i + 1) % k];
            n += (p == a && q == b) || (p == b && q == a);
        }
    }
    return n;
}

static int face_has_edge(const model *m, int64_t f, int64_t a, int64_t b)
{
    const int64_t k = m->offs[f + 1] - m->offs[f];
    for (int64_t i = 0; i < k; i++) {
        const int64_t p = m->fv[m->offs[f] + i], q = m->fv[m->offs[f] + (i + 1) % k];
        if ((p == a && q == b) || (p == b && q == a))
            return 1;
    }
    return 0;
}

/* The refusal e names a free edge of face e.face: the message's "edge a-b" is used by one
 * face of m, that face, and e.vertex is a. Returns the face, or -1. */
static int64_t named_free_edge(const model *m, const fm_error *e, const char *what)
{
    const char *s = strstr(e->message, "edge ");
    long long a = -1, b = -1;
    if (!s || sscanf(s, "edge %lld-%lld", &a, &b) != 2) {
        fprintf(stderr, "%s: no edge named in: %s\n", what, e->message);
        CHECK(0);
        return -1;
    }
    const int uses = edge_uses(m, a, b);
    CHECK(uses == 1);
    CHECK(e->face >= 0 && e->face < m->nf && face_has_edge(m, e->face, a, b));
    CHECK(e->vertex == a);
    CHECK(e->fragment == m->frag[e->face >= 0 && e->face < m->nf ? e->face : 0]);
    if (uses != 1)
        fprintf(stderr, "%s: edge %lld-%lld is used %d times: %s\n", what, a, b, uses,
                e->message);
    return e->face;
}

/* Meshes m unlabelled with each lattice (spacing: 0 automatic, else relative) and checks
 * the result: one region of volume `volume`, every sheet face covered and dangling, and
 * for a convex model every point in some tet (all lattice candidates then lie inside). */
static void mesh_and_check(const model *m, const char *name, double volume, double spacing,
                           int convex)
{
    static const struct {
        fm_lattice lattice;
        int improve;
    } runs[] = {{FM_LATTICE_NONE, 0},
                {FM_LATTICE_CUBIC, 1},
                {FM_LATTICE_HEXAGONAL, 1},
                {FM_LATTICE_ADAPTIVE, 1}};
    fm_model *u = unlabelled(m);
    fm_error e;
    CHECK(fm_model_validate(u, &e) == FM_OK);
    const check_model cm = as_check_model(m);
    for (size_t k = 0; k < sizeof runs / sizeof runs[0]; k++) {
        fm_options o;
        fm_options_default(&o);
        o.lattice = runs[k].lattice;
        o.improve = runs[k].improve;
        o.relative_spacing = spacing;
        fm_mesh *mesh = NULL;
        const fm_status st = fm_mesh_build(u, &o, &mesh, &e);
        if (st != FM_OK) {
            fprintf(stderr, "%s, lattice %d: %s\n", name, (int)o.lattice, e.message);
            CHECK(0);
            continue;
        }
        char report[4096];
        const int failed = check_constrained_mesh(&cm, mesh, &volume, 1, NULL, report,
                                                  sizeof report);
        if (failed)
            fprintf(stderr, "%s, lattice %d:\n%s\n", name, (int)o.lattice, report);
        CHECK(failed == 0);
        /* every sheet face is covered, and each of its triangles has region 0 on both
         * sides (read from the result, apart from the checker) */
        int64_t covered[MAXF] = {0};
        const int64_t nt = fm_mesh_num_triangles(mesh);
        const int64_t *tf = fm_mesh_triangle_faces(mesh);
        const int32_t *pos = fm_mesh_triangle_region_positive(mesh);
        const int32_t *neg = fm_mesh_triangle_region_negative(mesh);
        for (int64_t i = 0; i < nt; i++) {
            CHECK(tf[i] >= 0 && tf[i] < m->nf);
            if (tf[i] < 0 || tf[i] >= m->nf)
                continue;
            covered[tf[i]]++;
            if (tf[i] >= m->first_sheet)
                CHECK(pos[i] == 0 && neg[i] == 0);
        }
        for (int64_t f = 0; f < m->nf; f++)
            CHECK(covered[f] > 0);
        fm_statistics s;
        fm_mesh_statistics(mesh, &s);
        CHECK(s.regions == 1);
        /* points no tet uses: lattice points the lattice's inside test placed outside */
        int64_t unused = 0;
        char *used = calloc((size_t)fm_mesh_num_points(mesh) + 1, 1);
        CHECK(used != NULL);
        if (used) {
            for (int64_t t = 0; t < 4 * fm_mesh_num_tets(mesh); t++)
                used[fm_mesh_tets(mesh)[t]] = 1;
            for (int64_t p = 0; p < fm_mesh_num_points(mesh); p++)
                unused += !used[p];
            free(used);
        }
        if (convex)
            CHECK(unused == 0);
        printf("%s, lattice %d, improve %d: %lld points (%lld in no tet), %lld tets, %lld "
               "triangles\n",
               name, (int)o.lattice, o.improve, (long long)s.points, (long long)unused,
               (long long)s.tets, (long long)s.constrained_triangles);
        fm_mesh_free(mesh);
    }
    fm_model_free(u);
}

/* Refused by the validation (and so by fm_mesh_build) with a free edge named. */
static void refused_by_validation(const model *m, const char *name)
{
    fm_model *u = unlabelled(m);
    fm_error e;
    CHECK(fm_model_validate(u, &e) == FM_ERR_OPEN_REGION);
    CHECK(strstr(e.message, "not closed") != NULL);
    named_free_edge(m, &e, name);
    printf("%s: %s\n", name, e.message);
    fm_mesh *mesh = NULL;
    CHECK(fm_mesh_build(u, NULL, &mesh, &e) == FM_ERR_OPEN_REGION && !mesh);
    fm_model_free(u);
}

/* Valid, but refused by fm_mesh_build with a face outside every region; returns the
 * face named. */
static int64_t refused_by_build(const model *m, const char *name)
{
    fm_model *u = unlabelled(m);
    fm_error e;
    CHECK(fm_model_validate(u, &e) == FM_OK);
    fm_mesh *mesh = NULL;
    int64_t f = -1;
    CHECK(fm_mesh_build(u, NULL, &mesh, &e) == FM_ERR_OPEN_REGION && !mesh);
    if (e.status == FM_ERR_OPEN_REGION) {
        CHECK(strstr(e.message, "exterior on both sides") != NULL);
        f = named_free_edge(m, &e, name);
        printf("%s: %s\n", name, e.message);
    }
    fm_mesh_free(mesh);
    fm_model_free(u);
    return f;
}

static void test_refusals(void)
{
    model m;
    /* the box without its top (z = 1) */
    init(&m);
    box(&m, unit_lo, unit_hi, 0, 1u << 5);
    refused_by_validation(&m, "open box");
    /* ... with a sheet inside: the sheet does not close it */
    init(&m);
    box(&m, unit_lo, unit_hi, 0, 1u << 5);
    sheet(&m, 0.2, 0.7, 0.2, 0.8, 0.3, 0);
    refused_by_validation(&m, "open box with a sheet");
    /* a closed box with a sheet beside it */
    init(&m);
    box(&m, unit_lo, unit_hi, 0, 0);
    m.first_sheet = m.nf;
    sheet(&m, 1.5, 2.0, 0.2, 0.8, 0.5, FM_EXTERIOR);
    CHECK(refused_by_build(&m, "sheet outside the box") == m.first_sheet);
    /* a closed box next to a box without its top: the open box's faces are outside */
    init(&m);
    box(&m, unit_lo, unit_hi, 0, 0);
    const int64_t open_first = m.nf;
    const double lo2[3] = {2, 0, 0}, hi2[3] = {3, 1, 1};
    box(&m, lo2, hi2, FM_EXTERIOR, 1u << 5);
    const int64_t f = refused_by_build(&m, "open box beside a closed one");
    CHECK(f >= open_first);
    /* the named edge is on the missing top */
    if (f >= open_first) {
        fm_model *u = unlabelled(&m);
        fm_error e;
        fm_mesh *mesh = NULL;
        CHECK(fm_mesh_build(u, NULL, &mesh, &e) == FM_ERR_OPEN_REGION);
        CHECK(e.vertex >= 0 && e.vertex < m.nv && m.xyz[3 * e.vertex + 2] == 1.0);
        fm_model_free(u);
    }
    /* a closed box and, sharing its side x = 1, a box without its side x = 2: the
     * shared side bounds the closed box, the open box's other sides are outside */
    init(&m);
    box(&m, unit_lo, unit_hi, 0, 0);
    const int64_t open_sides = m.nf;
    const double lo3[3] = {1, 0, 0}, hi3[3] = {2, 1, 1};
    box(&m, lo3, hi3, FM_EXTERIOR, 1u << 0 | 1u << 1);
    CHECK(refused_by_build(&m, "open box on a closed one") >= open_sides);
}

/* baffles.vtp without labels: the same sides up to one renumbering of the regions. */
static void test_baffles_unlabelled(void)
{
    char path[1024], err[256];
    snprintf(path, sizeof path, "%s/baffles.vtp", FRAGMESH_SHARED_DATA);
    fm_model *lab = NULL;
    if (read_fragment_vtp(path, &lab, err, sizeof err) != 0) {
        printf("baffles: not available (%s), skipped\n", err);
        return;
    }
    fm_model *u = NULL;
    CHECK(fm_model_create(&u) == FM_OK);
    CHECK(fm_model_add_vertices(u, lab->xyz, lab->num_vertices) == FM_OK);
    int64_t dangling = 0;
    for (int64_t f = 0; f < lab->num_faces; f++) {
        CHECK(fm_model_add_face(u, fm_model_face_vertices(lab, f),
                                (int)fm_model_face_size(lab, f), lab->fragment[f],
                                FM_UNLABELLED, FM_UNLABELLED) == FM_OK);
        dangling += lab->region_positive[f] == lab->region_negative[f];
    }
    CHECK(dangling > 0);
    fm_options o;
    fm_options_default(&o);
    o.lattice = FM_LATTICE_NONE;
    o.improve = 0;
    fm_mesh *mesh = NULL;
    fm_error e;
    const fm_status st = fm_mesh_build(u, &o, &mesh, &e);
    if (st != FM_OK)
        fprintf(stderr, "baffles unlabelled: %s\n", e.message);
    CHECK(st == FM_OK);
    if (st == FM_OK) {
        /* map[found + 1] = the labelled id (index 0: the exterior) */
        int32_t map[8];
        for (int k = 0; k < 8; k++)
            map[k] = -2;
        map[0] = FM_EXTERIOR;
        const int64_t nt = fm_mesh_num_triangles(mesh);
        const int64_t *tf = fm_mesh_triangle_faces(mesh);
        const int32_t *pos = fm_mesh_triangle_region_positive(mesh);
        const int32_t *neg = fm_mesh_triangle_region_negative(mesh);
        int64_t bad = 0, dangling_tris = 0;
        for (int64_t i = 0; i < nt; i++) {
            const int32_t found[2] = {pos[i], neg[i]};
            const int32_t want[2] = {lab->region_positive[tf[i]], lab->region_negative[tf[i]]};
            for (int s = 0; s < 2; s++) {
                if (found[s] < -1 || found[s] > 6) {
                    bad++;
                    continue;
                }
                if (map[found[s] + 1] == -2)
                    map[found[s] + 1] = want[s];
                bad += map[found[s] + 1] != want[s];
            }
            dangling_tris += pos[i] == neg[i];
        }
        CHECK(bad == 0);
        CHECK(dangling_tris > 0);
        CHECK(map[1] != map[2]); /* two regions, told apart */
        fm_statistics s;
        fm_mesh_statistics(mesh, &s);
        CHECK(s.regions == 2);
        printf("baffles unlabelled: %lld tets, %lld triangles (%lld dangling), %lld bad sides\n",
               (long long)s.tets, (long long)nt, (long long)dangling_tris, (long long)bad);
        fm_mesh_free(mesh);
    }
    fm_model_free(u);
    fm_model_free(lab);
}

int main(void)
{
    model m;
    make_two_sheets(&m);
    mesh_and_check(&m, "box with two sheets", 1.0, 0, 1);
    mesh_and_check(&m, "box with two sheets, fine lattice", 1.0, 0.05, 1);
    make_tilted_sheet(&m);
    mesh_and_check(&m, "box with a tilted sheet", 1.0, 0, 1);
    mesh_and_check(&m, "box with a tilted sheet, fine lattice", 1.0, 0.05, 1);
    make_notched(&m);
    mesh_and_check(&m, "notched box with a tilted sheet", 2.5, 0.04, 0);
    test_refusals();
    test_baffles_unlabelled();
    return ref_report("test_unlabelled_dangling");
}
