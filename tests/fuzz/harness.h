/* harness.h — one fuzz entry per reader.  Each takes arbitrary bytes, writes them
 * where the reader expects a file, runs the reader and frees what it built.  The
 * libFuzzer targets (fuzz_*.c) call these; so does tests/test_fuzz_regress.c, which
 * replays every saved crash and seed on every `make test`.
 *
 *   line    first byte picks the file of a copy of lines/test-stop to replace
 *           (line.ini, profile, speed, stations, curves, tunnels, heading); the rest
 *           is its content; then the line is loaded and driven one flatout run
 *   stock   likewise for a copy of stock/592 (unit.ini, traction, fuel)
 *   script  a driving script, then played on lines/test-stop
 *   log     a measured log (time_s,km,speed_kmh,notch[,fuel_l])
 *   policy  the scoring policy (scores/policy.ini)
 *   import  a foreign score store merged into a scratch trainer's store
 *   saved   a saved cab run (ui/cab_save.c) without its checksum line: the harness makes the
 *           checksum, so edits reach the value checks; resumed on lines/demo and, when taken,
 *           driven on a few steps
 *   pending a pending run's JSON (scores/pending.c), its checksum made likewise, drained into a
 *           fresh store: recorded, or refused and moved aside with the reason said
 */
#ifndef ED_FUZZ_HARNESS_H
#define ED_FUZZ_HARNESS_H

#include <stddef.h>
#include <stdint.h>

/* Each returns 1 when the reader took the input, 0 when it refused it with a FILE:LINE
 * message, -1 when it refused it without one; the libFuzzer targets return 0 whatever. */
int fuzz_line(const uint8_t *data, size_t n);
int fuzz_stock(const uint8_t *data, size_t n);
int fuzz_script(const uint8_t *data, size_t n);
int fuzz_log(const uint8_t *data, size_t n);
int fuzz_policy(const uint8_t *data, size_t n);
int fuzz_import(const uint8_t *data, size_t n);
int fuzz_saved(const uint8_t *data, size_t n);
int fuzz_pending(const uint8_t *data, size_t n);
/* A valid saved run (without its checksum line) for the seed corpus: malloc'd. 0 or -1. */
int fuzz_saved_seed(uint8_t **out, size_t *n);

/* The harness works in a private scratch directory (created on first use). */
const char *fuzz_scratch(void);

#endif
