/* ecodrive import / export — real tracks in (TTOBench JSON), our lines and stock out as TTOBench. */
#include "commands.h"
#include "../jsonutil.h"
#include "../railml.h"
#include "../setup.h"
#include "../tto_export.h"
#include "../tto_import.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char import_help[] =
    "usage: ecodrive import ttobench TRACK.json --out DIR [options]\n"
    "       ecodrive import railml FILE.xml --out DIR [options]\n"
    "       ecodrive import ttobench-train TRAIN.json --stock S --out DIR\n"
    "\n"
    "Makes a line directory (docs/formats.md: line.ini, profile.csv, speed.csv, stations.csv,\n"
    "curves.csv, tunnels.csv where the track has them, and a README.md saying what came\n"
    "from the file and what was added) of a TTOBench track file.  TTOBench tracks have no\n"
    "timetable: each section's running time is the flatout driver's with --stock plus\n"
    "--margin %, rounded up to 15 s, as the shipped lines.  A bad file is reported as\n"
    "FILE: path.to.field: message, exit 1, nothing written.  DIR must be new, empty, or\n"
    "an earlier import (then it is replaced whole); any other DIR is refused (exit 1).\n"
    "railml: railML 3.x infrastructure, a subset (docs/lines.md): one netElement,\n"
    "gradientCurves, speedSections, horizontalCurves (arcs), operationalPoints as stations;\n"
    "railML 2.x (2.4) the same on one track: gradientChanges, speedChanges, radiusChanges,\n"
    "ocps placed by crossSections; anything outside it is FILE:LINE: message, exit 1,\n"
    "nothing written.\n"
    "\n"
    "  --out DIR             the line directory to write (required)\n"
    "  --margin PCT          recovery margin per section, % (7)\n"
    "  --depart HH:MM[:SS]   the origin's departure (08:00:00)\n"
    "  --dwell S             dwell at every intermediate stop, s (30; at least 30)\n"
    "  --json                the figures as one JSON object on stdout\n"
    "  --journey J.json      ttobench: the timetable from a TTOBench journey of the track (timing\n"
    "                        windows: a stop's latest arrival, its earliest departure)\n"
    "ttobench-train TRAIN.json --stock S --out DIR: a copy of the stock S with the TTOBench\n"
    "train's length and its comfort limits (max acceleration, max deceleration) in its\n"
    "unit.ini ([unit] length_m, [limits]): the engine keeps the train's acceleration and\n"
    "deceleration within them; DIR must be new or empty.\n"
    "The stock and the model options size the timetable:\n";

static const char export_help[] =
    "usage: ecodrive export ttobench (--line L | --stock S) --out F.json\n"
    "\n"
    "Writes a TTOBench file: with --line, a track (stops = the scheduled stops, speed\n"
    "limits, gradients from the profile, curvatures); with --stock, a train (mass, rho,\n"
    "maximum traction force and power, brake force, top speed, Davis r0 r1 r2).  What the\n"
    "format cannot carry (the timetable, station names; the notch and fuel tables) is said\n"
    "in the file's metadata.description.\n"
    "\n"
    "  --out F.json          the file to write (required; written whole or not at all)\n"
    "One of:\n";

typedef struct ImportArgs {
    ImportOptions io;
    const char      *out;
    int              json;
} ImportArgs;

static int num_arg(const char *opt, const char *arg, double lo, double hi, double *out)
{
    char *end;
    double v = strtod(arg, &end);
    if (!*arg || *end || !(v >= lo && v <= hi)) {
        fprintf(stderr, "ecodrive import: --%s %s: expected a number in %g … %g\n", opt, arg, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

static int opt_margin(void *ctx, const char *arg) { return num_arg("margin", arg, 0, 100, &((ImportArgs *)ctx)->io.margin_pct); }
static int opt_dwell(void *ctx, const char *arg) { return num_arg("dwell", arg, 30, 3600, &((ImportArgs *)ctx)->io.dwell_s); }

static int opt_depart(void *ctx, const char *arg)
{
    if (line_parse_time(arg, &((ImportArgs *)ctx)->io.depart_s) < 0 || ((ImportArgs *)ctx)->io.depart_s >= 86400) {
        fprintf(stderr, "ecodrive import: --depart %s: expected a time of day hh:mm or hh:mm:ss\n", arg);
        return -1;
    }
    return 0;
}

static const SetupOpt import_opts[] = {
    {"out", 1, offsetof(ImportArgs, out), NULL},
    {"margin", 1, 0, opt_margin},
    {"depart", 1, 0, opt_depart},
    {"dwell", 1, 0, opt_dwell},
    {"json", 0, offsetof(ImportArgs, json), NULL},
    {"journey", 1, offsetof(ImportArgs, io.journey), NULL},
};

/* the common options each reads: import sizes the timetable with the stock and the model options
 * (it has no line to take); export writes a line or a stock */
static const char *const import_common[] = {"stock", "dx", "nx", "effect", "no-effect", NULL};
static const char *const export_common[] = {"line", "stock", NULL};

/* argv[1] is the format: "ttobench", or --help for the command's help; rs set to the defaults. */
static EdStatus format_arg(const char *cmd, const char *help, int argc, char **argv, RunSetup *rs)
{
    setup_defaults(rs);
    if (argc < 2) {
        fprintf(stderr, "ecodrive %s: missing the format (ttobench; see --help)\n", cmd);
        return ED_BAD_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        char help2[2048];
        setup_print_help(stdout, cmd, help,
                         setup_help_of(strcmp(cmd, "import") == 0 ? import_common : export_common, help2, sizeof help2));
        return ED_DONE;
    }
    int railml = strcmp(cmd, "import") == 0 && (strcmp(argv[1], "railml") == 0 || strcmp(argv[1], "ttobench-train") == 0);
    if (strcmp(argv[1], "ttobench") != 0 && !railml) {
        fprintf(stderr, "ecodrive %s: unknown format '%s' (known: ttobench%s)\n", cmd, argv[1],
                strcmp(cmd, "import") == 0 ? ", railml, ttobench-train" : "");
        return ED_BAD_USAGE;
    }
    return ED_GO_ON;
}

/* import --json: the report's figures, in the order written */
#define RF(key, kind, m) ED_JSON_FIELD(ImportReport, key, kind, m)
static const EdJsonField report_fields[] = {
    RF("length_km", ED_JSON_NUM, length_km),         RF("altitude_min_m", ED_JSON_NUM, alt_min_m),
    RF("altitude_max_m", ED_JSON_NUM, alt_max_m),    RF("limit_min_kmh", ED_JSON_NUM, limit_min_kmh),
    RF("limit_max_kmh", ED_JSON_NUM, limit_max_kmh), RF("stops", ED_JSON_INT, nstops),
    RF("speed_limits", ED_JSON_INT, nlimits),        RF("gradient_sections", ED_JSON_INT, ngradients),
    RF("curvature_sections", ED_JSON_INT, ncurve_sections), RF("clothoids", ED_JSON_INT, nclothoids),
    RF("curve_rows", ED_JSON_INT, ncurve_rows),      RF("tunnels", ED_JSON_INT, ntunnels),
    RF("fastest_s", ED_JSON_NUM, fastest_s),         RF("flatout_time_s", ED_JSON_NUM, flatout_time_s),
    RF("flatout_fuel_l", ED_JSON_NUM, flatout_fuel_l), RF("scheduled_s", ED_JSON_NUM, scheduled_s),
};
#undef RF

/* import ttobench-train TRAIN.json --stock S --out DIR */
static EdStatus import_train(RunSetup *rs, const ImportArgs *a, const char *path)
{
    struct stat sb;
    if (stat(a->out, &sb) == 0) {
        DIR *d = S_ISDIR(sb.st_mode) ? opendir(a->out) : NULL;
        struct dirent *de;
        int empty = d != NULL;
        while (d && (de = readdir(d)))
            empty &= !strcmp(de->d_name, ".") || !strcmp(de->d_name, "..");
        if (d)
            closedir(d);
        if (!empty) {
            fprintf(stderr, "ecodrive import ttobench-train: --out %s exists and is not an empty directory: give a new "
                            "one (nothing is written over)\n", a->out);
            return ED_BAD_USAGE;
        }
    }
    EdError err;
    TtoTrain t;
    EdStatus rc;
    if (tto_read_train(&t, path, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    if ((rc = setup_load_stock(rs)) != ED_GO_ON)
        return rc;
    StockUnitEdit ed = {t.has_length ? t.length_m : 0, t.max_accel_ms2, t.max_decel_ms2};
    char by[256];
    snprintf(by, sizeof by, "the comfort limits of the TTOBench train %.100s (ecodrive import ttobench-train)", t.id);
    if (stock_write_unit(&rs->stock, a->out, &ed, by, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    char acc[32] = "none", dec[32] = "none";
    if (t.max_accel_ms2 > 0)
        snprintf(acc, sizeof acc, "%g m/s2", t.max_accel_ms2);
    if (t.max_decel_ms2 > 0)
        snprintf(dec, sizeof dec, "%g m/s2", t.max_decel_ms2);
    printf("imported the TTOBench train %s onto stock %s as %s: length %g m%s, max acceleration %s, max deceleration %s\n",
           t.id, rs->stock.id, a->out, t.has_length ? t.length_m : rs->stock.length_m,
           t.has_length ? "" : " (the stock's: none in the file)", acc, dec);
    return ED_DONE;
}

EdStatus cmd_import(int argc, char **argv)
{
    RunSetup rs;
    EdStatus rc = format_arg("import", import_help, argc, argv, &rs);
    if (rc != ED_GO_ON)
        return rc;
    ImportArgs a = {.out = NULL, .json = 0};
    import_defaults(&a.io);
    const char *track = NULL;
    int railml = strcmp(argv[1], "railml") == 0, train = strcmp(argv[1], "ttobench-train") == 0;
    const char *cmdname = railml ? "import railml" : train ? "import ttobench-train" : "import ttobench";
    rc = setup_parse_some(&rs, cmdname, import_help, argc - 1, argv + 1, import_opts, SETUP_NOPTS(import_opts),
                     &a, &track, import_common);
    if (rc != ED_GO_ON)
        return rc;
    if (!a.out) {
        fprintf(stderr, "ecodrive %s: --out DIR is required (see --help)\n", cmdname);
        return ED_BAD_USAGE;
    }
    if ((railml || train) && a.io.journey) {
        fprintf(stderr, "ecodrive import railml: --journey is a TTOBench journey, for import ttobench\n");
        return ED_BAD_USAGE;
    }
    if (strcmp(argv[1], "ttobench-train") == 0)
        return import_train(&rs, &a, track);
    if ((rc = setup_load_stock(&rs)) != ED_GO_ON)
        return rc;
    EdError err;
    ImportReport r;
    if (import_file(railml ? &rml_importer : &tto_importer, track, a.out, &rs.stock, &rs.opt, &a.io, &r, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    if (a.json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "format", railml ? "railml" : "ttobench");
        cJSON_AddStringToObject(o, "id", r.id);
        cJSON_AddStringToObject(o, "out", a.out);
        cJSON_AddBoolToObject(o, "replaced", r.replaced);
        ed_json_put_fields(o, &r, report_fields, ED_JSON_NFIELDS(report_fields), 0, 0);
        ed_json_print(o);
    } else if (railml) {
        printf("imported %s to %s%s: %.3f km, %d stations, altitude %.1f … %.1f m, %d limits %g … %g km/h, "
               "%d gradient curves, %d arcs\n",
               r.id, a.out, r.replaced ? " (an earlier import replaced)" : "", r.length_km, r.nstops, r.alt_min_m,
               r.alt_max_m, r.nlimits, r.limit_min_kmh, r.limit_max_kmh, r.ngradients, r.ncurve_rows);
    } else {
        printf("imported %s to %s%s: %.3f km, %d stops, altitude %.1f … %.1f m, %d limits %g … %g km/h, "
               "%d curvature sections (%d clothoids) as %d curves, %d tunnels\n",
               r.id, a.out, r.replaced ? " (an earlier import replaced)" : "", r.length_km, r.nstops, r.alt_min_m,
               r.alt_max_m, r.nlimits, r.limit_min_kmh, r.limit_max_kmh, r.ncurve_sections, r.nclothoids,
               r.ncurve_rows, r.ntunnels);
    }
    if (!a.json && a.io.journey)
        printf("timetable      %.0f s origin to terminus: the journey %s's timing windows; flatout on it %.0f s, %.1f l\n",
               r.scheduled_s, a.io.journey, r.flatout_time_s, r.flatout_fuel_l);
    else if (!a.json)
        printf("timetable      %.0f s origin to terminus: the flatout driver of %s (%.0f s with the shortest dwells) "
               "+%g %% per section, rounded up to 15 s; flatout on it %.0f s, %.1f l\n",
               r.scheduled_s, rs.stock.id, r.fastest_s, a.io.margin_pct, r.flatout_time_s, r.flatout_fuel_l);
    return ED_DONE;
}

typedef struct ExportArgs { const char *out; } ExportArgs;

static const SetupOpt export_opts[] = {
    {"out", 1, offsetof(ExportArgs, out), NULL},
};

EdStatus cmd_export(int argc, char **argv)
{
    RunSetup rs;
    EdStatus rc = format_arg("export", export_help, argc, argv, &rs);
    if (rc != ED_GO_ON)
        return rc;
    rs.line_arg = rs.stock_arg = NULL; /* which of the two was given */
    ExportArgs a = {NULL};
    rc = setup_parse_some(&rs, "export ttobench", export_help, argc - 1, argv + 1, export_opts, SETUP_NOPTS(export_opts),
                     &a, NULL, export_common);
    if (rc != ED_GO_ON)
        return rc;
    if (!a.out || (!rs.line_arg) == (!rs.stock_arg)) {
        fprintf(stderr, "ecodrive export ttobench: give --out F.json and one of --line L or --stock S (see --help)\n");
        return ED_BAD_USAGE;
    }
    EdError err;
    char buf[ED_ERR_FILE];
    const char *kind = rs.line_arg ? "lines" : "stock", *arg = rs.line_arg ? rs.line_arg : rs.stock_arg;
    const char *dir = setup_resolve(arg, kind, buf, sizeof buf);
    if (!setup_is_data_dir(dir, kind)) {
        char why[ED_ERR_MSG];
        fprintf(stderr, "ecodrive: %s\n", setup_not_found(arg, kind, why, sizeof why));
        return ED_BAD_USAGE;
    }
    int r;
    if (rs.line_arg) {
        Line l;
        if (line_load(&l, dir, &err) < 0) {
            setup_print_error(&err);
            return ED_FAILED;
        }
        r = tto_export_line(&l, a.out, &err);
        line_free(&l);
    } else {
        if (stock_load(&rs.stock, dir, &err) < 0) {
            setup_print_error(&err);
            return ED_FAILED;
        }
        r = tto_export_stock(&rs.stock, a.out, &err);
    }
    if (r < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    printf("%s %s written to %s (TTOBench %s; what the format cannot carry: its metadata.description)\n",
           rs.line_arg ? "line" : "stock", arg, a.out, rs.line_arg ? "track" : "train");
    return ED_DONE;
}
