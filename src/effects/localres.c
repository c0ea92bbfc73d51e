/* localres — an extra resistance on a stretch of line (a section of poor track, a level
 * crossing's check rails, a temporary speed-restriction site's ballast, snow in a cutting):
 * every mass point between from_km and to_km meets kg_per_t of extra resistance per tonne of
 * its mass.  Like lowadh the stretch is the user's, read off `diagnose`'s km table; `fit`
 * estimates kg_per_t with from_km and to_km pinned.
 * Where it shows: a drag at every speed, on that stretch only, under power and coasting alike. */
#include "../effects.h"

static void at_mass(const double *p, const TrainParams *tp, MassPoint *mp)
{
    (void)tp;
    if (effect_on_stretch(mp->x_m, p[1], p[2]))
        mp->extra_N += p[0] * EFFECT_G_MS2 / 1000.0 * mp->mass_kg;
}

const EffectDef effect_localres = {
    .name = "localres",
    .summary = "between from_km and to_km: an extra resistance of kg_per_t per tonne of each mass point",
    .signature = "a drag at every speed on one stretch of line only",
    EFFECT_PARAMS({"kg_per_t", "kg/t", 2.0, 0.0, 50.0, NULL, "extra resistance on the stretch", 1},
                  {"from_km", "km", 0.0, 0.0, 10000.0, NULL, "where the stretch starts", 0},
                  {"to_km", "km", 0.0, 0.0, 10000.0, NULL, "where it ends", 0}),
    .at_mass = at_mass,
    EFFECT_SIZE(0.0, 25.0), /* a drag, never a push */
};
