/* ecodrive compare | diagnose | fit — the model workbench (wb.h) on the command line. */
#include "commands.h"
#include "json_error.h"
#include "../../ui/plot.h"
#include "../jsonutil.h"
#include "../outfmt.h"
#include "../script.h"
#include "../setup.h"
#include "../wb.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define WB_DX_KM 0.002 /* the workbench's default distance step: see README, Model workbench */
#define WB_CELL_M 10.0 /* its default mass-point spacing */

#define WB_STEP_NOTE "  (the workbench steps at --dx 0.002 km with mass points every 10 m unless --dx/--nx are given)\n"
static const char compare_help[] =
    "usage: ecodrive compare LOG [--line L] [--stock S] [options]\n"
    "\n"
    "Replays the log's notches by distance through the model, restarting at every stop\n"
    "from the measured stop point, and reports speed RMSE, fit %, running-time error per\n"
    "section and overall, fuel error (when the log has fuel_l) and the worst stretches\n"
    "with what the track has there.\n"
    "\n"
    "  --json                one JSON object on stdout (the docs/formats.md keys)\n"
    "  --trace F             measured and model side by side at every log row (CSV)\n"
    "  --plot F              speed and error along km, tunnels and curves marked (.png .svg .pdf)\n"
    WB_STEP_NOTE;
static const char diagnose_help[] =
    "usage: ecodrive diagnose LOG [--line L] [--stock S] [options]\n"
    "\n"
    "Estimates the residual force along the run from the smoothed measured speed, regresses\n"
    "it on the signature of every effect not yet in the model and ranks them by the share\n"
    "of the residual each explains (partial F test); the verdict is `none` when no\n"
    "candidate explains a significant share.  The speed error left is set against the\n"
    "log's noise floor; far above it with no candidate, each candidate is screened by a fit.\n"
    "\n"
    "  --json                one JSON object on stdout (the docs/formats.md keys)\n"
    "  --plot F              residual force along km, tunnels and curves shaded, the windows\n"
    "                        supporting the leading candidates (.png .svg .pdf)\n"
    "  --exclude NAME[,NAME] leave these effects out of the candidates (the library as it was\n"
    "                        before you wrote them: see docs/workbench.md)\n"
    "\n"
    "With fuel_l in the log the fuel model is checked too, at the measured states: fuel by\n"
    "gear and notch and at rest against the counter's floor, and every effect with a fuel\n"
    "signature fitted to it.  Verdicts: an effect, `none`, or `unexplained` (far above the\n"
    "floor, a local defect, or a fuel mismatch that nothing in the library closes) with the\n"
    "residual by km, speed, notch, altitude and gradient and what it correlates with.\n"
    WB_STEP_NOTE;
static const char fit_help[] =
    "usage: ecodrive fit LOG [--line L] [--stock S] --effect NAME[=K:V,…] [options]\n"
    "\n"
    "Estimates the parameters of the effect named by the last --effect (output-error fit\n"
    "on speed, running time and fuel); parameters given as K:V stay fixed, a curve formula\n"
    "not given is chosen by the fit.  Prints them with their uncertainty, the compare\n"
    "figures before and after, and the [effects] line to add to the stock.\n"
    "\n"
    "  --json                one JSON object on stdout (the docs/formats.md keys)\n"
    "  --write DIR           write a copy of the stock with the [effects] line to DIR\n"
    "                        (name DIR after the stock, e.g. fitted/592, so logs still match)\n"
    "  --plot F              measured, model before and after, and the errors (.png .svg .pdf)\n"
    "  --hold NAME           keep effect NAME of the model as it is (else every effect of the\n"
    "                        stock's [effects] and --effect is refitted jointly with it)\n"
    WB_STEP_NOTE;



typedef struct WbArgs {
    RunSetup rs;
    const char *log, *trace, *plot, *write, *exclude;
    char hold[256];              /* fit --hold NAME,… */
    int json;
    int force;                   /* fit --write of a rejected fit all the same */
    Mlog lg;
    Wb wb;
} WbArgs;

static int add_hold(void *ctx, const char *arg);

/* compare takes --trace and --plot, diagnose neither, fit --plot and --write; all --json. */
static const SetupOpt compare_opts[] = {
    {"json", 0, offsetof(WbArgs, json), NULL},
    {"trace", 1, offsetof(WbArgs, trace), NULL},
    {"plot", 1, offsetof(WbArgs, plot), NULL},
};
static const SetupOpt diagnose_opts[] = {
    {"json", 0, offsetof(WbArgs, json), NULL},
    {"plot", 1, offsetof(WbArgs, plot), NULL},
    {"exclude", 1, offsetof(WbArgs, exclude), NULL},
};
static const SetupOpt fit_opts[] = {
    {"json", 0, offsetof(WbArgs, json), NULL},
    {"plot", 1, offsetof(WbArgs, plot), NULL},
    {"write", 1, offsetof(WbArgs, write), NULL},
    {"force", 0, offsetof(WbArgs, force), NULL},
    {"hold", 1, 0, add_hold},
};

/* Close a file written to path: ED_GO_ON, or ED_FAILED after saying it did not all reach the disk. */
static EdStatus close_written(FILE *fp, const char *path)
{
    if (fclose(fp) != 0) {
        fprintf(stderr, "%s: write error\n", path);
        return ED_FAILED;
    }
    return ED_GO_ON;
}

/* Returns what setup_parse does: ED_GO_ON when parsed. */
static EdStatus parse_args(WbArgs *a, const char *cmd, const char *help, int argc, char **argv)
{
    const SetupOpt *own = !strcmp(cmd, "compare") ? compare_opts : !strcmp(cmd, "fit") ? fit_opts : diagnose_opts;
    int nown = !strcmp(cmd, "compare") ? SETUP_NOPTS(compare_opts)
               : !strcmp(cmd, "fit")   ? SETUP_NOPTS(fit_opts)
                                       : SETUP_NOPTS(diagnose_opts);
    memset(a, 0, sizeof *a);
    setup_defaults(&a->rs);
    EdStatus pr = setup_parse(&a->rs, cmd, help, argc, argv, own, nown, a, &a->log);
    return pr;
}

static int named(const RunSetup *rs, const char *name, int no)
{
    int n = no ? rs->nno_effect_args : rs->neffect_args;
    for (int i = 0; i < n; i++) {
        const char *s = no ? rs->no_effect_args[i] : rs->effect_args[i];
        size_t k = strcspn(s, "=");
        if (strlen(name) == k && !strncmp(s, name, k))
            return 1;
    }
    return 0;
}

/* Progress of a long log on stderr: a line every MLOG_PROGRESS_ROWS rows (one line
 * rewritten in place on a terminal).  Ordinary logs are shorter: nothing is printed. */
typedef struct Progress { int tty, printed; } Progress;

static void progress(void *ctx, const char *path, long long rows)
{
    Progress *p = ctx;
    fprintf(stderr, p->tty ? "\r%s: %lld rows…" : "%s: %lld rows…\n", path, rows);
    fflush(stderr);
    p->printed = 1;
}

/* Loading failed after setup_load: print why, free the log and the setup; ED_FAILED. */
static EdStatus load_failed(WbArgs *a, const EdError *err)
{
    setup_print_error(err);
    mlog_free(&a->lg);
    setup_free(&a->rs);
    return ED_FAILED;
}

/* The line and stock loaded as the workbench runs its model: the step WB_DX_KM unless --dx, and
 * unless --nx one mass point per WB_CELL_M of the train. */
static EdStatus wb_setup_load(RunSetup *rs)
{
    if (!rs->dx_given)
        rs->dx_km = WB_DX_KM;
    EdStatus rc = setup_load(rs);
    if (rc != ED_GO_ON)
        return rc;
    if (!rs->nx_given) {
        int nx = (int)floor(rs->stock.length_m / WB_CELL_M + 0.5);
        rs->opt.nx = nx < 1 ? 1 : nx;
    }
    return ED_GO_ON;
}

/* Load line, stock and log, check the log's claims, open the workbench.
 * skip: an effect name whose log metadata must not be applied (the one being fitted). */
static EdStatus load_all(WbArgs *a, const char *skip)
{
    EdStatus rc = wb_setup_load(&a->rs);
    if (rc != ED_GO_ON)
        return rc;
    EdError err;
    Progress pg = {isatty(2), 0};
    int lrc = mlog_load_progress(&a->lg, a->log, progress, &pg, &err);
    if (pg.printed && pg.tty)
        fputc('\n', stderr);
    if (lrc == 0 && (a->lg.thinned || a->lg.collapsed))
        fprintf(stderr, "%s: %lld rows read, %d samples kept (%lld closer than %g s thinned, %lld at rest folded)\n",
                a->log, a->lg.rows_read, a->lg.n, a->lg.thinned, MLOG_QUANTUM_S, a->lg.collapsed);
    if (lrc < 0
        || check_claim(a->log, a->lg.line_id_line, "line", a->lg.line_id, a->rs.line.id, &err) < 0
        || check_claim(a->log, a->lg.stock_id_line, "stock", a->lg.stock_id, a->rs.stock.id, &err) < 0)
        return load_failed(a, &err);
    int skip_mass = named(&a->rs, "mass", 0) || named(&a->rs, "mass", 1) || (skip && !strcmp(skip, "mass"));
    int skip_wind = named(&a->rs, "wind", 0) || named(&a->rs, "wind", 1) || (skip && !strcmp(skip, "wind"));
    wb_apply_log_meta(&a->rs.opt, &a->lg, skip_mass, skip_wind);
    if (a->lg.gaps || a->lg.repeats || a->lg.jumps)
        fprintf(stderr, "%s: repaired on load: %d gap(s), %d repeated timestamp(s), %d GPS jump(s): %s\n", a->log,
                a->lg.gaps, a->lg.repeats, a->lg.jumps, a->lg.notes);
    if (wb_open(&a->wb, &a->lg, &a->rs.line, &a->rs.stock, &a->rs.opt, &err) < 0)
        return load_failed(a, &err);
    return ED_GO_ON;
}

static void free_all(WbArgs *a)
{
    wb_close(&a->wb);
    mlog_free(&a->lg);
    setup_free(&a->rs);
}

/* parse_args, then load_all: the start of compare and diagnose. ED_GO_ON when all is loaded. */
static EdStatus start(WbArgs *a, const char *cmd, const char *help, int argc, char **argv)
{
    EdStatus rc = parse_args(a, cmd, help, argc, argv);
    return rc != ED_GO_ON ? rc : load_all(a, NULL);
}

/* compare and diagnose: the arguments parsed and loaded (start), then body, which frees them. */
static EdStatus start_then(const char *cmd, const char *help, int argc, char **argv, EdStatus (*body)(WbArgs *a))
{
    WbArgs a;
    EdStatus rc = start(&a, cmd, help, argc, argv);
    return rc != ED_GO_ON ? rc : body(&a);
}

/* The last phase of a workbench plot: p (ok 0: out of memory) written to path at 1000 × 560,
 * then freed.  ED_GO_ON, or ED_FAILED said on stderr. */
static EdStatus plot_finish(Plot *p, int ok, const char *path)
{
    EdStatus rc = ED_GO_ON;
    EdError err;
    if (!ok) {
        fprintf(stderr, "ecodrive: out of memory for the plot\n");
        rc = ED_FAILED;
    } else if (plot_write(p, path, 1000, 560, &err) < 0) {
        setup_print_error(&err);
        rc = ED_FAILED;
    }
    plot_free(p);
    return rc;
}

/* A workbench step failed: print why, free all; ED_FAILED. */
static EdStatus failed_all(WbArgs *a, const EdError *err)
{
    setup_print_error(err);
    free_all(a);
    return ED_FAILED;
}

/* ---- output pieces ---- */

static cJSON *figures_json(const WbFigures *f)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "speed_rmse_kmh", ed_json_num_item(f->speed_rmse_kmh, 0));
    cJSON_AddItemToObject(o, "fit_pct", ed_json_num_item(f->fit_pct, 0));
    cJSON_AddItemToObject(o, "time_error_s", ed_json_num_item(f->time_error_s, 0));
    cJSON_AddItemToObject(o, "time_error_pct", ed_json_num_item(f->time_error_pct, 0));
    cJSON_AddItemToObject(o, "fuel_error_l", ed_json_num_item(f->fuel_error_l, 0));
    cJSON_AddItemToObject(o, "fuel_error_pct", ed_json_num_item(f->fuel_error_pct, 0));
    cJSON_AddItemToObject(o, "time_measured_s", ed_json_num_item(f->time_meas_s, 0));
    cJSON_AddItemToObject(o, "time_model_s", ed_json_num_item(f->time_model_s, 0));
    cJSON_AddItemToObject(o, "samples", cJSON_CreateNumber(f->nsamples));
    return o;
}

static void figures_text(FILE *fp, const char *title, const WbFigures *f)
{
    fprintf(fp, "%-8s speed RMSE %.2f km/h   fit %.1f %%   running time %+.1f s (%+.2f %%)", title, f->speed_rmse_kmh,
            f->fit_pct, f->time_error_s, f->time_error_pct);
    if (isfinite(f->fuel_error_l))
        fprintf(fp, "   fuel %+.2f l (%+.2f %%)", f->fuel_error_l, f->fuel_error_pct);
    fputc('\n', fp);
}

/* The fuel block (docs/formats.md `fuel`): the fuel model at the measured states. */
#define F(key, kind, m) ED_JSON_FIELD(WbFuel, key, kind, m)
static const EdJsonField fuel_fields[] = {
    F("error_pct", ED_JSON_NUM, error_pct), F("floor_pct", ED_JSON_NUM, floor_pct), F("model_l", ED_JSON_NUM, model_l),
    F("measured_l", ED_JSON_NUM, measured_l), F("resolution_l", ED_JSON_NUM, resolution_l),
};
#undef F
#define F(key, kind, m) ED_JSON_FIELD(WbFuelBin, key, kind, m)
static const EdJsonField fuel_bin_fields[] = {
    F("model_l", ED_JSON_NUM, model_l), F("measured_l", ED_JSON_NUM, measured_l),
    F("error_pct", ED_JSON_NUM, error_pct), F("floor_l", ED_JSON_NUM, floor_l),
};
static const EdJsonField fuel_notch_fields[] = {F("gear", ED_JSON_INT, gear), F("notch", ED_JSON_INT, notch)};
#undef F

static cJSON *fuel_json(const WbFuel *f)
{
    cJSON *o = cJSON_CreateObject();
    ed_json_put_fields(o, f, fuel_fields, ED_JSON_NFIELDS(fuel_fields), 0, 0);
    cJSON *bn = cJSON_AddArrayToObject(o, "by_notch");
    for (int g = 0; g < 2; g++)
        for (int k = 0; k <= STOCK_NOTCHES; k++) {
            const WbFuelBin *b = &f->by_notch[g][k];
            if (!b->n)
                continue;
            cJSON *x = cJSON_CreateObject();
            ed_json_put_fields(x, b, fuel_notch_fields, ED_JSON_NFIELDS(fuel_notch_fields), 0, 0);
            ed_json_put_fields(x, b, fuel_bin_fields, ED_JSON_NFIELDS(fuel_bin_fields), 0, 0);
            cJSON_AddItemToArray(bn, x);
        }
    ed_json_put_fields(cJSON_AddObjectToObject(o, "idle"), &f->idle, fuel_bin_fields, ED_JSON_NFIELDS(fuel_bin_fields), 0, 0);
    cJSON_AddBoolToObject(o, "mismatch", f->mismatch);
    cJSON_AddStringToObject(o, "where", f->where);
    return o;
}

static void fuel_text(FILE *fp, const WbFuel *f)
{
    fprintf(fp, "\nfuel model at the measured states (the counter's resolution %.3g l; floor: 3 σ):\n", f->resolution_l);
    fprintf(fp, "  gear notch     model l  measured l   model−meas   floor\n");
    for (int g = 0; g < 2; g++)
        for (int k = 0; k <= STOCK_NOTCHES; k++) {
            const WbFuelBin *b = &f->by_notch[g][k];
            if (b->n)
                fprintf(fp, "  %4d %5d  %10.2f  %10.2f   %+7.2f %%   ±%.2f l%s\n", b->gear, b->notch, b->model_l,
                        b->measured_l, b->error_pct, b->floor_l,
                        fabs(b->model_l - b->measured_l) > b->floor_l ? "  beyond the floor" : "");
        }
    if (f->idle.n)
        fprintf(fp, "  at rest     %10.2f  %10.2f   %+7.2f %%   ±%.2f l%s\n", f->idle.model_l, f->idle.measured_l,
                f->idle.error_pct, f->idle.floor_l,
                fabs(f->idle.model_l - f->idle.measured_l) > f->idle.floor_l ? "  beyond the floor" : "");
    fprintf(fp, "  total       %10.2f  %10.2f   %+7.2f %%   ±%.2f %%: %s%s\n", f->model_l, f->measured_l, f->error_pct,
            f->floor_pct, f->mismatch ? "the fuel model is off" : "within the floor",
            f->mismatch && f->where[0] ? " (measured over model: " : "");
    if (f->mismatch && f->where[0])
        fprintf(fp, "%s)\n", f->where);
}

static cJSON *fuel_cand_json(const WbFuelCand *c)
{
    cJSON *x = cJSON_CreateObject();
    cJSON_AddStringToObject(x, "effect", c->def->name);
    cJSON_AddStringToObject(x, "probe", c->probe_text);
    cJSON_AddItemToObject(x, "explained_pct", ed_json_num_item(c->explained_pct, 0));
    cJSON_AddItemToObject(x, "estimate", ed_json_num_item(c->size, 0));
    cJSON_AddItemToObject(x, "estimate_se", ed_json_num_item(c->se, 0));
    cJSON_AddBoolToObject(x, "physical", c->physical);
    cJSON *p = cJSON_AddObjectToObject(x, "params");
    for (int k = 0; k < c->def->nparams; k++)
        cJSON_AddItemToObject(p, c->def->params[k].key, ed_json_num_item(c->inst.p[k], 0));
    return x;
}

static cJSON *where_bins_json(const WbWhereBin *b, int n)
{
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; i < n; i++) {
        if (!b[i].n)
            continue;
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "label", b[i].label);
        if (isfinite(b[i].from) || isinf(b[i].from)) {
            cJSON_AddItemToObject(x, "from", ed_json_num_item(b[i].from, 0));
            cJSON_AddItemToObject(x, "to", ed_json_num_item(b[i].to, 0));
        }
        cJSON_AddNumberToObject(x, "windows", b[i].n);
        cJSON_AddItemToObject(x, "mean_kN", ed_json_num_item(b[i].mean_kN, 0));
        cJSON_AddItemToObject(x, "rms_kN", ed_json_num_item(b[i].rms_kN, 0));
        cJSON_AddItemToObject(x, "t", ed_json_num_item(b[i].t, 0));
        cJSON_AddItemToArray(a, x);
    }
    return a;
}

/* diagnose's `where` (docs/formats.md). */
static cJSON *where_json(const WbWhere *w)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "by_km", where_bins_json(w->by_km, w->nkm));
    cJSON_AddItemToObject(o, "by_speed", where_bins_json(w->by_speed, WB_NBANDS));
    cJSON_AddItemToObject(o, "by_notch", where_bins_json(w->by_notch, w->nnotch));
    cJSON_AddItemToObject(o, "by_altitude", where_bins_json(w->by_altitude, w->nalt));
    cJSON_AddItemToObject(o, "by_gradient", where_bins_json(w->by_gradient, WB_WHERE_GRADE));
    cJSON *c = cJSON_AddArrayToObject(o, "correlates");
    for (int i = 0; i < w->ncorr; i++) {
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "variable", w->corr[i].variable);
        cJSON_AddNumberToObject(x, "r", w->corr[i].r);
        cJSON_AddItemToArray(c, x);
    }
    cJSON_AddStringToObject(o, "summary", w->summary);
    return o;
}

/* A where table as text; with most > 0 only the bins named (|t| ≥ thr) and the `most` largest |t|. */
static void where_bins_text(FILE *fp, const char *title, const WbWhereBin *b, int n, double thr, int most)
{
    double cut = 0;
    if (most > 0 && n > most) { /* the most-th largest |t| */
        double top[16] = {0};
        for (int i = 0; i < n; i++) {
            double t = b[i].n ? fabs(b[i].t) : 0;
            for (int k = 0; k < most && k < 16; k++)
                if (t > top[k]) {
                    memmove(top + k + 1, top + k, (size_t)(most - k - 1) * sizeof *top);
                    top[k] = t;
                    break;
                }
        }
        cut = top[most - 1];
    }
    fprintf(fp, "  %s%s:\n", title, cut > 0 ? " (the bins that stand out most)" : "");
    for (int i = 0; i < n; i++)
        if (b[i].n && (cut == 0 || fabs(b[i].t) >= fmin(cut, thr)))
            fprintf(fp, "    %-22s %5d windows  mean %+6.2f kN  rms %5.2f kN  t %+6.1f%s\n", b[i].label, b[i].n,
                    b[i].mean_kN, b[i].rms_kN, b[i].t, fabs(b[i].t) >= thr ? "  <" : "");
}

static void where_text(FILE *fp, const WbWhere *w)
{
    fprintf(fp, "\nwhere it fails (residual force per 4 s window, + = the real train pulls harder; < : named):\n");
    where_bins_text(fp, "by km (t: robust z against every km's mean)", w->by_km, w->nkm, WB_WHERE_KM_Z, 5);
    where_bins_text(fp, "by speed", w->by_speed, WB_NBANDS, WB_WHERE_T, 0);
    where_bins_text(fp, "by notch", w->by_notch, w->nnotch, WB_WHERE_T, 0);
    where_bins_text(fp, "by altitude", w->by_altitude, w->nalt, WB_WHERE_T, 0);
    where_bins_text(fp, "by gradient", w->by_gradient, WB_WHERE_GRADE, WB_WHERE_T, 0);
    fprintf(fp, "  the residual follows (Pearson r):");
    for (int i = 0; i < w->ncorr && i < 4; i++)
        fprintf(fp, "%s %s %+.2f", i ? "," : "", w->corr[i].variable, w->corr[i].r);
    fprintf(fp, "\n  in short: %s\n", w->summary[0] ? w->summary : "no bin stands out");
}

static void model_text(FILE *fp, const SimOptions *o)
{
    fprintf(fp, "model effects:");
    if (o->effects.n == 0)
        fprintf(fp, " none");
    for (int i = 0; i < o->effects.n; i++) {
        char b[200];
        effect_format(&o->effects.e[i], b, sizeof b);
        fprintf(fp, " %s%s%s", o->effects.e[i].def->name, b[0] ? "=" : "", b);
    }
    fprintf(fp, "   (Δx %g km, %d mass points)\n", o->dx_km, o->nx);
}

/* ---- plots ---- */

/* Tunnels, and only the curves that matter (wb_curve_matters_m: on a real line nearly the whole
 * axis is curved, most of it at radii whose resistance is a few per cent of the train's). */
static void add_track(Plot *p, const Wb *wb)
{
    const Line *l = wb->line;
    double rc = wb_curve_matters_m(wb->stock);
    char label[64];
    snprintf(label, sizeof label, "curve R < %.0f m", rc);
    for (int i = 0; i < l->ntunnels; i++)
        plot_span(p, l->tunnels[i].from_km, l->tunnels[i].to_km, PLOT_TUNNEL, "tunnel");
    for (int i = 0; i < l->ncurves; i++)
        if (l->curves[i].radius_m > 0 && l->curves[i].radius_m < rc)
            plot_span(p, l->curves[i].from_km, l->curves[i].to_km, PLOT_CURVE, label);
}

/* A y range for an error panel that a few spikes do not set (plot_robust_range), fixed on
 * panel k of p from y[0…n−1] and y2 (when not NULL). */
static void robust_y(Plot *p, int k, const double *y, const double *y2, int n)
{
    double *v = malloc((size_t)(2 * n + 1) * sizeof *v);
    int m = 0;
    if (!v)
        return;
    for (int i = 0; i < n; i++) {
        v[m++] = y[i];
        if (y2)
            v[m++] = y2[i];
    }
    PlotAxes a = {0};
    plot_robust_range(v, m, &a.y0[0], &a.y1[0]);
    if (a.y1[0] > a.y0[0])
        plot_axes(p, k, &a);
    free(v);
}

/* Per-row km / speed / error arrays with NAN between sections. */
static void rows_xy(const Wb *wb, const double *model, int what, double *x, double *y)
{
    for (int i = 0; i < wb->lg->n; i++)
        x[i] = y[i] = NAN;
    for (int k = 0; k < wb->nsec; k++)
        for (int i = wb->sec[k].i0; i <= wb->sec[k].i1; i++) {
            x[i] = wb->km[i];
            double vm = wb->lg->rows[i].speed_kmh;
            y[i] = what == 0 ? vm : what == 1 ? model[i] : model[i] - vm;
        }
    for (int k = 0; k + 1 < wb->nsec; k++)
        if (wb->sec[k].i1 < wb->lg->n)
            y[wb->sec[k].i1] = NAN; /* break the line at each stop */
}

static EdStatus write_plot(const char *path, const Wb *wb, const char *title, const WbRun *before, const WbRun *after)
{
    int n = wb->lg->n;
    double *x = malloc((size_t)n * sizeof *x), *y = malloc((size_t)n * sizeof *y);
    Plot *p = plot_new(title, "km");
    int ok = x && y && p;
    if (!ok)
        goto done;
    int top = plot_panel(p, "speed km/h", 2.2), bot = plot_panel(p, "model - measured km/h", 1.0);
    add_track(p, wb);
    rows_xy(wb, before->v_model_kmh, 0, x, y);
    plot_line(p, top, "measured", x, y, n, 0x202020, 1.0, 0);
    rows_xy(wb, before->v_model_kmh, 1, x, y);
    plot_line(p, top, after ? "model before" : "model", x, y, n, after ? 0xd62728 : 0x1f77b4, 1.0, after != NULL);
    rows_xy(wb, before->v_model_kmh, 2, x, y);
    plot_line(p, bot, after ? "before" : "error", x, y, n, after ? 0xd62728 : 0x1f77b4, 1.0, 0);
    double *y2 = NULL;
    if (after) {
        rows_xy(wb, after->v_model_kmh, 1, x, y);
        plot_line(p, top, "model after fit", x, y, n, 0x2ca02c, 1.2, 0);
        y2 = malloc((size_t)n * sizeof *y2);
        rows_xy(wb, after->v_model_kmh, 2, x, y2 ? y2 : y);
        plot_line(p, bot, "after", x, y2 ? y2 : y, n, 0x2ca02c, 1.0, 0);
    }
    rows_xy(wb, before->v_model_kmh, 2, x, y);
    robust_y(p, bot, y, y2, n);
    free(y2);
done:
    free(x);
    free(y);
    return plot_finish(p, ok, path);
}

/* ---- compare ---- */

/* An error table as JSON: [{band|feature, (from_kmh, to_kmh,) samples, rmse_kmh, mean_error_kmh}]. */
static cJSON *bins_json(const WbBin *b, int n, int speed)
{
    cJSON *a = cJSON_CreateArray();
    for (int q = 0; q < n; q++) {
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, speed ? "band" : "feature", b[q].label);
        if (speed) {
            cJSON_AddNumberToObject(x, "from_kmh", b[q].from);
            cJSON_AddItemToObject(x, "to_kmh", ed_json_num_item(b[q].to, 0));
        }
        cJSON_AddNumberToObject(x, "samples", b[q].n);
        cJSON_AddItemToObject(x, "rmse_kmh", ed_json_num_item(b[q].rmse_kmh, 0));
        cJSON_AddItemToObject(x, "mean_error_kmh", ed_json_num_item(b[q].mean_kmh, 0));
        if (!speed)
            cJSON_AddItemToObject(x, "growth_kmh_per_km", ed_json_num_item(b[q].grow_kmh_per_km, 0));
        cJSON_AddItemToArray(a, x);
    }
    return a;
}

static void bins_text(FILE *fp, const char *by, const WbBin *b, int n, int growth)
{
    fprintf(fp, "\n%-30s samples   speed RMSE   mean model−meas%s\n", by,
            growth ? "   error growth there (the cause, not the carried)" : "");
    for (int q = 0; q < n; q++) {
        if (b[q].n == 0) {
            fprintf(fp, "  %-28s %5d\n", b[q].label, 0);
            continue;
        }
        fprintf(fp, "  %-28s %5d   %6.2f km/h   %+6.2f km/h", b[q].label, b[q].n, b[q].rmse_kmh, b[q].mean_kmh);
        if (growth && isfinite(b[q].grow_kmh_per_km))
            fprintf(fp, "     %+6.2f km/h per km over %.1f km", b[q].grow_kmh_per_km, b[q].grow_km);
        fputc('\n', fp);
    }
}

typedef struct TraceCtx { FILE *fp; } TraceCtx;

static EdStatus write_trace(const char *path, const Wb *wb, const WbRun *run)
{
    FILE *fp = fopen(path, "w");
    if (!fp) {
        fprintf(stderr, "%s: cannot write: %s\n", path, strerror(errno));
        return ED_FAILED;
    }
    outfmt_provenance(fp, wb->line->id, wb->stock->id,
                      "a measured run and the model's replay, row by row (compare --trace: docs/workbench.md)");
    fprintf(fp, "section,time_s,km,notch,speed_kmh,model_speed_kmh,error_kmh,model_time_error_s\n");
    for (int k = 0; k < wb->nsec; k++)
        for (int i = wb->sec[k].i0; i <= wb->sec[k].i1; i++) {
            const MlogRow *r = &wb->lg->rows[i];
            fprintf(fp, "%d,%g,%.4f,%g,%.2f,%.2f,%.2f,", k + 1, r->time_s, wb->km[i], r->notch, r->speed_kmh,
                    run->v_model_kmh[i], run->v_model_kmh[i] - r->speed_kmh);
            if (isfinite(run->dt_model_s[i]))
                fprintf(fp, "%.2f\n", run->dt_model_s[i]);
            else
                fprintf(fp, "\n");
        }
    return close_written(fp, path);
}

/* compare --json: a worst stretch's figures, in the order written (then its features) */
#define WF(key, m) ED_JSON_FIELD(WbStretch, key, ED_JSON_NUM, m)
static const EdJsonField worst_fields[] = {WF("from_km", from_km), WF("to_km", to_km),
                                           WF("mean_error_kmh", mean_error_kmh)};
#undef WF

/* compare: WbArgs parsed and loaded (start); frees them (free_all) */
static EdStatus compare(WbArgs *a)
{
    EdStatus rc;
    WbRun run;
    EdError err;
    if (wb_replay(&a->wb, NULL, 1, &run, NULL, NULL, &err) < 0)
        return failed_all(a, &err);
    const Wb *wb = &a->wb;
    if (a->json) {
        cJSON *o = figures_json(&run.fig);
        cJSON *w = cJSON_AddArrayToObject(o, "worst");
        for (int i = 0; i < run.nworst; i++) {
            cJSON *s = cJSON_CreateObject();
            ed_json_put_fields(s, &run.worst[i], worst_fields, ED_JSON_NFIELDS(worst_fields), 1, 0);
            cJSON *f = cJSON_AddArrayToObject(s, "features");
            for (int q = 0; q < run.worst[i].nfeatures; q++)
                cJSON_AddItemToArray(f, cJSON_CreateString(run.worst[i].features[q]));
            cJSON_AddItemToArray(w, s);
        }
        cJSON *ss = cJSON_AddArrayToObject(o, "sections");
        for (int k = 0; k < wb->nsec; k++) {
            cJSON *s = cJSON_CreateObject();
            cJSON_AddNumberToObject(s, "from_km", wb->sec[k].from_km);
            cJSON_AddNumberToObject(s, "to_km", wb->sec[k].to_km);
            cJSON_AddNumberToObject(s, "time_measured_s", wb->sec[k].t_meas_s);
            cJSON_AddNumberToObject(s, "time_error_s", run.sec[k].t_model_s - wb->sec[k].t_meas_s);
            cJSON_AddNumberToObject(s, "speed_rmse_kmh", run.sec[k].rmse_kmh);
            cJSON_AddItemToObject(s, "fuel_error_l",
                                  ed_json_num_item(run.sec[k].fuel_model_l - wb->sec[k].fuel_meas_l, 0));
            cJSON_AddItemToArray(ss, s);
        }
        WbBin band[WB_NBANDS], feat[WB_NFEATURES];
        wb_error_tables(wb, &run, band, feat);
        cJSON_AddItemToObject(o, "by_speed", bins_json(band, WB_NBANDS, 1));
        cJSON_AddItemToObject(o, "by_feature", bins_json(feat, WB_NFEATURES, 0));
        WbFuel fu;
        if (wb_fuel_check(wb, NULL, &fu) == 0)
            cJSON_AddItemToObject(o, "fuel", fuel_json(&fu));
        cJSON *lg = cJSON_AddObjectToObject(o, "log");
        cJSON_AddNumberToObject(lg, "gaps", a->lg.gaps);
        cJSON_AddNumberToObject(lg, "repeated_timestamps", a->lg.repeats);
        cJSON_AddNumberToObject(lg, "gps_jumps", a->lg.jumps);
        cJSON_AddStringToObject(lg, "notes", a->lg.notes);
        cJSON_AddNumberToObject(lg, "rows", (double)a->lg.rows_read);
        cJSON_AddNumberToObject(lg, "samples_kept", a->lg.n);
        cJSON_AddNumberToObject(lg, "thinned", (double)a->lg.thinned);
        cJSON_AddNumberToObject(lg, "folded_at_rest", (double)a->lg.collapsed);
        ed_json_print(o);
    } else {
        if (a->lg.rows_read != a->lg.n)
            printf("%s on %s, %s: %d samples kept of %lld rows, %d sections between stops\n", a->log, a->rs.line.name,
                   a->rs.stock.name, a->lg.n, a->lg.rows_read, wb->nsec);
        else
            printf("%s on %s, %s: %d samples, %d sections between stops\n", a->log, a->rs.line.name,
                   a->rs.stock.name, a->lg.n, wb->nsec);
        model_text(stdout, &a->rs.opt);
        figures_text(stdout, "overall", &run.fig);
        printf("\nsection            km        measured    model−meas   speed RMSE   fuel model−meas\n");
        for (int k = 0; k < wb->nsec; k++) {
            printf("  %2d  %6.2f–%-6.2f   %7.0f s   %+8.1f s   %7.2f km/h", k + 1, wb->sec[k].from_km,
                   wb->sec[k].to_km, wb->sec[k].t_meas_s, run.sec[k].t_model_s - wb->sec[k].t_meas_s,
                   run.sec[k].rmse_kmh);
            if (a->lg.has_fuel)
                printf("   %+.2f l", run.sec[k].fuel_model_l - wb->sec[k].fuel_meas_l);
            if (run.sec[k].status == 1)
                printf("   (model stalled)");
            printf("\n");
        }
        WbBin band[WB_NBANDS], feat[WB_NFEATURES];
        wb_error_tables(wb, &run, band, feat);
        bins_text(stdout, "error by measured speed", band, WB_NBANDS, 0);
        bins_text(stdout, "error by feature (at the head)", feat, WB_NFEATURES, 1);
        WbFuel fu;
        if (wb_fuel_check(wb, NULL, &fu) == 0)
            fuel_text(stdout, &fu);
        printf("\nwhere the model fails (mean model − measured speed):\n");
        if (run.nworst == 0)
            printf("  nowhere by more than 0.05 km/h on average\n");
        for (int i = 0; i < run.nworst; i++) {
            printf("  km %6.2f–%-6.2f %+6.2f km/h  ", run.worst[i].from_km, run.worst[i].to_km,
                   run.worst[i].mean_error_kmh);
            for (int q = 0; q < run.worst[i].nfeatures; q++)
                printf("%s%s", q ? ", " : "", run.worst[i].features[q]);
            printf("\n");
        }
        printf("\nnext: ecodrive diagnose %s --line %s --stock %s\n", a->log, a->rs.line_arg, a->rs.stock_arg);
    }
    rc = ED_DONE;
    if (a->trace && write_trace(a->trace, wb, &run) != ED_GO_ON)
        rc = ED_FAILED;
    if (a->plot && write_plot(a->plot, wb, "compare: measured and model speed", &run, NULL) != ED_GO_ON)
        rc = ED_FAILED;
    wb_run_free(&run);
    free_all(a);
    return rc;
}

EdStatus cmd_compare(int argc, char **argv) { return start_then("compare", compare_help, argc, argv, compare); }

/* ---- diagnose ---- */

/* diagnose --plot: the residual force per window along km (tunnels and curves shaded) and,
 * below, the windows that support each of the leading testable candidates (one row each). */
static EdStatus diagnose_plot(const char *path, const Wb *wb, const WbDiagnosis *d)
{
    int n = d->nwindows;
    double *y = malloc((size_t)(n > 0 ? n : 1) * sizeof *y);
    char title[256];
    snprintf(title, sizeof title, "diagnose: residual force, verdict %s", d->verdict);
    Plot *p = plot_new(title, "km");
    int ok = y && p;
    if (!ok)
        goto done;
    int top = plot_panel(p, "residual force kN (real - model)", 2.0), bot = plot_panel(p, "supporting windows", 1.0);
    add_track(p, wb);
    plot_line(p, top, "residual per 4 s window", d->win_km, d->win_res_kN, n, 0x909090, 0.6, 0);
    for (int i = 0; i < n; i++) { /* a running mean over ±5 windows (≈ ±20 s): where it fails */
        double sum = 0;
        int m = 0;
        for (int q = i - 5; q <= i + 5; q++)
            if (q >= 0 && q < n)
                sum += d->win_res_kN[q], m++;
        y[i] = sum / m;
    }
    plot_line(p, top, "mean over 11 windows", d->win_km, y, n, 0x000000, 1.6, 0);
    robust_y(p, top, d->win_res_kN, NULL, n);
    static const unsigned colours[] = {0xd62728, 0x1f77b4, 0x2ca02c, 0x9467bd, 0xff7f0e};
    int shown = 0;
    for (int c = 0; c < d->ncand && shown < 5; c++) {
        const WbCandidate *cd = &d->cand[c];
        int bit = effect_index(cd->def);
        if (!cd->testable || bit < 0 || bit >= 32)
            continue;
        for (int i = 0; i < n; i++)
            y[i] = d->win_support[i] & (1u << bit) ? (double)(5 - shown) : NAN;
        char label[96];
        snprintf(label, sizeof label, "%s (%.1f %%%s)", cd->def->name, cd->explained_pct, cd->selected ? ", entered" : "");
        plot_line(p, bot, label, d->win_km, y, n, colours[shown], 4.0, 0);
        shown++;
    }
done:
    free(y);
    return plot_finish(p, ok, path);
}

/* diagnose --exclude: every name an effect (then copied to the workbench): ED_GO_ON, else
 * ED_BAD_USAGE after naming the first unknown one. */
static EdStatus diagnose_exclude(WbArgs *a)
{
    if (!a->exclude)
        return ED_GO_ON;
    char buf[256], *save = NULL;
    ed_strlcpy(buf, a->exclude, sizeof buf);
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save))
        if (!effect_find(t)) {
            fprintf(stderr, "ecodrive diagnose: --exclude: unknown effect '%s'\n", t);
            return ED_BAD_USAGE;
        }
    ed_strlcpy(a->wb.exclude, a->exclude, sizeof a->wb.exclude);
    return ED_GO_ON;
}

/* diagnose --json: one candidate of the ranking, its test, size, mimics and support. */
static cJSON *candidate_json(const WbCandidate *cd)
{
    cJSON *e = cJSON_CreateObject();
    cJSON_AddStringToObject(e, "effect", cd->def->name);
    cJSON_AddNumberToObject(e, "explained_pct", cd->explained_pct);
    cJSON_AddItemToObject(e, "estimate", ed_json_num_item(cd->estimate[0], 0));
    cJSON_AddItemToObject(e, "estimate_se", ed_json_num_item(cd->se[0], 0));
    cJSON *es = cJSON_AddArrayToObject(e, "estimates");
    for (int q = 0; q < cd->ncols && q < 4; q++)
        cJSON_AddItemToArray(es, ed_json_num_item(cd->estimate[q], 0));
    cJSON_AddStringToObject(e, "probe", cd->probe);
    cJSON_AddNumberToObject(e, "F", cd->F);
    cJSON_AddNumberToObject(e, "p", cd->p);
    cJSON_AddBoolToObject(e, "significant", cd->selected);
    cJSON_AddBoolToObject(e, "testable", cd->testable);
    if (!cd->testable)
        cJSON_AddStringToObject(e, "untestable_why", cd->untestable_why);
    cJSON *mi = cJSON_AddArrayToObject(e, "mimics"); /* effects this log cannot tell from it */
    for (int q = 0; effect_registry[q] && q < 32; q++)
        if (cd->mimics & (1u << q))
            cJSON_AddItemToArray(mi, cJSON_CreateString(effect_registry[q]->name));
    cJSON_AddBoolToObject(e, "physical", cd->physical);
    cJSON *su = cJSON_AddObjectToObject(e, "support");
    cJSON_AddNumberToObject(su, "windows", cd->support_windows);
    cJSON_AddNumberToObject(su, "stretches", cd->support_stretches);
    cJSON_AddNumberToObject(su, "km", cd->support_km);
    cJSON_AddItemToObject(su, "speed_min_kmh", ed_json_num_item(cd->support_vmin_kmh, 0));
    cJSON_AddItemToObject(su, "speed_max_kmh", ed_json_num_item(cd->support_vmax_kmh, 0));
    return e;
}

/* diagnose --json, the verdict's part into o: the verdict and its side, the fuel check and
 * its ranking, where it fails, the noise floor and the effects screened by a fit. */
static void verdict_json(cJSON *o, const WbVerdict *v)
{
    cJSON_AddStringToObject(o, "verdict", v->verdict);
    cJSON_AddStringToObject(o, "side", v->side);
    cJSON_AddStringToObject(o, "motion_verdict", v->d.verdict);
    if (v->contradicted || v->unconfirmed)
        cJSON_AddStringToObject(o, "set_aside", (v->contradicted ? v->contradicted : v->unconfirmed)->name);
    if (v->has_fuel)
        cJSON_AddItemToObject(o, "fuel", fuel_json(&v->fuel));
    cJSON *fc = cJSON_AddArrayToObject(o, "fuel_ranking");
    for (int q = 0; q < v->nfc; q++)
        cJSON_AddItemToArray(fc, fuel_cand_json(&v->fc[q]));
    if (v->has_where)
        cJSON_AddItemToObject(o, "where", where_json(&v->where));
    cJSON_AddItemToObject(o, "floor_kmh", ed_json_num_item(v->floor_kmh, 0));
    cJSON_AddItemToObject(o, "speed_rmse_kmh", ed_json_num_item(v->rmse_kmh, 0));
    cJSON_AddItemToObject(o, "floor_ratio", ed_json_num_item(v->ratio, 0));
    cJSON_AddBoolToObject(o, "near_floor", isfinite(v->ratio) && !v->far);
    cJSON *sc = cJSON_AddArrayToObject(o, "screened");
    for (int q = 0; q < v->nscr; q++) {
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "effect", v->scr[q].def->name);
        cJSON_AddItemToObject(x, "speed_rmse_kmh", ed_json_num_item(v->scr[q].rmse_kmh, 0));
        cJSON_AddStringToObject(x, "effects_line", v->scr[q].line);
        cJSON_AddItemToArray(sc, x);
    }
}

/* diagnose --json, the motion screen's part into o: the ranking, the untestable, the data
 * warnings, what the log covers, the multiple testing and the residual. */
static void motion_json(cJSON *o, const WbDiagnosis *d)
{
    cJSON *r = cJSON_AddArrayToObject(o, "ranking");
    for (int c = 0; c < d->ncand; c++)
        cJSON_AddItemToArray(r, candidate_json(&d->cand[c]));
    cJSON *un = cJSON_AddArrayToObject(o, "untestable");
    for (int c = 0; c < d->ncand; c++)
        if (!d->cand[c].testable)
            cJSON_AddItemToArray(un, cJSON_CreateString(d->cand[c].def->name));
    cJSON *dw = cJSON_AddArrayToObject(o, "data_warnings");
    for (int q = 0; q < d->nwarn; q++) {
        const WbDataWarning *w = &d->warn[q];
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "kind", w->kind);
        cJSON_AddStringToObject(x, "message", w->message);
        cJSON_AddNumberToObject(x, "value", w->value);
        cJSON_AddItemToArray(dw, x);
    }
    cJSON_AddBoolToObject(o, "defective", d->defective);
#define S(key, kind, m) ED_JSON_FIELD(WbDiagnosis, key, kind, m)
    static const EdJsonField support[] = {
        S("starts", ED_JSON_INT, starts), S("tunnel_km", ED_JSON_NUM, tunnel_km), S("curve_km", ED_JSON_NUM, curve_km),
        S("speed_min_kmh", ED_JSON_NUM, vmin_kmh), S("speed_max_kmh", ED_JSON_NUM, vmax_kmh),
    };
#undef S
    ed_json_put_fields(cJSON_AddObjectToObject(o, "support"), d, support, ED_JSON_NFIELDS(support), 0, 0);
    char mt[160];
    snprintf(mt, sizeof mt, "Holm-Bonferroni, family-wise alpha %g over %d testable candidates", WB_FAMILY_ALPHA,
             d->ntestable);
    cJSON_AddStringToObject(o, "multiple_testing", mt);
    cJSON_AddNumberToObject(o, "windows", d->nwindows);
    cJSON_AddNumberToObject(o, "residual_rms_kN", d->residual_rms_kN);
    cJSON_AddNumberToObject(o, "residual_mean_kN", d->residual_mean_kN);
}

/* diagnose's text, the motion screen: the windows, the model, the data warnings, what the log
 * covers, the residual and the table of candidates. */
static void motion_text(const WbArgs *a, const WbDiagnosis *d)
{
    printf("%s: residual force over %d windows of 4 s (speed smoothed by a local quadratic over ±%g s)\n", a->log,
           d->nwindows, d->smooth_halfwidth_s);
    model_text(stdout, &a->rs.opt);
    for (int q = 0; q < d->nwarn; q++)
        printf("data warning (%s): %s\n", d->warn[q].kind, d->warn[q].message);
    printf("log covers: %d start%s from rest, %.1f tunnel km, %.1f curve km, %.0f-%.0f km/h\n", d->starts,
           d->starts == 1 ? "" : "s", d->tunnel_km, d->curve_km, d->vmin_kmh, d->vmax_kmh);
    printf("residual: rms %.2f kN, mean %+.2f kN (positive: the real train pulls harder than the model)\n\n",
           d->residual_rms_kN, d->residual_mean_kN);
    printf("  effect     explains     F        p        size (× probe)       support (windows/stretches, km/h)   probe\n");
    for (int c = 0; c < d->ncand; c++) {
        const WbCandidate *cd = &d->cand[c];
        char sup[64];
        if (cd->support_windows > 0)
            snprintf(sup, sizeof sup, "%4d/%-3d %3.0f-%3.0f", cd->support_windows, cd->support_stretches,
                     cd->support_vmin_kmh, cd->support_vmax_kmh);
        else
            snprintf(sup, sizeof sup, "%4d", 0);
        if (!cd->testable)
            printf("  %-9s      untestable (%s)%*s %-20s  %s\n", cd->def->name, cd->untestable_why,
                   (int)(strlen(cd->untestable_why) < 20 ? 20 - strlen(cd->untestable_why) : 0), "", sup, cd->probe);
        else {
            printf("  %-9s %6.1f %%  %8.1f  %8.2g   %6.2f ± %-5.2f %s%s %-20s  %s\n", cd->def->name,
                   cd->explained_pct, cd->F, cd->p, cd->estimate[0], cd->se[0], cd->selected ? "*" : " ",
                   cd->physical ? " " : "!", sup, cd->probe);
            /* every probe column of a multi-column effect (wind: north, east; Davis: A, B, C) */
            for (int q = 1; q < cd->ncols && q < 4; q++)
                printf("  %-9s   column %d                      %6.2f ± %-5.2f\n", "", q + 1, cd->estimate[q],
                       cd->se[q]);
        }
    }
    printf("  (* entered: physical, p under Holm-Bonferroni at family-wise %g over %d testable, >= 4 %% of the "
           "residual; ! a size no real train has)\n",
           WB_FAMILY_ALPHA, d->ntestable);
}

/* diagnose's text, the fuel side: the fuel check and the fuel-side candidates. */
static void fuel_side_text(const WbVerdict *v)
{
    if (v->has_fuel)
        fuel_text(stdout, &v->fuel);
    if (v->nfc > 0) {
        printf("fuel-side candidates (each fitted alone to the fuel residual of every interval):\n");
        for (int q = 0; q < v->nfc; q++)
            printf("  %-10s explains %5.1f %%  size %6.2f ± %-5.2f %s  %s = %.4g   (probe %s)\n", v->fc[q].def->name,
                   v->fc[q].explained_pct, v->fc[q].size, v->fc[q].se, v->fc[q].physical ? " " : "!",
                   v->fc[q].param_key ? v->fc[q].param_key : "-",
                   v->fc[q].param_key ? v->fc[q].inst.p[effect_param_index(v->fc[q].def, v->fc[q].param_key)] : NAN,
                   v->fc[q].probe_text);
    }
}

/* diagnose's text, the verdict: what was set aside, where it fails, what it cannot be told
 * from, the speed error against the floor, the effects screened by a fit, and what next. */
static void verdict_text(const WbArgs *a, const WbVerdict *v)
{
    const WbDiagnosis *d = &v->d;
    printf("\nverdict: %s   (%s)\n", v->verdict, v->side);
    if (v->contradicted)
        printf("(the motion screen alone says %s, but at that size it would put the fuel model, right as it "
               "is, off: set aside)\n", v->contradicted->name);
    else if (v->unconfirmed)
        printf("(the motion screen alone says %s, but its fit is rejected (at a bound, or no gain): set aside)\n",
               v->unconfirmed->name);
    else if (strcmp(v->verdict, d->verdict) && strcmp(d->verdict, "none"))
        printf("(the motion screen alone says %s: the fuel column tells them apart)\n", d->verdict);
    if (v->has_where)
        where_text(stdout, &v->where);
    char mn[160];
    if (!strcmp(v->verdict, d->verdict) && strcmp(d->verdict, "none") && d->cand[0].mimics)
        printf("not separable on this log: %s reproduces the signature of %s (R² ≥ %g): a fit of %s may be "
               "that, not %s\n",
               d->verdict, effect_mask_names(d->cand[0].mimics, mn, sizeof mn), WB_MIMIC_R2, d->verdict, d->verdict);
    if (isfinite(v->ratio))
        printf("speed error left %.2f km/h = %.2f × the log's noise floor %.2f km/h%s\n", v->rmse_kmh, v->ratio,
               v->floor_kmh, v->far ? "" : ": near it, nothing more this log can show");
    if (v->nscr > 0) {
        printf("far above the floor and no candidate qualifies: each screened by a fit (speed RMSE after):\n");
        for (int q = 0; q < v->nscr; q++)
            printf("  %-9s %6.2f km/h  (%.2f × floor)   %s\n", v->scr[q].def->name, v->scr[q].rmse_kmh,
                   v->scr[q].rmse_kmh / v->floor_kmh, v->scr[q].line);
    }
    if (d->defective)
        printf("(the log is defective: see the data warnings above; fix or correct the recording before "
               "diagnosing physics)\n");
    else if (!strcmp(v->verdict, "unexplained"))
        printf("nothing in the library closes it: the tables above say where the residual is and what it "
               "follows;\nwrite the effect (docs/workbench.md, \"Adding an effect\"), rebuild, and fit it\n");
    else if (strcmp(v->verdict, "none"))
        printf("next: ecodrive fit %s --line %s --stock %s --effect %s\n", a->log, a->rs.line_arg, a->rs.stock_arg,
               v->verdict);
    else
        printf("(no testable candidate explains a significant share with a physically possible size)\n");
}

/* diagnose: WbArgs parsed and loaded (start); frees them (free_all) */
static EdStatus diagnose(WbArgs *a)
{
    WbVerdict v;
    EdError err;
    EdStatus rc = diagnose_exclude(a);
    if (rc != ED_GO_ON) {
        free_all(a);
        return rc;
    }
    if (wb_verdict(&a->wb, &v, &err) < 0)
        return failed_all(a, &err);
    rc = ED_DONE;
    if (a->plot && diagnose_plot(a->plot, &a->wb, &v.d) != ED_GO_ON)
        rc = ED_FAILED;
    else if (a->json) {
        cJSON *o = cJSON_CreateObject();
        verdict_json(o, &v);
        motion_json(o, &v.d);
        ed_json_print(o);
    } else {
        motion_text(a, &v.d);
        fuel_side_text(&v);
        verdict_text(a, &v);
    }
    wb_verdict_free(&v);
    free_all(a);
    return rc;
}

EdStatus cmd_diagnose(int argc, char **argv) { return start_then("diagnose", diagnose_help, argc, argv, diagnose); }

/* ---- fit ---- */

/* Keys given in "NAME=K:V,…" (or the first parameter for a bare value) as "k1,k2". */
static void given_keys(const EffectInst *e, const char *arg, char *out, size_t n)
{
    out[0] = '\0';
    const char *eq = strchr(arg, '=');
    if (!eq || !eq[1])
        return;
    if (!strchr(eq + 1, ':')) {
        if (e->def->nparams > 0)
            ed_strlcpy(out, e->def->params[0].key, n);
        return;
    }
    for (int i = 0; i < e->def->nparams; i++) {
        char pat[64];
        snprintf(pat, sizeof pat, "%s:", e->def->params[i].key);
        const char *s = strstr(eq + 1, pat);
        if (s && (s == eq + 1 || s[-1] == ',')) {
            size_t len = strlen(out);
            snprintf(out + len, n - len, "%s%s", len ? "," : "", e->def->params[i].key);
        }
    }
}

/* --write DIR (issue 14, finding 7: onto the stock it read it used to truncate every
 * file, exit 0).  Refused with exit 2 before anything is fitted: DIR the stock's own
 * directory or one resolving to it (symlinks, `./`, trailing slashes: the same device and
 * inode), DIR an existing file, DIR an existing directory that is not empty. */
static EdStatus check_write_dir(const char *cmd, const char *opt, const char *dir, const Stock *st)
{
    struct stat sd, ss;
    if (stat(dir, &sd) != 0)
        return errno == ENOENT ? ED_GO_ON : (fprintf(stderr, "ecodrive %s: %s %s: %s\n", cmd, opt, dir, strerror(errno)),
                                             ED_BAD_USAGE);
    if (stat(st->dir, &ss) == 0 && sd.st_dev == ss.st_dev && sd.st_ino == ss.st_ino) {
        fprintf(stderr, "ecodrive %s: %s %s is the stock directory it read (%s): give a new directory\n", cmd, opt, dir,
                st->dir);
        return ED_BAD_USAGE;
    }
    if (!S_ISDIR(sd.st_mode)) {
        fprintf(stderr, "ecodrive %s: %s %s exists and is not a directory\n", cmd, opt, dir);
        return ED_BAD_USAGE;
    }
    DIR *d = opendir(dir);
    struct dirent *de;
    int empty = d != NULL;
    while (d && (de = readdir(d)))
        if (strcmp(de->d_name, ".") && strcmp(de->d_name, ".."))
            empty = 0;
    if (d)
        closedir(d);
    if (!empty) {
        fprintf(stderr, "ecodrive %s: %s %s exists and is not empty: give a new directory (nothing is written over)\n",
                cmd, opt, dir);
        return ED_BAD_USAGE;
    }
    return ED_GO_ON;
}

/* Remove the temporary directory tmp and the files in it. */
/* --write / --out: the stock copy with the fitted [effects] (stock.h stock_write_copy). */
static EdStatus write_stock(const Stock *st, const char *dir, const EffectSet *set, const char *by)
{
    EdError err;
    if (stock_write_copy(st, dir, set, by, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    return ED_GO_ON;
}

/* ---- joint fits (issue 14 part B) ---- */

static cJSON *params_json(const EffectInst *e)
{
    cJSON *p = cJSON_CreateObject();
    for (int i = 0; i < e->def->nparams; i++) {
        const EffectParam *pp = &e->def->params[i];
        if (pp->names)
            cJSON_AddStringToObject(p, pp->key, pp->names[(int)e->p[i]]);
        else
            cJSON_AddItemToObject(p, pp->key, ed_json_num_item(e->p[i], 0));
    }
    return p;
}

static cJSON *warnings_json(const WbFitWarning *warn, int n)
{
    cJSON *w = cJSON_CreateArray();
    for (int q = 0; q < n; q++) {
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "kind", warn[q].kind);
        cJSON_AddStringToObject(x, "message", warn[q].message);
        cJSON_AddItemToArray(w, x);
    }
    return w;
}

/* The effects of the stock's [effects] (names), to refit jointly. */
static int stock_effect(const Stock *st, const char *name)
{
    SimOptions o;
    char why[256];
    sim_options_default(&o);
    if (sim_options_stock_effects(&o, st, why, sizeof why) < 0)
        return 0;
    return effects_get(&o.effects, name) != NULL;
}

static int add_hold(void *ctx, const char *arg)
{
    WbArgs *a = ctx;
    if (!effect_find(arg)) {
        fprintf(stderr, "ecodrive: --hold %s: no such effect (ecodrive effects lists them)\n", arg);
        return -1;
    }
    size_t n = strlen(a->hold);
    if (n + strlen(arg) + 2 > sizeof a->hold) {
        fprintf(stderr, "ecodrive: too many --hold\n");
        return -1;
    }
    snprintf(a->hold + n, sizeof a->hold - n, "%s%s", n ? "," : "", arg);
    return 0;
}

/* fit: the effect to fit, the effects refitted jointly with it, and the fit. */
typedef struct FitJob {
    const char *farg;             /* the last --effect: the one to fit */
    EffectInst start;             /* its starting point */
    char pinned[256];             /* its parameters given as K:V: they stay as given */
    WbFree fr[WB_MAX_FREE];       /* the free parameters, its own and the refitted effects' */
    int nf;
    EffectSet fx;                 /* the model with it */
    char joint[256];              /* the effects refitted with it, ", " between */
    WbJointFit *jf;               /* the fit (allocated) */
    const EffectInst *best;       /* its fitted instance */
    EffectSet changed;            /* what the fit changed: it and the ones refitted with it */
    double floor_kmh;             /* the log's noise floor */
} FitJob;

/* The effect to fit from the last --effect (it is not part of the model before), with at
 * least one parameter left free and not held: ED_GO_ON, else ED_BAD_USAGE after saying why. */
static EdStatus fit_target(WbArgs *a, FitJob *f)
{
    if (a->rs.neffect_args == 0) {
        fprintf(stderr, "ecodrive fit: name the effect to fit with --effect NAME (see --help)\n");
        return ED_BAD_USAGE;
    }
    f->farg = a->rs.effect_args[--a->rs.neffect_args];
    char why[256];
    effect_parse_arg(f->farg, &f->start, why, sizeof why);
    given_keys(&f->start, f->farg, f->pinned, sizeof f->pinned);
    const EffectDef *def = f->start.def;
    int nfree = 0;
    for (int i = 0; i < def->nparams; i++)
        nfree += def->params[i].fit && !wb_in_list(f->pinned, def->params[i].key);
    if (nfree == 0) {
        fprintf(stderr, "ecodrive fit: --effect %s leaves no parameter of %s to fit\n", f->farg, def->name);
        return ED_BAD_USAGE;
    }
    if (wb_in_list(a->hold, def->name)) {
        fprintf(stderr, "ecodrive fit: --hold %s: that is the effect to fit\n", def->name);
        return ED_BAD_USAGE;
    }
    return ED_GO_ON;
}

/* The joint fit's free parameters: the effect's, and those of every effect already in the
 * model that the stock's [effects] or an --effect put there (not the log's measured wind and
 * mass, not the line's weather), unless --hold; their parameters given as K:V stay as given. */
static void fit_joint_set(WbArgs *a, FitJob *f)
{
    effects_disable(&a->wb.opt.effects, f->start.def->name);
    f->nf = wb_add_free(f->fr, 0, &f->start, f->pinned, -1);
    f->fx = a->wb.opt.effects;
    effects_enable(&f->fx, &f->start);
    f->joint[0] = '\0';
    for (int q = 0; q < a->wb.opt.effects.n; q++) {
        const EffectInst *e = &a->wb.opt.effects.e[q];
        const char *name = e->def->name;
        int from_arg = -1;
        for (int i = 0; i < a->rs.neffect_args; i++) {
            size_t k = strcspn(a->rs.effect_args[i], "=");
            if (k == strlen(name) && !strncmp(a->rs.effect_args[i], name, k))
                from_arg = i;
        }
        if (wb_in_list(a->hold, name) || (from_arg < 0 && !stock_effect(&a->rs.stock, name)))
            continue;
        char pin[256] = "";
        if (from_arg >= 0)
            given_keys(e, a->rs.effect_args[from_arg], pin, sizeof pin);
        int before = f->nf;
        f->nf = wb_add_free(f->fr, f->nf, e, pin, -1);
        if (f->nf > before)
            snprintf(f->joint + strlen(f->joint), sizeof f->joint - strlen(f->joint), "%s%s", f->joint[0] ? ", " : "",
                     name);
    }
}

/* The joint fit (f->jf allocated here), its effect's fitted instance and what it changed,
 * the noise floor: ED_GO_ON, or ED_FAILED after saying why (f->jf freed). */
static EdStatus fit_run(WbArgs *a, FitJob *f)
{
    const EffectDef *def = f->start.def;
    EdError err;
    Wb *one[1] = {&a->wb};
    f->jf = malloc(sizeof *f->jf);
    if (!f->jf) {
        fprintf(stderr, "ecodrive fit: out of memory\n");
        return ED_FAILED;
    }
    if (wb_fit_joint(one, 1, &f->fx, f->fr, f->nf, def->name, f->pinned, f->jf, &err) < 0) {
        free(f->jf);
        setup_print_error(&err);
        return ED_FAILED;
    }
    const WbJointFit *jf = f->jf;
    f->best = effects_get(&jf->fx[0], def->name);
    f->changed = (EffectSet){.n = 0};
    effects_enable(&f->changed, f->best);
    for (int j = 0; j < jf->nfree; j++)
        if (!effects_get(&f->changed, jf->fr[j].effect))
            effects_enable(&f->changed, effects_get(&jf->fx[0], jf->fr[j].effect));
    f->floor_kmh = wb_noise_floor_kmh(&a->lg);
    return ED_GO_ON;
}

/* fit --json: the effect, its parameters and uncertainty, all that changed, the figures
 * before and after, the warnings, the floor and the [effects] line. */
static void fit_json(const FitJob *f)
{
    const EffectDef *def = f->start.def;
    const WbJointFit *jf = f->jf;
    const EffectSet *changed = &f->changed;
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "effect", def->name);
    cJSON_AddItemToObject(o, "params", params_json(f->best));
    cJSON *u = cJSON_AddObjectToObject(o, "uncertainty");
    for (int j = 0; j < jf->nfree; j++)
        if (!strcmp(jf->fr[j].effect, def->name))
            cJSON_AddItemToObject(u, def->params[jf->fr[j].k].key, ed_json_num_item(jf->fr[j].se, 0));
    cJSON *ap = cJSON_AddObjectToObject(o, "all_params"), *au = cJSON_AddObjectToObject(o, "all_uncertainty");
    for (int q = 0; q < changed->n; q++) {
        cJSON_AddItemToObject(ap, changed->e[q].def->name, params_json(&changed->e[q]));
        cJSON *x = cJSON_AddObjectToObject(au, changed->e[q].def->name);
        for (int j = 0; j < jf->nfree; j++)
            if (!strcmp(jf->fr[j].effect, changed->e[q].def->name))
                cJSON_AddItemToObject(x, changed->e[q].def->params[jf->fr[j].k].key, ed_json_num_item(jf->fr[j].se, 0));
    }
    cJSON_AddItemToObject(o, "before", figures_json(&jf->before));
    cJSON_AddItemToObject(o, "after", figures_json(&jf->after));
    cJSON_AddItemToObject(o, "warnings", warnings_json(jf->warn, jf->nwarn));
    cJSON_AddItemToObject(o, "max_correlation", ed_json_num_item(jf->corr_max, 0));
    cJSON_AddItemToObject(o, "floor_kmh", ed_json_num_item(f->floor_kmh, 0));
    char line[256], params[200];
    effect_format(f->best, params, sizeof params);
    snprintf(line, sizeof line, "%s = %s", def->name, params);
    cJSON_AddStringToObject(o, "effects_line", line);
    cJSON_AddNumberToObject(o, "replays", jf->evaluations);
    ed_json_print(o);
}

/* fit's text, the parameters: of each effect changed, every parameter with its uncertainty
 * (or chosen, given, held), then how the uncertainty is widened and the replays. */
static void fit_params_text(const FitJob *f)
{
    const WbJointFit *jf = f->jf;
    for (int q = 0; q < f->changed.n; q++) {
        const EffectInst *e = &f->changed.e[q];
        if (f->changed.n > 1)
            printf("  %s:\n", e->def->name);
        for (int i = 0; i < e->def->nparams; i++) {
            const EffectParam *pp = &e->def->params[i];
            int j = -1;
            for (int t = 0; t < jf->nfree; t++)
                if (!strcmp(jf->fr[t].effect, e->def->name) && jf->fr[t].k == i)
                    j = t;
            if (pp->names)
                printf("  %-15s %s%s\n", pp->key, pp->names[(int)e->p[i]],
                       e->def != f->start.def || wb_in_list(f->pinned, pp->key) ? "   (given)"
                                                                                : "   (chosen: the lowest error)");
            else if (j >= 0)
                printf("  %-15s %.5g ± %.2g %s%s\n", pp->key, e->p[i], jf->fr[j].se, pp->unit,
                       jf->fr[j].at_bound ? "   (at its bound)" : "");
            else
                printf("  %-15s %.5g %s   (held)\n", pp->key, e->p[i], pp->unit);
        }
    }
    printf("  (± one standard error, widened ×%.1f for correlated residuals; %d replays", jf->inflation,
           jf->evaluations);
    if (jf->nfree > 1)
        printf("; largest correlation %+.2f", jf->corr_max);
    printf(")\n\n");
}

/* fit's text: what is fitted with what, the model, the parameters, the figures before and
 * after against the floor, the warnings or the [effects] lines to add. */
static void fit_text(const WbArgs *a, const FitJob *f)
{
    const EffectDef *def = f->start.def;
    const WbJointFit *jf = f->jf;
    printf("%s: fit of %s (%s)%s%s\n", a->log, def->name, def->summary, f->joint[0] ? ", jointly with " : "",
           f->joint);
    model_text(stdout, &a->wb.opt);
    fit_params_text(f);
    figures_text(stdout, "before", &jf->before);
    figures_text(stdout, "after", &jf->after);
    if (isfinite(f->floor_kmh))
        printf("noise floor %.2f km/h (the log's speed noise): after = %.2f × the floor\n", f->floor_kmh,
               jf->after.speed_rmse_kmh / f->floor_kmh);
    for (int q = 0; q < jf->nwarn; q++)
        printf("warning (%s): %s\n", jf->warn[q].kind, jf->warn[q].message);
    if (jf->nwarn)
        printf("\n(not worth adding to the stock as it is: see the warnings)\n");
    else {
        printf("\nadd to the stock's unit.ini:\n  [effects]\n");
        for (int q = 0; q < f->changed.n; q++) {
            char b[200];
            effect_format(&f->changed.e[q], b, sizeof b);
            printf("  %s = %s\n", f->changed.e[q].def->name, b);
        }
    }
}

/* fit --write: the stock copy with what changed, unless the fit is rejected (warnings, or a
 * size no real train has) and not --force: then nothing is written, the next diagnose would
 * build on it.  ED_DONE, or ED_FAILED (said on stderr). */
static EdStatus fit_write(const WbArgs *a, const FitJob *f)
{
    const WbJointFit *jf = f->jf;
    char unphys[256];
    int implausible = wb_implausible(&a->wb, &f->changed, unphys, sizeof unphys);
    if (a->write && (jf->nwarn || implausible) && !a->force) {
        fprintf(stderr, "ecodrive fit: %s not written: the fit is rejected (%s%s%s); --force writes it all the same\n",
                a->write, jf->nwarn ? jf->warn[0].kind : "unphysical", jf->nwarn ? ": " : ": ",
                jf->nwarn ? jf->warn[0].message : unphys);
        if (a->json)
            json_error_answered(); /* its fit object, printed above, has the warnings */
        return ED_FAILED;
    }
    if (!a->write)
        return ED_DONE;
    if (jf->nwarn || implausible)
        fprintf(stderr, "ecodrive fit: warning: --force: writing a rejected fit to %s\n", a->write);
    if (write_stock(&a->rs.stock, a->write, &f->changed, "fit") != ED_GO_ON)
        return ED_FAILED;
    if (!a->json)
        printf("wrote %s (a copy of %s with the line%s above)\n", a->write, a->rs.stock.dir, f->changed.n > 1 ? "s" : "");
    return ED_DONE;
}

/* fit's text, the last line: what to run next (diagnose what is left, or keep the fit). */
static void fit_next(const WbArgs *a, const FitJob *f)
{
    if (a->write)
        printf("next: ecodrive diagnose %s --line %s --stock %s   (what is left)\n", a->log, a->rs.line_arg, a->write);
    else if (f->jf->nwarn)
        printf("next: ecodrive diagnose %s --line %s --stock %s   (look for the effect this log shows; or "
               "ecodrive calibrate to fit over several logs)\n",
               a->log, a->rs.line_arg, a->rs.stock_arg);
    else
        printf("next: ecodrive fit %s --line %s --stock %s --effect %s --write fitted/%s   (keep it; then "
               "diagnose with --stock fitted/%s)\n",
               a->log, a->rs.line_arg, a->rs.stock_arg, f->farg, a->rs.stock.id, a->rs.stock.id);
}

/* fit --plot: measured, the model before and after the fit.  ED_GO_ON, or ED_FAILED when the
 * plot is not written (a replay that fails draws nothing). */
static EdStatus fit_plot(WbArgs *a, const FitJob *f)
{
    const EffectDef *def = f->start.def;
    EdStatus rc = ED_GO_ON;
    EdError err;
    SimOptions ob = a->wb.opt, oa = a->wb.opt;
    oa.effects = f->jf->fx[0];
    WbRun rb, ra;
    if (wb_replay(&a->wb, &ob, 0, &rb, NULL, NULL, &err) == 0) {
        if (wb_replay(&a->wb, &oa, 0, &ra, NULL, NULL, &err) == 0) {
            char title[320], params[200];
            effect_format(f->best, params, sizeof params);
            snprintf(title, sizeof title, "fit of %s: %s = %s", def->name, def->name, params);
            if (write_plot(a->plot, &a->wb, title, &rb, &ra) != ED_GO_ON)
                rc = ED_FAILED;
            wb_run_free(&ra);
        }
        wb_run_free(&rb);
    }
    return rc;
}

EdStatus cmd_fit(int argc, char **argv)
{
    WbArgs a;
    FitJob f;
    EdStatus rc = parse_args(&a, "fit", fit_help, argc, argv);
    if (rc != ED_GO_ON || (rc = fit_target(&a, &f)) != ED_GO_ON || (rc = load_all(&a, f.start.def->name)) != ED_GO_ON)
        return rc;
    if (a.write && (rc = check_write_dir("fit", "--write", a.write, &a.rs.stock)) != ED_GO_ON) {
        free_all(&a);
        return rc;
    }
    fit_joint_set(&a, &f);
    if (fit_run(&a, &f) != ED_GO_ON) {
        free_all(&a);
        return ED_FAILED;
    }
    if (a.json)
        fit_json(&f);
    else
        fit_text(&a, &f);
    rc = fit_write(&a, &f);
    if (!a.json && rc == ED_DONE)
        fit_next(&a, &f);
    if (a.plot && fit_plot(&a, &f) != ED_GO_ON)
        rc = ED_FAILED;
    free(f.jf);
    free_all(&a);
    return rc;
}

/* ---- calibrate (issue 14 part B) ---- */

#define CAL_MAX_VALIDATE 8

static const char calibrate_help[] =
    "usage: ecodrive calibrate LOG… [--line L] [--stock S] --out DIR [--validate LOG]… [options]\n"
    "\n"
    "The workbench loop done for you over one or more logs of the same stock: diagnose each\n"
    "log, add the effect they show, refit it jointly with every effect already added (the\n"
    "wind of each log on its own where the log does not record it; the rest shared), until the\n"
    "speed error reaches 1.3 × the logs' noise floor or nothing more is found.  Writes the\n"
    "calibrated stock to DIR (a new directory, never over the stock it read) and compares it\n"
    "with each held-out --validate log.\n"
    "\n"
    "  --out DIR             where to write the calibrated stock (required; new or empty)\n"
    "  --validate LOG        a held-out log of the same stock to check it on (repeatable)\n"
    "  --hold NAME           keep effect NAME of the model as it is\n"
    "  --json                one JSON object on stdout (the docs/formats.md keys)\n" WB_STEP_NOTE;

typedef struct CalArgs {
    WbArgs w;                    /* w.rs, w.json, w.hold */
    const char *out;
    int force;                   /* write a rejected calibration all the same */
    const char *validate[CAL_MAX_VALIDATE];
    int nvalidate;
} CalArgs;

static int add_validate(void *ctx, const char *arg)
{
    CalArgs *c = ctx;
    if (c->nvalidate >= CAL_MAX_VALIDATE) {
        fprintf(stderr, "ecodrive calibrate: at most %d --validate logs\n", CAL_MAX_VALIDATE);
        return -1;
    }
    c->validate[c->nvalidate++] = arg;
    return 0;
}

static int cal_hold(void *ctx, const char *arg)
{
    return add_hold(&((CalArgs *)ctx)->w, arg);
}

static const SetupOpt calibrate_opts[] = {
    {"json", 0, offsetof(CalArgs, w) + offsetof(WbArgs, json), NULL},
    {"out", 1, offsetof(CalArgs, out), NULL},
    {"force", 0, offsetof(CalArgs, force), NULL},
    {"validate", 1, 0, add_validate},
    {"hold", 1, 0, cal_hold},
};

/* One log of a calibration: loaded, its claims checked, its own wind and mass applied to
 * a copy of base, the workbench opened on it.  Returns 0, or -1 after printing why. */
static int cal_open(const RunSetup *rs, const char *path, const SimOptions *base, Mlog *lg, Wb *wb)
{
    EdError err;
    memset(wb, 0, sizeof *wb);
    if (mlog_load(lg, path, &err) < 0) {
        setup_print_error(&err);
        return -1;
    }
    if (check_claim(path, lg->line_id_line, "line", lg->line_id, rs->line.id, &err) < 0
        || check_claim(path, lg->stock_id_line, "stock", lg->stock_id, rs->stock.id, &err) < 0) {
        setup_print_error(&err);
        mlog_free(lg);
        return -1;
    }
    SimOptions o = *base;
    wb_apply_log_meta(&o, lg, named(rs, "mass", 0) || named(rs, "mass", 1), named(rs, "wind", 0) || named(rs, "wind", 1));
    if (lg->gaps || lg->repeats || lg->jumps)
        fprintf(stderr, "%s: repaired on load: %d gap(s), %d repeated timestamp(s), %d GPS jump(s): %s\n", path,
                lg->gaps, lg->repeats, lg->jumps, lg->notes);
    if (wb_open(wb, lg, &rs->line, &rs->stock, &o, &err) < 0) {
        setup_print_error(&err);
        mlog_free(lg);
        return -1;
    }
    return 0;
}

/* calibrate: the logs, opened, the calibration, and the held-out logs checked with it. */
typedef struct CalJob {
    const char *logs[WB_MAX_LOGS];
    int nlog;
    Mlog *lg;                     /* nlog logs, then the --validate ones (allocated) */
    Wb *wbs;                      /* the workbench on each (allocated) */
    Wb *wb[WB_MAX_LOGS];          /* the calibrated logs' */
    int opened;                   /* lg[0 … opened) and wbs[…] open */
    int log_wind[WB_MAX_LOGS];    /* the log records its wind */
    WbCalibration *cal;           /* (allocated) */
    int written;                  /* the calibrated stock written to --out */
    WbFigures val[CAL_MAX_VALIDATE];
    double vfloor[CAL_MAX_VALIDATE];
} CalJob;

/* calibrate's arguments: the logs, the options, --out required.  ED_GO_ON when parsed, else
 * what setup_parse_n returns or ED_BAD_USAGE without --out (said why). */
static EdStatus cal_parse(CalArgs *ca, CalJob *j, int argc, char **argv)
{
    memset(ca, 0, sizeof *ca);
    memset(j, 0, sizeof *j);
    setup_defaults(&ca->w.rs);
    EdStatus rc = setup_parse_n(&ca->w.rs, "calibrate", calibrate_help, argc, argv, calibrate_opts,
                                SETUP_NOPTS(calibrate_opts), ca, j->logs, 1, WB_MAX_LOGS, &j->nlog);
    if (rc != ED_GO_ON)
        return rc;
    if (!ca->out) {
        fprintf(stderr, "ecodrive calibrate: give --out DIR, where the calibrated stock goes (see --help)\n");
        return ED_BAD_USAGE;
    }
    return ED_GO_ON;
}

/* The line and the stock at the workbench's step and mass points (unless --dx/--nx), --out
 * checked (check_write_dir): ED_GO_ON, else the setup freed and what refused it. */
static EdStatus cal_load(CalArgs *ca)
{
    RunSetup *rs = &ca->w.rs;
    EdStatus rc;
    if ((rc = wb_setup_load(rs)) != ED_GO_ON)
        return rc;
    if ((rc = check_write_dir("calibrate", "--out", ca->out, &rs->stock)) != ED_GO_ON) {
        setup_free(rs);
        return rc;
    }
    return ED_GO_ON;
}

/* Every log opened (cal_open) with the model as given: ED_GO_ON, or ED_FAILED said on stderr
 * (out of memory, a log refused); j->opened counts the open ones either way. */
static EdStatus cal_open_logs(const CalArgs *ca, CalJob *j)
{
    const RunSetup *rs = &ca->w.rs;
    j->lg = calloc(WB_MAX_LOGS + CAL_MAX_VALIDATE, sizeof *j->lg);
    j->wbs = calloc(WB_MAX_LOGS + CAL_MAX_VALIDATE, sizeof *j->wbs);
    j->cal = malloc(sizeof *j->cal);
    if (!j->lg || !j->wbs || !j->cal) {
        fprintf(stderr, "ecodrive calibrate: out of memory\n");
        return ED_FAILED;
    }
    for (; j->opened < j->nlog; j->opened++) {
        int l = j->opened;
        if (cal_open(rs, j->logs[l], &rs->opt, &j->lg[l], &j->wbs[l]) < 0)
            return ED_FAILED;
        j->wb[l] = &j->wbs[l];
        j->log_wind[l] = isfinite(j->lg[l].wind_kmh);
    }
    return ED_GO_ON;
}

/* The loop over the logs (wb_calibrate), refitting at every step the stock's [effects] and
 * --effect unless held: ED_GO_ON, or ED_FAILED said on stderr. */
static EdStatus cal_run(const CalArgs *ca, CalJob *j)
{
    const RunSetup *rs = &ca->w.rs;
    char fitted0[256] = "";
    const EffectSet *fx0 = &j->wbs[0].opt.effects;
    for (int q = 0; q < fx0->n; q++) {
        const char *name = fx0->e[q].def->name;
        if (!wb_in_list(ca->w.hold, name) && (named(rs, name, 0) || stock_effect(&rs->stock, name)))
            snprintf(fitted0 + strlen(fitted0), sizeof fitted0 - strlen(fitted0), "%s%s", fitted0[0] ? "," : "", name);
    }
    EdError err;
    if (wb_calibrate(j->wb, j->nlog, ca->w.hold, fitted0, j->log_wind, j->cal, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    return ED_GO_ON;
}

/* The effects a calibration step refitted, with their parameters (per log for per-run ones),
 * then its warnings: the step's lines of calibrate's text. */
static void cal_step_text(const CalJob *j, const WbCalStep *st)
{
    for (int k = 0; k < st->fx[0].n; k++)
        if (wb_in_list(st->fitted, st->fx[0].e[k].def->name)) {
            char b[200];
            int per = st->fx[0].e[k].def->per_run;
            for (int l = 0; l < (per ? j->nlog : 1); l++) {
                const EffectInst *x = effects_get(&st->fx[l], st->fx[0].e[k].def->name);
                effect_format(x, b, sizeof b);
                if (per)
                    printf("           %s = %s   (%s)\n", x->def->name, b, j->logs[l]);
                else
                    printf("           %s = %s\n", x->def->name, b);
            }
        }
    for (int k = 0; k < st->nwarn; k++)
        printf("           warning (%s): %s\n", st->warn[k].kind, st->warn[k].message);
}

/* calibrate's text, before the stock is written: the logs, the floor and target, each step
 * and each fit not taken. */
static void cal_steps_text(const CalArgs *ca, const CalJob *j)
{
    const WbCalibration *cal = j->cal;
    int nlog = j->nlog;
    printf("calibrate %s on %d log%s (%s", ca->w.rs.stock.id, nlog, nlog == 1 ? "" : "s", j->logs[0]);
    for (int l = 1; l < nlog; l++)
        printf(", %s", j->logs[l]);
    printf(")\nnoise floor %.2f km/h (speed noise of the logs): target %.2f km/h (%.1f × the floor)\n", cal->floor_kmh,
           cal->target_kmh, WB_FLOOR_NEAR);
    printf("step 0   model as given: speed RMSE %.2f km/h (%.2f × floor)\n", cal->before.speed_rmse_kmh,
           cal->before.speed_rmse_kmh / cal->floor_kmh);
    for (int q = 0; q < cal->nsteps; q++) {
        const WbCalStep *st = &cal->step[q];
        printf("step %d   %s: %s, fitted jointly with [%s]: speed RMSE %.2f km/h (%.2f × floor)\n", q + 1, st->how,
               st->verdict, st->fitted, st->after.speed_rmse_kmh, st->after.speed_rmse_kmh / cal->floor_kmh);
        cal_step_text(j, st);
    }
    for (int r = 0; r < cal->nrej; r++) {
        printf("         diagnose: %s, fitted jointly: speed RMSE %.2f km/h, gains < 2 %%: not taken\n",
               cal->rej[r].verdict, cal->rej[r].rmse_kmh);
        for (int k = 0; k < cal->rej[r].nwarn; k++)
            printf("           warning (%s): %s\n", cal->rej[r].warn[k].kind, cal->rej[r].warn[k].message);
    }
    if (!strcmp(cal->stop, "a defective log"))
        printf("         a log is defective (see the data warnings of `ecodrive diagnose` on each): "
               "no physics is fitted to it\n");
}

/* The calibrated stock to --out, unless the calibration is rejected and not --force (said on
 * stderr either way): ED_GO_ON (j->written says whether), or ED_FAILED when writing failed. */
static EdStatus cal_write(const CalArgs *ca, CalJob *j)
{
    const char *refuse = j->cal->refuse;
    j->written = !refuse[0] || ca->force;
    if (refuse[0])
        fprintf(stderr, "ecodrive calibrate: %s%s: the calibration is rejected (%s)%s\n", ca->out,
                ca->force ? " written all the same (--force)" : " not written", refuse,
                ca->force ? "" : "; --force writes it all the same");
    if (j->written && write_stock(&ca->w.rs.stock, ca->out, &j->cal->out, "calibrate") != ED_GO_ON)
        return ED_FAILED;
    return ED_GO_ON;
}

/* The held-out logs: each opened with the calibrated stock's effects (its own wind and mass)
 * and replayed, its figures and noise floor kept.  ED_GO_ON, or ED_FAILED said on stderr. */
static EdStatus cal_validate(const CalArgs *ca, CalJob *j)
{
    const RunSetup *rs = &ca->w.rs;
    const EffectSet *out_fx = &j->cal->out;
    for (int v = 0; v < ca->nvalidate; v++) {
        SimOptions o = rs->opt;
        for (int q = 0; q < out_fx->n; q++)
            effects_enable(&o.effects, &out_fx->e[q]);
        int k = j->nlog + v;
        if (cal_open(rs, ca->validate[v], &o, &j->lg[k], &j->wbs[k]) < 0)
            return ED_FAILED;
        j->opened = k + 1;
        WbRun run;
        EdError err;
        if (wb_replay(&j->wbs[k], NULL, 0, &run, NULL, NULL, &err) < 0) {
            setup_print_error(&err);
            return ED_FAILED;
        }
        j->val[v] = run.fig;
        wb_run_free(&run);
        j->vfloor[v] = wb_noise_floor_kmh(&j->lg[k]);
    }
    return ED_GO_ON;
}

/* calibrate --json, the steps: each verdict, how found, its parameters and all refitted with
 * it, the warnings and the speed error after it. */
static cJSON *cal_steps_json(const WbCalibration *cal)
{
    cJSON *st = cJSON_CreateArray();
    for (int q = 0; q < cal->nsteps; q++) {
        const WbCalStep *sp = &cal->step[q];
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "verdict", sp->verdict);
        cJSON_AddStringToObject(x, "how", sp->how);
        cJSON_AddItemToObject(x, "params", params_json(effects_get(&cal->fx[0], sp->verdict)));
        cJSON *all = cJSON_AddObjectToObject(x, "all_params");
        for (int k = 0; k < sp->fx[0].n; k++)
            if (wb_in_list(sp->fitted, sp->fx[0].e[k].def->name))
                cJSON_AddItemToObject(all, sp->fx[0].e[k].def->name, params_json(&sp->fx[0].e[k]));
        cJSON_AddItemToObject(x, "warnings", warnings_json(sp->warn, sp->nwarn));
        cJSON_AddItemToObject(x, "speed_rmse_kmh", ed_json_num_item(sp->after.speed_rmse_kmh, 0));
        cJSON_AddItemToArray(st, x);
    }
    return st;
}

/* calibrate --json, per log: its own (per-run) effects and its figures after. */
static cJSON *cal_per_log_json(const CalJob *j)
{
    const EffectSet *fx = j->cal->fx;
    cJSON *pl = cJSON_CreateArray();
    for (int l = 0; l < j->nlog; l++) {
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "log", j->logs[l]);
        for (int k = 0; k < fx[l].n; k++)
            if (fx[l].e[k].def->per_run)
                cJSON_AddItemToObject(x, fx[l].e[k].def->name, params_json(&fx[l].e[k]));
        cJSON_AddItemToObject(x, "after", figures_json(&j->cal->after_log[l]));
        cJSON_AddItemToArray(pl, x);
    }
    return pl;
}

/* calibrate --json: the steps, the effects, per log, before and after against the floor, the
 * fits not taken, the held-out logs, where and whether it was written. */
static void cal_json(const CalArgs *ca, const CalJob *j)
{
    const WbCalibration *cal = j->cal;
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "steps", cal_steps_json(cal));
    cJSON *ef = cJSON_AddObjectToObject(o, "effects");
    for (int q = 0; q < cal->out.n; q++)
        cJSON_AddItemToObject(ef, cal->out.e[q].def->name, params_json(&cal->out.e[q]));
    cJSON_AddItemToObject(o, "per_log", cal_per_log_json(j));
    cJSON_AddItemToObject(o, "before", figures_json(&cal->before));
    cJSON_AddItemToObject(o, "after", figures_json(&cal->after));
    cJSON_AddItemToObject(o, "floor_kmh", ed_json_num_item(cal->floor_kmh, 0));
    cJSON_AddItemToObject(o, "floor_ratio", ed_json_num_item(cal->after.speed_rmse_kmh / cal->floor_kmh, 0));
    cJSON_AddStringToObject(o, "stopped_at", cal->stop);
    cJSON *rj = cJSON_AddArrayToObject(o, "rejected");
    for (int r = 0; r < cal->nrej; r++) {
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "verdict", cal->rej[r].verdict);
        cJSON_AddItemToObject(x, "speed_rmse_kmh", ed_json_num_item(cal->rej[r].rmse_kmh, 0));
        cJSON_AddItemToObject(x, "warnings", warnings_json(cal->rej[r].warn, cal->rej[r].nwarn));
        cJSON_AddItemToArray(rj, x);
    }
    cJSON *va = cJSON_AddArrayToObject(o, "validation");
    for (int v = 0; v < ca->nvalidate; v++) {
        cJSON *x = figures_json(&j->val[v]);
        cJSON_AddStringToObject(x, "log", ca->validate[v]);
        cJSON_AddItemToObject(x, "floor_kmh", ed_json_num_item(j->vfloor[v], 0));
        cJSON_AddItemToArray(va, x);
    }
    cJSON_AddStringToObject(o, "out", ca->out);
    cJSON_AddBoolToObject(o, "written", j->written);
    if (cal->refuse[0])
        cJSON_AddStringToObject(o, "rejected_because", cal->refuse);
    ed_json_print(o);
    if (!j->written)
        json_error_answered(); /* the object says why: no error object after it */
}

/* calibrate's text, after the stock is written: where it stopped, before and after against
 * the floor, the held-out logs, what was (not) written, and what next. */
static void cal_text(const CalArgs *ca, const CalJob *j)
{
    const WbCalibration *cal = j->cal;
    const RunSetup *rs = &ca->w.rs;
    printf("stopped at %s\n\n", cal->stop);
    figures_text(stdout, "before", &cal->before);
    figures_text(stdout, "after", &cal->after);
    printf("         = %.2f × the noise floor %.2f km/h\n", cal->after.speed_rmse_kmh / cal->floor_kmh, cal->floor_kmh);
    for (int v = 0; v < ca->nvalidate; v++) {
        figures_text(stdout, "held-out", &j->val[v]);
        printf("         %s: %.2f × its floor %.2f km/h\n", ca->validate[v], j->val[v].speed_rmse_kmh / j->vfloor[v],
               j->vfloor[v]);
    }
    printf("\n%s %s (a copy of %s with [effects]:", j->written ? "wrote" : "NOT written:", ca->out, rs->stock.dir);
    for (int q = 0; q < cal->out.n; q++) {
        char b[200];
        effect_format(&cal->out.e[q], b, sizeof b);
        printf(" %s = %s%s", cal->out.e[q].def->name, b, q + 1 < cal->out.n ? ";" : "");
    }
    if (!strcmp(cal->stop, "a defective log"))
        printf(")\nnext: ecodrive diagnose %s --line %s --stock %s   (its data warnings: correct the recording "
               "first)\n", j->logs[0], rs->line_arg, rs->stock_arg);
    else
        printf(")\nnext: ecodrive compare %s --line %s --stock %s   (and drive or optimize with it)\n", j->logs[0],
               rs->line_arg, ca->out);
}

/* The logs opened (workbench and log), the allocations and the setup freed. */
static void cal_close(CalArgs *ca, CalJob *j)
{
    for (int l = 0; l < j->opened; l++) {
        wb_close(&j->wbs[l]);
        mlog_free(&j->lg[l]);
    }
    free(j->lg);
    free(j->wbs);
    free(j->cal);
    setup_free(&ca->w.rs);
}

EdStatus cmd_calibrate(int argc, char **argv)
{
    CalArgs ca;
    CalJob j;
    EdStatus rc = cal_parse(&ca, &j, argc, argv);
    if (rc != ED_GO_ON || (rc = cal_load(&ca)) != ED_GO_ON)
        return rc;
    rc = cal_open_logs(&ca, &j);
    if (rc == ED_GO_ON)
        rc = cal_run(&ca, &j);
    if (rc == ED_GO_ON && !ca.w.json)
        cal_steps_text(&ca, &j);
    if (rc == ED_GO_ON)
        rc = cal_write(&ca, &j);
    if (rc == ED_GO_ON)
        rc = cal_validate(&ca, &j);
    if (rc == ED_GO_ON) {
        if (ca.w.json)
            cal_json(&ca, &j);
        else
            cal_text(&ca, &j);
        rc = j.written ? ED_DONE : ED_FAILED;
    }
    cal_close(&ca, &j);
    return rc;
}
