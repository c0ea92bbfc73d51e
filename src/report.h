/* report.h — the figures of a finished run, as text for people and as JSON
 * (the docs/formats.md keys) for tools. */
#ifndef ED_REPORT_H
#define ED_REPORT_H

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

/* Text summary; score may be NAN (not scored). */
void report_text(FILE *fp, const Sim *sim, const char *controller, double score);
/* The same for the part from station from to station to: its totals (report_totals_part), a
 * "part A – B, timetable H:MM:SS" line, and only its timing points, after from up to to. */
void report_text_part(FILE *fp, const Sim *sim, int from, int to, const char *controller, double score);

/* JSON object with the docs/formats.md `run --json` keys and the timing points.
 * Caller frees with cJSON_Delete. */
cJSON *report_json(const Sim *sim, const char *controller, double score);

#endif
