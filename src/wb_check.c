/* wb_check.c — data checks before physics (issue 14, finding 5; docs/formats.md diagnose
 * `data_warnings`).  A recorder's defect looks like physics to a regression: a tacho
 * reading 2 % high is a train that pulls harder (`traction`), a notch channel 3 s late
 * a train that answers slowly.  So before diagnose looks for a missing effect it checks:
 *
 *   odometer_scale  the measured stop points against the stations' km: the scale s of
 *                   stop ≈ s·station (least squares over the stops matched to a station
 *                   beyond km 1); reported when |s − 1| > ODO_REL and the farthest stop is
 *                   more than ODO_KM off;
 *   speed_scale     ∫v dt over each section between two matched stations against the
 *                   stations' distance (the measured km elsewhere); reported when the ratio
 *                   is more than SPEED_REL from 1 (and the odometer is not the one at fault);
 *   channel_lag     the measured acceleration (speed differences, row to row) against the
 *                   model's with the notch channel shifted by L = −LAG_MAX … +LAG_MAX s: the
 *                   L with the least squared error; reported when |L| ≥ 2 s and it explains
 *                   LAG_GAIN of the error at L = 0;
 *   gaps            the gaps the loader repaired (the replay restarts after each): reported,
 *                   not a defect.
 */
#include "wb.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ODO_REL   0.005
#define ODO_KM    0.15
#define SPEED_REL 0.01
#define LAG_MAX   5
#define LAG_GAIN  0.05
#define MATCH_KM(s) (0.3 + 0.05 * (s)) /* a stop this near a station is that station's */

/* The station whose km is nearest km (stops only), or -1 beyond MATCH_KM. */
static int station_of(const Line *l, double km)
{
    int best = -1;
    for (int i = 0; i < l->nstations; i++)
        if (l->stations[i].stop && (best < 0 || fabs(l->stations[i].km - km) < fabs(l->stations[best].km - km)))
            best = i;
    return best >= 0 && fabs(l->stations[best].km - km) <= MATCH_KM(l->stations[best].km) ? best : -1;
}

static WbDataWarning *add(WbDataWarning *w, int *n, int max, const char *kind, double value)
{
    if (*n >= max)
        return NULL;
    WbDataWarning *x = &w[(*n)++];
    memset(x, 0, sizeof *x);
    x->kind = kind;
    x->value = value;
    return x;
}

/* The notch of the row at time t (the last row at or before t), walking from *j. */
static double notch_at(const Mlog *lg, double t, int *j)
{
    while (*j + 1 < lg->n && lg->rows[*j + 1].time_s <= t + 1e-6)
        (*j)++;
    while (*j > 0 && lg->rows[*j].time_s > t + 1e-6)
        (*j)--;
    return lg->rows[*j].notch;
}

/* Squared error of measured against model acceleration with the notch channel read L s
 * later than recorded (L > 0: the channel is late); *n gets the intervals used. */
static double lag_sse(const Wb *wb, const Model *m, int L, int *n)
{
    const Mlog *lg = wb->lg;
    const MlogRow *r = lg->rows;
    double sse = 0;
    int j = 0;
    *n = 0;
    for (int k = 0; k < wb->nsec; k++) {
        const WbSection *s = &wb->sec[k];
        for (int i = s->i0; i < s->i1; i++) {
            double dt = r[i + 1].time_s - r[i].time_s;
            if (dt <= 0 || dt > 2.5 || r[i].speed_kmh < 5.0 || r[i + 1].speed_kmh < 5.0)
                continue;
            double v0 = r[i].speed_kmh / 3.6, v1 = r[i + 1].speed_kmh / 3.6;
            double notch = notch_at(lg, r[i].time_s + L, &j);
            double am = 0.5 * (model_accel(m, wb->km[i] * 1000.0, v0, notch, NULL, NULL)
                               + model_accel(m, wb->km[i + 1] * 1000.0, v1, notch, NULL, NULL));
            double e = (v1 - v0) / dt - am;
            sse += e * e;
            (*n)++;
        }
    }
    return sse;
}

int wb_data_checks(const Wb *wb, WbDataWarning *w, int max, int *defective)
{
    const Line *l = wb->line;
    const Mlog *lg = wb->lg;
    const MlogRow *r = lg->rows;
    int n = 0;
    *defective = 0;
    /* odometer: stop points against the stations */
    double sps = 0, sss = 0, far_off = 0, far_km = 0;
    int nstops = 0;
    for (int k = 0; k < wb->nsec; k++) {
        const WbSection *s = &wb->sec[k];
        if (!s->ends_at_rest)
            continue;
        int st = station_of(l, s->to_km);
        if (st < 0 || l->stations[st].km < 1.0)
            continue;
        double S = l->stations[st].km;
        sps += s->to_km * S;
        sss += S * S;
        nstops++;
        if (S > far_km)
            far_km = S, far_off = s->to_km - S;
    }
    int odo_bad = 0;
    if (nstops > 0) {
        double scale = sps / sss;
        if (fabs(scale - 1) > ODO_REL && fabs(far_off) > ODO_KM) {
            WbDataWarning *x = add(w, &n, max, "odometer_scale", scale - 1);
            if (x)
                snprintf(x->message, sizeof x->message,
                         "the stop points are %+.1f %% off the stations' km (%+.2f km at km %.2f, %d stop%s): the "
                         "odometer or the km channel is off scale",
                         100 * (scale - 1), far_off, far_km, nstops, nstops == 1 ? "" : "s");
            odo_bad = 1;
        }
    }
    /* speed: ∫v dt against the distance run (between stations where both ends are one) */
    double vint = 0, dist = 0;
    for (int k = 0; k < wb->nsec; k++) {
        const WbSection *s = &wb->sec[k];
        double sum = 0;
        int gap = 0;
        for (int i = s->i0 > 0 ? s->i0 - 1 : 0; i < s->i1; i++) {
            double dt = r[i + 1].time_s - r[i].time_s;
            if (dt > MLOG_GAP_S)
                gap = 1; /* ∫v dt is trapezoidal: exact enough over a few seconds, not over a sparse log's */
            sum += 0.5 * (r[i].speed_kmh + r[i + 1].speed_kmh) * dt / 3600.0;
        }
        if (gap || !s->ends_at_rest || s->v0_kmh >= WB_STOP_KMH)
            continue;
        int a = station_of(l, s->from_km), b = station_of(l, s->to_km);
        double d = a >= 0 && b >= 0 && a != b ? l->stations[b].km - l->stations[a].km : odo_bad ? NAN : s->to_km - s->from_km;
        if (!isnan(d) && d > 0.5) {
            vint += sum;
            dist += d;
        }
    }
    if (dist > 0 && fabs(vint / dist - 1) > SPEED_REL) {
        WbDataWarning *x = add(w, &n, max, "speed_scale", vint / dist - 1);
        if (x)
            snprintf(x->message, sizeof x->message,
                     "the measured speed integrates to %+.1f %% of the distance run (%.2f km for %.2f km): the "
                     "speed channel (tacho) is off scale",
                     100 * (vint / dist - 1), vint, dist);
    }
    /* channel lag: the notch channel against the acceleration */
    Sim base = wb->sim;
    sim_set_effects(&base, &wb->opt.effects);
    double sse[2 * LAG_MAX + 1];
    int cnt = 0, best = LAG_MAX;
    for (int L = -LAG_MAX; L <= LAG_MAX; L++)
        sse[L + LAG_MAX] = lag_sse(wb, &base.m, L, &cnt);
    for (int k = 0; k <= 2 * LAG_MAX; k++) /* every shift's error known: sse[best] was read before it was */
        if (sse[k] < sse[best])
            best = k;
    int lag = best - LAG_MAX;
    if (cnt > 50 && abs(lag) >= 2 && sse[LAG_MAX] - sse[best] > LAG_GAIN * sse[LAG_MAX]) {
        WbDataWarning *x = add(w, &n, max, "channel_lag", lag);
        if (x)
            snprintf(x->message, sizeof x->message,
                     "the notch channel is %d s %s the speed (the acceleration fits it best shifted by %+d s: "
                     "%.0f %% less error)",
                     abs(lag), lag > 0 ? "late on" : "early on", lag, 100 * (1 - sse[best] / sse[LAG_MAX]));
    }
    *defective = n > 0;
    if (lg->gaps > 0 || wb->gaps_restarted > 0) {
        WbDataWarning *x = add(w, &n, max, "gaps", lg->gaps);
        if (x)
            snprintf(x->message, sizeof x->message, "%d gap(s) in the log (the replay restarts after each)", lg->gaps);
    }
    return n;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The noise floor (wb.h): second differences d = v[i+1] − 2 v[i] + v[i−1] of samples 1 s
 * or less apart at equal intervals, all three above 5 km/h, no notch change from two rows
 * before to two after.  White noise of σ gives Var d = 6 σ²; the train's own speed adds
 * its jerk × Δt² (≈ 0.01 km/h at 1 Hz away from notch changes), and the median of |d|
 * ignores the few large ones (brakes applying): σ = 1.4826 · median|d| / √6. */
double wb_noise_floor_kmh(const Mlog *lg)
{
    if (lg->n < 5)
        return NAN;
    double *d = malloc((size_t)lg->n * sizeof *d);
    if (!d)
        return NAN;
    int n = 0;
    const MlogRow *r = lg->rows;
    for (int i = 2; i + 2 < lg->n; i++) {
        double h1 = r[i].time_s - r[i - 1].time_s, h2 = r[i + 1].time_s - r[i].time_s;
        if (h1 <= 0 || h1 > 1.0 + 1e-9 || fabs(h1 - h2) > 1e-6 * h1)
            continue;
        if (r[i - 1].speed_kmh < 5 || r[i].speed_kmh < 5 || r[i + 1].speed_kmh < 5)
            continue;
        int change = 0;
        for (int q = i - 2; q < i + 2; q++)
            change |= r[q].notch != r[q + 1].notch;
        if (change)
            continue;
        d[n++] = fabs(r[i + 1].speed_kmh - 2 * r[i].speed_kmh + r[i - 1].speed_kmh);
    }
    double s = NAN;
    if (n >= 30) {
        qsort(d, (size_t)n, sizeof *d, cmp_double);
        double med = n % 2 ? d[n / 2] : 0.5 * (d[n / 2 - 1] + d[n / 2]);
        s = 1.4826 * med / sqrt(6.0);
    }
    free(d);
    return s;
}
