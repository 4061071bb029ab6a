/*
 * split.h -- the simplex of a boundary split (private to split.c and split_simplex.c).
 */
#ifndef FM_IMPROVE_SPLIT_H
#define FM_IMPROVE_SPLIT_H

#include <stdint.h>

#include "improve/improve_mesh.h"

/* The most tets around an edge, and so walls through it. */
#define SPLIT_MAX_RING 32

/* The simplex split and what it implies. */
typedef struct {
    int nv;                  /* 2: an edge, 3: a face */
    int64_t s[3];
    int kind;                /* of the new point */
    int64_t owner;           /* its input edge or input triangle */
    int64_t walls[SPLIT_MAX_RING][3];  /* the constrained triangles through s */
    int64_t wall_input[SPLIT_MAX_RING], wall_origin[SPLIT_MAX_RING];
    int nwalls;
    int64_t star[SPLIT_MAX_RING];      /* the tets around s, in order */
    int side[SPLIT_MAX_RING];          /* their sectors */
    int nstar;
} simplex;

static inline int fm_im_has_vertex(const int64_t *v, int n, int64_t x)
{
    for (int i = 0; i < n; i++)
        if (v[i] == x)
            return 1;
    return 0;
}

/* The simplex of edge (local i, j) of live tet t, when a point on it would lie on an
 * input edge (not a sharp one: its tets would be forced) or inside one input triangle,
 * every wall through it is a constrained triangle of known input and its ring is closed;
 * 0 otherwise. */
int fm_im_edge_simplex(fm_im_mesh *m, int64_t t, int i, int j, simplex *s);
/* The simplex of face f of live tet t, when it is a constrained triangle of known input
 * with a tet on its other side; 0 otherwise. */
int fm_im_face_simplex(fm_im_mesh *m, int64_t t, int f, simplex *s);
/* The candidate points on the simplex (before projection onto its constraint): for an
 * edge its midpoint and the feet of t's other vertices, for a face its centroid, its
 * circumcentre and the foot of t's fourth vertex. Returns their number (at most 3). */
int fm_im_split_candidates(const fm_im_mesh *m, int64_t t, const simplex *s, double (*c)[3]);

#endif
