/* The model against the paper (issue 11): Salvador Zuriaga 2016 Fig. 3-4 driven with the paper's own control,
 * the 592's tank-to-wheel efficiency by notch, a lower limit entered too fast, and advice
 * counts that do not depend on the distance step.  The paper's figures are its simulator's
 * output (its spreadsheet rows of Fig. 3–5; docs/physics.md has them beside ours), made with
 * its explicit v² rule (about 8 % fast over the first kilometre from rest); the tolerances are
 * the issue's. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "must.h"

#include "../src/driver.h"
#include "../src/script.h"
#include "../src/sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct World {
    Line  line;
    Stock stock;
    Sim   sim;
} World;

/* As `ecodrive run`: the stock's [effects] on. */
static void world_open(World *w, const char *line, double dx_km)
{
    EdError err;
    char why[256];
    memset(w, 0, sizeof *w);
    must_load(&w->line, line, &w->stock, "stock/592");
    SimOptions o;
    sim_options_default(&o);
    o.dx_km = dx_km;
    assert_int_equal(sim_options_stock_effects(&o, &w->stock, why, sizeof why), 0);
    assert_int_equal(sim_init(&w->sim, &w->line, &w->stock, &o, &err), 0);
}

static void world_close(World *w)
{
    sim_free(&w->sim);
    line_free(&w->line);
}

/* The rows at the km the paper prints (a row is the state at its km). */
typedef struct Probe {
    double km[4];
    SimRow row[4];
} Probe;

static int probe_row(void *ctx, const Sim *sim, const SimRow *r)
{
    (void)sim;
    Probe *p = ctx;
    for (int i = 0; i < 4; i++)
        if (fabs(r->km - p->km[i]) < 1e-9)
            p->row[i] = *r;
    return 0;
}

/* Salvador Zuriaga 2016 Fig. 3-4: notch 3 from Valencia Sant Isidre, notch 6 from km 0.2 (1350 rpm, then 1895). */
static void the_papers_control_gives_fig3_and_fig4(void **st)
{
    (void)st;
    World w;
    world_open(&w, "lines/valencia-cuenca", 0.1);
    static const ScriptRow rows[] = {{0, 3}, {0.2, 6}};
    Script sc = {.rows = (ScriptRow *)rows, .n = 2};
    ScriptCtl ctl;
    Controller c = script_controller(&ctl, &sc);
    Probe p = {.km = {1.0, 1.2, 4.7, 5.3}};
    sim_run(&w.sim, &c, probe_row, &p);
    double t12 = p.row[1].time_s, v10 = p.row[0].speed_kmh, f12 = p.row[1].fuel_l, v47 = p.row[2].speed_kmh;
    printf("# Salvador Zuriaga 2016 Fig. 3-4 | paper | before (issue 11) | now\n"
           "#   time at km 1.2     | 85 s     | 116.6 s   | %.1f s\n"
           "#   speed at km 1.0    | 77.6 km/h| 73.6 km/h | %.1f km/h\n"
           "#   fuel to km 1.2     | 4.59 l   | 5.41 l    | %.2f l\n"
           "#   speed at km 4.7    | 118.6    | 113.8     | %.1f km/h\n"
           "#   speed at km 5.3    | 121.4    | -         | %.1f km/h\n",
           t12, v10, f12, v47, p.row[3].speed_kmh);
    assert_true(fabs(t12 - 85.0) <= 0.10 * 85.0);
    assert_true(fabs(v10 - 77.6) <= 5.0);
    assert_true(fabs(f12 - 4.59) <= 0.15 * 4.59);
    assert_true(fabs(v47 - 118.6) <= 3.0);
    /* the row is the spreadsheet's: eq. 1 holds within it (effort - resistance = m_eff a) */
    const SimRow *r = &p.row[0];
    assert_true(fabs((r->effort_kN - r->resistance_kN) * 1000.0 * w.sim.m.inv_m_eff - r->accel_ms2) < 1e-9);
    assert_int_equal(r->notch, 6);
    world_close(&w);
}

/* Tank-to-wheel efficiency (%) of notch n at v km/h: wheel power over the fuel's heat
 * (35.8 MJ/l, diesel), the gear the speed puts the transmission in. */
static double ttw_pct(const Stock *s, int n, double v_kmh)
{
    double wheel_kW = stock_effort_kN(s, n, v_kmh) * v_kmh / 3.6;
    double fuel_kW = stock_fuel_lph(s, n, v_kmh) * s->engines * 35.8e3 / 3600.0;
    return 100.0 * wheel_kW / fuel_kW;
}

static double band_mean(const Stock *s, int n, double lo, double hi)
{
    double sum = 0;
    int k = 0;
    for (double v = lo; v <= hi + 1e-9; v += 1.0, k++)
        sum += ttw_pct(s, n, v);
    return sum / k;
}

/* The lesson the paper teaches: a part notch is the efficient way to start (notch 3 at
 * ~37 km/h turns ~33 % of the fuel into work at the wheel, notch 6 ~23 %), and no notch in
 * either gear beats what a diesel-hydraulic unit of that age can do (38 %). */
static void notch_efficiency_is_the_papers(void **st)
{
    (void)st;
    Stock s;
    must_load(NULL, NULL, &s, "stock/592");
    double n3 = band_mean(&s, 3, 30, 45), n6 = band_mean(&s, 6, 30, 45);
    printf("# tank-to-wheel 30-45 km/h: notch 3 %.1f %%, notch 6 %.1f %%\n", n3, n6);
    assert_true(n3 > n6 + 5.0);
    double worst = 0;
    for (int n = 1; n <= STOCK_NOTCHES; n++)
        for (double v = 1; v <= s.max_speed_kmh; v += 0.5)
            worst = fmax(worst, ttw_pct(&s, n, v));
    printf("# highest tank-to-wheel efficiency of any notch at any speed: %.1f %%\n", worst);
    assert_true(worst <= 38.0);
    /* the paper's notch-3 point: 23.4 kN at 36.7 km/h (Fig. 3, km 0.1), within 10 % */
    assert_true(fabs(stock_effort_kN(&s, 3, 36.7) - 23.4) <= 2.34);
    /* and notch 6 as Fig. 3 shows it: 52.9 kN at 39.8 km/h, 42.2 at 59.6 */
    assert_true(fabs(stock_effort_kN(&s, 6, 39.8) - 52.9) <= 1.0);
    assert_true(fabs(stock_effort_kN(&s, 6, 59.6) - 42.2) <= 1.0);
}

/* A head that enters a lower limit too fast overspeeds there, even when the step ends
 * exactly where the limit starts (the slip of judging the end against the step's own limit). */
static void entering_a_lower_limit_too_fast_is_overspeed(void **st)
{
    (void)st;
    World w;
    world_open(&w, "lines/demo", 0.1); /* 120 km/h, 60 from km 15.5 */
    Sim *sim = &w.sim;
    sim_place(sim, 15.4, 66.0, 0);
    assert_int_equal(sim->s.next_station, 2); /* Peñarroble (km 17.5) ahead */
    assert_true(sim_step_excess_kmh(sim, 15400.0, 66.0 / 3.6, 15500.0, 65.0 / 3.6) > 4.9);
    assert_true(sim_step_excess_kmh(sim, 15400.0, 66.0 / 3.6, 15500.0, 59.0 / 3.6) < 0);
    assert_int_equal(sim_step(sim, 0), SIM_MOVED);
    assert_true(fabs(sim->s.x_m - 15500.0) < 1e-6);
    assert_true(sim->s.v_ms * 3.6 > 61.0);
    assert_int_equal(sim->counts[EV_OVERSPEED], 1);
    assert_true(sim_row(sim)->advice & 1);
    /* one event for the section however often the train goes over again in it */
    for (int i = 0; i < 3; i++)
        sim_step(sim, 1);
    assert_int_equal(sim->counts[EV_OVERSPEED], 1);
    world_close(&w);
}

typedef struct Counts {
    double fuel_l, time_s;
    int over, decel, late;
} Counts;

static Counts coast_run(double dx_km)
{
    World w;
    world_open(&w, "lines/valencia-cuenca", dx_km);
    assert_int_equal(driver_run(&w.sim, DRIVER_COAST, NULL, NULL), SIM_FINISHED);
    Counts k = {w.sim.s.fuel_l, w.sim.s.t_s, w.sim.counts[EV_OVERSPEED], w.sim.counts[EV_DECEL],
                w.sim.counts[EV_LATE]};
    world_close(&w);
    return k;
}

/* The coast driver on valencia-cuenca at three steps: advice counts within one, fuel within 1 %. */
static void advice_counts_do_not_depend_on_dx(void **st)
{
    (void)st;
    static const double dx[] = {0.1, 0.05, 0.01};
    int n = getenv("ECODRIVE_VALGRIND") ? 2 : 3; /* the 1 m... 10 m run is slow under valgrind */
    Counts k[3];
    for (int i = 0; i < n; i++) {
        k[i] = coast_run(dx[i]);
        printf("# coast valencia-cuenca dx %.2f km: %.1f s %.2f l, overspeed %d, decel %d, late %d\n", dx[i],
               k[i].time_s, k[i].fuel_l, k[i].over, k[i].decel, k[i].late);
    }
    for (int i = 1; i < n; i++) {
        assert_true(abs(k[i].over - k[0].over) <= 1);
        assert_true(abs(k[i].decel - k[0].decel) <= 1);
        assert_true(abs(k[i].late - k[0].late) <= 1);
        assert_true(fabs(k[i].fuel_l - k[0].fuel_l) <= 0.01 * k[0].fuel_l);
    }
}

/* The virtual drivers keep every limit whatever the step, a lower limit that starts inside a
 * step included (demo: 120 km/h, 60 from km 15.5; at Δx 0.15 and 0.3 km that is mid-step). */
static void virtual_drivers_keep_every_limit_at_any_dx(void **st)
{
    (void)st;
    static const double dx[] = {0.5, 0.3, 0.15, 0.1, 0.05};
    for (int kind = 0; kind < 2; kind++)
        for (size_t i = 0; i < sizeof dx / sizeof dx[0]; i++) {
            World w;
            world_open(&w, "lines/demo", dx[i]);
            DriverParams p;
            driver_defaults(&p, kind ? DRIVER_COAST : DRIVER_FLATOUT);
            DriverCtl ctl;
            Controller c = driver_controller(&ctl, &p);
            assert_int_equal(sim_run(&w.sim, &c, NULL, NULL), SIM_FINISHED);
            if (w.sim.counts[EV_OVERSPEED] != 0)
                fail_msg("%s at dx %.2f km: %d overspeed event(s), worst +%.2f km/h", kind ? "coast" : "flatout", dx[i],
                         w.sim.counts[EV_OVERSPEED], w.sim.max_overspeed_kmh);
            world_close(&w);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(the_papers_control_gives_fig3_and_fig4),
        cmocka_unit_test(notch_efficiency_is_the_papers),
        cmocka_unit_test(entering_a_lower_limit_too_fast_is_overspeed),
        cmocka_unit_test(advice_counts_do_not_depend_on_dx),
        cmocka_unit_test(virtual_drivers_keep_every_limit_at_any_dx),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
