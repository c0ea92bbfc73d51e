/* report_walk.h — the walk of `scores report` (issue 27: the report of 10^5 runs in <= 1 s):
 * the runs by driver, each read with its timing points, events and trace, cut into sections
 * (report_run_sections), its statistics taken within the report's group (desk_stats.h), and
 * written by the caller's format (ReportFormat).  On an SQLite file with two processors, two
 * worker threads take one driver at a time each, with a connection of their own on the same
 * snapshot (store_walk_start_twins), and write into a buffer; this thread writes the buffers
 * in the listing's order and adds the statistics up in that order, so the output and every
 * sum are those of the one-thread walk, byte for byte.  Otherwise (a server, a store busy or
 * read-only here, one processor, no thread) the same walk runs here on the store's connection. */
#ifndef ED_REPORT_WALK_H
#define ED_REPORT_WALK_H

#include "desk_stats.h"
#include "report.h"
#include "store.h"

#include <stdio.h>

/* The caller's output, called in a worker thread (one driver's calls in one thread, in
 * order); it must touch nothing but out and what ctx holds read-only. */
typedef struct ReportFormat {
    void *ctx;
    /* the first run of a driver is next; d: how many drivers came before it */
    void (*driver_start)(void *ctx, FILE *out, const char *driver, int d);
    /* run r, the k-th (from 1) of its driver, in the report's group or not, and its sections;
     * r holds only the events its sections count (REPORT_SECTION_EVENTS, report.h) */
    void (*run)(void *ctx, FILE *out, const RunRecord *r, int k, int in_group, const RunSection *sec, int ns);
    /* the driver's statistics (its runs in the group) after its last run */
    void (*driver_end)(void *ctx, FILE *out, const DeskStats *drv);
} ReportFormat;

/* What the walk adds up over every driver, in the listing's order. */
typedef struct ReportTotals {
    DeskStats    all;     /* every run in the group (started by report_walk_run; free with desk_stats_free) */
    ReportTrend *trends;  /* each driver's own trend (malloc'd, ntrends) */
    int          ntrends, drivers;
} ReportTotals;

typedef struct ReportWalk ReportWalk;

/* The runs f and d select, by driver (f->by_driver must be set), in one snapshot, for threads
 * worker threads (0: report_walk_threads(); 1: none, the walk on the store's connection).
 * 0 or -1 (err). */
int  report_walk_open(Store *st, const StoreFilter *f, const StoreDates *d, int threads, ReportWalk **rw,
                      EdError *err);
int  report_walk_count(const ReportWalk *rw);
/* How many worker threads it will use (0: the walk here, on the store's connection). */
int  report_walk_workers(const ReportWalk *rw);
/* Walk every run: fmt's calls, their output into out in order; *tot filled.  0; -1 a run could
 * not be read (err; what came before is written, the driver's statistics too); -2 out of
 * memory (what came before is written). */
int  report_walk_run(ReportWalk *rw, const Stock *stock, const StoreGroup *g, const ReportFormat *fmt, FILE *out,
                     ReportTotals *tot, EdError *err);
void report_walk_close(ReportWalk *rw);

/* How many worker threads the walk uses on this machine (2 with two processors or more, else 1). */
int  report_walk_threads(void);

#endif
