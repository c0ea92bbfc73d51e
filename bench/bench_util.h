/* bench_util.h — what the benches share (bench_util.c): their clocks, the sorting of timings, a
 * scratch directory. */
#ifndef ED_BENCH_UTIL_H
#define ED_BENCH_UTIL_H

#include <stddef.h>

/* Seconds on the monotonic clock. */
double bench_wall_s(void);

/* CPU seconds of the process so far: user + system, every thread. */
double bench_cpu_s(void);

/* v[0 … n−1] in ascending order (timings: their median v[n / 2], the worst v[n − 1]). */
void bench_sort(double *v, int n);

/* mkdtemp(dir) (a template ending in XXXXXX) and, file not NULL, the path of file in it into
 * path (n bytes); 0, or -1 after saying "who: mkdtemp: why" (or that the path is too long). */
int bench_tmpdir(char *dir, const char *who, const char *file, char *path, size_t n);

/* dir and all in it removed (rm -rf); 0, or -1 after saying "who: could not remove dir". */
int bench_rmtree(const char *dir, const char *who);

#endif
