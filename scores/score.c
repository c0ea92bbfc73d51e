/* score.c — the bonus/penalty policy (see score.h, policy.ini). */
#include "score.h"

#include "../src/invariant.h"
#include "parts.h"
#include "../src/driver.h"
#include "../src/fnv.h"
#include "../src/inifile.h"
#include "../src/line.h"
#include "../src/optimize.h"
#include "../src/setup.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void score_policy_default(ScorePolicy *p)
{
    memset(p, 0, sizeof *p);
    p->base = 100;
    ed_strlcpy(p->reference, "auto", sizeof p->reference);
    p->fuel_band_pct = 2;
    p->fuel_penalty_per_pct = 0.5;
    p->fuel_penalty_max = 60;
    p->fuel_bonus_per_pct = 2;
    p->fuel_bonus_max = 20;
    p->score_late_grace_s = 30;
    p->late_per_min = 3;
    p->early_tolerance_s = OPTIMIZE_EARLY_TOL_S; /* 30: the tolerance the reference plan keeps */
    p->early_pass_per_min = 2;
    p->early_arrival_per_min = 0;
    p->unreached_per_point = 10;
    p->overspeed_per_kmh_km = 2;
    p->braking_per_event = 2;
    p->score_stop_grace_m = 10;
    p->stop_per_m = 0.1;
    p->stop_max_per_stop = 5;
    p->missed_per_stop = 15;
    p->not_finished = 60;
    p->per_pct_not_covered = 1;
    score_policy_json(p);
}

/* The keys of policy.ini, bound to q's fields, in the file's order; returns how many. */
static int policy_keys(ScorePolicy *q, IniKey *keys)
{
#define W(sec, key, field, hi) {sec, key, INI_NUM, &q->field, 0, 0, 0, hi, 0}
    const IniKey k[] = {
        W("score", "base", base, 1000),
        {"fuel", "reference", INI_STR, q->reference, sizeof q->reference, 0, 0, 0, 0},
        W("fuel", "band_pct", fuel_band_pct, 100),
        W("fuel", "penalty_per_pct", fuel_penalty_per_pct, 1000),
        W("fuel", "penalty_max", fuel_penalty_max, 1000),
        W("fuel", "bonus_per_pct", fuel_bonus_per_pct, 1000),
        W("fuel", "bonus_max", fuel_bonus_max, 1000),
        W("punctuality", "late_tolerance_s", score_late_grace_s, 3600),
        W("punctuality", "late_per_min", late_per_min, 1000),
        W("punctuality", "early_tolerance_s", early_tolerance_s, 3600),
        W("punctuality", "early_pass_per_min", early_pass_per_min, 1000),
        W("punctuality", "early_arrival_per_min", early_arrival_per_min, 1000),
        W("punctuality", "unreached_per_point", unreached_per_point, 1000),
        W("overspeed", "per_kmh_km", overspeed_per_kmh_km, 1000),
        W("braking", "per_event", braking_per_event, 1000),
        W("stops", "tolerance_m", score_stop_grace_m, 1000),
        W("stops", "per_m", stop_per_m, 1000),
        W("stops", "max_per_stop", stop_max_per_stop, 1000),
        W("stops", "missed_per_stop", missed_per_stop, 1000),
        W("finish", "not_finished", not_finished, 1000),
        W("finish", "per_pct_not_covered", per_pct_not_covered, 1000),
    };
#undef W
    int n = (int)(sizeof k / sizeof k[0]);
    memcpy(keys, k, sizeof k);
    return n;
}

#define POLICY_NKEYS 32

void score_policy_json(ScorePolicy *p)
{
    IniKey keys[POLICY_NKEYS];
    int n = policy_keys(p, keys);
    size_t len = 0, cap = sizeof p->json;
    char *b = p->json;
    const char *sec = NULL;
    len += (size_t)snprintf(b + len, cap - len, "{");
    for (int i = 0; i < n && len < cap; i++) {
        const IniKey *k = &keys[i];
        int new_sec = !sec || strcmp(sec, k->section) != 0;
        if (new_sec)
            len += (size_t)snprintf(b + len, cap - len, "%s\"%s\":{", sec ? "}," : "", k->section);
        sec = k->section;
        if (len >= cap)
            break;
        char num[48];
        if (k->type == INI_STR) /* reference: one of three plain words (checked on load) */
            snprintf(num, sizeof num, "\"%.40s\"", (const char *)k->dst);
        else
            record_fmt_exact(num, sizeof num, *(const double *)k->dst);
        len += (size_t)snprintf(b + len, cap - len, "%s\"%s\":%s", new_sec ? "" : ",", k->key, num);
    }
    if (len < cap)
        snprintf(b + len, cap - len, "%s}", sec ? "}" : "");
    text_hash_hex(ed_fnv1a(ED_FNV_OFFSET, p->json, strlen(p->json)), p->hash);
}

int score_policy_from_json(ScorePolicy *p, const char *json)
{
    ScorePolicy q;
    score_policy_default(&q);
    IniKey keys[POLICY_NKEYS];
    int n = policy_keys(&q, keys);
    cJSON *o = cJSON_Parse(json);
    int bad = !cJSON_IsObject(o);
    for (int i = 0; i < n && !bad; i++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(o, keys[i].section),
                                                          keys[i].key);
        if (keys[i].type == INI_STR && cJSON_IsString(v))
            ed_strlcpy(keys[i].dst, v->valuestring, keys[i].dst_size);
        else if (keys[i].type == INI_NUM && cJSON_IsNumber(v))
            *(double *)keys[i].dst = v->valuedouble;
        else
            bad = 1;
    }
    cJSON_Delete(o);
    if (bad)
        return -1;
    score_policy_json(&q);
    if (strcmp(q.json, json) != 0) /* read back exactly, or it is not this policy */
        return -1;
    ed_strlcpy(q.path, "", sizeof q.path);
    *p = q;
    return 0;
}

int score_policy_load(ScorePolicy *p, const char *path, EdError *err)
{
    ScorePolicy q;
    score_policy_default(&q);
    IniKey keys[POLICY_NKEYS];
    int nkeys = policy_keys(&q, keys);
    if (ini_load(path, keys, nkeys, NULL, NULL, NULL, err) < 0)
        return -1;
    if (strcmp(q.reference, "auto") && strcmp(q.reference, "best-run") && strcmp(q.reference, "coast-driver")) {
        int line = ini_key_line(keys, nkeys, "fuel", "reference");
        return ed_fail(err, path, line, "[fuel] reference = '%s': expected auto, best-run or coast-driver",
                       q.reference);
    }
    ed_strlcpy(q.path, path, sizeof q.path);
    score_policy_json(&q);
    *p = q;
    return 0;
}

int score_policy_find(ScorePolicy *p, const char *path, EdError *err)
{
    char found[ED_ERR_FILE];
    if (!path) {
        const char *env = getenv("ECODRIVE_POLICY");
        if (env && *env)
            path = env;
        else /* the working directory's, else the data directory's (setup_data_path) */
            path = setup_data_path(SCORE_POLICY_DEFAULT, 0, found, sizeof found);
    }
    if (!path) {
        score_policy_default(p);
        return 0;
    }
    return score_policy_load(p, path, err);
}

/* ---- the reference ---- */

static int coast_reference(const Line *line, const Stock *stock, const SimOptions *opt, double *fuel_l,
                           EdError *err)
{
    Sim sim;
    if (sim_init(&sim, line, stock, opt, err) < 0)
        return -1;
    SimStatus stt = driver_run(&sim, DRIVER_COAST, NULL, NULL);
    *fuel_l = stt == SIM_FINISHED ? sim.s.fuel_l : NAN;
    sim_free(&sim);
    return 0;
}

/* The reference: its kind ("plan", "best-run", …) and its fuel. */
static void set_ref(ScoreRef *ref, const char *kind, double fuel_l)
{
    ed_strlcpy(ref->kind, kind, sizeof ref->kind);
    ref->fuel_l = fuel_l;
}

int score_plan_reference(Store *st, const ScorePolicy *p, const Line *line, const Stock *stock, const SimOptions *opt,
                          ScorePlanRefFn plan_fn, void *plan_ctx, ScoreRef *ref, EdError *err)
{
    set_ref(ref, "none", NAN);
    double f = NAN;
    if (strcmp(p->reference, "auto") != 0 || !plan_fn)
        return 0;
    int r = plan_fn(plan_ctx, st, line, stock, opt, &f, err);
    if (r < 0)
        return -1;
    if (r > 0 && f > 0) {
        set_ref(ref, "plan", f);
        return 1;
    }
    return 0;
}

int score_reference(Store *st, const ScorePolicy *p, const Line *line, const Stock *stock, const SimOptions *opt,
                    ScorePlanRefFn plan_fn, void *plan_ctx, ScoreRef *ref, EdError *err)
{
    int r = score_plan_reference(st, p, line, stock, opt, plan_fn, plan_ctx, ref, err);
    if (r != 0)
        return r < 0 ? -1 : 0;
    int want_best = strcmp(p->reference, "auto") == 0 || strcmp(p->reference, "best-run") == 0;
    double f = NAN;
    if (want_best && st) {
        char lh[17], sh[17];
        text_hash_hex(line->hash, lh);
        text_hash_hex(stock->hash, sh);
        if (store_best_on_time_fuel(st, lh, sh, &f, err) < 0)
            return -1;
        if (f > 0) {
            set_ref(ref, "best-run", f);
            return 0;
        }
    }
    if (coast_reference(line, stock, opt, &f, err) < 0)
        return -1;
    if (f > 0)
        set_ref(ref, "coast-driver", f);
    return 0;
}

/* ---- the score ---- */

static double minf(double a, double b)
{
    return a < b ? a : b;
}

void score_run(const ScorePolicy *p, RunRecord *r, const ScoreRef *ref)
{
    ScoreParts *s = &r->parts;
    memset(s, 0, sizeof *s);
    ed_strlcpy(s->ref_kind, ref ? ref->kind : "none", sizeof s->ref_kind);
    s->ref_fuel_l = ref ? ref->fuel_l : NAN;
    ed_strlcpy(s->policy_hash, p->hash, sizeof s->policy_hash);
    s->fuel_pct = NAN;
    char *pj = strdup(p->json);
    if (pj) {
        free(r->policy);
        r->policy = pj;
    }

    /* an overrun drove the whole line: its fuel is judged, its missed terminus counted below */
    int finished = r->status == RUN_FINISHED || r->status == RUN_OVERRAN;
    int on_time = finished;
    for (int i = 0; i < r->ntiming; i++) {
        const RunTiming *t = &r->timing[i];
        if (!t->reached || isnan(t->delay_s)) {
            s->unreached_penalty += p->unreached_per_point;
            on_time = 0;
            continue;
        }
        double late_s = t->delay_s - p->score_late_grace_s;
        if (late_s > 0) {
            s->late_penalty += p->late_per_min * late_s / 60.0;
            on_time = 0;
        }
        double early_s = -t->delay_s - p->early_tolerance_s;
        if (early_s > 0)
            s->early_penalty += (t->stop ? p->early_arrival_per_min : p->early_pass_per_min) * early_s / 60.0;
        if (t->stop && !t->stopped) {
            s->missed_penalty += p->missed_per_stop;
            on_time = 0;
        } else if (t->stop && !isnan(t->stop_error_m)) {
            double off = fabs(t->stop_error_m) - p->score_stop_grace_m;
            if (off > 0)
                s->stop_penalty += minf(p->stop_max_per_stop, p->stop_per_m * off);
        }
    }
    r->on_time = on_time;
    s->overspeed_penalty = p->overspeed_per_kmh_km * (isnan(r->overspeed_kmh_km) ? 0 : r->overspeed_kmh_km);
    s->braking_penalty = p->braking_per_event * r->decel_events;

    /* fuel only means something over the whole line */
    double ref_l = s->ref_fuel_l;
    if (finished && ref_l > 0 && r->fuel_l >= 0) {
        double pct = 100.0 * (r->fuel_l - ref_l) / ref_l; /* + = more than the reference */
        double over = pct - p->fuel_band_pct, under = -pct - p->fuel_band_pct;
        s->fuel_pct = pct;
        if (over > 0) {
            s->fuel_penalty = minf(p->fuel_penalty_max, p->fuel_penalty_per_pct * over);
            s->fuel_capped = p->fuel_penalty_per_pct * over > p->fuel_penalty_max;
        }
        if (under > 0 && on_time) {
            s->fuel_bonus = minf(p->fuel_bonus_max, p->fuel_bonus_per_pct * under);
            s->fuel_capped = p->fuel_bonus_per_pct * under > p->fuel_bonus_max;
        }
    }
    /* a run that did not reach the terminus: fuel is not judged on it, so it loses at
     * least what the worst fuel would cost, and more the less of the line it covered */
    if (!finished) {
        double line_km = r->ntiming > 0 ? r->timing[r->ntiming - 1].km : 0;
        double covered = line_km > 0 && r->distance_km > 0 ? r->distance_km / line_km : 0;
        if (covered > 1)
            covered = 1;
        s->unfinished_penalty = p->not_finished + p->per_pct_not_covered * 100.0 * (1 - covered);
    }
    s->score = p->base + s->fuel_bonus - record_penalties(s);
}

int score_parts_add_up(const ScorePolicy *p, const ScoreParts *s)
{
    double bonus = 0; /* the table's added parts (the fuel bonus) */
    for (int i = 0; i < PARTS_N; i++)
        if (parts_fields[i].sign > 0)
            bonus += parts_value(s, i);
    if (!isfinite(bonus) || !isfinite(record_penalties(s)))
        return 0;
    double want = p->base + bonus - record_penalties(s);
    return isfinite(s->score) && fabs(s->score - want) <= 1e-9 * fmax(1.0, fabs(want));
}

int score_record(Store *st, const ScorePolicy *p, RunRecord *r, const Line *line, const Stock *stock,
                 const SimOptions *opt, ScorePlanRefFn plan_fn, void *plan_ctx, EdError *err)
{
    ScoreRef ref;
    if (score_reference(st, p, line, stock, opt, plan_fn, plan_ctx, &ref, err) < 0)
        return -1;
    score_run(p, r, &ref);
    if (NEVER(!score_parts_add_up(p, &r->parts)))
        return ed_fail(err, "", 0, "the score of run %s does not add up (score = base + bonus - parts): not stored",
                       r->id);
    return st ? store_add_run(st, r, err) : 0;
}
