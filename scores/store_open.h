/* store_open.h — how a desk command opens its store (issue 27: the policy lived in
 * src/cli/cmd_scores.c's scores_open; the command now only prints what this says). */
#ifndef ED_STORE_OPEN_H
#define ED_STORE_OPEN_H

#include "store.h"

#include <stddef.h>

/* Open the store at path (NULL: the default, store_default_path) and drain its pending runs.
 * read_only (a command that only reads): a store that is not there is not made ("no such score
 * store") unless runs are pending for it, and one that cannot be written (a full disk, read-only
 * media) is read read-only (store_open_readonly), when notice says how many pending runs were not
 * recorded.  Otherwise notice is pending_open_and_drain's ("" when nothing to say).
 * 0 with *st, or -1 with err (nothing open). */
int store_open_for(const char *path, int read_only, Store **st, char *notice, size_t n, EdError *err);

#endif
