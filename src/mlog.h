/* mlog.h — measured runs (logs): `time_s,km,speed_kmh,notch[,fuel_l]`, SPEC §3.
 *
 * Loading checks every row; it reports and repairs what a recorder really does:
 * gaps in time, repeated timestamps (dropped), and GPS jumps (km moving faster or
 * backwards than the speed allows: the row is dropped).  Each is counted and the
 * first few are listed in `notes` for the user.
 */
#ifndef ED_MLOG_H
#define ED_MLOG_H

#include "err.h"

typedef struct MlogRow { double time_s, km, speed_kmh, notch, fuel_l; } MlogRow;

typedef struct Mlog {
    char     path[ED_ERR_FILE];
    MlogRow *rows;
    int      n;
    int      has_fuel;
    char     line_id[128], stock_id[128], date[64], driver[128];
    int      line_id_line, stock_id_line;
    double   mass_t, wind_kmh, wind_from_deg; /* NAN when not given */
    int      gaps, repeats, jumps;            /* repaired on load */
    char     notes[1024];
} Mlog;

int  mlog_load(Mlog *lg, const char *path, EdError *err);
void mlog_free(Mlog *lg);

#endif
