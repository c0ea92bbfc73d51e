/* import.c — merging another store (import_store, store.h).  The other file is
 * untrusted input: opened read-only and defensive, sizes checked from the record
 * headers before any value is loaded, its schema exactly the current one, every
 * value checked, rows copied with bound parameters in one transaction; a bad
 * file imports nothing.  A run already present is skipped when its content
 * hash is the same, a conflict when not. */
#include "store_int.h"

#include "../src/fnv.h"
#include "desk.h"
#include "import_check.h"
#include "isodate.h"
#include "ref_check.h"
#include "spoof.h"
#include "schema.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <sqlite3.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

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
    char bad[96];
    if (strlen(t) != n) {
        snprintf(why, whyn, "%s holds a NUL byte", name);
        return -1;
    }
    if (text_name_check(t, bad, sizeof bad) < 0) {
        snprintf(why, whyn, "%s: %s", name, bad);
        return -1;
    }
    *out = t;
    return 0;
}

/* A driver name must be in its stored form (text_name_normalize): a store
 * written before names were normalised is normalised when this ecodrive opens it
 * (rekey_migrate_names), so it is refused here until then, not imported as
 * another driver.  Returns 0, or -1 with why. */
static int import_driver_check(const char *driver, char *why, size_t n)
{
    char norm[STORE_DRIVER_MAX], bad[96];
    if (text_name_normalize(driver, norm, sizeof norm, bad, sizeof bad) < 0)
        return snprintf(why, n, "driver: %s", bad), -1;
    if (strcmp(norm, driver) != 0)
        return snprintf(why, n,
                        "driver '%.60s' is not in its normal form '%.60s' (NFC, trimmed, single spaces); open that "
                        "store once with this ecodrive, e.g. `ecodrive scores check --db FILE`, to normalise it",
                        driver, norm),
               -1;
    return 0;
}

static int is_number_or_null(sqlite3_stmt *s, int i)
{
    int t = sqlite3_column_type(s, i);
    return t == SQLITE_NULL || t == SQLITE_INTEGER || t == SQLITE_FLOAT;
}

static int copy_row(sqlite3_stmt *from, DbStmt *ins);

/* The base points of the policy a run (or a past judgement) was judged under, from its
 * stored policy text (canonical JSON, ScorePolicy.json): NAN when there is none (a v2
 * run; the sum is not checked), else the text must hash to policy_hash and hold a finite
 * [score] base.  Returns 0 with *base, or -1 with why. */
static int policy_base(const char *policy, const char *policy_hash, double *base, char *why, size_t n)
{
    *base = NAN;
    if (!policy)
        return 0;
    char h[17];
    text_hash_hex(ed_fnv1a(ED_FNV_OFFSET, policy, strlen(policy)), h);
    if (!policy_hash || strcmp(h, policy_hash) != 0)
        return snprintf(why, n, "policy_hash %.16s is not the hash of the stored policy (%s)",
                        policy_hash ? policy_hash : "NULL", h),
               -1;
    cJSON *o = cJSON_Parse(policy);
    const cJSON *sc = cJSON_GetObjectItemCaseSensitive(o, "score");
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(sc, "base");
    if (cJSON_IsNumber(b) && isfinite(b->valuedouble))
        *base = b->valuedouble;
    cJSON_Delete(o);
    if (isnan(*base))
        return snprintf(why, n, "policy is not a policy's values (no [score] base)"), -1;
    return 0;
}

/* Check one runs row of the other store; on success the counts it announces.
 * On failure why says which value is wrong. */
static int check_run_row(sqlite3_stmt *s, long *n_timing, long *n_events, char *why, size_t n)
{
    const char *const *c = columns_run;
    const char *id, *driver, *x, *lh, *sh, *mode, *status, *ph, *tf, *pol;
    if (text_col(s, c, "id", STORE_ID_LEN + 1, 0, &id, why, n) < 0)
        return -1;
    if (!text_is_hex(id, STORE_ID_LEN))
        return snprintf(why, n, "id is not %d lower-case hex digits", STORE_ID_LEN), -1;
    if (text_col(s, c, "driver", STORE_DRIVER_MAX, 0, &driver, why, n) < 0)
        return -1;
    if (!*driver)
        return snprintf(why, n, "driver is empty"), -1;
    if (import_driver_check(driver, why, n) < 0)
        return -1;
    if (text_col(s, c, "line_id", STORE_NAME_MAX, 0, &x, why, n) < 0
        || text_col(s, c, "stock_id", STORE_NAME_MAX, 0, &x, why, n) < 0
        || text_col(s, c, "date", 32, 0, &x, why, n) < 0 || text_col(s, c, "line_hash", 17, 0, &lh, why, n) < 0
        || text_col(s, c, "stock_hash", 17, 0, &sh, why, n) < 0 || text_col(s, c, "mode", 32, 0, &mode, why, n) < 0
        || text_col(s, c, "status", 32, 0, &status, why, n) < 0
        || text_col(s, c, "ref_kind", 16, 1, &x, why, n) < 0
        || text_col(s, c, "policy_hash", 17, 1, &ph, why, n) < 0
        || text_col(s, c, "trace_format", 32, 1, &tf, why, n) < 0
        || text_col(s, c, "options", 4096, 1, &x, why, n) < 0 || text_col(s, c, "policy", 4096, 1, &pol, why, n) < 0
        || text_col(s, c, "checksum", 17, 1, &x, why, n) < 0 || text_col(s, c, "options_hash", 17, 1, &x, why, n) < 0)
        return -1;
    if (!text_is_hex(lh, 16) || !(*sh == '\0' || text_is_hex(sh, 16)) || (ph && !text_is_hex(ph, 0)))
        return snprintf(why, n, "line_hash, stock_hash or policy_hash is not hex"), -1;
    RunMode m;
    RunStatus stt;
    if (text_mode_parse(mode, &m) < 0 || text_status_parse(status, &stt) < 0)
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
                      || !strcmp(name, "trace_format") || !strcmp(name, "trace") || !strcmp(name, "options")
                      || !strcmp(name, "policy") || !strcmp(name, "checksum") || !strcmp(name, "options_hash");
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
    double base;
    if (policy_base(pol, ph, &base, why, n) < 0)
        return -1;
    return import_check_run(s, c, base, time(NULL), why, n);
}

/* One past judgement (schema v4) of the other store's run: the texts checked as a run's,
 * its numbers finite and in range, its date one that exists, its score the sum of its
 * parts under its own policy's base. */
static int check_judgement_row(sqlite3_stmt *s, char *why, size_t n)
{
    const char *const *c = columns_judgement;
    const char *x, *ph, *pol;
    if (text_col(s, c, "date", 32, 0, &x, why, n) < 0 || text_col(s, c, "policy_hash", 17, 1, &ph, why, n) < 0
        || text_col(s, c, "policy", 4096, 1, &pol, why, n) < 0)
        return -1;
    if (ph && !text_is_hex(ph, 0))
        return snprintf(why, n, "policy_hash is not hex"), -1;
    for (int i = 0; c[i]; i++)
        if (strcmp(c[i], "run_id") && strcmp(c[i], "date") && strcmp(c[i], "policy_hash") && strcmp(c[i], "policy")
            && !is_number_or_null(s, i))
            return snprintf(why, n, "%s is not a number", c[i]), -1;
    if (sqlite3_column_type(s, col_index(c, "seq")) != SQLITE_INTEGER || sqlite3_column_int64(s, col_index(c, "seq")) < 1)
        return snprintf(why, n, "seq is not a whole number from 1"), -1;
    double base;
    if (policy_base(pol, ph, &base, why, n) < 0)
        return -1;
    return import_check_run(s, c, base, time(NULL), why, n);
}

/* Copy the past judgements of run id (sel selects them, ins inserts one), each checked. */
static int copy_judgements(sqlite3_stmt *sel, DbStmt *ins, const char *id, const char *other_path,
                           EdError *err)
{
    long cnt = 0;
    int rc;
    char why[320];
    sqlite3_bind_text(sel, 1, id, -1, SQLITE_TRANSIENT);
    while ((rc = sqlite3_step(sel)) == SQLITE_ROW) {
        cnt++;
        if (check_judgement_row(sel, why, sizeof why) < 0)
            return ed_fail(err, other_path, 0, "run %.32s: past judgement %ld: %s; nothing imported", id, cnt, why);
        if (copy_row(sel, ins) < 0)
            return ed_fail(err, other_path, 0, "run %.32s: a bad past judgement; nothing imported", id);
    }
    sqlite3_reset(sel);
    if (rc != SQLITE_DONE)
        return ed_fail(err, other_path, 0, "run %.32s: reading its past judgements; nothing imported", id);
    return 0;
}

/* What the advisory showed along run id (schema v5; sel selects its row, ins inserts it),
 * when the run has it: its format STORE_ADVICE_FORMAT, whole records, at most a trace's size. */
static int copy_advice(sqlite3_stmt *sel, DbStmt *ins, const char *id, const char *other_path, EdError *err)
{
    sqlite3_bind_text(sel, 1, id, -1, SQLITE_TRANSIENT);
    int rc = sqlite3_step(sel);
    if (rc == SQLITE_ROW) {
        const char *const *c = columns_advice;
        int fi = col_index(c, "format"), si = col_index(c, "shown");
        const char *fmt = (const char *)sqlite3_column_text(sel, fi);
        int bytes = sqlite3_column_type(sel, si) == SQLITE_BLOB ? sqlite3_column_bytes(sel, si) : -1;
        if (!fmt || strcmp(fmt, STORE_ADVICE_FORMAT) != 0 || bytes <= 0 || bytes % STORE_ADVICE_REC != 0
            || bytes > STORE_TRACE_MAX) {
            sqlite3_reset(sel);
            return ed_fail(err, other_path, 0,
                           "run %.32s: what its advisory showed is not whole %s records of at most %d bytes; "
                           "nothing imported",
                           id, STORE_ADVICE_FORMAT, STORE_TRACE_MAX);
        }
        if (copy_row(sel, ins) < 0) {
            sqlite3_reset(sel);
            return ed_fail(err, other_path, 0, "run %.32s: a bad advice row; nothing imported", id);
        }
        rc = sqlite3_step(sel);
    }
    sqlite3_reset(sel);
    if (rc != SQLITE_DONE)
        return ed_fail(err, other_path, 0, "run %.32s: reading what its advisory showed; nothing imported", id);
    return 0;
}

/* Every column c[i] of a child row but run_id and the text column text: a number or
 * null. Returns 0, or -1 when not. */
static int numbers_but(sqlite3_stmt *s, const char *const *c, const char *text)
{
    for (int i = 0; c[i]; i++)
        if (strcmp(c[i], "run_id") && strcmp(c[i], text) && !is_number_or_null(s, i))
            return -1;
    return 0;
}

static int check_timing_row(sqlite3_stmt *s, char *why, size_t n)
{
    const char *const *c = columns_timing;
    const char *x;
    if (text_col(s, c, "station", STORE_NAME_MAX, 0, &x, why, n) < 0)
        return -1;
    if (sqlite3_column_type(s, col_index(c, "idx")) != SQLITE_INTEGER || numbers_but(s, c, "station") < 0)
        return snprintf(why, n, "idx is not an integer or a value is not a number"), -1;
    return import_check_timing(s, c, why, n);
}

static int check_event_row(sqlite3_stmt *s, char *why, size_t n)
{
    const char *const *c = columns_event;
    const char *kind;
    SimEventKind k;
    if (text_col(s, c, "kind", 32, 0, &kind, why, n) < 0)
        return -1;
    if (text_event_parse(kind, &k) < 0)
        return snprintf(why, n, "kind '%.32s' is not an event ecodrive knows", kind), -1;
    if (sqlite3_column_type(s, col_index(c, "seq")) != SQLITE_INTEGER || numbers_but(s, c, "kind") < 0)
        return snprintf(why, n, "seq is not an integer or a value is not a number"), -1;
    return import_check_event(s, c, why, n);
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
static int copy_row(sqlite3_stmt *from, DbStmt *ins)
{
    int n = sqlite3_column_count(from);
    for (int i = 0; i < n; i++)
        if (db_bind_value(ins, i + 1, sqlite3_column_value(from, i)) != 0)
            return -1;
    return db_step_done(ins);
}

/* Before any value is read: the size of every trace and driver name, from the
 * record headers only (typeof / length of a blob does not load it), so a file
 * with a huge value is refused without holding it in memory. */
/* Copy the rows of run id that sel selects (each checked by check) with ins; exactly
 * announced of them.  what names one row in the message ("timing point": "… timing
 * points stored"). Returns 0, or -1 with err set. */
static int copy_rows(sqlite3_stmt *sel, DbStmt *ins, int (*check)(sqlite3_stmt *, char *, size_t),
                     const char *id, long announced, const char *what, const char *other_path, EdError *err)
{
    long cnt = 0;
    int rc;
    char why[200];
    sqlite3_bind_text(sel, 1, id, -1, SQLITE_TRANSIENT);
    while ((rc = sqlite3_step(sel)) == SQLITE_ROW) {
        if (check(sel, why, sizeof why) < 0)
            return ed_fail(err, other_path, 0, "run %.32s: %s %ld: %s; nothing imported", id, what, cnt + 1, why);
        if (copy_row(sel, ins) < 0)
            return ed_fail(err, other_path, 0, "run %.32s: a bad %s; nothing imported", id, what);
        cnt++;
    }
    sqlite3_reset(sel);
    if (rc != SQLITE_DONE || cnt != announced)
        return ed_fail(err, other_path, 0, "run %.32s: %ld %ss stored, %ld announced; nothing imported", id, cnt,
                       what, announced);
    return 0;
}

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

/* The other store's statements finalized (NULL ones too), then the store closed. */
static void close_other(Db *o, sqlite3_stmt *sel, sqlite3_stmt *selt, sqlite3_stmt *sele, DbStmt *exists)
{
    sqlite3_finalize(sel);
    sqlite3_finalize(selt);
    sqlite3_finalize(sele);
    db_finalize(exists);
    db_close(o);
}

int import_store(Store *st, const char *other_path, long *added, long *skipped, EdError *err)
{
    StoreImportOpts o = {0, 1, 1, 0};
    StoreImportResult r;
    int rc = import_store_ex(st, other_path, &o, &r, err);
    *added = r.added;
    *skipped = r.skipped;
    return rc;
}

/* A line or stock id that names a directory under lines/ or stock/ (no path). */
static int plain_id(const char *s)
{
    if (!s || !*s || *s == '.')
        return 0;
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') || *s == '-'
              || *s == '_' || *s == '.'))
            return 0;
    return 1;
}

/* The other store's run (current row of sel): its plan reference against the plan here. */
static int import_ref(RefCheck *rc, sqlite3_stmt *sel, char *why, size_t n, StoreImportResult *res)
{
    const char *const *c = columns_run;
#define T(name) ((const char *)sqlite3_column_text(sel, col_index(c, name)))
    const char *kind = T("ref_kind");
    if (!kind || strcmp(kind, "plan") != 0)
        return 0;
    const char *line_id = T("line_id"), *stock_id = T("stock_id");
    if (!plain_id(line_id) || !plain_id(stock_id)) {
        res->refs_unchecked++;
        return 0;
    }
    double ref = sqlite3_column_double(sel, col_index(c, "ref_fuel_l")), plan;
    int r = ref_check_run(rc, line_id, T("line_hash"), stock_id, T("stock_hash"), T("options"), kind, ref, &plan,
                          why, n);
#undef T
    if (r == REF_OK)
        res->refs_checked++;
    else if (r == REF_UNCHECKED)
        res->refs_unchecked++;
    return r == REF_FORGED || r < 0 ? -1 : 0;
}

/* 1 when id is remembered as deleted here (desk_delete_run; q: prepare_import's), 0 when not,
 * -1 error. */
static int was_deleted(DbStmt *q, const char *id)
{
    db_bind_text(q, 1, id);
    int rc = db_step(q);
    db_reset(q);
    return rc == DB_ROW ? 1 : rc == DB_DONE ? 0 : -1;
}

/* The id of another run here (by this driver at this date) with run id's recorded content: a
 * copy under a new id.  Cab runs only (check.c: a scripted or virtual driver's runs repeat to the
 * bit).  1 with other, 0 none, -1 error. */
static int copy_of(Store *st, const char *id, char other[STORE_ID_LEN + 1])
{
    DbStmt *q;
    if (db_prepare(st->db,
                   "SELECT b.id FROM runs a JOIN runs b ON b.driver=a.driver AND b.date=a.date AND b.id!=a.id"
                   " WHERE a.id=?1 AND a.mode='cab' AND b.mode='cab' AND b.line_hash=a.line_hash AND b.stock_hash=a.stock_hash"
                   " AND b.fuel_l IS NOT DISTINCT FROM a.fuel_l AND b.time_s IS NOT DISTINCT FROM a.time_s"
                   " AND b.distance_km IS NOT DISTINCT FROM a.distance_km AND b.trace IS NOT DISTINCT FROM a.trace LIMIT 1",
                   &q) != 0)
        return -1;
    db_bind_text(q, 1, id);
    int rc = db_step(q);
    if (rc == DB_ROW)
        ed_strlcpy(other, db_column_text(q, 0) ? db_column_text(q, 0) : "", STORE_ID_LEN + 1);
    db_finalize(q);
    return rc == DB_ROW ? 1 : rc == DB_DONE ? 0 : -1;
}

/* One import (import_store_ex): the other file and its statements, the statements here, what
 * is counted so far and the conflicts found (the file is refused after the last run, naming
 * them all). */
typedef struct Import {
    Store                   *st;
    const char              *path; /* the other file */
    const StoreImportOpts   *opts;
    StoreImportResult       *res;
    sqlite3                 *o;  /* the other file, read only */
    Db                      *od; /* o, for the hashes (owns o) */
    sqlite3_stmt            *sel, *selt, *sele, *selj, *sela; /* its runs, timing, events, judgements, advice */
    DbStmt                  *exists, *insj, *deleted; /* here: a run by id; a past judgement inserted;
                                                       a run remembered as deleted, by id */
    RefCheck                 refc;
    ScorePolicy              spol; /* the store's policy, when has_pol */
    int                      has_pol;
    NameSpoof               *spoof;
    long                     added, skipped, nrow, nconflict;
    char                     conflicts[6 * (STORE_ID_LEN + 2) + 8]; /* the first five, ", " between */
} Import;

/* Phase 1: the other file opened read-only, nothing in it able to run code, no value larger
 * than a run's largest trace loaded.  0, or -1 with err. */
static int open_other(Import *im, EdError *err)
{
    struct stat sb;
    if (stat(im->path, &sb) != 0)
        return ed_fail(err, im->path, 0, "cannot open: %s", strerror(errno));
    if (!S_ISREG(sb.st_mode))
        return ed_fail(err, im->path, 0, "not a regular file");
    sqlite3 *o = NULL;
    int orc = sqlite3_open_v2(im->path, &o, SQLITE_OPEN_READONLY, NULL);
    im->od = o ? db_wrap_sqlite(o, 1) : NULL;
    if (!im->od)
        sqlite3_close_v2(o);
    else
        im->o = o;
    if (orc != SQLITE_OK || !im->od)
        return ed_fail(err, im->path, 0, "cannot open as a score store: %s",
                       im->od ? sqlite3_errmsg(o) : "out of memory");
    /* nothing in the file may run code: no trusted schema, defensive mode, reads only */
    sqlite3_db_config(o, SQLITE_DBCONFIG_TRUSTED_SCHEMA, 0, (int *)NULL);
    sqlite3_db_config(o, SQLITE_DBCONFIG_DEFENSIVE, 1, (int *)NULL);
    sqlite3_db_config(o, SQLITE_DBCONFIG_ENABLE_TRIGGER, 0, (int *)NULL);
    sqlite3_db_config(o, SQLITE_DBCONFIG_ENABLE_VIEW, 0, (int *)NULL);
    /* no value larger than a run's largest trace is ever loaded */
    sqlite3_limit(o, SQLITE_LIMIT_LENGTH, STORE_TRACE_MAX);
    sqlite3_busy_timeout(o, 10000);
    if (sqlite3_exec(o, "PRAGMA query_only=1", NULL, NULL, NULL) != SQLITE_OK)
        return ed_fail(err, im->path, 0, "not a sound score store (%s); nothing imported", sqlite3_errmsg(o));
    return 0;
}

/* Phase 2: the other file sound (SQLite's integrity check), its schema exactly the current one,
 * its sizes within bounds (check_sizes).  0, or -1 with err. */
static int check_other(Import *im, EdError *err)
{
    sqlite3 *o = im->o;
    sqlite3_stmt *ic;
    if (sqlite3_prepare_v2(o, "PRAGMA integrity_check", -1, &ic, NULL) != SQLITE_OK)
        return ed_fail(err, im->path, 0, "not a sound score store (%s); nothing imported", sqlite3_errmsg(o));
    int rc = sqlite3_step(ic);
    const char *icres = rc == SQLITE_ROW ? (const char *)sqlite3_column_text(ic, 0) : NULL;
    if (!icres || strcmp(icres, "ok") != 0) {
        /* one line: SQLite's report has newlines */
        char what[160];
        ed_strlcpy(what, icres ? icres : sqlite3_errmsg(o), sizeof what);
        for (char *p = what; *p; p++)
            if ((unsigned char)*p < 0x20)
                *p = ' ';
        ed_fail(err, im->path, 0, "not a sound score store (integrity check: %s); nothing imported", what);
        sqlite3_finalize(ic);
        return -1;
    }
    sqlite3_finalize(ic);
    if (schema_check(o, im->path, err) < 0 || check_sizes(o, im->path, err) < 0)
        return -1;
    return 0;
}

/* Phase 3: the statements: the other file's tables read column by column (columns.h), a run
 * looked up here, a past judgement inserted; the deleted runs' table made.  0, or -1 with err. */
static int prepare_import(Import *im, EdError *err)
{
    Store *st = im->st;
    if (prepare_select(im->o, "runs", columns_run, "ORDER BY rowid", &im->sel) < 0
        || prepare_select(im->o, "timing", columns_timing, "WHERE run_id=?1 ORDER BY idx", &im->selt) < 0
        || prepare_select(im->o, "events", columns_event, "WHERE run_id=?1 ORDER BY seq", &im->sele) < 0
        || prepare_select(im->o, "judgements", columns_judgement, "WHERE run_id=?1 ORDER BY seq", &im->selj) < 0
        || prepare_select(im->o, "advice", columns_advice, "WHERE run_id=?1", &im->sela) < 0)
        return ed_fail(err, im->path, 0, "reading the store: %s", sqlite3_errmsg(im->o));
    char jsql[1024];
    size_t jl = (size_t)snprintf(jsql, sizeof jsql, "INSERT INTO judgements(");
    int nj = 0;
    for (; columns_judgement[nj]; nj++)
        jl += (size_t)snprintf(jsql + jl, sizeof jsql - jl, "%s%s", nj ? "," : "", columns_judgement[nj]);
    jl += (size_t)snprintf(jsql + jl, sizeof jsql - jl, ") VALUES(");
    for (int k = 0; k < nj; k++)
        jl += (size_t)snprintf(jsql + jl, sizeof jsql - jl, "%s?", k ? "," : "");
    snprintf(jsql + jl, sizeof jsql - jl, ")");
    if (db_prepare(st->db, "SELECT 1 FROM runs WHERE id=?1", &im->exists) != 0
        || db_prepare(st->db, jsql, &im->insj) != 0)
        return store_db_fail(st, err, "preparing the import");
    /* the deleted runs' table there before the transaction (a statement failing inside one on a
     * server would abort it) */
    if (db_exec_ddl(st->db, "CREATE TABLE IF NOT EXISTS " SCHEMA_DELETED_TABLE
                            " (id TEXT PRIMARY KEY, checksum TEXT, date TEXT NOT NULL)") != 0
        || db_prepare(st->db, "SELECT 1 FROM " SCHEMA_DELETED_TABLE " WHERE id=?1", &im->deleted) != 0)
        return store_db_fail(st, err, "preparing the import");
    return 0;
}

/* The current run's id when it is one (32 hex digits), else NULL: the messages name it. */
static const char *row_id(sqlite3_stmt *sel)
{
    const unsigned char *rid = sqlite3_column_text(sel, 0);
    return rid && text_is_hex((const char *)rid, STORE_ID_LEN) ? (const char *)rid : NULL;
}

/* A date that cannot be (a laptop's clock ahead or reset): that run refused with the real
 * reason, the others still taken (unless all or nothing).  1 refused, 0 the date is fine, -1
 * the file refused (err). */
static int refuse_date(Import *im, EdError *err)
{
    int dcol = col_index(columns_run, "date");
    const char *rdate =
        sqlite3_column_type(im->sel, dcol) == SQLITE_TEXT ? (const char *)sqlite3_column_text(im->sel, dcol) : NULL;
    char dwhy[200];
    if (!rdate || isnan(iso_utc_s(rdate)) || check_date_plausible(rdate, (long)time(NULL), dwhy, sizeof dwhy) >= 0)
        return 0;
    const char *rid = row_id(im->sel);
    if (im->opts->all_or_nothing)
        return ed_fail(err, im->path, 0, "run %ld (in file order%s%.32s): its date %s; nothing imported", im->nrow,
                       rid ? ", id " : "", rid ? rid : "", dwhy);
    StoreImportResult *res = im->res;
    if (res->nrefused < STORE_IMPORT_NAMED)
        snprintf(res->refused[res->nrefused], sizeof res->refused[0], "run %ld (in file order%s%.32s): date %s",
                 im->nrow, rid ? ", id " : "", rid ? rid : "", dwhy);
    res->nrefused++;
    return 1;
}

/* A new driver whose name looks like an existing one's (UTS #39), or mixes scripts: the file
 * refused unless --new-driver.  0, or -1 with err. */
static int check_driver(Import *im, const char *id, EdError *err)
{
    const char *drv = (const char *)sqlite3_column_text(im->sel, col_index(columns_run, "driver"));
    if (!im->spoof && name_spoof_open(&im->spoof, im->st, err) < 0)
        return -1;
    char like[STORE_DRIVER_MAX + 80];
    int sp = name_spoof_check(im->spoof, drv, like, sizeof like);
    if (sp < 0)
        return ed_fail(err, im->path, 0, "run %ld: checking its driver's name with ICU failed; nothing imported",
                       im->nrow);
    if (sp && !im->opts->new_driver) {
        if (sp == 1)
            return ed_fail(err, im->path, 0,
                           "run %ld (in file order, id %.32s): driver '%s' looks like the driver '%s' already here "
                           "(confusable, UTS #39); nothing imported (--new-driver if it is another person)",
                           im->nrow, id, drv, like);
        return ed_fail(err, im->path, 0,
                       "run %ld (in file order, id %.32s): driver '%s': %s; nothing imported (--new-driver if it "
                       "is the name)",
                       im->nrow, id, drv, like);
    }
    if (name_spoof_add(im->spoof, drv) < 0)
        return ed_fail(err, im->path, 0, "out of memory");
    return 0;
}

/* A run whose id is here already: skipped when the content is the same, a conflict (counted,
 * the first five named) when not.  0, or -1 with err. */
static int same_or_conflict(Import *im, const char *id, EdError *err)
{
    uint64_t h1 = ED_FNV_OFFSET, h2 = h1;
    if (hash_content(im->od, id, &h1) < 0)
        return ed_fail(err, im->path, 0, "reading run %.32s: %s", id, sqlite3_errmsg(im->o));
    if (hash_content(im->st->db, id, &h2) < 0)
        return store_db_fail(im->st, err, "reading a run to compare");
    uint64_t r1 = ED_FNV_OFFSET, r2 = r1;
    if (h1 != h2 && (hash_recorded(im->od, id, &r1) < 0 || hash_recorded(im->st->db, id, &r2) < 0))
        return store_db_fail(im->st, err, "reading a run to compare");
    /* the same run, re-judged (scores rescore) or renamed (scores rename-driver) in one
     * of the stores since: this store's judgement and name stay */
    if (h1 == h2 || r1 == r2) {
        im->skipped++;
        return 0;
    }
    if (im->nconflict < 5) {
        size_t k = strlen(im->conflicts);
        snprintf(im->conflicts + k, sizeof im->conflicts - k, "%s%.32s", k ? ", " : "", id);
    }
    im->nconflict++;
    return 0;
}

/* A new run copied here: its row, timing points (nt), events (ne), past judgements and advice,
 * each checked; then its checksum over the rows as the other file has them, and no run here
 * with the same recorded content under another id.  0, or -1 with err. */
static int copy_run(Import *im, const char *id, long nt, long ne, EdError *err)
{
    Store *st = im->st;
    if (copy_row(im->sel, st->ins_run) < 0)
        return store_db_fail(st, err, "importing a run");
    if (copy_rows(im->selt, st->ins_timing, check_timing_row, id, nt, "timing point", im->path, err) < 0
        || copy_rows(im->sele, st->ins_event, check_event_row, id, ne, "event", im->path, err) < 0
        || copy_judgements(im->selj, im->insj, id, im->path, err) < 0
        || copy_advice(im->sela, st->ins_advice, id, im->path, err) < 0)
        return -1;
    /* the run as written: its checksum over its row, timing points, events and past
     * judgements in the other file (a flipped byte anywhere in it shows here; after the
     * values are checked, so a forged value is named as such) */
    const char *want = (const char *)sqlite3_column_text(im->sel, col_index(columns_run, "checksum"));
    char got[17];
    if (hash_run_checksum(im->o, id, got) < 0)
        return ed_fail(err, im->path, 0, "reading run %.32s: %s", id, sqlite3_errmsg(im->o));
    if (!want || strcmp(want, got) != 0)
        return ed_fail(err, im->path, 0, "run %ld (in file order, id %.32s): %s; nothing imported", im->nrow, id,
                       want ? "its content does not match its checksum (changed since it was written)"
                            : "it has no checksum");
    char orig[STORE_ID_LEN + 1];
    int cp = copy_of(st, id, orig);
    if (cp < 0)
        return store_db_fail(st, err, "looking for a copy of the run");
    if (cp)
        return ed_fail(err, im->path, 0,
                       "run %ld (in file order, id %.32s): the same recorded content as run %.32s under another id (a "
                       "copy, counted twice); nothing imported",
                       im->nrow, id, orig);
    return 0;
}

/* A run deleted here and imported again (--undelete): no longer remembered as deleted.  0, or
 * -1 with err. */
static int undelete(Import *im, const char *id, EdError *err)
{
    DbStmt *u;
    if (db_prepare(im->st->db, "DELETE FROM " SCHEMA_DELETED_TABLE " WHERE id=?1", &u) != 0)
        return store_db_fail(im->st, err, "undeleting a run");
    db_bind_text(u, 1, id);
    int ok = db_step(u) == DB_DONE;
    db_finalize(u);
    if (!ok)
        return store_db_fail(im->st, err, "undeleting a run");
    im->res->undeleted++;
    return 0;
}

/* Phase 4, one run of the other file (im->sel's row): checked, then skipped, refused, counted
 * as a conflict or copied, in that order.  0 (the next run), or -1: the file refused (err). */
static int import_run(Import *im, EdError *err)
{
    const StoreImportOpts *opts = im->opts;
    StoreImportResult *res = im->res;
    im->nrow++;
    int r = refuse_date(im, err);
    if (r != 0)
        return r < 0 ? -1 : 0;
    long nt, ne;
    char why[320];
    if (check_run_row(im->sel, &nt, &ne, why, sizeof why) < 0) {
        const char *rid = row_id(im->sel);
        return ed_fail(err, im->path, 0,
                       "run %ld (in file order%s%.32s) has a bad or unexpected value (%s); nothing imported", im->nrow,
                       rid ? ", id " : "", rid ? rid : "", why);
    }
    const char *id = (const char *)sqlite3_column_text(im->sel, 0);
    if (check_driver(im, id, err) < 0)
        return -1;
    int del = was_deleted(im->deleted, id);
    if (del < 0)
        return store_db_fail(im->st, err, "reading the deleted runs");
    if (del && !opts->undelete) { /* deleted here: never brought back unasked */
        res->deleted_skipped++;
        return 0;
    }
    if (opts->check_refs && import_ref(&im->refc, im->sel, why, sizeof why, res) < 0)
        return ed_fail(err, im->path, 0, "run %ld (in file order, id %.32s): %s; nothing imported", im->nrow, id, why);
    db_bind_text(im->exists, 1, id);
    int ex = db_step(im->exists);
    db_reset(im->exists);
    if (ex == DB_ROW)
        return same_or_conflict(im, id, err);
    if (ex != DB_DONE)
        return store_db_fail(im->st, err, "checking for the run");
    if (copy_run(im, id, nt, ne, err) < 0 || (del && undelete(im, id, err) < 0))
        return -1;
    /* judged under another policy than the store's (a laptop's): judged under the store's
     * now, the laptop's judgement kept as its past one */
    const char *rpol = (const char *)sqlite3_column_text(im->sel, col_index(columns_run, "policy"));
    if (im->has_pol && (!rpol || strcmp(rpol, im->spol.json) != 0)) {
        if (desk_rejudge_run(im->st, id, &im->spol, err) < 0)
            return -1;
        res->rejudged++;
    }
    im->added++;
    return 0;
}

int import_store_ex(Store *st, const char *other_path, const StoreImportOpts *opts, StoreImportResult *res,
                    EdError *err)
{
    memset(res, 0, sizeof *res);
    Import im = {.st = st, .path = other_path, .opts = opts, .res = res};
    ref_check_init(&im.refc, st);
    im.has_pol = desk_policy_get(st, &im.spol, NULL, 0, NULL) == 1;
    int in_tx = 0, ok = 0, rc;
    if (open_other(&im, err) < 0 || check_other(&im, err) < 0 || prepare_import(&im, err) < 0)
        goto done;
    if (db_exec(st->db, "BEGIN IMMEDIATE") != 0) {
        store_db_fail(st, err, "cannot lock the score store to import");
        goto done;
    }
    in_tx = 1;
    while ((rc = sqlite3_step(im.sel)) == SQLITE_ROW)
        if (import_run(&im, err) < 0)
            goto done;
    if (rc != SQLITE_DONE) {
        ed_fail(err, other_path, 0, "reading the store: %s; nothing imported", sqlite3_errmsg(im.o));
        goto done;
    }
    if (im.nconflict) {
        ed_fail(err, other_path, 0,
                "%ld run%s already in this store with other content (conflicting run ids: %s%s); nothing imported",
                im.nconflict, im.nconflict == 1 ? " is" : "s are", im.conflicts, im.nconflict > 5 ? ", …" : "");
        goto done;
    }
    if (db_exec(st->db, "COMMIT") != 0) {
        store_db_fail(st, err, "committing the import");
        goto done;
    }
    in_tx = 0;
    ok = 1;
    if (im.added >= 1000) /* a bulk load (a depot restored): the server's statistics now */
        db_analyze(st->db);
done:
    if (!ok) { /* nothing imported: the half-bound inserts cleared, the transaction rolled back */
        DbStmt *const ins[] = {st->ins_run, st->ins_timing, st->ins_event};
        for (size_t i = 0; i < sizeof ins / sizeof ins[0]; i++) {
            db_reset(ins[i]);
            db_clear_bindings(ins[i]);
        }
        if (in_tx)
            db_exec(st->db, "ROLLBACK");
    }
    sqlite3_finalize(im.selj);
    sqlite3_finalize(im.sela);
    db_finalize(im.insj);
    db_finalize(im.deleted);
    close_other(im.od, im.sel, im.selt, im.sele, im.exists);
    ref_check_free(&im.refc);
    name_spoof_close(im.spoof);
    if (!ok) {
        memset(res, 0, sizeof *res);
        return -1;
    }
    res->added = im.added;
    res->skipped = im.skipped;
    return 0;
}
