/* coach.h — what each habit of a run costs (issue 29), by re-simulation.
 *
 * A run is replayed through the engine by a controller that follows the driver: the notch the
 * driver had at each km (the stored trace's control), and, where the driver braked, the
 * driver's own speed profile (the least brake that keeps the train at or under the driver's
 * speed at the next point, and a stop brought to rest at the station), so that a replay whose
 * speed drifts from the run's still stops where the timetable says.  A habit is priced by
 * replaying the run once more with that one habit replaced by the plan's, in the sections
 * where it occurs:
 *
 *   coast_late     the driver coasts later than the plan: from the plan's coast point to the
 *                  driver's, the plan's control;
 *   coast_early    the driver coasts earlier (or where the plan does not): the plan's control
 *                  from the driver's coast point to the plan's (or to the driver's braking) —
 *                  unless the driver powers again after it in the section (power_again's);
 *   no_coast       the plan coasts in a section and the driver never does: the plan's control
 *                  from its coast point to the driver's braking (or the section's end);
 *   brake_late     the driver starts braking later than the plan: in those sections, braking
 *                  along curves at the plan's braking rate (habits.h), coasting where the
 *                  driver braked above them;
 *   cruise_high    a cruise share of the limit above the plan's by more than COACH_VT_MARGIN:
 *                  coasting above the plan's share;
 *   full_power     more of the distance in notch 6 than the plan (by COACH_SHARE_MARGIN):
 *                  wherever both the driver and the plan power, the plan's notch (not where
 *                  the train is more than COACH_SLOW_KMH under the plan's speed: a part notch
 *                  at a speed well under the plan's is not the plan's acceleration; not where
 *                  another habit gives the plan's control: a km is replaced by one habit);
 *   power_again    after coasting, powering again (a saw-tooth cruise): where the driver
 *                  coasts before the plan and powers again after it, the plan's control from the
 *                  driver's first coast to the plan's coast point; from there (or from the
 *                  later of the two coast points) to the section's end, coasting where the
 *                  plan coasts;
 *   overspeed      time over the limit: never above it;
 *   idling         rest beyond the dwell: at the stock's idle flow for that time (the engine's
 *                  own idle, no replay needed).
 *
 * A coast a zone brings in is not made where the train is more than COACH_SLOW_KMH under the
 * plan's speed there (it could come to rest on a grade the plan climbs faster): the driver's
 * control is kept.  A replay that does not reach the terminus prices nothing (NAN).
 *
 * A habit's price is the replay with the habit less the replay without it: litres (+ = the
 * habit costs fuel) and seconds (+ = the habit costs time, − = it saves time).  The run's gap
 * to the plan is its recorded fuel less the plan's; the prices need not add up to it (two
 * habits in one section interact, and what no habit names is left over): RunCoach's together_l
 * (every priced habit replaced at once) splits the two. */
#ifndef ED_COACH_H
#define ED_COACH_H

#include "debrief.h"
#include "habits.h"
#include "sim.h"

#define COACH_VT_MARGIN 0.02 /* cruise share over the plan's by more than this is a habit */
#define COACH_MOVED_KM  0.1  /* coast or brake points this far apart are different */
#define COACH_SLOW_KMH  10.0 /* a zone's coast or part notch is not made this far under the plan's speed */
#define COACH_COAST_MIN_KM 0.5 /* the plan's coast is one it holds this far (or to a brake, a section's end) */
#define COACH_FAST_KMH  1.0  /* a zone's plan traction is not used this far over the plan's speed */
#define COACH_SHARE_MARGIN 0.05 /* a share of the distance in notch 6 over the plan's by more */

typedef enum {
    HABIT_COAST_LATE,
    HABIT_COAST_EARLY,
    HABIT_NO_COAST,
    HABIT_BRAKE_LATE,
    HABIT_CRUISE_HIGH,
    HABIT_FULL_POWER,
    HABIT_POWER_AGAIN,
    HABIT_OVERSPEED,
    HABIT_IDLING,
    HABIT_COUNT
} HabitKind;

/* The habit's key ("coast_late", …; docs/formats.md) and its words ("coasting late"). */
const char *coach_habit_key(HabitKind k);
const char *coach_habit_words(HabitKind k);
/* The kind whose key is s, -1 when none. */
int coach_habit_parse(const char *s);

/* Where a replay departs from the driver's control. */
typedef enum {
    ZONE_PLAN,       /* the plan's control */
    ZONE_COAST,      /* coast where the driver powered */
    ZONE_HOLD,       /* keep the last traction notch before the zone (a later coast) */
    ZONE_BRAKE_RATE, /* brake along curves at the replay's brake_rate_ms2 */
    ZONE_PLAN_POWER, /* where both the driver and the plan power, the plan's notch */
    ZONE_PLAN_COAST, /* where the driver powers and the plan coasts, coast */
    ZONE_DRIVER,     /* the driver's control (a stretch another habit owns) */
} ZoneMode;
typedef struct CoachZone {
    double   from_km, to_km;
    ZoneMode mode;
} CoachZone;

/* A replay: the driver's drive drv[nd], the plan plan[np] (for ZONE_PLAN), zones, and the
 * whole-run changes (vt_cap: coast above this share of the limit, NAN none; cap_limit: never
 * over the limit; brake_rate_ms2 for ZONE_BRAKE_RATE). */
typedef struct CoachReplay {
    const DrivePt  *drv;
    int             nd;
    const DrivePt  *plan;
    int             np;
    const CoachZone *zones;
    int             nzones;
    double          vt_cap;
    int             cap_limit;
    double          brake_rate_ms2;
    int             plan_speed_cap; /* 1: in a ZONE_PLAN zone, coast where the train is over the
                                       plan's speed by COACH_FAST_KMH (the plan would not power) */
} CoachReplay;

/* Run the replay on sim (reset here); rows to row_fn (may be NULL).  Returns the status the
 * run ended in; the fuel and time are sim's. */
SimStatus coach_replay(Sim *sim, const CoachReplay *rp, SimRowFn row_fn, void *row_ctx);

typedef struct HabitPrice {
    int    present;   /* 1 when the run has the habit */
    double litres;    /* replay with the habit − without: fuel it costs, l (NAN: not priced) */
    double seconds;   /* time it costs (− = saves), s */
    int    sections;  /* sections where it occurs (0 for whole-run habits) */
} HabitPrice;

/* Everything coach says about one run. */
typedef struct RunCoach {
    RunHabits  h, plan_h;      /* the run's habits, the plan's measured the same way */
    DriverFit  fit;            /* the 004 model (fit_ok 0: nothing to fit) */
    int        fit_ok;
    double     fuel_l, time_s; /* as recorded */
    double     plan_fuel_l, plan_time_s;
    double     gap_l;          /* fuel_l − plan_fuel_l */
    double     replay_fuel_l, replay_time_s; /* the replay with every habit: how close it is */
    HabitPrice price[HABIT_COUNT];
    double     explained_l;    /* the prices added */
    double     together_l, together_s; /* the replay with every priced habit replaced at once, less
                                  the replay of the run (idling's price added); NAN when it did
                                  not finish.  gap_l − together_l is what no habit names */
    double     interaction_l;  /* together_l − explained_l: what the habits cost together beyond
                                  their prices one at a time (− = less) */
    int        worst;          /* the most costly habit (litres), -1 when none costs fuel */
} RunCoach;

/* Coach one run: its drive drv[nd] (fuel_l and time_s recorded) against the plan plan[np]
 * (plan_fuel_l) on sim's line and stock (sim reset and run here, several times).
 * stop_tol_m: debrief_sections's.  Returns 0, or -1 with why (no drive, no plan, out of memory). */
int coach_run(Sim *sim, const DrivePt *drv, int nd, double fuel_l, const DrivePt *plan, int np, double plan_fuel_l,
              RunCoach *out, char *why, size_t whyn);

/* ---- advice adherence (cab runs) ----
 * The cab's advisory shows a target band of ± COACH_BAND_KMH around the (re-)plan's speed at the
 * driver's km (ui/cab.h's CAB_BAND_KMH is this), and cues where the control it asks changes: coast
 * (traction gives way to coasting), brake (its first brake position while moving), power (coasting
 * gives way to traction while moving).  From the drive and the advice it was shown:
 *   in_band_share  share of the distance moving within the band (steps from or to rest aside);
 *   response_s     per cue kind, the mean time from the driver passing the cue's km to the
 *                  driver's own change of that kind (the first within COACH_CUE_BEFORE_KM
 *                  before the cue and COACH_CUE_AFTER_KM after it; − = before the cue), and
 *                  cues_missed: cues the driver made no such change for;
 *   litres_off_band the replay with every stretch out of the band (at least COACH_OFF_MIN_KM)
 *                  given the plan's control, less the replay of the run: what leaving the band
 *                  cost.
 * `plan` is what the advisory showed: a cab run's record keeps it (the band's middle as the speed,
 * the control asked as the notch, re-plans and all: scores/store.h STORE_ADVICE_FORMAT, read by
 * coach_store.c); for a run recorded without it, the plan the run was judged by. */
#define COACH_BAND_KMH      5.0
#define COACH_CUE_BEFORE_KM 0.5
#define COACH_CUE_AFTER_KM  2.0
#define COACH_OFF_MIN_KM    0.1
typedef enum { CUE_COAST, CUE_BRAKE, CUE_POWER, CUE_COUNT } CueKind;
typedef struct Adherence {
    double in_band_share;
    double response_s[CUE_COUNT]; /* NAN when no cue of that kind was answered */
    int    cues[CUE_COUNT], cues_missed[CUE_COUNT];
    double litres_off_band, seconds_off_band; /* NAN when the replay did not finish */
    double off_band_km;
} Adherence;
/* Adherence of the drive drv[nd] to the advice plan[np] on sim (reset and run here).  0, or -1
 * (a drive or plan of fewer than 2 points, out of memory). */
int coach_adherence(Sim *sim, const DrivePt *drv, int nd, const DrivePt *plan, int np, Adherence *out);

/* The one line the cab's debrief shows: "most costly habit: braking late, +1.4 l (−12 s)";
 * "" when no habit costs fuel. */
void coach_worst_text(const RunCoach *c, char *buf, size_t n);

#endif
