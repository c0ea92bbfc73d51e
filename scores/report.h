/* report.h — the trainer's desk, analysis side (issue 13): a run cut into sections between
 * its timing points (delay, stop error, time, fuel and advices in each), the reference plan
 * cut the same way, the trend of the score over dates, and the date bounds of --since /
 * --until.  Used by `scores report`, `scores diff` and `scores history` (src/cli/cmd_scores.c).
 *
 * A section ends at a timing point and starts at the one before (the first at the origin).
 * A trace step belongs to the section whose end point it reaches: a stop's braking and its
 * dwell count in the section that ends there, so time and fuel are "leaving the previous
 * point to leaving this one" (the terminus has no dwell).  The plan's grid rows are cut by
 * the same rule.
 *
 * Fuel per section of a run comes from its stored trace (STORE_TRACE_FORMAT: km, time,
 * speed, notch; no fuel): the stock's fuel flow as the engine takes it (stock_fuel_lph_in:
 * the notch of the step, held by the row it starts from, rounded; idle when braking or when
 * the step ends at rest; the gear with the engine's hysteresis, stock_gear_after) integrated
 * over each step's time gives each section's share, and the shares are scaled to the fuel
 * the engine recorded for the run, so the sections add up to it exactly.  The unscaled sum
 * is returned too: within 0.05 % of the recorded fuel on demo and valencia-cuenca
 * (tests/test_report.c), a check that the trace and the stock belong together.  A run
 * without a trace has no section
 * times or fuel (NAN). */
#ifndef ED_REPORT_H
#define ED_REPORT_H

#include "store.h"

#include "../src/debrief.h"
#include "../src/line.h"
#include "../src/sim.h"
#include "../src/stock.h"

#include <stddef.h>

/* One section of a run, ending at its timing point timing[k]. */
typedef struct RunSection {
    int         idx;            /* the end point's row in stations.csv */
    const char *station;        /* its name (points into the record) */
    double      km_from, km_to; /* km_from NAN for the first section of a run without a trace */
    int         stop, reached, stopped;
    double      delay_s;        /* at the end point, + = late; NAN when not reached */
    double      stop_error_m;   /* NAN unless stopped there */
    double      time_s;         /* NAN without a trace */
    double      fuel_l;         /* NAN without a trace (or a stock that is not the run's) */
    int         overspeed, decel, late; /* advice events in the section */
    double      overspeed_kmh_km;       /* their excess integrated over distance */
} RunSection;

/* The sections of run r (a full record: timing points, events, trace), one per timing
 * point, into *out (malloc'd, r->ntiming of them; NULL when 0).  stock gives the fuel flow
 * (NULL: fuel NAN).  *fuel_est_l (may be NULL): the unscaled trace estimate of the run's
 * fuel (NAN without a trace or stock).  Returns the number of sections, or -1 (out of memory). */
int report_run_sections(const RunRecord *r, const Stock *stock, RunSection **out, double *fuel_est_l);
/* The kinds of event report_run_sections counts (bits 1u << SimEventKind): its sections are
 * the same from a record holding only its events of these kinds (store_walk_start_kinds). */
#define REPORT_SECTION_EVENTS ((1u << EV_OVERSPEED) | (1u << EV_DECEL) | (1u << EV_LATE))

/* The reference plan cut into sections: the optimizer's plan computed through the path the
 * score's reference takes (score_plan_options: the default grid, the run's effects), driven
 * through the engine, its cumulative fuel and time read at each of the n section ends km_to
 * (increasing).  Fills fuel_l[n] and time_s[n] (per section), *total_fuel_l (the plan's
 * fuel: the `plan` reference a run was scored against) and *keeps (1 when the plan keeps
 * the timetable, else 0 and why says how it fails).  Returns 0, or -1 with err. */
int report_plan_sections(const Line *line, const Stock *stock, const SimOptions *opt, const double *km_to, int n,
                         double *fuel_l, double *time_s, double *total_fuel_l, int *keeps, char *why, size_t whyn,
                         EdError *err);

/* The reference plan per section of a line, by stations.csv row (`scores report`): fuel_l[i]
 * and time_s[i] of the section ending at row i (row 0, the origin, unused), the plan's whole
 * fuel, whether it keeps the timetable (else why).  ok 0 when the line has no section. */
typedef struct ReportPlan {
    int     ok, keeps;
    double  total_l;
    double *fuel_l, *time_s; /* [nstations]; row 0 (the origin) unused */
    char    why[160];
} ReportPlan;
/* report_plan_sections at each timing point of line: 0, or -1 with err (free p either way). */
int report_plan_by_station(const Line *line, const Stock *stock, const SimOptions *opt, ReportPlan *p, EdError *err);
void report_plan_free(ReportPlan *p);
/* The plan's fuel in the section ending at stations.csv row idx, NAN when none. */
double report_plan_fuel(const ReportPlan *p, const Line *line, int idx);

/* The run's stored trace as drive points (src/debrief.h) for the debrief and `plot RUN`:
 * km, time, speed and notch as stored, and the fuel so far estimated as for the sections
 * (the stock's flow over each step, scaled to the fuel the engine recorded; NAN without a
 * stock).  *out malloc'd (free it); returns the count (0 without a trace), or -1. */
int report_run_points(const RunRecord *r, const Stock *stock, DrivePt **out);

/* The reference plan itself (the path the score's `plan` reference takes: score_plan_options,
 * optimize_plan): its per-step points in *rep (free with optimize_report_free), *keeps 1 when
 * it keeps the timetable (else 0, why says how it fails).  With a store st (may be NULL) the
 * plan is read from its cache when the score (or an earlier call) kept it there
 * (plan_cache_get_points: then only pts, npts, fuel_l and time_s are set), else computed and
 * kept.  Returns 0, or -1 with err. */
int report_reference_plan(Store *st, const Line *line, const Stock *stock, const SimOptions *opt,
                          OptimizeReport *rep, int *keeps, char *why, size_t whyn, EdError *err);
/* The same for the part from station from to station to (drive --from --to, score_sim_part's
 * reference): the plan of that part only, from from's departure to rest at to (no dwell after
 * it); from 0 and to nstations - 1 is report_reference_plan. */
int report_reference_plan_part(Store *st, const Line *line, const Stock *stock, const SimOptions *opt, int from, int to,
                               OptimizeReport *rep, int *keeps, char *why, size_t whyn, EdError *err);

/* A stored run against its reference plan, section by section, as the cab's debrief has it
 * (issue 26, finding 8: `scores show`, `plot RUN`): for a part run (its options' part,
 * record_options_part) the plan of that part (report_reference_plan_part) and only the part's
 * sections (debrief_sections_part: the others not covered), else the whole line's; the run's
 * drive from its stored trace (report_run_points).  line, stock, opt: the run's, loaded. */
typedef struct ReportRunDebrief {
    int             part, from, to;   /* the part (0 … nstations - 1 for a whole-line run) */
    DrivePt        *run, *plan;       /* malloc'd (report_run_debrief_free) */
    int             nrun, nplan;
    double          plan_fuel_l;
    int             keeps;            /* the plan keeps the timetable */
    DebriefSection *sec;              /* nstations - 1 of them */
    int             nsec, worst;      /* worst: debrief_worst, -1 none */
} ReportRunDebrief;
/* Returns 0, or -1 with why (no plan, out of memory); free with report_run_debrief_free
 * either way. */
int  report_run_debrief(Store *st, const RunRecord *r, const Line *line, const Stock *stock, const SimOptions *opt,
                         ReportRunDebrief *out, char *why, size_t whyn);
void report_run_debrief_free(ReportRunDebrief *s);
/* What a stored run's last point is called, as report_end_name (src/report.h) calls it on the
 * cab's results: "the terminus", or for a part run (its options' part) the name of its last
 * stop (from the stored timing points). */
const char *report_run_end_name(const RunRecord *r);

/* The trend of the score over dates: the least-squares line (gsl_fit_linear) of score
 * against time in weeks, over the runs given (the caller passes finished runs only). */
typedef enum { TREND_OK, TREND_TOO_FEW, TREND_TOO_SHORT } TrendStatus;
#define REPORT_TREND_MIN_RUNS   3
#define REPORT_TREND_MIN_SPAN_S 86400.0 /* a day: scores within one session are no trend */
typedef struct ReportTrend {
    TrendStatus status;
    int         runs;           /* runs with a valid date and score */
    double      span_days;      /* last date − first date */
    double      points_per_week; /* NAN unless TREND_OK */
    double      first_s, last_s; /* seconds since 1970 of the first and last run */
} ReportTrend;
/* dates (ISO 8601 as stored) and scores of n runs, any order; a bad date is skipped. */
void report_trend(const char *const *dates, const double *scores, int n, ReportTrend *out);
#endif
