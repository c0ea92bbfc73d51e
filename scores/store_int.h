/* store_int.h — inside the scores room only: the Store's fields and the few
 * helpers store.c, hash.c, import.c and text.c share.  Nothing outside scores/
 * includes this; the public API is store.h. */
#ifndef ED_STORE_INT_H
#define ED_STORE_INT_H

#include "db.h"
#include "store.h"

#include <sqlite3.h>
#include <stdint.h>

struct Store {
    Db           *db;         /* SQLite or the server (db.h) */
    char          path[ED_ERR_FILE];
    DbStmt       *ins_run, *ins_timing, *ins_event;
    DbStmt       *set_checksum; /* UPDATE runs SET checksum=?1 WHERE id=?2 */
    int           scratch;    /* a scratch store of the process's own (pending.c's checks): its
                               * lock says nothing of the user's store's (store_lock_wait_ms) */
};

/* err = "<path>: what: <SQLite's message>"; returns -1. */
int store_db_fail(Store *st, EdError *err, const char *what);
/* Step s once, then reset it and clear its bindings. 0 when it was done, else -1. */
int store_step_done(DbStmt *s);
/* 1 when s is lower-case hex (of exactly n_exact digits unless 0). */
int store_is_hex(const char *s, size_t n_exact);
/* FNV-1a 64 of every row of the three tables (id NULL) or of one run, folded into *h. 0 or -1. */
int store_hash_content(Db *db, const char *id, uint64_t *h);
/* FNV-1a 64 of what was recorded of run id: its row but the columns a judgement or a
 * trainer changes (driver, on_time, score, policy, its parts, checksum), its timing points
 * and events; so a laptop's run re-judged or renamed here is still the same run. 0 or -1. */
int store_hash_recorded(Db *db, const char *id, uint64_t *h);

/* Room for one more element after n in array v of *cap elements of size bytes: v itself
 * while n < *cap, else v grown (to first elements, then twice; *cap changed only then);
 * NULL when out of memory (v is then still valid, *cap as it was). */
void *store_grow(void *v, int n, int *cap, int first, size_t size);

/* Column i of s as a number, NAN for NULL. */
double store_col_num(DbStmt *s, int i);

/* The one integer sql gives (its first row's first column) into *out. 0, or -1 (db_errmsg). */
int store_count_of(Db *db, const char *sql, long *out);

/* The Store's connection (db.h). */
Db *store_dbh(Store *st);
/* store_run_checksum over a Db (either back-end). */
int store_run_checksum_db(Db *db, const char *id, char out[17]);

#endif
