/* bench_plan.h — `run` latency with the score's reference plan cached and not (issue 13),
 * called from bench/bench.c. */
#ifndef ED_BENCH_PLAN_H
#define ED_BENCH_PLAN_H

/* valencia-cuenca, coast driver, --driver and a --db in a temporary directory:
 *   in process, the phases of `ecodrive run` (load, sim_init, the run with its trace rows,
 *   keep_run: store, reference, record) with the plan cached and uncached;
 *   the whole command (build/rel/ecodrive spawned: exec, dynamic loading, output), median
 *   of 15, cached (store / file cache) and uncached (a fresh cache each time);
 *   `--dx 0.001`: wall time and peak memory (ru_maxrss) of the command, cached and not.
 * Target: ≤ 30 ms for the cached command.  Returns 0 when met, 1 when not, -1 on error. */
int plan_bench(void);

/* `ecodrive-bench --plan-helper OUT EXE ARGS…`: run EXE from this (small) process, write
 * "wall_ms maxrss_kb exit cpu_ms" to OUT; what plan_bench spawns to measure a command. */
int plan_bench_helper(int argc, char **argv);

/* The command cmd (NULL-terminated, cmd[0] the program) run through the helper: its wall
 * time (ms) and peak RSS (MB), its own and not the bench's.  0 when it exits 0, else -1. */
int bench_command(char *const cmd[], double *ms, double *rss_mb);
/* The same, with the CPU time (user + system, ms, every thread) the command used. */
int bench_command_cpu(char *const cmd[], double *ms, double *rss_mb, double *cpu_ms);

#endif
