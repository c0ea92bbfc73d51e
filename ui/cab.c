/* cab.c — the cab's model: pacing, skip, rows, advice log, recording. No curses. */
#include "cab.h"

#include "../src/driver.h"
#include "../src/report.h"
#include "../src/trace.h"
#include "../scores/datadir.h"
#include "../scores/score.h"
#include "../scores/store.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

const int cab_compressions[CAB_NCOMP] = {1, 2, 4, 8, 16, 32, 64};

/* More steps than these in one call is a bug (or a stall loop): stop and redraw. */
#define CAB_MAX_STEPS_PER_CALL 100000
/* The skip stops this long (s, at the speed then) before a braking point. */
#define CAB_SKIP_WARN_S 5.0
/* The shortest part of a step the cab takes for a frame, m. */
#define CAB_MIN_PART_M 1e-3

static void keep(Cab *c, const SimRow *row)
{
    if (c->nrows == c->caprows) {
        /* the array is sized for the route; stops and creeping add rows: grow rarely */
        int cap = c->caprows * 2;
        SimRow *r = realloc(c->rows, (size_t)cap * sizeof *r);
        if (!r) {
            c->rows_dropped++;
            return;
        }
        c->rows = r;
        c->caprows = cap;
    }
    c->rows[c->nrows++] = *row;
}

/* The row of the step just taken (its start state and the step). */
static void keep_row(Cab *c) { keep(c, sim_row(&c->sim)); }

int cab_init(Cab *c, const RunSetup *rs, EdError *err)
{
    memset(c, 0, sizeof *c);
    if (sim_init(&c->sim, &rs->line, &rs->stock, &rs->opt, err) < 0)
        return -1;
    c->caprows = (int)(c->sim.m.length_m / c->sim.m.dx_m) + 4 * rs->line.nstations + 256;
    c->rows = malloc((size_t)c->caprows * sizeof *c->rows);
    if (!c->rows) {
        sim_free(&c->sim);
        return ed_fail(err, "", 0, "out of memory");
    }
    c->driver = "anonymous";
    c->comp_idx = 3; /* 8×: Salvador Zuriaga 2016 drives 6–8 × faster than real time */
    c->score = NAN;
    c->graph = 0;
    c->worst = -1;
    c->seen_events = c->sim.nevents;
    ScorePolicy pol; /* the policy the run is scored with ($ECODRIVE_POLICY, …), else the defaults */
    EdError perr;
    if (score_policy_find(&pol, NULL, &perr) < 0)
        score_policy_default(&pol);
    c->late_grace_s = pol.score_late_grace_s;
    snprintf(c->ghost_why, sizeof c->ghost_why, "no plan computed");
    c->part_from = 0;
    c->part_to = rs->line.nstations - 1;
    cab_das_init(&c->das, c->sim.s.x_m); /* at rest at the start: the plan is from here */
    c->gauge_t_s = NAN; /* the brake gauges at the control's values on the first frame */
    c->stop_engaged = -1;
    c->short_logged_x_m = NAN;
    EdError perr2;
    c->probe_ok = sim_init(&c->probe, &rs->line, &rs->stock, &rs->opt, &perr2) == 0;
    return 0;
}

int cab_set_part(Cab *c, int from, int to)
{
    const Line *l = c->sim.m.line;
    if (from < 0 || to >= l->nstations || from >= to || !l->stations[from].stop || !l->stations[to].stop)
        return -1;
    if (from > 0 && optimize_start_at(&c->sim, from) < 0)
        return -1;
    c->part_from = from;
    c->part_to = to;
    c->seen_events = c->sim.nevents;
    c->pv_ok = 0;
    c->das.rest_replan_x_m = c->sim.s.x_m; /* the part's start: the plan is from here */
    return 0;
}

int cab_is_part(const Cab *c)
{
    return c->part_from > 0 || c->part_to < c->sim.m.line->nstations - 1;
}

void cab_free(Cab *c)
{
    if (!c)
        return;
    free(c->rows);
    keep_run_free(&c->kept);
    optimize_report_free(&c->plan);
    cab_debrief_free(c);
    cab_das_free(&c->das);
    trace_codec_advice_free(&c->shown);
    if (c->probe_ok)
        sim_free(&c->probe);
    c->probe_ok = 0;
    sim_free(&c->sim);
    c->rows = NULL;
}

void cab_log(Cab *c, int severity, const char *fmt, ...)
{
    if (c->nlog == CAB_LOG) {
        memmove(&c->log[0], &c->log[1], (CAB_LOG - 1) * sizeof c->log[0]);
        memmove(&c->log_event[0], &c->log_event[1], (CAB_LOG - 1) * sizeof c->log_event[0]);
        c->nlog--;
    }
    c->log_event[c->nlog] = 0;
    CabLogLine *l = &c->log[c->nlog++];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(l->text, sizeof l->text, fmt, ap);
    va_end(ap);
    l->severity = severity;
    l->clock_s = c->sim.origin_depart_s + c->sim.s.t_s;
}

/* ---- the advisory (the ghost, the re-plans, the advice near stops): ui/cab_advisory.c ---- */

void cab_brake_gauges(Cab *c)
{
    double pmax = c->sim.m.stock->brake_max_position;
    double p = c->notch < 0 && pmax > 0 ? fmin(1.0, -c->notch / pmax) : 0;
    double bc = CAB_BC_MAX_BAR * p, bp = CAB_BP_RELEASE_BAR - (CAB_BP_RELEASE_BAR - CAB_BP_FULL_BAR) * p;
    double t = c->sim.s.t_s;
    if (isnan(c->gauge_t_s) || t < c->gauge_t_s) {
        c->bc_bar = bc;
        c->bp_bar = bp;
    } else {
        double k = 1.0 - exp(-(t - c->gauge_t_s) / CAB_BRAKE_TAU_S);
        c->bc_bar += (bc - c->bc_bar) * k;
        c->bp_bar += (bp - c->bp_bar) * k;
    }
    c->gauge_t_s = t;
}

static void take_events(Cab *c)
{
    const Sim *s = &c->sim;
    const Line *l = s->m.line;
    for (; c->seen_events < s->nevents; c->seen_events++) {
        const SimEvent *e = &s->events[c->seen_events];
        const char *name = e->station >= 0 && e->station < l->nstations ? l->stations[e->station].name : "";
        char dw[48];
        switch (e->kind) {
        case EV_OVERSPEED:
            cab_log(c, 2, "OVERSPEED +%.1f km/h at km %.1f", e->value, e->km);
            c->log_event[c->nlog - 1] = c->seen_events + 1;
            break;
        case EV_DECEL: {
            char dw[32];
            report_decel_words(e->value, s->m.opt.decel_alarm_ms2, dw, sizeof dw);
            cab_log(c, 2, "HARSH BRAKING %s m/s2 at km %.1f", dw, e->km);
            break;
        }
        case EV_LATE:
            if (report_is_late(e->value, c->late_grace_s)) { /* the policy's tolerance, not the engine's 0 s */
                report_delay_words(e->value, dw, sizeof dw);
                cab_log(c, 2, "LATE at %s: %s", name, dw);
            }
            break;
        case EV_TIMING:
            if (!report_is_late(e->value, c->late_grace_s)) {
                report_delay_words(e->value, dw, sizeof dw);
                cab_log(c, 1, "%s: %s%s", name, dw, e->value >= 0.5 ? " (on time: within the tolerance)" : "");
            }
            break;
        case EV_STOP: {
            char m[24];
            report_signed(e->value, 0, m, sizeof m);
            cab_log(c, fabs(e->value) > 50 ? 2 : 1, "stopped at %s, %s m", name, m);
            break;
        }
        case EV_MISSED_STOP:
            cab_log(c, 2, "MISSED STOP %s at %.0f km/h", name, e->value);
            break;
        case EV_DEPART:
            cab_log(c, 0, "%s: departure time, take power to leave", name);
            break;
        case EV_STALL:
            cab_log(c, 2, "STALLED on %.1f permille", e->value);
            break;
        }
    }
}

/* An overspeed's log line says the event's worst excess, as the store and the results do. */
static void follow_events(Cab *c)
{
    for (int i = 0; i < c->nlog; i++) {
        int k = c->log_event[i] - 1;
        if (k < 0 || k >= c->sim.nevents || c->sim.events[k].kind != EV_OVERSPEED)
            continue;
        const SimEvent *e = &c->sim.events[k];
        snprintf(c->log[i].text, sizeof c->log[i].text, "OVERSPEED +%.1f km/h at km %.1f", e->value, e->km);
    }
}

/* The engine says the control would not move the train from rest. */
static int at_rest_still(const Cab *c)
{
    return c->pv.status == SIM_NO_MOTION || (c->pv.status == SIM_STALLED && c->pv.x_m <= c->sim.s.x_m);
}

static void preview(Cab *c)
{
    if (!c->pv_ok) {
        sim_preview(&c->sim, c->notch, &c->pv);
        c->pv_ok = 1;
    }
}

/* Fold row r into the last kept row: the same control over one grid step, split by the
 * cab's frames (a part step each): the row a whole step would have, its dt the parts' sum. */
static void merge_row(Cab *c, const SimRow *r)
{
    SimRow *p = &c->rows[c->nrows - 1];
    p->dt_s = r->time_s + r->dt_s - p->time_s;
    p->advice |= r->advice;
    p->excess_kmh = fmax(p->excess_kmh, r->excess_kmh);
    if (p->station < 0 && r->station >= 0) {
        p->station = r->station;
        p->diff_min = r->diff_min;
    }
    if (isnan(p->limit_change_kmh))
        p->limit_change_kmh = r->limit_change_kmh;
}

/* One step with the driver's control: to the next grid point, or to x_stop_m before it (a
 * part of the step: the cab's frame, or where a key changed the control). */
static SimStatus step_to(Cab *c, double x_stop_m)
{
    SimStatus st = sim_step_to(&c->sim, c->notch, x_stop_m);
    const SimRow *r = sim_row(&c->sim); /* filled now: the screen reads c->sim.row */
    c->pv_ok = 0;
    if (st != SIM_NO_MOTION && !(st == SIM_STALLED && r->dt_s <= 0)) {
        if (c->row_open && c->nrows > 0 && c->rows[c->nrows - 1].notch == r->notch && isnan(r->stop_min))
            merge_row(c, r);
        else
            keep_row(c);
        /* the row stays open while the train moves on between grid points with one control */
        double x = c->sim.s.x_m, g = c->sim.m.dx_m;
        c->row_open = st == SIM_MOVED && fabs(x - g * floor(x / g + 0.5)) > 1e-6;
    }
    take_events(c);
    follow_events(c);
    const Sim *s = &c->sim;
    int ns = s->s.next_station;
    if (st == SIM_STOPPED && s->s.stopped_at < 0 && ns < s->m.line->nstations && s->m.line->stations[ns].stop) {
        /* came to rest short of a stop, outside its tolerance: say by how much */
        const LineStation *n = &s->m.line->stations[ns];
        double short_m = n->km * 1000.0 - s->s.x_m;
        if (short_m > s->m.opt.stop_tolerance_m && !(fabs(s->s.x_m - c->short_logged_x_m) < 50.0)) {
            c->short_logged_x_m = s->s.x_m; /* once per place, not at every creep's rest */
            if (short_m <= 2 * CAB_STOP_SHOW_M)
                cab_log(c, 2, "STOPPED SHORT of %s by %.0f m (counts within %.0f m): take power", n->name, short_m,
                        s->m.opt.stop_tolerance_m);
            else /* in open country: no stop to be short of yet */
                cab_log(c, 2, "at rest %.1f km before %s: take power", short_m / 1000.0, n->name);
        }
    }
    const TimingResult *end = &s->timing[c->part_to];
    if (st == SIM_FINISHED || (cab_is_part(c) && end->reached && end->stopped && s->s.at_rest))
        cab_end(c, 0); /* the terminus, or at rest at the part's last stop */
    return st;
}

static SimStatus step(Cab *c) { return step_to(c, INFINITY); }

int cab_held(const Cab *c)
{
    return c->paused || c->hold || c->overlay != CAB_OV_NONE;
}

int cab_stop_ahead(const Cab *c, double *to_go_m, int *station)
{
    const Sim *s = &c->sim;
    int ns = s->s.next_station;
    if (cab_over(c) || ns >= s->m.line->nstations || !s->m.line->stations[ns].stop)
        return 0;
    double d = s->m.line->stations[ns].km * 1000.0 - cab_km(c) * 1000.0;
    if (d > CAB_STOP_SHOW_M || d < -s->m.opt.stop_tolerance_m)
        return 0;
    *to_go_m = d;
    *station = ns;
    return 1;
}

int cab_over(const Cab *c)
{
    return c->phase == CAB_RESULTS || c->sim.s.finished;
}

int cab_advance(Cab *c, double real_dt_s)
{
    if (cab_over(c) || cab_held(c) || !(real_dt_s > 0))
        return 0;
    Sim *s = &c->sim;
    int changed = 0;
    /* owed_s is signed: a part step may take a little more than was owed, paid next frame,
     * so that engine time + owed is real time × compression exactly */
    c->owed_s += real_dt_s * cab_compressions[c->comp_idx];
    for (int n = 0; n < CAB_MAX_STEPS_PER_CALL && !cab_over(c) && c->owed_s > 0; n++) {
        double dl = sim_dwell_left_s(s);
        if (dl > 0) {
            double w = fmin(c->owed_s, dl);
            sim_wait(s, w);
            c->owed_s -= w;
            c->pv_ok = 0;
            changed = 1;
            take_events(c);
            continue;
        }
        preview(c);
        if (at_rest_still(c)) {
            /* at rest and the control does not move the train: the clock runs */
            sim_wait(s, c->owed_s);
            c->owed_s = 0;
            c->pv_ok = 0;
            changed = 1;
            break;
        }
        if (c->owed_s >= c->pv.dt_s) {
            step(c);
            c->owed_s -= s->row.dt_s;
            changed = 1;
            continue;
        }
        /* less than the step is owed: the engine goes as far as the time owed takes it (the
         * distance from the preview's mean acceleration over the step), so what the screen
         * shows is the engine's state now and a key pressed next acts from here */
        double tau = c->owed_s, v0 = s->s.v_ms, a = (c->pv.v_ms - v0) / c->pv.dt_s;
        double d = v0 * tau + 0.5 * a * tau * tau;
        if (!(d > CAB_MIN_PART_M) || s->s.x_m + d > c->pv.x_m - CAB_MIN_PART_M)
            break; /* too short a part: the time stays owed for the next frame */
        double t0 = s->s.t_s;
        step_to(c, s->s.x_m + d);
        c->owed_s -= s->s.t_s - t0;
        changed = 1;
        break;
    }
    return changed;
}

/* The next km after x where the skip stops: a limit change, a profile point, a station. */
static double next_event_km(const Sim *s, double km)
{
    const Line *l = s->m.line;
    double best = l->length_km, eps = 1e-4;
    for (int i = 0; i < l->nlimits; i++)
        if (l->limits[i].km > km + eps && l->limits[i].km < best)
            best = l->limits[i].km;
    for (int i = 0; i < l->nprofile; i++)
        if (l->profile[i].km > km + eps && l->profile[i].km < best)
            best = l->profile[i].km;
    for (int i = 0; i < l->nstations; i++)
        if (l->stations[i].km > km + eps && l->stations[i].km < best)
            best = l->stations[i].km;
    return best;
}

static int advice_count(const Sim *s)
{
    return s->counts[EV_OVERSPEED] + s->counts[EV_DECEL] + s->counts[EV_LATE] + s->counts[EV_MISSED_STOP]
         + s->counts[EV_STALL];
}

/* Whether a train at x_m going v_ms with the brake off would be in BRAKE NOW within
 * CAB_SKIP_WARN_S: the speed above the braking curve that far ahead (at that speed). */
static int brake_soon(const Cab *c, double x_m, double v_ms)
{
    const Sim *s = &c->sim;
    double x = x_m + v_ms * CAB_SKIP_WARN_S;
    double curve = driver_brake_curve_ms(s, x, CAB_BRAKE_RATE_MS2) * 3.6;
    return curve < sim_max_kmh(s, x / 1000.0) - 0.5 && v_ms * 3.6 > curve + 0.5;
}

int cab_skip(Cab *c)
{
    if (cab_over(c))
        return 0;
    Sim *s = &c->sim;
    c->owed_s = 0;
    double dl = sim_dwell_left_s(s);
    if (dl > 0) {
        sim_wait(s, dl);
        c->pv_ok = 0;
        take_events(c);
        snprintf(c->status, sizeof c->status, "skipped the dwell (%.0f s)", dl);
        return 0;
    }
    double target = next_event_km(s, s->s.x_m / 1000.0);
    int adv0 = advice_count(s), n = 0;
    const char *why = "next event";
    const Line *l = s->m.line;
    for (; n < CAB_MAX_STEPS_PER_CALL; n++) {
        preview(c);
        if (at_rest_still(c)) {
            why = n ? "stopped" : "at rest: take power first";
            break;
        }
        /* never past a stop: no step that leaves the next stop's window still moving */
        int ns = s->s.next_station;
        if (ns < l->nstations && l->stations[ns].stop && c->pv.status != SIM_STOPPED
            && c->pv.x_m > l->stations[ns].km * 1000.0 + s->m.opt.stop_tolerance_m - 1e-6) {
            c->paused = 1; /* at any speed-up: the stop is the driver's to brake for */
            snprintf(c->status, sizeof c->status, "%s %.1f km to km %.2f: brake for the stop at %.60s (paused)",
                     n ? "skipped" : "no skip:", n * s->m.dx_m / 1000.0, s->s.x_m / 1000.0, l->stations[ns].name);
            return n;
        }
        /* stop a few seconds before the braking point: BRAKE NOW is the driver's to see coming */
        if (c->notch >= 0 && brake_soon(c, c->pv.x_m, c->pv.v_ms)) {
            double curve = cab_brake_curve_kmh(c);
            c->paused = 1; /* 5 s before the braking point is 0.08 s of wall time at 64x: held */
            if (n == 0 && (brake_soon(c, s->s.x_m, s->s.v_ms) || s->s.v_ms * 3.6 > curve + 0.5)) {
                snprintf(c->status, sizeof c->status,
                         "no skip: braking point within %.0f s, brake now or drive on (paused: Space)", CAB_SKIP_WARN_S);
                return 0;
            }
            why = "braking point ahead; paused: Space drives on";
            break;
        }
        SimStatus st = step(c);
        if (cab_over(c)) {
            why = "end of the line";
            n++;
            break;
        }
        if (advice_count(s) > adv0) {
            why = "advice";
            n++;
            break;
        }
        if (st == SIM_STOPPED || st == SIM_STALLED || s->s.at_rest) {
            why = "stopped";
            n++;
            break;
        }
        if (s->s.x_m / 1000.0 >= target - 1e-6) {
            n++;
            break;
        }
    }
    snprintf(c->status, sizeof c->status, "skipped %.1f km to km %.2f (%s)", n * s->m.dx_m / 1000.0,
             s->s.x_m / 1000.0, why);
    return n;
}

void cab_set_notch(Cab *c, double notch)
{
    double bmax = c->sim.m.stock->brake_max_position;
    if (notch > 0)
        notch = floor(notch + 0.5);
    else
        notch = -floor(-notch * 2 + 0.5) / 2.0;
    if (notch > STOCK_NOTCHES)
        notch = STOCK_NOTCHES;
    if (notch < -bmax)
        notch = -bmax;
    if (notch != c->notch)
        c->pv_ok = 0;
    c->notch = notch;
}

/* What the screen shows is the engine's state: no figure is extrapolated past it. */
double cab_speed_kmh(const Cab *c) { return c->sim.s.v_ms * 3.6; }

double cab_km(const Cab *c) { return c->sim.s.x_m / 1000.0; }

double cab_clock_s(const Cab *c) { return c->sim.origin_depart_s + c->sim.s.t_s; }

int cab_next_station(const Cab *c)
{
    const Sim *s = &c->sim;
    return s->s.next_station < s->m.line->nstations ? s->s.next_station : -1;
}

double cab_brake_curve_kmh(const Cab *c)
{
    return driver_brake_curve_ms(&c->sim, c->sim.s.x_m, CAB_BRAKE_RATE_MS2) * 3.6;
}

int cab_brake_now(const Cab *c)
{
    const Sim *s = &c->sim;
    if (cab_over(c) || s->s.at_rest || c->notch < 0)
        return 0;
    double curve = cab_brake_curve_kmh(c);
    return curve < sim_max_kmh(s, s->s.x_m / 1000.0) - 0.5 && s->s.v_ms * 3.6 > curve + 0.5;
}

void cab_end(Cab *c, int aborted)
{
    if (c->phase == CAB_RESULTS)
        return;
    keep(c, sim_end_row(&c->sim)); /* the last row: where the run ended */
    c->phase = CAB_RESULTS;
    c->overlay = CAB_OV_NONE;
    c->aborted = aborted;
    SimStatus end = c->sim.end_status;
    if (aborted && end == SIM_MOVED)
        end = SIM_NO_MOTION; /* "stopped short" in the report */
    if (!aborted)
        end = SIM_FINISHED;
    sim_end(&c->sim, end);
}

int cab_write_trace(const Cab *c, const char *path, EdError *err)
{
    TraceWriter w;
    if (trace_open(&w, path, err) < 0)
        return -1;
    trace_start(&w, &c->sim);
    for (int i = 0; i < c->nrows; i++)
        trace_format_row(w.fp, &c->sim, &c->rows[i]);
    return trace_close(&w, err);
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
 * c->kept, with the status line that says so.  Returns its outcome (KEEP_NOT_SCORED: err). */
static KeepOutcome record_in_store(Cab *c, EdError *err)
{
    RunTrace tr;
    memset(&tr, 0, sizeof tr);
    for (int i = 0; i < c->nrows; i++)
        trace_codec_row(&tr, &c->sim, &c->rows[i]);
    tr.advice = &c->shown; /* what the advisory showed: the record keeps it */
    RunStatus status = c->aborted ? RUN_ABORTED : record_status_from_sim(&c->sim);
    ScorePlanCtx pc = {.part = cab_is_part(c), .from_station = c->part_from, .to_station = c->part_to};
    KeepJob j = {.sim = &c->sim, .from = c->part_from, .to = c->part_to, .driver = c->driver, .mode = MODE_CAB,
                 .status = status, .trace = &tr, .db_path = c->db_path, .plan_fn = score_plan_optimizer,
                 .plan_ctx = &pc};
    keep_run_free(&c->kept);
    KeepOutcome kept = keep_run(&j, NULL, &c->kept, err);
    trace_codec_free(&tr);
    if (kept == KEEP_NOT_SCORED)
        return kept;
    c->score = c->kept.rec.parts.score;
    c->parts = c->kept.rec.parts;
    if (kept == KEEP_STORED)
        snprintf(c->store_id, sizeof c->store_id, "%s", c->kept.rec.id);
    keep_run_line(c->status, sizeof c->status, &c->kept, text_status_name(c->kept.rec.status)); /* as stored */
    return kept;
}

void cab_record(Cab *c)
{
    if (c->recorded)
        return;
    c->recorded = 1;
    EdError err;
    cab_debrief(c);
    if (c->trace_path) {
        if (cab_write_trace(c, c->trace_path, &err) == 0)
            snprintf(c->saved_path, sizeof c->saved_path, "%.500s", c->trace_path);
    }
    KeepOutcome rc = record_in_store(c, &err);
    if (c->resume_path[0] && (rc == KEEP_STORED || rc == KEEP_PENDING))
        unlink(c->resume_path); /* the saved run it continued is recorded now: once */
    if (rc == KEEP_STORED)
        return;
    if (rc < 0)
        snprintf(c->status, sizeof c->status, "run NOT stored: %.130s", err.msg);
    if (!c->aborted)
        return;
    /* an aborted run not in the store: its trace as well, for the eye */
    char dir[400];
    if (!cab_aborted_dir(dir, sizeof dir)) {
        if (rc < 0)
            snprintf(c->status, sizeof c->status, "aborted run NOT saved: no data directory");
        return;
    }
    char stamp[32];
    time_t now = time(NULL);
    struct tm tm;
    localtime_r(&now, &tm);
    strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    char path[512];
    snprintf(path, sizeof path, "%.380s/aborted-%.60s-%s.csv", dir, c->sim.m.line->id, stamp);
    if (cab_write_trace(c, path, &err) == 0) {
        snprintf(c->saved_path, sizeof c->saved_path, "%.500s", path);
        if (rc < 0)
            snprintf(c->status, sizeof c->status, "aborted run saved to %.130s", path);
    } else if (rc < 0) {
        snprintf(c->status, sizeof c->status, "aborted run NOT saved: %.120s", err.msg);
    }
}
