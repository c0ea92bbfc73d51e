/* tto_import.c — a TTOBench track as a line directory, through the import pipeline (see
 * tto_import.h, line_import.h). */
#include "tto_import.h"

#include "line_write.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The track as a Line in memory, with a timetable of the origin's departure time everywhere
 * (the flatout run then sizes it). */
static int track_line(const TtoTrack *t, const ImportOptions *io, Line *l, EdError *err)
{
    memset(l, 0, sizeof *l);
    double L = t->stops_m[t->nstops - 1];
    l->length_km = L / 1000.0;
    l->pk_direction = 1;
    ed_sfmt(l->name, sizeof l->name, "%s (TTOBench)", t->id);
    for (char *q = l->name; *q; q++)
        if (*q == '_')
            *q = ' ';
    int ng = t->ngradients ? t->ngradients : 1;
    l->profile = malloc((size_t)(ng + 1) * sizeof *l->profile);
    l->limits = malloc((size_t)t->nlimits * sizeof *l->limits);
    l->stations = calloc((size_t)t->nstops, sizeof *l->stations);
    int ncr = tto_curve_rows(t, L, io->piece_m, NULL, NULL);
    l->curves = ncr ? malloc((size_t)ncr * sizeof *l->curves) : NULL;
    l->tunnels = t->ntunnels ? calloc((size_t)t->ntunnels, sizeof *l->tunnels) : NULL;
    if (!l->profile || !l->limits || !l->stations || (ncr && !l->curves) || (t->ntunnels && !l->tunnels)) {
        line_free(l);
        return ed_fail(err, "", 0, "out of memory");
    }
    double a = t->altitude_m;
    l->profile[0] = (LineProfilePt){0, a};
    for (int i = 0; i < t->ngradients; i++) {
        double to = i + 1 < t->ngradients ? t->gradients[i + 1].pos_m : L;
        a += t->gradients[i].value * (to - t->gradients[i].pos_m) / 1000.0;
        l->profile[i + 1] = (LineProfilePt){to / 1000.0, a};
    }
    if (!t->ngradients)
        l->profile[1] = (LineProfilePt){l->length_km, a};
    l->nprofile = ng + 1;
    for (int i = 0; i < t->nlimits; i++)
        l->limits[i] = (LineLimit){t->limits[i].pos_m / 1000.0, t->limits[i].value};
    l->nlimits = t->nlimits;
    l->ncurves = tto_curve_rows(t, L, io->piece_m, l->curves, NULL);
    for (int i = 0; i < t->ntunnels; i++) {
        LineTunnel *tn = &l->tunnels[i];
        tn->from_km = t->tunnels[i].from_m / 1000.0;
        tn->to_km = fmin(t->tunnels[i].from_m + t->tunnels[i].length_m, L) / 1000.0;
        ed_sfmt(tn->name, sizeof tn->name, "tunnel %d (%g m2)", i + 1, t->tunnels[i].section_m2);
    }
    l->ntunnels = t->ntunnels;
    for (int i = 0; i < t->nstops; i++) {
        import_stop_station(&l->stations[i], i, t->nstops, t->stops_m[i] / 1000.0, l->length_km, io->depart_s);
        tto_stop_name(t, i, l->stations[i].name, sizeof l->stations[i].name);
    }
    l->nstations = t->nstops;
    return 0;
}


static int write_readme(const char *dir, const TtoTrack *t, const Line *l, const char *src, const Stock *st,
                        const ImportOptions *io, const ImportReport *r, EdError *err)
{
    LineFile o;
    if (line_file_open(&o, dir, "README.md", err) < 0)
        return -1;
    FILE *f = o.f;
    char a[16], b[16];
    fprintf(f, "# %s — imported from TTOBench\n\n", l->name);
    fprintf(f, "Made by `ecodrive import ttobench %s` from the TTOBench track `%s` (library version %s%s%s).\n",
            src, t->id, t->version, *t->created_by ? ", created by " : "", t->created_by);
    if (*t->description)
        fprintf(f, "The file's description: %s\n", t->description);
    fprintf(f, "\n## From the file (published data)\n\n");
    fprintf(f, "- Length %.3f km (the last stop), %d stops at their positions (`stations.csv` km).\n", r->length_km,
            r->nstops);
    fprintf(f, "- Altitude %s%g m at km 0; %d gradient sections, integrated into the altitudes of `profile.csv` "
               "(%.1f … %.1f m).\n", t->has_altitude ? "" : "(none given, taken as) ", t->altitude_m,
            r->ngradients, r->alt_min_m, r->alt_max_m);
    fprintf(f, "- %d speed limits, %g … %g km/h (`speed.csv`).\n", r->nlimits, r->limit_min_kmh, r->limit_max_kmh);
    if (r->ncurve_sections)
        fprintf(f, "- %d curvature sections, %d of them clothoids (the curvature linear in distance between two "
                   "radii), as %d constant-radius rows of `curves.csv`: a clothoid is cut into pieces of at most "
                   "%g m, each with the curvature at its middle (its mean); a piece flatter than R 100 km is "
                   "straight; the side of a curve (the radius's sign) is not in `curves.csv`, which has none, but the "
                   "track file itself is kept beside it (`" IMPORT_TTO_SOURCE "`): `ecodrive export ttobench` writes "
                   "its sections back as they were — sides, clothoids, count — and its licence, while "
                   "`curves.csv` is still what they give.\n",
                r->ncurve_sections, r->nclothoids, r->ncurve_rows, io->piece_m);
    else
        fprintf(f, "- No curvatures: straight track (no `curves.csv`).\n");
    if (r->ntunnels)
        fprintf(f, "- %d tunnels (`tunnels.csv`; the cross section in each name: the model's tunnel factor does not "
                   "use it).\n", r->ntunnels);
    fprintf(f, "\n## Added here (assumed)\n\n");
    fprintf(f, "- Station names: %s.\n",
            strcmp(l->stations[0].name, "Stop 0") ? "the origin and terminus from the track's id, every other stop "
                                                    "\"Stop k\" (TTOBench stops have no names)"
                                                  : "\"Stop k\", k the stop's index (TTOBench stops have no names)");
    line_format_time(io->depart_s, a, sizeof a);
    line_format_time(io->depart_s + r->scheduled_s, b, sizeof b);
    if (io->journey) {
        char jb[ED_ERR_FILE], jt[ED_ERR_FILE];
        ed_strlcpy(jb, ed_dir_base(io->journey, jt, sizeof jt), sizeof jb);
        fprintf(f, "- The timetable from the TTOBench journey `%s` (its timing windows, from departure %s): a stop's "
                   "arrival is its window's latest time, its departure the earliest; a passing point with a time is "
                   "a timing point (`stop = no`) passed at its latest time%s; the speed constraints are not carried. "
                   "Arrival %s. The journey's stops are the line's stations (the track's own stops are not).\n",
                jb, a, r->journey_skipped ? " (the points with only speed constraints are left out)" : "", b);
    } else
        fprintf(f, "- The timetable (TTOBench has none): departure %s; each section's running time is the `flatout` "
                   "driver's with `%s` (%s) plus %g %% recovery margin, rounded up to 15 s, as the shipped lines "
                   "(`tools/retime.py`); %g s dwell at every intermediate stop; arrival %s. Every stop is a "
                   "scheduled stop.\n", a, st->id, st->name, io->margin_pct, io->dwell_s, b);
    fprintf(f, "- Kilometre posts = km from the first stop (`pk_origin = 0`, `pk_direction = 1`); no headings "
               "and no wind (TTOBench has no compass bearing), so the wind effect does not apply.\n");
    fprintf(f, "\nFlatout with `%s`: %.0f s with the engine's shortest dwells; on this timetable %.0f s (it waits for "
               "the departures), %.1f l.\n", st->id, r->fastest_s, r->flatout_time_s, r->flatout_fuel_l);
    fprintf(f, "\n## Licence of the track data\n\n");
    if (strstr(t->license, "BSD 2") || strstr(t->license, "BSD-2")) {
        fprintf(f, "TTOBench (https://github.com/dkouzoup/TTOBench), %s. Its notice:\n\n", t->license);
        fprintf(f, "    BSD 2-Clause License\n\n    Copyright (c) 2022, Dimitris Kouzoupis\n\n"
                   "    Redistribution and use in source and binary forms, with or without\n"
                   "    modification, are permitted provided that the following conditions are met:\n\n"
                   "    1. Redistributions of source code must retain the above copyright notice, this\n"
                   "       list of conditions and the following disclaimer.\n\n"
                   "    2. Redistributions in binary form must reproduce the above copyright notice,\n"
                   "       this list of conditions and the following disclaimer in the documentation\n"
                   "       and/or other materials provided with the distribution.\n\n"
                   "    THIS SOFTWARE IS PROVIDED BY THE COPYRIGHT HOLDERS AND CONTRIBUTORS \"AS IS\"\n"
                   "    AND ANY EXPRESS OR IMPLIED WARRANTIES, INCLUDING, BUT NOT LIMITED TO, THE\n"
                   "    IMPLIED WARRANTIES OF MERCHANTABILITY AND FITNESS FOR A PARTICULAR PURPOSE ARE\n"
                   "    DISCLAIMED. IN NO EVENT SHALL THE COPYRIGHT HOLDER OR CONTRIBUTORS BE LIABLE\n"
                   "    FOR ANY DIRECT, INDIRECT, INCIDENTAL, SPECIAL, EXEMPLARY, OR CONSEQUENTIAL\n"
                   "    DAMAGES (INCLUDING, BUT NOT LIMITED TO, PROCUREMENT OF SUBSTITUTE GOODS OR\n"
                   "    SERVICES; LOSS OF USE, DATA, OR PROFITS; OR BUSINESS INTERRUPTION) HOWEVER\n"
                   "    CAUSED AND ON ANY THEORY OF LIABILITY, WHETHER IN CONTRACT, STRICT LIABILITY,\n"
                   "    OR TORT (INCLUDING NEGLIGENCE OR OTHERWISE) ARISING IN ANY WAY OUT OF THE USE\n"
                   "    OF THIS SOFTWARE, EVEN IF ADVISED OF THE POSSIBILITY OF SUCH DAMAGE.\n");
    } else {
        fprintf(f, "The file says: %s. See its source for the terms.\n",
                *t->license ? t->license : "no licence given");
    }
    return line_file_close(&o, err);
}



/* The track file itself beside the line (IMPORT_TTO_SOURCE): what the line format cannot carry — a
 * curve's side, its clothoids as sections, the licence — kept for export (tto_export_line). */
static int copy_source(const char *from, const char *dir, EdError *err)
{
    FILE *in = ed_open_regular(from, err);
    if (!in)
        return -1;
    LineFile o;
    if (line_file_open(&o, dir, IMPORT_TTO_SOURCE, err) < 0) {
        fclose(in);
        return -1;
    }
    char buf[65536];
    size_t k;
    while ((k = fread(buf, 1, sizeof buf, in)) > 0)
        fwrite(buf, 1, k, o.f);
    int bad = ferror(in);
    fclose(in);
    if (bad) {
        line_file_close(&o, err);
        return ed_fail(err, from, 0, "read error");
    }
    return line_file_close(&o, err);
}

static int track_readme(void *ctx, const char *dir, const Line *l, const char *src, const ImportReport *r, EdError *err)
{
    const ImportCtx *c = ctx;
    return write_readme(dir, c->data, l, src, c->st, c->io, r, err) < 0 || copy_source(c->path, dir, err) < 0 ? -1 : 0;
}

/* where a row of the line made from the track came from: the field's JSON path in the file
 * (a journey's stations: not known, the made file's row is named) */
static int track_where(void *ctx, const char *file, int row, char *loc, size_t n)
{
    const ImportCtx *c = ctx;
    const TtoTrack *t = c->data;
    char p[96] = "";
    if (strcmp(file, "stations.csv") == 0 && !c->io->journey && row < t->nstops)
        ed_sfmt(p, sizeof p, "stops.values[%d]", row);
    else if (strcmp(file, "profile.csv") == 0 && row == 0 && t->has_altitude)
        ed_sfmt(p, sizeof p, "altitude.value");
    else if (strcmp(file, "profile.csv") == 0 && t->ngradients)
        ed_sfmt(p, sizeof p, "gradients.values[%d]", row > 0 && row <= t->ngradients ? row - 1 : 0);
    else if (strcmp(file, "speed.csv") == 0 && row < t->nlimits)
        ed_sfmt(p, sizeof p, "speed limits.values[%d]", row);
    else if (strcmp(file, "tunnels.csv") == 0 && row < t->ntunnels)
        ed_sfmt(p, sizeof p, "tunnels.values[%d]", row);
    else if (strcmp(file, "curves.csv") == 0) { /* the section whose pieces hold the row */
        int k = 0;
        for (int i = 0; i < t->ncurves && !*p; i++) {
            TtoTrack one = *t;
            one.curves = &t->curves[i];
            one.ncurves = 1;
            double to = i + 1 < t->ncurves ? t->curves[i + 1].from_m : t->stops_m[t->nstops - 1];
            k += tto_curve_rows(&one, to, c->io->piece_m, NULL, NULL);
            if (row < k)
                ed_sfmt(p, sizeof p, "curvatures.values[%d]", i);
        }
    } else if (strcmp(file, "line.ini") == 0 || strcmp(file, "profile.csv") == 0)
        ed_sfmt(p, sizeof p, "stops.values[%d]", t->nstops - 1); /* the length: the last stop */
    if (!*p)
        return 0;
    int line = tto_json_line(c->path, p);
    if (line > 0)
        ed_sfmt(loc, n, "%s:%d: %s", c->path, line, p);
    else
        ed_sfmt(loc, n, "%s: %s", c->path, p);
    return 1;
}

/* import_file's reading: the track into c->data (tto_read zeroes it even when it fails: the caller
 * frees it), the line made from it, the journey's stations and times when there is one */
static int track_read_line(void *ctx, const char *path, const ImportOptions *io, Line *mem, ImportReport *rep,
                           EdError *err)
{
    TtoTrack *t = ((ImportCtx *)ctx)->data;
    int nskipped = 0;
    if (tto_read(t, path, err) < 0 || track_line(t, io, mem, err) < 0)
        return -1;
    if (io->journey && tto_read_journey(t, io->journey, io->depart_s, mem, &nskipped, err) < 0) {
        line_free(mem);
        return -1;
    }
    rep->journey_skipped = nskipped;
    ed_strlcpy(rep->id, t->id, sizeof rep->id);
    rep->nstops = t->nstops;
    rep->ngradients = t->ngradients;
    rep->ncurve_sections = t->ncurves;
    rep->ncurve_rows = tto_curve_rows(t, t->stops_m[t->nstops - 1], io->piece_m, NULL, &rep->nclothoids);
    rep->ntunnels = t->ntunnels;
    return 0;
}

static void track_free(void *t) { tto_free(t); }

const ImportKind tto_importer = {"ttobench", track_read_line, track_readme, track_where, sizeof(TtoTrack), track_free};

