/* hash.c — the hashes over a store's rows (hash.h), each over a canonical dump of rows, each
 * value with its type, so equal content gives an equal hash whatever the page layout: the
 * store's content hash (XXH3-64 of its 16 parts, each part's rows hashed on its own, so the
 * parts can be read in parallel), and FNV-1a 64 of one run (import tells a duplicate from a
 * conflict; a run's checksum). */
#include "hash.h"

#include "../src/err.h"
#include "../src/fnv.h"
#include "columns.h"

#include <math.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdatomic.h>
#include <string.h>
#include <xxhash.h>

/* Where the canonical dump goes: folded into h with FNV-1a 64 (x NULL: a run's hash and
 * checksum), or gathered in buf and fed to the XXH3-64 state x (a part of the content hash). */
typedef struct HashSink {
    uint64_t       h;
    XXH3_state_t  *x;
    unsigned char *buf;
    size_t         len, cap;
} HashSink;
#define SINK_FNV(h0) {(h0), NULL, NULL, 0, 0}

static void sink_flush(HashSink *k)
{
    if (k->len)
        (void)XXH3_64bits_update(k->x, k->buf, k->len);
    k->len = 0;
}

static inline void sink_put(HashSink *k, const void *p, size_t n)
{
    if (!k->x) {
        k->h = ed_fnv1a(k->h, p, n);
    } else if (n <= k->cap - k->len) { /* the common case: a value's few bytes */
        memcpy(k->buf + k->len, p, n);
        k->len += n;
    } else {
        sink_flush(k);
        if (n >= k->cap) { /* a trace: fed as it is */
            (void)XXH3_64bits_update(k->x, p, n);
        } else {
            memcpy(k->buf, p, n);
            k->len = n;
        }
    }
}

/* 16 hex digits, as text_hash_hex (text.c) writes them */
static void hex16(uint64_t h, char out[17])
{
    snprintf(out, 17, "%016llx", (unsigned long long)h);
}

static void sink_str(HashSink *h, const char *s)
{
    sink_put(h, s, strlen(s));
}

/* ---- "%.17g" without printf (issue 27: printf's exact conversion was half of `scores hash`,
 * 3 of its 6.7 s on 10^5 runs).  The same text as printf for every double: integers below 2^53
 * by their digits; others with 10^-4 <= |v| < 10^17 as m·2^q·10^k, exact in 128 bits, rounded
 * half to even as printf rounds; anything else (and any doubt) asks printf.  Checked against
 * printf on 3·10^7 values (tests/test_scores.c: 10^6 of them). */
static char *put_u64(char *p, uint64_t u)
{
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    while (n)
        *p++ = tmp[--n];
    return p;
}

static const uint64_t pow10_u64[20] = {1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL, 10000000ULL,
    100000000ULL, 1000000000ULL, 10000000000ULL, 100000000000ULL, 1000000000000ULL, 10000000000000ULL,
    100000000000000ULL, 1000000000000000ULL, 10000000000000000ULL, 100000000000000000ULL,
    1000000000000000000ULL, 10000000000000000000ULL};

int hash_fmt_g17(char *buf, double v)
{
    if (v == 0)
        return (int)strlen(strcpy(buf, signbit(v) ? "-0" : "0"));
    if (!isfinite(v))
        return snprintf(buf, 32, "%.17g", v);
    char *p = buf;
    double a = fabs(v);
    if (a < 9007199254740992.0 && a == floor(a)) { /* an integer below 2^53: its digits */
        if (v < 0)
            *p++ = '-';
        p = put_u64(p, (uint64_t)a);
        *p = '\0';
        return (int)(p - buf);
    }
    int e2;
    double fr = frexp(a, &e2); /* a = fr * 2^e2, fr in [0.5, 1) */
    uint64_t m = (uint64_t)ldexp(fr, 53); /* a = m * 2^(e2-53) */
    int q = e2 - 53;
    /* the decimal exponent: 10^e <= a < 10^(e+1) */
    /* the decimal exponent: an estimate from the binary one, set right against the powers
     * (a wrong e is caught below: D then has 16 or 18 digits, and printf is asked) */
    static const double p10[] = {1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8,
                                 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18};
    int e = (int)floor((e2 - 1) * 0.30102999566398120);
    if (e < -5 || e > 17)
        return snprintf(buf, 32, "%.17g", v);
    if (a >= p10[e + 1 + 5])
        e++;
    else if (a < p10[e + 5])
        e--;
    int k = 16 - e; /* D = round(a * 10^k), 17 digits */
    if (e < -4 || e > 16 || k > 22 || q > 0 || q < -127)
        return snprintf(buf, 32, "%.17g", v);
    /* a * 10^k = m * 10^k * 2^q exactly, as a 128-bit integer shifted right by -q */
    unsigned __int128 x = (unsigned __int128)m;
    int kk = k;
    while (kk > 0) {
        int step = kk > 19 ? 19 : kk;
        x *= pow10_u64[step];
        kk -= step;
    }
    int sh = -q;
    unsigned __int128 ip, rem, half;
    if (sh >= 128) {
        return snprintf(buf, 32, "%.17g", v);
    } else if (sh == 0) {
        ip = x;
        rem = 0;
        half = 1; /* no fraction */
    } else {
        /* x may be up to 53 + 73 bits: within 128 */
        ip = x >> sh;
        rem = x & ((((unsigned __int128)1) << sh) - 1);
        half = ((unsigned __int128)1) << (sh - 1);
    }
    uint64_t D = (uint64_t)ip;
    if (sh > 0 && (rem > half || (rem == half && (D & 1))))
        D++;
    if (D >= pow10_u64[17]) { /* rounded up to 10^17: one more decimal place */
        return snprintf(buf, 32, "%.17g", v); /* rare: leave it to printf */
    }
    if (D < pow10_u64[16]) /* e was one too high */
        return snprintf(buf, 32, "%.17g", v);
    /* 17 digits of D with the decimal point after digit e+1 (e >= 0) or 0.000 before (e < 0) */
    char dig[18];
    for (int i = 16; i >= 0; i--) {
        dig[i] = (char)('0' + D % 10);
        D /= 10;
    }
    int nd = 17;
    while (nd > 1 && dig[nd - 1] == '0')
        nd--;
    if (v < 0)
        *p++ = '-';
    if (e >= 0) {
        for (int i = 0; i <= e && i < 17; i++)
            *p++ = i < nd ? dig[i] : '0';
        if (nd > e + 1) {
            *p++ = '.';
            for (int i = e + 1; i < nd; i++)
                *p++ = dig[i];
        }
    } else {
        *p++ = '0';
        *p++ = '.';
        for (int i = -1; i > e; i--)
            *p++ = '0';
        for (int i = 0; i < nd; i++)
            *p++ = dig[i];
    }
    *p = '\0';
    return (int)(p - buf);
}

/* <tag><len>:<bytes>; for text and blobs */
static void hash_sized(HashSink *h, char tag, const void *p, int n)
{
    char buf[32], *q = buf;
    *q++ = tag;
    q = put_u64(q, (uint64_t)(n < 0 ? 0 : n));
    *q++ = ':';
    sink_put(h, buf, (size_t)(q - buf));
    if (p)
        sink_put(h, p, (size_t)n);
    sink_put(h, ";", 1);
}

/* "I<int>;" and "F<%.17g>;" of a value into buf (64 bytes); their length. */
static size_t int_text(char *buf, long long v)
{
    char *p = buf;
    *p++ = 'I';
    if (v < 0) {
        *p++ = '-';
        p = put_u64(p, (uint64_t)0 - (uint64_t)v);
    } else {
        p = put_u64(p, (uint64_t)v);
    }
    *p++ = ';';
    return (size_t)(p - buf);
}

static size_t float_text(char *buf, double v)
{
    buf[0] = 'F';
    int k = hash_fmt_g17(buf + 1, v);
    buf[1 + k] = ';';
    return (size_t)k + 2;
}

/* One value, with its type: N; I<int>; F<%.17g>; T<len>:<bytes>; B<len>:<bytes>; */
static void hash_value(HashSink *h, DbStmt *s, int i)
{
    char buf[64];
    DbValue v;
    db_column_value(s, i, &v);
    switch (v.type) {
    case DB_NULL:
        sink_put(h, "N;", 2);
        break;
    case DB_INTEGER:
        sink_put(h, buf, int_text(buf, v.i64));
        break;
    case DB_FLOAT:
        sink_put(h, buf, float_text(buf, v.f64));
        break;
    default:
        hash_sized(h, v.type == DB_TEXT ? 'T' : 'B', v.p, v.n);
        break;
    }
}

/* The rows a dump reads: one run's (id, bound to ?1), or a part's (lo <= key < hi, either
 * NULL: no bound; no lo: a NULL key too), or (neither) every row. */
typedef struct HashRows {
    const char *id, *lo, *hi;
} HashRows;

/* Hash "table NAME\n" and every row of `SELECT cols FROM table WHERE … order` (which rows:
 * w, on the column key), one line per row; when lazy, nothing at all unless there is a row
 * (the judgements of v4: a store or a run without any hashes as before).
 * Returns 0 or -1 (the connection's error). */
static int hash_rows_as(Db *db, const char *table, const char *const *cols, const char *key, const char *order,
                        const HashRows *w, int lazy, HashSink *h)
{
    char sql[2048];
    size_t n = (size_t)snprintf(sql, sizeof sql, "SELECT ");
    for (int k = 0; cols[k]; k++)
        n += (size_t)snprintf(sql + n, sizeof sql - n, "%s%s", k ? "," : "", cols[k]);
    n += (size_t)snprintf(sql + n, sizeof sql - n, " FROM %s", table);
    if (w->id)
        n += (size_t)snprintf(sql + n, sizeof sql - n, " WHERE %s=?1", key);
    else if (w->lo && w->hi)
        n += (size_t)snprintf(sql + n, sizeof sql - n, " WHERE %s>=?1 AND %s<?2", key, key);
    else if (w->lo)
        n += (size_t)snprintf(sql + n, sizeof sql - n, " WHERE %s>=?1", key);
    else if (w->hi)
        n += (size_t)snprintf(sql + n, sizeof sql - n, " WHERE %s<?1 OR %s IS NULL", key, key);
    snprintf(sql + n, sizeof sql - n, " ORDER BY %s", order);
    DbStmt *s;
    if (db_prepare(db, sql, &s) != 0)
        return -1;
    int b = 1;
    if (w->id)
        db_bind_text(s, b++, w->id);
    if (w->lo)
        db_bind_text(s, b++, w->lo);
    if (w->hi)
        db_bind_text(s, b++, w->hi);
    if (!w->id)
        db_stream(s); /* many rows: row by row, not all of them in memory (a server's 674 MB) */
    int rc, rows = 0;
    if (!lazy) {
        sink_str(h, "table ");
        sink_str(h, table);
        sink_str(h, "\n");
    }
    while ((rc = db_step(s)) == DB_ROW) {
        if (lazy && rows++ == 0) {
            sink_str(h, "table ");
            sink_str(h, table);
            sink_str(h, "\n");
        }
        for (int i = 0, nc = db_column_count(s); i < nc; i++)
            hash_value(h, s, i);
        sink_put(h, "\n", 1);
    }
    db_finalize(s);
    return rc == DB_DONE ? 0 : -1;
}

/* The rows w of the tables, in key order: the runs with the columns run_cols, their timing
 * points and events, and (judgements) their past judgements (v4) and advice (v5), these two
 * only when there are some. */
static int hash_tables(Db *db, const HashRows *w, const char *const *run_cols, int judgements, HashSink *h)
{
    const struct {
        const char        *table;
        const char *const *cols;
        const char        *key, *order;
    } tabs[] = {
        {"runs", run_cols, "id", "id"},
        {"timing", columns_timing, "run_id", "run_id, idx"},
        {"events", columns_event, "run_id", "run_id, seq"},
        {"judgements", columns_judgement, "run_id", "run_id, seq"},
        {"advice", columns_advice, "run_id", "run_id"},
    };
    for (int i = 0; i < 5; i++) {
        if (i == 3 && !judgements)
            continue;
        if (hash_rows_as(db, tabs[i].table, tabs[i].cols, tabs[i].key, tabs[i].order, w, i >= 3, h) < 0)
            return -1;
    }
    return 0;
}

int hash_content(Db *db, const char *id, uint64_t *h)
{
    HashSink k = SINK_FNV(*h);
    HashRows w = {id, NULL, NULL};
    int rc = hash_tables(db, &w, columns_run, 1, &k);
    *h = k.h;
    return rc;
}

/* ---- the store's content hash in parts (issue 27: one FNV-1a stream over the 420 MB dump of
 * 10^5 runs was 1.1 s, its reading and folding one after the other on one core).  A part is
 * the runs whose id begins with one hex digit and every row of theirs; ids are random, so the
 * parts are of a size, and each is hashed on its own: on n connections in one snapshot, n
 * threads take the parts in turn.  The value does not depend on n. ---- */

static const char *const part_bound[HASH_PARTS - 1] = {"1", "2", "3", "4", "5", "6", "7", "8",
                                                       "9", "a", "b", "c", "d", "e", "f"};

int hash_part(Db *db, int part, uint64_t *digest)
{
    XXH3_state_t *x = XXH3_createState();
    unsigned char *buf = malloc(1 << 16);
    int rc = -1;
    if (x && buf && XXH3_64bits_reset(x) == XXH_OK) {
        HashSink k = {0, x, buf, 0, 1 << 16};
        HashRows w = {NULL, part > 0 ? part_bound[part - 1] : NULL, part < HASH_PARTS - 1 ? part_bound[part] : NULL};
        rc = hash_tables(db, &w, columns_run, 1, &k);
        sink_flush(&k);
        *digest = XXH3_64bits_digest(x);
    }
    free(buf);
    XXH3_freeState(x);
    return rc;
}

typedef struct PartWork {
    Db *const  *dbs;
    uint64_t   *digest;
    atomic_int  next;   /* the next part to take */
    atomic_int  failed; /* 1 + the connection that failed, or 0 */
} PartWork;

typedef struct PartWorker {
    PartWork *pw;
    int       i; /* its connection */
} PartWorker;

static void *part_worker(void *arg)
{
    PartWorker *me = arg;
    PartWork *pw = me->pw;
    for (int p; !atomic_load(&pw->failed) && (p = atomic_fetch_add(&pw->next, 1)) < HASH_PARTS;) {
        if (hash_part(pw->dbs[me->i], p, &pw->digest[p]) < 0) {
            int none = 0;
            atomic_compare_exchange_strong(&pw->failed, &none, 1 + me->i);
        }
    }
    return NULL;
}

int hash_parts(Db *const *dbs, int n, uint64_t digest[HASH_PARTS], int *which)
{
    enum { MAX_WORKERS = 8 };
    if (n > MAX_WORKERS)
        n = MAX_WORKERS;
    PartWork pw = {dbs, digest, 0, 0};
    PartWorker wk[MAX_WORKERS];
    pthread_t th[MAX_WORKERS];
    int started[MAX_WORKERS] = {0};
    for (int i = 0; i < n; i++) {
        wk[i] = (PartWorker){&pw, i};
        started[i] = i > 0 && pthread_create(&th[i], NULL, part_worker, &wk[i]) == 0;
    }
    part_worker(&wk[0]); /* connection 0's parts here; a thread that did not start: the others take its parts */
    for (int i = 1; i < n; i++)
        if (started[i])
            pthread_join(th[i], NULL);
    int f = atomic_load(&pw.failed);
    if (which)
        *which = f ? f - 1 : 0;
    return f ? -1 : 0;
}

uint64_t hash_parts_fold(const char *head, const uint64_t digest[HASH_PARTS])
{
    char text[64 + HASH_PARTS * 17];
    size_t n = (size_t)snprintf(text, 64, "%s", head);
    for (int p = 0; p < HASH_PARTS; p++) {
        hex16(digest[p], text + n);
        n += 16;
        text[n++] = '\n';
    }
    return XXH3_64bits(text, n);
}

/* The columns a judgement sets (scores rescore) or a trainer may change (the driver's
 * name: scores rename-driver), and the checksum over them. */
static int judged_column(const char *c)
{
    static const char *const judged[] = {"driver", "on_time", "score", "policy_hash", "policy", "fuel_bonus",
                                         "unfinished_penalty", "checksum", NULL};
    size_t len = strlen(c);
    if (len > 8 && strcmp(c + len - 8, "_penalty") == 0)
        return 1;
    for (int i = 0; judged[i]; i++)
        if (strcmp(c, judged[i]) == 0)
            return 1;
    return 0;
}

int hash_recorded(Db *db, const char *id, uint64_t *h)
{
    const char *cols[64];
    int k = 0;
    for (int i = 0; columns_run[i] && k < 63; i++)
        if (!judged_column(columns_run[i]))
            cols[k++] = columns_run[i];
    cols[k] = NULL;
    HashSink sk = SINK_FNV(*h);
    HashRows w = {id, NULL, NULL};
    int rc = hash_tables(db, &w, cols, 0, &sk);
    *h = sk.h;
    return rc;
}

int hash_run_checksum_db(Db *db, const char *id, char out[17])
{
    /* every run column but the checksum itself */
    const char *cols[64];
    int k = 0;
    for (int i = 0; columns_run[i] && k < 63; i++)
        if (strcmp(columns_run[i], "checksum") != 0)
            cols[k++] = columns_run[i];
    cols[k] = NULL;
    DbStmt *s;
    if (db_prepare(db, "SELECT 1 FROM runs WHERE id=?1", &s) != 0)
        return -1;
    db_bind_text(s, 1, id);
    int rc = db_step(s);
    db_finalize(s);
    if (rc == DB_DONE)
        return 1;
    if (rc != DB_ROW)
        return -1;
    HashSink h = SINK_FNV(ED_FNV_OFFSET);
    HashRows w = {id, NULL, NULL};
    sink_str(&h, "ecodrive-run v3\n");
    if (hash_tables(db, &w, cols, 1, &h) < 0)
        return -1;
    hex16(h.h, out);
    return 0;
}

int hash_run_checksum(sqlite3 *lite, const char *id, char out[17])
{
    Db *db = db_wrap_sqlite(lite, 0);
    int rc = db ? hash_run_checksum_db(db, id, out) : -1;
    db_close(db);
    return rc;
}

int hash_run_verified(Db *db, const char *id, const char *stored)
{
    char got[17];
    int c = hash_run_checksum_db(db, id, got);
    if (c < 0)
        return -1;
    return c == 0 && stored && strcmp(stored, got) == 0;
}

int hash_signed_list(Db *db, const char *sql, const char *a, const char *b, const char *c, HashSigned **out,
                      long *n)
{
    *out = NULL;
    *n = 0;
    DbStmt *s;
    if (db_prepare(db, sql, &s) != 0)
        return -1;
    const char *binds[] = {a, b, c};
    for (int i = 0; i < 3; i++)
        if (binds[i])
            db_bind_text(s, i + 1, binds[i]);
    int rc, cap = 0, k = 0;
    while ((rc = db_step(s)) == DB_ROW) {
        HashSigned *nv = ed_grow(*out, k, &cap, 16, sizeof **out);
        if (!nv) {
            rc = DB_ERROR;
            break;
        }
        *out = nv;
        const char *id = db_column_text(s, 0), *sum = db_column_text(s, 1);
        HashSigned *e = &(*out)[k];
        ed_strlcpy(e->id, id ? id : "", sizeof e->id);
        ed_strlcpy(e->checksum, sum ? sum : "", sizeof e->checksum);
        e->had_checksum = sum != NULL;
        k++;
    }
    db_finalize(s);
    *n = k;
    if (rc != DB_DONE)
        goto fail;
    for (long i = 0; i < *n; i++) { /* after the walk: a server's connection runs one statement at a time */
        HashSigned *e = &(*out)[i];
        int v = hash_run_verified(db, e->id, e->had_checksum ? e->checksum : NULL);
        if (v < 0)
            goto fail;
        e->ok = v;
    }
    return 0;
fail:
    free(*out);
    *out = NULL;
    *n = 0;
    return -1;
}

int hash_resign(Db *db, const HashSigned *v, long n, long *unverified)
{
    long bad = 0;
    DbStmt *upd;
    if (db_prepare(db, "UPDATE runs SET checksum=?1 WHERE id=?2", &upd) != 0)
        return -1;
    for (long i = 0; i < n; i++) {
        char sum[17];
        if (!v[i].ok) {
            /* not verified before the change: its old checksum (or none) stays, so `scores check`
             * and import still see a run that does not match; never signed here */
            if (v[i].had_checksum)
                db_bind_text(upd, 1, v[i].checksum);
            else
                db_bind_null(upd, 1);
            bad++;
        } else {
            if (hash_run_checksum_db(db, v[i].id, sum) != 0) {
                db_finalize(upd);
                return -1;
            }
            db_bind_text(upd, 1, sum);
        }
        db_bind_text(upd, 2, v[i].id);
        if (db_step_done(upd) < 0) {
            db_finalize(upd);
            return -1;
        }
    }
    db_finalize(upd);
    if (unverified)
        *unverified = bad;
    return 0;
}

void hash_options(const char *options, char out[17])
{
    if (!options) {
        out[0] = '\0';
        return;
    }
    hex16(ed_fnv1a(ED_FNV_OFFSET, options, strlen(options)), out);
}
