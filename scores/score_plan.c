/* The optimizer's plan as the fuel reference (policy `reference = auto` / `plan`):
 * a ScorePlanRefFn that plans the whole line on the default grid and returns the fuel of
 * the plan driven through the engine.  The result is computed once per key (plan_cache.h:
 * line and stock content, the options the plan reads, the build) and read back after. */
#include "score_plan.h"

#include "plan_cache.h"

#include "../src/optimize.h"

void score_plan_options(const SimOptions *opt, SimOptions *o, OptimizeOptions *oo)
{
    SimOptions def;
    sim_options_default(&def);
    *o = *opt;
    o->dx_km = def.dx_km;
    o->nx = 0;
    optimize_options_default(oo);
}

int score_plan_optimizer(void *ctx, Store *st, const Line *line, const Stock *stock, const SimOptions *opt,
                         double *fuel_l, EdError *err)
{
    ScorePlanCtx *pc = ctx;
    /* the plan on the default grid (Δx 0.1 km, nx from the train) whatever the run's own step:
     * runs at any Δx get the same reference, and a --dx 0.001 run does not plan at 1 m (30 s, 1 GB) */
    SimOptions o;
    OptimizeOptions oo;
    score_plan_options(opt, &o, &oo);
    if (pc && pc->part) {
        oo.from_station = pc->from_station;
        oo.to_station = pc->to_station;
    }

    char key[PLAN_CACHE_KEY_MAX], dirbuf[1024];
    int use_cache = !(pc && pc->no_cache) && plan_cache_key(key, sizeof key, line, stock, &o, &oo) == 0;
    const char *dir = NULL;
    if (use_cache && !st)
        dir = pc && pc->cache_dir ? pc->cache_dir : plan_cache_dir(dirbuf, sizeof dirbuf) == 0 ? dirbuf : NULL;
    PlanResult pr;
    if (use_cache && plan_cache_get(st, dir, key, &pr) == 1) {
        if (pc)
            pc->hits++;
        *fuel_l = pr.fuel_l;
        return pr.ok;
    }

    Script sc;
    OptimizeReport rep;
    if (optimize_plan(line, stock, &o, &oo, &sc, &rep, err) < 0)
        return -1;
    if (pc)
        pc->computed++;
    char why[160]; /* a plan that misses a stop, is late or goes over a limit is no reference */
    pr.ok = !optimize_plan_fault(&rep, line, &o, why, sizeof why);
    pr.fuel_l = rep.fuel_l;
    *fuel_l = rep.fuel_l;
    script_free(&sc);
    if (use_cache) {
        plan_cache_put(st, dir, key, &pr); /* best effort: not kept costs the next run the plan again */
        if (st) /* the drive itself too, for `plot RUN` and `scores show` (report_reference_plan) */
            plan_cache_put_points(st, key, rep.pts, rep.npts, &pr);
    }
    optimize_report_free(&rep);
    return pr.ok; /* 1: a plan that keeps the timetable; 0: none, use the next reference */
}
