/*
 * gen_points -- point sets for the Delaunay benchmark, in TetGen's .node format.
 *
 *     gen_points uniform N SEED OUT.node   N points uniform in the unit cube
 *     gen_points sphere  N SEED OUT.node   N points on the unit sphere (normalised Gaussians)
 *     gen_points lattice K      OUT.node   the K^3 integer lattice {0..K-1}^3
 *
 * Points are 1-based (TetGen's default numbering); random coordinates are written with
 * 17 significant digits, which reads back as exactly the generated double. The PRNG
 * (splitmix64) is fixed so a seed names one point set on every machine.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng_state;

static uint64_t next_u64(void)
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* Uniform in [0, 1) with 53 random bits. */
static double next_unit(void) { return (double)(next_u64() >> 11) * 0x1p-53; }

/* Standard normal by Box-Muller (the sphere needs only a rotation-invariant law). */
static double next_gaussian(void)
{
    double u = next_unit(), v = next_unit();
    if (u <= 0)
        u = 0x1p-60;
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: gen_points uniform|sphere N SEED OUT.node | lattice K OUT.node\n");
        return 2;
    }
    const char *kind = argv[1];
    int lattice = !strcmp(kind, "lattice");
    if (!lattice && (argc != 5 || (strcmp(kind, "uniform") && strcmp(kind, "sphere")))) {
        fprintf(stderr, "gen_points: unknown kind or wrong arguments\n");
        return 2;
    }
    long long n = atoll(argv[2]);
    if (n <= 0 || n > 100000000LL) {
        fprintf(stderr, "gen_points: bad count %s\n", argv[2]);
        return 2;
    }
    rng_state = lattice ? 0 : strtoull(argv[3], NULL, 10);
    const char *path = argv[lattice ? 3 : 4];
    FILE *f = fopen(path, "w");
    if (!f) {
        perror(path);
        return 1;
    }
    static char buf[1 << 20];
    setvbuf(f, buf, _IOFBF, sizeof buf);
    if (lattice) {
        long long k = n, i = 1;
        fprintf(f, "%lld 3 0 0\n", k * k * k);
        for (long long x = 0; x < k; x++)
            for (long long y = 0; y < k; y++)
                for (long long z = 0; z < k; z++)
                    fprintf(f, "%lld %lld %lld %lld\n", i++, x, y, z);
    } else {
        int sphere = !strcmp(kind, "sphere");
        fprintf(f, "%lld 3 0 0\n", n);
        for (long long i = 1; i <= n; i++) {
            double p[3];
            if (sphere) {
                double r;
                do {
                    for (int k = 0; k < 3; k++)
                        p[k] = next_gaussian();
                    r = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
                } while (r < 1e-3);
                for (int k = 0; k < 3; k++)
                    p[k] /= r;
            } else {
                for (int k = 0; k < 3; k++)
                    p[k] = next_unit();
            }
            fprintf(f, "%lld %.17g %.17g %.17g\n", i, p[0], p[1], p[2]);
        }
    }
    if (fclose(f) != 0) {
        perror(path);
        return 1;
    }
    return 0;
}
