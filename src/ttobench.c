/* ttobench.c — the TTOBench reader: track files and journeys, checked (see ttobench.h). */
#include "ttobench.h"

#include "jsonutil.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define TTO_MAX_BYTES (64L << 20) /* a track file larger than this is refused */
#define TTO_MAX_ROWS  1000000
#define TTO_MAX_M     1.0e7       /* 10 000 km, the line loader's bound */
#define TTO_MAX_GRADIENT 100.0    /* ‰, the line loader's bound */
#define TTO_MIN_RADIUS 50.0       /* m, the line loader's bound */
#define TTO_STRAIGHT_K 1e-5       /* 1/m: a clothoid piece flatter than R 100 km is taken as straight */

/* ---------------------------------------------------------------- reading */

static char *slurp(const char *path, size_t *len, EdError *err);

typedef struct JCtx { const char *file; EdError *err; const char *text; size_t len; } JCtx;

/* ---- where a JSON path's value is in the text (cJSON keeps no positions) ---- */

static const char *jws(const char *p, const char *e)
{
    while (p < e && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r'))
        p++;
    return p;
}

/* past the string at p (at its '"'), or NULL */
static const char *jpast_string(const char *p, const char *e)
{
    for (p++; p < e && *p != '"'; p++)
        if (*p == '\\')
            p++;
    return p < e ? p + 1 : NULL;
}

/* past the value at p, or NULL */
static const char *jpast(const char *p, const char *e, int depth)
{
    p = jws(p, e);
    if (p >= e || depth > 256)
        return NULL;
    if (*p == '"')
        return jpast_string(p, e);
    if (*p != '{' && *p != '[') {
        while (p < e && !strchr(",]} \t\r\n", *p))
            p++;
        return p;
    }
    char close = *p == '{' ? '}' : ']';
    p = jws(p + 1, e);
    if (p < e && *p == close)
        return p + 1;
    for (;;) {
        if (close == '}') {
            p = jws(p, e);
            if (p >= e || *p != '"' || !(p = jpast_string(p, e)) || (p = jws(p, e)) >= e || *p != ':')
                return NULL;
            p++;
        }
        if (!(p = jpast(p, e, depth + 1)) || (p = jws(p, e)) >= e)
            return NULL;
        if (*p == close)
            return p + 1;
        if (*p++ != ',')
            return NULL;
    }
}

/* The line of the value at path ("speed limits.values[1][0]": keys, then [index]es) in the
 * text; as far as the path is found (a missing key: its object's line); 0 when not JSON. */
static int jline(const char *text, size_t len, const char *path)
{
    const char *e = text + len, *p = jws(text, e), *q = path;
    while (p < e && *q) {
        if (*q == '.')
            q++;
        if (*q == '[') {
            char *end;
            long k = strtol(q + 1, &end, 10);
            if (*end != ']' || *p != '[')
                break;
            const char *v = p + 1;
            for (long i = 0; v && i < k; i++)
                if ((v = jpast(v, e, 0)) && (v = jws(v, e)) < e && *v == ',')
                    v++;
                else
                    v = NULL;
            if (!v)
                break;
            p = jws(v, e);
            q = end + 1;
            continue;
        }
        size_t n = strcspn(q, ".[");
        if (*p != '{')
            break;
        const char *v = NULL, *m = jws(p + 1, e);
        while (m < e && *m == '"') {
            const char *ks = m + 1, *ke = jpast_string(m, e);
            if (!ke || (m = jws(ke, e)) >= e || *m != ':')
                break;
            m = jws(m + 1, e);
            if ((size_t)(ke - 1 - ks) == n && memcmp(ks, q, n) == 0) {
                v = m;
                break;
            }
            if (!(m = jpast(m, e, 0)) || (m = jws(m, e)) >= e || *m != ',')
                break;
            m = jws(m + 1, e);
        }
        if (!v)
            break;
        p = v;
        q += n;
    }
    if (p >= e)
        return 0;
    int line = 1;
    for (const char *r = text; r < p; r++)
        line += *r == '\n';
    return line;
}

/* "FILE:LINE: path: message" (LINE where the path's value starts; "FILE: path: message" without
 * the text): the whole text in msg, file empty (ed_format prints msg alone). */
__attribute__((format(printf, 3, 4))) static int jfail(JCtx *c, const char *path, const char *fmt, ...)
{
    char m[ED_ERR_MSG];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    int line = c->text ? jline(c->text, c->len, strcmp(path, "top level") ? path : "") : 0;
    if (line > 0)
        return ed_fail(c->err, "", 0, "%s:%d: %s: %s", c->file, line, path, m);
    return ed_fail(c->err, "", 0, "%s: %s: %s", c->file, path, m);
}

int tto_json_line(const char *path, const char *json_path)
{
    EdError e;
    size_t len;
    char *text = slurp(path, &len, &e);
    int line = text ? jline(text, len, json_path) : 0;
    free(text);
    return line;
}

static const char *jtype(const cJSON *j)
{
    if (!j)
        return "nothing";
    if (cJSON_IsNumber(j))
        return "a number";
    if (cJSON_IsString(j))
        return "a string";
    if (cJSON_IsArray(j))
        return "an array";
    if (cJSON_IsObject(j))
        return "an object";
    if (cJSON_IsBool(j))
        return cJSON_IsTrue(j) ? "true" : "false";
    return "null";
}

/* obj is an object whose keys are each given once and, with strict, all in allowed[]. */
static int check_keys(JCtx *c, const cJSON *obj, const char *path, const char *const *allowed, int n, int strict)
{
    if (!cJSON_IsObject(obj))
        return jfail(c, path, "expected an object, found %s", jtype(obj));
    for (const cJSON *a = obj->child; a; a = a->next) {
        char p[256];
        ed_sfmt(p, sizeof p, "%s%s%s", path, *path ? "." : "", a->string);
        for (const cJSON *b = obj->child; b != a; b = b->next)
            if (strcmp(a->string, b->string) == 0)
                return jfail(c, p, "given twice");
        int known = 0;
        for (int i = 0; i < n; i++)
            known |= strcmp(a->string, allowed[i]) == 0;
        if (strict && !known) {
            char list[256] = "";
            for (int i = 0; i < n; i++)
                ed_sfmt(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? ", " : "", allowed[i]);
            return jfail(c, p, "unknown field (expected %s)", list);
        }
    }
    return 0;
}

static const cJSON *need(JCtx *c, const cJSON *obj, const char *path, const char *key)
{
    const cJSON *j = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!j) {
        char p[256];
        ed_sfmt(p, sizeof p, "%s%s%s", path, *path ? "." : "", key);
        jfail(c, p, "missing (required)");
    }
    return j;
}

static int jnumber(JCtx *c, const cJSON *j, const char *path, double *out)
{
    if (!cJSON_IsNumber(j))
        return jfail(c, path, "expected a number, found %s", jtype(j));
    if (!isfinite(j->valuedouble))
        return jfail(c, path, "not a finite number");
    *out = j->valuedouble;
    return 0;
}

static int jstring(JCtx *c, const cJSON *j, const char *path, char *out, size_t n)
{
    if (!cJSON_IsString(j))
        return jfail(c, path, "expected a string, found %s", jtype(j));
    if (strlen(j->valuestring) >= n)
        return jfail(c, path, "longer than %zu characters", n - 1);
    ed_strlcpy(out, j->valuestring, n);
    return 0;
}

typedef struct Unit { const char *name; double factor; } Unit;
static const Unit U_LENGTH[] = {{"m", 1}, {"km", 1000}, {NULL, 0}};
static const Unit U_SPEED[] = {{"km/h", 1}, {"m/s", 3.6}, {NULL, 0}};
static const Unit U_SLOPE[] = {{"permil", 1}, {NULL, 0}};
static const Unit U_AREA[] = {{"m^2", 1}, {NULL, 0}};

static int junit(JCtx *c, const cJSON *j, const char *path, const char *what, const Unit *u, double *factor)
{
    if (!cJSON_IsString(j))
        return jfail(c, path, "expected a unit (a string), found %s", jtype(j));
    char list[64] = "";
    for (int i = 0; u[i].name; i++) {
        if (strcmp(j->valuestring, u[i].name) == 0) {
            *factor = u[i].factor;
            return 0;
        }
        ed_sfmt(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? " or " : "", u[i].name);
    }
    return jfail(c, path, "'%.20s' is not a unit of %s (expected %s)", j->valuestring, what, list);
}

/* A TTOBench section list: {"units": {col: unit, …}, "values": [[…], …]} read into rows of ncol
 * doubles, each column scaled by its unit.  Column 0 is a position: from 0 (when first_at_0),
 * strictly increasing, before the track's end (when before_end).  Columns with inf_ok[k] take
 * the string "infinity" (or "-infinity"), read as INFINITY. */
typedef struct Sections {
    const char        *name;
    const char *const *cols;   /* the units object's keys, in the values' order */
    const Unit *const *units;
    const char *const *what;   /* what each unit measures (for the message) */
    int                ncol, first_at_0, before_end;
    const int         *inf_ok;
} Sections;

static int read_sections(JCtx *c, const cJSON *sec, const Sections *s, double length_m, double **rows, int *nrows)
{
    static const char *const keys[] = {"units", "values"};
    *rows = NULL;
    *nrows = 0;
    if (check_keys(c, sec, s->name, keys, 2, 1) < 0)
        return -1;
    char p[256], q[256];
    ed_sfmt(p, sizeof p, "%s.units", s->name);
    const cJSON *units = need(c, sec, s->name, "units");
    if (!units || check_keys(c, units, p, s->cols, s->ncol, 1) < 0)
        return -1;
    double factor[4];
    for (int k = 0; k < s->ncol; k++) {
        const cJSON *u = need(c, units, p, s->cols[k]);
        ed_sfmt(q, sizeof q, "%s.%s", p, s->cols[k]);
        if (!u || junit(c, u, q, s->what[k], s->units[k], &factor[k]) < 0)
            return -1;
    }
    ed_sfmt(p, sizeof p, "%s.values", s->name);
    const cJSON *vals = need(c, sec, s->name, "values");
    if (!vals)
        return -1;
    if (!cJSON_IsArray(vals))
        return jfail(c, p, "expected an array, found %s", jtype(vals));
    int n = cJSON_GetArraySize(vals);
    if (n == 0)
        return jfail(c, p, "empty: at least one entry%s is needed", s->first_at_0 ? " at position 0" : "");
    if (n > TTO_MAX_ROWS)
        return jfail(c, p, "more than %d entries", TTO_MAX_ROWS);
    double *r = malloc((size_t)n * (size_t)s->ncol * sizeof *r);
    if (!r)
        return jfail(c, p, "out of memory");
    int i = 0;
    for (const cJSON *row = vals->child; row; row = row->next, i++) {
        ed_sfmt(q, sizeof q, "%s[%d]", p, i);
        if (!cJSON_IsArray(row) || cJSON_GetArraySize(row) != s->ncol) {
            char cols[128] = "";
            for (int k = 0; k < s->ncol; k++)
                ed_sfmt(cols + strlen(cols), sizeof cols - strlen(cols), "%s%s", k ? ", " : "", s->cols[k]);
            if (cJSON_IsArray(row))
                jfail(c, q, "expected [%s], found %d values", cols, cJSON_GetArraySize(row));
            else
                jfail(c, q, "expected [%s], found %s", cols, jtype(row));
            goto fail;
        }
        int k = 0;
        for (const cJSON *v = row->child; v; v = v->next, k++) {
            char pk[272];
            ed_sfmt(pk, sizeof pk, "%s[%d]", q, k);
            double x;
            if (s->inf_ok && s->inf_ok[k] && cJSON_IsString(v)) {
                if (strcasecmp(v->valuestring, "infinity") != 0 && strcasecmp(v->valuestring, "-infinity") != 0) {
                    jfail(c, pk, "expected a number or \"infinity\", found '%.20s'", v->valuestring);
                    goto fail;
                }
                x = INFINITY;
            } else if (jnumber(c, v, pk, &x) < 0) {
                goto fail;
            } else {
                x *= factor[k];
            }
            r[i * s->ncol + k] = x;
        }
        double pos = r[i * s->ncol];
        char pk[272];
        ed_sfmt(pk, sizeof pk, "%s[0]", q);
        if (pos < 0) {
            jfail(c, pk, "position %g m is negative", pos);
            goto fail;
        }
        if (i == 0 && s->first_at_0 && pos != 0) {
            jfail(c, pk, "the first entry must be at position 0, not %g m", pos);
            goto fail;
        }
        if (i > 0 && pos <= r[(i - 1) * s->ncol]) {
            jfail(c, pk, "%g m is not after the previous position (%g m)", pos, r[(i - 1) * s->ncol]);
            goto fail;
        }
        if (s->before_end && i > 0 && pos >= length_m) {
            jfail(c, pk, "%g m is not before the end of the track (the last stop, %g m)", pos, length_m);
            goto fail;
        }
    }
    *rows = r;
    *nrows = n;
    return 0;
fail:
    free(r);
    return -1;
}

/* read_sections, then an array of n elements of size bytes for the caller to fill from rows:
 * the array, or NULL with c's error (rows freed). */
static void *read_into(JCtx *c, const cJSON *node, const Sections *s, double L, double **rows, int *n, size_t size)
{
    if (read_sections(c, node, s, L, rows, n) < 0)
        return NULL;
    void *a = malloc(*n > 0 ? (size_t)*n * size : 1);
    if (!a) {
        free(*rows);
        jfail(c, s->name, "out of memory");
    }
    return a;
}

void tto_free(TtoTrack *t)
{
    if (!t)
        return;
    ED_FREE_ALL(t->stops_m, t->limits, t->gradients, t->curves, t->tunnels);
    memset(t, 0, sizeof *t);
}

/* The whole file into a NUL-terminated buffer; NUL bytes and oversize refused. */
static char *slurp(const char *path, size_t *len, EdError *err)
{
    FILE *f = ed_open_regular(path, err);
    if (!f)
        return NULL;
    size_t cap = 65536, n = 0;
    char *b = malloc(cap + 1);
    while (b) {
        size_t k = fread(b + n, 1, cap - n, f);
        n += k;
        if (n < cap)
            break;
        if (cap >= (size_t)TTO_MAX_BYTES) {
            ed_fail(err, path, 0, "larger than %ld MB: not a track file", TTO_MAX_BYTES >> 20);
            free(b);
            fclose(f);
            return NULL;
        }
        char *nb = realloc(b, 2 * cap + 1);
        if (!nb) {
            free(b);
            b = NULL;
            break;
        }
        b = nb;
        cap *= 2;
    }
    int bad = ferror(f);
    fclose(f);
    if (!b || bad) {
        free(b);
        ed_fail(err, path, 0, b ? "cannot read" : "out of memory");
        return NULL;
    }
    b[n] = '\0';
    const char *z = memchr(b, '\0', n);
    if (z) {
        int line = 1;
        for (const char *q = b; q < z; q++)
            line += *q == '\n';
        ed_fail(err, path, line, "NUL byte in text file (binary data?)");
        free(b);
        return NULL;
    }
    *len = n;
    return b;
}

static int read_metadata(JCtx *c, const cJSON *md, TtoTrack *t)
{
    static const char *const keys[] = {"id", "library version", "description", "created by", "license"};
    if (check_keys(c, md, "metadata", keys, 5, 0) < 0) /* other keys: kept out, harmless */
        return -1;
    const cJSON *id = need(c, md, "metadata", "id"), *ver = need(c, md, "metadata", "library version");
    if (!id || jstring(c, id, "metadata.id", t->id, sizeof t->id) < 0)
        return -1;
    if (!*t->id)
        return jfail(c, "metadata.id", "empty");
    for (const char *q = t->id; *q; q++)
        if (!((*q >= 'a' && *q <= 'z') || (*q >= 'A' && *q <= 'Z') || (*q >= '0' && *q <= '9') || *q == '_'))
            return jfail(c, "metadata.id", "'%.40s' has a character other than letters, digits and '_'", t->id);
    if (!ver || jstring(c, ver, "metadata.library version", t->version, sizeof t->version) < 0)
        return -1;
    static const struct { const char *key; size_t off, n; } opt[] = {
        {"description", offsetof(TtoTrack, description), sizeof ((TtoTrack *)0)->description},
        {"created by", offsetof(TtoTrack, created_by), sizeof ((TtoTrack *)0)->created_by},
        {"license", offsetof(TtoTrack, license), sizeof ((TtoTrack *)0)->license},
    };
    for (size_t i = 0; i < sizeof opt / sizeof opt[0]; i++) {
        const cJSON *j = cJSON_GetObjectItemCaseSensitive(md, opt[i].key);
        char p[64];
        ed_sfmt(p, sizeof p, "metadata.%s", opt[i].key);
        if (j && jstring(c, j, p, (char *)t + opt[i].off, opt[i].n) < 0)
            return -1;
    }
    for (char *q = t->description; *q; q++) /* one line in the README */
        if ((unsigned char)*q < 0x20)
            *q = ' ';
    for (char *q = t->created_by; *q; q++)
        if ((unsigned char)*q < 0x20)
            *q = ' ';
    return 0;
}

static int read_stops(JCtx *c, const cJSON *st, TtoTrack *t)
{
    static const char *const keys[] = {"unit", "values"};
    if (check_keys(c, st, "stops", keys, 2, 1) < 0)
        return -1;
    const cJSON *u = need(c, st, "stops", "unit"), *v = need(c, st, "stops", "values");
    double f;
    if (!u || junit(c, u, "stops.unit", "length", U_LENGTH, &f) < 0 || !v)
        return -1;
    if (!cJSON_IsArray(v))
        return jfail(c, "stops.values", "expected an array, found %s", jtype(v));
    int n = cJSON_GetArraySize(v);
    if (n < 2)
        return jfail(c, "stops.values", "%d stop%s: at least the origin (0) and the terminus are needed", n,
                     n == 1 ? "" : "s");
    if (n > TTO_MAX_ROWS)
        return jfail(c, "stops.values", "more than %d entries", TTO_MAX_ROWS);
    t->stops_m = malloc((size_t)n * sizeof *t->stops_m);
    if (!t->stops_m)
        return jfail(c, "stops.values", "out of memory");
    int i = 0;
    for (const cJSON *x = v->child; x; x = x->next, i++) {
        char p[64];
        ed_sfmt(p, sizeof p, "stops.values[%d]", i);
        double m;
        if (jnumber(c, x, p, &m) < 0)
            return -1;
        m *= f;
        if (i == 0 && m != 0)
            return jfail(c, p, "the first stop (the origin) must be at 0, not %g m", m);
        if (i > 0 && m <= t->stops_m[i - 1])
            return jfail(c, p, "%g m is not after the previous stop (%g m)", m, t->stops_m[i - 1]);
        if (m > TTO_MAX_M)
            return jfail(c, p, "%g m: a track longer than %g km", m, TTO_MAX_M / 1000);
        t->stops_m[i] = m;
    }
    t->nstops = n;
    return 0;
}

/* Phase 1: text (len bytes, NUL-terminated) parsed as JSON; NULL with err naming the line (and
 * the text near where cJSON stopped) when it is not. */
static cJSON *parse_json(const char *path, const char *text, size_t len, EdError *err)
{
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(text, len + 1, &end, 1) /* the NUL counted: cJSON asks for it */;
    if (root)
        return root;
    const char *at = end ? end : cJSON_GetErrorPtr();
    if (!at || at < text || at > text + len)
        at = text + len;
    int line = 1;
    for (const char *q = text; q < at; q++)
        line += *q == '\n';
    char near[24];
    size_t k = 0;
    for (const char *q = at; *q && *q != '\n' && k < 20; q++)
        near[k++] = *q;
    near[k] = '\0';
    if (len == 0 || strspn(text, " \t\r\n") == len)
        ed_fail(err, path, line, "empty file: not a TTOBench track (JSON)");
    else if (k)
        ed_fail(err, path, line, "not valid JSON near '%s'", near);
    else
        ed_fail(err, path, line, "not valid JSON: the text ends too early");
    return NULL;
}

/* The first phase of every reader: path's text read and parsed, c made for it: the JSON, or
 * NULL (nothing kept) with err: what NULL, parse_json's line and text; else "not valid JSON:
 * not a TTOBench <what>".  json_close frees both. */
static cJSON *json_open(JCtx *c, const char *path, const char *what, EdError *err)
{
    size_t len;
    char *text = slurp(path, &len, err);
    if (!text)
        return NULL;
    cJSON *root = what ? cJSON_ParseWithLength(text, len) : parse_json(path, text, len, err);
    if (!root) {
        free(text);
        if (what)
            ed_fail(err, path, 0, "not valid JSON: not a TTOBench %s", what);
        return NULL;
    }
    *c = (JCtx){path, err, text, len};
    return root;
}

static void json_close(JCtx *c, cJSON *root)
{
    cJSON_Delete(root);
    free((char *)c->text);
}

/* The altitude at the origin (optional): {"unit", "value"}, -500 … 9000 m.  0 or -1. */
static int read_altitude(JCtx *c, const cJSON *root, TtoTrack *t)
{
    const cJSON *alt = cJSON_GetObjectItemCaseSensitive(root, "altitude");
    if (!alt)
        return 0;
    static const char *const keys[] = {"unit", "value"};
    double f;
    const cJSON *u, *v;
    if (check_keys(c, alt, "altitude", keys, 2, 1) < 0 || !(u = need(c, alt, "altitude", "unit"))
        || junit(c, u, "altitude.unit", "length", U_LENGTH, &f) < 0 || !(v = need(c, alt, "altitude", "value"))
        || jnumber(c, v, "altitude.value", &t->altitude_m) < 0)
        return -1;
    t->altitude_m *= f;
    if (t->altitude_m < -500 || t->altitude_m > 9000)
        return jfail(c, "altitude.value", "%g m is not plausible (-500 … 9000 m)", t->altitude_m);
    t->has_altitude = 1;
    return 0;
}

/* Each section's rows, once read (read_track_sections): into track t as array a of n elements
 * (the caller's to free on failure, through tto_free), each row checked.  0 or -1 with c's
 * error; rows stay the caller's. */
typedef int (*RowsFill)(JCtx *c, TtoTrack *t, void *a, const double *rows, int n, double L);

/* The speed limits (required) over the track's L m: [position, velocity], above 0 and at most
 * 500 km/h. */
static int fill_limits(JCtx *c, TtoTrack *t, void *a, const double *rows, int n, double L)
{
    (void)L;
    t->limits = a;
    t->nlimits = n;
    for (int i = 0; i < n; i++) {
        t->limits[i] = (TtoPair){rows[2 * i], rows[2 * i + 1]};
        if (!(rows[2 * i + 1] > 0 && rows[2 * i + 1] <= 500)) {
            char p[64];
            ed_sfmt(p, sizeof p, "speed limits.values[%d][1]", i);
            return jfail(c, p, "%g km/h must be above 0 and at most 500 km/h", t->limits[i].value);
        }
    }
    return 0;
}

/* The gradients (optional: level): [position, slope], no steeper than TTO_MAX_GRADIENT, the
 * altitude they make from the origin's within -500 … 9000 m, fewer than the profile's rows. */
static int fill_gradients(JCtx *c, TtoTrack *t, void *a, const double *rows, int n, double L)
{
    t->gradients = a;
    t->ngradients = n;
    if (n >= LINE_MAX_ROWS) /* profile.csv: a row more than the gradients */
        return jfail(c, "gradients.values", "%d entries: the line's profile takes at most %d gradients", n,
                     LINE_MAX_ROWS - 1);
    double alt = t->altitude_m;
    for (int i = 0; i < n; i++) {
        t->gradients[i] = (TtoPair){rows[2 * i], rows[2 * i + 1]};
        char p[64];
        ed_sfmt(p, sizeof p, "gradients.values[%d][1]", i);
        if (fabs(rows[2 * i + 1]) > TTO_MAX_GRADIENT)
            return jfail(c, p, "%g ‰ is steeper than %g ‰", t->gradients[i].value, TTO_MAX_GRADIENT);
        double to = i + 1 < n ? rows[2 * (i + 1)] : L;
        alt += rows[2 * i + 1] * (to - rows[2 * i]) / 1000.0;
        if (alt < -500 || alt > 9000)
            return jfail(c, p,
                         "the altitude reaches %.1f m at %g m (from the altitude and the gradients), outside -500 … "
                         "9000 m",
                         alt, to);
    }
    return 0;
}

/* The curvatures (optional: straight): [position, radius at start, radius at end], "infinity" a
 * straight (0), no radius 0 nor below TTO_MIN_RADIUS. */
static int fill_curvatures(JCtx *c, TtoTrack *t, void *a, const double *rows, int n, double L)
{
    (void)L;
    t->curves = a;
    t->ncurves = n;
    for (int i = 0; i < n; i++) {
        double r[2] = {rows[3 * i + 1], rows[3 * i + 2]};
        for (int k = 0; k < 2; k++) {
            char p[64];
            ed_sfmt(p, sizeof p, "curvatures.values[%d][%d]", i, k + 1);
            if (isinf(r[k]))
                r[k] = 0;
            else if (r[k] == 0)
                return jfail(c, p, "radius 0 m: a straight is \"infinity\"");
            else if (fabs(r[k]) < TTO_MIN_RADIUS)
                return jfail(c, p, "radius %g m is below %g m, not a running line", r[k], TTO_MIN_RADIUS);
        }
        t->curves[i] = (TtoCurve){rows[3 * i], r[0], r[1]};
    }
    return 0;
}

/* The tunnels (optional; TTOBench v1.4): [position, length, cross section], each inside the
 * track, after the previous one, its length and cross section above 0. */
static int fill_tunnels(JCtx *c, TtoTrack *t, void *a, const double *rows, int n, double L)
{
    t->tunnels = a;
    t->ntunnels = n;
    for (int i = 0; i < n; i++) {
        TtoTunnel tn = {rows[3 * i], rows[3 * i + 1], rows[3 * i + 2]};
        char p[64];
        ed_sfmt(p, sizeof p, "tunnels.values[%d]", i);
        const char *why = NULL;
        char buf[160];
        if (!(tn.length_m > 0))
            why = "the length must be above 0";
        else if (tn.from_m + tn.length_m > L + 1e-3)
            why = (ed_sfmt(buf, sizeof buf, "the tunnel ends at %g m, beyond the end of the track (%g m)",
                            tn.from_m + tn.length_m, L), buf);
        else if (i > 0 && tn.from_m < t->tunnels[i - 1].from_m + t->tunnels[i - 1].length_m)
            why = (ed_sfmt(buf, sizeof buf, "the tunnel at %g m starts inside the previous one (to %g m)",
                            tn.from_m, t->tunnels[i - 1].from_m + t->tunnels[i - 1].length_m), buf);
        else if (!(tn.section_m2 > 0))
            why = "the cross section must be above 0";
        if (why)
            return jfail(c, p, "%s", why);
        t->tunnels[i] = tn;
    }
    return 0;
}

/* The track's section lists, in the order read (and checked): each its columns (Sections),
 * whether the file must have it, the size of the element its rows become, and its filler. */
static const int inf_radius[] = {0, 1, 1};
static const struct {
    Sections s;
    int      required;
    size_t   size;
    RowsFill fill;
} track_sections[] = {
    {{"speed limits", (const char *const[]){"position", "velocity"}, (const Unit *const[]){U_LENGTH, U_SPEED},
      (const char *const[]){"length", "speed"}, 2, 1, 1, NULL},
     1, sizeof(TtoPair), fill_limits},
    {{"gradients", (const char *const[]){"position", "slope"}, (const Unit *const[]){U_LENGTH, U_SLOPE},
      (const char *const[]){"length", "slope"}, 2, 1, 1, NULL},
     0, sizeof(TtoPair), fill_gradients},
    {{"curvatures", (const char *const[]){"position", "radius at start", "radius at end"},
      (const Unit *const[]){U_LENGTH, U_LENGTH, U_LENGTH}, (const char *const[]){"length", "length", "length"}, 3, 1,
      1, inf_radius},
     0, sizeof(TtoCurve), fill_curvatures},
    {{"tunnels", (const char *const[]){"position", "length", "cross section"},
      (const Unit *const[]){U_LENGTH, U_LENGTH, U_AREA}, (const char *const[]){"length", "length", "area"}, 3, 0, 0,
      NULL},
     0, sizeof(TtoTunnel), fill_tunnels},
};

/* Every section list of track_sections from root, over the track's L m: a required one absent
 * an error, an optional one absent left empty.  0 or -1. */
static int read_track_sections(JCtx *c, const cJSON *root, TtoTrack *t, double L)
{
    for (size_t k = 0; k < sizeof track_sections / sizeof track_sections[0]; k++) {
        const Sections *s = &track_sections[k].s;
        const cJSON *node = track_sections[k].required ? need(c, root, "", s->name)
                                                       : cJSON_GetObjectItemCaseSensitive(root, s->name);
        if (!node && track_sections[k].required)
            return -1;
        if (!node)
            continue;
        double *rows;
        int n;
        void *a = read_into(c, node, s, L, &rows, &n, track_sections[k].size);
        if (!a)
            return -1;
        int rc = track_sections[k].fill(c, t, a, rows, n, L);
        free(rows);
        if (rc < 0)
            return -1;
    }
    return 0;
}

int tto_read(TtoTrack *t, const char *path, EdError *err)
{
    memset(t, 0, sizeof *t);
    JCtx c;
    cJSON *root = json_open(&c, path, NULL, err);
    if (!root)
        return -1;
    static const char *const top[] = {"metadata", "altitude", "stops", "speed limits", "gradients", "curvatures",
                                      "tunnels"};
    if (!cJSON_IsObject(root)) {
        jfail(&c, "top level", "expected an object, found %s", jtype(root));
        goto fail;
    }
    if (check_keys(&c, root, "", top, 7, 1) < 0)
        goto fail;
    const cJSON *md = need(&c, root, "", "metadata");
    if (!md || read_metadata(&c, md, t) < 0)
        goto fail;
    const cJSON *st = need(&c, root, "", "stops");
    if (!st || read_stops(&c, st, t) < 0)
        goto fail;
    double L = t->stops_m[t->nstops - 1]; /* the track's length: every section within it */
    if (read_altitude(&c, root, t) < 0 || read_track_sections(&c, root, t, L) < 0)
        goto fail;
    json_close(&c, root);
    return 0;
fail:
    json_close(&c, root);
    tto_free(t);
    return -1;
}


/* ---------------------------------------------------------------- journeys, names, curves */


/* A journey's timing point: [position, lower time, upper time, lower speed, upper speed], a null
 * constraint NAN. */
typedef struct JPoint { double pos_m, t_lo, t_hi, v_lo, v_hi; } JPoint;

static int jpoint_stops(const JPoint *p) { return p->v_lo == 0 && p->v_hi == 0; }

/* The timing points' columns, and the units each takes. */
#define JCOLS 5
static const char *const jcols[JCOLS] = {"position", "lower time constraint", "upper time constraint",
                                         "lower speed constraint", "upper speed constraint"};

/* Phase 1, the journey's keys and its metadata, which must name track t.  The timing points'
 * object into *tp.  0 or -1. */
static int journey_head(JCtx *c, const cJSON *root, const TtoTrack *t, const cJSON **tp)
{
    static const char *const top[] = {"metadata", "timing points"};
    static const char *const mdk[] = {"id", "associated track", "library version", "description", "created by", "license"};
    if (check_keys(c, root, "", top, 2, 1) < 0)
        return -1;
    const cJSON *md = need(c, root, "", "metadata");
    *tp = need(c, root, "", "timing points");
    if (!md || !*tp || check_keys(c, md, "metadata", mdk, 6, 1) < 0)
        return -1;
    const cJSON *assoc = need(c, md, "metadata", "associated track");
    char at[128];
    if (!assoc || jstring(c, assoc, "metadata.associated track", at, sizeof at) < 0)
        return -1;
    if (strcmp(at, t->id) != 0)
        return jfail(c, "metadata.associated track", "'%s' is not this track ('%s')", at, t->id);
    return 0;
}

/* Phase 2, the timing points' units: each column's factor to m, s and km/h into f; their list
 * into *values (at least two points).  0 or -1. */
static int journey_units(JCtx *c, const cJSON *tp, double f[JCOLS], const cJSON **values)
{
    static const char *const tpk[] = {"units", "values"};
    static const Unit U_TIME[] = {{"s", 1}, {"min", 60}, {"h", 3600}, {NULL, 0}};
    if (check_keys(c, tp, "timing points", tpk, 2, 1) < 0)
        return -1;
    const cJSON *u = need(c, tp, "timing points", "units"), *v = need(c, tp, "timing points", "values");
    if (!u || !v || check_keys(c, u, "timing points.units", jcols, JCOLS, 1) < 0)
        return -1;
    const Unit *uu[JCOLS] = {U_LENGTH, U_TIME, U_TIME, U_SPEED, U_SPEED};
    const char *what[JCOLS] = {"length", "time", "time", "speed", "speed"};
    for (int k = 0; k < JCOLS; k++) {
        char p[96];
        ed_sfmt(p, sizeof p, "timing points.units.%s", jcols[k]);
        const cJSON *x = need(c, u, "timing points.units", jcols[k]);
        if (!x || junit(c, x, p, what[k], uu[k], &f[k]) < 0)
            return -1;
    }
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) < 2)
        return jfail(c, "timing points.values", "expected a list of at least two timing points");
    *values = v;
    return 0;
}

/* Phase 3, the n timing points of v into pt (units f), each on the track's L m, positions not
 * decreasing, lower <= upper, none negative; the first and the last stopping points at the
 * track's ends.  0 or -1. */
static int journey_points(JCtx *c, const cJSON *v, const double f[JCOLS], double L, JPoint *pt, int n)
{
    for (int i = 0; i < n; i++) {
        const cJSON *row = cJSON_GetArrayItem(v, i);
        char p[96];
        ed_sfmt(p, sizeof p, "timing points.values[%d]", i);
        if (!cJSON_IsArray(row) || cJSON_GetArraySize(row) != JCOLS)
            return jfail(c, p, "expected [position, lower time, upper time, lower speed, upper speed]");
        double x[JCOLS];
        for (int k = 0; k < JCOLS; k++) {
            const cJSON *e = cJSON_GetArrayItem(row, k);
            ed_sfmt(p, sizeof p, "timing points.values[%d][%d]", i, k);
            if (k > 0 && cJSON_IsNull(e))
                x[k] = NAN;
            else if (jnumber(c, e, p, &x[k]) < 0)
                return -1;
            else
                x[k] *= f[k];
        }
        pt[i] = (JPoint){x[0], x[1], x[2], x[3], x[4]};
        ed_sfmt(p, sizeof p, "timing points.values[%d]", i);
        if (x[0] < 0 || x[0] > L + 1e-3)
            return jfail(c, p, "position %g m is outside the track (0 … %g m)", x[0], L);
        if (i > 0 && x[0] < pt[i - 1].pos_m)
            return jfail(c, p, "position %g m is before the previous point's %g m", x[0], pt[i - 1].pos_m);
        if ((x[1] > x[2]) || (x[3] > x[4]) || x[1] < 0 || x[2] < 0 || x[3] < 0 || x[4] < 0)
            return jfail(c, p, "a lower constraint above its upper one, or a negative one");
    }
    if (!jpoint_stops(&pt[0]) || !jpoint_stops(&pt[n - 1]) || pt[0].pos_m > 1e-3 || pt[n - 1].pos_m < L - 1e-3)
        return jfail(c, "timing points.values", "the first and the last point must be stopping points (speeds 0) at "
                                                "the track's ends, 0 and %g m", L);
    return 0;
}

/* Phase 4, the n points pt as stations into st (*ns of them, *nskipped skipped), the rules of
 * tto_read_journey; times from depart_s.  0 or -1. */
static int journey_stations(JCtx *c, const TtoTrack *t, const JPoint *pt, int n, double L, double depart_s,
                            LineStation *st, int *ns, int *nskipped)
{
    for (int i = 0; i < n; i++) {
        const JPoint *a = &pt[i];
        LineStation *s = &st[*ns];
        memset(s, 0, sizeof *s);
        s->km = i == n - 1 ? L / 1000.0 : a->pos_m / 1000.0;
        char p[96];
        ed_sfmt(p, sizeof p, "timing points.values[%d]", i);
        double arr = !isnan(a->t_hi) ? a->t_hi : a->t_lo, dep = !isnan(a->t_lo) ? a->t_lo : a->t_hi;
        if (i == 0 || i == n - 1) {
            if (isnan(arr))
                return jfail(c, p, "the %s needs a time", i ? "last point (the arrival)" : "first point (the departure)");
            s->stop = 1;
            if (i == 0) {
                s->has_depart = 1;
                s->depart_s = depart_s + round(dep);
            } else {
                s->has_arrive = 1;
                s->arrive_s = depart_s + round(arr);
            }
            tto_stop_name(t, i ? t->nstops - 1 : 0, s->name, sizeof s->name);
            (*ns)++;
        } else if (jpoint_stops(a)) {
            const JPoint *b = i + 1 < n - 1 ? &pt[i + 1] : NULL;
            if (!b || b->pos_m != a->pos_m || !jpoint_stops(b))
                return jfail(c, p,
                             "a stop on the way is two stopping points at one position (its arrival, then its departure)");
            double d = !isnan(b->t_lo) ? b->t_lo : b->t_hi;
            if (isnan(arr) || isnan(d))
                return jfail(c, p, "a stop on the way needs an arrival and a departure time");
            s->stop = s->has_arrive = s->has_depart = 1;
            s->arrive_s = depart_s + round(arr);
            s->depart_s = depart_s + round(d);
            ed_sfmt(s->name, sizeof s->name, "Stop %d", *ns);
            (*ns)++;
            i++;
        } else if (i + 1 < n && pt[i + 1].pos_m == a->pos_m) {
            return jfail(c, p, "two points at one position that are not a stop's arrival and departure");
        } else if (isnan(arr)) {
            (*nskipped)++; /* speed constraints only: nothing a timetable carries */
        } else {
            s->has_depart = 1;
            s->depart_s = depart_s + round(arr);
            ed_sfmt(s->name, sizeof s->name, "Timing point %d", *ns);
            (*ns)++;
        }
    }
    return 0;
}

/* The journey path of track t as mem's stations (replacing the track's stops): a stopping
 * point pair at one position is a stop (arrival: the window's latest time, else its earliest;
 * departure: the earliest, else the latest), a passing point with a time a timing point
 * (stop = no, passed at the latest time), one with only speed constraints skipped (*nskipped).
 * The rules are TTOBench's (journeys/README.md): at least two points, positions not decreasing,
 * equal only for a stop's arrival and departure, the first and last stopping points, lower <=
 * upper; and ours: the first at 0, the last at the track's end.  Times are s from depart_s. */
int tto_read_journey(const TtoTrack *t, const char *path, double depart_s, Line *mem, int *nskipped, EdError *err)
{
    *nskipped = 0;
    JCtx c;
    cJSON *root = json_open(&c, path, "journey", err);
    if (!root)
        return -1;
    JPoint *pt = NULL;
    LineStation *st = NULL;
    int rc = -1, n = 0, ns = 0;
    const cJSON *tp = NULL, *v = NULL;
    double f[JCOLS];
    if (journey_head(&c, root, t, &tp) < 0 || journey_units(&c, tp, f, &v) < 0)
        goto done;
    n = cJSON_GetArraySize(v);
    pt = calloc((size_t)n, sizeof *pt);
    st = calloc((size_t)n, sizeof *st);
    if (!pt || !st) {
        ed_fail(err, path, 0, "out of memory");
        goto done;
    }
    double L = t->stops_m[t->nstops - 1];
    if (journey_points(&c, v, f, L, pt, n) < 0
        || journey_stations(&c, t, pt, n, L, depart_s, st, &ns, nskipped) < 0)
        goto done;
    free(mem->stations);
    mem->stations = st;
    mem->nstations = ns;
    st = NULL;
    rc = 0;
done:
    json_close(&c, root);
    free(pt);
    free(st);
    return rc;
}

/* Station names: an id COUNTRY_FROM_TO (TTOBench's real tracks) names the origin and terminus;
 * every other stop is "Stop k" (k its index). */
void tto_stop_name(const TtoTrack *t, int i, char *out, size_t n)
{
    ed_sfmt(out, n, "Stop %d", i);
    const char *u1 = strchr(t->id, '_'), *u2 = u1 ? strchr(u1 + 1, '_') : NULL;
    if (!u1 || !u2 || strchr(u2 + 1, '_') || u1 - t->id != 2 || !(t->id[0] >= 'A' && t->id[0] <= 'Z')
        || !(t->id[1] >= 'A' && t->id[1] <= 'Z') || u2 == u1 + 1 || !u2[1])
        return;
    if (i == 0)
        ed_sfmt(out, n, "%.*s", (int)(u2 - u1 - 1), u1 + 1);
    else if (i == t->nstops - 1)
        ed_sfmt(out, n, "%s", u2 + 1);
}

/* The constant-radius curve rows of the curvature sections: a constant section as it is, a
 * clothoid (curvature linear in distance) cut into pieces of at most piece_m, each with the
 * curvature at its middle (its mean).  rows may be NULL (count only). */
int tto_curve_rows(const TtoTrack *t, double L, double piece_m, LineCurve *rows, int *nclothoids)
{
    int n = 0, ncl = 0;
    for (int i = 0; i < t->ncurves; i++) {
        const TtoCurve *c = &t->curves[i];
        double from = c->from_m, to = i + 1 < t->ncurves ? t->curves[i + 1].from_m : L;
        if (c->r_start_m == c->r_end_m) {
            if (c->r_start_m != 0) {
                if (rows)
                    rows[n] = (LineCurve){from / 1000.0, to / 1000.0, fabs(c->r_start_m)};
                n++;
            }
            continue;
        }
        ncl++;
        double k0 = c->r_start_m ? 1.0 / c->r_start_m : 0, k1 = c->r_end_m ? 1.0 / c->r_end_m : 0;
        int np = (int)ceil((to - from) / piece_m - 1e-9);
        if (np < 1)
            np = 1;
        for (int j = 0; j < np; j++) {
            double k = k0 + (k1 - k0) * (j + 0.5) / np;
            if (fabs(k) < TTO_STRAIGHT_K)
                continue;
            if (rows) {
                double a = j == 0 ? from : from + (to - from) * j / np;
                double b = j == np - 1 ? to : from + (to - from) * (j + 1) / np;
                rows[n] = (LineCurve){a / 1000.0, b / 1000.0, 1.0 / fabs(k)};
            }
            n++;
        }
    }
    if (nclothoids)
        *nclothoids = ncl;
    return n;
}


/* ---------------------------------------------------------------- trains */

/* an optional {"unit": …, "value": …} of the train, in the units given; 1 read, 0 absent, -1 bad */
static int train_value(JCtx *c, const cJSON *root, const char *key, const Unit *u, const char *what, double lo,
                       double hi, double *out)
{
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(root, key);
    if (!o)
        return 0;
    static const char *const keys[] = {"unit", "value"};
    char pu[96], pv[96];
    ed_sfmt(pu, sizeof pu, "%s.unit", key);
    ed_sfmt(pv, sizeof pv, "%s.value", key);
    const cJSON *ju, *jv;
    double f;
    if (check_keys(c, o, key, keys, 2, 1) < 0 || !(ju = need(c, o, key, "unit")) || junit(c, ju, pu, what, u, &f) < 0
        || !(jv = need(c, o, key, "value")) || jnumber(c, jv, pv, out) < 0)
        return -1;
    *out *= f;
    if (!(*out >= lo && *out <= hi))
        return jfail(c, pv, "%g is outside %g … %g (%s)", *out, lo, hi, u[0].name);
    return 1;
}

int tto_read_train(TtoTrain *t, const char *path, EdError *err)
{
    memset(t, 0, sizeof *t);
    JCtx c;
    cJSON *root = json_open(&c, path, "train", err);
    if (!root)
        return -1;
    /* TTOBench v1.5's train fields (utils/validate_trains.py); only the length and the limits are read */
    static const char *const top[] = {"metadata", "mass", "max speed", "max traction power", "max reg braking power",
                                      "max traction force", "max reg braking force", "rolling resistance r0",
                                      "rolling resistance r1", "rolling resistance r2", "rho", "num seats",
                                      "num coaches", "length", "max pn braking force", "max acceleration",
                                      "max deceleration", "efficiency traction", "efficiency reg brake",
                                      "tunnel resistance", "ETCS braking data"};
    static const Unit U_ACCEL[] = {{"m/s^2", 1}, {NULL, 0}};
    int rc = -1, k;
    const cJSON *md, *id;
    if (!cJSON_IsObject(root)) {
        jfail(&c, "top level", "expected an object, found %s", jtype(root));
        goto done;
    }
    if (check_keys(&c, root, "", top, (int)(sizeof top / sizeof top[0]), 1) < 0)
        goto done;
    if (!cJSON_GetObjectItemCaseSensitive(root, "max traction force")) {
        jfail(&c, "max traction force", "missing (required): not a TTOBench train");
        goto done;
    }
    if (!(md = need(&c, root, "", "metadata")) || !(id = need(&c, md, "metadata", "id"))
        || jstring(&c, id, "metadata.id", t->id, sizeof t->id) < 0)
        goto done;
    if ((k = train_value(&c, root, "length", U_LENGTH, "length", 1, 5000, &t->length_m)) < 0)
        goto done;
    t->has_length = k;
    if ((k = train_value(&c, root, "max acceleration", U_ACCEL, "acceleration", 0.01, 10, &t->max_accel_ms2)) < 0)
        goto done;
    if ((k = train_value(&c, root, "max deceleration", U_ACCEL, "acceleration", 0.01, 10, &t->max_decel_ms2)) < 0)
        goto done;
    rc = 0;
done:
    json_close(&c, root);
    return rc;
}
