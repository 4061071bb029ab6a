/*
 * flip.c -- the 2-3, 3-2 and 4-4 flips.
 *
 * Each flip names the old tets and the vertex sets of the new ones and lets fm_im_replace
 * check that the new tets tile the same polyhedron, are positively oriented (exact) and
 * raise the worst quality. A flip never removes a wall: 2-3 requires its shared face, 3-2
 * and 4-4 require every face around the removed edge to be an interior face of one region
 * and not a constrained triangle (which also excludes boundary edges and edges of
 * constrained triangles, since such a triangle would be one of those faces).
 */
#include <math.h>

#include "improve/improve_mesh.h"

static double worst_of(const fm_im_mesh *m, const int64_t *t, int n)
{
    double w = HUGE_VAL;
    for (int i = 0; i < n; i++)
        w = fmin(w, fm_im_quality(m, t[i]));
    return w;
}

static int local_index(const fm_im_mesh *m, int64_t t, int64_t v)
{
    for (int i = 0; i < 4; i++)
        if (fm_im_tv(m, t)[i] == v)
            return i;
    return -1;
}

int fm_im_flip23(fm_im_mesh *m, int64_t t, int f)
{
    if (fm_im_is_wall(m, t, f))
        return 0;
    const int64_t r = fm_im_nb(m, 4 * t + f);
    const int64_t u = r >> 2;
    const int64_t d = fm_im_tv(m, t)[f], e = fm_im_tv(m, u)[(r & 3)];
    const int64_t a = fm_im_tv(m, t)[((f + 1) & 3)], b = fm_im_tv(m, t)[((f + 2) & 3)],
                  c = fm_im_tv(m, t)[((f + 3) & 3)];
    const int64_t old[2] = {t, u};
    const int64_t nv[3][4] = {{d, e, a, b}, {d, e, b, c}, {d, e, c, a}};
    return fm_im_replace(m, old, 2, nv, 3, worst_of(m, old, 2), 1, NULL);
}

int fm_im_edge_ring(const fm_im_mesh *m, int64_t t, int i, int j, int64_t *around,
                    int64_t *ring, int max, int64_t *a, int64_t *b)
{
    int k = -1, l = -1;
    for (int x = 0; x < 4; x++)
        if (x != i && x != j) {
            if (k < 0)
                k = x;
            else
                l = x;
        }
    *a = fm_im_tv(m, t)[i];
    *b = fm_im_tv(m, t)[j];
    around[0] = t;
    ring[0] = fm_im_tv(m, t)[k];
    ring[1] = fm_im_tv(m, t)[l];
    int n = 1;
    for (;;) {
        const int64_t cur = around[n - 1];
        const int f = local_index(m, cur, ring[n - 1]);
        if (f < 0 || fm_im_is_wall(m, cur, f))
            return 0;
        const int64_t next = fm_im_nb(m, 4 * cur + f) >> 2;
        if (next == t)
            return ring[n] == ring[0] ? n : 0;
        if (n == max)
            return 0;
        around[n] = next;
        int64_t e = -1;
        for (int x = 0; x < 4; x++) {
            const int64_t w = fm_im_tv(m, next)[x];
            if (w != *a && w != *b && w != ring[n])
                e = w;
        }
        ring[n + 1] = e;
        n++;
    }
}

int fm_im_flip32(fm_im_mesh *m, int64_t t, int i, int j)
{
    int64_t around[3], ring[4], a, b;
    if (fm_im_edge_ring(m, t, i, j, around, ring, 3, &a, &b) != 3)
        return 0;
    const int64_t nv[2][4] = {{ring[0], ring[1], ring[2], a}, {ring[0], ring[1], ring[2], b}};
    return fm_im_replace(m, around, 3, nv, 2, worst_of(m, around, 3), 1, NULL);
}

int fm_im_flip44(fm_im_mesh *m, int64_t t, int i, int j)
{
    int64_t around[4], ring[5], a, b;
    if (fm_im_edge_ring(m, t, i, j, around, ring, 4, &a, &b) != 4)
        return 0;
    const double before = worst_of(m, around, 4);
    /* the two ways to re-triangulate the octahedron: new edge ring0-ring2 or ring1-ring3 */
    int64_t nv[2][4][4];
    for (int s = 0; s < 2; s++) {
        const int64_t p = ring[s], q = ring[s + 2];
        const int64_t o1 = ring[s + 1], o2 = ring[(s + 3) & 3];
        const int64_t sets[4][4] = {{p, q, a, o1}, {p, q, o1, b}, {p, q, b, o2}, {p, q, o2, a}};
        for (int x = 0; x < 4; x++)
            for (int y = 0; y < 4; y++)
                nv[s][x][y] = sets[x][y];
    }
    double q0 = -HUGE_VAL, q1 = -HUGE_VAL;
    const int ok0 = fm_im_replace(m, around, 4, (const int64_t(*)[4])nv[0], 4, before, 0, &q0);
    const int ok1 = fm_im_replace(m, around, 4, (const int64_t(*)[4])nv[1], 4, before, 0, &q1);
    if (ok0 < 0 || ok1 < 0)
        return -1;
    if (!ok0 && !ok1)
        return 0;
    const int s = ok0 && (!ok1 || q0 >= q1) ? 0 : 1;
    return fm_im_replace(m, around, 4, (const int64_t(*)[4])nv[s], 4, before, 1, NULL);
}
