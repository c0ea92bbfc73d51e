/* ttobench.h — TTOBench JSON (Kouzoupis, Pendharkar & Corman, Oper. Res. Forum 4:67, 2023;
 * github.com/dkouzoup/TTOBench, BSD 2-Clause): the reader of track files and journeys.
 *
 * A TTOBench track is stops, speed limits, gradients (‰, constant per section), curvatures
 * (radius at start and end of a section, "infinity" = straight, a clothoid in between) and,
 * since v1.4, tunnels ([position, length, cross section]); positions m or km.  It has no
 * timetable, no station names and no heading.  tto_import.h makes a line directory of it (through
 * line_import.h's pipeline), tto_export.h writes TTOBench files of our lines and stock.
 *
 * A bad file is reported as "FILE:LINE: path.to.field: message" (LINE where the field's value
 * starts, or its object's when it is missing; err->file empty, the whole text in err->msg), a
 * JSON syntax error as "FILE:LINE: message". */
#ifndef ED_TTOBENCH_H
#define ED_TTOBENCH_H

#include "err.h"
#include "line.h"

typedef struct TtoCurve { double from_m, r_start_m, r_end_m; } TtoCurve; /* radius 0 = straight ("infinity") */
typedef struct TtoTunnel { double from_m, length_m, section_m2; } TtoTunnel;
typedef struct TtoPair { double pos_m, value; } TtoPair; /* a limit (km/h) or a gradient (‰) from pos_m on */

typedef struct TtoTrack {
    char      id[128], version[64], created_by[256], license[128], description[1024];
    double    altitude_m;  /* at the first stop (0 when the file has none) */
    int       has_altitude;
    double   *stops_m;     int nstops;     /* the first 0, the last the track's length */
    TtoPair  *limits;      int nlimits;    /* km/h */
    TtoPair  *gradients;   int ngradients; /* ‰; none: level */
    TtoCurve *curves;      int ncurves;    /* none: straight */
    TtoTunnel *tunnels;    int ntunnels;
} TtoTrack;

/* The line of the value at json_path ("stops.values[3]") in the JSON file at path, 0 when
 * it cannot be read or found (tto_import.c: a row the line loader refused, at the input). */
int tto_json_line(const char *path, const char *json_path);

/* Read and check a track file. Returns 0, or -1 with err (nothing left allocated). */
int tto_read(TtoTrack *t, const char *path, EdError *err);
void tto_free(TtoTrack *t);

/* The journey at path of track t (TTOBench v1.5: timing windows) as mem's stations, replacing
 * the track's stops: a stopping point pair at one position is a stop (arrival: the window's
 * latest time, else its earliest; departure: the earliest, else the latest), a passing point
 * with a time a timing point (stop = no, passed at its latest time), one with only speed
 * constraints skipped (*nskipped); times from depart_s.  TTOBench's rules (journeys/README.md)
 * and ours (the first point at 0, the last at the track's end).  0, or -1 with err
 * "FILE: path: message". */
int tto_read_journey(const TtoTrack *t, const char *path, double depart_s, Line *mem, int *nskipped, EdError *err);

/* Stop i's name: an id COUNTRY_FROM_TO (TTOBench's real tracks) names the origin and terminus;
 * every other stop is "Stop k" (k its index). */
void tto_stop_name(const TtoTrack *t, int i, char *out, size_t n);

/* The constant-radius curve rows of t's curvature sections (the track L m long): a constant
 * section as it is, a clothoid cut into pieces of at most piece_m, each with the curvature at
 * its middle; rows may be NULL (count only), *nclothoids (when not NULL) the clothoids.
 * Returns the number of rows. */
int tto_curve_rows(const TtoTrack *t, double L, double piece_m, LineCurve *rows, int *nclothoids);

/* What ecodrive reads of a TTOBench train file: its id, length and comfort limits (the rest —
 * mass, forces, Davis — describes an electric train's model, not a diesel's notch and fuel
 * tables; `import ttobench-train` puts these on a copy of a stock). */
typedef struct TtoTrain {
    char   id[128];
    double length_m; int has_length;     /* "length" (m or km), 1 … 5000 m */
    double max_accel_ms2, max_decel_ms2; /* "max acceleration" / "max deceleration" (m/s^2, 0.01 … 10); 0: not given */
} TtoTrain;

/* Read and check a train file (TTOBench v1.5's fields, each known; the three above checked).
 * Returns 0, or -1 with err "FILE: path: message". */
int tto_read_train(TtoTrain *t, const char *path, EdError *err);

#endif
