/*
 * test_forced_certificates.c -- every forced bad tet carries a true certificate computed
 * from the input, and the unforced count is the checker's.
 *
 * Data/cad_needle_slot.vtp (needle triangles, a thin slot), Data/graded_extrusion.vtp and
 * a box with a dangling sheet hinged at 5 degrees on a diagonal of its bottom, default options,
 * through the public API. The test recomputes from the input triangles
 * alone, in long double (acos of normalised dot products, not the mesher's formulas;
 * support_excuse.c):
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
#include "support_excuse.h"
#include "support_vtp_reader.h"

#define THRESHOLD 10.0L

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
    excuse_features f;
    excuse_build(&f, m, THRESHOLD);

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
        excuse_dihedral_range(x, &lo, &hi);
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
            excused |= excuse_point(&f, x[i]);
        unexcused += !excused;
        int holds = 0;
        const int64_t a = ids[2 * t], b = ids[2 * t + 1];
        if (kind[t] == FM_FORCED_FACE_ANGLE) {
            int at_tet = 0;
            for (int i = 0; i < 4; i++)
                at_tet |= tv[i] == a;
            holds = b == -1 && a >= 0 && a < nv && at_tet && pkind[a] == FM_POINT_INPUT &&
                    f.corner[a] < THRESHOLD;
        } else if (kind[t] == FM_FORCED_DIHEDRAL) {
            const excuse_edge *ie = a >= 0 && a < b && b < nv ? excuse_find_edge(&f, a, b) : NULL;
            int at_end = 0, inside = 0;
            for (int i = 0; ie && i < 4; i++) {
                const int64_t v = tv[i], *pe = &point_edge[2 * v];
                const int recorded = pkind[v] == FM_POINT_EDGE &&
                                     ((pe[0] == a && pe[1] == b) || (pe[0] == b && pe[1] == a));
                at_end |= v == a || v == b;
                inside |= recorded && excuse_on_segment(&f, ie, x[i], f.eps);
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
    excuse_free(&f);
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
