/* jsonutil.c — numbers into cJSON (see jsonutil.h). */
#include "jsonutil.h"

#include "outfmt.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

cJSON *ed_json_num_item(double v, int digits)
{
    if (!isfinite(v))
        return cJSON_CreateNull();
    char buf[48];
    if (digits <= 0 || digits >= 17)
        outfmt_num(buf, sizeof buf, v);
    else
        snprintf(buf, sizeof buf, "%.*g", digits, v);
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

void ed_json_shortest(cJSON *o)
{
    for (cJSON *c = o; c; c = c->next) {
        if (cJSON_IsNumber(c)) {
            int keep = c->type & ~0xFF; /* cJSON's flags (cJSON_StringIsConst: the key's) */
            if (!isfinite(c->valuedouble)) {
                c->type = keep | cJSON_NULL;
                continue;
            }
            char buf[48];
            outfmt_num(buf, sizeof buf, c->valuedouble);
            char *t = cJSON_malloc(strlen(buf) + 1); /* cJSON_Delete frees it */
            if (!t)
                continue; /* printed as cJSON prints it */
            memcpy(t, buf, strlen(buf) + 1);
            c->valuestring = t;
            c->type = keep | cJSON_Raw;
        } else if (c->child) {
            ed_json_shortest(c->child);
        }
    }
}

char *ed_json_text(cJSON *o)
{
    if (!o)
        return NULL;
    ed_json_shortest(o);
    return cJSON_PrintUnformatted(o);
}

void ed_json_stamp(cJSON *o)
{
    if (cJSON_IsObject(o) && !cJSON_GetObjectItemCaseSensitive(o, "started_utc"))
        cJSON_AddStringToObject(o, "started_utc", outfmt_started_utc());
}

void ed_json_print(cJSON *o)
{
    ed_json_stamp(o);
    char *s = ed_json_text(o);
    if (s)
        puts(s);
    free(s);
    cJSON_Delete(o);
}
