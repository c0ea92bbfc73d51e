/* run --log (src/runlog.c) and the motion inside a step it samples (src/motion.c): the
 * uniformly accelerated step read exactly (hand calculation), a model run's log read back by
 * the log loader with the run's own ends, dwell and notch changes, and replayed by the
 * workbench at zero.  Also the model's lazy loader (src/dynlib.c): a library that is not there, or
 * lacks a symbol, is named with the package to install, and asked again gives the same answer. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "must.h"
#include "scratch.h"

#include "../src/driver.h"
#include "../src/dynlib.h"
#include "../src/mlog.h"
#include "../src/motion.h"
#include "../src/runlog.h"
#include "../src/sim.h"
#include "../src/wb.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* 100 m from 10 m/s at 0.5 m/s²: v1 = √(10² + 2·0.5·100) = √200, T = 2·100/(10 + √200);
 * at t = 4 s: x = 10·4 + ½·0.5·4² = 44 m, v = 12 m/s (the step's own uniformly accelerated motion) */
static void a_uniformly_accelerated_step_is_read_as_its_parabola(void **st)
{
    (void)st;
    double v1 = sqrt(200.0), T = 200.0 / (10.0 + v1);
    MotionStep m = {1000.0, 10.0, 50.0, 1100.0, v1, 50.0 + T};
    double x, v;
    motion_at_time(&m, 54.0, &x, &v);
    assert_true(fabs(x - 1044.0) < 1e-9);
    assert_true(fabs(v - 12.0) < 1e-9);
    double t = motion_at_x(&m, 1044.0, &v);
    assert_true(fabs(t - 54.0) < 1e-9);
    assert_true(fabs(v - 12.0) < 1e-9);
    /* from rest: x = ½·a·t², v = a·t */
    double a = 0.4, X = 100.0, Tr = sqrt(2 * X / a);
    MotionStep r = {0, 0, 0, X, a * Tr, Tr};
    motion_at_time(&r, 7.0, &x, &v);
    assert_true(fabs(x - 0.5 * a * 49.0) < 1e-9);
    assert_true(fabs(v - a * 7.0) < 1e-9);
    /* the ends, and beyond them clamped */
    motion_at_time(&r, -1.0, &x, &v);
    assert_true(x == 0 && v == 0);
    motion_at_time(&r, Tr + 5, &x, &v);
    assert_true(x == X && fabs(v - a * Tr) < 1e-12);
}

typedef struct Rows { double km[4096], notch[4096], t[4096]; int n; } Rows;

static int both(void *ctx, const Sim *sim, const SimRow *row)
{
    void **k = ctx;
    Rows *tr = k[1];
    if (tr->n < 4096) {
        tr->km[tr->n] = row->km;
        tr->notch[tr->n] = row->notch;
        tr->t[tr->n++] = row->time_s;
    }
    return runlog_row(k[0], sim, row);
}

/* the coast driver on test-stop (a stop half way): the log every second and at every notch
 * change, its last row the run's end, rows at rest through the dwell, and the workbench's replay
 * of it with the run's options at zero */
static void a_run_written_as_a_log_is_the_run(void **st)
{
    (void)st;
    Line line;
    Stock stock;
    EdError err;
    SimOptions o;
    must_load_run(&line, "lines/test-stop", &stock, "stock/592", &o);
    Sim sim;
    must(sim_init(&sim, &line, &stock, &o, &err), &err);
    char path[128];
    snprintf(path, sizeof path, "%s/run.csv", scratch_dir);
    RunLog w;
    must(runlog_open(&w, path, 1.0, &sim, &err), &err);
    DriverParams p;
    driver_defaults(&p, DRIVER_COAST);
    DriverCtl dc;
    Controller c = driver_controller(&dc, &p);
    static Rows tr;
    tr.n = 0;
    void *ctx[2] = {&w, &tr};
    assert_int_equal(sim_run(&sim, &c, both, ctx), SIM_FINISHED);
    must(runlog_close(&w, &sim, &err), &err);

    Mlog lg;
    must(mlog_load(&lg, path, &err), &err);
    assert_string_equal(lg.line_id, "test-stop");
    assert_string_equal(lg.stock_id, "592");
    assert_true(lg.has_fuel);
    assert_int_equal(lg.gaps, 0);
    const MlogRow *last = &lg.rows[lg.n - 1];
    assert_true(fabs(last->time_s - sim.s.t_s) < 1e-5);
    assert_true(fabs(last->km - sim.s.x_m / 1000.0) < 1e-5);
    assert_true(fabs(last->fuel_l - sim.s.fuel_l) < 1e-5);
    assert_true(last->speed_kmh == 0);
    /* at rest through the dwell: rows at speed 0 with the clock running and fuel burning */
    int rest = 0;
    for (int i = 1; i + 1 < lg.n; i++)
        if (lg.rows[i].speed_kmh == 0 && lg.rows[i - 1].speed_kmh == 0 && lg.rows[i].time_s > lg.rows[i - 1].time_s
            && lg.rows[i].fuel_l > lg.rows[i - 1].fuel_l)
            rest++;
    assert_true(rest >= 25); /* test-stop's dwell is at least 30 s */
    /* every change of the notch between steps has its row, at the step's start */
    int changes = 0;
    for (int k = 1; k < tr.n; k++) {
        if (tr.notch[k] == tr.notch[k - 1])
            continue;
        int found = 0;
        for (int i = 0; i < lg.n && !found; i++)
            found = fabs(lg.rows[i].time_s - tr.t[k]) < 1e-5 && fabs(lg.rows[i].km - tr.km[k]) < 1e-5
                    && fabs(lg.rows[i].notch - tr.notch[k]) < 1e-8; /* written to ten digits */
        if (!found)
            fail_msg("no log row where the notch changes to %g at km %.4f, %.3f s", tr.notch[k], tr.km[k], tr.t[k]);
        changes++;
    }
    assert_true(changes >= 4);

    /* compared with the run's options: zero */
    Wb wb;
    must(wb_open(&wb, &lg, &line, &stock, &o, &err), &err);
    WbRun run;
    must(wb_replay(&wb, NULL, 0, &run, NULL, NULL, &err), &err);
    printf("  test-stop coast, 1 s log: speed RMSE %.5f km/h, fuel %+.5f %%, time %+.4f s\n", run.fig.speed_rmse_kmh,
           run.fig.fuel_error_pct, run.fig.time_error_s);
    assert_true(run.fig.speed_rmse_kmh <= 0.01);
    assert_true(fabs(run.fig.fuel_error_pct) <= 0.01);
    wb_run_free(&run);
    wb_close(&wb);
    mlog_free(&lg);
    sim_free(&sim);
    line_free(&line);
}

/* two tables: a library that does not exist, and libm (always there) asked for a symbol it has
 * and one it has not */
#define NO_FUNCS(X) X(tan) /* symbols are indexed per file: not cos or sin again */
DYNLIB_TABLE(no_lib, NO_FUNCS, "libecodrive-nosuch.so.9", "ecodrive-nosuch9", "a test library");
#define M_FUNCS(X) X(cos) X(sin)
DYNLIB_TABLE(m_lib, M_FUNCS, "libm.so.6", "libc6", "the maths library");
static const char *const m_bad_names[] = {"cos", "ecodrive_no_such_function"};
static void *m_bad_fns[2];
static DynLib m_bad = {"libm.so.6", "libc6", "the maths library", m_bad_names, m_bad_fns, 2, 0, ""};

static void a_missing_library_is_named_with_its_package(void **state)
{
    (void)state;
    char why[400] = "";
    assert_int_equal(dynlib_load(&no_lib, why, sizeof why), -1);
    assert_non_null(strstr(why, "cannot load a test library (libecodrive-nosuch.so.9: install ecodrive-nosuch9)"));
    why[0] = 0;
    assert_int_equal(dynlib_load(&no_lib, why, sizeof why), -1); /* asked again: the same answer */
    assert_non_null(strstr(why, "install ecodrive-nosuch9"));
    assert_int_equal(dynlib_load(&m_lib, why, sizeof why), 0);
    assert_true(DYNLIB_FN(m_lib, cos)(0.0) == 1.0);
    assert_true(DYNLIB_FN(m_lib, sin)(0.0) == 0.0);
    assert_int_equal(dynlib_load(&m_bad, why, sizeof why), -1);
    assert_string_equal(why, "libm.so.6 has no ecodrive_no_such_function (too old: install a newer libc6)");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_uniformly_accelerated_step_is_read_as_its_parabola),
        cmocka_unit_test(a_run_written_as_a_log_is_the_run),
        cmocka_unit_test(a_missing_library_is_named_with_its_package),
    };
    return cmocka_run_group_tests(tests, scratch_setup, scratch_teardown);
}
