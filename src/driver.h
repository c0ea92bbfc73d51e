/* driver.h — virtual drivers, controllers that drive by rule.
 *
 *   flatout  full notch up to the limit, holds it (the highest notch that stays
 *            under it), brakes at a fixed rate `decel_ms2` for limits and stops.
 *   coast    after Powell & Palacin 2015 (Metro Tyne & Wear): full power up to Vt = f × line limit,
 *            then coasts; power again below c × line limit; brakes at rate D for
 *            limits and stops.  Defaults f = 0.87 and D = 0.58 m/s² are the means
 *            of Powell & Palacin 2015 Table 1; c = 0.75 (Lukaszewicz-style lower limit, assumed).
 * Both brake with the smallest position that meets their rate (brake curves
 * v² = V² + 2·D·(x_target − x) to every lower limit and scheduled stop ahead).
 */
#ifndef ED_DRIVER_H
#define ED_DRIVER_H

#include "sim.h"

typedef enum { DRIVER_FLATOUT, DRIVER_COAST } DriverKind;

/* Both drivers brake along curves at DRIVER_BRAKE_AIM × their rate D (a margin, so that a
 * step's rounding never needs more than D): the rate measured on their runs is this share of D. */
#define DRIVER_BRAKE_AIM 0.85

typedef struct DriverParams {
    DriverKind kind;
    double f;          /* coast: target speed as a fraction of the limit */
    double c;          /* coast: power again below this fraction of the limit */
    double decel_ms2;  /* braking rate for limits and stops (positive) */
    double margin_kmh; /* stay this far under the limit when holding */
} DriverParams;

/* Defaults for a kind (see above). */
void driver_defaults(DriverParams *p, DriverKind kind);

/* Parse "flatout" / "coast" and "f:0.9,c:0.8,d:0.5,margin:1" style options.
 * Returns 0 or -1 with why. */
int driver_parse(DriverParams *p, const char *model, const char *opts, char *why, size_t n);

typedef struct DriverCtl {
    DriverParams p;
    int          coasting; /* coast driver: in the coasting phase */
} DriverCtl;

Controller driver_controller(DriverCtl *ctl, const DriverParams *p);

/* sim_run with the virtual driver of kind at its defaults. */
SimStatus driver_run(Sim *sim, DriverKind kind, SimRowFn row_fn, void *row_ctx);

/* The highest speed (m/s) the braking curves at rate decel allow at head position x_m,
 * from every lower limit and the next scheduled stop ahead. Exposed for the cab's advice. */
double driver_brake_curve_ms(const Sim *sim, double x_m, double decel_ms2);

/* As driver_brake_curve_ms, with each lower limit taken margin_ms under its value. */
double driver_brake_curve_margin_ms(const Sim *sim, double x_m, double decel_ms2, double margin_ms);

#endif
