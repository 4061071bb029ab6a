/*
 * validate_regions.c -- the validation's checks of the region boundaries (see
 * validate_internal.h): closure, consistent labels and orientation, positive volumes.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kernel/radix.h"
#include "model/validate_internal.h"

/* What one region sees of one edge: how often its boundary uses it, the balance of
 * directions once every face is turned to face out of the region, and a face. */
typedef struct region_use {
    int32_t region;
    int64_t count, balance, face;
} region_use;

/* Gathers, for edge e, the per-region uses of the labelled model into r (capacity at
 * least twice the edge's uses). Dangling faces are skipped: counted from both sides
 * they add nothing to the count's parity nor to the balance. */
static int64_t edge_region_uses(const fm_model *m, const fm_model_edges *e, int64_t edge,
                                region_use *r)
{
    int64_t nr = 0;
    for (int64_t u = e->use_offsets[edge]; u < e->use_offsets[edge + 1]; u++) {
        const int64_t f = e->use_faces[u];
        const int32_t rp = m->region_positive[f], rn = m->region_negative[f];
        if (rp == rn)
            continue;
        /* The normal points to rp: as seen from rn it already faces out, as seen from
         * rp it must be reversed. */
        const int32_t side_region[2] = {rn, rp};
        const int side_dir[2] = {e->use_direction[u], -e->use_direction[u]};
        for (int s = 0; s < 2; s++) {
            if (side_region[s] < 0)
                continue;
            int64_t k = 0;
            while (k < nr && r[k].region != side_region[s])
                k++;
            if (k == nr)
                r[nr++] = (region_use){side_region[s], 0, 0, f};
            r[k].count++;
            r[k].balance += side_dir[s];
        }
    }
    return nr;
}

static int64_t max_uses(const fm_model_edges *e)
{
    int64_t mu = 1;
    for (int64_t i = 0; i < e->count; i++)
        if (e->use_offsets[i + 1] - e->use_offsets[i] > mu)
            mu = e->use_offsets[i + 1] - e->use_offsets[i];
    return mu;
}

/* The message for region `region` whose boundary uses edge `edge` `count` times, an odd
 * number, face `face` among them. */
static fm_status open_edge(fm_check_ctx *c, const fm_model_edges *e, int64_t edge, int64_t region,
                           int64_t count, int64_t face)
{
    const int64_t a = e->vertices[2 * edge], b = e->vertices[2 * edge + 1];
    const double *pa = X(c, a), *pb = X(c, b);
    return fm_fail(c->error, FM_ERR_OPEN_REGION, face, -1, a, frag(c, face), region,
                   "region %lld is not closed: its boundary uses edge %lld-%lld (vertex %lld "
                   "at (%.17g, %.17g, %.17g), vertex %lld at (%.17g, %.17g, %.17g)) %lld "
                   "time%s, an odd number (face %lld of fragment %d is one of them): a face "
                   "is missing or a hole is there",
                   (long long)region, (long long)a, (long long)b, (long long)a, pa[0], pa[1],
                   pa[2], (long long)b, pb[0], pb[1], pb[2], (long long)count,
                   count == 1 ? "" : "s", (long long)face, frag(c, face));
}

/* The message for an unlabelled model whose faces enclose nothing, at free edge `edge`. */
static fm_status encloses_nothing(fm_check_ctx *c, const fm_model_edges *e, int64_t edge)
{
    const int64_t a = e->vertices[2 * edge], b = e->vertices[2 * edge + 1];
    const int64_t face = e->use_faces[e->use_offsets[edge]];
    const double *pa = X(c, a), *pb = X(c, b);
    return fm_fail(c->error, FM_ERR_OPEN_REGION, face, -1, a, frag(c, face), -1,
                   "the unlabelled model is not closed: its faces enclose no region (taken "
                   "away one by one, each has a side that no face left shares when its turn "
                   "comes); edge %lld-%lld (vertex %lld at (%.17g, %.17g, %.17g), vertex "
                   "%lld at (%.17g, %.17g, %.17g)) is used by face %lld of fragment %d only: "
                   "a face is missing or a hole is there",
                   (long long)a, (long long)b, (long long)a, pa[0], pa[1], pa[2],
                   (long long)b, pb[0], pb[1], pb[2], (long long)face, frag(c, face));
}

/* Unlabelled: the regions are whatever the faces enclose, found by flood fill, and an
 * edge may be used by any number of faces (3 where two boxes share a face, 1 on the
 * free border of a sheet). A face with a free edge (an edge no other face uses)
 * separates nothing, since its two sides meet around that edge; taking it away changes
 * none of the parts of space the other faces bound. Taking such faces away one after
 * another therefore leaves exactly the parts of space of the whole model, and when no
 * face is left there is one part, the unbounded one: the model encloses nothing. A face
 * taken away is dangling in the part that holds it; which part that is, a region or the
 * outside, is for the flood fill of classification to decide. */
static fm_status check_unlabelled_closure(fm_check_ctx *c, const fm_model_edges *e)
{
    const fm_model *m = c->m;
    int64_t first_free = -1;
    for (int64_t i = 0; i < e->count && first_free < 0; i++)
        if (e->use_offsets[i + 1] - e->use_offsets[i] == 1)
            first_free = i;
    if (first_free < 0)
        return FM_OK;
    /* the edges of face f are face_edges[face_offsets[f] ..), one per polygon side */
    int64_t *face_edges = malloc((size_t)m->num_face_vertices * sizeof *face_edges);
    int64_t *left = malloc((size_t)e->count * sizeof *left);
    int64_t *stack = malloc((size_t)e->count * sizeof *stack);
    int64_t *filled = calloc((size_t)m->num_faces, sizeof *filled);
    unsigned char *gone = calloc((size_t)m->num_faces, 1);
    fm_status st = FM_OK;
    if (!face_edges || !left || !stack || !filled || !gone) {
        st = no_memory(c, "the closure of the unlabelled model");
        goto done;
    }
    int64_t top = 0, remaining = m->num_faces;
    for (int64_t i = 0; i < e->count; i++) {
        left[i] = e->use_offsets[i + 1] - e->use_offsets[i];
        if (left[i] == 1)
            stack[top++] = i;
        for (int64_t u = e->use_offsets[i]; u < e->use_offsets[i + 1]; u++) {
            const int64_t f = e->use_faces[u];
            face_edges[m->face_offsets[f] + filled[f]++] = i;
        }
    }
    /* An edge enters the stack when its count of faces left reaches 1, which happens
     * at most once as the count only falls; it may have fallen to 0 by its turn. */
    while (top > 0) {
        const int64_t i = stack[--top];
        if (left[i] != 1)
            continue;
        int64_t f = -1;
        for (int64_t u = e->use_offsets[i]; u < e->use_offsets[i + 1] && f < 0; u++)
            if (!gone[e->use_faces[u]])
                f = e->use_faces[u];
        gone[f] = 1;
        remaining--;
        for (int64_t k = m->face_offsets[f]; k < m->face_offsets[f + 1]; k++)
            if (--left[face_edges[k]] == 1)
                stack[top++] = face_edges[k];
    }
    if (remaining == 0)
        st = encloses_nothing(c, e, first_free);
done:
    free(face_edges);
    free(left);
    free(stack);
    free(filled);
    free(gone);
    return st;
}

fm_status fm_check_closure(fm_check_ctx *c, const fm_model_edges *e, int unlabelled)
{
    if (unlabelled)
        return check_unlabelled_closure(c, e);
    region_use *r = malloc((size_t)(2 * max_uses(e)) * sizeof *r);
    if (!r)
        return no_memory(c, "region closure");
    fm_status st = FM_OK;
    for (int64_t i = 0; i < e->count && st == FM_OK; i++) {
        const int64_t nr = edge_region_uses(c->m, e, i, r);
        for (int64_t k = 0; k < nr; k++)
            if (r[k].count % 2) {
                st = open_edge(c, e, i, r[k].region, r[k].count, r[k].face);
                break;
            }
    }
    free(r);
    return st;
}

typedef struct frag_key {
    int32_t fragment;
    int64_t face;
} frag_key;

static int cmp_frag_key(const void *a, const void *b)
{
    const frag_key *x = a, *y = b;
    if (x->fragment != y->fragment)
        return x->fragment < y->fragment ? -1 : 1;
    return (x->face > y->face) - (x->face < y->face);
}

fm_status fm_check_fragment_pairs(fm_check_ctx *c)
{
    const fm_model *m = c->m;
    frag_key *k = malloc((size_t)m->num_faces * sizeof *k);
    if (!k)
        return no_memory(c, "fragment labels");
    if (m->num_faces <= (int64_t)UINT32_MAX) {
        /* a stable radix sort by fragment of the faces in order: (fragment, face) order */
        uint64_t *w = malloc((size_t)(2 * m->num_faces + 1) * sizeof *w);
        if (!w) {
            free(k);
            return no_memory(c, "fragment labels");
        }
        for (int64_t f = 0; f < m->num_faces; f++)
            w[f] = (uint64_t)((uint32_t)m->fragment[f] ^ 0x80000000u) << 32 | (uint64_t)f;
        const uint64_t *sorted = fm_radix_sort_packed(w, w + m->num_faces, m->num_faces, 32, 32);
        for (int64_t i = 0; i < m->num_faces; i++) {
            const int64_t f = (int64_t)(sorted[i] & 0xFFFFFFFFu);
            k[i] = (frag_key){m->fragment[f], f};
        }
        free(w);
    } else {
        for (int64_t f = 0; f < m->num_faces; f++)
            k[f] = (frag_key){m->fragment[f], f};
        qsort(k, (size_t)m->num_faces, sizeof *k, cmp_frag_key);
    }
    fm_status st = FM_OK;
    int64_t first = 0;
    for (int64_t i = 1; i < m->num_faces; i++) {
        if (k[i].fragment != k[i - 1].fragment) {
            first = i;
            continue;
        }
        const int64_t f0 = k[first].face, f = k[i].face;
        if (m->region_positive[f] == m->region_positive[f0] &&
            m->region_negative[f] == m->region_negative[f0])
            continue;
        st = fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, f, f0, -1, frag(c, f), -1,
                     "face %lld of fragment %d has regions (positive %d, negative %d) but face "
                     "%lld of the same fragment has (%d, %d): every face of a fragment carries "
                     "the same pair",
                     (long long)f, frag(c, f), (int)m->region_positive[f],
                     (int)m->region_negative[f], (long long)f0, (int)m->region_positive[f0],
                     (int)m->region_negative[f0]);
        break;
    }
    free(k);
    return st;
}

fm_status fm_check_fragment_orientation(fm_check_ctx *c, const fm_model_edges *e)
{
    const fm_model *m = c->m;
    for (int64_t i = 0; i < e->count; i++) {
        const int64_t u0 = e->use_offsets[i], u1 = e->use_offsets[i + 1];
        for (int64_t u = u0; u < u1; u++) {
            const int64_t f = e->use_faces[u];
            /* Only a fragment that uses the edge exactly twice (a manifold seam inside the
             * fragment) has a defined coherent orientation there. */
            int64_t same = 0, other = -1;
            for (int64_t w = u0; w < u1; w++)
                if (w != u && m->fragment[e->use_faces[w]] == m->fragment[f]) {
                    same++;
                    other = w;
                }
            if (same != 1 || other < u || e->use_direction[other] != e->use_direction[u])
                continue;
            const int64_t g = e->use_faces[other];
            const int64_t a = e->vertices[2 * i + (e->use_direction[u] > 0 ? 0 : 1)];
            const int64_t b = e->vertices[2 * i + (e->use_direction[u] > 0 ? 1 : 0)];
            return fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, f, g, a, frag(c, f), -1,
                           "faces %lld and %lld of fragment %d are oriented inconsistently: both "
                           "run along edge %lld -> %lld in the same direction, so their normals "
                           "(and region sides) disagree",
                           (long long)f, (long long)g, frag(c, f), (long long)a, (long long)b);
        }
    }
    return FM_OK;
}

fm_status fm_check_region_orientation(fm_check_ctx *c, const fm_model_edges *e)
{
    region_use *r = malloc((size_t)(2 * max_uses(e)) * sizeof *r);
    if (!r)
        return no_memory(c, "region orientation");
    fm_status st = FM_OK;
    for (int64_t i = 0; i < e->count && st == FM_OK; i++) {
        const int64_t nr = edge_region_uses(c->m, e, i, r);
        for (int64_t k = 0; k < nr; k++) {
            if (r[k].balance == 0)
                continue;
            const int64_t a = e->vertices[2 * i], b = e->vertices[2 * i + 1];
            const int64_t fwd = (r[k].count + r[k].balance) / 2, back = r[k].count - fwd;
            const double *pa = X(c, a);
            st = fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, r[k].face, -1, a,
                         frag(c, r[k].face), r[k].region,
                         "the labels of region %d contradict each other at edge %lld-%lld (vertex "
                         "%lld at (%.17g, %.17g, %.17g)): turned to face out of the region, its "
                         "boundary runs %lld time%s %lld -> %lld and %lld time%s back; a face "
                         "there (e.g. face %lld of fragment %d) has its regions on the wrong sides",
                         (int)r[k].region, (long long)a, (long long)b, (long long)a, pa[0], pa[1],
                         pa[2], (long long)fwd, fwd == 1 ? "" : "s", (long long)a, (long long)b,
                         (long long)back, back == 1 ? "" : "s", (long long)r[k].face,
                         frag(c, r[k].face));
            break;
        }
    }
    free(r);
    return st;
}

static int64_t region_slot(const int32_t *ids, int64_t n, int32_t r)
{
    int64_t lo = 0, hi = n;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (ids[mid] < r)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* Adds x to the compensated sum (s, comp) (Neumaier), so that the volume of a small
 * region inside a large model is not lost to cancellation. */
static void add_compensated(double *s, double *comp, double x)
{
    const double t = *s + x;
    if (fabs(*s) >= fabs(x))
        *comp += (*s - t) + x;
    else
        *comp += (x - t) + *s;
    *s = t;
}

fm_status fm_check_volumes(fm_check_ctx *c, const fm_model_triangles *t)
{
    const fm_model *m = c->m;
    int32_t *ids = malloc((size_t)(2 * m->num_faces) * sizeof(int32_t));
    double *vol = NULL;
    int64_t *bounding = NULL;
    fm_status st = FM_OK;
    if (!ids) {
        st = no_memory(c, "region volumes");
        goto done;
    }
    int64_t n = 0;
    for (int64_t f = 0; f < m->num_faces; f++) {
        if (m->region_positive[f] >= 0)
            ids[n++] = m->region_positive[f];
        if (m->region_negative[f] >= 0)
            ids[n++] = m->region_negative[f];
    }
    /* the distinct ids, ascending (the ids are >= 0, below 2^31) */
    uint64_t *w = malloc((size_t)(2 * n + 1) * sizeof *w);
    if (!w) {
        st = no_memory(c, "region volumes");
        goto done;
    }
    for (int64_t i = 0; i < n; i++)
        w[i] = (uint64_t)ids[i];
    const uint64_t *sorted = fm_radix_sort_packed(w, w + n, n, 0, 31);
    int64_t nr = 0;
    for (int64_t i = 0; i < n; i++)
        if (i == 0 || sorted[i] != sorted[i - 1])
            ids[nr++] = (int32_t)sorted[i];
    free(w);
    vol = calloc((size_t)(2 * nr + 1), sizeof(double));
    bounding = malloc((size_t)(nr + 1) * sizeof(int64_t));
    if (!vol || !bounding) {
        st = no_memory(c, "region volumes");
        goto done;
    }
    for (int64_t r = 0; r < nr; r++)
        bounding[r] = -1;
    /* Centre the coordinates on the bounding box for accuracy; the exact sum does not
     * depend on the translation because every region boundary is closed. */
    double lo[3], hi[3], centre[3];
    for (int k = 0; k < 3; k++) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (int64_t i = 0; i < m->num_face_vertices; i++) {
        const double *x = X(c, m->face_vertices[i]);
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], x[k]);
            hi[k] = fmax(hi[k], x[k]);
        }
    }
    double extent = 0;
    for (int k = 0; k < 3; k++) {
        centre[k] = 0.5 * lo[k] + 0.5 * hi[k];
        extent = fmax(extent, hi[k] - lo[k]);
    }
    /* Scale by a power of two (exact) so that the model's extent is about 1: the cubes of
     * coordinates of 1e300 would overflow and those of 1e-300 underflow. */
    int scale_exp = 0;
    if (extent > 0 && isfinite(extent))
        frexp(extent, &scale_exp);
    /* ldexp(x, -scale_exp) is x times 2^-scale_exp, and both round the exact product once,
     * whenever 2^-scale_exp is a double (-scale_exp in [-1074, 1023]): the product then
     * gives the same bits without a call per coordinate. */
    const int by_product = scale_exp >= -1023 && scale_exp <= 1074;
    const double factor = by_product ? ldexp(1.0, -scale_exp) : 1.0;
    for (int64_t i = 0; i < t->count; i++) {
        const int64_t f = t->face[i];
        const int32_t rp = m->region_positive[f], rn = m->region_negative[f];
        if (rp == rn)
            continue;
        double q[3][3];
        for (int v = 0; v < 3; v++)
            for (int k = 0; k < 3; k++) {
                const double d = X(c, t->vertices[3 * i + v])[k] - centre[k];
                q[v][k] = by_product ? d * factor : ldexp(d, -scale_exp);
            }
        const double det = q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1]) +
                           q[0][1] * (q[1][2] * q[2][0] - q[1][0] * q[2][2]) +
                           q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]);
        if (rn >= 0) {
            const int64_t s = region_slot(ids, nr, rn);
            add_compensated(&vol[2 * s], &vol[2 * s + 1], det / 6.0);
            if (bounding[s] < 0)
                bounding[s] = f;
        }
        if (rp >= 0) {
            const int64_t s = region_slot(ids, nr, rp);
            add_compensated(&vol[2 * s], &vol[2 * s + 1], -det / 6.0);
            if (bounding[s] < 0)
                bounding[s] = f;
        }
    }
    for (int64_t s = 0; s < nr; s++) {
        const double v = vol[2 * s] + vol[2 * s + 1];
        if (bounding[s] < 0) {
            st = fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, -1, -1, -1, -1, ids[s],
                         "region %d is bounded by no face: it appears only on dangling faces "
                         "(the same region on both sides), so it encloses no volume",
                         (int)ids[s]);
            break;
        }
        if (v <= 0) {
            const int64_t f = bounding[s];
            st = fm_fail(c->error, FM_ERR_CONTRADICTING_LABELS, f, -1, -1, frag(c, f), ids[s],
                         "region %d has volume %.9g <= 0 by the divergence theorem: its labels "
                         "are on the wrong sides (the normal of a face points to RegionPositive; "
                         "e.g. face %lld of fragment %d names region %d on its %s side)",
                         (int)ids[s], ldexp(v, 3 * scale_exp), (long long)f, frag(c, f),
                         (int)ids[s],
                         m->region_positive[f] == ids[s] ? "positive" : "negative");
            break;
        }
    }
done:
    free(ids);
    free(vol);
    free(bounding);
    return st;
}
