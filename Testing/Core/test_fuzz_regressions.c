/*
 * test_fuzz_regressions.c -- replays the fixed C API fuzz findings of
 * Testing/Fuzz/regressions/c_api through the harness's own decoder (the replay program
 * Testing/Fuzz/replay_c_api.c, included rather than copied): each must validate and mesh
 * consistently (no crash, no hang, no internal error, a mesh with its invariants). Under the
 * asan step of the CI this also catches the use-after-free one of them once caused.
 *
 * Then every refusal of a model that validates, among those findings and the open limits
 * of Testing/Fuzz/known, is read as a claim about the model: a refusal by edge recovery
 * names "input vertex W lies D from input edge A-B", and the test recomputes that distance
 * from the input coordinates alone, exactly (GMP rationals: the squared distance from W to
 * the segment AB), and checks it is D to 1e-9. Whether D is below the resolution the
 * refusal invokes (2^-44 of the coordinates' magnitude) is printed: a refusal whose
 * closest feature is larger does not prove the model unmeshable.
 */
#include <gmp.h>
#include <math.h>

#define main replay_main
#include "replay_c_api.c"
#undef main

/* The exact squared distance from w to the segment ab. */
static void squared_distance(mpq_t out, const double *w, const double *a, const double *b)
{
    mpq_t e[3], da[3], db[3], t, u, ee, dae, dbe;
    mpq_inits(t, u, ee, dae, dbe, NULL);
    for (int k = 0; k < 3; k++) {
        mpq_inits(e[k], da[k], db[k], NULL);
        mpq_set_d(t, b[k]);
        mpq_set_d(u, a[k]);
        mpq_sub(e[k], t, u);
        mpq_set_d(t, w[k]);
        mpq_sub(da[k], t, u);
        mpq_set_d(u, b[k]);
        mpq_sub(db[k], t, u);
    }
    mpq_set_ui(ee, 0, 1);
    mpq_set_ui(dae, 0, 1);
    mpq_set_ui(dbe, 0, 1);
    for (int k = 0; k < 3; k++) {
        mpq_mul(t, e[k], e[k]);
        mpq_add(ee, ee, t);
        mpq_mul(t, da[k], e[k]);
        mpq_add(dae, dae, t);
        mpq_mul(t, db[k], e[k]);
        mpq_add(dbe, dbe, t);
    }
    mpq_set_ui(out, 0, 1);
    if (mpq_sgn(ee) == 0 || mpq_sgn(dae) <= 0 || mpq_sgn(dbe) >= 0) {
        mpq_t *d = mpq_sgn(ee) != 0 && mpq_sgn(dbe) >= 0 && mpq_sgn(dae) > 0 ? db : da;
        for (int k = 0; k < 3; k++) {
            mpq_mul(t, d[k], d[k]);
            mpq_add(out, out, t);
        }
    } else { /* |da x e|^2 / |e|^2 */
        for (int k = 0; k < 3; k++) {
            int i = (k + 1) % 3, j = (k + 2) % 3;
            mpq_mul(t, da[i], e[j]);
            mpq_mul(u, da[j], e[i]);
            mpq_sub(t, t, u);
            mpq_mul(t, t, t);
            mpq_add(out, out, t);
        }
        mpq_div(out, out, ee);
    }
    for (int k = 0; k < 3; k++)
        mpq_clears(e[k], da[k], db[k], NULL);
    mpq_clears(t, u, ee, dae, dbe, NULL);
}

static int refusals, claims, justified;

/* Replays one model; for a refusal of a validated model, checks its claim. */
static void check_refusal(const char *path)
{
    FILE *f = fopen(path, "rb");
    CHECK(f != NULL);
    if (!f)
        return;
    uint8_t buf[4096];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    fuzz_model fm;
    fm_model *m = NULL;
    CHECK(fuzz_decode(buf, n, &fm, &m) == 0);
    if (!m)
        return;
    fm_error ev, eb;
    fm_mesh *mesh = NULL;
    if (fm_model_validate(m, &ev) == FM_OK &&
        fm_mesh_build(m, &fm.options, &mesh, &eb) != FM_OK) {
        refusals++;
        /* edge recovery's refusals carry a claim; face recovery's do not yet */
        const int edge_stage = strncmp(eb.message, "input edge ", 11) == 0 ||
                               strncmp(eb.message, "the split point", 15) == 0;
        const char *c = strstr(eb.message, "the closest: input vertex ");
        long long w, a, b;
        double d;
        if (c && sscanf(c, "the closest: input vertex %lld lies %lg from input edge %lld-%lld",
                        &w, &d, &a, &b) == 4) {
            claims++;
            CHECK(w >= 0 && w < fm.num_vertices && a >= 0 && a < fm.num_vertices && b >= 0 &&
                  b < fm.num_vertices);
            if (w < 0 || w >= fm.num_vertices || a < 0 || a >= fm.num_vertices || b < 0 ||
                b >= fm.num_vertices)
                goto done;
            const double *pw = &fm.xyz[3 * w], *pa = &fm.xyz[3 * a], *pb = &fm.xyz[3 * b];
            mpq_t exact, claimed, ratio;
            mpq_inits(exact, claimed, ratio, NULL);
            squared_distance(exact, pw, pa, pb);
            mpq_set_d(claimed, d);
            mpq_mul(claimed, claimed, claimed);
            int ok;
            if (mpq_sgn(exact) == 0) {
                ok = d == 0;
            } else {
                mpq_div(ratio, claimed, exact);
                ok = fabs(mpq_get_d(ratio) - 1) <= 2e-9; /* D to 1e-9: D^2 to 2e-9 */
            }
            mpq_clears(exact, claimed, ratio, NULL);
            if (!ok)
                fprintf(stderr, "%s: the claim \"%.100s\" does not hold\n", path, c);
            CHECK(ok);
            double mag = 0;
            for (int k = 0; k < 3; k++)
                mag = fmax(mag, fmax(fabs(pw[k]), fmax(fabs(pa[k]), fabs(pb[k]))));
            const int small = d <= ldexp(mag, -44);
            justified += small;
            printf("%s: refused; input vertex %lld is %.3g from input edge %lld-%lld (%s)\n",
                   path, w, d, a, b,
                   small ? "below 2^-44 of the magnitude: proven"
                         : "above the resolution: the refusal is a limit of the mesher");
        } else {
            printf("%s: refused without a claim: %s\n", path, eb.message);
            CHECK(!edge_stage);
        }
    }
done:
    fm_mesh_free(mesh);
    fm_model_free(m);
}

static void check_folder(const char *dir)
{
    DIR *d = opendir(dir);
    CHECK(d != NULL);
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (e->d_name[0] == '.' || len < 4 || strcmp(e->d_name + len - 4, ".bin") != 0)
            continue;
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        check_refusal(path);
    }
    if (d)
        closedir(d);
}

int main(void)
{
    char *argv[] = {"test_fuzz_regressions", NULL};
    int status = replay_main(1, argv);
    long replay_failures = failures;
    check_folder(FRAGMESH_FUZZ_DIR "/regressions/c_api");
    check_folder(FRAGMESH_FUZZ_DIR "/known");
    /* the known limits include edge-stage refusals: without one the claim is not tested */
    CHECK(claims > 0);
    printf("refusals of validated models: %d, with a claim: %d (checked), proven small: %d; "
           "%ld failed check(s)\n",
           refusals, claims, justified, failures);
    return status != 0 || failures > replay_failures ? 1 : 0;
}
