/* test_workbench.c — the model workbench against logs with hidden effects.
 *
 * Every case drives tests/lines/wb-line with the truth integrator (tests/truth.c: not the
 * FDM engine, 12 masses, dt 0.02 s, its own driver, 1 Hz noise 0.4 km/h and 1.5 m) with
 * one hidden effect, then asks the workbench:
 *   - diagnose names the hidden effect (`none` for the clean log);
 *   - fit recovers its parameter within ±10 %;
 *   - after the fit the speed RMSE is ≤ 1.2 × the clean log's and the running-time
 *     error ≤ 0.3 %.
 * And: a log claiming another line or stock is refused with FILE:LINE; a log off the
 * line is refused; gaps, repeated timestamps and a GPS jump are repaired and reported.
 *
 * `test_workbench --write-logs DIR` writes the logs (wb-<case>.csv, wb-defects.csv)
 * instead of testing: that is how tests/data/wb-*.csv were made.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "../src/script.h"
#include "../src/wb.h"
#include "truth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static Line  line;
static Stock stock;
static double clean_rmse = NAN;
static char tmpdir[64];

static void opts(SimOptions *o)
{
    sim_options_default(o);
    o->dx_km = 0.002; /* the workbench's defaults (cmd_workbench.c) */
    o->nx = 7;
}

static void log_path(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/wb-%s.csv", tmpdir, name);
}

static void make_log(const char *name, const TruthOptions *o_in, char *path, size_t n)
{
    TruthHidden h;
    TruthOptions o;
    truth_options_default(&o);
    if (o_in)
        o = *o_in;
    if (truth_case(name, &stock, &h) < 0)
        truth_case("none", &stock, &h); /* defects, otherline, …: a clean run */
    log_path(path, n, name);
    assert_true(truth_write_log(&line, &stock, &h, &o, path) > 100);
}

static void open_wb(const char *path, Mlog *lg, Wb *wb)
{
    EdError err;
    SimOptions o;
    opts(&o);
    assert_int_equal(mlog_load(lg, path, &err), 0);
    assert_int_equal(wb_open(wb, lg, &line, &stock, &o, &err), 0);
}

static int setup(void **state)
{
    (void)state;
    EdError err;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/ecodrive-wb-XXXXXX");
    if (!mkdtemp(tmpdir))
        return -1;
    if (line_load(&line, "tests/lines/wb-line", &err) < 0 || stock_load(&stock, "stock/592", &err) < 0) {
        fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.msg);
        return -1;
    }
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd) != 0)
        return -1;
    line_free(&line);
    return 0;
}

/* ---- the clean log: the model as it is, verdict none ---- */

static void test_clean_log_model_fits_and_diagnose_says_none(void **state)
{
    (void)state;
    char path[128];
    make_log("none", NULL, path, sizeof path);
    Mlog lg;
    Wb wb;
    open_wb(path, &lg, &wb);
    assert_int_equal(wb.nsec, 5); /* five sections between the six stations */
    WbRun run;
    EdError err;
    assert_int_equal(wb_replay(&wb, NULL, 1, &run, NULL, NULL, &err), 0);
    clean_rmse = run.fig.speed_rmse_kmh;
    printf("  none: speed RMSE %.3f km/h, fit %.2f %%, time %+.2f %%\n", clean_rmse, run.fig.fit_pct,
           run.fig.time_error_pct);
    assert_true(clean_rmse < 0.7);              /* noise is 0.4 km/h */
    assert_true(fabs(run.fig.time_error_pct) < 0.3);
    assert_true(fabs(run.fig.fuel_error_pct) < 0.5);
    wb_run_free(&run);
    WbDiagnosis d;
    assert_int_equal(wb_diagnose(&wb, &d, &err), 0);
    printf("  none: verdict %s (best %s %.1f %%, p %.2g)\n", d.verdict, d.cand[0].def->name, d.cand[0].explained_pct,
           d.cand[0].p);
    assert_string_equal(d.verdict, "none");
    wb_diagnosis_free(&d);
    wb_close(&wb);
    mlog_free(&lg);
}

/* ---- one hidden effect: diagnose names it, fit recovers it, the error falls ---- */

static void hidden_effect(const char *name, const char *start_arg, const char *pinned)
{
    assert_false(isnan(clean_rmse)); /* the clean case runs first */
    char path[128], why[256];
    make_log(name, NULL, path, sizeof path);
    Mlog lg;
    Wb wb;
    EdError err;
    open_wb(path, &lg, &wb);
    WbDiagnosis d;
    assert_int_equal(wb_diagnose(&wb, &d, &err), 0);
    printf("  %-8s diagnose: verdict %s, explains %.1f %% (F %.1f, p %.2g)\n", name, d.verdict, d.cand[0].explained_pct,
           d.cand[0].F, d.cand[0].p);
    assert_string_equal(d.verdict, name);
    wb_diagnosis_free(&d);

    EffectInst e;
    assert_int_equal(effect_parse_arg(start_arg, &e, why, sizeof why), 0);
    WbFit f;
    assert_int_equal(wb_fit(&wb, &e, pinned, &f, &err), 0);
    const char *key;
    double truth = truth_case_value(name, &stock, &key);
    int k = effect_param_index(e.def, key);
    assert_true(k >= 0);
    double got = f.best.p[k], rel = got / truth - 1.0;
    printf("  %-8s fit: %s = %.4g ± %.2g (truth %.4g, %+.1f %%); RMSE %.3f -> %.3f km/h (clean %.3f); time %+.2f %% -> "
           "%+.3f %%; %d replays\n",
           name, key, got, f.se[k], truth, 100 * rel, f.before.speed_rmse_kmh, f.after.speed_rmse_kmh, clean_rmse,
           f.before.time_error_pct, f.after.time_error_pct, f.evaluations);
    assert_true(fabs(rel) <= 0.10);
    assert_true(f.after.speed_rmse_kmh <= 1.2 * clean_rmse);
    assert_true(fabs(f.after.time_error_pct) <= 0.3);
    assert_true(f.after.speed_rmse_kmh < f.before.speed_rmse_kmh);
    wb_close(&wb);
    mlog_free(&lg);
}

static void test_hidden_curve(void **s) { (void)s; hidden_effect("curve", "curve=formula:rockl", "formula"); }
static void test_hidden_tunnel(void **s) { (void)s; hidden_effect("tunnel", "tunnel", ""); }
static void test_hidden_wind(void **s) { (void)s; hidden_effect("wind", "wind", ""); }
static void test_hidden_mass(void **s) { (void)s; hidden_effect("mass", "mass", ""); }
static void test_hidden_traction(void **s) { (void)s; hidden_effect("traction", "traction", ""); }
static void test_hidden_davis(void **s) { (void)s; hidden_effect("davis", "davis", ""); }
static void test_hidden_starting(void **s) { (void)s; hidden_effect("starting", "starting", ""); }
static void test_hidden_adhesion(void **s) { (void)s; hidden_effect("adhesion", "adhesion", ""); }

/* the wind direction is recovered too */
static void test_hidden_wind_direction_recovered(void **state)
{
    (void)state;
    char path[128], why[256];
    log_path(path, sizeof path, "wind");
    Mlog lg;
    Wb wb;
    EdError err;
    open_wb(path, &lg, &wb);
    EffectInst e;
    effect_parse_arg("wind", &e, why, sizeof why);
    WbFit f;
    assert_int_equal(wb_fit(&wb, &e, "", &f, &err), 0);
    TruthHidden h;
    truth_case("wind", &stock, &h);
    assert_true(fabs(f.best.p[1] - h.wind_from_deg) < 10.0);
    wb_close(&wb);
    mlog_free(&lg);
}

/* ---- bad logs ---- */

static void test_log_of_another_line_or_stock_is_refused(void **state)
{
    (void)state;
    char path[128];
    TruthOptions o;
    truth_options_default(&o);
    o.line_id = "valencia-cuenca";
    make_log("otherline", &o, path, sizeof path);
    Mlog lg;
    EdError err;
    assert_int_equal(mlog_load(&lg, path, &err), 0);
    assert_int_equal(check_claim(path, lg.line_id_line, "line", lg.line_id, line.id, &err), -1);
    assert_string_equal(err.file, path);
    assert_int_equal(err.line, 2);
    assert_non_null(strstr(err.msg, "valencia-cuenca"));
    mlog_free(&lg);
    truth_options_default(&o);
    o.stock_id = "599";
    make_log("otherstock", &o, path, sizeof path);
    assert_int_equal(mlog_load(&lg, path, &err), 0);
    assert_int_equal(check_claim(path, lg.stock_id_line, "stock", lg.stock_id, stock.id, &err), -1);
    assert_non_null(strstr(err.msg, "599"));
    mlog_free(&lg);
}

static void test_log_off_the_line_is_refused(void **state)
{
    (void)state;
    char path[128];
    log_path(path, sizeof path, "offline");
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fprintf(fp, "time_s,km,speed_kmh,notch\n0,40,0,6\n10,40.05,40,6\n20,40.2,60,6\n30,40.4,60,6\n");
    fclose(fp);
    Mlog lg;
    Wb wb;
    EdError err;
    SimOptions o;
    opts(&o);
    assert_int_equal(mlog_load(&lg, path, &err), 0);
    assert_int_equal(wb_open(&wb, &lg, &line, &stock, &o, &err), -1);
    assert_non_null(strstr(err.msg, "another line"));
    mlog_free(&lg);
}

static void test_gaps_repeats_and_gps_jump_are_repaired(void **state)
{
    (void)state;
    char path[128];
    TruthOptions o;
    truth_options_default(&o);
    o.defects = 1;
    make_log("defects", &o, path, sizeof path);
    Mlog lg;
    Wb wb;
    EdError err;
    open_wb(path, &lg, &wb);
    assert_true(lg.gaps >= 1);
    assert_true(lg.repeats >= 2);
    assert_true(lg.jumps >= 1);
    assert_non_null(strstr(lg.notes, "GPS jump"));
    WbRun run;
    assert_int_equal(wb_replay(&wb, NULL, 1, &run, NULL, NULL, &err), 0);
    printf("  defects: %d gap(s), %d repeat(s), %d jump(s); %d sections (a restart after the gap); RMSE %.3f km/h, "
           "time %+.2f %%\n", lg.gaps, lg.repeats, lg.jumps, wb.nsec, run.fig.speed_rmse_kmh, run.fig.time_error_pct);
    assert_int_equal(wb.nsec, 6);
    assert_true(run.fig.speed_rmse_kmh < 1.2 * clean_rmse);
    wb_run_free(&run);
    WbDiagnosis d;
    assert_int_equal(wb_diagnose(&wb, &d, &err), 0);
    assert_string_equal(d.verdict, "none");
    wb_diagnosis_free(&d);
    wb_close(&wb);
    mlog_free(&lg);
}

static int write_logs(const char *dir)
{
    EdError err;
    if (line_load(&line, "tests/lines/wb-line", &err) < 0 || stock_load(&stock, "stock/592", &err) < 0) {
        fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.msg);
        return 1;
    }
    for (int i = 0; truth_case_names[i]; i++) {
        char path[512];
        TruthHidden h;
        TruthOptions o;
        truth_options_default(&o);
        truth_case(truth_case_names[i], &stock, &h);
        snprintf(path, sizeof path, "%s/wb-%s.csv", dir, truth_case_names[i]);
        if (truth_write_log(&line, &stock, &h, &o, path) < 0)
            return 1;
        if (!strcmp(truth_case_names[i], "none")) {
            o.defects = 1;
            snprintf(path, sizeof path, "%s/wb-defects.csv", dir);
            if (truth_write_log(&line, &stock, &h, &o, path) < 0)
                return 1;
        }
    }
    line_free(&line);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--write-logs"))
        return write_logs(argv[2]);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clean_log_model_fits_and_diagnose_says_none),
        cmocka_unit_test(test_hidden_curve),
        cmocka_unit_test(test_hidden_tunnel),
        cmocka_unit_test(test_hidden_wind),
        cmocka_unit_test(test_hidden_wind_direction_recovered),
        cmocka_unit_test(test_hidden_mass),
        cmocka_unit_test(test_hidden_traction),
        cmocka_unit_test(test_hidden_davis),
        cmocka_unit_test(test_hidden_starting),
        cmocka_unit_test(test_hidden_adhesion),
        cmocka_unit_test(test_log_of_another_line_or_stock_is_refused),
        cmocka_unit_test(test_log_off_the_line_is_refused),
        cmocka_unit_test(test_gaps_repeats_and_gps_jump_are_repaired),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
