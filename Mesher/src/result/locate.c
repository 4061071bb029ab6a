/*
 * locate.c -- exact point location in the result mesh, and the quality of its tets.
 *
 * A point lies in the closed tet (a, b, c, d), positively oriented, exactly when each of
 * orient3d(p,b,c,d), orient3d(a,p,c,d), orient3d(a,b,p,d), orient3d(a,b,c,p) is >= 0:
 * each is the tet's orientation with one vertex moved to p, i.e. the sign of p's
 * barycentric coordinate of that vertex. The predicates are exact, so a point on a face,
 * edge or vertex is in every tet that shares it, and in no other.
 */
#include <math.h>
#include <stdlib.h>

#include "common.h"
#include "improve/improve.h"
#include "kernel/predicates.h"
#include "result/locate.h"

static int in_closed_tet(fm_predicates *p, const double *x, const double *const v[4])
{
    return fm_orient3d(p, x, v[1], v[2], v[3]) >= 0 && fm_orient3d(p, v[0], x, v[2], v[3]) >= 0 &&
           fm_orient3d(p, v[0], v[1], x, v[3]) >= 0 && fm_orient3d(p, v[0], v[1], v[2], x) >= 0;
}

typedef struct {
    double x;
    int64_t point;
} by_x;

static int compare_by_x(const void *pa, const void *pb)
{
    const by_x *a = pa, *b = pb;
    if (a->x != b->x)
        return a->x < b->x ? -1 : 1;
    return a->point < b->point ? -1 : (a->point > b->point);
}

fm_status fm_locate_points(const fm_mesh *mesh, const double *xyz, int64_t n, int64_t *tet,
                           int64_t *other, fm_error *error)
{
    fm_error_clear(error);
    if (!mesh || (n > 0 && (!xyz || !tet)) || n < 0)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "point location needs a mesh, the points and an output array");
    if ((fm_mesh_num_points(mesh) > 0 && !fm_mesh_points(mesh)) ||
        (fm_mesh_num_tets(mesh) > 0 && (!fm_mesh_tets(mesh) || !fm_mesh_tet_regions(mesh))))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "point location needs the mesh's points, tets and tet regions, and one "
                       "of them was handed over (fm_mesh_take_array)");
    by_x *order = malloc((size_t)(n ? n : 1) * sizeof *order);
    if (!order)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory locating %lld points", (long long)n);
    /* The points sorted by x: a tet's candidates are a contiguous run of them. A point
     * with a NaN coordinate is in no tet and is left out of the sort. */
    int64_t m = 0;
    for (int64_t i = 0; i < n; i++) {
        tet[i] = -1;
        if (other)
            other[i] = -1;
        const double *x = &xyz[3 * i];
        if (x[0] == x[0] && x[1] == x[1] && x[2] == x[2])
            order[m++] = (by_x){x[0], i};
    }
    qsort(order, (size_t)m, sizeof *order, compare_by_x);

    const double *points = fm_mesh_points(mesh);
    const int64_t *tets = fm_mesh_tets(mesh);
    const int32_t *regions = fm_mesh_tet_regions(mesh);
    fm_predicates pred;
    fm_predicates_init(&pred);
    int64_t unresolved = m; /* points that may still change their answer */
    for (int64_t t = 0; t < fm_mesh_num_tets(mesh) && unresolved > 0; t++) {
        const double *v[4];
        double lo[3], hi[3];
        for (int i = 0; i < 4; i++)
            v[i] = &points[3 * tets[4 * t + i]];
        for (int k = 0; k < 3; k++) {
            lo[k] = hi[k] = v[0][k];
            for (int i = 1; i < 4; i++) {
                lo[k] = v[i][k] < lo[k] ? v[i][k] : lo[k];
                hi[k] = v[i][k] > hi[k] ? v[i][k] : hi[k];
            }
        }
        /* the first candidate: the lowest position whose x is >= lo[0] */
        int64_t a = 0, b = m;
        while (a < b) {
            const int64_t mid = a + (b - a) / 2;
            if (order[mid].x < lo[0])
                a = mid + 1;
            else
                b = mid;
        }
        /* A point inside the tet is inside its bounding box; comparing doubles is exact. */
        for (int64_t k = a; k < m && order[k].x <= hi[0]; k++) {
            const int64_t i = order[k].point;
            const double *x = &xyz[3 * i];
            if (x[1] < lo[1] || x[1] > hi[1] || x[2] < lo[2] || x[2] > hi[2])
                continue;
            const int found = tet[i] >= 0;
            if (found && (!other || other[i] >= 0 || regions[tet[i]] == regions[t]))
                continue;
            if (!in_closed_tet(&pred, x, v))
                continue;
            if (!found) {
                tet[i] = t;
                unresolved -= !other;
            } else {
                other[i] = t;
                unresolved--;
            }
        }
    }
    fm_predicates_clear(&pred);
    free(order);
    return FM_OK;
}

fm_status fm_mesh_locate_points(const fm_mesh *mesh, const double *xyz, int64_t n, int64_t *tet,
                                fm_error *error)
{
    return fm_locate_points(mesh, xyz, n, tet, NULL, error);
}

void fm_mesh_tet_dihedral_range(const fm_mesh *mesh, double *min_degrees, double *max_degrees)
{
    const double *points = fm_mesh_points(mesh);
    const int64_t *tets = fm_mesh_tets(mesh);
    if (!points || !tets) {
        for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++) {
            if (min_degrees)
                min_degrees[t] = NAN;
            if (max_degrees)
                max_degrees[t] = NAN;
        }
        return;
    }
    for (int64_t t = 0; t < fm_mesh_num_tets(mesh); t++) {
        const double *p[4];
        for (int i = 0; i < 4; i++)
            p[i] = &points[3 * tets[4 * t + i]];
        double lo, hi;
        fm_tet_dihedral_range(p, &lo, &hi);
        if (min_degrees)
            min_degrees[t] = lo;
        if (max_degrees)
            max_degrees[t] = hi;
    }
}
