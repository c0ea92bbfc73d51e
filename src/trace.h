/* trace.h — the trace CSV of a run: one row per distance step, Table 4 of Salvador Zuriaga 2016
 * under the docs/formats.md column names.  Written to FILE.tmp and renamed on close, so
 * an interrupted run never leaves half a trace under the real name. */
#ifndef ED_TRACE_H
#define ED_TRACE_H

#include "err.h"
#include "outfile.h"
#include "sim.h"

#include <stdio.h>

typedef struct TraceWriter {
    FILE   *fp;  /* out.fp */
    OutFile out; /* whole or not at all, never over a device (outfile.h) */
    int     failed;
    int     started; /* the provenance comments and the header written */
} TraceWriter;

/* Where the trace comes from ("# line = ID", "# stock = ID" of sim's line and stock; sim may be
 * NULL) and the header, once: trace_row does it before its first row and trace_close for a trace
 * with none; a writer of rows by trace_format_row calls it first. */
void trace_start(TraceWriter *w, const Sim *sim);

/* The docs/formats.md header line, without newline. */
extern const char trace_header[];

int  trace_open(TraceWriter *w, const char *path, EdError *err);
/* The same with outfile_open_flags's flags (OUTFILE_FORCE: --force). */
int  trace_open_flags(TraceWriter *w, const char *path, int flags, EdError *err);
/* SimRowFn-compatible: write one row. */
int  trace_row(void *w, const Sim *sim, const SimRow *row);
/* Write the row to any stream (used by the cab's export too). */
void trace_format_row(FILE *fp, const Sim *sim, const SimRow *row);
/* Finish: rename into place. Returns 0 or -1 with err (nothing left behind). */
int  trace_close(TraceWriter *w, EdError *err);
/* Give up: remove the temporary file. */
void trace_abort(TraceWriter *w);

#endif
