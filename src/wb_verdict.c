/* wb_verdict.c — diagnose's decision (issue 24): the motion screen (wb_diagnose.c), the fuel
 * screen (wb_fuel.c), screening fits when the linear screen qualifies nothing far above the
 * noise floor, and — when nothing in the library closes the error — where it fails.
 *
 * The rules, in order:
 *   1. a defective log: `none` (the data warnings say why);
 *   2. a fuel-side candidate that also acts on motion (an auxiliary load) and explains the
 *      fuel mismatch wins over a motion verdict it can stand for (traction, or none): the
 *      fuel column tells lost traction (less fuel) from a load (more fuel); one that would
 *      put the motion off at its fitted size is not a candidate; and a motion verdict that
 *      would put a right fuel model off (traction share where the fuel is as the tables) is
 *      set aside;
 *   3. a motion verdict of the linear screen;
 *   4. a fuel-only candidate explaining the fuel mismatch (fuelscale, or a user's);
 *   5. far above the floor: each testable candidate fitted (the screen); the best one is the
 *      verdict when it closes most of the excess (WB_SCREEN_CLOSES) without hitting a bound;
 *   6. still far above the floor with a place (the where tables name a km, altitude or notch)
 *      or beyond WB_FAR_UNEXPLAINED × it, a stretch of line that stands out, or a fuel
 *      mismatch nothing explains: `unexplained`, with the residual by km, speed, notch,
 *      altitude and gradient and what it correlates with.  A speed error a little above the
 *      floor with no place (a line of many short sections) is `none`.
 */
#include "wb.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int screen_cmp(const void *a, const void *b)
{
    double x = ((const WbScreen *)a)->rmse_kmh, y = ((const WbScreen *)b)->rmse_kmh;
    return (x > y) - (x < y);
}

/* Fit every testable candidate of d at its defaults in turn; sorted best first. */
static int screen(Wb *wb, const WbDiagnosis *d, const EffectDef *skip, WbScreen *out, EdError *err)
{
    int n = 0;
    for (int c = 0; c < d->ncand; c++) {
        if (!d->cand[c].testable || d->cand[c].def == skip)
            continue;
        EffectInst start;
        char why[256];
        if (effect_parse(d->cand[c].def->name, "", &start, why, sizeof why) < 0)
            continue;
        WbFit f;
        if (wb_fit(wb, &start, "", &f, err) < 0)
            return -1;
        out[n].def = start.def;
        out[n].rmse_kmh = f.after.speed_rmse_kmh;
        out[n].at_bound = wb_fit_at_bound(&f);
        ed_strlcpy(out[n].line, f.line, sizeof out[n].line);
        n++;
    }
    qsort(out, (size_t)n, sizeof *out, screen_cmp);
    return n;
}

/* ---- where it fails ---- */

static void bin_put(WbWhereBin *b, double res)
{
    b->n++;
    b->mean_kN += res;
    b->rms_kN += res * res;
}

/* Close bins: means, rms and the t-statistic against the residual's own spread (windows
 * correlated: n scaled by n_eff / n). */
static void bins_close(WbWhereBin *b, int n, double sd, double neff_share)
{
    for (int i = 0; i < n; i++) {
        if (b[i].n == 0) {
            b[i].mean_kN = b[i].rms_kN = b[i].t = NAN;
            continue;
        }
        b[i].mean_kN /= b[i].n;
        b[i].rms_kN = sqrt(b[i].rms_kN / b[i].n);
        b[i].t = sd > 0 ? b[i].mean_kN / (sd / sqrt(fmax(1.0, b[i].n * neff_share))) : 0;
    }
}

/* The km bins' t: each bin's mean against the spread of every bin's mean (median, 1.4826 ×
 * MAD over the bins with ≥ 3 windows): a stretch that stands out from the rest of the line,
 * whatever the noise of one window. */
static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *x, int n)
{
    qsort(x, (size_t)n, sizeof *x, cmp_dbl);
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

static void km_robust_z(WbWhereBin *b, int n)
{
    double *m = malloc((size_t)(n > 0 ? n : 1) * sizeof *m);
    int k = 0;
    if (!m)
        return;
    for (int i = 0; i < n; i++)
        if (b[i].n >= 3)
            m[k++] = b[i].mean_kN;
    if (k >= 8) {
        double med = median(m, k);
        for (int i = 0; i < k; i++)
            m[i] = fabs(m[i] - med);
        double mad = 1.4826 * median(m, k);
        for (int i = 0; i < n; i++)
            b[i].t = b[i].n >= 3 && mad > 0 ? (b[i].mean_kN - med) / mad : 0;
    }
    free(m);
}

static double pearson(const double *x, const double *y, const int *use, int n)
{
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    int m = 0;
    for (int i = 0; i < n; i++) {
        if (use && !use[i])
            continue;
        sx += x[i], sy += y[i], sxx += x[i] * x[i], syy += y[i] * y[i], sxy += x[i] * y[i];
        m++;
    }
    if (m < 10)
        return NAN;
    double vx = sxx - sx * sx / m, vy = syy - sy * sy / m;
    return vx > 0 && vy > 0 ? (sxy - sx * sy / m) / sqrt(vx * vy) : NAN;
}

/* Merge the bins of one table whose |t| ≥ WB_WHERE_T into "label, label" text. */
static void where_text(char *buf, size_t size, const char *what, const WbWhereBin *b, int n, double thr, double min_kN)
{
    size_t len = strlen(buf);
    int first = 1;
    for (int i = 0; i < n; i++) {
        if (!(fabs(b[i].t) >= thr && fabs(b[i].mean_kN) >= min_kN))
            continue;
        /* a run of neighbouring bins of one sign: from the first's start to the last's end */
        int j = i;
        double sum = b[i].mean_kN * b[i].n;
        int cnt = b[i].n;
        while (j + 1 < n && fabs(b[j + 1].t) >= thr && fabs(b[j + 1].mean_kN) >= min_kN && (b[j + 1].mean_kN > 0) == (b[i].mean_kN > 0) &&
               b[j + 1].from == b[j].to) {
            j++;
            sum += b[j].mean_kN * b[j].n;
            cnt += b[j].n;
        }
        char lab[96];
        if (j > i && isfinite(b[i].from) && isfinite(b[j].to))
            snprintf(lab, sizeof lab, "%s %g–%g", what, b[i].from, b[j].to);
        else
            snprintf(lab, sizeof lab, "%s", b[i].label);
        len = strlen(buf);
        snprintf(buf + len, size - len, "%s%s (%+.2f kN)", first ? (len ? "; " : "") : ", ", lab, sum / cnt);
        first = 0;
        i = j;
    }
}

/* wb_where's speed bands (km/h) and gradient bands (‰). */
static const double where_vb[WB_NBANDS + 1] = {0, 30, 60, 90, 120, INFINITY};
static const double where_gb[WB_WHERE_GRADE + 1] = {-INFINITY, -10, -5, 0, 5, 10, INFINITY};

/* The bins, labelled: km (bins of 1 km up to 50 km of line, wider on a longer line), speed,
 * notch, altitude (100 m bands over the line's range), gradient; *width_km, *alt0_m and
 * *astep_m say where a window falls. */
static void where_bins(const Line *l, WbWhere *w, double *width_km, double *alt0_m, double *astep_m)
{
    /* km: at most WB_WHERE_KM bins */
    double width = ceil(l->length_km / WB_WHERE_KM);
    if (width < 1)
        width = 1;
    *width_km = width;
    w->nkm = (int)ceil(l->length_km / width);
    if (w->nkm > WB_WHERE_KM)
        w->nkm = WB_WHERE_KM;
    for (int i = 0; i < w->nkm; i++) {
        w->by_km[i].from = i * width;
        w->by_km[i].to = fmin((i + 1) * width, l->length_km);
        snprintf(w->by_km[i].label, sizeof w->by_km[i].label, "km %g–%g", w->by_km[i].from, w->by_km[i].to);
    }
    for (int i = 0; i < WB_NBANDS; i++) {
        w->by_speed[i].from = where_vb[i];
        w->by_speed[i].to = where_vb[i + 1];
        if (isinf(where_vb[i + 1]))
            snprintf(w->by_speed[i].label, sizeof w->by_speed[i].label, "%g+ km/h", where_vb[i]);
        else
            snprintf(w->by_speed[i].label, sizeof w->by_speed[i].label, "%g-%g km/h", where_vb[i], where_vb[i + 1]);
    }
    /* notch: braking, coasting, 1 … 6 */
    w->nnotch = STOCK_NOTCHES + 2;
    for (int i = 0; i < w->nnotch; i++) {
        w->by_notch[i].from = w->by_notch[i].to = NAN;
        if (i == 0)
            snprintf(w->by_notch[i].label, sizeof w->by_notch[i].label, "braking");
        else if (i == 1)
            snprintf(w->by_notch[i].label, sizeof w->by_notch[i].label, "coasting");
        else
            snprintf(w->by_notch[i].label, sizeof w->by_notch[i].label, "notch %d", i - 1);
    }
    /* altitude: 100 m bands over the line's range */
    double amin = INFINITY, amax = -INFINITY;
    for (int i = 0; i < l->nprofile; i++)
        amin = fmin(amin, l->profile[i].altitude_m), amax = fmax(amax, l->profile[i].altitude_m);
    double a0 = *alt0_m = floor(amin / 100.0) * 100.0;
    w->nalt = (int)ceil((amax - a0) / 100.0 + 1e-9);
    if (w->nalt < 1)
        w->nalt = 1;
    if (w->nalt > WB_WHERE_ALT)
        w->nalt = WB_WHERE_ALT;
    double astep = *astep_m = fmax(100.0, ceil((amax - a0) / w->nalt / 100.0) * 100.0);
    for (int i = 0; i < w->nalt; i++) {
        w->by_altitude[i].from = a0 + i * astep;
        w->by_altitude[i].to = a0 + (i + 1) * astep;
        snprintf(w->by_altitude[i].label, sizeof w->by_altitude[i].label, "%g-%g m", w->by_altitude[i].from,
                 w->by_altitude[i].to);
    }
    for (int i = 0; i < WB_WHERE_GRADE; i++) {
        w->by_gradient[i].from = where_gb[i];
        w->by_gradient[i].to = where_gb[i + 1];
        snprintf(w->by_gradient[i].label, sizeof w->by_gradient[i].label, "%s%g…%g ‰", "", where_gb[i], where_gb[i + 1]);
    }
}

/* Each window's residual into its bins, and the series the correlations take (altitude,
 * gradient, km, notch, under power); the residual's sum of squares. */
static double where_fill(const Line *l, const WbDiagnosis *d, WbWhere *w, double width, double a0, double astep,
                         double *alt, double *grd, double *kmv, double *nt, int *power)
{
    int n = d->nwindows;
    double ss = 0;
    for (int i = 0; i < n; i++) {
        double km = d->win_km[i], res = d->win_res_kN[i];
        alt[i] = line_altitude_m(l, km);
        grd[i] = (line_altitude_m(l, km + 0.05) - line_altitude_m(l, km - 0.05)) / 0.1; /* ‰ */
        kmv[i] = km;
        nt[i] = d->win_notch[i];
        power[i] = d->win_notch[i] > 0;
        ss += res * res;
        int k = (int)(km / width);
        bin_put(&w->by_km[k < 0 ? 0 : k >= w->nkm ? w->nkm - 1 : k], res);
        for (int b = 0; b < WB_NBANDS; b++)
            if (d->win_v_kmh[i] >= where_vb[b] && d->win_v_kmh[i] < where_vb[b + 1])
                bin_put(&w->by_speed[b], res);
        int tn = d->win_notch[i] < 0 ? 0 : d->win_notch[i] > 0 ? 1 + (int)(d->win_notch[i] + 0.5) : 1;
        bin_put(&w->by_notch[tn > w->nnotch - 1 ? w->nnotch - 1 : tn], res);
        int ab = (int)((alt[i] - a0) / astep);
        bin_put(&w->by_altitude[ab < 0 ? 0 : ab >= w->nalt ? w->nalt - 1 : ab], res);
        for (int b = 0; b < WB_WHERE_GRADE; b++)
            if (grd[i] >= where_gb[b] && grd[i] < where_gb[b + 1])
                bin_put(&w->by_gradient[b], res);
    }
    return ss;
}

/* What the residual follows: over every window, and under power alone; strongest first. */
static void where_corr(const WbDiagnosis *d, WbWhere *w, const double *alt, const double *grd, const double *kmv,
                       const double *nt, const int *power)
{
    int n = d->nwindows;
    struct { const char *name; const double *x; const int *use; } v[] = {
        {"altitude_m", alt, NULL}, {"gradient_permille", grd, NULL}, {"speed_kmh", d->win_v_kmh, NULL},
        {"notch", nt, NULL}, {"km", kmv, NULL}, {"altitude_m under power", alt, power},
        {"speed_kmh under power", d->win_v_kmh, power}, {"gradient_permille under power", grd, power},
    };
    for (size_t q = 0; q < sizeof v / sizeof v[0] && w->ncorr < WB_WHERE_CORR; q++) {
        double r = pearson(v[q].x, d->win_res_kN, v[q].use, n);
        if (isfinite(r)) {
            w->corr[w->ncorr].variable = v[q].name;
            w->corr[w->ncorr].r = r;
            w->ncorr++;
        }
    }
    for (int a = 1; a < w->ncorr; a++) /* strongest first */
        for (int b = a; b > 0 && fabs(w->corr[b].r) > fabs(w->corr[b - 1].r); b--) {
            WbCorr t = w->corr[b];
            w->corr[b] = w->corr[b - 1];
            w->corr[b - 1] = t;
        }
}

/* Phases: the bins (where_bins), the windows into them (where_fill), the bins' figures
 * (bins_close, km_robust_z), the correlations (where_corr), the summary and whether the
 * residual is local. */
void wb_where(const Wb *wb, const WbDiagnosis *d, WbWhere *w)
{
    memset(w, 0, sizeof *w);
    const Line *l = wb->line;
    int n = d->nwindows;
    if (n <= 0)
        return;
    double width, a0, astep;
    where_bins(l, w, &width, &a0, &astep);
    double *alt = malloc((size_t)n * 4 * sizeof *alt);
    int *power = malloc((size_t)n * sizeof *power);
    if (!alt || !power) {
        free(alt);
        free(power);
        return;
    }
    double *grd = alt + n, *kmv = alt + 2 * n, *nt = alt + 3 * n;
    double ss = where_fill(l, d, w, width, a0, astep, alt, grd, kmv, nt, power);
    double sd = sqrt(ss / n), share = 1;
    bins_close(w->by_km, w->nkm, sd, share);
    km_robust_z(w->by_km, w->nkm);
    bins_close(w->by_speed, WB_NBANDS, sd, share);
    bins_close(w->by_notch, w->nnotch, sd, share);
    bins_close(w->by_altitude, w->nalt, sd, share);
    bins_close(w->by_gradient, WB_WHERE_GRADE, sd, share);
    where_corr(d, w, alt, grd, kmv, nt, power);
    where_text(w->summary, sizeof w->summary, "km", w->by_km, w->nkm, WB_WHERE_KM_Z, WB_LOCAL_MIN_KN);
    where_text(w->summary, sizeof w->summary, "altitude", w->by_altitude, w->nalt, WB_WHERE_T, WB_WHERE_MIN_KN);
    where_text(w->summary, sizeof w->summary, "notch", w->by_notch, w->nnotch, WB_WHERE_T, WB_WHERE_MIN_KN);
    for (int i = 0; i < w->nkm; i++)
        w->local |= fabs(w->by_km[i].t) >= WB_WHERE_KM_Z && fabs(w->by_km[i].mean_kN) >= WB_LOCAL_MIN_KN;
    free(alt);
    free(power);
}

/* ---- the verdict ---- */

static int has_motion_hooks(const EffectDef *def)
{
    return def->setup || def->at_mass || def->at_effort;
}

/* The speed RMSE of the model with effect e added (INFINITY when the replay fails). */
static double motion_with(Wb *wb, const EffectInst *e)
{
    SimOptions o = wb->opt;
    WbRun run;
    EdError err;
    if (effects_enable(&o.effects, e) < 0 || wb_replay(wb, &o, 0, &run, NULL, NULL, &err) < 0)
        return INFINITY;
    double r = run.fig.speed_rmse_kmh;
    wb_run_free(&run);
    return r;
}

/* 1 when a speed RMSE of `with` closes most of the excess over the floor (or reaches it). */
static int closes(const WbVerdict *v, double with)
{
    double after = with / v->floor_kmh;
    return isfinite(after) && (after <= WB_FLOOR_NEAR || after - 1.0 <= (1.0 - WB_SCREEN_CLOSES) * (v->ratio - 1.0));
}

/* The linear screen's verdict c confirmed by a fit of it: 1 unless the fit is at a bound or
 * gains nothing (its figures in *f). */
static int confirmed(Wb *wb, const WbCandidate *c, WbFit *f)
{
    EffectInst start;
    char why[256];
    EdError err;
    if (effect_parse(c->def->name, "", &start, why, sizeof why) < 0 || wb_fit(wb, &start, "", f, &err) < 0)
        return 1; /* nothing to say against it */
    return !wb_fit_at_bound(f) && wb_figures_gain(&f->after, &f->before);
}

/* 1 when candidate c at its estimated size would put the fuel model off, or further off than
 * it is (base: the fuel figures without it): beyond its floor and worse by more than it. */
static int fuel_contradicts(const Wb *wb, const WbCandidate *c, const WbFuel *base)
{
    EffectInst probe;
    EffectSet fx = wb->opt.effects;
    effect_at_size(c->def, 0, &wb->sim.m.tp, c->estimate[0], &probe);
    if (effects_enable(&fx, &probe) < 0)
        return 0;
    WbFuel f;
    return wb_fuel_check(wb, &fx, &f) == 0 && f.mismatch && fabs(f.error_pct) > fabs(base->error_pct) + base->floor_pct;
}

int wb_verdict(Wb *wb, WbVerdict *v, EdError *err)
{
    memset(v, 0, sizeof *v);
    if (wb_diagnose(wb, &v->d, err) < 0)
        return -1;
    v->verdict = v->d.verdict;
    v->side = "motion";
    v->floor_kmh = wb_noise_floor_kmh(wb->lg);
    WbRun run0;
    if (wb_replay(wb, NULL, 0, &run0, NULL, NULL, err) < 0) {
        wb_diagnosis_free(&v->d);
        return -1;
    }
    v->rmse_kmh = run0.fig.speed_rmse_kmh;
    wb_run_free(&run0);
    v->ratio = v->rmse_kmh / v->floor_kmh;
    v->far = isfinite(v->ratio) && v->ratio > WB_FLOOR_NEAR && v->rmse_kmh > WB_FLOOR_MIN_KMH;
    if (v->d.defective) {
        v->verdict = "none";
        return 0;
    }
    wb_where(wb, &v->d, &v->where);
    /* the fuel side */
    v->has_fuel = wb_fuel_check(wb, NULL, &v->fuel) == 0;
    const WbFuelCand *fbest = NULL;
    int fbest_closes = 0; /* … and at that size it brings the speed error near the floor too */
    if (v->has_fuel && v->fuel.mismatch) {
        v->nfc = wb_fuel_candidates(wb, NULL, v->fc, WB_MAX_CAND);
        if (v->nfc < 0) {
            wb_diagnosis_free(&v->d);
            return ed_fail(err, wb->lg->path, 0, "out of memory");
        }
        for (int q = 0; q < v->nfc && !fbest; q++) {
            const WbFuelCand *c = &v->fc[q];
            if (!c->physical || c->explained_pct < WB_FUEL_EXPLAINS)
                continue;
            /* one that acts on motion too must not put the motion off at that size */
            if (has_motion_hooks(c->def)) {
                double with = motion_with(wb, &c->inst);
                if (!(with <= fmax(v->rmse_kmh, WB_FLOOR_NEAR * v->floor_kmh)))
                    continue;
                fbest_closes = closes(v, with);
            }
            fbest = c;
        }
    }
    const char *m = v->d.verdict;
    int motion_none = !strcmp(m, "none");
    if (!motion_none && v->has_fuel && fuel_contradicts(wb, &v->d.cand[0], &v->fuel)) {
        /* the motion screen's effect would put the fuel model off (or further off) */
        v->contradicted = v->d.cand[0].def;
        m = v->verdict = "none";
        motion_none = 1;
    }
    if (fbest && has_motion_hooks(fbest->def) &&
        (motion_none || fbest_closes || !strcmp(m, "traction") || !strcmp(m, fbest->def->name))) {
        v->verdict = fbest->def->name; /* rule 2 */
        v->side = "both";
        return 0;
    }
    if (!motion_none && !confirmed(wb, &v->d.cand[0], &v->confirm)) {
        /* the linear screen's effect, fitted, is rejected (at a bound, no gain): not the verdict */
        v->unconfirmed = v->d.cand[0].def;
        m = v->verdict = "none";
        motion_none = 1;
    }
    int fuel_off = v->has_fuel && v->fuel.mismatch;
    if (!motion_none && fuel_off && !fbest && !closes(v, v->confirm.after.speed_rmse_kmh)) {
        /* the fuel is off with nothing to explain it, and the motion verdict leaves the speed
         * far from the floor: one effect the library has not is the likelier reading */
        v->unconfirmed = v->d.cand[0].def;
        m = v->verdict = "none";
        motion_none = 1;
    }
    if (!motion_none) { /* rule 3 */
        v->side = fuel_off ? "motion first, then fuel" : "motion";
        return 0;
    }
    if (fbest && !v->far) { /* rule 4: motion explained, the fuel model off */
        v->verdict = fbest->def->name;
        v->side = "fuel";
        return 0;
    }
    if (v->far) { /* rule 5 */
        v->nscr = screen(wb, &v->d, v->contradicted ? v->contradicted : v->unconfirmed, v->scr, err);
        if (v->nscr < 0) {
            wb_diagnosis_free(&v->d);
            return -1;
        }
        if (v->nscr > 0 && !v->scr[0].at_bound) {
            if (closes(v, v->scr[0].rmse_kmh)) {
                v->verdict = v->scr[0].def->name;
                v->side = "motion (screening fit)";
                return 0;
            }
        }
    }
    /* rule 6: an error far above the floor that has a place (a km, an altitude, a notch the
     * where tables name) or is far beyond it, a fuel mismatch, a local defect */
    int placed = v->far && (v->where.summary[0] || v->ratio > WB_FAR_UNEXPLAINED);
    if (fbest && !placed && !v->where.local) { /* the fuel's own verdict, the motion about right */
        v->verdict = fbest->def->name;
        v->side = "fuel";
        return 0;
    }
    if (placed || (v->has_fuel && v->fuel.mismatch) || v->where.local) {
        v->verdict = "unexplained";
        v->side = placed || v->where.local ? (v->has_fuel && v->fuel.mismatch ? "both" : "motion") : "fuel";
        v->has_where = 1;
    }
    return 0;
}

void wb_verdict_free(WbVerdict *v)
{
    wb_diagnosis_free(&v->d);
}
