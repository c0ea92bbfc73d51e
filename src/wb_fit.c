/* wb_fit.c — output-error fit of an effect's parameters.
 *
 * The residuals are those of `compare`: at every compared log row the model's speed
 * minus the measured one (km/h, σ 1; not in the last creep to a stop, see evaluate), the running-time error of every section (s, σ 1)
 * and, when the log has fuel, the fuel error of every section (σ WB_FUEL_SIGMA_SHARE of it + WB_FUEL_SIGMA_L:
 * 0.5 % + 0.02 l, what the replay's fuel meets on a log without a fuel defect).
 * Each evaluation is a full replay (wb_replay).  The free parameters are the effect's
 * parameters marked `fit` that the user did not pin; a coarse grid over their range
 * (one or two of them) or a common factor (more) gives the start, then GSL's
 * trust-region Levenberg–Marquardt (gsl_multifit_nlinear, trs_lm, Moré scaling, QR) refines
 * it on the scaled parameters u = θ/scale (u = 1 at the start; set_params clamps θ to the
 * parameter's bounds).  The Jacobian is jacobian()'s forward differences with 1 % steps
 * (the replay is not smooth below ~1e-4 relative, GSL's default step of 1.5e-8 would read
 * that noise), reusing the residuals GSL already has: p replays per accepted step, one per
 * trial step.  Standard errors come from the Jacobian at the optimum
 * (gsl_multifit_nlinear_covar: (JᵀJ)⁻¹ by pivoted QR) times σ² = SS/(n − p),
 * inflated for the residuals' autocorrelation (consecutive 1 Hz speed errors are not
 * independent): factor √((1+ρ)/(1−ρ)) with ρ their lag-1 autocorrelation.
 */
#include "wb.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GRID 9

/* 1 when key is one of the comma-separated keys in pinned (NULL or "" = none) */
static int is_pinned(const char *pinned, const char *key)
{
    if (!pinned || !*pinned)
        return 0;
    char buf[256];
    ed_strlcpy(buf, pinned, sizeof buf);
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save))
        if (strcmp(t, key) == 0)
            return 1;
    return 0;
}
#define MAX_ITER 25   /* Levenberg–Marquardt steps */
#define MAX_REJECTS 8 /* rejected trial steps in a row before it stops */

typedef struct FitCtx {
    Wb       **wb;
    int        nlog;
    EffectSet  fx[WB_MAX_LOGS];   /* current models */
    WbFree     fr[WB_MAX_FREE];
    int        nfree;
    double     scale[WB_MAX_FREE];
    double     lo[WB_MAX_FREE], hi[WB_MAX_FREE];
    int        nres;
    int        evals;
    int        failed;
    /* the solver's callbacks (gsl_f, gsl_df): the residuals of the last replay gsl_f ran,
     * at u_last (have_last), and the trial steps since the last Jacobian */
    double    *f_last;
    double     u_last[WB_MAX_FREE];
    int        have_last, trials;
} FitCtx;

static int count_residuals(const Wb *wb)
{
    int n = 0;
    for (int k = 0; k < wb->nsec; k++)
        n += wb->sec[k].i1 - wb->sec[k].i0 + 1;
    return n + wb->nsec * (wb->lg->has_fuel ? 2 : 1);
}

static EffectInst *find_inst(EffectSet *set, const char *name)
{
    for (int i = 0; i < set->n; i++)
        if (!strcmp(set->e[i].def->name, name))
            return &set->e[i];
    return NULL;
}

/* Set free parameter j to v (held at its bounds) in every log it belongs to. */
static void set_value(FitCtx *c, int j, double v)
{
    if (v < c->lo[j])
        v = c->lo[j];
    if (v > c->hi[j])
        v = c->hi[j];
    c->fr[j].value = v;
    for (int l = 0; l < c->nlog; l++)
        if (c->fr[j].log < 0 || c->fr[j].log == l) {
            EffectInst *e = find_inst(&c->fx[l], c->fr[j].effect);
            if (e)
                e->p[c->fr[j].k] = v;
        }
}

static void set_params(FitCtx *c, const double *u)
{
    for (int j = 0; j < c->nfree; j++)
        set_value(c, j, u[j] * c->scale[j]);
}

/* The residuals of one log's replay run into f (may be NULL) from index m; returns the new m. */
static int log_residuals(const Wb *wb, const WbRun *run, double *f, int m, double *ss)
{
    for (int k = 0; k < wb->nsec; k++) {
        const WbSection *s = &wb->sec[k];
        /* the creep to the stopping mark after the last row at WB_TIMING_KMH is left out:
         * there a fraction of a J/kg of energy error is a large speed error, whatever the
         * effect (the same rule as the running time's, see wb.h) */
        int ie = s->i1;
        if (s->ends_at_rest)
            while (ie > s->i0 && wb->lg->rows[ie].speed_kmh < WB_TIMING_KMH)
                ie--;
        for (int i = s->i0; i <= s->i1; i++) {
            double e = i <= ie ? run->v_model_kmh[i] - wb->lg->rows[i].speed_kmh : 0;
            if (f)
                f[m] = e;
            m++;
            *ss += e * e;
        }
    }
    for (int k = 0; k < wb->nsec; k++) {
        double e = run->sec[k].t_model_s - wb->sec[k].t_meas_s;
        if (f)
            f[m] = e;
        m++;
        *ss += e * e;
        if (wb->lg->has_fuel) {
            double fm = wb->sec[k].fuel_meas_l;
            double ef = (run->sec[k].fuel_model_l - fm) / (WB_FUEL_SIGMA_SHARE * fabs(fm) + WB_FUEL_SIGMA_L);
            if (f)
                f[m] = ef;
            m++;
            *ss += ef * ef;
        }
    }
    return m;
}

/* Replay every log with c->fx; residuals into f (may be NULL); returns the sum of squares.
 * figs: each log's compare figures (may be NULL). */
static double evaluate_figs(FitCtx *c, double *f, WbFigures *figs)
{
    double ss = 0;
    int m = 0;
    c->evals++;
    for (int l = 0; l < c->nlog; l++) {
        SimOptions o = c->wb[l]->opt;
        o.effects = c->fx[l];
        WbRun run;
        EdError err;
        if (wb_replay(c->wb[l], &o, 0, &run, NULL, NULL, &err) < 0) {
            c->failed = 1;
            return INFINITY;
        }
        m = log_residuals(c->wb[l], &run, f, m, &ss);
        if (figs)
            figs[l] = run.fig;
        wb_run_free(&run);
    }
    return ss;
}

static double evaluate(FitCtx *c, double *f)
{
    return evaluate_figs(c, f, NULL);
}

/* Jacobian of the residuals at u (forward differences, 1 % steps, at least 0.001 in u);
 * f0 = residuals at u.  Into J (n × p). */
static int jacobian(FitCtx *c, double *u, const double *f0, gsl_matrix *J)
{
    double *f1 = malloc((size_t)c->nres * sizeof *f1);
    if (!f1)
        return -1;
    for (int j = 0; j < c->nfree && !c->failed; j++) {
        double h = 1e-2 * fmax(fabs(u[j]), 0.1), keep = u[j];
        u[j] += h;
        set_params(c, u);
        evaluate(c, f1);
        u[j] = keep;
        for (int i = 0; i < c->nres; i++)
            gsl_matrix_set(J, (size_t)i, (size_t)j, (f1[i] - f0[i]) / h);
    }
    set_params(c, u);
    free(f1);
    return 0;
}

/* GSL's residual callback: a replay at u = x.  It only ever asks for the start and for
 * trial steps (the Jacobian is gsl_df's), so consecutive calls without a gsl_df between
 * are rejected steps: after MAX_REJECTS of them it is told to stop (GSL would try 16). */
static int gsl_f(const gsl_vector *x, void *params, gsl_vector *f)
{
    FitCtx *c = params;
    if (c->trials >= MAX_REJECTS)
        return GSL_EMAXITER;
    c->trials++;
    double u[WB_MAX_FREE] = {0};
    for (int j = 0; j < c->nfree; j++)
        u[j] = gsl_vector_get(x, (size_t)j);
    set_params(c, u);
    c->have_last = 0;
    evaluate(c, c->f_last);
    if (c->failed)
        return GSL_EBADFUNC;
    memcpy(c->u_last, u, (size_t)c->nfree * sizeof u[0]);
    c->have_last = 1;
    for (int i = 0; i < c->nres; i++)
        gsl_vector_set(f, (size_t)i, c->f_last[i]);
    return GSL_SUCCESS;
}

/* GSL's Jacobian callback.  GSL asks for it at the point whose residuals it has just had
 * from gsl_f (the start, an accepted step): those are reused, p replays per Jacobian. */
static int gsl_df(const gsl_vector *x, void *params, gsl_matrix *J)
{
    FitCtx *c = params;
    double u[WB_MAX_FREE] = {0};
    for (int j = 0; j < c->nfree; j++)
        u[j] = gsl_vector_get(x, (size_t)j);
    c->trials = 0;
    if (!c->have_last || memcmp(u, c->u_last, (size_t)c->nfree * sizeof u[0]) != 0) {
        set_params(c, u);
        evaluate(c, c->f_last);
        memcpy(c->u_last, u, (size_t)c->nfree * sizeof u[0]);
        c->have_last = !c->failed;
    }
    if (c->failed)
        return GSL_EBADFUNC;
    if (jacobian(c, u, c->f_last, J) < 0)
        return GSL_ENOMEM;
    return c->failed ? GSL_EBADFUNC : GSL_SUCCESS;
}

/* The best point seen: models, free values, sum of squares. */
typedef struct FitBest {
    EffectSet fx[WB_MAX_LOGS];
    WbFree    fr[WB_MAX_FREE];
    double    ss;
} FitBest;

static void keep_best(const FitCtx *c, FitBest *b, double ss)
{
    if (ss <= b->ss) {
        b->ss = ss;
        memcpy(b->fx, c->fx, (size_t)c->nlog * sizeof c->fx[0]);
        memcpy(b->fr, c->fr, sizeof c->fr);
    }
}

static void restore_best(FitCtx *c, const FitBest *b)
{
    memcpy(c->fx, b->fx, (size_t)c->nlog * sizeof c->fx[0]);
    memcpy(c->fr, b->fr, sizeof c->fr);
}

/* Levenberg–Marquardt on u = θ / scale (u = 1 at the start): GSL's trust-region solver
 * (gsl_multifit_nlinear_trs_lm, QR steps, Nielsen's damping updates), stopped when a step
 * lowers the sum of squares by less than 1e-6 of it, moves u by less than 1e-5, after
 * MAX_ITER steps or after MAX_REJECTS rejected trials in a row.  Then the standard errors
 * and correlations from the Jacobian at the optimum (gsl_multifit_nlinear_covar). */
static int lm(FitCtx *c, FitBest *best, WbJointFit *out)
{
    int p = c->nfree, n = c->nres;
    double u[WB_MAX_FREE];
    for (int j = 0; j < p; j++) {
        double v = c->fr[j].value;
        c->scale[j] = fabs(v) > 1e-9 ? fabs(v) : (c->hi[j] - c->lo[j]) / 10.0;
        u[j] = v / c->scale[j];
    }
    gsl_multifit_nlinear_parameters prm = gsl_multifit_nlinear_default_parameters();
    prm.trs = gsl_multifit_nlinear_trs_lm;
    /* Moré's scaling (GSL's default): D = the largest column norms of J seen so far, so the
     * damping does not depend on how strongly each u moves the residuals (u = θ/start
     * evens the parameters' sizes, not their effects); on the generated logs it took the
     * fewest replays of the three (levenberg: davis 75, wind 104; marquardt as Moré) */
    prm.scale = gsl_multifit_nlinear_scale_more;
    prm.solver = gsl_multifit_nlinear_solver_qr;
    gsl_multifit_nlinear_fdf fdf = {.f = gsl_f, .df = gsl_df, .fvv = NULL, .n = (size_t)n, .p = (size_t)p, .params = c};
    gsl_multifit_nlinear_workspace *w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &prm, (size_t)n, (size_t)p);
    gsl_matrix *cov = gsl_matrix_alloc((size_t)p, (size_t)p), *Jc = NULL;
    c->f_last = malloc((size_t)n * sizeof *c->f_last);
    c->have_last = 0;
    c->trials = 0;
    int rc = -1;
    if (!w || !cov || !c->f_last)
        goto done;
    gsl_vector_view x0 = gsl_vector_view_array(u, (size_t)p);
    if (gsl_multifit_nlinear_init(&x0.vector, &fdf, w) != GSL_SUCCESS)
        goto done;
    double fn = gsl_blas_dnrm2(gsl_multifit_nlinear_residual(w)), ss = fn * fn;
    for (int it = 0; it < MAX_ITER; it++) {
        int status = gsl_multifit_nlinear_iterate(w);
        if (c->failed)
            goto done;
        if (status != GSL_SUCCESS) /* no lower sum of squares near x (GSL_EMAXITER: ours, GSL_ENOPROG: GSL's) */
            break;
        fn = gsl_blas_dnrm2(gsl_multifit_nlinear_residual(w));
        double gain = ss - fn * fn;
        ss = fn * fn;
        int info;
        if (gain < 1e-6 * ss || gsl_multifit_nlinear_test(1e-5, 0, 0, &info, w) == GSL_SUCCESS)
            break;
    }
    /* x, f and J of the workspace are those of the last accepted step */
    const gsl_vector *x = gsl_multifit_nlinear_position(w);
    const gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    int clamped = 0;
    for (int j = 0; j < p; j++) {
        u[j] = gsl_vector_get(x, (size_t)j);
        double v = u[j] * c->scale[j];
        if (v < c->lo[j] || v > c->hi[j]) {
            u[j] = (v < c->lo[j] ? c->lo[j] : c->hi[j]) / c->scale[j];
            clamped = 1;
        }
    }
    set_params(c, u);
    keep_best(c, best, ss);
    double *f = c->f_last;
    if (clamped) {
        /* a step went past a bound (set_params held θ there): the workspace's Jacobian has
         * a zero column for it; the standard errors are taken at the bound, with steps
         * from there into the range (1 + p replays, as the old fit always spent) */
        Jc = gsl_matrix_alloc((size_t)n, (size_t)p);
        if (!Jc)
            goto done;
        evaluate(c, f);
        if (c->failed || jacobian(c, u, f, Jc) < 0 || c->failed)
            goto done;
        J = Jc;
    } else {
        const gsl_vector *fw = gsl_multifit_nlinear_residual(w);
        for (int i = 0; i < n; i++)
            f[i] = gsl_vector_get(fw, (size_t)i);
    }
    /* standard errors: σ² (JᵀJ)⁻¹ at the optimum, σ² = SS/(n − p), inflated for the
     * lag-1 autocorrelation ρ of the residuals by √((1+ρ)/(1−ρ)); a parameter the
     * residuals do not depend on (its column dropped by the pivoted QR) gets ∞ */
    double s0 = 0, s1 = 0;
    for (int i = 0; i < n; i++) {
        s0 += f[i] * f[i];
        if (i > 0)
            s1 += f[i] * f[i - 1];
    }
    double rho = s0 > 0 ? fmin(s1 / s0, 0.98) : 0;
    double infl = rho > 0 ? sqrt((1 + rho) / (1 - rho)) : 1;
    double s2 = s0 / fmax((double)(n - p), 1);
    out->inflation = infl;
    for (int j = 0; j < p; j++)
        best->fr[j].se = INFINITY;
    out->corr_max = 0;
    out->corr_a = out->corr_b = -1;
    if (gsl_multifit_nlinear_covar(J, 1e-10, cov) == GSL_SUCCESS)
        for (int j = 0; j < p; j++) {
            double cjj = gsl_matrix_get(cov, (size_t)j, (size_t)j);
            best->fr[j].se = cjj > 0 ? sqrt(cjj * s2) * infl * c->scale[j] : INFINITY;
            for (int q = 0; q < j; q++) {
                double cqq = gsl_matrix_get(cov, (size_t)q, (size_t)q);
                double r = cjj > 0 && cqq > 0 ? gsl_matrix_get(cov, (size_t)j, (size_t)q) / sqrt(cjj * cqq) : 0;
                if (fabs(r) > fabs(out->corr_max))
                    out->corr_max = r, out->corr_a = q, out->corr_b = j;
            }
        }
    rc = 0;
done:
    free(c->f_last);
    c->f_last = NULL;
    gsl_matrix_free(cov);
    gsl_matrix_free(Jc);
    gsl_multifit_nlinear_free(w);
    restore_best(c, best);
    return rc;
}

/* Range of the start grid for parameter p starting at s. */
static void grid_range(double plo, double phi, double s, double *lo, double *hi)
{
    if (s == 0 || isnan(s) || phi - plo <= 10.0 * fabs(s)) {
        *lo = plo;
        *hi = phi;
    } else {
        *lo = fmax(plo, s / 3.0);
        *hi = fmin(phi, s * 3.0);
    }
}

/* The start grid over target's free parameters (one value per key, the same in every log):
 * 9 points for one key, 9 × 9 for two, a common factor for more. */
static void grid_start(FitCtx *c, const char *target, FitBest *best)
{
    int keys[WB_MAX_FREE], nk = 0;
    for (int j = 0; j < c->nfree; j++) {
        if (!target || strcmp(c->fr[j].effect, target))
            continue;
        int seen = 0;
        for (int q = 0; q < nk; q++)
            seen |= c->fr[keys[q]].k == c->fr[j].k;
        if (!seen)
            keys[nk++] = j;
    }
    if (nk == 0)
        return;
    FitCtx s0 = *c;
    if (nk <= 2) {
        double lo[2], hi[2];
        for (int q = 0; q < nk; q++)
            grid_range(c->lo[keys[q]], c->hi[keys[q]], c->fr[keys[q]].value, &lo[q], &hi[q]);
        int n2 = nk == 2 ? GRID : 1;
        for (int a = 0; a < GRID; a++)
            for (int b = 0; b < n2; b++) {
                memcpy(c->fx, s0.fx, (size_t)c->nlog * sizeof c->fx[0]);
                memcpy(c->fr, s0.fr, sizeof c->fr);
                for (int q = 0; q < nk; q++) {
                    /* a range over a decade or more is gridded geometrically: a limit that binds
                     * only in its lowest tenth (an adhesion µ) is still seen */
                    double f = (double)(q == 0 ? a : b) / (GRID - 1);
                    double v = lo[q] > 0 && hi[q] >= 10 * lo[q] ? lo[q] * pow(hi[q] / lo[q], f)
                                                                : lo[q] + (hi[q] - lo[q]) * f;
                    for (int j = 0; j < c->nfree; j++)
                        if (!strcmp(c->fr[j].effect, target) && c->fr[j].k == c->fr[keys[q]].k)
                            set_value(c, j, v);
                }
                keep_best(c, best, evaluate(c, NULL));
            }
    } else {
        for (int a = 0; a < 2 * GRID; a++) {
            double k = 0.5 + 1.5 * a / (2 * GRID - 1);
            memcpy(c->fx, s0.fx, (size_t)c->nlog * sizeof c->fx[0]);
            memcpy(c->fr, s0.fr, sizeof c->fr);
            for (int j = 0; j < c->nfree; j++)
                if (!strcmp(c->fr[j].effect, target))
                    set_value(c, j, s0.fr[j].value * k);
            keep_best(c, best, evaluate(c, NULL));
        }
    }
    restore_best(c, best);
}

void wb_figures_pool(const WbFigures *f, int n, WbFigures *out)
{
    memset(out, 0, sizeof *out);
    double ss = 0, fit = 0;
    int fuel = 1;
    for (int i = 0; i < n; i++) {
        ss += f[i].speed_rmse_kmh * f[i].speed_rmse_kmh * f[i].nsamples;
        fit += f[i].fit_pct * f[i].nsamples;
        out->nsamples += f[i].nsamples;
        out->time_meas_s += f[i].time_meas_s;
        out->time_model_s += f[i].time_model_s;
        out->time_error_s += f[i].time_error_s;
        fuel &= isfinite(f[i].fuel_meas_l);
        out->fuel_meas_l += f[i].fuel_meas_l;
        out->fuel_model_l += f[i].fuel_model_l;
        out->fuel_error_l += f[i].fuel_error_l;
    }
    int ns = out->nsamples > 0 ? out->nsamples : 1;
    out->speed_rmse_kmh = sqrt(ss / ns);
    out->fit_pct = fit / ns;
    out->time_error_pct = out->time_meas_s > 0 ? 100.0 * out->time_error_s / out->time_meas_s : NAN;
    if (fuel) {
        out->fuel_error_pct = out->fuel_meas_l > 0 ? 100.0 * out->fuel_error_l / out->fuel_meas_l : NAN;
    } else {
        out->fuel_meas_l = out->fuel_model_l = out->fuel_error_l = out->fuel_error_pct = NAN;
    }
}

static void add_warning(WbJointFit *out, const char *kind, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void add_warning(WbJointFit *out, const char *kind, const char *fmt, ...)
{
    if (out->nwarn >= WB_MAX_FIT_WARN)
        return;
    WbFitWarning *w = &out->warn[out->nwarn++];
    w->kind = kind;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->message, sizeof w->message, fmt, ap);
    va_end(ap);
}

/* "mass_t" or "wind.speed_kmh[2]": the free parameter's name for messages. */
static void free_name(const WbFree *f, char *buf, size_t n)
{
    const EffectDef *d = effect_find(f->effect);
    const char *key = d ? d->params[f->k].key : "?";
    if (f->log >= 0)
        snprintf(buf, n, "%s.%s (log %d)", f->effect, key, f->log + 1);
    else
        snprintf(buf, n, "%s.%s", f->effect, key);
}

/* wb_fit_joint's starts: each free parameter's bounds, and its start from the models, or
 * inherited from the train (the model without that effect) when NAN. */
static int fit_starts(FitCtx *c, Wb **wb, const WbFree *fr, int nfree, EdError *err)
{
    for (int j = 0; j < nfree; j++) {
        const EffectDef *d = effect_find(fr[j].effect);
        int l0 = fr[j].log < 0 ? 0 : fr[j].log;
        EffectInst *e = d ? find_inst(&c->fx[l0], fr[j].effect) : NULL;
        if (!e || fr[j].k < 0 || fr[j].k >= d->nparams)
            return ed_fail(err, wb[0]->lg->path, 0, "the fit's parameter %s #%d is not in the model", fr[j].effect,
                           fr[j].k);
        c->lo[j] = d->params[fr[j].k].lo;
        c->hi[j] = d->params[fr[j].k].hi;
        double v = isnan(c->fr[j].value) ? e->p[fr[j].k] : c->fr[j].value;
        if (isnan(v) && d->inherit) {
            Sim base = wb[l0]->sim; /* a copy sharing the grid, to read the train's parameters */
            EffectSet o = c->fx[l0];
            effects_disable(&o, d->name);
            sim_set_effects(&base, &o);
            double p[EFFECT_MAX_PARAMS];
            memcpy(p, e->p, sizeof p);
            d->inherit(p, &base.m.tp);
            v = p[fr[j].k];
        }
        if (isnan(v))
            v = 0.5 * (c->lo[j] + c->hi[j]);
        set_value(c, j, v);
    }
    return 0;
}

/* The target's named choice (the curve formula) not pinned, -1 if none; *nchoices how many
 * names it has (1 without a choice). */
static int target_choice(const char *target, const char *pinned, int *nchoices)
{
    const EffectDef *td = target ? effect_find(target) : NULL;
    int choice = -1;
    *nchoices = 1;
    for (int i = 0; td && i < td->nparams && choice < 0; i++) {
        int pin = is_pinned(pinned, td->params[i].key);
        if (td->params[i].names && !pin)
            choice = i;
    }
    if (choice >= 0)
        for (*nchoices = 0; td->params[choice].names[*nchoices]; ++*nchoices)
            ;
    return choice;
}

/* The fit from the starts, once per choice of the target's named parameter (each in turn: the
 * grid start, then Levenberg–Marquardt); the best of them left in c, its inflation and largest
 * correlation in out.  -1 when the model failed. */
static int fit_each_choice(FitCtx *c, const char *target, int choice, int nchoices, FitBest *best,
                           FitBest *overall, WbJointFit *out)
{
    FitCtx start = *c;
    overall->ss = INFINITY;
    double infl = 1, corr = 0;
    int ca = -1, cb = -1;
    for (int ch = 0; ch < nchoices; ch++) {
        memcpy(c->fx, start.fx, (size_t)c->nlog * sizeof c->fx[0]);
        memcpy(c->fr, start.fr, sizeof c->fr);
        if (choice >= 0)
            for (int l = 0; l < c->nlog; l++) {
                EffectInst *e = find_inst(&c->fx[l], target);
                if (e)
                    e->p[choice] = ch;
            }
        best->ss = INFINITY;
        keep_best(c, best, evaluate(c, NULL));
        grid_start(c, target, best);
        WbJointFit trial;
        memset(&trial, 0, sizeof trial);
        trial.inflation = 1;
        if (c->nfree > 0 && lm(c, best, &trial) < 0)
            c->failed = 1;
        if (c->failed)
            return -1;
        if (best->ss < overall->ss) {
            *overall = *best;
            infl = trial.inflation;
            corr = trial.corr_max;
            ca = trial.corr_a;
            cb = trial.corr_b;
        }
    }
    restore_best(c, overall);
    out->inflation = infl;
    out->evaluations = c->evals;
    out->corr_max = corr;
    out->corr_a = ca;
    out->corr_b = cb;
    return 0;
}

/* The fit's warnings: an estimate at a bound, one the logs cannot pin (huge uncertainty or two
 * parameters that trade off), a fit that does not lower the error, values no real train has. */
static void fit_warnings(const FitCtx *c, Wb **wb, int nlog, int nfree, WbJointFit *out)
{
    for (int j = 0; j < nfree; j++) {
        WbFree *f = &out->fr[j];
        const EffectParam *pp = &effect_find(f->effect)->params[f->k];
        char nm[64];
        free_name(f, nm, sizeof nm);
        double tol = 1e-6 * (c->hi[j] - c->lo[j]);
        f->at_bound = f->value <= c->lo[j] + tol || f->value >= c->hi[j] - tol;
        if (f->at_bound)
            add_warning(out, "at_bound", "%s = %.5g %s is at its bound (%g … %g): the effect does not fit this log",
                        nm, f->value, pp->unit, c->lo[j], c->hi[j]);
        int angle = !strcmp(pp->unit, "deg");
        if (!isfinite(f->se) || f->se > 0.25 * (c->hi[j] - c->lo[j]) || (!angle && f->value != 0 && f->se > fabs(f->value)))
            add_warning(out, "unidentifiable", "%s = %.5g ± %.2g %s: the log%s cannot pin it", nm, f->value, f->se,
                        pp->unit, nlog > 1 ? "s" : "");
    }
    if (out->corr_a >= 0 && fabs(out->corr_max) > WB_CORR_MAX) {
        char a[64], b[64];
        free_name(&out->fr[out->corr_a], a, sizeof a);
        free_name(&out->fr[out->corr_b], b, sizeof b);
        add_warning(out, "unidentifiable",
                    "%s and %s are correlated %+.3f (|r| > %.2f): the log%s cannot separate them", a, b, out->corr_max,
                    WB_CORR_MAX, nlog > 1 ? "s" : "");
    }
    const WbFigures *b0 = &out->before, *a0 = &out->after;
    if (!wb_figures_gain(a0, b0)) {
        if (isfinite(b0->fuel_error_pct))
            add_warning(out, "no_gain", "speed RMSE %.3f → %.3f km/h, fuel %+.2f → %+.2f %%: the fit gains less than %.0f %%",
                        b0->speed_rmse_kmh, a0->speed_rmse_kmh, b0->fuel_error_pct, a0->fuel_error_pct,
                        100 * (1 - WB_NO_GAIN));
        else
            add_warning(out, "no_gain", "speed RMSE %.3f → %.3f km/h: the fit gains less than %.0f %%",
                        b0->speed_rmse_kmh, a0->speed_rmse_kmh, 100 * (1 - WB_NO_GAIN));
    }
    /* values no real train has */
    TrainParams own;
    wb_stock_params(wb[0], &own);
    for (int q = 0; q < out->fx[0].n; q++) {
        const EffectInst *e = &out->fx[0].e[q];
        int freed = 0;
        for (int j = 0; j < nfree; j++)
            freed |= !strcmp(out->fr[j].effect, e->def->name);
        char why[200];
        if (freed && effect_implausible(e, &own, why, sizeof why))
            add_warning(out, "unphysical", "%s: %s", e->def->name, why);
    }
}

/* Phases: the figures before (each log's model without target), the starts (fit_starts), the
 * fit per choice of the target's named parameter (target_choice, fit_each_choice), the
 * figures after, the warnings (fit_warnings). */
int wb_fit_joint(Wb **wb, int nlog, const EffectSet *fx, const WbFree *fr, int nfree, const char *target,
                 const char *pinned, WbJointFit *out, EdError *err)
{
    memset(out, 0, sizeof *out);
    /* GSL's default handler aborts (a flat Jacobian is rank 0): errors are return codes here */
    gsl_set_error_handler_off();
    if (nlog < 1 || nlog > WB_MAX_LOGS || nfree > WB_MAX_FREE)
        return ed_fail(err, "", 0, "a joint fit takes 1 … %d logs and up to %d free parameters", WB_MAX_LOGS,
                       WB_MAX_FREE);
    FitCtx *c = calloc(1, sizeof *c);
    FitBest *best = calloc(1, sizeof *best), *overall = calloc(1, sizeof *overall);
    if (!c || !best || !overall) {
        free(c);
        free(best);
        free(overall);
        return ed_fail(err, wb[0]->lg->path, 0, "out of memory for the fit");
    }
    c->wb = wb;
    c->nlog = nlog;
    c->nfree = nfree;
    memcpy(c->fr, fr, (size_t)nfree * sizeof fr[0]);
    int rc = -1;
    /* before: each log's model without target */
    for (int l = 0; l < nlog; l++) {
        c->fx[l] = fx[l];
        if (target)
            effects_disable(&c->fx[l], target);
    }
    evaluate_figs(c, NULL, out->before_log);
    if (c->failed)
        goto failed;
    wb_figures_pool(out->before_log, nlog, &out->before);
    c->evals = 0; /* replays of the fit itself */
    for (int l = 0; l < nlog; l++)
        c->fx[l] = fx[l];
    if (fit_starts(c, wb, fr, nfree, err) < 0)
        goto out;
    c->nres = 0;
    for (int l = 0; l < nlog; l++)
        c->nres += count_residuals(wb[l]);
    int nchoices, choice = target_choice(target, pinned, &nchoices);
    if (fit_each_choice(c, target, choice, nchoices, best, overall, out) < 0)
        goto failed;
    evaluate_figs(c, NULL, out->after_log);
    if (c->failed)
        goto failed;
    wb_figures_pool(out->after_log, nlog, &out->after);
    memcpy(out->fx, c->fx, (size_t)nlog * sizeof c->fx[0]);
    memcpy(out->fr, c->fr, (size_t)nfree * sizeof c->fr[0]);
    out->nfree = nfree;
    fit_warnings(c, wb, nlog, nfree, out);
    rc = 0;
    goto out;
failed:
    ed_fail(err, wb[0]->lg->path, 0, "the model failed during the fit%s%s", target ? " of " : "", target ? target : "");
out:
    free(c);
    free(best);
    free(overall);
    return rc;
}

/* One log, one effect, the rest of the model held (the original `fit`). */
int wb_fit(Wb *wb, const EffectInst *start, const char *pinned, WbFit *out, EdError *err)
{
    memset(out, 0, sizeof *out);
    const EffectDef *def = start->def;
    EffectSet fx = wb->opt.effects;
    effects_disable(&fx, def->name);
    effects_enable(&fx, start);
    WbFree fr[EFFECT_MAX_PARAMS];
    int nfree = 0;
    for (int i = 0; i < def->nparams; i++) {
        out->se[i] = NAN;
        int pin = is_pinned(pinned, def->params[i].key);
        out->fitted[i] = def->params[i].fit && !pin && !def->params[i].names;
        if (out->fitted[i]) {
            memset(&fr[nfree], 0, sizeof fr[nfree]);
            ed_strlcpy(fr[nfree].effect, def->name, sizeof fr[nfree].effect);
            fr[nfree].k = i;
            fr[nfree].log = -1;
            fr[nfree].value = NAN;
            nfree++;
        }
    }
    WbJointFit *jf = malloc(sizeof *jf);
    if (!jf)
        return ed_fail(err, wb->lg->path, 0, "out of memory for the fit");
    Wb *one[1] = {wb};
    if (wb_fit_joint(one, 1, &fx, fr, nfree, def->name, pinned, jf, err) < 0) {
        free(jf);
        return -1;
    }
    out->best = *effects_get(&jf->fx[0], def->name);
    for (int j = 0; j < jf->nfree; j++)
        out->se[jf->fr[j].k] = jf->fr[j].se;
    out->before = jf->before;
    out->after = jf->after;
    out->evaluations = jf->evaluations;
    out->inflation = jf->inflation;
    char params[200];
    effect_format(&out->best, params, sizeof params);
    snprintf(out->line, sizeof out->line, "%s = %s", def->name, params);
    free(jf);
    return 0;
}

int wb_figures_gain(const WbFigures *after, const WbFigures *before)
{
    /* gain on either side: speed, or fuel (a fuel-only effect moves no speed) */
    int speed = after->speed_rmse_kmh < WB_NO_GAIN * before->speed_rmse_kmh;
    int fuel = isfinite(before->fuel_error_pct) && isfinite(after->fuel_error_pct) &&
               fabs(before->fuel_error_pct) > WB_FUEL_GAIN_PCT &&
               fabs(after->fuel_error_pct) < WB_FUEL_GAIN_SHARE * fabs(before->fuel_error_pct);
    return speed || fuel;
}

int wb_fit_at_bound(const WbFit *f)
{
    const EffectDef *def = f->best.def;
    for (int k = 0; k < def->nparams; k++)
        if (f->fitted[k] && (f->best.p[k] <= def->params[k].lo + 1e-9 || f->best.p[k] >= def->params[k].hi - 1e-9))
            return 1;
    return 0;
}

void wb_stock_params(const Wb *wb, TrainParams *own)
{
    Sim s = wb->sim;
    EffectSet none = {.n = 0};
    sim_set_effects(&s, &none);
    *own = s.m.tp;
}

int wb_implausible(const Wb *wb, const EffectSet *fx, char *why, size_t n)
{
    TrainParams own;
    wb_stock_params(wb, &own);
    for (int q = 0; q < fx->n; q++) {
        char w[200];
        if (effect_implausible(&fx->e[q], &own, w, sizeof w)) {
            snprintf(why, n, "%s: %s", fx->e[q].def->name, w);
            return 1;
        }
    }
    return 0;
}
