/* commands.h — the subcommands of `ecodrive`; one function each, argv[0] = the name.
 * Each returns what it came to (src/status.h: never ED_GO_ON); main.c makes it the exit code. */
#ifndef ED_COMMANDS_H
#define ED_COMMANDS_H

#include "../status.h"

EdStatus cmd_run(int argc, char **argv);
EdStatus cmd_batch(int argc, char **argv);    /* cmd_batch.c: many runs in one process, in parallel */
EdStatus cmd_frontier(int argc, char **argv); /* cmd_frontier.c: the optimizer's fuel against running time */
EdStatus cmd_optimize(int argc, char **argv); /* cmd_optimize.c: the fuel-minimal plan */
EdStatus cmd_drive(int argc, char **argv); /* cmd_drive.c: the terminal cab */
EdStatus cmd_plot(int argc, char **argv);  /* cmd_plot.c: the four results graphs to a file */
EdStatus cmd_scores(int argc, char **argv); /* cmd_scores.c: leaderboards, history, report, import */
EdStatus cmd_coach(int argc, char **argv);  /* cmd_coach.c: a driver's habits, their price and trend */

EdStatus cmd_compare(int argc, char **argv);  /* cmd_workbench.c: the model against a measured run */
EdStatus cmd_diagnose(int argc, char **argv); /* cmd_workbench.c: which effect is missing */
EdStatus cmd_calibrate(int argc, char **argv); /* cmd_workbench.c: the workbench loop over logs of one stock */
EdStatus cmd_fit(int argc, char **argv);      /* cmd_workbench.c: fit the missing effect */

EdStatus cmd_import(int argc, char **argv); /* cmd_import.c: a TTOBench track as a line directory */
EdStatus cmd_export(int argc, char **argv); /* cmd_import.c: a line or stock as TTOBench JSON */

#endif
