/* store.c — the score store (see store.h). */
#include "store.h"

#include "../src/report.h"
#include "schema.h"

#include <errno.h>
#include <math.h>
#include <sqlite3.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

struct Store {
    sqlite3      *db;
    char          path[ED_ERR_FILE];
    sqlite3_stmt *ins_run, *ins_timing, *ins_event;
    long          drained;           /* pending runs written by store_open */
    char          notice[2 * ED_ERR_MSG];
};

static const char *const mode_names[] = {"cab", "script", "driver-model", "replay", "optimizer"};
static const char *const status_names[] = {"finished", "aborted", "stalled"};

const char *store_mode_name(RunMode m)
{
    return (unsigned)m < sizeof mode_names / sizeof mode_names[0] ? mode_names[m] : "?";
}

const char *store_status_name(RunStatus s)
{
    return (unsigned)s < sizeof status_names / sizeof status_names[0] ? status_names[s] : "?";
}

int store_mode_parse(const char *s, RunMode *m)
{
    for (int i = 0; s && i < (int)(sizeof mode_names / sizeof mode_names[0]); i++)
        if (strcmp(s, mode_names[i]) == 0) {
            *m = (RunMode)i;
            return 0;
        }
    return -1;
}

int store_status_parse(const char *s, RunStatus *st)
{
    for (int i = 0; s && i < (int)(sizeof status_names / sizeof status_names[0]); i++)
        if (strcmp(s, status_names[i]) == 0) {
            *st = (RunStatus)i;
            return 0;
        }
    return -1;
}

int store_name_ok(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    if (!p)
        return 0;
    while (*p) {
        unsigned c = *p;
        int n;
        unsigned cp;
        if (c < 0x80) {
            if (c < 0x20 || c == 0x7f)
                return 0;
            p++;
            continue;
        }
        if ((c & 0xe0) == 0xc0) { n = 1; cp = c & 0x1f; }
        else if ((c & 0xf0) == 0xe0) { n = 2; cp = c & 0x0f; }
        else if ((c & 0xf8) == 0xf0) { n = 3; cp = c & 0x07; }
        else return 0;
        for (int i = 1; i <= n; i++) {
            if ((p[i] & 0xc0) != 0x80)
                return 0;
            cp = (cp << 6) | (p[i] & 0x3f);
        }
        /* overlong forms, surrogates, beyond U+10FFFF, C1 controls */
        if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) || cp > 0x10ffff
            || (cp >= 0xd800 && cp <= 0xdfff) || (cp >= 0x80 && cp < 0xa0))
            return 0;
        p += n + 1;
    }
    return 1;
}

int store_new_id(char out[STORE_ID_LEN + 1])
{
    unsigned char b[16];
    if (getentropy(b, sizeof b) != 0)
        return -1;
    for (int i = 0; i < 16; i++)
        snprintf(out + 2 * i, 3, "%02x", b[i]);
    return 0;
}

void store_hash_hex(unsigned long long h, char out[17])
{
    snprintf(out, 17, "%016llx", h);
}

static int is_hex(const char *s, size_t n_exact)
{
    size_t n = 0;
    for (; s[n]; n++)
        if (!((s[n] >= '0' && s[n] <= '9') || (s[n] >= 'a' && s[n] <= 'f')))
            return 0;
    return n_exact ? n == n_exact : 1;
}

/* ---- trace ---- */

static void put_u32(unsigned char *p, uint32_t v)
{
    p[0] = v & 0xff; p[1] = (v >> 8) & 0xff; p[2] = (v >> 16) & 0xff; p[3] = (v >> 24) & 0xff;
}
static void put_u16(unsigned char *p, uint16_t v)
{
    p[0] = v & 0xff; p[1] = (v >> 8) & 0xff;
}
static uint32_t get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static uint16_t get_u16(const unsigned char *p)
{
    return (uint16_t)(p[0] | p[1] << 8);
}

static double clampd(double v, double lo, double hi)
{
    return isnan(v) ? lo : v < lo ? lo : v > hi ? hi : v;
}

int store_trace_row(void *ctx, const Sim *sim, const SimRow *row)
{
    (void)sim;
    RunTrace *t = ctx;
    if (t->failed)
        return 0;
    if (t->len + STORE_TRACE_REC > t->cap) {
        size_t cap = t->cap ? t->cap * 2 : 4096 * STORE_TRACE_REC;
        unsigned char *b = realloc(t->buf, cap);
        if (!b) {
            t->failed = 1;
            return 0;
        }
        t->buf = b;
        t->cap = cap;
    }
    unsigned char *p = t->buf + t->len;
    put_u32(p, (uint32_t)lround(clampd(row->km * 1000.0, 0, 4e9)));
    put_u32(p + 4, (uint32_t)lround(clampd(row->time_s * 10.0, 0, 4e9)));
    put_u16(p + 8, (uint16_t)lround(clampd(row->speed_kmh * 100.0, 0, 65535)));
    put_u16(p + 10, (uint16_t)(int16_t)lround(clampd(row->notch * 100.0, -32768, 32767)));
    t->len += STORE_TRACE_REC;
    return 0;
}

void store_trace_free(RunTrace *t)
{
    if (!t)
        return;
    free(t->buf);
    memset(t, 0, sizeof *t);
}

int store_trace_get(const unsigned char *buf, size_t len, size_t i, double *km, double *time_s,
                    double *speed_kmh, double *notch)
{
    if (!buf || i >= len / STORE_TRACE_REC)
        return -1;
    const unsigned char *p = buf + i * STORE_TRACE_REC;
    *km = get_u32(p) / 1000.0;
    *time_s = get_u32(p + 4) / 10.0;
    *speed_kmh = get_u16(p + 8) / 100.0;
    *notch = (int16_t)get_u16(p + 10) / 100.0;
    return 0;
}

/* ---- records ---- */

RunStatus store_status_from_sim(const Sim *sim)
{
    switch (sim->end_status) {
    case SIM_FINISHED: return RUN_FINISHED;
    case SIM_STALLED: return RUN_STALLED;
    default: return RUN_ABORTED;
    }
}

void store_record_free(RunRecord *r)
{
    if (!r)
        return;
    free(r->timing);
    free(r->events);
    free(r->trace);
    memset(r, 0, sizeof *r);
}

static void iso_now(char out[32])
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    struct tm tm;
    gmtime_r(&ts.tv_sec, &tm);
    size_t n = strftime(out, 32, "%Y-%m-%dT%H:%M:%S", &tm);
    int ms = (int)(ts.tv_nsec / 1000000L) % 1000;
    snprintf(out + n, 32 - n, ".%03dZ", ms < 0 ? 0 : ms);
}

static void parts_clear(ScoreParts *p)
{
    memset(p, 0, sizeof *p);
    p->score = NAN;
    p->ref_fuel_l = NAN;
    ed_strlcpy(p->ref_kind, "none", sizeof p->ref_kind);
}

int store_record_from_sim(RunRecord *r, const Sim *sim, const char *driver, RunMode mode,
                          RunStatus status, RunTrace *t, EdError *err)
{
    memset(r, 0, sizeof *r);
    if (!driver || !*driver || strlen(driver) >= STORE_DRIVER_MAX || !store_name_ok(driver))
        return ed_fail(err, "", 0, "driver name must be 1 … %d bytes of UTF-8 text without control characters",
                       STORE_DRIVER_MAX - 1);
    if (store_new_id(r->id) < 0)
        return ed_fail(err, "", 0, "no random source for a run id: %s", strerror(errno));
    const Line *l = sim->m.line;
    const Stock *s = sim->m.stock;
    ed_strlcpy(r->driver, driver, sizeof r->driver);
    ed_strlcpy(r->line_id, l->id, sizeof r->line_id);
    ed_strlcpy(r->stock_id, s->id, sizeof r->stock_id);
    store_hash_hex(l->hash, r->line_hash);
    store_hash_hex(s->hash, r->stock_hash);
    iso_now(r->date);
    r->mode = mode;
    r->status = status;
    RunTotals tt;
    report_totals(sim, &tt);
    r->time_s = tt.time_s;
    r->distance_km = tt.distance_km;
    r->fuel_l = tt.fuel_l;
    r->fuel_l_per_km = tt.fuel_l_per_km;
    r->co2_kg = tt.co2_kg;
    r->cost = tt.cost;
    r->delay_s = tt.delay_s;
    r->overspeed_events = tt.overspeed_events;
    r->decel_events = tt.decel_events;
    r->late_events = tt.late_events;
    r->missed_stops = tt.missed_stops;
    r->overspeed_kmh_km = tt.overspeed_kmh_km;
    parts_clear(&r->parts);

    int nt = l->nstations > 1 ? l->nstations - 1 : 0;
    r->timing = calloc(nt ? (size_t)nt : 1, sizeof *r->timing);
    r->events = calloc(sim->nevents ? (size_t)sim->nevents : 1, sizeof *r->events);
    if (!r->timing || !r->events) {
        store_record_free(r);
        return ed_fail(err, "", 0, "out of memory");
    }
    for (int i = 0; i < nt; i++) {
        const LineStation *ls = &l->stations[i + 1];
        const TimingResult *tr = &sim->timing[i + 1];
        RunTiming *rt = &r->timing[i];
        rt->idx = i + 1;
        ed_strlcpy(rt->station, ls->name, sizeof rt->station);
        rt->km = ls->km;
        rt->stop = ls->stop;
        rt->scheduled_s = ls->has_arrive ? ls->arrive_s : ls->depart_s;
        rt->reached = tr->reached;
        rt->stopped = tr->reached && tr->stopped;
        rt->actual_s = tr->reached ? tr->actual_s : NAN;
        rt->delay_s = tr->reached ? tr->delay_s : NAN;
        rt->stop_error_m = rt->stopped ? tr->stop_error_m : NAN;
    }
    r->ntiming = nt;
    for (int i = 0; i < sim->nevents; i++) {
        const SimEvent *e = &sim->events[i];
        r->events[i] = (RunEvent){e->kind, e->station, e->km, e->time_s, e->value, e->value2};
    }
    r->nevents = sim->nevents;
    if (t && !t->failed && t->len) {
        r->trace = t->buf;
        r->trace_len = t->len;
        t->buf = NULL;
        t->len = t->cap = 0;
    }
    return 0;
}

/* ---- opening ---- */

static int db_fail(Store *st, EdError *err, const char *what)
{
    return ed_fail(err, st->path, 0, "%s: %s", what, sqlite3_errmsg(st->db));
}

int store_default_path(char *buf, size_t n, EdError *err)
{
    const char *env = getenv("ECODRIVE_DB");
    if (env && *env) {
        if (ed_strlcpy(buf, env, n) >= n)
            return ed_fail(err, "", 0, "$ECODRIVE_DB is too long");
        return 0;
    }
    char dir[ED_ERR_FILE];
    const char *xdg = getenv("XDG_DATA_HOME"), *home = getenv("HOME");
    if (xdg && *xdg)
        snprintf(dir, sizeof dir, "%s", xdg);
    else if (home && *home)
        snprintf(dir, sizeof dir, "%s/.local/share", home);
    else
        return ed_fail(err, "", 0, "no store location: set $ECODRIVE_DB or $HOME, or give --db FILE");
    /* mkdir -p of dir/ecodrive, one component at a time */
    char path[ED_ERR_FILE];
    if ((size_t)snprintf(path, sizeof path, "%s/ecodrive", dir) >= sizeof path)
        return ed_fail(err, "", 0, "store directory path too long");
    for (char *p = path + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        if (mkdir(path, 0755) != 0 && errno != EEXIST)
            return ed_fail(err, path, 0, "cannot create directory: %s", strerror(errno));
        *p = '/';
    }
    if (mkdir(path, 0755) != 0 && errno != EEXIST)
        return ed_fail(err, path, 0, "cannot create directory: %s", strerror(errno));
    if ((size_t)snprintf(buf, n, "%s/scores.db", path) >= n)
        return ed_fail(err, "", 0, "store path too long");
    return 0;
}

/* "INSERT INTO t(a,b,…) VALUES(?1,?2,…)" from our own column list. */
static int prepare_insert(Store *st, const char *table, const char *const *cols, const char *verb,
                          sqlite3_stmt **out)
{
    char sql[2048];
    size_t n = (size_t)snprintf(sql, sizeof sql, "%s INTO %s(", verb, table);
    int k = 0;
    for (; cols[k]; k++)
        n += (size_t)snprintf(sql + n, sizeof sql - n, "%s%s", k ? "," : "", cols[k]);
    n += (size_t)snprintf(sql + n, sizeof sql - n, ") VALUES(");
    for (int i = 0; i < k; i++)
        n += (size_t)snprintf(sql + n, sizeof sql - n, "%s?%d", i ? "," : "", i + 1);
    snprintf(sql + n, sizeof sql - n, ")");
    return sqlite3_prepare_v3(st->db, sql, -1, SQLITE_PREPARE_PERSISTENT, out, NULL) == SQLITE_OK ? 0 : -1;
}

int store_open(Store **out, const char *path, EdError *err)
{
    *out = NULL;
    Store *st = calloc(1, sizeof *st);
    if (!st)
        return ed_fail(err, path, 0, "out of memory");
    ed_strlcpy(st->path, path, sizeof st->path);
    int rc = sqlite3_open_v2(path, &st->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL);
    if (rc != SQLITE_OK) {
        if (st->db)
            db_fail(st, err, "cannot open the score store");
        else
            ed_fail(err, path, 0, "cannot open the score store: out of memory");
        store_close(st);
        return -1;
    }
    sqlite3_extended_result_codes(st->db, 1);
    sqlite3_busy_timeout(st->db, 10000);
    /* a WAL-mode switch needs a moment of exclusivity: retry a busy one */
    sqlite3_stmt *q = NULL;
    int ok = 0;
    for (int tries = 0; tries < 200 && !ok; tries++) {
        if (sqlite3_prepare_v2(st->db, "PRAGMA journal_mode=WAL", -1, &q, NULL) != SQLITE_OK)
            break;
        rc = sqlite3_step(q);
        if (rc == SQLITE_ROW) {
            const char *m = (const char *)sqlite3_column_text(q, 0);
            ok = m && strcmp(m, "wal") == 0 ? 1 : -1;
        }
        sqlite3_finalize(q);
        q = NULL;
        if (ok == -1 || (rc & 0xff) != SQLITE_BUSY)
            break;
        sqlite3_sleep(50);
    }
    if (ok != 1) {
        if (ok == -1 || rc == SQLITE_ROW)
            ed_fail(err, path, 0, "cannot switch the score store to WAL mode");
        else
            db_fail(st, err, "cannot open the score store");
        store_close(st);
        return -1;
    }
    if (sqlite3_exec(st->db, "PRAGMA foreign_keys=ON; PRAGMA synchronous=FULL; PRAGMA mmap_size=268435456", NULL, NULL, NULL) != SQLITE_OK) {
        db_fail(st, err, "cannot set up the score store");
        store_close(st);
        return -1;
    }
    if (schema_migrate(st->db, path, err) < 0) {
        store_close(st);
        return -1;
    }
    if (prepare_insert(st, "runs", schema_run_columns, "INSERT", &st->ins_run) < 0
        || prepare_insert(st, "timing", schema_timing_columns, "INSERT", &st->ins_timing) < 0
        || prepare_insert(st, "events", schema_event_columns, "INSERT", &st->ins_event) < 0) {
        db_fail(st, err, "preparing the store's statements");
        store_close(st);
        return -1;
    }
    /* runs kept when the store could not be written: in now, best effort */
    store_drain_pending(st, &st->drained, st->notice, sizeof st->notice);
    *out = st;
    return 0;
}

const char *store_notice(const Store *st)
{
    return st->notice;
}

long store_drained(const Store *st)
{
    return st->drained;
}

int store_has_run(Store *st, const char *id)
{
    sqlite3_stmt *s;
    if (sqlite3_prepare_v2(st->db, "SELECT 1 FROM runs WHERE id=?1", -1, &s, NULL) != SQLITE_OK)
        return -1;
    sqlite3_bind_text(s, 1, id, -1, SQLITE_TRANSIENT);
    int rc = sqlite3_step(s);
    sqlite3_finalize(s);
    return rc == SQLITE_ROW ? 1 : rc == SQLITE_DONE ? 0 : -1;
}

void store_close(Store *st)
{
    if (!st)
        return;
    sqlite3_finalize(st->ins_run);
    sqlite3_finalize(st->ins_timing);
    sqlite3_finalize(st->ins_event);
    sqlite3_close_v2(st->db);
    free(st);
}

sqlite3 *store_db(Store *st)
{
    return st->db;
}

const char *store_path(const Store *st)
{
    return st->path;
}

/* ---- writing ---- */

static void bind_num(sqlite3_stmt *s, int i, double v)
{
    if (isnan(v) || isinf(v))
        sqlite3_bind_null(s, i);
    else
        sqlite3_bind_double(s, i, v);
}

static int step_done(sqlite3_stmt *s)
{
    int rc = sqlite3_step(s);
    sqlite3_reset(s);
    sqlite3_clear_bindings(s);
    return rc == SQLITE_DONE ? 0 : -1;
}

static int bind_run(sqlite3_stmt *s, const RunRecord *r)
{
    const ScoreParts *p = &r->parts;
    int i = 0;
    sqlite3_bind_text(s, ++i, r->id, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, ++i, r->driver, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, ++i, r->line_id, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, ++i, r->line_hash, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, ++i, r->stock_id, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, ++i, r->stock_hash, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, ++i, r->date, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, ++i, store_mode_name(r->mode), -1, SQLITE_STATIC);
    sqlite3_bind_text(s, ++i, store_status_name(r->status), -1, SQLITE_STATIC);
    bind_num(s, ++i, r->time_s);
    bind_num(s, ++i, r->distance_km);
    bind_num(s, ++i, r->fuel_l);
    bind_num(s, ++i, r->fuel_l_per_km);
    bind_num(s, ++i, r->co2_kg);
    bind_num(s, ++i, r->cost);
    bind_num(s, ++i, r->delay_s);
    sqlite3_bind_int(s, ++i, r->on_time);
    sqlite3_bind_int(s, ++i, r->overspeed_events);
    sqlite3_bind_int(s, ++i, r->decel_events);
    sqlite3_bind_int(s, ++i, r->late_events);
    sqlite3_bind_int(s, ++i, r->missed_stops);
    bind_num(s, ++i, r->overspeed_kmh_km);
    bind_num(s, ++i, p->score);
    sqlite3_bind_text(s, ++i, p->ref_kind, -1, SQLITE_STATIC);
    bind_num(s, ++i, p->ref_fuel_l);
    sqlite3_bind_text(s, ++i, p->policy_hash, -1, SQLITE_STATIC);
    bind_num(s, ++i, p->fuel_bonus);
    bind_num(s, ++i, p->fuel_penalty);
    bind_num(s, ++i, p->late_penalty);
    bind_num(s, ++i, p->early_penalty);
    bind_num(s, ++i, p->overspeed_penalty);
    bind_num(s, ++i, p->braking_penalty);
    bind_num(s, ++i, p->stop_penalty);
    bind_num(s, ++i, p->missed_penalty);
    bind_num(s, ++i, p->unreached_penalty);
    sqlite3_bind_int(s, ++i, r->ntiming);
    sqlite3_bind_int(s, ++i, r->nevents);
    if (r->trace && r->trace_len) {
        sqlite3_bind_text(s, ++i, STORE_TRACE_FORMAT, -1, SQLITE_STATIC);
        sqlite3_bind_blob64(s, ++i, r->trace, r->trace_len, SQLITE_STATIC);
    } else {
        sqlite3_bind_null(s, ++i);
        sqlite3_bind_null(s, ++i);
    }
    return i;
}

int store_add_run(Store *st, const RunRecord *r, EdError *err)
{
    if (!is_hex(r->id, STORE_ID_LEN))
        return ed_fail(err, st->path, 0, "run id '%.40s' is not %d hex digits", r->id, STORE_ID_LEN);
    if (!*r->driver || !store_name_ok(r->driver))
        return ed_fail(err, st->path, 0, "driver name is empty or not UTF-8 text");
    if (sqlite3_exec(st->db, "BEGIN IMMEDIATE", NULL, NULL, NULL) != SQLITE_OK)
        return db_fail(st, err, "cannot lock the score store to record a run");
    int n = bind_run(st->ins_run, r);
    if (n != sqlite3_bind_parameter_count(st->ins_run)) {
        ed_fail(err, st->path, 0, "internal: %d run columns bound, %d expected", n,
                sqlite3_bind_parameter_count(st->ins_run));
        goto fail;
    }
    if (step_done(st->ins_run) < 0) {
        db_fail(st, err, "recording the run");
        goto fail;
    }
    for (int k = 0; k < r->ntiming; k++) {
        const RunTiming *t = &r->timing[k];
        sqlite3_stmt *s = st->ins_timing;
        sqlite3_bind_text(s, 1, r->id, -1, SQLITE_STATIC);
        sqlite3_bind_int(s, 2, t->idx);
        sqlite3_bind_text(s, 3, t->station, -1, SQLITE_STATIC);
        sqlite3_bind_double(s, 4, t->km);
        sqlite3_bind_int(s, 5, t->stop);
        bind_num(s, 6, t->scheduled_s);
        bind_num(s, 7, t->reached ? t->actual_s : NAN);
        bind_num(s, 8, t->reached ? t->delay_s : NAN);
        sqlite3_bind_int(s, 9, t->stopped);
        bind_num(s, 10, t->stop_error_m);
        if (step_done(s) < 0) {
            db_fail(st, err, "recording the run's timing points");
            goto fail;
        }
    }
    for (int k = 0; k < r->nevents; k++) {
        const RunEvent *e = &r->events[k];
        sqlite3_stmt *s = st->ins_event;
        sqlite3_bind_text(s, 1, r->id, -1, SQLITE_STATIC);
        sqlite3_bind_int(s, 2, k);
        sqlite3_bind_text(s, 3, sim_event_name(e->kind), -1, SQLITE_STATIC);
        if (e->station >= 0)
            sqlite3_bind_int(s, 4, e->station);
        else
            sqlite3_bind_null(s, 4);
        bind_num(s, 5, e->km);
        bind_num(s, 6, e->time_s);
        bind_num(s, 7, e->value);
        bind_num(s, 8, e->value2);
        if (step_done(s) < 0) {
            db_fail(st, err, "recording the run's events");
            goto fail;
        }
    }
    if (sqlite3_exec(st->db, "COMMIT", NULL, NULL, NULL) != SQLITE_OK) {
        db_fail(st, err, "committing the run");
        goto fail;
    }
    return 0;
fail:
    sqlite3_reset(st->ins_run);
    sqlite3_clear_bindings(st->ins_run);
    sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
    return -1;
}

/* ---- reading ---- */

static double col_num(sqlite3_stmt *s, int i)
{
    return sqlite3_column_type(s, i) == SQLITE_NULL ? NAN : sqlite3_column_double(s, i);
}

static void col_text(sqlite3_stmt *s, int i, char *dst, size_t n)
{
    const char *t = (const char *)sqlite3_column_text(s, i);
    ed_strlcpy(dst, t ? t : "", n);
}

/* The select list of schema_run_columns (same order as bind_run), prefixed. */
static void run_cols_sql(char *buf, size_t n, const char *prefix, int with_trace)
{
    size_t k = 0;
    buf[0] = '\0';
    for (int i = 0; schema_run_columns[i]; i++) {
        const char *c = schema_run_columns[i];
        int skip = !with_trace && (!strcmp(c, "trace") || !strcmp(c, "trace_format"));
        k += (size_t)snprintf(buf + k, n - k, "%s%s%s", i ? "," : "", skip ? "NULL" : prefix, skip ? "" : c);
        if (k >= n)
            return;
    }
}

static int read_run_row(sqlite3_stmt *s, RunRecord *r)
{
    memset(r, 0, sizeof *r);
    ScoreParts *p = &r->parts;
    int i = 0;
    col_text(s, i++, r->id, sizeof r->id);
    col_text(s, i++, r->driver, sizeof r->driver);
    col_text(s, i++, r->line_id, sizeof r->line_id);
    col_text(s, i++, r->line_hash, sizeof r->line_hash);
    col_text(s, i++, r->stock_id, sizeof r->stock_id);
    col_text(s, i++, r->stock_hash, sizeof r->stock_hash);
    col_text(s, i++, r->date, sizeof r->date);
    char buf[32];
    col_text(s, i++, buf, sizeof buf);
    if (store_mode_parse(buf, &r->mode) < 0)
        r->mode = MODE_SCRIPT;
    col_text(s, i++, buf, sizeof buf);
    if (store_status_parse(buf, &r->status) < 0)
        r->status = RUN_ABORTED;
    r->time_s = col_num(s, i++);
    r->distance_km = col_num(s, i++);
    r->fuel_l = col_num(s, i++);
    r->fuel_l_per_km = col_num(s, i++);
    r->co2_kg = col_num(s, i++);
    r->cost = col_num(s, i++);
    r->delay_s = col_num(s, i++);
    r->on_time = sqlite3_column_int(s, i++);
    r->overspeed_events = sqlite3_column_int(s, i++);
    r->decel_events = sqlite3_column_int(s, i++);
    r->late_events = sqlite3_column_int(s, i++);
    r->missed_stops = sqlite3_column_int(s, i++);
    r->overspeed_kmh_km = col_num(s, i++);
    p->score = col_num(s, i++);
    col_text(s, i++, p->ref_kind, sizeof p->ref_kind);
    p->ref_fuel_l = col_num(s, i++);
    col_text(s, i++, p->policy_hash, sizeof p->policy_hash);
    p->fuel_bonus = col_num(s, i++);
    p->fuel_penalty = col_num(s, i++);
    p->late_penalty = col_num(s, i++);
    p->early_penalty = col_num(s, i++);
    p->overspeed_penalty = col_num(s, i++);
    p->braking_penalty = col_num(s, i++);
    p->stop_penalty = col_num(s, i++);
    p->missed_penalty = col_num(s, i++);
    p->unreached_penalty = col_num(s, i++);
    r->ntiming = sqlite3_column_int(s, i++);
    r->nevents = sqlite3_column_int(s, i++);
    i++; /* trace_format: only STORE_TRACE_FORMAT is written */
    int bytes = sqlite3_column_bytes(s, i);
    const void *blob = sqlite3_column_blob(s, i);
    if (blob && bytes > 0) {
        r->trace = malloc((size_t)bytes);
        if (!r->trace)
            return -1;
        memcpy(r->trace, blob, (size_t)bytes);
        r->trace_len = (size_t)bytes;
    }
    return 0;
}

double store_penalties(const ScoreParts *p)
{
    const double v[] = {p->fuel_penalty, p->late_penalty, p->early_penalty, p->overspeed_penalty,
                        p->braking_penalty, p->stop_penalty, p->missed_penalty, p->unreached_penalty};
    double sum = 0;
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!isnan(v[i]))
            sum += v[i];
    return sum;
}

void store_records_free(RunRecord *r, int n)
{
    if (!r)
        return;
    for (int i = 0; i < n; i++)
        store_record_free(&r[i]);
    free(r);
}

/* Step s to the end, collecting run rows (no arrays). */
static int collect_runs(Store *st, sqlite3_stmt *s, RunRecord **out, int *n, EdError *err)
{
    RunRecord *v = NULL;
    int cnt = 0, cap = 0, rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
        if (cnt == cap) {
            cap = cap ? cap * 2 : 32;
            RunRecord *nv = realloc(v, (size_t)cap * sizeof *v);
            if (!nv) {
                store_records_free(v, cnt);
                return ed_fail(err, st->path, 0, "out of memory");
            }
            v = nv;
        }
        if (read_run_row(s, &v[cnt]) < 0) {
            store_records_free(v, cnt);
            return ed_fail(err, st->path, 0, "out of memory");
        }
        cnt++;
    }
    if (rc != SQLITE_DONE) {
        store_records_free(v, cnt);
        return db_fail(st, err, "reading runs");
    }
    *out = v;
    *n = cnt;
    return 0;
}

int store_leaderboard(Store *st, const char *line_hash, const char *stock_hash, RunRecord **out, int *n,
                      EdError *err)
{
    *out = NULL;
    *n = 0;
    char cols[2048], sql[4096];
    run_cols_sql(cols, sizeof cols, "r.", 0);
    /* A skip-scan over runs_rank: the next driver after d.driver is one index
     * seek, and so is that driver's best run. */
    snprintf(sql, sizeof sql,
             "WITH RECURSIVE d(driver) AS ("
             " SELECT (SELECT min(driver) FROM runs WHERE line_hash=?1 AND stock_hash=?2 AND status='finished')"
             " UNION ALL"
             " SELECT (SELECT min(driver) FROM runs WHERE line_hash=?1 AND stock_hash=?2 AND status='finished'"
             "         AND driver > d.driver) FROM d WHERE d.driver IS NOT NULL)"
             " SELECT %s FROM d JOIN runs r ON r.rowid = (SELECT rowid FROM runs INDEXED BY runs_rank"
             "   WHERE line_hash=?1 AND stock_hash=?2 AND status='finished' AND driver=d.driver"
             "   ORDER BY score DESC, fuel_l ASC LIMIT 1)"
             " ORDER BY r.score DESC, r.fuel_l ASC, r.driver",
             cols);
    sqlite3_stmt *s;
    if (sqlite3_prepare_v2(st->db, sql, -1, &s, NULL) != SQLITE_OK)
        return db_fail(st, err, "preparing the leaderboard");
    sqlite3_bind_text(s, 1, line_hash, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, 2, stock_hash, -1, SQLITE_STATIC);
    int rc = collect_runs(st, s, out, n, err);
    sqlite3_finalize(s);
    return rc;
}

int store_list_runs(Store *st, const StoreFilter *f, RunRecord **out, int *n, EdError *err)
{
    *out = NULL;
    *n = 0;
    char cols[2048], sql[4096];
    run_cols_sql(cols, sizeof cols, "", 0);
    snprintf(sql, sizeof sql,
             "SELECT %s FROM runs WHERE (?1 IS NULL OR driver=?1) AND (?2 IS NULL OR line_hash=?2)"
             " AND (?3 IS NULL OR stock_hash=?3) ORDER BY %s date, rowid",
             cols, f->by_driver ? "driver," : "");
    sqlite3_stmt *s;
    if (sqlite3_prepare_v2(st->db, sql, -1, &s, NULL) != SQLITE_OK)
        return db_fail(st, err, "preparing the run list");
    if (f->driver)
        sqlite3_bind_text(s, 1, f->driver, -1, SQLITE_STATIC);
    if (f->line_hash)
        sqlite3_bind_text(s, 2, f->line_hash, -1, SQLITE_STATIC);
    if (f->stock_hash)
        sqlite3_bind_text(s, 3, f->stock_hash, -1, SQLITE_STATIC);
    int rc = collect_runs(st, s, out, n, err);
    sqlite3_finalize(s);
    return rc;
}

int store_event_parse(const char *s, SimEventKind *k)
{
    for (int i = 0; s && i <= EV_STALL; i++)
        if (strcmp(s, sim_event_name((SimEventKind)i)) == 0) {
            *k = (SimEventKind)i;
            return 0;
        }
    return -1;
}

int store_get_run(Store *st, const char *id, RunRecord *r, EdError *err)
{
    memset(r, 0, sizeof *r);
    size_t len = strlen(id);
    if (len < 6 || len > STORE_ID_LEN || !is_hex(id, 0))
        return ed_fail(err, st->path, 0, "run id '%.40s': expected 6 … 32 lower-case hex digits", id);
    char hi[STORE_ID_LEN + 2];
    snprintf(hi, sizeof hi, "%sg", id); /* every id with this prefix sorts below prefix+"g" */
    char cols[2048], sql[4096];
    run_cols_sql(cols, sizeof cols, "", 1);
    snprintf(sql, sizeof sql, "SELECT %s FROM runs WHERE id >= ?1 AND id < ?2 LIMIT 2", cols);
    sqlite3_stmt *s;
    if (sqlite3_prepare_v2(st->db, sql, -1, &s, NULL) != SQLITE_OK)
        return db_fail(st, err, "preparing the run query");
    sqlite3_bind_text(s, 1, id, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, 2, hi, -1, SQLITE_STATIC);
    int rc = sqlite3_step(s);
    if (rc != SQLITE_ROW) {
        sqlite3_finalize(s);
        if (rc == SQLITE_DONE) {
            ed_fail(err, st->path, 0, "no run %s", id);
            return 0;
        }
        return db_fail(st, err, "reading the run");
    }
    if (read_run_row(s, r) < 0) {
        sqlite3_finalize(s);
        store_record_free(r);
        return ed_fail(err, st->path, 0, "out of memory");
    }
    if (sqlite3_step(s) == SQLITE_ROW) {
        sqlite3_finalize(s);
        store_record_free(r);
        ed_fail(err, st->path, 0, "run id prefix %s is ambiguous; give more digits", id);
        return 0;
    }
    sqlite3_finalize(s);

    /* timing points and events */
    if (sqlite3_prepare_v2(st->db,
                           "SELECT idx, station, km, stop, scheduled_s, actual_s, delay_s, stopped, stop_error_m"
                           " FROM timing WHERE run_id=?1 ORDER BY idx",
                           -1, &s, NULL) != SQLITE_OK)
        goto dbfail;
    sqlite3_bind_text(s, 1, r->id, -1, SQLITE_STATIC);
    int cap = 0;
    r->ntiming = 0;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
        if (r->ntiming == cap) {
            cap = cap ? cap * 2 : 16;
            RunTiming *nt = realloc(r->timing, (size_t)cap * sizeof *nt);
            if (!nt)
                goto oom;
            r->timing = nt;
        }
        RunTiming *t = &r->timing[r->ntiming++];
        t->idx = sqlite3_column_int(s, 0);
        col_text(s, 1, t->station, sizeof t->station);
        t->km = col_num(s, 2);
        t->stop = sqlite3_column_int(s, 3);
        t->scheduled_s = col_num(s, 4);
        t->actual_s = col_num(s, 5);
        t->delay_s = col_num(s, 6);
        t->reached = sqlite3_column_type(s, 6) != SQLITE_NULL;
        t->stopped = sqlite3_column_int(s, 7);
        t->stop_error_m = col_num(s, 8);
    }
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE)
        goto dbfail;
    if (sqlite3_prepare_v2(st->db,
                           "SELECT kind, station, km, time_s, value, value2 FROM events WHERE run_id=?1 ORDER BY seq",
                           -1, &s, NULL) != SQLITE_OK)
        goto dbfail;
    sqlite3_bind_text(s, 1, r->id, -1, SQLITE_STATIC);
    cap = 0;
    r->nevents = 0;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
        if (r->nevents == cap) {
            cap = cap ? cap * 2 : 16;
            RunEvent *ne = realloc(r->events, (size_t)cap * sizeof *ne);
            if (!ne)
                goto oom;
            r->events = ne;
        }
        RunEvent *e = &r->events[r->nevents++];
        char kind[32];
        col_text(s, 0, kind, sizeof kind);
        if (store_event_parse(kind, &e->kind) < 0)
            e->kind = EV_TIMING;
        e->station = sqlite3_column_type(s, 1) == SQLITE_NULL ? -1 : sqlite3_column_int(s, 1);
        e->km = col_num(s, 2);
        e->time_s = col_num(s, 3);
        e->value = col_num(s, 4);
        e->value2 = col_num(s, 5);
    }
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE)
        goto dbfail;
    return 1;
oom:
    sqlite3_finalize(s);
    store_record_free(r);
    return ed_fail(err, st->path, 0, "out of memory");
dbfail:
    db_fail(st, err, "reading the run");
    store_record_free(r);
    return -1;
}

int store_best_on_time_fuel(Store *st, const char *line_hash, const char *stock_hash, double *fuel_l,
                            EdError *err)
{
    *fuel_l = NAN;
    sqlite3_stmt *s;
    if (sqlite3_prepare_v2(st->db,
                           "SELECT min(fuel_l) FROM runs WHERE line_hash=?1 AND stock_hash=?2"
                           " AND status='finished' AND on_time=1 AND fuel_l > 0",
                           -1, &s, NULL) != SQLITE_OK)
        return db_fail(st, err, "preparing the reference query");
    sqlite3_bind_text(s, 1, line_hash, -1, SQLITE_STATIC);
    sqlite3_bind_text(s, 2, stock_hash, -1, SQLITE_STATIC);
    int rc = sqlite3_step(s);
    if (rc == SQLITE_ROW)
        *fuel_l = col_num(s, 0);
    sqlite3_finalize(s);
    if (rc != SQLITE_ROW)
        return db_fail(st, err, "reading the reference");
    return 0;
}

static int count_of(sqlite3 *db, const char *sql, long *out)
{
    sqlite3_stmt *s;
    if (sqlite3_prepare_v2(db, sql, -1, &s, NULL) != SQLITE_OK)
        return -1;
    int rc = sqlite3_step(s);
    if (rc == SQLITE_ROW)
        *out = (long)sqlite3_column_int64(s, 0);
    sqlite3_finalize(s);
    return rc == SQLITE_ROW ? 0 : -1;
}

int store_counts(Store *st, long *runs, long *timing, long *events, EdError *err)
{
    if (count_of(st->db, "SELECT count(*) FROM runs", runs) < 0
        || count_of(st->db, "SELECT count(*) FROM timing", timing) < 0
        || count_of(st->db, "SELECT count(*) FROM events", events) < 0)
        return db_fail(st, err, "counting runs");
    return 0;
}

int store_check(Store *st, EdError *err)
{
    sqlite3_stmt *s;
    if (sqlite3_prepare_v2(st->db, "PRAGMA integrity_check", -1, &s, NULL) != SQLITE_OK)
        return db_fail(st, err, "checking the store");
    int rc = sqlite3_step(s);
    if (rc != SQLITE_ROW) {
        sqlite3_finalize(s);
        return db_fail(st, err, "checking the store");
    }
    const char *res = (const char *)sqlite3_column_text(s, 0);
    if (!res || strcmp(res, "ok") != 0) {
        ed_fail(err, st->path, 0, "integrity check: %.200s", res ? res : "?");
        sqlite3_finalize(s);
        return 1;
    }
    sqlite3_finalize(s);
    long bad = 0, orphans = 0;
    if (count_of(st->db,
                 "SELECT count(*) FROM runs WHERE n_events != (SELECT count(*) FROM events WHERE run_id = runs.id)"
                 " OR n_timing != (SELECT count(*) FROM timing WHERE run_id = runs.id)",
                 &bad) < 0
        || count_of(st->db,
                    "SELECT (SELECT count(*) FROM events WHERE run_id NOT IN (SELECT id FROM runs))"
                    " + (SELECT count(*) FROM timing WHERE run_id NOT IN (SELECT id FROM runs))",
                    &orphans) < 0)
        return db_fail(st, err, "checking the store");
    if (bad || orphans) {
        ed_fail(err, st->path, 0, "%ld runs with missing timing points or events, %ld rows without a run", bad,
                orphans);
        return 1;
    }
    return 0;
}

/* ---- the content hash: a canonical dump of every row, FNV-1a 64 ---- */

static void fnv(uint64_t *h, const void *p, size_t n)
{
    const unsigned char *b = p;
    uint64_t x = *h;
    for (size_t i = 0; i < n; i++)
        x = (x ^ b[i]) * 0x100000001b3ULL;
    *h = x;
}

static void fnv_str(uint64_t *h, const char *s)
{
    fnv(h, s, strlen(s));
}

/* <tag><len>:<bytes>; for text and blobs */
static void hash_sized(uint64_t *h, char tag, const void *p, int n)
{
    char buf[32];
    snprintf(buf, sizeof buf, "%c%d:", tag, n);
    fnv_str(h, buf);
    if (p)
        fnv(h, p, (size_t)n);
    fnv_str(h, ";");
}

/* One value, with its type: N; I<int>; F<%.17g>; T<len>:<bytes>; B<len>:<bytes>; */
static void hash_value(uint64_t *h, sqlite3_stmt *s, int i)
{
    char buf[64];
    switch (sqlite3_column_type(s, i)) {
    case SQLITE_NULL:
        fnv_str(h, "N;");
        break;
    case SQLITE_INTEGER:
        snprintf(buf, sizeof buf, "I%lld;", (long long)sqlite3_column_int64(s, i));
        fnv_str(h, buf);
        break;
    case SQLITE_FLOAT:
        snprintf(buf, sizeof buf, "F%.17g;", sqlite3_column_double(s, i));
        fnv_str(h, buf);
        break;
    case SQLITE_TEXT: {
        const void *t = sqlite3_column_text(s, i); /* the bytes before their length, as SQLite asks */
        hash_sized(h, 'T', t, sqlite3_column_bytes(s, i));
        break;
    }
    default: {
        const void *b = sqlite3_column_blob(s, i);
        hash_sized(h, 'B', b, sqlite3_column_bytes(s, i));
        break;
    }
    }
}

/* Hash "table NAME\n" and every row of `SELECT cols FROM table tail` (id bound to
 * ?1 when not NULL), one line per row. Returns 0 or -1 (SQLite error). */
static int hash_rows(sqlite3 *db, const char *table, const char *const *cols, const char *tail, const char *id,
                     uint64_t *h)
{
    char sql[2048];
    size_t n = (size_t)snprintf(sql, sizeof sql, "SELECT ");
    for (int k = 0; cols[k]; k++)
        n += (size_t)snprintf(sql + n, sizeof sql - n, "%s%s", k ? "," : "", cols[k]);
    snprintf(sql + n, sizeof sql - n, " FROM %s %s", table, tail);
    sqlite3_stmt *s;
    if (sqlite3_prepare_v2(db, sql, -1, &s, NULL) != SQLITE_OK)
        return -1;
    if (id)
        sqlite3_bind_text(s, 1, id, -1, SQLITE_TRANSIENT);
    fnv_str(h, "table ");
    fnv_str(h, table);
    fnv_str(h, "\n");
    int rc, nc = sqlite3_column_count(s);
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
        for (int i = 0; i < nc; i++)
            hash_value(h, s, i);
        fnv_str(h, "\n");
    }
    sqlite3_finalize(s);
    return rc == SQLITE_DONE ? 0 : -1;
}

/* Every row of the three tables, or (id not NULL) of one run, in key order. */
static int hash_content(sqlite3 *db, const char *id, uint64_t *h)
{
    if (id)
        return hash_rows(db, "runs", schema_run_columns, "WHERE id=?1", id, h) < 0
                       || hash_rows(db, "timing", schema_timing_columns, "WHERE run_id=?1 ORDER BY idx", id, h) < 0
                       || hash_rows(db, "events", schema_event_columns, "WHERE run_id=?1 ORDER BY seq", id, h) < 0
                   ? -1
                   : 0;
    return hash_rows(db, "runs", schema_run_columns, "ORDER BY id", NULL, h) < 0
                   || hash_rows(db, "timing", schema_timing_columns, "ORDER BY run_id, idx", NULL, h) < 0
                   || hash_rows(db, "events", schema_event_columns, "ORDER BY run_id, seq", NULL, h) < 0
               ? -1
               : 0;
}

int store_content_hash(Store *st, char out[17], EdError *err)
{
    int v;
    if (schema_version(st->db, st->path, &v, err) < 0)
        return -1;
    char head[64];
    snprintf(head, sizeof head, "ecodrive-store user_version=%d\n", v);
    uint64_t h = 0xcbf29ce484222325ULL;
    fnv_str(&h, head);
    /* one read transaction: a consistent snapshot even while others write */
    if (sqlite3_exec(st->db, "BEGIN", NULL, NULL, NULL) != SQLITE_OK)
        return db_fail(st, err, "hashing the store");
    int rc = hash_content(st->db, NULL, &h);
    if (rc < 0)
        db_fail(st, err, "hashing the store");
    sqlite3_exec(st->db, "COMMIT", NULL, NULL, NULL);
    if (rc < 0)
        return -1;
    store_hash_hex((unsigned long long)h, out);
    return 0;
}

/* ---- import: another store is untrusted input ---- */

static int col_index(const char *const *cols, const char *name)
{
    for (int i = 0; cols[i]; i++)
        if (strcmp(cols[i], name) == 0)
            return i;
    return -1;
}

/* A text value of column `name`: not NULL unless nullable, no NUL bytes, < max
 * bytes, UTF-8 without control characters.  Returns 0 with *out (NULL for a
 * NULL), or -1 with why filled. */
static int text_col(sqlite3_stmt *s, const char *const *cols, const char *name, size_t max, int nullable,
                    const char **out, char *why, size_t whyn)
{
    int i = col_index(cols, name);
    int type = sqlite3_column_type(s, i);
    *out = NULL;
    if (type == SQLITE_NULL) {
        if (nullable)
            return 0;
        snprintf(why, whyn, "%s is NULL", name);
        return -1;
    }
    if (type != SQLITE_TEXT) {
        snprintf(why, whyn, "%s is not text", name);
        return -1;
    }
    const char *t = (const char *)sqlite3_column_text(s, i);
    size_t n = (size_t)sqlite3_column_bytes(s, i);
    if (!t) {
        snprintf(why, whyn, "%s: out of memory", name);
        return -1;
    }
    if (n >= max) {
        snprintf(why, whyn, "%s is %zu bytes long, at most %zu allowed", name, n, max - 1);
        return -1;
    }
    if (strlen(t) != n || !store_name_ok(t)) {
        snprintf(why, whyn, "%s is not UTF-8 text without control characters", name);
        return -1;
    }
    *out = t;
    return 0;
}

static int is_number_or_null(sqlite3_stmt *s, int i)
{
    int t = sqlite3_column_type(s, i);
    return t == SQLITE_NULL || t == SQLITE_INTEGER || t == SQLITE_FLOAT;
}

/* Check one runs row of the other store; on success the counts it announces.
 * On failure why says which value is wrong. */
static int check_run_row(sqlite3_stmt *s, long *n_timing, long *n_events, char *why, size_t n)
{
    const char *const *c = schema_run_columns;
    const char *id, *driver, *x, *lh, *sh, *mode, *status, *ph, *tf;
    if (text_col(s, c, "id", STORE_ID_LEN + 1, 0, &id, why, n) < 0)
        return -1;
    if (!is_hex(id, STORE_ID_LEN))
        return snprintf(why, n, "id is not %d lower-case hex digits", STORE_ID_LEN), -1;
    if (text_col(s, c, "driver", STORE_DRIVER_MAX, 0, &driver, why, n) < 0)
        return -1;
    if (!*driver)
        return snprintf(why, n, "driver is empty"), -1;
    if (text_col(s, c, "line_id", STORE_NAME_MAX, 0, &x, why, n) < 0
        || text_col(s, c, "stock_id", STORE_NAME_MAX, 0, &x, why, n) < 0
        || text_col(s, c, "date", 32, 0, &x, why, n) < 0 || text_col(s, c, "line_hash", 17, 0, &lh, why, n) < 0
        || text_col(s, c, "stock_hash", 17, 0, &sh, why, n) < 0 || text_col(s, c, "mode", 32, 0, &mode, why, n) < 0
        || text_col(s, c, "status", 32, 0, &status, why, n) < 0
        || text_col(s, c, "ref_kind", 16, 1, &x, why, n) < 0
        || text_col(s, c, "policy_hash", 17, 1, &ph, why, n) < 0
        || text_col(s, c, "trace_format", 32, 1, &tf, why, n) < 0)
        return -1;
    if (!is_hex(lh, 16) || !(*sh == '\0' || is_hex(sh, 16)) || (ph && !is_hex(ph, 0)))
        return snprintf(why, n, "line_hash, stock_hash or policy_hash is not hex"), -1;
    RunMode m;
    RunStatus stt;
    if (store_mode_parse(mode, &m) < 0 || store_status_parse(status, &stt) < 0)
        return snprintf(why, n, "unknown mode or status"), -1;
    int ti = col_index(c, "trace");
    int tt = sqlite3_column_type(s, ti);
    if (tt != SQLITE_NULL) {
        if (tt != SQLITE_BLOB || !tf || strcmp(tf, STORE_TRACE_FORMAT) != 0)
            return snprintf(why, n, "trace is not a %s blob", STORE_TRACE_FORMAT), -1;
        int bytes = sqlite3_column_bytes(s, ti);
        if (bytes % STORE_TRACE_REC != 0 || bytes > STORE_TRACE_MAX)
            return snprintf(why, n, "trace of %d bytes is not whole %d-byte records of at most %d bytes", bytes,
                            STORE_TRACE_REC, STORE_TRACE_MAX),
                   -1;
    } else if (tf) {
        return snprintf(why, n, "trace_format without a trace"), -1;
    }
    for (int i = 0; c[i]; i++) {
        const char *name = c[i];
        int textual = !strcmp(name, "id") || !strcmp(name, "driver") || !strcmp(name, "line_id")
                      || !strcmp(name, "line_hash") || !strcmp(name, "stock_id") || !strcmp(name, "stock_hash")
                      || !strcmp(name, "date") || !strcmp(name, "mode") || !strcmp(name, "status")
                      || !strcmp(name, "ref_kind") || !strcmp(name, "policy_hash")
                      || !strcmp(name, "trace_format") || !strcmp(name, "trace");
        if (!textual && !is_number_or_null(s, i))
            return snprintf(why, n, "%s is not a number", name), -1;
    }
    int nti = col_index(c, "n_timing"), nei = col_index(c, "n_events");
    if (sqlite3_column_type(s, nti) != SQLITE_INTEGER || sqlite3_column_type(s, nei) != SQLITE_INTEGER)
        return snprintf(why, n, "n_timing or n_events is not an integer"), -1;
    *n_timing = (long)sqlite3_column_int64(s, nti);
    *n_events = (long)sqlite3_column_int64(s, nei);
    if (*n_timing < 0 || *n_timing > 100000 || *n_events < 0 || *n_events > 10000000)
        return snprintf(why, n, "n_timing or n_events out of range"), -1;
    return 0;
}

static int check_timing_row(sqlite3_stmt *s)
{
    char why[8];
    const char *const *c = schema_timing_columns;
    const char *x;
    if (text_col(s, c, "station", STORE_NAME_MAX, 0, &x, why, sizeof why) < 0
        || sqlite3_column_type(s, col_index(c, "idx")) != SQLITE_INTEGER)
        return -1;
    for (int i = 0; c[i]; i++)
        if (strcmp(c[i], "run_id") && strcmp(c[i], "station") && !is_number_or_null(s, i))
            return -1;
    return 0;
}

static int check_event_row(sqlite3_stmt *s)
{
    char why[8];
    const char *const *c = schema_event_columns;
    const char *kind;
    SimEventKind k;
    if (text_col(s, c, "kind", 32, 0, &kind, why, sizeof why) < 0 || store_event_parse(kind, &k) < 0
        || sqlite3_column_type(s, col_index(c, "seq")) != SQLITE_INTEGER)
        return -1;
    for (int i = 0; c[i]; i++)
        if (strcmp(c[i], "run_id") && strcmp(c[i], "kind") && !is_number_or_null(s, i))
            return -1;
    return 0;
}

static int prepare_select(sqlite3 *db, const char *table, const char *const *cols, const char *tail,
                          sqlite3_stmt **out)
{
    char sql[2048];
    size_t n = (size_t)snprintf(sql, sizeof sql, "SELECT ");
    for (int k = 0; cols[k]; k++)
        n += (size_t)snprintf(sql + n, sizeof sql - n, "%s%s", k ? "," : "", cols[k]);
    snprintf(sql + n, sizeof sql - n, " FROM %s %s", table, tail);
    return sqlite3_prepare_v2(db, sql, -1, out, NULL) == SQLITE_OK ? 0 : -1;
}

/* Copy the current row of from into the insert statement ins, value by value. */
static int copy_row(sqlite3_stmt *from, sqlite3_stmt *ins)
{
    int n = sqlite3_column_count(from);
    for (int i = 0; i < n; i++)
        if (sqlite3_bind_value(ins, i + 1, sqlite3_column_value(from, i)) != SQLITE_OK)
            return -1;
    return step_done(ins);
}

/* Before any value is read: the size of every trace and driver name, from the
 * record headers only (typeof / length of a blob does not load it), so a file
 * with a huge value is refused without holding it in memory. */
static int check_sizes(sqlite3 *o, const char *path, EdError *err)
{
    sqlite3_stmt *s;
    if (sqlite3_prepare_v2(o,
                           "SELECT rowid, typeof(trace), length(trace), typeof(driver),"
                           " length(CAST(substr(driver, 1, ?1) AS BLOB)) FROM runs ORDER BY rowid",
                           -1, &s, NULL) != SQLITE_OK)
        return ed_fail(err, path, 0, "reading the store: %s", sqlite3_errmsg(o));
    sqlite3_bind_int(s, 1, STORE_DRIVER_MAX);
    int rc;
    long nrow = 0;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
        nrow++;
        const char *tt = (const char *)sqlite3_column_text(s, 1);
        long long tl = sqlite3_column_int64(s, 2);
        if (tt && strcmp(tt, "blob") == 0 && tl > STORE_TRACE_MAX) {
            ed_fail(err, path, 0,
                    "run %ld (in file order): a trace of %lld bytes, more than the %d bytes a run can have; nothing "
                    "imported",
                    nrow, tl, STORE_TRACE_MAX);
            sqlite3_finalize(s);
            return -1;
        }
        const char *dt = (const char *)sqlite3_column_text(s, 3);
        long long dl = sqlite3_column_int64(s, 4);
        if (dt && strcmp(dt, "text") == 0 && dl >= STORE_DRIVER_MAX) {
            ed_fail(err, path, 0,
                    "run %ld (in file order): a driver name of more than %d bytes; nothing imported", nrow,
                    STORE_DRIVER_MAX - 1);
            sqlite3_finalize(s);
            return -1;
        }
    }
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE)
        return ed_fail(err, path, 0, "reading the store: %s", sqlite3_errmsg(o));
    return 0;
}

int store_import(Store *st, const char *other_path, long *added, long *skipped, EdError *err)
{
    *added = *skipped = 0;
    sqlite3 *o = NULL;
    sqlite3_stmt *sel = NULL, *selt = NULL, *sele = NULL, *exists = NULL;
    int in_tx = 0, rc;
    long nconflict = 0;
    char conflicts[6 * (STORE_ID_LEN + 2) + 8] = "";
    struct stat sb;
    if (stat(other_path, &sb) != 0)
        return ed_fail(err, other_path, 0, "cannot open: %s", strerror(errno));
    if (!S_ISREG(sb.st_mode))
        return ed_fail(err, other_path, 0, "not a regular file");
    if (sqlite3_open_v2(other_path, &o, SQLITE_OPEN_READONLY, NULL) != SQLITE_OK) {
        ed_fail(err, other_path, 0, "cannot open as a score store: %s", o ? sqlite3_errmsg(o) : "out of memory");
        goto fail;
    }
    /* nothing in the file may run code: no trusted schema, defensive mode, reads only */
    sqlite3_db_config(o, SQLITE_DBCONFIG_TRUSTED_SCHEMA, 0, (int *)NULL);
    sqlite3_db_config(o, SQLITE_DBCONFIG_DEFENSIVE, 1, (int *)NULL);
    sqlite3_db_config(o, SQLITE_DBCONFIG_ENABLE_TRIGGER, 0, (int *)NULL);
    sqlite3_db_config(o, SQLITE_DBCONFIG_ENABLE_VIEW, 0, (int *)NULL);
    /* no value larger than a run's largest trace is ever loaded */
    sqlite3_limit(o, SQLITE_LIMIT_LENGTH, STORE_TRACE_MAX);
    sqlite3_busy_timeout(o, 10000);
    if (sqlite3_exec(o, "PRAGMA query_only=1", NULL, NULL, NULL) != SQLITE_OK) {
        ed_fail(err, other_path, 0, "not a sound score store (%s); nothing imported", sqlite3_errmsg(o));
        goto fail;
    }
    sqlite3_stmt *ic;
    if (sqlite3_prepare_v2(o, "PRAGMA integrity_check", -1, &ic, NULL) != SQLITE_OK) {
        ed_fail(err, other_path, 0, "not a sound score store (%s); nothing imported", sqlite3_errmsg(o));
        goto fail;
    }
    rc = sqlite3_step(ic);
    const char *res = rc == SQLITE_ROW ? (const char *)sqlite3_column_text(ic, 0) : NULL;
    if (!res || strcmp(res, "ok") != 0) {
        /* one line: SQLite's report has newlines */
        char what[160];
        ed_strlcpy(what, res ? res : sqlite3_errmsg(o), sizeof what);
        for (char *p = what; *p; p++)
            if ((unsigned char)*p < 0x20)
                *p = ' ';
        ed_fail(err, other_path, 0, "not a sound score store (integrity check: %s); nothing imported", what);
        sqlite3_finalize(ic);
        goto fail;
    }
    sqlite3_finalize(ic);
    if (schema_check(o, other_path, err) < 0 || check_sizes(o, other_path, err) < 0)
        goto fail;
    if (prepare_select(o, "runs", schema_run_columns, "ORDER BY rowid", &sel) < 0
        || prepare_select(o, "timing", schema_timing_columns, "WHERE run_id=?1 ORDER BY idx", &selt) < 0
        || prepare_select(o, "events", schema_event_columns, "WHERE run_id=?1 ORDER BY seq", &sele) < 0) {
        ed_fail(err, other_path, 0, "reading the store: %s", sqlite3_errmsg(o));
        goto fail;
    }
    if (sqlite3_prepare_v2(st->db, "SELECT 1 FROM runs WHERE id=?1", -1, &exists, NULL) != SQLITE_OK) {
        db_fail(st, err, "preparing the import");
        goto fail;
    }
    if (sqlite3_exec(st->db, "BEGIN IMMEDIATE", NULL, NULL, NULL) != SQLITE_OK) {
        db_fail(st, err, "cannot lock the score store to import");
        goto fail;
    }
    in_tx = 1;
    long nrow = 0;
    while ((rc = sqlite3_step(sel)) == SQLITE_ROW) {
        nrow++;
        long nt, ne;
        char why[200];
        if (check_run_row(sel, &nt, &ne, why, sizeof why) < 0) {
            ed_fail(err, other_path, 0, "run %ld (in file order) has a bad or unexpected value (%s); nothing imported",
                    nrow, why);
            goto fail;
        }
        const char *id = (const char *)sqlite3_column_text(sel, 0);
        sqlite3_bind_text(exists, 1, id, -1, SQLITE_TRANSIENT);
        int ex = sqlite3_step(exists);
        sqlite3_reset(exists);
        if (ex == SQLITE_ROW) {
            /* the same id: skipped when the content is the same, a conflict when not */
            uint64_t h1 = 0xcbf29ce484222325ULL, h2 = h1;
            if (hash_content(o, id, &h1) < 0) {
                ed_fail(err, other_path, 0, "reading run %.32s: %s", id, sqlite3_errmsg(o));
                goto fail;
            }
            if (hash_content(st->db, id, &h2) < 0) {
                db_fail(st, err, "reading a run to compare");
                goto fail;
            }
            if (h1 == h2) {
                (*skipped)++;
            } else {
                if (nconflict < 5) {
                    size_t k = strlen(conflicts);
                    snprintf(conflicts + k, sizeof conflicts - k, "%s%.32s", k ? ", " : "", id);
                }
                nconflict++;
            }
            continue;
        }
        if (ex != SQLITE_DONE) {
            db_fail(st, err, "checking for the run");
            goto fail;
        }
        if (copy_row(sel, st->ins_run) < 0) {
            db_fail(st, err, "importing a run");
            goto fail;
        }
        long cnt = 0;
        sqlite3_bind_text(selt, 1, id, -1, SQLITE_TRANSIENT);
        while ((rc = sqlite3_step(selt)) == SQLITE_ROW) {
            if (check_timing_row(selt) < 0 || copy_row(selt, st->ins_timing) < 0) {
                ed_fail(err, other_path, 0, "run %.32s: a bad timing point; nothing imported", id);
                goto fail;
            }
            cnt++;
        }
        sqlite3_reset(selt);
        if (rc != SQLITE_DONE || cnt != nt) {
            ed_fail(err, other_path, 0, "run %.32s: %ld timing points stored, %ld announced; nothing imported", id,
                    cnt, nt);
            goto fail;
        }
        cnt = 0;
        sqlite3_bind_text(sele, 1, id, -1, SQLITE_TRANSIENT);
        while ((rc = sqlite3_step(sele)) == SQLITE_ROW) {
            if (check_event_row(sele) < 0 || copy_row(sele, st->ins_event) < 0) {
                ed_fail(err, other_path, 0, "run %.32s: a bad event; nothing imported", id);
                goto fail;
            }
            cnt++;
        }
        sqlite3_reset(sele);
        if (rc != SQLITE_DONE || cnt != ne) {
            ed_fail(err, other_path, 0, "run %.32s: %ld events stored, %ld announced; nothing imported", id, cnt,
                    ne);
            goto fail;
        }
        (*added)++;
    }
    if (rc != SQLITE_DONE) {
        ed_fail(err, other_path, 0, "reading the store: %s; nothing imported", sqlite3_errmsg(o));
        goto fail;
    }
    if (nconflict) {
        ed_fail(err, other_path, 0,
                "%ld run%s already in this store with other content (conflicting run ids: %s%s); nothing imported",
                nconflict, nconflict == 1 ? " is" : "s are", conflicts, nconflict > 5 ? ", …" : "");
        goto fail;
    }
    if (sqlite3_exec(st->db, "COMMIT", NULL, NULL, NULL) != SQLITE_OK) {
        db_fail(st, err, "committing the import");
        goto fail;
    }
    in_tx = 0;
    sqlite3_finalize(sel);
    sqlite3_finalize(selt);
    sqlite3_finalize(sele);
    sqlite3_finalize(exists);
    sqlite3_close_v2(o);
    return 0;
fail:
    sqlite3_reset(st->ins_run);
    sqlite3_reset(st->ins_timing);
    sqlite3_reset(st->ins_event);
    sqlite3_clear_bindings(st->ins_run);
    sqlite3_clear_bindings(st->ins_timing);
    sqlite3_clear_bindings(st->ins_event);
    if (in_tx)
        sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
    sqlite3_finalize(sel);
    sqlite3_finalize(selt);
    sqlite3_finalize(sele);
    sqlite3_finalize(exists);
    if (o)
        sqlite3_close_v2(o);
    *added = *skipped = 0;
    return -1;
}
