/* make bench: the figures the issues ask for, printed; never a pass/fail test.
 *   engine   steps per second at nx = 1 and nx = 8 (a fixed script on valencia-cuenca)
 *   realtime simulated seconds per wall second for a whole Valencia–Aranjuez run (flatout driver)
 *   run plan `run` latency with the score's reference plan cached and not, and at --dx 0.001 (bench_plan.c;
 *            `ecodrive-bench plan` runs only this one)
 *   batch    `ecodrive batch` runs/s at --jobs 2 and 1, run --dx 0.001 --nx 1, frontier (bench_batch.c;
 *            `ecodrive-bench batch` runs only this one)
 *   scores   the leaderboard over 10^5 runs in SQLite (bench_scores.c) and, `ecodrive-bench scores-pg URI`
 *            from bench/scores_pg_bench.sh (its own throw-away server), on PostgreSQL (bench_scores.c)
 *   coach    `coach DRIVER` over 500 stored runs, re-simulation included (bench_coach.c; `ecodrive-bench
 *            coach` runs only this one)
 * Other modules add their benchmarks below when they exist. */
#include "../src/driver.h"
#include "bench_util.h"
#include "optimize_bench.h"
#include "bench_plan.h"
#include "bench_batch.h"
#include "bench_coach.h"
#include "bench_scores.h"
#include "bench_ui.h"
#include "../src/script.h"
#include "../src/sim.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static int load(Line *l, Stock *s, const char *line, const char *stock)
{
    EdError err;
    if (line_load(l, line, &err) < 0 || stock_load(s, stock, &err) < 0) {
        fprintf(stderr, "%s:%d: %s\n", err.file, err.line, err.msg);
        return -1;
    }
    return 0;
}

/* Steps per second: the best and the median of BENCH_WINDOWS windows of at least 0.4 s
 * (another process on the machine only ever slows a window down). */
#define BENCH_WINDOWS 5
static void bench_steps(int nx)
{
    Line l;
    Stock st;
    if (load(&l, &st, "lines/valencia-cuenca", "stock/592") < 0)
        return;
    Script sc;
    EdError err;
    if (script_load(&sc, "tests/data/vc-fixed.csv", 4, &err) < 0)
        return;
    SimOptions o;
    sim_options_default(&o);
    o.nx = nx;
    Sim sim;
    sim_init(&sim, &l, &st, &o, &err);
    double rate[BENCH_WINDOWS];
    for (int w = 0; w < BENCH_WINDOWS; w++) {
        long steps = 0;
        double t0 = bench_wall_s(), el;
        do {
            sim_reset(&sim);
            ScriptCtl ctl;
            Controller c = script_controller(&ctl, &sc);
            while (!sim.s.finished) {
                SimStatus r = sim_step(&sim, c.decide(c.self, &sim));
                steps++;
                if (r == SIM_NO_MOTION || r == SIM_STALLED)
                    break;
            }
            el = bench_wall_s() - t0;
        } while (el < 0.4);
        rate[w] = steps / el;
        for (int k = w; k > 0 && rate[k] > rate[k - 1]; k--) { /* keep them sorted, best first */
            double x = rate[k];
            rate[k] = rate[k - 1];
            rate[k - 1] = x;
        }
    }
    printf("engine      nx = %d: %.3g steps/s (best of %d windows of 0.4 s, median %.3g; a fixed script on "
           "valencia-cuenca, steps of 0.1 km; target >= 2e7 at nx = 1)\n",
           nx, rate[0], BENCH_WINDOWS, rate[BENCH_WINDOWS / 2]);
    sim_free(&sim);
    script_free(&sc);
    line_free(&l);
}

static void bench_realtime(void)
{
    Line l;
    Stock st;
    if (load(&l, &st, "lines/valencia-aranjuez", "stock/592") < 0)
        return;
    SimOptions o;
    sim_options_default(&o);
    Sim sim;
    EdError err;
    sim_init(&sim, &l, &st, &o, &err);
    DriverParams p;
    driver_defaults(&p, DRIVER_FLATOUT);
    int runs = 0;
    double t0 = bench_wall_s(), el, sim_s = 0;
    do {
        sim_reset(&sim);
        DriverCtl dc;
        Controller c = driver_controller(&dc, &p);
        sim_run(&sim, &c, NULL, NULL);
        sim_s += sim.s.t_s;
        runs++;
        el = bench_wall_s() - t0;
    } while (el < 1.5);
    printf("realtime    Valencia–Aranjuez, flatout driver: %.0f × real time (%.0f s simulated per run, %.2f ms per run)\n",
           sim_s / el, sim.s.t_s, 1e3 * el / runs);
    sim_free(&sim);
    line_free(&l);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--plan-helper") == 0)
        return plan_bench_helper(argc, argv);
    if (argc > 1 && strcmp(argv[1], "plan") == 0) /* ecodrive-bench plan: only `run` with its plan */
        return plan_bench() < 0;
    if (argc > 1 && strcmp(argv[1], "scores") == 0) /* ecodrive-bench scores: leaderboard and export */
        return scores_bench() != 0;
    if (argc > 2 && strcmp(argv[1], "scores-pg") == 0) /* ecodrive-bench scores-pg URI: bench/scores_pg_bench.sh */
        return scores_pg_bench(argv[2]) != 0;
    if (argc > 1 && strcmp(argv[1], "batch") == 0) /* ecodrive-bench batch: batch, fine step, frontier */
        return batch_bench() != 0;
    if (argc > 1 && strcmp(argv[1], "optimize") == 0) /* ecodrive-bench optimize: the plan and its re-plans */
        return optimize_bench() != 0;
    if (argc > 1 && strcmp(argv[1], "coach") == 0) /* ecodrive-bench coach: coach over 500 stored runs */
        return coach_bench() != 0;
    if (argc > 1 && strcmp(argv[1], "ui") == 0) /* ecodrive-bench ui: frames, the loop, re-plans in it */
        return ui_bench() != 0;
    bench_steps(1);
    bench_steps(8);
    bench_realtime();
    optimize_bench();
    scores_bench();
    plan_bench();
    ui_bench();
    batch_bench();
    coach_bench();
    return 0;
}
