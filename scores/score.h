/* score.h — the bonus/penalty policy and the score of a run.
 *
 * The policy is data: scores/policy.ini (every weight documented there and in the
 * README).  The score of a run is
 *
 *     score = base + fuel_bonus − (fuel + late + early + overspeed + braking
 *                                  + stop accuracy + missed stops + unreached)
 *
 * in points; every part is kept in the run's ScoreParts and stored.  Fuel is
 * judged against a reference for the same line content and stock (score_reference):
 * the optimizer's plan when a hook provides one, else the best on-time run
 * recorded on that line hash, else the `coast` virtual driver (default params)
 * run through the engine on the same line.
 */
#ifndef ED_SCORE_H
#define ED_SCORE_H

#include "pending.h"
#include "score_plan.h" /* the optimizer's plan as the ScorePlanRefFn below, and its ScorePlanCtx */
#include "store.h"

#define SCORE_POLICY_DEFAULT "scores/policy.ini"

typedef struct ScorePolicy {
    double base;                     /* [score] base: points of a clean run */
    char   reference[16];            /* [fuel] reference: auto | best-run | coast-driver */
    double fuel_band_pct;            /* [fuel] band_pct: ± band around the reference, no points */
    double fuel_penalty_per_pct;     /* [fuel] penalty_per_pct: per % above ref·(1+band) */
    double fuel_penalty_max;         /* [fuel] penalty_max */
    double fuel_bonus_per_pct;       /* [fuel] bonus_per_pct: per % below ref·(1−band), on time only */
    double fuel_bonus_max;           /* [fuel] bonus_max */
    double score_late_grace_s;       /* [punctuality] late_tolerance_s (not SimOptions.late_tolerance_s, the cab's LATE) */
    double late_per_min;             /* [punctuality] late_per_min: per minute beyond the tolerance, each point */
    double early_tolerance_s;        /* [punctuality] early_tolerance_s */
    double early_pass_per_min;       /* [punctuality] early_pass_per_min: passing points (stop = no) */
    double early_arrival_per_min;    /* [punctuality] early_arrival_per_min: arrivals at stops */
    double unreached_per_point;      /* [punctuality] unreached_per_point: aborted/stalled runs */
    double overspeed_per_kmh_km;     /* [overspeed] per_kmh_km: excess speed integrated over distance */
    double braking_per_event;        /* [braking] per_event: harsh braking (< decel alarm) */
    double score_stop_grace_m;       /* [stops] tolerance_m (not SimOptions.stop_tolerance_m, where a stop is sought) */
    double stop_per_m;               /* [stops] per_m: beyond the tolerance */
    double stop_max_per_stop;        /* [stops] max_per_stop */
    double missed_per_stop;          /* [stops] missed_per_stop */
    double not_finished;             /* [finish] not_finished: a run that does not reach the terminus */
    double per_pct_not_covered;      /* [finish] per_pct_not_covered: per % of the line not covered */
    char   path[512];                /* file it came from, "" = built-in defaults */
    char   json[2048];               /* the values, canonical JSON (score_policy_json) */
    char   hash[17];                 /* FNV-1a 64 of json: the same values give the same hash,
                                        built-in or from a file */
} ScorePolicy;

/* The built-in defaults: the same values as the shipped scores/policy.ini. */
void score_policy_default(ScorePolicy *p);

/* Fill p->json (the parsed values as canonical JSON: {"score":{"base":100},"fuel":
 * {"reference":"auto","band_pct":2,…},…}, sections and keys in policy.ini's order,
 * numbers in their shortest exact form) and p->hash from p's values. */
void score_policy_json(ScorePolicy *p);

/* p from a policy's canonical JSON (p->json as score_policy_json writes it; a run's stored
 * `policy`).  0, or -1 when json is not exactly such a text. */
int score_policy_from_json(ScorePolicy *p, const char *json);

/* Load a policy file (keys as above; a missing key keeps its default; an unknown
 * key or a value out of range is an error).  Returns 0, or -1 with FILE:LINE err. */
int score_policy_load(ScorePolicy *p, const char *path, EdError *err);

/* The policy to use: path when not NULL, else $ECODRIVE_POLICY, else
 * SCORE_POLICY_DEFAULT when it exists (relative to the working directory, else in the data
 * directory: $ECODRIVE_DATA, the installed share/ecodrive, see setup_data_path), else
 * the built-in defaults.  Returns 0 or -1 with err. */
int score_policy_find(ScorePolicy *p, const char *path, EdError *err);

/* The fuel reference of a run. */
typedef struct ScoreRef {
    char   kind[16];   /* "plan", "best-run", "coast-driver", "none" */
    double fuel_l;     /* NAN when none */
} ScoreRef;

/* HOOK for the optimizer: give the fuel (l) of the fuel-minimal plan that keeps
 * the timetable for this line, stock and options.  st is the score store in use
 * (NULL when none; the hook may keep what it computed there).  Return 1 with *fuel_l
 * set, 0 when there is no plan (the next reference is used), -1 with err on failure. */
typedef int (*ScorePlanRefFn)(void *ctx, Store *st, const Line *line, const Stock *stock, const SimOptions *opt,
                              double *fuel_l, EdError *err);


/* Find the reference for a run of line/stock under opt (policy p->reference):
 * plan (when plan_fn is not NULL and gives one), else the best on-time run in st
 * (st may be NULL), else the coast driver run through the engine.
 * Returns 0 with *ref, or -1 with err. */
int score_reference(Store *st, const ScorePolicy *p, const Line *line, const Stock *stock, const SimOptions *opt,
                    ScorePlanRefFn plan_fn, void *plan_ctx, ScoreRef *ref, EdError *err);

/* The plan as the reference when the policy wants it ("auto") and plan_fn gives one: 1 with
 * *ref "plan", 0 with *ref "none" (no plan: a part's fuel is then not judged), -1 with err. */
int score_plan_reference(Store *st, const ScorePolicy *p, const Line *line, const Stock *stock,
                         const SimOptions *opt, ScorePlanRefFn plan_fn, void *plan_ctx, ScoreRef *ref, EdError *err);

/* Score r against ref under p: fills r->parts (every part and the total, the fuel %
 * over the reference and whether a cap cut the fuel part), r->on_time and r->policy
 * (p->json; left as it was when out of memory).  Uses only r's figures, timing points
 * and counts: a run that did not finish loses [finish] not_finished plus
 * per_pct_not_covered per % of the line (the last timing point's km) not covered. */
void score_run(const ScorePolicy *p, RunRecord *r, const ScoreRef *ref);

/* The store's invariant (asserted before a scored run is written, invariant.h): score =
 * base + fuel bonus − the parts (record_penalties), each finite.  1 when s adds up under p,
 * 0 when it does not. */
int score_parts_add_up(const ScorePolicy *p, const ScoreParts *s);

/* Find the reference, score r, store it (st not NULL; keep_run.h is the end of a run
 * that also keeps it pending).  Returns 0, or -1 with err (r is scored but not stored). */
int score_record(Store *st, const ScorePolicy *p, RunRecord *r, const Line *line, const Stock *stock,
                 const SimOptions *opt, ScorePlanRefFn plan_fn, void *plan_ctx, EdError *err);

#endif
