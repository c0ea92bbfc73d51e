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

#include "must.h"
#include "scratch.h"

#include "../src/script.h"
#include "../src/wb.h"
#include "truth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int truth_defect(const char *name, TruthOptions *o);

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

/* The truth log of case name (options o, NULL: the defaults) loaded into lg and opened in wb. */
static void open_case(const char *name, const TruthOptions *o, Mlog *lg, Wb *wb)
{
    char path[128];
    make_log(name, o, path, sizeof path);
    open_wb(path, lg, wb);
}

static int setup(void **state)
{
    (void)state;
    EdError err;
    if (scratch_open("wb", tmpdir, sizeof tmpdir) < 0)
        return -1;
    if (line_load(&line, "tests/lines/wb-line", &err) < 0 || stock_load(&stock, "tests/stock/r1/592", &err) < 0) {
        fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.msg);
        return -1;
    }
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    if (scratch_remove(tmpdir) < 0)
        return -1;
    line_free(&line);
    return 0;
}

/* ---- the clean log: the model as it is, verdict none ---- */

/* Each effect's record: its parameter count is its list's, every probe is within the
 * parameters' bounds, the probes written as data give diagnose's columns (fuelscale's five
 * notch ranges, wind from the north and the east, adhesion's µ 0.10), and a size range
 * refuses a NaN size and sizes beyond it (an effect without one: any size). */
static void test_effect_records_probes_and_size_ranges(void **state)
{
    (void)state;
    TrainParams tp = {.mass_kg = 100e3, .a_N = 2000, .b_Ns_per_m = 40, .c_Ns2_per_m2 = 6};
    for (int e = 0; effect_registry[e]; e++) {
        const EffectDef *d = effect_registry[e];
        assert_true(d->nparams >= 1 && d->nparams <= EFFECT_MAX_PARAMS);
        for (int i = 0; i < EFFECT_MAX_PARAMS; i++)
            assert_true((d->params[i].key != NULL) == (i < d->nparams));
        assert_true(d->probe || d->nprobes <= EFFECT_MAX_PROBES);
        for (int k = 0; k < effect_nprobes(d); k++) {
            EffectInst in;
            effect_probe(d, k, &tp, &in);
            for (int i = 0; i < d->nparams; i++)
                assert_true(isnan(d->params[i].def) || (in.p[i] >= d->params[i].lo && in.p[i] <= d->params[i].hi));
        }
    }
    const EffectDef *fs = effect_find("fuelscale");
    static const double range[5][2] = {{4, 6}, {1, 3}, {0, 0}, {1, 6}, {0, 6}};
    assert_int_equal(effect_nprobes(fs), 5);
    for (int k = 0; k < 5; k++) {
        EffectInst in;
        effect_probe(fs, k, &tp, &in);
        assert_true(in.p[0] == 1.05 && in.p[1] == range[k][0] && in.p[2] == range[k][1]);
    }
    EffectInst w0, w1, ad;
    effect_probe(effect_find("wind"), 0, &tp, &w0);
    effect_probe(effect_find("wind"), 1, &tp, &w1);
    assert_true(w0.p[0] == 20 && w0.p[1] == 0 && w1.p[0] == 20 && w1.p[1] == 90);
    effect_probe(effect_find("adhesion"), 0, &tp, &ad);
    assert_true(ad.p[0] == 0.10 && ad.p[1] == 0.667); /* powered_share stays the default */
    const EffectDef *tr = effect_find("traction");
    assert_true(effect_sizes_possible(tr, 0, 4) && effect_sizes_possible(tr, -1, 0) && effect_sizes_possible(tr, 4, 5));
    assert_false(effect_sizes_possible(tr, 4.01, 4.01) || effect_sizes_possible(tr, -0.01, -0.01));
    assert_false(effect_sizes_possible(tr, NAN, NAN));
    assert_true(effect_sizes_possible(fs, -1e9, -1e9) && effect_sizes_possible(fs, NAN, NAN));
    char why[160];
    EffectInst tun;
    assert_int_equal(effect_parse("tunnel", "4", &tun, why, sizeof why), 0);
    TrainParams st = tp;
    assert_int_equal(effect_implausible(&tun, &st, why, sizeof why), 1);
    assert_string_equal(why, "factor = 4: tunnels measured by 000 have 1.35 … 2.90");
}

static void test_clean_log_model_fits_and_diagnose_says_none(void **state)
{
    (void)state;
    Mlog lg;
    Wb wb;
    open_case("none", NULL, &lg, &wb);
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

/* ---- one force model beyond the line's ends (issue 14, finding 1) ---- */

/* St. Gallen–Wil starts on +11.9 permille (TTOBench): a train standing at km 0 has half its
 * mass points behind the origin, on level track (model_altitude_m, the replay's gravity;
 * the truth train's line_altitude_m).  The force diagnose reads (model_accel) must put
 * them there too: before the fix it carried the first gradient backwards (≈ +15 kN). */
static void test_gravity_at_a_start_on_a_gradient_at_km0(void **state)
{
    (void)state;
    Line sg;
    EdError err;
    must_load(&sg, "tests/lines/tto-stgallen-wil", NULL, NULL);
    SimOptions o;
    opts(&o);
    o.effects.n = 0; /* Davis alone: the resistance at rest is A + gravity */
    Sim sim;
    must(sim_init(&sim, &sg, &stock, &o, &err), &err);
    const Model *m = &sim.m;
    for (double x = 0; x <= 100.0; x += 10.0) {
        /* the independent figure: the line's own altitudes, 1 m apart, under each mass point */
        double g_line = 0;
        for (int k = 0; k < m->nx; k++) {
            double km = (x - m->mass_offset_m[k]) / 1000.0;
            g_line += line_altitude_m(&sg, km + 0.0005) - line_altitude_m(&sg, km - 0.0005);
        }
        g_line *= m->tp.mass_kg * 9.80665 / m->nx;
        double eff, res;
        model_accel(m, x, 0.0, 0.0, &eff, &res);
        double g_model = res - m->tp.a_N;
        if (x == 0 || x == 40)
            printf("  head at %3.0f m on +11.9 permille: gravity %.2f kN (line %.2f kN; the whole train on it: %.2f kN)\n", x,
                   g_model / 1000, g_line / 1000, m->tp.mass_kg * 9.80665 * 0.0119 / 1000);
        assert_true(fabs(g_model - g_line) < 0.02 * fabs(g_line) + 50.0); /* N */
    }
    /* past the end: level too (the head stands at the end, a point beyond it is off the line) */
    double eff, res;
    model_accel(m, m->length_m + m->train_m + 10.0, 0.0, 0.0, &eff, &res);
    assert_true(fabs(res - m->tp.a_N) < 1.0);
    sim_free(&sim);
    line_free(&sg);
}

/* ---- real geometry, no hidden effect: none on every seed (issue 14, findings 1-3) ---- */

/* Diagnose a truth log of case `name` with recorder defect `defect` on line dir ldir. */
static void diagnose_on(const char *ldir, const char *name, const char *defect, unsigned long long seed,
                        WbDiagnosis *d)
{
    Line l;
    must_load(&l, ldir, NULL, NULL);
    TruthHidden h;
    TruthOptions o;
    truth_options_default(&o);
    o.seed = seed;
    assert_int_equal(truth_case(name, &stock, &h), 0);
    assert_int_equal(truth_defect(defect, &o), 0);
    char path[128];
    snprintf(path, sizeof path, "%s/real-%s-%s.csv", tmpdir, name, defect ? defect : "-");
    assert_true(truth_write_log(&l, &stock, &h, &o, path) > 100);
    Mlog lg;
    Wb wb;
    EdError err;
    SimOptions so;
    opts(&so);
    must(mlog_load(&lg, path, &err), &err);
    must(wb_open(&wb, &lg, &l, &stock, &so, &err), &err);
    must(wb_diagnose(&wb, d, &err), &err);
    wb_close(&wb);
    mlog_free(&lg);
    line_free(&l);
}

static const WbCandidate *cand_named(const WbDiagnosis *d, const char *name)
{
    for (int c = 0; c < d->ncand; c++)
        if (!strcmp(d->cand[c].def->name, name))
            return &d->cand[c];
    fail_msg("no candidate %s", name);
    return NULL;
}

/* Four TTOBench tracks as `ecodrive import ttobench` writes them (St. Gallen–Wil and
 * Västerås–Kolbäck start on +11.9 and +10.8 permille; Yizhuang has 14 stops), no hidden effect: verdict none and no data warning on every noise seed
 * (10 in the release tree, 3 under the sanitizers).  Before the fix St. Gallen–Wil said
 * adhesion on 5 of 10 seeds, Västerås–Kolbäck on 2.  The tunnel (no tunnels) and, with
 * one start, adhesion and starting are untestable: no estimate. */
static void test_real_tracks_null_says_none(void **state)
{
    (void)state;
#if defined(__SANITIZE_ADDRESS__)
    const int seeds = 3;
#else
    const int seeds = getenv("ECODRIVE_VALGRIND") ? 1 : 10; /* valgrind: the memory, not the statistics */
#endif
    const char *tracks[] = {"tests/lines/tto-stgallen-wil", "tests/lines/tto-vasteras-kolback",
                            "tests/lines/tto-fribourg-bern", "tests/lines/tto-yizhuang"};
    for (int t = 0; t < 4; t++) {
        int yz = t == 3; /* Yizhuang: 14 stops, 13 starts: adhesion testable there */
        int none = 0;
        for (int sd = 1; sd <= seeds; sd++) {
            WbDiagnosis d;
            diagnose_on(tracks[t], "none", NULL, (unsigned long long)sd, &d);
            if (!strcmp(d.verdict, "none"))
                none++;
            else
                print_message("  %s seed %d: verdict %s\n", tracks[t], sd, d.verdict);
            assert_int_equal(d.nwarn, 0);
            const WbCandidate *tu = cand_named(&d, "tunnel"), *ad = cand_named(&d, "adhesion");
            assert_false(tu->testable);
            assert_int_equal(tu->support_windows, 0);
            assert_true(isnan(tu->estimate[0]));
            assert_int_equal(d.starts, yz ? 13 : 1);
            if (!yz)
                assert_false(ad->testable); /* one start: too few windows */
            /* no headings (TTOBench has none): a wind is a Davis change, untestable */
            const WbCandidate *wi = cand_named(&d, "wind");
            assert_false(wi->testable);
            assert_string_equal(wi->untestable_why, "the line has no headings");
            wb_diagnosis_free(&d);
        }
        printf("  %s: none on %d of %d seeds\n", tracks[t] + 12, none, seeds);
        assert_int_equal(none, seeds);
    }
}

/* A hidden curve on St. Gallen–Wil (17.8 curve km, R from 300 m): found (the old
 * diagnose said adhesion, finding 1). */
static void test_real_track_hidden_curve_found(void **state)
{
    (void)state;
    if (getenv("ECODRIVE_VALGRIND"))
        skip(); /* a diagnosis on a real track is covered by the null case above */
    WbDiagnosis d;
    diagnose_on("tests/lines/tto-stgallen-wil", "curve", NULL, 1, &d);
    printf("  St. Gallen-Wil, hidden curve: verdict %s (%.1f %%, size %.2f)\n", d.verdict, d.cand[0].explained_pct,
           d.cand[0].estimate[0]);
    assert_string_equal(d.verdict, "curve");
    assert_true(d.cand[0].physical);
    wb_diagnosis_free(&d);
}

/* ---- a defective recorder is named, not diagnosed as physics (issue 14, finding 5) ---- */

static void defect_named(const char *defect, const char *kind, double value, double tol)
{
    WbDiagnosis d;
    diagnose_on("tests/lines/wb-line", "none", defect, 1, &d);
    int found = 0;
    for (int q = 0; q < d.nwarn; q++) {
        printf("  %-8s %s: %s\n", defect, d.warn[q].kind, d.warn[q].message);
        if (!strcmp(d.warn[q].kind, kind)) {
            found = 1;
            assert_true(fabs(d.warn[q].value - value) <= tol);
        }
    }
    assert_int_equal(d.nwarn, 1); /* that one, no other */
    assert_true(found);
    assert_true(d.defective);
    assert_string_equal(d.verdict, "none");
    /* no candidate entered with a size no real train has */
    for (int c = 0; c < d.ncand; c++)
        assert_true(!d.cand[c].selected || d.cand[c].physical);
    if (!strcmp(defect, "tacho")) { /* more traction than the table: the old verdict, not physical */
        const WbCandidate *tr = cand_named(&d, "traction");
        assert_true(tr->estimate[0] < 0);
        assert_false(tr->physical);
        assert_false(tr->selected);
    }
    wb_diagnosis_free(&d);
}

static void test_defect_tacho_2pct_high(void **s) { (void)s; defect_named("tacho", "speed_scale", 0.02, 0.003); }
/* under valgrind the tacho case alone: the three run the same checks on their own logs */
static void test_defect_odometer_2pct_short(void **s)
{
    (void)s;
    if (getenv("ECODRIVE_VALGRIND"))
        skip();
    defect_named("odometer", "odometer_scale", -0.02, 0.003);
}
static void test_defect_notch_3s_late(void **s)
{
    (void)s;
    if (getenv("ECODRIVE_VALGRIND"))
        skip();
    defect_named("lag", "channel_lag", 3, 0);
}

/* ---- one hidden effect: diagnose names it, fit recovers it, the error falls ---- */

static void hidden_effect(const char *name, const char *start_arg, const char *pinned)
{
    /* under valgrind one hidden case (the tunnel) covers diagnose and fit's code for memory
     * errors; every case's figures are checked in the release and ASan trees */
    if (getenv("ECODRIVE_VALGRIND") && strcmp(name, "tunnel") != 0) {
        print_message("  %-8s skipped under valgrind (the release and ASan trees run it)\n", name);
        skip();
    }
    assert_false(isnan(clean_rmse)); /* the clean case runs first */
    char why[256];
    Mlog lg;
    Wb wb;
    EdError err;
    open_case(name, NULL, &lg, &wb);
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

/* ---- the fuel side (issue 24): the fuel model at the measured states, fuel-side candidates ---- */

/* A hidden effect the fuel column names: diagnose's verdict (wb_verdict), the fuel check's
 * mismatch, the fit of the verdict recovering the truth. */
static void fuel_side(const char *name, const char *verdict, const char *side, const char *start_arg)
{
    if (getenv("ECODRIVE_VALGRIND") && strcmp(name, "aux") != 0) {
        print_message("  %-8s skipped under valgrind (the release and ASan trees run it)\n", name);
        skip();
    }
    char why[256];
    Mlog lg;
    Wb wb;
    EdError err;
    open_case(name, NULL, &lg, &wb);
    WbFuel fu;
    assert_int_equal(wb_fuel_check(&wb, NULL, &fu), 0);
    printf("  %-8s fuel model at the measured states: %+.2f %% (floor %.2f %%), where: %s\n", name, fu.error_pct,
           fu.floor_pct, fu.where);
    assert_true(fu.mismatch);
    WbVerdict v;
    assert_int_equal(wb_verdict(&wb, &v, &err), 0);
    printf("  %-8s verdict %s (%s), motion screen %s\n", name, v.verdict, v.side, v.d.verdict);
    assert_string_equal(v.verdict, verdict);
    assert_string_equal(v.side, side);
    wb_verdict_free(&v);
    EffectInst e;
    assert_int_equal(effect_parse_arg(start_arg, &e, why, sizeof why), 0);
    WbFit f;
    assert_int_equal(wb_fit(&wb, &e, strchr(start_arg, '=') ? "from_notch,to_notch" : "", &f, &err), 0);
    const char *key;
    double truth = truth_case_value(name, &stock, &key);
    int k = effect_param_index(e.def, key);
    assert_true(k >= 0);
    printf("  %-8s fit: %s = %.4g (truth %.4g); fuel %+.2f -> %+.3f %%, speed %.3f -> %.3f km/h\n", name, key, f.best.p[k],
           truth, f.before.fuel_error_pct, f.after.fuel_error_pct, f.before.speed_rmse_kmh, f.after.speed_rmse_kmh);
    assert_true(fabs(f.best.p[k] / truth - 1.0) <= 0.10);
    assert_true(fabs(f.after.fuel_error_pct) <= 0.5);
    assert_true(f.after.speed_rmse_kmh <= 1.2 * clean_rmse);
    wb_close(&wb);
    mlog_free(&lg);
}

static void test_fuel_side_aux(void **s) { (void)s; fuel_side("aux", "aux", "both", "aux"); }
static void test_fuel_side_injectors(void **s)
{
    (void)s;
    fuel_side("fuel", "fuelscale", "fuel", "fuelscale=from_notch:4,to_notch:6");
}

/* the clean log's fuel model is within its floor (the null of the fuel side) */
static void test_fuel_side_clean(void **state)
{
    (void)state;
    Mlog lg;
    Wb wb;
    open_case("none", NULL, &lg, &wb);
    WbFuel fu;
    assert_int_equal(wb_fuel_check(&wb, NULL, &fu), 0);
    printf("  clean    fuel model %+.3f %% (floor %.2f %%, resolution %.3g l)\n", fu.error_pct, fu.floor_pct, fu.resolution_l);
    assert_false(fu.mismatch);
    assert_true(fabs(fu.error_pct) < fu.floor_pct);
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

/* Where it fails (issue 14, finding 6): compare's error tables.  The hidden tunnel makes the
 * error grow inside the tunnels (the model runs too fast there) and not elsewhere, where the
 * error carried out of them is largest; every compared sample is in one speed band. */
static void test_error_tables_point_at_the_tunnel(void **state)
{
    (void)state;
    /* the radius below which a curve matters for the 592 (by hand: Davis at 80 km/h 2.41 +
     * 0.0247·80 + 0.00057·6400 = 8.034 kN; Röckl 650/(R − 55) kg/t · 135 t · g = 0.8034 kN
     * at R = 55 + 860.53/0.8034 = 1126.1 m) */
    assert_true(fabs(wb_curve_matters_m(&stock) - 1126.1) < 0.5);
    Mlog lg;
    Wb wb;
    EdError err;
    open_wb("tests/data/wb-tunnel.csv", &lg, &wb);
    WbRun run;
    assert_int_equal(wb_replay(&wb, NULL, 0, &run, NULL, NULL, &err), 0);
    WbBin band[WB_NBANDS], feat[WB_NFEATURES];
    wb_error_tables(&wb, &run, band, feat);
    int nb = 0;
    for (int q = 0; q < WB_NBANDS; q++)
        nb += band[q].n;
    assert_int_equal(nb, run.fig.nsamples);
    printf("  tunnel log: error growth %+.2f km/h per km in tunnels, %+.2f elsewhere (RMSE %.2f, %.2f km/h)\n",
           feat[0].grow_kmh_per_km, feat[5].grow_kmh_per_km, feat[0].rmse_kmh, feat[5].rmse_kmh);
    assert_string_equal(feat[0].label, "tunnel");
    assert_true(feat[0].n > 100);
    assert_true(feat[0].grow_kmh_per_km > 2.0);
    assert_true(fabs(feat[5].grow_kmh_per_km) < 0.5);
    assert_true(feat[5].rmse_kmh > feat[0].rmse_kmh); /* the plain RMSE table would point elsewhere */
    wb_run_free(&run);
    wb_close(&wb);
    mlog_free(&lg);
}

/* the wind direction is recovered too */
static void test_hidden_wind_direction_recovered(void **state)
{
    (void)state;
    if (getenv("ECODRIVE_VALGRIND"))
        skip(); /* its log is the wind case's, skipped under valgrind */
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

/* The log of tests/data/wb-none.csv (a truth run on this line) at name, its `# KEY = …` comment
 * saying value: a log recorded on another line or stock (only the claim differs; the truth
 * integrator's run, 3 s under valgrind, made the same log). */
static void claim_log(const char *name, const char *key, const char *value, char *path, size_t n)
{
    log_path(path, n, name);
    FILE *in = fopen("tests/data/wb-none.csv", "r"), *out = fopen(path, "w");
    assert_non_null(in);
    assert_non_null(out);
    char buf[512], want[64];
    snprintf(want, sizeof want, "# %s = ", key);
    int said = 0;
    while (fgets(buf, sizeof buf, in)) {
        if (!strncmp(buf, want, strlen(want))) {
            fprintf(out, "%s%s\n", want, value);
            said++;
        } else
            fputs(buf, out);
    }
    fclose(in);
    assert_int_equal(fclose(out), 0);
    assert_int_equal(said, 1);
}

static void test_log_of_another_line_or_stock_is_refused(void **state)
{
    (void)state;
    char path[128];
    claim_log("otherline", "line", "valencia-cuenca", path, sizeof path);
    Mlog lg;
    EdError err;
    assert_int_equal(mlog_load(&lg, path, &err), 0);
    assert_int_equal(check_claim(path, lg.line_id_line, "line", lg.line_id, line.id, &err), -1);
    assert_string_equal(err.file, path);
    assert_int_equal(err.line, 2);
    assert_non_null(strstr(err.msg, "valencia-cuenca"));
    mlog_free(&lg);
    claim_log("otherstock", "stock", "599", path, sizeof path);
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
    TruthOptions o;
    truth_options_default(&o);
    o.defects = 1;
    Mlog lg;
    Wb wb;
    EdError err;
    open_case("defects", &o, &lg, &wb);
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

/* ---- long logs (bounded memory: mlog.h) ---- */

/* v with d decimals at p (fast: the big log has 10⁷ rows); returns the end */
static char *put_fixed(char *p, double v, int d)
{
    static const double scale[] = {1, 10, 100, 1000, 10000, 100000};
    long long k = llround(fabs(v) * scale[d]);
    if (v < 0 && k > 0)
        *p++ = '-';
    char tmp[32];
    int n = 0;
    do
        tmp[n++] = (char)('0' + k % 10), k /= 10;
    while (k > 0 || n <= d);
    while (n > 0) {
        *p++ = tmp[--n];
        if (n == d && d > 0)
            *p++ = '.';
    }
    return p;
}

/* A 10 Hz recorder left on for `rows` rows, built from the 1 Hz log src: parked at the
 * origin, src's run interpolated to 10 Hz (km, speed, fuel linear, the notch held), a
 * layover of `lay` rows (72000: 2 hours) at the first intermediate stop, parked at the terminus.
 * At rest: GPS noise of 1.5 m on km and 0.2 km/h on speed, the engine off (fuel constant). */
static int write_big_log(const char *src, const char *out, long long rows, long long lay)
{
    Mlog s;
    EdError err;
    if (mlog_load(&s, src, &err) < 0) {
        fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.msg);
        return -1;
    }
    FILE *fp = fopen(out, "w");
    if (!fp) {
        mlog_free(&s);
        return -1;
    }
    static char buf[1 << 16];
    setvbuf(fp, buf, _IOFBF, sizeof buf);
    fprintf(fp, "# a 10 Hz recorder left on, made from %s by test_workbench --write-big-log\n", src);
    if (s.line_id[0])
        fprintf(fp, "# line = %s\n", s.line_id);
    if (s.stock_id[0])
        fprintf(fp, "# stock = %s\n", s.stock_id);
    fprintf(fp, "time_s,km,speed_kmh,notch,fuel_l\n");
    const MlogRow *r = s.rows;
    long long run = 10LL * (s.n - 1), pre = (rows - run - lay) / 2, post = rows - pre - run - lay;
    if (pre < 0)
        pre = post = 0;
    long long T = 0;
    uint64_t x = 88172645463325252ULL;
#define NOISE() (x ^= x << 13, x ^= x >> 7, x ^= x << 17, (double)(x >> 11) / 9007199254740992.0 - 0.5)
#define REST(m, km, notch, fuel)                                                                                      \
    for (long long q = 0; q < (m); q++, T++) {                                                                        \
        char line[128], *p = put_fixed(line, T / 10.0, 1);                                                            \
        *p++ = ',';                                                                                                   \
        p = put_fixed(p, (km) + 0.003 * NOISE(), 5);                                                                  \
        *p++ = ',';                                                                                                   \
        p = put_fixed(p, fabs(0.4 * NOISE()), 2);                                                                     \
        p += sprintf(p, ",%g,", notch);                                                                               \
        p = put_fixed(p, fuel, 3);                                                                                    \
        *p++ = '\n';                                                                                                  \
        fwrite(line, 1, (size_t)(p - line), fp);                                                                      \
    }
    REST(pre, r[0].km, r[0].notch, r[0].fuel_l);
    int laid = 0;
    for (int i = 0; i + 1 < s.n; i++) {
        if (!laid && i > 0 && r[i].speed_kmh < 0.5 && r[i - 1].speed_kmh < 0.5 && r[i].km > 5 && r[i].km < 27) {
            REST(lay, r[i].km, r[i].notch, r[i].fuel_l);
            laid = 1;
        }
        for (int k = 0; k < 10; k++, T++) {
            double a = k / 10.0;
            fprintf(fp, "%lld.%d,%.5f,%.2f,%g,%.3f\n", T / 10, (int)(T % 10), r[i].km + a * (r[i + 1].km - r[i].km),
                    r[i].speed_kmh + a * (r[i + 1].speed_kmh - r[i].speed_kmh), r[i].notch,
                    r[i].fuel_l + a * (r[i + 1].fuel_l - r[i].fuel_l));
        }
    }
    if (!laid)
        post += lay;
    REST(post, r[s.n - 1].km, r[s.n - 1].notch, r[s.n - 1].fuel_l);
#undef REST
#undef NOISE
    mlog_free(&s);
    return fclose(fp) == 0 ? 0 : -1;
}

/* Every data row of a time_s,km,speed_kmh,notch,fuel_l file, as read (no repairs). */
static MlogRow *raw_rows(const char *path, int *n)
{
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    int cap = 1024, hdr = 0;
    MlogRow *v = malloc((size_t)cap * sizeof *v);
    char buf[512];
    *n = 0;
    while (fgets(buf, sizeof buf, fp)) {
        if (buf[0] == '#')
            continue;
        if (!hdr++) {
            assert_string_equal(buf, "time_s,km,speed_kmh,notch,fuel_l\n");
            continue;
        }
        if (*n == cap)
            v = realloc(v, (size_t)(cap *= 2) * sizeof *v);
        MlogRow *w = &v[*n];
        assert_int_equal(sscanf(buf, "%lf,%lf,%lf,%lf,%lf", &w->time_s, &w->km, &w->speed_kmh, &w->notch, &w->fuel_l),
                         5);
        ++*n;
    }
    fclose(fp);
    return v;
}

/* An ordinary 1 Hz log loads exactly as before the bounded-memory loader: every row
 * (but the repaired ones), nothing thinned, nothing folded. */
static void test_ordinary_logs_load_every_row(void **state)
{
    (void)state;
    char gen[128];
    log_path(gen, sizeof gen, "none"); /* made by the first test */
    const char *files[] = {"tests/data/wb-none.csv", "tests/data/wb-tunnel.csv", "tests/data/wb-defects.csv", gen};
    for (int f = 0; f < 4; f++) {
        int n;
        MlogRow *raw = raw_rows(files[f], &n);
        Mlog lg;
        EdError err;
        assert_int_equal(mlog_load(&lg, files[f], &err), 0);
        assert_int_equal(lg.rows_read, n);
        assert_int_equal(lg.thinned, 0);
        assert_int_equal(lg.collapsed, 0);
        assert_int_equal(lg.nrest, 0);
        assert_int_equal(lg.n, n - lg.repeats - lg.jumps);
        for (int i = 0, j = 0; i < lg.n; i++, j++) {
            while (j < n && raw[j].time_s != lg.rows[i].time_s)
                j++; /* a repaired row */
            assert_true(j < n);
            assert_memory_equal(&lg.rows[i], &raw[j], sizeof raw[j]);
        }
        mlog_free(&lg);
        free(raw);
    }
}

/* A 10 Hz log left on for a day with long rests: thinned and folded as mlog.h says, and
 * the workbench figures are those of the 1 Hz log it was made from. */
static void test_long_log_thinned_and_folded(void **state)
{
    (void)state;
    char path[128];
    log_path(path, sizeof path, "long");
    /* valgrind and ASan: the memory, on 30000 rows (a 3-minute layover, the rests at both ends
     * still folded: every path of the 400000-row case of the release tree) */
    const int small = getenv("ECODRIVE_VALGRIND") || ED_TEST_SANITIZED;
    const int rows = small ? 30000 : 400000;
    assert_int_equal(write_big_log("tests/data/wb-none.csv", path, rows, small ? 2000 : 72000), 0);
    int n;
    MlogRow *raw = raw_rows(path, &n);
    assert_int_equal(n, rows);
    Mlog lg;
    EdError err;
    assert_int_equal(mlog_load(&lg, path, &err), 0);
    printf("  long log: %lld rows, %d kept, %lld thinned, %lld folded in %d rest record(s)\n", lg.rows_read, lg.n,
           lg.thinned, lg.collapsed, lg.nrest);
    assert_int_equal(lg.rows_read, rows);
    assert_int_equal(lg.n + lg.thinned + lg.collapsed, rows);
    assert_true(lg.n < 6000);
    assert_true(lg.nrest >= 3);
    /* every kept sample is a row of the file; first and last kept; both sides of every
     * notch change in motion and of every start and stop kept; kept samples at most
     * MLOG_QUANTUM_S apart while moving */
    int *at = malloc((size_t)n * sizeof *at); /* raw row → kept index or -1 */
    for (int j = 0; j < n; j++)
        at[j] = -1;
    for (int i = 0, j = 0; i < lg.n; i++, j++) {
        while (j < n && raw[j].time_s != lg.rows[i].time_s)
            j++;
        assert_true(j < n);
        assert_memory_equal(&lg.rows[i], &raw[j], sizeof raw[j]);
        at[j] = i;
    }
    assert_true(at[0] == 0 && at[n - 1] == lg.n - 1);
    for (int j = 1; j < n; j++) {
        int rest0 = raw[j - 1].speed_kmh < MLOG_REST_KMH, rest1 = raw[j].speed_kmh < MLOG_REST_KMH;
        /* (a notch change in the middle of a long rest run may be folded away) */
        if ((raw[j].notch != raw[j - 1].notch && !(rest0 && rest1)) || rest0 != rest1) {
            assert_true(at[j - 1] >= 0);
            assert_true(at[j] >= 0);
        }
    }
    for (int i = 1; i < lg.n; i++)
        if (lg.rows[i].speed_kmh >= MLOG_REST_KMH)
            assert_true(lg.rows[i].time_s - lg.rows[i - 1].time_s <= MLOG_QUANTUM_S + 1e-9);
    /* the mean km of every rest run (the stop points) is that of all its rows */
    int runs = 0;
    for (int j = 0; j < n;) {
        if (raw[j].speed_kmh >= MLOG_REST_KMH) {
            j++;
            continue;
        }
        int a = j;
        double s = 0;
        while (j < n && raw[j].speed_kmh < MLOG_REST_KMH)
            s += raw[j++].km;
        int ka = at[a], kb = at[j - 1] + 1;
        assert_true(ka >= 0 && kb > ka);
        assert_true(fabs(mlog_rest_km(&lg, ka, kb) - s / (j - a)) < 1e-9);
        runs++;
    }
    assert_true(runs >= 6);
    free(at);
    free(raw);
    /* the figures: those of the 1 Hz log */
    Mlog l1;
    Wb wb, wb1;
    open_wb("tests/data/wb-none.csv", &l1, &wb1);
    SimOptions o;
    opts(&o);
    assert_int_equal(wb_open(&wb, &lg, &line, &stock, &o, &err), 0);
    assert_int_equal(wb.nsec, wb1.nsec);
    for (int k = 0; k < wb.nsec; k++) {
        assert_true(fabs(wb.sec[k].from_km - wb1.sec[k].from_km) < 0.002);
        assert_true(fabs(wb.sec[k].to_km - wb1.sec[k].to_km) < 0.002);
        assert_true(fabs(wb.sec[k].t_meas_s - wb1.sec[k].t_meas_s) < 1.5);
    }
    WbRun run, run1;
    assert_int_equal(wb_replay(&wb, NULL, 1, &run, NULL, NULL, &err), 0);
    assert_int_equal(wb_replay(&wb1, NULL, 1, &run1, NULL, NULL, &err), 0);
    printf("  long log: speed RMSE %.3f km/h (1 Hz log %.3f), time %+.3f %% (%+.3f %%), fuel %+.3f %% (%+.3f %%)\n",
           run.fig.speed_rmse_kmh, run1.fig.speed_rmse_kmh, run.fig.time_error_pct, run1.fig.time_error_pct,
           run.fig.fuel_error_pct, run1.fig.fuel_error_pct);
    assert_true(fabs(run.fig.speed_rmse_kmh - run1.fig.speed_rmse_kmh) < 0.1);
    assert_true(fabs(run.fig.time_error_pct - run1.fig.time_error_pct) < 0.1);
    assert_true(fabs(run.fig.fuel_error_pct - run1.fig.fuel_error_pct) < 0.2);
    wb_run_free(&run);
    wb_run_free(&run1);
    wb_close(&wb);
    wb_close(&wb1);
    mlog_free(&lg);
    mlog_free(&l1);
}

static int write_logs(const char *dir)
{
    EdError err;
    if (line_load(&line, "tests/lines/wb-line", &err) < 0 || stock_load(&stock, "tests/stock/r1/592", &err) < 0) {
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

/* A recorder's defect by name (issue 14, 5) on the options: "tacho" (speed 2 % high),
 * "odometer" (km 2 % short), "lag" (the notch channel 3 s late); and the driver: "harsh"
 * (notch 6 or nothing, braking late and hard, a signal stop every ~3 km); "1h": the recorder
 * stops after an hour; several joined by commas; "" or "-": none. */
static int truth_defect(const char *name, TruthOptions *o)
{
    if (!name || !*name || !strcmp(name, "-"))
        return 0;
    char buf[64];
    if (strlen(name) >= sizeof buf)
        return -1;
    strcpy(buf, name);
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        if (!strcmp(t, "tacho"))
            o->speed_scale = 1.02;
        else if (!strcmp(t, "odometer"))
            o->km_scale = 0.98;
        else if (!strcmp(t, "lag"))
            o->notch_lag_s = 3;
        else if (!strcmp(t, "harsh"))
            o->driver = TRUTH_DRIVER_HARSH;
        else if (!strcmp(t, "1h"))
            o->duration_s = 3600.0;
        else
            return -1;
    }
    return 0;
}

/* --write-log LINE CASE SEED PATH [DEFECT[,…]]: one truth log of the test train on any line. */
static int write_one_log(char **argv, int argc)
{
    EdError err;
    Line l;
    if (line_load(&l, argv[2], &err) < 0 || stock_load(&stock, "tests/stock/r1/592", &err) < 0) {
        fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.msg);
        return 1;
    }
    TruthHidden h;
    TruthOptions o;
    truth_options_default(&o);
    o.seed = strtoull(argv[4], NULL, 10);
    if (truth_case(argv[3], &stock, &h) < 0 || truth_defect(argc > 6 ? argv[6] : NULL, &o) < 0) {
        fprintf(stderr, "unknown case '%s' or defect\n", argv[3]);
        line_free(&l);
        return 2;
    }
    int rc = truth_write_log(&l, &stock, &h, &o, argv[5]) < 0;
    line_free(&l);
    return rc;
}

int main(int argc, char **argv)
{
    if ((argc == 6 || argc == 7) && !strcmp(argv[1], "--write-log"))
        return write_one_log(argv, argc);
    if (argc == 5 && !strcmp(argv[1], "--write-big-log"))
        return write_big_log(argv[2], argv[3], atoll(argv[4]), 72000) < 0;
    if (argc == 3 && !strcmp(argv[1], "--write-logs"))
        return write_logs(argv[2]);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_effect_records_probes_and_size_ranges),
        cmocka_unit_test(test_clean_log_model_fits_and_diagnose_says_none),
        cmocka_unit_test(test_gravity_at_a_start_on_a_gradient_at_km0),
        cmocka_unit_test(test_real_tracks_null_says_none),
        cmocka_unit_test(test_real_track_hidden_curve_found),
        cmocka_unit_test(test_defect_tacho_2pct_high),
        cmocka_unit_test(test_defect_odometer_2pct_short),
        cmocka_unit_test(test_defect_notch_3s_late),
        cmocka_unit_test(test_hidden_curve),
        cmocka_unit_test(test_hidden_tunnel),
        cmocka_unit_test(test_hidden_wind),
        cmocka_unit_test(test_hidden_wind_direction_recovered),
        cmocka_unit_test(test_error_tables_point_at_the_tunnel),
        cmocka_unit_test(test_hidden_mass),
        cmocka_unit_test(test_hidden_traction),
        cmocka_unit_test(test_hidden_davis),
        cmocka_unit_test(test_hidden_starting),
        cmocka_unit_test(test_hidden_adhesion),
        cmocka_unit_test(test_fuel_side_clean),
        cmocka_unit_test(test_fuel_side_aux),
        cmocka_unit_test(test_fuel_side_injectors),
        cmocka_unit_test(test_log_of_another_line_or_stock_is_refused),
        cmocka_unit_test(test_log_off_the_line_is_refused),
        cmocka_unit_test(test_gaps_repeats_and_gps_jump_are_repaired),
        cmocka_unit_test(test_ordinary_logs_load_every_row),
        cmocka_unit_test(test_long_log_thinned_and_folded),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
