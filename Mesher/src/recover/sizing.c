/*
 * sizing.c -- the boundary sizing pass (sizing.h).
 *
 * Floating point throughout: it only chooses where points go. What recovery relies on
 * (which edge or triangle a point lies on) is recorded, not computed from coordinates.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "model/lattice.h"
#include "model/octree.h"
#include "model/sizefield.h"
#include "recover/sizing.h"

typedef struct sizer {
    const fm_model *model;
    const fm_constraints *con;
    const fm_size_field *field;
    double h, guard2;     /* the local spacing of the candidate; squared guard distance in
                           * units of h */
    fm_octree *tree;      /* the bounding boxes of the input triangles */
    fm_sizing_points *out;
    int64_t cap;
    uint8_t *dropped;     /* per edge: long enough for points, but they were guarded */
    /* the candidate being checked, and what it lies on */
    const double *p;
    int64_t edge, tri;    /* -1 when not an edge / triangle point */
} sizer;

static const double *tri_corner(const sizer *s, int64_t t, int k)
{
    return fm_model_vertex(s->model, s->con->tri_vertices[3 * t + k]);
}

static double dot(const double *u, const double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

/* (x - o) / h: every length below is in units of the spacing, so that squares neither
 * overflow (models of size 1e300) nor underflow (1e-300). */
static void relative(const sizer *s, const double *x, const double *o, double out[3])
{
    for (int k = 0; k < 3; k++)
        out[k] = (x[k] - o[k]) / s->h;
}

static const double ORIGIN[3] = {0, 0, 0};

/* Squared distance from the origin to the segment ab. */
static double segment_distance2(const double *a, const double *b)
{
    double d[3], w[3];
    for (int k = 0; k < 3; k++) {
        d[k] = b[k] - a[k];
        w[k] = -a[k];
    }
    const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    double t = dd > 0 ? (w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dd : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double r = 0;
    for (int k = 0; k < 3; k++)
        r += (w[k] - t * d[k]) * (w[k] - t * d[k]);
    return r;
}

/* Visit: 1 when triangle t, which the candidate does not lie on, is closer than the
 * guard, or, for an edge point, when an edge of t other than the point's own is: two
 * edges of one triangle (a needle) or meeting at a small angle are a small feature that
 * recovery protects with its own shells, where uniform points would only encroach. */
static int too_close(void *user, int64_t t)
{
    const sizer *s = user;
    if (t == s->tri)
        return 0;
    int on = 0;
    if (s->edge >= 0) {
        for (int k = 0; k < 3; k++) {
            const int64_t e = s->con->tri_edges[3 * t + k];
            if (e == s->edge) {
                on = 1;
                continue;
            }
            const int64_t *ev = &s->con->edge_vertices[2 * e];
            double a[3], b[3];
            relative(s, fm_model_vertex(s->model, ev[0]), s->p, a);
            relative(s, fm_model_vertex(s->model, ev[1]), s->p, b);
            if (segment_distance2(a, b) < s->guard2)
                return 1;
        }
    }
    if (on)
        return 0;
    double a[3], b[3], c[3];
    relative(s, tri_corner(s, t, 0), s->p, a);
    relative(s, tri_corner(s, t, 1), s->p, b);
    relative(s, tri_corner(s, t, 2), s->p, c);
    return fm_point_triangle_distance2(ORIGIN, a, b, c) < s->guard2;
}

/* Whether candidate x (on edge or triangle owner) is too close to another triangle. */
static int guarded(sizer *s, const double x[3], fm_point_kind kind, int64_t owner)
{
    s->p = x;
    s->edge = kind == FM_POINT_EDGE ? owner : -1;
    s->tri = kind == FM_POINT_FACE ? owner : -1;
    const double g = FM_LATTICE_GUARD_FACTOR * s->h;
    const double lo[3] = {x[0] - g, x[1] - g, x[2] - g}, hi[3] = {x[0] + g, x[1] + g, x[2] + g};
    return fm_octree_query(s->tree, lo, hi, too_close, s) != 0;
}

/* Appends x, recorded on owner. */
static fm_status append(sizer *s, const double x[3], fm_point_kind kind, int64_t owner,
                        fm_error *error)
{
    fm_sizing_points *o = s->out;
    if (o->count == s->cap) {
        if (s->cap >= FM_LATTICE_MAX_CANDIDATES)
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                           "the boundary sizing at spacing %.6g would need more than %lld "
                           "points: the spacing is far too small for the model",
                           s->h, (long long)FM_LATTICE_MAX_CANDIDATES);
        int64_t cap = 2 * s->cap + 1024;
        double *nx = realloc(o->xyz, (size_t)cap * 3 * sizeof *nx);
        if (nx)
            o->xyz = nx;
        uint8_t *nk = realloc(o->kind, (size_t)cap * sizeof *nk);
        if (nk)
            o->kind = nk;
        int64_t *no = realloc(o->owner, (size_t)cap * sizeof *no);
        if (no)
            o->owner = no;
        if (!nx || !nk || !no)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                           "out of memory making %lld boundary sizing points",
                           (long long)cap);
        s->cap = cap;
    }
    memcpy(&o->xyz[3 * o->count], x, 3 * sizeof *x);
    o->kind[o->count] = (uint8_t)kind;
    o->owner[o->count] = owner;
    o->count++;
    return FM_OK;
}

/* The point at distance d from p towards q (|q - p| = len, both in any one unit). */
static void along(const double *p, const double *q, double len, double d, double x[3])
{
    for (int k = 0; k < 3; k++)
        x[k] = p[k] + (d / len) * (q[k] - p[k]);
}

/* The samples of the spacing along an edge: this many per smallest spacing met. */
#define EDGE_SAMPLES_PER_SPACING 4

/* The points of an edge between its two shell points, at equal steps of the integral of
 * 1 / spacing (for a uniform spacing, equal steps). Lengths are in units of u: the
 * uniform spacing, or 1 for a graded field. */
typedef struct edge_walk {
    double len, sa, sb; /* the edge's length, the shells at a and b */
    int64_t samples;    /* 0: uniform; else the integral's samples cum[0 .. samples] */
    double *cum;
} edge_walk;

/* The distance from a of point i of the n - 1 steps between the shells. */
static double walk_at(const edge_walk *w, int64_t i, int64_t steps)
{
    if (w->samples == 0)
        return w->sa + (w->len - 2 * w->sa) * (double)i / (double)steps;
    const double target = w->cum[w->samples] * (double)i / (double)steps;
    int64_t lo = 0, hi = w->samples;
    while (hi - lo > 1) {
        const int64_t mid = lo + (hi - lo) / 2;
        if (w->cum[mid] <= target)
            lo = mid;
        else
            hi = mid;
    }
    const double d = w->cum[hi] - w->cum[lo];
    const double r = d > 0 ? (target - w->cum[lo]) / d : 0;
    return w->sa + (w->len - w->sa - w->sb) * ((double)lo + r) / (double)w->samples;
}

/* All the points of edge e, or none when one of them is guarded: the subsegments next to
 * an input vertex then end on its shells (recovery's further splits there go to smaller
 * shells), which a gap left by a guarded point would break. The first point from each
 * end is on the shell of the spacing there (the power of two nearest it); the others are
 * spaced by the local spacing: their number is the integral of 1 / spacing over the span
 * between the shells, rounded. */
static fm_status size_edge(sizer *s, int64_t e, fm_error *error)
{
    const double *a = fm_model_vertex(s->model, s->con->edge_vertices[2 * e]);
    const double *b = fm_model_vertex(s->model, s->con->edge_vertices[2 * e + 1]);
    const int uniform = s->field->uniform > 0;
    const double u = uniform ? s->field->uniform : 1;
    s->h = u;
    double d[3], mid[3];
    relative(s, b, a, d);
    edge_walk w = {sqrt(dot(d, d)), 0, 0, 0, NULL};
    const double len = w.len;
    along(a, b, len, 0.5 * len, mid);
    const double ha = fm_size_field_at(s->field, a), hb = fm_size_field_at(s->field, b);
    const double hmin = fmin(fmin(ha, hb), fm_size_field_at(s->field, mid)) / u;
    if (!(len > FM_SIZING_EDGE_RATIO * hmin) || !isfinite(len) || !(hmin > 0))
        return FM_OK;
    w.sa = exp2(round(log2(ha))) / u;
    w.sb = uniform ? w.sa : exp2(round(log2(hb))) / u;
    int64_t n = 1;
    const double span = uniform ? len - 2 * w.sa : len - w.sa - w.sb;
    double pieces = span;
    if (!uniform && span > 0) {
        const double m = ceil(EDGE_SAMPLES_PER_SPACING * span / hmin);
        w.samples = m < 1 ? 1 : m > 1e6 ? 1000000 : (int64_t)m;
        w.cum = malloc((size_t)(w.samples + 1) * sizeof *w.cum);
        if (!w.cum)
            return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                           "out of memory sizing input edge %lld", (long long)e);
        w.cum[0] = 0;
        const double step = span / (double)w.samples;
        for (int64_t i = 0; i < w.samples; i++) {
            double x[3];
            along(a, b, len, w.sa + step * ((double)i + 0.5), x);
            w.cum[i + 1] = w.cum[i] + step / fm_size_field_at(s->field, x);
        }
        pieces = w.cum[w.samples];
    }
    if (pieces >= 0.5) {
        const int64_t k = (int64_t)llround(pieces);
        n = 1 + (k < 1 ? 1 : k);
    }
    fm_status st = FM_OK;
    for (int pass = 0; pass < 2 && st == FM_OK; pass++) {
        for (int64_t i = 0; i < n && st == FM_OK; i++) {
            double x[3];
            if (n == 1)
                along(a, b, len, exp2(round(log2(0.5 * len) + log2(u))) / u, x);
            else if (i == n - 1)
                along(b, a, len, w.sb, x);
            else
                along(a, b, len, walk_at(&w, i, n - 1), x);
            s->h = uniform ? u : fm_size_field_at(s->field, x);
            if (pass == 0 && guarded(s, x, FM_POINT_EDGE, e)) {
                s->dropped[e] = 1;
                free(w.cum);
                return FM_OK;
            }
            if (pass == 1)
                st = append(s, x, FM_POINT_EDGE, e, error);
        }
    }
    free(w.cum);
    return st;
}

/* Whether x is inside the diametral ball of an edge of t whose points were all dropped:
 * recovery would split that edge towards x, and the edge is a small feature's (a needle's
 * or a sharp corner's), where those splits need not end. */
static int in_dropped_ball(const sizer *s, int64_t t, const double x[3])
{
    for (int k = 0; k < 3; k++) {
        const int64_t e = s->con->tri_edges[3 * t + k];
        if (!s->dropped[e])
            continue;
        const double *a = fm_model_vertex(s->model, s->con->edge_vertices[2 * e]);
        const double *b = fm_model_vertex(s->model, s->con->edge_vertices[2 * e + 1]);
        double r2 = 0, d2 = 0;
        for (int j = 0; j < 3; j++) {
            const double m = 0.5 * (a[j] + b[j]), h = 0.5 * (b[j] - a[j]);
            r2 += h * h;
            d2 += (x[j] - m) * (x[j] - m);
        }
        if (d2 <= r2)
            return 1;
    }
    return 0;
}

/* The number of trailing zero bits of i (a large number for 0). */
static int level_of(int64_t i)
{
    if (i == 0)
        return 62;
    int k = 0;
    for (uint64_t v = (uint64_t)(i < 0 ? -i : i); !(v & 1); v >>= 1)
        k++;
    return k;
}

/* The grid nodes inside triangle t, in a frame with the longest edge p -> q on the first
 * axis and the third corner r on the positive side of the second. The grid's edge h0 is
 * the smallest spacing of the field at the triangle's corners, edge midpoints and
 * centroid; a node of the graded field is kept where the grid coarsened to the local
 * spacing has it: node A (1, 0) + B (1/2, sqrt(3)/2) is on the grid of edge 2^k h0 when
 * 2^k divides A and B, and k is the local spacing's level, round(log2(spacing / h0)).
 * The margin from the edges and the guard are those of the local spacing. */
static fm_status size_triangle(sizer *s, int64_t t, fm_error *error)
{
    const int uniform = s->field->uniform > 0;
    double h = s->field->uniform;
    if (!uniform) {
        double probe[3];
        h = INFINITY;
        for (int k = 0; k < 3; k++) {
            const double *x = tri_corner(s, t, k), *y = tri_corner(s, t, (k + 1) % 3);
            h = fmin(h, fm_size_field_at(s->field, x));
            along(x, y, 1, 0.5, probe);
            h = fmin(h, fm_size_field_at(s->field, probe));
        }
        for (int k = 0; k < 3; k++)
            probe[k] = (tri_corner(s, t, 0)[k] + tri_corner(s, t, 1)[k] +
                        tri_corner(s, t, 2)[k]) / 3;
        h = fmin(h, fm_size_field_at(s->field, probe));
    }
    s->h = h;
    const double margin0 = FM_SIZING_FACE_MARGIN; /* lengths in units of h */
    int longest = 0;
    double best = -1;
    for (int k = 0; k < 3; k++) {
        double d[3];
        relative(s, tri_corner(s, t, (k + 1) % 3), tri_corner(s, t, k), d);
        if (dot(d, d) > best) {
            best = dot(d, d);
            longest = k;
        }
    }
    const double *p = tri_corner(s, t, longest), *q = tri_corner(s, t, (longest + 1) % 3),
                 *r = tri_corner(s, t, (longest + 2) % 3);
    const double lq = sqrt(best);
    double e1[3], pr[3], e2[3];
    relative(s, q, p, e1);
    relative(s, r, p, pr);
    for (int k = 0; k < 3; k++)
        e1[k] /= lq;
    const double rx = dot(pr, e1);
    for (int k = 0; k < 3; k++)
        e2[k] = pr[k] - rx * e1[k];
    const double ry = sqrt(dot(e2, e2));
    /* no node can be margin away from both p-q and r (or the triangle is far beyond the
     * range of doubles in units of h) */
    if (!(ry > 2 * margin0) || !isfinite(lq) || !isfinite(ry))
        return FM_OK;
    for (int k = 0; k < 3; k++)
        e2[k] /= ry;
    /* In the frame: p = (0, 0), q = (lq, 0), r = (rx, ry). Inward unit normals and offsets
     * of edges q-r and r-p: a node (u, v) is margin inside when n.(u, v) - c >= margin. */
    const double lqr = hypot(rx - lq, ry), lrp = hypot(rx, ry);
    const double n1[2] = {-ry / lqr, (rx - lq) / lqr}, c1 = n1[0] * lq;
    const double n2[2] = {ry / lrp, -rx / lrp};
    const double row = 0.8660254037844386; /* sqrt(3) / 2 */
    fm_status st = FM_OK;
    for (int64_t j = 1; st == FM_OK; j++) {
        const double v = (double)j * row;
        if (!(v <= ry - margin0))
            break;
        const double shift = (j % 2) ? 0.5 : 0.0;
        const int64_t i0 = (int64_t)floor(fmin(rx, 0.0) - shift);
        const int64_t i1 = (int64_t)ceil(fmax(rx, lq) - shift);
        for (int64_t i = i0; i <= i1 && st == FM_OK; i++) {
            const double u = shift + (double)i;
            if (v < margin0 || n1[0] * u + n1[1] * v - c1 < margin0 ||
                n2[0] * u + n2[1] * v < margin0)
                continue;
            double x[3];
            for (int k = 0; k < 3; k++)
                x[k] = p[k] + h * (u * e1[k] + v * e2[k]);
            if (in_dropped_ball(s, t, x))
                continue;
            if (!uniform) {
                const double hx = fm_size_field_at(s->field, x);
                const double lv = round(log2(hx / h));
                const int level = lv < 0 ? 0 : lv > 60 ? 60 : (int)lv;
                /* u = A + B / 2, v = B sqrt(3) / 2 */
                const int64_t B = j, A = i - (j - (j % 2)) / 2;
                const double m = margin0 * exp2(level);
                if (level > 0 && (level_of(A) < level || level_of(B) < level ||
                                  v < m || n1[0] * u + n1[1] * v - c1 < m ||
                                  n2[0] * u + n2[1] * v < m))
                    continue;
                s->h = hx;
            }
            if (!guarded(s, x, FM_POINT_FACE, t))
                st = append(s, x, FM_POINT_FACE, t, error);
            s->h = h;
        }
    }
    return st;
}

fm_status fm_boundary_sizing(const fm_model *model, const fm_constraints *con,
                             const fm_size_field *field, fm_sizing_points *out, fm_error *error)
{
    memset(out, 0, sizeof *out);
    const double h = field->largest;
    if (!(h > 0) || !isfinite(h) || con->num_triangles == 0)
        return FM_OK;
    const int64_t nt = con->num_triangles;
    double *boxes = malloc((size_t)nt * 6 * sizeof *boxes);
    if (!boxes)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t t = 0; t < nt; t++) {
        for (int k = 0; k < 3; k++) {
            const double *x = fm_model_vertex(model, con->tri_vertices[3 * t + k]);
            for (int j = 0; j < 3; j++) {
                boxes[6 * t + j] = k ? fmin(boxes[6 * t + j], x[j]) : x[j];
                boxes[6 * t + 3 + j] = k ? fmax(boxes[6 * t + 3 + j], x[j]) : x[j];
            }
        }
    }
    sizer s;
    memset(&s, 0, sizeof s);
    s.model = model;
    s.con = con;
    s.field = field;
    s.h = h;
    s.guard2 = FM_LATTICE_GUARD_FACTOR * FM_LATTICE_GUARD_FACTOR;
    s.out = out;
    s.dropped = calloc((size_t)(con->num_edges > 0 ? con->num_edges : 1), 1);
    fm_status st = s.dropped ? fm_octree_build(boxes, nt, FM_OCTREE_LEAF_SIZE,
                                               FM_OCTREE_MAX_DEPTH, &s.tree)
                             : FM_ERR_MEMORY;
    free(boxes);
    if (st != FM_OK) {
        free(s.dropped);
        return fm_fail(error, st, -1, -1, -1, -1, -1,
                       "could not index %lld triangles for the boundary sizing",
                       (long long)nt);
    }
    for (int64_t e = 0; e < con->num_edges && st == FM_OK; e++)
        st = size_edge(&s, e, error);
    for (int64_t t = 0; t < nt && st == FM_OK; t++)
        st = size_triangle(&s, t, error);
    fm_octree_free(s.tree);
    free(s.dropped);
    return st;
}

void fm_sizing_points_free(fm_sizing_points *p)
{
    free(p->xyz);
    free(p->kind);
    free(p->owner);
    memset(p, 0, sizeof *p);
}
