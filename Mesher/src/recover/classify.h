/*
 * classify.h -- the classification stage: constrained faces, carving and regions.
 */
#ifndef FM_CLASSIFY_H
#define FM_CLASSIFY_H

#include "recover/recover.h"

/* The constrained mesh triangles: sorted vertex triples with the input triangle each
 * one tiles. */
typedef struct fm_constrained {
    int64_t count, capacity;
    int64_t *vertices;   /* 3 per triangle, ascending */
    int64_t *triangle;   /* the input triangle (index into the constraint record) */
    /* hash from triple to index */
    int64_t *slots;
    int64_t slot_count;
} fm_constrained;

/* What classification gives the result. */
typedef struct fm_classification {
    fm_constrained triangles;   /* the constrained mesh triangles */
    int32_t *region;            /* per tet slot: its region; FM_EXTERIOR outside, dead, or
                                   infinite */
    int32_t num_regions;
    /* per constrained triangle: the region on each side (the input face's labels, or for
     * an unlabelled model the regions of the two tets that share it) */
    int32_t *side_negative, *side_positive;
} fm_classification;

/* The classification stage, once recovery has finished: collects the constrained mesh
 * triangles (FM_ERR_RECOVERY_FAILED when an input triangle is not covered,
 * FM_ERR_INTERSECTING_FACES when two share one), flood-fills the tets between them and
 * labels each component, from the labels of the model's faces that bound it (checked to
 * agree: FM_ERR_CONTRADICTING_LABELS; a labelled region reaching the outside:
 * FM_ERR_OPEN_REGION) or, for an unlabelled model, by discovery order; the component of
 * the infinite tets is the exterior (carved away). For an unlabelled model each
 * triangle's sides are the regions of the tets beside it (the same region on both sides:
 * a dangling face), and a triangle with the exterior on both sides is refused
 * (FM_ERR_OPEN_REGION, naming its face and a free edge of such a face when there is one).
 * FM_ERR_OPEN_REGION when no region is left. Fills stats->regions (stats may be NULL).
 * On failure *out is empty. */
fm_status fm_classify(fm_recovery *r, const fm_model *model, const fm_options *options,
                      fm_classification *out, fm_statistics *stats, fm_error *error);
void fm_classification_free(fm_classification *c);

#endif
