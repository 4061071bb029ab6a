/*
 * quality.c -- dihedral angles and the smallest-sine quality of a tet.
 *
 * With outward face area vectors N_k (twice the area, face opposite vertex k) and
 * D = det[p1-p0; p2-p0; p3-p0] (six times the signed volume), the dihedral angle at edge
 * (i, j), between the faces opposite k and l, has
 *     sin = D |p_i - p_j| / (|N_k| |N_l|),   cos = -N_k . N_l / (|N_k| |N_l|),
 * so the angle is atan2(D |p_i - p_j|, -N_k . N_l) and the sine keeps the sign of the
 * volume: an inverted tet has a negative quality, which the line searches use to stay away
 * from inversion (validity itself is always decided by the exact orient3d).
 */
#include <math.h>

#include "improve/improve.h"
#include "kernel/tet.h"

#define DEGREES_PER_RADIAN (180.0 / 3.14159265358979323846)


typedef struct {
    double n[4][3];   /* outward area vectors */
    double len[4];    /* their lengths */
    double det;
} tet_frame;

static inline void frame(const double *const p[4], tet_frame *f)
{
    for (int k = 0; k < 4; k++) {
        const double *a = p[fm_tet_out_face[k][0]], *b = p[fm_tet_out_face[k][1]], *c = p[fm_tet_out_face[k][2]];
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        f->n[k][0] = u[1] * v[2] - u[2] * v[1];
        f->n[k][1] = u[2] * v[0] - u[0] * v[2];
        f->n[k][2] = u[0] * v[1] - u[1] * v[0];
        f->len[k] = sqrt(f->n[k][0] * f->n[k][0] + f->n[k][1] * f->n[k][1] +
                         f->n[k][2] * f->n[k][2]);
    }
    /* the face opposite 0 has outward normal N_0, so D = -N_0 . (p0 - p1) */
    f->det = -(f->n[0][0] * (p[0][0] - p[1][0]) + f->n[0][1] * (p[0][1] - p[1][1]) +
               f->n[0][2] * (p[0][2] - p[1][2]));
}

static inline double edge_length(const double *a, const double *b)
{
    const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

int fm_tet_dihedral_angles(const double *const p[4], double angles[6])
{
    tet_frame f;
    frame(p, &f);
    int ok = 1;
    for (int e = 0; e < 6; e++) {
        const int i = fm_tet_edge[e][0], j = fm_tet_edge[e][1], k = fm_tet_edge[e][2], l = fm_tet_edge[e][3];
        if (f.len[k] == 0 || f.len[l] == 0) {
            angles[e] = 0;
            ok = 0;
            continue;
        }
        const double dot = f.n[k][0] * f.n[l][0] + f.n[k][1] * f.n[l][1] + f.n[k][2] * f.n[l][2];
        angles[e] = atan2(f.det * edge_length(p[i], p[j]), -dot) * DEGREES_PER_RADIAN;
        if (angles[e] < 0) /* inverted: report the angle as measured, folded to [0, 180] */
            angles[e] = -angles[e];
    }
    return ok && f.det != 0;
}

double fm_tet_min_sine(const double *const p[4])
{
    tet_frame f;
    frame(p, &f);
    double best = HUGE_VAL;
    for (int e = 0; e < 6; e++) {
        const int i = fm_tet_edge[e][0], j = fm_tet_edge[e][1], k = fm_tet_edge[e][2], l = fm_tet_edge[e][3];
        const double den = f.len[k] * f.len[l];
        if (den == 0)
            return f.det < 0 ? -1.0 : 0.0;
        const double s = f.det * edge_length(p[i], p[j]) / den;
        if (s < best)
            best = s;
    }
    return best;
}

void fm_tet_measure(const double *const p[4], double cos_min, double cos_max,
                    fm_tet_measures *out)
{
    /* the angles folded to [0, 180] (as fm_tet_dihedral_angles reports them) are the
     * arccosines of -N_k . N_l / (|N_k| |N_l|): the extremes need two acos, not six atan2 */
    tet_frame f;
    frame(p, &f);
    double cmax = -HUGE_VAL, cmin = HUGE_VAL, sine = HUGE_VAL, first = HUGE_VAL;
    int flat = 0;         /* an edge between two faces of zero area */
    int bad = !(f.det > 0);
    for (int e = 0; e < 6; e++) {
        const int i = fm_tet_edge[e][0], j = fm_tet_edge[e][1], k = fm_tet_edge[e][2], l = fm_tet_edge[e][3];
        const double den = f.len[k] * f.len[l];
        if (den == 0) {
            const double s = f.det < 0 ? -1.0 : 0.0;
            if (!flat) /* fm_tet_min_sine returns this value at the first such edge */
                first = s;
            flat = 1;
            sine = fm_fmin(sine, s);
            bad = 1;
            cmax = 1; /* degenerate: as fm_tet_dihedral_angles, angle 0 */
            cmin = fm_fmin(cmin, 1);
            continue;
        }
        const double s = f.det * edge_length(p[i], p[j]) / den;
        sine = fm_fmin(sine, s);
        if (!flat && s < first) /* the comparison of fm_tet_min_sine */
            first = s;
        if (f.det == 0) {
            cmax = 1;
            cmin = fm_fmin(cmin, 1);
            continue;
        }
        double c = -(f.n[k][0] * f.n[l][0] + f.n[k][1] * f.n[l][1] + f.n[k][2] * f.n[l][2]) / den;
        bad |= c > cos_min || c < cos_max; /* before the clamp, as fm_tet_is_bad_cos */
        c = c > 1 ? 1 : (c < -1 ? -1 : c);
        cmax = fm_fmax(cmax, c);
        cmin = fm_fmin(cmin, c);
    }
    out->min_sine = first;
    out->range_sine = sine;
    out->min_deg = acos(cmax) * DEGREES_PER_RADIAN;
    out->max_deg = acos(cmin) * DEGREES_PER_RADIAN;
    out->bad_cos = bad;
}

double fm_tet_quality_range(const double *const p[4], double *min_deg, double *max_deg)
{
    fm_tet_measures q;
    fm_tet_measure(p, 1, -1, &q);
    *min_deg = q.min_deg;
    *max_deg = q.max_deg;
    return q.range_sine;
}

void fm_tet_dihedral_range(const double *const p[4], double *min_deg, double *max_deg)
{
    (void)fm_tet_quality_range(p, min_deg, max_deg);
}

static int bin_of(double deg)
{
    int b = (int)floor(deg / (180.0 / FM_HISTOGRAM_BINS));
    return b < 0 ? 0 : (b >= FM_HISTOGRAM_BINS ? FM_HISTOGRAM_BINS - 1 : b);
}

void fm_dihedral_histogram_add(double min_deg, double max_deg, int64_t *min_hist,
                               int64_t *max_hist)
{
    if (min_hist)
        min_hist[bin_of(min_deg)]++;
    if (max_hist)
        max_hist[bin_of(max_deg)]++;
}

int fm_dihedral_is_bad(double min_deg, double max_deg, double bad_min, double bad_max)
{
    return min_deg < bad_min || max_deg > bad_max;
}

int fm_tet_is_bad_cos(const double *const p[4], double cos_min, double cos_max)
{
    tet_frame f;
    frame(p, &f);
    if (!(f.det > 0))
        return 1;
    for (int e = 0; e < 6; e++) {
        const int k = fm_tet_edge[e][2], l = fm_tet_edge[e][3];
        const double den = f.len[k] * f.len[l];
        if (den == 0)
            return 1;
        const double c = -(f.n[k][0] * f.n[l][0] + f.n[k][1] * f.n[l][1] + f.n[k][2] * f.n[l][2]) / den;
        if (c > cos_min || c < cos_max)
            return 1;
    }
    return 0;
}
