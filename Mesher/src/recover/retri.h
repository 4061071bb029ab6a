/*
 * retri.h -- face recovery by local re-triangulation.
 *
 * An input triangle abc whose three edges are mesh edges but which is not a mesh face is
 * crossed by some mesh edges. The tets whose interior meets the open triangle form a
 * cavity; abc cuts it into a part above and a part below, and each part is
 * re-triangulated from its own vertices with abc as a face (constrained gift-wrapping,
 * Delaunay choice among the valid apexes). One crossed edge is the 3-2 flip (tet-tet),
 * two the tet-pyramid, three the tet-prism, four the prism-prism case; more is a general
 * cavity. No Steiner point is added; when a part cannot be filled (Schonhardt's prism)
 * the triangle is left to the refinement of faces.c. A triangle that already carries
 * Steiner points is handled the same way with a triangulation of its own vertices (the
 * subfaces) in place of abc: where two such triangles meet at a sharp dihedral angle,
 * refinement alone does not converge.
 *
 * The result is not Delaunay, so the recovery loop runs these re-triangulations only after
 * every Steiner point is in (Phase B of the recovery loop, recover.c).
 */
#ifndef FM_RETRI_H
#define FM_RETRI_H

#include "recover/recover.h"

/* Tries to make input triangle t a mesh face when it is plain (no Steiner point on it or
 * its edges; its three edges are mesh edges), or, when it carries Steiner points (its
 * edges are chains of mesh edges), to make a triangulation of its own vertices (corners,
 * edge chains, points recorded inside it) into mesh faces. *done = 1 when it is possible
 * (and, with apply, the mesh was changed: the crossed tets are replaced, neighbours and
 * vertex hints kept valid, and the operator counter of r is increased, as well as
 * FM_RETRI_STEINER for a triangle with Steiner points), 0 when it is not possible (mesh
 * unchanged): an edge is not recovered, more than 64 own vertices, the subfaces cannot
 * be chosen, a crossed tet is infinite, a foreign mesh vertex lies on the open triangle,
 * the cavity holds a recovered constraint (a mesh triangle on another input triangle, a
 * mesh edge on an input edge) or a vertex of its own, or a part cannot be filled.
 * A dry run (apply 0) records the signature of a cavity it filled in r->retri_sig (when
 * allocated) and answers 1 without filling again when the cavity has it.
 * Fails only on allocation failure. */
fm_status fm_retriangulate_face(fm_recovery *r, int64_t t, int apply, int *done,
                                fm_error *error);

/* For a triangle t whose re-triangulation fails, a Steiner point of t that removes what
 * made it fail (*found = 1; rounded, strictly inside the triangle in the projection along
 * its dominant axis): when its subfaces are refused because two mesh edges between its own
 * vertices cross in that projection, their crossing lifted onto t's plane; when the cavity
 * is accepted but not filled, the point where a crossing mesh edge meets t's plane, the
 * farthest from t's own vertices of all such crossings. Either edge then lies strictly
 * inside the circumsphere of every tet around it and leaves the mesh at the insertion.
 * *found = 0 otherwise. Fails only on allocation failure. */
fm_status fm_retri_crossing_point(fm_recovery *r, int64_t t, double xyz[3], int *found,
                                  fm_error *error);

/* Releases the re-triangulation state of r (marks, deferred list, index). */
void fm_recovery_free_local(fm_recovery *r);

#endif
