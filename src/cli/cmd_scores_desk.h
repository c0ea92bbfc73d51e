/* cmd_scores_desk.h — the trainer's desk, administration side, of `ecodrive scores`
 * (cmd_scores_desk.c): rescore, delete, rename-driver, import of several files, and a
 * run's past judgements for `show`.  Each sub_* takes argv[0] = the subcommand. */
#ifndef ED_CMD_SCORES_DESK_H
#define ED_CMD_SCORES_DESK_H

#include "../debrief.h"
#include "../setup.h"
#include "../status.h"

#include <cjson/cJSON.h>
#include <stdio.h>

struct Store;

EdStatus scores_sub_rescore(int argc, char **argv);
EdStatus scores_sub_delete(int argc, char **argv);
EdStatus scores_sub_rename_driver(int argc, char **argv);
EdStatus scores_sub_import(int argc, char **argv);

/* `scores plot --driver D --out FILE` (cmd_scores_plot.c): D's runs (on line_hash / stock_hash
 * when not NULL) over time: score and fuel per km per group, each penalty.  0, or -1 with err. */
int scores_plot_driver(struct Store *st, const char *driver, const char *line_hash, const char *stock_hash,
                       const char *out, EdError *err);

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

/* cmd_scores.c: a stored run against the reference plan (issue 15), for `scores show` and
 * `plot RUN`: the run's line and stock loaded by their ids as they are now (default model
 * options, the stock's effects) when their content is still the run's, the reference plan
 * (report_reference_plan: from the store st's cache when it is there) and the run's trace as drive points (report_run_points), and the
 * sections of the one against the other (debrief_sections). */
struct RunRecord;
typedef struct RunDebrief {
    RunSetup        rs;          /* valid when have_rs (free with scores_run_debrief_free) */
    int             have_rs;
    DrivePt        *run, *plan;  /* the run's stored trace, the plan's drive */
    int             nrun, nplan;
    double          plan_fuel_l;
    int             keeps;       /* the plan keeps the timetable */
    DebriefSection *sec;
    int             nsec, worst; /* worst: debrief_worst, -1 none */
    int             part_from, part_to; /* the part run's stations (0 … nstations - 1: the whole line) */
    char            why[400];    /* what is missing when it returns -1 */
} RunDebrief;
/* Returns 0 with everything, -1 with d->why (nothing to free then but what
 * scores_run_debrief_free frees; call it either way). */
int  scores_run_debrief(struct Store *st, const struct RunRecord *r, RunDebrief *d);
void scores_run_debrief_free(RunDebrief *d);

#endif
