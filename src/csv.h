/* csv.h — a small, bounded, streaming CSV reader for the docs/formats.md formats.
 *
 * Rules: UTF-8 text; an optional BOM; LF or CRLF line ends; a header row with
 * column names; `#` starts a comment line; blank lines are ignored; fields are
 * separated by commas, may be double-quoted ("" is a quote inside quotes) and are
 * trimmed of surrounding blanks.  A line longer than CSV_MAX_LINE bytes, a NUL
 * byte, an unterminated quote, or a row with a different field count from the
 * header is an error.  Comment lines of the form `# key = value` are kept as
 * metadata (see csv_meta).  Memory is bounded: one line at a time.
 */
#ifndef ED_CSV_H
#define ED_CSV_H

#include "err.h"

#define CSV_MAX_LINE   4096
#define CSV_MAX_FIELDS 64
#define CSV_MAX_META   32

typedef struct CsvReader CsvReader;

/* Open path and read up to and including the header row.
 * Returns a reader, or NULL with err filled (missing file, empty file, bad header). */
CsvReader *csv_open(const char *path, EdError *err);

/* Open path, read it with rows(ctx, r, path, err), close it: rows' result (0, or -1 with err;
 * -1 with err when path cannot be opened). */
typedef int (*CsvRowsFn)(void *ctx, CsvReader *r, const char *path, EdError *err);
int csv_read_with(const char *path, CsvRowsFn rows, void *ctx, EdError *err);

/* Close and free; NULL is accepted. */
void csv_close(CsvReader *r);

/* Index of column `name` in the header, or -1 when absent. */
int csv_col(const CsvReader *r, const char *name);

/* Look up the columns names[0..n-1]; fill idx[]. Returns 0, or -1 with
 * "FILE:LINE: missing column 'x'" (LINE = the header line). */
int csv_require(const CsvReader *r, const char *const *names, int *idx, int n, EdError *err);

/* Advance to the next data row. Returns 1 for a row, 0 at end of file, -1 on error. */
int csv_next(CsvReader *r, EdError *err);

/* Field idx of the current row (trimmed, unquoted); "" when idx < 0. */
const char *csv_field(const CsvReader *r, int idx);

/* Parse field idx as a finite number into *out. Returns 0, or -1 with
 * "FILE:LINE: column 'col' is not a number: 'text'". */
int csv_number(const CsvReader *r, int idx, double *out, EdError *err);

/* Line number (1-based) of the current row. */
int csv_line(const CsvReader *r);

/* Path the reader was opened with. */
const char *csv_path(const CsvReader *r);

/* Value of a `# key = value` comment seen so far (before the current row), or NULL. */
const char *csv_meta(const CsvReader *r, const char *key);

/* Line number of that comment, 0 when absent. */
int csv_meta_line(const CsvReader *r, const char *key);

/* That comment's value copied into dst (size n) when present: its line number, or 0 (dst untouched). */
int csv_meta_copy(const CsvReader *r, const char *key, char *dst, size_t n);

/* Parse a whole string as a finite double. Returns 0 or -1. */
int csv_parse_double(const char *s, double *out);

/* Fold the canonical form of what this reader parses in path into the FNV-1a 64
 * hash *h (fnv.h): the columns cols[0..ncols-1] in that order, then each data row's
 * cells in that order, a cell that is a number (csv_parse_double) as "%.17g", else
 * its text (trimmed, unquoted).  So line ends, a BOM, comment and blank lines,
 * quoting, blanks around fields, the order of columns and columns the loader does
 * not read leave the hash as it is; a changed value changes it.
 * Returns 0, or -1 with err (the reader's message). */
int csv_hash_canonical(const char *path, const char *const *cols, int ncols, unsigned long long *h, EdError *err);

#endif
