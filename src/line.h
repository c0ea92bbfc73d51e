/* line.h — a line (route): geometry, limits and timetable, loaded from lines/<id>/.
 *
 * Distances are km from the line's origin along the run; altitudes m; limits km/h;
 * times seconds after midnight.  See docs/formats.md for the files.
 */
#ifndef ED_LINE_H
#define ED_LINE_H

#include "err.h"

#define LINE_NAME 128
#define LINE_MAX_ROWS 1000000 /* rows of a line file at most: bounds the memory a hostile file can take */

typedef struct { double km, altitude_m; } LineProfilePt;
typedef struct { double km, limit_kmh; } LineLimit;
typedef struct { double from_km, to_km, radius_m; } LineCurve;
typedef struct { double from_km, to_km; char name[LINE_NAME]; } LineTunnel;
typedef struct { double km, heading_deg; } LineHeading;
typedef struct { double km, pk; int direction; } LinePkPost; /* a chainage break: from km, posts read pk ± (km' − km) */

typedef struct LineStation {
    double km;
    char   name[LINE_NAME];
    int    has_arrive, has_depart;
    double arrive_s, depart_s; /* seconds after midnight */
    int    stop;               /* 1: scheduled stop; 0: timing point passed at depart */
} LineStation;

typedef struct Line {
    char   id[LINE_NAME];   /* directory name */
    char   name[LINE_NAME]; /* display name */
    char   dir[ED_ERR_FILE];
    double length_km;
    double pk_origin;
    int    pk_direction;    /* +1 posts rise along the run, -1 they fall */
    int    has_weather;
    double wind_kmh, wind_from_deg;
    LineProfilePt *profile; int nprofile;
    LineLimit     *limits;  int nlimits;
    LineStation   *stations; int nstations;
    LineCurve     *curves;  int ncurves;
    LineTunnel    *tunnels; int ntunnels;
    LineHeading   *headings; int nheadings;
    LinePkPost    *pkposts; int npkposts; /* kmposts.csv (optional): where the posts' series changes */
    unsigned long long hash;        /* content hash of what was parsed from the files (ed_hash_parsed) */
    unsigned long long legacy_hash; /* hash of the files' raw bytes (ed_hash_files): what older versions stored */
} Line;

/* Load the line in directory dir. On failure nothing is left allocated,
 * *line is zeroed and err says FILE:LINE: what. Returns 0 or -1. */
int line_load(Line *line, const char *dir, EdError *err);

/* Free what line_load allocated; a zeroed Line is accepted. */
void line_free(Line *line);

/* Queries (km clamped to [0, length_km]). */
double line_altitude_m(const Line *l, double km);
double line_limit_kmh(const Line *l, double km);      /* limit in force at km */
double line_radius_m(const Line *l, double km);       /* 0 on straight track */
int    line_in_tunnel(const Line *l, double km);      /* 1 inside a tunnel */
double line_heading_deg(const Line *l, double km);    /* 0 when no heading.csv */
double line_pk(const Line *l, double km);             /* kilometre post shown at km (kmposts.csv's series) */

/* The same queries for a sweep along the line (sim_init's route grid): each starts from
 * where the cursor's last query of its kind found its row, instead of searching (the same
 * answers: the rows are in order of km).  Zero the cursor to start; any km order works. */
typedef struct LineCursor { int profile, limit, heading, curve, tunnel; } LineCursor;
double line_altitude_m_at(const Line *l, double km, LineCursor *c);
double line_limit_kmh_at(const Line *l, double km, LineCursor *c);
double line_radius_m_at(const Line *l, double km, LineCursor *c);
int    line_in_tunnel_at(const Line *l, double km, LineCursor *c);
double line_heading_deg_at(const Line *l, double km, LineCursor *c);
const LineStation *line_origin(const Line *l);
const LineStation *line_terminus(const Line *l);

/* Parse "hh:mm" or "hh:mm:ss" into seconds after midnight (hh: 1 to 3 digits, up to 999 h). Returns 0 or -1. */
int line_parse_time(const char *s, double *out_s);

/* Format seconds after midnight as hh:mm:ss (hours may pass 24). */
void line_format_time(double s, char *buf, unsigned n);

/* The first scheduled stop at or after station st (the terminus is one). */
int line_next_stop(const Line *l, int st);

/* FNV-1a 64 (fnv.h) of a file's bytes folded into h (h = ED_FNV_OFFSET to start).
 * A missing file folds nothing. */
unsigned long long ed_hash_file(unsigned long long h, const char *path);
/* The hash of a directory's files: from ED_FNV_OFFSET, file i folded in after h ^= i.
 * *fit (when not NULL): 0 when a path did not fit (its cut path was hashed), else 1. */
unsigned long long ed_hash_files(const char *dir, const char *const *files, int n, int *fit);

/* One file of a line or stock directory for ed_hash_parsed: an INI file (cols NULL)
 * or a CSV file read with the columns cols[0..ncols-1]; an optional file may be absent. */
typedef struct EdHashPart {
    const char        *file;
    const char *const *cols;
    int                ncols, optional;
} EdHashPart;

/* The content hash of a directory's files as the loaders parse them (FNV-1a 64 of
 * csv_hash_canonical / ini_hash_canonical, file by file, tagged with a format
 * version): line ends, a BOM, comments, blank lines, blanks, quoting and the order
 * of columns or INI keys do not change it, a changed value does; an absent optional
 * file hashes as one with only its header.  Returns 0 with *h, or -1 with err. */
int ed_hash_parsed(const char *dir, const EdHashPart *parts, int n, unsigned long long *h, EdError *err);

#endif
