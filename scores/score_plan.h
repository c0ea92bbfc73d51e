/* score_plan.h — the optimizer's plan as the score's fuel reference (score_plan.c): the
 * ScorePlanRefFn score_plan_optimizer, its context and the options the plan is made under. */
#ifndef ED_SCORE_PLAN_H
#define ED_SCORE_PLAN_H

#include "store.h"

#include "../src/optimize.h"

/* The optional context of score_plan_optimizer (plan_ctx; NULL = the defaults). */
typedef struct ScorePlanCtx {
    int         no_cache;  /* 1: always plan, never read nor write a cache */
    const char *cache_dir; /* the file cache's directory, NULL: plan_cache_dir */
    int         computed;  /* out: plans computed */
    int         hits;      /* out: results read from a cache */
    int         part;      /* 1: the plan of the part from_station … to_station (keep_run of a part) */
    int         from_station, to_station;
} ScorePlanCtx;

/* The options the reference plan is computed under for a run made with opt: opt with the
 * default grid (Δx 0.1 km, nx from the train) and the optimizer's defaults.  One home for
 * score_plan_optimizer and the report's plan per section (scores/report.c). */
void score_plan_options(const SimOptions *opt, SimOptions *o, OptimizeOptions *oo);

/* The optimizer's plan (src/optimize.h) on the default grid as a ScorePlanRefFn: returns 1
 * with the plan's fuel when it keeps the timetable, 0 when it cannot, -1 on error.  The
 * result is computed once and cached (scores/plan_cache.h: in st when not NULL, else in
 * the user's cache directory).  ctx: NULL, or a ScorePlanCtx. */
int score_plan_optimizer(void *ctx, Store *st, const Line *line, const Stock *stock, const SimOptions *opt,
                         double *fuel_l, EdError *err);

#endif
