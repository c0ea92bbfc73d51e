/* optimize_bench.c — the optimizer's benchmark (called from bench.c): Valencia–Cuenca
 * with the 592, default grids, one thread; prints the wall-clock time of optimize_plan,
 * then of optimize_replan from states off the plan (the cab's re-plan, issue 15). */
#include "optimize_bench.h"
#include "bench_util.h"
#include "../src/optimize.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define REPLAN_STATES 40

/* Re-plans from REPLAN_STATES states spread over the line: at a km of the plan, 20 km/h under
 * its speed and 15 s behind it, or 10 km/h over it (under the limit) and 10 s ahead, the
 * stations before the last stop passed on time.  Prints the time per re-plan (median, worst)
 * and how many reach their stop on time, with the fuel of all the re-planned drives. */
static void replan_bench(const Line *line, const Stock *stock, const SimOptions *so, const OptimizeReport *plan,
                         double dv_kmh)
{
    OptimizeOptions oo;
    optimize_options_default(&oo);
    oo.dv_kmh = dv_kmh;
    EdError err;
    char buf[ED_ERR_MSG * 2];
    OptimizeReplanner *rp = optimize_replanner_new(line, stock, so, &oo, &err);
    Sim sim;
    if (!rp || sim_init(&sim, line, stock, so, &err) < 0) {
        fprintf(stderr, "replan bench: %s\n", ed_format(&err, buf, sizeof buf));
        optimize_replanner_free(rp);
        return;
    }
    double ms[REPLAN_STATES], worst_late = -INFINITY, fuel = 0;
    int n = 0, on_time = 0, failed = 0;
    for (int k = 0; k < REPLAN_STATES; k++) {
        const OptimizePoint *p = &plan->pts[(long)plan->npts * (2 * k + 1) / (2 * REPLAN_STATES)];
        int prev = 0;
        while (prev + 1 < line->nstations && line->stations[prev + 1].km * 1000.0 <= p->km * 1000.0 + 1)
            prev++;
        while (!line->stations[prev].stop)
            prev--;
        sim_reset(&sim);
        sim_place_at_station(&sim, prev);
        double v = k % 2 ? fmin(p->speed_kmh + 10, sim_max_kmh(&sim, p->km) - 2) : fmax(p->speed_kmh - 20, 5);
        sim_place(&sim, p->km, v, p->time_s + (k % 2 ? -10 : 15));
        OptimizeReport r;
        if (optimize_replan(rp, &sim, &r, &err) < 0) {
            failed++;
            continue;
        }
        ms[n++] = r.elapsed_s * 1000.0;
        fuel += r.fuel_l - sim.s.fuel_l;
        on_time += r.finished && r.worst_delay_s <= 0.5;
        worst_late = fmax(worst_late, r.worst_delay_s);
        optimize_report_free(&r);
    }
    bench_sort(ms, n);
    if (n > 0)
        printf("replan valencia-cuenca from %d states off the plan (to the next stop, dv %.2f km/h): median %.1f ms, "
               "worst %.1f ms per re-plan; %d on time (worst delay %+.1f s), %.1f l in all, %d failed\n",
               n, oo.dv_kmh, ms[n / 2], ms[n - 1], on_time, worst_late, fuel, failed);
    sim_free(&sim);
    optimize_replanner_free(rp);
}

int optimize_bench(void)
{
    Line line;
    Stock stock;
    EdError err;
    char buf[ED_ERR_MSG * 2];
    if (line_load(&line, "lines/valencia-cuenca", &err) < 0) {
        fprintf(stderr, "optimize bench: %s\n", ed_format(&err, buf, sizeof buf));
        return 1;
    }
    if (stock_load(&stock, "stock/592", &err) < 0) {
        fprintf(stderr, "optimize bench: %s\n", ed_format(&err, buf, sizeof buf));
        line_free(&line);
        return 1;
    }
    SimOptions so;
    sim_options_default(&so);
    char why[256];
    sim_options_stock_effects(&so, &stock, why, sizeof why);
    OptimizeOptions oo;
    optimize_options_default(&oo);
    Script sc;
    OptimizeReport rep;
    int rc = 0;
    if (optimize_plan(&line, &stock, &so, &oo, &sc, &rep, &err) < 0) {
        fprintf(stderr, "optimize bench: %s\n", ed_format(&err, buf, sizeof buf));
        rc = 1;
    } else {
        printf("optimize valencia-cuenca (dx %.2f km, dv %.2f km/h): %.3f s on one core, %d DP passes, "
               "%ld engine steps; plan %.1f l, %.0f s, worst delay %+.1f s\n",
               so.dx_km, oo.dv_kmh, rep.elapsed_s, rep.dp_passes, rep.dp_transitions, rep.fuel_l, rep.time_s,
               rep.worst_delay_s);
        replan_bench(&line, &stock, &so, &rep, 2.0); /* the cab's grid (CAB_REPLAN_DV_KMH) */
        replan_bench(&line, &stock, &so, &rep, 1.0); /* the plan's */
        optimize_report_free(&rep);
        script_free(&sc);
    }
    line_free(&line);
    return rc;
}
