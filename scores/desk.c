/* desk.c — re-judging, deleting and renaming stored runs, and reading them one at a
 * time (see desk.h). */
#include "desk.h"

#include "../src/invariant.h"
#include "parts.h"
#include "schema.h"
#include "store_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static void iso_now(char out[32])
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    struct tm tm;
    gmtime_r(&ts.tv_sec, &tm);
    char day[16];
    strftime(day, sizeof day, "%Y-%m-%d", &tm);
    snprintf(out, 32, "%.10sT%02d:%02d:%02d.%03dZ", day, tm.tm_hour % 24, tm.tm_min % 60, tm.tm_sec % 61,
             (int)(ts.tv_nsec / 1000000L) % 1000);
}

static void bind_num(DbStmt *s, int i, double v)
{
    if (isnan(v) || isinf(v))
        db_bind_null(s, i);
    else
        db_bind_double(s, i, v);
}

static int rollback_fail(Store *st, EdError *err, const char *what)
{
    store_db_fail(st, err, what);
    db_exec(st->db, "ROLLBACK");
    return -1;
}

/* The ids of the runs (line_id not NULL: of that line) in file order, malloc'd. */
static int run_ids(Store *st, const char *line_id, char (**ids)[STORE_ID_LEN + 1], long *n, EdError *err)
{
    *ids = NULL;
    *n = 0;
    DbStmt *s;
    if (db_prepare(st->db, "SELECT id FROM runs WHERE CAST(?1 AS TEXT) IS NULL OR line_id=?1 ORDER BY rowid", &s) != 0)
        return store_db_fail(st, err, "listing the runs");
    if (line_id)
        db_bind_text(s, 1, line_id);
    long cap = 0;
    int rc;
    while ((rc = db_step(s)) == DB_ROW) {
        if (*n == cap) {
            cap = cap ? 2 * cap : 256;
            void *nv = realloc(*ids, (size_t)cap * sizeof **ids);
            if (!nv) {
                db_finalize(s);
                free(*ids);
                *ids = NULL;
                return ed_fail(err, st->path, 0, "out of memory");
            }
            *ids = nv;
        }
        const char *id = (const char *)db_column_text(s, 0);
        ed_strlcpy((*ids)[(*n)++], id ? id : "", STORE_ID_LEN + 1);
    }
    db_finalize(s);
    if (rc != DB_DONE) {
        free(*ids);
        *ids = NULL;
        return store_db_fail(st, err, "listing the runs");
    }
    return 0;
}

/* The run's judgement now as its next past judgement (values copied as stored), and the new
 * judgement in the run's row (?2 on_time, ?3 score, ?4 policy_hash, ?5 policy, ?6… the parts
 * in parts.h's order): both statements into keep / judge.  0, or -1 (db_errmsg). */
static int prepare_judging(Db *db, DbStmt **keep, DbStmt **judge)
{
    char cols[PARTS_SQL_MAX], set[PARTS_SQL_MAX], k[2 * PARTS_SQL_MAX + 400], j[PARTS_SQL_MAX + 200];
    parts_sql(cols, sizeof cols, 0);
    parts_sql(set, sizeof set, 6);
    snprintf(k, sizeof k,
             "INSERT INTO judgements(run_id, seq, date, policy_hash, policy, score, on_time%s)"
             " SELECT id, (SELECT coalesce(max(seq), 0) + 1 FROM judgements WHERE run_id=?1), ?2, policy_hash,"
             " policy, score, on_time%s FROM runs WHERE id=?1",
             cols, cols);
    snprintf(j, sizeof j, "UPDATE runs SET on_time=?2, score=?3, policy_hash=?4, policy=?5%s, checksum=NULL WHERE id=?1",
             set);
    *keep = *judge = NULL;
    return db_prepare(db, k, keep) != 0 || db_prepare(db, j, judge) != 0 ? -1 : 0;
}

static int ref_fits(const char *wanted, const char *kind)
{
    if (strcmp(wanted, "coast-driver") == 0)
        return strcmp(kind, "coast-driver") == 0;
    if (strcmp(wanted, "best-run") == 0)
        return strcmp(kind, "plan") != 0;
    return 1; /* auto: the plan, else the best run, else the coast driver */
}

/* 1 when run id matches its stored checksum, 0 when not, -1 error. */
static int stored_checksum_ok(Store *st, const char *id)
{
    DbStmt *q;
    if (db_prepare(st->db, "SELECT checksum FROM runs WHERE id=?1", &q) != 0)
        return -1;
    db_bind_text(q, 1, id);
    char sum[17] = "";
    int has = 0, rc = db_step(q);
    if (rc == DB_ROW && db_column_text(q, 0)) {
        ed_strlcpy(sum, db_column_text(q, 0), sizeof sum);
        has = 1;
    }
    db_finalize(q);
    if (rc != DB_ROW)
        return -1;
    return hash_run_verified(st->db, id, has ? sum : NULL);
}

/* r (read in full, its checksum verified) re-judged under p against its stored reference: its
 * judgement now kept as its next past judgement, the new one written, its checksum signed again.
 * keep / judge: prepare_judging's.  res (may be NULL) counts ref_kept and no_ref.
 * 0, or -1 (SQL error; the caller rolls back). */
static int rejudge(Store *st, RunRecord *r, const ScorePolicy *p, const char *now, DbStmt *keep, DbStmt *judge,
                   RescoreResult *res)
{
    ScoreRef ref;
    ed_strlcpy(ref.kind, r->parts.ref_kind[0] ? r->parts.ref_kind : "none", sizeof ref.kind);
    ref.fuel_l = r->parts.ref_fuel_l;
    if (res && !ref_fits(p->reference, ref.kind))
        res->ref_kept++;
    if (res && r->status == RUN_FINISHED && !(ref.fuel_l > 0))
        res->no_ref++;
    score_run(p, r, &ref);
    if (NEVER(!score_parts_add_up(p, &r->parts))) /* a wrong number is never written */
        return -1;
    const ScoreParts *q = &r->parts;
    db_bind_text(keep, 1, r->id);
    db_bind_text(keep, 2, now);
    db_bind_text(judge, 1, r->id);
    db_bind_int(judge, 2, r->on_time);
    bind_num(judge, 3, q->score);
    db_bind_text(judge, 4, q->policy_hash);
    db_bind_text(judge, 5, p->json);
    for (int k = 0; k < PARTS_N; k++) /* the judgement's columns 6 … 15: the parts in the table's order */
        bind_num(judge, 6 + k, parts_value(q, k));
    char sum[17];
    if (db_step_done(keep) < 0 || db_step_done(judge) < 0 || hash_run_checksum_db(st->db, r->id, sum) != 0)
        return -1;
    db_bind_text(st->set_checksum, 1, sum);
    db_bind_text(st->set_checksum, 2, r->id);
    return db_step_done(st->set_checksum);
}

int desk_rescore(Store *st, const ScorePolicy *p, const char *line_id, RescoreResult *res, EdError *err)
{
    memset(res, 0, sizeof *res);
    char (*ids)[STORE_ID_LEN + 1] = NULL;
    long n = 0, cap = 0;
    DbStmt *keep = NULL, *judge = NULL;
    RunRecord r;
    memset(&r, 0, sizeof r);
    char now[32];
    iso_now(now);
    if (db_exec(st->db, "BEGIN IMMEDIATE") != 0)
        return store_db_fail(st, err, "cannot lock the score store to rescore");
    if (run_ids(st, line_id, &ids, &n, err) < 0) {
        db_exec(st->db, "ROLLBACK");
        return -1;
    }
    if (prepare_judging(st->db, &keep, &judge) != 0) {
        rollback_fail(st, err, "preparing the rescore");
        goto fail;
    }
    res->runs = n;
    for (long i = 0; i < n; i++) {
        int got = store_get_run(st, ids[i], &r, err);
        if (got <= 0) {
            db_exec(st->db, "ROLLBACK");
            goto fail;
        }
        if (r.policy && strcmp(r.policy, p->json) == 0 && strcmp(r.parts.policy_hash, p->hash) == 0) {
            res->unchanged++;
            record_free(&r);
            continue;
        }
        /* a run that does not match its checksum (edited since it was written) is never
         * re-judged: that would sign what nobody verified */
        int v = stored_checksum_ok(st, r.id);
        if (v < 0) {
            rollback_fail(st, err, "checking a run's checksum");
            goto fail;
        }
        if (v == 0) {
            if (res->nunverified < RESCORE_NAMED)
                ed_strlcpy(res->unverified[res->nunverified], r.id, sizeof res->unverified[0]);
            res->nunverified++;
            record_free(&r);
            continue;
        }
        RescoreChange c;
        memset(&c, 0, sizeof c);
        ed_strlcpy(c.id, r.id, sizeof c.id);
        ed_strlcpy(c.driver, r.driver, sizeof c.driver);
        ed_strlcpy(c.old_policy_hash, r.parts.policy_hash, sizeof c.old_policy_hash);
        c.old_score = r.parts.score;
        if (rejudge(st, &r, p, now, keep, judge, res) < 0) {
            rollback_fail(st, err, "rescoring a run");
            goto fail;
        }
        c.new_score = r.parts.score;
        record_free(&r);
        if (res->nchanges == cap) {
            cap = cap ? 2 * cap : 64;
            void *nv = realloc(res->changes, (size_t)cap * sizeof *res->changes);
            if (!nv) {
                db_exec(st->db, "ROLLBACK");
                ed_fail(err, st->path, 0, "out of memory");
                goto fail;
            }
            res->changes = nv;
        }
        res->changes[res->nchanges++] = c;
    }
    /* the whole store re-judged: its policy from now on (leaderboards by default, imports) */
    if (!line_id && desk_policy_set(st, p, now) < 0) {
        rollback_fail(st, err, "keeping the store's policy");
        goto fail;
    }
    if (db_exec(st->db, "COMMIT") != 0) {
        rollback_fail(st, err, "committing the rescore");
        goto fail;
    }
    db_finalize(keep);
    db_finalize(judge);
    free(ids);
    return 0;
fail:
    record_free(&r);
    db_finalize(keep);
    db_finalize(judge);
    free(ids);
    desk_rescore_free(res);
    return -1;
}

void desk_rescore_free(RescoreResult *res)
{
    free(res->changes);
    memset(res, 0, sizeof *res);
}

int desk_judgements(Store *st, const char *id, Judgement **out, int *n, EdError *err)
{
    *out = NULL;
    *n = 0;
    DbStmt *s;
    char cols[PARTS_SQL_MAX], sql[PARTS_SQL_MAX + 160];
    snprintf(sql, sizeof sql, "SELECT seq, date, policy_hash, score, on_time%s FROM judgements WHERE run_id=?1 ORDER BY seq",
             parts_sql(cols, sizeof cols, 0));
    if (db_prepare(st->db, sql, &s) != 0)
        return store_db_fail(st, err, "reading the run's judgements");
    db_bind_text(s, 1, id);
    int rc, cap = 0;
    while ((rc = db_step(s)) == DB_ROW) {
        Judgement *nv = ed_grow(*out, *n, &cap, 4, sizeof **out);
        if (!nv) {
            db_finalize(s);
            free(*out);
            *out = NULL;
            *n = 0;
            return ed_fail(err, st->path, 0, "out of memory");
        }
        *out = nv;
        Judgement *j = &(*out)[(*n)++];
        memset(j, 0, sizeof *j);
        j->seq = db_column_int(s, 0);
        const char *t = (const char *)db_column_text(s, 1);
        ed_strlcpy(j->date, t ? t : "", sizeof j->date);
        t = (const char *)db_column_text(s, 2);
        ed_strlcpy(j->policy_hash, t ? t : "", sizeof j->policy_hash);
        j->score = store_col_num(s, 3);
        j->on_time = db_column_int(s, 4);
        ScoreParts *q = &j->parts;
        q->score = j->score;
        for (int k = 0; k < PARTS_N; k++) /* columns 5 … 14: the parts in parts.h's order */
            *parts_at(q, k) = store_col_num(s, 5 + k);
        ed_strlcpy(q->policy_hash, j->policy_hash, sizeof q->policy_hash);
        ed_strlcpy(q->ref_kind, "", sizeof q->ref_kind);
        q->ref_fuel_l = q->fuel_pct = NAN;
    }
    db_finalize(s);
    if (rc != DB_DONE) {
        free(*out);
        *out = NULL;
        *n = 0;
        return store_db_fail(st, err, "reading the run's judgements");
    }
    return 0;
}

static long count_rows(Store *st, const char *sql, const char *id)
{
    DbStmt *s;
    if (db_prepare(st->db, sql, &s) != 0)
        return -1;
    db_bind_text(s, 1, id);
    long n = db_step(s) == DB_ROW ? (long)db_column_int64(s, 0) : -1;
    db_finalize(s);
    return n;
}

int desk_delete_run(Store *st, const char *id, int dry_run, DeleteResult *res, EdError *err)
{
    memset(res, 0, sizeof *res);
    int in_tx = 0;
    if (!dry_run) { /* the run read and deleted under one lock: nobody changes it between */
        if (db_exec(st->db, "BEGIN IMMEDIATE") != 0)
            return store_db_fail(st, err, "cannot lock the score store to delete a run");
        in_tx = 1;
    }
    int found = store_get_run(st, id, &res->run, err);
    if (found <= 0) {
        if (in_tx)
            db_exec(st->db, "ROLLBACK");
        return found;
    }
    free(res->run.trace);
    res->run.trace = NULL;
    res->run.trace_len = 0;
    const char *full = res->run.id;
    res->timing = count_rows(st, "SELECT count(*) FROM timing WHERE run_id=?1", full);
    res->events = count_rows(st, "SELECT count(*) FROM events WHERE run_id=?1", full);
    res->judgements = count_rows(st, "SELECT count(*) FROM judgements WHERE run_id=?1", full);
    if (res->timing < 0 || res->events < 0 || res->judgements < 0) {
        if (in_tx)
            rollback_fail(st, err, "counting the run's rows");
        else
            store_db_fail(st, err, "counting the run's rows");
        record_free(&res->run);
        return -1;
    }
    if (dry_run)
        return 1;
    /* remembered: an import never brings it back unasked (import_store_ex, undelete) */
    char now[32], sum[17] = "";
    iso_now(now);
    DbStmt *cs;
    if (db_prepare(st->db, "SELECT checksum FROM runs WHERE id=?1", &cs) == 0) {
        db_bind_text(cs, 1, full);
        if (db_step(cs) == DB_ROW && db_column_text(cs, 0))
            ed_strlcpy(sum, db_column_text(cs, 0), sizeof sum);
        db_finalize(cs);
    }
    DbStmt *tomb;
    if (db_exec_ddl(st->db, "CREATE TABLE IF NOT EXISTS " SCHEMA_DELETED_TABLE
                            " (id TEXT PRIMARY KEY, checksum TEXT, date TEXT NOT NULL)") != 0
        || db_prepare(st->db, "INSERT INTO " SCHEMA_DELETED_TABLE "(id, checksum, date) VALUES (?1, ?2, ?3)"
                              " ON CONFLICT(id) DO UPDATE SET checksum=excluded.checksum, date=excluded.date",
                      &tomb) != 0) {
        rollback_fail(st, err, "remembering the deleted run");
        record_free(&res->run);
        return -1;
    }
    db_bind_text(tomb, 1, full);
    if (sum[0])
        db_bind_text(tomb, 2, sum);
    else
        db_bind_null(tomb, 2);
    db_bind_text(tomb, 3, now);
    int tok = db_step(tomb) == DB_DONE;
    db_finalize(tomb);
    if (!tok) {
        rollback_fail(st, err, "remembering the deleted run");
        record_free(&res->run);
        return -1;
    }
    static const char *const dels[] = {
        "DELETE FROM advice WHERE run_id=?1", "DELETE FROM judgements WHERE run_id=?1",
        "DELETE FROM events WHERE run_id=?1", "DELETE FROM timing WHERE run_id=?1", "DELETE FROM runs WHERE id=?1"};
    for (size_t k = 0; k < sizeof dels / sizeof dels[0]; k++) {
        DbStmt *s;
        if (db_prepare(st->db, dels[k], &s) != 0) {
            rollback_fail(st, err, "deleting the run");
            record_free(&res->run);
            return -1;
        }
        db_bind_text(s, 1, full);
        int ok = db_step(s) == DB_DONE;
        db_finalize(s);
        if (!ok || (k == sizeof dels / sizeof dels[0] - 1 && db_changes(st->db) != 1)) {
            rollback_fail(st, err, "deleting the run");
            record_free(&res->run);
            return -1;
        }
    }
    if (db_exec(st->db, "COMMIT") != 0) {
        rollback_fail(st, err, "committing the deletion");
        record_free(&res->run);
        return -1;
    }
    return 1;
}

int desk_rename_driver(Store *st, const char *old_name, const char *new_name, long *moved, long *merged_into,
                        EdError *err)
{
    return desk_rename_driver_v(st, old_name, new_name, moved, merged_into, NULL, err);
}

int desk_rename_driver_v(Store *st, const char *old_name, const char *new_name, long *moved, long *merged_into,
                          long *unverified, EdError *err)
{
    *moved = *merged_into = 0;
    if (unverified)
        *unverified = 0;
    if (db_exec(st->db, "BEGIN IMMEDIATE") != 0)
        return store_db_fail(st, err, "cannot lock the score store to rename a driver");
    long before = count_rows(st, "SELECT count(*) FROM runs WHERE driver=?1", new_name);
    if (before < 0)
        return rollback_fail(st, err, "renaming a driver");
    /* every run to rename checked against its checksum first: only those that match are signed
     * again under the new name (a run edited since it was written stays unverified) */
    HashSigned *sig = NULL;
    long nsig = 0, bad = 0;
    if (hash_signed_list(st->db, "SELECT id, checksum FROM runs WHERE driver=?1", old_name, NULL, NULL, &sig,
                          &nsig) < 0)
        return rollback_fail(st, err, "checking the runs to rename");
    DbStmt *s;
    if (db_prepare(st->db, "UPDATE runs SET driver=?2 WHERE driver=?1", &s) != 0) {
        free(sig);
        return rollback_fail(st, err, "renaming a driver");
    }
    db_bind_text(s, 1, old_name);
    db_bind_text(s, 2, new_name);
    int ok = db_step(s) == DB_DONE;
    db_finalize(s);
    long n = ok ? db_changes(st->db) : 0;
    if (!ok || hash_resign(st->db, sig, nsig, &bad) < 0) {
        free(sig);
        return rollback_fail(st, err, "renaming a driver");
    }
    free(sig);
    if (db_exec(st->db, "COMMIT") != 0)
        return rollback_fail(st, err, "committing the rename");
    *moved = n;
    *merged_into = before;
    if (unverified)
        *unverified = bad;
    return 0;
}

/* ---- the store's policy (issue 27) ---- */

int desk_policy_set(Store *st, const ScorePolicy *p, const char *date)
{
    DbStmt *q;
    if (db_exec_ddl(st->db, "CREATE TABLE IF NOT EXISTS " STORE_POLICY_TABLE " (k INTEGER PRIMARY KEY CHECK (k = 1),"
                            " policy TEXT NOT NULL, policy_hash TEXT NOT NULL, source TEXT, date TEXT NOT NULL)") != 0
        || db_prepare(st->db, "INSERT INTO " STORE_POLICY_TABLE "(k, policy, policy_hash, source, date)"
                              " VALUES (1, ?1, ?2, ?3, ?4) ON CONFLICT(k) DO UPDATE SET policy=excluded.policy,"
                              " policy_hash=excluded.policy_hash, source=excluded.source, date=excluded.date",
                      &q) != 0)
        return -1;
    db_bind_text(q, 1, p->json);
    db_bind_text(q, 2, p->hash);
    db_bind_text(q, 3, p->path[0] ? p->path : "built-in defaults");
    db_bind_text(q, 4, date);
    int ok = db_step(q) == DB_DONE;
    db_finalize(q);
    return ok ? 0 : -1;
}

int desk_policy_get(Store *st, ScorePolicy *p, char *source, size_t n, char date[32])
{
    DbStmt *q;
    int have = db_has_table(st->db, STORE_POLICY_TABLE);
    if (have <= 0)
        return have; /* no table: never rescored as a whole (asked, not a failing statement) */
    if (db_prepare(st->db, "SELECT policy, source, date FROM " STORE_POLICY_TABLE " WHERE k = 1", &q) != 0)
        return -1;
    int rc = db_step(q), found = 0;
    if (rc == DB_ROW && db_column_text(q, 0) && score_policy_from_json(p, db_column_text(q, 0)) == 0) {
        found = 1;
        if (source)
            ed_strlcpy(source, db_column_text(q, 1) ? db_column_text(q, 1) : "", n);
        if (date)
            ed_strlcpy(date, db_column_text(q, 2) ? db_column_text(q, 2) : "", 32);
    }
    db_finalize(q);
    return rc == DB_ROW || rc == DB_DONE ? found : -1;
}

int desk_rejudge_run(Store *st, const char *id, const ScorePolicy *p, EdError *err)
{
    char now[32];
    iso_now(now);
    DbStmt *keep = NULL, *judge = NULL;
    RunRecord r;
    memset(&r, 0, sizeof r);
    int got = store_get_run(st, id, &r, err);
    if (got <= 0)
        return got == 0 ? ed_fail(err, st->path, 0, "run %.32s not found to re-judge", id) : -1;
    int rc = -1;
    if (prepare_judging(st->db, &keep, &judge) == 0 && rejudge(st, &r, p, now, keep, judge, NULL) == 0)
        rc = 0;
    else
        store_db_fail(st, err, "re-judging an imported run");
    db_finalize(keep);
    db_finalize(judge);
    record_free(&r);
    return rc;
}
