/* runlog.c — a model run written as a measured run (runlog.h). */
#include "runlog.h"

#include "outfmt.h"

#include <math.h>
#include <string.h>

int runlog_open(RunLog *w, const char *path, double every_s, const Sim *sim, EdError *err)
{
    memset(w, 0, sizeof *w);
    w->every_s = every_s;
    w->last_t_s = -1;
    if (!(every_s > 0))
        return ed_fail(err, path, 0, "the log's sampling interval must be positive");
    if (outfile_open(&w->out, path) < 0)
        return ed_fail(err, path, 0, "cannot write the log");
    FILE *f = w->out.fp;
    const TrainParams *tp = &sim->m.tp;
    char what[128];
    snprintf(what, sizeof what, "a model run (ecodrive run --log), sampled every %g s and where the notch changes",
             every_s);
    outfmt_provenance(f, sim->m.line->id, sim->m.stock->id, what);
    if (effects_get(&sim->m.opt.effects, "mass"))
        fprintf(f, "# mass_t = %.10g\n", tp->mass_kg / 1000.0);
    if (effects_get(&sim->m.opt.effects, "wind"))
        fprintf(f, "# wind_kmh = %.10g\n# wind_from_deg = %.10g\n", tp->wind_kmh, tp->wind_from_deg);
    fprintf(f, "time_s,km,speed_kmh,notch,fuel_l\n");
    return 0;
}

/* One row; a periodic sample within a microsecond of the row before it (a change row at the
 * same instant) is not written twice. */
static void put(RunLog *w, double t_s, double x_m, double v_ms, double notch, double fuel_l)
{
    if (w->last_t_s >= 0 && t_s < w->last_t_s + 1e-6)
        return;
    if (fprintf(w->out.fp, "%.6f,%.6f,%.4f,%.10g,%.6f\n", t_s, x_m * 0.001, v_ms * 3.6, notch, fuel_l) < 0)
        w->failed = 1;
    w->last_t_s = t_s;
}

/* The samples due in [t0, t1): at rest at x (a dwell, idle fuel growing linearly). */
static void rest_samples(RunLog *w, double t0, double t1, double x_m, double notch, double f0, double f1)
{
    for (double t; (t = (double)w->next_k * w->every_s) < t1 - 1e-9; w->next_k++)
        if (t >= t0 - 1e-9)
            put(w, t, x_m, 0, notch, t1 > t0 ? f0 + (f1 - f0) * (t - t0) / (t1 - t0) : f0);
}

int runlog_row(void *ctx, const Sim *sim, const SimRow *row)
{
    RunLog *w = ctx;
    double x0 = row->km * 1000.0, t0 = row->time_s;
    /* a dwell (or a wait at rest) between the last step's end and this row's start */
    if (w->have_end && t0 > w->end_t_s)
        rest_samples(w, w->end_t_s, t0, w->end_x_m, w->end_notch, w->end_fuel_l, row->fuel_l);
    const SimState *s = &sim->s;
    if (s->t_s > t0 && s->x_m >= x0) {
        /* the control changes here (or the run starts): a row at that moment, as an event
         * recorder logs a discrete channel, so that the log says where each notch began */
        if (!w->have_end || row->notch != w->end_notch)
            put(w, t0, x0, row->speed_kmh / 3.6, row->notch, row->fuel_l);
        /* the step from the row's state to the engine's state now */
        MotionStep m = {x0, row->speed_kmh / 3.6, t0, s->x_m, s->v_ms, s->t_s};
        for (double t; (t = (double)w->next_k * w->every_s) < s->t_s - 1e-9; w->next_k++) {
            if (t < t0 - 1e-9)
                continue;
            double x, v;
            motion_at_time(&m, t, &x, &v);
            put(w, t, x, v, row->notch, row->fuel_l + (s->fuel_l - row->fuel_l) * (t - t0) / (s->t_s - t0));
        }
        w->have_end = 1;
        w->end_x_m = s->x_m;
        w->end_t_s = s->t_s;
        w->end_fuel_l = s->fuel_l;
        w->end_notch = row->notch;
    }
    return w->failed ? -1 : 0;
}

int runlog_close(RunLog *w, const Sim *sim, EdError *err)
{
    const SimState *s = &sim->s;
    if (w->have_end && s->t_s > w->end_t_s)
        rest_samples(w, w->end_t_s, s->t_s, w->end_x_m, w->end_notch, w->end_fuel_l, s->fuel_l);
    if (s->t_s > w->last_t_s + 1e-9) /* the last row: where the run ended */
        put(w, s->t_s, s->x_m, s->v_ms, w->have_end ? w->end_notch : s->notch, s->fuel_l);
    if (w->failed) {
        runlog_abort(w);
        return ed_fail(err, w->out.path, 0, "cannot write the log (disk full?)");
    }
    if (outfile_close(&w->out) != 0)
        return ed_fail(err, w->out.path, 0, "cannot write the log (disk full or read-only?)");
    return 0;
}

void runlog_abort(RunLog *w)
{
    outfile_abort(&w->out);
}
