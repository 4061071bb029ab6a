/*
 * radix.h -- stable LSD radix sorts of 64-bit keys.
 */
#ifndef FM_RADIX_H
#define FM_RADIX_H

#include <stdint.h>

/* Sorts the words a[0..n) by their bits [low, low + key_bits) (1 <= key_bits, low +
 * key_bits <= 64), stably, so the low bits (and any bits above the key, which must be
 * the same in every word or are sorted along as part of the top digit) travel with
 * their key: a word can carry its payload, e.g. an index below the key, which leaves
 * equal keys in index order. tmp holds n words; the passes alternate between a and tmp.
 * Returns the array holding the result (a or tmp). n < 2^32. */
uint64_t *fm_radix_sort_packed(uint64_t *a, uint64_t *tmp, int64_t n, int low, int key_bits);

/* Sorts the pairs (key[i], val[i]) by the low key_bits bits of key, stably, for keys too
 * long to carry the value in the same word; the result is in key and val, key_tmp and
 * val_tmp hold n entries each. */
void fm_radix_sort_pairs(uint64_t *key, int32_t *val, uint64_t *key_tmp, int32_t *val_tmp,
                         int64_t n, int key_bits);

#endif
