/* mass — the mass the model uses (payload): replaces the stock's mass_t. */
#include "../effects.h"

#include <math.h>

static void setup(const double *p, TrainParams *tp)
{
    if (!isnan(p[0]))
        tp->mass_kg = p[0] * 1000.0;
}

static void inherit(double *p, const TrainParams *tp)
{
    if (isnan(p[0]))
        p[0] = tp->mass_kg / 1000.0;
}

/* 10 % heavier than the train */
static void probe(int k, double *p, const TrainParams *tp)
{
    (void)k;
    p[0] = 1.1 * tp->mass_kg / 1000.0;
}

/* lighter than the stock's empty train is impossible; more than 1.6 × its mass no unit carries */
static int implausible(const double *p, const TrainParams *st, char *why, size_t n)
{
    double own = st->mass_kg / 1000.0;
    if (!isnan(p[0]) && (p[0] < 0.8 * own || p[0] > 1.6 * own))
        return effect_refuse(why, n, "mass_t = %.4g t against the stock's %.4g t (0.8 … 1.6 × is what a unit carries)", p[0], own);
    return 0;
}

const EffectDef effect_mass = {
    .name = "mass",
    .summary = "train mass (payload) in place of the stock's mass_t",
    .signature = "a force ∝ (C_mg·a + g·i): strongest on climbs and when accelerating",
    EFFECT_PARAMS({"mass_t", "t", NAN, 1, 100000, NULL, "mass the model uses", 1}),
    .setup = setup,
    .inherit = inherit,
    .nprobes = 1,
    .probe = probe,
    EFFECT_SIZE(-9.9, INFINITY), /* mass above 1 t (probe: +10 %) */
    .implausible = implausible,
};
