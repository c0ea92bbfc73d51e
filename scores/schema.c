/* schema.c — the store's SQL, one migration per version (see schema.h).
 *
 * Migrations only ever add: a store written by an older ecodrive keeps every run,
 * and the columns it did not have stay NULL (or their stated default).  Never edit
 * a released step; add a new one and bump SCHEMA_VERSION.
 */
#include "schema.h"

#include "hash.h"
#include "parts.h" /* the score parts' columns: PARTS_V2, PARTS_V3 */

#include <stdio.h>
#include <string.h>

/* The score's parts (parts.h: the one list of them, in the stored order), each a REAL column:
 * step 2 adds the first nine to runs, step 3 the unfinished part, step 4's judgements have
 * those ten (each step names its own groups: a part added later is a later step's).  The SQL
 * they make is the text these steps always had, byte for byte. */
#define ADD_PART(field, label, title, sign) "ALTER TABLE runs ADD COLUMN " #field " REAL;"
#define PART_COLUMN(field, label, title, sign) " " #field " REAL,"

/* Step 0 -> 1: the first store (runs and their timing points). */
static const char migrate_1[] =
    "CREATE TABLE runs ("
    " id        TEXT PRIMARY KEY,"      /* 32 hex digits, random 128 bits */
    " driver    TEXT NOT NULL,"
    " line_id   TEXT NOT NULL,"
    " line_hash TEXT NOT NULL,"         /* 16 hex digits, Line.hash */
    " stock_id  TEXT NOT NULL,"
    " date      TEXT NOT NULL,"         /* ISO 8601 UTC, 2024-05-01T08:00:00.000Z */
    " mode      TEXT NOT NULL,"         /* cab | script | driver-model | replay | optimizer */
    " time_s    REAL,"
    " fuel_l    REAL,"
    " score     REAL);"
    "CREATE TABLE timing ("
    " run_id  TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,"
    " idx     INTEGER NOT NULL,"        /* index into the line's stations.csv rows */
    " station TEXT NOT NULL,"
    " km      REAL NOT NULL,"
    " delay_s REAL,"                    /* positive = late; NULL = not reached */
    " PRIMARY KEY (run_id, idx)) WITHOUT ROWID;";

/* Step 1 -> 2: stock hash, status, all figures, the score's parts, advice events,
 * a compact trace, and the indexes the leaderboard and history use. */
static const char migrate_2[] =
    "ALTER TABLE runs ADD COLUMN stock_hash TEXT NOT NULL DEFAULT '';"
    "ALTER TABLE runs ADD COLUMN status TEXT NOT NULL DEFAULT 'finished';"
    "ALTER TABLE runs ADD COLUMN distance_km REAL;"
    "ALTER TABLE runs ADD COLUMN fuel_l_per_km REAL;"
    "ALTER TABLE runs ADD COLUMN co2_kg REAL;"
    "ALTER TABLE runs ADD COLUMN cost REAL;"
    "ALTER TABLE runs ADD COLUMN delay_s REAL;"
    "ALTER TABLE runs ADD COLUMN on_time INTEGER;"
    "ALTER TABLE runs ADD COLUMN overspeed_events INTEGER;"
    "ALTER TABLE runs ADD COLUMN decel_events INTEGER;"
    "ALTER TABLE runs ADD COLUMN late_events INTEGER;"
    "ALTER TABLE runs ADD COLUMN missed_stops INTEGER;"
    "ALTER TABLE runs ADD COLUMN overspeed_kmh_km REAL;"
    "ALTER TABLE runs ADD COLUMN ref_kind TEXT;"
    "ALTER TABLE runs ADD COLUMN ref_fuel_l REAL;"
    "ALTER TABLE runs ADD COLUMN policy_hash TEXT;"
    PARTS_V2(ADD_PART) /* ALTER TABLE runs ADD COLUMN fuel_bonus REAL; … unreached_penalty */
    "ALTER TABLE runs ADD COLUMN n_timing INTEGER NOT NULL DEFAULT 0;"
    "ALTER TABLE runs ADD COLUMN n_events INTEGER NOT NULL DEFAULT 0;"
    "ALTER TABLE runs ADD COLUMN trace_format TEXT;"
    "ALTER TABLE runs ADD COLUMN trace BLOB;"
    "UPDATE runs SET n_timing = (SELECT count(*) FROM timing WHERE timing.run_id = runs.id);"
    "ALTER TABLE timing ADD COLUMN stop INTEGER;"
    "ALTER TABLE timing ADD COLUMN scheduled_s REAL;"
    "ALTER TABLE timing ADD COLUMN actual_s REAL;"
    "ALTER TABLE timing ADD COLUMN stopped INTEGER;"
    "ALTER TABLE timing ADD COLUMN stop_error_m REAL;"
    "CREATE TABLE events ("
    " run_id  TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,"
    " seq     INTEGER NOT NULL,"
    " kind    TEXT NOT NULL,"           /* sim_event_name(): overspeed, decel, … */
    " station INTEGER,"                 /* index into stations.csv rows, NULL = none */
    " km      REAL NOT NULL,"
    " time_s  REAL NOT NULL,"
    " value   REAL,"
    " value2  REAL,"
    " PRIMARY KEY (run_id, seq)) WITHOUT ROWID;"
    "CREATE INDEX runs_rank ON runs(line_hash, stock_hash, status, driver, score DESC, fuel_l);"
    "CREATE INDEX runs_driver ON runs(driver, date);";

/* Step 2 -> 3: what judged a run — the model options (canonical JSON), the policy's
 * values (canonical JSON; its hash is policy_hash), the unfinished part of the score,
 * and a per-run checksum (computed in C after this SQL: schema_migrate).  v2 runs keep
 * every value; their options were not recorded and are assumed the defaults of the
 * time (SCHEMA_OPTIONS_V2), their policy text is unknown (NULL, the hash as stored).
 * The ranking index gains options_hash (FNV-1a 64 of the options text, hash_options:
 * a short key) and policy_hash: a leaderboard is one group, still one seek per driver. */
static const char migrate_3[] =
    "ALTER TABLE runs ADD COLUMN options TEXT;"
    "ALTER TABLE runs ADD COLUMN policy TEXT;"
    PARTS_V3(ADD_PART) /* ALTER TABLE runs ADD COLUMN unfinished_penalty REAL; */
    "ALTER TABLE runs ADD COLUMN checksum TEXT;"
    "ALTER TABLE runs ADD COLUMN options_hash TEXT;"
    "UPDATE runs SET options = '{\"dx_km\":0.1,\"nx\":\"auto\",\"effects\":\"stock\"}';"
    "DROP INDEX IF EXISTS runs_rank;"
    "CREATE INDEX runs_rank ON runs(line_hash, stock_hash, options_hash, policy_hash, status, driver,"
    " score DESC, fuel_l);";

/* Step 3 -> 4: a run's past judgements.  `scores rescore` re-judges stored runs under
 * another policy; the score, its parts, on_time and the policy it replaces are kept here,
 * one row per judgement replaced (seq from 1, date = when it was replaced).  No run
 * changes: every v3 run and its checksum stay as they are (a run's checksum and the
 * store's hash take these rows in only when a run has some). */
static const char migrate_4[] =
    "CREATE TABLE judgements ("
    " run_id  TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,"
    " seq     INTEGER NOT NULL,"
    " date    TEXT NOT NULL,"             /* when this judgement was replaced, ISO 8601 UTC */
    " policy_hash TEXT,"
    " policy  TEXT,"                      /* canonical JSON, NULL when unknown (a v2 run) */
    " score   REAL,"
    " on_time INTEGER,"
    PARTS_V2(PART_COLUMN) PARTS_V3(PART_COLUMN) /* fuel_bonus REAL, … unfinished_penalty REAL, */
    " PRIMARY KEY (run_id, seq)) WITHOUT ROWID;";

/* Step 4 -> 5: what the cab's live advisory showed along a run (its band and control per
 * distance step, STORE_ADVICE_FORMAT in store.h: after a re-plan the re-plan's, not the plan
 * the run is judged by), one row per cab run that had an advisory.  No run changes: a run's
 * checksum and the store's hash take the row in only when a run has one. */
static const char migrate_5[] =
    "CREATE TABLE advice ("
    " run_id TEXT PRIMARY KEY REFERENCES runs(id) ON DELETE CASCADE,"
    " format TEXT NOT NULL,"
    " shown  BLOB NOT NULL);";

static const char *const migrations[SCHEMA_VERSION] = {migrate_1, migrate_2, migrate_3, migrate_4, migrate_5};

/* A store on a PostgreSQL server: the same steps (db_exec_ddl translates their types), the
 * version in a table of its own, and what SQLite has by itself: rowid (the order runs were
 * written in; no part of a run: never hashed or exported) and NULLs sorting as SQLite sorts
 * them (first ascending, last descending) in the ranking index, so a leaderboard is the same
 * index walk and the same order as on SQLite. */
#define SERVER_VERSION_TABLE "ecodrive_schema"
#define SERVER_MIGRATE_LOCK  "7319019"
static const char server_extra[] =
    "ALTER TABLE runs ADD COLUMN rowid BIGSERIAL UNIQUE;"
    "DROP INDEX runs_rank;"
    "CREATE INDEX runs_rank ON runs(line_hash, stock_hash, options_hash, policy_hash, status, driver,"
    " score DESC NULLS LAST, fuel_l NULLS FIRST);";


static int db_fail(Db *db, EdError *err, const char *path, const char *what)
{
    return ed_fail(err, path, 0, "%s: %s", what, db_errmsg(db));
}

/* The one integer a query gives, into *v. 0 or -1. */
static int int_of(Db *db, const char *sql, int *v)
{
    long n;
    if (db_count_of(db, sql, &n) < 0)
        return -1;
    *v = (int)n;
    return 0;
}

/* SQLite: PRAGMA user_version.  The server: its version table's one row; a store not made
 * yet has none (the query fails: 0, and schema_migrate makes it, the table first). */
int schema_version_db(Db *db, const char *path, int *version, EdError *err)
{
    *version = 0;
    if (db_server(db)) {
        if (int_of(db, "SELECT max(user_version) FROM " SERVER_VERSION_TABLE, version) < 0)
            *version = 0;
        return 0;
    }
    if (int_of(db, "PRAGMA user_version", version) < 0)
        return db_fail(db, err, path, "reading the schema version");
    return 0;
}

int schema_version(sqlite3 *lite, const char *path, int *version, EdError *err)
{
    Db *db = db_wrap_sqlite(lite, 0);
    if (!db)
        return ed_fail(err, path, 0, "out of memory");
    int rc = schema_version_db(db, path, version, err);
    db_close(db);
    return rc;
}

int schema_fill_checksums(Db *db, const char *path, EdError *err)
{
    DbStmt *sel, *upd;
    if (db_prepare(db, "SELECT id FROM runs WHERE checksum IS NULL", &sel) != 0)
        return db_fail(db, err, path, "computing the runs' checksums");
    if (db_prepare(db, "UPDATE runs SET checksum=?1 WHERE id=?2", &upd) != 0) {
        db_finalize(sel);
        return db_fail(db, err, path, "computing the runs' checksums");
    }
    int rc;
    while ((rc = db_step(sel)) == DB_ROW) {
        const char *id = (const char *)db_column_text(sel, 0);
        char sum[17];
        if (!id || hash_run_checksum_db(db, id, sum) != 0)
            break;
        db_bind_text(upd, 1, sum);
        db_bind_text(upd, 2, id);
        if (db_step_done(upd) < 0)
            break;
    }
    db_finalize(sel);
    db_finalize(upd);
    if (rc != DB_DONE)
        return db_fail(db, err, path, "computing the runs' checksums");
    return 0;
}

/* Step 3's C part: the options hash of the v2 options, then the checksum of every run
 * (none has one, from v2). */
static int checksum_all(Db *db, const char *path, EdError *err)
{
    DbStmt *upd;
    char oh[17];
    hash_options(SCHEMA_OPTIONS_V2, oh);
    if (db_prepare(db, "UPDATE runs SET options_hash=?1 WHERE options_hash IS NULL", &upd) != 0)
        return db_fail(db, err, path, "migrating to version 3 (options)");
    db_bind_text(upd, 1, oh);
    int done = db_step(upd) == DB_DONE;
    db_finalize(upd);
    if (!done)
        return db_fail(db, err, path, "migrating to version 3 (options)");
    return schema_fill_checksums(db, path, err);
}

int schema_migrate(Db *db, const char *path, EdError *err)
{
    int v;
    if (schema_version_db(db, path, &v, err) < 0)
        return -1;
    if (v == SCHEMA_VERSION)
        return 0; /* the common case: no write lock taken */
    /* on the server: one migrating connection at a time (a lock for this transaction) */
    if (db_exec(db, "BEGIN IMMEDIATE") != 0
        || (db_server(db) && (db_exec(db, "SELECT pg_advisory_xact_lock(" SERVER_MIGRATE_LOCK ")") != 0
                              || db_exec_ddl(db, "CREATE TABLE IF NOT EXISTS " SERVER_VERSION_TABLE
                                                 " (user_version INTEGER NOT NULL)") != 0))) {
        db_fail(db, err, path, "locking the store to migrate it");
        goto fail;
    }
    if (schema_version_db(db, path, &v, err) < 0)
        goto fail;
    if (v > SCHEMA_VERSION) {
        ed_fail(err, path, 0, "score store has schema version %d; this ecodrive knows up to %d (upgrade ecodrive)",
                v, SCHEMA_VERSION);
        goto fail;
    }
    if (v < 0) {
        ed_fail(err, path, 0, "score store has an invalid schema version %d", v);
        goto fail;
    }
    int from = v;
    for (; v < SCHEMA_VERSION; v++) {
        if (db_exec_ddl(db, migrations[v]) != 0) {
            ed_fail(err, path, 0, "migrating the score store from version %d to %d: %s", v, v + 1, db_errmsg(db));
            goto fail;
        }
        char set[96]; /* an integer we made */
        snprintf(set, sizeof set,
                 db_server(db) ? "DELETE FROM " SERVER_VERSION_TABLE "; INSERT INTO " SERVER_VERSION_TABLE " VALUES (%d)"
                               : "PRAGMA user_version = %d",
                 v + 1);
        if (db_exec(db, set) != 0) {
            db_fail(db, err, path, "setting the schema version");
            goto fail;
        }
    }
    if (db_server(db) && from == 0 && db_exec_ddl(db, server_extra) != 0) {
        db_fail(db, err, path, "setting up the server's store");
        goto fail;
    }
    /* step 3's checksums, once every table a checksum reads (v4's judgements) is there */
    if (from < 3 && checksum_all(db, path, err) < 0)
        goto fail;
    if (db_exec(db, "COMMIT") != 0) {
        db_fail(db, err, path, "committing the migration");
        goto fail;
    }
    return 0;
fail:
    db_exec(db, "ROLLBACK");
    return -1;
}

/* Compare the columns of table `name` with the NULL-terminated list want. */
static int check_columns(Db *db, const char *path, const char *name, const char *const *want, EdError *err)
{
    DbStmt *st;
    if (db_prepare(db, "SELECT name FROM pragma_table_info(?1)", &st) != 0)
        return db_fail(db, err, path, "reading the schema");
    db_bind_text(st, 1, name);
    int nwant = 0;
    while (want[nwant])
        nwant++;
    int ngot = 0, rc;
    while ((rc = db_step(st)) == DB_ROW) {
        const char *col = (const char *)db_column_text(st, 0);
        int found = 0;
        for (int i = 0; i < nwant && col; i++)
            if (strcmp(col, want[i]) == 0)
                found = 1;
        if (!found) {
            ed_fail(err, path, 0, "unexpected schema: table %s has an unknown column '%.60s'", name,
                    col ? col : "(null)");
            db_finalize(st);
            return -1;
        }
        ngot++;
    }
    db_finalize(st);
    if (rc != DB_DONE)
        return db_fail(db, err, path, "reading the schema");
    if (ngot != nwant)
        return ed_fail(err, path, 0, "unexpected schema: table %s has %d columns, expected %d", name, ngot, nwant);
    return 0;
}

static int check_schema(Db *db, const char *path, EdError *err)
{
    int v;
    if (schema_version_db(db, path, &v, err) < 0)
        return -1;
    if (v != SCHEMA_VERSION)
        return ed_fail(err, path, 0,
                       "score store has schema version %d, expected %d (open it once with this ecodrive, "
                       "e.g. `ecodrive scores export --db FILE`, to migrate it)",
                       v, SCHEMA_VERSION);
    DbStmt *st;
    if (db_prepare(db, "SELECT type, name FROM sqlite_schema WHERE name NOT LIKE 'sqlite_%'", &st) != 0)
        return db_fail(db, err, path, "reading the schema");
    int rc, tables = 0;
    while ((rc = db_step(st)) == DB_ROW) {
        const char *type = (const char *)db_column_text(st, 0);
        const char *name = (const char *)db_column_text(st, 1);
        if (!type || !name)
            continue;
        if (strcmp(type, "index") == 0
            || (strcmp(type, "table") == 0 && (!strcmp(name, PLAN_CACHE_TABLE) || !strcmp(name, PLAN_CACHE_PTS_TABLE)
                                           || !strcmp(name, SCHEMA_DELETED_TABLE) || !strcmp(name, SCHEMA_MARKS_TABLE)
                                           || !strcmp(name, "store_policy") || !strcmp(name, "classes"))))
            continue; /* the plan cache's tables (schema.h) are no part of the schema */
        if (strcmp(type, "table") == 0
            && (!strcmp(name, "runs") || !strcmp(name, "timing") || !strcmp(name, "events")
                || !strcmp(name, "judgements") || !strcmp(name, "advice"))) {
            tables++;
            continue;
        }
        ed_fail(err, path, 0, "unexpected schema: %.10s '%.60s'", type, name);
        db_finalize(st);
        return -1;
    }
    db_finalize(st);
    if (rc != DB_DONE)
        return db_fail(db, err, path, "reading the schema");
    if (tables != 5)
        return ed_fail(err, path, 0,
                       "unexpected schema: expected the tables runs, timing, events, judgements and advice");
    if (check_columns(db, path, "runs", columns_run, err) < 0
        || check_columns(db, path, "timing", columns_timing, err) < 0
        || check_columns(db, path, "events", columns_event, err) < 0
        || check_columns(db, path, "judgements", columns_judgement, err) < 0
        || check_columns(db, path, "advice", columns_advice, err) < 0)
        return -1;
    return 0;
}

int schema_check(sqlite3 *lite, const char *path, EdError *err)
{
    Db *db = db_wrap_sqlite(lite, 0);
    if (!db)
        return ed_fail(err, path, 0, "out of memory");
    int rc = check_schema(db, path, err);
    db_close(db);
    return rc;
}
