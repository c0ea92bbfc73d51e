/* cab_run.c — the cab's run: pacing, skip, rows, advice log (ui/cab_run.h).  No curses. */
#include "cab_run.h"

#include "../src/driver.h"
#include "../src/optimize.h"
#include "../src/report.h"
#include "../src/trace.h"
#include "../scores/score.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const int cab_compressions[CAB_NCOMP] = {1, 2, 4, 8, 16, 32, 64};

/* More steps than these in one call is a bug (or a stall loop): stop and redraw. */
#define CAB_MAX_STEPS_PER_CALL 100000
/* The skip stops this long (s, at the speed then) before a braking point. */
#define CAB_SKIP_WARN_S 5.0
/* The shortest part of a step the cab takes for a frame, m. */
#define CAB_MIN_PART_M 1e-3

static void keep(CabRun *r, const SimRow *row)
{
    if (r->nrows == r->caprows) {
        /* the array is sized for the route; stops and creeping add rows: grow rarely */
        int cap = r->caprows * 2;
        SimRow *nr = realloc(r->rows, (size_t)cap * sizeof *nr);
        if (!nr) {
            r->rows_dropped++;
            return;
        }
        r->rows = nr;
        r->caprows = cap;
    }
    r->rows[r->nrows++] = *row;
}

/* The row of the step just taken (its start state and the step). */
static void keep_row(CabRun *r) { keep(r, sim_row(&r->sim)); }

int cab_run_init(CabRun *r, const RunSetup *rs, EdError *err)
{
    memset(r, 0, sizeof *r);
    if (sim_init(&r->sim, &rs->line, &rs->stock, &rs->opt, err) < 0)
        return -1;
    r->caprows = (int)(r->sim.m.length_m / r->sim.m.dx_m) + 4 * rs->line.nstations + 256;
    r->rows = malloc((size_t)r->caprows * sizeof *r->rows);
    if (!r->rows) {
        sim_free(&r->sim);
        return ed_fail(err, "", 0, "out of memory");
    }
    r->comp_idx = 3; /* 8×: Salvador Zuriaga 2016 drives 6–8 × faster than real time */
    r->seen_events = r->sim.nevents;
    ScorePolicy pol; /* the policy the run is scored with ($ECODRIVE_POLICY, …), else the defaults */
    EdError perr;
    if (score_policy_find(&pol, NULL, &perr) < 0)
        score_policy_default(&pol);
    r->late_grace_s = pol.score_late_grace_s;
    r->part_from = 0;
    r->part_to = rs->line.nstations - 1;
    r->short_logged_x_m = NAN;
    return 0;
}

void cab_run_free(CabRun *r)
{
    free(r->rows);
    r->rows = NULL;
    sim_free(&r->sim);
}

int cab_run_set_part(CabRun *r, int from, int to)
{
    const Line *l = r->sim.m.line;
    if (from < 0 || to >= l->nstations || from >= to || !l->stations[from].stop || !l->stations[to].stop)
        return -1;
    if (from > 0 && optimize_start_at(&r->sim, from) < 0)
        return -1;
    r->part_from = from;
    r->part_to = to;
    r->seen_events = r->sim.nevents;
    r->pv_ok = 0;
    return 0;
}

int cab_is_part(const CabRun *r)
{
    return r->part_from > 0 || r->part_to < r->sim.m.line->nstations - 1;
}

void cab_log(CabRun *r, int severity, const char *fmt, ...)
{
    if (r->nlog == CAB_LOG) {
        memmove(&r->log[0], &r->log[1], (CAB_LOG - 1) * sizeof r->log[0]);
        memmove(&r->log_event[0], &r->log_event[1], (CAB_LOG - 1) * sizeof r->log_event[0]);
        r->nlog--;
    }
    r->log_event[r->nlog] = 0;
    CabLogLine *l = &r->log[r->nlog++];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(l->text, sizeof l->text, fmt, ap);
    va_end(ap);
    l->severity = severity;
    l->clock_s = r->sim.origin_depart_s + r->sim.s.t_s;
}

static void take_events(CabRun *r)
{
    const Sim *s = &r->sim;
    const Line *l = s->m.line;
    for (; r->seen_events < s->nevents; r->seen_events++) {
        const SimEvent *e = &s->events[r->seen_events];
        const char *name = e->station >= 0 && e->station < l->nstations ? l->stations[e->station].name : "";
        char dw[48];
        switch (e->kind) {
        case EV_OVERSPEED:
            cab_log(r, 2, "OVERSPEED +%.1f km/h at km %.1f", e->value, e->km);
            r->log_event[r->nlog - 1] = r->seen_events + 1;
            break;
        case EV_DECEL: {
            char dw[32];
            report_decel_words(e->value, s->m.opt.decel_alarm_ms2, dw, sizeof dw);
            cab_log(r, 2, "HARSH BRAKING %s m/s2 at km %.1f", dw, e->km);
            break;
        }
        case EV_LATE:
            if (report_is_late(e->value, r->late_grace_s)) { /* the policy's tolerance, not the engine's 0 s */
                report_delay_words(e->value, dw, sizeof dw);
                cab_log(r, 2, "LATE at %s: %s", name, dw);
            }
            break;
        case EV_TIMING:
            if (!report_is_late(e->value, r->late_grace_s)) {
                report_delay_words(e->value, dw, sizeof dw);
                cab_log(r, 1, "%s: %s%s", name, dw, e->value >= 0.5 ? " (on time: within the tolerance)" : "");
            }
            break;
        case EV_STOP: {
            char m[24];
            report_signed(e->value, 0, m, sizeof m);
            cab_log(r, fabs(e->value) > 50 ? 2 : 1, "stopped at %s, %s m", name, m);
            break;
        }
        case EV_MISSED_STOP:
            cab_log(r, 2, "MISSED STOP %s at %.0f km/h", name, e->value);
            break;
        case EV_DEPART:
            cab_log(r, 0, "%s: departure time, take power to leave", name);
            break;
        case EV_STALL:
            cab_log(r, 2, "STALLED on %.1f permille", e->value);
            break;
        }
    }
}

/* An overspeed's log line says the event's worst excess, as the store and the results do. */
static void follow_events(CabRun *r)
{
    for (int i = 0; i < r->nlog; i++) {
        int k = r->log_event[i] - 1;
        if (k < 0 || k >= r->sim.nevents || r->sim.events[k].kind != EV_OVERSPEED)
            continue;
        const SimEvent *e = &r->sim.events[k];
        snprintf(r->log[i].text, sizeof r->log[i].text, "OVERSPEED +%.1f km/h at km %.1f", e->value, e->km);
    }
}

/* The engine says the control would not move the train from rest. */
static int at_rest_still(const CabRun *r)
{
    return r->pv.status == SIM_NO_MOTION || (r->pv.status == SIM_STALLED && r->pv.x_m <= r->sim.s.x_m);
}

static void preview(CabRun *r)
{
    if (!r->pv_ok) {
        sim_preview(&r->sim, r->notch, &r->pv);
        r->pv_ok = 1;
    }
}

/* Fold row nr into the last kept row: the same control over one grid step, split by the
 * cab's frames (a part step each): the row a whole step would have, its dt the parts' sum. */
static void merge_row(CabRun *r, const SimRow *nr)
{
    SimRow *p = &r->rows[r->nrows - 1];
    p->dt_s = nr->time_s + nr->dt_s - p->time_s;
    p->advice |= nr->advice;
    p->excess_kmh = fmax(p->excess_kmh, nr->excess_kmh);
    if (p->station < 0 && nr->station >= 0) {
        p->station = nr->station;
        p->diff_min = nr->diff_min;
    }
    if (isnan(p->limit_change_kmh))
        p->limit_change_kmh = nr->limit_change_kmh;
}

/* One step with the driver's control: to the next grid point, or to x_stop_m before it (a
 * part of the step: the cab's frame, or where a key changed the control). */
static SimStatus step_to(CabRun *r, double x_stop_m)
{
    SimStatus st = sim_step_to(&r->sim, r->notch, x_stop_m);
    const SimRow *nr = sim_row(&r->sim); /* filled now: the screen reads r->sim.row */
    r->pv_ok = 0;
    if (st != SIM_NO_MOTION && !(st == SIM_STALLED && nr->dt_s <= 0)) {
        if (r->row_open && r->nrows > 0 && r->rows[r->nrows - 1].notch == nr->notch && isnan(nr->stop_min))
            merge_row(r, nr);
        else
            keep_row(r);
        /* the row stays open while the train moves on between grid points with one control */
        double x = r->sim.s.x_m, g = r->sim.m.dx_m;
        r->row_open = st == SIM_MOVED && fabs(x - g * floor(x / g + 0.5)) > 1e-6;
    }
    take_events(r);
    follow_events(r);
    const Sim *s = &r->sim;
    int ns = s->s.next_station;
    if (st == SIM_STOPPED && s->s.stopped_at < 0 && ns < s->m.line->nstations && s->m.line->stations[ns].stop) {
        /* came to rest short of a stop, outside its tolerance: say by how much */
        const LineStation *n = &s->m.line->stations[ns];
        double short_m = n->km * 1000.0 - s->s.x_m;
        if (short_m > s->m.opt.stop_tolerance_m && !(fabs(s->s.x_m - r->short_logged_x_m) < 50.0)) {
            r->short_logged_x_m = s->s.x_m; /* once per place, not at every creep's rest */
            if (short_m <= 2 * CAB_STOP_SHOW_M)
                cab_log(r, 2, "STOPPED SHORT of %s by %.0f m (counts within %.0f m): take power", n->name, short_m,
                        s->m.opt.stop_tolerance_m);
            else /* in open country: no stop to be short of yet */
                cab_log(r, 2, "at rest %.1f km before %s: take power", short_m / 1000.0, n->name);
        }
    }
    const TimingResult *end = &s->timing[r->part_to];
    if (st == SIM_FINISHED || (cab_is_part(r) && end->reached && end->stopped && s->s.at_rest))
        cab_run_end(r, 0); /* the terminus, or at rest at the part's last stop */
    return st;
}

static SimStatus step(CabRun *r) { return step_to(r, INFINITY); }

int cab_run_held(const CabRun *r)
{
    return r->paused || r->hold;
}

int cab_stop_ahead(const CabRun *r, double *to_go_m, int *station)
{
    const Sim *s = &r->sim;
    int ns = s->s.next_station;
    if (cab_over(r) || ns >= s->m.line->nstations || !s->m.line->stations[ns].stop)
        return 0;
    double d = s->m.line->stations[ns].km * 1000.0 - cab_km(r) * 1000.0;
    if (d > CAB_STOP_SHOW_M || d < -s->m.opt.stop_tolerance_m)
        return 0;
    *to_go_m = d;
    *station = ns;
    return 1;
}

int cab_over(const CabRun *r)
{
    return r->phase == CAB_RESULTS || r->sim.s.finished;
}

int cab_run_advance(CabRun *r, double real_dt_s)
{
    if (cab_over(r) || cab_run_held(r) || !(real_dt_s > 0))
        return 0;
    Sim *s = &r->sim;
    int changed = 0;
    /* owed_s is signed: a part step may take a little more than was owed, paid next frame,
     * so that engine time + owed is real time × compression exactly */
    r->owed_s += real_dt_s * cab_compressions[r->comp_idx];
    for (int n = 0; n < CAB_MAX_STEPS_PER_CALL && !cab_over(r) && r->owed_s > 0; n++) {
        double dl = sim_dwell_left_s(s);
        if (dl > 0) {
            double w = fmin(r->owed_s, dl);
            sim_wait(s, w);
            r->owed_s -= w;
            r->pv_ok = 0;
            changed = 1;
            take_events(r);
            continue;
        }
        preview(r);
        if (at_rest_still(r)) {
            /* at rest and the control does not move the train: the clock runs */
            sim_wait(s, r->owed_s);
            r->owed_s = 0;
            r->pv_ok = 0;
            changed = 1;
            break;
        }
        if (r->owed_s >= r->pv.dt_s) {
            step(r);
            r->owed_s -= s->row.dt_s;
            changed = 1;
            continue;
        }
        /* less than the step is owed: the engine goes as far as the time owed takes it (the
         * distance from the preview's mean acceleration over the step), so what the screen
         * shows is the engine's state now and a key pressed next acts from here */
        double tau = r->owed_s, v0 = s->s.v_ms, a = (r->pv.v_ms - v0) / r->pv.dt_s;
        double d = v0 * tau + 0.5 * a * tau * tau;
        if (!(d > CAB_MIN_PART_M) || s->s.x_m + d > r->pv.x_m - CAB_MIN_PART_M)
            break; /* too short a part: the time stays owed for the next frame */
        double t0 = s->s.t_s;
        step_to(r, s->s.x_m + d);
        r->owed_s -= s->s.t_s - t0;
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
static int brake_soon(const CabRun *r, double x_m, double v_ms)
{
    const Sim *s = &r->sim;
    double x = x_m + v_ms * CAB_SKIP_WARN_S;
    double curve = driver_brake_curve_ms(s, x, CAB_BRAKE_RATE_MS2) * 3.6;
    return curve < sim_max_kmh(s, x / 1000.0) - 0.5 && v_ms * 3.6 > curve + 0.5;
}

int cab_run_skip(CabRun *r, char *say, size_t say_n)
{
    if (cab_over(r))
        return 0;
    Sim *s = &r->sim;
    r->owed_s = 0;
    double dl = sim_dwell_left_s(s);
    if (dl > 0) {
        sim_wait(s, dl);
        r->pv_ok = 0;
        take_events(r);
        snprintf(say, say_n, "skipped the dwell (%.0f s)", dl);
        return 0;
    }
    double target = next_event_km(s, s->s.x_m / 1000.0);
    int adv0 = advice_count(s), n = 0;
    const char *why = "next event";
    const Line *l = s->m.line;
    for (; n < CAB_MAX_STEPS_PER_CALL; n++) {
        preview(r);
        if (at_rest_still(r)) {
            why = n ? "stopped" : "at rest: take power first";
            break;
        }
        /* never past a stop: no step that leaves the next stop's window still moving */
        int ns = s->s.next_station;
        if (ns < l->nstations && l->stations[ns].stop && r->pv.status != SIM_STOPPED
            && r->pv.x_m > l->stations[ns].km * 1000.0 + s->m.opt.stop_tolerance_m - 1e-6) {
            r->paused = 1; /* at any speed-up: the stop is the driver's to brake for */
            snprintf(say, say_n, "%s %.1f km to km %.2f: brake for the stop at %.60s (paused)",
                     n ? "skipped" : "no skip:", n * s->m.dx_m / 1000.0, s->s.x_m / 1000.0, l->stations[ns].name);
            return n;
        }
        /* stop a few seconds before the braking point: BRAKE NOW is the driver's to see coming */
        if (r->notch >= 0 && brake_soon(r, r->pv.x_m, r->pv.v_ms)) {
            double curve = cab_brake_curve_kmh(r);
            r->paused = 1; /* 5 s before the braking point is 0.08 s of wall time at 64x: held */
            if (n == 0 && (brake_soon(r, s->s.x_m, s->s.v_ms) || s->s.v_ms * 3.6 > curve + 0.5)) {
                snprintf(say, say_n,
                         "no skip: braking point within %.0f s, brake now or drive on (paused: Space)", CAB_SKIP_WARN_S);
                return 0;
            }
            why = "braking point ahead; paused: Space drives on";
            break;
        }
        SimStatus st = step(r);
        if (cab_over(r)) {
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
    snprintf(say, say_n, "skipped %.1f km to km %.2f (%s)", n * s->m.dx_m / 1000.0,
             s->s.x_m / 1000.0, why);
    return n;
}

void cab_set_notch(CabRun *r, double notch)
{
    double bmax = r->sim.m.stock->brake_max_position;
    if (notch > 0)
        notch = floor(notch + 0.5);
    else
        notch = -floor(-notch * 2 + 0.5) / 2.0;
    if (notch > STOCK_NOTCHES)
        notch = STOCK_NOTCHES;
    if (notch < -bmax)
        notch = -bmax;
    if (notch != r->notch)
        r->pv_ok = 0;
    r->notch = notch;
}

void cab_set_paused(CabRun *r, int paused) { r->paused = paused != 0; }

void cab_set_hold(CabRun *r, int bits, int on) { r->hold = on ? r->hold | bits : r->hold & ~bits; }

void cab_set_compression(CabRun *r, int comp_idx)
{
    r->comp_idx = comp_idx < 0 ? 0 : comp_idx >= CAB_NCOMP ? CAB_NCOMP - 1 : comp_idx;
}

double cab_settable(const CabRun *r, double notch)
{
    double bmax = r->sim.m.stock->brake_max_position;
    if (notch > 0)
        notch = fmin(STOCK_NOTCHES, floor(notch + 0.5));
    else if (notch < 0)
        notch = fmax(-bmax, -floor(-notch * 2 + 0.5) / 2.0);
    return notch == 0 ? 0 : notch; /* no −0 */
}

/* What the screen shows is the engine's state: no figure is extrapolated past it. */
double cab_speed_kmh(const CabRun *r) { return r->sim.s.v_ms * 3.6; }

double cab_km(const CabRun *r) { return r->sim.s.x_m / 1000.0; }

double cab_clock_s(const CabRun *r) { return r->sim.origin_depart_s + r->sim.s.t_s; }

int cab_next_station(const CabRun *r)
{
    const Sim *s = &r->sim;
    return s->s.next_station < s->m.line->nstations ? s->s.next_station : -1;
}

double cab_brake_curve_kmh(const CabRun *r)
{
    return driver_brake_curve_ms(&r->sim, r->sim.s.x_m, CAB_BRAKE_RATE_MS2) * 3.6;
}

int cab_brake_now(const CabRun *r)
{
    const Sim *s = &r->sim;
    if (cab_over(r) || s->s.at_rest || r->notch < 0)
        return 0;
    double curve = cab_brake_curve_kmh(r);
    return curve < sim_max_kmh(s, s->s.x_m / 1000.0) - 0.5 && s->s.v_ms * 3.6 > curve + 0.5;
}

void cab_run_end(CabRun *r, int aborted)
{
    if (r->phase == CAB_RESULTS)
        return;
    keep(r, sim_end_row(&r->sim)); /* the last row: where the run ended */
    r->phase = CAB_RESULTS;
    r->aborted = aborted;
    SimStatus end = r->sim.end_status;
    if (aborted && end == SIM_MOVED)
        end = SIM_NO_MOTION; /* "stopped short" in the report */
    if (!aborted)
        end = SIM_FINISHED;
    sim_end(&r->sim, end);
}

int cab_write_trace(const CabRun *r, const char *path, EdError *err)
{
    TraceWriter w;
    if (trace_open(&w, path, err) < 0)
        return -1;
    trace_start(&w, &r->sim);
    for (int i = 0; i < r->nrows; i++)
        trace_format_row(w.fp, &r->sim, &r->rows[i]);
    return trace_close(&w, err);
}

int cab_run_load_state(CabRun *r, FILE *fp, char *why, size_t n)
{
    r->pv_ok = 0;
    return sim_load_state(&r->sim, fp, why, n);
}

int cab_run_take_saved(CabRun *r, const CabRun *saved)
{
    if (saved->nrows > r->caprows) {
        SimRow *rows = realloc(r->rows, (size_t)saved->nrows * sizeof *rows);
        if (!rows)
            return -1;
        r->rows = rows;
        r->caprows = saved->nrows;
    }
    if (saved->nrows > 0)
        memcpy(r->rows, saved->rows, (size_t)saved->nrows * sizeof *r->rows);
    memcpy(r->log, saved->log, (size_t)saved->nlog * sizeof *r->log);
#define TAKE(f) r->f = saved->f;
    CAB_RUN_SAVED(TAKE)
#undef TAKE
    for (int i = 0; i < r->nlog; i++)
        r->log[i].text[CAB_MSG - 1] = 0;
    r->pv_ok = 0;
    return 0;
}
