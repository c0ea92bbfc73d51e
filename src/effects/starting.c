/* starting — starting resistance (Rangelov): twice the curve resistance where there is
 * a curve, at least min_kg_per_t for any train, fading linearly to zero at fade_kmh.
 * The curve part uses Röckl, the formula Rangelov calibrates. */
#include "../effects.h"

#define ROCKL 6

static void at_mass(const double *p, const TrainParams *tp, MassPoint *mp)
{
    (void)tp;
    double v_kmh = mp->v_ms * 3.6;
    if (v_kmh >= p[1])
        return;
    double spec = 2.0 * curve_specific_N_per_kg(ROCKL, mp->radius_m);
    double floor_spec = p[0] * EFFECT_G_MS2 / 1000.0;
    if (spec < floor_spec)
        spec = floor_spec;
    mp->extra_N += mp->mass_kg * spec * (1.0 - v_kmh / p[1]);
}

const EffectDef effect_starting = {
    .name = "starting",
    .summary = "starting resistance max(2 × curve, min_kg_per_t), fading to 0 at fade_kmh (Rangelov)",
    .signature = "a drag at the starts only, below fade_kmh",
    EFFECT_PARAMS({"min_kg_per_t", "kg/t", 2.0, 0.0, 20.0, NULL, "minimum starting resistance", 1},
                  {"fade_kmh", "km/h", 10.0, 0.5, 50.0, NULL, "speed where it has faded out", 0}),
    .at_mass = at_mass,
    EFFECT_SIZE(0.0, 10.0), /* 0 … 20 kg/t (probe: 2) */
};
