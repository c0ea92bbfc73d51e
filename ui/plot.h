/* plot.h — small charts with cairo: panels stacked over one shared x axis (km),
 * line series, shaded spans across every panel (tunnels, curves, …), written as PNG,
 * SVG or PDF by the file's extension.  The one cairo renderer: `compare --plot`,
 * `fit --plot`, and `ecodrive plot` (the four results graphs of runplot.h, laid out as a
 * 2 × 2 grid by runplot_chart).
 *
 *   Plot *p = plot_new("Measured and model", "km");
 *   int top = plot_panel(p, "speed km/h", 2.0), bot = plot_panel(p, "error km/h", 1.0);
 *   plot_span(p, 10.5, 11.7, PLOT_TUNNEL, "tunnel");
 *   plot_line(p, top, "measured", km, v, n, 0x1f77b4, 1.0, 0);
 *   plot_line(p, bot, "model − measured", km, e, n, 0xd62728, 1.0, 0);
 *   plot_write(p, "run.svg", 900, 600, &err);
 *   plot_free(p);
 *
 * Data are copied; a NAN y breaks a line.  Nothing here prints.
 */
#ifndef ED_PLOT_H
#define ED_PLOT_H

#include "../src/err.h"

#define PLOT_TUNNEL 0xb0505050u /* span colours, 0xAARRGGBB (AA = transparency: 0 opaque … 255 invisible) */
#define PLOT_CURVE  0xc0ff9900u
#define PLOT_STOP   0xd0808080u

typedef struct Plot Plot;

/* A new empty chart; NULL when out of memory.  Free with plot_free (NULL accepted). */
Plot *plot_new(const char *title, const char *xlabel);
void  plot_free(Plot *p);

/* Add a panel below the others; weight is its share of the height.  Returns its index, -1 on error. */
int plot_panel(Plot *p, const char *ylabel, double weight);

/* Add a line series (rgb 0xRRGGBB, width in points, dashed 0/1) to a panel.  Returns 0 or -1. */
int plot_line(Plot *p, int panel, const char *label, const double *x, const double *y, int n, unsigned rgb,
              double width, int dashed);

/* Restyle the series added last: axis 0 (left) or 1 (right: the panel gets a second
 * axis), style PLOT_LINE, PLOT_STAIRS (a value holds until the next x) or PLOT_FILL (the
 * area down to the axis, alpha its opacity).  Returns 0 or -1. */
enum { PLOT_LINE, PLOT_STAIRS, PLOT_FILL };
int plot_style(Plot *p, int axis, int style, double alpha);

/* Lay the panels out in a grid of cols columns, each its own chart with its own title,
 * x axis and legend above it (default 1: stacked over one shared x axis). */
void plot_columns(Plot *p, int cols);

/* A panel's own title, x label, right-axis label (NULL: none), x as a time of day in s
 * (ticks hh:mm), and fixed ranges (a range with hi <= lo is found from the data). */
typedef struct PlotAxes {
    const char *title, *xlabel, *ylabel2;
    int         xclock;
    double      x0, x1, y0[2], y1[2];
} PlotAxes;
int plot_axes(Plot *p, int panel, const PlotAxes *a);

/* Shade x0 … x1 across every panel (colour 0xAARRGGBB); label goes into the legend once per colour. */
int plot_span(Plot *p, double x0, double x1, unsigned argb, const char *label);

/* A y range that a few spikes do not set (the ±25–40 km/h of a workbench error where model and
 * log come to rest a metre apart): the 5th to 95th percentile of the finite values of v[0…n−1],
 * widened by its width + 1 on each side, clamped to the data.  *lo ≥ *hi (no range to fix)
 * when every value is within it or fewer than 20 are finite.  v is reordered. */
void plot_robust_range(double *v, int n, double *lo, double *hi);

/* Write the chart, width × height in points (PNG: pixels), format from the extension
 * (.png, .svg, .pdf).  Returns 0, or -1 with err (unknown extension, I/O error). */
int plot_write(const Plot *p, const char *path, double width, double height, EdError *err);

/* A printable PDF (A4 landscape): the text lines (monospace, as a terminal shows them: a
 * report's tables) over as many pages as they take, then each chart on a page of its own, every
 * page headed by title and numbered; *pages (may be NULL) the count.  Written whole or not at
 * all (src/outfile.h).  Returns 0, or -1 with err. */
int plot_write_document(const char *path, const char *title, const char *const *lines, int nlines,
                        const Plot *const *charts, int ncharts, int *pages, EdError *err);

/* The chart as SVG text (width × height points) in *out (malloc'd, *len bytes; NUL-terminated),
 * for a page that inlines it.  Returns 0, or -1 with err. */
int plot_svg_text(const Plot *p, double width, double height, char **out, size_t *len, EdError *err);

#endif
