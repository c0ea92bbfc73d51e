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

void ed_json_put_fields(cJSON *o, const void *rec, const EdJsonField *f, int n, int keep, int digits)
{
    for (int i = 0; i < n; i++, f++) {
        const char *at = (const char *)rec + f->off;
        if (f->keep_only && !keep)
            continue;
        switch (f->kind) {
        case ED_JSON_NUM: ed_json_num(o, f->key, *(const double *)(const void *)at, digits); break;
        case ED_JSON_INT: cJSON_AddNumberToObject(o, f->key, *(const int *)(const void *)at); break;
        case ED_JSON_LONG: cJSON_AddNumberToObject(o, f->key, (double)*(const long *)(const void *)at); break;
        case ED_JSON_FLAG: cJSON_AddBoolToObject(o, f->key, *(const int *)(const void *)at); break;
        case ED_JSON_STR: cJSON_AddStringToObject(o, f->key, at); break;
        }
    }
}

void ed_json_print(cJSON *o)
{
    char *s = cJSON_PrintUnformatted(o);
    if (s)
        puts(s);
    free(s);
    cJSON_Delete(o);
}
