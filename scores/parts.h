/* parts.h — the ten parts of a score as one field table (parts.c): the column a part is
 * stored in (runs and judgements), which is also its JSON key, the word a text names it by,
 * where it is in ScoreParts (offsetof) and whether it is added (the fuel bonus) or taken
 * away (a penalty).  score = base + bonus − penalties walks it (record_penalties,
 * score_parts_add_up), and so do the desk's re-judging, the record's JSON, `run`'s text and the
 * cab's results screen (ui/results_draw.c),
 * as record_json.c's own table walks a record's fields. */
#ifndef ED_PARTS_H
#define ED_PARTS_H

#include "store.h"

#include <stddef.h>

typedef struct PartField {
    const char *column; /* the column and JSON key: "fuel_bonus", "fuel_penalty", … */
    const char *label;  /* the text's word: "fuel bonus", "fuel", "late", … "not finished" */
    const char *words;  /* the cab's results screen's: "fuel bonus", "fuel", … "harsh braking", "stop accuracy" */
    size_t      off;    /* offsetof(ScoreParts, …), a double */
    int         sign;   /* +1 added (the fuel bonus), -1 taken away (a penalty) */
} PartField;

#define PARTS_N 10
/* In the judgements table's order: the fuel bonus first, then the nine penalties. */
extern const PartField parts_fields[PARTS_N];

/* Part i (0 … PARTS_N - 1) of p. */
double parts_value(const ScoreParts *p, int i);

/* Part i of p, to be written. */
double *parts_at(ScoreParts *p, int i);

/* The parts' columns as SQL into buf (n bytes): ", fuel_bonus, fuel_penalty, …" when
 * first_param is 0, else ", fuel_bonus=?F, fuel_penalty=?F+1, …" (each bound to a parameter,
 * from ?first_param on).  Returns buf; "" when it does not fit. */
const char *parts_sql(char *buf, size_t n, int first_param);

/* Room for parts_sql's text */
#define PARTS_SQL_MAX 512

#endif
