#include "stock.h"

#include "csv.h"
#include "fnv.h"
#include "effects.h"
#include "inifile.h"
#include "line.h"
#include "textcol.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int effect_cb(void *user, const char *key, const char *value, EdError *err)
{
    Stock *s = user;
    if (s->neffects >= STOCK_MAX_EFFECTS) {
        snprintf(err->msg, sizeof err->msg, "more than %d effects", STOCK_MAX_EFFECTS);
        return -1;
    }
    EffectInst inst;
    char why[256];
    if (effect_parse(key, value, &inst, why, sizeof why) < 0) {
        snprintf(err->msg, sizeof err->msg, "[effects] %s", why);
        return -1;
    }
    StockEffect *e = &s->effects[s->neffects++];
    ed_strlcpy(e->key, key, sizeof e->key);
    ed_strlcpy(e->value, value, sizeof e->value);
    return 0;
}

static int traction_rows(void *ctx, CsvReader *r, const char *path, EdError *err)
{
    Stock *s = ctx;
    static const char *const cols[] = {"speed_kmh", "n1", "n2", "n3", "n4", "n5", "n6"};
    int idx[7], rc, last_row = 0;
    if (csv_require(r, cols, idx, 7, err) < 0)
        return -1;
    while ((rc = csv_next(r, err)) == 1) {
        last_row = csv_line(r);
        if (s->nte >= STOCK_MAX_TE)
            return ed_fail(err, path, csv_line(r), "more than %d rows", STOCK_MAX_TE);
        double v;
        if (csv_number(r, idx[0], &v, err) < 0)
            return -1;
        if (s->nte == 0 && v != 0)
            return ed_fail(err, path, csv_line(r), "the first row must be at speed_kmh 0, not %g", v);
        if (s->nte > 0 && v <= s->te_speed_kmh[s->nte - 1])
            return ed_fail(err, path, csv_line(r), "speed_kmh %g is not above the previous row's %g", v,
                           s->te_speed_kmh[s->nte - 1]);
        if (v > 1000)
            return ed_fail(err, path, csv_line(r), "speed_kmh %g is not plausible", v);
        s->te_speed_kmh[s->nte] = v;
        for (int n = 1; n <= STOCK_NOTCHES; n++) {
            double f;
            if (csv_number(r, idx[n], &f, err) < 0)
                return -1;
            if (f < 0 || f > 5000)
                return ed_fail(err, path, csv_line(r), "effort n%d = %g kN is outside 0 … 5000 kN", n, f);
            if (n > 1 && f < s->te_kN[n - 1][s->nte])
                return ed_fail(err, path, csv_line(r), "notch %d gives less effort (%g kN) than notch %d (%g kN)", n, f,
                               n - 1, s->te_kN[n - 1][s->nte]);
            s->te_kN[n][s->nte] = f;
        }
        s->nte++;
    }
    if (rc < 0)
        return -1;
    if (s->nte < 2)
        return ed_fail(err, path, csv_line(r), "at least two rows are needed (speed 0 and one more)");
    /* beyond its last row the table would be held flat: it must cover every speed the unit runs at */
    if (s->te_speed_kmh[s->nte - 1] < s->max_speed_kmh)
        return ed_fail(err, path, last_row, "the table stops at speed_kmh %g: it must reach the unit's max_speed_kmh %g",
                       s->te_speed_kmh[s->nte - 1], s->max_speed_kmh);
    return 0;
}

static int fuel_rows(void *ctx, CsvReader *r, const char *path, EdError *err)
{
    Stock *s = ctx;
    static const char *const cols[] = {"gear", "notch", "rpm", "rpm_per_kmh", "l_per_h", "l_per_h_per_rpm"};
    int idx[6], rc;
    int seen[STOCK_GEARS][STOCK_NOTCHES + 1];
    memset(seen, 0, sizeof seen);
    if (csv_require(r, cols, idx, 6, err) < 0)
        return -1;
    while ((rc = csv_next(r, err)) == 1) {
        double v[6];
        for (int i = 0; i < 6; i++)
            if (csv_number(r, idx[i], &v[i], err) < 0)
                return -1;
        if (v[0] != 1 && v[0] != 2)
            return ed_fail(err, path, csv_line(r), "gear must be 1 or 2, not %g", v[0]);
        if (v[1] != floor(v[1]) || v[1] < 0 || v[1] > STOCK_NOTCHES)
            return ed_fail(err, path, csv_line(r), "notch must be a whole number 0 … %d, not %g", STOCK_NOTCHES, v[1]);
        int g = (int)v[0] - 1, n = (int)v[1];
        if (seen[g][n])
            return ed_fail(err, path, csv_line(r), "gear %d notch %d appears twice", g + 1, n);
        seen[g][n] = 1;
        /* check the flows at the ends of a plausible speed range: never negative */
        for (double kmh = 0; kmh <= 200; kmh += 200) {
            double rpm = v[2] + v[3] * kmh;
            double lph = v[4] + v[5] * rpm;
            if (rpm < 0 || rpm > 10000 || lph < 0 || lph > 2000)
                return ed_fail(err, path, csv_line(r), "gear %d notch %d gives %g rpm and %g l/h at %g km/h: not plausible",
                               g + 1, n, rpm, lph, kmh);
        }
        s->rpm0[g][n] = v[2];
        s->rpm_per_kmh[g][n] = v[3];
        s->lph0[g][n] = v[4];
        s->lph_per_rpm[g][n] = v[5];
    }
    if (rc < 0)
        return -1;
    for (int g = 0; g < STOCK_GEARS; g++)
        for (int n = 0; n <= STOCK_NOTCHES; n++)
            if (!seen[g][n])
                return ed_fail(err, path, csv_line(r), "no row for gear %d notch %d", g + 1, n);
    return 0;
}

int stock_load(Stock *s, const char *dir, EdError *err)
{
    memset(s, 0, sizeof *s);
    char path[ED_ERR_FILE];
    ed_strlcpy(s->dir, dir, sizeof s->dir);
    if (ed_dir_id(dir, s->id, sizeof s->id, "stock", err) < 0)
        return -1;
    double engines = 0;
    IniKey keys[] = {
        {"unit", "name", INI_STR, s->name, sizeof s->name, 1, 1, 0, 0},
        {"unit", "mass_t", INI_NUM, &s->mass_t, 0, 1, 1, 100000, 0},
        {"unit", "tare_t", INI_NUM, &s->tare_t, 0, 1, 1, 100000, 0},
        {"unit", "rotating_mass_t", INI_NUM, &s->rotating_mass_t, 0, 1, 0, 100000, 0},
        {"unit", "length_m", INI_NUM, &s->length_m, 0, 1, 1, 5000, 0},
        {"unit", "max_speed_kmh", INI_NUM, &s->max_speed_kmh, 0, 1, 1, 500, 0},
        {"unit", "engines", INI_NUM, &engines, 0, 1, 1, 64, 0},
        {"resistance", "a_kN", INI_NUM, &s->a_kN, 0, 1, 0, 1000, 0},
        {"resistance", "b_kN_per_kmh", INI_NUM, &s->b_kN_per_kmh, 0, 1, 0, 100, 0},
        {"resistance", "c_kN_per_kmh2", INI_NUM, &s->c_kN_per_kmh2, 0, 1, 0, 10, 0},
        {"transmission", "gear2_from_kmh", INI_NUM, &s->gear2_from_kmh, 0, 1, 0, 500, 0},
        {"brake", "max_kN", INI_NUM, &s->brake_max_kN, 0, 1, 0.001, 100000, 0},
        {"brake", "max_position", INI_NUM, &s->brake_max_position, 0, 1, 0.5, 100, 0},
        {"fuel", "co2_kg_per_l", INI_NUM, &s->co2_kg_per_l, 0, 1, 0, 10, 0},
        {"fuel", "price_per_l", INI_NUM, &s->price_per_l, 0, 1, 0, 1000, 0},
        {"limits", "max_accel_ms2", INI_NUM, &s->max_accel_ms2, 0, 0, 0.01, 10, 0},
        {"limits", "max_decel_ms2", INI_NUM, &s->max_decel_ms2, 0, 0, 0.01, 10, 0},
    };
    int nkeys = (int)(sizeof keys / sizeof keys[0]);
    if (ed_path(path, sizeof path, dir, "unit.ini") < 0) {
        ed_fail(err, dir, 0, "path too long");
        goto fail;
    }
    if (ini_load(path, keys, nkeys, "effects", effect_cb, s, err) < 0)
        goto fail;
    if (engines != floor(engines)) {
        ed_fail(err, path, ini_key_line(keys, nkeys, "unit", "engines"), "[unit] engines must be a whole number, not %g", engines);
        goto fail;
    }
    s->engines = (int)engines;
    if (s->tare_t > s->mass_t) {
        ed_fail(err, path, ini_key_line(keys, nkeys, "unit", "tare_t"), "[unit] tare_t %g is above mass_t %g", s->tare_t, s->mass_t);
        goto fail;
    }
    /* a train at rest in second gear would stay there (it shifts down only below gear2_from_kmh
     * minus the hysteresis) and second gear's effort F(gear2)·gear2/v is unbounded at rest */
    if (s->gear2_from_kmh > 0 && s->gear2_from_kmh <= STOCK_GEAR_HYST_KMH) {
        ed_fail(err, path, ini_key_line(keys, nkeys, "transmission", "gear2_from_kmh"),
                "[transmission] gear2_from_kmh %g must be 0 (second gear throughout) or above %g km/h (the down-shift "
                "hysteresis): else a train at rest stays in second gear", s->gear2_from_kmh, STOCK_GEAR_HYST_KMH);
        goto fail;
    }
    static const char *const files[] = {"unit.ini", "traction.csv", "fuel.csv"};
    s->legacy_hash = ed_hash_files(dir, files, 3, NULL);
    ed_path(path, sizeof path, dir, "traction.csv");
    if (csv_read_with(path, traction_rows, s, err) < 0)
        goto fail;
    ed_path(path, sizeof path, dir, "fuel.csv");
    if (csv_read_with(path, fuel_rows, s, err) < 0)
        goto fail;
    static const char *const c_traction[] = {"speed_kmh", "n1", "n2", "n3", "n4", "n5", "n6"},
                             *const c_fuel[] = {"gear", "notch", "rpm", "rpm_per_kmh", "l_per_h", "l_per_h_per_rpm"};
    static const EdHashPart hp[] = {{"unit.ini", NULL, 0, 0}, {"traction.csv", c_traction, 7, 0}, {"fuel.csv", c_fuel, 6, 0}};
    if (ed_hash_parsed(dir, hp, 3, &s->hash, err) < 0)
        goto fail;
    return 0;
fail:
    memset(s, 0, sizeof *s);
    return -1;
}

double stock_effort_kN(const Stock *s, int notch, double v_kmh)
{
    if (notch <= 0)
        return 0;
    if (notch > STOCK_NOTCHES)
        notch = STOCK_NOTCHES;
    const double *f = s->te_kN[notch];
    const double *v = s->te_speed_kmh;
    int n = s->nte;
    if (v_kmh <= 0)
        return f[0];
    if (v_kmh >= v[n - 1])
        return f[n - 1];
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (v[mid] <= v_kmh)
            lo = mid;
        else
            hi = mid;
    }
    return f[lo] + (f[hi] - f[lo]) * (v_kmh - v[lo]) / (v[hi] - v[lo]);
}

int stock_gear(const Stock *s, double v_kmh) { return v_kmh >= s->gear2_from_kmh ? 2 : 1; }

int stock_gear_after(const Stock *s, int gear, double v_kmh)
{
    if (v_kmh >= s->gear2_from_kmh)
        return 2;
    return v_kmh < s->gear2_from_kmh - STOCK_GEAR_HYST_KMH ? 1 : gear;
}

double stock_rpm_in(const Stock *s, int gear, int notch, double v_kmh)
{
    if (notch < 0)
        notch = 0;
    int g = gear == 2;
    return s->rpm0[g][notch] + s->rpm_per_kmh[g][notch] * v_kmh;
}

void stock_fuel_line(const Stock *s, int gear, int notch, double *lph_0, double *lph_per_kmh)
{
    if (notch < 0)
        notch = 0;
    int g = gear == 2;
    double q = s->lph_per_rpm[g][notch];
    /* l/h = lph0 + lph_per_rpm · rpm, rpm = rpm0 + rpm_per_kmh · v */
    *lph_0 = s->lph0[g][notch] + q * s->rpm0[g][notch];
    *lph_per_kmh = q * s->rpm_per_kmh[g][notch];
}

double stock_fuel_lph_in(const Stock *s, int gear, int notch, double v_kmh)
{
    double a, b;
    stock_fuel_line(s, gear, notch, &a, &b);
    return a + b * v_kmh;
}

double stock_rpm(const Stock *s, int notch, double v_kmh)
{
    return stock_rpm_in(s, stock_gear(s, v_kmh), notch, v_kmh);
}

double stock_fuel_lph(const Stock *s, int notch, double v_kmh)
{
    return stock_fuel_lph_in(s, stock_gear(s, v_kmh), notch, v_kmh);
}
