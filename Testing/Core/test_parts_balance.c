/*
 * test_parts_balance.c -- the regions of an interface stage split into parts of about
 * equal work (fm_interfaces_balance), checked against weights recomputed here.
 *
 * Data/layered_fault_box (6 regions) and Data/two_cubes (2 regions): the interfaces
 * built with no parts given (every region found, all in part 0), then balanced into 1 to
 * regions + 2 parts. The test recomputes each region's weight as the API states it (12
 * tets per cube of the lattice spacing in the volume its triangles enclose, with long
 * double sums, plus 2 per triangle on its boundary) and checks: every region in a part in
 * range; no part heavier than the average plus the heaviest region (the greedy rule's
 * bound); empty parts exactly when there are fewer regions than parts; the same parts
 * from a second balance and from interfaces built again; parts < 1 refused.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "support_vtp_reader.h"

static int failures = 0;
#define CHECK(cond)                                                                       \
    do {                                                                                  \
        if (!(cond)) {                                                                    \
            failures++;                                                                   \
            printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);                        \
        }                                                                                 \
    } while (0)

static void weights(const fm_interfaces *ifc, long double *w)
{
    const int32_t nr = fm_interfaces_num_regions(ifc);
    const double *x = fm_interfaces_points(ifc);
    const int64_t *tri = fm_interfaces_triangles(ifc);
    const int32_t *pos = fm_interfaces_triangle_region_positive(ifc),
                  *neg = fm_interfaces_triangle_region_negative(ifc);
    long double *vol = calloc((size_t)nr, sizeof *vol);
    int64_t *count = calloc((size_t)nr, sizeof *count);
    for (int64_t t = 0; t < fm_interfaces_num_triangles(ifc); t++) {
        if (pos[t] == neg[t])
            continue;
        const double *a = &x[3 * tri[3 * t]], *b = &x[3 * tri[3 * t + 1]],
                     *c = &x[3 * tri[3 * t + 2]];
        const long double det = ((long double)a[0] * ((long double)b[1] * c[2] - (long double)b[2] * c[1]) -
                                 (long double)a[1] * ((long double)b[0] * c[2] - (long double)b[2] * c[0]) +
                                 (long double)a[2] * ((long double)b[0] * c[1] - (long double)b[1] * c[0])) / 6;
        if (neg[t] >= 0) {
            vol[neg[t]] += det;
            count[neg[t]]++;
        }
        if (pos[t] >= 0) {
            vol[pos[t]] -= det;
            count[pos[t]]++;
        }
    }
    const long double h = fm_interfaces_spacing(ifc);
    for (int32_t r = 0; r < nr; r++)
        w[r] = (h > 0 ? 12 * fmaxl(vol[r], 0) / (h * h * h) : 0) + 2 * (long double)count[r];
    free(vol);
    free(count);
}

static void check_model(const char *name)
{
    char path[1024], err[256];
    snprintf(path, sizeof path, "%s/%s.vtp", FRAGMESH_DATA_DIR, name);
    fm_model *m = NULL;
    CHECK(read_fragment_vtp(path, &m, err, sizeof err) == 0);
    if (!m)
        return;
    fm_interfaces *ifc = NULL, *again = NULL;
    fm_error e;
    CHECK(fm_interfaces_build(m, NULL, NULL, 0, &ifc, &e) == FM_OK);
    CHECK(fm_interfaces_build(m, NULL, NULL, 0, &again, &e) == FM_OK);
    if (!ifc || !again)
        goto done;
    const int32_t nr = fm_interfaces_num_regions(ifc);
    CHECK(nr >= 2 && fm_interfaces_num_parts(ifc) == 1);
    long double *w = calloc((size_t)nr, sizeof *w), heaviest = 0, total = 0;
    weights(ifc, w);
    for (int32_t r = 0; r < nr; r++) {
        heaviest = fmaxl(heaviest, w[r]);
        total += w[r];
    }
    for (int32_t parts = 1; parts <= nr + 2; parts++) {
        CHECK(fm_interfaces_balance(ifc, parts, &e) == FM_OK);
        CHECK(fm_interfaces_num_parts(ifc) == parts);
        const int32_t *part = fm_interfaces_part_of_region(ifc);
        long double load[64] = {0};
        int ok = parts <= 64;
        for (int32_t r = 0; ok && r < nr; r++) {
            ok = part[r] >= 0 && part[r] < parts;
            if (ok)
                load[part[r]] += w[r];
        }
        CHECK(ok);
        int empty = 0;
        for (int32_t p = 0; ok && p < parts; p++) {
            /* the weights here and the library's differ in rounding only */
            CHECK(load[p] <= total / parts + heaviest * (1 + 1e-9L));
            empty += load[p] == 0;
        }
        CHECK(empty == (parts > nr ? parts - nr : 0));
        CHECK(fm_interfaces_balance(again, parts, &e) == FM_OK);
        CHECK(memcmp(fm_interfaces_part_of_region(again), part, (size_t)nr * sizeof *part) == 0);
        printf("%s: %d parts:", name, (int)parts);
        for (int32_t r = 0; r < nr; r++)
            printf(" %d", (int)part[r]);
        printf("\n");
    }
    CHECK(fm_interfaces_balance(ifc, 0, &e) == FM_ERR_ARGUMENT);
    CHECK(fm_interfaces_balance(NULL, 2, &e) == FM_ERR_ARGUMENT);
    free(w);
done:
    fm_interfaces_free(ifc);
    fm_interfaces_free(again);
    fm_model_free(m);
}

int main(void)
{
    check_model("layered_fault_box");
    check_model("two_cubes");
    printf("test_parts_balance: %s\n", failures ? "FAILED" : "all checks passed");
    return failures ? 1 : 0;
}
