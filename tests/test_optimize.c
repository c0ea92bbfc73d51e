/* Optimizer tests on the small lines: the plan's structure (Howlett & Pudney: power,
 * hold, coast, brake; coasting earlier before a descent), the plan replayed as a script
 * gives the reported figures, timetable and stops kept, the ghost API.  Coarse speed
 * grid so they stay quick under ASan; the full lines are in tests/optimize_rel.sh. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "fixture.h"
#include "must.h"

#include "../src/driver.h"
#include "../src/optimize.h"
#include "../src/script.h"
#include "../src/sim.h"
#include "truth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct Case {
    Line  line;
    Stock stock;
    SimOptions so;
    OptimizeOptions oo;
    Script sc;
    OptimizeReport rep;
} Case;

static void case_open(Case *c, const char *line)
{
    memset(c, 0, sizeof *c);
    must_load(&c->line, line, &c->stock, "stock/592");
    sim_options_default(&c->so);
    optimize_options_default(&c->oo);
    c->oo.dv_kmh = 2.0;
}

static void case_plan(Case *c)
{
    EdError err;
    if (optimize_plan(&c->line, &c->stock, &c->so, &c->oo, &c->sc, &c->rep, &err) < 0)
        fail_msg("optimize_plan: %s", err.msg);
}

/* case_open, then case_plan: a case with the plan made */
static void case_planned(Case *c, const char *line)
{
    case_open(c, line);
    case_plan(c);
}

/* (void *: also the fixture's close) */
static void case_close(void *obj)
{
    Case *c = obj;
    script_free(&c->sc);
    optimize_report_free(&c->rep);
    line_free(&c->line);
}

/* cmocka's fixture of the tests on the planned test-stop: *st a Case, planned; closed after */
static void open_stop_planned(void *c) { case_planned(c, "lines/test-stop"); }
static int stop_planned(void **st) { return fixture_new(st, sizeof(Case), open_stop_planned); }
static int case_teardown(void **st) { return fixture_free(st, case_close); }

/* km where the last coasting phase before the final braking starts */
static double final_coast_km(const OptimizeReport *r)
{
    double km = NAN;
    for (int k = 1; k < r->npts; k++)
        if (r->pts[k].notch == 0 && r->pts[k - 1].notch > 0)
            km = r->pts[k - 1].km;
    return km;
}

static void level_line_plan_is_power_hold_coast_brake(void **st)
{
    (void)st;
    Case c;
    case_planned(&c, "lines/test-flat");
    const OptimizeReport *r = &c.rep;
    assert_true(r->npts > 50);
    /* power: the start under traction, in a part notch or above (notch 3 beats notch 6 at low
     * speed: stock/592/README.md), speed rising */
    assert_true(r->pts[1].notch >= 3);
    /* hold: notches alternate while the speed stays in a 3 km/h band */
    int best_changes = 0;
    for (int a = 1; a < r->npts; a++) {
        double lo = r->pts[a].speed_kmh, hi = lo;
        int changes = 0;
        for (int b = a + 1; b < r->npts && r->pts[b].notch >= 0; b++) {
            lo = fmin(lo, r->pts[b].speed_kmh);
            hi = fmax(hi, r->pts[b].speed_kmh);
            if (hi - lo > 3.0)
                break;
            changes += r->pts[b].notch != r->pts[b - 1].notch;
        }
        if (changes > best_changes)
            best_changes = changes;
    }
    assert_true(best_changes >= 3);
    /* coast: a long notch-0 phase; brake: only brakes after it, to the stop */
    double coast = final_coast_km(r);
    assert_false(isnan(coast));
    int first_brake = -1;
    for (int k = 0; k < r->npts; k++)
        if (r->pts[k].notch < 0) {
            first_brake = k;
            break;
        }
    assert_true(first_brake > 0);
    assert_true(r->pts[first_brake - 1].km - coast >= 2.0);
    for (int k = first_brake; k < r->npts; k++)
        assert_true(r->pts[k].notch <= 0);
    assert_true(r->finished);
    assert_true(r->worst_delay_s <= 0.0);
    assert_int_equal(r->decel_events, 0);
    assert_int_equal(r->overspeed_events, 0);
    /* the plan's invariant (issue 30, asserted at the end of optimize_plan): it holds here, and a
     * plan broken on purpose fails it (a notch out of range, km or time going back) */
    assert_true(optimize_plan_sane(&c.sc, r, &c.stock));
    int mid = c.sc.n / 2;
    double keep = c.sc.rows[mid].notch;
    c.sc.rows[mid].notch = STOCK_NOTCHES + 1;
    assert_false(optimize_plan_sane(&c.sc, NULL, &c.stock));
    c.sc.rows[mid].notch = -c.stock.brake_max_position - 1;
    assert_false(optimize_plan_sane(&c.sc, NULL, &c.stock));
    c.sc.rows[mid].notch = keep;
    keep = c.sc.rows[mid].km;
    c.sc.rows[mid].km = c.sc.rows[mid - 1].km - 0.1;
    assert_false(optimize_plan_sane(&c.sc, NULL, &c.stock));
    c.sc.rows[mid].km = keep;
    keep = c.rep.pts[10].time_s;
    c.rep.pts[10].time_s = c.rep.pts[9].time_s - 1;
    assert_false(optimize_plan_sane(NULL, &c.rep, &c.stock));
    c.rep.pts[10].time_s = keep;
    assert_true(optimize_plan_sane(&c.sc, &c.rep, &c.stock));
    case_close(&c);
}

static void steep_descent_makes_the_plan_coast_earlier(void **st)
{
    (void)st;
    Case flat, down;
    case_open(&flat, "lines/test-flat");
    case_open(&down, "lines/test-descent");
    case_plan(&flat);
    case_plan(&down);
    double kf = final_coast_km(&flat.rep), kd = final_coast_km(&down.rep);
    /* the descent starts at km 3: the plan stops powering before it */
    assert_true(kd < 3.0);
    assert_true(kd < kf - 1.0);
    assert_true(down.rep.fuel_l < flat.rep.fuel_l);
    assert_true(down.rep.worst_delay_s <= 0.0 && flat.rep.worst_delay_s <= 0.0);
    case_close(&flat);
    case_close(&down);
}

/* the script written to a file and driven by the engine gives the reported figures */
static void plan_replayed_as_script_gives_the_reported_figures(void **st)
{
    Case *c = *st;
    char path[64];
    snprintf(path, sizeof path, "/tmp/test_optimize_%ld.csv", (long)getpid());
    EdError err;
    assert_int_equal(script_write(path, c->sc.rows, c->sc.n, c->line.id, c->stock.id, "test", &err), 0);
    Script sc;
    assert_int_equal(script_load(&sc, path, c->stock.brake_max_position, &err), 0);
    remove(path);
    Sim sim;
    assert_int_equal(sim_init(&sim, &c->line, &c->stock, &c->so, &err), 0);
    ScriptCtl ctl;
    Controller k = script_controller(&ctl, &sc);
    assert_int_equal(sim_run(&sim, &k, NULL, NULL), SIM_FINISHED);
    assert_float_equal(sim.s.fuel_l, c->rep.fuel_l, 1e-9);
    assert_float_equal(sim.s.t_s, c->rep.time_s, 1e-9);
    /* the stop at Middle is made and its dwell kept; both arrivals on time */
    const TimingResult *mid = &sim.timing[1], *end = &sim.timing[2];
    assert_true(mid->stopped && end->stopped);
    assert_true(mid->delay_s <= 0 && end->delay_s <= 0);
    assert_true(mid->delay_s > -10 && end->delay_s > -10); /* not needlessly early */
    assert_true(mid->depart_s >= c->line.stations[1].depart_s - 1e-6);
    /* it stops at the mark, not anywhere within the engine's 150 m tolerance */
    assert_true(fabs(mid->stop_error_m) <= 5.5 && fabs(end->stop_error_m) <= 5.5);
    assert_int_equal(sim.counts[EV_DECEL] + sim.counts[EV_OVERSPEED] + sim.counts[EV_LATE], 0);
    assert_int_equal(sim.counts[EV_MISSED_STOP], 0);
    sim_free(&sim);
    script_free(&sc);
}

static double driver_fuel(const Case *c, DriverKind kind, double f, double *time_s)
{
    DriverParams p;
    driver_defaults(&p, kind);
    if (kind == DRIVER_COAST)
        p.f = f;
    Sim sim;
    EdError err;
    assert_int_equal(sim_init(&sim, &c->line, &c->stock, &c->so, &err), 0);
    DriverCtl dc;
    Controller k = driver_controller(&dc, &p);
    sim_run(&sim, &k, NULL, NULL);
    double fuel = sim.s.fuel_l;
    *time_s = sim.s.t_s;
    sim_free(&sim);
    return fuel;
}

static void plan_uses_less_fuel_than_drivers_that_are_not_later(void **st)
{
    Case *c = *st;
    double t;
    double fo = driver_fuel(c, DRIVER_FLATOUT, 1, &t);
    assert_true(t <= c->rep.time_s);
    assert_true(c->rep.fuel_l < 0.85 * fo);
    for (double f = 0.5; f <= 1.0001; f += 0.1) {
        double fc = driver_fuel(c, DRIVER_COAST, f, &t);
        if (t <= c->rep.time_s)
            assert_true(c->rep.fuel_l < fc);
    }
}

static void margin_makes_every_section_faster(void **st)
{
    (void)st;
    Case c;
    case_open(&c, "lines/test-flat");
    c.oo.margin_pct = 5;
    case_plan(&c);
    assert_true(c.rep.worst_delay_s <= -0.05 * 600 + 1e-6);
    assert_true(c.rep.worst_delay_s >= -0.05 * 600 - 15); /* within a grid step of the target */
    case_close(&c);
}

static void ghost_follows_the_plan(void **st)
{
    Case *c = *st;
    OptimizePoint g, g2;
    assert_int_equal(optimize_ghost_at(&c->rep, 0, &g), 0);
    assert_float_equal(g.km, 0, 1e-9);
    assert_true(g.notch > 0);
    /* during the dwell at Middle (km 5, 08:06–08:07) the ghost stands at the station */
    assert_int_equal(optimize_ghost_at(&c->rep, 390, &g), 0);
    assert_float_equal(g.km, 5.0, 0.15);
    assert_float_equal(g.speed_kmh, 0, 1e-9);
    double last = -1;
    for (double t = 0; t < c->rep.time_s + 60; t += 7) {
        assert_int_equal(optimize_ghost_at(&c->rep, t, &g2), 0);
        assert_true(g2.km >= last - 1e-9);
        last = g2.km;
    }
    assert_float_equal(last, 10.0, 0.15);
    double k = optimize_coast_from_km(&c->rep, 0);
    assert_false(isnan(k));
    assert_true(k > 0 && k < 5);
    assert_true(isnan(optimize_coast_from_km(&c->rep, 10.0)));
    OptimizeReport empty = {0};
    assert_int_equal(optimize_ghost_at(&empty, 0, &g), -1);
}

/* The plan's point nearest km (the first at or past it). */
static const OptimizePoint *plan_point_at(const OptimizeReport *r, double km)
{
    int k = 0;
    while (k + 1 < r->npts && r->pts[k].km < km)
        k++;
    return &r->pts[k];
}

/* Fuel of the plan from point p to its rest at km stop_km (its first point there). */
static double plan_fuel_to(const OptimizeReport *r, const OptimizePoint *p, double stop_km)
{
    for (int k = 0; k < r->npts; k++)
        if (r->pts[k].km >= stop_km - 0.01 && r->pts[k].speed_kmh <= 0)
            return r->pts[k].fuel_l - p->fuel_l;
    return NAN;
}

/* optimize_replan (the cab's DAS, issue 15): from a state on the plan it finds the plan's own
 * drive to the next stop again (on time, the fuel of the plan within 3 %, checked against the
 * plan's points, not the re-plan's code); from a state off the plan (15 km/h slower, 10 s
 * behind, between grid points) a drive that still makes the stop on time, from that state;
 * past the terminus it is an error. */
static void replan_from_any_state_keeps_the_timetable(void **st)
{
    Case *c = *st;
    EdError err;
    OptimizeReplanner *rp = optimize_replanner_new(&c->line, &c->stock, &c->so, &c->oo, &err);
    assert_non_null(rp);
    Sim sim;
    assert_int_equal(sim_init(&sim, &c->line, &c->stock, &c->so, &err), 0);
    const OptimizePoint *p = plan_point_at(&c->rep, 2.0);
    sim_place(&sim, p->km, p->speed_kmh, p->time_s);
    OptimizeReport r;
    assert_int_equal(optimize_replan(rp, &sim, &r, &err), 0);
    assert_true(r.finished);                       /* at rest at Middle */
    assert_true(r.worst_delay_s <= 0.5);
    assert_float_equal(r.pts[r.npts - 1].km, 5.0, 0.03);
    assert_float_equal(r.pts[0].km, p->km, 1e-9);
    assert_float_equal(r.pts[0].time_s, p->time_s, 1e-9);
    double plan_l = plan_fuel_to(&c->rep, p, 5.0);
    assert_true(r.fuel_l <= plan_l * 1.03 + 0.01);
    assert_true(r.fuel_l >= plan_l * 0.97 - 0.01);
    optimize_report_free(&r);
    /* off the plan, off the grid */
    sim_place(&sim, p->km + 0.037, fmax(p->speed_kmh - 15, 5), p->time_s + 10);
    assert_int_equal(optimize_replan(rp, &sim, &r, &err), 0);
    assert_true(r.finished);
    assert_true(r.worst_delay_s <= 0.5);
    assert_float_equal(r.pts[0].km, p->km + 0.037, 1e-9);
    assert_true(r.pts[1].time_s > r.pts[0].time_s);
    for (int k = 1; k < r.npts; k++)
        assert_true(r.pts[k].km >= r.pts[k - 1].km - 1e-9);
    optimize_report_free(&r);
    /* from the dwell at Middle: to End */
    sim_place_at_station(&sim, 1);
    assert_int_equal(optimize_replan(rp, &sim, &r, &err), 0);
    assert_true(r.finished);
    assert_float_equal(r.pts[r.npts - 1].km, 10.0, 0.03);
    optimize_report_free(&r);
    sim.s.finished = 1;
    assert_int_equal(optimize_replan(rp, &sim, &r, &err), -1);
    sim_free(&sim);
    optimize_replanner_free(rp);
}

/* optimize_replanner_prepare (issue 26: a re-plan at rest ≤ 50 ms): the next segment's
 * transitions built in slices while the train is still short of the stop (0 while there is
 * more to do, then 1); the re-plan at rest from the dwell then gives the same drive, point for
 * point and to the bit, as a re-planner that prepared nothing. */
static void replan_prepared_in_slices_is_the_cold_one(void **st)
{
    Case *c = *st;
    EdError err;
    OptimizeReplanner *warm = optimize_replanner_new(&c->line, &c->stock, &c->so, &c->oo, &err);
    OptimizeReplanner *cold = optimize_replanner_new(&c->line, &c->stock, &c->so, &c->oo, &err);
    assert_non_null(warm);
    assert_non_null(cold);
    Sim sim;
    assert_int_equal(sim_init(&sim, &c->line, &c->stock, &c->so, &err), 0);
    const OptimizePoint *p = plan_point_at(&c->rep, 2.0);
    sim_place(&sim, p->km, p->speed_kmh, p->time_s);
    int slices = 0, done = 0;
    while (!done && slices < 100000) {
        done = optimize_replanner_prepare(warm, &sim, 1e-5);
        assert_true(done >= 0);
        slices++;
    }
    assert_int_equal(done, 1);
    assert_true(slices > 1); /* in slices, resumed */
    assert_int_equal(optimize_replanner_prepare(warm, &sim, 1e-5), 1); /* ready */
    sim_place_at_station(&sim, 1);
    OptimizeReport a, b;
    assert_int_equal(optimize_replan(warm, &sim, &a, &err), 0);
    assert_int_equal(optimize_replan(cold, &sim, &b, &err), 0);
    assert_true(a.dp_transitions < b.dp_transitions / 2); /* the prepared one built nothing */
    assert_int_equal(a.npts, b.npts);
    for (int k = 0; k < a.npts; k++) {
        assert_true(a.pts[k].km == b.pts[k].km && a.pts[k].time_s == b.pts[k].time_s);
        assert_true(a.pts[k].speed_kmh == b.pts[k].speed_kmh && a.pts[k].notch == b.pts[k].notch);
        assert_true(a.pts[k].fuel_l == b.pts[k].fuel_l);
    }
    assert_true(a.fuel_l == b.fuel_l && a.time_s == b.time_s && a.delay_s == b.delay_s);
    optimize_report_free(&a);
    optimize_report_free(&b);
    /* forgotten: built again, the same drive */
    optimize_replanner_forget(warm);
    OptimizeReport r;
    assert_int_equal(optimize_replan(cold, &sim, &b, &err), 0);
    assert_int_equal(optimize_replan(warm, &sim, &r, &err), 0);
    assert_true(r.fuel_l == b.fuel_l && r.npts == b.npts);
    optimize_report_free(&r);
    optimize_report_free(&b);
    sim_free(&sim);
    optimize_replanner_free(warm);
    optimize_replanner_free(cold);
}

/* The line's wind switched on as the CLI does (setup.c), so the plan and the truth train
 * (which takes the line's [weather]) see the same air. */
/* The model as `ecodrive optimize` runs it: the stock's [effects] and the line's wind. */
static void case_effects_as_cli(Case *c)
{
    char why[128];
    assert_int_equal(sim_options_stock_effects(&c->so, &c->stock, why, sizeof why), 0);
    if (c->line.has_weather && c->line.nheadings > 0) {
        EffectInst e;
        char why[128];
        assert_int_equal(effect_parse("wind", "", &e, why, sizeof why), 0);
        effects_enable(&c->so.effects, &e);
    }
}

/* The plans at the default grids, driven through the truth train (its own forces and time
 * steps, not the engine), stay within 1 km/h of the lowest limit over the train's length
 * everywhere, make every stop, and the optimizer finds nothing broken in them.  Under
 * valgrind only demo (the full lines take minutes there). */
static void plans_driven_by_the_truth_train_keep_the_limits(void **st)
{
    (void)st;
    static const char *const lines[] = {"lines/demo", "lines/valencia-cuenca", "lines/cuenca-aranjuez"};
    int n = getenv("ECODRIVE_VALGRIND") ? 1 : 3;
    for (int k = 0; k < n; k++) {
        Case c;
        case_open(&c, lines[k]);
        c.oo.dv_kmh = 1.0;
        case_effects_as_cli(&c);
        case_plan(&c);
        char why[256];
        if (optimize_plan_fault(&c.rep, &c.line, &c.so, why, sizeof why))
            fail_msg("%s: the plan %s", lines[k], why);
        assert_true(c.rep.max_excess_kmh <= 1e-3);
        TruthDrive d;
        int rc = truth_drive_script(&c.line, &c.stock, c.sc.rows, c.sc.n, getenv("ECODRIVE_VALGRIND") ? 0.1 : 0.05, &d);
        print_message("%s: truth worst %+.2f km/h at km %.3f (%.1f km/h, limit %.0f), %d stops, %d missed\n", lines[k],
                      d.worst_excess_kmh, d.worst_km, d.worst_speed_kmh, d.worst_limit_kmh, d.stops_made, d.stops_missed);
        assert_int_equal(rc, 0);
        assert_int_equal(d.stops_missed, 0);
        assert_true(d.worst_excess_kmh <= 1.0);
        case_close(&c);
    }
}

/* Entering a lower limit: a step whose end is exactly where the limit starts, or which
 * crosses it, above the lower limit is over it (sim_step_excess_kmh) and the optimizer's
 * transition check refuses it; the same step under the lower limit is allowed. */
static void entering_a_lower_limit_too_fast_is_refused(void **st)
{
    (void)st;
    Case c;
    case_open(&c, "lines/demo");
    int i = 1;
    while (i < c.line.nlimits && !(c.line.limits[i].limit_kmh < c.line.limits[i - 1].limit_kmh))
        i++;
    assert_true(i < c.line.nlimits); /* demo has a lower limit ahead */
    double x = c.line.limits[i].km * 1000.0, lim = c.line.limits[i].limit_kmh;
    double fast = (lim + 5.0) / 3.6, slow = (lim - 1.0) / 3.6;
    Sim sim;
    EdError err;
    assert_int_equal(sim_init(&sim, &c.line, &c.stock, &c.so, &err), 0);
    double dx = sim.m.dx_m, alarm = c.so.decel_alarm_ms2;
    assert_true(sim_max_kmh(&sim, (x - dx) / 1000.0) > lim + 5.0); /* the step starts under the higher limit */
    /* ends exactly where the lower limit starts, at constant speed above it */
    assert_true(sim_step_excess_kmh(&sim, x - dx, fast, x, fast) > 4.0);
    assert_int_equal(optimize_step_allowed(&sim, alarm, x - dx, fast, x, fast), 0);
    /* crosses it inside the step */
    assert_true(sim_step_excess_kmh(&sim, x - dx / 2, fast, x + dx / 2, fast) > 4.0);
    assert_int_equal(optimize_step_allowed(&sim, alarm, x - dx / 2, fast, x + dx / 2, fast), 0);
    /* braking gently into it from above the lower limit: still over it at the step's end */
    assert_int_equal(optimize_step_allowed(&sim, alarm, x - dx, fast + 1.0, x, fast), 0);
    /* under the lower limit: allowed */
    assert_true(sim_step_excess_kmh(&sim, x - dx, slow, x, slow) < 0);
    assert_int_equal(optimize_step_allowed(&sim, alarm, x - dx, slow, x, slow), 1);
    sim_free(&sim);
    case_close(&c);
}

/* A timetable no plan can keep: optimize_plan still gives the fastest plan, and
 * optimize_plan_fault says where it is late. */
static void a_plan_that_cannot_keep_the_timetable_is_reported_broken(void **st)
{
    (void)st;
    Case c;
    case_open(&c, "lines/test-stop");
    c.line.stations[2].arrive_s -= 200; /* End: 3.5 min earlier */
    case_plan(&c);
    char why[256];
    assert_int_equal(optimize_plan_fault(&c.rep, &c.line, &c.so, why, sizeof why), 1);
    assert_non_null(strstr(why, "late at End"));
    case_close(&c);
    case_planned(&c, "lines/test-stop");
    assert_int_equal(optimize_plan_fault(&c.rep, &c.line, &c.so, why, sizeof why), 0);
    assert_string_equal(why, "");
    case_close(&c);
}

static void bad_options_are_errors_not_crashes(void **st)
{
    (void)st;
    Case c;
    case_open(&c, "lines/test-flat");
    EdError err;
    c.oo.dv_kmh = 0;
    assert_int_equal(optimize_plan(&c.line, &c.stock, &c.so, &c.oo, &c.sc, &c.rep, &err), -1);
    assert_non_null(strstr(err.msg, "speed grid"));
    c.oo.dv_kmh = 2;
    c.oo.from_station = 1;
    assert_int_equal(optimize_plan(&c.line, &c.stock, &c.so, &c.oo, &c.sc, &c.rep, &err), -1);
    case_close(&c);
}

int main(void)
{
/* a test of the planned test-stop: its Case made and freed by the fixture */
#define ON_STOP_PLANNED(t) cmocka_unit_test_setup_teardown(t, stop_planned, case_teardown)
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(level_line_plan_is_power_hold_coast_brake),
        cmocka_unit_test(steep_descent_makes_the_plan_coast_earlier),
        ON_STOP_PLANNED(plan_replayed_as_script_gives_the_reported_figures),
        ON_STOP_PLANNED(plan_uses_less_fuel_than_drivers_that_are_not_later),
        cmocka_unit_test(margin_makes_every_section_faster),
        ON_STOP_PLANNED(ghost_follows_the_plan),
        ON_STOP_PLANNED(replan_from_any_state_keeps_the_timetable),
        ON_STOP_PLANNED(replan_prepared_in_slices_is_the_cold_one),
        cmocka_unit_test(plans_driven_by_the_truth_train_keep_the_limits),
        cmocka_unit_test(entering_a_lower_limit_too_fast_is_refused),
        cmocka_unit_test(a_plan_that_cannot_keep_the_timetable_is_reported_broken),
        cmocka_unit_test(bad_options_are_errors_not_crashes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
