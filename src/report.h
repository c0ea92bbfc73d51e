/* report.h — the figures of a finished run, as text for people and as JSON
 * (SPEC §4 keys) for tools. */
#ifndef ED_REPORT_H
#define ED_REPORT_H

#include "sim.h"

#include <cjson/cJSON.h>
#include <stdio.h>

typedef struct RunTotals {
    double time_s, distance_km, fuel_l, fuel_l_per_km, co2_kg, cost, energy_kWh;
    double delay_s;   /* at the terminus, positive = late; NAN when not reached */
    int    overspeed_events, decel_events, late_events, missed_stops;
    double overspeed_kmh_km, max_overspeed_kmh;
    const char *status; /* "finished", "stalled", "stopped short" */
} RunTotals;

void report_totals(const Sim *sim, RunTotals *t);

/* Text summary; score may be NAN (not scored). */
void report_text(FILE *fp, const Sim *sim, const char *controller, double score);

/* JSON object with the SPEC §4 `run --json` keys and the timing points.
 * Caller frees with cJSON_Delete. */
cJSON *report_json(const Sim *sim, const char *controller, double score);

#endif
