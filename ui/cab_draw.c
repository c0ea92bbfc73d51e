/* cab_draw.c — drawing the cab: speed, limits, profile strip, control, fuel, clock,
 * timetable, advices; the help and quit overlays; the small-window notice.
 * Reads the Cab and the engine's state; changes nothing. */
#include "ui.h"

#include "../src/report.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* printf at (row, col), clipped to the screen width (ASCII text). */
static void put(const Ui *ui, int row, int col, int pair, int attr, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));
static void put(const Ui *ui, int row, int col, int pair, int attr, const char *fmt, ...)
{
    if (row < 0 || row >= LINES || col < 0 || col >= COLS)
        return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (!ui->utf8) { /* names (stations, the line, the driver) in the log and the lines: ASCII */
        char a[512];
        ui_ascii(a, sizeof a, buf);
        memcpy(buf, a, sizeof buf);
    }
    ui_attr_on(ui, pair, attr);
    mvaddnstr(row, col, buf, COLS - col);
    ui_attr_off(ui, pair, attr);
}

/* One glyph: the UTF-8 form when the terminal has it, else the ASCII one. */
static void glyph(const Ui *ui, int row, int col, const char *u8, int ascii)
{
    if (row < 0 || row >= LINES || col < 0 || col >= COLS)
        return;
    if (ui->utf8)
        mvaddstr(row, col, u8);
    else
        mvaddch(row, col, (chtype)ascii);
}

/* ---- big digits: 3 × 5 cells ---- */

static const char *const big_font[10][5] = {
    {"###", "# #", "# #", "# #", "###"}, {"  #", "  #", "  #", "  #", "  #"}, {"###", "  #", "###", "#  ", "###"},
    {"###", "  #", "###", "  #", "###"}, {"# #", "# #", "###", "  #", "  #"}, {"###", "#  ", "###", "  #", "###"},
    {"###", "#  ", "###", "# #", "###"}, {"###", "  #", "  #", "  #", "  #"}, {"###", "# #", "###", "# #", "###"},
    {"###", "# #", "###", "  #", "###"},
};

static void big_number(const Ui *ui, int row, int col, int value, int pair)
{
    char s[8];
    snprintf(s, sizeof s, "%3d", value < 0 ? 0 : value > 999 ? 999 : value);
    ui_attr_on(ui, pair, A_BOLD);
    for (int d = 0; d < 3; d++) {
        if (s[d] == ' ')
            continue;
        const char *const *g = big_font[s[d] - '0'];
        for (int r = 0; r < 5; r++)
            for (int k = 0; k < 3; k++)
                if (g[r][k] == '#')
                    glyph(ui, row + r, col + d * 4 + k, "\u2588", '#');
    }
    ui_attr_off(ui, pair, A_BOLD);
}

/* ---- pieces of the cab ---- */

static void control_text(const Cab *c, char *buf, size_t n)
{
    if (c->run.notch > 0)
        snprintf(buf, n, "NOTCH %.0f", c->run.notch);
    else if (c->run.notch < 0)
        snprintf(buf, n, "BRAKE %.1f", c->run.notch);
    else
        snprintf(buf, n, "COAST  0");
}

/* The controller's travel: brake −4 … 0 … 6, the position marked. */
static void control_bar(const Ui *ui, int row, int col, const Cab *c)
{
    double bmax = c->run.sim.m.stock->brake_max_position;
    int nb = (int)(bmax * 2 + 0.5); /* half steps of brake */
    put(ui, row, col, 0, 0, "B");
    int x = col + 1;
    for (int i = nb; i >= 1; i--, x++) {
        int on = c->run.notch < 0 && -c->run.notch * 2 >= i - 1e-9;
        put(ui, row, x, on ? UI_C_BAD : UI_C_DIM, on ? A_REVERSE : 0, "%c", i % 2 ? '-' : '=');
    }
    put(ui, row, x++, c->run.notch == 0 ? UI_C_GOOD : 0, c->run.notch == 0 ? A_REVERSE : 0, "0");
    for (int i = 1; i <= STOCK_NOTCHES; i++, x++) {
        int on = c->run.notch >= i;
        put(ui, row, x, on ? UI_C_GOOD : UI_C_DIM, on ? A_REVERSE : 0, "%d", i);
    }
}

static void fmt_clock(double s, char *buf, size_t n)
{
    line_format_time(s, buf, (unsigned)n);
}

/* Lower limits and stops ahead, as text. */
static void limits_ahead(const Ui *ui, int row, const Cab *c)
{
    const Sim *s = &c->run.sim;
    const Line *l = s->m.line;
    double km = s->s.x_m / 1000.0, v = s->s.v_ms;
    int col = 0;
    put(ui, row, col, 0, A_BOLD, "limits ahead:");
    col += 14;
    int shown = 0;
    double reach_km = fmax(5.0, (v * v) / (2 * CAB_BRAKE_RATE_MS2) / 1000.0 * 2.0);
    for (int i = 0; i < l->nlimits && shown < 3 && col < COLS; i++) {
        const LineLimit *lm = &l->limits[i];
        if (lm->km <= km || lm->km > km + reach_km)
            continue;
        double vl = lm->limit_kmh / 3.6;
        double prev = line_limit_kmh(l, lm->km - 1e-6);
        char b[96];
        if (lm->limit_kmh < prev && v > vl) {
            double d = (v * v - vl * vl) / (2 * CAB_BRAKE_RATE_MS2) / 1000.0;
            snprintf(b, sizeof b, "%.0f at km %.1f (in %.1f km %.0f s, brake %.1f km before)  ", lm->limit_kmh,
                     lm->km, lm->km - km, (lm->km - km) * 1000.0 / v, d);
        } else if (v > 0.5) {
            snprintf(b, sizeof b, "%.0f at km %.1f (in %.1f km %.0f s)  ", lm->limit_kmh, lm->km, lm->km - km,
                     (lm->km - km) * 1000.0 / v);
        } else {
            snprintf(b, sizeof b, "%.0f at km %.1f (in %.1f km)  ", lm->limit_kmh, lm->km, lm->km - km);
        }
        put(ui, row, col, lm->limit_kmh < prev ? UI_C_WARN : 0, 0, "%s", b);
        col += (int)strlen(b);
        shown++;
    }
    if (!shown)
        put(ui, row, col, UI_C_DIM, 0, "none within %.0f km (line %.0f km/h)", reach_km, line_limit_kmh(l, km));
}

/* The profile ahead: altitude (filled), tunnels, curves, stations, limit changes, the train. */
static void profile_strip(const Ui *ui, int row, int nalt, const Cab *c)
{
    const Sim *s = &c->run.sim;
    const Line *l = s->m.line;
    int W = COLS;
    double span = fmin(10.0, l->length_km);
    double km = cab_km(&c->run);
    double k0 = km - 0.1 * span;
    if (k0 + span > l->length_km)
        k0 = l->length_km - span;
    if (k0 < 0)
        k0 = 0;
    double per = span / W;
    double amin = INFINITY, amax = -INFINITY;
    for (int i = 0; i <= W; i++) {
        double a = line_altitude_m(l, k0 + i * per);
        amin = fmin(amin, a);
        amax = fmax(amax, a);
    }
    if (amax - amin < 20) {
        double mid = 0.5 * (amax + amin);
        amin = mid - 10;
        amax = mid + 10;
    }
    int train_col = (int)((km - k0) / per);
    put(ui, row, 0, 0, A_BOLD, "profile km %.1f-%.1f", k0, k0 + span);
    put(ui, row, 24, UI_C_DIM, 0, "alt %.0f-%.0f m  %s tunnel  %s curve  | station  %s train", amin, amax,
        ui->utf8 ? "\u2593" : "T", ui->utf8 ? "~" : "~", ui->utf8 ? "\u25b6" : ">");
    static const char *const eighths[9] = {" ", "\u2581", "\u2582", "\u2583", "\u2584",
                                           "\u2585", "\u2586", "\u2587", "\u2588"};
    for (int i = 0; i < W; i++) {
        double a = line_altitude_m(l, k0 + (i + 0.5) * per);
        double lvl = (a - amin) / (amax - amin) * nalt * 8;
        int pair = i == train_col ? UI_C_WARN : UI_C_DIM;
        ui_attr_on(ui, pair, 0);
        for (int r = 0; r < nalt; r++) {
            int fill = (int)floor(lvl - r * 8 + 0.5);
            fill = fill < 0 ? 0 : fill > 8 ? 8 : fill;
            int y = row + nalt - r;
            if (ui->utf8)
                glyph(ui, y, i, eighths[fill], ' ');
            else
                glyph(ui, y, i, "", fill >= 6 ? '#' : fill >= 2 ? '_' : ' ');
        }
        ui_attr_off(ui, pair, 0);
        /* the track row */
        double a_km = k0 + i * per, b_km = a_km + per;
        int tunnel = 0, curve = 0;
        for (int t = 0; t < l->ntunnels; t++)
            tunnel |= l->tunnels[t].from_km < b_km && l->tunnels[t].to_km > a_km;
        for (int t = 0; t < l->ncurves; t++)
            curve |= l->curves[t].from_km < b_km && l->curves[t].to_km > a_km;
        int y = row + nalt + 1;
        if (tunnel)
            glyph(ui, y, i, "\u2593", 'T');
        else if (curve)
            glyph(ui, y, i, "~", '~');
        else
            glyph(ui, y, i, "\u2550", '=');
    }
    int y = row + nalt + 2;
    mvhline(y, 0, ' ', COLS);
    for (int i = 0; i < l->nstations; i++) {
        int col = (int)((l->stations[i].km - k0) / per);
        if (col < 0 || col >= W)
            continue;
        char name[80];
        ui_u8_trunc(name, sizeof name, l->stations[i].name, COLS >= 160 ? 40 : COLS >= 120 ? 28 : 18); /* wide: whole */
        put(ui, y, col, l->stations[i].stop ? 0 : UI_C_DIM, 0, "|%s", name);
    }
    /* the gradients ahead, ‰, where each starts (on the altitude's top row, out of the way of
     * the limit numbers on the track row) */
    int last_end = -1;
    for (int i = 0; i + 1 < l->nprofile; i++) {
        double a0 = l->profile[i].km, a1 = l->profile[i + 1].km;
        if (a1 <= k0 || a0 >= k0 + span || a1 <= a0)
            continue;
        int col = (int)((fmax(a0, k0) - k0) / per);
        if (col <= last_end || col >= W - 4)
            continue;
        double pm = (l->profile[i + 1].altitude_m - l->profile[i].altitude_m) / ((a1 - a0) * 1000.0) * 1000.0;
        char gb[16];
        report_signed(pm, 0, gb, sizeof gb);
        put(ui, row + 1, col, fabs(pm) >= 10 ? UI_C_WARN : UI_C_DIM, 0, "%s", gb);
        last_end = col + (int)strlen(gb);
    }
    CabGhost g;
    int gc = c->das.ghost_on && cab_ghost(&c->das, &c->run, &g) == 0 ? (int)((g.at.km - k0) / per) : -1;
    /* the limit numbers on the track row, moved just past the train's and the ghost's marks
     * when one would cover them (issue 26: markers over the limit numbers) */
    for (int i = 1; i < l->nlimits; i++) {
        int col = (int)((l->limits[i].km - k0) / per);
        if (col < 0 || col >= W)
            continue;
        char nb[16];
        int len = snprintf(nb, sizeof nb, "%.0f", l->limits[i].limit_kmh);
        for (int k = 0; k < 2; k++) { /* past one mark, then maybe past the other right after it */
            if (train_col >= col && train_col < col + len)
                col = train_col + 1;
            if (gc >= col && gc < col + len)
                col = gc + 1;
        }
        if (col + len <= W)
            put(ui, row + nalt + 1, col, UI_C_WARN, A_BOLD, "%s", nb);
    }
    if (gc >= 0 && gc < W && gc != train_col) {
        ui_attr_on(ui, UI_C_S1, A_BOLD);
        glyph(ui, row + nalt + 1, gc, "\u25b7", 'G');
        ui_attr_off(ui, UI_C_S1, A_BOLD);
    }
    if (train_col >= 0 && train_col < W) {
        ui_attr_on(ui, UI_C_WARN, A_BOLD);
        glyph(ui, row + nalt + 1, train_col, "\u25b6", '>');
        ui_attr_off(ui, UI_C_WARN, A_BOLD);
    }
}

static void notch_words(double notch, char *buf, size_t n)
{
    if (notch > 0)
        snprintf(buf, n, "notch %.0f", notch);
    else if (notch < 0)
        snprintf(buf, n, "brake %.1f", -notch);
    else
        snprintf(buf, n, "coast");
}

/* At rest and the control set does not move the train (no acceleration to show). */
static int at_rest_with(const Cab *c)
{
    return c->run.notch <= 0;
}

/* The ghost of the optimizer's plan, one line: where it is now, the driver's gap to it,
 * the plan's control at the driver's km, the next "coast from km X" ahead. */
static void ghost_line(const Ui *ui, int row, const Cab *c)
{
    CabGhost g;
    if (!c->das.ghost_ok) {
        put(ui, row, 1, UI_C_DIM, 0, "no ghost: %s", c->das.ghost_why);
        return;
    }
    if (!c->das.ghost_on || cab_ghost(&c->das, &c->run, &g) < 0) {
        put(ui, row, 1, UI_C_DIM, 0, "ghost hidden (g shows it)");
        return;
    }
    char gap[48], here[64], coast[48];
    double am = fabs(g.ahead_m);
    const char *side = g.ahead_m >= 0 ? "ahead" : "behind";
    const CabAdvice *a = &c->das.adv;
    int gapped = a->kind != CAB_ADV_HOLD && a->kind != CAB_ADV_STOP;
    if (!gapped)
        snprintf(gap, sizeof gap, "%s", a->kind == CAB_ADV_STOP ? "braking to the stop" : "at rest");
    else if (am < 1)
        snprintf(gap, sizeof gap, "level with it");
    else if (am < 1000)
        snprintf(gap, sizeof gap, "%.0f m %s", am, side);
    else
        snprintf(gap, sizeof gap, "%.2f km %s", am / 1000.0, side);
    if (gapped && fabs(g.ahead_s) >= 0.5 && am >= 1)
        snprintf(gap + strlen(gap), sizeof gap - strlen(gap), " (%.0f s)", fabs(g.ahead_s));
    notch_words(a->kind != CAB_ADV_NONE ? a->notch : cab_settable(&c->run, g.here_notch), here, sizeof here);
    if (a->kind == CAB_ADV_HOLD) {
        char clk[16];
        fmt_clock(a->depart_clock_s, clk, sizeof clk);
        snprintf(here, sizeof here, "hold, depart %s", clk);
    } else if (a->kind == CAB_ADV_DEPART) {
        snprintf(here + strlen(here), sizeof here - strlen(here), " (depart now)");
    }
    if (a->kind == CAB_ADV_STOP && isfinite(a->rest_m))
        snprintf(coast, sizeof coast, "rest %.0f m %s", fabs(a->rest_m) < 0.5 ? 0.0 : fabs(a->rest_m),
                 a->rest_m < -0.5 ? "short" : a->rest_m > 0.5 ? "past" : "at the stop");
    else if (a->kind == CAB_ADV_STOP)
        snprintf(coast, sizeof coast, "OVERRUN: full brake");
    else if (a->kind == CAB_ADV_HOLD)
        snprintf(coast, sizeof coast, "target 0 km/h");
    else if (isfinite(g.coast_km))
        snprintf(coast, sizeof coast, "coast from km %.1f", g.coast_km);
    else
        snprintf(coast, sizeof coast, "no coasting ahead");
    int col = 1;
    ui_attr_on(ui, UI_C_S1, A_BOLD);
    mvaddstr(row, col, "ghost ");
    glyph(ui, row, col + 6, "\u25b7", 'G');
    ui_attr_off(ui, UI_C_S1, A_BOLD);
    col += 7;
    char b[160];
    snprintf(b, sizeof b, " km %.2f  ", g.at.km);
    put(ui, row, col, UI_C_S1, 0, "%s", b);
    col += (int)strlen(b);
    put(ui, row, col, g.ahead_m < -1 ? UI_C_WARN : 0, 0, "%s", gap);
    col += (int)strlen(gap);
    snprintf(b, sizeof b, "  here: %s  ", here);
    put(ui, row, col, 0, 0, "%s", b);
    col += (int)strlen(b);
    put(ui, row, col, UI_C_S1, A_BOLD, "%s", coast);
}

/* The driver advisory (a DAS): the predicted arrival at the next timing point following the
 * ghost from here, against the timetable, and the target speed band where the train is. */
static void advisory_line(const Ui *ui, int row, int col, const Cab *c)
{
    CabGhost g;
    if (!c->das.ghost_on || cab_ghost(&c->das, &c->run, &g) < 0 || g.next_st < 0 || cab_over(&c->run))
        return;
    const LineStation *n = &c->run.sim.m.line->stations[g.next_st];
    char clk[16], b[96];
    int n_b = 0;
    if (isfinite(g.eta_clock_s)) {
        double late = g.eta_clock_s - (n->has_arrive ? n->arrive_s : n->depart_s);
        fmt_clock(g.eta_clock_s, clk, sizeof clk);
        char lw[24];
        report_signed(late, 0, lw, sizeof lw); /* no "-0 s" */
        n_b = snprintf(b, sizeof b, "arr %s %s s", clk, lw);
        put(ui, row, col, late > c->run.late_grace_s ? UI_C_BAD : UI_C_GOOD, A_BOLD, "%s", b);
    }
    double lo = c->das.adv.kind != CAB_ADV_NONE ? c->das.adv.lo_kmh : fmax(0, g.target_kmh - CAB_BAND_KMH);
    double hi = c->das.adv.kind != CAB_ADV_NONE ? c->das.adv.hi_kmh : g.target_kmh + CAB_BAND_KMH;
    double v = cab_speed_kmh(&c->run);
    if (hi < 0.5)
        snprintf(b, sizeof b, "  target 0 km/h");
    else
        snprintf(b, sizeof b, "  target %.0f-%.0f km/h", lo, hi);
    put(ui, row, col + n_b, v > hi || v < lo ? UI_C_WARN : 0, 0, "%s", b);
    n_b += (int)strlen(b);
    if (c->das.replans > 0)
        put(ui, row, col + n_b, UI_C_S1, 0, "  re-planned %d", c->das.replans);
}

static void advice_banner(const Ui *ui, int row, const Cab *c)
{
    const Sim *s = &c->run.sim;
    /* the advices of the step being driven: its kept row gathers those of the frames' parts */
    const SimRow *r = c->run.nrows > 0 ? &c->run.rows[c->run.nrows - 1] : &s->row;
    int col = 0;
    mvhline(row, 0, ' ', COLS);
    /* a step's advices are the banner's for a few seconds, not while the train stands after it */
    int recent = s->s.t_s - (r->time_s + r->dt_s) < CAB_BANNER_S;
    if ((r->advice & 1) && recent) {
        put(ui, row, col, UI_C_BANNER_BAD, A_BOLD, " OVERSPEED +%.1f km/h ", r->excess_kmh);
        col += 24;
    }
    if ((r->advice & 2) && recent) {
        char dw[32];
        report_decel_words(r->accel_ms2, s->m.opt.decel_alarm_ms2, dw, sizeof dw);
        put(ui, row, col, UI_C_BANNER_BAD, A_BOLD, " HARSH BRAKING %s m/s2 ", dw);
        col += 28;
    }
    if (s->s.has_delay && report_is_late(s->s.last_delay_s, c->run.late_grace_s)) {
        char dw[48];
        report_delay_words(s->s.last_delay_s, dw, sizeof dw);
        put(ui, row, col, UI_C_BANNER_BAD, A_BOLD, " LATE: %s ", dw);
        col += 9 + (int)strlen(dw);
    }
    if (cab_brake_now(&c->run)) {
        put(ui, row, col, UI_C_WARN, A_REVERSE | A_BOLD, " BRAKE NOW ");
        col += 12;
    }
    if (col == 0)
        put(ui, row, 0, UI_C_GOOD, 0, "no advice");
}

/* The last CAB_STOP_SHOW_M before a stop: a marker and the metres to go, on a gauge of 30
 * cells (10 m each) ending at the stop's km (|), then the stop tolerance past it. */
static void stop_countdown(const Ui *ui, int row, int col, const Cab *c)
{
    double d;
    int ns;
    if (!cab_stop_ahead(&c->run, &d, &ns))
        return;
    double tol = c->run.sim.m.opt.stop_tolerance_m;
    char g[64];
    int npast = (int)ceil(tol / 30.0), head; /* the head's cell: 0 … 29 before, 31 … past */
    if (npast > 20)
        npast = 20;
    if (d >= 0)
        head = (int)fmax(0, fmin(29, floor((CAB_STOP_SHOW_M - d) / 10.0)));
    else
        head = 31 + (int)fmin(npast - 1, floor(-d / 30.0));
    int n = 0;
    g[n++] = '[';
    for (int i = 0; i < 31 + npast; i++)
        g[n++] = i == head ? '>' : i == 30 ? '|' : i < head ? '=' : '.';
    g[n++] = ']';
    g[n] = 0;
    int at = d <= tol && d >= -tol && c->run.sim.s.at_rest;
    if (d >= 0.5)
        put(ui, row, col, UI_C_WARN, A_BOLD | A_REVERSE, " STOP %3.0f m to go ", d);
    else if (d > -0.5)
        put(ui, row, col, UI_C_GOOD, A_BOLD | A_REVERSE, " STOP here         ");
    else
        put(ui, row, col, at ? UI_C_GOOD : UI_C_BAD, A_BOLD | A_REVERSE, " STOP %3.0f m past  ", -d);
    put(ui, row, col + 20, 0, 0, "%s", g);
}

/* The title row: the line, stock and driver (whole in a wide window: issue 26, 200x60 uses its
 * space), the time compression or PAUSED. */
static void draw_title(const Ui *ui, const Cab *c)
{
    const Sim *s = &c->run.sim;
    const Line *l = s->m.line;
    const Stock *st = s->m.stock;
    char buf[64];
    ui_fill_row(0, UI_C_TITLE, ui);
    char ln[160], sn[100], dn[64];
    ui_u8_trunc(ln, sizeof ln, l->name, COLS >= 160 ? 100 : COLS >= 120 ? 60 : 32);
    ui_u8_trunc(sn, sizeof sn, st->name, COLS >= 160 ? 60 : 20);
    ui_u8_trunc(dn, sizeof dn, c->driver, COLS >= 160 ? 40 : 14);
    put(ui, 0, 1, UI_C_TITLE, A_BOLD, "ecodrive  %s  %s  %s", ln, sn, dn);
    int held = cab_held(c) && !cab_over(&c->run);
    snprintf(buf, sizeof buf, "%s x%d ", held ? "PAUSED" : "time", cab_compressions[c->run.comp_idx]);
    put(ui, 0, COLS - (int)strlen(buf) - 1, UI_C_TITLE, held ? A_BOLD | A_BLINK : A_BOLD, "%s", buf);
}

/* The speed panel (rows 2-7, left): the big speed, the limits and the braking curve, km and
 * gradient, the stop countdown. */
static void draw_speed(const Ui *ui, const Cab *c)
{
    const Sim *s = &c->run.sim;
    const Line *l = s->m.line;
    double v = cab_speed_kmh(&c->run), km = cab_km(&c->run);
    double vmax = sim_max_kmh(s, s->s.x_m / 1000.0);
    int over = v > vmax + s->m.opt.overspeed_tolerance_kmh;
    big_number(ui, 2, 1, (int)floor(v + 0.5), over ? UI_C_BAD : UI_C_GOOD);
    put(ui, 7, 1, over ? UI_C_BAD : 0, A_BOLD, "%6.1f km/h", v);
    stop_countdown(ui, 7, 15, c);

    double curve = cab_brake_curve_kmh(&c->run);
    put(ui, 2, 15, 0, 0, "limit now %5.0f km/h", line_limit_kmh(l, s->s.x_m / 1000.0));
    put(ui, 3, 15, over ? UI_C_BAD : 0, 0, "max speed %5.0f km/h", vmax);
    if (isfinite(curve) && curve < 400)
        put(ui, 4, 15, s->s.v_ms * 3.6 > curve ? UI_C_WARN : UI_C_DIM, 0, "brake crv %5.0f km/h", curve);
    else
        put(ui, 4, 15, UI_C_DIM, 0, "brake crv     - km/h");
    put(ui, 5, 15, 0, 0, "km %7.2f  pk %.3f", km, line_pk(l, km));
    int ci = (int)(s->s.x_m / s->m.cell_m);
    ci = ci < 0 ? 0 : ci >= s->m.ncells ? s->m.ncells - 1 : ci;
    put(ui, 6, 15, 0, 0, "gradient %+6.1f %s", s->m.cells[ci].grade * 1000.0, ui->utf8 ? "\u2030" : "o/oo");
}

/* The control and engine panel (rows 2-7 from column 42): the control, acceleration against
 * the harsh-braking alarm, effort, fuel, CO2 and cost, the clock and dwell, the brake gauges. */
static void draw_control(const Ui *ui, const Cab *c)
{
    const Sim *s = &c->run.sim;
    const Line *l = s->m.line;
    const Stock *st = s->m.stock;
    char clk[16];
    int rc = 42;
    char ctl[32];
    control_text(c, ctl, sizeof ctl);
    put(ui, 2, rc, c->run.notch < 0 ? UI_C_BAD : c->run.notch > 0 ? UI_C_GOOD : UI_C_WARN, A_BOLD, "%-10s", ctl);
    control_bar(ui, 2, rc + 12, c);
    const SimRow *r = &s->row;
    /* acceleration now with the control set (the engine's), against the harsh-braking alarm */
    double acc = s->s.at_rest && at_rest_with(c) ? 0 : sim_accel_now(s, c->run.notch), alarm = s->m.opt.decel_alarm_ms2;
    char aw[24];
    report_signed(acc, 2, aw, sizeof aw);
    put(ui, 3, rc, acc < alarm ? UI_C_BAD : acc < 0.8 * alarm ? UI_C_WARN : 0, acc < alarm ? A_BOLD | A_REVERSE : 0,
        "a %5s m/s2%s", aw, acc < alarm ? "!" : " ");
    put(ui, 3, rc + 14, 0, 0, "effort %+6.1f kN", r->effort_kN);
    if (COLS >= 100)
        put(ui, 3, rc + 32, UI_C_DIM, 0, "gear %d  rpm %4.0f  alarm %.1f m/s2", r->gear, r->rpm, alarm);
    double flow = r->fuel_lph_engine * st->engines;
    if (c->run.sim.s.at_rest)
        flow = stock_fuel_lph(st, 0, 0) * st->engines;
    put(ui, 4, rc, 0, 0, "fuel %6.1f l/h   total %7.2f l", flow, s->s.fuel_l);
    /* the part's own km (drive --from): fuel per km driven, not per km from the line's km 0 */
    double dist = s->s.x_m / 1000.0 - l->stations[c->run.part_from].km;
    put(ui, 5, rc, 0, 0, "CO2  %6.1f kg  %5.2f l/km  cost %.2f", s->s.fuel_l * st->co2_kg_per_l,
        dist > 0.05 ? s->s.fuel_l / dist : 0.0, s->s.fuel_l * st->price_per_l);
    fmt_clock(cab_clock_s(&c->run), clk, sizeof clk);
    put(ui, 6, rc, 0, A_BOLD, "clock %s", clk);
    double dwell = sim_dwell_left_s(s);
    if (dwell > 0)
        put(ui, 6, rc + 16, UI_C_WARN, A_BOLD, "DWELL %.0f s", dwell);
    else if (s->s.at_rest && !cab_over(&c->run))
        put(ui, 6, rc + 16, UI_C_DIM, 0, "at rest");

    /* the brake gauges: an indicator (cab_brake_gauges), not the engine's physics */
    put(ui, 7, rc, c->screen.bc_bar > 0.05 ? UI_C_WARN : UI_C_DIM, 0, "brake cyl %3.1f bar  pipe %3.1f bar", c->screen.bc_bar,
        c->screen.bp_bar);
}

/* The timetable rows (8-9): the next station with the time to go, the delay, the advisory. */
static void draw_timetable(const Ui *ui, const Cab *c)
{
    const Sim *s = &c->run.sim;
    const Line *l = s->m.line;
    double km = cab_km(&c->run);
    int ns = cab_next_station(&c->run);
    if (ns >= 0) {
        const LineStation *n = &l->stations[ns];
        char sched[16];
        fmt_clock(n->has_arrive ? n->arrive_s : n->depart_s, sched, sizeof sched);
        char name[120];
        ui_u8_trunc(name, sizeof name, n->name, 28);
        /* time to go: the ghost's arrival from here, else at the speed now */
        CabGhost g;
        double togo = NAN;
        if (c->das.ghost_on && cab_ghost(&c->das, &c->run, &g) == 0 && isfinite(g.eta_clock_s))
            togo = g.eta_clock_s - cab_clock_s(&c->run);
        else if (s->s.v_ms > 0.5)
            togo = (n->km - km) * 1000.0 / s->s.v_ms;
        char tg[48] = "";
        if (isfinite(togo) && togo >= 0 && togo < 36000)
            snprintf(tg, sizeof tg, ", %ld:%02ld to go", lround(togo) / 60, lround(togo) % 60);
        put(ui, 8, 0, 0, 0, "next: %s (%s) km %.1f, %s %s, in %.2f km%s", name, n->stop ? "stop" : "pass", n->km,
            n->has_arrive ? "arr" : "dep", sched, n->km - km, tg);
    } else {
        put(ui, 8, 0, UI_C_GOOD, 0, "terminus reached");
    }
    if (s->s.has_delay) {
        int late = report_is_late(s->s.last_delay_s, c->run.late_grace_s);
        char dw[48];
        report_delay_words(s->s.last_delay_s, dw, sizeof dw);
        put(ui, 9, 0, late ? UI_C_BAD : UI_C_GOOD, A_BOLD | A_REVERSE, " %s ", dw);
    } else {
        put(ui, 9, 0, UI_C_DIM, 0, "timetable: no timing point passed yet");
    }
    advisory_line(ui, 9, 40, c);
}

/* Below: the limits ahead, the profile strip (it grows with the window), the advice banner,
 * the log, the status line and the keys. */
static void draw_below(const Ui *ui, const Cab *c)
{
    char clk[16];
    limits_ahead(ui, 10, c);
    /* the profile strip grows with the window */
    int extra = LINES - UI_MIN_ROWS;
    int nalt = 3 + (extra > 0 ? (extra > 6 ? 3 + (extra - 6) / 4 > 7 ? 7 : 3 + (extra - 6) / 4 : extra / 2) : 0);
    profile_strip(ui, 11, nalt, c);
    int y = 11 + nalt + 3;
    advice_banner(ui, y, c);
    y++;
    int nlog = LINES - 2 - y;
    int first = c->run.nlog - nlog;
    for (int i = first < 0 ? 0 : first; i < c->run.nlog; i++, y++) {
        const CabLogLine *lg = &c->run.log[i];
        fmt_clock(lg->clock_s, clk, sizeof clk);
        put(ui, y, 0, lg->severity == 2 ? UI_C_BAD : lg->severity == 1 ? UI_C_GOOD : 0, 0, "%s  %s", clk, lg->text);
    }
    put(ui, LINES - 2, 0, UI_C_WARN, 0, "%s", c->screen.status);
    put(ui, LINES - 1, 0, UI_C_DIM, 0,
        "a/z notch  b brake  c coast  +- time  spc pause  n skip  g ghost  h help  q quit");
}

/* The cab screen, in its areas: the title, the ghost line, the speed and the control panels,
 * the timetable, what is below. */
void ui_draw_cab(const Ui *ui, const Cab *c)
{
    draw_title(ui, c);
    ghost_line(ui, 1, c);
    draw_speed(ui, c);
    draw_control(ui, c);
    draw_timetable(ui, c);
    draw_below(ui, c);
}

static void box_at(const Ui *ui, int y0, int x0, int h, int w)
{
    ui_attr_on(ui, UI_C_NORMAL, 0);
    for (int y = y0; y < y0 + h && y < LINES; y++)
        mvhline(y, x0, ' ', w);
    mvhline(y0, x0, ACS_HLINE, w);
    mvhline(y0 + h - 1, x0, ACS_HLINE, w);
    mvvline(y0, x0, ACS_VLINE, h);
    mvvline(y0, x0 + w - 1, ACS_VLINE, h);
    mvaddch(y0, x0, ACS_ULCORNER);
    mvaddch(y0, x0 + w - 1, ACS_URCORNER);
    mvaddch(y0 + h - 1, x0, ACS_LLCORNER);
    mvaddch(y0 + h - 1, x0 + w - 1, ACS_LRCORNER);
    ui_attr_off(ui, UI_C_NORMAL, 0);
}

void ui_draw_help(const Ui *ui, const Cab *c)
{
    const UiKey *t = c->run.phase == CAB_RESULTS ? ui_result_keys : ui_drive_keys;
    int n = 0;
    for (const UiKey *k = t; k->fn; k++)
        n += k->label != NULL;
    int lw = 10; /* the label column: the longest label, not cut ("PgUscroll") */
    for (const UiKey *k = t; k->fn; k++)
        if (k->label && ui_u8_width(k->label) > lw)
            lw = ui_u8_width(k->label);
    int w = COLS - 4 < 110 ? COLS - 4 : 110, h = n + 4;
    int y0 = (LINES - h) / 2, x0 = (COLS - w) / 2;
    if (y0 < 0)
        y0 = 0;
    box_at(ui, y0, x0, h > LINES ? LINES : h, w);
    put(ui, y0, x0 + 2, 0, A_BOLD, " keys (%s) ", c->run.phase == CAB_RESULTS ? "results" : "driving");
    int y = y0 + 2;
    for (const UiKey *k = t; k->fn && y < LINES - 1; k++) {
        if (!k->label)
            continue;
        put(ui, y, x0 + 2, UI_C_WARN, A_BOLD, "%s", k->label);
        char line[160];
        snprintf(line, sizeof line, "%s", k->help);
        int room = w - lw - 6;
        line[room > 0 && room < (int)sizeof line ? room : 0] = 0;
        put(ui, y, x0 + lw + 4, 0, 0, "%s", line);
        y++;
    }
    put(ui, y0 + h - 1, x0 + 2, UI_C_DIM, 0, " any key closes ");
}

void ui_draw_quit(const Ui *ui, const Cab *c)
{
    (void)c;
    int w = 64, h = 7;
    int y0 = (LINES - h) / 2, x0 = (COLS - w) / 2;
    box_at(ui, y0, x0, h, w);
    put(ui, y0 + 1, x0 + 2, UI_C_BAD, A_BOLD, "Quit this run?");
    put(ui, y0 + 2, x0 + 2, 0, 0, "y    quit now (the run is kept as aborted)");
    put(ui, y0 + 3, x0 + 2, 0, 0, "r    end the run here and see the results");
    put(ui, y0 + 4, x0 + 2, 0, 0, "s    save it and quit: `ecodrive drive --resume` goes on");
    put(ui, y0 + 5, x0 + 2, 0, 0, "any other key: go on driving");
}

void ui_draw(const Ui *ui, const Cab *c)
{
    erase();
    if (COLS < UI_MIN_COLS || LINES < UI_MIN_ROWS) {
        char b[96];
        snprintf(b, sizeof b, "PAUSED: enlarge the window to %dx%d (now %dx%d)", UI_MIN_COLS, UI_MIN_ROWS, COLS, LINES);
        int n = (int)strlen(b);
        int col = COLS > n ? (COLS - n) / 2 : 0;
        mvaddnstr(LINES / 2, col, b, COLS - col);
        if (LINES > 2)
            mvaddnstr(LINES / 2 + 1, 0, "q y quits", COLS);
        return;
    }
    if (c->run.phase == CAB_RESULTS)
        ui_draw_results(ui, c);
    else
        ui_draw_cab(ui, c);
    if (c->screen.overlay == CAB_OV_HELP)
        ui_draw_help(ui, c);
    else if (c->screen.overlay == CAB_OV_QUIT)
        ui_draw_quit(ui, c);
}
