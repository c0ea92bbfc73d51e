/* draw.c — the drawing primitives the cab's screen and the results share (issue 30: their own
 * file, so that cab_draw.c and results_draw.c both stand on it and neither on the other):
 * terminal setup, colour pairs on and off, a filled row, UTF-8 text cut to a width or
 * transliterated to ASCII.  Declared in ui.h (the one header that includes curses). */
#include "ui.h"

#include <langinfo.h>
#include <stdio.h>
#include <string.h>

void ui_setup(Ui *ui)
{
    const char *cs = nl_langinfo(CODESET);
    ui->utf8 = cs && (strcmp(cs, "UTF-8") == 0 || strcmp(cs, "utf8") == 0);
    cbreak(); /* not raw: Ctrl-C stays a signal, caught by the loop's handler */
    noecho();
    nonl();
    keypad(stdscr, TRUE);
    leaveok(stdscr, TRUE);
    curs_set(0);
    ui->color = 0;
    if (has_colors() && start_color() == OK) {
        use_default_colors();
        init_pair(UI_C_NORMAL, -1, -1);
        init_pair(UI_C_GOOD, COLOR_GREEN, -1);
        init_pair(UI_C_BAD, COLOR_RED, -1);
        init_pair(UI_C_WARN, COLOR_YELLOW, -1);
        init_pair(UI_C_TITLE, COLOR_BLACK, COLOR_CYAN);
        init_pair(UI_C_DIM, COLOR_BLUE, -1);
        init_pair(UI_C_S1, COLOR_CYAN, -1);
        init_pair(UI_C_S2, COLOR_RED, -1);
        init_pair(UI_C_S3, COLOR_GREEN, -1);
        init_pair(UI_C_S4, COLOR_MAGENTA, -1);
        init_pair(UI_C_BANNER_BAD, COLOR_WHITE, COLOR_RED);
        ui->color = 1;
    }
}

void ui_attr_on(const Ui *ui, int pair, int extra)
{
    if (ui->color && pair)
        attron(COLOR_PAIR(pair));
    else if (pair == UI_C_BAD || pair == UI_C_BANNER_BAD || pair == UI_C_TITLE)
        extra |= pair == UI_C_BAD ? A_BOLD : A_REVERSE; /* monochrome: bold / reverse */
    if (extra)
        attron(extra);
}

void ui_attr_off(const Ui *ui, int pair, int extra)
{
    (void)ui;
    attrset(A_NORMAL);
    (void)pair;
    (void)extra;
}

void ui_fill_row(int row, int pair, const Ui *ui)
{
    ui_attr_on(ui, pair, 0);
    mvhline(row, 0, ' ', COLS);
    ui_attr_off(ui, pair, 0);
}

void ui_u8_trunc(char *dst, size_t n, const char *src, int max_chars)
{
    size_t o = 0;
    int chars = 0;
    for (const unsigned char *p = (const unsigned char *)src; *p && chars < max_chars;) {
        size_t len = *p < 0x80 ? 1 : (*p >> 5) == 6 ? 2 : (*p >> 4) == 14 ? 3 : (*p >> 3) == 30 ? 4 : 1;
        if (o + len >= n)
            break;
        for (size_t k = 0; k < len && p[k]; k++)
            dst[o++] = (char)p[k];
        p += len;
        chars++;
    }
    dst[n ? (o < n ? o : n - 1) : 0] = 0;
}

/* One ASCII letter for each code point U+00A0 … U+017F (Latin-1 and Latin Extended-A: the
 * letters of Spanish, Catalan, Portuguese, French, German … names), from their NFKD base letter. */
static const char ascii_latin[] =
    " !????????a\"??????23???.?1o\"113?" /* U+00A0 */
    "AAAAAAACEEEEIIIIDNOOOOOxOUUUUYTs" /* U+00C0 */
    "aaaaaaaceeeeiiiidnooooo/ouuuuyty" /* U+00E0 */
    "AaAaAaCcCcCcCcDdDdEeEeEeEeEeGgGg" /* U+0100 */
    "GgGgHhHhIiIiIiIiIiIiJjKkkLlLlLlL" /* U+0120 */
    "lLlNnNnNnnNnOoOoOoOoRrRrRrSsSsSs" /* U+0140 */
    "SsTtTtTtUuUuUuUuUuUuWwYyYZzZzZzs" /* U+0160 */
;

void ui_ascii(char *dst, size_t n, const char *src)
{
    size_t o = 0;
    for (const unsigned char *p = (const unsigned char *)src; *p && o + 1 < n;) {
        unsigned cp = *p;
        size_t len = *p < 0x80 ? 1 : (*p >> 5) == 6 ? 2 : (*p >> 4) == 14 ? 3 : (*p >> 3) == 30 ? 4 : 1;
        if (*p >= 0x80 && len == 1)
            cp = 0xFFFD; /* not a lead byte */
        for (size_t k = 1; k < len; k++) {
            if ((p[k] & 0xC0) != 0x80) { /* a broken sequence: one byte, shown as '?' */
                len = 1;
                cp = 0xFFFD;
                break;
            }
            cp = (k == 1 ? cp & (0x7F >> len) : cp) << 6 | (p[k] & 0x3F);
        }
        char a = cp < 0x80 ? (char)cp : cp >= 0xA0 && cp < 0x180 ? ascii_latin[cp - 0xA0]
               : cp == 0x2018 || cp == 0x2019 ? '\'' : cp == 0x201C || cp == 0x201D ? '"'
               : cp == 0x2013 || cp == 0x2014 ? '-' : '?';
        dst[o++] = a;
        p += len;
    }
    if (n)
        dst[o] = 0;
}

void ui_text(const Ui *ui, char *dst, size_t n, const char *src, int max_chars)
{
    ui_u8_trunc(dst, n, src, max_chars);
    if (!ui->utf8) {
        char a[512];
        ui_ascii(a, sizeof a, dst);
        snprintf(dst, n, "%s", a);
    }
}

int ui_u8_width(const char *s)
{
    int w = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++)
        w += (*p & 0xC0) != 0x80;
    return w;
}

