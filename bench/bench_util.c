/* bench_util.c — see bench_util.h. */
#include "bench_util.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

double bench_wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

double bench_cpu_s(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

int bench_tmpdir(char *dir, const char *who, const char *file, char *path, size_t n)
{
    if (!mkdtemp(dir)) {
        fprintf(stderr, "%s: mkdtemp: %s\n", who, strerror(errno));
        return -1;
    }
    if (file && (size_t)snprintf(path, n, "%s/%s", dir, file) >= n) {
        fprintf(stderr, "%s: %s/%s: path too long\n", who, dir, file);
        bench_rmtree(dir, who);
        return -1;
    }
    return 0;
}

int bench_rmtree(const char *dir, const char *who)
{
    char cmd[600];
    if (snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir) < (int)sizeof cmd && system(cmd) == 0)
        return 0;
    fprintf(stderr, "%s: could not remove %s\n", who, dir);
    return -1;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

void bench_sort(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_d);
}
