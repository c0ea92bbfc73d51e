#include "script.h"

#include "outfile.h"
#include "outfmt.h"

#include "csv.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SCRIPT_MAX_ROWS 1000000

typedef struct ScriptRead { Script *sc; double max_brake; } ScriptRead;

static int script_rows(void *ctx, CsvReader *r, const char *path, EdError *err)
{
    Script *sc = ((ScriptRead *)ctx)->sc;
    double max_brake = ((ScriptRead *)ctx)->max_brake;
    static const char *const cols[] = {"km", "notch"};
    int idx[2], cap = 0, rc;
    if (csv_require(r, cols, idx, 2, err) < 0)
        return -1;
    while ((rc = csv_next(r, err)) == 1) {
        double km, notch;
        if (csv_number(r, idx[0], &km, err) < 0 || csv_number(r, idx[1], &notch, err) < 0)
            return -1;
        if (sc->n >= SCRIPT_MAX_ROWS)
            return ed_fail(err, path, csv_line(r), "more than %d rows", SCRIPT_MAX_ROWS);
        if (km < 0)
            return ed_fail(err, path, csv_line(r), "km %g is negative", km);
        if (sc->n > 0 && km < sc->rows[sc->n - 1].km)
            return ed_fail(err, path, csv_line(r), "km %g is before the previous row's km %g (rows go in running order)",
                           km, sc->rows[sc->n - 1].km);
        if (notch > STOCK_NOTCHES || notch < -max_brake) {
            ed_fail(err, path, csv_line(r), "notch %.24s is out of range: 0 … %d traction, 0 … -%g brake",
                    csv_field(r, idx[1]), STOCK_NOTCHES, max_brake); /* as written: -4.0000001 is not "-4" */
            return -1;
        }
        if (notch > 0 && notch != floor(notch))
            return ed_fail(err, path, csv_line(r),
                           "traction notch %.24s must be a whole number (brake positions may be decimal)", csv_field(r, idx[1]));
        if (sc->n >= cap) {
            int nc = cap ? cap * 2 : 64;
            ScriptRow *p = realloc(sc->rows, (size_t)nc * sizeof *p);
            if (!p)
                return ed_fail(err, path, csv_line(r), "out of memory");
            sc->rows = p;
            cap = nc;
        }
        sc->rows[sc->n++] = (ScriptRow){km, notch};
    }
    if (rc < 0)
        return -1;
    if (sc->n == 0)
        return ed_fail(err, path, csv_line(r), "no rows: a script needs at least one km,notch row");
    sc->line_id_line = csv_meta_copy(r, "line", sc->line_id, sizeof sc->line_id);
    sc->stock_id_line = csv_meta_copy(r, "stock", sc->stock_id, sizeof sc->stock_id);
    return 0;
}

int script_load(Script *sc, const char *path, double max_brake, EdError *err)
{
    memset(sc, 0, sizeof *sc);
    ed_strlcpy(sc->path, path, sizeof sc->path);
    ScriptRead c = {sc, max_brake};
    if (csv_read_with(path, script_rows, &c, err) < 0) {
        script_free(sc);
        return -1;
    }
    return 0;
}

void script_free(Script *sc)
{
    if (sc)
        ED_FREE_ARRAY(sc->rows, sc->n);
}

int script_write(const char *path, const ScriptRow *rows, int n, const char *line_id, const char *stock_id,
                 const char *comment, EdError *err)
{
    OutFile o;
    if (outfile_open(&o, path) < 0)
        return ed_fail(err, path, 0, "cannot write: %s", outfile_error(&o));
    FILE *f = o.fp;
    if (comment && *comment)
        fprintf(f, "# %s\n", comment);
    outfmt_provenance(f, line_id, stock_id, "a driving script (km, notch: docs/formats.md)");
    fprintf(f, "km,notch\n");
    for (int i = 0; i < n; i++)
        fprintf(f, "%.4f,%.10g\n", rows[i].km, rows[i].notch);
    if (outfile_close(&o) != 0)
        return ed_fail(err, path, 0, "cannot write (disk full or read-only?)");
    return 0;
}

/* The scheduled stop whose km a row is written at (-1: none).  Such a row takes effect when
 * the train leaves that stop, wherever within the stop tolerance it came to rest. */
static int row_stop(const Sim *sim, const ScriptRow *row)
{
    const Line *l = sim->m.line;
    for (int i = 1; i < l->nstations; i++)
        if (l->stations[i].stop && fabs(l->stations[i].km - row->km) < 1e-6)
            return i;
    return -1;
}

/* A row the head has not reached is due all the same when it is written at the stop the train
 * stands at (it has made that stop). */
static int due_at_stop(const Sim *sim, const ScriptRow *row)
{
    if (!sim->s.at_rest)
        return 0;
    int st = row_stop(sim, row);
    return st >= 0 && sim->timing[st].stopped && sim->s.next_station > st;
}

/* A row written at the scheduled stop st (row_stop) while the train, not yet stopped there,
 * is coming to rest within the stop tolerance of it under the control in force (a brake or
 * coasting that decelerates it): the row is the departure from that stop and waits for the
 * train to be at rest.  Without this, a train creeping in (a trace's brake position written
 * to ten digits leaves it a hair short of rest at the station's km) took the departure row
 * while still moving and ran through the stop and its dwell. */
static int coming_to_rest_at(const Sim *sim, int st, double notch)
{
    const SimState *s = &sim->s;
    if (st < 0 || s->at_rest || s->v_ms <= 0 || notch > 0 || s->next_station > st)
        return 0;
    double a = sim_accel_now(sim, notch);
    if (!(a < 0))
        return 0;
    double x_rest = s->x_m + s->v_ms * s->v_ms / (2.0 * -a);
    return x_rest <= sim->m.line->stations[st].km * 1000.0 + sim->m.opt.stop_tolerance_m;
}

static double script_decide(void *self, const Sim *sim)
{
    ScriptCtl *c = self;
    const Script *sc = c->sc;
    double km = sim->s.x_m * 0.001 + 1e-9;
    while (c->next < sc->n) {
        const ScriptRow *row = &sc->rows[c->next];
        if (row->km > km && !due_at_stop(sim, row)) /* not reached */
            break;
        if (coming_to_rest_at(sim, row_stop(sim, row), c->notch)) /* the stop first, then this row */
            break;
        /* a row at the same km as the one before waits for the train to be at rest */
        if (c->next > 0 && row->km == sc->rows[c->next - 1].km && !sim->s.at_rest)
            break;
        c->notch = row->notch;
        c->next++;
    }
    return c->notch;
}

/* The next row's km ahead of the head: the engine ends its step there. */
static double script_next_change_m(void *self, const Sim *sim)
{
    const ScriptCtl *c = self;
    (void)sim;
    return c->next < c->sc->n ? c->sc->rows[c->next].km * 1000.0 : INFINITY;
}

Controller script_controller(ScriptCtl *ctl, const Script *sc)
{
    ctl->sc = sc;
    ctl->next = 0;
    ctl->notch = 0;
    return (Controller){.name = "script", .decide = script_decide, .self = ctl, .next_change_m = script_next_change_m};
}

int check_claim(const char *path, int claim_line, const char *what, const char *claimed, const char *actual,
                EdError *err)
{
    if (claimed && *claimed && strcmp(claimed, actual) != 0)
        return ed_fail(err, path, claim_line, "recorded for %s '%s', not '%s' as given", what, claimed, actual);
    return 0;
}
