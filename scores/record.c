/* record.c — a RunRecord built from a finished (or stopped) Sim: id, date, the
 * figures of report_totals, timing points, events, the trace moved in; and what
 * a record owns freed.  The score parts start empty (score_run fills them).
 * Knows the Sim and the report, not SQL or JSON. */
#include "store.h"

#include "parts.h"

#include "../src/fnv.h"
#include "../src/report.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

RunStatus record_status_from_sim(const Sim *sim)
{
    const Line *l = sim->m.line;
    int last = l ? l->nstations - 1 : -1;
    switch (sim->end_status) {
    case SIM_FINISHED: /* at the end of the line; a terminus passed without stopping is no finish */
        return last >= 0 && l->stations[last].stop && !sim->timing[last].stopped ? RUN_OVERRAN : RUN_FINISHED;
    case SIM_STALLED: return RUN_STALLED;
    case SIM_NO_MOTION: return RUN_STOPPED_SHORT;
    default: return RUN_ABORTED;
    }
}

void record_free(RunRecord *r)
{
    if (!r)
        return;
    ED_FREE_ALL(r->timing, r->events, r->trace, r->options, r->policy, r->advice);
    memset(r, 0, sizeof *r);
}

static void iso_now(char out[32])
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    struct tm tm;
    gmtime_r(&ts.tv_sec, &tm);
    size_t n = strftime(out, 32, "%Y-%m-%dT%H:%M:%S", &tm);
    int ms = (int)(ts.tv_nsec / 1000000L) % 1000;
    snprintf(out + n, 32 - n, ".%03dZ", ms < 0 ? 0 : ms);
}

static void parts_clear(ScoreParts *p)
{
    memset(p, 0, sizeof *p);
    p->score = NAN;
    p->ref_fuel_l = NAN;
    p->fuel_pct = NAN;
    ed_strlcpy(p->ref_kind, "none", sizeof p->ref_kind);
}

int record_from_sim(RunRecord *r, const Sim *sim, const char *driver, RunMode mode,
                          RunStatus status, RunTrace *t, EdError *err)
{
    memset(r, 0, sizeof *r);
    char why[128];
    if (text_name_normalize(driver, r->driver, sizeof r->driver, why, sizeof why) < 0) {
        memset(r, 0, sizeof *r);
        return ed_fail(err, "", 0, "driver name: %s", why);
    }
    if (text_new_id(r->id) < 0)
        return ed_fail(err, "", 0, "no random source for a run id: %s", strerror(errno));
    const Line *l = sim->m.line;
    const Stock *s = sim->m.stock;
    ed_strlcpy(r->line_id, l->id, sizeof r->line_id);
    ed_strlcpy(r->stock_id, s->id, sizeof r->stock_id);
    text_hash_hex(l->hash, r->line_hash);
    text_hash_hex(s->hash, r->stock_hash);
    iso_now(r->date);
    r->mode = mode;
    r->status = status;
    RunTotals tt;
    report_totals(sim, &tt);
    /* the run's totals, under the same names in the record */
#define COPY(f) r->f = tt.f;
    COPY(time_s) COPY(distance_km) COPY(fuel_l) COPY(fuel_l_per_km) COPY(co2_kg) COPY(cost) COPY(delay_s)
    COPY(overspeed_events) COPY(decel_events) COPY(late_events) COPY(missed_stops) COPY(overspeed_kmh_km)
#undef COPY
    parts_clear(&r->parts);

    int nt = l->nstations > 1 ? l->nstations - 1 : 0;
    r->timing = calloc(nt ? (size_t)nt : 1, sizeof *r->timing);
    r->events = calloc(sim->nevents ? (size_t)sim->nevents : 1, sizeof *r->events);
    if (!r->timing || !r->events) {
        record_free(r);
        return ed_fail(err, "", 0, "out of memory");
    }
    for (int i = 0; i < nt; i++) {
        const LineStation *ls = &l->stations[i + 1];
        const TimingResult *tr = &sim->timing[i + 1];
        RunTiming *rt = &r->timing[i];
        rt->idx = i + 1;
        ed_strlcpy(rt->station, ls->name, sizeof rt->station);
        rt->km = ls->km;
        rt->stop = ls->stop;
        rt->scheduled_s = ls->has_arrive ? ls->arrive_s : ls->depart_s;
        rt->reached = tr->reached;
        rt->stopped = tr->reached && tr->stopped;
        rt->actual_s = tr->reached ? tr->actual_s : NAN;
        rt->delay_s = tr->reached ? tr->delay_s : NAN;
        rt->stop_error_m = rt->stopped ? tr->stop_error_m : NAN;
    }
    r->ntiming = nt;
    for (int i = 0; i < sim->nevents; i++) {
        const SimEvent *e = &sim->events[i];
        r->events[i] = (RunEvent){e->kind, e->station, e->km, e->time_s, e->value, e->value2};
    }
    r->nevents = sim->nevents;
    EffectSet fx; /* an effect that changes nothing does not split the run's group */
    sim_effects_without_neutral(sim, &fx);
    r->options = record_options_json(sim->m.opt.dx_km, sim->m.nx, &fx);
    if (!r->options) {
        record_free(r);
        return ed_fail(err, "", 0, "out of memory");
    }
    if (t && !t->failed && t->len) {
        r->trace = t->buf;
        r->trace_len = t->len;
        t->buf = NULL;
        t->len = t->cap = 0;
    }
    if (t && t->advice && !t->advice->failed && t->advice->len && (r->advice = malloc(t->advice->len))) {
        memcpy(r->advice, t->advice->buf, t->advice->len);
        r->advice_len = t->advice->len;
    }
    return 0;
}

int record_part(RunRecord *r, const Sim *sim, int from, int to, EdError *err)
{
    size_t n = r->options ? strlen(r->options) : 0;
    char *o = n > 0 && r->options[n - 1] == '}' ? malloc(n + 48) : NULL;
    if (!o)
        return ed_fail(err, "", 0, "out of memory, or no options to mark the part in");
    snprintf(o, n + 48, "%.*s,\"part\":{\"from\":%d,\"to\":%d}}", (int)(n - 1), r->options, from, to);
    free(r->options);
    r->options = o;
    int k = 0;
    for (int i = 0; i < r->ntiming; i++)
        if (r->timing[i].idx > from && r->timing[i].idx <= to)
            r->timing[k++] = r->timing[i];
    r->ntiming = k;
    RunTotals tt; /* the part's time, distance and delay: as the results screen and summary say them */
    report_totals_part(sim, from, to, &tt);
    r->time_s = tt.time_s;
    r->distance_km = tt.distance_km;
    r->fuel_l_per_km = tt.fuel_l_per_km;
    r->delay_s = tt.delay_s;
    return 0;
}

int record_options_part(const char *options, int nstations, int *from, int *to)
{
    *from = 0;
    *to = nstations - 1;
    const char *p = options ? strstr(options, ",\"part\":{\"from\":") : NULL;
    int f, t;
    if (!p || sscanf(p, ",\"part\":{\"from\":%d,\"to\":%d}", &f, &t) != 2 || f < 0 || t <= f || t >= nstations)
        return 0;
    *from = f;
    *to = t;
    return 1;
}

void record_fmt_exact(char *buf, size_t n, double v)
{
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

/* Append s to the growing text b (len, cap); -1 when out of memory. */
static int put(char **b, size_t *len, size_t *cap, const char *s)
{
    size_t k = strlen(s);
    if (*len + k + 1 > *cap) {
        size_t nc = (*cap ? *cap * 2 : 256) + k;
        char *nb = realloc(*b, nc);
        if (!nb)
            return -1;
        *b = nb;
        *cap = nc;
    }
    memcpy(*b + *len, s, k + 1);
    *len += k;
    return 0;
}

char *record_options_json(double dx_km, int nx, const EffectSet *effects)
{
    char *b = NULL, num[48];
    size_t len = 0, cap = 0;
    int bad = 0;
    record_fmt_exact(num, sizeof num, dx_km);
    bad |= put(&b, &len, &cap, "{\"dx_km\":") | put(&b, &len, &cap, num);
    snprintf(num, sizeof num, ",\"nx\":%d,\"effects\":{", nx);
    bad |= put(&b, &len, &cap, num);
    int first = 1;
    for (int i = 0; effect_registry[i]; i++) {
        const EffectInst *e = effects_get(effects, effect_registry[i]->name);
        if (!e)
            continue;
        const EffectDef *d = e->def;
        /* effect and key names are the registry's own: plain ASCII identifiers */
        bad |= put(&b, &len, &cap, first ? "\"" : ",\"") | put(&b, &len, &cap, d->name)
               | put(&b, &len, &cap, "\":{");
        first = 0;
        for (int k = 0; k < d->nparams; k++) {
            double v = e->p[k];
            bad |= put(&b, &len, &cap, k ? ",\"" : "\"") | put(&b, &len, &cap, d->params[k].key)
                   | put(&b, &len, &cap, "\":");
            if (isnan(v) || isinf(v))
                bad |= put(&b, &len, &cap, "null");
            else if (d->params[k].names)
                bad |= put(&b, &len, &cap, "\"") | put(&b, &len, &cap, d->params[k].names[(int)v])
                       | put(&b, &len, &cap, "\"");
            else {
                record_fmt_exact(num, sizeof num, v);
                bad |= put(&b, &len, &cap, num);
            }
        }
        bad |= put(&b, &len, &cap, "}");
    }
    bad |= put(&b, &len, &cap, "}}");
    if (bad) {
        free(b);
        return NULL;
    }
    return b;
}

double record_penalties(const ScoreParts *p)
{
    double sum = 0; /* the penalties in the table's order (a v2 run's unfinished_penalty is NAN) */
    for (int i = 0; i < PARTS_N; i++)
        if (parts_fields[i].sign < 0 && !isnan(parts_value(p, i)))
            sum += parts_value(p, i);
    return sum;
}

void record_free_all(RunRecord *r, int n)
{
    if (!r)
        return;
    for (int i = 0; i < n; i++)
        record_free(&r[i]);
    free(r);
}
