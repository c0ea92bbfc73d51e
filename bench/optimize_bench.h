/* optimize_bench.h — the optimizer's benchmark, called from bench.c. */
#ifndef ED_OPTIMIZE_BENCH_H
#define ED_OPTIMIZE_BENCH_H

/* Benchmark: optimise valencia-cuenca with the 592 (found from the working directory)
 * and print the wall-clock time on stdout.  Returns 0, or 1 when the data is missing. */
int optimize_bench(void);

#endif
