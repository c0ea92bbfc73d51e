/* cab_save.c — a long route saved and resumed (issue 15): the cab's state to a file, and back.
 * No curses. */
#include "cab_save.h"

#include "../src/fnv.h"
#include "../src/outfile.h"
#include "../scores/store.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define SAVE_MAGIC "ecodrive-saved-run 2\n"
#define SAVE_MAGIC_OLD "ecodrive-saved-run 1\n"
#define SAVE_MAX_ARGS 256
#define SAVE_MAX_BYTES (1024L * 1024 * 1024) /* a 10 000 km line's rows are ~15 MB */
#define SAVE_SUM_LEN 21                       /* the trailer: "sum " 16 hex digits "\n" */

/* The options of drive a save may carry: what says which run it is (line, stock, model, part,
 * driver, pace).  Where the run's outputs go (--db, --trace) is the resuming command's to say,
 * never the file's (issue 28): a header naming another store or a file to overwrite is refused. */
static const struct { const char *name; int value; } save_opts[] = {
    {"line", 1}, {"stock", 1}, {"dx", 1}, {"nx", 1}, {"effect", 1}, {"no-effect", 1},
    {"from", 1}, {"to", 1}, {"driver", 1}, {"time", 1},
};

/* arg as an option a save may carry: 1 (and *value when its value is the next argument),
 * 0 when it is not one. */
static int save_opt(const char *arg, int *value)
{
    *value = 0;
    if (strncmp(arg, "--", 2) != 0)
        return 0;
    const char *name = arg + 2, *eq = strchr(name, '=');
    size_t len = eq ? (size_t)(eq - name) : strlen(name);
    for (size_t i = 0; i < sizeof save_opts / sizeof *save_opts; i++)
        if (strlen(save_opts[i].name) == len && strncmp(save_opts[i].name, name, len) == 0) {
            *value = save_opts[i].value && !eq;
            return 1;
        }
    return 0;
}

/* The cab's part of the state (the engine's is sim_save_state's). */
#define CAB_SAVED(X, X_RUN) CAB_RUN_SAVED(X_RUN) X(das.replans)

const char *cab_saved_dir(char *buf, size_t n)
{
    char d[400];
    if (!cab_aborted_dir(d, sizeof d))
        return NULL;
    int w = snprintf(buf, n, "%s/saved", d);
    if (w < 0 || (size_t)w >= n || (mkdir(buf, 0700) < 0 && errno != EEXIST))
        return NULL;
    struct stat sb; /* the user's own directory, not a link to someone else's */
    if (lstat(buf, &sb) < 0 || !S_ISDIR(sb.st_mode) || sb.st_uid != geteuid())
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
    const Sim *s = &c->run.sim;
    char dir[512], path[600];
    if (c->resume_path[0])
        snprintf(path, sizeof path, "%s", c->resume_path);
    else if (!cab_saved_dir(dir, sizeof dir) || new_save_path(path, sizeof path, dir, s->m.line->id) < 0)
        return ed_fail(err, "", 0, "no directory to save the run in ($XDG_DATA_HOME/ecodrive/saved)");
    for (int i = 1; i < c->argc; i++)
        if (strchr(c->argv[i], '\n'))
            return ed_fail(err, "", 0, "an argument of the command line holds a newline: the run cannot be saved");
    /* the whole save in memory first: its checksum (FNV-1a 64 of every byte) ends it */
    char *mem = NULL;
    size_t memlen = 0;
    FILE *m = open_memstream(&mem, &memlen);
    if (!m)
        return ed_fail(err, path, 0, "out of memory");
    char lh[17], sh[17];
    text_hash_hex(s->m.line->hash, lh);
    text_hash_hex(s->m.stock->hash, sh);
    fprintf(m, SAVE_MAGIC "line_hash %s\nstock_hash %s\n", lh, sh);
    for (int i = 1; i < c->argc; i++) {
        int value;
        if (!save_opt(c->argv[i], &value)) { /* --db, --trace: the resuming command's */
            i += c->argv[i][0] == '-' && !strchr(c->argv[i], '=') && i + 1 < c->argc;
            continue;
        }
        fprintf(m, "arg %s\n", c->argv[i]);
        if (value && i + 1 < c->argc)
            fprintf(m, "arg %s\n", c->argv[++i]);
    }
    fputs("state\n", m);
    int ok = sim_save_state(s, m) == 0;
#define PUT(f) ok = ok && fwrite(&c->f, sizeof c->f, 1, m) == 1;
#define PUT_RUN(f) PUT(run.f)
    CAB_SAVED(PUT, PUT_RUN)
#undef PUT_RUN
#undef PUT
    ok = ok && (c->run.nrows == 0 || fwrite(c->run.rows, sizeof *c->run.rows, (size_t)c->run.nrows, m) == (size_t)c->run.nrows);
    ok = ok && (c->run.nlog == 0 || fwrite(c->run.log, sizeof *c->run.log, (size_t)c->run.nlog, m) == (size_t)c->run.nlog);
    /* what the advisory showed so far (a save without it, by an older ecodrive, resumes without) */
    uint64_t shown = c->das.shown.failed ? 0 : c->das.shown.len;
    ok = ok && fwrite(&shown, sizeof shown, 1, m) == 1 && (shown == 0 || fwrite(c->das.shown.buf, 1, shown, m) == shown);
    ok = fclose(m) == 0 && ok;
    if (!ok) {
        free(mem);
        return ed_fail(err, path, 0, "out of memory");
    }
    char sum[SAVE_SUM_LEN + 1];
    snprintf(sum, sizeof sum, "sum %016llx\n", (unsigned long long)ed_fnv1a(ED_FNV_OFFSET, mem, memlen));
    OutFile o;
    if (outfile_open(&o, path) < 0) {
        free(mem);
        return ed_fail(err, path, 0, "cannot write: %s", outfile_error(&o));
    }
    ok = fwrite(mem, 1, memlen, o.fp) == memlen && fputs(sum, o.fp) != EOF;
    free(mem);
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
        if (lstat(p, &sb) < 0 || !S_ISREG(sb.st_mode) || sb.st_uid != geteuid())
            continue; /* a link (into another directory), a FIFO, someone else's file: never resumed */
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
    int expect_value = 0; /* the last arg was an option whose value is the next */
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
        else if (strncmp(buf, "arg ", 4) == 0 && a->argc <= SAVE_MAX_ARGS) {
            int value;
            if (!expect_value && !save_opt(buf + 4, &value)) {
                cab_saved_args_free(a);
                return ed_fail(err, path, *lineno,
                               "\"%.40s\" is not an option a saved run may carry (only --line, --stock, --dx, --nx, "
                               "--effect, --no-effect, --from, --to, --driver, --time; --db and --trace are the "
                               "resuming command's)",
                               buf + 4);
            }
            expect_value = expect_value ? 0 : value;
            bad = !(a->argv[a->argc++] = strdup(buf + 4));
        } else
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

/* The cab's fields of a save (cs) against the cab c it is to go on in: in range, finite. */
static int cab_saved_check(const Cab *c, const Cab *cs, char *why, size_t n)
{
    double bmax = c->run.sim.m.stock->brake_max_position;
    if (!(isfinite(cs->run.notch) && cs->run.notch >= -bmax && cs->run.notch <= STOCK_NOTCHES))
        return snprintf(why, n, "the cab's notch %g is outside %g … %d", cs->run.notch, -bmax, STOCK_NOTCHES), -1;
    if (!(isfinite(cs->run.owed_s) && fabs(cs->run.owed_s) <= 86400))
        return snprintf(why, n, "the cab's owed time %g s is out of range", cs->run.owed_s), -1;
    if ((cs->run.row_open != 0 && cs->run.row_open != 1) || cs->run.rows_dropped < 0 || cs->das.replans < 0)
        return snprintf(why, n, "the cab's row_open, rows_dropped or replans is out of range"), -1;
    return 0;
}

/* The saved run at path whole, its checksum checked: a regular file of the user's own (a link,
 * a FIFO or a device refused without blocking), at most SAVE_MAX_BYTES.  Returns a stream over
 * the content (the trailer cut off; *mem to free after fclose), or NULL with err. */
static FILE *open_save(const char *path, char **mem, EdError *err)
{
    *mem = NULL;
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ELOOP)
            return ed_fail(err, path, 0, "a symbolic link: a saved run is read only from the file itself"), NULL;
        return ed_fail(err, path, 0, "cannot read: %s", strerror(errno)), NULL;
    }
    struct stat sb;
    if (fstat(fd, &sb) < 0 || !S_ISREG(sb.st_mode) || sb.st_uid != geteuid() || sb.st_size > SAVE_MAX_BYTES) {
        close(fd);
        return ed_fail(err, path, 0, "not a regular file of yours of at most %ld bytes", SAVE_MAX_BYTES), NULL;
    }
    size_t len = (size_t)sb.st_size, got = 0;
    char *buf = malloc(len + 1);
    if (!buf) {
        close(fd);
        return ed_fail(err, path, 0, "out of memory"), NULL;
    }
    while (got < len) {
        ssize_t r = read(fd, buf + got, len - got);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            break;
        got += (size_t)r;
    }
    close(fd);
    buf[got] = 0;
    if (got >= strlen(SAVE_MAGIC_OLD) && memcmp(buf, SAVE_MAGIC_OLD, strlen(SAVE_MAGIC_OLD)) == 0) {
        free(buf);
        return ed_fail(err, path, 1, "saved by an older ecodrive (no checksum): it cannot go on"), NULL;
    }
    if (got < strlen(SAVE_MAGIC) || memcmp(buf, SAVE_MAGIC, strlen(SAVE_MAGIC)) != 0) {
        free(buf);
        return ed_fail(err, path, 1, "not a saved ecodrive run (expected \"%.20s\")", SAVE_MAGIC), NULL;
    }
    unsigned long long want = 0;
    char tail[SAVE_SUM_LEN + 1] = "";
    if (got > SAVE_SUM_LEN)
        memcpy(tail, buf + got - SAVE_SUM_LEN, SAVE_SUM_LEN);
    int n = 0;
    if (got <= SAVE_SUM_LEN || sscanf(tail, "sum %16llx\n%n", &want, &n) != 1 || n != SAVE_SUM_LEN
        || ed_fnv1a(ED_FNV_OFFSET, buf, got - SAVE_SUM_LEN) != want) {
        free(buf);
        return ed_fail(err, path, 0,
                       "its checksum does not match its content (cut short, or changed since it was saved): it "
                       "cannot go on"),
               NULL;
    }
    FILE *fp = fmemopen(buf, got - SAVE_SUM_LEN, "rb");
    if (!fp) {
        free(buf);
        return ed_fail(err, path, 0, "out of memory"), NULL;
    }
    *mem = buf;
    return fp;
}

int cab_saved_args(const char *path, CabSavedArgs *a, EdError *err)
{
    char *mem;
    memset(a, 0, sizeof *a);
    FILE *fp = open_save(path, &mem, err);
    if (!fp)
        return -1;
    int lineno, rc = read_header(fp, path, a, &lineno, err);
    fclose(fp);
    free(mem);
    return rc;
}

/* cab_resume's header: the save opened (into *mem) and its header read; it must be of this
 * line and stock.  NULL with *err set when not. */
static FILE *resume_open(const Cab *c, const char *path, char **mem, int *lineno, EdError *err)
{
    FILE *fp = open_save(path, mem, err);
    if (!fp)
        return NULL;
    CabSavedArgs a;
    if (read_header(fp, path, &a, lineno, err) < 0) {
        fclose(fp);
        free(*mem);
        return NULL;
    }
    char lh[17], sh[17];
    text_hash_hex(c->run.sim.m.line->hash, lh);
    text_hash_hex(c->run.sim.m.stock->hash, sh);
    int same = strcmp(lh, a.line_hash) == 0 && strcmp(sh, a.stock_hash) == 0;
    cab_saved_args_free(&a);
    if (!same) {
        fclose(fp);
        free(*mem);
        ed_fail(err, path, 2, "the line or the stock has changed since the run was saved: it cannot go on");
        return NULL;
    }
    return fp;
}

/* The run's state (into c's run, as before) and the cab's saved fields (into cs), each in range
 * and consistent with c (cab_saved_check); -1 with why set when not. */
static int resume_fields(Cab *c, Cab *cs, FILE *fp, char *why, size_t whyn)
{
    if (cab_run_load_state(&c->run, fp, why, whyn) != 0)
        return -1;
    int got = 1;
#define GET(f) got = got && fread(&cs->f, sizeof cs->f, 1, fp) == 1;
#define GET_RUN(f) GET(run.f)
    CAB_SAVED(GET, GET_RUN)
#undef GET_RUN
#undef GET
    if (!got || cs->run.nrows < 0 || cs->run.nrows > 50000000 || cs->run.nlog < 0 || cs->run.nlog > CAB_LOG || cs->run.comp_idx < 0
        || cs->run.comp_idx >= CAB_NCOMP || cs->run.part_from != c->run.part_from || cs->run.part_to != c->run.part_to
        || cs->run.seen_events < 0 || cs->run.seen_events > c->run.sim.nevents) {
        snprintf(why, whyn, "the cab's state is cut short or out of range");
        return -1;
    }
    return cab_saved_check(c, cs, why, whyn) < 0 ? -1 : 0;
}

/* The rows and the log lines (into cs), no more rows than the rest of the file holds: a forged
 * count is not an allocation; -1 with why set when they are cut short. */
static int resume_rows(const Cab *c, Cab *cs, FILE *fp, char *why, size_t whyn)
{
    long at = ftell(fp), end = -1;
    if (at >= 0 && fseek(fp, 0, SEEK_END) == 0) /* the save is read into memory (open_save): seekable */
        end = ftell(fp);
    if (at >= 0 && fseek(fp, at, SEEK_SET) != 0)
        end = -1;
    if (at < 0 || end < at || (double)cs->run.nrows * sizeof *c->run.rows > (double)(end - at)) {
        snprintf(why, whyn, "the rows or the log are cut short");
        return -1;
    }
    if (cs->run.nrows > 0 && !(cs->run.rows = malloc((size_t)cs->run.nrows * sizeof *cs->run.rows))) {
        snprintf(why, whyn, "out of memory");
        return -1;
    }
    if ((cs->run.nrows > 0 && fread(cs->run.rows, sizeof *cs->run.rows, (size_t)cs->run.nrows, fp) != (size_t)cs->run.nrows)
        || (cs->run.nlog > 0 && fread(cs->run.log, sizeof *cs->run.log, (size_t)cs->run.nlog, fp) != (size_t)cs->run.nlog)) {
        snprintf(why, whyn, "the rows or the log are cut short");
        return -1;
    }
    return 0;
}

/* What the advisory showed (*shown bytes into *buf), when the save has it; -1 with why set when
 * it is out of range or cut short. */
static int resume_shown(FILE *fp, uint64_t *shown, unsigned char **buf, char *why, size_t whyn)
{
    if (fread(shown, sizeof *shown, 1, fp) != 1)
        return 0;
    if (*shown % STORE_ADVICE_REC != 0 || *shown > STORE_TRACE_MAX) {
        snprintf(why, whyn, "what the advisory showed is out of range");
        return -1;
    }
    if (*shown > 0 && (!(*buf = malloc((size_t)*shown)) || fread(*buf, 1, (size_t)*shown, fp) != *shown)) {
        snprintf(why, whyn, "what the advisory showed is cut short");
        return -1;
    }
    return 0;
}

/* Each row as the engine could have written it (sim_row_check), each log line in range. */
static int resume_check(const Cab *c, const Cab *cs, char *why, size_t whyn)
{
    for (int i = 0; i < cs->run.nrows; i++) {
        char bad[200];
        if (sim_row_check(&c->run.sim, &cs->run.rows[i], bad, sizeof bad) < 0) {
            snprintf(why, whyn, "row %d: %.140s", i + 1, bad);
            return -1;
        }
    }
    for (int i = 0; i < cs->run.nlog; i++) {
        const CabLogLine *g = &cs->run.log[i];
        if (g->severity < 0 || g->severity > 2 || !(isfinite(g->clock_s) && fabs(g->clock_s) < 1e8)
            || !memchr(g->text, 0, sizeof g->text)) {
            snprintf(why, whyn, "log line %d is out of range", i + 1);
            return -1;
        }
    }
    return 0;
}

/* Phases: the header (resume_open), then into a scratch Cab, checked before any of it is taken:
 * the fields (resume_fields), the rows and log (resume_rows), what the advisory showed
 * (resume_shown), the rows' and log's values (resume_check); then taken by their owners. */
int cab_resume(Cab *c, const char *path, EdError *err)
{
    char *mem;
    int lineno;
    FILE *fp = resume_open(c, path, &mem, &lineno, err);
    if (!fp)
        return -1;
    char why[160];
    Cab *cs = calloc(1, sizeof *cs); /* what the file says, checked before any of it is taken */
    int ok = cs != NULL;
    if (!ok)
        snprintf(why, sizeof why, "out of memory");
    ok = ok && resume_fields(c, cs, fp, why, sizeof why) == 0;
    ok = ok && resume_rows(c, cs, fp, why, sizeof why) == 0;
    uint64_t shown = 0;
    unsigned char *shown_buf = NULL;
    ok = ok && resume_shown(fp, &shown, &shown_buf, why, sizeof why) == 0;
    ok = ok && resume_check(c, cs, why, sizeof why) == 0;
    fclose(fp);
    free(mem);
    /* nothing of the file is taken unless all of it is good: the run's part (its fields, rows
     * and log: cab_run.c), the advisory's (its re-plans and what it showed: cab_advisory.c) */
    if (ok && cab_run_take_saved(&c->run, &cs->run) < 0) {
        ok = 0;
        snprintf(why, sizeof why, "out of memory");
    }
    if (ok) {
        cab_das_take_saved(&c->das, cs->das.replans, shown_buf, (size_t)shown);
        shown_buf = NULL;
    }
    if (cs)
        free(cs->run.rows);
    free(cs);
    free(shown_buf);
    if (!ok)
        return ed_fail(err, path, lineno + 1, "%s", why);
    snprintf(c->resume_path, sizeof c->resume_path, "%.500s", path);
    return 0;
}
