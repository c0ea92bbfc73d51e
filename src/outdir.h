/* outdir.h — a directory a command writes for the user (an imported line, a fitted stock):
 * whole or not at all, beside outfile.h's files (issue 30).
 *
 * The files go into a temporary directory made with mkdtemp beside the target
 * (PARENT/.BASE.TAGXXXXXX, the parent made when missing); outdir_commit renames it onto the
 * target: a new or empty one at once, an existing one (OUTDIR_REPLACE) moved aside first
 * (PARENT/.BASE.old-PID), removed after and put back when the rename fails.  A full disk or a
 * killed process leaves the target as it was. */
#ifndef ED_OUTDIR_H
#define ED_OUTDIR_H

#include "err.h"

typedef struct OutDir {
    char path[ED_ERR_FILE];   /* the target, as given */
    char parent[ED_ERR_FILE]; /* the directory that holds it */
    char base[ED_ERR_FILE];   /* its last name */
    char work[ED_ERR_FILE];   /* the temporary directory, "" when none */
} OutDir;

#define OUTDIR_KEEP_MODE 1 /* outdir_begin: the mode of the existing target, else the umask's */
#define OUTDIR_REPLACE   1 /* outdir_commit: an existing target is replaced (else the rename refuses it) */

/* The temporary directory beside dir (tag names it: "import-", "tmp"), mode 0777 less the umask
 * (mkdtemp's 0700 undone), or with OUTDIR_KEEP_MODE the mode of the directory dir when there
 * is one.  Returns 0 with d->work, or -1 with err. */
int outdir_begin(OutDir *d, const char *dir, const char *tag, int flags, EdError *err);

/* Rename d->work onto the target (see above; clean(old) removes the replaced one).  Returns 0,
 * or -1 with err (d->work still there: outdir_abort it). */
int outdir_commit(OutDir *d, int flags, void (*clean)(const char *dir), EdError *err);

/* Give up: clean(d->work) when there is one. */
void outdir_abort(OutDir *d, void (*clean)(const char *dir));

/* The regular files of dir removed, then dir: a flat directory's clean. */
void outdir_remove_flat(const char *dir);

#endif
