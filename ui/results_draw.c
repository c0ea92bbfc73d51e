/* results_draw.c — the results screen: totals, score, timing points and Salvador Zuriaga 2016's four
 * graphs drawn in the terminal (braille dots in UTF-8, characters otherwise). */
#include "runplot.h"
#include "ui.h"

#include "../scores/parts.h"
#include "../src/report.h"
#include "../src/textcol.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define CV_MAXW 320
#define CV_MAXH 120

typedef struct Canvas {
    int           w, h;      /* cells */
    int           dx, dy;    /* dots per cell: 2×4 braille, 1×1 characters */
    unsigned char bits[CV_MAXH][CV_MAXW];
    unsigned char color[CV_MAXH][CV_MAXW]; /* series colour + 1, 0 = empty */
    int           dashed;    /* the series being drawn is dashed: dots 2 on, 2 off along it */
    long          dots;      /* dots tried along the series so far */
} Canvas;

static const int series_pair[4] = {UI_C_S1, UI_C_S2, UI_C_S3, UI_C_DIM};
static const char series_char[4] = {'*', '+', 'o', '.'};

static void cv_dot(Canvas *cv, int x, int y, int color)
{
    if (cv->dashed && (cv->dots++ / 2) % 2)
        return;
    if (x < 0 || y < 0 || x >= cv->w * cv->dx || y >= cv->h * cv->dy)
        return;
    int cx = x / cv->dx, cy = y / cv->dy;
    static const unsigned char braille[4][2] = {{0x01, 0x08}, {0x02, 0x10}, {0x04, 0x20}, {0x40, 0x80}};
    cv->bits[cy][cx] |= cv->dx == 2 ? braille[y % 4][x % 2] : 1;
    cv->color[cy][cx] = (unsigned char)(color + 1);
}

static void cv_line(Canvas *cv, double x0, double y0, double x1, double y1, int color)
{
    double n = fmax(fabs(x1 - x0), fabs(y1 - y0));
    if (!(n < 1e6))
        return;
    int steps = (int)ceil(n) + 1;
    for (int i = 0; i <= steps; i++) {
        double t = (double)i / steps;
        cv_dot(cv, (int)floor(x0 + (x1 - x0) * t + 0.5), (int)floor(y0 + (y1 - y0) * t + 0.5), color);
    }
}

static void draw_graph(const Ui *ui, const RpGraph *g, int top, int left, int h, int w)
{
    static Canvas cv; /* 77 KB: not on the stack */
    int lm = 7, rm = g->naxes == 2 ? 7 : 1;
    int pw = w - lm - rm, ph = h - 2;
    if (pw < 10 || ph < 3)
        return;
    if (pw > CV_MAXW)
        pw = CV_MAXW;
    if (ph > CV_MAXH)
        ph = CV_MAXH;
    memset(&cv, 0, sizeof cv);
    cv.w = pw;
    cv.h = ph;
    /* braille dots only where colour tells the series apart; monochrome (or ASCII): each
     * series its own marker, in the plot and in the legend */
    int braille = ui->utf8 && ui->color;
    cv.dx = braille ? 2 : 1;
    cv.dy = braille ? 4 : 1;
    double W = pw * cv.dx - 1, H = ph * cv.dy - 1;
    for (int k = 0; k < g->ns; k++) {
        const RpSeries *s = &g->s[k];
        int a = s->axis;
        cv.dashed = s->dashed;
        cv.dots = 0;
        double sx = W / (g->x1 - g->x0), sy = H / (g->y1[a] - g->y0[a]);
#define PX(v) (((v) - g->x0) * sx)
#define PY(v) (H - ((v) - g->y0[a]) * sy)
        for (int i = 0; i + 1 < s->n; i++) {
            double xa = PX(s->x[i]), xb = PX(s->x[i + 1]);
            double ya = PY(s->y[i]), yb = PY(s->y[i + 1]);
            if (!isfinite(ya) || !isfinite(yb))
                continue;
            if (s->style == RP_STAIRS) {
                cv_line(&cv, xa, ya, xb, ya, s->color); /* a row's value holds over the step from its km */
                cv_line(&cv, xb, ya, xb, yb, s->color);
            } else {
                cv_line(&cv, xa, ya, xb, yb, s->color);
            }
        }
        if (s->n == 1)
            cv_dot(&cv, (int)PX(s->x[0]), (int)PY(s->y[0]), s->color);
#undef PX
#undef PY
    }
    /* title and legend */
    mvhline(top, left, ' ', w);
    attron(A_BOLD);
    mvaddnstr(top, left, g->title, w);
    attroff(A_BOLD);
    int col = left + (int)strlen(g->title) + 2;
    for (int k = 0; k < g->ns && col < left + w - 4; k++) {
        ui_attr_on(ui, series_pair[g->s[k].color], 0);
        char b[48];
        if (braille) /* colour tells the series apart, the dash the plan */
            snprintf(b, sizeof b, "%s %s ", g->s[k].dashed ? "- -" : "---", g->s[k].name);
        else
        {
            char m = series_char[g->s[k].color];
            snprintf(b, sizeof b, "%c%c%c %s ", m, g->s[k].dashed ? ' ' : m, m, g->s[k].name);
        }
        mvaddnstr(top, col, b, left + w - col);
        col += (int)strlen(b);
        ui_attr_off(ui, 0, 0);
    }
    /* the dots */
    for (int y = 0; y < ph; y++)
        for (int x = 0; x < pw; x++) {
            if (!cv.bits[y][x])
                continue;
            int c = cv.color[y][x] - 1;
            ui_attr_on(ui, series_pair[c], 0);
            if (braille) {
                unsigned b = cv.bits[y][x];
                char u[4] = {(char)0xE2, (char)(0xA0 | (b >> 6)), (char)(0x80 | (b & 0x3F)), 0};
                mvaddstr(top + 1 + y, left + lm + x, u);
            } else {
                mvaddch(top + 1 + y, left + lm + x, (chtype)series_char[c]);
            }
            ui_attr_off(ui, 0, 0);
        }
    /* axes */
    ui_attr_on(ui, UI_C_DIM, 0);
    mvvline(top + 1, left + lm - 1, ACS_VLINE, ph);
    mvhline(top + 1 + ph, left + lm, ACS_HLINE, pw);
    mvaddch(top + 1 + ph, left + lm - 1, ACS_LLCORNER);
    ui_attr_off(ui, 0, 0);
    for (int a = 0; a < g->naxes; a++) {
        int x = a == 0 ? left : left + lm + pw + 1;
        for (int k = 0; k <= 2; k++) {
            double v = g->y1[a] - (g->y1[a] - g->y0[a]) * k / 2.0;
            int y = top + 1 + (ph - 1) * k / 2;
            char b[16];
            snprintf(b, sizeof b, fabs(v) >= 100 ? "%6.0f" : "%6.1f", v);
            mvaddnstr(y, x, b, 6);
        }
    }
    char b[24];
    for (int k = 0; k <= 2; k++) {
        runplot_xlabel(g, g->x0 + (g->x1 - g->x0) * k / 2.0, b, sizeof b);
        int n = (int)strlen(b);
        int x = left + lm + (pw - 1) * k / 2 - (k == 0 ? 0 : k == 1 ? n / 2 : n - 1);
        mvaddnstr(top + 1 + ph, x, b, n);
    }
}

/* ---- the debrief: the score broken down, every timing point with its section against the plan ---- */

/* The score broken down into items, as `scores show` lists them: "score S =", the base, the
 * fuel bonus, each penalty, the fuel against the reference.  Returns the count (0: not scored). */
#define SCORE_ITEMS 14
static int score_items(const Cab *c, char b[SCORE_ITEMS][64])
{
    if (isnan(c->out.score))
        return 0;
    const ScoreParts *p = &c->out.parts;
    /* the parts as the one table lists them (scores/parts.h): the base is the score without the
     * bonus and with the penalties (a penalty not judged, NAN, counts 0) */
    double v[PARTS_N];
    double base = p->score;
    for (int i = 0; i < PARTS_N; i++) {
        v[i] = parts_value(p, i);
        if (parts_fields[i].sign < 0 && isnan(v[i]))
            v[i] = 0;
        base -= parts_fields[i].sign * v[i];
    }
    int n = 0;
    snprintf(b[n++], 64, "score %.1f =", p->score);
    snprintf(b[n++], 64, "base %.1f", base);
    for (int i = 0; i < PARTS_N; i++)
        if (parts_fields[i].sign > 0)
            snprintf(b[n++], 64, "+ %s %.1f", parts_fields[i].title, v[i]);
    if (p->fuel_bonus < 0.05 && isfinite(p->fuel_pct) && p->fuel_pct < 0) { /* less fuel, no bonus: why */
        RunTotals t;
        report_totals_part(&c->run.sim, c->run.part_from, c->run.part_to, &t);
        const char *why = t.missed_stops > 0 ? "a missed stop"
                        : report_late_count(&c->run.sim, c->run.part_from, c->run.part_to, c->run.late_grace_s) > 0 ? "late"
                        : "within the policy's band";
        snprintf(b[n - 1], 64, "+ fuel bonus 0.0 (none: %s)", why);
    }
    /* the penalties that cost points one by one, then those at 0 named together ("- 0: late,
     * early, …", one item a name so they wrap): every part is shown */
    for (int i = 0; i < PARTS_N; i++)
        if (parts_fields[i].sign < 0 && fabs(v[i]) >= 0.05)
            snprintf(b[n++], 64, "- %s %.1f", parts_fields[i].title, v[i]);
    int z0 = n;
    for (int i = 0; i < PARTS_N; i++)
        if (parts_fields[i].sign < 0 && fabs(v[i]) < 0.05) {
            snprintf(b[n], 64, "%s%s,", n == z0 ? "- 0: " : "", parts_fields[i].title);
            n++;
        }
    if (n > z0)
        b[n - 1][strlen(b[n - 1]) - 1] = 0; /* no comma after the last */
    if (!isfinite(p->ref_fuel_l))
        snprintf(b[n++], 64, "(no fuel reference)");
    else if (isfinite(p->fuel_pct))
        snprintf(b[n++], 64, "(fuel %+.1f %% vs the %.16s, %.1f l)", p->fuel_pct, p->ref_kind, p->ref_fuel_l);
    else
        snprintf(b[n++], 64, "(reference %.16s %.1f l)", p->ref_kind, p->ref_fuel_l);
    return n;
}

/* Items laid out from (row, 0) on, wrapped at COLS between items (draw 0: only counted);
 * returns the rows used. */
static int put_items(int row, char item[][64], int n, int draw)
{
    int x = 0, r = row;
    for (int i = 0; i < n; i++) {
        int w = (int)strlen(item[i]);
        if (x > 0 && x + 1 + w > COLS) {
            r++;
            x = 2;
        }
        if (x > 0)
            x++;
        if (draw && i == 0)
            attron(A_BOLD);
        if (draw)
            mvaddnstr(r, x, item[i], COLS - x);
        if (draw && i == 0)
            attroff(A_BOLD);
        x += w;
    }
    return r - row + 1;
}

/* The score and its parts at row; returns the rows used. */
static int draw_score(const Cab *c, int row, int draw)
{
    char b[SCORE_ITEMS][64];
    int n = score_items(c, b);
    if (n == 0) {
        if (draw)
            mvaddnstr(row, 0, "score  - (not scored)", COLS);
        return 1;
    }
    return put_items(row, b, n, draw);
}

/* Columns of the timing-point table after the name (display columns, ASCII). */
#define TB_FIXED 47

/* Rows of the table below `top` and the graph's share, for a screen of LINES × COLS. */
static void table_layout(const Cab *c, int top, int *table_rows, int *graph_top)
{
    int bottom = LINES - 2, avail = bottom - top, need = c->run.part_to - c->run.part_from + 2;
    int t = avail - 8; /* a graph keeps at least 8 rows */
    if (t < 4)
        t = 4;
    if (t > need)
        t = need;
    if (t > avail)
        t = avail;
    *table_rows = t;
    *graph_top = top + t;
}

/* The biggest loss against the plan, in words, at row (two rows at most, broken after a
 * comma when it does not fit); draw 0: only counted.  Returns the rows used. */
static int draw_loss(const Ui *ui, const Cab *c, int row, int draw)
{
    char text[512], loss[400];
    int driven = 0;
    for (int k = 0; k < c->out.ndebrief; k++)
        driven |= c->out.debrief[k].covered;
    if (c->out.nplan_pts > 0 && c->out.ndebrief > 0 && !driven) {
        snprintf(text, sizeof text, "no section driven to compare with the plan");
    } else if (c->out.nplan_pts > 0 && c->out.ndebrief > 0) {
        debrief_loss_text(c->run.sim.m.line, c->out.worst >= 0 ? &c->out.debrief[c->out.worst] : NULL, loss, sizeof loss);
        ui_text(ui, text, sizeof text, loss, 300);
    } else {
        snprintf(text, sizeof text, "no plan to compare with (%.96s)", c->das.ghost_why);
    }
    int lead = 14, room = COLS - lead, len = ui_u8_width(text), cut = len;
    if (len > room) { /* break at the last ", " that fits */
        cut = 0;
        for (int i = 0, w = 0; text[i] && w < room; i++) {
            w += ((unsigned char)text[i] & 0xC0) != 0x80;
            if (text[i] == ',' && text[i + 1] == ' ')
                cut = i + 1;
        }
    }
    /* a row more: the costliest habit (issue 29), on a screen taller than 80x24's (there the
     * table keeps its five timing points) */
    int habit = c->out.habit_text[0] != '\0' && LINES > 24;
    if (!draw)
        return (len > room && cut > 0 ? 2 : 1) + habit;
    if (habit) {
        int hrow = row + (len > room && cut > 0 ? 2 : 1);
        mvaddnstr(hrow, 0, c->out.habit_text, COLS);
    }
    mvaddnstr(row, 0, "biggest loss: ", COLS);
    ui_attr_on(ui, c->out.worst >= 0 ? UI_C_WARN : UI_C_GOOD, A_BOLD);
    if (len > room && cut > 0) {
        mvaddnstr(row, lead, text, cut < COLS - lead ? cut : COLS - lead);
        mvaddnstr(row + 1, lead, text + cut + 1, COLS - lead);
    } else {
        mvaddnstr(row, lead, text, COLS - lead);
    }
    ui_attr_off(ui, 0, 0);
    return (len > room && cut > 0 ? 2 : 1) + habit;
}

/* The row where the table starts: under the totals, the score and the loss line. */
static int table_top(const Cab *c)
{
    static const Ui plain = {0, 1};
    return 5 + draw_score(c, 5, 0) + draw_loss(&plain, c, 0, 0);
}

int ui_results_rows(const Cab *c)
{
    int t, g;
    table_layout(c, table_top(c), &t, &g);
    return t - 1; /* the header */
}

static void hms(double s, char *buf, size_t n)
{
    long t = (long)floor(fabs(s) + 0.5);
    snprintf(buf, n, "%s%ld:%02ld:%02ld", s < 0 ? "-" : "", t / 3600, (t / 60) % 60, t % 60);
}

/* A time of a few minutes as m:ss, "-" when NAN. */
static void mss(double s, char *buf, size_t n)
{
    if (!isfinite(s)) {
        snprintf(buf, n, "-");
        return;
    }
    long t = (long)floor(fabs(s) + 0.5);
    snprintf(buf, n, "%s%ld:%02ld", s < 0 ? "-" : "", t / 60, t % 60);
}

/* One field at (row, *x) in pair, advancing *x by its width w. */
static void field(const Ui *ui, int row, int *x, int w, int pair, const char *text)
{
    if (*x >= COLS)
        return;
    char b[64];
    snprintf(b, sizeof b, "%*s", w, text);
    if (pair)
        ui_attr_on(ui, pair, 0);
    mvaddnstr(row, *x, b, COLS - *x);
    if (pair)
        ui_attr_off(ui, 0, 0);
    *x += w;
}

/* Every timing point of the part driven (scrolled: c->screen.res_scroll), and for each the section
 * that ends there: the driver's time and fuel against the plan's, and what differed. */
static void draw_table(const Ui *ui, const Cab *c, int top, int rows)
{
    const Sim *s = &c->run.sim;
    const Line *l = s->m.line;
    int n = c->run.part_to - c->run.part_from + 1, vis = rows - 1;
    int w = 12;
    char name[256];
    for (int i = c->run.part_from; i <= c->run.part_to; i++) {
        ui_text(ui, name, sizeof name, l->stations[i].name, 200);
        int cw = ed_text_cols(name);
        if (cw > w)
            w = cw;
    }
    /* under 100 columns the figures are a column narrower and the station's km (on the cab's
     * screen and in the names' order) is left out, so that "what differs" keeps 18 of 80 columns
     * beside whole names (issue 26: cut to 2 at 80x24) */
    int fw = COLS < 100 ? 6 : 7, ncol = fw < 7 ? 6 : 7;
    int fixed = fw < 7 ? 6 + 7 + 5 + 6 + 6 + 7 : ncol * fw; /* delay, stop m, time, +-plan, fuel, +-plan */
    if (w > COLS - fixed - 1 - 8)
        w = COLS - fixed - 1 - 8 > 8 ? COLS - fixed - 1 - 8 : 8;
    int first = c->screen.res_scroll;
    if (first > n - vis)
        first = n - vis;
    if (first < 0)
        first = 0;
    char hdr[256], label[64];
    /* more than fit: which ones are shown, in the name column's heading (the keys are on the last line) */
    if (n > vis)
        snprintf(label, sizeof label, "timing points %d-%d of %d", first + 1, first + vis, n);
    else
        snprintf(label, sizeof label, "timing point");
    if ((int)strlen(label) > w && n > vis) /* the heading fits the name column when it can */
        snprintf(label, sizeof label, "timing point %d-%d of %d", first + 1, first + vis, n);
    if (fw < 7)
        snprintf(hdr, sizeof hdr, " %-*s %5s %6s %4s %5s %5s %6s %s", w, label, "delay", "stop m", "time", "diff",
                 "fuel", "diff", "what differs");
    else
        snprintf(hdr, sizeof hdr, " %-*s %6s %6s %6s %6s %6s %6s %6s  %s", w, label, "km", "delay", "stop m", "time",
                 "+-plan", "fuel l", "+-plan", "section against the plan");
    attron(A_BOLD);
    mvhline(top, 0, ' ', COLS);
    mvaddnstr(top, 0, hdr, COLS);
    attroff(A_BOLD);
    /* the sections' fuel rounded as one (report_round_parts): they add up to the total shown */
    double fuel2[64];
    int nf = c->out.ndebrief < 64 ? c->out.ndebrief : 64;
    for (int k = 0; k < nf; k++)
        fuel2[k] = c->out.debrief[k].covered ? c->out.debrief[k].fuel_l : NAN;
    report_round_parts(fuel2, nf, 2, fuel2);
    for (int r = 0; r < vis && first + r < n; r++) {
        int i = c->run.part_from + first + r, row = top + 1 + r, x = 0;
        const TimingResult *tr = &s->timing[i];
        const LineStation *st = &l->stations[i];
        mvhline(row, 0, ' ', COLS);
        ui_text(ui, name, sizeof name, st->name, w);
        char cell[64];
        mvaddnstr(row, 1, name, COLS - 1);
        x = 1 + w;
        snprintf(cell, sizeof cell, "%.1f", st->km);
        if (fw >= 7)
            field(ui, row, &x, fw, 0, cell);
        if (i == c->run.part_from) {
            field(ui, row, &x, fw, 0, "dep");
            continue;
        }
        int late = tr->reached && report_is_late(tr->delay_s, c->run.late_grace_s);
        if (tr->reached)
            report_signed(tr->delay_s / 60.0, 1, cell, sizeof cell); /* no "-0.0" */
        else
            snprintf(cell, sizeof cell, "-");
        field(ui, row, &x, fw, tr->reached ? (late ? UI_C_BAD : UI_C_GOOD) : 0, cell);
        if (!st->stop)
            snprintf(cell, sizeof cell, "pass");
        else if (tr->reached && !tr->stopped)
            snprintf(cell, sizeof cell, "missed");
        else if (tr->stopped)
            report_signed(tr->stop_error_m, 0, cell, sizeof cell);
        else
            snprintf(cell, sizeof cell, "-");
        field(ui, row, &x, 7, tr->reached && st->stop && !tr->stopped ? UI_C_BAD : 0, cell); /* " missed" */
        const DebriefSection *d = i - 1 < c->out.ndebrief ? &c->out.debrief[i - 1] : NULL;
        if (!d)
            continue;
        mss(d->time_s, cell, sizeof cell);
        field(ui, row, &x, fw < 7 ? 5 : 7, 0, cell);
        double dt = d->time_s - d->plan_time_s, df = d->fuel_l - d->plan_fuel_l;
        if (isfinite(dt)) {
            report_signed(dt, 0, cell, sizeof cell);
            strncat(cell, "s", sizeof cell - strlen(cell) - 1);
        }
        else
            snprintf(cell, sizeof cell, "-");
        field(ui, row, &x, fw, 0, cell);
        if (isfinite(d->fuel_l))
            snprintf(cell, sizeof cell, "%.2f", i - 1 < nf ? fuel2[i - 1] : d->fuel_l);
        else
            snprintf(cell, sizeof cell, "-");
        field(ui, row, &x, fw, 0, cell);
        if (isfinite(df))
            report_signed(df, 2, cell, sizeof cell);
        else
            snprintf(cell, sizeof cell, "-");
        field(ui, row, &x, 7, isfinite(df) ? (df > 0.005 ? UI_C_BAD : UI_C_GOOD) : 0, cell);
        char why[128];
        debrief_why(d, fw < 7 ? 2 : 1, why, sizeof why);
        if (!d->covered)
            snprintf(why, sizeof why, "(not reached)");
        int gap = fw < 7 ? 1 : 2;
        if (x + gap < COLS)
            mvaddnstr(row, x + gap, why, COLS - x - gap);
    }
}

void ui_draw_results(const Ui *ui, const Cab *c)
{
    const Sim *s = &c->run.sim;
    const Line *l = s->m.line;
    const LineStation *o = &l->stations[c->run.part_from], *e = &l->stations[c->run.part_to];
    int part = cab_is_part(&c->run);
    RunTotals t;
    report_totals_part(s, c->run.part_from, c->run.part_to, &t);
    ui_fill_row(0, UI_C_TITLE, ui);
    ui_attr_on(ui, UI_C_TITLE, A_BOLD);
    char lname[256], line[512], tb[24], sb[24];
    if (part) { /* the part, not the line (its name is on the cab's top line) */
        snprintf(line, sizeof line, "part %.80s – %.80s", o->name, e->name);
        ui_text(ui, lname, sizeof lname, line, 90);
    } else {
        ui_text(ui, lname, sizeof lname, l->name, 40);
    }
    const TimingResult *end = &s->timing[c->run.part_to];
    char how[96] = "finished";
    if (c->run.aborted)
        snprintf(how, sizeof how, "ABORTED (stopped by the driver)");
    else if (end->reached && !end->stopped) /* ran through its last stop: a missed stop, not an arrival */
        snprintf(how, sizeof how, "NOT finished: missed %s at %.0f km/h", part ? "the last stop" : "the terminus",
                 end->pass_v_ms * 3.6);
    if (!part) { /* the line's name gives way to what became of the run */
        int room = COLS - 13 - (int)strlen(how);
        ui_text(ui, lname, sizeof lname, l->name, room < 12 ? 12 : room > 100 ? 100 : room);
    }
    snprintf(line, sizeof line, "RESULTS  %s  %s", lname, how);
    mvaddnstr(0, 1, line, part ? COLS - 1 : -1);
    ui_attr_off(ui, 0, 0);
    hms(t.time_s, tb, sizeof tb);
    hms(e->arrive_s - o->depart_s, sb, sizeof sb);
    snprintf(line, sizeof line, "time %s (timetable %s)   distance %.1f km   driver %.40s", tb, sb, t.distance_km,
             c->driver);
    mvaddnstr(1, 0, line, COLS);
    snprintf(line, sizeof line, "fuel %.2f l   %.3f l/km   CO2 %.1f kg   cost %.2f   energy %.0f kWh", t.fuel_l,
             t.fuel_l_per_km, t.co2_kg, t.cost, t.energy_kWh);
    attron(A_BOLD);
    mvaddnstr(2, 0, line, COLS);
    attroff(A_BOLD);
    char at[256];
    ui_text(ui, at, sizeof at, report_end_name(l, c->run.part_from, c->run.part_to), 40); /* scores show's rule */
    if (isnan(t.delay_s)) {
        snprintf(line, sizeof line, "delay at %s: not reached", at);
        mvaddnstr(3, 0, line, COLS);
    } else {
        int late = report_is_late(t.delay_s, c->run.late_grace_s), lead = 11 + ui_u8_width(at);
        snprintf(line, sizeof line, "delay at %s: ", at);
        mvaddnstr(3, 0, line, COLS);
        char dw[48];
        report_delay_words(t.delay_s, dw, sizeof dw);
        snprintf(line, sizeof line, "%s%s", dw, !late && t.delay_s >= 0.5 ? " (within the tolerance)" : "");
        ui_attr_on(ui, late ? UI_C_BAD : UI_C_GOOD, A_BOLD);
        mvaddnstr(3, lead, line, COLS - lead);
        ui_attr_off(ui, 0, 0);
    }
    int late_n = report_late_count(s, c->run.part_from, c->run.part_to, c->run.late_grace_s); /* as the store counts it */
    snprintf(line, sizeof line,
             COLS >= 90 ? "advices: overspeed %d (worst +%.1f km/h)  harsh braking %d  late %d  missed stops %d"
                        : "advices: overspeed %d (+%.1f km/h)  harsh braking %d  late %d  missed stops %d",
             t.overspeed_events, t.max_overspeed_kmh, t.decel_events, late_n, t.missed_stops);
    mvaddnstr(4, 0, line, COLS);
    int row = 5 + draw_score(c, 5, 1);
    draw_loss(ui, c, row, 1);
    int top = table_top(c), trows, gtop;
    table_layout(c, top, &trows, &gtop);
    draw_table(ui, c, top, trows);

    RunPlot rp;
    int bottom = LINES - 2, h = bottom - gtop;
    if (h >= 5 && runplot_build_plan(&rp, s, c->run.rows, c->run.nrows, c->out.plan_pts, c->out.nplan_pts) == 0) {
        if (part)
            runplot_part(&rp, l, c->run.part_from, c->run.part_to);
        int all = c->screen.graph == 4 && h >= 20 && COLS >= 100;
        if (all) {
            int hh = h / 2, ww = COLS / 2;
            for (int k = 0; k < 4; k++)
                draw_graph(ui, &rp.g[k], gtop + (k / 2) * hh, (k % 2) * ww, hh, ww - 1);
        } else {
            int k = c->screen.graph == 4 ? 0 : c->screen.graph;
            draw_graph(ui, &rp.g[k], gtop, 0, h, COLS);
        }
        runplot_free(&rp);
    } else if (h >= 5) {
        mvprintw(gtop, 0, "(out of memory for the graphs)");
    }
    ui_attr_on(ui, UI_C_WARN, 0);
    mvaddnstr(LINES - 2, 0, c->screen.status, COLS);
    ui_attr_off(ui, 0, 0);
    ui_attr_on(ui, UI_C_DIM, 0);
    mvaddnstr(LINES - 1, 0,
              COLS >= 100 ? "Up/Down PgUp/PgDn timing points  Tab next graph  1-4 graph  a all four  e export  h help  q quit"
                          : "Up/Dn PgUp/PgDn points  Tab graph  1-4 one  a all  e export  h help  q quit",
              COLS);
    ui_attr_off(ui, 0, 0);
}
