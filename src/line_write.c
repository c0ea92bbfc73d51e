/* line_write.c — a Line as a line directory (see line_write.h). */
#include "line_write.h"

#include <errno.h>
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

int line_write(const Line *l, const char *dir, const LineWriteNotes *n, EdError *err)
{
    LineFile o;
    if (line_file_open(&o, dir, "line.ini", err) < 0)
        return -1;
    fprintf(o.f, "%s[line]\n", n->ini ? n->ini : "");
    fprintf(o.f, "name = %s\nlength_km = " G "\npk_origin = 0\npk_direction = 1\n", l->name, l->length_km);
    if (line_file_close(&o, err) < 0 || line_file_open(&o, dir, "profile.csv", err) < 0)
        return -1;
    note(o.f, n->profile);
    fprintf(o.f, "km,altitude_m\n");
    for (int i = 0; i < l->nprofile; i++)
        fprintf(o.f, G "," G "\n", l->profile[i].km, l->profile[i].altitude_m);
    if (line_file_close(&o, err) < 0 || line_file_open(&o, dir, "speed.csv", err) < 0)
        return -1;
    note(o.f, n->speed);
    fprintf(o.f, "km,limit_kmh\n");
    for (int i = 0; i < l->nlimits; i++)
        fprintf(o.f, G "," G "\n", l->limits[i].km, l->limits[i].limit_kmh);
    if (line_file_close(&o, err) < 0)
        return -1;
    if (l->ncurves) {
        if (line_file_open(&o, dir, "curves.csv", err) < 0)
            return -1;
        note(o.f, n->curves);
        fprintf(o.f, "from_km,to_km,radius_m\n");
        for (int i = 0; i < l->ncurves; i++)
            fprintf(o.f, G "," G "," G "\n", l->curves[i].from_km, l->curves[i].to_km, l->curves[i].radius_m);
        if (line_file_close(&o, err) < 0)
            return -1;
    }
    if (l->ntunnels) {
        if (line_file_open(&o, dir, "tunnels.csv", err) < 0)
            return -1;
        note(o.f, n->tunnels);
        fprintf(o.f, "from_km,to_km,name\n");
        for (int i = 0; i < l->ntunnels; i++)
            fprintf(o.f, G "," G ",%s\n", l->tunnels[i].from_km, l->tunnels[i].to_km, l->tunnels[i].name);
        if (line_file_close(&o, err) < 0)
            return -1;
    }
    return line_write_stations(l, dir, n->stations, err);
}
