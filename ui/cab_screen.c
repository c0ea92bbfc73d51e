/* cab_screen.c — the cab's screen part (ui/cab_screen.h): status, overlay, graph, scroll, the
 * brake gauges.  No curses. */
#include "cab_screen.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void cab_screen_init(CabScreen *s)
{
    memset(s, 0, sizeof *s);
    s->overlay = CAB_OV_NONE;
    s->gauge_t_s = NAN; /* the brake gauges at the control's values on the first frame */
}

void cab_say(CabScreen *s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(s->status, sizeof s->status, fmt, ap);
    va_end(ap);
}

void cab_set_overlay(CabScreen *s, CabOverlay overlay) { s->overlay = overlay; }

void cab_set_graph(CabScreen *s, int graph) { s->graph = graph; }

void cab_set_scroll(CabScreen *s, int first_row) { s->res_scroll = first_row; }

void cab_brake_gauges(CabScreen *s, const CabRun *r)
{
    double pmax = r->sim.m.stock->brake_max_position;
    double p = r->notch < 0 && pmax > 0 ? fmin(1.0, -r->notch / pmax) : 0;
    double bc = CAB_BC_MAX_BAR * p, bp = CAB_BP_RELEASE_BAR - (CAB_BP_RELEASE_BAR - CAB_BP_FULL_BAR) * p;
    double t = r->sim.s.t_s;
    if (isnan(s->gauge_t_s) || t < s->gauge_t_s) {
        s->bc_bar = bc;
        s->bp_bar = bp;
    } else {
        double k = 1.0 - exp(-(t - s->gauge_t_s) / CAB_BRAKE_TAU_S);
        s->bc_bar += (bc - s->bc_bar) * k;
        s->bp_bar += (bp - s->bp_bar) * k;
    }
    s->gauge_t_s = t;
}
