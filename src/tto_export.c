/* tto_export.c — TTOBench track and train files of our lines and stock (see tto_export.h). */
#include "tto_export.h"

#include "line_import.h"
#include "jsonutil.h"
#include "outfile.h"
#include "ttobench.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* a number to cJSON, rounded to `step` (positions to 0.1 mm print as 49.6, not 49.599999999999994) */
/* (divided by the step's whole inverse, 10^k: 58600000 / 1e6 is the double nearest 58.6, where
 * 58600000 * 1e-6 is 58.599999999999994; steps are powers of ten) */
static cJSON *num(double v, double step)
{
    if (!(step > 0))
        return cJSON_CreateNumber(v);
    double inv = round(1.0 / step);
    return cJSON_CreateNumber(inv >= 1.0 ? round(v * inv) / inv : round(v / step) * step);
}

static cJSON *pair(double a, double b, double step_b)
{
    cJSON *p = cJSON_CreateArray();
    cJSON_AddItemToArray(p, num(a, 1e-4));
    cJSON_AddItemToArray(p, num(b, step_b));
    return p;
}

static cJSON *units2(const char *k1, const char *u1, const char *k2, const char *u2)
{
    cJSON *u = cJSON_CreateObject();
    cJSON_AddStringToObject(u, k1, u1);
    cJSON_AddStringToObject(u, k2, u2);
    return u;
}

static void sanitize_id(const char *in, char *out, size_t n)
{
    size_t k = 0;
    for (; *in && k + 1 < n; in++)
        out[k++] = ((*in >= 'a' && *in <= 'z') || (*in >= 'A' && *in <= 'Z') || (*in >= '0' && *in <= '9')) ? *in : '_';
    out[k] = '\0';
    if (!k)
        ed_strlcpy(out, "unnamed", n);
}

/* A TTOBench file's metadata.  TTOBench names a file by its id (its validators refuse a file
 * whose name is not `ID.json`): the id is the written file's own name, without .json and with
 * anything but letters, digits and _ made _ (a file named so passes; another's id is its name's
 * nearest id). */
static cJSON *metadata(const char *path, const char *created, const char *note, const char *license)
{
    cJSON *md = cJSON_CreateObject();
    char sid[128], base[ED_ERR_FILE];
    ed_strlcpy(base, ed_dir_base(path, sid, sizeof sid), sizeof base);
    size_t k = strlen(base);
    if (k > 5 && strcmp(base + k - 5, ".json") == 0)
        base[k - 5] = 0;
    sanitize_id(base, sid, sizeof sid);
    cJSON_AddStringToObject(md, "id", sid);
    cJSON_AddStringToObject(md, "library version", "TTOBench v1.2");
    cJSON_AddStringToObject(md, "created by", created);
    cJSON_AddStringToObject(md, "description", note);
    if (license && *license)
        cJSON_AddStringToObject(md, "license", license);
    return md;
}

/* o printed (indented) to path through a temporary file beside it; o deleted. */
static int write_json(cJSON *o, const char *path, EdError *err)
{
    ed_json_shortest(o);
    char *text = cJSON_Print(o);
    cJSON_Delete(o);
    if (!text)
        return ed_fail(err, path, 0, "out of memory");
    OutFile out;
    if (outfile_open(&out, path) < 0) {
        free(text);
        return ed_fail(err, path, 0, "cannot write: %s", outfile_error(&out));
    }
    int bad = fputs(text, out.fp) < 0 || fputc('\n', out.fp) < 0;
    free(text);
    if (bad) {
        outfile_abort(&out);
        return ed_fail(err, path, 0, "cannot write: write error");
    }
    if (outfile_close(&out) < 0)
        return ed_fail(err, path, 0, "cannot write: %s", strerror(errno));
    return 0;
}

/* signed radius: negative for a left-hand curve when the line's headings say so */
static double signed_radius(const Line *l, const LineCurve *c)
{
    if (l->nheadings == 0)
        return c->radius_m;
    double before = line_heading_deg(l, fmax(0, c->from_km - 1e-6)), after = line_heading_deg(l, c->to_km);
    double d = fmod(after - before + 540.0, 360.0) - 180.0;
    return d < 0 ? -c->radius_m : c->radius_m;
}

/* The track an import of l copied beside it (IMPORT_TTO_SOURCE), when it still describes l: it
 * reads, and its curvatures cut as the import cuts them are l's curves row for row (a line whose
 * curves were edited since is exported from its curves).  1 with *t filled (tto_free it), or 0. */
static int source_track(const Line *l, TtoTrack *t)
{
    char path[ED_ERR_FILE];
    EdError e;
    if (ed_path(path, sizeof path, l->dir, IMPORT_TTO_SOURCE) < 0 || !ed_path_exists(path) || tto_read(t, path, &e) < 0)
        return 0;
    ImportOptions io;
    import_defaults(&io); /* the import's cut of a clothoid */
    double L = t->stops_m[t->nstops - 1];
    int n = tto_curve_rows(t, L, io.piece_m, NULL, NULL), same = n == l->ncurves && fabs(L / 1000.0 - l->length_km) < 1e-6;
    LineCurve *rows = same && n ? calloc((size_t)n, sizeof *rows) : NULL;
    if (rows)
        tto_curve_rows(t, L, io.piece_m, rows, NULL);
    for (int i = 0; same && i < n; i++)
        same = rows && fabs(rows[i].from_km - l->curves[i].from_km) < 1e-6 && fabs(rows[i].to_km - l->curves[i].to_km) < 1e-6
               && fabs(rows[i].radius_m - l->curves[i].radius_m) < 1e-6 * rows[i].radius_m;
    free(rows);
    if (!same || t->ncurves == 0)
        tto_free(t);
    return same && t->ncurves > 0;
}

int tto_export_line(const Line *l, const char *path, EdError *err)
{
    char note[1024], created[256];
    ed_sfmt(note, sizeof note,
             "ecodrive line '%s' (%s). Stops are its scheduled stops; not carried by TTOBench: the timetable "
             "(times, dwells), station names, timing points (stop = no), kilometre posts, headings and wind%s%s; "
             "a curve's side comes from the line's headings (right-hand when it has none).",
             l->id, l->name, l->ntunnels ? ", tunnels (no cross section known)" : "",
             l->ncurves ? "" : "");
    ed_sfmt(created, sizeof created, "ecodrive export ttobench --line %s", l->id);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "metadata", metadata(path, created, note, NULL));
    cJSON *alt = cJSON_AddObjectToObject(o, "altitude");
    cJSON_AddStringToObject(alt, "unit", "m");
    cJSON_AddItemToObject(alt, "value", num(l->profile[0].altitude_m, 1e-6));
    cJSON *st = cJSON_AddObjectToObject(o, "stops");
    cJSON_AddStringToObject(st, "unit", "m");
    cJSON *sv = cJSON_AddArrayToObject(st, "values");
    for (int i = 0; i < l->nstations; i++)
        if (i == 0 || i == l->nstations - 1 || l->stations[i].stop)
            cJSON_AddItemToArray(sv, num(l->stations[i].km * 1000.0, 1e-4));
    cJSON *sl = cJSON_AddObjectToObject(o, "speed limits");
    cJSON_AddItemToObject(sl, "units", units2("position", "m", "velocity", "km/h"));
    cJSON *lv = cJSON_AddArrayToObject(sl, "values");
    for (int i = 0; i < l->nlimits; i++)
        if (i == 0 || l->limits[i].limit_kmh != l->limits[i - 1].limit_kmh)
            cJSON_AddItemToArray(lv, pair(l->limits[i].km * 1000.0, l->limits[i].limit_kmh, 0));
    cJSON *gr = cJSON_AddObjectToObject(o, "gradients");
    cJSON_AddItemToObject(gr, "units", units2("position", "m", "slope", "permil"));
    cJSON *gv = cJSON_AddArrayToObject(gr, "values");
    double prev = NAN;
    for (int i = 0; i + 1 < l->nprofile; i++) {
        const LineProfilePt *a = &l->profile[i], *b = &l->profile[i + 1];
        double g = round((b->altitude_m - a->altitude_m) / (b->km - a->km) * 1e9) / 1e9; /* m/km = ‰ */
        if (g != prev)
            cJSON_AddItemToArray(gv, pair(a->km * 1000.0, g, 0));
        prev = g;
    }
    TtoTrack src;
    int from_src = source_track(l, &src);
    if (from_src) { /* the imported track's own sections: their sides, clothoids and count */
        cJSON *cu = cJSON_AddObjectToObject(o, "curvatures");
        cJSON *u = units2("position", "m", "radius at start", "m");
        cJSON_AddStringToObject(u, "radius at end", "m");
        cJSON_AddItemToObject(cu, "units", u);
        cJSON *cv = cJSON_AddArrayToObject(cu, "values");
        for (int i = 0; i < src.ncurves; i++) {
            const TtoCurve *c = &src.curves[i];
            cJSON *s = cJSON_CreateArray();
            cJSON_AddItemToArray(s, cJSON_CreateNumber(c->from_m));
            cJSON_AddItemToArray(s, c->r_start_m ? cJSON_CreateNumber(c->r_start_m) : cJSON_CreateString("infinity"));
            cJSON_AddItemToArray(s, c->r_end_m ? cJSON_CreateNumber(c->r_end_m) : cJSON_CreateString("infinity"));
            cJSON_AddItemToArray(cv, s);
        }
        if (*src.license)
            cJSON_AddStringToObject(cJSON_GetObjectItemCaseSensitive(o, "metadata"), "license", src.license);
        tto_free(&src);
    } else if (l->ncurves) {
        cJSON *cu = cJSON_AddObjectToObject(o, "curvatures");
        cJSON *u = units2("position", "m", "radius at start", "m");
        cJSON_AddStringToObject(u, "radius at end", "m");
        cJSON_AddItemToObject(cu, "units", u);
        cJSON *cv = cJSON_AddArrayToObject(cu, "values");
        double at = 0; /* where the track so far is described to */
        for (int i = 0; i < l->ncurves; i++) {
            const LineCurve *c = &l->curves[i];
            if (c->from_km > at + 1e-9) {
                cJSON *s = cJSON_CreateArray();
                cJSON_AddItemToArray(s, num(at * 1000.0, 1e-4));
                cJSON_AddItemToArray(s, cJSON_CreateString("infinity"));
                cJSON_AddItemToArray(s, cJSON_CreateString("infinity"));
                cJSON_AddItemToArray(cv, s);
            }
            double r = signed_radius(l, c);
            cJSON *s = cJSON_CreateArray();
            cJSON_AddItemToArray(s, num(c->from_km * 1000.0, 1e-4));
            cJSON_AddItemToArray(s, num(r, 1e-6));
            cJSON_AddItemToArray(s, num(r, 1e-6));
            cJSON_AddItemToArray(cv, s);
            at = c->to_km;
        }
        if (at < l->length_km - 1e-9) {
            cJSON *s = cJSON_CreateArray();
            cJSON_AddItemToArray(s, num(at * 1000.0, 1e-4));
            cJSON_AddItemToArray(s, cJSON_CreateString("infinity"));
            cJSON_AddItemToArray(s, cJSON_CreateString("infinity"));
            cJSON_AddItemToArray(cv, s);
        }
    }
    return write_json(o, path, err);
}

static void add_value(cJSON *o, const char *key, const char *unit, double v, double step)
{
    cJSON *x = cJSON_AddObjectToObject(o, key);
    cJSON_AddStringToObject(x, "unit", unit);
    cJSON_AddItemToObject(x, "value", num(v, step));
}

int tto_export_stock(const Stock *s, const char *path, EdError *err)
{
    double fmax_kN = 0, pmax_kW = 0;
    for (int n = 1; n <= STOCK_NOTCHES; n++)
        for (double v = 0; v <= s->max_speed_kmh + 1e-9; v += 0.1) {
            double f = stock_effort_kN(s, n, v);
            fmax_kN = fmax(fmax_kN, f);
            pmax_kW = fmax(pmax_kW, f * v / 3.6); /* kN · m/s */
        }
    char note[1280], created[256], limits[200];
    if (s->max_accel_ms2 > 0 || s->max_decel_ms2 > 0)
        ed_sfmt(limits, sizeof limits, "its comfort limits ([limits] of unit.ini) as 'max acceleration' and 'max "
             "deceleration'%s.", s->max_accel_ms2 > 0 && s->max_decel_ms2 > 0 ? "" : " (the one it has)");
    else
        ed_sfmt(limits, sizeof limits, "no 'max acceleration' or 'max deceleration' (the stock has no comfort limits: "
             "harsh braking below %g m/s2 is an advice, not a limit).", 0.5);
    ed_sfmt(note, sizeof note,
             "ecodrive stock '%s' (%s), %d engines. TTOBench carries the length, mass, rho, maximum traction force and "
             "power (notch 6 at the wheel), brake force, top speed and Davis r0 r1 r2. It cannot carry: the "
             "tractive effort per notch (traction.csv: %d notches x %d speeds), the notch fuel tables per gear "
             "(fuel.csv: rpm and l/h per notch, idle included, shift to gear 2 at %g km/h), brake positions, "
             "CO2 and price per litre, and the stock's default effects. No regenerative braking (hydrodynamic "
             "transmission): TTOBench requires 'max reg braking force' and 'max reg braking power' strictly "
             "positive, so they are the least it takes, 1 N and 1 W (nothing to recover), and the whole "
             "service brake is 'max pn braking force'; no efficiencies, as a diesel's fuel use is not one "
             "efficiency; %s",
             s->id, s->name, s->engines, STOCK_NOTCHES, s->nte, s->gear2_from_kmh, limits);
    ed_sfmt(created, sizeof created, "ecodrive export ttobench --stock %s", s->id);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "metadata", metadata(path, created, note, NULL));
    add_value(o, "length", "m", s->length_m, 1e-6);
    add_value(o, "mass", "kg", s->mass_t * 1000.0, 1e-3);
    add_value(o, "rho", "%", 100.0 * s->rotating_mass_t / s->mass_t, 1e-6);
    add_value(o, "max traction power", "kW", pmax_kW, 1e-3);
    add_value(o, "max reg braking power", "W", 1, 0);
    add_value(o, "max traction force", "kN", fmax_kN, 1e-6);
    add_value(o, "max reg braking force", "N", 1, 0);
    add_value(o, "max pn braking force", "kN", s->brake_max_kN, 1e-6);
    if (s->max_accel_ms2 > 0)
        add_value(o, "max acceleration", "m/s^2", s->max_accel_ms2, 0);
    if (s->max_decel_ms2 > 0)
        add_value(o, "max deceleration", "m/s^2", s->max_decel_ms2, 0);
    add_value(o, "max speed", "km/h", s->max_speed_kmh, 1e-6);
    add_value(o, "rolling resistance r0", "kN", s->a_kN, 0);
    add_value(o, "rolling resistance r1", "kN/(km/h)", s->b_kN_per_kmh, 0);
    add_value(o, "rolling resistance r2", "kN/(km/h)^2", s->c_kN_per_kmh2, 0);
    return write_json(o, path, err);
}

