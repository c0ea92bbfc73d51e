/* truth.h — a small high-fidelity "real train" for the workbench tests.
 *
 * It is deliberately NOT the FDM engine (src/sim.c): it integrates in time (Heun,
 * dt ≤ 0.05 s) a train of nmass ≥ 10 point masses spread over its length, driven by
 * its own virtual driver, and records a 1 Hz log (docs/formats.md) with measurement noise.
 * It reads the same Line and Stock structs and uses curve_specific_N_per_kg for the
 * curve formulas, but every force is written here again, so a test that finds a
 * hidden effect in its log is not the engine agreeing with itself.
 *
 * Hidden effects are physical truths the model does not know about (TruthHidden).
 */
#ifndef ED_TRUTH_H
#define ED_TRUTH_H

#include "../src/line.h"
#include "../src/script.h"
#include "../src/stock.h"

typedef struct TruthHidden {
    double mass_t;             /* mass of the real train (NAN: the stock's); rotating mass stays the stock's */
    double traction_share;     /* share of tractive effort available, fuel from the working engines (1) */
    double davis_scale[3];     /* factors on the stock's A, B, C (1, 1, 1) */
    int    curve_formula;      /* index into the curve effect's formulas (6 = rockl); TRUTH_CURVE_POW15:
                                  a law none of them is, 0.6·(1000/R)^1.5 kg/t */
    double curve_scale;        /* 0 = no curve resistance */
    double tunnel_factor;      /* T_f (1 = none) */
    double wind_kmh, wind_from_deg; /* 0 = calm */
    double starting_min_kg_per_t;   /* 0 = none; fades to 0 at starting_fade_kmh */
    double starting_fade_kmh;
    double mu;                 /* adhesion coefficient, 0 = no limit */
    double powered_share;      /* share of the weight on powered axles (0.667) */
    /* effects outside the model's first library (issue 24), each written here again */
    double aux_kw;             /* auxiliary load drawn from the engines (0 = none): fuel aux_kw × 0.25 l/kWh at
                                  every state, and that power taken from each notch's peak wheel power */
    double derate_pct_per_100m, derate_from_m; /* power lost per 100 m of the head's altitude above from (0 = none) */
    double lowadh_mu, lowadh_from_km, lowadh_to_km; /* low adhesion while the head is in [from, to) (mu 0 = none;
                                  from NAN: the 2 km after the first intermediate stop, resolved on the line) */
    double localres_kg_per_t, localres_from_km, localres_to_km; /* extra resistance on a stretch (0 = none) */
    double fuel_scale;         /* fuel flow × this at notches ≥ fuel_scale_from_notch (1 = none): worn injectors */
    int    fuel_scale_from_notch;
} TruthHidden;

#define TRUTH_CURVE_POW15 100

/* The driver (TruthOptions.driver). */
enum {
    TRUTH_DRIVER_STEADY = 0, /* notch 6 to 5 km/h under the limit, coast to 11 under, brake in half steps */
    TRUTH_DRIVER_HARSH  = 1  /* notch 6 to 1 km/h under, coast to 20 under, brake late and hard, and a
                                signal stop (15 s) every ~3 km between stations: many starts */
};

typedef struct TruthOptions {
    double   dt_s;             /* integration step (0.02 s) */
    int      nmass;            /* point masses (12) */
    double   sigma_v_kmh;      /* speed noise (0.4 km/h) */
    double   sigma_km_m;       /* position noise (1.5 m) */
    unsigned long long seed;   /* RNG seed (1) */
    double   dwell_s;          /* dwell at stops (30 s) */
    int      with_fuel;        /* write fuel_l (1) */
    int      driver;           /* TRUTH_DRIVER_… (steady) */
    double   duration_s;       /* the recorder stops after this many seconds (0: at the terminus) */
    int      defects;          /* 1: add a 12 s gap, two repeated timestamps and a 0.8 km GPS jump */
    /* the recorder's defects (issue 14, 5): the channels as written, the train unchanged */
    double   speed_scale;      /* speed_kmh written × this (a tacho 2 % high: 1.02; 0 or 1: none) */
    double   km_scale;         /* km written × this (an odometer 2 % short: 0.98; 0 or 1: none) */
    int      notch_lag_s;      /* the notch channel written this many seconds late (0: none) */
    const char *line_id, *stock_id; /* `# line =` / `# stock =` claims (NULL: the loaded ids) */
} TruthOptions;

void truth_hidden_none(TruthHidden *h);
void truth_options_default(TruthOptions *o);

/* The test cases: "none", "curve", "tunnel", "wind", "mass", "traction", "davis",
 * "starting", "adhesion", and "curvelaw" (a curve law none of the model's formulas is);
 * beyond the first library (issue 24): "fuel" (fuel × 1.065 at notches 4–6, motion as the
 * tables), "aux" (a 40 kW hotel load), "derate" (4 %/100 m above 600 m), "lowadh" (µ 0.06 on
 * the 2 km after the first intermediate stop), "localres" (4 kg/t over 3 km from 40 % of the line);
 * "a+b" hides both.  Fills h; returns 0, or -1 for an unknown name.
 * truth_case_value gives the value `fit` must recover (the docs/formats.md key in *key). */
int    truth_case(const char *name, const Stock *st, TruthHidden *h);
/* Where the lowadh case's stretch starts on line l (km; it runs 2 km). */
double truth_lowadh_from_km(const Line *l, const Stock *st, const TruthHidden *h);
/* Where the localres case's stretch starts on line l (km; it runs 3 km). */
double truth_localres_from_km(const Line *l, const Stock *st, const TruthHidden *h);
double truth_case_value(const char *name, const Stock *st, const char **key);
extern const char *const truth_case_names[]; /* NULL-terminated, "none" first */

/* Drive the line from origin to terminus (stopping at every stop) and write the
 * 1 Hz log to path.  Returns the number of samples written, or -1 (I/O error). */
int truth_write_log(const Line *l, const Stock *st, const TruthHidden *h, const TruthOptions *o, const char *path);

/* What a driving script did on the truth train (truth_drive_script). */
typedef struct TruthDrive {
    double worst_excess_kmh; /* highest speed − limit (lowest line limit over the train's
                                length, the stock's top speed) while moving; < 0: under it */
    double worst_km, worst_speed_kmh, worst_limit_kmh; /* where, how fast, under which limit */
    double time_s;           /* seconds from the origin's departure to the end of the drive */
    int    stops_made, stops_missed;
    int    finished;         /* came to rest at the terminus */
} TruthDrive;

/* Drive a `km,notch` script (docs/formats.md) from the origin through the truth train (its own
 * forces, the stock's default curve and tunnel effects and the wind of the line's [weather]
 * as the CLI has them, nothing hidden; Heun at dt_s ≤ 0.1 s; 0: 0.05 s), never through the engine:
 * rows apply when the head reaches their km; a row at the same km as the one before waits
 * until the train is at rest and its dwell served; at a scheduled stop (at rest within
 * 150 m of its km) the train dwells 30 s and until the scheduled departure.
 * Fills *out; returns 0 when it came to rest at the terminus, else -1. */
int truth_drive_script(const Line *l, const Stock *st, const ScriptRow *rows, int n, double dt_s, TruthDrive *out);

#endif
