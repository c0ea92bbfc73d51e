/* adhesion — tractive effort limited to µ × weight on the powered axles and brake
 * effort to µ × the whole weight (Rangelov: low adhesion, 0.20–0.33 typical dry). */
#include "../effects.h"

#include <math.h>

static void setup(const double *p, TrainParams *tp)
{
    tp->traction_cap_N = p[0] * tp->mass_kg * EFFECT_G_MS2 * p[1];
    tp->brake_cap_N = p[0] * tp->mass_kg * EFFECT_G_MS2;
}

const EffectDef effect_adhesion = {
    .name = "adhesion",
    .summary = "traction ≤ µ·m·g·powered_share, brake ≤ µ·m·g",
    .signature = "the effort capped at low speed under full power: a flat top on the starts",
    EFFECT_PARAMS({"mu", "", 0.15, 0.01, 0.6, NULL, "adhesion coefficient", 1},
                  {"powered_share", "", 0.667, 0.05, 1.0, NULL, "share of the weight on powered axles (592: 8 of 12 axles)", 0}),
    .setup = setup,
    .nprobes = 1, /* the default µ does not bind a 592 (it needs µ ≈ 0.12 at the start): probe lower */
    .probe_nset = 1,
    .probe_p = {{0.10}},
    EFFECT_SIZE(0.0, INFINITY), /* a limit only takes traction away (probe: µ 0.10) */
};
