/* ecodrive plot — the cab's four results graphs (runplot.h) for a run, written to
 * a PNG, SVG or PDF file by the one cairo renderer (ui/plot.h).  The run is a driving script, a virtual
 * driver, a trace CSV (docs/formats.md) written by run --trace or the cab, or a run in the score store (its
 * stored trace).  The reference plan (the score's, scores/report.h) is drawn over it, dashed. */
#include "cmd_scores_desk.h" /* scores_run_debrief (cmd_scores.c; moving to scores/) */
#include "scores_open.h"
#include "commands.h"
#include "../csv.h"
#include "../driver.h"
#include "../script.h"
#include "../setup.h"
#include "../../scores/report.h"
#include "../../scores/store.h"
#include "../../ui/runplot.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char plot_help[] =
    "usage: ecodrive plot [--line L] [--stock S] (--script F | --driver-model M | --trace F) --out FILE\n"
    "       ecodrive plot RUN [--db FILE] --out FILE\n"
    "\n"
    "Writes the four results graphs of a run (Salvador Zuriaga 2016 section 3.5: time-distance against the\n"
    "timetable, speed and maximum speed over the profile, notch over the profile, fuel\n"
    "flow and cumulative fuel) to FILE; its extension picks the format: .png .svg .pdf\n"
    "The reference plan (the optimizer's, as the score's `plan` reference) is drawn over\n"
    "the run, dashed: its time-distance, speed, notch and cumulative fuel.\n"
    "\n"
    "  RUN                   a run in the score store (id or a unique prefix of 6+ digits):\n"
    "                        its stored trace on its line and stock (fuel estimated from the\n"
    "                        stock's flow, scaled to the run's fuel)\n"
    "  --db FILE             the score store (default: as `scores`)\n"
    "  --script F            driving script (km,notch)\n"
    "  --driver-model M      flatout | coast (default parameters)\n"
    "  --trace F             a trace CSV from `run --trace` or the cab (key e)\n"
    "  --out FILE            output file (.png, .svg or .pdf)\n";

#define PLOT_W 1200.0
#define PLOT_H 900.0

typedef struct RowBuf {
    SimRow *v;
    int     n, cap;
} RowBuf;

static int rows_push(RowBuf *b, const SimRow *r)
{
    if (b->n == b->cap) {
        int cap = b->cap ? b->cap * 2 : 1024;
        SimRow *v = realloc(b->v, (size_t)cap * sizeof *v);
        if (!v)
            return -1;
        b->v = v;
        b->cap = cap;
    }
    b->v[b->n++] = *r;
    return 0;
}

static int collect_row(void *ctx, const Sim *sim, const SimRow *row)
{
    (void)sim;
    return rows_push(ctx, row);
}

/* A trace row that does not fit the line given: its km off the line, its pk or altitude not the line's
 * there, a station it names not the line's there (run --trace writes them from the line's files).  The
 * km may pass the terminus by the stop tolerance. Returns 0 or -1 with err. */
static int trace_row_on_line(CsvReader *r, const Line *l, double km, const int *col, EdError *err)
{
    int pk_col = col[0], alt_col = col[1], st_col = col[2];
    const char *path = csv_path(r);
    int line = csv_line(r);
    if (km < -0.001 || km > l->length_km + 0.2)
        return ed_fail(err, path, line, "km %g is off line '%s' (0 … %g km): a trace from another line?", km, l->id,
                       l->length_km);
    double v;
    if (pk_col >= 0 && csv_number(r, pk_col, &v, err) == 0 && fabs(v - line_pk(l, km)) > 0.001)
        return ed_fail(err, path, line, "pk %g at km %g is not line '%s''s pk %g there: a trace from another line?", v,
                       km, l->id, line_pk(l, km));
    if (alt_col >= 0 && csv_number(r, alt_col, &v, err) == 0 && fabs(v - line_altitude_m(l, km)) > 0.05)
        return ed_fail(err, path, line,
                       "altitude_m %g at km %g is not line '%s''s %.2f m there: a trace from another line?", v, km,
                       l->id, line_altitude_m(l, km));
    const char *name = st_col >= 0 ? csv_field(r, st_col) : "";
    if (*name) {
        int i = 0;
        while (i < l->nstations && !(strcmp(l->stations[i].name, name) == 0 && fabs(l->stations[i].km - km) <= 0.2))
            i++;
        if (i == l->nstations)
            return ed_fail(err, path, line,
                           "station '%.40s' at km %g is not a station of line '%s' there: a trace from another line?",
                           name, km, l->id);
    }
    return 0;
}

/* A `# line = ID` / `# stock = ID` comment read so far against the ids given. */
static int trace_claims(CsvReader *r, const RunSetup *rs, EdError *err)
{
    const char *path = csv_path(r);
    return check_claim(path, csv_meta_line(r, "line"), "line", csv_meta(r, "line"), rs->line.id, err) < 0
                   || check_claim(path, csv_meta_line(r, "stock"), "stock", csv_meta(r, "stock"), rs->stock.id, err) < 0
               ? -1
               : 0;
}

/* Read a trace CSV back into rows (the columns the graphs use), each checked against the line and a
 * `# line =` / `# stock =` comment against the ids given. Returns 0 or -1 with err. */
static int read_trace(const char *path, const RunSetup *rs, RowBuf *b, EdError *err)
{
    CsvReader *r = csv_open(path, err);
    if (!r)
        return -1;
    static const char *const cols[] = {"km", "speed_kmh", "max_kmh", "time_s", "notch", "fuel_lph_engine", "fuel_l"};
    int idx[7];
    if (csv_require(r, cols, idx, 7, err) < 0 || trace_claims(r, rs, err) < 0) {
        csv_close(r);
        return -1;
    }
    int lim = csv_col(r, "limit_kmh"), on_line[3] = {csv_col(r, "pk"), csv_col(r, "altitude_m"), csv_col(r, "station")};
    int rc;
    while ((rc = csv_next(r, err)) == 1) {
        SimRow row;
        memset(&row, 0, sizeof row);
        row.station = -1;
        double *dst[7] = {&row.km, &row.speed_kmh, &row.max_kmh, &row.time_s, &row.notch, &row.fuel_lph_engine,
                          &row.fuel_l};
        for (int i = 0; i < 7; i++)
            if (csv_number(r, idx[i], dst[i], err) < 0) {
                csv_close(r);
                return -1;
            }
        if (trace_row_on_line(r, &rs->line, row.km, on_line, err) < 0) {
            csv_close(r);
            return -1;
        }
        if (lim >= 0)
            csv_number(r, lim, &row.limit_kmh, err);
        if (rows_push(b, &row) < 0) {
            csv_close(r);
            return ed_fail(err, path, 0, "out of memory");
        }
    }
    if (rc == 0 && trace_claims(r, rs, err) < 0)
        rc = -1;
    csv_close(r);
    if (rc < 0)
        return -1;
    if (b->n == 0)
        return ed_fail(err, path, 0, "the trace has no rows");
    return 0;
}

/* The four graphs 2 × 2 into path (format from the extension). Returns 0 or -1 with err. */
static int write_plot(const RunPlot *rp, const char *title, const char *path, EdError *err)
{
    Plot *p = runplot_chart(rp, title);
    if (!p)
        return ed_fail(err, path, 0, "out of memory");
    int rc = plot_write(p, path, PLOT_W, PLOT_H, err);
    plot_free(p);
    if (rc == 0)
        return 0;
    char why[ED_ERR_MSG]; /* the message `plot` always gave, and why */
    ed_strlcpy(why, err->msg, sizeof why);
    return ed_fail(err, path, 0, "cannot write the plot (%.200s)", why);
}

typedef struct PlotArgs {
    const char *script_path, *model, *trace_path, *out, *db;
} PlotArgs;

static const SetupOpt plot_opts[] = {
    {"script", 1, offsetof(PlotArgs, script_path), NULL},
    {"driver-model", 1, offsetof(PlotArgs, model), NULL},
    {"trace", 1, offsetof(PlotArgs, trace_path), NULL},
    {"out", 1, offsetof(PlotArgs, out), NULL},
    {"db", 1, offsetof(PlotArgs, db), NULL},
};

/* The rows of the graphs from a stored run's points: km, time, speed, notch as stored, the
 * fuel so far (estimated), the flow over each step from it, the maximum speed of the line. */
static int rows_from_points(RowBuf *b, const Sim *sim, const DrivePt *p, int n)
{
    for (int i = 0; i < n; i++) {
        SimRow row;
        memset(&row, 0, sizeof row);
        row.station = -1;
        row.km = p[i].km;
        row.time_s = p[i].time_s;
        row.speed_kmh = p[i].speed_kmh;
        row.notch = p[i].notch;
        row.fuel_l = p[i].fuel_l;
        row.max_kmh = sim_max_kmh(sim, p[i].km);
        double dt = i + 1 < n ? p[i + 1].time_s - p[i].time_s : 0;
        row.fuel_lph_engine = dt > 0 ? (p[i + 1].fuel_l - p[i].fuel_l) / dt * 3600.0 / sim->m.stock->engines : 0;
        if (rows_push(b, &row) < 0)
            return -1;
    }
    return 0;
}

/* plot RUN: the stored run against the reference plan. */
static EdStatus plot_run(const char *id, const char *db, const char *out)
{
    Store *st;
    EdStatus rc = scores_open(db, 1, &st);
    if (rc != ED_GO_ON)
        return rc;
    EdError err;
    RunRecord r;
    int found = store_get_run(st, id, &r, &err);
    if (found <= 0) {
        store_close(st);
        setup_print_error(&err);
        return ED_FAILED;
    }
    RunDebrief d;
    Sim sim;
    RowBuf rows = {0};
    int have_sim = 0;
    rc = ED_FAILED;
    int dr = scores_run_debrief(st, &r, &d); /* the plan from the store's cache when it is there */
    store_close(st);
    if (dr < 0) {
        fprintf(stderr, "ecodrive plot: %s\n", d.why);
    } else if (sim_init(&sim, &d.rs.line, &d.rs.stock, &d.rs.opt, &err) < 0) {
        setup_print_error(&err);
    } else if ((have_sim = 1, rows_from_points(&rows, &sim, d.vs.run, d.vs.nrun)) < 0) {
        fprintf(stderr, "ecodrive plot: out of memory\n");
    } else {
        RunPlot p;
        char title[400];
        snprintf(title, sizeof title, "%.120s  -  %.80s  -  run %.8s by %.60s, plan dashed", d.rs.line.name,
                 d.rs.stock.name, r.id, r.driver);
        if (runplot_build_plan(&p, &sim, rows.v, rows.n, d.vs.plan, d.vs.nplan) < 0) {
            fprintf(stderr, "ecodrive plot: out of memory\n");
        } else {
            if (write_plot(&p, title, out, &err) < 0)
                setup_print_error(&err);
            else
                rc = ED_DONE;
            runplot_free(&p);
        }
    }
    if (rc == ED_DONE)
        printf("wrote %s (4 graphs, run %.8s: %d rows, the plan %d points)\n", out, r.id, rows.n, d.vs.nplan);
    if (have_sim)
        sim_free(&sim);
    free(rows.v);
    scores_run_debrief_free(&d);
    record_free(&r);
    return rc;
}

EdStatus cmd_plot(int argc, char **argv)
{
    RunSetup rs;
    PlotArgs a = {0};
    const char *run_id = NULL;
    int npos = 0;
    setup_defaults(&rs);
    EdStatus pr = setup_parse_n(&rs, "plot", plot_help, argc, argv, plot_opts, SETUP_NOPTS(plot_opts), &a, &run_id, 0,
                                1, &npos);
    if (pr != ED_GO_ON)
        return pr;
    const char *script_path = a.script_path, *model = a.model, *trace_path = a.trace_path, *out = a.out;
    if (!!script_path + !!model + !!trace_path + (npos > 0) != 1) {
        fprintf(stderr, "ecodrive plot: give one of RUN, --script F, --driver-model M, --trace F\n");
        return ED_BAD_USAGE;
    }
    if (a.db && npos == 0) {
        fprintf(stderr, "ecodrive plot: --db goes with RUN (a run in the score store)\n");
        return ED_BAD_USAGE;
    }
    if (!out) {
        fprintf(stderr, "ecodrive plot: --out FILE.(png|svg|pdf) is required\n");
        return ED_BAD_USAGE;
    }
    const char *ext = strrchr(out, '.');
    if (!ext || (strcmp(ext, ".png") && strcmp(ext, ".svg") && strcmp(ext, ".pdf"))) {
        fprintf(stderr, "ecodrive plot: --out %s: the file must end in .png, .svg or .pdf\n", out);
        return ED_BAD_USAGE;
    }
    if (npos > 0)
        return plot_run(run_id, a.db, out);
    DriverParams dp;
    if (model && setup_driver_model("plot", model, &dp) != ED_GO_ON)
        return ED_BAD_USAGE;
    EdStatus rc = setup_load(&rs);
    if (rc != ED_GO_ON)
        return rc;
    EdError err;
    Sim sim;
    if (sim_init(&sim, &rs.line, &rs.stock, &rs.opt, &err) < 0) {
        setup_print_error(&err);
        setup_free(&rs);
        return ED_FAILED;
    }
    RowBuf rows = {0};
    Script sc = {0};
    rc = ED_DONE;
    const char *who = "trace";
    if (trace_path) {
        if (read_trace(trace_path, &rs, &rows, &err) < 0)
            rc = ED_FAILED;
    } else {
        ScriptCtl sctl;
        DriverCtl dctl;
        Controller ctl;
        if (script_path) {
            if (script_load(&sc, script_path, rs.stock.brake_max_position, &err) < 0
                || check_claim(script_path, sc.line_id_line, "line", sc.line_id, rs.line.id, &err) < 0
                || check_claim(script_path, sc.stock_id_line, "stock", sc.stock_id, rs.stock.id, &err) < 0)
                rc = ED_FAILED;
            ctl = script_controller(&sctl, &sc);
        } else {
            ctl = driver_controller(&dctl, &dp);
        }
        who = ctl.name;
        if (rc == ED_DONE) {
            sim_run(&sim, &ctl, collect_row, &rows);
            if (rows.n == 0) {
                ed_fail(&err, "", 0, "out of memory");
                rc = ED_FAILED;
            }
        }
    }
    /* the reference plan over it, dashed (a plan that cannot be made: the run alone) */
    OptimizeReport plan;
    DrivePt *pp = NULL;
    int np = 0, keeps;
    char why[160];
    EdError perr;
    if (rc == ED_DONE && report_reference_plan(NULL, &rs.line, &rs.stock, &rs.opt, &plan, &keeps, why, sizeof why, &perr) == 0) {
        np = debrief_from_plan(&plan, &pp);
        optimize_report_free(&plan);
        if (np < 0)
            np = 0;
    }
    RunPlot p;
    if (rc == ED_DONE && runplot_build_plan(&p, &sim, rows.v, rows.n, pp, np) < 0) {
        ed_fail(&err, "", 0, "out of memory");
        rc = ED_FAILED;
    } else if (rc == ED_DONE) {
        char title[400];
        snprintf(title, sizeof title, "%.120s  -  %.80s  -  %.120s", rs.line.name, rs.stock.name,
                 trace_path ? trace_path : script_path ? script_path : who);
        if (write_plot(&p, title, out, &err) < 0)
            rc = ED_FAILED;
        runplot_free(&p);
    }
    if (rc != ED_DONE)
        setup_print_error(&err);
    else
        printf("wrote %s (4 graphs, %d rows)\n", out, rows.n);
    free(rows.v);
    free(pp);
    script_free(&sc);
    sim_free(&sim);
    setup_free(&rs);
    return rc;
}
