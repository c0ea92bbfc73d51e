/* optimize_bench.c — the optimizer's benchmark (called from bench.c): Valencia–Cuenca
 * with the 592, default grids, one thread; prints the wall-clock time of optimize_plan. */
#include "optimize_bench.h"
#include "../src/optimize.h"

#include <stdio.h>

int optimize_bench(void)
{
    Line line;
    Stock stock;
    EdError err;
    char buf[ED_ERR_MSG * 2];
    if (line_load(&line, "lines/valencia-cuenca", &err) < 0) {
        fprintf(stderr, "optimize bench: %s\n", ed_format(&err, buf, sizeof buf));
        return 1;
    }
    if (stock_load(&stock, "stock/592", &err) < 0) {
        fprintf(stderr, "optimize bench: %s\n", ed_format(&err, buf, sizeof buf));
        line_free(&line);
        return 1;
    }
    SimOptions so;
    sim_options_default(&so);
    char why[256];
    sim_options_stock_effects(&so, &stock, why, sizeof why);
    OptimizeOptions oo;
    optimize_options_default(&oo);
    Script sc;
    OptimizeReport rep;
    int rc = 0;
    if (optimize_plan(&line, &stock, &so, &oo, &sc, &rep, &err) < 0) {
        fprintf(stderr, "optimize bench: %s\n", ed_format(&err, buf, sizeof buf));
        rc = 1;
    } else {
        printf("optimize valencia-cuenca (dx %.2f km, dv %.2f km/h): %.3f s on one core, %d DP passes, "
               "%ld engine steps; plan %.1f l, %.0f s, worst delay %+.1f s\n",
               so.dx_km, oo.dv_kmh, rep.elapsed_s, rep.dp_passes, rep.dp_transitions, rep.fuel_l, rep.time_s,
               rep.worst_delay_s);
        optimize_report_free(&rep);
        script_free(&sc);
    }
    line_free(&line);
    return rc;
}
