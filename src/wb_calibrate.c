/* wb_calibrate.c — the workbench loop done for the user (issue 14 part B; moved here from the
 * command, issue 24): diagnose over the logs, fit the verdict jointly with every effect found
 * so far, until the speed error reaches the logs' noise floor and their fuel model is within
 * its floor — or a log is defective, or nothing lowers the error.
 *
 * A step's verdict: the significant candidate with the largest residual sum of squares
 * explained, summed over the logs (explained share × residual rms² × windows); a significant
 * one under diagnose's share ("small") before every effect is screened; when the speed is at
 * the floor but a log's fuel is off, the fuel-side candidate that explains the most of the
 * fuel residual over the logs (wb_fuel.c), fitted from its probe (its notch range held).  A
 * fit that gains nothing on speed or fuel is not taken: every effect not yet in the model is
 * then screened by a joint fit, the lowest error that gains wins.  Effects with per_run set
 * (the wind: each run's weather) get parameters per log, the others are shared.
 */
#include "wb.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int wb_in_list(const char *list, const char *name)
{
    size_t n = strlen(name);
    for (const char *s = list; s && *s;) {
        size_t k = strcspn(s, ",");
        if (k == n && !strncmp(s, name, n))
            return 1;
        s += k + (s[k] == ',');
    }
    return 0;
}

int wb_add_free(WbFree *fr, int n, const EffectInst *e, const char *pinned, int log)
{
    for (int i = 0; i < e->def->nparams && n < WB_MAX_FREE; i++) {
        const EffectParam *pp = &e->def->params[i];
        if (!pp->fit || pp->names || wb_in_list(pinned, pp->key))
            continue;
        memset(&fr[n], 0, sizeof fr[n]);
        ed_strlcpy(fr[n].effect, e->def->name, sizeof fr[n].effect);
        fr[n].k = i;
        fr[n].log = log;
        fr[n].value = NAN;
        n++;
    }
    return n;
}

static void list_add(char *list, size_t size, const char *name)
{
    if (!wb_in_list(list, name))
        snprintf(list + strlen(list), size - strlen(list), "%s%s", list[0] ? "," : "", name);
}

/* The joint fit of a step: effect add (NULL: none) enabled as given in every log's model fx
 * (unless there already), then every effect in fitted (and add) refitted: shared parameters,
 * per-run ones on each log where the log does not record them. */
static int cal_fit(Wb **wb, int nlog, const EffectSet *fx, const EffectInst *add, const char *fitted,
                   const int *log_wind, WbJointFit *jf, EdError *err)
{
    EffectSet m[WB_MAX_LOGS];
    for (int l = 0; l < nlog; l++) {
        m[l] = fx[l];
        if (add && !effects_get(&m[l], add->def->name))
            effects_enable(&m[l], add);
    }
    WbFree fr[WB_MAX_FREE];
    int nf = 0;
    for (const EffectDef *const *d = effect_registry; *d; d++) {
        const char *name = (*d)->name;
        if (!(add && add->def == *d) && !wb_in_list(fitted, name))
            continue;
        if ((*d)->per_run) {
            for (int l = 0; l < nlog; l++)
                if (!log_wind[l] && effects_get(&m[l], name))
                    nf = wb_add_free(fr, nf, effects_get(&m[l], name), "", l);
        } else if (effects_get(&m[0], name))
            nf = wb_add_free(fr, nf, effects_get(&m[0], name), "", -1);
    }
    return wb_fit_joint(wb, nlog, m, fr, nf, add ? add->def->name : NULL, "", jf, err);
}

/* The motion verdict over the logs (see the head of the file). */
static const char *cal_verdict(Wb **wb, int nlog, const EffectSet *fx, int *defective, unsigned *mim,
                               const char **small, EdError *err)
{
    double score[64] = {0}, score_small[64] = {0};
    *defective = 0;
    for (int e = 0; e < 32; e++)
        mim[e] = ~0u; /* what effect e mimics on every log (one log that separates them suffices) */
    for (int l = 0; l < nlog; l++) {
        wb[l]->opt.effects = fx[l];
        WbDiagnosis d;
        if (wb_diagnose(wb[l], &d, err) < 0)
            return NULL;
        *defective |= d.defective;
        for (int c = 0; c < d.ncand; c++) {
            int e = effect_index(d.cand[c].def);
            if (e >= 0 && e < 32)
                mim[e] &= d.cand[c].mimics;
        }
        for (int c = 0; c < d.ncand && !d.defective; c++) {
            const WbCandidate *cd = &d.cand[c];
            /* significant and physical, but under diagnose's share of the residual: on a long
             * log a tunnel or two is a small share of the windows, and yet the error it leaves */
            int sig = cd->testable && cd->physical && d.ntestable > 0 && cd->p < WB_FAMILY_ALPHA / d.ntestable;
            int e = effect_index(cd->def);
            double sc = cd->explained_pct * d.residual_rms_kN * d.residual_rms_kN * d.nwindows;
            if (e >= 0 && e < 64 && cd->selected)
                score[e] += sc;
            else if (e >= 0 && e < 64 && sig)
                score_small[e] += sc;
        }
        wb_diagnosis_free(&d);
    }
    for (int e = 0; e < 32; e++)
        if (mim[e] == ~0u)
            mim[e] = 0; /* not a candidate on any log */
    int best = -1, bs = -1;
    for (int e = 0; effect_registry[e] && e < 64; e++) {
        if (score[e] > 0 && (best < 0 || score[e] > score[best]))
            best = e;
        if (score_small[e] > 0 && (bs < 0 || score_small[e] > score_small[bs]))
            bs = e;
    }
    *small = bs < 0 ? NULL : effect_registry[bs]->name;
    return best < 0 ? "none" : effect_registry[best]->name;
}

/* The fuel side over the logs: 1 when a log's fuel model is beyond its floor; *start then the
 * fuel-side candidate (its probe at the fitted size of the first log) explaining the most of
 * the fuel residual summed over the logs, when it explains WB_FUEL_EXPLAINS of it (else
 * start->def NULL). */
static int cal_fuel(Wb **wb, int nlog, const EffectSet *fx, const char *hold, EffectInst *start)
{
    start->def = NULL;
    int off = 0;
    double before = 0, after[WB_MAX_CAND] = {0};
    WbFuelCand first[WB_MAX_CAND];
    int nfirst = 0;
    for (int l = 0; l < nlog; l++) {
        WbFuel f;
        if (wb_fuel_check(wb[l], &fx[l], &f) < 0)
            continue;
        off |= f.mismatch;
        WbFuelCand c[WB_MAX_CAND];
        int n = wb_fuel_candidates(wb[l], &fx[l], c, WB_MAX_CAND);
        if (n <= 0)
            continue;
        if (nfirst == 0) {
            memcpy(first, c, (size_t)n * sizeof *c);
            nfirst = n;
        }
        before += c[0].chi2_before;
        for (int q = 0; q < nfirst; q++)
            for (int k = 0; k < n; k++)
                if (c[k].def == first[q].def && c[k].probe == first[q].probe)
                    after[q] += c[k].physical ? c[k].chi2_after : c[k].chi2_before;
    }
    if (!off)
        return 0;
    int best = -1;
    for (int q = 0; q < nfirst; q++)
        if (first[q].physical && !wb_in_list(hold, first[q].def->name) && (best < 0 || after[q] < after[best]))
            best = q;
    if (best >= 0 && before > 0 && 100.0 * (1.0 - after[best] / before) >= WB_FUEL_EXPLAINS)
        *start = first[best].inst;
    return 1;
}

/* An effect the logs cannot tell from one not in the model: an equivalent model, not
 * necessarily the truth of either (a Davis change and a wind on a straight line). */
static void warn_mimics(WbJointFit *jf, const char *v, const unsigned *mim)
{
    int vi = effect_index(effect_find(v));
    unsigned other = vi >= 0 && vi < 32 ? mim[vi] : 0;
    for (int e = 0; effect_registry[e] && e < 32; e++)
        if (effects_get(&jf->fx[0], effect_registry[e]->name))
            other &= ~(1u << e);
    if (!other || jf->nwarn >= WB_MAX_FIT_WARN)
        return;
    char mn[160];
    effect_mask_names(other, mn, sizeof mn);
    WbFitWarning *w = &jf->warn[jf->nwarn++];
    w->kind = "unidentifiable";
    snprintf(w->message, sizeof w->message,
             "%.23s reproduces the signature of %.50s on these logs (R² ≥ %g): the fit may be that, not %.23s", v, mn,
             WB_MIMIC_R2, v);
}

/* The logs' noise floor (each log's, pooled by samples) and the target, WB_FLOOR_NEAR × it. */
static void cal_floor(Wb **wb, int nlog, WbCalibration *c)
{
    double fs = 0;
    int fn = 0;
    for (int l = 0; l < nlog; l++) {
        double f = wb_noise_floor_kmh(wb[l]->lg);
        if (isfinite(f))
            fs += f * f * wb[l]->lg->n, fn += wb[l]->lg->n;
    }
    c->floor_kmh = fn > 0 ? sqrt(fs / fn) : NAN;
    c->target_kmh = WB_FLOOR_NEAR * c->floor_kmh;
}

/* Before the first step: the model as given replayed on every log (each log's figures, and
 * pooled: c->before, c->after the same), the stop the step limit.  0, or -1 with err. */
static int cal_start(Wb **wb, int nlog, WbCalibration *c, EdError *err)
{
    WbFigures figs[WB_MAX_LOGS];
    for (int l = 0; l < nlog; l++) {
        WbRun run;
        if (wb_replay(wb[l], NULL, 0, &run, NULL, NULL, err) < 0)
            return -1;
        figs[l] = run.fig;
        c->after_log[l] = run.fig;
        wb_run_free(&run);
    }
    wb_figures_pool(figs, nlog, &c->before);
    c->after = c->before;
    c->stop = "the step limit";
    return 0;
}

/* What a step fits: the verdict (an effect name or "none"), how it was found, the fuel-side
 * candidate it starts from (def NULL: the motion verdict), what each effect mimics. */
typedef struct CalPick {
    const char *v, *how;
    EffectInst fuel_start;
    unsigned mim[32];
} CalPick;

/* The step's verdict: at the floor, the fuel side's; else diagnose's over the logs, a
 * significant but small one before every effect is screened.  1 chosen, 0 the loop stops
 * (c->stop says why: the floor reached, a fuel error nothing explains, a defective log),
 * -1 with err. */
static int cal_choose(Wb **wb, int nlog, WbCalibration *c, const char *hold, CalPick *k, EdError *err)
{
    memset(&k->fuel_start, 0, sizeof k->fuel_start);
    k->v = "none";
    k->how = "diagnose";
    int at_floor = c->after.speed_rmse_kmh <= c->target_kmh;
    if (at_floor) {
        if (!cal_fuel(wb, nlog, c->fx, hold, &k->fuel_start)) {
            c->stop = "the noise floor";
            return 0;
        }
        if (!k->fuel_start.def) {
            c->stop = "a fuel error nothing in the library explains (see `ecodrive diagnose`)";
            return 0;
        }
        k->v = k->fuel_start.def->name;
        k->how = "fuel";
        memset(k->mim, 0, sizeof k->mim);
        return 1;
    }
    int defective = 0;
    const char *small = NULL;
    k->v = cal_verdict(wb, nlog, c->fx, &defective, k->mim, &small, err);
    if (!k->v)
        return -1;
    if (defective) { /* a recorder's fault is not physics: no screening fit may absorb it */
        c->stop = "a defective log";
        return 0;
    }
    if (!strcmp(k->v, "none") && small && !wb_in_list(hold, small)) {
        k->v = small; /* significant but small: fitted before every effect is screened */
        k->how = "small";
    }
    return 1;
}

/* The verdict fitted jointly into jf (from its fuel-side start, else its defaults): 1 fitted,
 * 0 not (none, or held), -1 with err. */
static int cal_fit_verdict(Wb **wb, int nlog, const WbCalibration *c, const char *hold, const int *log_wind,
                           const CalPick *k, WbJointFit *jf, EdError *err)
{
    if (!strcmp(k->v, "none") || wb_in_list(hold, k->v))
        return 0;
    EffectInst e;
    char why[256];
    if (k->fuel_start.def)
        e = k->fuel_start;
    else
        effect_parse(k->v, "", &e, why, sizeof why);
    return cal_fit(wb, nlog, c->fx, &e, c->fitted, log_wind, jf, err) < 0 ? -1 : 1;
}

/* A fitted verdict v that gains nothing: said in c->rej with its error and warnings. */
static void cal_reject(WbCalibration *c, const char *v, const WbJointFit *jf)
{
    if (c->nrej >= WB_CAL_MAX_STEPS * 2)
        return;
    WbCalRejected *r = &c->rej[c->nrej++];
    ed_strlcpy(r->verdict, v, sizeof r->verdict);
    r->rmse_kmh = jf->after.speed_rmse_kmh;
    r->nwarn = jf->nwarn;
    memcpy(r->warn, jf->warn, sizeof r->warn);
}

/* No candidate qualifies (or it gains nothing) far above the floor: every effect not yet in
 * the model nor held screened by a joint fit (in t); the lowest error that gains, none of its
 * own parameters at a bound, copied to jf with *pick its name (NULL: none gains).  0, or -1
 * with err. */
static int cal_screen(Wb **wb, int nlog, const WbCalibration *c, const char *hold, const int *log_wind,
                      WbJointFit *jf, WbJointFit *t, const char **pick, EdError *err)
{
    double best = WB_NO_GAIN * c->after.speed_rmse_kmh;
    *pick = NULL;
    for (const EffectDef *const *d = effect_registry; *d; d++) {
        if (effects_get(&c->fx[0], (*d)->name) || wb_in_list(hold, (*d)->name))
            continue;
        EffectInst e;
        char why[256];
        effect_parse((*d)->name, "", &e, why, sizeof why);
        if (cal_fit(wb, nlog, c->fx, &e, c->fitted, log_wind, t, err) < 0)
            return -1;
        int atb = 0;
        for (int j = 0; j < t->nfree; j++)
            atb |= t->fr[j].at_bound && !strcmp(t->fr[j].effect, (*d)->name);
        if (!atb && t->after.speed_rmse_kmh < best)
            best = t->after.speed_rmse_kmh, *pick = (*d)->name, *jf = *t;
    }
    return 0;
}

/* Accept the step: jf's models become the logs', v joins the refitted effects, the first
 * warning of a step the reason to refuse the calibration; the step recorded in c->step. */
static void cal_accept(WbCalibration *c, int nlog, const WbJointFit *jf, const char *v, const char *how)
{
    for (int l = 0; l < nlog; l++) {
        c->fx[l] = jf->fx[l];
        c->after_log[l] = jf->after_log[l];
    }
    list_add(c->fitted, sizeof c->fitted, v);
    c->after = jf->after;
    if (jf->nwarn && !c->refuse[0])
        snprintf(c->refuse, sizeof c->refuse, "step %d (%s): %s: %s", c->nsteps + 1, v, jf->warn[0].kind,
                 jf->warn[0].message);
    WbCalStep *s = &c->step[c->nsteps++];
    ed_strlcpy(s->verdict, v, sizeof s->verdict);
    ed_strlcpy(s->how, how, sizeof s->how);
    ed_strlcpy(s->fitted, c->fitted, sizeof s->fitted);
    s->after = c->after;
    s->nwarn = jf->nwarn;
    memcpy(s->warn, jf->warn, sizeof s->warn);
    memcpy(s->fx, c->fx, (size_t)nlog * sizeof c->fx[0]);
}

/* One step of the loop: the verdict chosen and fitted (screened when it gains nothing),
 * accepted.  1 taken, 0 the loop stops (c->stop says why), -1 with err.  jf, t: scratch. */
static int cal_step(Wb **wb, int nlog, const char *hold, const int *log_wind, WbCalibration *c, WbJointFit *jf,
                    WbJointFit *t, EdError *err)
{
    CalPick k;
    int rc = cal_choose(wb, nlog, c, hold, &k, err);
    if (rc <= 0)
        return rc;
    int have = cal_fit_verdict(wb, nlog, c, hold, log_wind, &k, jf, err);
    if (have < 0)
        return -1;
    int bad = have && !wb_figures_gain(&jf->after, &c->after);
    if (bad) /* say what it was and why not */
        cal_reject(c, k.v, jf);
    if (!have || bad) {
        const char *pick;
        if (cal_screen(wb, nlog, c, hold, log_wind, jf, t, &pick, err) < 0)
            return -1;
        if (!pick) {
            c->stop = "no effect that lowers the error";
            return 0;
        }
        k.v = pick;
        k.how = "screen";
    }
    warn_mimics(jf, k.v, k.mim);
    cal_accept(c, nlog, jf, k.v, k.how);
    return 1;
}

/* The calibrated stock: the shared effects refitted (not the logs' own wind or mass); refused
 * when a size is implausible, unless a step refused it already. */
static void cal_out(const Wb *wb0, WbCalibration *c)
{
    for (int q = 0; q < c->fx[0].n; q++)
        if (wb_in_list(c->fitted, c->fx[0].e[q].def->name) && !c->fx[0].e[q].def->per_run)
            effects_enable(&c->out, &c->fx[0].e[q]);
    if (!c->refuse[0])
        wb_implausible(wb0, &c->out, c->refuse, sizeof c->refuse);
}

int wb_calibrate(Wb **wb, int nlog, const char *hold, const char *fitted0, const int *log_wind, WbCalibration *c,
                 EdError *err)
{
    memset(c, 0, sizeof *c);
    WbJointFit *jf = malloc(sizeof *jf), *t = malloc(sizeof *t);
    if (!jf || !t) {
        free(jf);
        free(t);
        return ed_fail(err, wb[0]->lg->path, 0, "out of memory");
    }
    for (int l = 0; l < nlog; l++)
        c->fx[l] = wb[l]->opt.effects;
    ed_strlcpy(c->fitted, fitted0 ? fitted0 : "", sizeof c->fitted);
    cal_floor(wb, nlog, c);
    int rc = cal_start(wb, nlog, c, err), more = rc == 0;
    while (more > 0 && c->nsteps < WB_CAL_MAX_STEPS)
        more = cal_step(wb, nlog, hold, log_wind, c, jf, t, err);
    if (more < 0)
        rc = -1;
    if (rc == 0)
        cal_out(wb[0], c);
    for (int l = 0; l < nlog; l++)
        wb[l]->opt.effects = c->fx[l]; /* each log's model as calibrated */
    free(jf);
    free(t);
    return rc;
}
