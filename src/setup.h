/* setup.h — what every command that runs the model shares: finding and loading the
 * line and stock, the effect options, the distance step.  Used by run, drive,
 * compare, diagnose, fit, optimize and plot so they all read options the same way. */
#ifndef ED_SETUP_H
#define ED_SETUP_H

#include "line.h"
#include "status.h"
#include "sim.h"
#include "stock.h"

#include <stddef.h>
#include <stdio.h>

#define SETUP_MAX_EFFECT_ARGS 32

typedef struct RunSetup {
    const char *line_arg, *stock_arg;      /* as given (directory or id) */
    const char *effect_args[SETUP_MAX_EFFECT_ARGS];
    int         neffect_args;
    const char *no_effect_args[SETUP_MAX_EFFECT_ARGS];
    int         nno_effect_args;
    double      dx_km;
    int         nx;
    int         dx_given, nx_given; /* --dx / --nx were on the command line */
    Line        line;
    Stock       stock;
    SimOptions  opt;
} RunSetup;

/* Defaults: demo line, 592 stock, Δx 0.1 km. */
void setup_defaults(RunSetup *rs);

/* One option in a table (the style of ui/ui_keys.c: one row per option, walked by one loop).
 * With fn NULL, an option with a value stores it (a const char *) at offsetof field of the
 * context, one without sets the int there to 1; otherwise fn(ctx, arg) handles it (arg NULL
 * when it takes none) and returns 0, or -1 after printing why on stderr (the command exits 2). */
typedef struct SetupOpt {
    const char *name;
    int         has_arg;
    size_t      field;
    int (*fn)(void *ctx, const char *arg);
} SetupOpt;

/* Apply one table row to ctx with its value. Returns 0, or -1 after printing why. */
int setup_apply(const SetupOpt *o, void *ctx, const char *arg);

/* Handle a common option (--line, --stock, --dx, --nx, --effect, --no-effect) by its long
 * name; returns 1 when it was one (arg consumed), 0 when not, -1 on a bad value (message
 * printed, exit 2 expected). */
int setup_option(RunSetup *rs, const char *opt, const char *arg);

/* Parse argv for command cmd: the common options (into rs) and the command's own table
 * own[0..nown-1] (into ctx).  --help prints help then setup_help.  With positional not NULL,
 * exactly one positional argument is required and stored there.
 * Returns ED_GO_ON when parsed, ED_DONE after --help, ED_BAD_USAGE after printing a usage error. */
EdStatus setup_parse(RunSetup *rs, const char *cmd, const char *help, int argc, char **argv, const SetupOpt *own,
                int nown, void *ctx, const char **positional);

/* setup_parse with npos_min … npos_max positional arguments into pos (their count in *npos). */
EdStatus setup_parse_n(RunSetup *rs, const char *cmd, const char *help, int argc, char **argv, const SetupOpt *own,
                       int nown, void *ctx, const char **pos, int npos_min, int npos_max, int *npos);

/* The rows of one table and the context they write into; a row of a table not allowed
 * here is refused as "does not apply here" (a subcommand that takes fewer options). */
typedef struct SetupTable {
    const SetupOpt *opts;
    int             n;
    void           *ctx;
    int             allowed;
} SetupTable;

/* The one option parser: argv (argv[0] the command; cmd names it in messages, e.g.
 * "scores report") against the rows of tabs[0..ntab-1], each applied to its table's ctx
 * (setup_apply); --help prints help, then help2 when not NULL.  The positional arguments
 * go to pos[0..], between npos_min and npos_max of them (their count in *npos when not
 * NULL).  Returns ED_GO_ON when parsed, ED_DONE after --help, ED_BAD_USAGE after printing
 * why. */
EdStatus setup_parse_tables(const char *cmd, const char *help, const char *help2, int argc, char **argv,
                            const SetupTable *tabs, int ntab, const char **pos, int npos_min, int npos_max,
                            int *npos);

/* setup_defaults, then setup_parse without a positional argument: the start of a command.
 * Returns what setup_parse does. */
EdStatus setup_start(RunSetup *rs, const char *cmd, const char *help, int argc, char **argv, const SetupOpt *own,
                int nown, void *ctx);
#define SETUP_NOPTS(table) ((int)(sizeof(table) / sizeof((table)[0])))

/* The help text for the common options. */
extern const char setup_help[];

/* setup_parse with only the common options named in names (NULL-terminated: "stock", "dx", …),
 * its help listing those alone: a command that reads only some of them (import: no --line;
 * export: --line, --stock) neither lists nor takes the others. */
EdStatus setup_parse_some(RunSetup *rs, const char *cmd, const char *help, int argc, char **argv, const SetupOpt *own,
                          int nown, void *ctx, const char **positional, const char *const *names);

/* The lines of setup_help for the options in names (NULL-terminated), into buf (size n). */
const char *setup_help_of(const char *const *names, char *buf, size_t n);

/* The exit status every command shares, as its help says it when it has no words of its own. */
extern const char setup_exit_status[];

/* A command's help as every command prints it (one layout): help's usage, text and options, then
 * help2 (the options every command that runs the model takes; may be NULL) under a heading unless
 * help's text ends leading into them (":"), then help's "Exit status" paragraph (else
 * setup_exit_status), then an example of cmd ("run", "import ttobench") when help has none.
 * setup_parse_tables prints --help with it; `CMD --list-options` lists the options, one a line
 * ("--dx=" takes a value), for the shell's completion. */
void setup_print_help(FILE *fp, const char *cmd, const char *help, const char *help2);

/* Load line and stock, apply stock [effects] then --effect/--no-effect.
 * extra (may be NULL) is applied between the stock's and the command line's effects
 * (a log's wind or mass). Returns ED_GO_ON, or ED_FAILED after printing FILE:LINE, or
 * ED_BAD_USAGE (no such line or stock). */
EdStatus setup_load(RunSetup *rs);
/* setup_load without printing: the same returns, with err filled (for ED_BAD_USAGE a message
 * without FILE:LINE, err->file ""). */
EdStatus setup_load_err(RunSetup *rs, EdError *err);

/* The stock alone (no line) and rs->opt from it and the options, as setup_load makes them
 * (a line's wind aside); the same returns and messages. */
EdStatus setup_load_stock(RunSetup *rs);

void setup_free(RunSetup *rs);

/* Resolve an id ("valencia-cuenca") to its directory under kind ("lines", "stock") when arg is
 * not a directory itself: the first of ./kind/id, $ECODRIVE_DATA/kind/id, the source tree
 * when the program runs from its build tree (X/build/rel/ecodrive → X/kind/id), the share/ecodrive
 * beside the program's bin/ (…/bin/ecodrive → …/share/ecodrive/kind/id) and the data directory
 * `make install` fills ($(PREFIX)/share/ecodrive, /usr/local by default).  Returns arg, or buf. */
const char *setup_resolve(const char *arg, const char *kind, char *buf, size_t n);

/* The data directories searched for an id, in order, joined by ", " into out (size n). */
const char *setup_data_search(char *out, size_t n);

/* Whether dir is a KIND's directory ("lines": it has line.ini; "stock": unit.ini — present,
 * if perhaps unreadable: the loader says why). */
int setup_is_data_dir(const char *dir, const char *kind);

/* The ids of KIND ("lines", "stock") in the data directories setup_resolve searches, each once,
 * sorted, into ids (at most max).  Returns how many. */
int setup_list_ids(const char *kind, char ids[][64], int max);

/* Why arg is no KIND ("lines", "stock") into out (size n), one line: "line 'x' not found: not a
 * directory, nor lines/x in ., …; known lines: a b c (did you mean 'a'?)" (for a path,
 * "line 'd/x' not found: no such directory; known lines: …") — the places setup_resolve looked, the ids found there, the nearest when near enough.  Returns out. */
const char *setup_not_found(const char *arg, const char *kind, char *out, size_t n);

/* The first existing data file (want_dir 0) or directory (1) rel ("scores/policy.ini") in the
 * same places as setup_resolve, into buf; NULL when none. */
const char *setup_data_path(const char *rel, int want_dir, char *buf, size_t n);

struct DriverParams;
/* --driver-model M of command cmd into p (driver_parse, no extra options). Returns ED_GO_ON,
 * or ED_BAD_USAGE after printing why on stderr. */
EdStatus setup_driver_model(const char *cmd, const char *model, struct DriverParams *p);

/* Station arg on line l into *out: an index (0 … nstations-1), a name, or the start of exactly
 * one name (ASCII letters case-insensitive: "buñol", "BUÑ", "valencia s").  A whole name wins
 * over a prefix.  Returns 0, -1 when none matches, -2 when the prefix names several. */
int setup_find_station(const Line *l, const char *arg, int *out);

/* A part of the line named by --from and --to (NULL: the origin, the terminus) for command
 * cmd: both found (setup_find_station), both scheduled stops, from before to.  Fills *from_st
 * and *to_st and returns ED_GO_ON, or prints one line ("ecodrive CMD: …") and returns
 * ED_BAD_USAGE. */
EdStatus setup_part(const Line *l, const char *cmd, const char *from, const char *to, int *from_st, int *to_st);

/* Print an error as FILE:LINE: message on stderr. */
void setup_print_error(const EdError *err);

#endif
