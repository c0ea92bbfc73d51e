#include "driver.h"

#include "csv.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void driver_defaults(DriverParams *p, DriverKind kind)
{
    p->kind = kind;
    p->f = kind == DRIVER_COAST ? 0.87 : 1.0;
    p->c = 0.75;
    p->decel_ms2 = kind == DRIVER_COAST ? 0.58 : 0.45;
    p->margin_kmh = 1.0;
}

int driver_parse(DriverParams *p, const char *model, const char *opts, char *why, size_t n)
{
    if (strcmp(model, "flatout") == 0)
        driver_defaults(p, DRIVER_FLATOUT);
    else if (strcmp(model, "coast") == 0)
        driver_defaults(p, DRIVER_COAST);
    else {
        snprintf(why, n, "unknown driver model '%s' (known: flatout, coast)", model);
        return -1;
    }
    if (!opts || !*opts)
        return 0;
    char buf[256];
    ed_strlcpy(buf, opts, sizeof buf);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        char *colon = strchr(tok, ':');
        double v;
        if (!colon || csv_parse_double(colon + 1, &v) < 0) {
            snprintf(why, n, "driver option '%s' is not key:number", tok);
            return -1;
        }
        *colon = '\0';
        if (strcmp(tok, "f") == 0 && v > 0.1 && v <= 1.0)
            p->f = v;
        else if (strcmp(tok, "c") == 0 && v > 0.05 && v <= 1.0)
            p->c = v;
        else if ((strcmp(tok, "d") == 0 || strcmp(tok, "D") == 0) && v >= 0.05 && v <= 2.0)
            p->decel_ms2 = v;
        else if (strcmp(tok, "margin") == 0 && v >= 0 && v <= 20)
            p->margin_kmh = v;
        else {
            snprintf(why, n, "driver option %s = %g is unknown or out of range (f 0.1…1, c 0.05…1, d 0.05…2 m/s², margin 0…20 km/h)",
                     tok, v);
            return -1;
        }
    }
    if (p->c > p->f)
        p->c = p->f;
    return 0;
}

double driver_brake_curve_ms(const Sim *sim, double x_m, double decel)
{
    return driver_brake_curve_margin_ms(sim, x_m, decel, 0);
}

double driver_brake_curve_margin_ms(const Sim *sim, double x_m, double decel, double margin_ms)
{
    const Model *m = &sim->m;
    double v0 = fmax(sim->s.v_ms, m->v_top_ms);
    double reach = v0 * v0 / (2.0 * decel) + m->dx_m + 50.0;
    /* lower limits ahead, the one starting at x_m included: the cells carry the line limit;
     * the stock's top speed is flat */
    int i0 = (int)(x_m / m->cell_m + 1e-9);
    int i1 = (int)((x_m + reach) / m->cell_m);
    if (i1 >= m->ncells)
        i1 = m->ncells - 1;
    /* v² = vc² + 2·decel·(xc − x_m) grows with xc, so within a run of cells of one limit the
     * run's first cell (or i0) is its lowest: one cell a run (RouteCell.limit_end), and one
     * sqrt of the least v² (sqrt is monotonic: the same figure as the least sqrt) */
    double best_w = INFINITY;
    for (int i = i0; i <= i1; i = m->cells[i].limit_end) {
        double xc = i * m->cell_m;
        double vc = fmax(m->cells[i].limit_kmh / 3.6 - margin_ms, 0);
        double w = vc * vc + 2.0 * decel * fmax(xc - x_m, 0);
        if (w < best_w)
            best_w = w;
    }
    double best = sqrt(best_w);
    /* the next scheduled stop */
    const Line *l = m->line;
    for (int i = sim->s.next_station; i < l->nstations; i++) {
        if (!l->stations[i].stop)
            continue;
        double xs = l->stations[i].km * 1000.0;
        double d = xs - x_m;
        double v = d > 0 ? sqrt(2.0 * decel * d) : 0;
        if (v < best)
            best = v;
        break;
    }
    return best;
}

/* Does a previewed step keep the driver's terms: under v_ms at its end and margin_kmh under
 * every limit on the way (a lower limit starting inside the step included, docs/physics.md)? */
static int step_keeps(const Sim *sim, const SimPreview *pv, double v_ms, double margin_kmh)
{
    return pv->v_ms <= v_ms && sim_step_excess_kmh(sim, sim->s.x_m, sim->s.v_ms, pv->x_m, pv->v_ms) <= -margin_kmh;
}

/* The least brake position (by bisection on previews, `iterations` halvings) whose step is ok;
 * the full brake when even that is not. */
typedef int (*BrakeOk)(const Sim *sim, const SimPreview *pv, const void *ctx);

static double least_brake(const Sim *sim, BrakeOk ok, const void *ctx, int iterations)
{
    double lo = 0, hi = sim_brake_position(sim, 1.0); /* the full brake */
    SimPreview pv;
    sim_preview(sim, -hi, &pv);
    if (!ok(sim, &pv, ctx))
        return -hi;
    for (int it = 0; it < iterations; it++) {
        double mid = 0.5 * (lo + hi);
        sim_preview(sim, -mid, &pv);
        if (ok(sim, &pv, ctx))
            hi = mid;
        else
            lo = mid;
    }
    return -hi;
}

typedef struct SpeedTerms { double v_ms, margin_kmh; } SpeedTerms;

static int slows_enough(const Sim *sim, const SimPreview *pv, const void *ctx)
{
    const SpeedTerms *t = ctx;
    return pv->status != SIM_MOVED || step_keeps(sim, pv, t->v_ms, t->margin_kmh);
}

/* The least brake whose step keeps the terms (under v_ms at its end, margin_kmh under the limits). */
static double brake_to_speed(const Sim *sim, double v_ms, double margin_kmh)
{
    SpeedTerms t = {v_ms, margin_kmh};
    return least_brake(sim, slows_enough, &t, 24);
}

static int stops_by(const Sim *sim, const SimPreview *pv, const void *ctx)
{
    (void)sim;
    return pv->status == SIM_STOPPED && pv->x_m <= *(const double *)ctx;
}

/* The least brake that brings the train to rest at or before xs. */
static double brake_to_stop(const Sim *sim, double xs)
{
    return least_brake(sim, stops_by, &xs, 30);
}

static double driver_decide(void *self, const Sim *sim)
{
    DriverCtl *c = self;
    const DriverParams *p = &c->p;
    const SimState *s = &sim->s;
    const Model *m = &sim->m;
    double x1 = sim_next_grid_m(sim, s->x_m);
    double km1 = x1 / 1000.0;
    double vmax1 = sim_max_kmh(sim, km1) / 3.6;
    double vmax_now = sim_max_kmh(sim, s->x_m / 1000.0) / 3.6;
    double hold = fmin(vmax1, vmax_now) - p->margin_kmh / 3.6;
    /* a stock's comfort limit ([limits] max_decel_ms2) below the driver's rate is what it can brake at */
    double rate = m->decel_max_ms2 > 0 && m->decel_max_ms2 < p->decel_ms2 ? m->decel_max_ms2 : p->decel_ms2;
    double curve = driver_brake_curve_margin_ms(sim, x1, DRIVER_BRAKE_AIM * rate, p->margin_kmh / 3.6);
    double v_allow = fmin(hold, curve);
    if (v_allow < 0)
        v_allow = 0;

    /* at rest at or just short of a stop: wait there (the engine serves the dwell) */
    if (s->at_rest && curve <= 0.5)
        return -m->stock->brake_max_position;

    /* the next scheduled stop within this step: the least brake that comes to rest by it */
    const Line *l = m->line;
    for (int i = s->next_station; i < l->nstations && !s->at_rest; i++) {
        if (!l->stations[i].stop)
            continue;
        double xs = l->stations[i].km * 1000.0;
        if (xs <= x1 + 1e-6 && xs > s->x_m - m->opt.stop_tolerance_m)
            return brake_to_stop(sim, xs);
        break;
    }
    /* braking: the next step would end above what the curves allow */
    SimPreview pv;
    sim_preview(sim, 0, &pv);
    double margin = 0.5 * p->margin_kmh;
    if (pv.status == SIM_MOVED && (pv.v_ms > v_allow + 0.05 || !step_keeps(sim, &pv, INFINITY, margin)))
        return brake_to_speed(sim, v_allow, margin);
    if ((pv.status == SIM_STOPPED || pv.status == SIM_NO_MOTION) && curve <= 0.5 && !s->at_rest)
        return 0;

    double target = v_allow;
    if (p->kind == DRIVER_COAST) {
        double vo = fmin(vmax1, vmax_now);
        double vt = fmin(p->f * vo, v_allow);
        double vc = p->c * vo;
        if (s->v_ms >= vt - 0.05)
            c->coasting = 1;
        else if (s->v_ms < vc)
            c->coasting = 0;
        if (c->coasting && !s->at_rest)
            return 0;
        target = vt;
    }
    /* the highest notch whose step ends at or under the target */
    for (int n = STOCK_NOTCHES; n >= 1; n--) {
        sim_preview(sim, n, &pv);
        if (pv.status == SIM_STALLED && n == STOCK_NOTCHES)
            return n; /* let the engine report the stall */
        /* under the target at the step's end, and under every limit on the way (docs/physics.md) */
        if (step_keeps(sim, &pv, target + 1e-9, margin))
            return n;
    }
    /* standing, with a target too low for a whole step in any notch (a yard limit,
     * a very slow stock): start in notch 1 all the same, or the train never leaves */
    return s->at_rest && target > 0 ? 1 : 0;
}

Controller driver_controller(DriverCtl *ctl, const DriverParams *p)
{
    ctl->p = *p;
    ctl->coasting = 0;
    return (Controller){.name = p->kind == DRIVER_COAST ? "coast" : "flatout", .decide = driver_decide, .self = ctl};
}

SimStatus driver_run(Sim *sim, DriverKind kind, SimRowFn row_fn, void *row_ctx)
{
    DriverParams p;
    driver_defaults(&p, kind);
    DriverCtl dc;
    Controller c = driver_controller(&dc, &p);
    return sim_run(sim, &c, row_fn, row_ctx);
}
