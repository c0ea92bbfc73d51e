/* rekey.c — the two in-place migrations of stored keys (store.h), run where a store is
 * opened: driver names to their normal form (rekey_migrate_names, where a store is opened,
 * until its names are marked normal),
 * and the runs of a loaded line and stock from the hashes of their raw bytes, which
 * earlier versions stored, to the hashes of their parsed content (rekey_hashes,
 * where a command opens the store for a loaded line).  Both look first with indexed
 * reads and write (one transaction) only when a run has to change, so an up-to-date
 * store costs a few index seeks.  Nothing is deleted: only the key columns change. */
#include "schema.h"
#include "store_int.h"

#include <stdlib.h>
#include <string.h>

/* Every distinct driver in one statement, a skip-scan over the runs_driver index: the next
 * driver after d.driver is one seek (so one round trip to a server, whatever the count). */
static const char all_drivers[] =
    "WITH RECURSIVE d(driver) AS (SELECT min(driver) FROM runs"
    " UNION ALL SELECT (SELECT min(driver) FROM runs WHERE driver > d.driver) FROM d WHERE d.driver IS NOT NULL)"
    " SELECT driver FROM d WHERE driver IS NOT NULL";

/* A stored name and its normal form. */
typedef struct Rename {
    char name[STORE_DRIVER_MAX + 1], norm[STORE_DRIVER_MAX];
} Rename;

/* The names not in their normal form into *out (malloc'd, *n of them). 0, or -1 (not read). */
static int names_to_fix(Store *st, Rename **out, int *n)
{
    *out = NULL;
    *n = 0;
    DbStmt *q;
    if (db_prepare(st->db, all_drivers, &q) != 0)
        return -1;
    int rc, cap = 0;
    Rename r;
    while ((rc = db_step(q)) == DB_ROW) {
        const char *d = (const char *)db_column_text(q, 0);
        /* a name the check refuses is kept as it is: never changed or lost unasked */
        if (!d || ed_strlcpy(r.name, d, sizeof r.name) >= sizeof r.name
            || text_name_normalize(r.name, r.norm, sizeof r.norm, NULL, 0) < 0 || strcmp(r.name, r.norm) == 0)
            continue;
        Rename *g = ed_grow(*out, *n, &cap, 8, sizeof *g);
        if (!g)
            break;
        *out = g;
        (*out)[(*n)++] = r;
    }
    db_finalize(q);
    if (rc != DB_DONE) {
        free(*out);
        *out = NULL;
        *n = 0;
        return -1;
    }
    return 0;
}

static int any_row(Store *st, const char *sql, const char *a, const char *b);
static int exec_update(Store *st, const char *sql, const char *a, const char *b, const char *c, long *moved);

/* 1 when the store says every driver name is in its normal form (SCHEMA_MARK_NAMES), 0 when
 * not (or it has no table of marks), -1 when it could not be read.  The table asked for first:
 * a missing table is no failing statement (a server's log). */
static int names_marked(Store *st)
{
    int have = db_has_table(st->db, SCHEMA_MARKS_TABLE);
    return have != 1 ? have
                     : any_row(st, "SELECT 1 FROM " SCHEMA_MARKS_TABLE " WHERE name=?1", SCHEMA_MARK_NAMES, NULL);
}

/* The mark written once every stored name is in its normal form, best effort, in a
 * transaction of its own: a server's user without the right to make tables, a store locked
 * now, only mean the names are read again at the next opening. */
static void names_mark(Store *st)
{
    DbStmt *q = NULL;
    /* a server's user who may not make the table is not asked to (a failed statement is an
     * error in the server's log at every opening) */
    long may = 1;
    if (db_server(st->db) && db_has_table(st->db, SCHEMA_MARKS_TABLE) == 0
        && (db_count_of(st->db, "SELECT has_schema_privilege(current_schema(), 'CREATE')::int", &may) < 0 || !may))
        return;
    int ok = db_exec(st->db, "BEGIN IMMEDIATE") == 0; /* one commit (one sync), not one a statement */
    if (ok && db_exec_ddl(st->db, "CREATE TABLE IF NOT EXISTS " SCHEMA_MARKS_TABLE " (name TEXT PRIMARY KEY)") == 0
        && db_prepare(st->db, "INSERT INTO " SCHEMA_MARKS_TABLE "(name) SELECT ?1 WHERE NOT EXISTS"
                              " (SELECT 1 FROM " SCHEMA_MARKS_TABLE " WHERE name=?1)", &q) == 0) {
        db_bind_text(q, 1, SCHEMA_MARK_NAMES);
        ok = db_step_done(q) == 0;
    } else {
        ok = 0;
    }
    db_finalize(q);
    if (ok && db_exec(st->db, "COMMIT") == 0)
        return;
    db_exec(st->db, "ROLLBACK");
}

int rekey_unmark_names(Store *st)
{
    long gone = 0;
    int have = db_has_table(st->db, SCHEMA_MARKS_TABLE); /* as names_marked asks */
    return have != 1 ? have
                     : exec_update(st, "DELETE FROM " SCHEMA_MARKS_TABLE " WHERE name=?1", SCHEMA_MARK_NAMES, NULL,
                                   NULL, &gone);
}

/* The runs of each name in fix renamed to its normal form, in one transaction: *renamed runs.
 * 0, or -1 with err (nothing changed). */
static int rename_all(Store *st, const Rename *fix, int nfix, long *renamed, EdError *err)
{
    DbStmt *up = NULL;
    if (db_exec(st->db, "BEGIN IMMEDIATE") != 0)
        return store_db_fail(st, err, "locking the store to normalise driver names");
    if (db_prepare(st->db, "UPDATE runs SET driver=?1 WHERE driver=?2", &up) != 0) {
        store_db_fail(st, err, "normalising driver names");
        goto fail;
    }
    for (int i = 0; i < nfix; i++) {
        /* the runs checked against their checksums first; only those that match are signed
         * again over the new name (hash_resign) */
        HashSigned *sig = NULL;
        long nsig = 0;
        if (hash_signed_list(st->db, "SELECT id, checksum FROM runs WHERE driver=?1", fix[i].name, NULL, NULL, &sig,
                              &nsig) < 0) {
            store_db_fail(st, err, "normalising driver names");
            goto fail;
        }
        db_bind_text(up, 1, fix[i].norm);
        db_bind_text(up, 2, fix[i].name);
        if (db_step_done(up) < 0 || (*renamed += db_changes(st->db), hash_resign(st->db, sig, nsig, NULL) < 0)) {
            free(sig);
            store_db_fail(st, err, "normalising driver names");
            goto fail;
        }
        free(sig);
    }
    db_finalize(up);
    if (db_exec(st->db, "COMMIT") == 0)
        return 0;
    store_db_fail(st, err, "committing the normalised driver names");
    up = NULL;
fail:
    db_exec(st->db, "ROLLBACK");
    db_finalize(up);
    *renamed = 0;
    return -1;
}

/* Once a store's names are all in their normal form it is marked, and later openings read only
 * the mark: every writer of a store at schema version 4 or later (and no older ecodrive opens
 * one) stores a name in its normal form — record_from_sim, rename-driver, import and the
 * pending runs (checked as an import) — so no name can lose it afterwards but by a copy from
 * a store not yet made normal (backup_copy_to: it takes the mark away) or a hand edit, which
 * breaks the run's checksum (`scores check`). */
int rekey_migrate_names(Store *st, long *renamed, EdError *err)
{
    *renamed = 0;
    if (names_marked(st) == 1)
        return 0; /* the common case: two indexed reads, nothing written */
    Rename *fix;
    int nfix;
    if (names_to_fix(st, &fix, &nfix) < 0)
        return store_db_fail(st, err, "reading the driver names");
    int rc = nfix ? rename_all(st, fix, nfix, renamed, err) : 0;
    free(fix);
    if (rc == 0)
        names_mark(st);
    return rc;
}

/* 1 when the statement sql with ?1, ?2 bound finds a row, 0 when not, -1 error. */
static int any_row(Store *st, const char *sql, const char *a, const char *b)
{
    DbStmt *q;
    if (db_prepare(st->db, sql, &q) != 0)
        return -1;
    db_bind_text(q, 1, a);
    db_bind_text(q, 2, b);
    int rc = db_step(q);
    db_finalize(q);
    return rc == DB_ROW ? 1 : rc == DB_DONE ? 0 : -1;
}

static int exec_update(Store *st, const char *sql, const char *a, const char *b, const char *c, long *moved)
{
    DbStmt *q;
    if (db_prepare(st->db, sql, &q) != 0)
        return -1;
    db_bind_text(q, 1, a);
    db_bind_text(q, 2, b);
    if (c)
        db_bind_text(q, 3, c);
    int rc = db_step(q);
    db_finalize(q);
    if (rc != DB_DONE)
        return -1;
    *moved += db_changes(st->db);
    return 0;
}

static const char q_line[] = "SELECT 1 FROM runs WHERE line_hash=?1 LIMIT 1";
static const char q_stock[] = "SELECT 1 FROM runs WHERE line_hash=?1 AND stock_hash=?2 LIMIT 1";

/* The runs rekey_hashes moves, each with whether it matches its checksum, into *out. */
static int signed_of(Store *st, int do_line, int do_stock, const char *ln, const char *lo, const char *so,
                     HashSigned **out, long *n)
{
    *out = NULL;
    *n = 0;
    struct {
        int         on;
        const char *sql, *a, *b;
    } q[] = {
        {do_stock, "SELECT id, checksum FROM runs WHERE line_hash=?1 AND stock_hash=?2", ln, so},
        {do_stock && do_line, "SELECT id, checksum FROM runs WHERE line_hash=?1 AND stock_hash=?2", lo, so},
        {do_line && do_stock, "SELECT id, checksum FROM runs WHERE line_hash=?1 AND stock_hash!=?2", lo, so},
        {do_line && !do_stock, "SELECT id, checksum FROM runs WHERE line_hash=?1", lo, NULL},
    };
    for (size_t i = 0; i < sizeof q / sizeof q[0]; i++) {
        if (!q[i].on)
            continue;
        HashSigned *v;
        long k;
        if (hash_signed_list(st->db, q[i].sql, q[i].a, q[i].b, NULL, &v, &k) < 0)
            goto fail;
        if (k) {
            HashSigned *nv = realloc(*out, (size_t)(*n + k) * sizeof *nv);
            if (!nv) {
                free(v);
                goto fail;
            }
            memcpy(nv + *n, v, (size_t)k * sizeof *nv);
            *out = nv;
            *n += k;
        }
        free(v);
    }
    return 0;
fail:
    free(*out);
    *out = NULL;
    *n = 0;
    return -1;
}

int rekey_hashes(Store *st, unsigned long long line_hash, unsigned long long line_legacy,
                       unsigned long long stock_hash, unsigned long long stock_legacy, long *moved, EdError *err)
{
    *moved = 0;
    char ln[17], lo[17], sn[17], so[17];
    text_hash_hex(line_hash, ln);
    text_hash_hex(line_legacy, lo);
    text_hash_hex(stock_hash, sn);
    text_hash_hex(stock_legacy, so);
    int do_line = line_hash != line_legacy, do_stock = stock_hash != stock_legacy;
    /* the indexed look first (runs_rank begins line_hash, stock_hash): most opens end here */
    int l = do_line ? any_row(st, q_line, lo, NULL) : 0;
    int s1 = do_stock ? any_row(st, q_stock, ln, so) : 0;
    int s2 = do_stock && do_line ? any_row(st, q_stock, lo, so) : 0;
    if (l < 0 || s1 < 0 || s2 < 0)
        return store_db_fail(st, err, "looking for runs under a line's former hash");
    if (!l && !s1 && !s2)
        return 0;
    if (db_exec(st->db, "BEGIN IMMEDIATE") != 0)
        return store_db_fail(st, err, "locking the store to re-key runs");
    /* the runs to move, checked against their checksums first: only those that match are
     * signed again over the new keys (hash_resign); an edited run moves but stays unverified */
    HashSigned *sig = NULL;
    long nsig = 0;
    if (signed_of(st, do_line, do_stock, ln, lo, so, &sig, &nsig) < 0) {
        store_db_fail(st, err, "checking the runs to re-key");
        db_exec(st->db, "ROLLBACK");
        return -1;
    }
    /* the stock first, on both line hashes (those on the old one are counted with the line) */
    long also = 0;
    static const char up_stock[] = "UPDATE runs SET stock_hash=?3 WHERE line_hash=?1 AND stock_hash=?2";
    if ((do_stock && exec_update(st, up_stock, ln, so, sn, moved) < 0)
        || (do_stock && do_line && exec_update(st, up_stock, lo, so, sn, &also) < 0)
        || (do_line && exec_update(st, "UPDATE runs SET line_hash=?1 WHERE line_hash=?2", ln, lo, NULL, moved) < 0)
        || hash_resign(st->db, sig, nsig, NULL) < 0) { /* over the new keys */
        store_db_fail(st, err, "re-keying runs from a line's former hash");
        db_exec(st->db, "ROLLBACK");
        free(sig);
        *moved = 0;
        return -1;
    }
    free(sig);
    if (db_exec(st->db, "COMMIT") != 0) {
        store_db_fail(st, err, "committing the re-keyed runs");
        db_exec(st->db, "ROLLBACK");
        *moved = 0;
        return -1;
    }
    return 0;
}
