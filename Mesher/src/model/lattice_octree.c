/*
 * lattice_octree.c -- the 2:1-graded octree of the adaptive lattice (see lattice.h for its
 * sizing rule).
 *
 * Why not model/octree.c: that is a loose spatial index over boxes (the input
 * triangles), which stores each box once in the cell its centre falls in and answers box
 * queries; this is a space partition of the root cube into aligned cubic cells of integer
 * lattice coordinates (power-of-two sizes), refined by the triangles it meets and then
 * balanced 2:1 over all 26 neighbours, whose leaves are the output. Neither structure's
 * operations (queries over items / splitting, neighbour probes, balance) exist in the
 * other, so they share only the idea of eight children.
 */
#include "model/lattice_internal.h"

/* The root cube spans at most 2^(LATTICE_MAX_DEPTH + 1) units, within LATTICE_COORD_LIMIT. */
#define LATTICE_MAX_DEPTH 19

static int add_cell(cell_tree *t, const int32_t lo[3], int32_t size, int64_t parent)
{
    if (!fm_grow((void **)&t->v, &t->cap, t->n + 1, sizeof *t->v))
        return -1;
    memcpy(t->v[t->n].lo, lo, sizeof t->v[t->n].lo);
    t->v[t->n].size = size;
    t->v[t->n].child = -1;
    t->v[t->n].parent = (int32_t)parent;
    t->n++;
    return 0;
}

static int push_work(cell_tree *t, int64_t id)
{
    if (!fm_grow((void **)&t->work, &t->capwork, t->nwork + 1, sizeof *t->work))
        return -1;
    t->work[t->nwork++] = id;
    return 0;
}

/* Splits leaf id into 8 children (bit 0 of the child index: x, bit 1: y, bit 2: z). */
static int split_cell(cell_tree *t, int64_t id)
{
    if (!fm_grow((void **)&t->v, &t->cap, t->n + 8, sizeof *t->v))
        return -1;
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

fm_status fm_lattice_graded_octree(lattice_ctx *c, cell_tree *tree, int32_t *root_half_out,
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
    cell_tree *tp = tree;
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
    *root_half_out = root_half;
    return s;
}
