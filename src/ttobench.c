/* ttobench.c — TTOBench JSON tracks in, TTOBench tracks and trains out (see ttobench.h). */
#include "ttobench.h"

#include "outfile.h"

#include "driver.h"
#include "jsonutil.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#define TTO_MAX_BYTES (64L << 20) /* a track file larger than this is refused */
#define TTO_MAX_ROWS  1000000
#define TTO_MAX_M     1.0e7       /* 10 000 km, the line loader's bound */
#define TTO_MAX_GRADIENT 100.0    /* ‰, the line loader's bound */
#define TTO_MIN_RADIUS 50.0       /* m, the line loader's bound */
#define TTO_STRAIGHT_K 1e-5       /* 1/m: a clothoid piece flatter than R 100 km is taken as straight */

#define TTO_SOURCE_FILE "ttobench.json" /* the imported track file, kept beside the line */
static const char IMPORT_PREFIX[] = "; imported by ecodrive import "; /* any format's import (railml.c) */
/* what an import writes: an earlier import holds these and nothing else */
static const char *const IMPORT_FILES[] = {"line.ini", "profile.csv", "speed.csv", "stations.csv",
                                           "curves.csv", "tunnels.csv", "README.md", TTO_SOURCE_FILE};
enum { NIMPORT_FILES = sizeof IMPORT_FILES / sizeof IMPORT_FILES[0] };

/* snprintf that may cut (every text here is bounded and a cut message is still a message) */
__attribute__((format(printf, 3, 4))) static int sfmt(char *b, size_t n, const char *f, ...)
{
    va_list ap;
    va_start(ap, f);
    int k = vsnprintf(b, n, f, ap);
    va_end(ap);
    return k;
}

/* ---------------------------------------------------------------- reading */

typedef struct JCtx { const char *file; EdError *err; } JCtx;

/* "FILE: path: message": the whole text in msg, file empty (ed_format prints msg alone). */
__attribute__((format(printf, 3, 4))) static int jfail(JCtx *c, const char *path, const char *fmt, ...)
{
    char m[ED_ERR_MSG];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    return ed_fail(c->err, "", 0, "%s: %s: %s", c->file, path, m);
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
        sfmt(p, sizeof p, "%s%s%s", path, *path ? "." : "", a->string);
        for (const cJSON *b = obj->child; b != a; b = b->next)
            if (strcmp(a->string, b->string) == 0)
                return jfail(c, p, "given twice");
        int known = 0;
        for (int i = 0; i < n; i++)
            known |= strcmp(a->string, allowed[i]) == 0;
        if (strict && !known) {
            char list[256] = "";
            for (int i = 0; i < n; i++)
                sfmt(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? ", " : "", allowed[i]);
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
        sfmt(p, sizeof p, "%s%s%s", path, *path ? "." : "", key);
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
        sfmt(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? " or " : "", u[i].name);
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
    sfmt(p, sizeof p, "%s.units", s->name);
    const cJSON *units = need(c, sec, s->name, "units");
    if (!units || check_keys(c, units, p, s->cols, s->ncol, 1) < 0)
        return -1;
    double factor[4];
    for (int k = 0; k < s->ncol; k++) {
        const cJSON *u = need(c, units, p, s->cols[k]);
        sfmt(q, sizeof q, "%s.%s", p, s->cols[k]);
        if (!u || junit(c, u, q, s->what[k], s->units[k], &factor[k]) < 0)
            return -1;
    }
    sfmt(p, sizeof p, "%s.values", s->name);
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
        sfmt(q, sizeof q, "%s[%d]", p, i);
        if (!cJSON_IsArray(row) || cJSON_GetArraySize(row) != s->ncol) {
            char cols[128] = "";
            for (int k = 0; k < s->ncol; k++)
                sfmt(cols + strlen(cols), sizeof cols - strlen(cols), "%s%s", k ? ", " : "", s->cols[k]);
            if (cJSON_IsArray(row))
                jfail(c, q, "expected [%s], found %d values", cols, cJSON_GetArraySize(row));
            else
                jfail(c, q, "expected [%s], found %s", cols, jtype(row));
            goto fail;
        }
        int k = 0;
        for (const cJSON *v = row->child; v; v = v->next, k++) {
            char pk[272];
            sfmt(pk, sizeof pk, "%s[%d]", q, k);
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
        sfmt(pk, sizeof pk, "%s[0]", q);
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
        sfmt(p, sizeof p, "metadata.%s", opt[i].key);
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
        sfmt(p, sizeof p, "stops.values[%d]", i);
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

int tto_read(TtoTrack *t, const char *path, EdError *err)
{
    memset(t, 0, sizeof *t);
    size_t len;
    char *text = slurp(path, &len, err);
    if (!text)
        return -1;
    JCtx c = {path, err};
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(text, len + 1, &end, 1) /* the NUL counted: cJSON asks for it */;
    if (!root) {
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
        free(text);
        return -1;
    }
    free(text);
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
    double L = t->stops_m[t->nstops - 1];
    const cJSON *alt = cJSON_GetObjectItemCaseSensitive(root, "altitude");
    if (alt) {
        static const char *const keys[] = {"unit", "value"};
        double f;
        const cJSON *u, *v;
        if (check_keys(&c, alt, "altitude", keys, 2, 1) < 0 || !(u = need(&c, alt, "altitude", "unit"))
            || junit(&c, u, "altitude.unit", "length", U_LENGTH, &f) < 0 || !(v = need(&c, alt, "altitude", "value"))
            || jnumber(&c, v, "altitude.value", &t->altitude_m) < 0)
            goto fail;
        t->altitude_m *= f;
        if (t->altitude_m < -500 || t->altitude_m > 9000) {
            jfail(&c, "altitude.value", "%g m is not plausible (-500 … 9000 m)", t->altitude_m);
            goto fail;
        }
        t->has_altitude = 1;
    }
    double *rows;
    int n;
    static const int inf_radius[] = {0, 1, 1};
    static const char *const c_lim[] = {"position", "velocity"}, *const w_lim[] = {"length", "speed"};
    static const Unit *const u_lim[] = {U_LENGTH, U_SPEED};
    static const char *const c_gra[] = {"position", "slope"}, *const w_gra[] = {"length", "slope"};
    static const Unit *const u_gra[] = {U_LENGTH, U_SLOPE};
    static const char *const c_cur[] = {"position", "radius at start", "radius at end"},
                             *const w_cur[] = {"length", "length", "length"};
    static const Unit *const u_cur[] = {U_LENGTH, U_LENGTH, U_LENGTH};
    static const char *const c_tun[] = {"position", "length", "cross section"},
                             *const w_tun[] = {"length", "length", "area"};
    static const Unit *const u_tun[] = {U_LENGTH, U_LENGTH, U_AREA};

    /* speed limits (required) */
    const cJSON *sl = need(&c, root, "", "speed limits");
    Sections s_lim = {"speed limits", c_lim, u_lim, w_lim, 2, 1, 1, NULL};
    if (!sl || !(t->limits = read_into(&c, sl, &s_lim, L, &rows, &n, sizeof *t->limits)))
        goto fail;
    t->nlimits = n;
    for (int i = 0; i < n; i++) {
        t->limits[i] = (TtoPair){rows[2 * i], rows[2 * i + 1]};
        if (!(rows[2 * i + 1] > 0 && rows[2 * i + 1] <= 500)) {
            char p[64];
            sfmt(p, sizeof p, "speed limits.values[%d][1]", i);
            free(rows);
            jfail(&c, p, "%g km/h must be above 0 and at most 500 km/h", t->limits[i].value);
            goto fail;
        }
    }
    free(rows);

    /* gradients (optional: level) */
    const cJSON *gr = cJSON_GetObjectItemCaseSensitive(root, "gradients");
    if (gr) {
        Sections s_gra = {"gradients", c_gra, u_gra, w_gra, 2, 1, 1, NULL};
        if (!(t->gradients = read_into(&c, gr, &s_gra, L, &rows, &n, sizeof *t->gradients)))
            goto fail;
        t->ngradients = n;
        if (n >= LINE_MAX_ROWS) { /* profile.csv: a row more than the gradients */
            free(rows);
            jfail(&c, "gradients.values", "%d entries: the line's profile takes at most %d gradients", n, LINE_MAX_ROWS - 1);
            goto fail;
        }
        double a = t->altitude_m;
        for (int i = 0; i < n; i++) {
            t->gradients[i] = (TtoPair){rows[2 * i], rows[2 * i + 1]};
            char p[64];
            sfmt(p, sizeof p, "gradients.values[%d][1]", i);
            if (fabs(rows[2 * i + 1]) > TTO_MAX_GRADIENT) {
                free(rows);
                jfail(&c, p, "%g ‰ is steeper than %g ‰", t->gradients[i].value, TTO_MAX_GRADIENT);
                goto fail;
            }
            double to = i + 1 < n ? rows[2 * (i + 1)] : L;
            a += rows[2 * i + 1] * (to - rows[2 * i]) / 1000.0;
            if (a < -500 || a > 9000) {
                free(rows);
                jfail(&c, p, "the altitude reaches %.1f m at %g m (from the altitude and the gradients), outside -500 … 9000 m",
                      a, to);
                goto fail;
            }
        }
        free(rows);
    }

    /* curvatures (optional: straight) */
    const cJSON *cu = cJSON_GetObjectItemCaseSensitive(root, "curvatures");
    if (cu) {
        Sections s_cur = {"curvatures", c_cur, u_cur, w_cur, 3, 1, 1, inf_radius};
        if (!(t->curves = read_into(&c, cu, &s_cur, L, &rows, &n, sizeof *t->curves)))
            goto fail;
        t->ncurves = n;
        for (int i = 0; i < n; i++) {
            double r[2] = {rows[3 * i + 1], rows[3 * i + 2]};
            for (int k = 0; k < 2; k++) {
                char p[64];
                sfmt(p, sizeof p, "curvatures.values[%d][%d]", i, k + 1);
                if (isinf(r[k])) {
                    r[k] = 0;
                } else if (r[k] == 0) {
                    free(rows);
                    jfail(&c, p, "radius 0 m: a straight is \"infinity\"");
                    goto fail;
                } else if (fabs(r[k]) < TTO_MIN_RADIUS) {
                    free(rows);
                    jfail(&c, p, "radius %g m is below %g m, not a running line", r[k], TTO_MIN_RADIUS);
                    goto fail;
                }
            }
            t->curves[i] = (TtoCurve){rows[3 * i], r[0], r[1]};
        }
        free(rows);
    }

    /* tunnels (optional; TTOBench v1.4): [position, length, cross section] */
    const cJSON *tu = cJSON_GetObjectItemCaseSensitive(root, "tunnels");
    if (tu) {
        Sections s_tun = {"tunnels", c_tun, u_tun, w_tun, 3, 0, 0, NULL};
        if (!(t->tunnels = read_into(&c, tu, &s_tun, L, &rows, &n, sizeof *t->tunnels)))
            goto fail;
        t->ntunnels = n;
        for (int i = 0; i < n; i++) {
            TtoTunnel tn = {rows[3 * i], rows[3 * i + 1], rows[3 * i + 2]};
            char p[64];
            sfmt(p, sizeof p, "tunnels.values[%d]", i);
            const char *why = NULL;
            char buf[160];
            if (!(tn.length_m > 0))
                why = "the length must be above 0";
            else if (tn.from_m + tn.length_m > L + 1e-3)
                why = (sfmt(buf, sizeof buf, "the tunnel ends at %g m, beyond the end of the track (%g m)",
                                tn.from_m + tn.length_m, L), buf);
            else if (i > 0 && tn.from_m < t->tunnels[i - 1].from_m + t->tunnels[i - 1].length_m)
                why = (sfmt(buf, sizeof buf, "the tunnel at %g m starts inside the previous one (to %g m)",
                                tn.from_m, t->tunnels[i - 1].from_m + t->tunnels[i - 1].length_m), buf);
            else if (!(tn.section_m2 > 0))
                why = "the cross section must be above 0";
            if (why) {
                free(rows);
                jfail(&c, p, "%s", why);
                goto fail;
            }
            t->tunnels[i] = tn;
        }
        free(rows);
    }
    cJSON_Delete(root);
    return 0;
fail:
    cJSON_Delete(root);
    tto_free(t);
    return -1;
}

/* ---------------------------------------------------------------- the line */

void tto_import_defaults(TtoImportOptions *o)
{
    o->margin_pct = 7;
    o->depart_s = 8 * 3600;
    o->dwell_s = 30;
    o->piece_m = 10;
    o->format = "ttobench";
    o->journey = NULL;
}

static void stop_name(const TtoTrack *t, int i, char *out, size_t n);

/* A journey's timing point: [position, lower time, upper time, lower speed, upper speed], a null
 * constraint NAN. */
typedef struct JPoint { double pos_m, t_lo, t_hi, v_lo, v_hi; } JPoint;

static int jpoint_stops(const JPoint *p) { return p->v_lo == 0 && p->v_hi == 0; }

/* The journey io->journey of track t as mem's stations (replacing the track's stops): a stopping
 * point pair at one position is a stop (arrival: the window's latest time, else its earliest;
 * departure: the earliest, else the latest), a passing point with a time a timing point
 * (stop = no, passed at the latest time), one with only speed constraints skipped (*nskipped).
 * The rules are TTOBench's (journeys/README.md): at least two points, positions not decreasing,
 * equal only for a stop's arrival and departure, the first and last stopping points, lower <=
 * upper; and ours: the first at 0, the last at the track's end.  Times are s from depart_s. */
static int read_journey(const TtoTrack *t, const TtoImportOptions *io, Line *mem, int *nskipped, EdError *err)
{
    size_t len;
    char *text = slurp(io->journey, &len, err);
    if (!text)
        return -1;
    JCtx c = {io->journey, err};
    cJSON *root = cJSON_ParseWithLength(text, len);
    free(text);
    JPoint *pt = NULL;
    LineStation *st = NULL;
    int rc = -1, n = 0, ns = 0;
    *nskipped = 0;
    if (!root) {
        ed_fail(err, io->journey, 0, "not valid JSON: not a TTOBench journey");
        goto done;
    }
    static const char *const top[] = {"metadata", "timing points"};
    static const char *const mdk[] = {"id", "associated track", "library version", "description", "created by", "license"};
    if (check_keys(&c, root, "", top, 2, 1) < 0)
        goto done;
    const cJSON *md = need(&c, root, "", "metadata"), *tp = need(&c, root, "", "timing points");
    if (!md || !tp || check_keys(&c, md, "metadata", mdk, 6, 1) < 0)
        goto done;
    const cJSON *assoc = need(&c, md, "metadata", "associated track");
    char at[128];
    if (!assoc || jstring(&c, assoc, "metadata.associated track", at, sizeof at) < 0)
        goto done;
    if (strcmp(at, t->id) != 0) {
        jfail(&c, "metadata.associated track", "'%s' is not this track ('%s')", at, t->id);
        goto done;
    }
    static const char *const tpk[] = {"units", "values"};
    static const char *const cols[] = {"position", "lower time constraint", "upper time constraint",
                                       "lower speed constraint", "upper speed constraint"};
    static const Unit U_TIME[] = {{"s", 1}, {"min", 60}, {"h", 3600}, {NULL, 0}};
    if (check_keys(&c, tp, "timing points", tpk, 2, 1) < 0)
        goto done;
    const cJSON *u = need(&c, tp, "timing points", "units"), *v = need(&c, tp, "timing points", "values");
    if (!u || !v || check_keys(&c, u, "timing points.units", cols, 5, 1) < 0)
        goto done;
    double f[5];
    const Unit *uu[5] = {U_LENGTH, U_TIME, U_TIME, U_SPEED, U_SPEED};
    const char *what[5] = {"length", "time", "time", "speed", "speed"};
    for (int k = 0; k < 5; k++) {
        char p[96];
        sfmt(p, sizeof p, "timing points.units.%s", cols[k]);
        const cJSON *x = need(&c, u, "timing points.units", cols[k]);
        if (!x || junit(&c, x, p, what[k], uu[k], &f[k]) < 0)
            goto done;
    }
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) < 2) {
        jfail(&c, "timing points.values", "expected a list of at least two timing points");
        goto done;
    }
    n = cJSON_GetArraySize(v);
    pt = calloc((size_t)n, sizeof *pt);
    st = calloc((size_t)n, sizeof *st);
    if (!pt || !st) {
        ed_fail(err, io->journey, 0, "out of memory");
        goto done;
    }
    double L = t->stops_m[t->nstops - 1];
    for (int i = 0; i < n; i++) {
        const cJSON *row = cJSON_GetArrayItem(v, i);
        char p[96];
        sfmt(p, sizeof p, "timing points.values[%d]", i);
        if (!cJSON_IsArray(row) || cJSON_GetArraySize(row) != 5) {
            jfail(&c, p, "expected [position, lower time, upper time, lower speed, upper speed]");
            goto done;
        }
        double x[5];
        for (int k = 0; k < 5; k++) {
            const cJSON *e = cJSON_GetArrayItem(row, k);
            sfmt(p, sizeof p, "timing points.values[%d][%d]", i, k);
            if (k > 0 && cJSON_IsNull(e))
                x[k] = NAN;
            else if (jnumber(&c, e, p, &x[k]) < 0)
                goto done;
            else
                x[k] *= f[k];
        }
        pt[i] = (JPoint){x[0], x[1], x[2], x[3], x[4]};
        sfmt(p, sizeof p, "timing points.values[%d]", i);
        if (x[0] < 0 || x[0] > L + 1e-3) {
            jfail(&c, p, "position %g m is outside the track (0 … %g m)", x[0], L);
            goto done;
        }
        if (i > 0 && x[0] < pt[i - 1].pos_m) {
            jfail(&c, p, "position %g m is before the previous point's %g m", x[0], pt[i - 1].pos_m);
            goto done;
        }
        if ((x[1] > x[2]) || (x[3] > x[4]) || x[1] < 0 || x[2] < 0 || x[3] < 0 || x[4] < 0) {
            jfail(&c, p, "a lower constraint above its upper one, or a negative one");
            goto done;
        }
    }
    if (!jpoint_stops(&pt[0]) || !jpoint_stops(&pt[n - 1]) || pt[0].pos_m > 1e-3 || pt[n - 1].pos_m < L - 1e-3) {
        jfail(&c, "timing points.values", "the first and the last point must be stopping points (speeds 0) at "
                                          "the track's ends, 0 and %g m", L);
        goto done;
    }
    for (int i = 0; i < n; i++) {
        const JPoint *a = &pt[i];
        LineStation *s = &st[ns];
        memset(s, 0, sizeof *s);
        s->km = i == n - 1 ? L / 1000.0 : a->pos_m / 1000.0;
        char p[96];
        sfmt(p, sizeof p, "timing points.values[%d]", i);
        double arr = !isnan(a->t_hi) ? a->t_hi : a->t_lo, dep = !isnan(a->t_lo) ? a->t_lo : a->t_hi;
        if (i == 0 || i == n - 1) {
            if (isnan(arr)) {
                jfail(&c, p, "the %s needs a time", i ? "last point (the arrival)" : "first point (the departure)");
                goto done;
            }
            s->stop = 1;
            if (i == 0) {
                s->has_depart = 1;
                s->depart_s = io->depart_s + round(dep);
            } else {
                s->has_arrive = 1;
                s->arrive_s = io->depart_s + round(arr);
            }
            stop_name(t, i ? t->nstops - 1 : 0, s->name, sizeof s->name);
            ns++;
        } else if (jpoint_stops(a)) {
            const JPoint *b = i + 1 < n - 1 ? &pt[i + 1] : NULL;
            if (!b || b->pos_m != a->pos_m || !jpoint_stops(b)) {
                jfail(&c, p, "a stop on the way is two stopping points at one position (its arrival, then its departure)");
                goto done;
            }
            double d = !isnan(b->t_lo) ? b->t_lo : b->t_hi;
            if (isnan(arr) || isnan(d)) {
                jfail(&c, p, "a stop on the way needs an arrival and a departure time");
                goto done;
            }
            s->stop = s->has_arrive = s->has_depart = 1;
            s->arrive_s = io->depart_s + round(arr);
            s->depart_s = io->depart_s + round(d);
            sfmt(s->name, sizeof s->name, "Stop %d", ns);
            ns++;
            i++;
        } else if (i + 1 < n && pt[i + 1].pos_m == a->pos_m) {
            jfail(&c, p, "two points at one position that are not a stop's arrival and departure");
            goto done;
        } else if (isnan(arr)) {
            (*nskipped)++; /* speed constraints only: nothing a timetable carries */
        } else {
            s->has_depart = 1;
            s->depart_s = io->depart_s + round(arr);
            sfmt(s->name, sizeof s->name, "Timing point %d", ns);
            ns++;
        }
    }
    free(mem->stations);
    mem->stations = st;
    mem->nstations = ns;
    st = NULL;
    rc = 0;
done:
    cJSON_Delete(root);
    free(pt);
    free(st);
    return rc;
}

/* Station names: an id COUNTRY_FROM_TO (TTOBench's real tracks) names the origin and terminus;
 * every other stop is "Stop k" (k its index). */
static void stop_name(const TtoTrack *t, int i, char *out, size_t n)
{
    sfmt(out, n, "Stop %d", i);
    const char *u1 = strchr(t->id, '_'), *u2 = u1 ? strchr(u1 + 1, '_') : NULL;
    if (!u1 || !u2 || strchr(u2 + 1, '_') || u1 - t->id != 2 || !(t->id[0] >= 'A' && t->id[0] <= 'Z')
        || !(t->id[1] >= 'A' && t->id[1] <= 'Z') || u2 == u1 + 1 || !u2[1])
        return;
    if (i == 0)
        sfmt(out, n, "%.*s", (int)(u2 - u1 - 1), u1 + 1);
    else if (i == t->nstops - 1)
        sfmt(out, n, "%s", u2 + 1);
}

/* The constant-radius curve rows of the curvature sections: a constant section as it is, a
 * clothoid (curvature linear in distance) cut into pieces of at most piece_m, each with the
 * curvature at its middle (its mean).  rows may be NULL (count only). */
static int curve_rows(const TtoTrack *t, double L, double piece_m, LineCurve *rows, int *nclothoids)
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

/* ---------------------------------------------------------------- writing a line directory */

typedef struct Out { FILE *f; char path[ED_ERR_FILE]; } Out;

static int out_open(Out *o, const char *dir, const char *name, EdError *err)
{
    if (ed_path(o->path, sizeof o->path, dir, name) < 0)
        return ed_fail(err, dir, 0, "path too long");
    o->f = fopen(o->path, "w");
    if (!o->f)
        return ed_fail(err, o->path, 0, "cannot write: %s", strerror(errno));
    return 0;
}

static int out_close(Out *o, EdError *err)
{
    int bad = ferror(o->f);
    if (fclose(o->f) != 0 || bad)
        return ed_fail(err, o->path, 0, "cannot write: %s", errno ? strerror(errno) : "write error");
    return 0;
}

/* %.10g: a position to 0.1 mm in 1000 km, an altitude to the µm */
#define G "%.10g"

static int write_stations(const Line *l, const char *dir, const char *src, const TtoImportOptions *io, EdError *err)
{
    Out o;
    const char *format = io->format;
    if (out_open(&o, dir, "stations.csv", err) < 0)
        return -1;
    if (io->journey)
        fprintf(o.f, "# imported from %s: the stops and timing points of the TTOBench journey given; see README.md\n", src);
    else if (strcmp(format, "ttobench") == 0)
        fprintf(o.f, "# imported from %s (TTOBench stops); names and times added: see README.md\n", src);
    else
        fprintf(o.f, "# imported from %s (%s operational points); times added: see README.md\n", src, format);
    fprintf(o.f, "km,name,arrive,depart,stop\n");
    for (int i = 0; i < l->nstations; i++) {
        const LineStation *s = &l->stations[i];
        char a[16] = "", d[16] = "";
        if (s->has_arrive)
            line_format_time(s->arrive_s, a, sizeof a);
        if (s->has_depart)
            line_format_time(s->depart_s, d, sizeof d);
        fprintf(o.f, G ",%s,%s,%s,%s\n", s->km, s->name, a, d, s->stop ? "yes" : "no");
    }
    return out_close(&o, err);
}

static int write_line(const Line *l, const char *dir, const char *src, const TtoImportOptions *io, EdError *err)
{
    const char *format = io->format;
    Out o;
    if (out_open(&o, dir, "line.ini", err) < 0)
        return -1;
    fprintf(o.f, "%s%s from %s\n; see README.md for what came from the file and what was added\n[line]\n",
            IMPORT_PREFIX, format, src);
    fprintf(o.f, "name = %s\nlength_km = " G "\npk_origin = 0\npk_direction = 1\n", l->name, l->length_km);
    if (out_close(&o, err) < 0 || out_open(&o, dir, "profile.csv", err) < 0)
        return -1;
    fprintf(o.f, "# imported from %s: the altitude at 0 and the gradients, integrated\nkm,altitude_m\n", src);
    for (int i = 0; i < l->nprofile; i++)
        fprintf(o.f, G "," G "\n", l->profile[i].km, l->profile[i].altitude_m);
    if (out_close(&o, err) < 0 || out_open(&o, dir, "speed.csv", err) < 0)
        return -1;
    fprintf(o.f, "# imported from %s: speed limits\nkm,limit_kmh\n", src);
    for (int i = 0; i < l->nlimits; i++)
        fprintf(o.f, G "," G "\n", l->limits[i].km, l->limits[i].limit_kmh);
    if (out_close(&o, err) < 0)
        return -1;
    if (l->ncurves) {
        if (out_open(&o, dir, "curves.csv", err) < 0)
            return -1;
        fprintf(o.f, "# imported from %s: curvatures%s\nfrom_km,to_km,radius_m\n", src,
                strcmp(format, "ttobench") == 0 ? " (clothoids cut into constant-radius pieces; see README.md)" : "");
        for (int i = 0; i < l->ncurves; i++)
            fprintf(o.f, G "," G "," G "\n", l->curves[i].from_km, l->curves[i].to_km, l->curves[i].radius_m);
        if (out_close(&o, err) < 0)
            return -1;
    }
    if (l->ntunnels) {
        if (out_open(&o, dir, "tunnels.csv", err) < 0)
            return -1;
        fprintf(o.f, "# imported from %s: tunnels (name: the cross section)\nfrom_km,to_km,name\n", src);
        for (int i = 0; i < l->ntunnels; i++)
            fprintf(o.f, G "," G ",%s\n", l->tunnels[i].from_km, l->tunnels[i].to_km, l->tunnels[i].name);
        if (out_close(&o, err) < 0)
            return -1;
    }
    return write_stations(l, dir, src, io, err);
}

/* The track as a Line in memory, with a timetable of the origin's departure time everywhere
 * (the flatout run then sizes it). */
static int track_line(const TtoTrack *t, const TtoImportOptions *io, Line *l, EdError *err)
{
    memset(l, 0, sizeof *l);
    double L = t->stops_m[t->nstops - 1];
    l->length_km = L / 1000.0;
    l->pk_direction = 1;
    sfmt(l->name, sizeof l->name, "%s (TTOBench)", t->id);
    for (char *q = l->name; *q; q++)
        if (*q == '_')
            *q = ' ';
    int ng = t->ngradients ? t->ngradients : 1;
    l->profile = malloc((size_t)(ng + 1) * sizeof *l->profile);
    l->limits = malloc((size_t)t->nlimits * sizeof *l->limits);
    l->stations = calloc((size_t)t->nstops, sizeof *l->stations);
    int ncr = curve_rows(t, L, io->piece_m, NULL, NULL);
    l->curves = ncr ? malloc((size_t)ncr * sizeof *l->curves) : NULL;
    l->tunnels = t->ntunnels ? calloc((size_t)t->ntunnels, sizeof *l->tunnels) : NULL;
    if (!l->profile || !l->limits || !l->stations || (ncr && !l->curves) || (t->ntunnels && !l->tunnels)) {
        line_free(l);
        return ed_fail(err, "", 0, "out of memory");
    }
    double a = t->altitude_m;
    l->profile[0] = (LineProfilePt){0, a};
    for (int i = 0; i < t->ngradients; i++) {
        double to = i + 1 < t->ngradients ? t->gradients[i + 1].pos_m : L;
        a += t->gradients[i].value * (to - t->gradients[i].pos_m) / 1000.0;
        l->profile[i + 1] = (LineProfilePt){to / 1000.0, a};
    }
    if (!t->ngradients)
        l->profile[1] = (LineProfilePt){l->length_km, a};
    l->nprofile = ng + 1;
    for (int i = 0; i < t->nlimits; i++)
        l->limits[i] = (LineLimit){t->limits[i].pos_m / 1000.0, t->limits[i].value};
    l->nlimits = t->nlimits;
    l->ncurves = curve_rows(t, L, io->piece_m, l->curves, NULL);
    for (int i = 0; i < t->ntunnels; i++) {
        LineTunnel *tn = &l->tunnels[i];
        tn->from_km = t->tunnels[i].from_m / 1000.0;
        tn->to_km = fmin(t->tunnels[i].from_m + t->tunnels[i].length_m, L) / 1000.0;
        sfmt(tn->name, sizeof tn->name, "tunnel %d (%g m2)", i + 1, t->tunnels[i].section_m2);
    }
    l->ntunnels = t->ntunnels;
    for (int i = 0; i < t->nstops; i++) {
        tto_stop_station(&l->stations[i], i, t->nstops, t->stops_m[i] / 1000.0, l->length_km, io->depart_s);
        stop_name(t, i, l->stations[i].name, sizeof l->stations[i].name);
    }
    l->nstations = t->nstops;
    return 0;
}

void tto_stop_station(LineStation *s, int i, int n, double km, double length_km, double depart_s)
{
    s->km = i == n - 1 ? length_km : km;
    s->stop = 1;
    s->has_arrive = i > 0;
    s->has_depart = i < n - 1;
    s->arrive_s = s->depart_s = depart_s;
}

/* The flatout driver over line l: finished, every stop made, and (when check_time) on time at
 * every station. Returns 0 with sim kept for the caller (sim_free), or -1 with err. */
static int flatout(const Line *l, const Stock *st, const SimOptions *opt, Sim *sim, int check_time, const char *src,
                   EdError *err)
{
    if (sim_init(sim, l, st, opt, err) < 0)
        return -1;
    SimStatus s = driver_run(sim, DRIVER_FLATOUT, NULL, NULL);
    const char *why = NULL;
    char buf[256];
    if (s != SIM_FINISHED)
        why = (sfmt(buf, sizeof buf, "the flatout driver of %s %s at km %.2f: the stock cannot run this track",
                        st->id, sim->end_status == SIM_STALLED ? "stalls" : "stops short", sim->s.x_m / 1000.0),
               buf);
    for (int i = 1; !why && i < l->nstations; i++) {
        const TimingResult *tr = &sim->timing[i];
        if (!tr->reached || (l->stations[i].stop && !tr->stopped)) /* a timing point (a journey's) is passed */
            why = (sfmt(buf, sizeof buf, "the flatout driver of %s does not stop at %s (km %g)", st->id,
                            l->stations[i].name, l->stations[i].km), buf);
        else if (check_time && tr->delay_s > 0.5)
            why = (sfmt(buf, sizeof buf, "the flatout driver of %s is %.0f s late at %s (km %g) on the timetable",
                            st->id, tr->delay_s, l->stations[i].name, l->stations[i].km), buf);
    }
    if (why) {
        sim_free(sim);
        return ed_fail(err, "", 0, "%s: %s", src, why);
    }
    return 0;
}

/* The timetable from the flatout run: each section's running time × (1 + margin), rounded
 * up to 15 s (tools/retime.py), the dwell at every intermediate stop. */
static void make_timetable(Line *l, const Sim *sim, const TtoImportOptions *io)
{
    double dep_sched = io->depart_s, dep_act = sim->origin_depart_s;
    l->stations[0].depart_s = dep_sched;
    for (int i = 1; i < l->nstations; i++) {
        const TimingResult *tr = &sim->timing[i];
        double run = tr->actual_s - dep_act;
        double arr = dep_sched + ceil(run * (1 + io->margin_pct / 100.0) / 15.0 - 1e-9) * 15.0;
        LineStation *s = &l->stations[i];
        s->arrive_s = arr;
        if (s->has_depart) {
            s->depart_s = arr + io->dwell_s;
            dep_sched = s->depart_s;
            dep_act = tr->depart_s;
        }
    }
}

static int write_readme(const char *dir, const TtoTrack *t, const Line *l, const char *src, const Stock *st,
                        const TtoImportOptions *io, const TtoImportReport *r, EdError *err)
{
    Out o;
    if (out_open(&o, dir, "README.md", err) < 0)
        return -1;
    FILE *f = o.f;
    char a[16], b[16];
    fprintf(f, "# %s — imported from TTOBench\n\n", l->name);
    fprintf(f, "Made by `ecodrive import ttobench %s` from the TTOBench track `%s` (library version %s%s%s).\n",
            src, t->id, t->version, *t->created_by ? ", created by " : "", t->created_by);
    if (*t->description)
        fprintf(f, "The file's description: %s\n", t->description);
    fprintf(f, "\n## From the file (published data)\n\n");
    fprintf(f, "- Length %.3f km (the last stop), %d stops at their positions (`stations.csv` km).\n", r->length_km,
            r->nstops);
    fprintf(f, "- Altitude %s%g m at km 0; %d gradient sections, integrated into the altitudes of `profile.csv` "
               "(%.1f … %.1f m).\n", t->has_altitude ? "" : "(none given, taken as) ", t->altitude_m,
            r->ngradients, r->alt_min_m, r->alt_max_m);
    fprintf(f, "- %d speed limits, %g … %g km/h (`speed.csv`).\n", r->nlimits, r->limit_min_kmh, r->limit_max_kmh);
    if (r->ncurve_sections)
        fprintf(f, "- %d curvature sections, %d of them clothoids (the curvature linear in distance between two "
                   "radii), as %d constant-radius rows of `curves.csv`: a clothoid is cut into pieces of at most "
                   "%g m, each with the curvature at its middle (its mean); a piece flatter than R 100 km is "
                   "straight; the side of a curve (the radius's sign) is not in `curves.csv`, which has none, but the "
                   "track file itself is kept beside it (`" TTO_SOURCE_FILE "`): `ecodrive export ttobench` writes "
                   "its sections back as they were — sides, clothoids, count — and its licence, while "
                   "`curves.csv` is still what they give.\n",
                r->ncurve_sections, r->nclothoids, r->ncurve_rows, io->piece_m);
    else
        fprintf(f, "- No curvatures: straight track (no `curves.csv`).\n");
    if (r->ntunnels)
        fprintf(f, "- %d tunnels (`tunnels.csv`; the cross section in each name: the model's tunnel factor does not "
                   "use it).\n", r->ntunnels);
    fprintf(f, "\n## Added here (assumed)\n\n");
    fprintf(f, "- Station names: %s.\n",
            strcmp(l->stations[0].name, "Stop 0") ? "the origin and terminus from the track's id, every other stop "
                                                    "\"Stop k\" (TTOBench stops have no names)"
                                                  : "\"Stop k\", k the stop's index (TTOBench stops have no names)");
    line_format_time(io->depart_s, a, sizeof a);
    line_format_time(io->depart_s + r->scheduled_s, b, sizeof b);
    if (io->journey) {
        char jb[ED_ERR_FILE], jt[ED_ERR_FILE];
        ed_strlcpy(jb, ed_dir_base(io->journey, jt, sizeof jt), sizeof jb);
        fprintf(f, "- The timetable from the TTOBench journey `%s` (its timing windows, from departure %s): a stop's "
                   "arrival is its window's latest time, its departure the earliest; a passing point with a time is "
                   "a timing point (`stop = no`) passed at its latest time%s; the speed constraints are not carried. "
                   "Arrival %s. The journey's stops are the line's stations (the track's own stops are not).\n",
                jb, a, r->journey_skipped ? " (the points with only speed constraints are left out)" : "", b);
    } else
        fprintf(f, "- The timetable (TTOBench has none): departure %s; each section's running time is the `flatout` "
                   "driver's with `%s` (%s) plus %g %% recovery margin, rounded up to 15 s, as the shipped lines "
                   "(`tools/retime.py`); %g s dwell at every intermediate stop; arrival %s. Every stop is a "
                   "scheduled stop.\n", a, st->id, st->name, io->margin_pct, io->dwell_s, b);
    fprintf(f, "- Kilometre posts = km from the first stop (`pk_origin = 0`, `pk_direction = 1`); no headings "
               "and no wind (TTOBench has no compass bearing), so the wind effect does not apply.\n");
    fprintf(f, "\nFlatout with `%s`: %.0f s with the engine's shortest dwells; on this timetable %.0f s (it waits for "
               "the departures), %.1f l.\n", st->id, r->fastest_s, r->flatout_time_s, r->flatout_fuel_l);
    fprintf(f, "\n## Licence of the track data\n\n");
    if (strstr(t->license, "BSD 2") || strstr(t->license, "BSD-2")) {
        fprintf(f, "TTOBench (https://github.com/dkouzoup/TTOBench), %s. Its notice:\n\n", t->license);
        fprintf(f, "    BSD 2-Clause License\n\n    Copyright (c) 2022, Dimitris Kouzoupis\n\n"
                   "    Redistribution and use in source and binary forms, with or without\n"
                   "    modification, are permitted provided that the following conditions are met:\n\n"
                   "    1. Redistributions of source code must retain the above copyright notice, this\n"
                   "       list of conditions and the following disclaimer.\n\n"
                   "    2. Redistributions in binary form must reproduce the above copyright notice,\n"
                   "       this list of conditions and the following disclaimer in the documentation\n"
                   "       and/or other materials provided with the distribution.\n\n"
                   "    THIS SOFTWARE IS PROVIDED BY THE COPYRIGHT HOLDERS AND CONTRIBUTORS \"AS IS\"\n"
                   "    AND ANY EXPRESS OR IMPLIED WARRANTIES, INCLUDING, BUT NOT LIMITED TO, THE\n"
                   "    IMPLIED WARRANTIES OF MERCHANTABILITY AND FITNESS FOR A PARTICULAR PURPOSE ARE\n"
                   "    DISCLAIMED. IN NO EVENT SHALL THE COPYRIGHT HOLDER OR CONTRIBUTORS BE LIABLE\n"
                   "    FOR ANY DIRECT, INDIRECT, INCIDENTAL, SPECIAL, EXEMPLARY, OR CONSEQUENTIAL\n"
                   "    DAMAGES (INCLUDING, BUT NOT LIMITED TO, PROCUREMENT OF SUBSTITUTE GOODS OR\n"
                   "    SERVICES; LOSS OF USE, DATA, OR PROFITS; OR BUSINESS INTERRUPTION) HOWEVER\n"
                   "    CAUSED AND ON ANY THEORY OF LIABILITY, WHETHER IN CONTRACT, STRICT LIABILITY,\n"
                   "    OR TORT (INCLUDING NEGLIGENCE OR OTHERWISE) ARISING IN ANY WAY OUT OF THE USE\n"
                   "    OF THIS SOFTWARE, EVEN IF ADVISED OF THE POSSIBILITY OF SUCH DAMAGE.\n");
    } else {
        fprintf(f, "The file says: %s. See its source for the terms.\n",
                *t->license ? t->license : "no licence given");
    }
    return out_close(&o, err);
}

/* ---------------------------------------------------------------- the output directory */

static int is_import_file(const char *name)
{
    for (int i = 0; i < NIMPORT_FILES; i++)
        if (strcmp(name, IMPORT_FILES[i]) == 0)
            return 1;
    return 0;
}

int tto_out_ok(const char *dir, const char *format, int *earlier, EdError *err)
{
    *earlier = 0;
    struct stat sb;
    if (lstat(dir, &sb) != 0)
        return errno == ENOENT ? 0 : ed_fail(err, dir, 0, "cannot use as --out: %s", strerror(errno));
    if (S_ISLNK(sb.st_mode)) /* never followed: replacing it would empty the directory it points to */
        return ed_fail(err, dir, 0, "is a symbolic link: give the directory itself as --out; nothing written");
    if (!S_ISDIR(sb.st_mode))
        return ed_fail(err, dir, 0, "exists and is not a directory; nothing written");
    DIR *d = opendir(dir);
    if (!d)
        return ed_fail(err, dir, 0, "cannot read: %s", strerror(errno));
    int n = 0, foreign = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        n++;
        char p[ED_ERR_FILE];
        struct stat es; /* only regular files of an import's names: a FIFO, a link or a directory is not one */
        foreign |= !is_import_file(e->d_name) || ed_path(p, sizeof p, dir, e->d_name) != 0 || lstat(p, &es) != 0
                   || !S_ISREG(es.st_mode);
    }
    closedir(d);
    if (n == 0)
        return 0;
    char path[ED_ERR_FILE], first[128] = "";
    EdError ignored;
    FILE *f = !foreign && ed_path(path, sizeof path, dir, "line.ini") == 0 ? ed_open_regular(path, &ignored) : NULL;
    if (f) {
        if (!fgets(first, sizeof first, f))
            first[0] = '\0';
        fclose(f);
    }
    if (foreign || strncmp(first, IMPORT_PREFIX, sizeof IMPORT_PREFIX - 1) != 0)
        return ed_fail(err, dir, 0, "exists, is not empty and is not an earlier import (its line.ini would start "
                                    "'%s%s'%s); choose a new or empty --out; nothing written", IMPORT_PREFIX, format,
                       strcmp(format, "ttobench") == 0 ? " or '… railml'" : " or '… ttobench'");
    *earlier = 1;
    return 0;
}

static void remove_import_dir(const char *dir)
{
    char path[ED_ERR_FILE];
    for (int i = 0; i < NIMPORT_FILES; i++)
        if (ed_path(path, sizeof path, dir, IMPORT_FILES[i]) == 0)
            unlink(path);
    rmdir(dir);
}

/* the directory that holds dir, and dir's last name */
static void split_dir(const char *dir, char *parent, size_t np, char *base, size_t nb)
{
    char tmp[ED_ERR_FILE];
    ed_strlcpy(base, ed_dir_base(dir, tmp, sizeof tmp), nb);
    ed_strlcpy(parent, dir, np);
    size_t k = strlen(parent);
    while (k > 1 && parent[k - 1] == '/')
        parent[--k] = '\0';
    char *slash = strrchr(parent, '/');
    if (!slash)
        ed_strlcpy(parent, ".", np);
    else if (slash == parent)
        parent[1] = '\0';
    else
        *slash = '\0';
}

typedef struct TrackReadme { const TtoTrack *t; const TtoImportOptions *io; const Stock *st; const char *path; } TrackReadme;

/* The track file itself beside the line (TTO_SOURCE_FILE): what the line format cannot carry — a
 * curve's side, its clothoids as sections, the licence — kept for export (tto_export_line). */
static int copy_source(const char *from, const char *dir, EdError *err)
{
    FILE *in = ed_open_regular(from, err);
    if (!in)
        return -1;
    Out o;
    if (out_open(&o, dir, TTO_SOURCE_FILE, err) < 0) {
        fclose(in);
        return -1;
    }
    char buf[65536];
    size_t k;
    while ((k = fread(buf, 1, sizeof buf, in)) > 0)
        fwrite(buf, 1, k, o.f);
    int bad = ferror(in);
    fclose(in);
    if (bad) {
        out_close(&o, err);
        return ed_fail(err, from, 0, "read error");
    }
    return out_close(&o, err);
}

static int track_readme(void *ctx, const char *dir, const Line *l, const char *src, const TtoImportReport *r, EdError *err)
{
    const TrackReadme *c = ctx;
    return write_readme(dir, c->t, l, src, c->st, c->io, r, err) < 0 || copy_source(c->path, dir, err) < 0 ? -1 : 0;
}

/* where a row of the line made from the track came from: the field's JSON path in the file
 * (a journey's stations: not known, the made file's row is named) */
static int track_where(void *ctx, const char *file, int row, char *loc, size_t n)
{
    const TrackReadme *c = ctx;
    const TtoTrack *t = c->t;
    char p[96] = "";
    if (strcmp(file, "stations.csv") == 0 && !c->io->journey && row < t->nstops)
        sfmt(p, sizeof p, "stops.values[%d]", row);
    else if (strcmp(file, "profile.csv") == 0 && row == 0 && t->has_altitude)
        sfmt(p, sizeof p, "altitude.value");
    else if (strcmp(file, "profile.csv") == 0 && t->ngradients)
        sfmt(p, sizeof p, "gradients.values[%d]", row > 0 && row <= t->ngradients ? row - 1 : 0);
    else if (strcmp(file, "speed.csv") == 0 && row < t->nlimits)
        sfmt(p, sizeof p, "speed limits.values[%d]", row);
    else if (strcmp(file, "tunnels.csv") == 0 && row < t->ntunnels)
        sfmt(p, sizeof p, "tunnels.values[%d]", row);
    else if (strcmp(file, "curves.csv") == 0) { /* the section whose pieces hold the row */
        int k = 0;
        for (int i = 0; i < t->ncurves && !*p; i++) {
            TtoTrack one = *t;
            one.curves = &t->curves[i];
            one.ncurves = 1;
            double to = i + 1 < t->ncurves ? t->curves[i + 1].from_m : t->stops_m[t->nstops - 1];
            k += curve_rows(&one, to, c->io->piece_m, NULL, NULL);
            if (row < k)
                sfmt(p, sizeof p, "curvatures.values[%d]", i);
        }
    } else if (strcmp(file, "line.ini") == 0 || strcmp(file, "profile.csv") == 0)
        sfmt(p, sizeof p, "stops.values[%d]", t->nstops - 1); /* the length: the last stop */
    if (!*p)
        return 0;
    sfmt(loc, n, "%s: %s", c->path, p);
    return 1;
}

int tto_import(const char *json_path, const char *out_dir, const Stock *st, const SimOptions *opt,
               const TtoImportOptions *io, TtoImportReport *rep, EdError *err)
{
    memset(rep, 0, sizeof *rep);
    int earlier;
    TtoTrack t = {0};
    Line mem;
    /* DIR first (no reading a file for nothing); tto_read zeroes t even when it fails */
    int nskipped = 0;
    if (tto_out_ok(out_dir, "ttobench", &earlier, err) < 0 || tto_read(&t, json_path, err) < 0
        || track_line(&t, io, &mem, err) < 0) {
        tto_free(&t);
        return -1;
    }
    if (io->journey && read_journey(&t, io, &mem, &nskipped, err) < 0) {
        line_free(&mem);
        tto_free(&t);
        return -1;
    }
    rep->journey_skipped = nskipped;
    ed_strlcpy(rep->id, t.id, sizeof rep->id);
    rep->nstops = t.nstops;
    rep->ngradients = t.ngradients;
    rep->ncurve_sections = t.ncurves;
    rep->ncurve_rows = curve_rows(&t, t.stops_m[t.nstops - 1], io->piece_m, NULL, &rep->nclothoids);
    rep->ntunnels = t.ntunnels;
    TrackReadme rc = {&t, io, st, json_path};
    int r = tto_import_line(&mem, json_path, out_dir, st, opt, io, track_readme, track_where, &rc, rep, err);
    line_free(&mem);
    tto_free(&t);
    return r;
}

int tto_import_line(Line *mem, const char *src_path, const char *out_dir, const Stock *st, const SimOptions *opt,
                    const TtoImportOptions *io, TtoReadmeFn readme, TtoWhereFn where, void *readme_ctx,
                    TtoImportReport *rep, EdError *err)
{
    int earlier;
    if (tto_out_ok(out_dir, io->format, &earlier, err) < 0)
        return -1;
    char src[ED_ERR_FILE], tmp[ED_ERR_FILE];
    ed_strlcpy(src, ed_dir_base(src_path, tmp, sizeof tmp), sizeof src);
    for (char *q = src; *q; q++) /* one line in a CSV comment and the INI */
        if ((unsigned char)*q < 0x20)
            *q = '?';
    /* the figures of the report */
    rep->length_km = mem->length_km;
    rep->nlimits = mem->nlimits;
    rep->alt_min_m = rep->alt_max_m = mem->profile[0].altitude_m;
    for (int i = 1; i < mem->nprofile; i++) {
        rep->alt_min_m = fmin(rep->alt_min_m, mem->profile[i].altitude_m);
        rep->alt_max_m = fmax(rep->alt_max_m, mem->profile[i].altitude_m);
    }
    rep->limit_min_kmh = rep->limit_max_kmh = mem->limits[0].limit_kmh;
    for (int i = 1; i < mem->nlimits; i++) {
        rep->limit_min_kmh = fmin(rep->limit_min_kmh, mem->limits[i].limit_kmh);
        rep->limit_max_kmh = fmax(rep->limit_max_kmh, mem->limits[i].limit_kmh);
    }
    rep->replaced = earlier;

    /* into a temporary directory beside out_dir */
    char parent[ED_ERR_FILE], base[ED_ERR_FILE], work[ED_ERR_FILE], old[ED_ERR_FILE] = "";
    split_dir(out_dir, parent, sizeof parent, base, sizeof base);
    int rc = -1, made = 0;
    Line l;
    memset(&l, 0, sizeof l);
    Sim sim;
    if (ed_mkdir_p(parent, 0777) < 0) {
        ed_fail(err, parent, 0, "cannot create: %s", strerror(errno));
        goto done;
    }
    if (sfmt(work, sizeof work, "%s/.%s.import-XXXXXX", parent, base) >= (int)sizeof work) {
        ed_fail(err, out_dir, 0, "path too long");
        goto done;
    }
    if (!mkdtemp(work)) {
        ed_fail(err, parent, 0, "cannot create a directory: %s", strerror(errno));
        goto done;
    }
    made = 1;
    { /* mkdtemp makes it 0700: the line gets the mode of the --out it replaces, else the umask's */
        struct stat od;
        mode_t um = umask(0);
        umask(um);
        chmod(work, lstat(out_dir, &od) == 0 && S_ISDIR(od.st_mode) ? (od.st_mode & 07777) : (0777 & ~um));
    }
    if (write_line(mem, work, src, io, err) < 0)
        goto done;
    /* what the loader reads of it, driven flatout: the running times of the timetable */
    if (line_load(&l, work, err) < 0)
        goto done;
    if (flatout(&l, st, opt, &sim, 0, src_path, err) < 0)
        goto done;
    if (!io->journey) /* a journey's windows are the timetable */
        make_timetable(mem, &sim, io);
    rep->fastest_s = sim.s.t_s;
    sim_free(&sim);
    line_free(&l);
    if (write_stations(mem, work, src, io, err) < 0 || line_load(&l, work, err) < 0)
        goto done;
    /* the line as written, on its timetable */
    if (flatout(&l, st, opt, &sim, 1, src_path, err) < 0)
        goto done;
    rep->flatout_time_s = sim.s.t_s;
    rep->flatout_fuel_l = sim.s.fuel_l;
    rep->scheduled_s = l.stations[l.nstations - 1].arrive_s - l.stations[0].depart_s;
    sim_free(&sim);
    if (readme(readme_ctx, work, &l, src, rep, err) < 0)
        goto done;
    /* in place: over an empty directory at once; an earlier import moved aside first */
    if (earlier) {
        sfmt(old, sizeof old, "%s/.%s.old-%ld", parent, base, (long)getpid());
        if (rename(out_dir, old) < 0) {
            ed_fail(err, out_dir, 0, "cannot replace: %s", strerror(errno));
            goto done;
        }
    }
    if (rename(work, out_dir) < 0) {
        ed_fail(err, out_dir, 0, "cannot write: %s", strerror(errno));
        if (earlier)
            rename(old, out_dir);
        goto done;
    }
    made = 0;
    if (earlier)
        remove_import_dir(old);
    rc = 0;
done:
    if (made)
        remove_import_dir(work);
    line_free(&l);
    size_t wl = strlen(work);
    if (rc < 0 && made && wl && strncmp(err->file, work, wl) == 0 && err->file[wl] == '/') {
        /* never the temporary directory (gone now): the user's input — the element, the JSON
         * path — that the failing row was made from, else which file of the line made from it */
        char what[ED_ERR_MSG], part[ED_ERR_FILE], loc[ED_ERR_FILE];
        const char *file = err->file + wl + 1;
        ed_strlcpy(what, err->msg, sizeof what);
        /* every CSV written has a comment and a header line: data row 0 is line 3; line.ini is the line as a whole */
        int ini = strcmp(file, "line.ini") == 0, row = ini ? -1 : err->line - 3;
        if (where && (ini || row >= 0) && where(readme_ctx, file, row, loc, sizeof loc) > 0) {
            ed_fail(err, "", 0, "%.200s: %.400s", loc, what);
        } else {
            if (err->line > 0)
                snprintf(part, sizeof part, "%.100s line %d", file, err->line);
            else
                snprintf(part, sizeof part, "%.100s", file);
            ed_fail(err, src_path, 0, "the line made from it (its %s): %.300s", part, what);
        }
    }
    return rc;
}

/* ---------------------------------------------------------------- export */

/* a number to cJSON, rounded to `step` (positions to 0.1 mm print as 49.6, not 49.599999999999994) */
static cJSON *num(double v, double step) { return cJSON_CreateNumber(step > 0 ? round(v / step) * step : v); }

static cJSON *pair(double a, double b, double step_b)
{
    cJSON *p = cJSON_CreateArray();
    cJSON_AddItemToArray(p, num(a, 1e-4));
    cJSON_AddItemToArray(p, num(b, step_b));
    return p;
}

static cJSON *units2(const char *k1, const char *u1, const char *k2, const char *u2)
{
    cJSON *u = cJSON_CreateObject();
    cJSON_AddStringToObject(u, k1, u1);
    cJSON_AddStringToObject(u, k2, u2);
    return u;
}

static void sanitize_id(const char *in, char *out, size_t n)
{
    size_t k = 0;
    for (; *in && k + 1 < n; in++)
        out[k++] = ((*in >= 'a' && *in <= 'z') || (*in >= 'A' && *in <= 'Z') || (*in >= '0' && *in <= '9')) ? *in : '_';
    out[k] = '\0';
    if (!k)
        ed_strlcpy(out, "unnamed", n);
}

/* A TTOBench file's metadata.  TTOBench names a file by its id (its validators refuse a file
 * whose name is not `ID.json`): the id is the written file's own name, without .json and with
 * anything but letters, digits and _ made _ (a file named so passes; another's id is its name's
 * nearest id). */
static cJSON *metadata(const char *path, const char *created, const char *note, const char *license)
{
    cJSON *md = cJSON_CreateObject();
    char sid[128], base[ED_ERR_FILE];
    ed_strlcpy(base, ed_dir_base(path, sid, sizeof sid), sizeof base);
    size_t k = strlen(base);
    if (k > 5 && strcmp(base + k - 5, ".json") == 0)
        base[k - 5] = 0;
    sanitize_id(base, sid, sizeof sid);
    cJSON_AddStringToObject(md, "id", sid);
    cJSON_AddStringToObject(md, "library version", "TTOBench v1.2");
    cJSON_AddStringToObject(md, "created by", created);
    cJSON_AddStringToObject(md, "description", note);
    if (license && *license)
        cJSON_AddStringToObject(md, "license", license);
    return md;
}

/* o printed (indented) to path through a temporary file beside it; o deleted. */
static int write_json(cJSON *o, const char *path, EdError *err)
{
    char *text = cJSON_Print(o);
    cJSON_Delete(o);
    if (!text)
        return ed_fail(err, path, 0, "out of memory");
    OutFile out;
    if (outfile_open(&out, path) < 0) {
        free(text);
        return ed_fail(err, path, 0, "cannot write: %s", outfile_error(&out));
    }
    int bad = fputs(text, out.fp) < 0 || fputc('\n', out.fp) < 0;
    free(text);
    if (bad) {
        outfile_abort(&out);
        return ed_fail(err, path, 0, "cannot write: write error");
    }
    if (outfile_close(&out) < 0)
        return ed_fail(err, path, 0, "cannot write: %s", strerror(errno));
    return 0;
}

/* signed radius: negative for a left-hand curve when the line's headings say so */
static double signed_radius(const Line *l, const LineCurve *c)
{
    if (l->nheadings == 0)
        return c->radius_m;
    double before = line_heading_deg(l, fmax(0, c->from_km - 1e-6)), after = line_heading_deg(l, c->to_km);
    double d = fmod(after - before + 540.0, 360.0) - 180.0;
    return d < 0 ? -c->radius_m : c->radius_m;
}

/* The track an import of l copied beside it (TTO_SOURCE_FILE), when it still describes l: it
 * reads, and its curvatures cut as the import cuts them are l's curves row for row (a line whose
 * curves were edited since is exported from its curves).  1 with *t filled (tto_free it), or 0. */
static int source_track(const Line *l, TtoTrack *t)
{
    char path[ED_ERR_FILE];
    EdError e;
    if (ed_path(path, sizeof path, l->dir, TTO_SOURCE_FILE) < 0 || !ed_path_exists(path) || tto_read(t, path, &e) < 0)
        return 0;
    TtoImportOptions io;
    tto_import_defaults(&io);
    double L = t->stops_m[t->nstops - 1];
    int n = curve_rows(t, L, io.piece_m, NULL, NULL), same = n == l->ncurves && fabs(L / 1000.0 - l->length_km) < 1e-6;
    LineCurve *rows = same && n ? calloc((size_t)n, sizeof *rows) : NULL;
    if (rows)
        curve_rows(t, L, io.piece_m, rows, NULL);
    for (int i = 0; same && i < n; i++)
        same = rows && fabs(rows[i].from_km - l->curves[i].from_km) < 1e-6 && fabs(rows[i].to_km - l->curves[i].to_km) < 1e-6
               && fabs(rows[i].radius_m - l->curves[i].radius_m) < 1e-6 * rows[i].radius_m;
    free(rows);
    if (!same || t->ncurves == 0)
        tto_free(t);
    return same && t->ncurves > 0;
}

int tto_export_line(const Line *l, const char *path, EdError *err)
{
    char note[1024], created[256];
    sfmt(note, sizeof note,
             "ecodrive line '%s' (%s). Stops are its scheduled stops; not carried by TTOBench: the timetable "
             "(times, dwells), station names, timing points (stop = no), kilometre posts, headings and wind%s%s; "
             "a curve's side comes from the line's headings (right-hand when it has none).",
             l->id, l->name, l->ntunnels ? ", tunnels (no cross section known)" : "",
             l->ncurves ? "" : "");
    sfmt(created, sizeof created, "ecodrive export ttobench --line %s", l->id);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "metadata", metadata(path, created, note, NULL));
    cJSON *alt = cJSON_AddObjectToObject(o, "altitude");
    cJSON_AddStringToObject(alt, "unit", "m");
    cJSON_AddItemToObject(alt, "value", num(l->profile[0].altitude_m, 1e-6));
    cJSON *st = cJSON_AddObjectToObject(o, "stops");
    cJSON_AddStringToObject(st, "unit", "m");
    cJSON *sv = cJSON_AddArrayToObject(st, "values");
    for (int i = 0; i < l->nstations; i++)
        if (i == 0 || i == l->nstations - 1 || l->stations[i].stop)
            cJSON_AddItemToArray(sv, num(l->stations[i].km * 1000.0, 1e-4));
    cJSON *sl = cJSON_AddObjectToObject(o, "speed limits");
    cJSON_AddItemToObject(sl, "units", units2("position", "m", "velocity", "km/h"));
    cJSON *lv = cJSON_AddArrayToObject(sl, "values");
    for (int i = 0; i < l->nlimits; i++)
        if (i == 0 || l->limits[i].limit_kmh != l->limits[i - 1].limit_kmh)
            cJSON_AddItemToArray(lv, pair(l->limits[i].km * 1000.0, l->limits[i].limit_kmh, 0));
    cJSON *gr = cJSON_AddObjectToObject(o, "gradients");
    cJSON_AddItemToObject(gr, "units", units2("position", "m", "slope", "permil"));
    cJSON *gv = cJSON_AddArrayToObject(gr, "values");
    double prev = NAN;
    for (int i = 0; i + 1 < l->nprofile; i++) {
        const LineProfilePt *a = &l->profile[i], *b = &l->profile[i + 1];
        double g = round((b->altitude_m - a->altitude_m) / (b->km - a->km) * 1e9) / 1e9; /* m/km = ‰ */
        if (g != prev)
            cJSON_AddItemToArray(gv, pair(a->km * 1000.0, g, 0));
        prev = g;
    }
    TtoTrack src;
    int from_src = source_track(l, &src);
    if (from_src) { /* the imported track's own sections: their sides, clothoids and count */
        cJSON *cu = cJSON_AddObjectToObject(o, "curvatures");
        cJSON *u = units2("position", "m", "radius at start", "m");
        cJSON_AddStringToObject(u, "radius at end", "m");
        cJSON_AddItemToObject(cu, "units", u);
        cJSON *cv = cJSON_AddArrayToObject(cu, "values");
        for (int i = 0; i < src.ncurves; i++) {
            const TtoCurve *c = &src.curves[i];
            cJSON *s = cJSON_CreateArray();
            cJSON_AddItemToArray(s, cJSON_CreateNumber(c->from_m));
            cJSON_AddItemToArray(s, c->r_start_m ? cJSON_CreateNumber(c->r_start_m) : cJSON_CreateString("infinity"));
            cJSON_AddItemToArray(s, c->r_end_m ? cJSON_CreateNumber(c->r_end_m) : cJSON_CreateString("infinity"));
            cJSON_AddItemToArray(cv, s);
        }
        if (*src.license)
            cJSON_AddStringToObject(cJSON_GetObjectItemCaseSensitive(o, "metadata"), "license", src.license);
        tto_free(&src);
    } else if (l->ncurves) {
        cJSON *cu = cJSON_AddObjectToObject(o, "curvatures");
        cJSON *u = units2("position", "m", "radius at start", "m");
        cJSON_AddStringToObject(u, "radius at end", "m");
        cJSON_AddItemToObject(cu, "units", u);
        cJSON *cv = cJSON_AddArrayToObject(cu, "values");
        double at = 0; /* where the track so far is described to */
        for (int i = 0; i < l->ncurves; i++) {
            const LineCurve *c = &l->curves[i];
            if (c->from_km > at + 1e-9) {
                cJSON *s = cJSON_CreateArray();
                cJSON_AddItemToArray(s, num(at * 1000.0, 1e-4));
                cJSON_AddItemToArray(s, cJSON_CreateString("infinity"));
                cJSON_AddItemToArray(s, cJSON_CreateString("infinity"));
                cJSON_AddItemToArray(cv, s);
            }
            double r = signed_radius(l, c);
            cJSON *s = cJSON_CreateArray();
            cJSON_AddItemToArray(s, num(c->from_km * 1000.0, 1e-4));
            cJSON_AddItemToArray(s, num(r, 1e-6));
            cJSON_AddItemToArray(s, num(r, 1e-6));
            cJSON_AddItemToArray(cv, s);
            at = c->to_km;
        }
        if (at < l->length_km - 1e-9) {
            cJSON *s = cJSON_CreateArray();
            cJSON_AddItemToArray(s, num(at * 1000.0, 1e-4));
            cJSON_AddItemToArray(s, cJSON_CreateString("infinity"));
            cJSON_AddItemToArray(s, cJSON_CreateString("infinity"));
            cJSON_AddItemToArray(cv, s);
        }
    }
    return write_json(o, path, err);
}

static void add_value(cJSON *o, const char *key, const char *unit, double v, double step)
{
    cJSON *x = cJSON_AddObjectToObject(o, key);
    cJSON_AddStringToObject(x, "unit", unit);
    cJSON_AddItemToObject(x, "value", num(v, step));
}

int tto_export_stock(const Stock *s, const char *path, EdError *err)
{
    double fmax_kN = 0, pmax_kW = 0;
    for (int n = 1; n <= STOCK_NOTCHES; n++)
        for (double v = 0; v <= s->max_speed_kmh + 1e-9; v += 0.1) {
            double f = stock_effort_kN(s, n, v);
            fmax_kN = fmax(fmax_kN, f);
            pmax_kW = fmax(pmax_kW, f * v / 3.6); /* kN · m/s */
        }
    char note[1024], created[256];
    sfmt(note, sizeof note,
             "ecodrive stock '%s' (%s), %d engines. TTOBench carries the length, mass, rho, maximum traction force and "
             "power (notch 6 at the wheel), brake force, top speed and Davis r0 r1 r2. It cannot carry: the "
             "tractive effort per notch (traction.csv: %d notches x %d speeds), the notch fuel tables per gear "
             "(fuel.csv: rpm and l/h per notch, idle included, shift to gear 2 at %g km/h), brake positions, "
             "CO2 and price per litre, and the stock's default effects. No regenerative braking (hydrodynamic "
             "transmission): TTOBench requires 'max reg braking force' and 'max reg braking power' strictly "
             "positive, so they are the least it takes, 1 N and 1 W (nothing to recover), and the whole "
             "service brake is 'max pn braking force'; no efficiencies, as a diesel's fuel use is not one "
             "efficiency; no 'max acceleration' or 'max deceleration' (the stock has no comfort limits: "
             "harsh braking below %g m/s2 is an advice, not a limit).",
             s->id, s->name, s->engines, STOCK_NOTCHES, s->nte, s->gear2_from_kmh, 0.5);
    sfmt(created, sizeof created, "ecodrive export ttobench --stock %s", s->id);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "metadata", metadata(path, created, note, NULL));
    add_value(o, "length", "m", s->length_m, 1e-6);
    add_value(o, "mass", "kg", s->mass_t * 1000.0, 1e-3);
    add_value(o, "rho", "%", 100.0 * s->rotating_mass_t / s->mass_t, 1e-6);
    add_value(o, "max traction power", "kW", pmax_kW, 1e-3);
    add_value(o, "max reg braking power", "W", 1, 0);
    add_value(o, "max traction force", "kN", fmax_kN, 1e-6);
    add_value(o, "max reg braking force", "N", 1, 0);
    add_value(o, "max pn braking force", "kN", s->brake_max_kN, 1e-6);
    add_value(o, "max speed", "km/h", s->max_speed_kmh, 1e-6);
    add_value(o, "rolling resistance r0", "kN", s->a_kN, 0);
    add_value(o, "rolling resistance r1", "kN/(km/h)", s->b_kN_per_kmh, 0);
    add_value(o, "rolling resistance r2", "kN/(km/h)^2", s->c_kN_per_kmh2, 0);
    return write_json(o, path, err);
}
