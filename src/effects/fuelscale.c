/* fuelscale — the fuel tables scaled at a range of notches: worn injectors, a different
 * engine build, a fuel of another density (the l/h of fuel.csv × scale at notches
 * from_notch … to_notch; 0 is idle, also when coasting and braking).  Motion unchanged.
 * Where it shows: fuel off by a share at those notches only. */
#include "../effects.h"

static void at_fuel(const double *p, const TrainParams *tp, FuelPoint *fp)
{
    (void)tp;
    if (fp->notch >= p[1] - 1e-9 && fp->notch <= p[2] + 1e-9)
        fp->lps *= p[0];
}

const EffectDef effect_fuelscale = {
    .name = "fuelscale",
    .summary = "fuel.csv's l/h × scale at notches from_notch … to_notch (0 = idle)",
    .signature = "fuel off by a share at those notches; motion unchanged",
    .neutral = {1.0},
    EFFECT_PARAMS({"scale", "", 1.05, 0.5, 2.0, NULL, "factor on the tables' fuel flow", 1},
                  {"from_notch", "", 0.0, 0.0, 6.0, NULL, "lowest notch scaled (0: idle too)", 0},
                  {"to_notch", "", 6.0, 0.0, 6.0, NULL, "highest notch scaled", 0}),
    .at_fuel = at_fuel,
    .nprobes = 5, /* scale 1.05 at one notch range each (the fuel screen fits each alone) */
    .probe_nset = 3,
    .probe_p = {{1.05, 4, 6}, {1.05, 1, 3}, {1.05, 0, 0}, {1.05, 1, 6}, {1.05, 0, 6}},
};
