/* bench_clock.h — the benches' clocks and their sorting of timings (bench_clock.c). */
#ifndef ED_BENCH_CLOCK_H
#define ED_BENCH_CLOCK_H

/* Seconds on the monotonic clock. */
double bench_wall_s(void);

/* CPU seconds of the process so far: user + system, every thread. */
double bench_cpu_s(void);

/* v[0 … n−1] in ascending order (timings: their median v[n / 2], the worst v[n − 1]). */
void bench_sort(double *v, int n);

#endif
