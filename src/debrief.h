/* debrief.h — a drive against the plan, section by section (issue 15, finding 8).
 *
 * Two drives of the same line as points (DrivePt): the driver's (the cab's rows, or a stored
 * trace with its fuel estimated, scores/report.h) and the reference plan's (the optimizer's
 * per-step points).  A section runs from one timing point to the next.  Both drives are cut
 * by the same rule: the boundary at timing point k is the last point at or before its km
 * (half a metre of rounding) and, after it, the points at rest within the stop tolerance past
 * it (a train that stopped a few metres on, and its dwell); so a section's time and fuel run
 * from leaving the previous point to leaving this one (a stop's braking and its dwell count
 * in the section that ends there, as in scores/report.h).  In each section: time and fuel of
 * both, and where each first starts coasting (traction → notch 0) and braking (a brake
 * position while moving), so the biggest loss can be named in words:
 *
 *     +1.2 l between Cheste and Buñol, coasting started 2.1 km late
 *
 * Nothing here draws or prints; the cab's results screen and `scores show RUN` use it. */
#ifndef ED_DEBRIEF_H
#define ED_DEBRIEF_H

#include "line.h"
#include "optimize.h"
#include "sim.h"

#include <stddef.h>

/* A point of a drive: the head's km, seconds since the origin's departure, speed, the control
 * over the step from this point to the next (SimRow's convention: 1…6 notch, 0 coast,
 * negative brake), fuel burnt so far (whole unit, l). */
typedef struct DrivePt {
    double km, time_s, speed_kmh, notch, fuel_l;
} DrivePt;

/* One section, from timing point `from` to `to` (= from + 1, rows of stations.csv). */
typedef struct DebriefSection {
    int    from, to;
    double km_from, km_to;
    int    covered;                 /* 1 when the drive got to the section's end */
    double time_s, plan_time_s;     /* NAN when not covered / no plan */
    double fuel_l, plan_fuel_l;     /* likewise */
    double coast_km, plan_coast_km; /* first traction → coast in the section, NAN when none */
    double brake_km, plan_brake_km; /* first brake applied while moving, NAN when none */
} DebriefSection;

/* The sections of line l (l->nstations − 1 of them, into out) for the driver's drive drv[nd]
 * against the plan plan[np] (np may be 0: plan figures NAN).  stop_tol_m: how far past a
 * timing point a train at rest still counts as standing there (SimOptions.stop_tolerance_m).
 * Returns the number of sections written (0 when the line has one station). */
int debrief_sections(const Line *l, double stop_tol_m, const DrivePt *drv, int nd, const DrivePt *plan, int np,
                     DebriefSection *out);
/* The same for a drive of the part from station from to station to (drive --from --to): still
 * one section per pair of neighbours in out, but only those of the part are compared (to the
 * end of each drive at to); the others are not covered, their figures NAN. */
int debrief_sections_part(const Line *l, int from, int to, double stop_tol_m, const DrivePt *drv, int nd,
                          const DrivePt *plan, int np, DebriefSection *out);

/* The section with the largest fuel loss against the plan (more than 0.005 l), -1 when none
 * (no plan, nothing covered, or never above the plan). */
int debrief_worst(const DebriefSection *s, int n);

/* What the driver did differently in section s, as a phrase: "coasting started 2.1 km late",
 * "no coasting (the plan coasts from km 33.1)", "braking started 0.8 km early", "38 s faster
 * than the plan"; "" when nothing stands out (or no plan).  brief: the short form for a table
 * column ("no coast (plan km 33.1)", "coast 2.1 km late", "brake 0.8 km early", "38 s faster");
 * brief 2: narrower still, at most 18 columns ("no coast (km 33.1)", the rest as brief 1). */
void debrief_why(const DebriefSection *s, int brief, char *buf, size_t n);

/* The loss in words: "+1.2 l between Cheste and Buñol, coasting started 2.1 km late"
 * (station names from l, UTF-8).  For s NULL: "no section used more fuel than the plan". */
void debrief_loss_text(const Line *l, const DebriefSection *s, char *buf, size_t n);

/* Points from SimRows (the cab's rows, a run's rows).  *out malloc'd (free it); returns the
 * count, or -1 when out of memory. */
int debrief_from_rows(const SimRow *rows, int n, DrivePt **out);

/* Points from the optimizer's plan (its notch is the control of the step ending at a point:
 * moved to the point the step starts from).  *out malloc'd; returns the count, or -1. */
int debrief_from_plan(const OptimizeReport *rep, DrivePt **out);

#endif
