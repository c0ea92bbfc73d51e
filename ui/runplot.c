#include "runplot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void range(const RpSeries *s, int axis, const RpGraph *g, double *lo, double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    for (int k = 0; k < g->ns; k++) {
        if (s[k].axis != axis)
            continue;
        for (int i = 0; i < s[k].n; i++) {
            if (!isfinite(s[k].y[i]))
                continue;
            *lo = fmin(*lo, s[k].y[i]);
            *hi = fmax(*hi, s[k].y[i]);
        }
    }
    if (!isfinite(*lo)) {
        *lo = 0;
        *hi = 1;
    }
    if (*hi - *lo < 1e-9)
        *hi = *lo + 1;
}

void runplot_xlabel(const RpGraph *g, double x, char *buf, int n)
{
    if (g->xclock) {
        long t = (long)floor(x + 0.5);
        snprintf(buf, (size_t)n, "%02ld:%02ld", (t / 3600) % 100, (t / 60) % 60);
    } else {
        snprintf(buf, (size_t)n, "%.1f km", x);
    }
}

/* A graph over the line, 0 … length_km, with two y axes labelled y0 and y1. */
static RpGraph *km_graph(RpGraph *g, const char *title, const char *y0, const char *y1, double length_km)
{
    g->title = title;
    g->xlabel = "km";
    g->ylabel[0] = y0;
    g->ylabel[1] = y1;
    g->naxes = 2;
    g->x0 = 0;
    g->x1 = length_km;
    return g;
}

int runplot_build(RunPlot *p, const Sim *sim, const SimRow *rows, int n)
{
    return runplot_build_plan(p, sim, rows, n, NULL, 0);
}

/* The plan's series on graph g: x and y of each point by field (time of day or km, and the
 * value), dashed in palette colour 2. */
static void plan_series(RpGraph *g, const char *name, int axis, RpStyle style, const DrivePt *plan, int np,
                        double *x, double *y, double t0, int what)
{
    if (np <= 0)
        return;
    for (int i = 0; i < np; i++) {
        x[i] = what == 0 ? t0 + plan[i].time_s : plan[i].km;
        y[i] = what == 0 ? plan[i].km : what == 1 ? plan[i].speed_kmh : what == 2 ? plan[i].notch : plan[i].fuel_l;
    }
    g->s[g->ns++] = (RpSeries){name, axis, style, 2, np, x, y, 1};
}

/* The next k values of the run plot's buffer (*b moves past them). */
static double *take(double **b, int k)
{
    double *x = *b;
    *b += k;
    return x;
}

/* The plan (npl points, none without a plan) on the graphs, its x and y arrays taken from the
 * buffer, x first. */
typedef struct RpPlan {
    const DrivePt *pts;
    int            n;
} RpPlan;

static void plan_on(RpGraph *g, double **b, const RpPlan *pl, const char *name, int axis, RpStyle style, double t0,
                    int which)
{
    double *px = take(b, pl->n), *py = take(b, pl->n);
    plan_series(g, name, axis, style, pl->pts, pl->n, px, py, t0, which);
}

/* Graph 1, time–distance: the timetable, the run and the plan against the time of day. */
static void graph_time_distance(RpGraph *g, double **b, const Sim *sim, const SimRow *rows, int n, const RpPlan *pl)
{
    const Line *l = sim->m.line;
    int nst = l->nstations;
    g->title = "time-distance: actual and timetable";
    g->xlabel = "time of day";
    g->ylabel[0] = "km";
    g->xclock = 1;
    g->naxes = 1;
    double *sx = take(b, 2 * nst), *sy = take(b, 2 * nst);
    int ns = 0;
    for (int i = 0; i < nst; i++) {
        const LineStation *s = &l->stations[i];
        if (s->has_arrive) {
            sx[ns] = s->arrive_s;
            sy[ns++] = s->km;
        }
        if (s->has_depart) {
            sx[ns] = s->depart_s;
            sy[ns++] = s->km;
        }
    }
    g->s[g->ns++] = (RpSeries){"timetable", 0, RP_LINE, 1, ns, sx, sy, 0};
    double *tx = take(b, n), *ty = take(b, n);
    for (int i = 0; i < n; i++) {
        tx[i] = sim->origin_depart_s + rows[i].time_s;
        ty[i] = rows[i].km;
    }
    g->s[g->ns++] = (RpSeries){"actual", 0, RP_LINE, 0, n, tx, ty, 0};
    plan_on(g, b, pl, "plan", 0, RP_LINE, sim->origin_depart_s, 0);
    g->x0 = fmin(ns ? sx[0] : tx[0], n ? tx[0] : INFINITY);
    g->x1 = fmax(ns ? sx[ns - 1] : 0, n ? tx[n - 1] : 0);
    if (!(g->x1 > g->x0))
        g->x1 = g->x0 + 60;
    g->y0[0] = 0;
    g->y1[0] = l->length_km;
}

/* Graph 2: speed and maximum speed over the profile (0 … the top speed or the run's highest). */
static void graph_speed(RpGraph *g, double **b, const Sim *sim, const SimRow *rows, int n, const RpPlan *pl,
                        const RpSeries *alt)
{
    const Line *l = sim->m.line;
    g = km_graph(g, "speed and maximum speed over the profile", "km/h", "altitude m", l->length_km);
    g->s[g->ns++] = *alt;
    double *mx = take(b, n), *my = take(b, n), *vx = take(b, n), *vy = take(b, n);
    for (int i = 0; i < n; i++) {
        mx[i] = vx[i] = rows[i].km;
        my[i] = rows[i].max_kmh;
        vy[i] = rows[i].speed_kmh;
    }
    g->s[g->ns++] = (RpSeries){"max speed", 0, RP_STAIRS, 1, n, mx, my, 0};
    g->s[g->ns++] = (RpSeries){"speed", 0, RP_LINE, 0, n, vx, vy, 0};
    plan_on(g, b, pl, "plan speed", 0, RP_LINE, 0, 1);
    g->y0[0] = 0;
    g->y1[0] = sim->m.stock->max_speed_kmh;
    for (int i = 0; i < n; i++)
        g->y1[0] = fmax(g->y1[0], rows[i].speed_kmh);
}

/* Graph 3: the notch (brake < 0) over the profile, −brake … 6. */
static void graph_notch(RpGraph *g, double **b, const Sim *sim, const SimRow *rows, int n, const RpPlan *pl,
                        const RpSeries *alt)
{
    g = km_graph(g, "notch (brake < 0) over the profile", "notch", "altitude m", sim->m.line->length_km);
    g->s[g->ns++] = *alt;
    double *nx = take(b, n), *ny = take(b, n);
    for (int i = 0; i < n; i++) {
        nx[i] = rows[i].km;
        ny[i] = rows[i].notch; /* the control over the step from this row's km */
    }
    g->s[g->ns++] = (RpSeries){"notch", 0, RP_STAIRS, 0, n, nx, ny, 0};
    plan_on(g, b, pl, "plan notch", 0, RP_STAIRS, 0, 2);
    g->y0[0] = -sim->m.stock->brake_max_position;
    g->y1[0] = STOCK_NOTCHES;
}

/* Graph 4: fuel flow and cumulative fuel. */
static void graph_fuel(RpGraph *g, double **b, const Sim *sim, const SimRow *rows, int n, const RpPlan *pl)
{
    const Stock *st = sim->m.stock;
    g = km_graph(g, "fuel flow and cumulative fuel", "l/h", "fuel l", sim->m.line->length_km);
    double *fx = take(b, n), *fy = take(b, n), *cx = take(b, n), *cy = take(b, n);
    for (int i = 0; i < n; i++) {
        fx[i] = cx[i] = rows[i].km;
        fy[i] = rows[i].fuel_lph_engine * st->engines;
        cy[i] = rows[i].fuel_l;
    }
    g->s[g->ns++] = (RpSeries){"fuel flow l/h", 0, RP_STAIRS, 0, n, fx, fy, 0};
    g->s[g->ns++] = (RpSeries){"cumulative l", 1, RP_LINE, 1, n, cx, cy, 0};
    plan_on(g, b, pl, "plan cumulative l", 1, RP_LINE, 0, 3);
}

/* The y ranges of graphs 2-4 from their series (speed's and the notch's set by their graphs):
 * the altitude padded, fuel from 0 with 5 % above. */
static void graph_ranges(RunPlot *p)
{
    for (int k = 1; k < RP_GRAPHS; k++) {
        RpGraph *g = &p->g[k];
        double lo, hi;
        for (int a = 0; a < g->naxes; a++) {
            range(g->s, a, g, &lo, &hi);
            if (k == 1 && a == 0)
                continue; /* speed: 0 … top speed, set above */
            if (k == 2 && a == 0)
                continue; /* notch: −brake … 6 */
            double pad = a == 1 && k != 3 ? 0.1 * (hi - lo) + 5 : 0;
            g->y0[a] = k == 3 ? 0 : lo - pad;
            g->y1[a] = k == 3 ? hi * 1.05 : hi + pad * 0.5;
        }
    }
}

/* Phases: one buffer for every series; the altitude profile, shared by three graphs (the same
 * arrays); the four graphs (graph_time_distance, graph_speed, graph_notch, graph_fuel); their
 * ranges (graph_ranges). */
int runplot_build_plan(RunPlot *p, const Sim *sim, const SimRow *rows, int n, const DrivePt *plan, int np)
{
    memset(p, 0, sizeof *p);
    const Line *l = sim->m.line;
    int nst = l->nstations;
    RpPlan pl = {plan, plan ? np : 0};
    int npr = l->nprofile;
    size_t need = (size_t)n * 12 + (size_t)nst * 4 + (size_t)npr * 6 + (size_t)pl.n * 8 + 16;
    p->buf = calloc(need, sizeof *p->buf);
    if (!p->buf)
        return -1;
    double *b = p->buf;
    double *ax = take(&b, npr), *ay = take(&b, npr);
    for (int i = 0; i < npr; i++) {
        ax[i] = l->profile[i].km;
        ay[i] = l->profile[i].altitude_m;
    }
    RpSeries alt = {"altitude m", 1, RP_LINE, 3, npr, ax, ay, 0};
    graph_time_distance(&p->g[0], &b, sim, rows, n, &pl);
    graph_speed(&p->g[1], &b, sim, rows, n, &pl, &alt);
    graph_notch(&p->g[2], &b, sim, rows, n, &pl, &alt);
    graph_fuel(&p->g[3], &b, sim, rows, n, &pl);
    graph_ranges(p);
    return 0;
}

void runplot_part(RunPlot *p, const Line *l, int from, int to)
{
    const LineStation *a = &l->stations[from], *b = &l->stations[to];
    RpGraph *g = &p->g[0]; /* time–distance: from a's departure to b's arrival or the drive's end */
    g->x0 = a->depart_s;
    g->x1 = b->arrive_s;
    for (int k = 1; k < g->ns; k++) /* s[0] the timetable, then the drives */
        if (g->s[k].n > 0)
            g->x1 = fmax(g->x1, g->s[k].x[g->s[k].n - 1]);
    if (!(g->x1 > g->x0))
        g->x1 = g->x0 + 60;
    g->y0[0] = a->km;
    g->y1[0] = b->km;
    for (int k = 1; k < RP_GRAPHS; k++) {
        p->g[k].x0 = a->km;
        p->g[k].x1 = b->km;
    }
}

void runplot_free(RunPlot *p)
{
    if (!p)
        return;
    free(p->buf);
    p->buf = NULL;
}

Plot *runplot_chart(const RunPlot *rp, const char *title)
{
    static const unsigned palette[4] = {0x0d59bf, 0xd9261a, 0x1a9933, 0x8c8c8c};
    Plot *p = plot_new(title, "");
    if (!p)
        return NULL;
    plot_columns(p, 2);
    for (int k = 0; k < RP_GRAPHS; k++) {
        const RpGraph *g = &rp->g[k];
        int pn = plot_panel(p, g->ylabel[0], 1.0);
        PlotAxes ax = {g->title, g->xlabel, g->naxes == 2 ? g->ylabel[1] : NULL, g->xclock, g->x0, g->x1,
                       {g->y0[0], g->y0[1]}, {g->y1[0], g->y1[1]}};
        if (pn < 0 || plot_axes(p, pn, &ax) < 0) {
            plot_free(p);
            return NULL;
        }
        for (int i = 0; i < g->ns; i++) {
            const RpSeries *s = &g->s[i];
            int fill = s->color == 3; /* the profile: a light filled area behind */
            if (plot_line(p, pn, s->name, s->x, s->y, s->n, palette[s->color], s->color == 1 ? 1.2 : 1.6, s->dashed) < 0
                || plot_style(p, s->axis, fill ? PLOT_FILL : s->style == RP_STAIRS ? PLOT_STAIRS : PLOT_LINE,
                              fill ? 0.25 : 1.0) < 0) {
                plot_free(p);
                return NULL;
            }
        }
    }
    return p;
}
