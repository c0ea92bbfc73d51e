/* jsonutil.c — numbers into cJSON (see jsonutil.h). */
#include "jsonutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

cJSON *ed_json_num_item(double v, int digits)
{
    if (!isfinite(v))
        return cJSON_CreateNull();
    if (digits <= 0)
        return cJSON_CreateNumber(v);
    char buf[48];
    snprintf(buf, sizeof buf, "%.*g", digits > 17 ? 17 : digits, v);
    return cJSON_CreateRaw(buf);
}

void ed_json_num(cJSON *o, const char *k, double v, int digits)
{
    cJSON_AddItemToObject(o, k, ed_json_num_item(v, digits));
}

void ed_json_print(cJSON *o)
{
    char *s = cJSON_PrintUnformatted(o);
    if (s)
        puts(s);
    free(s);
    cJSON_Delete(o);
}
