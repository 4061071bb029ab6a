/*
 * lattice.c -- see lattice.h: the driver of the lattice's parts (lattice_internal.h).
 *
 * Three steps, each over integer lattice coordinates (I, J, K), world point
 * origin + unit * (I, J, K):
 *   1. candidates: the chosen lattice inside the model's bounding box (lattice_uniform.c;
 *      for adaptive, the corners and centres of the leaves of a 2:1-balanced octree,
 *      lattice_octree.c and lattice_adaptive.c), each with its local spacing s, produced
 *      one plane K at a time into a reused buffer (see cand_source) rather than all at
 *      once: on small models the first touch of fresh memory pages costs more than the
 *      arithmetic;
 *   2. the guard (lattice_guard.c): a candidate closer than guard_factor * s to an input
 *      triangle is dropped;
 *   3. the inside test (lattice_inside.c): the region the candidate lies in, by rays along
 *      +x, one per lattice line; exterior candidates are dropped.
 * Per lattice line the ray comes first (cheap per point), then the guard only for the
 * points it leaves (see run_guard_exterior).
 * The rays work on the ideal points (the lines are lattice lines); the guard and the output
 * on the points offset by jitter (lattice_internal.h), whose region is the ideal point's:
 * the offset is below the guard threshold that keeps every output point off the faces.
 */
#include "model/lattice_internal.h"

/* The smallest spacing accepted, relative to the bounding-box diagonal: it keeps the
 * threshold (>= 0.5e-6 diagonal) far above both the distance rounding (~1e-15) and the
 * ray slack below, which is what makes the double decisions safe. */
#define LATTICE_MIN_RELATIVE 1e-6
/* Crossings along a ray closer than this (relative to the diagonal) to the point or to
 * each other are "too close to call". The crossing abscissae computed in double are
 * accurate to ~1e-9 of the diagonal once grazing hits are excluded (LATTICE_GRAZING in
 * lattice_inside.c). */
#define LATTICE_RAY_SLACK 1e-7
/* The triangle octree keeps at most 3 triangles per leaf rather than
 * FM_OCTREE_LEAF_SIZE: every triangle a query gathers is then tested against each
 * candidate of a run or each ray of a plane, so leaves that gather fewer far triangles
 * pay for the deeper tree. */
#define LATTICE_OCTREE_LEAF 3
/* The bcc lattice of cube edge a has 2 points per a^3; a = 2^(1/3) h gives one point per
 * h^3 like the cubic lattice of spacing h, so that equal spacings mean equal densities
 * (and the adaptive lattice's near-surface spacing compares with the others'). Its
 * nearest-neighbour distance is then 0.866 a = 1.09 h. A literal, not cbrt(), so that
 * every libm gives the same points. */
#define LATTICE_CBRT2 1.2599210498948731648

/* Fills c->corner (the model's vertices, scaled: shared by the triangles rather than
 * copied per corner, a sixth of the memory) and c->scale, which depends only on the
 * triangles' corners. */
static fm_status scale_corners(lattice_ctx *c, fm_error *e)
{
    const int64_t n = c->tris->count, nv = c->m->num_vertices;
    c->corner = malloc((size_t)(nv ? nv : 1) * 3 * sizeof *c->corner);
    if (!c->corner)
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    double big = 0;
    for (int64_t t = 0; t < n; t++)
        for (int k = 0; k < 3; k++) {
            const double *p = fm_model_vertex(c->m, c->tris->vertices[3 * t + k]);
            for (int a = 0; a < 3; a++)
                big = max_d(big, fabs(p[a]));
        }
    int ex = big > 0 && isfinite(big) ? -ilogb(big) : 0;
    ex = ex > 1000 ? 1000 : (ex < -1000 ? -1000 : ex); /* 2^ex and 2^-ex both normal */
    c->scale = ldexp(1.0, ex);
    /* a vertex on no triangle may overflow here; it is never read */
    for (int64_t v = 0; v < nv; v++) {
        const double *p = fm_model_vertex(c->m, v);
        for (int a = 0; a < 3; a++)
            c->corner[3 * v + a] = p[a] * c->scale;
    }
    return FM_OK;
}

static int progress(const lattice_ctx *c, double fraction)
{
    return c->par->progress ? c->par->progress(c->par->progress_user, FM_STAGE_LATTICE, fraction) : 0;
}

static fm_status aborted(fm_error *e)
{
    return fm_fail(e, FM_ERR_ABORTED, -1, -1, -1, -1, -1, "aborted while generating the lattice");
}

/* The k-th smallest of v[0 .. n) (v is permuted): the value qsort would put at k,
 * by quickselect (median-of-three pivots, Hoare partition). */
static double select_kth(double *v, int64_t n, int64_t k)
{
    int64_t lo = 0, hi = n - 1;
    while (lo < hi) {
        const int64_t mid = lo + (hi - lo) / 2;
        double a = v[lo], b = v[mid], d = v[hi];
        const double pivot = a < b ? (b < d ? b : (a < d ? d : a)) : (a < d ? a : (b < d ? d : b));
        int64_t i = lo, j = hi;
        while (i <= j) {
            while (v[i] < pivot)
                i++;
            while (v[j] > pivot)
                j--;
            if (i <= j) {
                const double w = v[i];
                v[i++] = v[j];
                v[j--] = w;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            break; /* v[j+1 .. i-1] all equal the pivot */
    }
    return v[k];
}

static void source_free(cand_source *src)
{
    free(src->t.v);
    free(src->t.work);
    free(src->start);
    free(src->entry);
    free(src->keys);
    memset(src, 0, sizeof *src);
}

/* The next non-empty plane into out (its previous content dropped): 1, 0 when there is
 * none, -1 when out of memory. */
static int source_plane(const lattice_ctx *c, cand_source *src, cand_buf *out)
{
    while (src->k < src->kend) {
        const int64_t k = src->k++;
        if (src->adaptive) {
            const int64_t most = src->capkeys;
            if (out->cap < most) {
                candidate *v = realloc(out->v, (size_t)most * sizeof *v);
                if (!v)
                    return -1;
                out->v = v;
                out->cap = most;
            }
            fm_lattice_adaptive_plane(c, src, k, out);
        } else if (fm_lattice_uniform_plane(c, src, k, out) < 0)
            return -1;
        if (out->n > 0)
            return 1;
    }
    return 0;
}

/* ------------------------------------------------------------------------------------
 * Driver
 * ---------------------------------------------------------------------------------- */
void fm_lattice_params_from_options(const fm_options *options, fm_lattice_params *params)
{
    fm_options defaults;
    if (!options) {
        fm_options_default(&defaults);
        options = &defaults;
    }
    memset(params, 0, sizeof *params);
    params->kind = options->lattice;
    params->spacing = options->spacing;
    params->relative_spacing = options->relative_spacing;
    params->coarse = options->lattice_coarse > 0 ? options->lattice_coarse : 0;
    params->guard_factor = options->lattice_guard > 0 ? options->lattice_guard
                                                      : FM_LATTICE_GUARD_FACTOR;
    params->progress = options->progress;
    params->progress_user = options->progress_user;
    params->memory_limit = options->memory_limit;
}

void fm_lattice_points_free(fm_lattice_points *pts)
{
    if (!pts)
        return;
    free(pts->xyz);
    free(pts->spacing);
    free(pts->region);
    free(pts->cells);
    memset(pts, 0, sizeof *pts);
}

static fm_status setup(lattice_ctx *c, fm_error *e)
{
    const fm_model_triangles *tris = c->tris;
    const fm_lattice_params *par = c->par;
    if (tris->count == 0)
        return fm_fail(e, FM_ERR_EMPTY_MODEL, -1, -1, -1, -1, -1,
                       "the model has no triangles to fill with a lattice");
    fm_status sc = scale_corners(c, e);
    if (sc != FM_OK)
        return sc;
    for (int a = 0; a < 3; a++) {
        c->lo[a] = INFINITY;
        c->hi[a] = -INFINITY;
    }
    double *boxes = malloc((size_t)tris->count * 6 * sizeof *boxes);
    if (!boxes)
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t t = 0; t < tris->count; t++)
        for (int a = 0; a < 3; a++) {
            double l = INFINITY, h = -INFINITY;
            for (int k = 0; k < 3; k++) {
                const double x = tri_vertex(c, t, k)[a];
                l = min_d(l, x);
                h = max_d(h, x);
            }
            boxes[6 * t + a] = l;
            boxes[6 * t + 3 + a] = h;
            c->lo[a] = min_d(c->lo[a], l);
            c->hi[a] = max_d(c->hi[a], h);
        }
    fm_status s = fm_octree_build(boxes, tris->count, LATTICE_OCTREE_LEAF, FM_OCTREE_MAX_DEPTH,
                                  &c->tree);
    free(boxes);
    if (s != FM_OK)
        return fm_fail(e, s, -1, -1, -1, -1, -1, "could not build the triangle octree");
    fm_octree_item_boxes(c->tree, &c->tbox, &c->tpos);
    double d2 = 0;
    for (int a = 0; a < 3; a++) {
        d2 += (c->hi[a] - c->lo[a]) * (c->hi[a] - c->lo[a]);
        c->origin[a] = 0.5 * (c->lo[a] + c->hi[a]);
    }
    c->diag = sqrt(d2);
    if (!isfinite(c->diag) || !(c->diag > 0))
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "the model's bounding-box diagonal %g is unusable for a lattice",
                       c->diag / c->scale);
    /* The local input edge length: per triangle, the mean of its three edges. */
    c->target = malloc((size_t)tris->count * sizeof *c->target);
    double *sorted = malloc((size_t)tris->count * sizeof *sorted);
    if (!c->target || !sorted) {
        free(sorted);
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    for (int64_t t = 0; t < tris->count; t++) {
        double len = 0;
        for (int k = 0; k < 3; k++) {
            const double *a = tri_vertex(c, t, k), *b = tri_vertex(c, t, (k + 1) % 3);
            len += sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                        (b[2] - a[2]) * (b[2] - a[2]));
        }
        c->target[t] = sorted[t] = len / 3;
    }
    c->median_edge = select_kth(sorted, tris->count, tris->count / 2);
    free(sorted);
    const double floor_auto = FM_LATTICE_FLOOR_RELATIVE * c->diag;
    if (par->spacing > 0)
        c->h = par->spacing * c->scale;
    else if (par->relative_spacing > 0)
        c->h = par->relative_spacing * c->diag;
    else if (par->kind != FM_LATTICE_ADAPTIVE) /* automatic: the median input edge length */
        c->h = fmax(floor_auto, c->median_edge);
    else /* automatic adaptive: the floor, on the levels of the median input edge length */
        c->h = c->median_edge > floor_auto
                   ? ldexp(c->median_edge, -(int)floor(log2(c->median_edge / floor_auto)))
                   : floor_auto;
    if (!isfinite(c->h) || c->h < LATTICE_MIN_RELATIVE * c->diag)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "lattice spacing %g is unusable for a model of bounding-box diagonal %g "
                       "(it must be finite and at least %g of the diagonal)",
                       c->h / c->scale, c->diag / c->scale, LATTICE_MIN_RELATIVE);
    c->factor = par->guard_factor > 0 ? par->guard_factor : FM_LATTICE_GUARD_FACTOR;
    /* Only the hexagonal lattice is offset (see FM_LATTICE_JITTER). The offset (at most
     * sqrt(3) x jitter x s) stays within an eighth of the guard threshold, so the segment
     * from a point's ideal position (where its region is found) to the point itself, which
     * the guard keeps a threshold from every face, crosses none. */
    const double jitter_limit = c->factor / 8 / sqrt(3.0);
    c->jitter = par->kind == FM_LATTICE_HEXAGONAL ? fmin(FM_LATTICE_JITTER, jitter_limit) : 0;
    /* automatic: at least the median input edge, as the uniform lattices' spacing, so that
     * a model of few large triangles gets as few points inside as they do */
    c->coarse = par->coarse > 0 ? fmax(par->coarse * c->scale, c->h)
                                : fmax(fmax(FM_LATTICE_COARSE_RELATIVE * c->diag, c->h),
                                       c->median_edge);
    c->cell_scale = par->kind == FM_LATTICE_CUBIC ? 1.0 : LATTICE_CBRT2;
    c->unit = par->kind == FM_LATTICE_CUBIC ? c->h : 0.5 * LATTICE_CBRT2 * c->h;
    c->slack = LATTICE_RAY_SLACK * c->diag;
    c->labelled = c->m->num_faces > 0 && c->m->region_positive[0] != FM_UNLABELLED;
    return FM_OK;
}

/* Doubles the capacity of the outputs (at most to bound). -1 when out of memory (the
 * arrays are kept). */
static int grow_output(fm_lattice_points *out, int64_t *cap, int64_t bound, int extra)
{
    const int64_t c = 2 * *cap < bound ? 2 * *cap : bound;
    double *x = realloc(out->xyz, (size_t)c * 3 * sizeof *x);
    if (!x)
        return -1;
    out->xyz = x;
    if (extra) {
        double *sp = realloc(out->spacing, (size_t)c * sizeof *sp);
        if (!sp)
            return -1;
        out->spacing = sp;
        int32_t *rg = realloc(out->region, (size_t)c * sizeof *rg);
        if (!rg)
            return -1;
        out->region = rg;
    }
    *cap = c;
    return 0;
}

/* The guard and the exterior test, per lattice line: the line's ray first (cheap per
 * point), then the guard only for the points inside a region (most candidates of a
 * thin model are exterior) and for the ambiguous ones before re-casting them (a point
 * on a face is ambiguous for every ray, and the guard always drops it). */
static fm_status run_guard_exterior(lattice_ctx *c, cand_source *src, fm_lattice_points *out,
                                    fm_lattice_stats *st, fm_error *e)
{
    /* the outputs grow with the kept points (a few of the candidates) up to the bound */
    const int64_t bound = src->bound > 0 ? src->bound : 1;
    int64_t capout = bound < 4096 ? bound : 4096;
    const int extra = !c->par->points_only;
    out->xyz = malloc((size_t)capout * 3 * sizeof *out->xyz);
    out->spacing = extra ? malloc((size_t)capout * sizeof *out->spacing) : NULL;
    out->region = extra ? malloc((size_t)capout * sizeof *out->region) : NULL;
    if (!out->xyz || (extra && (!out->spacing || !out->region)))
        return fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    ray r;
    memset(&r, 0, sizeof r);
    r.c = c;
    fm_status s = FM_OK;
    const double margin = 0.125 * c->diag + c->h;
    const double xfar = c->hi[0] + margin;
    int64_t kept = 0, lines = 0;
    ray line; /* the lattice lines' casts; r is for re-casts */
    memset(&line, 0, sizeof line);
    line.c = c;
    line.p0[0] = c->lo[0] - margin;
    line.q[0] = xfar;
    line.axial = 1;
    slab sl;
    memset(&sl, 0, sizeof sl);
    /* any range holding the candidates' J gives the same sweep (see slab_gather) */
    sl.jmin = src->jlo;
    sl.jmax = src->jhi >= src->jlo ? src->jhi : src->jlo;
    sl.start = malloc((size_t)((int64_t)sl.jmax - sl.jmin + 3) * sizeof *sl.start);
    guard_lines g;
    memset(&g, 0, sizeof g);
    cand_buf plane = {0};
    const cand_buf *b = &plane;
    int64_t capline = 0;
    if (!sl.start) {
        s = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        goto done;
    }
    for (;;) {
        const int got = source_plane(c, src, &plane);
        if (got < 0) {
            s = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                        "out of memory for the lattice candidates");
            goto done;
        }
        if (got == 0)
            break;
        const int64_t n = plane.n;
        st->proposed += n;
        if (n > capline) {
            int32_t *rg = realloc(g.reg, (size_t)n * sizeof *rg);
            if (rg)
                g.reg = rg;
            int64_t *ix = rg ? realloc(g.idx, (size_t)n * sizeof *ix) : NULL;
            if (ix)
                g.idx = ix;
            uint8_t *gd = ix ? realloc(g.guarded, (size_t)n) : NULL;
            if (!gd) {
                s = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
                goto done;
            }
            g.guarded = gd;
            capline = n;
        }
        const double fraction = (double)(src->k - src->kbegin) /
                                (double)(src->kend > src->kbegin ? src->kend - src->kbegin : 1);
        for (int64_t i0 = 0; i0 < n;) {
            int64_t i1 = i0 + 1;
            while (i1 < n && b->v[i1].ijk[1] == b->v[i0].ijk[1]) /* one plane: same K */
                i1++;
            if ((++lines & 255) == 0 && progress(c, 0.2 + 0.8 * fraction)) {
                s = aborted(e);
                goto done;
            }
            double p[3];
            world(c, b->v[i0].ijk, p);
            int oom = 0;
            if (i0 == 0) /* a new plane */
                oom = fm_lattice_slab_gather(c, &sl, line.p0[0], xfar, p[2]) < 0;
            line.p0[1] = line.q[1] = p[1];
            line.p0[2] = line.q[2] = p[2];
            oom = oom || fm_lattice_cast_line(&line, &sl, p[1], b->v[i0].ijk[1]) < 0;
            /* the rays first, then the guard of the points they leave, by runs */
            int64_t nguard = 0;
            ray_cursor cur;
            fm_lattice_cursor_reset(&cur);
            for (int64_t i = i0; i < i1 && !oom; i++) {
                world(c, b->v[i].ijk, p);
                const int32_t reg = fm_lattice_region_on_ray(&line, p, &cur);
                g.reg[i - i0] = reg;
                if (reg == REGION_AMBIGUOUS || reg >= 0)
                    g.idx[nguard++] = i;
            }
            for (int64_t j0 = 0; j0 < nguard && !oom;) {
                int64_t j1 = fm_lattice_guard_run_end(c, b, g.idx, j0, nguard);
                oom = fm_lattice_guard_run(c, b, &g, j0, j1) < 0;
                j0 = j1;
            }
            for (int64_t i = i0, j = 0; i < i1 && !oom; i++) {
                int32_t reg = g.reg[i - i0];
                if (reg != REGION_AMBIGUOUS && reg < 0) {
                    st->rejected_exterior++;
                    continue;
                }
                lattice_point(c, b->v[i].ijk, b->v[i].s, p);
                if (g.guarded[j++]) {
                    st->rejected_guard++;
                    continue;
                }
                if (reg == REGION_AMBIGUOUS) {
                    st->recast++;
                    reg = fm_lattice_region_by_recast(&r, p, b->v[i].s, xfar);
                }
                if (reg == INT32_MIN) {
                    oom = 1;
                    break;
                }
                if (reg == REGION_AMBIGUOUS) {
                    st->rejected_unresolved++;
                    continue;
                }
                if (reg < 0) {
                    st->rejected_exterior++;
                    continue;
                }
                if (kept == capout && grow_output(out, &capout, bound, extra) < 0) {
                    oom = 1;
                    break;
                }
                memcpy(out->xyz + 3 * kept, p, sizeof p);
                if (extra) {
                    out->spacing[kept] = b->v[i].s;
                    out->region[kept] = reg;
                }
                kept++;
            }
            if (oom) {
                s = fm_fail(e, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory casting rays");
                goto done;
            }
            i0 = i1;
        }
    }
done:
    free(plane.v);
    free(r.sharp);
    free(r.fuzzy);
    free(line.sharp);
    free(line.fuzzy);
    free(sl.v);
    free(sl.active);
    free(sl.enter);
    free(sl.start);
    free(sl.tmp);
    free(g.reg);
    free(g.idx);
    free(g.guarded);
    free(g.tri);
    out->count = kept;
    return s;
}

fm_status fm_lattice_build(const fm_model *m, const fm_model_triangles *tris,
                           const fm_lattice_params *params, fm_predicates *pred,
                           fm_lattice_points *out, fm_lattice_stats *stats, fm_error *e)
{
    const double t0 = fm_seconds();
    fm_lattice_stats st;
    memset(&st, 0, sizeof st);
    if (stats)
        *stats = st;
    if (!out)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no lattice output given");
    memset(out, 0, sizeof *out);
    if (!m || !tris || !params || !pred)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "fm_lattice_build needs a model, its triangles, parameters and predicates");
    if (params->kind == FM_LATTICE_NONE)
        return FM_OK;
    if (params->kind != FM_LATTICE_CUBIC && params->kind != FM_LATTICE_HEXAGONAL &&
        params->kind != FM_LATTICE_ADAPTIVE)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "unknown lattice kind %d",
                       (int)params->kind);
    lattice_ctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.tris = tris;
    c.pred = pred;
    c.par = params;
    cand_source src;
    memset(&src, 0, sizeof src);
    fm_status s = setup(&c, e);
    if (s == FM_OK && progress(&c, 0))
        s = aborted(e);
    if (s == FM_OK)
        s = params->kind == FM_LATTICE_ADAPTIVE
                ? fm_lattice_adaptive_source(&c, &src, out, e)
                : fm_lattice_uniform_source(&c, params->kind == FM_LATTICE_HEXAGONAL, &src, e);
    if (s == FM_OK && progress(&c, 0.2))
        s = aborted(e);
    if (s == FM_OK)
        s = run_guard_exterior(&c, &src, out, &st, e);
    if (s == FM_OK && progress(&c, 1))
        s = aborted(e);
    source_free(&src);
    free(c.target);
    free(c.normal);
    free(c.corner);
    fm_octree_free(c.tree);
    if (s != FM_OK) {
        fm_lattice_points_free(out);
        return s;
    }
    /* back to model units (exact: a power of two) */
    const double inv = 1.0 / c.scale;
    for (int64_t i = 0; i < 3 * out->count; i++)
        out->xyz[i] *= inv;
    for (int64_t i = 0; i < out->count && out->spacing; i++)
        out->spacing[i] *= inv;
    for (int64_t i = 0; i < 4 * out->num_cells && out->cells; i++)
        out->cells[i] *= inv;
    st.inserted = out->count;
    st.spacing = c.h * inv;
    st.median_edge = c.median_edge * inv;
    st.coarse = c.coarse * inv;
    st.threshold = c.factor * c.h * inv;
    for (int a = 0; a < 3; a++)
        st.origin[a] = c.origin[a] * inv;
    st.unit = c.unit * inv;
    st.cells = c.leaves;
    st.seconds = fm_seconds() - t0;
    if (stats)
        *stats = st;
    return FM_OK;
}

fm_status fm_lattice_generate(const fm_model *m, const fm_model_triangles *tris,
                              const fm_options *options, fm_predicates *pred, double **xyz,
                              int64_t *count, fm_lattice_stats *stats, fm_size_field *field,
                              fm_error *e)
{
    if (!xyz || !count)
        return fm_fail(e, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no lattice output given");
    *xyz = NULL;
    *count = 0;
    if (field)
        memset(field, 0, sizeof *field);
    fm_lattice_params par;
    fm_lattice_params_from_options(options, &par);
    par.points_only = 1;
    par.keep_cells = field != NULL && par.kind == FM_LATTICE_ADAPTIVE;
    fm_lattice_points pts;
    fm_lattice_stats st;
    fm_status s = fm_lattice_build(m, tris, &par, pred, &pts, &st, e);
    if (stats)
        *stats = st;
    if (s != FM_OK)
        return s;
    if (field && par.kind == FM_LATTICE_ADAPTIVE) {
        s = fm_size_field_leaves(field, pts.cells, pts.num_cells, LATTICE_CBRT2, e);
        pts.cells = NULL;
    } else if (field && par.kind != FM_LATTICE_NONE) {
        fm_size_field_uniform(field, st.spacing);
    }
    if (s != FM_OK) {
        fm_lattice_points_free(&pts);
        return s;
    }
    if (pts.count > 0) {
        *xyz = pts.xyz;
        pts.xyz = NULL;
    }
    *count = pts.count;
    fm_lattice_points_free(&pts);
    return FM_OK;
}
