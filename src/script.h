/* script.h — driving scripts (`km,notch`, docs/formats.md) and the controller that plays them.
 *
 * A row sets the control from its km on; rows apply in file order as the head
 * reaches their km.  A row at the same km as the row before it waits until the
 * train has come to rest (and served any dwell): a stop is a brake row followed by
 * a traction row at the same km.
 */
#ifndef ED_SCRIPT_H
#define ED_SCRIPT_H

#include "err.h"
#include "sim.h"

typedef struct ScriptRow { double km, notch; } ScriptRow;

typedef struct Script {
    char       path[ED_ERR_FILE];
    ScriptRow *rows;
    int        n;
    char       line_id[128], stock_id[128]; /* from `# line =` / `# stock =`, "" when absent */
    int        line_id_line, stock_id_line; /* where they were written */
} Script;

/* Load a script; brake positions may go down to -max_brake. Returns 0 or -1 with err. */
int  script_load(Script *sc, const char *path, double max_brake, EdError *err);
void script_free(Script *sc);

/* Write rows as a script file (with line/stock comments). Returns 0 or -1 with err.
 * Written to a temporary file and renamed, so a failure leaves no half file. */
int  script_write(const char *path, const ScriptRow *rows, int n, const char *line_id,
                  const char *stock_id, const char *comment, EdError *err);

typedef struct ScriptCtl {
    const Script *sc;
    int           next;
    double        notch;
} ScriptCtl;

/* A controller playing sc; ctl must outlive it. */
Controller script_controller(ScriptCtl *ctl, const Script *sc);

/* Check a `# line = id` / `# stock = id` claim in path against the ids in use.
 * Returns 0, or -1 with "FILE:LINE: recorded on line X, not Y". */
int check_claim(const char *path, int claim_line, const char *what, const char *claimed, const char *actual,
                EdError *err);

#endif
