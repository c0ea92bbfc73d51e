/* parts.h — the ten parts of a score, written once (PARTS_ALL below), and the field table
 * made from them (parts.c): the column a part is stored in (runs and judgements), which is
 * also its JSON key, the words a text names it by, where it is in ScoreParts (offsetof) and
 * whether it is added (the fuel bonus) or taken away (a penalty).  score = base + bonus −
 * penalties walks it (record_penalties, score_parts_add_up), and so do the desk's re-judging,
 * the record's JSON, `run`'s and `scores show`'s text, the CSV and the cab's results screen
 * (ui/results_draw.c: the title), as record_json.c's own
 * table walks a record's fields; the store's DDL (schema.c) and the tables' column lists
 * (columns.c) are made from the same list at compile time.  No store.h here: schema.c and
 * columns.c sit below the store (tests/layout.sh). */
#ifndef ED_PARTS_H
#define ED_PARTS_H

#include <stddef.h>

/* The parts in the store's column order, X(field, label, title, sign): field the ScoreParts
 * member and the column, label the short word (`run`'s text, "late"), title the long one
 * (`scores show`, "stop accuracy"), sign +1 added, -1 taken away.  A v2 store has the first
 * nine (PARTS_V2); v3 added the last (PARTS_V3, at the runs table's end).  The order is the
 * stored one, never to change, and a released step's SQL names its own groups (schema.c), not
 * PARTS_ALL: a new part goes in a group of its own at the end of PARTS_ALL, with a migration
 * step that adds its column to runs and judgements, and at the runs' end in columns.c. */
#define PARTS_V2(X)                                                                                     \
    X(fuel_bonus, "fuel bonus", "fuel bonus", +1)                                                       \
    X(fuel_penalty, "fuel", "fuel", -1)                                                                 \
    X(late_penalty, "late", "late", -1)                                                                 \
    X(early_penalty, "early", "early", -1)                                                              \
    X(overspeed_penalty, "overspeed", "overspeed", -1)                                                  \
    X(braking_penalty, "braking", "harsh braking", -1)                                                  \
    X(stop_penalty, "stops", "stop accuracy", -1)                                                       \
    X(missed_penalty, "missed", "missed stops", -1)                                                     \
    X(unreached_penalty, "unreached", "unreached points", -1)
#define PARTS_V3(X) X(unfinished_penalty, "not finished", "not finished", -1)
#define PARTS_ALL(X) PARTS_V2(X) PARTS_V3(X)

/* X for the lists of column names (columns.c): "fuel_bonus", "fuel_penalty", … */
#define PARTS_COLUMN_NAME(field, label, title, sign) #field,

typedef struct ScoreParts ScoreParts; /* store.h */

typedef struct PartField {
    const char *column; /* the column and JSON key: "fuel_bonus", "fuel_penalty", … */
    const char *label;  /* the text's word: "fuel bonus", "fuel", "late", … "not finished" */
    const char *title;  /* scores show's and the results screen's words: … "harsh braking", "stop accuracy" */
    size_t      off;    /* offsetof(ScoreParts, …), a double */
    int         sign;   /* +1 added (the fuel bonus), -1 taken away (a penalty) */
    int         since;  /* the schema version that added it: 2, or 3 (the unfinished part: NULL,
                           read as NAN, in a run a v2 store wrote) */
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
