/* cmd_scores_desk.h — the trainer's desk, administration side, of `ecodrive scores`
 * (cmd_scores_desk.c): rescore, delete, rename-driver, import of several files, and a
 * run's past judgements for `show`.  Each sub_* takes argv[0] = the subcommand. */
#ifndef ED_CMD_SCORES_DESK_H
#define ED_CMD_SCORES_DESK_H

#include "../debrief.h"
#include "../../scores/run_debrief.h"
#include "../setup.h"
#include "../status.h"

#include <cjson/cJSON.h>
#include <stdio.h>

struct Store;

EdStatus scores_sub_rescore(int argc, char **argv);
EdStatus scores_sub_delete(int argc, char **argv);
EdStatus scores_sub_rename_driver(int argc, char **argv);
EdStatus scores_sub_import(int argc, char **argv);
EdStatus scores_sub_class(int argc, char **argv); /* class add | list | remove */

/* `scores plot --driver D --out FILE` (cmd_scores_plot.c): D's runs (on line_hash / stock_hash
 * when not NULL) over time: score and fuel per km per group, each penalty.  0, or -1 with err. */
int scores_plot_driver(struct Store *st, const char *driver, const char *line_hash, const char *stock_hash,
                       const char *out, EdError *err);
/* The same chart, made and not written: *out (plot_free it).  0, or -1 with err. */
struct Plot;
int scores_plot_driver_build(struct Store *st, const char *driver, const char *line_hash, const char *stock_hash,
                             struct Plot **out, EdError *err);

/* The past judgements of run id (full id): printed as text on fp, or (json not NULL)
 * added to it as "judgements": [...].  Returns 0, or -1 when they cannot be read (the
 * message printed). */
/* cmd_scores.c: open the store db (NULL: the default, store_default_path) and drain its
 * pending runs, printing any notice.  read_only (a command that only reads): a store that
 * is not there is not created ("no such score store") unless runs are pending for it, and
 * one that cannot be written (a full disk) is read read-only (store_open_readonly).
 * ED_GO_ON, or ED_FAILED after printing why. */
EdStatus scores_open(const char *db, int read_only, struct Store **st);

int scores_show_judgements(struct Store *st, const char *id, FILE *fp, cJSON *json);

/* scores_run_debrief, RunDebrief: scores/run_debrief.h (the store's room). */

#endif
