/*
 * edge_flips.h -- a missing subsegment made a mesh edge by one flip that keeps the mesh
 * Delaunay (edge_flips.c): the 2-3 flip of the one face it crosses, the removal of the
 * one edge it crosses (3-2, 4-4 and larger rings), or the re-filling of the cospherical
 * cavities on both sides of that edge; exact predicates only.
 */
#ifndef FM_EDGE_FLIPS_H
#define FM_EDGE_FLIPS_H

#include "recover/recover.h"

/* Tries to make uv (two mesh vertices, not a mesh edge) a mesh edge by a flip of the
 * tets around the one face or edge that uv crosses next to u (or next to v, when uv
 * leaves u's star only through infinite tets or a vertex), when every new tet's
 * circumsphere holds no nearby vertex strictly inside (the mesh stays Delaunay, ties
 * allowed) and no edge removed is an input edge or a subsegment. *done = 1 when the mesh was
 * changed (and r->flips counted), 0 when no such flip exists (mesh unchanged). Fails
 * only on allocation failure. */
fm_status fm_flip_subsegment(fm_recovery *r, int32_t u, int32_t v, int *done,
                             fm_error *error);

/* FM_ERR_INTERNAL when a tet of the star of vertex v is not positively oriented (exact):
 * the check of an insertion into a mesh that flips made Delaunay only with ties. */
fm_status fm_check_star(fm_recovery *r, int32_t v, fm_error *error);

#endif
