/*
 * fragmesh-delaunay -- the Delaunay tetrahedralization of a TetGen .node file.
 *
 *     fragmesh-delaunay [--seed N] IN.node OUT_PREFIX
 *
 * Reads the points of IN.node, builds their Delaunay tetrahedralization with
 * fm_delaunay_create, writes OUT_PREFIX.node and OUT_PREFIX.ele in TetGen's formats and
 * prints counts, timings, peak memory and the exact-predicate counters.
 *
 * The reader and writers are hand-written because on millions of points stdio's
 * per-line formatting costs more than the tetrahedralization itself: the input is read
 * at once (mapped, or with one fread where it cannot be mapped), numbers are checked by a
 * small scanner and converted exactly (integer arithmetic that rounds once, strtod where
 * that does not apply), and the output is formatted into a large buffer. Output coordinates are the input's own decimal text, copied verbatim: a
 * reader gets back exactly the doubles this program meshed.
 *
 * Exit status: 0 success; 2 bad usage or a malformed input file (the message names the
 * file and line); 1 anything else (a core error, with the core's message; an I/O error;
 * out of memory).
 */
#define _DEFAULT_SOURCE   /* MAP_POPULATE, MADV_HUGEPAGE */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fragmesh.h"

#define PROGRAM "fragmesh-delaunay"
#define EXIT_CORE 1
#define EXIT_INPUT 2

static const char usage_text[] =
    "usage: " PROGRAM " [--seed N] IN.node OUT_PREFIX\n"
    "\n"
    "Builds the Delaunay tetrahedralization of the points of IN.node (TetGen format) and\n"
    "writes OUT_PREFIX.node and OUT_PREFIX.ele (TetGen formats).\n"
    "\n"
    "IN.node: first line '<#points> [<dimension = 3> [<#attributes> [<boundary marker 0|1>]]]'\n"
    "  (missing fields default to 3 0 0), then one line per point:\n"
    "  '<index> <x> <y> <z> [attributes...] [marker]'. '#' starts a comment; blank lines are\n"
    "  allowed. The first index (0 or 1) sets the numbering; indices must then be consecutive.\n"
    "  Coordinates are decimal numbers. Attributes and markers are checked and dropped.\n"
    "OUT_PREFIX.node: '<#points> 3 0 0', then '<index> x y z' for every input point, in input\n"
    "  order and numbering (duplicates included), coordinates as the input's exact text.\n"
    "OUT_PREFIX.ele: '<#tets> 4 0', then '<index> v0 v1 v2 v3', in the input's numbering.\n"
    "  Every tet is positively oriented: det[v1-v0; v2-v0; v3-v0] > 0, the convention of\n"
    "  TetGen's own .ele output. Duplicate points are in no tet.\n"
    "\n"
    "--seed N  seed of the insertion order's randomisation (default: the core's).\n"
    "\n"
    "Exit status: 0 success; 2 bad usage or malformed input (file:line: message);\n"
    "1 core error (the core's message), I/O error or out of memory.\n";

/* ------------------------------------------------------------------------------------
 * Messages and timing
 * ---------------------------------------------------------------------------------- */
static void complain(const char *format, ...)
{
    va_list args;
    fputs(PROGRAM ": ", stderr);
    va_start(args, format);
    vfprintf(stderr, format, args);
    va_end(args);
    fputc('\n', stderr);
}

static double now_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ------------------------------------------------------------------------------------
 * Reading: the whole file in one buffer, then a line/token cursor over it
 * ---------------------------------------------------------------------------------- */
typedef struct input {
    const char *path;
    const char *text;  /* the file's bytes (not NUL-terminated) */
    size_t size;
    int mapped;        /* text is a mapping of the file, else a malloc'ed copy */
} input;

/* Fresh memory costs a page fault per 4 KiB page on first touch, which on a virtual
 * machine can take longer than the work done on the page: large arrays ask for huge
 * pages. Returns NULL when out of memory. */
static void *big_alloc(size_t bytes)
{
    void *p = mmap(NULL, bytes ? bytes : 1, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED)
        return NULL;
#ifdef MADV_HUGEPAGE
    madvise(p, bytes, MADV_HUGEPAGE);
#endif
    return p;
}

static void big_free(void *p, size_t bytes)
{
    if (p)
        munmap(p, bytes ? bytes : 1);
}

/* Reads the whole file: a read-only mapping for a regular file (no copy, no fresh
 * pages), else a loop of freads (pipes). Returns 0, or prints why and returns -1. */
static int read_file(const char *path, input *in)
{
    in->path = path;
    in->text = NULL;
    in->size = 0;
    in->mapped = 0;
    FILE *f = fopen(path, "rb");
    if (!f) {
        complain("cannot open %s: %s", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode)) {
        if (st.st_size == 0) {
            fclose(f);
            in->text = "";
            return 0;
        }
        int flags = MAP_PRIVATE;
#ifdef MAP_POPULATE
        flags |= MAP_POPULATE;
#endif
        void *map = mmap(NULL, (size_t)st.st_size, PROT_READ, flags, fileno(f), 0);
        if (map != MAP_FAILED) {
            fclose(f);
            in->text = map;
            in->size = (size_t)st.st_size;
            in->mapped = 1;
            return 0;
        }
    }
    size_t cap = 1 << 20, size = 0;
    char *text = malloc(cap);
    while (text) {
        size += fread(text + size, 1, cap - size, f);
        if (size < cap)
            break;
        char *grown = realloc(text, cap * 2);
        if (!grown) {
            free(text);
            text = NULL;
            break;
        }
        text = grown;
        cap *= 2;
    }
    int failed = ferror(f);
    fclose(f);
    if (text && size == 0) {   /* an empty stream: nothing to keep */
        free(text);
        text = NULL;
        if (!failed) {
            in->text = "";
            return 0;
        }
    }
    if (!text && !failed) {
        complain("%s: out of memory reading the file", path);
        return -1;
    }
    if (failed) {
        complain("cannot read %s: %s", path, strerror(errno));
        free(text);
        return -1;
    }
    in->text = text;
    in->size = size;
    return 0;
}

static void release_file(input *in)
{
    if (in->mapped)
        munmap((void *)in->text, in->size);
    else if (in->size)
        free((void *)in->text);
    in->text = NULL;
    in->size = 0;
}

typedef struct cursor {
    const char *p;     /* the next unread byte */
    const char *end;   /* one past the last byte of the file */
    long line;         /* the 1-based number of the line p is on */
} cursor;

static int is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
static int is_digit(char c) { return c >= '0' && c <= '9'; }

/* The byte ends a token: a blank, the end of the line, a comment, the end of the file. */
static int ends_token(const cursor *c, const char *p)
{
    return p == c->end || is_blank(*p) || *p == '\n' || *p == '#';
}

/* Moves to the first token of the next line that has one. Returns 0 at end of file. */
static int next_line(cursor *c)
{
    const char *p = c->p;
    while (p < c->end) {
        if (is_blank(*p)) {
            p++;
        } else if (*p == '\n') {
            p++;
            c->line++;
        } else if (*p == '#') {
            const char *nl = memchr(p, '\n', (size_t)(c->end - p));
            p = nl ? nl : c->end;
        } else {
            c->p = p;
            return 1;
        }
    }
    c->p = p;
    return 0;
}

/* Finds the next token on the current line: 1 and [*start, *stop) or 0 at its end. */
static int next_token(cursor *c, const char **start, const char **stop)
{
    const char *p = c->p;
    while (p < c->end && is_blank(*p))
        p++;
    if (p == c->end || *p == '\n' || *p == '#') {
        c->p = p;
        return 0;
    }
    const char *q = p;
    while (!ends_token(c, q))
        q++;
    *start = p;
    *stop = q;
    c->p = q;
    return 1;
}

/* Whether the current line has another token (without consuming it). */
static int line_has_more(cursor *c)
{
    const char *a, *b;
    cursor probe = *c;
    return next_token(&probe, &a, &b);
}

/* A printable excerpt of a bad token for messages. */
static const char *excerpt(const char *start, const char *stop, char out[40])
{
    size_t n = (size_t)(stop - start), i;
    if (n > 32)
        n = 32;
    for (i = 0; i < n; i++)
        out[i] = (start[i] >= 0x20 && start[i] < 0x7f) ? start[i] : '?';
    if ((size_t)(stop - start) > n) {
        memcpy(out + n, "...", 3);
        n += 3;
    }
    out[n] = '\0';
    return out;
}

/* A decimal integer token (optional sign) that fits in int64. */
static int parse_integer(const char *start, const char *stop, int64_t *value)
{
    const char *p = start;
    int negative = 0;
    if (p < stop && (*p == '+' || *p == '-'))
        negative = *p++ == '-';
    if (p == stop)
        return 0;
    uint64_t v = 0;
    for (; p < stop; p++) {
        if (!is_digit(*p) || v > (uint64_t)INT64_MAX / 10)
            return 0;
        v = v * 10 + (uint64_t)(*p - '0');
        if (v > (uint64_t)INT64_MAX)
            return 0;
    }
    *value = negative ? -(int64_t)v : (int64_t)v;
    return 1;
}

static const uint64_t powers_of_ten[20] = {
    1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL, 10000000ULL,
    100000000ULL, 1000000000ULL, 10000000000ULL, 100000000000ULL, 1000000000000ULL,
    10000000000000ULL, 100000000000000ULL, 1000000000000000ULL, 10000000000000000ULL,
    100000000000000000ULL, 1000000000000000000ULL, 10000000000000000000ULL};

#ifdef __SIZEOF_INT128__
__extension__ typedef unsigned __int128 u128;

static int bit_length(u128 v)
{
    uint64_t high = (uint64_t)(v >> 64);
    if (high)
        return 128 - __builtin_clzll(high);
    return v ? 64 - __builtin_clzll((uint64_t)v) : 0;
}

/* (v + f) * 2^exp2 rounded to nearest-even double, where 0 < v and 0 <= f < 1 is a
 * fraction known only by whether it is zero (sticky). The result is in the normal range
 * for every call below, so ldexp is exact. */
static double round_to_double(u128 v, int exp2, int sticky)
{
    int shift = bit_length(v) - 53;
    if (shift <= 0)   /* v < 2^53 and f == 0 here: exact */
        return ldexp((double)(uint64_t)v, exp2);
    u128 mantissa = v >> shift;
    u128 rest = v - (mantissa << shift), half = (u128)1 << (shift - 1);
    if (rest > half || (rest == half && (sticky || (mantissa & 1))))
        mantissa++;   /* 2^53 at most: still exact in a double */
    return ldexp((double)(uint64_t)mantissa, exp2 + shift);
}

/* m * 10^k correctly rounded, for m < 10^19 and |k| <= 19: the product is an exact
 * 128-bit integer; the quotient m * 2^s / 10^-k is taken with at least 64 bits and its
 * remainder decides the sticky bit, so the one rounding is exact. Returns 0 when the
 * shifted numerator would not fit in 128 bits. */
static int scale_exactly(uint64_t m, int k, double *value)
{
    if (m == 0) {
        *value = 0.0;
        return 1;
    }
    if (k >= 0) {
        *value = round_to_double((u128)m * powers_of_ten[k], 0, 0);
        return 1;
    }
    uint64_t d = powers_of_ten[-k];
    int bits_m = 64 - __builtin_clzll(m), bits_d = 64 - __builtin_clzll(d);
    int s = 65 + bits_d - bits_m;   /* m * 2^s >= 2^(64 + bits_d) > d * 2^64 */
    if (bits_m + s > 127)
        return 0;
    u128 numerator = (u128)m << s;
    u128 quotient = numerator / d;
    *value = round_to_double(quotient, -s, numerator - quotient * d != 0);
    return 1;
}
#else
static int scale_exactly(uint64_t m, int k, double *value)
{
    (void)m; (void)k; (void)value;
    return 0;
}
#endif

/* A decimal floating-point token: [sign] digits [. digits] [e|E [sign] digits], with at
 * least one mantissa digit. Returns 0 when the token is not such a number. The value is
 * correctly rounded: exact integer arithmetic for up to 19 significant digits and a
 * decimal exponent up to 19 in size (the usual %.17g text), strtod otherwise. */
static int parse_decimal(const char *start, const char *stop, double *value)
{
    const char *p = start;
    int negative = 0;
    if (p < stop && (*p == '+' || *p == '-'))
        negative = *p++ == '-';
    uint64_t mantissa = 0;
    int digits = 0, significant = 0, scale = 0;
    for (; p < stop && is_digit(*p); p++, digits++) {
        if (significant || *p != '0')
            significant++;
        if (significant <= 19)
            mantissa = mantissa * 10 + (uint64_t)(*p - '0');
        else if (scale < 10000000)   /* bounded: any |k| > 19 takes strtod anyway */
            scale++;
    }
    if (p < stop && *p == '.') {
        for (p++; p < stop && is_digit(*p); p++, digits++) {
            if (significant || *p != '0')
                significant++;
            if (significant <= 19 && scale > -10000000) {
                mantissa = mantissa * 10 + (uint64_t)(*p - '0');
                scale--;
            }
        }
    }
    if (digits == 0)
        return 0;
    int exponent = 0;
    if (p < stop && (*p == 'e' || *p == 'E')) {
        p++;
        int exp_negative = 0;
        if (p < stop && (*p == '+' || *p == '-'))
            exp_negative = *p++ == '-';
        if (p == stop)
            return 0;
        for (; p < stop && is_digit(*p); p++)
            if (exponent < 100000)
                exponent = exponent * 10 + (*p - '0');
        if (exp_negative)
            exponent = -exponent;
    }
    if (p != stop)
        return 0;
    int k = scale + exponent;
    double v;
    if (significant <= 19 && k >= -19 && k <= 19 && scale_exactly(mantissa, k, &v)) {
        *value = negative ? -v : v;
        return 1;
    }
    /* The mapped text has no terminating NUL: strtod gets a terminated copy. */
    size_t n = (size_t)(stop - start);
    char local[128], *copy = n < sizeof local ? local : malloc(n + 1);
    if (!copy)
        return 0;
    memcpy(copy, start, n);
    copy[n] = '\0';
    char *end;
    *value = strtod(copy, &end);
    int ok = end == copy + n;
    if (copy != local)
        free(copy);
    return ok;
}

typedef struct points {
    int64_t n;
    int base;              /* the index of the first point: 0 or 1 */
    double *xyz;           /* 3n coordinates (big_alloc) */
    size_t xyz_bytes;
    int64_t fields;        /* tokens per point line: index, x, y, z, attributes, marker */
} points;

/* At the end of the file: the number of its last line (not the empty one after a final
 * newline), so that a truncation is reported where the text stops. */
static long last_line(const input *in, const cursor *c)
{
    return c->line - (c->line > 1 && in->size > 0 && in->text[in->size - 1] == '\n');
}

/* Reports a malformed file and returns EXIT_INPUT. */
static int malformed(const input *in, long line, const char *format, ...)
{
    va_list args;
    fprintf(stderr, PROGRAM ": %s:%ld: ", in->path, line);
    va_start(args, format);
    vfprintf(stderr, format, args);
    va_end(args);
    fputc('\n', stderr);
    return EXIT_INPUT;
}

/* Reads the header's i-th field, or its default when the line has no more fields. */
static int header_field(cursor *c, const input *in, const char *name, int64_t fallback,
                        int64_t *value)
{
    const char *a, *b;
    char ex[40];
    if (!next_token(c, &a, &b)) {
        *value = fallback;
        return 0;
    }
    if (!parse_integer(a, b, value))
        return malformed(in, c->line, "the header's %s is '%s', not an integer", name,
                         excerpt(a, b, ex));
    return 0;
}

/* Parses the .node text into pts. Returns 0, EXIT_INPUT (malformed, reported) or
 * EXIT_CORE (out of memory, reported). */
static int parse_node(const input *in, points *pts)
{
    cursor c = {in->text, in->text + in->size, 1};
    const char *a, *b;
    char ex[40];
    int64_t n, dim, nattr, markers;
    int status;

    memset(pts, 0, sizeof *pts);
    if (!next_line(&c))
        return malformed(in, c.line, "no header line (the file is empty or only comments)");
    long header_line = c.line;
    if ((status = header_field(&c, in, "number of points", 0, &n)) != 0 ||
        (status = header_field(&c, in, "dimension", 3, &dim)) != 0 ||
        (status = header_field(&c, in, "number of attributes", 0, &nattr)) != 0 ||
        (status = header_field(&c, in, "boundary marker flag", 0, &markers)) != 0)
        return status;
    if (line_has_more(&c))
        return malformed(in, header_line, "the header has more than 4 fields");
    if (n < 0)
        return malformed(in, header_line, "the number of points is %lld", (long long)n);
    if (dim != 3)
        return malformed(in, header_line, "the dimension is %lld; only 3 is supported",
                         (long long)dim);
    if (nattr < 0 || nattr > 1000000)
        return malformed(in, header_line, "the number of attributes is %lld", (long long)nattr);
    if (markers != 0 && markers != 1)
        return malformed(in, header_line, "the boundary marker flag is %lld, not 0 or 1",
                         (long long)markers);
    /* A point line has at least 8 bytes ("i x y z\n"): a larger count is a wrong header,
     * caught before it asks for an absurd allocation. */
    if (n > INT32_MAX || (uint64_t)n > in->size / 8 + 1)
        return malformed(in, header_line,
                         "the header announces %lld points, more than the file's %zu bytes "
                         "can hold", (long long)n, in->size);

    pts->xyz_bytes = 3 * (size_t)n * sizeof *pts->xyz;
    pts->xyz = big_alloc(pts->xyz_bytes);
    if (!pts->xyz) {
        complain("%s: out of memory for %lld points", in->path, (long long)n);
        return EXIT_CORE;
    }
    int64_t fields = 4 + nattr + markers;
    for (int64_t i = 0; i < n; i++) {
        if (!next_line(&c))
            return malformed(in, last_line(in, &c),
                             "the file ends after %lld of the %lld points the header "
                             "(line %ld) announces", (long long)i, (long long)n, header_line);
        int64_t index;
        next_token(&c, &a, &b);
        if (!parse_integer(a, b, &index))
            return malformed(in, c.line, "the point index is '%s', not an integer",
                             excerpt(a, b, ex));
        if (i == 0) {
            if (index != 0 && index != 1)
                return malformed(in, c.line, "the first point's index is %lld, not 0 or 1",
                                 (long long)index);
            pts->base = (int)index;
        } else if (index != i + pts->base) {
            return malformed(in, c.line, "point index %lld where %lld was expected",
                             (long long)index, (long long)(i + pts->base));
        }
        for (int64_t f = 1; f < fields; f++) {
            if (!next_token(&c, &a, &b))
                return malformed(in, c.line, "point %lld has %lld fields, expected %lld "
                                 "(index, x, y, z, %lld attributes, %lld marker)",
                                 (long long)index, (long long)f, (long long)fields,
                                 (long long)nattr, (long long)markers);
            if (f <= 3) {
                double v;
                if (!parse_decimal(a, b, &v))
                    return malformed(in, c.line, "coordinate %c of point %lld is '%s', not a "
                                     "decimal number", "xyz"[f - 1], (long long)index,
                                     excerpt(a, b, ex));
                if (!isfinite(v))
                    return malformed(in, c.line, "coordinate %c of point %lld (%s) is out of "
                                     "the range of doubles", "xyz"[f - 1], (long long)index,
                                     excerpt(a, b, ex));
                pts->xyz[3 * i + f - 1] = v;
            } else if (f < 4 + nattr) {
                double v;
                if (!parse_decimal(a, b, &v))
                    return malformed(in, c.line, "attribute %lld of point %lld is '%s', not a "
                                     "number", (long long)(f - 4), (long long)index,
                                     excerpt(a, b, ex));
            } else {
                int64_t marker;
                if (!parse_integer(a, b, &marker))
                    return malformed(in, c.line, "the boundary marker of point %lld is '%s', "
                                     "not an integer", (long long)index, excerpt(a, b, ex));
            }
        }
        if (line_has_more(&c))
            return malformed(in, c.line, "point %lld has more than the %lld fields the header "
                             "implies", (long long)index, (long long)fields);
    }
    if (next_line(&c)) {
        next_token(&c, &a, &b);
        return malformed(in, c.line, "unexpected '%s' after the %lld points the header "
                         "announces", excerpt(a, b, ex), (long long)n);
    }
    pts->n = n;
    pts->fields = fields;
    return 0;
}

/* ------------------------------------------------------------------------------------
 * Writing: a big buffer, flushed with fwrite
 * ---------------------------------------------------------------------------------- */
#define WRITER_CAPACITY ((size_t)1 << 22)
#define LINE_MAX_BYTES 128   /* an .ele line: five 20-digit numbers and separators */

typedef struct writer {
    const char *path;
    FILE *file;
    char *buf;
    size_t len;
    int failed;
} writer;

static int writer_open(writer *w, const char *path)
{
    w->path = path;
    w->len = 0;
    w->failed = 0;
    w->buf = malloc(WRITER_CAPACITY);
    w->file = fopen(path, "wb");
    if (!w->file || !w->buf) {
        complain("cannot write %s: %s", path, w->file ? "out of memory" : strerror(errno));
        if (w->file)
            fclose(w->file);
        free(w->buf);
        w->file = NULL;
        w->buf = NULL;
        return -1;
    }
    return 0;
}

static void writer_flush(writer *w)
{
    if (w->len && !w->failed && fwrite(w->buf, 1, w->len, w->file) != w->len)
        w->failed = errno ? errno : EIO;
    w->len = 0;
}

/* Room for `need` more bytes (need <= WRITER_CAPACITY). */
static char *writer_room(writer *w, size_t need)
{
    if (w->len + need > WRITER_CAPACITY)
        writer_flush(w);
    return w->buf + w->len;
}

static void writer_bytes(writer *w, const char *p, size_t n)
{
    if (n > WRITER_CAPACITY / 2) {
        writer_flush(w);
        if (!w->failed && fwrite(p, 1, n, w->file) != n)
            w->failed = errno ? errno : EIO;
        return;
    }
    memcpy(writer_room(w, n), p, n);
    w->len += n;
}

/* Closes the file; returns 0 when every byte reached it, else reports and returns -1. */
static int writer_close(writer *w)
{
    writer_flush(w);
    if (fclose(w->file) != 0 && !w->failed)
        w->failed = errno ? errno : EIO;
    free(w->buf);
    if (w->failed) {
        complain("cannot write %s: %s", w->path, strerror(w->failed));
        return -1;
    }
    return 0;
}

static const char digit_pairs[201] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

/* Writes v in decimal at out; returns the end. Two digits per division. */
static char *format_unsigned(char *out, uint64_t v)
{
    char tmp[20];
    int i = 20;
    while (v >= 100) {
        unsigned r = (unsigned)(v % 100);
        v /= 100;
        i -= 2;
        memcpy(tmp + i, digit_pairs + 2 * r, 2);
    }
    if (v >= 10) {
        i -= 2;
        memcpy(tmp + i, digit_pairs + 2 * v, 2);
    } else {
        tmp[--i] = (char)('0' + v);
    }
    memcpy(out, tmp + i, (size_t)(20 - i));
    return out + (20 - i);
}

static char *concat(const char *a, const char *b)
{
    size_t na = strlen(a), nb = strlen(b);
    char *s = malloc(na + nb + 1);
    if (s) {
        memcpy(s, a, na);
        memcpy(s + na, b, nb + 1);
    }
    return s;
}

/* OUT.node: every input point with its input index and its coordinates' own text,
 * found by a second walk over the text parse_node accepted (tokenising is cheap; the
 * numbers are not converted again). */
static int write_node(const char *path, const input *in, const points *pts)
{
    writer w;
    if (writer_open(&w, path) != 0)
        return -1;
    char *o = writer_room(&w, LINE_MAX_BYTES);
    o = format_unsigned(o, (uint64_t)pts->n);
    memcpy(o, " 3 0 0\n", 7);
    w.len = (size_t)(o + 7 - w.buf);
    cursor c = {in->text, in->text + in->size, 1};
    const char *a, *b;
    next_line(&c);
    while (next_token(&c, &a, &b))   /* the header */
        ;
    for (int64_t i = 0; i < pts->n && !w.failed; i++) {
        next_line(&c);
        next_token(&c, &a, &b);      /* the index: renumbered, identical by validation */
        o = writer_room(&w, 24);
        o = format_unsigned(o, (uint64_t)(i + pts->base));
        w.len = (size_t)(o - w.buf);
        for (int k = 0; k < 3; k++) {
            next_token(&c, &a, &b);
            size_t len = (size_t)(b - a);
            if (len < 64) {
                o = writer_room(&w, len + 1);
                *o = ' ';
                memcpy(o + 1, a, len);
                w.len += len + 1;
            } else {
                writer_bytes(&w, " ", 1);
                writer_bytes(&w, a, len);
            }
        }
        while (next_token(&c, &a, &b))   /* attributes and marker */
            ;
        writer_bytes(&w, "\n", 1);
    }
    return writer_close(&w);
}

/* OUT.ele: every tet, in the input's numbering, as the core orients it. */
static int write_ele(const char *path, const fm_delaunay *d, int base)
{
    writer w;
    if (writer_open(&w, path) != 0)
        return -1;
    int64_t m = fm_delaunay_num_tets(d);
    char *o = writer_room(&w, LINE_MAX_BYTES);
    o = format_unsigned(o, (uint64_t)m);
    memcpy(o, " 4 0\n", 5);
    w.len = (size_t)(o + 5 - w.buf);
    for (int64_t t = 0; t < m; t++) {
        int32_t v[4];
        fm_delaunay_tet(d, t, v, NULL);
        o = writer_room(&w, LINE_MAX_BYTES);
        o = format_unsigned(o, (uint64_t)(t + base));
        for (int k = 0; k < 4; k++) {
            *o++ = ' ';
            o = format_unsigned(o, (uint64_t)((int64_t)v[k] + base));
        }
        *o++ = '\n';
        w.len = (size_t)(o - w.buf);
    }
    return writer_close(&w);
}

/* ------------------------------------------------------------------------------------
 * The program
 * ---------------------------------------------------------------------------------- */
static void print_report(const points *pts, const fm_delaunay *d, double total_seconds)
{
    fm_predicate_counts pc;
    struct rusage usage;
    double dt = fm_delaunay_seconds(d);
    memset(&pc, 0, sizeof pc);
    fm_delaunay_predicate_counts(d, &pc);
    memset(&usage, 0, sizeof usage);
    getrusage(RUSAGE_SELF, &usage);
    long long peak = (long long)usage.ru_maxrss * 1024;   /* Linux reports KiB */
    printf("points: %lld\n", (long long)pts->n);
    printf("duplicates: %lld\n", (long long)fm_delaunay_num_duplicates(d));
    printf("tets: %lld\n", (long long)fm_delaunay_num_tets(d));
    printf("delaunay seconds: %.6f\n", dt);
    printf("delaunay cpu seconds: %.6f\n", fm_delaunay_cpu_seconds(d));
    printf("total seconds: %.6f\n", total_seconds);
    printf("points/s (delaunay): %.0f\n", dt > 0 ? (double)pts->n / dt : 0.0);
    printf("points/s (total): %.0f\n", total_seconds > 0 ? (double)pts->n / total_seconds : 0.0);
    printf("peak RSS bytes: %lld (%.1f MiB)\n", peak, (double)peak / 1048576.0);
    printf("orient3d calls: %llu exact: %llu\n", (unsigned long long)pc.orient3d_calls,
           (unsigned long long)pc.orient3d_exact);
    printf("insphere calls: %llu exact: %llu\n", (unsigned long long)pc.insphere_calls,
           (unsigned long long)pc.insphere_exact);
    printf("other predicate calls: %llu exact: %llu\n", (unsigned long long)pc.other_calls,
           (unsigned long long)pc.other_exact);
    printf("perturbed: %llu\n", (unsigned long long)pc.perturbed);
}

int main(int argc, char **argv)
{
    double start = now_seconds();
    const char *args[2] = {NULL, NULL};
    int nargs = 0, have_seed = 0;
    uint64_t seed = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            fputs(usage_text, stdout);
            return 0;
        } else if (!strcmp(argv[i], "--seed") && i + 1 < argc) {
            char *end;
            errno = 0;
            unsigned long long s = strtoull(argv[++i], &end, 10);
            if (errno || *end || end == argv[i] || argv[i][0] == '-') {
                complain("--seed wants a non-negative integer, not '%s'", argv[i]);
                return EXIT_INPUT;
            }
            seed = (uint64_t)s;
            have_seed = 1;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            complain("unknown option '%s'", argv[i]);
            fputs(usage_text, stderr);
            return EXIT_INPUT;
        } else if (nargs < 2) {
            args[nargs++] = argv[i];
        } else {
            nargs++;
        }
    }
    if (nargs != 2) {
        fputs(usage_text, stderr);
        return EXIT_INPUT;
    }

    char *node_path = concat(args[1], ".node"), *ele_path = concat(args[1], ".ele");
    input in;
    points pts;
    int status = EXIT_CORE;
    fm_delaunay *d = NULL;
    memset(&pts, 0, sizeof pts);
    if (!node_path || !ele_path) {
        complain("out of memory");
        goto done;
    }
    if (read_file(args[0], &in) != 0)
        goto done;
    status = parse_node(&in, &pts);
    if (status != 0) {
        release_file(&in);
        goto done;
    }
    /* The output .node needs the input text; writing it now lets the text go before
     * the tetrahedralization needs the memory. */
    status = EXIT_CORE;
    int node_written = write_node(node_path, &in, &pts) == 0;
    release_file(&in);
    if (!node_written)
        goto done;

    fm_delaunay_options options;
    fm_delaunay_options_default(&options);
    if (have_seed)
        options.seed = seed;
    fm_error error;
    memset(&error, 0, sizeof error);
    error.vertex = -1;
    fm_status s = fm_delaunay_create(pts.xyz, pts.n, &options, &d, &error);
    big_free(pts.xyz, pts.xyz_bytes);
    pts.xyz = NULL;
    if (s != FM_OK) {
        complain("%s: %s: %s", args[0], fm_status_name(s), error.message);
        if (error.vertex >= 0 && error.vertex < pts.n)
            complain("%s: (the core's point %lld is the point with index %lld in %s)", args[0],
                     (long long)error.vertex, (long long)(error.vertex + pts.base), args[0]);
        remove(node_path);   /* no half result: the .node alone would look like a mesh */
        d = NULL;
        goto done;
    }
    if (write_ele(ele_path, d, pts.base) != 0) {
        remove(node_path);
        remove(ele_path);
        goto done;
    }
    print_report(&pts, d, now_seconds() - start);
    status = fflush(stdout) == 0 ? 0 : EXIT_CORE;
done:
    fm_delaunay_free(d);
    big_free(pts.xyz, pts.xyz_bytes);
    free(node_path);
    free(ele_path);
    return status;
}
