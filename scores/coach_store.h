/* coach_store.h — a driver's runs read from the score store and coached (issue 29): each
 * finished run with a stored trace against the reference plan it was judged by (the score's
 * `plan` reference, report_reference_plan: read from the plan cache when kept), its habits,
 * its 004 driver model and the price of each habit (src/coach.h), then the driver over time:
 * the habits ranked by litres per run, each one's trend per week, and the model fitted to the
 * driver's runs.  The runs are coached in parallel (one thread per core, each with its own
 * simulation of each line); the store is read by the calling thread only. */
#ifndef ED_COACH_STORE_H
#define ED_COACH_STORE_H

#include "report.h"
#include "store.h"

#include "../src/coach.h"

typedef struct CoachQuery {
    const char *driver;  /* required */
    const char *line_id; /* NULL: every line */
    const char *since;   /* iso_date_bound's text, NULL: any date */
    int         jobs;    /* threads, 0: the machine's cores */
} CoachQuery;

/* One run coached. */
typedef struct CoachRun {
    char     id[STORE_ID_LEN + 1];
    char     line_id[STORE_NAME_MAX];
    char     date[32];
    double   date_s;     /* seconds since 1970 */
    char     group[72];  /* the leaderboard's group: line and stock hashes, options hash, policy hash */
    int      ok;         /* 1: coached; 0: why says what stopped it */
    int      cab;        /* driven in the cab: adherence to its advisory (coach_adherence) */
    int      adh_shown;  /* 1: adherence against what the advisory showed (the record's advice);
                            0: against the plan (a run recorded before v5 kept it) */
    Adherence adh;
    char     why[200];
    RunCoach c;
} CoachRun;

/* One habit over the driver's runs. */
typedef struct CoachHabit {
    HabitKind kind;
    double    litres_per_run, seconds_per_run; /* mean over the coached runs (0 where absent) */
    int       runs;                            /* runs that have it */
    double    trend_per_week;                  /* least squares of its litres against weeks within
                                                  each leaderboard group (line and stock content,
                                                  options, policy), the groups' slopes weighted by
                                                  their runs; NAN when no group has 3 runs over a day */
} CoachHabit;

typedef struct CoachReport {
    CoachRun  *runs;
    int        nruns, ncoached;
    CoachHabit habits[HABIT_COUNT]; /* most costly first */
    double     gap_l_per_run, explained_l_per_run;
    double     together_l_per_run;          /* the habits replaced at once (RunCoach's together_l),
                                               mean over the runs that have it; NAN when none */
    DriverParams model;             /* the 004 model of the driver: the kind of most runs, the
                                       median of their parameters */
    double     model_rmse_kmh;      /* mean of those runs' replay RMSE */
    int        model_runs;          /* runs fitted with that kind */
    double     vt_se, c_se, d_se;   /* spread of the runs' parameters over √runs (NAN with one) */
    int        cab_runs;            /* coached runs driven in the cab */
    int        cab_runs_shown;      /* of them, judged against what their advisory showed */
    Adherence  adh;                 /* their adherence, the mean of each figure (sums of counts) */
} CoachReport;

/* Coach q's driver from st.  Returns 0 with out (free with coach_report_free; a run that
 * cannot be coached is in out with ok 0 and why), or -1 with err (the store failed). */
int coach_store_driver(Store *st, const CoachQuery *q, CoachReport *out, EdError *err);
void coach_report_free(CoachReport *r);

#endif
