/* cmd_scores_desk.h — the trainer's desk, administration side, of `ecodrive scores`
 * (cmd_scores_desk.c): rescore, delete, rename-driver, import of several files, and a
 * run's past judgements for `show`.  Each sub_* takes argv[0] = the subcommand. */
#ifndef ED_CMD_SCORES_DESK_H
#define ED_CMD_SCORES_DESK_H

#include "../debrief.h"
#include "../../scores/run_debrief.h"
#include "../setup.h"
#include "../status.h"
#include "scores_open.h" /* every sub_* opens the store with scores_open */

#include <cjson/cJSON.h>
#include <stdio.h>

struct Store;

/* scores rescore | delete | rename-driver | import | class (add | list | remove): argv[0] the
 * subcommand, its options and arguments after it. */
EdStatus scores_sub_desk(int argc, char **argv);


/* The past judgements of run id (full id): printed as text on fp, or (json not NULL)
 * added to it as "judgements": [...].  Returns 0, or -1 when they cannot be read (the
 * message printed). */

int scores_show_judgements(struct Store *st, const char *id, FILE *fp, cJSON *json);

/* scores_run_debrief, RunDebrief: scores/run_debrief.h (the store's room). */

#endif
