/* plan_cache.h — the score's reference plan computed once (issue 13): the result of
 * score_plan_optimizer (the plan's fuel and whether it keeps the timetable) kept under a
 * key that names everything the plan depends on, so that a later run on the same line,
 * stock, options and build reads it instead of planning again (≈0.17 s on valencia-cuenca).
 *
 * Where: in the score store when one is used (its own table, PLAN_CACHE_TABLE, created
 * here with CREATE TABLE IF NOT EXISTS; not part of the schema version, not in the store's
 * content hash, never imported), otherwise one small text file per key in the user's cache
 * directory ($XDG_CACHE_HOME/ecodrive, else ~/.cache/ecodrive), written to a temporary file
 * and renamed.  Everything here is best effort: an entry that is missing, does not parse or
 * was written under another key is a miss, and a cache that cannot be read or written only
 * costs the time of planning again; nothing here ever fails a run.
 *
 * The key (plan_cache_key) holds, as text: the cache format, the build's model id (a hash of
 * the model's sources, the plan's code and the compiler's flags: ED_MODEL_ID from the
 * Makefile), the line's and the stock's content hashes (the timetable is the line's
 * stations.csv), every SimOptions field the plan reads (Δx and nx as normalised by the caller,
 * the effects in force with every parameter, tolerances, alarm, dwell, weather override) and
 * every OptimizeOptions field.  Doubles are written exactly (%a). */
#ifndef ED_PLAN_CACHE_H
#define ED_PLAN_CACHE_H

#include "schema.h"
#include "score_plan.h"
#include "store.h"

#include "../src/optimize.h"

#include <stddef.h>

/* its tables, PLAN_CACHE_TABLE and PLAN_CACHE_PTS_TABLE: schema.h (the tables a store holds
 * besides the schema's) */
#define PLAN_CACHE_KEY_MAX 4096

/* The build's model id as the key holds it: ED_MODEL_ID, the compiler, its optimisation and
 * sanitizer tags ("5d585af4a75ba67b cc 12.2.0 O" …): what `ecodrive --version` prints. */
const char *plan_cache_model_id(void);

/* What the score's reference needs from a plan. */
typedef struct PlanResult {
    double fuel_l; /* the plan's fuel driven through the engine (finite, > 0) */
    int    ok;     /* 1: keeps the timetable (a reference); 0: optimize_plan_fault found a fault */
} PlanResult;

/* The key for the plan of line/stock under opt (already normalised: the reference's Δx/nx)
 * and oo, into key (size n, at least PLAN_CACHE_KEY_MAX is plenty).  0, or -1 when it does
 * not fit (then no cache is used). */
int plan_cache_key(char *key, size_t n, const Line *line, const Stock *stock, const SimOptions *opt,
                   const OptimizeOptions *oo);

/* The file cache's directory: $XDG_CACHE_HOME/ecodrive when set and not empty, else
 * $HOME/.cache/ecodrive.  Creates nothing.  0, or -1 (neither set, or does not fit). */
int plan_cache_dir(char *buf, size_t n);

/* Look key up: in st's table when st is not NULL, else in dir's file (dir NULL: nowhere).
 * Returns 1 with *out, or 0 (missing, unreadable, does not parse, another key, bad value). */
int plan_cache_get(Store *st, const char *dir, const char *key, PlanResult *out);

/* Keep in under key: in st's table when st is not NULL, else in dir (created when missing).
 * Returns 0 when written, -1 when not (never an error to report: the next run plans again). */
int plan_cache_put(Store *st, const char *dir, const char *key, const PlanResult *in);

/* The plan's drive itself (issue 15: `plot RUN` and `scores show` draw and cut it): its per-step
 * points (OptimizePoint) with the result, kept under the same key in the store's own table
 * PLAN_CACHE_PTS_TABLE (only in a store: the file cache keeps the result alone).  The points are
 * a blob of doubles in this machine's byte order behind a check word; an entry that does not
 * check out is a miss.  get: 1 with *pts (malloc'd, free it), *n and *res; 0 on a miss.
 * put: 0 when written, -1 when not (best effort, as plan_cache_put). */
int plan_cache_get_points(Store *st, const char *key, OptimizePoint **pts, int *n, PlanResult *res);
int plan_cache_put_points(Store *st, const char *key, const OptimizePoint *pts, int n, const PlanResult *res);

/* The file dir holds for key (plan-<FNV-1a 64 of the key>.txt) into buf.  0 or -1 (too long). */
int plan_cache_file(char *buf, size_t n, const char *dir, const char *key);

#endif
