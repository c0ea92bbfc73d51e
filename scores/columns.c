/* columns.c — the stored columns of the score store's tables (see columns.h). */
#include "columns.h"

#include "parts.h" /* the score parts' columns: PARTS_V2, PARTS_V3 */

#include <stddef.h>

const char *const columns_run[] = {
    "id", "driver", "line_id", "line_hash", "stock_id", "stock_hash", "date", "mode", "status",
    "time_s", "distance_km", "fuel_l", "fuel_l_per_km", "co2_kg", "cost", "delay_s", "on_time",
    "overspeed_events", "decel_events", "late_events", "missed_stops", "overspeed_kmh_km",
    "score", "ref_kind", "ref_fuel_l", "policy_hash", PARTS_V2(PARTS_COLUMN_NAME) "n_timing", "n_events",
    "trace_format", "trace", "options", "policy", PARTS_V3(PARTS_COLUMN_NAME) "checksum", "options_hash", NULL};
const char *const columns_timing[] = {
    "run_id", "idx", "station", "km", "stop", "scheduled_s", "actual_s", "delay_s", "stopped",
    "stop_error_m", NULL};
const char *const columns_event[] = {
    "run_id", "seq", "kind", "station", "km", "time_s", "value", "value2", NULL};
const char *const columns_advice[] = {"run_id", "format", "shown", NULL};
const char *const columns_judgement[] = {
    "run_id", "seq", "date", "policy_hash", "policy", "score", "on_time", PARTS_ALL(PARTS_COLUMN_NAME) NULL};
