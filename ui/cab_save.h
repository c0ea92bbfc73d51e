/* cab_save.h — save and resume a long route (ui/cab_save.c, which alone changes the Cab's
 * resume_path and save_path, and reads a saved run's part of the CabRun back into it).  A saved
 * run is one file in cab_saved_dir(): a text header (format, the line's and the stock's content hashes, the drive's command line, one argument a line), then the engine's
 * moving part (sim_save_state) and the cab's (control, pacing, rows, log), written whole or
 * not at all (src/outfile.c).  It is read back by the same build only. */
#ifndef ED_CAB_SAVE_H
#define ED_CAB_SAVE_H

#include "cab.h"

/* $XDG_DATA_HOME/ecodrive/saved (cab_aborted_dir's, then saved/; created). Returns buf or NULL. */
const char *cab_saved_dir(char *buf, size_t n);

/* Save the run now (resume_path when it continues one, else a new file) and mark it saved
 * (save_path): the caller quits without recording it.  Returns 0, or -1 with err. */
int  cab_save(Cab *c, EdError *err);

/* The newest saved run (by modification time) into path.  Returns 0, or -1 when none. */
int  cab_saved_newest(char *path, size_t n);

/* The command line a saved run was started with: *argv (argv[0] "drive", *argc in all) and
 * the hashes; free with cab_saved_args_free.  Returns 0, or -1 with err (FILE:LINE). */
typedef struct CabSavedArgs {
    int    argc;
    char **argv;
    char   line_hash[17], stock_hash[17];
} CabSavedArgs;
int  cab_saved_args(const char *path, CabSavedArgs *a, EdError *err);
void cab_saved_args_free(CabSavedArgs *a);

/* Continue the saved run at path in c (cab_init'ed from its command line and cab_set_part
 * done; before cab_ghost_plan): the line and stock must be the ones it was saved with.  Sets
 * resume_path.  Returns 0, or -1 with err (FILE:LINE; the cab is then to be freed). */
int  cab_resume(Cab *c, const char *path, EdError *err);

#endif
