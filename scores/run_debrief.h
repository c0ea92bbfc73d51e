/* run_debrief.h — a stored run against the reference plan, for `scores show` and `plot RUN`
 * (scores/run_debrief.c). */
#ifndef ED_RUN_DEBRIEF_H
#define ED_RUN_DEBRIEF_H

#include "report.h"
#include "store.h"

#include "../src/debrief.h"
#include "../src/setup.h"

/* A stored run against the reference plan (issue 15), for `scores show` and
 * `plot RUN`: the run's line and stock loaded by their ids as they are now (default model
 * options, the stock's effects) when their content is still the run's, the reference plan
 * (report_reference_plan: from the store st's cache when it is there) and the run's trace as drive points (report_run_points), and the
 * sections of the one against the other (debrief_sections). */
typedef struct RunDebrief {
    RunSetup         rs;        /* valid when have_rs (free with scores_run_debrief_free) */
    int              have_rs;
    ReportRunDebrief vs;        /* the run versus its plan: report_run_debrief's (report.h) */
    char             why[400];  /* what is missing when it returns -1 */
} RunDebrief;
/* Returns 0 with everything, -1 with d->why (nothing to free then but what
 * scores_run_debrief_free frees; call it either way). */
int  scores_run_debrief(Store *st, const RunRecord *r, RunDebrief *d);
void scores_run_debrief_free(RunDebrief *d);

#endif
