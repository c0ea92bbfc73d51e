/* must.h — a test's loads and calls that must succeed, or the test fails with the
 * FILE:LINE: message the call gave.  Include after <cmocka.h>. */
#ifndef ED_TEST_MUST_H
#define ED_TEST_MUST_H

#include "../src/err.h"
#include "../src/line.h"
#include "../src/sim.h"
#include "../src/stock.h"

/* rc of a call that reports into err: below 0 fails the test with err's message */
static inline void must(int rc, const EdError *err)
{
    if (rc < 0)
        fail_msg("%s:%d: %s", err->file, err->line, err->msg);
}

/* line (when l is not NULL) and stock (when s is not NULL) loaded from their directories */
static inline void must_load(Line *l, const char *line_dir, Stock *s, const char *stock_dir)
{
    EdError err;
    if (l)
        must(line_load(l, line_dir, &err), &err);
    if (s)
        must(stock_load(s, stock_dir, &err), &err);
}

/* line and stock loaded (must_load), o the default options with the stock's [effects] */
static inline void must_load_run(Line *l, const char *line_dir, Stock *s, const char *stock_dir, SimOptions *o)
{
    must_load(l, line_dir, s, stock_dir);
    sim_options_default(o);
    char why[256];
    if (sim_options_stock_effects(o, s, why, sizeof why) < 0)
        fail_msg("%s: [effects]: %s", stock_dir, why);
}

#endif
