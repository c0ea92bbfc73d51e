/* ui_loop.c — one turn of the cab's loop, shared by `drive` and the benchmark:
 * update the model when due, record a finished run, draw only when what the screen
 * shows has changed. (Reading the key is the caller's: getch with a timeout.) */
#include "ui.h"

#include <math.h>
#include <stdio.h>

/* What the screen shows, folded into one number: the loop redraws when it changes. */
unsigned long ui_display_key(const Cab *c)
{
    unsigned long h = 1469598103UL;
#define MIX(v) (h = (h ^ (unsigned long)(long)(v)) * 1099511UL)
    MIX(floor(cab_speed_kmh(&c->run) * 10));
    MIX(floor(cab_clock_s(&c->run)));
    MIX(floor(cab_km(&c->run) * 100));
    MIX(c->run.nrows);
    MIX(c->run.sim.nevents);
    MIX(c->run.notch * 2);
    MIX(c->run.comp_idx);
    MIX(c->run.paused);
    MIX(c->run.hold);
    MIX(c->run.phase);
    MIX(c->screen.overlay);
    MIX(c->screen.graph);
    MIX(c->screen.res_scroll);
    MIX(c->das.ghost_on);
    MIX(c->das.replans);
    for (const char *p = c->screen.status; *p; p++)
        MIX(*p);
#undef MIX
    return h;
}

void ui_tick_start(UiTick *t, double now_s)
{
    t->last_s = now_s;
    t->shown = 0;
    t->dirty = 1;
    t->frames = 0;
}

int ui_tick(UiTick *t, const Ui *ui, Cab *c, double now_s)
{
    /* a window too small to show the cab holds the clock */
    int small = COLS < UI_MIN_COLS || LINES < UI_MIN_ROWS;
    if (!small && (c->run.hold & CAB_HOLD_SMALL) && c->run.phase == CAB_DRIVING && !c->run.paused) {
        cab_set_paused(&c->run, 1); /* back from a small window: paused, not running on at once */
        cab_say(&c->screen, "paused while the window was small (Space goes on)");
    }
    cab_set_hold(&c->run, CAB_HOLD_SMALL, small);
    /* after any stall (a slow frame, the process stopped, a blocked terminal) no more than
     * one frame's worth of time is caught up */
    double dt = now_s - t->last_s;
    cab_advance(c, dt < UI_MAX_FRAME_S ? dt : UI_MAX_FRAME_S);
    /* the driver has left the plan: re-plan from here between this frame's step and its
     * drawing (bounded, ≤ 50 ms: make bench); the wall time it takes is the next frame's */
    if (cab_replan_due(&c->das, &c->run, cab_held(c)))
        cab_replan(&c->das, &c->run);
    else
        cab_replan_prepare(&c->das, &c->run); /* the next segment's re-plan, a slice at a time */
    t->last_s = now_s;
    if (c->run.phase == CAB_RESULTS && !c->out.recorded) {
        cab_record(c);
        t->dirty = 1;
    }
    unsigned long key = ui_display_key(c);
    if (!t->dirty && key == t->shown)
        return 0;
    cab_advise(&c->das, &c->run);
    cab_note_shown(&c->das, &c->run);
    cab_brake_gauges(&c->screen, &c->run);
    ui_draw(ui, c);
    wnoutrefresh(stdscr);
    doupdate();
    t->shown = key;
    t->dirty = 0;
    t->frames++;
    return 1;
}
