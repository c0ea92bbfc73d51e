#include "plot.h"

#include <cairo/cairo-pdf.h>
#include <cairo/cairo-svg.h>
#include <cairo/cairo.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define MAX_PANELS 8
#define MAX_SERIES 32
#define MAX_SPANS  1024

typedef struct Series {
    int     panel;
    char    label[64];
    double *x, *y;
    int     n;
    unsigned rgb;
    double  width;
    int     dashed;
} Series;

typedef struct Span { double x0, x1; unsigned argb; char label[32]; } Span;

struct Plot {
    char   title[128], xlabel[64];
    char   ylabel[MAX_PANELS][64];
    double weight[MAX_PANELS];
    int    npanels;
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
    for (int i = 0; i < p->ns; i++) {
        free(p->s[i].x);
        free(p->s[i].y);
    }
    free(p);
}

int plot_panel(Plot *p, const char *ylabel, double weight)
{
    if (!p || p->npanels >= MAX_PANELS)
        return -1;
    ed_strlcpy(p->ylabel[p->npanels], ylabel ? ylabel : "", sizeof p->ylabel[0]);
    p->weight[p->npanels] = weight > 0 ? weight : 1;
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
    p->ns++;
    return 0;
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

static void draw(const Plot *p, cairo_t *cr, double W, double H)
{
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    double ml = 62, mr = 16, mt = 30, mb = 40, gap = 14;
    double xmin = INFINITY, xmax = -INFINITY;
    for (int i = 0; i < p->ns; i++)
        for (int k = 0; k < p->s[i].n; k++)
            if (isfinite(p->s[i].x[k]))
                xmin = fmin(xmin, p->s[i].x[k]), xmax = fmax(xmax, p->s[i].x[k]);
    if (!(xmax > xmin))
        xmin = 0, xmax = 1;
    double wsum = 0;
    for (int k = 0; k < p->npanels; k++)
        wsum += p->weight[k];
    double ph_total = H - mt - mb - gap * (p->npanels > 0 ? p->npanels - 1 : 0);
    double pw = W - ml - mr;
    cairo_set_font_size(cr, 13);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, ml, 19);
    cairo_show_text(cr, p->title);
    double top = mt;
    double xstep = nice_step(xmax - xmin, 10);
    for (int k = 0; k < p->npanels; k++) {
        double ph = ph_total * p->weight[k] / (wsum > 0 ? wsum : 1);
        double ymin = INFINITY, ymax = -INFINITY;
        for (int i = 0; i < p->ns; i++)
            if (p->s[i].panel == k)
                for (int q = 0; q < p->s[i].n; q++)
                    if (isfinite(p->s[i].y[q]))
                        ymin = fmin(ymin, p->s[i].y[q]), ymax = fmax(ymax, p->s[i].y[q]);
        if (!(ymax > ymin)) {
            double c = isfinite(ymin) ? ymin : 0;
            ymin = c - 1, ymax = c + 1;
        }
        double pad = 0.05 * (ymax - ymin);
        ymin -= pad, ymax += pad;
#define XP(v) (ml + ((v) - xmin) / (xmax - xmin) * pw)
#define YP(v) (top + ph - ((v) - ymin) / (ymax - ymin) * ph)
        /* spans */
        for (int i = 0; i < p->nsp; i++) {
            const Span *s = &p->sp[i];
            double a = fmax(s->x0, xmin), b = fmin(s->x1, xmax);
            if (b <= a)
                continue;
            set_rgb(cr, s->argb, 1.0 - ((s->argb >> 24) & 255) / 255.0);
            cairo_rectangle(cr, XP(a), top, fmax(XP(b) - XP(a), 0.8), ph);
            cairo_fill(cr);
        }
        /* grid, ticks */
        cairo_set_line_width(cr, 0.5);
        cairo_set_font_size(cr, 9);
        double ystep = nice_step(ymax - ymin, 5);
        for (double y = ceil(ymin / ystep) * ystep; y <= ymax + 1e-9; y += ystep) {
            cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
            cairo_move_to(cr, ml, YP(y));
            cairo_line_to(cr, ml + pw, YP(y));
            cairo_stroke(cr);
            char buf[32];
            snprintf(buf, sizeof buf, "%g", fabs(y) < 1e-9 * ystep ? 0.0 : y);
            cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
            cairo_move_to(cr, ml - 6 - 5.0 * strlen(buf), YP(y) + 3);
            cairo_show_text(cr, buf);
        }
        for (double x = ceil(xmin / xstep) * xstep; x <= xmax + 1e-9; x += xstep) {
            cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
            cairo_move_to(cr, XP(x), top);
            cairo_line_to(cr, XP(x), top + ph);
            cairo_stroke(cr);
            if (k == p->npanels - 1) {
                char buf[32];
                snprintf(buf, sizeof buf, "%g", fabs(x) < 1e-9 * xstep ? 0.0 : x);
                cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
                cairo_move_to(cr, XP(x) - 2.5 * strlen(buf), top + ph + 12);
                cairo_show_text(cr, buf);
            }
        }
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, 0.8);
        cairo_rectangle(cr, ml, top, pw, ph);
        cairo_stroke(cr);
        /* y label */
        cairo_save(cr);
        cairo_set_font_size(cr, 10);
        cairo_move_to(cr, 13, top + ph / 2 + 3.0 * strlen(p->ylabel[k]));
        cairo_rotate(cr, -M_PI / 2);
        cairo_show_text(cr, p->ylabel[k]);
        cairo_restore(cr);
        /* series, clipped to the panel */
        cairo_save(cr);
        cairo_rectangle(cr, ml, top, pw, ph);
        cairo_clip(cr);
        for (int i = 0; i < p->ns; i++) {
            const Series *s = &p->s[i];
            if (s->panel != k)
                continue;
            set_rgb(cr, s->rgb, 1.0);
            cairo_set_line_width(cr, s->width);
            double dash[] = {4.0, 3.0};
            cairo_set_dash(cr, dash, s->dashed ? 2 : 0, 0);
            int pen = 0;
            for (int q = 0; q < s->n; q++) {
                if (!isfinite(s->x[q]) || !isfinite(s->y[q])) {
                    pen = 0;
                    continue;
                }
                if (pen)
                    cairo_line_to(cr, XP(s->x[q]), YP(s->y[q]));
                else
                    cairo_move_to(cr, XP(s->x[q]), YP(s->y[q]));
                pen = 1;
            }
            cairo_stroke(cr);
            cairo_set_dash(cr, NULL, 0, 0);
        }
        cairo_restore(cr);
        /* legend: the panel's series, and the span kinds in the first panel */
        double lx = ml + 8, ly = top + 12;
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
        if (k == 0) {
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
#undef XP
#undef YP
        top += ph + gap;
    }
    cairo_set_font_size(cr, 10);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, ml + pw / 2 - 3.0 * strlen(p->xlabel), H - 10);
    cairo_show_text(cr, p->xlabel);
}

int plot_write(const Plot *p, const char *path, double W, double H, EdError *err)
{
    const char *dot = strrchr(path, '.');
    cairo_surface_t *sf = NULL;
    int png = 0;
    if (dot && !strcasecmp(dot, ".svg"))
        sf = cairo_svg_surface_create(path, W, H);
    else if (dot && !strcasecmp(dot, ".pdf"))
        sf = cairo_pdf_surface_create(path, W, H);
    else if (dot && !strcasecmp(dot, ".png")) {
        sf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, (int)W, (int)H);
        png = 1;
    } else
        return ed_fail(err, path, 0, "unknown plot format (use .png, .svg or .pdf)");
    if (cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(sf);
        return ed_fail(err, path, 0, "cannot create the plot file");
    }
    cairo_t *cr = cairo_create(sf);
    draw(p, cr, W, H);
    cairo_destroy(cr);
    int rc = 0;
    if (png && cairo_surface_write_to_png(sf, path) != CAIRO_STATUS_SUCCESS)
        rc = ed_fail(err, path, 0, "cannot write the PNG file");
    cairo_surface_finish(sf);
    if (!rc && cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS)
        rc = ed_fail(err, path, 0, "cannot write the plot file");
    cairo_surface_destroy(sf);
    return rc;
}
