/* cmd_scores_plot.h — `scores plot --driver` (cmd_scores_plot.c). */
#ifndef ED_CMD_SCORES_PLOT_H
#define ED_CMD_SCORES_PLOT_H

#include "../err.h"

struct Store;

/* `scores plot --driver D --out FILE`: D's runs (on line_hash / stock_hash
 * when not NULL) over time: score and fuel per km per group, each penalty.  0, or -1 with err. */
int scores_plot_driver(struct Store *st, const char *driver, const char *line_hash, const char *stock_hash,
                       const char *out, EdError *err);
/* The same chart, made and not written: *out (plot_free it).  0, or -1 with err. */
struct Plot;
int scores_plot_driver_build(struct Store *st, const char *driver, const char *line_hash, const char *stock_hash,
                             struct Plot **out, EdError *err);

#endif
