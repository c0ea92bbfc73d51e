/* ecodrive batch — many headless runs in one process, in parallel (docs/formats.md, issue 16).
 *
 * The jobs file is read and checked first (a bad row becomes that job's error); each line and
 * stock named is loaded once and shared, read-only, by the threads that run its jobs; the
 * score's reference plan is computed (or read from its cache) once per line, stock and options
 * and kept in memory for every job (plan_memo).  A job is run_job (run_job.h), the code of
 * `ecodrive run`, so its JSON is the same to the last digit.  Jobs are taken in order by
 * --jobs threads; each result is printed as soon as every job before it is, so the output is
 * in input order.  With --driver every run is recorded by keep_run under one lock, in one
 * store opened once for the batch (KeepStore): one store transaction per job, committed when
 * the job ends (killed half way, the jobs done are in the store). */
#include "commands.h"
#include "run_job.h"

#include "../csv.h"
#include "../jsonutil.h"
#include "../setup.h"
#include "../../scores/plan_cache.h"

#include <math.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static const char batch_help[] =
    "usage: ecodrive batch JOBS.csv [--jobs N] [--rows A-B] [--driver NAME [--db FILE]] [options]\n"
    "\n"
    "Runs every job of JOBS.csv (header line,stock,script,driver_model,vt,coast_below,\n"
    "brake_rate,dx; a cell left empty takes the default; a script or a driver_model, not\n"
    "both) and prints one JSON line per job in the order of the rows: the `run --json` keys\n"
    "plus job (the row number, 1 = the first job) and error (null, or FILE:LINE: message).\n"
    "A bad job is reported and the others still run.\n"
    "\n"
    "  --jobs N              threads (default: the number of cores)\n"
    "  --rows A-B            only jobs A … B (1 = the first; A- and -B too): a campaign split\n"
    "                        over machines or GNU parallel\n"
    "  --driver NAME         who drove: every run is scored and recorded in the store\n"
    "  --new-driver          NAME is a new driver although it looks like one in the store\n"
    "  --db FILE             score store, a file or postgresql://… (default $ECODRIVE_DB,\n"
    "                        else ~/.local/share/ecodrive/scores.db)\n"
    "  --policy FILE         scoring policy (default $ECODRIVE_POLICY, else scores/policy.ini)\n"
    "  --quiet               no progress line on stderr (shown only when stderr is a terminal)\n"
    "  --line, --stock, --dx the defaults of the empty cells; --nx, --effect, --no-effect\n"
    "                        apply to every job\n"
    "\n"
    "Exit status: 0 every job ran; 1 a job had bad data (the others ran); 2 bad arguments;\n"
    "3 a run could not be stored and is kept pending (see `ecodrive run --help`).\n";

#define BATCH_MAX_SETUPS 64
#define BATCH_MAX_PLANS  64

typedef struct BatchArgs {
    const char *jobs_arg, *rows_arg, *driver, *db_path, *policy_path;
    int         quiet, new_driver;
    long        nthreads, row_from, row_to;
} BatchArgs;

static int batch_jobs_opt(void *ctx, const char *arg)
{
    char *end;
    long v = strtol(arg, &end, 10);
    if (*end || v < 1 || v > 256) {
        fprintf(stderr, "ecodrive batch: --jobs %s: expected 1 … 256 threads\n", arg);
        return -1;
    }
    ((BatchArgs *)ctx)->nthreads = v;
    return 0;
}

static int batch_rows_opt(void *ctx, const char *arg)
{
    BatchArgs *a = ctx;
    const char *dash = strchr(arg, '-');
    char *end;
    long lo = 1, hi = -1;
    int ok = dash != NULL;
    if (ok && dash > arg) {
        lo = strtol(arg, &end, 10);
        ok = end == dash && lo >= 1;
    }
    if (ok && dash[1]) {
        hi = strtol(dash + 1, &end, 10);
        ok = !*end && hi >= lo;
    }
    if (!ok) {
        fprintf(stderr, "ecodrive batch: --rows %s: expected A-B (1 <= A <= B; A- or -B)\n", arg);
        return -1;
    }
    a->row_from = lo;
    a->row_to = hi;
    return 0;
}

static int batch_driver_opt(void *ctx, const char *arg)
{
    if (run_job_driver_ok("batch", arg) < 0)
        return -1;
    ((BatchArgs *)ctx)->driver = arg;
    return 0;
}

static const SetupOpt batch_opts[] = {
    {"jobs", 1, 0, batch_jobs_opt},
    {"rows", 1, 0, batch_rows_opt},
    {"driver", 1, 0, batch_driver_opt},
    {"new-driver", 0, offsetof(BatchArgs, new_driver), NULL},
    {"db", 1, offsetof(BatchArgs, db_path), NULL},
    {"policy", 1, offsetof(BatchArgs, policy_path), NULL},
    {"quiet", 0, offsetof(BatchArgs, quiet), NULL},
};

/* One line and stock, loaded once for every job on it. */
typedef struct BatchSetup {
    char    *line_arg, *stock_arg;
    RunSetup rs;
    EdStatus st;  /* ED_GO_ON loaded, else err says why */
    EdError  err;
} BatchSetup;

/* The score's reference plan of one key (plan_cache_key), computed or read once. */
typedef struct PlanMemo {
    pthread_mutex_t mu;
    int             n;
    struct {
        char   *key;
        int     r;
        double  fuel_l;
        EdError err;
    } e[BATCH_MAX_PLANS];
} PlanMemo;

typedef struct BatchJob {
    int          job;      /* the row number, 1 = the first job */
    int          csv_line; /* its line in the jobs file */
    char        *line_arg, *stock_arg, *script, *model;
    double       vt, cb, br, dx_km; /* NAN: the default */
    char         err[ED_ERR_FILE + ED_ERR_MSG + 32]; /* the job's error found reading the file */
    int          setup;    /* index into Batch.setups */
    DriverParams dp;
    char        *out;      /* its JSON line, once run */
    int          bad, not_stored, done;
} BatchJob;

typedef struct Batch {
    const char     *path;
    RunSetup        base; /* the command line's options: defaults and effects */
    BatchArgs       a;
    BatchJob       *jobs;
    int             n;
    BatchSetup      setups[BATCH_MAX_SETUPS];
    int             nsetups;
    PlanMemo        plans;
    ScorePolicy     policy;    /* the scoring policy, found once for every job (policy_ok) */
    int             policy_ok; /* else each job finds it and reports why it cannot */
    KeepStore       keep;      /* the score store of every job (--driver), opened by the first */
    pthread_mutex_t store_mu, out_mu;
    atomic_int      next;
    int             printed, nbad, nnot_stored;
    int             progress;
    double          t0, last_progress;
} Batch;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* score_plan_optimizer once per key for the whole batch (PlanMemo), the same result. */
static int memo_plan(void *ctx, Store *st, const Line *line, const Stock *stock, const SimOptions *opt,
                     double *fuel_l, EdError *err)
{
    PlanMemo *m = ctx;
    SimOptions o;
    OptimizeOptions oo;
    score_plan_options(opt, &o, &oo);
    char key[PLAN_CACHE_KEY_MAX];
    if (plan_cache_key(key, sizeof key, line, stock, &o, &oo) < 0)
        return score_plan_optimizer(NULL, st, line, stock, opt, fuel_l, err);
    pthread_mutex_lock(&m->mu);
    int r;
    for (int i = 0; i < m->n; i++)
        if (strcmp(m->e[i].key, key) == 0) {
            r = m->e[i].r;
            *fuel_l = m->e[i].fuel_l;
            if (r < 0)
                *err = m->e[i].err;
            pthread_mutex_unlock(&m->mu);
            return r;
        }
    /* planned under the lock: the other jobs on this line wait for it rather than plan too */
    r = score_plan_optimizer(NULL, st, line, stock, opt, fuel_l, err);
    char *k = m->n < BATCH_MAX_PLANS ? strdup(key) : NULL;
    if (k) {
        m->e[m->n].key = k;
        m->e[m->n].r = r;
        m->e[m->n].fuel_l = *fuel_l;
        if (r < 0)
            m->e[m->n].err = *err;
        m->n++;
    }
    pthread_mutex_unlock(&m->mu);
    return r;
}

/* ---- the jobs file ---- */

static char *dup_or_null(const char *s)
{
    return s && *s ? strdup(s) : NULL;
}

/* A number cell of row r in lo … hi, into *out (NAN when empty); -1 with the message in j->err. */
static int cell_num(BatchJob *j, const char *path, const CsvReader *r, int idx, const char *col, double lo,
                    double hi, int lo_open, double *out)
{
    const char *s = csv_field(r, idx);
    *out = NAN;
    if (!*s)
        return 0;
    double v;
    if (csv_parse_double(s, &v) < 0 || (lo_open ? !(v > lo) : !(v >= lo)) || v > hi) {
        snprintf(j->err, sizeof j->err, "%s:%d: column '%s' = '%.40s': expected a number in %s%g … %g", path,
                 j->csv_line, col, s, lo_open ? "> " : "", lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

static int find_setup(Batch *b, const char *line_arg, const char *stock_arg)
{
    for (int i = 0; i < b->nsetups; i++)
        if (strcmp(b->setups[i].line_arg, line_arg) == 0 && strcmp(b->setups[i].stock_arg, stock_arg) == 0)
            return i;
    if (b->nsetups >= BATCH_MAX_SETUPS)
        return -1;
    BatchSetup *s = &b->setups[b->nsetups];
    s->line_arg = strdup(line_arg);
    s->stock_arg = strdup(stock_arg);
    if (!s->line_arg || !s->stock_arg) {
        free(s->line_arg);
        free(s->stock_arg);
        return -1;
    }
    s->rs = b->base;
    s->rs.line_arg = s->line_arg;
    s->rs.stock_arg = s->stock_arg;
    s->st = setup_load_err(&s->rs, &s->err);
    return b->nsetups++;
}

/* Check row j (its cells already copied) and find its line and stock. */
static void check_job(Batch *b, BatchJob *j)
{
    if (j->err[0])
        return;
    if (!!j->script == !!j->model) {
        snprintf(j->err, sizeof j->err, "%s:%d: %s", b->path, j->csv_line,
                 j->script ? "both script and driver_model: give one of them"
                           : "neither script nor driver_model: give one of them");
        return;
    }
    if (j->script && (!isnan(j->vt) || !isnan(j->cb) || !isnan(j->br))) {
        snprintf(j->err, sizeof j->err, "%s:%d: vt, coast_below and brake_rate apply to a driver_model, not to a script",
                 b->path, j->csv_line);
        return;
    }
    if (j->model) {
        char why[256];
        if (driver_parse(&j->dp, j->model, "", why, sizeof why) < 0) {
            snprintf(j->err, sizeof j->err, "%s:%d: driver_model: %s", b->path, j->csv_line, why);
            return;
        }
        if (!isnan(j->vt))
            j->dp.f = j->vt;
        if (!isnan(j->cb))
            j->dp.c = j->cb;
        if (!isnan(j->br))
            j->dp.decel_ms2 = j->br;
        if (j->dp.c > j->dp.f)
            j->dp.c = j->dp.f;
    }
    j->setup = find_setup(b, j->line_arg ? j->line_arg : b->base.line_arg,
                          j->stock_arg ? j->stock_arg : b->base.stock_arg);
    if (j->setup < 0) {
        snprintf(j->err, sizeof j->err, "%s:%d: more than %d different lines and stocks in one batch", b->path,
                 j->csv_line, BATCH_MAX_SETUPS);
        return;
    }
    const BatchSetup *s = &b->setups[j->setup];
    if (s->st == ED_BAD_USAGE) /* no such line or stock: the row's fault */
        snprintf(j->err, sizeof j->err, "%s:%d: %s", b->path, j->csv_line, s->err.msg);
    else if (s->st != ED_GO_ON) /* a bad line or stock: where it is wrong */
        ed_format(&s->err, j->err, sizeof j->err);
}

/* Read the jobs file into b->jobs (rows in --rows only).  0, or -1 after printing why
 * (the file cannot be read: no job can run). */
static int read_jobs(Batch *b)
{
    static const char *const cols[] = {"line", "stock", "script", "driver_model", "vt", "coast_below",
                                       "brake_rate", "dx"};
    enum { NCOLS = sizeof cols / sizeof cols[0] };
    EdError err;
    CsvReader *r = csv_open(b->path, &err);
    int idx[NCOLS];
    if (!r || csv_require(r, cols, idx, NCOLS, &err) < 0) {
        setup_print_error(&err);
        csv_close(r);
        return -1;
    }
    int cap = 0, row = 0, rc, last_line = 0;
    while ((rc = csv_next(r, &err)) != 0) {
        if (rc < 0 && csv_line(r) == last_line) /* the reader did not move on: stop here */
            break;
        last_line = csv_line(r);
        row++;
        if (row < b->a.row_from || (b->a.row_to > 0 && row > b->a.row_to))
            continue;
        if (b->n == cap) {
            cap = cap ? 2 * cap : 256;
            BatchJob *nj = realloc(b->jobs, (size_t)cap * sizeof *nj);
            if (!nj) {
                fprintf(stderr, "ecodrive batch: out of memory\n");
                csv_close(r);
                return -1;
            }
            b->jobs = nj;
        }
        BatchJob *j = &b->jobs[b->n++];
        memset(j, 0, sizeof *j);
        j->job = row;
        j->csv_line = csv_line(r);
        j->vt = j->cb = j->br = j->dx_km = NAN;
        j->setup = -1;
        if (rc < 0) {
            ed_format(&err, j->err, sizeof j->err);
            continue;
        }
        j->line_arg = dup_or_null(csv_field(r, idx[0]));
        j->stock_arg = dup_or_null(csv_field(r, idx[1]));
        j->script = dup_or_null(csv_field(r, idx[2]));
        j->model = dup_or_null(csv_field(r, idx[3]));
        if (cell_num(j, b->path, r, idx[4], "vt", 0.1, 1.0, 0, &j->vt) == 0
            && cell_num(j, b->path, r, idx[5], "coast_below", 0.05, 1.0, 0, &j->cb) == 0
            && cell_num(j, b->path, r, idx[6], "brake_rate", 0.05, 2.0, 0, &j->br) == 0)
            cell_num(j, b->path, r, idx[7], "dx", 0, 10, 1, &j->dx_km);
    }
    if (rc < 0) { /* a reader error it could not get past: the jobs before it still run */
        char buf[ED_ERR_FILE + ED_ERR_MSG + 32];
        fprintf(stderr, "%s (the rows after it are not read)\n", ed_format(&err, buf, sizeof buf));
        b->nbad++;
    }
    csv_close(r);
    if (b->n == 0 && row > 0 && b->a.row_from > row) { /* --rows past the file: nothing would run */
        fprintf(stderr, "ecodrive batch: --rows %ld-: %s has %d job%s; no job is in the range\n", (long)b->a.row_from,
                b->path, row, row == 1 ? "" : "s");
        return -2;
    }
    for (int i = 0; i < b->n; i++)
        check_job(b, &b->jobs[i]);
    return 0;
}

/* ---- running ---- */

/* A job's JSON line: {"job":N,"error":E or null, then the members of run (a `run --json`
 * object, or run_job_json_null's for a job that did not run)}, as one line; NULL when out of
 * memory.  run is consumed. */
static char *job_line(const BatchJob *j, cJSON *run, const char *error)
{
    cJSON *o = cJSON_CreateObject();
    char *s = NULL;
    if (o && run && cJSON_AddNumberToObject(o, "job", j->job)
        && (error ? cJSON_AddStringToObject(o, "error", error) : cJSON_AddNullToObject(o, "error"))) {
        for (cJSON *m = run->child; m; m = run->child)
            cJSON_AddItemToObject(o, m->string, cJSON_DetachItemViaPointer(run, m));
        s = ed_json_text(o);
    }
    cJSON_Delete(o);
    cJSON_Delete(run);
    return s;
}

/* The JSON line of a job that did not run: job, its error, the docs/formats.md keys as null. */
static char *error_line(const BatchJob *j)
{
    return job_line(j, run_job_json_null(), j->err);
}

/* A worker's simulations, kept from job to job: one per line/stock and Δx, the oldest evicted. */
#define BATCH_SIMS 4
typedef struct SimSlot {
    int    setup; /* -1: empty */
    double dx_km;
    Sim    sim;
} SimSlot;

static Sim *slot_sim(SimSlot *slots, int *next_evict, int setup, const SimOptions *opt, EdError *err,
                     const BatchSetup *s)
{
    for (int i = 0; i < BATCH_SIMS; i++)
        if (slots[i].setup == setup && slots[i].dx_km == opt->dx_km)
            return &slots[i].sim;
    SimSlot *e = &slots[*next_evict];
    *next_evict = (*next_evict + 1) % BATCH_SIMS;
    if (e->setup >= 0)
        sim_free(&e->sim);
    e->setup = -1;
    if (sim_init(&e->sim, &s->rs.line, &s->rs.stock, opt, err) < 0)
        return NULL;
    e->setup = setup;
    e->dx_km = opt->dx_km;
    return &e->sim;
}

static void run_one(Batch *b, BatchJob *j, SimSlot *slots, int *next_evict)
{
    if (j->err[0]) {
        j->bad = 1;
        j->out = error_line(j);
        return;
    }
    BatchSetup *s = &b->setups[j->setup];
    SimOptions opt = s->rs.opt;
    if (!isnan(j->dx_km))
        opt.dx_km = j->dx_km;
    EdError err;
    Script sc = {0};
    if (j->script
        && (script_load(&sc, j->script, s->rs.stock.brake_max_position, &err) < 0
            || check_claim(j->script, sc.line_id_line, "line", sc.line_id, s->rs.line.id, &err) < 0
            || check_claim(j->script, sc.stock_id_line, "stock", sc.stock_id, s->rs.stock.id, &err) < 0)) {
        script_free(&sc);
        if (err.file[0] && err.line == 0) /* cannot open: the row names it */
            snprintf(j->err, sizeof j->err, "%s:%d: script %s: %s", b->path, j->csv_line, err.file, err.msg);
        else
            ed_format(&err, j->err, sizeof j->err);
        j->bad = 1;
        j->out = error_line(j);
        return;
    }
    Sim *sim = slot_sim(slots, next_evict, j->setup, &opt, &err, s);
    RunJob rj = {&s->rs.line, &s->rs.stock, &opt, j->script ? &sc : NULL, &j->dp, NULL, b->a.driver,
                 b->a.db_path, b->a.policy_path, memo_plan, &b->plans, b->policy_ok ? &b->policy : NULL,
                 b->a.driver ? &b->store_mu : NULL, &b->keep, sim, NULL, 0, 0, 1};
    RunDone d;
    if (!sim || run_job(&rj, &d, &err) < 0) {
        script_free(&sc);
        if (!err.file[0]) { /* the model refused the row's options (dx = 1e-6): the row says where */
            ed_strlcpy(err.file, b->path, sizeof err.file);
            err.line = j->csv_line;
        }
        ed_format(&err, j->err, sizeof j->err);
        j->bad = 1;
        j->out = error_line(j);
        return;
    }
    char ebuf[ED_ERR_FILE + ED_ERR_MSG + 32];
    const char *error = NULL;
    KeepOutcome kept = d.kept.outcome;
    if (kept == KEEP_NOT_SCORED) {
        error = ed_format(&d.score_err, ebuf, sizeof ebuf);
        j->bad = 1;
    }
    j->not_stored = kept == KEEP_PENDING;
    j->bad |= kept == KEEP_LOST;
    char who[48];
    snprintf(who, sizeof who, "ecodrive batch: job %d", j->job);
    keep_run_say(stderr, who, &d.kept);
    j->out = job_line(j, run_job_json(&d, b->a.driver), error);
    run_done_free(&d);
    script_free(&sc);
}

/* Under out_mu: print what is next in order, and the progress line. */
static void flush_done(Batch *b)
{
    int any = 0;
    while (b->printed < b->n && b->jobs[b->printed].done) {
        BatchJob *j = &b->jobs[b->printed++];
        if (j->out)
            puts(j->out);
        else
            printf("{\"job\":%d,\"error\":\"out of memory\"}\n", j->job);
        if (j->bad && j->err[0])
            fprintf(stderr, "%s\n", j->err);
        b->nbad += j->bad;
        b->nnot_stored += j->not_stored;
        free(j->out);
        j->out = NULL;
        any = 1;
    }
    if (any)
        fflush(stdout);
    double t = now_s();
    if (b->progress && (t - b->last_progress > 0.25 || b->printed == b->n)) {
        b->last_progress = t;
        fprintf(stderr, "\rbatch: %d/%d jobs, %d bad, %.0f runs/s ", b->printed, b->n, b->nbad,
                b->printed / (t - b->t0 > 1e-9 ? t - b->t0 : 1e-9));
        if (b->printed == b->n)
            fputc('\n', stderr);
    }
}

static void *worker(void *arg)
{
    Batch *b = arg;
    SimSlot slots[BATCH_SIMS];
    int next_evict = 0;
    for (int i = 0; i < BATCH_SIMS; i++)
        slots[i].setup = -1;
    for (;;) {
        int i = atomic_fetch_add(&b->next, 1);
        if (i >= b->n)
            break;
        run_one(b, &b->jobs[i], slots, &next_evict);
        pthread_mutex_lock(&b->out_mu);
        b->jobs[i].done = 1;
        flush_done(b);
        pthread_mutex_unlock(&b->out_mu);
    }
    for (int i = 0; i < BATCH_SIMS; i++)
        if (slots[i].setup >= 0)
            sim_free(&slots[i].sim);
    return NULL;
}

static void batch_free(Batch *b)
{
    for (int i = 0; i < b->n; i++) {
        BatchJob *j = &b->jobs[i];
        ED_FREE_ALL(j->line_arg, j->stock_arg, j->script, j->model, j->out);
    }
    free(b->jobs);
    for (int i = 0; i < b->nsetups; i++) {
        if (b->setups[i].st == ED_GO_ON)
            setup_free(&b->setups[i].rs);
        free(b->setups[i].line_arg);
        free(b->setups[i].stock_arg);
    }
    for (int i = 0; i < b->plans.n; i++)
        free(b->plans.e[i].key);
    keep_store_close(&b->keep);
    pthread_mutex_destroy(&b->plans.mu);
    pthread_mutex_destroy(&b->store_mu);
    pthread_mutex_destroy(&b->out_mu);
}

EdStatus cmd_batch(int argc, char **argv)
{
    Batch *b = calloc(1, sizeof *b);
    if (!b) {
        fprintf(stderr, "ecodrive batch: out of memory\n");
        return ED_FAILED;
    }
    b->a.row_from = 1;
    b->a.row_to = -1;
    setup_defaults(&b->base);
    const char *pos[1];
    EdStatus pr = setup_parse(&b->base, "batch", batch_help, argc, argv, batch_opts, SETUP_NOPTS(batch_opts), &b->a,
                              pos);
    if (pr != ED_GO_ON) {
        free(b);
        return pr;
    }
    if (b->a.db_path && !b->a.driver) {
        fprintf(stderr, "ecodrive batch: --db needs --driver NAME (who drove)\n");
        free(b);
        return ED_BAD_USAGE;
    }
    b->path = pos[0];
    pthread_mutex_init(&b->plans.mu, NULL);
    pthread_mutex_init(&b->store_mu, NULL);
    pthread_mutex_init(&b->out_mu, NULL);
    int jr = read_jobs(b);
    if (jr < 0) {
        batch_free(b);
        free(b);
        return jr == -2 ? ED_BAD_USAGE : ED_FAILED;
    }
    if (b->a.driver) { /* the clock against the first line's files; a look-alike name refused */
        const char *ldir = NULL;
        for (int i = 0; i < b->nsetups && !ldir; i++)
            if (b->setups[i].st == ED_GO_ON)
                ldir = b->setups[i].rs.line.dir;
        if (run_job_recorder_check("batch", b->a.driver, b->a.db_path, ldir, b->a.new_driver) < 0) {
            batch_free(b);
            free(b);
            return ED_BAD_USAGE;
        }
    }
    EdError perr;
    b->policy_ok = score_policy_find(&b->policy, b->a.policy_path, &perr) == 0;
    long nt = b->a.nthreads;
    if (nt <= 0) {
        nt = sysconf(_SC_NPROCESSORS_ONLN);
        if (nt < 1)
            nt = 1;
    }
    if (nt > b->n)
        nt = b->n > 0 ? b->n : 1;
    b->progress = !b->a.quiet && isatty(2) && b->n >= 20;
    b->t0 = b->last_progress = now_s();
    pthread_t th[256];
    int started = 0;
    for (long i = 1; i < nt; i++) /* this thread is the first worker */
        if (pthread_create(&th[started], NULL, worker, b) == 0)
            started++;
    worker(b);
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    EdStatus rc = b->nbad ? ED_FAILED : b->nnot_stored ? ED_NOT_STORED : ED_DONE;
    batch_free(b);
    free(b);
    return rc;
}
