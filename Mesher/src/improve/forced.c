/*
 * forced.c -- the sharp input features that excuse a bad tet, and the cause of each.
 *
 * A bad tet is forced only by a cause computed from the input alone: at an input vertex
 * the smallest angle of an input face (a triangle's corner angle; for a polygon cut into
 * triangles the polygon's corner angle, the sum of its triangles' angles there), and
 * along an input edge the smallest angle between two half-planes of the input triangles
 * that meet there (over every pair, so both sides of a manifold edge and every wedge of a
 * non-manifold one; an edge of one triangle has none, and a polygon's diagonal lies between
 * two coplanar half-planes, 180 degrees). The angles are computed once in long double from
 * the input points' coordinates, which the improvement never moves; mesh vertices reach
 * an input edge only through the constraint record, never through their coordinates.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "improve/improve_mesh.h"
#include "parallel.h"

/* Items per chunk of the angle computations on the workers (parallel.h): each item
 * writes only its own angle, and the angles are combined afterwards in input order. */
#define ANGLE_CHUNK 1024

/* No feature: larger than any threshold (thresholds are at most 180 degrees). */
#define NO_ANGLE 360.0

static const long double DEGREES = 57.295779513082320876798154814105170332L;

static void sub(const double *a, const double *b, long double out[3])
{
    for (int k = 0; k < 3; k++)
        out[k] = (long double)a[k] - (long double)b[k];
}

static void cross(const long double *u, const long double *v, long double out[3])
{
    out[0] = u[1] * v[2] - u[2] * v[1];
    out[1] = u[2] * v[0] - u[0] * v[2];
    out[2] = u[0] * v[1] - u[1] * v[0];
}

static long double dot(const long double *u, const long double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

/* The angle between u and v in degrees, in [0, 180]; atan2 keeps small angles accurate. */
static double angle_between(const long double *u, const long double *v)
{
    long double c[3];
    cross(u, v, c);
    return (double)(atan2l(sqrtl(dot(c, c)), dot(u, v)) * DEGREES);
}

/* The component of (z - a) orthogonal to the line through a and b: the direction of the
 * half-plane of a triangle (a, b, z) at its edge (a, b). */
static void half_plane(const double *a, const double *b, const double *z, long double out[3])
{
    long double e[3], w[3];
    sub(b, a, e);
    sub(z, a, w);
    const long double s = dot(w, e) / dot(e, e);
    for (int k = 0; k < 3; k++)
        out[k] = w[k] - s * e[k];
}

void fm_im_sharp_clear(fm_im_sharp *s)
{
    free(s->vertex_angle);
    free(s->vertex_edge);
    free(s->edge_angle);
    memset(s, 0, sizeof *s);
}

typedef struct angle_job {
    const fm_im_mesh *m;
    const fm_improve_input *in;
    fm_im_sharp *s;
    const int64_t *start, *use;   /* the uses of each input edge (edge_angles) */
    double *corner_angle;         /* 3 per input triangle: its angle at corner k */
} angle_job;

static void corner_angles(void *context, int64_t begin, int64_t end, int worker)
{
    (void)worker;
    const angle_job *job = context;
    const int64_t *corner = job->in->input_triangle_corners;
    for (int64_t t = begin; t < end; t++)
        for (int k = 0; k < 3; k++) {
            long double u[3], w[3];
            const double *x = fm_im_x(job->m, corner[3 * t + k]);
            sub(fm_im_x(job->m, corner[3 * t + (k + 1) % 3]), x, u);
            sub(fm_im_x(job->m, corner[3 * t + (k + 2) % 3]), x, w);
            job->corner_angle[3 * t + k] = angle_between(u, w);
        }
}

/* Per point the smallest face angle: the triangles of a face are contiguous, so each
 * face's corner sums are complete when its run of triangles ends. The corner angles come
 * from the workers; they are summed here in triangle order. */
static void face_angles(fm_im_sharp *s, const fm_im_mesh *m, const fm_improve_input *in,
                        double *sum, double *corner_angle)
{
    const int64_t nt = in->num_input_triangles;
    const int64_t *corner = in->input_triangle_corners;
    angle_job job = {.m = m, .in = in, .s = s, .corner_angle = corner_angle};
    fm_parallel_for(m->k->threads, nt, ANGLE_CHUNK, corner_angles, &job);
    for (int64_t first = 0, last; first < nt; first = last) {
        const int64_t face = in->input_triangle_face ? in->input_triangle_face[first] : first;
        for (last = first; last < nt; last++) {
            if ((in->input_triangle_face ? in->input_triangle_face[last] : last) != face)
                break;
            for (int k = 0; k < 3; k++)
                sum[corner[3 * last + k]] = 0;
        }
        for (int64_t t = first; t < last; t++)
            for (int k = 0; k < 3; k++)
                sum[corner[3 * t + k]] += corner_angle[3 * t + k];
        for (int64_t t = first; t < last; t++)
            for (int k = 0; k < 3; k++) {
                const int64_t v = corner[3 * t + k];
                s->vertex_angle[v] = fmin(s->vertex_angle[v], sum[v]);
            }
    }
}

static void edge_range(void *context, int64_t begin, int64_t end, int worker)
{
    (void)worker;
    const angle_job *job = context;
    const fm_improve_input *in = job->in;
    const int64_t *corner = in->input_triangle_corners, *start = job->start, *use = job->use;
    for (int64_t e = begin; e < end; e++) {
        const double *a = fm_im_x(job->m, in->input_edge_ends[2 * e]);
        const double *b = fm_im_x(job->m, in->input_edge_ends[2 * e + 1]);
        double angle = job->s->edge_angle[e];
        for (int64_t i = start[e]; i < start[e + 1]; i++)
            for (int64_t j = i + 1; j < start[e + 1]; j++) {
                long double hi[3], hj[3];
                const int64_t ti = use[i] / 3, tj = use[j] / 3;
                half_plane(a, b, fm_im_x(job->m, corner[3 * ti + (use[i] % 3 + 2) % 3]), hi);
                half_plane(a, b, fm_im_x(job->m, corner[3 * tj + (use[j] % 3 + 2) % 3]), hj);
                angle = fmin(angle, angle_between(hi, hj));
            }
        job->s->edge_angle[e] = angle;
    }
}

/* Per input edge the smallest angle between two of its half-planes (on the workers, one
 * edge per item), from the triangles' uses of it gathered per edge (use: triangle * 3 +
 * local edge); then per point its edge of smallest angle, in edge order. */
static void edge_angles(fm_im_sharp *s, const fm_im_mesh *m, const fm_improve_input *in,
                        int64_t *start, int64_t *use)
{
    const int64_t nt = in->num_input_triangles, ne = in->num_input_edges;
    const int64_t *tedge = in->input_triangle_edges;
    for (int64_t i = 0; i < 3 * nt; i++)
        start[tedge[i] + 1]++;
    for (int64_t e = 0; e < ne; e++)
        start[e + 1] += start[e];
    for (int64_t i = 0; i < 3 * nt; i++)
        use[start[tedge[i]]++] = i;
    for (int64_t e = ne; e > 0; e--)
        start[e] = start[e - 1];
    start[0] = 0;
    angle_job job = {.m = m, .in = in, .s = s, .start = start, .use = use};
    fm_parallel_for(m->k->threads, ne, ANGLE_CHUNK, edge_range, &job);
    for (int64_t e = 0; e < ne; e++)
        for (int k = 0; k < 2; k++) {
            const int64_t v = in->input_edge_ends[2 * e + k];
            if (s->edge_angle[e] < NO_ANGLE &&
                (s->vertex_edge[v] < 0 || s->edge_angle[e] < s->edge_angle[s->vertex_edge[v]]))
                s->vertex_edge[v] = e;
        }
}

fm_status fm_im_sharp_build(fm_im_sharp *s, const fm_im_mesh *m, const fm_improve_input *in,
                            fm_error *error)
{
    memset(s, 0, sizeof *s);
    s->num_points = m->nv;
    s->owner = in->owner;
    s->edge_ends = in->input_edge_ends;
    const int64_t np = m->nv, nt = in->input_triangle_corners ? in->num_input_triangles : 0;
    const int64_t ne = in->input_edge_ends && in->input_triangle_edges ? in->num_input_edges : 0;
    s->num_edges = ne;
    s->vertex_angle = malloc((size_t)(np ? np : 1) * sizeof *s->vertex_angle);
    s->vertex_edge = malloc((size_t)(np ? np : 1) * sizeof *s->vertex_edge);
    s->edge_angle = malloc((size_t)(ne ? ne : 1) * sizeof *s->edge_angle);
    double *sum = malloc((size_t)(np ? np : 1) * sizeof *sum);
    double *corner_angle = malloc((size_t)(3 * nt + 1) * sizeof *corner_angle);
    int64_t *start = calloc((size_t)ne + 1, sizeof *start);
    int64_t *use = malloc((size_t)(3 * nt + 1) * sizeof *use);
    if (!s->vertex_angle || !s->vertex_edge || !s->edge_angle || !sum || !corner_angle ||
        !start || !use) {
        free(sum);
        free(corner_angle);
        free(start);
        free(use);
        fm_im_sharp_clear(s);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory for the input angles of %lld triangles", (long long)nt);
    }
    for (int64_t v = 0; v < np; v++) {
        s->vertex_angle[v] = NO_ANGLE;
        s->vertex_edge[v] = -1;
    }
    for (int64_t e = 0; e < ne; e++)
        s->edge_angle[e] = NO_ANGLE;
    face_angles(s, m, in, sum, corner_angle);
    if (ne)
        edge_angles(s, m, in, start, use);
    free(sum);
    free(corner_angle);
    free(start);
    free(use);
    return FM_OK;
}

/* Keeps the cause of smaller angle (the first of equal ones). */
static void consider(double angle, int kind, int64_t a, int64_t b, double *best, int *best_kind,
                     int64_t ids[2])
{
    if (!(angle < *best))
        return;
    *best = angle;
    *best_kind = kind;
    ids[0] = a < b || b < 0 ? a : b;
    ids[1] = a < b || b < 0 ? b : a;
}

int fm_im_forced_cause_of(const fm_im_mesh *m, const int64_t v[4], int64_t ids[2])
{
    const fm_im_sharp *s = m->sharp;
    double best = m->bad_min;
    int kind = FM_FORCED_NONE;
    ids[0] = ids[1] = -1;
    if (!s)
        return kind;
    for (int i = 0; i < 4; i++) {
        if (v[i] < 0 || v[i] >= s->num_points)
            continue; /* inserted by the improvement: on no input feature */
        int64_t e = -1;
        if (m->kind[v[i]] == FM_POINT_INPUT) {
            consider(s->vertex_angle[v[i]], FM_FORCED_FACE_ANGLE, v[i], -1, &best, &kind, ids);
            e = s->vertex_edge[v[i]];
        } else if (m->kind[v[i]] == FM_POINT_EDGE && s->owner) {
            e = s->owner[v[i]];
        }
        if (e >= 0 && e < s->num_edges)
            consider(s->edge_angle[e], FM_FORCED_DIHEDRAL, s->edge_ends[2 * e],
                     s->edge_ends[2 * e + 1], &best, &kind, ids);
    }
    return kind;
}

int fm_im_forced_cause(const fm_im_mesh *m, int64_t t, int64_t ids[2])
{
    const int32_t *tv = fm_im_tv(m, t);
    const int64_t v[4] = {tv[0], tv[1], tv[2], tv[3]};
    return fm_im_forced_cause_of(m, v, ids);
}
