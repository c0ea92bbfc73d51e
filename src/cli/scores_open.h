/* scores_open.h — the score store as a command opens it (scores_open.c): shared by `scores`
 * (cmd_scores.c) and its desk (cmd_scores_desk.c), `coach` and `plot RUN`, so that no command
 * calls into another command's file for it. */
#ifndef ED_SCORES_OPEN_H
#define ED_SCORES_OPEN_H

#include "../status.h"
#include "../../scores/store.h"

/* Open the store db (NULL: the default, store_default_path) and drain its
 * pending runs, printing any notice.  read_only (a command that only reads): a store that
 * is not there is not created ("no such score store") unless runs are pending for it, and
 * one that cannot be written (a full disk) is read read-only (store_open_readonly).
 * ED_GO_ON, or ED_FAILED after printing why. */
EdStatus scores_open(const char *db, int read_only, struct Store **st);

#endif
