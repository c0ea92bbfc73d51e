/* wind — relative air speed in the aerodynamic term: v_air = v + w·cos(from − heading),
 * so a wind blowing from ahead (from = heading) adds to the air speed and one from
 * behind subtracts.  Uses heading.csv; no wind inside tunnels.  Speed and direction
 * default to the line's [weather] or the log's `# wind_kmh` / `# wind_from_deg`. */
#include "../effects.h"

#include <math.h>

static void setup(const double *p, TrainParams *tp)
{
    if (!isnan(p[0]))
        tp->wind_kmh = p[0];
    if (!isnan(p[1]))
        tp->wind_from_deg = p[1];
}

static void at_mass(const double *p, const TrainParams *tp, MassPoint *mp)
{
    (void)p;
    if (mp->in_tunnel || tp->wind_kmh <= 0)
        return;
    double rel = (tp->wind_from_deg - mp->heading_deg) * (M_PI / 180.0);
    mp->air_ms += tp->wind_kmh / 3.6 * cos(rel);
}

static void inherit(double *p, const TrainParams *tp)
{
    if (isnan(p[0]))
        p[0] = tp->wind_kmh;
    if (isnan(p[1]))
        p[1] = tp->wind_from_deg;
}

const EffectDef effect_wind = {
    .name = "wind",
    .summary = "air speed v + w·cos(from − heading) in the aerodynamic term (Salvador Zuriaga 2016 eq. 1)",
    .signature = "drag that changes sign with the track heading against the wind",
    EFFECT_PARAMS({"speed_kmh", "km/h", NAN, 0, 200, NULL, "wind speed", 1},
                  {"from_deg", "deg", NAN, 0, 360, NULL, "compass direction the wind blows from", 1}),
    .setup = setup,
    .at_mass = at_mass,
    .inherit = inherit,
    .nprobes = 2, /* 20 km/h from the north and from the east (any direction is a mix) */
    .probe_nset = 2,
    .probe_p = {{20.0, 0.0}, {20.0, 90.0}},
    EFFECT_SIZE(-10.0, 10.0), /* each component ≤ 200 km/h (probe: 20 km/h) */
    .needs_headings = 1, /* heading 0 everywhere: from the north is a head wind, a Davis change */
    .per_run = 1,
};
