/* coach_plot.c — a driver's top habits over time.  See coach_plot.h. */
#include "coach_plot.h"

#include "plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int coach_plot_write(const CoachReport *r, const char *driver, int ntop, const char *path, EdError *err)
{
    static const unsigned colours[] = {0xd62728, 0x1f77b4, 0x2ca02c, 0xff7f0e, 0x9467bd};
    char title[320];
    snprintf(title, sizeof title, "%.200s: litres a run each habit costs, against the plan", driver);
    Plot *p = plot_new(title, "days since the first run");
    double *x = malloc(sizeof *x * (size_t)(r->nruns > 0 ? r->nruns : 1));
    double *y = malloc(sizeof *y * (size_t)(r->nruns > 0 ? r->nruns : 1));
    int rc = -1;
    if (!p || !x || !y) {
        ed_fail(err, path, 0, "out of memory");
        goto done;
    }
    int top = plot_panel(p, "litres a run", 1.0);
    double t0 = NAN;
    for (int i = 0; i < r->nruns; i++)
        if (r->runs[i].ok && isfinite(r->runs[i].date_s) && !(r->runs[i].date_s >= t0))
            t0 = r->runs[i].date_s;
    for (int h = 0; h < ntop && h < HABIT_COUNT && h < 5; h++) {
        const CoachHabit *hb = &r->habits[h];
        if (hb->runs == 0)
            break;
        int n = 0;
        for (int i = 0; i < r->nruns; i++) {
            const CoachRun *cr = &r->runs[i];
            if (!cr->ok || !isfinite(cr->date_s))
                continue;
            const HabitPrice *pr = &cr->c.price[hb->kind];
            x[n] = (cr->date_s - t0) / 86400.0;
            y[n++] = pr->present && isfinite(pr->litres) ? pr->litres : 0;
        }
        plot_line(p, top, coach_habit_words(hb->kind), x, y, n, colours[h], 1.5, 0);
    }
    int n = 0;
    for (int i = 0; i < r->nruns; i++)
        if (r->runs[i].ok && isfinite(r->runs[i].date_s)) {
            x[n] = (r->runs[i].date_s - t0) / 86400.0;
            y[n++] = r->runs[i].c.gap_l;
        }
    plot_line(p, top, "gap to the plan", x, y, n, 0x555555, 1.0, 1);
    rc = plot_write(p, path, 900, 500, err);
done:
    plot_free(p);
    free(x);
    free(y);
    return rc;
}
