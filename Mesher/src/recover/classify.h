/*
 * classify.h -- constrained faces, carving and region classification.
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

/* Collects the mesh triangles covering every input triangle. FM_ERR_RECOVERY_FAILED
 * when one is not covered (recovery must have finished). */
fm_status fm_collect_constrained(fm_recovery *r, fm_constrained *out, fm_error *error);
void fm_constrained_free(fm_constrained *c);
/* The index of the constrained triangle with these vertices (any order), or -1. */
int64_t fm_constrained_find(const fm_constrained *c, int64_t a, int64_t b, int64_t d);

/* Per input face: its labels (FM_EXTERIOR, region ids, or FM_UNLABELLED). */
typedef struct fm_face_labels {
    const int32_t *region_positive, *region_negative;
    int labelled;            /* 0: regions are the components found by flood fill */
} fm_face_labels;

/* Flood-fills the tets between constrained faces and labels each component: from the
 * labels of the constrained faces that bound it (checked to agree), or, unlabelled,
 * by discovery order. The component of the infinite tets is the exterior.
 * region[t] receives the region of slot t (-1 exterior or dead); *num_regions the count. */
fm_status fm_classify(fm_recovery *r, const fm_constrained *con, const fm_face_labels *labels,
                      int32_t *region, int32_t *num_regions, fm_error *error);

#endif
