/*
 * lattice_internal.h -- what the files of the lattice share (private to model/lattice*.c).
 *
 * The lattice (lattice.h) is made in five parts, each a file, called by the driver
 * lattice.c; of each other only lattice_adaptive.c calls lattice_octree.c, and no file
 * calls back into one that calls it:
 *   lattice_uniform.c   the cubic and hexagonal (bcc) candidates, plane by plane;
 *   lattice_octree.c    the 2:1-graded octree of cells of the adaptive lattice;
 *   lattice_adaptive.c  the adaptive candidates, plane by plane, from that octree;
 *   lattice_guard.c     the guard: candidates too close to an input triangle;
 *   lattice_inside.c    the inside test: the region of a candidate, by rays.
 * Everything works on integer lattice coordinates (I, J, K), world point
 * origin + unit * (I, J, K), and on the triangles' corners scaled by c->scale (see
 * lattice_ctx).
 */
#ifndef FM_LATTICE_INTERNAL_H
#define FM_LATTICE_INTERNAL_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "model/lattice.h"
#include "model/octree.h"

/* Integer coordinates stay below 2^20 in magnitude (21-bit fields of a sort key). */
#define LATTICE_COORD_LIMIT (1 << 20)
/* The region answer of a ray that the doubles cannot decide (a region id is >= 0,
 * FM_EXTERIOR and FM_UNLABELLED are the other negatives). */
#define REGION_AMBIGUOUS (-3)

typedef struct candidate {
    int32_t ijk[3];
    double s; /* local spacing */
} candidate;

typedef struct cand_buf {
    candidate *v;
    int64_t n, cap;
} cand_buf;

typedef struct lattice_ctx {
    const fm_model *m;
    const fm_model_triangles *tris;
    fm_predicates *pred;
    const fm_lattice_params *par;
    fm_octree *tree;
    double lo[3], hi[3], diag, origin[3], unit, h, coarse, factor, slack;
    double cell_scale; /* cube edge of the lattice / spacing: 1 cubic, 2^(1/3) bcc */
    double jitter; /* largest offset of a point per axis, relative to its spacing (jitter) */
    double *target; /* per triangle: its mean edge length (setup), then for adaptive the
                     * leaf edge wanted near it */
    double *normal; /* adaptive: per triangle, (b - a) x (c - a) of its corners */
    double median_edge; /* of the triangles' mean edge lengths */
    int64_t leaves; /* adaptive: leaves of the balanced octree */
    int labelled;
    /* The lattice works on the triangles' corners times `scale`, a power of two that
     * brings the largest coordinate into [1, 2): exact, so every predicate keeps its sign,
     * and squared lengths neither overflow (1e300 models) nor underflow (1e-300). Lengths
     * in the context (h, coarse, diag, ...) are scaled; the output is scaled back. */
    double scale;
    double *corner; /* 3 per model vertex (tri_vertex) */
    const double *tbox; /* the octree's item boxes (tri_box) */
    const int32_t *tpos;
} lattice_ctx;

/* fmin and fmax of two numbers (never NaN here), as glibc's give them, without a call
 * into libm on the hot paths (gcc does not inline fmin/fmax under strict IEEE). */
static inline double min_d(double x, double y)
{
    return x < y ? x : y;
}

static inline double max_d(double x, double y)
{
    return x > y ? x : y;
}

static inline double dot3(const double *u, const double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

/* The bounding box of triangle t (fm_octree_item_box, without a call per box). */
static inline const double *tri_box(const lattice_ctx *c, int64_t t)
{
    return c->tbox + 6 * (int64_t)c->tpos[t];
}

static inline const double *tri_vertex(const lattice_ctx *c, int64_t t, int k)
{
    return &c->corner[3 * c->tris->vertices[3 * t + k]];
}

static inline void world(const lattice_ctx *c, const int32_t ijk[3], double p[3])
{
    for (int a = 0; a < 3; a++)
        p[a] = c->origin[a] + c->unit * (double)ijk[a];
}

/* The offset of the lattice point of index ijk and local spacing s from its ideal
 * position world(ijk), each component c->jitter x s x a number in [-1, 1) read from a
 * hash of ijk alone, so that it does not depend on the order or the partition in which
 * the points are made (c->jitter is 0 but for the hexagonal lattice, see
 * FM_LATTICE_JITTER). Without it the bcc lattice is degenerate while it is being
 * inserted: its planes hold many coplanar quadruples and its cubes cospherical octuples
 * (before their centres are in), and every such set an insertion or a recovery test
 * meets goes to the exact path of the predicates. Randomly offset points are coplanar or
 * cospherical only by accident of measure zero, and an offset of 7e-3 of the spacing is
 * far above the filters' error bounds (about 1e-14 relative) yet changes no Delaunay tet
 * of the finished bcc pattern (whose circumspheres keep every other lattice point away by
 * a finite fraction of the spacing) and moves the point by far less than the guard keeps
 * it from the faces. */
static inline void jitter(const lattice_ctx *c, const int32_t ijk[3], double s, double p[3])
{
    uint64_t x = ((uint64_t)(uint32_t)ijk[0] << 42) ^ ((uint64_t)(uint32_t)ijk[1] << 21) ^
                 (uint64_t)(uint32_t)ijk[2];
    /* splitmix64's finaliser: every bit of ijk reaches every bit of x */
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    x ^= x >> 31;
    const double amp = c->jitter * s;
    for (int a = 0; a < 3; a++) {
        /* 21 bits per axis: an integer in [-2^20, 2^20), times 2^-20 */
        const double u = ((double)((x >> (21 * a)) & 0x1fffff) - 0x1p20) * 0x1p-20;
        p[a] += amp * u;
    }
}

/* The lattice point of index ijk and local spacing s: world(ijk) offset by jitter. */
static inline void lattice_point(const lattice_ctx *c, const int32_t ijk[3], double s, double p[3])
{
    world(c, ijk, p);
    jitter(c, ijk, s, p);
}

static inline int boxes_touch(const double *box, const double lo[3], const double hi[3])
{
    return box[0] <= hi[0] && box[3] >= lo[0] && box[1] <= hi[1] && box[4] >= lo[1] &&
           box[2] <= hi[2] && box[5] >= lo[2];
}

/* Appends t to a growing index array; 0 when out of memory (the array is kept). */
static inline int push_index(int64_t **v, int64_t *n, int64_t *cap, int64_t t)
{
    if (*n == *cap) {
        const int64_t c = *cap ? 2 * *cap : 256;
        int64_t *w = realloc(*v, (size_t)c * sizeof *w);
        if (!w)
            return 0;
        *v = w;
        *cap = c;
    }
    (*v)[(*n)++] = t;
    return 1;
}

/* ------------------------------------------------------------------------------------
 * Candidate sources (lattice_uniform.c, lattice_octree.c, lattice_adaptive.c)
 * ---------------------------------------------------------------------------------- */
/* 24 bytes: ids fit int32, as there are at most FM_LATTICE_MAX_CANDIDATES / 8 cells. */
typedef struct cell {
    int32_t lo[3];
    int32_t size;  /* in units; the finest cells have size 2 (so centres are integer) */
    int32_t child; /* the first of 8 consecutive children, -1 for a leaf */
    int32_t parent; /* -1 for the root */
} cell;

typedef struct cell_tree {
    cell *v;
    int64_t n, cap;
    int64_t *work;
    int64_t nwork, capwork;
} cell_tree;

static inline void cell_box(const lattice_ctx *c, const cell *cl, double lo[3], double hi[3])
{
    for (int a = 0; a < 3; a++) {
        lo[a] = c->origin[a] + c->unit * (double)cl->lo[a];
        hi[a] = c->origin[a] + c->unit * (double)(cl->lo[a] + cl->size);
    }
}

/* Sort keys of the adaptive candidates of one plane K, J most significant, so that key
 * order is the candidates' (J, I) order. Every candidate has three coordinates of one
 * parity (leaf corners and centres: -root_half plus multiples of the leaf size, or of
 * half of it, the same on every axis), so within one K the J and I of the keys share a
 * parity and halving them keeps their order: the fields are (J - lo[1]) / 2 and
 * (I - lo[0]) / 2 over the box's index range lo, which keeps the radix sort to few
 * passes. Below the fields, the low KEY_LEVEL_BITS of a key hold the log2 of its leaf
 * size (lattice_adaptive.c). */
typedef struct key_packing {
    int32_t lo[3];
    int wi, wj; /* field widths */
} key_packing;

/* The candidates, plane by plane: each plane K's in (J, I) order, into a buffer reused
 * from plane to plane, so that the whole lattice never sits in memory (on small models
 * the first touch of fresh pages is a large part of the lattice's time). Adaptive:
 * the leaves (or blocks of eight sibling leaves) whose points lie on a plane are listed
 * per plane by a counting sort, and each plane's keys are sorted and merged on their
 * own. */
typedef struct cand_source {
    int adaptive, bcc;
    int64_t n[3];       /* uniform: the index ranges [-n, n] */
    int64_t k, kbegin, kend; /* the next plane, and the range [kbegin, kend) */
    int64_t bound;      /* at least the number of candidates */
    int32_t jlo, jhi;   /* every candidate's J is within */
    int32_t blo[3], bhi[3]; /* the box's index range (bbox_index_range) */
    /* adaptive */
    cell_tree t;
    key_packing kp;     /* (J, I) fields */
    int64_t *start;     /* per plane - blo[2]: the first of its entries (planes + 1) */
    int32_t *entry;     /* a leaf id, or -1 - the first child of a block of 8 leaves */
    uint64_t *keys;     /* one plane's keys, and the sort's scratch */
    int64_t capkeys;
} cand_source;

/* The index range [lo[a], hi[a]] along each axis of the points inside the bounding box:
 * by monotonicity of world(), exactly the indices whose coordinate is within the box's
 * (world() computes it by the same operations). */
static inline void bbox_index_range(const lattice_ctx *c, int32_t lim, int32_t lo[3], int32_t hi[3])
{
    for (int a = 0; a < 3; a++) {
        double f = floor((c->lo[a] - c->origin[a]) / c->unit) - 2;
        int64_t i = f < -(double)lim ? -lim : (f > (double)lim ? lim : (int64_t)f);
        while (i <= lim && c->origin[a] + c->unit * (double)i < c->lo[a])
            i++;
        lo[a] = (int32_t)i;
        f = ceil((c->hi[a] - c->origin[a]) / c->unit) + 2;
        i = f < -(double)lim ? -lim : (f > (double)lim ? lim : (int64_t)f);
        while (i >= -lim && c->origin[a] + c->unit * (double)i > c->hi[a])
            i--;
        hi[a] = (int32_t)i;
    }
}

/* The uniform source (hexagonal when bcc): every plane of [-n[2], n[2]]; fails with
 * FM_ERR_ARGUMENT or FM_ERR_MEMORY_LIMIT when the lattice would be too large. */
fm_status fm_lattice_uniform_source(lattice_ctx *c, int bcc, cand_source *src, fm_error *e);
/* The candidates of uniform plane K into out (its content replaced); -1 when out of
 * memory. */
int fm_lattice_uniform_plane(const lattice_ctx *c, const cand_source *src, int64_t k,
                             cand_buf *out);

/* Builds into *t the adaptive lattice's 2:1-balanced octree (see lattice.h for the
 * sizing rule) from c->target (per triangle its mean edge length; freed here, with
 * c->normal) and gives the root's half size in units (its cube is [-root_half,
 * root_half]^3). */
fm_status fm_lattice_graded_octree(lattice_ctx *c, cell_tree *t, int32_t *root_half,
                                   fm_error *e);

/* The adaptive source: the graded octree's leaves listed per plane into *src (and, with
 * keep_cells, the leaves into pts->cells). */
fm_status fm_lattice_adaptive_source(lattice_ctx *c, cand_source *src, fm_lattice_points *pts,
                                     fm_error *e);
/* The candidates of adaptive plane index k (K = blo[2] + k) into out, whose capacity is at
 * least src->capkeys. */
void fm_lattice_adaptive_plane(const lattice_ctx *c, cand_source *src, int64_t k,
                               cand_buf *out);

/* ------------------------------------------------------------------------------------
 * The inside test (lattice_inside.c)
 * ---------------------------------------------------------------------------------- */
typedef struct ray_event {
    double x, xlo, xhi; /* sharp: the crossing's abscissa; uncertain: an abscissa range */
    int64_t tri;
} ray_event;

typedef struct ray {
    const lattice_ctx *c;
    double p0[3], q[3];
    int axial; /* a lattice line: p0 q along +x, both ends beyond every triangle in x */
    ray_event *sharp, *fuzzy;
    int64_t nsharp, nfuzzy, capsharp, capfuzzy;
    int oom;
} ray;

/* What region_on_ray carries from one point of a lattice line to the next (the points
 * come in increasing x): the first sharp crossing beyond the last point, and the side of
 * the crossing triangle seen from before it. Every point before a crossing of the line is
 * on the same side of that triangle's plane (a line meets a plane once), so the exact
 * sign found for one holds for all. */
typedef struct ray_cursor {
    int64_t first;      /* no sharp crossing before it lies beyond px - slack */
    int64_t side_first; /* the crossing `side` belongs to, -1: none yet */
    int side;
} ray_cursor;

/* The lattice lines of one plane K share z: one octree query per plane gathers the
 * triangles whose boxes meet the plane (and the rays' x range), and a sweep in y hands
 * each line exactly the triangles whose boxes its ray touches, which is the set the
 * line's own octree query would give (the crossings are then sorted, so the order does
 * not matter). A triangle enters the sweep at the first line J whose y is at least its
 * box's low y: world y grows monotonically with J, so that is the line where the test
 * ylo <= y first holds, and a counting sort by that J orders the entries. */
typedef struct slab {
    int64_t *v;           /* the gathered triangles, then grouped by entry line */
    int64_t n, cap, next; /* v[0 .. next) have entered the sweep */
    int64_t *enter;       /* per gathered triangle: its entry line - jmin */
    int64_t *start;       /* per line - jmin: the first of its entries in v (jmax - jmin + 2) */
    int64_t *tmp;
    int64_t *active;      /* entered, and not yet passed (yhi >= the last line's y) */
    int64_t nactive, capall;
    int32_t jmin, jmax;   /* the lines' range of J */
    int oom;
} slab;

static inline void fm_lattice_cursor_reset(ray_cursor *cur)
{
    cur->first = 0;
    cur->side_first = -1;
    cur->side = 0;
}

/* Gathers the triangles for the lines at height z whose rays run over [x0, x1]; -1 when
 * out of memory. */
int fm_lattice_slab_gather(const lattice_ctx *c, slab *sl, double x0, double x1, double z);
/* The cast of line r (its p0, q at height y of the slab, line index j; lines come in
 * increasing j): the triangles it meets, sharp crossings sorted along x; -1 when out of
 * memory. */
int fm_lattice_cast_line(ray *r, slab *sl, double y, int32_t j);
/* The region of point p (abscissa p[0]) on the ray r, which runs along +x through p:
 * a region id, FM_EXTERIOR, or REGION_AMBIGUOUS when the doubles cannot tell. cur: NULL,
 * or the cursor of r's points so far (in increasing x). */
int32_t fm_lattice_region_on_ray(const ray *r, const double *p, ray_cursor *cur);
/* The region of p by re-casts from p itself in tilted directions (s: its local spacing,
 * xfar: the rays' far abscissa) until one decides: as fm_lattice_region_on_ray, or
 * INT32_MIN when out of memory. */
int32_t fm_lattice_region_by_recast(ray *r, const double *p, double s, double xfar);

/* ------------------------------------------------------------------------------------
 * The guard (lattice_guard.c)
 * ---------------------------------------------------------------------------------- */
/* The guard, by runs of nearby candidates of one lattice line: one octree query over
 * the union of their threshold boxes gathers the triangles, and each candidate then
 * tests those whose boxes touch its own box, which is the set its own query would give.
 * A candidate is guarded when one of them is closer than the threshold. */
typedef struct guard_lines {
    int32_t *reg;     /* per candidate of the line: its region on the line's ray */
    int64_t *idx;     /* the candidates of the line that need the guard */
    uint8_t *guarded; /* per entry of idx */
    int64_t *tri;     /* the gathered triangles */
    int64_t ntri, captri;
    int oom;
} guard_lines;

/* The end of the run of candidates b->v[idx[j0 ..]] that starts at j0 (at most n). */
int64_t fm_lattice_guard_run_end(const lattice_ctx *c, const cand_buf *b, const int64_t *idx,
                                 int64_t j0, int64_t n);
/* Fills g->guarded[j0 .. j1) for the candidates b->v[g->idx[j0 .. j1)]: 1 when one is
 * closer than its threshold to an input triangle. -1 when out of memory. */
int fm_lattice_guard_run(const lattice_ctx *c, const cand_buf *b, guard_lines *g, int64_t j0,
                         int64_t j1);

#endif
