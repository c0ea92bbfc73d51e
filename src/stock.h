/* stock.h — rolling stock loaded from stock/<id>/: masses, Davis resistance,
 * traction curves per notch, fuel tables per gear and notch, brake.
 * Units as in the names; speeds in km/h at this interface (the engine converts).
 */
#ifndef ED_STOCK_H
#define ED_STOCK_H

#include "err.h"

#define STOCK_NOTCHES   6   /* traction notches 1..6, 0 = idle */
#define STOCK_GEARS     2
#define STOCK_MAX_TE    256 /* rows in traction.csv */
#define STOCK_MAX_EFFECTS 16

typedef struct StockEffect {
    char key[32];
    char value[128];
} StockEffect;

typedef struct Stock {
    char   id[128], name[128], dir[ED_ERR_FILE];
    double mass_t, tare_t, rotating_mass_t, length_m, max_speed_kmh;
    int    engines;
    double a_kN, b_kN_per_kmh, c_kN_per_kmh2;
    double gear2_from_kmh;
    double brake_max_kN, brake_max_position;
    double co2_kg_per_l, price_per_l;
    /* [limits] (optional; TTOBench's max acceleration / deceleration, passenger comfort): the
     * engine caps traction so the train's acceleration, gravity in, is at most max_accel_ms2, and
     * the brake so its deceleration is at most max_decel_ms2; 0: no limit */
    double max_accel_ms2, max_decel_ms2;
    /* traction.csv: effort (kN, whole unit) at te_speed_kmh[i] for notch n in te_kN[n][i] */
    int    nte;
    double te_speed_kmh[STOCK_MAX_TE];
    double te_kN[STOCK_NOTCHES + 1][STOCK_MAX_TE]; /* row 0 unused (idle = no effort) */
    /* fuel.csv per engine, [gear-1][notch] */
    double rpm0[STOCK_GEARS][STOCK_NOTCHES + 1], rpm_per_kmh[STOCK_GEARS][STOCK_NOTCHES + 1];
    double lph0[STOCK_GEARS][STOCK_NOTCHES + 1], lph_per_rpm[STOCK_GEARS][STOCK_NOTCHES + 1];
    /* [effects] as written, validated at load by the effects registry */
    StockEffect effects[STOCK_MAX_EFFECTS];
    int    neffects;
    unsigned long long hash;        /* content hash of unit.ini, traction.csv, fuel.csv as parsed (ed_hash_parsed) */
    unsigned long long legacy_hash; /* hash of their raw bytes (ed_hash_files): what older versions stored */
} Stock;

/* Load the stock in directory dir. Returns 0, or -1 with err filled and *s zeroed. */
int stock_load(Stock *s, const char *dir, EdError *err);

/* Tractive effort in kN for notch 1..6 at speed v_kmh (linear between rows, the last
 * row's value above the table). Notch 0 gives 0. */
double stock_effort_kN(const Stock *s, int notch, double v_kmh);

/* Gear (1 or 2) at speed v_kmh: the automatic shift at gear2_from_kmh. */
int stock_gear(const Stock *s, double v_kmh);

/* The shift back to first gear happens this far below gear2_from_kmh (hysteresis: a train
 * holding the shift speed does not hunt between the gears). */
#define STOCK_GEAR_HYST_KMH 3.0

/* The gear after running at v_kmh in gear `gear` (1 or 2): up at gear2_from_kmh, down below
 * gear2_from_kmh - STOCK_GEAR_HYST_KMH, else unchanged. */
int stock_gear_after(const Stock *s, int gear, double v_kmh);

/* rpm and fuel (l/h, one engine) in a given gear (1 or 2). */
double stock_rpm_in(const Stock *s, int gear, int notch, double v_kmh);
double stock_fuel_lph_in(const Stock *s, int gear, int notch, double v_kmh);

/* fuel.csv's formula, its one home: fuel flow per engine in gear (1, 2) at notch (0 idle,
 * also when braking) is l/h = lph_0 + lph_per_kmh · v_kmh (from l/h = l_per_h +
 * l_per_h_per_rpm · rpm, rpm = rpm + rpm_per_kmh · v).  stock_fuel_lph_in evaluates it; the
 * engine's step takes its coefficients (sim.c build_fuel). */
void stock_fuel_line(const Stock *s, int gear, int notch, double *lph_0, double *lph_per_kmh);

/* Engine rpm and fuel flow per engine (l/h) at notch 0..6 and speed v_kmh. */
double stock_rpm(const Stock *s, int notch, double v_kmh);
double stock_fuel_lph(const Stock *s, int notch, double v_kmh);

/* Write a copy of stock st to the new directory dir (an empty one is replaced) with a line
 * NAME = PARAMS in unit.ini's [effects] for every effect of set; by: the command, for the
 * comment when the section is new.  Atomic (stock_write.c).  Returns 0 or -1 with err. */
struct EffectSet;
int stock_write_copy(const Stock *st, const char *dir, const struct EffectSet *set, const char *by, EdError *err);

/* A copy of stock st in the new directory dir (as stock_write_copy) with [unit] length_m and
 * [limits] max_accel_ms2 / max_decel_ms2 set from ed (a value 0: left as the stock has it, a
 * limit 0: none; the stock's own [limits] replaced), by: the comment above [limits]. */
typedef struct StockUnitEdit { double length_m, max_accel_ms2, max_decel_ms2; } StockUnitEdit;
int stock_write_unit(const Stock *st, const char *dir, const StockUnitEdit *ed, const char *by, EdError *err);

#endif
