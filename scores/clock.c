/* clock.c — the recorder's clock (clock.h).  File times are read with statx, as the kernel keeps
 * them: a preloaded clock (faketime) shifts stat's answers by its own offset, and would hide
 * itself. */
#define _GNU_SOURCE /* statx */
#include "clock.h"

#include "store.h"

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static void iso(double t, char out[32])
{
    time_t s = (time_t)t;
    struct tm tm;
    if (!gmtime_r(&s, &tm) || strftime(out, 32, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
        snprintf(out, 32, "%.0f s", t);
}

/* "3 days", "5 hours", "12 min" */
static void span(double s, char *out, size_t n)
{
    if (s >= 43200)
        snprintf(out, n, "%.0f day%s", s / 86400 + 0.5 >= 2 ? s / 86400 : 1.0, s / 86400 + 0.5 >= 2 ? "s" : "");
    else if (s >= 3600)
        snprintf(out, n, "%.0f hour%s", s / 3600, s / 3600 + 0.5 >= 2 ? "s" : "");
    else
        snprintf(out, n, "%.0f min", s / 60);
}

/* The modification time of path (or of fd when path is ""), seconds; 0 when unknown. */
static double mtime_of(int fd, const char *path)
{
    struct statx sx;
    if (statx(fd, path, *path ? 0 : AT_EMPTY_PATH, STATX_MTIME | STATX_TYPE, &sx) != 0)
        return 0;
    if (*path && !S_ISREG(sx.stx_mode))
        return 0;
    return (double)sx.stx_mtime.tv_sec + sx.stx_mtime.tv_nsec * 1e-9;
}

/* The newest modification time of dir's regular files (seconds, with fraction), and which. */
static double newest_file(const char *dir, char *which, size_t n)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    double best = 0;
    struct dirent *e;
    char path[4096];
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= (int)sizeof path)
            continue;
        double t = mtime_of(AT_FDCWD, path);
        if (t > best) {
            best = t;
            snprintf(which, n, "%s", path);
        }
    }
    closedir(d);
    return best;
}

/* The file system's clock: the modification time the kernel gives a file written now. */
static double fs_now(void)
{
    const char *tmp = getenv("TMPDIR");
    char path[4096];
    snprintf(path, sizeof path, "%s/ecodrive-clock-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    int fd = mkstemp(path);
    if (fd < 0)
        return 0;
    double t = write(fd, "", 1) == 1 ? mtime_of(fd, "") : 0;
    close(fd);
    unlink(path);
    return t;
}

int clock_suspect(const char *line_dir, char *why, size_t n)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    double now = (double)ts.tv_sec + ts.tv_nsec * 1e-9;
    char a[32], b[32], d[32], file[4096] = "";
    iso(now, a);
    if (now < STORE_EPOCH_S) {
        snprintf(why, n, "the clock says %s, before 2020 (a clock reset?)", a);
        return 1;
    }
    double fs = fs_now();
    if (fs > 0 && now - fs > STORE_CLOCK_AHEAD_S) {
        span(now - fs, d, sizeof d);
        iso(fs, b);
        snprintf(why, n, "the clock says %s, %s ahead of the file system's clock (%s)", a, d, b);
        return 1;
    }
    double lf = line_dir ? newest_file(line_dir, file, sizeof file) : 0;
    if (lf > 0 && lf - now > STORE_CLOCK_AHEAD_S) {
        span(lf - now, d, sizeof d);
        iso(lf, b);
        snprintf(why, n, "the clock says %s, %s before %.300s was last written (%s)", a, d, file, b);
        return 1;
    }
    return 0;
}
