#include "inifile.h"

#include "csv.h"
#include "fnv.h"
#include "textcol.h"

#include <errno.h>
#include <ini.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    IniKey     *keys;
    int         n;
    const char *free_section;
    IniFreeCb   free_cb;
    void       *user;
    EdError    *err;
    int         failed;
    FILE       *f;
    int         line, next; /* the line inih handles now, the one it reads next */
    int         unclosed;   /* the first line that opens a [section without its ']' */
} IniCtx;

/* inih's reader: fgets, counting lines so the handler knows the key's own line. */
static char *count_reader(char *str, int num, void *stream)
{
    IniCtx *c = stream;
    char *s = fgets(str, num, c->f);
    if (s) {
        c->line = c->next;
        if (strchr(s, '\n'))
            c->next++;
        const char *p = s + strspn(s, " \t");
        if (*p == '[' && !strchr(p, ']') && !c->unclosed)
            c->unclosed = c->line;
    }
    return s;
}

int ini_key_line(const IniKey *keys, int n, const char *section, const char *key)
{
    for (int i = 0; i < n; i++)
        if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].key, key) == 0)
            return keys[i].seen;
    return 0;
}

static int section_known(const IniCtx *c, const char *section)
{
    for (int i = 0; i < c->n; i++)
        if (strcmp(c->keys[i].section, section) == 0)
            return 1;
    return 0;
}

/* inih calls this per key; returning 0 makes ini_parse return the line number. */
static int handler(void *user, const char *section, const char *name, const char *value)
{
    IniCtx *c = user;
    EdError *err = c->err;
    if (c->failed)
        return 1; /* inih goes on after an error; keep the first message */
    c->failed = 1;
    if (c->free_section && strcmp(section, c->free_section) == 0) {
        if (c->free_cb && c->free_cb(c->user, name, value, err) < 0)
            return 0;
        c->failed = 0;
        return 1;
    }
    if (!section_known(c, section)) {
        snprintf(err->msg, sizeof err->msg, "unknown section [%s]", section);
        return 0;
    }
    for (int i = 0; i < c->n; i++) {
        IniKey *k = &c->keys[i];
        if (strcmp(k->section, section) != 0 || strcmp(k->key, name) != 0)
            continue;
        if (k->seen) {
            snprintf(err->msg, sizeof err->msg, "[%s] %s given twice", section, name);
            return 0;
        }
        k->seen = c->line > 0 ? c->line : 1;
        if (k->type == INI_STR) {
            if (strlen(value) >= k->dst_size) {
                snprintf(err->msg, sizeof err->msg, "[%s] %s is longer than %zu characters", section,
                         name, k->dst_size - 1);
                return 0;
            }
            char why[96];
            if (ed_text_check(value, why, sizeof why) < 0) {
                snprintf(err->msg, sizeof err->msg, "[%s] %s: %s", section, name, why);
                return 0;
            }
            ed_strlcpy(k->dst, value, k->dst_size);
        } else {
            double v;
            if (!*value) {
                snprintf(err->msg, sizeof err->msg, "[%s] %s has no value", section, name);
                return 0;
            }
            if (csv_parse_double(value, &v) < 0) {
                snprintf(err->msg, sizeof err->msg, "[%s] %s is not a number: '%.40s'", section, name, value);
                return 0;
            }
            if (k->lo <= k->hi && (v < k->lo || v > k->hi)) {
                snprintf(err->msg, sizeof err->msg, "[%s] %s = %g is outside %g … %g", section, name, v,
                         k->lo, k->hi);
                return 0;
            }
            if (k->type == INI_INT) {
                if (v != (double)(int)v) {
                    snprintf(err->msg, sizeof err->msg, "[%s] %s must be a whole number, not %g", section,
                             name, v);
                    return 0;
                }
                *(int *)k->dst = (int)v;
            } else {
                *(double *)k->dst = v;
            }
        }
        c->failed = 0;
        return 1;
    }
    snprintf(err->msg, sizeof err->msg, "unknown key '%s' in [%s]", name, section);
    return 0;
}

static int count_lines(const char *path)
{
    FILE *f = ed_open_regular(path, NULL);
    if (!f)
        return 0;
    int n = 0, c, last = '\n';
    while ((c = fgetc(f)) != EOF) {
        if (c == '\n')
            n++;
        last = c;
    }
    fclose(f);
    return last == '\n' ? n : n + 1;
}

int ini_load(const char *path, IniKey *keys, int n, const char *free_section, IniFreeCb free_cb,
             void *user, EdError *err)
{
    EdError local;
    if (!err)
        err = &local;
    for (int i = 0; i < n; i++)
        keys[i].seen = 0;
    FILE *f = ed_open_regular(path, err);
    if (!f)
        return -1;
    /* inih reads binary junk happily: refuse NUL bytes first */
    int c;
    int line = 1;
    while ((c = fgetc(f)) != EOF) {
        if (c == '\0') {
            fclose(f);
            return ed_fail(err, path, line, "NUL byte in text file (binary data?)");
        }
        if (c == '\n')
            line++;
    }
    rewind(f);
    IniCtx ctx = {keys, n, free_section, free_cb, user, err, 0, f, 1, 1, 0};
    err->msg[0] = '\0';
    int rc = ini_parse_stream(count_reader, &ctx, handler, &ctx);
    fclose(f);
    if (rc != 0) {
        if (rc < 0)
            return ed_fail(err, path, 0, "cannot read");
        char msg[ED_ERR_MSG];
        if (rc == ctx.unclosed) /* inih goes on in the section before: its keys' messages would mislead */
            ed_strlcpy(msg, "unclosed section header (expected [name])", sizeof msg);
        else
            ed_strlcpy(msg, err->msg[0] && ctx.failed ? err->msg : "syntax error (expected [section] or key = value)",
                       sizeof msg);
        return ed_fail(err, path, rc, "%s", msg);
    }
    for (int i = 0; i < n; i++)
        if (keys[i].required && !keys[i].seen)
            return ed_fail(err, path, count_lines(path), "missing key '%s' in [%s]", keys[i].key,
                           keys[i].section);
    return 0;
}

typedef struct {
    char **v;
    int    n, cap, oom;
} Triples;

static int triple_cb(void *user, const char *section, const char *name, const char *value)
{
    Triples *t = user;
    char num[40];
    double x;
    if (csv_parse_double(value, &x) == 0) {
        snprintf(num, sizeof num, "N%.17g", x == 0 ? 0.0 : x);
        value = num;
    }
    size_t n = strlen(section) + strlen(name) + strlen(value) + 4;
    if (t->n == t->cap) {
        int cap = t->cap ? 2 * t->cap : 32;
        char **v = realloc(t->v, (size_t)cap * sizeof *v);
        if (!v) {
            t->oom = 1;
            return 1;
        }
        t->v = v, t->cap = cap;
    }
    char *e = malloc(n);
    if (!e) {
        t->oom = 1;
        return 1;
    }
    snprintf(e, n, "%s\x1f%s\x1f%s%s", section, name, value == num ? "" : "T", value);
    t->v[t->n++] = e;
    return 1;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int ini_hash_canonical(const char *path, unsigned long long *h, EdError *err)
{
    FILE *f = ed_open_regular(path, err);
    if (!f)
        return -1;
    Triples t = {0};
    int rc = ini_parse_file(f, triple_cb, &t);
    fclose(f);
    if (rc == 0 && !t.oom) {
        qsort(t.v, (size_t)t.n, sizeof *t.v, cmp_str);
        for (int i = 0; i < t.n; i++)
            *h = ed_fnv1a(ed_fnv1a(*h, t.v[i], strlen(t.v[i])), "\x1e", 1);
    }
    for (int i = 0; i < t.n; i++)
        free(t.v[i]);
    free(t.v);
    if (t.oom)
        return ed_fail(err, path, 0, "out of memory");
    if (rc != 0)
        return ed_fail(err, path, rc > 0 ? rc : 0, "cannot read as INI");
    return 0;
}
