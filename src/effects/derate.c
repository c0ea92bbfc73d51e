/* derate — a diesel's power falls with altitude (thinner air: less charge air for the same
 * fuel).  Above from_m the tractive effort falls by pct_per_100m per cent per 100 m of the
 * head's altitude (engine makers' derating curves: a few per cent per 100 m above
 * 600–1500 m, more for a naturally aspirated engine); the fuel flow stays the notch's.
 * Where it shows: a loss of effort under power only where the line runs high. */
#include "../effects.h"

static void at_effort(const double *p, const TrainParams *tp, EffortPoint *ep)
{
    (void)tp;
    double above = ep->altitude_m - p[1];
    if (ep->notch < 1 || above <= 0)
        return;
    double share = 1.0 - p[0] / 100.0 * above / 100.0;
    ep->traction_N *= share > 0 ? share : 0;
}

const EffectDef effect_derate = {
    .name = "derate",
    .summary = "tractive effort × (1 − pct/100 · (altitude − from) / 100 m) above from_m; fuel unchanged",
    .signature = "a loss of effort under power growing with altitude above from_m, nothing below it",
    EFFECT_PARAMS({"pct_per_100m", "%/100 m", 3.0, 0.0, 20.0, NULL, "power lost per 100 m above from_m", 1},
                  {"from_m", "m", 600.0, 0.0, 3000.0, NULL, "altitude where the derate starts", 0}),
    .at_effort = at_effort,
    EFFECT_SIZE(0.0, 6.0), /* power lost, never gained (probe: 3 %/100 m) */
};
