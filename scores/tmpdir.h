/* tmpdir.c — a private temporary directory for scratch SQLite files (a server's store copied
 * in to be imported, a pending run checked by importing it): made under $TMPDIR (an absolute
 * path) or /tmp, 0700, and removed whole with whatever SQLite left beside the files (-wal,
 * -shm, -journal), so nothing is left behind in the temporary directory. */
#ifndef ED_TMPDIR_H
#define ED_TMPDIR_H

#include <stddef.h>

/* Makes $TMPDIR/ecodrive-STEM-XXXXXX (or /tmp/…) into dir (n bytes). 0, or -1 with errno set. */
int tmpdir_make(char *dir, size_t n, const char *stem);
/* Removes every file in dir, then dir (a directory tmpdir_make made; no subdirectories). */
void tmpdir_remove(const char *dir);

#endif
