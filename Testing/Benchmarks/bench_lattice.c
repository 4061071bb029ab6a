/*
 * bench_lattice.c -- issue 5's figures: for each model and each lattice (none, cubic,
 * hexagonal, adaptive; improvement off) the point and tet counts, the share of tets with a
 * minimum dihedral angle below 10 degrees, the min-dihedral histogram, and the time of the
 * lattice stage against the whole meshing time.
 *   bench_lattice [--spacing REL] MODEL.vtp ...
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
    double rel = 0.0;
    int first = 1;
    if (argc > 2 && strcmp(argv[1], "--spacing") == 0) {
        rel = atof(argv[2]);
        first = 3;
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
            fm_options o;
            fm_options_default(&o);
            o.lattice = (fm_lattice)k;
            if (rel > 0)
                o.relative_spacing = rel;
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
