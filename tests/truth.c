/* truth.c — the workbench tests' "real train": see truth.h.
 *
 * Physics per mass point k (m_k = m/n, at head − (k+½)·L/n):
 *   resistance  m_k·g·i_k + A/n + B·v/n + (C/n)·T_f·v_air·|v_air| + m_k·c_curve(R_k)·s
 *               + starting (max(2·Röckl(R_k), min) fading to 0 at fade, Rangelov)
 *   v_air = v + w·cos(from − heading_k) outside tunnels (wind from ahead adds)
 *   effort      TE(notch, v)·share, ≤ µ·m·g·powered; brake ≤ µ·m·g
 *   inertia     m + rotating mass of the stock (payload adds no rotating mass)
 *   curve law   c_curve is one of the model's formulas, or TRUTH_CURVE_POW15, a law it has not
 * Integrated in time with Heun's rule at dt; a stop is resolved when v would cross 0.
 */
#include "truth.h"

#include "../src/effects.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define G 9.80665

const char *const truth_case_names[] = {"none", "curve", "tunnel", "wind", "mass", "traction",
                                        "davis", "starting", "adhesion", NULL};

/* Specific curve resistance (N/kg) of the truth's law at radius R. */
static double truth_curve_N_per_kg(int formula, double R)
{
    if (formula != TRUTH_CURVE_POW15)
        return curve_specific_N_per_kg(formula, R);
    return R > 0 ? 0.6 * pow(1000.0 / R, 1.5) * G / 1000.0 : 0; /* 0.6·(1000/R)^1.5 kg/t */
}

void truth_hidden_none(TruthHidden *h)
{
    memset(h, 0, sizeof *h);
    h->mass_t = NAN;
    h->traction_share = 1.0;
    h->davis_scale[0] = h->davis_scale[1] = h->davis_scale[2] = 1.0;
    h->curve_formula = 6;
    h->tunnel_factor = 1.0;
    h->starting_fade_kmh = 10.0;
    h->powered_share = 0.667;
    h->fuel_scale = 1.0;
    h->fuel_scale_from_notch = 4;
    h->derate_from_m = 600.0;
}

void truth_options_default(TruthOptions *o)
{
    memset(o, 0, sizeof *o);
    o->dt_s = 0.02;
    o->nmass = 12;
    o->sigma_v_kmh = 0.4;
    o->sigma_km_m = 1.5;
    o->seed = 1;
    o->dwell_s = 30.0;
    o->with_fuel = 1;
}

/* The hidden truths of the test cases, one place. */
static int truth_case_one(const char *name, const Stock *st, TruthHidden *h)
{
    if (!strcmp(name, "none"))
        return 0;
    if (!strcmp(name, "curve")) {
        h->curve_formula = 6; /* Röckl, as Rangelov calibrates */
        h->curve_scale = 1.0;
    } else if (!strcmp(name, "curvelaw")) {
        h->curve_formula = TRUTH_CURVE_POW15; /* steeper than every k/R: 3.65 kg/t at 300 m (Röckl 2.65) */
        h->curve_scale = 1.0;
    } else if (!strcmp(name, "tunnel")) {
        h->tunnel_factor = 2.0;
    } else if (!strcmp(name, "wind")) {
        h->wind_kmh = 30.0;
        h->wind_from_deg = 45.0;
    } else if (!strcmp(name, "mass")) {
        h->mass_t = st->mass_t + 25.0; /* a full load */
    } else if (!strcmp(name, "traction")) {
        h->traction_share = 0.75; /* one engine of four out */
    } else if (!strcmp(name, "davis")) {
        h->davis_scale[0] = h->davis_scale[1] = h->davis_scale[2] = 1.3;
    } else if (!strcmp(name, "starting")) {
        h->starting_min_kg_per_t = 10.0; /* old stock on a frosty morning (Rangelov: raise the minimum then) */
    } else if (!strcmp(name, "adhesion")) {
        h->mu = 0.09;
    } else if (!strcmp(name, "fuel")) {
        h->fuel_scale = 1.065; /* injector wear: 6.5 % more at notches 4–6 */
        h->fuel_scale_from_notch = 4;
    } else if (!strcmp(name, "aux")) {
        h->aux_kw = 40.0; /* air conditioning on a hot day */
    } else if (!strcmp(name, "derate")) {
        h->derate_pct_per_100m = 4.0;
        h->derate_from_m = 600.0;
    } else if (!strcmp(name, "localres")) {
        h->localres_kg_per_t = 4.0; /* a stretch of poor track */
        h->localres_from_km = NAN;  /* resolved on the line: 3 km from 40 % of its length */
    } else if (!strcmp(name, "lowadh")) {
        h->lowadh_mu = 0.06; /* leaf fall */
        h->lowadh_from_km = NAN;
        h->lowadh_to_km = NAN;
    } else {
        return -1;
    }
    return 0;
}

/* "a+b": both hidden at once (issue 14 part B: two effects), each as its own case has it. */
int truth_case(const char *name, const Stock *st, TruthHidden *h)
{
    truth_hidden_none(h);
    char buf[64];
    if (strlen(name) >= sizeof buf)
        return -1;
    strcpy(buf, name);
    char *save = NULL;
    for (char *t = strtok_r(buf, "+", &save); t; t = strtok_r(NULL, "+", &save))
        if (truth_case_one(t, st, h) < 0)
            return -1;
    return 0;
}

double truth_case_value(const char *name, const Stock *st, const char **key)
{
    TruthHidden h;
    *key = "";
    if (truth_case(name, st, &h) < 0)
        return NAN;
    if (!strcmp(name, "curve")) return *key = "scale", h.curve_scale;
    if (!strcmp(name, "tunnel")) return *key = "factor", h.tunnel_factor;
    if (!strcmp(name, "wind")) return *key = "speed_kmh", h.wind_kmh;
    if (!strcmp(name, "mass")) return *key = "mass_t", h.mass_t;
    if (!strcmp(name, "traction")) return *key = "share", h.traction_share;
    if (!strcmp(name, "davis")) return *key = "c_kN_per_kmh2", h.davis_scale[2] * st->c_kN_per_kmh2;
    if (!strcmp(name, "starting")) return *key = "min_kg_per_t", h.starting_min_kg_per_t;
    if (!strcmp(name, "adhesion")) return *key = "mu", h.mu;
    if (!strcmp(name, "fuel")) return *key = "scale", h.fuel_scale;
    if (!strcmp(name, "aux")) return *key = "kw", h.aux_kw;
    if (!strcmp(name, "derate")) return *key = "pct_per_100m", h.derate_pct_per_100m;
    if (!strcmp(name, "lowadh")) return *key = "mu", h.lowadh_mu;
    if (!strcmp(name, "localres")) return *key = "kg_per_t", h.localres_kg_per_t;
    return NAN;
}

/* ---- random numbers: xorshift64*, Box–Muller ---- */

typedef struct Rng { unsigned long long s; int has; double spare; } Rng;

static double rng_u(Rng *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return ((r->s * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static double rng_gauss(Rng *r)
{
    if (r->has) {
        r->has = 0;
        return r->spare;
    }
    double u1 = rng_u(r), u2 = rng_u(r);
    if (u1 < 1e-300)
        u1 = 1e-300;
    double rad = sqrt(-2.0 * log(u1));
    r->spare = rad * sin(2 * M_PI * u2);
    r->has = 1;
    return rad * cos(2 * M_PI * u2);
}

/* ---- the train ---- */

typedef struct Train {
    const Line *l;
    const Stock *st;
    const TruthHidden *h;
    int    n;
    double L, m, m_inertia, A, B, C; /* SI, v in m/s */
    double share, te_cap, fb_cap;
    int    gear;   /* the transmission's gear, 1 or 2: the one moving part of the train's set-up */
    double peak_W[STOCK_NOTCHES + 1]; /* each notch's peak wheel power over traction.csv's rows (aux) */
    double lowadh_from_m, lowadh_to_m;
    double localres_from_km, localres_to_km;
} Train;

/* Tractive effort (N) of notch n at v in the train's gear (stock/592/README.md, "Gears"): up
 * at gear2_from_kmh, down STOCK_GEAR_HYST_KMH below it; held in second gear below the shift
 * speed, the transmission passes second gear's power at the shift speed. */
static double effort_N(const Train *tr, int n, double v)
{
    double vk = v * 3.6, g2 = tr->st->gear2_from_kmh;
    if (tr->gear == 2 && vk < g2)
        return stock_effort_kN(tr->st, n, g2) * 1000.0 * g2 / vk;
    return stock_effort_kN(tr->st, n, vk) * 1000.0;
}

static void shift(Train *tr, double v)
{
    double vk = v * 3.6, g2 = tr->st->gear2_from_kmh;
    tr->gear = vk >= g2 ? 2 : vk < g2 - STOCK_GEAR_HYST_KMH ? 1 : tr->gear;
}

static double grade_at(const Line *l, double x_m)
{
    double km = x_m / 1000.0; /* the line is level beyond its ends (line_altitude_m clamps) */
    return (line_altitude_m(l, km + 0.005) - line_altitude_m(l, km - 0.005)) / 10.0;
}

/* Net force (N) at head x, speed v, control notch; *static_hold set when at rest and
 * the effort does not overcome the resistance at v = 0. */
static double net_force(const Train *tr, double x, double v, double notch, double *resist_out)
{
    const TruthHidden *h = tr->h;
    double te = 0, fb = 0;
    int slippery = h->lowadh_mu > 0 && x >= tr->lowadh_from_m && x < tr->lowadh_to_m;
    if (notch > 0) {
        int n = (int)(notch + 0.5);
        te = effort_N(tr, n, v) * tr->share;
        if (h->aux_kw > 0) /* the engines give the hotel load first */
            te *= fmax(0.0, 1.0 - h->aux_kw * 1000.0 / tr->peak_W[n]);
        double above = line_altitude_m(tr->l, x / 1000.0) - h->derate_from_m;
        if (h->derate_pct_per_100m > 0 && above > 0)
            te *= fmax(0.0, 1.0 - h->derate_pct_per_100m * above / 1e4);
        if (te > tr->te_cap)
            te = tr->te_cap;
        if (slippery && te > h->lowadh_mu * tr->m * G * h->powered_share)
            te = h->lowadh_mu * tr->m * G * h->powered_share;
    } else if (notch < 0) {
        double f = -notch / tr->st->brake_max_position;
        fb = (f > 1 ? 1 : f) * tr->st->brake_max_kN * 1000.0;
        if (fb > tr->fb_cap)
            fb = tr->fb_cap;
        if (slippery && fb > h->lowadh_mu * tr->m * G)
            fb = h->lowadh_mu * tr->m * G;
    }
    double mk = tr->m / tr->n;
    double r = tr->A + tr->B * v;
    double w = h->wind_kmh / 3.6;
    for (int k = 0; k < tr->n; k++) {
        double xk = x - (k + 0.5) * tr->L / tr->n;
        double km = xk / 1000.0;
        double R = line_radius_m(tr->l, km);
        int tun = line_in_tunnel(tr->l, km);
        double air = v;
        if (!tun && w > 0)
            air += w * cos((h->wind_from_deg - line_heading_deg(tr->l, km)) * (M_PI / 180.0));
        double aero = tr->C / tr->n * (tun ? h->tunnel_factor : 1.0) * air * fabs(air);
        double rk = mk * G * grade_at(tr->l, xk) + aero;
        if (h->curve_scale > 0 && R > 0)
            rk += h->curve_scale * mk * truth_curve_N_per_kg(h->curve_formula, R);
        if (h->localres_kg_per_t > 0 && km >= tr->localres_from_km && km < tr->localres_to_km)
            rk += mk * h->localres_kg_per_t * G / 1000.0;
        if (h->starting_min_kg_per_t > 0 && v * 3.6 < h->starting_fade_kmh) {
            double spec = 2.0 * curve_specific_N_per_kg(6, R);
            double fl = h->starting_min_kg_per_t * G / 1000.0;
            rk += mk * (spec > fl ? spec : fl) * (1.0 - v * 3.6 / h->starting_fade_kmh);
        }
        r += rk;
    }
    if (resist_out)
        *resist_out = r;
    return te - fb - r;
}

static void train_init(Train *tr, const Line *l, const Stock *st, const TruthHidden *h, int nmass)
{
    *tr = (Train){.l = l, .st = st, .h = h, .n = nmass < 10 ? 10 : nmass, .L = st->length_m, .gear = 1};
    tr->m = (isnan(h->mass_t) ? st->mass_t : h->mass_t) * 1000.0;
    tr->m_inertia = tr->m + st->rotating_mass_t * 1000.0;
    tr->A = st->a_kN * 1000.0 * h->davis_scale[0];
    tr->B = st->b_kN_per_kmh * 1000.0 * 3.6 * h->davis_scale[1];
    tr->C = st->c_kN_per_kmh2 * 1000.0 * 3.6 * 3.6 * h->davis_scale[2];
    tr->share = h->traction_share;
    tr->te_cap = h->mu > 0 ? h->mu * tr->m * G * h->powered_share : INFINITY;
    tr->fb_cap = h->mu > 0 ? h->mu * tr->m * G : INFINITY;
    for (int n = 1; n <= STOCK_NOTCHES; n++)
        for (int i = 0; i < st->nte; i++)
            tr->peak_W[n] = fmax(tr->peak_W[n], st->te_kN[n][i] * st->te_speed_kmh[i] / 3.6 * 1000.0);
    tr->lowadh_from_m = h->lowadh_from_km * 1000.0;
    tr->lowadh_to_m = h->lowadh_to_km * 1000.0;
    if (isnan(h->lowadh_from_km)) { /* the 2 km after the first intermediate stop */
        double a = l->length_km / 3;
        for (int i = 1; i + 1 < l->nstations; i++)
            if (l->stations[i].stop) {
                a = l->stations[i].km;
                break;
            }
        tr->lowadh_from_m = a * 1000.0;
        tr->lowadh_to_m = (a + 2.0) * 1000.0;
    }
    tr->localres_from_km = isnan(h->localres_from_km) ? floor(0.4 * l->length_km) : h->localres_from_km;
    tr->localres_to_km = tr->localres_from_km + 3.0;
}

double truth_localres_from_km(const Line *l, const Stock *st, const TruthHidden *h)
{
    Train tr;
    train_init(&tr, l, st, h, 10);
    return tr.localres_from_km;
}

double truth_lowadh_from_km(const Line *l, const Stock *st, const TruthHidden *h)
{
    Train tr;
    train_init(&tr, l, st, h, 10);
    return tr.lowadh_from_m / 1000.0;
}

/* One Heun step of dt with notch: a train at rest leaves only when the effort beats the
 * resistance at v = 0; a stop is resolved when v would cross 0 without traction. */
static void train_step(Train *tr, double *x, double *v, int *at_rest, double notch, double dt)
{
    if (*at_rest) {
        if (notch > 0 && net_force(tr, *x, 0, notch, NULL) > 0)
            *at_rest = 0;
        else
            return;
    }
    double a0 = net_force(tr, *x, *v, notch, NULL) / tr->m_inertia;
    double v1 = *v + a0 * dt;
    if (v1 <= 0 && notch <= 0) {
        *x += 0.5 * *v * (*v / -a0 < dt ? *v / -a0 : dt);
        *v = 0;
        *at_rest = 1;
        return;
    }
    if (v1 < 0)
        v1 = 0;
    double a1 = net_force(tr, *x + *v * dt, v1, notch, NULL) / tr->m_inertia;
    double vn = *v + 0.5 * (a0 + a1) * dt;
    if (vn <= 0 && notch <= 0) {
        *x += 0.5 * *v * dt;
        *v = 0;
        *at_rest = 1;
        return;
    }
    if (vn < 0)
        vn = 0;
    *x += 0.5 * (*v + vn) * dt;
    *v = vn;
    shift(tr, vn);
}

/* ---- the virtual driver: notch 6 to a target, coast, brake for limits and stops ---- */

/* Where the driver stops: the stations with a stop after the origin and, for the harsh
 * driver, signal stops between them. */
typedef struct Stop { double km, dwell_s; } Stop;

typedef struct Driver {
    double notch;
    int    powering;     /* hysteresis: 1 powering, 0 coasting */
    int    braking_stop; /* braking for the next stop */
    int    braking_limit; /* braking for a lower limit ahead */
    int    next_stop;    /* index into stops of the next stop */
    double depart_t;     /* at rest: leave at this time */
    const Stop *stops;
    int    nstops;
    int    harsh;        /* TRUTH_DRIVER_HARSH */
} Driver;

/* The data checks match a stop to a station within 0.3 km + 5 % of its km (wb_check.c): a
 * signal stop stays 0.4 km + 5 % further off, so it is a stop between stations to them. */
static int build_stops(const Line *l, const TruthOptions *o, Stop **out)
{
    int cap = 2 * l->nstations + (int)(l->length_km / 2.0) + 4, n = 0;
    Stop *s = malloc((size_t)cap * sizeof *s);
    if (!s)
        return -1;
    for (int i = 1; i < l->nstations; i++) {
        if (!l->stations[i].stop)
            continue;
        double a = n > 0 ? s[n - 1].km : l->stations[0].km, b = l->stations[i].km;
        if (o->driver == TRUTH_DRIVER_HARSH)
            for (double km = a + 3.0; km < b - 1.0 && n < cap - 1; km += 3.0)
                if (km - a > 0.7 + 0.05 * a && b - km > 0.7 + 0.05 * b)
                    s[n++] = (Stop){km, 15.0};
        s[n++] = (Stop){b, o->dwell_s};
    }
    *out = s;
    return n;
}

static double limit_over_train(const Line *l, double x, double L)
{
    double lim = 1e9;
    for (double s = 0; s <= L + 1e-9; s += 10.0) {
        double v = line_limit_kmh(l, (x - s) / 1000.0);
        if (v < lim)
            lim = v;
    }
    return lim;
}

static double brake_position(const Train *tr, double a_req)
{
    /* deceleration from the brake alone at −max, m/s² */
    double a_max = tr->st->brake_max_kN * 1000.0 / tr->m_inertia;
    double p = a_req / a_max * tr->st->brake_max_position;
    p = ceil(p * 2.0) / 2.0; /* in half steps */
    if (p < 0.5)
        p = 0.5;
    if (p > tr->st->brake_max_position)
        p = tr->st->brake_max_position;
    return -p;
}

static void drive(Driver *d, const Train *tr, double x, double v, double t, int at_rest)
{
    const Line *l = tr->l;
    double vk = v * 3.6;
    if (at_rest) {
        d->notch = t >= d->depart_t && d->next_stop < d->nstops ? 6 : -tr->st->brake_max_position;
        d->powering = 1;
        d->braking_stop = 0;
        return;
    }
    double lim = fmin(limit_over_train(l, x, tr->L), tr->st->max_speed_kmh); /* a real line may allow more */
    double vt = lim - (d->harsh ? 1.0 : 5.0), band = d->harsh ? 19.0 : 6.0;
    /* stop ahead (the harsh driver brakes late, at 5/6 of what the brake gives this train: 0.60
     * m/s² for the 592 at 135 t; a fixed 0.6 ran a heavier train past the terminus) */
    double a_brake = tr->st->brake_max_kN * 1000.0 / tr->m_inertia;
    double xs = d->stops[d->next_stop < d->nstops ? d->next_stop : d->nstops - 1].km * 1000.0;
    double ds = xs - x - 3.0;
    double a_stop = ds > 1.0 ? v * v / (2.0 * ds) : 2.0;
    if (d->braking_stop || a_stop >= (d->harsh ? 0.83 * a_brake : 0.45)) {
        d->braking_stop = 1;
        d->notch = a_stop < 0.05 && ds > 60 ? 0 : brake_position(tr, a_stop);
        return;
    }
    /* lower limits ahead within 2 km */
    double a_lim = 0;
    for (int i = 0; i < l->nlimits; i++) {
        double xl = l->limits[i].km * 1000.0;
        if (xl <= x || xl > x + 2000.0)
            continue;
        double vl = (l->limits[i].limit_kmh - 3.0) / 3.6;
        if (v > vl) {
            double a = (v * v - vl * vl) / (2.0 * (xl - x));
            if (a > a_lim)
                a_lim = a;
        }
    }
    /* brake for a lower limit ahead; once begun, hold on (no power) until under it */
    if (a_lim >= (d->harsh ? 0.5 : 0.35) || (d->braking_limit && a_lim > 0.02)) {
        d->braking_limit = 1;
        d->notch = a_lim >= 0.1 ? brake_position(tr, a_lim) : 0;
        d->powering = 0;
        return;
    }
    d->braking_limit = 0;
    if (vk > lim + 1.0) {
        d->notch = -1;
        d->powering = 0;
        return;
    }
    if (vk < vt - band)
        d->powering = 1;
    else if (vk >= vt)
        d->powering = 0;
    d->notch = d->powering ? 6 : 0;
}

/* ---- the run and the log ---- */

typedef struct Sample { double t, x, v, notch, fuel; } Sample;

static int write_log(const Line *l, const Stock *st, const TruthOptions *o, const Sample *s, int n, const char *path)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return -1;
    Rng rng = {o->seed * 0x9E3779B97F4A7C15ULL + 12345, 0, 0};
    fprintf(fp, "# measured run generated by tests/truth.c (virtual train, 1 Hz, noise %.2f km/h, %.1f m)\n",
            o->sigma_v_kmh, o->sigma_km_m);
    fprintf(fp, "# line = %s\n# stock = %s\n# driver = truth-virtual\n", o->line_id ? o->line_id : l->id,
            o->stock_id ? o->stock_id : st->id);
    fprintf(fp, o->with_fuel ? "time_s,km,speed_kmh,notch,fuel_l\n" : "time_s,km,speed_kmh,notch\n");
    int rows = 0;
    for (int i = 0; i < n; i++) {
        if (o->duration_s > 0 && s[i].t > o->duration_s)
            break; /* the recorder stopped */
        if (o->defects && i >= 600 && i < 612)
            continue; /* a gap of 12 s */
        double kscale = o->km_scale > 0 ? o->km_scale : 1.0, vscale = o->speed_scale > 0 ? o->speed_scale : 1.0;
        double km = s[i].x / 1000.0 * kscale + o->sigma_km_m * rng_gauss(&rng) / 1000.0;
        double v = s[i].v * 3.6 * vscale + o->sigma_v_kmh * rng_gauss(&rng);
        /* a late notch channel: the row at t carries the notch of t − lag */
        double notch = s[i - (o->notch_lag_s > 0 && i >= o->notch_lag_s ? o->notch_lag_s : 0)].notch;
        if (o->notch_lag_s > 0 && i < o->notch_lag_s)
            notch = s[0].notch;
        if (v < 0)
            v = 0;
        if (o->defects && i == 900)
            km += 0.8; /* a GPS jump */
        int reps = o->defects && (i == 300 || i == 301) ? 2 : 1;
        for (int r = 0; r < reps; r++) {
            if (o->with_fuel)
                fprintf(fp, "%.0f,%.5f,%.2f,%g,%.3f\n", s[i].t, km, v, notch, s[i].fuel);
            else
                fprintf(fp, "%.0f,%.5f,%.2f,%g\n", s[i].t, km, v, notch);
            rows++;
        }
    }
    return fclose(fp) == 0 ? rows : -1;
}

int truth_write_log(const Line *l, const Stock *st, const TruthHidden *h, const TruthOptions *o, const char *path)
{
    Train tr;
    train_init(&tr, l, st, h, o->nmass);
    double dt = o->dt_s > 0 && o->dt_s <= 0.05 ? o->dt_s : 0.02;
    int per_s = (int)floor(1.0 / dt + 0.5);
    dt = 1.0 / per_s;

    int cap = 4096, n = 0;
    Sample *s = malloc((size_t)cap * sizeof *s);
    if (!s)
        return -1;
    Stop *stops = NULL;
    int nstops = build_stops(l, o, &stops);
    if (nstops <= 0) {
        free(s);
        free(stops);
        return -1;
    }
    Driver d = {0, 1, 0, 0, 0, 5.0, stops, nstops, o->driver == TRUTH_DRIVER_HARSH};
    double x = 0, v = 0, t = 0, fuel = 0;
    int at_rest = 1, finished_at = -1, moved = 0;
    double end_x = l->length_km * 1000.0;
    for (long sec = 0; sec < 6L * 3600; sec++) {
        drive(&d, &tr, x, v, t, at_rest);
        if (n >= cap) {
            cap *= 2;
            Sample *q = realloc(s, (size_t)cap * sizeof *q);
            if (!q) {
                free(s);
                free(stops);
                return -1;
            }
            s = q;
        }
        s[n++] = (Sample){t, x, v, d.notch, fuel};
        if (finished_at >= 0 && sec >= finished_at + 5)
            break;
        for (int k = 0; k < per_s; k++) {
            double notch = d.notch;
            int tn = notch > 0 ? (int)(notch + 0.5) : 0;
            double lph = stock_fuel_lph_in(st, tr.gear, tn, v * 3.6) * st->engines * h->traction_share;
            if (tn >= h->fuel_scale_from_notch)
                lph *= h->fuel_scale;
            fuel += (lph + h->aux_kw * 0.25) / 3600.0 * dt;
            if (at_rest && notch > 0 && net_force(&tr, x, 0, notch, NULL) > 0)
                moved = 1;
            train_step(&tr, &x, &v, &at_rest, notch, dt);
        }
        t += 1.0;
        if (at_rest && moved && finished_at < 0 && d.next_stop < nstops) {
            moved = 0;
            /* at rest: a stop if near the next stop (or short of it: creep on) */
            double xs = stops[d.next_stop].km * 1000.0;
            if (fabs(x - xs) <= 200.0) {
                if (d.next_stop == nstops - 1)
                    finished_at = (int)sec;
                d.depart_t = t + stops[d.next_stop].dwell_s;
                d.next_stop++;
            } else {
                d.depart_t = t + 2.0;
            }
        }
        if (x >= end_x && finished_at < 0)
            finished_at = (int)sec;
    }
    int rows = write_log(l, st, o, s, n, path);
    free(s);
    free(stops);
    return rows;
}

/* ---- a driving script through the truth train ---- */

/* The lowest line limit over the train's length (head at x, tail at x − L) and the
 * stock's top speed, exact at the limit boundaries: a limit starting at the head's km
 * is in force. */
static double train_limit_kmh(const Train *tr, double x)
{
    const Line *l = tr->l;
    double a_km = (x - tr->L) / 1000.0, b_km = x / 1000.0;
    double lim = fmin(tr->st->max_speed_kmh, line_limit_kmh(l, a_km));
    for (int i = 0; i < l->nlimits; i++)
        if (l->limits[i].km > a_km && l->limits[i].km <= b_km + 1e-9 && l->limits[i].limit_kmh < lim)
            lim = l->limits[i].limit_kmh;
    return lim;
}

/* The script's control at (x, at rest, dwell served): rows whose km the head has reached
 * apply in order, and so do rows written at the km of the stop the train stands at (docs/formats.md:
 * such a row takes effect when the train leaves that stop, wherever it came to rest); a row
 * at the same km as the one before waits for rest and the dwell. */
static double script_notch(const ScriptRow *rows, int n, int *next, double notch, double x, int ready, double stop_km)
{
    while (*next < n) {
        const ScriptRow *r = &rows[*next];
        if (r->km > x / 1000.0 + 1e-9 && !(ready && fabs(r->km - stop_km) < 1e-6))
            break;
        if (*next > 0 && r->km == rows[*next - 1].km && !ready)
            break;
        notch = r->notch;
        (*next)++;
    }
    return notch;
}

static int next_stop_after(const Line *l, int i)
{
    for (i++; i < l->nstations && !l->stations[i].stop; i++)
        ;
    return i;
}

int truth_drive_script(const Line *l, const Stock *st, const ScriptRow *rows, int n, double dt_s, TruthDrive *out)
{
    TruthHidden h;
    truth_hidden_none(&h);
    /* the stock's [effects] the model runs with by default (the 592: curve r8, tunnel 2.0),
     * read through the registry's parser, their forces written here again */
    for (int i = 0; i < st->neffects; i++) {
        EffectInst e;
        char why[128];
        if (effect_parse(st->effects[i].key, st->effects[i].value, &e, why, sizeof why) < 0)
            return -1;
        if (!strcmp(e.def->name, "curve")) {
            h.curve_formula = (int)e.p[0];
            h.curve_scale = e.p[1];
        } else if (!strcmp(e.def->name, "tunnel")) {
            h.tunnel_factor = e.p[0];
        }
    }
    if (l->has_weather && l->nheadings > 0) { /* the line's [weather], as the CLI's default */
        h.wind_kmh = l->wind_kmh;
        h.wind_from_deg = l->wind_from_deg;
    }
    Train tr;
    train_init(&tr, l, st, &h, 12);
    double dt = dt_s > 0 && dt_s <= 0.1 ? dt_s : 0.05;
    memset(out, 0, sizeof *out);
    out->worst_excess_kmh = -INFINITY;
    const double t0 = l->stations[0].depart_s, end_x = l->length_km * 1000.0;
    double x = 0, v = 0, t = 0, notch = 0, dwell_until = 0;
    int at_rest = 1, next = 0, stop = next_stop_after(l, 0);
    double stop_km = -1; /* the stop the train stands at */
    /* past the terminus the line is level (line_altitude_m clamps): an overrun is judged as a stop */
    while (t < 6.0 * 3600 && stop < l->nstations && x < end_x + 150.0) {
        int ready = at_rest && t >= dwell_until;
        notch = script_notch(rows, n, &next, notch, x, ready, at_rest ? stop_km : -1);
        if (ready && notch <= 0 && (next >= n || rows[next].km > x / 1000.0 + 1e-9))
            break; /* at rest, nothing left that could move it: stopped short */
        int was_rest = at_rest;
        if (t >= dwell_until)
            train_step(&tr, &x, &v, &at_rest, notch, dt);
        t += dt;
        double excess = v * 3.6 - train_limit_kmh(&tr, x);
        if (!at_rest && excess > out->worst_excess_kmh) {
            out->worst_excess_kmh = excess;
            out->worst_km = x / 1000.0;
            out->worst_speed_kmh = v * 3.6;
            out->worst_limit_kmh = v * 3.6 - excess;
        }
        const LineStation *s = &l->stations[stop];
        double xs = s->km * 1000.0;
        if (at_rest && !was_rest && fabs(x - xs) <= 150.0) {
            out->stops_made++;
            stop_km = s->km;
            out->finished = stop == l->nstations - 1;
            double sched = (s->has_depart ? s->depart_s : s->arrive_s) - t0;
            dwell_until = fmax(t + 30.0, sched);
            stop = next_stop_after(l, stop);
        } else if (x > xs + 150.0) {
            out->stops_missed++;
            stop = next_stop_after(l, stop);
        }
    }
    out->time_s = t;
    return out->finished ? 0 : -1;
}
