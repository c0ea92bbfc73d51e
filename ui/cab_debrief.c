/* cab_debrief.c — the cab's debrief: the driver's rows against the ghost's plan, section by
 * section between timing points (src/debrief.h does the comparison; no curses here). */
#include "cab.h"

#include "../src/coach.h"

#include <stdlib.h>

void cab_debrief_free(Cab *c)
{
    free(c->plan_pts);
    free(c->debrief);
    c->plan_pts = NULL;
    c->debrief = NULL;
    c->nplan_pts = c->ndebrief = 0;
    c->worst = -1;
    c->habit_text[0] = '\0';
}

/* The run's most costly habit (issue 29): the whole line driven to its end against the plan,
 * priced on a simulation of its own (the cab's is the run's and stays as it is). */
static void cab_habit(Cab *c, const DrivePt *drv, int nd)
{
    const Line *l = c->sim.m.line;
    if (c->aborted || c->part_from != 0 || c->part_to != l->nstations - 1 || c->nplan_pts < 2 || nd < 2)
        return;
    Sim sim;
    EdError err;
    if (sim_init(&sim, l, c->sim.m.stock, &c->sim.m.opt, &err) < 0)
        return;
    RunCoach rc;
    char why[200];
    if (coach_run(&sim, drv, nd, c->sim.s.fuel_l, c->plan_pts, c->nplan_pts, c->plan.fuel_l, &rc, why, sizeof why) == 0)
        coach_worst_text(&rc, c->habit_text, sizeof c->habit_text);
    sim_free(&sim);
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
        cab_habit(c, drv, nd);
    }
    free(drv);
}
