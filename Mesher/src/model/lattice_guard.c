/*
 * lattice_guard.c -- the guard (see lattice.h): a candidate closer than guard_factor x its
 * local spacing to an input triangle is dropped.
 *
 * The triangle octree gives the triangles whose boxes meet the threshold ball's box; the
 * distance to each is computed in double. That is safe here: the threshold is a quality
 * margin, not a topological decision, so a point whose distance is within rounding
 * (~1e-15 of the model size) of the threshold may go either way without harm, while a
 * point on or near a face (computed distance ~1e-15 of the model size, far below any
 * threshold allowed, see LATTICE_MIN_RELATIVE in lattice.c) is always dropped. The
 * computation is the same sequence of IEEE operations on every run (no contraction, see
 * Mesher/CMakeLists.txt), so the decision is deterministic.
 */
#include "model/lattice_internal.h"

/* ------------------------------------------------------------------------------------
 * Point-triangle distance
 * ---------------------------------------------------------------------------------- */
static double dist2_to(const double *p, const double *a, const double *ab, double u,
                       const double *ac, double w)
{
    double d[3];
    for (int k = 0; k < 3; k++)
        d[k] = p[k] - (a[k] + u * ab[k] + w * ac[k]);
    return dot3(d, d);
}

/* The closest point is found by the Voronoi region of p among the triangle's vertices,
 * edges and interior, from the signs of dot products (the barycentric formulation). */
double fm_point_triangle_distance2(const double *p, const double *a, const double *b,
                                   const double *c)
{
    double ab[3], ac[3], ap[3], bp[3], cp[3];
    for (int k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k];
        ac[k] = c[k] - a[k];
        ap[k] = p[k] - a[k];
        bp[k] = p[k] - b[k];
        cp[k] = p[k] - c[k];
    }
    const double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
    if (d1 <= 0 && d2 <= 0)
        return dot3(ap, ap);
    const double d3 = dot3(ab, bp), d4 = dot3(ac, bp);
    if (d3 >= 0 && d4 <= d3)
        return dot3(bp, bp);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0)
        return dist2_to(p, a, ab, d1 / (d1 - d3), ac, 0.0);
    const double d5 = dot3(ab, cp), d6 = dot3(ac, cp);
    if (d6 >= 0 && d5 <= d6)
        return dot3(cp, cp);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0)
        return dist2_to(p, a, ab, 0.0, ac, d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return dist2_to(p, a, ab, 1.0 - w, ac, w);
    }
    const double den = va + vb + vc;
    if (!(den > 0)) /* degenerate triangle (validated models have none): nearest vertex */
        return fmin(dot3(ap, ap), fmin(dot3(bp, bp), dot3(cp, cp)));
    return dist2_to(p, a, ab, vb / den, ac, vc / den);
}

/* ------------------------------------------------------------------------------------
 * Runs of candidates
 * ---------------------------------------------------------------------------------- */

/* Candidates per run, and the run's length along x in thresholds: beyond that the
 * gathered triangles would mostly be far from each candidate, while much shorter runs
 * repeat the octree query for nearly the same triangles. Either limit only moves work
 * between the query and the per-candidate box test: the guarded set is the same. */
#define GUARD_RUN_POINTS 32
#define GUARD_RUN_LENGTH 12.0

static int guard_gather(void *user, int64_t t)
{
    guard_lines *g = user;
    if (!push_index(&g->tri, &g->ntri, &g->captri, t)) {
        g->oom = 1;
        return 1;
    }
    return 0;
}

/* The end of the run of idx that starts at j0. */
int64_t fm_lattice_guard_run_end(const lattice_ctx *c, const cand_buf *b, const int64_t *idx,
                             int64_t j0, int64_t n)
{
    const int32_t i0 = b->v[idx[j0]].ijk[0];
    double reach = b->v[idx[j0]].s;
    int64_t j = j0 + 1;
    for (; j < n && j - j0 < GUARD_RUN_POINTS; j++) {
        const candidate *v = &b->v[idx[j]];
        reach = max_d(reach, v->s);
        if (c->unit * (double)(v->ijk[0] - i0) > GUARD_RUN_LENGTH * c->factor * reach)
            break;
    }
    return j;
}

static inline void guard_box(const lattice_ctx *c, const candidate *v, double p[3], double lo[3],
                      double hi[3], double *r2)
{
    lattice_point(c, v->ijk, v->s, p);
    const double r = c->factor * v->s;
    for (int a = 0; a < 3; a++) {
        lo[a] = p[a] - r;
        hi[a] = p[a] + r;
    }
    *r2 = r * r;
}

/* Fills g->guarded[j0 .. j1) for the candidates idx[j0 .. j1). */
int fm_lattice_guard_run(const lattice_ctx *c, const cand_buf *b, guard_lines *g, int64_t j0,
                     int64_t j1)
{
    double ulo[3] = {0, 0, 0}, uhi[3] = {0, 0, 0}, p[3], lo[3], hi[3], r2;
    for (int64_t j = j0; j < j1; j++) {
        guard_box(c, &b->v[g->idx[j]], p, lo, hi, &r2);
        for (int a = 0; a < 3; a++) {
            ulo[a] = j == j0 ? lo[a] : min_d(ulo[a], lo[a]);
            uhi[a] = j == j0 ? hi[a] : max_d(uhi[a], hi[a]);
        }
    }
    g->ntri = 0;
    g->oom = 0;
    fm_octree_query(c->tree, ulo, uhi, guard_gather, g);
    if (g->oom)
        return -1;
    for (int64_t j = j0; j < j1; j++) {
        guard_box(c, &b->v[g->idx[j]], p, lo, hi, &r2);
        uint8_t close = 0;
        for (int64_t k = 0; k < g->ntri && !close; k++) {
            const int64_t t = g->tri[k];
            close = boxes_touch(tri_box(c, t), lo, hi) &&
                    fm_point_triangle_distance2(p, tri_vertex(c, t, 0), tri_vertex(c, t, 1),
                                                tri_vertex(c, t, 2)) < r2;
        }
        g->guarded[j] = close;
    }
    return 0;
}
