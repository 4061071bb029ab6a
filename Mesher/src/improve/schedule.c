/*
 * schedule.c -- fm_improve: the working mesh (adjacency built from the tet array, the
 * constrained-triangle set, vertex stars, cavity replacement) and the schedule: smoothing
 * of every movable vertex, then passes over the bad tets trying smoothing, flip 3-2,
 * flip 4-4, flip 2-3 (and peel-off when allowed) until nothing helps or the budget is spent.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "improve/improve_mesh.h"

/* Face k of a tet in an order whose right-hand normal points out (see quality.c). */
static const int OUT_FACE[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

/* The first smoothing round visits the vertices of tets whose smallest sine is below this
 * (about 17.5 degrees, just above the 15 degrees that the default thresholds make safe):
 * it lifts the bad and near-bad tets and skips the bulk of a lattice mesh, whose
 * smoothing cost as much as the whole generation for no change in the bad tets
 * (measured: polyhedral_complex, elephant with the hexagonal lattice; 0.5 doubled the
 * improvement's instructions, 0 left the same zero bad tets). */
#define SMOOTH_WORTH 0.3

void fm_improve_input_default(fm_improve_input *in)
{
    memset(in, 0, sizeof *in);
    in->bad_min_dihedral = 10.0;
    in->bad_max_dihedral = 165.0;
    in->seconds_budget = 0.0;
    in->max_passes = 20;
    in->smooth = 1;
    in->flip = 1;
    in->insert = 1;
    in->smooth_worth = SMOOTH_WORTH;
    in->peel = 0;
}

void fm_improve_result_free(fm_improve_result *out)
{
    if (!out)
        return;
    free(out->xyz);
    free(out->kind);
    free(out->tets);
    free(out->regions);
    free(out->bad);
    free(out->forced);
    free(out->point_map);
    memset(out, 0, sizeof *out);
}

/* ---------------------------------------------------------------- triple hashing */
static void sort3(int64_t *v)
{
    int64_t t;
    if (v[0] > v[1]) { t = v[0]; v[0] = v[1]; v[1] = t; }
    if (v[1] > v[2]) { t = v[1]; v[1] = v[2]; v[2] = t; }
    if (v[0] > v[1]) { t = v[0]; v[0] = v[1]; v[1] = t; }
}

static uint64_t hash3(const int64_t *v)
{
    uint64_t h = (uint64_t)v[0] * 0x9E3779B97F4A7C15u;
    h ^= (uint64_t)v[1] + 0xC2B2AE3D27D4EB4Fu + (h << 6) + (h >> 2);
    h ^= (uint64_t)v[2] + 0x165667B19E3779F9u + (h << 6) + (h >> 2);
    h ^= h >> 31;
    return h * 0xBF58476D1CE4E5B9u;
}

static int64_t table_size(int64_t n)
{
    int64_t s = 16;
    while (s < 2 * n)
        s <<= 1;
    return s;
}

/* The slot of the constrained triangle (a, b, c) in m->ckey, -1 when it is not one. */
static int64_t constrained_slot(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c)
{
    if (!m->ckey)
        return -1;
    int64_t k[3] = {a, b, c};
    sort3(k);
    for (uint64_t s = hash3(k) & (uint64_t)m->cmask;; s = (s + 1) & (uint64_t)m->cmask) {
        const int64_t *e = &m->ckey[3 * s];
        if (e[0] < 0)
            return -1;
        if (e[0] == k[0] && e[1] == k[1] && e[2] == k[2])
            return (int64_t)s;
    }
}

int fm_im_is_constrained(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c)
{
    return constrained_slot(m, a, b, c) >= 0;
}

int64_t fm_im_constrained_input(const fm_im_mesh *m, int64_t a, int64_t b, int64_t c)
{
    const int64_t s = constrained_slot(m, a, b, c);
    return s < 0 ? -1 : m->cinput[s];
}

int fm_im_is_wall(const fm_im_mesh *m, int64_t t, int f)
{
    const int64_t r = m->tn[4 * t + f];
    if (r < 0)
        return 1;
    if (m->reg[r >> 2] != m->reg[t])
        return 1;
    const int32_t *v = &m->tv[4 * t];
    return fm_im_is_constrained(m, v[(f + 1) & 3], v[(f + 2) & 3], v[(f + 3) & 3]);
}

void fm_im_face_out(const fm_im_mesh *m, int64_t t, int f, int64_t out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = m->tv[4 * t + OUT_FACE[f][i]];
}

double fm_im_quality(const fm_im_mesh *m, int64_t t)
{
    const double *p[4];
    for (int i = 0; i < 4; i++)
        p[i] = &m->xyz[3 * m->tv[4 * t + i]];
    return fm_tet_min_sine(p);
}

int fm_im_is_bad(const fm_im_mesh *m, int64_t t, double *min_deg, double *max_deg)
{
    const double *p[4];
    for (int i = 0; i < 4; i++)
        p[i] = &m->xyz[3 * m->tv[4 * t + i]];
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
        m->changed[m->tv[4 * t + i]] = m->clock;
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

int64_t fm_im_add_vertex(fm_im_mesh *m, const double *x, uint8_t kind)
{
    if (m->nv >= INT32_MAX)
        return -1;
    if (m->nv == m->vcap) {
        const int64_t cap = m->vcap + m->vcap / 2 + 64, old = m->vcap;
        if (!grow_array((void **)&m->xyz, 3 * sizeof *m->xyz, old, cap) ||
            !grow_array((void **)&m->kind, 1, old, cap) ||
            !grow_array((void **)&m->mode, 1, old, cap) ||
            !grow_array((void **)&m->removed, 1, old, cap) ||
            !grow_array((void **)&m->vmark, sizeof *m->vmark, old, cap) ||
            !grow_array((void **)&m->geom, 6 * sizeof *m->geom, old, cap) ||
            !grow_array((void **)&m->vtet, sizeof *m->vtet, old, cap) ||
            !grow_array((void **)&m->changed, sizeof *m->changed, old, cap) ||
            !grow_array((void **)&m->smooth_tried, sizeof *m->smooth_tried, old, cap))
            return -1;
        m->vcap = cap;
    }
    const int64_t v = m->nv++;
    memcpy(&m->xyz[3 * v], x, 3 * sizeof *x);
    m->kind[v] = kind;
    m->mode[v] = FM_IM_FREE;
    m->removed[v] = 0;
    m->vtet[v] = -1;
    m->changed[v] = m->clock;
    m->smooth_tried[v] = 0;
    return v;
}

void fm_im_pop_vertex(fm_im_mesh *m)
{
    if (m->nv > 0 && m->vtet[m->nv - 1] < 0)
        m->nv--;
}

/* ---------------------------------------------------------------- stars */
uint32_t fm_im_next_stamp(fm_im_mesh *m)
{
    if (++m->stamp_now == 0) {
        memset(m->stamp, 0, (size_t)m->tcap * sizeof *m->stamp);
        m->stamp_now = 1;
    }
    return m->stamp_now;
}

static int push_star(fm_im_mesh *m, int64_t *n, int64_t t)
{
    if (*n == m->star_cap) {
        int64_t cap = m->star_cap ? 2 * m->star_cap : 64;
        int64_t *s = realloc(m->star, (size_t)cap * sizeof *s);
        if (!s)
            return 0;
        m->star = s;
        m->star_cap = cap;
    }
    m->star[(*n)++] = t;
    return 1;
}

int64_t fm_im_vertex_star(fm_im_mesh *m, int64_t v)
{
    const int64_t t0 = m->vtet[v];
    if (t0 < 0)
        return 0;
    const uint32_t s = fm_im_next_stamp(m);
    int64_t n = 0;
    if (!push_star(m, &n, t0))
        return -1;
    m->stamp[t0] = s;
    for (int64_t q = 0; q < n; q++) {
        const int64_t t = m->star[q];
        for (int f = 0; f < 4; f++) {
            if (m->tv[4 * t + f] == v)
                continue; /* the face opposite v does not contain it */
            const int64_t r = m->tn[4 * t + f];
            if (r < 0 || m->stamp[r >> 2] == s)
                continue;
            m->stamp[r >> 2] = s;
            if (!push_star(m, &n, r >> 2))
                return -1;
        }
    }
    return n;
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
    sort3(x);
    sort3(y);
    return x[0] == y[0] && x[1] == y[1] && x[2] == y[2];
}

static int64_t new_slot(fm_im_mesh *m)
{
    if (m->free_head >= 0) {
        const int64_t t = m->free_head;
        m->free_head = m->tn[4 * t];
        return t;
    }
    if (m->nt == m->tcap) {
        if (m->tcap >= FM_IM_MAX_SLOTS)
            return -1;
        int64_t cap = m->tcap + m->tcap / 2 + 16;
        cap = cap > FM_IM_MAX_SLOTS ? FM_IM_MAX_SLOTS : cap;
        int32_t *tv = realloc(m->tv, (size_t)cap * 4 * sizeof *tv);
        if (tv)
            m->tv = tv;
        int32_t *tn = realloc(m->tn, (size_t)cap * 4 * sizeof *tn);
        if (tn)
            m->tn = tn;
        int32_t *reg = realloc(m->reg, (size_t)cap * sizeof *reg);
        if (reg)
            m->reg = reg;
        uint8_t *dead = realloc(m->dead, (size_t)cap);
        if (dead)
            m->dead = dead;
        uint32_t *stamp = realloc(m->stamp, (size_t)cap * sizeof *stamp);
        if (stamp) {
            memset(stamp + m->tcap, 0, (size_t)(cap - m->tcap) * sizeof *stamp);
            m->stamp = stamp;
        }
        uint64_t *tried = realloc(m->tried, (size_t)cap * sizeof *tried);
        if (tried)
            m->tried = tried;
        if (!tv || !tn || !reg || !dead || !stamp || !tried)
            return -1;
        m->tcap = cap;
    }
    return m->nt++;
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
    for (int i = 0; i < nold; i++) {
        if (m->reg[old[i]] != region)
            return 0;
        for (int f = 0; f < 4; f++) {
            const int64_t r = m->tn[4 * old[i] + f];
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
                fv[i] = nt[k][OUT_FACE[f][i]];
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
                        gv[i] = nt[k2][OUT_FACE[f2][i]];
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
            p[i] = &m->xyz[3 * nt[k][i]];
        if (fm_orient3d(&m->pred, p[0], p[1], p[2], p[3]) <= 0)
            return 0;
        const double q = fm_tet_min_sine(p);
        worst = q < worst ? q : worst;
    }
    if (new_min)
        *new_min = worst;
    if (!(worst > must_exceed))
        return 0;
    /* never more bad tets than before among those touched */
    int bad_old = 0, bad_new = 0;
    for (int i = 0; i < nold && !(worst > m->sine_safe); i++)
        bad_old += fm_im_is_bad(m, old[i], NULL, NULL);
    for (int k = 0; k < nnew && !(worst > m->sine_safe); k++) {
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = &m->xyz[3 * nt[k][i]];
        bad_new += fm_tet_is_bad_cos(p, m->cos_min, m->cos_max);
    }
    if (bad_new > bad_old)
        return 0;
    if (!commit)
        return 1;
    /* allocate first (the only step that can fail), then free the old slots */
    int64_t id[FM_IM_MAX_NEW];
    for (int k = 0; k < nnew; k++) {
        id[k] = new_slot(m);
        if (id[k] < 0) {
            for (int j = 0; j < k; j++) { /* return the slots taken so far */
                m->dead[id[j]] = 1;
                m->tv[4 * id[j]] = -1;
                m->tn[4 * id[j]] = m->free_head;
                m->free_head = id[j];
            }
            return -1;
        }
        m->dead[id[k]] = 1; /* not live until linked below */
    }
    for (int i = 0; i < nold; i++) {
        const int64_t t = old[i];
        for (int j = 0; j < 4; j++)
            if (m->vtet[m->tv[4 * t + j]] == t)
                m->vtet[m->tv[4 * t + j]] = -1;
        m->dead[t] = 1;
        m->tn[4 * t] = m->free_head;
        m->free_head = t;
    }
    for (int k = 0; k < nnew; k++) {
        const int64_t t = id[k];
        m->dead[t] = 0;
        m->tried[t] = 0;
        m->reg[t] = region;
        for (int i = 0; i < 4; i++) {
            m->tv[4 * t + i] = nt[k][i];
            m->vtet[nt[k][i]] = t;
        }
    }
    for (int k = 0; k < nnew; k++)
        for (int f = 0; f < 4; f++) {
            const int64_t me = 4 * id[k] + f, l = link[k][f];
            if (l >= 0) {
                m->tn[me] = outer[l].across;
                if (outer[l].across >= 0)
                    m->tn[outer[l].across] = me;
            } else {
                const int64_t other = -(l + 2);
                m->tn[me] = 4 * id[other >> 2] + (other & 3);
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

/* ---------------------------------------------------------------- building */
/* Face adjacency through the tets around each vertex (compressed lists, 16 bytes per tet):
 * the partner of face f of tet t is among the tets of the face's first vertex. A hash of
 * all faces would need 2 x 4 slots of 8 bytes per tet at its peak, the largest single
 * allocation of the whole pipeline at 10^7 tets. */
static fm_status build_adjacency(fm_im_mesh *m, fm_error *error)
{
    const int64_t nv = m->nv, nt = m->nt;
    int64_t *start = calloc((size_t)nv + 1, sizeof *start);
    int32_t *inc = malloc((size_t)(nt ? 4 * nt : 1) * sizeof *inc);
    if (!start || !inc) {
        free(start);
        free(inc);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory building the adjacency of %lld tets", (long long)nt);
    }
    for (int64_t k = 0; k < 4 * nt; k++)
        start[m->tv[k] + 1]++;
    for (int64_t v = 0; v < nv; v++)
        start[v + 1] += start[v];
    for (int64_t k = 0; k < 4 * nt; k++)
        inc[start[m->tv[k]]++] = (int32_t)(k >> 2);
    for (int64_t v = nv; v > 0; v--) /* back to the list starts */
        start[v] = start[v - 1];
    start[0] = 0;
    for (int64_t k = 0; k < 4 * nt; k++)
        m->tn[k] = -1;
    fm_status st = FM_OK;
    for (int64_t t = 0; t < nt && st == FM_OK; t++)
        for (int f = 0; f < 4 && st == FM_OK; f++) {
            if (m->tn[4 * t + f] >= 0)
                continue;
            const int32_t a = m->tv[4 * t + ((f + 1) & 3)], b = m->tv[4 * t + ((f + 2) & 3)],
                          c = m->tv[4 * t + ((f + 3) & 3)];
            int64_t partner = -1;
            for (int64_t q = start[a]; q < start[a + 1] && st == FM_OK; q++) {
                const int64_t u = inc[q];
                if (u == t)
                    continue;
                int hits = 0, g = -1;
                for (int i = 0; i < 4; i++) {
                    const int32_t w = m->tv[4 * u + i];
                    if (w == a || w == b || w == c)
                        hits++;
                    else
                        g = i;
                }
                if (hits != 3)
                    continue;
                if (partner >= 0 || m->tn[4 * u + g] >= 0) {
                    const int64_t third = partner >= 0 ? partner >> 2 : m->tn[4 * u + g] >> 2;
                    st = fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, m->reg[t],
                                 "face (%lld, %lld, %lld) is shared by more than two tets "
                                 "(tets %lld, %lld, %lld)",
                                 (long long)a, (long long)b, (long long)c, (long long)t,
                                 (long long)u, (long long)third);
                    break;
                }
                partner = 4 * u + g;
            }
            if (st == FM_OK && partner >= 0) {
                m->tn[4 * t + f] = (int32_t)partner;
                m->tn[partner] = (int32_t)(4 * t + f);
            }
        }
    free(start);
    free(inc);
    return st;
}

static fm_status build_constrained(fm_im_mesh *m, const fm_improve_input *in, fm_error *error)
{
    if (in->num_triangles <= 0)
        return FM_OK;
    const int64_t size = table_size(in->num_triangles);
    m->ckey = malloc((size_t)size * 3 * sizeof *m->ckey);
    if (!m->ckey)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    m->cinput = malloc((size_t)size * sizeof *m->cinput);
    if (!m->cinput)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    m->cmask = size - 1;
    for (int64_t s = 0; s < 3 * size; s++)
        m->ckey[s] = -1;
    for (int64_t i = 0; i < in->num_triangles; i++) {
        int64_t k[3] = {in->triangles[3 * i], in->triangles[3 * i + 1], in->triangles[3 * i + 2]};
        sort3(k);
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
        for (uint64_t s = hash3(k) & (uint64_t)m->cmask;; s = (s + 1) & (uint64_t)m->cmask) {
            int64_t *e = &m->ckey[3 * s];
            if (e[0] < 0) {
                e[0] = k[0];
                e[1] = k[1];
                e[2] = k[2];
                m->cinput[s] = input;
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
static fm_status check_constrained_present(fm_im_mesh *m, const fm_improve_input *in,
                                           fm_error *error)
{
    if (!m->ckey)
        return FM_OK;
    uint8_t *seen = calloc((size_t)m->cmask + 1, 1);
    if (!seen)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t t = 0; t < m->nt; t++)
        for (int f = 0; f < 4; f++) {
            int64_t k[3];
            fm_im_face_out(m, t, f, k);
            sort3(k);
            for (uint64_t s = hash3(k) & (uint64_t)m->cmask;; s = (s + 1) & (uint64_t)m->cmask) {
                const int64_t *e = &m->ckey[3 * s];
                if (e[0] < 0)
                    break;
                if (e[0] == k[0] && e[1] == k[1] && e[2] == k[2]) {
                    seen[s] = 1;
                    break;
                }
            }
        }
    fm_status st = FM_OK;
    for (int64_t i = 0; i < in->num_triangles && st == FM_OK; i++) {
        int64_t k[3] = {in->triangles[3 * i], in->triangles[3 * i + 1], in->triangles[3 * i + 2]};
        sort3(k);
        for (uint64_t s = hash3(k) & (uint64_t)m->cmask;; s = (s + 1) & (uint64_t)m->cmask) {
            const int64_t *e = &m->ckey[3 * s];
            if (e[0] == k[0] && e[1] == k[1] && e[2] == k[2]) {
                if (!seen[s])
                    st = fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                                 "constrained triangle %lld (%lld, %lld, %lld) is not a face "
                                 "of the mesh", (long long)i, (long long)in->triangles[3 * i],
                                 (long long)in->triangles[3 * i + 1],
                                 (long long)in->triangles[3 * i + 2]);
                break;
            }
        }
    }
    free(seen);
    return st;
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The record must name points and input entities that exist, and the corners and ends
 * must be input points (which never move, so the planes and lines are fixed). */
static fm_status check_record(const fm_improve_input *in, fm_error *error)
{
    if (!in->owner || !in->triangle_input)
        return FM_OK;
    const int64_t *ids[2] = {in->input_triangle_corners, in->input_edge_ends};
    const int64_t count[2] = {3 * in->num_input_triangles, 2 * in->num_input_edges};
    static const char *what[2] = {"input triangle", "input edge"};
    for (int w = 0; w < 2; w++) {
        if (count[w] > 0 && !ids[w])
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no %s vertices given",
                           what[w]);
        for (int64_t i = 0; i < count[w]; i++) {
            const int64_t v = ids[w][i];
            if (v < 0 || v >= in->num_points || (in->kind && in->kind[v] != FM_POINT_INPUT))
                return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, v, -1, -1,
                               "%s %lld has vertex %lld, which is not an input point",
                               what[w], (long long)(i / (3 - w)), (long long)v);
        }
    }
    for (int64_t v = 0; v < in->num_points && in->kind; v++) {
        const int kind = in->kind[v];
        const int64_t limit = kind == FM_POINT_FACE   ? in->num_input_triangles
                              : kind == FM_POINT_EDGE ? in->num_input_edges
                                                      : -1;
        if (limit >= 0 && (in->owner[v] < 0 || in->owner[v] >= limit))
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, v, -1, -1,
                           "%s point %lld lies on %s %lld, out of range [0, %lld)",
                           kind == FM_POINT_FACE ? "face" : "edge", (long long)v,
                           what[kind == FM_POINT_EDGE], (long long)in->owner[v],
                           (long long)limit);
    }
    return FM_OK;
}

/* Whether input triangle tri has the input edge e as one of its edges (edges are unique
 * by their end points). */
static int triangle_has_edge(const fm_improve_input *in, int64_t tri, int64_t e)
{
    const int64_t *c = &in->input_triangle_corners[3 * tri], *x = &in->input_edge_ends[2 * e];
    int hits = 0;
    for (int i = 0; i < 3; i++)
        hits += c[i] == x[0] || c[i] == x[1];
    return hits == 2;
}

/* The movement mode of every vertex from its kind, its recorded constraint and the walls
 * at it: the decision is combinatorial, from the record alone. */
static fm_status assign_modes(fm_im_mesh *m, const fm_improve_input *in, fm_error *error)
{
    const int record = in->owner && in->triangle_input;
    for (int64_t v = 0; v < m->nv; v++) {
        const int kind = m->kind[v];
        uint8_t mode = FM_IM_FIXED;
        double *g = &m->geom[6 * v];
        if (kind == FM_POINT_VOLUME || kind == FM_POINT_LATTICE) {
            mode = FM_IM_FREE;
        } else if (kind == FM_POINT_FACE && record) {
            const int64_t *c = &in->input_triangle_corners[3 * in->owner[v]];
            const double *a = &m->xyz[3 * c[0]], *b = &m->xyz[3 * c[1]], *d = &m->xyz[3 * c[2]];
            const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
            double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                           u[0] * w[1] - u[1] * w[0]};
            const double len = sqrt(dot3(n, n));
            if (len > 0 && isfinite(len)) {
                for (int k = 0; k < 3; k++) {
                    g[k] = a[k];
                    g[3 + k] = n[k] / len;
                }
                mode = FM_IM_PLANE;
            }
        } else if (kind == FM_POINT_EDGE && record) {
            const int64_t *e = &in->input_edge_ends[2 * in->owner[v]];
            const double *a = &m->xyz[3 * e[0]], *b = &m->xyz[3 * e[1]];
            if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2]) {
                memcpy(g, a, 3 * sizeof *g);
                memcpy(g + 3, b, 3 * sizeof *g);
                mode = FM_IM_LINE;
            }
        }
        m->mode[v] = mode;
    }
    /* walls: a free vertex on a wall is fixed; a constrained one keeps its mode only when
     * the wall is part of its own input triangle (FACE) or of one bounded by its input
     * edge (EDGE) */
    for (int64_t t = 0; t < m->nt; t++)
        for (int f = 0; f < 4; f++) {
            if (!fm_im_is_wall(m, t, f))
                continue;
            int64_t fv[3];
            fm_im_face_out(m, t, f, fv);
            const int64_t input = fm_im_constrained_input(m, fv[0], fv[1], fv[2]);
            for (int i = 0; i < 3; i++) {
                const int64_t v = fv[i];
                if (m->mode[v] == FM_IM_FREE || input < 0)
                    m->mode[v] = FM_IM_FIXED;
                else if (m->mode[v] == FM_IM_PLANE && input != in->owner[v])
                    m->mode[v] = FM_IM_FIXED;
                else if (m->mode[v] == FM_IM_LINE && !triangle_has_edge(in, input, in->owner[v]))
                    m->mode[v] = FM_IM_FIXED;
            }
        }
    /* a vertex whose star is not connected through faces (a pinch) is fixed: its star
     * as found from one tet would miss tets that a move could invert */
    int64_t *count = calloc((size_t)(m->nv ? m->nv : 1), sizeof *count);
    if (!count)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t t = 0; t < m->nt; t++)
        for (int i = 0; i < 4; i++)
            count[m->tv[4 * t + i]]++;
    fm_status st = FM_OK;
    for (int64_t v = 0; v < m->nv; v++) {
        if (m->mode[v] == FM_IM_FIXED)
            continue;
        const int64_t n = fm_im_vertex_star(m, v);
        if (n < 0) {
            st = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
            break;
        }
        if (n != count[v] || n == 0)
            m->mode[v] = FM_IM_FIXED;
    }
    free(count);
    return st;
}

static void mesh_clear(fm_im_mesh *m)
{
    free(m->xyz);
    free(m->kind);
    free(m->mode);
    free(m->removed);
    free(m->vmark);
    free(m->geom);
    free(m->vtet);
    free(m->tv);
    free(m->tn);
    free(m->reg);
    free(m->dead);
    free(m->stamp);
    free(m->changed);
    free(m->tried);
    free(m->smooth_tried);
    free(m->ckey);
    free(m->cinput);
    free(m->star);
    free(m->qbuf);
    free(m->dirty);
    fm_predicates_clear(&m->pred);
    memset(m, 0, sizeof *m);
}

static fm_status mesh_build(fm_im_mesh *m, const fm_improve_input *in, fm_error *error)
{
    memset(m, 0, sizeof *m);
    fm_predicates_init(&m->pred);
    m->free_head = -1;
    m->bad_min = in->bad_min_dihedral;
    m->bad_max = in->bad_max_dihedral;
    m->cos_min = cos(in->bad_min_dihedral * (3.14159265358979323846 / 180.0));
    m->cos_max = cos(in->bad_max_dihedral * (3.14159265358979323846 / 180.0));
    /* sin(angle) >= sin(bad_min) keeps every angle within [bad_min, 180 - bad_min] and
     * sin(angle) >= sin(180 - bad_max) within [180 - bad_max, bad_max]; the margin covers
     * the rounding of the two computations */
    m->sine_safe = fmax(sin(in->bad_min_dihedral * (3.14159265358979323846 / 180.0)),
                        sin((180.0 - in->bad_max_dihedral) * (3.14159265358979323846 / 180.0))) +
                   1e-9;
    m->nv = in->num_points;
    m->vcap = m->nv;
    m->nt = in->num_tets;
    m->live = in->num_tets;
    if (m->nt > FM_IM_MAX_SLOTS - m->nt / 8 - 16 || m->nv >= INT32_MAX)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "the improvement takes at most %lld tets and %d points (%lld tets, %lld "
                       "points given)", (long long)(FM_IM_MAX_SLOTS * 7 / 8), INT32_MAX,
                       (long long)m->nt, (long long)m->nv);
    m->tcap = m->nt + m->nt / 8 + 16;
    const size_t nv = (size_t)(m->nv ? m->nv : 1), tc = (size_t)m->tcap;
    m->xyz = malloc(nv * 3 * sizeof *m->xyz);
    m->kind = malloc(nv);
    m->mode = calloc(nv, 1);
    m->removed = calloc(nv, 1);
    m->vmark = calloc(nv, sizeof *m->vmark);
    m->geom = calloc(nv * 6, sizeof *m->geom);
    m->vtet = malloc(nv * sizeof *m->vtet);
    m->tv = malloc(tc * 4 * sizeof *m->tv);
    m->tn = malloc(tc * 4 * sizeof *m->tn);
    m->reg = malloc(tc * sizeof *m->reg);
    m->dead = calloc(tc, 1);
    m->stamp = calloc(tc, sizeof *m->stamp);
    m->tried = calloc(tc, sizeof *m->tried);
    m->changed = malloc(nv * sizeof *m->changed);
    m->smooth_tried = calloc(nv, sizeof *m->smooth_tried);
    if (!m->xyz || !m->kind || !m->mode || !m->removed || !m->vmark || !m->geom || !m->vtet || !m->tv || !m->tn || !m->reg ||
        !m->dead || !m->stamp || !m->tried || !m->changed || !m->smooth_tried)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory for the improvement of %lld tets", (long long)m->nt);
    memcpy(m->xyz, in->xyz, (size_t)m->nv * 3 * sizeof *m->xyz);
    m->clock = 1; /* everything is new: changed (1) after any attempt (0) */
    for (int64_t v = 0; v < m->nv; v++) {
        m->changed[v] = 1;
        m->kind[v] = in->kind ? in->kind[v] : FM_POINT_INPUT;
        m->vtet[v] = -1;
        for (int k = 0; k < 3; k++)
            if (!isfinite(m->xyz[3 * v + k]))
                return fm_fail(error, FM_ERR_NONFINITE, -1, -1, v, -1, -1,
                               "point %lld has a non-finite coordinate", (long long)v);
    }
    for (int64_t t = 0; t < m->nt; t++) {
        m->reg[t] = in->regions ? in->regions[t] : 0;
        for (int i = 0; i < 4; i++) {
            const int64_t v = in->tets[4 * t + i];
            if (v < 0 || v >= m->nv)
                return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, v, -1, m->reg[t],
                               "tet %lld has vertex %lld out of range [0, %lld)", (long long)t,
                               (long long)v, (long long)m->nv);
            m->tv[4 * t + i] = v;
            m->vtet[v] = t;
        }
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = &m->xyz[3 * m->tv[4 * t + i]];
        if (fm_orient3d(&m->pred, p[0], p[1], p[2], p[3]) <= 0)
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, m->reg[t],
                           "tet %lld (%lld, %lld, %lld, %lld) of region %d is not positively "
                           "oriented", (long long)t, (long long)m->tv[4 * t],
                           (long long)m->tv[4 * t + 1], (long long)m->tv[4 * t + 2],
                           (long long)m->tv[4 * t + 3], m->reg[t]);
    }
    fm_status s = check_record(in, error);
    if (s == FM_OK)
        s = build_adjacency(m, error);
    if (s == FM_OK)
        s = build_constrained(m, in, error);
    if (s == FM_OK)
        s = check_constrained_present(m, in, error);
    if (s == FM_OK)
        s = assign_modes(m, in, error);
    return s;
}

/* ---------------------------------------------------------------- schedule */

typedef struct {
    const fm_improve_input *in;
    double t_start;
    int stopped;  /* by the time budget */
} run_state;

static int out_of_time(run_state *rs)
{
    if (rs->in->seconds_budget > 0 && fm_seconds() - rs->t_start > rs->in->seconds_budget)
        rs->stopped = 1;
    return rs->stopped;
}

/* One attempt on bad tet t in the order of the issue: smoothing, 3-2, 4-4, 2-3, peel.
 * Returns 1 when something was applied, 0 when nothing helped, -1 out of memory. */
static int improve_tet(fm_im_mesh *m, const fm_improve_input *in, int64_t t)
{
    int r;
    if (in->smooth) {
        int64_t v[4];
        for (int i = 0; i < 4; i++)
            v[i] = m->tv[4 * t + i];
        for (int i = 0; i < 4; i++)
            if ((r = fm_im_smooth_vertex(m, v[i])) != 0) {
                if (r > 0)
                    m->stats->smoothed++;
                return r;
            }
    }
    static const int E[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    if (in->flip) {
        for (int e = 0; e < 6; e++)
            if ((r = fm_im_flip32(m, t, E[e][0], E[e][1])) != 0) {
                if (r > 0)
                    m->stats->flips32++;
                return r;
            }
        for (int e = 0; e < 6; e++)
            if ((r = fm_im_flip44(m, t, E[e][0], E[e][1])) != 0) {
                if (r > 0)
                    m->stats->flips44++;
                return r;
            }
        for (int f = 0; f < 4; f++)
            if ((r = fm_im_flip23(m, t, f)) != 0) {
                if (r > 0)
                    m->stats->flips23++;
                return r;
            }
    }
    if (in->insert && (r = fm_im_insert(m, t)) != 0) {
        if (r > 0)
            m->stats->inserted++;
        return r;
    }
    if (in->peel && (r = fm_im_peel(m, t)) != 0) {
        if (r > 0)
            m->stats->peeled++;
        return r;
    }
    return 0;
}

static fm_status run(fm_im_mesh *m, const fm_improve_input *in, run_state *rs, fm_error *error)
{
    const fm_status oom = FM_ERR_MEMORY;
    const int passes = in->max_passes > 0 ? in->max_passes : 1;
    if (in->progress && in->progress(in->progress_user, FM_STAGE_IMPROVE, 0))
        return fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
    /* the first round smooths every movable vertex of a tet worse than smooth_worth */
    uint8_t *worth = in->smooth ? calloc((size_t)(m->nv ? m->nv : 1), 1) : NULL;
    if (in->smooth && !worth)
        return fm_fail(error, oom, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t t = 0; t < m->nt && worth; t++)
        if (!m->dead[t] && fm_im_quality(m, t) < in->smooth_worth)
            for (int i = 0; i < 4; i++)
                worth[m->tv[4 * t + i]] = 1;
    if (in->smooth)
        for (int64_t v = 0; v < m->nv; v++) {
            if (m->mode[v] == FM_IM_FIXED || !worth[v])
                continue;
            const int r = fm_im_smooth_vertex(m, v);
            if (r < 0) {
                free(worth);
                return fm_fail(error, oom, -1, -1, v, -1, -1, "out of memory smoothing vertex %lld",
                               (long long)v);
            }
            m->stats->smoothed += r;
            if ((v & 1023) == 0 && out_of_time(rs)) {
                free(worth);
                return FM_OK;
            }
        }
    free(worth);
    int64_t *list = NULL, cap = 0, n = 0;
    fm_status st = FM_OK;
    int changed = 1;
    for (int pass = 0; pass < passes && changed && !rs->stopped; pass++) {
        /* the bad tets: all of them in the first pass, then those of the last pass and
         * the changed ones (nothing else can have turned bad) */
        const int full = pass == 0 || m->dirty_lost;
        const int64_t from_list = full ? 0 : n, from_dirty = full ? 0 : m->ndirty;
        const int64_t total = full ? m->nt : from_list + from_dirty;
        if (total > cap) {
            int64_t *l = realloc(list, (size_t)total * sizeof *l);
            if (!l) {
                free(list);
                return fm_fail(error, oom, -1, -1, -1, -1, -1, "out of memory");
            }
            list = l;
            cap = total;
        }
        const uint32_t seen = fm_im_next_stamp(m);
        n = 0;
        for (int64_t i = 0; i < total; i++) {
            const int64_t t = full ? i : (i < from_list ? list[i] : m->dirty[i - from_list]);
            if (m->dead[t] || m->stamp[t] == seen || !fm_im_is_bad(m, t, NULL, NULL))
                continue;
            m->stamp[t] = seen;
            list[n++] = t; /* n <= i: the entries still to be read are not overwritten */
        }
        m->ndirty = 0;
        m->dirty_lost = 0;
        if (n == 0)
            break;
        m->stats->passes++;
        changed = 0;
        for (int64_t k = 0; k < n; k++) {
            const int64_t t = list[k];
            if (m->dead[t] || !fm_im_is_bad(m, t, NULL, NULL))
                continue;
            if (m->tried[t]) { /* tried in vain before: only worth it if something changed */
                int fresh = 0;
                for (int i = 0; i < 4; i++)
                    fresh |= m->changed[m->tv[4 * t + i]] > m->tried[t];
                if (!fresh)
                    continue;
            }
            const int r = improve_tet(m, in, t);
            if (r == 0)
                m->tried[t] = m->clock;
            if (r < 0) {
                st = fm_fail(error, oom, -1, -1, -1, -1, m->reg[t],
                             "out of memory improving tet %lld", (long long)t);
                goto done;
            }
            changed |= r;
            if ((k & 255) == 255) {
                if (out_of_time(rs))
                    break;
                if (in->progress &&
                    in->progress(in->progress_user, FM_STAGE_IMPROVE,
                                 (pass + (double)k / (double)n) / passes)) {
                    st = fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted");
                    goto done;
                }
            }
        }
        if (changed && pass + 1 == passes)
            rs->stopped = 1;
    }
done:
    free(list);
    return st;
}

static fm_status make_output(fm_im_mesh *m, int64_t num_input, fm_improve_result *out,
                             fm_error *error)
{
    const size_t nv = (size_t)(m->nv ? m->nv : 1), nt = (size_t)(m->live ? m->live : 1);
    out->xyz = malloc(nv * 3 * sizeof *out->xyz);
    out->kind = malloc(nv);
    int64_t *map = malloc(nv * sizeof *map);
    out->point_map = malloc((size_t)(num_input ? num_input : 1) * sizeof *out->point_map);
    out->tets = malloc(nt * 4 * sizeof *out->tets);
    out->regions = malloc(nt * sizeof *out->regions);
    out->bad = calloc(nt, 1);
    out->forced = calloc(nt, 1);
    uint8_t *bad = calloc((size_t)m->nt + 1, 1), *forced = calloc((size_t)m->nt + 1, 1);
    if (!out->xyz || !out->kind || !map || !out->point_map || !out->tets || !out->regions ||
        !out->bad || !out->forced || !bad || !forced) {
        free(bad);
        free(forced);
        free(map);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    /* the points insertion swallowed go; the others keep their order */
    int64_t np = 0;
    for (int64_t v = 0; v < m->nv; v++) {
        map[v] = m->removed[v] ? -1 : np;
        if (m->removed[v])
            continue;
        memcpy(&out->xyz[3 * np], &m->xyz[3 * v], 3 * sizeof *out->xyz);
        out->kind[np++] = m->kind[v];
    }
    out->num_points = np;
    memcpy(out->point_map, map, (size_t)num_input * sizeof *map);
    fm_im_collect(m, m->stats, 1, bad, forced);
    int64_t k = 0;
    for (int64_t t = 0; t < m->nt; t++) {
        if (m->dead[t])
            continue;
        for (int i = 0; i < 4; i++)
            out->tets[4 * k + i] = map[m->tv[4 * t + i]];
        out->regions[k] = m->reg[t];
        out->bad[k] = bad[t];
        out->forced[k] = forced[t];
        k++;
    }
    out->num_tets = k;
    free(bad);
    free(forced);
    free(map);
    return FM_OK;
}

fm_status fm_improve(const fm_improve_input *in, fm_improve_result *out, fm_error *error)
{
    fm_error_clear(error);
    if (!out)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no result given");
    memset(out, 0, sizeof *out);
    if (!in || in->num_points < 0 || in->num_tets < 0 || in->num_triangles < 0 ||
        (in->num_points && !in->xyz) || (in->num_tets && !in->tets) ||
        (in->num_triangles && !in->triangles))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "improvement input missing or with negative counts");
    if (!(in->bad_min_dihedral >= 0 && in->bad_max_dihedral <= 180 &&
          in->bad_min_dihedral < in->bad_max_dihedral))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "bad-tet thresholds %g and %g degrees are not 0 <= min < max <= 180",
                       in->bad_min_dihedral, in->bad_max_dihedral);
    run_state rs = {in, fm_seconds(), 0};
    fm_im_mesh m;
    fm_status s = mesh_build(&m, in, error);
    fm_improve_stats stats;
    memset(&stats, 0, sizeof stats);
    m.stats = &stats;
    if (s == FM_OK && in->input_consumed)
        in->input_consumed(in->input_consumed_user);
    if (s == FM_OK) {
        for (int64_t v = 0; v < m.nv; v++)
            stats.movable_vertices += m.mode[v] != FM_IM_FIXED;
        fm_im_collect(&m, &stats, 0, NULL, NULL);
        s = run(&m, in, &rs, error);
    }
    if (s == FM_OK)
        s = make_output(&m, in->num_points, out, error);
    stats.budget_exhausted = rs.stopped;
    stats.points = out->num_points;
    stats.tets = m.live;
    stats.seconds = fm_seconds() - rs.t_start;
    mesh_clear(&m);
    if (s != FM_OK) {
        fm_improve_result_free(out);
        return s;
    }
    out->stats = stats;
    if (in->progress)
        in->progress(in->progress_user, FM_STAGE_IMPROVE, 1);
    return FM_OK;
}
