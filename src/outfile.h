/* outfile.h — a file a command writes for the user (a trace, a script, an export): whole
 * or not at all, and only where a file may go (issue 28).
 *
 * A regular file (or a new one) is written to a temporary file made with O_EXCL (mkstemp) in
 * the target's own directory and renamed over it when complete, so a full disk or a killed
 * process leaves the old file as it was, and a link planted at a guessable temporary name is
 * never followed.  The new file keeps the mode of the one it replaces.  Refused (errno, and
 * outfile_error's words): a symbolic link (never followed into replacing a file elsewhere;
 * OUTFILE_FORCE replaces the link itself), a read-only file (OUTFILE_FORCE replaces it), a
 * FIFO, a device or a socket, a directory, and any path in /dev, /proc or /sys.  "-" and
 * /dev/stdout write to the standard output as it is.
 */
#ifndef ED_OUTFILE_H
#define ED_OUTFILE_H

#include "err.h"

#include <stdio.h>

typedef struct OutFile {
    FILE *fp;
    char  path[ED_ERR_FILE]; /* where it ends up (a link resolved) */
    char  tmp[ED_ERR_FILE + 32]; /* the temporary file, "" when written directly */
    char  why[160];          /* why outfile_open refused, "" when it did not */
} OutFile;

#define OUTFILE_FORCE 1 /* replace a read-only file, or a symbolic link itself (--force) */

/* Open path for writing as above.  Returns 0 with o->fp, or -1 with errno set and
 * outfile_error(o) saying why.  outfile_open is outfile_open_flags with no flags. */
int outfile_open(OutFile *o, const char *path);
int outfile_open_flags(OutFile *o, const char *path, int flags);
/* Why the last outfile_open of o failed (its words, else errno's). */
const char *outfile_error(const OutFile *o);

/* Close it: flushed, checked and (when not direct) renamed into place.  Returns 0, or -1
 * with errno set when anything did not reach the disk (the temporary file removed, the
 * old file untouched). */
int outfile_close(OutFile *o);

/* Give up: close and remove the temporary file (a direct one is closed). */
void outfile_abort(OutFile *o);

#endif
