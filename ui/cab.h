/* cab.h — the cab's model: a live run paced in real time × compression.
 *
 * This is the part of the cab that knows no screen (no curses here): it owns the
 * Sim, the control the driver has set, the pacing (simulated time owed), the rows
 * kept for the results graphs and the advice log.  The screen (ui.h, cab_draw.c)
 * reads a Cab and the key table (cab_keys.c) changes it.  The physics is the
 * engine's: the cab only calls sim_step / sim_wait / sim_preview.
 */
#ifndef ED_CAB_H
#define ED_CAB_H

#include "../scores/keep_run.h"
#include "../scores/store.h"
#include "../src/debrief.h"
#include "../src/optimize.h"
#include "../src/setup.h"
#include "../src/sim.h"

#define CAB_NCOMP     7     /* 1×, 2×, 4×, … 64× */
#define CAB_LOG       32    /* advice lines kept (as many shown as the window has rows for) */
#define CAB_MSG       160
#define CAB_BRAKE_RATE_MS2 0.45 /* rate of the "brake now" curve: under the −0.5 alarm */

typedef enum { CAB_DRIVING, CAB_RESULTS } CabPhase;
typedef enum { CAB_OV_NONE, CAB_OV_HELP, CAB_OV_QUIT } CabOverlay;

/* Why the clock is held (Cab.hold), besides the driver's pause and an overlay (help, quit). */
enum { CAB_HOLD_START = 1,  /* the start screen: until the first key */
       CAB_HOLD_SMALL = 2 }; /* the window is below UI_MIN_COLS × UI_MIN_ROWS */
#define CAB_STOP_SHOW_M 300.0
#define CAB_BANNER_S    10.0  /* an overspeed / harsh-braking banner stays this long (s) after its step */ /* the stop marker and metres-to-go countdown: the last 300 m */

typedef struct CabLogLine {
    char   text[CAB_MSG];
    int    severity;   /* 0 info, 1 good (ahead), 2 bad (advice) */
    double clock_s;    /* time of day when it happened */
} CabLogLine;

/* What the advisory asks now (cab_advise): a control the keys can set, and the target band. */
typedef enum {
    CAB_ADV_NONE = 0, /* no ghost, or the run is over */
    CAB_ADV_PLAN,     /* the plan's (or re-plan's) control where the train is */
    CAB_ADV_STOP,     /* brake to rest at the next stop: `notch` held brings it there (rest_m) */
    CAB_ADV_HOLD,     /* at rest at a stop before its departure: stay, leave at depart_clock_s */
    CAB_ADV_DEPART,   /* at rest, the departure time passed (or short of a stop): take power */
} CabAdviceKind;

typedef struct CabAdvice {
    CabAdviceKind kind;
    double notch;          /* the control to set: 1…6, 0 coast, a brake in the keys' steps of 0.5 */
    double lo_kmh, hi_kmh; /* the target band */
    double rest_m;         /* CAB_ADV_STOP: where `notch` held brings the train to rest, m past the stop's km */
    double depart_clock_s; /* CAB_ADV_HOLD: the departure time (time of day) */
    int    station;        /* the stop it is about (STOP, HOLD), -1 */
} CabAdvice;

/* The live advisory's state (issue 15, a DAS; issue 30: the Cab in parts with owners, this one
 * changed only by ui/cab_advisory.c): when the driver has left the plan, a re-plan from the
 * train's state (optimize_replan) to the next stop, followed by the plan's points past it, is the
 * ghost; the Cab's `plan` stays the plan the run is judged against. */
typedef struct CabDas {
    OptimizeReplanner *replanner; /* NULL: no re-plans (no ghost, or it could not be made) */
    OptimizeReport live;        /* the ghost after a re-plan; npts == 0: the plan itself */
    int        replans;         /* re-plans made */
    double     replan_t_s;      /* sim time of the last one (-INFINITY: none) */
    double     off_since_s;     /* sim time since when the driver is off the plan's band (NAN: on it) */
    double     replan_ms, replan_ms_max; /* wall time of the last and the slowest re-plan */
    double     replan_delay_s;  /* the delay the last accepted re-plan predicts at its stop (NAN: none) */
    int        replan_stop;     /* the stop it plans to, -1 */
    int        refused;         /* re-plans refused as outliers in a row (cab_replan) */
    double     refused_delay_s; /* the delay the last refused one predicted */
    double     rest_replan_x_m; /* where the train last was re-planned at rest (NAN: not yet) */
} CabDas;
/* A fresh advisory state, the train at rest at x_m (the plan is from there); frees what d held
 * (d zeroed first, or a CabDas of cab_das_init).  cab_das_free frees it and zeroes it. */
void cab_das_init(CabDas *d, double x_m);
void cab_das_free(CabDas *d);

typedef struct Cab {
    Sim        sim;
    const char *driver;     /* who drives (for the record), never NULL */
    const char *db_path;    /* score store, NULL = default */
    const char *trace_path; /* --trace FILE, NULL when none */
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
    char       status[CAB_MSG]; /* one-line feedback to the last key */
    CabPhase   phase;
    CabOverlay overlay;
    int        aborted;     /* run ended before the terminus */
    int        recorded;    /* result saved (store, or aborted trace) */
    int        graph;       /* results screen: graph shown (0…3), 4 = all */
    double     score;       /* NAN until scored */
    char       saved_path[512]; /* where an aborted / exported trace went */
    char       store_id[40];    /* id of the run in the score store, "" when not stored */
    KeptRun    kept;            /* the run's end (keep_run): stored, pending (kept.saved.pending) or
                                 * lost (kept.lost_json, the record to print); its record */
    /* the ghost (issue 6): the optimizer's fuel-minimal plan for the same line, stock, options */
    OptimizeReport plan;        /* its drive, one point per step; npts == 0 when there is no ghost */
    int        ghost_ok;        /* 1 when the plan was made and keeps the timetable */
    int        ghost_on;        /* shown (the g key toggles it) */
    char       ghost_why[96];   /* no ghost: why, for the screen */
    /* the debrief (issue 15): filled by cab_debrief when the run is over */
    ScoreParts parts;           /* the score broken down (valid when score is not NAN) */
    DrivePt   *plan_pts;        /* the plan's drive as points (debrief.h), NULL without a ghost */
    int        nplan_pts;
    DebriefSection *debrief;    /* one per section between timing points, against the plan */
    int        ndebrief;
    int        worst;           /* debrief index of the biggest fuel loss, -1 none */
    char       habit_text[160]; /* the run's most costly habit priced by re-simulation (src/coach.h,
                                   issue 29): "most costly habit: …", "" when none or not a whole run */
    int        res_scroll;      /* results screen: first timing point shown in the table */
    /* the live advisory (issue 15, a DAS; changed only by ui/cab_advisory.c) */
    CabDas     das;
    double     bc_bar, bp_bar;  /* the brake gauges (cab_brake_gauges): cylinder, pipe */
    double     gauge_t_s;       /* sim time they were last moved to (NAN: set them to the control's) */
    /* the advisory near stops (cab_advise): the brake to the platform, hold, depart */
    CabAdvice  adv;
    RunAdvice  shown;           /* what the advisory showed along the run (cab_note_shown), recorded
                                   with it (store.h STORE_ADVICE_FORMAT; coach's adherence) */
    Sim        probe;           /* scratch engine: a brake position held to rest (sim_copy of sim) */
    int        probe_ok;
    int        stop_engaged;    /* the stop the advisory brakes for (latched), -1 none */
    double     short_logged_x_m; /* where "STOPPED SHORT" was last said (once per place at rest) */
    /* practise a part (drive --from --to): the run starts at rest at part_from at its departure
     * and ends at rest at the stop part_to; 0 and nstations - 1 for the whole line */
    int        part_from, part_to;
    /* save and resume a long route (cab_save.c) */
    int        argc;            /* the drive's command line (argv[0] the command), kept in a save */
    char     **argv;
    char       resume_path[512]; /* the saved run this one continues, "" when none: a new save replaces
                                  * it, and it is removed once this run is recorded */
    char       save_path[512];  /* where this run was saved (and so not recorded), "" when not */
} Cab;

/* What the ghost says at the cab's clock and km, all read from the plan's points
 * through the optimizer's API (optimize_ghost_at, optimize_coast_from_km). */
typedef struct CabGhost {
    OptimizePoint at;       /* optimize_ghost_at(plan, cab clock − origin departure): km, speed, notch */
    double        ahead_m;  /* driver's km − ghost's km, metres (positive: the driver is ahead) */
    double        ahead_s;  /* the time the plan is at the driver's km − the clock, s (positive: ahead; 0
                               while the plan stands at that km) */
    double        here_notch; /* the plan's control over its step from the driver's km */
    double        coast_km;   /* optimize_coast_from_km(plan, driver's km): next "coast from km X", NAN if none */
    /* the advisory: the ghost (plan or re-plan) read at the driver's km */
    double        target_kmh; /* the plan's speed where the driver is (its first pass): the band's middle */
    int           next_st;    /* the next timing point / stop (cab_next_station), -1 past the last */
    double        eta_clock_s; /* predicted arrival there following the plan from here: the clock + the
                                * plan's time from the driver's km to the station's, NAN when none */
} CabGhost;

/* The advisory's target band (± around CabGhost.target_kmh) and when the cab re-plans: the
 * speed off that band, or the clock off the ghost by CAB_REPLAN_LAG_S, for CAB_REPLAN_HOLD_S
 * of driving, at most every CAB_REPLAN_EVERY_S, never in the stop's last CAB_STOP_SHOW_M.
 * A re-plan runs on a coarser speed grid than the plan (bench: ≤ 50 ms on valencia-cuenca). */
#define CAB_BAND_KMH        5.0
#define CAB_REPLAN_BAND_KMH 10.0
#define CAB_REPLAN_LAG_S    20.0
#define CAB_REPLAN_HOLD_S   5.0
#define CAB_REPLAN_EVERY_S  30.0
#define CAB_REPLAN_DV_KMH   2.0
/* A re-plan (on the move or at rest) aims this % of the time left early: the driver's reaction
 * and the brake's steps of 0.5 cost a few seconds a stop that a plan with no margin cannot
 * make up (the plan the run is judged against keeps margin 0). */
#define CAB_REPLAN_MARGIN_PCT 2.0

extern const int cab_compressions[CAB_NCOMP];

/* Start a drive on a loaded setup (rs must outlive the Cab). Returns 0, or -1 with err. */
int  cab_init(Cab *c, const RunSetup *rs, EdError *err);
void cab_free(Cab *c);

/* Drive only the part from station from to stop to (scheduled stops, from < to; before
 * cab_ghost_plan and the first step): the train at rest at from at its departure time.  The
 * run ends when it comes to rest at to, and is recorded as a part (keep_run with the part: its own
 * leaderboard group, its plan as the fuel reference).  Returns 0, or -1 for a bad part. */
int  cab_set_part(Cab *c, int from, int to);

/* 1 when the cab drives a part of the line, not all of it. */
int  cab_is_part(const Cab *c);

/* Compute the ghost: optimize_plan for rs's line, stock and options (the ones the cab
 * was started with), whole line, default optimizer options.  Logs one line: the plan's
 * fuel and time, or why there is no ghost (the optimizer failed, or its plan cannot keep
 * the timetable); the cab then drives without one.  Returns 0 with a ghost, -1 without. */
int  cab_ghost_plan(Cab *c, const RunSetup *rs);

/* The ghost now (cab_clock_s, cab_km). Returns 0, or -1 when there is no ghost (shown or not). */
int  cab_ghost(const Cab *c, CabGhost *g);

/* The plan the ghost follows now: the re-planned one (live) after a re-plan, else the plan. */
const OptimizeReport *cab_ghost_report(const Cab *c);

/* Whether the driver has left the plan long enough for a re-plan (see CAB_REPLAN_*), updating
 * off_since_s; called once a frame. */
int  cab_replan_due(Cab *c);

/* Re-plan from the train's state now (optimize_replan) and make it the ghost: its points to
 * the next stop, then the plan's from the first of its points after the re-plan's arrival
 * there.  Logs one line (the predicted arrival, the time it took).  Returns 0, or -1 (logged). */
int  cab_replan(Cab *c);

/* Between frames while driving: prepare, in a slice of at most CAB_PREPARE_S of wall time, the
 * re-plan of the segment after the next stop (optimize_replanner_prepare), so that the
 * re-plan at rest there only solves.  Returns 1 when nothing is left to prepare. */
#define CAB_PREPARE_S 0.003
int  cab_replan_prepare(Cab *c);

/* The brake gauges (issue 26, finding 12): an INDICATOR of what an air brake would show for the
 * brake position set, not part of the physics (the engine brakes with the position's effort at
 * once, stock.ini's brake table).  Brake position p of the stock's brake_max_position pmax: the
 * cylinder aims at CAB_BC_MAX_BAR × p / pmax, the brake pipe at CAB_BP_RELEASE_BAR down to
 * CAB_BP_FULL_BAR at pmax (full brake is shown as full service), each reached with a first-order
 * lag of CAB_BRAKE_TAU_S seconds of simulated time (so the same at every speed-up).  Called once
 * a frame: moves c->bc_bar and c->bp_bar on from gauge_t_s to the clock now. */
#define CAB_BC_MAX_BAR     3.8
#define CAB_BP_RELEASE_BAR 5.0
#define CAB_BP_FULL_BAR    3.5
#define CAB_BRAKE_TAU_S    2.0
void cab_brake_gauges(Cab *c);

/* The advisory now, into c->adv: near a scheduled stop the brake position (in the keys' steps)
 * that, held, brings the train to rest at the platform (a closed loop: asked again every frame
 * from the state, so a late or coarse setting is corrected); at rest there `hold` until the
 * departure; then the (re-)plan's control to leave; elsewhere the plan's control, rounded to one
 * the keys can set.  Called once a frame before drawing (ui_tick). */
void cab_advise(Cab *c);
/* Record what the advisory shows now (c->adv: its kind, control and band's middle) at the
 * train's km, one record a distance step or when it changes (trace_codec_advice_note); the run's
 * record keeps it.  Called where the advisory is shown (after cab_advise). */
void cab_note_shown(Cab *c);
/* The rest point (m past the stop's km, INFINITY when the train would run on past it) of brake
 * position p held from now; *alarm 1 when a step of it passes the harsh-braking alarm. */
double cab_rest_with(Cab *c, double p, double stop_m, int *alarm);
/* A control as the keys set it: notches whole, brakes in steps of 0.5 (cab_set_notch's rule). */
double cab_settable(const Cab *c, double notch);
/* The aim and the window of the advisory's stop (m from the stop's km): it brakes for AIM and
 * keeps a brake whose rest point lies in [SHORT, LONG]. */
#define CAB_STOP_AIM_M   (-3.0)
#define CAB_STOP_SHORT_M (-12.0)
#define CAB_STOP_LONG_M  4.0
/* The stop is braked with a position giving this share of the alarm's deceleration, started
 * this long (s) of driving early: a driver who reacts late still has a stronger one left. */
#define CAB_STOP_DECEL_SHARE 0.75
#define CAB_STOP_REACT_S     2.0

/* Pace the engine: real_dt_s of wall time passed. Owes real_dt × compression of
 * simulated time, serves it (sim_wait while dwelling or at rest, sim_step while a
 * whole step is owed, then sim_step_to as far as the rest of the time takes the train:
 * a part step, whose row is merged with the next while the control stays the same, so a
 * steady control keeps one row per grid step and a change starts a row where it was made).
 * Returns 1 when the model changed (redraw), 0 otherwise. */
int  cab_advance(Cab *c, double real_dt_s);

/* "Skip to the next event": run with the current control until the next limit
 * change, gradient change, station, the braking point of a lower limit or stop,
 * a new advice, a stop or the end. A dwell is served at once. Returns steps taken. */
int  cab_skip(Cab *c);

/* Set the control (clamped to −brake_max … 6; brake in steps of 0.5). */
void cab_set_notch(Cab *c, double notch);

/* Values for display: the engine's state now (the cab steps the engine to where the time
 * owed takes it every frame, a part of a step between grid points; never extrapolated). */
double cab_speed_kmh(const Cab *c);
double cab_km(const Cab *c);
double cab_clock_s(const Cab *c);   /* time of day, s after midnight */

/* 1 when no simulated time passes now: paused, an overlay up, or held (Cab.hold). */
int  cab_held(const Cab *c);

/* The stop countdown: 1 when the next station is a stop whose km lies within
 * CAB_STOP_SHOW_M ahead of the head (or behind it within the stop tolerance), with *to_go_m
 * the metres to its km (negative past it) and *station its index. */
int  cab_stop_ahead(const Cab *c, double *to_go_m, int *station);

/* Index of the next timing point / stop not yet reached, -1 past the terminus. */
int  cab_next_station(const Cab *c);

/* Highest speed the braking curve (CAB_BRAKE_RATE_MS2) allows here, km/h. */
double cab_brake_curve_kmh(const Cab *c);

/* 1 when a lower limit or a stop ahead asks for the brake now: the speed is above
 * the braking curve, the curve is below the limit here, and the brake is off. */
int  cab_brake_now(const Cab *c);

/* Whether the run is over (terminus reached or stopped by the driver). */
int  cab_over(const Cab *c);

/* Stop the run: the driver quit (aborted = 1) or it finished. Moves to results. */
void cab_end(Cab *c, int aborted);

/* Record the finished or aborted run in the score store (c->db_path, else the
 * store's default path).  When the store cannot be written the run is kept as a
 * pending file (kept.saved.pending; written into the store the next time it is opened),
 * and when even that fails its record is left in kept.lost_json for the caller to
 * print (keep_run_say); an aborted run not in the store is also kept as a trace in
 * cab_aborted_dir(). Writes --trace FILE too. Fills kept, store_id, saved_path,
 * status.  Idempotent. */
void cab_record(Cab *c);

/* Write every kept row as a trace CSV (docs/formats.md) to path. Returns 0 or -1 with err. */
int  cab_write_trace(const Cab *c, const char *path, EdError *err);

/* Where aborted runs go: $XDG_DATA_HOME/ecodrive, else ~/.local/share/ecodrive
 * (created). Returns buf, or NULL when no such directory can be made. */
const char *cab_aborted_dir(char *buf, size_t n);

/* The debrief of the run so far (ui/cab_debrief.c): the driver's rows against the ghost's
 * plan section by section (debrief_sections), the biggest loss.  Called by cab_record; again
 * replaces the last one.  Without memory or a plan the sections have no plan figures. */
void cab_debrief(Cab *c);
void cab_debrief_free(Cab *c);
/* ---- save and resume (cab_save.c) ----
 * A saved run is one file in cab_saved_dir(): a text header (format, the line's and the
 * stock's content hashes, the drive's command line, one argument a line), then the engine's
 * moving part (sim_save_state) and the cab's (control, pacing, rows, log), written whole or
 * not at all (src/outfile.c).  It is read back by the same build only. */

/* $XDG_DATA_HOME/ecodrive/saved (cab_aborted_dir's, then saved/; created). Returns buf or NULL. */
const char *cab_saved_dir(char *buf, size_t n);

/* Save the run now (resume_path when it continues one, else a new file) and mark it saved
 * (save_path): the caller quits without recording it.  Returns 0, or -1 with err. */
int  cab_save(Cab *c, EdError *err);

/* The newest saved run (by modification time) into path.  Returns 0, or -1 when none. */
int  cab_saved_newest(char *path, size_t n);

/* The command line a saved run was started with: *argv (argv[0] "drive", *argc in all) and
 * the hashes; free with cab_saved_args_free.  Returns 0, or -1 with err (FILE:LINE). */
typedef struct CabSavedArgs {
    int    argc;
    char **argv;
    char   line_hash[17], stock_hash[17];
} CabSavedArgs;
int  cab_saved_args(const char *path, CabSavedArgs *a, EdError *err);
void cab_saved_args_free(CabSavedArgs *a);

/* Continue the saved run at path in c (cab_init'ed from its command line and cab_set_part
 * done; before cab_ghost_plan): the line and stock must be the ones it was saved with.  Sets
 * resume_path.  Returns 0, or -1 with err (FILE:LINE; the cab is then to be freed). */
int  cab_resume(Cab *c, const char *path, EdError *err);

/* Append a line to the advice log (shown on the cab). */
void cab_log(Cab *c, int severity, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

#endif
