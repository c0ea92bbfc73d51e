/* Engine tests: the analytic cases, the stop and stall rules, convergence against a
 * 1 m step, and the TrainRuns.jl peer cases (tests/peer, converged reference times). */
#define _GNU_SOURCE /* RTLD_NEXT: the allocation counter below */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "fixture.h"
#include "must.h"

#include "../src/driver.h"
#include "../src/invariant.h"
#include "../src/script.h"
#include "../src/sim.h"

#include <cjson/cJSON.h>
#include <dlfcn.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#define G 9.80665

typedef struct World {
    Line  line;
    Stock stock;
    Sim   sim;
} World;

static void world_open(World *w, const char *line, const char *stock, double dx_km, int nx, const char *effect)
{
    EdError err;
    memset(w, 0, sizeof *w);
    must_load(&w->line, line, &w->stock, stock);
    SimOptions o;
    sim_options_default(&o);
    o.dx_km = dx_km;
    o.nx = nx;
    if (effect) {
        EffectInst e;
        char why[256];
        assert_int_equal(effect_parse_arg(effect, &e, why, sizeof why), 0);
        effects_enable(&o.effects, &e);
    }
    assert_int_equal(sim_init(&w->sim, &w->line, &w->stock, &o, &err), 0);
}

/* The ideal train (tests/stock/ideal: no resistance, no rotating mass) on line, one mass point,
 * the 0.1 km step: the cases a hand calculation checks. */
static void ideal_world(World *w, const char *line)
{
    world_open(w, line, "tests/stock/ideal", 0.1, 1, NULL);
}

/* (void *: also the fixture's close) */
static void world_close(void *obj)
{
    World *w = obj;
    sim_free(&w->sim);
    line_free(&w->line);
}

/* cmocka's fixture of the hand-calculation cases on level track: *st the ideal train on
 * lines/test-flat (ideal_world); closed after */
static void open_ideal_flat(void *w) { ideal_world(w, "lines/test-flat"); }
static int ideal_flat(void **st) { return fixture_new(st, sizeof(World), open_ideal_flat); }
static int world_teardown(void **st) { return fixture_free(st, world_close); }

/* a = F/m exactly: v² = 2·a·x and t = √(2x/a) at every grid point */
static void constant_net_force_on_level_track_gives_exact_v2_and_time(void **st)
{
    World *w = *st;
    double a = 100e3 / 100e3; /* 100 kN on 100 t */
    for (int k = 1; k <= 30; k++) {
        assert_int_equal(sim_step(&w->sim, 6), SIM_MOVED);
        double x = w->sim.s.x_m;
        assert_true(fabs(x - k * 100.0) < 1e-6);
        double v2 = w->sim.s.v_ms * w->sim.s.v_ms;
        if (fabs(v2 - 2 * a * x) > 1e-9 * (2 * a * x))
            fail_msg("v² = %.12g at x = %g, expected %.12g", v2, x, 2 * a * x);
        double t = sqrt(2 * x / a);
        if (fabs(w->sim.s.t_s - t) > 1e-9 * t)
            fail_msg("t = %.12g at x = %g, expected %.12g", w->sim.s.t_s, x, t);
    }
}

/* no resistance, no rotating mass: v²/2 + g·h is constant all the way down */
static void coasting_without_resistance_on_a_slope_conserves_energy(void **st)
{
    (void)st;
    World w;
    ideal_world(&w, "lines/test-descent");
    sim_place_m(&w.sim, 0, 10.0, 0);
    double e0 = 0.5 * 100.0 + G * model_altitude_m(&w.sim.m, -w.sim.m.mass_offset_m[0]);
    SimStatus s;
    do {
        s = sim_step(&w.sim, 0);
        /* the mass point is at the centre of the train, behind the head */
        double e = 0.5 * w.sim.s.v_ms * w.sim.s.v_ms + G * model_altitude_m(&w.sim.m, w.sim.s.x_m - w.sim.m.mass_offset_m[0]);
        if (fabs(e - e0) > 1e-9 * e0)
            fail_msg("energy %.12g J/kg at km %g, started at %.12g", e, w.sim.s.x_m / 1000, e0);
    } while (s == SIM_MOVED);
    assert_int_equal(s, SIM_FINISHED);
    world_close(&w);
}

/* a constant brake force from v stops the train at v²/2a, in v/a seconds */
static void braking_at_constant_deceleration_stops_at_v2_over_2a(void **st)
{
    World *w = *st;
    double v0 = 23.0, a = 1.0; /* −4: 100 kN on 100 t */
    sim_place_m(&w->sim, 0, v0, 0);
    SimStatus s;
    int steps = 0;
    while ((s = sim_step(&w->sim, -4)) == SIM_MOVED)
        steps++;
    assert_int_equal(s, SIM_STOPPED);
    double d = v0 * v0 / (2 * a);
    if (fabs(w->sim.s.x_m - d) > 1e-6)
        fail_msg("stopped at %.9f m, expected v²/2a = %.9f m", w->sim.s.x_m, d);
    if (fabs(w->sim.s.t_s - v0 / a) > 1e-6)
        fail_msg("stopped after %.9f s, expected v/a = %.9f s", w->sim.s.t_s, v0 / a);
    assert_true(w->sim.s.v_ms == 0 && w->sim.s.at_rest);
    /* and it stays at rest under the brake: no negative v², no motion */
    assert_int_equal(sim_step(&w->sim, -4), SIM_NO_MOTION);
    assert_true(w->sim.s.x_m == d || fabs(w->sim.s.x_m - d) < 1e-6);
}

/* a = 0: the step takes Δx/v, finite */
static void a_step_with_zero_acceleration_takes_dx_over_v(void **st)
{
    World *w = *st;
    sim_place_m(&w->sim, 0, 25.0, 0);
    assert_int_equal(sim_step(&w->sim, 0), SIM_MOVED);
    assert_true(fabs(w->sim.s.t_s - 100.0 / 25.0) < 1e-12);
    assert_true(fabs(sim_row(&w->sim)->dt_s - 4.0) < 1e-12);
    assert_true(w->sim.s.v_ms == 25.0);
}

/* a train that cannot climb is reported as stalled at km X, not looped for ever */
static void a_train_that_cannot_climb_is_reported_stalled(void **st)
{
    (void)st;
    World w;
    world_open(&w, "tests/lines/test-wall", "stock/592", 0.1, 0, "mass=mass_t:400");
    SimStatus s = driver_run(&w.sim, DRIVER_FLATOUT, NULL, NULL);
    assert_int_equal(s, SIM_STALLED);
    assert_true(w.sim.stall_km > 3.0 && w.sim.stall_km < 10.0);
    assert_int_equal(w.sim.counts[EV_STALL], 1);
    world_close(&w);
}

/* a scheduled stop: the train waits until the departure time, then goes on */
static void the_train_dwells_at_a_scheduled_stop_until_departure(void **st)
{
    (void)st;
    World w;
    world_open(&w, "lines/test-stop", "stock/592", 0.1, 0, NULL);
    assert_int_equal(driver_run(&w.sim, DRIVER_FLATOUT, NULL, NULL), SIM_FINISHED);
    const TimingResult *mid = &w.sim.timing[1];
    const LineStation *ms = &w.line.stations[1];
    assert_true(mid->stopped);
    assert_true(fabs(mid->stop_error_m) < 5.0);
    assert_true(mid->actual_s < ms->depart_s);          /* it was early … */
    assert_true(fabs(mid->depart_s - ms->depart_s) < 1e-6); /* … and left on time */
    assert_true(w.sim.timing[2].stopped);
    assert_int_equal(w.sim.counts[EV_MISSED_STOP], 0);
    world_close(&w);
}

static double run_script(const char *line, const char *script, double dx_km, double *fuel_l)
{
    World w;
    world_open(&w, line, "stock/592", dx_km, 0, NULL);
    Script sc;
    EdError err;
    must(script_load(&sc, script, 4, &err), &err);
    ScriptCtl ctl;
    Controller c = script_controller(&ctl, &sc);
    assert_int_equal(sim_run(&w.sim, &c, NULL, NULL), SIM_FINISHED);
    double t = w.sim.s.t_s;
    *fuel_l = w.sim.s.fuel_l;
    script_free(&sc);
    world_close(&w);
    return t;
}

/* Δx = 0.1 km within 0.2 % (time) and 0.5 % (fuel) of Δx = 1 m on valencia-cuenca */
static void dx_01_km_converges_to_a_1_m_run_on_valencia_cuenca(void **st)
{
    (void)st;
    double f1, f2;
    double t1 = run_script("lines/valencia-cuenca", "tests/data/vc-fixed.csv", 0.1, &f1);
    double t2 = run_script("lines/valencia-cuenca", "tests/data/vc-fixed.csv", 0.001, &f2);
    double et = 100 * fabs(t1 - t2) / t2, ef = 100 * fabs(f1 - f2) / f2;
    printf("# convergence valencia-cuenca: dx 0.1 km %.1f s %.2f l; dx 1 m %.1f s %.2f l; "
           "time %.3f %%, fuel %.3f %%\n", t1, f1, t2, f2, et, ef);
    assert_true(et <= 0.2);
    assert_true(ef <= 0.5);
}

/* TrainRuns.jl cases: our front times at the default step (Δx = 0.1 km, nx = length/Δx
 * centred mass points) within 0.2 % of the converged reference of a train whose mass is
 * spread evenly over its length (ours_fine_strip_time_s: a 0.1 m Heun solution of the same
 * model, the limit of centred mass points; NOTES.md §4). */
static void peer_cases_match_the_converged_reference_within_02_pct(void **st)
{
    (void)st;
    static const char *const cases[] = {"local_const", "local_slope", "local_speed", "longdistance_const",
                                        "longdistance_slope", "longdistance_speed", "freight_const",
                                        "freight_slope", "freight_speed"};
    double worst = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char dir[256], path[300];
        snprintf(dir, sizeof dir, "tests/peer/%s", cases[i]);
        snprintf(path, sizeof path, "%s/expected.json", dir);
        FILE *f = fopen(path, "rb");
        assert_non_null(f);
        static char buf[1 << 20];
        size_t n = fread(buf, 1, sizeof buf - 1, f);
        fclose(f);
        buf[n] = 0;
        cJSON *j = cJSON_Parse(buf);
        assert_non_null(j);
        char lp[300], sp[300], scp[300];
        snprintf(lp, sizeof lp, "%s/line", dir);
        snprintf(sp, sizeof sp, "%s/stock", dir);
        snprintf(scp, sizeof scp, "%s/script.csv", dir);
        World w;
        world_open(&w, lp, sp, 0.1, 0, NULL); /* the default step and mass points */
        Script sc;
        EdError err;
        assert_int_equal(script_load(&sc, scp, 4, &err), 0);
        ScriptCtl ctl;
        Controller c = script_controller(&ctl, &sc);
        sim_run(&w.sim, &c, NULL, NULL);
        const cJSON *pt;
        cJSON_ArrayForEach(pt, cJSON_GetObjectItem(j, "comparable"))
        {
            const char *label = cJSON_GetObjectItem(pt, "label")->valuestring;
            /* on level track the strip and one point are the same train: only slopes have both */
            const cJSON *strip = cJSON_GetObjectItem(pt, "ours_fine_strip_time_s");
            double ref = cJSON_GetObjectItem(pt, strip ? "ours_fine_strip_time_s" : "ours_fine_time_s")->valuedouble;
            int found = 0;
            for (int s = 0; s < w.line.nstations; s++)
                if (strcmp(w.line.stations[s].name, label) == 0 && w.sim.timing[s].reached) {
                    double t = w.sim.timing[s].actual_s - w.sim.origin_depart_s;
                    double e = 100 * fabs(t - ref) / ref;
                    if (e > worst)
                        worst = e;
                    if (e > 0.2)
                        fail_msg("%s %s: %.3f s against %.3f s (%.3f %%)", cases[i], label, t, ref, e);
                    found = 1;
                }
            assert_true(found);
        }
        script_free(&sc);
        world_close(&w);
        cJSON_Delete(j);
    }
    printf("# peer cases: worst deviation from the converged reference %.3f %%\n", worst);
}

static double always_idle(void *self, const Sim *sim)
{
    (void)sim;
    ++*(int *)self;
    return 0;
}

/* Rows of a run, kept for the script tests. */
typedef struct Kept { SimRow row[4096]; int n; } Kept;

static int keep_row(void *ctx, const Sim *sim, const SimRow *r)
{
    (void)sim;
    Kept *k = ctx;
    if (k->n < 4096)
        k->row[k->n++] = *r;
    return 0;
}

static SimStatus play(World *w, const ScriptRow *rows, int n, Kept *k)
{
    Script sc = {.rows = (ScriptRow *)rows, .n = n};
    ScriptCtl ctl;
    Controller c = script_controller(&ctl, &sc);
    k->n = 0;
    return sim_run(&w->sim, &c, keep_row, k);
}

/* Script rows at their own km (issue 11, item 5): a brake row between grid points acts there
 * (it acted from the next grid point, and the train overran the terminus), and a row written
 * at a stop's km applies when the train leaves that stop, wherever within the tolerance it came
 * to rest (the run ended "stopped short" when it stopped before the row's km). */
static void script_rows_apply_at_their_own_km(void **st)
{
    (void)st;
    static Kept k;
    World w;
    world_open(&w, "lines/test-stop", "stock/592", 0.1, 0, NULL);
    static const ScriptRow brake[] = {{0, 6}, {3, 0}, {9.7204, -4}};
    assert_int_equal(play(&w, brake, 3, &k), SIM_FINISHED);
    int at = -1;
    for (int i = 0; i < k.n; i++)
        if (fabs(k.row[i].km - 9.7204) < 1e-9)
            at = i;
    assert_true(at > 0);
    assert_true(k.row[at].notch == -4 && k.row[at - 1].notch == 0);
    const TimingResult *end = &w.sim.timing[w.line.nstations - 1];
    assert_true(end->stopped && w.sim.s.x_m <= w.sim.m.length_m + 1e-6);
    world_close(&w);

    world_open(&w, "lines/test-stop", "stock/592", 0.1, 0, NULL);
    static const ScriptRow stop[] = {{0, 6}, {2, 0}, {4.5, -3}, {5, -3}, {5, 6}, {9.5, -4}};
    assert_int_equal(play(&w, stop, 6, &k), SIM_FINISHED);
    const TimingResult *mid = &w.sim.timing[1];
    assert_true(mid->stopped && mid->stop_error_m < -20); /* came to rest well short of km 5 */
    assert_true(w.sim.timing[w.line.nstations - 1].reached); /* and left again for the terminus */
    world_close(&w);
}

/* The terminus is judged like any other stop (issue 15, item 1): where the train comes to
 * rest within the stop tolerance of its km, past the end of the line too (the track runs on
 * level there).  Braking into the end at 10 km/h and at 2 km/h counts the stop (it counted a
 * missed stop the moment the head reached the end at any speed); at 80 km/h the train runs
 * to the window's end and the stop is missed. */
static void the_terminus_stop_counts_where_the_train_comes_to_rest(void **st)
{
    (void)st;
    static const double v_kmh[] = {10, 2, 80};
    for (int k = 0; k < 3; k++) {
        World w;
        world_open(&w, "lines/test-flat", "stock/592", 0.1, 0, NULL);
        double end_m = w.sim.m.length_m, xs = w.line.stations[w.line.nstations - 1].km * 1000.0;
        assert_true(fabs(end_m - xs) < 1e-6);
        /* placed 300 m short (closer, the terminus would count as behind it), then held
         * at the speed in 0.5 m steps up to 0.3 m short of the end */
        sim_place_m(&w.sim, end_m - 300, v_kmh[k] / 3.6, 600);
        while (w.sim.s.x_m < end_m - 0.3)
            sim_step_to(&w.sim, w.sim.s.v_ms * 3.6 < v_kmh[k] ? 1 : 0, fmin(w.sim.s.x_m + 0.5, end_m - 0.3));
        printf("# terminus: %.1f km/h at %.1f m short of the end\n", w.sim.s.v_ms * 3.6, end_m - w.sim.s.x_m);
        assert_true(fabs(w.sim.s.v_ms * 3.6 - v_kmh[k]) < 0.5 * v_kmh[k]);
        double notch = k < 2 ? -0.5 : 0;
        SimStatus s = SIM_MOVED;
        for (int n = 0; n < 1000 && s != SIM_FINISHED; n++)
            s = sim_step(&w.sim, notch);
        assert_int_equal(s, SIM_FINISHED);
        const TimingResult *t = &w.sim.timing[w.line.nstations - 1];
        if (k < 2) {
            assert_int_equal(w.sim.counts[EV_STOP], 1);
            assert_int_equal(w.sim.counts[EV_MISSED_STOP], 0);
            assert_true(t->stopped);
            assert_true(w.sim.s.v_ms == 0 && w.sim.s.x_m > end_m); /* at rest past the end */
            assert_true(fabs(t->stop_error_m - (w.sim.s.x_m - xs)) < 1e-9 && t->stop_error_m < 150);
        } else {
            assert_int_equal(w.sim.counts[EV_STOP], 0);
            assert_int_equal(w.sim.counts[EV_MISSED_STOP], 1);
            assert_true(fabs(w.sim.s.x_m - (xs + 150)) < 1e-6);
        }
        world_close(&w);
    }
}

/* Gear-shift hysteresis (issue 11, item 9): second gear from 90 km/h, first again only below
 * 87; in between the transmission stays in the gear it is in, and rpm and fuel follow it. */
static void the_gear_shift_has_hysteresis(void **st)
{
    (void)st;
    World w;
    world_open(&w, "lines/test-flat", "stock/592", 0.1, 0, NULL);
    sim_place(&w.sim, 0.5, 95.0, 0);
    int band = 0, below = 0;
    while (w.sim.s.v_ms * 3.6 > 84.0 && sim_step(&w.sim, 0) == SIM_MOVED) {
        const SimRow *r = sim_row(&w.sim);
        if (r->speed_kmh < 90.0 && r->speed_kmh > 87.5) {
            band++;
            assert_int_equal(r->gear, 2); /* coming down: still second gear */
            assert_true(fabs(r->fuel_lph_engine - stock_fuel_lph_in(&w.stock, 2, 0, r->speed_kmh)) < 1e-12);
        }
        if (r->speed_kmh < 86.5) {
            below++;
            assert_int_equal(r->gear, 1);
        }
    }
    assert_true(band >= 3 && below >= 1);
    world_close(&w);
}

/* A train standing at the origin with no traction is "stopped short" at once (found by
 * fuzzing: the origin was not marked at rest, and the run spun through its whole budget);
 * a stock too slow for a whole step in any notch still leaves the origin. */
static void a_train_at_rest_is_known_to_be_at_rest(void **st)
{
    (void)st;
    World w;
    world_open(&w, "lines/test-stop", "stock/592", 0.1, 0, NULL);
    int calls = 0;
    Controller idle = {.name = "idle", .decide = always_idle, .self = &calls};
    assert_int_equal(sim_run(&w.sim, &idle, NULL, NULL), SIM_NO_MOTION);
    assert_true(calls <= 3);
    assert_true(w.sim.stall_km == 0);
    world_close(&w);

    world_open(&w, "lines/test-stop", "stock/592", 0.1, 0, NULL);
    sim_free(&w.sim);
    w.stock.max_speed_kmh = 3; /* a 3 km/h stock: every notch passes 2 km/h within 100 m */
    SimOptions o;
    sim_options_default(&o);
    EdError err;
    assert_int_equal(sim_init(&w.sim, &w.line, &w.stock, &o, &err), 0);
    assert_int_equal(driver_run(&w.sim, DRIVER_FLATOUT, NULL, NULL), SIM_FINISHED);
    assert_true(w.sim.s.x_m > 9000);
    world_close(&w);
}

/* The allocation counter: this program's malloc, calloc and realloc count the calls while
 * `counting` is set and hand them on to the next definition (libc's; ASan's and valgrind's,
 * which replace libc's, under those), so the count holds under every tree the suite runs. */
static volatile int counting;
static volatile long n_allocs;
static void *(*next_malloc)(size_t);
static void *(*next_calloc)(size_t, size_t);
static void *(*next_realloc)(void *, size_t);

static void find_next(void)
{
    next_malloc = (void *(*)(size_t))dlsym(RTLD_NEXT, "malloc");
    next_calloc = (void *(*)(size_t, size_t))dlsym(RTLD_NEXT, "calloc");
    next_realloc = (void *(*)(void *, size_t))dlsym(RTLD_NEXT, "realloc");
}

/* dlsym allocates nothing on success; an allocation asked for while the names are looked
 * up (some loaders' dlerror state) is served from here and never freed */
static unsigned char boot_heap[4096] __attribute__((aligned(16)));
static size_t boot_used;
static int finding;

static void *boot_alloc(size_t n)
{
    size_t sz = (n + 15) & ~(size_t)15;
    if (boot_used + sz > sizeof boot_heap)
        return NULL;
    void *p = boot_heap + boot_used;
    boot_used += sz;
    return p; /* zeroed: static storage, never reused */
}

static void find_once(void)
{
    finding = 1;
    find_next();
    finding = 0;
}

void *malloc(size_t n)
{
    if (!next_malloc) {
        if (finding)
            return boot_alloc(n);
        find_once();
    }
    if (counting)
        n_allocs++;
    return next_malloc(n);
}

void *calloc(size_t k, size_t n)
{
    if (!next_calloc) {
        if (finding)
            return n && k > SIZE_MAX / n ? NULL : boot_alloc(k * n);
        find_once();
    }
    if (counting)
        n_allocs++;
    return next_calloc(k, n);
}

void *realloc(void *p, size_t n)
{
    if (!next_realloc) {
        if (finding)
            return NULL; /* nothing to grow: nothing was allocated yet */
        find_once();
    }
    if (counting)
        n_allocs++;
    return next_realloc(p, n);
}

/* a step allocates nothing: no malloc, calloc or realloc in 1000 steps (with the driver's
 * previews), counted by the wrappers above */
static void a_step_allocates_nothing(void **st)
{
    (void)st;
    /* the counter must see an allocation, or the check below could not fail */
    void *(*volatile alloc)(size_t) = malloc;
    counting = 1;
    n_allocs = 0;
    free(alloc(16));
    counting = 0;
    if (n_allocs != 1) {
        printf("# malloc is not interposable in this build: the allocation count is not checked\n");
        skip();
    }
    World w;
    world_open(&w, "lines/valencia-cuenca", "stock/592", 0.1, 8, "curve=rockl");
    DriverParams p;
    driver_defaults(&p, DRIVER_FLATOUT);
    DriverCtl dc;
    Controller c = driver_controller(&dc, &p);
    sim_step(&w.sim, c.decide(c.self, &w.sim));
    n_allocs = 0;
    counting = 1;
    int i;
    for (i = 0; i < 1000 && !w.sim.s.finished; i++)
        sim_step(&w.sim, c.decide(c.self, &w.sim));
    counting = 0;
    if (n_allocs != 0)
        fail_msg("%ld allocations in %d steps", n_allocs, i);
    assert_int_equal(i, 1000);
    world_close(&w);
}

/* The step's traction (a table per notch and whole km/h) is traction.csv interpolated, on
 * the shipped stock (rows on whole km/h) and on a copy whose rows fall between (the long way
 * for the cells holding them), and the traction share scales it. */
static void check_traction(const Stock *stock, const char *effect, double share)
{
    Line line;
    EdError err;
    must_load(&line, "lines/test-flat", NULL, NULL);
    SimOptions o;
    sim_options_default(&o);
    o.nx = 1;
    if (effect) {
        EffectInst e;
        char why[256];
        assert_int_equal(effect_parse_arg(effect, &e, why, sizeof why), 0);
        effects_enable(&o.effects, &e);
    }
    Sim sim;
    assert_int_equal(sim_init(&sim, &line, stock, &o, &err), 0);
    int checked = 0;
    for (int n = 1; n <= STOCK_NOTCHES; n++)
        for (double v_kmh = 0; v_kmh < stock->max_speed_kmh - 2.5; v_kmh += 0.137) {
            double eff;
            model_accel(&sim.m, 500.0, v_kmh / 3.6, n, &eff, NULL);
            double want = stock_effort_kN(stock, n, v_kmh) * 1000.0 * share;
            if (fabs(eff - want) > 1e-6 * (1 + fabs(want)))
                fail_msg("notch %d at %.3f km/h: %.6f N, traction.csv gives %.6f N", n, v_kmh, eff, want);
            checked++;
        }
    assert_true(checked > 5000);
    sim_free(&sim);
    line_free(&line);
}

static void the_steps_traction_is_traction_csv(void **st)
{
    (void)st;
    Stock s;
    must_load(NULL, NULL, &s, "stock/592");
    check_traction(&s, NULL, 1.0);
    check_traction(&s, "traction=0.5", 0.5);
    Stock between = s; /* rows off the whole km/h */
    for (int i = 1; i < between.nte; i++)
        between.te_speed_kmh[i] += 0.37;
    check_traction(&between, NULL, 1.0);
}

/* The cursor queries (a sweep along the line, sim_init's route grid) give the plain queries'
 * answers bit for bit: a 1 m sweep, then km visited out of order (the cursor left behind or
 * far ahead), on a line with curves, tunnels, headings and many limits. */
static void line_cursor_queries_equal_the_plain_ones(void **st)
{
    (void)st;
    Line l;
    must_load(&l, "lines/valencia-cuenca", NULL, NULL);
    LineCursor c = {0};
    long n = 0, same = 0;
    for (int pass = 0; pass < 2; pass++)
        for (long k = 0; k <= (long)(l.length_km * 1000) + 2; k++) {
            /* pass 1: a jumping order (k·7919 mod the length), and a point just past each limit's km */
            double km = pass == 0 ? k * 0.001 : (k * 7919 % (long)(l.length_km * 1000)) * 0.001;
            if (pass == 1 && k < l.nlimits)
                km = l.limits[k].km + 1e-10;
            n++;
            same += line_altitude_m_at(&l, km, &c) == line_altitude_m(&l, km)
                    && line_limit_kmh_at(&l, km, &c) == line_limit_kmh(&l, km)
                    && line_radius_m_at(&l, km, &c) == line_radius_m(&l, km)
                    && line_in_tunnel_at(&l, km, &c) == line_in_tunnel(&l, km)
                    && line_heading_deg_at(&l, km, &c) == line_heading_deg(&l, km);
        }
    assert_true(l.ncurves > 10 && l.ntunnels > 0 && l.nheadings > 1 && l.nlimits > 10);
    assert_int_equal(same, n);
    line_free(&l);
}

/* The braking curve, one cell per run of the line limit (driver.c), is the scan of every cell
 * within braking reach it replaced, to the last bit: every 37 m of valencia-cuenca (997 m under
 * valgrind) at 1 m and 10 m cells, at three speeds, rates and margins. */
static double brake_curve_scan(const Sim *sim, double x_m, double decel, double margin_ms)
{
    const Model *m = &sim->m;
    double v0 = fmax(sim->s.v_ms, m->v_top_ms), best = INFINITY;
    int i0 = (int)(x_m / m->cell_m + 1e-9), i1 = (int)((x_m + v0 * v0 / (2.0 * decel) + m->dx_m + 50.0) / m->cell_m);
    for (int i = i0; i <= (i1 < m->ncells ? i1 : m->ncells - 1); i++) {
        double vc = fmax(m->cells[i].limit_kmh / 3.6 - margin_ms, 0);
        best = fmin(best, sqrt(vc * vc + 2.0 * decel * fmax(i * m->cell_m - x_m, 0)));
    }
    const Line *l = m->line;
    for (int i = sim->s.next_station; i < l->nstations; i++)
        if (l->stations[i].stop) {
            double d = l->stations[i].km * 1000.0 - x_m;
            best = fmin(best, d > 0 ? sqrt(2.0 * decel * d) : 0);
            break;
        }
    return best;
}

static void the_braking_curve_is_the_scan_of_every_cell(void **st)
{
    (void)st;
    const double dx[] = {0.001, 0.1};
    double every_m = getenv("ECODRIVE_VALGRIND") ? 997.0 : 37.0; /* the scan is slow under valgrind */
    long n = 0, same = 0;
    for (int g = 0; g < 2; g++) {
        World w;
        world_open(&w, "lines/valencia-cuenca", "stock/592", dx[g], 1, NULL);
        Sim *sim = &w.sim;
        for (double x = 0; x < sim->m.length_m; x += every_m) {
            while (sim->s.next_station < sim->m.line->nstations - 1
                   && sim->m.line->stations[sim->s.next_station].km * 1000.0 < x)
                sim->s.next_station++;
            for (int k = 0; k < 3; k++) {
                sim->s.v_ms = 10.0 * k;
                double decel = 0.2 + 0.3 * k, margin = 0.5 * k;
                n++;
                same += driver_brake_curve_margin_ms(sim, x, decel, margin) == brake_curve_scan(sim, x, decel, margin);
            }
        }
        world_close(&w);
    }
    assert_true(n > 1000);
    assert_int_equal(same, n);
}

/* Times in a line's files may pass 47 h (issue 28: a 10 000 km line runs longer): hours of 1 to 3
 * digits up to 999, minutes and seconds of exactly 2. */
static void line_times_pass_47_hours(void **state)
{
    (void)state;
    double t;
    assert_int_equal(line_parse_time("50:00:00", &t), 0);
    assert_true(t == 180000);
    assert_int_equal(line_parse_time("123:45", &t), 0);
    assert_true(t == 123 * 3600.0 + 45 * 60);
    assert_int_equal(line_parse_time("999:59:59", &t), 0);
    assert_int_equal(line_parse_time("8:05", &t), 0);
    assert_true(t == 8 * 3600.0 + 300);
    assert_int_equal(line_parse_time("1000:00", &t), -1);
    assert_int_equal(line_parse_time("8:0", &t), -1);
    assert_int_equal(line_parse_time("08:000", &t), -1);
    assert_int_equal(line_parse_time("08:60", &t), -1);
}

/* The engine's step invariant (issue 30, invariant.h): a step never goes back in km or time,
 * its speed is real (v² >= 0) and its time finite; a step that breaks it trips ALWAYS (the
 * asserts are on in every build of the Makefile: no NDEBUG). */
static void a_step_back_or_with_v2_below_zero_trips_the_step_invariant(void **state)
{
    (void)state;
    assert_true(sim_step_sane(100, 10, 110, 5, 11));
    assert_true(sim_step_sane(100, 10, 100, 0, 10)); /* at rest, no time: nothing happened */
    assert_false(sim_step_sane(100, 10, 99.9, 5, 11));   /* km back */
    assert_false(sim_step_sane(100, 10, 110, sqrt(-1.0), 11)); /* v² < 0 */
    assert_false(sim_step_sane(100, 10, 110, -0.1, 11));
    assert_false(sim_step_sane(100, 10, 110, 5, 9.9));   /* time back */
    assert_false(sim_step_sane(100, 10, 110, 5, INFINITY));
    assert_false(sim_step_sane(100, 10, NAN, 5, 11));
    /* and the macro trips on it: the child aborts (SIGABRT) */
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stderr))
            _exit(3);
        int ok = ALWAYS(sim_step_sane(100, 10, 99.9, 5, 11));
        _exit(ok ? 1 : 2);
    }
    int st;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFSIGNALED(st) && WTERMSIG(st) == SIGABRT);
}

int main(void)
{
/* a hand-calculation case on level track: its World made and freed by the fixture */
#define ON_IDEAL_FLAT(t) cmocka_unit_test_setup_teardown(t, ideal_flat, world_teardown)
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(line_times_pass_47_hours),
        cmocka_unit_test(a_step_back_or_with_v2_below_zero_trips_the_step_invariant),
        ON_IDEAL_FLAT(constant_net_force_on_level_track_gives_exact_v2_and_time),
        cmocka_unit_test(coasting_without_resistance_on_a_slope_conserves_energy),
        ON_IDEAL_FLAT(braking_at_constant_deceleration_stops_at_v2_over_2a),
        ON_IDEAL_FLAT(a_step_with_zero_acceleration_takes_dx_over_v),
        cmocka_unit_test(a_train_that_cannot_climb_is_reported_stalled),
        cmocka_unit_test(the_train_dwells_at_a_scheduled_stop_until_departure),
        cmocka_unit_test(dx_01_km_converges_to_a_1_m_run_on_valencia_cuenca),
        cmocka_unit_test(peer_cases_match_the_converged_reference_within_02_pct),
        cmocka_unit_test(a_step_allocates_nothing),
        cmocka_unit_test(script_rows_apply_at_their_own_km),
        cmocka_unit_test(the_terminus_stop_counts_where_the_train_comes_to_rest),
        cmocka_unit_test(the_gear_shift_has_hysteresis),
        cmocka_unit_test(a_train_at_rest_is_known_to_be_at_rest),
        cmocka_unit_test(the_steps_traction_is_traction_csv),
        cmocka_unit_test(line_cursor_queries_equal_the_plain_ones),
        cmocka_unit_test(the_braking_curve_is_the_scan_of_every_cell),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
