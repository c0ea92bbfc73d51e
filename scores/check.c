/* check.c — `scores check`: every problem of a store, each named (store.h, check_each). */
#include "isodate.h"
#include "ref_check.h"
#include "store_int.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct Walk {
    StoreProblemFn fn;
    void          *ctx;
    long           n;
} Walk;

static int problem(Walk *w, const char *run, const char *what, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int problem(Walk *w, const char *run, const char *what, const char *fmt, ...)
{
    char why[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, sizeof why, fmt, ap);
    va_end(ap);
    w->n++;
    return w->fn ? w->fn(w->ctx, run, what, why) : 0;
}

int check_date_plausible(const char *date, long now, char *why, size_t n)
{
    double t = iso_utc_s(date);
    if (isnan(t))
        return snprintf(why, n, "%.40s is not an ISO-8601 UTC time that exists", date), -1;
    double ahead = t - (double)now;
    if (ahead > STORE_CLOCK_AHEAD_S) {
        double d = floor(ahead / 86400 + 0.5), h = floor(ahead / 3600 + 0.5);
        if (ahead >= 43200)
            snprintf(why, n, "%.40s is %.0f day%s in the future (the recording machine's clock was wrong)", date, d,
                     d == 1 ? "" : "s");
        else if (ahead >= 3600)
            snprintf(why, n, "%.40s is %.0f hour%s in the future (the recording machine's clock was wrong)", date, h,
                     h == 1 ? "" : "s");
        else
            snprintf(why, n, "%.40s is %.0f min in the future (the recording machine's clock was wrong)", date,
                     floor(ahead / 60));
        return -1;
    }
    if (t < STORE_EPOCH_S)
        return snprintf(why, n, "%.40s is before 2020, when no ecodrive recorded runs (a clock reset?)", date), -1;
    return 0;
}

/* Runs whose recorded content is another's under a new id: sorted by what a copy keeps.  Only
 * runs driven in the cab: a person never drives the same run twice to the bit, while a script
 * or a virtual driver is deterministic (a batch of identical jobs records identical runs, two in
 * the same millisecond when they are fast), so their repeats are no copies. */
static int duplicates(Store *st, Walk *w)
{
    DbStmt *s;
    if (db_prepare(st->db,
                   "SELECT id, date, line_hash, stock_hash, fuel_l, time_s, distance_km, n_timing, n_events,"
                   " length(trace), driver FROM runs WHERE mode = 'cab'"
                   " ORDER BY date, driver, fuel_l, time_s, line_hash, stock_hash, rowid",
                   &s) != 0)
        return -1;
    typedef struct {
        char id[STORE_ID_LEN + 1], key[200 + STORE_DRIVER_MAX];
    } Row;
    Row prev = {"", ""}, cur;
    struct Pair {
        char a[STORE_ID_LEN + 1], b[STORE_ID_LEN + 1];
    } *pairs = NULL;
    int np = 0, cap = 0, rc;
    while ((rc = db_step(s)) == DB_ROW) {
        const char *id = db_column_text(s, 0);
        ed_strlcpy(cur.id, id ? id : "", sizeof cur.id);
        /* the same driver too: two drivers' identical scripted runs recorded in the same
         * millisecond (parallel batches) are no copy */
        snprintf(cur.key, sizeof cur.key, "%s|%s|%s|%.17g|%.17g|%.17g|%lld|%lld|%lld|%s", db_column_text(s, 1),
                 db_column_text(s, 2), db_column_text(s, 3), store_col_num(s, 4), store_col_num(s, 5),
                 store_col_num(s, 6), db_column_int64(s, 7), db_column_int64(s, 8), db_column_int64(s, 9),
                 db_column_text(s, 10) ? db_column_text(s, 10) : "");
        if (prev.id[0] && strcmp(prev.key, cur.key) == 0) {
            struct Pair *nv = ed_grow(pairs, np, &cap, 8, sizeof *pairs);
            if (nv) {
                pairs = nv;
                ed_strlcpy(pairs[np].a, prev.id, sizeof pairs[np].a);
                ed_strlcpy(pairs[np].b, cur.id, sizeof pairs[np].b);
                np++;
            }
            continue; /* prev stays the first of the group: every copy is named against it */
        }
        prev = cur;
    }
    db_finalize(s);
    if (rc != DB_DONE) {
        free(pairs);
        return -1;
    }
    /* the candidates confirmed by their traces and timing points, byte for byte */
    DbStmt *same;
    if (np && db_prepare(st->db,
                         "SELECT CASE WHEN (SELECT trace FROM runs WHERE id=?1) IS NOT DISTINCT FROM"
                         " (SELECT trace FROM runs WHERE id=?2) AND NOT EXISTS (SELECT 1 FROM timing a JOIN timing b"
                         " ON b.run_id=?2 AND b.idx=a.idx WHERE a.run_id=?1 AND (a.actual_s IS DISTINCT FROM b.actual_s"
                         " OR a.stop_error_m IS DISTINCT FROM b.stop_error_m)) THEN 1 ELSE 0 END",
                         &same) != 0) {
        free(pairs);
        return -1;
    }
    for (int i = 0; i < np; i++) {
        db_bind_text(same, 1, pairs[i].a);
        db_bind_text(same, 2, pairs[i].b);
        int eq = db_step(same) == DB_ROW && db_column_int(same, 0) == 1;
        db_reset(same);
        db_clear_bindings(same);
        if (eq)
            problem(w, pairs[i].b, "duplicate",
                    "the same driver and recorded content (date to the ms, line, stock, figures, timing points, "
                    "trace) as run %.32s under another id: a copy, counted twice",
                    pairs[i].a);
    }
    if (np)
        db_finalize(same);
    free(pairs);
    return 0;
}

/* Each row of sql (no parameters) to row; 0, or -1 when the store could not be read. */
static int each_row(Store *st, Walk *w, const char *sql, void (*row)(Walk *, DbStmt *))
{
    DbStmt *s;
    if (db_prepare(st->db, sql, &s) != 0)
        return -1;
    int rc;
    while ((rc = db_step(s)) == DB_ROW)
        row(w, s);
    db_finalize(s);
    return rc == DB_DONE ? 0 : -1;
}

static void integrity_row(Walk *w, DbStmt *s)
{
    const char *res = db_column_text(s, 0);
    if (!res || strcmp(res, "ok") != 0)
        problem(w, NULL, "file", "integrity check: %.200s", res ? res : "?");
}

/* The file's integrity (SQLite only): 1 when damaged (its rows cannot be trusted to be read),
 * 0 when sound, -1 when it could not be checked. */
static int check_file(Store *st, Walk *w)
{
    if (each_row(st, w, "PRAGMA integrity_check", integrity_row) < 0)
        return -1;
    return w->n > 0;
}

static void counts_row(Walk *w, DbStmt *s)
{
    problem(w, db_column_text(s, 0), "rows", "%lld timing points and %lld events announced, %lld and %lld stored",
            db_column_int64(s, 1), db_column_int64(s, 3), db_column_int64(s, 2), db_column_int64(s, 4));
}

static void orphan_row(Walk *w, DbStmt *s)
{
    problem(w, db_column_text(s, 0), "orphan rows", "%lld %s of a run that is not in the store", db_column_int64(s, 2),
            db_column_text(s, 1));
}

/* Runs without all their rows, rows without a run; -1 when the store could not be read. */
static int check_rows(Store *st, Walk *w)
{
    if (each_row(st, w,
                 "SELECT id, n_timing, (SELECT count(*) FROM timing WHERE run_id = runs.id), n_events,"
                 " (SELECT count(*) FROM events WHERE run_id = runs.id) FROM runs"
                 " WHERE n_events != (SELECT count(*) FROM events WHERE run_id = runs.id)"
                 " OR n_timing != (SELECT count(*) FROM timing WHERE run_id = runs.id) ORDER BY id",
                 counts_row) < 0)
        return -1;
    return each_row(st, w,
                    "SELECT run_id, 'events', count(*) FROM events WHERE run_id NOT IN (SELECT id FROM runs) GROUP BY run_id"
                    " UNION ALL SELECT run_id, 'timing points', count(*) FROM timing WHERE run_id NOT IN (SELECT id FROM runs)"
                    " GROUP BY run_id",
                    orphan_row);
}

/* What check_runs needs of a run, read before any of them is checked (hashing reads the store). */
typedef struct CheckRow {
    char   id[STORE_ID_LEN + 1], sum[17], date[40], line_id[STORE_NAME_MAX], lh[17], stock_id[STORE_NAME_MAX],
           sh[17], kind[16];
    int    has_sum;
    char  *options;
    double ref;
} CheckRow;

/* Every run's row, by id, into *rows (*nr of them; the caller frees each options and the
 * array, also on failure); -1 when the store could not be read (a failed allocation ends
 * the list there, as before). */
static int read_check_rows(Store *st, CheckRow **rows, int *nr)
{
    DbStmt *s;
    *rows = NULL;
    *nr = 0;
    if (db_prepare(st->db,
                   "SELECT id, checksum, date, line_id, line_hash, stock_id, stock_hash, options, ref_kind, ref_fuel_l"
                   " FROM runs ORDER BY id",
                   &s) != 0)
        return -2;
    int cap = 0, rc;
    while ((rc = db_step(s)) == DB_ROW) {
        CheckRow *nv = ed_grow(*rows, *nr, &cap, 256, sizeof **rows);
        if (!nv)
            break;
        *rows = nv;
        CheckRow *r = &(*rows)[(*nr)++];
        memset(r, 0, sizeof *r);
        const char *t;
#define CP(dst, i) ed_strlcpy(dst, (t = db_column_text(s, i)) ? t : "", sizeof dst)
        CP(r->id, 0);
        r->has_sum = db_column_text(s, 1) != NULL;
        CP(r->sum, 1);
        CP(r->date, 2);
        CP(r->line_id, 3);
        CP(r->lh, 4);
        CP(r->stock_id, 5);
        CP(r->sh, 6);
        CP(r->kind, 8);
#undef CP
        r->options = (t = db_column_text(s, 7)) ? strdup(t) : NULL;
        r->ref = store_col_num(s, 9);
    }
    db_finalize(s);
    return rc == DB_DONE ? 0 : -1;
}

/* Each run's checksum, hashed again from its rows; its date; its reference (planned here,
 * never read from this store's own cache) when o asks, *unref counting those not checked.
 * -1 when a checksum could not be computed. */
static int check_runs(Store *st, const StoreCheckOpts *o, const CheckRow *rows, int nr, Walk *w, long *unref)
{
    RefCheck refc;
    ref_check_init(&refc, NULL);
    time_t now = o && o->now ? o->now : time(NULL);
    int ok = 1;
    for (int i = 0; i < nr; i++) {
        const CheckRow *r = &rows[i];
        int v = hash_run_verified(st->db, r->id, r->has_sum ? r->sum : NULL);
        if (v < 0) {
            ok = 0;
            break;
        }
        if (!v)
            problem(w, r->id, "checksum", "%s",
                    r->has_sum ? "its content does not match its checksum (changed since it was written)"
                               : "it has no checksum");
        char why[300];
        if (check_date_plausible(r->date, now, why, sizeof why) < 0)
            problem(w, r->id, "date", "%s", why);
        if (o && o->check_refs && strcmp(r->kind, "plan") == 0) {
            double plan;
            int c = ref_check_run(&refc, r->line_id, r->lh, r->stock_id, r->sh, r->options, r->kind, r->ref, &plan,
                                  why, sizeof why);
            if (c == REF_FORGED || c < 0)
                problem(w, r->id, "reference", "%s", why);
            else if (c == REF_UNCHECKED)
                ++*unref;
        }
    }
    ref_check_free(&refc);
    return ok ? 0 : -1;
}

/* Phases: the file's integrity (check_file; a damaged file ends the check), the rows
 * (check_rows), the runs (read_check_rows, check_runs), the copies (duplicates). */
int check_each(Store *st, const StoreCheckOpts *o, StoreProblemFn fn, void *ctx, long *nproblems,
                     long *unverified_refs, EdError *err)
{
    Walk w = {fn, ctx, 0};
    *nproblems = 0;
    if (unverified_refs)
        *unverified_refs = 0;
    if (!db_server(st->db)) {
        int damaged = check_file(st, &w);
        if (damaged < 0)
            return store_db_fail(st, err, "checking the store");
        if (damaged) {
            *nproblems = w.n;
            return 0;
        }
    }
    if (check_rows(st, &w) < 0)
        return store_db_fail(st, err, "checking the store");
    CheckRow *rows;
    int nr;
    int rr = read_check_rows(st, &rows, &nr);
    if (rr == -2)
        return store_db_fail(st, err, "checking the store");
    long unref = 0;
    int ok = rr == 0 && check_runs(st, o, rows, nr, &w, &unref) == 0;
    for (int i = 0; i < nr; i++)
        free(rows[i].options);
    free(rows);
    if (!ok)
        return store_db_fail(st, err, "checking a run's checksum");
    if (duplicates(st, &w) < 0)
        return store_db_fail(st, err, "looking for copied runs");
    *nproblems = w.n;
    if (unverified_refs)
        *unverified_refs = unref;
    return 0;
}

/* check_store's message: the first three problems. */
typedef struct Brief {
    char msg[3 * (STORE_ID_LEN + 120)];
    long n, sums;
} Brief;

static int brief_fn(void *ctx, const char *run, const char *what, const char *why)
{
    Brief *b = ctx;
    if (strcmp(what, "checksum") == 0)
        b->sums++;
    if (b->n++ < 3) {
        size_t k = strlen(b->msg);
        snprintf(b->msg + k, sizeof b->msg - k, "%s%s%.32s (%s: %.100s)", k ? ", " : "", run ? "run " : "",
                 run ? run : "", what, why);
    }
    return 0;
}

int check_store(Store *st, EdError *err)
{
    Brief b;
    memset(&b, 0, sizeof b);
    long n;
    if (check_each(st, NULL, brief_fn, &b, &n, NULL, err) < 0)
        return -1;
    if (!n)
        return 0;
    if (b.sums == n)
        ed_fail(err, st->path, 0, "%ld run%s changed since %s written: %s%s", n, n == 1 ? "" : "s",
                n == 1 ? "it was" : "they were", b.msg, n > 3 ? ", …" : "");
    else
        ed_fail(err, st->path, 0, "%ld problem%s: %s%s", n, n == 1 ? "" : "s", b.msg, n > 3 ? ", …" : "");
    return 1;
}

int check_count_not_ranked(Store *st, const StoreGroup *g, long *others, long *unfinished, EdError *err)
{
    *others = *unfinished = 0;
    char oh[17];
    hash_options(g->options, oh);
    /* over the runs_rank index alone (line, stock, options hash, policy, status): the ranges
     * before and after the group's (options hash, policy hash, 'finished'), so only the runs
     * not ranked are counted, never the group's own; no run row is read */
#define LS "FROM runs WHERE line_hash=?1 AND stock_hash=?2 AND "
#define UNF "sum(CASE WHEN status != 'finished' THEN 1 ELSE 0 END)" /* a server does not sum a comparison */
    DbStmt *s;
    if (db_prepare(st->db,
                   "SELECT coalesce(sum(n), 0), coalesce(sum(u), 0) FROM ("
                   " SELECT count(*) AS n, " UNF " AS u " LS "options_hash < ?3"
                   " UNION ALL SELECT count(*), " UNF " " LS "options_hash > ?3"
                   " UNION ALL SELECT count(*), " UNF " " LS "options_hash = ?3 AND policy_hash < ?4"
                   " UNION ALL SELECT count(*), " UNF " " LS "options_hash = ?3 AND policy_hash > ?4"
                   " UNION ALL SELECT count(*), count(*) " LS "options_hash = ?3 AND policy_hash = ?4 AND status < 'finished'"
                   " UNION ALL SELECT count(*), count(*) " LS "options_hash = ?3 AND policy_hash = ?4 AND status > 'finished') AS c",
                   &s) != 0)
        return store_db_fail(st, err, "counting the runs not ranked");
#undef LS
#undef UNF
    store_mmap(st, 0);
    db_bind_text(s, 1, g->line_hash);
    db_bind_text(s, 2, g->stock_hash);
    db_bind_text(s, 3, oh);
    db_bind_text(s, 4, g->policy_hash);
    int rc = db_step(s);
    if (rc == DB_ROW) {
        *others = (long)db_column_int64(s, 0);
        *unfinished = (long)db_column_int64(s, 1);
    }
    db_finalize(s);
    store_mmap(st, 1);
    if (rc != DB_ROW)
        return store_db_fail(st, err, "counting the runs not ranked");
    return 0;
}
