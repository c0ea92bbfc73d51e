/* store_int.h — inside the scores room only: the Store's fields and the few
 * helpers store.c, import.c and text.c share.  Nothing outside scores/
 * includes this; the public API is store.h. */
#ifndef ED_STORE_INT_H
#define ED_STORE_INT_H

#include "db.h"
#include "hash.h"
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
/* 1 when s is lower-case hex (of exactly n_exact digits unless 0). */
int text_is_hex(const char *s, size_t n_exact);


/* Column i of s as a number, NAN for NULL. */
double store_col_num(DbStmt *s, int i);


/* SQLite's memory map of the file on (256 MB, as store_open sets it) or off (reads through the
 * page cache, ~2 MB): a command touching scattered pages of a big store maps 64 KB around each
 * (kernel fault-around), all counted in its memory.  Nothing on a server. */
void store_mmap(Store *st, int on);
#define STORE_MMAP_WHOLE 2 /* on: the whole file, up to SQLite's limit (2 GB): a walk over every page */


/* The Store's connection (db.h). */
Db *store_dbh(Store *st);


#endif
