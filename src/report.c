#include "report.h"

#include "textcol.h"

#include "jsonutil.h"

#include <math.h>
#include <string.h>

static const char *status_name(const Sim *sim)
{
    switch (sim->end_status) {
    case SIM_FINISHED: return "finished";
    case SIM_STALLED: return "stalled";
    default: return "stopped short";
    }
}

void report_totals(const Sim *sim, RunTotals *t)
{
    const Stock *st = sim->m.stock;
    const Line *l = sim->m.line;
    memset(t, 0, sizeof *t);
    t->time_s = sim->s.t_s;
    t->distance_km = sim->s.x_m / 1000.0;
    t->fuel_l = sim->s.fuel_l;
    t->fuel_l_per_km = t->distance_km > 0 ? t->fuel_l / t->distance_km : 0;
    t->co2_kg = t->fuel_l * st->co2_kg_per_l;
    t->cost = t->fuel_l * st->price_per_l;
    t->energy_kWh = sim->s.energy_J / 3.6e6;
    const TimingResult *term = &sim->timing[l->nstations - 1];
    t->delay_s = term->reached ? term->delay_s : NAN;
    t->overspeed_events = sim->counts[EV_OVERSPEED];
    t->decel_events = sim->counts[EV_DECEL];
    t->late_events = sim->counts[EV_LATE];
    t->missed_stops = sim->counts[EV_MISSED_STOP];
    t->overspeed_kmh_km = sim->overspeed_kmh_km;
    t->max_overspeed_kmh = sim->max_overspeed_kmh;
    t->status = status_name(sim);
}

static void hms(double s, char *buf, size_t n)
{
    long t = (long)floor(fabs(s) + 0.5);
    snprintf(buf, n, "%s%ld:%02ld:%02ld", s < 0 ? "-" : "", t / 3600, (t / 60) % 60, t % 60);
}

void report_text(FILE *fp, const Sim *sim, const char *controller, double score)
{
    RunTotals t;
    report_totals(sim, &t);
    const Line *l = sim->m.line;
    char buf[32];
    hms(t.time_s, buf, sizeof buf);
    fprintf(fp, "%s — %s, driven by %s\n", l->name, sim->m.stock->name, controller);
    if (sim->end_status != SIM_FINISHED)
        fprintf(fp, "run %s at km %.3f\n", t.status, sim->stall_km);
    fprintf(fp, "running time   %s (%.0f s) over %.1f km\n", buf, t.time_s, t.distance_km);
    fprintf(fp, "fuel           %.1f l   %.3f l/km\n", t.fuel_l, t.fuel_l_per_km);
    fprintf(fp, "CO2            %.1f kg\n", t.co2_kg);
    fprintf(fp, "cost           %.2f\n", t.cost);
    fprintf(fp, "traction energy %.1f kWh at the wheel\n", t.energy_kWh);
    fprintf(fp, "advices        overspeed %d (worst +%.1f km/h), harsh braking %d, late %d, missed stops %d\n",
            t.overspeed_events, t.max_overspeed_kmh, t.decel_events, t.late_events, t.missed_stops);
    if (!isnan(score))
        fprintf(fp, "score          %.1f\n", score);
    fprintf(fp, "timing points  %-28s %8s %9s %9s %8s\n", "", "km", "scheduled", "actual", "min");
    for (int i = 1; i < l->nstations; i++) {
        const LineStation *st = &l->stations[i];
        const TimingResult *tr = &sim->timing[i];
        char sched[16], act[16] = "—", diff[16] = "—";
        line_format_time(st->has_arrive ? st->arrive_s : st->depart_s, sched, sizeof sched);
        if (tr->reached) {
            line_format_time(tr->actual_s, act, sizeof act);
            snprintf(diff, sizeof diff, "%+.2f", tr->delay_s / 60.0);
        }
        fputs("  ", fp);
        ed_put_col(fp, st->name, 28); /* by display width: "Guadazaón" is 9 columns, 10 bytes */
        fprintf(fp, " %s %8.1f %9s %9s %8s%s\n", st->stop ? "stop" : "pass", st->km, sched, act, diff,
                tr->reached && st->stop && !tr->stopped ? "  (did not stop)" : "");
    }
}

cJSON *report_json(const Sim *sim, const char *controller, double score)
{
    RunTotals t;
    report_totals(sim, &t);
    const Line *l = sim->m.line;
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "line", l->id);
    cJSON_AddStringToObject(o, "stock", sim->m.stock->id);
    cJSON_AddStringToObject(o, "controller", controller);
    cJSON_AddStringToObject(o, "status", t.status);
    cJSON_AddNumberToObject(o, "dx_km", sim->m.dx_m / 1000.0);
    cJSON_AddNumberToObject(o, "time_s", t.time_s);
    cJSON_AddNumberToObject(o, "distance_km", t.distance_km);
    cJSON_AddNumberToObject(o, "fuel_l", t.fuel_l);
    cJSON_AddNumberToObject(o, "fuel_l_per_km", t.fuel_l_per_km);
    cJSON_AddNumberToObject(o, "co2_kg", t.co2_kg);
    cJSON_AddNumberToObject(o, "cost", t.cost);
    cJSON_AddNumberToObject(o, "energy_kwh", t.energy_kWh);
    ed_json_num(o, "score", score, 0);
    ed_json_num(o, "delay_s", t.delay_s, 0);
    cJSON_AddNumberToObject(o, "overspeed_events", t.overspeed_events);
    cJSON_AddNumberToObject(o, "decel_events", t.decel_events);
    cJSON_AddNumberToObject(o, "late_events", t.late_events);
    cJSON_AddNumberToObject(o, "missed_stops", t.missed_stops);
    cJSON_AddNumberToObject(o, "overspeed_kmh_km", t.overspeed_kmh_km);
    if (sim->end_status != SIM_FINISHED)
        cJSON_AddNumberToObject(o, "stopped_at_km", sim->stall_km);
    cJSON *arr = cJSON_AddArrayToObject(o, "timing");
    for (int i = 1; i < l->nstations; i++) {
        const LineStation *st = &l->stations[i];
        const TimingResult *tr = &sim->timing[i];
        cJSON *p = cJSON_CreateObject();
        char sched[16], act[16];
        line_format_time(st->has_arrive ? st->arrive_s : st->depart_s, sched, sizeof sched);
        cJSON_AddStringToObject(p, "station", st->name);
        cJSON_AddNumberToObject(p, "km", st->km);
        cJSON_AddBoolToObject(p, "stop", st->stop);
        cJSON_AddStringToObject(p, "scheduled", sched);
        if (tr->reached) {
            line_format_time(tr->actual_s, act, sizeof act);
            cJSON_AddStringToObject(p, "actual", act);
            cJSON_AddNumberToObject(p, "delay_s", tr->delay_s);
            cJSON_AddNumberToObject(p, "time_s", tr->actual_s - sim->origin_depart_s);
            ed_json_num(p, "depart_time_s", tr->depart_s - sim->origin_depart_s, 0);
            cJSON_AddBoolToObject(p, "stopped", tr->stopped);
            ed_json_num(p, "stop_error_m", tr->stop_error_m, 0);
        } else {
            cJSON_AddNullToObject(p, "actual");
            cJSON_AddNullToObject(p, "delay_s");
        }
        cJSON_AddItemToArray(arr, p);
    }
    return o;
}
