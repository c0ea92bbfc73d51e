/* classes.c — named classes of trainees (classes.h). */
#include "classes.h"

#include "store_int.h"

#include <stdlib.h>
#include <string.h>

static int make_table(Store *st)
{
    return db_exec_ddl(st->db, "CREATE TABLE IF NOT EXISTS " STORE_CLASSES_TABLE " (class TEXT NOT NULL,"
                               " driver TEXT NOT NULL, PRIMARY KEY (class, driver)) WITHOUT ROWID");
}

/* 1 when the class table is there, 0 when not, -1 error. */
static int have_table(Store *st)
{
    return db_has_table(st->db, STORE_CLASSES_TABLE);
}

/* The members of klass now, into *n. 0 or -1. */
static int members(Store *st, const char *klass, long *n)
{
    DbStmt *q;
    if (db_prepare(st->db, "SELECT count(*) FROM " STORE_CLASSES_TABLE " WHERE class=?1", &q) != 0)
        return -1;
    db_bind_text(q, 1, klass);
    int rc = db_step(q);
    if (rc == DB_ROW)
        *n = (long)db_column_int64(q, 0);
    db_finalize(q);
    return rc == DB_ROW ? 0 : -1;
}

/* Prepared statement q run to its end with ?1 = a and, when b is not NULL, ?2 = b. 0 or -1. */
static int step2(DbStmt *q, const char *a, const char *b)
{
    db_bind_text(q, 1, a);
    if (b)
        db_bind_text(q, 2, b);
    return db_step_done(q);
}

/* The end of a write: when ok, q finalized and the transaction committed (0); when not (or
 * the COMMIT fails), the store's error (what it was doing) into err, q finalized and the
 * transaction rolled back (-1). */
static int end_write(Store *st, DbStmt *q, int ok, EdError *err, const char *what)
{
    if (ok) {
        db_finalize(q);
        q = NULL;
        if (db_exec(st->db, "COMMIT") == 0)
            return 0;
    }
    store_db_fail(st, err, what);
    db_finalize(q);
    db_exec(st->db, "ROLLBACK");
    return -1;
}

int classes_add(Store *st, const char *klass, const char *const *drivers, int n, long *added, EdError *err)
{
    *added = 0;
    DbStmt *q = NULL;
    long before = 0, after = 0;
    if (db_exec(st->db, "BEGIN IMMEDIATE") != 0)
        return store_db_fail(st, err, "locking the store to add to a class");
    int ok = make_table(st) == 0 && members(st, klass, &before) == 0
             && db_prepare(st->db, "INSERT INTO " STORE_CLASSES_TABLE "(class, driver) VALUES (?1, ?2) ON CONFLICT DO NOTHING",
                           &q) == 0;
    for (int i = 0; ok && i < n; i++)
        ok = step2(q, klass, drivers[i]) == 0;
    if (ok) {
        db_finalize(q);
        q = NULL;
        /* counted, not summed from the INSERTs: a server's are pipelined (db.h), their changes unknown here */
        ok = db_sync(st->db) == 0 && members(st, klass, &after) == 0;
    }
    if (end_write(st, q, ok, err, "adding to the class") < 0)
        return -1;
    *added = after - before;
    return 0;
}

int classes_remove(Store *st, const char *klass, const char *const *drivers, int n, long *removed, EdError *err)
{
    *removed = 0;
    int have = have_table(st);
    if (have <= 0)
        return have < 0 ? store_db_fail(st, err, "reading the classes") : 0;
    DbStmt *q = NULL;
    if (db_exec(st->db, "BEGIN IMMEDIATE") != 0)
        return store_db_fail(st, err, "locking the store to remove from a class");
    int ok = db_prepare(st->db, n ? "DELETE FROM " STORE_CLASSES_TABLE " WHERE class=?1 AND driver=?2"
                                  : "DELETE FROM " STORE_CLASSES_TABLE " WHERE class=?1",
                        &q) == 0;
    for (int i = 0; ok && i < (n ? n : 1); i++) {
        ok = step2(q, klass, n ? drivers[i] : NULL) == 0;
        *removed += db_changes(st->db);
    }
    if (end_write(st, q, ok, err, "removing from the class") < 0) {
        *removed = 0;
        return -1;
    }
    return 0;
}

int classes_list(Store *st, const char *klass, StoreClassMember **out, int *n, EdError *err)
{
    *out = NULL;
    *n = 0;
    int have = have_table(st);
    if (have <= 0)
        return have < 0 ? store_db_fail(st, err, "reading the classes") : 0;
    DbStmt *q;
    /* the runs of each member: one seek on runs_driver each */
    const char *sql = klass ? "SELECT c.class, c.driver, (SELECT count(*) FROM runs r WHERE r.driver = c.driver)"
                              " FROM " STORE_CLASSES_TABLE " c WHERE c.class=?1 ORDER BY c.class, c.driver"
                            : "SELECT c.class, c.driver, (SELECT count(*) FROM runs r WHERE r.driver = c.driver)"
                              " FROM " STORE_CLASSES_TABLE " c ORDER BY c.class, c.driver";
    if (db_prepare(st->db, sql, &q) != 0)
        return store_db_fail(st, err, "reading the classes");
    if (klass)
        db_bind_text(q, 1, klass);
    int rc, cap = 0;
    while ((rc = db_step(q)) == DB_ROW) {
        StoreClassMember *g = ed_grow(*out, *n, &cap, 16, sizeof *g);
        if (!g) {
            rc = DB_ERROR;
            break;
        }
        *out = g;
        StoreClassMember *m = &(*out)[(*n)++];
        const char *c = db_column_text(q, 0), *d = db_column_text(q, 1);
        ed_strlcpy(m->klass, c ? c : "", sizeof m->klass);
        ed_strlcpy(m->driver, d ? d : "", sizeof m->driver);
        m->runs = (long)db_column_int64(q, 2);
    }
    db_finalize(q);
    if (rc != DB_DONE) {
        free(*out);
        *out = NULL;
        *n = 0;
        return store_db_fail(st, err, "reading the classes");
    }
    return 0;
}

int classes_drivers(Store *st, const char *klass, char (**drivers)[STORE_DRIVER_MAX], int *n, EdError *err)
{
    *drivers = NULL;
    *n = 0;
    StoreClassMember *m;
    int k;
    if (classes_list(st, klass, &m, &k, err) < 0)
        return -1;
    if (k) {
        *drivers = malloc((size_t)k * sizeof **drivers);
        if (!*drivers) {
            free(m);
            return ed_fail(err, st->path, 0, "out of memory");
        }
        for (int i = 0; i < k; i++)
            ed_strlcpy((*drivers)[i], m[i].driver, STORE_DRIVER_MAX);
        *n = k;
    }
    free(m);
    return 0;
}

int classes_has(char (*drivers)[STORE_DRIVER_MAX], int n, const char *driver)
{
    int lo = 0, hi = n - 1;
    while (lo <= hi) { /* sorted by the store's byte order, as strcmp */
        int mid = (lo + hi) / 2, c = strcmp(drivers[mid], driver);
        if (c == 0)
            return 1;
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return 0;
}

int classes_rename(Store *st, const char *old_name, const char *new_name, EdError *err)
{
    int have = have_table(st);
    if (have <= 0)
        return have < 0 ? store_db_fail(st, err, "reading the classes") : 0;
    static const char *const sql[] = {
        /* a member of a class the new name is in already just goes */
        "DELETE FROM " STORE_CLASSES_TABLE " WHERE driver=?1 AND class IN (SELECT class FROM " STORE_CLASSES_TABLE
        " WHERE driver=?2)",
        "UPDATE " STORE_CLASSES_TABLE " SET driver=?2 WHERE driver=?1",
    };
    DbStmt *q = NULL;
    int ok = db_exec(st->db, "BEGIN IMMEDIATE") == 0;
    for (int i = 0; ok && i < 2; i++) {
        db_finalize(q);
        q = NULL;
        ok = db_prepare(st->db, sql[i], &q) == 0 && step2(q, old_name, new_name) == 0;
    }
    return end_write(st, q, ok, err, "moving the renamed driver's classes");
}

int classes_copy(Store *src, Store *dst)
{
    int have = have_table(src);
    if (have <= 0)
        return have;
    DbStmt *q, *w = NULL;
    if (make_table(dst) != 0 || db_prepare(src->db, "SELECT class, driver FROM " STORE_CLASSES_TABLE, &q) != 0)
        return -1;
    if (db_prepare(dst->db, "INSERT INTO " STORE_CLASSES_TABLE "(class, driver) VALUES (?1, ?2)", &w) != 0) {
        db_finalize(q);
        return -1;
    }
    int rc, ok = 1;
    while (ok && (rc = db_step(q)) == DB_ROW)
        ok = step2(w, db_column_text(q, 0), db_column_text(q, 1)) == 0;
    db_finalize(q);
    db_finalize(w);
    return ok && rc == DB_DONE ? 0 : -1;
}
