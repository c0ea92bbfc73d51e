/* bench_plan.c — `run` latency with the reference plan cached and not (see bench_plan.h). */
#include "bench_plan.h"
#include "bench_util.h"

#include "../scores/plan_cache.h"
#include "../scores/keep_run.h"
#include "../scores/score.h"
#include "../src/driver.h"
#include "../src/setup.h"
#include "../src/sim.h"

#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#define BP_LINE  "lines/valencia-cuenca"
#define BP_STOCK "stock/592"
#define BP_EXE   "build/rel/ecodrive"
#define BP_REPS  15

static double median(double *v, int n)
{
    bench_sort(v, n);
    return v[n / 2];
}

/* The phases of one `run --driver-model coast --driver … --db db` in process (ms). */
typedef struct Phases {
    double load_ms, init_ms, run_ms, score_ms, total_ms;
    int    hits, computed;
} Phases;

static int run_in_process(const char *db, ScorePlanCtx *pc, Phases *ph)
{
    double t0 = bench_wall_s();
    RunSetup rs;
    setup_defaults(&rs);
    rs.line_arg = BP_LINE;
    rs.stock_arg = BP_STOCK;
    if (setup_load(&rs) != ED_GO_ON)
        return -1;
    double t1 = bench_wall_s();
    Sim sim;
    EdError err;
    if (sim_init(&sim, &rs.line, &rs.stock, &rs.opt, &err) < 0) {
        setup_free(&rs);
        return -1;
    }
    double t2 = bench_wall_s();
    RunTrace rt = {0};
    driver_run(&sim, DRIVER_COAST, trace_codec_row, &rt);
    double t3 = bench_wall_s();
    KeepJob j = {.sim = &sim, .driver = "Bench", .mode = MODE_DRIVER_MODEL, .status = record_status_from_sim(&sim),
                 .trace = &rt, .db_path = db, .plan_fn = score_plan_optimizer, .plan_ctx = pc};
    KeptRun k;
    KeepOutcome rc = keep_run(&j, NULL, &k, &err);
    double t4 = bench_wall_s();
    trace_codec_free(&rt);
    if (rc >= 0)
        keep_run_free(&k);
    else
        fprintf(stderr, "plan_bench: %s:%d: %s\n", err.file, err.line, err.msg);
    sim_free(&sim);
    setup_free(&rs);
    double t5 = bench_wall_s();
    *ph = (Phases){1e3 * (t1 - t0), 1e3 * (t2 - t1), 1e3 * (t3 - t2), 1e3 * (t4 - t3), 1e3 * (t5 - t0),
                   pc->hits, pc->computed};
    return rc == 0 ? 0 : -1;
}

/* The peak memory of a child: ru_maxrss counts the parent's pages at fork/spawn (the child
 * starts in a copy of the parent's memory, and Linux keeps the high-water mark over exec), so
 * the bench re-executes itself as a small helper (plan_bench_helper) that forks the command
 * from its own small memory and reports the child's wall time and peak. */
int plan_bench_helper(int argc, char **argv)
{
    if (argc < 4)
        return 2;
    double t0 = bench_wall_s();
    pid_t pid = fork();
    if (pid < 0)
        return 2;
    if (pid == 0) {
        int fd = open("/dev/null", O_WRONLY);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
        }
        execv(argv[3], argv + 3);
        _exit(127);
    }
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) != pid)
        return 2;
    double ms = 1e3 * (bench_wall_s() - t0);
    FILE *f = fopen(argv[2], "w");
    if (!f)
        return 2;
    double cpu_ms = 1e3 * (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-3 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    fprintf(f, "%.6f %ld %d %.3f\n", ms, ru.ru_maxrss, WIFEXITED(status) ? WEXITSTATUS(status) : 128, cpu_ms);
    return fclose(f) == 0 ? 0 : 2;
}

int bench_command(char *const cmd[], double *ms, double *rss_mb)
{
    double cpu_ms;
    return bench_command_cpu(cmd, ms, rss_mb, &cpu_ms);
}

int bench_command_cpu(char *const cmd[], double *ms, double *rss_mb, double *cpu_ms)
{
    static char self[1024];
    if (!self[0]) {
        ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
        if (n <= 0)
            return -1;
        self[n] = 0;
    }
    char out[] = "/tmp/ecodrive-bench-out-XXXXXX";
    int ofd = mkstemp(out);
    if (ofd < 0)
        return -1;
    close(ofd);
    char *argv[32] = {self, "--plan-helper", out};
    int a = 3;
    for (int i = 0; cmd[i] && a < 31; i++)
        argv[a++] = cmd[i];
    argv[a] = NULL;
    pid_t pid;
    int rc = posix_spawn(&pid, self, NULL, NULL, argv, environ), status = 0;
    if (rc == 0 && waitpid(pid, &status, 0) != pid)
        rc = -1;
    long kb = 0;
    int code = -1;
    FILE *f = rc == 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? fopen(out, "r") : NULL;
    if (!f || fscanf(f, "%lf %ld %d %lf", ms, &kb, &code, cpu_ms) != 4)
        code = -1;
    if (f)
        fclose(f);
    unlink(out);
    *rss_mb = kb / 1024.0;
    return code == 0 ? 0 : -1;
}

/* `ecodrive run …` on valencia-cuenca (output to /dev/null) with XDG_CACHE_HOME=cache, through
 * the helper: wall ms and peak RSS (MB).  db NULL: not recorded.  0, or -1. */
static int run_command(const char *db, const char *cache, const char *dx, double *ms, double *rss_mb)
{
    if (setenv("XDG_CACHE_HOME", cache, 1) < 0)
        return -1;
    char *argv[20] = {BP_EXE, "run", "--line", BP_LINE, "--stock", BP_STOCK, "--driver-model", "coast"};
    int a = 8;
    if (db) { /* recorded: the store is the cache; else the file cache under XDG_CACHE_HOME */
        argv[a++] = "--driver";
        argv[a++] = "Bench";
        argv[a++] = "--db";
        argv[a++] = (char *)db;
    }
    if (dx) {
        argv[a++] = "--dx";
        argv[a++] = (char *)dx;
    }
    argv[a] = NULL;
    return bench_command(argv, ms, rss_mb);
}

int plan_bench(void)
{
    char dir[] = "/tmp/ecodrive-bench-plan-XXXXXX", db[256], cache[256];
    if (bench_tmpdir(dir, "plan_bench", "s.db", db, sizeof db) < 0)
        return -1;
    snprintf(cache, sizeof cache, "%s/cache", dir);
    int ret = 0;

    /* in process: phases, uncached (no_cache) then cached (the store's table, filled by the first) */
    Phases un[5], ca[BP_REPS];
    for (int i = 0; i < 5 && ret == 0; i++) {
        ScorePlanCtx pc = {.no_cache = 1};
        if (run_in_process(db, &pc, &un[i]) < 0)
            ret = -1;
    }
    ScorePlanCtx fill = {0};
    Phases first;
    if (ret == 0 && run_in_process(db, &fill, &first) < 0)
        ret = -1;
    for (int i = 0; i < BP_REPS && ret == 0; i++) {
        ScorePlanCtx pc = {0};
        if (run_in_process(db, &pc, &ca[i]) < 0 || pc.hits != 1 || pc.computed != 0)
            ret = -1;
    }
    if (ret == 0) {
        double v[5][BP_REPS];
        for (int i = 0; i < BP_REPS; i++) {
            v[0][i] = ca[i].load_ms;
            v[1][i] = ca[i].init_ms;
            v[2][i] = ca[i].run_ms;
            v[3][i] = ca[i].score_ms;
            v[4][i] = ca[i].total_ms;
        }
        double u[2][5];
        for (int i = 0; i < 5; i++) {
            u[0][i] = un[i].score_ms;
            u[1][i] = un[i].total_ms;
        }
        printf("run plan    valencia-cuenca coast --driver --db, in process (median of %d, ms): load %.2f, sim_init "
               "%.2f, run + trace rows %.2f, keep_run (store, reference, record) %.2f, total %.2f with the plan "
               "cached; uncached keep_run %.1f, total %.1f (median of 5)\n",
               BP_REPS, median(v[0], BP_REPS), median(v[1], BP_REPS), median(v[2], BP_REPS),
               median(v[3], BP_REPS), median(v[4], BP_REPS), median(u[0], 5), median(u[1], 5));
    }

    /* the whole command: recorded (the store is the cache) cached and uncached (a new store each
     * time), and not recorded (no --driver: the file cache) cached */
    double cm[BP_REPS], um[5], fm[BP_REPS], rss = 0, rss_c = 0, rss_f = 0;
    for (int i = 0; i < BP_REPS && ret == 0; i++)
        if (run_command(db, cache, NULL, &cm[i], &rss_c) < 0)
            ret = -1;
    for (int i = 0; i < 5 && ret == 0; i++) {
        char fresh[300];
        snprintf(fresh, sizeof fresh, "%s/fresh%d.db", dir, i);
        if (run_command(fresh, cache, NULL, &um[i], &rss) < 0)
            ret = -1;
    }
    double f0;
    if (ret == 0 && run_command(NULL, cache, NULL, &f0, &rss_f) < 0) /* fills the file cache */
        ret = -1;
    for (int i = 0; i < BP_REPS && ret == 0; i++)
        if (run_command(NULL, cache, NULL, &fm[i], &rss_f) < 0)
            ret = -1;
    double med_c = ret == 0 ? median(cm, BP_REPS) : 0;
    if (ret == 0)
        printf("run plan    `ecodrive run --line valencia-cuenca --driver-model coast --driver Bench --db F`: %.1f ms "
               "with the plan cached (median of %d, best %.1f; %.1f MB peak; target <= 30 ms), %.1f ms uncached "
               "(a new store each time, median of 5; %.1f MB); without --driver (file cache) %.1f ms cached, %.1f ms "
               "the first\n",
               med_c, BP_REPS, cm[0], rss_c, median(um, 5), rss, median(fm, BP_REPS), f0);

    /* --dx 0.001: the reference plan stays on the default grid; cached and not */
    double dms = 0, drss = 0, ums = 0, urss = 0;
    if (ret == 0) {
        char fresh[300];
        snprintf(fresh, sizeof fresh, "%s/dx.db", dir);
        if (run_command(fresh, cache, "0.001", &ums, &urss) < 0 || run_command(fresh, cache, "0.001", &dms, &drss) < 0)
            ret = -1;
        else
            printf("run plan    the same with --dx 0.001: %.2f s, %.0f MB peak with the plan cached; %.2f s, %.0f MB "
                   "uncached (the plan on the default grid: ≈ 0.2 s of it)\n",
                   dms / 1e3, drss, ums / 1e3, urss);
    }
    if (ret < 0)
        fprintf(stderr, "plan_bench: a run failed (run `make build/rel/ecodrive` first; from the top directory)\n");
    bench_rmtree(dir, "plan_bench");
    return ret < 0 ? -1 : med_c <= 30 ? 0 : 1;
}
