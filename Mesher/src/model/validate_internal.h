/*
 * validate_internal.h -- what the files of the model validation share (private to
 * model/validate*.c).
 *
 * fm_model_check (validate.c) runs the checks in a fixed order, each assuming that the
 * earlier ones hold (see validate.c); the checks of this header are the later ones, in
 * files of their own: the intersections (validate_intersect.c) and the closure,
 * orientation and volumes of the regions (validate_regions.c). Each returns FM_OK or the
 * first failure, with the entity that caused it in the error.
 */
#ifndef FM_VALIDATE_INTERNAL_H
#define FM_VALIDATE_INTERNAL_H

#include "model/model.h"

typedef struct fm_check_ctx {
    const fm_model *m;
    fm_predicates *p;
    fm_error *error;
    int threads;          /* workers for the checks that use them (parallel.h), >= 1 */
} fm_check_ctx;

static inline const double *X(const fm_check_ctx *c, int64_t v)
{
    return fm_model_vertex(c->m, v);
}

static inline int frag(const fm_check_ctx *c, int64_t f)
{
    return (int)c->m->fragment[f];
}

static inline fm_status no_memory(fm_check_ctx *c, const char *what)
{
    return fm_fail(c->error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                   "out of memory while checking %s", what);
}

/* No two triangles of t (the model's triangulation) meet other than in what their
 * polygons share, and no vertex used by no face lies on a face. Requires the checks up
 * to coincident vertices. */
fm_status fm_check_intersections(fm_check_ctx *c, const fm_model_triangles *t);

/* Labelled models: every region's boundary uses each edge an even number of times.
 * Unlabelled models: the faces enclose some region, i.e. taking away the faces with a
 * free edge (used by no other face left) one after another leaves some face; faces with
 * free edges are dangling, and classification refuses those outside every region. */
fm_status fm_check_closure(fm_check_ctx *c, const fm_model_edges *e, int unlabelled);

/* Labelled models: the faces of one fragment all separate the same pair of regions. */
fm_status fm_check_fragment_pairs(fm_check_ctx *c);

/* Labelled models: the faces of one fragment are consistently oriented along the edges
 * they share. */
fm_status fm_check_fragment_orientation(fm_check_ctx *c, const fm_model_edges *e);

/* Labelled models: each region's boundary, turned to face out of the region, uses each
 * edge as often in both directions. */
fm_status fm_check_region_orientation(fm_check_ctx *c, const fm_model_edges *e);

/* Labelled models: every region is bounded by some face and encloses a positive volume
 * (divergence theorem over t). */
fm_status fm_check_volumes(fm_check_ctx *c, const fm_model_triangles *t);

#endif
