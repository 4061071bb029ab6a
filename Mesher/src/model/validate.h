/*
 * validate.h -- the model validation with its by-product (private).
 */
#ifndef FM_VALIDATE_H
#define FM_VALIDATE_H

#include "kernel/predicates.h"
#include "model/model.h"

/* fm_model_validate's checks, in its order and with its messages, using the caller's
 * predicates p (the workers' counts are added to it) and up to threads workers (the
 * outcome, error included, is the same for every count). On FM_OK, *out (when out is not NULL) holds the triangulation of m's
 * faces that the checks were made on: exactly what fm_model_triangulate(m, ...) gives,
 * so the caller need not triangulate again; the caller frees it with
 * fm_model_triangles_free. On failure *out is empty. fm_model_validate is this with
 * predicates of its own and out NULL. */
fm_status fm_model_check(const fm_model *m, fm_predicates *p, int threads,
                         fm_model_triangles *out, fm_error *error);

#endif
