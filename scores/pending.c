/* pending.c — runs kept as files when the score store cannot be written (see
 * pending.h): the JSON form of a RunRecord, writing it atomically, and draining
 * it into the store the next time the store is opened (store_open_and_drain).
 * Uses the store's API only; the store does not call back. */
#include "pending.h"

#include "schema.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define PENDING_MAGIC "ecodrive-pending-run"
/* a pending file holds at most one trace (hex) and a run's rows */
#define PENDING_FILE_MAX ((long)STORE_TRACE_MAX * 2 + 64L * 1024 * 1024)

/* ---- the canonical path of a store (to match pending files to it) ---- */

int store_canonical_path(const char *path, char *out, size_t n)
{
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

int store_pending_dir(const char *db_path, char *buf, size_t n)
{
    int w = snprintf(buf, n, "%s.pending", db_path);
    return w < 0 || (size_t)w >= n ? -1 : 0;
}

/* $XDG_DATA_HOME/ecodrive/pending, else ~/.local/share/ecodrive/pending. */
int store_pending_fallback_dir(char *buf, size_t n)
{
    const char *xdg = getenv("XDG_DATA_HOME"), *home = getenv("HOME");
    int w;
    if (xdg && *xdg)
        w = snprintf(buf, n, "%s/ecodrive/pending", xdg);
    else if (home && *home)
        w = snprintf(buf, n, "%s/.local/share/ecodrive/pending", home);
    else
        return -1;
    return w < 0 || (size_t)w >= n ? -1 : 0;
}

/* ---- JSON ---- */

/* A number exactly (cJSON's own printing may lose the last bit: %.17g does not). */
static void jnum(cJSON *o, const char *k, double v)
{
    if (isnan(v) || isinf(v)) {
        cJSON_AddNullToObject(o, k);
    } else {
        char buf[40];
        snprintf(buf, sizeof buf, "%.17g", v);
        cJSON_AddRawToObject(o, k, buf);
    }
}

char *store_record_json(const RunRecord *r, const char *db_path)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return NULL;
    char canon[ED_ERR_FILE];
    cJSON_AddStringToObject(o, "format", PENDING_MAGIC);
    cJSON_AddNumberToObject(o, "schema_version", SCHEMA_VERSION);
    if (db_path)
        cJSON_AddStringToObject(o, "db", store_canonical_path(db_path, canon, sizeof canon) == 0 ? canon : db_path);
    cJSON_AddStringToObject(o, "id", r->id);
    cJSON_AddStringToObject(o, "driver", r->driver);
    cJSON_AddStringToObject(o, "line_id", r->line_id);
    cJSON_AddStringToObject(o, "line_hash", r->line_hash);
    cJSON_AddStringToObject(o, "stock_id", r->stock_id);
    cJSON_AddStringToObject(o, "stock_hash", r->stock_hash);
    cJSON_AddStringToObject(o, "date", r->date);
    cJSON_AddStringToObject(o, "mode", store_mode_name(r->mode));
    cJSON_AddStringToObject(o, "status", store_status_name(r->status));
    jnum(o, "time_s", r->time_s);
    jnum(o, "distance_km", r->distance_km);
    jnum(o, "fuel_l", r->fuel_l);
    jnum(o, "fuel_l_per_km", r->fuel_l_per_km);
    jnum(o, "co2_kg", r->co2_kg);
    jnum(o, "cost", r->cost);
    jnum(o, "delay_s", r->delay_s);
    cJSON_AddNumberToObject(o, "on_time", r->on_time);
    cJSON_AddNumberToObject(o, "overspeed_events", r->overspeed_events);
    cJSON_AddNumberToObject(o, "decel_events", r->decel_events);
    cJSON_AddNumberToObject(o, "late_events", r->late_events);
    cJSON_AddNumberToObject(o, "missed_stops", r->missed_stops);
    jnum(o, "overspeed_kmh_km", r->overspeed_kmh_km);
    const ScoreParts *p = &r->parts;
    cJSON *po = cJSON_AddObjectToObject(o, "parts");
    jnum(po, "score", p->score);
    cJSON_AddStringToObject(po, "ref_kind", p->ref_kind);
    jnum(po, "ref_fuel_l", p->ref_fuel_l);
    cJSON_AddStringToObject(po, "policy_hash", p->policy_hash);
    jnum(po, "fuel_bonus", p->fuel_bonus);
    jnum(po, "fuel_penalty", p->fuel_penalty);
    jnum(po, "late_penalty", p->late_penalty);
    jnum(po, "early_penalty", p->early_penalty);
    jnum(po, "overspeed_penalty", p->overspeed_penalty);
    jnum(po, "braking_penalty", p->braking_penalty);
    jnum(po, "stop_penalty", p->stop_penalty);
    jnum(po, "missed_penalty", p->missed_penalty);
    jnum(po, "unreached_penalty", p->unreached_penalty);
    cJSON *ta = cJSON_AddArrayToObject(o, "timing");
    for (int i = 0; i < r->ntiming; i++) {
        const RunTiming *t = &r->timing[i];
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "idx", t->idx);
        cJSON_AddStringToObject(e, "station", t->station);
        jnum(e, "km", t->km);
        cJSON_AddNumberToObject(e, "stop", t->stop);
        jnum(e, "scheduled_s", t->scheduled_s);
        jnum(e, "actual_s", t->actual_s);
        jnum(e, "delay_s", t->delay_s);
        cJSON_AddNumberToObject(e, "reached", t->reached);
        cJSON_AddNumberToObject(e, "stopped", t->stopped);
        jnum(e, "stop_error_m", t->stop_error_m);
        cJSON_AddItemToArray(ta, e);
    }
    cJSON *ea = cJSON_AddArrayToObject(o, "events");
    for (int i = 0; i < r->nevents; i++) {
        const RunEvent *ev = &r->events[i];
        cJSON *e = cJSON_CreateObject();
        cJSON_AddStringToObject(e, "kind", sim_event_name(ev->kind));
        cJSON_AddNumberToObject(e, "station", ev->station);
        jnum(e, "km", ev->km);
        jnum(e, "time_s", ev->time_s);
        jnum(e, "value", ev->value);
        jnum(e, "value2", ev->value2);
        cJSON_AddItemToArray(ea, e);
    }
    if (r->trace && r->trace_len) {
        char *hex = malloc(r->trace_len * 2 + 1);
        if (!hex) {
            cJSON_Delete(o);
            return NULL;
        }
        static const char digits[] = "0123456789abcdef";
        for (size_t i = 0; i < r->trace_len; i++) {
            hex[2 * i] = digits[r->trace[i] >> 4];
            hex[2 * i + 1] = digits[r->trace[i] & 15];
        }
        hex[r->trace_len * 2] = '\0';
        cJSON_AddStringToObject(o, "trace_format", STORE_TRACE_FORMAT);
        cJSON_AddStringToObject(o, "trace", hex);
        free(hex);
    }
    char *s = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    return s;
}

/* Strict getters: a missing or mistyped member sets *bad. */
static double gnum(const cJSON *o, const char *k, int *bad)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    if (cJSON_IsNull(v))
        return NAN;
    if (!cJSON_IsNumber(v)) {
        *bad = 1;
        return NAN;
    }
    return v->valuedouble;
}

static int gint(const cJSON *o, const char *k, int lo, int hi, int *bad)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    if (!cJSON_IsNumber(v) || !(v->valuedouble >= lo && v->valuedouble <= hi)
        || v->valuedouble != floor(v->valuedouble)) {
        *bad = 1;
        return 0;
    }
    return (int)v->valuedouble;
}

static void gstr(const cJSON *o, const char *k, char *dst, size_t n, int *bad)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    if (!cJSON_IsString(v) || !v->valuestring || strlen(v->valuestring) >= n || !store_name_ok(v->valuestring)) {
        *bad = 1;
        dst[0] = '\0';
        return;
    }
    ed_strlcpy(dst, v->valuestring, n);
}

static int hexval(int c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
}

int store_record_parse_json(const char *text, size_t len, RunRecord *r, char *db, size_t dbn, EdError *err)
{
    memset(r, 0, sizeof *r);
    if (db && dbn)
        db[0] = '\0';
    cJSON *o = cJSON_ParseWithLength(text, len);
    if (!o)
        return ed_fail(err, "", 0, "not JSON");
    int bad = 0;
    const cJSON *fmt = cJSON_GetObjectItemCaseSensitive(o, "format");
    if (!cJSON_IsString(fmt) || strcmp(fmt->valuestring, PENDING_MAGIC) != 0) {
        cJSON_Delete(o);
        return ed_fail(err, "", 0, "not a pending ecodrive run (no \"format\": \"%s\")", PENDING_MAGIC);
    }
    const cJSON *dbv = cJSON_GetObjectItemCaseSensitive(o, "db");
    if (db && dbn && cJSON_IsString(dbv))
        ed_strlcpy(db, dbv->valuestring, dbn);
    char buf[32];
    gstr(o, "id", r->id, sizeof r->id, &bad);
    gstr(o, "driver", r->driver, sizeof r->driver, &bad);
    gstr(o, "line_id", r->line_id, sizeof r->line_id, &bad);
    gstr(o, "line_hash", r->line_hash, sizeof r->line_hash, &bad);
    gstr(o, "stock_id", r->stock_id, sizeof r->stock_id, &bad);
    gstr(o, "stock_hash", r->stock_hash, sizeof r->stock_hash, &bad);
    gstr(o, "date", r->date, sizeof r->date, &bad);
    gstr(o, "mode", buf, sizeof buf, &bad);
    if (!bad && store_mode_parse(buf, &r->mode) < 0)
        bad = 1;
    gstr(o, "status", buf, sizeof buf, &bad);
    if (!bad && store_status_parse(buf, &r->status) < 0)
        bad = 1;
    r->time_s = gnum(o, "time_s", &bad);
    r->distance_km = gnum(o, "distance_km", &bad);
    r->fuel_l = gnum(o, "fuel_l", &bad);
    r->fuel_l_per_km = gnum(o, "fuel_l_per_km", &bad);
    r->co2_kg = gnum(o, "co2_kg", &bad);
    r->cost = gnum(o, "cost", &bad);
    r->delay_s = gnum(o, "delay_s", &bad);
    r->on_time = gint(o, "on_time", 0, 1, &bad);
    r->overspeed_events = gint(o, "overspeed_events", 0, 100000000, &bad);
    r->decel_events = gint(o, "decel_events", 0, 100000000, &bad);
    r->late_events = gint(o, "late_events", 0, 100000000, &bad);
    r->missed_stops = gint(o, "missed_stops", 0, 100000000, &bad);
    r->overspeed_kmh_km = gnum(o, "overspeed_kmh_km", &bad);
    const cJSON *po = cJSON_GetObjectItemCaseSensitive(o, "parts");
    ScoreParts *p = &r->parts;
    if (!cJSON_IsObject(po)) {
        bad = 1;
    } else {
        p->score = gnum(po, "score", &bad);
        gstr(po, "ref_kind", p->ref_kind, sizeof p->ref_kind, &bad);
        p->ref_fuel_l = gnum(po, "ref_fuel_l", &bad);
        gstr(po, "policy_hash", p->policy_hash, sizeof p->policy_hash, &bad);
        p->fuel_bonus = gnum(po, "fuel_bonus", &bad);
        p->fuel_penalty = gnum(po, "fuel_penalty", &bad);
        p->late_penalty = gnum(po, "late_penalty", &bad);
        p->early_penalty = gnum(po, "early_penalty", &bad);
        p->overspeed_penalty = gnum(po, "overspeed_penalty", &bad);
        p->braking_penalty = gnum(po, "braking_penalty", &bad);
        p->stop_penalty = gnum(po, "stop_penalty", &bad);
        p->missed_penalty = gnum(po, "missed_penalty", &bad);
        p->unreached_penalty = gnum(po, "unreached_penalty", &bad);
    }
    const cJSON *ta = cJSON_GetObjectItemCaseSensitive(o, "timing");
    const cJSON *ea = cJSON_GetObjectItemCaseSensitive(o, "events");
    if (!cJSON_IsArray(ta) || !cJSON_IsArray(ea))
        bad = 1;
    if (bad)
        goto bad;
    int nt = cJSON_GetArraySize(ta), ne = cJSON_GetArraySize(ea);
    r->timing = calloc(nt ? (size_t)nt : 1, sizeof *r->timing);
    r->events = calloc(ne ? (size_t)ne : 1, sizeof *r->events);
    if (!r->timing || !r->events)
        goto oom;
    const cJSON *e;
    int i = 0;
    cJSON_ArrayForEach(e, ta) {
        RunTiming *t = &r->timing[i++];
        t->idx = gint(e, "idx", 0, 1000000, &bad);
        gstr(e, "station", t->station, sizeof t->station, &bad);
        t->km = gnum(e, "km", &bad);
        t->stop = gint(e, "stop", 0, 1, &bad);
        t->scheduled_s = gnum(e, "scheduled_s", &bad);
        t->actual_s = gnum(e, "actual_s", &bad);
        t->delay_s = gnum(e, "delay_s", &bad);
        t->reached = gint(e, "reached", 0, 1, &bad);
        t->stopped = gint(e, "stopped", 0, 1, &bad);
        t->stop_error_m = gnum(e, "stop_error_m", &bad);
    }
    r->ntiming = nt;
    i = 0;
    cJSON_ArrayForEach(e, ea) {
        RunEvent *ev = &r->events[i++];
        gstr(e, "kind", buf, sizeof buf, &bad);
        if (!bad && store_event_parse(buf, &ev->kind) < 0)
            bad = 1;
        ev->station = gint(e, "station", -1, 1000000, &bad);
        ev->km = gnum(e, "km", &bad);
        ev->time_s = gnum(e, "time_s", &bad);
        ev->value = gnum(e, "value", &bad);
        ev->value2 = gnum(e, "value2", &bad);
    }
    r->nevents = ne;
    if (bad)
        goto bad;
    const cJSON *tr = cJSON_GetObjectItemCaseSensitive(o, "trace");
    if (tr) {
        const cJSON *tf = cJSON_GetObjectItemCaseSensitive(o, "trace_format");
        if (!cJSON_IsString(tr) || !cJSON_IsString(tf) || strcmp(tf->valuestring, STORE_TRACE_FORMAT) != 0)
            goto bad;
        size_t hl = strlen(tr->valuestring);
        if (hl % (2 * STORE_TRACE_REC) != 0 || hl / 2 > STORE_TRACE_MAX)
            goto bad;
        r->trace_len = hl / 2;
        r->trace = malloc(r->trace_len ? r->trace_len : 1);
        if (!r->trace)
            goto oom;
        for (size_t k = 0; k < r->trace_len; k++) {
            int a = hexval(tr->valuestring[2 * k]), b = hexval(tr->valuestring[2 * k + 1]);
            if (a < 0 || b < 0)
                goto bad;
            r->trace[k] = (unsigned char)(a << 4 | b);
        }
    }
    cJSON_Delete(o);
    return 0;
bad:
    cJSON_Delete(o);
    store_record_free(r);
    return ed_fail(err, "", 0, "a missing or bad value in the run record");
oom:
    cJSON_Delete(o);
    store_record_free(r);
    return ed_fail(err, "", 0, "out of memory");
}

/* ---- writing a pending file ---- */

static int mkdir_one(const char *d)
{
    return mkdir(d, 0755) == 0 || errno == EEXIST ? 0 : -1;
}

static int mkdir_parents(const char *path)
{
    char b[ED_ERR_FILE];
    if (ed_strlcpy(b, path, sizeof b) >= sizeof b)
        return -1;
    for (char *p = b + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        int r = mkdir_one(b);
        *p = '/';
        if (r < 0)
            return -1;
    }
    return mkdir_one(b);
}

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

int store_keep_pending(const RunRecord *r, const char *db_path, char *where, size_t n, EdError *err)
{
    where[0] = '\0';
    char *text = store_record_json(r, db_path);
    if (!text)
        return ed_fail(err, "", 0, "out of memory for the run record");
    char dir[ED_ERR_FILE], why1[ED_ERR_MSG] = "", why2[ED_ERR_MSG] = "";
    int ok = -1;
    if (store_pending_dir(db_path, dir, sizeof dir) == 0) {
        if (mkdir_one(dir) < 0)
            snprintf(why1, sizeof why1, "%.300s: %s", dir, strerror(errno));
        else
            ok = write_pending(dir, r->id, text, where, n, why1, sizeof why1);
    } else {
        snprintf(why1, sizeof why1, "store path too long");
    }
    if (ok < 0) {
        if (store_pending_fallback_dir(dir, sizeof dir) < 0)
            snprintf(why2, sizeof why2, "no $XDG_DATA_HOME or $HOME");
        else if (mkdir_parents(dir) < 0)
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

/* Read a whole file of at most PENDING_FILE_MAX bytes. */
static char *read_small(const char *path, size_t *len, char *why, size_t whyn)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(why, whyn, "%s", strerror(errno));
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

/* Drain the *.json files of dir into st; with only_db, only those recorded for that
 * (canonical) store path. */
static void drain_dir(Store *st, const char *dir, const char *only_db, long *drained, long *failed, char *notice,
                      size_t n)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *de;
    while ((de = readdir(d))) {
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
        int ok = 0;
        if (text && store_record_parse_json(text, len, &r, db, sizeof db, &err) == 0) {
            if (only_db && strcmp(db, only_db) != 0) {
                store_record_free(&r);
                free(text);
                continue; /* another store's */
            }
            int present = store_has_run(st, r.id), in = present == 1;
            if (present == 0)
                in = store_add_run(st, &r, &err) == 0
                     || store_has_run(st, r.id) == 1; /* another process drained it meanwhile */
            else if (present < 0)
                ed_fail(&err, "", 0, "cannot read the store");
            if (in) {
                ok = 1;
                if (unlink(path) != 0)
                    ok = 0, snprintf(why, sizeof why, "recorded, but cannot remove the file: %s", strerror(errno));
            } else {
                snprintf(why, sizeof why, "%.400s", err.msg);
            }
            store_record_free(&r);
        } else if (text) {
            snprintf(why, sizeof why, "%.400s", err.msg);
        }
        free(text);
        size_t k = strlen(notice);
        if (ok) {
            (*drained)++;
        } else {
            (*failed)++;
            if (k + 1 < n)
                snprintf(notice + k, n - k, "%spending run %.300s not recorded: %.200s", k ? "; " : "", path, why);
        }
    }
    closedir(d);
}

int store_drain_pending(Store *st, long *drained, char *notice, size_t n)
{
    *drained = 0;
    long failed = 0;
    char tmp[2 * ED_ERR_MSG] = "";
    char dir[ED_ERR_FILE], canon[ED_ERR_FILE];
    if (store_pending_dir(store_path(st), dir, sizeof dir) == 0)
        drain_dir(st, dir, NULL, drained, &failed, tmp, sizeof tmp);
    if (store_pending_fallback_dir(dir, sizeof dir) == 0
        && store_canonical_path(store_path(st), canon, sizeof canon) == 0)
        drain_dir(st, dir, canon, drained, &failed, tmp, sizeof tmp);
    if (notice && n) {
        if (*drained)
            snprintf(notice, n, "recorded %ld pending run%s into %.300s%s%.600s", *drained, *drained == 1 ? "" : "s",
                     store_path(st), tmp[0] ? "; " : "", tmp);
        else
            snprintf(notice, n, "%.900s", tmp);
    }
    return failed ? -1 : 0;
}

int store_open_and_drain(Store **out, const char *path, long *drained, char *notice, size_t n, EdError *err)
{
    if (store_open(out, path, err) < 0)
        return -1;
    long d = 0;
    char tmp[2 * ED_ERR_MSG];
    /* runs kept when the store could not be written: in now, best effort */
    store_drain_pending(*out, &d, tmp, sizeof tmp);
    if (drained)
        *drained = d;
    if (notice && n)
        ed_strlcpy(notice, tmp, n);
    return 0;
}
