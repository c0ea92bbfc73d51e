#include "mlog.h"

#include "csv.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


static void note(Mlog *lg, const char *fmt, double a, double b)
{
    size_t len = strlen(lg->notes);
    if (len + 96 < sizeof lg->notes)
        snprintf(lg->notes + len, sizeof lg->notes - len, fmt, a, b);
}

/* *c + 1 (saturating); returns the old value */
static int bump(int *c)
{
    int old = *c;
    if (*c < INT_MAX)
        (*c)++;
    return old;
}

static int meta_number(CsvReader *r, const char *key, const char *unit, double lo, double hi, double *out,
                       EdError *err)
{
    const char *v = csv_meta(r, key);
    *out = NAN;
    if (!v)
        return 0;
    if (csv_parse_double(v, out) < 0 || *out < lo || *out > hi)
        return ed_fail(err, csv_path(r), csv_meta_line(r, key), "# %s = %s: must be a number in %g … %g%s%s", key,
                       v, lo, hi, unit[0] ? " " : "", unit);
    return 0;
}

static int at_rest(const MlogRow *w) { return w->speed_kmh < MLOG_REST_KMH; }

/* Append a kept sample; fold the middle of a long rest run into a rest record. */
static int keep(Mlog *lg, const MlogRow *w, int line, EdError *err)
{
    if (lg->n >= MLOG_MAX_KEPT)
        return ed_fail(err, lg->path, line,
                       "more than %d samples to keep (about 23 days of motion at 1 Hz): split the log", MLOG_MAX_KEPT);
    if (lg->n >= lg->cap) {
        int nc = lg->cap ? lg->cap * 2 : 1024;
        if (nc > MLOG_MAX_KEPT)
            nc = MLOG_MAX_KEPT;
        MlogRow *q = realloc(lg->rows, (size_t)nc * sizeof *q);
        if (!q)
            return ed_fail(err, lg->path, line, "out of memory");
        lg->rows = q;
        lg->cap = nc;
    }
    if (!at_rest(w))
        lg->rest_start = -1;
    else if (lg->rest_start < 0)
        lg->rest_start = lg->n;
    lg->rows[lg->n++] = *w;
    int a = lg->rest_start;
    if (a < 0 || lg->n - a <= MLOG_REST_HEAD + 2 * MLOG_REST_TAIL)
        return 0;
    /* fold rows [a + HEAD, n - TAIL) into the run's record, move the tail down */
    int from = a + MLOG_REST_HEAD, to = lg->n - MLOG_REST_TAIL;
    if (lg->nrest == 0 || lg->rest[lg->nrest - 1].after != from - 1) {
        if (lg->nrest >= lg->rest_cap) {
            int nc = lg->rest_cap ? lg->rest_cap * 2 : 16;
            MlogRest *q = realloc(lg->rest, (size_t)nc * sizeof *q);
            if (!q)
                return ed_fail(err, lg->path, line, "out of memory");
            lg->rest = q;
            lg->rest_cap = nc;
        }
        lg->rest[lg->nrest++] = (MlogRest){from - 1, 0, 0.0};
    }
    MlogRest *rec = &lg->rest[lg->nrest - 1];
    for (int i = from; i < to; i++)
        rec->km_sum += lg->rows[i].km;
    rec->n += to - from;
    lg->collapsed += to - from;
    memmove(&lg->rows[from], &lg->rows[to], (size_t)MLOG_REST_TAIL * sizeof *lg->rows);
    lg->n = from + MLOG_REST_TAIL;
    return 0;
}

static void extremes(Mlog *lg, const MlogRow *w, int line, int first)
{
    if (first || w->km < lg->km_min)
        lg->km_min = w->km, lg->km_min_t = w->time_s, lg->km_min_line = line;
    if (first || w->km > lg->km_max)
        lg->km_max = w->km, lg->km_max_t = w->time_s, lg->km_max_line = line;
    if (first || w->speed_kmh > lg->speed_max)
        lg->speed_max = w->speed_kmh, lg->speed_max_t = w->time_s, lg->speed_max_line = line;
    if (first || w->notch < lg->notch_min)
        lg->notch_min = w->notch, lg->notch_min_t = w->time_s, lg->notch_min_line = line;
}

int mlog_gap_next(MlogCadence *c, double dt_s, int rest)
{
    if (rest)
        return 0;
    if (c->n > 0 && dt_s > MLOG_GAP_S && dt_s > MLOG_GAP_RATIO * c->max_s)
        return 1;
    if (dt_s > c->max_s)
        c->max_s = dt_s;
    c->n++;
    return 0;
}

int mlog_load(Mlog *lg, const char *path, EdError *err) { return mlog_load_progress(lg, path, NULL, NULL, err); }

typedef struct MlogRead { Mlog *lg; MlogProgressFn fn; void *ctx; } MlogRead;

static int mlog_rows(void *rd, CsvReader *r, const char *path, EdError *err)
{
    Mlog *lg = ((MlogRead *)rd)->lg;
    MlogProgressFn fn = ((MlogRead *)rd)->fn;
    void *ctx = ((MlogRead *)rd)->ctx;
    static const char *const cols[] = {"time_s", "km", "speed_kmh", "notch"};
    int idx[4], rc;
    if (csv_require(r, cols, idx, 4, err) < 0)
        return -1;
    int ifuel = csv_col(r, "fuel_l");
    lg->has_fuel = ifuel >= 0;
    lg->fuel_decimals = 0;
    MlogRow prev = {0, 0, 0, 0, NAN};
    int have_prev = 0, prev_kept = 0, prev_line = 0;
    long long accepted = 0;
    double t_kept = 0;
    MlogCadence cadence = {0, 0};
    while ((rc = csv_next(r, err)) == 1) {
        int line = csv_line(r);
        lg->rows_read++;
        if (fn && lg->rows_read % MLOG_PROGRESS_ROWS == 0)
            fn(ctx, path, lg->rows_read);
        MlogRow w = {0, 0, 0, 0, NAN};
        if (csv_number(r, idx[0], &w.time_s, err) < 0 || csv_number(r, idx[1], &w.km, err) < 0
            || csv_number(r, idx[2], &w.speed_kmh, err) < 0 || csv_number(r, idx[3], &w.notch, err) < 0
            || (ifuel >= 0 && csv_number(r, ifuel, &w.fuel_l, err) < 0))
            return -1;
        if (ifuel >= 0 && lg->fuel_decimals >= 0) {
            const char *c = csv_field(r, ifuel), *dot = strchr(c, '.');
            int d = dot ? (int)strspn(dot + 1, "0123456789") : 0;
            lg->fuel_decimals = strpbrk(c, "eE") || d > 9 ? -1 : d > lg->fuel_decimals ? d : lg->fuel_decimals;
        }
        if (w.speed_kmh < 0 || w.speed_kmh > 600)
            return ed_fail(err, path, line, "speed_kmh %g is outside 0 … 600 km/h", w.speed_kmh);
        if (w.notch > 6 || w.notch < -10)
            return ed_fail(err, path, line, "notch %g is outside -10 … 6 (1 … 6 traction, 0 coast, below 0 brake)", w.notch);
        if (w.km < -1 || w.km > 20000)
            return ed_fail(err, path, line, "km %g is outside -1 … 20000: not a km from the line's origin", w.km);
        if (have_prev) {
            double dt = w.time_s - prev.time_s;
            if (dt < 0)
                return ed_fail(err, path, line, "time_s %g is before the previous sample's %g (time must not go back)",
                               w.time_s, prev.time_s);
            if (dt == 0) {
                if (bump(&lg->repeats) < 3)
                    note(lg, "repeated timestamp %g s dropped (line %g); ", w.time_s, line);
                continue;
            }
            double vmax = fmax(w.speed_kmh, prev.speed_kmh) / 3600.0; /* km per s */
            double dkm = w.km - prev.km;
            if (dkm < -0.05 || dkm > vmax * dt * 1.5 + 0.05) {
                if (bump(&lg->jumps) < 3)
                    note(lg, "GPS jump at %g s (%+.3f km) dropped; ", w.time_s, dkm);
                continue;
            }
            if (mlog_gap_next(&cadence, dt, at_rest(&w) && at_rest(&prev)) && bump(&lg->gaps) < 3)
                note(lg, "gap of %g s before %g s; ", dt, w.time_s);
            if (lg->has_fuel && w.fuel_l < prev.fuel_l - 1e-6)
                return ed_fail(err, path, line, "fuel_l %g is below the previous sample's %g (fuel_l is cumulative)",
                               w.fuel_l, prev.fuel_l);
        }
        accepted++;
        extremes(lg, &w, line, accepted == 1);
        /* thinning while moving: keep a sample a quantum after the last kept one, or a
         * significant one (and then the one before it, so both sides of a change are
         * kept); every sample at rest goes on to keep(), which folds long rest runs */
        int sig = !have_prev || w.notch != prev.notch || at_rest(&w) != at_rest(&prev);
        int take = sig || at_rest(&w) || w.time_s - t_kept >= MLOG_QUANTUM_S - 1e-9;
        if (take && have_prev && !prev_kept && (sig || w.time_s - prev.time_s > 1.0)) {
            if (keep(lg, &prev, prev_line, err) < 0)
                return -1;
            lg->thinned--;
        }
        if (take) {
            if (keep(lg, &w, line, err) < 0)
                return -1;
            t_kept = w.time_s;
        } else {
            lg->thinned++;
        }
        prev = w;
        prev_kept = take;
        prev_line = line;
        have_prev = 1;
    }
    if (rc < 0)
        return -1;
    if (have_prev && !prev_kept) { /* the last sample is always kept */
        if (keep(lg, &prev, prev_line, err) < 0)
            return -1;
        lg->thinned--;
    }
    lg->last_line = csv_line(r);
    if (accepted < 2)
        return ed_fail(err, path, lg->last_line, "%s: a log needs at least two samples at different times",
                       accepted == 0 ? "no samples" : "only one sample");
    lg->line_id_line = csv_meta_copy(r, "line", lg->line_id, sizeof lg->line_id);
    lg->stock_id_line = csv_meta_copy(r, "stock", lg->stock_id, sizeof lg->stock_id);
    csv_meta_copy(r, "date", lg->date, sizeof lg->date);
    csv_meta_copy(r, "driver", lg->driver, sizeof lg->driver);
    if (meta_number(r, "mass_t", "t", 1, 100000, &lg->mass_t, err) < 0
        || meta_number(r, "wind_kmh", "km/h", 0, 200, &lg->wind_kmh, err) < 0
        || meta_number(r, "wind_from_deg", "°", 0, 360, &lg->wind_from_deg, err) < 0)
        return -1;
    return 0;
}

int mlog_load_progress(Mlog *lg, const char *path, MlogProgressFn fn, void *ctx, EdError *err)
{
    memset(lg, 0, sizeof *lg);
    lg->rest_start = -1;
    ed_strlcpy(lg->path, path, sizeof lg->path);
    MlogRead c = {lg, fn, ctx};
    if (csv_read_with(path, mlog_rows, &c, err) < 0) {
        mlog_free(lg);
        return -1;
    }
    return 0;
}

void mlog_free(Mlog *lg)
{
    if (!lg)
        return;
    ED_FREE_ARRAY(lg->rows, lg->n);
    ED_FREE_ARRAY(lg->rest, lg->nrest);
    lg->cap = lg->rest_cap = 0;
}

double mlog_rest_km(const Mlog *lg, int a, int b)
{
    if (b <= a)
        return lg->rows[a].km;
    /* the first rest record at or after row a */
    int lo = 0, hi = lg->nrest;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (lg->rest[mid].after < a)
            lo = mid + 1;
        else
            hi = mid;
    }
    double s = 0, cnt = b - a;
    for (int i = a; i < b; i++) {
        s += lg->rows[i].km;
        if (lo < lg->nrest && lg->rest[lo].after == i) {
            if (i + 1 < b) {
                s += lg->rest[lo].km_sum;
                cnt += (double)lg->rest[lo].n;
            }
            lo++;
        }
    }
    return s / cnt;
}
