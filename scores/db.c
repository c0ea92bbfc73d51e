/* db.c — the store's SQL interface over SQLite and over PostgreSQL (libpq); see db.h.
 * SQLite: each call is the sqlite3_ call of the same name.  PostgreSQL: a statement is
 * its translated text and its parameters (text, blobs binary); the first db_step runs
 * it (PQexecParams) and later steps walk the result's rows. */
#include "db.h"

#include "../src/dynlib.h"
#include "../src/err.h"

#include <ctype.h>
#include <libpq-fe.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* libpq is loaded when a server is first named (issue 27): linked in, its start-up (libssl,
 * Kerberos, LDAP, GnuTLS and their constructors) cost every command ~9 ms of CPU — a fifth of
 * a leaderboard — though a store on a file never calls it.  Every PQ call below goes through
 * this table, filled by pq_load from libpq.so.5 (Debian's libpq5) with src/dynlib.c, as cairo, ICU
 * and libxml2 are. */
#define PQ_FUNCS(X)                                                                                                   \
    X(PQclear) X(PQcmdStatus) X(PQcmdTuples) X(PQconninfoFree) X(PQconninfoParse) X(PQconnectdbParams)              \
    X(PQenterPipelineMode) X(PQerrorMessage)                                                                          \
    X(PQexec) X(PQexecParams) X(PQexitPipelineMode) X(PQfinish) X(PQfreemem) X(PQftype) X(PQgetResult)              \
    X(PQgetisnull) X(PQgetlength) X(PQgetvalue) X(PQnfields) X(PQntuples) X(PQpipelineSync)                         \
    X(PQresultErrorMessage) X(PQresultStatus) X(PQsendQueryParams) X(PQsetNoticeProcessor) X(PQsetSingleRowMode)     \
    X(PQstatus) X(PQunescapeBytea)
DYNLIB_TABLE(pq_lib, PQ_FUNCS, "libpq.so.5", "libpq5", "PostgreSQL's client library");

/* 0 when libpq is there (loaded now or before), else -1 with why. */
static int pq_load(char *why, size_t n)
{
    return dynlib_load(&pq_lib, why, n);
}
#define PQ_CALL(f) DYNLIB_FN(pq_lib, f)
#define PQclear PQ_CALL(PQclear)
#define PQcmdStatus PQ_CALL(PQcmdStatus)
#define PQcmdTuples PQ_CALL(PQcmdTuples)
#define PQconninfoFree PQ_CALL(PQconninfoFree)
#define PQconninfoParse PQ_CALL(PQconninfoParse)
#define PQconnectdbParams PQ_CALL(PQconnectdbParams)
#define PQenterPipelineMode PQ_CALL(PQenterPipelineMode)
#define PQerrorMessage PQ_CALL(PQerrorMessage)
#define PQexec PQ_CALL(PQexec)
#define PQexecParams PQ_CALL(PQexecParams)
#define PQexitPipelineMode PQ_CALL(PQexitPipelineMode)
#define PQfinish PQ_CALL(PQfinish)
#define PQfreemem PQ_CALL(PQfreemem)
#define PQftype PQ_CALL(PQftype)
#define PQgetResult PQ_CALL(PQgetResult)
#define PQgetisnull PQ_CALL(PQgetisnull)
#define PQgetlength PQ_CALL(PQgetlength)
#define PQgetvalue PQ_CALL(PQgetvalue)
#define PQnfields PQ_CALL(PQnfields)
#define PQntuples PQ_CALL(PQntuples)
#define PQpipelineSync PQ_CALL(PQpipelineSync)
#define PQresultErrorMessage PQ_CALL(PQresultErrorMessage)
#define PQresultStatus PQ_CALL(PQresultStatus)
#define PQsendQueryParams PQ_CALL(PQsendQueryParams)
#define PQsetNoticeProcessor PQ_CALL(PQsetNoticeProcessor)
#define PQsetSingleRowMode PQ_CALL(PQsetSingleRowMode)
#define PQstatus PQ_CALL(PQstatus)
#define PQunescapeBytea PQ_CALL(PQunescapeBytea)

/* type oids (catalog/pg_type_d.h, stable since forever) */
#define OID_BOOL    16
#define OID_BYTEA   17
#define OID_INT8    20
#define OID_INT2    21
#define OID_INT4    23
#define OID_FLOAT4  700
#define OID_FLOAT8  701
#define OID_NUMERIC 1700
#define OID_TEXT    25

struct Db {
    sqlite3 *lite;
    int      owned;
    PGconn  *pg;
    char    *uri;             /* the server's URI as given (db_connect_again) */
    long     changes;
    int      in_tx;           /* inside BEGIN … COMMIT/ROLLBACK */
    int      queued;          /* INSERTs sent in pipeline mode, their results not read yet */
    char     err[512];
};

static int pg_flush(Db *db);
#define DB_QUEUE_MAX 256

struct DbStmt {
    Db           *db;
    sqlite3_stmt *lite;
    /* server */
    char         *sql;
    int           np;
    unsigned long long used; /* $1 … $64 the text refers to (an unused one is declared text) */
    char        **val;
    int          *len, *fmt;
    Oid          *type;
    PGresult     *res;
    int           row, nrows;
    unsigned char *blob;      /* db_column_blob's decoded bytea, of (blob_row, blob_col) */
    size_t        blob_len;
    int           blob_row, blob_col;
    int           stream;     /* db_stream: rows one at a time (libpq's single-row mode) */
    int           streaming, done; /* the query sent and not drained; its last row read */
};

int db_is_server(const char *where)
{
    return where && (strncmp(where, "postgresql://", 13) == 0 || strncmp(where, "postgres://", 11) == 0);
}

typedef struct Buf {
    char  *p;
    size_t n, cap;
    int    oom;
} Buf;

static void put(Buf *b, const char *s, size_t n)
{
    if (b->oom)
        return;
    if (b->n + n + 1 > b->cap) {
        size_t c = (b->cap ? b->cap * 2 : 256) + n;
        char *g = realloc(b->p, c);
        if (!g) {
            b->oom = 1;
            return;
        }
        b->p = g;
        b->cap = c;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
}

int db_uri_public(const char *uri, char *out, size_t n)
{
    Buf b = {0};
    const char *p = strstr(uri, "://");
    const char *auth = p ? p + 3 : uri;
    const char *end = auth + strcspn(auth, "/?");
    const char *at = NULL;
    for (const char *q = auth; q < end; q++)
        if (*q == '@')
            at = q;
    const char *colon = at ? memchr(auth, ':', (size_t)(at - auth)) : NULL;
    const char *query = strchr(end, '?');
    if (colon) { /* user:secret@host -> user@host */
        put(&b, uri, (size_t)(colon - uri));
        put(&b, at, (size_t)((query ? query : at + strlen(at)) - at));
    } else {
        put(&b, uri, (size_t)((query ? query : uri + strlen(uri)) - uri));
    }
    int first = 1;
    for (const char *q = query; q && *q;) { /* the parameters but password=… */
        q++;
        size_t len = strcspn(q, "&");
        if (len && strncmp(q, "password=", 9) != 0) {
            put(&b, first ? "?" : "&", 1);
            put(&b, q, len);
            first = 0;
        }
        q += len;
    }
    put(&b, "", 0);
    int rc = b.oom || ed_strlcpy(out, b.p, n) >= n ? -1 : 0;
    free(b.p);
    return rc;
}

Db *db_wrap_sqlite(sqlite3 *lite, int owned)
{
    Db *db = calloc(1, sizeof *db);
    if (db) {
        db->lite = lite;
        db->owned = owned;
    }
    return db;
}

static void quiet(void *arg, const char *msg)
{
    (void)arg;
    (void)msg; /* NOTICEs (IF NOT EXISTS …) are no output of ecodrive's */
}

/* libpq's message as one line */
static void one_line(char *dst, size_t n, const char *msg)
{
    ed_strlcpy(dst, msg && *msg ? msg : "unknown error", n);
    size_t k = strlen(dst);
    while (k > 0 && (dst[k - 1] == '\n' || dst[k - 1] == ' '))
        dst[--k] = '\0';
    for (char *p = dst; *p; p++)
        if (*p == '\n' || *p == '\t')
            *p = ' ';
}

/* service NAME is defined in the service file at path: a line "[NAME]" (libpq's own rule) */
static int service_in(const char *path, const char *name)
{
    FILE *f = path ? fopen(path, "r") : NULL;
    if (!f)
        return 0;
    char line[512];
    int found = 0;
    size_t k = strlen(name);
    while (!found && fgets(line, sizeof line, f)) {
        char *p = line;
        while (isspace((unsigned char)*p))
            p++;
        size_t e = strlen(p);
        while (e && isspace((unsigned char)p[e - 1]))
            p[--e] = '\0';
        found = e == k + 2 && p[0] == '[' && p[e - 1] == ']' && strncmp(p + 1, name, k) == 0;
    }
    fclose(f);
    return found;
}

#ifndef ED_PG_SYSCONFDIR
#define ED_PG_SYSCONFDIR "/etc/postgresql-common" /* Debian's libpq: pg_config --sysconfdir */
#endif

int db_uri_check(const char *uri, char *why, size_t n)
{
    if (pq_load(why, n) < 0) /* no client library: no server store either, said now */
        return -1;
    char *msg = NULL;
    PQconninfoOption *opts = PQconninfoParse(uri, &msg);
    if (!opts) { /* a bad %-escape, an unknown parameter, a malformed URI */
        one_line(why, n, msg ? msg : "out of memory");
        PQfreemem(msg);
        return -1;
    }
    static const struct { const char *key, *values; } enums[] = {
        {"sslmode", "disable allow prefer require verify-ca verify-full"},
        {"gssencmode", "disable prefer require"},
        {"channel_binding", "disable prefer require"},
        {"target_session_attrs", "any read-write read-only primary standby prefer-standby"},
        {"load_balance_hosts", "disable random"},
        {"sslnegotiation", "postgres direct"},
    };
    int rc = 0;
    const char *dbname = NULL;
    for (PQconninfoOption *o = opts; o->keyword && rc == 0; o++) {
        if (!o->val)
            continue;
        if (strcmp(o->keyword, "dbname") == 0)
            dbname = o->val;
        for (size_t i = 0; i < sizeof enums / sizeof enums[0]; i++) {
            if (strcmp(o->keyword, enums[i].key) != 0)
                continue;
            const char *v = enums[i].values;
            size_t k = strlen(o->val);
            int ok = 0;
            for (const char *w = v; *w && !ok; w += strcspn(w, " "), w += *w == ' ')
                ok = k && strncmp(w, o->val, k) == 0 && (w[k] == ' ' || w[k] == '\0');
            if (!ok) {
                snprintf(why, n, "%s '%.60s' is not one of %s", o->keyword, o->val, v);
                rc = -1;
            }
        }
        if (rc == 0 && (strcmp(o->keyword, "connect_timeout") == 0 || strcmp(o->keyword, "port") == 0)
            && (!*o->val || o->val[strspn(o->val, "0123456789,")] != '\0')) {
            snprintf(why, n, "%s '%.60s' is not a number", o->keyword, o->val);
            rc = -1;
        }
        if (rc == 0 && strcmp(o->keyword, "service") == 0) {
            /* where libpq looks: $PGSERVICEFILE (else ~/.pg_service.conf), then
             * $PGSYSCONFDIR/pg_service.conf (else its compiled-in directory's) */
            char user[1024] = "", sys[1024];
            const char *home = getenv("HOME"), *psf = getenv("PGSERVICEFILE"), *psd = getenv("PGSYSCONFDIR");
            if (psf)
                snprintf(user, sizeof user, "%s", psf);
            else if (home)
                snprintf(user, sizeof user, "%s/.pg_service.conf", home);
            snprintf(sys, sizeof sys, "%s/pg_service.conf", psd ? psd : ED_PG_SYSCONFDIR);
            if (!service_in(user, o->val) && !service_in(sys, o->val)) {
                snprintf(why, n, "service '%.60s' is defined neither in %s nor in %s", o->val,
                         *user ? user : "~/.pg_service.conf", sys);
                rc = -1;
            }
        }
    }
    /* a database named twice (the path and ?dbname=): libpq takes the query's, silently */
    const char *auth = strstr(uri, "://");
    auth = auth ? auth + 3 : uri;
    const char *slash = auth + strcspn(auth, "/?");
    if (rc == 0 && *slash == '/' && dbname) {
        size_t plen = strcspn(slash + 1, "?");
        const char *q = strchr(slash, '?');
        int in_query = 0;
        for (const char *p = q; p && *p; p += strcspn(p + 1, "&") + 1)
            in_query |= strncmp(p + 1, "dbname=", 7) == 0;
        if (plen && in_query) {
            snprintf(why, n, "the database is named twice, /%.*s in the path and dbname=%.60s in the query "
                     "(libpq would use the query's): give it once", (int)(plen > 60 ? 60 : plen), slash + 1, dbname);
            rc = -1;
        }
    }
    PQconninfoFree(opts);
    return rc;
}

int db_connect(Db **out, const char *uri, char *why, size_t n)
{
    *out = NULL;
    /* UTF-8 text, reals as their shortest exact text, no chatter: set at connection, unless the
     * URI or $PGOPTIONS gives options of its own (then once more, after) */
#define SESSION_OPTIONS "-c extra_float_digits=1 -c client_min_messages=warning -c DateStyle=ISO"
    int own = getenv("PGOPTIONS") == NULL; /* $PGOPTIONS: the user's, ours set after */
    const char *keys[] = {"connect_timeout", "client_encoding", "dbname", NULL, NULL};
    const char *vals[] = {"5", "UTF8", uri, NULL, NULL};
    if (own) { /* before the URI, so options in it win */
        keys[2] = "options", vals[2] = SESSION_OPTIONS;
        keys[3] = "dbname", vals[3] = uri;
    }
    if (pq_load(why, n) < 0)
        return -1;
    PGconn *c = PQconnectdbParams(keys, vals, 1);
    if (!c || PQstatus(c) != CONNECTION_OK) {
        one_line(why, n, c ? PQerrorMessage(c) : "out of memory");
        PQfinish(c);
        return -1;
    }
    PQsetNoticeProcessor(c, quiet, NULL);
    int ok = 1;
    if (!own || strstr(uri, "options=")) {
        PGresult *r = PQexec(c, "SET client_encoding = 'UTF8'; SET extra_float_digits = 1;"
                                " SET client_min_messages = warning; SET DateStyle = 'ISO'");
        ok = PQresultStatus(r) == PGRES_COMMAND_OK;
        PQclear(r);
    }
    Db *db = ok ? calloc(1, sizeof *db) : NULL;
    if (!db) {
        one_line(why, n, ok ? "out of memory" : PQerrorMessage(c));
        PQfinish(c);
        return -1;
    }
    db->pg = c;
    db->uri = strdup(uri);
    if (!db->uri) {
        one_line(why, n, "out of memory");
        db_close(db);
        return -1;
    }
    *out = db;
    return 0;
}

void db_analyze(Db *db)
{
    if (db->pg) /* best effort: a user who does not own the tables is skipped with a warning */
        (void)db_exec(db, "ANALYZE runs, timing, events, judgements, advice");
}

int db_connect_again(Db *db, Db **out, char *why, size_t n)
{
    *out = NULL;
    if (!db->pg) {
        snprintf(why, n, "not a server's connection");
        return -1;
    }
    return db_connect(out, db->uri, why, n);
}

void db_close(Db *db)
{
    if (!db)
        return;
    if (db->pg) {
        pg_flush(db);
        PQfinish(db->pg);
    }
    if (db->lite && db->owned)
        sqlite3_close_v2(db->lite);
    free(db->uri);
    free(db);
}

int db_server(const Db *db)
{
    return db->pg != NULL;
}

sqlite3 *db_sqlite(Db *db)
{
    return db ? db->lite : NULL;
}

const char *db_errmsg(Db *db)
{
    if (db->lite)
        return sqlite3_errmsg(db->lite);
    if (!db->err[0] || PQstatus(db->pg) == CONNECTION_BAD) /* the connection's own word when it went */
        one_line(db->err, sizeof db->err, PQerrorMessage(db->pg));
    return db->err;
}

long db_changes(Db *db)
{
    return db->lite ? sqlite3_changes(db->lite) : db->changes;
}

/* ---- the one translation ---- */

static int word_is(const char *w, size_t n, const char *s)
{
    return strlen(s) == n && memcmp(w, s, n) == 0;
}

/* The next word after p (spaces skipped): its start in *w, its length returned. */
static size_t next_word(const char *p, const char **w)
{
    while (*p == ' ' || *p == '\n')
        p++;
    *w = p;
    size_t n = 0;
    while (isalnum((unsigned char)p[n]) || p[n] == '_')
        n++;
    return n;
}

char *db_translate(const char *sql, int ddl)
{
    static const char *const types[][2] = {
        {"REAL", "DOUBLE PRECISION"}, {"INTEGER", "BIGINT"}, {"BLOB", "BYTEA"}, {"TEXT", "TEXT COLLATE \"C\""}};
    Buf b = {0};
    int bare = 0; /* bare ? parameters numbered in order */
    const char *p = sql;
    put(&b, "", 0);
    while (*p) {
        if (*p == '\'' || *p == '"') { /* a literal or a quoted name: as it is */
            const char *e = p + 1;
            while (*e && *e != *p)
                e++;
            if (*e)
                e++;
            put(&b, p, (size_t)(e - p));
            p = e;
        } else if (*p == '?') {
            char num[16];
            p++;
            if (isdigit((unsigned char)*p)) {
                long v = strtol(p, (char **)&p, 10);
                snprintf(num, sizeof num, "$%ld", v);
            } else {
                snprintf(num, sizeof num, "$%d", ++bare);
            }
            put(&b, num, strlen(num));
        } else if (isalpha((unsigned char)*p) || *p == '_') {
            size_t n = 0;
            while (isalnum((unsigned char)p[n]) || p[n] == '_')
                n++;
            const char *w2;
            size_t n2 = next_word(p + n, &w2);
            if (word_is(p, n, "IMMEDIATE")) { /* BEGIN IMMEDIATE: a plain BEGIN (rows lock themselves) */
                p += n;
                continue;
            }
            if (word_is(p, n, "INDEXED") && word_is(w2, n2, "BY")) { /* SQLite's planner hint */
                const char *w3;
                size_t n3 = next_word(w2 + n2, &w3);
                p = w3 + n3;
                continue;
            }
            if (ddl && word_is(p, n, "WITHOUT") && word_is(w2, n2, "ROWID")) {
                p = w2 + n2;
                continue;
            }
            const char *rep = NULL;
            for (size_t i = 0; ddl && i < sizeof types / sizeof types[0]; i++)
                if (word_is(p, n, types[i][0]))
                    rep = types[i][1];
            if (rep)
                put(&b, rep, strlen(rep));
            else
                put(&b, p, n);
            p += n;
        } else {
            put(&b, p, 1);
            p++;
        }
    }
    if (b.oom) {
        free(b.p);
        return NULL;
    }
    return b.p;
}

/* A plain BEGIN (a reader's snapshot: store_each_run, store_content_hash) is one on the
 * server too: REPEATABLE READ; BEGIN IMMEDIATE (a writer) is READ COMMITTED there. */
static const char *server_begin(const char *sql)
{
    return strcmp(sql, "BEGIN") == 0 ? "BEGIN ISOLATION LEVEL REPEATABLE READ" : sql;
}

/* A result: 0 when it is a success (and not a COMMIT that rolled back), else -1 with the message. */
static int pg_result_ok(Db *db, PGresult *r, const char *sql)
{
    ExecStatusType t = PQresultStatus(r);
    if (t == PGRES_COMMAND_OK || t == PGRES_TUPLES_OK) {
        if (strncmp(sql, "COMMIT", 6) == 0 && strcmp(PQcmdStatus(r), "ROLLBACK") == 0) {
            snprintf(db->err, sizeof db->err, "the transaction was rolled back");
            return -1;
        }
        db->err[0] = '\0';
        if (t == PGRES_COMMAND_OK && *PQcmdTuples(r))
            db->changes = atol(PQcmdTuples(r));
        return 0;
    }
    one_line(db->err, sizeof db->err, r ? PQresultErrorMessage(r) : PQerrorMessage(db->pg));
    return -1;
}

/* The results of the INSERTs queued in a transaction (db_step): each a success, else the
 * first error is the message and -1 (the transaction is then aborted on the server). */
static int pg_flush(Db *db)
{
    if (!db->queued)
        return 0;
    int rc = 0;
    if (PQpipelineSync(db->pg) != 1) {
        one_line(db->err, sizeof db->err, PQerrorMessage(db->pg));
        rc = -1;
    }
    for (int k = 0; k < db->queued; k++) { /* every one's: after an error the rest come back ABORTED */
        PGresult *r;
        while ((r = PQgetResult(db->pg)) != NULL) { /* one result, then NULL: the query's end */
            ExecStatusType t = PQresultStatus(r);
            if (rc == 0 && t != PGRES_COMMAND_OK) {
                one_line(db->err, sizeof db->err, PQresultErrorMessage(r));
                rc = -1;
            }
            PQclear(r);
        }
    }
    PGresult *r;
    while ((r = PQgetResult(db->pg)) != NULL) { /* up to the sync */
        int sync = PQresultStatus(r) == PGRES_PIPELINE_SYNC;
        PQclear(r);
        if (sync)
            break;
    }
    db->queued = 0;
    if (PQexitPipelineMode(db->pg) != 1 && rc == 0) {
        one_line(db->err, sizeof db->err, PQerrorMessage(db->pg));
        rc = -1;
    }
    return rc;
}

/* Queue an INSERT inside a transaction instead of waiting for it: a run's rows go out in
 * one round trip; their results are read before anything else is sent (pg_flush). */
static int pg_queue(DbStmt *s)
{
    Db *db = s->db;
    /* at most DB_QUEUE_MAX unread results (~40 bytes each): the server never blocks writing
     * them while this side blocks writing more (a run of thousands of events) */
    if (db->queued >= DB_QUEUE_MAX && pg_flush(db) < 0)
        return -1;
    if ((!db->queued && PQenterPipelineMode(db->pg) != 1)
        || PQsendQueryParams(db->pg, s->sql, s->np, s->type, (const char *const *)s->val, s->len, s->fmt, 0) != 1) {
        one_line(db->err, sizeof db->err, PQerrorMessage(db->pg));
        if (!db->queued)
            PQexitPipelineMode(db->pg);
        return -1;
    }
    db->queued++;
    return 0;
}

int db_sync(Db *db)
{
    return db->pg ? pg_flush(db) : 0;
}

static int exec_as(Db *db, const char *sql, int ddl)
{
    if (db->lite)
        return sqlite3_exec(db->lite, sql, NULL, NULL, NULL) == SQLITE_OK ? 0 : -1;
    if (pg_flush(db) < 0 && strncmp(sql, "ROLLBACK", 8) != 0) { /* a queued INSERT failed */
        if (strncmp(sql, "COMMIT", 6) == 0) { /* nothing of the transaction stays */
            char keep[sizeof db->err];
            ed_strlcpy(keep, db->err, sizeof keep);
            exec_as(db, "ROLLBACK", 0);
            ed_strlcpy(db->err, keep, sizeof db->err);
        }
        return -1;
    }
    db->in_tx = strncmp(sql, "BEGIN", 5) == 0 ? 1 : strncmp(sql, "COMMIT", 6) == 0 || strncmp(sql, "ROLLBACK", 8) == 0 ? 0 : db->in_tx;
    char *t = db_translate(server_begin(sql), ddl);
    if (!t) {
        snprintf(db->err, sizeof db->err, "out of memory");
        return -1;
    }
    PGresult *r = PQexec(db->pg, t);
    int rc = pg_result_ok(db, r, t);
    PQclear(r);
    free(t);
    return rc;
}

int db_exec(Db *db, const char *sql)
{
    return exec_as(db, sql, 0);
}

int db_exec_ddl(Db *db, const char *sql)
{
    return exec_as(db, sql, 1);
}

/* ---- statements ---- */

/* The highest $N in a translated text; the ones it refers to in *used. */
static int count_params(const char *t, unsigned long long *used)
{
    int np = 0;
    for (const char *p = t; *p; p++) {
        if (*p == '\'' || *p == '"') {
            char q = *p;
            while (p[1] && p[1] != q)
                p++;
            if (p[1])
                p++;
        } else if (*p == '$' && isdigit((unsigned char)p[1])) {
            int v = (int)strtol(p + 1, NULL, 10);
            if (v >= 1 && v <= 64)
                *used |= 1ull << (v - 1);
            if (v > np)
                np = v;
        }
    }
    return np;
}

int db_prepare(Db *db, const char *sql, DbStmt **out)
{
    *out = NULL;
    DbStmt *s = calloc(1, sizeof *s);
    if (!s)
        goto oom;
    s->db = db;
    if (db->lite) {
        if (sqlite3_prepare_v3(db->lite, sql, -1, SQLITE_PREPARE_PERSISTENT, &s->lite, NULL) != SQLITE_OK) {
            free(s);
            return -1;
        }
        *out = s;
        return 0;
    }
    s->sql = db_translate(server_begin(sql), 0);
    if (!s->sql)
        goto oom;
    s->np = count_params(s->sql, &s->used);
    if (s->np) {
        s->val = calloc((size_t)s->np, sizeof *s->val);
        s->len = calloc((size_t)s->np, sizeof *s->len);
        s->fmt = calloc((size_t)s->np, sizeof *s->fmt);
        s->type = calloc((size_t)s->np, sizeof *s->type);
        if (!s->val || !s->len || !s->fmt || !s->type)
            goto oom;
    }
    s->row = -1;
    *out = s;
    return 0;
oom:
    db_finalize(s);
    snprintf(db->err, sizeof db->err, "out of memory");
    return -1;
}

static void drop_row(DbStmt *s)
{
    PQclear(s->res);
    s->res = NULL;
    PQfreemem(s->blob);
    s->blob = NULL;
}

/* A streamed query's results read to their end (the connection free for the next). */
static void drain(DbStmt *s)
{
    if (!s->streaming)
        return;
    PGresult *r;
    while ((r = PQgetResult(s->db->pg)) != NULL)
        PQclear(r);
    s->streaming = 0;
}

static void drop_result(DbStmt *s)
{
    drain(s);
    s->done = 0;
    PQclear(s->res);
    s->res = NULL;
    s->row = -1;
    s->nrows = 0;
    PQfreemem(s->blob);
    s->blob = NULL;
}

void db_clear_bindings(DbStmt *s)
{
    if (s->lite) {
        sqlite3_clear_bindings(s->lite);
        return;
    }
    for (int i = 0; i < s->np; i++) {
        free(s->val[i]);
        s->val[i] = NULL;
        s->len[i] = s->fmt[i] = 0;
        s->type[i] = 0;
    }
}

void db_finalize(DbStmt *s)
{
    if (!s)
        return;
    if (s->lite) {
        sqlite3_finalize(s->lite);
    } else {
        drop_result(s);
        if (s->val)
            db_clear_bindings(s);
        free(s->val);
        free(s->len);
        free(s->fmt);
        free(s->type);
        free(s->sql);
    }
    free(s);
}

int db_param_count(DbStmt *s)
{
    return s->lite ? sqlite3_bind_parameter_count(s->lite) : s->np;
}

/* Parameter i of a server statement: n bytes of p (format 1: binary), of type oid (0: the
 * server infers it from where it stands). */
static int pg_bind(DbStmt *s, int i, const void *p, size_t n, int binary, Oid type)
{
    if (i < 1 || i > s->np)
        return -1;
    free(s->val[i - 1]);
    s->val[i - 1] = NULL;
    if (p) {
        char *c = malloc(n + 1);
        if (!c)
            return -1;
        memcpy(c, p, n);
        c[n] = '\0';
        s->val[i - 1] = c;
    }
    s->len[i - 1] = (int)n;
    s->fmt[i - 1] = binary;
    s->type[i - 1] = type;
    return 0;
}

int db_bind_text(DbStmt *s, int i, const char *v)
{
    if (s->lite)
        return sqlite3_bind_text(s->lite, i, v, -1, SQLITE_TRANSIENT) == SQLITE_OK ? 0 : -1;
    return pg_bind(s, i, v, v ? strlen(v) : 0, 0, OID_TEXT);
}

int db_bind_int(DbStmt *s, int i, long long v)
{
    if (s->lite)
        return sqlite3_bind_int64(s->lite, i, v) == SQLITE_OK ? 0 : -1;
    char b[32];
    snprintf(b, sizeof b, "%lld", v);
    return pg_bind(s, i, b, strlen(b), 0, OID_INT8);
}

int db_bind_double(DbStmt *s, int i, double v)
{
    if (s->lite)
        return sqlite3_bind_double(s->lite, i, v) == SQLITE_OK ? 0 : -1;
    char b[40];
    snprintf(b, sizeof b, "%.17g", v);
    return pg_bind(s, i, b, strlen(b), 0, OID_FLOAT8);
}

int db_bind_null(DbStmt *s, int i)
{
    if (s->lite)
        return sqlite3_bind_null(s->lite, i) == SQLITE_OK ? 0 : -1;
    return pg_bind(s, i, NULL, 0, 0, 0);
}

int db_bind_blob(DbStmt *s, int i, const void *p, size_t n)
{
    if (s->lite)
        return sqlite3_bind_blob64(s->lite, i, p ? p : "", n, SQLITE_TRANSIENT) == SQLITE_OK ? 0 : -1;
    return pg_bind(s, i, p ? p : "", n, 1, OID_BYTEA);
}

int db_bind_value(DbStmt *s, int i, sqlite3_value *v)
{
    if (s->lite)
        return sqlite3_bind_value(s->lite, i, v) == SQLITE_OK ? 0 : -1;
    switch (sqlite3_value_type(v)) {
    case SQLITE_INTEGER:
        return db_bind_int(s, i, sqlite3_value_int64(v));
    case SQLITE_FLOAT:
        return db_bind_double(s, i, sqlite3_value_double(v));
    case SQLITE_TEXT:
        return db_bind_text(s, i, (const char *)sqlite3_value_text(v));
    case SQLITE_BLOB:
        return db_bind_blob(s, i, sqlite3_value_blob(v), (size_t)sqlite3_value_bytes(v));
    default:
        return db_bind_null(s, i);
    }
}

void db_stream(DbStmt *s)
{
    if (s && !s->lite)
        s->stream = 1;
}

/* One row of a streamed query (db_stream): the query sent at the first step in single-row mode,
 * each step then holds one row's result alone. */
static int pg_step_stream(DbStmt *s)
{
    Db *db = s->db;
    if (s->done)
        return DB_DONE;
    if (!s->streaming) {
        if (pg_flush(db) < 0)
            return DB_ERROR;
        if (!PQsendQueryParams(db->pg, s->sql, s->np, s->type, (const char *const *)s->val, s->len, s->fmt, 0)) {
            one_line(db->err, sizeof db->err, PQerrorMessage(db->pg));
            return DB_ERROR;
        }
        s->streaming = 1;
        PQsetSingleRowMode(db->pg);
    }
    drop_row(s);
    PGresult *r = PQgetResult(db->pg);
    if (r && PQresultStatus(r) == PGRES_SINGLE_TUPLE) {
        s->res = r;
        s->row = 0;
        s->nrows = 1;
        return DB_ROW;
    }
    int ok = r && pg_result_ok(db, r, s->sql) == 0;
    if (!r)
        one_line(db->err, sizeof db->err, PQerrorMessage(db->pg));
    PQclear(r);
    drain(s);
    s->done = 1;
    s->row = -1;
    s->nrows = 0;
    return ok ? DB_DONE : DB_ERROR;
}

int db_step(DbStmt *s)
{
    if (s->lite)
        return sqlite3_step(s->lite);
    Db *db = s->db;
    if (s->stream) {
        for (int i = 0; !s->streaming && !s->done && i < s->np && i < 64; i++)
            if (!(s->used >> i & 1))
                s->type[i] = OID_TEXT;
        return pg_step_stream(s);
    }
    for (int i = 0; !s->res && i < s->np && i < 64; i++)
        if (!(s->used >> i & 1))
            s->type[i] = OID_TEXT; /* a filter's absent condition: its parameter is unused */
    if (!s->res && db->in_tx && strncmp(s->sql, "INSERT", 6) == 0) /* its result: at the next flush */
        return pg_queue(s) == 0 ? DB_DONE : DB_ERROR;
    if (!s->res && pg_flush(db) < 0)
        return DB_ERROR;
    if (!s->res) {
        s->res = PQexecParams(db->pg, s->sql, s->np, s->type, (const char *const *)s->val, s->len, s->fmt, 0);
        if (pg_result_ok(db, s->res, s->sql) < 0) {
            drop_result(s);
            return DB_ERROR;
        }
        s->nrows = PQresultStatus(s->res) == PGRES_TUPLES_OK ? PQntuples(s->res) : 0;
        s->row = -1;
    }
    if (s->row < s->nrows)
        s->row++;
    return s->row < s->nrows ? DB_ROW : DB_DONE;
}

void db_reset(DbStmt *s)
{
    if (s->lite)
        sqlite3_reset(s->lite);
    else
        drop_result(s);
}

int db_column_count(DbStmt *s)
{
    if (s->lite)
        return sqlite3_column_count(s->lite);
    return s->res ? PQnfields(s->res) : 0;
}

/* 1 when column i of the current server row is there and not NULL */
static int pg_has(DbStmt *s, int i)
{
    return s->res && s->row >= 0 && s->row < s->nrows && i >= 0 && i < PQnfields(s->res)
           && !PQgetisnull(s->res, s->row, i);
}

int db_column_type(DbStmt *s, int i)
{
    if (s->lite)
        return sqlite3_column_type(s->lite, i);
    if (!pg_has(s, i))
        return DB_NULL;
    switch (PQftype(s->res, i)) {
    case OID_BOOL:
    case OID_INT2:
    case OID_INT4:
    case OID_INT8:
        return DB_INTEGER;
    case OID_FLOAT4:
    case OID_FLOAT8:
        return DB_FLOAT;
    case OID_NUMERIC: /* sum() of integers: an integer when it has no fraction */
        return strpbrk(PQgetvalue(s->res, s->row, i), ".eE") ? DB_FLOAT : DB_INTEGER;
    case OID_BYTEA:
        return DB_BLOB;
    default:
        return DB_TEXT;
    }
}

const char *db_column_text(DbStmt *s, int i)
{
    if (s->lite)
        return (const char *)sqlite3_column_text(s->lite, i);
    return pg_has(s, i) ? PQgetvalue(s->res, s->row, i) : NULL;
}

long long db_column_int64(DbStmt *s, int i)
{
    if (s->lite)
        return sqlite3_column_int64(s->lite, i);
    const char *t = db_column_text(s, i);
    if (!t)
        return 0;
    if (PQftype(s->res, i) == OID_BOOL)
        return *t == 't';
    if (db_column_type(s, i) == DB_FLOAT)
        return (long long)strtod(t, NULL);
    return strtoll(t, NULL, 10);
}

int db_column_int(DbStmt *s, int i)
{
    return (int)db_column_int64(s, i);
}

double db_column_double(DbStmt *s, int i)
{
    if (s->lite)
        return sqlite3_column_double(s->lite, i);
    const char *t = db_column_text(s, i);
    return t ? strtod(t, NULL) : 0.0;
}

double db_column_num(DbStmt *s, int i)
{
    if (s->lite) { /* one look at the column, not two (issue 27: 10^7 of them in a report of 10^5 runs) */
        sqlite3_value *v = sqlite3_column_value(s->lite, i);
        return sqlite3_value_type(v) == SQLITE_NULL ? NAN : sqlite3_value_double(v);
    }
    return db_column_type(s, i) == DB_NULL ? NAN : db_column_double(s, i);
}

/* Column i as bytes: a bytea decoded (kept for the row), text as it is. */
static const unsigned char *pg_bytes(DbStmt *s, int i, size_t *n)
{
    *n = 0;
    if (!pg_has(s, i))
        return NULL;
    if (PQftype(s->res, i) != OID_BYTEA) {
        *n = (size_t)PQgetlength(s->res, s->row, i);
        return (const unsigned char *)PQgetvalue(s->res, s->row, i);
    }
    if (!s->blob || s->blob_row != s->row || s->blob_col != i) {
        PQfreemem(s->blob);
        s->blob = PQunescapeBytea((const unsigned char *)PQgetvalue(s->res, s->row, i), &s->blob_len);
        s->blob_row = s->row;
        s->blob_col = i;
        if (!s->blob)
            return NULL;
    }
    *n = s->blob_len;
    return s->blob;
}

const void *db_column_blob(DbStmt *s, int i)
{
    if (s->lite)
        return sqlite3_column_blob(s->lite, i);
    size_t n;
    const unsigned char *p = pg_bytes(s, i, &n);
    return n ? p : NULL;
}

int db_column_bytes(DbStmt *s, int i)
{
    if (s->lite)
        return sqlite3_column_bytes(s->lite, i);
    size_t n;
    pg_bytes(s, i, &n);
    return (int)n;
}

void db_column_value(DbStmt *s, int i, DbValue *v)
{
    if (s->lite) {
        /* the column's value (unprotected: the connection is opened without its mutex, where
         * SQLite's protected and unprotected values are the same; read here, in its thread) */
        sqlite3_value *x = sqlite3_column_value(s->lite, i);
        switch ((v->type = sqlite3_value_type(x))) {
        case SQLITE_INTEGER: v->i64 = sqlite3_value_int64(x); break;
        case SQLITE_FLOAT: v->f64 = sqlite3_value_double(x); break;
        case SQLITE_TEXT:
            v->p = sqlite3_value_text(x); /* the bytes before their length, as SQLite asks */
            v->n = sqlite3_value_bytes(x);
            break;
        case SQLITE_BLOB:
            v->p = sqlite3_value_blob(x);
            v->n = sqlite3_value_bytes(x);
            break;
        default: break;
        }
        return;
    }
    switch ((v->type = db_column_type(s, i))) {
    case DB_INTEGER: v->i64 = db_column_int64(s, i); break;
    case DB_FLOAT: v->f64 = db_column_double(s, i); break;
    case DB_TEXT:
        v->p = db_column_text(s, i);
        v->n = db_column_bytes(s, i);
        break;
    case DB_BLOB:
        v->p = db_column_blob(s, i);
        v->n = db_column_bytes(s, i);
        break;
    default: break;
    }
}

int db_step_done(DbStmt *s)
{
    int rc = db_step(s);
    db_reset(s);
    db_clear_bindings(s);
    return rc == DB_DONE ? 0 : -1;
}

int db_count_of(Db *db, const char *sql, long *out)
{
    DbStmt *s;
    if (db_prepare(db, sql, &s) != 0)
        return -1;
    int rc = db_step(s);
    if (rc == DB_ROW)
        *out = (long)db_column_int64(s, 0);
    db_finalize(s);
    return rc == DB_ROW ? 0 : -1;
}

int db_has_table(Db *db, const char *name)
{
    DbStmt *q;
    if (db_prepare(db, db_server(db) ? "SELECT to_regclass(?1) IS NOT NULL"
                                     : "SELECT count(*) FROM sqlite_schema WHERE type='table' AND name=?1",
                   &q) != 0)
        return -1;
    db_bind_text(q, 1, name);
    int rc = db_step(q), have = rc == DB_ROW && db_column_int(q, 0) != 0;
    db_finalize(q);
    return rc == DB_ROW ? have : -1;
}
