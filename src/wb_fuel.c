/* wb_fuel.c — the fuel model against the log's fuel counter (issue 24).
 *
 * Motion and fuel are checked apart.  The replay (wb_compare.c) gives the fuel of the whole
 * model, motion included; here the fuel model alone is put to the test: over every interval
 * between two log rows the model's fuel flow at the measured state (the row's notch, the
 * interval's mean measured speed, the gear the stock's shift rule gives along the measured
 * speeds, the effort the model has there for the power a fuel hook may read) times the
 * interval, against the counter's increment.  Summed by gear and notch, and at rest, this
 * says where the fuel tables are off whatever the motion model does.
 *
 * The floor is what the counter and the speed channel cannot resolve: per interval the
 * counter's resolution q (the smallest increment it shows: two roundings, q²/6), the speed
 * noise through the flow's slope in speed, and where the notch changes between the rows the
 * flow difference over the interval (the change may fall anywhere in it: uniform, /12).  A
 * bin is beyond its floor at 3 σ.
 *
 * Fuel-side candidates: every effect of the registry whose probe changes the fuel flow at
 * the measured states (an at_fuel hook, or a setup that changes the fuel share) is one
 * column per probe; each is fitted alone to the interval residuals by weighted least
 * squares (weights 1/σ²).  Nothing is hard-wired: an effect a user adds with a fuel hook is
 * screened like the library's.
 */
#include "wb.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define Z_FLOOR 3.0 /* a fuel error beyond this many standard deviations is a mismatch */

typedef struct Iv {
    double t0, dt, km, v_ms, notch, meas_l, var_l2;
    int    gear, rest;
} Iv;

/* The intervals between consecutive rows with a fuel increment (both rows carry fuel, time
 * moves on): rest when both rows are at rest.  Returns how many (into *out, malloc'ed), -1
 * out of memory. */
/* Litres l of the counter (a difference or a sum of its readings) in the counter's own decimals
 * (Mlog.fuel_decimals): the decimal it is, 0.001 not 0.0009999999999976694.  The readings are
 * decimals with at most that many places, so their exact differences and sums are too; the
 * binary arithmetic's error (~1e-15 l) is far below half the last place.  Unchanged when the log's
 * decimals are unknown. */
static double on_counter(const Wb *wb, double l)
{
    int d = wb->lg->fuel_decimals;
    if (d < 0 || !isfinite(l))
        return l;
    double k = pow(10, d);
    return round(l * k) / k;
}

static int intervals(const Wb *wb, Iv **out, double *q_l)
{
    const Mlog *lg = wb->lg;
    const MlogRow *r = lg->rows;
    Iv *iv = malloc((size_t)(lg->n > 1 ? lg->n : 1) * sizeof *iv);
    if (!iv)
        return -1;
    int n = 0, gear = 1;
    double q = INFINITY;
    for (int i = 0; i + 1 < lg->n; i++) {
        double dt = r[i + 1].time_s - r[i].time_s, df = on_counter(wb, r[i + 1].fuel_l - r[i].fuel_l);
        int rest = r[i].speed_kmh < WB_STOP_KMH && r[i + 1].speed_kmh < WB_STOP_KMH;
        double v_kmh = rest ? 0 : 0.5 * (r[i].speed_kmh + r[i + 1].speed_kmh);
        gear = rest ? 1 : stock_gear_after(wb->stock, gear, v_kmh);
        if (!(dt > 0) || !isfinite(df))
            continue;
        if (df > 1e-9 && df < q)
            q = df;
        iv[n++] = (Iv){r[i].time_s, dt, 0.5 * (r[i].km + r[i + 1].km), v_kmh / 3.6, r[i].notch,
                       df, 0, gear, rest && !(r[i].notch > 0)};
    }
    *q_l = isfinite(q) ? q : 0.001;
    *out = iv;
    return n;
}

/* The model wb->sim with effects fx (a copy: the workbench's model is left as it is). */
static void model_with(const Wb *wb, const EffectSet *fx, Sim *s)
{
    *s = wb->sim;
    if (fx)
        sim_set_effects(s, fx);
}

/* The model's fuel (l) over interval iv. */
static double model_l(const Sim *s, const Iv *iv)
{
    double eff = 0;
    if (s->m.nfuel && iv->notch > 0)
        model_accel(&s->m, iv->km * 1000.0, iv->v_ms, iv->notch, &eff, NULL);
    return model_fuel_lps(&s->m, iv->gear, iv->notch, iv->v_ms, eff * iv->v_ms) * iv->dt;
}

/* Each interval's variance (see the head of the file). */
static void variances(const Wb *wb, const Sim *s, Iv *iv, int n, double q)
{
    double sv = wb_noise_floor_kmh(wb->lg) / 3.6;
    if (!isfinite(sv))
        sv = 0.5 / 3.6;
    for (int k = 0; k < n; k++) {
        Iv a = iv[k], b = iv[k];
        a.v_ms = fmax(0, a.v_ms - 0.1);
        b.v_ms += 0.1;
        double slope = iv[k].rest ? 0 : (model_l(s, &b) - model_l(s, &a)) / (b.v_ms - a.v_ms);
        double var = q * q / 6.0 + pow(slope * sv / M_SQRT2, 2);
        if (k + 1 < n && iv[k + 1].notch != iv[k].notch) {
            Iv c = iv[k];
            c.notch = iv[k + 1].notch;
            var += pow(model_l(s, &c) - model_l(s, &iv[k]), 2) / 12.0;
        }
        iv[k].var_l2 = var;
    }
}

static void bin_add(WbFuelBin *b, double model, double meas, double var)
{
    b->model_l += model;
    b->measured_l += meas;
    b->floor_l += var; /* the variance until bin_end */
    b->n++;
}

static int bin_end(const Wb *wb, WbFuelBin *b)
{
    b->measured_l = on_counter(wb, b->measured_l); /* a sum of the counter's increments */
    /* 3 σ of what the counter and the channels cannot resolve, and the model's own resolution
     * at the measured states (WB_FUEL_MODEL_SHARE: the engine books a step's fuel in the gear
     * it started in, and a log at 20 s hides where in an interval a notch changed) */
    b->floor_l = Z_FLOOR * sqrt(b->floor_l) + WB_FUEL_MODEL_SHARE * fabs(b->measured_l);
    b->error_pct = b->measured_l > 0 ? 100.0 * (b->model_l - b->measured_l) / b->measured_l : NAN;
    return b->n > 0 && fabs(b->model_l - b->measured_l) > b->floor_l;
}

/* Append "label[ k] ±x.x %" to a comma-separated list. */
static void where_add(char *buf, size_t size, const char *label, int k, double pct)
{
    size_t len = strlen(buf);
    char num[16] = "";
    if (k > 0)
        snprintf(num, sizeof num, " %d", k);
    snprintf(buf + len, size - len, "%s%s%s %+.1f %%", len ? ", " : "", label, num, pct);
}

int wb_fuel_check(const Wb *wb, const EffectSet *fx, WbFuel *out)
{
    memset(out, 0, sizeof *out);
    if (!wb->lg->has_fuel)
        return -1;
    Iv *iv;
    double q;
    int n = intervals(wb, &iv, &q);
    if (n < 0)
        return -1;
    Sim s;
    model_with(wb, fx, &s);
    variances(wb, &s, iv, n, q);
    out->resolution_l = q;
    WbFuelBin all = {0};
    for (int g = 0; g < 2; g++)
        for (int k = 0; k <= STOCK_NOTCHES; k++) {
            out->by_notch[g][k].gear = g + 1;
            out->by_notch[g][k].notch = k;
        }
    for (int k = 0; k < n; k++) {
        double m = model_l(&s, &iv[k]);
        int tn = iv[k].notch > 0 ? (int)(iv[k].notch + 0.5) : 0;
        if (tn > STOCK_NOTCHES)
            tn = STOCK_NOTCHES;
        WbFuelBin *b = iv[k].rest ? &out->idle : &out->by_notch[iv[k].gear == 2][tn];
        bin_add(b, m, iv[k].meas_l, iv[k].var_l2);
        bin_add(&all, m, iv[k].meas_l, iv[k].var_l2);
    }
    free(iv);
    out->mismatch = bin_end(wb, &all);
    out->model_l = all.model_l;
    out->measured_l = all.measured_l;
    out->error_pct = all.error_pct;
    out->floor_pct = all.measured_l > 0 ? 100.0 * all.floor_l / all.measured_l : NAN;
    out->mismatch |= bin_end(wb, &out->idle);
    /* where: the bins beyond their floor, by notch (both gears together in the text), and at rest */
    for (int k = 0; k <= STOCK_NOTCHES; k++) {
        int bad = 0;
        for (int g = 0; g < 2; g++)
            bad |= bin_end(wb, &out->by_notch[g][k]);
        out->mismatch |= bad;
        double mo = out->by_notch[0][k].model_l + out->by_notch[1][k].model_l;
        double me = out->by_notch[0][k].measured_l + out->by_notch[1][k].measured_l;
        if (bad && mo > 0)
            where_add(out->where, sizeof out->where, k ? "notch" : "coasting/braking", k, 100.0 * (me - mo) / mo);
    }
    if (out->idle.n && fabs(out->idle.model_l - out->idle.measured_l) > out->idle.floor_l && out->idle.model_l > 0)
        where_add(out->where, sizeof out->where, "at rest", -1,
                  100.0 * (out->idle.measured_l - out->idle.model_l) / out->idle.model_l);
    return 0;
}

int wb_fuel_candidates(const Wb *wb, const EffectSet *fx, WbFuelCand *out, int max)
{
    if (!wb->lg->has_fuel)
        return 0;
    Iv *iv;
    double q;
    int n = intervals(wb, &iv, &q);
    if (n < 0)
        return -1;
    Sim base, s;
    model_with(wb, fx, &base);
    variances(wb, &base, iv, n, q);
    double *y = malloc((size_t)(n > 0 ? n : 1) * sizeof *y);
    if (!y) {
        free(iv);
        return -1;
    }
    double ss0 = 0;
    for (int k = 0; k < n; k++) {
        y[k] = iv[k].meas_l - model_l(&base, &iv[k]);
        ss0 += y[k] * y[k] / iv[k].var_l2;
    }
    int nc = 0;
    for (int e = 0; effect_registry[e] && nc < max; e++) {
        const EffectDef *def = effect_registry[e];
        if ((fx && effects_get(fx, def->name)) || wb_excluded(wb, def->name))
            continue; /* in the model already (fit refines it), or left out by the user */
        for (int p = 0; p < effect_nprobes(def) && nc < max; p++) {
            EffectSet with = fx ? *fx : (EffectSet){0};
            EffectInst probe;
            effect_probe(def, p, &base.m.tp, &probe);
            effects_enable(&with, &probe);
            model_with(wb, &with, &s);
            double sxy = 0, sxx = 0;
            for (int k = 0; k < n; k++) {
                double x = model_l(&s, &iv[k]) - model_l(&base, &iv[k]);
                sxy += x * y[k] / iv[k].var_l2;
                sxx += x * x / iv[k].var_l2;
            }
            if (!(sxx > 1e-6 * (ss0 > 0 ? ss0 : 1)) || !(sxx > 0))
                continue; /* no fuel signature */
            WbFuelCand *c = &out[nc++];
            memset(c, 0, sizeof *c);
            c->def = def;
            c->probe = p;
            effect_format(&probe, c->probe_text, sizeof c->probe_text);
            c->size = sxy / sxx;
            c->se = 1.0 / sqrt(sxx);
            c->chi2_before = ss0;
            c->chi2_after = ss0 - c->size * c->size * sxx;
            c->explained_pct = ss0 > 0 ? 100.0 * (1.0 - c->chi2_after / ss0) : 0;
            c->n = n;
            c->physical = effect_sizes_possible(def, c->size, c->size);
            /* the effect at that size; the first `fit` key names it */
            effect_at_size(def, p, &base.m.tp, c->size, &c->inst);
            for (int k = 0; k < def->nparams && !c->param_key; k++)
                if (def->params[k].fit)
                    c->param_key = def->params[k].key;
        }
    }
    /* best first: the largest share explained by a physically possible size */
    for (int a = 1; a < nc; a++)
        for (int b = a; b > 0; b--) {
            int better = (out[b].physical && !out[b - 1].physical) ||
                         (out[b].physical == out[b - 1].physical && out[b].explained_pct > out[b - 1].explained_pct);
            if (!better)
                break;
            WbFuelCand t = out[b];
            out[b] = out[b - 1];
            out[b - 1] = t;
        }
    free(y);
    free(iv);
    return nc;
}
