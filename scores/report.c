/* report.c — the trainer's desk, analysis side: sections of a run and of the plan, the
 * trend over dates, the --since/--until bounds.  See report.h. */
#include "report.h"

#include "isodate.h"
#include "trace_rec.h"

#include "plan_cache.h"

#include "../src/optimize.h"

#include <gsl/gsl_fit.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- sections ---- */

/* Fuel flow of the whole unit (l/h) over a trace step at mean speed v_kmh under notch, as the
 * engine takes it (sim.c: the traction notch rounded, braking and idle at notch 0); a step
 * that ends at rest (a stop and its dwell) at idle. */
static double flow_lph(const Stock *s, int gear, double notch, double v_kmh, int ends_at_rest)
{
    int tn = ends_at_rest || notch <= 0 ? 0 : (int)(notch + 0.5);
    if (tn > STOCK_NOTCHES)
        tn = STOCK_NOTCHES;
    return s->engines * stock_fuel_lph_in(s, gear, tn, v_kmh);
}

/* The section (0 … n−1) a point at km belongs to: the first whose end it has not passed
 * (half a metre of rounding: the trace keeps metres); the last one beyond the end. */
static int section_of(const RunRecord *r, double km, int from)
{
    int k = from;
    while (k < r->ntiming - 1 && km > r->timing[k].km + 0.0005)
        k++;
    return k;
}

/* Trace step i−1 → i of r: its end km, its time (*dt_s, never negative) and, with a stock, the
 * fuel the engine takes over it (l; 0 without).  A row holds the notch of the step that starts
 * there (SimRow); the gear (*gear, start at 1) shifts as the engine's, with its hysteresis. */
static double trace_step(const RunRecord *r, const Stock *stock, size_t i, int *gear, double *km_b, double *dt_s)
{
    double km_a, t_a, v_a, n_a, t_b, v_b, n_b;
    trace_codec_get(r->trace, r->trace_len, i - 1, &km_a, &t_a, &v_a, &n_a);
    trace_codec_get(r->trace, r->trace_len, i, km_b, &t_b, &v_b, &n_b);
    *dt_s = t_b > t_a ? t_b - t_a : 0;
    if (!stock)
        return 0;
    double f = flow_lph(stock, *gear, n_a, 0.5 * (v_a + v_b), v_b <= 0) * *dt_s / 3600.0;
    *gear = stock_gear_after(stock, *gear, v_b);
    return f;
}

int report_run_sections(const RunRecord *r, const Stock *stock, RunSection **out, double *fuel_est_l)
{
    *out = NULL;
    if (fuel_est_l)
        *fuel_est_l = NAN;
    int n = r->ntiming;
    if (n <= 0)
        return 0;
    RunSection *sec = calloc((size_t)n, sizeof *sec);
    if (!sec)
        return -1;
    size_t np = r->trace ? r->trace_len / STORE_TRACE_REC : 0;
    double km0 = NAN, t = NAN, v = NAN, notch = NAN;
    if (np)
        trace_codec_get(r->trace, r->trace_len, 0, &km0, &t, &v, &notch);
    for (int k = 0; k < n; k++) {
        const RunTiming *tp = &r->timing[k];
        RunSection *s = &sec[k];
        s->idx = tp->idx;
        s->station = tp->station;
        s->km_from = k ? r->timing[k - 1].km : km0;
        s->km_to = tp->km;
        s->stop = tp->stop;
        s->reached = tp->reached;
        s->stopped = tp->stopped;
        s->delay_s = tp->reached ? tp->delay_s : NAN;
        s->stop_error_m = tp->stopped ? tp->stop_error_m : NAN;
        s->time_s = np ? 0 : NAN;
        s->fuel_l = np && stock ? 0 : NAN;
    }
    /* time and fuel flow over each trace step, into the section of the step's end: trace_step's
     * arithmetic, each row decoded once (issue 27: the report of 10^5 runs) */
    double est = 0;
    int k = 0, gear = 1;
    double t_a = t, v_a = v, n_a = notch;
    for (size_t i = 1; i < np; i++) {
        double km_b, t_b, v_b, n_b;
        trace_rec_get(r->trace + i * STORE_TRACE_REC, &km_b, &t_b, &v_b, &n_b); /* i < np: in the blob */
        double dt = t_b > t_a ? t_b - t_a : 0, f = 0;
        if (stock) {
            f = flow_lph(stock, gear, n_a, 0.5 * (v_a + v_b), v_b <= 0) * dt / 3600.0;
            gear = stock_gear_after(stock, gear, v_b);
        }
        t_a = t_b, v_a = v_b, n_a = n_b;
        k = section_of(r, km_b, k);
        sec[k].time_s += dt;
        if (stock) {
            sec[k].fuel_l += f;
            est += f;
        }
    }
    if (np && stock) {
        if (fuel_est_l)
            *fuel_est_l = est;
        double scale = est > 0 && isfinite(r->fuel_l) ? r->fuel_l / est : NAN;
        for (k = 0; k < n; k++)
            sec[k].fuel_l *= scale;
    }
    /* a section the run never entered (it stopped before) has no time or fuel */
    if (np) {
        double last_km;
        trace_codec_get(r->trace, r->trace_len, np - 1, &last_km, &t, &v, &notch);
        for (k = 0; k < n; k++)
            if (!sec[k].reached && last_km <= sec[k].km_from + 0.0005)
                sec[k].time_s = sec[k].fuel_l = NAN;
    }
    for (int e = 0; e < r->nevents; e++) {
        const RunEvent *ev = &r->events[e];
        RunSection *s = &sec[section_of(r, ev->km, 0)];
        if (ev->kind == EV_OVERSPEED) {
            s->overspeed++;
            if (isfinite(ev->value2))
                s->overspeed_kmh_km += ev->value2;
        } else if (ev->kind == EV_DECEL) {
            s->decel++;
        } else if (ev->kind == EV_LATE) {
            s->late++;
        }
    }
    *out = sec;
    return n;
}

int report_run_points(const RunRecord *r, const Stock *stock, DrivePt **out)
{
    size_t np = r->trace ? r->trace_len / STORE_TRACE_REC : 0;
    *out = malloc((np ? np : 1) * sizeof **out);
    if (!*out)
        return -1;
    double est = 0;
    int gear = 1;
    for (size_t i = 0; i < np; i++) {
        DrivePt *p = &(*out)[i];
        trace_codec_get(r->trace, r->trace_len, i, &p->km, &p->time_s, &p->speed_kmh, &p->notch);
        double km, dt;
        if (i > 0)
            est += trace_step(r, stock, i, &gear, &km, &dt);
        p->fuel_l = est;
    }
    double scale = est > 0 && isfinite(r->fuel_l) ? r->fuel_l / est : NAN;
    for (size_t i = 0; i < np; i++)
        (*out)[i].fuel_l = stock ? (*out)[i].fuel_l * scale : NAN;
    return (int)np;
}

int report_reference_plan(Store *st, const Line *line, const Stock *stock, const SimOptions *opt,
                          OptimizeReport *rep, int *keeps, char *why, size_t whyn, EdError *err)
{
    return report_reference_plan_part(st, line, stock, opt, 0, line->nstations - 1, rep, keeps, why, whyn, err);
}

int report_reference_plan_part(Store *st, const Line *line, const Stock *stock, const SimOptions *opt, int from, int to,
                               OptimizeReport *rep, int *keeps, char *why, size_t whyn, EdError *err)
{
    SimOptions o;
    OptimizeOptions oo;
    score_plan_options(opt, &o, &oo);
    if (from > 0 || to < line->nstations - 1) { /* as score_plan_optimizer plans a part's reference */
        oo.from_station = from;
        oo.to_station = to;
    }
    char key[PLAN_CACHE_KEY_MAX];
    int use_cache = st && plan_cache_key(key, sizeof key, line, stock, &o, &oo) == 0;
    PlanResult pr;
    memset(rep, 0, sizeof *rep);
    if (use_cache && plan_cache_get_points(st, key, &rep->pts, &rep->npts, &pr) == 1) {
        rep->fuel_l = pr.fuel_l;
        rep->time_s = rep->pts[rep->npts - 1].time_s;
        *keeps = pr.ok;
        snprintf(why, whyn, "%s", pr.ok ? "" : "does not keep the timetable");
        return 0;
    }
    Script sc;
    if (optimize_plan(line, stock, &o, &oo, &sc, rep, err) < 0)
        return -1;
    script_free(&sc);
    *keeps = !optimize_plan_fault(rep, line, &o, why, whyn);
    pr.fuel_l = rep->fuel_l;
    pr.ok = *keeps;
    if (use_cache) { /* best effort, as the score's reference: the next one reads it */
        plan_cache_put(st, NULL, key, &pr);
        plan_cache_put_points(st, key, rep->pts, rep->npts, &pr);
    }
    return 0;
}

int report_run_debrief(Store *st, const RunRecord *r, const Line *line, const Stock *stock, const SimOptions *opt,
                        ReportRunDebrief *out, char *why, size_t whyn)
{
    memset(out, 0, sizeof *out);
    out->worst = -1;
    out->part = record_options_part(r->options, line->nstations, &out->from, &out->to);
    OptimizeReport rep;
    EdError err;
    char fault[160];
    if (report_reference_plan_part(st, line, stock, opt, out->from, out->to, &rep, &out->keeps, fault, sizeof fault,
                                   &err) < 0) {
        snprintf(why, whyn, "no reference plan: %.300s", err.msg);
        return -1;
    }
    out->plan_fuel_l = rep.fuel_l;
    out->nplan = debrief_from_plan(&rep, &out->plan);
    optimize_report_free(&rep);
    out->nrun = report_run_points(r, stock, &out->run);
    int n = line->nstations - 1;
    out->sec = calloc((size_t)(n > 0 ? n : 1), sizeof *out->sec);
    if (out->nplan < 0 || out->nrun < 0 || !out->sec) {
        snprintf(why, whyn, "out of memory");
        return -1;
    }
    out->nsec = debrief_sections_part(line, out->from, out->to, opt->stop_tolerance_m, out->run, out->nrun, out->plan,
                                      out->nplan, out->sec);
    out->worst = debrief_worst(out->sec, out->nsec);
    return 0;
}

void report_run_debrief_free(ReportRunDebrief *s)
{
    free(s->run);
    free(s->plan);
    free(s->sec);
    memset(s, 0, sizeof *s);
    s->worst = -1;
}

const char *report_run_end_name(const RunRecord *r)
{
    int from, to;
    if (record_options_part(r->options, INT_MAX, &from, &to))
        for (int i = 0; i < r->ntiming; i++)
            if (r->timing[i].idx == to)
                return r->timing[i].station;
    return "the terminus";
}

int report_plan_sections(const Line *line, const Stock *stock, const SimOptions *opt, const double *km_to, int n,
                         double *fuel_l, double *time_s, double *total_fuel_l, int *keeps, char *why, size_t whyn,
                         EdError *err)
{
    OptimizeReport rep;
    if (report_reference_plan(NULL, line, stock, opt, &rep, keeps, why, whyn, err) < 0)
        return -1;
    *total_fuel_l = rep.fuel_l;
    double f0 = 0, t0 = 0;
    int j = 0;
    for (int k = 0; k < n; k++) {
        /* the last grid row at or before the section's end (a stop's dwell row included) */
        while (j + 1 < rep.npts && rep.pts[j + 1].km <= km_to[k] + 0.0005)
            j++;
        double f = rep.npts ? rep.pts[j].fuel_l : NAN, t = rep.npts ? rep.pts[j].time_s : NAN;
        if (k == n - 1 && rep.npts) { /* the terminus: the plan's whole fuel */
            f = rep.pts[rep.npts - 1].fuel_l;
            t = rep.pts[rep.npts - 1].time_s;
        }
        fuel_l[k] = f - f0;
        time_s[k] = t - t0;
        f0 = f;
        t0 = t;
    }
    optimize_report_free(&rep);
    return 0;
}

int report_plan_by_station(const Line *line, const Stock *stock, const SimOptions *opt, ReportPlan *p, EdError *err)
{
    memset(p, 0, sizeof *p);
    int n = line->nstations - 1;
    p->fuel_l = calloc((size_t)line->nstations, sizeof *p->fuel_l);
    p->time_s = calloc((size_t)line->nstations, sizeof *p->time_s);
    double *km = calloc((size_t)line->nstations, sizeof *km);
    if (!p->fuel_l || !p->time_s || !km) {
        free(km);
        return ed_fail(err, "", 0, "out of memory");
    }
    for (int i = 0; i < n; i++)
        km[i] = line->stations[i + 1].km;
    int rc = n > 0 ? report_plan_sections(line, stock, opt, km, n, p->fuel_l + 1, p->time_s + 1, &p->total_l, &p->keeps,
                                          p->why, sizeof p->why, err)
                   : 0;
    free(km);
    p->ok = rc == 0 && n > 0;
    return rc;
}

void report_plan_free(ReportPlan *p)
{
    free(p->fuel_l);
    free(p->time_s);
}

double report_plan_fuel(const ReportPlan *p, const Line *line, int idx)
{
    return p->ok && idx >= 1 && idx < line->nstations ? p->fuel_l[idx] : NAN;
}

/* ---- trend ---- */

void report_trend(const char *const *dates, const double *scores, int n, ReportTrend *out)
{
    memset(out, 0, sizeof *out);
    out->points_per_week = NAN;
    out->first_s = out->last_s = NAN;
    double *x = malloc((size_t)(n > 0 ? n : 1) * sizeof *x), *y = malloc((size_t)(n > 0 ? n : 1) * sizeof *y);
    int k = 0;
    for (int i = 0; x && y && i < n; i++) {
        double t = iso_utc_s(dates[i]);
        if (isnan(t) || !isfinite(scores[i]))
            continue;
        if (k == 0 || t < out->first_s)
            out->first_s = t;
        if (k == 0 || t > out->last_s)
            out->last_s = t;
        x[k] = t;
        y[k++] = scores[i];
    }
    out->runs = k;
    out->span_days = k ? (out->last_s - out->first_s) / 86400.0 : 0;
    if (k < REPORT_TREND_MIN_RUNS) {
        out->status = TREND_TOO_FEW;
    } else if (out->last_s - out->first_s < REPORT_TREND_MIN_SPAN_S) {
        out->status = TREND_TOO_SHORT;
    } else {
        for (int i = 0; i < k; i++)
            x[i] = (x[i] - out->first_s) / (7 * 86400.0); /* weeks since the first run */
        double c0, c1, cov00, cov01, cov11, sumsq;
        gsl_fit_linear(x, 1, y, 1, (size_t)k, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
        out->status = TREND_OK;
        out->points_per_week = c1;
    }
    free(x);
    free(y);
}
