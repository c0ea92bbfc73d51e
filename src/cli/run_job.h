/* run_job.h — one headless run, as `ecodrive run` does it and every job of `ecodrive batch`
 * (cmd_batch.c) does it: drive the line with a script or a virtual driver, score the run
 * (recorded with a driver), and its `run --json` object.  One place makes a run's JSON, so a
 * batch job prints exactly what `run --json` prints for the same job. */
#ifndef ED_RUN_JOB_H
#define ED_RUN_JOB_H

#include "../driver.h"
#include "../script.h"
#include "../sim.h"
#include "../../scores/keep_run.h"

#include <cjson/cJSON.h>
#include <pthread.h>

typedef struct RunJob {
    const Line         *line;
    const Stock        *stock;
    const SimOptions   *opt;
    const Script       *script;     /* the script, or NULL for the driver dp */
    const DriverParams *dp;
    const char         *trace_path; /* NULL: no trace file */
    const char         *driver, *db_path, *policy_path; /* driver NULL: scored, not recorded */
    ScorePlanRefFn      plan_fn;    /* the score's plan reference (score_plan_optimizer) */
    void               *plan_ctx;
    const ScorePolicy  *policy;     /* NULL, or the policy already found (batch: once); else policy_path's */
    pthread_mutex_t    *store_lock; /* NULL, or held around the scoring (and the store's writes) */
    KeepStore          *keep;       /* NULL, or the store every run of the process shares (batch: opened once) */
    Sim                *sim;        /* NULL, or a simulation already built on line/stock/opt (sim_init):
                                     * the run resets and reuses it (batch: the route cells are built
                                     * once per thread, not once per job); the caller frees it */
    const char         *log_path;   /* NULL: no log; else the run written as a measured run (runlog.h) */
    double              log_every_s; /* its sampling interval (> 0) */
    int                 out_flags;  /* the trace file's outfile flags (OUTFILE_FORCE: --force) */
    int                 own_start;  /* 1: started_utc is the job's own start (a batch job), 0: the
                                     * command's (outfmt_started_utc, as its trace and log say) */
} RunJob;

/* What a job came to; free with run_done_free. */
typedef struct RunDone {
    Sim        *sim;          /* the run's simulation: &own, or the job's sim */
    Sim         own;
    int         owns;
    const char *ctl_name;
    KeptRun     kept;         /* keep_run's: the record and what became of it */
    EdError     score_err;    /* why, when kept.outcome is KEEP_NOT_SCORED */
    int         trace_failed; /* the trace file could not be finished (trace_err) */
    EdError     trace_err;
    int         log_failed;   /* the log file could not be finished (log_err) */
    EdError     log_err;
    char        started_utc[24]; /* when the job started (outfmt_utc_now) */
} RunDone;

/* Run j into *d.  Returns 0 (then free d with run_done_free), or -1 with err when the run
 * could not start (sim_init, the trace or log file) and d holds nothing. */
int run_job(const RunJob *j, RunDone *d, EdError *err);

/* The `run --json` object of d (the docs/formats.md keys; driver: the job's, for run_id); NULL when out of memory. */
cJSON *run_job_json(const RunDone *d, const char *driver);

/* The `run --json` object of a run that did not happen: each docs/formats.md key of every run
 * object (the one list of them, run_job.c), null; NULL when out of memory. */
cJSON *run_job_json_null(void);

void run_done_free(RunDone *d);

/* --driver NAME of command cmd: a name the store takes (text_name_normalize). Returns 0, or
 * -1 after printing why (the command exits 2). */
int run_job_driver_ok(const char *cmd, const char *arg);

/* Before a recorded run (`run`, `drive`, `batch` with --driver; issue 27): warn on stderr when
 * the clock the run will be dated by is suspect (clock_suspect: before 2020, behind the
 * line's files, ahead of the file system's clock; line_dir may be NULL), and refuse a driver
 * name that is new to the store at db_path (NULL: the default store) and looks like a driver
 * already there, or mixes scripts (name_spoof_check, UTS #39), unless new_driver.  A store that
 * does not exist yet or cannot be read has no drivers to look like.  Returns 0, or -1 after
 * printing why, the existing name shown (the command exits 2, nothing recorded). */
int run_job_recorder_check(const char *cmd, const char *driver, const char *db_path, const char *line_dir,
                           int new_driver);

#endif
