/* keep_run.c — the end of a run: scored, then stored, kept pending or handed back (keep_run.h). */
#include "keep_run.h"

#include "../src/invariant.h"
#include "../src/report.h"
#include "datadir.h"

#include <stdlib.h>
#include <string.h>

void keep_store_close(KeepStore *ks)
{
    if (!ks)
        return;
    store_close(ks->st);
    ks->st = NULL;
    ks->nrekeyed = 0;
}

/* Runs stored under the line's or stock's raw-byte hash: to its content hash (best effort),
 * once per line and stock for the store's life. */
static void rekey_once(KeepStore *ks, const Sim *sim)
{
    const Line *l = sim->m.line;
    const Stock *s = sim->m.stock;
    for (int i = 0; i < ks->nrekeyed; i++)
        if (ks->rekeyed[i].line == l->hash && ks->rekeyed[i].stock == s->hash)
            return;
    long moved;
    EdError err;
    rekey_hashes(ks->st, l->hash, l->legacy_hash, s->hash, s->legacy_hash, &moved, &err);
    if (ks->nrekeyed < KEEP_STORE_REKEYED) {
        ks->rekeyed[ks->nrekeyed].line = l->hash;
        ks->rekeyed[ks->nrekeyed].stock = s->hash;
        ks->nrekeyed++;
    }
}

/* The store of a run recorded at db (ks's, opened now when it is not yet): 0, or -1 with serr
 * (the run is then scored without it and kept pending). */
static int open_store(KeepStore *ks, const char *db, const Sim *sim, ScoreSaved *saved, EdError *serr)
{
    if (!ks->st) {
        if (pending_open_and_drain(&ks->st, db, &saved->drained, saved->notice, sizeof saved->notice, serr) < 0) {
            ks->st = NULL;
            return -1;
        }
        ed_strlcpy(ks->db, db, sizeof ks->db);
        ks->nrekeyed = 0;
    }
    rekey_once(ks, sim);
    return 0;
}

KeepOutcome keep_run(const KeepJob *j, KeepStore *ks, KeptRun *k, EdError *err)
{
    memset(k, 0, sizeof *k);
    k->outcome = KEEP_NOT_SCORED;
    const Sim *sim = j->sim;
    int last = sim->m.line->nstations - 1;
    int from = j->to > 0 ? j->from : 0, to = j->to > 0 ? j->to : last;
    int part = from > 0 || to < last;
    ScorePolicy found;
    const ScorePolicy *pol = j->policy;
    if (!pol) {
        if (score_policy_find(&found, j->policy_path, err) < 0)
            return KEEP_NOT_SCORED;
        pol = &found;
    }
    ScoreSaved *saved = &k->saved;
    RunRecord *out = &k->rec;
    /* the run's terminus is the part's: passed without stopping, the run overran it (a part's
     * end is not the line's, which record_status_from_sim judges) */
    RunStatus status = j->status;
    if ((status == RUN_FINISHED || status == RUN_OVERRAN) && to >= 0 && to <= last)
        status = sim->m.line->stations[to].stop && !sim->timing[to].stopped ? RUN_OVERRAN : RUN_FINISHED;
    if (record_from_sim(out, sim, j->driver ? j->driver : "(not recorded)", j->mode, status, j->trace, err) < 0) {
        memset(out, 0, sizeof *out);
        return KEEP_NOT_SCORED;
    }
    if (part && record_part(out, sim, from, to, err) < 0)
        goto fail;
    /* "late" as every screen counts it: beyond the policy's tolerance, the part's points only */
    out->late_events = report_late_count(sim, from, to, pol->score_late_grace_s);
    KeepStore own = KEEP_STORE_INIT;
    if (!ks)
        ks = &own;
    Store *st = NULL;
    EdError serr;
    int store_ok = 1;
    const char *db = j->db_path;
    char def[ED_ERR_FILE]; /* the default store's path: db may point here to the end */
    if (j->driver) {
        int no_store = 0;
        if (!db) {
            /* no usable data directory (a file, /dev/null, /proc): the run is scored all the same
             * and kept pending, or else its whole record goes to the caller (KEEP_LOST), never lost */
            if (store_default_path(def, sizeof def, &serr) < 0) {
                no_store = 1;
                if (ed_data_dir(def, sizeof def, "scores.db") < 0)
                    ed_strlcpy(def, "scores.db", sizeof def);
            }
            db = def;
        }
        ed_strlcpy(saved->db, db, sizeof saved->db);
        if (!no_store && open_store(ks, db, sim, saved, &serr) == 0)
            st = ks->st;
        else
            store_ok = 0; /* scored without the store, then kept pending */
    }
    ScoreRef ref;
    if ((part ? score_plan_reference(st, pol, sim->m.line, sim->m.stock, &sim->m.opt, j->plan_fn, j->plan_ctx, &ref,
                                     err)
              : score_reference(st, pol, sim->m.line, sim->m.stock, &sim->m.opt, j->plan_fn, j->plan_ctx, &ref, err))
        < 0) {
        keep_store_close(&own);
        goto fail;
    }
    score_run(pol, out, &ref);
    if (NEVER(!score_parts_add_up(pol, &out->parts))) { /* a wrong number is never stored */
        ed_fail(err, "", 0, "the score of run %s does not add up (score = base + bonus - parts): not stored",
                out->id);
        keep_store_close(&own);
        goto fail;
    }
    if (st && store_add_run(st, out, &serr) < 0) {
        store_ok = 0;
        keep_store_close(ks); /* the next run opens it again (a server back, space freed) */
    }
    keep_store_close(&own);
    if (!j->driver || store_ok)
        return k->outcome = KEEP_STORED;
    ed_format(&serr, saved->store_error, sizeof saved->store_error);
    EdError perr;
    if (pending_keep(out, db, saved->pending, sizeof saved->pending, &perr) == 0)
        return k->outcome = KEEP_PENDING;
    ed_strlcpy(saved->pending_error, perr.msg, sizeof saved->pending_error);
    k->lost_json = pending_record_json(out, saved->db); /* the path the run would have gone to */
    return k->outcome = KEEP_LOST;
fail:
    record_free(out);
    memset(k, 0, sizeof *k);
    k->outcome = KEEP_NOT_SCORED;
    return KEEP_NOT_SCORED;
}

void keep_run_free(KeptRun *k)
{
    if (!k)
        return;
    if (k->outcome >= 0)
        record_free(&k->rec);
    free(k->lost_json);
    memset(k, 0, sizeof *k);
    k->outcome = KEEP_NOT_SCORED;
}

void keep_run_say(FILE *f, const char *who, const KeptRun *k)
{
    const ScoreSaved *s = &k->saved;
    if (k->outcome < 0 || !s->db[0]) /* not scored (the caller says why), or not recorded */
        return;
    if (k->outcome == KEEP_STORED) {
        if (s->notice[0])
            fprintf(f, "%s: %s\n", who, s->notice);
        return;
    }
    fprintf(f, "%s: the score store could not be written: %s\n", who, s->store_error);
    if (k->outcome == KEEP_PENDING) {
        /* never lost: the run waits in a file and goes into the store next time */
        fprintf(f,
                "%s: run %s is kept pending in %s;"
                " it is written into the store the next time the store is opened\n",
                who, k->rec.id, s->pending);
        return;
    }
    fprintf(f,
            "%s: nor a pending file: %s\n"
            "%s: run %s is NOT stored; its whole record follows on one line (JSON). Save it as\n"
            "%s:   %s.pending/%s.json\n"
            "%s: and it is written into the store the next time the store is opened.\n"
            "%s\n",
            who, s->pending_error, who, k->rec.id, who, s->db, k->rec.id, who,
            k->lost_json ? k->lost_json : "(out of memory)");
}

void keep_run_line(char *buf, size_t n, const KeptRun *k, const char *status)
{
    const ScoreSaved *s = &k->saved;
    if (k->outcome == KEEP_STORED)
        snprintf(buf, n, "run %.8s recorded as %s in %.100s", k->rec.id, status, s->db);
    else if (k->outcome == KEEP_PENDING)
        snprintf(buf, n, "store not writable: run %.8s (%.8s) kept pending in %.96s", k->rec.id, status, s->pending);
    else if (k->outcome == KEEP_LOST)
        snprintf(buf, n, "run %.8s NOT stored nor kept pending: %.100s", k->rec.id, s->pending_error);
    else if (n)
        buf[0] = 0;
}
