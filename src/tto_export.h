/* tto_export.h — TTOBench files (github.com/dkouzoup/TTOBench) of our lines and stock, each
 * passing TTOBench's own validators (utils/validate_*.py; tests/ttobench_validate.sh). */
#ifndef ED_TTO_EXPORT_H
#define ED_TTO_EXPORT_H

#include "err.h"
#include "line.h"
#include "stock.h"

/* A TTOBench track file of line l (stops = the scheduled stops; a note of what the format
 * cannot carry in metadata.description), written to path through a temporary file; an
 * imported line's own track file (IMPORT_TTO_SOURCE) gives its curvature sections back. */
int tto_export_line(const Line *l, const char *path, EdError *err);

/* A TTOBench train file of stock s (length, mass, rho, max traction force and power, brake
 * force, max speed, Davis r0 r1 r2; the note of what it cannot carry — the notch and fuel
 * tables — in metadata.description), written to path through a temporary file. */
int tto_export_stock(const Stock *s, const char *path, EdError *err);

#endif
