/* jsonutil.h — numbers into cJSON, the one NaN → null rule of every JSON output.
 *
 * A number that is NaN or ±inf is written as null.  digits says how a finite
 * number is printed: 0 as cJSON prints it (%.15g, or %.17g when cJSON judges
 * that one short), or with "%.<digits>g" exactly (17 round-trips every double:
 * the score store's pending files).  Each output keeps the precision it has. */
#ifndef ED_JSONUTIL_H
#define ED_JSONUTIL_H

#include <cjson/cJSON.h>
#include <stddef.h>

/* v as a new item (a number, a raw number or null); NULL when out of memory. */
cJSON *ed_json_num_item(double v, int digits);
/* Add v to object o under key k. */
void ed_json_num(cJSON *o, const char *k, double v, int digits);
/* A struct's members as JSON: one table (key, kind, offset) says what is written, in order.
 * ED_JSON_KEEP_ONLY marks a member some writers leave out (keep = 0). */
typedef enum { ED_JSON_NUM, ED_JSON_INT, ED_JSON_LONG, ED_JSON_FLAG, ED_JSON_STR } EdJsonKind;
typedef struct EdJsonField {
    const char *key;
    EdJsonKind  kind;
    size_t      off, size; /* size: an ED_JSON_STR member's buffer */
    int         keep_only;
} EdJsonField;
#define ED_JSON_FIELD(T, key, kind, m) {key, kind, offsetof(T, m), sizeof(((T *)0)->m), 0}
#define ED_JSON_NFIELDS(t) ((int)(sizeof(t) / sizeof((t)[0])))
/* Add rec's members f[0 … n−1] to o: numbers (double) with digits as ed_json_num, ints, flags
 * (int, as true/false), longs, strings (char arrays); keep = 0 skips the keep_only ones. */
void ed_json_put_fields(cJSON *o, const void *rec, const EdJsonField *f, int n, int keep, int digits);

/* Print o unformatted on a line of stdout (nothing when out of memory), then delete it. */
void ed_json_print(cJSON *o);

#endif
