/* test_coach.c — a driver's habits measured and priced (src/habits.h, src/coach.h), issue 29.
 *
 * Runs made by virtual drivers with known parameters (004's coast driver at Vt 0.80 / 0.87 /
 * 0.95, braking at 0.4 / 0.6 / 0.8 m/s²; the flatout driver) on two lines (demo, 20 km, and
 * valencia-cuenca, 198 km): the measured habits give the parameters back (Vt ± 0.02, D ± 0.05
 * m/s²), and the fitted model's replay is close to the run.  Drivers who coast a known
 * distance early or late against the plan (the plan's own drive with its coasts moved, by the
 * replay controller's ZONE_COAST / ZONE_HOLD) are measured within 200 m of it.  The priced
 * habits add up to the run's gap to the plan within 10 % on valencia-cuenca and
 * valencia-aranjuez (every driver; on demo within 15 %), and a price follows the habit's size
 * (a constant fails). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include "../src/coach.h"
#include "../src/optimize.h"
#include "../src/script.h"
#include "../src/setup.h"
#include "must.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct World {
    RunSetup       rs;   /* line, stock and options as coach loads them (setup_load_err) */
    Line          *lp;
    SimOptions     opt;
    Sim            sim;
    DrivePt       *plan;
    int            nplan;
    double         plan_fuel_l;
} World;

typedef struct Pts {
    DrivePt *p;
    int      n, cap;
} Pts;

static int collect(void *ctx, const Sim *sim, const SimRow *r)
{
    (void)sim;
    Pts *b = ctx;
    if (b->n == b->cap) {
        b->cap = b->cap ? 2 * b->cap : 2048;
        b->p = realloc(b->p, sizeof *b->p * (size_t)b->cap);
        assert_non_null(b->p);
    }
    b->p[b->n++] = (DrivePt){r->km, r->time_s, r->speed_kmh, r->notch, r->fuel_l};
    return 0;
}

static void world_open(World *w, const char *line)
{
    memset(w, 0, sizeof *w);
    EdError err;
    setup_defaults(&w->rs);
    w->rs.line_arg = line;
    w->rs.stock_arg = "stock/592";
    if (setup_load_err(&w->rs, &err) != ED_GO_ON)
        fail_msg("%s:%d: %s", err.file, err.line, err.msg);
    w->opt = w->rs.opt;
    must(sim_init(&w->sim, &w->rs.line, &w->rs.stock, &w->opt, &err), &err);
    OptimizeOptions oo;
    optimize_options_default(&oo);
    Script sc;
    OptimizeReport rep;
    must(optimize_plan(&w->rs.line, &w->rs.stock, &w->opt, &oo, &sc, &rep, &err), &err);
    script_free(&sc);
    w->nplan = debrief_from_plan(&rep, &w->plan);
    w->plan_fuel_l = rep.fuel_l;
    optimize_report_free(&rep);
    assert_true(w->nplan > 10);
}

static void world_close(World *w)
{
    sim_free(&w->sim);
    free(w->plan);
    setup_free(&w->rs);
}

/* The run of a virtual driver, as points. */
static Pts drive_model(World *w, DriverKind kind, double vt, double d)
{
    DriverParams p;
    driver_defaults(&p, kind);
    if (kind == DRIVER_COAST)
        p.f = vt;
    p.decel_ms2 = d;
    DriverCtl dc;
    Controller c = driver_controller(&dc, &p);
    Pts b = {0};
    sim_reset(&w->sim);
    assert_int_equal(sim_run(&w->sim, &c, collect, &b), SIM_FINISHED);
    return b;
}

/* Under valgrind (the memory, not the statistics: release and ASan run every case) demo alone,
 * by one virtual driver of each kind: a long line's plan and replays are the same code, ten
 * times slower there. */
static int vg_long(const char *line)
{
    if (getenv("ECODRIVE_VALGRIND") && !strstr(line, "demo"))
        skip();
    return getenv("ECODRIVE_VALGRIND") != NULL;
}

/* The grid of virtual coast drivers both checks drive: Vt (share of the limit) × brake rate (m/s²) */
static const double vts[] = {0.80, 0.87, 0.95}, ds[] = {0.4, 0.6, 0.8};

/* The world of line, and the stride over the grid: 3 under valgrind on a long line (which
 * vg_long may skip, before anything is allocated), else 1. */
static int grid_world(World *w, const char *line)
{
    int every = vg_long(line) ? 3 : 1;
    world_open(w, line);
    return every;
}

static void recover_on(const char *line)
{
    World w;
    int every = grid_world(&w, line);
    for (int i = 0; i < 3; i += every)
        for (int j = 0; j < 3; j += every) {
            Pts b = drive_model(&w, DRIVER_COAST, vts[i], ds[j]);
            RunHabits h;
            habits_measure(&w.sim, b.p, b.n, NULL, 0, &h);
            DriverFit f;
            assert_int_equal(habits_fit_driver(&w.sim, &h, b.p, b.n, &f), 0);
            if (f.p.kind != DRIVER_COAST || fabs(f.p.f - vts[i]) > 0.02 || fabs(f.p.decel_ms2 - ds[j]) > 0.05)
                fail_msg("%s: coast driver Vt %.2f D %.2f fitted as %s Vt %.3f D %.3f", line, vts[i], ds[j],
                         f.p.kind == DRIVER_COAST ? "coast" : "flatout", f.p.f, f.p.decel_ms2);
            /* the fitted model replayed: within a few km/h of the run, the same time within 1 % */
            assert_true(f.rmse_kmh < 5.0);
            assert_true(fabs(f.time_error_s) < 0.01 * b.p[b.n - 1].time_s);
            free(b.p);
        }
    for (int j = 0; j < 3; j++) {
        Pts b = drive_model(&w, DRIVER_FLATOUT, 1, ds[j]);
        RunHabits h;
        habits_measure(&w.sim, b.p, b.n, NULL, 0, &h);
        DriverFit f;
        assert_int_equal(habits_fit_driver(&w.sim, &h, b.p, b.n, &f), 0);
        if (f.p.kind != DRIVER_FLATOUT || fabs(f.p.decel_ms2 - ds[j]) > 0.05 || f.rmse_kmh > 0.5)
            fail_msg("%s: flatout D %.2f fitted as %s D %.3f (RMSE %.2f km/h)", line, ds[j],
                     f.p.kind == DRIVER_COAST ? "coast" : "flatout", f.p.decel_ms2, f.rmse_kmh);
        /* a flatout model has no Vt or coast-below to be uncertain about (coach --json printed
         * the replay's uninitialised stack there: 4.6e-310) */
        if (!isnan(f.vt_se) || !isnan(f.c_se))
            fail_msg("%s: flatout D %.2f: Vt and coast-below uncertainties %g, %g (not NaN)", line, ds[j], f.vt_se,
                     f.c_se);
        free(b.p);
    }
    world_close(&w);
}

static void virtual_drivers_recovered_on_demo(void **state)
{
    (void)state;
    recover_on("lines/demo");
}

static void virtual_drivers_recovered_on_valencia_cuenca(void **state)
{
    (void)state;
    recover_on("lines/valencia-cuenca");
}

/* The plan's drive with every section's first coast moved by shift_km (+ later: traction held
 * on; − earlier: coasting from there), by the replay controller. */
static Pts drive_plan_shifted(World *w, double shift_km, DebriefSection *sec, int *nsec)
{
    int n = w->rs.line.nstations - 1;
    *nsec = debrief_sections(&w->rs.line, w->opt.stop_tolerance_m, w->plan, w->nplan, w->plan, w->nplan, sec);
    assert_int_equal(*nsec, n);
    CoachZone z[64];
    int nz = 0;
    for (int k = 0; k < n && nz < 64; k++) {
        double pc = sec[k].plan_coast_km;
        if (!isfinite(pc))
            continue;
        if (shift_km > 0)
            z[nz++] = (CoachZone){pc, pc + shift_km, ZONE_HOLD};
        else
            z[nz++] = (CoachZone){pc + shift_km, pc, ZONE_COAST};
    }
    CoachReplay rp = {w->plan, w->nplan, w->plan, w->nplan, z, nz, NAN, 0, NAN, 0};
    Pts b = {0};
    assert_int_equal(coach_replay(&w->sim, &rp, collect, &b), SIM_FINISHED);
    return b;
}

static void coast_point_early_and_late_within_200_m(void **state)
{
    (void)state;
    static const char *lines[] = {"lines/demo", "lines/valencia-cuenca"};
    static const double shifts[] = {-0.6, 0.6, 1.0};
    for (int li = 0; li < 2; li++) {
        if (li > 0 && vg_long(lines[li]))
            continue;
        World w;
        world_open(&w, lines[li]);
        DebriefSection sec[64], got[64];
        for (int s = 0; s < 3; s++) {
            int nsec;
            Pts b = drive_plan_shifted(&w, shifts[s], sec, &nsec);
            int n = debrief_sections(&w.rs.line, w.opt.stop_tolerance_m, b.p, b.n, w.plan, w.nplan, got);
            RunHabits h;
            habits_measure(&w.sim, b.p, b.n, got, n, &h);
            if (!(h.n_coast_sections > 0 && fabs(h.coast_offset_m - 1000.0 * shifts[s]) <= 200.0))
                fail_msg("%s: coasting moved %+.0f m, measured %+.0f m over %d sections", lines[li],
                         1000.0 * shifts[s], h.coast_offset_m, h.n_coast_sections);
            free(b.p);
        }
        world_close(&w);
    }
}

/* The run's priced habits against its gap to the plan. */
static RunCoach coach_of(World *w, const Pts *b)
{
    RunCoach c;
    char why[200];
    double fuel = b->p[b->n - 1].fuel_l;
    if (coach_run(&w->sim, b->p, b->n, fuel, w->plan, w->nplan, w->plan_fuel_l, &c, why, sizeof why) < 0)
        fail_msg("coach_run: %s", why);
    return c;
}

/* On line: every virtual driver's priced habits add up to its gap within tol, and the habits
 * replaced together (together_l) are the gap within 15 % (what no habit names; measured 89–95 %
 * on valencia-cuenca, 92–97 % on valencia-aranjuez, 100.3–100.7 % on demo).  With r27b's plans
 * (passing points kept within the early tolerance) the Vt 0.80 driver on valencia-aranjuez
 * summed to 113–116 %: the plan's first coast in a section was a coasting step of its
 * mixed-price cruise, and the saw-tooth replaced only to there kept the driver's 96 km/h cruise
 * where the plan cruises at 118 (7 l cheaper than the plan); the zones now take the plan's held
 * coast (99–100 %; valencia-cuenca 94–98 %, demo 91–110 %).  The Vt 0.80 driver
 * on the long lines, 400–530 s late, summed to 80–83 % when its saw-tooth cruise was priced as
 * two habits split at the plan's coast point (coasting early, then powering again: the slow
 * cruise kept the plan's coasts out of the power-again replay, +3.5 to +5.7 l of interaction);
 * priced as one (power_again) with full power not pricing the same km again: 96 %. */
static void gap_on(const char *line, double tol)
{
    World w;
    int every = grid_world(&w, line);
    for (int k = 0; k < 4; k += every)
        for (int j = 0; j < 3; j += every) {
            Pts b = k < 3 ? drive_model(&w, DRIVER_COAST, vts[k], ds[j]) : drive_model(&w, DRIVER_FLATOUT, 1, ds[j]);
            RunCoach c = coach_of(&w, &b);
            /* the replay with every habit is the run */
            assert_true(fabs(c.replay_fuel_l - c.fuel_l) < 0.005 * c.fuel_l);
            assert_true(c.gap_l > 5.0);
            double off = fabs(c.explained_l - c.gap_l) / c.gap_l;
            if (off > tol)
                fail_msg("%s %s Vt %.2f D %.2f (%+.0f s against the plan): habits add up to %.2f l, the gap is %.2f l "
                         "(replaced together %.2f l)",
                         line, k < 3 ? "coast" : "flatout", k < 3 ? vts[k] : 1.0, ds[j], c.time_s - c.plan_time_s,
                         c.explained_l, c.gap_l, c.together_l);
            /* the habits replaced together: the gap but what no habit names */
            assert_true(isfinite(c.together_l));
            assert_true(fabs(c.interaction_l - (c.together_l - c.explained_l)) < 1e-9);
            if (fabs(c.together_l - c.gap_l) > 0.15 * c.gap_l)
                fail_msg("%s %s Vt %.2f D %.2f: the habits replaced together %.2f l, the gap is %.2f l", line,
                         k < 3 ? "coast" : "flatout", k < 3 ? vts[k] : 1.0, ds[j], c.together_l, c.gap_l);
            assert_true(c.worst >= 0 && c.price[c.worst].litres > 0);
            free(b.p);
        }
    world_close(&w);
}

/* demo within 15 %: its Vt 0.87 drivers sum to 91–92 % (measured; together 100.5–100.6 %: full
 * power and the saw-tooth interact there, +1.0 l), the flatout 108–110 %, the others 100–104 % */
static void priced_habits_add_up_to_the_gap_on_demo(void **state)
{
    (void)state;
    gap_on("lines/demo", 0.15);
}

static void priced_habits_add_up_to_the_gap_on_valencia_cuenca(void **state)
{
    (void)state;
    gap_on("lines/valencia-cuenca", 0.10);
}

static void priced_habits_add_up_to_the_gap_on_valencia_aranjuez(void **state)
{
    (void)state;
    gap_on("lines/valencia-aranjuez", 0.10);
}

/* A price is the replay's difference, not a figure per habit: coasting 1.5 km late costs more
 * than 0.5 km late, the plan's own drive has no habit priced above 0.2 l, and the cost of
 * the late coast is in the coast_late habit. */
static void a_price_follows_the_habit(void **state)
{
    (void)state;
    World w;
    world_open(&w, "lines/demo");
    DebriefSection sec[64];
    int nsec;
    double litres[2];
    static const double late[] = {0.5, 1.5};
    for (int s = 0; s < 2; s++) {
        Pts b = drive_plan_shifted(&w, late[s], sec, &nsec);
        RunCoach c = coach_of(&w, &b);
        assert_true(c.price[HABIT_COAST_LATE].present);
        litres[s] = c.price[HABIT_COAST_LATE].litres;
        assert_true(litres[s] > 0.05);
        /* the late coast alone is near the whole gap (the plan's drive otherwise: measured 0.6 km
         * late 2.35 of 2.35 l, 1.5 km late 4.96 of 5.64 l, the held notch showing as full power
         * too), the habits together within 15 % */
        if (fabs(litres[s] - c.gap_l) > 0.15 * c.gap_l + 0.05 || fabs(c.explained_l - c.gap_l) > 0.15 * c.gap_l + 0.05)
            fail_msg("coasting %.1f km late: coast_late %.2f l, habits %.2f l, gap %.2f l", late[s], litres[s],
                     c.explained_l, c.gap_l);
        free(b.p);
    }
    if (!(litres[1] > 1.5 * litres[0]))
        fail_msg("coasting 1.5 km late priced %.2f l, 0.5 km late %.2f l", litres[1], litres[0]);
    Pts b = {0};
    CoachReplay rp = {w.plan, w.nplan, w.plan, w.nplan, NULL, 0, NAN, 0, NAN, 0};
    assert_int_equal(coach_replay(&w.sim, &rp, collect, &b), SIM_FINISHED);
    RunCoach c = coach_of(&w, &b);
    for (int k = 0; k < HABIT_COUNT; k++)
        if (c.price[k].present && fabs(c.price[k].litres) > 0.2)
            fail_msg("the plan's own drive: %s priced %.2f l", coach_habit_key((HabitKind)k), c.price[k].litres);
    assert_true(fabs(c.gap_l) < 0.01 * c.plan_fuel_l);
    free(b.p);
    world_close(&w);
}

/* Adherence to the advisory: the plan's own drive is in the band everywhere and answers every
 * cue at once; the plan coasting 1 km late answers the coast cue late (about the time 1 km takes
 * at its speed) and leaving the band costs fuel. */
static void advice_adherence_of_the_plan_and_of_a_late_coaster(void **state)
{
    (void)state;
    World w;
    world_open(&w, "lines/demo");
    Pts b = {0};
    CoachReplay rp = {w.plan, w.nplan, w.plan, w.nplan, NULL, 0, NAN, 0, NAN, 0};
    assert_int_equal(coach_replay(&w.sim, &rp, collect, &b), SIM_FINISHED);
    Adherence a;
    assert_int_equal(coach_adherence(&w.sim, b.p, b.n, w.plan, w.nplan, &a), 0);
    assert_true(a.in_band_share > 0.99);
    assert_true(fabs(a.litres_off_band) < 0.05);
    assert_true(a.cues[CUE_COAST] > 0 && a.cues_missed[CUE_COAST] == 0 && fabs(a.response_s[CUE_COAST]) < 2.0);
    free(b.p);
    DebriefSection sec[64];
    int nsec;
    b = drive_plan_shifted(&w, 1.0, sec, &nsec);
    assert_int_equal(coach_adherence(&w.sim, b.p, b.n, w.plan, w.nplan, &a), 0);
    if (!(a.response_s[CUE_COAST] > 10.0 && a.response_s[CUE_COAST] < 60.0))
        fail_msg("coasting 1 km late: response to the coast cue %.1f s", a.response_s[CUE_COAST]);
    assert_true(a.in_band_share < 0.95);
    if (!(a.litres_off_band > 1.0))
        fail_msg("coasting 1 km late: leaving the band cost %.2f l", a.litres_off_band);
    free(b.p);
    world_close(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(virtual_drivers_recovered_on_demo),
        cmocka_unit_test(virtual_drivers_recovered_on_valencia_cuenca),
        cmocka_unit_test(coast_point_early_and_late_within_200_m),
        cmocka_unit_test(priced_habits_add_up_to_the_gap_on_demo),
        cmocka_unit_test(priced_habits_add_up_to_the_gap_on_valencia_cuenca),
        cmocka_unit_test(priced_habits_add_up_to_the_gap_on_valencia_aranjuez),
        cmocka_unit_test(a_price_follows_the_habit),
        cmocka_unit_test(advice_adherence_of_the_plan_and_of_a_late_coaster),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
