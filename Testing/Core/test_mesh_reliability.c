/*
 * test_mesh_reliability.c -- properties of fm_mesh_build that do not depend on geometry:
 *   - determinism: the same model and options give bit-identical results, run after run;
 *   - re-entrancy: two meshes built at once in two threads equal the ones built in turn;
 *   - the memory limit: a limit far below the need is refused with FM_ERR_MEMORY_LIMIT
 *     before the allocation, naming the sizes and the stage (the one the progress was in),
 *     in each stage that allocates by the limit;
 *   - abort: a progress callback that asks to stop gets FM_ERR_ABORTED, no result, and
 *     (under the sanitizers) no leak;
 *   - the caller's model is not modified.
 * Models: Data/layered_fault_box.vtp and Data/nested_spheres.vtp (the project's own).
 */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "reference.h"
#include "support_vtp_reader.h"

#ifndef FRAGMESH_DATA_DIR
#define FRAGMESH_DATA_DIR "Data"
#endif

static int same_result(const fm_mesh *a, const fm_mesh *b)
{
    if (fm_mesh_num_points(a) != fm_mesh_num_points(b) ||
        fm_mesh_num_tets(a) != fm_mesh_num_tets(b) ||
        fm_mesh_num_triangles(a) != fm_mesh_num_triangles(b))
        return 0;
    size_t np = (size_t)fm_mesh_num_points(a), nt = (size_t)fm_mesh_num_tets(a),
           nc = (size_t)fm_mesh_num_triangles(a);
    return !memcmp(fm_mesh_points(a), fm_mesh_points(b), np * 3 * sizeof(double)) &&
           !memcmp(fm_mesh_point_kinds(a), fm_mesh_point_kinds(b), np) &&
           !memcmp(fm_mesh_tets(a), fm_mesh_tets(b), nt * 4 * sizeof(int64_t)) &&
           !memcmp(fm_mesh_tet_regions(a), fm_mesh_tet_regions(b), nt * sizeof(int32_t)) &&
           !memcmp(fm_mesh_triangles(a), fm_mesh_triangles(b), nc * 3 * sizeof(int64_t)) &&
           !memcmp(fm_mesh_triangle_faces(a), fm_mesh_triangle_faces(b), nc * sizeof(int64_t));
}

typedef struct {
    const fm_model *model;
    fm_options options;
    fm_mesh *mesh;
    fm_status status;
} job;

static void *run_job(void *arg)
{
    job *j = arg;
    fm_error e;
    j->status = fm_mesh_build(j->model, &j->options, &j->mesh, &e);
    return NULL;
}

static int stop_at_recovery(void *user, fm_stage stage, double fraction)
{
    (void)fraction;
    int *calls = user;
    (*calls)++;
    return stage == FM_STAGE_EDGES || stage == FM_STAGE_FACES || stage == FM_STAGE_CLASSIFY;
}

static int last_stage(void *user, fm_stage stage, double fraction)
{
    (void)fraction;
    *(fm_stage *)user = stage;
    return 0;
}

/* The stage name a memory-limit message must carry when the last progress report was
 * from stage s (edge and face recovery run as one stage). */
static const char *stage_in_message(fm_stage s)
{
    return s == FM_STAGE_EDGES || s == FM_STAGE_FACES ? "Recovering edges and faces"
                                                      : fm_stage_name(s);
}

static fm_model *load(const char *name)
{
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/%s", FRAGMESH_DATA_DIR, name);
    fm_model *m = NULL;
    if (read_fragment_vtp(path, &m, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return NULL;
    }
    return m;
}

int main(void)
{
    const char *models[2] = {"layered_fault_box.vtp", "nested_spheres.vtp"};
    fm_model *m[2];
    for (int i = 0; i < 2; i++) {
        m[i] = load(models[i]);
        CHECK(m[i] != NULL);
        if (!m[i])
            return ref_report("mesh_reliability");
    }
    for (int lattice = 0; lattice <= 3; lattice += 3) {
        job seq[2], par[2];
        for (int i = 0; i < 2; i++) {
            fm_options o;
            fm_options_default(&o);
            o.lattice = (fm_lattice)lattice;
            seq[i] = (job){m[i], o, NULL, FM_OK};
            par[i] = seq[i];
            run_job(&seq[i]);
            CHECK(seq[i].status == FM_OK);
            /* determinism: once more in turn */
            job again = seq[i];
            again.mesh = NULL;
            run_job(&again);
            CHECK(again.status == FM_OK && seq[i].mesh && again.mesh &&
                  same_result(seq[i].mesh, again.mesh));
            fm_mesh_free(again.mesh);
        }
        /* re-entrancy: both at once */
        pthread_t th[2];
        for (int i = 0; i < 2; i++)
            CHECK(pthread_create(&th[i], NULL, run_job, &par[i]) == 0);
        for (int i = 0; i < 2; i++)
            pthread_join(th[i], NULL);
        for (int i = 0; i < 2; i++) {
            CHECK(par[i].status == FM_OK && par[i].mesh && seq[i].mesh &&
                  same_result(seq[i].mesh, par[i].mesh));
            printf("%s lattice %d: %lld points, %lld tets; sequential, repeated and threaded "
                   "results identical\n",
                   models[i], lattice, (long long)fm_mesh_num_points(seq[i].mesh),
                   (long long)fm_mesh_num_tets(seq[i].mesh));
            fm_mesh_free(seq[i].mesh);
            fm_mesh_free(par[i].mesh);
        }
    }
    /* memory limit: 1 kB cannot hold the lattice; larger limits that this model's build
     * meets later (in the Delaunay step, the recovery, the improvement) stop later stages;
     * each message names the stage the progress reports were in */
    const uint64_t limits[] = {1024, 100000, 300000, 600000};
    for (int k = 0; k < 4; k++) {
        fm_options o;
        fm_options_default(&o);
        o.memory_limit = limits[k];
        fm_stage stage = FM_STAGE_DONE;
        o.progress = last_stage;
        o.progress_user = &stage;
        fm_mesh *r = (fm_mesh *)&o; /* must be reset to NULL */
        fm_error e;
        fm_status s = fm_mesh_build(m[0], &o, &r, &e);
        CHECK(s == FM_ERR_MEMORY_LIMIT);
        CHECK(r == NULL);
        CHECK(strstr(e.message, "memory limit") != NULL);
        char named[96];
        snprintf(named, sizeof named, "(stage: %s)", stage_in_message(stage));
        CHECK(strstr(e.message, named) != NULL);
        printf("memory limit %llu: %s: %s\n", (unsigned long long)o.memory_limit,
               fm_status_name(s), e.message);
    }
    /* abort from the progress callback */
    {
        fm_options o;
        fm_options_default(&o);
        int calls = 0;
        o.progress = stop_at_recovery;
        o.progress_user = &calls;
        fm_mesh *r = NULL;
        fm_error e;
        fm_status s = fm_mesh_build(m[0], &o, &r, &e);
        CHECK(s == FM_ERR_ABORTED);
        CHECK(r == NULL);
        CHECK(calls > 0);
        printf("abort: %s after %d progress calls: %s\n", fm_status_name(s), calls, e.message);
    }
    /* the model is unchanged: meshing it again gives the first result */
    {
        fm_mesh *a = NULL, *b = NULL;
        fm_error e;
        fm_model *fresh = load(models[0]);
        CHECK(fm_mesh_build(m[0], NULL, &a, &e) == FM_OK);
        CHECK(fresh && fm_mesh_build(fresh, NULL, &b, &e) == FM_OK);
        CHECK(a && b && same_result(a, b));
        fm_mesh_free(a);
        fm_mesh_free(b);
        fm_model_free(fresh);
    }
    for (int i = 0; i < 2; i++)
        fm_model_free(m[i]);
    return ref_report("mesh_reliability");
}
