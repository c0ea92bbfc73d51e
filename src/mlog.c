#include "mlog.h"

#include "csv.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MLOG_MAX_ROWS 20000000
#define GAP_S 5.0 /* a sample interval above this is a gap */

static void note(Mlog *lg, const char *fmt, double a, double b)
{
    size_t len = strlen(lg->notes);
    if (len + 96 < sizeof lg->notes)
        snprintf(lg->notes + len, sizeof lg->notes - len, fmt, a, b);
}

static int meta_number(CsvReader *r, const char *key, double lo, double hi, double *out, EdError *err)
{
    const char *v = csv_meta(r, key);
    *out = NAN;
    if (!v)
        return 0;
    if (csv_parse_double(v, out) < 0 || *out < lo || *out > hi)
        return ed_fail(err, csv_path(r), csv_meta_line(r, key), "# %s = %s is not a number in %g … %g", key, v, lo,
                       hi);
    return 0;
}

int mlog_load(Mlog *lg, const char *path, EdError *err)
{
    memset(lg, 0, sizeof *lg);
    ed_strlcpy(lg->path, path, sizeof lg->path);
    CsvReader *r = csv_open(path, err);
    if (!r)
        return -1;
    static const char *const cols[] = {"time_s", "km", "speed_kmh", "notch"};
    int idx[4], cap = 0, rc;
    if (csv_require(r, cols, idx, 4, err) < 0)
        goto fail;
    int ifuel = csv_col(r, "fuel_l");
    lg->has_fuel = ifuel >= 0;
    while ((rc = csv_next(r, err)) == 1) {
        MlogRow w = {0, 0, 0, 0, NAN};
        if (csv_number(r, idx[0], &w.time_s, err) < 0 || csv_number(r, idx[1], &w.km, err) < 0
            || csv_number(r, idx[2], &w.speed_kmh, err) < 0 || csv_number(r, idx[3], &w.notch, err) < 0
            || (ifuel >= 0 && csv_number(r, ifuel, &w.fuel_l, err) < 0))
            goto fail;
        if (w.speed_kmh < 0 || w.speed_kmh > 600) {
            ed_fail(err, path, csv_line(r), "speed_kmh %g is outside 0 … 600", w.speed_kmh);
            goto fail;
        }
        if (w.notch > 6 || w.notch < -10) {
            ed_fail(err, path, csv_line(r), "notch %g is out of range", w.notch);
            goto fail;
        }
        if (w.km < -1 || w.km > 20000) {
            ed_fail(err, path, csv_line(r), "km %g is not plausible", w.km);
            goto fail;
        }
        if (lg->n >= MLOG_MAX_ROWS) {
            ed_fail(err, path, csv_line(r), "more than %d rows", MLOG_MAX_ROWS);
            goto fail;
        }
        if (lg->n > 0) {
            const MlogRow *p = &lg->rows[lg->n - 1];
            double dt = w.time_s - p->time_s;
            if (dt < 0) {
                ed_fail(err, path, csv_line(r), "time_s %g goes back from %g", w.time_s, p->time_s);
                goto fail;
            }
            if (dt == 0) {
                if (lg->repeats++ < 3)
                    note(lg, "repeated timestamp %g s dropped (line %g); ", w.time_s, csv_line(r));
                continue;
            }
            double vmax = fmax(w.speed_kmh, p->speed_kmh) / 3600.0; /* km per s */
            double dkm = w.km - p->km;
            if (dkm < -0.05 || dkm > vmax * dt * 1.5 + 0.05) {
                if (lg->jumps++ < 3)
                    note(lg, "GPS jump at %g s (%+.3f km) dropped; ", w.time_s, dkm);
                continue;
            }
            if (dt > GAP_S && lg->gaps++ < 3)
                note(lg, "gap of %g s before %g s; ", dt, w.time_s);
            if (lg->has_fuel && w.fuel_l < p->fuel_l - 1e-6) {
                ed_fail(err, path, csv_line(r), "fuel_l %g falls from %g (it is cumulative)", w.fuel_l, p->fuel_l);
                goto fail;
            }
        }
        if (lg->n >= cap) {
            int nc = cap ? cap * 2 : 1024;
            MlogRow *q = realloc(lg->rows, (size_t)nc * sizeof *q);
            if (!q) {
                ed_fail(err, path, csv_line(r), "out of memory");
                goto fail;
            }
            lg->rows = q;
            cap = nc;
        }
        lg->rows[lg->n++] = w;
    }
    if (rc < 0)
        goto fail;
    if (lg->n < 2) {
        ed_fail(err, path, csv_line(r), "fewer than two samples");
        goto fail;
    }
    const char *v;
    if ((v = csv_meta(r, "line"))) {
        ed_strlcpy(lg->line_id, v, sizeof lg->line_id);
        lg->line_id_line = csv_meta_line(r, "line");
    }
    if ((v = csv_meta(r, "stock"))) {
        ed_strlcpy(lg->stock_id, v, sizeof lg->stock_id);
        lg->stock_id_line = csv_meta_line(r, "stock");
    }
    if ((v = csv_meta(r, "date")))
        ed_strlcpy(lg->date, v, sizeof lg->date);
    if ((v = csv_meta(r, "driver")))
        ed_strlcpy(lg->driver, v, sizeof lg->driver);
    if (meta_number(r, "mass_t", 1, 100000, &lg->mass_t, err) < 0
        || meta_number(r, "wind_kmh", 0, 200, &lg->wind_kmh, err) < 0
        || meta_number(r, "wind_from_deg", 0, 360, &lg->wind_from_deg, err) < 0)
        goto fail;
    csv_close(r);
    return 0;
fail:
    csv_close(r);
    mlog_free(lg);
    return -1;
}

void mlog_free(Mlog *lg)
{
    if (!lg)
        return;
    free(lg->rows);
    lg->rows = NULL;
    lg->n = 0;
}
