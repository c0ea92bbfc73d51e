/* scores_open.c — the score store as the commands that read or change it open it (see
 * scores_open.h): scores and its desk, coach, plot RUN. */
#include "scores_open.h"

#include "../setup.h"
#include "../../scores/pending.h"

#include <errno.h>
#include <stdio.h>
#include <sys/stat.h>

EdStatus scores_open(const char *db, int read_only, Store **st)
{
    EdError err;
    char def[ED_ERR_FILE];
    const char *path = db;
    if (!path) {
        if (store_default_path(def, sizeof def, &err) < 0) {
            setup_print_error(&err);
            return ED_FAILED;
        }
        path = def;
    }
    /* a command that only reads never makes a store, but one with runs pending for it is a store to be */
    long pending = read_only ? pending_count(path) : 0;
    struct stat sb;
    int server = store_path_is_server(path), exists = server || stat(path, &sb) == 0;
    if (read_only && !exists && errno == ENOENT && pending == 0) {
        ed_fail(&err, path, 0, "no such score store");
        setup_print_error(&err);
        return ED_FAILED;
    }
    char notice[2 * ED_ERR_MSG];
    if (pending_open_and_drain(st, path, NULL, notice, sizeof notice, &err) < 0) {
        /* it cannot be written (a full disk, read-only media): a reader reads it read-only */
        EdError rerr;
        int ro = read_only && exists && !server ? store_open_readonly(st, path, &rerr) : -1;
        if (ro < 0) {
            if (ro == -2) { /* it reads, but only writing it would make it usable: both reasons */
                char both[ED_ERR_MSG];
                snprintf(both, sizeof both, "%.240s (for writing: %.240s)", rerr.msg, err.msg);
                ed_fail(&err, path, 0, "%s", both);
            }
            setup_print_error(&err);
            return ED_FAILED;
        }
        if (pending)
            fprintf(stderr, "ecodrive scores: %s opened read-only (%s): %ld pending run%s not recorded, not counted\n",
                    path, err.msg, pending, pending == 1 ? "" : "s");
        return ED_GO_ON;
    }
    if (notice[0])
        fprintf(stderr, "ecodrive scores: %s\n", notice);
    return ED_GO_ON;
}
