#include "sim_internal.h"

#include "invariant.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define G 9.80665
#define KMH (1.0 / 3.6)

/* Sub-step control.  A first guess keeps a sub-step's change of v²/2 under SUB_TOL of
 * (v²/2 + E_FLOOR); the error control then halves a sub-step while the speed-dependent
 * acceleration changes across it by more than SUB_ATOL of (v²/2 + E_FLOOR) per metre of h,
 * never below H_MIN.  Chosen on the accuracy tests (tests/test_engine.c): Δx = 0.1 km within
 * 0.01 % of a 1 m run on valencia-cuenca, the peer cases within 0.15 % of their references,
 * the optimizer's grid convergence within 0.5 %. */
#define SUB_TOL  0.25
#define SUB_ATOL 0.05
#define E_FLOOR  2.0  /* J/kg: 2 m/s */
#define H_MIN    0.25 /* m */

void sim_options_default(SimOptions *o)
{
    memset(o, 0, sizeof *o);
    o->dx_km = 0.1;
    o->nx = 0;
    o->decel_alarm_ms2 = -0.5;
    o->min_dwell_s = 30.0;
    o->stop_tolerance_m = 150.0;
    o->late_tolerance_s = 0.0;
    o->overspeed_tolerance_kmh = 0.0;
}

int sim_options_stock_effects(SimOptions *o, const Stock *st, char *why, size_t n)
{
    for (int i = 0; i < st->neffects; i++) {
        EffectInst e;
        if (effect_parse(st->effects[i].key, st->effects[i].value, &e, why, n) < 0)
            return -1;
        effects_enable(&o->effects, &e);
    }
    return 0;
}

const char *sim_event_name(SimEventKind k)
{
    static const char *const names[] = {"overspeed", "decel", "timing", "late", "stop", "missed_stop", "depart", "stall"};
    return (unsigned)k <= EV_STALL ? names[k] : "?";
}

/* ---- route grid ---- */

static int build_cells(Model *m)
{
    const Line *l = m->line;
    int per_step = (int)ceil(m->dx_m / 10.0 - 1e-9);
    if (per_step < 1)
        per_step = 1;
    m->cells_per_step = per_step;
    m->cell_m = m->dx_m / per_step;
    m->inv_cell_m = 1.0 / m->cell_m;
    m->ncells = (int)ceil(m->length_m / m->cell_m - 1e-9);
    if (m->ncells < 1)
        m->ncells = 1;
    m->cells = calloc((size_t)m->ncells, sizeof *m->cells);
    m->alt_m = calloc((size_t)m->ncells + 1, sizeof *m->alt_m);
    if (!m->cells || !m->alt_m)
        return -1;
    /* a sweep along the line: the look-ups start where the last one found its row */
    LineCursor at = {0}, at_a = {0}, at_b = {0};
    for (int i = 0; i <= m->ncells; i++)
        m->alt_m[i] = line_altitude_m_at(l, fmin(i * m->cell_m, m->length_m) / 1000.0, &at);
    for (int i = 0; i < m->ncells; i++) {
        double a_km = i * m->cell_m / 1000.0;
        double b_km = fmin((i + 1) * m->cell_m, m->length_m) / 1000.0;
        double mid = 0.5 * (a_km + b_km);
        RouteCell *c = &m->cells[i];
        double len_m = (b_km - a_km) * 1000.0;
        c->grade = len_m > 0 ? (float)((m->alt_m[i + 1] - m->alt_m[i]) / len_m) : 0.0f;
        c->radius_m = (float)line_radius_m_at(l, mid, &at);
        c->tunnel = (unsigned char)line_in_tunnel_at(l, mid, &at);
        c->heading_deg = (float)line_heading_deg_at(l, mid, &at);
        double lim = fmin(line_limit_kmh_at(l, a_km, &at_a), line_limit_kmh_at(l, fmax(a_km, b_km - 1e-7), &at_b));
        c->limit_kmh = (float)lim;
    }
    /* the runs of equal line limit */
    int end = m->ncells;
    for (int i = m->ncells - 1; i >= 0; i--) {
        m->cells[i].limit_end = end;
        if (i > 0 && m->cells[i - 1].limit_kmh != m->cells[i].limit_kmh)
            end = i;
    }
    /* the limit a train whose head is in cell i must keep: the lowest over its length (one
     * cell of each run of the line limit in the window: the least is the same) */
    int back = (int)ceil(m->train_m / m->cell_m - 1e-9);
    for (int i = 0; i < m->ncells; i++) {
        double lim = m->stock->max_speed_kmh;
        for (int j = i - back > 0 ? i - back : 0; j <= i; j = m->cells[j].limit_end)
            if (m->cells[j].limit_kmh < lim)
                lim = m->cells[j].limit_kmh;
        m->cells[i].train_kmh = (float)lim;
    }
    end = m->ncells;
    for (int i = m->ncells - 1; i >= 0; i--) {
        m->cells[i].run_end = end;
        if (i > 0 && m->cells[i - 1].train_kmh != m->cells[i].train_kmh)
            end = i;
    }
    return 0;
}

static inline const RouteCell *cell_at(const Model *m, double x_m)
{
    unsigned i = (unsigned)(int)(x_m * m->inv_cell_m);
    if (i >= (unsigned)m->ncells) /* one test for both ends: negative wraps round */
        i = x_m < 0 ? 0 : (unsigned)m->ncells - 1;
    return &m->cells[i];
}

/* The route cell the head is in after a step (a head on a boundary is in the cell behind). */
static inline const RouteCell *head_cell(const Model *m, double x_m)
{
    return cell_at(m, x_m > 1e-6 ? x_m - 1e-6 : 0);
}


/* Altitude inside route cell i (0 <= i < ncells) at x_m, linear between its boundaries. */
static inline double alt_in_cell(const Model *m, int i, double x_m)
{
    return m->alt_m[i] + (m->alt_m[i + 1] - m->alt_m[i]) * ((x_m - i * m->cell_m) * m->inv_cell_m);
}

double model_altitude_m(const Model *m, double x_m)
{
    /* behind the origin the track is level at the origin's altitude, as line_altitude_m has it
     * (a mass point of a train standing at the origin lies there); the head never passes the end */
    if (x_m <= 0)
        return m->alt_m[0];
    if (x_m >= m->length_m)
        return m->alt_m[m->ncells];
    int i = (int)(x_m * m->inv_cell_m);
    return alt_in_cell(m, i < m->ncells ? i : m->ncells - 1, x_m);
}

/* As model_altitude_m, inline for the step: the ends and beyond go the long way. */
static inline double alt_at(const Model *m, double x_m)
{
    unsigned i = (unsigned)(int)(x_m * m->inv_cell_m);
    if (x_m <= 0 || i >= (unsigned)m->ncells)
        return model_altitude_m(m, x_m);
    return alt_in_cell(m, (int)i, x_m);
}

/* The mean of f over the nx mass points with the head at x_m (f inlined: a constant here). */
static inline __attribute__((always_inline)) double mass_mean(const Model *m, double x_m,
                                                              double (*f)(const Model *, double))
{
    double sum = 0;
    for (int k = 0; k < m->nx; k++)
        sum += f(m, x_m - m->mass_offset_m[k]);
    return sum / m->nx;
}

/* Mean altitude (m) of the nx mass points with the head at x_m. */
static double mean_alt_loop_m(const Model *m, double x_m)
{
    return mass_mean(m, x_m, model_altitude_m);
}

static inline __attribute__((always_inline)) double mean_alt_m(const Model *m, double x_m)
{
    return m->nx == 1 ? alt_at(m, x_m - m->mass_offset_m[0]) : mean_alt_loop_m(m, x_m);
}

/* Work of gravity per unit of effective mass (J/kg of m_eff) when the mean altitude of
 * the mass points goes from alt0 to alt1: exact for the route grid's altitudes, so
 * potential energy is conserved whatever the step. */
static inline double gravity_work(const Model *m, double alt0, double alt1)
{
    return -G * (alt1 - alt0) * m->tp.mass_kg * m->inv_m_eff;
}

/* traction.csv in the form the step uses: exact, O(1), per notch and whole km/h; from the
 * stock alone, so copies of a Sim (the workbench's probes) share it. */
static void build_traction(Model *m)
{
    const Stock *st = m->stock;
    const double *v = st->te_speed_kmh;
    int nk = (int)ceil(v[st->nte - 1]) + 1;
    TAB(m)->te_nk = nk < 1 ? 1 : nk > 512 ? 512 : nk;
    for (int k = 0; k < TAB(m)->te_nk; k++) {
        /* the rows bounding the cell: the segment is linear across it unless a row lies inside */
        int i = 0;
        while (i < st->nte && v[i] <= k)
            i++;
        /* the last cell runs on for ever: constant only when no row lies beyond its start */
        TAB(m)->te_split[k] = i < st->nte && (v[i] < k + 1 || k == TAB(m)->te_nk - 1);
        for (int n = 1; n <= STOCK_NOTCHES; n++) {
            struct TeCoef *c = &TAB(m)->te[n * TAB(m)->te_nk + k];
            const double *f = st->te_kN[n];
            if (i == 0 || i == st->nte) { /* outside the table: constant */
                c->a = f[i == 0 ? 0 : st->nte - 1] * 1000.0;
                c->b = 0;
            } else {
                double b = (f[i] - f[i - 1]) * 1000.0 / (v[i] - v[i - 1]);
                c->b = b;
                c->a = f[i - 1] * 1000.0 - b * v[i - 1];
            }
        }
    }
}

/* fuel.csv and the effects' shares in the form the step uses; rebuilt whenever the train
 * parameters change (model_tune). */
static void build_fuel(Model *m)
{
    const Stock *st = m->stock;
    const TrainParams *tp = &m->tp;
    /* traction: share and cap applied to the table's effort (cap / share: the same test) */
    TAB(m)->te_k = tp->traction_share * m->inv_m_eff;
    TAB(m)->te_cap = tp->traction_share > 0 ? tp->traction_cap_N / tp->traction_share : INFINITY;
    TAB(m)->gear2_ms = st->gear2_from_kmh * KMH;
    TAB(m)->gear1_ms = (st->gear2_from_kmh - STOCK_GEAR_HYST_KMH) * KMH;
    TAB(m)->gear2_kmh = st->gear2_from_kmh;
    for (int g = 0; g < STOCK_GEARS; g++)
        for (int n = 0; n <= STOCK_NOTCHES; n++) {
            /* fuel.csv's line per engine (stock_fuel_line), l/h against km/h, to the whole
             * unit's l/s against m/s */
            double a, b, k = tp->fuel_share * st->engines / 3600.0;
            stock_fuel_line(st, g + 1, n, &a, &b);
            TAB(m)->fuel_a[g][n] = a * k;
            TAB(m)->fuel_b[g][n] = b * 3.6 * k;
        }
}

/* Tractive effort (N, whole unit, before the traction share) of notch 1..6 at v_kmh >= 0:
 * traction.csv, linear between rows, the end rows' values outside the table. */
static inline double table_N(const Model *m, int notch, double v_kmh)
{
    int k = v_kmh < TAB(m)->te_nk - 1 ? (int)v_kmh : TAB(m)->te_nk - 1;
    if (TAB(m)->te_split[k])
        return stock_effort_kN(m->stock, notch, v_kmh) * 1000.0;
    const struct TeCoef *c = &TAB(m)->te[notch * TAB(m)->te_nk + k];
    return c->a + c->b * v_kmh;
}

/* Tractive effort (N) in gear `gear`: traction.csv, except in second gear below the shift
 * speed (after a down-shift is held off, stock_gear_after) where the transmission still
 * passes second gear's power at the shift speed: F = F(gear2_from)·gear2_from / v. */
static inline double traction_N(const Model *m, double band_kmh, int notch, double v_kmh)
{
    if (v_kmh < band_kmh) /* band_kmh: the shift speed in second gear, else 0 */
        return table_N(m, notch, TAB(m)->gear2_kmh) * TAB(m)->gear2_kmh / v_kmh;
    return table_N(m, notch, v_kmh);
}

/* ---- forces ---- */

/* One force model beyond the line's ends, for the step and for model_accel alike (issue 14):
 * a mass point behind km 0 or past the end is on level, straight track outside any tunnel,
 * as model_altitude_m has it (flat at the end's altitude); its heading is the end's (the
 * track runs straight on).  cell_at alone would carry the first cell's gradient and curve
 * backwards. */
static inline int off_line(const Model *m, double x_m)
{
    return x_m < 0 || x_m >= m->length_m;
}

/* Gradient of the cell a mass point at x_m is on: 0 off the line. */
static inline double grade_at(const Model *m, double x_m)
{
    return off_line(m, x_m) ? 0.0 : cell_at(m, x_m)->grade;
}

/* Mean gradient under the nx mass points with the head at x_m. */
static double mean_grade(const Model *m, double x_m)
{
    return mass_mean(m, x_m, grade_at);
}

/* The gradient's part of the resistance (N) with the head at x_m: each mass point on its cell. */
static inline __attribute__((always_inline)) double gravity_N(const Model *m, double x_m)
{
    return m->tp.mass_kg * G * (m->nx == 1 ? grade_at(m, x_m - m->mass_offset_m[0]) : mean_grade(m, x_m));
}

/* The per-mass effects' resistance (N): aerodynamic (wind, tunnel) and extra (curves, …). */
static double hooks_resist_N(const Model *m, double x_m, double v_ms)
{
    const TrainParams *tp = &m->tp;
    double mk = tp->mass_kg / m->nx, ck = tp->c_Ns2_per_m2 / m->nx, r = 0;
    for (int k = 0; k < m->nx; k++) {
        double xk = x_m - m->mass_offset_m[k];
        const RouteCell *c = cell_at(m, xk);
        int off = off_line(m, xk); /* level, straight, in the open; the end's heading */
        MassPoint p = {v_ms, mk, off ? 0.0 : c->radius_m, off ? 0 : c->tunnel, c->heading_deg, 1.0, v_ms, 0.0,
                       xk, alt_at(m, xk), grade_at(m, xk)};
        for (int h = 0; h < m->nhooks; h++)
            m->hooks[h]->def->at_mass(m->hooks[h]->p, tp, &p);
        r += ck * p.aero_factor * p.air_ms * fabs(p.air_ms) + p.extra_N;
    }
    return r;
}

/* The brake law: the share of the full brake (stock max_kN) commanded at brake position
 * p >= 0, linear up to max_position, held at 1 beyond (the step caps the force by the
 * train's brake_cap_N). */
static inline double brake_share(const Model *m, double p)
{
    double frac = p / m->stock->brake_max_position;
    return frac > 1 ? 1 : frac;
}

double sim_brake_share(const Sim *sim, double position)
{
    return position > 0 ? brake_share(&sim->m, position) : 0;
}

double sim_brake_N(const Sim *sim, double position)
{
    return sim_brake_share(sim, position) * sim->m.brake_max_N;
}

double sim_brake_position(const Sim *sim, double share)
{
    return share > 0 ? share * sim->m.stock->brake_max_position : 0;
}

/* The governor: traction cut at the stock's top speed, faded over the last 2 km/h. */
static inline double governor(const Model *m, double v_ms)
{
    double over = (m->v_top_ms - v_ms) * (3.6 / 2.0);
    return over >= 1 ? 1 : over > 0 ? over : 0;
}

/* The resistances but gravity (N) at speed v_ms with the head at x_m. */
static inline __attribute__((always_inline)) double resist_ng(const Model *m, double x_m, double v_ms)
{
    const TrainParams *tp = &m->tp;
    double r = tp->a_N + tp->b_Ns_per_m * v_ms;
    if (m->nhooks == 0) /* the common case, kept short */
        return r + tp->c_Ns2_per_m2 * v_ms * v_ms;
    return r + hooks_resist_N(m, x_m, v_ms);
}

/* accel_ng with effort hooks (effects.h at_effort): the effort of the whole train, where the
 * head is, through every hook, then the adhesion caps and the governor. */
static double accel_fx(const Model *m, double band_kmh, double x_m, double v_ms, double notch, double *effort_N,
                       double *resist_N)
{
    const TrainParams *tp = &m->tp;
    EffortPoint ep = {notch > 0 ? (int)(notch + 0.5) : notch < 0 ? -1 : 0, v_ms, x_m, alt_at(m, x_m),
                      m->nx == 1 ? grade_at(m, x_m - m->mass_offset_m[0]) : mean_grade(m, x_m), 0,
                      tp->traction_cap_N, tp->brake_cap_N};
    if (notch > 0)
        ep.traction_N = traction_N(m, band_kmh, ep.notch, v_ms * 3.6) * tp->traction_share;
    for (int h = 0; h < m->neffort; h++)
        m->effort_hooks[h]->def->at_effort(m->effort_hooks[h]->p, tp, &ep);
    double te = 0, fb = 0;
    if (notch > 0) {
        te = ep.traction_N < ep.traction_cap_N ? ep.traction_N : ep.traction_cap_N;
        te = te > 0 ? te * governor(m, v_ms) : 0;
    } else if (notch < 0) {
        fb = brake_share(m, -notch) * m->brake_max_N;
        if (fb > ep.brake_cap_N)
            fb = ep.brake_cap_N > 0 ? ep.brake_cap_N : 0;
    }
    double r = resist_ng(m, x_m, v_ms);
    if (m->limited) { /* the stock's comfort limits ([limits]): the whole acceleration, gravity in */
        double grav = tp->mass_kg * G * ep.grade, cap;
        if (m->accel_max_ms2 > 0 && te > 0 && te > (cap = m->accel_max_ms2 * m->m_eff_kg + r + grav))
            te = cap > 0 ? cap : 0;
        if (m->decel_max_ms2 > 0 && fb > 0 && fb > (cap = m->decel_max_ms2 * m->m_eff_kg - r - grav))
            fb = cap > 0 ? cap : 0;
    }
    *effort_N = te - fb;
    *resist_N = r;
    return (te - fb - r) * m->inv_m_eff;
}

/* Acceleration (m/s²) from every force but gravity, whose work the step takes exactly
 * from the altitudes; *effort_N gets traction − brake, *resist_N the other resistances. */
static inline __attribute__((always_inline)) double accel_ng(const Model *m, double band_kmh, double x_m,
                                                            double v_ms, double notch, double *effort_N,
                                                            double *resist_N)
{
    const TrainParams *tp = &m->tp;
    if (m->neffort || m->limited)
        return accel_fx(m, band_kmh, x_m, v_ms, notch, effort_N, resist_N);
    double te = 0, fb = 0; /* te before the traction share */
    if (notch > 0) {
        te = traction_N(m, band_kmh, (int)(notch + 0.5), v_ms * 3.6);
        if (te > TAB(m)->te_cap)
            te = TAB(m)->te_cap;
        te *= governor(m, v_ms); /* the governor cuts traction at the stock's top speed */
    } else if (notch < 0) {
        fb = brake_share(m, -notch) * m->brake_max_N;
        if (fb > tp->brake_cap_N) /* adhesion (an effect) */
            fb = tp->brake_cap_N;
    }
    double r = resist_ng(m, x_m, v_ms);
    *effort_N = te * tp->traction_share - fb;
    *resist_N = r;
    return te * TAB(m)->te_k - (fb + r) * m->inv_m_eff; /* the share and 1/m_eff in one factor */
}

double model_accel(const Model *m, double x_m, double v_ms, double notch, double *effort_N, double *resist_N)
{
    double eff, res;
    double grav = gravity_N(m, x_m);
    double a = accel_ng(m, 0, x_m, v_ms, notch, &eff, &res) - grav * m->inv_m_eff; /* the gear of the speed */
    if (effort_N)
        *effort_N = eff;
    if (resist_N)
        *resist_N = res + grav;
    return a;
}

/* Fuel flow of the whole unit (l/s) in gear (1, 2) and traction notch tn (0 idle, also
 * when braking). */
static double fuel_rate_fx(const Model *m, int gear, int tn, double v_ms, double power_W);

static inline double fuel_rate_lps(const Model *m, int gear, int tn, double v_ms, double power_W)
{
    if (m->nfuel)
        return fuel_rate_fx(m, gear, tn, v_ms, power_W);
    int g = gear == 2;
    return TAB(m)->fuel_a[g][tn] + TAB(m)->fuel_b[g][tn] * v_ms;
}

/* fuel_rate_lps through the fuel hooks (effects.h at_fuel); power_W the traction power at
 * the wheel over the step. */
static double fuel_rate_fx(const Model *m, int gear, int tn, double v_ms, double power_W)
{
    int g = gear == 2;
    FuelPoint fp = {gear, tn, v_ms, stock_rpm_in(m->stock, gear, tn, v_ms * 3.6), power_W > 0 ? power_W : 0,
                    TAB(m)->fuel_a[g][tn] + TAB(m)->fuel_b[g][tn] * v_ms};
    for (int h = 0; h < m->nfuel; h++)
        m->fuel_hooks[h]->def->at_fuel(m->fuel_hooks[h]->p, &m->tp, &fp);
    return fp.lps > 0 ? fp.lps : 0;
}

double model_fuel_lps(const Model *m, int gear, double notch, double v_ms, double power_W)
{
    int tn = notch > 0 ? (int)(notch + 0.5) : 0;
    if (tn > STOCK_NOTCHES)
        tn = STOCK_NOTCHES;
    return fuel_rate_lps(m, gear == 2 ? 2 : 1, tn, v_ms > 0 ? v_ms : 0, power_W);
}

/* The gear after running at v_ms (the stock's rule, stock_gear_after). */
static inline int gear_after(const Model *m, int gear, double v_ms)
{
    return stock_gear_after(m->stock, gear, v_ms * 3.6);
}

/* ---- integration over one step ---- */

typedef struct Crossing {
    int    station;
    double time_s, v_ms;
} Crossing;

typedef struct StepInfo {
    double   effort_N, resist_N; /* at the start of the step */
    Crossing cross[8];
    int      ncross;
} StepInfo;

/* Record the passing of station km between x0 and x0+h inside a sub-step with linear v². */
static void note_crossings(const Model *m, int first, double x0, double h, double e0, double e1, double t0,
                           double v0, StepInfo *info)
{
    const Line *l = m->line;
    if (!info || first >= l->nstations || l->stations[first].km * 1000.0 > x0 + h + 1e-9)
        return;
    for (int i = first; i < l->nstations && info->ncross < 8; i++) {
        double xs = l->stations[i].km * 1000.0;
        if (xs > x0 + h + 1e-9)
            break;
        if (xs <= x0 - 1e-9)
            continue;
        int dup = 0;
        for (int k = 0; k < info->ncross; k++)
            dup |= info->cross[k].station == i;
        if (dup)
            continue;
        double f = h > 0 ? (xs - x0) / h : 0;
        double es = e0 + (e1 - e0) * f;
        double vs = sqrt(fmax(2.0 * es, 0));
        double dt = (v0 + vs) > 0 ? 2.0 * (xs - x0) / (v0 + vs) : 0;
        info->cross[info->ncross++] = (Crossing){i, t0 + dt, vs};
    }
}

/* The grid: point k at k·Δx (the last at the line's end), on the boundary of route cell
 * k · cells_per_step. */
static inline double grid_x_m(const Model *m, long k)
{
    double g = (double)k * m->dx_m;
    return g > m->length_m ? m->length_m : g;
}

/* The mean altitude of the mass points with the head at grid point k (built once: sim_init). */
static inline double grid_alt(const Model *m, long k)
{
    return TAB(m)->grid_alt_m[k < TAB(m)->ngrid ? k : TAB(m)->ngrid];
}

/* How far the head may run: the line's end, or past it the end of the terminus's stop window
 * (a terminus that is a stop counts where the train comes to rest within the stop tolerance
 * of its km, beyond the end of the line too: the track runs on level there, off_line). */
static double overrun_end_m(const Model *m)
{
    const Line *l = m->line;
    if (l->nstations < 1 || !l->stations[l->nstations - 1].stop)
        return m->length_m;
    return fmax(m->length_m, TAB(m)->station_x_m[l->nstations - 1] + m->opt.stop_tolerance_m);
}

static inline double next_grid_m(const Model *m, double x_m)
{
    return grid_x_m(m, (long)(x_m * m->inv_dx + 1e-9) + 1); /* x_m >= 0: the cast is floor */
}

/* The integrator's running state over one step (advance): where the train is, v² and the force
 * there (carried from sub-step to sub-step), and what the step has burnt so far. */
typedef struct Walk {
    double x, v, t, w0;         /* m, m/s, s; w0 = v² */
    double fuel, energy;        /* l, J */
    int    gear;
    double band;                /* the shift speed while in second gear (traction_N) */
    double a0, eff, res, alt_x; /* the acceleration but gravity's, effort and resistance at x; altitude at x */
} Walk;

/* Where a step ends: the next grid point (k_end), the end of the stop window past the line's end,
 * or a control change before either (split: the step ends off the grid). */
typedef struct StepEnd {
    double x_end, alt_end;
    long   k_end;
    int    split;
} StepEnd;

/* Phase 1, the step's start: on the grid everything at x and at the next grid point is carried
 * from the step before (FSAL) or indexed; off it, the gear brought in line with the speed and
 * the rest computed. */
static inline __attribute__((always_inline)) void step_start(const Model *m, const SimState *s, double notch,
                                                             Walk *w, StepEnd *e)
{
    double x = s->x_m, v = s->v_ms;
    double eff, res; /* apart from *w: accel_ng's hooks (accel_fx) take their address */
    w->x = x;
    w->v = v;
    w->t = s->t_s;
    w->fuel = s->fuel_l;
    w->energy = s->energy_J;
    w->gear = s->gear;
    w->band = w->gear == 2 ? TAB(m)->gear2_kmh : 0;
    int on_grid = CARRY(s)->fsal_ok && CARRY(s)->fsal_x == x && CARRY(s)->fsal_v == v;
    if (on_grid) {
        w->w0 = CARRY(s)->fsal_w;
        w->alt_x = CARRY(s)->fsal_alt;
        e->x_end = CARRY(s)->fsal_next;
        e->alt_end = CARRY(s)->fsal_alt_next;
        e->k_end = CARRY(s)->fsal_k;
        if (CARRY(s)->fsal_notch == notch) {
            w->a0 = CARRY(s)->fsal_a;
            w->eff = CARRY(s)->fsal_eff;
            w->res = CARRY(s)->fsal_res;
        } else {
            w->a0 = accel_ng(m, w->band, x, v, notch, &eff, &res);
            w->eff = eff;
            w->res = res;
        }
    } else {
        w->gear = gear_after(m, w->gear, v); /* a state put at a speed (the DP, the workbench) brings its gear in line */
        w->band = w->gear == 2 ? TAB(m)->gear2_kmh : 0;
        w->w0 = v * v;
        w->alt_x = mean_alt_m(m, x);
        e->k_end = (long)(x * m->inv_dx + 1e-9) + 1; /* x >= 0: the cast is floor */
        e->x_end = grid_x_m(m, e->k_end);
        e->alt_end = grid_alt(m, e->k_end);
        w->a0 = accel_ng(m, w->band, x, v, notch, &eff, &res);
        w->eff = eff;
        w->res = res;
    }
}

/* Phase 2, the step's end: past the line's end, in the terminus's stop window (overrun_end_m),
 * steps of Δx on level track up to the window's end, off the grid; a control change before the
 * next grid point ends the step there. */
static inline __attribute__((always_inline)) void step_end(const Model *m, const Walk *w, double x_stop, StepEnd *e)
{
    double x = w->x;
    int overrun = e->x_end <= x + 1e-9 && x >= m->length_m - 1e-6;
    if (overrun) {
        e->x_end = fmin(x + m->dx_m, overrun_end_m(m));
        e->alt_end = mean_alt_m(m, e->x_end);
    }
    e->split = overrun || x_stop < e->x_end - 1e-9;
    if (e->split && x_stop < e->x_end - 1e-9) {
        e->x_end = x_stop;
        e->alt_end = mean_alt_m(m, e->x_end);
    }
}

/* One sub-step's predictor: its length h (a first guess keeping the change of v²/2 under
 * SUB_TOL of the scale), the altitude at x + h, gravity's work over it and the predicted change
 * of v²/2. */
typedef struct Sub {
    double h, alt1, gw, de, scale;
} Sub;

/* Phase 3a, the predictor over at most h_try towards x_end. */
static inline __attribute__((always_inline)) Sub substep_predict(const Model *m, const Walk *w, const StepEnd *e,
                                                                 double h_try)
{
    Sub u;
    u.h = e->x_end - w->x < h_try ? e->x_end - w->x : h_try;
    u.alt1 = u.h == e->x_end - w->x ? e->alt_end : mean_alt_m(m, w->x + u.h);
    u.gw = gravity_work(m, w->alt_x, u.alt1);
    u.de = w->a0 * u.h + u.gw; /* the predictor's change of v²/2 */
    u.scale = 0.5 * w->w0 + E_FLOOR;
    if (fabs(u.de) > SUB_TOL * u.scale && u.h > H_MIN) {
        u.h *= SUB_TOL * u.scale / fabs(u.de);
        if (u.h < H_MIN)
            u.h = H_MIN;
        u.alt1 = mean_alt_m(m, w->x + u.h);
        u.gw = gravity_work(m, w->alt_x, u.alt1);
        u.de = w->a0 * u.h + u.gw;
    }
    return u;
}

/* Phase 3b, the train comes to rest inside the sub-step: v² falls linearly to 0 at the stop
 * point; the walk ends there at rest. */
static inline __attribute__((always_inline)) SimStatus substep_rest(const Model *m, Walk *w, const Sub *u, double notch,
                                                                    int tn, int first, StepInfo *info)
{
    double e0 = 0.5 * w->w0;
    double af = u->de / u->h; /* the whole acceleration, gravity's mean over h */
    double a1f = model_accel(m, w->x + e0 / -af, 0.0, notch, NULL, NULL);
    double abar = 0.5 * (af + a1f);
    if (abar >= 0)
        abar = af;
    double sd = e0 / -abar;
    if (sd > u->h)
        sd = u->h;
    double v = w->v;
    double dt = v > 0 ? 2.0 * sd / v : 0;
    note_crossings(m, first, w->x, sd, e0, 0, w->t, v, info);
    w->fuel += fuel_rate_lps(m, w->gear, tn, 0.5 * v, w->eff * 0.5 * v) * dt;
    if (notch > 0 && w->eff > 0)
        w->energy += w->eff * sd;
    w->x += sd;
    w->t += dt;
    w->v = 0;
    w->w0 = 0;
    return notch > 0 ? SIM_STALLED : SIM_STOPPED;
}

/* Phase 3c, a sub-step taken to x + h at v² = w1: crossings, fuel, a gear shift (the force at
 * the sub-step's end is then the new gear's), and the end's state becomes the next start's. */
static inline __attribute__((always_inline)) void substep_take(const Model *m, Walk *w, const Sub *u, double w1,
                                                               double a1, double eff1, double res1, double notch,
                                                               int tn, int first, double x_station, StepInfo *info)
{
    double h = u->h, v = w->v;
    double v1 = sqrt(w1);
    double dt = 2.0 * h / (v + v1);
    if (w->x + h >= x_station - 1e-9)
        note_crossings(m, first, w->x, h, 0.5 * w->w0, 0.5 * w1, w->t, v, info);
    w->fuel += fuel_rate_lps(m, w->gear, tn, 0.5 * (v + v1), 0.25 * (w->eff + eff1) * (v + v1)) * dt;
    if (w->gear == 1 ? v1 >= TAB(m)->gear2_ms : v1 < TAB(m)->gear1_ms) {
        w->gear = 3 - w->gear;
        w->band = w->gear == 2 ? TAB(m)->gear2_kmh : 0;
        a1 = accel_ng(m, w->band, w->x + h, v1, notch, &eff1, &res1);
    }
    w->x += h;
    w->t += dt;
    w->v = v1;
    w->w0 = w1;
    w->alt_x = u->alt1;
    w->a0 = a1;
    w->eff = eff1;
    w->res = res1;
}

/* Phase 4, the step's end carried to the next step (FSAL) when it ended moving on the grid. */
static inline __attribute__((always_inline)) void step_carry(const Model *m, SimState *s, const Walk *w, double notch,
                                                             long k_end)
{
    CARRY(s)->fsal_ok = 1;
    CARRY(s)->fsal_x = w->x;
    CARRY(s)->fsal_v = w->v;
    CARRY(s)->fsal_w = w->w0;
    CARRY(s)->fsal_notch = notch;
    CARRY(s)->fsal_a = w->a0;
    CARRY(s)->fsal_eff = w->eff;
    CARRY(s)->fsal_res = w->res;
    CARRY(s)->fsal_alt = w->alt_x;
    CARRY(s)->fsal_k = k_end + 1;
    CARRY(s)->fsal_next = grid_x_m(m, k_end + 1);
    CARRY(s)->fsal_alt_next = grid_alt(m, k_end + 1);
}

/* Integrate from s->x_m to the next grid point under `notch`. Pure in the model; updates
 * *s's kinematics, time, fuel and energy only.  Each sub-step h: Heun on v² for every
 * force but gravity (predictor at x + h), the gradient's work exactly from the altitudes.
 * The step is bound by the latency of one chain (v² → predicted speed → force →
 * corrected v²), so everything else is kept off it: v² itself is carried from step to
 * step, with the force, the altitudes and the next grid point (PEC / FSAL).
 * Phases: the step's start (step_start) and end (step_end); at rest, whether the train leaves;
 * the sub-steps (substep_predict, the corrector with its error control here, substep_rest or
 * substep_take); the carry (step_carry) and the state written back. */
static inline __attribute__((always_inline)) SimStatus advance(const Model *m, SimState *s, double notch, StepInfo *info,
                                                              double x_stop)
{
    int tn = notch > 0 ? (int)(notch + 0.5) : 0; /* the traction notch; braking burns idle fuel */
    Walk w;
    StepEnd e;
    step_start(m, s, notch, &w, &e);
    step_end(m, &w, x_stop, &e);
    CARRY(s)->fsal_ok = 0;
    /* the gradient's resistance at x (N): for the row, and to know whether a train at rest leaves */
    double grav_x = w.v <= 0 ? gravity_N(m, w.x) : 0; /* the row adds it when read (fill_row) */
    if (info) {
        info->effort_N = w.eff;
        info->resist_N = w.res; /* gravity's part: fill_row */
        info->ncross = 0;
    }
    if (w.v <= 0 && (notch <= 0 || w.a0 - grav_x * m->inv_m_eff <= 0)) {
        s->at_rest = 1;
        return notch > 0 ? SIM_STALLED : SIM_NO_MOTION;
    }
    SimStatus st = SIM_MOVED;
    int first = s->next_station;
    /* crossings are looked for only in the sub-step that reaches the next station */
    double x_station = info ? TAB(m)->station_x_m[first] : INFINITY;
    double h_try = INFINITY;
    double eff1 = w.eff, res1 = w.res;
    while (w.x < e.x_end - 1e-9) {
        Sub u = substep_predict(m, &w, &e, h_try);
        double w1p = w.w0 + 2.0 * u.de;
        double a1 = 0, w1;
        if (w1p > 0) {
            /* the corrector: the part known before the predicted force, so that the chain
             * after it is one multiply-add */
            double wk = w.w0 + 2.0 * u.gw + u.h * w.a0;
            a1 = accel_ng(m, w.band, w.x + u.h, sqrt(w1p), notch, &eff1, &res1);
            /* error control: the speed-dependent force must not change much over h */
            if (fabs(a1 - w.a0) * u.h > SUB_ATOL * u.scale && u.h > 2 * H_MIN) {
                h_try = 0.5 * u.h;
                continue;
            }
            w1 = wk + u.h * a1;
            if (notch > 0 && w.eff > 0)
                w.energy += 0.5 * (w.eff + eff1) * u.h;
        } else {
            w1 = -1;
        }
        if (w1 <= 0) {
            st = substep_rest(m, &w, &u, notch, tn, first, info);
            break;
        }
        substep_take(m, &w, &u, w1, a1, eff1, res1, notch, tn, first, x_station, info);
        h_try = 2.0 * u.h;
    }
    if (w.x > e.x_end)
        w.x = e.x_end;
    if (st == SIM_MOVED && !e.split)
        step_carry(m, s, &w, notch, e.k_end);
    s->gear = w.gear;
    s->x_m = w.x;
    s->v_ms = w.v;
    s->t_s = w.t;
    s->fuel_l = w.fuel;
    s->energy_J = w.energy;
    s->at_rest = w.v <= 0;
    return st;
}

/* ---- set-up ---- */

double sim_next_grid_m(const Sim *sim, double x_m)
{
    return next_grid_m(&sim->m, x_m);
}

double sim_max_kmh(const Sim *sim, double km)
{
    const Model *m = &sim->m;
    return head_cell(m, km * 1000.0)->train_kmh;
}

/* The runs of equal limit a head crosses from cell i to cell last (x0 <= x1): the worst
 * excess, and its section (RouteCell.run_end). */
static double excess_over_runs(const Model *m, int i, int last, double x0_m, double v0_ms, double x1_m,
                               double v1_ms, int *section)
{
    double w0 = v0_ms * v0_ms, dw = v1_ms * v1_ms - w0, d = x1_m - x0_m;
    double worst = -INFINITY;
    while (i <= last) {
        const RouteCell *c = &m->cells[i];
        /* the run of cells with this limit: the head within [a, b] there */
        double a = fmax(i * m->cell_m, x0_m), b = fmin(c->run_end * m->cell_m, x1_m);
        if (b < a)
            b = a;
        double wa = d > 0 ? w0 + dw * (a - x0_m) / d : w0, wb = d > 0 ? w0 + dw * (b - x0_m) / d : v1_ms * v1_ms;
        double e = sqrt(fmax(fmax(wa, wb), 0)) * 3.6 - c->train_kmh;
        if (e > worst) {
            worst = e;
            *section = c->run_end;
        }
        i = c->run_end;
    }
    return worst;
}

/* sim_step_excess_kmh for x0 <= x1, with the limit section where the excess is worst. */
static inline double step_excess(const Model *m, double x0_m, double v0_ms, double x1_m, double v1_ms, int *section)
{
    int i = (int)((x0_m > 0 ? x0_m : 0) * m->inv_cell_m); /* ternaries: fmax is a call here */
    if (i >= m->ncells)
        i = m->ncells - 1;
    /* the last cell the head touches: the one starting at x1 when x1 is a boundary */
    int last = (int)((x1_m > 0 ? x1_m : 0) * m->inv_cell_m + 1e-9);
    if (last >= m->ncells)
        last = m->ncells - 1;
    const RouteCell *c = &m->cells[i];
    if (c->run_end > last) { /* one limit over the whole step (most steps): v² is linear, so its ends */
        *section = c->run_end;
        return (v0_ms > v1_ms ? v0_ms : v1_ms) * 3.6 - c->train_kmh;
    }
    return excess_over_runs(m, i, last, x0_m, v0_ms, x1_m, v1_ms, section);
}

double sim_step_excess_kmh(const Sim *sim, double x0_m, double v0_ms, double x1_m, double v1_ms)
{
    int section;
    if (x1_m < x0_m)
        return step_excess(&sim->m, x1_m, v1_ms, x0_m, v0_ms, &section);
    return step_excess(&sim->m, x0_m, v0_ms, x1_m, v1_ms, &section);
}

void sim_reset(Sim *sim)
{
    memset(&sim->s, 0, sizeof sim->s);
    sim->s.at_rest = 1; /* at the origin, standing */
    sim->s.next_station = 1;
    sim->s.dwell_station = -1;
    sim->nevents = sim->events_dropped = 0;
    memset(sim->counts, 0, sizeof sim->counts);
    sim->overspeed_kmh_km = sim->max_overspeed_kmh = 0;
    sim->end_status = SIM_MOVED;
    sim->stall_km = NAN;
    const Line *l = sim->m.line;
    for (int i = 0; i < l->nstations; i++)
        sim->timing[i] = (TimingResult){0, 0, NAN, NAN, NAN, NAN, NAN};
    sim->timing[0] = (TimingResult){1, 1, sim->origin_depart_s, 0, sim->origin_depart_s, 0, 0};
    sim->s.gear = 1;
    sim->s.os_section = -1;
    sim->s.overspeed_event = -1;
    sim->s.stopped_at = 0; /* the origin */
    sim->s.pend_station = -1;
    memset(&sim->row, 0, sizeof sim->row);
    sim_end_row(sim); /* the row at the origin before the first step */
}

void sim_place_m(Sim *sim, double x_m, double v_ms, double t_s)
{
    const Model *m = &sim->m;
    const Line *l = m->line;
    SimState *s = &sim->s;
    s->x_m = x_m;
    s->v_ms = v_ms;
    s->t_s = t_s;
    s->fuel_l = 0;
    s->energy_J = 0;
    s->at_rest = v_ms <= 0;
    s->rest_s = 0;
    s->gear = gear_after(m, s->gear, v_ms); /* as the step would on its way out of a put state */
    /* the stations up to the stop tolerance ahead are behind it: a train put within the
     * tolerance of a station is at it */
    int i = 1;
    while (i < l->nstations && l->stations[i].km * 1000.0 <= x_m + m->opt.stop_tolerance_m)
        i++;
    s->next_station = i;
    s->dwell_station = -1;
    s->dwell_until_s = 0;
    s->finished = 0;
    s->in_decel = 0;
    s->overspeed_event = -1;
    s->os_section = -1;
    s->stopped_at = -1;
    s->pend_station = -1;
    s->pend_advice = 0;
    /* the harsh-braking window starts here; the limit run and the carried step are unknown */
    CARRY(s)->win_x_m = x_m;
    CARRY(s)->win_w = v_ms * v_ms;
    CARRY(s)->win_end_m = 0;
    CARRY(s)->win_open = 0;
    CARRY(s)->run_x0_m = CARRY(s)->run_x1_m = 0;
    CARRY(s)->fsal_ok = 0;
    ROWSRC(sim)->stale = 2; /* the row of the state now, built when read (sim_row) */
}

void sim_place(Sim *sim, double km, double v_kmh, double t_s)
{
    sim_place_m(sim, km * 1000.0, v_kmh / 3.6, t_s);
}

int sim_place_at_station(Sim *sim, int st)
{
    const Line *l = sim->m.line;
    if (st < 0 || st >= l->nstations)
        return -1;
    if (st == 0)
        return 0;
    const LineStation *s = &l->stations[st];
    sim_place_m(sim, s->km * 1000.0, 0, s->depart_s - sim->origin_depart_s);
    sim->s.next_station = st + 1;
    sim->s.stopped_at = st;
    for (int k = 1; k <= st; k++) {
        const LineStation *p = &l->stations[k];
        double sched = p->has_arrive ? p->arrive_s : p->depart_s;
        sim->timing[k] = (TimingResult){1, p->stop, sched, 0, p->stop ? p->depart_s : NAN, p->stop ? 0 : NAN, 0};
    }
    return 0;
}

void sim_skip_dwell(Sim *sim)
{
    sim->s.dwell_station = -1;
    sim->s.dwell_until_s = 0;
}

void sim_end(Sim *sim, SimStatus status)
{
    sim->end_status = status;
    sim->stall_km = sim->s.x_m / 1000.0;
}

void sim_copy(Sim *dst, const Sim *src)
{
    Model m = dst->m;
    SimEvent *ev = dst->events;
    TimingResult *tm = dst->timing;
    *dst = *src;
    dst->m = m;
    dst->events = ev;
    dst->timing = tm;
    memcpy(ev, src->events, (size_t)src->nevents * sizeof *ev);
    memcpy(tm, src->timing, (size_t)src->m.line->nstations * sizeof *tm);
}

/* The layout a saved state was written with: a state from another layout is refused. */
static void state_signature(char *buf, size_t n, const Sim *sim)
{
    snprintf(buf, n, "ecodrive-sim-state 1 %zu %zu %zu %zu %zu %d\n", sizeof(SimState), sizeof(SimRow),
             sizeof(SimRowPriv), sizeof(SimEvent), sizeof(TimingResult), sim->m.line->nstations);
}

/* The plain fields of the moving part (everything sim_copy copies besides the arrays). */
#define SIM_MOVING(X) \
    X(s) X(row) X(rowsrc) X(nevents) X(events_dropped) X(counts) X(overspeed_kmh_km) X(max_overspeed_kmh) \
    X(origin_depart_s) X(stall_km) X(end_status)

int sim_save_state(const Sim *sim, FILE *fp)
{
    char sig[128];
    state_signature(sig, sizeof sig, sim);
    size_t nst = (size_t)sim->m.line->nstations;
    int ok = fputs(sig, fp) != EOF;
#define PUT(f) ok = ok && fwrite(&sim->f, sizeof sim->f, 1, fp) == 1;
    SIM_MOVING(PUT)
#undef PUT
    ok = ok && fwrite(sim->timing, sizeof *sim->timing, nst, fp) == nst;
    ok = ok && (sim->nevents == 0 || fwrite(sim->events, sizeof *sim->events, (size_t)sim->nevents, fp)
                                         == (size_t)sim->nevents);
    return ok ? 0 : -1;
}

/* ---- a saved state is untrusted input (issue 28): every field in range before any is taken ---- */

static int in_range(double v, double lo, double hi)
{
    return isfinite(v) && v >= lo && v <= hi;
}

static int nan_or_in(double v, double lo, double hi)
{
    return isnan(v) || in_range(v, lo, hi);
}

#define SAVE_T_MAX_S (30 * 86400.0) /* a month of running: far beyond a 10 000 km line */
#define SAVE_BIG 1e12               /* a magnitude no figure of a run reaches */
#define CHECK(cond, ...)                                                                                            \
    do {                                                                                                          \
        if (!(cond)) {                                                                                            \
            snprintf(why, n, __VA_ARGS__);                                                                        \
            return -1;                                                                                            \
        }                                                                                                         \
    } while (0)

int sim_row_check(const Sim *sim, const SimRow *r, char *why, size_t n)
{
    const Model *m = &sim->m;
    int nst = m->line->nstations;
    double len_km = m->length_m * 0.001 + 10, bmax = m->stock->brake_max_position;
    CHECK(in_range(r->km, -1, len_km), "row km = %g is outside -1 … %g", r->km, len_km);
    CHECK(in_range(r->speed_kmh, 0, 1000), "row speed_kmh = %g is outside 0 … 1000", r->speed_kmh);
    CHECK(nan_or_in(r->limit_kmh, 0, 1e6) && nan_or_in(r->max_kmh, 0, 1e6) && !isinf(r->limit_kmh),
          "row limit_kmh = %g or max_kmh = %g is not a speed", r->limit_kmh, r->max_kmh);
    CHECK(in_range(r->time_s, 0, SAVE_T_MAX_S), "row time_s = %g is outside 0 … %g", r->time_s, SAVE_T_MAX_S);
    CHECK(in_range(r->notch, -bmax, STOCK_NOTCHES), "row notch = %g is outside %g … %d", r->notch, -bmax,
          STOCK_NOTCHES);
    CHECK(nan_or_in(r->effort_kN, -SAVE_BIG, SAVE_BIG) && nan_or_in(r->resistance_kN, -SAVE_BIG, SAVE_BIG)
              && nan_or_in(r->accel_ms2, -1e6, 1e6) && nan_or_in(r->dt_s, 0, SAVE_T_MAX_S)
              && nan_or_in(r->rpm, 0, 1e6) && nan_or_in(r->fuel_lph_engine, 0, 1e7),
          "a row's effort, resistance, acceleration, step time, rpm or fuel flow is out of range");
    CHECK(in_range(r->fuel_l, 0, 1e6), "row fuel_l = %g is outside 0 … 1e6", r->fuel_l);
    CHECK(r->gear >= 0 && r->gear <= STOCK_GEARS, "row gear = %d is outside 0 … %d", r->gear, STOCK_GEARS);
    CHECK(r->station >= -1 && r->station < nst, "row station = %d is outside -1 … %d", r->station, nst - 1);
    CHECK(r->advice >= 0 && r->advice <= 7, "row advice = %d is outside 0 … 7", r->advice);
    CHECK(nan_or_in(r->diff_min, -SAVE_T_MAX_S, SAVE_T_MAX_S) && nan_or_in(r->excess_kmh, -1e6, 1e6)
              && nan_or_in(r->limit_change_kmh, 0, 1e6) && nan_or_in(r->stop_min, 0, SAVE_T_MAX_S),
          "a row's delay, excess, limit change or stop time is out of range");
    return 0;
}

/* The moving part read from a save (t, its timing tm, its events ev), against sim: the same
 * line, stock and options, freshly initialised.  Indices against the line and the events,
 * flags 0 or 1, every number finite (or NaN where NaN means "none") and within what a run can
 * have, the carried caches consistent with the grid. */
static int state_check(const Sim *sim, const Sim *t, const TimingResult *tm, char *why, size_t n)
{
    const Model *m = &sim->m;
    const SimState *s = &t->s;
    const StateCarry *c = CARRY(s);
    const RowSrc *rs = ROWSRC(t);
    int nst = m->line->nstations;
    double bmax = m->stock->brake_max_position, len = m->length_m;
    CHECK(t->nevents >= 0 && t->nevents <= SIM_MAX_EVENTS, "nevents = %d is outside 0 … %d", t->nevents,
          SIM_MAX_EVENTS);
    CHECK(t->events_dropped >= 0, "events_dropped = %d is negative", t->events_dropped);
    for (int k = 0; k <= EV_STALL; k++)
        CHECK(t->counts[k] >= 0, "counts[%d] = %d is negative", k, t->counts[k]);
    CHECK(in_range(s->x_m, 0, len + 1e3), "x_m = %g is outside 0 … %g", s->x_m, len + 1e3);
    CHECK(in_range(s->v_ms, 0, 300), "v_ms = %g is outside 0 … 300", s->v_ms);
    CHECK(in_range(s->t_s, 0, SAVE_T_MAX_S), "t_s = %g is outside 0 … %g", s->t_s, SAVE_T_MAX_S);
    CHECK(in_range(s->fuel_l, 0, 1e6), "fuel_l = %g is outside 0 … 1e6", s->fuel_l);
    CHECK(in_range(s->energy_J, -SAVE_BIG * 1e3, SAVE_BIG * 1e3), "energy_J = %g is out of range", s->energy_J);
    CHECK(in_range(s->notch, -bmax, STOCK_NOTCHES), "notch = %g is outside %g … %d", s->notch, -bmax, STOCK_NOTCHES);
    CHECK((s->at_rest | s->finished | s->in_decel | s->has_delay) >> 1 == 0 && s->at_rest >= 0 && s->finished >= 0
              && s->in_decel >= 0 && s->has_delay >= 0,
          "at_rest, finished, in_decel or has_delay is not 0 or 1");
    CHECK(s->next_station >= 0 && s->next_station <= nst, "next_station = %d is outside 0 … %d", s->next_station,
          nst);
    CHECK(in_range(s->dwell_until_s, -SAVE_T_MAX_S, 2 * SAVE_T_MAX_S), "dwell_until_s = %g is out of range",
          s->dwell_until_s);
    CHECK(s->dwell_station >= -1 && s->dwell_station < nst, "dwell_station = %d is outside -1 … %d",
          s->dwell_station, nst - 1);
    CHECK(s->stopped_at >= -1 && s->stopped_at < nst, "stopped_at = %d is outside -1 … %d", s->stopped_at, nst - 1);
    CHECK(s->pend_station >= -1 && s->pend_station < nst, "pend_station = %d is outside -1 … %d", s->pend_station,
          nst - 1);
    CHECK(s->pend_advice >= 0 && s->pend_advice <= 7, "pend_advice = %d is outside 0 … 7", s->pend_advice);
    CHECK(s->overspeed_event >= -1 && s->overspeed_event < t->nevents, "overspeed_event = %d is outside -1 … %d",
          s->overspeed_event, t->nevents - 1);
    CHECK(s->os_section >= -1 && s->os_section <= m->ncells, "os_section = %d is outside -1 … %d", s->os_section,
          m->ncells);
    CHECK(in_range(s->last_delay_s, -SAVE_T_MAX_S, SAVE_T_MAX_S), "last_delay_s = %g is out of range",
          s->last_delay_s);
    CHECK(s->gear >= 1 && s->gear <= STOCK_GEARS, "gear = %d is outside 1 … %d", s->gear, STOCK_GEARS);
    CHECK(in_range(s->rest_s, 0, SAVE_T_MAX_S), "rest_s = %g is out of range", s->rest_s);
    /* the carried caches: windows and runs finite, the step's end on the grid it names */
    CHECK(in_range(c->win_x_m, -1e3, len + 2e3) && in_range(c->win_w, 0, 1e6) && in_range(c->win_end_m, -1e3, len + 2e3)
              && (c->win_open == 0 || c->win_open == 1),
          "the harsh-braking window is out of range");
    CHECK(nan_or_in(c->run_x0_m, -1e3, len + 2e3) && nan_or_in(c->run_x1_m, -1e3, len + 2e3)
              && nan_or_in(c->run_kmh, 0, 1e6) && c->run_id >= -1 && c->run_id <= m->ncells,
          "the limit run carried is out of range");
    CHECK(c->fsal_ok == 0 || c->fsal_ok == 1, "fsal_ok = %d is not 0 or 1", c->fsal_ok);
    if (c->fsal_ok) {
        CHECK(c->fsal_k >= 1 && c->fsal_k <= TAB(m)->ngrid + 1 && c->fsal_next == grid_x_m(m, c->fsal_k)
                  && c->fsal_alt_next == grid_alt(m, c->fsal_k),
              "the grid point carried (%ld) is not one of the line's", c->fsal_k);
        CHECK(in_range(c->fsal_x, 0, len + 1e3) && in_range(c->fsal_v, 0, 300) && in_range(c->fsal_w, 0, 1e5)
                  && in_range(c->fsal_notch, -bmax, STOCK_NOTCHES) && in_range(c->fsal_a, -1e6, 1e6)
                  && in_range(c->fsal_eff, -SAVE_BIG, SAVE_BIG) && in_range(c->fsal_res, -SAVE_BIG, SAVE_BIG)
                  && in_range(c->fsal_alt, -1e5, 1e5),
              "the step end carried is out of range");
    }
    /* the row's source and the row */
    CHECK(rs->stale >= 0 && rs->stale <= 2 && rs->gear >= 0 && rs->gear <= STOCK_GEARS
              && (rs->has_delay == 0 || rs->has_delay == 1),
          "the row's source flags are out of range");
    CHECK(in_range(rs->x0_m, 0, len + 1e3) && in_range(rs->v0_ms, 0, 300) && in_range(rs->t0_s, 0, SAVE_T_MAX_S)
              && in_range(rs->fuel0_l, 0, 1e6) && in_range(rs->rest0_s, 0, SAVE_T_MAX_S)
              && in_range(rs->delay_s, -SAVE_T_MAX_S, SAVE_T_MAX_S) && in_range(rs->effort_N, -SAVE_BIG, SAVE_BIG)
              && in_range(rs->resist_N, -SAVE_BIG, SAVE_BIG),
          "the row's source is out of range");
    if (sim_row_check(sim, &t->row, why, n) < 0)
        return -1;
    /* the totals */
    CHECK(in_range(t->overspeed_kmh_km, 0, SAVE_BIG) && in_range(t->max_overspeed_kmh, 0, 1e6),
          "the overspeed totals are out of range");
    CHECK(t->origin_depart_s == sim->origin_depart_s, "origin_depart_s = %g is not the line's %g",
          t->origin_depart_s, sim->origin_depart_s);
    CHECK(t->end_status >= SIM_MOVED && t->end_status <= SIM_FINISHED, "end_status = %d is unknown",
          (int)t->end_status);
    CHECK(nan_or_in(t->stall_km, -1, len * 0.001 + 10), "stall_km = %g is out of range", t->stall_km);
    for (int i = 0; i < nst; i++) {
        const TimingResult *r = &tm[i];
        CHECK((r->reached == 0 || r->reached == 1) && (r->stopped == 0 || r->stopped == 1)
                  && nan_or_in(r->actual_s, -SAVE_T_MAX_S, 2 * SAVE_T_MAX_S)
                  && nan_or_in(r->delay_s, -2 * SAVE_T_MAX_S, 2 * SAVE_T_MAX_S)
                  && nan_or_in(r->depart_s, -SAVE_T_MAX_S, 2 * SAVE_T_MAX_S)
                  && nan_or_in(r->stop_error_m, -1e6, 1e6) && nan_or_in(r->pass_v_ms, 0, 300),
              "timing point %d is out of range", i);
    }
    return 0;
}

static int events_check(const Sim *sim, const SimEvent *ev, int nev, char *why, size_t n)
{
    int nst = sim->m.line->nstations;
    double len_km = sim->m.length_m * 0.001 + 10;
    for (int i = 0; i < nev; i++) {
        const SimEvent *e = &ev[i];
        CHECK((int)e->kind >= EV_OVERSPEED && (int)e->kind <= EV_STALL && e->station >= -1 && e->station < nst
                  && in_range(e->km, -1, len_km) && in_range(e->time_s, -SAVE_T_MAX_S, 2 * SAVE_T_MAX_S)
                  && nan_or_in(e->value, -SAVE_BIG, SAVE_BIG) && nan_or_in(e->value2, -SAVE_BIG, SAVE_BIG),
              "event %d is out of range (kind %d, station %d, km %g)", i, (int)e->kind, e->station, e->km);
    }
    return 0;
}
#undef CHECK

int sim_load_state(Sim *sim, FILE *fp, char *why, size_t n)
{
    char sig[128], got[128];
    state_signature(sig, sizeof sig, sim);
    if (!fgets(got, sizeof got, fp) || strcmp(got, sig) != 0) {
        snprintf(why, n, "the saved state is not this build's (another version of ecodrive, or another line)");
        return -1;
    }
    Sim *t = malloc(sizeof *t);
    size_t nst = (size_t)sim->m.line->nstations;
    TimingResult *tm = malloc(nst * sizeof *tm);
    if (!t || !tm) {
        ED_FREE_ALL(t, tm);
        snprintf(why, n, "out of memory");
        return -1;
    }
    int ok = 1;
#define GET(f) ok = ok && fread(&t->f, sizeof t->f, 1, fp) == 1;
    SIM_MOVING(GET)
#undef GET
    ok = ok && fread(tm, sizeof *tm, nst, fp) == nst;
    if (!ok) {
        snprintf(why, n, "the saved state is cut short");
        ED_FREE_ALL(t, tm);
        return -1;
    }
    char bad[200];
    SimEvent *ev = NULL;
    if (state_check(sim, t, tm, bad, sizeof bad) < 0)
        ok = 0;
    else if (t->nevents > 0 && !(ev = malloc((size_t)t->nevents * sizeof *ev)))
        ok = 0, snprintf(bad, sizeof bad, "out of memory");
    else if (t->nevents > 0 && fread(ev, sizeof *ev, (size_t)t->nevents, fp) != (size_t)t->nevents)
        ok = 0, snprintf(bad, sizeof bad, "the events are cut short");
    else if (events_check(sim, ev, t->nevents, bad, sizeof bad) < 0)
        ok = 0;
    if (ok) {
        memcpy(sim->timing, tm, nst * sizeof *tm);
        if (t->nevents > 0)
            memcpy(sim->events, ev, (size_t)t->nevents * sizeof *ev);
#define SET(f) memcpy(&sim->f, &t->f, sizeof sim->f);
        SIM_MOVING(SET)
#undef SET
    } else {
        snprintf(why, n, "the saved state is out of range: %s", bad);
    }
    ED_FREE_ALL(t, tm, ev);
    return ok ? 0 : -1;
}

/* The train parameters from the stock and the weather, before any effect. */
static void train_params_base(const Model *m, TrainParams *tp)
{
    tp->mass_kg = m->stock->mass_t * 1000.0;
    tp->rot_mass_kg = m->stock->rotating_mass_t * 1000.0;
    tp->a_N = m->stock->a_kN * 1000.0;
    tp->b_Ns_per_m = m->stock->b_kN_per_kmh * 1000.0 * 3.6;
    tp->c_Ns2_per_m2 = m->stock->c_kN_per_kmh2 * 1000.0 * 3.6 * 3.6;
    tp->traction_share = 1.0;
    tp->fuel_share = 1.0;
    tp->traction_cap_N = INFINITY;
    tp->brake_cap_N = INFINITY;
    tp->wind_kmh = tp->wind_from_deg = 0;
    if (m->opt.has_weather) {
        tp->wind_kmh = m->opt.wind_kmh;
        tp->wind_from_deg = m->opt.wind_from_deg;
    } else if (m->line->has_weather) {
        tp->wind_kmh = m->line->wind_kmh;
        tp->wind_from_deg = m->line->wind_from_deg;
    }
    const Stock *st = m->stock;
    for (int n = 1; n <= EFFECT_NOTCHES; n++) { /* peak wheel power of each notch */
        tp->notch_power_W[n] = 0;
        for (int i = 0; i < st->nte; i++)
            tp->notch_power_W[n] = fmax(tp->notch_power_W[n], st->te_kN[n][i] * 1000.0 * st->te_speed_kmh[i] / 3.6);
    }
}

void sim_effects_without_neutral(const Sim *sim, EffectSet *out)
{
    const Model *m = &sim->m;
    TrainParams tp;
    train_params_base(m, &tp);
    out->n = 0;
    for (int i = 0; i < m->opt.effects.n; i++) {
        const EffectInst *e = &m->opt.effects.e[i];
        const EffectDef *d = e->def;
        int neutral = 0;
        if (d->setup) {
            TrainParams t2 = tp;
            d->setup(e->p, &t2);
            neutral = !d->at_mass && !d->at_effort && !d->at_fuel && memcmp(&t2, &tp, sizeof tp) == 0;
            tp = t2;
        }
        if (!neutral)
            out->e[out->n++] = *e;
    }
}

/* The train parameters and per-mass hooks from the stock, the weather and m->opt.effects. */
static void model_tune(Model *m)
{
    TrainParams *tp = &m->tp;
    train_params_base(m, tp);
    for (int i = 0; i < m->opt.effects.n; i++) {
        const EffectInst *e = &m->opt.effects.e[i];
        if (e->def->setup)
            e->def->setup(e->p, tp);
    }
    m->nhooks = m->neffort = m->nfuel = 0;
    for (int i = 0; i < m->opt.effects.n; i++) {
        const EffectInst *e = &m->opt.effects.e[i];
        if (e->def->at_mass)
            m->hooks[m->nhooks++] = e;
        if (e->def->at_effort)
            m->effort_hooks[m->neffort++] = e;
        if (e->def->at_fuel)
            m->fuel_hooks[m->nfuel++] = e;
    }
    /* payload adds no rotating mass: the rotating-mass equivalent stays the stock's
     * (C_mg = (mass + rotating) / mass falls when the mass effect adds payload) */
    m->m_eff_kg = tp->mass_kg + tp->rot_mass_kg;
    m->inv_m_eff = 1.0 / m->m_eff_kg;
    build_fuel(m);
}

int sim_set_effects(Sim *sim, const EffectSet *fx)
{
    sim->m.opt.effects = *fx;
    model_tune(&sim->m);
    CARRY(&sim->s)->fsal_ok = 0; /* the force carried from the last step was the old model's */
    return 0;
}

int sim_init(Sim *sim, const Line *line, const Stock *stock, const SimOptions *opt, EdError *err)
{
    memset(sim, 0, sizeof *sim);
    Model *m = &sim->m;
    m->line = line;
    m->stock = stock;
    m->opt = *opt;
    if (!(opt->dx_km > 0) || opt->dx_km > 10)
        return ed_fail(err, "", 0, "distance step %g km is outside 0 … 10 km", opt->dx_km);
    m->dx_m = opt->dx_km * 1000.0;
    m->inv_dx = 1.0 / m->dx_m;
    m->length_m = line->length_km * 1000.0;
    m->train_m = stock->length_m;
    m->nx = opt->nx > 0 ? opt->nx : (int)floor(stock->length_m / m->dx_m + 0.5);
    if (m->nx < 1)
        m->nx = 1;
    if (m->nx > 10000)
        return ed_fail(err, "", 0, "%d mass points is too many (at most 10000)", m->nx);
    m->mass_offset_m = calloc((size_t)m->nx, sizeof *m->mass_offset_m);
    if (!m->mass_offset_m)
        return ed_fail(err, "", 0, "out of memory");
    for (int k = 0; k < m->nx; k++)
        m->mass_offset_m[k] = (k + 0.5) * stock->length_m / m->nx; /* each at the centre of its share */

    TAB(m)->te = calloc((size_t)(STOCK_NOTCHES + 1) * 512, sizeof *TAB(m)->te);
    if (!TAB(m)->te) {
        sim_free(sim);
        return ed_fail(err, "", 0, "out of memory");
    }
    build_traction(m);
    model_tune(m);
    m->v_top_ms = stock->max_speed_kmh * KMH;
    m->brake_max_N = stock->brake_max_kN * 1000.0;
    m->accel_max_ms2 = stock->max_accel_ms2;
    m->decel_max_ms2 = stock->max_decel_ms2;
    m->limited = stock->max_accel_ms2 > 0 || stock->max_decel_ms2 > 0;

    if (build_cells(m) < 0) {
        sim_free(sim);
        return ed_fail(err, "", 0, "out of memory");
    }
    TAB(m)->ngrid = (long)ceil(m->length_m * m->inv_dx - 1e-9);
    TAB(m)->grid_alt_m = malloc(((size_t)TAB(m)->ngrid + 1) * sizeof *TAB(m)->grid_alt_m);
    if (!TAB(m)->grid_alt_m) {
        sim_free(sim);
        return ed_fail(err, "", 0, "out of memory");
    }
    for (long k = 0; k <= TAB(m)->ngrid; k++)
        TAB(m)->grid_alt_m[k] = mean_alt_m(m, grid_x_m(m, k));
    TAB(m)->station_x_m = malloc(((size_t)line->nstations + 1) * sizeof *TAB(m)->station_x_m);
    TAB(m)->judge_x_m = malloc(((size_t)line->nstations + 1) * sizeof *TAB(m)->judge_x_m);
    if (!TAB(m)->station_x_m || !TAB(m)->judge_x_m) {
        sim_free(sim);
        return ed_fail(err, "", 0, "out of memory");
    }
    for (int i = 0; i <= line->nstations; i++) {
        /* a sentinel after the last: no station beyond it */
        TAB(m)->station_x_m[i] = i < line->nstations ? line->stations[i].km * 1000.0 : INFINITY;
        TAB(m)->judge_x_m[i] = fmin(TAB(m)->station_x_m[i] + opt->stop_tolerance_m, m->length_m - 1e-6);
    }
    sim->events = calloc(SIM_MAX_EVENTS, sizeof *sim->events);
    sim->timing = calloc((size_t)line->nstations, sizeof *sim->timing);
    if (!sim->events || !sim->timing) {
        sim_free(sim);
        return ed_fail(err, "", 0, "out of memory");
    }
    sim->origin_depart_s = line_origin(line)->depart_s;
    sim_reset(sim);
    return 0;
}

void sim_free(Sim *sim)
{
    if (!sim)
        return;
    free(TAB(&sim->m)->te);
    free(sim->m.cells);
    free(sim->m.alt_m);
    free(TAB(&sim->m)->grid_alt_m);
    free(TAB(&sim->m)->station_x_m);
    free(TAB(&sim->m)->judge_x_m);
    free(sim->m.mass_offset_m);
    free(sim->events);
    free(sim->timing);
    memset(sim, 0, sizeof *sim);
}

/* ---- events ---- */

static SimEvent *add_event(Sim *sim, SimEventKind k, int station, double value)
{
    sim->counts[k]++;
    if (sim->nevents >= SIM_MAX_EVENTS) {
        sim->events_dropped++;
        return NULL;
    }
    SimEvent *e = &sim->events[sim->nevents++];
    *e = (SimEvent){k, station, sim->s.x_m / 1000.0, sim->s.t_s, value, 0};
    return e;
}

/* Returns 1 when the train is late there. */
static int resolve_timing(Sim *sim, int i, double time_s, int stopped)
{
    const LineStation *st = &sim->m.line->stations[i];
    TimingResult *tr = &sim->timing[i];
    tr->reached = 1;
    tr->stopped = stopped;
    tr->actual_s = sim->origin_depart_s + time_s;
    double sched = st->has_arrive ? st->arrive_s : st->depart_s;
    tr->delay_s = tr->actual_s - sched;
    SimEvent *e = add_event(sim, EV_TIMING, i, tr->delay_s);
    if (e) {
        e->km = st->km;
        e->time_s = time_s;
    }
    sim->s.last_delay_s = tr->delay_s;
    sim->s.has_delay = 1;
    if (tr->delay_s > sim->m.opt.late_tolerance_s) {
        e = add_event(sim, EV_LATE, i, tr->delay_s);
        if (e) {
            e->km = st->km;
            e->time_s = time_s;
        }
        return 1;
    }
    return 0;
}

/* The row a station belongs to: this step's when the head passed it inside the step, the
 * next row's when it lies at the step's end or the train stopped there (a row is the state
 * at its km). */
static void row_station(Sim *sim, int i, int late, int at_end)
{
    if (at_end) {
        sim->s.pend_station = i;
        sim->s.pend_advice |= late ? 4 : 0;
    } else {
        sim->row.station = i;
        sim->row.advice |= late ? 4 : 0;
    }
}

static void depart_if_due(Sim *sim)
{
    SimState *s = &sim->s;
    if (s->dwell_station < 0 || s->t_s < s->dwell_until_s - 1e-9)
        return;
    const LineStation *st = &sim->m.line->stations[s->dwell_station];
    TimingResult *tr = &sim->timing[s->dwell_station];
    tr->depart_s = sim->origin_depart_s + s->t_s;
    add_event(sim, EV_DEPART, s->dwell_station, st->has_depart ? tr->depart_s - st->depart_s : 0);
    s->dwell_station = -1;
}

void sim_wait(Sim *sim, double dt_s)
{
    if (dt_s <= 0)
        return;
    SimState *s = &sim->s;
    s->fuel_l += fuel_rate_lps(&sim->m, 1, 0, 0, 0) * dt_s;
    s->t_s += dt_s;
    s->rest_s += dt_s;
    depart_if_due(sim);
}

double sim_dwell_left_s(const Sim *sim)
{
    const SimState *s = &sim->s;
    return s->dwell_station >= 0 ? fmax(0, s->dwell_until_s - s->t_s) : 0;
}

/* After a step: timing points passed, stops made or missed, the end of the line. */
static void stations_after_step(Sim *sim, const StepInfo *info)
{
    const Model *m = &sim->m;
    const Line *l = m->line;
    SimState *s = &sim->s;
    double tol = m->opt.stop_tolerance_m;
    /* most steps pass no station: nothing to judge */
    if (info->ncross == 0 && !s->at_rest && s->x_m < TAB(m)->judge_x_m[s->next_station])
        return;
    while (s->next_station < l->nstations) {
        int i = s->next_station;
        const LineStation *st = &l->stations[i];
        double xs = st->km * 1000.0;
        const Crossing *c = NULL;
        for (int k = 0; k < info->ncross; k++)
            if (info->cross[k].station == i)
                c = &info->cross[k];
        int at_end = c && fabs(xs - s->x_m) < 1e-6; /* reached at the step's end: the next row's */
        if (c && !st->stop)
            row_station(sim, i, 0, at_end);
        else if (c && !s->at_rest)
            row_station(sim, i, 0, at_end); /* a stop passed: the row where the head passed it */
        if (c) {
            sim->timing[i].actual_s = sim->origin_depart_s + c->time_s; /* provisional for stops */
            sim->timing[i].pass_v_ms = c->v_ms;
        }
        if (!st->stop) {
            if (!c)
                break;
            row_station(sim, i, resolve_timing(sim, i, c->time_s, 0), at_end);
            s->next_station++;
            continue;
        }
        int terminus = i == l->nstations - 1;
        if (s->at_rest && fabs(s->x_m - xs) <= tol) {
            row_station(sim, i, resolve_timing(sim, i, s->t_s, 1), 1);
            sim->timing[i].stop_error_m = s->x_m - xs;
            add_event(sim, EV_STOP, i, s->x_m - xs);
            s->stopped_at = i;
            s->next_station++;
            if (terminus) {
                s->finished = 1;
            } else {
                double sched = st->has_depart ? st->depart_s - sim->origin_depart_s : s->t_s;
                s->dwell_until_s = fmax(s->t_s + m->opt.min_dwell_s, sched);
                s->dwell_station = i;
            }
            break;
        }
        if (s->x_m > xs + tol || (terminus && s->x_m >= overrun_end_m(m) - 1e-6)) {
            /* passed without stopping */
            double t_pass = sim->timing[i].actual_s - sim->origin_depart_s;
            double v_pass = sim->timing[i].pass_v_ms;
            if (resolve_timing(sim, i, t_pass, 0))
                sim->row.advice |= 4;
            SimEvent *e = add_event(sim, EV_MISSED_STOP, i, v_pass * 3.6);
            if (e) {
                e->km = st->km;
                e->time_s = t_pass;
            }
            s->next_station++;
            if (terminus)
                s->finished = 1;
            continue;
        }
        break;
    }
    /* at the end of the line; in the terminus's stop window the run goes on until the train
     * rests (a stop) or leaves the window (a missed stop) */
    if (s->x_m >= m->length_m - 1e-6 && (s->next_station >= l->nstations || s->x_m >= overrun_end_m(m) - 1e-6))
        s->finished = 1;
}

/* Overspeed, judged over the whole step (step_excess), one event per limit section. */
static void overspeed_after_step(Sim *sim, double x0, double v0)
{
    SimState *s = &sim->s;
    int section;
    double excess;
    if (x0 >= CARRY(s)->run_x0_m && s->x_m < CARRY(s)->run_x1_m - 1e-9) { /* inside the limit run of the last step */
        section = CARRY(s)->run_id;
        excess = (v0 > s->v_ms ? v0 : s->v_ms) * 3.6 - CARRY(s)->run_kmh;
    } else {
        excess = step_excess(&sim->m, x0, v0, s->x_m, s->v_ms, &section);
        /* the run the head is in now, for the next steps */
        const Model *m = &sim->m;
        int i = (int)(s->x_m * m->inv_cell_m + 1e-9);
        if (i >= m->ncells)
            i = m->ncells - 1;
        int a = i;
        while (a > 0 && m->cells[a - 1].run_end == m->cells[i].run_end)
            a--;
        CARRY(s)->run_x0_m = a * m->cell_m;
        CARRY(s)->run_x1_m = m->cells[i].run_end * m->cell_m;
        CARRY(s)->run_kmh = m->cells[i].train_kmh;
        CARRY(s)->run_id = m->cells[i].run_end;
    }
    if (!(excess > sim->m.opt.overspeed_tolerance_kmh))
        return;
    double dx_km = (s->x_m - x0) * 0.001;
    sim->row.advice |= 1;
    sim->row.excess_kmh = excess;
    sim->overspeed_kmh_km += excess * dx_km;
    if (excess > sim->max_overspeed_kmh)
        sim->max_overspeed_kmh = excess;
    if (section != s->os_section) {
        s->os_section = section;
        SimEvent *e = add_event(sim, EV_OVERSPEED, -1, excess);
        s->overspeed_event = e ? (int)(e - sim->events) : -1;
        if (e)
            e->value2 = excess * dx_km;
    } else if (s->overspeed_event >= 0) {
        SimEvent *e = &sim->events[s->overspeed_event];
        if (excess > e->value)
            e->value = excess;
        e->value2 += excess * dx_km;
    }
}

/* Harsh braking over fixed windows of DECEL_WINDOW_M (from km 0, and from where the train
 * last stood): the mean deceleration v²-change / 2·length of each window against the alarm,
 * so neither the count nor the figure depends on Δx.  A window ends early where the train
 * comes to rest.  v² is taken linear across the step. */
#define DECEL_WINDOW_M 100.0

static void decel_window(Sim *sim, double len_m, double dw)
{
    SimState *s = &sim->s;
    if (dw < 2.0 * sim->m.opt.decel_alarm_ms2 * len_m) { /* mean deceleration dw / 2·len under the alarm */
        sim->row.advice |= 2;
        if (!s->in_decel) {
            s->in_decel = 1;
            add_event(sim, EV_DECEL, -1, dw / (2.0 * len_m));
        }
    } else {
        s->in_decel = 0;
    }
}

/* The windows that end in a step from x0 (v² w0) to the state now. */
static __attribute__((noinline)) void decel_windows(Sim *sim, double x0, double w0)
{
    SimState *s = &sim->s;
    double x1 = s->x_m, w1 = s->v_ms * s->v_ms, d = x1 - x0;
    /* no window under way at x0: the whole-step path (Δx = the window) keeps none */
    if (CARRY(s)->win_x_m > x0 + 1e-9 || CARRY(s)->win_x_m < x0 - DECEL_WINDOW_M) {
        CARRY(s)->win_x_m = x0;
        CARRY(s)->win_w = w0;
        CARRY(s)->win_end_m = 0;
    }
    for (;;) {
        double b = CARRY(s)->win_end_m;
        if (!(b > CARRY(s)->win_x_m + 1e-9)) /* after a stop: the next boundary from km 0 */
            b = (floor(CARRY(s)->win_x_m / DECEL_WINDOW_M + 1e-9) + 1.0) * DECEL_WINDOW_M;
        CARRY(s)->win_end_m = b;
        if (b > x1 + 1e-9)
            break;
        double wb = b >= x1 - 1e-9 || !(d > 0) ? w1 : w0 + (w1 - w0) * (b - x0) / d;
        decel_window(sim, b - CARRY(s)->win_x_m, wb - CARRY(s)->win_w);
        CARRY(s)->win_x_m = b;
        CARRY(s)->win_w = wb;
        CARRY(s)->win_end_m = b + DECEL_WINDOW_M;
    }
    if (w1 <= 0 && x1 > CARRY(s)->win_x_m + 1e-9) { /* at rest: the window ends here */
        decel_window(sim, x1 - CARRY(s)->win_x_m, -CARRY(s)->win_w);
        CARRY(s)->win_x_m = x1;
        CARRY(s)->win_w = 0;
        CARRY(s)->win_end_m = 0;
    }
}

/* whole: the step is one whole window (Δx is the window, the step not split, no window open),
 * so it is judged by itself. */
static inline void decel_after_step(Sim *sim, double x0, double v0, int whole)
{
    SimState *s = &sim->s;
    if (whole) {
        decel_window(sim, s->x_m - x0, s->v_ms * s->v_ms - v0 * v0);
        return;
    }
    double x1 = s->x_m;
    if (!(x1 < CARRY(s)->win_end_m - 1e-9 && s->v_ms > 0 && CARRY(s)->win_x_m <= x0 + 1e-9)) /* a window ends in the step */
        decel_windows(sim, x0, v0 * v0);
    CARRY(s)->win_open = CARRY(s)->win_x_m < x1 - 1e-9;
}

/* The row from the step's start (rowsrc) and, for dt, the state now. */
static void fill_row(Sim *sim)
{
    const Model *m = &sim->m;
    const RowSrc *src = ROWSRC(sim);
    SimRow *r = &sim->row;
    int tn = r->notch > 0 ? (int)(r->notch + 0.5) : 0; /* braking burns idle fuel */
    double x0 = src->x0_m, v_kmh = src->v0_ms * 3.6;
    const RouteCell *c = cell_at(m, x0); /* in force from km on */
    r->km = x0 * 0.001;
    r->speed_kmh = v_kmh;
    r->limit_kmh = c->limit_kmh;
    r->max_kmh = c->train_kmh;
    r->time_s = src->t0_s;
    double resist_N = src->resist_N + gravity_N(m, x0); /* every resistance, the gradient's too */
    r->effort_kN = src->effort_N * 0.001;
    r->resistance_kN = resist_N * 0.001;
    r->accel_ms2 = (src->effort_N - resist_N) * m->inv_m_eff; /* eq. 1 at km */
    r->dt_s = sim->s.t_s - src->t0_s;
    r->gear = src->gear;
    r->rpm = stock_rpm_in(m->stock, src->gear, tn, v_kmh);
    r->fuel_lph_engine = m->nfuel ? fuel_rate_lps(m, src->gear, tn, src->v0_ms, fmax(src->effort_N, 0) * src->v0_ms)
                                        * 3600.0 / m->stock->engines
                                  : stock_fuel_lph_in(m->stock, src->gear, tn, v_kmh) * m->tp.fuel_share;
    r->fuel_l = src->fuel0_l;
    r->stop_min = src->rest0_s > 0 ? src->rest0_s / 60.0 : NAN;
    r->limit_change_kmh = NAN;
    const Line *l = m->line;
    for (int i = 1; i < l->nlimits; i++) { /* a new line limit from a km in [km, next row) */
        double xk = l->limits[i].km * 1000.0;
        if (xk >= x0 - 1e-6 && xk < sim->s.x_m - 1e-6)
            r->limit_change_kmh = l->limits[i].limit_kmh;
        if (xk >= sim->s.x_m)
            break;
    }
    r->diff_min = src->has_delay ? src->delay_s * (1.0 / 60.0) : NAN;
    if (r->station >= 0 && sim->timing[r->station].reached)
        r->diff_min = sim->timing[r->station].delay_s * (1.0 / 60.0);
    ROWSRC(sim)->stale = 0;
}

const SimRow *sim_row(Sim *sim)
{
    if (ROWSRC(sim)->stale == 2) /* a train put somewhere (sim_place): the row of the state now */
        return sim_end_row(sim);
    if (ROWSRC(sim)->stale)
        fill_row(sim);
    return &sim->row;
}

/* The state now becomes the start of the row about to be made (with the control notch). */
/* The row's own fields for a step that moves (or the last row): what the state carried for it. */
static void row_fields(Sim *sim, double notch)
{
    SimState *s = &sim->s;
    SimRow *r = &sim->row;
    r->notch = notch;
    r->advice = s->pend_advice;
    r->station = s->pend_station >= 0 ? s->pend_station : s->stopped_at;
    r->excess_kmh = 0;
    s->pend_station = -1;
    s->pend_advice = 0;
}

static void row_start(Sim *sim)
{
    SimState *s = &sim->s;
    RowSrc *src = ROWSRC(sim);
    src->stale = 1;
    src->gear = s->gear;
    src->has_delay = s->has_delay;
    src->x0_m = s->x_m;
    src->v0_ms = s->v_ms;
    src->t0_s = s->t_s;
    src->fuel0_l = s->fuel_l;
    src->rest0_s = s->rest_s;
    src->delay_s = s->last_delay_s;
}

const SimRow *sim_end_row(Sim *sim)
{
    SimState *s = &sim->s;
    row_start(sim);
    row_fields(sim, s->notch);
    double eff, res;
    model_accel(&sim->m, s->x_m, s->v_ms, s->notch, &eff, &res);
    ROWSRC(sim)->effort_N = s->v_ms > 0 || eff > 0 ? eff : 0;
    ROWSRC(sim)->resist_N = res - gravity_N(&sim->m, s->x_m); /* fill_row adds it back */
    return sim_row(sim);
}

int sim_step_sane(double x0_m, double t0_s, double x1_m, double v1_ms, double t1_s)
{
    return x1_m >= x0_m && isfinite(x1_m) && isfinite(v1_ms) && v1_ms >= 0 && isfinite(t1_s) && t1_s >= t0_s;
}

SimStatus sim_step_to(Sim *sim, double notch, double x_stop_m)
{
    SimState *s = &sim->s;
    const Model *m = &sim->m;
    if (s->finished)
        return SIM_FINISHED;
    if (s->dwell_station >= 0) { /* serve the dwell, then leave */
        double left = s->dwell_until_s - s->t_s;
        if (left > 0)
            sim_wait(sim, left);
        depart_if_due(sim);
    }
    double x0 = s->x_m, v0 = s->v_ms, t0 = s->t_s;
    StepInfo info;
    s->notch = notch;
    row_start(sim);
    SimStatus st = advance(m, s, notch, &info, x_stop_m);
    assert(sim_step_sane(x0, t0, s->x_m, s->v_ms, s->t_s));
    ROWSRC(sim)->effort_N = info.effort_N;
    ROWSRC(sim)->resist_N = info.resist_N;
    sim->row.notch = notch;
    if (st == SIM_NO_MOTION || (st == SIM_STALLED && s->x_m == x0))
        return st; /* nothing happened: what the state carries for the next row stays for it */
    row_fields(sim, notch);
    s->rest_s = 0;
    s->stopped_at = -1;
    overspeed_after_step(sim, x0, v0);
    decel_after_step(sim, x0, v0,
                     m->dx_m == DECEL_WINDOW_M && !CARRY(s)->win_open && (x_stop_m == INFINITY || x_stop_m >= next_grid_m(m, x0) - 1e-9));
    stations_after_step(sim, &info);
    if (s->finished)
        return SIM_FINISHED;
    return st;
}

SimStatus sim_step(Sim *sim, double notch)
{
    return sim_step_to(sim, notch, INFINITY);
}

void sim_preview(const Sim *sim, double notch, SimPreview *out)
{
    SimState s = sim->s;
    double t0 = s.t_s, f0 = s.fuel_l;
    out->status = advance(&sim->m, &s, notch, NULL, INFINITY);
    out->v_ms = s.v_ms;
    out->x_m = s.x_m;
    out->dt_s = s.t_s - t0;
    out->fuel_l = s.fuel_l - f0;
}

double sim_accel_now(const Sim *sim, double notch)
{
    return model_accel(&sim->m, sim->s.x_m, sim->s.v_ms, notch, NULL, NULL);
}

/* One step of sim_run: to the next grid point, or to the controller's next change before it. */
static SimStatus run_step(Sim *sim, Controller *c)
{
    double notch = c->decide(c->self, sim);
    double x_stop = INFINITY;
    if (c->next_change_m) {
        double xc = c->next_change_m(c->self, sim);
        if (xc > sim->s.x_m + 1e-6)
            x_stop = xc;
    }
    return sim_step_to(sim, notch, x_stop);
}

SimStatus sim_run(Sim *sim, Controller *c, SimRowFn row_fn, void *row_ctx)
{
    /* bound the work: a controller that makes no progress cannot loop for ever */
    long budget = 20L * (long)(sim->m.length_m / sim->m.dx_m + 1) + 100000L;
    SimStatus end = SIM_NO_MOTION;
    while (budget-- > 0) {
        SimStatus st = run_step(sim, c);
        if (st == SIM_NO_MOTION || st == SIM_STALLED) {
            /* at rest: the controller may act differently now (leave after a stop) */
            if (st == SIM_STALLED || sim->s.at_rest) {
                SimStatus st2 = run_step(sim, c);
                if (st2 == SIM_NO_MOTION || st2 == SIM_STALLED) {
                    sim->stall_km = sim->s.x_m / 1000.0;
                    if (st2 == SIM_STALLED) {
                        const RouteCell *cell = cell_at(&sim->m, sim->s.x_m);
                        add_event(sim, EV_STALL, -1, cell->grade * 1000.0);
                    }
                    end = st2;
                    break;
                }
                st = st2;
            }
        }
        if (row_fn && row_fn(row_ctx, sim, sim_row(sim)) < 0) {
            sim->end_status = SIM_NO_MOTION;
            return SIM_NO_MOTION;
        }
        if (st == SIM_FINISHED) {
            end = SIM_FINISHED;
            break;
        }
    }
    if (budget < 0)
        sim->stall_km = sim->s.x_m / 1000.0;
    sim->end_status = end;
    /* the last row: the state where the run ended, no step after it */
    if (row_fn && row_fn(row_ctx, sim, sim_end_row(sim)) < 0)
        return SIM_NO_MOTION;
    return end;
}
