/* db.h — inside the scores room only: the one SQL interface the store is written
 * against, with two back-ends.  A Db is either an SQLite connection (a file: the
 * default) or a PostgreSQL connection through libpq (a URI: postgresql://… or
 * postgres://…).  The calls mirror SQLite's (prepare, bind, step, column, reset,
 * finalize), so every statement of the store is written once, in SQLite's spelling
 * (?N parameters); db_prepare and db_exec translate it for the server in one place
 * (db_translate): ?N -> $N, BEGIN IMMEDIATE -> BEGIN, `INDEXED BY x` dropped, and in
 * the schema's DDL REAL/INTEGER/BLOB/TEXT -> DOUBLE PRECISION/BIGINT/BYTEA/TEXT
 * COLLATE "C" (byte order, as SQLite compares), WITHOUT ROWID dropped.
 *
 * Values come back with SQLite's types (DB_INTEGER, DB_FLOAT, DB_TEXT, DB_BLOB,
 * DB_NULL): on the server from the column's declared type, so a value hashes the
 * same on both (hash_run_checksum).  Reals travel as the shortest text that reads
 * back exactly (%.17g out; the server's default extra_float_digits = 1 in). */
#ifndef ED_DB_H
#define ED_DB_H

#include <sqlite3.h>
#include <stddef.h>

typedef struct Db Db;
typedef struct DbStmt DbStmt;

enum { DB_OK = 0, DB_ERROR = SQLITE_ERROR, DB_ROW = SQLITE_ROW, DB_DONE = SQLITE_DONE };
enum { DB_INTEGER = SQLITE_INTEGER, DB_FLOAT = SQLITE_FLOAT, DB_TEXT = SQLITE_TEXT, DB_BLOB = SQLITE_BLOB,
       DB_NULL = SQLITE_NULL };

/* 1 when where names a server (postgresql:// or postgres://), 0 for a file. */
int db_is_server(const char *where);

/* A server URI checked without connecting: its syntax and parameters (libpq's
 * PQconninfoParse: a bad %-escape, an unknown parameter), the values of the enumerated
 * parameters (sslmode, gssencmode, …), numbers, a service= defined in a service file, and a
 * database not named twice (the path's and ?dbname='s).  0, or -1 with why. */
int db_uri_check(const char *uri, char *why, size_t n);

/* uri without its password (user:PASSWORD@ and a password=… parameter dropped): the form
 * messages and pending files name a server's store by.  0, or -1 when it does not fit in n. */
int db_uri_public(const char *uri, char *out, size_t n);

/* A Db over an open SQLite connection (not owned unless owned: db_close closes it). NULL: out of memory. */
Db *db_wrap_sqlite(sqlite3 *lite, int owned);
/* Connect to the server at uri (libpq; connect_timeout 5 s unless the URI says).  0 with *out,
 * or -1 with why (libpq's message, one line) and *out NULL. */
int db_connect(Db **out, const char *uri, char *why, size_t n);
/* After a bulk load into a server (export --to, a large import): the planner's statistics of the
 * store's tables gathered now (ANALYZE), not when autovacuum gets to them: without them the
 * report's batched reads of a just-restored depot took 37.7 s for 10^5 runs, 5.4 s after.  SQLite:
 * nothing (its plans go by the indexes alone). */
void db_analyze(Db *db);
/* Another connection to db's server, as db_connect made db's (the same URI). 0 or -1 (why). */
int db_connect_again(Db *db, Db **out, char *why, size_t n);
void db_close(Db *db);                 /* NULL accepted */
int  db_server(const Db *db);          /* 1 PostgreSQL, 0 SQLite */
sqlite3 *db_sqlite(Db *db);            /* the SQLite connection, NULL on a server */
const char *db_errmsg(Db *db);         /* the last error's message */
long db_changes(Db *db);               /* rows the last INSERT, UPDATE or DELETE changed */

/* Run sql (one or more statements, no parameters). 0 or -1 (db_errmsg). */
int db_exec(Db *db, const char *sql);
/* Run schema DDL: on the server its SQLite types are translated first. 0 or -1. */
int db_exec_ddl(Db *db, const char *sql);

/* On a server, a transaction's INSERTs are sent without waiting (libpq's pipeline mode: a run's
 * rows in one round trip) and db_step says DB_DONE; their results are read before the next
 * statement runs, whose failure an INSERT's then is, or here: 0, or -1 (db_errmsg) when one
 * failed (the transaction can only be rolled back).  SQLite: 0. */
int db_sync(Db *db);

/* Prepare one statement. 0 with *out, or -1 (db_errmsg) and *out NULL. */
int db_prepare(Db *db, const char *sql, DbStmt **out);
void db_finalize(DbStmt *s);           /* NULL accepted */
int  db_param_count(DbStmt *s);
/* Bindings (i from 1), copied: the caller's buffers may go after the call. 0 or -1. */
int db_bind_text(DbStmt *s, int i, const char *v);
int db_bind_int(DbStmt *s, int i, long long v);
int db_bind_double(DbStmt *s, int i, double v);
int db_bind_null(DbStmt *s, int i);
int db_bind_blob(DbStmt *s, int i, const void *p, size_t n);
/* Bind an SQLite value as it is (import: a row of another store copied value by value). */
int db_bind_value(DbStmt *s, int i, sqlite3_value *v);
/* On a server: s's rows come one at a time as they are read (libpq's single-row mode), not
 * all at once into memory; no other statement may run on the connection until s is done or
 * reset.  For a walk over a whole table (the content hash).  Nothing on SQLite. */
void db_stream(DbStmt *s);

/* DB_ROW (a row to read), DB_DONE, or DB_ERROR (db_errmsg). */
int db_step(DbStmt *s);
void db_reset(DbStmt *s);              /* back to before the first step; bindings kept */
void db_clear_bindings(DbStmt *s);
/* The current row (after db_step gave DB_ROW). column_count: after the first step. */
int db_column_count(DbStmt *s);
int db_column_type(DbStmt *s, int i);
const char *db_column_text(DbStmt *s, int i);   /* NULL for NULL */
long long db_column_int64(DbStmt *s, int i);
int db_column_int(DbStmt *s, int i);
double db_column_double(DbStmt *s, int i);
/* Column i as a number, NAN when NULL (db_column_type, then db_column_double, in one). */
double db_column_num(DbStmt *s, int i);
const void *db_column_blob(DbStmt *s, int i);   /* NULL for NULL or empty */
int db_column_bytes(DbStmt *s, int i);
/* Column i at once: its type and its value (i64 for DB_INTEGER, f64 for DB_FLOAT, p and n for
 * DB_TEXT and DB_BLOB, valid as db_column_text's) — one call for what db_column_type and a
 * getter give (issue 27: half the column calls of `scores hash`). */
typedef struct DbValue {
    int         type;
    long long   i64;
    double      f64;
    const void *p;
    int         n;
} DbValue;
void db_column_value(DbStmt *s, int i, DbValue *v);

/* sql for the server (what db_prepare and db_exec send), malloc'd; NULL when out of memory. */
char *db_translate(const char *sql, int ddl);

/* Step s once, then reset it and clear its bindings. 0 when it was done, else -1. */
int db_step_done(DbStmt *s);
/* The one integer sql gives (its first row's first column) into *out. 0, or -1 (db_errmsg). */
int db_count_of(Db *db, const char *sql, long *out);
/* 1 when table name (a fixed identifier, never user input) exists, 0 when not, -1 on an error:
 * asked of the catalogue, so a missing table is no failing statement (on a server, an error in
 * its log at every command). */
int db_has_table(Db *db, const char *name);

#endif
