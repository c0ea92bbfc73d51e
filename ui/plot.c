#include "plot.h"

#include "../src/outfile.h"

#include <cairo/cairo-pdf.h>
#include <cairo/cairo-svg.h>
#include <cairo/cairo.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "../src/dynlib.h"

/* cairo, loaded when a figure is first drawn (dynlib.h): the calls below read as its own */
#define CAIRO_FUNCS(X)                                                                                             \
    X(cairo_clip) X(cairo_close_path) X(cairo_create) X(cairo_destroy) X(cairo_fill) \
    X(cairo_image_surface_create) X(cairo_line_to) X(cairo_move_to) X(cairo_new_path) X(cairo_paint) \
    X(cairo_pdf_surface_create_for_stream) X(cairo_rectangle) X(cairo_restore) X(cairo_rotate) X(cairo_save) \
    X(cairo_select_font_face) X(cairo_set_dash) X(cairo_set_font_size) X(cairo_set_line_width) \
    X(cairo_set_source_rgb) X(cairo_set_source_rgba) X(cairo_show_page) X(cairo_show_text) X(cairo_stroke) \
    X(cairo_surface_destroy) X(cairo_surface_finish) X(cairo_surface_status) \
    X(cairo_surface_write_to_png_stream) X(cairo_svg_surface_create_for_stream) X(cairo_text_extents) \
    X(cairo_translate)
DYNLIB_TABLE(cairo_lib, CAIRO_FUNCS, "libcairo.so.2", "libcairo2", "cairo (figures)");
#define cairo_clip DYNLIB_FN(cairo_lib, cairo_clip)
#define cairo_close_path DYNLIB_FN(cairo_lib, cairo_close_path)
#define cairo_create DYNLIB_FN(cairo_lib, cairo_create)
#define cairo_destroy DYNLIB_FN(cairo_lib, cairo_destroy)
#define cairo_fill DYNLIB_FN(cairo_lib, cairo_fill)
#define cairo_image_surface_create DYNLIB_FN(cairo_lib, cairo_image_surface_create)
#define cairo_line_to DYNLIB_FN(cairo_lib, cairo_line_to)
#define cairo_move_to DYNLIB_FN(cairo_lib, cairo_move_to)
#define cairo_new_path DYNLIB_FN(cairo_lib, cairo_new_path)
#define cairo_paint DYNLIB_FN(cairo_lib, cairo_paint)
#define cairo_pdf_surface_create_for_stream DYNLIB_FN(cairo_lib, cairo_pdf_surface_create_for_stream)
#define cairo_rectangle DYNLIB_FN(cairo_lib, cairo_rectangle)
#define cairo_restore DYNLIB_FN(cairo_lib, cairo_restore)
#define cairo_rotate DYNLIB_FN(cairo_lib, cairo_rotate)
#define cairo_save DYNLIB_FN(cairo_lib, cairo_save)
#define cairo_select_font_face DYNLIB_FN(cairo_lib, cairo_select_font_face)
#define cairo_set_dash DYNLIB_FN(cairo_lib, cairo_set_dash)
#define cairo_set_font_size DYNLIB_FN(cairo_lib, cairo_set_font_size)
#define cairo_set_line_width DYNLIB_FN(cairo_lib, cairo_set_line_width)
#define cairo_set_source_rgb DYNLIB_FN(cairo_lib, cairo_set_source_rgb)
#define cairo_set_source_rgba DYNLIB_FN(cairo_lib, cairo_set_source_rgba)
#define cairo_show_page DYNLIB_FN(cairo_lib, cairo_show_page)
#define cairo_show_text DYNLIB_FN(cairo_lib, cairo_show_text)
#define cairo_stroke DYNLIB_FN(cairo_lib, cairo_stroke)
#define cairo_surface_destroy DYNLIB_FN(cairo_lib, cairo_surface_destroy)
#define cairo_surface_finish DYNLIB_FN(cairo_lib, cairo_surface_finish)
#define cairo_surface_status DYNLIB_FN(cairo_lib, cairo_surface_status)
#define cairo_surface_write_to_png_stream DYNLIB_FN(cairo_lib, cairo_surface_write_to_png_stream)
#define cairo_svg_surface_create_for_stream DYNLIB_FN(cairo_lib, cairo_svg_surface_create_for_stream)
#define cairo_text_extents DYNLIB_FN(cairo_lib, cairo_text_extents)
#define cairo_translate DYNLIB_FN(cairo_lib, cairo_translate)

/* 0 when cairo is there, else -1: err at path (nothing written) */
static int cairo_ready(const char *path, EdError *err)
{
    char why[400];
    return dynlib_load(&cairo_lib, why, sizeof why) < 0 ? ed_fail(err, path, 0, "%s", why) : 0;
}

#define MAX_PANELS 8
#define MAX_SERIES 32
#define MAX_SPANS  1024

typedef struct Series {
    int     panel, axis, style;
    char    label[64];
    double *x, *y;
    int     n;
    unsigned rgb;
    double  width, alpha;
    int     dashed;
} Series;

typedef struct Span { double x0, x1; unsigned argb; char label[32]; } Span;

typedef struct Panel {
    char   title[128], xlabel[64], ylabel[2][64];
    double weight;
    int    naxes, xclock, fixed_x, fixed_y[2];
    double x0, x1, y0[2], y1[2];
} Panel;

struct Plot {
    char   title[128], xlabel[64];
    Panel  pn[MAX_PANELS];
    int    npanels, cols;
    Series s[MAX_SERIES];
    int    ns;
    Span   sp[MAX_SPANS];
    int    nsp;
};

Plot *plot_new(const char *title, const char *xlabel)
{
    Plot *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    ed_strlcpy(p->title, title ? title : "", sizeof p->title);
    ed_strlcpy(p->xlabel, xlabel ? xlabel : "", sizeof p->xlabel);
    return p;
}

void plot_free(Plot *p)
{
    if (!p)
        return;
    for (int i = 0; i < p->ns; i++) /* each series' own arrays */
        ED_FREE_ALL(p->s[i].x, p->s[i].y);
    free(p);
}

int plot_panel(Plot *p, const char *ylabel, double weight)
{
    if (!p || p->npanels >= MAX_PANELS)
        return -1;
    Panel *pn = &p->pn[p->npanels];
    ed_strlcpy(pn->ylabel[0], ylabel ? ylabel : "", sizeof pn->ylabel[0]);
    pn->weight = weight > 0 ? weight : 1;
    pn->naxes = 1;
    return p->npanels++;
}

int plot_line(Plot *p, int panel, const char *label, const double *x, const double *y, int n, unsigned rgb,
              double width, int dashed)
{
    if (!p || panel < 0 || panel >= p->npanels || p->ns >= MAX_SERIES || n < 0)
        return -1;
    Series *s = &p->s[p->ns];
    memset(s, 0, sizeof *s);
    s->x = malloc((size_t)(n ? n : 1) * sizeof *s->x);
    s->y = malloc((size_t)(n ? n : 1) * sizeof *s->y);
    if (!s->x || !s->y) {
        free(s->x);
        free(s->y);
        return -1;
    }
    if (n) {
        memcpy(s->x, x, (size_t)n * sizeof *x);
        memcpy(s->y, y, (size_t)n * sizeof *y);
    }
    s->n = n;
    s->panel = panel;
    ed_strlcpy(s->label, label ? label : "", sizeof s->label);
    s->rgb = rgb;
    s->width = width > 0 ? width : 1;
    s->dashed = dashed;
    s->alpha = 1;
    p->ns++;
    return 0;
}

int plot_style(Plot *p, int axis, int style, double alpha)
{
    if (!p || p->ns == 0 || axis < 0 || axis > 1)
        return -1;
    Series *s = &p->s[p->ns - 1];
    s->axis = axis;
    s->style = style;
    s->alpha = alpha;
    if (axis == 1 && p->pn[s->panel].naxes < 2)
        p->pn[s->panel].naxes = 2;
    return 0;
}

void plot_columns(Plot *p, int cols)
{
    if (p)
        p->cols = cols > 1 ? cols : 1;
}

int plot_axes(Plot *p, int panel, const PlotAxes *a)
{
    if (!p || panel < 0 || panel >= p->npanels)
        return -1;
    Panel *pn = &p->pn[panel];
    ed_strlcpy(pn->title, a->title ? a->title : "", sizeof pn->title);
    ed_strlcpy(pn->xlabel, a->xlabel ? a->xlabel : "", sizeof pn->xlabel);
    if (a->ylabel2) {
        ed_strlcpy(pn->ylabel[1], a->ylabel2, sizeof pn->ylabel[1]);
        pn->naxes = 2;
    }
    pn->xclock = a->xclock;
    pn->fixed_x = a->x1 > a->x0;
    pn->x0 = a->x0, pn->x1 = a->x1;
    for (int k = 0; k < 2; k++) {
        pn->fixed_y[k] = a->y1[k] > a->y0[k];
        pn->y0[k] = a->y0[k], pn->y1[k] = a->y1[k];
    }
    return 0;
}

static int dbl_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void plot_robust_range(double *v, int n, double *lo, double *hi)
{
    int m = 0;
    *lo = *hi = 0;
    for (int i = 0; i < n; i++)
        if (isfinite(v[i]))
            v[m++] = v[i];
    if (m < 20)
        return;
    qsort(v, (size_t)m, sizeof *v, dbl_cmp);
    double a = v[m / 20], b = v[m - 1 - m / 20], pad = (b - a) + 1.0;
    if (v[0] < a - pad || v[m - 1] > b + pad) {
        *lo = fmax(v[0], a - pad);
        *hi = fmin(v[m - 1], b + pad);
    }
}

int plot_span(Plot *p, double x0, double x1, unsigned argb, const char *label)
{
    if (!p || p->nsp >= MAX_SPANS)
        return -1;
    p->sp[p->nsp++] = (Span){x0, x1, argb, ""};
    ed_strlcpy(p->sp[p->nsp - 1].label, label ? label : "", sizeof p->sp[0].label);
    return 0;
}

/* A "nice" tick step for a range. */
static double nice_step(double range, int target)
{
    double raw = range / (target > 0 ? target : 5);
    double mag = pow(10, floor(log10(raw)));
    double f = raw / mag;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

static void set_rgb(cairo_t *cr, unsigned rgb, double alpha)
{
    cairo_set_source_rgba(cr, ((rgb >> 16) & 255) / 255.0, ((rgb >> 8) & 255) / 255.0, (rgb & 255) / 255.0, alpha);
}

/* Text with its reference point at x (align 0 left, 0.5 centre, 1 right), baseline y. */
static void text(cairo_t *cr, double x, double y, const char *s, double align)
{
    cairo_text_extents_t e;
    cairo_text_extents(cr, s, &e);
    cairo_move_to(cr, x - e.x_advance * align, y);
    cairo_show_text(cr, s);
}

static void xtick_label(const Panel *pn, double x, double step, char *buf, size_t n)
{
    if (pn->xclock) {
        long t = (long)floor(x + 0.5);
        snprintf(buf, n, "%02ld:%02ld", (t / 3600) % 100, (t / 60) % 60);
    } else
        snprintf(buf, n, "%g", fabs(x) < 1e-9 * step ? 0.0 : x);
}

/* The range of the finite values of panel k's series on one axis (y) or on x. */
static void data_range(const Plot *p, int k, int axis, int want_x, double *lo, double *hi)
{
    *lo = INFINITY, *hi = -INFINITY;
    for (int i = 0; i < p->ns; i++) {
        const Series *s = &p->s[i];
        if ((k >= 0 && s->panel != k) || (!want_x && s->axis != axis))
            continue;
        const double *v = want_x ? s->x : s->y;
        for (int q = 0; q < s->n; q++)
            if (isfinite(v[q]))
                *lo = fmin(*lo, v[q]), *hi = fmax(*hi, v[q]);
    }
}

/* A panel's frame on the page: its plotting area l … r × t … b, the x range x0 … x1 and each
 * y axis's range y0 … y1; xp and yp put a value on the page. */
typedef struct Frame {
    double l, t, r, b, x0, x1, y0[2], y1[2];
} Frame;

static double xp(const Frame *f, double v)
{
    return f->l + (v - f->x0) / (f->x1 - f->x0) * (f->r - f->l);
}

static double yp(const Frame *f, double v, int a)
{
    return f->b - (v - f->y0[a]) / (f->y1[a] - f->y0[a]) * (f->b - f->t);
}

/* Each y axis's range of panel k: the panel's fixed one, else its series' values, padded by 5 %
 * (±1 about a single value, or 0). */
static void panel_y_ranges(const Plot *p, int k, Frame *f)
{
    const Panel *pn = &p->pn[k];
    for (int a = 0; a < 2; a++) {
        if (pn->fixed_y[a]) {
            f->y0[a] = pn->y0[a], f->y1[a] = pn->y1[a];
            continue;
        }
        data_range(p, k, a, 0, &f->y0[a], &f->y1[a]);
        if (!(f->y1[a] > f->y0[a])) {
            double c = isfinite(f->y0[a]) ? f->y0[a] : 0;
            f->y0[a] = c - 1, f->y1[a] = c + 1;
        }
        double pad = 0.05 * (f->y1[a] - f->y0[a]);
        f->y0[a] -= pad, f->y1[a] += pad;
    }
}

/* The spans (tunnels, curves, …) across the frame's height, under everything else. */
static void draw_spans(const Plot *p, cairo_t *cr, const Frame *f)
{
    for (int i = 0; i < p->nsp; i++) {
        const Span *s = &p->sp[i];
        double a = fmax(s->x0, f->x0), e = fmin(s->x1, f->x1);
        if (e <= a)
            continue;
        set_rgb(cr, s->argb, 1.0 - ((s->argb >> 24) & 255) / 255.0);
        cairo_rectangle(cr, xp(f, a), f->t, fmax(xp(f, e) - xp(f, a), 0.8), f->b - f->t);
        cairo_fill(cr);
    }
}

/* The grid and the ticks: y's of each axis (the grid lines of the first), x's (labelled under
 * the frame with xticks); then the frame. */
static void draw_grid(const Panel *pn, cairo_t *cr, const Frame *f, int xticks)
{
    cairo_set_line_width(cr, 0.5);
    cairo_set_font_size(cr, 9);
    char buf[32];
    for (int a = 0; a < pn->naxes; a++) {
        double ystep = nice_step(f->y1[a] - f->y0[a], 5);
        for (double y = ceil(f->y0[a] / ystep) * ystep; y <= f->y1[a] + 1e-9 * ystep; y += ystep) {
            if (a == 0) {
                cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
                cairo_move_to(cr, f->l, yp(f, y, a));
                cairo_line_to(cr, f->r, yp(f, y, a));
                cairo_stroke(cr);
            }
            snprintf(buf, sizeof buf, "%g", fabs(y) < 1e-9 * ystep ? 0.0 : y);
            cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
            text(cr, a == 0 ? f->l - 5 : f->r + 5, yp(f, y, a) + 3, buf, a == 0 ? 1 : 0);
        }
    }
    double x0 = f->x0, x1 = f->x1;
    double xstep = pn->xclock ? (x1 - x0 > 7200 ? 1800 : x1 - x0 > 1800 ? 600 : 300) : nice_step(x1 - x0, 10);
    for (double x = ceil(x0 / xstep) * xstep; x <= x1 + 1e-9 * xstep; x += xstep) {
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
        cairo_move_to(cr, xp(f, x), f->t);
        cairo_line_to(cr, xp(f, x), f->b);
        cairo_stroke(cr);
        if (xticks) {
            xtick_label(pn, x, xstep, buf, sizeof buf);
            cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
            text(cr, xp(f, x), f->b + 12, buf, 0.5);
        }
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 0.8);
    cairo_rectangle(cr, f->l, f->t, f->r - f->l, f->b - f->t);
    cairo_stroke(cr);
}

/* The y labels, rotated, beside the tick labels; with own_title the panel's title above and its
 * x label under. */
static void draw_labels(const Panel *pn, cairo_t *cr, const Frame *f, int own_title)
{
    double l = f->l, t = f->t, r = f->r, b = f->b;
    cairo_set_font_size(cr, 10);
    for (int a = 0; a < pn->naxes; a++) {
        cairo_save(cr);
        cairo_translate(cr, a == 0 ? l - 49 : r + 52, (t + b) / 2);
        cairo_rotate(cr, -M_PI / 2);
        text(cr, 0, 0, pn->ylabel[a], 0.5);
        cairo_restore(cr);
    }
    if (own_title) {
        cairo_set_font_size(cr, 12);
        text(cr, (l + r) / 2, t - 22, pn->title, 0.5);
        if (pn->xlabel[0]) {
            cairo_set_font_size(cr, 10);
            text(cr, (l + r) / 2, b + 26, pn->xlabel, 0.5);
        }
    }
}

/* Panel k's series, clipped to the frame: lines (broken at a NAN), stairs (a value holds until
 * the next x) or a filled area down to the axis. */
static void draw_series(const Plot *p, int k, cairo_t *cr, const Frame *f)
{
    cairo_save(cr);
    cairo_rectangle(cr, f->l, f->t, f->r - f->l, f->b - f->t);
    cairo_clip(cr);
    for (int i = 0; i < p->ns; i++) {
        const Series *s = &p->s[i];
        if (s->panel != k)
            continue;
        int a = s->axis;
        cairo_new_path(cr);
        double dash[] = {4.0, 3.0};
        cairo_set_dash(cr, dash, s->dashed ? 2 : 0, 0);
        int pen = 0, first = -1, last = -1;
        for (int q = 0; q < s->n; q++) {
            if (!isfinite(s->x[q]) || !isfinite(s->y[q])) {
                pen = 0;
                continue;
            }
            double x = xp(f, s->x[q]), y = yp(f, s->y[q], a);
            if (!pen)
                cairo_move_to(cr, x, y);
            else if (s->style == PLOT_STAIRS) {
                cairo_line_to(cr, x, yp(f, s->y[last], a));
                cairo_line_to(cr, x, y);
            } else
                cairo_line_to(cr, x, y);
            if (first < 0)
                first = q;
            last = q;
            pen = 1;
        }
        if (s->style == PLOT_FILL && first >= 0) {
            cairo_line_to(cr, xp(f, s->x[last]), f->b);
            cairo_line_to(cr, xp(f, s->x[first]), f->b);
            cairo_close_path(cr);
            set_rgb(cr, s->rgb, s->alpha);
            cairo_fill(cr);
        } else {
            set_rgb(cr, s->rgb, 1.0);
            cairo_set_line_width(cr, s->width);
            cairo_stroke(cr);
        }
        cairo_set_dash(cr, NULL, 0, 0);
    }
    cairo_restore(cr);
}

/* The legend: panel k's series, and the span kinds in the first panel (each kind once); above
 * a panel with its own title, inside the top left corner of a stacked one. */
static void draw_legend(const Plot *p, int k, cairo_t *cr, const Frame *f, int own_title)
{
    double lx = own_title ? f->l : f->l + 8, ly = own_title ? f->t - 6 : f->t + 12;
    cairo_set_font_size(cr, 9);
    for (int i = 0; i < p->ns; i++) {
        const Series *s = &p->s[i];
        if (s->panel != k || !s->label[0])
            continue;
        set_rgb(cr, s->rgb, 1.0);
        cairo_set_line_width(cr, 2);
        cairo_move_to(cr, lx, ly - 3);
        cairo_line_to(cr, lx + 16, ly - 3);
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_move_to(cr, lx + 20, ly);
        cairo_show_text(cr, s->label);
        cairo_text_extents_t te;
        cairo_text_extents(cr, s->label, &te);
        lx += 30 + te.x_advance;
    }
    if (k != 0)
        return;
    unsigned seen[16];
    int nseen = 0;
    for (int i = 0; i < p->nsp && nseen < 16; i++) {
        int dup = 0;
        for (int q = 0; q < nseen; q++)
            dup |= seen[q] == p->sp[i].argb;
        if (dup || !p->sp[i].label[0])
            continue;
        seen[nseen++] = p->sp[i].argb;
        set_rgb(cr, p->sp[i].argb, 1.0 - ((p->sp[i].argb >> 24) & 255) / 255.0);
        cairo_rectangle(cr, lx, ly - 8, 14, 9);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_move_to(cr, lx + 18, ly);
        cairo_show_text(cr, p->sp[i].label);
        cairo_text_extents_t te;
        cairo_text_extents(cr, p->sp[i].label, &te);
        lx += 28 + te.x_advance;
    }
}

/* Draw panel k with its plotting area l … r × t … b and x range x0 … x1; with xticks the
 * tick labels go under it, with own_title the panel's title and legend go above it. */
static void draw_panel(const Plot *p, int k, cairo_t *cr, double l, double t, double r, double b, double x0,
                       double x1, int xticks, int own_title)
{
    const Panel *pn = &p->pn[k];
    Frame f = {l, t, r, b, x0, x1, {0, 0}, {0, 0}};
    panel_y_ranges(p, k, &f);
    draw_spans(p, cr, &f);
    draw_grid(pn, cr, &f, xticks);
    draw_labels(pn, cr, &f, own_title);
    draw_series(p, k, cr, &f);
    draw_legend(p, k, cr, &f, own_title);
}

static void draw(const Plot *p, cairo_t *cr, double W, double H)
{
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 13);
    cairo_set_source_rgb(cr, 0, 0, 0);
    if (p->cols > 1) { /* a grid: every panel its own chart (title, x axis) */
        text(cr, W / 2, 18, p->title, 0.5);
        int rows = (p->npanels + p->cols - 1) / p->cols;
        double cw = W / p->cols, ch = (H - 26) / (rows > 0 ? rows : 1);
        for (int k = 0; k < p->npanels; k++) {
            const Panel *pn = &p->pn[k];
            double X = (k % p->cols) * cw, Y = 26 + (k / p->cols) * ch;
            double x0 = pn->x0, x1 = pn->x1;
            if (!pn->fixed_x)
                data_range(p, k, 0, 1, &x0, &x1);
            if (!(x1 > x0))
                x0 = 0, x1 = 1;
            draw_panel(p, k, cr, X + 64, Y + 44, X + cw - (pn->naxes == 2 ? 64 : 20), Y + ch - 40, x0, x1, 1, 1);
        }
        return;
    }
    /* stacked over one shared x axis */
    double ml = 62, mr = 16, mt = 30, mb = 40, gap = 14;
    double xmin, xmax;
    data_range(p, -1, 0, 1, &xmin, &xmax);
    if (!(xmax > xmin))
        xmin = 0, xmax = 1;
    double wsum = 0, right = 0;
    for (int k = 0; k < p->npanels; k++) {
        wsum += p->pn[k].weight;
        if (p->pn[k].naxes == 2)
            right = 46;
    }
    double ph_total = H - mt - mb - gap * (p->npanels > 0 ? p->npanels - 1 : 0);
    double pw = W - ml - mr - right;
    cairo_move_to(cr, ml, 19);
    cairo_show_text(cr, p->title);
    double top = mt;
    for (int k = 0; k < p->npanels; k++) {
        double ph = ph_total * p->pn[k].weight / (wsum > 0 ? wsum : 1);
        draw_panel(p, k, cr, ml, top, ml + pw, top + ph, xmin, xmax, k == p->npanels - 1, 0);
        top += ph + gap;
    }
    cairo_set_font_size(cr, 10);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, ml + pw / 2, H - 10, p->xlabel, 0.5);
}

/* cairo's stream writer: into the OutFile's stream */
static cairo_status_t to_file(void *closure, const unsigned char *data, unsigned int n)
{
    return fwrite(data, 1, n, (FILE *)closure) == n ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

/* Phase 1 of writing a plot file: path through an OutFile (src/outfile.h: whole or not at all,
 * never into /dev or through a link) and a cairo surface of W × H on it, of kind 's' (SVG), 'p'
 * (PDF) or 'i' (an image, written as PNG at the end); NULL with err when either fails (what: the
 * file's kind for the message). */
static cairo_surface_t *surface_open(OutFile *o, const char *path, char kind, double W, double H, const char *what,
                                     EdError *err)
{
    if (outfile_open(o, path) < 0) {
        ed_fail(err, path, 0, "cannot write: %s", outfile_error(o));
        return NULL;
    }
    cairo_surface_t *sf = kind == 's'   ? cairo_svg_surface_create_for_stream(to_file, o->fp, W, H)
                          : kind == 'p' ? cairo_pdf_surface_create_for_stream(to_file, o->fp, W, H)
                                        : cairo_image_surface_create(CAIRO_FORMAT_ARGB32, (int)W, (int)H);
    if (cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(sf);
        outfile_abort(o);
        ed_fail(err, path, 0, "cannot create the %s file", what);
        return NULL;
    }
    return sf;
}

/* The last phase: surface sf finished and freed, the OutFile kept when rc is 0 and cairo wrote
 * all, else dropped (nothing left at path).  0 or -1 with err. */
static int surface_close(cairo_surface_t *sf, OutFile *o, int rc, const char *path, const char *what, EdError *err)
{
    cairo_surface_finish(sf);
    if (!rc && cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS)
        rc = ed_fail(err, path, 0, "cannot write the %s file", what);
    cairo_surface_destroy(sf);
    if (rc) {
        outfile_abort(o);
        return rc;
    }
    if (outfile_close(o) < 0)
        return ed_fail(err, path, 0, "cannot write: %s", strerror(errno));
    return 0;
}

int plot_write(const Plot *p, const char *path, double W, double H, EdError *err)
{
    const char *dot = strrchr(path, '.');
    int svg = dot && !strcasecmp(dot, ".svg"), pdf = dot && !strcasecmp(dot, ".pdf");
    int png = dot && !strcasecmp(dot, ".png");
    if (!svg && !pdf && !png)
        return ed_fail(err, path, 0, "unknown plot format (use .png, .svg or .pdf)");
    if (cairo_ready(path, err) < 0)
        return -1;
    OutFile o;
    cairo_surface_t *sf = surface_open(&o, path, svg ? 's' : pdf ? 'p' : 'i', W, H, "plot", err);
    if (!sf)
        return -1;
    cairo_t *cr = cairo_create(sf);
    draw(p, cr, W, H);
    cairo_destroy(cr);
    int rc = 0;
    if (png && cairo_surface_write_to_png_stream(sf, to_file, o.fp) != CAIRO_STATUS_SUCCESS)
        rc = ed_fail(err, path, 0, "cannot write the PNG file");
    return surface_close(sf, &o, rc, path, "plot", err);
}

/* ---- a printable document and a chart as SVG text (issue 27: the trainer's per-driver PDF and
 * the desk's HTML page) ---- */

#define DOC_W 842.0 /* A4 landscape, points */
#define DOC_H 595.0
#define DOC_MARGIN 28.0
#define DOC_FONT 6.4 /* monospace: a report's 170-column rows fit the width */
#define DOC_LEAD 8.0

static void doc_header(cairo_t *cr, const char *title, int page)
{
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 10);
    cairo_move_to(cr, DOC_MARGIN, DOC_MARGIN - 8);
    cairo_show_text(cr, title);
    char pg[32];
    snprintf(pg, sizeof pg, "page %d", page);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 8);
    text(cr, DOC_W - DOC_MARGIN, DOC_H - 10, pg, 1.0);
}

int plot_write_document(const char *path, const char *title, const char *const *lines, int nlines,
                        const Plot *const *charts, int ncharts, int *pages, EdError *err)
{
    if (cairo_ready(path, err) < 0)
        return -1;
    OutFile o;
    cairo_surface_t *sf = surface_open(&o, path, 'p', DOC_W, DOC_H, "PDF", err);
    if (!sf)
        return -1;
    cairo_t *cr = cairo_create(sf);
    int per = (int)((DOC_H - 2 * DOC_MARGIN) / DOC_LEAD), page = 0;
    for (int i = 0; i < nlines || (i == 0 && nlines == 0); i += per) {
        if (page)
            cairo_show_page(cr);
        doc_header(cr, title, ++page);
        cairo_select_font_face(cr, "monospace", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
        cairo_set_font_size(cr, DOC_FONT);
        for (int k = i; k < nlines && k < i + per; k++) {
            cairo_move_to(cr, DOC_MARGIN, DOC_MARGIN + 6 + (k - i) * DOC_LEAD);
            cairo_show_text(cr, lines[k]);
        }
        if (nlines == 0)
            break;
    }
    for (int c = 0; c < ncharts; c++) { /* each chart a page of its own, under the title */
        cairo_show_page(cr);
        doc_header(cr, title, ++page);
        cairo_save(cr);
        cairo_translate(cr, DOC_MARGIN, DOC_MARGIN);
        draw(charts[c], cr, DOC_W - 2 * DOC_MARGIN, DOC_H - 2 * DOC_MARGIN - 6);
        cairo_restore(cr);
    }
    cairo_destroy(cr);
    if (surface_close(sf, &o, 0, path, "PDF", err) < 0)
        return -1;
    if (pages)
        *pages = page;
    return 0;
}

int plot_svg_text(const Plot *p, double W, double H, char **out, size_t *len, EdError *err)
{
    *out = NULL;
    *len = 0;
    if (cairo_ready("", err) < 0)
        return -1;
    FILE *mem = open_memstream(out, len);
    if (!mem)
        return ed_fail(err, "", 0, "out of memory");
    cairo_surface_t *sf = cairo_svg_surface_create_for_stream(to_file, mem, W, H);
    int rc = 0;
    if (cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS) {
        rc = ed_fail(err, "", 0, "cannot make the SVG");
    } else {
        cairo_t *cr = cairo_create(sf);
        draw(p, cr, W, H);
        cairo_destroy(cr);
        cairo_surface_finish(sf);
        if (cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS)
            rc = ed_fail(err, "", 0, "cannot make the SVG");
    }
    cairo_surface_destroy(sf);
    if (fclose(mem) != 0 && !rc)
        rc = ed_fail(err, "", 0, "out of memory");
    if (rc) {
        free(*out);
        *out = NULL;
        *len = 0;
    }
    return rc;
}
