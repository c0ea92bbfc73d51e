/* sim.h — the distance-step engine (docs/physics.md, Salvador Zuriaga 2016 eq. 1–7).
 *
 * The route is cut into steps of Δx (default 0.1 km); at every step the
 * controller gives a notch (1…6 traction, 0 idle/coast, 0…−max_position brake),
 * the engine integrates the train over the step and raises the advices.  Inside
 * a step the motion is integrated with adaptive second-order (Heun) sub-steps on
 * v², so starts from rest and fast-changing forces stay accurate at Δx = 0.1 km;
 * the controls, advices and trace stay on the Δx grid.  Time per sub-step is
 * 2h/(v0+v1), finite when a = 0; a stop inside a step is resolved at the stop
 * point.  All state lives in Sim; nothing is global; a step allocates nothing.  Other rooms read a
 * Sim (through a const Sim * or the functions below) and change it only through them: the
 * step's tables and carried caches are the engine's own (sim_internal.h).
 */
#ifndef ED_SIM_H
#define ED_SIM_H

#include <stdio.h>

#include "effects.h"
#include "line.h"
#include "stock.h"

#define SIM_MAX_EVENTS 8192

typedef struct SimOptions {
    double    dx_km;            /* distance step (0.1) */
    int       nx;               /* mass points; 0 = length/Δx, at least 1 */
    EffectSet effects;          /* effects switched on (stock [effects] + --effect) */
    double    decel_alarm_ms2;  /* harsh-braking alarm, negative (−0.5) */
    double    min_dwell_s;      /* shortest stop at a station (30) */
    double    stop_tolerance_m; /* a stop within this of a station's km counts as at it (150) */
    double    late_tolerance_s; /* later than this at a timing point is "late" (0) */
    double    overspeed_tolerance_kmh; /* above the limit by more than this is overspeed (0) */
    int       has_weather;      /* override the line's [weather]: 1 = use wind_* below */
    double    wind_kmh, wind_from_deg;
} SimOptions;

typedef enum {
    SIM_MOVED = 0,  /* advanced to the next grid point */
    SIM_STOPPED,    /* came to rest inside the step (at a station or not) */
    SIM_NO_MOTION,  /* at rest and the control does not move the train */
    SIM_STALLED,    /* under power the train cannot climb: at rest on the grade */
    SIM_FINISHED,   /* the run is over: at rest at the terminus or past its end */
} SimStatus;

typedef enum {
    EV_OVERSPEED,   /* value: worst excess km/h; value2: excess integrated over distance km/h·km */
    EV_DECEL,       /* value: mean deceleration of the step, m/s² (negative) */
    EV_TIMING,      /* value: delay s (negative = ahead) at a timing point / stop arrival */
    EV_LATE,        /* value: delay s, above the tolerance */
    EV_STOP,        /* value: stop error m (positive = beyond the station's km) */
    EV_MISSED_STOP, /* value: speed km/h when passing a scheduled stop */
    EV_DEPART,      /* value: departure delay s at a stop */
    EV_STALL,       /* value: gradient ‰ under the head */
} SimEventKind;

typedef struct SimEvent {
    SimEventKind kind;
    int          station; /* index into line->stations, -1 when none */
    double       km, time_s;
    double       value, value2;
} SimEvent;

/* One row of Table 4 (Salvador Zuriaga 2016), laid out as the spreadsheet's row (docs/formats.md, trace.c): the state
 * when the head is at km (speed, time, fuel so far, the limits in force from km on) and the
 * step that starts there (notch, effort and resistance at km, acceleration from them, the
 * step's time, rpm, fuel flow and gear), so that a row satisfies eq. 1 by itself. */
typedef struct SimRow {
    double km, speed_kmh, limit_kmh, max_kmh, time_s;
    double notch, effort_kN, resistance_kN, accel_ms2, dt_s;
    double rpm, fuel_lph_engine, fuel_l;
    int    gear;
    int    station;      /* station at km or passed in the step, -1 */
    double diff_min;     /* delay at the last timing point, NAN before the first */
    int    advice;       /* raised in the step: bit 0 overspeed, bit 1 decel, bit 2 late */
    double excess_kmh;   /* worst speed over the limit in the step (> 0 with the overspeed bit) */
    double limit_change_kmh; /* the new line limit when one starts within the step, else NAN */
    double stop_min;     /* minutes stopped at km before the step (a stop's dwell), else NAN */
} SimRow;

typedef struct TimingResult {
    int    reached, stopped;
    double actual_s;     /* time of day of arrival (stop) or passing */
    double delay_s;      /* actual − scheduled (arrive for stops, depart for timing points) */
    double depart_s;     /* actual departure (stops), NAN otherwise */
    double stop_error_m; /* NAN unless stopped */
    double pass_v_ms;    /* speed when the head passed the station's km */
} TimingResult;

typedef struct RouteCell {
    float grade;       /* dimensionless rise per metre */
    float radius_m;    /* 0 straight */
    float heading_deg;
    float limit_kmh;   /* lowest line limit within the cell */
    float train_kmh;   /* lowest limit over a train length behind the cell's end, and the top speed */
    int   run_end;     /* first cell after this one with another train_kmh (ncells at the end) */
    int   limit_end;   /* first cell after this one with another limit_kmh (ncells at the end) */
    unsigned char tunnel;
} RouteCell;

/* The engine's own parts of a Model, a SimState and a Sim: the step's tables (traction and
 * fuel in the step's form, the grid's altitudes, the stations' positions), the caches it
 * carries from one step to the next (the last step's end, the harsh-braking window, the
 * limit run), and the row's source.  Their layout is in src/sim_internal.h, for the
 * engine's files alone; here only their size, so that a Sim stays a value (copied for
 * previews and the workbench's probes).  Nothing outside the engine reads or writes them. */
#define SIM_MODEL_PRIV_BYTES 896
#define SIM_STATE_PRIV_BYTES 192
#define SIM_ROW_PRIV_BYTES   96
typedef struct SimModelPriv { _Alignas(16) unsigned char opaque[SIM_MODEL_PRIV_BYTES]; } SimModelPriv;
typedef struct SimStatePriv { _Alignas(16) unsigned char opaque[SIM_STATE_PRIV_BYTES]; } SimStatePriv;
typedef struct SimRowPriv { _Alignas(16) unsigned char opaque[SIM_ROW_PRIV_BYTES]; } SimRowPriv;

/* The fixed part: built once per run. */
typedef struct Model {
    const Line  *line;
    const Stock *stock;
    SimOptions   opt;
    TrainParams  tp;
    double       dx_m, inv_dx, length_m, train_m;
    int          nx;
    double      *mass_offset_m;     /* nx distances of the mass points behind the head */
    double       m_eff_kg;          /* (mass + rotating) : C_mg·m */
    double       inv_m_eff;         /* 1 / m_eff_kg */
    double       v_top_ms;
    double       brake_max_N;
    double       accel_max_ms2, decel_max_ms2; /* the stock's [limits] (comfort), 0: none; limited: either */
    int          limited;
    const EffectInst *hooks[EFFECT_MAX]; /* active effects with a per-mass hook */
    int          nhooks;
    const EffectInst *effort_hooks[EFFECT_MAX]; /* … with an effort hook (at_effort) */
    int          neffort;
    const EffectInst *fuel_hooks[EFFECT_MAX]; /* … with a fuel hook (at_fuel) */
    int          nfuel;
    RouteCell   *cells;
    double      *alt_m;             /* altitude at each cell boundary (ncells + 1) */
    int          ncells, cells_per_step;
    double       cell_m, inv_cell_m;
    SimModelPriv priv;              /* the step's tables (sim_internal.h) */
} Model;

/* The moving part: copyable (for previews). */
typedef struct SimState {
    double x_m, v_ms, t_s;  /* head position, speed, seconds since departure */
    double fuel_l, energy_J;
    double notch;           /* control in force */
    int    at_rest;
    int    next_station;    /* first station not yet reached */
    double dwell_until_s;   /* > t_s while dwelling */
    int    dwell_station;
    int    finished;
    int    in_decel;
    int    overspeed_event;  /* index of the open overspeed event in Sim.events, -1 */
    double last_delay_s;
    int    has_delay;
    int    gear;            /* 1 or 2 (stock_gear_after: hysteresis) */
    double rest_s;          /* seconds at rest at x_m since the train last moved */
    int    os_section;      /* limit section (RouteCell.run_end) of the last overspeed event, -1 */
    int    stopped_at;      /* station the train stands at (its row starts there), -1 */
    int    pend_station, pend_advice; /* a station reached at the step's end: the next row's */
    SimStatePriv priv;      /* what the step carries to the next: caches, windows (sim_internal.h) */
} SimState;

typedef struct Sim {
    Model        m;
    SimState     s;
    SimRow       row;       /* the last step's row: read it through sim_row() */
    SimRowPriv   rowsrc;    /* what sim_row() fills the rest of the row from (sim_internal.h) */
    SimEvent    *events;
    int          nevents, events_dropped;
    int          counts[EV_STALL + 1];
    TimingResult *timing;   /* one per station */
    double       overspeed_kmh_km, max_overspeed_kmh;
    double       origin_depart_s;
    SimStatus    end_status;
    double       stall_km;
} Sim;

/* Defaults: Δx 0.1 km, nx auto, alarm −0.5 m/s², dwell 30 s, stop tolerance 150 m. */
void sim_options_default(SimOptions *o);

/* Enable the stock's [effects] in o (before any --effect). Returns 0 or -1 with why. */
int sim_options_stock_effects(SimOptions *o, const Stock *st, char *why, size_t n);

/* sim's effects without those that change nothing for its train (issue 27): an effect acting
 * only through the train's parameters (a setup hook and no other) whose setup leaves them bit
 * for bit as the stock, the weather and the effects before it made them — `mass` at the stock's
 * own mass_t, `davis` at its own coefficients, `traction` at share 1.  The options a run is
 * recorded and grouped by are made from this set, so such a run ranks with the runs without it. */
void sim_effects_without_neutral(const Sim *sim, EffectSet *out);

/* Build a simulation at the origin, at rest, at the origin's departure time.
 * Returns 0, or -1 with err (bad options, out of memory). Free with sim_free. */
int sim_init(Sim *sim, const Line *line, const Stock *stock, const SimOptions *opt, EdError *err);
void sim_free(Sim *sim);

/* Switch an initialised simulation to the effects fx (parameters included), keeping its
 * line, stock and route grid: the train parameters and per-mass hooks are rebuilt.  For
 * the workbench, which replays one log with many parameter sets.  Returns 0. */
int sim_set_effects(Sim *sim, const EffectSet *fx);

/* Put the simulation back at the origin (same model). */
void sim_reset(Sim *sim);

/* Put the train with its head at x_m, at v_ms, t_s seconds after the origin's departure:
 * a run from there (fuel and energy 0, no dwell, no open event).  Its gear follows the
 * speed (kept inside the shift hysteresis), it is at rest when v_ms <= 0, the stations up
 * to the stop tolerance ahead count as behind it (a train put within the tolerance of a
 * station is at it; their TimingResults are left as they are), the harsh-braking window
 * starts at x_m and every cache the step carries is dropped.  Events, counts and timing
 * are kept.  The row (sim_row) is the state's, as sim_end_row gives it. */
void sim_place_m(Sim *sim, double x_m, double v_ms, double t_s);
/* The same in km and km/h. */
void sim_place(Sim *sim, double km, double v_kmh, double t_s);

/* A run from station st (0 < st < nstations): at rest there at its scheduled departure,
 * the stations before it reached on time (stopped where they are stops).  st = 0: the
 * origin, as sim_init leaves it.  Returns 0, or -1 when st is not a station. */
int sim_place_at_station(Sim *sim, int st);

/* Drop the dwell the train was to serve at the stop it stands at (a log replay ignores
 * the timetable): the next step leaves at once, with no departure event. */
void sim_skip_dwell(Sim *sim);

/* The run ends here with status (a run driven step by step, as the cab's): end_status,
 * and stall_km the head's km. */
void sim_end(Sim *sim, SimStatus status);

/* The moving part of src (state, row, events, timing, totals) into dst, an initialised
 * simulation of the same line, stock and options; dst keeps its own model. */
void sim_copy(Sim *dst, const Sim *src);

/* The moving part of sim (as sim_copy copies it: state, row, events, timing, totals) written
 * to fp as bytes, for a run saved and resumed by the same build (issue 15): a signature line
 * with the layout's sizes, then the bytes.  Returns 0, or -1 (errno) when fp failed. */
int sim_save_state(const Sim *sim, FILE *fp);
/* Read what sim_save_state wrote into sim, initialised on the same line, stock and options.
 * Returns 0, or -1 with why (another layout, cut short, values out of range: then sim is to be
 * freed, not driven). */
int sim_load_state(Sim *sim, FILE *fp, char *why, size_t n);
/* A row read from a save (the cab's rows): every field finite (NaN where NaN means none) and
 * within what a run on sim's line can have, its station one of the line's.  0, or -1 with why. */
int sim_row_check(const Sim *sim, const SimRow *r, char *why, size_t n);

/* Advance one step with control `notch`: to the next grid point, or less when the
 * train stops. A pending dwell is served first. Appends events; the step's row is
 * sim_row(sim). */
SimStatus sim_step(Sim *sim, double notch);

/* As sim_step, but the step ends at x_stop_m when that comes before the next grid point
 * (a script row between grid points). */
SimStatus sim_step_to(Sim *sim, double notch, double x_stop_m);

/* The step's invariant (asserted after every step of sim_step_to, invariant.h): a step from
 * x0_m (m) at t0_s (s) ends no further back (x1_m >= x0_m: km monotone), at a real speed
 * (v1_ms finite and >= 0: v² >= 0) and at a finite time no earlier (t1_s >= t0_s).  1 when
 * it holds, 0 when it does not. */
int sim_step_sane(double x0_m, double t0_s, double x1_m, double v1_ms, double t1_s);

/* The row of the state now with no step after it (the last row of a trace: the terminus). */
const SimRow *sim_end_row(Sim *sim);

/* The last step's row (SimRow: Table 4's columns), derived on demand from the state
 * (most steps of a run without a trace need none of it).  Valid until the next step. */
const SimRow *sim_row(Sim *sim);

/* Time at rest (dwell, or waiting at a signal): idle fuel, the clock runs. */
void sim_wait(Sim *sim, double dt_s);

/* Seconds of dwell left at the current stop (0 when none). */
double sim_dwell_left_s(const Sim *sim);

/* What one step with `notch` would do, without changing sim: end speed (m/s),
 * end position (m), time (s), fuel for the whole unit (l), and whether it stops. */
typedef struct SimPreview { double v_ms, x_m, dt_s; SimStatus status; double fuel_l; } SimPreview;
void sim_preview(const Sim *sim, double notch, SimPreview *out);

/* Acceleration (m/s²) the train would have at its current state with notch. */
double sim_accel_now(const Sim *sim, double notch);

/* Forces at a state (for the workbench): effort (traction − brake) and resistance
 * (everything else, gradient included), N; returns the acceleration, m/s². */
double model_accel(const Model *m, double x_m, double v_ms, double notch, double *effort_N, double *resist_N);
/* Fuel flow of the whole unit (l/s) in gear (1, 2) under control notch (traction notches burn
 * their fuel.csv line, coasting and braking idle) at speed v_ms delivering power_W at the wheel:
 * fuel.csv, the fuel share and every effect's fuel hook (effects.h at_fuel). */
double model_fuel_lps(const Model *m, int gear, double notch, double v_ms, double power_W);

/* The brake law, its one home: the share (0 … 1) of the full brake (stock max_kN) the
 * brake commands at brake position `position` (the notch's magnitude when braking):
 * linear up to the stock's max_position, 1 beyond, 0 for position <= 0.  The step applies
 * share · max_kN under the train's brake cap (TrainParams.brake_cap_N, an effect's
 * adhesion limit); these figures are before that cap. */
double sim_brake_share(const Sim *sim, double position);
/* The commanded force, N: sim_brake_share · the full brake. */
double sim_brake_N(const Sim *sim, double position);
/* The inverse: the brake position commanding `share` of the full brake (0 for share <= 0;
 * beyond max_position above 1). */
double sim_brake_position(const Sim *sim, double share);

/* Altitude (m) of the route grid at x_m: exact at cell boundaries, linear inside. */
double model_altitude_m(const Model *m, double x_m);

/* The speed limit the train must keep at head position km: the lowest line limit
 * over the train's length, and the stock's top speed. */
double sim_max_kmh(const Sim *sim, double km);

/* The worst excess (km/h; > 0 is overspeed) of a head going from x0_m at v0_ms to x1_m at
 * v1_ms (v² linear in between) over the limit it must keep at every point on the way: the
 * lowest line limit over the train's length and the stock's top speed, a lower limit the
 * head enters inside the step or at its end (x1_m) included.  The one definition of
 * "over the limit" for the advices, the virtual drivers and the optimizer. */
double sim_step_excess_kmh(const Sim *sim, double x0_m, double v0_ms, double x1_m, double v1_ms);

/* Position of the next grid point after x (m). */
double sim_next_grid_m(const Sim *sim, double x_m);

/* Controller: one interface for scripts, virtual drivers, log replay, the optimizer's
 * plan and the cab.  decide() returns the notch for the step about to be taken. */
typedef struct Controller {
    const char *name;
    double (*decide)(void *self, const Sim *sim);
    void  *self;
    /* optional: where (m) the control next changes, ahead of the head; sim_run ends a step
     * there, so a change between grid points applies at its own km.  NULL: on the grid. */
    double (*next_change_m)(void *self, const Sim *sim);
} Controller;

/* Per-row callback for traces: return 0 to go on, -1 to stop (I/O error). */
typedef int (*SimRowFn)(void *ctx, const Sim *sim, const SimRow *row);

/* Run to the end with controller c; rows go to row_fn when not NULL.
 * Returns the final status: SIM_FINISHED, SIM_STALLED, or SIM_NO_MOTION (stopped short). */
SimStatus sim_run(Sim *sim, Controller *c, SimRowFn row_fn, void *row_ctx);

/* Name of an event kind ("overspeed", …) */
const char *sim_event_name(SimEventKind k);

#endif
