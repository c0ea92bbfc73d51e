/* desk.h — the trainer's desk, administration side: re-judging stored runs under
 * another policy (their past judgements kept), deleting a run, renaming or merging
 * drivers, and reading every run one at a time (export in constant memory).
 *
 * Every write is one transaction (BEGIN IMMEDIATE … COMMIT): a crash or a kill -9
 * leaves the store as it was before or as it is after, never between, and every run
 * it changes gets its checksum (hash_run_checksum) recomputed in that transaction.
 */
#ifndef ED_DESK_H
#define ED_DESK_H

#include "score.h"
#include "store.h"

/* One run re-judged by desk_rescore. */
typedef struct RescoreChange {
    char   id[STORE_ID_LEN + 1];
    char   driver[STORE_DRIVER_MAX];
    double old_score, new_score;
    char   old_policy_hash[17];
} RescoreChange;

typedef struct RescoreResult {
    long runs;                 /* runs looked at (all, or those of the line) */
    long unchanged;            /* already judged under exactly this policy: not touched */
    long ref_kept;             /* re-judged against their stored reference although the policy's
                                  [fuel] reference asks for another kind (it is not recomputed) */
    long no_ref;               /* finished runs stored without a fuel reference: fuel not judged */
    RescoreChange *changes;    /* owned (desk_rescore_free); nchanges of them, in file order */
    long nchanges;
    long nunverified;          /* not re-judged: they do not match their checksum (edited since
                                  written; never signed again); the first RESCORE_NAMED ids: */
#define RESCORE_NAMED 5
    char unverified[RESCORE_NAMED][STORE_ID_LEN + 1];
} RescoreResult;

/* Re-judge every stored run (line_id not NULL: only runs with that stored line id)
 * under policy p, from what is stored of it: status, distance, fuel, overspeed
 * (km/h·km), harsh-braking count, the timing points (delay, stop, stop error) and the
 * stored fuel reference (kind and litres: a reference is never recomputed).  A run
 * whose stored policy is exactly p's (same canonical text) is not touched.  For each
 * other run the judgement it had (score, parts, on_time, policy) goes into the
 * judgements table, the new one into the run, and its checksum is recomputed; all in
 * one transaction.  Returns 0 with *res, or -1 with err (nothing changed). */
int  desk_rescore(Store *st, const ScorePolicy *p, const char *line_id, RescoreResult *res, EdError *err);
void desk_rescore_free(RescoreResult *res);

/* The store's policy (issue 27): set by a rescore of the whole store (desk_rescore without a
 * line), kept in STORE_POLICY_TABLE (no part of the schema version or of the content hash).
 * The leaderboard, history and report judge by it by default (unless --policy, --policy-hash or
 * $ECODRIVE_POLICY), and import re-judges a run judged under another policy under it (its
 * laptop judgement kept as a past judgement).  get: 1 with *p (source: the file it came from,
 * date: when), 0 when the store has none, -1 on error.  set: 0 or -1 (in the caller's
 * transaction).  desk_rejudge_run: run id re-judged under p as desk_rescore does (in the
 * caller's transaction); 0 or -1 with err. */
#define STORE_POLICY_TABLE "store_policy"
int desk_policy_get(Store *st, ScorePolicy *p, char *source, size_t n, char date[32]);
int desk_policy_set(Store *st, const ScorePolicy *p, const char *date);
int desk_rejudge_run(Store *st, const char *id, const ScorePolicy *p, EdError *err);

/* One past judgement of a run (oldest first). */
typedef struct Judgement {
    int    seq;
    char   date[32];           /* when it was replaced */
    char   policy_hash[17];
    double score;
    int    on_time;
    ScoreParts parts;          /* the parts; ref_kind/ref_fuel_l unset (a rescore keeps them) */
} Judgement;

/* The past judgements of run id (full id).  Returns 0 with *out (NULL when *n is 0;
 * free()), or -1 with err. */
int desk_judgements(Store *st, const char *id, Judgement **out, int *n, EdError *err);

/* What desk_delete_run removed (or, dry_run, would remove). */
typedef struct DeleteResult {
    RunRecord run;             /* the run as it was (without trace); free with record_free */
    long timing, events, judgements;
} DeleteResult;

/* Delete run id (full id or a unique prefix of at least 6 hex digits) with its timing
 * points, events and past judgements, in one transaction; with dry_run only say what
 * would go.  Returns 1 deleted (or found, dry_run), 0 not found or ambiguous (err),
 * -1 error with err. */
int desk_delete_run(Store *st, const char *id, int dry_run, DeleteResult *res, EdError *err);

/* Give the runs of driver old_name the name new_name (already in its stored form,
 * text_name_normalize); when new_name has runs already the two drivers are merged.
 * One transaction; each run's checksum recomputed when it matched before (desk_rename_driver_v).  *moved: runs renamed, *merged_into:
 * runs new_name had before.  Returns 0 (also when old_name has no run: *moved 0), or
 * -1 with err. */
int desk_rename_driver(Store *st, const char *old_name, const char *new_name, long *moved, long *merged_into,
                        EdError *err);
/* The same, and *unverified: the renamed runs that did not match their checksum before (edited
 * since they were written): renamed, never signed again (they keep their old checksum, so
 * `scores check` and import still refuse them). */
int desk_rename_driver_v(Store *st, const char *old_name, const char *new_name, long *moved, long *merged_into,
                          long *unverified, EdError *err);


#endif
