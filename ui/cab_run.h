/* cab_run.h — the cab's run (issue 30: `Cab` in parts with owners): the engine, the control
 * the driver has set, the clock paced in real time × compression, the rows kept for the
 * results graphs and the advice log.  A CabRun is changed by ui/cab_run.c alone (a saved
 * run's part is read by ui/cab_save.c and taken by cab_run_take_saved); every other file reads it
 * through a const pointer or the accessors below.  No curses here; the physics is the
 * engine's: the run only calls sim_step / sim_wait / sim_preview, the same controller
 * interface a script, a virtual driver, a replay and the optimizer drive.
 */
#ifndef ED_CAB_RUN_H
#define ED_CAB_RUN_H

#include "../src/setup.h"
#include "../src/sim.h"

#include <stdio.h>

#define CAB_NCOMP     7     /* 1×, 2×, 4×, … 64× */
#define CAB_LOG       32    /* advice lines kept (as many shown as the window has rows for) */
#define CAB_MSG       160
#define CAB_BRAKE_RATE_MS2 0.45 /* rate of the "brake now" curve: under the −0.5 alarm */

typedef enum { CAB_DRIVING, CAB_RESULTS } CabPhase;

/* Why the clock is held (CabRun.hold), besides the driver's pause and an overlay (help, quit). */
enum { CAB_HOLD_START = 1,  /* the start screen: until the first key */
       CAB_HOLD_SMALL = 2 }; /* the window is below UI_MIN_COLS × UI_MIN_ROWS */
#define CAB_STOP_SHOW_M 300.0 /* the stop marker and metres-to-go countdown: the last 300 m */
#define CAB_BANNER_S    10.0  /* an overspeed / harsh-braking banner stays this long (s) after its step */

typedef struct CabLogLine {
    char   text[CAB_MSG];
    int    severity;   /* 0 info, 1 good (ahead), 2 bad (advice) */
    double clock_s;    /* time of day when it happened */
} CabLogLine;

typedef struct CabRun {
    Sim        sim;
    double     notch;       /* control set by the driver: 1…6, 0, 0…−max (steps of 0.5) */
    int        comp_idx;    /* index into cab_compressions */
    int        paused;
    int        hold;        /* the clock is held (CAB_HOLD_* bits): no time passes while set */
    double     late_grace_s; /* "LATE" only beyond this: the score policy's late tolerance */
    double     owed_s;      /* simulated seconds owed to the clock (signed: a part step may overdraw it) */
    SimPreview pv;          /* the next step with `notch` (engine preview), valid if pv_ok */
    int        pv_ok;
    SimRow    *rows;        /* every step's row, the first at km 0 */
    int        nrows, caprows;
    int        rows_dropped;
    int        row_open;    /* the last row's step ended between grid points, the train moving */
    int        seen_events; /* sim->events already turned into log lines */
    CabLogLine log[CAB_LOG];
    int        nlog;
    int        log_event[CAB_LOG]; /* 1 + the engine event a log line tells (its figure follows the
                                    * event's as it grows: an overspeed's worst), 0 none */
    CabPhase   phase;
    int        aborted;     /* run ended before the terminus */
    /* practise a part (drive --from --to): the run starts at rest at part_from at its departure
     * and ends at rest at the stop part_to; 0 and nstations - 1 for the whole line */
    int        part_from, part_to;
    double     short_logged_x_m; /* where "STOPPED SHORT" was last said (once per place at rest) */
} CabRun;

extern const int cab_compressions[CAB_NCOMP];

/* Start a run on a loaded setup (rs must outlive it): at rest at the origin, 8×, the score
 * policy's late tolerance.  Returns 0, or -1 with err.  cab_run_free frees it. */
int  cab_run_init(CabRun *r, const RunSetup *rs, EdError *err);
void cab_run_free(CabRun *r);

/* Drive only the part from station from to stop to (scheduled stops, from < to; before the
 * first step): the train at rest at from at its departure time.  The run ends when it comes to
 * rest at to.  Returns 0, or -1 for a bad part. */
int  cab_run_set_part(CabRun *r, int from, int to);

/* 1 when the run drives a part of the line, not all of it. */
int  cab_is_part(const CabRun *r);

/* Append a line to the advice log (shown on the cab). */
void cab_log(CabRun *r, int severity, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Pace the engine: real_dt_s of wall time passed (nothing while the run is over, paused or
 * held).  Owes real_dt × compression of simulated time, serves it (sim_wait while dwelling or
 * at rest, sim_step while a whole step is owed, then sim_step_to as far as the rest of the time
 * takes the train: a part step, whose row is merged with the next while the control stays the
 * same, so a steady control keeps one row per grid step and a change starts a row where it was
 * made).  Returns 1 when the model changed (redraw), 0 otherwise. */
int  cab_run_advance(CabRun *r, double real_dt_s);

/* "Skip to the next event": run with the current control until the next limit change,
 * gradient change, station, the braking point of a lower limit or stop, a new advice, a stop
 * or the end (pausing before a stop or a braking point).  A dwell is served at once.  Says
 * what it did into say (nothing when the run is over).  Returns steps taken. */
int  cab_run_skip(CabRun *r, char *say, size_t n);

/* The driver's controls: the notch (clamped to −brake_max … 6; brake in steps of 0.5), the
 * pause, a hold of the clock (CAB_HOLD_* bits on or off), the speed-up (an index into
 * cab_compressions, clamped). */
void cab_set_notch(CabRun *r, double notch);
void cab_set_paused(CabRun *r, int paused);
void cab_set_hold(CabRun *r, int bits, int on);
void cab_set_compression(CabRun *r, int comp_idx);

/* A control as the keys set it: notches whole, brakes in steps of 0.5 (cab_set_notch's rule). */
double cab_settable(const CabRun *r, double notch);

/* Values for display: the engine's state now (the run steps the engine to where the time
 * owed takes it every frame, a part of a step between grid points; never extrapolated). */
double cab_speed_kmh(const CabRun *r);
double cab_km(const CabRun *r);
double cab_clock_s(const CabRun *r);   /* time of day, s after midnight */

/* 1 when the run's clock is held: paused or held (CabRun.hold); the Cab's cab_held adds the
 * screen's overlays. */
int  cab_run_held(const CabRun *r);

/* The stop countdown: 1 when the next station is a stop whose km lies within
 * CAB_STOP_SHOW_M ahead of the head (or behind it within the stop tolerance), with *to_go_m
 * the metres to its km (negative past it) and *station its index. */
int  cab_stop_ahead(const CabRun *r, double *to_go_m, int *station);

/* Index of the next timing point / stop not yet reached, -1 past the terminus. */
int  cab_next_station(const CabRun *r);

/* Highest speed the braking curve (CAB_BRAKE_RATE_MS2) allows here, km/h. */
double cab_brake_curve_kmh(const CabRun *r);

/* 1 when a lower limit or a stop ahead asks for the brake now: the speed is above
 * the braking curve, the curve is below the limit here, and the brake is off. */
int  cab_brake_now(const CabRun *r);

/* Whether the run is over (terminus reached or stopped by the driver). */
int  cab_over(const CabRun *r);

/* Stop the run: the driver quit (aborted = 1) or it finished: its last row, the phase
 * CAB_RESULTS, the engine's end status.  Idempotent. */
void cab_run_end(CabRun *r, int aborted);

/* A saved run (ui/cab_save.c): the fields of a CabRun a save holds, in the save's order (X(f)
 * for each), then its rows and log lines. */
#define CAB_RUN_SAVED(X) \
    X(notch) X(owed_s) X(comp_idx) X(row_open) X(seen_events) X(rows_dropped) X(nrows) X(nlog) X(part_from) X(part_to)
/* The engine's state of a saved run (sim_load_state) into r.  Returns 0, or -1 with why. */
int  cab_run_load_state(CabRun *r, FILE *fp, char *why, size_t n);
/* Take a saved run's part, read and checked by cab_save.c: its CAB_RUN_SAVED fields, its
 * saved->nrows rows (saved->rows) and its log lines.  Returns 0, or -1 (out of memory, r
 * unchanged). */
int  cab_run_take_saved(CabRun *r, const CabRun *saved);

/* Write every kept row as a trace CSV (docs/formats.md) to path. Returns 0 or -1 with err. */
int  cab_write_trace(const CabRun *r, const char *path, EdError *err);

#endif
