/*
 * bench_improve.c -- issue 6's Table I: fragmesh against TetGen and Gmsh on the same
 * input, with the quality of every mesh measured by the core's own quality function
 * (fm_tet_dihedral_range + fm_dihedral_is_bad, improve/improve.h).
 *
 *   bench_improve mesh [--lattice none|cubic|hexagonal|adaptive] [--spacing REL]
 *                      [--bad-min DEG] [--bad-max DEG] [--vtu OUT.vtu] [--boundary OUT.vtp]
 *                      MODEL.vtp
 *       Meshes with fm_options_default (plus the overrides), prints the options in effect
 *       and fragmesh's row from fm_statistics, then recounts the bad and forced tets of
 *       the output from fm_mesh_tets / fm_mesh_tet_forced and reports any mismatch.
 *   bench_improve export MODEL.vtp PREFIX
 *       Writes PREFIX.smesh (TetGen: every input face a facet, interfaces and dangling
 *       faces included, no region attributes), PREFIX.msh (Gmsh 2.2 ASCII, one elementary
 *       surface per fragment, tag = fragment + 1) and PREFIX.geo (merges the .msh as
 *       discrete surfaces, one volume per region bounded by the fragments with that region
 *       on exactly one side, dangling fragments embedded in their region's volume).
 *   bench_improve quality tetgen PREFIX | msh2 FILE.msh | medit FILE.mesh  [NAME [OUT.vtu]]
 *       Reads a peer's tetrahedra (TetGen PREFIX.node/PREFIX.ele, Gmsh MSH 2.2 ASCII, or a
 *       Medit .mesh) and prints its vertex and tet counts, bad tets, min/max dihedral and
 *       volume. Vtx counts the vertices that some tet uses.
 *   OUT.vtu: the tets as an ASCII VTK XML file (RegionId: fragmesh's regions, 0 for a peer),
 *       OUT.vtp: fragmesh's constrained triangles, for the independent checkers
 *       (shared/tools/unforced_bad.py, verify_mesh.py --boundary).
 *
 * Machine-readable lines start with "ROW " (whitespace-separated fields, see print_row);
 * everything else is commentary. Built and run by bench_improve.sh. Not a test.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fragmesh.h"
#include "improve/improve.h"
#include "model/model.h"
#include "support_vtp_reader.h"

static const char *const lattice_names[] = {"none", "cubic", "hexagonal", "adaptive"};

typedef struct {
    int64_t vtx, tets, bad, inverted;
    double min_dihedral, max_dihedral;
    double volume; /* sum of |tet volume| */
} quality;

/* Quality of a tet soup with the core's function. Inverted tets (negative volume in
 * floating point, in our orientation convention) are counted separately only as a sanity
 * figure: the dihedral angles do not depend on the orientation. */
static void measure(const double *xyz, const int64_t *tets, int64_t nt, double bad_min,
                    double bad_max, quality *q, uint8_t *bad_flags)
{
    q->tets = nt;
    q->bad = q->inverted = 0;
    q->min_dihedral = 180.0;
    q->max_dihedral = 0.0;
    q->volume = 0.0;
    for (int64_t t = 0; t < nt; t++) {
        const double *p[4];
        for (int k = 0; k < 4; k++)
            p[k] = xyz + 3 * tets[4 * t + k];
        double lo, hi;
        fm_tet_dihedral_range(p, &lo, &hi);
        const int bad = fm_dihedral_is_bad(lo, hi, bad_min, bad_max);
        q->bad += bad;
        if (bad_flags)
            bad_flags[t] = (uint8_t)bad;
        if (lo < q->min_dihedral)
            q->min_dihedral = lo;
        if (hi > q->max_dihedral)
            q->max_dihedral = hi;
        const double u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
        const double v[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
        const double w[3] = {p[3][0] - p[0][0], p[3][1] - p[0][1], p[3][2] - p[0][2]};
        const double det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                           u[2] * (v[0] * w[1] - v[1] * w[0]);
        q->volume += fabs(det) / 6.0;
        q->inverted += det < 0;
    }
}

/* ROW mesher vtx tets bad_before bad_after forced min_dihedral max_dihedral volume gen_s
 * imp_s; "-" where a figure does not exist for that mesher. */
static void print_row(const char *mesher, const quality *q, const char *before,
                      const char *forced, const char *gen, const char *imp)
{
    printf("ROW %s %lld %lld %s %lld %s %.2f %.2f %.10g %s %s\n", mesher, (long long)q->vtx,
           (long long)q->tets, before, (long long)q->bad, forced, q->min_dihedral,
           q->max_dihedral, q->volume, gen, imp);
}

/* Cells of `size` points as an ASCII VTK XML file with coordinates in 17 digits (exact round
 * trip): tets (size 4) as a .vtu with the cell array RegionId (0 everywhere when regions is
 * NULL), triangles (size 3) as a .vtp. */
static int write_vtk_xml(const char *path, const double *xyz, int64_t nv, const int64_t *cells,
                         int64_t nc, int size, const int32_t *regions)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return fprintf(stderr, "bench_improve: cannot write %s\n", path), 1;
    const int tets = size == 4;
    const char *type = tets ? "UnstructuredGrid" : "PolyData";
    fprintf(fp, "<?xml version=\"1.0\"?>\n<VTKFile type=\"%s\" version=\"1.0\" "
                "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<%s>\n"
                "<Piece NumberOfPoints=\"%lld\" %s=\"%lld\">\n<Points>\n"
                "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
            type, type, (long long)nv, tets ? "NumberOfCells" : "NumberOfPolys", (long long)nc);
    for (int64_t i = 0; i < nv; i++)
        fprintf(fp, "%.17g %.17g %.17g\n", xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    fprintf(fp, "</DataArray>\n</Points>\n<%s>\n"
                "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n",
            tets ? "Cells" : "Polys");
    for (int64_t c = 0; c < nc; c++)
        for (int k = 0; k < size; k++)
            fprintf(fp, "%lld%c", (long long)cells[size * c + k], k + 1 < size ? ' ' : '\n');
    fprintf(fp, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (int64_t c = 0; c < nc; c++)
        fprintf(fp, "%lld\n", (long long)(size * c + size));
    fprintf(fp, "</DataArray>\n");
    if (tets) {
        fprintf(fp, "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
        for (int64_t c = 0; c < nc; c++)
            fputs("10\n", fp);
        fprintf(fp, "</DataArray>\n</Cells>\n<CellData>\n"
                    "<DataArray type=\"Int32\" Name=\"RegionId\" format=\"ascii\">\n");
        for (int64_t c = 0; c < nc; c++)
            fprintf(fp, "%d\n", regions ? (int)regions[c] : 0);
        fprintf(fp, "</DataArray>\n</CellData>\n");
    } else {
        fprintf(fp, "</Polys>\n");
    }
    fprintf(fp, "</Piece>\n</%s>\n</VTKFile>\n", type);
    if (fclose(fp) != 0)
        return fprintf(stderr, "bench_improve: cannot write %s\n", path), 1;
    return 0;
}

static int load(const char *path, fm_model **m)
{
    char err[512];
    if (read_fragment_vtp(path, m, err, sizeof err)) {
        fprintf(stderr, "bench_improve: %s\n", err);
        return 1;
    }
    return 0;
}

static int run_mesh(int argc, char **argv)
{
    fm_options o;
    fm_options_default(&o);
    const char *path = NULL, *vtu = NULL, *boundary = NULL;
    for (int a = 0; a < argc; a++) {
        if (strcmp(argv[a], "--vtu") == 0 && a + 1 < argc) {
            vtu = argv[++a];
        } else if (strcmp(argv[a], "--boundary") == 0 && a + 1 < argc) {
            boundary = argv[++a];
        } else if (strcmp(argv[a], "--lattice") == 0 && a + 1 < argc) {
            int k = 0;
            while (k < 4 && strcmp(argv[a + 1], lattice_names[k]) != 0)
                k++;
            if (k == 4) {
                fprintf(stderr, "bench_improve: unknown lattice %s\n", argv[a + 1]);
                return 2;
            }
            o.lattice = (fm_lattice)k;
            a++;
        } else if (strcmp(argv[a], "--spacing") == 0 && a + 1 < argc) {
            o.relative_spacing = atof(argv[++a]);
            o.spacing = 0.0;
        } else if (strcmp(argv[a], "--bad-min") == 0 && a + 1 < argc) {
            o.bad_min_dihedral = atof(argv[++a]);
        } else if (strcmp(argv[a], "--bad-max") == 0 && a + 1 < argc) {
            o.bad_max_dihedral = atof(argv[++a]);
        } else if (argv[a][0] == '-') {
            fprintf(stderr, "bench_improve: unknown option %s\n", argv[a]);
            return 2;
        } else {
            path = argv[a];
        }
    }
    if (!path) {
        fprintf(stderr, "bench_improve mesh: no model\n");
        return 2;
    }
    fm_model *m = NULL;
    if (load(path, &m))
        return 1;
    const int lk = (int)o.lattice;
    printf("options: lattice=%s spacing=%g relative_spacing=%g improve=%d bad=%g/%g "
           "improve_passes=%d improve_seconds=%g\n",
           lk >= 0 && lk < 4 ? lattice_names[lk] : "?", o.spacing, o.relative_spacing,
           o.improve, o.bad_min_dihedral, o.bad_max_dihedral, o.improve_passes,
           o.improve_seconds);
    fm_mesh *r = NULL;
    fm_error e;
    fm_status s = fm_mesh_build(m, &o, &r, &e);
    fm_model_free(m);
    if (s != FM_OK) {
        printf("ROW fragmesh failed: %s\n", e.message);
        return 1;
    }
    fm_statistics st;
    fm_mesh_statistics(r, &st);
    quality q;
    const int64_t nt = fm_mesh_num_tets(r);
    uint8_t *bad = malloc((size_t)(nt > 0 ? nt : 1));
    if (!bad) {
        fprintf(stderr, "bench_improve: out of memory\n");
        fm_mesh_free(r);
        return 1;
    }
    measure(fm_mesh_points(r), fm_mesh_tets(r), nt, o.bad_min_dihedral, o.bad_max_dihedral,
            &q, bad);
    q.vtx = fm_mesh_num_points(r);
    /* The forced flag must sit on bad tets only; count those that do. */
    const uint8_t *forced = fm_mesh_tet_forced(r);
    int64_t nforced = 0, forced_not_bad = 0;
    for (int64_t t = 0; forced && t < nt; t++) {
        nforced += forced[t] != 0;
        forced_not_bad += forced[t] != 0 && !bad[t];
    }
    free(bad);
    printf("steiner: edge %lld face %lld volume %lld\n", (long long)st.steiner[FM_POINT_EDGE],
           (long long)st.steiner[FM_POINT_FACE], (long long)st.steiner[FM_POINT_VOLUME]);
    int mismatch = 0;
    printf("statistics: points %lld tets %lld bad_before %lld bad_after %lld bad_forced %lld "
           "unforced %lld min_dihedral_unforced %.2f lattice_inserted %lld seconds_total %.3f "
           "seconds_improve %.3f\n",
           (long long)st.points, (long long)st.tets, (long long)st.bad_before,
           (long long)st.bad_after, (long long)st.bad_forced,
           (long long)st.bad_by_cause[FM_FORCED_NONE], st.min_dihedral_unforced,
           (long long)st.lattice_inserted, st.seconds_total, st.seconds_improve);
    if (vtu && write_vtk_xml(vtu, fm_mesh_points(r), fm_mesh_num_points(r), fm_mesh_tets(r), nt,
                             4, fm_mesh_tet_regions(r)))
        mismatch = 1;
    if (boundary && write_vtk_xml(boundary, fm_mesh_points(r), fm_mesh_num_points(r),
                                  fm_mesh_triangles(r), fm_mesh_num_triangles(r), 3, NULL))
        mismatch = 1;
    if (st.points != q.vtx || st.tets != q.tets || st.bad_after != q.bad ||
        st.bad_forced != nforced || forced_not_bad != 0) {
        mismatch = 1;
        printf("MISMATCH fragmesh: statistics say points %lld tets %lld bad_after %lld "
               "forced %lld; recounted from the output: points %lld tets %lld bad %lld "
               "forced flags %lld (%lld of them on tets that are not bad)\n",
               (long long)st.points, (long long)st.tets, (long long)st.bad_after,
               (long long)st.bad_forced, (long long)q.vtx, (long long)q.tets,
               (long long)q.bad, (long long)nforced, (long long)forced_not_bad);
    } else {
        printf("crosscheck: recounted bad %lld and forced %lld agree with the statistics\n",
               (long long)q.bad, (long long)nforced);
    }
    if (q.inverted)
        printf("WARNING fragmesh: %lld tets of negative floating-point volume\n",
               (long long)q.inverted);
    char before[32], forc[32], gen[32], imp[32];
    snprintf(before, sizeof before, "%lld", (long long)st.bad_before);
    snprintf(forc, sizeof forc, "%lld", (long long)st.bad_forced);
    snprintf(gen, sizeof gen, "%.3f", st.seconds_total - st.seconds_improve);
    snprintf(imp, sizeof imp, "%.3f", st.seconds_improve);
    print_row("fragmesh", &q, before, forc, gen, imp);
    fm_mesh_free(r);
    return mismatch ? 3 : 0;
}

static FILE *open_out(const char *prefix, const char *ext)
{
    char name[4096];
    snprintf(name, sizeof name, "%s%s", prefix, ext);
    FILE *fp = fopen(name, "w");
    if (!fp)
        fprintf(stderr, "bench_improve: cannot write %s\n", name);
    return fp;
}

/* Input faces as triangles (a fan for polygons: the corpus is all triangles). */
static int64_t count_triangles(const fm_model *m)
{
    int64_t n = 0;
    for (int64_t f = 0; f < m->num_faces; f++)
        n += fm_model_face_size(m, f) - 2;
    return n;
}

static int run_export(const char *path, const char *prefix)
{
    fm_model *m = NULL;
    if (load(path, &m))
        return 1;
    const int64_t nv = m->num_vertices, nf = m->num_faces;
    int32_t nfrag = 0, nreg = 0;
    for (int64_t f = 0; f < nf; f++) {
        if (m->fragment[f] + 1 > nfrag)
            nfrag = m->fragment[f] + 1;
        if (m->region_positive[f] + 1 > nreg)
            nreg = m->region_positive[f] + 1;
        if (m->region_negative[f] + 1 > nreg)
            nreg = m->region_negative[f] + 1;
    }
    int rc = 0;
    /* TetGen .smesh: part 1 nodes (1-based), part 2 facets, parts 3/4 no holes/regions. */
    FILE *fp = open_out(prefix, ".smesh");
    if (!fp) {
        fm_model_free(m);
        return 1;
    }
    fprintf(fp, "# %s: %lld input vertices, %lld input faces\n%lld 3 0 0\n", path,
            (long long)nv, (long long)nf, (long long)nv);
    for (int64_t v = 0; v < nv; v++) {
        const double *x = fm_model_vertex(m, v);
        fprintf(fp, "%lld %.17g %.17g %.17g\n", (long long)(v + 1), x[0], x[1], x[2]);
    }
    fprintf(fp, "%lld 0\n", (long long)nf);
    for (int64_t f = 0; f < nf; f++) {
        const int64_t k = fm_model_face_size(m, f);
        const int64_t *fv = fm_model_face_vertices(m, f);
        fprintf(fp, "%lld", (long long)k);
        for (int64_t i = 0; i < k; i++)
            fprintf(fp, " %lld", (long long)(fv[i] + 1));
        fputc('\n', fp);
    }
    fprintf(fp, "0\n0\n");
    rc |= fclose(fp) != 0;

    /* Gmsh 2.2 ASCII: triangles of fragment F in elementary (and physical) entity F+1. */
    fp = open_out(prefix, ".msh");
    if (!fp) {
        fm_model_free(m);
        return 1;
    }
    fprintf(fp, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n%lld\n", (long long)nv);
    for (int64_t v = 0; v < nv; v++) {
        const double *x = fm_model_vertex(m, v);
        fprintf(fp, "%lld %.17g %.17g %.17g\n", (long long)(v + 1), x[0], x[1], x[2]);
    }
    fprintf(fp, "$EndNodes\n$Elements\n%lld\n", (long long)count_triangles(m));
    int64_t id = 1;
    for (int64_t f = 0; f < nf; f++) {
        const int64_t k = fm_model_face_size(m, f);
        const int64_t *fv = fm_model_face_vertices(m, f);
        for (int64_t i = 1; i + 1 < k; i++)
            fprintf(fp, "%lld 2 2 %d %d %lld %lld %lld\n", (long long)id++, m->fragment[f] + 1,
                    m->fragment[f] + 1, (long long)(fv[0] + 1), (long long)(fv[i] + 1),
                    (long long)(fv[i + 1] + 1));
    }
    fprintf(fp, "$EndElements\n");
    rc |= fclose(fp) != 0;

    /* Per fragment its side pair (one per fragment by the encoding; the first face's). */
    int32_t *pos = malloc(sizeof *pos * (size_t)(nfrag ? nfrag : 1));
    int32_t *neg = malloc(sizeof *neg * (size_t)(nfrag ? nfrag : 1));
    if (!pos || !neg) {
        free(pos);
        free(neg);
        fm_model_free(m);
        return 1;
    }
    for (int32_t g = 0; g < nfrag; g++)
        pos[g] = neg[g] = -3;
    for (int64_t f = 0; f < nf; f++)
        if (pos[m->fragment[f]] == -3) {
            pos[m->fragment[f]] = m->region_positive[f];
            neg[m->fragment[f]] = m->region_negative[f];
        }
    const char *base = strrchr(prefix, '/') ? strrchr(prefix, '/') + 1 : prefix;
    fp = open_out(prefix, ".geo");
    if (!fp) {
        free(pos);
        free(neg);
        fm_model_free(m);
        return 1;
    }
    fprintf(fp, "// %s: %d fragments, %d regions; written by bench_improve export\n"
                "Merge \"%s.msh\";\nCreateTopology;\n",
            path, nfrag, nreg, base);
    int dangling = 0;
    for (int32_t r = 0; r < nreg; r++) {
        int first = 1;
        fprintf(fp, "Surface Loop(%d) = {", r + 1);
        for (int32_t g = 0; g < nfrag; g++)
            if ((pos[g] == r) != (neg[g] == r)) {
                fprintf(fp, "%s%d", first ? "" : ", ", g + 1);
                first = 0;
            }
        fprintf(fp, "};\nVolume(%d) = {%d};\n", r + 1, r + 1);
        first = 1;
        for (int32_t g = 0; g < nfrag; g++)
            if (pos[g] == r && neg[g] == r) {
                fprintf(fp, "%s%d", first ? "Surface{" : ", ", g + 1);
                first = 0;
                dangling++;
            }
        if (!first)
            fprintf(fp, "} In Volume{%d};\n", r + 1);
    }
    /* SaveAll: the merged triangles carry physical tags, which would otherwise make Gmsh
     * write only them and drop the (untagged) tets. */
    fprintf(fp, "Mesh.Algorithm3D = 10;\nMesh.Optimize = 1;\nMesh.SaveAll = 1;\n");
    rc |= fclose(fp) != 0;
    printf("export: %lld vertices, %lld faces, %d fragments, %d regions, %d dangling "
           "fragments -> %s.{smesh,msh,geo}\n",
           (long long)nv, (long long)nf, nfrag, nreg, dangling, prefix);
    free(pos);
    free(neg);
    fm_model_free(m);
    return rc;
}

/* Reads the next token that is not part of a '#' comment. */
static int next_token(FILE *fp, char *buf, size_t len)
{
    for (;;) {
        if (fscanf(fp, "%255s", buf) != 1)
            return 0;
        if (buf[0] == '#') {
            int c;
            while ((c = fgetc(fp)) != EOF && c != '\n')
                ;
            continue;
        }
        (void)len;
        return 1;
    }
}

static int read_tetgen(const char *prefix, double **xyz, int64_t *nv, int64_t **tets,
                       int64_t *nt)
{
    char name[4096], tok[256];
    snprintf(name, sizeof name, "%s.node", prefix);
    FILE *fp = fopen(name, "r");
    if (!fp)
        return fprintf(stderr, "bench_improve: cannot read %s\n", name), 1;
    int dim = 0, nattr = 0, nmark = 0;
    if (!next_token(fp, tok, sizeof tok))
        return fclose(fp), 1;
    *nv = atoll(tok);
    next_token(fp, tok, sizeof tok), dim = atoi(tok);
    next_token(fp, tok, sizeof tok), nattr = atoi(tok);
    next_token(fp, tok, sizeof tok), nmark = atoi(tok);
    if (dim != 3 || *nv <= 0)
        return fclose(fp), fprintf(stderr, "bench_improve: %s: bad header\n", name), 1;
    *xyz = malloc(sizeof **xyz * 3 * (size_t)*nv);
    int64_t base = -1;
    for (int64_t i = 0; i < *nv; i++) {
        if (!next_token(fp, tok, sizeof tok))
            return fclose(fp), fprintf(stderr, "bench_improve: %s truncated\n", name), 1;
        if (i == 0)
            base = atoll(tok);
        for (int k = 0; k < 3; k++)
            next_token(fp, tok, sizeof tok), (*xyz)[3 * i + k] = strtod(tok, NULL);
        for (int k = 0; k < nattr + nmark; k++)
            next_token(fp, tok, sizeof tok);
    }
    fclose(fp);
    snprintf(name, sizeof name, "%s.ele", prefix);
    fp = fopen(name, "r");
    if (!fp)
        return fprintf(stderr, "bench_improve: cannot read %s\n", name), 1;
    next_token(fp, tok, sizeof tok), *nt = atoll(tok);
    int per = 0;
    next_token(fp, tok, sizeof tok), per = atoi(tok);
    next_token(fp, tok, sizeof tok), nattr = atoi(tok);
    *tets = malloc(sizeof **tets * 4 * (size_t)(*nt > 0 ? *nt : 1));
    for (int64_t t = 0; t < *nt; t++) {
        if (!next_token(fp, tok, sizeof tok))
            return fclose(fp), fprintf(stderr, "bench_improve: %s truncated\n", name), 1;
        for (int k = 0; k < per; k++) {
            next_token(fp, tok, sizeof tok);
            if (k < 4) {
                const int64_t v = atoll(tok) - base;
                if (v < 0 || v >= *nv)
                    return fclose(fp),
                           fprintf(stderr, "bench_improve: %s: tet %lld vertex out of range\n",
                                   name, (long long)t),
                           1;
                (*tets)[4 * t + k] = v;
            }
        }
        for (int k = 0; k < nattr; k++)
            next_token(fp, tok, sizeof tok);
    }
    fclose(fp);
    return 0;
}

/* Medit .mesh (as Gmsh writes it): keywords, Vertices with "x y z ref", Tetrahedra with
 * "a b c d ref", 1-based; other sections skipped by their counts. */
static int read_medit(const char *path, double **xyz, int64_t *nv, int64_t **tets, int64_t *nt)
{
    FILE *fp = fopen(path, "r");
    if (!fp)
        return fprintf(stderr, "bench_improve: cannot read %s\n", path), 1;
    char tok[256];
    *nv = *nt = 0;
    *xyz = NULL;
    *tets = NULL;
    static const struct { const char *key; int per; } skip[] = {
        {"Edges", 3}, {"Triangles", 4}, {"Quadrilaterals", 5}, {"Corners", 1},
        {"Ridges", 1}, {"RequiredVertices", 1}, {"RequiredEdges", 1}, {"Hexahedra", 9},
        {"Prisms", 7}, {"Pyramids", 6}};
    while (next_token(fp, tok, sizeof tok)) {
        if (strcmp(tok, "Vertices") == 0) {
            next_token(fp, tok, sizeof tok), *nv = atoll(tok);
            *xyz = malloc(sizeof **xyz * 3 * (size_t)(*nv > 0 ? *nv : 1));
            for (int64_t i = 0; i < *nv; i++) {
                for (int k = 0; k < 3; k++)
                    next_token(fp, tok, sizeof tok), (*xyz)[3 * i + k] = strtod(tok, NULL);
                next_token(fp, tok, sizeof tok);
            }
        } else if (strcmp(tok, "Tetrahedra") == 0) {
            next_token(fp, tok, sizeof tok), *nt = atoll(tok);
            *tets = malloc(sizeof **tets * 4 * (size_t)(*nt > 0 ? *nt : 1));
            for (int64_t t = 0; t < *nt; t++) {
                for (int k = 0; k < 4; k++) {
                    next_token(fp, tok, sizeof tok);
                    const int64_t v = atoll(tok) - 1;
                    if (v < 0 || v >= *nv)
                        return fclose(fp),
                               fprintf(stderr, "bench_improve: %s: tet %lld vertex out of range\n",
                                       path, (long long)t),
                               1;
                    (*tets)[4 * t + k] = v;
                }
                next_token(fp, tok, sizeof tok);
            }
        } else if (strcmp(tok, "End") == 0) {
            break;
        } else {
            for (size_t s = 0; s < sizeof skip / sizeof skip[0]; s++)
                if (strcmp(tok, skip[s].key) == 0) {
                    next_token(fp, tok, sizeof tok);
                    const int64_t n = atoll(tok) * skip[s].per;
                    for (int64_t i = 0; i < n; i++)
                        next_token(fp, tok, sizeof tok);
                }
        }
    }
    fclose(fp);
    if (!*xyz)
        return fprintf(stderr, "bench_improve: %s: no Vertices\n", path), 1;
    return 0;
}

/* Gmsh MSH 2.2 ASCII: $Nodes "tag x y z" (tags need not be contiguous), $Elements
 * "id type ntags tags... nodes"; only 4-node tets (type 4) are kept. Gmsh writes the
 * coordinates with 16 significant digits here (its Medit writer uses far fewer). */
static int read_msh2(const char *path, double **xyz, int64_t *nv, int64_t **tets, int64_t *nt)
{
    FILE *fp = fopen(path, "r");
    if (!fp)
        return fprintf(stderr, "bench_improve: cannot read %s\n", path), 1;
    char line[4096];
    int64_t *index = NULL, max_tag = 0, cap = 0;
    *xyz = NULL;
    *tets = NULL;
    *nv = *nt = 0;
    int bad = 0;
    while (!bad && fgets(line, sizeof line, fp)) {
        if (strncmp(line, "$Nodes", 6) == 0) {
            if (!fgets(line, sizeof line, fp))
                break;
            const int64_t n = atoll(line);
            *xyz = malloc(sizeof **xyz * 3 * (size_t)(n > 0 ? n : 1));
            int64_t *tag = malloc(sizeof *tag * (size_t)(n > 0 ? n : 1));
            for (int64_t i = 0; i < n && !bad; i++) {
                long long t;
                double x, y, z;
                if (!fgets(line, sizeof line, fp) ||
                    sscanf(line, "%lld %lf %lf %lf", &t, &x, &y, &z) != 4 || t < 1) {
                    bad = 1;
                    break;
                }
                tag[i] = t;
                (*xyz)[3 * i] = x, (*xyz)[3 * i + 1] = y, (*xyz)[3 * i + 2] = z;
                if (t > max_tag)
                    max_tag = t;
            }
            *nv = n;
            free(index);
            index = malloc(sizeof *index * (size_t)(max_tag + 1));
            for (int64_t t = 0; index && t <= max_tag; t++)
                index[t] = -1;
            for (int64_t i = 0; index && !bad && i < n; i++)
                index[tag[i]] = i;
            free(tag);
        } else if (strncmp(line, "$Elements", 9) == 0 && index) {
            if (!fgets(line, sizeof line, fp))
                break;
            const int64_t n = atoll(line);
            for (int64_t e = 0; e < n && !bad; e++) {
                if (!fgets(line, sizeof line, fp)) {
                    bad = 1;
                    break;
                }
                char *c = line, *end;
                strtoll(c, &end, 10), c = end;
                const long long type = strtoll(c, &end, 10);
                c = end;
                const long long ntags = strtoll(c, &end, 10);
                c = end;
                if (type != 4)
                    continue;
                for (long long k = 0; k < ntags; k++)
                    strtoll(c, &end, 10), c = end;
                if (*nt == cap) {
                    cap = cap ? 2 * cap : 1 << 16;
                    int64_t *q = realloc(*tets, sizeof *q * 4 * (size_t)cap);
                    if (!q) {
                        bad = 1;
                        break;
                    }
                    *tets = q;
                }
                for (int k = 0; k < 4; k++) {
                    const long long t = strtoll(c, &end, 10);
                    c = end;
                    if (t < 1 || t > max_tag || index[t] < 0) {
                        fprintf(stderr, "bench_improve: %s: element %lld: unknown node %lld\n",
                                path, (long long)e, t);
                        bad = 1;
                        break;
                    }
                    (*tets)[4 * *nt + k] = index[t];
                }
                ++*nt;
            }
        }
    }
    fclose(fp);
    free(index);
    if (bad || !*xyz)
        return fprintf(stderr, "bench_improve: %s: malformed or no $Nodes\n", path), 1;
    return 0;
}

static int run_quality(const char *format, const char *path, const char *mesher,
                       const char *vtu)
{
    double *xyz = NULL;
    int64_t *tets = NULL, nv = 0, nt = 0;
    int bad_read;
    if (strcmp(format, "tetgen") == 0)
        bad_read = read_tetgen(path, &xyz, &nv, &tets, &nt);
    else if (strcmp(format, "medit") == 0)
        bad_read = read_medit(path, &xyz, &nv, &tets, &nt);
    else if (strcmp(format, "msh2") == 0)
        bad_read = read_msh2(path, &xyz, &nv, &tets, &nt);
    else
        return fprintf(stderr, "bench_improve: unknown format %s\n", format), 2;
    if (bad_read) {
        printf("ROW %s failed: unreadable output\n", mesher);
        free(xyz);
        free(tets);
        return 1;
    }
    fm_options o;
    fm_options_default(&o);
    quality q;
    measure(xyz, tets, nt, o.bad_min_dihedral, o.bad_max_dihedral, &q, NULL);
    /* Vtx: the vertices that some tet uses (Gmsh also writes surface-only nodes). */
    uint8_t *used = calloc((size_t)nv, 1);
    q.vtx = 0;
    for (int64_t i = 0; used && i < 4 * nt; i++)
        if (!used[tets[i]]) {
            used[tets[i]] = 1;
            q.vtx++;
        }
    if (q.vtx != nv)
        printf("note %s: %lld of %lld written vertices are used by tets\n", mesher,
               (long long)q.vtx, (long long)nv);
    printf("quality %s: %lld tets of negative volume in our convention (orientation only)\n",
           mesher, (long long)q.inverted);
    print_row(mesher, &q, "-", "-", "-", "-");
    const int rc = vtu ? write_vtk_xml(vtu, xyz, nv, tets, nt, 4, NULL) : 0;
    free(used);
    free(xyz);
    free(tets);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc >= 3 && strcmp(argv[1], "mesh") == 0)
        return run_mesh(argc - 2, argv + 2);
    if (argc == 4 && strcmp(argv[1], "export") == 0)
        return run_export(argv[2], argv[3]);
    if (argc >= 4 && argc <= 6 && strcmp(argv[1], "quality") == 0)
        return run_quality(argv[2], argv[3], argc >= 5 ? argv[4] : argv[2],
                           argc == 6 ? argv[5] : NULL);
    fprintf(stderr, "usage: bench_improve mesh [--lattice K] [--spacing REL] [--vtu OUT.vtu] "
                    "[--boundary OUT.vtp] MODEL.vtp\n"
                    "       bench_improve export MODEL.vtp PREFIX\n"
                    "       bench_improve quality tetgen PREFIX|msh2 FILE.msh|medit FILE.mesh [NAME [OUT.vtu]]\n");
    return 2;
}
