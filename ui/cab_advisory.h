/* cab_advisory.h — the cab's advisory (issue 30: `Cab` in parts with owners): the ghost of the
 * optimizer's plan, the re-plans from the train's state, the advice near stops and what it
 * showed.  A CabDas is changed by ui/cab_advisory.c alone; it reads the run (ui/cab_run.h)
 * and writes to its log only through cab_log.  No curses. */
#ifndef ED_CAB_ADVISORY_H
#define ED_CAB_ADVISORY_H

#include "cab_run.h"

#include "../scores/store.h"
#include "../src/optimize.h"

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

/* The advisory (issue 15, a DAS; issue 30: the Cab in parts with owners, this one changed only
 * by ui/cab_advisory.c): the ghost — the optimizer's fuel-minimal plan for the same line, stock
 * and options (issue 6) —, and when the driver has left it, a re-plan from the train's state
 * (optimize_replan) to the next stop, followed by the plan's points past it; `plan` stays the
 * plan the run is judged against. */
typedef struct CabDas {
    OptimizeReport plan;          /* its drive, one point per step; npts == 0 when there is no ghost */
    int        ghost_ok;          /* 1 when the plan was made and keeps the timetable */
    int        ghost_on;          /* shown (the g key toggles it: cab_ghost_toggle) */
    char       ghost_why[96];     /* no ghost: why, for the screen */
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
    /* the advisory near stops (cab_advise): the brake to the platform, hold, depart */
    CabAdvice  adv;
    RunAdvice  shown;           /* what the advisory showed along the run (cab_note_shown), recorded
                                   with it (store.h STORE_ADVICE_FORMAT; coach's adherence) */
    Sim        probe;           /* scratch engine: a brake position held to rest (sim_copy of the run's) */
    int        probe_ok;
    int        stop_engaged;    /* the stop the advisory brakes for (latched), -1 none */
} CabDas;

/* A fresh advisory for the run on rs, no ghost yet, the train at rest at x_m (a plan is from
 * there); what d held is not freed.  cab_das_free frees it and zeroes it. */
void cab_das_init(CabDas *d, const RunSetup *rs, double x_m);
void cab_das_free(CabDas *d);
/* The run starts elsewhere (cab_run_set_part): at rest at x_m, the plan is from there. */
void cab_das_start_at(CabDas *d, double x_m);
/* A saved run's part of the advisory (ui/cab_save.c, checked): its re-plans made and what it
 * showed (shown, len bytes of STORE_ADVICE_FORMAT records, taken; NULL when none). */
void cab_das_take_saved(CabDas *d, int replans, unsigned char *shown, size_t len);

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

/* Compute the ghost: optimize_plan for rs's line, stock and options (the ones the cab
 * was started with), whole line, default optimizer options.  Logs one line: the plan's
 * fuel and time, or why there is no ghost (the optimizer failed, or its plan cannot keep
 * the timetable); the cab then drives without one.  Returns 0 with a ghost, -1 without. */
int  cab_ghost_plan(CabDas *d, CabRun *r, const RunSetup *rs);

/* The ghost now (cab_clock_s, cab_km). Returns 0, or -1 when there is no ghost (shown or not). */
int  cab_ghost(const CabDas *d, const CabRun *r, CabGhost *g);

/* Show or hide the ghost (the g key): its new state, or -1 when there is none (ghost_why). */
int  cab_ghost_toggle(CabDas *d);

/* The plan the ghost follows now: the re-planned one (live) after a re-plan, else the plan. */
const OptimizeReport *cab_ghost_report(const CabDas *d);

/* Whether the driver has left the plan long enough for a re-plan (see CAB_REPLAN_*), updating
 * off_since_s; called once a frame.  held: the cab's clock is held (cab_held): no re-plan. */
int  cab_replan_due(CabDas *d, const CabRun *r, int held);

/* Re-plan from the train's state now (optimize_replan) and make it the ghost: its points to
 * the next stop, then the plan's from the first of its points after the re-plan's arrival
 * there.  Logs one line (the predicted arrival, the time it took).  Returns 0, or -1 (logged). */
int  cab_replan(CabDas *d, CabRun *r);

/* Between frames while driving: prepare, in a slice of at most CAB_PREPARE_S of wall time, the
 * re-plan of the segment after the next stop (optimize_replanner_prepare), so that the
 * re-plan at rest there only solves.  Returns 1 when nothing is left to prepare. */
#define CAB_PREPARE_S 0.003
int  cab_replan_prepare(CabDas *d, const CabRun *r);


/* The advisory now, into d->adv: near a scheduled stop the brake position (in the keys' steps)
 * that, held, brings the train to rest at the platform (a closed loop: asked again every frame
 * from the state, so a late or coarse setting is corrected); at rest there `hold` until the
 * departure; then the (re-)plan's control to leave; elsewhere the plan's control, rounded to one
 * the keys can set.  Called once a frame before drawing (ui_tick). */
void cab_advise(CabDas *d, const CabRun *r);
/* Record what the advisory shows now (d->adv: its kind, control and band's middle) at the
 * train's km, one record a distance step or when it changes (trace_codec_advice_note); the run's
 * record keeps it.  Called where the advisory is shown (after cab_advise). */
void cab_note_shown(CabDas *d, const CabRun *r);
/* The rest point (m past the stop's km, INFINITY when the train would run on past it) of brake
 * position p held from now; *alarm 1 when a step of it passes the harsh-braking alarm. */
double cab_rest_with(CabDas *d, const CabRun *r, double p, double stop_m, int *alarm);
/* The aim and the window of the advisory's stop (m from the stop's km): it brakes for AIM and
 * keeps a brake whose rest point lies in [SHORT, LONG]. */
#define CAB_STOP_AIM_M   (-3.0)
#define CAB_STOP_SHORT_M (-12.0)
#define CAB_STOP_LONG_M  4.0
/* The stop is braked with a position giving this share of the alarm's deceleration, started
 * this long (s) of driving early: a driver who reacts late still has a stronger one left. */
#define CAB_STOP_DECEL_SHARE 0.75
#define CAB_STOP_REACT_S     2.0

#endif
