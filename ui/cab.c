/* cab.c — the cab as a whole (ui/cab.h): its parts started and freed together, the clock held
 * by an overlay, and the run's outcome — scored and recorded (keep_run), its debrief against
 * the plan, the trace exported or kept.  No curses. */
#include "cab.h"

#include "../src/coach.h"
#include "../src/trace.h"
#include "../scores/datadir.h"
#include "../scores/score.h"
#include "../scores/store.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

int cab_init(Cab *c, const RunSetup *rs, EdError *err)
{
    memset(c, 0, sizeof *c);
    if (cab_run_init(&c->run, rs, err) < 0)
        return -1;
    c->driver = "anonymous";
    c->out.score = NAN;
    c->out.worst = -1;
    cab_screen_init(&c->screen);
    cab_das_init(&c->das, rs, c->run.sim.s.x_m); /* at rest at the start: the plan is from here */
    return 0;
}

int cab_set_part(Cab *c, int from, int to)
{
    if (cab_run_set_part(&c->run, from, to) < 0)
        return -1;
    cab_das_start_at(&c->das, c->run.sim.s.x_m); /* the part's start: the plan is from here */
    return 0;
}

void cab_free(Cab *c)
{
    if (!c)
        return;
    keep_run_free(&c->out.kept);
    cab_debrief_free(c);
    cab_das_free(&c->das);
    cab_run_free(&c->run);
}

int cab_held(const Cab *c)
{
    return cab_run_held(&c->run) || c->screen.overlay != CAB_OV_NONE;
}

int cab_advance(Cab *c, double real_dt_s)
{
    if (c->screen.overlay != CAB_OV_NONE)
        return 0;
    return cab_run_advance(&c->run, real_dt_s);
}

int cab_skip(Cab *c)
{
    char say[CAB_MSG] = "";
    int n = cab_run_skip(&c->run, say, sizeof say);
    if (say[0]) /* the run over: no skip, and the status line as it was */
        cab_say(&c->screen, "%s", say);
    return n;
}

void cab_end(Cab *c, int aborted)
{
    if (c->run.phase == CAB_RESULTS)
        return;
    cab_set_overlay(&c->screen, CAB_OV_NONE);
    cab_run_end(&c->run, aborted);
}

int cab_export(Cab *c)
{
    char path[480];
    if (c->trace_path)
        snprintf(path, sizeof path, "%.470s", c->trace_path);
    else
        snprintf(path, sizeof path, "ecodrive-%.100s-%.0f.csv", c->run.sim.m.line->id, c->run.sim.s.t_s);
    EdError err;
    if (cab_write_trace(&c->run, path, &err) < 0) {
        cab_say(&c->screen, "trace NOT written: %.120s", err.msg);
        return -1;
    }
    snprintf(c->out.saved_path, sizeof c->out.saved_path, "%s", path);
    cab_say(&c->screen, "trace written to %.140s", path);
    return 0;
}

static int mkdir_p(char *path)
{
    for (char *p = path + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = 0;
        int r = mkdir(path, 0755);
        *p = '/';
        if (r < 0 && errno != EEXIST)
            return -1;
    }
    return mkdir(path, 0755) < 0 && errno != EEXIST ? -1 : 0;
}

const char *cab_aborted_dir(char *buf, size_t n)
{
    int d = ed_data_dir(buf, n, NULL);
    if (d == -1) {
        int w = snprintf(buf, n, "/tmp/ecodrive-%ld", (long)getuid());
        d = w < 0 || (size_t)w >= n ? -2 : 0;
    }
    if (d < 0 || mkdir_p(buf) < 0)
        return NULL;
    return buf;
}

/* Score the run and record it in the score store, the way `run --driver` does
 * (keep_run: the policy, the optimizer's plan as the fuel reference, the store) into
 * c->out.kept, with the status line that says so.  Returns its outcome (KEEP_NOT_SCORED: err). */
static KeepOutcome record_in_store(Cab *c, EdError *err)
{
    RunTrace tr;
    memset(&tr, 0, sizeof tr);
    for (int i = 0; i < c->run.nrows; i++)
        trace_codec_row(&tr, &c->run.sim, &c->run.rows[i]);
    tr.advice = &c->das.shown; /* what the advisory showed: the record keeps it */
    RunStatus status = c->run.aborted ? RUN_ABORTED : record_status_from_sim(&c->run.sim);
    ScorePlanCtx pc = {.part = cab_is_part(&c->run), .from_station = c->run.part_from, .to_station = c->run.part_to};
    KeepJob j = {.sim = &c->run.sim, .from = c->run.part_from, .to = c->run.part_to, .driver = c->driver, .mode = MODE_CAB,
                 .status = status, .trace = &tr, .db_path = c->db_path, .plan_fn = score_plan_optimizer,
                 .plan_ctx = &pc};
    keep_run_free(&c->out.kept);
    KeepOutcome kept = keep_run(&j, NULL, &c->out.kept, err);
    trace_codec_free(&tr);
    if (kept == KEEP_NOT_SCORED)
        return kept;
    c->out.score = c->out.kept.rec.parts.score;
    c->out.parts = c->out.kept.rec.parts;
    if (kept == KEEP_STORED)
        snprintf(c->out.store_id, sizeof c->out.store_id, "%s", c->out.kept.rec.id);
    char line[CAB_MSG];
    keep_run_line(line, sizeof line, &c->out.kept, text_status_name(c->out.kept.rec.status)); /* as stored */
    cab_say(&c->screen, "%s", line);
    return kept;
}

void cab_record(Cab *c)
{
    if (c->out.recorded)
        return;
    c->out.recorded = 1;
    EdError err;
    cab_debrief(c);
    if (c->trace_path) {
        if (cab_write_trace(&c->run, c->trace_path, &err) == 0)
            snprintf(c->out.saved_path, sizeof c->out.saved_path, "%.500s", c->trace_path);
    }
    KeepOutcome rc = record_in_store(c, &err);
    if (c->resume_path[0] && (rc == KEEP_STORED || rc == KEEP_PENDING))
        unlink(c->resume_path); /* the saved run it continued is recorded now: once */
    if (rc == KEEP_STORED)
        return;
    if (rc < 0)
        cab_say(&c->screen, "run NOT stored: %.130s", err.msg);
    if (!c->run.aborted)
        return;
    /* an aborted run not in the store: its trace as well, for the eye */
    char dir[400];
    if (!cab_aborted_dir(dir, sizeof dir)) {
        if (rc < 0)
            cab_say(&c->screen, "aborted run NOT saved: no data directory");
        return;
    }
    char stamp[32];
    time_t now = time(NULL);
    struct tm tm;
    localtime_r(&now, &tm);
    strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    char path[512];
    snprintf(path, sizeof path, "%.380s/aborted-%.60s-%s.csv", dir, c->run.sim.m.line->id, stamp);
    if (cab_write_trace(&c->run, path, &err) == 0) {
        snprintf(c->out.saved_path, sizeof c->out.saved_path, "%.500s", path);
        if (rc < 0)
            cab_say(&c->screen, "aborted run saved to %.130s", path);
    } else if (rc < 0) {
        cab_say(&c->screen, "aborted run NOT saved: %.120s", err.msg);
    }
}

/* ---- the debrief: the driver's rows against the ghost's plan, section by section between
 * timing points (src/debrief.h does the comparison) ---- */

void cab_debrief_free(Cab *c)
{
    free(c->out.plan_pts);
    free(c->out.debrief);
    c->out.plan_pts = NULL;
    c->out.debrief = NULL;
    c->out.nplan_pts = c->out.ndebrief = 0;
    c->out.worst = -1;
    c->out.habit_text[0] = '\0';
}

/* The run's most costly habit (issue 29): the whole line driven to its end against the plan,
 * priced on a simulation of its own (the cab's is the run's and stays as it is). */
static void cab_habit(Cab *c, const DrivePt *drv, int nd)
{
    const Line *l = c->run.sim.m.line;
    if (c->run.aborted || c->run.part_from != 0 || c->run.part_to != l->nstations - 1 || c->out.nplan_pts < 2 || nd < 2)
        return;
    Sim sim;
    EdError err;
    if (sim_init(&sim, l, c->run.sim.m.stock, &c->run.sim.m.opt, &err) < 0)
        return;
    RunCoach rc;
    char why[200];
    if (coach_run(&sim, drv, nd, c->run.sim.s.fuel_l, c->out.plan_pts, c->out.nplan_pts, c->das.plan.fuel_l, &rc, why, sizeof why) == 0)
        coach_worst_text(&rc, c->out.habit_text, sizeof c->out.habit_text);
    sim_free(&sim);
}

void cab_debrief(Cab *c)
{
    cab_debrief_free(c);
    const Line *l = c->run.sim.m.line;
    DrivePt *drv = NULL;
    int nd = debrief_from_rows(c->run.rows, c->run.nrows, &drv);
    if (c->das.plan.npts > 0)
        c->out.nplan_pts = debrief_from_plan(&c->das.plan, &c->out.plan_pts);
    if (c->out.nplan_pts < 0)
        c->out.nplan_pts = 0;
    c->out.debrief = calloc((size_t)(l->nstations > 1 ? l->nstations - 1 : 1), sizeof *c->out.debrief);
    if (nd >= 0 && c->out.debrief) {
        c->out.ndebrief = debrief_sections_part(l, c->run.part_from, c->run.part_to, c->run.sim.m.opt.stop_tolerance_m, drv, nd,
                                            c->out.plan_pts, c->out.nplan_pts, c->out.debrief);
        c->out.worst = debrief_worst(c->out.debrief, c->out.ndebrief);
        cab_habit(c, drv, nd);
    }
    free(drv);
}
