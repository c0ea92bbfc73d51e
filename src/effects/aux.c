/* aux — an auxiliary (hotel) load: air conditioning, heating, lighting, compressors drawn
 * from the engines.  It burns fuel at every state, idle and dwell included (P_aux × the
 * engines' specific consumption), and takes its power from traction: under notch n the
 * wheel effort falls by the share P_aux / P_n of that notch's peak wheel power P_n
 * (traction.csv: the largest effort × speed over its rows), whatever the speed — the
 * engine gives the load first and the transmission passes on the rest.
 * Where it shows: fuel above the tables at every notch and at rest (a constant l/h), and
 * a loss of effort like a traction share (the fuel column separates the two: lost
 * traction lowers fuel, an auxiliary load raises it). */
#include "../effects.h"

static void at_effort(const double *p, const TrainParams *tp, EffortPoint *ep)
{
    if (ep->notch < 1 || tp->notch_power_W[ep->notch] <= 0)
        return;
    double share = 1.0 - p[0] * 1000.0 / tp->notch_power_W[ep->notch];
    ep->traction_N *= share > 0 ? share : 0;
}

static void at_fuel(const double *p, const TrainParams *tp, FuelPoint *fp)
{
    (void)tp;
    fp->lps += p[0] * p[1] / 3600.0; /* kW × l/kWh = l/h */
}

/* a hotel load beyond 40 % of the full notch's power is not an auxiliary load */
static int implausible(const double *p, const TrainParams *st, char *why, size_t n)
{
    double full_kw = st->notch_power_W[EFFECT_NOTCHES] / 1000.0;
    if (p[0] > 0.4 * full_kw)
        return effect_refuse(why, n, "kw = %.4g: more than 40 %% of the full notch's %.0f kW", p[0], full_kw);
    return 0;
}

const EffectDef effect_aux = {
    .name = "aux",
    .summary = "auxiliary load P kW from the engines: fuel P·sfc at every state, P taken from each notch's power",
    .signature = "fuel above the tables by a constant l/h, at rest too; under power a loss of effort ∝ P / P_notch",
    EFFECT_PARAMS({"kw", "kW", 40.0, 0.0, 400.0, NULL, "auxiliary power drawn from the engines", 1},
                  {"l_per_kwh", "l/kWh", 0.25, 0.15, 0.5, NULL, "the engines' specific fuel consumption (diesel ≈ 0.25)", 0}),
    .at_effort = at_effort,
    .at_fuel = at_fuel,
    EFFECT_SIZE(0.0, 10.0), /* a load takes power (probe: 40 kW) */
    .implausible = implausible,
};
