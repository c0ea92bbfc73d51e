/* line_import.h — the one import pipeline every importer feeds (TTOBench: tto_import.h,
 * railML: railml.h): a Line made in memory from the user's file, with its stations at
 * placeholder times, becomes a docs/formats.md line directory —
 *   written into a temporary directory beside --out (outdir.h, line_write.h),
 *   its timetable sized by the flatout driver (+ a margin per section, rounded up to 15 s, as
 *   the shipped lines: tools/retime.py), unless the source gave one (a TTOBench journey),
 *   checked with line_load and a flatout run (finished, every stop made, on time),
 *   a README.md added by the importer, then renamed onto --out (an earlier import replaced).
 * A row the line loader refuses is reported at the place in the user's file it came from (the
 * importer's ImportWhereFn), never at the temporary directory. */
#ifndef ED_LINE_IMPORT_H
#define ED_LINE_IMPORT_H

#include "err.h"
#include "line.h"
#include "sim.h"
#include "stock.h"

/* the first words of an imported line.ini: "; imported by ecodrive import FORMAT from FILE" */
#define IMPORT_MARK_PREFIX "; imported by ecodrive import "
/* the TTOBench track file an import keeps beside the line (tto_import.c, tto_export.c) */
#define IMPORT_TTO_SOURCE "ttobench.json"

typedef struct ImportOptions {
    double margin_pct; /* running time per section = flatout's × (1 + margin/100), rounded up to 15 s (7) */
    double depart_s;   /* the origin's departure, s after midnight (08:00:00) */
    double dwell_s;    /* dwell at every intermediate stop (30 s, the engine's shortest) */
    double piece_m;    /* a clothoid is cut into constant-radius pieces of at most this (10 m) */
    const char *format; /* the import's format, named in line.ini's first line ("ttobench"; railml.c: "railml") */
    const char *journey; /* a TTOBench journey of the track (v1.5: timing windows), NULL: none — its stops
                          * and timing points are the line's stations and their times the timetable
                          * (the window's latest arrival, its earliest departure), from depart_s */
} ImportOptions;

void import_defaults(ImportOptions *o);

typedef struct ImportReport {
    char   id[128];
    double length_km, alt_min_m, alt_max_m, limit_min_kmh, limit_max_kmh;
    int    nstops, nlimits, ngradients, ncurve_sections, nclothoids, ncurve_rows, ntunnels;
    int    journey_skipped; /* a journey's points with only speed constraints (not carried) */
    double fastest_s;                      /* the flatout driver with the shortest dwells: what the timetable is sized on */
    double flatout_time_s, flatout_fuel_l; /* the flatout driver on the timetable made (waits for departures) */
    double scheduled_s;                    /* the timetable's terminus arrival − origin departure */
    int    replaced;                       /* DIR held an earlier import, now replaced */
} ImportReport;

/* DIR is writable for an import of format ("ttobench", "railml": the refusal names it): absent,
 * empty, or an earlier import of either format (line.ini's first line says so and it holds
 * only the files an import writes, each a regular file).  Returns 0 (*earlier = 1 for an
 * earlier import), or -1 with err saying why not. */
int import_out_ok(const char *dir, const char *format, int *earlier, EdError *err);

/* Stop i of the n stops of an imported line: at km (the last at length_km, the terminus), a
 * stop, arriving (but the origin) and departing (but the terminus) at depart_s: the timetable
 * is sized afterwards.  The name is the caller's. */
void import_stop_station(LineStation *s, int i, int n, double km, double length_km, double depart_s);

/* readme(ctx, dir, line, src name, report): README.md (and any file of the importer's own) into
 * the directory dir. */
typedef int (*ImportReadmeFn)(void *ctx, const char *dir, const Line *l, const char *src, const ImportReport *r,
                              EdError *err);
/* where(ctx, file, row, loc, n): the place in the user's input that data row `row` (0 the first
 * after the header) of the made file came from (row -1: line.ini, the line as a whole), as an
 * error's prefix ("T.xml:12", "T.json: stops.values[3]"); 1 when known, else 0 (the error then
 * names the input and the made file's row). */
typedef int (*ImportWhereFn)(void *ctx, const char *file, int row, char *loc, size_t n);

typedef struct ImportSource {
    const char    *path;   /* the user's file */
    ImportReadmeFn readme;
    ImportWhereFn  where;
    void          *ctx;    /* theirs */
} ImportSource;

/* The pipeline (above): line mem (stations with placeholder times) from src as out_dir, with
 * stock st and options opt, io.  mem stays the caller's (its times are set).  Fills the
 * report's length, altitude, limit and flatout figures.  On any failure nothing is left at
 * out_dir that was not there before.  Returns 0, or -1 with err. */
int import_line(Line *mem, const ImportSource *src, const char *out_dir, const Stock *st, const SimOptions *opt,
                const ImportOptions *io, ImportReport *rep, EdError *err);

/* An importer's reading of its user's file (the pipeline's first step): from the file at path,
 * line mem (stations at placeholder times) and the report's counts and id.  ctx is the
 * importer's (its ImportSource's ctx).  0, or -1 with err and nothing of mem to free. */
typedef int (*ImportReadFn)(void *ctx, const char *path, const ImportOptions *io, Line *mem, ImportReport *rep,
                            EdError *err);

/* What import_file gives an importer's steps as their ctx: the importer's own data (what it
 * reads the file into), the options (format set), the stock and the user's file. */
typedef struct ImportCtx {
    void                *data;
    const ImportOptions *io;
    const Stock         *st;
    const char          *path;
} ImportCtx;

/* An importer: its format's name (io->format), its steps, each given an ImportCtx, and what it
 * reads the file into (data_size bytes, zeroed; data_free frees what read left in it, even
 * when reading failed).  railml.h and tto_import.h give theirs. */
typedef struct ImportKind {
    const char    *format;
    ImportReadFn   read;
    ImportReadmeFn readme;
    ImportWhereFn  where;
    size_t         data_size;
    void (*data_free)(void *data);
} ImportKind;

/* A whole import of the file at path as out_dir with importer k, io as given but its format
 * k's: the report zeroed, out_dir checked before anything is read (import_out_ok: no reading a
 * file for nothing), read, then import_line; mem and the importer's data freed.  Returns 0, or
 * -1 with err. */
int import_file(const ImportKind *k, const char *path, const char *out_dir, const Stock *st, const SimOptions *opt,
                const ImportOptions *io, ImportReport *rep, EdError *err);

#endif
