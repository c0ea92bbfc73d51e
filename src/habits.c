/* habits.c — a driver's habits from one run, and the 004 driver model fitted to it.  See habits.h. */
#include "habits.h"

#include "mlog.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define AT_REST_KMH 0.05 /* debrief.c's rest */
#define NOTCH_EPS   0.25 /* |notch| below this is coasting (debrief.c) */
#define MOVING_KMH  5.0  /* a transition at lower speeds is a start or a stop, not a habit */
#define KM_EPS      0.0005

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double habits_median_sd(double *v, int n, double *sd)
{
    *sd = NAN;
    if (n <= 0)
        return NAN;
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    double m = 0, s2 = 0;
    for (int i = 0; i < n; i++)
        m += v[i];
    m /= n;
    for (int i = 0; i < n; i++)
        s2 += (v[i] - m) * (v[i] - m);
    if (n > 1)
        *sd = sqrt(s2 / (n - 1));
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Median of v[n] (sorted here) and its standard error (a median's 1.2533 σ/√n) into *med, *se. */
static void median_se(double *v, int n, double *med, double *se)
{
    double sd;
    *med = habits_median_sd(v, n, &sd);
    *se = isfinite(sd) ? 1.2533 * sd / sqrt((double)n) : NAN;
}

static int is_coast(double notch) { return fabs(notch) < NOTCH_EPS; }
static int is_traction(double notch) { return notch >= NOTCH_EPS; }
static int is_brake(double notch) { return notch <= -NOTCH_EPS; }

/* The rest the timetable asks at station st for a train that came to rest at arrive_s (s since
 * the origin's departure): up to its departure, at least the engine's shortest dwell. */
static double dwell_allowed_s(const Sim *sim, int st, double arrive_s)
{
    const Line *l = sim->m.line;
    const LineStation *o = line_origin(l);
    double dep = l->stations[st].has_depart ? l->stations[st].depart_s - o->depart_s : arrive_s;
    double allowed = dep - arrive_s;
    return allowed > sim->m.opt.min_dwell_s ? allowed : sim->m.opt.min_dwell_s;
}

/* The scheduled stop within the stop tolerance of km, -1 when none. */
static int stop_at(const Line *l, double km, double tol_km)
{
    for (int i = 0; i < l->nstations; i++)
        if (l->stations[i].stop && fabs(l->stations[i].km - km) <= tol_km + KM_EPS)
            return i;
    return -1;
}

/* habits_measure's walk over the drive: the samples it collects (traction → coast shares vt,
 * power-again shares cb, braking phases' rates br, the current phase's step rates), the
 * distance under each control, and the rest being timed. */
typedef struct HabitWalk {
    double *vt, *cb, *br, *step;
    int     nvt, ncb, nbr, nstep;
    double  dist_full, dist_part, dist_coast, dist_brake;
    int     b0; /* start of the braking phase, -1 outside one */
    double  rest_s, rest_arrive;
    int     rest_station, resting;
} HabitWalk;

/* At point i: the share of the limit where traction gives way to coasting (vt) and where the
 * driver powers again (cb: at the first point under c × limit, c lies between this point's
 * share and the one before; the middle). */
static void walk_shares(const Sim *sim, const DrivePt *d, int i, HabitWalk *w)
{
    const DrivePt *p = &d[i];
    double lim = sim_max_kmh(sim, p->km);
    if (lim > 0 && is_traction(d[i - 1].notch) && is_coast(p->notch))
        w->vt[w->nvt++] = p->speed_kmh / lim;
    double lim0 = sim_max_kmh(sim, d[i - 1].km);
    if (lim > 0 && lim0 > 0 && is_coast(d[i - 1].notch) && is_traction(p->notch) && d[i - 1].speed_kmh > MOVING_KMH)
        w->cb[w->ncb++] = 0.5 * (p->speed_kmh / lim + d[i - 1].speed_kmh / lim0);
}

/* Braking phases: a brake position while moving, to where it ends; each step's rate
 * (v0² − v1²)/2Δx where the speed falls (a brake held to keep a limit downhill does not); a
 * phase of 3 steps or more over HABITS_BRAKE_MIN_KM gives its median rate. */
static void walk_braking(const DrivePt *d, int n, int i, int moving, HabitWalk *w)
{
    const DrivePt *p = &d[i];
    int braking = moving && is_brake(p->notch) && i + 1 < n;
    if (braking) {
        if (w->b0 < 0) {
            w->b0 = i;
            w->nstep = 0;
        }
        double dk = (d[i + 1].km - p->km) * 1000.0;
        double v0 = p->speed_kmh / 3.6, v1 = d[i + 1].speed_kmh / 3.6;
        double rate = dk > 1.0 ? (v0 * v0 - v1 * v1) / (2.0 * dk) : 0;
        if (rate > HABITS_BRAKE_MIN_MS2 && d[i + 1].speed_kmh > AT_REST_KMH)
            w->step[w->nstep++] = rate;
    }
    if (!braking && w->b0 >= 0) {
        int ns = w->nstep;
        if (ns >= 3 && p->km - d[w->b0].km >= HABITS_BRAKE_MIN_KM) {
            qsort(w->step, (size_t)ns, sizeof *w->step, cmp_double);
            w->br[w->nbr++] = ns % 2 ? w->step[ns / 2] : 0.5 * (w->step[ns / 2 - 1] + w->step[ns / 2]);
        }
        w->b0 = -1;
    }
}

/* From point i to i + 1 while moving: the distance under each control, the time over the limit. */
static void walk_controls(const Sim *sim, const DrivePt *d, int i, HabitWalk *w, RunHabits *h)
{
    const DrivePt *p = &d[i];
    double dk = d[i + 1].km - p->km, dt = d[i + 1].time_s - p->time_s;
    if (p->notch >= STOCK_NOTCHES - NOTCH_EPS)
        w->dist_full += dk;
    else if (is_traction(p->notch))
        w->dist_part += dk;
    else if (is_coast(p->notch))
        w->dist_coast += dk;
    else
        w->dist_brake += dk;
    double lim = sim_max_kmh(sim, p->km);
    if (fmax(p->speed_kmh, d[i + 1].speed_kmh) > lim + 0.5)
        h->over_limit_s += dt;
}

/* Rests: consecutive points at rest at one place; a rest's time over what its stop allows
 * (none away from a stop; the terminus and the start not counted) is idling. */
static void walk_rests(const Sim *sim, const DrivePt *d, int n, int i, int moving, double tol_km, HabitWalk *w,
                       RunHabits *h)
{
    const Line *l = sim->m.line;
    const DrivePt *p = &d[i];
    double dk = d[i + 1].km - p->km, dt = d[i + 1].time_s - p->time_s;
    int rest_step = !moving && d[i + 1].speed_kmh <= AT_REST_KMH && dk < KM_EPS;
    if (rest_step) {
        if (!w->resting) {
            w->resting = 1;
            w->rest_s = 0;
            w->rest_arrive = p->time_s;
            w->rest_station = stop_at(l, p->km, tol_km);
        }
        w->rest_s += dt;
    }
    if (w->resting && (!rest_step || i + 2 == n)) {
        w->resting = 0;
        int terminus = l->nstations > 0 && w->rest_station == l->nstations - 1;
        if (!terminus && p->km > KM_EPS) {
            double allowed = w->rest_station >= 0 ? dwell_allowed_s(sim, w->rest_station, w->rest_arrive) : 0;
            if (w->rest_s > allowed + 1.0)
                h->idle_extra_s += w->rest_s - allowed;
        }
    }
}

/* The walk's samples summed up: the shares of distance under each control; Vt, the highest
 * third of the traction → coast shares (a coast that starts early for a lower limit ahead, or
 * a stop, is no cruise); the power-again share and the braking rate: medians, standard errors. */
static void walk_figures(HabitWalk *w, RunHabits *h)
{
    double moving_km = w->dist_full + w->dist_part + w->dist_coast + w->dist_brake;
    if (moving_km > 0) {
        h->share_full = w->dist_full / moving_km;
        h->share_part = w->dist_part / moving_km;
        h->share_coast = w->dist_coast / moving_km;
        h->share_brake = w->dist_brake / moving_km;
    }
    int nvt = w->nvt;
    qsort(w->vt, (size_t)nvt, sizeof *w->vt, cmp_double);
    int top = nvt - (nvt + 2) / 3;
    median_se(w->vt + top, nvt - top, &h->vt_share, &h->vt_se);
    h->n_vt = nvt - top;
    qsort(w->cb, (size_t)w->ncb, sizeof *w->cb, cmp_double);
    median_se(w->cb, w->ncb, &h->coast_below, &h->coast_below_se);
    h->n_cb = w->ncb;
    qsort(w->br, (size_t)w->nbr, sizeof *w->br, cmp_double);
    median_se(w->br, w->nbr, &h->brake_rate_ms2, &h->brake_rate_se);
    h->n_brake = w->nbr;
}

/* Against the plan, section by section: the mean offsets of the coast and brake points, the
 * sections where the plan coasts and the run does not. */
static void habits_vs_plan(const DebriefSection *sec, int nsec, RunHabits *h)
{
    double co = 0, bo = 0;
    for (int k = 0; k < nsec; k++) {
        const DebriefSection *s = &sec[k];
        if (!s->covered)
            continue;
        if (isfinite(s->coast_km) && isfinite(s->plan_coast_km)) {
            co += s->coast_km - s->plan_coast_km;
            h->n_coast_sections++;
        } else if (isfinite(s->plan_coast_km))
            h->n_no_coast++;
        if (isfinite(s->brake_km) && isfinite(s->plan_brake_km)) {
            bo += s->brake_km - s->plan_brake_km;
            h->n_brake_sections++;
        }
    }
    h->coast_offset_m = h->n_coast_sections ? 1000.0 * co / h->n_coast_sections : NAN;
    h->brake_offset_m = h->n_brake_sections ? 1000.0 * bo / h->n_brake_sections : NAN;
}

/* The arrival at the terminus: the timetable's running time less the run's (NAN when the run
 * did not reach it or it has no arrival). */
static double arrival_margin_s(const Line *l, const DrivePt *d, int n, double tol_km)
{
    if (n > 0 && l->nstations > 1) {
        const LineStation *t = line_terminus(l), *o = line_origin(l);
        if (d[n - 1].km >= t->km - tol_km && t->has_arrive) {
            double arr = d[n - 1].time_s;
            for (int i = n - 1; i > 0 && d[i - 1].speed_kmh <= AT_REST_KMH && d[i - 1].km >= t->km - tol_km; i--)
                arr = d[i - 1].time_s;
            return (t->arrive_s - o->depart_s) - arr;
        }
    }
    return NAN;
}

/* Phases: one walk over the points (walk_shares, walk_braking, walk_controls, walk_rests), its
 * figures (walk_figures), the sections against the plan (habits_vs_plan), the arrival. */
int habits_measure(const Sim *sim, const DrivePt *d, int n, const DebriefSection *sec, int nsec, RunHabits *h)
{
    memset(h, 0, sizeof *h);
    if (n < 0)
        n = 0;
    size_t nb = (size_t)(n > 0 ? n : 1);
    HabitWalk w = {.vt = malloc(sizeof(double) * nb), .cb = malloc(sizeof(double) * nb),
                   .br = malloc(sizeof(double) * nb), .step = malloc(sizeof(double) * nb), /* a phase's step rates */
                   .b0 = -1, .rest_station = -1};
    double tol_km = sim->m.opt.stop_tolerance_m / 1000.0;
    for (int i = 0; i < n; i++) {
        const DrivePt *p = &d[i];
        int moving = p->speed_kmh > AT_REST_KMH;
        if (i > 0 && moving && p->speed_kmh > MOVING_KMH)
            walk_shares(sim, d, i, &w);
        walk_braking(d, n, i, moving, &w);
        if (i + 1 < n) {
            if (moving || d[i + 1].speed_kmh > AT_REST_KMH)
                walk_controls(sim, d, i, &w, h);
            walk_rests(sim, d, n, i, moving, tol_km, &w, h);
        }
    }
    walk_figures(&w, h);
    free(w.step);
    free(w.vt);
    free(w.cb);
    free(w.br);
    habits_vs_plan(sec, nsec, h);
    h->arrival_margin_s = arrival_margin_s(sim->m.line, d, n, tol_km);
    return 0;
}

/* ---- the 004 driver model ---- */

typedef struct PtBuf {
    DrivePt *p;
    int      n, cap, failed;
} PtBuf;

static int collect_row(void *ctx, const Sim *sim, const SimRow *row)
{
    (void)sim;
    PtBuf *b = ctx;
    if (b->failed)
        return 0;
    if (b->n == b->cap) {
        int cap = b->cap ? 2 * b->cap : 1024;
        DrivePt *q = realloc(b->p, sizeof *q * (size_t)cap);
        if (!q) {
            b->failed = 1;
            return 0;
        }
        b->p = q;
        b->cap = cap;
    }
    b->p[b->n++] = (DrivePt){row->km, row->time_s, row->speed_kmh, row->notch, row->fuel_l};
    return 0;
}

int habits_points_from_log(const Mlog *lg, DrivePt **out)
{
    *out = malloc(sizeof **out * (size_t)(lg->n > 0 ? lg->n : 1));
    if (!*out)
        return -1;
    for (int i = 0; i < lg->n; i++) {
        const MlogRow *r = &lg->rows[i];
        (*out)[i] = (DrivePt){r->km, r->time_s - lg->rows[0].time_s, r->speed_kmh, r->notch,
                              lg->has_fuel ? r->fuel_l : NAN};
    }
    return lg->n;
}

double habits_rmse_kmh(const DrivePt *d, int nd, const DrivePt *s, int ns)
{
    double sum = 0;
    long cnt = 0;
    int j = 0;
    for (int i = 0; i < nd && ns > 1; i++) {
        if (d[i].speed_kmh <= AT_REST_KMH)
            continue;
        while (j + 2 < ns && s[j + 1].km <= d[i].km)
            j++;
        double a = s[j].km, b = s[j + 1].km, v;
        if (b - a > 1e-9) {
            double t = (d[i].km - a) / (b - a);
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            v = s[j].speed_kmh + t * (s[j + 1].speed_kmh - s[j].speed_kmh);
        } else
            v = s[j + 1].speed_kmh;
        sum += (v - d[i].speed_kmh) * (v - d[i].speed_kmh);
        cnt++;
    }
    return cnt ? sqrt(sum / cnt) : NAN;
}

/* Replay p on sim against drv: rmse, time error and fuel into f. -1 when out of memory. */
static int replay_model(Sim *sim, const DriverParams *p, const DrivePt *drv, int nd, DriverFit *f)
{
    PtBuf b = {0};
    DriverCtl dc;
    Controller c = driver_controller(&dc, p);
    sim_reset(sim);
    sim_run(sim, &c, collect_row, &b);
    if (b.failed) {
        free(b.p);
        return -1;
    }
    memset(f, 0, sizeof *f); /* the whole fit: the caller copies it (standard errors: not measured here) */
    f->vt_se = f->c_se = f->d_se = NAN;
    f->p = *p;
    f->rmse_kmh = habits_rmse_kmh(drv, nd, b.p, b.n);
    f->time_error_s = b.n && nd ? b.p[b.n - 1].time_s - drv[nd - 1].time_s : NAN;
    f->fuel_l = sim->s.fuel_l;
    free(b.p);
    return 0;
}

int habits_fit_driver(Sim *sim, const RunHabits *h, const DrivePt *drv, int nd, DriverFit *out)
{
    memset(out, 0, sizeof *out);
    out->vt_se = out->c_se = out->d_se = NAN;
    out->rmse_kmh = out->time_error_s = out->fuel_l = NAN;
    if (!isfinite(h->brake_rate_ms2) && !isfinite(h->vt_share))
        return -1;
    DriverParams flat, coast;
    driver_defaults(&flat, DRIVER_FLATOUT);
    driver_defaults(&coast, DRIVER_COAST);
    if (isfinite(h->brake_rate_ms2)) {
        double d = h->brake_rate_ms2 / DRIVER_BRAKE_AIM;
        d = d < 0.05 ? 0.05 : d > 2.0 ? 2.0 : d;
        flat.decel_ms2 = coast.decel_ms2 = d;
    }
    if (isfinite(h->vt_share))
        coast.f = h->vt_share < 0.1 ? 0.1 : h->vt_share > 1.0 ? 1.0 : h->vt_share;
    if (isfinite(h->coast_below))
        coast.c = h->coast_below < 0.05 ? 0.05 : h->coast_below;
    if (coast.c > coast.f)
        coast.c = coast.f;
    /* a driver who coasts below the limit and powers again below it is a `coast` driver; one
     * who holds the limit (cruise share near 1, no coasting below it) may be either: try both */
    int try_coast = isfinite(h->vt_share), try_flat = !isfinite(h->vt_share) || h->vt_share > 0.97;
    DriverFit fc, ff;
    int have = 0;
    if (try_coast && replay_model(sim, &coast, drv, nd, &fc) == 0) {
        *out = fc;
        have = 1;
    }
    if (try_flat && replay_model(sim, &flat, drv, nd, &ff) == 0 && (!have || ff.rmse_kmh < out->rmse_kmh)) {
        *out = ff;
        have = 1;
    }
    if (!have)
        return -1;
    out->d_se = isfinite(h->brake_rate_se) ? h->brake_rate_se / DRIVER_BRAKE_AIM : NAN;
    if (out->p.kind == DRIVER_COAST) {
        out->vt_se = h->vt_se;
        out->c_se = h->coast_below_se;
    }
    return 0;
}
