/* The score's reference plan computed once (issue 13, scores/plan_cache.c): the cached fuel is
 * the recomputed one bit for bit (and optimize_plan's own figure on the default grid); a
 * changed line value, timetable, stock value or option misses the cache; an entry that is
 * corrupt, truncated, of another key or a bad value is recomputed and rewritten; an unwritable
 * cache directory still scores; the store keeps its own table (used when a store is, accepted by
 * schema_check, so `scores check` and import still take the store); a score is the same with
 * and without the cache. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "must.h"
#include "must_store.h"

#include "scratch.h"

#include "../scores/plan_cache.h"
#include "../scores/report.h"
#include "../scores/schema.h"
#include "../scores/keep_run.h"
#include "../scores/score.h"
#include "../scores/store.h"
#include "../src/driver.h"
#include "../src/optimize.h"

#include <math.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>


/* a path in the test's scratch directory */
typedef struct ScratchPath { char p[128]; } ScratchPath;
static ScratchPath in_scratch(const char *name)
{
    ScratchPath s;
    snprintf(s.p, sizeof s.p, "%s/%s", scratch_dir, name);
    return s;
}

static void sh(const char *fmt, ...)
{
    char cmd[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    assert_int_equal(system(cmd), 0);
}

typedef struct World {
    Line       line;
    Stock      stock;
    SimOptions o;
} World;

static void load(World *w, const char *line, const char *stock)
{
    must_load_run(&w->line, line, &w->stock, stock, &w->o);
}

static void unload(World *w)
{
    line_free(&w->line);
}

/* score_plan_optimizer with the file cache in dir; returns its result, *fuel set */
static int plan(World *w, Store *st, const char *dir, int no_cache, double *fuel, int *computed, int *hits)
{
    ScorePlanCtx pc = {.no_cache = no_cache, .cache_dir = dir};
    EdError err;
    int r = score_plan_optimizer(&pc, st, &w->line, &w->stock, &w->o, fuel, &err);
    must(r, &err);
    *computed = pc.computed;
    *hits = pc.hits;
    return r;
}

static int bits_equal(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

/* the key of w's reference plan (as score_plan_optimizer normalises it) */
static void key_of(World *w, char *key, size_t n)
{
    SimOptions o = w->o, def;
    sim_options_default(&def);
    o.dx_km = def.dx_km;
    o.nx = 0;
    OptimizeOptions oo;
    optimize_options_default(&oo);
    assert_int_equal(plan_cache_key(key, n, &w->line, &w->stock, &o, &oo), 0);
}

static void test_cached_fuel_is_the_recomputed_one_exactly(void **state)
{
    (void)state;
    ScratchPath dir = in_scratch("cache-exact");
    World w;
    load(&w, "lines/valencia-cuenca", "stock/592");
    w.o.dx_km = 0.01; /* the run's own step: the reference stays on the default grid */
    double f1, f2, f0;
    int c, h;
    assert_int_equal(plan(&w, NULL, dir.p, 0, &f1, &c, &h), 1);
    assert_int_equal(c, 1);
    assert_int_equal(h, 0);
    assert_int_equal(plan(&w, NULL, dir.p, 0, &f2, &c, &h), 1);
    assert_int_equal(c, 0); /* read back, not planned */
    assert_int_equal(h, 1);
    assert_true(bits_equal(f1, f2));
    assert_int_equal(plan(&w, NULL, dir.p, 1, &f0, &c, &h), 1);
    assert_int_equal(c, 1);
    assert_true(bits_equal(f0, f2));
    /* and the optimizer's own figure for the plan on the default grid (Δx 0.1 km, nx 0) */
    SimOptions o = w.o;
    o.dx_km = 0.1;
    o.nx = 0;
    OptimizeOptions oo;
    optimize_options_default(&oo);
    Script sc;
    OptimizeReport rep;
    EdError err;
    assert_int_equal(optimize_plan(&w.line, &w.stock, &o, &oo, &sc, &rep, &err), 0);
    assert_true(bits_equal(rep.fuel_l, f2));
    assert_true(f2 > 200 && f2 < 320); /* the README's ≈ 258 l for valencia-cuenca */
    script_free(&sc);
    optimize_report_free(&rep);
    /* a run at any Δx reads the same entry */
    w.o.dx_km = 0.05;
    assert_int_equal(plan(&w, NULL, dir.p, 0, &f2, &c, &h), 1);
    assert_int_equal(h, 1);
    unload(&w);
}

/* plan w, expect a miss (computed) then a hit */
static double miss_then_hit(World *w, const char *dir)
{
    double f, g;
    int c, h;
    plan(w, NULL, dir, 0, &f, &c, &h);
    assert_int_equal(c, 1);
    plan(w, NULL, dir, 0, &g, &c, &h);
    assert_int_equal(h, 1);
    assert_true(bits_equal(f, g));
    return f;
}

static void test_changed_line_timetable_stock_or_option_misses(void **state)
{
    (void)state;
    ScratchPath dir = in_scratch("cache-miss"), lcopy = in_scratch("line"), scopy = in_scratch("stock");
    sh("cp -r lines/test-stop '%s' && cp -r stock/592 '%s'", lcopy.p, scopy.p);
    World w;
    load(&w, lcopy.p, scopy.p);
    double base = miss_then_hit(&w, dir.p);
    unload(&w);

    /* a speed limit (a value of the line) */
    sh("sed -i 's/^0,120$/0,70/' '%s/speed.csv' && grep -q '^0,70$' '%s/speed.csv'", lcopy.p, lcopy.p);
    load(&w, lcopy.p, scopy.p);
    double slower = miss_then_hit(&w, dir.p);
    assert_false(bits_equal(slower, base));
    unload(&w);

    /* the timetable: a later arrival at the terminus */
    sh("sed -i 's/^10,End,08:13:00,,yes$/10,End,08:15:00,,yes/' '%s/stations.csv' && grep -q '08:15:00' '%s/stations.csv'",
       lcopy.p, lcopy.p);
    load(&w, lcopy.p, scopy.p);
    double later = miss_then_hit(&w, dir.p);
    assert_false(bits_equal(later, slower)); /* more time: less fuel */
    unload(&w);

    /* the stock: a heavier train */
    sh("sed -i 's/^mass_t = 135$/mass_t = 140/' '%s/unit.ini' && grep -q '^mass_t = 140$' '%s/unit.ini'", scopy.p, scopy.p);
    load(&w, lcopy.p, scopy.p);
    double heavier = miss_then_hit(&w, dir.p);
    assert_true(heavier > later);

    /* an option the plan reads: the dwell, an effect's parameter */
    w.o.min_dwell_s += 10;
    miss_then_hit(&w, dir.p);
    w.o.min_dwell_s -= 10;
    double f;
    int c, h;
    plan(&w, NULL, dir.p, 0, &f, &c, &h);
    assert_int_equal(h, 1); /* back to the stored options: the earlier entry */
    assert_true(bits_equal(f, heavier));
    SimOptions keep = w.o;
    EffectInst e;
    char why[128];
    assert_int_equal(effect_parse_arg("curve=scale:1.5", &e, why, sizeof why), 0);
    effects_enable(&w.o.effects, &e);
    miss_then_hit(&w, dir.p);
    w.o = keep;
    /* but not the run's own step or mass points: the reference is planned on the default grid */
    w.o.dx_km = 0.02;
    w.o.nx = 7;
    plan(&w, NULL, dir.p, 0, &f, &c, &h);
    assert_int_equal(h, 1);
    assert_true(bits_equal(f, heavier));
    unload(&w);
}

static void write_file(const char *path, const char *text, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

static void test_corrupt_entry_is_recomputed(void **state)
{
    (void)state;
    ScratchPath dir = in_scratch("cache-corrupt");
    char file[1024], key[PLAN_CACHE_KEY_MAX];
    World w;
    load(&w, "lines/test-stop", "stock/592");
    double good = miss_then_hit(&w, dir.p);
    key_of(&w, key, sizeof key);
    assert_int_equal(plan_cache_file(file, sizeof file, dir.p, key), 0);
    struct stat sb;
    assert_int_equal(stat(file, &sb), 0);

    char fuel_hex[64];
    snprintf(fuel_hex, sizeof fuel_hex, "%a", 1.5 * good);
    char *text = malloc(PLAN_CACHE_KEY_MAX + 512);
    assert_non_null(text);
    const char *bad[] = {
        "",                                                 /* empty */
        "garbage\n",                                        /* not ours */
        "ecodrive-plan-cache 1\nkey=",                      /* truncated in the header */
        NULL,                                               /* truncated after the fuel (below) */
        NULL,                                               /* another key (below) */
        NULL,                                               /* a value that is no fuel (below) */
        NULL,                                               /* trailing bytes (below) */
    };
    for (int i = 0; i < 7; i++) {
        if (bad[i])
            snprintf(text, PLAN_CACHE_KEY_MAX + 512, "%s", bad[i]);
        else if (i == 3)
            snprintf(text, PLAN_CACHE_KEY_MAX + 512, "ecodrive-plan-cache 1\nkey=%s\nfuel_l=%s\nok=", key, fuel_hex);
        else if (i == 4)
            snprintf(text, PLAN_CACHE_KEY_MAX + 512, "ecodrive-plan-cache 1\nkey=%.*sX\nfuel_l=%s\nok=1\nend\n",
                     (int)strlen(key) - 1, key, fuel_hex);
        else if (i == 5)
            snprintf(text, PLAN_CACHE_KEY_MAX + 512, "ecodrive-plan-cache 1\nkey=%s\nfuel_l=-inf\nok=1\nend\n", key);
        else
            snprintf(text, PLAN_CACHE_KEY_MAX + 512, "ecodrive-plan-cache 1\nkey=%s\nfuel_l=%s\nok=1\nend\nX", key,
                     fuel_hex);
        write_file(file, text, strlen(text));
        double f;
        int c, h;
        assert_int_equal(plan(&w, NULL, dir.p, 0, &f, &c, &h), 1);
        assert_int_equal(c, 1); /* recomputed */
        assert_true(bits_equal(f, good));
        plan(&w, NULL, dir.p, 0, &f, &c, &h); /* and rewritten whole */
        assert_int_equal(h, 1);
        assert_true(bits_equal(f, good));
    }
    /* the entry is read for what it says: a well-formed entry with another fuel is believed
     * (the cache is the user's own; this checks that the read is real, not a recompute) */
    snprintf(text, PLAN_CACHE_KEY_MAX + 512, "ecodrive-plan-cache 1\nkey=%s\nfuel_l=%s\nok=1\nend\n", key, fuel_hex);
    write_file(file, text, strlen(text));
    double f;
    int c, h;
    plan(&w, NULL, dir.p, 0, &f, &c, &h);
    assert_int_equal(h, 1);
    assert_true(bits_equal(f, 1.5 * good));
    free(text);
    unload(&w);
}

static void test_unwritable_cache_dir_still_scores(void **state)
{
    (void)state;
    ScratchPath file = in_scratch("a-file");
    char dir[160];
    write_file(file.p, "x", 1);
    snprintf(dir, sizeof dir, "%s/ecodrive", file.p); /* under a regular file: nothing can be made there (even as root) */
    World w;
    load(&w, "lines/test-stop", "stock/592");
    double f1, f2, f0;
    int c, h;
    assert_int_equal(plan(&w, NULL, dir, 0, &f1, &c, &h), 1);
    assert_int_equal(c, 1);
    assert_int_equal(plan(&w, NULL, dir, 0, &f2, &c, &h), 1);
    assert_int_equal(c, 1); /* planned again: only time lost */
    assert_int_equal(plan(&w, NULL, NULL, 1, &f0, &c, &h), 1);
    assert_true(bits_equal(f1, f0) && bits_equal(f2, f0));
    /* and a whole scored run through keep_run, no store, the default cache dir unwritable */
    setenv("XDG_CACHE_HOME", file.p, 1);
    Sim sim;
    EdError err;
    assert_int_equal(sim_init(&sim, &w.line, &w.stock, &w.o, &err), 0);
    driver_run(&sim, DRIVER_COAST, NULL, NULL);
    KeepJob j = {.sim = &sim, .mode = MODE_DRIVER_MODEL, .status = record_status_from_sim(&sim),
                 .plan_fn = score_plan_optimizer};
    KeptRun k;
    assert_int_equal(keep_run(&j, NULL, &k, &err), KEEP_STORED);
    assert_string_equal(k.rec.parts.ref_kind, "plan");
    assert_true(bits_equal(k.rec.parts.ref_fuel_l, f0));
    keep_run_free(&k);
    sim_free(&sim);
    ScratchPath back = in_scratch("xdg-cache");
    setenv("XDG_CACHE_HOME", back.p, 1);
    unload(&w);
}

/* a coast run on w scored and recorded in db by keep_run with ctx pc */
static double scored(World *w, const char *db, ScorePlanCtx *pc, double *ref_fuel)
{
    Sim sim;
    EdError err;
    assert_int_equal(sim_init(&sim, &w->line, &w->stock, &w->o, &err), 0);
    RunTrace rt = {0};
    driver_run(&sim, DRIVER_COAST, trace_codec_row, &rt);
    KeepJob j = {.sim = &sim, .driver = "Ana", .mode = MODE_DRIVER_MODEL, .status = record_status_from_sim(&sim),
                 .trace = &rt, .db_path = db, .plan_fn = score_plan_optimizer, .plan_ctx = pc};
    KeptRun k;
    KeepOutcome rc = keep_run(&j, NULL, &k, &err);
    if (rc != KEEP_STORED)
        fail_msg("keep_run %d: %s:%d: %s / %s", rc, err.file, err.line, err.msg, k.saved.store_error);
    RunRecord r = k.rec; /* freed as r below */
    assert_string_equal(r.parts.ref_kind, "plan");
    double s = r.parts.score;
    *ref_fuel = r.parts.ref_fuel_l;
    record_free(&r);
    trace_codec_free(&rt);
    sim_free(&sim);
    return s;
}

static void test_store_keeps_its_own_table_and_the_score_is_the_same(void **state)
{
    (void)state;
    ScratchPath db = in_scratch("plans.db"), other = in_scratch("trainer.db"), dir = in_scratch("cache-store");
    World w;
    load(&w, "lines/test-stop", "stock/592");
    ScorePlanCtx none = {.no_cache = 1}, first = {.cache_dir = dir.p}, second = {.cache_dir = dir.p};
    double r0, r1, r2;
    double s0 = scored(&w, db.p, &none, &r0);
    double s1 = scored(&w, db.p, &first, &r1);
    double s2 = scored(&w, db.p, &second, &r2);
    assert_int_equal(first.computed, 1);
    assert_int_equal(second.computed, 0);
    assert_int_equal(second.hits, 1);
    assert_true(bits_equal(s0, s1) && bits_equal(s1, s2) && bits_equal(r0, r2));
    struct stat sb;
    assert_int_not_equal(stat(dir.p, &sb), 0); /* with a store, the store is the cache: no file made */

    Store *st;
    EdError err;
    assert_int_equal(store_open(&st, db.p, &err), 0);
    assert_int_equal(count(st, "SELECT count(*) FROM " PLAN_CACHE_TABLE), 1);
    assert_int_equal(count(st, "SELECT count(*) FROM " PLAN_CACHE_PTS_TABLE), 1); /* the drive too (issue 15) */
    assert_int_equal(schema_check(store_db(st), db.p, &err), 0); /* `scores check` and import accept it */
    /* a value that is no fuel in the table: a miss, recomputed and replaced */
    assert_int_equal(sqlite3_exec(store_db(st), "UPDATE " PLAN_CACHE_TABLE " SET fuel_l = 'x'", NULL, NULL, NULL),
                     SQLITE_OK);
    store_close(st);
    ScorePlanCtx third = {.cache_dir = dir.p};
    double r3;
    assert_true(bits_equal(scored(&w, db.p, &third, &r3), s0));
    assert_int_equal(third.computed, 1);

    /* the trainer imports the laptop's store, plan table and all: the runs come, the table not;
     * the trainer's own plan (issue 27: each run's reference is checked against it) is planned
     * here and kept in its own table, one entry, whatever the laptop's held */
    Store *tr;
    assert_int_equal(store_open(&tr, other.p, &err), 0);
    long added, skipped;
    must(import_store(tr, db.p, &added, &skipped, &err), &err);
    assert_int_equal(count(tr, "SELECT count(*) FROM runs"), 4);
    assert_int_equal(count(tr, "SELECT count(*) FROM " PLAN_CACHE_TABLE), 1);
    assert_int_equal(count(tr, "SELECT count(*) FROM " PLAN_CACHE_TABLE " WHERE typeof(fuel_l) = 'real'"), 1);
    store_close(tr);
    unload(&w);
}

/* 1 when the two plans' drives are the same point for point, bit for bit. */
static int same_drive(const OptimizeReport *a, const OptimizeReport *b)
{
    if (a->npts != b->npts || a->npts < 2 || !bits_equal(a->fuel_l, b->fuel_l))
        return 0;
    for (int i = 0; i < a->npts; i++) {
        const OptimizePoint *p = &a->pts[i], *q = &b->pts[i];
        if (!bits_equal(p->km, q->km) || !bits_equal(p->time_s, q->time_s) || !bits_equal(p->speed_kmh, q->speed_kmh)
            || !bits_equal(p->notch, q->notch) || !bits_equal(p->fuel_l, q->fuel_l))
            return 0;
    }
    return 1;
}

/* Issue 15: the reference plan's drive (report_reference_plan, for `plot RUN` and `scores show`)
 * kept in the store's own table: read back the computed drive bit for bit (a hit plans nothing:
 * no DP states), a blob that does not check out is a miss, recomputed and replaced. */
static void test_plan_points_cached_in_the_store(void **state)
{
    (void)state;
    ScratchPath db = in_scratch("points.db");
    World w;
    load(&w, "lines/test-stop", "stock/592");
    Store *st;
    EdError err;
    assert_int_equal(store_open(&st, db.p, &err), 0);
    OptimizeReport fresh, first, hit, again;
    int keeps;
    char why[160];
    must(report_reference_plan(NULL, &w.line, &w.stock, &w.o, &fresh, &keeps, why, sizeof why, &err), &err);
    must(report_reference_plan(st, &w.line, &w.stock, &w.o, &first, &keeps, why, sizeof why, &err), &err);
    assert_true(first.dp_states > 0 && same_drive(&fresh, &first));
    assert_int_equal(count(st, "SELECT count(*) FROM " PLAN_CACHE_PTS_TABLE), 1);
    must(report_reference_plan(st, &w.line, &w.stock, &w.o, &hit, &keeps, why, sizeof why, &err), &err);
    assert_true(hit.dp_states == 0 && same_drive(&fresh, &hit) && keeps == 1);
    assert_int_equal(sqlite3_exec(store_db(st), "UPDATE " PLAN_CACHE_PTS_TABLE " SET pts = x'0011'", NULL, NULL, NULL),
                     SQLITE_OK);
    must(report_reference_plan(st, &w.line, &w.stock, &w.o, &again, &keeps, why, sizeof why, &err), &err);
    assert_true(again.dp_states > 0 && same_drive(&fresh, &again));
    assert_int_equal(schema_check(store_db(st), db.p, &err), 0);
    OptimizeReport *all[4] = {&fresh, &first, &hit, &again};
    for (int i = 0; i < 4; i++)
        optimize_report_free(all[i]);
    store_close(st);
    unload(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_corrupt_entry_is_recomputed),
        cmocka_unit_test(test_cached_fuel_is_the_recomputed_one_exactly),
        cmocka_unit_test(test_changed_line_timetable_stock_or_option_misses),
        cmocka_unit_test(test_unwritable_cache_dir_still_scores),
        cmocka_unit_test(test_store_keeps_its_own_table_and_the_score_is_the_same),
        cmocka_unit_test(test_plan_points_cached_in_the_store),
    };
    /* under valgrind the first (the cache file's parser and writer on every kind of bad entry);
     * the others plan again and again, and the release and ASan trees run them */
    size_t n = getenv("ECODRIVE_VALGRIND") ? 1 : sizeof tests / sizeof tests[0];
    return _cmocka_run_group_tests("test_plan_cache", tests, n, scratch_setup, scratch_teardown);
}
