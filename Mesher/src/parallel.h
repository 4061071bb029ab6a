/*
 * parallel.h -- the core's workers: a range of independent items shared out among threads.
 *
 * The items are cut into chunks whose size the caller chooses and that do not depend on the
 * thread count; each chunk is processed exactly once, by one worker. A function that writes
 * only the outputs of its own items (and per-worker scratch, merged afterwards in worker
 * order or by an order-independent reduction) therefore gives the same result for every
 * thread count, which is the core's contract: the mesh is bit-identical for any
 * fm_options.threads.
 */
#ifndef FM_PARALLEL_H
#define FM_PARALLEL_H

#include <stdint.h>

/* The largest number of workers the core starts. */
#define FM_MAX_THREADS 64

/* The worker count for a request: requested when positive, otherwise the cores present;
 * always in [1, FM_MAX_THREADS]. */
int fm_threads_resolve(int requested);

/* Processes [begin, end) of the items; worker is in [0, workers) and names the scratch the
 * call may use. Called concurrently from different workers on disjoint ranges. */
typedef void (*fm_range_fn)(void *context, int64_t begin, int64_t end, int worker);

/* Calls fn on the chunks [k*chunk, min((k+1)*chunk, count)) of [0, count) with up to
 * workers threads (the calling thread is worker 0) and returns when every chunk is done.
 * workers <= 1, or a single chunk, runs everything on the calling thread; a thread that
 * cannot be started leaves its share to the others. chunk < 1 is taken as 1. */
void fm_parallel_for(int workers, int64_t count, int64_t chunk, fm_range_fn fn, void *context);

#endif
