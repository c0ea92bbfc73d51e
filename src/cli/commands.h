/* commands.h — the subcommands of `ecodrive`; one function each, argv[0] = the name. */
#ifndef ED_COMMANDS_H
#define ED_COMMANDS_H

int cmd_run(int argc, char **argv);
int cmd_optimize(int argc, char **argv); /* cmd_optimize.c: the fuel-minimal plan */
int cmd_drive(int argc, char **argv); /* cmd_drive.c: the terminal cab */
int cmd_plot(int argc, char **argv);  /* cmd_plot.c: the four results graphs to a file */
int cmd_scores(int argc, char **argv); /* cmd_scores.c: leaderboards, history, report, import */

int cmd_compare(int argc, char **argv);  /* cmd_workbench.c: the model against a measured run */
int cmd_diagnose(int argc, char **argv); /* cmd_workbench.c: which effect is missing */
int cmd_fit(int argc, char **argv);      /* cmd_workbench.c: fit the missing effect */

#endif
