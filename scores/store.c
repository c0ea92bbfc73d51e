/* store.c — the score store's SQL (see store.h): opening and migrating a store,
 * writing a run in one transaction, reading runs back (one run whole, lists and
 * the leaderboard without their arrays), counts and the soundness check.  The
 * content hash is in hash.c, import in import.c. */
#include "store_int.h"

#include "../src/fnv.h"
#include "datadir.h"
#include "parts.h"
#include "schema.h"
#include "shared_map.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

/* ---- opening ---- */

int store_db_fail(Store *st, EdError *err, const char *what)
{
    return ed_fail(err, st->path, 0, "%s: %s", what, db_errmsg(st->db));
}

int store_default_path(char *buf, size_t n, EdError *err)
{
    const char *env = getenv("ECODRIVE_DB");
    if (env && *env) {
        if (ed_strlcpy(buf, env, n) >= n)
            return ed_fail(err, "", 0, "$ECODRIVE_DB is too long");
        return 0;
    }
    char path[ED_ERR_FILE];
    int d = ed_data_dir(path, sizeof path, NULL);
    if (d == -1)
        return ed_fail(err, "", 0, "no store location: set $ECODRIVE_DB or $HOME, or give --db FILE");
    if (d < 0)
        return ed_fail(err, "", 0, "store directory path too long");
    if (ed_mkdir_p(path, 0755) != 0)
        return ed_fail(err, path, 0, "cannot create directory: %s", strerror(errno));
    if ((size_t)snprintf(buf, n, "%s/scores.db", path) >= n)
        return ed_fail(err, "", 0, "store path too long");
    return 0;
}

/* "INSERT INTO t(a,b,…) VALUES(?1,?2,…)" from our own column list. */
static int prepare_insert(Store *st, const char *table, const char *const *cols, const char *verb,
                          DbStmt **out)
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
    return db_prepare(st->db, sql, out) == 0 ? 0 : -1;
}

/* The statements a run is written with (on a read-only store they fail when stepped). 0 or -1 with err. */
static int prepare_writes(Store *st, EdError *err)
{
    if (prepare_insert(st, "runs", columns_run, "INSERT", &st->ins_run) < 0
        || prepare_insert(st, "timing", columns_timing, "INSERT", &st->ins_timing) < 0
        || prepare_insert(st, "events", columns_event, "INSERT", &st->ins_event) < 0
        || prepare_insert(st, "advice", columns_advice, "INSERT", &st->ins_advice) < 0
        || db_prepare(st->db, "UPDATE runs SET checksum=?1 WHERE id=?2", &st->set_checksum) != 0)
        return store_db_fail(st, err, "preparing the store's statements");
    return 0;
}

/* Before SQLite's first use: no memory statistics (issue 27: each of SQLite's allocations
 * took its one global mutex for them, contended when the report's two workers read at once;
 * ecodrive never asks for them). */
static pthread_once_t sqlite_setup_once = PTHREAD_ONCE_INIT;

static void sqlite_setup(void)
{
    sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0); /* SQLITE_MISUSE when already started: harmless */
}

/* A Store for path, nothing open yet (named without a server's password, for messages and
 * pending files): *out NULL, the Store, or NULL with err (out of memory). */
static Store *store_new(Store **out, const char *path, EdError *err)
{
    pthread_once(&sqlite_setup_once, sqlite_setup);
    *out = NULL;
    Store *st = calloc(1, sizeof *st);
    if (!st) {
        ed_fail(err, path, 0, "out of memory");
        return NULL;
    }
    if (!db_is_server(path) || db_uri_public(path, st->path, sizeof st->path) < 0)
        ed_strlcpy(st->path, path, sizeof st->path);
    return st;
}

/* ---- how long a writer waits for the write lock (issue 28) ----
 * A holder that stopped (SIGSTOP, a debugger) would hold every other writer for the whole
 * busy timeout on every run.  So a process waits STORE_LOCK_WAIT_MS for the lock once; when
 * that runs out (the run is kept pending), each later wait of the process is cut to
 * STORE_LOCK_AGAIN_MS until a write gets the lock again.  The bound: a process making N
 * writes (a batch of N jobs: about 3 each, the drain, the rekey, the insert) behind a stopped
 * holder waits at most STORE_LOCK_WAIT_MS + 3 N STORE_LOCK_AGAIN_MS in all (3 s + 0.6 s a
 * job), and loses nothing: its runs are pending and the next opening records them.  Process
 * state on purpose: each job opens its own Store, the stuck holder is the process's news. */
static _Atomic int lock_wait_ms = STORE_LOCK_WAIT_MS;

int store_lock_wait_ms(void)
{
    return lock_wait_ms;
}

static int busy_wait(void *ctx, int count)
{
    (void)ctx;
    if (count * 10 >= lock_wait_ms) {
        lock_wait_ms = STORE_LOCK_AGAIN_MS; /* it ran out: the holder may be stopped */
        return 0;
    }
    sqlite3_sleep(10);
    return 1;
}

/* The SQLite file at path, set up: WAL mode (a busy switch retried), foreign keys,
 * full sync, the memory map.  0, or -1 with err. */
static int open_file(Store *st, const char *path, EdError *err)
{
    sqlite3 *lite = NULL;
    int rc = sqlite3_open_v2(path, &lite, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, NULL);
    st->db = lite ? db_wrap_sqlite(lite, 1) : NULL;
    if (!st->db) {
        sqlite3_close_v2(lite);
        return ed_fail(err, path, 0, "cannot open the score store: out of memory");
    }
    if (rc != SQLITE_OK)
        return store_db_fail(st, err, "cannot open the score store");
    sqlite3_extended_result_codes(lite, 1);
    sqlite3_busy_handler(lite, busy_wait, NULL);
    if (st->scratch) { /* thrown away when checked: no log, no sync (a crash loses nothing of the user's) */
        if (db_exec(st->db, "PRAGMA journal_mode=MEMORY; PRAGMA synchronous=OFF; PRAGMA foreign_keys=ON") != 0)
            return store_db_fail(st, err, "cannot set up the scratch store");
        return 0;
    }
    /* a WAL-mode switch needs a moment of exclusivity: retry a busy one */
    sqlite3_stmt *q = NULL;
    int ok = 0;
    for (int tries = 0; tries < 200 && !ok; tries++) {
        if (sqlite3_prepare_v2(lite, "PRAGMA journal_mode=WAL", -1, &q, NULL) != SQLITE_OK)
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
            return ed_fail(err, path, 0, "cannot switch the score store to WAL mode");
        return store_db_fail(st, err, "cannot open the score store");
    }
    if (db_exec(st->db, "PRAGMA foreign_keys=ON; PRAGMA synchronous=FULL; PRAGMA mmap_size=268435456") != 0)
        return store_db_fail(st, err, "cannot set up the score store");
    return 0;
}

static int open_as(Store **out, const char *path, int scratch, EdError *err);

int store_open(Store **out, const char *path, EdError *err)
{
    return open_as(out, path, 0, err);
}

int store_open_scratch(Store **out, const char *path, EdError *err)
{
    return db_is_server(path) ? ed_fail(err, path, 0, "a scratch store is a file") : open_as(out, path, 1, err);
}

static int open_as(Store **out, const char *path, int scratch, EdError *err)
{
    Store *st = store_new(out, path, err);
    if (!st)
        return -1;
    st->scratch = scratch;
    /* the back-end: a server for a postgresql:// or postgres:// URI, else an SQLite file */
    int rc;
    if (db_is_server(path)) {
        char why[ED_ERR_MSG];
        rc = db_connect(&st->db, path, why, sizeof why);
        if (rc < 0)
            ed_fail(err, st->path, 0, "cannot reach the score store's server: %s", why);
    } else {
        rc = open_file(st, path, err);
    }
    if (rc < 0) {
        store_close(st);
        return -1;
    }
    if (schema_migrate(st->db, st->path, err) < 0) {
        store_close(st);
        return -1;
    }
    if (prepare_writes(st, err) < 0) {
        store_close(st);
        return -1;
    }
    *out = st;
    return 0;
}

/* "file:" + path with the characters a URI gives a meaning to escaped + "?" + query. 0 or -1 (too long). */
static int file_uri(char *out, size_t n, const char *path, const char *query)
{
    size_t k = (size_t)snprintf(out, n, "file:");
    for (const unsigned char *p = (const unsigned char *)path; *p; p++) {
        if (k + 4 >= n)
            return -1;
        if (*p == '%' || *p == '?' || *p == '#' || *p < 0x21 || *p == 0x7f)
            k += (size_t)snprintf(out + k, n - k, "%%%02X", *p);
        else
            out[k++] = (char)*p;
    }
    return (size_t)snprintf(out + k, n - k, "?%s", query) >= n - k ? -1 : 0;
}

/* Open uri read-only into st->db and read its schema version: 0, or -1 with the SQLite result code in *code. */
static int open_ro(Store *st, const char *uri, int busy_ms, int *version, int *code, EdError *err)
{
    db_close(st->db);
    st->db = NULL;
    sqlite3 *lite = NULL;
    /* read-only connections share one map of the file in this process (shared_map.c): the
     * report's workers read the same pages side by side */
    *code = sqlite3_open_v2(uri, &lite, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX, shared_map_vfs());
    st->db = lite ? db_wrap_sqlite(lite, 1) : NULL;
    if (!st->db) {
        sqlite3_close_v2(lite);
        return ed_fail(err, st->path, 0, "out of memory");
    }
    if (*code != SQLITE_OK)
        return store_db_fail(st, err, "cannot open the score store");
    sqlite3_extended_result_codes(lite, 1);
    sqlite3_busy_timeout(lite, busy_ms);
    if (schema_version(lite, st->path, version, err) < 0) {
        *code = sqlite3_extended_errcode(lite);
        return -1;
    }
    return 0;
}

/* store_open_readonly, waiting busy_ms at most for a lock. */
static int open_readonly_waiting(Store **out, const char *path, int busy_ms, EdError *err);

int store_open_readonly(Store **out, const char *path, EdError *err)
{
    return open_readonly_waiting(out, path, 10000, err);
}

static int open_readonly_waiting(Store **out, const char *path, int busy_ms, EdError *err)
{
    Store *st = store_new(out, path, err);
    if (!st)
        return -1;
    char uri[3 * ED_ERR_FILE + 32], wal[ED_ERR_FILE + 8];
    int v = 0, code = SQLITE_OK, rc = -1;
    if (file_uri(uri, sizeof uri, path, "mode=ro") < 0) {
        ed_fail(err, path, 0, "path too long");
        goto fail;
    }
    if (open_ro(st, uri, busy_ms, &v, &code, err) < 0) {
        /* WAL needs its -shm index even to read; where that cannot be made (a full disk, read-only
         * media) the file alone is the whole store when its log is empty: read it as immutable */
        int prim = code & 0xff;
        if (prim != SQLITE_IOERR && prim != SQLITE_CANTOPEN && prim != SQLITE_READONLY && prim != SQLITE_FULL)
            goto fail;
        struct stat sb;
        snprintf(wal, sizeof wal, "%s-wal", path);
        if (stat(wal, &sb) == 0 && sb.st_size > 0) {
            ed_fail(err, path, 0, "cannot read the score store read-only (%s), and its write-ahead log %s holds %lld "
                    "bytes not yet in the store", sqlite3_errstr(code), wal, (long long)sb.st_size);
            rc = -2;
            goto fail;
        }
        if (file_uri(uri, sizeof uri, path, "immutable=1") < 0 || open_ro(st, uri, busy_ms, &v, &code, err) < 0)
            goto fail;
    }
    if (v != SCHEMA_VERSION) {
        rc = -2;
        if (v > SCHEMA_VERSION)
            ed_fail(err, path, 0, "score store has schema version %d; this ecodrive knows up to %d (upgrade ecodrive)",
                    v, SCHEMA_VERSION);
        else
            ed_fail(err, path, 0, "score store has schema version %d and must be migrated to %d to be read, which "
                    "needs writing it: it is open read-only", v, SCHEMA_VERSION);
        goto fail;
    }
    if (db_exec(st->db, "PRAGMA foreign_keys=ON; PRAGMA mmap_size=268435456") != 0) {
        store_db_fail(st, err, "cannot set up the score store");
        goto fail;
    }
    if (prepare_writes(st, err) < 0)
        goto fail;
    *out = st;
    return 0;
fail:
    store_close(st);
    return rc;
}

int store_has_run(Store *st, const char *id)
{
    DbStmt *s;
    if (db_prepare(st->db, "SELECT 1 FROM runs WHERE id=?1", &s) != 0)
        return -1;
    db_bind_text(s, 1, id);
    int rc = db_step(s);
    db_finalize(s);
    return rc == DB_ROW ? 1 : rc == DB_DONE ? 0 : -1;
}

void store_close(Store *st)
{
    if (!st)
        return;
    DbStmt *const owned[] = {st->ins_run, st->ins_timing, st->ins_event, st->ins_advice, st->set_checksum};
    for (size_t i = 0; i < sizeof owned / sizeof owned[0]; i++)
        db_finalize(owned[i]);
    db_close(st->db);
    free(st);
}

int store_path_is_server(const char *path)
{
    return db_is_server(path);
}

int store_uri_check(const char *uri, char *why, size_t n)
{
    return db_is_server(uri) ? db_uri_check(uri, why, n) : 0;
}

int store_server_name(const char *uri, char *out, size_t n)
{
    return db_uri_public(uri, out, n);
}

sqlite3 *store_db(Store *st)
{
    return db_sqlite(st->db);
}

Db *store_dbh(Store *st)
{
    return st->db;
}

const char *store_path(const Store *st)
{
    return st->path;
}

/* ---- writing ---- */

static void bind_num(DbStmt *s, int i, double v)
{
    if (isnan(v) || isinf(v))
        db_bind_null(s, i);
    else
        db_bind_double(s, i, v);
}

static int bind_run(DbStmt *s, const RunRecord *r)
{
    const ScoreParts *p = &r->parts;
    int i = 0;
    db_bind_text(s, ++i, r->id);
    db_bind_text(s, ++i, r->driver);
    db_bind_text(s, ++i, r->line_id);
    db_bind_text(s, ++i, r->line_hash);
    db_bind_text(s, ++i, r->stock_id);
    db_bind_text(s, ++i, r->stock_hash);
    db_bind_text(s, ++i, r->date);
    db_bind_text(s, ++i, text_mode_name(r->mode));
    db_bind_text(s, ++i, text_status_name(r->status));
    bind_num(s, ++i, r->time_s);
    bind_num(s, ++i, r->distance_km);
    bind_num(s, ++i, r->fuel_l);
    bind_num(s, ++i, r->fuel_l_per_km);
    bind_num(s, ++i, r->co2_kg);
    bind_num(s, ++i, r->cost);
    bind_num(s, ++i, r->delay_s);
    db_bind_int(s, ++i, r->on_time);
    db_bind_int(s, ++i, r->overspeed_events);
    db_bind_int(s, ++i, r->decel_events);
    db_bind_int(s, ++i, r->late_events);
    db_bind_int(s, ++i, r->missed_stops);
    bind_num(s, ++i, r->overspeed_kmh_km);
    bind_num(s, ++i, p->score);
    db_bind_text(s, ++i, p->ref_kind);
    bind_num(s, ++i, p->ref_fuel_l);
    db_bind_text(s, ++i, p->policy_hash);
    /* the parts (parts.h) but the last, unfinished_penalty, a column the runs table gained at its end */
    for (int k = 0; k < PARTS_N - 1; k++)
        bind_num(s, ++i, parts_value(p, k));
    db_bind_int(s, ++i, r->ntiming);
    db_bind_int(s, ++i, r->nevents);
    if (r->trace && r->trace_len) {
        db_bind_text(s, ++i, STORE_TRACE_FORMAT);
        db_bind_blob(s, ++i, r->trace, r->trace_len);
    } else {
        db_bind_null(s, ++i);
        db_bind_null(s, ++i);
    }
    if (r->options)
        db_bind_text(s, ++i, r->options);
    else
        db_bind_null(s, ++i);
    if (r->policy)
        db_bind_text(s, ++i, r->policy);
    else
        db_bind_null(s, ++i);
    bind_num(s, ++i, p->unfinished_penalty);
    db_bind_null(s, ++i); /* checksum: computed from the stored rows (store_add_run) */
    char oh[17];
    hash_options(r->options, oh);
    if (r->options)
        db_bind_text(s, ++i, oh);
    else
        db_bind_null(s, ++i);
    return i;
}

int store_add_run(Store *st, const RunRecord *r, EdError *err)
{
    if (!text_is_hex(r->id, STORE_ID_LEN))
        return ed_fail(err, st->path, 0, "run id '%.40s' is not %d hex digits", r->id, STORE_ID_LEN);
    if (!*r->driver || !text_name_ok(r->driver))
        return ed_fail(err, st->path, 0, "driver name is empty or not UTF-8 text");
    if (db_exec(st->db, "BEGIN IMMEDIATE") != 0)
        return store_db_fail(st, err, "cannot lock the score store to record a run");
    if (!st->scratch)
        lock_wait_ms = STORE_LOCK_WAIT_MS; /* the lock was had: the next wait is the whole one again */
    int n = bind_run(st->ins_run, r);
    if (n != db_param_count(st->ins_run)) {
        ed_fail(err, st->path, 0, "internal: %d run columns bound, %d expected", n,
                db_param_count(st->ins_run));
        goto fail;
    }
    if (db_step_done(st->ins_run) < 0) {
        store_db_fail(st, err, "recording the run");
        goto fail;
    }
    for (int k = 0; k < r->ntiming; k++) {
        const RunTiming *t = &r->timing[k];
        DbStmt *s = st->ins_timing;
        db_bind_text(s, 1, r->id);
        db_bind_int(s, 2, t->idx);
        db_bind_text(s, 3, t->station);
        db_bind_double(s, 4, t->km);
        db_bind_int(s, 5, t->stop);
        bind_num(s, 6, t->scheduled_s);
        bind_num(s, 7, t->reached ? t->actual_s : NAN);
        bind_num(s, 8, t->reached ? t->delay_s : NAN);
        db_bind_int(s, 9, t->stopped);
        bind_num(s, 10, t->stop_error_m);
        if (db_step_done(s) < 0) {
            store_db_fail(st, err, "recording the run's timing points");
            goto fail;
        }
    }
    for (int k = 0; k < r->nevents; k++) {
        const RunEvent *e = &r->events[k];
        DbStmt *s = st->ins_event;
        db_bind_text(s, 1, r->id);
        db_bind_int(s, 2, k);
        db_bind_text(s, 3, sim_event_name(e->kind));
        if (e->station >= 0)
            db_bind_int(s, 4, e->station);
        else
            db_bind_null(s, 4);
        bind_num(s, 5, e->km);
        bind_num(s, 6, e->time_s);
        bind_num(s, 7, e->value);
        bind_num(s, 8, e->value2);
        if (db_step_done(s) < 0) {
            store_db_fail(st, err, "recording the run's events");
            goto fail;
        }
    }
    if (r->advice && r->advice_len) {
        DbStmt *s = st->ins_advice;
        db_bind_text(s, 1, r->id);
        db_bind_text(s, 2, STORE_ADVICE_FORMAT);
        db_bind_blob(s, 3, r->advice, r->advice_len);
        if (db_step_done(s) < 0) {
            store_db_fail(st, err, "recording what the run's advisory showed");
            goto fail;
        }
    }
    if (db_sync(st->db) < 0) { /* the rows sent to a server: each one taken */
        store_db_fail(st, err, "recording the run");
        goto fail;
    }
    /* the checksum over the rows as stored, in the same transaction */
    char sum[17];
    if (hash_run_checksum_db(st->db, r->id, sum) != 0) {
        store_db_fail(st, err, "computing the run's checksum");
        goto fail;
    }
    db_bind_text(st->set_checksum, 1, sum);
    db_bind_text(st->set_checksum, 2, r->id);
    if (db_step_done(st->set_checksum) < 0) {
        store_db_fail(st, err, "recording the run's checksum");
        goto fail;
    }
    if (db_exec(st->db, "COMMIT") != 0) {
        store_db_fail(st, err, "committing the run");
        goto fail;
    }
    return 0;
fail:
    db_reset(st->ins_run);
    db_clear_bindings(st->ins_run);
    db_exec(st->db, "ROLLBACK");
    return -1;
}

/* ---- reading ---- */

double store_col_num(DbStmt *s, int i)
{
    return db_column_num(s, i);
}

static void col_text(DbStmt *s, int i, char *dst, size_t n)
{
    const char *t = (const char *)db_column_text(s, i);
    ed_strlcpy(dst, t ? t : "", n);
}

/* The select list of columns_run (same order as bind_run), prefixed; the trace
 * only with_trace, the policy text only with_trace or with_policy. */
static void run_cols_sql(char *buf, size_t n, const char *prefix, int with_trace, int with_policy)
{
    size_t k = 0;
    buf[0] = '\0';
    for (int i = 0; columns_run[i]; i++) {
        const char *c = columns_run[i];
        int skip = (!with_trace && (!strcmp(c, "trace") || !strcmp(c, "trace_format")))
                   || (!with_trace && !with_policy && !strcmp(c, "policy"));
        k += (size_t)snprintf(buf + k, n - k, "%s%s%s", i ? "," : "", skip ? "NULL" : prefix, skip ? "" : c);
        if (k >= n)
            return;
    }
}

static int read_run_row(DbStmt *s, RunRecord *r)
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
    if (text_mode_parse(buf, &r->mode) < 0)
        r->mode = MODE_SCRIPT;
    col_text(s, i++, buf, sizeof buf);
    if (text_status_parse(buf, &r->status) < 0)
        r->status = RUN_ABORTED;
    r->time_s = store_col_num(s, i++);
    r->distance_km = store_col_num(s, i++);
    r->fuel_l = store_col_num(s, i++);
    r->fuel_l_per_km = store_col_num(s, i++);
    r->co2_kg = store_col_num(s, i++);
    r->cost = store_col_num(s, i++);
    r->delay_s = store_col_num(s, i++);
    r->on_time = db_column_int(s, i++);
    r->overspeed_events = db_column_int(s, i++);
    r->decel_events = db_column_int(s, i++);
    r->late_events = db_column_int(s, i++);
    r->missed_stops = db_column_int(s, i++);
    r->overspeed_kmh_km = store_col_num(s, i++);
    p->score = store_col_num(s, i++);
    col_text(s, i++, p->ref_kind, sizeof p->ref_kind);
    p->ref_fuel_l = store_col_num(s, i++);
    col_text(s, i++, p->policy_hash, sizeof p->policy_hash);
    for (int k = 0; k < PARTS_N - 1; k++) /* the parts but unfinished_penalty (at the row's end) */
        *parts_at(p, k) = store_col_num(s, i++);
    r->ntiming = db_column_int(s, i++);
    r->nevents = db_column_int(s, i++);
    i++; /* trace_format: only STORE_TRACE_FORMAT is written */
    int bytes = db_column_bytes(s, i);
    const void *blob = db_column_blob(s, i);
    if (blob && bytes > 0) {
        r->trace = malloc((size_t)bytes);
        if (!r->trace)
            return -1;
        memcpy(r->trace, blob, (size_t)bytes);
        r->trace_len = (size_t)bytes;
    }
    i++;
    for (int k = 0; k < 2; k++, i++) { /* options, policy */
        const char *t = (const char *)db_column_text(s, i);
        if (!t)
            continue;
        char *c = strdup(t);
        if (!c) {
            record_free(r);
            return -1;
        }
        *(k ? &r->policy : &r->options) = c;
    }
    p->unfinished_penalty = store_col_num(s, i++);
    /* checksum: only check_store reads it; options_hash: only the ranking index */
    if (r->parts.ref_fuel_l > 0 && !isnan(r->fuel_l) && r->status == RUN_FINISHED)
        p->fuel_pct = 100.0 * (r->fuel_l - p->ref_fuel_l) / p->ref_fuel_l;
    else
        p->fuel_pct = NAN;
    return 0;
}

/* Step s to the end, collecting run rows (no arrays). */
static int collect_runs(Store *st, DbStmt *s, RunRecord **out, int *n, EdError *err)
{
    RunRecord *v = NULL;
    int cnt = 0, cap = 0, rc;
    while ((rc = db_step(s)) == DB_ROW) {
        RunRecord *nv = ed_grow(v, cnt, &cap, 32, sizeof *v);
        if (!nv) {
            record_free_all(v, cnt);
            return ed_fail(err, st->path, 0, "out of memory");
        }
        v = nv;
        if (read_run_row(s, &v[cnt]) < 0) {
            record_free_all(v, cnt);
            return ed_fail(err, st->path, 0, "out of memory");
        }
        cnt++;
    }
    if (rc != DB_DONE) {
        record_free_all(v, cnt);
        return store_db_fail(st, err, "reading runs");
    }
    *out = v;
    *n = cnt;
    return 0;
}

int store_leaderboard(Store *st, const StoreGroup *g, RunRecord **out, int *n, EdError *err)
{
    *out = NULL;
    *n = 0;
    /* read, not mapped (issue 27): each of the ~2 seeks a driver faults in the kernel's 64 KB
     * around its page through the 256 MB map, 28 MB of a 10^5-run store for 200 drivers */
    store_mmap(st, 0);
    char cols[2048], inner[2048], sql[8192];
    run_cols_sql(cols, sizeof cols, "r.", 0, 0);
    /* A skip-scan over runs_rank: the next driver after d.driver is one index
     * seek, and so is that driver's best run.  ?1 … ?4: the group. */
#define GROUP_WHERE "line_hash=?1 AND stock_hash=?2 AND options_hash=?3 AND policy_hash=?4 AND status='finished'"
#define RANK_KEYS " score DESC NULLS LAST, fuel_l ASC NULLS FIRST"
    if (db_server(st->db)) {
        /* On the server the one seek does both: runs_rank's first entry after d.driver is the
         * next driver's best run (the index sorts driver, score DESC NULLS LAST, fuel_l NULLS
         * FIRST), and the walk carries that row (LATERAL), so no rowid look-up follows.  A
         * fresh backend's first touch of each shared buffer is what its first query pays
         * (issue 19: EXPLAIN ANALYZE 15 ms cold, 6.5 ms once the pages were touched): this
         * shape touches one runs_rank leaf and one heap page a driver, not also
         * runs_rowid_key's. */
        run_cols_sql(inner, sizeof inner, "", 0, 0);
        snprintf(sql, sizeof sql,
                 "WITH RECURSIVE r AS ("
                 " (SELECT %s FROM runs WHERE " GROUP_WHERE " ORDER BY driver," RANK_KEYS " LIMIT 1)"
                 " UNION ALL"
                 " SELECT n.* FROM r, LATERAL (SELECT %s FROM runs WHERE " GROUP_WHERE " AND driver > r.driver"
                 "   ORDER BY driver," RANK_KEYS " LIMIT 1) n)"
                 " SELECT %s FROM r ORDER BY r.score DESC NULLS LAST, r.fuel_l ASC NULLS FIRST, r.driver",
                 inner, inner, cols);
    } else {
        snprintf(sql, sizeof sql,
                 "WITH RECURSIVE d(driver) AS ("
                 " SELECT (SELECT min(driver) FROM runs WHERE " GROUP_WHERE ")"
                 " UNION ALL"
                 " SELECT (SELECT min(driver) FROM runs WHERE " GROUP_WHERE
                 "         AND driver > d.driver) FROM d WHERE d.driver IS NOT NULL)"
                 " SELECT %s FROM d JOIN runs r ON r.rowid = (SELECT rowid FROM runs INDEXED BY runs_rank"
                 "   WHERE " GROUP_WHERE " AND driver=d.driver ORDER BY" RANK_KEYS " LIMIT 1)"
                 " ORDER BY r.score DESC NULLS LAST, r.fuel_l ASC NULLS FIRST, r.driver",
                 cols);
    }
#undef RANK_KEYS
#undef GROUP_WHERE
    DbStmt *s;
    if (db_prepare(st->db, sql, &s) != 0)
        return store_db_fail(st, err, "preparing the leaderboard");
    db_bind_text(s, 1, g->line_hash);
    db_bind_text(s, 2, g->stock_hash);
    char oh[17];
    hash_options(g->options ? g->options : "", oh);
    db_bind_text(s, 3, oh);
    db_bind_text(s, 4, g->policy_hash ? g->policy_hash : "");
    int rc = collect_runs(st, s, out, n, err);
    db_finalize(s);
    store_mmap(st, 1);
    return rc;
}

int store_groups(Store *st, const char *line_hash, const char *stock_hash, StoreGroupCount **out, int *n,
                 EdError *err)
{
    *out = NULL;
    *n = 0;
    DbStmt *s;
    if (db_prepare(st->db, "SELECT options, policy_hash, sum(CASE WHEN status='finished' THEN 1 ELSE 0 END), count(*) FROM runs"
                           " WHERE line_hash=?1 AND stock_hash=?2 GROUP BY options, policy_hash"
                           " ORDER BY 3 DESC, 4 DESC, 1 NULLS FIRST, 2 NULLS FIRST", &s) != 0)
        return store_db_fail(st, err, "preparing the list of groups");
    db_bind_text(s, 1, line_hash);
    db_bind_text(s, 2, stock_hash);
    StoreGroupCount *v = NULL;
    int cnt = 0, cap = 0, rc;
    while ((rc = db_step(s)) == DB_ROW) {
        StoreGroupCount *nv = ed_grow(v, cnt, &cap, 8, sizeof *v);
        if (!nv)
            goto oom;
        v = nv;
        StoreGroupCount *g = &v[cnt];
        memset(g, 0, sizeof *g);
        const char *o = (const char *)db_column_text(s, 0);
        g->options = strdup(o ? o : "");
        if (!g->options)
            goto oom;
        col_text(s, 1, g->policy_hash, sizeof g->policy_hash);
        g->finished = (long)db_column_int64(s, 2);
        g->runs = (long)db_column_int64(s, 3);
        cnt++;
    }
    db_finalize(s);
    if (rc != DB_DONE) {
        store_groups_free(v, cnt);
        return store_db_fail(st, err, "listing the groups");
    }
    *out = v;
    *n = cnt;
    return 0;
oom:
    db_finalize(s);
    store_groups_free(v, cnt);
    return ed_fail(err, st->path, 0, "out of memory");
}

void store_groups_free(StoreGroupCount *g, int n)
{
    if (!g)
        return;
    for (int i = 0; i < n; i++)
        free(g[i].options);
    free(g);
}

/* The WHERE of a StoreFilter: only the conditions given (so the indexes serve them), each
 * with its own parameter number (?1 driver, ?2 line, ?3 stock, ?4 since, ?5 until); the
 * statement then binds them with filter_bind. */
static size_t filter_where(char *buf, size_t n, const StoreFilter *f, const StoreDates *d)
{
    static const char *const cond[] = {"driver=?1", "line_hash=?2", "stock_hash=?3", "date>=?4", "date<?5",
                                       "driver IN (SELECT driver FROM classes WHERE class=?6)"};
    const char *given[] = {f->driver, f->line_hash, f->stock_hash, d ? d->since : NULL, d ? d->until : NULL, f->klass};
    size_t k = 0;
    buf[0] = '\0';
    int first = 1;
    for (int i = 0; i < 6 && k < n; i++)
        if (given[i]) {
            k += (size_t)snprintf(buf + k, n - k, " %s %s", first ? "WHERE" : "AND", cond[i]);
            first = 0;
        }
    return k;
}

static void filter_sql(char *buf, size_t n, const char *cols, const StoreFilter *f, const StoreDates *d)
{
    size_t k = (size_t)snprintf(buf, n, "SELECT %s FROM runs", cols);
    if (k < n)
        k += filter_where(buf + k, n - k, f, d);
    if (k < n)
        snprintf(buf + k, n - k, " ORDER BY %s date, rowid", f->by_driver ? "driver," : "");
}

static void filter_bind(DbStmt *s, const StoreFilter *f, const StoreDates *d)
{
    const char *given[] = {f->driver, f->line_hash, f->stock_hash, d ? d->since : NULL, d ? d->until : NULL, f->klass};
    for (int i = 0; i < 6; i++)
        if (given[i])
            db_bind_text(s, i + 1, given[i]);
}

int store_list_runs(Store *st, const StoreFilter *f, RunRecord **out, int *n, EdError *err)
{
    return store_list_runs_dated(st, f, NULL, out, n, err);
}

int store_list_runs_dated(Store *st, const StoreFilter *f, const StoreDates *d, RunRecord **out, int *n,
                          EdError *err)
{
    *out = NULL;
    *n = 0;
    char cols[2048], sql[4096];
    run_cols_sql(cols, sizeof cols, "", 0, f->with_policy);
    filter_sql(sql, sizeof sql, cols, f, d);
    DbStmt *s;
    if (db_prepare(st->db, sql, &s) != 0)
        return store_db_fail(st, err, "preparing the run list");
    filter_bind(s, f, d);
    int rc = collect_runs(st, s, out, n, err);
    db_finalize(s);
    return rc;
}

/* A PRAGMA of the SQLite file (none on a server). */
static void file_pragma(Store *st, const char *sql)
{
    if (!db_server(st->db))
        db_exec(st->db, sql);
}

void store_mmap(Store *st, int on)
{
    file_pragma(st, on == STORE_MMAP_WHOLE ? "PRAGMA mmap_size=2147418112"
                    : on ? "PRAGMA mmap_size=268435456" : "PRAGMA mmap_size=0");
}

/* ---- a walk over runs, one full run at a time (issue 27: `scores report` of 10^5 runs took
 * 25 s preparing three statements a run, each in its own implicit transaction) ---- */

#define ADVICE_SQL "SELECT format, shown FROM advice WHERE run_id=?1"

/* ---- the maps of the file filled at once (issue 27) ----
 * On this kind of machine (a virtual one) the first touch of each page of a map costs more
 * than reading it: a page fault, and the page tables set up page by page (a quarter of
 * `scores report`'s time on 10^5 runs).  A walk over the whole store touches nearly every page
 * anyway, so after its connection has mapped the file (its first read) the map is filled in
 * one call, madvise(MADV_POPULATE_READ) (Linux 5.14; elsewhere it fails and nothing changes).
 * SQLite does not say where its map is: it is found in /proc/self/maps by the file's device and
 * inode, and only maps that were not there before (seen; or were smaller) are filled. */
#ifndef MADV_POPULATE_READ
#define MADV_POPULATE_READ 22
#endif
#define MAPS_MAX 16

typedef struct FileMaps {
    int           n;
    unsigned long from[MAPS_MAX], to[MAPS_MAX];
} FileMaps;

/* The maps of path's file in this process into m. */
static void file_maps(const char *path, FileMaps *m)
{
    m->n = 0;
    struct stat sb;
    FILE *f = stat(path, &sb) == 0 ? fopen("/proc/self/maps", "re") : NULL;
    if (!f)
        return;
    char line[1024];
    while (m->n < MAPS_MAX && fgets(line, sizeof line, f)) {
        unsigned long a, b, off, ino;
        unsigned maj, min;
        char perm[8];
        if (sscanf(line, "%lx-%lx %7s %lx %x:%x %lu", &a, &b, perm, &off, &maj, &min, &ino) == 7
            && ino == (unsigned long)sb.st_ino && makedev(maj, min) == sb.st_dev && perm[0] == 'r') {
            m->from[m->n] = a;
            m->to[m->n++] = b;
        }
        if (!strchr(line, '\n')) { /* a longer line: skip its rest */
            int c;
            while ((c = fgetc(f)) != EOF && c != '\n')
                ;
        }
    }
    fclose(f);
}

/* The maps of path's file that are not in seen into fresh. */
static void file_maps_new(const char *path, const FileMaps *seen, FileMaps *fresh)
{
    FileMaps now;
    file_maps(path, &now);
    fresh->n = 0;
    for (int i = 0; i < now.n; i++) {
        int old = 0;
        for (int j = 0; seen && j < seen->n && !old; j++)
            old = seen->from[j] == now.from[i] && seen->to[j] == now.to[i]; /* a map grown is new */
        if (!old) {
            fresh->from[fresh->n] = now.from[i];
            fresh->to[fresh->n++] = now.to[i];
        }
    }
}

/* 1 when a walk of n runs reads most of st's runs (a quarter or more of its rowids): then its
 * map is worth filling at once, else the pages it touches are faulted in as it goes. */
static int walk_is_whole(Store *st, int n)
{
    long top = 0;
    if (db_count_of(st->db, "SELECT coalesce(max(rowid), 0) FROM runs", &top) < 0)
        return 0;
    return n > 1000 && 4L * n >= top;
}

static void maps_fill(const FileMaps *m)
{
    for (int i = 0; i < m->n; i++)
        (void)madvise((void *)m->from[i], m->to[i] - m->from[i], MADV_POPULATE_READ);
}

/* Fill the maps of st's file that are not in seen. */
static void store_populate(Store *st, const FileMaps *seen)
{
    if (db_server(st->db))
        return;
    FileMaps fresh;
    file_maps_new(st->path, seen, &fresh);
    maps_fill(&fresh);
}



struct StoreWalk {
    Store     *st;
    long long *rowids; /* the runs, in the listing's order (a twin's: its first walk's) */
    int       *starts; /* where each driver's runs begin, in a listing by driver (nstarts) */
    int        n, next, nstarts;
    DbStmt    *run, *timing, *events, *advice; /* prepared once, reset for each run */
    int        began;
    int        twin; /* a twin (store_walk_start_twins): its own read-only Store, closed at its end */
    /* by driver, listed per driver (store_walk_start_twins): the first walk has the drivers
     * and their counts (starts), each twin lists one driver's runs when it takes it */
    char           **drivers;
    const StoreWalk *first;   /* a twin's */
    DbStmt          *list;    /* a twin's: the rowids of one driver (?1) */
    StoreFilter      f;       /* a twin's filter (the driver bound at each listing) */
    StoreDates       d;
    int              has_d;
    FileMaps         maps;        /* a twin's map of the file (store_walk_fill) */
    const char      *ndriver;     /* a twin's driver being read */
    struct WalkBatch *batch;      /* on a server: its runs read WALK_BATCH at a time */
};

/* The run whose rowid is bound to w->run, with its timing points and events, into r. */
static int walk_read(StoreWalk *w, RunRecord *r, EdError *err);
static int read_children(Store *st, DbStmt *t, DbStmt *e, DbStmt *a, RunRecord *r, EdError *err);

/* The columns fill_timing and fill_event read, in their order. */
#define TIMING_COLS "idx, station, km, stop, scheduled_s, actual_s, delay_s, stopped, stop_error_m"
#define EVENT_COLS  "kind, station, km, time_s, value, value2"
static void fill_timing(DbStmt *s, void *elem);
static void fill_event(DbStmt *s, void *elem);
static int  row_append(DbStmt *s, void **v, int *n, int *cap, size_t sz, void (*fill)(DbStmt *s, void *elem));
static int  advice_take(DbStmt *s, RunRecord *r);

/* " AND (kind='…' OR …)" for the kinds events_only has, "" for every kind (issue 27: the report
 * counts three kinds, and a run's other events — its timing points, stops and departures, 8 of
 * 8 a run on demo — were most of the rows it decoded); the kinds as text_event_parse reads
 * them, by name, each compared (kind IN (…) would make SQLite build a table of the list at
 * each run). */
static void event_kinds_sql(char *buf, size_t n, unsigned events_only)
{
    size_t k = 0;
    buf[0] = '\0';
    for (int i = 0, first = 1; events_only && i <= EV_STALL && k < n; i++)
        if (events_only & (1u << i)) {
            k += (size_t)snprintf(buf + k, n - k, "%skind='%s'", first ? " AND (" : " OR ",
                                  sim_event_name((SimEventKind)i));
            first = 0;
        }
    if (events_only && k < n)
        snprintf(buf + k, n - k, ")");
}

/* ---- a server's walk in batches (issue 27: a run read by three queries was three round trips
 * to the server, 34 s of the report of 10^5 runs on a depot): the rows of WALK_BATCH runs of
 * the listing in one query, their timing points, events and advice in one query each, each
 * child row with its run's id last to tell whose it is.  Read in the listing's order (the
 * report's and the export's), each batch read once. ---- */
#define WALK_BATCH 256

typedef struct WalkBatch {
    DbStmt   *run, *timing, *events, *advice; /* WHERE rowid / run_id IN (?1 … ?WALK_BATCH) */
    RunRecord r[WALK_BATCH];
    struct BatchId {
        const char *id;
        int         i;
    } by_id[WALK_BATCH]; /* r's ids and indexes, in the order of the ids */
    int       from, n; /* runs from .. from + n of the listing, read (each handed over once) */
} WalkBatch;

/* "IN (?1, …, ?WALK_BATCH)" */
static void batch_in(char *buf, size_t n)
{
    size_t k = (size_t)snprintf(buf, n, "IN (");
    for (int i = 1; i <= WALK_BATCH && k < n; i++)
        k += (size_t)snprintf(buf + k, n - k, "%s?%d", i > 1 ? "," : "", i);
    if (k < n)
        snprintf(buf + k, n - k, ")");
}

static int batch_prepare(StoreWalk *w, const char *cols, const char *kinds, EdError *err)
{
    WalkBatch *b = calloc(1, sizeof *b);
    if (!b)
        return ed_fail(err, w->st->path, 0, "out of memory");
    w->batch = b;
    char in[WALK_BATCH * 6 + 8], sql[4][8192];
    batch_in(in, sizeof in);
    snprintf(sql[0], sizeof sql[0], "SELECT %s, rowid FROM runs WHERE rowid %s", cols, in);
    snprintf(sql[1], sizeof sql[1], "SELECT " TIMING_COLS ", run_id FROM timing WHERE run_id %s ORDER BY run_id, idx", in);
    snprintf(sql[2], sizeof sql[2], "SELECT " EVENT_COLS ", run_id FROM events WHERE run_id %s%s ORDER BY run_id, seq", in,
             kinds);
    snprintf(sql[3], sizeof sql[3], "SELECT format, shown, run_id FROM advice WHERE run_id %s", in);
    DbStmt **q[] = {&b->run, &b->timing, &b->events, &b->advice};
    for (int i = 0; i < 4; i++)
        if (db_prepare(w->st->db, sql[i], q[i]) != 0)
            return store_db_fail(w->st, err, "reading the run list");
    return 0;
}

static void batch_free(WalkBatch *b)
{
    if (!b)
        return;
    for (int i = 0; i < b->n; i++)
        record_free(&b->r[i]);
    db_finalize(b->run);
    db_finalize(b->timing);
    db_finalize(b->events);
    db_finalize(b->advice);
    free(b);
}

static int by_run_id(const void *a, const void *b)
{
    return strcmp(((const struct BatchId *)a)->id, ((const struct BatchId *)b)->id);
}

static void batch_sort(WalkBatch *b)
{
    for (int i = 0; i < b->n; i++)
        b->by_id[i] = (struct BatchId){b->r[i].id, i};
    qsort(b->by_id, (size_t)b->n, sizeof *b->by_id, by_run_id);
}

/* The run of the batch whose id s's column col holds, or NULL. */
static RunRecord *batch_run_of(WalkBatch *b, DbStmt *s, int col)
{
    struct BatchId key = {db_column_text(s, col), 0};
    const struct BatchId *f = key.id ? bsearch(&key, b->by_id, (size_t)b->n, sizeof key, by_run_id) : NULL;
    return f ? &b->r[f->i] : NULL;
}

/* Every row of s (bound, its last column the run id, by run id) appended to its run's timing
 * points (events 0) or events: 0, -1 out of memory, -2 the server's error. */
static int batch_children(WalkBatch *b, DbStmt *s, int events)
{
    RunRecord *r = NULL;
    int rc, cap = 0, idcol = events ? 6 : 9;
    while ((rc = db_step(s)) == DB_ROW) {
        const char *id = db_column_text(s, idcol);
        if (!r || !id || strcmp(r->id, id) != 0) {
            r = batch_run_of(b, s, idcol);
            cap = 0;
            if (!r)
                continue; /* cannot be: the run ids bound are the batch's */
        }
        if (row_append(s, events ? (void **)&r->events : (void **)&r->timing, events ? &r->nevents : &r->ntiming,
                       &cap, events ? sizeof(RunEvent) : sizeof(RunTiming), events ? fill_event : fill_timing) < 0)
            return -1;
    }
    return rc == DB_DONE ? 0 : -2;
}

/* The advice rows of s (bound) into their runs: 0, -1 out of memory, -2 the server's error. */
static int batch_advice(WalkBatch *b, DbStmt *s)
{
    int rc;
    while ((rc = db_step(s)) == DB_ROW) {
        RunRecord *r = batch_run_of(b, s, 2);
        if (r && !r->advice && advice_take(s, r) < 0)
            return -1;
    }
    return rc == DB_DONE ? 0 : -2;
}

/* Runs from .. from + WALK_BATCH of w's listing (fewer at its end) read into its batch. 0, or
 * -1 with err. */
static int batch_read(StoreWalk *w, int from, EdError *err)
{
    WalkBatch *b = w->batch;
    for (int i = 0; i < b->n; i++)
        record_free(&b->r[i]);
    b->from = from;
    b->n = w->n - from < WALK_BATCH ? w->n - from : WALK_BATCH;
    for (int i = 0; i < WALK_BATCH; i++) {
        if (i < b->n)
            db_bind_int(b->run, i + 1, w->rowids[from + i]);
        else
            db_bind_null(b->run, i + 1);
    }
    int rc, got = 0, ncols = -1;
    while ((rc = db_step(b->run)) == DB_ROW) {
        if (ncols < 0)
            ncols = db_column_count(b->run);
        long long rowid = db_column_int64(b->run, ncols - 1);
        int k = 0;
        while (k < b->n && w->rowids[from + k] != rowid)
            k++;
        if (k == b->n || b->r[k].id[0])
            continue; /* cannot be: the rowids bound are the batch's, each once */
        if (read_run_row(b->run, &b->r[k]) < 0) {
            db_reset(b->run);
            return ed_fail(err, w->st->path, 0, "out of memory");
        }
        got++;
    }
    db_reset(b->run);
    if (rc != DB_DONE)
        return store_db_fail(w->st, err, "reading the run");
    if (got < b->n) /* gone since it was listed: cannot be, inside one snapshot */
        return ed_fail(err, w->st->path, 0, "a run listed is no longer there");
    for (int i = 0; i < b->n; i++) /* the row's counts: what its children's rows now say */
        b->r[i].ntiming = b->r[i].nevents = 0;
    batch_sort(b);
    DbStmt *q[] = {b->timing, b->events, b->advice};
    rc = 0;
    for (int j = 0; rc == 0 && j < 3; j++) {
        if (!q[j])
            continue;
        for (int i = 0; i < WALK_BATCH; i++) {
            if (i < b->n)
                db_bind_text(q[j], i + 1, b->r[i].id);
            else
                db_bind_null(q[j], i + 1);
        }
        rc = j < 2 ? batch_children(b, q[j], j == 1) : batch_advice(b, q[j]);
        db_reset(q[j]);
    }
    if (rc == -1)
        return ed_fail(err, w->st->path, 0, "out of memory");
    if (rc < 0)
        return store_db_fail(w->st, err, "reading the run");
    return 0;
}

/* Run i of w's listing into r, from its batch (read when i is not in it): 1, or -1 with err. */
static int batch_take(StoreWalk *w, int i, RunRecord *r, EdError *err)
{
    WalkBatch *b = w->batch;
    if ((i < b->from || i >= b->from + b->n || !b->r[i - b->from].id[0]) && batch_read(w, i, err) < 0)
        return -1;
    *r = b->r[i - b->from];
    memset(&b->r[i - b->from], 0, sizeof *r); /* handed over */
    return 1;
}

/* w's statements on its Store's connection. 0 or -1 (err). */
static int walk_prepare(StoreWalk *w, unsigned events_only, EdError *err)
{
    char cols[2048], one[4096], ev[512], kinds[400];
    run_cols_sql(cols, sizeof cols, "", 1, 1);
    snprintf(one, sizeof one, "SELECT %s FROM runs WHERE rowid=?1", cols);
    event_kinds_sql(kinds, sizeof kinds, events_only);
    snprintf(ev, sizeof ev, "SELECT " EVENT_COLS " FROM events WHERE run_id=?1%s ORDER BY seq", kinds);
    Db *db = w->st->db;
    if (db_prepare(db, one, &w->run) != 0
        || db_prepare(db, "SELECT " TIMING_COLS " FROM timing WHERE run_id=?1 ORDER BY idx", &w->timing) != 0
        || db_prepare(db, ev, &w->events) != 0
        || db_prepare(db, ADVICE_SQL, &w->advice) != 0)
        return store_db_fail(w->st, err, "reading the run list");
    if (db_server(db) && batch_prepare(w, cols, kinds, err) < 0)
        return -1;
    /* no advice recorded in this snapshot (a store of runs before v5, or of scripts): no
     * look-up a run for it (issue 27) */
    long any = 1;
    if (db_count_of(db, "SELECT EXISTS (SELECT 1 FROM advice)", &any) == 0 && !any) {
        db_finalize(w->advice);
        w->advice = NULL;
        if (w->batch) {
            db_finalize(w->batch->advice);
            w->batch->advice = NULL;
        }
    }
    return 0;
}

/* The rowids f and d select into w (and, by driver, where each driver begins). 0 or -1 (err). */
static int walk_list(StoreWalk *w, const StoreFilter *f, const StoreDates *d, EdError *err)
{
    Store *st = w->st;
    char sql[1024];
    filter_sql(sql, sizeof sql, f->by_driver ? "rowid, driver" : "rowid", f, d);
    DbStmt *s;
    if (db_prepare(st->db, sql, &s) != 0)
        return store_db_fail(st, err, "preparing the run list");
    filter_bind(s, f, d);
    int rc, cap = 0, scap = 0;
    char last[STORE_DRIVER_MAX] = "";
    while ((rc = db_step(s)) == DB_ROW) {
        long long *g = ed_grow(w->rowids, w->n, &cap, 256, sizeof *w->rowids);
        if (!g) {
            db_finalize(s);
            return ed_fail(err, st->path, 0, "out of memory");
        }
        w->rowids = g;
        if (f->by_driver) {
            const char *dv = db_column_text(s, 1);
            if (w->n == 0 || strcmp(dv ? dv : "", last) != 0) {
                int *ns = ed_grow(w->starts, w->nstarts, &scap, 64, sizeof *w->starts);
                if (!ns) {
                    db_finalize(s);
                    return ed_fail(err, st->path, 0, "out of memory");
                }
                w->starts = ns;
                w->starts[w->nstarts++] = w->n;
                ed_strlcpy(last, dv ? dv : "", sizeof last);
            }
        }
        w->rowids[w->n++] = db_column_int64(s, 0);
    }
    db_finalize(s);
    if (rc != DB_DONE)
        return store_db_fail(st, err, "reading the run list");
    return 0;
}

/* The drivers f and d select, with how many runs each, into w (drivers, starts, n): one pass
 * over the ranking index when no date bounds ask for the rows (the runs' pages are read by
 * whoever then reads the runs, not twice).  0 or -1 (err). */
typedef struct DriverCount {
    char *name;
    int   n;
} DriverCount;

static int by_name(const void *a, const void *b)
{
    return strcmp(((const DriverCount *)a)->name, ((const DriverCount *)b)->name);
}

static int walk_list_drivers(StoreWalk *w, const StoreFilter *f, const StoreDates *d, EdError *err)
{
    Store *st = w->st;
    char where[1024], sql[2048];
    filter_where(where, sizeof where, f, d);
    /* over the ranking index in its own order (group key, status, driver): no sort, the counts
     * of a driver in each group merged here, the drivers then in the listing's (BINARY) order */
    int rank = f->line_hash && f->stock_hash && !(d && (d->since || d->until));
    if (rank)
        snprintf(sql, sizeof sql, "SELECT driver, count(*) FROM runs INDEXED BY runs_rank%s"
                 " GROUP BY options_hash, policy_hash, status, driver", where);
    else
        snprintf(sql, sizeof sql, "SELECT driver, count(*) FROM runs%s GROUP BY driver ORDER BY driver", where);
    DbStmt *s;
    if (db_prepare(st->db, sql, &s) != 0)
        return store_db_fail(st, err, "preparing the run list");
    filter_bind(s, f, d);
    DriverCount *v = NULL;
    int rc, cap = 0, k = 0, oom = 0;
    while (!oom && (rc = db_step(s)) == DB_ROW) {
        const char *dv = db_column_text(s, 0);
        DriverCount *nv = ed_grow(v, k, &cap, 64, sizeof *v);
        char *name = nv ? strdup(dv ? dv : "") : NULL;
        if (nv)
            v = nv;
        if (!name) {
            oom = 1;
            break;
        }
        v[k].name = name;
        v[k++].n = db_column_int(s, 1);
    }
    db_finalize(s);
    if (!oom && rc != DB_DONE) {
        for (int i = 0; i < k; i++)
            free(v[i].name);
        free(v);
        return store_db_fail(st, err, "reading the run list");
    }
    if (k > 1)
        qsort(v, (size_t)k, sizeof *v, by_name);
    int dcap = 0, scap = 0;
    for (int i = 0; i < k && !oom; i++) {
        if (w->nstarts > 0 && strcmp(w->drivers[w->nstarts - 1], v[i].name) == 0) {
            w->n += v[i].n; /* the same driver in another group */
            continue;
        }
        int *ns = ed_grow(w->starts, w->nstarts, &scap, 64, sizeof *w->starts);
        if (ns)
            w->starts = ns;
        char **nd = ns ? ed_grow(w->drivers, w->nstarts, &dcap, 64, sizeof *w->drivers) : NULL;
        if (!nd) {
            oom = 1;
            break;
        }
        w->drivers = nd;
        w->drivers[w->nstarts] = v[i].name;
        v[i].name = NULL; /* the walk's now */
        w->starts[w->nstarts++] = w->n;
        w->n += v[i].n;
    }
    for (int i = 0; i < k; i++)
        free(v[i].name);
    free(v);
    return oom ? ed_fail(err, st->path, 0, "out of memory") : 0;
}

int store_walk_start(Store *st, const StoreFilter *f, const StoreDates *d, StoreWalk **out, EdError *err)
{
    return store_walk_start_kinds(st, f, d, 0, out, err);
}

/* store_walk_start_kinds, the whole file mapped for a walk over most of the store only when
 * whole (store_each_run, the export's stream, has a memory target: it reads its pages). */
static int walk_start(Store *st, const StoreFilter *f, const StoreDates *d, unsigned events_only, int whole,
                      StoreWalk **out, EdError *err);

int store_walk_start_kinds(Store *st, const StoreFilter *f, const StoreDates *d, unsigned events_only, StoreWalk **out,
                           EdError *err)
{
    return walk_start(st, f, d, events_only, 1, out, err);
}

static int walk_start(Store *st, const StoreFilter *f, const StoreDates *d, unsigned events_only, int whole,
                      StoreWalk **out, EdError *err)
{
    *out = NULL;
    StoreWalk *w = calloc(1, sizeof *w);
    if (!w)
        return ed_fail(err, st->path, 0, "out of memory");
    w->st = st;
    /* read, not mapped, while it lists (a walk of a few runs faults in few pages: the page
     * cache alone stays ~2 MB); a walk over most of the store's runs then maps the whole file
     * (up to SQLite's 2 GB limit) and fills the map at once (issue 27): each page through
     * read() is a system call and a copy, a third of `scores report`'s time on 10^5 runs.  The
     * mapped pages are the file's own page cache, counted in the process's RSS (~ the file's
     * size) but shared and dropped by the kernel under pressure, not memory the report takes;
     * the report has no memory target, the leaderboard (which reads a few pages) keeps its map
     * off */
    store_mmap(st, 0);
    if (db_exec(st->db, "BEGIN") != 0) {
        store_walk_end(w);
        return store_db_fail(st, err, "reading the runs");
    }
    w->began = 1;
    if (walk_list(w, f, d, err) < 0 || walk_prepare(w, events_only, err) < 0) {
        store_walk_end(w);
        return -1;
    }
    if (whole && walk_is_whole(st, w->n)) {
        FileMaps seen;
        file_maps(st->path, &seen);
        store_mmap(st, STORE_MMAP_WHOLE);
        if (db_exec(st->db, "SELECT count(*) FROM runs WHERE rowid=0") == 0) /* the map made */
            store_populate(st, &seen);
    }
    *out = w;
    return 0;
}

/* A twin of st, begun while nothing can be committed (st holds the write lock, or checks the
 * data version before and after): its own read-only connection to st's file (not waiting
 * long: a lock in the way means one connection, not a stall), mapped as mmap says, in a read
 * transaction whose snapshot is st's; maps (may be NULL): the maps of the file its first read
 * made.  0, or -1 (*ts NULL). */
static int twin_begin(Store *st, int mmap, Store **ts, FileMaps *maps)
{
    FileMaps seen;
    EdError e;
    if (maps) /* /proc/self/maps read only when the new map is asked for */
        file_maps(st->path, &seen);
    if (open_readonly_waiting(ts, st->path, 100, &e) < 0) {
        *ts = NULL;
        return -1;
    }
    store_mmap(*ts, mmap);
    if (db_exec((*ts)->db, "BEGIN") != 0 || db_exec((*ts)->db, "SELECT count(*) FROM runs WHERE rowid=0") != 0) {
        store_close(*ts);
        *ts = NULL;
        return -1;
    }
    sqlite3_busy_timeout(store_db(*ts), 10000); /* its snapshot held: as store_open_readonly waits */
    if (maps)
        file_maps_new(st->path, &seen, maps);
    return 0;
}

int store_walk_start_twins(Store *st, const StoreFilter *f, const StoreDates *d, unsigned events_only, int n,
                           StoreWalk **out, StoreWalk **twins, EdError *err)
{
    *out = NULL;
    for (int i = 0; i < n; i++)
        twins[i] = NULL;
    if (db_server(st->db))
        return 1;
    StoreWalk *w = calloc(1, sizeof *w);
    if (!w)
        return ed_fail(err, st->path, 0, "out of memory");
    w->st = st;
    /* The twins' snapshots are the listing's: this connection holds the write lock (not
     * waiting for it: a writer busy means the one-connection walk) while it lists the runs and
     * each twin starts its read transaction, so nothing can be committed in between; then it
     * lets go (an empty write transaction writes nothing).  A store that cannot be written
     * here (read-only) has no such lock: the one-connection walk. */
    sqlite3 *lite = store_db(st);
    sqlite3_busy_timeout(lite, 0);
    store_mmap(st, 0); /* the listing reads the ranking index: through read(), not faulted in (issue 27) */
    int rc = db_exec(st->db, "BEGIN IMMEDIATE") == 0 ? 0 : 1;
    if (rc == 0) {
        w->began = 1;
        EdError e;
        if (walk_list_drivers(w, f, d, &e) < 0)
            rc = 1; /* whatever fails here steps aside: the one-connection walk says it, if it fails too */
        else if (w->nstarts < 2)
            rc = 1; /* one driver or none: nothing to share, the one-connection walk */
        int whole = rc == 0 && walk_is_whole(st, w->n);
        for (int i = 0; rc == 0 && i < n; i++) {
            Store *ts;
            StoreWalk *tw = calloc(1, sizeof *tw);
            if (!tw || twin_begin(st, whole ? STORE_MMAP_WHOLE : 0, &ts, whole ? &tw->maps : NULL) < 0) {
                free(tw);
                rc = 1; /* the one-connection walk */
                break;
            }
            tw->st = ts;
            tw->began = 1;
            tw->twin = 1;
            tw->first = w;
            tw->f = *f;
            tw->f.driver = ""; /* bound at each listing */
            tw->f.by_driver = 0;
            tw->has_d = d != NULL;
            if (d)
                tw->d = *d;
            twins[i] = tw;
            char sql[4096], cols[2048];
            run_cols_sql(cols, sizeof cols, "", 1, 1);
            filter_sql(sql, sizeof sql, cols, &tw->f, tw->has_d ? &tw->d : NULL);
            if (walk_prepare(tw, events_only, &e) < 0 || db_prepare(ts->db, sql, &tw->list) != 0)
                rc = 1;
        }
        db_exec(st->db, "COMMIT");
        w->began = 0;
    }
    sqlite3_busy_handler(lite, busy_wait, NULL);
    if (rc != 0) {
        for (int i = 0; i < n; i++) {
            store_walk_end(twins[i]);
            twins[i] = NULL;
        }
        store_walk_end(w);
        return rc;
    }
    *out = w;
    return 0;
}

void store_walk_fill(StoreWalk *w)
{
    maps_fill(&w->maps);
}

int store_walk_count(const StoreWalk *w)
{
    return w->n;
}

int store_walk_drivers(const StoreWalk *w, const int **starts)
{
    *starts = w->starts;
    return w->nstarts;
}

int store_walk_driver(StoreWalk *w, int k, int *from, int *to, EdError *err)
{
    (void)err;
    const StoreWalk *p = w->first ? w->first : w;
    int a = p->starts[k], b = k + 1 < p->nstarts ? p->starts[k + 1] : p->n;
    if (!w->first) {
        *from = a;
        *to = b;
        return 0;
    }
    /* a twin: driver k's runs in the listing's order, each run's row read as it is listed (one
     * statement, not a listing then a look-up by rowid a run: issue 27) */
    w->f.driver = p->drivers[k];
    db_reset(w->list);
    filter_bind(w->list, &w->f, w->has_d ? &w->d : NULL);
    w->ndriver = p->drivers[k];
    *from = 0;
    *to = b - a;
    return 0;
}

int store_walk_next(StoreWalk *w, RunRecord *r, EdError *err)
{
    memset(r, 0, sizeof *r);
    if (w->next >= w->n)
        return 0;
    if (w->batch)
        return batch_take(w, w->next++, r, err);
    db_bind_int(w->run, 1, w->rowids[w->next++]);
    return walk_read(w, r, err);
}

int store_walk_read_at(StoreWalk *w, int i, RunRecord *r, EdError *err)
{
    memset(r, 0, sizeof *r);
    if (w->first) { /* a twin: the next row of its driver's listing (store_walk_driver) */
        int rc = db_step(w->list);
        if (rc != DB_ROW) {
            db_reset(w->list);
            if (rc == DB_DONE) /* cannot be, inside one snapshot */
                return ed_fail(err, w->st->path, 0, "the runs of %s changed while listed", w->ndriver);
            return store_db_fail(w->st, err, "reading the run");
        }
        if (read_run_row(w->list, r) < 0) {
            record_free(r);
            return ed_fail(err, w->st->path, 0, "out of memory");
        }
        return read_children(w->st, w->timing, w->events, w->advice, r, err);
    }
    if (i < 0 || i >= w->n)
        return 0;
    if (w->batch)
        return batch_take(w, i, r, err);
    db_bind_int(w->run, 1, w->rowids[i]);
    return walk_read(w, r, err);
}

void store_walk_end(StoreWalk *w)
{
    if (!w)
        return;
    batch_free(w->batch);
    db_finalize(w->run);
    db_finalize(w->timing);
    db_finalize(w->events);
    db_finalize(w->advice);
    db_finalize(w->list);
    if (w->began)
        db_exec(w->st->db, "COMMIT");
    free(w->rowids);
    if (w->twin) {
        store_close(w->st); /* its own */
        free(w);
        return;
    }
    store_mmap(w->st, 1); /* as store_open set it */
    free(w->starts);
    for (int i = 0; w->drivers && i < w->nstarts; i++)
        free(w->drivers[i]);
    free(w->drivers);
    free(w);
}

/* Every row of s (bound) into the growing array v of *n elements of sz bytes, each filled by
 * fill; returns the array (moved as it grew), *rc 0, -1 out of memory, -2 db. */
static void *read_rows(DbStmt *s, void *v, int *n, size_t sz, void (*fill)(DbStmt *s, void *elem), int *rc)
{
    int cap = 0;
    *n = 0;
    while ((*rc = db_step(s)) == DB_ROW) {
        if (row_append(s, &v, n, &cap, sz, fill) < 0) {
            *rc = -1;
            return v;
        }
    }
    *rc = *rc == DB_DONE ? 0 : -2;
    return v;
}

/* s's row appended to the array *v of *n elements of sz bytes (room for *cap), filled by fill:
 * 0, or -1 out of memory (*v as it was). */
static int row_append(DbStmt *s, void **v, int *n, int *cap, size_t sz, void (*fill)(DbStmt *s, void *elem))
{
    char *g = ed_grow(*v, *n, cap, 16, sz);
    if (!g)
        return -1;
    *v = g;
    fill(s, g + (size_t)(*n)++ * sz);
    return 0;
}

/* A timing point from its row (timing WHERE run_id=?1) */
static void fill_timing(DbStmt *s, void *elem)
{
    RunTiming *t = elem;
    t->idx = db_column_int(s, 0);
    col_text(s, 1, t->station, sizeof t->station);
    t->km = store_col_num(s, 2);
    t->stop = db_column_int(s, 3);
    t->scheduled_s = store_col_num(s, 4);
    t->actual_s = store_col_num(s, 5);
    t->delay_s = store_col_num(s, 6);
    t->reached = db_column_type(s, 6) != DB_NULL;
    t->stopped = db_column_int(s, 7);
    t->stop_error_m = store_col_num(s, 8);
}

/* An event from its row (events WHERE run_id=?1) */
static void fill_event(DbStmt *s, void *elem)
{
    RunEvent *e = elem;
    if (text_event_parse(db_column_text(s, 0), &e->kind) < 0) /* NULL: not one */
        e->kind = EV_TIMING;
    e->station = db_column_type(s, 1) == DB_NULL ? -1 : db_column_int(s, 1);
    e->km = store_col_num(s, 2);
    e->time_s = store_col_num(s, 3);
    e->value = store_col_num(s, 4);
    e->value2 = store_col_num(s, 5);
}

/* What the cab's advisory showed (v5), when the run has it (s: ADVICE_SQL, bound) into r.
 * 0, -1 out of memory, -2 db. */
static int read_advice(DbStmt *s, RunRecord *r)
{
    int rc = db_step(s);
    if (rc == DB_ROW) {
        if (advice_take(s, r) < 0)
            return -1;
        rc = db_step(s);
    }
    return rc == DB_DONE ? 0 : -2;
}

/* The advice row s is on (format, shown) into r when it is one this program reads (its format,
 * whole records); another is left out.  0, or -1 out of memory. */
static int advice_take(DbStmt *s, RunRecord *r)
{
    const char *fmt = (const char *)db_column_text(s, 0);
    int bytes = db_column_bytes(s, 1);
    const void *blob = db_column_blob(s, 1);
    if (fmt && !strcmp(fmt, STORE_ADVICE_FORMAT) && blob && bytes > 0 && bytes % STORE_ADVICE_REC == 0) {
        if (!(r->advice = malloc((size_t)bytes)))
            return -1;
        memcpy(r->advice, blob, (size_t)bytes);
        r->advice_len = (size_t)bytes;
    }
    return 0;
}

/* After the run's row (in r): its timing points, events and advice record by the statements
 * t, e and a (prepared; reset here).  1, or -1 with err (r freed). */
static int read_children(Store *st, DbStmt *t, DbStmt *e, DbStmt *a, RunRecord *r, EdError *err)
{
    DbStmt *q[] = {t, e, a}; /* a NULL: no advice in the store */
    int rc = 0;
    for (int i = 0; rc == 0 && i < 3; i++) {
        if (!q[i])
            continue;
        db_bind_text(q[i], 1, r->id);
        if (i == 0)
            r->timing = read_rows(q[i], r->timing, &r->ntiming, sizeof *r->timing, fill_timing, &rc);
        else if (i == 1)
            r->events = read_rows(q[i], r->events, &r->nevents, sizeof *r->events, fill_event, &rc);
        else
            rc = read_advice(q[i], r);
        db_reset(q[i]);
    }
    if (rc == 0)
        return 1;
    record_free(r);
    if (rc == -1)
        return ed_fail(err, st->path, 0, "out of memory");
    return store_db_fail(st, err, "reading the run");
}

static int walk_read(StoreWalk *w, RunRecord *r, EdError *err)
{
    int rc = db_step(w->run);
    if (rc != DB_ROW) {
        db_reset(w->run);
        if (rc == DB_DONE) /* gone since it was listed: cannot be, inside one snapshot */
            return ed_fail(err, w->st->path, 0, "a run listed is no longer there");
        return store_db_fail(w->st, err, "reading the run");
    }
    if (read_run_row(w->run, r) < 0) {
        db_reset(w->run);
        record_free(r);
        return ed_fail(err, w->st->path, 0, "out of memory");
    }
    db_reset(w->run);
    return read_children(w->st, w->timing, w->events, w->advice, r, err);
}

int store_each_run(Store *st, const StoreFilter *f, const StoreDates *d, StoreRunFn fn, void *ctx, EdError *err)
{
    StoreWalk *w;
    /* the export's stream: its pages read, not the whole file mapped (they would count in its
     * memory, ≤ 50 MB: bench/RESULTS.md, `scores: export`) */
    if (walk_start(st, f, d, 0, 0, &w, err) < 0)
        return -1;
    int ret = 0;
    for (;;) {
        RunRecord r;
        int got = store_walk_next(w, &r, err);
        if (got <= 0) {
            ret = got;
            break;
        }
        ret = fn(ctx, &r);
        record_free(&r);
        if (ret != 0)
            break;
    }
    store_walk_end(w);
    return ret;
}

int store_list_ids(Store *st, const StoreFilter *f, const StoreDates *d, char (**ids)[STORE_ID_LEN + 1], int *n,
                   EdError *err)
{
    *ids = NULL;
    *n = 0;
    char sql[1024];
    filter_sql(sql, sizeof sql, "id", f, d);
    DbStmt *s;
    if (db_prepare(st->db, sql, &s) != 0)
        return store_db_fail(st, err, "preparing the run list");
    filter_bind(s, f, d);
    int rc, cap = 0;
    while ((rc = db_step(s)) == DB_ROW) {
        char (*g)[STORE_ID_LEN + 1] = ed_grow(*ids, *n, &cap, 256, sizeof **ids);
        if (!g) {
            db_finalize(s);
            free(*ids);
            *ids = NULL;
            *n = 0;
            return ed_fail(err, st->path, 0, "out of memory");
        }
        *ids = g;
        col_text(s, 0, (*ids)[(*n)++], STORE_ID_LEN + 1);
    }
    db_finalize(s);
    if (rc != DB_DONE) {
        free(*ids);
        *ids = NULL;
        *n = 0;
        return store_db_fail(st, err, "reading the run list");
    }
    return 0;
}


int store_get_run(Store *st, const char *id, RunRecord *r, EdError *err)
{
    memset(r, 0, sizeof *r);
    size_t len = strlen(id);
    if (len < 6 || len > STORE_ID_LEN || !text_is_hex(id, 0))
        return ed_fail(err, st->path, 0, "run id '%.40s': expected 6 … 32 lower-case hex digits", id);
    char hi[STORE_ID_LEN + 2];
    snprintf(hi, sizeof hi, "%sg", id); /* every id with this prefix sorts below prefix+"g" */
    char cols[2048], sql[4096];
    run_cols_sql(cols, sizeof cols, "", 1, 1);
    snprintf(sql, sizeof sql, "SELECT %s FROM runs WHERE id >= ?1 AND id < ?2 LIMIT 2", cols);
    DbStmt *s;
    if (db_prepare(st->db, sql, &s) != 0)
        return store_db_fail(st, err, "preparing the run query");
    db_bind_text(s, 1, id);
    db_bind_text(s, 2, hi);
    int rc = db_step(s);
    if (rc != DB_ROW) {
        db_finalize(s);
        if (rc == DB_DONE) {
            ed_fail(err, st->path, 0, "no run %s", id);
            return 0;
        }
        return store_db_fail(st, err, "reading the run");
    }
    if (read_run_row(s, r) < 0) {
        db_finalize(s);
        record_free(r);
        return ed_fail(err, st->path, 0, "out of memory");
    }
    if (db_step(s) == DB_ROW) {
        db_finalize(s);
        record_free(r);
        ed_fail(err, st->path, 0, "run id prefix %s is ambiguous; give more digits", id);
        return 0;
    }
    db_finalize(s);

    /* timing points and events */
    DbStmt *t = NULL, *e = NULL;
    if (db_prepare(st->db,
                   "SELECT idx, station, km, stop, scheduled_s, actual_s, delay_s, stopped, stop_error_m"
                   " FROM timing WHERE run_id=?1 ORDER BY idx",
                   &t) != 0
        || db_prepare(st->db, "SELECT kind, station, km, time_s, value, value2 FROM events WHERE run_id=?1 ORDER BY seq",
                      &e) != 0) {
        db_finalize(t);
        store_db_fail(st, err, "reading the run");
        record_free(r);
        return -1;
    }
    DbStmt *a = NULL;
    if (db_prepare(st->db, ADVICE_SQL, &a) != 0) {
        db_finalize(t);
        db_finalize(e);
        store_db_fail(st, err, "reading the run");
        record_free(r);
        return -1;
    }
    rc = read_children(st, t, e, a, r, err);
    db_finalize(t);
    db_finalize(e);
    db_finalize(a);
    return rc;
}

int store_best_on_time_fuel(Store *st, const char *line_hash, const char *stock_hash, double *fuel_l,
                            EdError *err)
{
    *fuel_l = NAN;
    DbStmt *s;
    if (db_prepare(st->db, "SELECT min(fuel_l) FROM runs WHERE line_hash=?1 AND stock_hash=?2"
                           " AND status='finished' AND on_time=1 AND fuel_l > 0", &s) != 0)
        return store_db_fail(st, err, "preparing the reference query");
    db_bind_text(s, 1, line_hash);
    db_bind_text(s, 2, stock_hash);
    int rc = db_step(s);
    if (rc == DB_ROW)
        *fuel_l = store_col_num(s, 0);
    db_finalize(s);
    if (rc != DB_ROW)
        return store_db_fail(st, err, "reading the reference");
    return 0;
}

int store_counts(Store *st, long *runs, long *timing, long *events, EdError *err)
{
    if (db_count_of(st->db, "SELECT count(*) FROM runs", runs) < 0
        || db_count_of(st->db, "SELECT count(*) FROM timing", timing) < 0
        || db_count_of(st->db, "SELECT count(*) FROM events", events) < 0)
        return store_db_fail(st, err, "counting runs");
    return 0;
}

/* SQLite's PRAGMA integrity_check (a server keeps its pages itself): 0 sound, 1 not (err), -1 error. */

/* ---- the content hash (over hash.c's parts) ---- */

#define HASH_TWINS_MAX 4

/* How many connections the hash reads its parts with: one a processor, up to HASH_TWINS_MAX. */
static int hash_conns_wanted(void)
{
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    return cores < 2 ? 1 : cores > HASH_TWINS_MAX ? HASH_TWINS_MAX : (int)cores;
}

/* The content hash's connections: up to HASH_TWINS_MAX read-only connections of st's file (one
 * a processor) in one snapshot, without a lock: st's connection reads the store's data version
 * (PRAGMA data_version, which changes when any other connection commits) before the first
 * begins its read transaction and after the last has, and the two are equal only when nothing
 * was committed in between, so all began on one snapshot; else, as on one core, 0: st's own
 * connection reads every part.  Writers are never held up, and a store read-only here
 * has its twins too.  Each reads its pages with read(), not mapped: the parts' rows are
 * everywhere in the file, and a map of it each was a first touch of every page twice (1.65 s
 * of CPU on 10^5 runs against 1.27 s, 0.86 s wall against 0.70 s on two cores). */
static int hash_twins(Store *st, Store **tw)
{
    int n = hash_conns_wanted(), k = 0;
    long before, after;
    if (n < 2 || db_count_of(st->db, "PRAGMA data_version", &before) < 0)
        return 0;
    while (k < n && twin_begin(st, 0, &tw[k], NULL) == 0)
        k++;
    if (k < n || db_count_of(st->db, "PRAGMA data_version", &after) < 0 || after != before) {
        while (k > 0)
            store_close(tw[--k]);
    }
    return k;
}

/* The hash's plan on a server, for its transaction only: each part read in key order through
 * its table's primary key, not gathered by a bitmap scan and sorted (a part of the runs is
 * 25 MB of rows), and by its connection's backend alone (the connections are the parallelism;
 * the server's parallel workers competed with them): 2.7 s on 10^5 runs against 3.9 s. */
#define HASH_SERVER_PLAN                                                                                            \
    "SET LOCAL enable_bitmapscan = off; SET LOCAL enable_seqscan = off; SET LOCAL max_parallel_workers_per_gather = 0"

/* On a server: st's connection in a read transaction (REPEATABLE READ) and up to n - 1 more
 * connections in its very snapshot (pg_export_snapshot, SET TRANSACTION SNAPSHOT), each a
 * backend of its own on the server, into dbs.  How many (1: st's alone; a connection that
 * cannot be made or take the snapshot is not used), or -1 when st's transaction cannot begin
 * (st's error; the caller rolls it back). */
static int hash_server_conns(Store *st, int n, Db **dbs)
{
    dbs[0] = st->db;
    if (db_exec(st->db, "BEGIN") != 0 || db_exec(st->db, HASH_SERVER_PLAN) != 0)
        return -1;
    char snap[64] = "";
    DbStmt *q;
    if (n > 1 && db_prepare(st->db, "SELECT pg_export_snapshot()", &q) == 0) {
        if (db_step(q) == DB_ROW && db_column_text(q, 0))
            ed_strlcpy(snap, db_column_text(q, 0), sizeof snap);
        db_finalize(q);
    }
    if (!*snap || strspn(snap, "0123456789ABCDEFabcdef-") != strlen(snap))
        return 1;
    int k = 1;
    for (; k < n; k++) {
        char why[ED_ERR_MSG], sql[192];
        if (db_connect_again(st->db, &dbs[k], why, sizeof why) < 0)
            break;
        snprintf(sql, sizeof sql, "BEGIN ISOLATION LEVEL REPEATABLE READ; SET TRANSACTION SNAPSHOT '%s'", snap);
        if (db_exec(dbs[k], sql) != 0 || db_exec(dbs[k], HASH_SERVER_PLAN) != 0) {
            db_close(dbs[k]);
            break;
        }
    }
    return k;
}

int store_content_hash(Store *st, char out[17], EdError *err)
{
    int v;
    if (schema_version_db(st->db, st->path, &v, err) < 0)
        return -1;
    char head[64];
    snprintf(head, sizeof head, "ecodrive-store user_version=%d\n", v);
    uint64_t digest[HASH_PARTS];
    Store *tw[HASH_TWINS_MAX];
    Db *dbs[HASH_TWINS_MAX];
    int n, rc, which = 0;
    if (db_server(st->db)) {
        n = hash_server_conns(st, hash_conns_wanted(), dbs);
        rc = n < 0 ? -1 : hash_parts(dbs, n, digest, &which);
        if (rc < 0)
            ed_fail(err, st->path, 0, "hashing the store: %s", db_errmsg(dbs[which]));
        if (n < 0)
            db_exec(st->db, "ROLLBACK");
        for (int i = n - 1; i >= 0; i--) {
            db_exec(dbs[i], "COMMIT");
            if (i > 0)
                db_close(dbs[i]);
        }
    } else if ((n = hash_twins(st, tw)) > 0) {
        for (int i = 0; i < n; i++)
            dbs[i] = tw[i]->db;
        rc = hash_parts(dbs, n, digest, &which);
        if (rc < 0)
            store_db_fail(tw[which], err, "hashing the store");
        for (int i = 0; i < n; i++) {
            db_exec(tw[i]->db, "COMMIT");
            store_close(tw[i]);
        }
    } else {
        /* one read transaction: a consistent snapshot even while others write; the whole file
         * mapped (issue 27): every page is read once, and read() of each was a system call and
         * a copy (the mapped pages are the file's page cache, shared and reclaimable) */
        store_mmap(st, STORE_MMAP_WHOLE);
        rc = db_exec(st->db, "BEGIN") == 0 ? hash_parts(&st->db, 1, digest, NULL) : -1;
        if (rc < 0)
            store_db_fail(st, err, "hashing the store");
        db_exec(st->db, "COMMIT");
        store_mmap(st, 1);
    }
    if (rc < 0)
        return -1;
    text_hash_hex((unsigned long long)hash_parts_fold(head, digest), out);
    return 0;
}
