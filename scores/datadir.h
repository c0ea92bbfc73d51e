/* datadir.h — where ecodrive keeps a user's data: $XDG_DATA_HOME/ecodrive when
 * that is set to an absolute path (the XDG spec: a relative one is ignored), else
 * $HOME/.local/share/ecodrive.  The one home of
 * that rule: the default score store, the pending-run fallback and the cab's
 * aborted runs all start from it (each keeps its own answer for "neither set"). */
#ifndef ED_DATADIR_H
#define ED_DATADIR_H

#include <stddef.h>

/* The data directory, with "/sub" appended when sub is not NULL, into buf.
 * Creates nothing.  Returns 0, -1 when neither $XDG_DATA_HOME nor $HOME is set,
 * -2 when the path does not fit in n bytes. */
int ed_data_dir(char *buf, size_t n, const char *sub);

#endif
