/* cmd_scores_desk.h — the trainer's desk, administration side, of `ecodrive scores`
 * (cmd_scores_desk.c): rescore, delete, rename-driver, import of several files, and a
 * run's past judgements for `show`.  Each sub_* takes argv[0] = the subcommand. */
#ifndef ED_CMD_SCORES_DESK_H
#define ED_CMD_SCORES_DESK_H

#include "../debrief.h"
#include "../setup.h"
#include "../status.h"
#include "scores_open.h" /* every sub_* opens the store with scores_open */

#include <cjson/cJSON.h>
#include <stdio.h>

struct Store;

EdStatus scores_sub_rescore(int argc, char **argv);
EdStatus scores_sub_delete(int argc, char **argv);
EdStatus scores_sub_rename_driver(int argc, char **argv);
EdStatus scores_sub_import(int argc, char **argv);


/* The past judgements of run id (full id): printed as text on fp, or (json not NULL)
 * added to it as "judgements": [...].  Returns 0, or -1 when they cannot be read (the
 * message printed). */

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
    char            why[400];    /* what is missing when it returns -1 */
} RunDebrief;
/* Returns 0 with everything, -1 with d->why (nothing to free then but what
 * scores_run_debrief_free frees; call it either way). */
int  scores_run_debrief(struct Store *st, const struct RunRecord *r, RunDebrief *d);
void scores_run_debrief_free(RunDebrief *d);

#endif
