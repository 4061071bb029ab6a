/*
 * tet.h -- the local tables of a tetrahedron (its faces and edges by local vertex
 * number) and the keys of a vertex triple (a face), shared by every stage.
 *
 * A tet (v0, v1, v2, v3) is positively oriented when orient3d(v0, v1, v2, v3) > 0; face k
 * is the face opposite vertex k.
 */
#ifndef FM_TET_H
#define FM_TET_H

#include <stdint.h>

/* Face k in an order whose right-hand normal points out of a positively oriented tet:
 * (v[F[k][0]], v[F[k][1]], v[F[k][2]]) seen from outside is counter-clockwise. Each row is
 * an even permutation of the tet with vertex k moved last, so (face, k) is positive. */
extern const int fm_tet_out_face[4][3];

/* The same faces in the reverse order: the right-hand normal points into the tet. */
extern const int fm_inward_face[4][3];

/* The six edges: edge e joins local vertices E[e][0] < E[e][1], and E[e][2], E[e][3] are
 * the ends of the opposite edge (so the dihedral angle at edge e lies between faces
 * E[e][2] and E[e][3]). Edges are in the order (0,1) (0,2) (0,3) (1,2) (1,3) (2,3). */
extern const int fm_tet_edge[6][4];

/* Sorts a vertex triple ascending: the key of a face independent of its orientation. */
static inline void fm_sort3(int64_t *v)
{
    int64_t t;
    if (v[0] > v[1]) { t = v[0]; v[0] = v[1]; v[1] = t; }
    if (v[1] > v[2]) { t = v[1]; v[1] = v[2]; v[2] = t; }
    if (v[0] > v[1]) { t = v[0]; v[0] = v[1]; v[1] = t; }
}

static inline void fm_sort3_i32(int32_t *v)
{
    int32_t t;
    if (v[0] > v[1]) { t = v[0]; v[0] = v[1]; v[1] = t; }
    if (v[1] > v[2]) { t = v[1]; v[1] = v[2]; v[2] = t; }
    if (v[0] > v[1]) { t = v[0]; v[0] = v[1]; v[1] = t; }
}

/* A hash of a sorted vertex triple for open-addressing tables (mask the low bits): every
 * input bit reaches the low bits, so consecutive vertex numbers do not cluster. */
static inline uint64_t fm_triple_hash(const int64_t *v)
{
    uint64_t h = (uint64_t)v[0] * 0x9E3779B97F4A7C15u;
    h ^= (uint64_t)v[1] + 0xC2B2AE3D27D4EB4Fu + (h << 6) + (h >> 2);
    h ^= (uint64_t)v[2] + 0x165667B19E3779F9u + (h << 6) + (h >> 2);
    h ^= h >> 31;
    return h * 0xBF58476D1CE4E5B9u;
}

#endif
