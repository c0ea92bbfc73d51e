/* ecodrive scores — leaderboards, a driver's history, the trainer's report, one
 * run in full, import of another store, export.  See docs/scores.md. */
#include "commands.h"
#include "json_error.h"
#include "cmd_scores_desk.h"
#include "cmd_scores_plot.h"
#include "cmd_scores_text.h"
#include "scores_open.h"
#include "uri_check.h"
#include "../jsonutil.h"
#include "../outfmt.h"
#include "../line.h"
#include "../setup.h"
#include "../textcol.h"
#include "../../scores/classes.h"
#include "../../scores/desk.h"
#include "../../scores/desk_stats.h"
#include "../../scores/record_json.h"
#include "../../scores/report.h"
#include "../../scores/report_walk.h"
#include "../../scores/run_content.h"
#include "../report.h"
#include "../../scores/isodate.h"
#include "../../scores/numtext.h"
#include "../../scores/parts.h"
#include "../../scores/pending.h"
#include "../../scores/schema.h"
#include "../../scores/score.h"
#include "../../scores/store.h"
#include "../../scores/store_open.h"
#include "../../ui/plot.h"
#include "../outfile.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static const char scores_help[] =
    "usage: ecodrive scores SUBCOMMAND [options]   (ecodrive scores SUBCOMMAND --help)\n"
    "\n"
    "  leaderboard --line L [--stock S]   best run per driver among runs judged alike\n"
    "  history --driver D [--line L]      a driver's runs over time and the trend per week\n"
    "  report --line L [--stock S] [--csv|--json]  drivers x runs with every bonus and\n"
    "                                     penalty, section by section against the plan\n"
    "  diff RUN1 RUN2                     two runs section by section: time, fuel, advices\n"
    "  show RUN                           one run in full (id or a unique prefix)\n"
    "  import A.db|postgresql://… […]     merge other stores (drivers' laptops, a depot);\n"
    "                                     exit 1 if any file or run was refused\n"
    "  export [--csv] | --to DEST         every run as JSON (or CSV) on stdout, streamed;\n"
    "                                     or the whole store into a new file or server\n"
    "  rescore --policy P [--line L]      re-judge stored runs under policy P (old kept)\n"
    "  delete RUN [--dry-run]             delete a forged or mistaken run\n"
    "  rename-driver OLD NEW              rename a driver, or merge two\n"
    "  check [--json]                     every problem named: checksums, copies, dates, references\n"
    "  plot --driver D --out FILE         D's score, fuel per km and penalties over time\n"
    "  hash                               content hash of the store (every row)\n"
    "  class add C D… | list | remove C   named classes of trainees (--class C on leaderboard,\n"
    "                                     history, report and ecodrive coach)\n"
    "\n"
    "report, history and export take --since DATE --until DATE (ISO 8601), --line L and\n"
    "--driver D to choose the runs.\n"
    "Every subcommand takes --db FILE, or --db postgresql://… (a store on a PostgreSQL\n"
    "server); the default store is $ECODRIVE_DB, else $XDG_DATA_HOME/ecodrive/scores.db,\n"
    "else ~/.local/share/ecodrive/scores.db.\n";

#define SCORES_MAX_MODEL_ARGS 40

typedef struct ScoresArgs {
    const char *db, *line, *stock, *driver;
    int csv, json;
    const char *policy, *policy_hash, *options; /* the group a leaderboard ranks */
    int group, all;
    const char *model_opt[SCORES_MAX_MODEL_ARGS], *model_arg[SCORES_MAX_MODEL_ARGS]; /* --dx … as given */
    int nmodel;
    const char *pos[4];
    int npos;
    char driver_buf[STORE_DRIVER_MAX]; /* --driver normalised; a->driver points here */
    const char *since_arg, *until_arg;  /* --since / --until as given */
    const char *to;                     /* export --to DEST */
    const char *out;                    /* plot --out FILE */
    char since[32], until[32];          /* their bounds (iso_date_bound), "" when not given */
    const char *pdf, *html;             /* report --pdf FILE, desk --html FILE */
    const char *klass;                  /* --class C: its stored form (class_buf) */
    char class_buf[STORE_DRIVER_MAX];
    char (*members)[STORE_DRIVER_MAX];  /* the class's drivers, sorted (classes_drivers) */
    int nmembers;
} ScoresArgs;

enum {
    A_LINE = 1, A_STOCK = 2, A_DRIVER = 4, A_CSV = 8, A_JSON = 16, A_NEED_LINE = 32, A_NEED_DRIVER = 64,
    A_GROUP = 128, /* --dx --nx --effect --no-effect --policy --policy-hash --options --group --all */
    A_DATES = 256, /* --since --until */
    A_TO = 512,    /* export --to DEST */
    A_OUT = 1024,  /* plot --out FILE */
    A_CLASS = 2048, /* --class C */
    A_PDF = 4096,   /* report --pdf FILE */
    A_HTML = 8192   /* desk --html FILE */
};

/* --since / --until into their bounds (iso_date_bound): a date that does not exist, or a
 * range that is empty, is bad usage. */
static EdStatus parse_dates(ScoresArgs *a, const char *sub)
{
    char why[200];
    const char *args[] = {a->since_arg, a->until_arg};
    char *outs[] = {a->since, a->until};
    for (int i = 0; i < 2; i++)
        if (args[i] && iso_date_bound(args[i], i, outs[i], why, sizeof why) < 0) {
            fprintf(stderr, "ecodrive scores %s: --%s %s\n", sub, i ? "until" : "since", why);
            return ED_BAD_USAGE;
        }
    if (a->since[0] && a->until[0] && strcmp(a->since, a->until) >= 0) {
        fprintf(stderr, "ecodrive scores %s: --since %s is not before --until %s: no run can be in that range\n", sub,
                a->since_arg, a->until_arg);
        return ED_BAD_USAGE;
    }
    return ED_GO_ON;
}

/* --dx, --nx, --effect, --no-effect as given: applied by setup_option in load_target */
static int model_arg(ScoresArgs *a, const char *name, const char *arg)
{
    if (a->nmodel >= SCORES_MAX_MODEL_ARGS) {
        fprintf(stderr, "ecodrive scores: too many model options\n");
        return -1;
    }
    a->model_opt[a->nmodel] = name;
    a->model_arg[a->nmodel++] = arg;
    return 0;
}
static int opt_dx(void *ctx, const char *arg) { return model_arg(ctx, "dx", arg); }
static int opt_nx(void *ctx, const char *arg) { return model_arg(ctx, "nx", arg); }
static int opt_effect(void *ctx, const char *arg) { return model_arg(ctx, "effect", arg); }
static int opt_no_effect(void *ctx, const char *arg) { return model_arg(ctx, "no-effect", arg); }

#define ARG(name, field) {name, 1, offsetof(ScoresArgs, field), NULL}
#define FLAG(name, field) {name, 0, offsetof(ScoresArgs, field), NULL}
static const SetupOpt o_db[] = {ARG("db", db)}, o_line[] = {ARG("line", line)}, o_stock[] = {ARG("stock", stock)},
                      o_driver[] = {ARG("driver", driver)}, o_csv[] = {FLAG("csv", csv)},
                      o_json[] = {FLAG("json", json)}, o_dates[] = {ARG("since", since_arg), ARG("until", until_arg)},
                      o_to[] = {ARG("to", to)}, o_out[] = {ARG("out", out)}, o_class[] = {ARG("class", klass)},
                      o_pdf[] = {ARG("pdf", pdf)}, o_html[] = {ARG("html", html)};
static const SetupOpt o_group[] = {
    ARG("policy", policy), ARG("policy-hash", policy_hash), ARG("options", options), FLAG("group", group),
    FLAG("all", all),      {"dx", 1, 0, opt_dx},           {"nx", 1, 0, opt_nx},    {"effect", 1, 0, opt_effect},
    {"no-effect", 1, 0, opt_no_effect},
};
#undef ARG
#undef FLAG

/* Parse the options of subcommand `sub`; allowed is a mask of A_*. npos_want
 * positional arguments are required.  ED_GO_ON, ED_DONE (--help printed) or ED_BAD_USAGE. */
static EdStatus parse_args(int argc, char **argv, const char *sub, int allowed, int npos_want, const char *help,
                           ScoresArgs *a)
{
    memset(a, 0, sizeof *a);
    const SetupTable tabs[] = {
        {o_db, 1, a, 1},
        {o_line, 1, a, allowed & A_LINE},
        {o_stock, 1, a, allowed & A_STOCK},
        {o_driver, 1, a, allowed & A_DRIVER},
        {o_csv, 1, a, allowed & A_CSV},
        {o_json, 1, a, allowed & A_JSON},
        {o_group, SETUP_NOPTS(o_group), a, allowed & A_GROUP},
        {o_to, 1, a, allowed & A_TO},
        {o_out, 1, a, allowed & A_OUT},
        {o_dates, SETUP_NOPTS(o_dates), a, allowed & A_DATES},
        {o_class, 1, a, allowed & A_CLASS},
        {o_pdf, 1, a, allowed & A_PDF},
        {o_html, 1, a, allowed & A_HTML},
    };
    char cmd[64];
    snprintf(cmd, sizeof cmd, "scores %s", sub);
    EdStatus rc = setup_parse_tables(cmd, help, NULL, argc, argv, tabs, SETUP_NOPTS(tabs), a->pos, npos_want,
                                     npos_want, &a->npos);
    if (rc != ED_GO_ON)
        return rc;
    if (a->driver) { /* the stored form, so "Ana " finds Ana's runs */
        char why[128];
        if (text_name_normalize(a->driver, a->driver_buf, sizeof a->driver_buf, why, sizeof why) < 0) {
            fprintf(stderr, "ecodrive scores %s: --driver: %s\n", sub, why);
            return ED_BAD_USAGE;
        }
        a->driver = a->driver_buf;
    }
    if (a->klass) {
        char why[128];
        if (a->driver) {
            fprintf(stderr, "ecodrive scores %s: --class and --driver: choose one\n", sub);
            return ED_BAD_USAGE;
        }
        if (text_name_normalize(a->klass, a->class_buf, sizeof a->class_buf, why, sizeof why) < 0 || !a->class_buf[0]) {
            fprintf(stderr, "ecodrive scores %s: --class: %s\n", sub, a->class_buf[0] ? why : "an empty name");
            return ED_BAD_USAGE;
        }
        a->klass = a->class_buf;
    }
    return parse_dates(a, sub);
}

/* A subcommand's last store call came to r (0, or -1 with err): print why when it failed,
 * close the store; ED_DONE or ED_FAILED. */
static EdStatus scores_done(Store *st, int r, const EdError *err)
{
    if (r < 0)
        setup_print_error(err);
    store_close(st);
    return r == 0 ? ED_DONE : ED_FAILED;
}

/* A store call failed: print why, close the store; ED_FAILED. */
static EdStatus scores_failed(Store *st, const EdError *err)
{
    setup_print_error(err);
    store_close(st);
    return ED_FAILED;
}

/* A listing is done: free its runs, close the store; returns rc. */
static EdStatus records_done(Store *st, RunRecord *v, int n, EdStatus rc)
{
    record_free_all(v, n);
    store_close(st);
    return rc;
}

/* The current hashes of --line and --stock (default 592), and the group a leaderboard
 * ranks: the model options (the defaults, or --dx … / --options) and the policy (the one
 * `run` would use, --policy, or --policy-hash). */
typedef struct Target {
    char line_id[STORE_NAME_MAX], line_name[LINE_NAME], line_hash[17];
    char stock_id[STORE_NAME_MAX], stock_hash[17];
    unsigned long long hashes[4]; /* line, its legacy hash, stock, its legacy hash */
    char options[2048];
    char policy_hash[17], policy_from[520];
} Target;

static EdStatus load_target(const ScoresArgs *a, Target *t)
{
    RunSetup rs;
    setup_defaults(&rs);
    rs.line_arg = a->line;
    if (a->stock)
        rs.stock_arg = a->stock;
    for (int i = 0; i < a->nmodel; i++)
        if (setup_option(&rs, a->model_opt[i], a->model_arg[i]) < 0)
            return ED_BAD_USAGE;
    EdStatus rc = setup_load(&rs);
    if (rc != ED_GO_ON)
        return rc;
    EdError err;
    if (a->options) {
        ed_strlcpy(t->options, a->options, sizeof t->options);
    } else {
        /* the options a run with these arguments is recorded with: nx as the model makes it */
        Sim sim;
        if (sim_init(&sim, &rs.line, &rs.stock, &rs.opt, &err) < 0) {
            setup_print_error(&err);
            setup_free(&rs);
            return ED_FAILED;
        }
        EffectSet fx; /* as the run records them: effects that change nothing left out */
        sim_effects_without_neutral(&sim, &fx);
        char *o = record_options_json(rs.opt.dx_km, sim.m.nx, &fx);
        sim_free(&sim);
        if (!o) {
            fprintf(stderr, "ecodrive scores: out of memory\n");
            setup_free(&rs);
            return ED_FAILED;
        }
        ed_strlcpy(t->options, o, sizeof t->options);
        free(o);
    }
    if (a->policy_hash) {
        if (strlen(a->policy_hash) >= sizeof t->policy_hash || strspn(a->policy_hash, "0123456789abcdef") != strlen(a->policy_hash)) {
            fprintf(stderr, "ecodrive scores: --policy-hash %.40s: expected 16 hex digits (or \"\")\n",
                    a->policy_hash);
            setup_free(&rs);
            return ED_BAD_USAGE;
        }
        ed_strlcpy(t->policy_hash, a->policy_hash, sizeof t->policy_hash);
        ed_strlcpy(t->policy_from, "--policy-hash", sizeof t->policy_from);
    } else {
        ScorePolicy pol;
        if (score_policy_find(&pol, a->policy, &err) < 0) {
            setup_print_error(&err);
            setup_free(&rs);
            return ED_FAILED;
        }
        ed_strlcpy(t->policy_hash, pol.hash, sizeof t->policy_hash);
        ed_strlcpy(t->policy_from, pol.path[0] ? pol.path : "built-in defaults", sizeof t->policy_from);
    }
    ed_strlcpy(t->line_id, rs.line.id, sizeof t->line_id);
    ed_strlcpy(t->line_name, rs.line.name, sizeof t->line_name);
    text_hash_hex(rs.line.hash, t->line_hash);
    ed_strlcpy(t->stock_id, rs.stock.id, sizeof t->stock_id);
    text_hash_hex(rs.stock.hash, t->stock_hash);
    t->hashes[0] = rs.line.hash, t->hashes[1] = rs.line.legacy_hash;
    t->hashes[2] = rs.stock.hash, t->hashes[3] = rs.stock.legacy_hash;
    setup_free(&rs);
    return ED_GO_ON;
}

/* ---- formatting ---- */

/* Print s padded to w columns, counting UTF-8 code points, cut at w. */
static void put_col(FILE *fp, const char *s, int w) { ed_put_col(fp, s, w); }

/* Display width of the widest driver name (at least 6, at most 60 columns). */
static int driver_width(const RunRecord *v, int n)
{
    int w = 6;
    for (int i = 0; i < n; i++) {
        int c = ed_text_cols(v[i].driver);
        if (c > w)
            w = c;
    }
    return w > 60 ? 60 : w;
}

static void hms(double s, char *buf, size_t n)
{
    if (isnan(s)) {
        snprintf(buf, n, "—");
        return;
    }
    long t = (long)floor(fabs(s) + 0.5);
    snprintf(buf, n, "%s%ld:%02ld:%02ld", s < 0 ? "-" : "", t / 3600, (t / 60) % 60, t % 60);
}

static void fmt_num(char *buf, size_t n, const char *fmt, double v)
{
    if (isnan(v))
        snprintf(buf, n, "—");
    else
        snprintf(buf, n, fmt, v);
}

/* A CSV text field: quoted when needed; a leading = + - @ (a spreadsheet formula)
 * gets a ' in front, so an imported name cannot run as a formula. */
static void csv_text(FILE *fp, const char *s)
{
    int quote = strpbrk(s, ",\"\r\n") != NULL || *s == ' ';
    int formula = *s == '=' || *s == '+' || *s == '-' || *s == '@' || *s == '\t';
    if (quote || formula)
        fputc('"', fp);
    if (formula)
        fputc('\'', fp);
    for (const char *p = s; *p; p++) {
        if (*p == '"')
            fputc('"', fp);
        fputc(*p, fp);
    }
    if (quote || formula)
        fputc('"', fp);
}

static void csv_num(FILE *fp, double v)
{
    if (!isnan(v))
        fprintf(fp, "%.6g", v);
}

/* A --csv's provenance comments on stdout before its header (docs/formats.md, "Output
 * conventions": `#` starts a comment line): the line and stock when the command names them. */
static void csv_provenance(const ScoresArgs *a, const Target *t, const char *what)
{
    outfmt_provenance(stdout, a->line ? t->line_id : NULL, a->line ? t->stock_id : NULL, what);
}

/* The CSV's header (docs/formats.md), then more (a history's group columns, or "") and the
 * line's end: the score's parts as parts.h has them, the bonus (the part added), the
 * penalties' sum, then each penalty under its column's name. */
static void csv_header(FILE *fp, const char *more)
{
    fputs("driver,run,date,id,line_id,line_hash,stock_id,mode,status,time_s,fuel_l,fuel_l_per_km,co2_kg,cost,"
          "delay_s,on_time,ref_kind,ref_fuel_l,score,bonus,penalty",
          fp);
    for (int i = 0; i < PARTS_N; i++)
        if (parts_fields[i].sign < 0)
            fprintf(fp, ",%s", parts_fields[i].column);
    fprintf(fp, ",distance_km,policy_hash,options%s\n", more);
}

static void csv_run(FILE *fp, const RunRecord *r, int n)
{
    const ScoreParts *p = &r->parts;
    csv_text(fp, r->driver);
    fprintf(fp, ",%d,%s,%s,", n, r->date, r->id);
    csv_text(fp, r->line_id);
    fprintf(fp, ",%s,", r->line_hash);
    csv_text(fp, r->stock_id);
    fprintf(fp, ",%s,%s,", text_mode_name(r->mode), text_status_name(r->status));
    const double v1[] = {r->time_s, r->fuel_l, r->fuel_l_per_km, r->co2_kg, r->cost, r->delay_s};
    for (size_t i = 0; i < sizeof v1 / sizeof v1[0]; i++) {
        csv_num(fp, v1[i]);
        fputc(',', fp);
    }
    fprintf(fp, "%d,%s,", r->on_time, p->ref_kind);
    csv_num(fp, p->ref_fuel_l);
    fputc(',', fp);
    csv_num(fp, p->score);
    for (int i = 0; i < PARTS_N; i++) /* the bonus: csv_header's order */
        if (parts_fields[i].sign > 0) {
            fputc(',', fp);
            csv_num(fp, parts_value(p, i));
        }
    fputc(',', fp);
    csv_num(fp, record_penalties(p));
    for (int i = 0; i < PARTS_N; i++)
        if (parts_fields[i].sign < 0) {
            fputc(',', fp);
            csv_num(fp, parts_value(p, i));
        }
    fputc(',', fp);
    csv_num(fp, r->distance_km);
    fprintf(fp, ",%s,", p->policy_hash);
    csv_text(fp, r->options ? r->options : "");
    fputc('\n', fp);
}

/* A run the statistics count: finished and scored (an unfinished run is shown, marked). */
static int counted(const RunRecord *r)
{
    return r->status == RUN_FINISHED && !isnan(r->parts.score);
}

/* The trend as text: "+1.25 points per week over 5 runs in 21.0 days", or why there is none. */
static void trend_text(const ReportTrend *tr, char *buf, size_t n)
{
    if (tr->status == TREND_TOO_FEW)
        snprintf(buf, n, "— (%d finished run%s with a date: needs %d)", tr->runs, tr->runs == 1 ? "" : "s",
                 REPORT_TREND_MIN_RUNS);
    else if (tr->status == TREND_TOO_SHORT)
        snprintf(buf, n, "— (%d runs within %.1f h: needs a span of a day or more)", tr->runs, tr->span_days * 24);
    else
        snprintf(buf, n, "%+.2f points per week over %d runs in %.1f days (least squares)", tr->points_per_week,
                 tr->runs, tr->span_days);
}

/* The trend as JSON: {points_per_week, runs, span_days, status: ok | too_few_runs | too_short_span}. */
static cJSON *trend_json(const ReportTrend *tr)
{
    cJSON *o = cJSON_CreateObject();
    ed_json_num(o, "points_per_week", tr->points_per_week, 0);
    cJSON_AddNumberToObject(o, "runs", tr->runs);
    ed_json_num(o, "span_days", tr->span_days, 0);
    cJSON_AddStringToObject(o, "status", tr->status == TREND_OK        ? "ok"
                                         : tr->status == TREND_TOO_FEW ? "too_few_runs"
                                                                       : "too_short_span");
    return o;
}

/* " (since A, until B)" as given, "" without either. */
static void range_text(const ScoresArgs *a, char *buf, size_t n)
{
    if (!a->since_arg && !a->until_arg)
        snprintf(buf, n, "%s", "");
    else if (a->since_arg && a->until_arg)
        snprintf(buf, n, " (since %s, until %s)", a->since_arg, a->until_arg);
    else
        snprintf(buf, n, " (%s %s)", a->since_arg ? "since" : "until", a->since_arg ? a->since_arg : a->until_arg);
}

/* The date bounds of --since / --until (NULL when not given). */
static StoreDates dates_of(const ScoresArgs *a)
{
    StoreDates d = {a->since[0] ? a->since : NULL, a->until[0] ? a->until : NULL};
    return d;
}

/* A run as JSON (record_json.h's form); full: with timing points and events. */
static cJSON *json_run(const RunRecord *r, int full)
{
    cJSON *o = cJSON_CreateObject();
    if (o)
        record_json_add(o, r, full ? RECORD_JSON_FULL : 0);
    return o;
}

/* ---- subcommands ---- */

/* The start every sub-command shares: its options (npos positional arguments; --line and
 * --driver required with A_NEED_LINE, A_NEED_DRIVER in flags), then, when t is not NULL and
 * --line is given, the line and stock loaded, then the store open.
 * Returns ED_GO_ON when all is set, else what the command came to. */
static EdStatus subcommand_start(int argc, char **argv, const char *name, int flags, int npos, const char *help,
                            ScoresArgs *a, Target *t, Store **st)
{
    EdStatus rc = parse_args(argc, argv, name, flags, npos, help, a);
    if (rc != ED_GO_ON)
        return rc;
    if ((flags & A_NEED_DRIVER) && !a->driver && !a->klass) {
        fprintf(stderr, "ecodrive scores %s: --driver D%s is required\n", name, flags & A_CLASS ? " (or --class C)" : "");
        return ED_BAD_USAGE;
    }
    if ((flags & A_NEED_LINE) && !a->line) {
        fprintf(stderr, "ecodrive scores %s: --line L is required\n", name);
        return ED_BAD_USAGE;
    }
    /* the store's URI checked meanwhile (uri_check.h): its verdict before the store is opened */
    if (t && a->line && (rc = load_target(a, t)) != ED_GO_ON)
        return uri_check_ok() ? rc : ED_BAD_USAGE;
    if (!uri_check_ok())
        return ED_BAD_USAGE;
    if ((rc = scores_open(a->db, 1, st)) != ED_GO_ON)
        return rc;
    if (a->klass) { /* the class's drivers: none is a class that is not there */
        EdError err;
        if (classes_drivers(*st, a->klass, &a->members, &a->nmembers, &err) < 0) {
            setup_print_error(&err);
            store_close(*st);
            return ED_FAILED;
        }
        if (a->nmembers == 0) {
            fprintf(stderr, "ecodrive scores %s: no class '%s' in this store (scores class list; scores class add %s DRIVER…)\n",
                    name, a->klass, a->klass);
            store_close(*st);
            return ED_FAILED;
        }
    }
    if (t && a->line) { /* runs under the line's raw-byte hash: to its content hash (best effort) */
        long moved;
        EdError err;
        rekey_hashes(*st, t->hashes[0], t->hashes[1], t->hashes[2], t->hashes[3], &moved, &err);
        /* a store rescored as a whole judges by its policy (issue 27: after `rescore` the default
         * leaderboard was empty), unless the command names one */
        const char *env = getenv("ECODRIVE_POLICY");
        ScorePolicy sp;
        char src[400], when[32];
        if (!a->policy && !a->policy_hash && !(env && *env) && desk_policy_get(*st, &sp, src, sizeof src, when) == 1) {
            ed_strlcpy(t->policy_hash, sp.hash, sizeof t->policy_hash);
            snprintf(t->policy_from, sizeof t->policy_from, "the store's policy since `scores rescore --policy %.300s`, %.10s",
                     src, when);
        }
    }
    return ED_GO_ON;
}

static const char leaderboard_help[] =
    "usage: ecodrive scores leaderboard --line L [--stock S] [group] [--group] [--all] [--json | --csv] [--db FILE]\n"
    "\n"
    "The best finished run of every driver on line L as its files are now, with stock S\n"
    "(default 592): rank, driver, score, fuel, l/km, running time, delay at the\n"
    "terminus, date and run id.  Best = highest score, then least fuel.  Only runs\n"
    "judged the same way are ranked together: the same line content, stock content,\n"
    "model options and policy (the header says which).  The group is, by default, the\n"
    "default options and the policy `run` would use now; choose another with\n"
    "  --dx KM, --nx N, --effect NAME[=K:V,…], --no-effect NAME   options as given to run\n"
    "  --options TEXT      the options text exactly as --group prints it\n"
    "  --policy FILE       the policy in FILE (default $ECODRIVE_POLICY, else scores/policy.ini)\n"
    "  --policy-hash H     the policy by its hash, as --group prints it\n"
    "  --group             list the groups present on the line and stock with their counts\n"
    "  --all               list also the runs not ranked (unfinished, other options or policy)\n"
    "  --csv               one row per ranked driver: rank, driver, run, score, fuel_l,\n"
    "                      fuel_l_per_km, time_s, delay_s, date, the group's keys, not_ranked\n";

/* Options text into JSON (the canonical text parses; a v2 marker is an object too). */
static cJSON *options_json(const char *text)
{
    cJSON *o = text ? cJSON_Parse(text) : NULL;
    return o ? o : cJSON_CreateNull();
}

static void lb_header(const Target *t, const char *class_note, int n, int w)
{
    printf("Leaderboard — %s (%s, line hash %s), stock %s (hash %s)\n", t->line_name, t->line_id, t->line_hash,
           t->stock_id, t->stock_hash);
    printf("compared       finished runs on this line and stock content, made with options %s\n", t->options);
    printf("               and judged by policy %s (%s)\n", t->policy_hash[0] ? t->policy_hash : "\"\"",
           t->policy_from);
    if (class_note)
        printf("class          %s\n", class_note);
    if (n == 0) {
        printf("no finished runs recorded in this group\n");
        return;
    }
    printf("%4s  ", "rank");
    put_col(stdout, "driver", w);
    printf(" %7s %8s %7s %9s %8s  %-24s %s\n", "score", "fuel l", "l/km", "time", "delay", "date", "run");
}

/* 1 when r is ranked in t's group (finished, same options and policy). */
static int in_group(const RunRecord *r, const Target *t)
{
    return r->status == RUN_FINISHED && r->options && strcmp(r->options, t->options) == 0
           && strcmp(r->parts.policy_hash, t->policy_hash) == 0;
}

/* A listing's JSON object, opened with what it is of: line (with its name), stock, their
 * content hashes, and (group) the options and policy it judges by. */
static cJSON *target_json(const Target *t, int name, int group)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "line", t->line_id);
    if (name)
        cJSON_AddStringToObject(o, "line_name", t->line_name);
    cJSON_AddStringToObject(o, "line_hash", t->line_hash);
    cJSON_AddStringToObject(o, "stock", t->stock_id);
    cJSON_AddStringToObject(o, "stock_hash", t->stock_hash);
    if (group) {
        cJSON_AddItemToObject(o, "options", options_json(t->options));
        cJSON_AddStringToObject(o, "policy_hash", t->policy_hash);
    }
    return o;
}

static EdStatus lb_groups(Store *st, const ScoresArgs *a, const Target *t)
{
    EdError err;
    StoreGroupCount *g;
    int n;
    if (store_groups(st, t->line_hash, t->stock_hash, &g, &n, &err) < 0)
        return scores_failed(st, &err);
    if (a->json) {
        cJSON *o = target_json(t, 0, 0);
        cJSON *arr = cJSON_AddArrayToObject(o, "groups");
        for (int i = 0; i < n; i++) {
            cJSON *e = cJSON_CreateObject();
            cJSON_AddItemToObject(e, "options", options_json(g[i].options));
            cJSON_AddStringToObject(e, "options_text", g[i].options);
            cJSON_AddStringToObject(e, "policy_hash", g[i].policy_hash);
            cJSON_AddNumberToObject(e, "finished", (double)g[i].finished);
            cJSON_AddNumberToObject(e, "runs", (double)g[i].runs);
            cJSON_AddBoolToObject(e, "selected", !strcmp(g[i].options, t->options)
                                                     && !strcmp(g[i].policy_hash, t->policy_hash));
            cJSON_AddItemToArray(arr, e);
        }
        ed_json_print(o);
    } else {
        printf("Groups — %s (%s, line hash %s), stock %s (hash %s): %d\n", t->line_name, t->line_id, t->line_hash,
               t->stock_id, t->stock_hash, n);
        printf("  %8s %6s  %-16s  %s\n", "finished", "runs", "policy", "options");
        for (int i = 0; i < n; i++) {
            int sel = !strcmp(g[i].options, t->options) && !strcmp(g[i].policy_hash, t->policy_hash);
            printf("%s %8ld %6ld  %-16s  %s\n", sel ? "*" : " ", g[i].finished, g[i].runs,
                   g[i].policy_hash[0] ? g[i].policy_hash : "\"\"", g[i].options);
        }
        printf("* the group ranked by default (or as chosen); another: --options TEXT --policy-hash H\n");
    }
    store_groups_free(g, n);
    store_close(st);
    return ED_DONE;
}

/* The runs on a leaderboard's line and stock that it does not rank: how many, how many of them
 * unfinished, and (--all) the listing they are picked from (all, nall: owned). */
typedef struct NotRanked {
    RunRecord *all;
    int        nall, others, unfinished;
} NotRanked;

/* --class: keep of v[0..*n-1] the class's drivers alone, in rank order, ranked among
 * themselves (the others freed, *n the count kept). */
static void lb_keep_class(const ScoresArgs *a, RunRecord *v, int *n)
{
    int k = 0;
    for (int i = 0; i < *n; i++) {
        if (classes_has(a->members, a->nmembers, v[i].driver)) {
            RunRecord tmp = v[k];
            v[k++] = v[i];
            v[i] = tmp;
        }
    }
    for (int i = k; i < *n; i++)
        record_free(&v[i]);
    *n = k;
}

/* The runs not ranked in group g, counted on the index (issue 27: the whole line was read for
 * it, 1.1-1.9 s and 386 MB at 10^5 runs), or with --all listed and counted.  0, or -1 with err. */
static int lb_not_ranked(Store *st, const ScoresArgs *a, const Target *t, const StoreGroup *g, NotRanked *nr,
                         EdError *err)
{
    memset(nr, 0, sizeof *nr);
    if (a->all) {
        StoreFilter f = {NULL, t->line_hash, t->stock_hash, 0, 0, NULL};
        if (store_list_runs(st, &f, &nr->all, &nr->nall, err) < 0)
            return -1;
        for (int i = 0; i < nr->nall; i++)
            if (!in_group(&nr->all[i], t)) {
                nr->others++;
                nr->unfinished += nr->all[i].status != RUN_FINISHED;
            }
        return 0;
    }
    long o = 0, u = 0;
    if (check_count_not_ranked(st, g, &o, &u, err) < 0)
        return -1;
    nr->others = (int)o;
    nr->unfinished = (int)u;
    return 0;
}

/* --csv: one row per ranked run, the group's keys and the not-ranked count on each. */
static void lb_csv(const ScoresArgs *a, const Target *t, const RunRecord *v, int n, int others)
{
    csv_provenance(a, t, "the leaderboard, best first (scores leaderboard --csv)");
    fputs("rank,driver,run,score,fuel_l,fuel_l_per_km,time_s,delay_s,date,line_id,line_hash,stock_id,stock_hash,"
          "policy_hash,options,not_ranked\n", stdout);
    for (int i = 0; i < n; i++) {
        const RunRecord *r = &v[i];
        printf("%d,", i + 1);
        csv_text(stdout, r->driver);
        printf(",%s,", r->id);
        const double nums[] = {r->parts.score, r->fuel_l, r->fuel_l_per_km, r->time_s, r->delay_s};
        for (size_t k = 0; k < sizeof nums / sizeof nums[0]; k++) {
            csv_num(stdout, nums[k]);
            fputc(',', stdout);
        }
        printf("%s,", r->date);
        csv_text(stdout, t->line_id);
        printf(",%s,", t->line_hash);
        csv_text(stdout, t->stock_id);
        printf(",%s,%s,", t->stock_hash, t->policy_hash);
        csv_text(stdout, t->options);
        printf(",%d\n", others);
    }
}

/* --json: the target, the class, the entries, the not-ranked count and (--all) those runs. */
static void lb_json(const ScoresArgs *a, const Target *t, const RunRecord *v, int n, const NotRanked *nr)
{
    cJSON *o = target_json(t, 0, 1);
    if (a->klass) {
        cJSON_AddStringToObject(o, "class", a->klass);
        cJSON_AddNumberToObject(o, "class_drivers", a->nmembers);
    }
    cJSON *arr = cJSON_AddArrayToObject(o, "entries");
    for (int i = 0; i < n; i++) {
        cJSON *r = cJSON_CreateObject();
        cJSON_AddNumberToObject(r, "rank", i + 1);
        cJSON_AddStringToObject(r, "driver", v[i].driver);
        cJSON_AddStringToObject(r, "run", v[i].id);
        ed_json_num(r, "score", v[i].parts.score, 0);
        ed_json_num(r, "fuel_l", v[i].fuel_l, 0);
        ed_json_num(r, "time_s", v[i].time_s, 0);
        cJSON_AddStringToObject(r, "date", v[i].date);
        cJSON_AddItemToArray(arr, r);
    }
    cJSON_AddNumberToObject(o, "not_ranked", nr->others);
    if (a->all) {
        cJSON *oa = cJSON_AddArrayToObject(o, "not_ranked_runs");
        for (int i = 0; i < nr->nall; i++)
            if (!in_group(&nr->all[i], t)) {
                cJSON *r = json_run(&nr->all[i], 0);
                cJSON_AddItemToObject(r, "options", options_json(nr->all[i].options));
                cJSON_AddItemToArray(oa, r);
            }
    }
    ed_json_print(o);
}

/* The text's note on the runs not ranked, and with --all their table. */
static void lb_text_not_ranked(const ScoresArgs *a, const Target *t, const NotRanked *nr)
{
    int others = nr->others;
    if (others)
        printf("not ranked     %d run%s on this line and stock: %d unfinished, %d with other options or policy%s\n",
               others, others == 1 ? "" : "s", nr->unfinished, others - nr->unfinished,
               a->all ? "" : " (--all lists them, --group the groups)");
    if (!a->all || !others)
        return;
    int wa = driver_width(nr->all, nr->nall);
    printf("  ");
    put_col(stdout, "driver", wa);
    printf(" %7s %-13s %7s %8s  %-16s %-8s  %s\n", "score", "status", "km", "fuel l", "policy", "run", "options");
    for (int i = 0; i < nr->nall; i++) {
        const RunRecord *r = &nr->all[i];
        if (in_group(r, t))
            continue;
        char sc[24];
        fmt_num(sc, sizeof sc, "%.1f", r->parts.score);
        printf("  ");
        put_col(stdout, r->driver, wa);
        printf(" %7s %-13s %7.1f %8.1f  %-16s %.8s  %s\n", sc, text_status_name(r->status), r->distance_km, r->fuel_l,
               r->parts.policy_hash[0] ? r->parts.policy_hash : "\"\"", r->id, r->options ? r->options : "(unknown)");
    }
}

/* The text: the header (with the class's note), the ranked rows, the not-ranked note. */
static void lb_text(const ScoresArgs *a, const Target *t, const RunRecord *v, int n, const NotRanked *nr)
{
    int w = driver_width(v, n);
    char note[STORE_DRIVER_MAX + 64];
    snprintf(note, sizeof note, "%s: %d of its %d driver%s ranked here", a->klass ? a->klass : "", n, a->nmembers,
             a->nmembers == 1 ? "" : "s");
    lb_header(t, a->klass ? note : NULL, n, w);
    for (int i = 0; i < n; i++) {
        const RunRecord *r = &v[i];
        char tm[24], dl[24], sc[24];
        hms(r->time_s, tm, sizeof tm);
        hms(r->delay_s, dl, sizeof dl);
        fmt_num(sc, sizeof sc, "%.1f", r->parts.score);
        printf("%4d  ", i + 1);
        put_col(stdout, r->driver, w);
        printf(" %7s %8.1f %7.3f %9s %8s  %-24s %.8s\n", sc, r->fuel_l, r->fuel_l_per_km, tm, dl, r->date, r->id);
    }
    lb_text_not_ranked(a, t, nr);
}

/* leaderboard: (--group: the groups) the group's ranked runs, the class's alone with --class,
 * the runs not ranked, then CSV, JSON or text. */
static EdStatus sub_leaderboard(ScoresArgs *a, Target *t, Store *st)
{
    if (a->group)
        return lb_groups(st, a, t);
    EdError err;
    RunRecord *v;
    int n;
    StoreGroup g = {t->line_hash, t->stock_hash, t->options, t->policy_hash};
    if (store_leaderboard(st, &g, &v, &n, &err) < 0)
        return scores_failed(st, &err);
    if (a->klass)
        lb_keep_class(a, v, &n);
    NotRanked nr;
    if (lb_not_ranked(st, a, t, &g, &nr, &err) < 0) {
        record_free_all(v, n);
        return scores_failed(st, &err);
    }
    EdStatus rc = ED_DONE;
    if (a->csv && (a->json || a->all)) {
        fprintf(stderr, "ecodrive scores leaderboard: --csv: not with --json or --all\n");
        rc = ED_BAD_USAGE;
    } else if (a->csv) {
        lb_csv(a, t, v, n, nr.others);
    } else if (a->json) {
        lb_json(a, t, v, n, &nr);
    } else {
        lb_text(a, t, v, n, &nr);
    }
    record_free_all(nr.all, nr.nall);
    return records_done(st, v, n, rc);
}

static const char history_help[] =
    "usage: ecodrive scores history --driver D [--line L [--stock S]] [--since DATE] [--until DATE]\n"
    "                               [--json | --csv] [--db FILE]\n"
    "\n"
    "Every run of driver D in the order driven (on line L as it is now when given, from\n"
    "--since up to --until: ISO-8601 dates or date-times, a date is its whole day):\n"
    "date, line, mode, status, running time, fuel, score, bonus and penalty; then the\n"
    "trend over dates: the least-squares slope of the score against the runs' dates, in\n"
    "points per week (+ = better), over the finished runs, with their number and span\n"
    "(none with fewer than 3 runs or a span under a day); an unfinished run is shown,\n"
    "marked *, and not counted.  Runs fall into groups as the leaderboard ranks them\n"
    "(line content, stock content, model options, policy; column `group`): best, mean\n"
    "and trend are taken within one group, never across (a run under a private policy,\n"
    "at --dx 0.5 or of a part is another group); the trend line is of the group with\n"
    "the most finished runs (with --line: the leaderboard's group), then every group.\n"
    "--csv: the export's columns per run, then group, group_best_points,\n"
    "group_mean_points and group_trend_points_per_week.\n";

/* --csv: the export's columns per run, then the run's group and that group's best, mean and trend. */
static void history_csv(const ScoresArgs *a, const Target *t, const RunRecord *v, int n, const DeskHistory *h)
{
    csv_provenance(a, t, "a driver's runs (scores history --csv)");
    csv_header(stdout, ",group,group_best_points,group_mean_points,group_trend_points_per_week");
    for (int i = 0; i < n; i++) {
        char line[8192];
        FILE *mf = fmemopen(line, sizeof line, "w");
        if (!mf)
            break;
        csv_run(mf, &v[i], i + 1);
        fclose(mf);
        line[sizeof line - 1] = '\0';
        size_t len = strlen(line);
        if (len && line[len - 1] == '\n')
            line[--len] = '\0';
        const DeskGroup *gg = &h->g[h->of[i]];
        printf("%s,%s,", line, gg->label);
        csv_num(stdout, gg->best);
        fputc(',', stdout);
        csv_num(stdout, gg->mean);
        fputc(',', stdout);
        csv_num(stdout, gg->trend.status == TREND_OK ? gg->trend.points_per_week : NAN);
        fputc('\n', stdout);
    }
}

/* One group of a history as JSON: its label, keys, counts, best, mean and trend. */
static cJSON *history_group_json(const DeskGroup *g)
{
    cJSON *e = cJSON_CreateObject();
    cJSON_AddStringToObject(e, "group", g->label);
    cJSON_AddStringToObject(e, "line", g->line_id);
    cJSON_AddStringToObject(e, "line_hash", g->line_hash);
    cJSON_AddStringToObject(e, "stock", g->stock_id);
    cJSON_AddStringToObject(e, "stock_hash", g->stock_hash);
    cJSON_AddItemToObject(e, "options", options_json(g->options));
    cJSON_AddStringToObject(e, "policy_hash", g->policy_hash);
    cJSON_AddNumberToObject(e, "runs", g->runs);
    cJSON_AddNumberToObject(e, "finished", g->finished);
    ed_json_num(e, "best", g->best, 0);
    ed_json_num(e, "mean", g->mean, 0);
    cJSON_AddItemToObject(e, "trend", trend_json(&g->trend));
    return e;
}

/* --json: the driver, the runs with their group, the trend and its group, the groups. */
static void history_json(const ScoresArgs *a, const RunRecord *v, int n, const DeskHistory *h)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "driver", a->driver);
    cJSON *arr = cJSON_AddArrayToObject(o, "runs");
    for (int i = 0; i < n; i++) {
        cJSON *r = json_run(&v[i], 0);
        cJSON_AddStringToObject(r, "group", h->g[h->of[i]].label);
        cJSON_AddItemToArray(arr, r);
    }
    cJSON_AddItemToObject(o, "trend", trend_json(&h->trend));
    h->main >= 0 ? (void)cJSON_AddStringToObject(o, "trend_group", h->g[h->main].label)
                 : (void)cJSON_AddNullToObject(o, "trend_group");
    cJSON *ga = cJSON_AddArrayToObject(o, "groups");
    for (int k = 0; k < h->ng; k++)
        cJSON_AddItemToArray(ga, history_group_json(&h->g[k]));
    ed_json_print(o);
}

/* The text's title and run rows (an unfinished run marked *, then the note counting them). */
static void history_text_runs(const ScoresArgs *a, const RunRecord *v, int n, const DeskHistory *h)
{
    int unfinished = 0;
    char rg[128];
    range_text(a, rg, sizeof rg);
    printf("History of %s — %d run%s%s\n", a->driver, n, n == 1 ? "" : "s", rg);
    if (n) {
        printf("%3s  %-24s ", "#", "date");
        put_col(stdout, "line", 16);
        printf(" %-5s %-12s %-13s %9s %8s %7s  %6s %7s  %s\n", "group", "mode", "status", "time", "fuel l", "score",
               "bonus", "penalty", "run");
    }
    for (int i = 0; i < n; i++) {
        const RunRecord *r = &v[i];
        char tm[24], sc[24], bo[24];
        hms(r->time_s, tm, sizeof tm);
        fmt_num(sc, sizeof sc, "%.1f", r->parts.score);
        fmt_num(bo, sizeof bo, "%.1f", r->parts.fuel_bonus);
        printf("%3d  %-24s ", i + 1, r->date);
        put_col(stdout, r->line_id, 16);
        printf(" %-5s %-12s %-13s %9s %8.1f %7s%s %6s %7.1f  %.8s\n", h->g[h->of[i]].label, text_mode_name(r->mode),
               text_status_name(r->status), tm, r->fuel_l, sc, counted(r) ? " " : "*", bo,
               record_penalties(&r->parts), r->id);
        unfinished += !counted(r);
    }
    if (unfinished)
        printf("* not finished: not counted in the trend (%d run%s)\n", unfinished, unfinished == 1 ? "" : "s");
}

/* The text's trend line (of which group, when there are several), then every group with its
 * best, mean and trend. */
static void history_text_groups(const DeskHistory *h)
{
    char tt[160];
    trend_text(&h->trend, tt, sizeof tt);
    if (h->ng > 1 && h->main >= 0)
        printf("trend          %s, group %s\n", tt, h->g[h->main].label);
    else
        printf("trend          %s\n", tt);
    if (h->ng <= 1)
        return;
    printf("groups         best, mean and trend within each (runs compared as the leaderboard compares them):\n");
    for (int k = 0; k < h->ng; k++) {
        const DeskGroup *g = &h->g[k];
        char b1[24], b2[24];
        fmt_num(b1, sizeof b1, "%.1f", g->best);
        fmt_num(b2, sizeof b2, "%.1f", g->mean);
        trend_text(&g->trend, tt, sizeof tt);
        printf("  %-4s %s (%.8s), stock %s, policy %.8s, options %s\n", g->label, g->line_id, g->line_hash,
               g->stock_id, g->policy_hash[0] ? g->policy_hash : "\"\"", g->options ? g->options : "(unknown)");
        printf("       runs %d (finished %d)  best %s  mean %s  trend %s\n", g->runs, g->finished, b1, b2, tt);
    }
}

/* history: the driver's runs (filtered by line and dates), in groups with best, mean and trend
 * within each (desk_history), then CSV, JSON or text. */
static EdStatus sub_history(ScoresArgs *a, Target *t, Store *st)
{
    StoreFilter f = {a->driver, a->line ? t->line_hash : NULL, a->line ? t->stock_hash : NULL, 0, 0, NULL};
    StoreDates dd = dates_of(a);
    EdError err;
    RunRecord *v;
    int n;
    if (store_list_runs_dated(st, &f, &dd, &v, &n, &err) < 0)
        return scores_failed(st, &err);
    StoreGroup lb = {t->line_hash, t->stock_hash, t->options, t->policy_hash};
    DeskHistory h;
    if (desk_history(v, n, a->line ? &lb : NULL, &h) < 0) {
        fprintf(stderr, "ecodrive scores history: out of memory\n");
        return records_done(st, v, n, ED_FAILED);
    }
    EdStatus rc = ED_DONE;
    if (a->csv && a->json) {
        fprintf(stderr, "ecodrive scores history: --csv and --json: choose one\n");
        rc = ED_BAD_USAGE;
    } else if (a->csv) {
        history_csv(a, t, v, n, &h);
    } else if (a->json) {
        history_json(a, v, n, &h);
    } else {
        history_text_runs(a, v, n, &h);
        history_text_groups(&h);
    }
    desk_history_free(&h);
    return records_done(st, v, n, rc);
}

static const char report_help[] =
    "usage: ecodrive scores report --line L [--stock S] [--driver D] [--since DATE] [--until DATE]\n"
    "                              [--csv | --json] [--db FILE]\n"
    "\n"
    "The trainer's table for line L as it is now: for every driver, every run in the\n"
    "order driven with its fuel, reference, bonus and each penalty, and under it the run\n"
    "section by section between timing points: the delay at each timing point, the stop\n"
    "error at each stop, the time and the fuel of the section (from the stored trace; —\n"
    "without one) against the reference plan's fuel in that section (the optimizer's plan\n"
    "on the default grid, as the score's `plan` reference), and the advices given in it.\n"
    "Per driver: runs, best and mean score over the finished runs (an unfinished run is\n"
    "listed, marked *, and not counted), the trend over dates (least squares, points per\n"
    "week; needs 3 finished runs over a day or more), the bonus and penalty totals.\n"
    "  --driver D          only D's runs\n"
    "  --since DATE        runs from DATE on (ISO 8601: 2026-03-01, 2026-03-01T08:30, …Z, …+01:00)\n"
    "  --until DATE        runs up to DATE (a date: its whole day)\n"
    "  --json              one object: line, stock and group, the plan per section, the\n"
    "                      drivers with their runs and sections, the statistics\n"
    "  --csv               one row per run with every part (text starting with = + - @ is\n"
    "                      prefixed with ' so a spreadsheet does not read it as a formula)\n"
    "  --pdf FILE          (with --driver D; or --out FILE.pdf) a printable report to hand\n"
    "                      over: the text report's tables, then D's plot (scores plot)\n";

/* history --class C: every driver of the class in turn (as --driver D each), text, or --json:
 * {"class": C, "histories": [the history object of each driver]}. */
static EdStatus sub_history_class(ScoresArgs *a, Target *t, Store *st)
{
    if (!a->klass)
        return sub_history(a, t, st);
    if (a->csv) {
        fprintf(stderr, "ecodrive scores history: --class with --csv: one driver at a time (--driver D), or "
                        "`scores report --line L --class C --csv`\n");
        store_close(st);
        return ED_BAD_USAGE;
    }
    if (a->json) {
        cJSON *c = cJSON_CreateString(a->klass);
        char *cs = cJSON_PrintUnformatted(c);
        cJSON_Delete(c);
        printf("{\"class\":%s,\"histories\":[\n", cs ? cs : "null");
        free(cs);
    }
    EdStatus rc = ED_DONE;
    for (int i = 0; i < a->nmembers; i++) {
        if (i && (rc = scores_open(a->db, 1, &st)) != ED_GO_ON)
            break;
        if (!a->json)
            printf("%sclass %s, driver %d of %d\n", i ? "\n" : "", a->klass, i + 1, a->nmembers);
        else if (i)
            fputs(",", stdout);
        ed_strlcpy(a->driver_buf, a->members[i], sizeof a->driver_buf);
        a->driver = a->driver_buf;
        EdStatus r = sub_history(a, t, st);
        if (r != ED_DONE)
            rc = r;
    }
    if (a->json)
        puts("]}");
    return rc;
}

/* Line and stock of --line / --stock loaded (the report's sections and plan need them). */
static EdStatus load_line_stock(const ScoresArgs *a, RunSetup *rs)
{
    setup_defaults(rs);
    rs->line_arg = a->line;
    if (a->stock)
        rs->stock_arg = a->stock;
    return setup_load(rs);
}

/* The plan's fuel in the section ending at stations.csv row idx, NAN when none. */
static double plan_fuel(const ReportPlan *p, const RunSetup *rs, int idx)
{
    return report_plan_fuel(p, &rs->line, idx);
}

/* A delay in seconds as "+1:05" / "-0:33" (min:s), "—" when NAN. */
static void delay_text(double s, char *buf, size_t n)
{
    if (isnan(s)) {
        snprintf(buf, n, "—");
        return;
    }
    long t = (long)floor(fabs(s) + 0.5);
    snprintf(buf, n, "%c%ld:%02ld", s < 0 ? '-' : '+', t / 60, t % 60);
}

/* Print text right-aligned in w display columns. */
static void put_rcol(FILE *fp, const char *s, int w)
{
    for (int c = ed_text_cols(s); c < w; c++)
        fputc(' ', fp);
    fputs(s, fp);
}

/* fmt_num's "%.Pf" / "%+.Pf" (and a suffix), "—" for NAN */
static void fix_text(char *buf, double v, int prec, int plus, const char *suffix)
{
    if (isnan(v)) {
        strcpy(buf, "—");
        return;
    }
    int k = num_fixed(buf, v, prec, plus);
    strcpy(buf + k, suffix);
}

/* two digits, %02ld */
static char *put2(char *p, long v)
{
    if (v >= 100)
        return p + sprintf(p, "%02ld", v);
    *p++ = (char)('0' + v / 10);
    *p++ = (char)('0' + v % 10);
    return p;
}

static char *put_long(char *p, long v)
{
    char t[24];
    int k = 0;
    do
        t[k++] = (char)('0' + v % 10);
    while (v /= 10);
    while (k)
        *p++ = t[--k];
    return p;
}

/* delay_text's "+M:SS" (hours 0: the sign always, the minutes unbounded) and hms's "H:MM:SS"
 * (hours 1: "-" only below 0) without printf; either of them beyond a plain rounded clock */
static void clock_fast(double s, char *buf, int hours)
{
    if (isnan(s) || fabs(s) > 1e15) {
        if (hours)
            hms(s, buf, 24);
        else
            delay_text(s, buf, 24);
        return;
    }
    long t = (long)floor(fabs(s) + 0.5);
    char *p = buf;
    if (!hours || s < 0)
        *p++ = s < 0 ? '-' : '+';
    p = put_long(p, hours ? t / 3600 : t / 60);
    *p++ = ':';
    if (hours) {
        p = put2(p, (t / 60) % 60);
        *p++ = ':';
    }
    p = put2(p, t % 60);
    *p = '\0';
}

/* A run's sections as a table under its row. */
static void report_sections_text(FILE *fp, const RunSection *sec, int ns, const ReportPlan *plan, const RunSetup *rs)
{
    int w = 8;
    for (int k = 0; k < ns; k++)
        if (ed_text_cols(sec[k].station) > w)
            w = ed_text_cols(sec[k].station) > 40 ? 40 : ed_text_cols(sec[k].station);
    Ln l;
    l.fp = fp;
    l.n = 0;
    ln_str(&l, "        ");
    ln_col(&l, "to", w);
    /* " %7s %7s %7s %9s %7s %7s %8s %5s %5s %5s\n" */
    ln_str(&l, "      km   delay  stop m      time  fuel l  plan l  vs plan  over brake  late\n");
    for (int k = 0; k < ns; k++) {
        const RunSection *x = &sec[k];
        char dl[24], se[48], tm[24], fu[48], pl[48], pc[48];
        double pf = plan_fuel(plan, rs, x->idx);
        clock_fast(x->delay_s, dl, 0);
        fix_text(se, x->stop_error_m, 1, 1, ""); /* "%+.1f" */
        /* a section not reached is not compared with the plan's whole section, as `show` has it
         * (issue 27): what the run drove in it before it ended is said beside it */
        double ts = x->reached ? x->time_s : NAN, fl = x->reached ? x->fuel_l : NAN;
        char nr[96] = "  (not reached)", dt[24];
        if (!x->reached && isfinite(x->time_s)) {
            hms(x->time_s, dt, sizeof dt);
            snprintf(nr, sizeof nr, "  (not reached: %s", dt);
            if (isfinite(x->fuel_l))
                snprintf(nr + strlen(nr), sizeof nr - strlen(nr), ", %.2f l", x->fuel_l);
            snprintf(nr + strlen(nr), sizeof nr - strlen(nr), " driven in it)");
        }
        clock_fast(ts, tm, 1);
        fix_text(fu, fl, 2, 0, "");                                             /* "%.2f" */
        fix_text(pl, pf, 2, 0, "");                                             /* "%.2f" */
        fix_text(pc, pf > 0 ? (fl - pf) / pf * 100.0 : NAN, 1, 1, " %");      /* "%+.1f %%" */
        ln_str(&l, "        ");
        ln_col(&l, x->station, w);
        ln_str(&l, " "); /* " %7.1f " */
        ln_fixed(&l, x->km_to, 1, 7);
        ln_str(&l, " ");
        ln_rcol(&l, dl, 7);
        ln_str(&l, " ");
        ln_rcol(&l, x->stop ? se : "", 7);
        ln_str(&l, " ");
        ln_rcol(&l, tm, 9);
        ln_str(&l, " ");
        ln_rcol(&l, fu, 7);
        ln_str(&l, " ");
        ln_rcol(&l, pl, 7);
        ln_str(&l, " ");
        ln_rcol(&l, pc, 8);
        ln_str(&l, " "); /* " %5d %5d %5d%s\n" */
        ln_int(&l, x->overspeed, 5);
        ln_str(&l, " ");
        ln_int(&l, x->decel, 5);
        ln_str(&l, " ");
        ln_int(&l, x->late, 5);
        if (!x->reached)
            ln_str(&l, nr);
        ln_str(&l, "\n");
    }
    ln_flush(&l);
}

/* A run's sections as JSON. */
static cJSON *report_sections_json(const RunSection *sec, int ns, const ReportPlan *plan, const RunSetup *rs)
{
    cJSON *arr = cJSON_CreateArray();
    for (int k = 0; k < ns; k++) {
        const RunSection *x = &sec[k];
        double pf = plan_fuel(plan, rs, x->idx);
        cJSON *o = cJSON_CreateObject();
        cJSON_AddNumberToObject(o, "idx", x->idx);
        cJSON_AddStringToObject(o, "station", x->station);
        ed_json_num(o, "km_from", x->km_from, 0);
        ed_json_num(o, "km_to", x->km_to, 0);
        cJSON_AddBoolToObject(o, "stop", x->stop);
        cJSON_AddBoolToObject(o, "reached", x->reached);
        ed_json_num(o, "delay_s", x->delay_s, 0);
        ed_json_num(o, "stop_error_m", x->stop_error_m, 0);
        double ts = x->reached ? x->time_s : NAN, fl = x->reached ? x->fuel_l : NAN; /* as the text */
        ed_json_num(o, "time_s", ts, 0);
        ed_json_num(o, "fuel_l", fl, 0);
        if (!x->reached) {
            ed_json_num(o, "driven_time_s", x->time_s, 0);
            ed_json_num(o, "driven_fuel_l", x->fuel_l, 0);
        }
        ed_json_num(o, "plan_fuel_l", pf, 0);
        ed_json_num(o, "fuel_vs_plan_pct", pf > 0 ? (fl - pf) / pf * 100.0 : NAN, 0);
        cJSON_AddNumberToObject(o, "overspeed", x->overspeed);
        cJSON_AddNumberToObject(o, "harsh_braking", x->decel);
        cJSON_AddNumberToObject(o, "late", x->late);
        cJSON_AddItemToArray(arr, o);
    }
    return arr;
}

/* Statistics of a set of runs (a driver's, or the report's), kept as the runs stream by. */
static cJSON *stats_json(const DeskStats *s)
{
    cJSON *o = cJSON_CreateObject();
    ReportTrend tr;
    desk_stats_trend(s, &tr);
    cJSON_AddNumberToObject(o, "runs", s->runs);
    cJSON_AddNumberToObject(o, "finished", s->finished);
    ed_json_num(o, "best", s->best, 0);
    ed_json_num(o, "mean", s->finished ? s->sum / s->finished : NAN, 0);
    ed_json_num(o, "bonus", s->bonus, 0);
    ed_json_num(o, "penalty", s->penalty, 0);
    cJSON_AddItemToObject(o, "trend", trend_json(&tr));
    cJSON_AddNumberToObject(o, "other_groups", s->others);
    return o;
}

static void stats_text(FILE *fp, const DeskStats *s)
{
    char b1[24], b2[24], tt[160];
    ReportTrend tr;
    desk_stats_trend(s, &tr);
    fmt_num(b1, sizeof b1, "%.1f", s->best);
    fmt_num(b2, sizeof b2, "%.1f", s->finished ? s->sum / s->finished : NAN);
    trend_text(&tr, tt, sizeof tt);
    fprintf(fp, "  runs %d (finished %d)  best %s  mean %s  bonus %.1f  penalty %.1f\n", s->runs, s->finished, b1, b2,
           s->bonus, s->penalty);
    fprintf(fp, "  trend %s\n", tt);
    if (s->others)
        fprintf(fp, "  ~ %d run%s of other groups (options or policy): shown, not counted\n", s->others,
               s->others == 1 ? "" : "s");
}

/* Print o unformatted without its closing brace (the rest of the object follows). */
static void json_open_to(FILE *fp, cJSON *o)
{
    char *t = ed_json_text(o);
    cJSON_Delete(o);
    if (!t)
        return;
    size_t n = strlen(t);
    if (n && t[n - 1] == '}')
        t[--n] = 0;
    fputs(t, fp);
    free(t);
}

static void json_open(cJSON *o)
{
    json_open_to(stdout, o);
}

static void json_put_to(FILE *fp, cJSON *o)
{
    char *t = ed_json_text(o);
    cJSON_Delete(o);
    if (t)
        fputs(t, fp);
    free(t);
}

static void json_put(cJSON *o)
{
    json_put_to(stdout, o);
}

/* The run row of the text report (numbered k within its driver). */
static void report_run_text(FILE *fp, const RunRecord *r, int k, int in_group)
{
    const ScoreParts *p = &r->parts;
    char sc[48], rf[48];
    fix_text(sc, p->score, 1, 0, "");
    fix_text(rf, p->ref_fuel_l, 1, 0, "");
    /* "  %3d %-24s %-13s %8.1f %8s %-12s %7s%s %6.1f %6.1f | %5.1f %5.1f %5.1f %5.1f %5.1f %5.1f
     *  %5.1f %5.1f %5.1f  %.8s\n" */
    Ln l;
    l.fp = fp;
    l.n = 0;
    ln_str(&l, "  ");
    ln_int(&l, k, 3);
    ln_str(&l, " ");
    ln_left(&l, r->date, 24);
    ln_str(&l, " ");
    ln_left(&l, text_status_name(r->status), 13);
    ln_str(&l, " ");
    ln_fixed(&l, r->fuel_l, 1, 8);
    ln_str(&l, " ");
    ln_right(&l, rf, 8);
    ln_str(&l, " ");
    ln_left(&l, p->ref_kind, 12);
    ln_str(&l, " ");
    ln_right(&l, sc, 7);
    ln_str(&l, !in_group ? "~ " : counted(r) ? "  " : "* ");
    ln_fixed(&l, isnan(p->fuel_bonus) ? 0 : p->fuel_bonus, 1, 6);
    ln_str(&l, " ");
    ln_fixed(&l, record_penalties(p), 1, 6);
    ln_str(&l, " |");
    const double pen[] = {p->fuel_penalty, p->late_penalty, p->early_penalty, p->overspeed_penalty,
                          p->braking_penalty, p->stop_penalty, p->missed_penalty, p->unreached_penalty,
                          isnan(p->unfinished_penalty) ? 0 : p->unfinished_penalty};
    for (int i = 0; i < 9; i++) {
        ln_str(&l, " ");
        ln_fixed(&l, pen[i], 1, 5);
    }
    ln_str(&l, "  ");
    size_t idn = strlen(r->id);
    ln_bytes(&l, r->id, idn < 8 ? idn : 8);
    ln_str(&l, "\n");
    ln_flush(&l);
}

static void report_runs_header(FILE *fp)
{
    fprintf(fp, "  %3s %-24s %-13s %8s %8s %-12s %7s  %6s %6s | %5s %5s %5s %5s %5s %5s %5s %5s %5s  %s\n", "#", "date",
           "status", "fuel l", "ref l", "ref", "score", "bonus", "pen", "fuel", "late", "early", "over", "brake",
           "stop", "miss", "unrch", "unfin", "run");
}

static EdStatus report_csv(const ScoresArgs *a, const Target *t, Store *st, const StoreFilter *f, const StoreDates *d)
{
    EdError err;
    RunRecord *v;
    int n;
    if (store_list_runs_dated(st, f, d, &v, &n, &err) < 0)
        return scores_failed(st, &err);
    csv_provenance(a, t, "every run of the report, by driver (scores report --csv)");
    csv_header(stdout, "");
    for (int i = 0, k = 0; i < n; i++) {
        k = i > 0 && strcmp(v[i].driver, v[i - 1].driver) == 0 ? k + 1 : 1;
        csv_run(stdout, &v[i], k);
    }
    return records_done(st, v, n, ED_DONE);
}

/* The report's output, per driver and run (report_walk.h: called in a worker thread, writing
 * to its buffer; reads only the plan and the setup). */
typedef struct ReportOut {
    int               json;
    const ReportPlan *plan;
    const RunSetup   *rs;
} ReportOut;

static void report_driver_start(void *ctx, FILE *fp, const char *driver, int d)
{
    const ReportOut *ro = ctx;
    if (ro->json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "driver", driver);
        if (d)
            fputc(',', fp);
        json_open_to(fp, o);
        fputs(",\"runs\":[", fp);
    } else {
        fprintf(fp, "\n%s\n", driver);
        report_runs_header(fp);
    }
}

static void report_run(void *ctx, FILE *fp, const RunRecord *r, int k, int in_group, const RunSection *sec, int ns)
{
    const ReportOut *ro = ctx;
    if (ro->json) {
        cJSON *o = json_run(r, 0);
        cJSON_AddBoolToObject(o, "in_group", in_group);
        cJSON_AddItemToObject(o, "sections", report_sections_json(sec, ns, ro->plan, ro->rs));
        if (k > 1)
            fputc(',', fp);
        json_put_to(fp, o);
    } else {
        report_run_text(fp, r, k, in_group);
        report_sections_text(fp, sec, ns, ro->plan, ro->rs);
    }
}

static void report_driver_end(void *ctx, FILE *fp, const DeskStats *drv)
{
    const ReportOut *ro = ctx;
    if (ro->json) {
        fputs("],\"statistics\":", fp);
        json_put_to(fp, stats_json(drv));
        fputs("}", fp);
    } else {
        stats_text(fp, drv);
    }
}

/* The reference plan by station (report_plan_by_station) as a thread's job. */
typedef struct PlanJob {
    const RunSetup *rs;
    ReportPlan      plan;
    EdError         err;
    int             rc;
} PlanJob;

static void *plan_job(void *arg)
{
    PlanJob *j = arg;
    j->rc = report_plan_by_station(&j->rs->line, &j->rs->stock, &j->rs->opt, &j->plan, &j->err);
    return NULL;
}

/* A report under way: the line and stock as they are now, the walk over the runs, and the
 * reference plan (kept only when there are runs; plan.ok 0 otherwise). */
typedef struct ReportRun {
    RunSetup    rs;
    ReportWalk *w;
    int         n;
    ReportPlan  plan;
} ReportRun;

/* --out FILE: only a .pdf, taken as --pdf FILE.  0, or -1 (said). */
static int report_out_arg(ScoresArgs *a)
{
    if (!a->out || a->pdf)
        return 0;
    const char *dot = strrchr(a->out, '.');
    if (!dot || strcasecmp(dot, ".pdf") != 0) {
        fprintf(stderr, "ecodrive scores report: --out %s: only a .pdf (the printable report)\n", a->out);
        return -1;
    }
    a->pdf = a->out;
    return 0;
}

/* Load the line and stock, open the walk over the runs of f and dd while the reference plan
 * (the optimizer, ~35 ms on demo) is made in a thread of its own (issue 27).  ED_GO_ON with
 * *rr (report_close frees it), else the status with what failed said and the store closed. */
static EdStatus report_open(const ScoresArgs *a, Store *st, const StoreFilter *f, const StoreDates *dd, ReportRun *rr)
{
    memset(rr, 0, sizeof *rr);
    EdStatus rc = load_line_stock(a, &rr->rs);
    if (rc != ED_GO_ON) {
        store_close(st);
        return rc;
    }
    PlanJob pj;
    memset(&pj, 0, sizeof pj);
    pj.rs = &rr->rs;
    pthread_t pth;
    int threaded = pthread_create(&pth, NULL, plan_job, &pj) == 0;
    EdError err;
    int wo = report_walk_open(st, f, dd, 0, &rr->w, &err);
    if (threaded)
        pthread_join(pth, NULL);
    else if (wo == 0 && report_walk_count(rr->w) > 0)
        plan_job(&pj);
    if (wo < 0) {
        report_plan_free(&pj.plan);
        setup_free(&rr->rs);
        return scores_failed(st, &err);
    }
    rr->n = report_walk_count(rr->w);
    if (rr->n > 0 && pj.rc < 0) {
        setup_print_error(&pj.err);
        report_walk_close(rr->w);
        report_plan_free(&pj.plan);
        setup_free(&rr->rs);
        store_close(st);
        return ED_FAILED;
    }
    if (rr->n > 0)
        rr->plan = pj.plan;
    else
        report_plan_free(&pj.plan);
    return ED_GO_ON;
}

/* Free what report_open made (the store stays open). */
static void report_close(ReportRun *rr)
{
    report_plan_free(&rr->plan);
    setup_free(&rr->rs);
    report_walk_close(rr->w);
}

/* --json: the object opened with the target, the filters, the plan per section and the stamp,
 * up to its "drivers" array (the walk writes the drivers into it). */
static void report_head_json(const ScoresArgs *a, const Target *t, const ReportRun *rr)
{
    const ReportPlan *plan = &rr->plan;
    const Line *line = &rr->rs.line;
    cJSON *o = target_json(t, 1, 1);
    cJSON *fl = cJSON_AddObjectToObject(o, "filters");
    a->driver ? (void)cJSON_AddStringToObject(fl, "driver", a->driver) : (void)cJSON_AddNullToObject(fl, "driver");
    a->since[0] ? (void)cJSON_AddStringToObject(fl, "since", a->since) : (void)cJSON_AddNullToObject(fl, "since");
    a->until[0] ? (void)cJSON_AddStringToObject(fl, "until", a->until) : (void)cJSON_AddNullToObject(fl, "until");
    a->klass ? (void)cJSON_AddStringToObject(fl, "class", a->klass) : (void)cJSON_AddNullToObject(fl, "class");
    if (plan->ok) {
        cJSON *pj = cJSON_AddObjectToObject(o, "plan");
        ed_json_num(pj, "fuel_l", plan->total_l, 0);
        cJSON_AddBoolToObject(pj, "keeps_timetable", plan->keeps);
        cJSON *ps = cJSON_AddArrayToObject(pj, "sections");
        for (int i = 1; i < line->nstations; i++) {
            cJSON *e = cJSON_CreateObject();
            cJSON_AddNumberToObject(e, "idx", i);
            cJSON_AddStringToObject(e, "station", line->stations[i].name);
            ed_json_num(e, "km_to", line->stations[i].km, 0);
            ed_json_num(e, "fuel_l", plan->fuel_l[i], 0);
            ed_json_num(e, "time_s", plan->time_s[i], 0);
            cJSON_AddItemToArray(ps, e);
        }
    } else {
        cJSON_AddNullToObject(o, "plan");
    }
    ed_json_stamp(o);
    json_open(o);
    fputs(",\"drivers\":[", stdout);
}

/* The text's title (line, stock, runs, dates, class) and the plan's line per section. */
static void report_head_text(const ScoresArgs *a, const Target *t, const ReportRun *rr)
{
    const ReportPlan *plan = &rr->plan;
    const Line *line = &rr->rs.line;
    int n = rr->n;
    char rg[128];
    range_text(a, rg, sizeof rg);
    printf("Report — %s (%s, line hash %s), stock %s: %d run%s%s%s%s\n", t->line_name, t->line_id, t->line_hash,
           t->stock_id, n, n == 1 ? "" : "s", rg, a->klass ? ", class " : "", a->klass ? a->klass : "");
    if (!plan->ok)
        return;
    printf("plan           %.2f l on the default grid (the score's `plan` reference)%s%s; per section:", plan->total_l,
           plan->keeps ? "" : ", not a reference: it ", plan->keeps ? "" : plan->why);
    for (int i = 1; i < line->nstations; i++)
        printf("%s %s %.2f l", i > 1 ? "," : "", line->stations[i].name, plan->fuel_l[i]);
    printf("\n");
}

/* The class's trend: the mean of the drivers' own trends (a regression over whoever drove on
 * which day says nothing of anybody's progress), over ntrend drivers of ndrivers. */
typedef struct ReportClassTrend {
    double ppw;
    int    ntrend, ndrivers;
} ReportClassTrend;

/* --json: the statistics over all drivers with the class trend, closing the object. */
static void report_totals_json(const DeskStats *all, const ReportClassTrend *ct)
{
    fputs("],\"statistics\":", stdout);
    cJSON *so = stats_json(all);
    cJSON_AddNumberToObject(so, "drivers", ct->ndrivers);
    cJSON_DeleteItemFromObject(so, "trend");
    cJSON *tr = cJSON_AddObjectToObject(so, "trend");
    ed_json_num(tr, "points_per_week", ct->ppw, 0);
    cJSON_AddNumberToObject(tr, "drivers", ct->ntrend);
    cJSON_AddStringToObject(tr, "kind", "mean_of_driver_trends");
    cJSON_AddStringToObject(tr, "status", ct->ntrend ? "ok" : "no_driver_trend");
    json_put(so);
    fputs("}\n", stdout);
}

/* The text's totals over all drivers (or the class's), when there are several drivers (or a
 * class): runs, best, mean, bonus and penalty, the class trend, the runs of other groups. */
static void report_totals_text(const ScoresArgs *a, const DeskStats *all, const ReportClassTrend *ct)
{
    int ndrivers = ct->ndrivers, ntrend = ct->ntrend;
    if (!(ndrivers > 1 || (a->klass && ndrivers)))
        return;
    if (a->klass)
        printf("\nClass %s (%d of its %d driver%s drove here)\n", a->klass, ndrivers, a->nmembers,
               a->nmembers == 1 ? "" : "s");
    else
        printf("\nAll drivers (%d)\n", ndrivers);
    char b1[24], b2[24];
    fmt_num(b1, sizeof b1, "%.1f", all->best);
    fmt_num(b2, sizeof b2, "%.1f", all->finished ? all->sum / all->finished : NAN);
    printf("  runs %d (finished %d)  best %s  mean %s  bonus %.1f  penalty %.1f\n", all->runs, all->finished, b1, b2,
           all->bonus, all->penalty);
    if (ntrend)
        printf("  class trend %+.2f points per week: the mean of %d driver%s' own trends (of %d drivers)\n", ct->ppw,
               ntrend, ntrend == 1 ? "" : "s", ndrivers);
    else
        printf("  class trend — (no driver has a trend: 3 finished runs over a day or more each)\n");
    if (all->others)
        printf("  ~ %d run%s of other groups (options or policy): shown, not counted\n", all->others,
               all->others == 1 ? "" : "s");
}

/* The walk: every driver's runs and sections printed as they come (report_walk_run with the
 * ReportOut writers), then the totals over all drivers.  ED_DONE or ED_FAILED (said). */
static EdStatus report_body(const ScoresArgs *a, const Target *t, ReportRun *rr)
{
    ReportOut ro = {a->json, &rr->plan, &rr->rs};
    ReportFormat fmt = {&ro, report_driver_start, report_run, report_driver_end};
    StoreGroup g = {t->line_hash, t->stock_hash, t->options, t->policy_hash};
    ReportTotals tot;
    EdError err;
    int wr = report_walk_run(rr->w, &rr->rs.stock, &g, &fmt, stdout, &tot, &err);
    EdStatus rc = ED_DONE;
    if (wr == -1) {
        setup_print_error(&err);
        rc = ED_FAILED;
    } else if (wr == -2) {
        fprintf(stderr, "ecodrive scores report: out of memory\n");
        rc = ED_FAILED;
    }
    ReportClassTrend ct = {0, 0, tot.drivers};
    ct.ppw = desk_class_trend(tot.trends, tot.ntrends, &ct.ntrend);
    free(tot.trends);
    if (rc == ED_DONE && a->json)
        report_totals_json(&tot.all, &ct);
    else if (rc == ED_DONE)
        report_totals_text(a, &tot.all, &ct);
    desk_stats_free(&tot.all);
    return rc;
}

/* The report streams: the ids of the runs (filtered in SQL), then one full run at a time
 * (its timing points, events and trace) cut into sections, printed and freed; per driver
 * only the finished runs' dates and scores are kept, for the trend.  report: (--pdf, --out:
 * report_pdf; --csv: report_csv) open, the head, the walk and the totals, close. */
static EdStatus report_pdf(ScoresArgs *a, Target *t, Store *st);

static EdStatus sub_report(ScoresArgs *a, Target *t, Store *st)
{
    if (report_out_arg(a) < 0) {
        store_close(st);
        return ED_BAD_USAGE;
    }
    if (a->pdf)
        return report_pdf(a, t, st);
    if (a->csv && a->json) {
        fprintf(stderr, "ecodrive scores report: --csv and --json: choose one\n");
        store_close(st);
        return ED_BAD_USAGE;
    }
    StoreFilter f = {a->driver, t->line_hash, t->stock_hash, 1, 0, a->klass};
    StoreDates dd = dates_of(a);
    if (a->csv)
        return report_csv(a, t, st, &f, &dd);
    ReportRun rr;
    EdStatus rc = report_open(a, st, &f, &dd, &rr);
    if (rc != ED_GO_ON)
        return rc;
    if (a->json)
        report_head_json(a, t, &rr);
    else
        report_head_text(a, t, &rr);
    rc = report_body(a, t, &rr);
    report_close(&rr);
    store_close(st);
    return rc;
}

/* report --driver D --pdf FILE: the text report (sub_report, its stdout caught in a temporary
 * file) as the document's pages, then D's plot on the line (scores_plot_driver_build). */
static EdStatus report_pdf(ScoresArgs *a, Target *t, Store *st)
{
    const char *path = a->pdf;
    if (!a->driver || a->csv || a->json || a->klass) {
        fprintf(stderr, "ecodrive scores report: --pdf: one driver's report (--driver D), not with --csv, --json or --class\n");
        store_close(st);
        return ED_BAD_USAGE;
    }
    EdError err;
    Plot *chart = NULL;
    if (scores_plot_driver_build(st, a->driver, t->line_hash, t->stock_hash, &chart, &err) < 0) {
        setup_print_error(&err);
        store_close(st);
        return ED_FAILED;
    }
    FILE *tmp = tmpfile();
    int saved = -1;
    fflush(stdout);
    if (!tmp || (saved = dup(1)) < 0 || dup2(fileno(tmp), 1) < 0) {
        fprintf(stderr, "ecodrive scores report: --pdf: no temporary file: %s\n", strerror(errno));
        if (tmp)
            fclose(tmp);
        if (saved >= 0)
            close(saved);
        plot_free(chart);
        store_close(st);
        return ED_FAILED;
    }
    a->pdf = a->out = NULL;
    EdStatus rc = sub_report(a, t, st); /* closes the store */
    fflush(stdout);
    dup2(saved, 1);
    close(saved);
    char **lines = NULL, *buf = NULL;
    size_t cap = 0;
    int n = 0, nal = 0;
    rewind(tmp);
    ssize_t got;
    while (rc == ED_DONE && (got = getline(&buf, &cap, tmp)) >= 0) {
        if (got && buf[got - 1] == '\n')
            buf[got - 1] = '\0';
        if (n == nal) {
            nal = nal ? 2 * nal : 256;
            char **g = realloc(lines, (size_t)nal * sizeof *g);
            if (!g)
                break;
            lines = g;
        }
        if (!(lines[n] = strdup(buf)))
            break;
        n++;
    }
    free(buf);
    fclose(tmp);
    if (rc == ED_DONE) {
        char title[STORE_DRIVER_MAX + 200];
        snprintf(title, sizeof title, "ecodrive — %s on %s (%s), stock %s", a->driver, t->line_name, t->line_id,
                 t->stock_id);
        const Plot *charts[] = {chart};
        int pages = 0;
        if (plot_write_document(path, title, (const char *const *)lines, n, charts, 1, &pages, &err) < 0) {
            setup_print_error(&err);
            rc = ED_FAILED;
        } else {
            printf("wrote %s (%d pages: the report of %s on %s, %d lines, and the plot)\n", path, pages, a->driver,
                   t->line_id, n);
        }
    }
    for (int i = 0; i < n; i++)
        free(lines[i]);
    free(lines);
    plot_free(chart);
    return rc;
}

static const char diff_help[] =
    "usage: ecodrive scores diff RUN1 RUN2 [--json] [--db FILE]\n"
    "\n"
    "Two runs on the same line content side by side, section by section between timing\n"
    "points: the time and the fuel of the section (from the stored traces), the delay at\n"
    "its timing point, the advices given in it (overspeed, harsh braking, late), each with\n"
    "RUN2 − RUN1; then the totals and the scores.  Runs on different line content are\n"
    "refused (exit 2); runs judged under different options, policies or stock are\n"
    "compared and said to be.  RUN is a run id or a unique prefix of at least 6 digits.\n";

/* The stock a run was recorded with, when its directory (by id) still has that content:
 * the fuel per section needs its fuel table.  1 loaded, 0 not (why says so). */
static int run_stock(const RunRecord *r, Stock *s, char *why, size_t n)
{
    char dir[ED_ERR_FILE], h[17];
    EdError err;
    if (stock_load(s, setup_resolve(r->stock_id, "stock", dir, sizeof dir), &err) < 0) {
        snprintf(why, n, "stock %s cannot be loaded", r->stock_id);
        return 0;
    }
    if (run_content_changed(NULL, s, NULL, r->stock_hash[0] ? r->stock_hash : "-", h) != RUN_CONTENT_SAME) {
        snprintf(why, n, "stock %s has changed since run %.8s (hash %s, then %s)", r->stock_id, r->id, h,
                 r->stock_hash);
        return 0;
    }
    return 1;
}

static void diff_num(char *buf, size_t n, const char *fmt, double a, double b)
{
    fmt_num(buf, n, fmt, isnan(a) || isnan(b) ? NAN : b - a);
}

/* A diff's notes: what judged the two runs or made them, when not the same, and why a run has
 * no fuel per section. */
#define DIFF_NOTES_MAX 4
typedef char DiffNote[700];

static int same_options(const RunRecord r[2])
{
    return r[0].options && r[1].options && !strcmp(r[0].options, r[1].options);
}

/* The notes on what judged the two runs and the stock that made them, when not the same: how
 * many (at most 3) in notes. */
static int diff_judged_notes(const RunRecord r[2], DiffNote *notes)
{
    int nnotes = 0;
    if (!same_options(r))
        snprintf(notes[nnotes++], sizeof notes[0], "judged under different options: %.300s against %.300s",
                 r[0].options ? r[0].options : "(unknown)", r[1].options ? r[1].options : "(unknown)");
    if (strcmp(r[0].parts.policy_hash, r[1].parts.policy_hash) != 0)
        snprintf(notes[nnotes++], sizeof notes[0], "judged under different policies: %s against %s",
                 r[0].parts.policy_hash[0] ? r[0].parts.policy_hash : "\"\"",
                 r[1].parts.policy_hash[0] ? r[1].parts.policy_hash : "\"\"");
    if (strcmp(r[0].stock_hash, r[1].stock_hash) != 0)
        snprintf(notes[nnotes++], sizeof notes[0], "made with different stock: %s (hash %s) against %s (hash %s)",
                 r[0].stock_id, r[0].stock_hash, r[1].stock_id, r[1].stock_hash);
    return nnotes;
}

/* Each run's sections (report_run_sections) into sec[i] (ns[i] of them, -1 out of memory), with
 * the fuel per section when the run's stock is here, else a note why (notes, *nnotes). */
static void diff_sections(const RunRecord r[2], DiffNote *notes, int *nnotes, RunSection *sec[2], int ns[2])
{
    Stock stk[2];
    int have[2];
    for (int i = 0; i < 2; i++) {
        char why[300];
        have[i] = run_stock(&r[i], &stk[i], why, sizeof why);
        if (!have[i] && *nnotes < DIFF_NOTES_MAX)
            snprintf(notes[(*nnotes)++], sizeof notes[0], "no fuel per section for run %.8s: %s", r[i].id, why);
    }
    for (int i = 0; i < 2; i++)
        ns[i] = report_run_sections(&r[i], have[i] ? &stk[i] : NULL, &sec[i], NULL);
}

/* scores diff --json (docs/formats.md): the runs, what judged them, each section's figures of
 * both runs and their difference, the whole runs' differences. */
static void diff_json(const RunRecord r[2], const DiffNote *notes, int nnotes, RunSection *const sec[2], int ns)
{
    cJSON *o = cJSON_CreateObject();
    cJSON *runs = cJSON_AddArrayToObject(o, "runs");
    for (int i = 0; i < 2; i++) {
        cJSON *j = json_run(&r[i], 0);
        cJSON_AddItemToObject(j, "options", options_json(r[i].options));
        cJSON_AddItemToArray(runs, j);
    }
    cJSON_AddStringToObject(o, "line", r[0].line_id);
    cJSON_AddStringToObject(o, "line_hash", r[0].line_hash);
    cJSON_AddBoolToObject(o, "same_options", same_options(r));
    cJSON_AddBoolToObject(o, "same_policy", !strcmp(r[0].parts.policy_hash, r[1].parts.policy_hash));
    cJSON_AddBoolToObject(o, "same_stock", !strcmp(r[0].stock_hash, r[1].stock_hash));
    cJSON *na = cJSON_AddArrayToObject(o, "notes");
    for (int i = 0; i < nnotes; i++)
        cJSON_AddItemToArray(na, cJSON_CreateString(notes[i]));
    cJSON *sa = cJSON_AddArrayToObject(o, "sections");
    for (int k = 0; k < ns; k++) {
        const RunSection *x = &sec[0][k], *y = &sec[1][k];
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "idx", x->idx);
        cJSON_AddStringToObject(e, "station", x->station);
        ed_json_num(e, "km_to", x->km_to, 0);
        const double va[][2] = {{x->time_s, y->time_s}, {x->fuel_l, y->fuel_l}, {x->delay_s, y->delay_s},
                                {x->stop_error_m, y->stop_error_m}};
        const char *names[] = {"time_s", "fuel_l", "delay_s", "stop_error_m"};
        for (int q = 0; q < 4; q++) {
            cJSON *arr = cJSON_AddArrayToObject(e, names[q]);
            cJSON_AddItemToArray(arr, ed_json_num_item(va[q][0], 0));
            cJSON_AddItemToArray(arr, ed_json_num_item(va[q][1], 0));
            char dk[32];
            snprintf(dk, sizeof dk, "%s_diff", names[q]);
            ed_json_num(e, dk, isnan(va[q][0]) || isnan(va[q][1]) ? NAN : va[q][1] - va[q][0], 0);
        }
        const int ia[][2] = {{x->overspeed, y->overspeed}, {x->decel, y->decel}, {x->late, y->late}};
        const char *inames[] = {"overspeed", "harsh_braking", "late"};
        for (int q = 0; q < 3; q++) {
            cJSON *arr = cJSON_AddArrayToObject(e, inames[q]);
            cJSON_AddItemToArray(arr, cJSON_CreateNumber(ia[q][0]));
            cJSON_AddItemToArray(arr, cJSON_CreateNumber(ia[q][1]));
        }
        cJSON_AddItemToArray(sa, e);
    }
    ed_json_num(o, "score_diff", r[1].parts.score - r[0].parts.score, 0);
    ed_json_num(o, "fuel_l_diff", r[1].fuel_l - r[0].fuel_l, 0);
    ed_json_num(o, "time_s_diff", r[1].time_s - r[0].time_s, 0);
    ed_json_print(o);
}

/* The text diff's columns after the station's: heads and widths. */
#define DIFF_COLS 14
static const char *const diff_heads[DIFF_COLS] = {"time 1", "time 2", "Δ s", "|", "fuel 1", "fuel 2", "Δ l",
                                                  "|",      "dly 1",  "dly 2", "|", "over 1/2", "brake 1/2",
                                                  "late 1/2"};
static const int diff_widths[DIFF_COLS] = {9, 9, 8, 1, 7, 7, 7, 1, 6, 6, 1, 9, 9, 9};

/* One section of the text diff: run 1's section x against run 2's y, the station w columns. */
static void diff_text_section(const RunSection *x, const RunSection *y, int w)
{
    char t1[24], t2[24], dt[24], f1[24], f2[24], df[24], d1[24], d2[24], c1[24], c2[24], c3[24];
    hms(x->time_s, t1, sizeof t1);
    hms(y->time_s, t2, sizeof t2);
    diff_num(dt, sizeof dt, "%+.0f", x->time_s, y->time_s);
    fmt_num(f1, sizeof f1, "%.2f", x->fuel_l);
    fmt_num(f2, sizeof f2, "%.2f", y->fuel_l);
    diff_num(df, sizeof df, "%+.2f", x->fuel_l, y->fuel_l);
    delay_text(x->delay_s, d1, sizeof d1);
    delay_text(y->delay_s, d2, sizeof d2);
    snprintf(c1, sizeof c1, "%d/%d", x->overspeed, y->overspeed);
    snprintf(c2, sizeof c2, "%d/%d", x->decel, y->decel);
    snprintf(c3, sizeof c3, "%d/%d", x->late, y->late);
    printf("  ");
    put_col(stdout, x->station, w);
    const char *cells[DIFF_COLS] = {t1, t2, dt, "|", f1, f2, df, "|", d1, d2, "|", c1, c2, c3};
    for (int q = 0; q < DIFF_COLS; q++) {
        putchar(' ');
        put_rcol(stdout, cells[q], diff_widths[q]);
    }
    putchar('\n');
}

/* scores diff as text: the runs, the notes, a row per section and the whole runs. */
static void diff_text(const RunRecord r[2], const DiffNote *notes, int nnotes, RunSection *const sec[2], int ns)
{
    printf("Diff — %s (line hash %s): run 1 %.8s (%s, %s), run 2 %.8s (%s, %s)\n", r[0].line_id, r[0].line_hash,
           r[0].id, r[0].driver, r[0].date, r[1].id, r[1].driver, r[1].date);
    for (int i = 0; i < nnotes; i++)
        printf("note           %s\n", notes[i]);
    int w = 8;
    for (int k = 0; k < ns; k++)
        if (ed_text_cols(sec[0][k].station) > w)
            w = ed_text_cols(sec[0][k].station) > 40 ? 40 : ed_text_cols(sec[0][k].station);
    printf("  ");
    put_col(stdout, "to", w);
    for (int q = 0; q < DIFF_COLS; q++) {
        putchar(' ');
        put_rcol(stdout, diff_heads[q], diff_widths[q]);
    }
    putchar('\n');
    for (int k = 0; k < ns; k++)
        diff_text_section(&sec[0][k], &sec[1][k], w);
    char t1[24], t2[24], sc1[24], sc2[24], dsc[24];
    hms(r[0].time_s, t1, sizeof t1);
    hms(r[1].time_s, t2, sizeof t2);
    fmt_num(sc1, sizeof sc1, "%.1f", r[0].parts.score);
    fmt_num(sc2, sizeof sc2, "%.1f", r[1].parts.score);
    diff_num(dsc, sizeof dsc, "%+.1f", r[0].parts.score, r[1].parts.score);
    printf("  ");
    put_col(stdout, "whole run", w);
    printf(" %9s %9s %+8.0f | %7.2f %7.2f %+7.2f |\n", t1, t2, r[1].time_s - r[0].time_s, r[0].fuel_l,
           r[1].fuel_l, r[1].fuel_l - r[0].fuel_l);
    printf("score          %s against %s (%s); status %s against %s\n", sc1, sc2, dsc,
           text_status_name(r[0].status), text_status_name(r[1].status));
}

static EdStatus sub_diff(ScoresArgs *a, Target *t, Store *st)
{
    (void)t;
    EdStatus rc = ED_GO_ON;
    EdError err;
    RunRecord r[2];
    memset(r, 0, sizeof r);
    for (int i = 0; i < 2; i++)
        if (store_get_run(st, a->pos[i], &r[i], &err) <= 0) {
            setup_print_error(&err);
            record_free(&r[0]);
            store_close(st);
            return ED_FAILED;
        }
    store_close(st);
    if (strcmp(r[0].line_hash, r[1].line_hash) != 0) {
        fprintf(stderr,
                "ecodrive scores diff: runs %.8s and %.8s are on different line content (%s hash %s, %s hash %s): "
                "their sections are not the same track; nothing compared\n",
                r[0].id, r[1].id, r[0].line_id, r[0].line_hash, r[1].line_id, r[1].line_hash);
        record_free(&r[0]);
        record_free(&r[1]);
        return ED_BAD_USAGE;
    }
    DiffNote notes[DIFF_NOTES_MAX];
    int nnotes = diff_judged_notes(r, notes); /* what judged them, when not the same */
    RunSection *sec[2];
    int ns[2];
    diff_sections(r, notes, &nnotes, sec, ns);
    rc = ED_DONE;
    if (ns[0] < 0 || ns[1] < 0 || ns[0] != ns[1]) {
        fprintf(stderr, "ecodrive scores diff: %s\n", ns[0] < 0 || ns[1] < 0 ? "out of memory"
                                                      : "the runs have different timing points");
        rc = ED_FAILED;
    } else if (a->json)
        diff_json(r, notes, nnotes, sec, ns[0]);
    else
        diff_text(r, notes, nnotes, sec, ns[0]);
    for (int i = 0; i < 2; i++)
        if (ns[i] >= 0)
            free(sec[i]);
    record_free(&r[0]);
    record_free(&r[1]);
    return rc;
}

/* `scores show`: every section against the plan, and the biggest loss in words. */
static void show_sections(Store *st, const RunRecord *r)
{
    RunDebrief d;
    if (scores_run_debrief(st, r, &d) < 0) {
        printf("sections       — (%s)\n", d.why);
        scores_run_debrief_free(&d);
        return;
    }
    const Line *l = &d.rs.line;
    const ReportRunDebrief *v = &d.vs;
    int part = v->from > 0 || v->to < l->nstations - 1;
    if (part) /* the part's own plan and sections only (issue 26, finding 8) */
        printf("sections       against the reference plan of the part %s - %s (the optimizer's, default grid, default "
               "options): %.1f l%s\n",
               l->stations[v->from].name, l->stations[v->to].name, v->plan_fuel_l,
               v->keeps ? "" : ", which does not keep the timetable");
    else
        printf("sections       against the reference plan (the optimizer's, default grid, default options): %.1f l%s\n",
               v->plan_fuel_l, v->keeps ? "" : ", which does not keep the timetable");
    int w = 8;
    for (int k = v->from; k < v->nsec && k < v->to; k++) {
        int c = ed_text_cols(l->stations[k].name) + 3 + ed_text_cols(l->stations[k + 1].name);
        w = c > w ? (c > 56 ? 56 : c) : w;
    }
    printf("  ");
    put_col(stdout, "from - to", w);
    printf(" %8s %8s %6s %7s %7s %7s  %s\n", "time", "plan", "diff", "fuel l", "plan l", "diff", "what differs");
    double fuel2[64], sum2 = 0; /* rounded as one (report_round_parts): they add up to the total row */
    int nf = v->nsec < 64 ? v->nsec : 64;
    for (int k = 0; k < nf; k++)
        fuel2[k] = v->sec[k].covered && k >= v->from && k < v->to ? v->sec[k].fuel_l : NAN;
    report_round_parts(fuel2, nf, 2, fuel2);
    for (int k = 0; k < nf; k++)
        sum2 += isfinite(fuel2[k]) ? fuel2[k] : 0;
    for (int k = v->from; k < v->nsec && k < v->to; k++) {
        const DebriefSection *x = &v->sec[k];
        char nm[2 * LINE_NAME + 8], tm[24], pt[24], dt[24], fu[24], pf[24], df[24], why[128];
        snprintf(nm, sizeof nm, "%s - %s", l->stations[x->from].name, l->stations[x->to].name);
        hms(x->time_s, tm, sizeof tm);
        hms(x->plan_time_s, pt, sizeof pt);
        fmt_num(dt, sizeof dt, "%+.0f s", x->time_s - x->plan_time_s);
        fmt_num(fu, sizeof fu, "%.2f", k < nf ? fuel2[k] : x->fuel_l);
        fmt_num(pf, sizeof pf, "%.2f", x->plan_fuel_l);
        fmt_num(df, sizeof df, "%+.2f", x->fuel_l - x->plan_fuel_l);
        debrief_why(x, 0, why, sizeof why);
        printf("  ");
        put_col(stdout, nm, w);
        printf(" %8s %8s %6s %7s %7s %7s  %s\n", x->covered ? tm : "—", pt, x->covered ? dt : "—",
               x->covered ? fu : "—", pf, x->covered ? df : "—", x->covered ? why : "(not reached)");
    }
    printf("  ");
    put_col(stdout, "sections together", w);
    printf(" %8s %8s %6s %7.2f\n", "", "", "", sum2);
    char loss[400];
    debrief_loss_text(l, v->worst >= 0 ? &v->sec[v->worst] : NULL, loss, sizeof loss);
    printf("biggest loss   %s\n", loss);
    scores_run_debrief_free(&d);
}

static const char show_help[] =
    "usage: ecodrive scores show RUN [--json] [--db FILE]\n"
    "\n"
    "One run in full: who, where, when, how; the figures; the score and every part of\n"
    "it with the fuel reference; the delay at every timing point; every advice event\n"
    "with km and time; every section between timing points against the reference plan\n"
    "(time and fuel, where coasting and braking started against the plan's) and the\n"
    "biggest loss in words.  RUN is the run id or a unique prefix of at least 6 digits.\n";

/* show's text: the run's identity, its drive (time, fuel, delay, advices), its reference and
 * options. */
static void show_run_text(const RunRecord *r)
{
    const ScoreParts *p = &r->parts;
    char tm[24], dl[48], buf[24];
    hms(r->time_s, tm, sizeof tm);
    printf("run            %s\n", r->id);
    printf("driver         %s\n", r->driver);
    printf("line           %s (hash %s)\n", r->line_id, r->line_hash);
    printf("stock          %s (hash %s)\n", r->stock_id, r->stock_hash[0] ? r->stock_hash : "—");
    printf("date           %s\n", r->date);
    printf("mode           %s, %s\n", text_mode_name(r->mode), text_status_name(r->status));
    printf("running time   %s (%.0f s) over %.1f km\n", tm, r->time_s, r->distance_km);
    printf("fuel           %.2f l   %.3f l/km   CO2 %.1f kg   cost %.2f\n", r->fuel_l, r->fuel_l_per_km, r->co2_kg,
           r->cost);
    report_delay_words(r->delay_s, dl, sizeof dl); /* the cab's words: "late 6 s", never "-0:00:06" */
    /* a part's end is its own last stop, not the terminus (the cab's results say the same) */
    printf("delay          %s at %s, %s\n", dl, report_run_end_name(r), r->on_time ? "on time" : "not on time");
    printf("advices        overspeed %d (%.2f km/h·km), harsh braking %d, late %d, missed stops %d\n",
           r->overspeed_events, r->overspeed_kmh_km, r->decel_events, r->late_events, r->missed_stops);
    fmt_num(buf, sizeof buf, "%.1f l", p->ref_fuel_l);
    printf("reference      %s %s", p->ref_kind, buf);
    if (!isnan(p->fuel_pct))
        printf(", fuel %+.1f %% against it", p->fuel_pct);
    printf("\n");
    printf("options        %s\n", r->options ? r->options : "(unknown)");
}

/* show's text: the score, each part (parts.h), the policy it was judged by and its values. */
static void show_score_text(const RunRecord *r)
{
    const ScoreParts *p = &r->parts;
    char buf[24];
    fmt_num(buf, sizeof buf, "%.1f", p->score);
    printf("score          %s\n", buf);
    for (int i = 0; i < PARTS_N; i++) { /* the parts (parts.h); a v2 run has no unfinished part: 0 */
        double v = parts_value(p, i);
        printf("  %s %-20s%6.1f\n", parts_fields[i].sign > 0 ? "+" : "−", parts_fields[i].title,
               isnan(v) && parts_fields[i].since > 2 ? 0 : v);
    }
    printf("  policy                %s\n", p->policy_hash[0] ? p->policy_hash : "\"\" (v2 built-in defaults)");
    if (r->policy) { /* the stored text (hashed) keeps its shortest exact form, 1e+02; shown as numbers are read */
        cJSON *pj = cJSON_Parse(r->policy);
        char *pt = pj ? ed_json_text(pj) : NULL;
        printf("  policy values         %s\n", pt ? pt : r->policy);
        free(pt);
        cJSON_Delete(pj);
    }
}

/* show's text: the timing points, scheduled against actual, with the stop errors. */
static void show_timing_text(const RunRecord *r)
{
    printf("timing points  %-28s %8s %9s %9s %8s %8s\n", "", "km", "scheduled", "actual", "min", "stop m");
    for (int i = 0; i < r->ntiming; i++) {
        const RunTiming *t = &r->timing[i];
        char sched[16] = "—", act[16] = "—", diff[16] = "—", se[16] = "";
        if (!isnan(t->scheduled_s))
            line_format_time(t->scheduled_s, sched, sizeof sched);
        if (t->reached) {
            line_format_time(t->actual_s, act, sizeof act);
            snprintf(diff, sizeof diff, "%+.2f", t->delay_s / 60.0);
        }
        if (!isnan(t->stop_error_m))
            snprintf(se, sizeof se, "%+.0f", t->stop_error_m);
        printf("  ");
        put_col(stdout, t->station, 28);
        printf(" %s %8.1f %9s %9s %8s %8s%s\n", t->stop ? "stop" : "pass", t->km, sched, act, diff, se,
               t->reached && t->stop && !t->stopped ? "  (did not stop)" : "");
    }
}

/* show's text: the events (the cab's advices) with their km, time and value. */
static void show_events_text(const RunRecord *r)
{
    printf("events         %d\n", r->nevents);
    for (int i = 0; i < r->nevents; i++) {
        const RunEvent *e = &r->events[i];
        char ts[24];
        hms(e->time_s, ts, sizeof ts);
        printf("  %-12s km %8.3f  t %9s  value %9.3f", sim_event_name(e->kind), e->km, ts, e->value);
        if (e->kind == EV_OVERSPEED)
            printf("  (%.3f km/h·km)", e->value2);
        printf("\n");
    }
}

/* show's text: the stored trace's points and top speed. */
static void show_trace_text(const RunRecord *r)
{
    size_t np = r->trace_len / STORE_TRACE_REC;
    double vmax = 0;
    for (size_t i = 0; i < np; i++) {
        double km, ts, v, notch;
        trace_codec_get(r->trace, r->trace_len, i, &km, &ts, &v, &notch);
        if (v > vmax)
            vmax = v;
    }
    printf("trace          %zu points%s", np, np ? "" : "\n");
    if (np)
        printf(", top speed %.1f km/h\n", vmax);
}

/* show RUN: the run in full (--json: json_run with its judgements), or the text: the run, the
 * score, timing points, events, trace, sections against the plan, past judgements. */
static EdStatus sub_show(ScoresArgs *a, Target *t, Store *st)
{
    (void)t;
    EdError err;
    RunRecord r;
    int found = store_get_run(st, a->pos[0], &r, &err);
    if (found <= 0) {
        store_close(st);
        setup_print_error(&err);
        return ED_FAILED;
    }
    if (a->json) {
        cJSON *o = json_run(&r, 1);
        int jr = scores_show_judgements(st, r.id, NULL, o);
        store_close(st);
        if (jr < 0) {
            cJSON_Delete(o);
            record_free(&r);
            return ED_FAILED;
        }
        ed_json_print(o);
        record_free(&r);
        return ED_DONE;
    }
    show_run_text(&r);
    show_score_text(&r);
    show_timing_text(&r);
    show_events_text(&r);
    show_trace_text(&r);
    show_sections(st, &r);
    int jr = scores_show_judgements(st, r.id, stdout, NULL); /* scores rescore's past judgements */
    store_close(st);
    record_free(&r);
    return jr < 0 ? ED_FAILED : ED_DONE;
}

static const char export_help[] =
    "usage: ecodrive scores export [--line L [--stock S]] [--driver D] [--since DATE] [--until DATE]\n"
    "                              [--csv] [--db FILE]\n"
    "       ecodrive scores export --to DEST [--db FILE]\n"
    "\n"
    "--to DEST: the whole store copied into DEST, a new SQLite file or an empty store on a\n"
    "PostgreSQL server (postgresql://…): every run, timing point, event and past\n"
    "judgement value by value in one snapshot, the store's policy and deleted runs too;\n"
    "`ecodrive scores hash` is then equal on both sides (backup; restore with --db and\n"
    "--to swapped, or `scores import`).  A file is written under a temporary name and\n"
    "renamed when whole; an existing file or a server store with runs is refused, and a\n"
    "failure leaves nothing behind.\n"
    "\n"
    "Every run on stdout: one JSON object {\"schema_version\", \"runs\": [...]} with\n"
    "each run's figures, score parts, timing points and events; or with --csv one\n"
    "row per run with every score part (the report's columns).  Only the runs on line L\n"
    "as it is now (with stock S, default 592), of driver D, from --since up to --until\n"
    "(ISO-8601 dates or date-times; a date is its whole day) when given.  Runs are read\n"
    "and written one at a time (constant memory, one consistent snapshot of the store).\n";

/* export, one run at a time (store_each_run): CSV rows, or the runs of the one JSON object */
typedef struct ExportCtx {
    int  csv, k, first;
    char prev[STORE_DRIVER_MAX];
} ExportCtx;

static int export_run(void *ctx, const RunRecord *r)
{
    ExportCtx *x = ctx;
    if (x->csv) {
        x->k = strcmp(r->driver, x->prev) == 0 ? x->k + 1 : 1;
        ed_strlcpy(x->prev, r->driver, sizeof x->prev);
        csv_run(stdout, r, x->k);
    } else {
        cJSON *o = json_run(r, 1);
        char *t = o ? ed_json_text(o) : NULL;
        cJSON_Delete(o);
        if (!t) {
            fprintf(stderr, "ecodrive scores export: out of memory\n");
            return 1;
        }
        fputs(x->first ? "" : ",", stdout);
        fputs(t, stdout);
        free(t);
        x->first = 0;
    }
    return ferror(stdout) ? 1 : 0;
}

static EdStatus sub_export(ScoresArgs *a, Target *t, Store *st)
{
    EdError err;
    if (a->to) {
        if (a->csv || a->line || a->driver || a->since_arg || a->until_arg) {
            fprintf(stderr, "ecodrive scores export: --to copies the whole store: no --csv, --line, --driver, "
                            "--since or --until\n");
            store_close(st);
            return ED_BAD_USAGE;
        }
        long runs;
        int r = backup_copy_to(st, a->to, &runs, &err);
        if (r == 0) {
            char name[ED_ERR_FILE];
            if (!store_path_is_server(a->to) || store_server_name(a->to, name, sizeof name) < 0)
                ed_strlcpy(name, a->to, sizeof name);
            printf("copied %ld run%s into %s\n", runs, runs == 1 ? "" : "s", name);
        }
        return scores_done(st, r, &err);
    }
    StoreFilter f = {a->driver, a->line ? t->line_hash : NULL, a->line ? t->stock_hash : NULL, 1, 0, NULL};
    StoreDates dd = dates_of(a);
    ExportCtx x = {a->csv, 0, 1, ""};
    if (a->csv) {
        csv_provenance(a, t, "every run (scores export --csv)");
        csv_header(stdout, "");
    } else
        printf("{\"schema_version\":%d,\"started_utc\":\"%s\",\"runs\":[", SCHEMA_VERSION, outfmt_started_utc());
    int r = store_each_run(st, &f, &dd, export_run, &x, &err);
    if (r < 0)
        setup_print_error(&err);
    if (!a->csv)
        printf("]}\n"); /* the object closed even when cut short: the exit status says so */
    store_close(st);
    return r == 0 && fflush(stdout) == 0 ? ED_DONE : ED_FAILED;
}

static const char check_help[] =
    "usage: ecodrive scores check [--json] [--db FILE]\n"
    "\n"
    "Checks the store and names every problem it finds, one line each (run, what,\n"
    "why): SQLite's integrity check; every run whole (its timing points and events\n"
    "all there); every run's content still matching the checksum written with it;\n"
    "dates that cannot be (in the future, before 2020); a run scored against the plan\n"
    "whose reference is not the plan for its line, stock and options as computed here\n"
    "(from the line and stock on this machine, never from the store's own cache: a\n"
    "forged cache); a run whose recorded content is another's under a new id (a copy).\n"
    "Prints the counts; exit 1 when anything is wrong.  --json: {ok, runs, timing,\n"
    "events, problems: [{run, what, why}], references_unchecked}.\n";

typedef struct CheckOut {
    int    json;
    cJSON *list;
} CheckOut;

static int check_problem(void *ctx, const char *run, const char *what, const char *why)
{
    CheckOut *c = ctx;
    if (c->json) {
        cJSON *o = cJSON_CreateObject();
        if (run)
            cJSON_AddStringToObject(o, "run", run);
        else
            cJSON_AddNullToObject(o, "run");
        cJSON_AddStringToObject(o, "what", what);
        cJSON_AddStringToObject(o, "why", why);
        cJSON_AddItemToArray(c->list, o);
    } else if (run) {
        printf("run %s: %s: %s\n", run, what, why);
    } else {
        printf("store: %s: %s\n", what, why);
    }
    return 0;
}

static EdStatus sub_check(ScoresArgs *a, Target *t, Store *st)
{
    (void)t;
    EdError err;
    CheckOut c = {a->json, a->json ? cJSON_CreateArray() : NULL};
    StoreCheckOpts o = {1, 0};
    long np = 0, unref = 0;
    int r = check_each(st, &o, check_problem, &c, &np, &unref, &err);
    long runs = 0, timing = 0, events = 0;
    if (r == 0 && store_counts(st, &runs, &timing, &events, &err) < 0)
        r = -1;
    if (r < 0) {
        cJSON_Delete(c.list);
        return scores_done(st, r, &err);
    }
    if (a->json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddBoolToObject(j, "ok", np == 0);
        cJSON_AddNumberToObject(j, "runs", (double)runs);
        cJSON_AddNumberToObject(j, "timing", (double)timing);
        cJSON_AddNumberToObject(j, "events", (double)events);
        cJSON_AddItemToObject(j, "problems", c.list);
        cJSON_AddNumberToObject(j, "references_unchecked", (double)unref);
        ed_json_stamp(j);
        json_put(j);
        putchar('\n');
        json_error_answered();
    } else {
        if (np == 0)
            printf("ok: %ld runs, %ld timing points, %ld events\n", runs, timing, events);
        else
            printf("not sound: %ld problem%s in %s (%ld runs, %ld timing points, %ld events)\n", np,
                   np == 1 ? "" : "s", store_path(st), runs, timing, events);
        if (unref)
            printf("note: %ld run%s scored against the plan not checked against it: %s line or stock is not on this "
                   "machine\n",
                   unref, unref == 1 ? "" : "s", unref == 1 ? "its" : "their");
    }
    store_close(st);
    return np == 0 ? ED_DONE : ED_FAILED;
}

static const char plot_help[] =
    "usage: ecodrive scores plot --driver D --out FILE [--line L [--stock S]] [--db FILE]\n"
    "\n"
    "D's runs over time (days since the first) as a chart, PNG, SVG or PDF by FILE's\n"
    "extension: the score and the fuel per km of the finished runs, one series per\n"
    "group (line, stock, options, policy, as the leaderboard ranks; labelled g1, g2, …\n"
    "as `scores history` lists them), and each penalty of every run.\n";

static EdStatus sub_plot(ScoresArgs *a, Target *t, Store *st)
{
    if (!a->out) {
        fprintf(stderr, "ecodrive scores plot: --out FILE is required\n");
        store_close(st);
        return ED_BAD_USAGE;
    }
    EdError err;
    int r = scores_plot_driver(st, a->driver, a->line ? t->line_hash : NULL, a->line ? t->stock_hash : NULL, a->out,
                               &err);
    if (r == 0)
        printf("wrote %s\n", a->out);
    return scores_done(st, r, &err);
}

static const char hash_help[] =
    "usage: ecodrive scores hash [--db FILE]\n"
    "\n"
    "Prints the content hash of the store (16 hex digits): XXH3-64 over a canonical\n"
    "dump of every row of runs, timing, events, judgements and advice in primary-key\n"
    "order, each value with its type, in 16 parts by the run id's first hex digit\n"
    "(read side by side; docs/store.md).  Two stores with the same runs give the same\n"
    "hash whatever their file layout or back-end; any changed, added or removed value\n"
    "changes it.  Hashes made before ecodrive 0.26 (one FNV-1a stream) differ: compare\n"
    "hashes made by the same version.\n";

static EdStatus sub_hash(ScoresArgs *a, Target *t, Store *st)
{
    (void)a;
    (void)t;
    EdError err;
    char h[17];
    int r = store_content_hash(st, h, &err);
    if (r == 0)
        printf("%s\n", h);
    return scores_done(st, r, &err);
}

static const char desk_help[] =
    "usage: ecodrive scores desk --html FILE [--db FILE]\n"
    "\n"
    "The desk as one self-contained HTML page (no server, nothing fetched): the leaderboard of\n"
    "every line the store has runs on (its default group, as `scores leaderboard --line L`),\n"
    "then every driver's history table (each run: date, line, status, fuel, score, bonus,\n"
    "penalty) with the driver's plot inline as SVG (as `scores plot --driver D`).  The page is\n"
    "well-formed XML (xmllint --noout reads it), written whole or not at all.\n";

/* Text into HTML (& < > " ' escaped). */
static void html_text(FILE *fp, const char *s)
{
    for (; *s; s++)
        switch (*s) {
        case '&': fputs("&amp;", fp); break;
        case '<': fputs("&lt;", fp); break;
        case '>': fputs("&gt;", fp); break;
        case '"': fputs("&quot;", fp); break;
        case '\'': fputs("&#39;", fp); break;
        default: fputc(*s, fp);
        }
}

/* A number cell, "—" for NAN. */
static void html_num(FILE *fp, const char *fmt, double v)
{
    char b[48];
    fmt_num(b, sizeof b, fmt, v);
    fprintf(fp, "<td class=\"n\">%s</td>", b);
}

/* cairo's SVG inlined: its XML prolog dropped, every id (and reference to one) prefixed with
 * pre, so the glyphs and clips of two charts on one page cannot be taken for each other. */
static void html_svg(FILE *fp, const char *svg, const char *pre)
{
    const char *p = strstr(svg, "<svg");
    if (!p)
        return;
    static const char *const keys[] = {"id=\"", "href=\"#", "url(#"};
    while (*p) {
        int hit = -1;
        for (int k = 0; k < 3 && hit < 0; k++)
            if (!strncmp(p, keys[k], strlen(keys[k])))
                hit = k;
        if (hit >= 0) {
            fputs(keys[hit], fp);
            fputs(pre, fp);
            p += strlen(keys[hit]);
        } else {
            fputc(*p++, fp);
        }
    }
}

/* The page's head: doctype, style, title and the summary (runs, drivers, lines, the store, the
 * time it was written). */
static void desk_page_head(FILE *fp, Store *st, int n, int nd, int nl)
{
    char now[32];
    time_t tnow = time(NULL);
    struct tm tmn;
    gmtime_r(&tnow, &tmn);
    strftime(now, sizeof now, "%Y-%m-%dT%H:%M:%SZ", &tmn);
    fputs("<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n"
          "<title>ecodrive — the trainer's desk</title>\n<style>\n"
          "body{font-family:sans-serif;margin:1.5em;color:#111}table{border-collapse:collapse;margin:.5em 0 1.5em}"
          "th,td{border:1px solid #bbb;padding:2px 6px}th{background:#eee}td.n{text-align:right;font-variant-numeric:tabular-nums}"
          "section{margin-bottom:2em}svg{max-width:100%;height:auto}\n</style>\n</head>\n<body>\n",
          fp);
    fprintf(fp, "<h1>The trainer's desk</h1>\n<p class=\"summary\">%d runs, %d drivers, %d lines in ", n, nd, nl);
    html_text(fp, store_path(st));
    fprintf(fp, "; written %s by ecodrive</p>\n", now);
}

/* A line's leaderboard: its title, the group it ranks, the table of lb[0..nlb-1]. */
static void desk_leaderboard_table(FILE *fp, const Target *lt, const RunRecord *lb, int nlb)
{
    fputs("<h2>Leaderboard — ", fp);
    html_text(fp, lt->line_name);
    fputs(" (", fp);
    html_text(fp, lt->line_id);
    fprintf(fp, "), stock ");
    html_text(fp, lt->stock_id);
    fprintf(fp, "</h2>\n<p>line hash %s, stock hash %s, policy %s, options <code>", lt->line_hash, lt->stock_hash,
            lt->policy_hash);
    html_text(fp, lt->options);
    fputs("</code></p>\n<table class=\"leaderboard\">\n<thead><tr><th>rank</th><th>driver</th><th>score</th>"
          "<th>fuel l</th><th>l/km</th><th>time</th><th>delay</th><th>date</th><th>run</th></tr></thead>\n<tbody>\n",
          fp);
    for (int i = 0; i < nlb; i++) {
        char tm[24], dl[24];
        hms(lb[i].time_s, tm, sizeof tm);
        hms(lb[i].delay_s, dl, sizeof dl);
        fprintf(fp, "<tr><td class=\"n\">%d</td><td>", i + 1);
        html_text(fp, lb[i].driver);
        fputs("</td>", fp);
        html_num(fp, "%.1f", lb[i].parts.score);
        html_num(fp, "%.1f", lb[i].fuel_l);
        html_num(fp, "%.3f", lb[i].fuel_l_per_km);
        fprintf(fp, "<td class=\"n\">%s</td><td class=\"n\">%s</td><td>%s</td><td><code>%.8s</code></td></tr>\n", tm,
                dl, lb[i].date, lb[i].id);
    }
    if (nlb == 0)
        fputs("<tr><td colspan=\"9\">no finished runs in this group</td></tr>\n", fp);
    fputs("</tbody>\n</table>\n", fp);
}

/* Line k's section: its leaderboard in its default group (as `scores leaderboard --line L`,
 * judged by the store's policy after a rescore), or a note when the line cannot be loaded
 * here.  0, or -1 when the store failed (said). */
static int desk_line_section(FILE *fp, Store *st, int k, const char *line_id)
{
    ScoresArgs la;
    memset(&la, 0, sizeof la);
    la.line = line_id;
    Target lt;
    fprintf(fp, "<section class=\"line\" id=\"line-%d\">\n", k + 1);
    if (load_target(&la, &lt) != ED_GO_ON) {
        fputs("<h2>Leaderboard — ", fp);
        html_text(fp, line_id);
        fputs("</h2>\n<p>this line cannot be loaded here: no leaderboard (the runs are in the histories)</p>\n</section>\n", fp);
        return 0;
    }
    ScorePolicy sp; /* the store's policy after a rescore, as the leaderboard judges by */
    char src[400], when[32];
    if (!getenv("ECODRIVE_POLICY") && desk_policy_get(st, &sp, src, sizeof src, when) == 1)
        ed_strlcpy(lt.policy_hash, sp.hash, sizeof lt.policy_hash);
    StoreGroup g = {lt.line_hash, lt.stock_hash, lt.options, lt.policy_hash};
    RunRecord *lb;
    int nlb;
    EdError err;
    if (store_leaderboard(st, &g, &lb, &nlb, &err) < 0) {
        setup_print_error(&err);
        return -1;
    }
    desk_leaderboard_table(fp, &lt, lb, nlb);
    fputs("</section>\n", fp);
    record_free_all(lb, nlb);
    return 0;
}

/* Driver d's section: the history table of its runs v[0..n-1], then its plot inline as SVG
 * (as `scores plot --driver D`; left out when it cannot be drawn). */
static void desk_driver_section(FILE *fp, Store *st, int d, const RunRecord *v, int n)
{
    fprintf(fp, "<section class=\"driver\" id=\"driver-%d\">\n<h2>", d + 1);
    html_text(fp, v[0].driver);
    fprintf(fp, "</h2>\n<table class=\"history\">\n<thead><tr><th>#</th><th>date</th><th>line</th><th>status</th>"
                "<th>fuel l</th><th>score</th><th>bonus</th><th>penalty</th><th>run</th></tr></thead>\n<tbody>\n");
    for (int k = 0; k < n; k++) {
        const RunRecord *r = &v[k];
        fprintf(fp, "<tr><td class=\"n\">%d</td><td>%s</td><td>", k + 1, r->date);
        html_text(fp, r->line_id);
        fprintf(fp, "</td><td>%s</td>", text_status_name(r->status));
        html_num(fp, "%.1f", r->fuel_l);
        html_num(fp, "%.1f", r->parts.score);
        html_num(fp, "%.1f", isnan(r->parts.fuel_bonus) ? 0 : r->parts.fuel_bonus);
        html_num(fp, "%.1f", record_penalties(&r->parts));
        fprintf(fp, "<td><code>%.8s</code></td></tr>\n", r->id);
    }
    fputs("</tbody>\n</table>\n", fp);
    Plot *chart;
    char *svg = NULL;
    size_t len;
    EdError err;
    if (scores_plot_driver_build(st, v[0].driver, NULL, NULL, &chart, &err) == 0) {
        if (plot_svg_text(chart, 900, 800, &svg, &len, &err) == 0) {
            char pre[32];
            snprintf(pre, sizeof pre, "d%d-", d + 1);
            fputs("<div class=\"plot\">\n", fp);
            html_svg(fp, svg, pre);
            fputs("</div>\n", fp);
        }
        free(svg);
        plot_free(chart);
    }
    fputs("</section>\n", fp);
}

/* The page's body: every line's leaderboard (desk_lines: in id order), then every driver's
 * section (v is by driver, then date).  0, or -1 when the store failed (said). */
static int desk_page_body(FILE *fp, Store *st, const RunRecord *v, int n, const char **lines, int nl)
{
    for (int k = 0; k < nl; k++)
        if (desk_line_section(fp, st, k, lines[k]) < 0)
            return -1;
    for (int i = 0, d = 0; i < n; d++) {
        int j = i;
        while (j < n && !strcmp(v[j].driver, v[i].driver))
            j++;
        desk_driver_section(fp, st, d, v + i, j - i);
        i = j;
    }
    return 0;
}

/* desk: every run listed, the page written to a temporary file (outfile) and renamed into
 * place whole, or removed. */
static EdStatus sub_desk(ScoresArgs *a, Target *t, Store *st)
{
    (void)t;
    if (!a->html) {
        fprintf(stderr, "ecodrive scores desk: --html FILE is required\n");
        store_close(st);
        return ED_BAD_USAGE;
    }
    EdError err;
    RunRecord *v;
    int n;
    StoreFilter f = {NULL, NULL, NULL, 1, 0, NULL};
    if (store_list_runs(st, &f, &v, &n, &err) < 0)
        return scores_failed(st, &err);
    const char **lines;
    int nl, nd;
    if (desk_lines(v, n, &lines, &nl, &nd) < 0) {
        fprintf(stderr, "ecodrive scores desk: out of memory\n");
        return records_done(st, v, n, ED_FAILED);
    }
    OutFile o;
    if (outfile_open(&o, a->html) < 0) {
        fprintf(stderr, "%s: cannot write: %s\n", a->html, outfile_error(&o));
        free(lines);
        return records_done(st, v, n, ED_FAILED);
    }
    desk_page_head(o.fp, st, n, nd, nl);
    int body = desk_page_body(o.fp, st, v, n, lines, nl);
    fputs("</body>\n</html>\n", o.fp);
    free(lines);
    if (body < 0 || ferror(o.fp)) {
        outfile_abort(&o);
        return records_done(st, v, n, ED_FAILED);
    }
    if (outfile_close(&o) < 0) {
        fprintf(stderr, "%s: cannot write: %s\n", a->html, strerror(errno));
        return records_done(st, v, n, ED_FAILED);
    }
    printf("wrote %s (%d lines, %d drivers, %d runs)\n", a->html, nl, nd, n);
    return records_done(st, v, n, ED_DONE);
}

/* A subcommand: its name, the options it takes (A_*), its positional arguments and help;
 * run after subcommand_start has parsed, loaded the line when given and opened the store
 * (it closes the store), or raw with its own argv (the desk's). */
typedef struct ScoresSub {
    const char *name;
    int         flags, npos;
    const char *help;
    EdStatus (*run)(ScoresArgs *a, Target *t, Store *st);
    EdStatus (*raw)(int argc, char **argv);
} ScoresSub;

static const ScoresSub subs[] = {
    {"leaderboard", A_LINE | A_NEED_LINE | A_STOCK | A_JSON | A_CSV | A_GROUP | A_CLASS, 0, leaderboard_help, sub_leaderboard,
     NULL},
    {"history", A_DRIVER | A_NEED_DRIVER | A_LINE | A_STOCK | A_JSON | A_CSV | A_DATES | A_CLASS, 0, history_help,
     sub_history_class, NULL},
    {"report", A_LINE | A_NEED_LINE | A_STOCK | A_CSV | A_JSON | A_DRIVER | A_DATES | A_CLASS | A_PDF | A_OUT, 0, report_help,
     sub_report, NULL},
    {"desk", A_HTML, 0, desk_help, sub_desk, NULL},
    {"diff", A_JSON, 2, diff_help, sub_diff, NULL},
    {"show", A_JSON, 1, show_help, sub_show, NULL},
    {"export", A_CSV | A_LINE | A_STOCK | A_DRIVER | A_DATES | A_TO, 0, export_help, sub_export, NULL},
    {"check", A_JSON, 0, check_help, sub_check, NULL},
    {"hash", 0, 0, hash_help, sub_hash, NULL},
    {"plot", A_DRIVER | A_NEED_DRIVER | A_LINE | A_STOCK | A_OUT, 0, plot_help, sub_plot, NULL},
    {"import", 0, 0, NULL, NULL, scores_sub_desk},
    {"rescore", 0, 0, NULL, NULL, scores_sub_desk},
    {"delete", 0, 0, NULL, NULL, scores_sub_desk},
    {"rename-driver", 0, 0, NULL, NULL, scores_sub_desk},
    {"class", 0, 0, NULL, NULL, scores_sub_desk},
};

static EdStatus run_sub(const ScoresSub *c, int argc, char **argv)
{
    if (c->raw)
        return uri_check_ok() ? c->raw(argc, argv) : ED_BAD_USAGE;
    ScoresArgs a;
    Target t;
    Store *st;
    EdStatus rc = subcommand_start(argc, argv, c->name, c->flags, c->npos, c->help, &a, &t, &st);
    if (rc == ED_GO_ON)
        rc = c->run(&a, &t, st);
    free(a.members);
    return rc;
}

EdStatus cmd_scores(int argc, char **argv)
{
    if (argc < 2) {
        fputs(scores_help, stderr);
        return ED_BAD_USAGE;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        fputs(scores_help, stdout);
        return ED_DONE;
    }
    for (size_t i = 0; i < sizeof subs / sizeof subs[0]; i++)
        if (strcmp(argv[1], subs[i].name) == 0)
            return run_sub(&subs[i], argc - 1, argv + 1);
    fprintf(stderr, "ecodrive scores: unknown subcommand '%s' (see ecodrive scores --help)\n", argv[1]);
    return ED_BAD_USAGE;
}
