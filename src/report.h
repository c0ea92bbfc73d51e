/* report.h — the figures of a finished run, as text for people and as JSON
 * (the docs/formats.md keys) for tools. */
#ifndef ED_SRC_REPORT_H /* not ED_REPORT_H: scores/report.h has that guard, and cmd_scores.c includes both */
#define ED_SRC_REPORT_H

#include "sim.h"

#include <cjson/cJSON.h>
#include <stdio.h>

typedef struct RunTotals {
    double time_s, distance_km, fuel_l, fuel_l_per_km, co2_kg, cost, energy_kWh;
    double delay_s;   /* at the terminus (a part's last stop), positive = late; NAN when not reached */
    int    overspeed_events, decel_events, late_events, missed_stops;
    double overspeed_kmh_km, max_overspeed_kmh;
    const char *status; /* "finished", "stalled", "stopped short" */
} RunTotals;

void report_totals(const Sim *sim, RunTotals *t);

/* report_totals of a run of the part from station from to station to (drive --from --to;
 * 0 and nstations − 1: the whole line, as report_totals): its time from from's departure, its
 * distance from from's km, the delay at to. */
void report_totals_part(const Sim *sim, int from, int to, RunTotals *t);

/* ---- one rule for signs and rounding (the cab, its debrief, the summary and `scores show`) ---- */

/* A delay in words, whole seconds: "late 6 s", "late 2 min 05 s", "6 s ahead", "on time" (under
 * half a second: never a signed zero, never a late train called ahead). */
void report_delay_words(double delay_s, char *buf, size_t n);
/* What a run's last point is called: "the terminus", or for a part (from > 0 or to before the
 * terminus) the name of its last stop, to (the cab's results; `scores show` the same,
 * report_run_end_name). */
const char *report_end_name(const Line *line, int from, int to);
/* Parts v[0..n-1] rounded to `decimals` so that they add up to their sum rounded the same way
 * (largest remainder; NAN parts left out): the debrief's section fuel against its total, one
 * rounding rule (issue 26: 42.30 l of sections under a total of 42.4 l).  out may be v. */
void report_round_parts(const double *v, int n, int decimals, double *out);
/* "Late" as every screen counts it: later than the score policy's tolerance (grace_s). */
int  report_is_late(double delay_s, double grace_s);
/* Timing points after from up to to reached later than grace_s. */
int  report_late_count(const Sim *sim, int from, int to, double grace_s);
/* v with `decimals` decimals and its sign ("+1.2", "-3"), "0" / "0.0" with no sign when it
 * rounds to zero. */
void report_signed(double v, int decimals, char *buf, size_t n);
/* A harsh-braking deceleration (negative, m/s²): two decimals, three when two would read as the
 * alarm itself (−0.503 is "-0.503", not "-0.50"). */
void report_decel_words(double a_ms2, double alarm_ms2, char *buf, size_t n);

/* Text summary; score may be NAN (not scored). */
void report_text(FILE *fp, const Sim *sim, const char *controller, double score);
/* The same for the part from station from to station to: its totals (report_totals_part), a
 * "part A – B, timetable H:MM:SS" line, and only its timing points, after from up to to. */
void report_text_part(FILE *fp, const Sim *sim, int from, int to, const char *controller, double score);

/* JSON object with the docs/formats.md `run --json` keys and the timing points.
 * Caller frees with cJSON_Delete. */
cJSON *report_json(const Sim *sim, const char *controller, double score);

#endif
