/*
 * api.c -- status and stage names, the default options, error reporting, the growable
 * array and timing.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common.h"

const char *fm_status_name(fm_status status)
{
    static const char *const names[FM_STATUS_COUNT] = {
        [FM_OK] = "ok",
        [FM_ERR_ARGUMENT] = "invalid argument",
        [FM_ERR_MEMORY] = "out of memory",
        [FM_ERR_MEMORY_LIMIT] = "memory limit exceeded",
        [FM_ERR_ABORTED] = "aborted",
        [FM_ERR_NONFINITE] = "non-finite coordinate",
        [FM_ERR_DEGENERATE_INPUT] = "degenerate input",
        [FM_ERR_EMPTY_MODEL] = "empty model",
        [FM_ERR_INDEX_RANGE] = "vertex index out of range",
        [FM_ERR_REPEATED_VERTEX] = "repeated vertex in a face",
        [FM_ERR_ZERO_AREA] = "zero-area face",
        [FM_ERR_NONPLANAR] = "non-planar polygon",
        [FM_ERR_DUPLICATE_FACE] = "duplicate face",
        [FM_ERR_COINCIDENT_VERTICES] = "coincident vertices",
        [FM_ERR_INTERSECTING_FACES] = "intersecting faces",
        [FM_ERR_OPEN_REGION] = "open region boundary",
        [FM_ERR_CONTRADICTING_LABELS] = "contradicting region labels",
        [FM_ERR_REGION_LABEL] = "invalid region label",
        [FM_ERR_RECOVERY_FAILED] = "boundary recovery failed",
        [FM_ERR_NOT_IMPLEMENTED] = "not implemented",
        [FM_ERR_INTERNAL] = "internal error",
    };
    if ((int)status < 0 || status >= FM_STATUS_COUNT || !names[status])
        return "unknown status";
    return names[status];
}

const char *fm_stage_name(fm_stage stage)
{
    static const char *const names[FM_STAGE_COUNT] = {
        [FM_STAGE_VALIDATE] = "Validating",
        [FM_STAGE_LATTICE] = "Lattice",
        [FM_STAGE_DELAUNAY] = "Delaunay",
        [FM_STAGE_EDGES] = "Recovering edges",
        [FM_STAGE_FACES] = "Recovering faces",
        [FM_STAGE_CLASSIFY] = "Classifying regions",
        [FM_STAGE_IMPROVE] = "Improving",
        [FM_STAGE_DONE] = "Done",
    };
    if ((int)stage < 0 || stage >= FM_STAGE_COUNT)
        return "unknown stage";
    return names[stage];
}

void fm_options_default(fm_options *o)
{
    memset(o, 0, sizeof *o);
    /* the body-centred (hexagonal) lattice at the median input edge length: near-regular
     * tets inside, a small share of the meshing time */
    o->lattice = FM_LATTICE_HEXAGONAL;
    o->spacing = 0.0;
    o->relative_spacing = 0.0;
    o->improve = 1;
    o->bad_min_dihedral = 10.0;
    o->bad_max_dihedral = 165.0;
    o->improve_seconds = 0.0;
    o->improve_passes = 20;
    o->memory_limit = 0;
    o->seed = 1;
    o->threads = 0;
}

void fm_error_clear(fm_error *error)
{
    if (!error)
        return;
    error->status = FM_OK;
    error->face = error->other_face = error->vertex = error->fragment = error->region = -1;
    error->message[0] = '\0';
}

fm_status fm_fail(fm_error *error, fm_status status, int64_t face, int64_t other_face,
                  int64_t vertex, int64_t fragment, int64_t region, const char *format, ...)
{
    if (!error)
        return status;
    error->status = status;
    error->face = face;
    error->other_face = other_face;
    error->vertex = vertex;
    error->fragment = fragment;
    error->region = region;
    va_list args;
    va_start(args, format);
    vsnprintf(error->message, sizeof error->message, format, args);
    va_end(args);
    return status;
}

double fm_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double fm_cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int fm_grow(void **array, int64_t *cap, int64_t need, size_t elem)
{
    if (need <= *cap)
        return 1;
    int64_t c = *cap > 16 ? *cap : 16;
    while (c < need) {
        if (c > INT64_MAX / 2)
            return 0;
        c *= 2;
    }
    if ((uint64_t)c > SIZE_MAX / elem)
        return 0;
    void *q = realloc(*array, (size_t)c * elem);
    if (!q)
        return 0;
    *array = q;
    *cap = c;
    return 1;
}
