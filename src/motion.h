/* motion.h — the train inside one engine step, between the two states the engine gives.
 *
 * The engine (sim.c) integrates a step of Δx with adaptive Heun sub-steps on v² and hands out
 * only the step's ends: head position, speed and time at its start and at its end.  Between
 * them this is the one reading of the motion that the log writer (runlog.c) samples and the
 * workbench's replay (wb_compare.c) reads back, so that a model run written as a log and
 * replayed compares at zero: the cubic in time x(t) through both ends with both end speeds
 * (Hermite).  When the step's time is the uniformly accelerated one, 2Δx/(v0 + v1) (one
 * sub-step, SPEC §2), the cubic is that parabola exactly; with sub-steps it follows the
 * step's true mean speed (its time) as well as its end speeds.  Units: m, m/s, s.
 */
#ifndef ED_MOTION_H
#define ED_MOTION_H

typedef struct MotionStep {
    double x0_m, v0_ms, t0_s; /* the step's start */
    double x1_m, v1_ms, t1_s; /* its end (t1_s > t0_s, x1_m >= x0_m) */
} MotionStep;

/* Position and speed at time t_s (clamped to the step): x within [x0, x1], v >= 0. */
void motion_at_time(const MotionStep *s, double t_s, double *x_m, double *v_ms);

/* Time and speed where the head is at x_m (clamped to [x0, x1]); returns the time, s. */
double motion_at_x(const MotionStep *s, double x_m, double *v_ms);

#endif
