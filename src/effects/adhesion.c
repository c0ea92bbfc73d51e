/* adhesion — tractive effort limited to µ × weight on the powered axles and brake
 * effort to µ × the whole weight (Rangelov: low adhesion, 0.20–0.33 typical dry). */
#include "../effects.h"

#include <math.h>

#define G 9.80665

static void setup(const double *p, TrainParams *tp)
{
    tp->traction_cap_N = p[0] * tp->mass_kg * G * p[1];
    tp->brake_cap_N = p[0] * tp->mass_kg * G;
}

/* the default µ does not bind a 592 (it needs µ ≈ 0.12 at the start): probe lower */
static void probe(int k, double *p, const TrainParams *tp)
{
    (void)k;
    (void)tp;
    p[0] = 0.10;
}

const EffectDef effect_adhesion = {
    .name = "adhesion",
    .summary = "traction ≤ µ·m·g·powered_share, brake ≤ µ·m·g",
    .signature = "the effort capped at low speed under full power: a flat top on the starts",
    .nparams = 2,
    .params = {{"mu", "", 0.15, 0.01, 0.6, NULL, "adhesion coefficient", 1},
               {"powered_share", "", 0.667, 0.05, 1.0, NULL, "share of the weight on powered axles (592: 8 of 12 axles)"}},
    .setup = setup,
    .nprobes = 1,
    .probe = probe,
    .has_size_range = 1, /* a limit only takes traction away (probe: µ 0.10) */
    .size_min = 0.0,
    .size_max = INFINITY,
};
