/* line_write.h — a Line in memory written as a docs/formats.md line directory (line.ini,
 * profile.csv, speed.csv, stations.csv, curves.csv and tunnels.csv when it has them): what the
 * importers (line_import.h) write.  Numbers as %.10g (a position to 0.1 mm in 1000 km, an
 * altitude to the µm); each file gets the note the caller gives at its top. */
#ifndef ED_LINE_WRITE_H
#define ED_LINE_WRITE_H

#include "err.h"
#include "line.h"

#include <stdio.h>

typedef struct LineWriteNotes {
    const char *ini; /* line.ini's comment lines before [line], whole ("; …\n" each) */
    /* each CSV's comment line, without the "# " and the newline */
    const char *profile, *speed, *stations, *curves, *tunnels;
} LineWriteNotes;

/* A file of a line directory (the importers' README.md too) open for writing: name in dir. */
typedef struct LineFile { FILE *f; char path[ED_ERR_FILE]; } LineFile;
int line_file_open(LineFile *o, const char *dir, const char *name, EdError *err);
/* Closed, checked.  Returns 0, or -1 with err "PATH: cannot write: …". */
int line_file_close(LineFile *o, EdError *err);

/* Every file of l into the directory dir (which exists).  Returns 0, or -1 with err. */
int line_write(const Line *l, const char *dir, const LineWriteNotes *notes, EdError *err);

/* stations.csv alone (the timetable rewritten), its comment note.  Returns 0, or -1 with err. */
int line_write_stations(const Line *l, const char *dir, const char *note, EdError *err);

#endif
