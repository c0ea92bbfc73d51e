/* cab_debrief.c — the cab's debrief: the driver's rows against the ghost's plan, section by
 * section between timing points (src/debrief.h does the comparison; no curses here). */
#include "cab.h"

#include <stdlib.h>

void cab_debrief_free(Cab *c)
{
    free(c->plan_pts);
    free(c->debrief);
    c->plan_pts = NULL;
    c->debrief = NULL;
    c->nplan_pts = c->ndebrief = 0;
    c->worst = -1;
}

void cab_debrief(Cab *c)
{
    cab_debrief_free(c);
    const Line *l = c->sim.m.line;
    DrivePt *drv = NULL;
    int nd = debrief_from_rows(c->rows, c->nrows, &drv);
    if (c->plan.npts > 0)
        c->nplan_pts = debrief_from_plan(&c->plan, &c->plan_pts);
    if (c->nplan_pts < 0)
        c->nplan_pts = 0;
    c->debrief = calloc((size_t)(l->nstations > 1 ? l->nstations - 1 : 1), sizeof *c->debrief);
    if (nd >= 0 && c->debrief) {
        c->ndebrief = debrief_sections_part(l, c->part_from, c->part_to, c->sim.m.opt.stop_tolerance_m, drv, nd,
                                            c->plan_pts, c->nplan_pts, c->debrief);
        c->worst = debrief_worst(c->debrief, c->ndebrief);
    }
    free(drv);
}
