/*
 * locate.h -- exact point location in the result mesh (private part).
 */
#ifndef FM_RESULT_LOCATE_H
#define FM_RESULT_LOCATE_H

#include <stdint.h>

#include "fragmesh.h"

/* fm_mesh_locate_points, and when other is not NULL also other[i]: the lowest-index tet
 * containing point i whose region differs from that of tet[i] (-1 when every tet that
 * contains the point has one region), so that a point on an interface is told apart. */
fm_status fm_locate_points(const fm_mesh *mesh, const double *xyz, int64_t n, int64_t *tet,
                           int64_t *other, fm_error *error);

#endif
