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
    DbStmt       *ins_run, *ins_timing, *ins_event, *ins_advice;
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

/* SQLite's memory map of the file on (256 MB, as store_open sets it) or off (reads through the
 * page cache, ~2 MB): a command touching scattered pages of a big store maps 64 KB around each
 * (kernel fault-around), all counted in its memory.  Nothing on a server. */
void store_mmap(Store *st, int on);

/* printf's "%.17g" of v into buf (at least 32 bytes), fast (hash.c); returns its length. */
int store_fmt_g17(char *buf, double v);

/* The Store's connection (db.h). */
Db *store_dbh(Store *st);
/* store_run_checksum over a Db (either back-end). */
int store_run_checksum_db(Db *db, const char *id, char out[17]);

/* Re-signing only what was verified (issue 27): a change to stored runs (rename, rescore,
 * re-key, name migration) first lists the runs it will change with whether each matches its
 * stored checksum (store_signed_list: sql selects `id, checksum` with ?1..?3 bound to a, b, c
 * where not NULL), changes them without touching checksum, then store_resign writes a new
 * checksum for the verified ones only; an unverified run keeps its old checksum (or none), so
 * it still does not match: `scores check` and import still see it.  *unverified: how many. */
typedef struct StoreSigned {
    char id[STORE_ID_LEN + 1], checksum[17];
    int  had_checksum, ok;
} StoreSigned;
int store_signed_list(Db *db, const char *sql, const char *a, const char *b, const char *c, StoreSigned **out,
                      long *n);
int store_resign(Db *db, const StoreSigned *v, long n, long *unverified);
/* 1 when run id's rows hash to stored (its checksum as stored; NULL: none), 0 when not, -1 error. */
int store_run_verified(Db *db, const char *id, const char *stored);

#endif
