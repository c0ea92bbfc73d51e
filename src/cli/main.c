/* ecodrive — an eco-driving trainer for diesel multiple units.  See README.md. */
#include "../outfmt.h"
#include "commands.h"
#include "json_error.h"
#include "uri_check.h"
#include "../setup.h"
#include "../../scores/plan_cache.h"
#include "../../scores/store.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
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

/* The exit code of what a command came to (docs/formats.md; README "Exit codes"). */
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
    fprintf(fp, "usage: ecodrive COMMAND [options]   (ecodrive COMMAND --help for each)\n"
                "       ecodrive --version\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(fp, "  %-10s %s\n", commands[i].name, commands[i].summary);
}

#ifndef ED_VERSION /* the Makefile passes the release and `git describe` */
#define ED_VERSION "unknown"
#endif
#ifndef ED_BUILD
#define ED_BUILD "unknown"
#endif

/* ecodrive --version: the version, how it was built, the model id (the plan cache's key: runs
 * judged by another model id are never compared) and where it looks for its data. */
static void version(void)
{
    char places[4 * 520];
    printf("ecodrive %s\n", ED_VERSION);
    printf("model id   %s\n", plan_cache_model_id());
    printf("built      %s\n", ED_BUILD);
    printf("data from  %s\n", setup_data_search(places, sizeof places));
    printf("stores     SQLite, PostgreSQL (libpq)\n");
}

int main(int argc, char **argv)
{
    /* a file-size limit (ulimit -f) must give write errors we handle, not kill the run */
    signal(SIGXFSZ, SIG_IGN);
    outfmt_start(ED_VERSION); /* the provenance comments' version, the command's started_utc */
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(argv[1], "--version") == 0 || strcmp(argv[1], "version") == 0) {
        version();
        return 0;
    }
    if (strcmp(argv[1], "--list-ids") == 0 && argc == 3 && (strcmp(argv[2], "lines") == 0 || strcmp(argv[2], "stock") == 0)) {
        char ids[256][64]; /* for the shell's completion: the line or stock ids found */
        int nid = setup_list_ids(argv[2], ids, 256);
        for (int i = 0; i < nid; i++)
            printf("%s\n", ids[i]);
        return 0;
    }
    if (strcmp(argv[1], "--list-commands") == 0) { /* for the shell's completion */
        for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
            printf("%s\n", commands[i].name);
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0) {
            json_error_start(argc - 1, argv + 1);
            /* scores: the URIs checked while it loads its line and stock (uri_check.h) */
            uri_check_start(argc - 1, argv + 1, commands[i].fn == cmd_scores);
            if (commands[i].fn != cmd_scores && !uri_check_ok())
                return json_error_finish(2);
            int rc = exit_code(commands[i].fn(argc - 1, argv + 1));
            return json_error_finish(uri_check_ok() ? rc : 2);
        }
    const char *names[sizeof commands / sizeof commands[0]];
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        names[i] = commands[i].name;
    const char *near = ed_did_you_mean(argv[1], names, (int)(sizeof names / sizeof names[0]));
    if (near)
        fprintf(stderr, "ecodrive: unknown command '%s' (did you mean '%s'? ecodrive --help lists them)\n", argv[1], near);
    else
        fprintf(stderr, "ecodrive: unknown command '%s' (ecodrive --help lists them)\n", argv[1]);
    return 2;
}
