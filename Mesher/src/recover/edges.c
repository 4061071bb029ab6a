/*
 * edges.c -- edge recovery by stitching: split each missing subsegment of an input edge
 * until the edge is a chain of mesh edges.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>

#include "common.h"
#include "recover/edge_flips.h"

fm_status fm_recovery_insert(fm_recovery *r, const double xyz[3], fm_point_kind kind,
                             int64_t owner, int *inserted, fm_error *error)
{
    *inserted = 0;
    int64_t total = 0;
    for (int k = 0; k < FM_POINT_KIND_COUNT; k++)
        total += k == FM_POINT_INPUT || k == FM_POINT_LATTICE ? 0 : r->steiner[k];
    if (total >= r->max_steiner)
        return fm_fail(error, FM_ERR_RECOVERY_FAILED, -1, -1, -1, -1, -1,
                       "boundary recovery needed more than %lld Steiner points; the model "
                       "probably has features far smaller than its size (near "
                       "(%.17g, %.17g, %.17g))",
                       (long long)r->max_steiner, xyz[0], xyz[1], xyz[2]);
    if (r->mesh->num_vertices >= INT32_MAX)
        return fm_fail(error, FM_ERR_MEMORY_LIMIT, -1, -1, -1, -1, -1,
                       "the mesh reached the maximum of %d vertices", INT32_MAX);
    int64_t v;
    fm_status s = fm_tetmesh_add_vertex(r->mesh, xyz, &v, error);
    if (s != FM_OK)
        return s;
    int32_t dup;
    s = fm_dt_insert(r->dt, (int32_t)v, &dup, error);
    if (s != FM_OK)
        return s;
    if (dup >= 0) {
        r->mesh->num_vertices--; /* not in the mesh: forget it */
        return FM_OK;
    }
    if (r->flips > 0) {
        /* After flips the mesh is Delaunay with ties the kernel's perturbation did not
         * choose: a point exactly on such a tie's sphere could get a cavity that is not
         * star-shaped, which this check would report rather than leave in the mesh. */
        s = fm_check_star(r, (int32_t)v, error);
        if (s != FM_OK)
            return s;
    }
    s = fm_constraints_add_vertex(r->con, v, kind, owner, error);
    if (s != FM_OK)
        return s;
    r->steiner[kind]++;
    *inserted = 1;
    return FM_OK;
}

/* The vertices of the star of u (an endpoint of subsegment pq, p = u's coordinates) that
 * see pq under an obtuse angle encroach on it; for the one that sees it under the largest
 * angle, *foot receives the parameter along pq of its projection and *reach its distance
 * from p, both in units of |pq|. Returns 0 when none does.
 * Floating point: this only chooses where a split goes, never whether the mesh is valid. */
static int most_encroaching(fm_recovery *r, int32_t u, const double *p, const double *q,
                            double *foot, double *reach)
{
    int64_t n = fm_vertex_star(r->mesh, u, &r->star, &r->star_cap);
    double d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
    double l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    double best = 0; /* cosine of the largest angle so far: only obtuse ones count */
    int found = 0;
    for (int64_t i = 0; i < n; i++) {
        const int32_t *tv = r->mesh->tets[r->star[i]].v;
        for (int k = 0; k < 4; k++) {
            if (tv[k] == u || tv[k] == FM_VINF)
                continue;
            const double *w = fm_vertex(r->mesh, tv[k]);
            double x[3] = {p[0] - w[0], p[1] - w[1], p[2] - w[2]};
            double y[3] = {q[0] - w[0], q[1] - w[1], q[2] - w[2]};
            double xx = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
            double yy = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
            double c = (x[0] * y[0] + x[1] * y[1] + x[2] * y[2]) / sqrt(xx * yy);
            if (xx > 0 && yy > 0 && c < best) {
                best = c;
                *foot = -(x[0] * d[0] + x[1] * d[1] + x[2] * d[2]) / l2;
                *reach = sqrt(xx / l2);
                found = 1;
            }
        }
    }
    return found;
}

/* How many vertices of the stars of u and v (the ends of pq) lie strictly inside the
 * diametral ball of one of the two halves of pq split at parameter t. */
static int64_t encroachers(fm_recovery *r, int32_t u, int32_t v, const double *p,
                           const double *q, double t)
{
    double c[2][3], r2[2] = {0, 0};
    for (int j = 0; j < 3; j++) {
        double x = p[j] + t * (q[j] - p[j]);
        c[0][j] = 0.5 * (p[j] + x);
        c[1][j] = 0.5 * (x + q[j]);
        r2[0] += (p[j] - c[0][j]) * (p[j] - c[0][j]);
        r2[1] += (q[j] - c[1][j]) * (q[j] - c[1][j]);
    }
    int64_t count = 0;
    for (int side = 0; side < 2; side++) {
        int64_t n = fm_vertex_star(r->mesh, side ? v : u, &r->star, &r->star_cap);
        for (int64_t i = 0; i < n; i++) {
            const int32_t *tv = r->mesh->tets[r->star[i]].v;
            for (int k = 0; k < 4; k++) {
                if (tv[k] == u || tv[k] == v || tv[k] == FM_VINF)
                    continue;
                const double *w = fm_vertex(r->mesh, tv[k]);
                for (int h = 0; h < 2; h++) {
                    double e = 0;
                    for (int j = 0; j < 3; j++)
                        e += (w[j] - c[h][j]) * (w[j] - c[h][j]);
                    if (e < r2[h]) {
                        count++;
                        break;
                    }
                }
            }
        }
    }
    return count;
}

/* |d| without underflow or overflow of the squares (features of 1e-300 are valid). */
static double length3(const double *d)
{
    double s = fmax(fabs(d[0]), fmax(fabs(d[1]), fabs(d[2])));
    if (s == 0 || !isfinite(s))
        return s;
    double x = d[0] / s, y = d[1] / s, z = d[2] / s;
    return s * sqrt(x * x + y * y + z * z);
}

/* u x v / |v|, from vectors that may be far apart in magnitude (scaled first). */
static double cross_over_length(const double *u, const double *v)
{
    double su = length3(u), sv = length3(v);
    if (su == 0 || sv == 0)
        return 0;
    double x[3], y[3];
    for (int k = 0; k < 3; k++) {
        x[k] = u[k] / su;
        y[k] = v[k] / sv;
    }
    const double c[3] = {x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2],
                         x[0] * y[1] - x[1] * y[0]};
    return su * length3(c);
}

/* The distance from w to the segment ab: to the nearer end when w projects beyond it,
 * else |d x (b - a)| / |b - a| with d = w minus the nearer end (its difference with w is
 * then exact or nearly so, where w - a would lose a w that is 1e-300 from b). */
static double point_segment_distance(const double *w, const double *a, const double *b)
{
    double e[3], da[3], db[3];
    for (int k = 0; k < 3; k++) {
        e[k] = b[k] - a[k];
        da[k] = w[k] - a[k];
        db[k] = w[k] - b[k];
    }
    double se = length3(e), sa = length3(da), sb = length3(db);
    if (se == 0)
        return sa;
    double pa = 0, pb = 0; /* the signs of da.e and db.e */
    for (int k = 0; k < 3; k++) {
        pa += (da[k] / fmax(sa, DBL_MIN)) * (e[k] / se);
        pb += (db[k] / fmax(sb, DBL_MIN)) * (e[k] / se);
    }
    if (pa <= 0)
        return sa;
    if (pb >= 0)
        return sb;
    return cross_over_length(sa <= sb ? da : db, e);
}

/* The closest pair of an input vertex and an input edge not through it that involves
 * input edge e: a vertex near edge e, or an end of e near another edge. Written into
 * claim as "input vertex W lies D from input edge A-B": D is recomputed from the input
 * coordinates alone (point_segment_distance), so the claim that explains a refusal can
 * be checked by its reader. Lattice and Steiner points are no features of the model. */
static void nearest_feature(const fm_recovery *r, int64_t e, char *claim, size_t len)
{
    const fm_constraints *c = r->con;
    const fm_tetmesh *m = r->mesh;
    int64_t a = c->edge_vertices[2 * e], b = c->edge_vertices[2 * e + 1];
    double best = INFINITY;
    int64_t bw = -1, ba = -1, bb = -1;
    for (int64_t w = 0; w < c->num_vertices; w++) {
        if (c->kind[w] != FM_POINT_INPUT || w == a || w == b)
            continue;
        double d = point_segment_distance(fm_vertex(m, (int32_t)w), fm_vertex(m, (int32_t)a),
                                          fm_vertex(m, (int32_t)b));
        if (d < best)
            best = d, bw = w, ba = a, bb = b;
    }
    for (int64_t f = 0; f < c->num_edges; f++) {
        int64_t x = c->edge_vertices[2 * f], y = c->edge_vertices[2 * f + 1];
        for (int end = 0; end < 2; end++) {
            int64_t w = end ? b : a;
            if (w == x || w == y)
                continue;
            double d = point_segment_distance(fm_vertex(m, (int32_t)w), fm_vertex(m, (int32_t)x),
                                              fm_vertex(m, (int32_t)y));
            if (d < best)
                best = d, bw = w, ba = x, bb = y;
        }
    }
    if (bw < 0)
        snprintf(claim, len, "the model has no other vertex");
    else
        snprintf(claim, len, "input vertex %lld lies %.17g from input edge %lld-%lld",
                 (long long)bw, best, (long long)ba, (long long)bb);
}

fm_status fm_split_subsegment(fm_recovery *r, int64_t e, int64_t u, int64_t v,
                              int *inserted, fm_error *error)
{
    const fm_constraints *c = r->con;
    int64_t a = c->edge_vertices[2 * e], b = c->edge_vertices[2 * e + 1];
    /* Split at a power-of-two distance from an input endpoint: segments that share that
     * vertex are then split on the same spheres around it, which keeps their
     * subsegments from encroaching on each other however small the angle between them. */
    int64_t from = -1, to = -1;
    if (u == a || u == b) {
        from = u;
        to = v;
    } else if (v == a || v == b) {
        from = v;
        to = u;
    }
    const double *p = fm_vertex(r->mesh, (int32_t)(from >= 0 ? from : u));
    const double *q = fm_vertex(r->mesh, (int32_t)(from >= 0 ? to : v));
    double d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double t = 0.5;
    if (from >= 0 && len > 0) {
        double shell = exp2(round(log2(0.5 * len)));
        t = shell / len; /* within [0.35, 0.71] */
    }
    /* The split may go instead next to the vertex w that encroaches on pq most, when
     * fewer vertices then encroach on the two halves (w itself is outside both halves'
     * diametral balls, so the halves are more often Delaunay edges at once); it stays
     * within [0.2, 0.8] of pq, so every split shrinks a subsegment by 0.8 at least.
     * - A whole input edge, or a subsegment of two Steiner points: at the foot of w.
     * - A subsegment from input vertex a (p) to a Steiner point: halfway between w's foot
     *   (at |aw| cos theta from a, theta the angle at a between pq and aw) and the point
     *   x at |aw| from a. For any x in that window, w is outside the diametral ball of ax
     *   (the angle at w is below 90 degrees) and x is outside that of aw (the angle at x
     *   is at most 90 degrees, exactly 90 at the foot, below it past the foot): when w
     *   lies on another input edge from a (two edges at a small angle), neither of the
     *   two subsegments from a encroaches on the other, with a margin in both directions,
     *   so the rounding of x cannot decide it, as it would at the foot (a right angle) or
     *   at |aw| (the isosceles point, where w's own rounding is the margin).
     * Steiner points against tetgen -pM (segment points, same models): cad_needle_slot
     * 200 (tetgen 175), couplingdown 2493 (2960), graded_extrusion 917 (794). */
    int32_t pu = (int32_t)(from >= 0 ? from : u), pv = (int32_t)(from >= 0 ? to : v);
    int whole = (u == a && v == b) || (u == b && v == a);
    double foot, reach;
    if (len > 0 && most_encroaching(r, pu, p, q, &foot, &reach)) {
        double tw = from >= 0 && !whole ? 0.5 * (foot + reach) : foot;
        tw = tw < 0.2 ? 0.2 : tw > 0.8 ? 0.8 : tw;
        if (encroachers(r, pu, pv, p, q, tw) < encroachers(r, pu, pv, p, q, t))
            t = tw;
    }
    /* The largest coordinate difference, not the length: |d|^2 underflows on models of
     * size 1e-300, which are valid. */
    double extent = 0, magnitude = 0;
    for (int k = 0; k < 3; k++) {
        extent = fmax(extent, fabs(d[k]));
        magnitude = fmax(magnitude, fmax(fabs(p[k]), fabs(q[k])));
    }
    double floor_split = magnitude * FM_MIN_SPLIT_RELATIVE; /* exact but for underflow */
    char claim[160];
    if (extent < floor_split) {
        nearest_feature(r, e, claim, sizeof claim);
        return fm_fail(error, FM_ERR_RECOVERY_FAILED, -1, -1, a, -1, -1,
                       "input edge %lld-%lld would need a split between (%.17g, %.17g, "
                       "%.17g) and (%.17g, %.17g, %.17g), %.3g apart: the model has a feature "
                       "there below %.3g (2^-44 of the coordinates' magnitude), too small "
                       "for points rounded to double precision; the closest: %s (move the "
                       "nearby vertices or edges apart, or merge them)",
                       (long long)a, (long long)b, p[0], p[1], p[2], q[0], q[1], q[2],
                       extent, floor_split, claim);
    }
    double x[3];
    for (int k = 0; k < 3; k++)
        x[k] = p[k] + t * d[k];
    int inside = 0;
    for (int k = 0; k < 3; k++)
        if (x[k] != p[k] || x[k] != q[k])
            inside = 1;
    if ((x[0] == p[0] && x[1] == p[1] && x[2] == p[2]) ||
        (x[0] == q[0] && x[1] == q[1] && x[2] == q[2]) || !inside) {
        nearest_feature(r, e, claim, sizeof claim);
        return fm_fail(error, FM_ERR_RECOVERY_FAILED, -1, -1, a, -1, -1,
                       "input edge %lld-%lld cannot be split further between "
                       "(%.17g, %.17g, %.17g) and (%.17g, %.17g, %.17g): the model has a "
                       "feature below the resolution of double precision there; the "
                       "closest: %s",
                       (long long)a, (long long)b, p[0], p[1], p[2], q[0], q[1], q[2], claim);
    }
    return fm_recovery_insert(r, x, FM_POINT_EDGE, e, inserted, error);
}

fm_status fm_recover_edges_pass(fm_recovery *r, int64_t *splits, fm_error *error)
{
    *splits = 0;
    for (int64_t e = 0; e < r->con->num_edges; e++) {
        for (;;) { /* split this edge's first missing subsegment until none is missing */
            int64_t n = fm_edge_chain(r->con, r->mesh, e, &r->chain, &r->chain_cap);
            if (n < 0)
                return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
            int64_t i = 0;
            while (i + 1 < n &&
                   fm_mesh_has_edge(r->mesh, (int32_t)r->chain[i], (int32_t)r->chain[i + 1]))
                i++;
            if (i + 1 >= n)
                break;
            int64_t u = r->chain[i], v = r->chain[i + 1];
            int inserted;
            fm_status s = fm_flip_subsegment(r, (int32_t)u, (int32_t)v, &inserted, error);
            if (s != FM_OK)
                return s;
            if (inserted)
                continue; /* uv is a mesh edge now, and no subsegment was lost */
            s = fm_split_subsegment(r, e, u, v, &inserted, error);
            if (s != FM_OK)
                return s;
            if (!inserted) {
                const double *p = fm_vertex(r->mesh, (int32_t)u);
                char claim[160];
                nearest_feature(r, e, claim, sizeof claim);
                return fm_fail(error, FM_ERR_RECOVERY_FAILED, -1, -1,
                               r->con->edge_vertices[2 * e], -1, -1,
                               "the split point of subsegment %lld-%lld of input edge "
                               "%lld-%lld, near (%.17g, %.17g, %.17g), rounds to an existing "
                               "mesh vertex: a vertex of the model lies on that edge, or "
                               "the model has a feature there below the resolution of "
                               "double precision; the closest: %s",
                               (long long)u, (long long)v,
                               (long long)r->con->edge_vertices[2 * e],
                               (long long)r->con->edge_vertices[2 * e + 1], p[0], p[1], p[2],
                               claim);
            }
            (*splits)++;
        }
        if ((e & 0x3FFF) == 0 &&
            fm_report(r->options, FM_STAGE_EDGES, (double)e / (double)(r->con->num_edges + 1)))
            return fm_fail(error, FM_ERR_ABORTED, -1, -1, -1, -1, -1,
                           "aborted during edge recovery");
    }
    return FM_OK;
}
