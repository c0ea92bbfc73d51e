/* schema.h — the score store's SQL schema and its migrations.
 *
 * The schema lives here as SQL text (schema.c), one migration per version step;
 * PRAGMA user_version holds the version a store is at.  A new store runs every
 * step from 0, an older one the steps it lacks, each step in one transaction.
 * The README's "Scores" section documents the resulting tables.
 */
#ifndef ED_SCHEMA_H
#define ED_SCHEMA_H

#include "../src/err.h"

#include "db.h"

#include <sqlite3.h>

#define SCHEMA_VERSION 5 /* the version this program writes */

/* Bring db up to SCHEMA_VERSION.  Takes a write lock (BEGIN IMMEDIATE) and
 * re-reads user_version inside it, so two processes opening the same new store
 * migrate it once.  Refuses a store newer than SCHEMA_VERSION.  path is for
 * messages.  Returns 0, or -1 with err (the store is left at its old version). */
int schema_migrate(Db *db, const char *path, EdError *err);

/* Read PRAGMA user_version (on a server: its version table's) into *version.
 * Returns 0 or -1 with err. */
int schema_version_db(Db *db, const char *path, int *version, EdError *err);
int schema_version(sqlite3 *db, const char *path, int *version, EdError *err); /* an SQLite file's */

/* Check that db (an untrusted file, e.g. for import) has exactly the current
 * schema: user_version == SCHEMA_VERSION and the tables runs, timing and events
 * are real tables (not views) with exactly the expected columns.  Returns 0, or
 * -1 with err saying what differs. */
int schema_check(sqlite3 *db, const char *path, EdError *err);

/* The checksum (store_run_checksum) of every run that has none: after a migration,
 * or after an UPDATE that changed runs and set their checksum to NULL.  Call it inside
 * the transaction that changed them.  Returns 0, or -1 with err. */
int schema_fill_checksums(Db *db, const char *path, EdError *err);

/* Column names of the current tables, in insert order, NULL-terminated (for
 * copying rows column by column with bound parameters). */
extern const char *const schema_run_columns[];
extern const char *const schema_timing_columns[];
extern const char *const schema_event_columns[];
extern const char *const schema_judgement_columns[]; /* v4: a run's past judgements (scores rescore) */
extern const char *const schema_advice_columns[];    /* v5: what the cab's advisory showed (store.h) */

#endif
