/* line_import.c — the one import pipeline (see line_import.h). */
#include "line_import.h"

#include "driver.h"
#include "line_write.h"
#include "outdir.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char IMPORT_PREFIX[] = IMPORT_MARK_PREFIX; /* any format's import */
/* what an import writes: an earlier import holds these and nothing else */
static const char *const IMPORT_FILES[] = {"line.ini", "profile.csv", "speed.csv", "stations.csv",
                                           "curves.csv", "tunnels.csv", "README.md", IMPORT_TTO_SOURCE};
enum { NIMPORT_FILES = sizeof IMPORT_FILES / sizeof IMPORT_FILES[0] };

void import_defaults(ImportOptions *o)
{
    o->margin_pct = 7;
    o->depart_s = 8 * 3600;
    o->dwell_s = 30;
    o->piece_m = 10;
    o->format = "ttobench";
    o->journey = NULL;
}

void import_stop_station(LineStation *s, int i, int n, double km, double length_km, double depart_s)
{
    s->km = i == n - 1 ? length_km : km;
    s->stop = 1;
    s->has_arrive = i > 0;
    s->has_depart = i < n - 1;
    s->arrive_s = s->depart_s = depart_s;
}

/* The flatout driver over line l: finished, every stop made, and (when check_time) on time at
 * every station. Returns 0 with sim kept for the caller (sim_free), or -1 with err. */
static int flatout(const Line *l, const Stock *st, const SimOptions *opt, Sim *sim, int check_time, const char *src,
                   EdError *err)
{
    if (sim_init(sim, l, st, opt, err) < 0)
        return -1;
    SimStatus s = driver_run(sim, DRIVER_FLATOUT, NULL, NULL);
    const char *why = NULL;
    char buf[256];
    if (s != SIM_FINISHED)
        why = (ed_sfmt(buf, sizeof buf, "the flatout driver of %s %s at km %.2f: the stock cannot run this track",
                        st->id, sim->end_status == SIM_STALLED ? "stalls" : "stops short", sim->s.x_m / 1000.0),
               buf);
    for (int i = 1; !why && i < l->nstations; i++) {
        const TimingResult *tr = &sim->timing[i];
        if (!tr->reached || (l->stations[i].stop && !tr->stopped)) /* a timing point (a journey's) is passed */
            why = (ed_sfmt(buf, sizeof buf, "the flatout driver of %s does not stop at %s (km %g)", st->id,
                            l->stations[i].name, l->stations[i].km), buf);
        else if (check_time && tr->delay_s > 0.5)
            why = (ed_sfmt(buf, sizeof buf, "the flatout driver of %s is %.0f s late at %s (km %g) on the timetable",
                            st->id, tr->delay_s, l->stations[i].name, l->stations[i].km), buf);
    }
    if (why) {
        sim_free(sim);
        return ed_fail(err, "", 0, "%s: %s", src, why);
    }
    return 0;
}

/* The timetable from the flatout run: each section's running time × (1 + margin), rounded
 * up to 15 s (tools/retime.py), the dwell at every intermediate stop. */
static void make_timetable(Line *l, const Sim *sim, const ImportOptions *io)
{
    double dep_sched = io->depart_s, dep_act = sim->origin_depart_s;
    l->stations[0].depart_s = dep_sched;
    for (int i = 1; i < l->nstations; i++) {
        const TimingResult *tr = &sim->timing[i];
        double run = tr->actual_s - dep_act;
        double arr = dep_sched + ceil(run * (1 + io->margin_pct / 100.0) / 15.0 - 1e-9) * 15.0;
        LineStation *s = &l->stations[i];
        s->arrive_s = arr;
        if (s->has_depart) {
            s->depart_s = arr + io->dwell_s;
            dep_sched = s->depart_s;
            dep_act = tr->depart_s;
        }
    }
}

/* ---------------------------------------------------------------- the output directory */

/* ---------------------------------------------------------------- the output directory */

static int is_import_file(const char *name)
{
    for (int i = 0; i < NIMPORT_FILES; i++)
        if (strcmp(name, IMPORT_FILES[i]) == 0)
            return 1;
    return 0;
}

int import_out_ok(const char *dir, const char *format, int *earlier, EdError *err)
{
    *earlier = 0;
    struct stat sb;
    if (lstat(dir, &sb) != 0)
        return errno == ENOENT ? 0 : ed_fail(err, dir, 0, "cannot use as --out: %s", strerror(errno));
    if (S_ISLNK(sb.st_mode)) /* never followed: replacing it would empty the directory it points to */
        return ed_fail(err, dir, 0, "is a symbolic link: give the directory itself as --out; nothing written");
    if (!S_ISDIR(sb.st_mode))
        return ed_fail(err, dir, 0, "exists and is not a directory; nothing written");
    DIR *d = opendir(dir);
    if (!d)
        return ed_fail(err, dir, 0, "cannot read: %s", strerror(errno));
    int n = 0, foreign = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        n++;
        char p[ED_ERR_FILE];
        struct stat es; /* only regular files of an import's names: a FIFO, a link or a directory is not one */
        foreign |= !is_import_file(e->d_name) || ed_path(p, sizeof p, dir, e->d_name) != 0 || lstat(p, &es) != 0
                   || !S_ISREG(es.st_mode);
    }
    closedir(d);
    if (n == 0)
        return 0;
    char path[ED_ERR_FILE], first[128] = "";
    EdError ignored;
    FILE *f = !foreign && ed_path(path, sizeof path, dir, "line.ini") == 0 ? ed_open_regular(path, &ignored) : NULL;
    if (f) {
        if (!fgets(first, sizeof first, f))
            first[0] = '\0';
        fclose(f);
    }
    if (foreign || strncmp(first, IMPORT_PREFIX, sizeof IMPORT_PREFIX - 1) != 0)
        return ed_fail(err, dir, 0, "exists, is not empty and is not an earlier import (its line.ini would start "
                                    "'%s%s'%s); choose a new or empty --out; nothing written", IMPORT_PREFIX, format,
                       strcmp(format, "ttobench") == 0 ? " or '… railml'" : " or '… ttobench'");
    *earlier = 1;
    return 0;
}

static void remove_import_dir(const char *dir)
{
    char path[ED_ERR_FILE];
    for (int i = 0; i < NIMPORT_FILES; i++)
        if (ed_path(path, sizeof path, dir, IMPORT_FILES[i]) == 0)
            unlink(path);
    rmdir(dir);
}


/* the comment lines of the files made from src (its base name) */
typedef struct Notes {
    char ini[ED_ERR_FILE + 160], profile[ED_ERR_FILE + 80], speed[ED_ERR_FILE + 40], stations[ED_ERR_FILE + 120],
        curves[ED_ERR_FILE + 120], tunnels[ED_ERR_FILE + 80];
    LineWriteNotes w;
} Notes;

static void make_notes(Notes *n, const char *src, const ImportOptions *io)
{
    const char *format = io->format;
    ed_sfmt(n->ini, sizeof n->ini, "%s%s from %s\n; see README.md for what came from the file and what was added\n",
         IMPORT_PREFIX, format, src);
    ed_sfmt(n->profile, sizeof n->profile, "imported from %s: the altitude at 0 and the gradients, integrated", src);
    ed_sfmt(n->speed, sizeof n->speed, "imported from %s: speed limits", src);
    ed_sfmt(n->curves, sizeof n->curves, "imported from %s: curvatures%s", src,
         strcmp(format, "ttobench") == 0 ? " (clothoids cut into constant-radius pieces; see README.md)" : "");
    ed_sfmt(n->tunnels, sizeof n->tunnels, "imported from %s: tunnels (name: the cross section)", src);
    if (io->journey)
        ed_sfmt(n->stations, sizeof n->stations,
             "imported from %s: the stops and timing points of the TTOBench journey given; see README.md", src);
    else if (strcmp(format, "ttobench") == 0)
        ed_sfmt(n->stations, sizeof n->stations, "imported from %s (TTOBench stops); names and times added: see README.md",
             src);
    else
        ed_sfmt(n->stations, sizeof n->stations, "imported from %s (%s operational points); times added: see README.md",
             src, format);
    n->w = (LineWriteNotes){n->ini, n->profile, n->speed, n->stations, n->curves, n->tunnels};
}

/* An error in a file of the made line (dir work, gone by now) as the place in the user's
 * input it came from (src->where), else as the input and the made file's row. */
static void at_input(EdError *err, const char *work, const ImportSource *src)
{
    size_t wl = strlen(work);
    if (!wl || strncmp(err->file, work, wl) != 0 || err->file[wl] != '/')
        return;
    char what[ED_ERR_MSG], part[ED_ERR_FILE], loc[ED_ERR_FILE];
    const char *file = err->file + wl + 1;
    ed_strlcpy(what, err->msg, sizeof what);
    /* every CSV written has a comment and a header line: data row 0 is line 3; line.ini is the line as a whole */
    int ini = strcmp(file, "line.ini") == 0, row = ini ? -1 : err->line - 3;
    if (src->where && (ini || row >= 0) && src->where(src->ctx, file, row, loc, sizeof loc) > 0) {
        ed_fail(err, "", 0, "%.200s: %.400s", loc, what);
        return;
    }
    if (err->line > 0)
        snprintf(part, sizeof part, "%.100s line %d", file, err->line);
    else
        snprintf(part, sizeof part, "%.100s", file);
    ed_fail(err, src->path, 0, "the line made from it (its %s): %.300s", part, what);
}

/* The report's figures of the line as written and read back (29.5561 km as line.ini says it,
 * not the 29.556099999999997 of metres over 1000). */
static void report_figures(const Line *l, ImportReport *rep)
{
    rep->length_km = l->length_km;
    rep->nlimits = l->nlimits;
    rep->alt_min_m = rep->alt_max_m = l->profile[0].altitude_m;
    for (int i = 1; i < l->nprofile; i++) {
        rep->alt_min_m = fmin(rep->alt_min_m, l->profile[i].altitude_m);
        rep->alt_max_m = fmax(rep->alt_max_m, l->profile[i].altitude_m);
    }
    rep->limit_min_kmh = rep->limit_max_kmh = l->limits[0].limit_kmh;
    for (int i = 1; i < l->nlimits; i++) {
        rep->limit_min_kmh = fmin(rep->limit_min_kmh, l->limits[i].limit_kmh);
        rep->limit_max_kmh = fmax(rep->limit_max_kmh, l->limits[i].limit_kmh);
    }
}

int import_line(Line *mem, const ImportSource *source, const char *out_dir, const Stock *st, const SimOptions *opt,
                const ImportOptions *io, ImportReport *rep, EdError *err)
{
    int earlier;
    if (import_out_ok(out_dir, io->format, &earlier, err) < 0)
        return -1;
    const char *src_path = source->path;
    char src[ED_ERR_FILE], tmp[ED_ERR_FILE];
    ed_strlcpy(src, ed_dir_base(src_path, tmp, sizeof tmp), sizeof src);
    for (char *q = src; *q; q++) /* one line in a CSV comment and the INI */
        if ((unsigned char)*q < 0x20)
            *q = '?';
    Notes notes;
    make_notes(&notes, src, io);
    rep->replaced = earlier;

    /* into a temporary directory beside out_dir, with the mode of the --out it replaces, else the umask's */
    OutDir od;
    if (outdir_begin(&od, out_dir, "import-", OUTDIR_KEEP_MODE, err) < 0)
        return -1;
    const char *work = od.work;
    int rc = -1;
    Line l;
    memset(&l, 0, sizeof l);
    Sim sim;
    if (line_write(mem, work, &notes.w, err) < 0)
        goto done;
    /* what the loader reads of it, driven flatout: the running times of the timetable */
    if (line_load(&l, work, err) < 0)
        goto done;
    if (flatout(&l, st, opt, &sim, 0, src_path, err) < 0)
        goto done;
    if (!io->journey) /* a journey's windows are the timetable */
        make_timetable(mem, &sim, io);
    rep->fastest_s = sim.s.t_s;
    sim_free(&sim);
    line_free(&l);
    if (line_write_stations(mem, work, notes.stations, err) < 0 || line_load(&l, work, err) < 0)
        goto done;
    /* the line as written, on its timetable */
    if (flatout(&l, st, opt, &sim, 1, src_path, err) < 0)
        goto done;
    rep->flatout_time_s = sim.s.t_s;
    rep->flatout_fuel_l = sim.s.fuel_l;
    rep->scheduled_s = l.stations[l.nstations - 1].arrive_s - l.stations[0].depart_s;
    sim_free(&sim);
    report_figures(&l, rep);
    if (source->readme(source->ctx, work, &l, src, rep, err) < 0)
        goto done;
    /* in place: over an empty directory at once; an earlier import moved aside first */
    if (outdir_commit(&od, earlier ? OUTDIR_REPLACE : 0, remove_import_dir, err) < 0)
        goto done;
    rc = 0;
done:
    line_free(&l);
    if (rc < 0) {
        at_input(err, od.work, source);
        outdir_abort(&od, remove_import_dir);
    }
    return rc;
}

int import_file(const ImportKind *k, const char *path, const char *out_dir, const Stock *st, const SimOptions *opt,
                const ImportOptions *io, ImportReport *rep, EdError *err)
{
    memset(rep, 0, sizeof *rep);
    ImportOptions o = *io;
    o.format = k->format;
    int earlier;
    if (import_out_ok(out_dir, o.format, &earlier, err) < 0)
        return -1;
    ImportCtx c = {calloc(1, k->data_size), &o, st, path};
    if (!c.data)
        return ed_fail(err, path, 0, "out of memory");
    ImportSource src = {path, k->readme, k->where, &c};
    Line mem;
    int r = k->read(&c, path, &o, &mem, rep, err);
    if (r == 0) {
        r = import_line(&mem, &src, out_dir, st, opt, &o, rep, err);
        line_free(&mem);
    }
    k->data_free(c.data);
    free(c.data);
    return r;
}
