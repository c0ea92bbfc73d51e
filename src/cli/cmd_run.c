/* ecodrive run — a headless run: a driving script or a virtual driver in, figures out. */
#include "commands.h"
#include "../driver.h"
#include "../jsonutil.h"
#include "../report.h"
#include "../outfile.h"
#include "../script.h"
#include "../setup.h"
#include "run_job.h"
#include "../../scores/parts.h"
#include "../../scores/score.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char run_help[] =
    "usage: ecodrive run [--line L] [--stock S] (--script F | --driver-model M) [options]\n"
    "\n"
    "Runs the line with a driving script (km,notch) or a virtual driver and prints\n"
    "running time, fuel (l, l/km), CO2, cost, the advices and the delay at every\n"
    "timing point.\n"
    "\n"
    "  --script F            driving script, docs/formats.md\n"
    "  --driver-model M      flatout | coast\n"
    "  --vt F                coast: target speed as a fraction of the limit (0.87)\n"
    "  --coast-below C       coast: power again below C × limit (0.75)\n"
    "  --brake-rate D        braking rate for limits and stops, m/s² (flatout 0.45, coast 0.58)\n"
    "  --margin K            stay K km/h under the limit when holding (1)\n"
    "  --trace F             write the trace CSV (Table 4 columns)\n"
    "  --log F               write the run as a measured run (time_s,km,speed_kmh,notch,fuel_l):\n"
    "                        a row every --log-every seconds and where the notch changes, what\n"
    "                        `ecodrive compare F` reads (docs/workbench.md)\n"
    "  --log-every S         the log's sampling interval, seconds (1; 0.1 … 3600)\n"
    "  --force               replace a read-only --trace file, or a symbolic link itself\n"
    "  --json                one JSON object on stdout (the docs/formats.md keys)\n"
    "  --driver NAME         who drove: the run is scored and recorded in the store\n"
    "  --new-driver          NAME is a new driver although it looks like one in the store\n"
    "  --db FILE             score store, a file or postgresql://… (default $ECODRIVE_DB, else\n"
    "                        ~/.local/share/ecodrive/scores.db; docs/store.md)\n"
    "  --policy FILE         scoring policy (default $ECODRIVE_POLICY, else scores/policy.ini)\n"
    "\n"
    "Exit status: 0; 1 bad data (or the run could be neither stored nor kept: its\n"
    "record is printed on stderr); 2 bad arguments; 3 the store could not be written\n"
    "and the run is kept pending (written into the store the next time it is opened).\n";

static int parse_unit(const char *flag, const char *arg, double lo, double hi, double *out)
{
    char *end;
    double v = strtod(arg, &end);
    if (*end || !(v >= lo && v <= hi)) {
        fprintf(stderr, "ecodrive run: %s %s: expected a number in %g … %g\n", flag, arg, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

typedef struct RunArgs {
    const char *script_path, *model, *trace_path, *driver, *db_path, *policy_path, *log_path;
    double      vt, cb, br, margin, log_every_s;
    int         json, force, new_driver;
} RunArgs;

static int run_driver(void *ctx, const char *arg)
{
    if (run_job_driver_ok("run", arg) < 0)
        return -1;
    ((RunArgs *)ctx)->driver = arg;
    return 0;
}
static int run_vt(void *ctx, const char *arg) { return parse_unit("--vt", arg, 0.1, 1.0, &((RunArgs *)ctx)->vt); }
static int run_cb(void *ctx, const char *arg)
{
    return parse_unit("--coast-below", arg, 0.05, 1.0, &((RunArgs *)ctx)->cb);
}
static int run_br(void *ctx, const char *arg)
{
    return parse_unit("--brake-rate", arg, 0.05, 2.0, &((RunArgs *)ctx)->br);
}
static int run_margin(void *ctx, const char *arg)
{
    return parse_unit("--margin", arg, 0, 20, &((RunArgs *)ctx)->margin);
}

static int run_log_every(void *ctx, const char *arg)
{
    return parse_unit("--log-every", arg, 0.1, 3600, &((RunArgs *)ctx)->log_every_s);
}

static const SetupOpt run_opts[] = {
    {"script", 1, offsetof(RunArgs, script_path), NULL},
    {"driver-model", 1, offsetof(RunArgs, model), NULL},
    {"vt", 1, 0, run_vt},
    {"coast-below", 1, 0, run_cb},
    {"brake-rate", 1, 0, run_br},
    {"margin", 1, 0, run_margin},
    {"trace", 1, offsetof(RunArgs, trace_path), NULL},
    {"log", 1, offsetof(RunArgs, log_path), NULL},
    {"log-every", 1, 0, run_log_every},
    {"json", 0, offsetof(RunArgs, json), NULL},
    {"force", 0, offsetof(RunArgs, force), NULL},
    {"driver", 1, 0, run_driver},
    {"new-driver", 0, offsetof(RunArgs, new_driver), NULL},
    {"db", 1, offsetof(RunArgs, db_path), NULL},
    {"policy", 1, offsetof(RunArgs, policy_path), NULL},
};

/* The arguments together: --db and --log-every need their partners, a script or a driver model
 * (its parameters from --vt, --coast-below, --brake-rate, --margin into *dp). */
static EdStatus run_check_args(const RunArgs *a, DriverParams *dp)
{
    if (a->db_path && !a->driver) {
        fprintf(stderr, "ecodrive run: --db needs --driver NAME (who drove)\n");
        return ED_BAD_USAGE;
    }
    if (!isnan(a->log_every_s) && !a->log_path) {
        fprintf(stderr, "ecodrive run: --log-every needs --log FILE\n");
        return ED_BAD_USAGE;
    }
    if (!!a->script_path == !!a->model) {
        fprintf(stderr, "ecodrive run: give either --script F or --driver-model M\n");
        return ED_BAD_USAGE;
    }
    if (!a->model)
        return ED_GO_ON;
    if (setup_driver_model("run", a->model, dp) != ED_GO_ON)
        return ED_BAD_USAGE;
    if (!isnan(a->vt))
        dp->f = a->vt;
    if (!isnan(a->cb))
        dp->c = a->cb;
    if (!isnan(a->br))
        dp->decel_ms2 = a->br;
    if (!isnan(a->margin))
        dp->margin_kmh = a->margin;
    if (dp->c > dp->f)
        dp->c = dp->f;
    return ED_GO_ON;
}

/* The run's exit status from what failed after it ran (the trace, the log, the score) and from
 * what became of its record (kept pending: ED_NOT_STORED; lost: ED_FAILED), each said on stderr. */
static EdStatus run_outcome(const RunDone *d)
{
    EdStatus rc = ED_DONE;
    if (d->trace_failed) {
        setup_print_error(&d->trace_err);
        rc = ED_FAILED;
    }
    if (d->log_failed) {
        setup_print_error(&d->log_err);
        rc = ED_FAILED;
    }
    KeepOutcome kept = d->kept.outcome;
    if (kept < 0) {
        setup_print_error(&d->score_err);
        rc = ED_FAILED;
    }
    keep_run_say(stderr, "ecodrive run", &d->kept);
    if (kept == KEEP_PENDING)
        rc = ED_NOT_STORED;
    else if (kept == KEEP_LOST)
        rc = ED_FAILED;
    return rc;
}

/* The run as text: the report, the score judged and its parts as the table has them
 * (scores/parts.h: the bonus, then each penalty), where the record went. */
static void run_print_text(const RunDone *d, const char *driver)
{
    const RunRecord *rec = &d->kept.rec;
    KeepOutcome kept = d->kept.outcome;
    int scored = kept >= 0, stored = kept == KEEP_STORED && driver;
    report_text(stdout, d->sim, d->ctl_name, scored ? rec->parts.score : NAN);
    if (scored) {
        const ScoreParts *p = &rec->parts;
        if (!isnan(p->fuel_pct))
            printf("fuel judged    %+.1f %% against the reference (%s %.1f l)%s\n", p->fuel_pct, p->ref_kind,
                   p->ref_fuel_l, p->fuel_capped ? "; the cap applies (the policy's maximum)" : "");
        else
            printf("fuel judged    not judged (%s)\n",
                   rec->status != RUN_FINISHED ? "the run did not finish" : "no reference");
        printf("score parts   ");
        for (int i = 0, pen = 0; i < PARTS_N; i++) {
            if (parts_fields[i].sign > 0)
                printf(" +%.1f %s (ref %s %.1f l);", parts_value(p, i), parts_fields[i].label, p->ref_kind,
                       p->ref_fuel_l);
            else
                printf("%s %s %.1f", pen++ ? "," : " −", parts_fields[i].label, parts_value(p, i));
        }
        printf("\n");
        printf("judged with    policy %s, options %s\n", p->policy_hash, rec->options ? rec->options : "?");
    }
    if (stored)
        printf("recorded       run %s for %s\n", rec->id, driver);
    else if (kept == KEEP_PENDING)
        printf("pending        run %s for %s, kept in %s\n", rec->id, driver, d->kept.saved.pending);
}

/* Phases: the arguments (setup_start, run_check_args), the line and stock, the recorder's
 * check, the script, the run (run_job), its exit status (run_outcome), the output (JSON or
 * run_print_text). */
EdStatus cmd_run(int argc, char **argv)
{
    RunSetup rs;
    RunArgs a = {NULL, NULL, NULL, NULL, NULL, NULL, NULL, NAN, NAN, NAN, NAN, NAN, 0, 0, 0};
    EdStatus pr = setup_start(&rs, "run", run_help, argc, argv, run_opts, SETUP_NOPTS(run_opts), &a);
    if (pr != ED_GO_ON)
        return pr;
    const char *script_path = a.script_path, *driver = a.driver;
    DriverParams dp;
    EdStatus rc = run_check_args(&a, &dp);
    if (rc != ED_GO_ON)
        return rc;
    rc = setup_load(&rs);
    if (rc != ED_GO_ON)
        return rc;
    if (driver && run_job_recorder_check("run", driver, a.db_path, rs.line.dir, a.new_driver) < 0) {
        setup_free(&rs);
        return ED_BAD_USAGE;
    }
    EdError err;
    Script sc = {0};
    if (script_path) {
        if (script_load(&sc, script_path, rs.stock.brake_max_position, &err) < 0
            || check_claim(script_path, sc.line_id_line, "line", sc.line_id, rs.line.id, &err) < 0
            || check_claim(script_path, sc.stock_id_line, "stock", sc.stock_id, rs.stock.id, &err) < 0) {
            setup_print_error(&err);
            script_free(&sc);
            setup_free(&rs);
            return ED_FAILED;
        }
    }
    RunJob job = {&rs.line, &rs.stock, &rs.opt, script_path ? &sc : NULL, &dp, a.trace_path, driver, a.db_path,
                  a.policy_path, score_plan_optimizer, NULL, NULL, NULL, NULL, NULL, a.log_path,
                  isnan(a.log_every_s) ? 1.0 : a.log_every_s, a.force ? OUTFILE_FORCE : 0, 0};
    RunDone d;
    if (run_job(&job, &d, &err) < 0) {
        setup_print_error(&err);
        script_free(&sc);
        setup_free(&rs);
        return ED_FAILED;
    }
    rc = run_outcome(&d);
    if (a.json) {
        cJSON *o = run_job_json(&d, driver);
        if (o)
            ed_json_print(o);
    } else {
        run_print_text(&d, driver);
    }
    run_done_free(&d);
    script_free(&sc);
    setup_free(&rs);
    return rc;
}
