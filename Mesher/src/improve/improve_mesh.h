/*
 * improve_mesh.h -- the working mesh of the improvement stage (private to improve/):
 * working_mesh.c and working_mesh_build.c hold it, the operators and schedule.c use it.
 *
 * The tets are those of a kernel mesh (kernel/mesh.h): in place on the recovered mesh of the
 * pipeline, or a mesh built from arrays (fm_improve). Beside it, per slot, the region
 * (-1 for exterior, infinite and peeled tets: no operation modifies them, and a face
 * towards one is a wall, so the boundary needs no case of its own) and per vertex the
 * improvement's own data. A reference is tet * 4 + face (face i opposite vertex i), -1
 * where a mesh built from arrays has no neighbour. The constrained triangles form a hash
 * set of sorted vertex triples. A "wall" is a face the improvement must keep: a
 * constrained triangle, a face without neighbour, or a face between two regions.
 */
#ifndef FM_IMPROVE_MESH_H
#define FM_IMPROVE_MESH_H

#include <stdint.h>

#include "improve/improve.h"
#include "kernel/mesh.h"
#include "kernel/predicates.h"

typedef enum fm_im_mode {
    FM_IM_FIXED = 0,
    FM_IM_FREE = 1,    /* moves in 3D */
    FM_IM_PLANE = 2,   /* moves within the plane (geom: point a, unit normal n) */
    FM_IM_LINE = 3     /* moves along the line (geom: point a, point b) */
} fm_im_mode;

/* The sharp input features (forced.c), per point of the input and per input edge. */
typedef struct fm_im_sharp {
    int64_t num_points;        /* the points the record covers; later ones have no feature */
    const int64_t *owner;      /* the record's owner per point (borrowed; NULL: none) */
    double *vertex_angle;      /* per point: the smallest input face angle at it, degrees
                                  (360: no input face there) */
    int64_t *vertex_edge;      /* per point: the input edge at it of smallest edge_angle,
                                  -1 when no input edge there has two faces */
    int64_t num_edges;
    const int64_t *edge_ends;  /* 2 per input edge (borrowed) */
    double *edge_angle;        /* per input edge: the smallest angle between two input
                                  faces along it, degrees (360: fewer than two faces) */
} fm_im_sharp;

typedef struct fm_im_mesh {
    fm_tetmesh *k;         /* the tets, their adjacency, the vertices' coordinates */
    int owns_k;            /* built from arrays: released with the working mesh */
    int64_t nv, vcap;      /* vertices in use (== k->num_vertices), capacity of the
                              per-vertex arrays below */
    uint8_t *kind, *mode;
    uint8_t *removed;      /* per vertex: 1 when point insertion swallowed it */
    uint32_t *vmark;       /* per vertex: marks of a search (insert.c), see vmark_now */
    uint32_t vmark_now;
    double *geom;          /* 6 per vertex: FM_IM_PLANE a, n; FM_IM_LINE a, b */
    int64_t *owner;        /* per vertex: the record's input triangle (FACE) or input edge
                              (EDGE), -1 for other kinds or without a record */
    const fm_improve_input *rec;  /* the input record (borrowed): the input triangles'
                                     corners, the input edges' ends */
    int64_t *vtet;         /* one live tet of a region containing the vertex, -1 if none */
    int64_t scap;          /* capacity of the per-slot arrays below */
    int32_t *reg;          /* per slot: region, -1 for tets no operation touches */
    uint32_t *stamp;       /* per slot: visit stamps for searches */
    uint32_t stamp_now;
    int64_t live;          /* tets with a region */
    /* constrained triangles: open addressing over sorted triples, -1 = empty */
    int64_t *ckey;
    int64_t *cinput;       /* per ckey slot: the input triangle, FM_IM_INPUT_UNKNOWN if none */
    int64_t *corigin;      /* per ckey slot: the index in the input's constrained-triangle
                              list of the triangle it is (or was split from) */
    int64_t cmask;
    int64_t cused;         /* ckey slots not empty (live or deleted) */
    /* the constrained triangles made by boundary splits (split.c), in order: 3 vertices
     * and the origin each (some split again later: only those still in the set count) */
    int64_t *made;
    int64_t nmade, made_cap;
    int64_t splits_left;   /* boundary splits the budget still allows */
    int64_t split_tries_left;  /* failed split attempts it still allows */
    fm_predicates pred;
    double bad_min, bad_max;
    double cos_min, cos_max;   /* their cosines, for the angle-free bad test */
    double sine_safe;          /* a tet whose smallest sine exceeds this is not bad */
    /* scratch shared by the operations */
    int64_t *star;
    int64_t star_cap;
    /* change tracking, so that nothing is retried in vain: clock counts the changes
     * applied; changed[v] = the clock when a tet at v was last modified or a vertex
     * adjacent to v last moved; tried[t] and smooth_tried[v] = the clock when tet t was
     * last improved in vain, vertex v last smoothed in vain (0: never). An attempt is
     * worth repeating only when something at its vertices changed after it. */
    uint64_t clock;
    uint64_t *changed, *tried, *smooth_tried;
    /* the tets changed since the schedule last looked (fm_im_touch_tet), with
     * repetitions; dirty_lost when a push ran out of memory (then everything is looked at) */
    int64_t *dirty;
    int64_t ndirty, dirty_cap;
    int dirty_lost;
    double *qbuf;          /* per star tet qualities (smooth.c) */
    int64_t qbuf_cap;
    int keep_bad;              /* fm_im_replace and fm_im_smooth_vertex refuse any change
                                  that touches a bad tet (the polish, polish.c) */
    uint64_t memory_limit;     /* bytes of the working mesh (fm_im_bytes), 0: none */
    int limit_hit;             /* a growth was refused by the limit */
    fm_improve_stats *stats;
    const fm_im_sharp *sharp;  /* the forced causes' features (owned by the caller; NULL:
                                  no bad tet is forced) */
} fm_im_mesh;

static inline int32_t *fm_im_tv(const fm_im_mesh *m, int64_t t)
{
    return m->k->tets[t].v;
}
/* The reference across face ref & 3 of tet ref >> 2; -1 when there is none. */
static inline int64_t fm_im_nb(const fm_im_mesh *m, int64_t ref)
{
    const fm_ref r = m->k->tets[ref >> 2].n[ref & 3];
    return r == FM_NOREF ? -1 : (int64_t)r;
}
static inline void fm_im_set_nb(fm_im_mesh *m, int64_t ref, int64_t to)
{
    m->k->tets[ref >> 2].n[ref & 3] = to < 0 ? FM_NOREF : (fm_ref)to;
}
static inline const double *fm_im_x(const fm_im_mesh *m, int64_t v)
{
    return &m->k->xyz[3 * v];
}
static inline int64_t fm_im_slots(const fm_im_mesh *m)
{
    return (int64_t)m->k->num_slots;
}
/* Whether slot t holds a tet of a region (the only ones the improvement looks at). */
static inline int fm_im_live(const fm_im_mesh *m, int64_t t)
{
    return !fm_tet_is_dead(m->k, (uint32_t)t) && m->reg[t] >= 0;
}

/* Scratch of one worker for vertex stars. */
typedef struct fm_im_star_scratch {
    int64_t *tets;         /* the star */
    int64_t *set;          /* a hashed visited set of it */
    int64_t cap, set_cap;
} fm_im_star_scratch;

/* ---- working_mesh_build.c: the working mesh from the input arrays ---- */
/* Builds *m from *in (adjacency, constrained triangles, the record check, vertex modes);
 * FM_ERR_ARGUMENT for inconsistent input (see fm_improve). Release with fm_im_mesh_clear
 * (also after a failure). */
fm_status fm_im_mesh_build(fm_im_mesh *m, const fm_improve_input *in, fm_error *error);
void fm_im_mesh_clear(fm_im_mesh *m);
/* The working mesh on kernel mesh k in place, with region (one per slot; infinite tets
 * are set to -1); the kinds, record and constrained triangles from *in. */
fm_status fm_im_mesh_attach(fm_im_mesh *m, fm_tetmesh *k, int32_t *region,
                            const fm_improve_input *in, fm_error *error);
/* The movement mode and geometry of vertex v from its kind and owner alone (PLANE in its
 * input triangle's plane, LINE along its input edge, FREE for lattice and volume points,
 * FIXED otherwise); the walls at v are not looked at. */
void fm_im_constraint_mode(fm_im_mesh *m, int64_t v);
/* Whether input triangle tri of the record has input edge e as an edge (edges are unique
 * by their end points). */
int fm_im_triangle_has_edge(const fm_improve_input *in, int64_t tri, int64_t e);
/* Sets the bad-tet thresholds (degrees) and the quantities derived from them. */
void fm_im_set_thresholds(fm_im_mesh *m, double bad_min, double bad_max);
/* Grow the per-vertex / per-slot arrays to cap entries; 0 when out of memory. */
int fm_im_grow_vertices(fm_im_mesh *m, int64_t cap);
int fm_im_grow_slots(fm_im_mesh *m, int64_t cap);

/* ---- working_mesh.c ---- */
/* The constrained-triangle set of in->triangles with their input triangles, and the
 * check that every one of them is a face of the mesh: seen marks, per slot of m->ckey,
 * the triangles found as faces (the first one of in->triangles not seen is the error). */
fm_status fm_im_build_constrained(fm_im_mesh *m, const fm_improve_input *in, fm_error *error);
fm_status fm_im_check_constrained_present(const fm_im_mesh *m, const fm_improve_input *in,
                                          const uint8_t *seen, fm_error *error);
int fm_im_is_constrained(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c);
/* The slot of the constrained triangle (a, b, c) in m->ckey, -1 when it is not one. */
int64_t fm_im_constrained_slot(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c);
/* The input triangle of the constrained triangle (a, b, c): -1 when (a, b, c) is not
 * constrained, FM_IM_INPUT_UNKNOWN when the record names none (or more than one). */
#define FM_IM_INPUT_UNKNOWN (-2)
int64_t fm_im_constrained_input(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c);
/* The origin of the constrained triangle (a, b, c) (see corigin), -1 when not one. */
int64_t fm_im_constrained_origin(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c);
/* Adds (a, b, c) to the constrained set with its input triangle and origin (growing the
 * table); 0 when out of memory or over the memory limit. Removes it. */
int fm_im_constrained_add(fm_im_mesh *m, int64_t a, int64_t b, int64_t c, int64_t input,
                          int64_t origin);
void fm_im_constrained_remove(fm_im_mesh *m, int64_t a, int64_t b, int64_t c);
/* Whether face f of live tet t is a wall. */
int fm_im_is_wall(const fm_im_mesh *m, int64_t t, int f);
/* The vertices of face f of tet t, oriented so that the right-hand normal points out. */
void fm_im_face_out(const fm_im_mesh *m, int64_t t, int f, int64_t out[3]);
/* Collects the live tets incident to vertex v into m->star; returns their number, or -1
 * when out of memory. */
int64_t fm_im_vertex_star(fm_im_mesh *m, int64_t v);
/* The tets of fm_im_vertex_star(m, v) in the same order into s->tets, reading the mesh
 * only (a visited set of its own instead of the stamps), so that workers may call it at
 * once with scratch each. limit > 0: at most limit tets are collected, limit + 1 returned
 * when there are more. -1 when out of memory. */
int64_t fm_im_vertex_star_scratch(const fm_im_mesh *m, int64_t v, int64_t limit,
                                  fm_im_star_scratch *s);
void fm_im_star_scratch_clear(fm_im_star_scratch *s);
/* Replaces the live tets old[0..nold) (all of one region) by the tets whose vertex sets
 * are newv[0..nnew) (4 each, any order), which must tile the same polyhedron. Each new tet
 * is oriented by a face it shares with the cavity boundary; the change is refused unless
 * every boundary face of the cavity is a face of exactly one new tet with the same outward
 * orientation, the other new faces pair up with opposite orientations (so the new tets
 * form a closed pseudo-manifold with the cavity's boundary), every new tet is positively
 * oriented (exact), the smallest quality of the new tets exceeds must_exceed and there are
 * no more bad tets among the new than among the old. Those
 * conditions make the new tets a triangulation of the cavity (a degree argument).
 * Returns 1 when acceptable (and, if commit, applied), 0 when refused, -1 when out of
 * memory; *new_min (may be NULL) receives the new tets' worst quality when checked. */
/* The largest cavity replaced at once: old tets, new tets. */
#define FM_IM_MAX_OLD 64
#define FM_IM_MAX_NEW 128
int fm_im_replace(fm_im_mesh *m, const int64_t *old, int nold, const int64_t (*newv)[4],
                  int nnew, double must_exceed, int commit, double *new_min);
/* A free tet slot with the per-slot arrays grown to cover it; -1 when out of memory or
 * over the limit. */
int64_t fm_im_new_slot(fm_im_mesh *m);
/* Smallest sine of live tet t. */
double fm_im_quality(const fm_im_mesh *m, int64_t t);
/* Whether live tet t is bad; with min_deg/max_deg not NULL also its dihedral range. */
int fm_im_is_bad(const fm_im_mesh *m, int64_t t, double *min_deg, double *max_deg);

/* A fresh value for m->stamp marks (a search marks its tets with it). */
uint32_t fm_im_next_stamp(fm_im_mesh *m);
/* Records that tet t (and so every vertex of it) changed at the current clock. */
void fm_im_touch_tet(fm_im_mesh *m, int64_t t);
/* Appends a free vertex of the given kind at x (no tet uses it yet); returns its index,
 * or -1 when out of memory. fm_im_pop_vertex takes back the last one while still unused. */
int64_t fm_im_add_vertex(fm_im_mesh *m, const double *x, uint8_t kind);
/* Bytes the working mesh takes with these vertex and slot capacities. */
uint64_t fm_im_bytes(const fm_im_mesh *m, int64_t vcap, int64_t tcap);
void fm_im_pop_vertex(fm_im_mesh *m);

/* ---- smooth.c ---- */
/* Smart smoothing of vertex v: returns 1 when it moved (the worst quality of its star
 * rose and every incident tet stays positively oriented), 0 when not, -1 out of memory. */
int fm_im_smooth_vertex(fm_im_mesh *m, int64_t v);
/* The same smoothing in two halves, for workers: fm_im_smooth_compute reads the mesh only
 * (with scratch of the caller's own) and gives the position fm_im_smooth_vertex would
 * move v to now, past its gate: -1 out of memory, 0 without a star (nothing to record), 1
 * when v stays, 2 when it moves to x. fm_im_smooth_record then does the rest of
 * fm_im_smooth_vertex, at v's turn in the order of a serial run, once the caller has
 * written x to the mesh: the change clock and the touched tets of a move (moved), or the
 * vain attempt (!moved); -1 out of memory. */
typedef struct fm_im_smooth_scratch {
    fm_im_star_scratch star;
    double *qbuf;
    int64_t qbuf_cap;
    fm_predicates pred;      /* initialised by the caller, absorbed into the mesh's */
} fm_im_smooth_scratch;
int fm_im_smooth_compute(const fm_im_mesh *m, int64_t v, fm_im_smooth_scratch *s,
                         double x[3]);
int fm_im_smooth_record(fm_im_mesh *m, int64_t v, int moved);
/* fm_im_smooth_vertex on each of verts[0..n) (ascending, movable, past their gates) with
 * the result of calling it in that order, on the workers: in waves of vertices that share
 * no tet, each after the waves of the earlier vertices around it. Adds the moves to
 * *smoothed; -1 out of memory (*failed_at: the vertex, or -1), else 0. */
int fm_im_smooth_round(fm_im_mesh *m, const int64_t *verts, int64_t n, int64_t *smoothed,
                       int64_t *failed_at);
/* Puts x on the plane or line vertex v moves in (from its recorded constraint). */
void fm_im_project(const fm_im_mesh *m, int64_t v, double *x);

/* ---- flip.c (each returns 1 when applied, 0 when refused, -1 out of memory) ---- */
int fm_im_flip23(fm_im_mesh *m, int64_t t, int f);
/* Edge (t's local vertices i, j): 3-2 when three tets surround it, 4-4 when four. */
int fm_im_flip32(fm_im_mesh *m, int64_t t, int i, int j);
int fm_im_flip44(fm_im_mesh *m, int64_t t, int i, int j);
/* The tets around edge (local i, j) of t in order, and the ring vertices: ring[k] is
 * shared by around[k] and around[k+1]. Returns the count (<= max), 0 when the edge is on
 * a wall-free path to the boundary (open ring) or the ring is longer than max. */
int fm_im_edge_ring(const fm_im_mesh *m, int64_t t, int i, int j, int64_t *around,
                    int64_t *ring, int max, int64_t *a, int64_t *b);

/* ---- insert.c ---- */
/* Point insertion for bad tet t: tries a few candidate points, grows for each a cavity
 * that p sees (from its Delaunay cavity, through non-wall faces, greedily swallowing the
 * tet behind the worst new tet), joins p to the best cavity's boundary, and keeps the
 * change only when the worst quality of the cavity rises; then smooths p. Free lattice
 * and volume vertices inside the cavity disappear. 1 when applied, 0 when not, -1 out of
 * memory. */
int fm_im_insert(fm_im_mesh *m, int64_t t);

/* ---- split.c ---- */
/* A Steiner point on a constrained triangle or subsegment of bad live tet t: on an edge of
 * t that lies on an input edge (an FM_POINT_EDGE point) or inside a face of t that is a
 * constrained triangle (an FM_POINT_FACE point), with a cavity around it on every side,
 * each side keeping its region; every constrained triangle through the point is split with
 * it, the pieces keeping its input triangle. Kept only when the worst quality of the live
 * tets replaced rises and neither a bad tet nor an unforced bad tet is added. 1 when applied (the kind of the point in
 * *kind, may be NULL), 0 when not, -1 out of memory. */
int fm_im_split_boundary(fm_im_mesh *m, int64_t t, int *kind);

/* ---- polish.c ---- */
/* The interior operators on tet t, the first that helps: smoothing of its vertices, flips
 * 3-2, 4-4, 2-3, point insertion (those in enables). 1 when one was applied, 0 when none
 * helped, -1 out of memory. The schedule follows them with boundary splits and peel-off. */
int fm_im_interior_ops(fm_im_mesh *m, const fm_improve_input *in, int64_t t);
/* After the schedule (when in->polish): rounds over the worst good tets with smoothing,
 * flips and point insertion, with m->keep_bad set, so that no bad tet is touched; at most
 * a number of attempts proportional to the live tets, and none after in->seconds_budget
 * from t_start. FM_ERR_MEMORY, FM_ERR_MEMORY_LIMIT. */
fm_status fm_im_polish(fm_im_mesh *m, const fm_improve_input *in, double t_start,
                       fm_error *error);

/* ---- peel.c ---- */
/* Removes bad tet t when it has a boundary face, none of its boundary faces is a
 * constrained triangle, and every vertex keeps another tet. 1 when removed. */
int fm_im_peel(fm_im_mesh *m, int64_t t);

/* ---- forced.c ---- */
/* The features of the input triangles of *in on the points of m (their coordinates as
 * the improvement starts: input points never move). Release with fm_im_sharp_clear (also
 * after a failure). FM_ERR_MEMORY. */
fm_status fm_im_sharp_build(fm_im_sharp *s, const fm_im_mesh *m, const fm_improve_input *in,
                            fm_error *error);
void fm_im_sharp_clear(fm_im_sharp *s);
/* The cause that forces bad live tet t (an fm_forced_kind): of its vertices' features
 * below bad_min the one of smallest angle, its ids (point indices, smaller first; -1
 * where the kind has fewer) into ids; FM_FORCED_NONE and -1 -1 when there is none. */
int fm_im_forced_cause(const fm_im_mesh *m, int64_t t, int64_t ids[2]);
/* The same for a would-be tet of vertices v (not yet in the mesh; a vertex beyond the
 * input's points, added by the improvement, lies on no input feature). */
int fm_im_forced_cause_of(const fm_im_mesh *m, const int64_t v[4], int64_t ids[2]);

/* ---- stats.c ---- */
/* Counts bad and forced tets and fills the histograms and extremes of *stats (before:
 * after == 0); per slot, when not NULL, bad (1 when bad), forced (the fm_forced_kind),
 * forced_ids (2 per slot) and screen: the FM_IM_SCREEN_ bits of the slot's live tet, the
 * answers that fm_im_is_bad (without range) and fm_im_quality < worth give for it now. */
#define FM_IM_SCREEN_BAD 1
#define FM_IM_SCREEN_WORTH 2
void fm_im_collect(const fm_im_mesh *m, fm_improve_stats *stats, int after, uint8_t *bad,
                   uint8_t *forced, int64_t *forced_ids, uint8_t *screen, double worth);

#endif
