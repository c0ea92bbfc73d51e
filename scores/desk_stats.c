/* desk_stats.c — groups, best, mean and trend of a listing (desk_stats.h). */
#include "desk_stats.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int counted(const RunRecord *r)
{
    return r->status == RUN_FINISHED && !isnan(r->parts.score);
}

int desk_same_group(const RunRecord *r, const char *line_hash, const char *stock_hash, const char *options,
                    const char *policy_hash)
{
    return strcmp(r->line_hash, line_hash) == 0 && strcmp(r->stock_hash, stock_hash) == 0
           && strcmp(r->parts.policy_hash, policy_hash) == 0
           && ((!r->options && !options) || (r->options && options && strcmp(r->options, options) == 0));
}

int desk_groups(const RunRecord *v, int n, DeskGroup **out, int *ng, int *group)
{
    *out = NULL;
    *ng = 0;
    int cap = 0;
    int *of = malloc((size_t)(n > 0 ? n : 1) * sizeof *of);
    if (!of)
        return -1;
    for (int i = 0; i < n; i++) {
        const RunRecord *r = &v[i];
        int g = -1;
        for (int k = 0; k < *ng && g < 0; k++)
            if (desk_same_group(r, (*out)[k].line_hash, (*out)[k].stock_hash, (*out)[k].options,
                                (*out)[k].policy_hash))
                g = k;
        if (g < 0) {
            if (*ng == cap) {
                cap = cap ? 2 * cap : 8;
                DeskGroup *nv = realloc(*out, (size_t)cap * sizeof *nv);
                if (!nv) {
                    free(of);
                    free(*out);
                    *out = NULL;
                    *ng = 0;
                    return -1;
                }
                *out = nv;
            }
            g = (*ng)++;
            DeskGroup *d = &(*out)[g];
            memset(d, 0, sizeof *d);
            snprintf(d->label, sizeof d->label, "g%d", g + 1);
            ed_strlcpy(d->line_id, r->line_id, sizeof d->line_id);
            ed_strlcpy(d->line_hash, r->line_hash, sizeof d->line_hash);
            ed_strlcpy(d->stock_id, r->stock_id, sizeof d->stock_id);
            ed_strlcpy(d->stock_hash, r->stock_hash, sizeof d->stock_hash);
            ed_strlcpy(d->policy_hash, r->parts.policy_hash, sizeof d->policy_hash);
            d->options = r->options;
            d->best = d->mean = NAN;
        }
        of[i] = g;
        DeskGroup *d = &(*out)[g];
        d->runs++;
        if (counted(r)) {
            d->finished++;
            d->best = isnan(d->best) || r->parts.score > d->best ? r->parts.score : d->best;
            d->mean = isnan(d->mean) ? r->parts.score : d->mean + r->parts.score;
        }
    }
    /* per group its mean and trend over its finished runs */
    const char **dates = malloc((size_t)(n > 0 ? n : 1) * sizeof *dates);
    double *sc = malloc((size_t)(n > 0 ? n : 1) * sizeof *sc);
    if (!dates || !sc) {
        free(dates);
        free(sc);
        free(of);
        free(*out);
        *out = NULL;
        *ng = 0;
        return -1;
    }
    for (int g = 0; g < *ng; g++) {
        DeskGroup *d = &(*out)[g];
        if (d->finished)
            d->mean /= d->finished;
        int k = 0;
        for (int i = 0; i < n; i++)
            if (of[i] == g && counted(&v[i])) {
                dates[k] = v[i].date;
                sc[k++] = v[i].parts.score;
            }
        report_trend(dates, sc, k, &d->trend);
    }
    free(dates);
    free(sc);
    if (group)
        memcpy(group, of, (size_t)n * sizeof *of);
    free(of);
    return 0;
}

int desk_main_group(const DeskGroup *g, int ng, const StoreGroup *lb)
{
    int best = -1;
    for (int k = 0; k < ng; k++) {
        if (lb && g[k].finished && strcmp(g[k].line_hash, lb->line_hash) == 0
            && strcmp(g[k].stock_hash, lb->stock_hash) == 0 && strcmp(g[k].policy_hash, lb->policy_hash) == 0
            && g[k].options && strcmp(g[k].options, lb->options) == 0)
            return k;
        if (best < 0 || g[k].finished > g[best].finished)
            best = k;
    }
    return best;
}

int desk_history(const RunRecord *v, int n, const StoreGroup *lb, DeskHistory *h)
{
    memset(h, 0, sizeof *h);
    h->of = malloc((size_t)(n > 0 ? n : 1) * sizeof *h->of);
    if (!h->of || desk_groups(v, n, &h->g, &h->ng, h->of) < 0) {
        free(h->of);
        h->of = NULL;
        return -1;
    }
    h->main = desk_main_group(h->g, h->ng, lb);
    if (h->main >= 0)
        h->trend = h->g[h->main].trend;
    else
        report_trend(NULL, NULL, 0, &h->trend);
    return 0;
}

void desk_history_free(DeskHistory *h)
{
    free(h->g);
    free(h->of);
    h->g = NULL;
    h->of = NULL;
}

int desk_lines(const RunRecord *v, int n, const char ***lines, int *nl, int *ndrivers)
{
    *nl = *ndrivers = 0;
    const char **l = *lines = calloc((size_t)(n ? n : 1), sizeof *l);
    if (!l)
        return -1;
    for (int i = 0; i < n; i++) {
        int seen = 0;
        for (int k = 0; k < *nl && !seen; k++)
            seen = !strcmp(l[k], v[i].line_id);
        if (!seen)
            l[(*nl)++] = v[i].line_id;
        *ndrivers += i == 0 || strcmp(v[i].driver, v[i - 1].driver) != 0;
    }
    for (int i = 1; i < *nl; i++) /* insertion sort: a store has a few lines */
        for (int k = i; k > 0 && strcmp(l[k - 1], l[k]) > 0; k--) {
            const char *x = l[k];
            l[k] = l[k - 1];
            l[k - 1] = x;
        }
    return 0;
}

double desk_class_trend(const ReportTrend *per_driver, int n, int *ndrivers)
{
    double sum = 0;
    int k = 0;
    for (int i = 0; i < n; i++)
        if (per_driver[i].status == TREND_OK && isfinite(per_driver[i].points_per_week)) {
            sum += per_driver[i].points_per_week;
            k++;
        }
    *ndrivers = k;
    return k ? sum / k : NAN;
}

/* ---- a report's running statistics (moved from cmd_scores.c, issue 27) ---- */


void desk_stats_start(DeskStats *s)
{
    memset(s, 0, sizeof *s);
    s->best = NAN;
}

void desk_stats_values(const RunRecord *r, DeskStatsValues *v)
{
    const ScoreParts *p = &r->parts;
    ed_strlcpy(v->date, r->date, sizeof v->date);
    v->score = p->score;
    v->bonus = isnan(p->fuel_bonus) ? 0 : p->fuel_bonus;
    v->penalty = record_penalties(p);
    v->counted = counted(r);
}

int desk_stats_add_values(DeskStats *s, const DeskStatsValues *v)
{
    s->runs++;
    s->bonus += v->bonus;
    s->penalty += v->penalty;
    if (!v->counted)
        return 0;
    if (s->finished >= s->cap) {
        int cap = s->cap ? 2 * s->cap : 64;
        char(*d)[32] = realloc(s->dates, (size_t)cap * sizeof *d);
        if (d)
            s->dates = d;
        double *sc = realloc(s->scores, (size_t)cap * sizeof *sc);
        if (sc)
            s->scores = sc;
        if (!d || !sc)
            return -1;
        s->cap = cap;
    }
    ed_strlcpy(s->dates[s->finished], v->date, sizeof s->dates[0]);
    s->scores[s->finished++] = v->score;
    if (isnan(s->best) || v->score > s->best)
        s->best = v->score;
    s->sum += v->score;
    return 0;
}

int desk_stats_add(DeskStats *s, const RunRecord *r)
{
    DeskStatsValues v;
    desk_stats_values(r, &v);
    return desk_stats_add_values(s, &v);
}

void desk_stats_trend(const DeskStats *s, ReportTrend *tr)
{
    const char **d = malloc((size_t)(s->finished ? s->finished : 1) * sizeof *d);
    for (int i = 0; d && i < s->finished; i++)
        d[i] = s->dates[i];
    report_trend(d, s->scores, d ? s->finished : 0, tr);
    free(d);
}

void desk_stats_free(DeskStats *s)
{
    free(s->dates);
    free(s->scores);
}

