/* runplot.h — the four results graphs of Salvador Zuriaga 2016 §3.5 as data, for any renderer.
 *
 *   1  time–distance ("gear graphic"): km against the time of day, actual and timetable
 *   2  speed and the maximum speed over the altitude profile (against km)
 *   3  notch / brake position over the altitude profile (against km)
 *   4  fuel flow (l/h, whole unit) and cumulative fuel (l) (against km)
 *
 * The terminal results screen (results_draw.c) and `ecodrive plot` (src/cli/cmd_plot.c,
 * through runplot_chart and the one cairo renderer, plot.h) draw the same RunPlot, so the
 * graphs are defined once.  No curses here.
 */
#ifndef ED_RUNPLOT_H
#define ED_RUNPLOT_H

#include "../src/debrief.h"
#include "../src/sim.h"
#include "plot.h"

#define RP_GRAPHS 4
#define RP_MAX_SERIES 5

typedef enum { RP_LINE, RP_STAIRS, RP_POINTS } RpStyle;

typedef struct RpSeries {
    const char *name;
    int         axis;   /* 0 left axis, 1 right axis */
    RpStyle     style;
    int         color;  /* 0 … 3: a palette index; 3 is the background (profile) */
    int         n;
    double     *x, *y;
    int         dashed;  /* 1: the plan's series, dashed (told apart in monochrome too) */
} RpSeries;

typedef struct RpGraph {
    const char *title, *xlabel, *ylabel[2];
    int         xclock;       /* x is a time of day in s: label as hh:mm */
    int         naxes;        /* 1 or 2 */
    double      x0, x1, y0[2], y1[2];
    RpSeries    s[RP_MAX_SERIES];
    int         ns;
} RpGraph;

typedef struct RunPlot {
    RpGraph g[RP_GRAPHS];
    double *buf;              /* one allocation behind every series */
} RunPlot;

/* Build the graphs from the rows of a run (rows[0] at the start) on sim's line
 * and stock (only the line, stock and origin time of sim are used).
 * Returns 0, or -1 when out of memory. Free with runplot_free. */
int  runplot_build(RunPlot *p, const Sim *sim, const SimRow *rows, int n);
/* runplot_build with the reference plan's drive (plan[0..np−1], np may be 0) drawn over the
 * driver's, dashed: its time–distance, speed, notch and cumulative fuel. */
int  runplot_build_plan(RunPlot *p, const Sim *sim, const SimRow *rows, int n, const DrivePt *plan, int np);
/* Narrow the graphs to the part from station from to station to (drive --from --to): the
 * km graphs to its km, the time–distance graph to its km and from its start's departure to
 * its end's arrival (or the drives' end, when later). */
void runplot_part(RunPlot *p, const Line *l, int from, int to);
void runplot_free(RunPlot *p);

/* The four graphs as one chart for plot_write (2 × 2, the palette of the results screen),
 * titled title; NULL when out of memory.  Free with plot_free. */
Plot *runplot_chart(const RunPlot *p, const char *title);

/* Format a value on graph g's x axis (km, or hh:mm for a clock). */
void runplot_xlabel(const RpGraph *g, double x, char *buf, int n);

#endif
