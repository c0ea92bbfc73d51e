/* jsonutil.h — numbers into cJSON, the one NaN → null rule of every JSON output.
 *
 * A number that is NaN or ±inf is written as null.  digits says how a finite
 * number is printed: 0 or 17 as the shortest text that reads back to the same
 * double (outfmt_num: every output the program prints, docs/formats.md), else
 * rounded with "%.<digits>g".  Every JSON text the program prints or writes goes
 * through ed_json_text (or ed_json_shortest), which gives the numbers cJSON made
 * (cJSON_AddNumberToObject) the same shortest form. */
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

/* Every number of the tree o (and its siblings after it) as the shortest text that reads
 * back (a raw item), NaN and ±inf as null: what cJSON prints is then that text. */
void ed_json_shortest(cJSON *o);
/* o printed unformatted with its numbers shortest (ed_json_shortest); the caller frees it
 * (free); NULL when o is NULL or out of memory.  o is kept. */
char *ed_json_text(cJSON *o);

/* Add "started_utc" (the command's start, outfmt_started_utc) to the object o unless it has one
 * (docs/formats.md, "Output conventions"). */
void ed_json_stamp(cJSON *o);

/* A command's output object o: stamped (ed_json_stamp), printed unformatted (ed_json_text) on a line of stdout (nothing when out of memory), then delete it. */
void ed_json_print(cJSON *o);

#endif
