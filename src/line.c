#include "line.h"

#include "csv.h"
#include "fnv.h"
#include "inifile.h"
#include "textcol.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LINE_MAX_KM   10000.0
#define LINE_MAX_GRADIENT_PERMILLE 100.0
#define KM_EPS 1e-9
/* a stop within the sim's stop tolerance (150 m, SimOptions) of its neighbour could not be
 * told apart from it: refused at load time */
#define LINE_MIN_STATION_GAP_KM 0.15

/* Append one element to an array of n elements (capacity: 16, then doubling at each
 * power of two, so no separate capacity is kept). Returns the new slot or NULL. */
static void *grow(void **arr, int *n, size_t size)
{
    int k = *n;
    if (k == 0 || (k >= 16 && (k & (k - 1)) == 0)) {
        void *p = realloc(*arr, (size_t)(k < 16 ? 16 : 2 * k) * size);
        if (!p)
            return NULL;
        *arr = p;
    }
    return (char *)*arr + (size_t)(*n)++ * size;
}

#define PUSH(arr, n) grow((void **)&(arr), &(n), sizeof *(arr))

int line_parse_time(const char *s, double *out_s)
{
    /* digits only: the hour 1 to 3 of them (8:05 is 08:05; up to 999 h, a 10 000 km line's running time
     * and more, issue 28), minutes and seconds exactly 2 (8:0 is refused) */
    int f[3] = {0, 0, 0}, nf = 0;
    const char *p = s;
    for (;;) {
        int nd = 0;
        while (*p >= '0' && *p <= '9' && nd < 4) {
            f[nf] = f[nf] * 10 + (*p++ - '0');
            nd++;
        }
        if (nd == 0 || (nf == 0 ? nd > 3 : nd != 2))
            return -1;
        nf++;
        if (*p != ':' || nf == 3)
            break;
        p++;
    }
    int h = f[0], m = f[1], sec = f[2];
    if (*p != '\0' || nf < 2 || h > 999 || m > 59 || sec > 59)
        return -1;
    *out_s = h * 3600.0 + m * 60.0 + sec;
    return 0;
}

void line_format_time(double s, char *buf, unsigned n)
{
    long t = (long)floor(s + 0.5);
    if (t < 0)
        t = 0;
    snprintf(buf, n, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
}

unsigned long long ed_hash_file(unsigned long long h, const char *path)
{
    FILE *f = ed_open_regular(path, NULL); /* not a regular file: the loader refuses it */
    if (!f)
        return h;
    unsigned char buf[8192];
    size_t k;
    while ((k = fread(buf, 1, sizeof buf, f)) > 0)
        h = ed_fnv1a(h, buf, k);
    fclose(f);
    return h;
}

unsigned long long ed_hash_files(const char *dir, const char *const *files, int n, int *fit)
{
    char path[ED_ERR_FILE];
    unsigned long long h = ED_FNV_OFFSET;
    if (fit)
        *fit = 1;
    for (int i = 0; i < n; i++) {
        if (ed_path(path, sizeof path, dir, files[i]) < 0 && fit)
            *fit = 0;
        h = ed_hash_file(h ^ (unsigned)i, path);
    }
    return h;
}

int ed_hash_parsed(const char *dir, const EdHashPart *parts, int n, unsigned long long *h, EdError *err)
{
    static const char tag[] = "ecodrive parsed content 1\x1e";
    char path[ED_ERR_FILE];
    unsigned long long x = ed_fnv1a(ED_FNV_OFFSET, tag, sizeof tag - 1);
    for (int i = 0; i < n; i++) {
        const EdHashPart *p = &parts[i];
        if (ed_path(path, sizeof path, dir, p->file) < 0)
            return ed_fail(err, dir, 0, "path too long");
        x = ed_fnv1a(ed_fnv1a(x, p->file, strlen(p->file)), "\x1d", 1);
        if (p->optional && !ed_path_exists(path)) { /* absent: as a file with only its header */
            for (int k = 0; k < p->ncols; k++) { /* csv_hash_canonical's header: T<name>, US */
                x = ed_fnv1a(ed_fnv1a(x, "T", 1), p->cols[k], strlen(p->cols[k]));
                x = ed_fnv1a(x, "\x1f", 1);
            }
            x = ed_fnv1a(x, "\x1e", 1);
            continue;
        }
        if ((p->cols ? csv_hash_canonical(path, p->cols, p->ncols, &x, err) : ini_hash_canonical(path, &x, err)) < 0)
            return -1;
    }
    *h = x;
    return 0;
}

static int km_in_line(const Line *l, CsvReader *r, double km, EdError *err)
{
    if (km < -KM_EPS || km > l->length_km + 1e-6)
        return ed_fail(err, csv_path(r), csv_line(r), "km %g is outside the line (0 … %g km)", km,
                       l->length_km);
    return 0;
}

/* A row parser: validate the current row against what is loaded so far and append it. */
typedef int (*RowFn)(Line *l, CsvReader *r, const int *idx, EdError *err);
/* End-of-file checks, with the last line read. */
typedef int (*DoneFn)(Line *l, const char *path, int last_line, EdError *err);

/* Read every row of path with the columns cols, through row() and then done(). */
static int load_csv(Line *l, const char *path, const char *const *cols, int ncols, RowFn row, DoneFn done,
                    EdError *err)
{
    CsvReader *r = csv_open(path, err);
    if (!r)
        return -1;
    int idx[8], rc, n = 0;
    if (csv_require(r, cols, idx, ncols, err) < 0)
        goto fail;
    while ((rc = csv_next(r, err)) == 1) {
        if (n++ >= LINE_MAX_ROWS) {
            ed_fail(err, path, csv_line(r), "more than %d rows", LINE_MAX_ROWS);
            goto fail;
        }
        if (row(l, r, idx, err) < 0)
            goto fail;
    }
    if (rc < 0 || (done && done(l, path, csv_line(r), err) < 0))
        goto fail;
    csv_close(r);
    return 0;
fail:
    csv_close(r);
    return -1;
}

#define OOM(r) ed_fail(err, csv_path(r), csv_line(r), "out of memory")

/* Append v (a row read from r) to arr of n elements: 0, or -1 with err (out of memory). */
static int append(void **arr, int *n, const void *v, size_t size, CsvReader *r, EdError *err)
{
    void *p = grow(arr, n, size);
    if (!p)
        return OOM(r);
    memcpy(p, v, size);
    return 0;
}
#define APPEND(arr, n, v) append((void **)&(arr), &(n), &(v), sizeof *(arr), r, err)

static int profile_row(Line *l, CsvReader *r, const int *idx, EdError *err)
{
    double km, alt;
    if (csv_number(r, idx[0], &km, err) < 0 || csv_number(r, idx[1], &alt, err) < 0
        || km_in_line(l, r, km, err) < 0)
        return -1;
    if (alt < -500 || alt > 9000)
        return ed_fail(err, csv_path(r), csv_line(r), "altitude %g m is not plausible (-500 … 9000 m)", alt);
    if (l->nprofile == 0 && fabs(km) > KM_EPS)
        return ed_fail(err, csv_path(r), csv_line(r), "the first profile point must be at km 0, not %g", km);
    if (l->nprofile > 0) {
        const LineProfilePt *p = &l->profile[l->nprofile - 1];
        if (km <= p->km)
            return ed_fail(err, csv_path(r), csv_line(r), "km %g is not after the previous row's km %g", km, p->km);
        double g = (alt - p->altitude_m) / (km - p->km); /* m/km = permille */
        if (fabs(g) > LINE_MAX_GRADIENT_PERMILLE)
            return ed_fail(err, csv_path(r), csv_line(r), "gradient %.1f ‰ from km %g to %g is steeper than %g ‰",
                           g, p->km, km, LINE_MAX_GRADIENT_PERMILLE);
    }
    LineProfilePt row = {km, alt};
    return APPEND(l->profile, l->nprofile, row);
}

static int profile_done(Line *l, const char *path, int last, EdError *err)
{
    if (l->nprofile == 0)
        return ed_fail(err, path, last, "no data rows: the profile needs points from km 0 to length_km %g",
                       l->length_km);
    if (l->nprofile < 2 || fabs(l->profile[l->nprofile - 1].km - l->length_km) > 1e-6)
        return ed_fail(err, path, last, "the profile must run from km 0 to length_km %g (last km is %g)",
                       l->length_km, l->nprofile ? l->profile[l->nprofile - 1].km : 0.0);
    return 0;
}

static int limit_row(Line *l, CsvReader *r, const int *idx, EdError *err)
{
    double km, v;
    if (csv_number(r, idx[0], &km, err) < 0 || csv_number(r, idx[1], &v, err) < 0 || km_in_line(l, r, km, err) < 0)
        return -1;
    if (v <= 0 || v > 500)
        return ed_fail(err, csv_path(r), csv_line(r), "limit %g km/h must be above 0 and at most 500 km/h", v);
    if (l->nlimits == 0 && fabs(km) > KM_EPS)
        return ed_fail(err, csv_path(r), csv_line(r), "the first limit must be at km 0, not %g", km);
    if (l->nlimits > 0 && km <= l->limits[l->nlimits - 1].km)
        return ed_fail(err, csv_path(r), csv_line(r), "km %g is not after the previous row's km %g", km,
                       l->limits[l->nlimits - 1].km);
    LineLimit row = {km, v};
    return APPEND(l->limits, l->nlimits, row);
}

static int limits_done(Line *l, const char *path, int last, EdError *err)
{
    if (l->nlimits == 0)
        return ed_fail(err, path, last, "no speed limits: at least a row at km 0 is needed");
    return 0;
}

static int parse_opt_time(CsvReader *r, int idx, const char *what, int *has, double *out, EdError *err)
{
    const char *s = csv_field(r, idx);
    *has = 0;
    if (*s == '\0')
        return 0;
    if (line_parse_time(s, out) < 0)
        return ed_fail(err, csv_path(r), csv_line(r), "%s time '%.20s' is not hh:mm or hh:mm:ss (two-digit minutes and seconds)",
                       what, s);
    *has = 1;
    return 0;
}

/* The time a station's row is due at: its arrival, else its departure. */
static double station_time(const LineStation *s) { return s->has_arrive ? s->arrive_s : s->depart_s; }

static int station_row(Line *l, CsvReader *r, const int *idx, EdError *err)
{
    const char *path = csv_path(r);
    int line = csv_line(r);
    LineStation s;
    memset(&s, 0, sizeof s);
    if (csv_number(r, idx[0], &s.km, err) < 0 || km_in_line(l, r, s.km, err) < 0)
        return -1;
    const char *name = csv_field(r, idx[1]);
    if (!*name || strlen(name) >= sizeof s.name)
        return ed_fail(err, path, line, "station name must be 1 … %zu characters", sizeof s.name - 1);
    char why[96];
    if (ed_text_check(name, why, sizeof why) < 0)
        return ed_fail(err, path, line, "station name: %s", why);
    ed_strlcpy(s.name, name, sizeof s.name);
    const char *stop = csv_field(r, idx[4]);
    if (strcmp(stop, "yes") == 0)
        s.stop = 1;
    else if (strcmp(stop, "no") != 0)
        return ed_fail(err, path, line, "stop must be 'yes' or 'no', not '%.20s'", stop);
    if (parse_opt_time(r, idx[2], "arrive", &s.has_arrive, &s.arrive_s, err) < 0
        || parse_opt_time(r, idx[3], "depart", &s.has_depart, &s.depart_s, err) < 0)
        return -1;
    /* times run on across midnight: a time far before the last one is the next day */
    const LineStation *prev = l->nstations ? &l->stations[l->nstations - 1] : NULL;
    double last_t = prev ? (prev->has_depart ? prev->depart_s : prev->arrive_s) : -1;
    if (s.has_arrive && last_t >= 0 && s.arrive_s < last_t - 12 * 3600)
        s.arrive_s += 86400;
    if (s.has_depart && last_t >= 0 && s.depart_s < last_t - 12 * 3600)
        s.depart_s += 86400;
    if (!prev) {
        if (fabs(s.km) > KM_EPS)
            return ed_fail(err, path, line, "the first station (origin) must be at km 0, not %g", s.km);
        if (s.has_arrive || !s.has_depart)
            return ed_fail(err, path, line, "the origin has a departure time and no arrival");
        if (!s.stop)
            return ed_fail(err, path, line, "the origin must be a stop (stop = yes): the train starts there");
    } else {
        if (s.km <= prev->km)
            return ed_fail(err, path, line, "km %g is not after the previous station's km %g", s.km, prev->km);
        if ((s.stop || prev->stop) && s.km - prev->km < LINE_MIN_STATION_GAP_KM - KM_EPS)
            return ed_fail(err, path, line,
                           "station at km %g is %.0f m after the one at km %g: a stop and its neighbours must be "
                           "at least %.0f m apart (the stop tolerance)",
                           s.km, (s.km - prev->km) * 1000.0, prev->km, LINE_MIN_STATION_GAP_KM * 1000.0);
        if (!s.stop && (s.has_arrive || !s.has_depart))
            return ed_fail(err, path, line,
                           "a timing point (stop = no) has a passing time in 'depart' and no 'arrive'");
        if (s.stop && !s.has_arrive)
            return ed_fail(err, path, line, fabs(s.km - l->length_km) > 1e-6 ? "a stop needs an arrival time"
                                                                             : "the terminus needs an arrival time");
    }
    if (last_t >= 0 && station_time(&s) < last_t)
        return ed_fail(err, path, line, "time goes backwards: %s is before the previous station's time",
                       csv_field(r, s.has_arrive ? idx[2] : idx[3]));
    if (s.has_arrive && s.has_depart && s.depart_s < s.arrive_s)
        return ed_fail(err, path, line, "departure is before arrival");
    return APPEND(l->stations, l->nstations, s);
}

static int stations_done(Line *l, const char *path, int last, EdError *err)
{
    if (l->nstations < 2)
        return ed_fail(err, path, last, "a timetable needs at least an origin and a terminus");
    const LineStation *t = &l->stations[l->nstations - 1];
    if (fabs(t->km - l->length_km) > 1e-6 || !t->stop || t->has_depart || !t->has_arrive)
        return ed_fail(err, path, last,
                       "the last station must be the terminus: at length_km %g, stop = yes, an arrival and no departure",
                       l->length_km);
    return 0;
}

/* from_km,to_km of a curve or tunnel: inside the line, in order, not overlapping the one before */
static int span(Line *l, CsvReader *r, const int *idx, const char *what, double prev_to, int first, double *from,
                double *to, EdError *err)
{
    if (csv_number(r, idx[0], from, err) < 0 || csv_number(r, idx[1], to, err) < 0
        || km_in_line(l, r, *from, err) < 0 || km_in_line(l, r, *to, err) < 0)
        return -1;
    if (*to <= *from)
        return ed_fail(err, csv_path(r), csv_line(r), "%s ends (km %g) before it starts (km %g)", what, *to, *from);
    if (!first && *from < prev_to - KM_EPS)
        return ed_fail(err, csv_path(r), csv_line(r), "%s from km %g overlaps the previous %s (to km %g); sort them",
                       what, *from, what, prev_to);
    return 0;
}

static int curve_row(Line *l, CsvReader *r, const int *idx, EdError *err)
{
    LineCurve c;
    if (span(l, r, idx, "curve", l->ncurves ? l->curves[l->ncurves - 1].to_km : 0, l->ncurves == 0, &c.from_km,
             &c.to_km, err) < 0
        || csv_number(r, idx[2], &c.radius_m, err) < 0)
        return -1;
    if (c.radius_m <= 0)
        return ed_fail(err, csv_path(r), csv_line(r), "radius %g m must be positive", c.radius_m);
    if (c.radius_m < 50)
        return ed_fail(err, csv_path(r), csv_line(r), "radius %g m is below 50 m, not a running line", c.radius_m);
    return APPEND(l->curves, l->ncurves, c);
}

static int tunnel_row(Line *l, CsvReader *r, const int *idx, EdError *err)
{
    LineTunnel t;
    memset(&t, 0, sizeof t);
    if (span(l, r, idx, "tunnel", l->ntunnels ? l->tunnels[l->ntunnels - 1].to_km : 0, l->ntunnels == 0,
             &t.from_km, &t.to_km, err) < 0)
        return -1;
    char why[96];
    if (ed_text_check(csv_field(r, idx[2]), why, sizeof why) < 0)
        return ed_fail(err, csv_path(r), csv_line(r), "tunnel name: %s", why);
    ed_strlcpy(t.name, csv_field(r, idx[2]), sizeof t.name);
    return APPEND(l->tunnels, l->ntunnels, t);
}

static int heading_row(Line *l, CsvReader *r, const int *idx, EdError *err)
{
    LineHeading h;
    if (csv_number(r, idx[0], &h.km, err) < 0 || csv_number(r, idx[1], &h.heading_deg, err) < 0
        || km_in_line(l, r, h.km, err) < 0)
        return -1;
    if (h.heading_deg < 0 || h.heading_deg > 360)
        return ed_fail(err, csv_path(r), csv_line(r), "heading %g° is outside 0 … 360°", h.heading_deg);
    if (l->nheadings == 0 && fabs(h.km) > KM_EPS)
        return ed_fail(err, csv_path(r), csv_line(r), "the first heading must be at km 0, not %g", h.km);
    if (l->nheadings > 0 && h.km <= l->headings[l->nheadings - 1].km)
        return ed_fail(err, csv_path(r), csv_line(r), "km %g is not after the previous row's km %g", h.km,
                       l->headings[l->nheadings - 1].km);
    return APPEND(l->headings, l->nheadings, h);
}

/* path = dir/file (for a test of existence; a path too long simply does not exist) */
static const char *path_of(char *path, const char *dir, const char *file)
{
    if (ed_path(path, ED_ERR_FILE, dir, file) < 0)
        path[0] = 0;
    return path;
}

static int pkpost_row(Line *l, CsvReader *r, const int *idx, EdError *err)
{
    LinePkPost b;
    double dir;
    if (csv_number(r, idx[0], &b.km, err) < 0 || csv_number(r, idx[1], &b.pk, err) < 0
        || csv_number(r, idx[2], &dir, err) < 0 || km_in_line(l, r, b.km, err) < 0)
        return -1;
    if (dir != 1 && dir != -1)
        return ed_fail(err, csv_path(r), csv_line(r), "pk_direction must be 1 or -1, not %g", dir);
    if (fabs(b.pk) > 100000)
        return ed_fail(err, csv_path(r), csv_line(r), "pk %g is outside -100000 … 100000", b.pk);
    if (l->npkposts > 0 && b.km <= l->pkposts[l->npkposts - 1].km)
        return ed_fail(err, csv_path(r), csv_line(r), "km %g is not after the previous row's km %g", b.km,
                       l->pkposts[l->npkposts - 1].km);
    b.direction = (int)dir;
    return APPEND(l->pkposts, l->npkposts, b);
}

int line_load(Line *l, const char *dir, EdError *err)
{
    memset(l, 0, sizeof *l);
    char path[ED_ERR_FILE];
    ed_strlcpy(l->dir, dir, sizeof l->dir);
    if (ed_dir_id(dir, l->id, sizeof l->id, "line", err) < 0)
        return -1;
    double pkdir = 0;
    IniKey keys[] = {
        {"line", "name", INI_STR, l->name, sizeof l->name, 1, 1, 0, 0},
        {"line", "length_km", INI_NUM, &l->length_km, 0, 1, 0.001, LINE_MAX_KM, 0},
        {"line", "pk_origin", INI_NUM, &l->pk_origin, 0, 1, -100000, 100000, 0},
        {"line", "pk_direction", INI_NUM, &pkdir, 0, 1, -1, 1, 0},
        {"weather", "wind_kmh", INI_NUM, &l->wind_kmh, 0, 0, 0, 200, 0},
        {"weather", "wind_from_deg", INI_NUM, &l->wind_from_deg, 0, 0, 0, 360, 0},
    };
    if (ed_path(path, sizeof path, dir, "line.ini") < 0) {
        ed_fail(err, dir, 0, "path too long");
        goto fail;
    }
    if (ini_load(path, keys, 6, NULL, NULL, NULL, err) < 0)
        goto fail;
    if (pkdir != 1 && pkdir != -1) {
        ed_fail(err, path, ini_key_line(keys, 6, "line", "pk_direction"), "[line] pk_direction must be 1 or -1, not %g",
                pkdir);
        goto fail;
    }
    l->pk_direction = (int)pkdir;
    l->has_weather = keys[4].seen || keys[5].seen;
    static const char *const files[] = {"line.ini", "profile.csv", "speed.csv", "stations.csv",
                                        "curves.csv", "tunnels.csv", "heading.csv"};
    int fit;
    l->legacy_hash = ed_hash_files(dir, files, 7, &fit);
    if (!fit)
        goto fail;
    static const char *const c_profile[] = {"km", "altitude_m"}, *const c_speed[] = {"km", "limit_kmh"},
                             *const c_stations[] = {"km", "name", "arrive", "depart", "stop"},
                             *const c_curves[] = {"from_km", "to_km", "radius_m"},
                             *const c_tunnels[] = {"from_km", "to_km", "name"}, *const c_heading[] = {"km", "heading_deg"},
                             *const c_pkposts[] = {"km", "pk", "pk_direction"};
    static const struct {
        const char *file;
        const char *const *cols;
        int ncols, optional;
        RowFn row;
        DoneFn done;
    } parts[] = {
        {"profile.csv", c_profile, 2, 0, profile_row, profile_done},
        {"speed.csv", c_speed, 2, 0, limit_row, limits_done},
        {"stations.csv", c_stations, 5, 0, station_row, stations_done},
        {"curves.csv", c_curves, 3, 1, curve_row, NULL},
        {"tunnels.csv", c_tunnels, 3, 1, tunnel_row, NULL},
        {"heading.csv", c_heading, 2, 1, heading_row, NULL},
        {"kmposts.csv", c_pkposts, 3, 1, pkpost_row, NULL},
    };
    for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++) {
        ed_path(path, sizeof path, dir, parts[i].file);
        if (parts[i].optional && !ed_path_exists(path)) /* there but unreadable: an error */
            continue;
        if (load_csv(l, path, parts[i].cols, parts[i].ncols, parts[i].row, parts[i].done, err) < 0)
            goto fail;
    }
    EdHashPart hp[1 + sizeof parts / sizeof parts[0]] = {{"line.ini", NULL, 0, 0}};
    int nhp = 1;
    for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++) {
        /* kmposts.csv came later: absent, it adds nothing, so the lines without it keep their hash */
        if (strcmp(parts[i].file, "kmposts.csv") == 0 && !l->npkposts && !ed_path_exists(path_of(path, dir, parts[i].file)))
            continue;
        hp[nhp++] = (EdHashPart){parts[i].file, parts[i].cols, parts[i].ncols, parts[i].optional};
    }
    if (ed_hash_parsed(dir, hp, nhp, &l->hash, err) < 0)
        goto fail;
    return 0;
fail:
    line_free(l);
    return -1;
}

void line_free(Line *l)
{
    if (!l)
        return;
    ED_FREE_ALL(l->profile, l->limits, l->stations, l->curves, l->tunnels, l->headings, l->pkposts);
    memset(l, 0, sizeof *l);
}

int line_next_stop(const Line *l, int st)
{
    while (st < l->nstations - 1 && !l->stations[st].stop)
        st++;
    return st;
}

static double clampkm(const Line *l, double km)
{
    return km < 0 ? 0 : km > l->length_km ? l->length_km : km;
}

/* The km `off` bytes into row i of rows `stride` bytes apart. */
#define ROW_KM(arr, stride, off, i) (*(const double *)((const char *)(arr) + (size_t)(i) * (stride) + (off)))

/* Index of the last of n rows with km <= x (0 when none): a binary search, or the cursor's
 * index or the one after when that already is the answer (rows in order of km, as the
 * loaders check them: then the answer is unique and the same). */
static int last_at_or_before(const void *arr, size_t stride, int n, double x, int *cur)
{
    for (int h = cur ? *cur : n; h < n && h <= *cur + 1; h++)
        if (h >= 0 && (h == 0 || ROW_KM(arr, stride, 0, h) <= x) && (h + 1 >= n || ROW_KM(arr, stride, 0, h + 1) > x))
            return *cur = h;
    int lo = 0, hi = n;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (ROW_KM(arr, stride, 0, mid) <= x)
            lo = mid;
        else
            hi = mid;
    }
    if (cur)
        *cur = lo;
    return lo;
}

/* Index of the first of n spans with to_km > x (n when none), as last_at_or_before. */
static int first_ending_after(const void *arr, size_t stride, size_t to_off, int n, double x, int *cur)
{
    for (int h = cur ? *cur : n + 1; h <= n && h <= *cur + 1; h++)
        if (h >= 0 && (h == 0 || ROW_KM(arr, stride, to_off, h - 1) <= x) && (h == n || ROW_KM(arr, stride, to_off, h) > x))
            return *cur = h;
    int lo = 0, hi = n;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (ROW_KM(arr, stride, to_off, mid) <= x)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (cur)
        *cur = lo;
    return lo;
}

double line_altitude_m_at(const Line *l, double km, LineCursor *c)
{
    km = clampkm(l, km);
    /* the segment [lo, lo + 1] of the profile holding km: the last start at or before it */
    int lo = last_at_or_before(l->profile, sizeof *l->profile, l->nprofile - 1, km, c ? &c->profile : NULL);
    const LineProfilePt *a = &l->profile[lo], *b = &l->profile[lo + 1 < l->nprofile ? lo + 1 : lo];
    if (b->km <= a->km)
        return a->altitude_m;
    return a->altitude_m + (b->altitude_m - a->altitude_m) * (km - a->km) / (b->km - a->km);
}

double line_limit_kmh_at(const Line *l, double km, LineCursor *c)
{
    int i = last_at_or_before(l->limits, sizeof *l->limits, l->nlimits, clampkm(l, km) + KM_EPS, c ? &c->limit : NULL);
    return l->limits[i].limit_kmh;
}

double line_heading_deg_at(const Line *l, double km, LineCursor *c)
{
    if (l->nheadings == 0)
        return 0;
    int i = last_at_or_before(l->headings, sizeof *l->headings, l->nheadings, clampkm(l, km) + KM_EPS,
                              c ? &c->heading : NULL);
    return l->headings[i].heading_deg;
}

double line_radius_m_at(const Line *l, double km, LineCursor *c)
{
    int i = first_ending_after(l->curves, sizeof *l->curves, offsetof(LineCurve, to_km), l->ncurves, km,
                               c ? &c->curve : NULL);
    return i < l->ncurves && l->curves[i].from_km <= km ? l->curves[i].radius_m : 0;
}

int line_in_tunnel_at(const Line *l, double km, LineCursor *c)
{
    int i = first_ending_after(l->tunnels, sizeof *l->tunnels, offsetof(LineTunnel, to_km), l->ntunnels, km,
                               c ? &c->tunnel : NULL);
    return i < l->ntunnels && l->tunnels[i].from_km <= km;
}

double line_altitude_m(const Line *l, double km) { return line_altitude_m_at(l, km, NULL); }
double line_limit_kmh(const Line *l, double km) { return line_limit_kmh_at(l, km, NULL); }
double line_heading_deg(const Line *l, double km) { return line_heading_deg_at(l, km, NULL); }
double line_radius_m(const Line *l, double km) { return line_radius_m_at(l, km, NULL); }
int line_in_tunnel(const Line *l, double km) { return line_in_tunnel_at(l, km, NULL); }

double line_pk(const Line *l, double km)
{
    for (int i = l->npkposts - 1; i >= 0; i--)
        if (km >= l->pkposts[i].km)
            return l->pkposts[i].pk + l->pkposts[i].direction * (km - l->pkposts[i].km);
    return l->pk_origin + l->pk_direction * km;
}

const LineStation *line_origin(const Line *l) { return &l->stations[0]; }

const LineStation *line_terminus(const Line *l) { return &l->stations[l->nstations - 1]; }
