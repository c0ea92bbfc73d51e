/* bench_ui.c — see bench_ui.h. */
#include "bench_ui.h"
#include "../ui/ui.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <time.h>

static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double cpu_s(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
}

/* Mean and worst time of one frame (draw + doupdate), the model moved between frames. */
static void frames(const Ui *ui, Cab *c, int rows, int cols, int n, const char *what)
{
    resizeterm(rows, cols);
    double sum = 0, worst = 0;
    for (int i = 0; i < n; i++) {
        if (c->phase == CAB_DRIVING)
            cab_advance(c, 0.05); /* not timed: the engine's share */
        double t0 = wall_s();
        ui_draw(ui, c);
        wnoutrefresh(stdscr);
        doupdate();
        double dt = wall_s() - t0;
        sum += dt;
        if (dt > worst)
            worst = dt;
        if (c->phase == CAB_RESULTS)
            c->graph = (c->graph + 1) % 5;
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
    cab_ghost_plan(&cab, &rs);        /* frames with the ghost, as in `drive` */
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
    cab_set_notch(&cab, 6);
    frames(&ui, &cab, 24, 80, 2000, "drive, UTF-8");
    frames(&ui, &cab, 60, 200, 1000, "drive, UTF-8");
    ui.utf8 = 0;
    frames(&ui, &cab, 24, 80, 2000, "drive, ASCII");

    /* CPU share of the real loop at 8x: ui_tick, then the 40 ms key timeout */
    cab_free(&cab);
    cab_init(&cab, &rs, &err);
    cab.db_path = "/dev/null/none";
    cab_set_notch(&cab, 6);
    cab.comp_idx = 3;
    ui.utf8 = 1;
    resizeterm(24, 80);
    UiTick tick;
    double w0 = wall_s(), c0 = cpu_s();
    ui_tick_start(&tick, w0);
    while (wall_s() - w0 < 10.0) {
        ui_tick(&tick, &ui, &cab, wall_s());
        napms(40);
    }
    double wall = wall_s() - w0, cpu = cpu_s() - c0;
    printf("cab: loop at %dx, 10 s wall: CPU %.2f %% (%.3f s), %ld frames, train at km %.2f\n",
           cab_compressions[cab.comp_idx], 100.0 * cpu / wall, cpu, tick.frames, cab.sim.s.x_m / 1000.0);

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
    cab_ghost_plan(&cab, &vc);
    cab_set_notch(&cab, 6);
    cab.comp_idx = 6;
    double worst_turn = 0;
    w0 = wall_s();
    c0 = cpu_s();
    ui_tick_start(&tick, w0);
    while (wall_s() - w0 < 10.0 && !cab_over(&cab)) {
        double t0 = wall_s();
        ui_tick(&tick, &ui, &cab, t0);
        if (wall_s() - t0 > worst_turn)
            worst_turn = wall_s() - t0;
        napms(40);
    }
    wall = wall_s() - w0;
    cpu = cpu_s() - c0;
    printf("cab: valencia-cuenca loop at %dx with the ghost, notch 6 held: %d re-plans (worst %.1f ms), longest turn %.1f ms, "
           "CPU %.2f %%, train at km %.2f\n",
           cab_compressions[cab.comp_idx], cab.replans, cab.replan_ms_max, worst_turn * 1e3, 100.0 * cpu / wall,
           cab.sim.s.x_m / 1000.0);

    cab_free(&cab);
    setup_free(&vc);
    cab_init(&cab, &rs, &err);
    cab.db_path = "/dev/null/none";
    cab_set_notch(&cab, 6);
    for (int i = 0; i < 500 && !cab_over(&cab); i++)
        cab_skip(&cab);
    /* the results as the driver sees them: the score broken down, the debrief against the
     * ghost's plan (cab_debrief, as cab_record makes it), the plan over the graphs */
    cab_end(&cab, !cab_over(&cab));
    cab.recorded = 1;
    cab_ghost_plan(&cab, &rs);
    cab_debrief(&cab);
    cab.score = cab.parts.score = 42.0;
    snprintf(cab.parts.ref_kind, sizeof cab.parts.ref_kind, "plan");
    cab.parts.ref_fuel_l = cab.parts.fuel_pct = NAN;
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
