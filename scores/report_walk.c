/* report_walk.c — the walk of `scores report`, by driver, in two threads (report_walk.h).
 *
 * Threads: the workers and this thread share only the ReportWalk's chunk table, under its
 * mutex.  A chunk (one driver's runs) is taken by one worker (rw->next, under the mutex),
 * filled by it alone (its text buffer, its values, its trend), then marked done; this thread
 * reads a chunk only once it is done, and frees it.  Each worker reads through its own walk
 * (its own connection, which it fills at its start and closes at its end); the Stock, the
 * group and the format's context are read-only.  The store's own connection is not used while
 * the workers run. */
#include "report_walk.h"

#include "../src/err.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define REPORT_WORKERS_MAX 2
#define REPORT_AHEAD 32 /* chunks a worker may be ahead of the writing (memory for a slow reader of out) */

typedef struct Chunk {
    char            *text;     /* its output (open_memstream), len bytes */
    size_t           len;
    DeskStatsValues *vals;     /* its runs in the group, in order, for the totals */
    int              nvals, others, done, rc; /* rc: 0, -1 read error (err), -2 out of memory */
    int              opened;   /* its first run was read: the driver is in the report */
    ReportTrend      trend;
    EdError          err;
} Chunk;

struct ReportWalk {
    Store     *st;
    StoreWalk *w;                          /* the listing (and, no workers, the reading) */
    StoreWalk *twin[REPORT_WORKERS_MAX];   /* a worker's own walk each */
    int        nworkers;
    /* the run */
    const Stock       *stock;
    const StoreGroup  *g;
    const ReportFormat *fmt;
    Chunk             *chunks;
    int                nchunks;
    pthread_mutex_t    mu;
    pthread_cond_t     cv;   /* a chunk done, a chunk written, or stop */
    int                next, written, stop;
};

int report_walk_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n >= 2 ? 2 : 1;
}

int report_walk_open(Store *st, const StoreFilter *f, const StoreDates *d, int threads, ReportWalk **out,
                     EdError *err)
{
    *out = NULL;
    ReportWalk *rw = calloc(1, sizeof *rw);
    if (!rw)
        return ed_fail(err, store_path(st), 0, "out of memory");
    rw->st = st;
    if (threads <= 0)
        threads = report_walk_threads();
    if (threads > REPORT_WORKERS_MAX)
        threads = REPORT_WORKERS_MAX;
    /* a run's events: only those its sections count (what the formats are given of a run) */
    const unsigned kinds = REPORT_SECTION_EVENTS;
    int rc = 1;
    if (threads > 1) {
        rc = store_walk_start_twins(st, f, d, kinds, threads, &rw->w, rw->twin, err);
        if (rc < 0) {
            free(rw);
            return -1;
        }
        if (rc == 0)
            rw->nworkers = threads;
    }
    if (rc == 1 && store_walk_start_kinds(st, f, d, kinds, &rw->w, err) < 0) {
        free(rw);
        return -1;
    }
    *out = rw;
    return 0;
}

int report_walk_workers(const ReportWalk *rw)
{
    return rw->nworkers;
}

int report_walk_count(const ReportWalk *rw)
{
    return store_walk_count(rw->w);
}

/* Driver d's runs through walk w, written to out, its values into c. */
static void walk_chunk(ReportWalk *rw, StoreWalk *w, Chunk *c, int d, FILE *out)
{
    const StoreGroup *g = rw->g;
    const ReportFormat *fmt = rw->fmt;
    DeskStats drv;
    desk_stats_start(&drv);
    int cap = 0, from, to;
    c->rc = 0;
    if (store_walk_driver(w, d, &from, &to, &c->err) < 0) {
        c->rc = -1;
        desk_stats_free(&drv);
        return;
    }
    for (int i = from; i < to; i++) {
        RunRecord r;
        if (store_walk_read_at(w, i, &r, &c->err) <= 0) {
            c->rc = -1;
            break;
        }
        if (i == from) {
            fmt->driver_start(fmt->ctx, out, r.driver, d);
            c->opened = 1;
        }
        RunSection *sec;
        int ns = report_run_sections(&r, rw->stock, &sec, NULL);
        /* best, mean and trend within the report's group only (as the leaderboard ranks) */
        int ing = desk_same_group(&r, g->line_hash, g->stock_hash, g->options, g->policy_hash);
        if (!ing)
            drv.others++, c->others++;
        int oom = ns < 0;
        if (!oom && ing) {
            DeskStatsValues *nv = ed_grow(c->vals, c->nvals, &cap, 64, sizeof *nv);
            oom = !nv || desk_stats_add(&drv, &r) < 0;
            if (nv) {
                c->vals = nv;
                if (!oom)
                    desk_stats_values(&r, &c->vals[c->nvals++]);
            }
        }
        if (oom) {
            free(sec);
            record_free(&r);
            c->rc = -2;
            desk_stats_free(&drv);
            return;
        }
        fmt->run(fmt->ctx, out, &r, i - from + 1, ing, sec, ns);
        free(sec);
        record_free(&r);
    }
    if (c->opened) { /* after a read error too: the driver's runs so far, closed */
        desk_stats_trend(&drv, &c->trend);
        fmt->driver_end(fmt->ctx, out, &drv);
    }
    desk_stats_free(&drv);
}

typedef struct Worker {
    ReportWalk *rw;
    StoreWalk  *w, **slot; /* its walk, and where the ReportWalk keeps it (NULL once ended) */
} Worker;

static void *worker(void *arg)
{
    Worker *wk = arg;
    ReportWalk *rw = wk->rw;
    store_walk_fill(wk->w); /* here, beside the other worker, not before both start */
    pthread_mutex_lock(&rw->mu);
    for (;;) {
        while (!rw->stop && rw->next < rw->nchunks && rw->next >= rw->written + REPORT_AHEAD)
            pthread_cond_wait(&rw->cv, &rw->mu);
        if (rw->stop || rw->next >= rw->nchunks)
            break;
        int k = rw->next++;
        pthread_mutex_unlock(&rw->mu);
        Chunk *c = &rw->chunks[k];
        FILE *out = open_memstream(&c->text, &c->len);
        if (!out) {
            c->rc = -2;
        } else {
            walk_chunk(rw, wk->w, c, k, out);
            if (fclose(out) != 0 && c->rc == 0)
                c->rc = -2;
        }
        pthread_mutex_lock(&rw->mu);
        c->done = 1;
        if (c->rc != 0)
            rw->stop = 1; /* nothing after a failed chunk is written: the others stop */
        pthread_cond_broadcast(&rw->cv);
    }
    pthread_mutex_unlock(&rw->mu);
    store_walk_end(wk->w); /* its connection closed (its map let go) here too, beside the other */
    *wk->slot = NULL;
    return NULL;
}

/* A done chunk into the totals (and its text to out). 0 or its rc. */
static int take_chunk(Chunk *c, FILE *out, ReportTotals *tot, int *oom)
{
    if (c->len)
        fwrite(c->text, 1, c->len, out);
    for (int i = 0; i < c->nvals && !*oom; i++)
        if (desk_stats_add_values(&tot->all, &c->vals[i]) < 0)
            *oom = 1;
    tot->all.others += c->others;
    if (c->opened && c->rc != -2) {
        ReportTrend *nt = realloc(tot->trends, (size_t)(tot->ntrends + 1) * sizeof *nt);
        if (nt) {
            tot->trends = nt;
            tot->trends[tot->ntrends++] = c->trend;
        }
        tot->drivers++;
    }
    return *oom ? -2 : c->rc;
}

int report_walk_run(ReportWalk *rw, const Stock *stock, const StoreGroup *g, const ReportFormat *fmt, FILE *out,
                    ReportTotals *tot, EdError *err)
{
    memset(tot, 0, sizeof *tot);
    desk_stats_start(&tot->all);
    const int *starts;
    int nd = store_walk_drivers(rw->w, &starts);
    rw->stock = stock;
    rw->g = g;
    rw->fmt = fmt;
    rw->chunks = calloc((size_t)(nd ? nd : 1), sizeof *rw->chunks);
    if (!rw->chunks)
        return -2;
    rw->nchunks = nd;
    int rc = 0, oom = 0;
    pthread_t th[REPORT_WORKERS_MAX];
    Worker wk[REPORT_WORKERS_MAX];
    int started = 0;
    if (rw->nworkers > 1 && pthread_mutex_init(&rw->mu, NULL) == 0) {
        if (pthread_cond_init(&rw->cv, NULL) == 0) {
            for (int i = 0; i < rw->nworkers; i++) {
                wk[i].rw = rw;
                wk[i].w = rw->twin[i];
                wk[i].slot = &rw->twin[i];
                if (pthread_create(&th[started], NULL, worker, &wk[i]) == 0)
                    started++;
            }
            if (!started)
                pthread_cond_destroy(&rw->cv);
        }
        if (!started)
            pthread_mutex_destroy(&rw->mu);
    }
    if (started) {
        pthread_mutex_lock(&rw->mu);
        for (int k = 0; k < nd && rc == 0; k++) {
            Chunk *c = &rw->chunks[k];
            while (!c->done)
                pthread_cond_wait(&rw->cv, &rw->mu);
            pthread_mutex_unlock(&rw->mu);
            rc = take_chunk(c, out, tot, &oom);
            if (rc == -1)
                *err = c->err;
            free(c->text);
            free(c->vals);
            c->text = NULL;
            c->vals = NULL;
            pthread_mutex_lock(&rw->mu);
            rw->written = k + 1;
            if (rc != 0)
                rw->stop = 1;
            pthread_cond_broadcast(&rw->cv);
        }
        rw->stop = 1;
        pthread_cond_broadcast(&rw->cv);
        pthread_mutex_unlock(&rw->mu);
        for (int i = 0; i < started; i++)
            pthread_join(th[i], NULL);
        pthread_cond_destroy(&rw->cv);
        pthread_mutex_destroy(&rw->mu);
    } else {
        /* here, on the first walk (the store's connection, or a twin's when no thread started) */
        StoreWalk *w = rw->nworkers > 1 ? rw->twin[0] : rw->w;
        for (int k = 0; k < nd && rc == 0; k++) {
            Chunk *c = &rw->chunks[k];
            walk_chunk(rw, w, c, k, out);
            c->len = 0;
            rc = take_chunk(c, out, tot, &oom);
            if (rc == -1)
                *err = c->err;
            free(c->vals);
            c->vals = NULL;
        }
    }
    for (int k = 0; k < nd; k++) { /* chunks done but not written (after a failure) */
        free(rw->chunks[k].text);
        free(rw->chunks[k].vals);
    }
    free(rw->chunks);
    rw->chunks = NULL;
    return rc;
}

void report_walk_close(ReportWalk *rw)
{
    if (!rw)
        return;
    for (int i = 0; i < REPORT_WORKERS_MAX; i++)
        store_walk_end(rw->twin[i]);
    store_walk_end(rw->w);
    free(rw);
}
