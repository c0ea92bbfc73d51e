/* curve — curve resistance, per mass point, from the radius under it.
 * Formulas (specific resistance; kg/t = N/kN ≈ 9.81 N/t):
 *   r8        8/R kN/t                        (Salvador Zuriaga 2016, eq. 1)
 *   hay       623.7/R kg/t                    (Hay / classical)
 *   k600/k700/k800  k/R kg/t                  (classical k/R; k800 = Desdouits)
 *   desdouits 800/R kg/t
 *   rockl     650/(R−55) kg/t for R ≥ 300 m, 500/(R−30) below (Röckl, Rangelov)
 *   r400      400/(R−20) kg/t                 (the CC203/CC206 paper)
 * times `scale` (1 = as published). */
#include "../effects.h"

#include <math.h>

static const char *const formulas[] = {"r8", "hay", "k600", "k700", "k800", "desdouits", "rockl", "r400", NULL};

double curve_specific_N_per_kg(int formula, double radius_m)
{
    double R = radius_m;
    if (R <= 0)
        return 0;
    double kg_per_t;
    switch (formula) {
    case 0: return 8.0 / R; /* 8/R kN/t = 8/R N/kg */
    case 1: kg_per_t = 623.7 / R; break;
    case 2: kg_per_t = 600.0 / R; break;
    case 3: kg_per_t = 700.0 / R; break;
    case 4: kg_per_t = 800.0 / R; break;
    case 5: kg_per_t = 800.0 / R; break;
    case 6: kg_per_t = R >= 300 ? 650.0 / (R - 55.0) : 500.0 / (R - 30.0); break;
    case 7: kg_per_t = R > 20 ? 400.0 / (R - 20.0) : 400.0; break;
    default: return 0;
    }
    return kg_per_t * EFFECT_G_MS2 / 1000.0;
}

static void at_mass(const double *p, const TrainParams *tp, MassPoint *mp)
{
    (void)tp;
    if (mp->radius_m > 0)
        mp->extra_N += p[1] * mp->mass_kg * curve_specific_N_per_kg((int)p[0], mp->radius_m);
}

const EffectDef effect_curve = {
    .name = "curve",
    .summary = "curve resistance m·c(R): r8 (Salvador Zuriaga 2016), hay, k600/k700/k800, desdouits, rockl (Rangelov), r400 (the CC203/CC206 paper)",
    .signature = "a drag proportional to mass/R on curves, zero on straight track",
    EFFECT_PARAMS({"formula", "", 0, 0, 7, formulas, "formula name", 0},
                  {"scale", "", 1.0, 0.0, 10.0, NULL, "factor on the published formula", 1}),
    .setup = NULL,
    .at_mass = at_mass,
    EFFECT_SIZE(0.0, 10.0), /* scale 0 … 10 (probe: r8 × 1) */
};
