/*
 * lattice_adaptive.c -- the adaptive lattice's candidates (see lattice.h): the corners and
 * centres of the leaves of the graded octree (lattice_octree.c), listed per plane K and
 * produced one plane at a time, a point shared by leaves of several sizes taking the
 * smallest one's spacing.
 */
#include "kernel/radix.h"
#include "model/lattice_internal.h"

/* The low bits of a sort key hold the log2 of its leaf size (at most LATTICE_MAX_DEPTH + 1
 * < 32), the (J, I) fields (key_packing) are above them, so the sort carries the level
 * along with its key. */
#define KEY_LEVEL_BITS 5

static int bits_for(int64_t range)
{
    int b = 1;
    while (((int64_t)1 << b) <= range)
        b++;
    return b;
}

static int32_t log2_size(int32_t size)
{
    return (int32_t)__builtin_ctz((unsigned)size);
}

/* The leaf cl is one of eight siblings forming a block: cl is the first child, all eight
 * are leaves, and the parent is within the box's index range. */
static int is_block(const cand_source *src, int64_t id)
{
    const cell *cl = &src->t.v[id];
    if (cl->parent < 0 || id != src->t.v[cl->parent].child)
        return 0;
    const cell *P = &src->t.v[cl->parent];
    for (int a = 0; a < 3; a++)
        if (!(P->lo[a] >= src->blo[a] && P->lo[a] + P->size <= src->bhi[a]))
            return 0;
    for (int k = 1; k < 8; k++)
        if (src->t.v[id + k].child >= 0)
            return 0;
    return 1;
}

/* Per axis of leaf cl: bit q of ok[a] when its q-th coordinate (q = 0 low side, 1 high
 * side, 2 centre) is within the box's index range. */
static void leaf_ok(const cand_source *src, const cell *cl, unsigned ok[3])
{
    for (int a = 0; a < 3; a++) {
        const int32_t lo = cl->lo[a], hi = cl->lo[a] + cl->size;
        if (lo >= src->blo[a] && hi <= src->bhi[a]) {
            ok[a] = 7u; /* the common case: the leaf within the range */
            continue;
        }
        const int32_t at[3] = {lo, hi, lo + cl->size / 2};
        ok[a] = 0;
        for (int q = 0; q < 3; q++)
            ok[a] |= (unsigned)(at[q] >= src->blo[a] && at[q] <= src->bhi[a]) << q;
    }
}

/* What leaf id puts on the planes: ENTRY_BLOCK when it is the first of a block of 8
 * sibling leaves (27 corners and 8 centres on the planes P.lo + {0, 1/4, 1/2, 3/4, 1} P.size
 * of their parent P), else bit q for each of its planes lo, lo + size, lo + size / 2
 * (q = 0, 1, 2) holding some of its points within the box's index range. */
#define ENTRY_BLOCK 0x80u
static unsigned entry_code(const cand_source *src, int64_t id)
{
    if (is_block(src, id))
        return ENTRY_BLOCK;
    unsigned ok[3];
    leaf_ok(src, &src->t.v[id], ok);
    unsigned code = 0;
    for (int q = 0; q < 3; q++) {
        const unsigned mx = q == 2 ? (ok[0] >> 2) & 1u : ok[0] & 3u;
        const unsigned my = q == 2 ? (ok[1] >> 2) & 1u : ok[1] & 3u;
        code |= (unsigned)(((ok[2] >> q) & 1u) && mx && my) << q;
    }
    return code;
}

/* Builds the graded octree and lists its leaves per plane into *out. */
fm_status fm_lattice_adaptive_source(lattice_ctx *c, cand_source *out, fm_lattice_points *pts,
                                 fm_error *e)
{
    cand_source *src = out;
    src->adaptive = 1;
    int32_t root_half = 0;
    fm_status s = fm_lattice_graded_octree(c, &src->t, &root_half, e);
    if (s != FM_OK)
        return s;
    const cell_tree *tp = &src->t;
    const cell_tree *t = tp;
    int64_t leaves = 0;
    for (int64_t id = 0; id < t->n; id++)
        leaves += t->v[id].child < 0;
    c->leaves = leaves;
    if (c->par->keep_cells) {
        pts->cells = malloc((size_t)(4 * leaves + 1) * sizeof *pts->cells);
        if (!pts->cells)
            return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        int64_t nl = 0;
        for (int64_t id = 0; id < t->n; id++) {
            const cell *cl = &t->v[id];
            if (cl->child >= 0)
                continue;
            double lo[3], hi[3];
            cell_box(c, cl, lo, hi);
            memcpy(pts->cells + 4 * nl, lo, sizeof lo);
            pts->cells[4 * nl++ + 3] = c->unit * (double)cl->size;
        }
        pts->num_cells = nl;
    }
    bbox_index_range(c, 2 * root_half, src->blo, src->bhi);
    memcpy(src->kp.lo, src->blo, sizeof src->blo);
    src->kp.wi = bits_for(((int64_t)src->bhi[0] - src->blo[0]) / 2);
    src->kp.wj = bits_for(((int64_t)src->bhi[1] - src->blo[1]) / 2);
    src->jlo = src->blo[1];
    src->jhi = src->bhi[1];
    const int64_t planes = src->blo[2] <= src->bhi[2] ? (int64_t)src->bhi[2] - src->blo[2] + 1 : 0;
    src->kbegin = src->k = 0;
    src->kend = planes;
    /* per plane: its entries (counted into start[plane + 1]) and its keys */
    src->start = calloc((size_t)planes + 2, sizeof *src->start);
    int64_t *nkeys_of = calloc((size_t)planes + 1, sizeof *nkeys_of);
    if (!src->start || !nkeys_of) {
        free(nkeys_of);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    /* per leaf: its entry_code (0 for the other cells and a block's other leaves) */
    uint8_t *code = malloc((size_t)t->n);
    if (!code) {
        free(nkeys_of);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    int64_t entries = 0;
    for (int64_t id = 0; id < t->n; id++) {
        const cell *cl = &t->v[id];
        code[id] = 0;
        if (cl->child >= 0)
            continue;
        const unsigned cd = entry_code(src, id);
        code[id] = (uint8_t)cd;
        if (cd == ENTRY_BLOCK) {
            const int64_t z = (int64_t)t->v[cl->parent].lo[2] - src->blo[2];
            for (int q = 0; q < 5; q++) {
                src->start[z + q * (cl->size / 2) + 1]++;
                nkeys_of[z + q * (cl->size / 2)] += (q & 1) ? 4 : 9;
            }
            entries += 5;
            for (int k = 1; k < 8; k++)
                code[++id] = 0; /* the block's siblings come with it */
            continue;
        }
        const int64_t z[3] = {(int64_t)cl->lo[2] - src->blo[2],
                              (int64_t)cl->lo[2] + cl->size - src->blo[2],
                              (int64_t)cl->lo[2] + cl->size / 2 - src->blo[2]};
        for (int q = 0; q < 3; q++)
            if ((cd >> q) & 1u) {
                src->start[z[q] + 1]++;
                nkeys_of[z[q]] += q == 2 ? 1 : 4; /* at most */
                entries++;
            }
    }
    int64_t most = 0;
    src->bound = 0;
    for (int64_t k = 0; k < planes; k++) {
        most = nkeys_of[k] > most ? nkeys_of[k] : most;
        src->bound += nkeys_of[k];
        src->start[k + 1] += src->start[k];
    }
    free(nkeys_of);
    src->entry = malloc((size_t)(entries + 1) * sizeof *src->entry);
    src->keys = malloc((size_t)(2 * most + 1) * sizeof *src->keys);
    src->capkeys = most;
    if (!src->entry || !src->keys) {
        free(code);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    /* fill: start[plane] moves to the end of the plane's entries, then back */
    for (int64_t id = 0; id < t->n; id++) {
        const unsigned cd = code[id];
        if (cd == 0)
            continue;
        const cell *cl = &t->v[id];
        if (cd == ENTRY_BLOCK) {
            const int64_t z = (int64_t)t->v[cl->parent].lo[2] - src->blo[2];
            for (int q = 0; q < 5; q++)
                src->entry[src->start[z + q * (cl->size / 2)]++] = -1 - (int32_t)id;
            continue;
        }
        const int64_t z[3] = {(int64_t)cl->lo[2] - src->blo[2],
                              (int64_t)cl->lo[2] + cl->size - src->blo[2],
                              (int64_t)cl->lo[2] + cl->size / 2 - src->blo[2]};
        for (int q = 0; q < 3; q++)
            if ((cd >> q) & 1u)
                src->entry[src->start[z[q]]++] = (int32_t)id;
    }
    free(code);
    for (int64_t k = planes; k > 0; k--)
        src->start[k] = src->start[k - 1];
    src->start[0] = 0;
    return FM_OK;
}

static uint64_t pack_ji(const key_packing *kp, int32_t i, int32_t j)
{
    return (((uint64_t)(j - kp->lo[1]) >> 1 << kp->wi) | ((uint64_t)(i - kp->lo[0]) >> 1))
           << KEY_LEVEL_BITS;
}

/* The candidates of adaptive plane index k (K = blo[2] + k) into out. */
void fm_lattice_adaptive_plane(const lattice_ctx *c, cand_source *src, int64_t k, cand_buf *out)
{
    const cell *v = src->t.v;
    const key_packing *kp = &src->kp;
    const int32_t K = src->blo[2] + (int32_t)k;
    uint64_t *keys = src->keys;
    int64_t nk = 0;
    for (int64_t at = src->start[k]; at < src->start[k + 1]; at++) {
        const int32_t ent = src->entry[at];
        if (ent < 0) {
            /* a block of 8 sibling leaves of size s: 9 corners on the planes P.lo + {0, s,
             * 2s}, 4 centres on P.lo + {s/2, 3s/2}; the size is even, so the halved fields
             * move by half of it */
            const cell *cl = &v[-1 - (int64_t)ent];
            const cell *P = &v[cl->parent];
            const int32_t sz = cl->size;
            const uint64_t di = (uint64_t)(sz / 2) << KEY_LEVEL_BITS, dj = di << kp->wi;
            const uint64_t level = (uint64_t)log2_size(sz);
            if ((K - P->lo[2]) % sz == 0) {
                const uint64_t base = pack_ji(kp, P->lo[0], P->lo[1]);
                for (uint64_t y = 0; y < 3; y++)
                    for (uint64_t x = 0; x < 3; x++) {
                        keys[nk++] = (base + y * dj + x * di) | level;
                    }
            } else {
                const uint64_t base = pack_ji(kp, cl->lo[0] + sz / 2, cl->lo[1] + sz / 2);
                for (uint64_t y = 0; y < 2; y++)
                    for (uint64_t x = 0; x < 2; x++) {
                        keys[nk++] = (base + y * dj + x * di) | level;
                    }
            }
            continue;
        }
        const cell *cl = &v[ent];
        const uint64_t level = (uint64_t)log2_size(cl->size);
        unsigned ok[3];
        leaf_ok(src, cl, ok);
        if (K == cl->lo[2] + cl->size / 2) {
            keys[nk++] = (pack_ji(kp, cl->lo[0] + cl->size / 2, cl->lo[1] + cl->size / 2)) | level;
            continue;
        }
        for (int q = 0; q < 4; q++) {
            const int qx = q & 1, qy = q >> 1;
            if (!((ok[0] >> qx) & (ok[1] >> qy) & 1u))
                continue;
            keys[nk++] = (pack_ji(kp, cl->lo[0] + qx * cl->size, cl->lo[1] + qy * cl->size)) | level;
        }
    }
    const uint64_t *sorted = fm_radix_sort_packed(keys, keys + src->capkeys, nk, KEY_LEVEL_BITS,
                                                  kp->wi + kp->wj);
    out->n = 0; /* its capacity is at least the bound of one plane (source_plane) */
    const uint32_t parity = (uint32_t)K & 1u; /* that of all three coordinates */
    const int32_t pj = (int32_t)((parity ^ (uint32_t)kp->lo[1]) & 1u);
    const int32_t pi = (int32_t)((parity ^ (uint32_t)kp->lo[0]) & 1u);
    const uint64_t imask = ((uint64_t)1 << kp->wi) - 1;
    const uint64_t lmask = ((uint64_t)1 << KEY_LEVEL_BITS) - 1;
    for (int64_t i = 0; i < nk;) {
        /* a point shared by several leaves takes the smallest one's spacing */
        const uint64_t ji = sorted[i] >> KEY_LEVEL_BITS;
        uint64_t lv = sorted[i] & lmask;
        int64_t j = i + 1;
        for (; j < nk && sorted[j] >> KEY_LEVEL_BITS == ji; j++)
            lv = (sorted[j] & lmask) < lv ? sorted[j] & lmask : lv;
        candidate *cd = &out->v[out->n++];
        cd->ijk[0] = kp->lo[0] + (int32_t)(2 * (ji & imask)) + pi;
        cd->ijk[1] = kp->lo[1] + (int32_t)(2 * (ji >> kp->wi)) + pj;
        cd->ijk[2] = K;
        cd->s = c->unit * (double)((int32_t)1 << (int)lv) / c->cell_scale;
        i = j;
    }
}
