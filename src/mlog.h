/* mlog.h — measured runs (logs): `time_s,km,speed_kmh,notch[,fuel_l]`, docs/formats.md.
 *
 * Loading checks every row; it reports and repairs what a recorder really does:
 * gaps in time, repeated timestamps (dropped), and GPS jumps (km moving faster or
 * backwards than the speed allows: the row is dropped).  Each is counted and the
 * first few are listed in `notes` for the user.
 *
 * Memory is bounded whatever the number of rows: the file is read once, one line at
 * a time, and only these samples are kept (docs/workbench.md, "Long logs"):
 *   - thinning while moving: a sample in motion (speed ≥ MLOG_REST_KMH) less than
 *     MLOG_QUANTUM_S after the last kept one is dropped, unless it is significant: the
 *     first or last of the file, or its notch or its at-rest state differs from the
 *     sample before it (then that sample is kept too), or it follows an interval of
 *     more than 1 s (then the sample before it is kept too);
 *   - rest runs: of a run of consecutive samples at rest, the first MLOG_REST_HEAD and
 *     the last MLOG_REST_TAIL are kept; the ones between are folded into one MlogRest
 *     record (count and sum of km), so the mean km of the run (the stop point the
 *     workbench uses) is that of all its samples;
 *   - at most MLOG_MAX_KEPT samples are kept (a longer log is refused: split it).
 * A 1 Hz log with stops shorter than MLOG_REST_HEAD + 2·MLOG_REST_TAIL samples loads
 * exactly as every row (thinned = collapsed = 0).
 */
#ifndef ED_MLOG_H
#define ED_MLOG_H

#include "err.h"

#define MLOG_REST_KMH      2.0     /* a sample slower than this is at rest (the workbench's WB_STOP_KMH) */
#define MLOG_QUANTUM_S     0.5     /* thinning: at most one ordinary sample per this many seconds */
#define MLOG_REST_HEAD     60      /* samples kept at the start of a rest run */
#define MLOG_REST_TAIL     60      /* … and at its end */
#define MLOG_MAX_KEPT      2000000 /* samples kept at most (23 days of motion at 1 Hz) */
#define MLOG_PROGRESS_ROWS 1000000 /* the progress callback is called every this many rows */

typedef struct MlogRow { double time_s, km, speed_kmh, notch, fuel_l; } MlogRow;

#define MLOG_GAP_S     5.0 /* an interval above this may be a gap ... */
#define MLOG_GAP_RATIO 3.0 /* ... when it is also this many times the log's cadence */

/* A gap in the recording is a hole in the log's own cadence: a recorder writing every 20 s
 * (or every 0.1 km, 6-19 s apart, or every second and at every change of the notch) makes a
 * sparse log, compared by interpolation, not a log of gaps.  The cadence is the longest
 * interval so far that was not a gap (intervals between two samples at rest do not count:
 * a stop is not a hole).  Feed the intervals in order. */
typedef struct MlogCadence { double max_s; int n; } MlogCadence;

/* Is the interval dt_s (after those fed before; rest: both its samples at rest) a gap?  The
 * first interval in motion never is: it starts the cadence. */
int mlog_gap_next(MlogCadence *c, double dt_s, int rest);

/* Rest samples folded away between rows[after] and rows[after + 1] (both at rest). */
typedef struct MlogRest {
    int       after;
    long long n;       /* samples folded */
    double    km_sum;  /* the sum of their km */
} MlogRest;

typedef struct Mlog {
    char     path[ED_ERR_FILE];
    MlogRow *rows;     /* the kept samples */
    int      n;
    int      has_fuel;
    int      fuel_decimals; /* the most digits after the point in a fuel_l cell, 0 … 9: the counter's
                             * own decimals (its readings' differences are exact in them); -1 when a
                             * cell has an exponent or more decimals */
    char     line_id[128], stock_id[128], date[64], driver[128];
    int      line_id_line, stock_id_line;
    double   mass_t, wind_kmh, wind_from_deg; /* NAN when not given */
    int      gaps, repeats, jumps;            /* repaired on load */
    char     notes[1024];
    /* bounded memory (see above) */
    long long rows_read;                      /* data rows in the file */
    long long thinned, collapsed;             /* samples dropped by thinning, folded into rest records */
    MlogRest *rest;
    int       nrest;
    /* extremes of the accepted samples (kept or not), for the checks against line and stock */
    double   km_min, km_max, speed_max, notch_min;
    double   km_min_t, km_max_t, speed_max_t, notch_min_t;
    int      km_min_line, km_max_line, speed_max_line, notch_min_line;
    int      last_line;                       /* the file's last line */
    /* internal while loading */
    int      cap, rest_cap, rest_start;
} Mlog;

/* Called every MLOG_PROGRESS_ROWS data rows with the count so far. */
typedef void (*MlogProgressFn)(void *ctx, const char *path, long long rows);

int  mlog_load(Mlog *lg, const char *path, EdError *err);
int  mlog_load_progress(Mlog *lg, const char *path, MlogProgressFn fn, void *ctx, EdError *err);
void mlog_free(Mlog *lg);

/* Mean km of the rest run rows [a, b) of lg, the folded samples included. */
double mlog_rest_km(const Mlog *lg, int a, int b);

#endif
