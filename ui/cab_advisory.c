/* cab_advisory.c — the cab's advisory, a DAS (issues 6, 15, 26): the ghost of the optimizer's
 * plan read through its API, the re-plans from the train's state (prepared a slice at a time
 * for the segment after the next stop), and the advice near stops (brake to the platform in the
 * keys' steps, hold through the dwell, cue the departure), and what it showed along the run.
 * Its own part of the Cab (issue 30: `Cab` in parts with owners): it changes its CabDas alone,
 * reads the run (ui/cab_run.h) and writes to the run's log only through cab_log.  No curses. */
#include "cab_advisory.h"

#include "../src/report.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void cab_das_init(CabDas *d, const RunSetup *rs, double x_m)
{
    memset(d, 0, sizeof *d);
    snprintf(d->ghost_why, sizeof d->ghost_why, "no plan computed");
    d->replan_t_s = -INFINITY;
    d->off_since_s = NAN;
    d->replan_delay_s = NAN;
    d->replan_stop = -1;
    d->rest_replan_x_m = x_m;
    d->stop_engaged = -1;
    EdError err;
    d->probe_ok = sim_init(&d->probe, &rs->line, &rs->stock, &rs->opt, &err) == 0;
}

void cab_das_start_at(CabDas *d, double x_m) { d->rest_replan_x_m = x_m; }

void cab_das_take_saved(CabDas *d, int replans, unsigned char *shown, size_t len)
{
    d->replans = replans;
    trace_codec_advice_free(&d->shown);
    if (!shown)
        return;
    d->shown.buf = shown;
    d->shown.len = d->shown.cap = len;
    double km, t, n;
    int kind;
    trace_codec_advice_get(d->shown.buf, d->shown.len, d->shown.len / STORE_ADVICE_REC - 1, &km, &t, &n, &kind);
    d->shown.last_km = km;
    d->shown.last_kind = kind;
    d->shown.last_notch = n;
}

void cab_das_free(CabDas *d)
{
    optimize_report_free(&d->plan);
    optimize_report_free(&d->live);
    optimize_replanner_free(d->replanner);
    trace_codec_advice_free(&d->shown);
    if (d->probe_ok)
        sim_free(&d->probe);
    memset(d, 0, sizeof *d);
}

int cab_ghost_toggle(CabDas *d)
{
    if (!d->ghost_ok)
        return -1;
    d->ghost_on = !d->ghost_on;
    return d->ghost_on;
}

/* ---- the ghost: the optimizer's plan, read through its API ---- */

int cab_ghost_plan(CabDas *d, CabRun *r, const RunSetup *rs)
{
    optimize_report_free(&d->plan);
    d->ghost_ok = d->ghost_on = 0;
    OptimizeOptions oo;
    optimize_options_default(&oo);
    oo.from_station = r->part_from;
    oo.to_station = r->part_to;
    Script sc;
    EdError err;
    if (optimize_plan(&rs->line, &rs->stock, &rs->opt, &oo, &sc, &d->plan, &err) < 0) {
        optimize_report_free(&d->plan);
        snprintf(d->ghost_why, sizeof d->ghost_why, "the optimizer failed (%.60s)", err.msg);
        cab_log(r, 2, "no ghost: %s", d->ghost_why);
        return -1;
    }
    script_free(&sc);
    char fault[160];
    if (d->plan.npts < 2 || optimize_plan_fault(&d->plan, &rs->line, &rs->opt, fault, sizeof fault)) {
        /* a plan that misses a stop, is late or goes over a limit is no ghost to follow */
        if (d->plan.finished && isfinite(d->plan.worst_delay_s) && d->plan.worst_delay_s > 0)
            snprintf(d->ghost_why, sizeof d->ghost_why, "the plan cannot keep the timetable (%+.0f s)",
                     d->plan.worst_delay_s);
        else if (d->plan.npts >= 2)
            snprintf(d->ghost_why, sizeof d->ghost_why, "the plan %.80s", fault);
        else
            snprintf(d->ghost_why, sizeof d->ghost_why, "the plan does not reach the terminus");
        optimize_report_free(&d->plan);
        cab_log(r, 2, "no ghost: %s", d->ghost_why);
        return -1;
    }
    d->ghost_ok = d->ghost_on = 1;
    d->ghost_why[0] = 0;
    cab_log(r, 0, "ghost: fuel-minimal plan, %.1f l, on time, computed in %.2f s", d->plan.fuel_l,
            d->plan.elapsed_s);
    /* the re-planner for the advisory: the same model, a coarser speed grid (bounded time) */
    oo.dv_kmh = CAB_REPLAN_DV_KMH;
    oo.margin_pct = CAB_REPLAN_MARGIN_PCT;
    optimize_replanner_free(d->replanner);
    d->replanner = optimize_replanner_new(&rs->line, &rs->stock, &rs->opt, &oo, &err);
    if (!d->replanner)
        cab_log(r, 2, "no re-plans: %.100s", err.msg);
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

const OptimizeReport *cab_ghost_report(const CabDas *d)
{
    return d->live.npts > 0 ? &d->live : &d->plan;
}

int cab_ghost(const CabDas *d, const CabRun *r, CabGhost *g)
{
    const OptimizeReport *gr = cab_ghost_report(d);
    double t = cab_clock_s(r) - r->sim.origin_depart_s, km = cab_km(r);
    if (!d->ghost_ok || optimize_ghost_at(gr, t, &g->at) < 0)
        return -1;
    const OptimizePoint *p = gr->pts;
    int n = gr->npts;
    g->ahead_m = (km - g->at.km) * 1000.0;
    /* the control over the plan's step from here: the first row past km */
    int k = plan_index(gr, km, 1);
    g->here_notch = p[k < n ? k : n - 1].notch;
    double t_first, t_last;
    plan_at_km(gr, km, &t_first, &t_last, &g->target_kmh);
    g->ahead_s = t < t_first ? t_first - t : t > t_last ? t_last - t : 0;
    g->coast_km = optimize_coast_from_km(gr, km);
    /* the arrival following the plan from here: its time from the driver's km (the clock's
     * moment of it while the plan stands here too) to the station's */
    g->next_st = cab_next_station(r);
    g->eta_clock_s = NAN;
    double s_first = plan_arrival(gr, &r->sim, g->next_st);
    if (!isnan(s_first)) {
        double from = fmax(t_first, fmin(t, t_last));
        g->eta_clock_s = cab_clock_s(r) + fmax(0, s_first - from);
    }
    return 0;
}

int cab_replan_due(CabDas *d, const CabRun *r, int held)
{
    const Sim *s = &r->sim;
    CabGhost g;
    double to_go_m;
    int st;
    /* at rest somewhere new (at, short of or past a platform, early or late): re-plan from here
     * once, so that the departure is cued from the train's own state */
    if (d->replanner && d->ghost_on && !cab_over(r) && !held && s->s.at_rest
        && !(fabs(s->s.x_m - d->rest_replan_x_m) < 0.5) && s->s.next_station < s->m.line->nstations) {
        d->off_since_s = NAN;
        return 1;
    }
    if (!d->replanner || !d->ghost_on || cab_over(r) || held || s->s.v_ms < 1.0 || sim_dwell_left_s(s) > 0
        || cab_stop_ahead(r, &to_go_m, &st) || cab_ghost(d, r, &g) < 0) {
        d->off_since_s = NAN;
        return 0;
    }
    int off = fabs(cab_speed_kmh(r) - g.target_kmh) > CAB_REPLAN_BAND_KMH || fabs(g.ahead_s) > CAB_REPLAN_LAG_S;
    if (!off) {
        d->off_since_s = NAN;
        return 0;
    }
    if (isnan(d->off_since_s))
        d->off_since_s = s->s.t_s;
    return s->s.t_s - d->off_since_s >= CAB_REPLAN_HOLD_S && s->s.t_s - d->replan_t_s >= CAB_REPLAN_EVERY_S;
}

int cab_replan(CabDas *d, CabRun *r)
{
    const Sim *s = &r->sim;
    const Line *l = s->m.line;
    OptimizeReport rp;
    EdError err;
    int at_rest = s->s.at_rest;
    d->replan_t_s = s->s.t_s;
    d->off_since_s = NAN;
    if (at_rest)
        d->rest_replan_x_m = s->s.x_m;
    if (!d->replanner || optimize_replan(d->replanner, s, &rp, &err) < 0) {
        cab_log(r, 2, "no re-plan from km %.2f: %.100s", cab_km(r), d->replanner ? err.msg : "no re-planner");
        return -1;
    }
    int st = line_next_stop(l, s->s.next_station);
    char clk[16];
    line_format_time(s->origin_depart_s + rp.time_s, clk, sizeof clk);
    /* an outlier: a re-plan on the move that disagrees with the last prediction for the same stop
     * (the last re-plan's, else the ghost's) by more than the lag that triggers a re-plan is not
     * taken at once; the same answer a second time is (the train's state said so twice) */
    if (!at_rest) {
        double ref = d->replan_stop == st ? d->replan_delay_s : NAN;
        CabGhost g;
        if (isnan(ref) && cab_ghost(d, r, &g) == 0 && g.next_st >= 0 && isfinite(g.eta_clock_s)
            && line_next_stop(l, g.next_st) == st) {
            const LineStation *n = &l->stations[st];
            ref = g.eta_clock_s - (n->has_arrive ? n->arrive_s : n->depart_s);
        }
        if (isfinite(ref) && fabs(rp.delay_s - ref) > CAB_REPLAN_LAG_S
            && !(d->refused > 0 && fabs(rp.delay_s - d->refused_delay_s) <= CAB_REPLAN_LAG_S)) {
            d->refused++;
            d->refused_delay_s = rp.delay_s;
            char a[24], b[24];
            report_signed(rp.delay_s, 0, a, sizeof a);
            report_signed(ref, 0, b, sizeof b);
            cab_log(r, 0, "re-plan refused: %s %s (%s s) against %s s before: checked again in %.0f s",
                    l->stations[st].name, clk, a, b, CAB_REPLAN_HOLD_S);
            d->replan_t_s = s->s.t_s - CAB_REPLAN_EVERY_S + CAB_REPLAN_HOLD_S;
            optimize_report_free(&rp);
            return -1;
        }
    }
    d->refused = 0;
    /* the re-plan to the next stop, then the plan from its first point after the arrival there */
    const OptimizeReport *b = &d->plan;
    const OptimizePoint *end = &rp.pts[rp.npts - 1];
    int k = 0;
    while (k < b->npts && !(b->pts[k].time_s > end->time_s + 1e-6 && b->pts[k].km >= end->km - 0.05))
        k++;
    OptimizePoint *pts = realloc(rp.pts, (size_t)(rp.npts + b->npts - k) * sizeof *pts);
    if (!pts) {
        optimize_report_free(&rp);
        cab_log(r, 2, "no re-plan: out of memory");
        return -1;
    }
    memcpy(pts + rp.npts, b->pts + k, (size_t)(b->npts - k) * sizeof *pts);
    rp.pts = pts;
    rp.npts += b->npts - k;
    optimize_report_free(&d->live);
    d->live = rp;
    d->replans++;
    d->replan_ms = rp.elapsed_s * 1000.0;
    d->replan_ms_max = fmax(d->replan_ms_max, d->replan_ms);
    d->replan_delay_s = d->live.delay_s;
    d->replan_stop = st;
    char dl[24];
    report_signed(d->live.delay_s, 0, dl, sizeof dl);
    cab_log(r, d->live.worst_delay_s > r->late_grace_s ? 2 : 0, "RE-PLAN %d from km %.2f at %.0f km/h: %s %s (%s s), %.0f ms",
            d->replans, cab_km(r), cab_speed_kmh(r), l->stations[st].name, clk, dl, d->replan_ms);
    return 0;
}

int cab_replan_prepare(CabDas *d, const CabRun *r)
{
    if (!d->replanner || !d->ghost_on || cab_over(r))
        return 1;
    return optimize_replanner_prepare(d->replanner, &r->sim, CAB_PREPARE_S) != 0;
}

/* ---- the advisory near stops: brake to the platform, hold, depart ---- */

double cab_rest_with(CabDas *d, const CabRun *r, double p, double stop_m, int *alarm)
{
    *alarm = 0;
    if (!d->probe_ok)
        return NAN;
    Sim *w = &d->probe;
    sim_copy(w, &r->sim);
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
static double cab_react_s(const CabRun *r)
{
    return fmax(CAB_STOP_REACT_S, 0.05 * cab_compressions[r->comp_idx]);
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

/* The plan's advice from the ghost: its control here, or a brake the plan starts within a
 * driver's reaction ahead, asked for now (a limit's braking point: set late, the train would be
 * over the limit when the plan is not); the band around the ghost's speed. */
static void advise_plan(CabAdvice *a, const CabDas *d, const CabRun *r, const CabGhost *g)
{
    const Sim *s = &r->sim;
    const OptimizeReport *gr = cab_ghost_report(d);
    a->kind = CAB_ADV_PLAN;
    a->notch = cab_settable(r, g->here_notch);
    if (!s->s.at_rest && gr->npts > 0) {
        int k = plan_index(gr, cab_km(r) + s->s.v_ms * cab_react_s(r) / 1000.0, 1);
        double ahead = gr->pts[k < gr->npts ? k : gr->npts - 1].notch;
        if (ahead < 0 && ahead < a->notch)
            a->notch = cab_settable(r, ahead);
    }
    a->lo_kmh = fmax(0, g->target_kmh - CAB_BAND_KMH);
    a->hi_kmh = g->target_kmh + CAB_BAND_KMH;
}

/* At rest: hold while the dwell lasts; then (or standing short of its stop) the control the
 * re-plan from here leaves with. */
static void advise_at_rest(CabAdvice *a, CabDas *d, const CabRun *r, const CabGhost *g)
{
    const Sim *s = &r->sim;
    double dl = sim_dwell_left_s(s);
    if (dl > 0) {
        a->kind = CAB_ADV_HOLD;
        a->notch = r->notch > 0 ? 0 : r->notch;
        a->lo_kmh = a->hi_kmh = 0;
        a->depart_clock_s = cab_clock_s(r) + dl;
        a->station = s->s.dwell_station;
        return;
    }
    a->kind = CAB_ADV_DEPART;
    double p = g->here_notch > 0 ? g->here_notch : plan_next_power(cab_ghost_report(d), cab_km(r));
    a->notch = cab_settable(r, p > 0 ? p : STOCK_NOTCHES / 2);
    d->stop_engaged = -1;
}

/* Whether the advisory takes over for stop ns (once engaged, until the stop): far from it, the
 * plan is followed until braking with the stop's planned brake from here, a driver's reaction
 * later, would end at the aim (or the plan brakes in the stop's last metres).  The planned brake:
 * the strongest position whose deceleration here is within CAB_STOP_DECEL_SHARE of the alarm's
 * (room left to brake harder for a late start). */
static int stop_engage(CabDas *d, const CabRun *r, const CabGhost *g, int ns, double stop_m)
{
    const Sim *s = &r->sim;
    double to_go = stop_m - s->s.x_m, v = s->s.v_ms;
    double bmax = r->sim.m.stock->brake_max_position, alarm = s->m.opt.decel_alarm_ms2;
    if (d->stop_engaged == ns)
        return 1;
    double p_eng = 0.5;
    for (double p = 0.5; p <= bmax + 1e-9; p += 0.5)
        if (sim_accel_now(s, -p) >= CAB_STOP_DECEL_SHARE * alarm)
            p_eng = p;
    double reach = v * v / (2 * 0.3 * fabs(alarm)) + 300.0;
    if (to_go > reach)
        return 0;
    int al;
    double rest = cab_rest_with(d, r, p_eng, stop_m, &al);
    if (!(rest >= CAB_STOP_AIM_M - v * cab_react_s(r)) && !(g->here_notch < 0 && to_go < CAB_STOP_SHOW_M))
        return 0;
    d->stop_engaged = ns;
    return 1;
}

/* The control for the stop: the driver's brake while it ends in the window, else the weakest
 * control (coast, then the brake positions; one past the alarm only as the last resort) that
 * does not overrun the aim, a stronger one that still ends in the window (the quickest), or, when
 * it would stop short, the weaker one (or a notch to creep on, slow and on coast) until the
 * driver's reaction before this one's rest point reaches the aim.  a->notch and a->rest_m. */
static void stop_pick(CabAdvice *a, CabDas *d, const CabRun *r, double stop_m)
{
    double v = r->sim.s.v_ms, bmax = r->sim.m.stock->brake_max_position;
    int al = 0;
    double rest = NAN, pick = NAN;
    if (r->notch < 0) {
        rest = cab_rest_with(d, r, -r->notch, stop_m, &al);
        if (rest >= CAB_STOP_SHORT_M && rest <= CAB_STOP_LONG_M && !al)
            pick = -r->notch;
    }
    int creep = 0;
    if (isnan(pick)) {
        double pj = bmax, rj = NAN, rprev = NAN;
        for (double p = 0; p <= bmax + 1e-9; p += 0.5) {
            double rr = cab_rest_with(d, r, p, stop_m, &al);
            pj = p;
            rj = rr;
            if (rr <= CAB_STOP_LONG_M && (!al || p >= bmax - 1e-9))
                break;
            rprev = rr;
        }
        pick = pj;
        rest = rj;
        for (double p = pj + 0.5; p <= bmax + 1e-9 && rest >= CAB_STOP_SHORT_M; p += 0.5) {
            double rr = cab_rest_with(d, r, p, stop_m, &al);
            if (al || rr < CAB_STOP_AIM_M - 5.0)
                break;
            pick = p;
            rest = rr;
        }
        if (pick == pj && rest < CAB_STOP_AIM_M - v * cab_react_s(r) && rest < CAB_STOP_SHORT_M) {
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
}

/* Phases: the plan's advice (advise_plan); at rest, hold or depart (advise_at_rest); moving
 * towards a stop, whether to take over (stop_engage), the control (stop_pick) and the band. */
void cab_advise(CabDas *d, const CabRun *r)
{
    CabAdvice *a = &d->adv;
    memset(a, 0, sizeof *a);
    a->kind = CAB_ADV_NONE;
    a->rest_m = a->depart_clock_s = NAN;
    a->station = -1;
    CabGhost g;
    if (!d->ghost_on || cab_over(r) || cab_ghost(d, r, &g) < 0)
        return;
    const Sim *s = &r->sim;
    const Line *l = s->m.line;
    advise_plan(a, d, r, &g);
    if (s->s.at_rest) {
        advise_at_rest(a, d, r, &g);
        return;
    }
    int ns = s->s.next_station;
    if (ns >= l->nstations || !l->stations[ns].stop) {
        d->stop_engaged = -1;
        return;
    }
    double stop_m = l->stations[ns].km * 1000.0, to_go = stop_m - s->s.x_m, v = s->s.v_ms;
    if (!stop_engage(d, r, &g, ns, stop_m))
        return;
    /* brake for the stop */
    a->kind = CAB_ADV_STOP;
    a->station = ns;
    stop_pick(a, d, r, stop_m);
    /* the band: the speed here of a braking that ends at the aim with the deceleration this
     * brake gives (stopping distance ∝ v²) */
    double rest = a->rest_m, vt = v * 3.6;
    if (isfinite(rest) && to_go + rest > 1.0)
        vt = v * 3.6 * sqrt(fmax(0, to_go + CAB_STOP_AIM_M) / (to_go + rest));
    else if (!isfinite(rest))
        vt = 0;
    a->lo_kmh = fmax(0, vt - CAB_BAND_KMH);
    a->hi_kmh = vt + CAB_BAND_KMH;
}

/* ---- what the advisory showed, kept for the run's record (issue 29: coach judges adherence
 * against it, not against the plan the run is judged by; STORE_ADVICE_FORMAT in scores/store.h) ---- */

void cab_note_shown(CabDas *d, const CabRun *r)
{
    const CabAdvice *a = &d->adv;
    if (r->phase != CAB_DRIVING || (a->kind == CAB_ADV_NONE && d->shown.len == 0))
        return; /* a run without an advisory (no ghost) keeps no record of one */
    /* the band is the middle ± CAB_BAND_KMH (its lower edge held at 0): the middle from its top */
    double target = a->kind == CAB_ADV_NONE ? NAN : fmax(0, a->hi_kmh - CAB_BAND_KMH);
    trace_codec_advice_note(&d->shown, cab_km(r), r->sim.m.opt.dx_km, (int)a->kind, target, a->notch);
}
