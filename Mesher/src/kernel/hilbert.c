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

enum { HILBERT_BITS = 19, ROUND_SHIFT = 3 * HILBERT_BITS };

uint64_t fm_hilbert_index(uint32_t x, uint32_t y, uint32_t z)
{
    uint32_t X[3] = {x, y, z};
    const uint32_t top = 1u << (HILBERT_BITS - 1);
    for (uint32_t q = top; q > 1; q >>= 1) {
        const uint32_t low = q - 1;
        for (int i = 0; i < 3; i++) {
            if (X[i] & q) {
                X[0] ^= low; /* reflect */
            } else {     /* exchange the low bits of X[0] and X[i] */
                uint32_t t = (X[0] ^ X[i]) & low;
                X[0] ^= t;
                X[i] ^= t;
            }
        }
    }
    X[1] ^= X[0];
    X[2] ^= X[1];
    uint32_t flip = 0;
    for (uint32_t q = top; q > 1; q >>= 1)
        if (X[2] & q)
            flip ^= q - 1;
    for (int i = 0; i < 3; i++)
        X[i] ^= flip;
    uint64_t key = 0;
    for (int b = HILBERT_BITS - 1; b >= 0; b--)
        for (int i = 0; i < 3; i++)
            key = (key << 1) | ((X[i] >> b) & 1u);
    return key;
}

static uint64_t splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* LSD radix sort of (key, value) pairs by key, 11 bits a pass. */
static void radix_sort(uint64_t *key, int32_t *val, uint64_t *key_tmp, int32_t *val_tmp,
                       int64_t n, int key_bits)
{
    enum { DIGIT = 11, BUCKETS = 1 << DIGIT };
    static const uint64_t mask = BUCKETS - 1;
    int64_t count[BUCKETS];
    for (int shift = 0; shift < key_bits; shift += DIGIT) {
        memset(count, 0, sizeof count);
        for (int64_t i = 0; i < n; i++)
            count[(key[i] >> shift) & mask]++;
        int64_t sum = 0;
        for (int b = 0; b < BUCKETS; b++) {
            int64_t c = count[b];
            count[b] = sum;
            sum += c;
        }
        for (int64_t i = 0; i < n; i++) {
            int64_t dst = count[(key[i] >> shift) & mask]++;
            key_tmp[dst] = key[i];
            val_tmp[dst] = val[i];
        }
        memcpy(key, key_tmp, (size_t)n * sizeof *key);
        memcpy(val, val_tmp, (size_t)n * sizeof *val);
    }
}

fm_status fm_brio_hilbert_order(const double *xyz, int64_t n, uint64_t seed, int32_t *order,
                                fm_error *error)
{
    if (n <= 0)
        return FM_OK;
    uint64_t *key = malloc((size_t)n * sizeof *key);
    uint64_t *key_tmp = malloc((size_t)n * sizeof *key_tmp);
    int32_t *val_tmp = malloc((size_t)n * sizeof *val_tmp);
    if (!key || !key_tmp || !val_tmp) {
        free(key);
        free(key_tmp);
        free(val_tmp);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory sorting %lld points", (long long)n);
    }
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
    double scale[3];
    const double cells = (double)((1u << HILBERT_BITS) - 1);
    for (int k = 0; k < 3; k++)
        scale[k] = hi[k] > lo[k] ? cells / (hi[k] - lo[k]) : 0.0;
    /* Round r (0 = first inserted) holds about n / 2^(R-r) points: a point lands in the
     * last round with probability 1/2, in the one before with 1/4, and so on; the rounds
     * below a minimum size are merged into the first. */
    int rounds = 1;
    while (rounds < 60 && (n >> rounds) > 64)
        rounds++;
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
        key[i] = ((uint64_t)round << ROUND_SHIFT) | fm_hilbert_index(c[0], c[1], c[2]);
        order[i] = (int32_t)i;
    }
    int key_bits = ROUND_SHIFT + 6;
    radix_sort(key, order, key_tmp, val_tmp, n, key_bits);
    free(key);
    free(key_tmp);
    free(val_tmp);
    return FM_OK;
}
