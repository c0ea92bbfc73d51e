/* runlog.h — a model run written as a measured run (log, SPEC §3 / docs/formats.md:
 * `time_s,km,speed_kmh,notch,fuel_l`), for `ecodrive run --log FILE [--log-every S]`.
 *
 * The run is sampled in time, every S seconds from the departure (1 s by default), as a
 * recorder on the train would: inside a distance step the head's position and speed follow
 * motion.h (the reading the workbench's replay uses), the fuel grows linearly in time and the
 * notch is the step's; a train at rest (a dwell at a stop) gives rows at speed 0 with the
 * clock running and idle fuel; the last row is the state where the run ended (the terminus),
 * whatever the sampling.  The notch is a discrete channel and is also written where it
 * changes (an event recorder's row at the moment of the change): a log row's notch is in force
 * from its km on (the workbench's replay, wb_compare.c), and between periodic samples a
 * virtual driver changes notch at any step (holding a limit, braking to a stop), which no
 * sampling interval could carry otherwise.  Comments name the line and stock and the options the log format has
 * comments for: `# mass_t` when the mass effect is on, `# wind_kmh` / `# wind_from_deg` when
 * the wind effect is.  Written whole or not at all (outfile.h).
 */
#ifndef ED_RUNLOG_H
#define ED_RUNLOG_H

#include "err.h"
#include "motion.h"
#include "outfile.h"
#include "sim.h"

typedef struct RunLog {
    OutFile out;
    double  every_s;
    long    next_k;       /* the next sample is at next_k · every_s */
    double  last_t_s;     /* time of the last row written (-1 before the first) */
    int     have_end;     /* the last step's end is known (end_*) */
    double  end_x_m, end_t_s, end_fuel_l, end_notch; /* where the last step ended */
    int     failed;
} RunLog;

/* Open path for the run about to start on sim (initialised: its line, stock and options give
 * the comments); every_s > 0.  Returns 0, or -1 with err (nothing left behind). */
int  runlog_open(RunLog *w, const char *path, double every_s, const Sim *sim, EdError *err);
/* SimRowFn-compatible: called with every row of the run (sim_run), the last one included. */
int  runlog_row(void *w, const Sim *sim, const SimRow *row);
/* Finish: the last row (the state sim ended in), then rename into place.  Returns 0 or -1 with err. */
int  runlog_close(RunLog *w, const Sim *sim, EdError *err);
/* Give up: remove the temporary file. */
void runlog_abort(RunLog *w);

#endif
