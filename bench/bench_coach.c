/* bench_coach.c — coach of one driver over 500 stored runs (see bench_coach.h). */
#include "bench_coach.h"
#include "bench_util.h"

#include "../scores/coach_store.h"
#include "../src/driver.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#define COACH_BENCH_RUNS 500

static double time_coach(Store *st, int jobs, int *coached, double *gap, double *cpu)
{
    double c0 = bench_cpu_s();
    CoachQuery q = {"Bench", NULL, NULL, jobs};
    CoachReport r;
    EdError err;
    double t = bench_wall_s();
    if (coach_store_driver(st, &q, &r, &err) < 0) {
        fprintf(stderr, "coach_bench: %s\n", err.msg);
        return -1;
    }
    t = bench_wall_s() - t;
    *cpu = bench_cpu_s() - c0;
    *coached = r.ncoached;
    *gap = r.gap_l_per_run;
    coach_report_free(&r);
    return t;
}

int coach_bench(void)
{
    char dir[] = "/tmp/ecodrive-coach-bench-XXXXXX", db[256];
    if (bench_tmpdir(dir, "coach_bench", "coach.db", db, sizeof db) < 0)
        return -1;
    int rc = -1;
    Store *st = NULL;
    Line l;
    Stock sk;
    EdError err;
    memset(&l, 0, sizeof l);
    if (line_load(&l, "lines/demo", &err) < 0 || stock_load(&sk, "stock/592", &err) < 0 || store_open(&st, db, &err) < 0) {
        fprintf(stderr, "coach_bench: %s:%d: %s\n", err.file, err.line, err.msg);
        goto out;
    }
    SimOptions o;
    char why[200];
    sim_options_default(&o);
    sim_options_stock_effects(&o, &sk, why, sizeof why);
    Sim sim;
    if (sim_init(&sim, &l, &sk, &o, &err) < 0)
        goto out;
    double t0 = bench_wall_s();
    for (int i = 0; i < COACH_BENCH_RUNS; i++) {
        DriverParams p;
        driver_defaults(&p, i % 5 == 4 ? DRIVER_FLATOUT : DRIVER_COAST);
        if (p.kind == DRIVER_COAST)
            p.f = 0.80 + 0.15 * (i % 16) / 15.0;
        p.decel_ms2 = 0.4 + 0.4 * (i % 9) / 8.0;
        DriverCtl dc;
        Controller c = driver_controller(&dc, &p);
        RunTrace tr = {0};
        sim_reset(&sim);
        SimStatus s = sim_run(&sim, &c, trace_codec_row, &tr);
        RunRecord r;
        if (record_from_sim(&r, &sim, "Bench", MODE_DRIVER_MODEL, s == SIM_FINISHED ? RUN_FINISHED : RUN_STALLED,
                                  &tr, &err) < 0 ||
            store_add_run(st, &r, &err) < 0) {
            fprintf(stderr, "coach_bench: %s\n", err.msg);
            record_free(&r);
            sim_free(&sim);
            goto out;
        }
        record_free(&r);
    }
    sim_free(&sim);
    printf("coach    %d runs of one driver on demo stored in %.2f s\n", COACH_BENCH_RUNS, bench_wall_s() - t0);
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int n;
    double gap;
    double c1, c2, c3;
    double first = time_coach(st, 0, &n, &gap, &c1);
    double again = time_coach(st, 0, &n, &gap, &c2);
    double one = time_coach(st, 1, &n, &gap, &c3);
    if (first < 0 || again < 0 || one < 0)
        goto out;
    printf("coach    coach Bench over %d runs (re-simulation included): %.2f s with %ld threads (the plan computed), "
           "%.2f s (the plan cached), %.2f s with 1 thread; gap to the plan %.2f l a run (target <= 2 s)\n"
           "coach    CPU time of those: %.2f s, %.2f s, %.2f s (CPU over wall above 1: the threads ran side by side)\n",
           n, first, cores, again, one, gap, c1, c2, c3);
    rc = 0;
out:
    store_close(st);
    line_free(&l);
    if (bench_rmtree(dir, "coach_bench") < 0)
        rc = -1;
    return rc;
}
