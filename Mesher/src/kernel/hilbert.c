/*
 * hilbert.c -- BRIO + Hilbert curve insertion order (see hilbert.h).
 *
 * The Hilbert index is computed with the transpose method of J. Skilling ("Programming
 * the Hilbert curve", AIP Conf. Proc. 707, 2004): undo the excess work of the curve's
 * rotations and reflections bit plane by bit plane, Gray-encode, then interleave the bits.
 * The points are then sorted by (round, index) keys with an LSD radix sort.
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "kernel/hilbert.h"
#include "kernel/radix.h"
#include "kernel/mesh.h"

enum { HILBERT_BITS = 19 };

/* The bits of v (at most 21) spread to every third bit: bit b goes to bit 3b. */
static inline uint64_t spread3(uint32_t v)
{
    uint64_t x = v & 0x1FFFFFu;
    x = (x | x << 32) & 0x001F00000000FFFFull;
    x = (x | x << 16) & 0x001F0000FF0000FFull;
    x = (x | x << 8) & 0x100F00F00F00F00Full;
    x = (x | x << 4) & 0x10C30C30C30C30C3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
}

/* The Hilbert index of a point with `bits`-bit integer coordinates (3 * bits bits).
 * Branch-free: the bits of random points make every branch here unpredictable. */
static inline uint64_t hilbert_index(uint32_t x, uint32_t y, uint32_t z, int bits)
{
    uint32_t X[3] = {x, y, z};
    const uint32_t top = 1u << (bits - 1);
    for (uint32_t q = top; q > 1; q >>= 1) {
        const uint32_t low = q - 1;
        for (int i = 0; i < 3; i++) {
            /* bit q of X[i] set: reflect the low bits of X[0]; else exchange the low
             * bits of X[0] and X[i] */
            const uint32_t set = 0u - (uint32_t)((X[i] & q) != 0);
            const uint32_t t = (X[0] ^ X[i]) & low & ~set;
            X[0] ^= (low & set) | t;
            X[i] ^= t;
        }
    }
    X[1] ^= X[0];
    X[2] ^= X[1];
    uint32_t flip = 0;
    for (uint32_t q = top; q > 1; q >>= 1)
        flip ^= (q - 1) & (0u - (uint32_t)((X[2] & q) != 0));
    for (int i = 0; i < 3; i++)
        X[i] ^= flip;
    /* bit b of X[0], X[1], X[2] at bits 3b + 2, 3b + 1, 3b */
    return spread3(X[0]) << 2 | spread3(X[1]) << 1 | spread3(X[2]);
}

uint64_t fm_hilbert_index(uint32_t x, uint32_t y, uint32_t z)
{
    return hilbert_index(x, y, z, HILBERT_BITS);
}

static uint64_t splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

size_t fm_brio_scratch_bytes(int64_t n)
{
    return n > 0 ? (size_t)n * (2 * sizeof(uint64_t) + sizeof(int32_t)) : 0;
}

fm_status fm_brio_hilbert_order(const double *xyz, int64_t n, uint64_t seed, int32_t *order,
                                fm_error *error)
{
    return fm_brio_hilbert_order_in(xyz, n, seed, order, NULL, 0, error);
}

fm_status fm_brio_hilbert_order_in(const double *xyz, int64_t n, uint64_t seed, int32_t *order,
                                   void *scratch, size_t scratch_bytes, fm_error *error)
{
    if (n <= 0)
        return FM_OK;
    void *owned = NULL;
    if (!scratch || scratch_bytes < fm_brio_scratch_bytes(n)) {
        owned = fm_big_malloc(fm_brio_scratch_bytes(n));
        if (!owned)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                           "out of memory sorting %lld points", (long long)n);
        scratch = owned;
    }
    uint64_t *key = scratch;
    uint64_t *key_tmp = key + n;
    int32_t *val_tmp = (int32_t *)(void *)(key_tmp + n);
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = xyz[k];
    for (int64_t i = 1; i < n; i++)
        for (int k = 0; k < 3; k++) {
            double x = xyz[3 * i + k];
            if (x < lo[k])
                lo[k] = x;
            if (x > hi[k])
                hi[k] = x;
        }
    /* The grid needs only to separate the points, not to resolve the doubles: with at
     * least 2^12 cells per point (the smallest such bits, at most 19) a cell rarely holds
     * two points even when they cluster, and the index's cost and the radix sort's
     * passes shrink with `bits` (11 instead of 19 for 10^6 points). Points sharing a
     * cell keep their input order (the sort is stable). */
    int bits = 4;
    while (bits < HILBERT_BITS && ((uint64_t)1 << (3 * (bits - 4))) < (uint64_t)n)
        bits++;
    double scale[3];
    const double cells = (double)((1u << bits) - 1);
    for (int k = 0; k < 3; k++)
        scale[k] = hi[k] > lo[k] ? cells / (hi[k] - lo[k]) : 0.0;
    /* Round r (0 = first inserted) holds about n / 2^(R-r) points: a point lands in the
     * last round with probability 1/2, in the one before with 1/4, and so on; the rounds
     * below a minimum size are merged into the first. */
    int rounds = 1;
    while (rounds < 60 && (n >> rounds) > 64)
        rounds++;
    const int key_bits = 3 * bits + 6;
    /* When the key and the index fit in one word (up to a few million points), the sort
     * moves 8 bytes a point instead of 12. */
    int index_bits = 1;
    while (index_bits < 63 && ((int64_t)1 << index_bits) < n)
        index_bits++;
    const int packed = key_bits + index_bits <= 64;
    uint64_t state = seed ^ 0x6A09E667F3BCC909ull;
    for (int64_t i = 0; i < n; i++) {
        uint32_t c[3];
        for (int k = 0; k < 3; k++) {
            double q = (xyz[3 * i + k] - lo[k]) * scale[k];
            c[k] = q <= 0 ? 0u : (q >= cells ? (uint32_t)cells : (uint32_t)q);
        }
        uint64_t r = splitmix64(&state);
        int level = r ? __builtin_ctzll(r) : 63; /* P(level = j) = 2^-(j+1) */
        int round = rounds - 1 - level;
        if (round < 0)
            round = 0;
        const uint64_t k = ((uint64_t)round << (3 * bits)) | hilbert_index(c[0], c[1], c[2], bits);
        if (packed) {
            key[i] = k << index_bits | (uint64_t)i;
        } else {
            key[i] = k;
            order[i] = (int32_t)i;
        }
    }
    if (packed) {
        const uint64_t *sorted = fm_radix_sort_packed(key, key_tmp, n, index_bits, key_bits);
        const uint64_t index_mask = ((uint64_t)1 << index_bits) - 1;
        for (int64_t i = 0; i < n; i++)
            order[i] = (int32_t)(sorted[i] & index_mask);
    } else {
        fm_radix_sort_pairs(key, order, key_tmp, val_tmp, n, key_bits);
    }
    free(owned);
    return FM_OK;
}
