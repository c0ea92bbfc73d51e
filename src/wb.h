/* wb.h — the model workbench: replay a measured run (log) through the model, find
 * where and why the model fails, fit the missing effect.
 *
 *   wb_open      cuts the log into sections between stops (the replay restarts at
 *                every stop from the measured stop point) and checks it fits the line;
 *   wb_replay    runs every section with the log's notches by distance (a Controller
 *                that returns the log's notch at the head's km) and fills the compare
 *                figures (SPEC §4): speed RMSE, fit %, running time, fuel, worst stretches;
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

/* The compare figures (SPEC §4 `compare --json`). */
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
} Wb;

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

/* The radius below which a curve matters for train st: its resistance (Röckl, 000) is at least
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

/* A data check before physics (SPEC §4 diagnose `data_warnings`). */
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
#define WB_NO_GAIN  0.98  /* speed RMSE after ≥ this × before: no_gain */

/* One free parameter of a joint fit: parameter k of the effect named `effect`, shared by
 * every log (log −1) or of one log only (per-log wind, mass). */
typedef struct WbFree {
    char   effect[24];
    int    k, log;
    double value, se;            /* the estimate and its standard error (∞ when unidentified) */
    int    at_bound;
} WbFree;

/* A fit warning (SPEC §4 fit --json `warnings`): kind "at_bound", "unidentifiable", "no_gain". */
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

/* Pool per-log figures into one (RMSE over every sample, times and fuel summed). */
void wb_figures_pool(const WbFigures *f, int n, WbFigures *out);

/* ---- the noise floor (wb_check.c) ---- */

/* The speed error a log cannot go below: the standard deviation of its speed channel's
 * noise, from the high-frequency part of speed — the second differences of evenly spaced
 * samples in motion away from notch changes and stops, σ = 1.4826·MAD/√6 (a smooth speed
 * has second differences ≪ the noise at 1 Hz).  NAN when fewer than 30 such triples. */
double wb_noise_floor_kmh(const Mlog *lg);

#endif
