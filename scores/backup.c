/* backup.c — a whole store copied into another (issue 27: depot <-> laptop, backup and restore):
 * backup_copy_to (store.h).  Every row of runs, timing points, events, past judgements and advice, the
 * store's policy, its classes and the runs it deleted; the rows value by
 * value with its type, read in one snapshot, written in one transaction: `scores hash` is equal on
 * both sides.  A new SQLite file is written under a temporary name beside it and renamed when
 * whole; anything that fails leaves nothing behind (the file removed, the server's transaction
 * rolled back). */
#include "classes.h"
#include "desk.h"
#include "schema.h"
#include "store_int.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int bind_col(DbStmt *from, int i, DbStmt *ins, int k)
{
    switch (db_column_type(from, i)) {
    case DB_NULL:
        return db_bind_null(ins, k);
    case DB_INTEGER:
        return db_bind_int(ins, k, db_column_int64(from, i));
    case DB_FLOAT:
        return db_bind_double(ins, k, db_column_double(from, i));
    case DB_TEXT:
        return db_bind_text(ins, k, db_column_text(from, i));
    default:
        return db_bind_blob(ins, k, db_column_blob(from, i), (size_t)db_column_bytes(from, i));
    }
}

/* Every row of table (columns cols) of src into dst. */
static int copy_table(Db *src, Db *dst, const char *table, const char *const *cols, long *rows)
{
    char sel[2048], ins[2048];
    size_t a = (size_t)snprintf(sel, sizeof sel, "SELECT "), b = (size_t)snprintf(ins, sizeof ins, "INSERT INTO %s(", table);
    int nc = 0;
    for (; cols[nc]; nc++) {
        a += (size_t)snprintf(sel + a, sizeof sel - a, "%s%s", nc ? "," : "", cols[nc]);
        b += (size_t)snprintf(ins + b, sizeof ins - b, "%s%s", nc ? "," : "", cols[nc]);
    }
    snprintf(sel + a, sizeof sel - a, " FROM %s", table);
    b += (size_t)snprintf(ins + b, sizeof ins - b, ") VALUES(");
    for (int k = 0; k < nc; k++)
        b += (size_t)snprintf(ins + b, sizeof ins - b, "%s?%d", k ? "," : "", k + 1);
    snprintf(ins + b, sizeof ins - b, ")");
    DbStmt *s, *w;
    if (db_prepare(src, sel, &s) != 0)
        return -1;
    db_stream(s); /* a server's table row by row, never whole in memory */
    if (db_prepare(dst, ins, &w) != 0) {
        db_finalize(s);
        return -2;
    }
    int rc, bad = 0;
    while (!bad && (rc = db_step(s)) == DB_ROW) {
        for (int k = 0; k < nc && !bad; k++)
            bad = bind_col(s, k, w, k + 1) != 0;
        if (!bad && db_step_done(w) < 0)
            bad = 2;
        (*rows)++;
    }
    db_finalize(s);
    db_finalize(w);
    return bad ? -2 : rc == DB_DONE ? 0 : -1;
}

/* A copy that failed (err says why): dst closed (NULL: it is already), the new file tmp removed
 * (a server's copy: its transaction rolled back before), no runs copied.  Returns -1. */
static int discard(Store *dst, int server, const char *tmp, long *runs)
{
    store_close(dst);
    if (!server)
        unlink(tmp);
    *runs = 0;
    return -1;
}

int backup_copy_to(Store *src, const char *dest, long *runs, EdError *err)
{
    *runs = 0;
    int server = store_path_is_server(dest);
    char tmp[ED_ERR_FILE + 32] = "";
    struct stat sb;
    if (!server) {
        if (stat(dest, &sb) == 0)
            return ed_fail(err, dest, 0, "exists: a copy is written only into a new file (nothing written)");
        snprintf(tmp, sizeof tmp, "%s.tmp-%ld", dest, (long)getpid());
        if (snprintf(tmp, sizeof tmp, "%s.tmp-%ld", dest, (long)getpid()) >= (int)sizeof tmp)
            return ed_fail(err, dest, 0, "path too long");
    }
    Store *dst;
    if (store_open(&dst, server ? dest : tmp, err) < 0) {
        if (!server) {
            unlink(tmp);
            char side[sizeof tmp + 8];
            snprintf(side, sizeof side, "%s-wal", tmp);
            unlink(side);
            snprintf(side, sizeof side, "%s-shm", tmp);
            unlink(side);
        }
        return -1;
    }
    long have = 0;
    if (db_count_of(dst->db, "SELECT count(*) FROM runs", &have) < 0 || have > 0) {
        if (have > 0)
            ed_fail(err, store_path(dst), 0, "holds %ld runs already: a copy goes only into an empty store (use "
                                             "`scores import` to merge; nothing written)", have);
        else
            store_db_fail(dst, err, "counting its runs");
        return discard(dst, server, tmp, runs);
    }
    store_mmap(src, 0);
    int ok = db_exec(src->db, "BEGIN") == 0 && db_exec(dst->db, "BEGIN IMMEDIATE") == 0;
    long rows = 0;
    const struct {
        const char        *table;
        const char *const *cols;
    } t[] = {{"runs", columns_run},
             {"timing", columns_timing},
             {"events", columns_event},
             {"judgements", columns_judgement},
             {"advice", columns_advice}};
    int which = 0;
    for (size_t i = 0; ok && i < sizeof t / sizeof t[0]; i++) {
        long before = rows;
        int r = copy_table(src->db, dst->db, t[i].table, t[i].cols, &rows);
        if (r < 0) {
            which = r;
            ok = 0;
        }
        if (i == 0)
            *runs = rows - before;
    }
    /* the store's own memory: its policy, its classes of trainees and the runs it deleted (not
     * in the content hash; before, the classes were left behind) */
    ScorePolicy pol;
    char when[32];
    if (ok && desk_policy_get(src, &pol, NULL, 0, when) == 1 && desk_policy_set(dst, &pol, when) < 0)
        ok = 0;
    if (ok && classes_copy(src, dst) < 0)
        ok = 0;
    /* names copied as they are: the copy's next opening reads them (rekey_migrate_names) */
    if (ok && rekey_unmark_names(dst) < 0)
        ok = 0;
    if (ok) {
        DbStmt *q;
        /* asked first: a missing table is no failing statement (a server's log, its transaction) */
        if (db_has_table(src->db, SCHEMA_DELETED_TABLE) == 1
            && db_prepare(src->db, "SELECT id, checksum, date FROM " SCHEMA_DELETED_TABLE, &q) == 0) {
            DbStmt *w = NULL;
            int rc;
            while (ok && (rc = db_step(q)) == DB_ROW) {
                if (!w && (db_exec_ddl(dst->db, "CREATE TABLE IF NOT EXISTS " SCHEMA_DELETED_TABLE
                                                " (id TEXT PRIMARY KEY, checksum TEXT, date TEXT NOT NULL)") != 0
                           || db_prepare(dst->db, "INSERT INTO " SCHEMA_DELETED_TABLE "(id, checksum, date) VALUES (?1, ?2, ?3)",
                                         &w) != 0)) {
                    ok = 0;
                    break;
                }
                for (int k = 0; k < 3; k++)
                    bind_col(q, k, w, k + 1);
                ok = db_step_done(w) == 0;
            }
            db_finalize(q);
            db_finalize(w);
        }
    }
    db_exec(src->db, "COMMIT");
    store_mmap(src, 1);
    if (!ok)
        store_db_fail(which == -1 ? src : dst, err, which == -1 ? "reading the store to copy" : "writing the copy");
    else if (db_exec(dst->db, "COMMIT") != 0) {
        store_db_fail(dst, err, "committing the copy");
        ok = 0;
    }
    if (!ok) {
        db_exec(dst->db, "ROLLBACK");
        return discard(dst, server, tmp, runs);
    }
    db_analyze(dst->db); /* a server's statistics (db.h) */
    store_close(dst); /* the last connection: the log checkpointed into the file */
    if (!server && rename(tmp, dest) != 0) {
        ed_fail(err, dest, 0, "cannot rename the copy into place: %s (nothing written)", strerror(errno));
        return discard(NULL, server, tmp, runs);
    }
    return 0;
}
