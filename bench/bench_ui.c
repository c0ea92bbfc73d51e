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

    /* frames braking into Los Tejares as the advisory says (issue 26): the probes of the brake
     * positions held to rest are in every one of them */
    for (int big = 0; big < 2; big++) {
        double t_first = NAN;
        for (int k = 0; k < cab.das.plan.npts; k++)
            if (cab.das.plan.pts[k].km >= 5.6) {
                t_first = cab.das.plan.pts[k].time_s;
                break;
            }
        cab_free(&cab);
        cab_init(&cab, &rs, &err);
        cab.db_path = "/dev/null/none";
        cab_ghost_plan(&cab.das, &cab.run, &rs);
        sim_place(&cab.run.sim, 5.6, 90, t_first);
        resizeterm(big ? 60 : 24, big ? 200 : 80);
        double sum = 0, worst = 0;
        int n = 0;
        while (!cab.run.sim.s.at_rest && n < 5000) {
            double t0 = bench_wall_s();
            cab_advise(&cab.das, &cab.run);
            ui_draw(&ui, &cab);
            wnoutrefresh(stdscr);
            doupdate();
            double dt = bench_wall_s() - t0;
            sum += dt;
            worst = dt > worst ? dt : worst;
            n++;
            cab_set_notch(&cab.run, cab.das.adv.notch);
            cab_advance(&cab, 0.05);
        }
        printf("cab: %-28s %3dx%-3d %7.3f ms/frame (worst %.3f ms, %d frames), at rest %+.0f m from it\n",
               "braking to a stop, advised", big ? 200 : 80, big ? 60 : 24, sum / (n ? n : 1) * 1e3, worst * 1e3, n,
               cab.run.sim.timing[1].stopped ? cab.run.sim.timing[1].stop_error_m : NAN);
    }

    /* CPU share of the real loop at 8x: ui_tick, then the 40 ms key timeout */
    cab_free(&cab);
    cab_init(&cab, &rs, &err);
    cab.db_path = "/dev/null/none";
    cab_set_notch(&cab.run, 6);
    cab.run.comp_idx = 3;
    ui.utf8 = 1;
    resizeterm(24, 80);
    UiTick tick;
    double w0 = bench_wall_s(), c0 = bench_cpu_s();
    ui_tick_start(&tick, w0);
    while (bench_wall_s() - w0 < 10.0) {
        ui_tick(&tick, &ui, &cab, bench_wall_s());
        napms(40);
    }
    double wall = bench_wall_s() - w0, cpu = bench_cpu_s() - c0;
    printf("cab: loop at %dx, 10 s wall: CPU %.2f %% (%.3f s), %ld frames, train at km %.2f\n",
           cab_compressions[cab.run.comp_idx], 100.0 * cpu / wall, cpu, tick.frames, cab.run.sim.s.x_m / 1000.0);

    /* the same with the ghost and notch 6 held past its plan: the loop re-plans (issue 15);
     * the longest turn of the loop is what a driver could see */
    RunSetup vc; /* valencia-cuenca: the longest segments to re-plan */
    setup_defaults(&vc);
    vc.line_arg = "valencia-cuenca";
    if (setup_load(&vc) != ED_GO_ON)
        return -1;
    cab_free(&cab);
    cab_init(&cab, &vc, &err);
    cab.db_path = "/dev/null/none";
    cab_ghost_plan(&cab.das, &cab.run, &vc);
    cab_set_notch(&cab.run, 6);
    cab.run.comp_idx = 6;
    double worst_turn = 0;
    w0 = bench_wall_s();
    c0 = bench_cpu_s();
    ui_tick_start(&tick, w0);
    while (bench_wall_s() - w0 < 10.0 && !cab_over(&cab.run)) {
        double t0 = bench_wall_s();
        ui_tick(&tick, &ui, &cab, t0);
        if (bench_wall_s() - t0 > worst_turn)
            worst_turn = bench_wall_s() - t0;
        napms(40);
    }
    wall = bench_wall_s() - w0;
    cpu = bench_cpu_s() - c0;
    printf("cab: valencia-cuenca loop at %dx with the ghost, notch 6 held: %d re-plans (worst %.1f ms), longest turn %.1f ms, "
           "CPU %.2f %%, train at km %.2f\n",
           cab_compressions[cab.run.comp_idx], cab.das.replans, cab.das.replan_ms_max, worst_turn * 1e3, 100.0 * cpu / wall,
           cab.run.sim.s.x_m / 1000.0);

    /* a re-plan at rest (issue 26): at, short of and past each stop of valencia-cuenca, early
     * and late, the cab re-plans from the state to cue the departure.  Prepared: the cab's loop
     * built the segment's transitions while the train drove to the stop (cab_replan_prepare,
     * slices of CAB_PREPARE_S; timed here from 2 km before the stop); cold: nothing kept (as
     * after a skip that left no turn of the loop to prepare in) */
    double rest_worst = 0, rest_sum = 0, cold_worst = 0, cold_sum = 0, slice_worst = 0;
    int rest_n = 0, cold_n = 0, slices = 0;
    for (int st = 1; st < vc.line.nstations - 1; st++) {
        if (!vc.line.stations[st].stop)
            continue;
        const double off_m[3] = {0, -40, 60}, late_s[2] = {-20, 90};
        for (int o = 0; o < 3; o++)
            for (int k = 0; k < 2; k++)
                for (int cold = 0; cold < 2; cold++) {
                    double t = vc.line.stations[st].arrive_s - vc.line.stations[0].depart_s + late_s[k];
                    if (cold) {
                        optimize_replanner_forget(cab.das.replanner);
                    } else {
                        sim_place(&cab.run.sim, vc.line.stations[st].km - 2.0, 0, t - 90);
                        for (int n = 0; n < 10000; n++) {
                            double w = bench_wall_s();
                            int done = cab_replan_prepare(&cab.das, &cab.run);
                            slice_worst = fmax(slice_worst, (bench_wall_s() - w) * 1e3);
                            slices++;
                            if (done)
                                break;
                        }
                    }
                    sim_place(&cab.run.sim, vc.line.stations[st].km + off_m[o] / 1000.0, 0, t);
                    cab.das.rest_replan_x_m = NAN;
                    cab.run.paused = cab.run.hold = 0;
                    cab.screen.overlay = CAB_OV_NONE;
                    if (cab_replan(&cab.das, &cab.run) == 0) {
                        if (getenv("BENCH_VERBOSE"))
                            printf("  re-plan at rest at %s %+.0f m %+.0f s, %s: %.1f ms, %.1f l, arrival %+.1f s, %d passes, %d blocks\n",
                                   vc.line.stations[st].name, off_m[o], late_s[k], cold ? "cold" : "prepared",
                                   cab.das.replan_ms, cab.das.live.fuel_l, cab.das.live.delay_s, cab.das.live.dp_passes, cab.das.live.blocks);
                        if (cold) {
                            cold_sum += cab.das.replan_ms;
                            cold_worst = fmax(cold_worst, cab.das.replan_ms);
                            cold_n++;
                        } else {
                            rest_sum += cab.das.replan_ms;
                            rest_worst = fmax(rest_worst, cab.das.replan_ms);
                            rest_n++;
                        }
                    }
                }
    }
    printf("cab: re-plan at rest (valencia-cuenca, every stop: at, 40 m short, 60 m past; early, late), prepared while "
           "driving to the stop: %d re-plans, mean %.1f ms, worst %.1f ms (the preparing: %d turns of the loop, the "
           "longest %.1f ms); cold: mean %.1f ms, worst %.1f ms\n",
           rest_n, rest_sum / (rest_n ? rest_n : 1), rest_worst, slices, slice_worst, cold_sum / (cold_n ? cold_n : 1),
           cold_worst);

    cab_free(&cab);
    setup_free(&vc);
    cab_init(&cab, &rs, &err);
    cab.db_path = "/dev/null/none";
    cab_set_notch(&cab.run, 6);
    for (int i = 0; i < 500 && !cab_over(&cab.run); i++)
        cab_skip(&cab);
    /* the results as the driver sees them: the score broken down, the debrief against the
     * ghost's plan (cab_debrief, as cab_record makes it), the plan over the graphs */
    cab_end(&cab, !cab_over(&cab.run));
    cab.out.recorded = 1;
    cab_ghost_plan(&cab.das, &cab.run, &rs);
    cab_debrief(&cab);
    cab.out.score = cab.out.parts.score = 42.0;
    snprintf(cab.out.parts.ref_kind, sizeof cab.out.parts.ref_kind, "plan");
    cab.out.parts.ref_fuel_l = cab.out.parts.fuel_pct = NAN;
    frames(&ui, &cab, 24, 80, 500, "results + debrief, UTF-8");
    frames(&ui, &cab, 60, 200, 200, "results + debrief, UTF-8");
    endwin();
    delscreen(scr);
    fclose(out);
    fclose(in);
    cab_free(&cab);
    setup_free(&rs);
    return 0;
}
