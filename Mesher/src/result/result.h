/*
 * result.h -- the result operations' view of an fm_mesh (private).
 *
 * The operations after fm_mesh_build (region seeds and holes) edit the result in place.
 * They only ever drop tets and triangles and rename regions, so no array grows: the view
 * holds the arrays and the counts by address, and the owner of struct fm_mesh
 * (pipeline.c) fills it.
 */
#ifndef FM_RESULT_H
#define FM_RESULT_H

#include <stdint.h>

#include "fragmesh.h"

typedef struct fm_mesh_arrays {
    int64_t *num_tets;
    int64_t *tets;          /* 4 per tet */
    int32_t *tet_regions;
    uint8_t *tet_forced, *tet_forced_kind;
    int64_t *tet_forced_ids;  /* 2 per tet */
    int64_t *num_triangles;
    int64_t *triangles;     /* 3 per triangle */
    int64_t *triangle_faces;
    int32_t *triangle_fragments, *triangle_positive, *triangle_negative;
    int64_t num_points;
    uint8_t *kinds;         /* per point */
    int64_t *point_edge, *point_face;  /* 2 and 1 per point */
    fm_statistics *stats;
} fm_mesh_arrays;

/* The workers of the build that made mesh (>= 1), for the operations on its result
 * (parallel.h: no result depends on it). */
int fm_mesh_threads(const fm_mesh *mesh);

/* Fills *out with the addresses of mesh's arrays and counts (mesh not NULL). */
void fm_mesh_arrays_of(fm_mesh *mesh, fm_mesh_arrays *out);

#endif
