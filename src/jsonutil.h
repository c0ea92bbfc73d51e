/* jsonutil.h — numbers into cJSON, the one NaN → null rule of every JSON output.
 *
 * A number that is NaN or ±inf is written as null.  digits says how a finite
 * number is printed: 0 as cJSON prints it (%.15g, or %.17g when cJSON judges
 * that one short), or with "%.<digits>g" exactly (17 round-trips every double:
 * the score store's pending files).  Each output keeps the precision it has. */
#ifndef ED_JSONUTIL_H
#define ED_JSONUTIL_H

#include <cjson/cJSON.h>

/* v as a new item (a number, a raw number or null); NULL when out of memory. */
cJSON *ed_json_num_item(double v, int digits);
/* Add v to object o under key k. */
void ed_json_num(cJSON *o, const char *k, double v, int digits);
/* Print o unformatted on a line of stdout (nothing when out of memory), then delete it. */
void ed_json_print(cJSON *o);

#endif
