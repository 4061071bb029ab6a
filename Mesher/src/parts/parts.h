/*
 * parts.h -- the interface stage's record, shared by interfaces.c (which builds it) and
 * part.c (which meshes one part from it) (private).
 */
#ifndef FM_PARTS_H
#define FM_PARTS_H

#include <stdint.h>

#include "fragmesh.h"

struct fm_interfaces {
    int32_t num_parts, num_regions;
    int32_t *part_of_region;     /* per region */
    int64_t num_points;          /* input vertices, then the faces' Steiner points */
    double *xyz;                 /* 3 per point */
    uint8_t *kind;               /* fm_point_kind per point */
    int64_t *point_edge;         /* 2 per point: an EDGE point's input edge ends, else -1 */
    int64_t *point_face;         /* per point: as fm_mesh_point_face */
    int32_t *point_region;       /* an input vertex no triangle uses: its region, else -1 */
    int64_t num_triangles;
    int64_t *triangles;          /* 3 per triangle: point ids */
    int64_t *triangle_face;
    int32_t *triangle_fragment, *triangle_positive, *triangle_negative;
    fm_lattice lattice;          /* what every part uses */
    double spacing, coarse;      /* resolved: h (the floor, adaptive) and the coarse spacing */
    double seconds, cpu_seconds;
};

/* Whether triangle t of ifc bounds a region of part p (one of its sides is in p). */
static inline int fm_interfaces_triangle_in_part(const fm_interfaces *ifc, int64_t t, int32_t p)
{
    const int32_t a = ifc->triangle_positive[t], b = ifc->triangle_negative[t];
    return (a >= 0 && ifc->part_of_region[a] == p) || (b >= 0 && ifc->part_of_region[b] == p);
}

/* Builds of a part at most: after an attempt that had to split frozen edges, the next one
 * keeps the lattice out of growing balls around them (frozen.h). Measured (hexagonal):
 * layers_fault needs 1 to 2 at the automatic spacing and 4 at relative spacing 0.01,
 * layered_fault_box up to 4, the 64-cell grid model 1. */
#define FM_PART_ATTEMPTS 6

#endif
