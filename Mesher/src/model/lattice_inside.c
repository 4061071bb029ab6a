/*
 * lattice_inside.c -- the inside test (see lattice.h): which region a candidate lies in,
 * from the first triangle a ray from it meets (labelled models: the label on the
 * candidate's side, exact orient3d; a dangling face gives its one region), or from the
 * parity of the crossings (unlabelled).
 *
 * Hits are found exactly (fm_segment_triangle). Rays run along +x, one per lattice line
 * (all candidates with the same J, K share it), so the work is per line, not per point;
 * only the order of the crossings along the ray is taken from doubles, and any case where
 * that order is within the rounding slack, or where the ray meets an edge, a vertex or a
 * face's plane, is cast again from the point itself in slightly tilted directions. A
 * point no ray resolves is dropped: leaving a lattice point out is always safe.
 */
#include "model/lattice_internal.h"

/* A crossing whose triangle normal makes |cos| < this with the ray is grazing: its
 * abscissa is ill-conditioned, so it counts as an uncertain event. */
#define LATTICE_GRAZING 1e-6
/* Tilted re-casts: the far end is offset sideways by these fractions of the local
 * spacing (irrational-looking, so that structured models do not line up with them). */
#define LATTICE_RECASTS 4
static const double recast_offset[LATTICE_RECASTS][2] = {
    {0.2718281828, 0.3141592654}, {-0.4142135624, 0.1732050808},
    {0.1618033989, -0.3316624790}, {-0.2236067977, -0.2645751311}};

static int push_event(ray_event **v, int64_t *n, int64_t *cap, ray_event ev)
{
    if (*n == *cap) {
        int64_t nc = *cap ? 2 * *cap : 64;
        ray_event *w = realloc(*v, (size_t)nc * sizeof *w);
        if (!w)
            return -1;
        *v = w;
        *cap = nc;
    }
    (*v)[(*n)++] = ev;
    return 0;
}

/* The sign of orient2d_axis(u, v, p, 0) (the yz plane) when the double filter of
 * predicates.h certifies it, else 0. */
static int yz_sign(const double *u, const double *v, const double *p)
{
    const double l = (u[1] - p[1]) * (v[2] - p[2]);
    const double r = (u[2] - p[2]) * (v[1] - p[1]);
    const double det = l - r;
    const double bound = FM_O2D_BOUND * (fabs(l) + fabs(r));
    return det > bound ? 1 : (-det > bound ? -1 : 0);
}

/* fm_segment_triangle for an axial ray, where most answers follow from the yz plane:
 * with q - p0 = (dx, 0, 0), dx > 0, the edge tets of the exact test are
 * orient3d(p0, q, u, v) = dx * orient2d_axis(u, v, p0, 0), so their signs are those of
 * the triangle's edges seen from the line in yz. Mixed non-zero signs: the line misses
 * the triangle, which fm_segment_triangle reports as DISJOINT whatever the end tests
 * (both ends on the plane would make all three zero). One non-zero sign: the line meets
 * the triangle's plane inside the triangle, at an x within the triangle's range, hence
 * strictly between p0 and q: CROSS. Any sign the filter cannot certify goes to the exact
 * test, so the answer is always fm_segment_triangle's. */
static fm_seg_tri axial_segment_triangle(fm_predicates *pred, const double *p0, const double *q,
                                         const double *a, const double *b, const double *d)
{
    const int s0 = yz_sign(a, b, p0), s1 = yz_sign(b, d, p0), s2 = yz_sign(d, a, p0);
    if (s0 && s1 && s2)
        return s0 == s1 && s1 == s2 ? FM_ST_CROSS : FM_ST_DISJOINT;
    if ((s0 > 0 || s1 > 0 || s2 > 0) && (s0 < 0 || s1 < 0 || s2 < 0))
        return FM_ST_DISJOINT;
    return fm_segment_triangle(pred, p0, q, a, b, d);
}

static int ray_visit(void *user, int64_t t)
{
    ray *r = user;
    const lattice_ctx *c = r->c;
    const double *a = tri_vertex(c, t, 0), *b = tri_vertex(c, t, 1), *d = tri_vertex(c, t, 2);
    const fm_seg_tri hit = r->axial ? axial_segment_triangle(c->pred, r->p0, r->q, a, b, d)
                                    : fm_segment_triangle(c->pred, r->p0, r->q, a, b, d);
    if (hit == FM_ST_DISJOINT)
        return 0;
    ray_event ev;
    ev.tri = t;
    ev.xlo = min_d(a[0], min_d(b[0], d[0]));
    ev.xhi = max_d(a[0], max_d(b[0], d[0]));
    ev.x = ev.xlo;
    int sharp = 0;
    if (hit == FM_ST_CROSS) {
        double u[3], v[3], n[3], dir[3], ap[3];
        for (int k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            v[k] = d[k] - a[k];
            dir[k] = r->q[k] - r->p0[k];
            ap[k] = a[k] - r->p0[k];
        }
        n[0] = u[1] * v[2] - u[2] * v[1];
        n[1] = u[2] * v[0] - u[0] * v[2];
        n[2] = u[0] * v[1] - u[1] * v[0];
        const double nd = dot3(n, dir);
        if (fabs(nd) >= LATTICE_GRAZING * sqrt(dot3(n, n) * dot3(dir, dir))) {
            double tt = dot3(n, ap) / nd;
            tt = min_d(max_d(tt, 0.0), 1.0);
            ev.x = r->p0[0] + tt * dir[0];
            sharp = 1;
        }
    }
    int bad = sharp ? push_event(&r->sharp, &r->nsharp, &r->capsharp, ev)
                    : push_event(&r->fuzzy, &r->nfuzzy, &r->capfuzzy, ev);
    if (bad) {
        r->oom = 1;
        return 1;
    }
    return 0;
}

static int cmp_event(const void *x, const void *y)
{
    const ray_event *a = x, *b = y;
    if (a->x != b->x)
        return a->x < b->x ? -1 : 1;
    return (a->tri > b->tri) - (a->tri < b->tri);
}

/* Collects the triangles the segment p0 q meets, sharp crossings sorted along x. */
static int cast(ray *r)
{
    r->nsharp = r->nfuzzy = 0;
    r->oom = 0;
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = min_d(r->p0[a], r->q[a]);
        hi[a] = max_d(r->p0[a], r->q[a]);
    }
    fm_octree_query(r->c->tree, lo, hi, ray_visit, r);
    if (r->oom)
        return -1;
    if (r->nsharp > 1)
        qsort(r->sharp, (size_t)r->nsharp, sizeof *r->sharp, cmp_event);
    return 0;
}

/* The region of point p (abscissa p[0]) on the ray r, which runs along +x through p:
 * a region id, FM_EXTERIOR, or REGION_AMBIGUOUS when the doubles cannot tell. cur: NULL,
 * or the cursor of r's points so far (in increasing x). */
int32_t fm_lattice_region_on_ray(const ray *r, const double *p, ray_cursor *cur)
{
    const lattice_ctx *c = r->c;
    const double px = p[0], slack = c->slack;
    /* the first sharp crossing beyond px - slack */
    int64_t lo = 0, hi = r->nsharp;
    if (cur) {
        lo = cur->first;
        while (lo < hi && !(r->sharp[lo].x > px - slack))
            lo++;
        cur->first = lo;
    } else
        while (lo < hi) {
            const int64_t mid = lo + (hi - lo) / 2;
            if (r->sharp[mid].x > px - slack)
                hi = mid;
            else
                lo = mid + 1;
        }
    const int64_t first = lo;
    if (first < r->nsharp && r->sharp[first].x <= px + slack)
        return REGION_AMBIGUOUS;
    if (!c->labelled) {
        for (int64_t i = 0; i < r->nfuzzy; i++)
            if (r->fuzzy[i].xhi + slack >= px)
                return REGION_AMBIGUOUS;
        return ((r->nsharp - first) & 1) ? 0 : FM_EXTERIOR;
    }
    double xend = INFINITY;
    if (first < r->nsharp) {
        xend = r->sharp[first].x + slack;
        if (first + 1 < r->nsharp && r->sharp[first + 1].x < xend)
            return REGION_AMBIGUOUS;
    }
    for (int64_t i = 0; i < r->nfuzzy; i++)
        if (r->fuzzy[i].xhi + slack >= px && r->fuzzy[i].xlo - slack <= xend)
            return REGION_AMBIGUOUS;
    if (first == r->nsharp)
        return FM_EXTERIOR;
    const int64_t t = r->sharp[first].tri;
    int o;
    if (cur && cur->side_first == first)
        o = cur->side;
    else {
        o = fm_orient3d(c->pred, tri_vertex(c, t, 0), tri_vertex(c, t, 1), tri_vertex(c, t, 2),
                        p);
        if (cur && o != 0) {
            cur->side_first = first;
            cur->side = o;
        }
    }
    if (o == 0)
        return REGION_AMBIGUOUS;
    const int64_t f = c->tris->face[t];
    return o > 0 ? c->m->region_positive[f] : c->m->region_negative[f];
}

/* Re-casts from p itself in tilted directions until one decides. */
int32_t fm_lattice_region_by_recast(ray *r, const double *p, double s, double xfar)
{
    for (int k = 0; k < LATTICE_RECASTS; k++) {
        memcpy(r->p0, p, sizeof r->p0);
        r->q[0] = xfar;
        r->q[1] = p[1] + recast_offset[k][0] * s;
        r->q[2] = p[2] + recast_offset[k][1] * s;
        if (cast(r) < 0)
            return INT32_MIN;
        const int32_t reg = fm_lattice_region_on_ray(r, p, NULL);
        if (reg != REGION_AMBIGUOUS)
            return reg;
    }
    return REGION_AMBIGUOUS;
}

static int slab_visit(void *user, int64_t t)
{
    slab *sl = user;
    if (!push_index(&sl->v, &sl->n, &sl->cap, t)) {
        sl->oom = 1;
        return 1;
    }
    return 0;
}

/* The first J in [jmin, jmax] with world y >= y, or jmax + 1. */
static int64_t entry_line(const lattice_ctx *c, const slab *sl, double y)
{
    const double f = ceil((y - c->origin[1]) / c->unit);
    int64_t j = f < (double)sl->jmin ? sl->jmin : (f > (double)sl->jmax + 1 ? sl->jmax + 1 : (int64_t)f);
    while (j > sl->jmin && c->origin[1] + c->unit * (double)(j - 1) >= y)
        j--;
    while (j <= sl->jmax && c->origin[1] + c->unit * (double)j < y)
        j++;
    return j;
}

/* Gathers the triangles for the lines at height z whose rays run over [x0, x1]. */
int fm_lattice_slab_gather(const lattice_ctx *c, slab *sl, double x0, double x1, double z)
{
    sl->n = sl->next = sl->nactive = 0;
    sl->oom = 0;
    const double lo[3] = {x0, c->lo[1], z}, hi[3] = {x1, c->hi[1], z};
    fm_octree_query(c->tree, lo, hi, slab_visit, sl);
    if (sl->oom)
        return -1;
    if (sl->capall < sl->n) {
        const size_t bytes = (size_t)sl->cap * sizeof(int64_t);
        int64_t *a = realloc(sl->active, bytes), *en = a ? realloc(sl->enter, bytes) : NULL;
        if (a)
            sl->active = a;
        if (en)
            sl->enter = en;
        int64_t *tm = en ? realloc(sl->tmp, bytes) : NULL;
        if (!tm)
            return -1;
        sl->tmp = tm;
        sl->capall = sl->cap;
    }
    const int64_t lines = (int64_t)sl->jmax - sl->jmin + 2;
    memset(sl->start, 0, (size_t)(lines + 1) * sizeof *sl->start);
    for (int64_t i = 0; i < sl->n; i++) {
        const int64_t k = entry_line(c, sl, tri_box(c, sl->v[i])[1]) - sl->jmin;
        sl->enter[i] = k;
        sl->start[k + 1]++;
    }
    for (int64_t k = 0; k < lines; k++)
        sl->start[k + 1] += sl->start[k];
    for (int64_t i = 0; i < sl->n; i++)
        sl->tmp[sl->start[sl->enter[i]]++] = sl->v[i];
    /* start[k] is now the end of line k's entries; those of the last (never) are dropped */
    sl->n = lines > 1 ? sl->start[lines - 2] : 0;
    int64_t *w = sl->v;
    sl->v = sl->tmp;
    sl->tmp = w;
    return 0;
}

/* The cast of line r (its p0, q at height y of the slab, line index j; lines come in
 * increasing j): as cast(), from the slab. */
int fm_lattice_cast_line(ray *r, slab *sl, double y, int32_t j)
{
    r->nsharp = r->nfuzzy = 0;
    r->oom = 0;
    /* start[k] ends line k's entries (slab_gather) */
    const int64_t end = sl->start[j - sl->jmin];
    while (sl->next < end)
        sl->active[sl->nactive++] = sl->v[sl->next++];
    int64_t keep = 0;
    for (int64_t i = 0; i < sl->nactive; i++) {
        const int64_t t = sl->active[i];
        if (tri_box(r->c, t)[4] < y)
            continue; /* passed for good */
        sl->active[keep++] = t;
        if (ray_visit(r, t))
            return -1;
    }
    sl->nactive = keep;
    if (r->nsharp > 1)
        qsort(r->sharp, (size_t)r->nsharp, sizeof *r->sharp, cmp_event);
    return 0;
}
