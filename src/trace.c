#include "trace.h"

#include "outfmt.h"

#include <math.h>
#include <string.h>
#include <unistd.h>

const char trace_header[] =
    "km,pk,station,notch,speed_kmh,limit_kmh,max_kmh,time_s,clock,scheduled,diff_min,altitude_m,"
    "gradient_permille,wind_kmh,wind_from_deg,effort_kN,resistance_kN,accel_ms2,dt_s,rpm,fuel_lph_engine,"
    "fuel_l,gear,advice,limit_change_kmh,stop_min";

int trace_open(TraceWriter *w, const char *path, EdError *err)
{
    return trace_open_flags(w, path, 0, err);
}

int trace_open_flags(TraceWriter *w, const char *path, int flags, EdError *err)
{
    memset(w, 0, sizeof *w);
    if (outfile_open_flags(&w->out, path, flags) < 0)
        return ed_fail(err, path, 0, "cannot write the trace: %s", outfile_error(&w->out));
    w->fp = w->out.fp;
    return 0;
}

/* Where the trace comes from, then the header: written with the first row (the run's line and
 * stock known then), or at the close of a trace with no row. */
void trace_start(TraceWriter *w, const Sim *sim)
{
    if (w->started)
        return;
    w->started = 1;
    int known = sim && sim->m.line && sim->m.stock;
    outfmt_provenance(w->fp, known ? sim->m.line->id : NULL, known ? sim->m.stock->id : NULL,
                      "the trace of a run, one row a distance step (docs/formats.md)");
    fprintf(w->fp, "%s\n", trace_header);
}

static void csv_text(FILE *fp, const char *s)
{
    if (!strpbrk(s, ",\"\n")) {
        fputs(s, fp);
        return;
    }
    fputc('"', fp);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', fp);
        fputc(*s, fp);
    }
    fputc('"', fp);
}

void trace_format_row(FILE *fp, const Sim *sim, const SimRow *r)
{
    const Line *l = sim->m.line;
    const TrainParams *tp = &sim->m.tp;
    char clock[16], sched[16] = "";
    line_format_time(sim->origin_depart_s + r->time_s, clock, sizeof clock);
    const char *station = "";
    if (r->station >= 0 && r->station < l->nstations) {
        const LineStation *st = &l->stations[r->station];
        station = st->name;
        if (st->has_arrive)
            line_format_time(st->arrive_s, sched, sizeof sched);
        else if (st->has_depart)
            line_format_time(st->depart_s, sched, sizeof sched);
    }
    double km = r->km;
    double x_m = km * 1000.0;
    const RouteCell *c = &sim->m.cells[0];
    int ci = (int)(x_m / sim->m.cell_m);
    if (ci >= sim->m.ncells)
        ci = sim->m.ncells - 1;
    if (ci > 0 && x_m >= sim->m.length_m)
        ci = sim->m.ncells - 1;
    c = &sim->m.cells[ci];
    int wind = effects_get(&sim->m.opt.effects, "wind") != NULL;
    fprintf(fp, "%.4f,%.4f,", km, line_pk(l, km));
    csv_text(fp, station);
    fprintf(fp, ",%.10g,%.3f,%.0f,%.0f,%.2f,%s,%s,", r->notch, r->speed_kmh, r->limit_kmh, r->max_kmh, r->time_s,
            clock, sched);
    if (isnan(r->diff_min))
        fputs("", fp);
    else
        fprintf(fp, "%.4f", r->diff_min);
    fprintf(fp, ",%.2f,%.2f,%.1f,%.0f,%.3f,%.3f,%.4f,%.3f,%.0f,%.2f,%.4f,%d,", line_altitude_m(l, km),
            c->grade * 1000.0, wind ? tp->wind_kmh : 0.0, wind ? tp->wind_from_deg : 0.0, r->effort_kN,
            r->resistance_kN, r->accel_ms2, r->dt_s, r->rpm, r->fuel_lph_engine, r->fuel_l, r->gear);
    const char *sep = "";
    if (r->advice & 1) {
        fputs("overspeed", fp);
        sep = ";";
    }
    if (r->advice & 2) {
        fprintf(fp, "%sdecel", sep);
        sep = ";";
    }
    if (r->advice & 4)
        fprintf(fp, "%slate", sep);
    fputc(',', fp);
    if (!isnan(r->limit_change_kmh))
        fprintf(fp, "%.0f", r->limit_change_kmh);
    fputc(',', fp);
    if (!isnan(r->stop_min))
        fprintf(fp, "%.2f", r->stop_min);
    fputc('\n', fp);
}

int trace_row(void *ctx, const Sim *sim, const SimRow *row)
{
    TraceWriter *w = ctx;
    trace_start(w, sim);
    trace_format_row(w->fp, sim, row);
    if (ferror(w->fp)) {
        w->failed = 1;
        return -1;
    }
    return 0;
}

int trace_close(TraceWriter *w, EdError *err)
{
    if (!w->fp)
        return 0;
    trace_start(w, NULL);
    if (ferror(w->fp))
        w->failed = 1;
    w->fp = NULL;
    if (w->failed) {
        outfile_abort(&w->out);
        return ed_fail(err, w->out.path, 0, "cannot write the trace (disk full or read-only?)");
    }
    if (outfile_close(&w->out) < 0)
        return ed_fail(err, w->out.path, 0, "cannot write the trace (disk full or read-only?)");
    return 0;
}

void trace_abort(TraceWriter *w)
{
    if (w->fp) {
        outfile_abort(&w->out);
        w->fp = NULL;
    }
}
