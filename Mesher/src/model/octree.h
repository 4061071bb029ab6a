/*
 * octree.h -- a spatial index over axis-aligned boxes (private).
 *
 * Items are boxes (typically the bounding boxes of triangles), numbered 0..n-1. The tree
 * is a loose octree of cubic cells over their common bounding box: a cell holding more
 * than leaf_size items (and above max_depth) is split into 8 children, and every item
 * whose size (largest extent) fits a child cell moves to the child that contains its
 * centre; larger items stay. Each item is therefore stored exactly once, memory is
 * O(n) whatever the shapes, and a cell only keeps the items too big for its children.
 * Every node records the bounding box of everything below it, which is what queries
 * prune with.
 *
 * The tree is immutable after fm_octree_build, so any number of threads may query it.
 */
#ifndef FM_OCTREE_H
#define FM_OCTREE_H

#include <stdint.h>

#include "fragmesh.h"

typedef struct fm_octree fm_octree;

/* Called for every item whose box touches the query box. Returning non-zero stops the
 * query, which then returns that value. */
typedef int (*fm_octree_visit_fn)(void *user, int64_t item);

#define FM_OCTREE_LEAF_SIZE 8
#define FM_OCTREE_MAX_DEPTH 20

/* Builds the tree over n boxes: boxes[6i .. 6i+2] the low corner, [6i+3 .. 6i+5] the high
 * corner of item i (low <= high, finite). The boxes are copied. leaf_size >= 1 and
 * 0 <= max_depth <= FM_OCTREE_MAX_DEPTH (the query's stack is sized for it; use the
 * FM_OCTREE_* defaults when unsure). 0 <= n <= INT32_MAX.
 * FM_ERR_ARGUMENT on bad arguments, FM_ERR_MEMORY on allocation failure. */
fm_status fm_octree_build(const double *boxes, int64_t n, int leaf_size, int max_depth,
                          fm_octree **out);
void fm_octree_free(fm_octree *t);

/* Reports each item whose closed box touches the closed box [lo, hi] once, in a
 * deterministic order. Returns 0, or the first non-zero value visit returned. */
int fm_octree_query(const fm_octree *t, const double lo[3], const double hi[3],
                    fm_octree_visit_fn visit, void *user);

/* The number of items, the box of item i (6 doubles as given to build), and the bounds
 * of the whole tree (lo, hi; zeros when n == 0). */
int64_t fm_octree_num_items(const fm_octree *t);
const double *fm_octree_item_box(const fm_octree *t, int64_t i);
void fm_octree_bounds(const fm_octree *t, double lo[3], double hi[3]);

/* For callers reading many item boxes in a loop: the boxes as stored (6 doubles each, in
 * the tree's order) and per item its position there, so that item i's box is
 * boxes + 6 * pos[i], the pointer fm_octree_item_box returns. Valid until the tree is
 * freed. */
void fm_octree_item_boxes(const fm_octree *t, const double **boxes, const int32_t **pos);

#endif
