/* ref_check.c — a run's plan reference checked here (ref_check.h). */
#include "ref_check.h"

#include "run_content.h"

#include "plan_cache.h"
#include "score.h"

#include "../src/setup.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct RefCheckEntry {
    char  *key;     /* line_id \n line_hash \n stock_id \n stock_hash \n options */
    int    status;  /* REF_OK (a plan here: plan_l), REF_UNCHECKED (why), -1 (why) */
    double plan_l;
    char   why[200];
};

void ref_check_init(RefCheck *rc, Store *cache)
{
    memset(rc, 0, sizeof *rc);
    rc->cache = cache;
}

void ref_check_free(RefCheck *rc)
{
    for (int i = 0; i < rc->n; i++)
        free(rc->v[i].key);
    free(rc->v);
    memset(rc, 0, sizeof *rc);
}

/* The effects of an options text into set (every effect named in it, its parameters as
 * written, null = not set); *part 1 with from/to when the text names a part.  0, or -1 with why. */
static int parse_options(const char *options, EffectSet *set, int *part, int *from, int *to, char *why, size_t n)
{
    memset(set, 0, sizeof *set);
    *part = 0;
    cJSON *o = cJSON_Parse(options);
    const cJSON *eff = cJSON_GetObjectItemCaseSensitive(o, "effects");
    if (!cJSON_IsObject(eff)) {
        cJSON_Delete(o);
        return snprintf(why, n, "its options name no effects (a v2 run)"), -1;
    }
    for (const cJSON *e = eff->child; e; e = e->next) {
        EffectInst in;
        if (effect_parse(e->string, "", &in, why, n) < 0)
            goto bad;
        for (const cJSON *p = e->child; p; p = p->next) {
            int k = effect_param_index(in.def, p->string);
            if (k < 0) {
                snprintf(why, n, "effect %s has no parameter %s", e->string, p->string);
                goto bad;
            }
            if (cJSON_IsNumber(p))
                in.p[k] = p->valuedouble;
            else if (cJSON_IsNull(p))
                in.p[k] = NAN;
            else if (cJSON_IsString(p)) {
                char arg[160];
                EffectInst one;
                snprintf(arg, sizeof arg, "%s:%s", p->string, p->valuestring);
                if (effect_parse(e->string, arg, &one, why, n) < 0)
                    goto bad;
                in.p[k] = one.p[k];
            } else {
                snprintf(why, n, "effect %s: %s is not a value", e->string, p->string);
                goto bad;
            }
        }
        effects_enable(set, &in);
    }
    const cJSON *pt = cJSON_GetObjectItemCaseSensitive(o, "part");
    if (pt) {
        const cJSON *f = cJSON_GetObjectItemCaseSensitive(pt, "from"), *t = cJSON_GetObjectItemCaseSensitive(pt, "to");
        if (!cJSON_IsNumber(f) || !cJSON_IsNumber(t)) {
            snprintf(why, n, "its part is not {from, to}");
            goto bad;
        }
        *part = 1;
        *from = f->valueint;
        *to = t->valueint;
    }
    cJSON_Delete(o);
    return 0;
bad:
    cJSON_Delete(o);
    return -1;
}

/* The plan for one key, computed into e. */
static void plan_of(RefCheck *rc, RefCheckEntry *e, const char *line_id, const char *line_hash, const char *stock_id,
                    const char *stock_hash, const char *options)
{
    RunSetup rs;
    EdError err;
    e->status = REF_UNCHECKED;
    if (run_content_load(&rs, line_id, stock_id, &err) != ED_GO_ON) {
        snprintf(e->why, sizeof e->why, "line %.40s or stock %.40s is not on this machine", line_id, stock_id);
        return;
    }
    char lh[17], sh[17], now[17];
    text_hash_hex(rs.line.hash, lh);
    text_hash_hex(rs.stock.hash, sh);
    /* the stock strictly: a plan reference is always of a run with a stock hash */
    if (!stock_hash[0] || run_content_changed(&rs.line, &rs.stock, line_hash, stock_hash, now) != RUN_CONTENT_SAME) {
        snprintf(e->why, sizeof e->why, "line %.40s (%s) or stock %.40s (%s) here has other content than the run's",
                 line_id, lh, stock_id, sh);
        setup_free(&rs);
        return;
    }
    int part = 0, from = 0, to = 0;
    if (parse_options(options, &rs.opt.effects, &part, &from, &to, e->why, sizeof e->why) < 0) {
        setup_free(&rs);
        return;
    }
    /* the options read back must be the run's text exactly, else this is not its plan */
    char *again = record_options_json(rs.opt.dx_km, 1, &rs.opt.effects);
    const char *eff_run = strstr(options, "\"effects\":"), *eff_here = again ? strstr(again, "\"effects\":") : NULL;
    size_t len_here = eff_here ? strlen(eff_here) - 1 : 0; /* without the closing brace */
    if (!eff_run || !eff_here || strncmp(eff_run, eff_here, len_here) != 0) {
        snprintf(e->why, sizeof e->why, "its options do not read back as this ecodrive writes them");
        free(again);
        setup_free(&rs);
        return;
    }
    free(again);
    ScorePlanCtx pc;
    memset(&pc, 0, sizeof pc);
    pc.no_cache = rc->cache == NULL;
    pc.part = part;
    pc.from_station = from;
    pc.to_station = to;
    double fuel = NAN;
    int r = score_plan_optimizer(&pc, rc->cache, &rs.line, &rs.stock, &rs.opt, &fuel, &err);
    rc->planned++;
    if (r < 0) {
        e->status = -1;
        snprintf(e->why, sizeof e->why, "planning its reference: %.150s", err.msg);
    } else if (r == 0) {
        e->status = REF_OK;
        e->plan_l = NAN; /* no plan keeps the timetable here: no run may claim one */
    } else {
        e->status = REF_OK;
        e->plan_l = fuel;
    }
    setup_free(&rs);
}

int ref_check_run(RefCheck *rc, const char *line_id, const char *line_hash, const char *stock_id,
                  const char *stock_hash, const char *options, const char *ref_kind, double ref_fuel_l,
                  double *plan_l, char *why, size_t n)
{
    *plan_l = NAN;
    if (!ref_kind || strcmp(ref_kind, "plan") != 0)
        return snprintf(why, n, "its reference is %s, not the plan", ref_kind && *ref_kind ? ref_kind : "none"),
               REF_UNCHECKED;
    if (!line_id || !line_hash || !stock_id || !stock_hash || !options)
        return snprintf(why, n, "its line, stock or options are not known"), REF_UNCHECKED;
    size_t kl = strlen(line_id) + strlen(line_hash) + strlen(stock_id) + strlen(stock_hash) + strlen(options) + 8;
    char *key = malloc(kl);
    if (!key)
        return snprintf(why, n, "out of memory"), -1;
    snprintf(key, kl, "%s\n%s\n%s\n%s\n%s", line_id, line_hash, stock_id, stock_hash, options);
    RefCheckEntry *e = NULL;
    for (int i = 0; i < rc->n && !e; i++)
        if (strcmp(rc->v[i].key, key) == 0)
            e = &rc->v[i];
    if (e) {
        free(key);
    } else {
        if (rc->n == rc->cap) {
            int cap = rc->cap ? 2 * rc->cap : 8;
            RefCheckEntry *nv = realloc(rc->v, (size_t)cap * sizeof *nv);
            if (!nv) {
                free(key);
                return snprintf(why, n, "out of memory"), -1;
            }
            rc->v = nv;
            rc->cap = cap;
        }
        e = &rc->v[rc->n++];
        memset(e, 0, sizeof *e);
        e->key = key;
        plan_of(rc, e, line_id, line_hash, stock_id, stock_hash, options);
    }
    if (e->status != REF_OK)
        return snprintf(why, n, "%s", e->why), e->status;
    *plan_l = e->plan_l;
    if (isnan(e->plan_l))
        return snprintf(why, n,
                        "its fuel reference %.2f l (plan) names a plan, but no plan keeps the timetable for its line, "
                        "stock and options here",
                        ref_fuel_l),
               REF_FORGED;
    if (!(fabs(ref_fuel_l - e->plan_l) <= REF_CHECK_REL * e->plan_l))
        return snprintf(why, n,
                        "its fuel reference %.2f l (plan) is not the plan for its line, stock and options here, "
                        "%.2f l (a forged or stale plan cache where it was scored)",
                        ref_fuel_l, e->plan_l),
               REF_FORGED;
    return REF_OK;
}
