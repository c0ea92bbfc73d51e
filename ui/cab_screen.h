/* cab_screen.h — what the cab's screen shows besides the run and the advisory (issue 30: `Cab`
 * in parts with owners): the one-line feedback to the last key, the overlay, the results
 * screen's graph and scroll, the brake gauges.  A CabScreen is changed by ui/cab_screen.c
 * alone (the keys, the loop and the run's end call it); the drawing reads it.  No curses. */
#ifndef ED_CAB_SCREEN_H
#define ED_CAB_SCREEN_H

#include "cab_run.h"

typedef enum { CAB_OV_NONE, CAB_OV_HELP, CAB_OV_QUIT } CabOverlay;

typedef struct CabScreen {
    char       status[CAB_MSG]; /* one-line feedback to the last key */
    CabOverlay overlay;         /* an overlay holds the clock (cab_held) */
    int        graph;           /* results screen: graph shown (0…3), 4 = all */
    int        res_scroll;      /* results screen: first timing point shown in the table */
    double     bc_bar, bp_bar;  /* the brake gauges (cab_brake_gauges): cylinder, pipe */
    double     gauge_t_s;       /* sim time they were last moved to (NAN: set them to the control's) */
} CabScreen;

/* A fresh screen: no status, no overlay, the first graph, the gauges at the control's values. */
void cab_screen_init(CabScreen *s);

/* The status line (printf's format). */
void cab_say(CabScreen *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void cab_set_overlay(CabScreen *s, CabOverlay overlay);
void cab_set_graph(CabScreen *s, int graph);
void cab_set_scroll(CabScreen *s, int first_row);

/* The brake gauges (issue 26, finding 12): an INDICATOR of what an air brake would show for the
 * brake position set, not part of the physics (the engine brakes with the position's effort at
 * once, stock.ini's brake table).  Brake position p of the stock's brake_max_position pmax: the
 * cylinder aims at CAB_BC_MAX_BAR × p / pmax, the brake pipe at CAB_BP_RELEASE_BAR down to
 * CAB_BP_FULL_BAR at pmax (full brake is shown as full service), each reached with a first-order
 * lag of CAB_BRAKE_TAU_S seconds of simulated time (so the same at every speed-up).  Called once
 * a frame: moves s->bc_bar and s->bp_bar on from gauge_t_s to the run's clock now. */
#define CAB_BC_MAX_BAR     3.8
#define CAB_BP_RELEASE_BAR 5.0
#define CAB_BP_FULL_BAR    3.5
#define CAB_BRAKE_TAU_S    2.0
void cab_brake_gauges(CabScreen *s, const CabRun *r);

#endif
