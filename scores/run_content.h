/* run_content.h — a stored run's line and stock as they are on this machine now (issue 27: the
 * three copies of "has this line/stock changed since the run" in scores show / plot RUN, the
 * coach and the reference check, and the diff's stock, in one place).  A run keeps the content
 * hashes of its line and stock (ed_hash_parsed); their directories are found again by the ids
 * the run keeps, as --line / --stock resolve them, and are the run's only while the hashes agree. */
#ifndef ED_RUN_CONTENT_H
#define ED_RUN_CONTENT_H

#include "../src/line.h"
#include "../src/setup.h"
#include "../src/stock.h"

/* setup_defaults, then the line line_id and the stock stock_id loaded (default options, the
 * stock's [effects]).  ED_GO_ON, or another status with err (nothing to free then). */
EdStatus run_content_load(RunSetup *rs, const char *line_id, const char *stock_id, EdError *err);

enum { RUN_CONTENT_SAME = 0, RUN_CONTENT_LINE = 1, RUN_CONTENT_STOCK = 2 };
/* Whether line (NULL: not asked) and stock still have the run's content, line_hash and
 * stock_hash (16 hex digits; an empty stock_hash — a run from before stock hashes — matches any
 * stock): RUN_CONTENT_SAME, or which one has changed (the line first), its hash now in now_hex. */
int run_content_changed(const Line *line, const Stock *stock, const char *line_hash, const char *stock_hash,
                        char now_hex[17]);

#endif
