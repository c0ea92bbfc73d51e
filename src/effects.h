/* effects.h — physical effects beyond the base model, one file each under
 * src/effects/, listed once in the registry (effects.c).
 *
 * The base model is Davis + gradient + rotating mass, with the train spread over
 * its length.  An effect may act through any of four hooks:
 *   setup      the whole train once per run (mass, Davis, traction share, adhesion caps);
 *   at_mass    each mass point at each force evaluation, knowing where the point is (km,
 *              altitude, gradient, curve, tunnel, heading): aerodynamic factor, relative
 *              air speed, extra resistance;
 *   at_effort  the traction and brake effort of the whole train at each force evaluation,
 *              knowing the notch, the speed and where the head is (km, altitude, mean
 *              gradient): a power derate, an auxiliary load taking power, adhesion caps
 *              local to a stretch of line;
 *   at_fuel    the fuel flow at each step, knowing gear, notch, rpm, speed and the power
 *              delivered: an auxiliary load, a worn injector at some notches.
 * Its signature in a residual is the force (or fuel flow) difference it makes at a state;
 * the workbench computes both from these hooks, so an effect needs nothing more.
 *
 * To add an effect: write src/effects/<name>.c defining `const EffectDef effect_<name>`,
 * and add one line to the registry table in effects.c.
 */
#ifndef ED_EFFECTS_H
#define ED_EFFECTS_H

#include <stddef.h>

#define EFFECT_MAX_PARAMS 4
#define EFFECT_MAX        16
#define EFFECT_NOTCHES    6  /* traction notches 1…6 (stock.h STOCK_NOTCHES) */
#define EFFECT_MAX_PROBES 5  /* diagnose columns an effect's probe table may list */
#define EFFECT_G_MS2      9.80665 /* standard gravity, for the effects' µ·m·g and kg/t */

typedef struct EffectParam {
    const char *key;           /* docs/formats.md parameter key */
    const char *unit;
    double      def, lo, hi;   /* default (NAN: inherit from the stock/line/log) and bounds */
    const char *const *names;  /* non-NULL: a named choice, the value is the index */
    const char *help;
    int         fit;           /* 1: `ecodrive fit` estimates it (the docs/formats.md params keys) */
} EffectParam;

/* What an effect may change for the whole train (SI units). */
typedef struct TrainParams {
    double mass_kg;          /* mass the model uses */
    double rot_mass_kg;      /* rotating-mass equivalent */
    double a_N, b_Ns_per_m, c_Ns2_per_m2; /* Davis in SI (v in m/s) */
    double traction_share;   /* fraction of tractive effort available (1) */
    double fuel_share;       /* fraction of engines burning fuel (1) */
    double traction_cap_N;   /* adhesion limit on traction (INFINITY) */
    double brake_cap_N;      /* adhesion limit on braking (INFINITY) */
    double wind_kmh, wind_from_deg; /* ambient wind known from the line or log */
    double notch_power_W[EFFECT_NOTCHES + 1]; /* peak wheel power of notch 1…6 (traction.csv:
                                 max of effort × speed over its rows), before any effect */
} TrainParams;

/* One mass point at one force evaluation. */
typedef struct MassPoint {
    double v_ms;        /* train speed */
    double mass_kg;     /* mass of this point */
    double radius_m;    /* curve radius, 0 on straight track */
    int    in_tunnel;
    double heading_deg; /* bearing of travel */
    double aero_factor; /* multiplier on the aerodynamic term; starts at 1 */
    double air_ms;      /* air speed met by the train; starts at v_ms */
    double extra_N;     /* added resistance, positive opposes motion; starts at 0 */
    double x_m;         /* where the point is, m from the line's origin (< 0 behind it) */
    double altitude_m;  /* its altitude */
    double grade;       /* the gradient under it (rise / run, + uphill) */
} MassPoint;

/* The effort of the whole train at one force evaluation (the at_effort hook). */
typedef struct EffortPoint {
    int    notch;          /* traction notch 1…6; 0 coasting; −1 braking */
    double v_ms;           /* train speed */
    double x_m;            /* the head, m from the line's origin */
    double altitude_m;     /* the head's altitude */
    double grade;          /* mean gradient under the train (rise / run) */
    double traction_N;     /* tractive effort at the wheel, after the traction share (0 unless
                              notch ≥ 1): the hook may lower (or raise) it */
    double traction_cap_N, brake_cap_N; /* adhesion limits, from the train's: a hook may lower them */
} EffortPoint;

/* The fuel flow at one step (the at_fuel hook). */
typedef struct FuelPoint {
    int    gear;           /* 1 or 2 */
    int    notch;          /* traction notch 0 (idle, coasting, braking) … 6 */
    double v_ms, rpm;      /* speed; engine speed from fuel.csv */
    double power_W;        /* traction power at the wheel over the step (≥ 0) */
    double lps;            /* fuel flow of the whole unit, l/s, from fuel.csv and the fuel share:
                              the hook may change it */
} FuelPoint;

typedef struct EffectDef {
    const char *name;
    const char *summary;   /* one line: the formula and its source */
    const char *signature; /* one line: where it shows in a residual */
    int         nparams;   /* set with params by EFFECT_PARAMS, which counts them */
    EffectParam params[EFFECT_MAX_PARAMS];
    void (*setup)(const double *p, TrainParams *tp); /* NULL when none */
    void (*at_mass)(const double *p, const TrainParams *tp, MassPoint *mp); /* NULL when none */
    void (*at_effort)(const double *p, const TrainParams *tp, EffortPoint *ep); /* NULL when none */
    void (*at_fuel)(const double *p, const TrainParams *tp, FuelPoint *fp); /* NULL when none */
    /* Workbench hooks, both optional (NULL: the defaults serve).
     * inherit: fill the NAN parameters of p with the values the train tp already has
     *          (where `fit` starts, and what an `[effects]` line prints for them);
     * probe:   probe k (0 … nprobes−1) fills p with parameters at which the effect makes a
     *          clearly visible difference to the train tp; each probe is one column of the
     *          `diagnose` regression (nprobes 0: one probe at the defaults).
     * Probes that do not depend on the train are data instead of a hook: without one, probe
     * k sets the first probe_nset parameters to probe_p[k]. */
    void (*inherit)(double *p, const TrainParams *tp);
    int  nprobes;
    void (*probe)(int k, double *p, const TrainParams *tp);
    int    probe_nset;
    double probe_p[EFFECT_MAX_PROBES][EFFECT_MAX_PARAMS];
    /* The physical range of each diagnose column's size (in units of its probe, 0 = the
     * model as it is, 1 = as large as the probe), set by EFFECT_SIZE (none: any size): a size
     * outside it is an impossible direction (a tunnel that helps, more traction than the
     * table) or beyond the parameter's bounds, and diagnose does not count the candidate
     * (issue 14).  effect_sizes_possible asks it. */
    struct { int known; double min, max; } size;
    /* needs_headings: the effect acts through the track's compass heading (heading.csv); on a
     * line without one diagnose lists it as untestable (a wind there is a change of Davis). */
    int    needs_headings;
    /* neutral: the parameters at which the effect changes nothing (a diagnose size of 0), for
     * turning a size into a value (0 unless given: traction share 1, a fuel scale 1) */
    double neutral[EFFECT_MAX_PARAMS];
    /* implausible (optional): 1, with why, when parameters p are outside what a real train
     * of the stock's kind has (stock: the stock's own parameters, before any effect) — a
     * fit there is refused by `fit --write` and `calibrate --out` unless --force.
     * effect_refuse writes the why and returns the 1. */
    int (*implausible)(const double *p, const TrainParams *stock, char *why, size_t n);
    /* per_run: the effect's parameters belong to one run, not to the train (the wind of that
     * day): calibrate fits them per log and never writes them to the stock */
    int per_run;
} EffectDef;

/* In an EffectDef's initializer: its parameters (EffectParam rows) and their count. */
#define EFFECT_PARAMS(...)                                                                      \
    .nparams = (int)(sizeof((EffectParam[]){__VA_ARGS__}) / sizeof(EffectParam)), .params = {__VA_ARGS__}
/* In an EffectDef's initializer: the physical range of a diagnose size. */
#define EFFECT_SIZE(lo, hi) .size = {1, (lo), (hi)}

/* 1 when the sizes lo … hi of a diagnose column meet def's physical size range (lo = hi:
 * that size is within it), or def has none; 0 when it has one and lo or hi is NaN. */
int effect_sizes_possible(const EffectDef *def, double lo, double hi);

/* 1 when x_m (m from the line's origin) is on the stretch [from_km, to_km) of localres and
 * lowadh. */
int effect_on_stretch(double x_m, double from_km, double to_km);

/* For an implausible hook: the why, formatted into why (size n); returns 1. */
int effect_refuse(char *why, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));


typedef struct EffectInst {
    const EffectDef *def;
    double           p[EFFECT_MAX_PARAMS];
} EffectInst;

typedef struct EffectSet {
    EffectInst e[EFFECT_MAX];
    int        n;
} EffectSet;

/* 1, with why, when instance e is implausible for a train whose own parameters are stock. */
int effect_implausible(const EffectInst *e, const TrainParams *stock, char *why, size_t n);

/* The registry, in a fixed order; NULL-terminated. */
extern const EffectDef *const effect_registry[];

/* Find an effect by name, NULL when unknown. */
const EffectDef *effect_find(const char *name);

/* An effect's row in effect_registry (its bit in a mask of effects), -1 when not registered. */
int effect_index(const EffectDef *def);

/* The names of the effects in registry mask (bit e: effect_registry[e]), comma-separated ("" for
 * none) into buf; returns buf. */
char *effect_mask_names(unsigned mask, char *buf, size_t n);

/* Parse an effect and its parameters: value is "" (defaults), a bare number or
 * choice name (the first parameter), or "key:value,key:value".  Returns 0, or -1
 * with why (size n) saying what is wrong. */
int effect_parse(const char *name, const char *value, EffectInst *out, char *why, size_t n);

/* Parse "NAME[=K:V,...]" as given to --effect. */
int effect_parse_arg(const char *arg, EffectInst *out, char *why, size_t n);

/* Switch on (replacing the same effect's earlier setting) / off by name. */
int  effects_enable(EffectSet *set, const EffectInst *inst);
void effects_disable(EffectSet *set, const char *name);
const EffectInst *effects_get(const EffectSet *set, const char *name);

/* Format an instance's parameters as "key:value,..." (the --effect / [effects] form). */
void effect_format(const EffectInst *inst, char *buf, size_t n);

/* Parameters of probe k of def for train tp (defaults, then the effect's probe hook);
 * effect_nprobes is at least 1. */
int  effect_nprobes(const EffectDef *def);
void effect_probe(const EffectDef *def, int k, const TrainParams *tp, EffectInst *out);

/* Probe k of def scaled to a diagnose size: each `fit` parameter linear between the effect's
 * neutral value (size 0: it changes nothing) and the probe's (size 1). */
void effect_at_size(const EffectDef *def, int k, const TrainParams *tp, double size, EffectInst *out);

/* Index of a parameter key in def, -1 when absent. */
int effect_param_index(const EffectDef *def, const char *key);

/* Curve resistance in N per kg of mass at radius R (m) by formula index (curve effect's
 * `formula` names). Exposed for tests and the workbench's track features. */
double curve_specific_N_per_kg(int formula, double radius_m);

#endif
