/* Cab tests: the pacing (real time × compression), the skip key, the controls, the
 * key table, the rows kept for the graphs and the trace, the quit rules, and every
 * screen drawn into a curses screen on /dev/null at 80x24, 60x20 and 200x60. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "../ui/runplot.h"
#include "../ui/ui.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct Fix {
    RunSetup rs;
    Cab      cab;
    char     tmp[64];
} Fix;

static int fix_setup(void **state)
{
    Fix *f = calloc(1, sizeof *f);
    snprintf(f->tmp, sizeof f->tmp, "/tmp/ecodrive-test-ui-XXXXXX");
    assert_non_null(mkdtemp(f->tmp));
    setenv("XDG_DATA_HOME", f->tmp, 1);
    setup_defaults(&f->rs);
    assert_int_equal(setup_load(&f->rs), 0);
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
    char cmd[160];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", f->tmp);
    assert_int_equal(system(cmd), 0);
    free(f);
    return 0;
}

/* Ten seconds of wall time at 8× owe 80 s of simulated time: at rest it is all waited. */
static void test_pacing_at_rest_runs_the_clock_at_8x(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    assert_int_equal(cab_compressions[c->comp_idx], 8);
    for (int i = 0; i < 200; i++)
        cab_advance(c, 0.05);
    assert_true(fabs(c->sim.s.t_s - 80.0) < 1e-6);
    assert_true(c->sim.s.x_m == 0);
    assert_int_equal(c->nrows, 1);
}

/* Under power the engine is stepped while a whole step is owed: the clock the driver
 * sees (engine time + owed) is real time × compression, within one step. */
static void test_pacing_under_power_keeps_real_time_times_compression(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    cab_set_notch(c, 6);
    c->comp_idx = 4; /* 16× */
    for (int i = 0; i < 400; i++)
        cab_advance(c, 0.025); /* 10 s */
    assert_true(fabs(c->sim.s.t_s + c->owed_s - 160.0) < 1e-6);
    assert_true(fabs(cab_clock_s(c) - c->sim.origin_depart_s - 160.0) < 1e-6);
    assert_true(c->owed_s < c->pv.dt_s + 1e-9);
    assert_true(c->sim.s.x_m > 1000.0);
    assert_int_equal(c->nrows - 1, (int)floor(c->sim.s.x_m / 100.0 + 1e-6));
    assert_true(cab_speed_kmh(c) >= c->sim.s.v_ms * 3.6 - 1e-9);
}

static void test_pause_stops_the_clock(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    assert_int_equal(ui_dispatch(c, ' '), UI_REDRAW);
    assert_int_equal(cab_advance(c, 5.0), 0);
    assert_true(c->sim.s.t_s == 0);
    ui_dispatch(c, 'p');
    assert_int_equal(cab_advance(c, 1.0), 1);
    assert_true(c->sim.s.t_s > 0);
}

static void test_controls_notch_brake_and_clamps(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    ui_dispatch(c, '6');
    assert_true(c->notch == 6);
    ui_dispatch(c, KEY_UP);
    assert_true(c->notch == 6); /* no notch 7 */
    ui_dispatch(c, 'z');
    assert_true(c->notch == 5);
    ui_dispatch(c, 'c');
    assert_true(c->notch == 0);
    ui_dispatch(c, KEY_DOWN);
    assert_true(c->notch == -0.5);
    ui_dispatch(c, 'b');
    assert_true(c->notch == -1.0);
    ui_dispatch(c, KEY_RIGHT);
    assert_true(c->notch == -1.5);
    ui_dispatch(c, 'B');
    assert_true(c->notch == -1.0);
    ui_dispatch(c, 'a');
    assert_true(c->notch == -0.5);
    ui_dispatch(c, 'x');
    assert_true(c->notch == -4);
    ui_dispatch(c, 'b');
    assert_true(c->notch == -4); /* the brake ends at -4 */
    cab_set_notch(c, -1.3);
    assert_true(c->notch == -1.5);
    ui_dispatch(c, '3');
    assert_true(c->notch == 3);
    for (int i = 0; i < 10; i++)
        ui_dispatch(c, '+');
    assert_int_equal(cab_compressions[c->comp_idx], 64);
    for (int i = 0; i < 10; i++)
        ui_dispatch(c, '-');
    assert_int_equal(cab_compressions[c->comp_idx], 1);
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
    assert_non_null(strstr(c->status, "take power"));
    cab_set_notch(c, 6);
    int n = cab_skip(c);
    assert_true(n > 10);
    assert_int_equal(c->sim.counts[EV_OVERSPEED], 1);
    assert_true(c->sim.row.advice & 1);
    assert_non_null(strstr(c->log[c->nlog - 1].text, "OVERSPEED"));
    cab_skip(c);
    assert_non_null(strstr(c->status, "braking point"));
    assert_true(cab_brake_now(c));
    assert_true(c->sim.s.x_m < 6500.0);
}

/* Braking from the braking point stops at the station; the dwell is served by a skip. */
static void test_skip_brake_to_a_stop_at_the_station(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    cab_set_notch(c, 6);
    cab_skip(c);
    cab_skip(c);
    cab_set_notch(c, -2.5);
    for (int i = 0; i < 10 && !c->sim.s.at_rest; i++)
        cab_skip(c);
    assert_true(c->sim.s.at_rest);
    assert_true(c->sim.timing[1].stopped);
    assert_true(fabs(c->sim.timing[1].stop_error_m) < 150);
    assert_true(sim_dwell_left_s(&c->sim) > 0);
    cab_skip(c); /* serves the dwell */
    assert_true(sim_dwell_left_s(&c->sim) == 0);
    assert_int_equal(c->sim.counts[EV_DEPART], 1);
}

/* Driving to the end with the skip key finishes the run, keeps a row per step, writes
 * a trace with one line per row, and records the run in the store. */
static void test_drive_to_the_end_rows_trace_and_record(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    cab_set_notch(c, 6);
    for (int i = 0; i < 500 && !cab_over(c); i++)
        cab_skip(c);
    assert_true(cab_over(c));
    assert_int_equal(c->phase, CAB_RESULTS);
    assert_int_equal(c->aborted, 0);
    assert_true(c->nrows >= 201 && c->nrows <= 210);
    assert_true(c->rows[0].km == 0);
    assert_true(fabs(c->rows[c->nrows - 1].km - 20.0) < 1e-9);
    for (int i = 1; i < c->nrows; i++)
        assert_true(c->rows[i].time_s >= c->rows[i - 1].time_s);
    char path[128];
    snprintf(path, sizeof path, "%s/t.csv", f->tmp);
    EdError err;
    assert_int_equal(cab_write_trace(c, path, &err), 0);
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    int lines = 0;
    char buf[1024];
    while (fgets(buf, sizeof buf, fp))
        lines++;
    fclose(fp);
    assert_int_equal(lines, c->nrows + 1);
    cab_record(c);
    assert_int_equal((int)strlen(c->store_id), 32);
    assert_true(isfinite(c->score));
    RunPlot rp;
    assert_int_equal(runplot_build(&rp, &c->sim, c->rows, c->nrows), 0);
    assert_int_equal(rp.g[0].ns, 2);
    assert_int_equal(rp.g[1].s[2].n, c->nrows);
    assert_true(rp.g[0].xclock);
    runplot_free(&rp);
}

/* q asks; another key goes on; r ends the run (aborted) and shows the results; y quits. */
static void test_quit_needs_confirmation(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    cab_set_notch(c, 6);
    cab_skip(c);
    assert_int_equal(ui_dispatch(c, 'q'), UI_REDRAW);
    assert_int_equal(c->overlay, CAB_OV_QUIT);
    assert_int_equal(ui_dispatch(c, 'n'), UI_REDRAW);
    assert_int_equal(c->phase, CAB_DRIVING);
    ui_dispatch(c, 'q');
    assert_int_equal(ui_dispatch(c, 'r'), UI_REDRAW);
    assert_int_equal(c->phase, CAB_RESULTS);
    assert_int_equal(c->aborted, 1);
    assert_non_null(strstr(c->status, "aborted"));
    assert_int_equal(ui_dispatch(c, 'q'), UI_QUIT);
}

/* With no usable store an aborted run is kept as a trace in the data directory. */
static void test_aborted_run_without_store_is_kept_as_a_trace(void **state)
{
    Fix *f = *state;
    Cab *c = &f->cab;
    c->db_path = "/nonexistent-dir/x/scores.db";
    cab_set_notch(c, 6);
    cab_skip(c);
    cab_end(c, 1);
    cab_record(c);
    assert_non_null(strstr(c->saved_path, f->tmp));
    assert_non_null(strstr(c->saved_path, "/ecodrive/aborted-demo-"));
    assert_int_equal(access(c->saved_path, R_OK), 0);
}

/* 003: a whole Valencia–Cuenca in a training session. A simple driver on the skip key
 * (power, brake at the braking point, release under the limit, leave after a stop)
 * gets there in fewer than 450 key presses: minutes, not the 3 h of the timetable. */
static void test_valencia_cuenca_by_skip_in_few_keys(void **state)
{
    (void)state;
    RunSetup rs;
    setup_defaults(&rs);
    rs.line_arg = "valencia-cuenca";
    assert_int_equal(setup_load(&rs), 0);
    Cab c;
    EdError err;
    assert_int_equal(cab_init(&c, &rs, &err), 0);
    int keys = 0;
    cab_set_notch(&c, 6);
    keys++;
    while (!cab_over(&c) && keys < 2000) {
        double v = c.sim.s.v_ms * 3.6, vmax = sim_max_kmh(&c.sim, c.sim.s.x_m / 1000.0);
        if (c.sim.s.at_rest && c.notch <= 0) {
            cab_set_notch(&c, 6);
            keys++;
        } else if (cab_brake_now(&c) || v > vmax + 2) {
            cab_set_notch(&c, -2.5);
            keys++;
        } else if (c.notch < 0 && v < cab_brake_curve_kmh(&c) - 5 && v < vmax - 10) {
            cab_set_notch(&c, 6);
            keys++;
        }
        cab_skip(&c);
        keys++;
    }
    assert_true(cab_over(&c));
    assert_true(keys < 450);
    print_message("valencia-cuenca: %d keys, %.0f min driven\n", keys, c.sim.s.t_s / 60);
    cab_free(&c);
    setup_free(&rs);
}

static void draw_at(const Ui *ui, const Cab *c, int rows, int cols)
{
    resizeterm(rows, cols);
    ui_draw(ui, c);
    wnoutrefresh(stdscr);
    doupdate();
}

/* Every screen at every size: 80x24, below it (the notice), and large; overlays too. */
static void test_screens_draw_at_every_size(void **state)
{
    Cab *c = &((Fix *)*state)->cab;
    FILE *out = fopen("/dev/null", "w"), *in = fopen("/dev/null", "r");
    SCREEN *scr = newterm("xterm-256color", out, in);
    assert_non_null(scr);
    Ui ui;
    ui_setup(&ui);
    static const int sizes[][2] = {{24, 80}, {20, 60}, {5, 10}, {30, 100}, {60, 200}, {1, 1}};
    cab_set_notch(c, 6);
    for (int phase = 0; phase < 2; phase++) {
        for (int ov = 0; ov < 3; ov++) {
            c->overlay = (CabOverlay)ov;
            for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
                for (int utf = 0; utf < 2; utf++) {
                    ui.utf8 = utf;
                    for (int g = 0; g < 5; g++) {
                        c->graph = g;
                        draw_at(&ui, c, sizes[k][0], sizes[k][1]);
                    }
                }
            }
        }
        c->overlay = CAB_OV_NONE;
        for (int i = 0; i < 500 && !cab_over(c); i++)
            cab_skip(c);
        cab_record(c);
    }
    endwin();
    delscreen(scr);
    fclose(out);
    fclose(in);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_pacing_at_rest_runs_the_clock_at_8x, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_pacing_under_power_keeps_real_time_times_compression, fix_setup,
                                        fix_teardown),
        cmocka_unit_test_setup_teardown(test_pause_stops_the_clock, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_controls_notch_brake_and_clamps, fix_setup, fix_teardown),
        cmocka_unit_test(test_every_key_is_documented),
        cmocka_unit_test_setup_teardown(test_skip_stops_at_advice_and_braking_point, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_skip_brake_to_a_stop_at_the_station, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_drive_to_the_end_rows_trace_and_record, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_quit_needs_confirmation, fix_setup, fix_teardown),
        cmocka_unit_test_setup_teardown(test_aborted_run_without_store_is_kept_as_a_trace, fix_setup,
                                        fix_teardown),
        cmocka_unit_test(test_valencia_cuenca_by_skip_in_few_keys),
        cmocka_unit_test_setup_teardown(test_screens_draw_at_every_size, fix_setup, fix_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
