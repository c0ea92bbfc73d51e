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

#include "columns.h"
#include "db.h"

#include <sqlite3.h>

#define SCHEMA_VERSION 5 /* the version this program writes */

/* The options a run of schema version 2 was made under (its options were not recorded: the
 * defaults of the time) */
#define SCHEMA_OPTIONS_V2 "{\"dx_km\":0.1,\"nx\":\"auto\",\"effects\":\"stock\"}"
/* The table of deleted runs' ids (desk_delete_run; import does not bring them back) */
#define SCHEMA_DELETED_TABLE "deleted_runs"
/* The store's marks of migrations done once (rekey.c: SCHEMA_MARK_NAMES, every driver name in its
 * normal form), one row each; not versioned, not hashed, never copied or imported */
#define SCHEMA_MARKS_TABLE "store_marks"
#define SCHEMA_MARK_NAMES  "driver names normal"

/* The tables other modules keep in a store, no part of the schema (schema_check lets them be;
 * not versioned, not hashed, never imported): the plan cache's (plan_cache.c). */
#define PLAN_CACHE_TABLE     "plan_cache"
#define PLAN_CACHE_PTS_TABLE "plan_cache_points" /* the plan's drive itself, under the same key */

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

/* The checksum (hash_run_checksum) of every run that has none: after a migration,
 * or after an UPDATE that changed runs and set their checksum to NULL.  Call it inside
 * the transaction that changed them.  Returns 0, or -1 with err. */
int schema_fill_checksums(Db *db, const char *path, EdError *err);


#endif
