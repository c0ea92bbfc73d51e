/* The trainer's desk, analysis side (issue 13, scores/report.c), against independent
 * figures: a real run's fuel per section rebuilt from its stored trace against the engine's
 * own cumulative fuel at each timing point; the plan per section adding up to the plan the
 * score's reference uses; the trend against the closed-form least-squares slope; the
 * --since/--until bounds for dates that exist and do not; and the filtered listing's SQL
 * served by the indexes (EXPLAIN QUERY PLAN of the statement the store ran). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "../scores/plan_cache.h"
#include "../scores/report.h"
#include "../scores/isodate.h"
#include "../scores/numtext.h"
#include "../scores/score.h"
#include "../scores/store.h"
#include "../src/driver.h"
#include "../src/outfmt.h"

#include <math.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---- a real run: the trace as stored, and the engine's fuel at every timing point ---- */

typedef struct Drive {
    RunTrace t;
    const Line *line;
    double fuel_at[64]; /* the engine's cumulative fuel at the last row at or before station i's km */
} Drive;

static int on_row(void *ctx, const Sim *sim, const SimRow *row)
{
    Drive *d = ctx;
    trace_codec_row(&d->t, sim, row);
    for (int i = 1; i < d->line->nstations && i < 64; i++)
        if (row->km <= d->line->stations[i].km + 0.0005 && (i == 1 || row->km > d->line->stations[i - 1].km + 0.0005))
            d->fuel_at[i] = row->fuel_l; /* the last such row wins */
    return 0;
}

typedef struct Fixture {
    Line line;
    Stock stock;
    SimOptions o;
} Fixture;

static void load(Fixture *f, const char *line)
{
    EdError err;
    if (line_load(&f->line, line, &err) < 0 || stock_load(&f->stock, "stock/592", &err) < 0)
        fail_msg("%s:%d: %s", err.file, err.line, err.msg);
    sim_options_default(&f->o);
}

/* drive line with driver kind at dx; the record (trace moved in) and the engine's fuel per section */
static void drive(Fixture *f, DriverKind kind, double dx_km, RunRecord *r, double *engine_sec)
{
    EdError err;
    f->o.dx_km = dx_km;
    Sim sim;
    assert_int_equal(sim_init(&sim, &f->line, &f->stock, &f->o, &err), 0);
    Drive d = {0};
    d.line = &f->line;
    assert_int_equal(driver_run(&sim, kind, on_row, &d), SIM_FINISHED);
    assert_int_equal(record_from_sim(r, &sim, "Test", MODE_DRIVER_MODEL, RUN_FINISHED, &d.t, &err), 0);
    for (int i = 1; i < f->line.nstations; i++)
        engine_sec[i - 1] = d.fuel_at[i] - (i > 1 ? d.fuel_at[i - 1] : 0);
    engine_sec[f->line.nstations - 2] = sim.s.fuel_l - d.fuel_at[f->line.nstations - 2];
    sim_free(&sim);
}

static void check_sections(const char *line, DriverKind kind, double dx_km, double tol_pct)
{
    Fixture f = {0};
    load(&f, line);
    RunRecord r;
    double eng[64];
    drive(&f, kind, dx_km, &r, eng);
    RunSection *sec;
    double est;
    int n = report_run_sections(&r, &f.stock, &sec, &est);
    assert_int_equal(n, f.line.nstations - 1);
    double sum = 0, worst = 0;
    for (int k = 0; k < n; k++) {
        double err_pct = fabs(sec[k].fuel_l - eng[k]) / eng[k] * 100;
        printf("# %s dx %g %s: %.3f l from the trace, %.3f l by the engine (%.2f %%), time %.0f s, delay %+.0f s\n",
               line, dx_km, sec[k].station, sec[k].fuel_l, eng[k], err_pct, sec[k].time_s, sec[k].delay_s);
        worst = err_pct > worst ? err_pct : worst;
        assert_float_equal(sec[k].km_to, f.line.stations[k + 1].km, 1e-9);
        assert_true(sec[k].reached);
        assert_float_equal(sec[k].delay_s, r.timing[k].delay_s, 1e-12);
        sum += sec[k].fuel_l;
    }
    printf("# %s dx %g: the trace's own estimate %.3f l, the engine %.3f l (%+.2f %%)\n", line, dx_km, est, r.fuel_l,
           (est - r.fuel_l) / r.fuel_l * 100);
    assert_true(worst < tol_pct);
    assert_float_equal(sum, r.fuel_l, 1e-9);       /* scaled to what the engine recorded */
    assert_true(fabs(est - r.fuel_l) / r.fuel_l < 0.005); /* the trace and the stock rebuild the engine's fuel */
    /* the time per section adds up to the run's running time */
    double tsum = 0;
    for (int k = 0; k < n; k++)
        tsum += sec[k].time_s;
    assert_float_equal(tsum, r.time_s, 0.1 * n + 0.05);
    free(sec);
    /* without a stock: no fuel; without a trace: no time or fuel, the delays still there */
    n = report_run_sections(&r, NULL, &sec, &est);
    assert_true(isnan(sec[0].fuel_l) && !isnan(sec[0].time_s) && isnan(est));
    free(sec);
    free(r.trace);
    r.trace = NULL;
    r.trace_len = 0;
    n = report_run_sections(&r, &f.stock, &sec, &est);
    assert_true(isnan(sec[0].fuel_l) && isnan(sec[0].time_s) && !isnan(sec[0].delay_s));
    free(sec);
    record_free(&r);
    line_free(&f.line);
}

static void test_fuel_per_section_from_the_trace_matches_the_engine(void **state)
{
    (void)state;
    check_sections("lines/demo", DRIVER_COAST, 0.1, 0.2);
    check_sections("lines/demo", DRIVER_FLATOUT, 0.1, 0.2);
    check_sections("lines/demo", DRIVER_COAST, 0.05, 0.2);
    check_sections("lines/valencia-cuenca", DRIVER_COAST, 0.1, 0.2);
}

/* the plan per section adds up to the plan the reference uses (score_plan_optimizer, uncached) */
static void test_plan_per_section_adds_up_to_the_reference(void **state)
{
    (void)state;
    Fixture f = {0};
    load(&f, "lines/demo");
    int n = f.line.nstations - 1;
    double km[64], fu[64], tm[64], total;
    for (int i = 0; i < n; i++)
        km[i] = f.line.stations[i + 1].km;
    int keeps;
    char why[160];
    EdError err;
    f.o.dx_km = 0.01; /* a run's own step: the plan stays on the default grid */
    assert_int_equal(report_plan_sections(&f.line, &f.stock, &f.o, km, n, fu, tm, &total, &keeps, why, sizeof why, &err), 0);
    ScorePlanCtx pc = {.no_cache = 1};
    double ref;
    assert_int_equal(score_plan_optimizer(&pc, NULL, &f.line, &f.stock, &f.o, &ref, &err), 1);
    assert_true(keeps);
    assert_float_equal(total, ref, 1e-12);
    double sum = 0, tsum = 0;
    for (int i = 0; i < n; i++) {
        printf("# plan on demo, to %s: %.3f l, %.0f s\n", f.line.stations[i + 1].name, fu[i], tm[i]);
        assert_true(fu[i] > 0 && tm[i] > 0);
        sum += fu[i];
        tsum += tm[i];
    }
    assert_float_equal(sum, ref, 1e-9);
    /* the plan is on time: it reaches the terminus no later than scheduled */
    const LineStation *o = &f.line.stations[0], *z = &f.line.stations[n];
    assert_true(tsum <= z->arrive_s - o->depart_s + 1.0);
    line_free(&f.line);
}

/* ---- trend ---- */

static void test_trend_is_the_least_squares_slope_per_week(void **state)
{
    (void)state;
    const char *d3[] = {"2026-03-01T08:00:00.000Z", "2026-03-08T08:00:00.000Z", "2026-03-15T08:00:00.000Z"};
    double s3[] = {60, 70, 80};
    ReportTrend tr;
    report_trend(d3, s3, 3, &tr);
    assert_int_equal(tr.status, TREND_OK);
    assert_float_equal(tr.points_per_week, 10.0, 1e-9);
    assert_float_equal(tr.span_days, 14.0, 1e-9);
    /* uneven dates, any order: the closed form Σ(x−x̄)(y−ȳ) / Σ(x−x̄)² with x in weeks */
    const char *d5[] = {"2026-01-10T12:00:00Z", "2026-01-01T00:00:00.000Z", "2026-01-03T06:30:00.500Z",
                        "2026-02-01T00:00:00.000Z", "2026-01-20T18:00:00.000Z"};
    double s5[] = {71.5, 64.0, 66.2, 80.1, 70.0};
    double x[5], xm = 0, ym = 0, sxy = 0, sxx = 0;
    for (int i = 0; i < 5; i++) {
        x[i] = iso_utc_s(d5[i]) / (7 * 86400.0);
        xm += x[i] / 5;
        ym += s5[i] / 5;
    }
    for (int i = 0; i < 5; i++) {
        sxy += (x[i] - xm) * (s5[i] - ym);
        sxx += (x[i] - xm) * (x[i] - xm);
    }
    report_trend(d5, s5, 5, &tr);
    assert_int_equal(tr.status, TREND_OK);
    assert_int_equal(tr.runs, 5);
    assert_float_equal(tr.points_per_week, sxy / sxx, 1e-9);
    assert_float_equal(tr.span_days, 31.0, 1e-9);
    /* two runs: too few; three in one hour: too short */
    report_trend(d3, s3, 2, &tr);
    assert_int_equal(tr.status, TREND_TOO_FEW);
    assert_true(isnan(tr.points_per_week));
    const char *dh[] = {"2026-03-01T08:00:00.000Z", "2026-03-01T08:30:00.000Z", "2026-03-01T09:00:00.000Z"};
    report_trend(dh, s3, 3, &tr);
    assert_int_equal(tr.status, TREND_TOO_SHORT);
    /* a date that does not parse is not counted */
    const char *db[] = {"2026-03-01T08:00:00.000Z", "yesterday", "2026-03-15T08:00:00.000Z", "2026-02-30T00:00:00Z"};
    double sb[] = {60, 0, 80, 0};
    report_trend(db, sb, 4, &tr);
    assert_int_equal(tr.runs, 2);
    assert_int_equal(tr.status, TREND_TOO_FEW);
}

/* ---- --since / --until ---- */

static void bound_is(const char *arg, int until, const char *want)
{
    char out[32], why[200];
    if (iso_date_bound(arg, until, out, why, sizeof why) < 0)
        fail_msg("%s refused: %s", arg, why);
    if (strcmp(out, want) != 0)
        fail_msg("%s (%s): %s, want %s", arg, until ? "until" : "since", out, want);
}

static void bound_refused(const char *arg, const char *why_has)
{
    char out[32], why[200];
    if (iso_date_bound(arg, 0, out, why, sizeof why) == 0)
        fail_msg("%s accepted as %s", arg, out);
    if (!strstr(why, why_has))
        fail_msg("%s: '%s' lacks '%s'", arg, why, why_has);
}

static void test_date_bounds_exist_and_cover_what_they_name(void **state)
{
    (void)state;
    bound_is("2026-03-01", 0, "2026-03-01T00:00:00.000");
    bound_is("2026-03-01", 1, "2026-03-02T00:00:00.000");  /* a date: its whole day */
    bound_is("2026-12-31", 1, "2027-01-01T00:00:00.000");
    bound_is("2024-02-28", 1, "2024-02-29T00:00:00.000");  /* a leap year */
    bound_is("2026-02-28", 1, "2026-03-01T00:00:00.000");
    bound_is("2026-03-01T08:30", 1, "2026-03-01T08:31:00.000");
    bound_is("2026-03-01T08:30:15Z", 0, "2026-03-01T08:30:15.000");
    bound_is("2026-03-01T08:30:15.25", 0, "2026-03-01T08:30:15.250");
    bound_is("2026-03-01T08:30:15.25", 1, "2026-03-01T08:30:15.260");
    bound_is("2026-03-01T00:30+01:00", 0, "2026-02-28T23:30:00.000"); /* to UTC, across a month */
    bound_is("2026-03-01T23:30-02:00", 1, "2026-03-02T01:31:00.000");
    bound_refused("2026-02-30", "not a date that exists");
    bound_refused("2025-02-29", "not a date that exists");
    bound_refused("2026-13-01", "not a date that exists");
    bound_refused("2026-03-01T24:00", "not a date and time that exists");
    bound_refused("2026-03-01T08:61", "not a date and time that exists");
    bound_refused("2026-03-01T08:30:61", "not a date and time that exists");
    bound_refused("yesterday", "expected an ISO-8601 date");
    bound_refused("2026-3-1", "expected an ISO-8601 date");
    bound_refused("2026-03-01T08:30:15.1234", "expected an ISO-8601 date");
    bound_refused("2026-03-01x", "expected an ISO-8601 date");
    bound_refused("2026-03-01T08:30+15:00", "offset");
    bound_refused("", "expected an ISO-8601 date");
}

/* ---- the filtered listing: the SQL the store runs is served by the indexes ---- */

static char last_sql[4096];

static int on_trace(unsigned type, void *ctx, void *p, void *x)
{
    (void)ctx;
    (void)x;
    if (type == SQLITE_TRACE_STMT) {
        char *q = sqlite3_expanded_sql((sqlite3_stmt *)p);
        if (q && strstr(q, "FROM runs"))
            snprintf(last_sql, sizeof last_sql, "%s", q);
        sqlite3_free(q);
    }
    return 0;
}

static void plan_of(sqlite3 *db, char *out, size_t n)
{
    char q[4200];
    snprintf(q, sizeof q, "EXPLAIN QUERY PLAN %s", last_sql);
    sqlite3_stmt *s;
    assert_int_equal(sqlite3_prepare_v2(db, q, -1, &s, NULL), SQLITE_OK);
    size_t k = 0;
    out[0] = 0;
    while (sqlite3_step(s) == SQLITE_ROW && k < n)
        k += (size_t)snprintf(out + k, n - k, "%s; ", (const char *)sqlite3_column_text(s, 3));
    sqlite3_finalize(s);
}

static void test_filters_are_sql_on_the_indexes(void **state)
{
    (void)state;
    char path[] = "/tmp/ecodrive-test-report-XXXXXX";
    assert_non_null(mkdtemp(path));
    char db[128];
    snprintf(db, sizeof db, "%s/f.db", path);
    Store *st;
    EdError err;
    assert_int_equal(store_open(&st, db, &err), 0);
    /* three runs of a real drive under other dates and drivers */
    Fixture f = {0};
    load(&f, "lines/demo");
    const char *who[] = {"Ana", "Ana", "Bo"}, *when[] = {"2026-03-01T08:00:00.000Z", "2026-03-09T08:00:00.000Z",
                                                          "2026-03-05T08:00:00.000Z"};
    for (int i = 0; i < 3; i++) {
        RunRecord r;
        double eng[64];
        drive(&f, DRIVER_COAST, 0.1, &r, eng);
        ed_strlcpy(r.driver, who[i], sizeof r.driver);
        ed_strlcpy(r.date, when[i], sizeof r.date);
        r.parts.score = 70;
        assert_int_equal(store_add_run(st, &r, &err), 0);
        record_free(&r);
    }
    sqlite3 *h = store_db(st);
    sqlite3_exec(h, "ANALYZE", NULL, NULL, NULL);
    sqlite3_trace_v2(h, SQLITE_TRACE_STMT, on_trace, NULL);
    StoreFilter fl = {"Ana", NULL, NULL, 0, 0, NULL};
    StoreDates d = {"2026-03-02T00:00:00.000", "2026-03-10T00:00:00.000"};
    char (*ids)[STORE_ID_LEN + 1];
    int n;
    assert_int_equal(store_list_ids(st, &fl, &d, &ids, &n, &err), 0);
    assert_int_equal(n, 1); /* Ana's second run only */
    free(ids);
    char plan[1024];
    plan_of(h, plan, sizeof plan);
    printf("# --driver --since --until: %s\n", plan);
    assert_non_null(strstr(plan, "USING INDEX runs_driver (driver=? AND date>? AND date<?)"));
    RunRecord *v;
    assert_int_equal(store_list_runs_dated(st, &fl, &d, &v, &n, &err), 0);
    assert_int_equal(n, 1);
    assert_string_equal(v[0].date, when[1]);
    record_free_all(v, n);
    /* a line and stock: the ranking index */
    char lh[17], sh[17];
    text_hash_hex(f.line.hash, lh);
    text_hash_hex(f.stock.hash, sh);
    StoreFilter fline = {NULL, lh, sh, 1, 0, NULL};
    StoreDates since = {"2026-03-05T00:00:00.000", NULL};
    assert_int_equal(store_list_ids(st, &fline, &since, &ids, &n, &err), 0);
    assert_int_equal(n, 2);
    free(ids);
    plan_of(h, plan, sizeof plan);
    printf("# --line --since: %s\n", plan);
    assert_non_null(strstr(plan, "USING INDEX runs_rank (line_hash=? AND stock_hash=?)"));
    /* nothing given: every run */
    StoreFilter none = {NULL, NULL, NULL, 0, 0, NULL};
    assert_int_equal(store_list_ids(st, &none, NULL, &ids, &n, &err), 0);
    assert_int_equal(n, 3);
    /* the walk the report reads with (issue 27: statements prepared once, one snapshot) gives
     * the runs store_list_ids lists, in its order, each as store_get_run reads it */
    StoreFilter byd = {NULL, lh, sh, 1, 1, NULL};
    char (*ids2)[STORE_ID_LEN + 1];
    int n2;
    assert_int_equal(store_list_ids(st, &byd, NULL, &ids2, &n2, &err), 0);
    assert_int_equal(n2, 3);
    StoreWalk *w;
    assert_int_equal(store_walk_start(st, &byd, NULL, &w, &err), 0);
    assert_int_equal(store_walk_count(w), 3);
    for (int i = 0; i < n2; i++) {
        RunRecord a, b;
        assert_int_equal(store_walk_next(w, &a, &err), 1);
        assert_int_equal(store_get_run(st, ids2[i], &b, &err), 1);
        assert_string_equal(a.id, ids2[i]);
        assert_string_equal(a.driver, b.driver);
        assert_string_equal(a.date, b.date);
        assert_memory_equal(&a.parts, &b.parts, offsetof(ScoreParts, fuel_pct));
        assert_int_equal(a.ntiming, b.ntiming);
        assert_true(a.ntiming > 0);
        for (int k = 0; k < a.ntiming; k++) {
            const RunTiming *x = &a.timing[k], *y = &b.timing[k];
            assert_int_equal(x->idx, y->idx);
            assert_string_equal(x->station, y->station);
            assert_true(x->km == y->km && x->stop == y->stop && x->reached == y->reached && x->stopped == y->stopped);
            assert_memory_equal(&x->scheduled_s, &y->scheduled_s, sizeof x->scheduled_s);
            assert_memory_equal(&x->actual_s, &y->actual_s, sizeof x->actual_s);
            assert_memory_equal(&x->delay_s, &y->delay_s, sizeof x->delay_s);
            assert_memory_equal(&x->stop_error_m, &y->stop_error_m, sizeof x->stop_error_m);
        }
        assert_int_equal(a.nevents, b.nevents);
        if (a.nevents)
            assert_memory_equal(a.events, b.events, (size_t)a.nevents * sizeof *a.events);
        assert_int_equal(a.trace_len, b.trace_len);
        assert_true(a.trace_len > 0);
        assert_memory_equal(a.trace, b.trace, a.trace_len);
        assert_string_equal(a.options, b.options);
        assert_string_equal(a.policy ? a.policy : "", b.policy ? b.policy : "");
        record_free(&a);
        record_free(&b);
    }
    RunRecord end;
    assert_int_equal(store_walk_next(w, &end, &err), 0);
    store_walk_end(w);
    free(ids2);
    free(ids);
    store_close(st);
    line_free(&f.line);
    unlink(db);
    char side[160];
    snprintf(side, sizeof side, "%s-wal", db);
    unlink(side);
    snprintf(side, sizeof side, "%s-shm", db);
    unlink(side);
    rmdir(path);
}

/* issue 25: every number printed is the shortest text that reads back to the same double */
static void test_numbers_are_the_shortest_text_that_reads_back(void **state)
{
    (void)state;
    static const struct { double v; const char *want; } c[] = {
        {1500, "1500"},         {855, "855"},           {0.1, "0.1"},       {1105.8, "1105.8"},
        {0.0001, "0.0001"},     {1.5e-5, "0.000015"},   {1e-6, "1e-06"},    {1e20, "1e+20"},
        {1e16, "10000000000000000"}, {1e17, "1e+17"},   {-2.5, "-2.5"},     {-0.0, "-0"},
        {0, "0"},               {8836.195960212004, "8836.195960212004"},  {1.0 / 3, "0.3333333333333333"},
        {5e-324, "5e-324"},     {1.7976931348623157e308, "1.7976931348623157e+308"},
        {9007199254740993.0, "9007199254740992"}, {0.5, "0.5"}, {1024, "1024"},
    };
    char buf[32];
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        outfmt_num(buf, sizeof buf, c[i].v);
        assert_string_equal(buf, c[i].want);
    }
    /* every power of two and its neighbours (where the rounding interval is not symmetric), and a
     * spread of others: each reads back bit-equal, and one digit fewer does not */
    for (int e = -1074; e <= 1023; e += 7)
        for (int k = -1; k <= 1; k++) {
            double v = nextafter(ldexp(1, e), k < 0 ? 0 : k > 0 ? INFINITY : ldexp(1, e));
            outfmt_num(buf, sizeof buf, v * 3.7);
            assert_true(strtod(buf, NULL) == v * 3.7);
            outfmt_num(buf, sizeof buf, v);
            assert_true(strtod(buf, NULL) == v);
            char d[40]; /* the significant digits: no leading nor trailing zeros */
            int digits = 0;
            for (const char *p = buf; *p && *p != 'e'; p++)
                if (*p >= '0' && *p <= '9' && (digits || *p != '0'))
                    d[digits++] = *p;
            while (digits > 1 && d[digits - 1] == '0')
                digits--;
            char fewer[40];
            if (digits > 1) {
                snprintf(fewer, sizeof fewer, "%.*e", digits - 2, v);
                assert_true(strtod(fewer, NULL) != v);
            }
        }
}

/* num_fixed writes what snprintf's "%.Nf" writes (issue 27: the report's numbers without
 * printf): 2.4·10^5 values of every magnitude the report prints, ties and their neighbours
 * (k/20, k/200, k/2000 and one ulp either side), negative and signed zeros, each at 0 to 3
 * decimals, with and without '+'. */
static void expect_fixed(double v)
{
    char a[64], b[64];
    for (int prec = 0; prec <= 3; prec++)
        for (int plus = 0; plus < 2; plus++) {
            int n = num_fixed(a, v, prec, plus);
            snprintf(b, sizeof b, plus ? "%+.*f" : "%.*f", prec, v);
            if (strcmp(a, b) != 0 || n != (int)strlen(b))
                fail_msg("num_fixed(%.17g, %d, %d) = \"%s\", printf \"%s\"", v, prec, plus, a, b);
        }
}

static void test_fixed_is_printf(void **state)
{
    (void)state;
    static const double some[] = {0.0, -0.0, 0.05, 0.15, 0.25, 0.35, 0.45, 2.675, 1.005, 0.125, -0.04, -0.05,
                                  -0.25, 9.95, 99.95, 999.95, 0.5, 1.5, 2.5, -2.5, 1e-300, -1e-300, 5e-324,
                                  4503599627370495.0, 4503599627370496.0, 1e15, 123456789.125, NAN, -NAN,
                                  INFINITY, -INFINITY};
    for (size_t i = 0; i < sizeof some / sizeof *some; i++)
        expect_fixed(some[i]);
    unsigned long long x = 88172645463325252ULL;
    int n = getenv("ECODRIVE_VALGRIND") ? 3000 : 60000; /* valgrind: 80 s for all; release and ASan run all */
    for (int i = 0; i < n; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        double u = (double)(x >> 11) / 9007199254740992.0; /* [0, 1) */
        int e = (int)(x % 20) - 8;                          /* 10^-8 .. 10^11 */
        double v = u * pow(10, e) * ((x >> 5) & 1 ? -1 : 1);
        expect_fixed(v);
        double t = (double)(long long)(x % 2000000) / (x >> 3 & 1 ? 20 : x >> 4 & 1 ? 200 : 2000);
        expect_fixed(t);
        expect_fixed(nextafter(t, INFINITY));
        expect_fixed(nextafter(t, -INFINITY));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixed_is_printf),
        cmocka_unit_test(test_fuel_per_section_from_the_trace_matches_the_engine),
        cmocka_unit_test(test_plan_per_section_adds_up_to_the_reference),
        cmocka_unit_test(test_trend_is_the_least_squares_slope_per_week),
        cmocka_unit_test(test_date_bounds_exist_and_cover_what_they_name),
        cmocka_unit_test(test_filters_are_sql_on_the_indexes),
        cmocka_unit_test(test_numbers_are_the_shortest_text_that_reads_back),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
