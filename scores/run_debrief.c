/* run_debrief.c — a stored run against the reference plan (run_debrief.h), for `scores show`
 * and `plot RUN`; it lived in src/cli/cmd_scores.c (issue 27: the desk's arithmetic in the
 * store's rooms). */
#include "run_debrief.h"

#include "report.h"
#include "run_content.h"

#include "../src/optimize.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>


int scores_run_debrief(Store *st, const RunRecord *r, RunDebrief *d)
{
    memset(d, 0, sizeof *d);
    d->vs.worst = -1;
    if (r->trace_len < 2 * STORE_TRACE_REC) {
        snprintf(d->why, sizeof d->why, "run %.8s has no stored trace", r->id);
        return -1;
    }
    EdError err;
    if (run_content_load(&d->rs, r->line_id, r->stock_id, &err) != ED_GO_ON) {
        snprintf(d->why, sizeof d->why, "line %.60s or stock %.60s of run %.8s cannot be loaded (%.200s)", r->line_id,
                 r->stock_id, r->id, err.msg);
        return -1;
    }
    d->have_rs = 1;
    char now[17];
    int changed = run_content_changed(&d->rs.line, &d->rs.stock, r->line_hash, r->stock_hash, now);
    if (changed != RUN_CONTENT_SAME) {
        int line = changed == RUN_CONTENT_LINE;
        snprintf(d->why, sizeof d->why, "%s %.60s has changed since run %.8s (hash %s, then %s)", line ? "line" : "stock",
                 line ? r->line_id : r->stock_id, r->id, now, line ? r->line_hash : r->stock_hash);
        return -1;
    }
    /* the arithmetic is report_run_debrief's: a part run against its part's plan */
    int rc = report_run_debrief(st, r, &d->rs.line, &d->rs.stock, &d->rs.opt, &d->vs, d->why, sizeof d->why);
    return rc;
}

void scores_run_debrief_free(RunDebrief *d)
{
    if (d->have_rs)
        setup_free(&d->rs);
    report_run_debrief_free(&d->vs);
    d->have_rs = 0;
}
