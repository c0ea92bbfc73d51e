/* cab.h — the cab: a live run paced in real time × compression, in parts with owners (issue 30).
 *
 * A Cab is four parts, each a struct of its own declared in the header of the one file that
 * changes it, and a few fields its caller sets once:
 *   run      CabRun (cab_run.h, changed by cab_run.c): the engine, the control, the clock, rows, log;
 *   das      CabDas (cab_advisory.h, changed by cab_advisory.c): the ghost, re-plans, advice;
 *   screen   CabScreen (cab_screen.h, changed by cab_screen.c): status, overlay, graph, gauges;
 *   out      CabOutcome (here, changed by cab.c): the score, the record (keep_run), the debrief.
 * The include graph runs one way: cab.c → cab_advisory.c → cab_run.c, cab.c → cab_screen.c →
 * cab_run.c (tests/layout.sh).  The screen (ui.h, cab_draw.c, results_draw.c) reads a Cab and
 * the key table (ui_keys.c) changes it through these files' functions.  No curses here.
 */
#ifndef ED_CAB_H
#define ED_CAB_H

#include "cab_advisory.h"
#include "cab_run.h"
#include "cab_screen.h"

#include "../scores/keep_run.h"
#include "../src/debrief.h"
#include "../src/setup.h"

/* The run's outcome (changed only by ui/cab.c): scored and recorded when it is over (cab_record),
 * its debrief against the plan, where its trace went. */
typedef struct CabOutcome {
    int        recorded;        /* result saved (store, or aborted trace) */
    double     score;           /* NAN until scored */
    ScoreParts parts;           /* the score broken down (valid when score is not NAN) */
    char       saved_path[512]; /* where an aborted / exported trace went */
    char       store_id[40];    /* id of the run in the score store, "" when not stored */
    KeptRun    kept;            /* the run's end (keep_run): stored, pending (kept.saved.pending) or
                                 * lost (kept.lost_json, the record to print); its record */
    /* the debrief (issue 15): filled by cab_debrief when the run is over */
    DrivePt   *plan_pts;        /* the plan's drive as points (debrief.h), NULL without a ghost */
    int        nplan_pts;
    DebriefSection *debrief;    /* one per section between timing points, against the plan */
    int        ndebrief;
    int        worst;           /* debrief index of the biggest fuel loss, -1 none */
    char       habit_text[160]; /* the run's most costly habit priced by re-simulation (src/coach.h,
                                   issue 29): "most costly habit: …", "" when none or not a whole run */
} CabOutcome;

typedef struct Cab {
    CabRun     run;
    CabDas     das;
    CabScreen  screen;
    CabOutcome out;
    /* the drive's setup, set by its caller before the first frame */
    const char *driver;     /* who drives (for the record), never NULL */
    const char *db_path;    /* score store, NULL = default */
    const char *trace_path; /* --trace FILE, NULL when none */
    int        argc;        /* the drive's command line (argv[0] the command), kept in a save */
    char     **argv;
    /* save and resume a long route (changed only by cab_save.c) */
    char       resume_path[512]; /* the saved run this one continues, "" when none: a new save replaces
                                  * it, and it is removed once this run is recorded */
    char       save_path[512];  /* where this run was saved (and so not recorded), "" when not */
} Cab;

/* Start a drive on a loaded setup (rs must outlive the Cab). Returns 0, or -1 with err. */
int  cab_init(Cab *c, const RunSetup *rs, EdError *err);
void cab_free(Cab *c);

/* Drive only the part from station from to stop to (cab_run_set_part; before cab_ghost_plan
 * and the first step), the advisory's plan from there.  The run is recorded as a part
 * (keep_run with the part: its own leaderboard group, its plan as the fuel reference).
 * Returns 0, or -1 for a bad part. */
int  cab_set_part(Cab *c, int from, int to);

/* 1 when no simulated time passes now: paused, an overlay up, or held (CabRun.hold). */
int  cab_held(const Cab *c);

/* cab_run_advance, unless an overlay holds the clock. */
int  cab_advance(Cab *c, double real_dt_s);

/* cab_run_skip, its words on the status line. */
int  cab_skip(Cab *c);

/* Stop the run (cab_run_end): the driver quit (aborted = 1) or it finished; no overlay. */
void cab_end(Cab *c, int aborted);

/* Record the finished or aborted run in the score store (c->db_path, else the
 * store's default path).  When the store cannot be written the run is kept as a
 * pending file (kept.saved.pending; written into the store the next time it is opened),
 * and when even that fails its record is left in kept.lost_json for the caller to
 * print (keep_run_say); an aborted run not in the store is also kept as a trace in
 * cab_aborted_dir(). Writes --trace FILE too. Fills out (kept, store_id, saved_path),
 * the status line.  Idempotent. */
void cab_record(Cab *c);

/* Export the trace so far (the e key): to --trace FILE, else ./ecodrive-LINE-T.csv; the
 * status line says where, or why not.  Returns 0, or -1. */
int  cab_export(Cab *c);

/* Where aborted runs go: $XDG_DATA_HOME/ecodrive, else ~/.local/share/ecodrive
 * (created). Returns buf, or NULL when no such directory can be made. */
const char *cab_aborted_dir(char *buf, size_t n);

/* The debrief of the run so far: the driver's rows against the ghost's plan section by
 * section (debrief_sections), the biggest loss.  Called by cab_record; again replaces the
 * last one.  Without memory or a plan the sections have no plan figures. */
void cab_debrief(Cab *c);
void cab_debrief_free(Cab *c);

#endif
