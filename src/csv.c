#include "csv.h"

#include "fnv.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    char key[64];
    char value[256];
    int  line;
} CsvMeta;

struct CsvReader {
    FILE *fp;
    char  path[ED_ERR_FILE];
    int   lineno;
    char  buf[CSV_MAX_LINE + 2];
    char  fields_buf[CSV_MAX_LINE + 2];
    char *fields[CSV_MAX_FIELDS];
    int   nfields;
    char  header_buf[CSV_MAX_LINE + 2];
    char *header[CSV_MAX_FIELDS];
    int   nheader;
    int   header_line;
    CsvMeta meta[CSV_MAX_META];
    int   nmeta;
};

/* Read one physical line into r->buf without the line end.
 * Returns 1, 0 at EOF, -1 on error (too long, NUL byte). */
static int read_line(CsvReader *r, EdError *err)
{
    size_t n = 0;
    int c;
    int any = 0;
    while ((c = fgetc(r->fp)) != EOF) {
        any = 1;
        if (c == '\n')
            break;
        if (c == '\0')
            return ed_fail(err, r->path, r->lineno + 1, "NUL byte in text file (binary data?)");
        if (n >= CSV_MAX_LINE) {
            return ed_fail(err, r->path, r->lineno + 1, "line longer than %d bytes", CSV_MAX_LINE);
        }
        r->buf[n++] = (char)c;
    }
    if (ferror(r->fp))
        return ed_fail(err, r->path, r->lineno + 1, "read error");
    if (!any)
        return 0;
    r->lineno++;
    if (n > 0 && r->buf[n - 1] == '\r')
        n--;
    r->buf[n] = '\0';
    /* strip a UTF-8 byte-order mark on the first line */
    if (r->lineno == 1 && (unsigned char)r->buf[0] == 0xEF && (unsigned char)r->buf[1] == 0xBB
        && (unsigned char)r->buf[2] == 0xBF)
        memmove(r->buf, r->buf + 3, n - 2);
    return 1;
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t'))
        s[--n] = '\0';
    return s;
}

static int is_blank(const char *s)
{
    for (; *s; s++)
        if (*s != ' ' && *s != '\t')
            return 0;
    return 1;
}

/* Record "# key = value" comments; other comments are ignored. */
static void keep_meta(CsvReader *r, const char *line)
{
    const char *p = line + 1;
    while (*p == ' ' || *p == '\t')
        p++;
    const char *eq = strchr(p, '=');
    if (!eq || r->nmeta >= CSV_MAX_META)
        return;
    char key[64];
    size_t kl = (size_t)(eq - p);
    if (kl == 0 || kl >= sizeof key)
        return;
    memcpy(key, p, kl);
    key[kl] = '\0';
    char *k = trim(key);
    for (const char *q = k; *q; q++)
        if (!(isalnum((unsigned char)*q) || *q == '_'))
            return; /* prose, not a key = value comment */
    char val[256];
    ed_strlcpy(val, eq + 1, sizeof val);
    CsvMeta *m = &r->meta[r->nmeta++];
    ed_strlcpy(m->key, k, sizeof m->key);
    ed_strlcpy(m->value, trim(val), sizeof m->value);
    m->line = r->lineno;
}

/* Split r->buf into dst_buf/dst fields. Returns the count or -1. */
static int split(CsvReader *r, char *dst_buf, char **dst, EdError *err)
{
    const char *s = r->buf;
    char *o = dst_buf;
    int n = 0;
    for (;;) {
        if (n >= CSV_MAX_FIELDS)
            return ed_fail(err, r->path, r->lineno, "more than %d fields", CSV_MAX_FIELDS);
        while (*s == ' ' || *s == '\t')
            s++;
        char *start = o;
        if (*s == '"') {
            s++;
            for (;;) {
                if (*s == '\0')
                    return ed_fail(err, r->path, r->lineno, "unterminated quoted field");
                if (*s == '"') {
                    if (s[1] == '"') {
                        *o++ = '"';
                        s += 2;
                        continue;
                    }
                    s++;
                    break;
                }
                *o++ = *s++;
            }
            while (*s == ' ' || *s == '\t')
                s++;
            if (*s != ',' && *s != '\0')
                return ed_fail(err, r->path, r->lineno, "text after a closing quote");
            *o++ = '\0';
            dst[n++] = start;
        } else {
            while (*s != ',' && *s != '\0')
                *o++ = *s++;
            *o++ = '\0';
            dst[n++] = trim(start);
        }
        if (*s == ',') {
            s++;
            continue;
        }
        break;
    }
    return n;
}

/* Next non-blank, non-comment line split into fields. 1 / 0 EOF / -1. */
static int next_record(CsvReader *r, char *dst_buf, char **dst, int *count, EdError *err)
{
    for (;;) {
        int rc = read_line(r, err);
        if (rc <= 0)
            return rc;
        const char *p = r->buf;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '#') {
            keep_meta(r, p);
            continue;
        }
        if (is_blank(r->buf))
            continue;
        int n = split(r, dst_buf, dst, err);
        if (n < 0)
            return -1;
        *count = n;
        return 1;
    }
}

CsvReader *csv_open(const char *path, EdError *err)
{
    CsvReader *r = calloc(1, sizeof *r);
    if (!r) {
        ed_fail(err, path, 0, "out of memory");
        return NULL;
    }
    ed_strlcpy(r->path, path, sizeof r->path);
    r->fp = ed_open_regular(path, err);
    if (!r->fp) {
        free(r);
        return NULL;
    }
    int rc = next_record(r, r->header_buf, r->header, &r->nheader, err);
    if (rc == 0)
        ed_fail(err, path, r->lineno > 0 ? r->lineno : 1, "empty file: no header row");
    if (rc <= 0) {
        csv_close(r);
        return NULL;
    }
    r->header_line = r->lineno;
    for (int i = 0; i < r->nheader; i++) {
        if (r->header[i][0] == '\0') {
            ed_fail(err, path, r->lineno, "empty column name in header (column %d)", i + 1);
            csv_close(r);
            return NULL;
        }
        for (int j = 0; j < i; j++)
            if (strcmp(r->header[i], r->header[j]) == 0) {
                ed_fail(err, path, r->lineno, "column '%s' appears twice in the header", r->header[i]);
                csv_close(r);
                return NULL;
            }
    }
    return r;
}

void csv_close(CsvReader *r)
{
    if (!r)
        return;
    if (r->fp)
        fclose(r->fp);
    free(r);
}

int csv_col(const CsvReader *r, const char *name)
{
    for (int i = 0; i < r->nheader; i++)
        if (strcmp(r->header[i], name) == 0)
            return i;
    return -1;
}

int csv_require(const CsvReader *r, const char *const *names, int *idx, int n, EdError *err)
{
    for (int i = 0; i < n; i++) {
        idx[i] = csv_col(r, names[i]);
        if (idx[i] < 0)
            return ed_fail(err, r->path, r->header_line, "missing column '%s' in the header", names[i]);
    }
    return 0;
}

int csv_next(CsvReader *r, EdError *err)
{
    int rc = next_record(r, r->fields_buf, r->fields, &r->nfields, err);
    if (rc <= 0)
        return rc;
    if (r->nfields != r->nheader)
        return ed_fail(err, r->path, r->lineno, "expected %d fields as in the header, found %d",
                       r->nheader, r->nfields);
    return 1;
}

const char *csv_field(const CsvReader *r, int idx)
{
    if (idx < 0 || idx >= r->nfields)
        return "";
    return r->fields[idx];
}

int csv_parse_double(const char *s, double *out)
{
    if (!s || !*s)
        return -1;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v))
        return -1;
    /* reject hex floats, "inf", "nan" spelled out: strtod accepts them */
    for (const char *p = s; *p; p++)
        if (!(isdigit((unsigned char)*p) || *p == '.' || *p == '-' || *p == '+' || *p == 'e' || *p == 'E'))
            return -1;
    *out = v;
    return 0;
}

int csv_number(const CsvReader *r, int idx, double *out, EdError *err)
{
    const char *s = csv_field(r, idx);
    if (csv_parse_double(s, out) < 0) {
        if (*s == '\0')
            return ed_fail(err, r->path, r->lineno, "column '%s' is empty", r->header[idx]);
        return ed_fail(err, r->path, r->lineno, "column '%s' is not a number: '%.40s'", r->header[idx], s);
    }
    return 0;
}

int csv_line(const CsvReader *r) { return r->lineno; }

const char *csv_path(const CsvReader *r) { return r->path; }

const char *csv_meta(const CsvReader *r, const char *key)
{
    for (int i = r->nmeta - 1; i >= 0; i--)
        if (strcmp(r->meta[i].key, key) == 0)
            return r->meta[i].value;
    return NULL;
}

int csv_meta_line(const CsvReader *r, const char *key)
{
    for (int i = r->nmeta - 1; i >= 0; i--)
        if (strcmp(r->meta[i].key, key) == 0)
            return r->meta[i].line;
    return 0;
}

int csv_read_with(const char *path, CsvRowsFn rows, void *ctx, EdError *err)
{
    CsvReader *r = csv_open(path, err);
    if (!r)
        return -1;
    int rc = rows(ctx, r, path, err);
    csv_close(r);
    return rc;
}

int csv_meta_copy(const CsvReader *r, const char *key, char *dst, size_t n)
{
    const char *v = csv_meta(r, key);
    if (!v)
        return 0;
    ed_strlcpy(dst, v, n);
    return csv_meta_line(r, key);
}

/* "N<%.17g>" for a number, "T<text>" else, then the unit separator */
static unsigned long long fold_cell(unsigned long long h, const char *s)
{
    char buf[40];
    double v;
    if (csv_parse_double(s, &v) == 0) {
        int n = snprintf(buf, sizeof buf, "N%.17g", v == 0 ? 0.0 : v); /* -0 is 0 */
        h = ed_fnv1a(h, buf, (size_t)n);
    } else {
        h = ed_fnv1a(h, "T", 1);
        h = ed_fnv1a(h, s, strlen(s));
    }
    return ed_fnv1a(h, "\x1f", 1);
}

int csv_hash_canonical(const char *path, const char *const *cols, int ncols, unsigned long long *h, EdError *err)
{
    if (ncols > CSV_MAX_FIELDS)
        return ed_fail(err, path, 0, "internal: %d columns to hash", ncols);
    CsvReader *r = csv_open(path, err);
    if (!r)
        return -1;
    int idx[CSV_MAX_FIELDS], rc;
    if (csv_require(r, cols, idx, ncols, err) < 0) {
        csv_close(r);
        return -1;
    }
    for (int i = 0; i < ncols; i++)
        *h = fold_cell(*h, cols[i]);
    *h = ed_fnv1a(*h, "\x1e", 1);
    while ((rc = csv_next(r, err)) == 1) {
        for (int i = 0; i < ncols; i++)
            *h = fold_cell(*h, csv_field(r, idx[i]));
        *h = ed_fnv1a(*h, "\x1e", 1);
    }
    csv_close(r);
    return rc < 0 ? -1 : 0;
}
