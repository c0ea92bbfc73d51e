/* store_open.c — how a desk command opens its store (store_open.h). */
#include "store_open.h"

#include "pending.h"

#include <errno.h>
#include <stdio.h>
#include <sys/stat.h>

int store_open_for(const char *db, int read_only, Store **st, char *notice, size_t nn, EdError *err)
{
    char def[ED_ERR_FILE];
    const char *path = db;
    notice[0] = '\0';
    *st = NULL;
    if (!path) {
        if (store_default_path(def, sizeof def, err) < 0)
            return -1;
        path = def;
    }
    /* a command that only reads never makes a store, but one with runs pending for it is a store to be */
    long pending = read_only ? pending_count(path) : 0;
    struct stat sb;
    int server = store_path_is_server(path), exists = server || stat(path, &sb) == 0;
    if (read_only && !exists && errno == ENOENT && pending == 0)
        return ed_fail(err, path, 0, "no such score store");
    if (pending_open_and_drain(st, path, NULL, notice, nn, err) < 0) {
        /* it cannot be written (a full disk, read-only media): a reader reads it read-only */
        EdError rerr;
        int ro = read_only && exists && !server ? store_open_readonly(st, path, &rerr) : -1;
        if (ro < 0) {
            if (ro == -2) { /* it reads, but only writing it would make it usable: both reasons */
                char both[ED_ERR_MSG];
                snprintf(both, sizeof both, "%.240s (for writing: %.240s)", rerr.msg, err->msg);
                ed_fail(err, path, 0, "%s", both);
            }
            *st = NULL;
            return -1;
        }
        if (pending)
            snprintf(notice, nn, "%s opened read-only (%s): %ld pending run%s not recorded, not counted", path, err->msg,
                     pending, pending == 1 ? "" : "s");
        else
            notice[0] = '\0';
    }
    return 0;
}
