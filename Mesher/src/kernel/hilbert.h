/*
 * hilbert.h -- spatially coherent insertion order: BRIO rounds, each sorted along a 3D
 * Hilbert curve.
 */
#ifndef FM_HILBERT_H
#define FM_HILBERT_H

#include <stdint.h>

#include "fragmesh.h"

/* Writes into order[0..n-1] a permutation of 0..n-1: the points xyz (3 doubles each) in
 * Biased Randomized Insertion Order (Amenta, Choi, Rote 2003) -- rounds of doubling size,
 * each point drawn into a round at random with `seed` -- and inside each round in the
 * order of a Hilbert curve through the bounding box. Deterministic for a given seed.
 * Allocates O(n) temporary memory; FM_ERR_MEMORY on failure. */
fm_status fm_brio_hilbert_order(const double *xyz, int64_t n, uint64_t seed, int32_t *order,
                                fm_error *error);

/* The 57-bit Hilbert index of a point with 19-bit integer coordinates. */
uint64_t fm_hilbert_index(uint32_t x, uint32_t y, uint32_t z);

#endif
