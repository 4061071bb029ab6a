/*
 * test_forced_certificates.c -- every forced bad tet carries a true certificate computed
 * from the input, and the unforced count is the checker's.
 *
 * Data/cad_needle_slot.vtp (needle triangles, a thin slot), Data/graded_extrusion.vtp and
 * a box with a dangling sheet hinged at 5 degrees on a diagonal of its bottom, default options,
 * through the public API. The test recomputes from the input triangles
 * alone, in long double (acos of normalised dot products, not the mesher's formulas):
 *   - per tet its dihedral angles and whether it is bad (10 / 165 degrees);
 *   - the sharp input vertices (a triangle corner angle below 10 degrees, or the end of a
 *     sharp edge) and the sharp input edges (two of their triangles' half-planes less than
 *     10 degrees apart), the rule of shared/tools/unforced_bad.py;
 * and checks:
 *   - a tet with a cause is bad, and its cause holds: FM_FORCED_FACE_ANGLE names an input
 *     vertex of the tet with a face angle below 10 degrees; FM_FORCED_DIHEDRAL names an
 *     input edge with a dihedral below 10 degrees that a vertex of the tet is an end of,
 *     or lies on (by the point record, and within 1e-9 of the diagonal by coordinates;
 *     the fine hinged sheet must have such causes by an edge point alone);
 *   - the tets without a cause have ids -1 -1, and fm_mesh_tet_forced agrees with the kind;
 *   - every forced tet is excused by the checker's rule (never looser), and the bad tets
 *     without a cause are exactly the checker's unexcused ones on these models;
 *   - the statistics: bad_forced, bad_by_cause and min_dihedral_unforced recounted.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "model/model.h"
#include "reference.h"
#include "support_vtp_reader.h"

#define THRESHOLD 10.0L

static const long double DEG = 57.295779513082320876798154814105170332L;

static void diff(const double *a, const double *b, long double *out)
{
    for (int k = 0; k < 3; k++)
        out[k] = (long double)a[k] - (long double)b[k];
}

static long double dotl(const long double *u, const long double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

/* The angle between u and v in degrees, by acos of the normalised dot product. */
static long double angle(const long double *u, const long double *v)
{
    long double c = dotl(u, v) / sqrtl(dotl(u, u) * dotl(v, v));
    return acosl(c > 1 ? 1 : (c < -1 ? -1 : c)) * DEG;
}

/* The smallest and largest dihedral angle of tet (p, q, r, s) in degrees. */
static void dihedral_range(const double *const x[4], long double *lo, long double *hi)
{
    static const int E[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    *lo = 180;
    *hi = 0;
    for (int e = 0; e < 6; e++) {
        long double d[3], u[3], w[3];
        diff(x[E[e][1]], x[E[e][0]], d);
        diff(x[E[e][2]], x[E[e][0]], u);
        diff(x[E[e][3]], x[E[e][0]], w);
        const long double su = dotl(u, d) / dotl(d, d), sw = dotl(w, d) / dotl(d, d);
        for (int k = 0; k < 3; k++) {
            u[k] -= su * d[k];
            w[k] -= sw * d[k];
        }
        const long double a = angle(u, w);
        *lo = fminl(*lo, a);
        *hi = fmaxl(*hi, a);
    }
}

typedef struct {
    int64_t a, b;         /* a < b */
    long double dihedral; /* smallest angle between two half-planes; 360: one triangle */
} input_edge;

typedef struct {
    const fm_model *m;
    long double *corner_min; /* per input vertex: its smallest corner angle */
    uint8_t *sharp_vertex;   /* the checker's sharp vertices */
    input_edge *edges;
    int64_t ne;
} features;

static int cmp_edge(const void *x, const void *y)
{
    const int64_t *p = x, *q = y;
    if (p[0] != q[0])
        return p[0] < q[0] ? -1 : 1;
    return (p[1] > q[1]) - (p[1] < q[1]);
}

/* The features of the model's triangles (every face is a triangle in these models). */
static void features_build(features *f, const fm_model *m)
{
    const int64_t nv = m->num_vertices, nf = m->num_faces;
    f->m = m;
    f->corner_min = malloc((size_t)nv * sizeof *f->corner_min);
    f->sharp_vertex = calloc((size_t)nv, 1);
    for (int64_t v = 0; v < nv; v++)
        f->corner_min[v] = 360;
    /* (a, b, opposite vertex) per triangle side, sorted by the edge */
    int64_t *uses = malloc((size_t)nf * 3 * 3 * sizeof *uses);
    for (int64_t t = 0; t < nf; t++) {
        CHECK(fm_model_face_size(m, t) == 3);
        const int64_t *c = fm_model_face_vertices(m, t);
        for (int k = 0; k < 3; k++) {
            const int64_t v = c[k], p = c[(k + 1) % 3], q = c[(k + 2) % 3];
            long double u[3], w[3];
            diff(fm_model_vertex(m, p), fm_model_vertex(m, v), u);
            diff(fm_model_vertex(m, q), fm_model_vertex(m, v), w);
            f->corner_min[v] = fminl(f->corner_min[v], angle(u, w));
            int64_t *e = &uses[3 * (3 * t + k)];
            e[0] = v < p ? v : p;
            e[1] = v < p ? p : v;
            e[2] = q;
        }
    }
    for (int64_t v = 0; v < nv; v++)
        f->sharp_vertex[v] = f->corner_min[v] < THRESHOLD;
    qsort(uses, (size_t)nf * 3, 3 * sizeof *uses, cmp_edge);
    f->edges = malloc((size_t)nf * 3 * sizeof *f->edges);
    f->ne = 0;
    for (int64_t i = 0, j; i < 3 * nf; i = j) {
        for (j = i; j < 3 * nf && uses[3 * j] == uses[3 * i] && uses[3 * j + 1] == uses[3 * i + 1];)
            j++;
        input_edge *e = &f->edges[f->ne++];
        e->a = uses[3 * i];
        e->b = uses[3 * i + 1];
        e->dihedral = 360;
        const double *A = fm_model_vertex(m, e->a), *B = fm_model_vertex(m, e->b);
        long double d[3];
        diff(B, A, d);
        for (int64_t x = i; x < j; x++)
            for (int64_t y = x + 1; y < j; y++) {
                long double u[3], w[3];
                diff(fm_model_vertex(m, uses[3 * x + 2]), A, u);
                diff(fm_model_vertex(m, uses[3 * y + 2]), A, w);
                const long double su = dotl(u, d) / dotl(d, d), sw = dotl(w, d) / dotl(d, d);
                for (int k = 0; k < 3; k++) {
                    u[k] -= su * d[k];
                    w[k] -= sw * d[k];
                }
                e->dihedral = fminl(e->dihedral, angle(u, w));
            }
        if (e->dihedral < THRESHOLD)
            f->sharp_vertex[e->a] = f->sharp_vertex[e->b] = 1;
    }
    free(uses);
}

static void features_free(features *f)
{
    free(f->corner_min);
    free(f->sharp_vertex);
    free(f->edges);
}

static const input_edge *find_edge(const features *f, int64_t a, int64_t b)
{
    const int64_t key[2] = {a < b ? a : b, a < b ? b : a};
    for (int64_t lo = 0, hi = f->ne; lo < hi;) {
        const int64_t mid = (lo + hi) / 2;
        const int c = cmp_edge(&f->edges[mid].a, key);
        if (c == 0)
            return &f->edges[mid];
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return NULL;
}

/* Whether x is within eps of the segment of input edge e (the checker's test). */
static int on_segment(const features *f, const input_edge *e, const double *x, long double eps)
{
    long double d[3], w[3];
    diff(fm_model_vertex(f->m, e->b), fm_model_vertex(f->m, e->a), d);
    diff(x, fm_model_vertex(f->m, e->a), w);
    long double s = dotl(w, d) / dotl(d, d);
    s = s < 0 ? 0 : (s > 1 ? 1 : s);
    for (int k = 0; k < 3; k++)
        w[k] -= s * d[k];
    return sqrtl(dotl(w, w)) <= eps;
}

/* The checker's rule for point x of the mesh: at a sharp vertex's coordinates or on a
 * sharp edge. */
static int excused_point(const features *f, const double *x, long double eps)
{
    for (int64_t v = 0; v < f->m->num_vertices; v++)
        if (f->sharp_vertex[v] && memcmp(x, fm_model_vertex(f->m, v), 3 * sizeof *x) == 0)
            return 1;
    for (int64_t i = 0; i < f->ne; i++)
        if (f->edges[i].dihedral < THRESHOLD && on_segment(f, &f->edges[i], x, eps))
            return 1;
    return 0;
}

/* Meshes m (freed here) with default options (spacing > 0: that lattice spacing) and
 * checks every certificate; forced tets of kind `expect` must be there (expect < 0: no
 * bad tet may remain at all). */
/* The dihedral causes certified by an edge point alone (no end of the edge in the tet). */
static int64_t via_edge_points;

static void check_model(const char *name, fm_model *m, int expect, double spacing)
{
    fm_options o;
    fm_options_default(&o);
    if (spacing > 0)
        o.spacing = spacing;
    fm_mesh *mesh = NULL;
    fm_error e;
    const fm_status s = fm_mesh_build(m, &o, &mesh, &e);
    CHECK(s == FM_OK);
    if (s != FM_OK) {
        fprintf(stderr, "%s: %s\n", name, e.message);
        fm_model_free(m);
        return;
    }
    features f;
    features_build(&f, m);
    long double lo_box[3], hi_box[3], diag = 0;
    for (int k = 0; k < 3; k++) {
        lo_box[k] = HUGE_VALL;
        hi_box[k] = -HUGE_VALL;
        for (int64_t v = 0; v < m->num_vertices; v++) {
            lo_box[k] = fminl(lo_box[k], fm_model_vertex(m, v)[k]);
            hi_box[k] = fmaxl(hi_box[k], fm_model_vertex(m, v)[k]);
        }
        diag += (hi_box[k] - lo_box[k]) * (hi_box[k] - lo_box[k]);
    }
    const long double eps = 1e-9L * sqrtl(diag);

    const int64_t nt = fm_mesh_num_tets(mesh), np = fm_mesh_num_points(mesh);
    const int64_t nv = m->num_vertices;
    const int64_t *tets = fm_mesh_tets(mesh), *ids = fm_mesh_tet_forced_ids(mesh);
    const int64_t *point_edge = fm_mesh_point_edge(mesh);
    const uint8_t *kind = fm_mesh_tet_forced_kind(mesh), *forced = fm_mesh_tet_forced(mesh);
    const uint8_t *pkind = fm_mesh_point_kinds(mesh);
    const double *xyz = fm_mesh_points(mesh);
    CHECK(kind && ids && forced && point_edge && pkind);
    if (!kind || !ids || !forced || !point_edge || !pkind)
        goto done;
    int64_t bad = 0, by_cause[FM_FORCED_KIND_COUNT] = {0}, unexcused = 0, false_causes = 0;
    long double lo_unforced = 180;
    for (int64_t t = 0; t < nt; t++) {
        const int64_t *tv = &tets[4 * t];
        const double *x[4];
        for (int i = 0; i < 4; i++)
            x[i] = &xyz[3 * tv[i]];
        long double lo, hi;
        dihedral_range(x, &lo, &hi);
        const int is_bad = lo < THRESHOLD || hi > 165.0L;
        bad += is_bad;
        CHECK(kind[t] < FM_FORCED_KIND_COUNT);
        CHECK((forced[t] != 0) == (kind[t] != FM_FORCED_NONE));
        if (kind[t] == FM_FORCED_NONE) {
            CHECK(ids[2 * t] == -1 && ids[2 * t + 1] == -1);
            lo_unforced = fminl(lo_unforced, lo);
        }
        if (!is_bad) {
            CHECK(kind[t] == FM_FORCED_NONE);
            continue;
        }
        by_cause[kind[t] < FM_FORCED_KIND_COUNT ? kind[t] : 0]++;
        int excused = 0;
        for (int i = 0; i < 4; i++)
            excused |= excused_point(&f, x[i], eps);
        unexcused += !excused;
        int holds = 0;
        const int64_t a = ids[2 * t], b = ids[2 * t + 1];
        if (kind[t] == FM_FORCED_FACE_ANGLE) {
            int at_tet = 0;
            for (int i = 0; i < 4; i++)
                at_tet |= tv[i] == a;
            holds = b == -1 && a >= 0 && a < nv && at_tet && pkind[a] == FM_POINT_INPUT &&
                    f.corner_min[a] < THRESHOLD;
        } else if (kind[t] == FM_FORCED_DIHEDRAL) {
            const input_edge *ie = a >= 0 && a < b && b < nv ? find_edge(&f, a, b) : NULL;
            int at_end = 0, inside = 0;
            for (int i = 0; ie && i < 4; i++) {
                const int64_t v = tv[i], *pe = &point_edge[2 * v];
                const int recorded = pkind[v] == FM_POINT_EDGE &&
                                     ((pe[0] == a && pe[1] == b) || (pe[0] == b && pe[1] == a));
                at_end |= v == a || v == b;
                inside |= recorded && on_segment(&f, ie, x[i], eps);
            }
            holds = ie && ie->dihedral < THRESHOLD && (at_end || inside);
            via_edge_points += holds && !at_end;
        } else {
            holds = 1;
        }
        CHECK(holds);
        CHECK(excused || kind[t] == FM_FORCED_NONE); /* never looser than the checker */
        false_causes += !holds;
    }
    fm_statistics st;
    fm_mesh_statistics(mesh, &st);
    const int64_t nforced = bad - by_cause[FM_FORCED_NONE];
    printf("%s: %lld points, %lld tets, bad %lld, forced %lld (face angle %lld, dihedral %lld), "
           "unforced %lld, checker's unexcused %lld, false causes %lld, dihedral causes by an "
           "edge point alone %lld, smallest unforced dihedral %.3f\n",
           name, (long long)np, (long long)nt, (long long)bad, (long long)nforced,
           (long long)by_cause[FM_FORCED_FACE_ANGLE], (long long)by_cause[FM_FORCED_DIHEDRAL],
           (long long)by_cause[FM_FORCED_NONE], (long long)unexcused, (long long)false_causes,
           (long long)via_edge_points, (double)lo_unforced);
    CHECK(by_cause[FM_FORCED_NONE] == unexcused);
    if (expect >= 0)
        CHECK(by_cause[expect] > 0);
    else
        CHECK(bad == 0);
    CHECK(st.bad_after == bad);
    CHECK(st.bad_forced == nforced);
    for (int k = 0; k < FM_FORCED_KIND_COUNT; k++)
        CHECK(st.bad_by_cause[k] == by_cause[k]);
    CHECK(fabsl((long double)st.min_dihedral_unforced - lo_unforced) < 1e-9L);
done:
    features_free(&f);
    fm_mesh_free(mesh);
    fm_model_free(m);
}

static fm_model *read_model(const char *name)
{
    char path[1024], err[256];
    snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_DATA_DIR, name);
    fm_model *m = NULL;
    if (read_fragment_vtp(path, &m, err, sizeof err) != 0) {
        fprintf(stderr, "cannot read %s: %s\n", path, err);
        CHECK(0);
    }
    return m;
}

/* The unit box, and a dangling trapezoid sheet hinged on the diagonal (0,0,0)-(1,1,0) of
 * the bottom face that rises at 5 degrees over it: the diagonal is sharp (5 degrees
 * between the sheet and the bottom), and no face angle of the model is below 20 degrees. */
static fm_model *hinged_sheet(void)
{
    const double a = 5.0 * 3.14159265358979323846 / 180.0, r = 0.3;
    double xyz[3 * 10];
    for (int v = 0; v < 8; v++) {
        xyz[3 * v] = v & 1;
        xyz[3 * v + 1] = (v >> 1) & 1;
        xyz[3 * v + 2] = (v >> 2) & 1;
    }
    for (int k = 0; k < 2; k++) { /* over the hinge at 0.75 and 0.25 of its length */
        const double t = k ? 0.25 : 0.75;
        xyz[24 + 3 * k] = t + r * cos(a) / sqrt(2.0);
        xyz[24 + 3 * k + 1] = t - r * cos(a) / sqrt(2.0);
        xyz[24 + 3 * k + 2] = r * sin(a);
    }
    /* the box's sides, counter-clockwise seen from outside; the bottom cut along 0-3 */
    static const int64_t quad[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    fm_model *m = NULL;
    CHECK(fm_model_create(&m) == FM_OK);
    CHECK(fm_model_add_vertices(m, xyz, 10) == FM_OK);
    for (int q = 0; q < 6; q++) {
        const int64_t t1[3] = {quad[q][0], quad[q][1], quad[q][2]};
        const int64_t t2[3] = {quad[q][0], quad[q][2], quad[q][3]};
        CHECK(fm_model_add_face(m, t1, 3, q, -1, 0) == FM_OK);
        CHECK(fm_model_add_face(m, t2, 3, q, -1, 0) == FM_OK);
    }
    const int64_t s1[3] = {0, 3, 8}, s2[3] = {0, 8, 9};
    CHECK(fm_model_add_face(m, s1, 3, 6, 0, 0) == FM_OK);
    CHECK(fm_model_add_face(m, s2, 3, 6, 0, 0) == FM_OK);
    return m;
}

int main(void)
{
    fm_model *m = read_model("cad_needle_slot");
    if (m)
        check_model("cad_needle_slot", m, FM_FORCED_FACE_ANGLE, 0);
    /* the boundary splits of the improvement remove the tets that its sharp input
     * vertices would force */
    m = read_model("graded_extrusion");
    if (m)
        check_model("graded_extrusion", m, -1, 0);
    check_model("hinged sheet", hinged_sheet(), FM_FORCED_DIHEDRAL, 0);
    /* a fine lattice: the hinge is split by edge points, which carry its dihedral */
    via_edge_points = 0;
    check_model("hinged sheet, spacing 0.05", hinged_sheet(), FM_FORCED_DIHEDRAL, 0.05);
    CHECK(via_edge_points > 0);
    return ref_report("test_forced_certificates");
}
