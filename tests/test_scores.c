/* Score store tests, on real SQLite files: recording a simulated run whole, the
 * leaderboard (best per driver, current line hash only, through the index),
 * history order, import twice without duplicates and refusal of bad files,
 * migration from a schema-1 store, crash safety under SIGKILL, two writers at
 * once, names with quotes and non-ASCII letters, and the policy's every part.
 * Hardening (issue 7): hostile stores on import (huge blobs, truncated and
 * bit-flipped files, the same run ids with other content) leave the trainer's
 * store untouched by content hash; disk full (RLIMIT_FSIZE in a child) and
 * read-only or missing store directories keep the run pending, never half
 * written, and the next opening drains it. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "must.h"
#include "must_store.h"

#include "scratch.h"

#include "../scores/db.h"
#include "../scores/desk.h"
#include "../scores/desk_stats.h"
#include "../scores/hash.h"
#include "../scores/parts.h"
#include "../scores/columns.h"
#include "../scores/import_check.h"
#include "../scores/schema.h"
#include "../scores/keep_run.h"
#include "../scores/score.h"
#include "../scores/store.h"
#include "../scores/store_int.h"
#include "../scores/report_walk.h"
#include "../src/driver.h"
#include "../src/fnv.h"

#include <math.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <xxhash.h>
#include <errno.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* ---- helpers ---- */


static void db_path(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", scratch_dir, name);
}

static void rm_db(const char *path)
{
    char b[600];
    unlink(path);
    snprintf(b, sizeof b, "%s-wal", path);
    unlink(b);
    snprintf(b, sizeof b, "%s-shm", path);
    unlink(b);
}

/* pending runs written by the last open_fresh or open_drain */
static long last_drained;

/* The group the synthetic runs are in (options text, policy hash). */
#define T_OPTIONS "{\"dx_km\":0.1,\"nx\":1,\"effects\":{}}"
#define T_POLICY  "00000000000000cc"
static const StoreGroup t_group = {"00000000000000aa", "00000000000000bb", T_OPTIONS, T_POLICY};

/* A new empty store NAME in the scratch directory; its path in path (512 bytes). */
static Store *open_fresh_at(const char *name, char *path)
{
    db_path(path, 512, name);
    rm_db(path);
    Store *st;
    EdError err;
    if (pending_open_and_drain(&st, path, &last_drained, NULL, 0, &err) < 0)
        fail_msg("%s: %s", err.file, err.msg);
    return st;
}

static Store *open_fresh(const char *name)
{
    char path[512];
    return open_fresh_at(name, path);
}

/* A synthetic run: nt timing points, ne events, a 10-point trace. */
static void make_run(RunRecord *r, const char *driver, const char *line_hash, double score, double fuel,
                     RunStatus status, int nt, int ne)
{
    memset(r, 0, sizeof *r);
    assert_int_equal(text_new_id(r->id), 0);
    ed_strlcpy(r->driver, driver, sizeof r->driver);
    ed_strlcpy(r->line_id, "demo", sizeof r->line_id);
    ed_strlcpy(r->line_hash, line_hash, sizeof r->line_hash);
    ed_strlcpy(r->stock_id, "592", sizeof r->stock_id);
    ed_strlcpy(r->stock_hash, "00000000000000bb", sizeof r->stock_hash);
    static int seq;
    snprintf(r->date, sizeof r->date, "2024-01-01T00:00:%02d.%03dZ", (seq / 1000) % 60, seq % 1000);
    seq++;
    r->mode = MODE_SCRIPT;
    r->status = status;
    r->time_s = 1000;
    r->distance_km = 20;
    r->fuel_l = fuel;
    r->fuel_l_per_km = fuel / 20;
    r->delay_s = 0;
    r->on_time = status == RUN_FINISHED;
    r->decel_events = ne;
    r->parts.score = score;
    r->parts.ref_fuel_l = 30;
    ed_strlcpy(r->parts.ref_kind, "coast-driver", sizeof r->parts.ref_kind);
    ed_strlcpy(r->parts.policy_hash, T_POLICY, sizeof r->parts.policy_hash);
    r->options = strdup(T_OPTIONS);
    r->timing = calloc((size_t)nt + 1, sizeof *r->timing);
    r->events = calloc((size_t)ne + 1, sizeof *r->events);
    for (int i = 0; i < nt; i++)
        r->timing[i] = (RunTiming){i + 1, "Station", 5.0 * (i + 1), 1, 28800 + 300.0 * i, 28800 + 300.0 * i + 5, 5,
                                   1, 1, 2.5};
    for (int i = 0; i < ne; i++)
        r->events[i] = (RunEvent){EV_DECEL, -1, 0.1 * i, 10.0 * i, -0.6, 0};
    r->ntiming = nt;
    r->nevents = ne;
    RunTrace t = {0};
    for (int i = 0; i < 10; i++) {
        SimRow row = {0};
        row.km = 0.1 * i;
        row.time_s = 5.0 * i;
        row.speed_kmh = 10.0 * i;
        row.notch = i % 7 - 2;
        trace_codec_row(&t, NULL, &row);
    }
    r->trace = t.buf;
    r->trace_len = t.len;
}

static void add_run(Store *st, const char *driver, const char *line_hash, double score, double fuel, RunStatus s)
{
    RunRecord r;
    EdError err;
    make_run(&r, driver, line_hash, score, fuel, s, 3, 2);
    if (store_add_run(st, &r, &err) < 0)
        fail_msg("store_add_run: %s", err.msg);
    record_free(&r);
}

/* PRAGMA integrity_check is "ok" and every run is whole: its stored counts match
 * its rows. */
static void assert_sound(Store *st)
{
    sqlite3_stmt *s;
    assert_int_equal(sqlite3_prepare_v2(store_db(st), "PRAGMA integrity_check", -1, &s, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(s), SQLITE_ROW);
    assert_string_equal((const char *)sqlite3_column_text(s, 0), "ok");
    sqlite3_finalize(s);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE n_events !="
                               " (SELECT count(*) FROM events WHERE run_id = runs.id)"
                               " OR n_timing != (SELECT count(*) FROM timing WHERE run_id = runs.id)"),
                     0);
    assert_int_equal(count(st, "SELECT count(*) FROM events WHERE run_id NOT IN (SELECT id FROM runs)"), 0);
    assert_int_equal(count(st, "SELECT count(*) FROM timing WHERE run_id NOT IN (SELECT id FROM runs)"), 0);
}

/* ---- a real run, recorded whole ---- */

/* A run of the flat-out driver over the test-stop line with stock 592. */
typedef struct TestRun {
    Line line;
    Stock stock;
    SimOptions o;
    Sim sim;
    RunTrace t; /* its trace */
} TestRun;

/* Load, then drive w (zeroed first); the end of sim_run. */
static int drive_test_stop(TestRun *w)
{
    EdError err;
    must_load(&w->line, "lines/test-stop", &w->stock, "stock/592");
    sim_options_default(&w->o);
    assert_int_equal(sim_init(&w->sim, &w->line, &w->stock, &w->o, &err), 0);
    return driver_run(&w->sim, DRIVER_FLATOUT, trace_codec_row, &w->t);
}

static void test_record_real_run_round_trips(void **state)
{
    (void)state;
    TestRun w = {0};
    EdError err;
    assert_int_equal(drive_test_stop(&w), SIM_FINISHED);

    Store *st = open_fresh("real.db");
    ScorePolicy pol;
    score_policy_default(&pol);
    RunRecord r;
    assert_int_equal(record_from_sim(&r, &w.sim, "Núñez Ñandú", MODE_DRIVER_MODEL, RUN_FINISHED, &w.t, &err), 0);
    assert_null(w.t.buf); /* moved into the record */
    assert_int_equal(score_record(st, &pol, &r, &w.line, &w.stock, &w.o, NULL, NULL, &err), 0);
    assert_string_equal(r.parts.ref_kind, "coast-driver"); /* nothing recorded yet on this line */
    assert_true(r.trace_len > 0 && r.trace_len % STORE_TRACE_REC == 0);

    RunRecord back;
    assert_int_equal(store_get_run(st, r.id, &back, &err), 1);
    assert_string_equal(back.driver, "Núñez Ñandú");
    assert_int_equal(back.mode, MODE_DRIVER_MODEL);
    assert_int_equal(back.status, RUN_FINISHED);
    assert_float_equal(back.fuel_l, w.sim.s.fuel_l, 1e-9);
    assert_float_equal(back.time_s, w.sim.s.t_s, 1e-9);
    assert_float_equal(back.parts.score, r.parts.score, 1e-9);
    assert_int_equal(back.ntiming, w.line.nstations - 1);
    for (int i = 0; i < back.ntiming; i++) {
        assert_string_equal(back.timing[i].station, w.line.stations[i + 1].name);
        assert_float_equal(back.timing[i].delay_s, w.sim.timing[i + 1].delay_s, 1e-9);
    }
    assert_int_equal(back.nevents, w.sim.nevents);
    for (int i = 0; i < back.nevents; i++) {
        assert_int_equal(back.events[i].kind, w.sim.events[i].kind);
        assert_float_equal(back.events[i].km, w.sim.events[i].km, 1e-12);
        assert_float_equal(back.events[i].time_s, w.sim.events[i].time_s, 1e-12);
    }
    assert_int_equal(back.trace_len, r.trace_len);
    assert_memory_equal(back.trace, r.trace, r.trace_len);
    double km, ts, v, n;
    assert_int_equal(trace_codec_get(back.trace, back.trace_len, back.trace_len / STORE_TRACE_REC - 1, &km, &ts, &v, &n), 0);
    assert_float_equal(km, w.line.length_km, 0.001); /* last trace point at the terminus */

    /* a second run is judged against the first (best on-time run on this line hash) */
    char lh[17], sh[17];
    text_hash_hex(w.line.hash, lh);
    text_hash_hex(w.stock.hash, sh);
    double best;
    assert_int_equal(store_best_on_time_fuel(st, lh, sh, &best, &err), 0);
    if (r.on_time) {
        ScoreRef ref;
        assert_int_equal(score_reference(st, &pol, &w.line, &w.stock, &w.o, NULL, NULL, &ref, &err), 0);
        assert_string_equal(ref.kind, "best-run");
        assert_float_equal(ref.fuel_l, r.fuel_l, 1e-9);
    }
    /* a 6-digit prefix finds it; a bad one is refused */
    char prefix[7];
    memcpy(prefix, r.id, 6);
    prefix[6] = '\0';
    RunRecord p2;
    assert_int_equal(store_get_run(st, prefix, &p2, &err), 1);
    record_free(&p2);
    assert_int_equal(store_get_run(st, "zz'; --", &p2, &err), -1);
    assert_sound(st);
    record_free(&back);
    record_free(&r);
    store_close(st);
    sim_free(&w.sim);
    line_free(&w.line);
}

/* ---- names ---- */

static void test_names_with_quotes_and_accents_round_trip(void **state)
{
    (void)state;
    static const char *const names[] = {
        "O'Brien; DROP TABLE runs;--", "Núñez Ñandú", "Say \"hi\", then \\leave", "Ødegård–Łukasiewicz 日本",
        "%s%n%x", "Robert'); DELETE FROM timing; --",
    };
    Store *st = open_fresh("names.db");
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        add_run(st, names[i], "00000000000000aa", 90 + (double)i, 30, RUN_FINISHED);
    RunRecord *v;
    int n;
    EdError err;
    assert_int_equal(store_leaderboard(st, &t_group, &v, &n, &err), 0);
    assert_int_equal(n, (int)(sizeof names / sizeof names[0]));
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        /* best first: the last name has the highest score */
        assert_string_equal(v[i].driver, names[sizeof names / sizeof names[0] - 1 - i]);
    }
    record_free_all(v, n);
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        StoreFilter f = {names[i], NULL, NULL, 0, 0, NULL};
        assert_int_equal(store_list_runs(st, &f, &v, &n, &err), 0);
        assert_int_equal(n, 1);
        assert_string_equal(v[0].driver, names[i]);
        record_free_all(v, n);
    }
    assert_int_equal(count(st, "SELECT count(*) FROM timing"), 3 * (long)(sizeof names / sizeof names[0]));
    /* control characters and broken UTF-8 are not names */
    assert_false(text_name_ok("tab\there"));
    assert_false(text_name_ok("\xc3"));
    assert_false(text_name_ok("\xc0\xaf"));
    assert_true(text_name_ok("Núñez"));
    store_close(st);
}

/* Issue 13, finding 6: one driver, one name.  The NFC form of C + U+0327 COMBINING
 * CEDILLA is U+00C7 (UnicodeData.txt: 00C7 = 0043 0327), UTF-8 C3 87. */
static void expect_norm(const char *in, const char *want)
{
    char out[STORE_DRIVER_MAX], why[128] = "";
    if (text_name_normalize(in, out, sizeof out, why, sizeof why) < 0)
        fail_msg("'%s' refused: %s", in, why);
    assert_string_equal(out, want);
}

static void expect_refused(const char *in, const char *why_contains)
{
    char out[STORE_DRIVER_MAX], why[128] = "";
    assert_int_equal(text_name_normalize(in, out, sizeof out, why, sizeof why), -1);
    print_message("# refused name: %s\n", why);
    if (!strstr(why, why_contains))
        fail_msg("expected '%s' in '%s'", why_contains, why);
    assert_false(text_name_ok(in) && strstr(why_contains, "U+"));
}

static void test_driver_names_have_one_form(void **state)
{
    (void)state;
    expect_norm("Ana", "Ana");
    expect_norm("Ana ", "Ana");
    expect_norm(" Ana", "Ana");
    expect_norm("  Ana  Lopez  ", "Ana Lopez");
    expect_norm("Ana\xc2\xa0Lopez", "Ana Lopez");        /* U+00A0 no-break space */
    expect_norm("Ana\xe3\x80\x80Lopez", "Ana Lopez");    /* U+3000 ideographic space */
    expect_norm("C\xcc\xa7" "elik", "\xc3\x87" "elik");   /* NFD -> NFC */
    expect_norm("\xc3\x87" "elik", "\xc3\x87" "elik");
    expect_norm("Núñez Ñandú", "Núñez Ñandú");
    expect_refused("An\xe2\x80\x8b" "a", "U+200B (zero-width space) at character 3");
    expect_refused("\xe2\x80\xae" "anA", "U+202E (right-to-left override");
    expect_refused("Ana\xe2\x81\xa6", "U+2066");
    expect_refused("Ana\xe2\x80\x8f", "U+200F");
    expect_refused("Ana\xd8\x9c", "U+061C");
    expect_refused("\xef\xbb\xbf" "Ana", "U+FEFF");
    expect_refused("Ana\xe2\x81\xa0", "U+2060");
    expect_refused("tab\there", "U+0009");
    expect_refused("\xc2\x85x", "U+0085");
    expect_refused("\xc0\xaf", "not well-formed");
    expect_refused("\xed\xa0\x80", "not well-formed");   /* a surrogate */
    expect_refused("   ", "empty");
    char longname[STORE_DRIVER_MAX + 8];
    memset(longname, 'a', sizeof longname - 1);
    longname[sizeof longname - 1] = '\0';
    expect_refused(longname, "longer than");
}

/* Names stored before they were normalised get their one form when the store is
 * opened (rekey_migrate_names): "Ana", "Ana " and " Ana" are then one driver on the
 * leaderboard; a name with a refused character is kept as it was. */
static void test_stored_names_are_normalised_on_open(void **state)
{
    (void)state;
    char path[512];
    Store *st = open_fresh_at("oldnames.db", path);
    add_run(st, "Ana", "00000000000000aa", 80, 33, RUN_FINISHED);
    add_run(st, "Bea", "00000000000000aa", 70, 33, RUN_FINISHED);
    add_run(st, "Bea", "00000000000000aa", 71, 33, RUN_FINISHED);
    add_run(st, "C\xcc\xa7" "elik", "00000000000000aa", 60, 33, RUN_FINISHED);
    add_run(st, "\xc3\x87" "elik", "00000000000000aa", 61, 33, RUN_FINISHED);
    add_run(st, "Zed", "00000000000000aa", 50, 33, RUN_FINISHED);
    /* as an older ecodrive stored them (it made no mark: every name normal) */
    assert_int_equal(count(st, "SELECT count(*) FROM " SCHEMA_MARKS_TABLE), 1);
    assert_int_equal(sqlite3_exec(store_db(st),
                                  "DROP TABLE " SCHEMA_MARKS_TABLE ";"
                                  "UPDATE runs SET driver=' Ana' WHERE score=80;"
                                  "UPDATE runs SET driver='Bea ' WHERE score=71;"
                                  "UPDATE runs SET driver='Z' || char(0x200b) || 'ed' WHERE score=50;",
                                  NULL, NULL, NULL),
                     SQLITE_OK);
    add_run(st, "Ana", "00000000000000aa", 79, 33, RUN_FINISHED);
    assert_int_equal(count(st, "SELECT count(DISTINCT driver) FROM runs"), 7);
    store_close(st);
    EdError err;
    assert_int_equal(pending_open_and_drain(&st, path, NULL, NULL, 0, &err), 0);
    assert_int_equal(count(st, "SELECT count(DISTINCT driver) FROM runs"), 4);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE driver='Ana'"), 2);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE driver='Bea'"), 2);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE driver=char(0xc7) || 'elik'"), 2);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE driver='Z' || char(0x200b) || 'ed'"), 1);
    assert_int_equal(count(st, "SELECT count(*) FROM runs"), 7);
    RunRecord *v;
    int n;
    assert_int_equal(store_leaderboard(st, &t_group, &v, &n, &err), 0);
    assert_int_equal(n, 4);
    record_free_all(v, n);
    /* marked once done, and the second opening finds nothing to do */
    assert_int_equal(count(st, "SELECT count(*) FROM " SCHEMA_MARKS_TABLE " WHERE name='" SCHEMA_MARK_NAMES "'"), 1);
    long renamed = -1;
    assert_int_equal(rekey_migrate_names(st, &renamed, &err), 0);
    assert_int_equal(renamed, 0);
    assert_sound(st);
    /* a copy is not marked: a name that lost its form in the original (a hand edit) comes
     * as it is, and the copy's first opening gives it its form */
    assert_int_equal(sqlite3_exec(store_db(st), "UPDATE runs SET driver='Bea ' WHERE score=71", NULL, NULL, NULL),
                     SQLITE_OK);
    char copy[512];
    db_path(copy, sizeof copy, "oldnames-copy.db");
    rm_db(copy);
    long copied = 0;
    assert_int_equal(backup_copy_to(st, copy, &copied, &err), 0);
    assert_int_equal(copied, 7);
    Store *cp;
    assert_int_equal(pending_open_and_drain(&cp, copy, NULL, NULL, 0, &err), 0);
    assert_int_equal(count(cp, "SELECT count(*) FROM runs WHERE driver='Bea'"), 2);
    assert_int_equal(count(cp, "SELECT count(*) FROM " SCHEMA_MARKS_TABLE), 1);
    store_close(cp);
    store_close(st);
}

/* ---- leaderboard and history ---- */

static void test_leaderboard_is_best_per_driver_on_current_line(void **state)
{
    (void)state;
    Store *st = open_fresh("lb.db");
    add_run(st, "ana", "00000000000000aa", 80, 33, RUN_FINISHED);
    add_run(st, "ana", "00000000000000aa", 95, 31, RUN_FINISHED);
    add_run(st, "ana", "00000000000000aa", 95, 30, RUN_FINISHED); /* same score, less fuel: this one */
    add_run(st, "ana", "00000000000000aa", 120, 20, RUN_ABORTED);  /* aborted: never ranked */
    add_run(st, "bea", "00000000000000aa", 99, 32, RUN_FINISHED);
    add_run(st, "bea", "00000000000000cc", 150, 20, RUN_FINISHED); /* the old line: not ranked */
    add_run(st, "cid", "00000000000000cc", 140, 20, RUN_FINISHED);
    RunRecord *v;
    int n;
    EdError err;
    assert_int_equal(store_leaderboard(st, &t_group, &v, &n, &err), 0);
    assert_int_equal(n, 2);
    assert_string_equal(v[0].driver, "bea");
    assert_float_equal(v[0].parts.score, 99, 1e-9);
    assert_string_equal(v[1].driver, "ana");
    assert_float_equal(v[1].parts.score, 95, 1e-9);
    assert_float_equal(v[1].fuel_l, 30, 1e-9);
    record_free_all(v, n);

    /* the query searches the index, never scans the table */
    sqlite3_stmt *s;
    const char *sql =
        "EXPLAIN QUERY PLAN SELECT rowid FROM runs INDEXED BY runs_rank WHERE line_hash=?1 AND stock_hash=?2"
        " AND options_hash=?4 AND policy_hash=?5 AND status='finished' AND driver=?3 ORDER BY score DESC, fuel_l ASC"
        " LIMIT 1";
    assert_int_equal(sqlite3_prepare_v2(store_db(st), sql, -1, &s, NULL), SQLITE_OK);
    int rows = 0;
    while (sqlite3_step(s) == SQLITE_ROW) {
        const char *d = (const char *)sqlite3_column_text(s, 3);
        assert_non_null(strstr(d, "USING"));
        assert_null(strstr(d, "TEMP B-TREE"));
        rows++;
    }
    assert_true(rows > 0);
    sqlite3_finalize(s);

    /* history: in the order driven */
    StoreFilter f = {"ana", NULL, NULL, 0, 0, NULL};
    assert_int_equal(store_list_runs(st, &f, &v, &n, &err), 0);
    assert_int_equal(n, 4);
    assert_float_equal(v[0].parts.score, 80, 1e-9);
    assert_float_equal(v[3].parts.score, 120, 1e-9);
    for (int i = 1; i < n; i++)
        assert_true(strcmp(v[i - 1].date, v[i].date) <= 0);
    record_free_all(v, n);
    store_close(st);
}

/* ---- import ---- */

static void test_import_twice_adds_nothing_the_second_time(void **state)
{
    (void)state;
    Store *laptop = open_fresh("laptop.db");
    for (int i = 0; i < 5; i++)
        add_run(laptop, "O'Brien; DROP TABLE runs;--", "00000000000000aa", 90 + i, 30, RUN_FINISHED);
    add_run(laptop, "Núñez Ñandú", "00000000000000aa", 91, 29, RUN_ABORTED);
    store_close(laptop);
    Store *trainer = open_fresh("trainer.db");
    add_run(trainer, "ana", "00000000000000aa", 80, 33, RUN_FINISHED);
    char path[512];
    db_path(path, sizeof path, "laptop.db");
    long added, skipped;
    EdError err;
    if (import_store(trainer, path, &added, &skipped, &err) < 0)
        fail_msg("import: %s", err.msg);
    assert_int_equal(added, 6);
    assert_int_equal(skipped, 0);
    long r1, t1, e1;
    assert_int_equal(store_counts(trainer, &r1, &t1, &e1, &err), 0);
    assert_int_equal(r1, 7);
    assert_int_equal(t1, 7 * 3);
    assert_int_equal(e1, 7 * 2);
    assert_int_equal(import_store(trainer, path, &added, &skipped, &err), 0);
    assert_int_equal(added, 0);
    assert_int_equal(skipped, 6);
    long r2, t2, e2;
    assert_int_equal(store_counts(trainer, &r2, &t2, &e2, &err), 0);
    assert_int_equal(r2, r1);
    assert_int_equal(t2, t1);
    assert_int_equal(e2, e1);
    assert_int_equal(count(trainer, "SELECT count(*) FROM runs WHERE driver = 'O''Brien; DROP TABLE runs;--'"
                                    " AND trace IS NOT NULL"),
                     5);
    assert_sound(trainer);
    store_close(trainer);
}

static void content_hash(Store *st, char out[17])
{
    EdError err;
    if (store_content_hash(st, out, &err) < 0)
        fail_msg("content hash: %s", err.msg);
}

/* The trainer's store of the hostile-import tests: three runs of its own. */
static Store *trainer_with_runs(const char *name)
{
    Store *t = open_fresh(name);
    add_run(t, "ana", "00000000000000aa", 80, 33, RUN_FINISHED);
    add_run(t, "bea", "00000000000000aa", 95, 31, RUN_FINISHED);
    add_run(t, "Núñez Ñandú", "00000000000000aa", 60, 35, RUN_ABORTED);
    return t;
}

/* The two stores every refusal starts from, made once and copied (~40 cases; made anew, their
 * schemas and runs were half the test's time under valgrind): 1, a trainer's store with runs
 * (trainer_with_runs); 0, a laptop's good store of two runs that a case damages. */
static const char *template_store(int trainer)
{
    static char paths[2][512];
    char *p = paths[trainer != 0];
    if (!p[0]) {
        Store *st;
        if (trainer) {
            st = trainer_with_runs("template-trainer.db");
            db_path(p, 512, "template-trainer.db");
        } else {
            st = open_fresh_at("template-laptop.db", p);
            add_run(st, "eve", "00000000000000aa", 90, 30, RUN_FINISHED);
            add_run(st, "eve", "00000000000000aa", 91, 30, RUN_FINISHED);
        }
        store_close(st); /* checkpointed: the whole store in its one file */
    }
    return p;
}

/* A fresh copy at `to` (its -wal and -shm gone) of the closed store `from`. */
static void copy_store(const char *from, const char *to)
{
    rm_db(to);
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    assert_non_null(a);
    assert_non_null(b);
    char buf[8192];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, a)) > 0)
        assert_int_equal(fwrite(buf, 1, n, b), n);
    fclose(a);
    assert_int_equal(fclose(b), 0);
}

/* Import the file at path into a trainer store with runs: refused, the error
 * says why_contains, and the trainer's content hash is the same after. */
static void refuse_file(const char *label, const char *path, const char *why_contains)
{
    char tpath[512];
    db_path(tpath, sizeof tpath, "trainer2.db");
    copy_store(template_store(1), tpath);
    Store *trainer;
    EdError oerr;
    if (pending_open_and_drain(&trainer, tpath, &last_drained, NULL, 0, &oerr) < 0)
        fail_msg("%s: %s", oerr.file, oerr.msg);
    char before[17], after[17];
    content_hash(trainer, before);
    long added = -1, skipped = -1;
    EdError err;
    assert_int_equal(import_store(trainer, path, &added, &skipped, &err), -1);
    content_hash(trainer, after);
    print_message("# hostile %s: before %s after %s: %s\n", label, before, after, err.msg);
    if (!strstr(err.msg, why_contains))
        fail_msg("%s: expected the error to say '%s', got '%s'", label, why_contains, err.msg);
    assert_string_equal(before, after);
    assert_int_equal(count(trainer, "SELECT count(*) FROM runs"), 3);
    assert_int_equal(count(trainer, "SELECT count(*) FROM events"), 3 * 2);
    assert_sound(trainer);
    store_close(trainer);
}

/* A good store of n runs (ne events each) at path, closed (checkpointed, no WAL). */
static void make_store(const char *name, int n, int ne)
{
    Store *st = open_fresh(name);
    for (int i = 0; i < n; i++) {
        RunRecord r;
        EdError err;
        make_run(&r, "eve", "00000000000000aa", 90 + i, 30, RUN_FINISHED, 3, ne);
        if (store_add_run(st, &r, &err) < 0)
            fail_msg("%s", err.msg);
        record_free(&r);
    }
    store_close(st);
}

/* Make a copy of a good store, damage it with sql, and check import refuses it,
 * imports nothing and leaves the trainer's store as it was. */
static void refuse_damaged(const char *sql, const char *why_contains)
{
    char path[512];
    db_path(path, sizeof path, "bad.db");
    copy_store(template_store(0), path);
    sqlite3 *bad;
    assert_int_equal(sqlite3_open(path, &bad), SQLITE_OK);
    /* foreign keys off: a damaged file need not respect them */
    assert_int_equal(sqlite3_exec(bad, "PRAGMA foreign_keys=OFF", NULL, NULL, NULL), SQLITE_OK);
    if (sqlite3_exec(bad, sql, NULL, NULL, NULL) != SQLITE_OK)
        fail_msg("damaging with '%s': %s", sql, sqlite3_errmsg(bad));
    assert_int_equal(sqlite3_close(bad), SQLITE_OK);
    refuse_file(sql, path, why_contains);
}

/* Values edited into a laptop's store with sqlite3, and what import says of each; real: tried on
 * a store of real runs too (with the checksum made again). */
static const struct {
    const char *set, *why;
    int         real;
} forged_values[] = {
    {"score = 1e999", "score = inf is not a finite number", 1},
    {"fuel_l = 1e999", "fuel_l = inf is not a finite number", 0},
    {"fuel_l = -5, fuel_l_per_km = -5 / distance_km", "fuel_l = -5 is outside", 1},
    {"fuel_l = 1e-6, fuel_l_per_km = 1e-6 / distance_km", "less than 0.01 l/km", 1},
    {"fuel_l = 10", "fuel_l_per_km = 1.5 is not fuel_l / distance_km = 0.5", 0},
    {"time_s = -100", "time_s = -100 is outside", 1},
    {"date = 'yesterday'", "date 'yesterday' is not an ISO-8601", 1},
    {"date = '2026-02-30T25:61:61.000Z'", "is not an ISO-8601", 1},
    {"date = '2023-02-29T10:00:00.000Z'", "is not an ISO-8601", 0},
    {"date = '2999-01-01T00:00:00.000Z'", "days in the future (the recording machine's clock was wrong)", 0},
    {"overspeed_events = 2.5", "overspeed_events = 2.5 is not a whole number", 0},
    {"late_penalty = -40", "late_penalty = -40 is outside", 0},
    {"ref_fuel_l = 0", "ref_fuel_l = 0 is outside", 0},
};

/* Issue 13: values edited into a laptop's store with sqlite3 — each refused naming
 * the run and the field, nothing imported, the trainer's store unchanged. */
static void test_import_refuses_forged_values(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof forged_values / sizeof forged_values[0]; i++) {
        char sql[200];
        snprintf(sql, sizeof sql, "UPDATE runs SET %s WHERE rowid = 2", forged_values[i].set);
        refuse_damaged(sql, forged_values[i].why);
    }
    refuse_damaged("UPDATE timing SET delay_s = 1e999 WHERE idx = 1 AND run_id = (SELECT id FROM runs WHERE rowid = 2)",
                   "timing point 1: delay_s = inf is not a finite number");
    refuse_damaged("UPDATE events SET km = -1e300 WHERE run_id = (SELECT id FROM runs WHERE rowid = 2)",
                   "event 1: km = -1e+300 is outside");
    /* a real leap day and a fractional second of any length are dates */
    assert_int_equal(import_date_ok("2024-02-29T23:59:60.5Z", time(NULL)), 1);
    assert_int_equal(import_date_ok("2024-02-29T23:59:59Z", time(NULL)), 1);
    assert_int_equal(import_date_ok("2024-02-29 23:59:59Z", time(NULL)), 0);
    assert_int_equal(import_date_ok("2024-13-01T00:00:00Z", time(NULL)), 0);
    assert_int_equal(import_date_ok("1900-02-29T00:00:00Z", time(NULL)), 0);
}

/* The same forgeries on a laptop's store of real runs (the flat-out driver over
 * test-stop, scored and recorded as `run --driver` does), each edited with SQL and
 * its checksum made again as a forger who knows how would: refused by the values. */
static void test_import_refuses_forged_values_of_real_runs(void **state)
{
    (void)state;
    char laptop[512], forged[512];
    Store *st = open_fresh_at("laptop-real.db", laptop);
    for (int i = 0; i < 2; i++) {
        TestRun w = {0};
        EdError err;
        assert_int_equal(drive_test_stop(&w), SIM_FINISHED);
        ScorePolicy pol;
        score_policy_default(&pol);
        RunRecord r;
        must(record_from_sim(&r, &w.sim, "Ana", MODE_DRIVER_MODEL, RUN_FINISHED, &w.t, &err), &err);
        must(score_record(st, &pol, &r, &w.line, &w.stock, &w.o, NULL, NULL, &err), &err); /* scored, recorded */
        record_free(&r);
        sim_free(&w.sim);
        line_free(&w.line);
    }
    store_close(st);
    for (size_t i = 0; i < sizeof forged_values / sizeof forged_values[0]; i++) {
        if (!forged_values[i].real)
            continue;
        db_path(forged, sizeof forged, "forged-real.db");
        rm_db(forged);
        char sql[1100];
        snprintf(sql, sizeof sql, "cp '%s' '%s'", laptop, forged);
        assert_int_equal(system(sql), 0);
        sqlite3 *db;
        assert_int_equal(sqlite3_open(forged, &db), SQLITE_OK);
        snprintf(sql, sizeof sql, "UPDATE runs SET %s WHERE rowid = 2", forged_values[i].set);
        assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
        sqlite3_stmt *q;
        assert_int_equal(sqlite3_prepare_v2(db, "SELECT id FROM runs WHERE rowid = 2", -1, &q, NULL), SQLITE_OK);
        assert_int_equal(sqlite3_step(q), SQLITE_ROW);
        char id[40], sum[17];
        snprintf(id, sizeof id, "%s", (const char *)sqlite3_column_text(q, 0));
        sqlite3_finalize(q);
        assert_int_equal(hash_run_checksum(db, id, sum), 0);
        snprintf(sql, sizeof sql, "UPDATE runs SET checksum = '%s' WHERE id = '%s'", sum, id);
        assert_int_equal(sqlite3_exec(db, sql, NULL, NULL, NULL), SQLITE_OK);
        assert_int_equal(sqlite3_close(db), SQLITE_OK);
        refuse_file(forged_values[i].set, forged, forged_values[i].why);
    }
}

static void test_import_refuses_unexpected_content(void **state)
{
    (void)state;
    refuse_damaged("PRAGMA user_version = 7", "schema version 7");
    refuse_damaged("CREATE TABLE extra(x)", "unexpected schema");
    refuse_damaged("CREATE VIEW v AS SELECT 1", "unexpected schema");
    refuse_damaged("CREATE TRIGGER t AFTER INSERT ON runs BEGIN DELETE FROM runs; END", "unexpected schema");
    refuse_damaged("ALTER TABLE runs ADD COLUMN evil TEXT", "unknown column");
    /* the second run is bad: the first must not be imported either */
    refuse_damaged("UPDATE runs SET driver = 'bell' || char(7) WHERE rowid = 2", "bad or unexpected value");
    /* issue 13: names that pose as another driver (zero-width, bidi) or are not in their one form */
    refuse_damaged("UPDATE runs SET driver = 'ev' || char(0x200b) || 'e' WHERE rowid = 2",
                   "driver: U+200B (zero-width space) at character 3");
    refuse_damaged("UPDATE runs SET driver = char(0x202e) || 'eve' WHERE rowid = 2",
                   "driver: U+202E (right-to-left override");
    refuse_damaged("UPDATE runs SET driver = 'eve' || char(0x2067) WHERE rowid = 2", "driver: U+2067");
    refuse_damaged("UPDATE runs SET driver = 'eve ' WHERE rowid = 2", "not in its normal form 'eve'");
    refuse_damaged("UPDATE runs SET driver = 'C' || char(0x327) || 'elik' WHERE rowid = 2", "not in its normal form");
    refuse_damaged("UPDATE runs SET line_id = 'demo' || char(0x200d) WHERE rowid = 2", "line_id: U+200D");
    refuse_damaged("UPDATE timing SET station = char(0x202d) || 'Cuenca'"
                   " WHERE run_id = (SELECT id FROM runs WHERE rowid = 2)",
                   "timing point 1: station: U+202D (left-to-right override, a bidi control)");
    refuse_damaged("UPDATE runs SET mode = 'hacked' WHERE rowid = 2", "bad or unexpected value");
    refuse_damaged("UPDATE runs SET fuel_l = 'lots' WHERE rowid = 2", "bad or unexpected value");
    refuse_damaged("UPDATE runs SET id = 'x' WHERE rowid = 2", "bad or unexpected value");
    refuse_damaged("DELETE FROM events WHERE seq = 1 AND run_id = (SELECT id FROM runs WHERE rowid = 2)", "events stored");
    /* not a database at all */
    char path[512];
    db_path(path, sizeof path, "junk.db");
    FILE *f = fopen(path, "w");
    fputs("this is not a database\n", f);
    fclose(f);
    refuse_file("junk file", path, "not a sound score store");
    db_path(path, sizeof path, "missing.db");
    refuse_file("missing file", path, "cannot open");
    assert_int_equal(access(path, F_OK), -1); /* read-only: never created */
}

/* Copy file from into to, keeping only the first keep bytes (-1: all). */
static void copy_file(const char *from, const char *to, long keep)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    assert_non_null(a);
    assert_non_null(b);
    char buf[8192];
    size_t n;
    long done = 0;
    while ((n = fread(buf, 1, sizeof buf, a)) > 0) {
        if (keep >= 0 && done + (long)n > keep)
            n = (size_t)(keep - done);
        fwrite(buf, 1, n, b);
        done += (long)n;
        if (keep >= 0 && done >= keep)
            break;
    }
    fclose(a);
    fclose(b);
}

static long file_size(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 ? (long)sb.st_size : -1;
}

static void test_import_refuses_huge_corrupt_and_conflicting_stores(void **state)
{
    (void)state;
    /* huge values: a 30 MB trace (whole 12-byte records) and a 1 MB driver name */
    refuse_damaged("UPDATE runs SET trace = zeroblob(30000000) WHERE rowid = 2", "a trace of 30000000 bytes");
    refuse_damaged("UPDATE runs SET driver = replace(hex(zeroblob(524288)), '0', 'x') WHERE rowid = 2",
                   "a driver name of more than 255 bytes");
    refuse_damaged("UPDATE runs SET line_id = replace(hex(zeroblob(4096)), '0', 'y') WHERE rowid = 2",
                   "line_id is 8192 bytes long");

    /* a real store, truncated in the middle */
    char good[512], path[512];
    make_store("good.db", 40, 60);
    db_path(good, sizeof good, "good.db");
    long size = file_size(good);
    assert_true(size >= 16 * 4096);
    db_path(path, sizeof path, "truncated.db");
    copy_file(good, path, size / 2);
    refuse_file("truncated store", path, "not a sound score store");

    /* bytes flipped inside a page: the b-tree page header of pages 3 … 5 */
    db_path(path, sizeof path, "flipped.db");
    copy_file(good, path, -1);
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    for (int page = 3; page <= 5; page++) {
        unsigned char b[8];
        fseek(f, (long)(page - 1) * 4096, SEEK_SET);
        assert_int_equal(fread(b, 1, sizeof b, f), sizeof b);
        for (size_t i = 0; i < sizeof b; i++)
            b[i] ^= 0x5a;
        fseek(f, (long)(page - 1) * 4096, SEEK_SET);
        fwrite(b, 1, sizeof b, f);
    }
    fclose(f);
    refuse_file("bytes flipped in pages 3-5", path, "not a sound score store");

    /* the same run ids as the trainer's, other content: never overwritten */
    Store *trainer = trainer_with_runs("trainer4.db");
    char tpath[512], opath[512], before[17], after[17];
    db_path(tpath, sizeof tpath, "trainer4.db");
    Store *other = open_fresh("other.db");
    long added, skipped;
    EdError err;
    assert_int_equal(import_store(other, tpath, &added, &skipped, &err), 0);
    assert_int_equal(added, 3);
    char id1[40], id2[40];
    sqlite3_stmt *q;
    assert_int_equal(sqlite3_prepare_v2(store_db(other), "SELECT id FROM runs ORDER BY id", -1, &q, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(q), SQLITE_ROW);
    snprintf(id1, sizeof id1, "%s", (const char *)sqlite3_column_text(q, 0));
    assert_int_equal(sqlite3_step(q), SQLITE_ROW);
    snprintf(id2, sizeof id2, "%s", (const char *)sqlite3_column_text(q, 0));
    sqlite3_finalize(q);
    char sql[400];
    /* one run with better fuel and score, another with a rewritten timing point */
    snprintf(sql, sizeof sql,
             "UPDATE runs SET fuel_l = 1, fuel_l_per_km = 0.05, score = 150 WHERE id = '%s';"
             "UPDATE timing SET delay_s = -1 WHERE run_id = '%s' AND idx = 2;",
             id1, id2);
    assert_int_equal(sqlite3_exec(store_db(other), sql, NULL, NULL, NULL), SQLITE_OK);
    add_run(other, "zoe", "00000000000000aa", 99, 30, RUN_FINISHED); /* a new run: not imported either */
    store_close(other);
    db_path(opath, sizeof opath, "other.db");
    content_hash(trainer, before);
    assert_int_equal(import_store(trainer, opath, &added, &skipped, &err), -1);
    content_hash(trainer, after);
    print_message("# hostile same run ids, other content: before %s after %s: %s\n", before, after, err.msg);
    assert_string_equal(before, after);
    assert_non_null(strstr(err.msg, "2 runs are already in this store with other content"));
    assert_non_null(strstr(err.msg, id1));
    assert_non_null(strstr(err.msg, id2));
    assert_int_equal(count(trainer, "SELECT count(*) FROM runs WHERE fuel_l = 1"), 0);
    assert_int_equal(count(trainer, "SELECT count(*) FROM runs"), 3);
    /* the same ids with the same content are still just skipped */
    Store *copy = open_fresh("copy.db");
    assert_int_equal(import_store(copy, tpath, &added, &skipped, &err), 0);
    store_close(copy);
    db_path(opath, sizeof opath, "copy.db");
    assert_int_equal(import_store(trainer, opath, &added, &skipped, &err), 0);
    assert_int_equal(added, 0);
    assert_int_equal(skipped, 3);
    content_hash(trainer, after);
    assert_string_equal(before, after);
    store_close(trainer);
}

/* The maps of path's file in this process (/proc/self/maps, by device and inode). */
static int file_map_count(const char *path)
{
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    FILE *f = fopen("/proc/self/maps", "r");
    assert_non_null(f);
    char line[1024];
    int n = 0;
    while (fgets(line, sizeof line, f)) {
        unsigned long a, b, off, ino;
        unsigned maj, min;
        char perm[8];
        if (sscanf(line, "%lx-%lx %7s %lx %x:%x %lu", &a, &b, perm, &off, &maj, &min, &ino) == 7
            && ino == (unsigned long)sb.st_ino && makedev(maj, min) == sb.st_dev)
            n++;
    }
    fclose(f);
    return n;
}

static long long trace_bytes(Store *st)
{
    long v = -1;
    assert_int_equal(db_count_of(store_dbh(st), "SELECT sum(length(trace)) + count(*) FROM runs", &v), 0);
    return v;
}

/* Read-only connections share one map of the file (scores/shared_map.c, issue 27: the report's
 * workers touched each page once in each map): two of them mapping the whole file make one map,
 * read what the writer reads, and the map goes with the last of them; a file grown since the
 * map was made is read whole (the pages beyond the map through read()). */
static void test_readers_share_one_map(void **state)
{
    (void)state;
    char path[512];
    Store *st = open_fresh_at("shmap.db", path);
    for (int i = 0; i < 40; i++)
        add_run(st, i % 2 ? "ana" : "bob", "00000000000000aa", 70 + i, 30, RUN_FINISHED);
    assert_int_equal(sqlite3_exec(store_db(st), "PRAGMA wal_checkpoint(TRUNCATE)", NULL, NULL, NULL), SQLITE_OK);
    long long want = trace_bytes(st);
    store_mmap(st, 0);
    int before = file_map_count(path);
    Store *ro[2];
    EdError err;
    for (int i = 0; i < 2; i++) {
        assert_int_equal(store_open_readonly(&ro[i], path, &err), 0);
        store_mmap(ro[i], STORE_MMAP_WHOLE);
        assert_true(trace_bytes(ro[i]) == want);
    }
    assert_int_equal(file_map_count(path), before + 1);
    /* the writer adds runs and writes them into the file: it grows past the map */
    for (int i = 0; i < 60; i++)
        add_run(st, "cid", "00000000000000aa", 50, 31, RUN_FINISHED);
    assert_int_equal(sqlite3_exec(store_db(st), "PRAGMA wal_checkpoint(TRUNCATE)", NULL, NULL, NULL), SQLITE_OK);
    long long grown = trace_bytes(st);
    assert_true(grown > want);
    Store *late;
    assert_int_equal(store_open_readonly(&late, path, &err), 0);
    store_mmap(late, STORE_MMAP_WHOLE);
    for (int i = 0; i < 2; i++)
        assert_true(trace_bytes(ro[i]) == grown);
    assert_true(trace_bytes(late) == grown);
    assert_int_equal(file_map_count(path), before + 1);
    store_close(late);
    store_close(ro[0]);
    assert_int_equal(file_map_count(path), before + 1);
    store_close(ro[1]);
    assert_int_equal(file_map_count(path), before);
    store_close(st);
}

/* The store's content hash in parts (issue 27; docs/store.md): part p holds the runs whose id
 * sorts from the hex digit p on and their rows; its digest is XXH3-64 of its canonical dump,
 * the same whatever the number of connections reading the parts; a run changed changes its
 * part's digest alone; rows with no run and ids out of the hex digits are still hashed; a
 * table that cannot be read fails (-1, named), no hang. */
static void digests_by(Store *st, const char *path, int n, uint64_t d[HASH_PARTS])
{
    Store *ro[3] = {NULL, NULL, NULL};
    Db *dbs[4] = {store_dbh(st)};
    EdError err;
    for (int i = 1; i < n; i++) {
        assert_int_equal(store_open_readonly(&ro[i - 1], path, &err), 0);
        dbs[i] = store_dbh(ro[i - 1]);
    }
    int which = -1;
    assert_int_equal(hash_parts(dbs, n, d, &which), 0);
    for (int i = 0; i < 3; i++)
        if (ro[i])
            store_close(ro[i]);
}

static void assert_parts_agree(Store *st, const char *path, uint64_t d[HASH_PARTS])
{
    digests_by(st, path, 1, d);
    for (int n = 2; n <= 4; n++) {
        uint64_t e[HASH_PARTS];
        digests_by(st, path, n, e);
        assert_memory_equal(d, e, sizeof e);
    }
}

static void test_content_hash_in_parts(void **state)
{
    (void)state;
    char path[512];
    Store *st = open_fresh_at("hparts.db", path);
    EdError err;
    /* by hand: an empty part is its three tables' names; the hash, XXH3-64 of the head line
     * and the sixteen digests as hex lines */
    static const char empty_dump[] = "table runs\ntable timing\ntable events\n";
    uint64_t d[HASH_PARTS], e[HASH_PARTS];
    assert_parts_agree(st, path, d);
    char text[1024];
    int n = snprintf(text, sizeof text, "ecodrive-store user_version=%d\n", SCHEMA_VERSION);
    for (int p = 0; p < HASH_PARTS; p++) {
        assert_true(d[p] == XXH3_64bits(empty_dump, strlen(empty_dump)));
        n += snprintf(text + n, sizeof text - (size_t)n, "%016llx\n", (unsigned long long)d[p]);
    }
    char want[17], got[17];
    snprintf(want, sizeof want, "%016llx", (unsigned long long)XXH3_64bits(text, (size_t)n));
    assert_int_equal(store_content_hash(st, got, &err), 0);
    assert_string_equal(got, want);

    /* runs in parts 0, 9, 10 and 15, with texts, blobs, NULLs and negative numbers */
    static const char first[] = "09af";
    RunRecord r[4];
    for (int i = 0; i < 4; i++) {
        make_run(&r[i], i == 1 ? "b\xc3\xa9" "a" : "ana", "00000000000000aa", 80 - i, 33, RUN_FINISHED, 3 - i, 2);
        r[i].id[0] = first[i];
        assert_int_equal(store_add_run(st, &r[i], &err), 0);
    }
    assert_parts_agree(st, path, d);
    for (int p = 0; p < HASH_PARTS; p++)
        assert_int_equal(d[p] == XXH3_64bits(empty_dump, strlen(empty_dump)), !(p == 0 || p == 9 || p == 10 || p == 15));
    char h0[17], h1[17];
    assert_int_equal(store_content_hash(st, h0, &err), 0);
    assert_string_not_equal(h0, got);
    text[n - HASH_PARTS * 17] = '\0'; /* the head line alone */
    snprintf(want, sizeof want, "%016llx", (unsigned long long)hash_parts_fold(text, d));
    assert_string_equal(h0, want);

    /* one value of the run in part 9 changed: its digest alone */
    char sql[256];
    snprintf(sql, sizeof sql, "UPDATE runs SET delay_s = -7, cost = NULL WHERE id = '%s'", r[1].id);
    assert_int_equal(sqlite3_exec(store_db(st), sql, NULL, NULL, NULL), SQLITE_OK);
    assert_parts_agree(st, path, e);
    for (int p = 0; p < HASH_PARTS; p++)
        assert_int_equal(d[p] != e[p], p == 9);
    assert_int_equal(store_content_hash(st, h1, &err), 0);
    assert_string_not_equal(h0, h1);

    /* a timing row of no run, and a run whose id is no hex digit, are hashed too (check names them) */
    assert_int_equal(sqlite3_exec(store_db(st), "PRAGMA foreign_keys=OFF; INSERT INTO timing SELECT 'zz', idx, station,"
                                  " km, stop, scheduled_s, actual_s, delay_s, stopped, stop_error_m FROM timing LIMIT 1",
                                  NULL, NULL, NULL), SQLITE_OK);
    digests_by(st, path, 2, d);
    for (int p = 0; p < HASH_PARTS; p++)
        assert_int_equal(d[p] != e[p], p == 15);
    snprintf(sql, sizeof sql, "DELETE FROM events WHERE run_id = '%s'; DELETE FROM timing WHERE run_id = '%s';"
             " UPDATE runs SET id = ':' WHERE id = '%s'", r[0].id, r[0].id, r[0].id);
    assert_int_equal(sqlite3_exec(store_db(st), sql, NULL, NULL, NULL), SQLITE_OK);
    digests_by(st, path, 3, e);
    assert_true(e[0] != d[0] && e[9] != d[9]); /* gone from part 0; ':' sorts after '9' */

    /* the hash's twins begin in one snapshot when the data version, read before and after on
     * the store's connection, is unchanged: it changes when another connection commits, a
     * connection read-only here included, and not otherwise */
    Store *ro;
    assert_int_equal(store_open_readonly(&ro, path, &err), 0);
    long v0, v1, v2;
    assert_int_equal(db_count_of(store_dbh(ro), "PRAGMA data_version", &v0), 0);
    assert_int_equal(db_count_of(store_dbh(ro), "PRAGMA data_version", &v1), 0);
    assert_true(v0 == v1);
    assert_int_equal(sqlite3_exec(store_db(st), "UPDATE runs SET cost = 1 WHERE cost IS NULL", NULL, NULL, NULL),
                     SQLITE_OK);
    assert_int_equal(db_count_of(store_dbh(ro), "PRAGMA data_version", &v2), 0);
    assert_true(v2 != v1);
    /* the hash of a store read-only here is the writer's */
    assert_int_equal(store_content_hash(st, h0, &err), 0);
    assert_int_equal(store_content_hash(ro, h1, &err), 0);
    assert_string_equal(h0, h1);
    store_close(ro);

    /* a table gone: an error, on either path, and every thread ends */
    assert_int_equal(sqlite3_exec(store_db(st), "DROP TABLE advice", NULL, NULL, NULL), SQLITE_OK);
    Db *one[1] = {store_dbh(st)};
    int which = -1;
    assert_int_equal(hash_parts(one, 1, d, &which), -1);
    assert_int_equal(which, 0);
    assert_int_equal(store_content_hash(st, h0, &err), -1);
    assert_non_null(strstr(err.msg, "hashing the store"));
    for (int i = 0; i < 4; i++)
        record_free(&r[i]);
    store_close(st);
}

/* The report's walk in two threads (a worker per driver, each on its own connection; issue 27)
 * gives what the walk on the store's connection gives: the same calls in the same order with
 * the same runs and sections, the same statistics per driver and over all (sums added in the
 * listing's order), on a store of 6 drivers with runs in and out of the group, one driver
 * without runs in it, finished and not. */
static void walk_driver_start(void *ctx, FILE *fp, const char *driver, int d)
{
    (void)ctx;
    fprintf(fp, "driver %s %d\n", driver, d);
}

static void walk_run(void *ctx, FILE *fp, const RunRecord *r, int k, int in_group, const RunSection *sec, int ns)
{
    (void)ctx;
    fprintf(fp, " %d %s %s %d %.17g %d:", k, r->id, r->date, in_group, r->parts.score, ns);
    for (int i = 0; i < ns; i++)
        fprintf(fp, " %s %.17g %.17g %.17g", sec[i].station, sec[i].km_to, sec[i].time_s, sec[i].delay_s);
    fputc('\n', fp);
}

static void walk_driver_end(void *ctx, FILE *fp, const DeskStats *drv)
{
    (void)ctx;
    ReportTrend tr;
    desk_stats_trend(drv, &tr);
    fprintf(fp, "stats %d %d %d %.17g %.17g %.17g %.17g %d\n", drv->runs, drv->finished, drv->others, drv->best,
            drv->sum, drv->bonus, drv->penalty, (int)tr.status);
}

/* The walk with threads (1: none) as text, its totals after. */
static char *walk_text(Store *st, int threads, int *workers)
{
    StoreFilter f = {NULL, "00000000000000aa", "00000000000000bb", 1, 0, NULL};
    StoreDates d = {NULL, NULL};
    ReportWalk *rw;
    EdError err;
    assert_int_equal(report_walk_open(st, &f, &d, threads, &rw, &err), 0);
    *workers = report_walk_workers(rw);
    char *text = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&text, &len);
    assert_non_null(out);
    fprintf(out, "runs %d\n", report_walk_count(rw));
    ReportFormat fmt = {NULL, walk_driver_start, walk_run, walk_driver_end};
    ReportTotals tot;
    assert_int_equal(report_walk_run(rw, NULL, &t_group, &fmt, out, &tot, &err), 0);
    fprintf(out, "all %d %d %d %.17g %.17g %.17g %.17g drivers %d trends %d", tot.all.runs, tot.all.finished,
            tot.all.others, tot.all.best, tot.all.sum, tot.all.bonus, tot.all.penalty, tot.drivers, tot.ntrends);
    for (int i = 0; i < tot.ntrends; i++)
        fprintf(out, " %d %.17g", (int)tot.trends[i].status, tot.trends[i].points_per_week);
    fputc('\n', out);
    fclose(out);
    free(tot.trends);
    desk_stats_free(&tot.all);
    report_walk_close(rw);
    return text;
}

static void test_report_walk_in_threads_is_the_walk(void **state)
{
    (void)state;
    Store *st = open_fresh("walk.db");
    EdError err;
    static const char *const drivers[] = {"ana", "bea", "cid", "dan", "eva", "zed"};
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 2 + 3 * i % 5; j++) {
            RunRecord r;
            make_run(&r, drivers[i], "00000000000000aa", 60 + 7.25 * j - 3.5 * i + 0.1 * (i * j % 3),
                     30 - j * 0.37, j % 4 == 3 ? RUN_ABORTED : RUN_FINISHED, 1 + j % 3, j % 2);
            snprintf(r.date, sizeof r.date, "2024-02-%02dT08:%02d:00.000Z", 1 + 2 * (j & 7), i & 31);
            if (i == 5 || j == 2) { /* another policy: shown, not counted */
                ed_strlcpy(r.parts.policy_hash, "00000000000000dd", sizeof r.parts.policy_hash);
            }
            assert_int_equal(store_add_run(st, &r, &err), 0);
            record_free(&r);
        }
    add_run(st, "ana", "00000000000000ee", 99, 20, RUN_FINISHED); /* another line: not listed */
    int w1, w2, w0;
    char *one = walk_text(st, 1, &w1), *two = walk_text(st, 2, &w2), *dflt = walk_text(st, 0, &w0);
    assert_int_equal(w1, 0);
    assert_int_equal(w2, 2);
    assert_string_equal(one, two);
    assert_string_equal(one, dflt);
    assert_non_null(strstr(one, "driver zed 5\n"));
    assert_non_null(strstr(one, "runs 22\n"));
    free(one);
    free(two);
    free(dflt);
    store_close(st);
}

/* The report's walk hands its formats each run with only the events its sections count
 * (REPORT_SECTION_EVENTS: the others are not read, issue 27), and the sections are those of
 * the whole record: the same overspeed, braking and late counts and overspeed km·km/h, on the
 * one-connection walk and on the two threads' (a run's timing points, stops and departures
 * among its events, in and out of order of kind). */
static void ev_counts(FILE *fp, const char *id, const RunSection *sec, int ns)
{
    fprintf(fp, "%.8s", id);
    for (int i = 0; i < ns; i++)
        fprintf(fp, " %d/%d/%d/%.17g", sec[i].overspeed, sec[i].decel, sec[i].late, sec[i].overspeed_kmh_km);
    fputc('\n', fp);
}

static void ev_start(void *ctx, FILE *fp, const char *driver, int d)
{
    (void)ctx, (void)fp, (void)driver, (void)d;
}

/* (in a worker thread: what it sees goes to its buffer, fp) */
static void ev_run(void *ctx, FILE *fp, const RunRecord *r, int k, int in_group, const RunSection *sec, int ns)
{
    (void)ctx, (void)k, (void)in_group;
    for (int i = 0; i < r->nevents; i++)
        if (!(REPORT_SECTION_EVENTS & (1u << r->events[i].kind)))
            fprintf(fp, "event of kind %s given\n", sim_event_name(r->events[i].kind));
    ev_counts(fp, r->id, sec, ns);
}

static void ev_end(void *ctx, FILE *fp, const DeskStats *drv)
{
    (void)ctx, (void)fp, (void)drv;
}

static void test_report_walk_reads_the_events_its_sections_count(void **state)
{
    (void)state;
    Store *st = open_fresh("walkev.db");
    EdError err;
    static const char *const drivers[] = {"ana", "bea", "cid"};
    static const SimEventKind kinds[] = {EV_TIMING, EV_OVERSPEED, EV_STOP, EV_DECEL, EV_DEPART, EV_LATE,
                                         EV_OVERSPEED, EV_MISSED_STOP, EV_DECEL, EV_STALL};
    const int nk = (int)(sizeof kinds / sizeof kinds[0]);
    char *want = NULL;
    size_t wlen = 0;
    FILE *wf = open_memstream(&want, &wlen);
    assert_non_null(wf);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 2; j++) {
            RunRecord r;
            make_run(&r, drivers[i], "00000000000000aa", 70 + i + 0.5 * j, 30, RUN_FINISHED, 3, nk);
            snprintf(r.date, sizeof r.date, "2024-03-%02dT08:00:00.000Z", 1 + (j & 7));
            for (int e = 0; e < nk; e++) /* across the three sections (km 5, 10, 15), by driver and run */
                r.events[e] = (RunEvent){kinds[(e + i + 2 * j) % nk], -1, 1.5 * e + 0.25 * i, 30.0 * e, 80 + e,
                                         e % 3 ? 2.5 + 0.125 * e : NAN};
            RunSection *sec;
            int ns = report_run_sections(&r, NULL, &sec, NULL);
            assert_int_equal(ns, 3);
            ev_counts(wf, r.id, sec, ns); /* over the whole record, in the listing's order */
            free(sec);
            assert_int_equal(store_add_run(st, &r, &err), 0);
            record_free(&r);
        }
    fclose(wf);
    StoreFilter f = {NULL, "00000000000000aa", "00000000000000bb", 1, 0, NULL};
    StoreDates d = {NULL, NULL};
    for (int threads = 1; threads <= 2; threads++) {
        ReportWalk *rw;
        assert_int_equal(report_walk_open(st, &f, &d, threads, &rw, &err), 0);
        assert_int_equal(report_walk_workers(rw), threads == 2 ? 2 : 0);
        char *got = NULL;
        size_t glen = 0;
        FILE *out = open_memstream(&got, &glen);
        assert_non_null(out);
        ReportFormat fmt = {NULL, ev_start, ev_run, ev_end};
        ReportTotals tot;
        assert_int_equal(report_walk_run(rw, NULL, &t_group, &fmt, out, &tot, &err), 0);
        fclose(out);
        free(tot.trends);
        desk_stats_free(&tot.all);
        report_walk_close(rw);
        assert_string_equal(got, want);
        free(got);
    }
    free(want);
    store_close(st);
}

/* The content hash sees every value and nothing else: the same runs written in
 * another order give the same hash, one changed value another. */
static void test_content_hash_is_canonical(void **state)
{
    (void)state;
    RunRecord r[3];
    make_run(&r[0], "ana", "00000000000000aa", 80, 33, RUN_FINISHED, 3, 2);
    make_run(&r[1], "bea", "00000000000000aa", 81, 32, RUN_ABORTED, 2, 5);
    make_run(&r[2], "cid", "00000000000000aa", 82, 31, RUN_STALLED, 1, 0);
    Store *a = open_fresh("ha.db"), *b = open_fresh("hb.db");
    EdError err;
    char ha[17], hb[17], h0[17];
    content_hash(a, h0);
    for (int i = 0; i < 3; i++)
        assert_int_equal(store_add_run(a, &r[i], &err), 0);
    for (int i = 2; i >= 0; i--)
        assert_int_equal(store_add_run(b, &r[i], &err), 0);
    content_hash(a, ha);
    content_hash(b, hb);
    assert_string_equal(ha, hb);
    assert_string_not_equal(ha, h0);
    assert_int_equal(sqlite3_exec(store_db(b), "UPDATE events SET value = value + 1e-12 WHERE seq = 4", NULL, NULL,
                                  NULL),
                     SQLITE_OK);
    content_hash(b, hb);
    assert_string_not_equal(ha, hb);
    for (int i = 0; i < 3; i++)
        record_free(&r[i]);
    store_close(a);
    store_close(b);
}

/* ---- faults while recording ---- */

/* A real run on the test-stop line, scored and recorded by keep_run (the path
 * of `ecodrive run --driver` and the cab) into *k (free with keep_run_free). */
static KeepOutcome record_real(const char *db, KeptRun *k)
{
    TestRun w = {0};
    EdError err;
    drive_test_stop(&w);
    KeepJob j = {.sim = &w.sim, .driver = "Núñez Ñandú", .mode = MODE_DRIVER_MODEL,
                 .status = record_status_from_sim(&w.sim), .trace = &w.t, .db_path = db};
    KeepOutcome rc = keep_run(&j, NULL, k, &err);
    if (rc < 0)
        fail_msg("keep_run: %s", err.msg);
    trace_codec_free(&w.t);
    sim_free(&w.sim);
    line_free(&w.line);
    return rc;
}

/* *.json files in dir (-1: no such directory). */
static int json_files(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += e->d_name[0] != '.' && strstr(e->d_name, ".json") != NULL;
    closedir(d);
    return n;
}

/* In a child with the file size limited to limit bytes (SIGXFSZ ignored, so a
 * write past it fails with EFBIG, as on a full disk): record a real run.  The
 * child exits with keep_run's result (2 only after checking the record it got). */
static int record_with_file_limit(const char *db, rlim_t limit)
{
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl = {limit, limit};
        if (setrlimit(RLIMIT_FSIZE, &rl) != 0)
            _exit(10);
        KeptRun k;
        KeepOutcome rc = record_real(db, &k);
        const RunRecord r = k.rec;
        fprintf(stderr, "# child (file size limit %lu B): keep_run %d; store: %s; pending: %s%s\n",
                (unsigned long)limit, rc, k.saved.store_error, k.saved.pending, k.saved.pending_error);
        if (rc == KEEP_LOST) {
            /* nothing could be written: the caller gets the whole record to show */
            char *json = pending_record_json(&r, db);
            if (!k.lost_json || strcmp(k.lost_json, json ? json : "") != 0)
                _exit(12);
            RunRecord back;
            EdError err;
            if (!json || pending_record_parse_json(json, strlen(json), &back, NULL, 0, &err) < 0
                || strcmp(back.id, r.id) != 0 || back.nevents != r.nevents || back.trace_len != r.trace_len)
                _exit(11);
            record_free(&back);
            free(json);
        }
        keep_run_free(&k);
        _exit(rc);
    }
    int status;
    waitpid(pid, &status, 0);
    assert_true(WIFEXITED(status));
    return WEXITSTATUS(status);
}

static void test_disk_full_while_recording_keeps_the_run_pending(void **state)
{
    (void)state;
    char path[512], pend[600], wal[600];
    db_path(path, sizeof path, "full.db");
    snprintf(pend, sizeof pend, "%s.pending", path);
    snprintf(wal, sizeof wal, "%s-wal", path);
    /* the trainer's store stays open here, so its WAL (and -shm) stay: the
     * child's commit has to append past the limit */
    Store *st = open_fresh("full.db");
    for (int i = 0; i < 12; i++)
        add_run(st, "ana", "00000000000000aa", 80 + i, 33, RUN_FINISHED);
    long walsize = file_size(wal);
    assert_true(walsize > 40 * 1024);
    char before[17], after[17];
    content_hash(st, before);
    long runs0 = count(st, "SELECT count(*) FROM runs");

    /* disk full at commit: the run is kept pending, the store untouched */
    int rc = record_with_file_limit(path, 32 * 1024);
    content_hash(st, after);
    print_message("# fault disk full (32 KiB limit, WAL %ld B): keep_run %d, store before %s after %s, %d pending\n",
                  walsize, rc, before, after, json_files(pend));
    assert_int_equal(rc, 1);
    assert_string_equal(before, after);
    assert_int_equal(json_files(pend), 1);
    assert_sound(st);

    /* nothing writable at all (512 B): the record comes back to the caller */
    rc = record_with_file_limit(path, 512);
    content_hash(st, after);
    print_message("# fault nothing writable (512 B limit): keep_run %d, store before %s after %s, %d pending\n", rc,
                  before, after, json_files(pend));
    assert_int_equal(rc, 2);
    assert_string_equal(before, after);
    assert_int_equal(json_files(pend), 1);
    store_close(st);

    /* next time, normally: the pending run goes in, then the new one */
    KeptRun k;
    assert_int_equal(record_real(path, &k), KEEP_STORED);
    assert_int_equal(k.saved.drained, 1);
    assert_non_null(strstr(k.saved.notice, "recorded 1 pending run"));
    keep_run_free(&k);
    assert_int_equal(json_files(pend), 0);
    EdError err;
    assert_int_equal(pending_open_and_drain(&st, path, &last_drained, NULL, 0, &err), 0);
    assert_int_equal(last_drained, 0);
    assert_int_equal(count(st, "SELECT count(*) FROM runs"), runs0 + 2);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE driver = 'Núñez Ñandú'"), 2);
    assert_int_equal(check_store(st, &err), 0);
    store_close(st);
}

static void test_read_only_or_missing_store_keeps_the_run_pending(void **state)
{
    (void)state;
    char dir[512], path[600], xdgp[600], other[512];
    db_path(dir, sizeof dir, "not-yet");
    snprintf(path, sizeof path, "%s/scores.db", dir);
    snprintf(xdgp, sizeof xdgp, "%s/xdg/ecodrive/pending", scratch_dir);
    /* the store's directory does not exist: neither does <db>.pending's, so the
     * run waits in $XDG_DATA_HOME/ecodrive/pending */
    KeptRun k;
    assert_int_equal(record_real(path, &k), KEEP_PENDING);
    print_message("# fault missing directory: kept in %s (%s)\n", k.saved.pending, k.saved.store_error);
    assert_non_null(strstr(k.saved.pending, xdgp));
    assert_non_null(strstr(k.saved.pending, k.rec.id));
    char id[40];
    snprintf(id, sizeof id, "%s", k.rec.id);
    keep_run_free(&k);
    /* another store does not take it */
    Store *st = open_fresh("unrelated.db");
    assert_int_equal(last_drained, 0);
    store_close(st);
    db_path(other, sizeof other, "unrelated.db");
    assert_int_equal(json_files(xdgp), 1);
    /* the directory appears: the next opening records it */
    assert_int_equal(mkdir(dir, 0755), 0);
    EdError err;
    assert_int_equal(pending_open_and_drain(&st, path, &last_drained, NULL, 0, &err), 0);
    assert_int_equal(last_drained, 1);
    assert_int_equal(store_has_run(st, id), 1);
    assert_int_equal(check_store(st, &err), 0);
    store_close(st);
    assert_int_equal(json_files(xdgp), 0);

    /* a read-only file system (/proc: even root cannot write there), and the
     * fallback there too: nothing can be written, the caller gets the record */
    char *old = getenv("XDG_DATA_HOME") ? strdup(getenv("XDG_DATA_HOME")) : NULL;
    setenv("XDG_DATA_HOME", "/proc/ecodrive-test", 1);
    KeepOutcome rc = record_real("/proc/ecodrive-test/scores.db", &k);
    print_message("# fault read-only fs: keep_run %d (%s; %s)\n", rc, k.saved.store_error, k.saved.pending_error);
    assert_int_equal(rc, KEEP_LOST);
    assert_true(k.rec.id[0] && k.rec.ntiming > 0);
    assert_non_null(k.lost_json);
    keep_run_free(&k);
    if (old) {
        setenv("XDG_DATA_HOME", old, 1);
        free(old);
    }
}

/* What a cab's advisory showed (schema v5, issue 29) goes with its run: stored and read back,
 * in its checksum (a changed byte of it is a changed run), in a pending file, through import,
 * and gone with the run; a run without it hashes as before v5 (no advice row). */
static void test_advice_goes_with_its_run(void **state)
{
    (void)state;
    RunRecord r, plain;
    make_run(&r, "ana", "00000000000000aa", 80, 31, RUN_FINISHED, 3, 2);
    make_run(&plain, "bea", "00000000000000aa", 70, 32, RUN_FINISHED, 3, 2);
    RunAdvice a = {0};
    for (int i = 0; i < 40; i++)
        trace_codec_advice_note(&a, 0.05 * i, 0.1, i < 30 ? 1 : 2, i < 30 ? 80.0 + i : NAN, i < 20 ? 6 : -1.5);
    double km, t, n;
    int kind;
    /* one a 100 m step, and one where the advice changes: 20 + 1 (at 1.0 km) … */
    assert_int_equal(trace_codec_advice_get(a.buf, a.len, 0, &km, &t, &n, &kind), 0);
    assert_true(km == 0 && t == 80 && n == 6 && kind == 1);
    size_t nrec = a.len / STORE_ADVICE_REC;
    assert_true(nrec >= 20 && nrec <= 23);
    assert_int_equal(trace_codec_advice_get(a.buf, a.len, nrec - 1, &km, &t, &n, &kind), 0);
    assert_true(isnan(t) && n == -1.5 && kind == 2);
    r.advice = malloc(a.len);
    memcpy(r.advice, a.buf, a.len);
    r.advice_len = a.len;
    char path[512];
    EdError err;
    Store *st = open_fresh_at("advice.db", path);
    assert_int_equal(store_add_run(st, &r, &err), 0);
    assert_int_equal(store_add_run(st, &plain, &err), 0);
    RunRecord back;
    assert_int_equal(store_get_run(st, r.id, &back, &err), 1);
    assert_true(back.advice_len == a.len && memcmp(back.advice, a.buf, a.len) == 0);
    record_free(&back);
    assert_int_equal(store_get_run(st, plain.id, &back, &err), 1);
    assert_true(back.advice == NULL && back.advice_len == 0);
    record_free(&back);
    assert_int_equal(check_store(st, &err), 0);
    /* the pending file keeps it */
    char *json = pending_record_json(&r, path);
    assert_non_null(json);
    assert_non_null(strstr(json, "\"advice_format\":\"" STORE_ADVICE_FORMAT "\""));
    char db[512];
    assert_int_equal(pending_record_parse_json(json, strlen(json), &back, db, sizeof db, &err), 0);
    assert_true(back.advice_len == a.len && memcmp(back.advice, a.buf, a.len) == 0);
    record_free(&back);
    free(json);
    /* import carries it, the same content */
    Store *other = open_fresh("advice-other.db");
    long added, skipped;
    store_close(st);
    assert_int_equal(import_store(other, path, &added, &skipped, &err), 0);
    assert_int_equal(added, 2);
    assert_int_equal(store_get_run(other, r.id, &back, &err), 1);
    assert_true(back.advice_len == a.len && memcmp(back.advice, a.buf, a.len) == 0);
    record_free(&back);
    store_close(other);
    /* a changed byte of it is a changed run */
    assert_int_equal(store_open(&st, path, &err), 0);
    assert_int_equal(sqlite3_exec(store_db(st), "UPDATE advice SET shown = zeroblob(length(shown))", NULL, NULL, NULL),
                     SQLITE_OK);
    assert_int_equal(check_store(st, &err), 1);
    assert_non_null(strstr(err.msg, r.id));
    /* deleted with its run */
    DeleteResult del;
    assert_int_equal(desk_delete_run(st, r.id, 0, &del, &err), 1);
    record_free(&del.run);
    sqlite3_stmt *q;
    assert_int_equal(sqlite3_prepare_v2(store_db(st), "SELECT count(*) FROM advice", -1, &q, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(q), SQLITE_ROW);
    assert_int_equal(sqlite3_column_int(q, 0), 0);
    sqlite3_finalize(q);
    store_close(st);
    trace_codec_advice_free(&a);
    record_free(&r);
    record_free(&plain);
}

/* A pending file holds the run exactly: stored from it or directly, same content. */
static void test_pending_json_round_trips_exactly(void **state)
{
    (void)state;
    RunRecord r;
    make_run(&r, "O'Brien \"Ñ\"", "00000000000000aa", 81.123456789012345, 33.000000000000004, RUN_ABORTED, 4, 7);
    r.delay_s = NAN;
    r.timing[1].reached = 0;
    r.timing[1].actual_s = r.timing[1].delay_s = r.timing[1].stop_error_m = NAN;
    r.events[2].station = 3;
    r.events[3].value2 = -0.0;
    char *json = pending_record_json(&r, "x.db");
    assert_non_null(json);
    RunRecord back;
    char db[512];
    EdError err;
    assert_int_equal(pending_record_parse_json(json, strlen(json), &back, db, sizeof db, &err), 0);
    char canon[512];
    assert_int_equal(pending_canonical_path("x.db", canon, sizeof canon), 0);
    assert_string_equal(db, canon);
    Store *a = open_fresh("rt-a.db"), *b = open_fresh("rt-b.db");
    assert_int_equal(store_add_run(a, &r, &err), 0);
    assert_int_equal(store_add_run(b, &back, &err), 0);
    char ha[17], hb[17];
    content_hash(a, ha);
    content_hash(b, hb);
    assert_string_equal(ha, hb);
    store_close(a);
    store_close(b);
    record_free(&back);
    /* damaged pending text is refused, not half-read */
    json[strlen(json) / 2] = '\0';
    assert_int_equal(pending_record_parse_json(json, strlen(json), &back, NULL, 0, &err), -1);
    assert_int_equal(pending_canonical_path("/a//b/./c/../d.db", canon, sizeof canon), 0);
    assert_string_equal(canon, "/a/b/d.db");
    free(json);
    record_free(&back);
    record_free(&r);
}


/* A pending run is untrusted input (issue 28): a copied pending file changed to driver
 * "Mallory", score 100 and 0.5 l (its checksum made anew, as a forger would) is checked as
 * `scores import` checks a foreign run and refused; moved to <db>.pending/refused/ with its
 * reason, said once (the next opening says nothing); a genuine one beside it is recorded. */
static void test_forged_pending_run_is_refused_once(void **state)
{
    (void)state;
    char path[600], pend[700], refused[720];
    db_path(path, sizeof path, "forged.db");
    snprintf(pend, sizeof pend, "%s.pending", path);
    snprintf(refused, sizeof refused, "%s/refused", pend);
    KeptRun kr;
    assert_int_equal(record_real(path, &kr), KEEP_STORED);
    RunRecord r = kr.rec; /* freed as r below */
    EdError err;
    char where[700];
    RunRecord f = r; /* shares r's arrays: only read */
    memcpy(f.id, "ffffffffffffffffffffffffffffffff", STORE_ID_LEN);
    snprintf(f.driver, sizeof f.driver, "Mallory");
    f.parts.score = 100;
    f.fuel_l = 0.5;
    assert_int_equal(pending_keep(&f, path, where, sizeof where, &err), 0);
    RunRecord g = r; /* a genuine run, pending: recorded */
    memcpy(g.id, "0000000000000000000000000000000a", STORE_ID_LEN);
    assert_int_equal(pending_keep(&g, path, where, sizeof where, &err), 0);
    assert_int_equal(json_files(pend), 2);
    Store *st;
    long drained = -1;
    char notice[2048];
    assert_int_equal(pending_open_and_drain(&st, path, &drained, notice, sizeof notice, &err), 0);
    print_message("# forged pending run: %s\n", notice);
    assert_int_equal(drained, 1);
    assert_int_equal(store_has_run(st, g.id), 1);
    assert_int_equal(store_has_run(st, f.id), 0);
    assert_non_null(strstr(notice, "ffffffffffffffffffffffffffffffff.json refused ("));
    assert_non_null(strstr(notice, "moved to"));
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE driver = 'Mallory'"), 0);
    store_close(st);
    assert_int_equal(json_files(pend), 0);
    assert_int_equal(json_files(refused), 2); /* the file and its .json.why */
    assert_int_equal(pending_open_and_drain(&st, path, &drained, notice, sizeof notice, &err), 0);
    assert_int_equal(drained, 0);
    assert_string_equal(notice, ""); /* said once */
    store_close(st);
    /* a pending file changed by hand (its checksum not made anew) is refused as well */
    assert_int_equal(pending_keep(&f, path, where, sizeof where, &err), 0);
    FILE *fp = fopen(where, "r+");
    assert_non_null(fp);
    fseek(fp, 40, SEEK_SET);
    fputc(' ', fp);
    fclose(fp);
    assert_int_equal(pending_open_and_drain(&st, path, &drained, notice, sizeof notice, &err), 0);
    assert_int_equal(drained, 0);
    assert_true(strstr(notice, "checksum") || strstr(notice, "not JSON"));
    store_close(st);
    assert_int_equal(json_files(pend), 0);
    record_free(&r);
}


static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* A stopped writer holding the write lock (here a connection inside BEGIN IMMEDIATE) cannot
 * stall the others (issue 28): the first run waits the whole STORE_LOCK_WAIT_MS and is kept
 * pending, the next ones wait only STORE_LOCK_AGAIN_MS (it used to be 10 s each); once the
 * lock is free a run gets it, the pending ones are recorded, and the wait is whole again. */
static void test_stopped_lock_holder_does_not_stall_writers(void **state)
{
    (void)state;
    char path[600];
    db_path(path, sizeof path, "locked.db");
    KeptRun kr;
    assert_int_equal(record_real(path, &kr), KEEP_STORED);
    keep_run_free(&kr);
    sqlite3 *holder;
    assert_int_equal(sqlite3_open(path, &holder), SQLITE_OK);
    assert_int_equal(sqlite3_exec(holder, "BEGIN IMMEDIATE", NULL, NULL, NULL), SQLITE_OK);
    assert_int_equal(store_lock_wait_ms(), STORE_LOCK_WAIT_MS);
    double t[4];
    for (int k = 0; k < 3; k++) {
        double t0 = mono_s();
        assert_int_equal(record_real(path, &kr), KEEP_PENDING); /* kept pending */
        t[k] = mono_s() - t0;
        keep_run_free(&kr);
        assert_int_equal(store_lock_wait_ms(), STORE_LOCK_AGAIN_MS);
    }
    print_message("# a stopped lock holder: runs kept pending after %.2f s, %.2f s, %.2f s\n", t[0], t[1], t[2]);
    sqlite3_exec(holder, "COMMIT", NULL, NULL, NULL);
    sqlite3_close(holder);
    double t0 = mono_s();
    assert_int_equal(record_real(path, &kr), KEEP_STORED);
    t[3] = mono_s() - t0;
    long drained = kr.saved.drained;
    keep_run_free(&kr);
    print_message("# the lock free again: stored in %.2f s, %ld pending runs recorded\n", t[3], drained);
    assert_int_equal(drained, 3);
    assert_int_equal(store_lock_wait_ms(), STORE_LOCK_WAIT_MS);
}

/* ---- migration ---- */

/* The schema of version 1, as released: kept here on its own so the test proves
 * a store written by that version opens and migrates. */
static const char schema_v1[] =
    "CREATE TABLE runs (id TEXT PRIMARY KEY, driver TEXT NOT NULL, line_id TEXT NOT NULL,"
    " line_hash TEXT NOT NULL, stock_id TEXT NOT NULL, date TEXT NOT NULL, mode TEXT NOT NULL,"
    " time_s REAL, fuel_l REAL, score REAL);"
    "CREATE TABLE timing (run_id TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,"
    " idx INTEGER NOT NULL, station TEXT NOT NULL, km REAL NOT NULL, delay_s REAL,"
    " PRIMARY KEY (run_id, idx)) WITHOUT ROWID;"
    "INSERT INTO runs VALUES ('0123456789abcdef0123456789abcdef', 'Núñez Ñandú', 'demo', '00000000000000aa',"
    " '592', '2023-05-01T08:00:00Z', 'cab', 1060.5, 33.25, 97.5);"
    "INSERT INTO timing VALUES ('0123456789abcdef0123456789abcdef', 1, 'Los Tejares', 6.5, 12.0),"
    " ('0123456789abcdef0123456789abcdef', 2, 'Peñarroble', 17.5, -3.0);"
    "PRAGMA user_version = 1;";

static void test_older_schema_is_migrated_keeping_every_run(void **state)
{
    (void)state;
    char path[512];
    db_path(path, sizeof path, "v1.db");
    rm_db(path);
    sqlite3 *db;
    assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
    assert_int_equal(sqlite3_exec(db, schema_v1, NULL, NULL, NULL), SQLITE_OK);
    sqlite3_close(db);

    Store *st;
    EdError err;
    if (store_open(&st, path, &err) < 0)
        fail_msg("%s", err.msg);
    int v;
    assert_int_equal(schema_version(store_db(st), path, &v, &err), 0);
    assert_int_equal(v, SCHEMA_VERSION);
    assert_int_equal(schema_check(store_db(st), path, &err), 0);
    RunRecord r;
    assert_int_equal(store_get_run(st, "0123456789abcdef0123456789abcdef", &r, &err), 1);
    assert_string_equal(r.driver, "Núñez Ñandú");
    assert_int_equal(r.mode, MODE_CAB);
    assert_int_equal(r.status, RUN_FINISHED);
    assert_float_equal(r.fuel_l, 33.25, 1e-12);
    assert_float_equal(r.parts.score, 97.5, 1e-12);
    assert_int_equal(r.ntiming, 2);
    assert_string_equal(r.timing[1].station, "Peñarroble");
    assert_float_equal(r.timing[1].delay_s, -3.0, 1e-12);
    assert_int_equal(r.nevents, 0);
    record_free(&r);
    add_run(st, "ana", "00000000000000aa", 90, 30, RUN_FINISHED);
    assert_sound(st);
    store_close(st);
    /* opening again: nothing to do */
    assert_int_equal(store_open(&st, path, &err), 0);
    assert_int_equal(count(st, "SELECT count(*) FROM runs"), 2);
    store_close(st);

    /* a store from a newer ecodrive is refused, not damaged */
    assert_int_equal(sqlite3_open(path, &db), SQLITE_OK);
    assert_int_equal(sqlite3_exec(db, "PRAGMA user_version = 99", NULL, NULL, NULL), SQLITE_OK);
    sqlite3_close(db);
    assert_int_equal(store_open(&st, path, &err), -1);
    assert_non_null(strstr(err.msg, "version 99"));
}

/* A store opened read-only (issue 18 §7): never made when missing, its file unchanged, no run
 * added; a store of an older schema is refused there, saying it must be migrated. */
static void test_read_only_open_never_creates_nor_writes(void **state)
{
    (void)state;
    char path[512], missing[512];
    db_path(missing, sizeof missing, "ro-missing.db");
    rm_db(missing);
    Store *st;
    EdError err;
    assert_int_equal(store_open_readonly(&st, missing, &err), -1);
    assert_null(st);
    assert_int_equal(access(missing, F_OK), -1);
    st = open_fresh_at("ro.db", path);
    add_run(st, "ana", "00000000000000aa", 90, 30, RUN_FINISHED);
    store_close(st);
    char h0[17], h1[17];
    assert_int_equal(store_open_readonly(&st, path, &err), 0);
    assert_int_equal(store_content_hash(st, h0, &err), 0);
    RunRecord r;
    make_run(&r, "bea", "00000000000000aa", 80, 31, RUN_FINISHED, 3, 2);
    assert_int_equal(store_add_run(st, &r, &err), -1);
    record_free(&r);
    store_close(st);
    assert_int_equal(store_open(&st, path, &err), 0);
    assert_int_equal(store_content_hash(st, h1, &err), 0);
    assert_string_equal(h0, h1);
    sqlite3_exec(store_db(st), "PRAGMA user_version = 3", NULL, NULL, NULL);
    store_close(st);
    assert_int_equal(store_open_readonly(&st, path, &err), -2);
    assert_non_null(strstr(err.msg, "schema version 3 and must be migrated to 5"));
}

/* ---- crash safety and concurrency ---- */

/* Child: record runs with many events until killed (or n runs). */
static void writer(const char *path, const char *driver, int n, int nevents)
{
    Store *st;
    EdError err;
    if (store_open(&st, path, &err) < 0) {
        fprintf(stderr, "writer %s: %s\n", driver, err.msg);
        _exit(3);
    }
    for (int i = 0; i < n; i++) {
        RunRecord r;
        make_run(&r, driver, "00000000000000aa", 90, 30, RUN_FINISHED, 5, nevents);
        if (store_add_run(st, &r, &err) < 0) {
            fprintf(stderr, "writer %s: %s\n", driver, err.msg);
            _exit(4);
        }
        record_free(&r);
    }
    store_close(st);
    _exit(0);
}

/* the runs in the store at path, read as another process would (0 when it cannot be read yet) */
static long runs_in(const char *path)
{
    sqlite3 *db;
    long n = 0;
    if (sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK) {
        sqlite3_busy_timeout(db, 1000);
        sqlite3_stmt *q = NULL;
        if (sqlite3_prepare_v2(db, "SELECT count(*) FROM runs", -1, &q, NULL) == SQLITE_OK && sqlite3_step(q) == SQLITE_ROW)
            n = sqlite3_column_int64(q, 0);
        sqlite3_finalize(q);
    }
    sqlite3_close(db);
    return n;
}

static void test_sigkill_mid_write_leaves_whole_runs(void **state)
{
    (void)state;
    char path[512];
    Store *st = open_fresh_at("crash.db", path);
    store_close(st);
    srand((unsigned)time(NULL));
    for (int round = 0; round < 4; round++) {
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0)
            writer(path, "crash", 1000000, 2000);
        /* killed once it has written a run of this round (however slow the tree or the machine),
         * then 0–200 ms on, so the kill lands at any point of the next run's write */
        long before = runs_in(path);
        for (int ms = 0; ms < 120000 && runs_in(path) <= before; ms += 10)
            usleep(10000);
        usleep((useconds_t)(rand() % 200000));
        kill(pid, SIGKILL);
        int status;
        waitpid(pid, &status, 0);
        assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    }
    EdError err;
    assert_int_equal(store_open(&st, path, &err), 0);
    long n = count(st, "SELECT count(*) FROM runs");
    print_message("crash: %ld whole runs of 2000 events after 4 SIGKILLs\n", n);
    assert_true(n >= 4);
    assert_sound(st);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE n_events != 2000 OR n_timing != 5"), 0);
    store_close(st);
}

static void test_two_writers_at_once_lose_nothing(void **state)
{
    (void)state;
    char path[512];
    db_path(path, sizeof path, "two.db");
    rm_db(path); /* both writers create and migrate the store at once */
    pid_t a = fork();
    if (a == 0)
        writer(path, "alpha", 60, 20);
    pid_t b = fork();
    if (b == 0)
        writer(path, "beta", 60, 20);
    int sa, sb;
    waitpid(a, &sa, 0);
    waitpid(b, &sb, 0);
    assert_true(WIFEXITED(sa) && WEXITSTATUS(sa) == 0);
    assert_true(WIFEXITED(sb) && WEXITSTATUS(sb) == 0);
    Store *st;
    EdError err;
    assert_int_equal(store_open(&st, path, &err), 0);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE driver = 'alpha'"), 60);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE driver = 'beta'"), 60);
    assert_int_equal(count(st, "SELECT count(*) FROM events"), 120 * 20);
    assert_sound(st);
    store_close(st);
}

/* ---- the policy ---- */

static RunRecord scored_run(const ScorePolicy *p, double fuel, double ref_fuel, double delay_s, int status)
{
    RunRecord r;
    make_run(&r, "x", "00000000000000aa", NAN, fuel, (RunStatus)status, 3, 0);
    for (int i = 0; i < 3; i++) {
        r.timing[i].delay_s = delay_s;
        r.timing[i].stop_error_m = 0;
    }
    ScoreRef ref = {"best-run", ref_fuel};
    score_run(p, &r, &ref);
    return r;
}

static void test_policy_parts_follow_the_weights(void **state)
{
    (void)state;
    ScorePolicy p;
    score_policy_default(&p);
    /* the reference's fuel, on time, clean: the base */
    RunRecord r = scored_run(&p, 30, 30, 0, RUN_FINISHED);
    assert_float_equal(r.parts.score, p.base, 1e-9);
    assert_true(r.on_time);
    record_free(&r);
    /* 10 % under the reference, on time: bonus (10 − band) % × weight */
    r = scored_run(&p, 27, 30, 0, RUN_FINISHED);
    assert_float_equal(r.parts.fuel_bonus, (10 - p.fuel_band_pct) * p.fuel_bonus_per_pct, 1e-9);
    record_free(&r);
    /* under the reference but late: no bonus; late at 3 points beyond the tolerance */
    r = scored_run(&p, 27, 30, p.score_late_grace_s + 120, RUN_FINISHED);
    assert_float_equal(r.parts.fuel_bonus, 0, 1e-12);
    assert_float_equal(r.parts.late_penalty, 3 * 2 * p.late_per_min, 1e-9);
    assert_false(r.on_time);
    record_free(&r);
    /* far above the reference (+200 %): capped, and said so */
    r = scored_run(&p, 90, 30, 0, RUN_FINISHED);
    assert_float_equal(r.parts.fuel_penalty, p.fuel_penalty_max, 1e-9);
    assert_float_equal(r.parts.fuel_pct, 200, 1e-9);
    assert_true(r.parts.fuel_capped);
    record_free(&r);
    /* the normal range is not capped: +74 % (demo's flatout) costs (74 − band) × weight */
    r = scored_run(&p, 30 * 1.74, 30, 0, RUN_FINISHED);
    assert_float_equal(r.parts.fuel_penalty, (74 - p.fuel_band_pct) * p.fuel_penalty_per_pct, 1e-9);
    assert_false(r.parts.fuel_capped);
    record_free(&r);
    /* an unfinished run: not_finished + per % not covered (half of the 15 km to the last point) */
    r = scored_run(&p, 10, 30, 0, RUN_ABORTED);
    r.distance_km = 7.5;
    ScoreRef half = {"best-run", 30};
    score_run(&p, &r, &half);
    assert_float_equal(r.parts.unfinished_penalty, p.not_finished + 50 * p.per_pct_not_covered, 1e-9);
    assert_true(r.parts.score < p.base - p.fuel_penalty_max); /* below a finished run at the worst fuel */
    record_free(&r);
    /* early at passing points costs; at stops by its own weight */
    r = scored_run(&p, 30, 30, -(p.early_tolerance_s + 60), RUN_FINISHED);
    assert_float_equal(r.parts.early_penalty, 3 * p.early_arrival_per_min, 1e-9);
    record_free(&r);
    make_run(&r, "x", "00000000000000aa", NAN, 30, RUN_FINISHED, 2, 0);
    r.timing[0].stop = 0; /* a passing point, 90 s early */
    r.timing[0].stopped = 0;
    r.timing[0].delay_s = -90;
    r.timing[1].delay_s = 0;
    r.timing[1].stop_error_m = 30; /* 20 m beyond the tolerance */
    r.overspeed_kmh_km = 5;
    r.decel_events = 3;
    ScoreRef ref = {"coast-driver", 30};
    score_run(&p, &r, &ref);
    assert_float_equal(r.parts.early_penalty, p.early_pass_per_min * (90 - p.early_tolerance_s) / 60, 1e-9);
    assert_float_equal(r.parts.stop_penalty, p.stop_per_m * (30 - p.score_stop_grace_m), 1e-9);
    assert_float_equal(r.parts.overspeed_penalty, 5 * p.overspeed_per_kmh_km, 1e-9);
    assert_float_equal(r.parts.braking_penalty, 3 * p.braking_per_event, 1e-9);
    assert_float_equal(r.parts.score, p.base - record_penalties(&r.parts), 1e-9);
    /* a missed stop and an unreached point */
    r.timing[1].stopped = 0;
    r.timing[1].stop_error_m = NAN;
    r.timing[0].reached = 0;
    r.timing[0].delay_s = NAN;
    r.status = RUN_ABORTED;
    score_run(&p, &r, &ref);
    assert_float_equal(r.parts.missed_penalty, p.missed_per_stop, 1e-9);
    assert_float_equal(r.parts.unreached_penalty, p.unreached_per_point, 1e-9);
    assert_float_equal(r.parts.fuel_penalty, 0, 1e-12); /* fuel is judged on whole runs only */
    /* the store's invariant (issue 30, asserted before a write): score = base + bonus − parts;
     * a part changed without the total, or a part not finite, fails it */
    assert_true(score_parts_add_up(&p, &r.parts));
    r.parts.late_penalty += 0.5;
    assert_false(score_parts_add_up(&p, &r.parts));
    r.parts.late_penalty -= 0.5;
    r.parts.fuel_bonus = INFINITY;
    assert_false(score_parts_add_up(&p, &r.parts));
    record_free(&r);
}

static void test_shipped_policy_file_is_the_defaults(void **state)
{
    (void)state;
    ScorePolicy def, file;
    score_policy_default(&def);
    EdError err;
    must(score_policy_load(&file, SCORE_POLICY_DEFAULT, &err), &err);
    assert_string_equal(file.reference, def.reference);
    /* the same values give the same hash, built in or from a file (the built-in's was "") */
    assert_string_equal(file.hash, def.hash);
    assert_int_equal(strlen(def.hash), 16);
    assert_string_equal(file.json, def.json);
    ed_strlcpy(file.reference, def.reference, sizeof file.reference);
    memset(file.path, 0, sizeof file.path);
    assert_memory_equal(&file, &def, sizeof def);

    char path[512];
    db_path(path, sizeof path, "bad.ini");
    FILE *f = fopen(path, "w");
    fputs("[score]\nbase = 100\n[fuel]\nbonus_pr_pct = 2\n", f);
    fclose(f);
    assert_int_equal(score_policy_load(&file, path, &err), -1);
    assert_int_equal(err.line, 4);
    f = fopen(path, "w");
    fputs("[fuel]\n\nreference = nobody\n", f);
    fclose(f);
    assert_int_equal(score_policy_load(&file, path, &err), -1);
    assert_int_equal(err.line, 3);
}

/* ---- an unfinished run never beats a finished one ---- */

/* The cab killed at km 0 (the run recorded as the cab records it: aborted, nothing
 * driven) against a finished flatout run on demo, both scored by keep_run with the
 * shipped policy and the coast-driver reference.  Before v3 both scored 70.0. */
static void test_cab_killed_at_km_0_scores_far_below_flatout(void **state)
{
    (void)state;
    Line line;
    Stock stock;
    EdError err;
    SimOptions o;
    must_load_run(&line, "lines/demo", &stock, "stock/592", &o);
    Sim cab, flat;
    assert_int_equal(sim_init(&cab, &line, &stock, &o, &err), 0);
    assert_int_equal(sim_init(&flat, &line, &stock, &o, &err), 0);
    assert_int_equal(driver_run(&flat, DRIVER_FLATOUT, NULL, NULL), SIM_FINISHED);
    KeepJob jc = {.sim = &cab, .mode = MODE_CAB, .status = RUN_ABORTED};
    KeepJob jf = {.sim = &flat, .mode = MODE_DRIVER_MODEL, .status = record_status_from_sim(&flat)};
    KeptRun kc, kf;
    assert_int_equal(keep_run(&jc, NULL, &kc, &err), KEEP_STORED);
    assert_int_equal(keep_run(&jf, NULL, &kf, &err), KEEP_STORED);
    RunRecord rc = kc.rec, rf = kf.rec;
    print_message("# cab killed at km 0: %.1f (not finished %.1f); flatout: %.1f\n", rc.parts.score,
                  rc.parts.unfinished_penalty, rf.parts.score);
    assert_int_equal(rc.status, RUN_ABORTED);
    assert_float_equal(rc.parts.unfinished_penalty, 60 + 100, 1e-9);
    assert_true(rc.parts.score < rf.parts.score - 100);
    assert_non_null(strstr(rc.options, "\"dx_km\":0.1,\"nx\":1,"));
    keep_run_free(&kc);
    keep_run_free(&kf);
    sim_free(&cab);
    sim_free(&flat);
    line_free(&line);
}

/* ---- v3: a v2 store migrated, the per-run checksum ---- */

/* tests/data/scores-v2.db: made with the v2 ecodrive (a88c4ab): 6 runs on demo and
 * test-stop (flatout, coast, coast --dx 0.05, a script 0,0 run, a stricter policy). */
static void test_v2_store_migrates_keeping_every_run(void **state)
{
    (void)state;
    char path[512];
    db_path(path, sizeof path, "v2.db");
    rm_db(path);
    copy_file("tests/data/scores-v2.db", path, -1);
    Store *st;
    EdError err;
    if (store_open(&st, path, &err) < 0)
        fail_msg("%s", err.msg);
    int v;
    assert_int_equal(schema_version(store_db(st), path, &v, &err), 0);
    assert_int_equal(v, SCHEMA_VERSION);
    long runs, timing, events;
    assert_int_equal(store_counts(st, &runs, &timing, &events, &err), 0);
    assert_int_equal(runs, 6); /* sqlite3 count(*) of the v2 file: 6, 17, 37 */
    assert_int_equal(timing, 17);
    assert_int_equal(events, 37);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE options IS NOT '" SCHEMA_OPTIONS_V2 "'"), 0);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE policy IS NOT NULL"), 0);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE policy_hash='4cab1c9aba185eb8'"), 5);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE policy_hash='3bd62f0d1b5338ec'"), 1);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE status='aborted' AND distance_km=0"), 1);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE score=70"), 6);
    assert_int_equal(count(st, "SELECT count(*) FROM runs WHERE length(checksum)=16"), 6);
    assert_int_equal(check_store(st, &err), 0);
    /* the v2 runs rank among themselves, under their own options and policy */
    StoreGroup g = {"e10abaa29eacb9d6", "c7fa1473f8b667dd", SCHEMA_OPTIONS_V2, "4cab1c9aba185eb8"};
    RunRecord *lb;
    int n;
    assert_int_equal(store_leaderboard(st, &g, &lb, &n, &err), 0);
    assert_int_equal(n, 2); /* Ana (flatout) and Bea (coast, best of two); Cid aborted */
    record_free_all(lb, n);
    store_close(st);
}

/* Find the 8 bytes of the big-endian double v in the file and flip the lowest bit of the
 * last; returns the offset, or -1 when not found exactly once. */
static long flip_double_in_file(const char *path, double v)
{
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    unsigned char *buf = malloc((size_t)size);
    fseek(f, 0, SEEK_SET);
    assert_int_equal(fread(buf, 1, (size_t)size, f), (size_t)size);
    uint64_t bits;
    memcpy(&bits, &v, 8);
    unsigned char be[8];
    for (int i = 0; i < 8; i++)
        be[i] = (unsigned char)(bits >> (56 - 8 * i));
    long at = -1, hits = 0;
    for (long i = 0; i + 8 <= size; i++)
        if (memcmp(buf + i, be, 8) == 0) {
            at = i;
            hits++;
        }
    if (hits == 1) {
        buf[at + 7] ^= 1;
        fseek(f, at + 7, SEEK_SET);
        fputc(buf[at + 7], f);
    }
    fclose(f);
    free(buf);
    return hits == 1 ? at : -1;
}

static void test_check_names_a_run_with_a_flipped_byte(void **state)
{
    (void)state;
    char path[512];
    Store *st = open_fresh_at("flip.db", path);
    add_run(st, "ana", "00000000000000aa", 90, 30, RUN_FINISHED);
    RunRecord r;
    EdError err;
    make_run(&r, "bea", "00000000000000aa", 80, 31, RUN_FINISHED, 3, 2);
    r.co2_kg = 86.648826819024805; /* a value found once in the file */
    assert_int_equal(store_add_run(st, &r, &err), 0);
    add_run(st, "cid", "00000000000000aa", 70, 32, RUN_FINISHED);
    assert_int_equal(check_store(st, &err), 0);
    store_close(st); /* the last connection: the WAL is checkpointed into the file */
    assert_true(flip_double_in_file(path, r.co2_kg) > 0);
    assert_int_equal(store_open(&st, path, &err), 0);
    assert_int_equal(check_store(st, &err), 1);
    assert_non_null(strstr(err.msg, r.id));
    assert_non_null(strstr(err.msg, "1 run changed"));
    store_close(st);
    /* the same file as a laptop's store: import refuses it naming the run, the trainer's
     * store unchanged (before v4's import checksum check it imported, exit 0) */
    Store *trainer = open_fresh("flip-trainer.db");
    add_run(trainer, "dan", "00000000000000aa", 60, 33, RUN_FINISHED);
    char before[17], after[17];
    long added, skipped;
    content_hash(trainer, before);
    assert_int_equal(import_store(trainer, path, &added, &skipped, &err), -1);
    content_hash(trainer, after);
    print_message("# hostile flipped bit in a stored double: before %s after %s: %s\n", before, after, err.msg);
    assert_string_equal(before, after);
    assert_non_null(strstr(err.msg, r.id));
    assert_non_null(strstr(err.msg, "does not match its checksum"));
    store_close(trainer);
    record_free(&r);
}

/* A run short of a row, and the row under an id no run has: `check` names both (each_row). */
static void test_check_names_missing_and_orphan_rows(void **state)
{
    (void)state;
    char path[512];
    Store *st = open_fresh_at("rows.db", path);
    RunRecord r;
    EdError err;
    make_run(&r, "bea", "00000000000000aa", 80, 31, RUN_FINISHED, 3, 2);
    assert_int_equal(store_add_run(st, &r, &err), 0);
    assert_int_equal(check_store(st, &err), 0);
    char sql[300]; /* the foreign key off, as in a file another program wrote */
    snprintf(sql, sizeof sql, "PRAGMA foreign_keys = OFF;"
             "UPDATE events SET run_id = 'ffffffffffffffffffffffffffffffff' WHERE run_id = '%s' AND seq = 0",
             r.id);
    assert_int_equal(sqlite3_exec(store_db(st), sql, NULL, NULL, NULL), SQLITE_OK);
    assert_int_equal(check_store(st, &err), 1);
    print_message("# %s\n", err.msg);
    assert_non_null(strstr(err.msg, "(rows: 3 timing points and 2 events announced, 3 and 1 stored)"));
    assert_non_null(strstr(err.msg, "run ffffffffffffffffffffffffffffffff (orphan rows: 1 events of a run that is not in the store)"));
    store_close(st);
    record_free(&r);
}

/* The one translation to the server's SQL (scores/db.c): parameters, the write lock, the planner
 * hint, and in DDL the types; quoted text untouched.  A server's URI named without its password. */
static void test_server_sql_and_uri(void **state)
{
    (void)state;
    static const char *const cases[][3] = {
        {"SELECT 1 FROM runs WHERE id=?1 AND x=?12", "0", "SELECT 1 FROM runs WHERE id=$1 AND x=$12"},
        {"INSERT INTO j(a,b) VALUES(?,?)", "0", "INSERT INTO j(a,b) VALUES($1,$2)"},
        {"BEGIN IMMEDIATE", "0", "BEGIN "},
        {"SELECT rowid FROM runs INDEXED BY runs_rank WHERE a='?1 REAL'", "0", "SELECT rowid FROM runs  WHERE a='?1 REAL'"},
        {"CREATE TABLE t (id TEXT PRIMARY KEY, n INTEGER, v REAL, b BLOB, PRIMARY KEY (id)) WITHOUT ROWID;", "1",
         "CREATE TABLE t (id TEXT COLLATE \"C\" PRIMARY KEY, n BIGINT, v DOUBLE PRECISION, b BYTEA, PRIMARY KEY (id)) ;"},
        {"UPDATE runs SET options = '{\"TEXT\":1}' WHERE v REAL", "0", "UPDATE runs SET options = '{\"TEXT\":1}' WHERE v REAL"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char *t = db_translate(cases[i][0], cases[i][1][0] == '1');
        assert_non_null(t);
        assert_string_equal(t, cases[i][2]);
        free(t);
    }
    static const char *const uris[][2] = {
        {"postgresql://ana:s3cret@db.depot:5432/scores?sslmode=require", "postgresql://ana@db.depot:5432/scores?sslmode=require"},
        {"postgres://ana@/scores?host=/run/pg&password=s3cret&port=5433", "postgres://ana@/scores?host=/run/pg&port=5433"},
        {"postgresql:///scores?password=x", "postgresql:///scores"},
        {"postgresql://h/db", "postgresql://h/db"},
    };
    for (size_t i = 0; i < sizeof uris / sizeof uris[0]; i++) {
        char out[256];
        assert_int_equal(db_uri_public(uris[i][0], out, sizeof out), 0);
        assert_string_equal(out, uris[i][1]);
        assert_true(db_is_server(uris[i][0]));
    }
    assert_false(db_is_server("postgresql.db"));
    assert_false(db_is_server("/tmp/postgres:/x.db"));
}

/* The content hash's "%.17g" without printf (scores/hash.c, issue 27) writes printf's text for
 * every double: 10^6 values of five kinds (random bit patterns, decimals, binary fractions,
 * signed tenths, a log-uniform spread over 10^-13 … 10^13), zeros of both signs. */
int hash_fmt_g17(char *buf, double v);
static void test_fmt_g17_is_printf(void **state)
{
    (void)state;
    uint64_t x = 88172645463325252ULL;
    long bad = 0, n = 0, total = getenv("ECODRIVE_VALGRIND") ? 50000 : 1000000; /* valgrind: 50x slower */
    for (long i = 0; i < total; i++) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        uint64_t y = x * 2685821657736338717ULL;
        double v;
        switch (i % 5) {
        case 0: memcpy(&v, &x, sizeof v); break;
        case 1: v = (double)(y % 100000000) / pow(10, (double)(x % 12)); break;
        case 2: v = ldexp((double)(y >> 11), -(int)(x % 80)); break;
        case 3: v = (double)(y % 1000000) * 0.1 - 50000; break;
        default: v = (x & 1 ? -1 : 1) * exp((double)(y % 6000) / 100.0 - 30); break;
        }
        if (i % 1000 == 7)
            v = i % 2 ? 0.0 : -0.0;
        if (!isfinite(v))
            continue;
        char a[64], b[64];
        snprintf(a, sizeof a, "%.17g", v);
        int k = hash_fmt_g17(b, v);
        n++;
        if (strcmp(a, b) != 0 || k != (int)strlen(a)) {
            if (bad++ < 5)
                print_message("%a: printf %s, hash_fmt_g17 %s\n", v, a, b);
        }
    }
    assert_true(n > total * 9 / 10);
    assert_int_equal(bad, 0);
}

/* scores/desk_stats.c: the desk's lines in id order with its driver count (scores desk), and
 * the group a history's trend line is of: the leaderboard's group when given and it has finished
 * runs, else the group with most finished runs (scores history). */
static void test_desk_lines_and_history_group(void **state)
{
    (void)state;
    static const struct { const char *driver, *line, *policy; } rows[] = {
        {"Ana", "demo", "p1"}, {"Ana", "demo", "p1"}, {"Ana", "demo", "p2"}, {"Ana", "demo", "p2"},
        {"Ana", "demo", "p2"}, {"Bob", "alpha", "p1"},
    };
    enum { N = sizeof rows / sizeof rows[0] };
    RunRecord v[N];
    char opt[] = "{}";
    memset(v, 0, sizeof v);
    for (int i = 0; i < N; i++) {
        snprintf(v[i].driver, sizeof v[i].driver, "%s", rows[i].driver);
        snprintf(v[i].line_id, sizeof v[i].line_id, "%s", rows[i].line);
        snprintf(v[i].line_hash, sizeof v[i].line_hash, "%s", rows[i].line[0] == 'd' ? "aaaa" : "bbbb");
        snprintf(v[i].stock_hash, sizeof v[i].stock_hash, "cccc");
        snprintf(v[i].parts.policy_hash, sizeof v[i].parts.policy_hash, "%s", rows[i].policy);
        snprintf(v[i].date, sizeof v[i].date, "2026-03-0%cT08:00:00.000Z", (char)('1' + i));
        v[i].status = RUN_FINISHED;
        v[i].parts.score = 60 + i;
        v[i].options = opt;
    }
    const char **lines;
    int nl, nd;
    assert_int_equal(desk_lines(v, N, &lines, &nl, &nd), 0);
    assert_int_equal(nl, 2);
    assert_int_equal(nd, 2);
    assert_string_equal(lines[0], "alpha");
    assert_string_equal(lines[1], "demo");
    free(lines);
    StoreGroup lb = {"aaaa", "cccc", "{}", "p1"};
    DeskHistory h;
    assert_int_equal(desk_history(v, N, &lb, &h), 0);
    assert_int_equal(h.ng, 3);
    assert_int_equal(h.of[0], 0);
    assert_int_equal(h.of[2], 1);
    assert_int_equal(h.main, 0); /* the leaderboard's group, though g2 has more finished runs */
    assert_int_equal(h.trend.status, h.g[0].trend.status);
    desk_history_free(&h);
    assert_int_equal(desk_history(v, N, NULL, &h), 0);
    assert_int_equal(h.main, 1); /* without --line: the group with most finished runs */
    assert_int_equal(h.trend.status, TREND_OK);
    desk_history_free(&h);
    StoreGroup none = {"aaaa", "cccc", "{}", "p3"};
    assert_int_equal(desk_main_group(NULL, 0, &none), -1);
    assert_int_equal(desk_history(v, 0, &none, &h), 0);
    assert_int_equal(h.main, -1);
    assert_int_not_equal(h.trend.status, TREND_OK);
    desk_history_free(&h);
}

/* The score's parts are one field table (issue 30, finding 4, scores/parts.h): its columns are
 * the judgements table's from fuel_bonus on and every one is a column of runs; each entry
 * reaches its own ScoreParts field; the penalties it marks are what record_penalties adds. */
static void test_score_parts_are_one_table(void **state)
{
    (void)state;
    for (int i = 0; i < PARTS_N; i++) {
        assert_string_equal(columns_judgement[7 + i], parts_fields[i].column);
        int in_runs = 0;
        for (int k = 0; columns_run[k]; k++)
            in_runs |= strcmp(columns_run[k], parts_fields[i].column) == 0;
        assert_true(in_runs);
    }
    assert_null(columns_judgement[7 + PARTS_N]);
    int at = 0; /* in runs: the parts but the last in a row after policy_hash (bind_run walks them so) */
    while (columns_run[at] && strcmp(columns_run[at], "policy_hash") != 0)
        at++;
    for (int i = 0; i < PARTS_N - 1; i++)
        assert_string_equal(columns_run[at + 1 + i], parts_fields[i].column);
    assert_string_equal(parts_fields[PARTS_N - 1].column, "unfinished_penalty");
    char sql[PARTS_SQL_MAX]; /* the desk's statements name the columns from the table */
    assert_non_null(strstr(parts_sql(sql, sizeof sql, 6), ", fuel_bonus=?6, fuel_penalty=?7,"));
    assert_non_null(strstr(sql, ", unfinished_penalty=?15"));
    assert_string_equal(parts_sql(sql, 20, 0), ""); /* does not fit: nothing */
    ScoreParts p;
    memset(&p, 0, sizeof p);
    double pen = 0;
    for (int i = 0; i < PARTS_N; i++) {
        *parts_at(&p, i) = 1 << i; /* each field its own bit: two entries on one field would show */
        pen += parts_fields[i].sign < 0 ? 1 << i : 0;
    }
    assert_float_equal(p.fuel_bonus, 1, 0);
    assert_float_equal(p.unfinished_penalty, (1 << 9), 0);
    assert_float_equal(p.stop_penalty, (1 << 6), 0);
    assert_float_equal(record_penalties(&p), pen, 0);
    assert_float_equal(pen, ((1 << 10) - 2), 0); /* every part but the bonus is a penalty */
    for (int i = 0; i < PARTS_N; i++) /* v2's nine, then v3's unfinished part */
        assert_int_equal(parts_fields[i].since, i < PARTS_N - 1 ? 2 : 3);
    /* the DDL a new store gets, made from parts.h's list: the text it always had (aebbe62),
     * the parts' columns where steps 2-4 put them */
    char path[512];
    db_path(path, sizeof path, "ddl.db");
    rm_db(path);
    Store *st;
    EdError err;
    if (store_open(&st, path, &err) < 0)
        fail_msg("%s", err.msg);
    assert_int_equal(count(st, "SELECT count(*) FROM sqlite_schema WHERE name='runs' AND sql LIKE '%, policy_hash TEXT,"
                               " fuel_bonus REAL, fuel_penalty REAL, late_penalty REAL, early_penalty REAL,"
                               " overspeed_penalty REAL, braking_penalty REAL, stop_penalty REAL, missed_penalty REAL,"
                               " unreached_penalty REAL, n_timing INTEGER%, policy TEXT, unfinished_penalty REAL,"
                               " checksum TEXT, options_hash TEXT)'"),
                     1);
    assert_int_equal(count(st, "SELECT count(*) FROM sqlite_schema WHERE name='judgements' AND sql LIKE '%"
                               " on_time INTEGER, fuel_bonus REAL, fuel_penalty REAL, late_penalty REAL,"
                               " early_penalty REAL, overspeed_penalty REAL, braking_penalty REAL, stop_penalty REAL,"
                               " missed_penalty REAL, unreached_penalty REAL, unfinished_penalty REAL,"
                               " PRIMARY KEY (run_id, seq)) WITHOUT ROWID'"),
                     1);
    store_close(st);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fmt_g17_is_printf),
        cmocka_unit_test(test_content_hash_in_parts),
        cmocka_unit_test(test_readers_share_one_map),
        cmocka_unit_test(test_report_walk_in_threads_is_the_walk),
        cmocka_unit_test(test_report_walk_reads_the_events_its_sections_count),
        cmocka_unit_test(test_record_real_run_round_trips),
        cmocka_unit_test(test_score_parts_are_one_table),
        cmocka_unit_test(test_desk_lines_and_history_group),
        cmocka_unit_test(test_names_with_quotes_and_accents_round_trip),
        cmocka_unit_test(test_driver_names_have_one_form),
        cmocka_unit_test(test_stored_names_are_normalised_on_open),
        cmocka_unit_test(test_leaderboard_is_best_per_driver_on_current_line),
        cmocka_unit_test(test_import_twice_adds_nothing_the_second_time),
        cmocka_unit_test(test_import_refuses_unexpected_content),
        cmocka_unit_test(test_import_refuses_forged_values),
        cmocka_unit_test(test_import_refuses_forged_values_of_real_runs),
        cmocka_unit_test(test_import_refuses_huge_corrupt_and_conflicting_stores),
        cmocka_unit_test(test_content_hash_is_canonical),
        cmocka_unit_test(test_disk_full_while_recording_keeps_the_run_pending),
        cmocka_unit_test(test_read_only_or_missing_store_keeps_the_run_pending),
        cmocka_unit_test(test_pending_json_round_trips_exactly),
        cmocka_unit_test(test_advice_goes_with_its_run),
        cmocka_unit_test(test_forged_pending_run_is_refused_once),
        cmocka_unit_test(test_stopped_lock_holder_does_not_stall_writers),
        cmocka_unit_test(test_older_schema_is_migrated_keeping_every_run),
        cmocka_unit_test(test_read_only_open_never_creates_nor_writes),
        cmocka_unit_test(test_sigkill_mid_write_leaves_whole_runs),
        cmocka_unit_test(test_two_writers_at_once_lose_nothing),
        cmocka_unit_test(test_policy_parts_follow_the_weights),
        cmocka_unit_test(test_shipped_policy_file_is_the_defaults),
        cmocka_unit_test(test_cab_killed_at_km_0_scores_far_below_flatout),
        cmocka_unit_test(test_v2_store_migrates_keeping_every_run),
        cmocka_unit_test(test_check_names_a_run_with_a_flipped_byte),
        cmocka_unit_test(test_check_names_missing_and_orphan_rows),
        cmocka_unit_test(test_server_sql_and_uri),
    };
    return cmocka_run_group_tests(tests, scratch_setup, scratch_teardown);
}
