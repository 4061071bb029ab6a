/*
 * part.c -- one part of a build in parts (fm_part_build) and its global point ids.
 *
 * The part's model is made from the interface stage alone: its vertices are the
 * interface points its triangles use (and the unused input vertices inside its
 * regions), in ascending global id; its faces are the interface triangles that bound one
 * of its regions, in interface order, each a face of its own with the side of another
 * part exterior; its regions are numbered 0.. in ascending model id. It is built with
 * every face frozen (pipeline.h), again with the lattice kept out of growing balls around
 * the frozen edges an attempt had to split (frozen.h, at most FM_PART_ATTEMPTS builds),
 * then checked (the frozen triangles are its constrained triangles, once each, on its
 * first points at their interface coordinates) and given the model's ids back. Everything is deterministic, so the vertex list can be made
 * again for the global ids instead of being stored in the mesh.
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "parts/frozen.h"
#include "parts/parts.h"
#include "pipeline.h"
#include "result/result.h"

static int compare_int64(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* The part's vertices, ascending global ids (*out malloc'ed, *n of them); NULL *out and
 * 0 when out of memory. */
static void part_vertices(const fm_interfaces *ifc, int32_t p, int64_t **out, int64_t *n)
{
    *out = NULL;
    *n = 0;
    uint8_t *mark = calloc((size_t)(ifc->num_points ? ifc->num_points : 1), 1);
    if (!mark)
        return;
    for (int64_t t = 0; t < ifc->num_triangles; t++)
        if (fm_interfaces_triangle_in_part(ifc, t, p))
            for (int k = 0; k < 3; k++)
                mark[ifc->triangles[3 * t + k]] = 1;
    int64_t count = 0;
    for (int64_t v = 0; v < ifc->num_points; v++) {
        const int32_t r = ifc->point_region[v];
        mark[v] |= r >= 0 && ifc->part_of_region[r] == p;
        count += mark[v];
    }
    int64_t *list = malloc((size_t)(count ? count : 1) * sizeof *list);
    if (list) {
        count = 0;
        for (int64_t v = 0; v < ifc->num_points; v++)
            if (mark[v])
                list[count++] = v;
        *out = list;
        *n = count;
    }
    free(mark);
}

/* The part's model: vertices `verts` (nvp), the triangles of the part (*tri_of: per part
 * face its interface triangle), regions local (*global_region: per local region its
 * model id, *num_local of them). */
static fm_status part_model(const fm_interfaces *ifc, int32_t p, const int64_t *verts,
                            int64_t nvp, fm_model **out, int64_t **tri_of, int64_t *num_faces,
                            int32_t **global_region, int32_t *num_local, fm_error *error)
{
    const size_t np = (size_t)(ifc->num_points ? ifc->num_points : 1);
    int64_t *local = malloc(np * sizeof *local);
    int32_t *local_region = malloc((size_t)ifc->num_regions * sizeof *local_region);
    *global_region = malloc((size_t)ifc->num_regions * sizeof **global_region);
    *tri_of = NULL;
    double *xyz = malloc((size_t)(nvp ? nvp : 1) * 3 * sizeof *xyz);
    fm_status s = FM_OK;
    if (!local || !local_region || !*global_region || !xyz) {
        s = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        goto done;
    }
    *num_local = 0;
    for (int32_t r = 0; r < ifc->num_regions; r++) {
        local_region[r] = -1;
        if (ifc->part_of_region[r] == p) {
            (*global_region)[*num_local] = r;
            local_region[r] = (*num_local)++;
        }
    }
    for (int64_t i = 0; i < nvp; i++) {
        local[verts[i]] = i;
        memcpy(&xyz[3 * i], &ifc->xyz[3 * verts[i]], 3 * sizeof *xyz);
    }
    int64_t nf = 0;
    for (int64_t t = 0; t < ifc->num_triangles; t++)
        nf += fm_interfaces_triangle_in_part(ifc, t, p);
    *num_faces = nf;
    *tri_of = malloc((size_t)(nf ? nf : 1) * sizeof **tri_of);
    if (!*tri_of || (s = fm_model_create(out)) != FM_OK ||
        (s = fm_model_add_vertices(*out, xyz, nvp)) != FM_OK) {
        s = fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
        goto done;
    }
    nf = 0;
    for (int64_t t = 0; t < ifc->num_triangles && s == FM_OK; t++) {
        if (!fm_interfaces_triangle_in_part(ifc, t, p))
            continue;
        (*tri_of)[nf++] = t;
        int64_t v[3];
        for (int k = 0; k < 3; k++)
            v[k] = local[ifc->triangles[3 * t + k]];
        const int32_t a = ifc->triangle_positive[t], b = ifc->triangle_negative[t];
        s = fm_model_add_face(*out, v, 3, ifc->triangle_fragment[t],
                              a >= 0 && local_region[a] >= 0 ? local_region[a] : FM_EXTERIOR,
                              b >= 0 && local_region[b] >= 0 ? local_region[b] : FM_EXTERIOR);
        if (s != FM_OK)
            s = fm_fail(error, s, -1, -1, -1, -1, -1, "out of memory");
    }
done:
    free(local);
    free(local_region);
    free(xyz);
    return s;
}

/* The checks that make the union conforming: the first nvp points are the part's
 * vertices at their interface coordinates, no later point lies on a frozen face, and
 * each part face is exactly one constrained triangle on those points. */
static fm_status check_frozen(const fm_interfaces *ifc, int32_t p, const int64_t *verts,
                              int64_t nvp, const int64_t *tri_of, int64_t nf,
                              const fm_mesh *m, fm_error *error)
{
    const double *xyz = fm_mesh_points(m);
    const uint8_t *kind = fm_mesh_point_kinds(m);
    if (fm_mesh_num_points(m) < nvp)
        return fm_fail(error, FM_ERR_INTERNAL, -1, -1, -1, -1, -1,
                       "part %d: its mesh has %lld points, fewer than its %lld interface "
                       "points", (int)p, (long long)fm_mesh_num_points(m), (long long)nvp);
    for (int64_t i = 0; i < nvp; i++)
        if (memcmp(&xyz[3 * i], &ifc->xyz[3 * verts[i]], 3 * sizeof *xyz) != 0)
            return fm_fail(error, FM_ERR_INTERNAL, -1, -1, verts[i], -1, -1,
                           "part %d: interface point %lld moved", (int)p, (long long)verts[i]);
    for (int64_t i = nvp; i < fm_mesh_num_points(m); i++)
        if (kind[i] == FM_POINT_EDGE || kind[i] == FM_POINT_FACE)
            return fm_fail(error, FM_ERR_RECOVERY_FAILED, -1, -1, -1, -1, -1,
                           "part %d: point %lld at (%.17g, %.17g, %.17g) was put on a frozen "
                           "face", (int)p, (long long)i, xyz[3 * i], xyz[3 * i + 1],
                           xyz[3 * i + 2]);
    const int64_t *tri = fm_mesh_triangles(m), *face = fm_mesh_triangle_faces(m);
    if (fm_mesh_num_triangles(m) != nf)
        return fm_fail(error, FM_ERR_INTERNAL, -1, -1, -1, -1, -1,
                       "part %d: %lld constrained triangles for %lld frozen triangles",
                       (int)p, (long long)fm_mesh_num_triangles(m), (long long)nf);
    uint8_t *seen = calloc((size_t)(nf ? nf : 1), 1);
    if (!seen)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    fm_status s = FM_OK;
    for (int64_t i = 0; i < nf && s == FM_OK; i++) {
        const int64_t f = face[i];
        int same = f >= 0 && f < nf && !seen[f];
        for (int k = 0; k < 3 && same; k++) {
            const int64_t v = tri[3 * i + k];
            const int64_t *c = &ifc->triangles[3 * tri_of[f]];
            same = v < nvp && (verts[v] == c[0] || verts[v] == c[1] || verts[v] == c[2]);
        }
        if (!same)
            s = fm_fail(error, FM_ERR_INTERNAL, f, -1, -1, -1, -1,
                        "part %d: constrained triangle %lld is not frozen triangle %lld once",
                        (int)p, (long long)i, (long long)(f >= 0 && f < nf ? tri_of[f] : -1));
        else
            seen[f] = 1;
    }
    free(seen);
    return s;
}

/* The model's ids back in the part's mesh: regions, input faces and sides, and the
 * interface stage's kinds and constraints of the shared points. */
static void give_model_ids(const fm_interfaces *ifc, const int64_t *verts, int64_t nvp,
                           const int64_t *tri_of, const int32_t *global_region, fm_mesh *m)
{
    fm_mesh_arrays a;
    fm_mesh_arrays_of(m, &a);
    for (int64_t t = 0; t < *a.num_tets; t++)
        a.tet_regions[t] = global_region[a.tet_regions[t]];
    for (int64_t i = 0; i < *a.num_triangles; i++) {
        const int64_t t = tri_of[a.triangle_faces[i]];
        a.triangle_faces[i] = ifc->triangle_face[t];
        a.triangle_positive[i] = ifc->triangle_positive[t];
        a.triangle_negative[i] = ifc->triangle_negative[t];
    }
    for (int64_t i = 0; i < nvp; i++) {
        const int64_t g = verts[i];
        a.kinds[i] = ifc->kind[g];
        a.point_face[i] = ifc->point_face[g];
        for (int k = 0; k < 2; k++) { /* the ends are input vertices of the part's faces */
            const int64_t end = ifc->point_edge[2 * g + k];
            const int64_t *hit =
                end < 0 ? NULL
                        : bsearch(&end, verts, (size_t)nvp, sizeof *verts, compare_int64);
            a.point_edge[2 * i + k] = hit ? hit - verts : -1;
        }
    }
    memset(a.stats->steiner, 0, sizeof a.stats->steiner);
    for (int64_t i = 0; i < a.num_points; i++)
        a.stats->steiner[a.kinds[i] < FM_POINT_KIND_COUNT ? a.kinds[i] : FM_POINT_VOLUME]++;
}

fm_status fm_part_build(const fm_interfaces *ifc, int32_t part, const fm_options *options,
                        fm_part_report *report, fm_mesh **out, fm_error *error)
{
    fm_error_clear(error);
    const double t0 = fm_seconds(), c0 = fm_cpu_seconds();
    if (report)
        memset(report, 0, sizeof *report);
    if (!out)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "no output handle given");
    *out = NULL;
    if (!ifc || part < 0 || part >= ifc->num_parts)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "part %d is out of range (%d parts)", (int)part,
                       ifc ? (int)ifc->num_parts : 0);
    int64_t *verts, nvp, *tri_of = NULL, nf = 0;
    part_vertices(ifc, part, &verts, &nvp);
    if (!verts)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    fm_model *model = NULL;
    int32_t *global_region = NULL, num_local = 0;
    fm_status s = part_model(ifc, part, verts, nvp, &model, &tri_of, &nf, &global_region,
                             &num_local, error);
    if (s == FM_OK && num_local == 0)
        s = fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1, "part %d has no region",
                    (int)part);
    fm_options o;
    if (options)
        o = *options;
    else
        fm_options_default(&o);
    o.lattice = ifc->lattice;
    o.spacing = ifc->spacing;
    o.relative_spacing = 0;
    o.lattice_coarse = ifc->coarse;
    fm_frozen_protect protect;
    memset(&protect, 0, sizeof protect);
    const fm_build_mode mode = {.frozen = 1, .protect = &protect};
    fm_mesh *m = NULL;
    int attempts = 0;
    while (s == FM_OK && attempts < FM_PART_ATTEMPTS) {
        attempts++;
        protect.grown = 0;
        s = fm_mesh_build_mode(model, &o, &mode, &m, error);
        if (s == FM_OK || protect.grown == 0 || attempts == FM_PART_ATTEMPTS)
            break;
        s = FM_OK; /* again, with the lattice kept away from the edges split */
    }
    if (report) {
        report->attempts = attempts;
        report->protected_edges = protect.count;
    }
    fm_frozen_protect_free(&protect);
    if (s != FM_OK && error && error->face >= 0 && error->face < nf) {
        /* name the frozen triangle by its interface id and input face */
        char message[FM_ERROR_MESSAGE_SIZE];
        memcpy(message, error->message, sizeof message);
        const int64_t t = tri_of[error->face];
        fm_fail(error, s, ifc->triangle_face[t], -1, error->vertex, -1, -1,
                "part %d, interface triangle %lld (input face %lld): %s", (int)part,
                (long long)t, (long long)ifc->triangle_face[t], message);
    }
    if (s == FM_OK)
        s = check_frozen(ifc, part, verts, nvp, tri_of, nf, m, error);
    if (s == FM_OK)
        give_model_ids(ifc, verts, nvp, tri_of, global_region, m);
    if (s != FM_OK) {
        fm_mesh_free(m);
        m = NULL;
    }
    fm_model_free(model);
    free(verts);
    free(tri_of);
    free(global_region);
    if (report) {
        report->seconds = fm_seconds() - t0;
        report->cpu_seconds = fm_cpu_seconds() - c0;
    }
    *out = m;
    return s;
}

int64_t fm_part_num_shared_points(const fm_interfaces *ifc, int32_t part)
{
    if (!ifc || part < 0 || part >= ifc->num_parts)
        return -1;
    int64_t *verts, n;
    part_vertices(ifc, part, &verts, &n);
    const int found = verts != NULL;
    free(verts);
    return found ? n : -1;
}

fm_status fm_part_global_ids(const fm_interfaces *ifc, int32_t part, const fm_mesh *mesh,
                             int64_t first_interior_id, int64_t *ids, fm_error *error)
{
    fm_error_clear(error);
    if (!ifc || !mesh || !ids || part < 0 || part >= ifc->num_parts)
        return fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                       "global ids need the interfaces, a part in range, its mesh and room "
                       "for the ids");
    int64_t *verts, n;
    part_vertices(ifc, part, &verts, &n);
    if (!verts)
        return fm_fail(error, FM_ERR_MEMORY, -1, -1, -1, -1, -1, "out of memory");
    const int64_t np = fm_mesh_num_points(mesh);
    const double *xyz = fm_mesh_points(mesh);
    fm_status s = FM_OK;
    if (np < n || !xyz)
        s = fm_fail(error, FM_ERR_ARGUMENT, -1, -1, -1, -1, -1,
                    "the mesh (%lld points) is not part %d's (%lld interface points)",
                    (long long)np, (int)part, (long long)n);
    for (int64_t i = 0; i < n && s == FM_OK; i++) {
        if (memcmp(&xyz[3 * i], &ifc->xyz[3 * verts[i]], 3 * sizeof *xyz) != 0)
            s = fm_fail(error, FM_ERR_ARGUMENT, -1, -1, i, -1, -1,
                        "the mesh is not part %d's: its point %lld is not interface point "
                        "%lld", (int)part, (long long)i, (long long)verts[i]);
        ids[i] = verts[i];
    }
    for (int64_t i = n; i < np && s == FM_OK; i++)
        ids[i] = first_interior_id + (i - n);
    free(verts);
    return s;
}
