/* traction — share of tractive effort available (engines out); fuel burns only
 * in the working engines, so the fuel flow scales by the same share. */
#include "../effects.h"

static void setup(const double *p, TrainParams *tp)
{
    tp->traction_share = p[0];
    tp->fuel_share = p[0];
}

const EffectDef effect_traction = {
    .name = "traction",
    .summary = "tractive effort × share (engines out), fuel from the working engines",
    .signature = "a force ∝ the tractive effort: only under power",
    .neutral = {1.0},
    EFFECT_PARAMS({"share", "", 0.75, 0.0, 1.0, NULL, "fraction of tractive effort available", 1}),
    .setup = setup,
    EFFECT_SIZE(0.0, 4.0), /* share 1 … 0 (probe: 0.75) */
};
