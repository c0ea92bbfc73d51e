/* wb.h — the model workbench: replay a measured run (log) through the model, find
 * where and why the model fails, fit the missing effect.
 *
 *   wb_open      cuts the log into sections between stops (the replay restarts at
 *                every stop from the measured stop point) and checks it fits the line;
 *   wb_replay    runs every section with the log's notches by distance (a Controller
 *                that returns the log's notch at the head's km) and fills the compare
 *                figures (docs/formats.md): speed RMSE, fit %, running time, fuel, worst stretches;
 *   wb_diagnose  (wb_diagnose.c) residual force from the smoothed measured speed,
 *                regressed on the signature of every effect not yet in the model;
 *   wb_fit       (wb_fit.c) output-error fit of an effect's parameters on speed, time, fuel.
 *
 * Units: km, km/h, s, l at this interface.  Nothing here prints; errors are EdError.
 */
#ifndef ED_WB_H
#define ED_WB_H

#include "err.h"
#include "line.h"
#include "mlog.h"
#include "sim.h"
#include "stock.h"

#define WB_MAX_WORST 5
#define WB_STOP_KMH  MLOG_REST_KMH /* a sample slower than this is at rest (2 km/h) */
#define WB_BYTIME_KMH 30.0 /* after a start, speeds are compared by time until the train first runs this fast */
#define WB_SPARSE_S  2.0   /* rows further apart than this: a sparse log (the departure between two rows) */
/* a gap between rows (mlog_gap_next: a hole in the log's own cadence) restarts the replay after it */
#define WB_TIMING_KMH 15.0 /* running times are compared where the train last ran this fast before a stop */

/* One section: from rest (or the log's start) to the next rest (or the log's end). */
typedef struct WbSection {
    int    i0, i1;           /* log rows: departure (first traction row) … arrival (first row at rest) */
    double from_km, to_km;   /* measured stop points (mean km of the rest samples) */
    double v0_kmh;           /* speed at i0 (0 from rest) */
    double t_meas_s;         /* measured running time */
    double fuel_meas_l;      /* NAN without fuel */
    int    ends_at_rest;     /* 0 when the log ends moving */
} WbSection;

typedef struct WbSectionResult {
    double t_model_s;        /* measured time + the model's time error (see WB_TIMING_KMH) */
    double fuel_model_l, stop_km_model;
    double rmse_kmh;
    int    n;                /* samples compared */
    int    status;           /* 0 at rest, 1 stalled, 2 ran past the section */
} WbSectionResult;

typedef struct WbStretch {
    double from_km, to_km, mean_error_kmh;
    char   features[8][48];
    int    nfeatures;
} WbStretch;

/* The compare figures (docs/formats.md `compare --json`). */
typedef struct WbFigures {
    double speed_rmse_kmh, fit_pct;
    double time_meas_s, time_model_s, time_error_s, time_error_pct;
    double fuel_meas_l, fuel_model_l, fuel_error_l, fuel_error_pct; /* NAN without fuel */
    int    nsamples;
} WbFigures;

typedef struct Wb {
    const Mlog  *lg;
    const Line  *line;
    const Stock *stock;
    SimOptions   opt;        /* the model as given (stock [effects] + --effect + the log's wind/mass) */
    double      *km;         /* per row: km made monotone within each section */
    WbSection   *sec;
    int          nsec;
    int          stalls_at_rest; /* rest runs seen */
    int          gaps_restarted; /* sections cut at a gap in the log */
    Sim          sim;        /* the model, built once; replays switch its effects (sim_set_effects) */
    double      *traj;       /* scratch for a replay: km, v, t, fuel per step (4 doubles) */
    int          traj_cap;
    char         exclude[256]; /* effects left out of diagnose's candidates (comma-separated; "" none) */
} Wb;

/* 1 when effect name is in wb->exclude. */
int wb_excluded(const Wb *wb, const char *name);

typedef struct WbRun {
    WbFigures        fig;
    WbSectionResult *sec;        /* wb->nsec */
    double          *v_model_kmh; /* per log row, NAN outside the compared rows */
    double          *dt_model_s; /* per row: model − measured time since the section's start */
    WbStretch        worst[WB_MAX_WORST];
    int              nworst;
} WbRun;

/* Prepare the workbench on log lg for line l and stock st with model options opt
 * (copied).  Refuses a log that does not fit the line (km beyond its length, no motion)
 * or the train (speeds far above its top speed) with "LOG:LINE: why".  Returns 0 or -1. */
int  wb_open(Wb *wb, const Mlog *lg, const Line *l, const Stock *st, const SimOptions *opt, EdError *err);
void wb_close(Wb *wb);

/* Per-step callback of a replay (for --trace): the section, the model's state. */
typedef void (*WbStepFn)(void *ctx, int section, const Sim *sim);

/* Replay every section through the model built with opt (NULL: wb->opt; opt may differ
 * from wb->opt only in its effects); fill run
 * (allocated here; free with wb_run_free).  worst: also find the worst stretches.
 * Returns 0, or -1 with err (model set-up failed, out of memory). */
int  wb_replay(Wb *wb, const SimOptions *opt, int worst, WbRun *run, WbStepFn fn, void *ctx, EdError *err);
void wb_run_free(WbRun *run);

/* Apply a log's `# mass_t`, `# wind_kmh`, `# wind_from_deg` to opt: the mass and wind
 * effects with those values, unless skip_mass/skip_wind (the user set or removed them). */
void wb_apply_log_meta(SimOptions *opt, const Mlog *lg, int skip_mass, int skip_wind);

/* Track features over [from_km, to_km] as short strings ("curve R 350 m", "tunnel X",
 * "gradient +12.0 ‰", …) for the worst stretches; a curve only when its radius is under
 * curve_max_m (0: any).  Returns how many were written. */
int  wb_features(const Line *l, double from_km, double to_km, double curve_max_m, char out[][48], int max);

/* ---- where it fails: error tables (wb_compare.c) ---- */

/* One row of an error table: the compared samples in a speed band or on a track feature. */
typedef struct WbBin {
    char   label[40];            /* "60-90 km/h", "tunnel", "curve R < 1126 m", … */
    double from, to;             /* speed bands: km/h (to INFINITY for the last); features: 0 */
    int    n;                    /* samples */
    double rmse_kmh, mean_kmh;   /* model − measured speed over them (NAN without samples) */
    double grow_kmh_per_km;      /* how fast the error grows there: Σ Δerror / Σ Δkm over consecutive
                                    samples both on it, at ≥ WB_BYTIME_KMH (an error made upstream
                                    and carried on does not grow: this points at the cause) */
    double grow_km;              /* the km that sum ran over */
} WbBin;

#define WB_NBANDS    5           /* 0-30, 30-60, 60-90, 90-120, 120+ km/h (measured speed) */
#define WB_NFEATURES 6           /* tunnel, curve that matters, climb, descent, start, elsewhere */
#define WB_GRADE_PERMILLE 5.0    /* a climb or descent: |gradient| at least this under the head */

/* The radius below which a curve matters for train st: its resistance (Röckl, Rangelov) is at least
 * a tenth of the train's running resistance at 80 km/h (1126 m for the 592 at 135 t). */
double wb_curve_matters_m(const Stock *st);

/* The error tables of a replay (by measured speed band, by feature under the head: tunnel,
 * curve of radius below wb_curve_matters_m, climb, descent ≥ WB_GRADE_PERMILLE, start from rest
 * until WB_BYTIME_KMH, none of these).  A sample can be on several features. */
void wb_error_tables(const Wb *wb, const WbRun *run, WbBin band[WB_NBANDS], WbBin feat[WB_NFEATURES]);

/* ---- diagnose (wb_diagnose.c) ---- */

#define WB_MAX_CAND 16
#define WB_MAX_COLS 32

typedef struct WbCandidate {
    const EffectDef *def;
    int    col0, ncols;          /* its columns in the regression */
    double explained_pct;        /* share of the residual sum of squares it explains */
    double F, p;                 /* partial F test (autocorrelation-corrected df) and its p-value */
    double estimate[4];          /* size per column, in units of its probe (1 = as large as the probe) */
    double se[4];                /* standard errors of those */
    char   probe[128];           /* the probe's parameters */
    int    selected;             /* entered the model in the stepwise selection */
    /* support (issue 14): the windows where one of its columns is at least WB_SUPPORT_KN */
    int    support_windows, support_stretches; /* windows, and runs of consecutive ones */
    double support_km;           /* km those windows cover */
    double support_vmin_kmh, support_vmax_kmh; /* speed range over them (NAN without any) */
    int    testable;             /* ≥ WB_MIN_SUPPORT_WIN windows in ≥ 2 stretches (or 3 × as many in one) */
    const char *untestable_why;  /* why not testable (NULL when testable) */
    unsigned mimics;             /* bit e: this candidate's columns reproduce every supported column
                                    of effect_registry[e]'s (R² ≥ WB_MIMIC_R2) on this log: a fit of
                                    it may be that effect, the log cannot tell them apart */
    int    physical;             /* every size within the effect's physical range (± 2 standard errors) */
} WbCandidate;

#define WB_SUPPORT_KN      0.1  /* a window supports a column where its signature is at least this */
#define WB_MIN_SUPPORT_WIN 8    /* … and a candidate is testable with this many, in ≥ 2 stretches */
#define WB_MIMIC_R2        0.9  /* a candidate reproducing another's signature this well: not separable */
#define WB_FAMILY_ALPHA    1e-3 /* family-wise error of the stepwise selection (Holm–Bonferroni) */

/* A data check before physics (docs/formats.md diagnose `data_warnings`). */
typedef struct WbDataWarning {
    const char *kind;            /* "odometer_scale", "speed_scale", "channel_lag", "gaps" */
    char   message[200];
    double value;                /* the measured size: scale − 1, lag s, gap count */
} WbDataWarning;

#define WB_MAX_WARN 8

/* The data checks (wb_check.c): the stop points against the stations' km (odometer
 * scale), ∫v dt against the distance run (speed scale), the lag between the notch
 * channel and the acceleration (channel lag), gaps.  Fills w (up to max); returns how
 * many.  *defective: set when a warning other than gaps makes the log unfit for physics. */
int wb_data_checks(const Wb *wb, WbDataWarning *w, int max, int *defective);

typedef struct WbDiagnosis {
    WbCandidate cand[WB_MAX_CAND];   /* ranked, best first */
    int    ncand;
    const char *verdict;             /* an effect name or "none" */
    int    nwindows;
    double n_eff;                    /* windows after the autocorrelation correction */
    double residual_rms_kN;          /* residual force before any candidate */
    double residual_mean_kN;
    double smooth_halfwidth_s;
    WbDataWarning warn[WB_MAX_WARN]; /* data checks, before physics */
    int    nwarn, defective;         /* defective: the verdict is `none`, the log is at fault */
    /* what the log covers: starts from rest, tunnel and curve km run, speed range of the windows */
    int    starts;
    double tunnel_km, curve_km, vmin_kmh, vmax_kmh;
    int    ntestable;                /* candidates in the multiple-testing family */
    /* the residual along the run (for plots): per window, km and residual force kN */
    double *win_km, *win_res_kN;
    unsigned *win_support;           /* per window: bit e set where it supports effect_registry[e] */
    double *win_v_kmh, *win_notch;   /* per window: mean (smoothed) speed, the notch at its start */
} WbDiagnosis;

/* Diagnose the model wb->opt against the log.  Returns 0 or -1 with err.
 * Free with wb_diagnosis_free. */
int  wb_diagnose(Wb *wb, WbDiagnosis *out, EdError *err);
void wb_diagnosis_free(WbDiagnosis *d);

/* ---- fit (wb_fit.c) ---- */

typedef struct WbFit {
    EffectInst best;             /* the effect with the fitted parameters */
    double     se[EFFECT_MAX_PARAMS]; /* standard errors (NAN for parameters not fitted) */
    int        fitted[EFFECT_MAX_PARAMS];
    WbFigures  before, after;
    int        evaluations;      /* replays run */
    double     inflation;        /* factor on the naive standard errors for correlated residuals */
    char       line[256];        /* the `[effects]` line: "name = k:v,…" */
} WbFit;

/* Fit the parameters of effect start->def (free: the parameters marked `fit` whose key
 * is not in pinned, a comma-separated key list; named choices not pinned are tried in turn)
 * on the log, starting from start.  The model is wb->opt with the effect on.
 * Returns 0 or -1 with err. */
int  wb_fit(Wb *wb, const EffectInst *start, const char *pinned, WbFit *out, EdError *err);

/* ---- joint fits over one or more logs (wb_fit.c; issue 14 part B) ---- */

#define WB_MAX_LOGS 16
#define WB_MAX_FREE 16
#define WB_MAX_FIT_WARN 8
#define WB_CORR_MAX 0.95  /* |correlation| above this between two parameters: unidentifiable */
#define WB_NO_GAIN  0.98  /* speed RMSE after ≥ this × before, and fuel error too: no_gain */
#define WB_FUEL_GAIN_PCT 1.0 /* a fuel gain: a fuel error of more than this % (a motion error moves the
                                replay's fuel by tenths of a per cent) … */
#define WB_FUEL_GAIN_SHARE 0.5 /* … at least halved */
#define WB_FUEL_SIGMA_SHARE 0.005 /* a section's fuel residual: σ = this × its fuel + WB_FUEL_SIGMA_L */
#define WB_FUEL_SIGMA_L 0.02

/* One free parameter of a joint fit: parameter k of the effect named `effect`, shared by
 * every log (log −1) or of one log only (per-log wind, mass). */
typedef struct WbFree {
    char   effect[24];
    int    k, log;
    double value, se;            /* the estimate and its standard error (∞ when unidentified) */
    int    at_bound;
} WbFree;

/* A fit warning (docs/formats.md fit --json `warnings`): kind "at_bound", "unidentifiable", "no_gain",
 * "unphysical".  A fit with any is rejected: fit --write and calibrate --out refuse it unless --force. */
typedef struct WbFitWarning {
    const char *kind;
    char   message[200];
} WbFitWarning;

typedef struct WbJointFit {
    EffectSet  fx[WB_MAX_LOGS];  /* each log's model with the fitted parameters */
    WbFree     fr[WB_MAX_FREE];
    int        nfree;
    WbFigures  before, after;    /* pooled over the logs (speed RMSE over every compared sample) */
    WbFigures  before_log[WB_MAX_LOGS], after_log[WB_MAX_LOGS];
    double     corr_max;         /* the largest |correlation| between two free parameters (0 for one) */
    int        corr_a, corr_b;   /* which two */
    WbFitWarning warn[WB_MAX_FIT_WARN];
    int        nwarn;
    int        evaluations;
    double     inflation;
} WbJointFit;

/* Fit jointly, over the nlog workbenches wb, the free parameters fr[0…nfree−1] (their
 * value the start) of the models fx[l] (each log's effects; every free parameter's effect
 * must be in them; fx[l] need not be wb[l]->opt's).  target: the effect newly added, whose
 * parameters get the start grid and whose named choice (curve formula) not in pinned is
 * tried in turn; NULL: none.  before: the figures of the models without target (or as
 * given).  Fills out (warnings included); returns 0 or -1 with err. */
int wb_fit_joint(Wb **wb, int nlog, const EffectSet *fx, const WbFree *fr, int nfree, const char *target,
                 const char *pinned, WbJointFit *out, EdError *err);

/* 1 when figures after gain on before: speed RMSE under WB_NO_GAIN × it, or a fuel error over
 * WB_FUEL_GAIN_PCT cut to WB_FUEL_GAIN_SHARE of it (no_gain is the opposite). */
int wb_figures_gain(const WbFigures *after, const WbFigures *before);

/* 1 when a fitted parameter of f ended at its bound. */
int wb_fit_at_bound(const WbFit *f);

/* The stock's own train parameters (no effect on) of wb's model. */
void wb_stock_params(const Wb *wb, TrainParams *own);

/* 1, with why, when an effect of fx has values no real train of the stock's kind has
 * (effects.h implausible). */
int wb_implausible(const Wb *wb, const EffectSet *fx, char *why, size_t n);

/* Pool per-log figures into one (RMSE over every sample, times and fuel summed). */
void wb_figures_pool(const WbFigures *f, int n, WbFigures *out);

/* ---- the fuel model against the fuel counter (wb_fuel.c) ---- */

#define WB_FUEL_MODEL_SHARE 0.005 /* the fuel model's own resolution at measured states: a model log
                                     compared with itself is within 0.32 % in every notch */

/* Fuel over a class of log intervals: model (the fuel model at the measured states) and
 * counter, and the floor (3 σ of what the counter and the speed channel cannot resolve). */
typedef struct WbFuelBin {
    int    gear, notch;          /* notch 0: coasting or braking (idle fuel) */
    double model_l, measured_l, error_pct, floor_l;
    int    n;                    /* intervals */
} WbFuelBin;

/* The fuel figures (docs/formats.md, compare/diagnose `fuel`). */
typedef struct WbFuel {
    double model_l, measured_l, error_pct, floor_pct; /* model − measured, % of measured */
    double resolution_l;         /* the counter's smallest increment */
    WbFuelBin by_notch[2][STOCK_NOTCHES + 1]; /* moving: [gear − 1][notch] */
    WbFuelBin idle;              /* at rest (dwell, signals) */
    int    mismatch;             /* the total, a notch or the rest beyond its floor */
    char   where[200];           /* "notch 6 +6.5 %, at rest +12.0 %" (measured over model), "" when none */
} WbFuel;

/* The fuel model with effects fx (NULL: wb->opt's) at the log's measured states against its
 * fuel counter.  Returns 0, or -1 when the log has no fuel (or out of memory). */
int wb_fuel_check(const Wb *wb, const EffectSet *fx, WbFuel *out);

/* A fuel-side candidate: an effect probe whose fuel flow at the measured states differs from
 * the model's, fitted alone to the interval residuals (weighted least squares). */
typedef struct WbFuelCand {
    const EffectDef *def;
    int    probe;
    char   probe_text[96];
    double size, se;             /* in units of the probe (0: the model, 1: the probe) */
    double explained_pct;        /* share of the weighted residual sum of squares */
    double chi2_before, chi2_after; /* weighted sums of squares, over n intervals */
    int    n, physical;
    EffectInst inst;             /* the effect at the fitted size */
    const char *param_key;       /* the parameter that size set */
} WbFuelCand;

/* Every registry effect not in fx with a fuel signature on this log (each probe a candidate),
 * best first.  Returns how many (≤ max), -1 out of memory. */
int wb_fuel_candidates(const Wb *wb, const EffectSet *fx, WbFuelCand *out, int max);

/* ---- diagnose's decision and where it fails (wb_verdict.c) ---- */

#define WB_FLOOR_NEAR    1.3  /* a speed error under this × the noise floor is near it … */
#define WB_FLOOR_MIN_KMH 0.05 /* … and so is one under this (the model against its own log: a noise-free
                                 log has a floor of 0, the model's step meets it within 0.05 km/h) */
#define WB_FAR_UNEXPLAINED 2.0 /* an error this × the floor is unexplained even with no place named */
#define WB_SCREEN_CLOSES 0.8  /* a screening fit closing this share of the excess over the floor is the verdict */
#define WB_FUEL_EXPLAINS 90.0 /* a fuel candidate explaining this % of the fuel residual is a fuel verdict */
#define WB_WHERE_KM      200  /* km bins at most (1 km each up to 200 km of line) */
#define WB_WHERE_ALT     24   /* altitude bands at most */
#define WB_WHERE_GRADE   6    /* gradient bands: < −10, −10…−5, −5…0, 0…5, 5…10, > 10 ‰ */
#define WB_WHERE_CORR    8
#define WB_WHERE_T       3.0  /* a speed/notch/altitude/gradient bin whose mean residual is this many
                                 standard errors (the windows' spread) from 0 is named */
#define WB_WHERE_KM_Z    4.5  /* a km bin this many robust standard deviations (of every km bin's mean)
                                 from the line's median is named … */
#define WB_WHERE_MIN_KN  0.5  /* a speed/notch/altitude/gradient bin is named with a mean of at least this */
#define WB_LOCAL_MIN_KN  1.0  /* … and a local defect when its mean is at least this (0.75 kg/t on a 135 t
                                 train: the stretch of poor track or slippery rail a driver would notice) */

/* A candidate screened by fitting it: its speed RMSE after the fit and the [effects] line. */
typedef struct WbScreen {
    const EffectDef *def;
    double rmse_kmh;
    int    at_bound;
    char   line[256];
} WbScreen;

/* One row of a "where" table: the diagnose windows (residual force, kN, + the real train
 * pulls harder) in a km range, speed band, notch, altitude or gradient band. */
typedef struct WbWhereBin {
    char   label[40];
    double from, to;             /* NAN for the notch rows */
    int    n;
    double mean_kN, rms_kN, t;   /* t: the mean in standard errors (windows' autocorrelation allowed for) */
} WbWhereBin;

typedef struct WbCorr { const char *variable; double r; } WbCorr;

typedef struct WbWhere {
    WbWhereBin by_km[WB_WHERE_KM];
    int        nkm;
    WbWhereBin by_speed[WB_NBANDS];
    WbWhereBin by_notch[STOCK_NOTCHES + 2]; /* braking, coasting, notch 1 … 6 */
    int        nnotch;
    WbWhereBin by_altitude[WB_WHERE_ALT];
    int        nalt;
    WbWhereBin by_gradient[WB_WHERE_GRADE];
    WbCorr     corr[WB_WHERE_CORR]; /* Pearson r of the residual with each variable, strongest first */
    int        ncorr;
    char       summary[400];   /* the bins named (|t| at the threshold), runs merged: "km 12–14 (−2.10 kN); …" */
    int        local;          /* a km bin stands out (WB_WHERE_KM_Z): a defect local to a stretch */
} WbWhere;

/* Where the residual of diagnosis d is (the windows binned five ways) and what it follows. */
void wb_where(const Wb *wb, const WbDiagnosis *d, WbWhere *w);

typedef struct WbVerdict {
    WbDiagnosis d;               /* the motion screen */
    const char *verdict;         /* an effect, "none" or "unexplained" */
    const char *side;            /* "motion", "fuel", "both", … */
    double      rmse_kmh, floor_kmh, ratio;
    int         far;             /* ratio > WB_FLOOR_NEAR */
    WbScreen    scr[WB_MAX_CAND];
    int         nscr;
    int         has_fuel;
    WbFuel      fuel;
    WbFuelCand  fc[WB_MAX_CAND];
    int         nfc;
    int         has_where;
    WbWhere     where;
    const EffectDef *contradicted; /* the motion screen's verdict, set aside: it would put the fuel model off */
    const EffectDef *unconfirmed;  /* … set aside: its fit is at a bound or gains nothing */
    WbFit       confirm;         /* that confirming fit */
} WbVerdict;

/* Diagnose the log (the rules at the head of wb_verdict.c).  Returns 0 or -1 with err; free
 * with wb_verdict_free. */
int  wb_verdict(Wb *wb, WbVerdict *v, EdError *err);
void wb_verdict_free(WbVerdict *v);

/* ---- calibrate: the loop over one or more logs (wb_calibrate.c) ---- */

#define WB_CAL_MAX_STEPS 6

typedef struct WbCalStep {
    char         verdict[24], how[16]; /* how: "diagnose", "small", "screen", "fuel" */
    char         fitted[256];          /* the effects refitted jointly after it */
    WbFigures    after;
    WbFitWarning warn[WB_MAX_FIT_WARN];
    int          nwarn;
    EffectSet    fx[WB_MAX_LOGS];      /* each log's model after it */
} WbCalStep;

/* A verdict whose joint fit gained nothing (on speed or fuel): not taken. */
typedef struct WbCalRejected {
    char         verdict[24];
    double       rmse_kmh;
    WbFitWarning warn[WB_MAX_FIT_WARN];
    int          nwarn;
} WbCalRejected;

typedef struct WbCalibration {
    WbCalStep     step[WB_CAL_MAX_STEPS];
    int           nsteps;
    WbCalRejected rej[2 * WB_CAL_MAX_STEPS];
    int           nrej;
    const char   *stop;                /* why it stopped: "the noise floor", "a defective log", … */
    WbFigures     before, after;       /* pooled over the logs */
    WbFigures     after_log[WB_MAX_LOGS];
    double        floor_kmh, target_kmh; /* the logs' pooled noise floor; WB_FLOOR_NEAR × it */
    EffectSet     fx[WB_MAX_LOGS];     /* each log's final model */
    EffectSet     out;                 /* the calibrated stock's effects: the shared ones refitted */
    char          fitted[256];
    char          refuse[300];         /* why the calibration is rejected ("" when it is not): a step's
                                          fit warning, an implausible value (fit --write's rule) */
} WbCalibration;

/* Calibrate over the nlog workbenches wb (their opt: the model as given; fitted0 the effects
 * already in it to refit at every step, comma-separated; hold: effects never fitted;
 * log_wind[l]: log l records its own wind).  Fills c (see the head of wb_calibrate.c).  Each
 * wb's model is left as calibrated.  Returns 0 or -1 with err. */
int wb_calibrate(Wb **wb, int nlog, const char *hold, const char *fitted0, const int *log_wind, WbCalibration *c,
                 EdError *err);

/* 1 when name is one of the comma-separated names in list (NULL or "": none). */
int wb_in_list(const char *list, const char *name);

/* Add the parameters of e marked `fit` (not named choices, not in pinned) to fr as
 * parameters of log `log` (−1: shared); returns the new count. */
int wb_add_free(WbFree *fr, int n, const EffectInst *e, const char *pinned, int log);

/* ---- the noise floor (wb_check.c) ---- */

/* The speed error a log cannot go below: the standard deviation of its speed channel's
 * noise, from the high-frequency part of speed — the second differences of evenly spaced
 * samples in motion away from notch changes and stops, σ = 1.4826·MAD/√6 (a smooth speed
 * has second differences ≪ the noise at 1 Hz).  NAN when fewer than 30 such triples. */
double wb_noise_floor_kmh(const Mlog *lg);

#endif
