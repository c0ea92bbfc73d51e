/* line_write.c — a Line as a line directory (see line_write.h). */
#include "line_write.h"

#include <errno.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

int line_file_open(LineFile *o, const char *dir, const char *name, EdError *err)
{
    if (ed_path(o->path, sizeof o->path, dir, name) < 0)
        return ed_fail(err, dir, 0, "path too long");
    o->f = fopen(o->path, "w");
    if (!o->f)
        return ed_fail(err, o->path, 0, "cannot write: %s", strerror(errno));
    return 0;
}

int line_file_close(LineFile *o, EdError *err)
{
    int bad = ferror(o->f);
    if (fclose(o->f) != 0 || bad)
        return ed_fail(err, o->path, 0, "cannot write: %s", errno ? strerror(errno) : "write error");
    return 0;
}

/* %.10g: a position to 0.1 mm in 1000 km, an altitude to the µm */
#define G "%.10g"

int line_write_stations(const Line *l, const char *dir, const char *note, EdError *err)
{
    LineFile o;
    if (line_file_open(&o, dir, "stations.csv", err) < 0)
        return -1;
    if (note)
        fprintf(o.f, "# %s\n", note);
    fprintf(o.f, "km,name,arrive,depart,stop\n");
    for (int i = 0; i < l->nstations; i++) {
        const LineStation *s = &l->stations[i];
        char a[16] = "", d[16] = "";
        if (s->has_arrive)
            line_format_time(s->arrive_s, a, sizeof a);
        if (s->has_depart)
            line_format_time(s->depart_s, d, sizeof d);
        fprintf(o.f, G ",%s,%s,%s,%s\n", s->km, s->name, a, d, s->stop ? "yes" : "no");
    }
    return line_file_close(&o, err);
}

/* the file's comment line, when there is one */
static void note(FILE *f, const char *text)
{
    if (text)
        fprintf(f, "# %s\n", text);
}

/* One of a line's CSV files: its n rows of stride bytes from rows, each ncol columns at off[k],
 * a double written G but column str_col (-1: none) a string; none written when optional and n
 * is 0. */
typedef struct CsvPart {
    const char *file, *note, *header;
    const void *rows;
    int         n, optional;
    size_t      stride;
    int         ncol, str_col;
    size_t      off[3];
} CsvPart;

static int write_part(const char *dir, const CsvPart *p, EdError *err)
{
    if (p->optional && p->n == 0)
        return 0;
    LineFile o;
    if (line_file_open(&o, dir, p->file, err) < 0)
        return -1;
    note(o.f, p->note);
    fprintf(o.f, "%s\n", p->header);
    for (int i = 0; i < p->n; i++) {
        const char *r = (const char *)p->rows + (size_t)i * p->stride;
        for (int k = 0; k < p->ncol; k++) {
            if (k)
                fputc(',', o.f);
            double x;
            if (k == p->str_col)
                fputs(r + p->off[k], o.f);
            else
                fprintf(o.f, G, (memcpy(&x, r + p->off[k], sizeof x), x));
        }
        fputc('\n', o.f);
    }
    return line_file_close(&o, err);
}

int line_write(const Line *l, const char *dir, const LineWriteNotes *n, EdError *err)
{
    LineFile o;
    if (line_file_open(&o, dir, "line.ini", err) < 0)
        return -1;
    fprintf(o.f, "%s[line]\n", n->ini ? n->ini : "");
    fprintf(o.f, "name = %s\nlength_km = " G "\npk_origin = 0\npk_direction = 1\n", l->name, l->length_km);
    if (line_file_close(&o, err) < 0)
        return -1;
    const CsvPart parts[] = {
        {"profile.csv", n->profile, "km,altitude_m", l->profile, l->nprofile, 0, sizeof *l->profile, 2, -1,
         {offsetof(LineProfilePt, km), offsetof(LineProfilePt, altitude_m)}},
        {"speed.csv", n->speed, "km,limit_kmh", l->limits, l->nlimits, 0, sizeof *l->limits, 2, -1,
         {offsetof(LineLimit, km), offsetof(LineLimit, limit_kmh)}},
        {"curves.csv", n->curves, "from_km,to_km,radius_m", l->curves, l->ncurves, 1, sizeof *l->curves, 3, -1,
         {offsetof(LineCurve, from_km), offsetof(LineCurve, to_km), offsetof(LineCurve, radius_m)}},
        {"tunnels.csv", n->tunnels, "from_km,to_km,name", l->tunnels, l->ntunnels, 1, sizeof *l->tunnels, 3, 2,
         {offsetof(LineTunnel, from_km), offsetof(LineTunnel, to_km), offsetof(LineTunnel, name)}},
    };
    for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++)
        if (write_part(dir, &parts[i], err) < 0)
            return -1;
    return line_write_stations(l, dir, n->stations, err);
}
