/*
 * interfaces.c -- the interface stage of a build in parts (fm_interfaces_build): every
 * input face triangulated once, for all parts, at the size of the parts' lattice.
 *
 * The model goes through the pipeline without lattice points and without improvement,
 * with the boundary sizing points of the parts' lattice (pipeline.h, sizing_only): the
 * recovered constrained triangles are then about the lattice's local spacing, and they
 * are kept with their points and sides. Everything else of that mesh (its volume points
 * and tets) is dropped: it only served to recover the faces.
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "parts/parts.h"
#include "pipeline.h"

void fm_interfaces_free(fm_interfaces *ifc)
{
    if (!ifc)
        return;
    free(ifc->part_of_region);
    free(ifc->xyz);
    free(ifc->kind);
    free(ifc->point_edge);
    free(ifc->point_face);
    free(ifc->point_region);
    free(ifc->triangles);
    free(ifc->triangle_face);
    free(ifc->triangle_fragment);
    free(ifc->triangle_positive);
    free(ifc->triangle_negative);
    free(ifc);
}

/* The regions of the mesh: one more than the largest tet region or triangle side. */
static int32_t mesh_regions(const fm_mesh *m)
{
    int32_t n = 0;
    const int32_t *tr = fm_mesh_tet_regions(m);
    for (int64_t t = 0; t < fm_mesh_num_tets(m); t++)
        n = tr[t] + 1 > n ? tr[t] + 1 : n;
    const int32_t *pos = fm_mesh_triangle_region_positive(m),
                  *neg = fm_mesh_triangle_region_negative(m);
    for (int64_t t = 0; t < fm_mesh_num_triangles(m); t++) {
        n = pos[t] + 1 > n ? pos[t] + 1 : n;
        n = neg[t] + 1 > n ? neg[t] + 1 : n;
    }
    return n;
}

/* Copies the faces' triangles and their points out of the interface mesh m: the input
 * vertices keep their indices, the Steiner points used by a triangle follow in mesh
 * order. An input vertex no triangle uses gets the region of a tet at it. */
static fm_status keep_triangles(const fm_mesh *m, int64_t nv, fm_interfaces *ifc,
                                fm_error *error)
{
    const int64_t np = fm_mesh_num_points(m), nt = fm_mesh_num_triangles(m);
    const int64_t *tri = fm_mesh_triangles(m);
    int64_t *map = malloc((size_t)(np ? np : 1) * sizeof *map);
    if (!map)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    for (int64_t v = 0; v < np; v++)
        map[v] = v < nv ? v : -1;
    int64_t n = nv;
    for (int64_t i = 0; i < 3 * nt; i++)
        if (map[tri[i]] < 0)
            map[tri[i]] = n++;
    ifc->num_points = n;
    ifc->num_triangles = nt;
    const size_t sn = (size_t)(n ? n : 1), st = (size_t)(nt ? nt : 1);
    ifc->xyz = malloc(sn * 3 * sizeof *ifc->xyz);
    ifc->kind = malloc(sn);
    ifc->point_edge = malloc(sn * 2 * sizeof *ifc->point_edge);
    ifc->point_face = malloc(sn * sizeof *ifc->point_face);
    ifc->point_region = malloc(sn * sizeof *ifc->point_region);
    ifc->triangles = malloc(st * 3 * sizeof *ifc->triangles);
    ifc->triangle_face = malloc(st * sizeof *ifc->triangle_face);
    ifc->triangle_fragment = malloc(st * sizeof *ifc->triangle_fragment);
    ifc->triangle_positive = malloc(st * sizeof *ifc->triangle_positive);
    ifc->triangle_negative = malloc(st * sizeof *ifc->triangle_negative);
    if (!ifc->xyz || !ifc->kind || !ifc->point_edge || !ifc->point_face ||
        !ifc->point_region || !ifc->triangles || !ifc->triangle_face ||
        !ifc->triangle_fragment || !ifc->triangle_positive || !ifc->triangle_negative) {
        free(map);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1,
                       "out of memory for %lld interface triangles", (long long)nt);
    }
    const double *xyz = fm_mesh_points(m);
    const uint8_t *kind = fm_mesh_point_kinds(m);
    const int64_t *pe = fm_mesh_point_edge(m), *pf = fm_mesh_point_face(m);
    for (int64_t v = 0; v < np; v++) {
        const int64_t i = map[v];
        if (i < 0)
            continue;
        memcpy(&ifc->xyz[3 * i], &xyz[3 * v], 3 * sizeof *xyz);
        ifc->kind[i] = kind[v];
        /* an edge's ends are input vertices, whose indices the interface keeps */
        ifc->point_edge[2 * i] = pe[2 * v];
        ifc->point_edge[2 * i + 1] = pe[2 * v + 1];
        ifc->point_face[i] = pf[v];
        ifc->point_region[i] = -1;
    }
    for (int64_t i = 0; i < 3 * nt; i++)
        ifc->triangles[i] = map[tri[i]];
    memcpy(ifc->triangle_face, fm_mesh_triangle_faces(m), st * sizeof *ifc->triangle_face);
    memcpy(ifc->triangle_fragment, fm_mesh_triangle_fragments(m),
           st * sizeof *ifc->triangle_fragment);
    memcpy(ifc->triangle_positive, fm_mesh_triangle_region_positive(m),
           st * sizeof *ifc->triangle_positive);
    memcpy(ifc->triangle_negative, fm_mesh_triangle_region_negative(m),
           st * sizeof *ifc->triangle_negative);
    /* the unused input vertices: map says which vertices a triangle uses no more, so
     * mark the used ones first */
    uint8_t *used = calloc((size_t)(nv ? nv : 1), 1);
    if (!used) {
        free(map);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    for (int64_t i = 0; i < 3 * nt; i++)
        if (tri[i] < nv)
            used[tri[i]] = 1;
    const int64_t *tets = fm_mesh_tets(m);
    const int32_t *region = fm_mesh_tet_regions(m);
    for (int64_t t = 0; t < fm_mesh_num_tets(m); t++)
        for (int k = 0; k < 4; k++) {
            const int64_t v = tets[4 * t + k];
            if (v < nv && !used[v] && ifc->point_region[v] < 0)
                ifc->point_region[v] = region[t];
        }
    free(used);
    free(map);
    return FM_OK;
}

fm_status fm_interfaces_build(const fm_model *model, const fm_options *options,
                              const int32_t *part_of_region, int32_t num_regions,
                              fm_interfaces **out, fm_error *error)
{
    fm_error_clear(error);
    if (!out)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no output handle given");
    *out = NULL;
    if (!model || (part_of_region && num_regions < 1))
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "the interface stage needs a model and a part for each of its "
                       "regions (%d given)", (int)num_regions);
    int32_t parts = part_of_region ? 0 : 1;
    for (int32_t r = 0; part_of_region && r < num_regions; r++) {
        if (part_of_region[r] < 0)
            return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, r,
                           "region %d has part %d; parts are numbered from 0", (int)r,
                           (int)part_of_region[r]);
        if (part_of_region[r] + 1 > parts)
            parts = part_of_region[r] + 1;
    }
    const double t0 = fm_seconds(), c0 = fm_cpu_seconds();
    fm_options o;
    if (options)
        o = *options;
    else
        fm_options_default(&o);
    o.improve = 0;
    fm_lattice_stats ls;
    memset(&ls, 0, sizeof ls);
    const fm_build_mode mode = {.sizing_only = 1, .lattice = &ls};
    fm_mesh *m = NULL;
    fm_status s = fm_mesh_build_mode(model, &o, &mode, &m, error);
    if (s != FM_OK)
        return s;
    const int32_t found = mesh_regions(m);
    if (!part_of_region)
        num_regions = found;
    if (found != num_regions || found < 1) {
        fm_mesh_free(m);
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "the model has %d regions, a part was given for %d", (int)found,
                       (int)num_regions);
    }
    fm_interfaces *ifc = calloc(1, sizeof *ifc);
    if (ifc)
        ifc->part_of_region = malloc((size_t)num_regions * sizeof *ifc->part_of_region);
    if (!ifc || !ifc->part_of_region) {
        fm_mesh_free(m);
        fm_interfaces_free(ifc);
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    }
    if (part_of_region)
        memcpy(ifc->part_of_region, part_of_region,
               (size_t)num_regions * sizeof *part_of_region);
    else
        memset(ifc->part_of_region, 0, (size_t)num_regions * sizeof *part_of_region);
    ifc->num_parts = parts;
    ifc->num_regions = num_regions;
    ifc->lattice = o.lattice;
    ifc->spacing = o.lattice == FM_LATTICE_NONE ? 0 : ls.spacing;
    ifc->coarse = o.lattice == FM_LATTICE_ADAPTIVE ? ls.coarse : 0;
    fm_statistics st;
    fm_mesh_statistics(m, &st);
    s = keep_triangles(m, st.input_vertices, ifc, error);
    fm_mesh_free(m);
    if (s != FM_OK) {
        fm_interfaces_free(ifc);
        return s;
    }
    ifc->seconds = fm_seconds() - t0;
    ifc->cpu_seconds = fm_cpu_seconds() - c0;
    *out = ifc;
    return FM_OK;
}

int32_t fm_interfaces_num_parts(const fm_interfaces *i) { return i ? i->num_parts : 0; }
int32_t fm_interfaces_num_regions(const fm_interfaces *i) { return i ? i->num_regions : 0; }
const int32_t *fm_interfaces_part_of_region(const fm_interfaces *i)
{
    return i ? i->part_of_region : NULL;
}
int64_t fm_interfaces_num_points(const fm_interfaces *i) { return i ? i->num_points : 0; }
const double *fm_interfaces_points(const fm_interfaces *i) { return i ? i->xyz : NULL; }
const uint8_t *fm_interfaces_point_kinds(const fm_interfaces *i) { return i ? i->kind : NULL; }
int64_t fm_interfaces_num_triangles(const fm_interfaces *i) { return i ? i->num_triangles : 0; }
const int64_t *fm_interfaces_triangles(const fm_interfaces *i)
{
    return i ? i->triangles : NULL;
}
const int64_t *fm_interfaces_triangle_faces(const fm_interfaces *i)
{
    return i ? i->triangle_face : NULL;
}
const int32_t *fm_interfaces_triangle_fragments(const fm_interfaces *i)
{
    return i ? i->triangle_fragment : NULL;
}
const int32_t *fm_interfaces_triangle_region_positive(const fm_interfaces *i)
{
    return i ? i->triangle_positive : NULL;
}
const int32_t *fm_interfaces_triangle_region_negative(const fm_interfaces *i)
{
    return i ? i->triangle_negative : NULL;
}
double fm_interfaces_spacing(const fm_interfaces *i) { return i ? i->spacing : 0; }
double fm_interfaces_seconds(const fm_interfaces *i) { return i ? i->seconds : 0; }
double fm_interfaces_cpu_seconds(const fm_interfaces *i) { return i ? i->cpu_seconds : 0; }
