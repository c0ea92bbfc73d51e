/* bench_ui.c — see bench_ui.h. */
#include "bench_ui.h"
#include "bench_util.h"
#include "../ui/ui.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <time.h>

/* Mean and worst time of one frame (draw + doupdate), the model moved between frames. */
static void frames(const Ui *ui, Cab *c, int rows, int cols, int n, const char *what)
{
    resizeterm(rows, cols);
    double sum = 0, worst = 0;
    for (int i = 0; i < n; i++) {
        if (c->run.phase == CAB_DRIVING)
            cab_advance(c, 0.05); /* not timed: the engine's share */
        double t0 = bench_wall_s();
        cab_advise(&c->das, &c->run); /* a frame's advisory (ui_tick): the brake to the platform near a stop */
        ui_draw(ui, c);
        wnoutrefresh(stdscr);
        doupdate();
        double dt = bench_wall_s() - t0;
        sum += dt;
        if (dt > worst)
            worst = dt;
        if (c->run.phase == CAB_RESULTS)
            c->screen.graph = (c->screen.graph + 1) % 5;
    }
    printf("cab: %-28s %3dx%-3d %7.3f ms/frame (worst %.3f ms, %d frames)\n", what, cols, rows, sum / n * 1e3,
           worst * 1e3, n);
}

/* c made again on rs, as the cab starts a drive, recording nothing. */
static void fresh_cab(Cab *c, RunSetup *rs)
{
    EdError err;
    cab_free(c);
    cab_init(c, rs, &err);
    c->db_path = "/dev/null/none"; /* the bench records nothing */
}

/* Frames braking into Los Tejares as the advisory says (issue 26): the probes of the brake
 * positions held to rest are in every one of them. */
static void braking_frames(const Ui *ui, Cab *c, RunSetup *rs)
{
    for (int big = 0; big < 2; big++) {
        double t_first = NAN;
        for (int k = 0; k < c->das.plan.npts; k++)
            if (c->das.plan.pts[k].km >= 5.6) {
                t_first = c->das.plan.pts[k].time_s;
                break;
            }
        fresh_cab(c, rs);
        cab_ghost_plan(&c->das, &c->run, rs);
        sim_place(&c->run.sim, 5.6, 90, t_first);
        resizeterm(big ? 60 : 24, big ? 200 : 80);
        double sum = 0, worst = 0;
        int n = 0;
        while (!c->run.sim.s.at_rest && n < 5000) {
            double t0 = bench_wall_s();
            cab_advise(&c->das, &c->run);
            ui_draw(ui, c);
            wnoutrefresh(stdscr);
            doupdate();
            double dt = bench_wall_s() - t0;
            sum += dt;
            worst = dt > worst ? dt : worst;
            n++;
            cab_set_notch(&c->run, c->das.adv.notch);
            cab_advance(c, 0.05);
        }
        printf("cab: %-28s %3dx%-3d %7.3f ms/frame (worst %.3f ms, %d frames), at rest %+.0f m from it\n",
               "braking to a stop, advised", big ? 200 : 80, big ? 60 : 24, sum / (n ? n : 1) * 1e3, worst * 1e3, n,
               c->run.sim.timing[1].stopped ? c->run.sim.timing[1].stop_error_m : NAN);
    }
}

/* CPU share of the real loop at 8x: ui_tick, then the 40 ms key timeout. */
static void loop_cpu(Ui *ui, Cab *c, RunSetup *rs)
{
    fresh_cab(c, rs);
    cab_set_notch(&c->run, 6);
    c->run.comp_idx = 3;
    ui->utf8 = 1;
    resizeterm(24, 80);
    UiTick tick;
    double w0 = bench_wall_s(), c0 = bench_cpu_s();
    ui_tick_start(&tick, w0);
    while (bench_wall_s() - w0 < 10.0) {
        ui_tick(&tick, ui, c, bench_wall_s());
        napms(40);
    }
    double wall = bench_wall_s() - w0, cpu = bench_cpu_s() - c0;
    printf("cab: loop at %dx, 10 s wall: CPU %.2f %% (%.3f s), %ld frames, train at km %.2f\n",
           cab_compressions[c->run.comp_idx], 100.0 * cpu / wall, cpu, tick.frames, c->run.sim.s.x_m / 1000.0);
}

/* The same with the ghost and notch 6 held past its plan on vc: the loop re-plans (issue 15);
 * the longest turn of the loop is what a driver could see. */
static void loop_replans(const Ui *ui, Cab *c, RunSetup *vc)
{
    fresh_cab(c, vc);
    cab_ghost_plan(&c->das, &c->run, vc);
    cab_set_notch(&c->run, 6);
    c->run.comp_idx = 6;
    double worst_turn = 0;
    UiTick tick;
    double w0 = bench_wall_s(), c0 = bench_cpu_s();
    ui_tick_start(&tick, w0);
    while (bench_wall_s() - w0 < 10.0 && !cab_over(&c->run)) {
        double t0 = bench_wall_s();
        ui_tick(&tick, ui, c, t0);
        if (bench_wall_s() - t0 > worst_turn)
            worst_turn = bench_wall_s() - t0;
        napms(40);
    }
    double wall = bench_wall_s() - w0, cpu = bench_cpu_s() - c0;
    printf("cab: valencia-cuenca loop at %dx with the ghost, notch 6 held: %d re-plans (worst %.1f ms), longest turn %.1f ms, "
           "CPU %.2f %%, train at km %.2f\n",
           cab_compressions[c->run.comp_idx], c->das.replans, c->das.replan_ms_max, worst_turn * 1e3, 100.0 * cpu / wall,
           c->run.sim.s.x_m / 1000.0);
}

/* The mean and worst of a set of re-plans' times. */
typedef struct Times {
    double sum, worst;
    int    n;
} Times;

static void times_add(Times *t, double ms)
{
    t->sum += ms;
    t->worst = fmax(t->worst, ms);
    t->n++;
}

/* A re-plan at rest (issue 26): at, short of and past each stop of vc, early and late, the cab
 * re-plans from the state to cue the departure.  Prepared: the cab's loop built the segment's
 * transitions while the train drove to the stop (cab_replan_prepare, slices of CAB_PREPARE_S;
 * timed here from 2 km before the stop); cold: nothing kept (as after a skip that left no turn
 * of the loop to prepare in).  c is the cab loop_replans left on vc. */
static void replans_at_rest(Cab *c, const RunSetup *vc)
{
    Times rest = {0, 0, 0}, cold_t = {0, 0, 0};
    double slice_worst = 0;
    int slices = 0;
    for (int st = 1; st < vc->line.nstations - 1; st++) {
        if (!vc->line.stations[st].stop)
            continue;
        const double off_m[3] = {0, -40, 60}, late_s[2] = {-20, 90};
        for (int o = 0; o < 3; o++)
            for (int k = 0; k < 2; k++)
                for (int cold = 0; cold < 2; cold++) {
                    double t = vc->line.stations[st].arrive_s - vc->line.stations[0].depart_s + late_s[k];
                    if (cold) {
                        optimize_replanner_forget(c->das.replanner);
                    } else {
                        sim_place(&c->run.sim, vc->line.stations[st].km - 2.0, 0, t - 90);
                        for (int n = 0; n < 10000; n++) {
                            double w = bench_wall_s();
                            int done = cab_replan_prepare(&c->das, &c->run);
                            slice_worst = fmax(slice_worst, (bench_wall_s() - w) * 1e3);
                            slices++;
                            if (done)
                                break;
                        }
                    }
                    sim_place(&c->run.sim, vc->line.stations[st].km + off_m[o] / 1000.0, 0, t);
                    c->das.rest_replan_x_m = NAN;
                    c->run.paused = c->run.hold = 0;
                    c->screen.overlay = CAB_OV_NONE;
                    if (cab_replan(&c->das, &c->run) != 0)
                        continue;
                    if (getenv("BENCH_VERBOSE"))
                        printf("  re-plan at rest at %s %+.0f m %+.0f s, %s: %.1f ms, %.1f l, arrival %+.1f s, %d passes, %d blocks\n",
                               vc->line.stations[st].name, off_m[o], late_s[k], cold ? "cold" : "prepared",
                               c->das.replan_ms, c->das.live.fuel_l, c->das.live.delay_s, c->das.live.dp_passes, c->das.live.blocks);
                    times_add(cold ? &cold_t : &rest, c->das.replan_ms);
                }
    }
    printf("cab: re-plan at rest (valencia-cuenca, every stop: at, 40 m short, 60 m past; early, late), prepared while "
           "driving to the stop: %d re-plans, mean %.1f ms, worst %.1f ms (the preparing: %d turns of the loop, the "
           "longest %.1f ms); cold: mean %.1f ms, worst %.1f ms\n",
           rest.n, rest.sum / (rest.n ? rest.n : 1), rest.worst, slices, slice_worst, cold_t.sum / (cold_t.n ? cold_t.n : 1),
           cold_t.worst);
}

/* The results as the driver sees them: the score broken down, the debrief against the ghost's
 * plan (cab_debrief, as cab_record makes it), the plan over the graphs. */
static void results_frames(const Ui *ui, Cab *c, RunSetup *rs)
{
    fresh_cab(c, rs);
    cab_set_notch(&c->run, 6);
    for (int i = 0; i < 500 && !cab_over(&c->run); i++)
        cab_skip(c);
    cab_end(c, !cab_over(&c->run));
    c->out.recorded = 1;
    cab_ghost_plan(&c->das, &c->run, rs);
    cab_debrief(c);
    c->out.score = c->out.parts.score = 42.0;
    snprintf(c->out.parts.ref_kind, sizeof c->out.parts.ref_kind, "plan");
    c->out.parts.ref_fuel_l = c->out.parts.fuel_pct = NAN;
    frames(ui, c, 24, 80, 500, "results + debrief, UTF-8");
    frames(ui, c, 60, 200, 200, "results + debrief, UTF-8");
}

/* Phases: the drive's frames (UTF-8 and ASCII), braking to a stop, the loop's CPU share, its
 * re-plans on valencia-cuenca and the re-plans at rest there, the results' frames. */
int ui_bench(void)
{
    RunSetup rs;
    setup_defaults(&rs);
    if (setup_load(&rs) != ED_GO_ON)
        return -1;
    Cab cab;
    EdError err;
    if (cab_init(&cab, &rs, &err) < 0) {
        setup_print_error(&err);
        setup_free(&rs);
        return -1;
    }
    cab.db_path = "/dev/null/none"; /* the bench records nothing */
    cab_ghost_plan(&cab.das, &cab.run, &rs);        /* frames with the ghost, as in `drive` */
    FILE *out = fopen("/dev/null", "w"), *in = fopen("/dev/null", "r");
    SCREEN *scr = out && in ? newterm("xterm-256color", out, in) : NULL;
    if (!scr) {
        fprintf(stderr, "ui_bench: cannot open a curses screen on /dev/null\n");
        if (out)
            fclose(out);
        if (in)
            fclose(in);
        cab_free(&cab);
        setup_free(&rs);
        return -1;
    }
    Ui ui;
    ui_setup(&ui);
    ui.utf8 = 1;
    cab_set_notch(&cab.run, 6);
    frames(&ui, &cab, 24, 80, 2000, "drive, UTF-8");
    frames(&ui, &cab, 60, 200, 1000, "drive, UTF-8");
    ui.utf8 = 0;
    frames(&ui, &cab, 24, 80, 2000, "drive, ASCII");
    braking_frames(&ui, &cab, &rs);
    loop_cpu(&ui, &cab, &rs);
    RunSetup vc; /* valencia-cuenca: the longest segments to re-plan */
    setup_defaults(&vc);
    vc.line_arg = "valencia-cuenca";
    int rc = setup_load(&vc) == ED_GO_ON ? 0 : -1;
    if (rc == 0) {
        loop_replans(&ui, &cab, &vc);
        replans_at_rest(&cab, &vc);
        results_frames(&ui, &cab, &rs);
        setup_free(&vc);
    }
    endwin();
    delscreen(scr);
    fclose(out);
    fclose(in);
    cab_free(&cab);
    setup_free(&rs);
    return rc;
}
