/*
 * delaunay.c -- incremental Delaunay tetrahedralization (see delaunay.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "kernel/delaunay.h"
#include "kernel/hilbert.h"
#include "kernel/tet.h"

/* The insertion is mostly double arithmetic in two-operand SSE2 form, where a quarter of
 * the instructions are register copies; on x86-64 Linux it is also compiled for AVX2
 * (three-operand forms) and the loader picks the version the processor runs. The
 * arithmetic is the same IEEE operations in the same order (no FMA: -ffp-contract=off),
 * so the results are identical. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) &&  \
    !defined(__SANITIZE_ADDRESS__)
#define FM_HOT __attribute__((target_clones("avx2", "default"), flatten))
#else
#define FM_HOT
#endif

void fm_dt_init(fm_dt *dt, fm_tetmesh *mesh)
{
    memset(dt, 0, sizeof *dt);
    dt->mesh = mesh;
    dt->all_hints = 1;
    dt->hint = 0;
    dt->rng = 0x2545F491u;
}

void fm_dt_clear(fm_dt *dt)
{
    free(dt->cavity);
    free(dt->tested);
    free(dt->bfaces);
    free(dt->edges);
    free(dt->vertex_local);
    free(dt->local_vertex);
    free(dt->edge_table);
    fm_tetmesh *m = dt->mesh;
    fm_dt_init(dt, m);
}

static int grow(void **array, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap)
        return 1;
    size_t c = *cap ? *cap : 64;
    while (c < need)
        c *= 2;
    void *a = realloc(*array, c * elem);
    if (!a)
        return 0;
    *array = a;
    *cap = c;
    return 1;
}

/* ---------------------------------------------------------------------------------- */
/* Conflict test                                                                       */
/* ---------------------------------------------------------------------------------- */

/* The perturbed answer for a tet whose exact insphere with p is 0 (rare: cospherical
 * input). Kept out of line so the hot test stays small. */
static __attribute__((noinline)) int symbolic_conflict(fm_tetmesh *m, const int32_t *v,
                                                       const double *p, int32_t pid)
{
    const int64_t ids[5] = {fm_vertex_id(m, v[0]), fm_vertex_id(m, v[1]), fm_vertex_id(m, v[2]),
                            fm_vertex_id(m, v[3]), fm_vertex_id(m, pid)};
    return fm_insphere_symbolic(&m->pred, fm_vertex(m, v[0]), fm_vertex(m, v[1]),
                                fm_vertex(m, v[2]), fm_vertex(m, v[3]), p, ids) > 0;
}

/* The filter of fm_insphere without its square root, which sat on the critical path of
 * the conflict test (the branch on its answer waits for the error bound). fm_insphere
 * certifies the sign of det when |det| > B = FM_ISP_SQRT L^2 sqrt(L) + FM_ISP_UNDERFLOW
 * (L sqrt(L) + 1), L the largest lift. For 2^-150 <= L <= 2^150 nothing here overflows
 * or underflows, the underflow term is below 2^-400 B, and fl(det^2) > fl(K2 L^5) with
 * K2 = (FM_ISP_SQRT (1 + 2^-40))^2 implies det^2 > K2 L^5 (1 - 8 eps), so
 * |det| > FM_ISP_SQRT L^2.5 (1 + 2^-42) > B. Otherwise (or out of that range) the
 * answer is fm_insphere's: the same sign in every case, only reached more cheaply. */
#define FM_DT_ISP_SQ ((FM_ISP_SQRT * (1.0 + 0x1p-40)) * (FM_ISP_SQRT * (1.0 + 0x1p-40)))

static __attribute__((noinline)) int slow_conflict(fm_tetmesh *m, const int32_t *v,
                                                   const double *p, int32_t pid)
{
    int s = fm_insphere(&m->pred, fm_vertex(m, v[0]), fm_vertex(m, v[1]), fm_vertex(m, v[2]),
                        fm_vertex(m, v[3]), p);
    if (s != 0)
        return s > 0;
    return symbolic_conflict(m, v, p, pid);
}

#if defined(__GNUC__) && !defined(__clang__)
/* The determinant in 4-wide vectors, lane k holding point k of (a, b, c, d): the same
 * IEEE operations on the same operands as the scalar form below (and as fm_insphere),
 * in about half the instructions. GCC's generic vectors, so that both target clones of
 * the insertion compile it (the default one as pairs of SSE2 operations). */
typedef double fm_v4d __attribute__((vector_size(32)));
typedef int64_t fm_v4i __attribute__((vector_size(32)));
#define FM_ROT1(x) __builtin_shuffle((x), (fm_v4i){1, 2, 3, 0})
#define FM_ROT2(x) __builtin_shuffle((x), (fm_v4i){2, 3, 0, 1})

static inline int finite_conflict(fm_tetmesh *m, const int32_t *v, const double *p, int32_t pid)
{
    const double *a = fm_vertex(m, v[0]), *b = fm_vertex(m, v[1]), *c = fm_vertex(m, v[2]),
                 *d = fm_vertex(m, v[3]);
    const fm_v4d x = (fm_v4d){a[0], b[0], c[0], d[0]} - p[0];
    const fm_v4d y = (fm_v4d){a[1], b[1], c[1], d[1]} - p[1];
    const fm_v4d z = (fm_v4d){a[2], b[2], c[2], d[2]} - p[2];
    const fm_v4d lifts = x * x + y * y + z * z;
    /* (ab, bc, cd, da) and (ac, bd, -ac, -bd): the xy minors of the point pairs */
    const fm_v4d m1 = x * FM_ROT1(y) - FM_ROT1(x) * y;
    const fm_v4d m2 = x * FM_ROT2(y) - FM_ROT2(x) * y;
    /* (abc, bcd, cda, dab) */
    const fm_v4d tri = (z * FM_ROT1(m1) - FM_ROT1(z) * m2) + FM_ROT2(z) * m1;
    /* (alift bcd, blift cda, clift dab, dlift abc), then their alternating sum */
    const fm_v4d prod = lifts * FM_ROT1(tri);
    const fm_v4d diff = FM_ROT1(prod) - prod;
    const double det = -(diff[2] + diff[0]);
    const double lift = fm_max_(fm_max_(lifts[0], lifts[1]), fm_max_(lifts[2], lifts[3]));
#else
static inline int finite_conflict(fm_tetmesh *m, const int32_t *v, const double *p, int32_t pid)
{
    const double *a = fm_vertex(m, v[0]), *b = fm_vertex(m, v[1]), *c = fm_vertex(m, v[2]),
                 *d = fm_vertex(m, v[3]);
    double lift;
    const double det = fm_insphere_det(a, b, c, d, p, &lift);
#endif
    const double l2 = lift * lift;
    if (__builtin_expect(lift >= 0x1p-150 && lift <= 0x1p150 &&
                             det * det > FM_DT_ISP_SQ * ((l2 * l2) * lift), 1)) {
        m->pred.counts.insphere_calls++;
        return det > 0;
    }
    return slow_conflict(m, v, p, pid);
}

/* in_conflict for an infinite tet: p strictly beyond its hull face -- or in that face's
 * plane and in conflict with the finite tet behind it, which keeps the two decisions
 * consistent for cocircular points (the perturbed answer then depends only on the hull
 * face and p). */
static __attribute__((noinline)) int infinite_conflict(fm_tetmesh *m, uint32_t t, const double *p,
                                                       int32_t pid)
{
    const int32_t *v = m->tets[t].v;
    int k = v[0] == FM_VINF ? 0 : v[1] == FM_VINF ? 1 : v[2] == FM_VINF ? 2 : 3;
    const double *q[4];
    for (int i = 0; i < 4; i++)
        q[i] = i == k ? p : fm_vertex(m, v[i]);
    int o = fm_orient3d(&m->pred, q[0], q[1], q[2], q[3]);
    if (o != 0)
        return o > 0;
    uint32_t behind = fm_ref_tet(m->tets[t].n[k]);
    return finite_conflict(m, m->tets[behind].v, p, pid);
}

/* Whether point p (vertex pid) is in conflict with the live tet t: inside its perturbed
 * circumsphere, or for an infinite tet, see infinite_conflict. */
static inline int in_conflict(fm_tetmesh *m, uint32_t t, const double *p, int32_t pid)
{
    const int32_t *v = m->tets[t].v;
    /* Only FM_VINF is negative in a live tet: one test for "finite". */
    if (__builtin_expect((v[0] | v[1] | v[2] | v[3]) >= 0, 1))
        return finite_conflict(m, v, p, pid);
    return infinite_conflict(m, t, p, pid);
}

/* ---------------------------------------------------------------------------------- */
/* Point location                                                                      */
/* ---------------------------------------------------------------------------------- */

static uint32_t any_live_tet(const fm_tetmesh *m)
{
    for (uint32_t t = 0; t < m->num_slots; t++)
        if (!fm_tet_is_dead(m, t))
            return t;
    return FM_NOREF;
}

static int infinite_slot(const int32_t *v)
{
    for (int i = 0; i < 4; i++)
        if (v[i] == FM_VINF)
            return i;
    return -1;
}

/* Whether p lies in the closed tet t (finite), or beyond the hull face of t (infinite). */
static int contains_or_sees(fm_tetmesh *m, uint32_t t, const double *p)
{
    const int32_t *v = m->tets[t].v;
    int k = infinite_slot(v);
    const double *q[4];
    for (int i = 0; i < 4; i++) {
        if (k >= 0 && i != k)
            continue;
        for (int j = 0; j < 4; j++)
            q[j] = j == i ? p : fm_vertex(m, v[j]);
        int o = fm_orient3d(&m->pred, q[0], q[1], q[2], q[3]);
        if (k >= 0)
            return o > 0;
        if (o < 0)
            return 0;
    }
    return 1;
}

/* Brute force over all tets. Used only if a walk ever exceeds its step bound. */
static uint32_t locate_by_scan(fm_tetmesh *m, const double *p)
{
    for (uint32_t t = 0; t < m->num_slots; t++)
        if (!fm_tet_is_dead(m, t) && contains_or_sees(m, t, p))
            return t;
    return FM_NOREF;
}

/* The walk's orientation tests share one error bound per tet. With the tet's vertices
 * translated by p (A = a - p, ...), the orientation of the tet with p in place of vertex
 * i is, exactly, det[B,C,D], -det[A,C,D], det[A,B,D], -det[A,B,C] for i = 0..3, each the
 * determinant of three rounded coordinate differences evaluated like fm_orient3d's: its
 * error is at most FM_O3D_BOUND times the permanent (plus fm_orient3d's underflow term),
 * and the permanent's 6 products of one x, one y and one z are each at most Mx My Mz,
 * the largest |differences| of the tet per axis (or anything larger, such as their
 * sums over the 4 vertices). The 2^-40 margin covers the rounding
 * of the bound's own products and that of the permanent fm_orient3d would have computed.
 * A sign the bound cannot certify is decided by fm_orient3d_exact, so every answer is
 * fm_orient3d's, and the walk takes the same path. */
#define FM_DT_WALK_BOUND (6.0 * FM_O3D_BOUND * (1.0 + 0x1p-40))

FM_HOT uint32_t fm_dt_locate(fm_dt *dt, const double *p, uint32_t start)
{
    fm_tetmesh *m = dt->mesh;
    const fm_tet *const tets = m->tets;
    uint32_t t = start;
    if (t >= m->num_slots || fm_tet_is_dead(m, t))
        t = any_live_tet(m);
    {
        int k = infinite_slot(tets[t].v);
        if (k >= 0)
            t = fm_ref_tet(tets[t].n[k]);
    }
    const double px = p[0], py = p[1], pz = p[2];
    int from = -1; /* the face we entered through: p is known to be on its inner side */
    uint64_t steps = 0, max_steps = 4ull * m->num_slots + 1000;
    uint32_t rng = dt->rng;
    for (;;) {
        const int32_t *v = tets[t].v;
        const double *q[4] = {fm_vertex(m, v[0]), fm_vertex(m, v[1]), fm_vertex(m, v[2]),
                              fm_vertex(m, v[3])};
        rng = rng * 1664525u + 1013904223u;
        const int first = (int)(rng >> 30);
        /* All four orientations at once: no branch per face (which face is tested first
         * is random, so such branches mispredict); the walk then leaves through the
         * first negative face in the random order, as a face-by-face test would. */
#if defined(__GNUC__) && !defined(__clang__)
        /* Lane k holds vertex k. With the xy minors of the point pairs, lane k of tri is
         * det[(k, k+1, k+2) mod 4] expanded along z, as fm_orient3d evaluates it. The
         * bound uses sums of |differences| instead of maxima (generic vectors have no
         * max; the sums are larger, so the bound stays valid). */
        const fm_v4d x = (fm_v4d){q[0][0], q[1][0], q[2][0], q[3][0]} - px;
        const fm_v4d y = (fm_v4d){q[0][1], q[1][1], q[2][1], q[3][1]} - py;
        const fm_v4d z = (fm_v4d){q[0][2], q[1][2], q[2][2], q[3][2]} - pz;
        const fm_v4d m1 = x * FM_ROT1(y) - FM_ROT1(x) * y;
        const fm_v4d m2 = x * FM_ROT2(y) - FM_ROT2(x) * y;
        const fm_v4d tri = (z * FM_ROT1(m1) - FM_ROT1(z) * m2) + FM_ROT2(z) * m1;
        /* det[B,C,D], -det[C,D,A] = -det[A,C,D], det[D,A,B], -det[A,B,C] */
        const fm_v4d o = FM_ROT1(tri) * (fm_v4d){1.0, -1.0, 1.0, -1.0};
        const fm_v4i abs_mask = (fm_v4i){INT64_MAX, INT64_MAX, INT64_MAX, INT64_MAX};
        const fm_v4d ax = (fm_v4d)((fm_v4i)x & abs_mask), ay = (fm_v4d)((fm_v4i)y & abs_mask),
                     az = (fm_v4d)((fm_v4i)z & abs_mask);
        const fm_v4d s2x = ax + FM_ROT2(ax), s2y = ay + FM_ROT2(ay), s2z = az + FM_ROT2(az);
        const double sx = s2x[0] + s2x[1], sy = s2y[0] + s2y[1], sz = s2z[0] + s2z[1];
        const double bound = FM_DT_WALK_BOUND * ((sx * sy) * sz) +
                             FM_O3D_UNDERFLOW * (((sx + sy) + sz) + 1.0);
#else
        double d[4][3];
        for (int j = 0; j < 4; j++) {
            d[j][0] = q[j][0] - px;
            d[j][1] = q[j][1] - py;
            d[j][2] = q[j][2] - pz;
        }
        const double mx = fm_max_(fm_max_(fabs(d[0][0]), fabs(d[1][0])),
                                  fm_max_(fabs(d[2][0]), fabs(d[3][0])));
        const double my = fm_max_(fm_max_(fabs(d[0][1]), fabs(d[1][1])),
                                  fm_max_(fabs(d[2][1]), fabs(d[3][1])));
        const double mz = fm_max_(fm_max_(fabs(d[0][2]), fabs(d[1][2])),
                                  fm_max_(fabs(d[2][2]), fabs(d[3][2])));
        const double bound = FM_DT_WALK_BOUND * ((mx * my) * mz) +
                             FM_O3D_UNDERFLOW * (fm_max_(fm_max_(mx, my), mz) + 1.0);
        /* sharing C x D and A x B */
        const double cdx = d[2][1] * d[3][2] - d[2][2] * d[3][1];
        const double cdy = d[2][2] * d[3][0] - d[2][0] * d[3][2];
        const double cdz = d[2][0] * d[3][1] - d[2][1] * d[3][0];
        const double abx = d[0][1] * d[1][2] - d[0][2] * d[1][1];
        const double aby = d[0][2] * d[1][0] - d[0][0] * d[1][2];
        const double abz = d[0][0] * d[1][1] - d[0][1] * d[1][0];
        const double o[4] = {
            d[1][0] * cdx + d[1][1] * cdy + d[1][2] * cdz,    /* det[B,C,D] */
            -(d[0][0] * cdx + d[0][1] * cdy + d[0][2] * cdz), /* -det[A,C,D] */
            d[3][0] * abx + d[3][1] * aby + d[3][2] * abz,    /* det[D,A,B] */
            -(d[2][0] * abx + d[2][1] * aby + d[2][2] * abz)}; /* -det[C,A,B] */
#endif
        const unsigned skip = from >= 0 ? 1u << from : 0u;
        const unsigned neg = ((unsigned)(o[0] < -bound) | (unsigned)(o[1] < -bound) << 1 |
                              (unsigned)(o[2] < -bound) << 2 | (unsigned)(o[3] < -bound) << 3) &
                             ~skip;
        const unsigned pos = ((unsigned)(o[0] > bound) | (unsigned)(o[1] > bound) << 1 |
                              (unsigned)(o[2] > bound) << 2 | (unsigned)(o[3] > bound) << 3) |
                             skip;
        m->pred.counts.orient3d_calls += 4;
        int moved = 0, i = -1;
        if (__builtin_expect((neg | pos) == 15u, 1)) {
            if (neg) {
                const unsigned rot = ((neg >> first) | (neg << (4 - first))) & 15u;
                i = (first + __builtin_ctz(rot)) & 3;
            }
        } else {
            /* A sign the bound cannot certify: face by face in the walk's order, the
             * uncertain ones exactly, up to the first negative. */
            for (int k = 0; k < 4 && i < 0; k++) {
                const int f = (first + k) & 3;
                if (f == from || (pos >> f & 1))
                    continue;
                int negative = neg >> f & 1;
                if (!negative) {
                    const double *saved = q[f];
                    q[f] = p;
                    negative = fm_orient3d_exact(&m->pred, q[0], q[1], q[2], q[3]) < 0;
                    q[f] = saved;
                }
                if (negative)
                    i = f;
            }
        }
        if (i >= 0) {
            fm_ref r = tets[t].n[i];
            uint32_t n = fm_ref_tet(r);
            if (fm_tet_is_infinite(m, n)) {
                dt->rng = rng;
                return n;
            }
            t = n;
            from = fm_ref_face(r);
            moved = 1;
        }
        if (!moved) {
            dt->rng = rng;
            return t;
        }
        if (++steps > max_steps) {
            dt->rng = rng;
            return locate_by_scan(m, p);
        }
    }
}

/* ---------------------------------------------------------------------------------- */
/* Insertion                                                                           */
/* ---------------------------------------------------------------------------------- */

static uint64_t edge_key(int32_t a, int32_t b)
{
    uint32_t x = (uint32_t)a, y = (uint32_t)b;
    if (x > y) {
        uint32_t t = x;
        x = y;
        y = t;
    }
    return ((uint64_t)x << 32) | y;
}

static inline uint64_t edge_hash(uint64_t key)
{
    key ^= key >> 29;
    key *= 0xBF58476D1CE4E5B9ull;
    return key ^ (key >> 32);
}

/* The boundary triangle of a new tet whose apex (the new point) is at position a is
 * fm_tet_out_face[a] (kernel/tet.h): the positions (x, y, z) taken so that (x, y, z, a) is an even permutation of (0, 1, 2, 3).
 * Face x of the tet holds the apex and the boundary edge y -> z, face y the edge z -> x,
 * face z the edge x -> y. The tet (v[y], v[z], apex, v[x]) is then positively oriented
 * (an even permutation of the tet), and the new tet on the other side of face x, whose
 * opposite vertex is on the other side, sees the same edge as z -> y: a directed
 * boundary edge names one face of one new tet. */

/* Fallback of link_by_table for cavities with too many boundary vertices for the
 * directed-edge table: a hash of undirected edges, each shared by exactly two new tets.
 * The slots of the edge table are valid only with the current stamp, so the table is
 * never cleared between insertions. */
static int link_by_hash(fm_dt *dt, fm_tetmesh *m)
{
    const size_t nb = dt->bface_len;
    size_t need_edges = 1;
    while (need_edges < 4 * nb)
        need_edges *= 2;
    if (need_edges > dt->edge_cap) {
        fm_edge_slot *e = calloc(need_edges, sizeof *e); /* stamps 0: all free */
        if (!e)
            return 0;
        free(dt->edges);
        dt->edges = e;
        dt->edge_cap = need_edges;
        dt->edge_stamp = 0;
    }
    size_t cap = dt->edge_cap;
    if (++dt->edge_stamp == 0) { /* wrapped: forget every old stamp */
        for (size_t i = 0; i < cap; i++)
            dt->edges[i].stamp = 0;
        dt->edge_stamp = 1;
    }
    const uint32_t stamp = dt->edge_stamp;
    for (size_t n = 0; n < nb; n++) {
        const fm_bface *b = &dt->bfaces[n];
        const int *cyc = fm_tet_out_face[b->face];
        for (int q = 0; q < 3; q++) {
            const int j = cyc[q];
            uint64_t key = edge_key(b->v[cyc[(q + 1) % 3]], b->v[cyc[(q + 2) % 3]]);
            size_t h = edge_hash(key) & (cap - 1);
            for (;;) {
                fm_edge_slot *s = &dt->edges[h];
                if (s->stamp != stamp) {
                    s->stamp = stamp;
                    s->key = key;
                    s->ref = fm_make_ref(b->tet, j);
                    break;
                }
                if (s->key == key) {
                    fm_tet_link(m, s->ref, fm_make_ref(b->tet, j));
                    break;
                }
                h = (h + 1) & (cap - 1);
            }
        }
    }
    return 1;
}

/* The index of the directed boundary edge i -> j (local numbers) in the edge table. */
static inline uint32_t edge_slot(uint32_t i, uint32_t j) { return (i << FM_DT_TABLE_SHIFT) | j; }

/* Links the faces of the new tets that contain the new point (see fm_tet_out_face). With the
 * boundary vertices numbered 0..V-1 (V <= FM_DT_TABLE_SIDE), the creation of the new tets
 * has filled the table indexed by directed edge; each new tet reads its neighbours at the
 * reversed edges. No hashing, no clearing: the cavity boundary is a closed surface, so
 * every entry read was written. */
static void link_by_table(fm_dt *dt, fm_tetmesh *m)
{
    const fm_ref *table = dt->edge_table;
    const fm_bface *bf = dt->bfaces;
    fm_tet *tets = m->tets;
    for (size_t n = 0, nb = dt->bface_len; n < nb; n++) {
        const int *cyc = fm_tet_out_face[bf[n].face];
        const uint32_t x = bf[n].local[0], y = bf[n].local[1], z = bf[n].local[2];
        fm_ref *nbr = tets[bf[n].tet].n;
        nbr[cyc[0]] = table[edge_slot(z, y)];
        nbr[cyc[1]] = table[edge_slot(x, z)];
        nbr[cyc[2]] = table[edge_slot(y, x)];
    }
}

/* The number of vertex v (FM_VINF included) among the cavity's boundary vertices, given a
 * new one if it has none yet (room in lv is the caller's). vl is vertex_local + 1, so
 * that FM_VINF = -1 has its entry too; an entry is FM_NOREF except during an insertion
 * (the insertion resets the ones it set). */
static inline uint32_t local_number(uint32_t *vl, int32_t *lv, size_t *nloc, int32_t v)
{
    /* Branch-free: whether v is new is a coin toss for the predictor. */
    const uint32_t k = vl[v], next = (uint32_t)*nloc;
    const int fresh = k == FM_NOREF;
    lv[next] = v; /* kept only when fresh (the room is there either way) */
    const uint32_t r = fresh ? next : k;
    vl[v] = r;
    *nloc = next + (size_t)fresh;
    return r;
}

/* vertex_local covers every vertex of the mesh, and FM_VINF at its index 0. */
static int cover_vertices(fm_dt *dt, const fm_tetmesh *m)
{
    int64_t cap = m->vertex_capacity > m->num_vertices ? m->vertex_capacity : m->num_vertices;
    int64_t old = dt->vertex_local ? dt->vertex_local_cap + 1 : 0;
    uint32_t *a = fm_big_realloc(dt->vertex_local, (size_t)(cap + 1) * sizeof *a);
    if (!a)
        return 0;
    memset(a + old, 0xFF, (size_t)(cap + 1 - old) * sizeof *a); /* FM_NOREF */
    dt->vertex_local = a;
    dt->vertex_local_cap = cap;
    return 1;
}

/* Makes room for `extra` more elements in a scratch array held in a local copy (ptr, len)
 * of the dt's (array, cap). */
#define FM_ROOM(ptr, len, array, cap, extra)                                               \
    (__builtin_expect((len) + (extra) <= (cap), 1) ||                                      \
     (grow((void **)&(array), &(cap), (len) + (extra), sizeof *(array)) &&                 \
      ((ptr) = (array), 1)))

FM_HOT fm_status fm_dt_insert(fm_dt *dt, int32_t pid, int32_t *duplicate, fm_error *error)
{
    fm_tetmesh *m = dt->mesh;
    const double *p = fm_vertex(m, pid);
    *duplicate = -1;
    if (m->num_vertices > dt->vertex_local_cap && !cover_vertices(dt, m))
        goto oom;
    uint32_t t0 = fm_dt_locate(dt, p, dt->hint);
    if (t0 == FM_NOREF)
        return fm_fail(error, FM_ERR_INTERNAL, -1, -1, pid, -1, -1,
                       "point %d at (%.17g, %.17g, %.17g) could not be located", pid, p[0],
                       p[1], p[2]);
    const int t0_infinite = fm_tet_is_infinite(m, t0);
    if (!t0_infinite) {
        const int32_t *v = m->tets[t0].v;
        for (int i = 0; i < 4; i++) {
            const double *q = fm_vertex(m, v[i]);
            if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) {
                *duplicate = v[i];
                dt->hint = t0;
                return FM_OK;
            }
        }
    }
    /* A finite t0 contains p, which is none of its vertices: every point of a closed tet
     * but its vertices is strictly inside the circumsphere (a strict convex combination
     * of points of the sphere), so t0 conflicts with p whatever the perturbation, and
     * only an infinite t0 needs the test. */
    if (t0_infinite && !in_conflict(m, t0, p, pid))
        return fm_fail(error, FM_ERR_INTERNAL, -1, -1, pid, -1, -1,
                       "point %d at (%.17g, %.17g, %.17g): the tet located for it is not in "
                       "conflict",
                       pid, p[0], p[1], p[2]);
    /* Grow the cavity by breadth-first search over conflicting neighbours; every face
     * from a cavity tet to a tet outside is a boundary face and becomes a new tet. The
     * scratch arrays live in locals here (they cannot alias anything the loop writes). */
    fm_tet *const tets = m->tets;
    uint8_t *const mark = m->tet_mark;
    uint32_t *const vlocal = dt->vertex_local + 1;
    int (*const blocked)(void *, fm_ref) = dt->blocked;
    uint32_t *cav = dt->cavity, *tested = dt->tested;
    fm_bface *bf = dt->bfaces;
    int32_t *lv = dt->local_vertex;
    size_t ncav = 0, ntested = 0, nb = 0, nloc = 0;
    if (!FM_ROOM(cav, ncav, dt->cavity, dt->cavity_cap, 1))
        goto oom;
    cav[ncav++] = t0;
    mark[t0] = 1;
    for (size_t c = 0; c < ncav; c++) {
        /* room for what the 4 faces of this tet can add to each array */
        if (!FM_ROOM(cav, ncav, dt->cavity, dt->cavity_cap, 4) ||
            !FM_ROOM(tested, ntested, dt->tested, dt->tested_cap, 4) ||
            !FM_ROOM(bf, nb, dt->bfaces, dt->bface_cap, 4))
            goto oom_search;
        const uint32_t t = cav[c];
        for (int i = 0; i < 4; i++) {
            const fm_ref r = tets[t].n[i];
            const uint32_t n = fm_ref_tet(r);
            const uint8_t mk = mark[n];
            if (mk == 1)
                continue;
            size_t outside = 1;
            if (mk == 0 && !(blocked && blocked(dt->blocked_user, fm_make_ref(t, i)))) {
                /* No branch on the answer: it is a coin toss for the predictor, and known
                 * only at the end of a long chain of arithmetic. Both lists get the tet
                 * written and only one grows; so does the boundary face below. */
                const size_t in = (size_t)in_conflict(m, n, p, pid);
                outside = 1 - in;
                mark[n] = (uint8_t)(2 - in);
                cav[ncav] = n;
                ncav += in;
                tested[ntested] = n;
                ntested += outside;
                /* If in, its neighbours are tested when the search reaches it: start
                 * fetching their records (often far away in memory) now. */
                const fm_ref *nn = tets[n].n;
                __builtin_prefetch(&tets[fm_ref_tet(nn[0])]);
                __builtin_prefetch(&tets[fm_ref_tet(nn[1])]);
                __builtin_prefetch(&tets[fm_ref_tet(nn[2])]);
                __builtin_prefetch(&tets[fm_ref_tet(nn[3])]);
            }
            fm_bface *b = &bf[nb];
            memcpy(b->v, tets[t].v, sizeof b->v);
            b->v[i] = pid;
            b->outer = r;
            b->face = i;
            nb += outside;
        }
    }
    for (size_t i = 0; i < ntested; i++)
        mark[tested[i]] = 0;
    dt->cavity_len = ncav;
    dt->tested_len = ntested;
    dt->bface_len = nb;
    if (!FM_ROOM(lv, nloc, dt->local_vertex, dt->local_cap, 3 * nb)) {
        for (size_t i = 0; i < ncav; i++)
            mark[cav[i]] = 0;
        goto oom;
    }
    if (!dt->edge_table) {
        dt->edge_table = malloc(FM_DT_TABLE_SIDE * FM_DT_TABLE_SIDE * sizeof *dt->edge_table);
        if (!dt->edge_table) {
            for (size_t i = 0; i < ncav; i++)
                mark[cav[i]] = 0;
            goto oom;
        }
    }
    /* Replace the cavity by the new tets: the cavity's slots are reused in place (no trip
     * through the free list), further ones come from the mesh. The boundary vertices are
     * numbered on the way; the directed-edge table is filled while the numbers fit in it
     * (when some do not, the hash links the tets instead). */
    fm_ref *const table = dt->edge_table;
    for (size_t k = 0; k < nb; k++) {
        uint32_t t;
        if (k < ncav) {
            t = cav[k];
            m->tet_mark[t] = 0; /* (new_tet may have moved the marks) */
        } else {
            fm_status s = fm_tetmesh_new_tet(m, &t, error);
            if (s != FM_OK) {
                for (size_t i = 0; i < nloc; i++)
                    vlocal[lv[i]] = FM_NOREF;
                return s;
            }
        }
        fm_bface *b = &bf[k];
        fm_tet *nt = &m->tets[t]; /* (and the tets) */
        memcpy(nt->v, b->v, sizeof b->v);
        nt->n[b->face] = b->outer;
        m->tets[fm_ref_tet(b->outer)].n[fm_ref_face(b->outer)] = fm_make_ref(t, b->face);
        b->tet = t;
        const int *cyc = fm_tet_out_face[b->face];
        const uint32_t x = local_number(vlocal, lv, &nloc, b->v[cyc[0]]);
        const uint32_t y = local_number(vlocal, lv, &nloc, b->v[cyc[1]]);
        const uint32_t z = local_number(vlocal, lv, &nloc, b->v[cyc[2]]);
        b->local[0] = (uint16_t)x;
        b->local[1] = (uint16_t)y;
        b->local[2] = (uint16_t)z;
        if (__builtin_expect((x | y | z) < FM_DT_TABLE_SIDE, 1)) {
            table[edge_slot(y, z)] = fm_make_ref(t, cyc[0]);
            table[edge_slot(z, x)] = fm_make_ref(t, cyc[1]);
            table[edge_slot(x, y)] = fm_make_ref(t, cyc[2]);
        }
    }
    for (size_t i = 0; i < nloc; i++)
        vlocal[lv[i]] = FM_NOREF;
    dt->num_local = nloc;
    for (size_t k = nb; k < ncav; k++) { /* a cavity with more tets than boundary faces */
        m->tet_mark[cav[k]] = 0;
        fm_tetmesh_free_tet(m, cav[k]);
    }
    if (nloc <= FM_DT_TABLE_SIDE)
        link_by_table(dt, m);
    else if (!link_by_hash(dt, m))
        goto oom;
    const uint32_t last = bf[nb - 1].tet;
    if (m->vertex_tet) /* (NULL: a mesh that keeps no hints, see fm_delaunay_create) */
        m->vertex_tet[pid] = last;
    if (dt->all_hints && m->vertex_tet)
        for (size_t k = 0; k < nb; k++)
            for (int i = 0; i < 4; i++)
                if (bf[k].v[i] >= 0)
                    m->vertex_tet[bf[k].v[i]] = bf[k].tet;
    dt->hint = last;
    return FM_OK;
oom_search: /* leave the marks clean: the mesh is unchanged so far */
    for (size_t i = 0; i < ncav; i++)
        mark[cav[i]] = 0;
    for (size_t i = 0; i < ntested; i++)
        mark[tested[i]] = 0;
oom:
    return fm_fail(error, FM_ERR_MEMORY, -1, -1, pid, -1, -1,
                   "out of memory inserting point %d", pid);
}

/* ---------------------------------------------------------------------------------- */
/* Building                                                                            */
/* ---------------------------------------------------------------------------------- */

static int same_point(const double *a, const double *b)
{
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

static int collinear(fm_predicates *p, const double *a, const double *b, const double *c)
{
    return fm_orient2d_axis(p, a, b, c, 0) == 0 && fm_orient2d_axis(p, a, b, c, 1) == 0 &&
           fm_orient2d_axis(p, a, b, c, 2) == 0;
}

/* The first tet and the four infinite tets around it. v is positively oriented. */
static fm_status make_first_tet(fm_tetmesh *m, const int32_t v[4], fm_error *error)
{
    uint32_t t[5];
    for (int i = 0; i < 5; i++) {
        fm_status s = fm_tetmesh_new_tet(m, &t[i], error);
        if (s != FM_OK)
            return s;
    }
    memcpy(m->tets[t[0]].v, v, 4 * sizeof *v);
    for (int i = 0; i < 4; i++) {
        /* Across face i: the infinite vertex replaces v[i] (now on the outer side), and
         * swapping two other vertices restores the positive orientation. */
        int32_t *w = m->tets[t[1 + i]].v;
        memcpy(w, v, 4 * sizeof *v);
        w[i] = FM_VINF;
        int a = (i + 1) & 3, b = (i + 2) & 3;
        int32_t tmp = w[a];
        w[a] = w[b];
        w[b] = tmp;
        fm_tet_link(m, fm_make_ref(t[0], i), fm_make_ref(t[1 + i], i));
    }
    /* The infinite tets share their faces through the infinite vertex: match by vertex set. */
    for (int x = 1; x < 5; x++)
        for (int fx = 0; fx < 4; fx++) {
            const int32_t *vx = m->tets[t[x]].v;
            if (vx[fx] == FM_VINF)
                continue;
            for (int y = x + 1; y < 5; y++)
                for (int fy = 0; fy < 4; fy++) {
                    const int32_t *vy = m->tets[t[y]].v;
                    if (vy[fy] == FM_VINF)
                        continue;
                    int shared = 0;
                    for (int i = 0; i < 4; i++)
                        for (int j = 0; j < 4; j++)
                            if (i != fx && j != fy && vx[i] == vy[j])
                                shared++;
                    if (shared == 3)
                        fm_tet_link(m, fm_make_ref(t[x], fx), fm_make_ref(t[y], fy));
                }
        }
    if (m->vertex_tet)
        for (int i = 0; i < 4; i++)
            m->vertex_tet[v[i]] = t[0];
    return FM_OK;
}

/* Stores the vertices in insertion order (so that the coordinates of nearby tets are
 * nearby in memory) and remembers each one's caller index as its id. */
static fm_status renumber_vertices(fm_tetmesh *m, int64_t n, int32_t *order, fm_error *error)
{
    double *xyz = fm_big_malloc((size_t)n * 3 * sizeof *xyz);
    int32_t *id = fm_big_malloc((size_t)n * sizeof *id);
    if (!xyz || !id) {
        free(xyz);
        free(id);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory renumbering %lld points", (long long)n);
    }
    for (int64_t i = 0; i < n; i++) {
        memcpy(&xyz[3 * i], &m->xyz[3 * (size_t)order[i]], 3 * sizeof *xyz);
        id[i] = order[i];
        order[i] = (int32_t)i;
    }
    memcpy(m->xyz, xyz, (size_t)n * 3 * sizeof *xyz);
    free(xyz);
    m->vertex_id = id;
    return FM_OK;
}

/* Inserts the vertices order[0..n-1] (order NULL: 0..n-1) in that order. A duplicate v
 * of vertex w is recorded as dup_of[v] = w, or with ids as dup_of[ids[v]] = ids[w]; the
 * other entries of dup_of are left alone. */
static fm_status insert_all(fm_dt *dt, int64_t n, const int32_t *order, fm_progress_fn progress,
                            void *progress_user, int32_t *dup_of, const int32_t *ids,
                            fm_error *error)
{
#define FM_ORDER(i) (order ? order[i] : (int32_t)(i))
    fm_tetmesh *m = dt->mesh;
    fm_status s;
    /* The first four affinely independent points in insertion order. */
    int64_t pick[4] = {0, -1, -1, -1};
    const double *a = fm_vertex(m, FM_ORDER(0));
    for (int64_t i = 1; i < n && pick[3] < 0; i++) {
        const double *x = fm_vertex(m, FM_ORDER(i));
        if (pick[1] < 0) {
            if (!same_point(a, x))
                pick[1] = i;
        } else if (pick[2] < 0) {
            if (!collinear(&m->pred, a, fm_vertex(m, FM_ORDER(pick[1])), x))
                pick[2] = i;
        } else if (fm_orient3d(&m->pred, a, fm_vertex(m, FM_ORDER(pick[1])),
                               fm_vertex(m, FM_ORDER(pick[2])), x) != 0) {
            pick[3] = i;
        }
    }
    if (pick[3] < 0)
        return fm_fail(error, FM_ERR_DEGENERATE_INPUT, -1, -1, -1, -1, -1,
                       "the %lld points are %s: a 3D tetrahedralization needs 4 points that "
                       "are not coplanar",
                       (long long)n,
                       pick[1] < 0 ? "all identical"
                                   : (pick[2] < 0 ? "all collinear" : "all coplanar"));
    int32_t first[4];
    for (int k = 0; k < 4; k++)
        first[k] = FM_ORDER(pick[k]);
    if (fm_orient3d(&m->pred, fm_vertex(m, first[0]), fm_vertex(m, first[1]),
                    fm_vertex(m, first[2]), fm_vertex(m, first[3])) < 0) {
        int32_t tmp = first[0];
        first[0] = first[1];
        first[1] = tmp;
    }
    s = make_first_tet(m, first, error);
    if (s != FM_OK)
        return s;
    dt->hint = 0;
    /* While building, only the new point's hint is kept (the others would be random
     * writes per new tet); all hints are recomputed in one pass at the end. */
    int saved_hints = dt->all_hints;
    dt->all_hints = 0;
    for (int64_t i = 0; i < n; i++) {
        if (i == pick[0] || i == pick[1] || i == pick[2] || i == pick[3])
            continue;
        const int32_t v = FM_ORDER(i);
        int32_t dup;
        s = fm_dt_insert(dt, v, &dup, error);
        if (s != FM_OK)
            return s;
        if (dup >= 0) {
            if (ids)
                dup_of[ids[v]] = ids[dup];
            else
                dup_of[v] = dup;
        }
        if (progress && (i & 0xFFFF) == 0 &&
            progress(progress_user, FM_STAGE_DELAUNAY, (double)i / (double)n))
            return fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1,
                           "aborted after inserting %lld of %lld points", (long long)i,
                           (long long)n);
    }
    dt->all_hints = saved_hints;
    if (!dt->skip_final_hints)
        fm_tetmesh_rebuild_hints(m);
    return FM_OK;
#undef FM_ORDER
}

fm_status fm_dt_build(fm_dt *dt, int64_t n, uint64_t seed, int renumber, fm_progress_fn progress,
                      void *progress_user, int32_t *dup_of, fm_error *error)
{
    fm_tetmesh *m = dt->mesh;
    int32_t *order = fm_big_malloc((size_t)(n > 0 ? n : 1) * sizeof *order);
    if (!order)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory ordering %lld points", (long long)n);
    fm_status s = fm_brio_hilbert_order(m->xyz, n, seed, order, error);
    if (s == FM_OK && renumber)
        s = renumber_vertices(m, n, order, error);
    if (s == FM_OK) {
        for (int64_t i = 0; i < n; i++)
            dup_of[i] = (int32_t)i;
        s = insert_all(dt, n, order, progress, progress_user, dup_of, NULL, error);
    }
    free(order);
    return s;
}

fm_status fm_dt_insert_points(fm_dt *dt, int64_t n, fm_progress_fn progress, void *progress_user,
                              int32_t *dup_of, const int32_t *ids, fm_error *error)
{
    return insert_all(dt, n, NULL, progress, progress_user, dup_of, ids, error);
}
