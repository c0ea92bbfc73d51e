/* ecodrive scores rescore / delete / rename-driver / import — the trainer's desk,
 * administration side (see cmd_scores_desk.h and docs/scores.md). */
#include "cmd_scores_desk.h"

#include "../jsonutil.h"
#include "../setup.h"
#include "../../scores/classes.h"
#include "../../scores/desk.h"
#include "../../scores/pending.h"
#include "../../scores/tmpdir.h"
#include "../../scores/score.h"
#include "../../scores/spoof.h"
#include "../../scores/store.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct DeskArgs {
    const char *db, *policy, *line;
    int dry_run, undelete, all_or_nothing, new_driver;
    const char *pos[256];
    int npos;
} DeskArgs;

enum { D_POLICY = 1, D_LINE = 2, D_DRY_RUN = 4, D_UNDELETE = 8, D_ALL_OR_NOTHING = 16, D_NEW_DRIVER = 32 };

static const SetupOpt d_db[] = {{"db", 1, offsetof(DeskArgs, db), NULL}},
                      d_policy[] = {{"policy", 1, offsetof(DeskArgs, policy), NULL}},
                      d_line[] = {{"line", 1, offsetof(DeskArgs, line), NULL}},
                      d_dry_run[] = {{"dry-run", 0, offsetof(DeskArgs, dry_run), NULL}},
                      d_undelete[] = {{"undelete", 0, offsetof(DeskArgs, undelete), NULL}},
                      d_aon[] = {{"all-or-nothing", 0, offsetof(DeskArgs, all_or_nothing), NULL}},
                      d_newdrv[] = {{"new-driver", 0, offsetof(DeskArgs, new_driver), NULL}};
/* the desk's options: --db for all, then each other one allowed by the D_* bit of its place,
 * desk_opts[k] by 1 << (k - 1) (the enum's order) */
static const SetupOpt *const desk_opts[] = {d_db, d_policy, d_line, d_dry_run, d_undelete, d_aon, d_newdrv};

/* Options of subcommand sub (allowed: D_* mask), then between npos_min and npos_max
 * positional arguments.  ED_GO_ON, ED_DONE (--help printed) or ED_BAD_USAGE. */
static EdStatus desk_args(int argc, char **argv, const char *sub, int allowed, int npos_min, int npos_max,
                          const char *help, DeskArgs *a)
{
    memset(a, 0, sizeof *a);
    SetupTable tabs[SETUP_NOPTS(desk_opts)];
    for (int k = 0; k < SETUP_NOPTS(desk_opts); k++)
        tabs[k] = (SetupTable){desk_opts[k], 1, a, k == 0 || (allowed & 1 << (k - 1))};
    char cmd[64];
    snprintf(cmd, sizeof cmd, "scores %s", sub);
    int max = npos_max < SETUP_NOPTS(a->pos) ? npos_max : SETUP_NOPTS(a->pos);
    return setup_parse_tables(cmd, help, NULL, argc, argv, tabs, SETUP_NOPTS(tabs), a->pos, npos_min, max, &a->npos);
}

static void fmt_score(char *buf, size_t n, double v)
{
    if (isnan(v))
        snprintf(buf, n, "—");
    else
        snprintf(buf, n, "%.1f", v);
}

/* ---- rescore ---- */

static const char rescore_help[] =
    "usage: ecodrive scores rescore --policy FILE [--line L] [--db FILE]\n"
    "\n"
    "Re-judges the stored runs (all, or those of line L: its id as `scores show`\n"
    "prints it) under the policy FILE, from what is stored of each run: status,\n"
    "distance, fuel, overspeed, harsh braking, its timing points and its stored fuel\n"
    "reference (never recomputed: a policy asking for another kind of reference is\n"
    "applied against the one the run has, and the summary says how many).  A run\n"
    "already judged under exactly this policy is not touched.  The judgement each run\n"
    "had (score, parts, policy) is kept; `scores show RUN` lists them.  One\n"
    "transaction: all the runs are re-judged or none.  Prints old -> new per run.\n";

static EdStatus run_rescore(const DeskArgs *a, Store *unopened)
{
    (void)unopened;
    EdStatus rc;
    if (!a->policy) {
        fprintf(stderr, "ecodrive scores rescore: --policy FILE is required (see --help)\n");
        return ED_BAD_USAGE;
    }
    EdError err;
    ScorePolicy pol;
    if (score_policy_load(&pol, a->policy, &err) < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    const char *line = a->line;
    if (line) { /* lines/demo/ or demo: the stored id is the directory's name */
        size_t n = strlen(line);
        while (n > 1 && line[n - 1] == '/')
            n--;
        static char base[256];
        snprintf(base, sizeof base, "%.*s", (int)n, line);
        char *slash = strrchr(base, '/');
        line = slash ? slash + 1 : base;
    }
    Store *st;
    if ((rc = scores_open(a->db, 0, &st)) != ED_GO_ON)
        return rc;
    RescoreResult res;
    if (desk_rescore(st, &pol, line, &res, &err) < 0) {
        setup_print_error(&err);
        store_close(st);
        return ED_FAILED;
    }
    store_close(st);
    for (long i = 0; i < res.nchanges; i++) {
        const RescoreChange *c = &res.changes[i];
        char o[24], n[24];
        fmt_score(o, sizeof o, c->old_score);
        fmt_score(n, sizeof n, c->new_score);
        printf("%.12s  %-24s %7s -> %-7s (policy %s -> %s)\n", c->id, c->driver, o, n,
               c->old_policy_hash[0] ? c->old_policy_hash : "\"\"", pol.hash);
    }
    printf("rescored %ld run%s under %s (policy %s); %ld already judged under it, unchanged\n", res.nchanges,
           res.nchanges == 1 ? "" : "s", a->policy, pol.hash, res.unchanged);
    if (!line)
        printf("policy %s is now this store's: leaderboards, history and reports judge by it unless --policy, "
               "--policy-hash or $ECODRIVE_POLICY say otherwise, and imported runs are re-judged under it\n",
               pol.hash);
    if (res.ref_kept)
        printf("note: %ld run%s judged against %s stored fuel reference, not the '%s' the policy asks for "
               "(a reference is not recomputed)\n",
               res.ref_kept, res.ref_kept == 1 ? "" : "s", res.ref_kept == 1 ? "its" : "their", pol.reference);
    if (res.no_ref)
        printf("note: %ld finished run%s without a stored fuel reference: fuel not judged\n", res.no_ref,
               res.no_ref == 1 ? "" : "s");
    long nu = res.nunverified;
    if (nu) {
        fprintf(stderr, "ecodrive scores rescore: %ld run%s not re-judged: %s not match %s checksum (changed since "
                        "written; never signed again, `ecodrive scores check` names %s):",
                nu, nu == 1 ? "" : "s", nu == 1 ? "it does" : "they do", nu == 1 ? "its" : "their",
                nu == 1 ? "it" : "them");
        for (long i = 0; i < nu && i < RESCORE_NAMED; i++)
            fprintf(stderr, " %.12s", res.unverified[i]);
        fprintf(stderr, "%s\n", nu > RESCORE_NAMED ? " …" : "");
    }
    desk_rescore_free(&res);
    return nu ? ED_FAILED : ED_DONE;
}

int scores_show_judgements(Store *st, const char *id, FILE *fp, cJSON *json)
{
    EdError err;
    Judgement *v;
    int n;
    if (desk_judgements(st, id, &v, &n, &err) < 0) {
        setup_print_error(&err);
        return -1;
    }
    if (json) {
        cJSON *arr = cJSON_AddArrayToObject(json, "judgements");
        for (int i = 0; i < n && arr; i++) {
            cJSON *o = cJSON_CreateObject();
            if (!o)
                break;
            cJSON_AddNumberToObject(o, "seq", v[i].seq);
            cJSON_AddStringToObject(o, "replaced", v[i].date);
            cJSON_AddStringToObject(o, "policy_hash", v[i].policy_hash);
            ed_json_num(o, "score", v[i].score, 0);
            cJSON_AddBoolToObject(o, "on_time", v[i].on_time);
            ed_json_num(o, "fuel_bonus", v[i].parts.fuel_bonus, 0);
            ed_json_num(o, "penalties", record_penalties(&v[i].parts), 0);
            cJSON_AddItemToArray(arr, o);
        }
    } else if (n) {
        fprintf(fp, "past judgements %d (oldest first)\n", n);
        for (int i = 0; i < n; i++) {
            char s[24];
            fmt_score(s, sizeof s, v[i].score);
            fprintf(fp, "  %d. score %7s  bonus %5.1f  penalties %6.1f  policy %-16s  replaced %s\n", v[i].seq, s,
                    isnan(v[i].parts.fuel_bonus) ? 0 : v[i].parts.fuel_bonus, record_penalties(&v[i].parts),
                    v[i].policy_hash[0] ? v[i].policy_hash : "\"\"", v[i].date);
        }
    }
    free(v);
    return 0;
}

/* ---- delete ---- */

static const char delete_help[] =
    "usage: ecodrive scores delete RUN [--dry-run] [--db FILE]\n"
    "\n"
    "Deletes one run (a forged or mistaken one): RUN is its id or a unique prefix of\n"
    "at least 6 digits.  Its timing points, events and past judgements go with it, in\n"
    "one transaction.  Asks nothing; prints what it removed.  --dry-run prints what\n"
    "would go and changes nothing.  Importing the file that brought the run again\n"
    "brings it back.\n";

static EdStatus run_delete(const DeskArgs *a, Store *st)
{
    EdError err;
    DeleteResult res;
    int found = desk_delete_run(st, a->pos[0], a->dry_run, &res, &err);
    store_close(st);
    if (found <= 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    const RunRecord *r = &res.run;
    char s[24];
    fmt_score(s, sizeof s, r->parts.score);
    printf("%s run %s: driver %s, line %s, %s, %s, score %s; with %ld timing point%s, %ld event%s, %ld past "
           "judgement%s\n",
           a->dry_run ? "would delete" : "deleted", r->id, r->driver, r->line_id, r->date, text_status_name(r->status),
           s, res.timing, res.timing == 1 ? "" : "s", res.events, res.events == 1 ? "" : "s", res.judgements,
           res.judgements == 1 ? "" : "s");
    record_free(&res.run);
    return ED_DONE;
}

/* ---- rename-driver ---- */

static const char rename_help[] =
    "usage: ecodrive scores rename-driver OLD NEW [--new-driver] [--db FILE]\n"
    "\n"
    "Gives every run of driver OLD the name NEW; when NEW has runs already, the two\n"
    "drivers are merged.  Both names are normalised and checked as --driver is (NFC,\n"
    "trimmed, single spaces; control, zero-width and bidi characters refused in NEW);\n"
    "OLD may also be a stored name holding such a character, given exactly.  One\n"
    "transaction; a renamed run's checksum is recomputed when it matched before (a run\n"
    "edited since it was written is renamed but never signed again).  A NEW that is no\n"
    "driver yet but looks like one (UTS #39 confusable) or mixes scripts is refused\n"
    "unless --new-driver.\n";

static EdStatus run_rename_driver(const DeskArgs *a, Store *unopened)
{
    (void)unopened;
    EdStatus rc;
    char oldn[STORE_DRIVER_MAX], newn[STORE_DRIVER_MAX], why[128];
    if (text_name_normalize(a->pos[1], newn, sizeof newn, why, sizeof why) < 0) {
        fprintf(stderr, "ecodrive scores rename-driver: NEW: %s\n", why);
        return ED_BAD_USAGE;
    }
    int raw_old = text_name_normalize(a->pos[0], oldn, sizeof oldn, why, sizeof why) < 0;
    if (raw_old) { /* a stored name the check refuses (taken by an older ecodrive): exactly as given */
        if (strlen(a->pos[0]) >= sizeof oldn || !*a->pos[0]) {
            fprintf(stderr, "ecodrive scores rename-driver: OLD: %s\n", why);
            return ED_BAD_USAGE;
        }
        ed_strlcpy(oldn, a->pos[0], sizeof oldn);
    }
    if (strcmp(oldn, newn) == 0) {
        fprintf(stderr, "ecodrive scores rename-driver: OLD and NEW are the same name '%s'\n", newn);
        return ED_BAD_USAGE;
    }
    Store *st;
    if ((rc = scores_open(a->db, 0, &st)) != ED_GO_ON)
        return rc;
    EdError err;
    if (!a->new_driver) {
        NameSpoof *ns;
        char like[STORE_DRIVER_MAX + 80];
        if (name_spoof_open(&ns, st, &err) < 0) {
            setup_print_error(&err);
            store_close(st);
            return ED_FAILED;
        }
        int sp = name_spoof_check(ns, newn, like, sizeof like);
        name_spoof_close(ns);
        if (sp != 0 && strcmp(like, oldn) != 0) {
            if (sp == 1)
                fprintf(stderr, "ecodrive scores rename-driver: NEW '%s' looks like the driver '%s' already here "
                                "(confusable, UTS #39); nothing renamed (--new-driver if it is another name)\n",
                        newn, like);
            else
                fprintf(stderr, "ecodrive scores rename-driver: NEW '%s': %s; nothing renamed (--new-driver)\n", newn,
                        sp < 0 ? "ICU's spoof checker failed" : like);
            store_close(st);
            return ED_FAILED;
        }
    }
    long moved, before, unverified;
    int r = desk_rename_driver_v(st, oldn, newn, &moved, &before, &unverified, &err);
    EdError cerr; /* the driver's classes follow the name (a class is the desk's own table) */
    if (r == 0 && moved > 0 && classes_rename(st, oldn, newn, &cerr) < 0)
        setup_print_error(&cerr);
    store_close(st);
    if (r < 0) {
        setup_print_error(&err);
        return ED_FAILED;
    }
    if (moved == 0) {
        fprintf(stderr, "ecodrive scores rename-driver: no run of driver '%s' in the store%s\n", oldn,
                raw_old ? " (OLD given exactly: it is not a name --driver takes)" : "");
        return ED_FAILED;
    }
    printf("renamed %ld run%s of '%s' to '%s'", moved, moved == 1 ? "" : "s", oldn, newn);
    if (before)
        printf(", merged with the %ld run%s '%s' had", before, before == 1 ? "" : "s", newn);
    printf("\n");
    if (unverified)
        fprintf(stderr,
                "ecodrive scores rename-driver: %ld of them did not match their checksum (changed since written): "
                "renamed, not signed again (`ecodrive scores check` names them)\n",
                unverified);
    return ED_DONE;
}

/* ---- import ---- */

static const char import_help[] =
    "usage: ecodrive scores import A.db [B.db …] [--undelete] [--all-or-nothing] [--new-driver] [--db FILE]\n"
    "\n"
    "Merges the runs of other score stores (e.g. drivers' laptops) into this one,\n"
    "each file on its own: opened read-only and treated as untrusted, it must pass\n"
    "SQLite's integrity check and have exactly this version's schema (an older store:\n"
    "open it once with this ecodrive to migrate it); every value is checked, every\n"
    "run's checksum (a changed byte anywhere in a run names the run) and its score\n"
    "against its parts under its own stored policy; its rows are copied in one\n"
    "transaction, so a bad file imports nothing.  A run already present (same run id,\n"
    "same recorded content, even if re-judged or renamed here since) is skipped:\n"
    "importing a file twice adds nothing the second time; the same run id with other\n"
    "content refuses that file and names the conflicting ids.  One summary line per\n"
    "file; a refused file is named with why, the other files are still imported, and\n"
    "the exit status is then 1.  `ecodrive scores hash` shows the store is untouched.\n"
    "A run scored against the plan must carry the plan for its line, stock and options\n"
    "as computed here (when that line and stock are on this machine): a laptop's plan\n"
    "cache cannot flatter its runs.  A run whose recorded content is another run's\n"
    "here under a new id (a copy) refuses the file.  A run deleted here (`scores\n"
    "delete`) is not brought back: skipped and counted, unless --undelete.  A run\n"
    "whose date cannot be (more than 5 min in the future, before 2020: a laptop's\n"
    "clock) is refused alone, named with why, the file's other runs imported; with\n"
    "--all-or-nothing it refuses the whole file.  A new driver whose name looks like\n"
    "a driver's here (\"Аna\" with a Cyrillic А, a full-width \"Ａna\": UTS #39,\n"
    "ICU's spoof checker) or mixes scripts refuses the file naming both, unless\n"
    "--new-driver.  Exit 1 when any run or file was refused.\n";

static EdStatus run_import(const DeskArgs *a, Store *st)
{
    int refused = 0;
    long total = 0, refused_runs = 0;
    for (int i = 0; i < a->npos; i++) {
        EdError err;
        StoreImportOpts io = {a->undelete, 1, a->all_or_nothing, a->new_driver};
        StoreImportResult r;
        /* a server's store (the depot's): copied into a private SQLite file first (backup_copy_to),
         * then imported from it as any laptop's, every check the same */
        char tmpdir[4096], tmpdb[4200];
        int made = 0; /* tmpdir was made */
        const char *from = a->pos[i];
        int ok = 1;
        if (store_path_is_server(a->pos[i])) {
            Store *src = NULL;
            long copied;
            ok = made = tmpdir_make(tmpdir, sizeof tmpdir, "import") == 0;
            if (!ok)
                ed_fail(&err, a->pos[i], 0, "cannot make a temporary directory: %s", strerror(errno));
            snprintf(tmpdb, sizeof tmpdb, "%s/server.db", tmpdir);
            ok = ok && store_open(&src, a->pos[i], &err) == 0 && backup_copy_to(src, tmpdb, &copied, &err) == 0;
            store_close(src);
            from = tmpdb;
        }
        int ir = ok ? import_store_ex(st, from, &io, &r, &err) : -1;
        if (made) /* the copy with the -wal and -shm SQLite left beside it */
            tmpdir_remove(tmpdir);
        if (ir < 0) {
            setup_print_error(&err); /* FILE: why; nothing imported */
            printf("refused %s: nothing imported from it\n", a->pos[i]);
            refused++;
            continue;
        }
        for (long k = 0; k < r.nrefused && k < STORE_IMPORT_NAMED; k++)
            fprintf(stderr, "%s:0: %s; not imported\n", a->pos[i], r.refused[k]);
        if (r.nrefused > STORE_IMPORT_NAMED)
            fprintf(stderr, "%s:0: … and %ld more runs refused for their dates\n", a->pos[i], r.nrefused - STORE_IMPORT_NAMED);
        long added = r.added;
        printf("imported %ld run%s from %s, %ld already present", added, added == 1 ? "" : "s", a->pos[i], r.skipped);
        if (r.deleted_skipped)
            printf(", %ld skipped as deleted here (--undelete brings %s back)", r.deleted_skipped,
                   r.deleted_skipped == 1 ? "it" : "them");
        if (r.undeleted)
            printf(", %ld of them deleted here before (--undelete)", r.undeleted);
        if (r.rejudged)
            printf(", %ld re-judged under this store's policy", r.rejudged);
        if (r.nrefused)
            printf(", %ld refused for %s date%s (named above; --all-or-nothing refuses the file)", r.nrefused,
                   r.nrefused == 1 ? "its" : "their", r.nrefused == 1 ? "" : "s");
        printf("\n");
        if (r.refs_unchecked)
            printf("note: %ld run%s scored against the plan not checked against it: %s line or stock is not on this "
                   "machine\n",
                   r.refs_unchecked, r.refs_unchecked == 1 ? "" : "s", r.refs_unchecked == 1 ? "its" : "their");
        total += added;
        if (r.nrefused)
            refused_runs += r.nrefused;
    }
    store_close(st);
    if (a->npos > 1)
        printf("%d file%s: %d imported, %d refused; %ld run%s added\n", a->npos, a->npos == 1 ? "" : "s",
               a->npos - refused, refused, total, total == 1 ? "" : "s");
    return refused || refused_runs ? ED_FAILED : ED_DONE;
}

/* ---- classes of trainees ---- */

static const char class_help[] =
    "usage: ecodrive scores class add CLASS DRIVER… | list [CLASS] | remove CLASS [DRIVER…] [--db FILE]\n"
    "\n"
    "Named classes of trainees, kept in the store (its table `classes`): add drivers to a\n"
    "class (made when new), list the classes with each driver's runs, remove drivers (or,\n"
    "without any, the whole class).  leaderboard, history, report and `ecodrive coach` take\n"
    "--class CLASS for the class's drivers.  Names as --driver takes them (normalised).\n";

static EdStatus run_class(const DeskArgs *a, Store *unopened)
{
    (void)unopened;
    EdStatus rc;
    const char *verb = a->pos[0];
    int add = !strcmp(verb, "add"), list = !strcmp(verb, "list"), rem = !strcmp(verb, "remove");
    if (!add && !list && !rem) {
        fprintf(stderr, "ecodrive scores class: '%s': expected add, list or remove\n", verb);
        return ED_BAD_USAGE;
    }
    if ((add && a->npos < 3) || (rem && a->npos < 2) || (list && a->npos > 2)) {
        fprintf(stderr, "ecodrive scores class %s: %s\n", verb,
                add ? "CLASS and at least one DRIVER" : rem ? "which CLASS?" : "at most one CLASS");
        return ED_BAD_USAGE;
    }
    /* every name in its stored form: the class, then the drivers */
    static char names[256][STORE_DRIVER_MAX];
    const char *ptr[256];
    char why[160];
    for (int i = 1; i < a->npos; i++) {
        if (text_name_normalize(a->pos[i], names[i], sizeof names[i], why, sizeof why) < 0 || !names[i][0]) {
            fprintf(stderr, "ecodrive scores class %s: %s '%.60s': %s\n", verb, i == 1 ? "CLASS" : "DRIVER", a->pos[i],
                    names[i][0] ? why : "an empty name");
            return ED_BAD_USAGE;
        }
        ptr[i] = names[i];
    }
    Store *st;
    if ((rc = scores_open(a->db, list, &st)) != ED_GO_ON)
        return rc;
    EdError err;
    long n = 0;
    if (add || rem) {
        int r = add ? classes_add(st, names[1], ptr + 2, a->npos - 2, &n, &err)
                    : classes_remove(st, names[1], ptr + 2, a->npos - 2, &n, &err);
        if (r < 0) {
            setup_print_error(&err);
            store_close(st);
            return ED_FAILED;
        }
        if (add) {
            printf("class %s: %ld driver%s added, %ld already in it\n", names[1], n, n == 1 ? "" : "s",
                   (long)(a->npos - 2) - n);
            StoreClassMember *m; /* say who has no run here yet (a typo, or a trainee still to drive) */
            int k;
            if (classes_list(st, names[1], &m, &k, &err) == 0) {
                for (int i = 0; i < k; i++)
                    if (m[i].runs == 0)
                        printf("note: %s has no run in this store yet\n", m[i].driver);
                free(m);
            }
        } else if (n == 0) {
            fprintf(stderr, "ecodrive scores class remove: %s\n",
                    a->npos > 2 ? "none of these drivers is in that class" : "no such class");
            store_close(st);
            return ED_FAILED;
        } else {
            printf("class %s: %ld driver%s removed\n", names[1], n, n == 1 ? "" : "s");
        }
        store_close(st);
        return ED_DONE;
    }
    StoreClassMember *m;
    int k;
    if (classes_list(st, a->npos > 1 ? names[1] : NULL, &m, &k, &err) < 0) {
        setup_print_error(&err);
        store_close(st);
        return ED_FAILED;
    }
    store_close(st);
    if (k == 0 && a->npos > 1) {
        fprintf(stderr, "ecodrive scores class list: no class %s\n", names[1]);
        return ED_FAILED;
    }
    if (k == 0)
        printf("no classes (scores class add CLASS DRIVER…)\n");
    for (int i = 0; i < k; i++) {
        if (i == 0 || strcmp(m[i].klass, m[i - 1].klass) != 0) {
            int c = 0;
            for (int j = i; j < k && !strcmp(m[j].klass, m[i].klass); j++)
                c++;
            printf("%s%s (%d driver%s)\n", i ? "\n" : "", m[i].klass, c, c == 1 ? "" : "s");
        }
        printf("  %-40s %6ld run%s\n", m[i].driver, m[i].runs, m[i].runs == 1 ? "" : "s");
    }
    free(m);
    return ED_DONE;
}

/* ---- the desk's subcommands: their options (D_*), positional arguments and help ---- */

static const struct {
    const char *name;
    int         allowed, npos_min, npos_max;
    const char *help;
    int         opens; /* the store opened before run (which closes it); else run opens it itself, after its checks */
    EdStatus (*run)(const DeskArgs *a, Store *st);
} desk_subs[] = {
    {"rescore", D_POLICY | D_LINE, 0, 0, rescore_help, 0, run_rescore},
    {"delete", D_DRY_RUN, 1, 1, delete_help, 1, run_delete},
    {"rename-driver", D_NEW_DRIVER, 2, 2, rename_help, 0, run_rename_driver},
    {"import", D_UNDELETE | D_ALL_OR_NOTHING | D_NEW_DRIVER, 1, 256, import_help, 1, run_import},
    {"class", 0, 1, 256, class_help, 0, run_class},
};

EdStatus scores_sub_desk(int argc, char **argv)
{
    for (size_t i = 0; i < sizeof desk_subs / sizeof desk_subs[0]; i++)
        if (strcmp(argv[0], desk_subs[i].name) == 0) {
            DeskArgs a;
            EdStatus rc = desk_args(argc, argv, desk_subs[i].name, desk_subs[i].allowed, desk_subs[i].npos_min,
                                    desk_subs[i].npos_max, desk_subs[i].help, &a);
            Store *st = NULL;
            if (rc == ED_GO_ON && desk_subs[i].opens)
                rc = scores_open(a.db, 0, &st);
            return rc != ED_GO_ON ? rc : desk_subs[i].run(&a, st);
        }
    fprintf(stderr, "ecodrive scores: unknown subcommand '%s'\n", argv[0]);
    return ED_BAD_USAGE;
}
