/* hash.c — the score store's hashes over its rows (either back-end, db.h): the content hash
 * of every row or of one run (import tells a duplicate from a conflict), a run's checksum
 * (written with it, checked by check_store), re-signing only what was verified, and the
 * short key of an options text.  Below the store: it reads rows through Db, never a Store
 * (store_content_hash, store.c, is the Store's). */
#ifndef ED_HASH_H
#define ED_HASH_H

#include "db.h"

#include <stddef.h>
#include <stdint.h>

struct sqlite3;

#define HASH_ID_LEN 32 /* a run id's hex digits (STORE_ID_LEN) */

/* FNV-1a 64 of one run's rows (id; NULL: every row of the store), folded into *h. 0 or -1. */
int hash_content(Db *db, const char *id, uint64_t *h);

/* The store's content hash (docs/store.md) is over HASH_PARTS parts: part p is the runs whose
 * id sorts from the hex digit p up to the next (part 0: below "1", a NULL id too; part 15:
 * from "f" on) and the rows of the other tables whose run_id does.  hash_part: XXH3-64 of the
 * part's canonical dump, into *digest; 0 or -1 (the connection's error). */
#define HASH_PARTS 16
int hash_part(Db *db, int part, uint64_t *digest);
/* hash_part of every part over n connections (n >= 1), all in one snapshot: connection 0 in
 * this thread, each other in a thread of its own, the parts taken in turn; the same digests
 * whatever n.  0, or -1 with *which the connection that failed. */
int hash_parts(Db *const *dbs, int n, uint64_t digest[HASH_PARTS], int *which);
/* The content hash: XXH3-64 of head (a line of text) then each digest as 16 hex digits and a
 * newline. */
uint64_t hash_parts_fold(const char *head, const uint64_t digest[HASH_PARTS]);

/* FNV-1a 64 of what was recorded of run id: its row but the columns a judgement or a
 * trainer changes (driver, on_time, score, policy, its parts, checksum), its timing points
 * and events; so a laptop's run re-judged or renamed here is still the same run. 0 or -1. */
int hash_recorded(Db *db, const char *id, uint64_t *h);

/* printf's "%.17g" of v into buf (at least 32 bytes), fast (hash.c); returns its length. */
int hash_fmt_g17(char *buf, double v);

/* The checksum of run id (full id) as it is stored: FNV-1a 64 over its runs row (every
 * column but checksum), its timing rows and its events, each value with its type, as
 * 16 hex digits in out.  Written by store_add_run, checked by check_store.  Returns 0,
 * 1 when there is no such run, -1 on an SQLite error. */
int hash_run_checksum(struct sqlite3 *db, const char *id, char out[17]);
/* hash_run_checksum over a Db (either back-end). */
int hash_run_checksum_db(Db *db, const char *id, char out[17]);

/* Re-signing only what was verified (issue 27): a change to stored runs (rename, rescore,
 * re-key, name migration) first lists the runs it will change with whether each matches its
 * stored checksum (hash_signed_list: sql selects `id, checksum` with ?1..?3 bound to a, b, c
 * where not NULL), changes them without touching checksum, then hash_resign writes a new
 * checksum for the verified ones only; an unverified run keeps its old checksum (or none), so
 * it still does not match: `scores check` and import still see it.  *unverified: how many. */
typedef struct HashSigned {
    char id[HASH_ID_LEN + 1], checksum[17];
    int  had_checksum, ok;
} HashSigned;
int hash_signed_list(Db *db, const char *sql, const char *a, const char *b, const char *c, HashSigned **out,
                      long *n);
int hash_resign(Db *db, const HashSigned *v, long n, long *unverified);
/* 1 when run id's rows hash to stored (its checksum as stored; NULL: none), 0 when not, -1 error. */
int hash_run_verified(Db *db, const char *id, const char *stored);

/* The 16 hex digits of FNV-1a 64 over an options text (the ranking index's short key);
 * "" for NULL. */
void hash_options(const char *options, char out[17]);

#endif
