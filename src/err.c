#include "err.h"
#include "textcol.h"

#include <errno.h>
#include <stdlib.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

int ed_fail(EdError *err, const char *file, int line, const char *fmt, ...)
{
    if (!err)
        return -1;
    ed_strlcpy(err->file, file ? file : "", sizeof err->file);
    err->line = line;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    return -1;
}

const char *ed_format(const EdError *err, char *buf, size_t n)
{
    if (err->file[0] && err->line > 0)
        snprintf(buf, n, "%s:%d: %s", err->file, err->line, err->msg);
    else if (err->file[0]) /* the file as a whole: GNU's "FILE: message" */
        snprintf(buf, n, "%s: %s", err->file, err->msg);
    else
        snprintf(buf, n, "%s", err->msg);
    return buf;
}

int ed_sfmt(char *buf, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(buf, n, fmt, ap);
    va_end(ap);
    return k;
}

size_t ed_strlcpy(char *dst, const char *src, size_t n)
{
    size_t len = strlen(src);
    if (n) {
        size_t k = len < n - 1 ? len : n - 1;
        memcpy(dst, src, k);
        dst[k] = '\0';
    }
    return len;
}

int ed_path(char *out, size_t n, const char *dir, const char *name)
{
    int k = snprintf(out, n, "%s/%s", dir, name);
    return (k < 0 || (size_t)k >= n) ? -1 : 0;
}

const char *ed_dir_base(const char *dir, char *buf, size_t n)
{
    ed_strlcpy(buf, dir, n);
    size_t k = strlen(buf);
    while (k > 1 && buf[k - 1] == '/')
        buf[--k] = '\0';
    const char *slash = strrchr(buf, '/');
    return slash ? slash + 1 : buf;
}

int ed_dir_id(const char *dir, char *id, size_t n, const char *kind, EdError *err)
{
    char tmp[ED_ERR_FILE], why[96];
    ed_strlcpy(id, ed_dir_base(dir, tmp, sizeof tmp), n);
    if (ed_text_check(id, why, sizeof why) < 0)
        return ed_fail(err, dir, 0, "the directory's name is the %s's id: %s", kind, why);
    return 0;
}

/* Levenshtein distance of a and b (at most 63 characters each count; longer: far). */
static int edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63 || lb > 63)
        return 99;
    int row[64];
    for (size_t j = 0; j <= lb; j++)
        row[j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        int diag = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= lb; j++) {
            int up = row[j];
            int ca = a[i - 1] >= 'A' && a[i - 1] <= 'Z' ? a[i - 1] + 32 : a[i - 1];
            int cb = b[j - 1] >= 'A' && b[j - 1] <= 'Z' ? b[j - 1] + 32 : b[j - 1];
            int best = diag + (ca != cb);
            if (row[j] + 1 < best)
                best = row[j] + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

const char *ed_did_you_mean(const char *word, const char *const *cand, int n)
{
    const char *w = strncmp(word, "--", 2) == 0 ? word + 2 : word;
    const char *best = NULL;
    int bestd = 3;
    for (int i = 0; i < n; i++) {
        const char *c = strncmp(cand[i], "--", 2) == 0 ? cand[i] + 2 : cand[i];
        int d = edit_distance(w, c);
        if (d < bestd && d < (int)strlen(w)) {
            bestd = d;
            best = cand[i];
        }
    }
    return best;
}

static int mkdir_one(const char *d, unsigned mode)
{
    return mkdir(d, (mode_t)mode) == 0 || errno == EEXIST ? 0 : -1;
}

int ed_mkdir_p(const char *dir, unsigned mode)
{
    char b[ED_ERR_FILE];
    if (ed_strlcpy(b, dir, sizeof b) >= sizeof b) {
        errno = ENAMETOOLONG;
        return -1;
    }
    for (char *p = b + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        int r = mkdir_one(b, mode);
        *p = '/';
        if (r < 0)
            return -1;
    }
    return mkdir_one(b, mode);
}

void ed_free_all(void *const *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        free(p[i]);
}

FILE *ed_open_regular(const char *path, EdError *err)
{
    /* O_NONBLOCK: opening a FIFO with no writer would wait forever; cleared once it is known
     * to be a regular file */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY);
    if (fd < 0) {
        ed_fail(err, path, 0, "cannot open: %s", strerror(errno));
        return NULL;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        ed_fail(err, path, 0, "cannot open: %s", strerror(errno));
        close(fd);
        return NULL;
    }
    if (!S_ISREG(st.st_mode)) {
        ed_fail(err, path, 0, "not a regular file");
        close(fd);
        return NULL;
    }
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0)
        fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        ed_fail(err, path, 0, "cannot open: %s", strerror(errno));
        close(fd);
    }
    return f;
}

int ed_path_exists(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0 || errno != ENOENT;
}

void *ed_grow(void *v, int n, int *cap, int first, size_t size)
{
    if (n < *cap)
        return v;
    int want = *cap ? *cap * 2 : first;
    void *g = realloc(v, (size_t)want * size);
    if (g)
        *cap = want; /* only once it is there */
    return g;
}
