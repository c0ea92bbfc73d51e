/* wb_compare.c — sections of a measured run, the replay controller, the compare figures. */
#include "wb.h"

#include "motion.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- opening: sections between stops ---- */

#define KM_ALPHA 0.1 /* weight of the GPS km in the km filter, per sample */

static int at_rest(const MlogRow *r) { return r->speed_kmh < WB_STOP_KMH; }

/* The log's extremes (mlog.h) against line l and stock st: 0, or -1 with err naming the row
 * in the file of the first that does not fit (km off the line, a speed far above the top
 * speed, a notch beyond the brake). */
static int log_fits(const Mlog *lg, const Line *l, const Stock *st, EdError *err)
{
    if (lg->km_max > l->length_km + 0.2 || lg->km_min < -0.2) {
        int hi = lg->km_max > l->length_km + 0.2;
        int lo = lg->km_min < -0.2;
        int use_hi = hi && (!lo || lg->km_max_line < lg->km_min_line);
        return ed_fail(err, lg->path, use_hi ? lg->km_max_line : lg->km_min_line,
                       "km %.3f at time %g s is off line '%s' (0 … %g km): recorded on another line?",
                       use_hi ? lg->km_max : lg->km_min, use_hi ? lg->km_max_t : lg->km_min_t, l->id, l->length_km);
    }
    if (lg->speed_max > st->max_speed_kmh + 15.0)
        return ed_fail(err, lg->path, lg->speed_max_line,
                       "speed %.1f km/h at time %g s is far above the top speed of stock '%s' (%g km/h): recorded "
                       "on another train?",
                       lg->speed_max, lg->speed_max_t, st->id, st->max_speed_kmh);
    if (lg->notch_min < -st->brake_max_position - 1e-9)
        return ed_fail(err, lg->path, lg->notch_min_line,
                       "notch %g at time %g s is beyond the brake of stock '%s' (positions 0 … -%g)", lg->notch_min,
                       lg->notch_min_t, st->id, st->brake_max_position);
    return 0;
}

/* The workbench's arrays (km per row, set to the log's; the sections; the replay's scratch)
 * and its model, built once: 0, or -1 with err after closing wb. */
static int wb_alloc(Wb *wb, EdError *err)
{
    const Mlog *lg = wb->lg;
    int n = lg->n;
    wb->km = malloc((size_t)n * sizeof *wb->km);
    wb->sec = calloc((size_t)n / 2 + 2, sizeof *wb->sec);
    wb->traj_cap = (int)(wb->line->length_km * 1000.0 / (wb->opt.dx_km * 1000.0)) + 4096;
    wb->traj = malloc((size_t)wb->traj_cap * 4 * sizeof *wb->traj);
    if (!wb->km || !wb->sec || !wb->traj) {
        wb_close(wb);
        return ed_fail(err, lg->path, 0, "out of memory");
    }
    if (sim_init(&wb->sim, wb->line, wb->stock, &wb->opt, err) < 0) {
        wb_close(wb);
        return -1;
    }
    for (int t = 0; t < n; t++)
        wb->km[t] = lg->rows[t].km;
    return 0;
}

/* Per row t of lg, 1 when it follows a gap (mlog_gap_next); NULL when out of memory. */
static unsigned char *gap_marks(const Mlog *lg)
{
    const MlogRow *r = lg->rows;
    unsigned char *gap_before = calloc((size_t)lg->n + 1, 1);
    if (!gap_before)
        return NULL;
    MlogCadence cad = {0, 0};
    for (int t = 1; t < lg->n; t++)
        gap_before[t] = (unsigned char)mlog_gap_next(&cad, r[t].time_s - r[t - 1].time_s, at_rest(&r[t]) && at_rest(&r[t - 1]));
    return gap_before;
}

/* The departure after the rest rows [a, rest_end): from rest, the first traction row (rows
 * before it at rest count as rest); rest_end itself without rest rows; n when none. */
static int departure_row(const MlogRow *r, int n, int a, int rest_end)
{
    if (rest_end == a)
        return rest_end;
    int i0 = rest_end - 1;
    if (r[i0].notch > 0) /* traction applied while still (nearly) at rest: from its first row */
        while (i0 - 1 >= a && r[i0 - 1].notch > 0)
            i0--;
    while (i0 < n && !(r[i0].notch > 0) && r[i0].speed_kmh < 2 * WB_STOP_KMH)
        i0++;
    return i0;
}

/* The row after the section departing at i0: the next rest row once it went fast, n at the
 * end of the log, or the row after a gap (*gap 1: the notches in a gap are unknown, the
 * replay restarts after it). */
static int section_end(const MlogRow *r, int n, const unsigned char *gap_before, int i0, int *gap)
{
    int j = i0 + 1, fast = 0;
    *gap = 0;
    while (j < n && !(fast && at_rest(&r[j]))) {
        if (gap_before[j]) {
            *gap = 1;
            break;
        }
        fast |= r[j].speed_kmh >= 2.5 * WB_STOP_KMH;
        j++;
    }
    return j;
}

/* Where section s (its rows s->i0 … s->i1, ending at row j; s->ends_at_rest set) arrives and
 * how long it took: at rest, the stop point and the time the speed reaches zero; else its
 * last row. */
static void section_arrival(const Mlog *lg, WbSection *s, int j)
{
    const MlogRow *r = lg->rows;
    int n = lg->n, i0 = s->i0, i1 = s->i1;
    if (s->ends_at_rest) {
        int b = j;
        while (b < n && at_rest(&r[b]))
            b++;
        s->to_km = mlog_rest_km(lg, j, b);
        /* arrival time: the speed extrapolated to zero after the last moving row */
        const MlogRow *p = &r[j - 1], *q = j >= 2 ? &r[j - 2] : p;
        double dv = q->speed_kmh - p->speed_kmh, dt = p->time_s - q->time_s;
        double tz = dv > 0 && dt > 0 ? p->speed_kmh / dv * dt : 0.5;
        if (tz > r[j].time_s - p->time_s)
            tz = r[j].time_s - p->time_s;
        s->t_meas_s = p->time_s + tz - r[i0].time_s;
    } else {
        s->to_km = r[i1].km;
        s->t_meas_s = r[i1].time_s - r[i0].time_s;
    }
}

/* km inside section s: a complementary filter of the measured speed (dead reckoning from the
 * stop point, exact over a few seconds) and the GPS km (right in the long run), so the km of
 * the first slow metres is not GPS noise; kept monotone. */
static void section_km(Wb *wb, const WbSection *s)
{
    const MlogRow *r = wb->lg->rows;
    int i0 = s->i0, i1 = s->i1;
    double k = s->v0_kmh <= 0 && r[i0].speed_kmh >= WB_STOP_KMH ? fmax(s->from_km, r[i0].km) : s->from_km;
    wb->km[i0] = k;
    for (int t = i0 + 1; t <= i1; t++) {
        double dt = r[t].time_s - r[t - 1].time_s;
        double pred = k + 0.5 * (r[t].speed_kmh + r[t - 1].speed_kmh) / 3600.0 * dt;
        double alpha = dt > 5.0 ? 1.0 : KM_ALPHA;
        double nk = pred + alpha * (r[t].km - pred);
        if (nk > k)
            k = nk;
        wb->km[t] = k;
    }
}

/* The section from row i: a run of rest rows, then rows until the next rest row (or a gap),
 * its figures and km filled, kept in wb->sec when it moves, takes time and makes distance.
 * Returns the row the next one starts at (after a gap: that row, moving); n at the end. */
static int next_section(Wb *wb, const unsigned char *gap_before, int i)
{
    const Mlog *lg = wb->lg;
    const MlogRow *r = lg->rows;
    int n = lg->n, a = i;
    while (i < n && at_rest(&r[i]))
        i++;
    int rest_end = i; /* rows [a, rest_end) at rest */
    if (rest_end > a)
        wb->stalls_at_rest++;
    if (i >= n)
        return n;
    int i0 = departure_row(r, n, a, rest_end);
    if (i0 >= n)
        return n;
    int gap, j = section_end(r, n, gap_before, i0, &gap);
    int i1 = gap ? j - 1 : j < n ? j : n - 1;
    if (gap)
        wb->gaps_restarted++;
    WbSection *s = &wb->sec[wb->nsec];
    s->i0 = i0;
    s->i1 = i1;
    s->from_km = rest_end > a ? mlog_rest_km(lg, a, rest_end) : r[i0].km;
    /* after a rest the model leaves from rest at the stop point, even when row i0 already
     * moves (a sparse log): the replay finds when it left (wb_replay) */
    s->v0_kmh = rest_end > a || r[i0].speed_kmh < WB_STOP_KMH ? 0 : r[i0].speed_kmh;
    s->ends_at_rest = j < n && !gap;
    section_arrival(lg, s, j);
    s->fuel_meas_l = lg->has_fuel ? r[i1].fuel_l - r[i0].fuel_l : NAN;
    section_km(wb, s);
    if (s->t_meas_s > 0 && s->to_km > s->from_km + 0.01 && i1 > i0)
        wb->nsec++;
    return j;
}

int wb_open(Wb *wb, const Mlog *lg, const Line *l, const Stock *st, const SimOptions *opt, EdError *err)
{
    memset(wb, 0, sizeof *wb);
    wb->lg = lg;
    wb->line = l;
    wb->stock = st;
    wb->opt = *opt;
    if (log_fits(lg, l, st, err) < 0 || wb_alloc(wb, err) < 0)
        return -1;
    unsigned char *gap_before = gap_marks(lg); /* row t follows a gap */
    if (!gap_before) {
        wb_close(wb);
        return ed_fail(err, lg->path, 0, "out of memory");
    }
    for (int i = 0; i < lg->n;)
        i = next_section(wb, gap_before, i);
    free(gap_before);
    if (wb->nsec == 0) {
        wb_close(wb);
        return ed_fail(err, lg->path, lg->last_line, "no motion in the log: nothing to compare");
    }
    return 0;
}

int wb_excluded(const Wb *wb, const char *name)
{
    size_t n = strlen(name);
    for (const char *p = wb->exclude; (p = strstr(p, name)) != NULL; p += n)
        if ((p == wb->exclude || p[-1] == ',') && (p[n] == 0 || p[n] == ','))
            return 1;
    return 0;
}

void wb_close(Wb *wb)
{
    if (!wb)
        return;
    ED_FREE_ALL(wb->km, wb->sec, wb->traj);
    if (wb->sim.m.cells)
        sim_free(&wb->sim);
    memset(wb, 0, sizeof *wb);
}

void wb_apply_log_meta(SimOptions *opt, const Mlog *lg, int skip_mass, int skip_wind)
{
    char why[128];
    EffectInst e;
    if (!skip_mass && !isnan(lg->mass_t) && effect_parse("mass", "", &e, why, sizeof why) == 0) {
        e.p[0] = lg->mass_t;
        effects_enable(&opt->effects, &e);
    }
    if (!skip_wind && !isnan(lg->wind_kmh) && effect_parse("wind", "", &e, why, sizeof why) == 0) {
        opt->has_weather = 1;
        opt->wind_kmh = lg->wind_kmh;
        opt->wind_from_deg = isnan(lg->wind_from_deg) ? 0 : lg->wind_from_deg;
        effects_enable(&opt->effects, &e);
    }
}

/* ---- the replay controller: the log's notch at the head's km ---- */

typedef struct ReplayCtl {
    const Wb *wb;
    int       i0, i1, idx;
    double    half_dx_km;
} ReplayCtl;

/* The control for the step [x, x + Δx] about to be taken: the log's notches over the
 * step weighted by distance when they all brake or coast (brake effort is linear in the
 * position, so this is the force the log's driver applied over the step), otherwise the
 * notch in force at the middle of the step.  Row k's notch is in force from its km on. */
static double replay_decide(void *self, const Sim *sim)
{
    ReplayCtl *c = self;
    const double *km = c->wb->km;
    const MlogRow *r = c->wb->lg->rows;
    double a = sim->s.x_m / 1000.0, b = a + 2.0 * c->half_dx_km;
    while (c->idx < c->i1 && km[c->idx + 1] <= a)
        c->idx++;
    /* at rest the train leaves with the section's first traction notch */
    if (sim->s.at_rest && c->idx == c->i0 && !(r[c->idx].notch > 0)) {
        for (int i = c->i0; i <= c->i1; i++)
            if (r[i].notch > 0)
                return r[i].notch;
    }
    /* distance-weighted force of the log's controls over the step (traction at the
     * current speed, brake by the engine's law: sim_brake_N) */
    const Stock *st = sim->m.stock;
    /* most steps lie within one row's notch: no forces to weigh (the effort is the hot spot) */
    int mixed = 0;
    for (int i = c->idx + 1; i <= c->i1 && km[i] < b && !mixed; i++)
        mixed = r[i].notch != r[c->idx].notch;
    if (!mixed)
        return r[c->idx].notch;
    double v_kmh = sim->s.v_ms * 3.6, fsum = 0, mid = r[c->idx].notch, m = a + c->half_dx_km;
    for (int i = c->idx; i <= c->i1; i++) {
        double lo = i == c->idx ? a : km[i];
        if (lo >= b)
            break;
        double hi = i < c->i1 && km[i + 1] < b ? km[i + 1] : b;
        double n = r[i].notch;
        if (km[i] <= m)
            mid = n;
        double f = n > 0 ? stock_effort_kN(st, (int)(n + 0.5), v_kmh) * sim->m.tp.traction_share
                         : n < 0 ? -sim_brake_share(sim, -n) * st->brake_max_kN : 0;
        fsum += f * (hi - lo);
    }
    double fmean = fsum / (b - a);
    /* braking (or coasting) on balance: the brake position that does the same work;
     * traction on balance: the notch in force at the middle of the step */
    if (fmean <= 0)
        return fmean < 0 ? -sim_brake_position(sim, -fmean / st->brake_max_kN) : 0;
    return mid > 0 ? mid : 0;
}

/* Put sim at rest (or moving at v0) at km, clock at 0, past the stations behind it. */
static void place(Sim *sim, double km, double v0_kmh)
{
    sim_reset(sim);
    sim_place(sim, km, v0_kmh, 0);
}

static int run_section(Wb *wb, Sim *sim, int k, WbSectionResult *res, int *ntraj, double *idle_lps, WbStepFn fn,
                       void *ctx)
{
    const WbSection *sec = &wb->sec[k];
    /* a section that ends at rest ends with the arrival: a traction notch on its first row at
     * rest is the departure from there (a sparse log, or a trace's row at a stop, has no row
     * between the arrival and the departure), not a control of this section */
    int i1c = sec->i1;
    if (sec->ends_at_rest && i1c > sec->i0 && wb->lg->rows[i1c].notch > 0)
        i1c--;
    ReplayCtl rc = {wb, sec->i0, i1c, sec->i0, sim->m.dx_m / 2000.0};
    Controller c = {.name = "replay", .decide = replay_decide, .self = &rc};
    place(sim, sec->from_km, sec->v0_kmh);
    double *tr = wb->traj;
    int nt = 0;
    tr[0] = sim->s.x_m / 1000.0;
    tr[1] = sim->s.v_ms * 3.6;
    tr[2] = 0;
    tr[3] = 0;
    nt = 1;
    double limit_km = fmin(sec->to_km + 3.0, wb->line->length_km);
    res->status = 0;
    double t_last = 0, fuel_last = 0;
    for (int steps = 0; steps < wb->traj_cap - 2; steps++) {
        double x0 = sim->s.x_m;
        SimStatus st = sim_step(sim, c.decide(c.self, sim));
        if (sim->s.x_m == x0 && (st == SIM_NO_MOTION || st == SIM_STALLED)) {
            if (st == SIM_STALLED)
                res->status = 1;
            break;
        }
        /* the replay ignores the timetable: no dwell at a station it stops at */
        sim_skip_dwell(sim);
        if (fn)
            fn(ctx, k, sim);
        t_last = sim->s.t_s;
        fuel_last = sim->s.fuel_l;
        tr[4 * nt] = sim->s.x_m / 1000.0;
        tr[4 * nt + 1] = sim->s.v_ms * 3.6;
        tr[4 * nt + 2] = sim->s.t_s;
        tr[4 * nt + 3] = sim->s.fuel_l;
        nt++;
        if (st == SIM_FINISHED)
            break;
        if (sim->s.x_m / 1000.0 >= limit_km - 1e-9) {
            res->status = sec->ends_at_rest ? 2 : 0;
            break;
        }
        if (!sec->ends_at_rest && sim->s.x_m / 1000.0 >= sec->to_km)
            break;
    }
    res->t_model_s = t_last;
    res->fuel_model_l = fuel_last;
    res->stop_km_model = sim->s.x_m / 1000.0;
    if (!sec->ends_at_rest) {
        /* time to the log's last km */
        for (int j = 1; j < nt; j++)
            if (tr[4 * j] >= sec->to_km) {
                double f = (sec->to_km - tr[4 * (j - 1)]) / fmax(tr[4 * j] - tr[4 * (j - 1)], 1e-12);
                res->t_model_s = tr[4 * (j - 1) + 2] + f * (tr[4 * j + 2] - tr[4 * (j - 1) + 2]);
                break;
            }
    }
    /* the idle fuel of the model at rest where it stopped (the measured fuel runs to row i1,
     * after the arrival) */
    *idle_lps = 0;
    if (res->status == 0 && sim->s.at_rest) {
        double f0 = sim->s.fuel_l;
        sim_wait(sim, 1.0);
        *idle_lps = sim->s.fuel_l - f0;
    }
    *ntraj = nt;
    return 0;
}

/* ---- worst stretches ---- */

int wb_features(const Line *l, double a, double b, double curve_max_m, char out[][48], int max)
{
    int n = 0;
    double rmin = 0;
    for (int i = 0; i < l->ncurves; i++)
        if (l->curves[i].to_km > a && l->curves[i].from_km < b && (rmin == 0 || l->curves[i].radius_m < rmin))
            rmin = l->curves[i].radius_m;
    if (curve_max_m > 0 && rmin >= curve_max_m)
        rmin = 0; /* a curve that does not matter to the train (wb_curve_matters_m) */
    if (rmin > 0 && n < max)
        snprintf(out[n++], 48, "curve R %.0f m", rmin);
    for (int i = 0; i < l->ntunnels && n < max; i++)
        if (l->tunnels[i].to_km > a && l->tunnels[i].from_km < b)
            snprintf(out[n++], 48, "tunnel %.30s", l->tunnels[i].name);
    double g = b > a ? (line_altitude_m(l, b) - line_altitude_m(l, a)) / (b - a) : 0; /* m/km = ‰ */
    if (n < max)
        snprintf(out[n++], 48, "gradient %+.1f permille", g);
    for (int i = 0; i < l->nstations && n < max; i++)
        if (l->stations[i].stop && fabs(l->stations[i].km - a) < 0.3)
            snprintf(out[n++], 48, "start from %.30s", l->stations[i].name);
    return n;
}

double wb_curve_matters_m(const Stock *st)
{
    double v = 80.0, davis_kN = st->a_kN + st->b_kN_per_kmh * v + st->c_kN_per_kmh2 * v * v;
    /* Röckl 650/(R − 55) kg/t (R ≥ 300 m) × mass × g = davis / 10 */
    double R = 55.0 + 650.0 * st->mass_t * 9.80665e-3 / (0.1 * davis_kN);
    return R > 300.0 ? R : 300.0;
}

static void bin_add(WbBin *b, double e)
{
    b->n++;
    b->rmse_kmh += e * e; /* sums here, finished in bin_end */
    b->mean_kmh += e;
}

static void bin_grow(WbBin *b, double de, double dkm)
{
    b->grow_kmh_per_km += de; /* Σ Δerror here, divided by grow_km in bin_end */
    b->grow_km += dkm;
}

static void bin_end(WbBin *b)
{
    b->grow_kmh_per_km = b->grow_km > 0.05 ? b->grow_kmh_per_km / b->grow_km : NAN;
    if (b->n > 0) {
        b->rmse_kmh = sqrt(b->rmse_kmh / b->n);
        b->mean_kmh /= b->n;
    } else {
        b->rmse_kmh = b->mean_kmh = NAN;
    }
}

void wb_error_tables(const Wb *wb, const WbRun *run, WbBin band[WB_NBANDS], WbBin feat[WB_NFEATURES])
{
    const Line *l = wb->line;
    const MlogRow *r = wb->lg->rows;
    double rc = wb_curve_matters_m(wb->stock);
    memset(band, 0, WB_NBANDS * sizeof *band);
    memset(feat, 0, WB_NFEATURES * sizeof *feat);
    for (int q = 0; q < WB_NBANDS; q++) {
        band[q].from = 30.0 * q;
        band[q].to = q + 1 < WB_NBANDS ? 30.0 * (q + 1) : INFINITY;
        if (q + 1 < WB_NBANDS)
            snprintf(band[q].label, sizeof band[q].label, "%.0f-%.0f km/h", band[q].from, band[q].to);
        else
            snprintf(band[q].label, sizeof band[q].label, "%.0f+ km/h", band[q].from);
    }
    snprintf(feat[0].label, sizeof feat[0].label, "tunnel");
    snprintf(feat[1].label, sizeof feat[1].label, "curve R < %.0f m", rc);
    snprintf(feat[2].label, sizeof feat[2].label, "climb >= %g permille", WB_GRADE_PERMILLE);
    snprintf(feat[3].label, sizeof feat[3].label, "descent >= %g permille", WB_GRADE_PERMILLE);
    snprintf(feat[4].label, sizeof feat[4].label, "start (to %.0f km/h)", WB_BYTIME_KMH);
    snprintf(feat[5].label, sizeof feat[5].label, "elsewhere");
    for (int k = 0; k < wb->nsec; k++) {
        const WbSection *sec = &wb->sec[k];
        int start = sec->v0_kmh <= 0, prev_on = -1; /* prev_on: the features of the row before (bits) */
        for (int i = sec->i0; i <= sec->i1; i++) {
            double e = run->v_model_kmh[i] - r[i].speed_kmh, km = wb->km[i];
            if (!isfinite(e))
                continue;
            if (r[i].speed_kmh >= WB_BYTIME_KMH)
                start = 0;
            for (int q = 0; q < WB_NBANDS; q++)
                if (r[i].speed_kmh >= band[q].from && r[i].speed_kmh < band[q].to)
                    bin_add(&band[q], e);
            double R = line_radius_m(l, km), g = (line_altitude_m(l, km + 0.05) - line_altitude_m(l, km - 0.05)) / 0.1;
            int on[5] = {line_in_tunnel(l, km), R > 0 && R < rc, g >= WB_GRADE_PERMILLE, g <= -WB_GRADE_PERMILLE, start};
            int any = 0, bits = 0;
            for (int q = 0; q < 5; q++)
                if (on[q])
                    bin_add(&feat[q], e), any = 1, bits |= 1 << q;
            if (!any)
                bin_add(&feat[5], e), bits = 1 << 5;
            double ep = i > sec->i0 ? run->v_model_kmh[i - 1] - r[i - 1].speed_kmh : NAN;
            if (prev_on >= 0 && isfinite(ep) && r[i].speed_kmh >= WB_BYTIME_KMH && r[i - 1].speed_kmh >= WB_BYTIME_KMH)
                for (int q = 0; q < WB_NFEATURES; q++)
                    if (bits & prev_on & (1 << q))
                        bin_grow(&feat[q], e - ep, fabs(km - wb->km[i - 1]));
            prev_on = bits;
        }
    }
    for (int q = 0; q < WB_NBANDS; q++)
        bin_end(&band[q]);
    for (int q = 0; q < WB_NFEATURES; q++)
        bin_end(&feat[q]);
}

#define BIN_KM 0.5

static void find_worst(const Wb *wb, WbRun *run)
{
    const Line *l = wb->line;
    int nb = (int)ceil(l->length_km / BIN_KM) + 1;
    double *sum = calloc((size_t)nb * 4, sizeof *sum);
    if (!sum)
        return;
    double *cnt = sum + nb, *vsum = sum + 2 * nb, *used = sum + 3 * nb;
    int *nclass = calloc((size_t)nb * 3, sizeof *nclass); /* power, coast, brake */
    double *vmin = malloc((size_t)nb * 2 * sizeof *vmin);
    if (!nclass || !vmin) {
        free(sum);
        free(nclass);
        free(vmin);
        return;
    }
    double *vmaxb = vmin + nb;
    for (int b = 0; b < nb; b++)
        vmin[b] = 1e9, vmaxb[b] = 0;
    for (int i = 0; i < wb->lg->n; i++) {
        if (isnan(run->v_model_kmh[i]))
            continue;
        int b = (int)(wb->km[i] / BIN_KM);
        if (b < 0 || b >= nb)
            continue;
        double vm = wb->lg->rows[i].speed_kmh;
        sum[b] += run->v_model_kmh[i] - vm;
        cnt[b] += 1;
        vsum[b] += vm;
        vmin[b] = fmin(vmin[b], vm);
        vmaxb[b] = fmax(vmaxb[b], vm);
        double n = wb->lg->rows[i].notch;
        nclass[3 * b + (n > 0 ? 0 : n < 0 ? 2 : 1)]++;
    }
    run->nworst = 0;
    while (run->nworst < WB_MAX_WORST) {
        int best = -1;
        double bm = 0;
        for (int b = 0; b < nb; b++) {
            if (used[b] || cnt[b] < 3)
                continue;
            double m = fabs(sum[b] / cnt[b]);
            if (m > bm)
                bm = m, best = b;
        }
        if (best < 0 || bm < 0.05)
            break;
        double sign = sum[best] > 0 ? 1 : -1;
        int a = best, z = best;
        used[best] = 1;
        /* grow while the neighbours err the same way by at least half as much */
        while (z - a < 7) {
            int grew = 0;
            if (a > 0 && !used[a - 1] && cnt[a - 1] >= 3 && sign * sum[a - 1] / cnt[a - 1] >= 0.5 * bm)
                used[--a] = 1, grew = 1;
            if (z + 1 < nb && !used[z + 1] && cnt[z + 1] >= 3 && sign * sum[z + 1] / cnt[z + 1] >= 0.5 * bm)
                used[++z] = 1, grew = 1;
            if (!grew)
                break;
        }
        WbStretch *w = &run->worst[run->nworst++];
        double s = 0, c = 0, lo = 1e9, hi = 0;
        int cls[3] = {0, 0, 0};
        for (int b = a; b <= z; b++) {
            s += sum[b];
            c += cnt[b];
            lo = fmin(lo, vmin[b]);
            hi = fmax(hi, vmaxb[b]);
            for (int q = 0; q < 3; q++)
                cls[q] += nclass[3 * b + q];
        }
        w->from_km = a * BIN_KM;
        w->to_km = fmin((z + 1) * BIN_KM, l->length_km);
        w->mean_error_kmh = s / c;
        w->nfeatures = wb_features(l, w->from_km, w->to_km, wb_curve_matters_m(wb->stock), w->features, 6);
        snprintf(w->features[w->nfeatures++], 48, "speed %.0f-%.0f km/h", lo, hi);
        int q = cls[0] >= cls[1] && cls[0] >= cls[2] ? 0 : cls[1] >= cls[2] ? 1 : 2;
        static const char *const qn[] = {"notch: power", "notch: coast", "notch: brake"};
        snprintf(w->features[w->nfeatures++], 48, "%s", qn[q]);
    }
    free(sum);
    free(nclass);
    free(vmin);
}

/* ---- the replay ---- */

void wb_run_free(WbRun *run)
{
    if (!run)
        return;
    ED_FREE_ALL(run->sec, run->v_model_kmh, run->dt_model_s);
    memset(run, 0, sizeof *run);
}

/* The replay's trajectory tr (nt points of km, km/h, s, l, one per engine step) read as the log
 * writer samples a model run (motion.h, runlog.c): inside a step the Hermite cubic through its
 * ends, the fuel linear in time. */
static MotionStep traj_step(const double *tr, int j)
{
    return (MotionStep){tr[4 * j] * 1000.0, tr[4 * j + 1] / 3.6, tr[4 * j + 2],
                        tr[4 * (j + 1)] * 1000.0, tr[4 * (j + 1) + 1] / 3.6, tr[4 * (j + 1) + 2]};
}

/* At km: the model's time (s; NAN beyond where it came to rest, with speed 0) and speed. */
static double traj_at_km(const double *tr, int nt, double km, double *v_kmh)
{
    int lo = 0, hi = nt - 1;
    if (nt < 2 || km > tr[4 * hi] + 1e-12) {
        *v_kmh = 0;
        return NAN;
    }
    while (hi - lo > 1) { /* the step holding km: tr's km rises */
        int mid = (lo + hi) / 2;
        if (tr[4 * mid] < km)
            lo = mid;
        else
            hi = mid;
    }
    MotionStep m = traj_step(tr, lo);
    double v;
    double t = motion_at_x(&m, km * 1000.0, &v);
    *v_kmh = v * 3.6;
    return t;
}

/* At time t (s): the model's speed and fuel (at rest after its last point). */
static void traj_at_time(const double *tr, int nt, double t, double *v_kmh, double *fuel_l)
{
    int lo = 0, hi = nt - 1;
    if (nt < 2 || t >= tr[4 * hi + 2]) {
        *v_kmh = tr[4 * hi + 1];
        *fuel_l = tr[4 * hi + 3];
        return;
    }
    if (t <= 0) {
        *v_kmh = tr[1];
        *fuel_l = tr[3];
        return;
    }
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (tr[4 * mid + 2] < t)
            lo = mid;
        else
            hi = mid;
    }
    MotionStep m = traj_step(tr, lo);
    double x, v, dt = m.t1_s - m.t0_s;
    motion_at_time(&m, t, &x, &v);
    *v_kmh = v * 3.6;
    *fuel_l = tr[4 * lo + 3] + (dt > 0 ? (t - m.t0_s) / dt : 1) * (tr[4 * (lo + 1) + 3] - tr[4 * lo + 3]);
}

/* The sums over every section's rows that the run's figures take (wb_replay). */
typedef struct ReplaySums {
    double se, sy, syy;         /* speed: squared errors, measured speeds, their squares (km/h) */
    double tm, tmod, fm, fmod;  /* running time (s) and fuel (l), measured and model */
    int    cnt;
} ReplaySums;

/* The model's clock against the log's: a section from rest whose row i0 already moves, seconds
 * after the last row at rest (a sparse log), left between the two: when the model, from rest,
 * first runs at row i0's speed.  In a dense log the departure is row i0 (a shift of the clock
 * there would hide a slow start: starting resistance).  The offset (s), 0 when none. */
static double departure_offset_s(const MlogRow *r, const WbSection *sec, const double *tr, int nt)
{
    double t0 = r[sec->i0].time_s;
    if (!(sec->v0_kmh <= 0 && r[sec->i0].speed_kmh > 0 && sec->i0 > 0 && t0 - r[sec->i0 - 1].time_s > WB_SPARSE_S))
        return 0;
    double lo = 0, hi = sec->i0 > 0 ? t0 - r[sec->i0 - 1].time_s : 0, v, f;
    traj_at_time(tr, nt, hi, &v, &f);
    if (v <= r[sec->i0].speed_kmh)
        lo = hi;
    for (int it = 0; it < 60 && hi - lo > 1e-9; it++) {
        double mid = 0.5 * (lo + hi);
        traj_at_time(tr, nt, mid, &v, &f);
        if (v < r[sec->i0].speed_kmh)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* The model's speed and time at each row of the section, against the log's; the section's sum
 * of squared speed errors (the run's sums in *sum too). */
static double section_speeds(const Wb *wb, const WbSection *sec, const double *tr, int nt, double t_off, WbRun *run,
                             ReplaySums *sum)
{
    const MlogRow *r = wb->lg->rows;
    double t0 = r[sec->i0].time_s;
    double sse = 0;
    int by_time = 1;
    for (int i = sec->i0; i <= sec->i1; i++) {
        double vmod, tmodel = traj_at_km(tr, nt, wb->km[i], &vmod); /* NAN beyond where the model came to rest */
        double vm = r[i].speed_kmh;
        if (by_time) {
            /* the first slow metres of a start: compared at the same time after the
             * start, since there a metre of km error is a large speed difference */
            if (vm >= WB_BYTIME_KMH)
                by_time = 0;
            else if (sec->v0_kmh <= 0) {
                double fuel;
                traj_at_time(tr, nt, r[i].time_s - t0 + t_off, &vmod, &fuel);
            }
        }
        run->v_model_kmh[i] = vmod;
        run->dt_model_s[i] = tmodel - t_off - (r[i].time_s - t0);
        double e = vmod - vm;
        sse += e * e;
        sum->se += e * e;
        sum->sy += vm;
        sum->syy += vm * vm;
        sum->cnt++;
    }
    return sse;
}

/* The model's fuel over the rows' interval [i0, i1], as the log's: its counter at those times
 * (idling at rest after its stop); its running time from the departure offset. */
static void section_fuel(const MlogRow *r, const WbSection *sec, const double *tr, int nt, double t_off,
                         double idle_lps, WbSectionResult *res)
{
    double t0 = r[sec->i0].time_s;
    double v, f_a, f_b, t_b = r[sec->i1].time_s - t0 + t_off;
    traj_at_time(tr, nt, t_off, &v, &f_a);
    traj_at_time(tr, nt, t_b, &v, &f_b);
    if (t_b > tr[4 * (nt - 1) + 2])
        f_b += idle_lps * (t_b - tr[4 * (nt - 1) + 2]);
    res->fuel_model_l = f_b - f_a;
    res->t_model_s -= t_off;
}

/* Running time: the stop-to-stop time of the model would hang on the last metres of creep to
 * the stopping mark, which depend on the driver's last brake touches more than on the train;
 * so the time error is taken where the measured train last ran at WB_TIMING_KMH or more before
 * the stop, and the model's time is the measured one plus that error. */
static void section_time(const Mlog *lg, const WbSection *sec, const WbRun *run, WbSectionResult *res)
{
    if (!sec->ends_at_rest)
        return;
    int ie = -1;
    for (int i = sec->i1; i >= sec->i0; i--)
        if (lg->rows[i].speed_kmh >= WB_TIMING_KMH) {
            ie = i;
            break;
        }
    if (ie >= 0 && !isnan(run->dt_model_s[ie]))
        res->t_model_s = sec->t_meas_s + run->dt_model_s[ie];
}

/* The run's figures from the sums: speed RMSE and fit, time and fuel errors. */
static void replay_run_figures(const Mlog *lg, const ReplaySums *sum, WbFigures *f)
{
    double se = sum->se, sy = sum->sy, syy = sum->syy, tm = sum->tm, tmod = sum->tmod, fm = sum->fm,
           fmod = sum->fmod;
    int cnt = sum->cnt;
    f->nsamples = cnt;
    f->speed_rmse_kmh = sqrt(se / cnt);
    double var = syy - sy * sy / cnt;
    f->fit_pct = var > 0 ? 100.0 * (1.0 - sqrt(se) / sqrt(var)) : NAN;
    f->time_meas_s = tm;
    f->time_model_s = tmod;
    f->time_error_s = tmod - tm;
    f->time_error_pct = tm > 0 ? 100.0 * (tmod - tm) / tm : NAN;
    if (lg->has_fuel) {
        f->fuel_meas_l = fm;
        f->fuel_model_l = fmod;
        f->fuel_error_l = fmod - fm;
        f->fuel_error_pct = fm > 0 ? 100.0 * (fmod - fm) / fm : NAN;
    } else {
        f->fuel_meas_l = f->fuel_error_l = f->fuel_error_pct = NAN;
        f->fuel_model_l = fmod;
    }
}

/* Phases, section by section: the model's run (run_section), its clock against the log's
 * (departure_offset_s), the speeds (section_speeds), fuel (section_fuel) and running time
 * (section_time); then the run's figures (replay_run_figures) and its worst windows. */
int wb_replay(Wb *wb, const SimOptions *opt, int worst, WbRun *run, WbStepFn fn, void *ctx, EdError *err)
{
    memset(run, 0, sizeof *run);
    const Mlog *lg = wb->lg;
    int n = lg->n;
    run->sec = calloc((size_t)wb->nsec, sizeof *run->sec);
    run->v_model_kmh = malloc((size_t)n * sizeof *run->v_model_kmh);
    run->dt_model_s = malloc((size_t)n * sizeof *run->dt_model_s);
    if (!run->sec || !run->v_model_kmh || !run->dt_model_s) {
        wb_run_free(run);
        return ed_fail(err, lg->path, 0, "out of memory");
    }
    for (int i = 0; i < n; i++)
        run->v_model_kmh[i] = run->dt_model_s[i] = NAN;
    Sim *sim = &wb->sim;
    sim_set_effects(sim, opt ? &opt->effects : &wb->opt.effects);
    ReplaySums sum = {0};
    for (int k = 0; k < wb->nsec; k++) {
        const WbSection *sec = &wb->sec[k];
        WbSectionResult *res = &run->sec[k];
        int nt;
        double idle_lps;
        run_section(wb, sim, k, res, &nt, &idle_lps, fn, ctx);
        double t_off = departure_offset_s(lg->rows, sec, wb->traj, nt);
        double sse = section_speeds(wb, sec, wb->traj, nt, t_off, run, &sum);
        section_fuel(lg->rows, sec, wb->traj, nt, t_off, idle_lps, res);
        res->n = sec->i1 - sec->i0 + 1;
        res->rmse_kmh = sqrt(sse / res->n);
        section_time(lg, sec, run, res);
        sum.tm += sec->t_meas_s;
        sum.tmod += res->t_model_s;
        sum.fm += sec->fuel_meas_l;
        sum.fmod += res->fuel_model_l;
    }
    replay_run_figures(lg, &sum, &run->fig);
    if (worst)
        find_worst(wb, run);
    return 0;
}
