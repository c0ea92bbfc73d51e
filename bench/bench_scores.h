/* bench_scores.h — the score store's benchmark, called from bench/bench.c. */
#ifndef ED_BENCH_SCORES_H
#define ED_BENCH_SCORES_H

/* Generate 100 000 runs (200 drivers, one line and stock, 3 timing points each)
 * in a temporary store, then time the leaderboard query (store_leaderboard):
 * prints the generation time and the leaderboard's median and worst time over
 * 50 queries, and the query plan.  Target: ≤ 20 ms.  Then `ecodrive scores export` and
 * `export --csv` of the whole store (each run with a 201-point trace), their wall time and
 * peak RSS (target ≤ 50 MB; build/rel/ecodrive must be built).  Returns 0 when the target
 * is met, 1 when not, -1 on error (message on stderr).  Removes the store. */
int scores_bench(void);

/* The same leaderboard on the PostgreSQL server at uri (an empty database: the schema is
 * made by store_open, the 100 000 runs by the server, generate_series), 50 queries through
 * store_leaderboard on one connection: the connection's time, first, median and worst query;
 * then the first query on each of 3 later fresh connections (a later command's).
 * Returns 0 when the median meets the target, 1 when not, -1 on error. */
int scores_pg_bench(const char *uri);

#endif
