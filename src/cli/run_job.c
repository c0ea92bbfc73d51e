/* run_job.c — one headless run and its `run --json` object (see run_job.h). */
#include "run_job.h"

#include "../jsonutil.h"
#include "../outfmt.h"
#include "../report.h"
#include "../runlog.h"
#include "../trace.h"

#include "../../scores/clock.h"
#include "../../scores/spoof.h"

#include <errno.h>
#include <math.h>
#include <string.h>
#include <sys/stat.h>

/* The row sinks of a run: the trace file, the log file and the store's compact trace. */
typedef struct RunSinks { TraceWriter *tw; RunTrace *rt; RunLog *lw; } RunSinks;

static int run_rows(void *ctx, const Sim *sim, const SimRow *row)
{
    RunSinks *k = ctx;
    if (k->rt)
        trace_codec_row(k->rt, sim, row);
    int rc = k->tw ? trace_row(k->tw, sim, row) : 0;
    if (k->lw && runlog_row(k->lw, sim, row) < 0)
        rc = -1;
    return rc;
}

int run_job(const RunJob *j, RunDone *d, EdError *err)
{
    memset(d, 0, sizeof *d);
    if (j->own_start)
        outfmt_utc_now(d->started_utc);
    else
        snprintf(d->started_utc, sizeof d->started_utc, "%s", outfmt_started_utc());
    if (j->sim) {
        d->sim = j->sim;
        sim_reset(d->sim);
    } else {
        if (sim_init(&d->own, j->line, j->stock, j->opt, err) < 0)
            return -1;
        d->sim = &d->own;
        d->owns = 1;
    }
    ScriptCtl sctl;
    DriverCtl dctl;
    Controller ctl = j->script ? script_controller(&sctl, j->script) : driver_controller(&dctl, j->dp);
    d->ctl_name = ctl.name;
    TraceWriter tw;
    if (j->trace_path && trace_open_flags(&tw, j->trace_path, j->out_flags, err) < 0) {
        if (d->owns)
            sim_free(&d->own);
        return -1;
    }
    /* the store's compact trace only for a run that is recorded (nothing else reads it): a
     * run with neither trace file nor driver makes no rows at all */
    RunLog lw;
    if (j->log_path && runlog_open(&lw, j->log_path, j->log_every_s, d->sim, err) < 0) {
        if (j->trace_path)
            trace_abort(&tw);
        if (d->owns)
            sim_free(&d->own);
        return -1;
    }
    RunTrace rt = {0};
    RunSinks sinks = {j->trace_path ? &tw : NULL, j->driver ? &rt : NULL, j->log_path ? &lw : NULL};
    sim_run(d->sim, &ctl, sinks.tw || sinks.rt || sinks.lw ? run_rows : NULL, &sinks);
    if (j->trace_path && trace_close(&tw, &d->trace_err) < 0)
        d->trace_failed = 1;
    if (j->log_path && runlog_close(&lw, d->sim, &d->log_err) < 0)
        d->log_failed = 1;
    /* scored always; recorded in the store only with a driver */
    if (j->store_lock)
        pthread_mutex_lock(j->store_lock);
    RunMode mode = j->script ? MODE_SCRIPT : MODE_DRIVER_MODEL;
    RunStatus status = record_status_from_sim(d->sim);
    KeepJob kj = {.sim = d->sim, .driver = j->driver, .mode = mode, .status = status, .trace = &rt,
                  .db_path = j->db_path, .policy = j->policy, .policy_path = j->policy_path, .plan_fn = j->plan_fn,
                  .plan_ctx = j->plan_ctx};
    keep_run(&kj, j->keep, &d->kept, &d->score_err);
    if (j->store_lock)
        pthread_mutex_unlock(j->store_lock);
    trace_codec_free(&rt);
    return 0;
}

/* The docs/formats.md keys every `run --json` object has, in the contract's order: the one
 * list of them (a batch's job that did not run has each of them null, run_job_json_null). */
static const char *const run_json_keys[] = {"time_s", "fuel_l", "fuel_l_per_km", "co2_kg", "cost", "score",
                                            "delay_s", "overspeed_events", "decel_events", "late_events", "status",
                                            "distance_km", "options", "policy_hash", "ref_kind", "ref_fuel_l"};

cJSON *run_job_json_null(void)
{
    cJSON *o = cJSON_CreateObject();
    for (size_t i = 0; o && i < sizeof run_json_keys / sizeof run_json_keys[0]; i++)
        if (!cJSON_AddNullToObject(o, run_json_keys[i])) {
            cJSON_Delete(o);
            return NULL;
        }
    return o;
}

cJSON *run_job_json(const RunDone *d, const char *driver)
{
    int scored = d->kept.outcome >= 0;
    cJSON *o = report_json(d->sim, d->ctl_name, scored ? d->kept.rec.parts.score : NAN);
    if (!o)
        return NULL;
    /* docs/formats.md: status by the store's name, what the run was judged with */
    cJSON_ReplaceItemInObjectCaseSensitive(o, "status",
                                           cJSON_CreateString(text_status_name(record_status_from_sim(d->sim))));
    if (scored) {
        const RunRecord *rec = &d->kept.rec;
        cJSON *oo = rec->options ? cJSON_Parse(rec->options) : NULL;
        cJSON_AddItemToObject(o, "options", oo ? oo : cJSON_CreateNull());
        cJSON_AddStringToObject(o, "policy_hash", rec->parts.policy_hash);
        cJSON_AddStringToObject(o, "ref_kind", rec->parts.ref_kind);
        ed_json_num(o, "ref_fuel_l", rec->parts.ref_fuel_l, 0);
        ed_json_num(o, "fuel_pct", rec->parts.fuel_pct, 0);
        cJSON_AddBoolToObject(o, "fuel_capped", rec->parts.fuel_capped);
        ed_json_num(o, "unfinished_penalty", rec->parts.unfinished_penalty, 0);
    }
    if (scored && driver)
        cJSON_AddStringToObject(o, "run_id", d->kept.rec.id);
    if (d->kept.outcome == KEEP_PENDING)
        cJSON_AddStringToObject(o, "pending", d->kept.saved.pending);
    cJSON_AddStringToObject(o, "started_utc", d->started_utc);
    return o;
}

void run_done_free(RunDone *d)
{
    keep_run_free(&d->kept);
    if (d->owns)
        sim_free(&d->own);
    memset(d, 0, sizeof *d);
    d->kept.outcome = KEEP_NOT_SCORED;
}

int run_job_driver_ok(const char *cmd, const char *arg)
{
    char norm[STORE_DRIVER_MAX], why[128];
    if (text_name_normalize(arg, norm, sizeof norm, why, sizeof why) < 0) {
        fprintf(stderr, "ecodrive %s: --driver: %s (a name is UTF-8 text of at most %d bytes)\n", cmd, why,
                STORE_DRIVER_MAX - 1);
        return -1;
    }
    return 0;
}

int run_job_recorder_check(const char *cmd, const char *driver, const char *db_path, const char *line_dir,
                           int new_driver)
{
    char why[600];
    if (clock_suspect(line_dir, why, sizeof why))
        fprintf(stderr, "ecodrive %s: warning: %s; the run is recorded with that date (is the clock right?)\n", cmd,
                why);
    if (new_driver || !driver)
        return 0;
    char norm[STORE_DRIVER_MAX], nwhy[128], def[ED_ERR_FILE];
    if (text_name_normalize(driver, norm, sizeof norm, nwhy, sizeof nwhy) < 0)
        return 0; /* refused by run_job_driver_ok, with its message */
    EdError err;
    const char *path = db_path;
    if (!path) {
        if (store_default_path(def, sizeof def, &err) < 0)
            return 0;
        path = def;
    }
    struct stat sb;
    if (!store_path_is_server(path) && stat(path, &sb) != 0)
        return 0; /* no store yet: no driver to look like */
    Store *st;
    if (store_open_readonly(&st, path, &err) < 0)
        return 0; /* the record says why, or keeps the run pending */
    NameSpoof *ns;
    char like[STORE_DRIVER_MAX + 80];
    int sp = 0;
    if (name_spoof_open(&ns, st, &err) == 0) {
        sp = name_spoof_check(ns, norm, like, sizeof like);
        name_spoof_close(ns);
    }
    store_close(st);
    if (sp == 1)
        fprintf(stderr,
                "ecodrive %s: --driver '%s' looks like the driver '%s' already in %s (confusable, UTS #39); nothing "
                "recorded (--new-driver if it is another driver)\n",
                cmd, norm, like, path);
    else if (sp == 2)
        fprintf(stderr, "ecodrive %s: --driver '%s': %s; nothing recorded (--new-driver if it is the name)\n", cmd,
                norm, like);
    return sp == 1 || sp == 2 ? -1 : 0;
}
