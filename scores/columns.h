/* columns.h — the columns of the score store's tables (columns.c), the one list that the
 * schema's checks (schema.c), the store's inserts and reads (store.c), the content hash and the
 * checksums (hash.c), import and backup walk.  The tables' SQL is schema.c's. */
#ifndef ED_COLUMNS_H
#define ED_COLUMNS_H

/* Column names of the current tables, in insert order, NULL-terminated (for
 * copying rows column by column with bound parameters). */
extern const char *const columns_run[];
extern const char *const columns_timing[];
extern const char *const columns_event[];
extern const char *const columns_judgement[]; /* v4: a run's past judgements (scores rescore) */
extern const char *const columns_advice[];    /* v5: what the cab's advisory showed (store.h) */

#endif
