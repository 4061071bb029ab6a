/*
 * lattice.c -- see lattice.h.
 *
 * Three steps, each over integer lattice coordinates (I, J, K), world point
 * origin + unit * (I, J, K):
 *   1. candidates: the chosen lattice inside the model's bounding box (for adaptive, the
 *      corners and centres of the leaves of a 2:1-balanced octree), each with its local
 *      spacing s, produced one plane K at a time into a reused buffer (see cand_source)
 *      rather than all at once: on small models the first touch of fresh memory pages
 *      costs more than the arithmetic;
 *   2. the guard: a candidate closer than guard_factor * s to an input triangle is
 *      dropped. The octree over the triangles gives the triangles whose boxes meet the
 *      threshold ball's box; the distance to each is computed in double. That is safe
 *      here: the threshold is a quality margin, not a topological decision, so a point
 *      whose distance is within rounding (~1e-15 of the model size) of the threshold may
 *      go either way without harm, while a point on or near a face (computed distance
 *      ~1e-15 of the model size, far below any threshold we allow, see
 *      LATTICE_MIN_RELATIVE) is always dropped. The computation is the same sequence of
 *      IEEE operations on every run (no contraction, see Mesher/CMakeLists.txt), so the
 *      decision is deterministic;
 *   3. the exterior test: which region the candidate lies in, from the first triangle a
 *      ray from it meets (labelled models: the label on the candidate's side, exact
 *      orient3d; a dangling face gives its one region), or from the parity of the
 *      crossings (unlabelled). Hits are found exactly (fm_segment_triangle). Rays run
 *      along +x, one per lattice line (all candidates with the same J, K share it), so
 *      the work is per line, not per point; only the order of the crossings along the
 *      ray is taken from doubles, and any case where that order is within the rounding
 *      slack, or where the ray meets an edge, a vertex or a face's plane, is cast again
 *      from the point itself in slightly tilted directions. A point no ray resolves is
 *      dropped: leaving a lattice point out is always safe.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/lattice.h"
#include "model/octree.h"

/* The smallest spacing accepted, relative to the bounding-box diagonal: it keeps the
 * threshold (>= 0.5e-6 diagonal) far above both the distance rounding (~1e-15) and the
 * ray slack below, which is what makes the double decisions safe. */
#define LATTICE_MIN_RELATIVE 1e-6
/* Crossings along a ray closer than this (relative to the diagonal) to the point or to
 * each other are "too close to call". The crossing abscissae computed in double are
 * accurate to ~1e-9 of the diagonal once grazing hits are excluded (below). */
#define LATTICE_RAY_SLACK 1e-7
/* A crossing whose triangle normal makes |cos| < this with the ray is grazing: its
 * abscissa is ill-conditioned, so it counts as an uncertain event. */
#define LATTICE_GRAZING 1e-6
/* Integer coordinates stay below 2^20 in magnitude (21-bit fields of a sort key). */
#define LATTICE_COORD_LIMIT (1 << 20)
#define LATTICE_MAX_DEPTH 19
/* Octree over the triangles: at most 3 per cell, as the issue asks. */
#define LATTICE_OCTREE_LEAF 3
/* Tilted re-casts: the far end is offset sideways by these fractions of the local
 * spacing (irrational-looking, so that structured models do not line up with them). */
#define LATTICE_RECASTS 4
static const double recast_offset[LATTICE_RECASTS][2] = {
    {0.2718281828, 0.3141592654}, {-0.4142135624, 0.1732050808},
    {0.1618033989, -0.3316624790}, {-0.2236067977, -0.2645751311}};

/* The bcc lattice of cube edge a has 2 points per a^3; a = 2^(1/3) h gives one point per
 * h^3 like the cubic lattice of spacing h, so that equal spacings mean equal densities
 * (and the adaptive lattice's near-surface spacing compares with the others'). Its
 * nearest-neighbour distance is then 0.866 a = 1.09 h. A literal, not cbrt(), so that
 * every libm gives the same points. */
#define LATTICE_CBRT2 1.2599210498948731648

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
static double min_d(double x, double y)
{
    return x < y ? x : y;
}

static double max_d(double x, double y)
{
    return x > y ? x : y;
}

/* The bounding box of triangle t (fm_octree_item_box, without a call per box). */
static const double *tri_box(const lattice_ctx *c, int64_t t)
{
    return c->tbox + 6 * (int64_t)c->tpos[t];
}

static const double *tri_vertex(const lattice_ctx *c, int64_t t, int k)
{
    return &c->corner[3 * c->tris->vertices[3 * t + k]];
}

/* Fills c->corner (the model's vertices, scaled: shared by the triangles rather than
 * copied per corner, a sixth of the memory) and c->scale, which depends only on the
 * triangles' corners. */
static fm_status scale_corners(lattice_ctx *c, fm_error *e)
{
    const int64_t n = c->tris->count, nv = c->m->num_vertices;
    c->corner = malloc((size_t)(nv ? nv : 1) * 3 * sizeof *c->corner);
    if (!c->corner)
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    double big = 0;
    for (int64_t t = 0; t < n; t++)
        for (int k = 0; k < 3; k++) {
            const double *p = fm_model_vertex(c->m, c->tris->vertices[3 * t + k]);
            for (int a = 0; a < 3; a++)
                big = max_d(big, fabs(p[a]));
        }
    int ex = big > 0 && isfinite(big) ? -ilogb(big) : 0;
    ex = ex > 1000 ? 1000 : (ex < -1000 ? -1000 : ex); /* 2^ex and 2^-ex both normal */
    c->scale = ldexp(1.0, ex);
    /* a vertex on no triangle may overflow here; it is never read */
    for (int64_t v = 0; v < nv; v++) {
        const double *p = fm_model_vertex(c->m, v);
        for (int a = 0; a < 3; a++)
            c->corner[3 * v + a] = p[a] * c->scale;
    }
    return FM_OK;
}

static void world(const lattice_ctx *c, const int32_t ijk[3], double p[3])
{
    for (int a = 0; a < 3; a++)
        p[a] = c->origin[a] + c->unit * (double)ijk[a];
}

static int progress(const lattice_ctx *c, double fraction)
{
    return c->par->progress ? c->par->progress(c->par->progress_user, FM_STAGE_LATTICE, fraction) : 0;
}

static fm_status aborted(fm_error *e)
{
    return fm_fail(e, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted while generating the lattice");
}

/* The k-th smallest of v[0 .. n) (v is permuted): the value qsort would put at k,
 * by quickselect (median-of-three pivots, Hoare partition). */
static double select_kth(double *v, int64_t n, int64_t k)
{
    int64_t lo = 0, hi = n - 1;
    while (lo < hi) {
        const int64_t mid = lo + (hi - lo) / 2;
        double a = v[lo], b = v[mid], d = v[hi];
        const double pivot = a < b ? (b < d ? b : (a < d ? d : a)) : (a < d ? a : (b < d ? d : b));
        int64_t i = lo, j = hi;
        while (i <= j) {
            while (v[i] < pivot)
                i++;
            while (v[j] > pivot)
                j--;
            if (i <= j) {
                const double w = v[i];
                v[i++] = v[j];
                v[j--] = w;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            break; /* v[j+1 .. i-1] all equal the pivot */
    }
    return v[k];
}

static int push_candidate(cand_buf *b, const int32_t ijk[3], double s)
{
    if (b->n == b->cap) {
        int64_t cap = b->cap ? 2 * b->cap : 1024;
        candidate *v = realloc(b->v, (size_t)cap * sizeof *v);
        if (!v)
            return -1;
        b->v = v;
        b->cap = cap;
    }
    memcpy(b->v[b->n].ijk, ijk, sizeof b->v[b->n].ijk);
    b->v[b->n++].s = s;
    return 0;
}

/* ------------------------------------------------------------------------------------
 * Point-triangle distance
 * ---------------------------------------------------------------------------------- */
static double dot3(const double *u, const double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

static double dist2_to(const double *p, const double *a, const double *ab, double u,
                       const double *ac, double w)
{
    double d[3];
    for (int k = 0; k < 3; k++)
        d[k] = p[k] - (a[k] + u * ab[k] + w * ac[k]);
    return dot3(d, d);
}

/* The closest point is found by the Voronoi region of p among the triangle's vertices,
 * edges and interior, from the signs of dot products (the barycentric formulation). */
double fm_point_triangle_distance2(const double *p, const double *a, const double *b,
                                   const double *c)
{
    double ab[3], ac[3], ap[3], bp[3], cp[3];
    for (int k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k];
        ac[k] = c[k] - a[k];
        ap[k] = p[k] - a[k];
        bp[k] = p[k] - b[k];
        cp[k] = p[k] - c[k];
    }
    const double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
    if (d1 <= 0 && d2 <= 0)
        return dot3(ap, ap);
    const double d3 = dot3(ab, bp), d4 = dot3(ac, bp);
    if (d3 >= 0 && d4 <= d3)
        return dot3(bp, bp);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0)
        return dist2_to(p, a, ab, d1 / (d1 - d3), ac, 0.0);
    const double d5 = dot3(ab, cp), d6 = dot3(ac, cp);
    if (d6 >= 0 && d5 <= d6)
        return dot3(cp, cp);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0)
        return dist2_to(p, a, ab, 0.0, ac, d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return dist2_to(p, a, ab, 1.0 - w, ac, w);
    }
    const double den = va + vb + vc;
    if (!(den > 0)) /* degenerate triangle (validated models have none): nearest vertex */
        return fmin(dot3(ap, ap), fmin(dot3(bp, bp), dot3(cp, cp)));
    return dist2_to(p, a, ab, vb / den, ac, vc / den);
}

/* ------------------------------------------------------------------------------------
 * Uniform lattices
 * ---------------------------------------------------------------------------------- */
/* The index range [-n, n] along axis a that covers the box (points outside are filtered
 * by coordinates afterwards). */
static int64_t half_range(const lattice_ctx *c, int a)
{
    double half = 0.5 * (c->hi[a] - c->lo[a]);
    double n = floor(half / c->unit) + 1;
    return n < (double)LATTICE_COORD_LIMIT ? (int64_t)n : LATTICE_COORD_LIMIT;
}

/* The index ranges [-n, n] of the uniform lattice, with the checks on its size. */
static fm_status uniform_range(lattice_ctx *c, int bcc, int64_t n[3], fm_error *e)
{
    double total = 1;
    for (int a = 0; a < 3; a++) {
        n[a] = half_range(c, a);
        if (n[a] >= LATTICE_COORD_LIMIT - 1)
            return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                           "lattice spacing %g is too small for the model's extent %g along "
                           "axis %d", c->h / c->scale, (c->hi[a] - c->lo[a]) / c->scale, a);
        total *= (double)(2 * n[a] + 1);
    }
    if (bcc)
        total /= 4; /* a quarter of the half-unit grid: all even or all odd */
    if (total > (double)FM_LATTICE_MAX_CANDIDATES)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "lattice spacing %g gives about %.3g candidate points (at most %lld "
                       "are supported): use a larger spacing",
                       c->h / c->scale, total, (long long)FM_LATTICE_MAX_CANDIDATES);
    if (c->par->memory_limit && total * sizeof(candidate) > (double)c->par->memory_limit)
        return fm_fail(e, FM_ERR_MEMORY_LIMIT, -1, -1, -1, -1, -1,
                       "the lattice of spacing %g (about %.3g candidates) exceeds the memory "
                       "limit of %llu bytes", c->h / c->scale, total,
                       (unsigned long long)c->par->memory_limit);
    return FM_OK;
}

/* ------------------------------------------------------------------------------------
 * Adaptive lattice: a 2:1-balanced octree of cubic cells in lattice units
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

static int add_cell(cell_tree *t, const int32_t lo[3], int32_t size, int64_t parent)
{
    if (t->n == t->cap) {
        int64_t cap = t->cap ? 2 * t->cap : 4096;
        cell *v = realloc(t->v, (size_t)cap * sizeof *v);
        if (!v)
            return -1;
        t->v = v;
        t->cap = cap;
    }
    memcpy(t->v[t->n].lo, lo, sizeof t->v[t->n].lo);
    t->v[t->n].size = size;
    t->v[t->n].child = -1;
    t->v[t->n].parent = (int32_t)parent;
    t->n++;
    return 0;
}

static int push_work(cell_tree *t, int64_t id)
{
    if (t->nwork == t->capwork) {
        int64_t cap = t->capwork ? 2 * t->capwork : 4096;
        int64_t *w = realloc(t->work, (size_t)cap * sizeof *w);
        if (!w)
            return -1;
        t->work = w;
        t->capwork = cap;
    }
    t->work[t->nwork++] = id;
    return 0;
}

/* Splits leaf id into 8 children (bit 0 of the child index: x, bit 1: y, bit 2: z). */
static int split_cell(cell_tree *t, int64_t id)
{
    if (t->n + 8 > t->cap) {
        int64_t cap = t->cap ? 2 * t->cap : 4096;
        cell *v = realloc(t->v, (size_t)cap * sizeof *v);
        if (!v)
            return -1;
        t->v = v;
        t->cap = cap;
    }
    const int32_t half = t->v[id].size / 2;
    int32_t base[3];
    memcpy(base, t->v[id].lo, sizeof base);
    const int64_t first = t->n;
    cell *ch = &t->v[first];
    for (int k = 0; k < 8; k++) {
        for (int a = 0; a < 3; a++)
            ch[k].lo[a] = base[a] + (((k >> a) & 1) ? half : 0);
        ch[k].size = half;
        ch[k].child = -1;
        ch[k].parent = (int32_t)id;
    }
    t->n += 8;
    t->v[id].child = (int32_t)first;
    return 0;
}

/* The plane test of a triangle against the box of centre ctr and half-extents ext (of
 * [lo, hi]: 0.5 (lo + hi) and 0.5 (hi - lo)): |s| is the distance of the box centre to
 * the plane times |n|, r the box's half-extent along n times |n|. */
static void plane_test(const lattice_ctx *c, int64_t t, const double ctr[3], const double ext[3],
                       double *s, double *r)
{
    const double *a = tri_vertex(c, t, 0), *n = &c->normal[3 * t];
    *r = ext[0] * fabs(n[0]) + ext[1] * fabs(n[1]) + ext[2] * fabs(n[2]);
    *s = n[0] * (ctr[0] - a[0]) + n[1] * (ctr[1] - a[1]) + n[2] * (ctr[2] - a[2]);
}

/* Whether triangle t may meet the box (conservative: box against the triangle's plane;
 * the caller already checked the bounding boxes). Only sizing depends on it, so a false
 * "yes" merely refines a cell more than needed. */
static int tri_meets_box(double s, double r)
{
    return fabs(s) <= r * (1 + 1e-9);
}

/* The looser test that decides which triangles a split cell hands down to its children:
 * a triangle that passes tri_meets_box for a child passes this for the parent. (The
 * child's centre is within the parent's half-extent minus the child's of the parent's
 * centre, so its true plane distance is at most the parent's r; the rounding of s and r
 * is below 1e-8 r, as cells are at least the floor, >= 1e-6 of the diagonal, and every
 * coordinate is within the root cube of a few diagonals.) */
static int tri_may_meet_children(double s, double r)
{
    return fabs(s) <= r * (1 + 1e-3);
}

static int boxes_touch(const double *box, const double lo[3], const double hi[3])
{
    return box[0] <= hi[0] && box[3] >= lo[0] && box[1] <= hi[1] && box[4] >= lo[1] &&
           box[2] <= hi[2] && box[5] >= lo[2];
}

static void cell_box(const lattice_ctx *c, const cell *cl, double lo[3], double hi[3])
{
    for (int a = 0; a < 3; a++) {
        lo[a] = c->origin[a] + c->unit * (double)cl->lo[a];
        hi[a] = c->origin[a] + c->unit * (double)(cl->lo[a] + cl->size);
    }
}

static int box_meets_bbox(const lattice_ctx *c, const double lo[3], const double hi[3])
{
    for (int a = 0; a < 3; a++)
        if (hi[a] < c->lo[a] || lo[a] > c->hi[a])
            return 0;
    return 1;
}

/* Per cell of the refinement: the triangles its parent handed down, a range of one of two
 * pools (the parents' level and the current one: cells are processed level by level). */
typedef struct tri_lists {
    int32_t *count; /* per cell: the length of its list; the lists of one level follow
                     * each other in cell order, so each starts where the last ended */
    int64_t cap;
    int32_t *pool[2]; /* triangle ids (the octree holds at most INT32_MAX) */
    int64_t npool[2], cappool[2];
} tri_lists;

static int lists_reserve(tri_lists *l, int64_t cells)
{
    if (cells <= l->cap)
        return 0;
    const int64_t cap = cells + cells / 2 + 64;
    int32_t *n = realloc(l->count, (size_t)cap * sizeof *n);
    if (!n)
        return -1;
    l->count = n;
    l->cap = cap;
    return 0;
}

static int pool_reserve(tri_lists *l, int k, int64_t n)
{
    if (n <= l->cappool[k])
        return 0;
    int64_t cap = l->cappool[k] ? 2 * l->cappool[k] : 4096;
    while (cap < n)
        cap *= 2;
    int32_t *v = realloc(l->pool[k], (size_t)cap * sizeof *v);
    if (!v)
        return -1;
    l->pool[k] = v;
    l->cappool[k] = cap;
    return 0;
}

static int pool_push(tri_lists *l, int k, int64_t t)
{
    if (l->npool[k] == l->cappool[k]) {
        const int64_t cap = l->cappool[k] ? 2 * l->cappool[k] : 4096;
        int32_t *v = realloc(l->pool[k], (size_t)cap * sizeof *v);
        if (!v)
            return -1;
        l->pool[k] = v;
        l->cappool[k] = cap;
    }
    l->pool[k][l->npool[k]++] = (int32_t)t;
    return 0;
}

/* Refinement: a cell is split while it is larger than the target of a triangle it
 * meets, or (when it meets the bounding box) larger than the coarse limit. Cells are
 * split breadth first, so sizes do not increase along the cell array; each split cell
 * hands each child the triangles that may still make it split (box touching the child,
 * target below the child's size, plane near the parent), so that no cell searches the
 * whole model. The decisions are those of testing every triangle touching the cell. */
static fm_status refine_tree(lattice_ctx *c, cell_tree *t, fm_error *e)
{
    tri_lists l;
    memset(&l, 0, sizeof l);
    fm_status st = FM_OK;
    const int64_t nt = c->tris->count;
    int cur = 0; /* pool holding the current level's lists; 1 - cur receives the next's */
    int32_t level_size = t->v[0].size;
    int32_t *down = NULL; /* the triangles handed down by the current cell */
    uint8_t *sides = NULL; /* per such triangle: the children it goes to (bit k: child k) */
    down = malloc((size_t)(nt ? nt : 1) * sizeof *down);
    sides = malloc((size_t)(nt ? nt : 1));
    if (!down || !sides || lists_reserve(&l, t->cap) < 0)
        goto oom;
    {
        double lo[3], hi[3];
        cell_box(c, &t->v[0], lo, hi);
        for (int64_t k = 0; k < nt; k++)
            if (boxes_touch(tri_box(c, k), lo, hi) && pool_push(&l, cur, k) < 0)
                goto oom;
    }
    l.count[0] = (int32_t)l.npool[cur];
    int64_t first = 0; /* the current cell's list in pool[cur] */
    for (int64_t id = 0; id < t->n; id++) {
        const cell cl = t->v[id];
        if (cl.size <= 2)
            break; /* breadth first: every later cell is as small */
        if (cl.size != level_size) { /* a new level: the parents' lists are no longer needed */
            level_size = cl.size;
            cur = 1 - cur;
            l.npool[1 - cur] = 0;
            first = 0;
        }
        const int32_t *list = l.pool[cur] + first;
        first += l.count[id];
        double lo[3], hi[3], mid[3], ctr[3], ext[3];
        const double size = c->unit * (double)cl.size, half = 0.5 * size;
        int split = size > c->cell_scale * c->coarse * (1 + 1e-12);
        if (!split && l.count[id] == 0)
            continue; /* nothing can split it */
        cell_box(c, &cl, lo, hi);
        if (!box_meets_bbox(c, lo, hi))
            continue;
        for (int a = 0; a < 3; a++) {
            mid[a] = c->origin[a] + c->unit * (double)(cl.lo[a] + cl.size / 2); /* the
                                                      * children's common corner (cell_box) */
            ctr[a] = 0.5 * (lo[a] + hi[a]);
            ext[a] = 0.5 * (hi[a] - lo[a]);
        }
        const int hand_down = cl.size > 4; /* children of size 2 never split */
        int64_t ndown = 0, per_child[8] = {0};
        for (int64_t i = 0; i < l.count[id]; i++) {
            const int64_t tri = list[i];
            const double tg = c->target[tri];
            double s, r;
            plane_test(c, tri, ctr, ext, &s, &r);
            if (!split && tri_meets_box(s, r))
                split = 1;
            if (hand_down && tg < half && tri_may_meet_children(s, r)) {
                /* the children whose halves the box touches: bit k for child k */
                const double *bx = tri_box(c, tri);
                const unsigned mx = (bx[0] <= mid[0] ? 0x55u : 0u) | (bx[3] >= mid[0] ? 0xAAu : 0u);
                const unsigned my = (bx[1] <= mid[1] ? 0x33u : 0u) | (bx[4] >= mid[1] ? 0xCCu : 0u);
                const unsigned mz = (bx[2] <= mid[2] ? 0x0Fu : 0u) | (bx[5] >= mid[2] ? 0xF0u : 0u);
                const unsigned m = mx & my & mz;
                down[ndown] = (int32_t)tri;
                sides[ndown++] = (uint8_t)m;
                for (unsigned w = m; w; w &= w - 1)
                    per_child[__builtin_ctz(w)]++;
            }
        }
        if (!split)
            continue;
        if (split_cell(t, id) < 0)
            goto oom;
        if (t->n > FM_LATTICE_MAX_CANDIDATES / 8) {
            st = fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                         "the adaptive lattice of fine size %g needs too many cells (%lld)",
                         c->h / c->scale, (long long)t->n);
            goto out;
        }
        if (lists_reserve(&l, t->n) < 0)
            goto oom;
        /* the children's lists in child order, each in the order of the cell's list */
        const int next = 1 - cur;
        int64_t at[8], total = l.npool[next];
        for (int k = 0; k < 8; k++) {
            at[k] = total;
            l.count[t->v[id].child + k] = (int32_t)per_child[k];
            total += per_child[k];
        }
        if (pool_reserve(&l, next, total) < 0)
            goto oom;
        int32_t *pool = l.pool[next];
        for (int64_t i = 0; i < ndown; i++)
            for (unsigned w = sides[i]; w; w &= w - 1)
                pool[at[__builtin_ctz(w)]++] = down[i];
        l.npool[next] = total;
    }
    goto out;
oom:
    st = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                 "the adaptive lattice of fine size %g: out of memory for %lld cells",
                 c->h / c->scale, (long long)t->n);
out:
    free(down);
    free(sides);
    free(l.count);
    free(l.pool[0]);
    free(l.pool[1]);
    return st;
}

/* The set of the split cells' centres, relative to the root's low corner (21 bits per
 * axis, the root being at most 2^20 units wide): a centre names one cell, as its lowest
 * set bit is half the cell's size. A cell exists exactly when its parent is split, so
 * the balance asks it whether the neighbour of P's size around a probe exists, which is
 * nearly always so, before walking the tree. Only the split cells (an eighth of all) are
 * kept, so that the table stays small and in cache. Open addressing; 0 (never a centre)
 * marks a free slot. */
typedef struct centre_set {
    uint64_t *v;
    int64_t n, mask;
    int shift;
} centre_set;

static int64_t centre_slot(const centre_set *h, uint64_t key)
{
    return (int64_t)((key * 0x9E3779B97F4A7C15ull) >> h->shift);
}

static int centre_has(const centre_set *h, uint64_t key)
{
    for (int64_t i = centre_slot(h, key);; i = (i + 1) & h->mask) {
        if (h->v[i] == key)
            return 1;
        if (h->v[i] == 0)
            return 0;
    }
}

static void centre_put(centre_set *h, uint64_t key)
{
    int64_t i = centre_slot(h, key);
    while (h->v[i] != 0 && h->v[i] != key)
        i = (i + 1) & h->mask;
    h->n += h->v[i] == 0;
    h->v[i] = key;
}

/* Makes room for `more` keys (load at most 1/2), rehashing when it grows. */
static int centre_reserve(centre_set *h, int64_t more)
{
    if (h->v && 2 * (h->n + more) <= h->mask + 1)
        return 0;
    int bits = 8;
    while (((int64_t)1 << bits) < 2 * (h->n + more))
        bits++;
    uint64_t *v = calloc((size_t)1 << bits, sizeof *v);
    if (!v)
        return -1;
    centre_set g = {v, 0, ((int64_t)1 << bits) - 1, 64 - bits};
    for (int64_t i = 0; h->v && i <= h->mask; i++)
        if (h->v[i])
            centre_put(&g, h->v[i]);
    free(h->v);
    *h = g;
    return 0;
}

static uint64_t cell_centre_key(const cell *cl, int32_t rootlo)
{
    const int32_t half = cl->size / 2;
    return (uint64_t)(uint32_t)(cl->lo[0] + half - rootlo) |
           ((uint64_t)(uint32_t)(cl->lo[1] + half - rootlo) << 21) |
           ((uint64_t)(uint32_t)(cl->lo[2] + half - rootlo) << 42);
}

/* 2:1 balance over all 26 neighbours. Every neighbour of a leaf L lies in its parent P
 * or in one of P's 26 neighbours of P's size, and L's neighbours must be no larger than
 * 2 L.size = P.size: so it is enough that the cells around each such parent P are no
 * larger than P, which checks the 8 children of P at once. Splits only shrink cells, so a
 * parent once checked stays balanced. Every split is forced, so the result is the unique
 * coarsest balanced refinement. */

/* Splits the cells around probe (outside the checked parent pid, in the root) down to
 * pid's size, queueing the new leaves. -1 when out of memory. */
static int balance_probe(cell_tree *t, int64_t pid, const int32_t probe[3], centre_set *cs,
                         uint8_t **done, int64_t *done_cap)
{
    const cell P = t->v[pid];
    const int32_t rootlo = t->v[0].lo[0];
    uint32_t differ = 0; /* the bits where the probe and P's centre differ */
    for (int a = 0; a < 3; a++)
        differ |= (uint32_t)(probe[a] - rootlo) ^ (uint32_t)(P.lo[a] + P.size / 2 - rootlo);
    /* up from P to the first ancestor holding the probe, then down: neighbours are mostly
     * near in the tree. Cells are aligned to their size from the root's corner, so that
     * ancestor is the one of size 2^(highest differing bit + 1) (the probe lies outside
     * P, so it is larger than P). */
    int64_t node = pid;
    for (uint32_t up = differ / (uint32_t)P.size; up > 0; up >>= 1)
        node = t->v[node].parent;
    while (t->v[node].size > P.size) {
        if (t->v[node].child < 0) {
            if (split_cell(t, node) < 0 || centre_reserve(cs, 1) < 0)
                return -1;
            centre_put(cs, cell_centre_key(&t->v[node], rootlo));
            if (t->n > *done_cap) {
                const int64_t cap = t->n + t->n / 2 + 64;
                uint8_t *dn = realloc(*done, (size_t)cap);
                if (!dn)
                    return -1;
                memset(dn + *done_cap, 0, (size_t)(cap - *done_cap));
                *done = dn;
                *done_cap = cap;
            }
            const int64_t first = t->v[node].child;
            for (int k = 0; k < 8; k++)
                if (push_work(t, first + k) < 0)
                    return -1;
        }
        const cell *nd = &t->v[node];
        const int32_t half = nd->size / 2;
        int k = 0;
        for (int a = 0; a < 3; a++)
            if (probe[a] >= nd->lo[a] + half)
                k |= 1 << a;
        node = nd->child + k;
    }
    return 0;
}

static fm_status balance_tree(lattice_ctx *c, cell_tree *t, fm_error *e)
{
    const int32_t rootlo = t->v[0].lo[0], roothi = t->v[0].lo[0] + t->v[0].size;
    int64_t done_cap = t->n + t->n / 2 + 64;
    uint8_t *done = calloc((size_t)done_cap, 1); /* per node: its neighbourhood checked */
    centre_set cs = {0};
    if (!done || centre_reserve(&cs, (t->n - 1) / 8 + (t->n - 1) / 32 + 64) < 0) {
        free(done);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    for (int64_t id = 0; id < t->n; id++)
        if (t->v[id].child >= 0)
            centre_put(&cs, cell_centre_key(&t->v[id], rootlo));
    fm_status st = FM_OK;
    /* The work is a stack holding first the leaves of the refined tree in id order, then
     * the leaves made by splits: those leaves are not stored but taken from `rest` down
     * once the stored part is empty, which visits the same ids in the same order. */
    int64_t rest = t->n - 1;
    t->nwork = 0;
    for (;;) {
        int64_t id;
        if (t->nwork > 0)
            id = t->work[--t->nwork];
        else if (rest >= 0)
            id = rest--;
        else
            break;
        if (t->v[id].child >= 0 || t->v[id].parent < 0 || done[t->v[id].parent])
            continue;
        const int64_t pid = t->v[id].parent;
        done[pid] = 1;
        const cell P = t->v[pid];
        /* per axis and offset -1, 0, 1: the probe coordinate, the key field of the centre of
         * the probe's cell of twice P's size, and whether the probe is outside the root */
        int32_t pr[3][3];
        uint64_t field[3][3];
        unsigned out_of[3] = {0, 0, 0};
        const uint32_t above = ~(2 * (uint32_t)P.size - 1);
        for (int a = 0; a < 3; a++) {
            const int32_t centre = P.lo[a] + P.size / 2;
            for (int o = 0; o < 3; o++) {
                pr[a][o] = centre + (o - 1) * P.size;
                out_of[a] |= (unsigned)(pr[a][o] <= rootlo || pr[a][o] >= roothi) << o;
                const uint32_t x = (uint32_t)(pr[a][o] - rootlo);
                field[a][o] = (uint64_t)((x & above) | (uint32_t)P.size) << (21 * a);
            }
        }
        for (int oz = 0; oz < 3; oz++) {
            if ((out_of[2] >> oz) & 1)
                continue;
            for (int oy = 0; oy < 3; oy++) {
                if ((out_of[1] >> oy) & 1)
                    continue;
                for (int ox = 0; ox < 3; ox++) {
                    if ((ox == 1 && oy == 1 && oz == 1) || ((out_of[0] >> ox) & 1))
                        continue;
                    if (centre_has(&cs, field[0][ox] | field[1][oy] | field[2][oz]))
                        continue; /* its parent is split: the neighbour of P's size exists */
                    const int32_t probe[3] = {pr[0][ox], pr[1][oy], pr[2][oz]};
                    if (balance_probe(t, pid, probe, &cs, &done, &done_cap) < 0) {
                        st = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
                        goto out;
                    }
                }
            }
        }
        if (t->n > FM_LATTICE_MAX_CANDIDATES / 8) {
            st = fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                         "the adaptive lattice of fine size %g needs too many cells (%lld)",
                         c->h / c->scale, (long long)t->n);
            goto out;
        }
    }
out:
    free(done);
    free(cs.v);
    return st;
}

/* Sort keys of the adaptive candidates of one plane K, J most significant, so that key
 * order is the candidates' (J, I) order. Every candidate has three coordinates of one
 * parity (leaf corners and centres: -root_half plus multiples of the leaf size, or of
 * half of it, the same on every axis), so within one K the J and I of the keys share a
 * parity and halving them keeps their order: the fields are (J - lo[1]) / 2 and
 * (I - lo[0]) / 2 over the box's index range lo, which keeps the radix sort to few
 * passes. The log2 of each key's leaf size travels in an array of its own. */
typedef struct key_packing {
    int32_t lo[3];
    int wi, wj; /* field widths */
} key_packing;

static int bits_for(int64_t range)
{
    int b = 1;
    while (((int64_t)1 << b) <= range)
        b++;
    return b;
}

/* Sorts v[0..n) by the low `bits` bits of the keys, stably (LSD radix sort in the
 * number of passes that costs least for n keys; a digit that is the same in every key
 * is skipped), moving lv[0..n) along. tmp and lvtmp hold n entries, count
 * 2^RADIX_MAX_DIGIT. qsort's comparisons were most of the adaptive lattice's time.
 * Returns the sorted array (v or tmp; *lv likewise). */
#define RADIX_MAX_DIGIT 16
static uint64_t *radix_sort_keys(uint64_t *v, uint64_t *tmp, uint8_t **lv, uint8_t *lvtmp,
                                 int64_t n, int bits, int64_t *count)
{
    int passes = (bits + RADIX_MAX_DIGIT - 1) / RADIX_MAX_DIGIT;
    double best = -1;
    for (int p = passes, p0 = passes; p <= p0 + 3 && p <= bits; p++) {
        /* per pass: two sweeps over the keys, two over the buckets */
        const double cost = (double)p * (12.0 * (double)n + 4.0 * ldexp(1.0, (bits + p - 1) / p));
        if (best < 0 || cost < best) {
            best = cost;
            passes = p;
        }
    }
    const int digit = passes ? (bits + passes - 1) / passes : 1;
    const uint64_t mask = ((uint64_t)1 << digit) - 1;
    const int64_t buckets = (int64_t)1 << digit;
    for (int shift = 0; shift < bits; shift += digit) {
        memset(count, 0, (size_t)buckets * sizeof *count);
        for (int64_t i = 0; i < n; i++)
            count[(v[i] >> shift) & mask]++;
        if (n == 0 || count[(v[0] >> shift) & mask] == n)
            continue;
        int64_t sum = 0;
        for (int64_t d = 0; d < buckets; d++) {
            const int64_t k = count[d];
            count[d] = sum;
            sum += k;
        }
        const uint8_t *l = *lv;
        for (int64_t i = 0; i < n; i++) {
            const int64_t at = count[(v[i] >> shift) & mask]++;
            tmp[at] = v[i];
            lvtmp[at] = l[i];
        }
        uint8_t *lw = *lv;
        *lv = lvtmp;
        lvtmp = lw;
        uint64_t *w = v;
        v = tmp;
        tmp = w;
    }
    return v;
}

/* The index range [lo[a], hi[a]] along each axis of the points inside the bounding box:
 * by monotonicity of world(), exactly the indices whose coordinate is within the box's
 * (world() computes it by the same operations). */
static void bbox_index_range(const lattice_ctx *c, int32_t lim, int32_t lo[3], int32_t hi[3])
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
    uint8_t *levels;    /* per key (and the scratch): log2 of its leaf size */
    int64_t capkeys;
    int64_t *count;     /* the radix sort's buckets */
} cand_source;

static void source_free(cand_source *src)
{
    free(src->t.v);
    free(src->t.work);
    free(src->start);
    free(src->entry);
    free(src->keys);
    free(src->levels);
    free(src->count);
    memset(src, 0, sizeof *src);
}

static int32_t log2_size(int32_t size)
{
    return (int32_t)__builtin_ctz((unsigned)size);
}

/* The leaf cl is one of eight siblings forming a block: cl is the first child, all eight
 * are leaves, and the parent is within the box's index range. */
static int is_block(const cand_source *src, int64_t id)
{
    const cell *cl = &src->t.v[id];
    if (cl->parent < 0 || id != src->t.v[cl->parent].child)
        return 0;
    const cell *P = &src->t.v[cl->parent];
    for (int a = 0; a < 3; a++)
        if (!(P->lo[a] >= src->blo[a] && P->lo[a] + P->size <= src->bhi[a]))
            return 0;
    for (int k = 1; k < 8; k++)
        if (src->t.v[id + k].child >= 0)
            return 0;
    return 1;
}

/* Per axis of leaf cl: bit q of ok[a] when its q-th coordinate (q = 0 low side, 1 high
 * side, 2 centre) is within the box's index range. */
static void leaf_ok(const cand_source *src, const cell *cl, unsigned ok[3])
{
    for (int a = 0; a < 3; a++) {
        const int32_t lo = cl->lo[a], hi = cl->lo[a] + cl->size;
        if (lo >= src->blo[a] && hi <= src->bhi[a]) {
            ok[a] = 7u; /* the common case: the leaf within the range */
            continue;
        }
        const int32_t at[3] = {lo, hi, lo + cl->size / 2};
        ok[a] = 0;
        for (int q = 0; q < 3; q++)
            ok[a] |= (unsigned)(at[q] >= src->blo[a] && at[q] <= src->bhi[a]) << q;
    }
}

/* What leaf id puts on the planes: ENTRY_BLOCK when it is the first of a block of 8
 * sibling leaves (27 corners and 8 centres on the planes P.lo + {0, 1/4, 1/2, 3/4, 1} P.size
 * of their parent P), else bit q for each of its planes lo, lo + size, lo + size / 2
 * (q = 0, 1, 2) holding some of its points within the box's index range. */
#define ENTRY_BLOCK 0x80u
static unsigned entry_code(const cand_source *src, int64_t id)
{
    if (is_block(src, id))
        return ENTRY_BLOCK;
    unsigned ok[3];
    leaf_ok(src, &src->t.v[id], ok);
    unsigned code = 0;
    for (int q = 0; q < 3; q++) {
        const unsigned mx = q == 2 ? (ok[0] >> 2) & 1u : ok[0] & 3u;
        const unsigned my = q == 2 ? (ok[1] >> 2) & 1u : ok[1] & 3u;
        code |= (unsigned)(((ok[2] >> q) & 1u) && mx && my) << q;
    }
    return code;
}

/* Builds the graded octree and lists its leaves per plane into *out. */
static fm_status adaptive_source(lattice_ctx *c, cand_source *out, fm_lattice_points *pts,
                                 fm_error *e)
{
    /* Targets: the edge length of each triangle (setup), within [fine, coarse], as a leaf
     * edge; a leaf is split while it is more than FM_LATTICE_LEVEL_ROUND x a target it meets,
     * so the leaf size is the target rounded to the nearest power-of-two level. */
    const int64_t nt = c->tris->count;
    for (int64_t t = 0; t < nt; t++)
        c->target[t] = c->cell_scale * fmin(fmax(c->target[t], c->h), c->coarse) *
                       FM_LATTICE_LEVEL_ROUND;
    c->normal = malloc((size_t)(nt ? nt : 1) * 3 * sizeof *c->normal);
    if (!c->normal)
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t t = 0; t < nt; t++) {
        const double *a = tri_vertex(c, t, 0), *b = tri_vertex(c, t, 1), *d = tri_vertex(c, t, 2);
        double u[3], v[3];
        for (int k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            v[k] = d[k] - a[k];
        }
        c->normal[3 * t] = u[1] * v[2] - u[2] * v[1];
        c->normal[3 * t + 1] = u[2] * v[0] - u[0] * v[2];
        c->normal[3 * t + 2] = u[0] * v[1] - u[1] * v[0];
    }
    /* The root: the cube of side fine * 2^D centred at the origin that holds the box. */
    double ext = 0;
    for (int a = 0; a < 3; a++)
        ext = fmax(ext, c->hi[a] - c->lo[a]);
    int depth = 0;
    while (depth <= LATTICE_MAX_DEPTH && c->cell_scale * c->h * ldexp(1.0, depth) < ext)
        depth++;
    if (depth > LATTICE_MAX_DEPTH)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "adaptive lattice fine size %g is too small for the model's extent %g "
                       "(at most 2^%d cells per side)", c->h / c->scale, ext / c->scale,
                       LATTICE_MAX_DEPTH);
    cand_source *src = out;
    src->adaptive = 1;
    cell_tree *tp = &src->t;
    fm_status s = FM_OK;
    const int32_t root_half = (int32_t)1 << depth;
    const int32_t root_lo[3] = {-root_half, -root_half, -root_half};
    if (add_cell(tp, root_lo, 2 * root_half, -1) < 0)
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    s = refine_tree(c, tp, e);
    /* only the refinement reads them: their memory goes to what follows */
    free(c->target);
    c->target = NULL;
    free(c->normal);
    c->normal = NULL;
    if (s == FM_OK)
        s = balance_tree(c, tp, e);
    free(tp->work);
    tp->work = NULL;
    tp->nwork = tp->capwork = 0;
    if (s != FM_OK)
        return s;
    const cell_tree *t = tp;
    int64_t leaves = 0;
    for (int64_t id = 0; id < t->n; id++)
        leaves += t->v[id].child < 0;
    c->leaves = leaves;
    if (c->par->keep_cells) {
        pts->cells = malloc((size_t)(4 * leaves + 1) * sizeof *pts->cells);
        if (!pts->cells)
            return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        int64_t nl = 0;
        for (int64_t id = 0; id < t->n; id++) {
            const cell *cl = &t->v[id];
            if (cl->child >= 0)
                continue;
            double lo[3], hi[3];
            cell_box(c, cl, lo, hi);
            memcpy(pts->cells + 4 * nl, lo, sizeof lo);
            pts->cells[4 * nl++ + 3] = c->unit * (double)cl->size;
        }
        pts->num_cells = nl;
    }
    bbox_index_range(c, 2 * root_half, src->blo, src->bhi);
    memcpy(src->kp.lo, src->blo, sizeof src->blo);
    src->kp.wi = bits_for(((int64_t)src->bhi[0] - src->blo[0]) / 2);
    src->kp.wj = bits_for(((int64_t)src->bhi[1] - src->blo[1]) / 2);
    src->jlo = src->blo[1];
    src->jhi = src->bhi[1];
    const int64_t planes = src->blo[2] <= src->bhi[2] ? (int64_t)src->bhi[2] - src->blo[2] + 1 : 0;
    src->kbegin = src->k = 0;
    src->kend = planes;
    /* per plane: its entries (counted into start[plane + 1]) and its keys */
    src->start = calloc((size_t)planes + 2, sizeof *src->start);
    int64_t *nkeys_of = calloc((size_t)planes + 1, sizeof *nkeys_of);
    if (!src->start || !nkeys_of) {
        free(nkeys_of);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    /* per leaf: its entry_code (0 for the other cells and a block's other leaves) */
    uint8_t *code = malloc((size_t)t->n);
    if (!code) {
        free(nkeys_of);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    int64_t entries = 0;
    for (int64_t id = 0; id < t->n; id++) {
        const cell *cl = &t->v[id];
        code[id] = 0;
        if (cl->child >= 0)
            continue;
        const unsigned cd = entry_code(src, id);
        code[id] = (uint8_t)cd;
        if (cd == ENTRY_BLOCK) {
            const int64_t z = (int64_t)t->v[cl->parent].lo[2] - src->blo[2];
            for (int q = 0; q < 5; q++) {
                src->start[z + q * (cl->size / 2) + 1]++;
                nkeys_of[z + q * (cl->size / 2)] += (q & 1) ? 4 : 9;
            }
            entries += 5;
            for (int k = 1; k < 8; k++)
                code[++id] = 0; /* the block's siblings come with it */
            continue;
        }
        const int64_t z[3] = {(int64_t)cl->lo[2] - src->blo[2],
                              (int64_t)cl->lo[2] + cl->size - src->blo[2],
                              (int64_t)cl->lo[2] + cl->size / 2 - src->blo[2]};
        for (int q = 0; q < 3; q++)
            if ((cd >> q) & 1u) {
                src->start[z[q] + 1]++;
                nkeys_of[z[q]] += q == 2 ? 1 : 4; /* at most */
                entries++;
            }
    }
    int64_t most = 0;
    src->bound = 0;
    for (int64_t k = 0; k < planes; k++) {
        most = nkeys_of[k] > most ? nkeys_of[k] : most;
        src->bound += nkeys_of[k];
        src->start[k + 1] += src->start[k];
    }
    free(nkeys_of);
    src->entry = malloc((size_t)(entries + 1) * sizeof *src->entry);
    src->keys = malloc((size_t)(2 * most + 1) * sizeof *src->keys);
    src->levels = malloc((size_t)(2 * most + 1));
    src->capkeys = most;
    int bits = src->kp.wi + src->kp.wj, digit = bits < RADIX_MAX_DIGIT ? bits : RADIX_MAX_DIGIT;
    src->count = malloc(((size_t)1 << digit) * sizeof *src->count);
    if (!src->entry || !src->keys || !src->levels || !src->count) {
        free(code);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    /* fill: start[plane] moves to the end of the plane's entries, then back */
    for (int64_t id = 0; id < t->n; id++) {
        const unsigned cd = code[id];
        if (cd == 0)
            continue;
        const cell *cl = &t->v[id];
        if (cd == ENTRY_BLOCK) {
            const int64_t z = (int64_t)t->v[cl->parent].lo[2] - src->blo[2];
            for (int q = 0; q < 5; q++)
                src->entry[src->start[z + q * (cl->size / 2)]++] = -1 - (int32_t)id;
            continue;
        }
        const int64_t z[3] = {(int64_t)cl->lo[2] - src->blo[2],
                              (int64_t)cl->lo[2] + cl->size - src->blo[2],
                              (int64_t)cl->lo[2] + cl->size / 2 - src->blo[2]};
        for (int q = 0; q < 3; q++)
            if ((cd >> q) & 1u)
                src->entry[src->start[z[q]]++] = (int32_t)id;
    }
    free(code);
    for (int64_t k = planes; k > 0; k--)
        src->start[k] = src->start[k - 1];
    src->start[0] = 0;
    return FM_OK;
}

static uint64_t pack_ji(const key_packing *kp, int32_t i, int32_t j)
{
    return ((uint64_t)(j - kp->lo[1]) >> 1 << kp->wi) | ((uint64_t)(i - kp->lo[0]) >> 1);
}

/* The candidates of adaptive plane index k (K = blo[2] + k) into out. */
static void adaptive_plane(const lattice_ctx *c, cand_source *src, int64_t k, cand_buf *out)
{
    const cell *v = src->t.v;
    const key_packing *kp = &src->kp;
    const int32_t K = src->blo[2] + (int32_t)k;
    uint64_t *keys = src->keys;
    uint8_t *levels = src->levels;
    int64_t nk = 0;
    for (int64_t at = src->start[k]; at < src->start[k + 1]; at++) {
        const int32_t ent = src->entry[at];
        if (ent < 0) {
            /* a block of 8 sibling leaves of size s: 9 corners on the planes P.lo + {0, s,
             * 2s}, 4 centres on P.lo + {s/2, 3s/2}; the size is even, so the halved fields
             * move by half of it */
            const cell *cl = &v[-1 - (int64_t)ent];
            const cell *P = &v[cl->parent];
            const int32_t sz = cl->size;
            const uint64_t di = (uint64_t)(sz / 2), dj = di << kp->wi;
            const uint8_t level = (uint8_t)log2_size(sz);
            if ((K - P->lo[2]) % sz == 0) {
                const uint64_t base = pack_ji(kp, P->lo[0], P->lo[1]);
                for (uint64_t y = 0; y < 3; y++)
                    for (uint64_t x = 0; x < 3; x++) {
                        levels[nk] = level;
                        keys[nk++] = base + y * dj + x * di;
                    }
            } else {
                const uint64_t base = pack_ji(kp, cl->lo[0] + sz / 2, cl->lo[1] + sz / 2);
                for (uint64_t y = 0; y < 2; y++)
                    for (uint64_t x = 0; x < 2; x++) {
                        levels[nk] = level;
                        keys[nk++] = base + y * dj + x * di;
                    }
            }
            continue;
        }
        const cell *cl = &v[ent];
        const uint8_t level = (uint8_t)log2_size(cl->size);
        unsigned ok[3];
        leaf_ok(src, cl, ok);
        if (K == cl->lo[2] + cl->size / 2) {
            levels[nk] = level;
            keys[nk++] = pack_ji(kp, cl->lo[0] + cl->size / 2, cl->lo[1] + cl->size / 2);
            continue;
        }
        for (int q = 0; q < 4; q++) {
            const int qx = q & 1, qy = q >> 1;
            if (!((ok[0] >> qx) & (ok[1] >> qy) & 1u))
                continue;
            levels[nk] = level;
            keys[nk++] = pack_ji(kp, cl->lo[0] + qx * cl->size, cl->lo[1] + qy * cl->size);
        }
    }
    uint8_t *lv_sorted = levels;
    const uint64_t *sorted = radix_sort_keys(keys, keys + src->capkeys, &lv_sorted,
                                             levels + src->capkeys, nk, kp->wi + kp->wj,
                                             src->count);
    out->n = 0; /* its capacity is at least the bound of one plane (source_plane) */
    const uint32_t parity = (uint32_t)K & 1u; /* that of all three coordinates */
    const int32_t pj = (int32_t)((parity ^ (uint32_t)kp->lo[1]) & 1u);
    const int32_t pi = (int32_t)((parity ^ (uint32_t)kp->lo[0]) & 1u);
    const uint64_t imask = ((uint64_t)1 << kp->wi) - 1;
    for (int64_t i = 0; i < nk;) {
        /* a point shared by several leaves takes the smallest one's spacing */
        uint8_t lv = lv_sorted[i];
        int64_t j = i + 1;
        for (; j < nk && sorted[j] == sorted[i]; j++)
            lv = lv_sorted[j] < lv ? lv_sorted[j] : lv;
        candidate *cd = &out->v[out->n++];
        cd->ijk[0] = kp->lo[0] + (int32_t)(2 * (sorted[i] & imask)) + pi;
        cd->ijk[1] = kp->lo[1] + (int32_t)(2 * (sorted[i] >> kp->wi)) + pj;
        cd->ijk[2] = K;
        cd->s = c->unit * (double)((int32_t)1 << lv) / c->cell_scale;
        i = j;
    }
}

/* The uniform source: every plane of [-n[2], n[2]]. */
static fm_status uniform_source(lattice_ctx *c, int bcc, cand_source *src, fm_error *e)
{
    fm_status s = uniform_range(c, bcc, src->n, e);
    if (s != FM_OK)
        return s;
    src->bcc = bcc;
    src->kbegin = src->k = -src->n[2];
    src->kend = src->n[2] + 1;
    bbox_index_range(c, LATTICE_COORD_LIMIT, src->blo, src->bhi);
    for (int a = 0; a < 3; a++) {
        src->blo[a] = src->blo[a] > -src->n[a] ? src->blo[a] : (int32_t)-src->n[a];
        src->bhi[a] = src->bhi[a] < src->n[a] ? src->bhi[a] : (int32_t)src->n[a];
    }
    src->jlo = (int32_t)-src->n[1];
    src->jhi = (int32_t)src->n[1];
    /* the points of the grid, of one parity on all axes for bcc */
    double total = 0;
    for (int par = 0; par < 2; par++) {
        double prod = 1;
        for (int a = 0; a < 3; a++) {
            const double all = (double)(2 * src->n[a] + 1);
            /* [-n, n] holds n + 1 numbers of n's parity and n of the other */
            prod *= !bcc ? all : (double)(src->n[a] + ((src->n[a] & 1) == par ? 1 : 0));
        }
        total += prod;
        if (!bcc)
            break;
    }
    src->bound = (int64_t)total;
    return FM_OK;
}

/* The candidates of uniform plane K into out: the grid points of [-n, n] (one parity on
 * all axes for bcc) within the box's index range, i.e. exactly those whose world point
 * is inside the bounding box (bbox_index_range). */
static int uniform_plane(const lattice_ctx *c, const cand_source *src, int64_t k, cand_buf *out)
{
    out->n = 0;
    if (k < src->blo[2] || k > src->bhi[2])
        return 0;
    const int64_t step = src->bcc ? 2 : 1;
    int64_t j0 = src->blo[1], i0 = src->blo[0];
    if (src->bcc) { /* J and I of K's parity */
        j0 += (j0 ^ k) & 1;
        i0 += (i0 ^ k) & 1;
    }
    for (int64_t j = j0; j <= src->bhi[1]; j += step)
        for (int64_t i = i0; i <= src->bhi[0]; i += step) {
            const int32_t ijk[3] = {(int32_t)i, (int32_t)j, (int32_t)k};
            if (push_candidate(out, ijk, c->h) < 0)
                return -1;
        }
    return 0;
}

/* The next non-empty plane into out (its previous content dropped): 1, 0 when there is
 * none, -1 when out of memory. */
static int source_plane(const lattice_ctx *c, cand_source *src, cand_buf *out)
{
    while (src->k < src->kend) {
        const int64_t k = src->k++;
        if (src->adaptive) {
            const int64_t most = src->capkeys;
            if (out->cap < most) {
                candidate *v = realloc(out->v, (size_t)most * sizeof *v);
                if (!v)
                    return -1;
                out->v = v;
                out->cap = most;
            }
            adaptive_plane(c, src, k, out);
        } else if (uniform_plane(c, src, k, out) < 0)
            return -1;
        if (out->n > 0)
            return 1;
    }
    return 0;
}

/* ------------------------------------------------------------------------------------
 * The guard
 * ---------------------------------------------------------------------------------- */
/* ------------------------------------------------------------------------------------
 * The exterior test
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

static int push_event(ray_event **v, int64_t *n, int64_t *cap, ray_event ev)
{
    if (*n == *cap) {
        int64_t nc = *cap ? 2 * *cap : 64;
        ray_event *w = realloc(*v, (size_t)nc * sizeof *w);
        if (!w)
            return -1;
        *v = w;
        *cap = nc;
    }
    (*v)[(*n)++] = ev;
    return 0;
}

/* The sign of orient2d_axis(u, v, p, 0) (the yz plane) when the double filter of
 * predicates.h certifies it, else 0. */
static int yz_sign(const double *u, const double *v, const double *p)
{
    const double l = (u[1] - p[1]) * (v[2] - p[2]);
    const double r = (u[2] - p[2]) * (v[1] - p[1]);
    const double det = l - r;
    const double bound = FM_O2D_BOUND * (fabs(l) + fabs(r));
    return det > bound ? 1 : (-det > bound ? -1 : 0);
}

/* fm_segment_triangle for an axial ray, where most answers follow from the yz plane:
 * with q - p0 = (dx, 0, 0), dx > 0, the edge tets of the exact test are
 * orient3d(p0, q, u, v) = dx * orient2d_axis(u, v, p0, 0), so their signs are those of
 * the triangle's edges seen from the line in yz. Mixed non-zero signs: the line misses
 * the triangle, which fm_segment_triangle reports as DISJOINT whatever the end tests
 * (both ends on the plane would make all three zero). One non-zero sign: the line meets
 * the triangle's plane inside the triangle, at an x within the triangle's range, hence
 * strictly between p0 and q: CROSS. Any sign the filter cannot certify goes to the exact
 * test, so the answer is always fm_segment_triangle's. */
static fm_seg_tri axial_segment_triangle(fm_predicates *pred, const double *p0, const double *q,
                                         const double *a, const double *b, const double *d)
{
    const int s0 = yz_sign(a, b, p0), s1 = yz_sign(b, d, p0), s2 = yz_sign(d, a, p0);
    if (s0 && s1 && s2)
        return s0 == s1 && s1 == s2 ? FM_ST_CROSS : FM_ST_DISJOINT;
    if ((s0 > 0 || s1 > 0 || s2 > 0) && (s0 < 0 || s1 < 0 || s2 < 0))
        return FM_ST_DISJOINT;
    return fm_segment_triangle(pred, p0, q, a, b, d);
}

static int ray_visit(void *user, int64_t t)
{
    ray *r = user;
    const lattice_ctx *c = r->c;
    const double *a = tri_vertex(c, t, 0), *b = tri_vertex(c, t, 1), *d = tri_vertex(c, t, 2);
    const fm_seg_tri hit = r->axial ? axial_segment_triangle(c->pred, r->p0, r->q, a, b, d)
                                    : fm_segment_triangle(c->pred, r->p0, r->q, a, b, d);
    if (hit == FM_ST_DISJOINT)
        return 0;
    ray_event ev;
    ev.tri = t;
    ev.xlo = min_d(a[0], min_d(b[0], d[0]));
    ev.xhi = max_d(a[0], max_d(b[0], d[0]));
    ev.x = ev.xlo;
    int sharp = 0;
    if (hit == FM_ST_CROSS) {
        double u[3], v[3], n[3], dir[3], ap[3];
        for (int k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            v[k] = d[k] - a[k];
            dir[k] = r->q[k] - r->p0[k];
            ap[k] = a[k] - r->p0[k];
        }
        n[0] = u[1] * v[2] - u[2] * v[1];
        n[1] = u[2] * v[0] - u[0] * v[2];
        n[2] = u[0] * v[1] - u[1] * v[0];
        const double nd = dot3(n, dir);
        if (fabs(nd) >= LATTICE_GRAZING * sqrt(dot3(n, n) * dot3(dir, dir))) {
            double tt = dot3(n, ap) / nd;
            tt = min_d(max_d(tt, 0.0), 1.0);
            ev.x = r->p0[0] + tt * dir[0];
            sharp = 1;
        }
    }
    int bad = sharp ? push_event(&r->sharp, &r->nsharp, &r->capsharp, ev)
                    : push_event(&r->fuzzy, &r->nfuzzy, &r->capfuzzy, ev);
    if (bad) {
        r->oom = 1;
        return 1;
    }
    return 0;
}

static int cmp_event(const void *x, const void *y)
{
    const ray_event *a = x, *b = y;
    if (a->x != b->x)
        return a->x < b->x ? -1 : 1;
    return (a->tri > b->tri) - (a->tri < b->tri);
}

/* Collects the triangles the segment p0 q meets, sharp crossings sorted along x. */
static int cast(ray *r)
{
    r->nsharp = r->nfuzzy = 0;
    r->oom = 0;
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = min_d(r->p0[a], r->q[a]);
        hi[a] = max_d(r->p0[a], r->q[a]);
    }
    fm_octree_query(r->c->tree, lo, hi, ray_visit, r);
    if (r->oom)
        return -1;
    if (r->nsharp > 1)
        qsort(r->sharp, (size_t)r->nsharp, sizeof *r->sharp, cmp_event);
    return 0;
}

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

static void cursor_reset(ray_cursor *cur)
{
    cur->first = 0;
    cur->side_first = -1;
    cur->side = 0;
}

/* The region of point p (abscissa p[0]) on the ray r, which runs along +x through p:
 * a region id, FM_EXTERIOR, or REGION_AMBIGUOUS when the doubles cannot tell. cur: NULL,
 * or the cursor of r's points so far (in increasing x). */
static int32_t region_on_ray(const ray *r, const double *p, ray_cursor *cur)
{
    const lattice_ctx *c = r->c;
    const double px = p[0], slack = c->slack;
    /* the first sharp crossing beyond px - slack */
    int64_t lo = 0, hi = r->nsharp;
    if (cur) {
        lo = cur->first;
        while (lo < hi && !(r->sharp[lo].x > px - slack))
            lo++;
        cur->first = lo;
    } else
        while (lo < hi) {
            const int64_t mid = lo + (hi - lo) / 2;
            if (r->sharp[mid].x > px - slack)
                hi = mid;
            else
                lo = mid + 1;
        }
    const int64_t first = lo;
    if (first < r->nsharp && r->sharp[first].x <= px + slack)
        return REGION_AMBIGUOUS;
    if (!c->labelled) {
        for (int64_t i = 0; i < r->nfuzzy; i++)
            if (r->fuzzy[i].xhi + slack >= px)
                return REGION_AMBIGUOUS;
        return ((r->nsharp - first) & 1) ? 0 : FM_EXTERIOR;
    }
    double xend = INFINITY;
    if (first < r->nsharp) {
        xend = r->sharp[first].x + slack;
        if (first + 1 < r->nsharp && r->sharp[first + 1].x < xend)
            return REGION_AMBIGUOUS;
    }
    for (int64_t i = 0; i < r->nfuzzy; i++)
        if (r->fuzzy[i].xhi + slack >= px && r->fuzzy[i].xlo - slack <= xend)
            return REGION_AMBIGUOUS;
    if (first == r->nsharp)
        return FM_EXTERIOR;
    const int64_t t = r->sharp[first].tri;
    int o;
    if (cur && cur->side_first == first)
        o = cur->side;
    else {
        o = fm_orient3d(c->pred, tri_vertex(c, t, 0), tri_vertex(c, t, 1), tri_vertex(c, t, 2),
                        p);
        if (cur && o != 0) {
            cur->side_first = first;
            cur->side = o;
        }
    }
    if (o == 0)
        return REGION_AMBIGUOUS;
    const int64_t f = c->tris->face[t];
    return o > 0 ? c->m->region_positive[f] : c->m->region_negative[f];
}

/* Re-casts from p itself in tilted directions until one decides. */
static int32_t region_by_recast(ray *r, const double *p, double s, double xfar)
{
    for (int k = 0; k < LATTICE_RECASTS; k++) {
        memcpy(r->p0, p, sizeof r->p0);
        r->q[0] = xfar;
        r->q[1] = p[1] + recast_offset[k][0] * s;
        r->q[2] = p[2] + recast_offset[k][1] * s;
        if (cast(r) < 0)
            return INT32_MIN;
        const int32_t reg = region_on_ray(r, p, NULL);
        if (reg != REGION_AMBIGUOUS)
            return reg;
    }
    return REGION_AMBIGUOUS;
}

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

/* Appends t to a growing index array; 0 when out of memory (the array is kept). */
static int push_index(int64_t **v, int64_t *n, int64_t *cap, int64_t t)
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

static int slab_visit(void *user, int64_t t)
{
    slab *sl = user;
    if (!push_index(&sl->v, &sl->n, &sl->cap, t)) {
        sl->oom = 1;
        return 1;
    }
    return 0;
}

/* The first J in [jmin, jmax] with world y >= y, or jmax + 1. */
static int64_t entry_line(const lattice_ctx *c, const slab *sl, double y)
{
    const double f = ceil((y - c->origin[1]) / c->unit);
    int64_t j = f < (double)sl->jmin ? sl->jmin : (f > (double)sl->jmax + 1 ? sl->jmax + 1 : (int64_t)f);
    while (j > sl->jmin && c->origin[1] + c->unit * (double)(j - 1) >= y)
        j--;
    while (j <= sl->jmax && c->origin[1] + c->unit * (double)j < y)
        j++;
    return j;
}

/* Gathers the triangles for the lines at height z whose rays run over [x0, x1]. */
static int slab_gather(const lattice_ctx *c, slab *sl, double x0, double x1, double z)
{
    sl->n = sl->next = sl->nactive = 0;
    sl->oom = 0;
    const double lo[3] = {x0, c->lo[1], z}, hi[3] = {x1, c->hi[1], z};
    fm_octree_query(c->tree, lo, hi, slab_visit, sl);
    if (sl->oom)
        return -1;
    if (sl->capall < sl->n) {
        const size_t bytes = (size_t)sl->cap * sizeof(int64_t);
        int64_t *a = realloc(sl->active, bytes), *en = a ? realloc(sl->enter, bytes) : NULL;
        if (a)
            sl->active = a;
        if (en)
            sl->enter = en;
        int64_t *tm = en ? realloc(sl->tmp, bytes) : NULL;
        if (!tm)
            return -1;
        sl->tmp = tm;
        sl->capall = sl->cap;
    }
    const int64_t lines = (int64_t)sl->jmax - sl->jmin + 2;
    memset(sl->start, 0, (size_t)(lines + 1) * sizeof *sl->start);
    for (int64_t i = 0; i < sl->n; i++) {
        const int64_t k = entry_line(c, sl, tri_box(c, sl->v[i])[1]) - sl->jmin;
        sl->enter[i] = k;
        sl->start[k + 1]++;
    }
    for (int64_t k = 0; k < lines; k++)
        sl->start[k + 1] += sl->start[k];
    for (int64_t i = 0; i < sl->n; i++)
        sl->tmp[sl->start[sl->enter[i]]++] = sl->v[i];
    /* start[k] is now the end of line k's entries; those of the last (never) are dropped */
    sl->n = lines > 1 ? sl->start[lines - 2] : 0;
    int64_t *w = sl->v;
    sl->v = sl->tmp;
    sl->tmp = w;
    return 0;
}

/* The cast of line r (its p0, q at height y of the slab, line index j; lines come in
 * increasing j): as cast(), from the slab. */
static int cast_line(ray *r, slab *sl, double y, int32_t j)
{
    r->nsharp = r->nfuzzy = 0;
    r->oom = 0;
    /* start[k] ends line k's entries (slab_gather) */
    const int64_t end = sl->start[j - sl->jmin];
    while (sl->next < end)
        sl->active[sl->nactive++] = sl->v[sl->next++];
    int64_t keep = 0;
    for (int64_t i = 0; i < sl->nactive; i++) {
        const int64_t t = sl->active[i];
        if (tri_box(r->c, t)[4] < y)
            continue; /* passed for good */
        sl->active[keep++] = t;
        if (ray_visit(r, t))
            return -1;
    }
    sl->nactive = keep;
    if (r->nsharp > 1)
        qsort(r->sharp, (size_t)r->nsharp, sizeof *r->sharp, cmp_event);
    return 0;
}

/* ------------------------------------------------------------------------------------
 * Driver
 * ---------------------------------------------------------------------------------- */
void fm_lattice_params_from_options(const fm_options *options, fm_lattice_params *params)
{
    fm_options defaults;
    if (!options) {
        fm_options_default(&defaults);
        options = &defaults;
    }
    memset(params, 0, sizeof *params);
    params->kind = options->lattice;
    params->spacing = options->spacing;
    params->relative_spacing = options->relative_spacing;
    params->coarse = options->lattice_coarse > 0 ? options->lattice_coarse : 0;
    params->guard_factor = options->lattice_guard > 0 ? options->lattice_guard
                                                      : FM_LATTICE_GUARD_FACTOR;
    params->progress = options->progress;
    params->progress_user = options->progress_user;
    params->memory_limit = options->memory_limit;
}

void fm_lattice_points_free(fm_lattice_points *pts)
{
    if (!pts)
        return;
    free(pts->xyz);
    free(pts->spacing);
    free(pts->region);
    free(pts->cells);
    memset(pts, 0, sizeof *pts);
}

static fm_status setup(lattice_ctx *c, fm_error *e)
{
    const fm_model_triangles *tris = c->tris;
    const fm_lattice_params *par = c->par;
    if (tris->count == 0)
        return fm_fail(e, FM_ERR_EMPTY_MODEL, -1, -1, -1, -1, -1,
                       "the model has no triangles to fill with a lattice");
    fm_status sc = scale_corners(c, e);
    if (sc != FM_OK)
        return sc;
    for (int a = 0; a < 3; a++) {
        c->lo[a] = INFINITY;
        c->hi[a] = -INFINITY;
    }
    double *boxes = malloc((size_t)tris->count * 6 * sizeof *boxes);
    if (!boxes)
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t t = 0; t < tris->count; t++)
        for (int a = 0; a < 3; a++) {
            double l = INFINITY, h = -INFINITY;
            for (int k = 0; k < 3; k++) {
                const double x = tri_vertex(c, t, k)[a];
                l = min_d(l, x);
                h = max_d(h, x);
            }
            boxes[6 * t + a] = l;
            boxes[6 * t + 3 + a] = h;
            c->lo[a] = min_d(c->lo[a], l);
            c->hi[a] = max_d(c->hi[a], h);
        }
    fm_status s = fm_octree_build(boxes, tris->count, LATTICE_OCTREE_LEAF, FM_OCTREE_MAX_DEPTH,
                                  &c->tree);
    free(boxes);
    if (s != FM_OK)
        return fm_fail(e, s, -1, -1, -1, -1, -1, "could not build the triangle octree");
    fm_octree_item_boxes(c->tree, &c->tbox, &c->tpos);
    double d2 = 0;
    for (int a = 0; a < 3; a++) {
        d2 += (c->hi[a] - c->lo[a]) * (c->hi[a] - c->lo[a]);
        c->origin[a] = 0.5 * (c->lo[a] + c->hi[a]);
    }
    c->diag = sqrt(d2);
    if (!isfinite(c->diag) || !(c->diag > 0))
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "the model's bounding-box diagonal %g is unusable for a lattice",
                       c->diag / c->scale);
    /* The local input edge length: per triangle, the mean of its three edges. */
    c->target = malloc((size_t)tris->count * sizeof *c->target);
    double *sorted = malloc((size_t)tris->count * sizeof *sorted);
    if (!c->target || !sorted) {
        free(sorted);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    for (int64_t t = 0; t < tris->count; t++) {
        double len = 0;
        for (int k = 0; k < 3; k++) {
            const double *a = tri_vertex(c, t, k), *b = tri_vertex(c, t, (k + 1) % 3);
            len += sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                        (b[2] - a[2]) * (b[2] - a[2]));
        }
        c->target[t] = sorted[t] = len / 3;
    }
    c->median_edge = select_kth(sorted, tris->count, tris->count / 2);
    free(sorted);
    const double floor_auto = FM_LATTICE_FLOOR_RELATIVE * c->diag;
    if (par->spacing > 0)
        c->h = par->spacing * c->scale;
    else if (par->relative_spacing > 0)
        c->h = par->relative_spacing * c->diag;
    else /* automatic: the floor (adaptive) or the median input edge length */
        c->h = par->kind == FM_LATTICE_ADAPTIVE ? floor_auto : fmax(floor_auto, c->median_edge);
    if (!isfinite(c->h) || c->h < LATTICE_MIN_RELATIVE * c->diag)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "lattice spacing %g is unusable for a model of bounding-box diagonal %g "
                       "(it must be finite and at least %g of the diagonal)",
                       c->h / c->scale, c->diag / c->scale, LATTICE_MIN_RELATIVE);
    c->factor = par->guard_factor > 0 ? par->guard_factor : FM_LATTICE_GUARD_FACTOR;
    c->coarse = fmax(par->coarse > 0 ? par->coarse * c->scale : FM_LATTICE_COARSE_RELATIVE * c->diag,
                     c->h);
    c->cell_scale = par->kind == FM_LATTICE_CUBIC ? 1.0 : LATTICE_CBRT2;
    c->unit = par->kind == FM_LATTICE_CUBIC ? c->h : 0.5 * LATTICE_CBRT2 * c->h;
    c->slack = LATTICE_RAY_SLACK * c->diag;
    c->labelled = c->m->num_faces > 0 && c->m->region_positive[0] != FM_UNLABELLED;
    return FM_OK;
}

/* ------------------------------------------------------------------------------------
 * The guard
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

/* Candidates per run, and the run's length along x in thresholds: beyond that the
 * gathered triangles would mostly be far from each candidate. (Measured, adaptive:
 * 16 and 4 cost 1.7 % more lattice instructions on elephant than these, 32 and 16 no
 * fewer.) */
#define GUARD_RUN_POINTS 32
#define GUARD_RUN_LENGTH 12.0

static int guard_gather(void *user, int64_t t)
{
    guard_lines *g = user;
    if (!push_index(&g->tri, &g->ntri, &g->captri, t)) {
        g->oom = 1;
        return 1;
    }
    return 0;
}

/* The end of the run of idx that starts at j0. */
static int64_t guard_run_end(const lattice_ctx *c, const cand_buf *b, const int64_t *idx,
                             int64_t j0, int64_t n)
{
    const int32_t i0 = b->v[idx[j0]].ijk[0];
    double reach = b->v[idx[j0]].s;
    int64_t j = j0 + 1;
    for (; j < n && j - j0 < GUARD_RUN_POINTS; j++) {
        const candidate *v = &b->v[idx[j]];
        reach = max_d(reach, v->s);
        if (c->unit * (double)(v->ijk[0] - i0) > GUARD_RUN_LENGTH * c->factor * reach)
            break;
    }
    return j;
}

static void guard_box(const lattice_ctx *c, const candidate *v, double p[3], double lo[3],
                      double hi[3], double *r2)
{
    world(c, v->ijk, p);
    const double r = c->factor * v->s;
    for (int a = 0; a < 3; a++) {
        lo[a] = p[a] - r;
        hi[a] = p[a] + r;
    }
    *r2 = r * r;
}

/* Fills g->guarded[j0 .. j1) for the candidates idx[j0 .. j1). */
static int guard_run(const lattice_ctx *c, const cand_buf *b, guard_lines *g, int64_t j0,
                     int64_t j1)
{
    double ulo[3], uhi[3], p[3], lo[3], hi[3], r2;
    for (int64_t j = j0; j < j1; j++) {
        guard_box(c, &b->v[g->idx[j]], p, lo, hi, &r2);
        for (int a = 0; a < 3; a++) {
            ulo[a] = j == j0 ? lo[a] : min_d(ulo[a], lo[a]);
            uhi[a] = j == j0 ? hi[a] : max_d(uhi[a], hi[a]);
        }
    }
    g->ntri = 0;
    g->oom = 0;
    fm_octree_query(c->tree, ulo, uhi, guard_gather, g);
    if (g->oom)
        return -1;
    for (int64_t j = j0; j < j1; j++) {
        guard_box(c, &b->v[g->idx[j]], p, lo, hi, &r2);
        uint8_t close = 0;
        for (int64_t k = 0; k < g->ntri && !close; k++) {
            const int64_t t = g->tri[k];
            close = boxes_touch(tri_box(c, t), lo, hi) &&
                    fm_point_triangle_distance2(p, tri_vertex(c, t, 0), tri_vertex(c, t, 1),
                                                tri_vertex(c, t, 2)) < r2;
        }
        g->guarded[j] = close;
    }
    return 0;
}

/* Doubles the capacity of the outputs (at most to bound). -1 when out of memory (the
 * arrays are kept). */
static int grow_output(fm_lattice_points *out, int64_t *cap, int64_t bound, int extra)
{
    const int64_t c = 2 * *cap < bound ? 2 * *cap : bound;
    double *x = realloc(out->xyz, (size_t)c * 3 * sizeof *x);
    if (!x)
        return -1;
    out->xyz = x;
    if (extra) {
        double *sp = realloc(out->spacing, (size_t)c * sizeof *sp);
        if (!sp)
            return -1;
        out->spacing = sp;
        int32_t *rg = realloc(out->region, (size_t)c * sizeof *rg);
        if (!rg)
            return -1;
        out->region = rg;
    }
    *cap = c;
    return 0;
}

/* The guard and the exterior test, per lattice line: the line's ray first (cheap per
 * point), then the guard only for the points inside a region (most candidates of a
 * thin model are exterior) and for the ambiguous ones before re-casting them (a point
 * on a face is ambiguous for every ray, and the guard always drops it). */
static fm_status run_guard_exterior(lattice_ctx *c, cand_source *src, fm_lattice_points *out,
                                    fm_lattice_stats *st, fm_error *e)
{
    /* the outputs grow with the kept points (a few of the candidates) up to the bound */
    const int64_t bound = src->bound > 0 ? src->bound : 1;
    int64_t capout = bound < 4096 ? bound : 4096;
    const int extra = !c->par->points_only;
    out->xyz = malloc((size_t)capout * 3 * sizeof *out->xyz);
    out->spacing = extra ? malloc((size_t)capout * sizeof *out->spacing) : NULL;
    out->region = extra ? malloc((size_t)capout * sizeof *out->region) : NULL;
    if (!out->xyz || (extra && (!out->spacing || !out->region)))
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    ray r;
    memset(&r, 0, sizeof r);
    r.c = c;
    fm_status s = FM_OK;
    const double margin = 0.125 * c->diag + c->h;
    const double xfar = c->hi[0] + margin;
    int64_t kept = 0, lines = 0;
    ray line; /* the lattice lines' casts; r is for re-casts */
    memset(&line, 0, sizeof line);
    line.c = c;
    line.p0[0] = c->lo[0] - margin;
    line.q[0] = xfar;
    line.axial = 1;
    slab sl;
    memset(&sl, 0, sizeof sl);
    /* any range holding the candidates' J gives the same sweep (see slab_gather) */
    sl.jmin = src->jlo;
    sl.jmax = src->jhi >= src->jlo ? src->jhi : src->jlo;
    sl.start = malloc((size_t)((int64_t)sl.jmax - sl.jmin + 3) * sizeof *sl.start);
    guard_lines g;
    memset(&g, 0, sizeof g);
    cand_buf plane = {0};
    const cand_buf *b = &plane;
    int64_t capline = 0;
    if (!sl.start) {
        s = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        goto done;
    }
    for (;;) {
        const int got = source_plane(c, src, &plane);
        if (got < 0) {
            s = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                        "out of memory for the lattice candidates");
            goto done;
        }
        if (got == 0)
            break;
        const int64_t n = plane.n;
        st->proposed += n;
        if (n > capline) {
            int32_t *rg = realloc(g.reg, (size_t)n * sizeof *rg);
            if (rg)
                g.reg = rg;
            int64_t *ix = rg ? realloc(g.idx, (size_t)n * sizeof *ix) : NULL;
            if (ix)
                g.idx = ix;
            uint8_t *gd = ix ? realloc(g.guarded, (size_t)n) : NULL;
            if (!gd) {
                s = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
                goto done;
            }
            g.guarded = gd;
            capline = n;
        }
        const double fraction = (double)(src->k - src->kbegin) /
                                (double)(src->kend > src->kbegin ? src->kend - src->kbegin : 1);
        for (int64_t i0 = 0; i0 < n;) {
            int64_t i1 = i0 + 1;
            while (i1 < n && b->v[i1].ijk[1] == b->v[i0].ijk[1]) /* one plane: same K */
                i1++;
            if ((++lines & 255) == 0 && progress(c, 0.2 + 0.8 * fraction)) {
                s = aborted(e);
                goto done;
            }
            double p[3];
            world(c, b->v[i0].ijk, p);
            int oom = 0;
            if (i0 == 0) /* a new plane */
                oom = slab_gather(c, &sl, line.p0[0], xfar, p[2]) < 0;
            line.p0[1] = line.q[1] = p[1];
            line.p0[2] = line.q[2] = p[2];
            oom = oom || cast_line(&line, &sl, p[1], b->v[i0].ijk[1]) < 0;
            /* the rays first, then the guard of the points they leave, by runs */
            int64_t nguard = 0;
            ray_cursor cur;
            cursor_reset(&cur);
            for (int64_t i = i0; i < i1 && !oom; i++) {
                world(c, b->v[i].ijk, p);
                const int32_t reg = region_on_ray(&line, p, &cur);
                g.reg[i - i0] = reg;
                if (reg == REGION_AMBIGUOUS || reg >= 0)
                    g.idx[nguard++] = i;
            }
            for (int64_t j0 = 0; j0 < nguard && !oom;) {
                int64_t j1 = guard_run_end(c, b, g.idx, j0, nguard);
                oom = guard_run(c, b, &g, j0, j1) < 0;
                j0 = j1;
            }
            for (int64_t i = i0, j = 0; i < i1 && !oom; i++) {
                int32_t reg = g.reg[i - i0];
                if (reg != REGION_AMBIGUOUS && reg < 0) {
                    st->rejected_exterior++;
                    continue;
                }
                world(c, b->v[i].ijk, p);
                if (g.guarded[j++]) {
                    st->rejected_guard++;
                    continue;
                }
                if (reg == REGION_AMBIGUOUS) {
                    st->recast++;
                    reg = region_by_recast(&r, p, b->v[i].s, xfar);
                }
                if (reg == INT32_MIN) {
                    oom = 1;
                    break;
                }
                if (reg == REGION_AMBIGUOUS) {
                    st->rejected_unresolved++;
                    continue;
                }
                if (reg < 0) {
                    st->rejected_exterior++;
                    continue;
                }
                if (kept == capout && grow_output(out, &capout, bound, extra) < 0) {
                    oom = 1;
                    break;
                }
                memcpy(out->xyz + 3 * kept, p, sizeof p);
                if (extra) {
                    out->spacing[kept] = b->v[i].s;
                    out->region[kept] = reg;
                }
                kept++;
            }
            if (oom) {
                s = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory casting rays");
                goto done;
            }
            i0 = i1;
        }
    }
done:
    free(plane.v);
    free(r.sharp);
    free(r.fuzzy);
    free(line.sharp);
    free(line.fuzzy);
    free(sl.v);
    free(sl.active);
    free(sl.enter);
    free(sl.start);
    free(sl.tmp);
    free(g.reg);
    free(g.idx);
    free(g.guarded);
    free(g.tri);
    out->count = kept;
    return s;
}

fm_status fm_lattice_build(const fm_model *m, const fm_model_triangles *tris,
                           const fm_lattice_params *params, fm_predicates *pred,
                           fm_lattice_points *out, fm_lattice_stats *stats, fm_error *e)
{
    const double t0 = fm_seconds();
    fm_lattice_stats st;
    memset(&st, 0, sizeof st);
    if (stats)
        *stats = st;
    if (!out)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no lattice output given");
    memset(out, 0, sizeof *out);
    if (!m || !tris || !params || !pred)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "fm_lattice_build needs a model, its triangles, parameters and predicates");
    if (params->kind == FM_LATTICE_NONE)
        return FM_OK;
    if (params->kind != FM_LATTICE_CUBIC && params->kind != FM_LATTICE_HEXAGONAL &&
        params->kind != FM_LATTICE_ADAPTIVE)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "unknown lattice kind %d",
                       (int)params->kind);
    lattice_ctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.tris = tris;
    c.pred = pred;
    c.par = params;
    cand_source src;
    memset(&src, 0, sizeof src);
    fm_status s = setup(&c, e);
    if (s == FM_OK && progress(&c, 0))
        s = aborted(e);
    if (s == FM_OK)
        s = params->kind == FM_LATTICE_ADAPTIVE
                ? adaptive_source(&c, &src, out, e)
                : uniform_source(&c, params->kind == FM_LATTICE_HEXAGONAL, &src, e);
    if (s == FM_OK && progress(&c, 0.2))
        s = aborted(e);
    if (s == FM_OK)
        s = run_guard_exterior(&c, &src, out, &st, e);
    if (s == FM_OK && progress(&c, 1))
        s = aborted(e);
    source_free(&src);
    free(c.target);
    free(c.normal);
    free(c.corner);
    fm_octree_free(c.tree);
    if (s != FM_OK) {
        fm_lattice_points_free(out);
        return s;
    }
    /* back to model units (exact: a power of two) */
    const double inv = 1.0 / c.scale;
    for (int64_t i = 0; i < 3 * out->count; i++)
        out->xyz[i] *= inv;
    for (int64_t i = 0; i < out->count && out->spacing; i++)
        out->spacing[i] *= inv;
    for (int64_t i = 0; i < 4 * out->num_cells && out->cells; i++)
        out->cells[i] *= inv;
    st.inserted = out->count;
    st.spacing = c.h * inv;
    st.median_edge = c.median_edge * inv;
    st.coarse = c.coarse * inv;
    st.threshold = c.factor * c.h * inv;
    for (int a = 0; a < 3; a++)
        st.origin[a] = c.origin[a] * inv;
    st.unit = c.unit * inv;
    st.cells = c.leaves;
    st.seconds = fm_seconds() - t0;
    if (stats)
        *stats = st;
    return FM_OK;
}

fm_status fm_lattice_generate(const fm_model *m, const fm_model_triangles *tris,
                              const fm_options *options, fm_predicates *pred, double **xyz,
                              int64_t *count, fm_lattice_stats *stats, fm_error *e)
{
    if (!xyz || !count)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no lattice output given");
    *xyz = NULL;
    *count = 0;
    fm_lattice_params par;
    fm_lattice_params_from_options(options, &par);
    par.points_only = 1;
    fm_lattice_points pts;
    fm_status s = fm_lattice_build(m, tris, &par, pred, &pts, stats, e);
    if (s != FM_OK)
        return s;
    if (pts.count > 0) {
        *xyz = pts.xyz;
        pts.xyz = NULL;
    }
    *count = pts.count;
    fm_lattice_points_free(&pts);
    return FM_OK;
}
