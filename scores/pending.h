/* pending.h — runs kept as files when the score store cannot be written, and
 * draining them into the store.  This room sits above the store: it uses
 * store.h, the store never calls it.  Whoever opens a store for a user opens it
 * with pending_open_and_drain. */
#ifndef ED_PENDING_H
#define ED_PENDING_H

#include "store.h"

/* ---- pending runs ----
 * When a run cannot be written into the store (disk full, read-only, missing
 * directory), it is kept whole as a JSON file (pending_record_json), first in
 * <db>.pending/<run-id>.json, else in $XDG_DATA_HOME/ecodrive/pending/ (else
 * ~/.local/share/ecodrive/pending/) with the store's canonical path in it — for a
 * store on a server (a URI: the server cannot be reached, or it refused the run)
 * always the latter, with the URI as it was given.
 * pending_open_and_drain drains both: each run in its own transaction, the file
 * deleted only after the commit (a run already present is not written twice). */

/* The run as one JSON object (every field, timing points, events, the trace in
 * hex, and db_path's canonical form when not NULL); malloc'd, NULL when out of
 * memory. */
char *pending_record_json(const RunRecord *r, const char *db_path);
/* Parse text (pending_record_json's) into r; the store path it names into db.
 * Returns 0, or -1 with err (r empty). */
int pending_record_parse_json(const char *text, size_t len, RunRecord *r, char *db, size_t dbn, EdError *err);
/* Keep r as a pending file for the store at db_path. Returns 0 with the file's
 * path in where, or -1 with err saying why neither place could be written. */
int pending_keep(const RunRecord *r, const char *db_path, char *where, size_t n, EdError *err);
/* Write the pending runs of st into it. *drained counts them; notice (may be
 * NULL) says what was done and what could not be. Returns 0, or -1 when some
 * pending run could not be recorded (it stays pending). */
int pending_drain(Store *st, long *drained, char *notice, size_t n);
/* How many pending runs are kept for the store at db_path (in both places; files that
 * cannot be read or parsed are not counted); nothing is written. */
long pending_count(const char *db_path);
/* "<db_path>.pending" into buf (-1 for a server's URI); the fallback directory into buf. 0 or -1. */
int pending_dir(const char *db_path, char *buf, size_t n);
int pending_fallback_dir(char *buf, size_t n);
/* path made absolute (working directory) and cleaned of //, /./ and x/.. (a server's URI: as it is) */
int pending_canonical_path(const char *path, char *out, size_t n);

/* Open the store at path (store_open), then write the pending runs kept for it
 * into it (pending_drain, best effort: a run that cannot be recorded stays
 * pending).  *drained (may be NULL) counts them; notice (may be NULL) says what
 * was done ("recorded 1 pending run into …", or why a pending run could not be
 * recorded), "" when nothing.  Returns 0 with *out set, or -1 with err and *out
 * NULL (drained and notice untouched). */
int pending_open_and_drain(Store **out, const char *path, long *drained, char *notice, size_t n, EdError *err);

#endif
