/*
 * support_vtp_reader.c -- see support_vtp_reader.h.
 *
 * The file is read whole; sections (<Points>, <CellData>, <Polys>) are located by their
 * tags inside the one <Piece>, and each <DataArray> inside a section by its Name
 * attribute (the Points section's first array needs none). Numbers are parsed with
 * strtod/strtoll, so doubles written as shortest round-trip decimals come back exactly.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support_vtp_reader.h"

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
    if (err && errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return -1;
}

static char *slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return NULL;
    char *buf = NULL;
    size_t cap = 0, n = 0;
    for (;;) {
        if (n + 65536 + 1 > cap) {
            cap = cap ? 2 * cap : 1 << 20;
            char *q = realloc(buf, cap);
            if (!q) {
                free(buf);
                fclose(fp);
                return NULL;
            }
            buf = q;
        }
        size_t got = fread(buf + n, 1, 65536, fp);
        n += got;
        if (got == 0)
            break;
    }
    fclose(fp);
    buf[n] = '\0';
    *len = n;
    return buf;
}

/* Copies the value of attribute `name` of the tag starting at tag (up to its '>') into
 * out. Returns 0 when absent. */
static int attribute(const char *tag, const char *name, char *out, size_t outlen)
{
    const char *end = strchr(tag, '>');
    size_t nl = strlen(name);
    for (const char *s = tag; s && s < end; s++) {
        s = strstr(s, name);
        if (!s || s >= end)
            return 0;
        if ((s == tag || s[-1] == ' ' || s[-1] == '\t' || s[-1] == '\n' || s[-1] == '\r') &&
            s[nl] == '=' && (s[nl + 1] == '"' || s[nl + 1] == '\'')) {
            const char q = s[nl + 1];
            const char *v = s + nl + 2, *ve = strchr(v, q);
            if (!ve || ve > end)
                return 0;
            size_t l = (size_t)(ve - v);
            if (l >= outlen)
                l = outlen - 1;
            memcpy(out, v, l);
            out[l] = '\0';
            return 1;
        }
    }
    return 0;
}

/* The text between <tag ...> and </tag> inside [from, to), as [*b, *e). */
static int section(const char *from, const char *to, const char *tag, const char **b,
                   const char **e)
{
    char open[64], close[64];
    snprintf(open, sizeof open, "<%s", tag);
    snprintf(close, sizeof close, "</%s>", tag);
    const char *s = from;
    while ((s = strstr(s, open)) && s < to) {
        const char c = s[strlen(open)];
        if (c == '>' || c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '/')
            break;
        s++;
    }
    if (!s || s >= to)
        return 0;
    const char *gt = strchr(s, '>');
    if (!gt || gt >= to)
        return 0;
    if (gt[-1] == '/') { /* <CellData/> */
        *b = *e = gt + 1;
        return 1;
    }
    const char *ce = strstr(gt, close);
    if (!ce || ce > to)
        return 0;
    *b = gt + 1;
    *e = ce;
    return 1;
}

typedef struct array {
    int found;
    int is_float;
    int64_t n;
    double *d;  /* when is_float */
    int64_t *i; /* otherwise */
} array;

static void array_free(array *a)
{
    free(a->d);
    free(a->i);
    memset(a, 0, sizeof *a);
}

/* Parses the DataArray in [b, e) whose Name is name (or the first one when name is
 * NULL). Returns 0 when not found, 1 when parsed, -1 on a malformed array. */
static int find_array(const char *b, const char *e, const char *name, array *out, char *err,
                      size_t errlen, const char *path)
{
    const char *s = b;
    memset(out, 0, sizeof *out);
    while ((s = strstr(s, "<DataArray")) && s < e) {
        char nm[128] = "", type[32] = "", format[32] = "ascii";
        attribute(s, "Name", nm, sizeof nm);
        if (name && strcmp(nm, name) != 0) {
            s++;
            continue;
        }
        attribute(s, "type", type, sizeof type);
        attribute(s, "format", format, sizeof format);
        if (strcmp(format, "ascii") != 0)
            return fail(err, errlen, "%s: array '%s' has format '%s'; only ascii is supported",
                        path, nm, format);
        const char *gt = strchr(s, '>'), *ce = gt ? strstr(gt, "</DataArray>") : NULL;
        if (!gt || !ce || ce > e)
            return fail(err, errlen, "%s: array '%s' is not closed", path, nm);
        if (!strcmp(type, "Float32") || !strcmp(type, "Float64"))
            out->is_float = 1;
        else if (strcmp(type, "Int32") && strcmp(type, "Int64") && strcmp(type, "Int8") &&
                 strcmp(type, "Int16") && strcmp(type, "UInt8") && strcmp(type, "UInt16") &&
                 strcmp(type, "UInt32") && strcmp(type, "UInt64"))
            return fail(err, errlen, "%s: array '%s' has unsupported type '%s'", path, nm, type);
        int64_t cap = 1024, n = 0;
        void *buf = malloc((size_t)cap * 8);
        if (!buf)
            return fail(err, errlen, "%s: out of memory", path);
        const char *p = gt + 1;
        for (;;) {
            while (p < ce && (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r'))
                p++;
            if (p >= ce)
                break;
            char *q;
            errno = 0;
            if (n == cap) {
                cap *= 2;
                void *nb = realloc(buf, (size_t)cap * 8);
                if (!nb) {
                    free(buf);
                    return fail(err, errlen, "%s: out of memory", path);
                }
                buf = nb;
            }
            if (out->is_float)
                ((double *)buf)[n] = strtod(p, &q);
            else
                ((int64_t *)buf)[n] = strtoll(p, &q, 10);
            if (q == p || q > ce || errno == ERANGE) {
                free(buf);
                return fail(err, errlen, "%s: array '%s': bad number at value %lld", path, nm,
                            (long long)n);
            }
            n++;
            p = q;
        }
        out->found = 1;
        out->n = n;
        if (out->is_float)
            out->d = buf;
        else
            out->i = buf;
        return 1;
    }
    return 0;
}

/* The value k of an array as an integer (float arrays must hold integers). */
static int64_t as_int(const array *a, int64_t k)
{
    return a->is_float ? (int64_t)a->d[k] : a->i[k];
}

int read_fragment_vtp(const char *path, fm_model **out, char *err, size_t errlen)
{
    *out = NULL;
    size_t len = 0;
    char *text = slurp(path, &len);
    if (!text)
        return fail(err, errlen, "%s: cannot read the file", path);
    array pts = {0}, conn = {0}, offs = {0}, fid = {0}, rpos = {0}, rneg = {0};
    fm_model *m = NULL;
    int rc = -1;
    const char *pb, *pe, *sb, *se;
    const char *end = text + len;
    if (!section(text, end, "Piece", &pb, &pe)) {
        fail(err, errlen, "%s: no <Piece>", path);
        goto done;
    }
    const char *ptag = strstr(text, "<Piece");
    char attr[64];
    int64_t npoints = -1, npolys = -1;
    if (attribute(ptag, "NumberOfPoints", attr, sizeof attr))
        npoints = strtoll(attr, NULL, 10);
    if (attribute(ptag, "NumberOfPolys", attr, sizeof attr))
        npolys = strtoll(attr, NULL, 10);
    if (!section(pb, pe, "Points", &sb, &se) || find_array(sb, se, NULL, &pts, err, errlen, path) != 1) {
        if (!pts.found)
            fail(err, errlen, "%s: no Points array", path);
        goto done;
    }
    if (!pts.is_float || pts.n % 3 || (npoints >= 0 && pts.n != 3 * npoints)) {
        fail(err, errlen, "%s: Points has %lld values, expected 3 x %lld floats", path,
             (long long)pts.n, (long long)npoints);
        goto done;
    }
    if (!section(pb, pe, "Polys", &sb, &se)) {
        fail(err, errlen, "%s: no <Polys>", path);
        goto done;
    }
    if (find_array(sb, se, "connectivity", &conn, err, errlen, path) != 1 ||
        find_array(sb, se, "offsets", &offs, err, errlen, path) != 1) {
        if (!conn.found || !offs.found)
            fail(err, errlen, "%s: Polys lacks connectivity or offsets", path);
        goto done;
    }
    if ((npolys >= 0 && offs.n != npolys) ||
        (offs.n > 0 && as_int(&offs, offs.n - 1) != conn.n)) {
        fail(err, errlen, "%s: %lld offsets for %lld polys, last offset does not match the %lld "
             "connectivity values", path, (long long)offs.n, (long long)npolys, (long long)conn.n);
        goto done;
    }
    if (section(pb, pe, "CellData", &sb, &se)) {
        if (find_array(sb, se, "FragmentId", &fid, err, errlen, path) < 0 ||
            find_array(sb, se, "RegionPositive", &rpos, err, errlen, path) < 0 ||
            find_array(sb, se, "RegionNegative", &rneg, err, errlen, path) < 0)
            goto done;
    }
    const int64_t nf = offs.n;
    if ((fid.found && fid.n != nf) || (rpos.found && rpos.n != nf) ||
        (rneg.found && rneg.n != nf) || rpos.found != rneg.found) {
        fail(err, errlen, "%s: the cell arrays do not have one value per poly (%lld polys)",
             path, (long long)nf);
        goto done;
    }
    if (fm_model_create(&m) != FM_OK ||
        fm_model_add_vertices(m, pts.d, pts.n / 3) != FM_OK) {
        fail(err, errlen, "%s: cannot build the model (out of memory)", path);
        goto done;
    }
    int64_t *face = malloc((size_t)(conn.n + 1) * sizeof(int64_t));
    if (!face) {
        fail(err, errlen, "%s: out of memory", path);
        goto done;
    }
    int64_t prev = 0;
    for (int64_t f = 0; f < nf; f++) {
        const int64_t o = as_int(&offs, f);
        if (o < prev + 3 || o > conn.n || o - prev > 1000000000) {
            free(face);
            fail(err, errlen, "%s: poly %lld has offsets %lld..%lld (fewer than 3 vertices)",
                 path, (long long)f, (long long)prev, (long long)o);
            goto done;
        }
        for (int64_t k = prev; k < o; k++)
            face[k - prev] = as_int(&conn, k);
        const int32_t fr = fid.found ? (int32_t)as_int(&fid, f) : 0;
        const int32_t rp = rpos.found ? (int32_t)as_int(&rpos, f) : FM_UNLABELLED;
        const int32_t rn = rneg.found ? (int32_t)as_int(&rneg, f) : FM_UNLABELLED;
        if (fm_model_add_face(m, face, (int)(o - prev), fr, rp, rn) != FM_OK) {
            free(face);
            fail(err, errlen, "%s: poly %lld (fragment %d) was refused by fm_model_add_face",
                 path, (long long)f, (int)fr);
            goto done;
        }
        prev = o;
    }
    free(face);
    rc = 0;
done:
    array_free(&pts);
    array_free(&conn);
    array_free(&offs);
    array_free(&fid);
    array_free(&rpos);
    array_free(&rneg);
    free(text);
    if (rc == 0)
        *out = m;
    else
        fm_model_free(m);
    return rc;
}
