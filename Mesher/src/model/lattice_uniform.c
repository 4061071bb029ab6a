/*
 * lattice_uniform.c -- the cubic and hexagonal (bcc) lattices' candidates (see lattice.h
 * for the lattices, lattice_internal.h for the parts): the grid points of the index
 * range that covers the bounding box, one plane K at a time, each with spacing h.
 */
#include "model/lattice_internal.h"

static int push_candidate(cand_buf *b, const int32_t ijk[3], double s)
{
    if (!fm_grow((void **)&b->v, &b->cap, b->n + 1, sizeof *b->v))
        return -1;
    memcpy(b->v[b->n].ijk, ijk, sizeof b->v[b->n].ijk);
    b->v[b->n++].s = s;
    return 0;
}

/* The index range [-n, n] along axis a that covers the box (points outside are filtered
 * by coordinates afterwards). */
static int64_t half_range(const lattice_ctx *c, int a)
{
    double half = 0.5 * (c->hi[a] - c->lo[a]);
    double n = floor(half / c->unit) + 1;
    return n < (double)LATTICE_COORD_LIMIT ? (int64_t)n : LATTICE_COORD_LIMIT;
}

/* The index ranges [-n, n] of the uniform lattice, with the checks on its size. */
static fm_status uniform_range(lattice_ctx *c, int bcc, int64_t n[3], fm_error *e)
{
    double total = 1;
    for (int a = 0; a < 3; a++) {
        n[a] = half_range(c, a);
        if (n[a] >= LATTICE_COORD_LIMIT - 1)
            return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                           "lattice spacing %g is too small for the model's extent %g along "
                           "axis %d", c->h / c->scale, (c->hi[a] - c->lo[a]) / c->scale, a);
        total *= (double)(2 * n[a] + 1);
    }
    if (bcc)
        total /= 4; /* a quarter of the half-unit grid: all even or all odd */
    if (total > (double)FM_LATTICE_MAX_CANDIDATES)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "lattice spacing %g gives about %.3g candidate points (at most %lld "
                       "are supported): use a larger spacing",
                       c->h / c->scale, total, (long long)FM_LATTICE_MAX_CANDIDATES);
    if (c->par->memory_limit && total * sizeof(candidate) > (double)c->par->memory_limit)
        return fm_fail(e, FM_ERR_MEMORY_LIMIT, -1, -1, -1, -1, -1,
                       "the lattice of spacing %g (about %.3g candidates) exceeds the memory "
                       "limit of %llu bytes", c->h / c->scale, total,
                       (unsigned long long)c->par->memory_limit);
    return FM_OK;
}

/* The uniform source: every plane of [-n[2], n[2]]. */
fm_status fm_lattice_uniform_source(lattice_ctx *c, int bcc, cand_source *src, fm_error *e)
{
    fm_status s = uniform_range(c, bcc, src->n, e);
    if (s != FM_OK)
        return s;
    src->bcc = bcc;
    src->kbegin = src->k = -src->n[2];
    src->kend = src->n[2] + 1;
    bbox_index_range(c, LATTICE_COORD_LIMIT, src->blo, src->bhi);
    for (int a = 0; a < 3; a++) {
        src->blo[a] = src->blo[a] > -src->n[a] ? src->blo[a] : (int32_t)-src->n[a];
        src->bhi[a] = src->bhi[a] < src->n[a] ? src->bhi[a] : (int32_t)src->n[a];
    }
    src->jlo = (int32_t)-src->n[1];
    src->jhi = (int32_t)src->n[1];
    /* the points of the grid, of one parity on all axes for bcc */
    double total = 0;
    for (int par = 0; par < 2; par++) {
        double prod = 1;
        for (int a = 0; a < 3; a++) {
            const double all = (double)(2 * src->n[a] + 1);
            /* [-n, n] holds n + 1 numbers of n's parity and n of the other */
            prod *= !bcc ? all : (double)(src->n[a] + ((src->n[a] & 1) == par ? 1 : 0));
        }
        total += prod;
        if (!bcc)
            break;
    }
    src->bound = (int64_t)total;
    return FM_OK;
}

/* The candidates of uniform plane K into out: the grid points of [-n, n] (one parity on
 * all axes for bcc) within the box's index range, i.e. exactly those whose world point
 * is inside the bounding box (bbox_index_range). */
int fm_lattice_uniform_plane(const lattice_ctx *c, const cand_source *src, int64_t k, cand_buf *out)
{
    out->n = 0;
    if (k < src->blo[2] || k > src->bhi[2])
        return 0;
    const int64_t step = src->bcc ? 2 : 1;
    int64_t j0 = src->blo[1], i0 = src->blo[0];
    if (src->bcc) { /* J and I of K's parity */
        j0 += (j0 ^ k) & 1;
        i0 += (i0 ^ k) & 1;
    }
    for (int64_t j = j0; j <= src->bhi[1]; j += step)
        for (int64_t i = i0; i <= src->bhi[0]; i += step) {
            const int32_t ijk[3] = {(int32_t)i, (int32_t)j, (int32_t)k};
            if (push_candidate(out, ijk, c->h) < 0)
                return -1;
        }
    return 0;
}
