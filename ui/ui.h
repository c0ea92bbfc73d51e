/* ui.h — the cab's screen: the ONE header that includes curses.
 *
 * The loop (cmd_drive.c) is htop's three phases: update the model when due
 * (cab_advance), draw only when something changed (ui_draw), read a key with a
 * timeout and dispatch it through a table of actions (ui_keys.c) that return
 * reaction flags.  Nothing under src/ includes this file.
 */
#ifndef ED_UI_H
#define ED_UI_H

#ifndef NCURSES_WIDECHAR
#define NCURSES_WIDECHAR 1
#endif
#include <curses.h>

#include "cab.h"

/* Smallest screen the cab is drawn on; below it a notice asks for a bigger window. */
#define UI_MIN_COLS 80
#define UI_MIN_ROWS 24
/* The most wall time one turn of the loop serves (s): a stall is not caught up. */
#define UI_MAX_FRAME_S 0.1

/* Colour pairs (used only when the terminal has colours). */
enum { UI_C_NORMAL = 1, UI_C_GOOD, UI_C_BAD, UI_C_WARN, UI_C_TITLE, UI_C_DIM, UI_C_S1, UI_C_S2, UI_C_S3, UI_C_S4,
       UI_C_BANNER_BAD };

/* What the terminal can do; set once by ui_setup, passed to every draw. */
typedef struct Ui {
    int color;  /* 1 when the colour pairs are set up */
    int utf8;   /* 1 when the locale is UTF-8: block digits, braille graphs */
} Ui;

/* Reaction flags returned by actions (htop's Htop_Reaction). */
enum { UI_OK = 0, UI_REDRAW = 1, UI_QUIT = 2 };

typedef int (*UiAction)(Cab *c, int key);

typedef struct UiKey {
    int         key;     /* curses key code or character */
    UiAction    fn;
    const char *label;   /* for the help overlay, NULL = listed with the row before */
    const char *help;
} UiKey;

/* The key tables, terminated by {0}: driving and the results screen. */
extern const UiKey ui_drive_keys[];
extern const UiKey ui_result_keys[];

/* Dispatch one key for the current phase and overlay; returns reaction flags. */
int ui_dispatch(Cab *c, int key);

/* After initscr/newterm: modes, colours, UTF-8 detection (ui/draw.c, with the drawing
 * primitives below it declares). */
void ui_setup(Ui *ui);

/* Draw the whole screen for the cab's phase and overlay into stdscr (no refresh). */
void ui_draw(const Ui *ui, const Cab *c);

/* One turn of the loop (ui_loop.c): cab_advance by the wall time since the last
 * turn, record a finished run, redraw when ui_display_key changed or dirty is set.
 * Returns 1 when it drew a frame. */
typedef struct UiTick {
    double        last_s;  /* wall clock of the last turn, s */
    unsigned long shown;   /* display key of the frame on screen */
    int           dirty;   /* set by the caller to force a redraw (a key was handled) */
    long          frames;  /* frames drawn */
} UiTick;
void ui_tick_start(UiTick *t, double now_s);
int  ui_tick(UiTick *t, const Ui *ui, Cab *c, double now_s);
/* What the screen shows, folded into one number. */
unsigned long ui_display_key(const Cab *c);

/* Parts (cab_draw.c, results_draw.c) */
void ui_draw_cab(const Ui *ui, const Cab *c);
void ui_draw_results(const Ui *ui, const Cab *c);
/* Timing points the results table shows at once on this screen (the rest by scrolling). */
int  ui_results_rows(const Cab *c);
void ui_draw_help(const Ui *ui, const Cab *c);
void ui_draw_quit(const Ui *ui, const Cab *c);

/* The drawing primitives the screens share (ui/draw.c: cab_draw.c and results_draw.c stand on it,
 * neither on the other) */
void ui_attr_on(const Ui *ui, int pair, int extra);
void ui_attr_off(const Ui *ui, int pair, int extra);
void ui_fill_row(int row, int pair, const Ui *ui);

/* Copy at most max_chars UTF-8 characters of src (never a broken sequence). */
void ui_u8_trunc(char *dst, size_t n, const char *src, int max_chars);
/* Characters (columns, for the scripts this project shows) in a UTF-8 string. */
int  ui_u8_width(const char *s);
/* src (UTF-8) in ASCII: one character per code point, Latin letters without their accents
 * (á → a, ñ → n, ç → c, ß → s), anything else '?'.  For a terminal that is not UTF-8 (LANG=C). */
void ui_ascii(char *dst, size_t n, const char *src);
/* ui_u8_trunc, then ui_ascii when the terminal is not UTF-8: a name as the screen can show it. */
void ui_text(const Ui *ui, char *dst, size_t n, const char *src, int max_chars);

#endif
