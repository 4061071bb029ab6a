/*
 * reference.h -- slow, independent reference geometry for the tests.
 *
 * Everything here is computed with GMP rationals (mpq) directly from the doubles, by
 * Gaussian elimination on the defining matrices, and never calls the core's predicates:
 * a test that compares the core with these functions compares two independent
 * derivations of the same mathematics.
 */
#ifndef FRAGMESH_TEST_REFERENCE_H
#define FRAGMESH_TEST_REFERENCE_H

#include <stdint.h>

/* sign det[b-a; c-a; d-a] */
int ref_orient3d(const double *a, const double *b, const double *c, const double *d);
/* sign of -det[[x y z x^2+y^2+z^2 1]] over the rows a..e: > 0 when e is inside the
 * circumsphere of the positively oriented tet abcd. */
int ref_insphere(const double *a, const double *b, const double *c, const double *d,
                 const double *e);
/* The same with the lift of each point raised by an infinitesimal delta_i, where a larger
 * id gets an infinitely larger delta (the convention documented in predicates.h). */
int ref_insphere_perturbed(const double *a, const double *b, const double *c,
                           const double *d, const double *e, const int64_t ids[5]);
/* sign of the 2D orientation after dropping coordinate `axis` (remaining in cyclic order). */
int ref_orient2d_axis(const double *a, const double *b, const double *c, int axis);
/* 6 x the signed volume of tet abcd, exactly, rounded to the nearest double. */
double ref_tet_volume6(const double *a, const double *b, const double *c, const double *d);

/* A deterministic PRNG for tests (splitmix64). */
uint64_t ref_rand_u64(uint64_t *state);
double ref_rand_unit(uint64_t *state); /* uniform in [0, 1) with 53 random bits */

/* Test reporting: CHECK prints the failing condition with file and line and counts it. */
extern long ref_failures;
#define CHECK(cond)                                                                        \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            ref_failures++;                                                                \
            if (ref_failures <= 20)                                                        \
                fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);   \
        }                                                                                  \
    } while (0)
/* Exit status of a test program: 0 when every CHECK held. */
int ref_report(const char *test_name);

#endif
