/* parts.c — the score's parts as one field table (see parts.h). */
#include "parts.h"

#define PART(col, label, field, sign) {col, label, offsetof(ScoreParts, field), sign}
const PartField parts_fields[PARTS_N] = {
    PART("fuel_bonus", "fuel bonus", fuel_bonus, +1),
    PART("fuel_penalty", "fuel", fuel_penalty, -1),
    PART("late_penalty", "late", late_penalty, -1),
    PART("early_penalty", "early", early_penalty, -1),
    PART("overspeed_penalty", "overspeed", overspeed_penalty, -1),
    PART("braking_penalty", "braking", braking_penalty, -1),
    PART("stop_penalty", "stops", stop_penalty, -1),
    PART("missed_penalty", "missed", missed_penalty, -1),
    PART("unreached_penalty", "unreached", unreached_penalty, -1),
    PART("unfinished_penalty", "not finished", unfinished_penalty, -1),
};
#undef PART

double parts_value(const ScoreParts *p, int i)
{
    return *(const double *)(const void *)((const char *)p + parts_fields[i].off);
}

double *parts_at(ScoreParts *p, int i)
{
    return (double *)(void *)((char *)p + parts_fields[i].off);
}
