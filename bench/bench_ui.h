/* bench_ui.h — the cab's benchmark, for bench/bench.c (no curses here).
 *
 * ui_bench() draws frames of the cab (80x24 and 200x60) and of the results screen
 * into a curses screen on /dev/null and prints ms per frame, then runs the cab's
 * own loop (ui_tick, a 40 ms key timeout) for 10 s of wall time at 8x on the demo
 * line under notch 6 and prints the CPU share (getrusage / wall time).
 * Run from the repository's top directory (it loads lines/demo, stock/592).
 * Returns 0, or -1 when the set-up fails (message on stderr). */
#ifndef ED_BENCH_UI_H
#define ED_BENCH_UI_H

int ui_bench(void);

#endif
