/* ecodrive optimize — the fuel-minimal plan that keeps the timetable, as a driving script. */
#include "commands.h"
#include "../driver.h"
#include "../jsonutil.h"
#include "../optimize.h"
#include "../report.h"
#include "../script.h"
#include "../setup.h"
#include "../trace.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const char optimize_help[] =
    "usage: ecodrive optimize [--line L] [--stock S] [options]\n"
    "\n"
    "Computes the fuel-minimal way to drive the line that keeps every timing point\n"
    "(dynamic programming over distance x speed with the real notches and brake\n"
    "positions, a time price per section), drives it through the engine and prints\n"
    "the figures of that drive, with the saving against the virtual drivers.\n"
    "\n"
    "  --from STATION        start at this scheduled stop (name, unique start of a name, or index; origin)\n"
    "  --to STATION          end at this scheduled stop (name or index; terminus)\n"
    "  --margin PCT          plan every section PCT % faster than scheduled (0)\n"
    "  --dv KMH              speed grid of the DP, km/h (1)\n"
    "  --out SCRIPT          write the plan as a driving script (km,notch)\n"
    "  --trace F             write the trace CSV of the plan's drive\n"
    "  --no-compare          skip the flatout / coast comparison\n"
    "  --json                one JSON object on stdout (run --json keys + optimizer, baselines)\n"
    "\n"
    "Exit status: 0 with a plan that is on time at every timing point, makes every\n"
    "scheduled stop and stays under every limit; 1 when the plan found misses a stop,\n"
    "is late or breaks a limit (the message says what; nothing is written), or on an\n"
    "error; 2 for bad usage.\n";

typedef struct Baseline { double fuel_l, time_s, f; int ok; } Baseline;

static int run_driver(const RunSetup *rs, const DriverParams *p, Baseline *b)
{
    Sim sim;
    EdError err;
    if (sim_init(&sim, &rs->line, &rs->stock, &rs->opt, &err) < 0)
        return -1;
    DriverCtl dc;
    Controller c = driver_controller(&dc, p);
    SimStatus st = sim_run(&sim, &c, NULL, NULL);
    b->fuel_l = sim.s.fuel_l;
    b->time_s = sim.s.t_s;
    b->f = p->f;
    b->ok = st == SIM_FINISHED;
    sim_free(&sim);
    return 0;
}

/* The coast driver (default D) whose Vt makes it arrive as late as the plan, not later. */
static int coast_same_time(const RunSetup *rs, double time_s, Baseline *out)
{
    DriverParams p;
    driver_defaults(&p, DRIVER_COAST);
    double lo = 0.4, hi = 1.0;
    Baseline b;
    p.f = hi;
    if (run_driver(rs, &p, &b) < 0)
        return -1;
    *out = b;
    if (!b.ok || b.time_s > time_s)
        return 0; /* even Vt = 1 is later: report it as it is */
    for (int it = 0; it < 30; it++) {
        p.f = 0.5 * (lo + hi);
        p.c = fmin(p.c, p.f);
        if (run_driver(rs, &p, &b) < 0)
            return -1;
        if (b.ok && b.time_s <= time_s) {
            hi = p.f;
            *out = b;
        } else {
            lo = p.f;
        }
    }
    return 0;
}

typedef struct OptArgs {
    OptimizeOptions *oo;
    const char      *from, *to, *out_path, *trace_path;
    int              json, compare;
} OptArgs;

static int opt_no_compare(void *ctx, const char *arg)
{
    (void)arg;
    ((OptArgs *)ctx)->compare = 0;
    return 0;
}

static int opt_margin(void *ctx, const char *arg)
{
    OptArgs *a = ctx;
    char *end;
    a->oo->margin_pct = strtod(arg, &end);
    if (*end || !(a->oo->margin_pct >= 0 && a->oo->margin_pct < 50)) {
        fprintf(stderr, "ecodrive optimize: --margin %s: expected a percentage in 0 … 50\n", arg);
        return -1;
    }
    return 0;
}

static int opt_dv(void *ctx, const char *arg)
{
    OptArgs *a = ctx;
    char *end;
    a->oo->dv_kmh = strtod(arg, &end);
    if (*end || !(a->oo->dv_kmh >= 0.05 && a->oo->dv_kmh <= 10)) {
        fprintf(stderr, "ecodrive optimize: --dv %s: expected a speed step in 0.05 … 10 km/h\n", arg);
        return -1;
    }
    return 0;
}

static const SetupOpt optimize_opts[] = {
    {"from", 1, offsetof(OptArgs, from), NULL},
    {"to", 1, offsetof(OptArgs, to), NULL},
    {"margin", 1, 0, opt_margin},
    {"dv", 1, 0, opt_dv},
    {"out", 1, offsetof(OptArgs, out_path), NULL},
    {"trace", 1, offsetof(OptArgs, trace_path), NULL},
    {"json", 0, offsetof(OptArgs, json), NULL},
    {"no-compare", 0, 0, opt_no_compare},
};

/* The plan driven through the engine from the part's first stop (sim, set up here), into the
 * trace when asked; ED_FAILED when the engine or the trace failed (said on stderr), and then
 * *ready says whether sim was set up. */
static EdStatus plan_drive(const RunSetup *rs, const OptimizeOptions *oo, const Script *sc, const char *trace_path,
                           Sim *sim, int *ready)
{
    EdError err;
    *ready = 0;
    if (sim_init(sim, &rs->line, &rs->stock, &rs->opt, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    *ready = 1;
    optimize_start_at(sim, oo->from_station);
    ScriptCtl sctl;
    Controller ctl = script_controller(&sctl, sc);
    TraceWriter tw;
    if (trace_path && trace_open(&tw, trace_path, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    sim_run(sim, &ctl, trace_path ? trace_row : NULL, trace_path ? &tw : NULL);
    if (trace_path && trace_close(&tw, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    return ED_DONE;
}

/* The plan against the flatout driver and the coast driver of the same running time (the whole
 * line only; none when a baseline could not be run). */
typedef struct Baselines {
    int      compare;
    Baseline fo, co;
    double   sv_fo, sv_co; /* the plan's saving against each, % */
} Baselines;

static void plan_baselines(const RunSetup *rs, const OptimizeOptions *oo, const Sim *sim, int compare, Baselines *bl)
{
    const Line *l = &rs->line;
    int whole = oo->from_station == 0 && oo->to_station == l->nstations - 1;
    *bl = (Baselines){0};
    if (compare && whole) {
        DriverParams p;
        driver_defaults(&p, DRIVER_FLATOUT);
        if (run_driver(rs, &p, &bl->fo) < 0 || coast_same_time(rs, sim->s.t_s, &bl->co) < 0)
            compare = 0;
    }
    compare &= whole;
    bl->compare = compare;
    bl->sv_fo = compare ? 100.0 * (1.0 - sim->s.fuel_l / bl->fo.fuel_l) : NAN;
    bl->sv_co = compare ? 100.0 * (1.0 - sim->s.fuel_l / bl->co.fuel_l) : NAN;
}

/* The figures as JSON: the run's keys, the optimizer's work, the baselines (docs/formats.md). */
static void plan_print_json(const Sim *sim, const OptimizeOptions *oo, const OptimizeReport *rep, const Script *sc,
                            const Baselines *bl)
{
    cJSON *o = report_json(sim, "optimize", NAN);
#define W(key, kind, m) ED_JSON_FIELD(OptimizeReport, key, kind, m)
    static const EdJsonField work[] = {
        W("segments", ED_JSON_INT, segments), W("blocks", ED_JSON_INT, blocks),
        W("dp_passes", ED_JSON_INT, dp_passes), W("dp_states", ED_JSON_LONG, dp_states),
        W("dp_transitions", ED_JSON_LONG, dp_transitions), W("elapsed_s", ED_JSON_NUM, elapsed_s),
    };
#undef W
    cJSON *op = cJSON_AddObjectToObject(o, "optimizer");
    cJSON_AddNumberToObject(op, "margin_pct", oo->margin_pct);
    cJSON_AddNumberToObject(op, "dv_kmh", oo->dv_kmh);
    ed_json_put_fields(op, rep, work, ED_JSON_NFIELDS(work), 0, 0);
    cJSON_AddNumberToObject(op, "script_rows", sc->n);
    cJSON_AddNumberToObject(op, "worst_delay_s", rep->worst_delay_s);
    if (bl->compare) {
        cJSON *b = cJSON_AddObjectToObject(o, "baselines");
        cJSON_AddNumberToObject(b, "flatout_fuel_l", bl->fo.fuel_l);
        cJSON_AddNumberToObject(b, "flatout_time_s", bl->fo.time_s);
        cJSON_AddNumberToObject(b, "saving_vs_flatout_pct", bl->sv_fo);
        cJSON_AddNumberToObject(b, "coast_vt", bl->co.f);
        cJSON_AddNumberToObject(b, "coast_fuel_l", bl->co.fuel_l);
        cJSON_AddNumberToObject(b, "coast_time_s", bl->co.time_s);
        cJSON_AddNumberToObject(b, "saving_vs_coast_pct", bl->sv_co);
    }
    ed_json_print(o);
}

/* The figures as text: the run's report, the optimizer's work, the baselines, where the plan went. */
static void plan_print_text(const Sim *sim, const OptimizeReport *rep, const Script *sc, const Baselines *bl,
                            const char *written)
{
    report_text(stdout, sim, "optimize", NAN);
    printf("optimizer      %d segments, %d blocks, %d DP passes, %ld states, %.2f s; %d script rows\n",
           rep->segments, rep->blocks, rep->dp_passes, rep->dp_states, rep->elapsed_s, sc->n);
    if (bl->compare) {
        printf("vs flatout     %.1f l in %.0f s: saving %.1f %%\n", bl->fo.fuel_l, bl->fo.time_s, bl->sv_fo);
        printf("vs coast       Vt %.3f, %.1f l in %.0f s: saving %.1f %%\n", bl->co.f, bl->co.fuel_l, bl->co.time_s,
               bl->sv_co);
    }
    if (written)
        printf("plan written to %s\n", written);
}

/* Phases: the arguments and the part, the plan (optimize_plan; one with a fault is no result),
 * the script written, the plan driven (plan_drive), the baselines (plan_baselines), the figures
 * (plan_print_json, plan_print_text). */
EdStatus cmd_optimize(int argc, char **argv)
{
    RunSetup rs;
    OptimizeOptions oo;
    optimize_options_default(&oo);
    OptArgs a = {&oo, NULL, NULL, NULL, NULL, 0, 1};
    EdStatus pr = setup_start(&rs, "optimize", optimize_help, argc, argv, optimize_opts, SETUP_NOPTS(optimize_opts), &a);
    if (pr != ED_GO_ON)
        return pr;
    const char *out_path = a.out_path;
    EdStatus rc = setup_load(&rs);
    if (rc != ED_GO_ON)
        return rc;
    const Line *l = &rs.line;
    if (setup_part(l, "optimize", a.from, a.to, &oo.from_station, &oo.to_station) != ED_GO_ON) {
        setup_free(&rs);
        return ED_BAD_USAGE;
    }
    EdError err;
    Script sc;
    OptimizeReport rep;
    if (optimize_plan(l, &rs.stock, &rs.opt, &oo, &sc, &rep, &err) < 0) {
        setup_print_error(&err);
        setup_free(&rs);
        return ED_FAILED;
    }
    /* a plan that misses a stop, is late or breaks a limit is not a result: say what it could
     * not keep and write nothing (no script, no trace, no figures) */
    char why[256];
    if (optimize_plan_fault(&rep, l, &rs.opt, why, sizeof why)) {
        fprintf(stderr, "ecodrive optimize: the plan %s at --dx %g km, --dv %g km/h; no plan written (a smaller --dx or --dv may help)\n",
                why, rs.opt.dx_km, oo.dv_kmh);
        optimize_report_free(&rep);
        script_free(&sc);
        setup_free(&rs);
        return ED_FAILED;
    }
    rc = ED_DONE;
    char comment[512];
    snprintf(comment, sizeof comment, "ecodrive optimize: %s to %s, margin %g %%, dx %g km, dv %g km/h",
             l->stations[oo.from_station].name, l->stations[oo.to_station].name, oo.margin_pct, rs.opt.dx_km, oo.dv_kmh);
    if (out_path && script_write(out_path, sc.rows, sc.n, l->id, rs.stock.id, comment, &err) < 0) {
        setup_print_error(&err);
        rc = ED_FAILED;
    }
    Sim sim;
    int ready = 0;
    if (rc == ED_DONE)
        rc = plan_drive(&rs, &oo, &sc, a.trace_path, &sim, &ready);
    if (ready && rc != ED_DONE) /* the trace could not be written: no figures of a drive not made */
        sim_free(&sim);
    else if (ready) {
        Baselines bl;
        plan_baselines(&rs, &oo, &sim, a.compare, &bl);
        if (a.json)
            plan_print_json(&sim, &oo, &rep, &sc, &bl);
        else
            plan_print_text(&sim, &rep, &sc, &bl, out_path && rc == ED_DONE ? out_path : NULL);
        sim_free(&sim);
    }
    optimize_report_free(&rep);
    script_free(&sc);
    setup_free(&rs);
    return rc;
}
