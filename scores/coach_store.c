/* coach_store.c — a driver's runs from the store, coached in parallel.  See coach_store.h. */
#include "coach_store.h"

#include "run_content.h"

#include "hash.h"
#include "isodate.h"

#include "../src/setup.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* A line and stock the runs were made on, loaded once, with its reference plan. */
typedef struct CoachGroup {
    char      line_id[STORE_NAME_MAX], stock_id[STORE_NAME_MAX];
    char      line_hash[17], stock_hash[17];
    RunSetup  rs;
    int       loaded;  /* 1: rs loaded, plan ready */
    char      why[400];
    DrivePt  *plan;
    int       nplan;
    double    plan_fuel_l;
} CoachGroup;

typedef struct CoachJob {
    int      run;   /* index into the report's runs */
    int      group;
    DrivePt *pts;
    int      npts;
    double   fuel_l;
    DrivePt *shown; /* what the cab's advisory showed (shown_points), NULL: judged against the plan */
    int      nshown;
} CoachJob;

/* What a cab run's advisory showed (the record's advice, store.h), as points: the km, the band's
 * middle as the speed and the control it asked as the notch (time 0, fuel NAN: not read), the
 * records without advice left out.  *out malloc'd; returns the count (0 none), -1 out of memory. */
static int shown_points(const RunRecord *r, DrivePt **out)
{
    *out = NULL;
    size_t n = r->advice ? r->advice_len / STORE_ADVICE_REC : 0;
    if (n == 0)
        return 0;
    DrivePt *p = malloc(sizeof *p * n);
    if (!p)
        return -1;
    int m = 0;
    for (size_t i = 0; i < n; i++) {
        double km, target, notch;
        int kind;
        trace_codec_advice_get(r->advice, r->advice_len, i, &km, &target, &notch, &kind);
        if (kind != 0 && isfinite(target))
            p[m++] = (DrivePt){km, 0, target, notch, NAN};
    }
    if (m < 2) {
        free(p);
        return 0;
    }
    *out = p;
    return m;
}

typedef struct CoachWork {
    CoachGroup *groups;
    int         ngroups;
    CoachJob   *jobs;
    int         njobs;
    CoachRun   *runs;
    int         next;
    pthread_mutex_t mu;
} CoachWork;

static int group_load(Store *st, CoachGroup *g)
{
    EdError err;
    if (run_content_load(&g->rs, g->line_id, g->stock_id, &err) != ED_GO_ON) {
        snprintf(g->why, sizeof g->why, "line %.60s or stock %.60s cannot be loaded (%.100s)", g->line_id, g->stock_id,
                 err.msg);
        return -1;
    }
    g->loaded = 1;
    char now[17];
    int changed = run_content_changed(&g->rs.line, &g->rs.stock, g->line_hash, g->stock_hash, now);
    if (changed != RUN_CONTENT_SAME) {
        snprintf(g->why, sizeof g->why, "%s %.60s has changed since the run", changed == RUN_CONTENT_LINE ? "line" : "stock",
                 changed == RUN_CONTENT_LINE ? g->line_id : g->stock_id);
        return -1;
    }
    OptimizeReport rep;
    int keeps;
    char fault[160];
    if (report_reference_plan(st, &g->rs.line, &g->rs.stock, &g->rs.opt, &rep, &keeps, fault, sizeof fault, &err) < 0) {
        snprintf(g->why, sizeof g->why, "no reference plan: %.160s", err.msg);
        return -1;
    }
    g->plan_fuel_l = rep.fuel_l;
    g->nplan = debrief_from_plan(&rep, &g->plan);
    optimize_report_free(&rep);
    if (g->nplan < 2) {
        snprintf(g->why, sizeof g->why, "no reference plan");
        return -1;
    }
    g->why[0] = '\0';
    return 0;
}

static void group_free(CoachGroup *g)
{
    if (g->loaded)
        setup_free(&g->rs);
    free(g->plan);
}

/* A worker: takes the next job, coaches it on its own simulation of the job's line. */
static void *coach_worker(void *arg)
{
    CoachWork *w = arg;
    Sim *sims = calloc((size_t)w->ngroups, sizeof *sims);
    char *have = calloc((size_t)w->ngroups, 1);
    for (;;) {
        pthread_mutex_lock(&w->mu);
        int j = w->next < w->njobs ? w->next++ : -1;
        pthread_mutex_unlock(&w->mu);
        if (j < 0)
            break;
        CoachJob *job = &w->jobs[j];
        CoachRun *run = &w->runs[job->run];
        CoachGroup *g = &w->groups[job->group];
        if (!sims || !have) {
            snprintf(run->why, sizeof run->why, "out of memory");
            continue;
        }
        if (!have[job->group]) {
            EdError err;
            if (sim_init(&sims[job->group], &g->rs.line, &g->rs.stock, &g->rs.opt, &err) < 0) {
                snprintf(run->why, sizeof run->why, "%.190s", err.msg);
                continue;
            }
            have[job->group] = 1;
        }
        if (coach_run(&sims[job->group], job->pts, job->npts, job->fuel_l, g->plan, g->nplan, g->plan_fuel_l, &run->c,
                      run->why, sizeof run->why) == 0) {
            run->ok = 1;
            /* against what the cab's advisory showed when the run kept it, else the plan */
            run->adh_shown = job->shown != NULL;
            if (run->cab)
                coach_adherence(&sims[job->group], job->pts, job->npts, job->shown ? job->shown : g->plan,
                                job->shown ? job->nshown : g->nplan, &run->adh);
        }
    }
    for (int i = 0; i < w->ngroups && have; i++)
        if (have[i])
            sim_free(&sims[i]);
    free(sims);
    free(have);
    return NULL;
}

static int cmp_habit(const void *a, const void *b)
{
    const CoachHabit *x = a, *y = b;
    if (x->litres_per_run != y->litres_per_run)
        return x->litres_per_run > y->litres_per_run ? -1 : 1;
    return (int)x->kind - (int)y->kind;
}

/* Median of v[n] (reordered) and the spread over √n. */
static double median_spread(double *v, int n, double *se)
{
    double sd, med = habits_median_sd(v, n, &sd);
    *se = isfinite(sd) ? sd / sqrt((double)n) : NAN;
    return med;
}

/* The totals over the coached runs: the gap to the plan, what the priced habits explain and
 * the habits replaced together, each a run. */
static void aggregate_totals(CoachReport *r)
{
    int n = r->nruns;
    r->ncoached = 0;
    r->gap_l_per_run = r->explained_l_per_run = 0;
    double together = 0;
    int ntogether = 0;
    for (int i = 0; i < n; i++)
        if (r->runs[i].ok) {
            r->ncoached++;
            r->gap_l_per_run += r->runs[i].c.gap_l;
            r->explained_l_per_run += r->runs[i].c.explained_l;
            if (isfinite(r->runs[i].c.together_l)) {
                together += r->runs[i].c.together_l;
                ntogether++;
            }
        }
    r->together_l_per_run = ntogether ? together / ntogether : NAN;
    if (r->ncoached) {
        r->gap_l_per_run /= r->ncoached;
        r->explained_l_per_run /= r->ncoached;
    } else
        r->gap_l_per_run = r->explained_l_per_run = NAN;
}

/* Habit k's trend (litres a week) within each leaderboard group (a group first met at run g),
 * weighted by runs; dates[] and v[] scratch of r->nruns. */
static double habit_trend(const CoachReport *r, int k, const char **dates, double *v)
{
    int n = r->nruns;
    double slope_sum = 0;
    int weight = 0;
    for (int g = 0; g < n && dates && v; g++) {
        if (!r->runs[g].ok)
            continue;
        int first = 1;
        for (int i = 0; i < g && first; i++)
            first = !(r->runs[i].ok && strcmp(r->runs[i].group, r->runs[g].group) == 0);
        if (!first)
            continue;
        int m = 0;
        for (int i = g; i < n; i++) {
            if (!r->runs[i].ok || strcmp(r->runs[i].group, r->runs[g].group) != 0)
                continue;
            const HabitPrice *p = &r->runs[i].c.price[k];
            dates[m] = r->runs[i].date;
            v[m++] = p->present && isfinite(p->litres) ? p->litres : 0;
        }
        ReportTrend t;
        report_trend(dates, v, m, &t);
        if (t.status == TREND_OK) {
            slope_sum += t.points_per_week * t.runs;
            weight += t.runs;
        }
    }
    return weight ? slope_sum / weight : NAN;
}

/* The habits over the coached runs, each a run, with their trends, ranked (cmp_habit). */
static void aggregate_habits(CoachReport *r, const char **dates, double *v)
{
    int n = r->nruns;
    for (int k = 0; k < HABIT_COUNT; k++) {
        CoachHabit *h = &r->habits[k];
        memset(h, 0, sizeof *h);
        h->kind = (HabitKind)k;
        for (int i = 0; i < n; i++) {
            if (!r->runs[i].ok)
                continue;
            const HabitPrice *p = &r->runs[i].c.price[k];
            h->litres_per_run += p->present && isfinite(p->litres) ? p->litres : 0;
            h->seconds_per_run += p->present && isfinite(p->seconds) ? p->seconds : 0;
            h->runs += p->present;
        }
        if (r->ncoached) {
            h->litres_per_run /= r->ncoached;
            h->seconds_per_run /= r->ncoached;
        }
        h->trend_per_week = habit_trend(r, k, dates, v);
    }
    qsort(r->habits, HABIT_COUNT, sizeof r->habits[0], cmp_habit);
}

/* The driver model: the kind most runs were fitted with, the median of their parameters with
 * the spread; v, v2, v3 scratch of r->nruns. */
static void aggregate_model(CoachReport *r, double *v, double *v2, double *v3)
{
    int n = r->nruns;
    int ncoast = 0, nflat = 0;
    for (int i = 0; i < n; i++)
        if (r->runs[i].ok && r->runs[i].c.fit_ok)
            *(r->runs[i].c.fit.p.kind == DRIVER_COAST ? &ncoast : &nflat) += 1;
    DriverKind kind = ncoast >= nflat ? DRIVER_COAST : DRIVER_FLATOUT;
    driver_defaults(&r->model, kind);
    int m = 0;
    double rmse = 0;
    for (int i = 0; i < n && v && v2 && v3; i++) {
        const RunCoach *c = &r->runs[i].c;
        if (!r->runs[i].ok || !c->fit_ok || c->fit.p.kind != kind)
            continue;
        v[m] = c->fit.p.f;
        v2[m] = c->fit.p.c;
        v3[m] = c->fit.p.decel_ms2;
        rmse += c->fit.rmse_kmh;
        m++;
    }
    r->model_runs = m;
    r->model_rmse_kmh = m ? rmse / m : NAN;
    r->vt_se = r->c_se = r->d_se = NAN;
    if (m) {
        r->model.f = median_spread(v, m, &r->vt_se);
        r->model.c = median_spread(v2, m, &r->c_se);
        r->model.decel_ms2 = median_spread(v3, m, &r->d_se);
        if (kind == DRIVER_FLATOUT)
            r->vt_se = r->c_se = NAN;
    }
}

/* Adherence of the cab runs: the mean of each figure over the runs that have it. */
static void aggregate_adherence(CoachReport *r)
{
    int n = r->nruns;
    Adherence *A = &r->adh;
    memset(A, 0, sizeof *A);
    double sum[3 + CUE_COUNT] = {0};
    int cnt[3 + CUE_COUNT] = {0};
    r->cab_runs = 0;
    for (int i = 0; i < n; i++) {
        const CoachRun *cr = &r->runs[i];
        if (!cr->ok || !cr->cab)
            continue;
        r->cab_runs++;
        r->cab_runs_shown += cr->adh_shown;
        double x[3 + CUE_COUNT] = {cr->adh.in_band_share, cr->adh.litres_off_band, cr->adh.seconds_off_band};
        for (int k = 0; k < CUE_COUNT; k++) {
            x[3 + k] = cr->adh.response_s[k];
            A->cues[k] += cr->adh.cues[k];
            A->cues_missed[k] += cr->adh.cues_missed[k];
        }
        A->off_band_km += cr->adh.off_band_km;
        for (int k = 0; k < 3 + CUE_COUNT; k++)
            if (isfinite(x[k])) {
                sum[k] += x[k];
                cnt[k]++;
            }
    }
    double mean[3 + CUE_COUNT];
    for (int k = 0; k < 3 + CUE_COUNT; k++)
        mean[k] = cnt[k] ? sum[k] / cnt[k] : NAN;
    A->in_band_share = mean[0];
    A->litres_off_band = mean[1];
    A->seconds_off_band = mean[2];
    for (int k = 0; k < CUE_COUNT; k++)
        A->response_s[k] = mean[3 + k];
    if (r->cab_runs)
        A->off_band_km /= r->cab_runs;
}

/* The driver over the coached runs, in phases: the totals, the habits ranked with their
 * trends, the driver model, the cab runs' adherence. */
static void coach_aggregate(CoachReport *r)
{
    int n = r->nruns;
    const char **dates = malloc(sizeof *dates * (size_t)(n > 0 ? n : 1));
    double *v = malloc(sizeof *v * (size_t)(n > 0 ? n : 1));
    double *v2 = malloc(sizeof *v2 * (size_t)(n > 0 ? n : 1));
    double *v3 = malloc(sizeof *v3 * (size_t)(n > 0 ? n : 1));
    aggregate_totals(r);
    aggregate_habits(r, dates, v);
    aggregate_model(r, v, v2, v3);
    free(dates);
    free(v);
    free(v2);
    free(v3);
    aggregate_adherence(r);
}

static int find_group(CoachGroup **gs, int *ng, const RunRecord *r)
{
    for (int i = 0; i < *ng; i++)
        if (strcmp((*gs)[i].line_id, r->line_id) == 0 && strcmp((*gs)[i].stock_id, r->stock_id) == 0 &&
            strcmp((*gs)[i].line_hash, r->line_hash) == 0 && strcmp((*gs)[i].stock_hash, r->stock_hash) == 0)
            return i;
    CoachGroup *q = realloc(*gs, sizeof *q * (size_t)(*ng + 1));
    if (!q)
        return -1;
    *gs = q;
    CoachGroup *g = &q[*ng];
    memset(g, 0, sizeof *g);
    snprintf(g->line_id, sizeof g->line_id, "%s", r->line_id);
    snprintf(g->stock_id, sizeof g->stock_id, "%s", r->stock_id);
    snprintf(g->line_hash, sizeof g->line_hash, "%s", r->line_hash);
    snprintf(g->stock_hash, sizeof g->stock_hash, "%s", r->stock_hash);
    g->why[0] = '?'; /* not loaded yet */
    return (*ng)++;
}

int coach_store_driver(Store *st, const CoachQuery *q, CoachReport *out, EdError *err)
{
    memset(out, 0, sizeof *out);
    StoreFilter f = {q->driver, NULL, NULL, 0, 0, NULL};
    StoreDates d = {q->since, NULL};
    RunRecord *list = NULL;
    int nlist = 0;
    if (store_list_runs_dated(st, &f, &d, &list, &nlist, err) < 0)
        return -1;
    out->runs = calloc((size_t)(nlist > 0 ? nlist : 1), sizeof *out->runs);
    CoachJob *jobs = calloc((size_t)(nlist > 0 ? nlist : 1), sizeof *jobs);
    CoachGroup *groups = NULL;
    int ngroups = 0, njobs = 0, rc = 0;
    if (!out->runs || !jobs) {
        ed_fail(err, NULL, 0, "out of memory");
        rc = -1;
        goto done;
    }
    for (int i = 0; i < nlist; i++) {
        const RunRecord *l = &list[i];
        if (l->status != RUN_FINISHED || (q->line_id && strcmp(l->line_id, q->line_id) != 0))
            continue;
        CoachRun *cr = &out->runs[out->nruns];
        snprintf(cr->id, sizeof cr->id, "%s", l->id);
        snprintf(cr->line_id, sizeof cr->line_id, "%s", l->line_id);
        snprintf(cr->date, sizeof cr->date, "%s", l->date);
        cr->date_s = iso_utc_s(l->date);
        cr->cab = l->mode == MODE_CAB;
        char oh[17];
        hash_options(l->options, oh);
        snprintf(cr->group, sizeof cr->group, "%.16s/%.16s/%.16s/%.16s", l->line_hash, l->stock_hash, oh,
                 l->parts.policy_hash);
        int ri = out->nruns++;
        RunRecord full;
        int got = store_get_run(st, l->id, &full, err);
        if (got < 0) {
            rc = -1;
            goto done;
        }
        if (got == 0) {
            snprintf(cr->why, sizeof cr->why, "no longer in the store");
            continue;
        }
        int gi = find_group(&groups, &ngroups, &full);
        if (gi < 0) {
            record_free(&full);
            ed_fail(err, NULL, 0, "out of memory");
            rc = -1;
            goto done;
        }
        CoachGroup *g = &groups[gi];
        if (g->why[0] == '?')
            group_load(st, g);
        if (g->why[0]) {
            snprintf(cr->why, sizeof cr->why, "%.199s", g->why);
            record_free(&full);
            continue;
        }
        DrivePt *pts = NULL;
        int np = report_run_points(&full, &g->rs.stock, &pts);
        if (np < 2) {
            snprintf(cr->why, sizeof cr->why, "%s", np < 0 ? "out of memory" : "no stored trace");
            free(pts);
            record_free(&full);
            continue;
        }
        DrivePt *shown = NULL;
        int nshown = cr->cab ? shown_points(&full, &shown) : 0;
        if (nshown < 0) {
            free(pts);
            record_free(&full);
            ed_fail(err, NULL, 0, "out of memory");
            rc = -1;
            goto done;
        }
        jobs[njobs++] = (CoachJob){ri, gi, pts, np, full.fuel_l, shown, nshown};
        record_free(&full);
    }
    /* the coaching, in parallel */
    CoachWork w = {groups, ngroups, jobs, njobs, out->runs, 0, PTHREAD_MUTEX_INITIALIZER};
    long nt = q->jobs > 0 ? q->jobs : sysconf(_SC_NPROCESSORS_ONLN);
    if (nt < 1)
        nt = 1;
    if (nt > njobs)
        nt = njobs;
    if (nt > 64)
        nt = 64;
    pthread_t th[64];
    int started = 0;
    for (int i = 0; i < nt - 1; i++)
        if (pthread_create(&th[started], NULL, coach_worker, &w) == 0)
            started++;
    if (njobs)
        coach_worker(&w);
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    pthread_mutex_destroy(&w.mu);
    coach_aggregate(out);
done:
    for (int i = 0; i < njobs; i++) {
        free(jobs[i].pts);
        free(jobs[i].shown);
    }
    free(jobs);
    for (int i = 0; i < ngroups; i++)
        group_free(&groups[i]);
    free(groups);
    record_free_all(list, nlist);
    if (rc < 0)
        coach_report_free(out);
    return rc;
}

void coach_report_free(CoachReport *r)
{
    if (!r)
        return;
    free(r->runs);
    memset(r, 0, sizeof *r);
}
