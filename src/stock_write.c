/* stock_write.c — a copy of a stock with effects in its unit.ini's [effects] (what `fit
 * --write` and `calibrate --out` write): the stock's files copied, unit.ini with a line
 * NAME = PARAMS for each effect (replacing the stock's own line for it), into a temporary
 * directory beside the target, renamed onto it at the end (outdir.h): never half a stock, never over one. */
#include "stock.h"

#include "effects.h"
#include "outdir.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int copy_file(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb"), *out = in ? fopen(to, "wb") : NULL;
    int rc = in && out ? 0 : -1;
    char buf[8192];
    size_t k;
    while (!rc && (k = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, k, out) != k)
            rc = -1;
    if (in)
        fclose(in);
    if (out && fclose(out) != 0)
        rc = -1;
    return rc;
}

static void write_effect_line(FILE *fp, const EffectInst *e)
{
    char b[200];
    effect_format(e, b, sizeof b);
    fprintf(fp, "%s%s%s\n", e->def->name, b[0] ? " = " : "", b);
}

/* Copy the stock directory into the new directory tmp with a line NAME = PARAMS for every
 * effect of set in unit.ini's [effects] (replacing the stock's line for it, if any); by:
 * the command, for the comment when the section is new. */
static int fill_stock_copy(const Stock *st, const char *dir, const EffectSet *set, const char *by, EdError *err)
{
    DIR *d = opendir(st->dir);
    if (!d)
        return ed_fail(err, st->dir, 0, "cannot read the stock directory");
    struct dirent *de;
    int rc = 0;
    while ((de = readdir(d)) && rc == 0) {
        if (de->d_name[0] == '.' || !strcmp(de->d_name, "unit.ini"))
            continue;
        char a[ED_ERR_FILE], b[ED_ERR_FILE];
        if (ed_path(a, sizeof a, st->dir, de->d_name) < 0 || ed_path(b, sizeof b, dir, de->d_name) < 0)
            continue;
        struct stat sb;
        if (stat(a, &sb) == 0 && S_ISREG(sb.st_mode) && copy_file(a, b) < 0)
            rc = ed_fail(err, a, 0, "cannot copy to %s", b);
    }
    closedir(d);
    if (rc < 0)
        return rc;
    /* unit.ini: replace NAME in [effects], or add it (and the section) */
    char a[ED_ERR_FILE], b[ED_ERR_FILE];
    ed_path(a, sizeof a, st->dir, "unit.ini");
    ed_path(b, sizeof b, dir, "unit.ini");
    FILE *in = fopen(a, "r"), *out = fopen(b, "w");
    if (!in || !out) {
        if (in)
            fclose(in);
        if (out)
            fclose(out);
        return ed_fail(err, b, 0, "cannot write");
    }
    char buf[1024];
    int in_fx = 0, seen_fx = 0, done[EFFECT_MAX] = {0};
    while (fgets(buf, sizeof buf, in)) {
        const char *s = buf + strspn(buf, " \t");
        if (*s == '[') {
            if (in_fx)
                for (int q = 0; q < set->n; q++)
                    if (!done[q]) {
                        write_effect_line(out, &set->e[q]);
                        done[q] = 1;
                    }
            in_fx = !strncmp(s, "[effects]", 9);
            seen_fx |= in_fx;
        } else if (in_fx) {
            int skip = 0;
            for (int q = 0; q < set->n; q++) {
                const char *name = set->e[q].def->name;
                size_t nl = strlen(name);
                if (!strncmp(s, name, nl) && (s[nl] == ' ' || s[nl] == '=' || s[nl] == '\t')) {
                    if (!done[q])
                        write_effect_line(out, &set->e[q]);
                    done[q] = skip = 1;
                }
            }
            if (skip)
                continue;
        }
        fputs(buf, out);
    }
    int left = 0;
    for (int q = 0; q < set->n; q++)
        left |= !done[q];
    if (left && !in_fx)
        fprintf(out, "\n; fitted by ecodrive %s\n[effects]\n", by);
    (void)seen_fx;
    for (int q = 0; q < set->n; q++)
        if (!done[q])
            write_effect_line(out, &set->e[q]);
    fclose(in);
    return fclose(out) == 0 ? 0 : ed_fail(err, b, 0, "write error");
}

/* Write the copy to dir atomically: a temporary directory beside it, filled, then renamed
 * to dir (an empty dir is replaced; anything else refused by check_write_dir, or by the
 * rename when it appeared meanwhile).  Never half a stock, never over one. */
/* unit.ini in dir with [unit] length_m and the [limits] section of ed (an earlier [limits] dropped) */
static int edit_unit(const char *dir, const StockUnitEdit *ed, const char *by, EdError *err)
{
    char a[ED_ERR_FILE], b[ED_ERR_FILE + 8];
    ed_path(a, sizeof a, dir, "unit.ini");
    snprintf(b, sizeof b, "%s.new", a);
    FILE *in = fopen(a, "r"), *out = in ? fopen(b, "w") : NULL;
    if (!in || !out) {
        if (in)
            fclose(in);
        return ed_fail(err, b, 0, "cannot write");
    }
    char buf[1024];
    int in_unit = 0, in_limits = 0;
    while (fgets(buf, sizeof buf, in)) {
        const char *s = buf + strspn(buf, " \t");
        if (*s == '[') {
            in_unit = !strncmp(s, "[unit]", 6);
            in_limits = !strncmp(s, "[limits]", 8);
        }
        if (in_limits)
            continue;
        if (in_unit && ed->length_m > 0 && !strncmp(s, "length_m", 8) && strchr(" \t=", s[8])) {
            fprintf(out, "length_m = %.10g\n", ed->length_m);
            continue;
        }
        fputs(buf, out);
    }
    if (ed->max_accel_ms2 > 0 || ed->max_decel_ms2 > 0) {
        fprintf(out, "\n; %s\n[limits]\n", by);
        if (ed->max_accel_ms2 > 0)
            fprintf(out, "max_accel_ms2 = %.10g\n", ed->max_accel_ms2);
        if (ed->max_decel_ms2 > 0)
            fprintf(out, "max_decel_ms2 = %.10g\n", ed->max_decel_ms2);
    }
    int bad = ferror(in);
    fclose(in);
    if (fclose(out) != 0 || bad || rename(b, a) != 0)
        return ed_fail(err, a, 0, "write error");
    return 0;
}

int stock_write_unit(const Stock *st, const char *dir, const StockUnitEdit *ed, const char *by, EdError *err)
{
    OutDir d;
    EffectSet none;
    memset(&none, 0, sizeof none);
    if (outdir_begin(&d, dir, "tmp", 0, err) < 0)
        return -1;
    if (fill_stock_copy(st, d.work, &none, by, err) < 0 || edit_unit(d.work, ed, by, err) < 0
        || outdir_commit(&d, 0, NULL, err) < 0) {
        outdir_abort(&d, outdir_remove_flat);
        return -1;
    }
    return 0;
}

int stock_write_copy(const Stock *st, const char *dir, const struct EffectSet *set, const char *by, EdError *err)
{
    OutDir d; /* a new or empty dir: the rename refuses one that was filled meanwhile */
    if (outdir_begin(&d, dir, "tmp", 0, err) < 0)
        return -1;
    if (fill_stock_copy(st, d.work, set, by, err) < 0 || outdir_commit(&d, 0, NULL, err) < 0) {
        outdir_abort(&d, outdir_remove_flat);
        return -1;
    }
    return 0;
}
