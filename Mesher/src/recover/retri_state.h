/*
 * retri_state.h -- the state of one local re-triangulation (retri.h), shared by its
 * parts: the cavity (retri_cavity.c: which mesh entities are recovered constraints, the
 * side of abc's plane of every vertex, the crossed tets), the subfaces of a triangle with
 * Steiner points (retri_subfaces.c) and the gift-wrapping and replacement (retri.c).
 */
#ifndef FM_RETRI_STATE_H
#define FM_RETRI_STATE_H

#include <stdlib.h>

#include "common.h"
#include "recover/retri.h"

/* The results of the parts: 0 done, RT_REFUSE (the triangle is left to refinement),
 * RT_OOM (allocation failure). */
enum { RT_OOM = -2, RT_REFUSE = -1 };

/* orient3d(a, b, c, v), computed once per vertex and triangle: a vertex is tested in
 * every tet around it, and a vertex exactly on the plane (common on planar horizons)
 * costs an exact evaluation each time. For a vertex on the plane the cache also keeps
 * where it lies relative to the triangle (SIDE_*), decided in 2D once. */
enum { SIDE_UNKNOWN = 0, SIDE_OUT = 1, SIDE_IN = 2, SIDE_ON_EDGE = 3, SIDE_OWN = 4 };

struct fm_retri_index {
    int64_t nv;              /* vertices 0..nv-1 are covered by vt */
    int64_t *vt_off, *vt;    /* input vertex -> the triangles using it */
    int64_t *et_off, *et;    /* input edge -> its triangles */
    int64_t *ve_off, *ve;    /* input vertex -> its edges */
};

typedef struct {
    int32_t v[3];            /* oriented: the right-hand normal points into the part */
    fm_ref outer;            /* across the face outside the cavity; FM_NOREF for new faces */
    int side;                /* +1 above abc, -1 below */
} rt_face;

typedef struct {
    int32_t v;
    int s;                   /* side of abc's plane: orient3d(a, b, c, v) */
} rt_vert;

typedef struct {
    int32_t v[4];            /* positively oriented */
} rt_tet;

typedef struct {
    int32_t v;               /* a mesh vertex on the triangle */
    int edges;               /* bit k: it is on the triangle's edge k (its chain) */
} rt_own;

typedef struct {
    int32_t v[3];            /* oriented as abc */
    int exists;              /* already a mesh face: not part of the front */
} rt_sub;

typedef struct {
    uint64_t key;            /* the three vertices, sorted, 21 bits each or a hash */
    int32_t v[3];
    int64_t who;             /* new tet * 4 + face, or -1 - boundary face index */
} rt_slot;

#define GROW(arr, len, cap)                                                               \
    ((len) < (cap) ? 1 : fm_grow((void **)&(arr), &(cap), (cap) + 1, sizeof *(arr)))

typedef struct {
    fm_recovery *r;
    fm_tetmesh *m;
    fm_predicates *pred;
    int64_t t;
    int32_t abc[3];
    double A[3], B[3], C[3];
    uint32_t *tested;
    int64_t ntested, captested;
    uint32_t *cavity;
    int64_t ncavity, capcavity;
    uint64_t *xedges;        /* crossed edges */
    int64_t nxedges, capxedges;
    uint64_t *keys;          /* scratch edge keys */
    int64_t nkeys, capkeys;
    uint64_t *bkeys;         /* edges of boundary faces */
    int64_t nbkeys, capbkeys;
    rt_face *bfaces;
    int64_t nbfaces, capbfaces;
    rt_vert *verts;
    int64_t nverts, capverts;
    rt_face *front;
    int64_t nfront, capfront;
    rt_tet *tets;
    int64_t ntets, captets;
    int32_t *cand;
    int64_t ncand, capcand;
    /* Orientations the gift-wrapping reuses (retri.c), 2 while not computed. For the
     * step on front face uvw: orient3d(u, v, w, candidate) (cand_base), per front face G
     * orient3d(G, u), (G, v), (G, w) (front_base, 3 each) and its contacts with uvw and
     * uvw's edges (front_contact, 2 bits per test: known, bad); for the tested apex x:
     * orient3d(face, candidate) for the three faces through x (cand_apex, 3 each) and
     * orient3d(G, x) (front_apex). */
    int8_t *cand_base, *cand_apex, *front_base, *front_apex;
    uint16_t *front_contact;
    int64_t cap_cand_base, cap_cand_apex, cap_front_base, cap_front_apex, cap_front_contact;
    rt_slot *slots;
    int64_t nslots, capslots;
    int crossed_edges;
    int64_t work;            /* predicate evaluations of the gift-wrapping (see RT_WORK_MAX) */
    int axis, tri_sign;      /* abc's dominant normal axis and its orientation there */
    /* A triangle with Steiner points (steiner = 1): its own vertices (corners, chains of
     * its edges, points recorded inside it, sorted by vertex), the subfaces chosen on
     * them and the tets around them where the search for crossed tets starts. A plain
     * triangle has its corners and the single subface abc. */
    int steiner;
    rt_own *own;
    int64_t nown, capown;
    int64_t *bseg;           /* boundary subsegments, 2 local indices each */
    int64_t nbseg, capbseg;
    rt_sub *sub;
    int64_t nsub, capsub;
    uint32_t *seeds;
    int64_t nseeds, capseeds;
    /* When the subfaces are refused because two mesh edges between own vertices cross in
     * the projection (rounding put the own vertices off the plane): their ends, else -1. */
    int32_t clash[4];
} rt;

static inline const double *P(const rt *s, int32_t v) { return fm_vertex(s->m, v); }

static inline int is_corner(const rt *s, int32_t v)
{
    return v == s->abc[0] || v == s->abc[1] || v == s->abc[2];
}

static inline uint64_t edge_key(int32_t p, int32_t q)
{
    uint32_t lo = (uint32_t)(p < q ? p : q), hi = (uint32_t)(p < q ? q : p);
    return (uint64_t)lo << 32 | hi;
}

/* Builds the index of which input triangles and edges use each input vertex; NULL on
 * allocation failure. */
struct fm_retri_index *fm_rt_index_build(const fm_constraints *c);
void fm_rt_index_free(struct fm_retri_index *x);
/* Makes the side cache of r cover every mesh vertex and opens a new epoch. 0 on OOM. */
int fm_rt_side_cache_open(fm_recovery *r);
/* Finds the crossed tets of s's triangle, their boundary faces (with sides) and the
 * cavity's vertices, and checks that the cavity can be re-triangulated. 0, RT_REFUSE or
 * RT_OOM; the tets it tested keep their marks (s->tested), which the caller clears. */
int fm_rt_analyse(rt *s);
/* Chooses the subfaces of a triangle with Steiner points (retri_subfaces.c). 0,
 * RT_REFUSE or RT_OOM. Runs before any tet mark is set. */
int fm_rt_choose_subfaces(rt *s);
/* After the analysis: some subface is missing and the missing ones have their corners
 * among the cavity's vertices. 0 or RT_REFUSE. */
int fm_rt_check_subfaces(rt *s);

#endif
