/* davis — refit of the Davis coefficients A + B·v + C·v² (v in km/h). */
#include "../effects.h"

#include <math.h>

static void setup(const double *p, TrainParams *tp)
{
    if (!isnan(p[0]))
        tp->a_N = p[0] * 1000.0;
    if (!isnan(p[1]))
        tp->b_Ns_per_m = p[1] * 1000.0 * 3.6;
    if (!isnan(p[2]))
        tp->c_Ns2_per_m2 = p[2] * 1000.0 * 3.6 * 3.6;
}

static void inherit(double *p, const TrainParams *tp)
{
    if (isnan(p[0]))
        p[0] = tp->a_N / 1000.0;
    if (isnan(p[1]))
        p[1] = tp->b_Ns_per_m / (1000.0 * 3.6);
    if (isnan(p[2]))
        p[2] = tp->c_Ns2_per_m2 / (1000.0 * 3.6 * 3.6);
}

/* three columns: A, B, C each 30 % up (the others as the train has them) */
static void probe(int k, double *p, const TrainParams *tp)
{
    inherit(p, tp);
    p[k] *= 1.3;
}

/* a refit far from the stock's own (beyond ½ … 2 × each coefficient) is a fit absorbing
 * something else, not a train's resistance (000: Davis refits move A, B, C by tens of %) */
static int implausible(const double *p, const TrainParams *st, char *why, size_t n)
{
    double own[3] = {st->a_N / 1000.0, st->b_Ns_per_m / 3600.0, st->c_Ns2_per_m2 / (1000.0 * 3.6 * 3.6)};
    static const char *const key[3] = {"a_kN", "b_kN_per_kmh", "c_kN_per_kmh2"};
    for (int k = 0; k < 3; k++)
        if (!isnan(p[k]) && own[k] > 0 && (p[k] < 0.5 * own[k] || p[k] > 2.0 * own[k]))
            return effect_refuse(why, n, "%s = %.4g is %.2f × the stock's %.4g (a real train's refit stays within ½ … 2 ×)",
                                 key[k], p[k], p[k] / own[k], own[k]);
    return 0;
}

const EffectDef effect_davis = {
    .name = "davis",
    .summary = "Davis coefficients A, B, C in place of the stock's",
    .signature = "a drag 1, v, v² everywhere, tunnel or not",
    EFFECT_PARAMS({"a_kN", "kN", NAN, 0, 1000, NULL, "A", 1},
                  {"b_kN_per_kmh", "kN/(km/h)", NAN, 0, 100, NULL, "B", 1},
                  {"c_kN_per_kmh2", "kN/(km/h)^2", NAN, 0, 10, NULL, "C", 1}),
    .setup = setup,
    .inherit = inherit,
    .nprobes = 3,
    .probe = probe,
    EFFECT_SIZE(-3.3, INFINITY), /* each coefficient ≥ 0 (probe: × 1.3) */
    .implausible = implausible,
};
