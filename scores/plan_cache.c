/* plan_cache.c — the score's reference plan kept once computed (see plan_cache.h). */
#include "plan_cache.h"

#include "../src/fnv.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Bump when what an entry means changes without the model id changing. */
#define PLAN_CACHE_FORMAT "ecodrive-plan-cache 1"

#ifndef ED_MODEL_ID /* the Makefile passes a hash of the model's sources; another build never reuses */
#define ED_MODEL_ID "build " __DATE__ " " __TIME__
#endif

/* the compiler and the flags that change floating-point code */
#if defined(__OPTIMIZE__)
#define ED_OPT_TAG "O"
#else
#define ED_OPT_TAG "O0"
#endif
#if defined(__SANITIZE_ADDRESS__)
#define ED_SAN_TAG "+asan"
#else
#define ED_SAN_TAG ""
#endif
#ifdef __VERSION__
#define ED_CC_TAG __VERSION__
#else
#define ED_CC_TAG "cc"
#endif

/* append to key at *w; -1 when it does not fit */
static int put(char *key, size_t n, size_t *w, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static int put(char *key, size_t n, size_t *w, const char *fmt, ...)
{
    if (*w >= n)
        return -1;
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(key + *w, n - *w, fmt, ap);
    va_end(ap);
    if (k < 0 || (size_t)k >= n - *w)
        return -1;
    *w += (size_t)k;
    return 0;
}

const char *plan_cache_model_id(void)
{
    return ED_MODEL_ID " cc " ED_CC_TAG " " ED_OPT_TAG ED_SAN_TAG;
}

int plan_cache_key(char *key, size_t n, const Line *line, const Stock *stock, const SimOptions *o,
                   const OptimizeOptions *oo)
{
    size_t w = 0;
    if (n)
        key[0] = 0;
    if (put(key, n, &w, "%s;model %s;cc %s %s%s;sizes %zu %zu %zu;line %016llx;stock %016llx", PLAN_CACHE_FORMAT,
            ED_MODEL_ID, ED_CC_TAG, ED_OPT_TAG, ED_SAN_TAG, sizeof(SimOptions), sizeof(OptimizeOptions),
            sizeof(EffectInst), line->hash, stock->hash)
            < 0
        || put(key, n, &w, ";dx %a;nx %d;alarm %a;dwell %a;stop_tol %a;late_tol %a;over_tol %a;weather %d", o->dx_km,
               o->nx, o->decel_alarm_ms2, o->min_dwell_s, o->stop_tolerance_m, o->late_tolerance_s,
               o->overspeed_tolerance_kmh, o->has_weather)
               < 0)
        return -1;
    if (o->has_weather && put(key, n, &w, " %a %a", o->wind_kmh, o->wind_from_deg) < 0)
        return -1;
    if (put(key, n, &w, ";effects %d", o->effects.n) < 0)
        return -1;
    for (int i = 0; i < o->effects.n; i++) {
        const EffectInst *e = &o->effects.e[i];
        if (put(key, n, &w, " %s(", e->def ? e->def->name : "?") < 0)
            return -1;
        int np = e->def ? e->def->nparams : EFFECT_MAX_PARAMS;
        for (int k = 0; k < np; k++)
            if (put(key, n, &w, "%s%a", k ? "," : "", e->p[k]) < 0)
                return -1;
        if (put(key, n, &w, ")") < 0)
            return -1;
    }
    return put(key, n, &w, ";optimize margin %a dv %a tol %a early %a from %d to %d", oo->margin_pct, oo->dv_kmh,
               oo->time_tol_s, oo->early_tol_s, oo->from_station, oo->to_station);
}

int plan_cache_dir(char *buf, size_t n)
{
    const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    int w;
    if (xdg && *xdg)
        w = snprintf(buf, n, "%s/ecodrive", xdg);
    else if (home && *home)
        w = snprintf(buf, n, "%s/.cache/ecodrive", home);
    else
        return -1;
    return w < 0 || (size_t)w >= n ? -1 : 0;
}

int plan_cache_file(char *buf, size_t n, const char *dir, const char *key)
{
    uint64_t h = ed_fnv1a(ED_FNV_OFFSET, key, strlen(key));
    int w = snprintf(buf, n, "%s/plan-%016llx.txt", dir, (unsigned long long)h);
    return w < 0 || (size_t)w >= n ? -1 : 0;
}

static int valid(const PlanResult *r)
{
    return isfinite(r->fuel_l) && r->fuel_l > 0 && (r->ok == 0 || r->ok == 1);
}

/* ---- in the store ---- */

static const char create_sql[] = "CREATE TABLE IF NOT EXISTS " PLAN_CACHE_TABLE " ("
                                 " key    TEXT PRIMARY KEY," /* plan_cache_key */
                                 " fuel_l REAL NOT NULL,"
                                 " ok     INTEGER NOT NULL)";

/* The row of key in a cache table (sql: SELECT … WHERE key = ?1), stepped onto it: the statement
 * (finalize it), or NULL when there is none.  No table yet (never written, or a store from
 * before): the prepare fails, a miss. */
static sqlite3_stmt *select_key(Store *st, const char *sql, const char *key)
{
    sqlite3 *db = st ? store_db(st) : NULL;
    sqlite3_stmt *q;
    if (!db || sqlite3_prepare_v2(db, sql, -1, &q, NULL) != SQLITE_OK)
        return NULL;
    if (sqlite3_bind_text(q, 1, key, -1, SQLITE_STATIC) == SQLITE_OK && sqlite3_step(q) == SQLITE_ROW)
        return q;
    sqlite3_finalize(q);
    return NULL;
}

static int cache_get(Store *st, const char *key, PlanResult *out)
{
    sqlite3_stmt *q = select_key(st, "SELECT fuel_l, ok FROM " PLAN_CACHE_TABLE " WHERE key = ?1", key);
    if (!q)
        return 0;
    int found = 0;
    if (sqlite3_column_type(q, 0) == SQLITE_FLOAT && sqlite3_column_type(q, 1) == SQLITE_INTEGER) {
        PlanResult r = {sqlite3_column_double(q, 0), (int)sqlite3_column_int64(q, 1)};
        if (sqlite3_column_int64(q, 1) == r.ok && valid(&r)) {
            *out = r;
            found = 1;
        }
    }
    sqlite3_finalize(q);
    return found;
}

static int cache_put(Store *st, const char *key, const PlanResult *in)
{
    sqlite3 *db = store_db(st);
    sqlite3_stmt *q;
    if (!db || sqlite3_exec(db, create_sql, NULL, NULL, NULL) != SQLITE_OK
        || sqlite3_prepare_v2(db, "INSERT OR REPLACE INTO " PLAN_CACHE_TABLE " (key, fuel_l, ok) VALUES (?1, ?2, ?3)",
                              -1, &q, NULL)
               != SQLITE_OK)
        return -1;
    int rc = sqlite3_bind_text(q, 1, key, -1, SQLITE_STATIC) == SQLITE_OK
                     && sqlite3_bind_double(q, 2, in->fuel_l) == SQLITE_OK
                     && sqlite3_bind_int(q, 3, in->ok) == SQLITE_OK && sqlite3_step(q) == SQLITE_DONE
                 ? 0
                 : -1;
    sqlite3_finalize(q);
    return rc;
}

/* ---- the plan's points, in the store ----
 * blob: double PTS_CHECK, double n, fuel_l, ok, then n × (km, time_s, speed_kmh, notch, fuel_l) */

#define PTS_CHECK 1234.5678 /* read back as written only in this byte order and format */
#define PTS_HEAD  4
#define PTS_EACH  5

static const char pts_create_sql[] = "CREATE TABLE IF NOT EXISTS " PLAN_CACHE_PTS_TABLE " ("
                                     " key TEXT PRIMARY KEY," /* plan_cache_key */
                                     " pts BLOB NOT NULL)";

int plan_cache_get_points(Store *st, const char *key, OptimizePoint **pts, int *n, PlanResult *res)
{
    *pts = NULL;
    *n = 0;
    sqlite3_stmt *q = select_key(st, "SELECT pts FROM " PLAN_CACHE_PTS_TABLE " WHERE key = ?1", key);
    if (!q)
        return 0;
    int found = 0;
    if (sqlite3_column_type(q, 0) == SQLITE_BLOB) {
        const unsigned char *b = sqlite3_column_blob(q, 0);
        size_t len = (size_t)sqlite3_column_bytes(q, 0);
        double h[PTS_HEAD];
        if (b && len >= sizeof h) {
            memcpy(h, b, sizeof h);
            PlanResult r = {h[2], h[3] == 1.0 ? 1 : h[3] == 0.0 ? 0 : -1};
            size_t m = h[1] >= 1 && h[1] <= 1e7 && h[1] == floor(h[1]) ? (size_t)h[1] : 0;
            OptimizePoint *p = m && h[0] == PTS_CHECK && valid(&r) && len == sizeof h + m * PTS_EACH * sizeof(double)
                                   ? malloc(m * sizeof *p)
                                   : NULL;
            int ok = p != NULL;
            for (size_t i = 0; ok && i < m; i++) {
                double v[PTS_EACH];
                memcpy(v, b + sizeof h + i * sizeof v, sizeof v);
                for (int k = 0; k < PTS_EACH; k++)
                    ok = ok && isfinite(v[k]);
                p[i] = (OptimizePoint){v[0], v[1], v[2], v[3], v[4]};
                ok = ok && (i == 0 || v[0] >= p[i - 1].km);
            }
            if (ok) {
                *pts = p;
                *n = (int)m;
                *res = r;
                found = 1;
            } else {
                free(p);
            }
        }
    }
    sqlite3_finalize(q);
    return found;
}

int plan_cache_put_points(Store *st, const char *key, const OptimizePoint *pts, int n, const PlanResult *res)
{
    sqlite3 *db = st ? store_db(st) : NULL;
    if (!db || n <= 0 || !valid(res) || strchr(key, '\n'))
        return -1;
    size_t len = (PTS_HEAD + (size_t)n * PTS_EACH) * sizeof(double);
    double *b = malloc(len);
    if (!b)
        return -1;
    b[0] = PTS_CHECK;
    b[1] = n;
    b[2] = res->fuel_l;
    b[3] = res->ok;
    for (int i = 0; i < n; i++) {
        double *v = b + PTS_HEAD + (size_t)i * PTS_EACH;
        v[0] = pts[i].km;
        v[1] = pts[i].time_s;
        v[2] = pts[i].speed_kmh;
        v[3] = pts[i].notch;
        v[4] = pts[i].fuel_l;
    }
    sqlite3_stmt *q;
    int rc = -1;
    if (sqlite3_exec(db, pts_create_sql, NULL, NULL, NULL) == SQLITE_OK
        && sqlite3_prepare_v2(db, "INSERT OR REPLACE INTO " PLAN_CACHE_PTS_TABLE " (key, pts) VALUES (?1, ?2)", -1,
                              &q, NULL)
               == SQLITE_OK) {
        rc = sqlite3_bind_text(q, 1, key, -1, SQLITE_STATIC) == SQLITE_OK
                     && sqlite3_bind_blob(q, 2, b, (int)len, SQLITE_STATIC) == SQLITE_OK
                     && sqlite3_step(q) == SQLITE_DONE
                 ? 0
                 : -1;
        sqlite3_finalize(q);
    }
    free(b);
    return rc;
}

/* ---- in a file ----
 * ecodrive-plan-cache 1\n key=<key>\n fuel_l=<%a>\n ok=<0|1>\n end\n  (no spaces), nothing else */

#define FILE_MAX (PLAN_CACHE_KEY_MAX + 256)

static int file_get(const char *dir, const char *key, PlanResult *out)
{
    char path[1024];
    if (plan_cache_file(path, sizeof path, dir, key) < 0)
        return 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    char *buf = malloc(FILE_MAX + 1);
    size_t n = buf ? fread(buf, 1, FILE_MAX + 1, f) : 0;
    fclose(f);
    int found = 0;
    if (buf && n <= FILE_MAX) {
        buf[n] = 0;
        size_t hl = strlen(PLAN_CACHE_FORMAT "\nkey="), kl = strlen(key);
        const char *p = buf;
        if (memchr(buf, 0, n) == NULL && n > hl + kl && memcmp(p, PLAN_CACHE_FORMAT "\nkey=", hl) == 0
            && memcmp(p + hl, key, kl) == 0 && strncmp(p + hl + kl, "\nfuel_l=", 8) == 0) {
            p += hl + kl + 8;
            char *end;
            errno = 0;
            double fuel = strtod(p, &end);
            PlanResult r = {fuel, -1};
            if (end != p && errno == 0) {
                if (strcmp(end, "\nok=1\nend\n") == 0)
                    r.ok = 1;
                else if (strcmp(end, "\nok=0\nend\n") == 0)
                    r.ok = 0;
            }
            if (valid(&r)) {
                *out = r;
                found = 1;
            }
        }
    }
    free(buf);
    return found;
}

/* mkdir -p of dir (0700: it is the user's cache); 0 or -1 */
static int make_dir(const char *dir)
{
    char p[1024];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof p)
        return -1;
    memcpy(p, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (p[i] != '/' && p[i] != 0)
            continue;
        char c = p[i];
        p[i] = 0;
        if (mkdir(p, 0700) < 0 && errno != EEXIST)
            return -1;
        p[i] = c;
    }
    struct stat sb;
    return stat(dir, &sb) == 0 && S_ISDIR(sb.st_mode) ? 0 : -1;
}

static int file_put(const char *dir, const char *key, const PlanResult *in)
{
    char path[1024], tmp[1100];
    if (plan_cache_file(path, sizeof path, dir, key) < 0 || make_dir(dir) < 0)
        return -1;
    int w = snprintf(tmp, sizeof tmp, "%s.XXXXXX", path);
    if (w < 0 || (size_t)w >= sizeof tmp)
        return -1;
    int fd = mkstemp(tmp);
    if (fd < 0)
        return -1;
    FILE *f = fdopen(fd, "wb");
    if (!f) {
        close(fd);
        unlink(tmp);
        return -1;
    }
    int ok = fprintf(f, "%s\nkey=%s\nfuel_l=%a\nok=%d\nend\n", PLAN_CACHE_FORMAT, key, in->fuel_l, in->ok) > 0;
    ok = fclose(f) == 0 && ok;
    /* rename is atomic: a reader sees the old entry or the new one, never half of one */
    if (!ok || rename(tmp, path) < 0) {
        unlink(tmp);
        return -1;
    }
    return 0;
}

/* ---- the two together ---- */

int plan_cache_get(Store *st, const char *dir, const char *key, PlanResult *out)
{
    if (st)
        return cache_get(st, key, out);
    return dir ? file_get(dir, key, out) : 0;
}

int plan_cache_put(Store *st, const char *dir, const char *key, const PlanResult *in)
{
    if (!valid(in) || strchr(key, '\n'))
        return -1;
    if (st)
        return cache_put(st, key, in);
    return dir ? file_put(dir, key, in) : -1;
}
