/* clock.h — the recorder's clock (issue 27): is the clock a run is about to be dated by
 * plausible?  `run --driver`, `drive --driver` and `batch --driver` ask before they record. */
#ifndef ED_CLOCK_H
#define ED_CLOCK_H

#include <stddef.h>

/* 1 with why (one sentence, no program name) when the clock of this process is not to be
 * trusted; 0 when it is plausible.  Suspect is a clock
 *   - before 2020 (STORE_EPOCH_S: a reset clock, 1979 or 1970),
 *   - more than STORE_CLOCK_AHEAD_S behind the newest of line_dir's files (their modification
 *     times: the line cannot have been written after the run), or
 *   - more than STORE_CLOCK_AHEAD_S ahead of the file system's clock (the modification time of a
 *     file written now in $TMPDIR or /tmp: a clock moved for this process, as faketime or a time
 *     namespace does — a machine whose whole clock is ahead shows nothing offline).
 * line_dir may be NULL (no line check). */
int clock_suspect(const char *line_dir, char *why, size_t n);

#endif
