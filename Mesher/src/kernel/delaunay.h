/*
 * delaunay.h -- incremental Delaunay tetrahedralization on an fm_tetmesh.
 *
 * Points are inserted by Bowyer-Watson cavities found from a visibility walk. Degenerate
 * (cospherical) configurations are decided by the symbolic perturbation of
 * fm_insphere_perturbed with the vertex indices as ids, so the result is the unique
 * Delaunay tetrahedralization of the perturbed points: valid, deterministic, and Delaunay
 * (empty circumsphere) for the unperturbed points too.
 */
#ifndef FM_DELAUNAY_H
#define FM_DELAUNAY_H

#include "kernel/mesh.h"

enum { FM_DT_TABLE_SHIFT = 6, FM_DT_TABLE_SIDE = 1 << FM_DT_TABLE_SHIFT };

/* A face of the cavity's boundary, and then the new tet built on it. */
typedef struct fm_bface {
    int32_t v[4];   /* the new tet's vertices: the cavity tet's with the point at `face` */
    fm_ref outer;   /* the reference across the boundary face, outside the cavity */
    uint32_t tet;   /* the new tet */
    /* The numbers in this cavity of the boundary vertices, in the order of
     * fm_tet_out_face[face] (kernel/tet.h). */
    uint16_t local[3];
    int32_t face;
} fm_bface;

typedef struct fm_edge_slot {
    uint64_t key;
    fm_ref ref;
    uint32_t stamp; /* the slot is in use when stamp == fm_dt.edge_stamp */
} fm_edge_slot;

/* Scratch of the insertion, kept between insertions so the hot path does not allocate. */
typedef struct fm_dt {
    fm_tetmesh *mesh;
    uint32_t *cavity;
    size_t cavity_len, cavity_cap;
    uint32_t *tested;
    size_t tested_len, tested_cap;
    fm_bface *bfaces;
    size_t bface_len, bface_cap;
    /* The cavity's boundary vertices numbered 0..num_local-1: local_vertex[k] is vertex
     * number k, and vertex_local[v + 1] is v's number (FM_VINF at 0), FM_NOREF outside
     * of an insertion. vertex_local_cap counts the vertices covered. */
    uint32_t *vertex_local;
    int64_t vertex_local_cap;
    int32_t *local_vertex;
    size_t num_local, local_cap;
    /* The new tets' faces through the new point, by directed boundary edge (local numbers
     * i -> j at i * FM_DT_TABLE_SIDE + j): no clearing, every entry read is written first. */
    fm_ref *edge_table;
    /* Fallback for huge cavities: a hash of undirected edges. */
    fm_edge_slot *edges;
    size_t edge_cap;
    uint32_t edge_stamp;
    uint32_t hint;      /* where the next walk starts */
    uint32_t rng;       /* face order of the walk */
    int all_hints;      /* keep every vertex's hint up to date on insertion (default) */
    int skip_final_hints; /* fm_dt_build leaves stale hints (for callers that never use them) */
    /* Optional: a face the cavity must not cross (constrained faces of later stages).
     * Returns non-zero when the face `ref` is a constraint. NULL: none. */
    int (*blocked)(void *user, fm_ref ref);
    void *blocked_user;
} fm_dt;

void fm_dt_init(fm_dt *dt, fm_tetmesh *mesh);
void fm_dt_clear(fm_dt *dt);

/* Builds the Delaunay tetrahedralization of the mesh's vertices 0..n-1 (already stored
 * in mesh->xyz) in BRIO-Hilbert order. dup_of[i] receives i, or the index of the vertex
 * that point i coincides with (then i is not in the mesh). With `renumber`, the vertices
 * are first stored in insertion order (much better memory locality) and
 * mesh->vertex_id[i] keeps the caller's index of vertex i, which is also its id for the
 * symbolic perturbation; dup_of then uses the new indices. */
fm_status fm_dt_build(fm_dt *dt, int64_t n, uint64_t seed, int renumber, fm_progress_fn progress,
                      void *progress_user, int32_t *dup_of, fm_error *error);

/* Inserts the mesh's vertices 0..n-1 (already stored in insertion order) into an empty
 * triangulation. A duplicate v of vertex w is recorded as dup_of[v] = w, or with ids as
 * dup_of[ids[v]] = ids[w]; the other entries of dup_of are left alone. */
fm_status fm_dt_insert_points(fm_dt *dt, int64_t n, fm_progress_fn progress, void *progress_user,
                              int32_t *dup_of, const int32_t *ids, fm_error *error);

/* Inserts vertex v (stored in the mesh, not yet in the triangulation). *duplicate is set
 * to the vertex v coincides with (then nothing is inserted), or -1. */
fm_status fm_dt_insert(fm_dt *dt, int32_t v, int32_t *duplicate, fm_error *error);

/* The tet containing point p, or an infinite tet whose hull face sees p; walk from
 * `start`. */
uint32_t fm_dt_locate(fm_dt *dt, const double *p, uint32_t start);

#endif
