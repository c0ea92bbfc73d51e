/* bench_scores_pg.c — the leaderboard over 100 000 runs on a PostgreSQL server (see
 * bench_scores.h; bench/scores_pg_bench.sh starts the throw-away server). */
#include "bench_scores.h"

#include "../scores/store.h"

#include <libpq-fe.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define PG_RUNS    100000
#define PG_DRIVERS 200
#define PG_QUERIES 50
#define PG_TRACE_BYTES (201 * STORE_TRACE_REC)

/* as bench_scores.c's group: one options text and policy, one run in ten in another group */
#define PG_OPTIONS  "{\"dx_km\":0.1,\"nx\":1,\"effects\":{\"curve\":{\"formula\":\"r8\",\"scale\":1}}}"
#define PG_OPTIONS2 "{\"dx_km\":0.01,\"nx\":7,\"effects\":{\"curve\":{\"formula\":\"r8\",\"scale\":1}}}"
#define PG_POLICY   "0fe00669446a4579"

static double ms_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The rows, made by the server itself (generate_series: 100 000 runs in one statement,
 * where one INSERT a row would be 400 000 round trips), with bench_scores.c's spread:
 * 200 drivers, 1 run in 20 aborted, 3 timing points and a 201-point trace each. */
static int generate(const char *uri)
{
    char oh1[17], oh2[17];
    store_options_hash(PG_OPTIONS, oh1);
    store_options_hash(PG_OPTIONS2, oh2);
    static char trace_hex[2 * PG_TRACE_BYTES + 1];
    for (int k = 0; k < PG_TRACE_BYTES; k++)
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
             PG_DRIVERS, PG_OPTIONS2, PG_OPTIONS, oh2, oh1, PG_POLICY, trace_hex, PG_RUNS - 1);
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
    double t0 = ms_now();
    if (generate(uri) < 0)
        return -1;
    double gen_ms = ms_now() - t0;
    t0 = ms_now();
    if (store_open(&st, uri, &err) < 0) { /* a fresh connection, as `ecodrive scores leaderboard` has */
        fprintf(stderr, "scores_pg_bench: %s: %s\n", err.file, err.msg);
        return -1;
    }
    double open_ms = ms_now() - t0;
    double ms[PG_QUERIES];
    int n = 0;
    for (int q = 0; q < PG_QUERIES; q++) {
        RunRecord *v;
        double t = ms_now();
        StoreGroup g = {"00000000000000aa", "00000000000000bb", PG_OPTIONS, PG_POLICY};
        if (store_leaderboard(st, &g, &v, &n, &err) < 0) {
            fprintf(stderr, "scores_pg_bench: %s\n", err.msg);
            store_close(st);
            return -1;
        }
        ms[q] = ms_now() - t;
        store_records_free(v, n);
    }
    store_close(st);
    double first = ms[0];
    qsort(ms, PG_QUERIES, sizeof ms[0], by_value);
    printf("scores (PostgreSQL): %d runs generated in %.0f ms; connection %.1f ms; leaderboard of %d drivers: first "
           "%.2f ms, median %.2f ms, worst %.2f ms (target <= 20 ms)\n",
           PG_RUNS, gen_ms, open_ms, n, first, ms[PG_QUERIES / 2], ms[PG_QUERIES - 1]);
    return ms[PG_QUERIES / 2] <= 20.0 && n == PG_DRIVERS ? 0 : 1;
}
