/* parts.c — the score's parts as one field table (see parts.h). */
#include "parts.h"

#include <stdio.h>

#define PART(col, label, words, field, sign) {col, label, words, offsetof(ScoreParts, field), sign}
const PartField parts_fields[PARTS_N] = {
    PART("fuel_bonus", "fuel bonus", "fuel bonus", fuel_bonus, +1),
    PART("fuel_penalty", "fuel", "fuel", fuel_penalty, -1),
    PART("late_penalty", "late", "late", late_penalty, -1),
    PART("early_penalty", "early", "early", early_penalty, -1),
    PART("overspeed_penalty", "overspeed", "overspeed", overspeed_penalty, -1),
    PART("braking_penalty", "braking", "harsh braking", braking_penalty, -1),
    PART("stop_penalty", "stops", "stop accuracy", stop_penalty, -1),
    PART("missed_penalty", "missed", "missed stops", missed_penalty, -1),
    PART("unreached_penalty", "unreached", "unreached points", unreached_penalty, -1),
    PART("unfinished_penalty", "not finished", "not finished", unfinished_penalty, -1),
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

const char *parts_sql(char *buf, size_t n, int first_param)
{
    size_t k = 0;
    buf[0] = '\0';
    for (int i = 0; i < PARTS_N && k < n; i++) {
        int w = first_param ? snprintf(buf + k, n - k, ", %s=?%d", parts_fields[i].column, first_param + i)
                            : snprintf(buf + k, n - k, ", %s", parts_fields[i].column);
        k += w < 0 ? n : (size_t)w;
    }
    if (k >= n)
        buf[0] = '\0';
    return buf;
}
