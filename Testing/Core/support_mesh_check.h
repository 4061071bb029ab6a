/*
 * support_mesh_check.h -- independent checks of a constrained, region-classified
 * tetrahedral mesh against the fragment model it was built from.
 *
 * The checker takes plain arrays (so that a test can feed it a mesh built by hand) and
 * never calls the core: it decides every combinatorial property by sorting, and every
 * geometric one with its own exact GMP (mpq) arithmetic on the doubles it is given
 * (ref_orient3d of reference.h for the tets' orientation). The few properties that must
 * allow for the rounding of Steiner points use the named tolerances below.
 */
#ifndef FRAGMESH_TEST_MESH_CHECK_H
#define FRAGMESH_TEST_MESH_CHECK_H

#include <stddef.h>
#include <stdint.h>

#include "fragmesh.h"

/* The input model as arrays (the caller keeps ownership). Face f uses the vertices
 * face_vertices[face_offsets[f] .. face_offsets[f+1]) in right-hand-rule order (its
 * normal points to region_positive[f]); -1 is the exterior. Planar simple polygons are
 * allowed, convex or not: the checker fans them from their first vertex (signed areas and
 * volumes stay exact for a non-convex polygon), and a crossing of a fan triangle counts
 * only where the crossing point lies inside the polygon itself. */
typedef struct check_model {
    int64_t n_vertices;
    const double *xyz;
    int64_t n_faces;
    const int64_t *face_offsets; /* n_faces + 1 */
    const int64_t *face_vertices;
    const int32_t *fragment, *region_positive, *region_negative;
} check_model;

/* A mesh result as arrays, the layout of fragmesh.h's fm_mesh accessors. */
typedef struct check_mesh {
    int64_t n_points;
    const double *xyz;
    int64_t n_tets;
    const int64_t *tets;           /* 4 per tet */
    const int32_t *tet_regions;
    int64_t n_triangles;
    const int64_t *triangles;      /* 3 per constrained triangle */
    const int64_t *triangle_faces; /* the input face it records */
    const int32_t *triangle_fragments, *triangle_region_positive, *triangle_region_negative;
} check_mesh;

/* The properties, each counted separately. */
typedef enum check_property {
    CHECK_INDICES,          /* vertex/face indices in range, tet regions in 0..R-1 */
    CHECK_ORIENTATION,      /* every tet positively oriented (exact orient3d) */
    CHECK_FACE_SHARING,     /* a tet face lies in at most two tets, on opposite sides */
    CHECK_OUTER_BOUNDARY,   /* a face of one tet only is a constrained triangle of an
                               input face with the exterior on one side */
    CHECK_TRIANGLE_IS_FACE, /* every constrained triangle is a tet face, and only once */
    CHECK_TRIANGLE_RECORD,  /* its fragment, sides and orientation are its input face's */
    CHECK_CONFORM_AREA,     /* every input face's area = the sum of its triangles' */
    CHECK_CONFORM_PLANE,    /* every such triangle's vertices are on the face's plane */
    CHECK_CONFORM_INSIDE,   /* ... and inside the face */
    CHECK_CROSSING,         /* no mesh edge crosses an input face (exact) */
    CHECK_VOLUME,           /* region volumes = the model's (divergence theorem) and the
                               expected ones */
    CHECK_REGION_COUNT,     /* the number of regions is the expected one */
    CHECK_SEPARATING,       /* a tet face between two regions is a constrained triangle */
    CHECK_SIDES,            /* the tets on each side of a constrained triangle have the
                               regions it claims (RegionPositive where its normal points) */
    CHECK_PROPERTY_COUNT
} check_property;

/* Tolerances, in units of ulp(M) = DBL_EPSILON * M, M the largest coordinate magnitude of
 * the face and point involved. A Steiner point is an exact construction rounded once to
 * doubles: each of its coordinates moves by at most half an ulp of its magnitude, so it
 * lies within sqrt(3)/2 ulp(M) of the ideal face or edge. Four ulps leave room for one
 * more rounding and are still ~10^12 times smaller than any feature of the test models. */
#define CHECK_PLANE_TOLERANCE_ULPS 4.0
#define CHECK_INSIDE_TOLERANCE_ULPS 4.0
/* An exact crossing of an input face this close to the face's border is not counted:
 * a rounded Steiner point on a border edge bends the recovered surface by its rounding,
 * and a mesh edge meeting the face at a grazing angle a sees that offset magnified by
 * 1 / sin a; 256 ulps covers angles down to ~0.2 degrees. Crossings farther inside the
 * face are real errors whatever the rounding. */
#define CHECK_CROSSING_BORDER_TOLERANCE_ULPS 256.0
#define CHECK_AREA_RELATIVE 1e-12
#define CHECK_VOLUME_RELATIVE 1e-9

/* Checks every property of the list above. n_expected >= 1 is the expected number of
 * regions; expected_volumes (may be NULL) their volumes (compared to
 * CHECK_VOLUME_RELATIVE besides the model's own divergence-theorem volumes). When counts
 * is not NULL it receives the number of failures per property. The report (len bytes,
 * may be NULL) names the first failure of each failing property, one line each, and ends
 * with a one-line summary. Returns the number of properties that failed (0 = all hold),
 * or -1 when memory ran out. */
int check_mesh_arrays(const check_model *model, const check_mesh *mesh,
                      const double *expected_volumes, int n_expected,
                      int64_t counts[CHECK_PROPERTY_COUNT], char *report, size_t len);

/* The same on an fm_mesh result, through the public accessors. (Inline, so that the
 * tests that do not use it link without the mesher.) */
static inline int check_constrained_mesh(const check_model *model, const fm_mesh *mesh,
                                         const double *expected_volumes, int n_expected,
                                         int64_t counts[CHECK_PROPERTY_COUNT], char *report,
                                         size_t len)
{
    check_mesh h;
    h.n_points = fm_mesh_num_points(mesh);
    h.xyz = fm_mesh_points(mesh);
    h.n_tets = fm_mesh_num_tets(mesh);
    h.tets = fm_mesh_tets(mesh);
    h.tet_regions = fm_mesh_tet_regions(mesh);
    h.n_triangles = fm_mesh_num_triangles(mesh);
    h.triangles = fm_mesh_triangles(mesh);
    h.triangle_faces = fm_mesh_triangle_faces(mesh);
    h.triangle_fragments = fm_mesh_triangle_fragments(mesh);
    h.triangle_region_positive = fm_mesh_triangle_region_positive(mesh);
    h.triangle_region_negative = fm_mesh_triangle_region_negative(mesh);
    return check_mesh_arrays(model, &h, expected_volumes, n_expected, counts, report, len);
}

/* The model's region volumes by the divergence theorem, computed exactly (mpq) and
 * rounded once: volumes[r] for r < n_regions. Returns the number of regions the model
 * labels (1 + the largest region id). */
int check_model_region_volumes(const check_model *model, double *volumes, int n_regions);

/* Builds *out with the public API from the arrays (for tests that check the mesher on a
 * check_model). Returns the first failing status. */
fm_status check_model_to_fm(const check_model *model, fm_model **out);

/* A short name of a property ("crossing"). */
const char *check_property_name(check_property p);

#endif
