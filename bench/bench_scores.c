/* bench_scores.c — leaderboard over 100 000 stored runs, in SQLite and on a PostgreSQL
 * server (see bench_scores.h; bench/scores_pg_bench.sh starts the throw-away server). */
#include "bench_scores.h"
#include "bench_util.h"
#include "bench_plan.h"

#include "../scores/hash.h"
#include "../scores/store.h"

#include <libpq-fe.h>
#include <spawn.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

#define BENCH_RUNS    100000
#define BENCH_DRIVERS 200
#define BENCH_QUERIES 50
#define BENCH_TRACE_POINTS 201

/* The group ranked: one options text and policy hash, as a run records them; one run in
 * ten is in another group (other options, or another policy), so the query must skip them. */
#define BENCH_OPTIONS "{\"dx_km\":0.1,\"nx\":1,\"effects\":{\"curve\":{\"formula\":\"r8\",\"scale\":1}}}"
#define BENCH_OPTIONS2 "{\"dx_km\":0.01,\"nx\":7,\"effects\":{\"curve\":{\"formula\":\"r8\",\"scale\":1}}}"
#define BENCH_POLICY "0fe00669446a4579"

/* BENCH_QUERIES leaderboards of the bench's group on st, each one's ms into ms; the drivers ranked
 * into *n and the top score into *best.  0, or -1 (message on stderr). */
static int time_leaderboards(Store *st, double *ms, int *n, double *best)
{
    *best = 0;
    for (int q = 0; q < BENCH_QUERIES; q++) {
        RunRecord *v;
        EdError err;
        double t = 1e3 * bench_wall_s();
        StoreGroup g = {"00000000000000aa", "00000000000000bb", BENCH_OPTIONS, BENCH_POLICY};
        if (store_leaderboard(st, &g, &v, n, &err) < 0) {
            fprintf(stderr, "scores_bench: %s\n", err.msg);
            return -1;
        }
        ms[q] = 1e3 * bench_wall_s() - t;
        *best = *n ? v[0].parts.score : 0;
        record_free_all(v, *n);
    }
    return 0;
}

/* Bulk rows straight into the tables in one transaction: store_add_run takes a
 * write lock and syncs per run, right for recording, too slow to make 100 000. */
static int generate(Store *st)
{
    sqlite3 *db = store_db(st);
    sqlite3_stmt *run = NULL, *tim = NULL;
    int rc = -1;
    if (sqlite3_exec(db, "PRAGMA synchronous=OFF; BEGIN", NULL, NULL, NULL) != SQLITE_OK
        || sqlite3_prepare_v2(db,
                              "INSERT INTO runs(id, driver, line_id, line_hash, stock_id, stock_hash, date, mode,"
                              " status, time_s, fuel_l, fuel_l_per_km, on_time, score, fuel_bonus, late_penalty,"
                              " n_timing, options, options_hash, policy_hash, trace_format, trace) VALUES(?1,?2,'bench',"
                              "'00000000000000aa','592','00000000000000bb',?3,'script',?4,?5,?6,?6/20.0,?7,?8,?9,?10,3,"
                              "?11,?13,?12,'" STORE_TRACE_FORMAT "',?14)",
                              -1, &run, NULL) != SQLITE_OK
        || sqlite3_prepare_v2(db, "INSERT INTO timing(run_id, idx, station, km, stop, delay_s) VALUES(?1,?2,?3,?4,1,?5)",
                              -1, &tim, NULL) != SQLITE_OK)
        goto out;
    /* a trace as a demo run has one (201 steps of 0.1 km): what makes a real export heavy */
    static unsigned char trace[BENCH_TRACE_POINTS * STORE_TRACE_REC];
    for (size_t k = 0; k < sizeof trace; k++)
        trace[k] = (unsigned char)(k * 7);
    srand(12345);
    for (int i = 0; i < BENCH_RUNS; i++) {
        char id[STORE_ID_LEN + 1], driver[64], date[32];
        if (text_new_id(id) < 0)
            goto out;
        snprintf(driver, sizeof driver, "driver %03d", rand() % BENCH_DRIVERS);
        snprintf(date, sizeof date, "2024-%02d-%02dT%02d:%02d:00.000Z", 1 + i % 12, 1 + i % 28, i % 24, i % 60);
        double fuel = 30 + (rand() % 1000) / 100.0;
        double score = 60 + (rand() % 5000) / 100.0;
        sqlite3_bind_text(run, 1, id, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(run, 2, driver, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(run, 3, date, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(run, 4, rand() % 20 ? "finished" : "aborted", -1, SQLITE_STATIC);
        sqlite3_bind_double(run, 5, 1000 + rand() % 200);
        sqlite3_bind_double(run, 6, fuel);
        sqlite3_bind_int(run, 7, rand() % 2);
        sqlite3_bind_double(run, 8, score);
        sqlite3_bind_double(run, 9, rand() % 10);
        sqlite3_bind_double(run, 10, rand() % 10);
        int other = rand() % 10;
        sqlite3_bind_text(run, 11, other == 0 ? BENCH_OPTIONS2 : BENCH_OPTIONS, -1, SQLITE_STATIC);
        sqlite3_bind_text(run, 12, other == 1 ? "a4283ee1fec9e9d6" : BENCH_POLICY, -1, SQLITE_STATIC);
        char oh[17];
        hash_options(other == 0 ? BENCH_OPTIONS2 : BENCH_OPTIONS, oh);
        sqlite3_bind_text(run, 13, oh, -1, SQLITE_TRANSIENT);
        sqlite3_bind_blob(run, 14, trace, sizeof trace, SQLITE_STATIC);
        if (sqlite3_step(run) != SQLITE_DONE)
            goto out;
        sqlite3_reset(run);
        for (int k = 1; k <= 3; k++) {
            sqlite3_bind_text(tim, 1, id, -1, SQLITE_TRANSIENT);
            sqlite3_bind_int(tim, 2, k);
            sqlite3_bind_text(tim, 3, "Station", -1, SQLITE_STATIC);
            sqlite3_bind_double(tim, 4, 5.0 * k);
            sqlite3_bind_double(tim, 5, rand() % 120 - 60);
            if (sqlite3_step(tim) != SQLITE_DONE)
                goto out;
            sqlite3_reset(tim);
        }
    }
    if (sqlite3_exec(db, "COMMIT; ANALYZE; PRAGMA synchronous=FULL", NULL, NULL, NULL) != SQLITE_OK)
        goto out;
    rc = 0;
out:
    if (rc < 0)
        fprintf(stderr, "scores_bench: generating runs: %s\n", sqlite3_errmsg(db));
    sqlite3_finalize(run);
    sqlite3_finalize(tim);
    return rc;
}

/* `ecodrive scores export [--csv] --db path` (output to /dev/null) through the bench's
 * helper (plan_bench_helper: a small process forks it, so ru_maxrss is the command's own):
 * wall ms and peak RSS (MB).  0, or -1. */
static int export_rss(const char *path, int csv, double *ms, double *rss_mb)
{
    char *argv[] = {"build/rel/ecodrive", "scores", "export", "--db", (char *)path, csv ? "--csv" : NULL, NULL};
    return bench_command(argv, ms, rss_mb);
}

int scores_bench(void)
{
    char dir[] = "/tmp/ecodrive-bench-XXXXXX", path[256];
    if (bench_tmpdir(dir, "scores_bench", "scores.db", path, sizeof path) < 0)
        return -1;
    Store *st;
    EdError err;
    int rc = -1;
    if (store_open(&st, path, &err) < 0) {
        fprintf(stderr, "scores_bench: %s: %s\n", err.file, err.msg);
        goto out;
    }
    double t0 = 1e3 * bench_wall_s();
    if (generate(st) < 0) {
        store_close(st);
        goto out;
    }
    double gen_ms = 1e3 * bench_wall_s() - t0;
    store_close(st);
    /* a fresh connection, as `ecodrive scores leaderboard` has */
    if (store_open(&st, path, &err) < 0) {
        fprintf(stderr, "scores_bench: %s: %s\n", err.file, err.msg);
        goto out;
    }
    double ms[BENCH_QUERIES], best;
    int n = 0;
    if (time_leaderboards(st, ms, &n, &best) < 0) {
        store_close(st);
        goto out;
    }
    double first = ms[0];
    bench_sort(ms, BENCH_QUERIES);
    printf("scores: %d runs generated in %.0f ms; leaderboard of %d drivers: first %.2f ms, median %.2f ms, "
           "worst %.2f ms (target <= 20 ms)\n",
           BENCH_RUNS, gen_ms, n, first, ms[BENCH_QUERIES / 2], ms[BENCH_QUERIES - 1]);
    rc = ms[BENCH_QUERIES - 1] <= 20.0 && n == BENCH_DRIVERS ? 0 : 1;
    store_close(st);
    /* export of every run, streamed: peak memory of the command (target <= 50 MB) */
    for (int csv = 0; csv < 2; csv++) {
        double ems, mb;
        if (export_rss(path, csv, &ems, &mb) < 0) {
            fprintf(stderr, "scores_bench: `ecodrive scores export%s` failed (is build/rel/ecodrive built?)\n",
                    csv ? " --csv" : "");
            rc = -1;
            continue;
        }
        printf("scores: export%s of %d runs (each with a %d-point trace): %.0f ms, peak RSS %.1f MB (target <= 50 MB)\n",
               csv ? " --csv" : "", BENCH_RUNS, BENCH_TRACE_POINTS, ems, mb);
        if (mb > 50 && rc == 0)
            rc = 1;
    }
out:
    bench_rmtree(dir, "scores_bench");
    return rc;
}

/* ---- on a PostgreSQL server ---- */

/* The rows, made by the server itself (generate_series: 100 000 runs in one statement,
 * where one INSERT a row would be 400 000 round trips), with bench_scores.c's spread:
 * 200 drivers, 1 run in 20 aborted, 3 timing points and a 201-point trace each. */
static int generate_pg(const char *uri)
{
    char oh1[17], oh2[17];
    hash_options(BENCH_OPTIONS, oh1);
    hash_options(BENCH_OPTIONS2, oh2);
    static char trace_hex[2 * (BENCH_TRACE_POINTS * STORE_TRACE_REC) + 1];
    for (int k = 0; k < (BENCH_TRACE_POINTS * STORE_TRACE_REC); k++)
        snprintf(trace_hex + 2 * k, 3, "%02x", (unsigned char)(k * 7));
    char *sql = malloc(64 * 1024);
    if (!sql)
        return -1;
    snprintf(sql, 64 * 1024,
             "SELECT setseed(0.12345);"
             "BEGIN;"
             "INSERT INTO runs(id, driver, line_id, line_hash, stock_id, stock_hash, date, mode, status, time_s,"
             " fuel_l, fuel_l_per_km, on_time, score, fuel_bonus, late_penalty, n_timing, options, options_hash,"
             " policy_hash, trace_format, trace)"
             " SELECT md5(i::text || ' bench run'), 'driver ' || lpad(floor(random() * %d)::int::text, 3, '0'),"
             " 'bench', '00000000000000aa', '592', '00000000000000bb',"
             " format('2024-%%s-%%sT%%s:%%s:00.000Z', lpad((1 + i %% 12)::text, 2, '0'), lpad((1 + i %% 28)::text, 2, '0'),"
             "  lpad((i %% 24)::text, 2, '0'), lpad((i %% 60)::text, 2, '0')),"
             " 'script', CASE WHEN random() < 0.05 THEN 'aborted' ELSE 'finished' END, 1000 + floor(random() * 200),"
             " f, f / 20.0, floor(random() * 2), 60 + floor(random() * 5000) / 100.0, floor(random() * 10),"
             " floor(random() * 10), 3, CASE WHEN o = 0 THEN '%s' ELSE '%s' END,"
             " CASE WHEN o = 0 THEN '%s' ELSE '%s' END, CASE WHEN o = 1 THEN 'a4283ee1fec9e9d6' ELSE '%s' END,"
             " '" STORE_TRACE_FORMAT "', decode('%s', 'hex')"
             " FROM (SELECT i, 30 + floor(random() * 1000) / 100.0 AS f, floor(random() * 10)::int AS o"
             "       FROM generate_series(0, %d) i) g;"
             "INSERT INTO timing(run_id, idx, station, km, stop, delay_s)"
             " SELECT id, k, 'Station', 5.0 * k, 1, floor(random() * 120) - 60 FROM runs, generate_series(1, 3) k;"
             "COMMIT; ANALYZE;",
             BENCH_DRIVERS, BENCH_OPTIONS2, BENCH_OPTIONS, oh2, oh1, BENCH_POLICY, trace_hex, BENCH_RUNS - 1);
    PGconn *c = PQconnectdb(uri);
    int rc = -1;
    if (PQstatus(c) == CONNECTION_OK) {
        PGresult *r = PQexec(c, sql);
        if (PQresultStatus(r) == PGRES_COMMAND_OK || PQresultStatus(r) == PGRES_TUPLES_OK)
            rc = 0;
        else
            fprintf(stderr, "scores_pg_bench: generating runs: %s", PQerrorMessage(c));
        PQclear(r);
    } else {
        fprintf(stderr, "scores_pg_bench: %s", PQerrorMessage(c));
    }
    PQfinish(c);
    free(sql);
    return rc;
}

int scores_pg_bench(const char *uri)
{
    Store *st;
    EdError err;
    if (store_open(&st, uri, &err) < 0) { /* the schema, as ecodrive makes it */
        fprintf(stderr, "scores_pg_bench: %s: %s\n", err.file, err.msg);
        return -1;
    }
    store_close(st);
    double t0 = 1e3 * bench_wall_s();
    if (generate_pg(uri) < 0)
        return -1;
    double gen_ms = 1e3 * bench_wall_s() - t0;
    t0 = 1e3 * bench_wall_s();
    if (store_open(&st, uri, &err) < 0) { /* a fresh connection, as `ecodrive scores leaderboard` has */
        fprintf(stderr, "scores_pg_bench: %s: %s\n", err.file, err.msg);
        return -1;
    }
    double open_ms = 1e3 * bench_wall_s() - t0;
    double ms[BENCH_QUERIES], best;
    int n = 0;
    int timed = time_leaderboards(st, ms, &n, &best);
    store_close(st);
    if (timed < 0)
        return -1;
    /* a later command's: a fresh connection again (the server's caches warm now), its first query */
    double later[3];
    for (int k = 0; k < 3; k++) {
        if (store_open(&st, uri, &err) < 0) {
            fprintf(stderr, "scores_pg_bench: %s: %s\n", err.file, err.msg);
            return -1;
        }
        RunRecord *v;
        int m;
        StoreGroup g = {"00000000000000aa", "00000000000000bb", BENCH_OPTIONS, BENCH_POLICY};
        double t = 1e3 * bench_wall_s();
        int rc = store_leaderboard(st, &g, &v, &m, &err);
        later[k] = 1e3 * bench_wall_s() - t;
        store_close(st);
        if (rc < 0)
            return -1;
        record_free_all(v, m);
    }
    /* the same answer by another query (a plain GROUP BY, no skip-scan): drivers and the top score */
    char oh[17], sql[512];
    hash_options(BENCH_OPTIONS, oh);
    snprintf(sql, sizeof sql,
             "SELECT count(*), max(s) FROM (SELECT driver, max(score) AS s FROM runs WHERE line_hash='00000000000000aa'"
             " AND stock_hash='00000000000000bb' AND options_hash='%s' AND policy_hash='%s' AND status='finished'"
             " GROUP BY driver) g",
             oh, BENCH_POLICY);
    PGconn *c = PQconnectdb(uri);
    PGresult *r = PQexec(c, sql);
    int agree = PQresultStatus(r) == PGRES_TUPLES_OK && atoi(PQgetvalue(r, 0, 0)) == n
                && strtod(PQgetvalue(r, 0, 1), NULL) == best;
    printf("scores (PostgreSQL): the leaderboard's %d drivers and top score %.2f %s a plain GROUP BY's (%s, %s)\n", n,
           best, agree ? "equal" : "DIFFER FROM", PQresultStatus(r) == PGRES_TUPLES_OK ? PQgetvalue(r, 0, 0) : "?",
           PQresultStatus(r) == PGRES_TUPLES_OK ? PQgetvalue(r, 0, 1) : "?");
    PQclear(r);
    PQfinish(c);
    double first = ms[0];
    bench_sort(ms, BENCH_QUERIES);
    printf("scores (PostgreSQL): %d runs generated in %.0f ms; connection %.1f ms; leaderboard of %d drivers: first "
           "%.2f ms, median %.2f ms, worst %.2f ms; first on each of 3 later connections %.1f, %.1f, %.1f ms (target <= 20 ms)\n",
           BENCH_RUNS, gen_ms, open_ms, n, first, ms[BENCH_QUERIES / 2], ms[BENCH_QUERIES - 1], later[0], later[1],
           later[2]);
    return ms[BENCH_QUERIES / 2] <= 20.0 && n == BENCH_DRIVERS && agree ? 0 : 1;
}
