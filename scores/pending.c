/* pending.c — runs kept as files when the score store cannot be written (see
 * pending.h): the JSON form of a RunRecord, writing it atomically, and draining
 * it into the store the next time the store is opened (pending_open_and_drain).
 * Uses the store's API only; the store does not call back. */
#include "pending.h"

#include "../src/fnv.h"
#include "datadir.h"
#include "store_int.h"
#include "record_json.h"
#include "../src/jsonutil.h"
#include "schema.h"
#include "tmpdir.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>
#include <sys/stat.h>
#include <unistd.h>

#define PENDING_MAGIC "ecodrive-pending-run"
/* the record's checksum ends it: ,"sum":"<FNV-1a 64 of the text before, closed with }>"} */
#define PENDING_SUM_KEY ",\"sum\":\""
#define PENDING_SUM_TAIL (sizeof PENDING_SUM_KEY - 1 + 16 + 2)
/* a pending file holds at most one trace (hex) and a run's rows */
#define PENDING_FILE_MAX ((long)STORE_TRACE_MAX * 2 + 64L * 1024 * 1024)

/* ---- the canonical path of a store (to match pending files to it) ---- */

int pending_canonical_path(const char *path, char *out, size_t n)
{
    if (store_path_is_server(path)) /* a server's URI names it, without its password */
        return store_server_name(path, out, n);
    char buf[2 * ED_ERR_FILE];
    if (path[0] == '/') {
        if (ed_strlcpy(buf, path, sizeof buf) >= sizeof buf)
            return -1;
    } else {
        char cwd[ED_ERR_FILE];
        if (!getcwd(cwd, sizeof cwd))
            return -1;
        if ((size_t)snprintf(buf, sizeof buf, "%s/%s", cwd, path) >= sizeof buf)
            return -1;
    }
    /* lexical clean-up: //, /./ and name/.. */
    char res[2 * ED_ERR_FILE];
    size_t k = 0;
    const char *p = buf;
    while (*p) {
        while (*p == '/')
            p++;
        if (!*p)
            break;
        const char *e = strchr(p, '/');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len == 1 && p[0] == '.') {
        } else if (len == 2 && p[0] == '.' && p[1] == '.') {
            while (k > 0 && res[k - 1] != '/')
                k--;
            if (k > 0)
                k--;
        } else {
            if (k + 1 + len + 1 > sizeof res)
                return -1;
            res[k++] = '/';
            memcpy(res + k, p, len);
            k += len;
        }
        p += len;
    }
    if (k == 0)
        res[k++] = '/';
    res[k] = '\0';
    return ed_strlcpy(out, res, n) >= n ? -1 : 0;
}

int pending_dir(const char *db_path, char *buf, size_t n)
{
    if (store_path_is_server(db_path))
        return -1; /* no directory beside a server: the fallback directory keeps its runs */
    struct stat sb;
    if (stat(db_path, &sb) == 0 && S_ISDIR(sb.st_mode))
        return -1; /* a directory is no store: nothing is made beside it (the fallback keeps the run) */
    int w = snprintf(buf, n, "%s.pending", db_path);
    return w < 0 || (size_t)w >= n ? -1 : 0;
}

/* $XDG_DATA_HOME/ecodrive/pending, else ~/.local/share/ecodrive/pending. */
int pending_fallback_dir(char *buf, size_t n)
{
    return ed_data_dir(buf, n, "pending") < 0 ? -1 : 0;
}

/* ---- JSON: the record's one form (record_json.c) in an envelope ---- */

char *pending_record_json(const RunRecord *r, const char *db_path)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return NULL;
    char canon[ED_ERR_FILE];
    cJSON_AddStringToObject(o, "format", PENDING_MAGIC);
    cJSON_AddNumberToObject(o, "schema_version", SCHEMA_VERSION);
    if (db_path)
        cJSON_AddStringToObject(o, "db", pending_canonical_path(db_path, canon, sizeof canon) == 0 ? canon : db_path);
    char *s = record_json_add(o, r, RECORD_JSON_KEEP) == 0 ? ed_json_text(o) : NULL;
    cJSON_Delete(o);
    size_t len = s ? strlen(s) : 0;
    char *t = s && len > 1 ? realloc(s, len + PENDING_SUM_TAIL + 1) : NULL;
    if (!t) {
        free(s);
        return NULL;
    }
    /* the checksum of the text as it stands (closed with its }), then the key in place of the } */
    unsigned long long h = ed_fnv1a(ED_FNV_OFFSET, t, len);
    snprintf(t + len - 1, PENDING_SUM_TAIL + 2, PENDING_SUM_KEY "%016llx\"}", h);
    return t;
}

/* The checksum at the end of text (len bytes; a newline after it allowed) against the text
 * before it.  Returns 0, or -1 with why. */
static int pending_sum_ok(const char *text, size_t len, char *why, size_t n)
{
    while (len > 0 && (text[len - 1] == '\n' || text[len - 1] == '\r'))
        len--;
    size_t kl = sizeof PENDING_SUM_KEY - 1;
    if (len < PENDING_SUM_TAIL + 2 || memcmp(text + len - PENDING_SUM_TAIL, PENDING_SUM_KEY, kl) != 0
        || text[len - 2] != '"' || text[len - 1] != '}')
        return snprintf(why, n, "no checksum at its end (\"sum\", written by ecodrive with the run)"), -1;
    char hex[17];
    memcpy(hex, text + len - PENDING_SUM_TAIL + kl, 16);
    hex[16] = 0;
    if (!text_is_hex(hex, 16))
        return snprintf(why, n, "its checksum is not 16 hex digits"), -1;
    size_t body = len - PENDING_SUM_TAIL; /* the text before ,"sum": … and its closing } */
    uint64_t h = ed_fnv1a(ED_FNV_OFFSET, text, body);
    h = ed_fnv1a(h, "}", 1);
    char want[17];
    text_hash_hex(h, want);
    if (strcmp(want, hex) != 0)
        return snprintf(why, n, "its checksum %s is not that of its content (%s): changed since it was written",
                        hex, want),
               -1;
    return 0;
}

int pending_record_parse_json(const char *text, size_t len, RunRecord *r, char *db, size_t dbn, EdError *err)
{
    memset(r, 0, sizeof *r);
    if (db && dbn)
        db[0] = '\0';
    cJSON *o = cJSON_ParseWithLength(text, len);
    if (!o)
        return ed_fail(err, "", 0, "not JSON");
    char why[200];
    if (pending_sum_ok(text, len, why, sizeof why) < 0) {
        cJSON_Delete(o);
        return ed_fail(err, "", 0, "%s", why);
    }
    const cJSON *fmt = cJSON_GetObjectItemCaseSensitive(o, "format");
    if (!cJSON_IsString(fmt) || strcmp(fmt->valuestring, PENDING_MAGIC) != 0) {
        cJSON_Delete(o);
        return ed_fail(err, "", 0, "not a pending ecodrive run (no \"format\": \"%s\")", PENDING_MAGIC);
    }
    const cJSON *dbv = cJSON_GetObjectItemCaseSensitive(o, "db");
    if (db && dbn && cJSON_IsString(dbv))
        ed_strlcpy(db, dbv->valuestring, dbn);
    int rc = record_json_read(o, r);
    cJSON_Delete(o);
    if (rc == -2)
        return ed_fail(err, "", 0, "out of memory");
    if (rc < 0)
        return ed_fail(err, "", 0, "a missing or bad value in the run record");
    return 0;
}

/* ---- writing a pending file ---- */

/* Write text into dir/ID.json: a temporary file, fsync, rename, fsync of dir.
 * Returns 0 with the path in out, or -1 with errno's text in why. */
static int write_pending(const char *dir, const char *id, const char *text, char *out, size_t n, char *why,
                         size_t whyn)
{
    char tmp[ED_ERR_FILE], fin[ED_ERR_FILE];
    if ((size_t)snprintf(tmp, sizeof tmp, "%s/.%s.json.tmp", dir, id) >= sizeof tmp
        || (size_t)snprintf(fin, sizeof fin, "%s/%s.json", dir, id) >= sizeof fin) {
        snprintf(why, whyn, "path too long");
        return -1;
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        snprintf(why, whyn, "%.300s: %s", tmp, strerror(errno));
        return -1;
    }
    size_t len = strlen(text), off = 0;
    while (off < len) {
        ssize_t w = write(fd, text + off, len - off);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            snprintf(why, whyn, "%.300s: %s", tmp, w < 0 ? strerror(errno) : "short write");
            close(fd);
            unlink(tmp);
            return -1;
        }
        off += (size_t)w;
    }
    if (fsync(fd) != 0 || close(fd) != 0) {
        snprintf(why, whyn, "%.300s: %s", tmp, strerror(errno));
        unlink(tmp);
        return -1;
    }
    if (rename(tmp, fin) != 0) {
        snprintf(why, whyn, "%.300s: %s", fin, strerror(errno));
        unlink(tmp);
        return -1;
    }
    int dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        fsync(dfd);
        close(dfd);
    }
    ed_strlcpy(out, fin, n);
    return 0;
}

int pending_keep(const RunRecord *r, const char *db_path, char *where, size_t n, EdError *err)
{
    where[0] = '\0';
    char *text = pending_record_json(r, db_path);
    if (!text)
        return ed_fail(err, "", 0, "out of memory for the run record");
    char dir[ED_ERR_FILE], why1[ED_ERR_MSG] = "", why2[ED_ERR_MSG] = "";
    int ok = -1;
    if (pending_dir(db_path, dir, sizeof dir) == 0) {
        if (mkdir(dir, 0755) != 0 && errno != EEXIST)
            snprintf(why1, sizeof why1, "%.300s: %s", dir, strerror(errno));
        else
            ok = write_pending(dir, r->id, text, where, n, why1, sizeof why1);
    } else {
        snprintf(why1, sizeof why1, store_path_is_server(db_path) ? "the store is on a server" : "store path too long");
    }
    if (ok < 0) {
        if (pending_fallback_dir(dir, sizeof dir) < 0)
            snprintf(why2, sizeof why2, "no $XDG_DATA_HOME or $HOME");
        else if (ed_mkdir_p(dir, 0755) < 0)
            snprintf(why2, sizeof why2, "%.300s: %s", dir, strerror(errno));
        else
            ok = write_pending(dir, r->id, text, where, n, why2, sizeof why2);
    }
    free(text);
    if (ok < 0)
        return ed_fail(err, "", 0, "cannot keep the run as a pending file: %.200s; %.200s", why1, why2);
    return 0;
}

/* ---- draining ---- */

/* Read a whole file of at most PENDING_FILE_MAX bytes: a regular file (a link, a FIFO or a
 * device refused without blocking: O_NOFOLLOW | O_NONBLOCK, then fstat). */
static char *read_small(const char *path, size_t *len, char *why, size_t whyn)
{
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    FILE *f = fd >= 0 ? fdopen(fd, "rb") : NULL;
    if (!f) {
        snprintf(why, whyn, "%s", errno == ELOOP ? "a symbolic link, not a file" : strerror(errno));
        if (fd >= 0)
            close(fd);
        return NULL;
    }
    struct stat sb;
    if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode) || sb.st_size > PENDING_FILE_MAX) {
        snprintf(why, whyn, "not a regular file of at most %ld bytes", PENDING_FILE_MAX);
        fclose(f);
        return NULL;
    }
    char *buf = malloc((size_t)sb.st_size + 1);
    if (!buf) {
        snprintf(why, whyn, "out of memory");
        fclose(f);
        return NULL;
    }
    *len = fread(buf, 1, (size_t)sb.st_size, f);
    buf[*len] = '\0';
    fclose(f);
    return buf;
}

/* ---- a pending run is untrusted input (issue 28): checked as `scores import` checks a run ----
 * The record goes into a scratch store of its own (a temporary directory), and that store is
 * imported into a second scratch store with import_store: every value, sum, the policy's hash
 * and the checksum recomputed from the content, exactly as for a foreign file.  Returns 0,
 * -1 refused (why), -2 it could not be checked now (no temporary directory: it stays pending). */
static int pending_check(const RunRecord *r, char *why, size_t n)
{
    char dir[ED_ERR_FILE], a[ED_ERR_FILE + 8], b[ED_ERR_FILE + 8];
    if (tmpdir_make(dir, sizeof dir, "pending-check") < 0)
        return snprintf(why, n, "cannot check it now (no temporary directory: %s)", strerror(errno)), -2;
    snprintf(a, sizeof a, "%s/a.db", dir);
    snprintf(b, sizeof b, "%s/b.db", dir);
    Store *sa = NULL, *sb = NULL;
    EdError err;
    int rc = 0;
    if (store_open_scratch(&sa, a, &err) < 0 || store_open_scratch(&sb, b, &err) < 0) {
        snprintf(why, n, "cannot check it now (a scratch store: %.200s)", err.msg);
        rc = -2;
    } else if (store_add_run(sa, r, &err) < 0) {
        snprintf(why, n, "%.300s", err.msg);
        rc = -1;
    } else {
        store_close(sa);
        sa = NULL;
        long added = 0, skipped = 0;
        if (import_store(sb, a, &added, &skipped, &err) < 0) {
            /* the import's words name the scratch file: the reason alone */
            const char *m = err.msg;
            const char *run = strstr(m, "run ");
            snprintf(why, n, "%.300s", run ? run : m);
            rc = -1;
        }
    }
    store_close(sa);
    store_close(sb);
    tmpdir_remove(dir);
    return rc;
}

/* A pending file refused: moved to dir/refused/ (the user's to look at; never read again) with
 * its reason beside it in NAME.why.  Returns 0, or -1 (it stays where it is). */
static int refuse_pending(const char *dir, const char *name, const char *why)
{
    char rdir[ED_ERR_FILE], from[ED_ERR_FILE], to[ED_ERR_FILE + 300], wpath[ED_ERR_FILE + 300];
    if ((size_t)snprintf(rdir, sizeof rdir, "%s/refused", dir) >= sizeof rdir
        || (size_t)snprintf(from, sizeof from, "%s/%s", dir, name) >= sizeof from
        || (size_t)snprintf(to, sizeof to, "%s/%s", rdir, name) >= sizeof to
        || (size_t)snprintf(wpath, sizeof wpath, "%s/%s.why", rdir, name) >= sizeof wpath)
        return -1;
    if (mkdir(rdir, 0700) != 0 && errno != EEXIST)
        return -1;
    struct stat sb;
    if (lstat(rdir, &sb) != 0 || !S_ISDIR(sb.st_mode))
        return -1;
    int fd = open(wpath, O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd >= 0) {
        char line[ED_ERR_MSG + 8];
        int w = snprintf(line, sizeof line, "%s\n", why);
        ssize_t k = write(fd, line, w > 0 && (size_t)w < sizeof line ? (size_t)w : strlen(line));
        (void)k;
        close(fd);
    }
    return rename(from, to);
}

/* Drain the *.json files of dir into st; with only_db, only those recorded for that
 * (canonical) store path.  With st NULL, count them in *drained (nothing written). */
static void drain_dir(Store *st, const char *dir, const char *only_db, long *drained, long *failed, char *notice,
                      size_t n, int *stuck)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *de;
    /* stuck: a run could not be written (the store locked, full): the rest wait for next time,
     * not one lock wait each (store_lock_wait_ms) */
    while (!*stuck && (de = readdir(d))) {
        size_t l = strlen(de->d_name);
        if (de->d_name[0] == '.' || l < 6 || strcmp(de->d_name + l - 5, ".json") != 0)
            continue;
        char path[ED_ERR_FILE], why[ED_ERR_MSG] = "";
        if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, de->d_name) >= sizeof path)
            continue;
        size_t len = 0;
        char *text = read_small(path, &len, why, sizeof why);
        RunRecord r;
        char db[ED_ERR_FILE];
        EdError err;
        int ok = 0, refused = !text && st;
        if (text && pending_record_parse_json(text, len, &r, db, sizeof db, &err) == 0) {
            if (only_db && strcmp(db, only_db) != 0) {
                record_free(&r);
                free(text);
                continue; /* another store's */
            }
            if (!st) {
                (*drained)++;
                record_free(&r);
                free(text);
                continue;
            }
            int present = store_has_run(st, r.id), in = present == 1, chk = 0;
            char cwhy[ED_ERR_MSG];
            if (present == 0 && (chk = pending_check(&r, cwhy, sizeof cwhy)) < 0) {
                ed_fail(&err, "", 0, "%s", cwhy);
                refused = chk == -1;
            } else if (present == 0) {
                in = store_add_run(st, &r, &err) == 0
                     || store_has_run(st, r.id) == 1; /* another process drained it meanwhile */
                *stuck = !in;
            }
            else if (present < 0)
                ed_fail(&err, "", 0, "cannot read the store");
            if (in) {
                ok = 1;
                if (unlink(path) != 0)
                    ok = 0, snprintf(why, sizeof why, "recorded, but cannot remove the file: %s", strerror(errno));
            } else {
                snprintf(why, sizeof why, "%.400s", err.msg);
            }
            record_free(&r);
        } else if (text) {
            snprintf(why, sizeof why, "%.400s", err.msg);
            refused = st != NULL;
        }
        free(text);
        size_t k = strlen(notice);
        if (ok) {
            (*drained)++;
        } else if (refused && refuse_pending(dir, de->d_name, why) == 0) {
            /* said once: the file is out of the way, in refused/ with its reason */
            (*failed)++;
            if (k + 1 < n)
                snprintf(notice + k, n - k, "%spending run %.300s refused (%.200s); moved to %.300s/refused/", k ? "; " : "",
                         path, why, dir);
        } else {
            (*failed)++;
            if (k + 1 < n)
                snprintf(notice + k, n - k, "%spending run %.300s not recorded: %.200s", k ? "; " : "", path, why);
        }
    }
    closedir(d);
}

/* Drain (st) or count (st NULL) the pending runs of the store at db_path: both places. */
static void drain_both(Store *st, const char *db_path, long *drained, long *failed, char *notice, size_t n)
{
    int stuck = 0;
    char dir[ED_ERR_FILE], canon[ED_ERR_FILE];
    if (pending_dir(db_path, dir, sizeof dir) == 0)
        drain_dir(st, dir, NULL, drained, failed, notice, n, &stuck);
    if (pending_fallback_dir(dir, sizeof dir) == 0 && pending_canonical_path(db_path, canon, sizeof canon) == 0)
        drain_dir(st, dir, canon, drained, failed, notice, n, &stuck);
}

long pending_count(const char *db_path)
{
    long count = 0, failed = 0;
    char tmp[2 * ED_ERR_MSG] = "";
    drain_both(NULL, db_path, &count, &failed, tmp, sizeof tmp);
    return count;
}

int pending_drain(Store *st, long *drained, char *notice, size_t n)
{
    *drained = 0;
    long failed = 0;
    char tmp[2 * ED_ERR_MSG] = "";
    drain_both(st, store_path(st), drained, &failed, tmp, sizeof tmp);
    if (notice && n) {
        if (*drained)
            snprintf(notice, n, "recorded %ld pending run%s into %.300s%s%.600s", *drained, *drained == 1 ? "" : "s",
                     store_path(st), tmp[0] ? "; " : "", tmp);
        else
            snprintf(notice, n, "%.900s", tmp);
    }
    return failed ? -1 : 0;
}

int pending_open_and_drain(Store **out, const char *path, long *drained, char *notice, size_t n, EdError *err)
{
    if (store_open(out, path, err) < 0)
        return -1;
    long d = 0;
    char tmp[2 * ED_ERR_MSG];
    /* runs kept when the store could not be written: in now, best effort */
    pending_drain(*out, &d, tmp, sizeof tmp);
    /* names recorded before they were normalised (and runs just drained): their one form */
    long renamed;
    EdError merr;
    rekey_migrate_names(*out, &renamed, &merr);
    if (drained)
        *drained = d;
    if (notice && n)
        ed_strlcpy(notice, tmp, n);
    return 0;
}
