/* invariant.h — conditions believed always true, asserted (SQLite's habit, docs/layout.md).
 *
 *   assert(X)   X must hold; a broken one aborts at once (every build of this Makefile: none
 *               defines NDEBUG, so the release tree the tests run asserts too).
 *   ALWAYS(X)   X is believed always true, and the code after it must still fail safe when it
 *   NEVER(X)    is not (NEVER: X believed always false): with assertions on (no NDEBUG) a broken
 *               one aborts, so a test trips it; with NDEBUG each is X itself, and the branch it
 *               guards takes the safe way (an error, nothing written).
 *
 *       if (NEVER(!score_parts_add_up(p, &r->parts)))
 *           return ed_fail(err, "", 0, "...: not stored");
 *
 * Used where a broken invariant would silently give a wrong number: the engine's step
 * (sim_step_sane), the store's write (score_parts_add_up), the optimizer's plan
 * (optimize_plan_sane).  Each check is a function of its own module, so a test calls it on
 * deliberately broken values. */
#ifndef ED_INVARIANT_H
#define ED_INVARIANT_H

#include <assert.h>

#ifndef NDEBUG
#define ALWAYS(X) ((X) ? 1 : (assert(0 && "ALWAYS: " #X), 0))
#define NEVER(X)  ((X) ? (assert(0 && "NEVER: " #X), 1) : 0)
#else
#define ALWAYS(X) ((X) ? 1 : 0)
#define NEVER(X)  ((X) ? 1 : 0)
#endif

#endif
