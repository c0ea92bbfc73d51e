/* spoof.h — look-alike driver names (issue 27): "Аna" (Cyrillic А), "Anа" (Cyrillic а) and
 * "Ａna" (full-width) are not Ana, but read as her on a leaderboard.  ICU's spoof checker
 * (UTS #39: libicu's uspoof) gives each name its skeleton, the string it is confusable as; a new
 * name whose skeleton is an existing driver's, or a name mixing scripts beyond what one
 * language writes (ICU's highly restrictive level: Latin alone, or Latin with Han and Kana, …),
 * is refused unless the trainer says it is a new driver (--new-driver). */
#ifndef ED_SPOOF_H
#define ED_SPOOF_H

#include "store.h"

#include <stddef.h>

typedef struct NameSpoof NameSpoof;

/* The drivers of st with their skeletons.  0 with *out, or -1 with err. */
int  name_spoof_open(NameSpoof **out, Store *st, EdError *err);
void name_spoof_close(NameSpoof *ns);

/* Check name (stored form), not yet a driver of the store: 0 when it may be a new driver;
 * 1 when its skeleton is driver *existing's (that name into existing[n]); 2 when it mixes
 * scripts (why into existing[n]); -1 on an ICU error.  A name that is a driver already is 0. */
int name_spoof_check(NameSpoof *ns, const char *name, char *existing, size_t n);

/* Add name (accepted) to the known drivers, so that the next new name is checked against it too. */
int name_spoof_add(NameSpoof *ns, const char *name);

#endif
