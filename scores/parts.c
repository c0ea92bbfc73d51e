/* parts.c — the score's parts as one field table (see parts.h). */
#include "parts.h"

#include "store.h"

#include <stdio.h>

#define PART_V2(field, label, title, sign) {#field, label, title, offsetof(ScoreParts, field), sign, 2},
#define PART_V3(field, label, title, sign) {#field, label, title, offsetof(ScoreParts, field), sign, 3},
const PartField parts_fields[PARTS_N] = {PARTS_V2(PART_V2) PARTS_V3(PART_V3)};
#undef PART_V2
#undef PART_V3
#define PART_ONE(field, label, title, sign) +1
_Static_assert(0 PARTS_ALL(PART_ONE) == PARTS_N, "PARTS_N is the number of PARTS_ALL's parts");
#undef PART_ONE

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
