/* scores_open.c — the score store as the commands that read or change it open it (see
 * scores_open.h): scores and its desk, coach, plot RUN. */
#include "scores_open.h"

#include "../setup.h"
#include "../../scores/store_open.h"

#include <stdio.h>

EdStatus scores_open(const char *db, int read_only, Store **st)
{
    EdError err;
    char notice[2 * ED_ERR_MSG + 600];
    if (store_open_for(db, read_only, st, notice, sizeof notice, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    if (notice[0])
        fprintf(stderr, "ecodrive scores: %s\n", notice);
    return ED_GO_ON;
}
