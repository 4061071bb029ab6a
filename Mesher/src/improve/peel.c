/*
 * peel.c -- sliver peel-off on the outer boundary.
 *
 * A bad tet with a face on the outer boundary leaves its region (it becomes a tet of none,
 * which no operation touches and the result leaves out) when that does not uncover the
 * input: none of its boundary faces is a constrained triangle (with a conforming mesh
 * every outer boundary face is one, so this applies only to meshes whose boundary is not
 * all input). The boundary must stay a manifold: with one boundary face, the opposite
 * vertex must not already be on the boundary; with two, the edge the other two faces
 * share must not already be a boundary edge; with three or four, a vertex would lose its
 * last tet, which is refused. Peeling changes the meshed volume by the sliver's volume,
 * which is why the schedule runs it only when asked.
 */
#include "improve/improve_mesh.h"

/* Whether face f of tet t is on the boundary: no tet or a tet of no region behind it. */
static int outside(const fm_im_mesh *m, int64_t t, int f)
{
    const int64_t r = fm_im_nb(m, 4 * t + f);
    return r < 0 || m->reg[r >> 2] < 0;
}

/* Whether a tet other than skip has a boundary face containing v (and w, if w >= 0).
 * *error is set when the star could not be collected. */
static int on_boundary(fm_im_mesh *m, int64_t v, int64_t skip, int64_t w, int *error)
{
    const int64_t n = fm_im_vertex_star(m, v);
    if (n < 0) {
        *error = 1;
        return 1;
    }
    for (int64_t k = 0; k < n; k++) {
        const int64_t t = m->star[k];
        if (t == skip)
            continue;
        for (int f = 0; f < 4; f++) {
            if (!outside(m, t, f) || fm_im_tv(m, t)[f] == v)
                continue;
            if (w < 0)
                return 1;
            for (int i = 0; i < 4; i++)
                if (i != f && fm_im_tv(m, t)[i] == w)
                    return 1;
        }
    }
    return 0;
}

int fm_im_peel(fm_im_mesh *m, int64_t t)
{
    if (!fm_im_is_bad(m, t, NULL, NULL))
        return 0;
    int nb = 0, inner[4], ni = 0;
    for (int f = 0; f < 4; f++) {
        if (outside(m, t, f)) {
            int64_t fv[3];
            fm_im_face_out(m, t, f, fv);
            if (fm_im_is_constrained(m, fv[0], fv[1], fv[2]))
                return 0;
            nb++;
        } else {
            inner[ni++] = f;
        }
    }
    if (nb == 0 || nb > 2)
        return 0;
    int error = 0;
    if (nb == 1) {
        /* the vertex opposite the boundary face */
        int apex = -1;
        for (int f = 0; f < 4; f++)
            if (outside(m, t, f))
                apex = f;
        if (on_boundary(m, fm_im_tv(m, t)[apex], t, -1, &error))
            return error ? -1 : 0;
    } else {
        /* the two inner faces share the edge opposite the two boundary faces' shared edge;
         * its endpoints are the vertices opposite the boundary faces */
        int64_t c = -1, d = -1;
        for (int f = 0; f < 4; f++)
            if (outside(m, t, f)) {
                if (c < 0)
                    c = fm_im_tv(m, t)[f];
                else
                    d = fm_im_tv(m, t)[f];
            }
        if (on_boundary(m, c, t, d, &error))
            return error ? -1 : 0;
    }
    /* hints first (through an inner face containing the vertex), then the tet leaves its
     * region */
    for (int i = 0; i < 4; i++) {
        const int64_t v = fm_im_tv(m, t)[i];
        if (m->vtet[v] != t)
            continue;
        for (int k = 0; k < ni; k++)
            if (inner[k] != i)
                m->vtet[v] = fm_im_nb(m, 4 * t + inner[k]) >> 2;
    }
    /* its vertices are now on unconstrained boundary faces: they must not move */
    for (int i = 0; i < 4; i++)
        m->mode[fm_im_tv(m, t)[i]] = FM_IM_FIXED;
    m->clock++;
    fm_im_touch_tet(m, t);
    m->reg[t] = -1; /* outside now: its inner faces are boundary faces of its neighbours */
    m->live--;
    return 1;
}
