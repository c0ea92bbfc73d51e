/* Cab tests: the pacing (real time × compression), the skip key, the controls, the
 * key table, the rows kept for the graphs and the trace, the quit rules, and every
 * screen drawn into a curses screen on /dev/null at 80x24, 60x20 and 200x60. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "scratch.h"

#include "../src/fnv.h"
#include "../ui/plot.h"
#include "../scores/coach_store.h"
#include "../scores/parts.h"
#include "../scores/report.h"
#include "../scores/store.h"
#include "../src/report.h"
#include "../ui/cab_save.h"
#include "../ui/runplot.h"
#include "../ui/ui.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <wchar.h>

typedef struct Fix {
    RunSetup rs;
    Cab      cab;
    char     tmp[64];
} Fix;

/* Drive on after a skip: a skip that stops before a braking point lands paused (issue 26,
 * finding 9); the driver goes on (Space) and the clock runs. */
static int drive_on(Cab *c, double real_dt_s)
{
    c->run.paused = 0;
    return cab_advance(c, real_dt_s);
}

static int fix_setup(void **state)
{
    Fix *f = calloc(1, sizeof *f);
    assert_int_equal(scratch_open("test-ui", f->tmp, sizeof f->tmp), 0);
    setup_defaults(&f->rs);
    assert_int_equal(setup_load(&f->rs), ED_GO_ON);
    EdError err;
    assert_int_equal(cab_init(&f->cab, &f->rs, &err), 0);
    static char db[128];
    snprintf(db, sizeof db, "%s/scores.db", f->tmp);
    f->cab.db_path = db;
    f->cab.driver = "tester";
    *state = f;
    return 0;
}

static int fix_teardown(void **state)
{
    Fix *f = *state;
    cab_free(&f->cab);
    setup_free(&f->rs);
    assert_int_equal(scratch_remove(f->tmp), 0);
    free(f);
    return 0;
}

/* Ten seconds of wall time at 8× owe 80 s of simulated time: at rest it is all waited. */
static void test_pacing_at_rest_runs_the_clock_at_8x(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    assert_int_equal(cab_compressions[c->run.comp_idx], 8);
    for (int i = 0; i < 200; i++)
        cab_advance(c, 0.05);
    assert_true(fabs(c->run.sim.s.t_s - 80.0) < 1e-6);
    assert_true(c->run.sim.s.x_m == 0);
    assert_int_equal(c->run.nrows, 0); /* a row per step taken (the state at its start and the step) */
}

/* Under power the engine is stepped while a whole step is owed: the clock the driver
 * sees (engine time + owed) is real time × compression, within one step. */
static void test_pacing_under_power_keeps_real_time_times_compression(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    cab_set_notch(&c->run, 6);
    c->run.comp_idx = 4; /* 16× */
    for (int i = 0; i < 400; i++)
        cab_advance(c, 0.025); /* 10 s */
    assert_true(fabs(c->run.sim.s.t_s + c->run.owed_s - 160.0) < 1e-6);
    assert_true(fabs(cab_clock_s(&c->run) - c->run.sim.origin_depart_s - 160.0) < 0.05 * 16);
    assert_true(fabs(c->run.owed_s) < 0.05 * 16);
    assert_true(c->run.sim.s.x_m > 1000.0);
    /* a row per grid step started (the frames' parts of one step are one row) */
    assert_int_equal(c->run.nrows, (int)ceil(c->run.sim.s.x_m / 100.0 - 1e-6));
    assert_true(cab_speed_kmh(&c->run) == c->run.sim.s.v_ms * 3.6);
}

static void test_pause_stops_the_clock(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    assert_int_equal(ui_dispatch(c, ' '), UI_REDRAW);
    assert_int_equal(cab_advance(c, 5.0), 0);
    assert_true(c->run.sim.s.t_s == 0);
    ui_dispatch(c, 'p');
    assert_int_equal(cab_advance(c, 1.0), 1);
    assert_true(c->run.sim.s.t_s > 0);
}

/* The controller, time and pause keys (one action each in ui/ui_keys.c): from a notch, what
 * each key leaves on the 592 (full brake -4), and the messages they give. */
static void test_controller_time_and_pause_keys(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    static const struct { double from; int key; double to; } steps[] = {
        {0, KEY_UP, 1}, {1, 'a', 2}, {6, 'a', 6}, {-2, KEY_UP, -1.5}, {3, KEY_DOWN, 2}, {0, 'z', -0.5},
        {-4, 'z', -4}, {4, '2', 2}, {0, '6', 6}, {6, '0', 0}, {5, 'b', -0.5}, {-1, KEY_RIGHT, -1.5},
        {-4, 'b', -4}, {-1, KEY_LEFT, -0.5}, {3, KEY_LEFT, 3}, {0, KEY_LEFT, 0}, {2, 'x', -4}, {-3, 'c', 0},
        {4, 'C', 0}, {0, 'A', 1},
    };
    for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++) {
        cab_set_notch(&c->run, steps[i].from);
        assert_int_equal(ui_dispatch(c, steps[i].key), UI_REDRAW);
        if (c->run.notch != steps[i].to)
            fail_msg("key %d from notch %g: %g, expected %g", steps[i].key, steps[i].from, c->run.notch, steps[i].to);
    }
    int k = c->run.comp_idx;
    ui_dispatch(c, '+');
    assert_int_equal(c->run.comp_idx, k + 1);
    ui_dispatch(c, '=');
    assert_int_equal(c->run.comp_idx, k + 2);
    ui_dispatch(c, '-');
    assert_int_equal(c->run.comp_idx, k + 1);
    char want[32];
    snprintf(want, sizeof want, "time x%d", cab_compressions[k + 1]);
    assert_string_equal(c->screen.status, want);
    ui_dispatch(c, 19);
    assert_true(c->run.paused);
    assert_string_equal(c->screen.status, "paused (Ctrl-Q or Space goes on)");
    ui_dispatch(c, 19); /* Ctrl-S again: still paused */
    assert_true(c->run.paused);
    ui_dispatch(c, 17);
    assert_false(c->run.paused);
    assert_string_equal(c->screen.status, "running");
    ui_dispatch(c, 'P');
    assert_true(c->run.paused);
    assert_string_equal(c->screen.status, "paused");
    ui_dispatch(c, ' ');
    assert_false(c->run.paused);
    assert_string_equal(c->screen.status, "running");
}

/* Pauses that pause (issue 15): the help, the quit dialog, the start screen and a window too
 * small hold the clock (the train ran on behind them).  (The cap on catching up after a stall,
 * UI_MAX_FRAME_S a turn, is tests/cab_trust_rel.sh's: Ctrl-Z.) */
static void test_overlays_holds_and_stalls_do_not_run_the_clock(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    ui_dispatch(c, '6');
    for (int i = 0; i < 100 && c->run.sim.s.x_m <= 0; i++)
        cab_advance(c, 0.1);
    double t0 = c->run.sim.s.t_s, x0 = c->run.sim.s.x_m;
    assert_true(x0 > 0);
    ui_dispatch(c, 'h');
    assert_int_equal(cab_advance(c, 5.0), 0);
    ui_dispatch(c, 'x'); /* any key closes the help; the key is not acted on */
    assert_int_equal(c->screen.overlay, CAB_OV_NONE);
    ui_dispatch(c, 'q');
    assert_int_equal(cab_advance(c, 5.0), 0);
    ui_dispatch(c, 'n'); /* go on driving */
    c->run.hold = CAB_HOLD_START;
    assert_int_equal(cab_advance(c, 5.0), 0);
    assert_true(c->run.sim.s.t_s == t0 && c->run.sim.s.x_m == x0);
    ui_dispatch(c, KEY_RESIZE); /* not a key the driver pressed */
    assert_int_equal(c->run.hold, CAB_HOLD_START);
    /* issue 26, finding 11: help on the start screen, and closing it, do not start the clock */
    ui_dispatch(c, 'h');
    assert_int_equal(c->run.hold, CAB_HOLD_START);
    ui_dispatch(c, 'x');
    assert_int_equal(c->screen.overlay, CAB_OV_NONE);
    assert_int_equal(c->run.hold, CAB_HOLD_START);
    assert_int_equal(cab_advance(c, 5.0), 0);
    ui_dispatch(c, '6');
    assert_int_equal(c->run.hold, 0);
}

static void test_controls_notch_brake_and_clamps(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    ui_dispatch(c, '6');
    assert_true(c->run.notch == 6);
    ui_dispatch(c, KEY_UP);
    assert_true(c->run.notch == 6); /* no notch 7 */
    ui_dispatch(c, 'z');
    assert_true(c->run.notch == 5);
    ui_dispatch(c, 'c');
    assert_true(c->run.notch == 0);
    ui_dispatch(c, KEY_DOWN);
    assert_true(c->run.notch == -0.5);
    ui_dispatch(c, 'b');
    assert_true(c->run.notch == -1.0);
    ui_dispatch(c, KEY_RIGHT);
    assert_true(c->run.notch == -1.5);
    ui_dispatch(c, 'B'); /* Caps Lock: B is b (issue 15: it released the brake) */
    assert_true(c->run.notch == -2.0);
    ui_dispatch(c, KEY_LEFT);
    assert_true(c->run.notch == -1.5);
    ui_dispatch(c, KEY_LEFT);
    assert_true(c->run.notch == -1.0);
    ui_dispatch(c, 'a');
    assert_true(c->run.notch == -0.5);
    ui_dispatch(c, 'x');
    assert_true(c->run.notch == -4);
    ui_dispatch(c, 'C');
    assert_true(c->run.notch == 0);
    ui_dispatch(c, 'X');
    assert_true(c->run.notch == -4);
    assert_int_equal(ui_dispatch(c, KEY_F(1)), UI_REDRAW);
    assert_int_equal(c->screen.overlay, CAB_OV_HELP);
    ui_dispatch(c, ' ');
    assert_int_equal(c->screen.overlay, CAB_OV_NONE);
    ui_dispatch(c, 'b');
    assert_true(c->run.notch == -4); /* the brake ends at -4 */
    cab_set_notch(&c->run, -1.3);
    assert_true(c->run.notch == -1.5);
    ui_dispatch(c, '3');
    assert_true(c->run.notch == 3);
    for (int i = 0; i < 10; i++)
        ui_dispatch(c, '+');
    assert_int_equal(cab_compressions[c->run.comp_idx], 64);
    for (int i = 0; i < 10; i++)
        ui_dispatch(c, '-');
    assert_int_equal(cab_compressions[c->run.comp_idx], 1);
}

/* Every key in the tables has a help line (the help overlay is drawn from them). */
static void test_every_key_is_documented(void **state)
{
    (void)state;
    const UiKey *tables[2] = {ui_drive_keys, ui_result_keys};
    for (int t = 0; t < 2; t++) {
        assert_non_null(tables[t][0].label);
        for (const UiKey *k = tables[t]; k->fn; k++)
            if (k->label)
                assert_true(k->help && *k->help);
    }
}

/* Skip from rest with no power does nothing; with notch 6 it stops at the first advice
 * (overspeed: the 592 passes 120 km/h before the first stop), then at the braking point. */
static void test_skip_stops_at_advice_and_braking_point(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    assert_int_equal(cab_skip(c), 0);
    assert_non_null(strstr(c->screen.status, "take power"));
    cab_set_notch(&c->run, 6);
    int n = cab_skip(c);
    assert_true(n > 10);
    assert_int_equal(c->run.sim.counts[EV_OVERSPEED], 1);
    assert_true(c->run.sim.row.advice & 1);
    assert_non_null(strstr(c->run.log[c->run.nlog - 1].text, "OVERSPEED"));
    /* the skip stops a few seconds before the braking point for the stop at km 6.5 (issue 15,
     * finding 4: it arrived with BRAKE NOW showing, over the curve) */
    c->run.comp_idx = CAB_NCOMP - 1; /* at 64x (issue 26, finding 9): the skip lands paused */
    cab_skip(c);
    assert_non_null(strstr(c->screen.status, "braking point ahead"));
    assert_false(cab_brake_now(&c->run));
    assert_true(c->run.paused);
    double t0 = c->run.sim.s.t_s;
    assert_int_equal(cab_advance(c, 1.0), 0); /* a second of wall time: nothing moves */
    assert_true(c->run.sim.s.t_s == t0);
    c->run.comp_idx = 3;
    for (int i = 0; i < 2000 && !cab_brake_now(&c->run); i++)
        drive_on(c, 0.05);
    double warn_s = c->run.sim.s.t_s - t0;
    print_message("skip: %.1f s before BRAKE NOW, at %.1f km/h\n", warn_s, cab_speed_kmh(&c->run));
    assert_true(warn_s >= 2.0 && warn_s <= 12.0);
    assert_true(c->run.sim.s.x_m < 6500.0);
    /* holding n: never past the stop */
    double x0 = c->run.sim.s.x_m;
    for (int i = 0; i < 50; i++)
        cab_skip(c);
    assert_non_null(strstr(c->screen.status, "no skip"));
    assert_true(c->run.sim.s.x_m == x0);
    assert_int_equal(c->run.sim.counts[EV_MISSED_STOP], 0);
    assert_int_equal(c->run.sim.s.next_station, 1);
}

/* Holding n with too weak a brake never runs through a stop: no skip leaves its window moving. */
static void test_skip_never_past_a_stop(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    cab_set_notch(&c->run, 6);
    cab_skip(c);
    cab_skip(c); /* before the braking point for the stop at km 6.5 */
    for (int i = 0; i < 2000 && !cab_brake_now(&c->run); i++)
        drive_on(c, 0.05);
    cab_set_notch(&c->run, -0.5);
    for (int i = 0; i < 200; i++)
        cab_skip(c);
    const LineStation *st = &c->run.sim.m.line->stations[1];
    assert_true(st->stop);
    assert_int_equal(c->run.sim.counts[EV_MISSED_STOP], 0);
    assert_int_equal(c->run.sim.s.next_station, 1);
    assert_true(c->run.sim.s.x_m <= st->km * 1000.0 + c->run.sim.m.opt.stop_tolerance_m);
    assert_non_null(strstr(c->screen.status, "brake for the stop at"));
}

/* Braking from the braking point stops at the station; the dwell is served by a skip. */
static void test_skip_brake_to_a_stop_at_the_station(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    cab_set_notch(&c->run, 6);
    cab_skip(c);
    cab_skip(c);
    for (int i = 0; i < 2000 && !cab_brake_now(&c->run); i++) /* a few seconds on to BRAKE NOW */
        drive_on(c, 0.05);
    cab_set_notch(&c->run, -2.5);
    for (int i = 0; i < 10 && !c->run.sim.s.at_rest; i++)
        cab_skip(c);
    assert_true(c->run.sim.s.at_rest);
    assert_true(c->run.sim.timing[1].stopped);
    assert_true(fabs(c->run.sim.timing[1].stop_error_m) < 150);
    assert_true(sim_dwell_left_s(&c->run.sim) > 0);
    cab_skip(c); /* serves the dwell */
    assert_true(sim_dwell_left_s(&c->run.sim) == 0);
    assert_int_equal(c->run.sim.counts[EV_DEPART], 1);
}

/* What is shown is the engine's state (issue 15, finding 3): every frame the speed, km and
 * clock shown are the engine's own (no figure extrapolated towards the next grid point), the
 * row the screen reads is the step being driven (effort > 0, not "at rest", rpm above idle
 * while moving under notch 6), km never goes backwards, a brake release never raises the shown
 * speed, and a control change takes effect where the key was pressed: the next row starts at
 * the km shown then (off the 100 m grid), with the new control. */
static void test_shown_is_the_engines_state_and_a_key_splits_the_step(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    cab_set_notch(&c->run, 6);
    double km_prev = 0;
    int frames = 0;
    for (; frames < 4000 && c->run.sim.s.v_ms * 3.6 < 80; frames++) {
        drive_on(c, 0.05);
        assert_true(fabs(cab_km(&c->run) - c->run.sim.s.x_m / 1000.0) < 1e-12);
        assert_true(fabs(cab_speed_kmh(&c->run) - c->run.sim.s.v_ms * 3.6) < 1e-12);
        assert_true(fabs(cab_clock_s(&c->run) - c->run.sim.origin_depart_s - c->run.sim.s.t_s) < 1e-9);
        assert_true(cab_km(&c->run) >= km_prev);
        km_prev = cab_km(&c->run);
        if (c->run.sim.s.x_m > 0) {
            const SimRow *r = sim_row(&c->run.sim);
            assert_false(c->run.sim.s.at_rest);
            assert_true(r->effort_kN > 0);
            assert_true(r->rpm > 800);
            assert_true(r->notch == 6);
        }
    }
    assert_true(c->run.sim.s.v_ms * 3.6 >= 80);
    /* pressed between grid points: the brake takes effect here */
    double km_key = cab_km(&c->run);
    assert_true(fmod(km_key * 1000.0 + 1e-6, 100.0) > 1e-3);
    cab_set_notch(&c->run, -2);
    int n0 = c->run.nrows;
    drive_on(c, 0.05);
    assert_true(c->run.nrows > n0);
    assert_true(fabs(c->run.rows[n0].km - km_key) < 1e-9);
    assert_true(c->run.rows[n0].notch == -2);
    for (int i = 0; i < 20; i++) { /* 1 s at 8x */
        double v0 = cab_speed_kmh(&c->run), k0 = cab_km(&c->run);
        drive_on(c, 0.05);
        assert_true(cab_speed_kmh(&c->run) < v0);
        assert_true(cab_km(&c->run) >= k0);
    }
    double v_before = cab_speed_kmh(&c->run), km_rel = cab_km(&c->run);
    cab_set_notch(&c->run, 0); /* release: coast */
    assert_true(cab_speed_kmh(&c->run) == v_before);
    n0 = c->run.nrows;
    drive_on(c, 0.05);
    assert_true(cab_speed_kmh(&c->run) <= v_before + 0.05);
    assert_true(cab_km(&c->run) >= km_rel);
    assert_true(fabs(c->run.rows[n0].km - km_rel) < 1e-9 && c->run.rows[n0].notch == 0);
    /* a steady control keeps one row per grid step: the rows of the notch-6 start are on the grid */
    for (int i = 1; i + 1 < c->run.nrows && c->run.rows[i].notch == 6; i++)
        assert_true(fabs(c->run.rows[i].km * 10.0 - floor(c->run.rows[i].km * 10.0 + 0.5)) < 1e-9);
}

/* Driving to the end with the skip key finishes the run, keeps a row per step, writes
 * a trace with one line per row, and records the run in the store. */
static void test_drive_to_the_end_rows_trace_and_record(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    cab_set_notch(&c->run, 6);
    for (int i = 0; i < 2000 && !cab_over(&c->run); i++)
        if (cab_skip(c) == 0) /* no skip past a stop: through it by frames */
            drive_on(c, 1.0);
    assert_true(cab_over(&c->run));
    assert_int_equal(c->run.phase, CAB_RESULTS);
    assert_int_equal(c->run.aborted, 0);
    assert_true(c->run.nrows >= 201 && c->run.nrows <= 210);
    assert_true(c->run.rows[0].km == 0);
    /* through the terminus at notch 6: on past the end to the stop window's end, a missed stop */
    assert_true(fabs(c->run.rows[c->run.nrows - 1].km - (20.0 + c->run.sim.m.opt.stop_tolerance_m / 1000.0)) < 1e-9);
    assert_true(c->run.sim.timing[3].reached && !c->run.sim.timing[3].stopped);
    for (int i = 1; i < c->run.nrows; i++)
        assert_true(c->run.rows[i].time_s >= c->run.rows[i - 1].time_s);
    char path[128];
    snprintf(path, sizeof path, "%s/t.csv", f->tmp);
    EdError err;
    assert_int_equal(cab_write_trace(&c->run, path, &err), 0);
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    int lines = 0, line_claim = 0;
    char buf[1024];
    while (fgets(buf, sizeof buf, fp)) {
        lines += buf[0] != '#'; /* the header and a row a step; comments say where it comes from */
        line_claim |= strncmp(buf, "# line = ", 9) == 0;
    }
    fclose(fp);
    assert_int_equal(lines, c->run.nrows + 1);
    assert_true(line_claim);
    cab_record(c);
    assert_int_equal((int)strlen(c->out.store_id), 32);
    assert_true(isfinite(c->out.score));
    RunPlot rp;
    assert_int_equal(runplot_build(&rp, &c->run.sim, c->run.rows, c->run.nrows), 0);
    assert_int_equal(rp.g[0].ns, 2);
    assert_int_equal(rp.g[1].s[2].n, c->run.nrows);
    assert_true(rp.g[0].xclock);
    runplot_free(&rp);
}

/* q asks; another key goes on; r ends the run (aborted) and shows the results; y quits. */
static void test_quit_needs_confirmation(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    cab_set_notch(&c->run, 6);
    cab_skip(c);
    assert_int_equal(ui_dispatch(c, 'q'), UI_REDRAW);
    assert_int_equal(c->screen.overlay, CAB_OV_QUIT);
    assert_int_equal(ui_dispatch(c, 'n'), UI_REDRAW);
    assert_int_equal(c->run.phase, CAB_DRIVING);
    ui_dispatch(c, 'q');
    assert_int_equal(ui_dispatch(c, 'r'), UI_REDRAW);
    assert_int_equal(c->run.phase, CAB_RESULTS);
    assert_int_equal(c->run.aborted, 1);
    assert_non_null(strstr(c->screen.status, "aborted"));
    assert_int_equal(ui_dispatch(c, 'q'), UI_QUIT);
}

/* With no usable store an aborted run is kept as a trace in the data directory. */
static void test_aborted_run_without_store_is_kept_as_a_trace(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    c->db_path = "/nonexistent-dir/x/scores.db";
    cab_set_notch(&c->run, 6);
    cab_skip(c);
    cab_end(c, 1);
    cab_record(c);
    assert_non_null(strstr(c->out.saved_path, f->tmp));
    assert_non_null(strstr(c->out.saved_path, "/ecodrive/aborted-demo-"));
    assert_int_equal(access(c->out.saved_path, R_OK), 0);
}


/* No data directory (XDG_DATA_HOME a regular file): an aborted run with no --db is neither
 * stored, kept pending nor kept as a trace, so its whole record is the cab's to print
 * (kept.lost_json; the drive then exits 1).  It used to say "aborted run NOT saved: no data
 * directory", keep nothing, and exit 0. */
static void test_no_data_directory_loses_no_run(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    char xdg0[256], file[128];
    snprintf(xdg0, sizeof xdg0, "%s", getenv("XDG_DATA_HOME"));
    snprintf(file, sizeof file, "%s/a-file", f->tmp);
    FILE *fp = fopen(file, "w");
    fclose(fp);
    setenv("XDG_DATA_HOME", file, 1);
    unsetenv("ECODRIVE_DB");
    c->db_path = NULL;
    cab_set_notch(&c->run, 6);
    cab_skip(c);
    cab_end(c, 1);
    cab_record(c);
    setenv("XDG_DATA_HOME", xdg0, 1);
    assert_non_null(c->out.kept.lost_json);
    assert_non_null(strstr(c->out.kept.lost_json, "\"format\":\"ecodrive-pending-run\""));
    assert_non_null(strstr(c->out.kept.lost_json, "\"driver\":\"tester\""));
    assert_null(strchr(c->out.kept.lost_json, '\n')); /* one line */
    assert_non_null(strstr(c->screen.status, "NOT stored nor kept pending"));
}

static void draw_at(const Ui *ui, const Cab *c, int rows, int cols);
static int  screen_has(const char *needle);

/* Issue 15, finding 8: the results of a whole Valencia–Cuenca at 80x24 (5 of its 13 points at
 * once) and 100x30: every timing point reachable by scrolling (Down, PgDn, End, Home), whole
 * names, per section the time and fuel against the plan and the biggest loss in words. */
/* Does a screen row start with text (ASCII screens)? */
static int row_starts(const char *text)
{
    for (int y = 0; y < LINES; y++) {
        char b[512];
        b[0] = 0;
        mvinnstr(y, 0, b, (int)sizeof b - 1);
        if (strncmp(b, text, strlen(text)) == 0)
            return 1;
    }
    return 0;
}

static void debrief_reaches_every_timing_point(Cab *c, const RunSetup *rs)
{
    assert_int_equal(cab_ghost_plan(&c->das, &c->run, rs), 0);
    cab_end(c, 0);
    cab_debrief(c);
    assert_int_equal(c->out.ndebrief, 12);
    double secs_l = 0, shown[12];
    for (int k = 0; k < 12; k++) {
        assert_true(c->out.debrief[k].covered && isfinite(c->out.debrief[k].fuel_l) && isfinite(c->out.debrief[k].plan_fuel_l));
        secs_l += c->out.debrief[k].fuel_l;
        shown[k] = c->out.debrief[k].fuel_l;
    }
    /* issue 26, finding 11: the sections are the whole run (the wait at the origin in the
     * first), and rounded as one they add up to the total shown (42.30 against 42.4 l before) */
    assert_true(fabs(secs_l - c->run.sim.s.fuel_l) < 1e-6);
    report_round_parts(shown, 12, 2, shown);
    double shown_l = 0;
    for (int k = 0; k < 12; k++)
        shown_l += shown[k];
    assert_true(fabs(shown_l - round(c->run.sim.s.fuel_l * 100) / 100) < 1e-6);
    print_message("sections %.4f l, engine %.4f l, shown %.2f l\n", secs_l, c->run.sim.s.fuel_l, shown_l);
    FILE *out = fopen("/dev/null", "w"), *in = fopen("/dev/null", "r");
    SCREEN *scr = newterm("xterm-256color", out, in);
    assert_non_null(scr);
    Ui ui;
    ui_setup(&ui);
    ui.utf8 = 0; /* the test runs in the C locale: the names in ASCII, one letter each */
    const Line *l = c->run.sim.m.line;
    static const int sizes[2][2] = {{24, 80}, {30, 100}};
    for (int z = 0; z < 2; z++) {
        resizeterm(sizes[z][0], sizes[z][1]);
        int vis = ui_results_rows(c);
        assert_true(vis >= 5 && vis < l->nstations);
        int seen[64] = {0};
        ui_dispatch(c, KEY_HOME);
        for (int step = 0; step < 2 * l->nstations; step++) {
            draw_at(&ui, c, sizes[z][0], sizes[z][1]);
            for (int i = 0; i < l->nstations; i++) {
                char a[LINE_NAME];
                ui_ascii(a, sizeof a, l->stations[i].name);
                seen[i] |= screen_has(a);
            }
            ui_dispatch(c, step < 4 ? KEY_DOWN : KEY_NPAGE);
        }
        for (int i = 0; i < l->nstations; i++)
            if (!seen[i])
                fail_msg("%dx%d: timing point %s never shown", sizes[z][1], sizes[z][0], l->stations[i].name);
        ui_dispatch(c, KEY_END);
        draw_at(&ui, c, sizes[z][0], sizes[z][1]);
        assert_true(screen_has("Carboneras de Guadazaon")); /* 23 characters, whole */
        assert_false(row_starts(" Valencia Sant Isidre ")); /* the origin's row (its km at 100 columns) */
        assert_true(screen_has("biggest loss: "));
        assert_true(screen_has("timing point"));
        ui_dispatch(c, KEY_HOME);
        draw_at(&ui, c, sizes[z][0], sizes[z][1]);
        assert_true(row_starts(" Valencia Sant Isidre "));
        assert_true(screen_has(sizes[z][1] >= 100 ? "0.0    dep" : "      dep")); /* no km column under 100 */
        assert_true(screen_has("h help  q quit")); /* the key line whole at 80x24 too */
        if (sizes[z][1] < 100) /* "what differs" has room at 80x24: a phrase, not its first letters */
            assert_true(screen_has("what differs") && (screen_has(" faster") || screen_has(" slower")
                                                       || screen_has("no coast (plan km")));
        ui_dispatch(c, KEY_UP);
        assert_int_equal(c->screen.res_scroll, 0);
    }
    endwin();
    delscreen(scr);
    fclose(out);
    fclose(in);
}

/* Salvador Zuriaga 2016: a whole Valencia–Cuenca in a training session. A simple driver on the skip key
 * (power, brake at the braking point, release under the limit, leave after a stop)
 * gets there in fewer than 450 key presses: minutes, not the 3 h of the timetable. */
static void test_valencia_cuenca_by_skip_in_few_keys(void **state)
{
    (void)state;
    if (getenv("ECODRIVE_VALGRIND"))
        skip(); /* the long line's keys and figures: release and ASan; the memory: the demo cases */
    RunSetup rs;
    setup_defaults(&rs);
    rs.line_arg = "valencia-cuenca";
    assert_int_equal(setup_load(&rs), ED_GO_ON);
    Cab c;
    EdError err;
    assert_int_equal(cab_init(&c, &rs, &err), 0);
    int keys = 0;
    cab_set_notch(&c.run, 6);
    keys++;
    while (!cab_over(&c.run) && keys < 2000) {
        double v = c.run.sim.s.v_ms * 3.6, vmax = sim_max_kmh(&c.run.sim, c.run.sim.s.x_m / 1000.0);
        if (c.run.sim.s.at_rest && c.run.notch <= 0) {
            cab_set_notch(&c.run, 6);
            keys++;
        } else if (cab_brake_now(&c.run) || v > vmax + 2 || strstr(c.screen.status, "braking point")
                   || strstr(c.screen.status, "brake for the stop")) {
            cab_set_notch(&c.run, -2.5);
            keys++;
        } else if (c.run.notch < 0 && v < cab_brake_curve_kmh(&c.run) - 5 && v < vmax - 10) {
            cab_set_notch(&c.run, 6);
            keys++;
        }
        if (cab_skip(&c) == 0) /* no skip (a braking point close, a stop ahead): drive on by frames */
            drive_on(&c, 0.5);
        keys++;
    }
    print_message("vc: over %d keys %d km %.2f v %.1f notch %.1f status %s\n", cab_over(&c.run), keys, cab_km(&c.run), cab_speed_kmh(&c.run), c.run.notch, c.screen.status);
    assert_true(cab_over(&c.run));
    assert_true(keys < 450);
    print_message("valencia-cuenca: %d keys, %.0f min driven\n", keys, c.run.sim.s.t_s / 60);
    debrief_reaches_every_timing_point(&c, &rs);
    cab_free(&c);
    setup_free(&rs);
}

/* A curses screen to draw on (written to /dev/null, read back with winch), and its Ui. */
typedef struct TestScreen {
    FILE   *out, *in;
    SCREEN *scr;
    Ui      ui;
} TestScreen;

static void screen_open(TestScreen *t, int utf8)
{
    t->out = fopen("/dev/null", "w");
    t->in = fopen("/dev/null", "r");
    t->scr = newterm("xterm-256color", t->out, t->in);
    assert_non_null(t->scr);
    ui_setup(&t->ui);
    if (!utf8)
        t->ui.utf8 = 0;
}

static void screen_close(TestScreen *t)
{
    endwin();
    delscreen(t->scr);
    fclose(t->out);
    fclose(t->in);
}

static void draw_at(const Ui *ui, const Cab *c, int rows, int cols)
{
    resizeterm(rows, cols);
    ui_draw(ui, c);
    wnoutrefresh(stdscr);
    doupdate();
}

/* Does the screen show needle anywhere (wide-character read, so UTF-8 screens count too)? */
static int screen_has(const char *needle)
{
    wchar_t want[128], row[512];
    mbstowcs(want, needle, 127);
    want[127] = 0;
    for (int y = 0; y < LINES; y++) {
        row[0] = 0;
        if (mvinnwstr(y, 0, row, (int)(sizeof row / sizeof row[0]) - 1) == ERR)
            continue;
        if (wcsstr(row, want))
            return 1;
    }
    return 0;
}

/* What each screen must show: the notice below 80x24 (when it fits), else the cab's title and
 * key line or the results' heading, and the overlay asked for. */
static void assert_screen(const Cab *c, int rows, int cols)
{
    if (rows < UI_MIN_ROWS || cols < UI_MIN_COLS) {
        if (cols >= 60 && rows >= 3 && !screen_has("enlarge the window"))
            fail_msg("%dx%d: no 'enlarge the window' notice", cols, rows);
        return;
    }
    if (c->screen.overlay == CAB_OV_HELP && !screen_has("keys ("))
        fail_msg("%dx%d: no help overlay", cols, rows);
    if (c->screen.overlay == CAB_OV_QUIT && !screen_has("Quit this run?"))
        fail_msg("%dx%d: no quit overlay", cols, rows);
    if (c->screen.overlay != CAB_OV_NONE)
        return;
    if (c->run.phase == CAB_RESULTS) {
        if (!screen_has("RESULTS"))
            fail_msg("%dx%d: no results heading", cols, rows);
        /* the debrief: the score broken down, the loss against the plan, the timing points */
        if (!isnan(c->out.score) && (!screen_has("base 100.0") || !screen_has("+ fuel bonus") || !screen_has("late")
                                  || !screen_has("not finished")))
            fail_msg("%dx%d: the score is not broken down", cols, rows);
        for (int i = 0; !isnan(c->out.score) && i < PARTS_N; i++) /* every part, by the table's words */
            if (!screen_has(parts_fields[i].title))
                fail_msg("%dx%d: the score's part %s is not shown", cols, rows, parts_fields[i].column);
        if (c->out.nplan_pts > 0 && !screen_has("biggest loss: "))
            fail_msg("%dx%d: no biggest loss against the plan", cols, rows);
        if (!screen_has("Los Tejares del Monte"))
            fail_msg("%dx%d: no timing point in the table", cols, rows);
    } else if (!screen_has("ecodrive") || !screen_has("h help") || !screen_has("km/h")) {
        fail_msg("%dx%d: the cab's title, speed or key line is missing", cols, rows);
    }
}

/* Every screen at every size: 80x24, below it (the notice), and large; overlays too. */
static void test_screens_draw_at_every_size(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    TestScreen ts;
    screen_open(&ts, 1);
    Ui ui = ts.ui;
    static const int sizes[][2] = {{24, 80}, {20, 60}, {5, 10}, {30, 100}, {60, 200}, {1, 1}};
    assert_int_equal(cab_ghost_plan(&c->das, &c->run, &((Fix *)*state)->rs), 0); /* with the ghost on the cab */
    cab_set_notch(&c->run, 6);
    for (int phase = 0; phase < 2; phase++) {
        for (int ov = 0; ov < 3; ov++) {
            c->screen.overlay = (CabOverlay)ov;
            for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
                for (int utf = 0; utf < 2; utf++) {
                    ui.utf8 = utf;
                    for (int g = 0; g < 5; g++) {
                        c->screen.graph = g;
                        draw_at(&ui, c, sizes[k][0], sizes[k][1]);
                        assert_screen(c, sizes[k][0], sizes[k][1]);
                    }
                }
            }
        }
        c->screen.overlay = CAB_OV_NONE;
        for (int i = 0; i < 2000 && !cab_over(&c->run); i++)
            if (cab_skip(c) == 0) /* no skip past a stop: through it by frames */
                drive_on(c, 1.0);
        assert_true(cab_over(&c->run));
        cab_record(c);
    }
    screen_close(&ts);
}

/* Issue 26, finding 11: the train's mark on the profile strip does not cover a limit number
 * (at km 15.5 the 60 starts where the train stands: drawn just past it, ">60"; before, the mark
 * covered its first digit, ">0"); a 200x60 window shows a long log (20 lines, not the last 6). */
static void test_strip_marks_leave_the_limits_and_a_wide_log(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    TestScreen ts;
    screen_open(&ts, 0);
    sim_place(&c->run.sim, 15.5, 0, 900);
    draw_at(&ts.ui, c, 30, 100);
    assert_true(screen_has(">60"));
    for (int i = 0; i < 20; i++)
        cab_log(&c->run, 0, "log line %02d", i);
    draw_at(&ts.ui, c, 60, 200);
    int shown = 0;
    for (int i = 0; i < 20; i++) {
        char b[32];
        snprintf(b, sizeof b, "log line %02d", i);
        shown += screen_has(b);
    }
    print_message("200x60: %d of 20 log lines shown\n", shown);
    assert_int_equal(shown, 20);
    draw_at(&ts.ui, c, 24, 80); /* 80x24: the latest that fit */
    assert_true(screen_has("log line 19") && !screen_has("log line 00"));
    screen_close(&ts);
}

/* Issue 26, finding 12: the brake gauges, an indicator (cab_brake_gauges): released 0.0 / 5.0
 * bar; full brake held 2 s (one lag) 3.8 (1 - 1/e) = 2.40 bar in the cylinder, 5 - 1.5 (1 - 1/e) =
 * 4.05 in the pipe; then 3.8 / 3.5; half brake 1.9 / 4.25; shown at 80x24 and 200x60. */
static void test_brake_gauges_follow_the_brake_with_a_lag(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    cab_brake_gauges(&c->screen, &c->run);
    assert_true(fabs(c->screen.bc_bar) < 1e-12 && fabs(c->screen.bp_bar - 5.0) < 1e-12);
    c->run.notch = -c->run.sim.m.stock->brake_max_position;
    double t0 = c->run.sim.s.t_s;
    c->run.sim.s.t_s = t0 + 2.0; /* the gauges read the clock only */
    cab_brake_gauges(&c->screen, &c->run);
    assert_true(fabs(c->screen.bc_bar - 3.8 * (1 - exp(-1))) < 1e-9);
    assert_true(fabs(c->screen.bp_bar - (5.0 - 1.5 * (1 - exp(-1)))) < 1e-9);
    TestScreen ts;
    screen_open(&ts, 0);
    draw_at(&ts.ui, c, 24, 80);
    assert_true(screen_has("brake cyl 2.4 bar  pipe 4.1 bar"));
    draw_at(&ts.ui, c, 60, 200);
    assert_true(screen_has("brake cyl 2.4 bar  pipe 4.1 bar"));
    c->run.sim.s.t_s = t0 + 60;
    cab_brake_gauges(&c->screen, &c->run);
    assert_true(fabs(c->screen.bc_bar - 3.8) < 1e-6 && fabs(c->screen.bp_bar - 3.5) < 1e-6);
    c->run.notch = -c->run.sim.m.stock->brake_max_position / 2;
    c->run.sim.s.t_s = t0 + 120;
    cab_brake_gauges(&c->screen, &c->run);
    assert_true(fabs(c->screen.bc_bar - 1.9) < 1e-6 && fabs(c->screen.bp_bar - 4.25) < 1e-6);
    screen_close(&ts);
    c->run.sim.s.t_s = t0;
    c->run.notch = 0;
}

/* A screen row as text (ASCII screens). */
static void screen_row(int row, char *buf, int n)
{
    buf[0] = 0;
    mvinnstr(row, 0, buf, n - 1);
}

static int plan_notch_from_km(const OptimizeReport *r, double km)
{
    for (int k = 0; k < r->npts; k++)
        if (r->pts[k].km > km + 1e-6)
            return (int)(r->pts[k].notch * 2);
    return (int)(r->pts[r->npts - 1].notch * 2);
}

/* Issue 6: the ghost of the optimizer's plan.  At the start it is computed for the same
 * line, stock and options; waiting at the origin puts the driver behind it by the time
 * waited; while driving, its km and notch are optimize_ghost_at's for the cab's clock, the
 * notch "here" is the plan's control over its step from the driver's km, "coast from km X"
 * is optimize_coast_from_km's and lies ahead; the cab line shows it and g hides it. */
static void test_ghost_follows_the_plan_and_g_hides_it(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    CabGhost g;
    assert_int_equal(cab_ghost(&c->das, &c->run, &g), -1); /* none before it is planned */
    assert_int_equal(cab_ghost_plan(&c->das, &c->run, &f->rs), 0);
    assert_true(c->das.ghost_ok && c->das.ghost_on);
    assert_true(c->das.plan.npts > 150 && c->das.plan.finished && c->das.plan.worst_delay_s <= 0);
    assert_non_null(strstr(c->run.log[c->run.nlog - 1].text, "ghost: fuel-minimal plan"));

    /* 60 s at rest at the origin (7.5 s of wall time at 8x): the ghost has left */
    drive_on(c, 7.5);
    assert_true(fabs(c->run.sim.s.t_s - 60.0) < 1e-6);
    assert_int_equal(cab_ghost(&c->das, &c->run, &g), 0);
    assert_true(g.at.km > 0.3 && g.at.km < 3.0);
    assert_true(fabs(g.ahead_m + g.at.km * 1000.0) < 1e-6);
    assert_true(fabs(g.ahead_s + 60.0) < 1e-6); /* the plan left km 0 at 0 s */
    assert_int_equal((int)(g.here_notch * 2), plan_notch_from_km(&c->das.plan, 0));
    assert_true(g.here_notch > 0);

    /* the screen at 80x24 (ASCII): the ghost line on row 1, its mark on the track row */
    TestScreen ts;
    screen_open(&ts, 0);
    Ui ui = ts.ui;
    draw_at(&ui, c, 24, 80);
    char row1[128], track[128];
    screen_row(1, row1, sizeof row1);
    screen_row(15, track, sizeof track);
    assert_non_null(strstr(row1, "ghost G km "));
    assert_non_null(strstr(row1, "behind (60 s)"));
    assert_non_null(strstr(row1, "here: notch "));
    assert_non_null(strstr(row1, "coast from km "));
    assert_non_null(strchr(track, 'G'));
    assert_int_equal(ui_dispatch(c, 'g'), UI_REDRAW);
    assert_int_equal(c->das.ghost_on, 0);
    assert_non_null(strstr(c->screen.status, "ghost hidden"));
    draw_at(&ui, c, 24, 80);
    screen_row(1, row1, sizeof row1);
    screen_row(15, track, sizeof track);
    assert_null(strstr(row1, "coast from"));
    assert_non_null(strstr(row1, "ghost hidden"));
    assert_null(strchr(track, 'G'));
    ui_dispatch(c, 'g');
    assert_int_equal(c->das.ghost_on, 1);
    draw_at(&ui, c, 24, 80);
    screen_row(1, row1, sizeof row1);
    assert_non_null(strstr(row1, "coast from km "));
    screen_close(&ts);

    /* driving: stepped by the pacing and by skips, to the end */
    cab_set_notch(&c->run, 6);
    int checks = 0, coasts = 0;
    for (int i = 0; i < 400 && !cab_over(&c->run); i++) {
        if (i % 3)
            cab_skip(c);
        else
            drive_on(c, 0.3);
        if (cab_brake_now(&c->run))
            cab_set_notch(&c->run, -2.5);
        else if (c->run.sim.s.at_rest || (c->run.notch < 0 && c->run.sim.s.v_ms * 3.6 < cab_brake_curve_kmh(&c->run) - 10))
            cab_set_notch(&c->run, 6);
        if (cab_over(&c->run))
            break;
        assert_int_equal(cab_ghost(&c->das, &c->run, &g), 0);
        double t = cab_clock_s(&c->run) - c->run.sim.origin_depart_s, km = cab_km(&c->run);
        OptimizePoint ref;
        assert_int_equal(optimize_ghost_at(&c->das.plan, t, &ref), 0);
        assert_true(g.at.km == ref.km && g.at.notch == ref.notch && g.at.time_s == ref.time_s);
        assert_true(fabs(g.ahead_m - (km - ref.km) * 1000.0) < 1e-6);
        assert_int_equal((int)(g.here_notch * 2), plan_notch_from_km(&c->das.plan, km));
        double ck = optimize_coast_from_km(&c->das.plan, km);
        assert_true(isnan(ck) ? isnan(g.coast_km) : g.coast_km == ck);
        if (isfinite(g.coast_km)) {
            assert_true(g.coast_km >= km - 1e-6); /* ahead of the train */
            int k = 1;
            while (k < c->das.plan.npts && fabs(c->das.plan.pts[k - 1].km - g.coast_km) > 1e-9)
                k++;
            assert_true(k < c->das.plan.npts);
            coasts++;
        }
        checks++;
    }
    assert_true(cab_over(&c->run));
    print_message("ghost: %d checks, %d with a coast ahead\n", checks, coasts);
    assert_true(checks >= 20 && coasts >= 10);
}

/* A timetable the train cannot keep (Los Tejares, km 6.5, due 60 s after leaving):
 * the cab drives without a ghost, its log line and the ghost line say why, g says so. */
static void test_no_ghost_when_the_timetable_cannot_be_kept(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    LineStation *st = &f->rs.line.stations[1];
    assert_true(st->has_arrive && st->stop);
    st->arrive_s = f->rs.line.stations[0].depart_s + 60;
    assert_int_equal(cab_ghost_plan(&c->das, &c->run, &f->rs), -1);
    assert_int_equal(c->das.ghost_ok, 0);
    assert_int_equal(c->das.plan.npts, 0);
    assert_non_null(strstr(c->run.log[c->run.nlog - 1].text, "no ghost: the plan cannot keep the timetable"));
    CabGhost g;
    assert_int_equal(cab_ghost(&c->das, &c->run, &g), -1);
    ui_dispatch(c, 'g');
    assert_int_equal(c->das.ghost_on, 0);
    assert_non_null(strstr(c->screen.status, "no ghost"));
    cab_set_notch(&c->run, 6);
    cab_skip(c); /* drives as before */
    assert_true(c->run.sim.s.x_m > 1000);
}

/* Readable without UTF-8 and without colour (issue 15, finding 9): under LANG=C the names are
 * ASCII (á é ñ ç … without their accents, one character each); in monochrome the graphs'
 * series each have their own marker, in the plot and in the legend. */
static void test_ascii_names_and_monochrome_legends(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    char a[64];
    ui_ascii(a, sizeof a, "Buñol Cañete Almodóvar Façade Straße ÀÉÎÕÜ");
    assert_string_equal(a, "Bunol Canete Almodovar Facade Strase AEIOU");
    ui_ascii(a, sizeof a, "km \xe2\x80\xb0 \xff");
    assert_string_equal(a, "km ? ?");
    TestScreen ts;
    screen_open(&ts, 0);
    Ui ui = ts.ui;
    cab_log(&c->run, 0, "ready at %s", c->run.sim.m.line->stations[0].name);
    draw_at(&ui, c, 30, 100);
    assert_true(screen_has("Villanueva de Practicas"));
    assert_false(screen_has("Pr?"));
    cab_set_notch(&c->run, 6);
    for (int i = 0; i < 2000 && !cab_over(&c->run); i++)
        if (cab_skip(c) == 0)
            drive_on(c, 1.0);
    assert_true(cab_over(&c->run));
    ui.utf8 = 1;
    ui.color = 0;
    c->screen.graph = 1;
    draw_at(&ui, c, 30, 100);
    assert_true(screen_has("RESULTS"));
    assert_true(screen_has("* speed"));
    assert_true(screen_has("+ max speed"));
    assert_true(screen_has(". altitude m"));
    screen_close(&ts);
}

/* The workbench's error panels (issue 14): a few stop spikes do not set the y range; a clean
 * error of ±1 km/h keeps its own range (nothing fixed). */
static void test_robust_range_clips_stop_spikes(void **state)
{
    (void)state;
    double v[1000], lo, hi;
    for (int i = 0; i < 1000; i++)
        v[i] = sin(i * 0.1); /* −1 … 1 */
    plot_robust_range(v, 1000, &lo, &hi);
    assert_true(lo >= hi); /* within 5–95 % ± (width + 1): nothing to fix */
    for (int i = 0; i < 1000; i++)
        v[i] = i < 980 ? sin(i * 0.1) : (i % 2 ? 30.0 : -40.0); /* 2 % spikes, as at the stops */
    v[5] = NAN;
    plot_robust_range(v, 1000, &lo, &hi);
    /* 5–95 %: sin's ≈ ±0.99 (width ≈ 2), widened by ≈ 3 each side */
    assert_true(hi > 3.5 && hi < 4.5);
    assert_true(lo < -3.5 && lo > -4.5);
}

/* Practise a part (issue 15): Los Tejares - Peñarroble on the demo line, driven by the ghost's
 * own controls.  The train starts at rest at km 6.5 at 08:06:00; the run ends at rest at
 * Peñarroble (no further); it is recorded as a part: the options say so (its own leaderboard
 * group), only its timing point, 11 km, and the fuel reference is the plan of that part (the
 * cab's own ghost plan, computed independently of the score). */
static void test_practise_a_part_is_scored_as_a_part(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    assert_int_equal(cab_set_part(c, 2, 1), -1);
    assert_int_equal(cab_set_part(c, 1, 2), 0);
    assert_true(cab_is_part(&c->run));
    assert_true(fabs(cab_km(&c->run) - 6.5) < 1e-9);
    char clk[16];
    line_format_time(cab_clock_s(&c->run), clk, sizeof clk);
    assert_string_equal(clk, "08:06:00");
    assert_int_equal(cab_ghost_plan(&c->das, &c->run, &f->rs), 0);
    assert_true(fabs(c->das.plan.pts[0].km - 6.5) < 1e-9);
    for (int i = 0; i < 40000 && !cab_over(&c->run); i++) {
        CabGhost g;
        if (cab_ghost(&c->das, &c->run, &g) == 0 && g.here_notch != c->run.notch) {
            c->run.notch = g.here_notch; /* the plan's brake positions, finer than the keys' */
            c->run.pv_ok = 0;
        }
        drive_on(c, 0.05);
    }
    assert_true(cab_over(&c->run));
    assert_int_equal(c->run.aborted, 0);
    assert_true(fabs(cab_km(&c->run) - 17.5) < 0.05);
    cab_record(c);
    assert_int_equal((int)strlen(c->out.store_id), 32);
    Store *st;
    EdError err;
    RunRecord r;
    assert_int_equal(store_open(&st, c->db_path, &err), 0);
    assert_int_equal(store_get_run(st, c->out.store_id, &r, &err), 1);
    store_close(st);
    assert_non_null(strstr(r.options, ",\"part\":{\"from\":1,\"to\":2}}"));
    assert_int_equal(r.status, RUN_FINISHED);
    /* issue 26, finding 7: "late" stored as the results count it (beyond the policy's tolerance) */
    assert_int_equal(r.late_events, report_late_count(&c->run.sim, c->run.part_from, c->run.part_to, c->run.late_grace_s));
    assert_int_equal(r.ntiming, 1);
    assert_int_equal(r.timing[0].idx, 2);
    assert_true(r.timing[0].reached && r.timing[0].stopped);
    assert_true(fabs(r.distance_km - 11.0) < 0.05);
    assert_string_equal(r.parts.ref_kind, "plan");
    assert_true(fabs(r.parts.ref_fuel_l - c->das.plan.fuel_l) < 1e-6);
    assert_true(fabs(r.fuel_l - c->das.plan.fuel_l) < 0.05 * c->das.plan.fuel_l);
    print_message("part: %.2f l against the part's plan %.2f l, score %.1f\n", r.fuel_l, c->das.plan.fuel_l,
                  r.parts.score);
    /* the results describe the part as recorded: its time (on time with the plan: about
     * 08:15:00 − 08:06:00 = 540 s), its 11 km, the delay at Peñarroble; the debrief only its section */
    RunTotals t;
    report_totals_part(&c->run.sim, c->run.part_from, c->run.part_to, &t);
    assert_true(fabs(t.time_s - r.time_s) < 1e-9 && fabs(t.distance_km - r.distance_km) < 1e-9);
    assert_true(fabs(t.delay_s - r.delay_s) < 1e-9 && fabs(t.time_s - 540) < 30);
    assert_int_equal(c->out.ndebrief, 3);
    assert_false(c->out.debrief[0].covered || c->out.debrief[2].covered);
    assert_true(c->out.debrief[1].covered && isfinite(c->out.debrief[1].fuel_l) && isfinite(c->out.debrief[1].plan_fuel_l));
    assert_true(fabs(c->out.debrief[1].fuel_l - r.fuel_l) < 0.05);
    print_message("part results: %.0f s (timetable 540 s), %.2f km, delay %+.0f s\n", t.time_s, t.distance_km,
                  t.delay_s);
    /* issue 26, finding 8: the part's plan to its arrival at Peñarroble, not its dwell there: a
     * driver who follows the plan is as fast as it (not "31 s faster") */
    print_message("part section: %.0f s against the plan's %.0f s\n", c->out.debrief[1].time_s, c->out.debrief[1].plan_time_s);
    assert_true(fabs(c->out.debrief[1].time_s - c->out.debrief[1].plan_time_s) < 10);
    /* issue 26, finding 8: `scores show RUN` (report_run_debrief, from the stored record) says
     * what the cab's debrief says: the part's own plan (the cab's ghost, planned apart), only
     * the part's section, the same time, fuel and plan figures, "at Peñarroble", not the terminus */
    ReportRunDebrief sd;
    char why[400];
    assert_int_equal(store_open(&st, c->db_path, &err), 0);
    int sr = report_run_debrief(st, &r, &f->rs.line, &f->rs.stock, &f->rs.opt, &sd, why, sizeof why);
    store_close(st);
    assert_int_equal(sr, 0);
    assert_true(sd.part && sd.from == 1 && sd.to == 2);
    assert_true(fabs(sd.plan_fuel_l - c->das.plan.fuel_l) < 1e-6);
    assert_int_equal(sd.nsec, c->out.ndebrief);
    for (int k = 0; k < sd.nsec; k++) {
        const DebriefSection *a = &c->out.debrief[k], *b = &sd.sec[k];
        assert_int_equal(a->covered, b->covered);
        if (!a->covered)
            continue;
        print_message("section %d: cab %.1f s %.3f l, plan %.1f s %.3f l; scores show %.1f s %.3f l, plan %.1f s %.3f l\n",
                      k, a->time_s, a->fuel_l, a->plan_time_s, a->plan_fuel_l, b->time_s, b->fuel_l, b->plan_time_s,
                      b->plan_fuel_l);
        assert_true(fabs(a->time_s - b->time_s) < 0.5 && fabs(a->plan_time_s - b->plan_time_s) < 0.5);
        assert_true(fabs(a->fuel_l - b->fuel_l) < 0.005 && fabs(a->plan_fuel_l - b->plan_fuel_l) < 0.005);
        char wa[128], wb[128];
        debrief_why(a, 0, wa, sizeof wa);
        debrief_why(b, 0, wb, sizeof wb);
        assert_string_equal(wa, wb);
    }
    assert_int_equal(sd.worst, c->out.worst);
    assert_string_equal(report_run_end_name(&r), "Peñarroble");
    assert_string_equal(report_end_name(&f->rs.line, c->run.part_from, c->run.part_to), "Peñarroble");
    assert_string_equal(report_end_name(&f->rs.line, 0, f->rs.line.nstations - 1), "the terminus");
    report_run_debrief_free(&sd);
    record_free(&r);
}


/* Issue 26, finding 6/7: one rule for a delay's words and signs (cab, debrief, scores show). */
static void test_delay_words_and_signs_one_rule(void **state)
{
    (void)state;
    char b[64];
    report_delay_words(6, b, sizeof b);
    assert_string_equal(b, "late 6 s");
    report_delay_words(9.4, b, sizeof b);
    assert_string_equal(b, "late 9 s");
    report_delay_words(-0.3, b, sizeof b);
    assert_string_equal(b, "on time");
    report_delay_words(-6, b, sizeof b);
    assert_string_equal(b, "6 s ahead");
    report_delay_words(125, b, sizeof b);
    assert_string_equal(b, "late 2 min 05 s");
    assert_true(report_is_late(31, 30) && !report_is_late(6, 30) && !report_is_late(NAN, 30));
    report_signed(-0.004, 1, b, sizeof b);
    assert_string_equal(b, "0.0");
    report_signed(-0.0, 0, b, sizeof b);
    assert_string_equal(b, "0");
    report_signed(3.21, 1, b, sizeof b);
    assert_string_equal(b, "+3.2");
    report_decel_words(-0.503, -0.5, b, sizeof b);
    assert_string_equal(b, "-0.503");
    report_decel_words(-0.62, -0.5, b, sizeof b);
    assert_string_equal(b, "-0.62");
    /* finding 11: section fuel rounded as one adds up to the total (each on its own: 0.99) */
    double v[4] = {0.334, 0.333, NAN, 0.333}, o[4];
    report_round_parts(v, 4, 2, o);
    assert_true(fabs(o[0] - 0.34) < 1e-12 && fabs(o[1] - 0.33) < 1e-12 && isnan(o[2]) && fabs(o[3] - 0.33) < 1e-12);
}

/* Issue 26, findings 1-4: following the advisory into Los Tejares (the keys' steps only) brings
 * the train to rest within 20 m of the platform; during the dwell it says hold with target 0;
 * at rest after the dwell it has re-planned from the state and cues the departure with power. */
static void test_advisory_brakes_to_the_platform_then_holds_and_departs(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    assert_int_equal(cab_ghost_plan(&c->das, &c->run, &f->rs), 0);
    /* 700 m before the stop at 70 km/h, on the plan's time there */
    double t_first = NAN;
    for (int k = 0; k < c->das.plan.npts; k++)
        if (c->das.plan.pts[k].km >= 5.8) {
            t_first = c->das.plan.pts[k].time_s;
            break;
        }
    sim_place(&c->run.sim, 5.8, 70, t_first);
    c->run.pv_ok = 0;
    int stop_seen = 0;
    for (int i = 0; i < 3000 && !c->run.sim.s.at_rest; i++) {
        cab_advise(&c->das, &c->run);
        assert_true(c->das.adv.kind == CAB_ADV_PLAN || c->das.adv.kind == CAB_ADV_STOP);
        if (c->das.adv.kind == CAB_ADV_STOP) {
            stop_seen = 1;
            assert_true(c->das.adv.notch <= 1);
            assert_true(fabs(c->das.adv.notch * 2 - round(c->das.adv.notch * 2)) < 1e-9); /* a key's step */
            if (cab_km(&c->run) > 6.45)
                assert_true(c->das.adv.hi_kmh < 25); /* no power, no 9-19 km/h at the platform */
        }
        cab_set_notch(&c->run, c->das.adv.notch);
        drive_on(c, 0.05);
    }
    assert_true(stop_seen);
    const TimingResult *tr = &c->run.sim.timing[1];
    assert_true(tr->stopped);
    assert_true(fabs(tr->stop_error_m) <= 20);
    cab_advise(&c->das, &c->run);
    assert_int_equal(c->das.adv.kind, CAB_ADV_HOLD);
    assert_true(c->das.adv.hi_kmh == 0 && c->das.adv.notch <= 0 && isfinite(c->das.adv.depart_clock_s));
    /* at rest somewhere new: a re-plan from here */
    assert_int_equal(cab_replan_due(&c->das, &c->run, cab_held(c)), 1);
    assert_int_equal(cab_replan(&c->das, &c->run), 0);
    assert_int_equal(cab_replan_due(&c->das, &c->run, cab_held(c)), 0);
    drive_on(c, sim_dwell_left_s(&c->run.sim) / 8.0 + 0.01);
    cab_advise(&c->das, &c->run);
    assert_int_equal(c->das.adv.kind, CAB_ADV_DEPART);
    assert_true(c->das.adv.notch >= 1);
}

/* Issue 29: the run's record keeps what the live advisory showed.  Driven headless as the screen
 * loop drives it (frames: the clock, a re-plan when due, the advice shown), always at full power
 * but for the brakes the advisory asks (so it stops at every platform), never coasting: the
 * advisory re-plans, and the record's advice is the re-plans' band, not the plan's (the band's
 * middle more than 10 km/h from the plan's speed at the same km on some of it); coach judges the
 * run's adherence against it (against: shown), and the band it showed holds the driver more of
 * the way than the plan's does (measured: 12 re-plans, 49 of 220 records off the plan's speed,
 * in the band shown 69 % of the way against the plan's 18 %, leaving it cost 7.4 l against 13.8). */
static void test_record_keeps_what_the_advisory_showed(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    assert_int_equal(cab_ghost_plan(&c->das, &c->run, &f->rs), 0);
    c->run.comp_idx = 2; /* 4x */
    for (int i = 0; i < 20000 && !cab_over(&c->run); i++) {
        drive_on(c, 0.25);
        if (cab_replan_due(&c->das, &c->run, cab_held(c)))
            cab_replan(&c->das, &c->run);
        cab_advise(&c->das, &c->run);
        cab_note_shown(&c->das, &c->run);
        const CabAdvice *a = &c->das.adv;
        cab_set_notch(&c->run, a->kind == CAB_ADV_HOLD ? 0 : a->notch < 0 || a->kind == CAB_ADV_STOP ? a->notch : 6);
    }
    assert_true(cab_over(&c->run));
    assert_true(c->das.replans > 0);
    size_t n = c->das.shown.len / STORE_ADVICE_REC;
    assert_true(n > 150 && !c->das.shown.failed); /* a record a 100 m step at least */
    int off_plan = 0;
    for (size_t i = 0, k = 0; i < n; i++) {
        double km, target, notch;
        int kind;
        assert_int_equal(trace_codec_advice_get(c->das.shown.buf, c->das.shown.len, i, &km, &target, &notch, &kind), 0);
        if (kind != CAB_ADV_PLAN)
            continue;
        while (k + 1 < (size_t)c->das.plan.npts && c->das.plan.pts[k + 1].km <= km)
            k++;
        off_plan += fabs(target - c->das.plan.pts[k].speed_kmh) > 10.0;
    }
    if (!(off_plan > 10))
        fail_msg("%d re-plans, but the advice recorded is the plan's but for %d records of %zu", c->das.replans, off_plan, n);
    cab_record(c);
    assert_int_equal((int)strlen(c->out.store_id), 32);
    Store *st;
    EdError err;
    assert_int_equal(store_open(&st, c->db_path, &err), 0);
    RunRecord r;
    assert_int_equal(store_get_run(st, c->out.store_id, &r, &err), 1);
    assert_true(r.advice_len == c->das.shown.len && memcmp(r.advice, c->das.shown.buf, r.advice_len) == 0);
    record_free(&r);
    CoachQuery q = {"tester", NULL, NULL, 1};
    CoachReport cr;
    assert_int_equal(coach_store_driver(st, &q, &cr, &err), 0);
    assert_int_equal(cr.ncoached, 1);
    assert_int_equal(cr.cab_runs_shown, 1);
    assert_true(cr.runs[0].adh_shown);
    Adherence shown = cr.runs[0].adh, plan;
    /* the same run against the plan */
    Sim sim;
    assert_int_equal(sim_init(&sim, &f->rs.line, &f->rs.stock, &f->rs.opt, &err), 0);
    DrivePt *pts = NULL, *pp = NULL;
    int np = debrief_from_rows(c->run.rows, c->run.nrows, &pts), npp = debrief_from_plan(&c->das.plan, &pp);
    assert_int_equal(coach_adherence(&sim, pts, np, pp, npp, &plan), 0);
    if (!(shown.in_band_share > plan.in_band_share + 0.05))
        fail_msg("in the band it showed %.2f of the way, in the plan's %.2f", shown.in_band_share, plan.in_band_share);
    sim_free(&sim);
    free(pts);
    free(pp);
    coach_report_free(&cr);
    store_close(st);
}

/* A saved run keeps what its advisory showed so far: resumed, the record goes on from it. */
static void test_saved_run_keeps_what_the_advisory_showed(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    char *argv[] = {"drive", "--line", "demo", NULL};
    c->argc = 3;
    c->argv = argv;
    assert_int_equal(cab_ghost_plan(&c->das, &c->run, &f->rs), 0);
    c->run.comp_idx = 3;
    for (int i = 0; i < 200 && cab_km(&c->run) < 3.0; i++) {
        drive_on(c, 0.25);
        cab_advise(&c->das, &c->run);
        cab_note_shown(&c->das, &c->run);
        cab_set_notch(&c->run, 6);
    }
    assert_true(c->das.shown.len >= 20 * STORE_ADVICE_REC);
    EdError err;
    assert_int_equal(cab_save(c, &err), 0);
    Cab c2;
    assert_int_equal(cab_init(&c2, &f->rs, &err), 0);
    assert_int_equal(cab_resume(&c2, c->save_path, &err), 0);
    assert_true(c2.das.shown.len == c->das.shown.len && memcmp(c2.das.shown.buf, c->das.shown.buf, c->das.shown.len) == 0);
    size_t before = c2.das.shown.len;
    c2.das.adv = c->das.adv;
    c2.das.adv.notch += 1; /* another advice at the same km: one more record */
    cab_note_shown(&c2.das, &c2.run);
    assert_int_equal(c2.das.shown.len, before + STORE_ADVICE_REC);
    cab_free(&c2);
    unlink(c->save_path);
}

/* Issue 26, finding 5: a re-plan on the move that disagrees with the last prediction for its stop
 * by more than the re-plan lag is refused and said so; the same answer a second time is taken. */
static void test_outlier_replan_is_refused_then_confirmed(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    assert_int_equal(cab_ghost_plan(&c->das, &c->run, &f->rs), 0);
    cab_set_notch(&c->run, 5);
    for (int i = 0; i < 400 && cab_km(&c->run) < 2.0; i++)
        drive_on(c, 0.05);
    assert_true(c->run.sim.s.v_ms > 5);
    c->das.replan_stop = 1;          /* as if the last re-plan had said Los Tejares 200 s late */
    c->das.replan_delay_s = 200;
    assert_int_equal(cab_replan(&c->das, &c->run), -1);
    assert_int_equal(c->das.replans, 0);
    assert_int_equal(c->das.live.npts, 0); /* the ghost stays the plan */
    assert_non_null(strstr(c->run.log[c->run.nlog - 1].text, "re-plan refused: Los Tejares del Monte"));
    assert_non_null(strstr(c->run.log[c->run.nlog - 1].text, "against +200 s before"));
    assert_int_equal(cab_replan(&c->das, &c->run), 0); /* the same answer again: taken */
    assert_int_equal(c->das.replans, 1);
    assert_true(fabs(c->das.replan_delay_s) < 60);
}

/* ---- a saved run is untrusted input (issue 28) ---- */

/* The bytes of the file at path (whole) into *len; malloc'd. */
static char *slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    assert_int_equal(fread(b, 1, (size_t)n, fp), (size_t)n);
    fclose(fp);
    *len = (size_t)n;
    return b;
}

/* path with content b (len bytes, the old checksum trailer cut) and a checksum made for it:
 * an edit the file's checksum does not catch, so the value checks are what refuse it. */
static void write_resummed(const char *path, const char *b, size_t len)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(b, 1, len - 21, fp), len - 21);
    fprintf(fp, "sum %016llx\n", (unsigned long long)ed_fnv1a(ED_FNV_OFFSET, b, len - 21));
    fclose(fp);
}

/* A fresh cab on the fixture's line resumes path: 0 or -1 with err. */
static int resume_fresh(Fix *f, const char *path, EdError *err)
{
    Cab c2;
    EdError e0;
    assert_int_equal(cab_init(&c2, &f->rs, &e0), 0);
    c2.db_path = f->cab.db_path;
    c2.driver = "tester";
    int rc = cab_resume(&c2, path, err);
    if (rc == 0) { /* what was resumed drives on, under the sanitizers too */
        cab_set_notch(&c2.run, 6);
        for (int k = 0; k < 3 && c2.run.phase == CAB_DRIVING; k++)
            cab_skip(&c2);
    }
    cab_free(&c2);
    return rc;
}

/* Every field of a save is checked before any is used: an index past the line's stations, a
 * negative or non-finite fuel, a time of -1e12 s, a notch of 1e9, a row's station or fuel —
 * each refused with the field named (the old reader took them: a wild write in depart_if_due,
 * a wild read in fill_row, garbage runs recorded).  The header may carry no --db or --trace,
 * a changed byte fails the checksum, and a link is not resumed. */
static void test_saved_run_is_untrusted_input(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    char *argv[] = {"drive", "--line", "demo", "--trace", "victim.csv", "--db", "other.db", "--time", "16", NULL};
    c->argc = 9;
    c->argv = argv;
    EdError err;
    /* a save taken anywhere on the way resumes: at rest at the origin, under power, braking,
     * standing at a stop, dwelling, leaving it */
    Cab *w = calloc(1, sizeof *w);
    assert_int_equal(cab_init(w, &f->rs, &err), 0);
    w->db_path = c->db_path;
    w->driver = "tester";
    int k = 0;
    for (; k < 40 && w->run.phase == CAB_DRIVING; k++) {
        cab_set_notch(&w->run, k % 7 == 5 ? -2 : k % 7 == 6 ? 0 : 6);
        if (k)
            cab_skip(w);
        w->save_path[0] = 0;
        if (cab_save(w, &err) != 0)
            fail_msg("save %d: %s", k, err.msg);
        if (resume_fresh(f, w->save_path, &err) != 0)
            fail_msg("a save at km %.3f (step %d) is refused: %s:%d: %s", w->run.sim.s.x_m / 1000, k, err.file, err.line,
                     err.msg);
        unlink(w->save_path);
    }
    print_message("saves at %d points resumed, up to km %.2f of %.2f\n", k, w->run.sim.s.x_m / 1000, w->run.sim.m.length_m / 1000);
    cab_free(w);
    free(w);
    cab_set_notch(&c->run, 6);
    for (int k = 0; k < 4; k++)
        cab_skip(c);
    assert_true(c->run.sim.s.x_m > 500 && c->run.nrows > 2);
    assert_int_equal(cab_save(c, &err), 0);
    char path[600];
    snprintf(path, sizeof path, "%s", c->save_path);
    size_t len;
    char *good = slurp(path, &len);
    /* the header names no output nor store */
    assert_null(strstr(good, "victim.csv"));
    assert_null(strstr(good, "other.db"));
    assert_non_null(strstr(good, "arg --time\narg 16\n"));
    if (resume_fresh(f, path, &err) != 0)
        fail_msg("a good save is refused: %s:%d: %s", err.file, err.line, err.msg);

    /* where the parts start: the state after its signature line, the cab's after the engine's */
    char *st = strstr(good, "\nstate\n");
    assert_non_null(st);
    size_t off_state = (size_t)(st + 7 - good);
    size_t off_s = (size_t)(strchr(good + off_state, '\n') + 1 - good);
    char *simbytes = NULL;
    size_t simlen = 0;
    FILE *m = open_memstream(&simbytes, &simlen);
    assert_int_equal(sim_save_state(&c->run.sim, m), 0);
    fclose(m);
    free(simbytes);
    size_t off_cab = off_state + simlen;
    size_t off_rows = off_cab + 2 * sizeof(double) + 9 * sizeof(int);

    struct { size_t off; int is_int; double v; const char *named; } bad[] = {
        {off_s + offsetof(SimState, dwell_station), 1, 1e6, "dwell_station"},
        {off_s + offsetof(SimState, pend_station), 1, 1e6, "pend_station"},
        {off_s + offsetof(SimState, stopped_at), 1, -7, "stopped_at"},
        {off_s + offsetof(SimState, next_station), 1, 99, "next_station"},
        {off_s + offsetof(SimState, overspeed_event), 1, 5000, "overspeed_event"},
        {off_s + offsetof(SimState, gear), 1, 9, "gear"},
        {off_s + offsetof(SimState, fuel_l), 0, -991.9, "fuel_l"},
        {off_s + offsetof(SimState, fuel_l), 0, NAN, "fuel_l"},
        {off_s + offsetof(SimState, t_s), 0, -1e12, "t_s"},
        {off_s + offsetof(SimState, notch), 0, 1e9, "notch"},
        {off_s + offsetof(SimState, v_ms), 0, INFINITY, "v_ms"},
        {off_cab, 0, 1e9, "notch"},
        {off_rows + offsetof(SimRow, station), 1, 99999, "row 1: row station"},
        {off_rows + offsetof(SimRow, fuel_l), 0, -5, "row 1: row fuel_l"},
        {off_rows + sizeof(SimRow) + offsetof(SimRow, time_s), 0, -1e12, "row 2: row time_s"},
    };
    char *b = malloc(len);
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        memcpy(b, good, len);
        if (bad[i].is_int) {
            int v = (int)bad[i].v;
            memcpy(b + bad[i].off, &v, sizeof v);
        } else {
            memcpy(b + bad[i].off, &bad[i].v, sizeof bad[i].v);
        }
        write_resummed(path, b, len);
        memset(&err, 0, sizeof err);
        assert_int_equal(resume_fresh(f, path, &err), -1);
        if (!strstr(err.msg, bad[i].named))
            fail_msg("edit %zu (%s): refused with \"%s\"", i, bad[i].named, err.msg);
    }
    /* a changed byte without its checksum */
    memcpy(b, good, len);
    b[off_s + offsetof(SimState, fuel_l)] ^= 1;
    FILE *fp = fopen(path, "wb");
    fwrite(b, 1, len, fp);
    fclose(fp);
    assert_int_equal(resume_fresh(f, path, &err), -1);
    assert_non_null(strstr(err.msg, "checksum"));
    /* a header naming a file to write or another store */
    static const char *const hdr[] = {"arg --trace\narg /tmp/victim\n", "arg --db=other.db\n", "arg x\n"};
    for (size_t i = 0; i < 3; i++) {
        char *h = malloc(len + 64);
        size_t at = (size_t)(st + 1 - good);
        memcpy(h, good, at);
        size_t hl = strlen(hdr[i]);
        memcpy(h + at, hdr[i], hl);
        memcpy(h + at + hl, good + at, len - at);
        write_resummed(path, h, len + hl);
        CabSavedArgs a;
        assert_int_equal(cab_saved_args(path, &a, &err), -1);
        assert_non_null(strstr(err.msg, "not an option a saved run may carry"));
        free(h);
    }
    /* the newest save a link (into another directory): not resumed, not followed */
    write_resummed(path, good, len);
    char dir[512], link[700], other[600];
    assert_non_null(cab_saved_dir(dir, sizeof dir));
    snprintf(other, sizeof other, "%s/elsewhere.run", f->tmp);
    write_resummed(other, good, len);
    snprintf(link, sizeof link, "%s/zz-newest.run", dir);
    assert_int_equal(symlink(other, link), 0);
    char newest[600];
    assert_int_equal(cab_saved_newest(newest, sizeof newest), 0);
    assert_string_equal(newest, path);
    assert_int_equal(resume_fresh(f, link, &err), -1);
    assert_non_null(strstr(err.msg, "symbolic link"));
    assert_int_equal(resume_fresh(f, path, &err), 0);
    free(b);
    free(good);
    c->argc = 0;
    c->argv = NULL;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_pacing_at_rest_runs_the_clock_at_8x, fix_setup, fix_teardown),
        cmocka_unit_test(test_delay_words_and_signs_one_rule),
        cmocka_unit_test_setup_teardown(test_outlier_replan_is_refused_then_confirmed, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_record_keeps_what_the_advisory_showed, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_saved_run_keeps_what_the_advisory_showed, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_advisory_brakes_to_the_platform_then_holds_and_departs, fix_setup,
                                        fix_teardown),
        cmocka_unit_test_setup_teardown(test_pacing_under_power_keeps_real_time_times_compression, fix_setup,
                                        fix_teardown),
        cmocka_unit_test_setup_teardown(test_overlays_holds_and_stalls_do_not_run_the_clock, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_pause_stops_the_clock, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_controls_notch_brake_and_clamps, fix_setup, fix_teardown),
        cmocka_unit_test(test_every_key_is_documented),
        cmocka_unit_test_setup_teardown(test_controller_time_and_pause_keys, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_shown_is_the_engines_state_and_a_key_splits_the_step, fix_setup,
                                        fix_teardown),
        cmocka_unit_test_setup_teardown(test_skip_stops_at_advice_and_braking_point, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_skip_never_past_a_stop, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_skip_brake_to_a_stop_at_the_station, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_drive_to_the_end_rows_trace_and_record, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_quit_needs_confirmation, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_aborted_run_without_store_is_kept_as_a_trace, fix_setup,
                                        fix_teardown),
        cmocka_unit_test(test_valencia_cuenca_by_skip_in_few_keys),
        cmocka_unit_test_setup_teardown(test_screens_draw_at_every_size, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_strip_marks_leave_the_limits_and_a_wide_log, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_brake_gauges_follow_the_brake_with_a_lag, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_ascii_names_and_monochrome_legends, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_ghost_follows_the_plan_and_g_hides_it, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_no_ghost_when_the_timetable_cannot_be_kept, fix_setup, fix_teardown),
        cmocka_unit_test(test_robust_range_clips_stop_spikes),
        cmocka_unit_test_setup_teardown(test_practise_a_part_is_scored_as_a_part, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_saved_run_is_untrusted_input, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_no_data_directory_loses_no_run, fix_setup, fix_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
