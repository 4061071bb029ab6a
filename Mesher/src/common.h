/*
 * common.h -- what every module of the core shares: error reporting, the growable
 * array and timing.
 */
#ifndef FM_COMMON_H
#define FM_COMMON_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include "fragmesh.h"

/* Fills *error (when not NULL) with status, the entities (-1 where not applicable) and a
 * printf-style message, and returns status, so that a failure reads
 *     return fm_fail(error, FM_ERR_ZERO_AREA, face, -1, -1, frag, -1, "face %lld ...", ...); */
fm_status fm_fail(fm_error *error, fm_status status, int64_t face, int64_t other_face,
                  int64_t vertex, int64_t fragment, int64_t region, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 8, 9)))
#endif
    ;

/* Resets *error (when not NULL) to FM_OK with no entity. */
void fm_error_clear(fm_error *error);

/* Reports progress of a stage through the options' callback; non-zero when the caller
 * asks to stop. Every stage reports this way. */
static inline int fm_report(const fm_options *options, fm_stage stage, double fraction)
{
    return options && options->progress
               ? options->progress(options->progress_user, stage, fraction)
               : 0;
}

/* Grows *array (of elem-byte items, capacity *cap) so that it holds at least need items,
 * doubling from at least 16 so that appends are amortised O(1); 1 on success, 0 when out
 * of memory or when the size would overflow (the array and *cap are then unchanged). */
int fm_grow(void **array, int64_t *cap, int64_t need, size_t elem);

/* Monotonic wall-clock seconds. */
double fm_seconds(void);
/* CPU seconds of the calling thread. */
double fm_cpu_seconds(void);

#endif
