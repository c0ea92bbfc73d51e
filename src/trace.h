/* trace.h — the trace CSV of a run: one row per distance step, Table 4 of 003
 * under the SPEC §3 column names.  Written to FILE.tmp and renamed on close, so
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
} TraceWriter;

/* The SPEC §3 header line, without newline. */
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
