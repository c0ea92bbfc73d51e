/* coach_plot.h — the picture of `coach DRIVER --plot F` (issue 29): the litres each of the
 * driver's top habits cost per run, over the days of the runs, one line per habit, and the
 * run's gap to the plan; PNG, SVG or PDF by F's extension (plot.h). */
#ifndef ED_COACH_PLOT_H
#define ED_COACH_PLOT_H

#include "../scores/coach_store.h"

/* The top ntop habits of r (its ranking) against days since r's first run.  0, or -1 with err. */
int coach_plot_write(const CoachReport *r, const char *driver, int ntop, const char *path, EdError *err);

#endif
