/* tto_import.h — a TTOBench track (ttobench.h's reader) as a docs/formats.md line directory,
 * fed to the import pipeline (line_import.h): station names from the track's id, a clothoid cut
 * into constant-radius pieces (ImportOptions.piece_m), tunnels named by their cross section, the
 * track file kept beside the line (IMPORT_TTO_SOURCE, what export writes its curvature sections
 * back from), a README of what came from the file and what was added; with a journey
 * (ImportOptions.journey) its timing points are the stations and its windows the timetable.
 * A row the line loader refuses is reported at the file's JSON path (T.json: stops.values[1]). */
#ifndef ED_TTO_IMPORT_H
#define ED_TTO_IMPORT_H

#include "line_import.h"
#include "ttobench.h"

/* TTOBench's importer: with import_file (line_import.h), a track file as a line directory at
 * out_dir (import_line; --journey its timetable). */
extern const ImportKind tto_importer;

#endif
