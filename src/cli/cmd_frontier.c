/* ecodrive frontier — the optimizer's fuel at running-time allowances around the timetable,
 * with the virtual drivers' (time, fuel) points on the same line (issue 16).
 *
 * An allowance a (%) stretches every section's scheduled running time by (1 + a/100), dwells
 * as published, times from the origin's departure: the timetable a plan at allowance a must
 * keep.  Each point is optimize_plan on the line with that timetable (margin 0), its figures
 * the plan driven through the engine, and it is on time when optimize_plan_fault finds no
 * fault at that allowance.  The points are planned on --jobs threads (default the cores). */
#include "commands.h"

#include "../driver.h"
#include "../jsonutil.h"
#include "../optimize.h"
#include "../setup.h"
#include "../../ui/plot.h"

#include <math.h>
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static const char frontier_help[] =
    "usage: ecodrive frontier [--line L] [--stock S] [--from -3%] [--to +15%] [--points N] [--json] [--plot F]\n"
    "\n"
    "The fuel-minimal plan's fuel at N running-time allowances from --from to --to (per cent of\n"
    "the timetable's running time, each section stretched alike, dwells as published), with\n"
    "the virtual drivers (flatout; coast with vt 0.75 … 0.95) on the same line: what a minute\n"
    "of slack buys.\n"
    "\n"
    "  --from P, --to P      the allowances, per cent (default -3 and +15; a % sign is optional)\n"
    "  --points N            how many, evenly spaced (default 10; 2 … 50)\n"
    "  --jobs N              threads planning the points (default: the number of cores)\n"
    "  --json                one JSON object: scheduled_s, points [{allowance_pct, scheduled_s,\n"
    "                        time_s, fuel_l, on_time, fault}], drivers [{driver, vt, brake_rate,\n"
    "                        time_s, fuel_l, status}]\n"
    "  --plot F              the figure (fuel against running time) as PNG, SVG or PDF\n";

typedef struct FrontierArgs {
    double      from_pct, to_pct;
    long        points, nthreads;
    int         json;
    const char *plot_path;
} FrontierArgs;

static int pct_opt(const char *flag, const char *arg, double *out)
{
    char *end;
    double v = strtod(arg, &end);
    if (*end == '%')
        end++;
    if (*end || !(v > -50 && v < 200)) {
        fprintf(stderr, "ecodrive frontier: %s %s: expected a per cent, -50 < P < 200\n", flag, arg);
        return -1;
    }
    *out = v;
    return 0;
}
static int from_opt(void *ctx, const char *arg) { return pct_opt("--from", arg, &((FrontierArgs *)ctx)->from_pct); }
static int to_opt(void *ctx, const char *arg) { return pct_opt("--to", arg, &((FrontierArgs *)ctx)->to_pct); }
static int long_opt(const char *flag, const char *arg, long lo, long hi, long *out)
{
    char *end;
    long v = strtol(arg, &end, 10);
    if (*end || v < lo || v > hi) {
        fprintf(stderr, "ecodrive frontier: %s %s: expected %ld … %ld\n", flag, arg, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}
static int points_opt(void *ctx, const char *arg) { return long_opt("--points", arg, 2, 50, &((FrontierArgs *)ctx)->points); }
static int jobs_opt(void *ctx, const char *arg) { return long_opt("--jobs", arg, 1, 64, &((FrontierArgs *)ctx)->nthreads); }

static const SetupOpt frontier_opts[] = {
    {"from", 1, 0, from_opt},
    {"to", 1, 0, to_opt},
    {"points", 1, 0, points_opt},
    {"jobs", 1, 0, jobs_opt},
    {"json", 0, offsetof(FrontierArgs, json), NULL},
    {"plot", 1, offsetof(FrontierArgs, plot_path), NULL},
};

static double sched_s(const LineStation *s)
{
    return s->has_arrive ? s->arrive_s : s->depart_s;
}

/* Time t_s in hundredths of a second (a timetable's times are whole seconds). */
static long long cs(double t_s)
{
    return llround(t_s * 100);
}

/* The stations of line with every section's running time × (100 + pct) / 100, dwells kept
 * (caller frees).  Worked in whole hundredths of a second, each section's stretched time
 * rounded to them, so that the times are exact decimals (1078.5 s at −3 % on the demo line,
 * not 1078.4999999999964: 1 + pct/100 is no binary fraction, and the sums carried its error). */
static LineStation *stretch(const Line *line, double pct)
{
    LineStation *st = malloc((size_t)line->nstations * sizeof *st);
    if (!st)
        return NULL;
    memcpy(st, line->stations, (size_t)line->nstations * sizeof *st);
    long long prev_old = cs(line->stations[0].depart_s), prev_new = prev_old;
    for (int i = 1; i < line->nstations; i++) {
        const LineStation *o = &line->stations[i];
        long long at = prev_new + llround((double)(cs(sched_s(o)) - prev_old) * (100 + pct) / 100);
        long long dwell = o->has_arrive && o->has_depart ? cs(o->depart_s) - cs(o->arrive_s) : 0;
        if (o->has_arrive)
            st[i].arrive_s = (double)at / 100;
        if (o->has_depart)
            st[i].depart_s = (double)(at + dwell) / 100;
        prev_old = cs(o->has_depart ? o->depart_s : sched_s(o));
        prev_new = st[i].has_depart ? at + dwell : at;
    }
    return st;
}

typedef struct FrontierPoint {
    double allowance_pct, scheduled_s, time_s, fuel_l;
    int    on_time, failed;
    char   fault[160];
    EdError err;
} FrontierPoint;

typedef struct Frontier {
    const RunSetup *rs;
    FrontierPoint  *pts;
    int             n;
    pthread_mutex_t mu;
    int             next;
} Frontier;

static void plan_point(const RunSetup *rs, FrontierPoint *p)
{
    Line l = rs->line; /* shallow: the same profile and limits, its own timetable */
    LineStation *st = stretch(&rs->line, p->allowance_pct);
    if (!st) {
        p->failed = 1;
        ed_fail(&p->err, "", 0, "out of memory");
        return;
    }
    l.stations = st;
    const LineStation *a = &st[0], *z = &st[l.nstations - 1];
    p->scheduled_s = sched_s(z) - a->depart_s;
    OptimizeOptions oo;
    optimize_options_default(&oo);
    Script sc;
    OptimizeReport rep;
    if (optimize_plan(&l, &rs->stock, &rs->opt, &oo, &sc, &rep, &p->err) < 0) {
        p->failed = 1;
        free(st);
        return;
    }
    p->time_s = rep.time_s;
    p->fuel_l = rep.fuel_l;
    p->on_time = !optimize_plan_fault(&rep, &l, &rs->opt, p->fault, sizeof p->fault);
    script_free(&sc);
    optimize_report_free(&rep);
    free(st);
}

static void *frontier_worker(void *arg)
{
    Frontier *f = arg;
    for (;;) {
        pthread_mutex_lock(&f->mu);
        int i = f->next++;
        pthread_mutex_unlock(&f->mu);
        if (i >= f->n)
            return NULL;
        plan_point(f->rs, &f->pts[i]);
    }
}

typedef struct DriverPoint {
    const char *name;
    double      vt, br, time_s, fuel_l;
    const char *status;
} DriverPoint;

#define NDRIVERS 6

static int drive_drivers(const RunSetup *rs, DriverPoint *d, EdError *err)
{
    for (int i = 0; i < NDRIVERS; i++) {
        DriverParams p;
        driver_defaults(&p, i == 0 ? DRIVER_FLATOUT : DRIVER_COAST);
        if (i > 0) {
            p.f = 0.75 + 0.05 * (i - 1); /* 0.75, 0.80 … 0.95 */
            if (p.c > p.f)
                p.c = p.f;
        }
        Sim sim;
        if (sim_init(&sim, &rs->line, &rs->stock, &rs->opt, err) < 0)
            return -1;
        DriverCtl dc;
        Controller c = driver_controller(&dc, &p);
        SimStatus s = sim_run(&sim, &c, NULL, NULL);
        d[i] = (DriverPoint){c.name, i ? p.f : NAN, p.decel_ms2, sim.s.t_s, sim.s.fuel_l,
                             s == SIM_FINISHED ? "finished" : s == SIM_STALLED ? "stalled" : "stopped_short"};
        sim_free(&sim);
    }
    return 0;
}

static int write_plot(const char *path, const RunSetup *rs, const FrontierPoint *pts, int n, const DriverPoint *d,
                      double sched_s0)
{
    char title[512];
    snprintf(title, sizeof title, "Fuel against running time: %s, %s (optimal plans and virtual drivers)",
             rs->line.name, rs->stock.id);
    Plot *p = plot_new(title, "running time, min");
    int panel = p ? plot_panel(p, "fuel, l", 1.0) : -1;
    if (panel < 0) {
        plot_free(p);
        fprintf(stderr, "ecodrive frontier: out of memory\n");
        return -1;
    }
    double x[64], y[64];
    int k = 0;
    for (int i = 0; i < n; i++)
        if (!pts[i].failed) {
            x[k] = pts[i].time_s / 60;
            y[k++] = pts[i].fuel_l;
        }
    plot_line(p, panel, "optimal plan at each allowance", x, y, k, 0x1f77b4, 1.8, 0);
    k = 0;
    for (int i = 1; i < NDRIVERS; i++) {
        x[k] = d[i].time_s / 60;
        y[k++] = d[i].fuel_l;
    }
    plot_line(p, panel, "coast driver, vt 0.75 ... 0.95", x, y, k, 0xd62728, 1.2, 1);
    /* flatout as a small cross */
    double fx = d[0].time_s / 60, fy = d[0].fuel_l, dxm = (pts[n - 1].time_s - pts[0].time_s) / 60 / 80,
           dyl = fy / 80;
    double cx[2] = {fx - dxm, fx + dxm}, cy[2] = {fy - dyl, fy + dyl}, cy2[2] = {fy + dyl, fy - dyl};
    plot_line(p, panel, "flatout driver", cx, cy, 2, 0x2ca02c, 2.0, 0);
    plot_line(p, panel, NULL, cx, cy2, 2, 0x2ca02c, 2.0, 0);
    double tx[2] = {sched_s0 / 60, sched_s0 / 60}, ty[2] = {0, 0};
    double ylo = 1e30, yhi = 0;
    for (int i = 0; i < n; i++)
        if (!pts[i].failed) {
            ylo = fmin(ylo, pts[i].fuel_l);
            yhi = fmax(yhi, pts[i].fuel_l);
        }
    for (int i = 0; i < NDRIVERS; i++) {
        ylo = fmin(ylo, d[i].fuel_l);
        yhi = fmax(yhi, d[i].fuel_l);
    }
    ty[0] = ylo;
    ty[1] = yhi;
    plot_line(p, panel, "the timetable's running time", tx, ty, 2, 0x808080, 1.0, 1);
    EdError err;
    int rc = plot_write(p, path, 900, 560, &err);
    plot_free(p);
    if (rc < 0)
        setup_print_error(&err);
    return rc;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* The frontier's points, each allowance planned by the workers (threads of frontier_worker,
 * nthreads or one a processor, at most one a point; this thread one of them). */
static void plan_points(const RunSetup *rs, FrontierPoint *pts, int n, long nthreads)
{
    Frontier f = {rs, pts, n, PTHREAD_MUTEX_INITIALIZER, 0};
    long nt = nthreads > 0 ? nthreads : sysconf(_SC_NPROCESSORS_ONLN);
    if (nt < 1)
        nt = 1;
    if (nt > n)
        nt = n;
    pthread_t th[64];
    int started = 0;
    for (long i = 1; i < nt; i++)
        if (pthread_create(&th[started], NULL, frontier_worker, &f) == 0)
            started++;
    frontier_worker(&f);
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
}

/* The frontier as JSON (docs/formats.md): the points, the drivers, the time it took. */
static void frontier_json(const RunSetup *rs, const FrontierPoint *pts, int n, const DriverPoint *d, double sched0,
                          double el)
{
    cJSON *o = cJSON_CreateObject(), *pa = cJSON_CreateArray(), *da = cJSON_CreateArray();
    cJSON_AddStringToObject(o, "line", rs->line.id);
    cJSON_AddStringToObject(o, "stock", rs->stock.id);
    ed_json_num(o, "scheduled_s", sched0, 0);
    for (int i = 0; i < n; i++) {
        cJSON *q = cJSON_CreateObject();
        ed_json_num(q, "allowance_pct", pts[i].allowance_pct, 0);
        ed_json_num(q, "scheduled_s", pts[i].scheduled_s, 0);
        ed_json_num(q, "time_s", pts[i].failed ? NAN : pts[i].time_s, 0);
        ed_json_num(q, "fuel_l", pts[i].failed ? NAN : pts[i].fuel_l, 0);
        cJSON_AddBoolToObject(q, "on_time", pts[i].on_time && !pts[i].failed);
        if (pts[i].fault[0])
            cJSON_AddStringToObject(q, "fault", pts[i].fault);
        else
            cJSON_AddNullToObject(q, "fault");
        cJSON_AddItemToArray(pa, q);
    }
    for (int i = 0; i < NDRIVERS; i++) {
        cJSON *q = cJSON_CreateObject();
        cJSON_AddStringToObject(q, "driver", d[i].name);
        ed_json_num(q, "vt", d[i].vt, 0);
        ed_json_num(q, "brake_rate", d[i].br, 0);
        ed_json_num(q, "time_s", d[i].time_s, 0);
        ed_json_num(q, "fuel_l", d[i].fuel_l, 0);
        cJSON_AddStringToObject(q, "status", d[i].status);
        cJSON_AddItemToArray(da, q);
    }
    cJSON_AddItemToObject(o, "points", pa);
    cJSON_AddItemToObject(o, "drivers", da);
    ed_json_num(o, "elapsed_s", el, 0);
    ed_json_print(o);
}

/* The frontier as text: each point against the one nearest the timetable, the drivers. */
static void frontier_text(const RunSetup *rs, const FrontierPoint *pts, int n, const DriverPoint *d, double sched0,
                          double el)
{
    printf("frontier on %s with %s: the timetable's running time %d:%02d:%02d\n", rs->line.name, rs->stock.id,
           (int)sched0 / 3600, (int)sched0 / 60 % 60, (int)sched0 % 60);
    double f0 = NAN, a0 = NAN;
    for (int i = 0; i < n; i++) /* against the point nearest the timetable */
        if (!pts[i].failed && (isnan(a0) || fabs(pts[i].allowance_pct) < fabs(a0))) {
            a0 = pts[i].allowance_pct;
            f0 = pts[i].fuel_l;
        }
    printf("allowance  scheduled   plan time   fuel l  vs %+.1f %%  on time\n", a0);
    for (int i = 0; i < n; i++) {
        const FrontierPoint *q = &pts[i];
        if (q->failed) {
            printf("%+8.1f %%  (failed)\n", q->allowance_pct);
            continue;
        }
        printf("%+8.1f %%  %3d:%02d:%02d  %3d:%02d:%02d  %7.1f  %+7.1f %%  %s%s\n", q->allowance_pct,
               (int)q->scheduled_s / 3600, (int)q->scheduled_s / 60 % 60, (int)q->scheduled_s % 60,
               (int)q->time_s / 3600, (int)q->time_s / 60 % 60, (int)q->time_s % 60, q->fuel_l,
               100 * (q->fuel_l / f0 - 1), q->on_time ? "yes" : "no: ", q->on_time ? "" : q->fault);
    }
    printf("drivers on the published timetable:\n");
    for (int i = 0; i < NDRIVERS; i++) {
        char vt[24] = "";
        if (!isnan(d[i].vt))
            snprintf(vt, sizeof vt, "vt %.2f", d[i].vt);
        printf("  %-8s %-8s %3d:%02d:%02d  %7.1f l  %s\n", d[i].name, vt, (int)d[i].time_s / 3600,
               (int)d[i].time_s / 60 % 60, (int)d[i].time_s % 60, d[i].fuel_l, d[i].status);
    }
    printf("(%d points in %.2f s)\n", n, el);
}

/* Phases: the arguments, the points planned (plan_points), the drivers (drive_drivers), the
 * failed points said, the output (frontier_json, frontier_text), the plot. */
EdStatus cmd_frontier(int argc, char **argv)
{
    RunSetup rs;
    FrontierArgs a = {-3, 15, 10, 0, 0, NULL};
    EdStatus pr = setup_start(&rs, "frontier", frontier_help, argc, argv, frontier_opts, SETUP_NOPTS(frontier_opts),
                              &a);
    if (pr != ED_GO_ON)
        return pr;
    if (!(a.to_pct > a.from_pct)) {
        fprintf(stderr, "ecodrive frontier: --to must be above --from\n");
        return ED_BAD_USAGE;
    }
    EdStatus rc = setup_load(&rs);
    if (rc != ED_GO_ON)
        return rc;
    double t0 = now_s();
    int n = (int)a.points;
    FrontierPoint pts[64];
    memset(pts, 0, sizeof pts);
    for (int i = 0; i < n; i++)
        pts[i].allowance_pct = a.from_pct + (a.to_pct - a.from_pct) * i / (n - 1);
    plan_points(&rs, pts, n, a.nthreads);
    DriverPoint d[NDRIVERS];
    EdError err;
    if (drive_drivers(&rs, d, &err) < 0) {
        setup_print_error(&err);
        setup_free(&rs);
        return ED_FAILED;
    }
    const LineStation *s0 = &rs.line.stations[0], *s1 = &rs.line.stations[rs.line.nstations - 1];
    double sched0 = sched_s(s1) - s0->depart_s;
    double el = now_s() - t0;
    rc = ED_DONE;
    for (int i = 0; i < n; i++)
        if (pts[i].failed) {
            char buf[ED_ERR_FILE + ED_ERR_MSG + 32];
            fprintf(stderr, "ecodrive frontier: allowance %+.1f %%: %s\n", pts[i].allowance_pct,
                    ed_format(&pts[i].err, buf, sizeof buf));
            rc = ED_FAILED;
        }
    if (a.json)
        frontier_json(&rs, pts, n, d, sched0, el);
    else
        frontier_text(&rs, pts, n, d, sched0, el);
    if (a.plot_path && write_plot(a.plot_path, &rs, pts, n, d, sched0) < 0)
        rc = ED_FAILED;
    setup_free(&rs);
    return rc;
}
