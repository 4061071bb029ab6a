/*
 * topology.h -- combinatorial queries on a tetrahedral mesh (vertex stars, edges, faces):
 * no geometry, no constraint record.
 */
#ifndef FM_TOPOLOGY_H
#define FM_TOPOLOGY_H

#include <stdint.h>

#include "kernel/mesh.h"
#include "kernel/tet.h"

/* Collects the tets incident to vertex v into *star (grown as needed); returns how many
 * there are (0 when no live tet has v), or -1 on allocation failure. Uses and clears the
 * tets' marks; repairs v's hint when it is stale. */
int64_t fm_vertex_star(fm_tetmesh *m, int32_t v, uint32_t **star, int64_t *capacity);

/* Whether the mesh has an edge between vertices a and b (searched in a's star). */
int fm_mesh_has_edge(fm_tetmesh *m, int32_t a, int32_t b);

/* Whether the mesh has the face abc: a tet of a's star has b and c. The star is
 * collected into *star (grown as needed); an allocation failure reads as "no face". */
int fm_mesh_has_face(fm_tetmesh *m, int32_t a, int32_t b, int32_t c, uint32_t **star,
                     int64_t *capacity);

#endif
