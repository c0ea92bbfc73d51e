/* ecodrive drive — the cab.  The loop is htop's: update the model when due, draw
 * only when something changed, read a key with a timeout.  Signals (SIGINT,
 * SIGTERM, SIGHUP) only set a flag; the loop then keeps the run as aborted,
 * restores the terminal and says where the run went. */
#include "commands.h"
#include "run_job.h"
#include "../report.h"
#include "../../scores/store.h"
#include "../../ui/cab_save.h"
#include "../../ui/ui.h"

#include <locale.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

static const char drive_help[] =
    "usage: ecodrive drive [--line L] [--stock S] [--from STATION] [--to STATION] [--driver NAME] [--db FILE]\n"
    "                      [options]\n"
    "\n"
    "Drives the line in the terminal cab (80x24 or larger): notch and brake keys,\n"
    "time compression 1-64x, skip to the next event, advices as they happen, a ghost\n"
    "of the optimizer's fuel-minimal plan (g), the results and Salvador Zuriaga 2016's four graphs at\n"
    "the end.  Press h in the cab for every key.\n"
    "\n"
    "  --from STATION        practise a part: start at rest at this scheduled stop at its\n"
    "                        departure time (a name, the start of one name, or an index)\n"
    "  --to STATION          ... and end at rest at this stop (default the terminus); a part\n"
    "                        is scored against its own plan and ranks only with the same part\n"
    "  --driver NAME         who drives (recorded with the run; default $USER)\n"
    "  --new-driver          NAME is a new driver although it looks like one in the store\n"
    "  --db FILE             score store, a file or postgresql://… (docs/store.md)\n"
    "  --trace FILE          write the trace CSV at the end (and with the e key)\n"
    "  --time N              start at N x real time: 1 2 4 8 16 32 64 (default 8)\n"
    "  --resume              go on with the run saved last (q then s in the cab saves one to\n"
    "                        $XDG_DATA_HOME/ecodrive/saved); it takes no other option but\n"
    "                        --db and --trace (a save never says where the run goes)\n";

static volatile sig_atomic_t g_signal, g_continued;

static void on_signal(int sig)
{
    g_signal = sig;
}

/* Back from Ctrl-Z (SIGTSTP: curses' own handler leaves the screen and stops): the time the
 * process stood still is not driven. */
static void on_continue(int sig)
{
    (void)sig;
    g_continued = 1;
}

/* A crash in the cab (SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL) leaves the terminal as it
 * found it: the saved terminal modes back (tcsetattr is async-signal-safe; endwin is not), the
 * alternate screen left and the cursor shown, then the signal's own action (a core, a
 * sanitizer's report). */
static struct termios g_tio0;
static int g_tio0_ok;
static struct sigaction g_crash_old[32];

static void on_crash(int sig)
{
    static const char reset[] = "\033[0m\033[?1049l\033[?25h\r\n";
    if (g_tio0_ok)
        tcsetattr(0, TCSANOW, &g_tio0);
    ssize_t w = write(1, reset, sizeof reset - 1);
    (void)w;
    sigaction(sig, &g_crash_old[sig], NULL);
    raise(sig);
}

static void crash_handlers(void)
{
    static const int sigs[] = {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL};
    g_tio0_ok = tcgetattr(0, &g_tio0) == 0;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_crash;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_NODEFER;
    for (size_t i = 0; i < sizeof sigs / sizeof *sigs; i++)
        sigaction(sigs[i], &sa, &g_crash_old[sigs[i]]);
}

static void restore_terminal(void)
{
    if (!isendwin())
        endwin();
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

typedef struct DriveArgs {
    const char *driver, *db, *trace, *from, *to;
    int         comp, resume, new_driver;
} DriveArgs;

static int drive_time(void *ctx, const char *arg)
{
    char *end;
    long v = strtol(arg, &end, 10);
    int ok = 0;
    for (int i = 0; i < CAB_NCOMP; i++)
        ok |= !*end && v == cab_compressions[i];
    if (!ok) {
        fprintf(stderr, "ecodrive drive: --time %s: expected 1, 2, 4, 8, 16, 32 or 64\n", arg);
        return -1;
    }
    ((DriveArgs *)ctx)->comp = (int)v;
    return 0;
}

static const SetupOpt drive_opts[] = {
    {"driver", 1, offsetof(DriveArgs, driver), NULL},
    {"new-driver", 0, offsetof(DriveArgs, new_driver), NULL},
    {"db", 1, offsetof(DriveArgs, db), NULL},
    {"trace", 1, offsetof(DriveArgs, trace), NULL},
    {"from", 1, offsetof(DriveArgs, from), NULL},
    {"to", 1, offsetof(DriveArgs, to), NULL},
    {"time", 1, 0, drive_time},
    {"resume", 0, offsetof(DriveArgs, resume), NULL},
};

/* Phase 1, --resume: the saved run's own command line parsed again into *a (a0 the defaults),
 * its --db and --trace this command's; *argc, *argv become the saved ones (in *saved), the
 * save's path in resume (n bytes).  ED_GO_ON, or how drive ends. */
static EdStatus resume_args(RunSetup *rs, DriveArgs *a, const DriveArgs *a0, int *argc, char ***argv,
                            CabSavedArgs *saved, char *resume, size_t n)
{
    EdError err;
    char dir[512];
    for (int i = 1; i < *argc; i++) { /* --db and --trace: where the run goes is this command's */
        const char *x = (*argv)[i];
        int with_value = !strcmp(x, "--db") || !strcmp(x, "--trace");
        if (with_value)
            i++;
        else if (strcmp(x, "--resume") && strncmp(x, "--db=", 5) && strncmp(x, "--trace=", 8)) {
            fprintf(stderr, "ecodrive drive: --resume takes no other option but --db and --trace (the saved "
                            "run's own are used)\n");
            return ED_BAD_USAGE;
        }
    }
    if (cab_saved_newest(resume, n) < 0) {
        fprintf(stderr, "ecodrive drive: no saved run in %s (q then s in the cab saves one)\n",
                cab_saved_dir(dir, sizeof dir) ? dir : "$XDG_DATA_HOME/ecodrive/saved");
        return ED_FAILED;
    }
    if (cab_saved_args(resume, saved, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    const char *db0 = a->db, *trace0 = a->trace;
    *a = *a0;
    EdStatus pr =
        setup_start(rs, "drive", drive_help, saved->argc, saved->argv, drive_opts, SETUP_NOPTS(drive_opts), a);
    if (pr != ED_GO_ON || a->resume) {
        fprintf(stderr, "%s: its command line is not one drive takes now\n", resume);
        return ED_FAILED;
    }
    *argc = saved->argc;
    *argv = saved->argv;
    a->db = db0;
    a->trace = trace0;
    return ED_GO_ON;
}

/* Phase 2, what can be refused before anything is loaded: a terminal that cannot show the cab,
 * a driver's name that cannot be stored.  ED_GO_ON, or how drive ends. */
static EdStatus refuse_early(const DriveArgs *a)
{
    const char *term = getenv("TERM");
    if (!term || !*term || strcmp(term, "dumb") == 0) {
        /* a terminal that cannot move the cursor draws the cab as a stream of garbage */
        fprintf(stderr, "ecodrive drive: TERM=%s cannot show the cab (it needs a terminal that moves the "
                        "cursor: set TERM, e.g. TERM=xterm-256color); `ecodrive run` drives headless\n",
                term && *term ? term : "(unset)");
        return ED_FAILED;
    }
    if (a->driver && *a->driver) { /* refused now, not after the drive: see text_name_normalize */
        char norm[STORE_DRIVER_MAX], why[128];
        if (text_name_normalize(a->driver, norm, sizeof norm, why, sizeof why) < 0) {
            fprintf(stderr, "ecodrive drive: --driver%s: %s (a name is UTF-8 text of at most %d bytes)\n",
                    a->driver == getenv("USER") ? " (from $USER)" : "", why, STORE_DRIVER_MAX - 1);
            return ED_BAD_USAGE;
        }
    }
    return ED_GO_ON;
}

/* Phase 3, the cab on rs's line and stock: the part from-to, the saved run resumed (resume, when
 * not ""), who drives and where the run goes (a), the time compression, the ghost's plan.
 * 0, or -1 (said on stderr; nothing to free). */
static int cab_start(Cab *cab, RunSetup *rs, const DriveArgs *a, int from, int to, int argc, char **argv,
                     const char *resume)
{
    EdError err;
    if (cab_init(cab, rs, &err) < 0) {
        setup_print_error(&err);
        return -1;
    }
    cab_set_part(cab, from, to); /* checked by setup_part */
    cab->argc = argc;
    cab->argv = argv;
    if (resume[0] && cab_resume(cab, resume, &err) < 0) {
        setup_print_error(&err);
        cab_free(cab);
        return -1;
    }
    cab->driver = a->driver && *a->driver ? a->driver : "anonymous";
    cab->db_path = a->db;
    cab->trace_path = a->trace;
    for (int i = 0; i < CAB_NCOMP; i++)
        if (cab_compressions[i] == a->comp)
            cab_set_compression(&cab->run, i);
    cab_ghost_plan(&cab->das, &cab->run, rs); /* without a plan the cab drives with no ghost (its log line says why) */
    return 0;
}

/* Phase 4, the terminal taken: our signal handlers (before initscr, so curses keeps them: it
 * installs its own only on SIG_DFL), the locale, the screen, flow control off.  The screen, or
 * NULL when stdin and stdout are not a terminal. */
static SCREEN *screen_start(Ui *ui)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    sa.sa_handler = on_continue;
    sa.sa_flags = SA_RESTART;
    sigaction(SIGCONT, &sa, NULL);
    crash_handlers();
    setlocale(LC_ALL, "");
    setlocale(LC_NUMERIC, "C"); /* the screen in the user's characters; every number written (trace, store, JSON) with a '.' */
    SCREEN *scr = isatty(0) && isatty(1) ? newterm(NULL, stdout, stdin) : NULL;
    if (!scr)
        return NULL;
    atexit(restore_terminal);
    ui_setup(ui);
    /* Ctrl-S / Ctrl-Q reach the cab as keys (pause, go on) instead of freezing the terminal's
     * output while the train runs on: flow control off in the cab's mode (endwin restores it) */
    struct termios tio;
    if (tcgetattr(0, &tio) == 0) {
        tio.c_iflag &= ~(tcflag_t)(IXON | IXOFF);
        tcsetattr(0, TCSANOW, &tio);
        def_prog_mode();
    }
    return scr;
}

/* Phase 5, the cab's first lines: the clock held until the first key, where and how it starts. */
static void greet(Cab *cab, const RunSetup *rs, int from, int to, const char *resume)
{
    cab_set_hold(&cab->run, CAB_HOLD_START, 1); /* the clock starts with the first key */
    if (cab_is_part(&cab->run))
        cab_log(&cab->run, 0, "practising %.40s - %.40s", rs->line.stations[from].name, rs->line.stations[to].name);
    if (resume[0])
        cab_log(&cab->run, 0, "resumed at km %.2f, %s (saved in %.60s)", cab_km(&cab->run),
                cab->run.sim.s.v_ms > 0 ? "moving" : "at rest", resume);
    else
        cab_log(&cab->run, 0, "ready at %.40s: notch up (a or Up) to start, h for help", rs->line.stations[from].name);
    cab_log(&cab->run, 0, "the clock starts with the first key");
}

/* Phase 6, the cab's loop (htop's three phases: the model when due, the screen when changed, a
 * key with a timeout) until q or a signal. */
static void drive_loop(Cab *cab, Ui *ui)
{
    UiTick tick;
    ui_tick_start(&tick, now_s());
    int quit = 0;
    while (!quit && !g_signal) {
        if (g_continued) {
            g_continued = 0;
            tick.last_s = now_s();
            tick.dirty = 1;
            if (cab->run.phase == CAB_DRIVING && !cab->run.paused) {
                cab_set_paused(&cab->run, 1);
                cab_say(&cab->screen, "paused while suspended (Space goes on)");
            }
        }
        ui_tick(&tick, ui, cab, now_s());
        /* a short timeout while the train runs (the speedometer moves), longer otherwise */
        timeout(cab->run.phase == CAB_DRIVING && !cab->run.paused ? 40 : 250);
        int k = getch();
        if (k == ERR)
            continue;
        int react = ui_dispatch(cab, k);
        if (react & UI_REDRAW)
            tick.dirty = 1;
        if (react & UI_QUIT)
            quit = 1;
    }
}

/* Phase 7, after the screen is given back: the signal, the summary, where a saved, aborted or
 * traced run is, and the run's outcome (keep_run_say). */
static void say_end(const Cab *cab, int sig, int aborted, const DriveArgs *a)
{
    const char *db = a->db, *trace = a->trace;
    if (sig)
        fprintf(stderr, "ecodrive drive: interrupted (signal %d)\n", sig);
    if (!cab->save_path[0]) /* a saved run is not over: no summary ("stopped short at km nan") */
        report_text_part(stdout, &cab->run.sim, cab->run.part_from, cab->run.part_to, "the cab", cab->out.score);
    if (cab->save_path[0])
        fprintf(stderr, "ecodrive drive: the run is saved at km %.2f in\n  %s\n`ecodrive drive --resume%s%s%s%s` goes on with it\n",
                cab->run.sim.s.x_m / 1000.0, cab->save_path, db ? " --db " : "", db ? db : "", trace ? " --trace " : "",
                trace ? trace : "");
    if (aborted)
        fprintf(stderr, "ecodrive drive: the run was aborted at km %.2f; %s\n", cab->run.sim.s.x_m / 1000.0,
                cab->out.saved_path[0] ? "kept as a trace:" : cab->screen.status);
    if (aborted && cab->out.saved_path[0])
        fprintf(stderr, "  kept as a trace: %s\n", cab->out.saved_path);
    else if (cab->out.saved_path[0])
        fprintf(stderr, "ecodrive drive: trace written to %s\n", cab->out.saved_path);
    keep_run_say(stderr, "ecodrive drive", &cab->out.kept);
}

/* The drive; a --resume's saved command line is kept in *saved (freed by the caller). */
static EdStatus drive(int argc, char **argv, CabSavedArgs *saved)
{
    RunSetup rs;
    const DriveArgs a0 = {getenv("USER"), NULL, NULL, NULL, NULL, 8, 0, 0};
    DriveArgs a = a0;
    EdStatus pr = setup_start(&rs, "drive", drive_help, argc, argv, drive_opts, SETUP_NOPTS(drive_opts), &a);
    if (pr != ED_GO_ON)
        return pr;
    char resume[600] = ""; /* --resume: the saved run's own command line, parsed again */
    if (a.resume && (pr = resume_args(&rs, &a, &a0, &argc, &argv, saved, resume, sizeof resume)) != ED_GO_ON)
        return pr;
    if ((pr = refuse_early(&a)) != ED_GO_ON)
        return pr;
    EdStatus rc = setup_load(&rs);
    if (rc != ED_GO_ON)
        return rc;
    /* before the cab starts: the clock warned about, a look-alike name refused */
    if (run_job_recorder_check("drive", a.driver && *a.driver ? a.driver : "anonymous", a.db, rs.line.dir,
                               a.new_driver) < 0) {
        setup_free(&rs);
        return ED_BAD_USAGE;
    }
    int from = 0, to = 0;
    if (setup_part(&rs.line, "drive", a.from, a.to, &from, &to) != ED_GO_ON) {
        setup_free(&rs);
        return ED_BAD_USAGE;
    }
    Cab cab;
    if (cab_start(&cab, &rs, &a, from, to, argc, argv, resume) < 0) {
        setup_free(&rs);
        return ED_FAILED;
    }
    Ui ui;
    SCREEN *scr = screen_start(&ui);
    if (!scr) {
        fprintf(stderr, "ecodrive drive: needs a terminal (try `ecodrive run` for a headless run)\n");
        cab_free(&cab);
        setup_free(&rs);
        return ED_FAILED;
    }
    greet(&cab, &rs, from, to, resume);
    drive_loop(&cab, &ui);
    int sig = g_signal;
    int aborted = cab.run.phase == CAB_DRIVING && !cab.save_path[0]; /* a saved run is recorded when it ends */
    if (aborted) {
        cab_end(&cab, 1);
        cab_record(&cab);
    }
    endwin();
    delscreen(scr);
    say_end(&cab, sig, aborted, &a);
    int lost = cab.out.kept.outcome == KEEP_LOST;
    cab_free(&cab);
    setup_free(&rs);
    return sig ? (EdStatus)(ED_SIGNALLED + sig) : lost ? ED_FAILED : ED_DONE;
}

EdStatus cmd_drive(int argc, char **argv)
{
    CabSavedArgs saved = {0};
    EdStatus rc = drive(argc, argv, &saved);
    cab_saved_args_free(&saved);
    return rc;
}
