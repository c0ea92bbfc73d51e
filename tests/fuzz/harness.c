#include "harness.h"

#include "../../scores/pending.h"
#include "../../scores/score.h"
#include "../../scores/store.h"
#include "../../src/driver.h"
#include "../../src/mlog.h"
#include "../../src/script.h"
#include "../../src/fnv.h"
#include "../../src/sim.h"
#include "../../ui/cab_save.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char scratch[256];

/* at exit (a fuzzing run's end, or -runs=N done): the scratch goes, not left in /tmp */
static void scratch_gone(void)
{
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", scratch);
    if (system(cmd) != 0)
        fprintf(stderr, "fuzz: cannot remove %s\n", scratch);
}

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
        atexit(scratch_gone);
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
    int ok = import_store(trainer, other, &added, &skipped, &err) == 0;
    remove(other);
    return verdict(ok, &err);
}

/* ---- saved cab runs and pending runs (issue 28) ---- */

/* The cab on the default line and stock (lines/demo, stock/592), set up once. */
static RunSetup *saved_setup(void)
{
    static RunSetup rs;
    static int done;
    if (!done) {
        char xdg[400];
        snprintf(xdg, sizeof xdg, "%s/xdg", fuzz_scratch());
        setenv("XDG_DATA_HOME", xdg, 1);
        setenv("XDG_CACHE_HOME", xdg, 1);
        setup_defaults(&rs);
        if (setup_load(&rs) != ED_GO_ON)
            abort();
        done = 1;
    }
    return &rs;
}

int fuzz_saved_seed(uint8_t **out, size_t *n)
{
    RunSetup *rs = saved_setup();
    Cab c;
    EdError err;
    if (cab_init(&c, rs, &err) < 0)
        return -1;
    char *argv[] = {"drive", "--line", "demo", NULL};
    c.argc = 3;
    c.argv = argv;
    c.driver = "seed";
    cab_set_notch(&c.run, 6);
    for (int k = 0; k < 5; k++)
        cab_skip(&c);
    int rc = cab_save(&c, &err);
    FILE *f = rc == 0 ? fopen(c.save_path, "rb") : NULL;
    *out = NULL;
    *n = 0;
    if (f) {
        fseek(f, 0, SEEK_END);
        long len = ftell(f);
        fseek(f, 0, SEEK_SET);
        *out = malloc((size_t)len);
        if (*out && len > 21 && fread(*out, 1, (size_t)len, f) == (size_t)len)
            *n = (size_t)len - 21; /* without its checksum: the harness makes one */
        fclose(f);
        remove(c.save_path);
    }
    cab_free(&c);
    return *n ? 0 : -1;
}

int fuzz_saved(const uint8_t *data, size_t n)
{
    RunSetup *rs = saved_setup();
    char path[512];
    snprintf(path, sizeof path, "%s/fuzz.run", fuzz_scratch());
    FILE *f = fopen(path, "wb");
    if (!f || (n && fwrite(data, 1, n, f) != n))
        abort();
    /* the checksum the writer makes, so that the edits reach the checks behind it */
    fprintf(f, "sum %016llx\n", (unsigned long long)ed_fnv1a(ED_FNV_OFFSET, data, n));
    fclose(f);
    Cab c;
    EdError err;
    memset(&err, 0, sizeof err);
    if (cab_init(&c, rs, &err) < 0)
        abort();
    c.driver = "fuzz";
    c.db_path = NULL;
    int ok = cab_resume(&c, path, &err) == 0;
    if (ok) { /* what was taken drives on: the fields it reads are in range */
        cab_set_notch(&c.run, 6);
        for (int k = 0; k < 3 && c.run.phase == CAB_DRIVING; k++)
            cab_skip(&c);
        cab_set_notch(&c.run, -2);
        for (int k = 0; k < 3 && c.run.phase == CAB_DRIVING; k++)
            cab_skip(&c);
        const SimRow *r = sim_row(&c.run.sim);
        (void)r;
    }
    c.resume_path[0] = 0;
    cab_free(&c);
    remove(path);
    return verdict(ok, &err);
}

/* the files of dir removed (one level: dir/refused/ and its files too), dir kept */
static void empty_dir(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    while (d && (e = readdir(d))) {
        char p[1024];
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (unlink(p) != 0) { /* a directory: refused/ */
            DIR *sd = opendir(p);
            struct dirent *f;
            while (sd && (f = readdir(sd))) {
                char q[1400];
                snprintf(q, sizeof q, "%s/%s", p, f->d_name);
                if (strcmp(f->d_name, ".") && strcmp(f->d_name, ".."))
                    unlink(q);
            }
            if (sd)
                closedir(sd);
            rmdir(p);
        }
    }
    if (d)
        closedir(d);
}

static void copy_bytes(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb"), *out = in ? fopen(to, "wb") : NULL;
    char buf[65536];
    size_t k;
    if (!in || !out)
        abort();
    while ((k = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, k, out) != k)
            abort();
    fclose(in);
    if (fclose(out) != 0)
        abort();
}

/* Each input against a fresh store: a copy of one made once (its schema not made again per input),
 * the pending directory emptied in the process (no shell per input: a fork of a fuzzer's address
 * space is most of an input's time) */
int fuzz_pending(const uint8_t *data, size_t n)
{
    static char db[512], pend[560], tmpl[560];
    static int ready;
    char path[600], file[600];
    if (!ready) {
        snprintf(db, sizeof db, "%s/pend.db", fuzz_scratch());
        snprintf(pend, sizeof pend, "%s.pending", db);
        snprintf(tmpl, sizeof tmpl, "%s/pend-template.db", fuzz_scratch());
        Store *t;
        EdError terr;
        remove(tmpl);
        if (store_open(&t, tmpl, &terr) < 0)
            abort();
        store_close(t);
        mkdir(pend, 0700);
        ready = 1;
    }
    static const char *const sfx[] = {"-wal", "-shm"};
    for (int i = 0; i < 2; i++) {
        snprintf(path, sizeof path, "%s%s", db, sfx[i]);
        remove(path);
    }
    copy_bytes(tmpl, db);
    empty_dir(pend);
    snprintf(file, sizeof file, "%s/0123456789abcdef0123456789abcdef.json", pend);
    FILE *f = fopen(file, "wb");
    if (!f)
        abort();
    /* a record ending in } gets the checksum the writer makes (in place of one it has) */
    size_t body = n;
    const char *key = ",\"sum\":\"";
    size_t kl = strlen(key);
    if (body >= kl + 18 && memcmp(data + body - kl - 18, key, kl) == 0 && data[body - 1] == '}')
        body -= kl + 18 - 1; /* up to and with the } before the key (put back below) */
    if (body > 0 && data[body - 1] == '}') {
        uint64_t h = ed_fnv1a(ED_FNV_OFFSET, data, body - 1);
        h = ed_fnv1a(h, "}", 1);
        fwrite(data, 1, body - 1, f);
        fprintf(f, ",\"sum\":\"%016llx\"}", (unsigned long long)h);
    } else if (n) {
        fwrite(data, 1, n, f);
    }
    fclose(f);
    Store *st;
    EdError err;
    long drained = 0;
    char notice[2048] = "";
    if (pending_open_and_drain(&st, db, &drained, notice, sizeof notice, &err) < 0)
        abort();
    store_close(st);
    /* recorded, or refused with the reason said */
    if (drained == 1)
        return 1;
    return notice[0] && strstr(notice, "refused") ? 0 : -1;
}
