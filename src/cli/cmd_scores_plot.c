/* ecodrive scores plot --driver D --out FILE — a driver's runs over time for the trainer (issue
 * 27): score, fuel per km and each penalty against the day driven, one series per group (line ×
 * stock × options × policy, as the leaderboard ranks: scores/desk_stats.h), through the one
 * cairo renderer (ui/plot.h); PNG, SVG or PDF by FILE's extension. */
#include "cmd_scores_plot.h"

#include "../../scores/desk_stats.h"
#include "../../scores/isodate.h"
#include "../../scores/parts.h"
#include "../../scores/store.h"
#include "../../ui/plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const unsigned colours[] = {0x1f77b4, 0xd62728, 0x2ca02c, 0x9467bd, 0xff7f0e,
                                   0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22};

int scores_plot_driver(struct Store *st, const char *driver, const char *line_hash, const char *stock_hash,
                       const char *out, EdError *err)
{
    Plot *p;
    if (scores_plot_driver_build(st, driver, line_hash, stock_hash, &p, err) < 0)
        return -1;
    int rc = plot_write(p, out, 900, 800, err);
    plot_free(p);
    return rc;
}

int scores_plot_driver_build(struct Store *st, const char *driver, const char *line_hash, const char *stock_hash,
                             struct Plot **out, EdError *err)
{
    *out = NULL;
    StoreFilter f = {driver, line_hash, stock_hash, 0, 0, NULL};
    RunRecord *v;
    int n;
    if (store_list_runs(st, &f, &v, &n, err) < 0)
        return -1;
    if (n == 0) {
        record_free_all(v, n);
        return ed_fail(err, "", 0, "no run of driver '%s'%s: nothing to plot", driver, line_hash ? " on that line" : "");
    }
    DeskGroup *g = NULL;
    int ng = 0;
    int *of = malloc((size_t)n * sizeof *of);
    double *x = malloc((size_t)n * sizeof *x), *y = malloc((size_t)n * sizeof *y);
    int rc = -1;
    if (!of || !x || !y || desk_groups(v, n, &g, &ng, of) < 0) {
        ed_fail(err, "", 0, "out of memory");
        goto done;
    }
    double t0 = NAN;
    for (int i = 0; i < n; i++) {
        double t = iso_utc_s(v[i].date);
        if (isnan(t0) || t < t0)
            t0 = t;
    }
    char title[STORE_DRIVER_MAX + 64];
    snprintf(title, sizeof title, "%s: %d run%s", driver, n, n == 1 ? "" : "s");
    char xl[64];
    snprintf(xl, sizeof xl, "days since %.10s", v[0].date);
    Plot *p = plot_new(title, xl);
    if (!p) {
        ed_fail(err, "", 0, "out of memory");
        goto done;
    }
    int ps = plot_panel(p, "score", 2), pf = plot_panel(p, "fuel l/km", 1.5), pp = plot_panel(p, "penalty points", 2);
    /* one series per group: only its finished runs, dates in order */
    for (int k = 0; k < ng; k++) {
        char label[200];
        snprintf(label, sizeof label, "%s %s policy %.6s%s", g[k].label, g[k].line_id, g[k].policy_hash,
                 g[k].options && strstr(g[k].options, "\"part\"") ? " part" : "");
        int m = 0;
        for (int i = 0; i < n; i++)
            if (of[i] == k && v[i].status == RUN_FINISHED && !isnan(v[i].parts.score)) {
                x[m] = (iso_utc_s(v[i].date) - t0) / 86400.0;
                y[m++] = v[i].parts.score;
            }
        unsigned c = colours[k % (sizeof colours / sizeof colours[0])];
        if (m)
            plot_line(p, ps, label, x, y, m, c, 1.5, 0);
        m = 0;
        for (int i = 0; i < n; i++)
            if (of[i] == k && v[i].status == RUN_FINISHED) {
                x[m] = (iso_utc_s(v[i].date) - t0) / 86400.0;
                y[m++] = v[i].fuel_l_per_km;
            }
        if (m)
            plot_line(p, pf, label, x, y, m, c, 1.5, 0);
    }
    /* each penalty over every run (a driver's habits whatever the group): the parts' table, the
     * nine taken away (before, eight written out here: the unreached points were not drawn) */
    for (int j = 0, drawn = 0; j < PARTS_N; j++) {
        if (parts_fields[j].sign > 0)
            continue;
        for (int i = 0; i < n; i++) {
            double pv = parts_value(&v[i].parts, j);
            x[i] = (iso_utc_s(v[i].date) - t0) / 86400.0;
            y[i] = isnan(pv) ? 0 : pv;
        }
        plot_line(p, pp, parts_fields[j].label, x, y, n, colours[drawn % (sizeof colours / sizeof colours[0])], 1.0,
                  drawn >= 4);
        drawn++;
    }
    *out = p;
    rc = 0;
done:
    free(g);
    free(of);
    free(x);
    free(y);
    record_free_all(v, n);
    return rc;
}
