/* The debrief (src/debrief.h): two hand-made drives of a 3-station line, every figure worked
 * out by hand below — section cuts (a train at rest 50 m past a stop, its dwell), time and fuel
 * per section, where coasting and braking start, the worst section and its words. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "../src/debrief.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static Line line3(LineStation st[3])
{
    memset(st, 0, 3 * sizeof *st);
    const char *names[3] = {"Alba", "Buñol", "Cerro"};
    for (int i = 0; i < 3; i++) {
        st[i].km = 5.0 * i;
        st[i].stop = 1;
        strcpy(st[i].name, names[i]);
    }
    Line l;
    memset(&l, 0, sizeof l);
    l.stations = st;
    l.nstations = 3;
    l.length_km = 10;
    return l;
}

/* km, time s, speed km/h, notch from here, fuel so far */
static const DrivePt drv[] = {
    {0, 0, 0, 6, 0},        {2, 100, 80, 6, 5},   {4, 190, 80, -2, 10}, /* no coasting, brakes at km 4 */
    {5.05, 260, 0, 0, 10.2},                                           /* at rest 50 m past Buñol */
    {5.05, 320, 0, 6, 10.5},                                           /* the dwell: leaves at 320 s */
    {7, 400, 90, 0, 15},    {9, 480, 60, -1, 15.3}, {10, 540, 0, 0, 15.4},
};
static const DrivePt plan[] = {
    {0, 0, 0, 6, 0},        {2, 110, 70, 0, 4},   {4.5, 220, 50, -1, 4.2}, {5, 270, 0, 0, 4.3},
    {5, 330, 0, 6, 4.5},    {6, 390, 70, 0, 7},   {9.5, 500, 40, -1, 7.3}, {10, 560, 0, 0, 7.4},
};

/* The sections of the first nd points of drv against np of the plan (2 sections). */
static Line cut(LineStation st[3], int nd, int np, DebriefSection s[2])
{
    Line l = line3(st);
    assert_int_equal(debrief_sections(&l, 150, drv, nd, np ? plan : NULL, np, s), 2);
    return l;
}

static void test_sections_by_hand(void **state)
{
    (void)state;
    LineStation st[3];
    DebriefSection s[2];
    Line l = cut(st, 8, 8, s);
    /* Alba → Buñol: the driver's cut at the dwell row (km 5.05 at rest, within 150 m) */
    assert_true(s[0].covered);
    assert_true(fabs(s[0].time_s - 320) < 1e-9 && fabs(s[0].fuel_l - 10.5) < 1e-9);
    assert_true(fabs(s[0].plan_time_s - 330) < 1e-9 && fabs(s[0].plan_fuel_l - 4.5) < 1e-9);
    assert_true(isnan(s[0].coast_km) && fabs(s[0].brake_km - 4) < 1e-9);
    assert_true(fabs(s[0].plan_coast_km - 2) < 1e-9 && fabs(s[0].plan_brake_km - 4.5) < 1e-9);
    /* Buñol → Cerro: 320 → 540 s, 10.5 → 15.4 l; the plan 330 → 560 s, 4.5 → 7.4 l */
    assert_true(fabs(s[1].time_s - 220) < 1e-9 && fabs(s[1].fuel_l - 4.9) < 1e-9);
    assert_true(fabs(s[1].plan_time_s - 230) < 1e-9 && fabs(s[1].plan_fuel_l - 2.9) < 1e-9);
    assert_true(fabs(s[1].coast_km - 7) < 1e-9 && fabs(s[1].plan_coast_km - 6) < 1e-9);
    assert_true(fabs(s[1].brake_km - 9) < 1e-9 && fabs(s[1].plan_brake_km - 9.5) < 1e-9);
    /* +6.0 l against +2.0 l: the first section is the worst */
    assert_int_equal(debrief_worst(s, 2), 0);
    char buf[256];
    debrief_loss_text(&l, &s[0], buf, sizeof buf);
    assert_string_equal(buf, "+6.0 l between Alba and Buñol, no coasting (the plan coasts from km 2.0)");
    debrief_why(&s[0], 1, buf, sizeof buf);
    assert_string_equal(buf, "no coast (plan km 2.0)");
    debrief_why(&s[1], 0, buf, sizeof buf);
    assert_string_equal(buf, "coasting started 1.0 km late");
    debrief_loss_text(&l, NULL, buf, sizeof buf);
    assert_string_equal(buf, "no section used more fuel than the plan");
}

/* A drive that ends at km 7 (aborted): the second section is not covered, no figures; without
 * a plan nothing is a loss. */
static void test_unfinished_and_no_plan(void **state)
{
    (void)state;
    LineStation st[3];
    DebriefSection s[2];
    cut(st, 6, 8, s);
    assert_true(s[0].covered && !s[1].covered);
    assert_true(isnan(s[1].time_s) && isnan(s[1].fuel_l));
    assert_true(fabs(s[1].plan_fuel_l - 2.9) < 1e-9);
    assert_int_equal(debrief_worst(s, 2), 0);
    cut(st, 8, 0, s);
    assert_true(isnan(s[0].plan_fuel_l) && fabs(s[0].fuel_l - 10.5) < 1e-9);
    assert_int_equal(debrief_worst(s, 2), -1);
    char buf[64];
    debrief_why(&s[0], 0, buf, sizeof buf);
    assert_string_equal(buf, "");
}

/* The optimizer's notch is the control of the step that ends at a point: moved to its start. */
/* A part (drive --from Buñol --to Cerro): a drive from rest at km 5 against the plan's rows from
 * its dwell at Buñol on.  Alba → Buñol is outside the part: not covered, no figures; Buñol →
 * Cerro: 0 → 220 s, 0 → 4.9 l; the plan 330 → 560 s, 4.5 → 7.4 l (+2.0 l: the worst). */
static void test_part_only_its_sections(void **state)
{
    (void)state;
    static const DrivePt part[] = {{5, 0, 0, 6, 0}, {7, 80, 90, 0, 4.5}, {9, 160, 60, -1, 4.8}, {10, 220, 0, 0, 4.9}};
    LineStation st[3];
    Line l = line3(st);
    DebriefSection s[2];
    assert_int_equal(debrief_sections_part(&l, 1, 2, 150, part, 4, plan + 4, 4, s), 2);
    assert_false(s[0].covered);
    assert_true(isnan(s[0].time_s) && isnan(s[0].fuel_l) && isnan(s[0].plan_time_s) && isnan(s[0].plan_fuel_l));
    assert_true(s[1].covered);
    assert_true(fabs(s[1].time_s - 220) < 1e-9 && fabs(s[1].fuel_l - 4.9) < 1e-9);
    assert_true(fabs(s[1].plan_time_s - 230) < 1e-9 && fabs(s[1].plan_fuel_l - 2.9) < 1e-9);
    assert_int_equal(debrief_worst(s, 2), 1);
}

/* Issue 26, finding 11: a wait at the origin before leaving is the first section's, so that the
 * sections add up to the whole drive (0.1 l of idling: 10.6 l to Buñol, 15.5 l in all). */
static void test_sections_add_up_to_the_drive(void **state)
{
    (void)state;
    DrivePt w[9];
    w[0] = (DrivePt){0, 0, 0, 0, 0}; /* 30 s at rest at Alba, idling */
    for (int i = 0; i < 8; i++) {
        w[i + 1] = drv[i];
        w[i + 1].time_s += 30;
        w[i + 1].fuel_l += 0.1;
    }
    LineStation st[3];
    Line l = line3(st);
    DebriefSection s[2];
    assert_int_equal(debrief_sections(&l, 150, w, 9, plan, 8, s), 2);
    assert_true(fabs(s[0].fuel_l - 10.6) < 1e-9 && fabs(s[0].time_s - 350) < 1e-9);
    assert_true(fabs(s[0].fuel_l + s[1].fuel_l - 15.5) < 1e-9);
}

static void test_from_plan_moves_the_notch(void **state)
{
    (void)state;
    OptimizePoint p[3] = {{0, 0, 0, 0, 0}, {0.1, 10, 30, 6, 0.2}, {0.2, 18, 40, 0, 0.3}};
    OptimizeReport rep;
    memset(&rep, 0, sizeof rep);
    rep.pts = p;
    rep.npts = 3;
    DrivePt *d;
    assert_int_equal(debrief_from_plan(&rep, &d), 3);
    assert_true(d[0].notch == 6 && d[1].notch == 0 && d[2].notch == 0);
    assert_true(d[1].km == 0.1 && d[1].time_s == 10 && d[1].speed_kmh == 30 && d[1].fuel_l == 0.2);
    free(d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sections_by_hand),
        cmocka_unit_test(test_unfinished_and_no_plan),
        cmocka_unit_test(test_part_only_its_sections),
        cmocka_unit_test(test_sections_add_up_to_the_drive),
        cmocka_unit_test(test_from_plan_moves_the_notch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
