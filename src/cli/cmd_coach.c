/* ecodrive coach — a driver's habits from their own runs, what each costs, and how they
 * change over time (issue 29; docs/coach.md). */
#include "scores_open.h"
#include "commands.h"
#include "../jsonutil.h"
#include "../mlog.h"
#include "../setup.h"
#include "../../scores/classes.h"
#include "../../scores/coach_store.h"
#include "../../scores/isodate.h"
#include "../../scores/store.h"
#include "../../ui/coach_plot.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char coach_help[] =
    "usage: ecodrive coach DRIVER [--line L] [--since T] [--db F] [--json] [--plot F] [--as-driver-model]\n"
    "       ecodrive coach --log LOG --line L [--stock S] [--json]\n"
    "\n"
    "The driver's finished runs in the score store, each against the reference plan it was\n"
    "judged by: the habits measured from the run's trace (cruise share of the limit, where\n"
    "coasting and braking start against the plan, braking rate, notch use, time over the\n"
    "limit, idling beyond the dwell, arrival margin), the 004 driver model fitted to it, and\n"
    "the price of each habit in litres and seconds, found by re-simulating the run with that\n"
    "one habit replaced by the plan's.  Then the habits ranked by litres per run, each one's\n"
    "trend per week, and the one thing to change first.  See docs/coach.md.\n"
    "\n"
    "  --line L            only the runs on line L (its id)\n"
    "  --since T           only runs from T on (2026-03-01, 2026-03-01T08:30, …)\n"
    "  --db F              score store (default $ECODRIVE_DB, else ~/.local/share/ecodrive/scores.db)\n"
    "  --json              one JSON object on stdout (docs/formats.md, \"coach\")\n"
    "  --plot F            the top habits over time, PNG, SVG or PDF by F's extension\n"
    "  --as-driver-model   print the fitted virtual driver as `run` options\n"
    "  --jobs N            threads for the re-simulation (default: the machine's cores)\n"
    "  --class C           every driver of class C (scores class add), then the class's most\n"
    "                      common costly habit (the habit first for most of its drivers)\n"
    "  --log LOG           no store: the 004 driver model fitted to a measured run (time_s,km,\n"
    "                      speed_kmh,notch) on line L with stock S (default 592), printed as\n"
    "                      `run` options with its uncertainty and the replay's RMSE\n";

typedef struct CoachArgs {
    const char *line, *since_arg, *db, *plot, *class_arg, *jobs_arg, *log, *stock;
    int         json, as_model;
} CoachArgs;

static const SetupOpt coach_opts[] = {
    {"line", 1, offsetof(CoachArgs, line), NULL},
    {"since", 1, offsetof(CoachArgs, since_arg), NULL},
    {"db", 1, offsetof(CoachArgs, db), NULL},
    {"json", 0, offsetof(CoachArgs, json), NULL},
    {"plot", 1, offsetof(CoachArgs, plot), NULL},
    {"as-driver-model", 0, offsetof(CoachArgs, as_model), NULL},
    {"jobs", 1, offsetof(CoachArgs, jobs_arg), NULL},
    {"class", 1, offsetof(CoachArgs, class_arg), NULL},
    {"log", 1, offsetof(CoachArgs, log), NULL},
    {"stock", 1, offsetof(CoachArgs, stock), NULL},
};

static const char *model_name(DriverKind k) { return k == DRIVER_COAST ? "coast" : "flatout"; }

static void print_model_args(const CoachReport *r)
{
    if (r->model.kind == DRIVER_COAST)
        printf("--driver-model coast --vt %.3f --coast-below %.3f --brake-rate %.3f\n", r->model.f, r->model.c,
               r->model.decel_ms2);
    else
        printf("--driver-model flatout --brake-rate %.3f\n", r->model.decel_ms2);
}

static cJSON *json_model(const DriverParams *p, double rmse, double vt_se, double c_se, double d_se)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return NULL;
    cJSON_AddStringToObject(o, "model", model_name(p->kind));
    ed_json_num(o, "vt", p->kind == DRIVER_COAST ? p->f : NAN, 0);
    ed_json_num(o, "coast_below", p->kind == DRIVER_COAST ? p->c : NAN, 0);
    ed_json_num(o, "brake_rate_ms2", p->decel_ms2, 0);
    ed_json_num(o, "rmse_kmh", rmse, 0);
    cJSON *u = cJSON_AddObjectToObject(o, "uncertainty");
    if (u) {
        ed_json_num(u, "vt", vt_se, 0);
        ed_json_num(u, "coast_below", c_se, 0);
        ed_json_num(u, "brake_rate_ms2", d_se, 0);
    }
    return o;
}

/* a run's habits in coach --json, in the order written */
#define HF(key, kind, m) ED_JSON_FIELD(RunHabits, key, kind, m)
static const EdJsonField habit_fields[] = {
    HF("vt_share", ED_JSON_NUM, vt_share),           HF("coast_below", ED_JSON_NUM, coast_below),
    HF("brake_rate_ms2", ED_JSON_NUM, brake_rate_ms2), HF("coast_offset_m", ED_JSON_NUM, coast_offset_m),
    HF("no_coast_sections", ED_JSON_INT, n_no_coast), HF("brake_offset_m", ED_JSON_NUM, brake_offset_m),
    HF("share_notch6", ED_JSON_NUM, share_full),     HF("share_part", ED_JSON_NUM, share_part),
    HF("share_coast", ED_JSON_NUM, share_coast),     HF("share_brake", ED_JSON_NUM, share_brake),
    HF("over_limit_s", ED_JSON_NUM, over_limit_s),   HF("idle_extra_s", ED_JSON_NUM, idle_extra_s),
    HF("arrival_margin_s", ED_JSON_NUM, arrival_margin_s),
};
#undef HF

static cJSON *json_run_habits(const RunHabits *h)
{
    cJSON *o = cJSON_CreateObject();
    if (o)
        ed_json_put_fields(o, h, habit_fields, ED_JSON_NFIELDS(habit_fields), 1, 0);
    return o;
}

static cJSON *json_adherence(const Adherence *a)
{
    static const char *cue[CUE_COUNT] = {"coast", "brake", "power"};
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return NULL;
    ed_json_num(o, "in_band_share", a->in_band_share, 0);
    ed_json_num(o, "litres_off_band", a->litres_off_band, 0);
    ed_json_num(o, "seconds_off_band", a->seconds_off_band, 0);
    ed_json_num(o, "off_band_km", a->off_band_km, 0);
    cJSON *rs = cJSON_AddObjectToObject(o, "response");
    for (int k = 0; k < CUE_COUNT && rs; k++) {
        cJSON *x = cJSON_AddObjectToObject(rs, cue[k]);
        if (!x)
            break;
        ed_json_num(x, "seconds", a->response_s[k], 0);
        cJSON_AddNumberToObject(x, "cues", a->cues[k]);
        cJSON_AddNumberToObject(x, "missed", a->cues_missed[k]);
    }
    return o;
}

static void print_json(const char *driver, const CoachReport *r)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return;
    cJSON_AddStringToObject(o, "driver", driver);
    cJSON_AddNumberToObject(o, "runs", r->ncoached);
    cJSON_AddItemToObject(o, "driver_model",
                          r->model_runs ? json_model(&r->model, r->model_rmse_kmh, r->vt_se, r->c_se, r->d_se)
                                        : cJSON_CreateNull());
    cJSON *hs = cJSON_AddArrayToObject(o, "habits");
    for (int k = 0; k < HABIT_COUNT && hs; k++) {
        const CoachHabit *h = &r->habits[k];
        if (h->runs == 0)
            continue;
        cJSON *x = cJSON_CreateObject();
        if (!x)
            break;
        cJSON_AddStringToObject(x, "habit", coach_habit_key(h->kind));
        ed_json_num(x, "litres_per_run", h->litres_per_run, 0);
        ed_json_num(x, "seconds_per_run", h->seconds_per_run, 0);
        cJSON_AddNumberToObject(x, "runs", h->runs);
        ed_json_num(x, "trend_per_week", h->trend_per_week, 0);
        cJSON_AddItemToArray(hs, x);
    }
    ed_json_num(o, "gap_l_per_run", r->gap_l_per_run, 0);
    ed_json_num(o, "explained_l_per_run", r->explained_l_per_run, 0);
    ed_json_num(o, "together_l_per_run", r->together_l_per_run, 0);
    cJSON_AddNumberToObject(o, "cab_runs", r->cab_runs);
    cJSON_AddNumberToObject(o, "cab_runs_shown", r->cab_runs_shown);
    cJSON_AddItemToObject(o, "adherence", r->cab_runs ? json_adherence(&r->adh) : cJSON_CreateNull());
    cJSON *pr = cJSON_AddArrayToObject(o, "per_run");
    for (int i = 0; i < r->nruns && pr; i++) {
        const CoachRun *cr = &r->runs[i];
        cJSON *x = cJSON_CreateObject();
        if (!x)
            break;
        cJSON_AddStringToObject(x, "run", cr->id);
        cJSON_AddStringToObject(x, "line", cr->line_id);
        cJSON_AddStringToObject(x, "date", cr->date);
        if (!cr->ok) {
            cJSON_AddStringToObject(x, "error", cr->why);
            cJSON_AddItemToArray(pr, x);
            continue;
        }
        const RunCoach *c = &cr->c;
        cJSON_AddItemToObject(x, "driver_model",
                              c->fit_ok ? json_model(&c->fit.p, c->fit.rmse_kmh, c->fit.vt_se, c->fit.c_se, c->fit.d_se)
                                        : cJSON_CreateNull());
        ed_json_num(x, "fuel_l", c->fuel_l, 0);
        ed_json_num(x, "plan_fuel_l", c->plan_fuel_l, 0);
        ed_json_num(x, "gap_l", c->gap_l, 0);
        ed_json_num(x, "explained_l", c->explained_l, 0);
        ed_json_num(x, "together_l", c->together_l, 0);
        ed_json_num(x, "interaction_l", c->interaction_l, 0);
        ed_json_num(x, "replay_fuel_l", c->replay_fuel_l, 0);
        cJSON_AddItemToObject(x, "measured", json_run_habits(&c->h));
        cJSON *ad = cr->cab ? json_adherence(&cr->adh) : cJSON_CreateNull();
        if (cr->cab && ad)
            cJSON_AddStringToObject(ad, "against", cr->adh_shown ? "shown" : "plan");
        cJSON_AddItemToObject(x, "adherence", ad);
        cJSON *rh = cJSON_AddArrayToObject(x, "habits");
        for (int k = 0; k < HABIT_COUNT && rh; k++) {
            const HabitPrice *p = &c->price[k];
            if (!p->present)
                continue;
            cJSON *y = cJSON_CreateObject();
            if (!y)
                break;
            cJSON_AddStringToObject(y, "habit", coach_habit_key((HabitKind)k));
            ed_json_num(y, "litres", p->litres, 0);
            ed_json_num(y, "seconds", p->seconds, 0);
            cJSON_AddNumberToObject(y, "sections", p->sections);
            cJSON_AddItemToArray(rh, y);
        }
        cJSON_AddItemToArray(pr, x);
    }
    ed_json_print(o);
}

static void fmt_or_dash(char *buf, size_t n, const char *fmt, double v)
{
    if (isfinite(v))
        snprintf(buf, n, fmt, v);
    else
        snprintf(buf, n, "—");
}

static void print_text(const char *driver, const CoachReport *r)
{
    printf("driver         %s\n", driver);
    printf("runs           %d coached", r->ncoached);
    if (r->nruns > r->ncoached)
        printf(" (%d not: see --json's per_run errors)", r->nruns - r->ncoached);
    printf("\n");
    if (!r->ncoached)
        return;
    printf("gap to plan    %+.2f l a run; the priced habits explain %+.2f l (%.0f %%)\n", r->gap_l_per_run,
           r->explained_l_per_run,
           fabs(r->gap_l_per_run) > 1e-9 ? 100.0 * r->explained_l_per_run / r->gap_l_per_run : 0.0);
    if (isfinite(r->together_l_per_run))
        printf("               replaced together %+.2f l (%.0f %%): interaction %+.2f l, no habit names %+.2f l\n",
               r->together_l_per_run,
               fabs(r->gap_l_per_run) > 1e-9 ? 100.0 * r->together_l_per_run / r->gap_l_per_run : 0.0,
               r->together_l_per_run - r->explained_l_per_run, r->gap_l_per_run - r->together_l_per_run);
    if (r->model_runs) {
        printf("driver model   ");
        print_model_args(r);
        char a[32], b[32], c[32];
        fmt_or_dash(a, sizeof a, "%.3f", r->vt_se);
        fmt_or_dash(b, sizeof b, "%.3f", r->c_se);
        fmt_or_dash(c, sizeof c, "%.3f", r->d_se);
        printf("               ± %s Vt, ± %s coast-below, ± %s m/s² (over %d runs); replay RMSE %.2f km/h\n", a, b, c,
               r->model_runs, r->model_rmse_kmh);
    }
    printf("\n  %-42s %10s %10s %5s %14s\n", "habit", "l a run", "s a run", "runs", "trend l/week");
    for (int k = 0; k < HABIT_COUNT; k++) {
        const CoachHabit *h = &r->habits[k];
        if (h->runs == 0)
            continue;
        char t[32];
        fmt_or_dash(t, sizeof t, "%+.2f", h->trend_per_week);
        printf("  %-42s %+10.2f %+10.0f %5d %14s\n", coach_habit_words(h->kind), h->litres_per_run, h->seconds_per_run,
               h->runs, t);
    }
    if (r->cab_runs) {
        const Adherence *a = &r->adh;
        char rc[32], rb[32], rp[32];
        fmt_or_dash(rc, sizeof rc, "%+.0f s", a->response_s[CUE_COAST]);
        fmt_or_dash(rb, sizeof rb, "%+.0f s", a->response_s[CUE_BRAKE]);
        fmt_or_dash(rp, sizeof rp, "%+.0f s", a->response_s[CUE_POWER]);
        printf("\nadvisory       %d cab run%s: %.0f %% of the distance in the band; response to coast %s, brake %s, "
               "power %s; leaving the band cost %+.2f l a run\n",
               r->cab_runs, r->cab_runs == 1 ? "" : "s", 100.0 * a->in_band_share, rc, rb, rp, a->litres_off_band);
        printf("               against what the advisory showed in %d of them (the plan in the others)\n",
               r->cab_runs_shown);
    }
    if (r->habits[0].runs && r->habits[0].litres_per_run > 0.005)
        printf("\nchange first   %s: %+.2f l a run (%+.0f s)\n", coach_habit_words(r->habits[0].kind),
               r->habits[0].litres_per_run, r->habits[0].seconds_per_run);
}

/* coach --log: the driver model fitted to a measured run. */
static EdStatus coach_log(const CoachArgs *a)
{
    RunSetup rs;
    setup_defaults(&rs);
    rs.line_arg = a->line;
    if (a->stock)
        rs.stock_arg = a->stock;
    EdError err;
    if (setup_load_err(&rs, &err) != ED_GO_ON) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    Mlog lg;
    EdStatus rc = ED_FAILED;
    if (mlog_load(&lg, a->log, &err) < 0) {
        setup_print_error(&err);
        setup_free(&rs);
        return ED_FAILED;
    }
    DrivePt *pts = NULL;
    int n = habits_points_from_log(&lg, &pts);
    Sim sim;
    if (n < 2 || sim_init(&sim, &rs.line, &rs.stock, &rs.opt, &err) < 0) {
        if (n >= 2)
            setup_print_error(&err);
        else
            fprintf(stderr, "ecodrive coach: %s: too few samples to fit\n", a->log);
        free(pts);
        mlog_free(&lg);
        setup_free(&rs);
        return ED_FAILED;
    }
    RunHabits h;
    DriverFit f;
    habits_measure(&sim, pts, n, NULL, 0, &h);
    if (habits_fit_driver(&sim, &h, pts, n, &f) < 0)
        fprintf(stderr, "ecodrive coach: %s: the run neither brakes nor coasts: no driver model to fit\n", a->log);
    else if (a->json) {
        cJSON *o = cJSON_CreateObject();
        if (o) {
            cJSON_AddStringToObject(o, "log", a->log);
            cJSON_AddItemToObject(o, "driver_model", json_model(&f.p, f.rmse_kmh, f.vt_se, f.c_se, f.d_se));
            ed_json_num(o, "time_error_s", f.time_error_s, 0);
            cJSON_AddItemToObject(o, "measured", json_run_habits(&h));
            ed_json_print(o);
        }
        rc = ED_DONE;
    } else {
        CoachReport r;
        memset(&r, 0, sizeof r);
        r.model = f.p;
        print_model_args(&r);
        char a1[32], a2[32], a3[32];
        fmt_or_dash(a1, sizeof a1, "%.3f", f.vt_se);
        fmt_or_dash(a2, sizeof a2, "%.3f", f.c_se);
        fmt_or_dash(a3, sizeof a3, "%.3f", f.d_se);
        printf("# Vt ± %s, coast-below ± %s, D ± %s m/s²; replay RMSE %.2f km/h, time %+.0f s\n", a1, a2, a3, f.rmse_kmh,
               f.time_error_s);
        rc = ED_DONE;
    }
    sim_free(&sim);
    free(pts);
    mlog_free(&lg);
    setup_free(&rs);
    return rc;
}

/* coach --class C: the coach table of each driver of the class, then the class's summary: the
 * most common costly habit (the one first for most drivers).  A thin loop over coach_store_driver. */
static EdStatus coach_class(const CoachArgs *a, CoachQuery q)
{
    char klass[STORE_DRIVER_MAX], why[160];
    if (text_name_normalize(a->class_arg, klass, sizeof klass, why, sizeof why) < 0 || !klass[0]) {
        fprintf(stderr, "ecodrive coach: --class: %s\n", klass[0] ? why : "an empty name");
        return ED_BAD_USAGE;
    }
    Store *st = NULL;
    EdStatus rc = scores_open(a->db, 1, &st);
    if (rc != ED_GO_ON)
        return rc;
    EdError err;
    char (*drv)[STORE_DRIVER_MAX];
    int nd;
    if (classes_drivers(st, klass, &drv, &nd, &err) < 0) {
        setup_print_error(&err);
        store_close(st);
        return ED_FAILED;
    }
    if (nd == 0) {
        fprintf(stderr, "ecodrive coach: no class '%s' in this store (ecodrive scores class list)\n", klass);
        store_close(st);
        return ED_FAILED;
    }
    int first[HABIT_COUNT] = {0}, coached = 0;
    if (a->json) {
        cJSON *c = cJSON_CreateString(klass);
        char *cs = cJSON_PrintUnformatted(c);
        cJSON_Delete(c);
        printf("{\"class\":%s,\"drivers\":[\n", cs ? cs : "null");
        free(cs);
    }
    EdStatus out = ED_DONE;
    for (int i = 0; i < nd; i++) {
        CoachReport r;
        q.driver = drv[i];
        if (coach_store_driver(st, &q, &r, &err) < 0) {
            setup_print_error(&err);
            out = ED_FAILED;
            break;
        }
        if (r.ncoached > 0 && r.habits[0].litres_per_run > 0) {
            first[r.habits[0].kind]++;
            coached++;
        }
        if (a->json) {
            if (i)
                fputs(",", stdout);
            print_json(drv[i], &r);
        } else {
            printf("%sclass %s, driver %d of %d\n", i ? "\n" : "", klass, i + 1, nd);
            print_text(drv[i], &r);
        }
        coach_report_free(&r);
    }
    store_close(st);
    int best = -1;
    for (int k = 0; k < HABIT_COUNT; k++)
        if (first[k] && (best < 0 || first[k] > first[best]))
            best = k;
    if (a->json) {
        printf("],\"summary\":{\"drivers\":%d,\"coached\":%d,\"most_common_costly_habit\":", nd, coached);
        if (best >= 0)
            printf("\"%s\",\"first_for_drivers\":%d}}\n", coach_habit_key((HabitKind)best), first[best]);
        else
            printf("null,\"first_for_drivers\":0}}\n");
    } else {
        printf("\nclass %s: %d driver%s, %d with a costly habit\n", klass, nd, nd == 1 ? "" : "s", coached);
        if (best >= 0)
            printf("most common costly habit: %s (the first to change for %d of them)\n",
                   coach_habit_words((HabitKind)best), first[best]);
        else
            printf("most common costly habit: — (no driver has a coached run with a costly habit)\n");
    }
    free(drv);
    return out;
}

EdStatus cmd_coach(int argc, char **argv)
{
    CoachArgs a;
    memset(&a, 0, sizeof a);
    const SetupTable tabs[] = {{coach_opts, SETUP_NOPTS(coach_opts), &a, 1}};
    const char *pos[1] = {NULL};
    int npos = 0;
    EdStatus rc = setup_parse_tables("coach", coach_help, NULL, argc, argv, tabs, 1, pos, 0, 1, &npos);
    if (rc != ED_GO_ON)
        return rc;
    if (a.log) {
        if (npos || !a.line) {
            fprintf(stderr, "ecodrive coach: --log LOG takes --line L (and no DRIVER)\n");
            return ED_BAD_USAGE;
        }
        return coach_log(&a);
    }
    if ((npos != 1 && !a.class_arg) || (npos && a.class_arg) || a.stock) {
        fprintf(stderr, "ecodrive coach: %s\n", a.stock ? "--stock goes with --log"
                                                : npos && a.class_arg ? "DRIVER or --class C: choose one"
                                                                      : "which DRIVER? (ecodrive coach --help)");
        return ED_BAD_USAGE;
    }
    if (a.class_arg && (a.plot || a.as_model)) {
        fprintf(stderr, "ecodrive coach: --class: not with --plot or --as-driver-model (one driver at a time)\n");
        return ED_BAD_USAGE;
    }
    CoachQuery q = {NULL, a.line, NULL, 0};
    if (a.jobs_arg) {
        char *end;
        long j = strtol(a.jobs_arg, &end, 10);
        if (*end || j < 1 || j > 64) {
            fprintf(stderr, "ecodrive coach: --jobs %s: expected 1 … 64\n", a.jobs_arg);
            return ED_BAD_USAGE;
        }
        q.jobs = (int)j;
    }
    char since[32], why[200];
    if (a.since_arg) {
        if (iso_date_bound(a.since_arg, 0, since, why, sizeof why) < 0) {
            fprintf(stderr, "ecodrive coach: --since: %s\n", why);
            return ED_BAD_USAGE;
        }
        q.since = since;
    }
    if (a.class_arg)
        return coach_class(&a, q);
    char driver[STORE_DRIVER_MAX];
    if (text_name_normalize(pos[0], driver, sizeof driver, why, sizeof why) < 0) {
        fprintf(stderr, "ecodrive coach: driver name: %s\n", why);
        return ED_BAD_USAGE;
    }
    q.driver = driver;
    Store *st = NULL;
    rc = scores_open(a.db, 1, &st);
    if (rc != ED_GO_ON)
        return rc;
    CoachReport r;
    EdError err;
    if (coach_store_driver(st, &q, &r, &err) < 0) {
        setup_print_error(&err);
        store_close(st);
        return ED_FAILED;
    }
    store_close(st);
    EdStatus out = ED_DONE;
    if (a.plot && coach_plot_write(&r, driver, 3, a.plot, &err) < 0) {
        setup_print_error(&err);
        out = ED_FAILED;
    }
    if (a.as_model) {
        if (!r.model_runs) {
            fprintf(stderr, "ecodrive coach: no run of %s gives a driver model\n", driver);
            out = ED_FAILED;
        } else
            print_model_args(&r);
    } else if (a.json)
        print_json(driver, &r);
    else
        print_text(driver, &r);
    coach_report_free(&r);
    return out;
}
