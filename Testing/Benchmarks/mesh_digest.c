/*
 * mesh_digest MODEL.vtp LATTICE IMPROVE [THREADS] -- one line that identifies a mesh: the
 * counts and FNV-1a hashes of the result arrays (points, point kinds, tets, regions,
 * triangles and their labels) in order, the same order-independent (per element hashes of
 * coordinates, summed), the Steiner points per kind and the bad/forced counts, and one
 * hash of the remaining arrays (forced flags, kinds and ids, point constraints; printed
 * with THREADS given); a failed
 * build prints its status, entities and message instead. On stderr: the build's seconds,
 * and wall and process CPU seconds per stage as the progress callback saw the stages
 * start ("improve" runs to the end, so it includes writing the result). LATTICE is an
 * fm_lattice (0 none .. 3 adaptive), IMPROVE 0 or 1, THREADS fm_options.threads (without
 * it the environment's FRAGMESH_THREADS, else 0: the cores present), the others
 * fm_options_default's. Two builds give equal lines for
 * the same mesh, and equal order-independent hashes for the same sets in another order
 * (digest.sh, threads_identity.sh).
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "fragmesh.h"
#include "support_vtp_reader.h"

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) { h ^= c[i]; h *= 1099511628211ull; }
    return h;
}
#define F0 1469598103934665603ull
static uint64_t mix(uint64_t x) { x ^= x >> 33; x *= 0xff51afd7ed558ccdull; x ^= x >> 33; x *= 0xc4ceb9fe1a85ec53ull; x ^= x >> 33; return x; }

static double now(clockid_t clock)
{
    struct timespec ts;
    clock_gettime(clock, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Wall and CPU seconds at the start of each stage the build reported. */
typedef struct stage_clock {
    int last;
    double wall[FM_STAGE_COUNT], cpu[FM_STAGE_COUNT];
} stage_clock;

static int on_progress(void *user, fm_stage stage, double fraction)
{
    stage_clock *c = user;
    (void)fraction;
    if ((int)stage != c->last && stage >= 0 && stage < FM_STAGE_COUNT) {
        c->last = (int)stage;
        c->wall[stage] = now(CLOCK_MONOTONIC);
        c->cpu[stage] = now(CLOCK_PROCESS_CPUTIME_ID);
    }
    return 0;
}

static void print_stages(const stage_clock *c)
{
    int prev = -1;
    for (int s = 0; s < FM_STAGE_COUNT; s++) {
        if (c->wall[s] == 0)
            continue;
        if (prev >= 0)
            fprintf(stderr, "  %s wall=%.3f cpu=%.3f", fm_stage_name((fm_stage)prev),
                    c->wall[s] - c->wall[prev], c->cpu[s] - c->cpu[prev]);
        prev = s;
    }
    fprintf(stderr, "\n");
}

int main(int argc, char **argv)
{
    if (argc < 4) { fprintf(stderr, "usage\n"); return 2; }
    fm_model *m; char err[512];
    if (read_fragment_vtp(argv[1], &m, err, sizeof err)) { printf("READ-ERROR %s\n", err); return 1; }
    fm_options o; fm_options_default(&o);
    o.lattice = (fm_lattice)atoi(argv[2]);
    o.improve = atoi(argv[3]);
    o.threads = argc > 4 ? atoi(argv[4])
                         : getenv("FRAGMESH_THREADS") ? atoi(getenv("FRAGMESH_THREADS")) : 0;
    stage_clock clock;
    memset(&clock, 0, sizeof clock);
    clock.last = -1;
    o.progress = on_progress;
    o.progress_user = &clock;
    fm_mesh *r; fm_error e;
    fm_status s = fm_mesh_build(m, &o, &r, &e);
    if (s != FM_OK) {
        printf("status=%d face=%lld other=%lld vertex=%lld fragment=%lld region=%lld %s\n", (int)s,
               (long long)e.face, (long long)e.other_face, (long long)e.vertex,
               (long long)e.fragment, (long long)e.region, e.message);
        fm_model_free(m);
        return 0;
    }
    int64_t np = fm_mesh_num_points(r), nt = fm_mesh_num_tets(r), nc = fm_mesh_num_triangles(r);
    const double *x = fm_mesh_points(r);
    const int64_t *tv = fm_mesh_tets(r), *cv = fm_mesh_triangles(r), *cf = fm_mesh_triangle_faces(r);
    const int32_t *reg = fm_mesh_tet_regions(r), *fr = fm_mesh_triangle_fragments(r),
                  *rp = fm_mesh_triangle_region_positive(r), *rn = fm_mesh_triangle_region_negative(r);
    uint64_t hp = fnv(F0, x, (size_t)np * 24), hk = fnv(F0, fm_mesh_point_kinds(r), (size_t)np),
             ht = fnv(F0, tv, (size_t)nt * 32), hr = fnv(F0, reg, (size_t)nt * 4),
             hc = fnv(F0, cv, (size_t)nc * 24), hl = F0;
    hl = fnv(hl, cf, (size_t)nc * 8); hl = fnv(hl, fr, (size_t)nc * 4);
    hl = fnv(hl, rp, (size_t)nc * 4); hl = fnv(hl, rn, (size_t)nc * 4);
    uint64_t *ph = malloc((size_t)(np ? np : 1) * 8);
    uint64_t up = 0, ut = 0, uc = 0;
    for (int64_t i = 0; i < np; i++) {
        ph[i] = mix(fnv(fnv(F0, &x[3 * i], 24), &fm_mesh_point_kinds(r)[i], 1));
        up += ph[i];
    }
    for (int64_t t = 0; t < nt; t++) {
        uint64_t k[4];
        for (int i = 0; i < 4; i++) k[i] = ph[tv[4 * t + i]];
        for (int i = 0; i < 4; i++) for (int j = i + 1; j < 4; j++) if (k[j] < k[i]) { uint64_t q = k[i]; k[i] = k[j]; k[j] = q; }
        ut += mix(fnv(fnv(F0, k, 32), &reg[t], 4));
    }
    for (int64_t t = 0; t < nc; t++) {
        uint64_t k[3];
        for (int i = 0; i < 3; i++) k[i] = ph[cv[3 * t + i]];
        int s0 = 0; for (int i = 1; i < 3; i++) if (k[i] < k[s0]) s0 = i;
        uint64_t q[3] = {k[s0], k[(s0 + 1) % 3], k[(s0 + 2) % 3]};
        int32_t lab[3] = {fr[t], rp[t], rn[t]};
        uc += mix(fnv(fnv(fnv(F0, q, 24), lab, 12), &cf[t], 8));
    }
    uint64_t hx = F0;
    hx = fnv(hx, fm_mesh_tet_forced(r), (size_t)nt);
    hx = fnv(hx, fm_mesh_tet_forced_kind(r), (size_t)nt);
    hx = fnv(hx, fm_mesh_tet_forced_ids(r), (size_t)nt * 16);
    hx = fnv(hx, fm_mesh_point_edge(r), (size_t)np * 16);
    hx = fnv(hx, fm_mesh_point_face(r), (size_t)np * 8);
    fm_statistics st; fm_mesh_statistics(r, &st);
    printf("np=%lld nt=%lld ntri=%lld pts=%016llx kinds=%016llx tets=%016llx reg=%016llx tri=%016llx lab=%016llx | upts=%016llx utets=%016llx utri=%016llx | steiner=%lld/%lld/%lld/%lld/%lld bad=%lld/%lld forced=%lld",
           (long long)np, (long long)nt, (long long)nc, (unsigned long long)hp, (unsigned long long)hk,
           (unsigned long long)ht, (unsigned long long)hr, (unsigned long long)hc, (unsigned long long)hl,
           (unsigned long long)up, (unsigned long long)ut, (unsigned long long)uc,
           (long long)st.steiner[0], (long long)st.steiner[1], (long long)st.steiner[2], (long long)st.steiner[3], (long long)st.steiner[4],
           (long long)st.bad_before, (long long)st.bad_after, (long long)st.bad_forced);
    /* with THREADS only, so that digest.sh's lines stay comparable with older outputs */
    if (argc > 4)
        printf(" rest=%016llx", (unsigned long long)hx);
    printf("\n");
    fprintf(stderr, "%.2f s", st.seconds_total);
    print_stages(&clock);
    free(ph); fm_mesh_free(r); fm_model_free(m);
    return 0;
}
