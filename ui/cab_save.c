/* cab_save.c — a long route saved and resumed (issue 15): the cab's state to a file, and back.
 * No curses. */
#include "cab.h"

#include "../src/outfile.h"
#include "../scores/store.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define SAVE_MAGIC "ecodrive-saved-run 1\n"
#define SAVE_MAX_ARGS 256

/* The cab's part of the state (the engine's is sim_save_state's). */
#define CAB_SAVED(X) \
    X(notch) X(owed_s) X(comp_idx) X(row_open) X(seen_events) X(rows_dropped) X(nrows) X(nlog) X(part_from) \
    X(part_to) X(replans)

const char *cab_saved_dir(char *buf, size_t n)
{
    char d[400];
    if (!cab_aborted_dir(d, sizeof d))
        return NULL;
    int w = snprintf(buf, n, "%s/saved", d);
    if (w < 0 || (size_t)w >= n || (mkdir(buf, 0755) < 0 && errno != EEXIST))
        return NULL;
    return buf;
}

/* A new file for a save of line id in dir: LINE-YYYYmmdd-HHMMSS.run, -2, -3 … when taken. */
static int new_save_path(char *path, size_t n, const char *dir, const char *id)
{
    char stamp[32];
    time_t now = time(NULL);
    struct tm tm;
    localtime_r(&now, &tm);
    strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    struct stat sb;
    for (int k = 1; k < 1000; k++) {
        int w = k == 1 ? snprintf(path, n, "%s/%.100s-%s.run", dir, id, stamp)
                       : snprintf(path, n, "%s/%.100s-%s-%d.run", dir, id, stamp, k);
        if (w < 0 || (size_t)w >= n)
            return -1;
        if (stat(path, &sb) < 0 && errno == ENOENT)
            return 0;
    }
    return -1;
}

int cab_save(Cab *c, EdError *err)
{
    const Sim *s = &c->sim;
    char dir[512], path[600];
    if (c->resume_path[0])
        snprintf(path, sizeof path, "%s", c->resume_path);
    else if (!cab_saved_dir(dir, sizeof dir) || new_save_path(path, sizeof path, dir, s->m.line->id) < 0)
        return ed_fail(err, "", 0, "no directory to save the run in ($XDG_DATA_HOME/ecodrive/saved)");
    for (int i = 1; i < c->argc; i++)
        if (strchr(c->argv[i], '\n'))
            return ed_fail(err, "", 0, "an argument of the command line holds a newline: the run cannot be saved");
    OutFile o;
    if (outfile_open(&o, path) < 0)
        return ed_fail(err, path, 0, "cannot write: %s", strerror(errno));
    char lh[17], sh[17];
    store_hash_hex(s->m.line->hash, lh);
    store_hash_hex(s->m.stock->hash, sh);
    fprintf(o.fp, SAVE_MAGIC "line_hash %s\nstock_hash %s\n", lh, sh);
    for (int i = 1; i < c->argc; i++)
        fprintf(o.fp, "arg %s\n", c->argv[i]);
    fputs("state\n", o.fp);
    int ok = sim_save_state(s, o.fp) == 0;
#define PUT(f) ok = ok && fwrite(&c->f, sizeof c->f, 1, o.fp) == 1;
    CAB_SAVED(PUT)
#undef PUT
    ok = ok && (c->nrows == 0 || fwrite(c->rows, sizeof *c->rows, (size_t)c->nrows, o.fp) == (size_t)c->nrows);
    ok = ok && (c->nlog == 0 || fwrite(c->log, sizeof *c->log, (size_t)c->nlog, o.fp) == (size_t)c->nlog);
    if (!ok) {
        int e = errno;
        outfile_abort(&o);
        return ed_fail(err, path, 0, "cannot write: %s", strerror(e));
    }
    if (outfile_close(&o) < 0)
        return ed_fail(err, path, 0, "cannot write: %s", strerror(errno));
    snprintf(c->save_path, sizeof c->save_path, "%.500s", path);
    return 0;
}

int cab_saved_newest(char *path, size_t n)
{
    char dir[512];
    if (!cab_saved_dir(dir, sizeof dir))
        return -1;
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    struct dirent *e;
    double best = -INFINITY;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".run") != 0)
            continue;
        char p[800];
        struct stat sb;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (stat(p, &sb) < 0 || !S_ISREG(sb.st_mode))
            continue;
        double t = sb.st_mtim.tv_sec + sb.st_mtim.tv_nsec * 1e-9;
        if (t > best && strlen(p) < n) {
            best = t;
            snprintf(path, n, "%s", p);
        }
    }
    closedir(d);
    return isfinite(best) ? 0 : -1;
}

void cab_saved_args_free(CabSavedArgs *a)
{
    for (int i = 0; i < a->argc; i++)
        free(a->argv[i]);
    free(a->argv);
    memset(a, 0, sizeof *a);
}

/* Read the header of a saved run from fp: the hashes and the arguments; stops after "state".
 * *lineno is the last line read. */
static int read_header(FILE *fp, const char *path, CabSavedArgs *a, int *lineno, EdError *err)
{
    memset(a, 0, sizeof *a);
    char buf[4200];
    *lineno = 0;
    if (!fgets(buf, sizeof buf, fp) || strcmp(buf, SAVE_MAGIC) != 0)
        return ed_fail(err, path, 1, "not a saved ecodrive run (expected \"%.20s\")", SAVE_MAGIC);
    *lineno = 1;
    if (!(a->argv = calloc(SAVE_MAX_ARGS + 2, sizeof *a->argv)) || !(a->argv[0] = strdup("drive")))
        return ed_fail(err, path, 1, "out of memory");
    a->argc = 1;
    for (;;) {
        if (!fgets(buf, sizeof buf, fp)) {
            cab_saved_args_free(a);
            return ed_fail(err, path, *lineno + 1, "cut short before the state");
        }
        ++*lineno;
        size_t len = strlen(buf);
        if (len == 0 || buf[len - 1] != '\n') {
            cab_saved_args_free(a);
            return ed_fail(err, path, *lineno, "a line too long or cut short");
        }
        buf[len - 1] = 0;
        if (strcmp(buf, "state") == 0)
            break;
        int bad = 0;
        if (strncmp(buf, "line_hash ", 10) == 0 && strlen(buf + 10) == 16)
            memcpy(a->line_hash, buf + 10, 17);
        else if (strncmp(buf, "stock_hash ", 11) == 0 && strlen(buf + 11) == 16)
            memcpy(a->stock_hash, buf + 11, 17);
        else if (strncmp(buf, "arg ", 4) == 0 && a->argc <= SAVE_MAX_ARGS)
            bad = !(a->argv[a->argc++] = strdup(buf + 4));
        else
            bad = 1;
        if (bad) {
            cab_saved_args_free(a);
            return ed_fail(err, path, *lineno, "expected line_hash, stock_hash, arg or state: \"%.40s\"", buf);
        }
    }
    if (!a->line_hash[0] || !a->stock_hash[0]) {
        cab_saved_args_free(a);
        return ed_fail(err, path, *lineno, "no line_hash or stock_hash before the state");
    }
    return 0;
}

int cab_saved_args(const char *path, CabSavedArgs *a, EdError *err)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ed_fail(err, path, 0, "cannot read: %s", strerror(errno));
    int lineno, rc = read_header(fp, path, a, &lineno, err);
    fclose(fp);
    return rc;
}

int cab_resume(Cab *c, const char *path, EdError *err)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ed_fail(err, path, 0, "cannot read: %s", strerror(errno));
    CabSavedArgs a;
    int lineno;
    if (read_header(fp, path, &a, &lineno, err) < 0) {
        fclose(fp);
        return -1;
    }
    char lh[17], sh[17];
    store_hash_hex(c->sim.m.line->hash, lh);
    store_hash_hex(c->sim.m.stock->hash, sh);
    int same = strcmp(lh, a.line_hash) == 0 && strcmp(sh, a.stock_hash) == 0;
    cab_saved_args_free(&a);
    if (!same) {
        fclose(fp);
        return ed_fail(err, path, 2, "the line or the stock has changed since the run was saved: it cannot go on");
    }
    char why[160];
    Cab *cs = calloc(1, sizeof *cs); /* what the file says, checked before any of it is taken */
    int ok = cs != NULL;
    if (!ok)
        snprintf(why, sizeof why, "out of memory");
    ok = ok && sim_load_state(&c->sim, fp, why, sizeof why) == 0;
    int got = ok;
#define GET(f) got = got && fread(&cs->f, sizeof cs->f, 1, fp) == 1;
    CAB_SAVED(GET)
#undef GET
    if (ok && (!got || cs->nrows < 0 || cs->nrows > 50000000 || cs->nlog < 0 || cs->nlog > CAB_LOG || cs->comp_idx < 0
               || cs->comp_idx >= CAB_NCOMP || cs->part_from != c->part_from || cs->part_to != c->part_to
               || cs->seen_events < 0 || cs->seen_events > c->sim.nevents)) {
        ok = 0;
        snprintf(why, sizeof why, "the cab's state is cut short or out of range");
    }
    if (ok && cs->nrows > c->caprows) {
        SimRow *r = realloc(c->rows, (size_t)cs->nrows * sizeof *r);
        if (r) {
            c->rows = r;
            c->caprows = cs->nrows;
        } else {
            ok = 0;
            snprintf(why, sizeof why, "out of memory");
        }
    }
    if (ok && ((cs->nrows > 0 && fread(c->rows, sizeof *c->rows, (size_t)cs->nrows, fp) != (size_t)cs->nrows)
               || (cs->nlog > 0 && fread(c->log, sizeof *c->log, (size_t)cs->nlog, fp) != (size_t)cs->nlog))) {
        ok = 0;
        snprintf(why, sizeof why, "the rows or the log are cut short");
    }
    fclose(fp);
    if (ok) {
#define SET(f) c->f = cs->f;
        CAB_SAVED(SET)
#undef SET
        for (int i = 0; i < c->nlog; i++)
            c->log[i].text[CAB_MSG - 1] = 0;
        c->pv_ok = 0;
    }
    free(cs);
    if (!ok)
        return ed_fail(err, path, lineno + 1, "%s", why);
    snprintf(c->resume_path, sizeof c->resume_path, "%.500s", path);
    return 0;
}
