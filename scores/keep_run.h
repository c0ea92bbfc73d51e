/* keep_run.h — the end of a run: score it, record it in the store or keep it pending, and say
 * what became of it.  The one home that `ecodrive run`, every job of `ecodrive batch`,
 * `ecodrive drive` and the cab (ui/cab.c) call when a run is over.
 *
 * What a run comes to is one of three outcomes (KeepOutcome): stored, kept pending (the
 * store could not be opened or written: a file written into the store the next time it is
 * opened, see pending.h) or lost (not even the pending file could be written: its whole
 * record is handed back as one line of JSON for the caller to show).  Nothing a driver made
 * is dropped without one of them.  keep_run_say / keep_run_line are the one wording of the
 * outcome, for a terminal and for the cab's status line. */
#ifndef ED_KEEP_RUN_H
#define ED_KEEP_RUN_H

#include "score.h"

#include <stdio.h>

/* What keep_run came to. */
typedef enum KeepOutcome {
    KEEP_NOT_SCORED = -1, /* not scored (bad policy, bad driver name, out of memory): err says why */
    KEEP_STORED = 0,      /* scored; and stored, when a driver was given (else only scored) */
    KEEP_PENDING = 1,     /* scored; the store could not be written: kept in saved.pending */
    KEEP_LOST = 2,        /* scored; neither stored nor kept pending: lost_json is its whole record */
} KeepOutcome;

/* Where keep_run put a run it was asked to record (driver not NULL). */
typedef struct ScoreSaved {
    char db[ED_ERR_FILE];            /* the store's path */
    char pending[ED_ERR_FILE];       /* the pending file it was kept in, "" when stored */
    char store_error[ED_ERR_FILE + ED_ERR_MSG + 16]; /* why the store could not be written */
    char pending_error[ED_ERR_MSG];  /* why no pending file could be written either */
    long drained;                    /* earlier pending runs written into the store on opening it */
    char notice[2 * ED_ERR_MSG];     /* pending_open_and_drain's notice (the run that opened the store) */
} ScoreSaved;

/* One finished run to keep.  Line, stock and options are sim's. */
typedef struct KeepJob {
    const Sim         *sim;
    int                from, to;    /* a part: the run from station from to station to (record_part;
                                     * the fuel judged only against the plan of that part, plan_ctx a
                                     * ScorePlanCtx with the same part); to <= 0: the whole line */
    const char        *driver;      /* who drove; NULL: scored, not recorded (nothing is opened) */
    RunMode            mode;
    RunStatus          status;      /* the status the run is stored with (record_status_from_sim, or aborted) */
    RunTrace          *trace;       /* the compact trace stored with the run, or NULL */
    const char        *db_path;     /* the store; NULL: store_default_path */
    const ScorePolicy *policy;      /* the policy already found (a batch: once), or NULL: policy_path's */
    const char        *policy_path; /* NULL: score_policy_find's order */
    ScorePlanRefFn     plan_fn;     /* the plan as the fuel reference (score_plan_optimizer), or NULL */
    void              *plan_ctx;
} KeepJob;

/* What a kept run came to; free with keep_run_free. */
typedef struct KeptRun {
    KeepOutcome outcome;
    RunRecord   rec;       /* outcome >= 0: the scored record (rec.parts, rec.id) */
    ScoreSaved  saved;     /* where it went (driver given) */
    char       *lost_json; /* KEEP_LOST: the whole record, one line (pending_record_json), or NULL out of memory */
} KeptRun;

/* The score store of a process, opened once for all its runs (a batch: once, not once per
 * job): the pending runs drained and the names migrated when it opens, each line's and
 * stock's runs re-keyed to their content hashes once.  Not locked: the caller serialises
 * keep_run calls that share it (a batch's store lock).  Zero it (KEEP_STORE_INIT) before use. */
#define KEEP_STORE_REKEYED 64
typedef struct KeepStore {
    Store *st;                  /* the open store, NULL until a run opens it */
    char   db[ED_ERR_FILE];     /* its path */
    int    nrekeyed;
    struct { unsigned long long line, stock; } rekeyed[KEEP_STORE_REKEYED];
} KeepStore;
#define KEEP_STORE_INIT {0}

/* Close ks's store (NULL or never opened: nothing). */
void keep_store_close(KeepStore *ks);

/* Keep the finished run j: build its record from j->sim, find the policy, score it against
 * its fuel reference (score_reference; a part: only its plan) and, with a driver, store it.
 * ks: the process's store (its first run opens it at j->db_path; a store that cannot be
 * opened is tried again by the next run), or NULL: a store of this call's own, closed before
 * it returns.  When the store cannot be opened or written (disk full, read-only, no data
 * directory) the run is never lost: it is scored without the store (reference plan or coast
 * driver) and kept as a pending file, or else handed back whole in k->lost_json.
 * Returns the outcome (also in k->outcome); KEEP_NOT_SCORED with err and k holding nothing. */
KeepOutcome keep_run(const KeepJob *j, KeepStore *ks, KeptRun *k, EdError *err);

/* Free what k holds (NULL, or already freed: nothing); k->outcome becomes KEEP_NOT_SCORED. */
void keep_run_free(KeptRun *k);

/* The one message of what became of a recorded run, to f (stderr), each line starting
 * with who ("ecodrive run", "ecodrive batch: job 3"): stored, the store's notice (runs
 * drained) if any; pending, why and where; lost, why, where to save it, then the record
 * on a line of its own.  Nothing when nothing was recorded (no driver). */
void keep_run_say(FILE *f, const char *who, const KeptRun *k);

/* The same in one line for a screen (the cab's status), at most n bytes with the NUL:
 * status is the name it was stored under. */
void keep_run_line(char *buf, size_t n, const KeptRun *k, const char *status);

#endif
