/* optimize.h — the fuel-minimal driving plan that keeps the timetable (issue 6).
 *
 * Method (Howlett & Pudney; Albrecht, Howlett, Pudney et al., TR-B 94, 2016): the
 * run is split at its scheduled stops; each stop-to-stop segment is solved by
 * dynamic programming backward over the engine's distance grid (Δx) × a speed grid
 * (dv_kmh), with the real controls (notches 0…6, brake positions −0.5…−4 that stay
 * above the deceleration alarm), the speed limit over every step (sim_step_excess_kmh:
 * line and stock) and a stop at the segment's end (inside the segment's last step).  Cost = fuel + λ·time; λ (l/s) is a time price per block
 * of the segment, found by a bracketed search so that the block ends at its timing
 * point no later than scheduled (minus the margin).  A segment starts as one block;
 * a block is split at a timing point it would pass late, or earlier than early_tol_s
 * before its time (that block then ends there 5 s inside the tolerance).
 *
 * Every transition of the DP is one step of the engine (sim_preview), and the plan is
 * produced by driving the engine forward (sim_step) with the control that minimises
 * step cost + value function at the next grid point; the recorded controls become the
 * script, and the figures come from driving that script with sim_run — no second physics.
 */
#ifndef ED_OPTIMIZE_H
#define ED_OPTIMIZE_H

#include "err.h"
#include "line.h"
#include "script.h"
#include "sim.h"
#include "stock.h"

typedef struct OptimizeOptions {
    double margin_pct;   /* plan each section this % faster than scheduled (0) */
    double dv_kmh;       /* speed grid step, km/h (1) */
    double time_tol_s;   /* a block may end up to this much early (1 s) */
    double early_tol_s;  /* a passing point (stop = no) is passed no earlier than this before its
                          * time (OPTIMIZE_EARLY_TOL_S; < 0 or infinite: no bound) */
    int    from_station; /* index into line->stations of the first station (0) */
    int    to_station;   /* index of the last station (-1 = the terminus) */
} OptimizeOptions;

/* One grid row of the planned drive (for the cab's ghost and for plots). */
typedef struct OptimizePoint {
    double km, time_s, speed_kmh; /* head position, seconds since the origin's departure, speed */
    double notch;                 /* control used over the step that ends here */
    double fuel_l;                /* cumulative, whole unit */
} OptimizePoint;

typedef struct OptimizeReport {
    /* figures of the plan driven through the engine (sim_run with the script) */
    double fuel_l, time_s, delay_s;   /* delay at the last station, positive = late */
    int    late_events, decel_events, overspeed_events, missed_stops;
    int    finished;                  /* 1 when the drive reached the last station */
    double worst_delay_s;             /* largest delay at any timing point of the part */
    int    worst_delay_station;       /* where (index into line->stations), -1 when none */
    int    missed_station;            /* first scheduled stop of the part not made, -1 when none */
    double max_excess_kmh, max_excess_km; /* worst sim_step_excess_kmh of the drive's steps, and the km
                                           * where that step ends (<= 0: under the limit everywhere) */
    /* the optimisation */
    int    segments, blocks, dp_passes;
    long   dp_states, dp_transitions; /* grid states and engine steps evaluated */
    double elapsed_s;                 /* wall-clock time of optimize_plan */
    /* the drive, one row per step; owned, free with optimize_report_free */
    OptimizePoint *pts;
    int            npts;
} OptimizeReport;

/* The shipped policy's early tolerance at passing points (scores/policy.ini [punctuality]
 * early_tolerance_s; the built-in policy takes its default from here): a plan passing a point
 * earlier than this would lose points it need not lose (issue 27 finding 11: 54 s early at
 * Siete Aguas, 99.2). */
#define OPTIMIZE_EARLY_TOL_S 30.0

/* Defaults: margin 0 %, dv 1 km/h, tolerance 1 s, early tolerance OPTIMIZE_EARLY_TOL_S, the
 * whole line. */
void optimize_options_default(OptimizeOptions *o);

/* Compute the plan.  line, stock, opt as for sim_init (opt->dx_km is the distance grid).
 * Fills *out with the script rows (caller frees with script_free; line/stock ids set)
 * and *rep (may be NULL; free with optimize_report_free).  Returns 0, or -1 with err
 * (bad options, out of memory).  A timetable that cannot be kept is not an error:
 * the plan is then the fastest the DP finds, and rep->worst_delay_s > 0; a caller that
 * must not use a broken plan asks optimize_plan_fault. */
int optimize_plan(const Line *line, const Stock *stock, const SimOptions *opt, const OptimizeOptions *oo,
                  Script *out, OptimizeReport *rep, EdError *err);

void optimize_report_free(OptimizeReport *rep);

/* What the plan of rep fails to keep, as a phrase for a message ("misses the stop at X (km
 * 17.5)", "is late at X (km 6.5) by 12 s", "goes 3.1 km/h over the limit at km 15.5", "causes
 * 2 harsh-braking alarms"), the worst first; opt gives the tolerances
 * (overspeed_tolerance_kmh; late means the engine's late events).  Returns 1 and fills why
 * when the plan is broken, 0 (why = "") when it is on time at every timing point of the
 * part, makes every scheduled stop and stays under every limit. */
int optimize_plan_fault(const OptimizeReport *rep, const Line *line, const SimOptions *opt, char *why, size_t n);

/* The plan's invariant (asserted at the end of optimize_plan, invariant.h): the script's km
 * never go back and its notches are in range (-brake_max_position … STOCK_NOTCHES), the
 * drive's points never go back in km nor in time and each time is finite.  1 when plan and
 * rep (either may be NULL) hold to it, 0 when they do not. */
int optimize_plan_sane(const Script *plan, const OptimizeReport *rep, const Stock *stock);

/* The ghost: where the plan is at time_s (seconds since the origin's departure),
 * interpolated between grid rows: km, speed, the notch in force, fuel so far.
 * Returns 0, or -1 when the report has no points. */
int optimize_ghost_at(const OptimizeReport *rep, double time_s, OptimizePoint *out);

/* Advice "coast from km X": the km at or after km where the plan next changes from
 * traction to coasting (notch 0); NAN when it does not coast again before the end. */
double optimize_coast_from_km(const OptimizeReport *rep, double km);

/* The DP's check of one transition, a step from (x0_m, v0_ms) to (x1_m, v1_ms): allowed when
 * nowhere on the way over the limit the train must keep (sim_step_excess_kmh: a lower limit
 * entered inside the step or exactly at its end included) and its mean deceleration stays
 * 0.02 m/s² above alarm_ms2 (negative).  Returns 1 when allowed, else 0. */
int optimize_step_allowed(const Sim *sim, double alarm_ms2, double x0_m, double v0_ms, double x1_m, double v1_ms);

/* Start sim at rest at station st (km, its departure time), as if it had got there on
 * time: used for a part of the line (--from).  Returns 0, or -1 for a bad index. */
int optimize_start_at(Sim *sim, int st);

/* Re-planning from the train's actual state (the cab's driver advisory, issue 15): the
 * optimizer's DP (the same segment solver as optimize_plan, no second copy) from any state
 * of a run (km, speed, time; between grid points or on one, moving or at rest, dwelling) to
 * the next scheduled stop, each timing point on the way and the stop by its timetable's own
 * time (oo->margin_pct of the time left), not by a part time from a departure.  A re-planner
 * keeps the grids and buffers of its line, stock and options between calls (and the last
 * time price, a warm start): make one per drive. */
typedef struct OptimizeReplanner OptimizeReplanner;

/* For line, stock, opt (as for sim_init) and oo (dv, margin, tolerance; from/to unused).
 * Returns NULL with err (bad options, out of memory). */
OptimizeReplanner *optimize_replanner_new(const Line *line, const Stock *stock, const SimOptions *opt,
                                          const OptimizeOptions *oo, EdError *err);
void optimize_replanner_free(OptimizeReplanner *rp);

/* The plan from from's state (a simulation of the re-planner's line, stock and options) to
 * rest at the next scheduled stop.  rep (free with optimize_report_free) gets the points from
 * the state on (times since the origin's departure, fuel cumulative from from's), and the
 * figures of that drive through the engine: fuel_l and time_s at the stop, delay_s there,
 * worst_delay_s over the timing points up to it, the events the drive adds; elapsed_s.
 * A timetable that cannot be kept any more is not an error (the fastest drive the DP finds).
 * Returns 0, or -1 with err (past the last station, no drive reaches the stop, out of memory). */
int optimize_replan(OptimizeReplanner *rp, const Sim *from, OptimizeReport *rep, EdError *err);

/* Prepare, in a slice of at most about budget_s of wall time, the DP's engine transitions of
 * the segment after from's next stop (its stop to the following one): a re-plan at rest
 * there then only solves (the cab calls this between frames while driving).  A later call
 * goes on where the last one stopped.  Returns 1 when ready (or nothing to prepare: the
 * terminus next), 0 when there is more to do, -1 out of memory. */
int optimize_replanner_prepare(OptimizeReplanner *rp, const Sim *from, double budget_s);

/* Drop the transitions a re-planner keeps (the next re-plan builds its own: a cold one, as
 * after a skip that left no time to prepare; the benchmark's). */
void optimize_replanner_forget(OptimizeReplanner *rp);

#endif
