/* record_json.c — the JSON form of a run record (see record_json.h): one writer
 * for the exports and the pending files, and the strict reader of a pending
 * file's record. */
#include "record_json.h"

#include "parts.h"

#include "../src/jsonutil.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

/* The members of a timing point and of an event that are plain values: one table for the
 * writer and the reader, in the order they are written. */
typedef EdJsonField Field; /* keep_only: written only in the pending form (RECORD_JSON_KEEP) */
#define F_NUM ED_JSON_NUM
#define F_INT ED_JSON_INT
#define F_FLAG ED_JSON_FLAG
#define F_STR ED_JSON_STR

#define TF(key, kind, m) ED_JSON_FIELD(RunTiming, key, kind, m)
static const Field timing_fields[] = {
    TF("idx", F_INT, idx),           TF("station", F_STR, station),   TF("km", F_NUM, km),
    TF("stop", F_FLAG, stop),        TF("scheduled_s", F_NUM, scheduled_s), TF("actual_s", F_NUM, actual_s),
    TF("delay_s", F_NUM, delay_s),   TF("stopped", F_FLAG, stopped),  TF("stop_error_m", F_NUM, stop_error_m),
    {"reached", F_FLAG, offsetof(RunTiming, reached), sizeof(int), 1},
};
#undef TF
#define EF(key, m) {key, F_NUM, offsetof(RunEvent, m), sizeof(double), 0}
static const Field event_fields[] = {EF("km", km), EF("time_s", time_s), EF("value", value), EF("value2", value2)};
#undef EF
/* the run's own members: its names, then its figures (mode and status between them) */
#define RF(key, kind, m) ED_JSON_FIELD(RunRecord, key, kind, m)
static const Field run_names[] = {
    RF("id", F_STR, id),           RF("driver", F_STR, driver), RF("line", F_STR, line_id), RF("line_hash", F_STR, line_hash),
    RF("stock", F_STR, stock_id),  RF("stock_hash", F_STR, stock_hash), RF("date", F_STR, date),
};
static const Field run_figures[] = {
    RF("time_s", F_NUM, time_s),   RF("distance_km", F_NUM, distance_km), RF("fuel_l", F_NUM, fuel_l),
    RF("fuel_l_per_km", F_NUM, fuel_l_per_km), RF("co2_kg", F_NUM, co2_kg), RF("cost", F_NUM, cost),
    RF("delay_s", F_NUM, delay_s), RF("on_time", F_FLAG, on_time), RF("overspeed_events", F_INT, overspeed_events),
    RF("decel_events", F_INT, decel_events), RF("late_events", F_INT, late_events),
    RF("missed_stops", F_INT, missed_stops), RF("overspeed_kmh_km", F_NUM, overspeed_kmh_km),
};
#undef RF
#define NFIELDS(t) ED_JSON_NFIELDS(t)

#define AT(rec, f, type) ((type *)(void *)((char *)(rec) + (f)->off))

static void add_parts(cJSON *o, const ScoreParts *p, int dg)
{
    ed_json_num(o, "score", p->score, dg);
    cJSON_AddStringToObject(o, "ref_kind", p->ref_kind);
    ed_json_num(o, "ref_fuel_l", p->ref_fuel_l, dg);
    /* the parts (parts.h): the bonus, then "penalty" (their sum), then each penalty */
    for (int i = 0; i < PARTS_N; i++) {
        ed_json_num(o, parts_fields[i].column, parts_value(p, i), dg);
        if (parts_fields[i].sign > 0)
            ed_json_num(o, "penalty", record_penalties(p), dg);
    }
    cJSON_AddStringToObject(o, "policy_hash", p->policy_hash);
}

/* An event's kind and station, before its plain members. */
static void event_head(cJSON *p, const void *row)
{
    const RunEvent *e = row;
    cJSON_AddStringToObject(p, "kind", sim_event_name(e->kind));
    if (e->station >= 0)
        cJSON_AddNumberToObject(p, "station", e->station);
}


/* key: the bytes b[n] as lower-case hex.  0, or -1 out of memory. */
static int add_hex(cJSON *o, const char *key, const unsigned char *b, size_t n)
{
    char *hex = malloc(n * 2 + 1);
    if (!hex)
        return -1;
    static const char digits[] = "0123456789abcdef";
    for (size_t i = 0; i < n; i++) {
        hex[2 * i] = digits[b[i] >> 4];
        hex[2 * i + 1] = digits[b[i] & 15];
    }
    hex[n * 2] = '\0';
    cJSON *v = cJSON_AddStringToObject(o, key, hex);
    free(hex);
    return v ? 0 : -1;
}

/* o[key]: an array of n objects, one per row (size bytes each): head's members (if any), then f's. */
static int add_rows(cJSON *o, const char *key, const void *rows, int n, size_t size, const Field *f, int nf,
                    void (*head)(cJSON *, const void *), int keep, int dg)
{
    cJSON *arr = cJSON_AddArrayToObject(o, key);
    if (!arr)
        return -1;
    for (int i = 0; i < n; i++) {
        const void *row = (const char *)rows + (size_t)i * size;
        cJSON *p = cJSON_CreateObject();
        if (!p)
            return -1;
        if (head)
            head(p, row);
        ed_json_put_fields(p, row, f, nf, keep, dg);
        cJSON_AddItemToArray(arr, p);
    }
    return 0;
}

int record_json_add(cJSON *o, const RunRecord *r, unsigned flags)
{
    int keep = (flags & RECORD_JSON_KEEP) != 0, full = keep || (flags & RECORD_JSON_FULL);
    int dg = keep ? 17 : 0;
    ed_json_put_fields(o, r, run_names, NFIELDS(run_names), keep, dg);
    cJSON_AddStringToObject(o, "mode", text_mode_name(r->mode));
    cJSON_AddStringToObject(o, "status", text_status_name(r->status));
    ed_json_put_fields(o, r, run_figures, NFIELDS(run_figures), keep, dg);
    ed_json_num(o, "score", r->parts.score, dg);
    cJSON *po = cJSON_AddObjectToObject(o, "parts");
    if (!po)
        return -1;
    add_parts(po, &r->parts, dg);
    /* what judged the run: the options as an object (docs/formats.md), the policy's values */
    if (keep) {
        if (r->options)
            cJSON_AddStringToObject(o, "options_text", r->options);
        if (r->policy)
            cJSON_AddStringToObject(o, "policy_text", r->policy);
    } else {
        cJSON *oo = r->options ? cJSON_Parse(r->options) : NULL;
        cJSON_AddItemToObject(o, "options", oo ? oo : cJSON_CreateNull());
        cJSON *pp = r->policy ? cJSON_Parse(r->policy) : NULL;
        if (pp || full)
            cJSON_AddItemToObject(o, "policy", pp ? pp : cJSON_CreateNull());
    }
    if (!full)
        return 0;
    if (add_rows(o, "timing", r->timing, r->ntiming, sizeof *r->timing, timing_fields, NFIELDS(timing_fields), NULL,
                 keep, dg) < 0
        || add_rows(o, "events", r->events, r->nevents, sizeof *r->events, event_fields, NFIELDS(event_fields),
                    event_head, keep, dg) < 0)
        return -1;
    cJSON_AddNumberToObject(o, "trace_points", (double)(r->trace_len / STORE_TRACE_REC));
    if (keep && r->trace && r->trace_len) {
        cJSON_AddStringToObject(o, "trace_format", STORE_TRACE_FORMAT);
        if (add_hex(o, "trace", r->trace, r->trace_len) < 0)
            return -1;
    }
    /* what the cab's advisory showed (v5): only a run that has it carries the keys */
    if (keep && r->advice && r->advice_len) {
        cJSON_AddStringToObject(o, "advice_format", STORE_ADVICE_FORMAT);
        if (add_hex(o, "advice", r->advice, r->advice_len) < 0)
            return -1;
    }
    return 0;
}

/* ---- reading: strict getters, a missing or mistyped member sets *bad ---- */

static double gnum(const cJSON *o, const char *k, int *bad)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    if (cJSON_IsNull(v))
        return NAN;
    if (!cJSON_IsNumber(v)) {
        *bad = 1;
        return NAN;
    }
    return v->valuedouble;
}

static int gint(const cJSON *o, const char *k, int lo, int hi, int *bad)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    if (!cJSON_IsNumber(v) || !(v->valuedouble >= lo && v->valuedouble <= hi)
        || v->valuedouble != floor(v->valuedouble)) {
        *bad = 1;
        return 0;
    }
    return (int)v->valuedouble;
}

/* true/false, or the previous version's 0/1 */
static int gflag(const cJSON *o, const char *k, int *bad)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    if (cJSON_IsBool(v))
        return cJSON_IsTrue(v);
    return gint(o, k, 0, 1, bad);
}

static void gstr(const cJSON *o, const char *k, char *dst, size_t n, int *bad)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    if (!cJSON_IsString(v) || !v->valuestring || strlen(v->valuestring) >= n || !text_name_ok(v->valuestring)) {
        *bad = 1;
        dst[0] = '\0';
        return;
    }
    ed_strlcpy(dst, v->valuestring, n);
}

/* k, else (the previous version's key) old */
static void gstr2(const cJSON *o, const char *k, const char *old, char *dst, size_t n, int *bad)
{
    gstr(o, cJSON_GetObjectItemCaseSensitive(o, k) ? k : old, dst, n, bad);
}

/* Every field of f into rec (the pending form: keep_only fields too). */
static void get_fields(const cJSON *o, void *rec, const Field *f, int n, int *bad)
{
    for (int i = 0; i < n; i++, f++)
        switch (f->kind) {
        case F_NUM: *AT(rec, f, double) = gnum(o, f->key, bad); break;
        case F_INT: *AT(rec, f, int) = gint(o, f->key, 0, 1000000, bad); break;
        case F_FLAG: *AT(rec, f, int) = gflag(o, f->key, bad); break;
        case F_STR: gstr(o, f->key, AT(rec, f, char), f->size, bad); break;
        case ED_JSON_LONG: *bad = 1; break; /* no member of a run record is a long */
        }
}

static int hexval(int c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
}

/* The hex member key (with its format member fkey naming fmt), whole records of rec bytes of
 * at most STORE_TRACE_MAX, into *out, *len (untouched when the member is absent).  0, -1 a bad
 * member, -2 out of memory. */
static int get_hex(const cJSON *o, const char *key, const char *fkey, const char *fmt, size_t rec,
                   unsigned char **out, size_t *len)
{
    const cJSON *tr = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!tr)
        return 0;
    const cJSON *tf = cJSON_GetObjectItemCaseSensitive(o, fkey);
    if (!cJSON_IsString(tr) || !cJSON_IsString(tf) || strcmp(tf->valuestring, fmt) != 0)
        return -1;
    size_t hl = strlen(tr->valuestring);
    if (hl % (2 * rec) != 0 || hl / 2 > STORE_TRACE_MAX)
        return -1;
    *len = hl / 2;
    *out = malloc(*len ? *len : 1);
    if (!*out)
        return -2;
    for (size_t k = 0; k < *len; k++) {
        int a = hexval(tr->valuestring[2 * k]), b = hexval(tr->valuestring[2 * k + 1]);
        if (a < 0 || b < 0)
            return -1;
        (*out)[k] = (unsigned char)(a << 4 | b);
    }
    return 0;
}

int record_json_read(const cJSON *o, RunRecord *r)
{
    memset(r, 0, sizeof *r);
    int bad = 0;
    char buf[32];
    gstr(o, "id", r->id, sizeof r->id, &bad);
    gstr(o, "driver", r->driver, sizeof r->driver, &bad);
    gstr2(o, "line", "line_id", r->line_id, sizeof r->line_id, &bad);
    gstr(o, "line_hash", r->line_hash, sizeof r->line_hash, &bad);
    gstr2(o, "stock", "stock_id", r->stock_id, sizeof r->stock_id, &bad);
    gstr(o, "stock_hash", r->stock_hash, sizeof r->stock_hash, &bad);
    gstr(o, "date", r->date, sizeof r->date, &bad);
    gstr(o, "mode", buf, sizeof buf, &bad);
    if (!bad && text_mode_parse(buf, &r->mode) < 0)
        bad = 1;
    gstr(o, "status", buf, sizeof buf, &bad);
    if (!bad && text_status_parse(buf, &r->status) < 0)
        bad = 1;
    r->time_s = gnum(o, "time_s", &bad);
    r->distance_km = gnum(o, "distance_km", &bad);
    r->fuel_l = gnum(o, "fuel_l", &bad);
    r->fuel_l_per_km = gnum(o, "fuel_l_per_km", &bad);
    r->co2_kg = gnum(o, "co2_kg", &bad);
    r->cost = gnum(o, "cost", &bad);
    r->delay_s = gnum(o, "delay_s", &bad);
    r->on_time = gflag(o, "on_time", &bad);
    r->overspeed_events = gint(o, "overspeed_events", 0, 100000000, &bad);
    r->decel_events = gint(o, "decel_events", 0, 100000000, &bad);
    r->late_events = gint(o, "late_events", 0, 100000000, &bad);
    r->missed_stops = gint(o, "missed_stops", 0, 100000000, &bad);
    r->overspeed_kmh_km = gnum(o, "overspeed_kmh_km", &bad);
    const cJSON *po = cJSON_GetObjectItemCaseSensitive(o, "parts");
    ScoreParts *p = &r->parts;
    if (!cJSON_IsObject(po)) {
        bad = 1;
    } else {
        p->score = gnum(po, "score", &bad);
        gstr(po, "ref_kind", p->ref_kind, sizeof p->ref_kind, &bad);
        p->ref_fuel_l = gnum(po, "ref_fuel_l", &bad);
        gstr(po, "policy_hash", p->policy_hash, sizeof p->policy_hash, &bad);
        /* the parts (parts.h); unfinished_penalty is absent in a pending file of the previous
         * version: not known */
        for (int k = 0; k < PARTS_N; k++) {
            const char *key = parts_fields[k].column;
            *parts_at(p, k) = cJSON_GetObjectItemCaseSensitive(po, key) || strcmp(key, "unfinished_penalty") != 0
                                  ? gnum(po, key, &bad)
                                  : NAN;
        }
        p->fuel_pct = NAN;
    }
    /* options and policy texts: absent in a pending file of the previous version */
    for (int k = 0; k < 2 && !bad; k++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k ? "policy_text" : "options_text");
        if (!v)
            continue;
        if (!cJSON_IsString(v) || !v->valuestring || strlen(v->valuestring) >= 4096
            || !text_name_ok(v->valuestring)) {
            bad = 1;
            break;
        }
        char *c = strdup(v->valuestring);
        if (!c)
            goto oom;
        *(k ? &r->policy : &r->options) = c;
    }
    const cJSON *ta = cJSON_GetObjectItemCaseSensitive(o, "timing");
    const cJSON *ea = cJSON_GetObjectItemCaseSensitive(o, "events");
    if (!cJSON_IsArray(ta) || !cJSON_IsArray(ea))
        bad = 1;
    if (bad)
        goto bad;
    int nt = cJSON_GetArraySize(ta), ne = cJSON_GetArraySize(ea);
    r->timing = calloc(nt ? (size_t)nt : 1, sizeof *r->timing);
    r->events = calloc(ne ? (size_t)ne : 1, sizeof *r->events);
    if (!r->timing || !r->events)
        goto oom;
    const cJSON *e;
    int i = 0;
    cJSON_ArrayForEach(e, ta) {
        get_fields(e, &r->timing[i++], timing_fields, NFIELDS(timing_fields), &bad);
    }
    r->ntiming = nt;
    i = 0;
    cJSON_ArrayForEach(e, ea) {
        RunEvent *ev = &r->events[i++];
        gstr(e, "kind", buf, sizeof buf, &bad);
        if (!bad && text_event_parse(buf, &ev->kind) < 0)
            bad = 1;
        ev->station = cJSON_GetObjectItemCaseSensitive(e, "station") ? gint(e, "station", -1, 1000000, &bad) : -1;
        get_fields(e, ev, event_fields, NFIELDS(event_fields), &bad);
    }
    r->nevents = ne;
    if (bad)
        goto bad;
    int hr = get_hex(o, "trace", "trace_format", STORE_TRACE_FORMAT, STORE_TRACE_REC, &r->trace, &r->trace_len);
    if (hr == 0)
        hr = get_hex(o, "advice", "advice_format", STORE_ADVICE_FORMAT, STORE_ADVICE_REC, &r->advice, &r->advice_len);
    if (hr == -1)
        goto bad;
    if (hr == -2)
        goto oom;
    return 0;
bad:
    record_free(r);
    return -1;
oom:
    record_free(r);
    return -2;
}
