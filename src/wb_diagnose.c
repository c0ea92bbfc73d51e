/* wb_diagnose.c — which effect is the model missing?
 *
 * 1. Smooth the measured speed: a local quadratic (Savitzky–Golay) fit of speed against
 *    time over ±SMOOTH_S s, using only rows of the same section and the same kind of
 *    control (power / coast / brake), so the fit never straddles a notch change or a stop.
 * 2. Residual force per window of WIN_S s: m_eff·Δv_smooth/Δt − the mean model force over
 *    the window (the model evaluated at the measured km and smoothed speed with the
 *    log's notch).  Integrating over the window instead of differentiating keeps the
 *    jumps of the acceleration at notch changes honest.
 * 3. The signature of every effect not yet in the model: the same mean force with the
 *    effect switched on at its probe parameters, minus the model's (one column per probe).
 * 4. Multiple regression of the residual on the signatures (GSL, SVD least squares),
 *    forward stepwise over the testable candidates (support: ≥ WB_MIN_SUPPORT_WIN windows
 *    where a column's signature is ≥ WB_SUPPORT_KN, in ≥ 2 separate stretches): the
 *    candidate that explains the largest share enters when its sizes are physical (within
 *    the effect's size range ± 2 standard errors: a candidate that would need more traction
 *    than the table or a tunnel that helps is set aside; an effect that needs headings is
 *    untestable on a line without them), its partial F test passes Holm–Bonferroni at the
 *    family-wise WB_FAMILY_ALPHA over the m testable candidates (the j-th to enter needs
 *    p < α/(m − j + 1); degrees of freedom corrected for the residuals' autocorrelation)
 *    and it explains at least MIN_SHARE of the residual.
 * Before all that, the data checks (wb_check.c): a defective log gets verdict none.
 */
#include "wb.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_multifit.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SMOOTH_S  3.0
#define WIN_S     4.0
#define MIN_SHARE 0.04

static int ctl_class(double n) { return n > 0 ? 1 + (int)(n + 0.5) : n < 0 ? 0 : 8; }

/* Row at time t (s, from the fitted row) with speed v (m/s) into the sums of the
 * quadratic fit: S[q] = Σ t^q (q < 5), T[q] = Σ v·t^q (q < 3). */
static void add_point(double S[5], double T[3], double t, double v)
{
    double p = 1;
    for (int q = 0; q < 5; q++, p *= t)
        S[q] += p;
    T[0] += v, T[1] += v * t, T[2] += v * t * t;
}

/* Local quadratic fit of speed (m/s) at every row; rows outside sections keep NAN. */
static void smooth(const Wb *wb, double *vs)
{
    const MlogRow *r = wb->lg->rows;
    for (int k = 0; k < wb->nsec; k++) {
        const WbSection *s = &wb->sec[k];
        for (int i = s->i0; i <= s->i1; i++) {
            double S[5] = {0}, T[3] = {0};
            int cls = ctl_class(r[i].notch), cnt = 0;
            for (int j = i; j >= s->i0 && r[i].time_s - r[j].time_s <= SMOOTH_S; j--) {
                if (ctl_class(r[j].notch) != cls && j != i)
                    break;
                add_point(S, T, r[j].time_s - r[i].time_s, r[j].speed_kmh / 3.6);
                cnt++;
            }
            for (int j = i + 1; j <= s->i1 && r[j].time_s - r[i].time_s <= SMOOTH_S; j++) {
                if (ctl_class(r[j].notch) != cls)
                    break;
                add_point(S, T, r[j].time_s - r[i].time_s, r[j].speed_kmh / 3.6);
                cnt++;
            }
            double v0 = r[i].speed_kmh / 3.6;
            if (cnt >= 4) {
                /* normal equations of v = c0 + c1 t + c2 t², value at t = 0 is c0 */
                double a[3][3] = {{S[0], S[1], S[2]}, {S[1], S[2], S[3]}, {S[2], S[3], S[4]}};
                double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                             - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                             + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
                if (fabs(det) > 1e-9) {
                    double d0 = T[0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                                - a[0][1] * (T[1] * a[2][2] - a[1][2] * T[2])
                                + a[0][2] * (T[1] * a[2][1] - a[1][1] * T[2]);
                    v0 = d0 / det;
                }
            } else if (cnt >= 2) {
                v0 = T[0] / cnt;
            }
            vs[i] = v0 < 0 ? 0 : v0;
        }
    }
}

typedef struct Probe {
    Sim       sim;
    const EffectDef *def;
    int       k;
} Probe;

/* Mean force (N, m_eff·a) over interval [i, i+1] with the model of sim. */
static double interval_accel(const Sim *sim, const Wb *wb, const double *vs, int i)
{
    double n = wb->lg->rows[i].notch;
    double a0 = model_accel(&sim->m, wb->km[i] * 1000.0, vs[i], n, NULL, NULL);
    double a1 = model_accel(&sim->m, wb->km[i + 1] * 1000.0, vs[i + 1], n, NULL, NULL);
    return 0.5 * (a0 + a1);
}

/* SSE of y on columns cols[0..nc-1] of X (n rows, ld = row stride); beta out (size nc), cov (nc×nc). */
static double regress(const double *X, int ld, const double *y, int n, const int *cols, int nc, double *beta,
                      double *cov)
{
    double sse = 0;
    if (nc == 0) {
        for (int i = 0; i < n; i++)
            sse += y[i] * y[i];
        return sse;
    }
    gsl_matrix *A = gsl_matrix_alloc((size_t)n, (size_t)nc);
    gsl_vector *b = gsl_vector_alloc((size_t)n), *c = gsl_vector_alloc((size_t)nc);
    gsl_matrix *C = gsl_matrix_alloc((size_t)nc, (size_t)nc);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)n, (size_t)nc);
    for (int i = 0; i < n; i++) {
        gsl_vector_set(b, (size_t)i, y[i]);
        for (int j = 0; j < nc; j++)
            gsl_matrix_set(A, (size_t)i, (size_t)j, X[(size_t)i * ld + cols[j]]);
    }
    gsl_multifit_linear(A, b, c, C, &sse, w);
    for (int j = 0; j < nc; j++) {
        if (beta)
            beta[j] = gsl_vector_get(c, (size_t)j);
        for (int q = 0; q < nc && cov; q++)
            cov[j * nc + q] = gsl_matrix_get(C, (size_t)j, (size_t)q);
    }
    gsl_multifit_linear_free(w);
    gsl_matrix_free(A);
    gsl_matrix_free(C);
    gsl_vector_free(b);
    gsl_vector_free(c);
    return sse;
}

/* Every size of a candidate's columns within its effect's physical range, widened by
 * k standard errors (se NULL: the sizes themselves). */
static int sizes_physical(const EffectDef *def, const double *size, const double *se, double k, int n)
{
    for (int q = 0; q < n; q++) {
        double w = se ? k * se[q] : 0;
        if (!effect_sizes_possible(def, size[q] - w, size[q] + w))
            return 0;
    }
    return 1;
}

/* Each candidate's support (windows where one of its columns is ≥ WB_SUPPORT_KN, runs of
 * them, their km and speed range) and what the log covers (starts, tunnel and curve km). */
static void support(const Wb *wb, WbDiagnosis *out, const double *X, const double *wv, const double *wlen,
                    const int *wsec, int nw)
{
    out->vmin_kmh = INFINITY;
    out->vmax_kmh = -INFINITY;
    for (int i = 0; i < nw; i++) {
        out->vmin_kmh = fmin(out->vmin_kmh, wv[i]);
        out->vmax_kmh = fmax(out->vmax_kmh, wv[i]);
    }
    for (int c = 0; c < out->ncand; c++) {
        WbCandidate *cd = &out->cand[c];
        cd->support_vmin_kmh = INFINITY;
        cd->support_vmax_kmh = -INFINITY;
        int prev = 0;
        for (int i = 0; i < nw; i++) {
            int on = 0;
            for (int q = 0; q < cd->ncols; q++)
                on |= fabs(X[(size_t)i * WB_MAX_COLS + cd->col0 + q]) >= WB_SUPPORT_KN;
            if (on) {
                int e = effect_index(cd->def);
                if (e >= 0 && e < 32)
                    out->win_support[i] |= 1u << e;
                cd->support_windows++;
                cd->support_km += wlen[i];
                cd->support_vmin_kmh = fmin(cd->support_vmin_kmh, wv[i]);
                cd->support_vmax_kmh = fmax(cd->support_vmax_kmh, wv[i]);
                if (!prev || (i > 0 && wsec[i] != wsec[i - 1]))
                    cd->support_stretches++;
            }
            prev = on;
        }
        if (cd->support_windows == 0)
            cd->support_vmin_kmh = cd->support_vmax_kmh = NAN;
        cd->testable = cd->support_windows >= WB_MIN_SUPPORT_WIN
                       && (cd->support_stretches >= 2 || cd->support_windows >= 3 * WB_MIN_SUPPORT_WIN);
        cd->untestable_why = cd->testable ? NULL : "too little support";
        if (cd->def->needs_headings && wb->line->nheadings == 0) {
            /* the model puts heading 0 everywhere: its probe from the north is a head wind all
             * the way, a drag 2Cwv + Cw² that a change of Davis B and A makes as well */
            cd->testable = 0;
            cd->untestable_why = "the line has no headings";
        }
        out->ntestable += cd->testable;
    }
    const Line *l = wb->line;
    for (int k = 0; k < wb->nsec; k++) {
        const WbSection *s = &wb->sec[k];
        out->starts += s->v0_kmh < WB_STOP_KMH;
        double a = fmin(s->from_km, s->to_km), b = fmax(s->from_km, s->to_km);
        for (int t = 0; t < l->ntunnels; t++)
            out->tunnel_km += fmax(0, fmin(b, l->tunnels[t].to_km) - fmax(a, l->tunnels[t].from_km));
        for (int t = 0; t < l->ncurves; t++)
            out->curve_km += fmax(0, fmin(b, l->curves[t].to_km) - fmax(a, l->curves[t].from_km));
    }
}

/* Which candidates each one can mimic: d's columns with support (some window ≥ WB_SUPPORT_KN),
 * each regressed on c's, all with R² ≥ WB_MIMIC_R2 (uncentred: the sizes have no intercept).
 * A wind on a line without headings is a change of Davis A and B; on a straight line with one
 * heading too. */
static void mimics(WbDiagnosis *out, const double *X, int nw)
{
    double *col = malloc((size_t)nw * sizeof *col);
    if (!col)
        return;
    for (int c = 0; c < out->ncand; c++) {
        WbCandidate *cc = &out->cand[c];
        int cols[4], nc = 0;
        for (int q = 0; q < cc->ncols && nc < 4; q++)
            cols[nc++] = cc->col0 + q;
        for (int d = 0; d < out->ncand; d++) {
            const WbCandidate *dd = &out->cand[d];
            int e = effect_index(dd->def), ok = 1, used = 0;
            if (d == c || e < 0 || e >= 32)
                continue;
            for (int q = 0; q < dd->ncols && ok; q++) {
                double sst = 0, peak = 0;
                for (int i = 0; i < nw; i++) {
                    col[i] = X[(size_t)i * WB_MAX_COLS + dd->col0 + q];
                    sst += col[i] * col[i];
                    peak = fmax(peak, fabs(col[i]));
                }
                if (peak < WB_SUPPORT_KN)
                    continue; /* a column this log does not see (wind from the east on heading 0) */
                used++;
                double sse = regress(X, WB_MAX_COLS, col, nw, cols, nc, NULL, NULL);
                ok = 1.0 - sse / sst >= WB_MIMIC_R2;
            }
            if (ok && used > 0)
                cc->mimics |= 1u << e;
        }
    }
    free(col);
}

void wb_diagnosis_free(WbDiagnosis *d)
{
    if (!d)
        return;
    ED_FREE_ALL(d->win_km, d->win_res_kN, d->win_support, d->win_v_kmh, d->win_notch);
    d->win_km = d->win_res_kN = d->win_v_kmh = d->win_notch = NULL;
    d->win_support = NULL;
}

/* Steps 2 and 3 (above), the windows: per WIN_S s of motion within a section, the residual force y (kN) that
 * the base model leaves and each probe column's change of it (X, nw rows of WB_MAX_COLS), with
 * the window's mean speed (wv, km/h), length (wlen, km), section (wsec) and, in out, its km,
 * residual, speed and notch.  Returns the number of windows; *sum_res their residuals' sum. */
static int cut_windows(const Wb *wb, const Sim *base, const Probe *pr, int ncols, const double *vs, double *y,
                       double *X, double *wv, double *wlen, int *wsec, WbDiagnosis *out, double *sum_res)
{
    const MlogRow *r = wb->lg->rows;
    double m_eff = base->m.m_eff_kg;
    int nw = 0;
    for (int k = 0; k < wb->nsec; k++) {
        const WbSection *s = &wb->sec[k];
        int i = s->i0;
        while (i < s->i1) {
            int j = i;
            double ya = 0, xa[WB_MAX_COLS] = {0};
            int moving = 1;
            while (j < s->i1 && r[j].time_s - r[i].time_s < WIN_S) {
                double dt = r[j + 1].time_s - r[j].time_s;
                if (dt > 2.5) /* a gap: the window ends here */
                    break;
                double a0 = interval_accel(base, wb, vs, j);
                ya += a0 * dt;
                for (int c = 0; c < ncols; c++)
                    xa[c] += (interval_accel(&pr[c].sim, wb, vs, j) - a0) * dt;
                if (vs[j + 1] <= 0.3 && j + 1 < s->i1)
                    moving = 0;
                j++;
            }
            if (j == i) {
                i++;
                continue;
            }
            double T = r[j].time_s - r[i].time_s;
            if (moving && T > 0.5 * WIN_S) {
                double res = m_eff * ((vs[j] - vs[i]) - ya) / T; /* N */
                y[nw] = res / 1000.0;
                for (int c = 0; c < ncols; c++)
                    X[(size_t)nw * WB_MAX_COLS + c] = m_eff * xa[c] / T / 1000.0;
                out->win_km[nw] = 0.5 * (wb->km[i] + wb->km[j]);
                wv[nw] = 1.8 * (vs[i] + vs[j]); /* km/h, the window's mean */
                wlen[nw] = fabs(wb->km[j] - wb->km[i]);
                wsec[nw] = k;
                out->win_res_kN[nw] = y[nw];
                out->win_v_kmh[nw] = wv[nw];
                out->win_notch[nw] = r[i].notch;
                *sum_res += y[nw];
                nw++;
            }
            i = j;
        }
    }
    return nw;
}

/* Step 4 (above), forward stepwise selection: the candidate that explains most of what is left
 * enters while its F test passes the family's alpha and it explains at least MIN_SHARE; a
 * size outside the effect's physical range is set aside.  sel/nsel: the selected columns,
 * order/nord: the candidates in order of entry; res_final: scratch (nw).  Returns the
 * effective number of windows (the residual's lag-1 autocorrelation). */
static double select_forward(WbDiagnosis *out, const double *X, const double *y, int nw, double sst, int *sel,
                             int *nsel_out, int *order, int *nord_out, double *res_final)
{
    int nsel = 0, nord = 0;
    double sse_cur = sst;
    /* autocorrelation of the residual, for the effective number of windows */
    double neff = nw;
    int excluded[WB_MAX_CAND] = {0};
    for (;;) {
        int best = -1;
        double best_sse = sse_cur;
        for (int c = 0; c < out->ncand; c++) {
            if (out->cand[c].selected || !out->cand[c].testable || excluded[c])
                continue;
            int cols[WB_MAX_COLS], nc = 0;
            for (int q = 0; q < nsel; q++)
                cols[nc++] = sel[q];
            for (int q = 0; q < out->cand[c].ncols; q++)
                cols[nc++] = out->cand[c].col0 + q;
            double sse = regress(X, WB_MAX_COLS, y, nw, cols, nc, NULL, NULL);
            out->cand[c].explained_pct = 100.0 * (sse_cur - sse) / sst;
            if (sse < best_sse - 1e-12)
                best_sse = sse, best = c;
        }
        if (best < 0)
            break;
        WbCandidate *b = &out->cand[best];
        int cols[WB_MAX_COLS], nc = 0;
        for (int q = 0; q < nsel; q++)
            cols[nc++] = sel[q];
        for (int q = 0; q < b->ncols; q++)
            cols[nc++] = b->col0 + q;
        /* residual autocorrelation (lag 1) after this step */
        double beta[WB_MAX_COLS], cov_b[WB_MAX_COLS * WB_MAX_COLS];
        regress(X, WB_MAX_COLS, y, nw, cols, nc, beta, cov_b);
        double s0 = 0, s1 = 0;
        for (int i = 0; i < nw; i++) {
            double f = y[i];
            for (int q = 0; q < nc; q++)
                f -= beta[q] * X[(size_t)i * WB_MAX_COLS + cols[q]];
            res_final[i] = f;
            s0 += f * f;
            if (i > 0)
                s1 += f * res_final[i - 1];
        }
        double rho = s0 > 0 ? s1 / s0 : 0;
        double neff_step = rho > 0 ? nw * (1 - rho) / (1 + rho) : nw;
        /* a size outside the effect's physical range by more than two standard errors: set
         * aside, the next best is tried.  (Strictly inside it was too strict for collinear
         * columns: Davis × 1.3 on St. Gallen–Wil fitted B at −7.4 ± 5.7 × its probe, was set
         * aside, and a wind entered in its place.) */
        double se_b[WB_MAX_COLS];
        for (int q = 0; q < b->ncols; q++)
            se_b[q] = sqrt(fmax(cov_b[(nsel + q) * nc + nsel + q], 0) * nw / fmax(neff_step, 1.0));
        if (!sizes_physical(b->def, beta + nsel, se_b, 2.0, b->ncols)) {
            excluded[best] = 1;
            continue;
        }
        neff = neff_step;
        double df2 = neff - nc;
        double F = df2 > 1 ? ((sse_cur - best_sse) / b->ncols) / (best_sse / df2) : 0;
        double p = df2 > 1 ? gsl_cdf_fdist_Q(F, b->ncols, df2) : 1;
        b->F = F;
        b->p = p;
        if (p >= WB_FAMILY_ALPHA / (out->ntestable - nord) || (sse_cur - best_sse) / sst < MIN_SHARE)
            break;
        b->selected = 1;
        b->explained_pct = 100.0 * (sse_cur - best_sse) / sst;
        for (int q = 0; q < b->ncols; q++)
            sel[nsel++] = b->col0 + q;
        order[nord++] = best;
        sse_cur = best_sse;
    }
    *nsel_out = nsel;
    *nord_out = nord;
    return neff;
}

/* After the selection, the estimates: each candidate's sizes and their standard errors fitted with the
 * selected ones (itself included once), whether they are physical, and for one not selected
 * its share, F and p were it added. */
static void estimate_candidates(WbDiagnosis *out, const double *X, const double *y, int nw, double sst,
                                const int *sel, int nsel, double neff)
{
    for (int c = 0; c < out->ncand; c++) {
        WbCandidate *cd = &out->cand[c];
        int cols[WB_MAX_COLS], nc = 0;
        for (int q = 0; q < nsel; q++)
            if (sel[q] < cd->col0 || sel[q] >= cd->col0 + cd->ncols)
                cols[nc++] = sel[q];
        int first = nc;
        for (int q = 0; q < cd->ncols; q++)
            cols[nc++] = cd->col0 + q;
        double beta[WB_MAX_COLS], cov[WB_MAX_COLS * WB_MAX_COLS];
        double sse = regress(X, WB_MAX_COLS, y, nw, cols, nc, beta, cov);
        double infl = nw / fmax(neff, 1.0); /* GSL's covariance assumes independent windows */
        for (int q = 0; q < cd->ncols && q < 4; q++) {
            cd->estimate[q] = beta[first + q];
            cd->se[q] = sqrt(fmax(cov[(first + q) * nc + first + q], 0) * infl);
        }
        /* physical: a size a real train can have, within two standard errors (an entered
         * candidate's own size is inside the range: the selection checked it) */
        cd->physical = cd->testable && sizes_physical(cd->def, cd->estimate, cd->se, 2.0, cd->ncols < 4 ? cd->ncols : 4);
        if (!cd->testable) { /* no support: no estimate (it was rounding noise: 7.8e13 ± 4.4e14) */
            for (int q = 0; q < 4; q++)
                cd->estimate[q] = cd->se[q] = NAN;
            cd->explained_pct = 0;
            cd->F = 0;
            cd->p = 1;
            continue;
        }
        if (!cd->selected) {
            double sse_without = regress(X, WB_MAX_COLS, y, nw, cols, first, NULL, NULL);
            cd->explained_pct = 100.0 * (sse_without - sse) / sst;
            double df2 = neff - nc;
            cd->F = df2 > 1 && sse > 0 ? ((sse_without - sse) / cd->ncols) / (sse / df2) : 0;
            cd->p = df2 > 1 ? gsl_cdf_fdist_Q(cd->F, cd->ncols, df2) : 1;
        }
    }
}

/* Last, the ranking: the selected in order of entry, then the others, the testable first,
 * by share. */
static void rank_candidates(WbDiagnosis *out, const int *order, int nord)
{
    WbCandidate tmp[WB_MAX_CAND];
    int m = 0;
    for (int q = 0; q < nord; q++)
        tmp[m++] = out->cand[order[q]];
    for (;;) {
        int best = -1;
        for (int c = 0; c < out->ncand; c++) {
            if (out->cand[c].selected || out->cand[c].def == NULL)
                continue;
            const WbCandidate *a = &out->cand[c], *b = best >= 0 ? &out->cand[best] : NULL;
            if (!b || a->testable > b->testable || (a->testable == b->testable && a->explained_pct > b->explained_pct))
                best = c;
        }
        if (best < 0)
            break;
        tmp[m++] = out->cand[best];
        out->cand[best].def = NULL;
    }
    memcpy(out->cand, tmp, (size_t)m * sizeof tmp[0]);
    out->ncand = m;
}

int wb_diagnose(Wb *wb, WbDiagnosis *out, EdError *err)
{
    memset(out, 0, sizeof *out);
    out->verdict = "none";
    out->smooth_halfwidth_s = SMOOTH_S;
    const Mlog *lg = wb->lg;
    int n = lg->n;
    /* the base model and one copy per probe sharing its route grid (sim_set_effects) */
    Sim base = wb->sim;
    sim_set_effects(&base, &wb->opt.effects);
    /* candidates: every registered effect not on in the model; one Sim per probe */
    Probe *pr = calloc(WB_MAX_COLS, sizeof *pr);
    double *vs = malloc((size_t)n * sizeof *vs);
    int maxw = n / 2 + 2;
    double *y = malloc((size_t)maxw * sizeof *y);
    double *X = malloc((size_t)maxw * WB_MAX_COLS * sizeof *X);
    double *wv = malloc((size_t)maxw * sizeof *wv), *wlen = malloc((size_t)maxw * sizeof *wlen); /* km/h, km */
    int *wsec = malloc((size_t)maxw * sizeof *wsec);
    out->win_km = malloc((size_t)maxw * sizeof *out->win_km);
    out->win_res_kN = malloc((size_t)maxw * sizeof *out->win_res_kN);
    out->win_support = calloc((size_t)maxw, sizeof *out->win_support);
    out->win_v_kmh = malloc((size_t)maxw * sizeof *out->win_v_kmh);
    out->win_notch = malloc((size_t)maxw * sizeof *out->win_notch);
    int rc = -1, ncols = 0;
    if (!pr || !vs || !y || !X || !wv || !wlen || !wsec || !out->win_km || !out->win_res_kN || !out->win_support ||
        !out->win_v_kmh || !out->win_notch) {
        ed_fail(err, lg->path, 0, "out of memory");
        goto done;
    }
    for (int e = 0; effect_registry[e] && out->ncand < WB_MAX_CAND; e++) {
        const EffectDef *def = effect_registry[e];
        if (effects_get(&wb->opt.effects, def->name) || wb_excluded(wb, def->name))
            continue;
        int np = effect_nprobes(def);
        if (ncols + np > WB_MAX_COLS)
            break;
        WbCandidate *c = &out->cand[out->ncand];
        c->def = def;
        c->col0 = ncols;
        c->ncols = np;
        for (int k = 0; k < np; k++) {
            SimOptions o = wb->opt;
            EffectInst inst;
            effect_probe(def, k, &base.m.tp, &inst);
            if (effects_enable(&o.effects, &inst) < 0) {
                ed_fail(err, lg->path, 0, "cannot build the model with %s", def->name);
                goto done;
            }
            pr[ncols].sim = base;
            sim_set_effects(&pr[ncols].sim, &o.effects);
            pr[ncols].def = def;
            pr[ncols].k = k;
            if (k == 0)
                effect_format(&inst, c->probe, sizeof c->probe);
            ncols++;
        }
        out->ncand++;
    }
    for (int i = 0; i < n; i++)
        vs[i] = NAN;
    smooth(wb, vs);
    /* windows */
    double sum_res = 0;
    int nw = cut_windows(wb, &base, pr, ncols, vs, y, X, wv, wlen, wsec, out, &sum_res);
    out->nwindows = nw;
    if (nw < 10) {
        ed_fail(err, lg->path, 0, "too little motion to diagnose (%d windows of %g s)", nw, WIN_S);
        goto done;
    }
    support(wb, out, X, wv, wlen, wsec, nw);
    mimics(out, X, nw);
    out->nwarn = wb_data_checks(wb, out->warn, WB_MAX_WARN, &out->defective);
    double sst = regress(X, WB_MAX_COLS, y, nw, NULL, 0, NULL, NULL);
    out->residual_rms_kN = sqrt(sst / nw);
    out->residual_mean_kN = sum_res / nw;
    /* forward stepwise selection */
    int sel[WB_MAX_COLS], nsel = 0, order[WB_MAX_CAND], nord = 0;
    double *res_final = malloc((size_t)nw * sizeof *res_final);
    if (!res_final) {
        ed_fail(err, lg->path, 0, "out of memory");
        goto done;
    }
    double neff = select_forward(out, X, y, nw, sst, sel, &nsel, order, &nord, res_final);
    out->n_eff = neff;
    estimate_candidates(out, X, y, nw, sst, sel, nsel, neff);
    rank_candidates(out, order, nord);
    if (nord > 0 && !out->defective)
        out->verdict = out->cand[0].def->name;
    free(res_final);
    rc = 0;
done:
    free(pr); /* the probe copies share wb->sim's grid: nothing else to free */
    free(vs);
    free(y);
    free(X);
    free(wv);
    free(wlen);
    free(wsec);
    if (rc < 0)
        wb_diagnosis_free(out);
    return rc;
}
