/*
 * mesh.c -- storage of the tetrahedral mesh (see mesh.h).
 */
#define _DEFAULT_SOURCE /* madvise */
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "common.h"
#include "kernel/mesh.h"

/* Large arrays ask for transparent huge pages: the point location and the cavities touch
 * tets all over an array of hundreds of MB, and with 4 KiB pages nearly every such touch
 * also misses the TLB. Advice only: without it (or elsewhere than Linux) nothing changes. */
static void advise_huge(void *p, size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes < ((size_t)4 << 20))
        return;
    uintptr_t a = ((uintptr_t)p + 4095) & ~(uintptr_t)4095;
    uintptr_t e = ((uintptr_t)p + bytes) & ~(uintptr_t)4095;
    if (e > a)
        (void)madvise((void *)a, e - a, MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}

void *fm_big_realloc(void *old, size_t bytes)
{
    /* Huge pages cover only the 2 MiB-aligned part of an array: a fresh large one is
     * allocated 2 MiB-aligned (and its size rounded up: untouched pages cost nothing). */
    const size_t huge = (size_t)2 << 20;
    if (!old && bytes >= 2 * huge && bytes <= SIZE_MAX - huge) {
        void *p = aligned_alloc(huge, (bytes + huge - 1) / huge * huge);
        if (p) {
            advise_huge(p, bytes);
            return p;
        }
    }
    void *p = realloc(old, bytes ? bytes : 1);
    if (p)
        advise_huge(p, bytes);
    return p;
}

void *fm_big_malloc(size_t bytes) { return fm_big_realloc(NULL, bytes); }

static void *grow_array(void *old, size_t bytes) { return fm_big_realloc(old, bytes); }

/* The tets are kept 64-byte aligned inside m->tets_block, so that no 32-byte record
 * straddles two cache lines (malloc aligns to 16 only). realloc keeps the block's
 * contents at the same offset from its start; when the new block's alignment differs,
 * the records are moved. */
static fm_tet *grow_tets(fm_tetmesh *m, size_t count)
{
    size_t old_off = m->tets ? (size_t)((char *)m->tets - (char *)m->tets_block) : 0;
    size_t used = (size_t)m->slot_capacity * sizeof(fm_tet);
    char *b = grow_array(m->tets_block, count * sizeof(fm_tet) + 64);
    if (!b)
        return NULL;
    size_t off = (64 - ((uintptr_t)b & 63)) & 63;
    if (off != old_off && used)
        memmove(b + off, b + old_off, used);
    m->tets_block = b;
    return (fm_tet *)(void *)(b + off);
}

void fm_tetmesh_init(fm_tetmesh *m)
{
    memset(m, 0, sizeof *m);
    m->free_head = FM_NOREF;
    m->threads = 1;
    fm_predicates_init(&m->pred);
}

void fm_tetmesh_clear(fm_tetmesh *m)
{
    free(m->xyz);
    free(m->vertex_tet);
    free(m->vertex_id);
    free(m->tets_block);
    free(m->tet_mark);
    fm_predicates_clear(&m->pred);
    fm_tetmesh_init(m);
}

void *fm_tetmesh_tets_block(fm_tetmesh *m) { return m->tets_block; }

void *fm_tetmesh_detach_tets(fm_tetmesh *m)
{
    void *block = m->tets_block;
    m->tets_block = NULL;
    fm_tetmesh_release_tets(m);
    return block;
}

void fm_tetmesh_release_tets(fm_tetmesh *m)
{
    free(m->tets_block);
    free(m->tet_mark);
    free(m->vertex_tet);
    m->tets_block = NULL;
    m->tets = NULL;
    m->tet_mark = NULL;
    m->vertex_tet = NULL;
    m->num_slots = m->slot_capacity = 0;
    m->free_head = FM_NOREF;
    m->num_free = 0;
}

static uint64_t bytes_in_use(int64_t vcap, int64_t tcap)
{
    return (uint64_t)vcap * (3 * sizeof(double) + sizeof(uint32_t)) +
           (uint64_t)tcap * (sizeof(fm_tet) + 1);
}

fm_status fm_tetmesh_reserve(fm_tetmesh *m, int64_t vertices, int64_t tets, fm_error *error)
{
    if (tets > (int64_t)FM_MAX_TETS)
        return fm_fail(error, FM_ERR_MEMORY_LIMIT, -1, -1, -1, -1, -1,
                       "the mesh would need %lld tets; at most %lld are supported",
                       (long long)tets, (long long)FM_MAX_TETS);
    int64_t vcap = vertices > m->vertex_capacity ? vertices : m->vertex_capacity;
    int64_t tcap = tets > (int64_t)m->slot_capacity ? tets : (int64_t)m->slot_capacity;
    if (m->memory_limit && bytes_in_use(vcap, tcap) > m->memory_limit)
        return fm_fail(error, FM_ERR_MEMORY_LIMIT, -1, -1, -1, -1, -1,
                       "the mesh of %lld vertices and %lld tets needs %.3g MB, more than the "
                       "memory limit of %.3g MB",
                       (long long)vcap, (long long)tcap, bytes_in_use(vcap, tcap) / 1e6,
                       m->memory_limit / 1e6);
    if (vcap > m->vertex_capacity) {
        double *x = grow_array(m->xyz, (size_t)vcap * 3 * sizeof *x);
        if (!x)
            goto oom;
        m->xyz = x;
        uint32_t *h = grow_array(m->vertex_tet, (size_t)vcap * sizeof *h);
        if (!h)
            goto oom;
        m->vertex_tet = h;
        m->vertex_capacity = vcap;
    }
    if (tcap > (int64_t)m->slot_capacity) {
        fm_tet *t = grow_tets(m, (size_t)tcap);
        if (!t)
            goto oom;
        m->tets = t;
        uint8_t *mk = grow_array(m->tet_mark, (size_t)tcap);
        if (!mk)
            goto oom;
        memset(mk + m->slot_capacity, 0, (size_t)tcap - m->slot_capacity);
        m->tet_mark = mk;
        m->slot_capacity = (uint32_t)tcap;
    }
    return FM_OK;
oom:
    return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                   "out of memory growing the mesh to %lld vertices and %lld tets",
                   (long long)vcap, (long long)tcap);
}

fm_status fm_tetmesh_add_vertex(fm_tetmesh *m, const double xyz[3], int64_t *index,
                                fm_error *error)
{
    if (m->num_vertices == m->vertex_capacity) {
        int64_t grow = m->vertex_capacity + m->vertex_capacity / 2 + 16;
        fm_status s = fm_tetmesh_reserve(m, grow, m->slot_capacity, error);
        if (s != FM_OK)
            return s;
    }
    int64_t v = m->num_vertices++;
    memcpy(&m->xyz[3 * v], xyz, 3 * sizeof(double));
    m->vertex_tet[v] = FM_NOREF;
    *index = v;
    return FM_OK;
}

fm_status fm_tetmesh_new_tet(fm_tetmesh *m, uint32_t *tet, fm_error *error)
{
    uint32_t t;
    if (m->free_head != FM_NOREF) {
        t = m->free_head;
        m->free_head = m->tets[t].n[0];
        m->num_free--;
    } else {
        if (m->num_slots == m->slot_capacity) {
            int64_t grow = (int64_t)m->slot_capacity + m->slot_capacity / 2 + 64;
            if (grow > (int64_t)FM_MAX_TETS)
                grow = FM_MAX_TETS;
            if (grow <= (int64_t)m->slot_capacity)
                return fm_fail(error, FM_ERR_MEMORY_LIMIT, -1, -1, -1, -1, -1,
                               "the mesh reached the maximum of %lld tets",
                               (long long)FM_MAX_TETS);
            fm_status s = fm_tetmesh_reserve(m, m->vertex_capacity, grow, error);
            if (s != FM_OK)
                return s;
        }
        t = m->num_slots++;
    }
    m->tet_mark[t] = 0;
    *tet = t;
    return FM_OK;
}

void fm_tetmesh_free_tet(fm_tetmesh *m, uint32_t t)
{
    m->tets[t].v[0] = FM_VDEAD;
    m->tets[t].n[0] = m->free_head;
    m->free_head = t;
    m->num_free++;
}

void fm_tetmesh_rebuild_hints(fm_tetmesh *m)
{
    if (!m->vertex_tet)
        return;
    for (int64_t v = 0; v < m->num_vertices; v++)
        m->vertex_tet[v] = FM_NOREF;
    for (uint32_t t = 0; t < m->num_slots; t++) {
        if (fm_tet_is_dead(m, t))
            continue;
        for (int i = 0; i < 4; i++)
            if (m->tets[t].v[i] >= 0)
                m->vertex_tet[m->tets[t].v[i]] = t;
    }
}

int64_t fm_tetmesh_count_finite(const fm_tetmesh *m)
{
    int64_t n = 0;
    for (uint32_t t = 0; t < m->num_slots; t++)
        if (!fm_tet_is_dead(m, t) && !fm_tet_is_infinite(m, t))
            n++;
    return n;
}

/* The compaction's map from old slots to new indices, as a rank structure instead of an
 * array of 4 bytes a slot: a bit per slot (kept: live and finite) and per 64-slot word
 * the number of kept slots before it, 12 bytes per 64 slots. It stays in cache while the
 * neighbour references are translated, and it fits in the mark array (1 byte a slot),
 * whose pages are already mapped: a fresh map array would cost its page faults. */
typedef struct slot_rank {
    uint64_t *bits;
    uint32_t *before;
} slot_rank;

static inline uint32_t rank_of(const slot_rank *r, uint32_t t)
{
    const uint64_t w = r->bits[t >> 6], bit = (uint64_t)1 << (t & 63);
    if (!(w & bit))
        return FM_NOREF;
    return r->before[t >> 6] + (uint32_t)__builtin_popcountll(w & (bit - 1));
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) &&  \
    !defined(__SANITIZE_ADDRESS__)
#define FM_POPCNT_CLONES __attribute__((target_clones("popcnt", "default")))
#else
#define FM_POPCNT_CLONES
#endif

FM_POPCNT_CLONES fm_status fm_tetmesh_compact_finite(fm_tetmesh *m, fm_error *error)
{
    const uint32_t slots = m->num_slots;
    const size_t words = (size_t)slots / 64 + 1;
    const size_t need = words * (sizeof(uint64_t) + sizeof(uint32_t));
    void *owned = NULL, *scratch;
    if (m->tet_mark && (size_t)m->slot_capacity >= need &&
        ((uintptr_t)m->tet_mark & (sizeof(uint64_t) - 1)) == 0) {
        scratch = m->tet_mark;
    } else {
        owned = malloc(need);
        if (!owned)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                           "out of memory compacting %u tets", slots);
        scratch = owned;
    }
    slot_rank rank = {scratch, (uint32_t *)(void *)((uint64_t *)scratch + words)};
    fm_tet *const tets = m->tets;
    uint32_t n = 0;
    for (size_t w = 0; w < words; w++) {
        uint64_t bits = 0;
        const uint32_t end = (uint32_t)(w * 64 + 64 < slots ? w * 64 + 64 : slots);
        for (uint32_t t = (uint32_t)(w * 64); t < end; t++) {
            const int32_t *v = tets[t].v;
            /* FM_VINF and FM_VDEAD are the only negative entries: dropped */
            if ((v[0] | v[1] | v[2] | v[3]) >= 0)
                bits |= (uint64_t)1 << (t & 63);
        }
        rank.bits[w] = bits;
        rank.before[w] = n;
        n += (uint32_t)__builtin_popcountll(bits);
    }
    /* New indices never exceed old ones, so moving forward in slot order is safe. */
    for (uint32_t t = 0, nt = 0; t < slots; t++) {
        if (!(rank.bits[t >> 6] >> (t & 63) & 1))
            continue;
        fm_tet rec = tets[t];
        for (int i = 0; i < 4; i++) {
            const fm_ref r = rec.n[i];
            const uint32_t other = rank_of(&rank, fm_ref_tet(r));
            rec.n[i] = other == FM_NOREF ? FM_NOREF : fm_make_ref(other, fm_ref_face(r));
        }
        tets[nt++] = rec;
    }
    if (m->vertex_tet)
        for (int64_t v = 0; v < m->num_vertices; v++) {
            uint32_t h = m->vertex_tet[v];
            m->vertex_tet[v] = h < slots ? rank_of(&rank, h) : FM_NOREF;
        }
    if (owned)
        free(owned);
    else
        memset(scratch, 0, need); /* the marks are 0 outside of an operation */
    m->num_slots = n;
    m->free_head = FM_NOREF;
    m->num_free = 0;
    return FM_OK;
}
