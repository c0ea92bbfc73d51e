/* wb_fit.c — output-error fit of an effect's parameters.
 *
 * The residuals are those of `compare`: at every compared log row the model's speed
 * minus the measured one (km/h, σ 1; not in the last creep to a stop, see evaluate), the running-time error of every section (s, σ 1)
 * and, when the log has fuel, the fuel error of every section (σ 2 % of it + 0.05 l).
 * Each evaluation is a full replay (wb_replay).  The free parameters are the effect's
 * parameters marked `fit` that the user did not pin; a coarse grid over their range
 * (one or two of them) or a common factor (more) gives the start, then GSL's
 * trust-region Levenberg–Marquardt (a small Levenberg–Marquardt, finite-difference Jacobian on
 * scaled parameters, GSL for the linear algebra) refines it.  Standard errors come from the Jacobian at the optimum,
 * inflated for the residuals' autocorrelation (consecutive 1 Hz speed errors are not
 * independent): factor √((1+ρ)/(1−ρ)) with ρ their lag-1 autocorrelation.
 */
#include "wb.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GRID 9

typedef struct FitCtx {
    Wb        *wb;
    EffectInst inst;          /* current parameters */
    int        idx[EFFECT_MAX_PARAMS], nfree;
    double     scale[EFFECT_MAX_PARAMS];
    int        nres;
    int        evals;
    int        failed;
} FitCtx;

static int count_residuals(const Wb *wb)
{
    int n = 0;
    for (int k = 0; k < wb->nsec; k++)
        n += wb->sec[k].i1 - wb->sec[k].i0 + 1;
    return n + wb->nsec * (wb->lg->has_fuel ? 2 : 1);
}

static void set_params(FitCtx *c, const double *u)
{
    for (int j = 0; j < c->nfree; j++) {
        const EffectParam *p = &c->inst.def->params[c->idx[j]];
        double v = u[j] * c->scale[j];
        if (v < p->lo)
            v = p->lo;
        if (v > p->hi)
            v = p->hi;
        c->inst.p[c->idx[j]] = v;
    }
}

/* Replay with c->inst; residuals into f (may be NULL); returns the sum of squares. */
static double evaluate(FitCtx *c, double *f, WbRun *keep)
{
    SimOptions o = c->wb->opt;
    effects_enable(&o.effects, &c->inst);
    WbRun run;
    EdError err;
    c->evals++;
    if (wb_replay(c->wb, &o, keep != NULL, &run, NULL, NULL, &err) < 0) {
        c->failed = 1;
        return INFINITY;
    }
    const Wb *wb = c->wb;
    double ss = 0;
    int m = 0;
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
            double e = i <= ie ? run.v_model_kmh[i] - wb->lg->rows[i].speed_kmh : 0;
            if (f)
                f[m] = e;
            m++;
            ss += e * e;
        }
    }
    for (int k = 0; k < wb->nsec; k++) {
        double e = run.sec[k].t_model_s - wb->sec[k].t_meas_s;
        if (f)
            f[m] = e;
        m++;
        ss += e * e;
        if (wb->lg->has_fuel) {
            double fm = wb->sec[k].fuel_meas_l;
            double ef = (run.sec[k].fuel_model_l - fm) / (0.02 * fabs(fm) + 0.05);
            if (f)
                f[m] = ef;
            m++;
            ss += ef * ef;
        }
    }
    if (keep)
        *keep = run;
    else
        wb_run_free(&run);
    return ss;
}

/* Jacobian of the residuals at u (forward differences, 1 % steps); f0 = residuals at u. */
static int jacobian(FitCtx *c, double *u, const double *f0, double *J)
{
    double *f1 = malloc((size_t)c->nres * sizeof *f1);
    if (!f1)
        return -1;
    for (int j = 0; j < c->nfree; j++) {
        double h = 1e-2 * fmax(fabs(u[j]), 0.1), keep = u[j];
        u[j] += h;
        set_params(c, u);
        evaluate(c, f1, NULL);
        u[j] = keep;
        for (int i = 0; i < c->nres; i++)
            J[(size_t)i * c->nfree + j] = (f1[i] - f0[i]) / h;
    }
    set_params(c, u);
    free(f1);
    return 0;
}

/* Levenberg–Marquardt on u = θ / scale (u = 1 at the start): solve
 * (JᵀJ + λ·diag JᵀJ) δ = −Jᵀf with GSL, accept a step that lowers the sum of squares,
 * λ down ×0.3 on success, up ×10 on failure.  Then the standard errors at the optimum. */
static int lm(FitCtx *c, EffectInst *bi, double *best, WbFit *out)
{
    const EffectDef *def = c->inst.def;
    int p = c->nfree, n = c->nres;
    double u[EFFECT_MAX_PARAMS], ut[EFFECT_MAX_PARAMS];
    for (int j = 0; j < p; j++) {
        const EffectParam *pp = &def->params[c->idx[j]];
        double v = bi->p[c->idx[j]];
        c->scale[j] = fabs(v) > 1e-9 ? fabs(v) : (pp->hi - pp->lo) / 10.0;
        u[j] = v / c->scale[j];
    }
    double *f = malloc((size_t)n * sizeof *f), *ft = malloc((size_t)n * sizeof *ft);
    double *J = malloc((size_t)n * p * sizeof *J);
    gsl_matrix *A = gsl_matrix_alloc((size_t)p, (size_t)p);
    gsl_vector *g = gsl_vector_alloc((size_t)p), *d = gsl_vector_alloc((size_t)p);
    gsl_permutation *perm = gsl_permutation_alloc((size_t)p);
    int rc = -1;
    if (!f || !ft || !J || !A || !g || !d || !perm)
        goto done;
    c->inst = *bi;
    set_params(c, u);
    double ss = evaluate(c, f, NULL), lambda = 1e-3;
    for (int it = 0; it < 25; it++) {
        if (jacobian(c, u, f, J) < 0)
            goto done;
        double JtJ[EFFECT_MAX_PARAMS][EFFECT_MAX_PARAMS] = {{0}}, Jtf[EFFECT_MAX_PARAMS] = {0};
        for (int i = 0; i < n; i++)
            for (int a = 0; a < p; a++) {
                double ja = J[(size_t)i * p + a];
                Jtf[a] += ja * f[i];
                for (int b = 0; b < p; b++)
                    JtJ[a][b] += ja * J[(size_t)i * p + b];
            }
        int accepted = 0;
        for (int tries = 0; tries < 8 && !accepted; tries++) {
            for (int a = 0; a < p; a++) {
                for (int b = 0; b < p; b++)
                    gsl_matrix_set(A, (size_t)a, (size_t)b, JtJ[a][b] + (a == b ? lambda * (JtJ[a][a] + 1e-12) : 0));
                gsl_vector_set(g, (size_t)a, -Jtf[a]);
            }
            int sgn;
            if (gsl_linalg_LU_decomp(A, perm, &sgn) != 0 || gsl_linalg_LU_solve(A, perm, g, d) != 0) {
                lambda *= 10;
                continue;
            }
            double step = 0;
            for (int a = 0; a < p; a++) {
                ut[a] = u[a] + gsl_vector_get(d, (size_t)a);
                step = fmax(step, fabs(gsl_vector_get(d, (size_t)a)));
            }
            set_params(c, ut);
            double st = evaluate(c, ft, NULL);
            if (st < ss) {
                double gain = ss - st;
                memcpy(u, ut, sizeof u);
                memcpy(f, ft, (size_t)n * sizeof *f);
                ss = st;
                lambda = fmax(lambda * 0.3, 1e-7);
                accepted = 1;
                if (gain < 1e-6 * ss || step < 1e-5)
                    it = 1000;
            } else {
                lambda *= 10;
            }
        }
        if (!accepted)
            break;
    }
    set_params(c, u);
    if (ss <= *best) {
        *best = ss;
        *bi = c->inst;
    }
    /* standard errors: σ² (JᵀJ)⁻¹ at the optimum, σ² = SS/(n − p), inflated for the
     * lag-1 autocorrelation ρ of the residuals by √((1+ρ)/(1−ρ)) */
    c->inst = *bi;
    for (int j = 0; j < p; j++)
        u[j] = bi->p[c->idx[j]] / c->scale[j];
    set_params(c, u);
    ss = evaluate(c, f, NULL);
    if (jacobian(c, u, f, J) < 0)
        goto done;
    for (int a = 0; a < p; a++)
        for (int b = 0; b < p; b++) {
            double sum = 0;
            for (int i = 0; i < n; i++)
                sum += J[(size_t)i * p + a] * J[(size_t)i * p + b];
            gsl_matrix_set(A, (size_t)a, (size_t)b, sum + (a == b ? 1e-12 : 0));
        }
    double s0 = 0, s1 = 0;
    for (int i = 0; i < n; i++) {
        s0 += f[i] * f[i];
        if (i > 0)
            s1 += f[i] * f[i - 1];
    }
    double rho = s0 > 0 ? fmin(s1 / s0, 0.98) : 0;
    double infl = rho > 0 ? sqrt((1 + rho) / (1 - rho)) : 1;
    double s2 = ss / fmax((double)(n - p), 1);
    out->inflation = infl;
    int sgn;
    if (gsl_linalg_LU_decomp(A, perm, &sgn) == 0) {
        gsl_matrix *inv = gsl_matrix_alloc((size_t)p, (size_t)p);
        if (inv && gsl_linalg_LU_invert(A, perm, inv) == 0)
            for (int j = 0; j < p; j++)
                out->se[c->idx[j]] = sqrt(fmax(gsl_matrix_get(inv, (size_t)j, (size_t)j), 0) * s2) * infl * c->scale[j];
        gsl_matrix_free(inv);
    }
    c->inst = *bi;
    rc = 0;
done:
    free(f);
    free(ft);
    free(J);
    gsl_matrix_free(A);
    gsl_vector_free(g);
    gsl_vector_free(d);
    gsl_permutation_free(perm);
    return rc;
}

/* Range of the start grid for parameter p starting at s. */
static void grid_range(const EffectParam *p, double s, double *lo, double *hi)
{
    if (s == 0 || isnan(s) || p->hi - p->lo <= 10.0 * fabs(s)) {
        *lo = p->lo;
        *hi = p->hi;
    } else {
        *lo = fmax(p->lo, s / 3.0);
        *hi = fmin(p->hi, s * 3.0);
    }
}

static double fit_one(Wb *wb, const EffectInst *start, const int *is_free, WbFit *out, FitCtx *c)
{
    memset(c, 0, sizeof *c);
    c->wb = wb;
    c->inst = *start;
    const EffectDef *def = start->def;
    Sim base = wb->sim; /* a copy sharing the grid, to read the train's parameters */
    sim_set_effects(&base, &wb->opt.effects);
    if (def->inherit)
        def->inherit(c->inst.p, &base.m.tp);
    for (int i = 0; i < def->nparams; i++)
        if (is_free[i] && !def->params[i].names)
            c->idx[c->nfree++] = i;
    c->nres = count_residuals(wb);
    double best = evaluate(c, NULL, NULL);
    /* start: grid (1–2 parameters) or a common factor (more) */
    EffectInst bi = c->inst;
    if (c->nfree == 1 || c->nfree == 2) {
        double lo[2], hi[2];
        for (int j = 0; j < c->nfree; j++)
            grid_range(&def->params[c->idx[j]], c->inst.p[c->idx[j]], &lo[j], &hi[j]);
        int n2 = c->nfree == 2 ? GRID : 1;
        EffectInst s0 = c->inst;
        for (int a = 0; a < GRID; a++)
            for (int b = 0; b < n2; b++) {
                c->inst = s0;
                c->inst.p[c->idx[0]] = lo[0] + (hi[0] - lo[0]) * a / (GRID - 1);
                if (c->nfree == 2)
                    c->inst.p[c->idx[1]] = lo[1] + (hi[1] - lo[1]) * b / (GRID - 1);
                double ss = evaluate(c, NULL, NULL);
                if (ss < best)
                    best = ss, bi = c->inst;
            }
    } else if (c->nfree > 2) {
        EffectInst s0 = c->inst;
        for (int a = 0; a < 2 * GRID; a++) {
            double k = 0.5 + 1.5 * a / (2 * GRID - 1);
            c->inst = s0;
            for (int j = 0; j < c->nfree; j++)
                c->inst.p[c->idx[j]] = s0.p[c->idx[j]] * k;
            double ss = evaluate(c, NULL, NULL);
            if (ss < best)
                best = ss, bi = c->inst;
        }
    }
    c->inst = bi;
    if (c->nfree > 0 && lm(c, &bi, &best, out) < 0)
        c->failed = 1;
    c->inst = bi;
    return best;
}

int wb_fit(Wb *wb, const EffectInst *start, const char *pinned, WbFit *out, EdError *err)
{
    memset(out, 0, sizeof *out);
    /* GSL's default handler aborts (a flat Jacobian is rank 0): errors are return codes here */
    gsl_set_error_handler_off();
    const EffectDef *def = start->def;
    int is_free[EFFECT_MAX_PARAMS] = {0}, choice = -1;
    for (int i = 0; i < def->nparams; i++) {
        out->se[i] = NAN;
        int pin = 0;
        if (pinned && *pinned) {
            char buf[256];
            ed_strlcpy(buf, pinned, sizeof buf);
            char *save = NULL;
            for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save))
                pin |= strcmp(t, def->params[i].key) == 0;
        }
        if (def->params[i].names && !pin && choice < 0)
            choice = i;
        is_free[i] = def->params[i].fit && !pin && !def->params[i].names;
    }
    /* before: the model without the effect (as the user gave it otherwise) */
    SimOptions o = wb->opt;
    effects_disable(&o.effects, def->name);
    WbRun run;
    if (wb_replay(wb, &o, 0, &run, NULL, NULL, err) < 0)
        return -1;
    out->before = run.fig;
    wb_run_free(&run);
    Wb tmp = *wb;
    tmp.opt = o;
    double best = INFINITY;
    int nchoices = 1;
    if (choice >= 0)
        for (nchoices = 0; def->params[choice].names[nchoices]; nchoices++)
            ;
    for (int ch = 0; ch < nchoices; ch++) {
        EffectInst s = *start;
        if (choice >= 0)
            s.p[choice] = ch;
        FitCtx c;
        WbFit trial = *out;
        double ss = fit_one(&tmp, &s, is_free, &trial, &c);
        out->evaluations += c.evals;
        if (c.failed)
            return ed_fail(err, wb->lg->path, 0, "the model failed during the fit of %s", def->name);
        if (ss < best) {
            best = ss;
            int ev = out->evaluations;
            *out = trial;
            out->evaluations = ev;
            out->best = c.inst;
        }
    }
    for (int i = 0; i < def->nparams; i++)
        out->fitted[i] = is_free[i];
    o = wb->opt;
    effects_enable(&o.effects, &out->best);
    if (wb_replay(wb, &o, 0, &run, NULL, NULL, err) < 0)
        return -1;
    out->after = run.fig;
    wb_run_free(&run);
    char params[200];
    effect_format(&out->best, params, sizeof params);
    snprintf(out->line, sizeof out->line, "%s = %s", def->name, params);
    return 0;
}
