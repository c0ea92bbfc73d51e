/* ecodrive — an eco-driving trainer for diesel multiple units.  See README.md. */
#include "commands.h"
#include "json_error.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>

typedef struct Command {
    const char *name;
    EdStatus (*fn)(int argc, char **argv);
    const char *summary;
} Command;

static const Command commands[] = {
    {"run", cmd_run, "headless run of a script or a virtual driver"},
    {"batch", cmd_batch, "many headless runs from a jobs file, in parallel"},
    {"frontier", cmd_frontier, "the optimizer's fuel at running-time allowances, with the virtual drivers"},
    {"optimize", cmd_optimize, "fuel-minimal driving plan that keeps the timetable"},
    {"drive", cmd_drive, "drive a line in the terminal cab"},
    {"plot", cmd_plot, "the four results graphs of a run to PNG, SVG or PDF"},
    {"scores", cmd_scores, "leaderboards, history, trainer report, import/export of scores"},
    {"coach", cmd_coach, "a driver's habits from their runs, what each costs, and their trend"},
    {"compare", cmd_compare, "replay a measured run through the model: where and how far it is off"},
    {"diagnose", cmd_diagnose, "rank the effects the model may be missing, from a measured run"},
    {"calibrate", cmd_calibrate, "diagnose, fit jointly, repeat to the noise floor over logs of one stock; write it"},
    {"fit", cmd_fit, "fit an effect's parameters to a measured run, error before and after"},
    {"import", cmd_import, "a real track (TTOBench JSON or railML 3) as a line directory"},
    {"export", cmd_export, "a line or the stock as TTOBench JSON"},
};

/* The exit code of what a command came to (SPEC §4; README "Exit codes"). */
static int exit_code(EdStatus s)
{
    switch (s) {
    case ED_GO_ON: /* a command that returns "go on" has finished what it did */
    case ED_DONE:
        return 0;
    case ED_FAILED:
        return 1;
    case ED_BAD_USAGE:
        return 2;
    case ED_NOT_STORED:
        return 3;
    case ED_SIGNALLED:
        break;
    }
    return s > ED_SIGNALLED && s < ED_SIGNALLED + 64 ? (int)s : 1;
}

static void usage(FILE *fp)
{
    fprintf(fp, "usage: ecodrive COMMAND [options]   (ecodrive COMMAND --help for each)\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(fp, "  %-10s %s\n", commands[i].name, commands[i].summary);
}

int main(int argc, char **argv)
{
    /* a file-size limit (ulimit -f) must give write errors we handle, not kill the run */
    signal(SIGXFSZ, SIG_IGN);
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0) {
            json_error_start(argc - 1, argv + 1);
            return json_error_finish(exit_code(commands[i].fn(argc - 1, argv + 1)));
        }
    fprintf(stderr, "ecodrive: unknown command '%s' (ecodrive --help lists them)\n", argv[1]);
    return 2;
}
