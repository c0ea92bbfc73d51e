/* lowadh — low adhesion between two km posts (leaf fall, wet or greasy rail): while the head
 * is in [from_km, to_km) the tractive effort is at most µ × the weight on the powered axles
 * and the brake effort at most µ × the whole weight (000: adhesion 0.20–0.33 dry, down to
 * 0.05 on contaminated rail).  The stretch is the user's: `diagnose`'s "where it fails"
 * points at it (its residual by km); `fit` then estimates µ with from_km and to_km pinned.
 * Where it shows: the effort capped under heavy traction (starts, climbs at low speed) and
 * longer braking, on that stretch only. */
#include "../effects.h"

static void at_effort(const double *p, const TrainParams *tp, EffortPoint *ep)
{
    if (!effect_on_stretch(ep->x_m, p[1], p[2]))
        return;
    double w = p[0] * tp->mass_kg * EFFECT_G_MS2;
    if (w * p[3] < ep->traction_cap_N)
        ep->traction_cap_N = w * p[3];
    if (w < ep->brake_cap_N)
        ep->brake_cap_N = w;
}

const EffectDef effect_lowadh = {
    .name = "lowadh",
    .summary = "between from_km and to_km: traction ≤ µ·m·g·powered_share, brake ≤ µ·m·g",
    .signature = "the effort capped under heavy traction on one stretch of line only",
    EFFECT_PARAMS({"mu", "", 0.08, 0.02, 0.6, NULL, "adhesion coefficient on the stretch", 1},
                  {"from_km", "km", 0.0, 0.0, 10000.0, NULL, "where the stretch starts (head)", 0},
                  {"to_km", "km", 0.0, 0.0, 10000.0, NULL, "where it ends", 0},
                  {"powered_share", "", 0.667, 0.05, 1.0, NULL, "share of the weight on powered axles", 0}),
    .at_effort = at_effort,
    EFFECT_SIZE(0.0, 1e9), /* a limit only takes effort away */
};
