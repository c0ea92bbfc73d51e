#include "harness.h"

#include "../../scores/score.h"
#include "../../scores/store.h"
#include "../../src/driver.h"
#include "../../src/mlog.h"
#include "../../src/script.h"
#include "../../src/sim.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char scratch[256];

const char *fuzz_scratch(void)
{
    if (!scratch[0]) {
        snprintf(scratch, sizeof scratch, "/tmp/ecodrive-fuzz-%ld", (long)getpid());
        char cmd[1400];
        snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s && cp -r lines/test-stop %s/line && cp -r stock/592 %s/stock",
                 scratch, scratch, scratch, scratch);
        if (system(cmd) != 0) {
            fprintf(stderr, "fuzz: cannot set up %s (run from the repository root)\n", scratch);
            abort();
        }
    }
    return scratch;
}

static void put(const char *path, const uint8_t *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        abort();
    if (n && fwrite(data, 1, n, f) != n)
        abort();
    fclose(f);
}

/* Replace one file of a scratch copy with data: dir is the copy (the scratch's sub, a copy
 * of pristine), path the file in it, orig the pristine file to restore() it from. */
static void put_one(char dir[300], char path[512], char orig[512], const char *sub, const char *pristine,
                    const char *file, const uint8_t *data, size_t n)
{
    snprintf(dir, 300, "%s/%s", fuzz_scratch(), sub);
    snprintf(path, 512, "%s/%s", dir, file);
    snprintf(orig, 512, "%s/%s", pristine, file);
    put(path, data, n);
}

/* Write data as the file name of the scratch directory; returns its path (valid until the next call). */
static const char *put_scratch(const char *name, const uint8_t *data, size_t n)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", fuzz_scratch(), name);
    put(path, data, n);
    return path;
}

/* copy a pristine file back after the iteration, so the next one starts clean */
static void restore(const char *dst, const char *src)
{
    FILE *in = fopen(src, "rb");
    if (!in) {
        remove(dst);
        return;
    }
    FILE *out = fopen(dst, "wb");
    char buf[8192];
    size_t k;
    while ((k = fread(buf, 1, sizeof buf, in)) > 0)
        fwrite(buf, 1, k, out);
    fclose(in);
    fclose(out);
}

/* 1: the reader took the input; 0: it refused it with a FILE:LINE message; -1: it refused it
 * without saying why (a bug: every refusal names the file and says what is wrong). */
static int verdict(int ok, const EdError *err)
{
    if (ok)
        return 1;
    return err->file[0] && err->msg[0] ? 0 : -1;
}

/* A run on l with st under the default options: controller c, or (NULL) the flatout driver. */
static void drive(const Line *l, const Stock *st, Controller *c)
{
    SimOptions o;
    sim_options_default(&o);
    Sim sim;
    EdError err;
    if (sim_init(&sim, l, st, &o, &err) == 0) {
        if (c)
            sim_run(&sim, c, NULL, NULL);
        else
            driver_run(&sim, DRIVER_FLATOUT, NULL, NULL);
        sim_free(&sim);
    }
}

/* One file of a line (is_line) or of the stock replaced by the input, loaded, and when it
 * loads, the flatout driver run on it (with the shipped stock, or the test-stop line). */
static int fuzz_dir(const uint8_t *data, size_t n, int is_line)
{
    static const char *const line_files[] = {"line.ini", "profile.csv", "speed.csv", "stations.csv",
                                             "curves.csv", "tunnels.csv", "heading.csv"};
    static const char *const stock_files[] = {"unit.ini", "traction.csv", "fuel.csv"};
    if (n < 1)
        return 0;
    char path[512], orig[512], dir[300];
    const char *file = is_line ? line_files[data[0] % 7] : stock_files[data[0] % 3];
    put_one(dir, path, orig, is_line ? "line" : "stock", is_line ? "lines/test-stop" : "stock/592", file, data + 1,
            n - 1);
    Line l = {0};
    Stock st;
    EdError err, other;
    int ok = is_line ? line_load(&l, dir, &err) == 0 : stock_load(&st, dir, &err) == 0;
    if (ok && (is_line ? stock_load(&st, "stock/592", &other) : line_load(&l, "lines/test-stop", &other)) == 0) {
        if (l.length_km <= 50)
            drive(&l, &st, NULL);
    }
    line_free(&l);
    restore(path, orig);
    return verdict(ok, &err);
}

int fuzz_line(const uint8_t *data, size_t n) { return fuzz_dir(data, n, 1); }
int fuzz_stock(const uint8_t *data, size_t n) { return fuzz_dir(data, n, 0); }

int fuzz_script(const uint8_t *data, size_t n)
{
    Script sc;
    EdError err;
    int ok = script_load(&sc, put_scratch("script.csv", data, n), 4, &err) == 0;
    if (ok) {
        Line l;
        Stock st;
        if (line_load(&l, "lines/test-stop", &err) == 0 && stock_load(&st, "stock/592", &err) == 0) {
            ScriptCtl ctl;
            Controller c = script_controller(&ctl, &sc);
            drive(&l, &st, &c);
            line_free(&l);
        }
        script_free(&sc);
    }
    return verdict(ok, &err);
}

int fuzz_log(const uint8_t *data, size_t n)
{
    Mlog lg;
    EdError err;
    int ok = mlog_load(&lg, put_scratch("log.csv", data, n), &err) == 0;
    if (ok)
        mlog_free(&lg);
    return verdict(ok, &err);
}

int fuzz_policy(const uint8_t *data, size_t n)
{
    ScorePolicy p;
    EdError err;
    return verdict(score_policy_load(&p, put_scratch("policy.ini", data, n), &err) == 0, &err);
}

int fuzz_import(const uint8_t *data, size_t n)
{
    static Store *trainer;
    char path[512];
    EdError err;
    if (!trainer) {
        snprintf(path, sizeof path, "%s/trainer.db", fuzz_scratch());
        if (store_open(&trainer, path, &err) < 0)
            abort();
    }
    const char *other = put_scratch("other.db", data, n);
    long added = 0, skipped = 0;
    int ok = store_import(trainer, other, &added, &skipped, &err) == 0;
    remove(other);
    return verdict(ok, &err);
}
