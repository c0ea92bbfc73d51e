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
    c->replan_t_s = -INFINITY;
    c->off_since_s = NAN;
    c->part_from = 0;
    c->part_to = rs->line.nstations - 1;
    c->replan_delay_s = NAN;
    c->replan_stop = -1;
    c->rest_replan_x_m = c->sim.s.x_m; /* at rest at the start: the plan is from here */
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
    c->rest_replan_x_m = c->sim.s.x_m;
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
    optimize_report_free(&c->live);
    optimize_replanner_free(c->replanner);
    c->replanner = NULL;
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

/* ---- the ghost: the optimizer's plan, read through its API ---- */

int cab_ghost_plan(Cab *c, const RunSetup *rs)
{
    optimize_report_free(&c->plan);
    c->ghost_ok = c->ghost_on = 0;
    OptimizeOptions oo;
    optimize_options_default(&oo);
    oo.from_station = c->part_from;
    oo.to_station = c->part_to;
    Script sc;
    EdError err;
    if (optimize_plan(&rs->line, &rs->stock, &rs->opt, &oo, &sc, &c->plan, &err) < 0) {
        optimize_report_free(&c->plan);
        snprintf(c->ghost_why, sizeof c->ghost_why, "the optimizer failed (%.60s)", err.msg);
        cab_log(c, 2, "no ghost: %s", c->ghost_why);
        return -1;
    }
    script_free(&sc);
    char fault[160];
    if (c->plan.npts < 2 || optimize_plan_fault(&c->plan, &rs->line, &rs->opt, fault, sizeof fault)) {
        /* a plan that misses a stop, is late or goes over a limit is no ghost to follow */
        if (c->plan.finished && isfinite(c->plan.worst_delay_s) && c->plan.worst_delay_s > 0)
            snprintf(c->ghost_why, sizeof c->ghost_why, "the plan cannot keep the timetable (%+.0f s)",
                     c->plan.worst_delay_s);
        else if (c->plan.npts >= 2)
            snprintf(c->ghost_why, sizeof c->ghost_why, "the plan %.80s", fault);
        else
            snprintf(c->ghost_why, sizeof c->ghost_why, "the plan does not reach the terminus");
        optimize_report_free(&c->plan);
        cab_log(c, 2, "no ghost: %s", c->ghost_why);
        return -1;
    }
    c->ghost_ok = c->ghost_on = 1;
    c->ghost_why[0] = 0;
    cab_log(c, 0, "ghost: fuel-minimal plan, %.1f l, on time, computed in %.2f s", c->plan.fuel_l,
            c->plan.elapsed_s);
    /* the re-planner for the advisory: the same model, a coarser speed grid (bounded time) */
    oo.dv_kmh = CAB_REPLAN_DV_KMH;
    oo.margin_pct = CAB_REPLAN_MARGIN_PCT;
    optimize_replanner_free(c->replanner);
    c->replanner = optimize_replanner_new(&rs->line, &rs->stock, &rs->opt, &oo, &err);
    if (!c->replanner)
        cab_log(c, 2, "no re-plans: %.100s", err.msg);
    return 0;
}

#define GHOST_EPS_KM 1e-6

/* First index k with pts[k].km > km (after = 1) or >= km (after = 0), npts when none. */
static int plan_index(const OptimizeReport *r, double km, int after)
{
    int lo = 0, hi = r->npts; /* the answer is in [lo, hi] */
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        int past = after ? r->pts[mid].km > km + GHOST_EPS_KM : r->pts[mid].km >= km - GHOST_EPS_KM;
        if (past)
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

/* When the plan is at km: from the first time it gets there to the last (a dwell), and its
 * speed on the first pass; returns 0, or -1 when the plan ends before km. */
static int plan_at_km(const OptimizeReport *r, double km, double *t_first, double *t_last, double *v_kmh)
{
    const OptimizePoint *p = r->pts;
    int n = r->npts;
    int k = plan_index(r, km, 1), j = plan_index(r, km, 0);
    if (j >= n) {
        *t_first = p[n - 1].time_s;
        *v_kmh = p[n - 1].speed_kmh;
    } else if (j == 0 || !(p[j].km > p[j - 1].km)) {
        *t_first = p[j].time_s;
        *v_kmh = p[j].speed_kmh;
    } else {
        double f = fmax(0, fmin(1, (km - p[j - 1].km) / (p[j].km - p[j - 1].km)));
        *t_first = p[j - 1].time_s + f * (p[j].time_s - p[j - 1].time_s);
        /* v² linear in distance over a step (its force nearly constant), not v */
        double a = p[j - 1].speed_kmh, b = p[j].speed_kmh;
        *v_kmh = sqrt(fmax(0, a * a + f * (b * b - a * a)));
    }
    *t_last = k > 0 && fabs(p[k - 1].km - km) <= GHOST_EPS_KM ? p[k - 1].time_s : *t_first;
    return j >= n && p[n - 1].km < km - GHOST_EPS_KM ? -1 : 0;
}

/* When the plan reaches station st (s since the origin's departure): a stop where it comes
 * to rest within the stop tolerance of it (short of it, as the plan stops), a timing point
 * where it passes its km; NAN when it does not. */
static double plan_arrival(const OptimizeReport *r, const Sim *s, int st)
{
    if (st < 0)
        return NAN;
    const LineStation *n = &s->m.line->stations[st];
    if (!n->stop) {
        double t_first, t_last, v;
        return plan_at_km(r, n->km, &t_first, &t_last, &v) == 0 ? t_first : NAN;
    }
    for (int k = plan_index(r, n->km - s->m.opt.stop_tolerance_m / 1000.0, 0); k < r->npts; k++) {
        if (r->pts[k].km > n->km + s->m.opt.stop_tolerance_m / 1000.0)
            break;
        if (r->pts[k].speed_kmh <= 0)
            return r->pts[k].time_s;
    }
    return NAN;
}

const OptimizeReport *cab_ghost_report(const Cab *c)
{
    return c->live.npts > 0 ? &c->live : &c->plan;
}

int cab_ghost(const Cab *c, CabGhost *g)
{
    const OptimizeReport *r = cab_ghost_report(c);
    double t = cab_clock_s(c) - c->sim.origin_depart_s, km = cab_km(c);
    if (!c->ghost_ok || optimize_ghost_at(r, t, &g->at) < 0)
        return -1;
    const OptimizePoint *p = r->pts;
    int n = r->npts;
    g->ahead_m = (km - g->at.km) * 1000.0;
    /* the control over the plan's step from here: the first row past km */
    int k = plan_index(r, km, 1);
    g->here_notch = p[k < n ? k : n - 1].notch;
    double t_first, t_last;
    plan_at_km(r, km, &t_first, &t_last, &g->target_kmh);
    g->ahead_s = t < t_first ? t_first - t : t > t_last ? t_last - t : 0;
    g->coast_km = optimize_coast_from_km(r, km);
    /* the arrival following the plan from here: its time from the driver's km (the clock's
     * moment of it while the plan stands here too) to the station's */
    g->next_st = cab_next_station(c);
    g->eta_clock_s = NAN;
    double s_first = plan_arrival(r, &c->sim, g->next_st);
    if (!isnan(s_first)) {
        double from = fmax(t_first, fmin(t, t_last));
        g->eta_clock_s = cab_clock_s(c) + fmax(0, s_first - from);
    }
    return 0;
}

int cab_replan_due(Cab *c)
{
    const Sim *s = &c->sim;
    CabGhost g;
    double d;
    int st;
    /* at rest somewhere new (at, short of or past a platform, early or late): re-plan from here
     * once, so that the departure is cued from the train's own state */
    if (c->replanner && c->ghost_on && !cab_over(c) && !cab_held(c) && s->s.at_rest
        && !(fabs(s->s.x_m - c->rest_replan_x_m) < 0.5) && s->s.next_station < s->m.line->nstations) {
        c->off_since_s = NAN;
        return 1;
    }
    if (!c->replanner || !c->ghost_on || cab_over(c) || cab_held(c) || s->s.v_ms < 1.0 || sim_dwell_left_s(s) > 0
        || cab_stop_ahead(c, &d, &st) || cab_ghost(c, &g) < 0) {
        c->off_since_s = NAN;
        return 0;
    }
    int off = fabs(cab_speed_kmh(c) - g.target_kmh) > CAB_REPLAN_BAND_KMH || fabs(g.ahead_s) > CAB_REPLAN_LAG_S;
    if (!off) {
        c->off_since_s = NAN;
        return 0;
    }
    if (isnan(c->off_since_s))
        c->off_since_s = s->s.t_s;
    return s->s.t_s - c->off_since_s >= CAB_REPLAN_HOLD_S && s->s.t_s - c->replan_t_s >= CAB_REPLAN_EVERY_S;
}

int cab_replan(Cab *c)
{
    const Sim *s = &c->sim;
    const Line *l = s->m.line;
    OptimizeReport r;
    EdError err;
    int at_rest = s->s.at_rest;
    c->replan_t_s = s->s.t_s;
    c->off_since_s = NAN;
    if (at_rest)
        c->rest_replan_x_m = s->s.x_m;
    if (!c->replanner || optimize_replan(c->replanner, s, &r, &err) < 0) {
        cab_log(c, 2, "no re-plan from km %.2f: %.100s", cab_km(c), c->replanner ? err.msg : "no re-planner");
        return -1;
    }
    int st = line_next_stop(l, s->s.next_station);
    char clk[16];
    line_format_time(s->origin_depart_s + r.time_s, clk, sizeof clk);
    /* an outlier: a re-plan on the move that disagrees with the last prediction for the same stop
     * (the last re-plan's, else the ghost's) by more than the lag that triggers a re-plan is not
     * taken at once; the same answer a second time is (the train's state said so twice) */
    if (!at_rest) {
        double ref = c->replan_stop == st ? c->replan_delay_s : NAN;
        CabGhost g;
        if (isnan(ref) && cab_ghost(c, &g) == 0 && g.next_st >= 0 && isfinite(g.eta_clock_s)
            && line_next_stop(l, g.next_st) == st) {
            const LineStation *n = &l->stations[st];
            ref = g.eta_clock_s - (n->has_arrive ? n->arrive_s : n->depart_s);
        }
        if (isfinite(ref) && fabs(r.delay_s - ref) > CAB_REPLAN_LAG_S
            && !(c->refused > 0 && fabs(r.delay_s - c->refused_delay_s) <= CAB_REPLAN_LAG_S)) {
            c->refused++;
            c->refused_delay_s = r.delay_s;
            char a[24], b[24];
            report_signed(r.delay_s, 0, a, sizeof a);
            report_signed(ref, 0, b, sizeof b);
            cab_log(c, 0, "re-plan refused: %s %s (%s s) against %s s before: checked again in %.0f s",
                    l->stations[st].name, clk, a, b, CAB_REPLAN_HOLD_S);
            c->replan_t_s = s->s.t_s - CAB_REPLAN_EVERY_S + CAB_REPLAN_HOLD_S;
            optimize_report_free(&r);
            return -1;
        }
    }
    c->refused = 0;
    /* the re-plan to the next stop, then the plan from its first point after the arrival there */
    const OptimizeReport *b = &c->plan;
    const OptimizePoint *end = &r.pts[r.npts - 1];
    int k = 0;
    while (k < b->npts && !(b->pts[k].time_s > end->time_s + 1e-6 && b->pts[k].km >= end->km - 0.05))
        k++;
    OptimizePoint *pts = realloc(r.pts, (size_t)(r.npts + b->npts - k) * sizeof *pts);
    if (!pts) {
        optimize_report_free(&r);
        cab_log(c, 2, "no re-plan: out of memory");
        return -1;
    }
    memcpy(pts + r.npts, b->pts + k, (size_t)(b->npts - k) * sizeof *pts);
    r.pts = pts;
    r.npts += b->npts - k;
    optimize_report_free(&c->live);
    c->live = r;
    c->replans++;
    c->replan_ms = r.elapsed_s * 1000.0;
    c->replan_ms_max = fmax(c->replan_ms_max, c->replan_ms);
    c->replan_delay_s = c->live.delay_s;
    c->replan_stop = st;
    char dl[24];
    report_signed(c->live.delay_s, 0, dl, sizeof dl);
    cab_log(c, c->live.worst_delay_s > c->late_grace_s ? 2 : 0, "RE-PLAN %d from km %.2f at %.0f km/h: %s %s (%s s), %.0f ms",
            c->replans, cab_km(c), cab_speed_kmh(c), l->stations[st].name, clk, dl, c->replan_ms);
    return 0;
}

/* ---- the advisory near stops: brake to the platform, hold, depart ---- */

double cab_settable(const Cab *c, double notch)
{
    double bmax = c->sim.m.stock->brake_max_position;
    if (notch > 0)
        notch = fmin(STOCK_NOTCHES, floor(notch + 0.5));
    else if (notch < 0)
        notch = fmax(-bmax, -floor(-notch * 2 + 0.5) / 2.0);
    return notch == 0 ? 0 : notch; /* no −0 */
}

double cab_rest_with(Cab *c, double p, double stop_m, int *alarm)
{
    *alarm = 0;
    if (!c->probe_ok)
        return NAN;
    Sim *w = &c->probe;
    sim_copy(w, &c->sim);
    int dec0 = w->counts[EV_DECEL], os0 = w->counts[EV_OVERSPEED];
    for (int i = 0; i < 4000; i++) {
        SimStatus st = sim_step(w, -p);
        if (st == SIM_FINISHED && w->s.v_ms > 0)
            return INFINITY; /* ran off the end of the line */
        if (st != SIM_MOVED)
            break;
        if (w->s.x_m > stop_m + 2 * CAB_STOP_SHOW_M)
            return INFINITY;
    }
    *alarm = (w->counts[EV_DECEL] > dec0 ? 1 : 0) | (w->counts[EV_OVERSPEED] > os0 ? 2 : 0);
    return w->s.x_m - stop_m;
}

/* A driver's reaction in simulated seconds: CAB_STOP_REACT_S, or a few frames of wall time at
 * a high speed-up (0.05 s of wall time is 3.2 s at 64×). */
static double cab_react_s(const Cab *c)
{
    return fmax(CAB_STOP_REACT_S, 0.05 * cab_compressions[c->comp_idx]);
}

/* The first positive control of the plan r from km on (the departure's), 0 when none. */
static double plan_next_power(const OptimizeReport *r, double km)
{
    for (int k = plan_index(r, km, 1); k < r->npts; k++) {
        if (r->pts[k].notch > 0)
            return r->pts[k].notch;
        if (r->pts[k].notch < 0)
            break;
    }
    return 0;
}

void cab_advise(Cab *c)
{
    CabAdvice *a = &c->adv;
    memset(a, 0, sizeof *a);
    a->kind = CAB_ADV_NONE;
    a->rest_m = a->depart_clock_s = NAN;
    a->station = -1;
    CabGhost g;
    if (!c->ghost_on || cab_over(c) || cab_ghost(c, &g) < 0)
        return;
    const Sim *s = &c->sim;
    const Line *l = s->m.line;
    const OptimizeReport *r = cab_ghost_report(c);
    a->kind = CAB_ADV_PLAN;
    a->notch = cab_settable(c, g.here_notch);
    /* a brake the plan starts within a driver's reaction ahead is asked for now (a limit's
     * braking point: set late, the train would be over the limit when the plan is not) */
    if (!s->s.at_rest && r->npts > 0) {
        int k = plan_index(r, cab_km(c) + s->s.v_ms * cab_react_s(c) / 1000.0, 1);
        double ahead = r->pts[k < r->npts ? k : r->npts - 1].notch;
        if (ahead < 0 && ahead < a->notch)
            a->notch = cab_settable(c, ahead);
    }
    a->lo_kmh = fmax(0, g.target_kmh - CAB_BAND_KMH);
    a->hi_kmh = g.target_kmh + CAB_BAND_KMH;
    if (s->s.at_rest) {
        double dl = sim_dwell_left_s(s);
        if (dl > 0) {
            a->kind = CAB_ADV_HOLD;
            a->notch = c->notch > 0 ? 0 : c->notch;
            a->lo_kmh = a->hi_kmh = 0;
            a->depart_clock_s = cab_clock_s(c) + dl;
            a->station = s->s.dwell_station;
            return;
        }
        /* the departure time has come (or the train stands short of its stop): the control the
         * re-plan from here leaves with */
        a->kind = CAB_ADV_DEPART;
        double p = g.here_notch > 0 ? g.here_notch : plan_next_power(r, cab_km(c));
        a->notch = cab_settable(c, p > 0 ? p : STOCK_NOTCHES / 2);
        c->stop_engaged = -1;
        return;
    }
    int ns = s->s.next_station;
    if (ns >= l->nstations || !l->stations[ns].stop) {
        c->stop_engaged = -1;
        return;
    }
    double stop_m = l->stations[ns].km * 1000.0, d = stop_m - s->s.x_m, v = s->s.v_ms;
    double bmax = c->sim.m.stock->brake_max_position, alarm = s->m.opt.decel_alarm_ms2;
    /* the brake the stop is planned with: the strongest position whose deceleration here is
     * within CAB_STOP_DECEL_SHARE of the alarm's (room left to brake harder for a late start) */
    double p_eng = 0.5;
    for (double p = 0.5; p <= bmax + 1e-9; p += 0.5)
        if (sim_accel_now(s, -p) >= CAB_STOP_DECEL_SHARE * alarm)
            p_eng = p;
    if (c->stop_engaged != ns) {
        /* far from it: follow the plan until braking with p_eng from here, a driver's reaction
         * later, would end at the aim (or the plan brakes in the stop's last metres) */
        double reach = v * v / (2 * 0.3 * fabs(alarm)) + 300.0;
        if (d > reach)
            return;
        int al;
        double rest = cab_rest_with(c, p_eng, stop_m, &al);
        if (!(rest >= CAB_STOP_AIM_M - v * cab_react_s(c)) && !(g.here_notch < 0 && d < CAB_STOP_SHOW_M))
            return;
        c->stop_engaged = ns;
    }
    /* brake for the stop: keep the driver's brake while it ends in the window, else the
     * weakest control (coast, then the brake positions) that does not overrun the aim */
    a->kind = CAB_ADV_STOP;
    a->station = ns;
    int al = 0;
    double rest = NAN, pick = NAN;
    if (c->notch < 0) {
        rest = cab_rest_with(c, -c->notch, stop_m, &al);
        if (rest >= CAB_STOP_SHORT_M && rest <= CAB_STOP_LONG_M && !al)
            pick = -c->notch;
    }
    int creep = 0;
    if (isnan(pick)) {
        /* the weakest control that does not overrun (coast, then the brake positions; one past
         * the alarm only as the last resort) */
        double pj = bmax, rj = NAN, rprev = NAN;
        for (double p = 0; p <= bmax + 1e-9; p += 0.5) {
            double rr = cab_rest_with(c, p, stop_m, &al);
            pj = p;
            rj = rr;
            if (rr <= CAB_STOP_LONG_M && (!al || p >= bmax - 1e-9))
                break;
            rprev = rr;
        }
        pick = pj;
        rest = rj;
        /* a stronger one that still ends in the window stops sooner: the quickest of them */
        for (double p = pj + 0.5; p <= bmax + 1e-9 && rest >= CAB_STOP_SHORT_M; p += 0.5) {
            double rr = cab_rest_with(c, p, stop_m, &al);
            if (al || rr < CAB_STOP_AIM_M - 5.0)
                break;
            pick = p;
            rest = rr;
        }
        /* it would stop short: the weaker one (or a notch to creep on, slow and on coast) until
         * the driver's reaction before this one's rest point reaches the aim */
        if (pick == pj && rest < CAB_STOP_AIM_M - v * cab_react_s(c) && rest < CAB_STOP_SHORT_M) {
            if (pj > 0) {
                pick = pj - 0.5;
                rest = rprev;
            } else if (v * 3.6 < 30.0) {
                creep = 1;
            }
        }
    }
    a->notch = creep ? 1 : pick > 0 ? -pick : 0;
    a->rest_m = rest;
    /* the band: the speed here of a braking that ends at the aim with the deceleration this
     * brake gives (stopping distance ∝ v²) */
    double vt = v * 3.6;
    if (isfinite(rest) && d + rest > 1.0)
        vt = v * 3.6 * sqrt(fmax(0, d + CAB_STOP_AIM_M) / (d + rest));
    else if (!isfinite(rest))
        vt = 0;
    a->lo_kmh = fmax(0, vt - CAB_BAND_KMH);
    a->hi_kmh = vt + CAB_BAND_KMH;
}

/* Turn the engine's new events into log lines: the advices as they happen. */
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
    keep_run_line(c->status, sizeof c->status, &c->kept, text_status_name(status));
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
