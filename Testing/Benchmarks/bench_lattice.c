/*
 * bench_lattice.c -- issue 5's figures: for each model and each lattice (none, cubic,
 * hexagonal, adaptive; improvement off) the point and tet counts, the share of tets with a
 * minimum dihedral angle below 10 degrees, the min-dihedral histogram, and the time of the
 * lattice stage (generation and guard) against the whole meshing time (improvement off).
 *   bench_lattice [--spacing REL] [--coarse X] [--guard F] [--lattices LIST] [--improve 0|1]
 *                 MODEL.vtp ...
 * --spacing sets options.relative_spacing (0: the automatic default), --coarse
 * options.lattice_coarse (model units), --guard options.lattice_guard, and --lattices a
 * comma-separated subset of none,cubic,hexagonal,adaptive (default: all four); --improve 1
 * runs the improvement too (the histogram and <10deg share stay those before it, the
 * times include it).
 * Built and run by bench_lattice.sh. Not a test: it prints figures.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "support_vtp_reader.h"

static const char *const names[] = {"none", "cubic", "hexagonal", "adaptive"};

int main(int argc, char **argv)
{
    double rel = -1.0, coarse = -1.0, guard = -1.0;
    int want[4] = {1, 1, 1, 1}, improve = 0;
    int first = 1;
    while (first + 1 < argc && strncmp(argv[first], "--", 2) == 0) {
        const char *flag = argv[first], *value = argv[first + 1];
        if (strcmp(flag, "--spacing") == 0)
            rel = atof(value);
        else if (strcmp(flag, "--coarse") == 0)
            coarse = atof(value);
        else if (strcmp(flag, "--guard") == 0)
            guard = atof(value);
        else if (strcmp(flag, "--improve") == 0)
            improve = atoi(value);
        else if (strcmp(flag, "--lattices") == 0) {
            for (int k = 0; k < 4; k++) {
                const char *hit = strstr(value, names[k]);
                want[k] = hit != NULL;
            }
        } else {
            fprintf(stderr, "bench_lattice: unknown option %s\n", flag);
            return 2;
        }
        first += 2;
    }
    printf("%-20s %-10s %8s %8s %9s %7s %8s %8s %7s  min-dihedral histogram (10-degree bins)\n",
           "model", "lattice", "points", "lattice", "tets", "<10deg", "mesh s", "latt s", "latt %");
    for (int a = first; a < argc; a++) {
        fm_model *m = NULL;
        char err[512];
        if (read_fragment_vtp(argv[a], &m, err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        const char *base = strrchr(argv[a], '/') ? strrchr(argv[a], '/') + 1 : argv[a];
        for (int k = 0; k < 4; k++) {
            if (!want[k])
                continue;
            fm_options o;
            fm_options_default(&o);
            o.lattice = (fm_lattice)k;
            o.improve = improve;
            if (rel >= 0)
                o.relative_spacing = rel;
            if (coarse >= 0)
                o.lattice_coarse = coarse;
            if (guard >= 0)
                o.lattice_guard = guard;
            fm_mesh *r = NULL;
            fm_error e;
            fm_status s = fm_mesh_build(m, &o, &r, &e);
            if (s != FM_OK) {
                printf("%-20s %-10s error: %s\n", base, names[k], e.message);
                continue;
            }
            fm_statistics st;
            fm_mesh_statistics(r, &st);
            int64_t below10 = st.min_dihedral_before[0];
            printf("%-20s %-10s %8lld %8lld %9lld %6.2f%% %8.3f %8.3f %6.1f%% ", base, names[k],
                   (long long)st.points, (long long)st.lattice_inserted, (long long)st.tets,
                   100.0 * (double)below10 / (double)(st.tets ? st.tets : 1), st.seconds_total,
                   st.seconds_lattice, 100.0 * st.seconds_lattice / st.seconds_total);
            for (int b = 0; b < 9; b++)
                printf(" %lld", (long long)st.min_dihedral_before[b]);
            printf("\n");
            fm_mesh_free(r);
        }
        fm_model_free(m);
    }
    return 0;
}
