/*
 * hilbert.h -- spatially coherent insertion order: BRIO rounds, each sorted along a 3D
 * Hilbert curve.
 */
#ifndef FM_HILBERT_H
#define FM_HILBERT_H

#include <stddef.h>
#include <stdint.h>

#include "fragmesh.h"

/* Writes into order[0..n-1] a permutation of 0..n-1: the points xyz (3 doubles each) in
 * Biased Randomized Insertion Order (Amenta, Choi, Rote 2003) -- rounds of doubling size,
 * each point drawn into a round at random with `seed` -- and inside each round in the
 * order of a Hilbert curve through the bounding box. Deterministic for a given seed.
 * Allocates O(n) temporary memory; FM_ERR_MEMORY on failure. */
fm_status fm_brio_hilbert_order(const double *xyz, int64_t n, uint64_t seed, int32_t *order,
                                fm_error *error);

/* The same, with caller-provided scratch memory of at least fm_brio_scratch_bytes(n)
 * bytes (not overlapping xyz or order); allocates its own when scratch is NULL or too
 * small. Lets a caller lend memory it is about to use anyway (e.g. a mesh's tet array
 * before the first tet): on systems where first touching a page is expensive, fresh
 * scratch costs more than the sort. */
size_t fm_brio_scratch_bytes(int64_t n);
fm_status fm_brio_hilbert_order_in(const double *xyz, int64_t n, uint64_t seed, int32_t *order,
                                   void *scratch, size_t scratch_bytes, fm_error *error);

/* The 57-bit Hilbert index of a point with 19-bit integer coordinates. */
uint64_t fm_hilbert_index(uint32_t x, uint32_t y, uint32_t z);

#endif
