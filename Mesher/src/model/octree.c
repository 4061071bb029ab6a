/*
 * octree.c -- see octree.h.
 *
 * Items that fit a child cell are assigned by their box centre, so a cell's items all
 * lie within its cube grown by half a cell on every side (the "loose" cell); no item is
 * ever copied. Queries do not use the loose cells but the exact bounds of each subtree.
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "model/octree.h"

/* Only what queries read: a node's cube is passed down while building. */
typedef struct octree_node {
    double blo[3], bhi[3]; /* the bounding box of every item in the subtree */
    int32_t first, count;  /* the node's own items: items[first .. first + count) */
    int32_t child;         /* the first child (children are consecutive, in slot order) */
    int32_t nchild;
} octree_node;

/* Items are int32 (fm_octree_build refuses more), and each box is stored once, in the
 * order of items: on small models the first touch of fresh memory costs as much as the
 * build itself, so the tree keeps no copy it does not need. */
struct fm_octree {
    int64_t num_items;
    double *sorted;   /* the boxes in the order of items, so queries read them in turn */
    int32_t *pos;     /* per item, its position in items (fm_octree_item_box) */
    octree_node *nodes;
    int64_t num_nodes, cap_nodes;
    int32_t *items;   /* a permutation of 0..n-1, grouped by node */
    const double *boxes; /* build only: the caller's boxes */
    int32_t *scratch; /* build only */
    uint8_t *slot;    /* build only: per position in items, the slot it goes to */
    double *centre;   /* build only: per item, its box centre and (4th) its extent, kept in
                       * `sorted` before that is filled (4 of its 6 doubles per item) */
    int leaf_size, max_depth;
};

static int64_t new_node(fm_octree *t)
{
    if (!fm_grow((void **)&t->nodes, &t->cap_nodes, t->num_nodes + 1, sizeof *t->nodes))
        return -1;
    octree_node *nd = &t->nodes[t->num_nodes];
    nd->child = -1;
    nd->nchild = 0;
    nd->first = nd->count = 0;
    return t->num_nodes++;
}

/* Node `at` owns items[first .. first + n); splits it when it holds too many. Its bounds
 * are those of the items it keeps and of its children's bounds (min and max are exact,
 * so that is the box of every item below it). */
static fm_status build_node(fm_octree *t, int64_t at, int64_t first, int64_t n, int depth,
                            const double lo[3], double size)
{
    octree_node *nd = &t->nodes[at];
    nd->first = (int32_t)first;
    nd->count = (int32_t)n;
    const double half = 0.5 * size;
    int64_t count[9] = {0}, start[9];
    /* A cell too small to halve exactly (or empty in size) cannot be split usefully. */
    const int split = !(n <= t->leaf_size || depth >= t->max_depth || !(half > 0) ||
                        lo[0] + half == lo[0]);
    if (split) {
        /* Partition into [stay | child 0 | ... | child 7] through the scratch buffer. */
        /* The child holding an item's centre: bit a set when the centre is in the upper
         * half along axis a; centres on the middle plane go up, which is consistent and
         * all that matters. */
        const double mid[3] = {lo[0] + half, lo[1] + half, lo[2] + half};
        for (int64_t i = first; i < first + n; i++) {
            const double *c = t->centre + 4 * t->items[i];
            const int slot = c[3] <= half ? 1 + ((c[0] >= mid[0]) | ((c[1] >= mid[1]) << 1) |
                                                 ((c[2] >= mid[2]) << 2))
                                          : 0;
            t->slot[i] = (uint8_t)slot;
            count[slot]++;
        }
    }
    if (split && count[0] < n) {
        start[0] = first;
        for (int s = 1; s < 9; s++)
            start[s] = start[s - 1] + count[s - 1];
        int64_t fill[9];
        memcpy(fill, start, sizeof fill);
        for (int64_t i = first; i < first + n; i++)
            t->scratch[fill[t->slot[i]]++] = t->items[i];
        memcpy(t->items + first, t->scratch + first, (size_t)n * sizeof *t->items);
        nd->count = (int32_t)count[0];
        int64_t made = -1;
        int32_t nchild = 0;
        for (int k = 0; k < 8; k++) { /* the children first, so that they are consecutive */
            if (count[k + 1] == 0)
                continue;
            const int64_t c = new_node(t);
            if (c < 0)
                return FM_ERR_MEMORY;
            made = made < 0 ? c : made;
            nchild++;
        }
        t->nodes[at].child = (int32_t)made; /* `nd` may have moved with the realloc */
        t->nodes[at].nchild = nchild;
        int64_t c = made;
        for (int k = 0; k < 8; k++) {
            if (count[k + 1] == 0)
                continue;
            double clo[3]; /* the child's cube: clo + [0, half]^3 */
            for (int a = 0; a < 3; a++)
                clo[a] = lo[a] + (((k >> a) & 1) ? half : 0.0);
            fm_status st = build_node(t, c++, start[k + 1], count[k + 1], depth + 1, clo, half);
            if (st != FM_OK)
                return st;
        }
    }
    nd = &t->nodes[at];
    double blo[3], bhi[3]; /* locals: no aliasing with the boxes */
    int any = 0;
    for (int64_t i = nd->first; i < nd->first + nd->count; i++) {
        const double *box = t->boxes + 6 * t->items[i];
        for (int a = 0; a < 3; a++) {
            blo[a] = any && blo[a] <= box[a] ? blo[a] : box[a];
            bhi[a] = any && bhi[a] >= box[3 + a] ? bhi[a] : box[3 + a];
        }
        any = 1;
    }
    for (int32_t k = 0; k < nd->nchild; k++) {
        const octree_node *ch = &t->nodes[nd->child + k];
        for (int a = 0; a < 3; a++) {
            blo[a] = any && blo[a] <= ch->blo[a] ? blo[a] : ch->blo[a];
            bhi[a] = any && bhi[a] >= ch->bhi[a] ? bhi[a] : ch->bhi[a];
        }
        any = 1;
    }
    for (int a = 0; a < 3; a++) {
        nd->blo[a] = any ? blo[a] : 0.0;
        nd->bhi[a] = any ? bhi[a] : 0.0;
    }
    return FM_OK;
}

fm_status fm_octree_build(const double *boxes, int64_t n, int leaf_size, int max_depth,
                          fm_octree **out)
{
    if (!out)
        return FM_ERR_ARGUMENT;
    *out = NULL;
    if (n < 0 || n > INT32_MAX || (n > 0 && !boxes) || leaf_size < 1 || max_depth < 0 ||
        max_depth > FM_OCTREE_MAX_DEPTH)
        return FM_ERR_ARGUMENT;
    fm_octree *t = calloc(1, sizeof *t);
    if (!t)
        return FM_ERR_MEMORY;
    t->leaf_size = leaf_size;
    t->max_depth = max_depth;
    t->num_items = n;
    t->boxes = boxes;
    t->sorted = malloc((size_t)(6 * n + 1) * sizeof(double));
    t->pos = malloc((size_t)(n + 1) * sizeof *t->pos);
    t->items = malloc((size_t)(n + 1) * sizeof *t->items);
    t->scratch = malloc((size_t)(n + 1) * sizeof *t->scratch);
    t->slot = malloc((size_t)(n + 1));
    t->centre = t->sorted;
    fm_status st = FM_OK;
    if (!t->sorted || !t->pos || !t->items || !t->scratch || !t->slot) {
        st = FM_ERR_MEMORY;
        goto done;
    }
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    if (n > 0) {
        memcpy(lo, boxes, sizeof lo);
        memcpy(hi, boxes + 3, sizeof hi);
    }
    for (int64_t i = 0; i < n; i++) {
        t->items[i] = (int32_t)i;
        const double *box = boxes + 6 * i;
        double e = 0;
        for (int a = 0; a < 3; a++) {
            if (box[a] < lo[a])
                lo[a] = box[a];
            if (box[3 + a] > hi[a])
                hi[a] = box[3 + a];
            t->centre[4 * i + a] = 0.5 * (box[a] + box[3 + a]);
            e = box[3 + a] - box[a] > e ? box[3 + a] - box[a] : e;
        }
        t->centre[4 * i + 3] = e; /* the box's largest extent */
    }
    double size = 0;
    for (int a = 0; a < 3; a++)
        if (hi[a] - lo[a] > size)
            size = hi[a] - lo[a];
    if (new_node(t) < 0) {
        st = FM_ERR_MEMORY;
        goto done;
    }
    st = build_node(t, 0, 0, n, 0, lo, size);
    for (int64_t i = 0; i < n && st == FM_OK; i++) {
        memcpy(t->sorted + 6 * i, boxes + 6 * t->items[i], 6 * sizeof(double));
        t->pos[t->items[i]] = (int32_t)i;
    }
done:
    t->boxes = NULL;
    free(t->scratch);
    t->scratch = NULL;
    free(t->slot);
    t->slot = NULL;
    t->centre = NULL;
    if (st != FM_OK) {
        fm_octree_free(t);
        return st;
    }
    *out = t;
    return FM_OK;
}

void fm_octree_free(fm_octree *t)
{
    if (!t)
        return;
    free(t->sorted);
    free(t->pos);
    free(t->nodes);
    free(t->items);
    free(t->scratch);
    free(t->slot);
    free(t);
}

static int touches(const double *blo, const double *bhi, const double *lo, const double *hi)
{
    return blo[0] <= hi[0] && bhi[0] >= lo[0] && blo[1] <= hi[1] && bhi[1] >= lo[1] &&
           blo[2] <= hi[2] && bhi[2] >= lo[2];
}

int fm_octree_query(const fm_octree *t, const double lo[3], const double hi[3],
                    fm_octree_visit_fn visit, void *user)
{
    if (!t || t->num_items == 0 || !touches(t->nodes[0].blo, t->nodes[0].bhi, lo, hi))
        return 0;
    /* Depth-first, children in order 0..7; a child is tested before it is pushed, so the
     * stack only holds nodes to visit. A node pushes at most 8 children, so 7 per level
     * plus 8 suffices. */
    int64_t stack[8 * (FM_OCTREE_MAX_DEPTH + 1) + 1];
    int top = 0;
    stack[top++] = 0;
    const octree_node *nodes = t->nodes;
    const int32_t *items = t->items;
    const double *sorted = t->sorted;
    while (top > 0) {
        const octree_node *nd = &nodes[stack[--top]];
        const double *box = sorted + 6 * nd->first;
        for (int64_t s = nd->first, end = nd->first + nd->count; s < end; s++, box += 6) {
            if (!touches(box, box + 3, lo, hi))
                continue;
            const int r = visit(user, items[s]);
            if (r)
                return r;
        }
        for (int64_t ch = nd->child + nd->nchild - 1; ch >= nd->child; ch--)
            if (touches(nodes[ch].blo, nodes[ch].bhi, lo, hi))
                stack[top++] = ch;
    }
    return 0;
}

int64_t fm_octree_num_items(const fm_octree *t)
{
    return t ? t->num_items : 0;
}

const double *fm_octree_item_box(const fm_octree *t, int64_t i)
{
    return t->sorted + 6 * (int64_t)t->pos[i];
}

void fm_octree_item_boxes(const fm_octree *t, const double **boxes, const int32_t **pos)
{
    *boxes = t->sorted;
    *pos = t->pos;
}

void fm_octree_bounds(const fm_octree *t, double lo[3], double hi[3])
{
    for (int a = 0; a < 3; a++) {
        lo[a] = t->num_items > 0 ? t->nodes[0].blo[a] : 0.0;
        hi[a] = t->num_items > 0 ? t->nodes[0].bhi[a] : 0.0;
    }
}
