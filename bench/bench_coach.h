/* bench_coach.h — issue 29: `coach DRIVER` over 500 stored runs of one driver on demo (virtual
 * drivers with Vt and D swept), re-simulation included: wall time with one thread a core and
 * with one thread, the first call (the reference plan computed and kept) and the next (read
 * from the plan cache).  Returns 0, or -1 on error. */
#ifndef ED_BENCH_COACH_H
#define ED_BENCH_COACH_H

int coach_bench(void);

#endif
