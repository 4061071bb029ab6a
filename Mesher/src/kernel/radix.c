/*
 * radix.c -- see radix.h. Digits of at most 11 bits: the 2^11 counts of a pass stay in the
 * first-level cache, where the counting and the scatter of each pass are cheap.
 */
#include <assert.h>
#include <string.h>

#include "kernel/radix.h"

#define ONE_READ_WORDS ((int64_t)1 << 16)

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

/* Beyond ONE_READ_WORDS words (512 KiB, past the inner caches) the histograms of all
 * passes come from one read of the words, which saves a sweep of memory per pass; below
 * it each pass counts its own digit, which costs fewer instructions. A pass whose digit
 * is the same for every word is skipped (the order stays). The digit: the fewest passes of at most
 * MAX_DIGIT bits, or up to three passes more when their smaller count arrays save more
 * than the extra sweeps cost (few words: per pass, two sweeps over the words and two
 * over the counts). */
uint64_t *fm_radix_sort_packed(uint64_t *a, uint64_t *tmp, int64_t n, int low, int key_bits)
{
    enum { MAX_DIGIT = 11, MAX_PASSES = 9 };
    static_assert(MAX_PASSES >= (64 + MAX_DIGIT - 1) / MAX_DIGIT + 3, "room for every pass");
    if (n <= 0)
        return a;
    const int fewest = (key_bits + MAX_DIGIT - 1) / MAX_DIGIT;
    int passes = fewest;
    double best = -1;
    for (int p = fewest; p <= fewest + 3 && p <= key_bits; p++) {
        const int d = (key_bits + p - 1) / p;
        const double cost = (double)p * (12.0 * (double)n + 4.0 * (double)((int64_t)1 << d));
        if (best < 0 || cost < best) {
            best = cost;
            passes = p;
        }
    }
    const int digit = (key_bits + passes - 1) / passes;
    const int64_t buckets = (int64_t)1 << digit;
    const uint64_t mask = (uint64_t)buckets - 1;
    uint32_t count[MAX_PASSES << MAX_DIGIT];
    const int one_read = n > ONE_READ_WORDS;
    if (one_read) {
        memset(count, 0, (size_t)(passes * buckets) * sizeof *count); /* only the rows used */
        for (int64_t i = 0; i < n; i++) {
            const uint64_t k = a[i] >> low;
            for (int d = 0; d < passes; d++)
                count[d * buckets + (int64_t)((k >> (d * digit)) & mask)]++;
        }
    }
    for (int d = 0; d < passes; d++) {
        uint32_t *c = one_read ? count + d * buckets : count;
        const int shift = low + d * digit;
        if (!one_read) {
            memset(c, 0, (size_t)buckets * sizeof *c);
            for (int64_t i = 0; i < n; i++)
                c[(a[i] >> shift) & mask]++;
        }
        if (c[(a[0] >> shift) & mask] == (uint64_t)n)
            continue; /* one digit value: the order stays */
        uint32_t sum = 0;
        for (int64_t b = 0; b < buckets; b++) {
            const uint32_t x = c[b];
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
