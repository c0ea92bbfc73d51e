/* bench_batch.c — see bench_batch.h. */
#include "bench_batch.h"

#include "bench_plan.h"
#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define BB_EXE  "build/rel/ecodrive"
#define BB_LINE "valencia-cuenca"

/* 200 scripts from tests/data/vc-fixed.csv, script i taking one notch off every ((i % 7) + 2)th
 * powered row from row i % 5 on (a cohort of drivers, each a little different). */
static int write_scripts(const char *dir)
{
    FILE *in = fopen("tests/data/vc-fixed.csv", "r");
    if (!in)
        return -1;
    char lines[600][64];
    int n = 0;
    while (n < 600 && fgets(lines[n], sizeof lines[n], in))
        n++;
    fclose(in);
    for (int i = 0; i < 200; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s/s%03d.csv", dir, i);
        FILE *f = fopen(path, "w");
        if (!f)
            return -1;
        int row = 0;
        for (int k = 0; k < n; k++) {
            double km;
            int notch;
            if (lines[k][0] != '#' && sscanf(lines[k], "%lf,%d", &km, &notch) == 2) {
                row++;
                if (notch > 1 && row >= i % 5 && row % (i % 7 + 2) == 0)
                    notch--;
                fprintf(f, "%.17g,%d\n", km, notch);
            } else {
                fputs(lines[k], f);
            }
        }
        if (fclose(f) != 0)
            return -1;
    }
    return 0;
}

static int write_jobs(const char *dir, const char *jobs)
{
    FILE *f = fopen(jobs, "w");
    if (!f)
        return -1;
    fprintf(f, "line,stock,script,driver_model,vt,coast_below,brake_rate,dx\n");
    for (int i = 0; i < 200; i++)
        fprintf(f, "%s,592,%s/s%03d.csv,,,,,\n", BB_LINE, dir, i);
    for (int k = 0; k < 200; k++) /* vt 0.75 … 0.95 × brake rate 0.30 … 0.75 m/s² */
        fprintf(f, "%s,592,,coast,%.4f,,%.3f,\n", BB_LINE, 0.75 + 0.2 * (k % 20) / 19.0, 0.30 + 0.05 * (k / 20));
    return fclose(f) == 0 ? 0 : -1;
}

/* Line `job` of the batch output in out against `run … --json` (argument string args): 1 equal. */
static int same_as_run(const char *out, int job, const char *args)
{
    char cmd[1024], want[64];
    snprintf(cmd, sizeof cmd, BB_EXE " run --line " BB_LINE " --stock 592 %s --json", args);
    FILE *p = popen(cmd, "r");
    static char a[1 << 16], b[1 << 16];
    if (!p || !fgets(a, sizeof a, p)) {
        if (p)
            pclose(p);
        return 0;
    }
    pclose(p);
    FILE *f = fopen(out, "r");
    if (!f)
        return 0;
    snprintf(want, sizeof want, "{\"job\":%d,\"error\":null,", job);
    int ok = 0;
    while (fgets(b, sizeof b, f))
        if (strncmp(b, want, strlen(want)) == 0) {
            ok = strcmp(b + strlen(want), a + 1) == 0;
            break;
        }
    fclose(f);
    return ok;
}

int batch_bench(void)
{
    char dir[] = "/tmp/ecodrive-bench-batch-XXXXXX", jobs[600], out[600], cache[600];
    if (bench_tmpdir(dir, "batch_bench", "jobs.csv", jobs, sizeof jobs) < 0)
        return -1;
    snprintf(out, sizeof out, "%s/out.jsonl", dir);
    snprintf(cache, sizeof cache, "%s/cache", dir);
    setenv("XDG_CACHE_HOME", cache, 1);
    if (write_scripts(dir) < 0 || write_jobs(dir, jobs) < 0) {
        fprintf(stderr, "batch_bench: cannot write the jobs in %s\n", dir);
        return -1;
    }
    double ms, rss, cpu, load[3] = {0, 0, 0};
    if (getloadavg(load, 3) < 1)
        load[0] = NAN;
    printf("batch       (load average %.1f on %ld cores: other work shares them; CPU times are this command's)\n", load[0],
           sysconf(_SC_NPROCESSORS_ONLN));
    char *cold[] = {BB_EXE, "batch", jobs, "--jobs", "2", NULL};
    if (bench_command_cpu(cold, &ms, &rss, &cpu) < 0) {
        fprintf(stderr, "batch_bench: ecodrive batch %s failed\n", jobs);
        return -1;
    }
    printf("batch       400 jobs on valencia-cuenca, --jobs 2, the reference plan not yet cached: %.0f ms "
           "(%.0f runs/s), CPU %.0f ms, peak %.1f MB\n", ms, 400e3 / ms, cpu, rss);
    double best[2] = {0, 0}, bcpu[2] = {0, 0};
    const char *nj[] = {"2", "1"};
    for (int k = 0; k < 2; k++) {
        double b = 1e30, brss = 0;
        for (int rep = 0; rep < 5; rep++) {
            char *cmd[] = {BB_EXE, "batch", jobs, "--jobs", (char *)nj[k], NULL};
            if (bench_command_cpu(cmd, &ms, &rss, &cpu) < 0)
                return -1;
            if (ms < b)
                b = ms, brss = rss, bcpu[k] = cpu;
        }
        best[k] = b;
        printf("batch       400 jobs (200 scripts + 200 coast drivers, swept vt and brake_rate), --jobs %s: %.0f ms, "
               "%.0f runs/s (best of 5; target >= 2000 on 2 cores, at least 500), CPU %.0f ms, peak %.1f MB\n",
               nj[k], b, 400e3 / b, bcpu[k], brss);
    }
    printf("batch       speed-up --jobs 2 over --jobs 1: %.2fx\n", best[1] / best[0]);
    /* what bounds it: the CPU a job takes (--jobs 1, start-up included) over the cores */
    printf("batch       bound: %.2f ms of CPU a job (--jobs 1), so 2 free cores give at most %.0f runs/s\n",
           bcpu[1] / 400, 2 * 400e3 / bcpu[1]);
    char cmd[1400];
    snprintf(cmd, sizeof cmd, BB_EXE " batch %s --jobs 2 > %s", jobs, out);
    if (system(cmd) == 0) {
        char a1[700];
        snprintf(a1, sizeof a1, "--script %s/s007.csv", dir);
        int ok1 = same_as_run(out, 8, a1);
        int ok2 = same_as_run(out, 400, "--driver-model coast --vt 0.95 --brake-rate 0.75");
        printf("batch       job 8 (a script) and job 400 (coast, vt 0.95, brake 0.75) against `run --json`: %s, %s\n",
               ok1 ? "the same to the last digit" : "DIFFERENT", ok2 ? "the same to the last digit" : "DIFFERENT");
    }
    /* the fine step against its target: steps / 1e7 s plus the start-up (the same run at Δx 0.1 km) */
    double ms0 = NAN, cpu0 = NAN;
    char *start[] = {BB_EXE, "run", "--line", BB_LINE, "--stock", "592", "--driver-model", "coast", "--nx", "1", NULL};
    for (int rep = 0; rep < 3; rep++)
        if (bench_command_cpu(start, &ms, &rss, &cpu) == 0 && !(ms >= ms0))
            ms0 = ms, cpu0 = cpu;
    char *fine[] = {BB_EXE, "run", "--line", BB_LINE, "--stock", "592", "--driver-model", "coast", "--dx", "0.001",
                    "--nx", "1", NULL};
    double fms = NAN, fcpu = NAN, frss = 0;
    for (int rep = 0; rep < 3; rep++)
        if (bench_command_cpu(fine, &ms, &rss, &cpu) == 0 && !(ms >= fms))
            fms = ms, fcpu = cpu, frss = rss;
    printf("fine step   run --dx 0.001 --nx 1 on valencia-cuenca (198 300 steps): %.0f ms (best of 3), CPU %.0f ms, "
           "peak %.1f MB; target steps/1e7 s + start-up = 19.8 + %.0f ms (the run at dx 0.1: CPU %.0f ms); <= 100 MB\n",
           fms, fcpu, frss, ms0, cpu0);
    for (int k = 0; k < 2; k++) {
        const char *line = k ? "cuenca-aranjuez" : BB_LINE;
        char *fr[] = {BB_EXE, "frontier", "--line", (char *)line, "--stock", "592", "--points", "10", NULL};
        if (bench_command_cpu(fr, &ms, &rss, &cpu) == 0)
            printf("frontier    %s, 10 points from -3 %% to +15 %%: %.0f ms, CPU %.0f ms, peak %.1f MB (target <= 5 s)\n",
                   line, ms, cpu, rss);
        else
            printf("frontier    %s: failed\n", line);
    }
    return bench_rmtree(dir, "batch_bench");
}
