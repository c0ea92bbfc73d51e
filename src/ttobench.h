/* ttobench.h — TTOBench JSON (Kouzoupis, Pendharkar & Corman, Oper. Res. Forum 4:67, 2023;
 * github.com/dkouzoup/TTOBench, BSD 2-Clause) in and out.
 *
 * A TTOBench track is stops, speed limits, gradients (‰, constant per section), curvatures
 * (radius at start and end of a section, "infinity" = straight, a clothoid in between) and,
 * since v1.4, tunnels ([position, length, cross section]); positions m or km.  It has no
 * timetable, no station names and no heading.  tto_import makes a docs/formats.md line directory of
 * it, with a timetable sized by the flatout driver (+ a margin per section, as the shipped
 * lines: tools/retime.py).  tto_export_line / tto_export_stock write TTOBench track and
 * train files of a line and a stock.
 *
 * A bad file is reported as "FILE: path.to.field: message" (err->file empty, the whole text
 * in err->msg), a JSON syntax error as "FILE:LINE: message". */
#ifndef ED_TTOBENCH_H
#define ED_TTOBENCH_H

#include "err.h"
#include "line.h"
#include "sim.h"
#include "stock.h"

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

/* Read and check a track file. Returns 0, or -1 with err (nothing left allocated). */
int tto_read(TtoTrack *t, const char *path, EdError *err);
void tto_free(TtoTrack *t);

typedef struct TtoImportOptions {
    double margin_pct; /* running time per section = flatout's × (1 + margin/100), rounded up to 15 s (7) */
    double depart_s;   /* the origin's departure, s after midnight (08:00:00) */
    double dwell_s;    /* dwell at every intermediate stop (30 s, the engine's shortest) */
    double piece_m;    /* a clothoid is cut into constant-radius pieces of at most this (10 m) */
    const char *format; /* the import's format, named in line.ini's first line ("ttobench"; railml.c: "railml") */
    const char *journey; /* a TTOBench journey of the track (v1.5: timing windows), NULL: none — its stops
                          * and timing points are the line's stations and their times the timetable
                          * (the window's latest arrival, its earliest departure), from depart_s */
} TtoImportOptions;

void tto_import_defaults(TtoImportOptions *o);

typedef struct TtoImportReport {
    char   id[128];
    double length_km, alt_min_m, alt_max_m, limit_min_kmh, limit_max_kmh;
    int    nstops, nlimits, ngradients, ncurve_sections, nclothoids, ncurve_rows, ntunnels;
    int    journey_skipped; /* a journey's points with only speed constraints (not carried) */
    double fastest_s;                      /* the flatout driver with the shortest dwells: what the timetable is sized on */
    double flatout_time_s, flatout_fuel_l; /* the flatout driver on the timetable made (waits for departures) */
    double scheduled_s;                    /* the timetable's terminus arrival − origin departure */
    int    replaced;                       /* DIR held an earlier import, now replaced */
} TtoImportReport;

/* DIR is writable for an import of format ("ttobench", "railml": the refusal names it): absent,
 * empty, or an earlier import of either format (line.ini's first line says so and it holds only the files an import writes).  Returns 0 (*earlier = 1 for an
 * earlier import), or -1 with err saying why not. */
int tto_out_ok(const char *dir, const char *format, int *earlier, EdError *err);

/* Stop i of the n stops of an imported line: at km (the last at length_km, the terminus), a
 * stop, arriving (but the origin) and departing (but the terminus) at depart_s: the timetable
 * is sized afterwards.  The name is the caller's. */
void tto_stop_station(LineStation *s, int i, int n, double km, double length_km, double depart_s);

/* The track file at json_path as a line directory at out_dir: read and check it, convert it,
 * write the files into a temporary directory beside out_dir, size the timetable with the
 * flatout driver of stock st under opt, check the result with line_load and a flatout run
 * (finished, every stop made, on time), then rename it to out_dir (replacing an earlier
 * import).  On any failure nothing is left at out_dir that was not there before.
 * Returns 0 with rep, or -1 with err. */
int tto_import(const char *json_path, const char *out_dir, const Stock *st, const SimOptions *opt,
               const TtoImportOptions *io, TtoImportReport *rep, EdError *err);

/* The writer of tto_import, shared by every import (railml.c): line mem (stations with
 * placeholder times) into a temporary directory beside out_dir, the timetable sized by the
 * flatout driver, checked with line_load and a flatout run, readme(ctx, dir, line, src
 * name, report) adding README.md, then renamed to out_dir.  mem stays the caller's (its
 * times are set).  Fills the report's length, altitude, limit and flatout figures. */
typedef int (*TtoReadmeFn)(void *ctx, const char *dir, const Line *l, const char *src, const TtoImportReport *r,
                           EdError *err);
/* where(ctx, file, row, loc, n): the place in the user's input that data row `row` (0 the first
 * after the header) of the made file came from (row -1: line.ini, the line as a whole), as an
 * error's prefix ("T.xml:12", "T.json: stops.values[3]"); 1 when known, else 0 (the error then
 * names the input and the made file's row).  A row the loader refuses is reported there. */
typedef int (*TtoWhereFn)(void *ctx, const char *file, int row, char *loc, size_t n);
int tto_import_line(Line *mem, const char *src_path, const char *out_dir, const Stock *st, const SimOptions *opt,
                    const TtoImportOptions *io, TtoReadmeFn readme, TtoWhereFn where, void *readme_ctx,
                    TtoImportReport *rep, EdError *err);

/* A TTOBench track file of line l (stops = the scheduled stops; a note of what the format
 * cannot carry in metadata.description), written to path through a temporary file. */
int tto_export_line(const Line *l, const char *path, EdError *err);

/* A TTOBench train file of stock s (mass, rho, max traction force and power, brake force, max
 * speed, Davis r0 r1 r2; the note of what it cannot carry — the notch and fuel tables — in
 * metadata.description), written to path through a temporary file. */
int tto_export_stock(const Stock *s, const char *path, EdError *err);

#endif
