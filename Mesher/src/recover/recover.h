/*
 * recover.h -- the recovery stage (fm_recover, recover.c) and the state its passes share.
 *
 * Recovery works on the Delaunay tetrahedralization of the model's vertices and inserts
 * Steiner points until every input edge is a chain of mesh edges (edges.c; a subsegment
 * missing only because the kernel's perturbation chose among cospherical configurations
 * is first made an edge by a flip that keeps the mesh Delaunay, edge_flips.h) and every
 * input triangle is the union of mesh triangles (faces.c; the tiling test is cover.c),
 * except the triangles that local re-triangulation of the tets they cross recovers without
 * a point (retri.c, applied once no more point is needed, since it leaves the mesh
 * non-Delaunay: Phase B of the round loop in recover.c). Steiner points are inserted
 * with the Delaunay kernel, recorded in the constraint record as lying on the edge or
 * triangle they were created on, and placed so that insertion cannot cycle: on an input
 * edge at a power-of-two distance from an input vertex (concentric protecting shells,
 * so that segments meeting at a small angle stop encroaching on each other) or, when
 * fewer vertices then encroach on the halves, next to the vertex that encroaches most
 * (edges.c: in a window where neither of two subsegments from a common input vertex
 * encroaches on the other), always within [0.2, 0.8] of the subsegment; inside an
 * input triangle at the circumcentre of a missing triangle of its vertices unless that
 * encroaches on the triangle's boundary, which is split instead. A bound on the number
 * of Steiner points turns any remaining pathology into a clear error.
 */
#ifndef FM_RECOVER_H
#define FM_RECOVER_H

#include "kernel/topology.h"
#include "recover/constraints.h"

/* Counters of the local re-triangulation (retri.c), per result: faces recovered with
 * 1 crossed edge (tet-tet), 2 (tet-pyramid), 3 (tet-prism), 4 (prism-prism), more
 * (general cavity); then the triangles deferred to Phase B, the Phase B restarts, and
 * how many of the recovered faces carried Steiner points (also counted by operator;
 * internal: fm_statistics has no field for it). */
enum {
    FM_RETRI_OPERATORS = 5,
    FM_RETRI_DEFERRED = FM_RETRI_OPERATORS,
    FM_RETRI_RESTARTS,
    FM_RETRI_STEINER,
    FM_RETRI_STATS
};

struct fm_retri_index;

/* A split point is rounded to double precision, off its subsegment by up to about 2^-53 of
 * the largest coordinate magnitude M of the subsegment's ends: once the subsegment is
 * within a few thousand ulps of M, split points no longer lie on it to any useful accuracy,
 * and two nearly touching input edges then encroach on each other's rounded points without
 * end (a vertex 1e-300 from an edge near x = 6 would be split into ever smaller pieces
 * far below the rounding of the split points). A subsegment whose largest coordinate difference is below
 * 2^-44 M (a split point would be off by up to ~2^-9 of its length) is not split: the
 * model is refused with the place named. M is local, so models of size 1e-300 (or with a
 * far-away vertex) are not affected elsewhere. */
#define FM_MIN_SPLIT_RELATIVE 0x1p-44

/* A triangle with Steiner points whose cavity a dry run fails to fill this many times
 * (at most once per face pass in which it is missing) is left to refinement: a triangle
 * whose fillings keep failing would otherwise pay a filling every round up to the bound on
 * rounds. A filling that succeeds is not counted: a triangle that stays fillable stays
 * deferred, however often its cavity changes (a dry run that finds the cavity its last
 * successful one filled, same subfaces, boundary faces and vertex sides, answers from
 * that without filling). */
#define FM_LOCAL_STEINER_TRIES 16

typedef struct fm_recovery {
    fm_tetmesh *mesh;
    fm_dt *dt;
    fm_constraints *con;
    int64_t max_steiner;     /* refuse to insert more Steiner points than this */
    int64_t last_refined;    /* the last input triangle the face pass refined, -1: none */
    int64_t steiner[FM_POINT_KIND_COUNT];
    int64_t flips;           /* subsegments made mesh edges by a flip (edge_flips.h) */
    uint64_t *edge_keys;     /* the input edges' sorted vertex pairs (edge_flips.c), or NULL */
    const fm_options *options; /* progress and abort (fm_report); set by fm_recover */
    /* scratch */
    int64_t *chain;
    int64_t chain_cap;
    uint32_t *star;
    int64_t star_cap;
    /* local re-triangulation (retri.c) */
    int64_t retri_stats[FM_RETRI_STATS];
    uint8_t *refine_mark;     /* per input triangle: 1 = recover by refinement only */
    uint8_t *steiner_tries;   /* per input triangle: dry runs with Steiner points that
                               * failed to fill its cavity */
    uint64_t *retri_sig;      /* per input triangle: the signature of the cavity its last
                               * successful dry run filled, 0: none (retri.c) */
    int64_t *deferred;        /* triangles the last face pass left to Phase B */
    int64_t num_deferred, deferred_cap;
    struct fm_retri_index *retri_index;
    /* per mesh vertex: its side of the triangle being re-triangulated, valid when
     * side_stamp[v] == side_epoch (one epoch per triangle) */
    uint32_t *side_stamp;
    int8_t *side_sign;
    int8_t *side_where;       /* for a vertex on the plane: where on it (retri.c) */
    int64_t side_cap;
    uint32_t side_epoch;
    /* nonzero (fm_recovery_init's choice): the face pass may also defer to Phase B a
     * missing triangle that carries Steiner points (on its edges or inside), when its
     * edges are recovered and a dry run of the local re-triangulation succeeds; zero
     * leaves such triangles to refinement */
    int local_steiner;
} fm_recovery;

/* Whether abc is a face of the recovery's mesh (fm_mesh_has_face with the recovery's star
 * scratch). */
static inline int fm_recovery_has_face(fm_recovery *r, int64_t a, int64_t b, int64_t c)
{
    return fm_mesh_has_face(r->mesh, (int32_t)a, (int32_t)b, (int32_t)c, &r->star,
                            &r->star_cap);
}

/* Prepares the recovery of the constraints con on the Delaunay mesh of dt (both borrowed:
 * recovery inserts into them). Local re-triangulation of triangles with Steiner points
 * is on. */
void fm_recovery_init(fm_recovery *r, fm_tetmesh *mesh, fm_dt *dt, fm_constraints *con);
/* Releases the recovery's own scratch and re-triangulation state (not mesh, dt, con). */
void fm_recovery_free(fm_recovery *r);

/* The recovery stage: makes every input edge a chain of mesh edges and every input
 * triangle a union of mesh triangles, inserting Steiner points (recorded in r->con) and,
 * once none is needed, re-triangulating locally. FM_ERR_RECOVERY_FAILED names the place
 * when the Steiner-point bound (50 per input vertex and triangle, plus 100000) or the
 * bound on rounds is reached; FM_ERR_ABORTED when the options' progress callback asks to
 * stop (options may be NULL: no progress). Fills the recovery's fields of stats (the
 * seconds of edges and faces, the local recoveries) when stats is not NULL. */
fm_status fm_recover(fm_recovery *r, const fm_options *options, fm_statistics *stats,
                     fm_error *error);

/* Inserts point xyz as a Steiner point of the given kind and owner (edge or triangle).
 * *inserted is 0 when the point coincides with an existing vertex (nothing changes). */
fm_status fm_recovery_insert(fm_recovery *r, const double xyz[3], fm_point_kind kind,
                             int64_t owner, int *inserted, fm_error *error);

/* One pass over the input edges: every subsegment missing from the mesh is split once.
 * *splits receives the number of Steiner points inserted. */
fm_status fm_recover_edges_pass(fm_recovery *r, int64_t *splits, fm_error *error);

/* Splits subsegment (u, v) of edge e (the protecting-shell rule). */
fm_status fm_split_subsegment(fm_recovery *r, int64_t e, int64_t u, int64_t v,
                              int *inserted, fm_error *error);

/* One pass over the input triangles: each one not yet covered by mesh triangles gets one
 * Steiner point (on it or on its boundary), except a plain one (no Steiner point on it or
 * its edges) whose edges are mesh edges and which local re-triangulation can recover
 * (retri.h): it goes to r->deferred instead, unless r->refine_mark says otherwise. With
 * r->local_steiner, the same holds for a triangle with Steiner points whose edges are
 * chains of mesh edges.
 * *insertions receives how many points were added. */
fm_status fm_recover_faces_pass(fm_recovery *r, int64_t *insertions, fm_error *error);

#endif
