/*
 * working_mesh.c -- the working mesh of the improvement (improve_mesh.h): the
 * constrained-triangle set, walls, qualities, vertex stars, change tracking and cavity
 * replacement. The operators (flip.c, insert.c, peel.c, smooth.c) and the statistics
 * (stats.c) work through these; none of them calls the schedule (schedule.c).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "improve/improve_mesh.h"
#include "kernel/tet.h"

static int64_t table_size(int64_t n)
{
    int64_t s = 16;
    while (s < 2 * n)
        s <<= 1;
    return s;
}

/* Keys of the constrained set: an empty slot ends a probe, a deleted one does not. */
#define KEY_EMPTY (-1)
#define KEY_DELETED (-2)

int64_t fm_im_constrained_slot(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c)
{
    if (!m->ckey)
        return -1;
    int64_t k[3] = {a, b, c};
    fm_sort3(k);
    for (uint64_t s = fm_triple_hash(k) & (uint64_t)m->cmask;; s = (s + 1) & (uint64_t)m->cmask) {
        const int64_t *e = &m->ckey[3 * s];
        if (e[0] == KEY_EMPTY)
            return -1;
        if (e[0] == k[0] && e[1] == k[1] && e[2] == k[2])
            return (int64_t)s;
    }
}

/* Puts the sorted triple k with its input and origin into the table (which has room). */
static void constrained_put(fm_im_mesh *m, const int64_t k[3], int64_t input, int64_t origin)
{
    for (uint64_t s = fm_triple_hash(k) & (uint64_t)m->cmask;; s = (s + 1) & (uint64_t)m->cmask) {
        int64_t *e = &m->ckey[3 * s];
        if (e[0] < 0) {
            m->cused += e[0] == KEY_EMPTY;
            e[0] = k[0];
            e[1] = k[1];
            e[2] = k[2];
            m->cinput[s] = input;
            m->corigin[s] = origin;
            return;
        }
    }
}

/* The table rebuilt at the size for its live entries plus room for `more`, dropping the
 * deleted slots; 0 when out of memory or over the limit. */
static int constrained_rehash(fm_im_mesh *m, int64_t more)
{
    int64_t live = 0;
    for (int64_t s = 0; s <= m->cmask; s++)
        live += m->ckey[3 * s] >= 0;
    const int64_t size = table_size(2 * (live + more));
    int64_t *key = malloc((size_t)size * 3 * sizeof *key);
    int64_t *input = malloc((size_t)size * sizeof *input);
    int64_t *origin = malloc((size_t)size * sizeof *origin);
    const uint64_t growth =
        size > m->cmask + 1 ? (uint64_t)(size - m->cmask - 1) * 5 * sizeof(int64_t) : 0;
    if (!key || !input || !origin ||
        (m->memory_limit && fm_im_bytes(m, m->vcap, m->scap) + growth > m->memory_limit)) {
        m->limit_hit |= key && input && origin;
        free(key);
        free(input);
        free(origin);
        return 0;
    }
    int64_t *old_key = m->ckey, *old_input = m->cinput, *old_origin = m->corigin;
    const int64_t old_size = m->cmask + 1;
    m->ckey = key;
    m->cinput = input;
    m->corigin = origin;
    m->cmask = size - 1;
    m->cused = 0;
    for (int64_t s = 0; s < 3 * size; s++)
        key[s] = KEY_EMPTY;
    for (int64_t s = 0; s < old_size; s++)
        if (old_key[3 * s] >= 0)
            constrained_put(m, &old_key[3 * s], old_input[s], old_origin[s]);
    free(old_key);
    free(old_input);
    free(old_origin);
    return 1;
}

int fm_im_constrained_add(fm_im_mesh *m, int64_t a, int64_t b, int64_t c, int64_t input,
                          int64_t origin)
{
    if (!m->ckey || 2 * (m->cused + 1) > m->cmask + 1)
        if (!m->ckey || !constrained_rehash(m, 1))
            return 0;
    int64_t k[3] = {a, b, c};
    fm_sort3(k);
    constrained_put(m, k, input, origin);
    return 1;
}

void fm_im_constrained_remove(fm_im_mesh *m, int64_t a, int64_t b, int64_t c)
{
    const int64_t s = fm_im_constrained_slot(m, a, b, c);
    if (s >= 0)
        m->ckey[3 * s] = KEY_DELETED;
}

int64_t fm_im_constrained_origin(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c)
{
    const int64_t s = fm_im_constrained_slot(m, a, b, c);
    return s < 0 ? -1 : m->corigin[s];
}

int fm_im_is_constrained(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c)
{
    return fm_im_constrained_slot(m, a, b, c) >= 0;
}

int64_t fm_im_constrained_input(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c)
{
    const int64_t s = fm_im_constrained_slot(m, a, b, c);
    return s < 0 ? -1 : m->cinput[s];
}

int fm_im_is_wall(const fm_im_mesh *m, int64_t t, int f)
{
    const int64_t r = fm_im_nb(m, 4 * t + f);
    if (r < 0)
        return 1;
    if (m->reg[r >> 2] != m->reg[t])
        return 1;
    const int32_t *v = fm_im_tv(m, t);
    return fm_im_is_constrained(m, v[(f + 1) & 3], v[(f + 2) & 3], v[(f + 3) & 3]);
}

void fm_im_face_out(const fm_im_mesh *m, int64_t t, int f, int64_t out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = fm_im_tv(m, t)[fm_tet_out_face[f][i]];
}

double fm_im_quality(const fm_im_mesh *m, int64_t t)
{
    const double *p[4];
    for (int i = 0; i < 4; i++)
        p[i] = fm_im_x(m, fm_im_tv(m, t)[i]);
    return fm_tet_min_sine(p);
}

int fm_im_is_bad(const fm_im_mesh *m, int64_t t, double *min_deg, double *max_deg)
{
    const double *p[4];
    for (int i = 0; i < 4; i++)
        p[i] = fm_im_x(m, fm_im_tv(m, t)[i]);
    if (!min_deg && !max_deg)
        return fm_tet_is_bad_cos(p, m->cos_min, m->cos_max);
    double lo, hi;
    fm_tet_dihedral_range(p, &lo, &hi);
    if (min_deg)
        *min_deg = lo;
    if (max_deg)
        *max_deg = hi;
    return fm_dihedral_is_bad(lo, hi, m->bad_min, m->bad_max);
}

void fm_im_touch_tet(fm_im_mesh *m, int64_t t)
{
    for (int i = 0; i < 4; i++)
        m->changed[fm_im_tv(m, t)[i]] = m->clock;
    if (m->ndirty == m->dirty_cap) {
        const int64_t cap = m->dirty_cap ? 2 * m->dirty_cap : 1024;
        int64_t *d = realloc(m->dirty, (size_t)cap * sizeof *d);
        if (!d) {
            m->dirty_lost = 1;
            m->ndirty = 0;
            return;
        }
        m->dirty = d;
        m->dirty_cap = cap;
    }
    m->dirty[m->ndirty++] = t;
}

/* Grows one per-vertex array to cap elements of size bytes; 0 when out of memory. */
static int grow_array(void **a, size_t size, int64_t old, int64_t cap)
{
    void *b = realloc(*a, (size_t)cap * size);
    if (!b)
        return 0;
    memset((char *)b + (size_t)old * size, 0, (size_t)(cap - old) * size);
    *a = b;
    return 1;
}

/* Bytes of the kernel mesh and of the improvement's per-vertex and per-slot arrays and
 * constrained-triangle set, at these capacities. */
uint64_t fm_im_bytes(const fm_im_mesh *m, int64_t vcap, int64_t tcap)
{
    const uint64_t per_vertex = 3 * sizeof(double) + sizeof(uint32_t) + /* kernel */
                                3 + sizeof(uint32_t) + 6 * sizeof(double) + 2 * sizeof(int64_t) +
                                2 * sizeof(uint64_t);
    const uint64_t per_slot = sizeof(fm_tet) + 1 + /* kernel */
                              sizeof(int32_t) + sizeof(uint32_t) + sizeof(uint64_t);
    const uint64_t set = m->ckey ? (uint64_t)(m->cmask + 1) * 5 * sizeof(int64_t) : 0;
    return (uint64_t)vcap * per_vertex + (uint64_t)tcap * per_slot + set;
}

/* Whether growing to these capacities stays within the memory limit; records a refusal
 * in m->limit_hit. */
static int within_limit(fm_im_mesh *m, int64_t vcap, int64_t tcap)
{
    if (m->memory_limit && fm_im_bytes(m, vcap, tcap) > m->memory_limit) {
        m->limit_hit = 1;
        return 0;
    }
    return 1;
}

int fm_im_grow_vertices(fm_im_mesh *m, int64_t cap)
{
    const int64_t old = m->vcap;
    if (cap <= old)
        return 1;
    if (!grow_array((void **)&m->kind, 1, old, cap) ||
        !grow_array((void **)&m->mode, 1, old, cap) ||
        !grow_array((void **)&m->removed, 1, old, cap) ||
        !grow_array((void **)&m->vmark, sizeof *m->vmark, old, cap) ||
        !grow_array((void **)&m->geom, 6 * sizeof *m->geom, old, cap) ||
        !grow_array((void **)&m->vtet, sizeof *m->vtet, old, cap) ||
        !grow_array((void **)&m->owner, sizeof *m->owner, old, cap) ||
        !grow_array((void **)&m->changed, sizeof *m->changed, old, cap) ||
        !grow_array((void **)&m->smooth_tried, sizeof *m->smooth_tried, old, cap))
        return 0;
    m->vcap = cap;
    return 1;
}

int fm_im_grow_slots(fm_im_mesh *m, int64_t cap)
{
    const int64_t old = m->scap;
    if (cap <= old)
        return 1;
    if (!grow_array((void **)&m->reg, sizeof *m->reg, old, cap) ||
        !grow_array((void **)&m->stamp, sizeof *m->stamp, old, cap) ||
        !grow_array((void **)&m->tried, sizeof *m->tried, old, cap))
        return 0;
    m->scap = cap;
    return 1;
}

int64_t fm_im_add_vertex(fm_im_mesh *m, const double *x, uint8_t kind)
{
    if (m->nv >= INT32_MAX)
        return -1;
    if (m->nv == m->vcap) {
        const int64_t cap = m->vcap + m->vcap / 2 + 64;
        if (!within_limit(m, cap, m->scap) || !fm_im_grow_vertices(m, cap))
            return -1;
    }
    int64_t v;
    fm_error e;
    if (fm_tetmesh_add_vertex(m->k, x, &v, &e) != FM_OK) {
        m->limit_hit |= e.status == FM_ERR_MEMORY_LIMIT;
        return -1;
    }
    m->nv = m->k->num_vertices;
    m->kind[v] = kind;
    m->mode[v] = FM_IM_FREE;
    m->removed[v] = 0;
    m->vtet[v] = -1;
    m->owner[v] = -1;
    m->changed[v] = m->clock;
    m->smooth_tried[v] = 0;
    return v;
}

void fm_im_pop_vertex(fm_im_mesh *m)
{
    if (m->nv > 0 && m->vtet[m->nv - 1] < 0) {
        m->nv--;
        m->k->num_vertices--;
    }
}

/* ---------------------------------------------------------------- stars */
uint32_t fm_im_next_stamp(fm_im_mesh *m)
{
    if (++m->stamp_now == 0) {
        memset(m->stamp, 0, (size_t)m->scap * sizeof *m->stamp);
        m->stamp_now = 1;
    }
    return m->stamp_now;
}

static int push_star(fm_im_mesh *m, int64_t *n, int64_t t)
{
    if (!fm_grow((void **)&m->star, &m->star_cap, *n + 1, sizeof *m->star))
        return 0;
    m->star[(*n)++] = t;
    return 1;
}

int64_t fm_im_vertex_star(fm_im_mesh *m, int64_t v)
{
    const int64_t t0 = m->vtet[v];
    if (t0 < 0 || !fm_im_live(m, t0))
        return 0;
    const uint32_t s = fm_im_next_stamp(m);
    int64_t n = 0;
    if (!push_star(m, &n, t0))
        return -1;
    m->stamp[t0] = s;
    for (int64_t q = 0; q < n; q++) {
        const int64_t t = m->star[q];
        for (int f = 0; f < 4; f++) {
            if (fm_im_tv(m, t)[f] == v)
                continue; /* the face opposite v does not contain it */
            const int64_t r = fm_im_nb(m, 4 * t + f);
            if (r < 0 || m->stamp[r >> 2] == s || m->reg[r >> 2] < 0)
                continue;
            m->stamp[r >> 2] = s;
            if (!push_star(m, &n, r >> 2))
                return -1;
        }
    }
    return n;
}

/* Adds t to the set of mask + 1 slots (-1 empty); 0 when it was there. */
static inline int set_add(int64_t *set, int64_t mask, int64_t t)
{
    for (uint64_t h = ((uint64_t)t * 0x9e3779b97f4a7c15ull >> 32) & (uint64_t)mask;;
         h = (h + 1) & (uint64_t)mask) {
        if (set[h] == t)
            return 0;
        if (set[h] < 0) {
            set[h] = t;
            return 1;
        }
    }
}

/* Sizes the visited set of s for room entries at most half full and fills it with the
 * first n tets of the list; 0 when out of memory. */
static int set_size(fm_im_star_scratch *s, int64_t room, int64_t n, int64_t *mask)
{
    int64_t size = 16;
    while (size < 2 * room)
        size *= 2;
    if (!fm_grow((void **)&s->set, &s->set_cap, size, sizeof *s->set))
        return 0;
    memset(s->set, 0xff, (size_t)size * sizeof *s->set);
    for (int64_t i = 0; i < n; i++)
        set_add(s->set, size - 1, s->tets[i]);
    *mask = size - 1;
    return 1;
}

int64_t fm_im_vertex_star_scratch(const fm_im_mesh *m, int64_t v, int64_t limit,
                                  fm_im_star_scratch *s)
{
    const int64_t t0 = m->vtet[v];
    if (t0 < 0 || !fm_im_live(m, t0))
        return 0;
    int64_t n = 0, mask;
    if (!fm_grow((void **)&s->tets, &s->cap, limit > 0 ? limit : 1, sizeof *s->tets) ||
        !set_size(s, limit > 0 ? limit : 16, 0, &mask))
        return -1;
    s->tets[n++] = t0;
    set_add(s->set, mask, t0);
    for (int64_t q = 0; q < n; q++) {
        const int64_t t = s->tets[q];
        for (int f = 0; f < 4; f++) {
            if (fm_im_tv(m, t)[f] == v)
                continue; /* the face opposite v does not contain it */
            const int64_t r = fm_im_nb(m, 4 * t + f);
            if (r < 0 || m->reg[r >> 2] < 0 || !set_add(s->set, mask, r >> 2))
                continue;
            if (n == limit)
                return limit + 1;
            if (n + 1 > s->cap && !fm_grow((void **)&s->tets, &s->cap, n + 1, sizeof *s->tets))
                return -1;
            s->tets[n++] = r >> 2;
            if (2 * n > mask + 1 && !set_size(s, 2 * n, n, &mask)) /* at most half full */
                return -1;
        }
    }
    return n;
}

void fm_im_star_scratch_clear(fm_im_star_scratch *s)
{
    free(s->tets);
    free(s->set);
    memset(s, 0, sizeof *s);
}

/* ---------------------------------------------------------------- replacement */
static int same_cycle(const int64_t *a, const int64_t *b)
{
    for (int r = 0; r < 3; r++)
        if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3])
            return 1;
    return 0;
}

static int reverse_cycle(const int64_t *a, const int64_t *b)
{
    const int64_t rb[3] = {b[0], b[2], b[1]};
    return same_cycle(a, rb);
}

static int same_set(const int64_t *a, const int64_t *b)
{
    int64_t x[3] = {a[0], a[1], a[2]}, y[3] = {b[0], b[1], b[2]};
    fm_sort3(x);
    fm_sort3(y);
    return x[0] == y[0] && x[1] == y[1] && x[2] == y[2];
}

/* A free slot of the kernel mesh (its free list first), with the per-slot arrays grown
 * to cover it; -1 when out of memory or over the limit. */
int64_t fm_im_new_slot(fm_im_mesh *m)
{
    if (m->k->free_head == FM_NOREF && m->k->num_slots == m->k->slot_capacity &&
        !within_limit(m, m->vcap, (int64_t)m->k->slot_capacity + m->k->slot_capacity / 2 + 64))
        return -1;
    uint32_t t;
    fm_error e;
    if (fm_tetmesh_new_tet(m->k, &t, &e) != FM_OK) {
        m->limit_hit |= e.status == FM_ERR_MEMORY_LIMIT;
        return -1;
    }
    if ((int64_t)t >= m->scap && !fm_im_grow_slots(m, (int64_t)m->k->slot_capacity)) {
        fm_tetmesh_free_tet(m->k, t);
        return -1;
    }
    return t;
}

typedef struct {
    int64_t v[3];   /* outward */
    int64_t across; /* the reference on the other side, -1 boundary */
    int used;
} outer_face;

int fm_im_replace(fm_im_mesh *m, const int64_t *old, int nold, const int64_t (*newv)[4],
                  int nnew, double must_exceed, int commit, double *new_min)
{
    if (nold < 1 || nold > FM_IM_MAX_OLD || nnew < 1 || nnew > FM_IM_MAX_NEW)
        return 0;
    outer_face outer[4 * FM_IM_MAX_OLD];
    int nouter = 0;
    const int32_t region = m->reg[old[0]];
    if (region < 0)
        return 0;
    for (int i = 0; i < nold; i++) {
        if (m->reg[old[i]] != region)
            return 0;
        for (int f = 0; f < 4; f++) {
            const int64_t r = fm_im_nb(m, 4 * old[i] + f);
            int inside = 0;
            for (int j = 0; j < nold && r >= 0; j++)
                inside |= (r >> 2) == old[j];
            /* A constrained face between two old tets would vanish with them: possible
             * where a wall has the same region on both sides (a dangling fault) and the
             * cavity reaches around its free edge. Its edges are safe then too: an input
             * edge inside the cavity has all its faces, walls among them, inside it. */
            if (inside && fm_im_is_wall(m, old[i], f))
                return 0;
            if (inside)
                continue;
            fm_im_face_out(m, old[i], f, outer[nouter].v);
            outer[nouter].across = r;
            outer[nouter].used = 0;
            nouter++;
        }
    }
    /* orient each new tet by a face it shares with the cavity boundary */
    int64_t nt[FM_IM_MAX_NEW][4];
    for (int k = 0; k < nnew; k++) {
        int found = 0;
        for (int o = 0; o < nouter && !found; o++) {
            int hits = 0, apex = -1;
            for (int i = 0; i < 4; i++) {
                const int64_t w = newv[k][i];
                const int in = w == outer[o].v[0] || w == outer[o].v[1] || w == outer[o].v[2];
                hits += in;
                if (!in)
                    apex = i;
            }
            if (hits != 3 || apex < 0)
                continue;
            /* (x, z, y, apex) is positive when apex lies inside, behind the outward face */
            nt[k][0] = outer[o].v[0];
            nt[k][1] = outer[o].v[2];
            nt[k][2] = outer[o].v[1];
            nt[k][3] = newv[k][apex];
            found = 1;
        }
        if (!found)
            return 0;
    }
    /* faces: each boundary face once with the same orientation, the rest in opposite pairs */
    int64_t link[FM_IM_MAX_NEW][4];  /* >= 0: index into outer; < -1: -(2 + new ref) */
    for (int k = 0; k < nnew; k++)
        for (int f = 0; f < 4; f++)
            link[k][f] = -1;
    for (int k = 0; k < nnew; k++)
        for (int f = 0; f < 4; f++) {
            if (link[k][f] != -1)
                continue;
            int64_t fv[3];
            for (int i = 0; i < 3; i++)
                fv[i] = nt[k][fm_tet_out_face[f][i]];
            int matched = 0;
            for (int o = 0; o < nouter && !matched; o++)
                if (same_set(fv, outer[o].v)) {
                    if (outer[o].used || !same_cycle(fv, outer[o].v))
                        return 0;
                    outer[o].used = 1;
                    link[k][f] = o;
                    matched = 1;
                }
            for (int k2 = k + 1; k2 < nnew && !matched; k2++)
                for (int f2 = 0; f2 < 4 && !matched; f2++) {
                    int64_t gv[3];
                    for (int i = 0; i < 3; i++)
                        gv[i] = nt[k2][fm_tet_out_face[f2][i]];
                    if (!same_set(fv, gv))
                        continue;
                    if (link[k2][f2] != -1 || !reverse_cycle(fv, gv))
                        return 0;
                    link[k][f] = -(2 + (4 * k2 + f2));
                    link[k2][f2] = -(2 + (4 * k + f));
                    matched = 1;
                }
            if (!matched)
                return 0;
        }
    for (int o = 0; o < nouter; o++)
        if (!outer[o].used)
            return 0;
    double worst = HUGE_VAL;
    for (int k = 0; k < nnew; k++) {
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = fm_im_x(m, nt[k][i]);
        if (fm_orient3d(&m->pred, p[0], p[1], p[2], p[3]) <= 0)
            return 0;
        const double q = fm_tet_min_sine(p);
        worst = q < worst ? q : worst;
    }
    if (new_min)
        *new_min = worst;
    if (!(worst > must_exceed))
        return 0;
    /* never more bad tets than before among those touched, none at all with keep_bad */
    int bad_old = 0, bad_new = 0;
    for (int i = 0; i < nold && m->keep_bad; i++)
        if (fm_im_is_bad(m, old[i], NULL, NULL))
            return 0;
    for (int i = 0; i < nold && !(worst > m->sine_safe); i++)
        bad_old += fm_im_is_bad(m, old[i], NULL, NULL);
    for (int k = 0; k < nnew && !(worst > m->sine_safe); k++) {
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = fm_im_x(m, nt[k][i]);
        bad_new += fm_tet_is_bad_cos(p, m->cos_min, m->cos_max);
    }
    if (bad_new > bad_old)
        return 0;
    if (!commit)
        return 1;
    /* allocate first (the only step that can fail), then free the old slots */
    int64_t id[FM_IM_MAX_NEW];
    for (int k = 0; k < nnew; k++) {
        id[k] = fm_im_new_slot(m);
        if (id[k] < 0) {
            for (int j = 0; j < k; j++) /* return the slots taken so far */
                fm_tetmesh_free_tet(m->k, (uint32_t)id[j]);
            return -1;
        }
        fm_im_tv(m, id[k])[0] = FM_VDEAD; /* not live until linked below */
    }
    for (int i = 0; i < nold; i++) {
        const int64_t t = old[i];
        for (int j = 0; j < 4; j++)
            if (m->vtet[fm_im_tv(m, t)[j]] == t)
                m->vtet[fm_im_tv(m, t)[j]] = -1;
        fm_tetmesh_free_tet(m->k, (uint32_t)t);
    }
    for (int k = 0; k < nnew; k++) {
        const int64_t t = id[k];
        m->tried[t] = 0;
        m->reg[t] = region;
        for (int i = 0; i < 4; i++) {
            fm_im_tv(m, t)[i] = nt[k][i];
            m->vtet[nt[k][i]] = t;
        }
    }
    for (int k = 0; k < nnew; k++)
        for (int f = 0; f < 4; f++) {
            const int64_t me = 4 * id[k] + f, l = link[k][f];
            if (l >= 0) {
                fm_im_set_nb(m, me, outer[l].across);
                if (outer[l].across >= 0)
                    fm_im_set_nb(m, outer[l].across, me);
            } else {
                const int64_t other = -(l + 2);
                fm_im_set_nb(m, me, 4 * id[other >> 2] + (other & 3));
            }
        }
    m->clock++;
    for (int k = 0; k < nnew; k++)
        fm_im_touch_tet(m, id[k]);
    /* a vertex of the cavity that no new tet uses keeps a hint through the outside */
    for (int o = 0; o < nouter; o++)
        for (int i = 0; i < 3; i++)
            if (m->vtet[outer[o].v[i]] < 0 && outer[o].across >= 0)
                m->vtet[outer[o].v[i]] = outer[o].across >> 2;
    m->live += nnew - nold;
    return 1;
}

fm_status fm_im_build_constrained(fm_im_mesh *m, const fm_improve_input *in, fm_error *error)
{
    if (in->num_triangles <= 0)
        return FM_OK;
    const int64_t size = table_size(in->num_triangles);
    m->ckey = malloc((size_t)size * 3 * sizeof *m->ckey);
    if (!m->ckey)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    m->cinput = malloc((size_t)size * sizeof *m->cinput);
    m->corigin = malloc((size_t)size * sizeof *m->corigin);
    if (!m->cinput || !m->corigin)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    m->cmask = size - 1;
    for (int64_t s = 0; s < 3 * size; s++)
        m->ckey[s] = -1;
    for (int64_t i = 0; i < in->num_triangles; i++) {
        int64_t k[3] = {in->triangles[3 * i], in->triangles[3 * i + 1], in->triangles[3 * i + 2]};
        fm_sort3(k);
        if (k[0] < 0 || k[2] >= m->nv || k[0] == k[1] || k[1] == k[2])
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                           "constrained triangle %lld (%lld, %lld, %lld) has a vertex out of "
                           "range or repeated", (long long)i, (long long)in->triangles[3 * i],
                           (long long)in->triangles[3 * i + 1],
                           (long long)in->triangles[3 * i + 2]);
        const int64_t input = in->triangle_input ? in->triangle_input[i] : FM_IM_INPUT_UNKNOWN;
        if (in->triangle_input && (input < 0 || input >= in->num_input_triangles))
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                           "constrained triangle %lld (%lld, %lld, %lld) names input triangle "
                           "%lld out of range [0, %lld)", (long long)i,
                           (long long)in->triangles[3 * i], (long long)in->triangles[3 * i + 1],
                           (long long)in->triangles[3 * i + 2], (long long)input,
                           (long long)in->num_input_triangles);
        for (uint64_t s = fm_triple_hash(k) & (uint64_t)m->cmask;; s = (s + 1) & (uint64_t)m->cmask) {
            int64_t *e = &m->ckey[3 * s];
            if (e[0] < 0) {
                e[0] = k[0];
                e[1] = k[1];
                e[2] = k[2];
                m->cinput[s] = input;
                m->corigin[s] = i;
                m->cused++;
                break;
            }
            if (e[0] == k[0] && e[1] == k[1] && e[2] == k[2]) {
                /* listed twice: it belongs to no single input triangle */
                if (m->cinput[s] != input)
                    m->cinput[s] = FM_IM_INPUT_UNKNOWN;
                break;
            }
        }
    }
    return FM_OK;
}

/* Every constrained triangle must be a face of the mesh. */
fm_status fm_im_check_constrained_present(const fm_im_mesh *m, const fm_improve_input *in,
                                          const uint8_t *seen, fm_error *error)
{
    if (!m->ckey)
        return FM_OK;
    for (int64_t i = 0; i < in->num_triangles; i++) {
        const int64_t *v = &in->triangles[3 * i];
        const int64_t slot = fm_im_constrained_slot(m, v[0], v[1], v[2]);
        if (slot < 0 || !seen[slot])
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                           "constrained triangle %lld (%lld, %lld, %lld) is not a face of the "
                           "mesh", (long long)i, (long long)v[0], (long long)v[1],
                           (long long)v[2]);
    }
    return FM_OK;
}
