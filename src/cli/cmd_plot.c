/* ecodrive plot — the cab's four results graphs (runplot.h) for a run, written to
 * a PNG, SVG or PDF file with cairo.  The run is a driving script, a virtual
 * driver, or a trace CSV (SPEC §3) written by run --trace or the cab. */
#include "commands.h"
#include "../csv.h"
#include "../driver.h"
#include "../script.h"
#include "../setup.h"
#include "../../ui/runplot.h"

#include <cairo/cairo-pdf.h>
#include <cairo/cairo-svg.h>
#include <cairo/cairo.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char plot_help[] =
    "usage: ecodrive plot --line L --stock S (--script F | --driver-model M | --trace F) --out FILE\n"
    "\n"
    "Writes the four results graphs of a run (003 section 3.5: time-distance against the\n"
    "timetable, speed and maximum speed over the profile, notch over the profile, fuel\n"
    "flow and cumulative fuel) to FILE; its extension picks the format: .png .svg .pdf\n"
    "\n"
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

/* Read a trace CSV back into rows (the columns the graphs use). Returns 0 or -1 with err. */
static int read_trace(const char *path, RowBuf *b, EdError *err)
{
    CsvReader *r = csv_open(path, err);
    if (!r)
        return -1;
    static const char *const cols[] = {"km", "speed_kmh", "max_kmh", "time_s", "notch", "fuel_lph_engine", "fuel_l"};
    int idx[7];
    if (csv_require(r, cols, idx, 7, err) < 0) {
        csv_close(r);
        return -1;
    }
    int lim = csv_col(r, "limit_kmh");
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
        if (lim >= 0)
            csv_number(r, lim, &row.limit_kmh, err);
        if (rows_push(b, &row) < 0) {
            csv_close(r);
            return ed_fail(err, path, 0, "out of memory");
        }
    }
    csv_close(r);
    if (rc < 0)
        return -1;
    if (b->n == 0)
        return ed_fail(err, path, 0, "the trace has no rows");
    return 0;
}

static const double palette[4][3] = {{0.05, 0.35, 0.75}, {0.85, 0.15, 0.10}, {0.10, 0.60, 0.20}, {0.55, 0.55, 0.55}};

static double nice_step(double range)
{
    double raw = range / 5.0, p = pow(10, floor(log10(raw))), f = raw / p;
    return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

static void text(cairo_t *cr, double x, double y, const char *s, double align)
{
    cairo_text_extents_t e;
    cairo_text_extents(cr, s, &e);
    cairo_move_to(cr, x - e.width * align, y);
    cairo_show_text(cr, s);
}

static void draw_graph(cairo_t *cr, const RpGraph *g, double X, double Y, double W, double H)
{
    double l = X + 64, r = X + W - (g->naxes == 2 ? 64 : 20), t = Y + 44, b = Y + H - 40;
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_font_size(cr, 15);
    text(cr, X + W / 2, Y + 20, g->title, 0.5);
    cairo_set_font_size(cr, 11);
    /* legend */
    double lx = l;
    for (int k = 0; k < g->ns; k++) {
        const double *c = palette[g->s[k].color];
        cairo_set_source_rgb(cr, c[0], c[1], c[2]);
        cairo_rectangle(cr, lx, Y + 30, 14, 4);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        text(cr, lx + 18, Y + 36, g->s[k].name, 0);
        cairo_text_extents_t e;
        cairo_text_extents(cr, g->s[k].name, &e);
        lx += 30 + e.width;
    }
    /* grid and axes */
    cairo_set_line_width(cr, 0.5);
    double xs = g->xclock ? (g->x1 - g->x0 > 7200 ? 1800 : g->x1 - g->x0 > 1800 ? 600 : 300) : nice_step(g->x1 - g->x0);
    char buf[32];
    for (double v = ceil(g->x0 / xs) * xs; v <= g->x1 + 1e-9; v += xs) {
        double x = l + (v - g->x0) / (g->x1 - g->x0) * (r - l);
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
        cairo_move_to(cr, x, t);
        cairo_line_to(cr, x, b);
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        runplot_xlabel(g, v, buf, sizeof buf);
        text(cr, x, b + 14, buf, 0.5);
    }
    text(cr, (l + r) / 2, b + 30, g->xlabel, 0.5);
    for (int a = 0; a < g->naxes; a++) {
        double ys = nice_step(g->y1[a] - g->y0[a]);
        for (double v = ceil(g->y0[a] / ys) * ys; v <= g->y1[a] + 1e-9; v += ys) {
            double y = b - (v - g->y0[a]) / (g->y1[a] - g->y0[a]) * (b - t);
            if (a == 0) {
                cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
                cairo_move_to(cr, l, y);
                cairo_line_to(cr, r, y);
                cairo_stroke(cr);
            }
            cairo_set_source_rgb(cr, 0, 0, 0);
            snprintf(buf, sizeof buf, "%g", fabs(v) < 1e-9 ? 0.0 : v);
            text(cr, a == 0 ? l - 6 : r + 6, y + 4, buf, a == 0 ? 1 : 0);
        }
        cairo_save(cr);
        cairo_translate(cr, a == 0 ? X + 14 : X + W - 8, (t + b) / 2);
        cairo_rotate(cr, -M_PI / 2);
        text(cr, 0, 0, g->ylabel[a], 0.5);
        cairo_restore(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, l, t, r - l, b - t);
    cairo_stroke(cr);
    /* series, clipped to the plot */
    cairo_save(cr);
    cairo_rectangle(cr, l, t, r - l, b - t);
    cairo_clip(cr);
    for (int k = 0; k < g->ns; k++) {
        const RpSeries *s = &g->s[k];
        int a = s->axis;
        const double *c = palette[s->color];
#define PX(v) (l + ((v) - g->x0) / (g->x1 - g->x0) * (r - l))
#define PY(v) (b - ((v) - g->y0[a]) / (g->y1[a] - g->y0[a]) * (b - t))
        cairo_new_path(cr);
        for (int i = 0; i < s->n; i++) {
            double x = PX(s->x[i]), y = PY(s->y[i]);
            if (i == 0)
                cairo_move_to(cr, x, y);
            else if (s->style == RP_STAIRS) { /* a row's value holds over the step from its km */
                cairo_line_to(cr, x, PY(s->y[i - 1]));
                cairo_line_to(cr, x, y);
            } else
                cairo_line_to(cr, x, y);
        }
        if (s->color == 3 && s->n > 1) { /* the profile: a light filled area behind */
            cairo_line_to(cr, PX(s->x[s->n - 1]), b);
            cairo_line_to(cr, PX(s->x[0]), b);
            cairo_close_path(cr);
            cairo_set_source_rgba(cr, c[0], c[1], c[2], 0.25);
            cairo_fill(cr);
        } else {
            cairo_set_source_rgb(cr, c[0], c[1], c[2]);
            cairo_set_line_width(cr, s->color == 1 ? 1.2 : 1.6);
            cairo_stroke(cr);
        }
#undef PX
#undef PY
    }
    cairo_restore(cr);
}

/* Draw the four graphs 2 × 2 into path (format from the extension). Returns 0 or -1 with err. */
static int write_plot(const RunPlot *p, const char *title, const char *path, EdError *err)
{
    const char *ext = strrchr(path, '.');
    int kind = !ext ? -1 : !strcmp(ext, ".png") ? 0 : !strcmp(ext, ".svg") ? 1 : !strcmp(ext, ".pdf") ? 2 : -1;
    if (kind < 0)
        return ed_fail(err, path, 0, "the output must end in .png, .svg or .pdf");
    cairo_surface_t *sf = kind == 0   ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)PLOT_W, (int)PLOT_H)
                          : kind == 1 ? cairo_svg_surface_create(path, PLOT_W, PLOT_H)
                                      : cairo_pdf_surface_create(path, PLOT_W, PLOT_H);
    if (cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(sf);
        return ed_fail(err, path, 0, "cannot write the plot");
    }
    cairo_t *cr = cairo_create(sf);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_font_size(cr, 13);
    text(cr, PLOT_W / 2, 16, title, 0.5);
    double w = PLOT_W / 2, h = (PLOT_H - 24) / 2;
    for (int k = 0; k < RP_GRAPHS; k++)
        draw_graph(cr, &p->g[k], (k % 2) * w, 24 + (k / 2) * h, w, h);
    cairo_destroy(cr);
    int rc = 0;
    if (kind == 0 && cairo_surface_write_to_png(sf, path) != CAIRO_STATUS_SUCCESS)
        rc = ed_fail(err, path, 0, "cannot write the plot");
    cairo_surface_finish(sf);
    if (rc == 0 && cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS)
        rc = ed_fail(err, path, 0, "cannot write the plot");
    cairo_surface_destroy(sf);
    return rc;
}

typedef struct PlotArgs {
    const char *script_path, *model, *trace_path, *out;
} PlotArgs;

static const SetupOpt plot_opts[] = {
    {"script", 1, offsetof(PlotArgs, script_path), NULL},
    {"driver-model", 1, offsetof(PlotArgs, model), NULL},
    {"trace", 1, offsetof(PlotArgs, trace_path), NULL},
    {"out", 1, offsetof(PlotArgs, out), NULL},
};

int cmd_plot(int argc, char **argv)
{
    RunSetup rs;
    setup_defaults(&rs);
    PlotArgs a = {0};
    int pr = setup_parse(&rs, "plot", plot_help, argc, argv, plot_opts, sizeof plot_opts / sizeof plot_opts[0], &a, NULL);
    if (pr)
        return pr == 1 ? 0 : 2;
    const char *script_path = a.script_path, *model = a.model, *trace_path = a.trace_path, *out = a.out;
    if (!!script_path + !!model + !!trace_path != 1) {
        fprintf(stderr, "ecodrive plot: give one of --script F, --driver-model M, --trace F\n");
        return 2;
    }
    if (!out) {
        fprintf(stderr, "ecodrive plot: --out FILE.(png|svg|pdf) is required\n");
        return 2;
    }
    const char *ext = strrchr(out, '.');
    if (!ext || (strcmp(ext, ".png") && strcmp(ext, ".svg") && strcmp(ext, ".pdf"))) {
        fprintf(stderr, "ecodrive plot: --out %s: the file must end in .png, .svg or .pdf\n", out);
        return 2;
    }
    DriverParams dp;
    char why[256];
    if (model && driver_parse(&dp, model, "", why, sizeof why) < 0) {
        fprintf(stderr, "ecodrive plot: --driver-model: %s\n", why);
        return 2;
    }
    int rc = setup_load(&rs);
    if (rc)
        return rc;
    EdError err;
    Sim sim;
    if (sim_init(&sim, &rs.line, &rs.stock, &rs.opt, &err) < 0) {
        setup_print_error(&err);
        setup_free(&rs);
        return 1;
    }
    RowBuf rows = {0};
    Script sc = {0};
    rc = 0;
    const char *who = "trace";
    if (trace_path) {
        if (read_trace(trace_path, &rows, &err) < 0)
            rc = 1;
    } else {
        ScriptCtl sctl;
        DriverCtl dctl;
        Controller ctl;
        if (script_path) {
            if (script_load(&sc, script_path, rs.stock.brake_max_position, &err) < 0
                || check_claim(script_path, sc.line_id_line, "line", sc.line_id, rs.line.id, &err) < 0
                || check_claim(script_path, sc.stock_id_line, "stock", sc.stock_id, rs.stock.id, &err) < 0)
                rc = 1;
            ctl = script_controller(&sctl, &sc);
        } else {
            ctl = driver_controller(&dctl, &dp);
        }
        who = ctl.name;
        if (rc == 0) {
            sim_run(&sim, &ctl, collect_row, &rows);
            if (rows.n == 0)
                rc = ed_fail(&err, "", 0, "out of memory") ? 1 : 1;
        }
    }
    RunPlot p;
    if (rc == 0 && runplot_build(&p, &sim, rows.v, rows.n) < 0) {
        ed_fail(&err, "", 0, "out of memory");
        rc = 1;
    } else if (rc == 0) {
        char title[400];
        snprintf(title, sizeof title, "%.120s  -  %.80s  -  %.120s", rs.line.name, rs.stock.name,
                 trace_path ? trace_path : script_path ? script_path : who);
        if (write_plot(&p, title, out, &err) < 0)
            rc = 1;
        runplot_free(&p);
    }
    if (rc)
        setup_print_error(&err);
    else
        printf("wrote %s (4 graphs, %d rows)\n", out, rows.n);
    free(rows.v);
    script_free(&sc);
    sim_free(&sim);
    setup_free(&rs);
    return rc;
}
