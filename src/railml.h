/* railml.h — railML 3.x (and 2.x: railml.c read_doc2, the same subset on one track) infrastructure in (https://www.railml.org; railML® is a registered
 * trademark of railML.org), a documented subset, as a docs/formats.md line directory.
 *
 * The subset (docs/lines.md): one netElement with a length (one track; the line
 * runs along it from 0 to its length), positions on it as intrinsic coordinates (0 … 1 ×
 * length) or as linear coordinates (measure, m, less the measure at the netElement's start);
 *   infrastructure/geometry/gradientCurves/gradientCurve          curveType straight, gradient ‰
 *   infrastructure/geometry/horizontalCurves/horizontalCurve      curveType arc (radius, m) or straight
 *   infrastructure/functionalInfrastructure/speeds/speedSection   maxSpeed km/h
 *   infrastructure/functionalInfrastructure/operationalPoints/operationalPoint  <name name=…>, spotLocation
 * Each located by one linearLocation (spotLocation for an operational point).  Anything else the
 * subset reads but cannot carry (a second netElement, a clothoid, a vertical arc, a speed profile,
 * overlaps, gaps) is an error "FILE:LINE: message"; elements outside these paths are ignored.
 *
 * The file is parsed by libxml2 with no network (XML_PARSE_NONET), no entity substitution, no
 * DTD loading, a document with a DOCTYPE refused, and at most RML_MAX_BYTES.  The railML schemas
 * (CC BY-NC-ND 4.0, distributed by railML.org only) are neither shipped nor used: the file is
 * checked against the subset, not validated against the schema. */
#ifndef ED_RAILML_H
#define ED_RAILML_H

#include "err.h"
#include "line.h"
#include "sim.h"
#include "stock.h"
#include "line_import.h"

#define RML_MAX_BYTES (64L << 20) /* a railML file larger than this is refused */

typedef struct RmlSpan { double from_m, to_m, value; int line; } RmlSpan; /* value: ‰, km/h or radius m (0 straight) */
typedef struct RmlPoint { double pos_m; char name[LINE_NAME]; int line; } RmlPoint;

typedef struct RmlInfra {
    char      version[16];     /* the railML version attribute, "3.2" */
    char      net_id[128];     /* the netElement's id */
    int       net_line;        /* its line in the file */
    double    length_m;        /* the netElement's length */
    RmlSpan  *gradients; int ngradients; /* sorted, contiguous from 0 to length (none: level) */
    RmlSpan  *limits;    int nlimits;    /* sorted, contiguous from 0 to length */
    RmlSpan  *curves;    int ncurves;    /* arcs only (straights dropped), sorted, apart */
    RmlPoint *stations;  int nstations;  /* sorted; the first at 0, the last at length */
} RmlInfra;

/* Read and check a railML file. Returns 0, or -1 with err "FILE:LINE: message" (nothing left allocated). */
int rml_read(RmlInfra *r, const char *path, EdError *err);
void rml_free(RmlInfra *r);

/* railML's importer, for line_import.h's import_file: the file at path as a line directory at
 * out_dir (import_line: the timetable sized by the flatout driver of st, checked, written whole
 * or not at all).  rep: the figures (id = the file's base name; ncurve_sections = ncurve_rows =
 * the arcs). */
extern const ImportKind rml_importer;

#endif
