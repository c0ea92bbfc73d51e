/* The optimizer's plan as the fuel reference (policy `reference = auto` / `plan`):
 * a ScorePlanRefFn that plans the whole line on the default grid and returns the fuel of
 * the plan driven through the engine. */
#include "score.h"

#include "../src/optimize.h"

int score_plan_optimizer(void *ctx, const Line *line, const Stock *stock, const SimOptions *opt, double *fuel_l,
                         EdError *err)
{
    (void)ctx;
    /* the plan on the default grid (Δx 0.1 km, nx from the train) whatever the run's own step:
     * runs at any Δx get the same reference, and a --dx 0.001 run does not plan at 1 m (30 s, 1 GB) */
    SimOptions o = *opt, def;
    sim_options_default(&def);
    o.dx_km = def.dx_km;
    o.nx = 0;
    OptimizeOptions oo;
    optimize_options_default(&oo);
    Script sc;
    OptimizeReport rep;
    if (optimize_plan(line, stock, &o, &oo, &sc, &rep, err) < 0)
        return -1;
    char why[160]; /* a plan that misses a stop, is late or goes over a limit is no reference */
    int ok = !optimize_plan_fault(&rep, line, &o, why, sizeof why);
    *fuel_l = rep.fuel_l;
    script_free(&sc);
    optimize_report_free(&rep);
    return ok; /* 1: a plan that keeps the timetable; 0: none, use the next reference */
}
