/*
 * mesh.h -- the tetrahedral mesh as flat arrays.
 *
 * Per tet: 4 vertex indices (int32) and 4 neighbour references (uint32), in one record. A reference is
 * tet * 4 + face, where face i of a tet is the one opposite its vertex i, so one word says
 * both which tet is across and which of its faces is shared. 32-bit references address
 * 2^30 (over a billion) tets; the per-tet cost is 32 bytes plus 1 byte of marks.
 * The convex hull is closed by the infinite vertex FM_VINF: every hull face has an
 * "infinite" tet on its outer side, so every tet has 4 neighbours.
 * Deleted tets go on a free list (linked through their first neighbour word) and are
 * reused first. Every vertex keeps a hint: one tet that contains it.
 */
#ifndef FM_MESH_H
#define FM_MESH_H

#include <stddef.h>
#include <stdint.h>

#include "fragmesh.h"
#include "kernel/predicates.h"

typedef uint32_t fm_ref;           /* tet * 4 + face */
#define FM_NOREF UINT32_MAX
#define FM_VINF (-1)               /* the infinite vertex */
#define FM_VDEAD (-2)              /* vertex 0 of a tet on the free list */
#define FM_MAX_TETS (UINT32_C(1) << 30)

static inline uint32_t fm_ref_tet(fm_ref r) { return r >> 2; }
static inline int fm_ref_face(fm_ref r) { return (int)(r & 3u); }
static inline fm_ref fm_make_ref(uint32_t t, int face) { return (t << 2) | (uint32_t)face; }

/* One tet: its vertices and, per face i (opposite v[i]), the reference across it. The
 * two halves share a 32-byte record so that a visit touches one cache line. */
typedef struct fm_tet {
    int32_t v[4];
    fm_ref n[4];
} fm_tet;

typedef struct fm_tetmesh {
    /* vertices */
    double *xyz;          /* 3 per vertex */
    uint32_t *vertex_tet; /* a tet containing the vertex (a hint), FM_NOREF if none */
    /* The id of each vertex for symbolic perturbation and for the caller, when vertices
     * are stored in another order than the caller's (NULL: the index is the id). */
    int32_t *vertex_id;
    int64_t num_vertices, vertex_capacity;
    /* tets: slots [0, num_slots) are in use or on the free list */
    fm_tet *tets;           /* 64-byte aligned inside tets_block (owned by mesh.c) */
    void *tets_block;
    uint8_t *tet_mark;      /* scratch marks, 0 outside of an operation */
    uint32_t num_slots, slot_capacity;
    uint32_t free_head;     /* first free slot, FM_NOREF when none */
    uint32_t num_free;
    uint64_t memory_limit;  /* bytes, 0: none */
    int threads;            /* the workers a stage on this mesh may use (parallel.h), >= 1;
                             * 1 after init. No result depends on it. */
    fm_predicates pred;
} fm_tetmesh;

/* malloc and realloc for large arrays: the same, plus a request for transparent huge
 * pages (on a virtual machine a 4 KiB page fault can cost more than the work done on the
 * page; with 2 MiB pages there are 512 times fewer). Release with free(). */
void *fm_big_malloc(size_t bytes);
void *fm_big_realloc(void *old, size_t bytes);

/* Initialises an empty mesh (no allocation). */
void fm_tetmesh_init(fm_tetmesh *m);
/* Releases every array of the mesh. */
void fm_tetmesh_clear(fm_tetmesh *m);
/* Releases the tets, their marks and the vertex hints; the vertices stay (the mesh then
 * has no tet: for a caller that has copied the tets out and reads only coordinates). */
void fm_tetmesh_release_tets(fm_tetmesh *m);
/* The tets' storage for a caller that rewrites the tets into another layout of at most
 * sizeof(fm_tet) bytes per tet, in place: the block starts at or before m->tets, so the
 * k-th record written from the block's start ends at or before the end of slot k and never
 * reaches a slot not yet read when slots are read in increasing order. NULL when the mesh
 * has no slot. */
void *fm_tetmesh_tets_block(fm_tetmesh *m);
/* Hands the block of fm_tetmesh_tets_block over to the caller (who frees it with free())
 * and releases the rest as fm_tetmesh_release_tets does. */
void *fm_tetmesh_detach_tets(fm_tetmesh *m);
/* Ensures room for at least `vertices` vertices and `tets` tet slots. */
fm_status fm_tetmesh_reserve(fm_tetmesh *m, int64_t vertices, int64_t tets, fm_error *error);
/* Appends a vertex; returns its index through *index. */
fm_status fm_tetmesh_add_vertex(fm_tetmesh *m, const double xyz[3], int64_t *index,
                                fm_error *error);
/* A new tet slot (from the free list or appended), with marks cleared; its vertices and
 * neighbours are left for the caller to set. */
fm_status fm_tetmesh_new_tet(fm_tetmesh *m, uint32_t *tet, fm_error *error);
/* Puts tet t on the free list. */
void fm_tetmesh_free_tet(fm_tetmesh *m, uint32_t t);

static inline int fm_tet_is_dead(const fm_tetmesh *m, uint32_t t)
{
    return m->tets[t].v[0] == FM_VDEAD;
}
static inline int fm_tet_is_infinite(const fm_tetmesh *m, uint32_t t)
{
    const int32_t *v = m->tets[t].v;
    return v[0] == FM_VINF || v[1] == FM_VINF || v[2] == FM_VINF || v[3] == FM_VINF;
}
/* Links face fa of one tet with face fb of another, both ways. */
static inline void fm_tet_link(fm_tetmesh *m, fm_ref a, fm_ref b)
{
    m->tets[fm_ref_tet(a)].n[fm_ref_face(a)] = b;
    m->tets[fm_ref_tet(b)].n[fm_ref_face(b)] = a;
}
static inline int64_t fm_vertex_id(const fm_tetmesh *m, int32_t v)
{
    return m->vertex_id ? m->vertex_id[v] : v;
}
static inline const double *fm_vertex(const fm_tetmesh *m, int32_t v)
{
    return &m->xyz[3 * (size_t)v];
}
/* Sets every vertex's hint to a live tet containing it, FM_NOREF for vertices in none. */
void fm_tetmesh_rebuild_hints(fm_tetmesh *m);
/* Number of live finite tets (a full scan). */
int64_t fm_tetmesh_count_finite(const fm_tetmesh *m);

/* Renumbers the live finite tets to 0..n-1 in slot order, dropping infinite and dead
 * slots; neighbour references to dropped tets become FM_NOREF. The mesh is no longer
 * closed by the infinite vertex afterwards (only for results). */
fm_status fm_tetmesh_compact_finite(fm_tetmesh *m, fm_error *error);

#endif
