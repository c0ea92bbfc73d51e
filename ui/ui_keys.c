/* ui_keys.c — the key tables: every key the cab knows, its action, and its help line.
 * The help overlay is drawn from these tables, so a key cannot be undocumented. */
#include "ui.h"

#include "cab_save.h"

#include <stdio.h>

/* The controller keys: the notch (or brake position, below 0) each sets from the present one p.
 * Up from a brake position releases it by 0.5; the brake keys go by 0.5 down to the stock's
 * full brake bmax. */
static double notch_after(int key, double p, double bmax)
{
    switch (key) {
    case KEY_UP:
    case 'a':
        return p < 0 ? p + 0.5 : p + 1;
    case KEY_DOWN:
    case 'z':
        return p > 0 ? p - 1 : p - 0.5;
    case 'b':
    case KEY_RIGHT:
        return p > 0 ? -0.5 : p - 0.5;
    case KEY_LEFT:
        return p < 0 ? p + 0.5 : p;
    case 'x':
        return -bmax;
    case 'c':
        return 0;
    default: /* '0' … '6' */
        return key - '0';
    }
}

static int act_notch(Cab *c, int key)
{
    cab_set_notch(&c->run, notch_after(key, c->run.notch, c->run.sim.m.stock->brake_max_position));
    return UI_REDRAW;
}

/* time faster ('+', '=') or slower ('-') */
static int act_time(Cab *c, int key)
{
    cab_set_compression(&c->run, c->run.comp_idx + (key == '-' ? -1 : 1));
    cab_say(&c->screen, "time x%d", cab_compressions[c->run.comp_idx]);
    return UI_REDRAW;
}

/* Space and p: pause / go on; Ctrl-S (19) pause, Ctrl-Q (17) go on */
static int act_pause(Cab *c, int key)
{
    int on = key == 19 ? 1 : key == 17 ? 0 : !c->run.paused;
    cab_set_paused(&c->run, on);
    cab_say(&c->screen, "%s", key == 19 ? "paused (Ctrl-Q or Space goes on)" : on ? "paused" : "running");
    return UI_REDRAW;
}

static int act_skip(Cab *c, int key)
{
    (void)key;
    cab_skip(c);
    return UI_REDRAW;
}

static int act_export(Cab *c, int key)
{
    (void)key;
    cab_export(c);
    return UI_REDRAW;
}

static int act_ghost(Cab *c, int key)
{
    (void)key;
    if (!c->das.ghost_ok) {
        cab_say(&c->screen, "no ghost: %s", c->das.ghost_why);
        return UI_REDRAW;
    }
    cab_say(&c->screen, "ghost %s", cab_ghost_toggle(&c->das) ? "shown" : "hidden");
    return UI_REDRAW;
}

/* the overlays: q asks whether to quit, the help keys show the help or close it */
static int act_overlay(Cab *c, int key)
{
    cab_set_overlay(&c->screen, key == 'q' ? CAB_OV_QUIT : c->screen.overlay == CAB_OV_HELP ? CAB_OV_NONE : CAB_OV_HELP);
    return UI_REDRAW;
}

static int act_redraw(Cab *c, int key)
{
    (void)c;
    (void)key;
    clearok(curscr, TRUE);
    return UI_REDRAW;
}

static int act_graph_next(Cab *c, int key)
{
    (void)key;
    cab_set_graph(&c->screen, (c->screen.graph + 1) % 5);
    return UI_REDRAW;
}

static int act_graph_direct(Cab *c, int key)
{
    cab_set_graph(&c->screen, key == 'a' ? 4 : key - '1');
    return UI_REDRAW;
}

/* The timing-point table of the results: Up/Down one, PgUp/PgDn a page, Home/End. */
static int act_scroll(Cab *c, int key)
{
    int vis = ui_results_rows(c), n = c->run.part_to - c->run.part_from + 1, max = n - vis > 0 ? n - vis : 0;
    int page = vis > 1 ? vis - 1 : 1, v = c->screen.res_scroll;
    v = key == KEY_UP ? v - 1 : key == KEY_DOWN ? v + 1 : key == KEY_PPAGE ? v - page : key == KEY_NPAGE ? v + page
        : key == KEY_HOME ? 0 : max;
    cab_set_scroll(&c->screen, v < 0 ? 0 : v > max ? max : v);
    return UI_REDRAW;
}

static int act_quit_now(Cab *c, int key)
{
    (void)c;
    (void)key;
    return UI_QUIT;
}

const UiKey ui_drive_keys[] = {
    {KEY_UP, act_notch, "Up  a", "notch up (from a brake: release 0.5)"},
    {'a', act_notch, NULL, NULL},
    {KEY_DOWN, act_notch, "Down  z", "notch down (below 0: brake 0.5 more)"},
    {'z', act_notch, NULL, NULL},
    {'0', act_notch, "0 … 6", "notch directly (0 = idle, coast)"},
    {'1', act_notch, NULL, NULL},
    {'2', act_notch, NULL, NULL},
    {'3', act_notch, NULL, NULL},
    {'4', act_notch, NULL, NULL},
    {'5', act_notch, NULL, NULL},
    {'6', act_notch, NULL, NULL},
    {'b', act_notch, "b  Right", "brake 0.5 more (down to -4)"},
    {KEY_RIGHT, act_notch, NULL, NULL},
    {KEY_LEFT, act_notch, "Left", "brake 0.5 less"},
    {'x', act_notch, "x", "full brake (-4)"},
    {'c', act_notch, "c", "coast (notch 0, brake released)"},
    {'+', act_time, "+  =", "time faster: 1 2 4 8 16 32 64 x"},
    {'=', act_time, NULL, NULL},
    {'-', act_time, "-", "time slower"},
    {' ', act_pause, "Space  p", "pause / go on"},
    {'p', act_pause, NULL, NULL},
    {19, act_pause, "Ctrl-S  Q", "pause (Ctrl-S), go on (Ctrl-Q)"},
    {17, act_pause, NULL, NULL},
    {'n', act_skip, "n", "skip to the next event (limit, gradient, station, braking point, advice)"},
    {'g', act_ghost, "g", "ghost of the fuel-optimal plan: show / hide"},
    {'e', act_export, "e", "export the trace CSV so far (--trace FILE, or ./ecodrive-LINE-T.csv)"},
    {'h', act_overlay, "h  ?  F1", "this help (any key closes it; letters in either case)"},
    {'?', act_overlay, NULL, NULL},
    {KEY_F(1), act_overlay, NULL, NULL},
    {'q', act_overlay, "q", "quit: y now (kept as aborted), r end here + results, s save (drive --resume)"},
    {12, act_redraw, "Ctrl-L", "redraw the screen"},
    {0, NULL, NULL, NULL},
};

const UiKey ui_result_keys[] = {
    {KEY_DOWN, act_scroll, "Up Down PgUp PgDn", "scroll the timing points (Home, End)"},
    {KEY_UP, act_scroll, NULL, NULL},
    {KEY_NPAGE, act_scroll, NULL, NULL},
    {KEY_PPAGE, act_scroll, NULL, NULL},
    {KEY_HOME, act_scroll, NULL, NULL},
    {KEY_END, act_scroll, NULL, NULL},
    {'\t', act_graph_next, "Tab", "next graph (time-distance, speed, notch, fuel, all four)"},
    {'1', act_graph_direct, "1 … 4", "show one graph"},
    {'2', act_graph_direct, NULL, NULL},
    {'3', act_graph_direct, NULL, NULL},
    {'4', act_graph_direct, NULL, NULL},
    {'a', act_graph_direct, "a", "all four graphs (on a large window)"},
    {'e', act_export, "e", "export the trace CSV"},
    {'h', act_overlay, "h  ?  F1", "this help"},
    {'?', act_overlay, NULL, NULL},
    {KEY_F(1), act_overlay, NULL, NULL},
    {'q', act_quit_now, "q", "quit (the run is already recorded)"},
    {12, act_redraw, "Ctrl-L", "redraw the screen"},
    {0, NULL, NULL, NULL},
};

int ui_dispatch(Cab *c, int key)
{
    if (key == KEY_RESIZE)
        return UI_REDRAW;
    /* the start screen holds the clock until the first driving key: help (and closing it) is not one */
    int helpkey = key == 'h' || key == 'H' || key == '?' || key == KEY_F(1) || c->screen.overlay == CAB_OV_HELP;
    if (!helpkey)
        cab_set_hold(&c->run, CAB_HOLD_START, 0);
    if (c->screen.overlay == CAB_OV_QUIT) {
        cab_set_overlay(&c->screen, CAB_OV_NONE);
        if (key == 'y' || key == 'Y')
            return UI_QUIT;
        if (key == 'r' || key == 'R') {
            cab_end(c, 1);
            cab_record(c);
        } else if (key == 's' || key == 'S') {
            EdError err;
            if (cab_save(c, &err) == 0)
                return UI_QUIT; /* saved, not recorded: drive --resume goes on with it */
            cab_say(&c->screen, "NOT saved: %.140s", err.msg);
        } else {
            cab_say(&c->screen, "go on driving");
        }
        return UI_REDRAW;
    }
    if (c->screen.overlay == CAB_OV_HELP) {
        cab_set_overlay(&c->screen, CAB_OV_NONE);
        return UI_REDRAW;
    }
    const UiKey *t = c->run.phase == CAB_RESULTS ? ui_result_keys : ui_drive_keys;
    /* letters in either case (Caps Lock): the table's lower-case key */
    int lk = key >= 'A' && key <= 'Z' ? key - 'A' + 'a' : key;
    for (; t->fn; t++)
        if (t->key == lk)
            return t->fn(c, lk);
    return UI_OK;
}
