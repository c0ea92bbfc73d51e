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
    report_totals_part(sim, 0, sim->m.line->nstations - 1, t);
}

void report_totals_part(const Sim *sim, int from, int to, RunTotals *t)
{
    const Stock *st = sim->m.stock;
    const Line *l = sim->m.line;
    memset(t, 0, sizeof *t);
    t->time_s = sim->s.t_s;
    t->distance_km = sim->s.x_m / 1000.0;
    if (from > 0 || to < l->nstations - 1) { /* a part: from its start's departure and km, as recorded */
        t->time_s -= l->stations[from].depart_s - l->stations[0].depart_s;
        t->distance_km = fmax(0, t->distance_km - l->stations[from].km);
    }
    t->fuel_l = sim->s.fuel_l;
    t->fuel_l_per_km = t->distance_km > 0 ? t->fuel_l / t->distance_km : 0;
    t->co2_kg = t->fuel_l * st->co2_kg_per_l;
    t->cost = t->fuel_l * st->price_per_l;
    t->energy_kWh = sim->s.energy_J / 3.6e6;
    const TimingResult *term = &sim->timing[to];
    t->delay_s = term->reached ? term->delay_s : NAN;
    t->overspeed_events = sim->counts[EV_OVERSPEED];
    t->decel_events = sim->counts[EV_DECEL];
    t->late_events = sim->counts[EV_LATE];
    t->missed_stops = sim->counts[EV_MISSED_STOP];
    t->overspeed_kmh_km = sim->overspeed_kmh_km;
    t->max_overspeed_kmh = sim->max_overspeed_kmh;
    t->status = status_name(sim);
}

void report_round_parts(const double *v, int n, int decimals, double *out)
{
    double scale = pow(10, decimals), sum = 0;
    long total, got = 0;
    double rem[64];
    long fl[64];
    if (n > 64) { /* no room to share the remainders: each on its own */
        for (int i = 0; i < n; i++)
            out[i] = isfinite(v[i]) ? round(v[i] * scale) / scale : v[i];
        return;
    }
    for (int i = 0; i < n; i++)
        if (isfinite(v[i]))
            sum += v[i] * scale;
    total = lround(sum);
    for (int i = 0; i < n; i++) {
        if (!isfinite(v[i])) {
            rem[i] = -1;
            continue;
        }
        fl[i] = (long)floor(v[i] * scale);
        rem[i] = v[i] * scale - (double)fl[i];
        got += fl[i];
    }
    for (; got < total; got++) { /* the largest remainders take the units left */
        int b = -1;
        for (int i = 0; i < n; i++)
            if (rem[i] >= 0 && (b < 0 || rem[i] > rem[b]))
                b = i;
        if (b < 0)
            break;
        fl[b]++;
        rem[b] = -0.5; /* once each */
    }
    for (int i = 0; i < n; i++)
        out[i] = isfinite(v[i]) ? (double)fl[i] / scale : v[i];
}

const char *report_end_name(const Line *line, int from, int to)
{
    return from > 0 || to < line->nstations - 1 ? line->stations[to].name : "the terminus";
}

void report_delay_words(double delay_s, char *buf, size_t n)
{
    if (!isfinite(delay_s)) {
        snprintf(buf, n, "not reached");
        return;
    }
    long t = lround(fabs(delay_s));
    const char *w = delay_s > 0 ? "late" : "ahead";
    if (t == 0)
        snprintf(buf, n, "on time");
    else if (t < 60 && delay_s > 0)
        snprintf(buf, n, "late %ld s", t);
    else if (t < 60)
        snprintf(buf, n, "%ld s ahead", t);
    else if (delay_s > 0)
        snprintf(buf, n, "late %ld min %02ld s", t / 60, t % 60);
    else
        snprintf(buf, n, "%ld min %02ld s %s", t / 60, t % 60, w);
}

int report_is_late(double delay_s, double grace_s)
{
    return isfinite(delay_s) && delay_s > grace_s;
}

int report_late_count(const Sim *sim, int from, int to, double grace_s)
{
    int n = 0;
    for (int i = from + 1; i <= to && i < sim->m.line->nstations; i++)
        n += sim->timing[i].reached && report_is_late(sim->timing[i].delay_s, grace_s);
    return n;
}

void report_signed(double v, int decimals, char *buf, size_t n)
{
    double scale = pow(10, decimals), r = round(v * scale) / scale;
    if (r == 0 || !isfinite(r))
        snprintf(buf, n, "%.*f", decimals, isfinite(r) ? 0.0 : v);
    else
        snprintf(buf, n, "%+.*f", decimals, r);
}

void report_decel_words(double a_ms2, double alarm_ms2, char *buf, size_t n)
{
    char a[32], b[32];
    snprintf(a, sizeof a, "%.2f", a_ms2);
    snprintf(b, sizeof b, "%.2f", alarm_ms2);
    if (strcmp(a, b) == 0 && a_ms2 != alarm_ms2)
        snprintf(buf, n, "%.3f", a_ms2);
    else
        snprintf(buf, n, "%s", a);
}

static void hms(double s, char *buf, size_t n)
{
    long t = (long)floor(fabs(s) + 0.5);
    snprintf(buf, n, "%s%ld:%02ld:%02ld", s < 0 ? "-" : "", t / 3600, (t / 60) % 60, t % 60);
}

void report_text(FILE *fp, const Sim *sim, const char *controller, double score)
{
    report_text_part(fp, sim, 0, sim->m.line->nstations - 1, controller, score);
}

void report_text_part(FILE *fp, const Sim *sim, int from, int to, const char *controller, double score)
{
    RunTotals t;
    report_totals_part(sim, from, to, &t);
    const Line *l = sim->m.line;
    char buf[32];
    hms(t.time_s, buf, sizeof buf);
    fprintf(fp, "%s — %s, driven by %s\n", l->name, sim->m.stock->name, controller);
    if (from > 0 || to < l->nstations - 1) {
        char sb[32];
        hms(l->stations[to].arrive_s - l->stations[from].depart_s, sb, sizeof sb);
        fprintf(fp, "part           %s – %s, timetable %s\n", l->stations[from].name, l->stations[to].name, sb);
    }
    if (sim->end_status != SIM_FINISHED)
        fprintf(fp, "run %s at km %.3f\n", t.status, isfinite(sim->stall_km) ? sim->stall_km : sim->s.x_m / 1000.0);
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
    for (int i = from + 1; i <= to; i++) {
        const LineStation *st = &l->stations[i];
        const TimingResult *tr = &sim->timing[i];
        char sched[16], act[16] = "—", diff[16] = "—";
        line_format_time(st->has_arrive ? st->arrive_s : st->depart_s, sched, sizeof sched);
        if (tr->reached) {
            line_format_time(tr->actual_s, act, sizeof act);
            report_signed(tr->delay_s / 60.0, 2, diff, sizeof diff);
        }
        fputs("  ", fp);
        ed_put_col(fp, st->name, 28); /* by display width: "Guadazaón" is 9 columns, 10 bytes */
        fprintf(fp, " %s %8.1f %9s %9s %8s%s\n", st->stop ? "stop" : "pass", st->km, sched, act, diff,
                tr->reached && st->stop && !tr->stopped ? "  (did not stop)" : "");
    }
}

/* run --json's figures (docs/formats.md), in the order written: time, distance, fuel, cost, energy; then
 * (after the score) the delay and the advices */
#define TOT(key, kind, m) ED_JSON_FIELD(RunTotals, key, kind, m)
static const EdJsonField totals_energy[] = {
    TOT("time_s", ED_JSON_NUM, time_s),   TOT("distance_km", ED_JSON_NUM, distance_km),
    TOT("fuel_l", ED_JSON_NUM, fuel_l),   TOT("fuel_l_per_km", ED_JSON_NUM, fuel_l_per_km),
    TOT("co2_kg", ED_JSON_NUM, co2_kg),   TOT("cost", ED_JSON_NUM, cost),
    TOT("energy_kwh", ED_JSON_NUM, energy_kWh),
};
static const EdJsonField totals_events[] = {
    TOT("delay_s", ED_JSON_NUM, delay_s),
    TOT("overspeed_events", ED_JSON_INT, overspeed_events), TOT("decel_events", ED_JSON_INT, decel_events),
    TOT("late_events", ED_JSON_INT, late_events), TOT("missed_stops", ED_JSON_INT, missed_stops),
    TOT("overspeed_kmh_km", ED_JSON_NUM, overspeed_kmh_km),
};
#undef TOT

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
    ed_json_put_fields(o, &t, totals_energy, ED_JSON_NFIELDS(totals_energy), 0, 0);
    ed_json_num(o, "score", score, 0);
    ed_json_put_fields(o, &t, totals_events, ED_JSON_NFIELDS(totals_events), 0, 0);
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
