/* tunnel — the aerodynamic term times T_f inside tunnels (Rangelov: 1.35–2.90). */
#include "../effects.h"

static void at_mass(const double *p, const TrainParams *tp, MassPoint *mp)
{
    (void)tp;
    if (mp->in_tunnel)
        mp->aero_factor *= p[0];
}

/* 000 measured T_f 1.35 … 2.90 in real tunnels */
static int implausible(const double *p, const TrainParams *st, char *why, size_t n)
{
    (void)st;
    return p[0] > 3.5 ? effect_refuse(why, n, "factor = %.3g: tunnels measured by 000 have 1.35 … 2.90", p[0]) : 0;
}

const EffectDef effect_tunnel = {
    .name = "tunnel",
    .summary = "aerodynamic term × T_f inside tunnels (Rangelov: T_f 1.35–2.90)",
    .signature = "extra drag ∝ v² inside tunnels only",
    EFFECT_PARAMS({"factor", "", 2.0, 1.0, 5.0, NULL, "tunnel factor T_f", 1}),
    .at_mass = at_mass,
    EFFECT_SIZE(0.0, 4.0), /* T_f 1 … 5 (probe: 2) */
    .implausible = implausible,
};
