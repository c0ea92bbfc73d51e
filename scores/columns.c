/* columns.c — the stored columns of the score store's tables (see columns.h). */
#include "columns.h"

#include <stddef.h>

const char *const columns_run[] = {
    "id", "driver", "line_id", "line_hash", "stock_id", "stock_hash", "date", "mode", "status",
    "time_s", "distance_km", "fuel_l", "fuel_l_per_km", "co2_kg", "cost", "delay_s", "on_time",
    "overspeed_events", "decel_events", "late_events", "missed_stops", "overspeed_kmh_km",
    "score", "ref_kind", "ref_fuel_l", "policy_hash", "fuel_bonus", "fuel_penalty", "late_penalty",
    "early_penalty", "overspeed_penalty", "braking_penalty", "stop_penalty", "missed_penalty",
    "unreached_penalty", "n_timing", "n_events", "trace_format", "trace", "options", "policy",
    "unfinished_penalty", "checksum", "options_hash", NULL};
const char *const columns_timing[] = {
    "run_id", "idx", "station", "km", "stop", "scheduled_s", "actual_s", "delay_s", "stopped",
    "stop_error_m", NULL};
const char *const columns_event[] = {
    "run_id", "seq", "kind", "station", "km", "time_s", "value", "value2", NULL};
const char *const columns_advice[] = {"run_id", "format", "shown", NULL};
const char *const columns_judgement[] = {
    "run_id", "seq", "date", "policy_hash", "policy", "score", "on_time", "fuel_bonus", "fuel_penalty",
    "late_penalty", "early_penalty", "overspeed_penalty", "braking_penalty", "stop_penalty", "missed_penalty",
    "unreached_penalty", "unfinished_penalty", NULL};
