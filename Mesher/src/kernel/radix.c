/*
 * radix.c -- see radix.h. 11-bit digits: the 2^11 counts of a pass stay in the first-level
 * cache, where the counting and the scatter of each pass are cheap.
 */
#include <assert.h>
#include <string.h>

#include "kernel/radix.h"

/* 11 bits a pass. */
void fm_radix_sort_pairs(uint64_t *key, int32_t *val, uint64_t *key_tmp, int32_t *val_tmp,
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

/* The histograms of all passes come from one read; a pass whose digit is the same for
 * every word is skipped (the order stays). */
uint64_t *fm_radix_sort_packed(uint64_t *a, uint64_t *tmp, int64_t n, int low, int key_bits)
{
    enum { DIGIT = 11, BUCKETS = 1 << DIGIT, MAX_PASSES = 6 };
    const uint64_t mask = BUCKETS - 1;
    const int passes = (key_bits + DIGIT - 1) / DIGIT;
    static_assert(64 <= MAX_PASSES * DIGIT, "a 64-bit key fits in MAX_PASSES digits");
    uint32_t count[MAX_PASSES][BUCKETS];
    if (n <= 0)
        return a;
    memset(count, 0, (size_t)passes * sizeof count[0]); /* only the rows used */
    for (int64_t i = 0; i < n; i++) {
        const uint64_t k = a[i] >> low;
        for (int d = 0; d < passes; d++)
            count[d][(k >> (d * DIGIT)) & mask]++;
    }
    for (int d = 0; d < passes; d++) {
        uint32_t *c = count[d];
        const int shift = low + d * DIGIT;
        if (c[(a[0] >> shift) & mask] == (uint64_t)n)
            continue; /* one digit value: the order stays */
        uint32_t sum = 0;
        for (int b = 0; b < BUCKETS; b++) {
            uint32_t x = c[b];
            c[b] = sum;
            sum += x;
        }
        for (int64_t i = 0; i < n; i++) {
            const uint64_t w = a[i];
            tmp[c[(w >> shift) & mask]++] = w;
        }
        uint64_t *t = a;
        a = tmp;
        tmp = t;
    }
    return a;
}
