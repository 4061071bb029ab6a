/*
 * peel.c -- sliver peel-off on the outer boundary.
 *
 * A bad tet with a face on the outer boundary is removed when that does not uncover the
 * input: none of its boundary faces is a constrained triangle (with a conforming mesh
 * every outer boundary face is one, so this applies only to meshes whose boundary is not
 * all input). The boundary must stay a manifold: with one boundary face, the opposite
 * vertex must not already be on the boundary; with two, the edge the other two faces
 * share must not already be a boundary edge; with three or four, a vertex would lose its
 * last tet, which is refused. Peeling changes the meshed volume by the sliver's volume,
 * which is why the schedule runs it only when asked.
 */
#include "improve/improve_mesh.h"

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
            if (m->tn[4 * t + f] >= 0 || m->tv[4 * t + f] == v)
                continue;
            if (w < 0)
                return 1;
            for (int i = 0; i < 4; i++)
                if (i != f && m->tv[4 * t + i] == w)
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
        if (m->tn[4 * t + f] < 0) {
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
            if (m->tn[4 * t + f] < 0)
                apex = f;
        if (on_boundary(m, m->tv[4 * t + apex], t, -1, &error))
            return error ? -1 : 0;
    } else {
        /* the two inner faces share the edge opposite the two boundary faces' shared edge;
         * its endpoints are the vertices opposite the boundary faces */
        int64_t c = -1, d = -1;
        for (int f = 0; f < 4; f++)
            if (m->tn[4 * t + f] < 0) {
                if (c < 0)
                    c = m->tv[4 * t + f];
                else
                    d = m->tv[4 * t + f];
            }
        if (on_boundary(m, c, t, d, &error))
            return error ? -1 : 0;
    }
    /* hints first (through an inner face containing the vertex), then unlink: the inner
     * faces become boundary faces of their neighbours */
    for (int i = 0; i < 4; i++) {
        const int64_t v = m->tv[4 * t + i];
        if (m->vtet[v] != t)
            continue;
        for (int k = 0; k < ni; k++)
            if (inner[k] != i)
                m->vtet[v] = m->tn[4 * t + inner[k]] >> 2;
    }
    for (int k = 0; k < ni; k++)
        m->tn[m->tn[4 * t + inner[k]]] = -1;
    /* its vertices are now on unconstrained boundary faces: they must not move */
    for (int i = 0; i < 4; i++)
        m->mode[m->tv[4 * t + i]] = FM_IM_FIXED;
    m->clock++;
    fm_im_touch_tet(m, t);
    m->dead[t] = 1;
    m->tn[4 * t] = m->free_head;
    m->free_head = t;
    m->live--;
    return 1;
}
