/* habits.h — a driver's habits measured from one run (issue 29), and the 004 driver model
 * fitted to it.
 *
 * A run is its drive points (src/debrief.h: the stored trace, km, time, speed and notch) and
 * its sections against the reference plan (debrief_sections).  Measured, per run:
 *
 *   vt_share      cruise speed as a share of the limit the train must keep (sim_max_kmh: the
 *                 lowest line limit over the train's length and the stock's top speed): the
 *                 median share at the points where traction gives way to coasting, moving,
 *                 the highest third of them (the others end early for a lower limit ahead);
 *   coast_below   the share where coasting gives way to traction again, moving (median);
 *   brake_rate    the braking rate, m/s²: in each braking phase (a brake position while
 *                 moving, at least HABITS_BRAKE_MIN_KM long) the median of its steps' rates
 *                 (v0² − v1²)/2Δx that slow by more than HABITS_BRAKE_MIN_MS2; the median of
 *                 the phases;
 *   coast / brake start against the plan, per section (m, + = later than the plan), and the
 *                 sections where the plan coasts and the driver never does;
 *   notch use     shares of the distance moving in notch 6, in notches 1–5, coasting, braking;
 *   over the limit  seconds with the speed above the limit the train must keep;
 *   idling beyond the dwell  seconds at rest beyond what the timetable asks (a stop's dwell up
 *                 to its departure, at least the engine's shortest dwell), and at rest anywhere
 *                 else but the terminus;
 *   arrival margin  scheduled arrival at the terminus − actual, s (+ = early).
 *
 * The driver model (src/driver.h, after 004): `coast` (Vt, coast-below c, braking rate D) or
 * `flatout` (D).  The virtual drivers aim their braking at DRIVER_BRAKE_AIM × D, so D is the
 * measured rate over that aim.  Each parameter carries its standard error (the spread of its
 * events over their count; a median's 1.2533 σ/√n), and the fitted model is replayed through
 * the engine on the run's line: rmse_kmh is the speed error of that replay against the run,
 * by distance, over the points where the run moves.  Nothing here reads the store. */
#ifndef ED_HABITS_H
#define ED_HABITS_H

#include "debrief.h"
#include "driver.h"
#include "sim.h"

#define HABITS_BRAKE_MIN_KM 0.2 /* a braking phase shorter than this gives no rate */
#define HABITS_BRAKE_MIN_MS2 0.1 /* a braking step slowing less than this is a brake held to keep
                                    a limit downhill: no braking rate */

typedef struct RunHabits {
    double vt_share, vt_se;             /* NAN when the run never coasts after traction */
    int    n_vt;
    double coast_below, coast_below_se; /* NAN when it never powers again while moving */
    int    n_cb;
    double brake_rate_ms2, brake_rate_se; /* as measured (not yet over the aim); NAN when none */
    int    n_brake;
    double coast_offset_m;   /* mean over the sections where both coast: driver − plan (+ late) */
    int    n_coast_sections; /* sections where both coast */
    int    n_no_coast;       /* sections where the plan coasts and the driver never does */
    double brake_offset_m;   /* mean over the sections where both brake: driver − plan (+ late) */
    int    n_brake_sections;
    double share_full, share_part, share_coast, share_brake; /* of the distance moving */
    double over_limit_s;
    double idle_extra_s;
    double arrival_margin_s; /* NAN when the run did not reach the terminus */
} RunHabits;

/* Habits of the drive drv[nd] on sim's line (sim initialised on the run's line and stock:
 * its limits and tolerances are read, it is not run), with its sections sec[nsec] against
 * the plan (debrief_sections; nsec 0: no plan figures).  Fills out; returns 0. */
int habits_measure(const Sim *sim, const DrivePt *drv, int nd, const DebriefSection *sec, int nsec, RunHabits *out);

/* The 004 driver model fitted to a run. */
typedef struct DriverFit {
    DriverParams p;               /* kind, f = Vt, c, decel_ms2 = D */
    double vt_se, c_se, d_se;     /* standard errors (NAN where not measured) */
    double rmse_kmh;              /* the fitted model's replay against the run, by distance */
    double time_error_s;          /* replay − run, at the end of the run */
    double fuel_l;                /* the replay's fuel */
} DriverFit;

/* Fit the model to drv[nd] from its habits h (habits_measure), and replay it on sim (reset
 * and run here; flatout and coast both tried when the run's habits allow either, the lower
 * RMSE kept).  Returns 0, or -1 when the run gives nothing to fit (no braking and no coasting). */
int habits_fit_driver(Sim *sim, const RunHabits *h, const DrivePt *drv, int nd, DriverFit *out);

/* A measured log's samples (mlog.h: time, km, speed, notch; fuel when the log has it, else NAN)
 * as drive points, for fitting the driver model to a measured run (004's method, the
 * workbench's `coach --log`).  *out malloc'd; returns the count, or -1 (out of memory). */
struct Mlog;
int habits_points_from_log(const struct Mlog *lg, DrivePt **out);

/* The median of v[n] (sorted here), and the values' standard deviation (over n − 1; NAN when
 * n < 2) into *sd; NAN for both when n is 0. */
double habits_median_sd(double *v, int n, double *sd);

/* The speed RMSE (km/h) of a simulated drive sim_pts[ns] against drv[nd], by distance, over
 * the points of drv that move; NAN when none. */
double habits_rmse_kmh(const DrivePt *drv, int nd, const DrivePt *sim_pts, int ns);

#endif
