/* hash.c — the hashes over a store's rows (hash.h): the content hash, FNV-1a 64
 * over a canonical dump of every row, each value with its type, so equal
 * content gives an equal hash whatever the page layout.  hash_content
 * also hashes one run, for import to tell a duplicate from a conflict. */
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
#include <string.h>

/* Where the canonical dump goes: folded into h at once, or (pipe set) appended to the pipe's
 * chunks for another thread to fold (hash_content_piped) — the same bytes in the same order,
 * so the same FNV-1a stream. */
typedef struct HashPipe HashPipe;
typedef struct HashSink {
    uint64_t  h;
    HashPipe *pipe;
    unsigned char *buf; /* the chunk being filled (pipe only) */
    size_t    len, cap;
    size_t    raw;      /* where the open run of bytes' header is in buf, or RAW_NONE */
    uint32_t  rawn;     /* its length so far (written into the header when it closes) */
} HashSink;
#define RAW_NONE ((size_t)-1)
/* A chunk is a list of ops: PIPE_RAW, a 4-byte length and that many bytes of the dump;
 * PIPE_INT / PIPE_FLOAT and the 8 bytes of a long long / double, whose text the folder writes. */
enum { PIPE_RAW, PIPE_INT, PIPE_FLOAT };

static void pipe_put(HashSink *k, const void *p, size_t n);

static inline void fnv(HashSink *k, const void *p, size_t n)
{
    if (!k->pipe) {
        k->h = ed_fnv1a(k->h, p, n);
    } else if (k->raw != RAW_NONE && n < k->cap - k->len) { /* the common case: the open run grows */
        memcpy(k->buf + k->len, p, n);
        k->len += n;
        k->rawn += (uint32_t)n;
    } else {
        pipe_put(k, p, n);
    }
}

/* 16 hex digits, as text_hash_hex (text.c) writes them */
static void hex16(uint64_t h, char out[17])
{
    snprintf(out, 17, "%016llx", (unsigned long long)h);
}

static void fnv_str(HashSink *h, const char *s)
{
    fnv(h, s, strlen(s));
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
    fnv(h, buf, (size_t)(q - buf));
    if (p)
        fnv(h, p, (size_t)n);
    fnv(h, ";", 1);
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

static void pipe_put_num(HashSink *k, unsigned char op, const void *v8);

/* One value, with its type: N; I<int>; F<%.17g>; T<len>:<bytes>; B<len>:<bytes>; (a pipe is
 * given a number as it is, and the folding thread writes its text) */
static void hash_value(HashSink *h, DbStmt *s, int i)
{
    char buf[64];
    DbValue v;
    db_column_value(s, i, &v);
    switch (v.type) {
    case DB_NULL:
        fnv(h, "N;", 2);
        break;
    case DB_INTEGER:
    case DB_FLOAT: { /* a number: to the pipe as it is (formatted there), or formatted and folded here */
        int f = v.type == DB_FLOAT;
        if (h->pipe)
            pipe_put_num(h, f ? PIPE_FLOAT : PIPE_INT, f ? (const void *)&v.f64 : (const void *)&v.i64);
        else
            fnv(h, buf, f ? float_text(buf, v.f64) : int_text(buf, v.i64));
        break;
    }
    default:
        hash_sized(h, v.type == DB_TEXT ? 'T' : 'B', v.p, v.n);
        break;
    }
}

/* Hash "table NAME\n" and every row of `SELECT cols FROM table tail` (id bound to
 * ?1 when not NULL), one line per row; when lazy, nothing at all unless there is a row
 * (the judgements of v4: a store or a run without any hashes as before).
 * Returns 0 or -1 (SQLite error). */
static int hash_rows_as(Db *db, const char *table, const char *const *cols, const char *tail,
                        const char *id, int lazy, HashSink *h)
{
    char sql[2048];
    size_t n = (size_t)snprintf(sql, sizeof sql, "SELECT ");
    for (int k = 0; cols[k]; k++)
        n += (size_t)snprintf(sql + n, sizeof sql - n, "%s%s", k ? "," : "", cols[k]);
    snprintf(sql + n, sizeof sql - n, " FROM %s %s", table, tail);
    DbStmt *s;
    if (db_prepare(db, sql, &s) != 0)
        return -1;
    if (id)
        db_bind_text(s, 1, id);
    else
        db_stream(s); /* a whole table: row by row, not all of it in memory (a server's 674 MB) */
    int rc, rows = 0;
    if (!lazy) {
        fnv_str(h, "table ");
        fnv_str(h, table);
        fnv_str(h, "\n");
    }
    while ((rc = db_step(s)) == DB_ROW) {
        if (lazy && rows++ == 0) {
            fnv_str(h, "table ");
            fnv_str(h, table);
            fnv_str(h, "\n");
        }
        for (int i = 0, nc = db_column_count(s); i < nc; i++)
            hash_value(h, s, i);
        fnv(h, "\n", 1);
    }
    db_finalize(s);
    return rc == DB_DONE ? 0 : -1;
}

/* Every row of the four tables, or (id not NULL) of one run, in key order: the runs with the
 * columns run_cols, their timing points and events, and (judgements) their past judgements
 * (v4), only when a run has some. */
static int hash_tables(Db *db, const char *id, const char *const *run_cols, int judgements, HashSink *h)
{
    const struct {
        const char        *table;
        const char *const *cols;
        const char        *one, *all; /* the tail for one run (?1 its id), for every run */
    } tabs[] = {
        {"runs", run_cols, "WHERE id=?1", "ORDER BY id"},
        {"timing", columns_timing, "WHERE run_id=?1 ORDER BY idx", "ORDER BY run_id, idx"},
        {"events", columns_event, "WHERE run_id=?1 ORDER BY seq", "ORDER BY run_id, seq"},
        {"judgements", columns_judgement, "WHERE run_id=?1 ORDER BY seq", "ORDER BY run_id, seq"},
        {"advice", columns_advice, "WHERE run_id=?1", "ORDER BY run_id"},
    };
    for (int i = 0; i < 5; i++) {
        if (i == 3 && !judgements)
            continue;
        if (hash_rows_as(db, tabs[i].table, tabs[i].cols, id ? tabs[i].one : tabs[i].all, id, i >= 3, h) < 0)
            return -1;
    }
    return 0;
}

int hash_content(Db *db, const char *id, uint64_t *h)
{
    HashSink k = {*h, NULL, NULL, 0, 0, RAW_NONE, 0};
    int rc = hash_tables(db, id, columns_run, 1, &k);
    *h = k.h;
    return rc;
}

/* ---- the whole store's hash, pipelined (issue 27: `scores hash` of 10^5 runs took 1.8 s, a
 * quarter of it FNV over 260 MB of traces).  FNV-1a is one stream and cannot be split, but
 * reading the rows and folding their bytes can overlap: a reader thread walks the tables on
 * the connection (nobody else uses it meanwhile) and appends the canonical dump to chunks;
 * this thread folds the chunks in order.  A chunk belongs to the reader while it is not
 * `full`, to the folder while it is; the flag changes under the mutex only. ---- */

#define PIPE_SLOTS 4

struct HashPipe {
    pthread_mutex_t mu;
    pthread_cond_t  cv; /* a chunk handed over or given back, or the reader done */
    unsigned char  *slot[PIPE_SLOTS];
    size_t          used[PIPE_SLOTS], chunk;
    int             full[PIPE_SLOTS];
    int             fill, fold; /* the slot the reader fills, the one folded next */
    int             done, rc;   /* the reader has handed over its last chunk; its result */
    Db             *db;
};

/* The open run of bytes closed: its length into its header. */
static void raw_close(HashSink *k)
{
    if (k->raw != RAW_NONE)
        memcpy(k->buf + k->raw, &k->rawn, 4);
    k->raw = RAW_NONE;
}

/* Hand the chunk being filled to the folder and take the next slot when it is free. */
static void pipe_flush(HashSink *k)
{
    HashPipe *p = k->pipe;
    raw_close(k);
    if (k->len == 0)
        return;
    pthread_mutex_lock(&p->mu);
    p->used[p->fill] = k->len;
    p->full[p->fill] = 1;
    p->fill = (p->fill + 1) % PIPE_SLOTS;
    pthread_cond_broadcast(&p->cv);
    while (p->full[p->fill])
        pthread_cond_wait(&p->cv, &p->mu);
    pthread_mutex_unlock(&p->mu);
    k->buf = p->slot[p->fill];
    k->len = 0;
}

static void pipe_put(HashSink *k, const void *src, size_t n)
{
    const unsigned char *b = src;
    while (n > 0) {
        if (k->raw == RAW_NONE) { /* open a run of bytes */
            if (k->cap - k->len < 6)
                pipe_flush(k);
            k->buf[k->len] = PIPE_RAW;
            k->raw = k->len + 1;
            k->rawn = 0;
            k->len += 5;
        }
        size_t room = k->cap - k->len, m = n < room ? n : room;
        memcpy(k->buf + k->len, b, m);
        k->len += m;
        k->rawn += (uint32_t)m;
        b += m;
        n -= m;
        if (k->len == k->cap)
            pipe_flush(k);
    }
}

static void pipe_put_num(HashSink *k, unsigned char op, const void *v8)
{
    raw_close(k);
    if (k->cap - k->len < 9)
        pipe_flush(k);
    k->buf[k->len] = op;
    memcpy(k->buf + k->len + 1, v8, 8);
    k->len += 9;
}

/* Fold one chunk's ops into h. */
static uint64_t pipe_fold(uint64_t h, const unsigned char *c, size_t n)
{
    char buf[64];
    for (size_t i = 0; i < n;) {
        unsigned char op = c[i];
        if (op == PIPE_RAW) {
            uint32_t m;
            memcpy(&m, c + i + 1, 4);
            h = ed_fnv1a(h, c + i + 5, m);
            i += 5 + (size_t)m;
        } else {
            if (op == PIPE_INT) {
                long long v;
                memcpy(&v, c + i + 1, 8);
                h = ed_fnv1a(h, buf, int_text(buf, v));
            } else {
                double v;
                memcpy(&v, c + i + 1, 8);
                h = ed_fnv1a(h, buf, float_text(buf, v));
            }
            i += 9;
        }
    }
    return h;
}

static void *pipe_reader(void *arg)
{
    HashPipe *p = arg;
    HashSink k = {0, p, p->slot[0], 0, p->chunk, RAW_NONE, 0};
    int rc = hash_tables(p->db, NULL, columns_run, 1, &k);
    pipe_flush(&k);
    pthread_mutex_lock(&p->mu);
    p->rc = rc;
    p->done = 1;
    pthread_cond_broadcast(&p->cv);
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

int hash_content_piped(Db *db, uint64_t *h, size_t chunk, void (*meanwhile)(void *), void *arg)
{
    HashPipe p;
    memset(&p, 0, sizeof p);
    p.chunk = chunk >= 16 ? chunk : chunk ? 16 : (size_t)1 << 20; /* room for an op and a byte */
    p.db = db;
    int ok = 1;
    for (int i = 0; i < PIPE_SLOTS; i++)
        ok = (p.slot[i] = malloc(p.chunk)) != NULL && ok;
    pthread_t th;
    int started = 0;
    if (ok && pthread_mutex_init(&p.mu, NULL) == 0) {
        if (pthread_cond_init(&p.cv, NULL) == 0) {
            started = pthread_create(&th, NULL, pipe_reader, &p) == 0;
            if (!started)
                pthread_cond_destroy(&p.cv);
        }
        if (!started)
            pthread_mutex_destroy(&p.mu);
    }
    if (!started) { /* no memory or no thread: the same stream, read and folded here */
        for (int i = 0; i < PIPE_SLOTS; i++)
            free(p.slot[i]);
        if (meanwhile)
            meanwhile(arg);
        return hash_content(db, NULL, h);
    }
    if (meanwhile) /* while the reader starts */
        meanwhile(arg);
    uint64_t v = *h;
    pthread_mutex_lock(&p.mu);
    for (;;) {
        while (!p.full[p.fold] && !p.done)
            pthread_cond_wait(&p.cv, &p.mu);
        if (!p.full[p.fold])
            break; /* done, and every chunk it handed over is folded */
        int i = p.fold;
        pthread_mutex_unlock(&p.mu);
        v = pipe_fold(v, p.slot[i], p.used[i]);
        pthread_mutex_lock(&p.mu);
        p.full[i] = 0;
        p.fold = (i + 1) % PIPE_SLOTS;
        pthread_cond_broadcast(&p.cv);
    }
    int rc = p.rc;
    pthread_mutex_unlock(&p.mu);
    pthread_join(th, NULL);
    pthread_cond_destroy(&p.cv);
    pthread_mutex_destroy(&p.mu);
    for (int i = 0; i < PIPE_SLOTS; i++)
        free(p.slot[i]);
    if (rc == 0)
        *h = v;
    return rc;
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
    HashSink sk = {*h, NULL, NULL, 0, 0, RAW_NONE, 0};
    int rc = hash_tables(db, id, cols, 0, &sk);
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
    HashSink h = {ED_FNV_OFFSET, NULL, NULL, 0, 0, RAW_NONE, 0};
    fnv_str(&h, "ecodrive-run v3\n");
    if (hash_tables(db, id, cols, 1, &h) < 0)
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
