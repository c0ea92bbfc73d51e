/* The optimizer's plan as the fuel reference (policy `reference = auto` / `plan`):
 * a ScorePlanRefFn that plans the whole line and returns the fuel of the plan driven
 * through the engine. */
#include "score.h"

#include "../src/optimize.h"

int score_plan_optimizer(void *ctx, const Line *line, const Stock *stock, const SimOptions *opt, double *fuel_l,
                         EdError *err)
{
    (void)ctx;
    OptimizeOptions oo;
    optimize_options_default(&oo);
    Script sc;
    OptimizeReport rep;
    if (optimize_plan(line, stock, opt, &oo, &sc, &rep, err) < 0)
        return -1;
    char why[160]; /* a plan that misses a stop, is late or goes over a limit is no reference */
    int ok = !optimize_plan_fault(&rep, line, opt, why, sizeof why);
    *fuel_l = rep.fuel_l;
    script_free(&sc);
    optimize_report_free(&rep);
    return ok; /* 1: a plan that keeps the timetable; 0: none, use the next reference */
}
