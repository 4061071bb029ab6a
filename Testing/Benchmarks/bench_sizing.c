/*
 * bench_sizing.c -- meshes one fragment model and writes what the independent checkers
 * read: the tets with their RegionId (MESH.vtu) and the constrained triangles
 * (MESH.vtu.b.vtp, for verify_mesh.py --boundary). Built and run by bench_sizing.sh.
 *
 *   bench_sizing [--lattice none|cubic|hexagonal|adaptive] MODEL.vtp [MESH.vtu]
 *
 * Prints one line: "tets T points P bad B forced F cpu S" (fm_statistics; S: the CPU
 * seconds of fm_mesh_build). Not a test.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fragmesh.h"
#include "support_vtp_reader.h"

static const char *const lattice_names[] = {"none", "cubic", "hexagonal", "adaptive"};

static void write_points(FILE *f, const double *x, int64_t np)
{
    fprintf(f, "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" "
               "format=\"ascii\">\n");
    for (int64_t i = 0; i < 3 * np; i++)
        fprintf(f, "%.17g\n", x[i]);
    fprintf(f, "</DataArray></Points>\n");
}

static void write_cells(FILE *f, const char *tag, const int64_t *v, int64_t n, int per, int type)
{
    fprintf(f, "<%s><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n", tag);
    for (int64_t i = 0; i < per * n; i++)
        fprintf(f, "%lld\n", (long long)v[i]);
    fprintf(f, "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (int64_t i = 1; i <= n; i++)
        fprintf(f, "%lld\n", (long long)(per * i));
    fprintf(f, "</DataArray>");
    if (type > 0) {
        fprintf(f, "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
        for (int64_t i = 0; i < n; i++)
            fprintf(f, "%d\n", type);
        fprintf(f, "</DataArray>");
    }
    fprintf(f, "</%s>\n", tag);
}

static int write_mesh(const fm_mesh *r, const char *path)
{
    const int64_t np = fm_mesh_num_points(r), nt = fm_mesh_num_tets(r);
    const int64_t nb = fm_mesh_num_triangles(r);
    const double *x = fm_mesh_points(r);
    FILE *f = fopen(path, "w");
    if (!f)
        return 1;
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
               "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>"
               "<Piece NumberOfPoints=\"%lld\" NumberOfCells=\"%lld\">\n",
            (long long)np, (long long)nt);
    write_points(f, x, np);
    write_cells(f, "Cells", fm_mesh_tets(r), nt, 4, 10);
    fprintf(f, "<CellData><DataArray type=\"Int32\" Name=\"RegionId\" format=\"ascii\">\n");
    const int32_t *rg = fm_mesh_tet_regions(r);
    for (int64_t i = 0; i < nt; i++)
        fprintf(f, "%d\n", rg[i]);
    fprintf(f, "</DataArray></CellData>\n</Piece></UnstructuredGrid></VTKFile>\n");
    if (fclose(f))
        return 1;
    char bpath[4096];
    snprintf(bpath, sizeof bpath, "%s.b.vtp", path);
    f = fopen(bpath, "w");
    if (!f)
        return 1;
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
               "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>"
               "<Piece NumberOfPoints=\"%lld\" NumberOfPolys=\"%lld\">\n",
            (long long)np, (long long)nb);
    write_points(f, x, np);
    write_cells(f, "Polys", fm_mesh_triangles(r), nb, 3, 0);
    fprintf(f, "</Piece></PolyData></VTKFile>\n");
    return fclose(f) != 0;
}

int main(int argc, char **argv)
{
    fm_options o;
    fm_options_default(&o);
    const char *in = NULL, *out = NULL;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--lattice") == 0 && a + 1 < argc) {
            int k = 0;
            while (k < 4 && strcmp(argv[a + 1], lattice_names[k]) != 0)
                k++;
            if (k == 4) {
                fprintf(stderr, "bench_sizing: unknown lattice %s\n", argv[a + 1]);
                return 2;
            }
            o.lattice = (fm_lattice)k;
            a++;
        } else if (!in) {
            in = argv[a];
        } else {
            out = argv[a];
        }
    }
    if (!in) {
        fprintf(stderr, "usage: bench_sizing [--lattice K] MODEL.vtp [MESH.vtu]\n");
        return 2;
    }
    fm_model *m = NULL;
    char err[512];
    if (read_fragment_vtp(in, &m, err, sizeof err)) {
        fprintf(stderr, "bench_sizing: %s\n", err);
        return 1;
    }
    fm_mesh *r = NULL;
    fm_error e;
    const clock_t c0 = clock();
    const fm_status s = fm_mesh_build(m, &o, &r, &e);
    const double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    fm_model_free(m);
    if (s != FM_OK) {
        printf("FAIL %s\n", e.message);
        return 1;
    }
    fm_statistics st;
    fm_mesh_statistics(r, &st);
    printf("tets %lld points %lld bad %lld forced %lld cpu %.2f\n", (long long)st.tets,
           (long long)fm_mesh_num_points(r), (long long)st.bad_after,
           (long long)st.bad_forced, cpu);
    const int w = out ? write_mesh(r, out) : 0;
    fm_mesh_free(r);
    if (w)
        fprintf(stderr, "bench_sizing: could not write %s\n", out);
    return w;
}
