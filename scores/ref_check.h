/* ref_check.h — a run's fuel reference checked by the store that receives or checks it
 * (issue 27): the reference is the trainer's, not the laptop's.  A run scored against
 * `plan` carries the litres of the plan its laptop computed, or read from its own plan cache
 * (which anybody with sqlite3 can edit: × 3 and the run scores 120).  Here the plan for the
 * run's line content, stock content and options is computed (or read from the receiving
 * store's cache) from the line and stock found on this machine (their ids, as `--line`
 * resolves them) when their content hashes are the run's; the run's ref_fuel_l must be that
 * plan's fuel within REF_CHECK_REL.  Runs whose line or stock is not here (or has other
 * content) cannot be checked: said so, never refused for it.  One plan per distinct
 * (line, stock, options): remembered for the RefCheck's life. */
#ifndef ED_REF_CHECK_H
#define ED_REF_CHECK_H

#include "store.h"

#include <stddef.h>

/* 0.1 %: 0.02 l on demo's 21.1 l; another build's plan may differ in the last digits, a
 * forged cache by a factor. */
#define REF_CHECK_REL 1e-3

typedef struct RefCheckEntry RefCheckEntry;
typedef struct RefCheck {
    Store         *cache;  /* the receiving store's plan cache (NULL: always plan, no cache) */
    RefCheckEntry *v;
    int            n, cap;
    int            planned; /* out: plans computed or read */
} RefCheck;

void ref_check_init(RefCheck *rc, Store *cache);
void ref_check_free(RefCheck *rc);

/* What ref_check_run found. */
enum { REF_OK = 0, REF_FORGED = 1, REF_UNCHECKED = 2 };

/* Check the run's reference: ref_kind "plan" with ref_fuel_l against the plan for line_id /
 * line_hash, stock_id / stock_hash under options (canonical text, record_options_json, with its
 * "part" when a part run).  Other kinds are REF_UNCHECKED (why says so).  Returns REF_OK,
 * REF_FORGED (why: "its fuel reference 63.19 l (plan) is not the plan for its line, stock and
 * options here, 21.06 l"; *plan_l the plan's fuel), REF_UNCHECKED (why), or -1 with why (a
 * plan that fails to compute). */
int ref_check_run(RefCheck *rc, const char *line_id, const char *line_hash, const char *stock_id,
                  const char *stock_hash, const char *options, const char *ref_kind, double ref_fuel_l,
                  double *plan_l, char *why, size_t n);

#endif
