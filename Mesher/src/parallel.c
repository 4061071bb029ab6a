/*
 * parallel.c -- fm_parallel_for on POSIX threads: the workers take chunks in turn from one
 * atomic counter, so the share of each worker varies from run to run but every chunk is
 * processed once, whole, by one worker (parallel.h states why that makes results
 * independent of the thread count).
 */
#include "parallel.h"

#include <pthread.h>
#include <stdatomic.h>
#include <unistd.h>

typedef struct range_job {
    fm_range_fn fn;
    void *context;
    int64_t count, chunk;
    atomic_int_fast64_t next;     /* the first item of the next chunk to hand out */
} range_job;

typedef struct range_worker {
    range_job *job;
    int worker;
} range_worker;

int fm_threads_resolve(int requested)
{
    long n = requested > 0 ? requested : sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1)
        n = 1;
    if (n > FM_MAX_THREADS)
        n = FM_MAX_THREADS;
    return (int)n;
}

static void run_chunks(range_job *job, int worker)
{
    for (;;) {
        int64_t begin = atomic_fetch_add(&job->next, job->chunk);
        if (begin >= job->count)
            return;
        int64_t end = job->count - begin > job->chunk ? begin + job->chunk : job->count;
        job->fn(job->context, begin, end, worker);
    }
}

static void *worker_main(void *arg)
{
    range_worker *w = arg;
    run_chunks(w->job, w->worker);
    return NULL;
}

void fm_parallel_for(int workers, int64_t count, int64_t chunk, fm_range_fn fn, void *context)
{
    if (count <= 0)
        return;
    if (chunk < 1)
        chunk = 1;
    int64_t chunks = (count - 1) / chunk + 1;
    if (workers > FM_MAX_THREADS)
        workers = FM_MAX_THREADS;
    if ((int64_t)workers > chunks)
        workers = (int)chunks;
    range_job job = { fn, context, count, chunk, 0 };
    if (workers <= 1) {
        run_chunks(&job, 0);
        return;
    }
    pthread_t thread[FM_MAX_THREADS];
    range_worker arg[FM_MAX_THREADS];
    int started[FM_MAX_THREADS] = { 0 };
    for (int w = 1; w < workers; w++) {
        arg[w] = (range_worker){ &job, w };
        started[w] = pthread_create(&thread[w], NULL, worker_main, &arg[w]) == 0;
    }
    run_chunks(&job, 0);
    for (int w = 1; w < workers; w++)
        if (started[w])
            pthread_join(thread[w], NULL);
}
