/* outfmt.h — the output conventions every JSON and CSV the program writes shares (docs/formats.md,
 * "Output conventions"): numbers as the shortest text that reads back to the same double, the
 * UTC time the command started, and the provenance comments of a written CSV. */
#ifndef ED_OUTFMT_H
#define ED_OUTFMT_H

#include <stddef.h>
#include <stdio.h>

/* The shortest text that strtod() reads back bit-equal to v, into buf (at least 32 bytes; n its
 * size): the fewest significant digits (1 … 17), written plainly (`1500`, `0.001`, `1105.8`) when the
 * decimal exponent is −5 … 16, else as `1.5e+20`; always with a '.' whatever LC_NUMERIC says.
 * −0 is "-0"; NaN and ±inf are "nan", "inf", "-inf" (JSON writers print null for them first).
 * Returns the text's length. */
int outfmt_num(char *buf, size_t n, double v);

/* Set the version the provenance comments name, and take the command's start time (the first call
 * of outfmt_started_utc does it otherwise).  main calls it once, before any thread starts. */
void outfmt_start(const char *version);
/* The version given to outfmt_start ("unknown" without). */
const char *outfmt_version(void);
/* The UTC time the command started as ISO 8601 to the second, `2026-12-24T23:01:05Z`: the clock's,
 * or SOURCE_DATE_EPOCH's (seconds since 1970, a whole number ≥ 0) when that is set, so that tests
 * and snapshots are reproducible. */
const char *outfmt_started_utc(void);
/* The same stamp of time t_s (seconds since 1970, UTC) into out[24]. */
void outfmt_utc(long long t_s, char out[24]);
/* Now (SOURCE_DATE_EPOCH when set), as outfmt_started_utc: a batch job's own start. */
void outfmt_utc_now(char out[24]);

/* The provenance comments of a CSV the program writes, before its header: `# line = L` and
 * `# stock = S` (each when not NULL nor empty), `# written by ecodrive VERSION: what` and
 * `# started_utc = …` (the command's start).  what: a few words on what the file is. */
void outfmt_provenance(FILE *fp, const char *line_id, const char *stock_id, const char *what);

#endif
