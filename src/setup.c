#include "setup.h"

#include "driver.h"
#include "effects.h"

#include <getopt.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

const char setup_help[] =
    "  --line L              line directory or id under lines/ (default demo)\n"
    "  --stock S             stock directory or id under stock/ (default 592)\n"
    "  --dx KM               distance step in km (default 0.1)\n"
    "  --nx N                mass points along the train (default length/dx, at least 1)\n"
    "  --effect NAME[=K:V,…] switch an effect of the library (below) on; repeatable\n"
    "  --no-effect NAME      switch an effect off (also one from the stock); repeatable\n";

void setup_defaults(RunSetup *rs)
{
    memset(rs, 0, sizeof *rs);
    rs->line_arg = "demo";
    rs->stock_arg = "592";
    rs->dx_km = 0.1;
}

static int opt_dx(void *ctx, const char *arg)
{
    RunSetup *rs = ctx;
    char *end;
    rs->dx_km = strtod(arg, &end);
    if (*end || !(rs->dx_km > 0) || rs->dx_km > 10) {
        fprintf(stderr, "ecodrive: --dx %s: expected a step in km, 0 < dx <= 10\n", arg);
        return -1;
    }
    rs->dx_given = 1;
    return 0;
}

static int opt_nx(void *ctx, const char *arg)
{
    RunSetup *rs = ctx;
    char *end;
    long v = strtol(arg, &end, 10);
    if (*end || v < 1 || v > 10000) {
        fprintf(stderr, "ecodrive: --nx %s: expected 1 … 10000 mass points\n", arg);
        return -1;
    }
    rs->nx = (int)v;
    rs->nx_given = 1;
    return 0;
}

/* 1 (after saying so) when n options opt already fill their list, else 0. */
static int full(int n, const char *opt)
{
    if (n < SETUP_MAX_EFFECT_ARGS)
        return 0;
    fprintf(stderr, "ecodrive: too many %s options\n", opt);
    return 1;
}

static int opt_effect(void *ctx, const char *arg)
{
    RunSetup *rs = ctx;
    if (full(rs->neffect_args, "--effect"))
        return -1;
    EffectInst e;
    char why[256];
    if (effect_parse_arg(arg, &e, why, sizeof why) < 0) {
        fprintf(stderr, "ecodrive: --effect %s: %s\n", arg, why);
        return -1;
    }
    rs->effect_args[rs->neffect_args++] = arg;
    return 0;
}

static int opt_no_effect(void *ctx, const char *arg)
{
    RunSetup *rs = ctx;
    if (full(rs->nno_effect_args, "--no-effect"))
        return -1;
    if (!effect_find(arg)) {
        EffectInst e;
        char why[256];
        effect_parse(arg, "", &e, why, sizeof why);
        fprintf(stderr, "ecodrive: --no-effect %s: %s\n", arg, why);
        return -1;
    }
    rs->no_effect_args[rs->nno_effect_args++] = arg;
    return 0;
}

/* The options every command that runs the model takes (setup_help says them). */
static const SetupOpt common[] = {
    {"line", 1, offsetof(RunSetup, line_arg), NULL},
    {"stock", 1, offsetof(RunSetup, stock_arg), NULL},
    {"dx", 1, 0, opt_dx},
    {"nx", 1, 0, opt_nx},
    {"effect", 1, 0, opt_effect},
    {"no-effect", 1, 0, opt_no_effect},
};
enum { NCOMMON = sizeof common / sizeof common[0] };

int setup_apply(const SetupOpt *o, void *ctx, const char *arg)
{
    if (o->fn)
        return o->fn(ctx, arg);
    if (o->has_arg)
        *(const char **)(void *)((char *)ctx + o->field) = arg;
    else
        *(int *)(void *)((char *)ctx + o->field) = 1;
    return 0;
}

int setup_option(RunSetup *rs, const char *opt, const char *arg)
{
    for (int i = 0; i < NCOMMON; i++)
        if (strcmp(opt, common[i].name) == 0)
            return setup_apply(&common[i], rs, arg) < 0 ? -1 : 1;
    return 0;
}

EdStatus setup_start(RunSetup *rs, const char *cmd, const char *help, int argc, char **argv, const SetupOpt *own,
                int nown, void *ctx)
{
    setup_defaults(rs);
    return setup_parse(rs, cmd, help, argc, argv, own, nown, ctx, NULL);
}

/* An example a command's help ends with, when its own text has none. */
static const struct {
    const char *cmd, *example;
} examples[] = {
    {"run", "ecodrive run --line valencia-cuenca --driver-model coast --json"},
    {"batch", "ecodrive batch jobs.csv --jobs 2 > results.jsonl"},
    {"frontier", "ecodrive frontier --line demo --points 5"},
    {"optimize", "ecodrive optimize --line valencia-cuenca --out plan.csv"},
    {"drive", "ecodrive drive --line demo --driver Ana"},
    {"plot", "ecodrive plot --line demo --driver-model coast --out run.png"},
    {"compare", "ecodrive compare run.log.csv --line demo --json"},
    {"diagnose", "ecodrive diagnose run.log.csv --line demo"},
    {"fit", "ecodrive fit run.log.csv --line demo --effect curve"},
    {"calibrate", "ecodrive calibrate a.csv b.csv --line demo --out my-592 --validate c.csv"},
    {"import ttobench", "ecodrive import ttobench tests/data/ttobench/CH_StGallen_Wil.json --out lines/stgallen-wil"},
    {"import railml", "ecodrive import railml tests/data/railml/curves-3stations.xml --out lines/altdorf-neustadt"},
    {"export ttobench", "ecodrive export ttobench --line demo --out demo.json"},
};

const char setup_exit_status[] =
    "Exit status: 0 done; 1 bad data (FILE:LINE: message) or the work could not be done;\n"
    "2 bad arguments (one line on stderr).\n";

/* The exit status of a command whose help has no words for it and whose codes go beyond
 * setup_exit_status. */
static const struct {
    const char *cmd, *status;
} exit_words[] = {
    {"drive", "Exit status: 0 done; 1 bad data (FILE:LINE: message); 2 bad arguments; 3 the run\n"
              "could not be stored (kept pending, written the next time the store opens);\n"
              "128 + n the cab ended by signal n (Ctrl-C: 130; the run kept as aborted).\n"},
};

void setup_print_help(FILE *fp, const char *cmd, const char *help, const char *help2)
{
    const char *ex = strstr(help, "\nExit status");
    int nhead = ex ? (int)(ex - help) + 1 : (int)strlen(help);
    while (nhead >= 2 && help[nhead - 1] == '\n' && help[nhead - 2] == '\n') /* one blank line between parts */
        nhead--;
    fprintf(fp, "%.*s", nhead, help);
    if (help2) {
        if (!(nhead >= 2 && help[nhead - 2] == ':')) /* unless the text leads into them */
            fputs("\nOptions of every command that runs the model:\n", fp);
        fputs(help2, fp);
        if (help2 == setup_help) { /* the library, as registered (src/effects.c) */
            fputs("  the effects:", fp);
            int col = 14;
            for (int e = 0; effect_registry[e]; e++) {
                int w = (int)strlen(effect_registry[e]->name) + 2;
                if (col + w > 92) {
                    fputs("\n               ", fp);
                    col = 15;
                }
                fprintf(fp, " %s%s", effect_registry[e]->name, effect_registry[e + 1] ? "," : "");
                col += w;
            }
            fputs("\n", fp);
        }
    }
    fputs("\n", fp);
    const char *status = setup_exit_status;
    for (size_t i = 0; i < sizeof exit_words / sizeof exit_words[0]; i++)
        if (strcmp(exit_words[i].cmd, cmd) == 0)
            status = exit_words[i].status;
    fputs(ex ? ex + 1 : status, fp);
    if (!strstr(help, "\nExample"))
        for (size_t i = 0; i < sizeof examples / sizeof examples[0]; i++)
            if (strcmp(examples[i].cmd, cmd) == 0)
                fprintf(fp, "\nExample:\n  %s\n", examples[i].example);
}

EdStatus setup_parse_tables(const char *cmd, const char *help, const char *help2, int argc, char **argv,
                            const SetupTable *tabs, int ntab, const char **pos, int npos_min, int npos_max,
                            int *npos)
{
    enum { MAXOPTS = 64 };
    struct option opts[MAXOPTS];
    const SetupOpt *row[MAXOPTS];
    const SetupTable *from[MAXOPTS];
    int n = 0;
    for (int t = 0; t < ntab; t++)
        for (int i = 0; i < tabs[t].n && n < MAXOPTS - 2; i++, n++) {
            const SetupOpt *o = &tabs[t].opts[i];
            opts[n] = (struct option){o->name, o->has_arg ? required_argument : no_argument, 0, 0};
            row[n] = o;
            from[n] = &tabs[t];
        }
    opts[n++] = (struct option){"help", no_argument, 0, 'h'};
    opts[n] = (struct option){0, 0, 0, 0};
    int idx, c;
    if (argc >= 2 && strcmp(argv[1], "--list-options") == 0) { /* for the shell's completion */
        for (int k = 0; k < n; k++)
            printf("--%s%s\n", opts[k].name, opts[k].has_arg ? "=" : "");
        return ED_DONE;
    }
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":h", opts, &idx)) != -1) {
        if (c == 'h') {
            setup_print_help(stdout, cmd, help, help2);
            return ED_DONE;
        }
        const char *bad = optind - 1 < argc ? argv[optind - 1] : "?";
        if (c == ':') {
            fprintf(stderr, "ecodrive %s: %s needs a value (see --help)\n", cmd, bad);
            return ED_BAD_USAGE;
        }
        if (c != 0) {
            const char *names[MAXOPTS];
            char given[64];
            int k = 0;
            for (; k < n; k++)
                names[k] = opts[k].name;
            snprintf(given, sizeof given, "%.*s", (int)strcspn(bad, "="), bad); /* --opt=value: the name */
            const char *near = strncmp(given, "--", 2) == 0 ? ed_did_you_mean(given, names, k) : NULL;
            if (near)
                fprintf(stderr, "ecodrive %s: bad option '%s' (did you mean --%s? see --help)\n", cmd, bad, near);
            else
                fprintf(stderr, "ecodrive %s: bad option '%s' (see --help)\n", cmd, bad);
            return ED_BAD_USAGE;
        }
        if (!from[idx]->allowed) {
            fprintf(stderr, "ecodrive %s: --%s does not apply here (see --help)\n", cmd, opts[idx].name);
            return ED_BAD_USAGE;
        }
        if (setup_apply(row[idx], from[idx]->ctx, optarg) < 0)
            return ED_BAD_USAGE;
    }
    int k = 0;
    for (; optind < argc; optind++) {
        if (k >= npos_max) {
            fprintf(stderr, "ecodrive %s: unexpected argument '%s'\n", cmd, argv[optind]);
            return ED_BAD_USAGE;
        }
        pos[k++] = argv[optind];
    }
    if (k < npos_min) {
        fprintf(stderr, "ecodrive %s: missing argument (see --help)\n", cmd);
        return ED_BAD_USAGE;
    }
    if (npos)
        *npos = k;
    return ED_GO_ON;
}

EdStatus setup_parse(RunSetup *rs, const char *cmd, const char *help, int argc, char **argv, const SetupOpt *own,
                     int nown, void *ctx, const char **positional)
{
    const SetupTable tabs[] = {{common, NCOMMON, rs, 1}, {own, nown, ctx, 1}};
    return setup_parse_tables(cmd, help, setup_help, argc, argv, tabs, 2, positional, positional ? 1 : 0,
                              positional ? 1 : 0, NULL);
}

const char *setup_help_of(const char *const *names, char *buf, size_t n)
{
    size_t w = 0;
    int keep = 0;
    if (n)
        buf[0] = 0;
    for (const char *l = setup_help; *l;) {
        const char *e = strchr(l, '\n');
        size_t len = e ? (size_t)(e - l + 1) : strlen(l);
        if (strncmp(l, "  --", 4) == 0) { /* an option's first line; its continuation lines follow it */
            keep = 0;
            for (int i = 0; names[i]; i++) {
                size_t k = strlen(names[i]);
                keep |= strncmp(l + 4, names[i], k) == 0 && (l[4 + k] == ' ' || l[4 + k] == '\n');
            }
        }
        if (keep && w + len < n) {
            memcpy(buf + w, l, len);
            w += len;
            buf[w] = 0;
        }
        l += len;
    }
    return buf;
}

EdStatus setup_parse_some(RunSetup *rs, const char *cmd, const char *help, int argc, char **argv, const SetupOpt *own,
                          int nown, void *ctx, const char **positional, const char *const *names)
{
    SetupOpt some[NCOMMON];
    int k = 0;
    for (int i = 0; i < NCOMMON; i++)
        for (int j = 0; names[j]; j++)
            if (strcmp(common[i].name, names[j]) == 0)
                some[k++] = common[i];
    char help2[sizeof setup_help];
    setup_help_of(names, help2, sizeof help2);
    const SetupTable tabs[] = {{some, k, rs, 1}, {own, nown, ctx, 1}};
    return setup_parse_tables(cmd, help, help2, argc, argv, tabs, 2, positional, positional ? 1 : 0,
                              positional ? 1 : 0, NULL);
}

EdStatus setup_parse_n(RunSetup *rs, const char *cmd, const char *help, int argc, char **argv, const SetupOpt *own,
                       int nown, void *ctx, const char **pos, int npos_min, int npos_max, int *npos)
{
    const SetupTable tabs[] = {{common, NCOMMON, rs, 1}, {own, nown, ctx, 1}};
    return setup_parse_tables(cmd, help, setup_help, argc, argv, tabs, 2, pos, npos_min, npos_max, npos);
}

#ifndef ED_DATADIR
#define ED_DATADIR "/usr/local/share/ecodrive" /* the Makefile gives $(PREFIX)/share/ecodrive */
#endif

/* The data directories, in the order searched: the working directory, $ECODRIVE_DATA, the
 * program's own place — the source tree when it runs from the build tree (X/build/rel/ecodrive
 * → X; the ./ecodrive link resolves there too), the share/ecodrive next to its bin/ (a
 * relocated install) —, and the one it was built for. */
static int data_dirs(char dirs[][ED_ERR_FILE], int max)
{
    int n = 0;
    snprintf(dirs[n++], ED_ERR_FILE, ".");
    const char *env = getenv("ECODRIVE_DATA");
    if (env && *env && n < max)
        snprintf(dirs[n++], ED_ERR_FILE, "%.*s", ED_ERR_FILE - 1, env);
    char exe[ED_ERR_FILE];
    ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (k > 0 && n < max) {
        exe[k] = 0;
        char *slash = strrchr(exe, '/'); /* the program's directory */
        if (slash) {
            *slash = 0;
            char *up = strrchr(exe, '/');
            if (up && strcmp(up, "/bin") == 0) { /* …/bin/ecodrive → …/share/ecodrive */
                *up = 0;
                snprintf(dirs[n++], ED_ERR_FILE, "%.*s/share/ecodrive", ED_ERR_FILE - 20, exe);
            } else if (up) { /* X/build/TREE/ecodrive → X */
                *up = 0;
                char *b = strrchr(exe, '/');
                if (b && strcmp(b, "/build") == 0) {
                    *b = 0;
                    snprintf(dirs[n++], ED_ERR_FILE, "%.*s", ED_ERR_FILE - 1, b == exe ? "/" : exe);
                }
            }
        }
    }
    int dup = 0; /* an installed program's own share/ecodrive is the one it was built for */
    for (int i = 0; i < n; i++)
        dup |= strcmp(dirs[i], ED_DATADIR) == 0;
    if (n < max && !dup)
        snprintf(dirs[n++], ED_ERR_FILE, "%s", ED_DATADIR);
    return n;
}

const char *setup_data_search(char *out, size_t n)
{
    char dirs[4][ED_ERR_FILE];
    int nd = data_dirs(dirs, 4);
    size_t w = 0;
    if (n)
        out[0] = 0;
    for (int i = 0; i < nd && w < n; i++)
        w += (size_t)snprintf(out + w, n - w, "%s%s", i ? ", " : "", dirs[i]);
    return out;
}

int setup_is_data_dir(const char *dir, const char *kind)
{
    struct stat stt;
    char f[ED_ERR_FILE];
    if (stat(dir, &stt) != 0 || !S_ISDIR(stt.st_mode))
        return 0;
    return ed_path(f, sizeof f, dir, strcmp(kind, "lines") == 0 ? "line.ini" : "unit.ini") == 0 && ed_path_exists(f);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp((const char *)a, (const char *)b); /* rows of char[64] */
}

int setup_list_ids(const char *kind, char ids[][64], int max)
{
    char dirs[4][ED_ERR_FILE];
    int nd = data_dirs(dirs, 4), nid = 0;
    for (int i = 0; i < nd; i++) {
        char d[ED_ERR_FILE + 16];
        snprintf(d, sizeof d, "%.*s/%.8s", ED_ERR_FILE - 1, dirs[i], kind); /* kind: "lines" or "stock" */
        DIR *dp = opendir(d);
        if (!dp)
            continue;
        struct dirent *e;
        while ((e = readdir(dp)) && nid < max) {
            char sub[ED_ERR_FILE + 80];
            if (e->d_name[0] == '.' || strlen(e->d_name) >= 64)
                continue;
            snprintf(sub, sizeof sub, "%.*s/%.63s", (int)(sizeof sub - 66), d, e->d_name); /* d_name < 64 (above) */
            if (!setup_is_data_dir(sub, kind))
                continue;
            int dup = 0;
            for (int j = 0; j < nid && !dup; j++)
                dup = strcmp(ids[j], e->d_name) == 0;
            if (!dup)
                ed_strlcpy(ids[nid++], e->d_name, 64);
        }
        closedir(dp);
    }
    qsort(ids, (size_t)nid, sizeof ids[0], cmp_str);
    return nid;
}

const char *setup_not_found(const char *arg, const char *kind, char *out, size_t n)
{
    char dirs[4][ED_ERR_FILE];
    int nd = data_dirs(dirs, 4);
    const char *noun = strcmp(kind, "lines") == 0 ? "line" : kind;
    enum { MAXID = 64 };
    char ids[MAXID][64];
    const char *idp[MAXID];
    int nid = setup_list_ids(kind, ids, MAXID);
    for (int j = 0; j < nid; j++)
        idp[j] = ids[j];
    int path = strchr(arg, '/') != NULL; /* a path is not looked up as an id */
    struct stat stt;
    const char *marker = strcmp(kind, "lines") == 0 ? "line.ini" : "unit.ini";
    if (stat(arg, &stt) == 0 && S_ISDIR(stt.st_mode))
        path = 1; /* a directory, but not a line's (or stock's): not looked up as an id either */
    size_t w = path ? (stat(arg, &stt) == 0 ? (size_t)snprintf(out, n, "%s '%s' not found: a directory without %s", noun, arg, marker)
                                            : (size_t)snprintf(out, n, "%s '%s' not found: no such directory", noun, arg))
                    : (size_t)snprintf(out, n, "%s '%s' not found: not a directory, nor %s/%s in ", noun, arg, kind, arg);
    for (int i = 0; i < nd && !path; i++)
        if (w < n)
            w += (size_t)snprintf(out + w, n - w, "%s%s", i ? ", " : "", dirs[i]);
    if (w < n)
        w += (size_t)snprintf(out + w, n - w, nid ? "; known %s:" : "; no %s there", kind);
    for (int j = 0; j < nid && w < n; j++)
        w += (size_t)snprintf(out + w, n - w, " %s", idp[j]);
    const char *base = strrchr(arg, '/') ? strrchr(arg, '/') + 1 : arg;
    const char *near = ed_did_you_mean(base, idp, nid);
    if (near && w < n)
        snprintf(out + w, n - w, " (did you mean '%s'?)", near);
    return out;
}

const char *setup_data_path(const char *rel, int want_dir, char *buf, size_t n)
{
    char dirs[4][ED_ERR_FILE];
    int nd = data_dirs(dirs, 4);
    struct stat stt;
    for (int i = 0; i < nd; i++) {
        int w = i == 0 ? snprintf(buf, n, "%s", rel) : snprintf(buf, n, "%s/%s", dirs[i], rel);
        if (w < 0 || (size_t)w >= n)
            continue;
        if (stat(buf, &stt) == 0 && (want_dir ? S_ISDIR(stt.st_mode) : S_ISREG(stt.st_mode)))
            return buf;
    }
    return NULL;
}

const char *setup_resolve(const char *arg, const char *kind, char *buf, size_t n)
{
    struct stat stt;
    if (stat(arg, &stt) == 0 && S_ISDIR(stt.st_mode))
        return arg;
    if (!strchr(arg, '/')) {
        char rel[ED_ERR_FILE];
        snprintf(rel, sizeof rel, "%s/%.*s", kind, (int)(sizeof rel - strlen(kind) - 2), arg);
        if (setup_data_path(rel, 1, buf, n))
            return buf;
    }
    return arg;
}

void setup_print_error(const EdError *err)
{
    char buf[ED_ERR_FILE + ED_ERR_MSG + 32];
    fprintf(stderr, "%s\n", ed_format(err, buf, sizeof buf));
}

EdStatus setup_load(RunSetup *rs)
{
    EdError err;
    EdStatus rc = setup_load_err(rs, &err);
    if (rc == ED_BAD_USAGE)
        fprintf(stderr, "ecodrive: %s\n", err.msg);
    else if (rc != ED_GO_ON)
        setup_print_error(&err);
    return rc;
}

/* The stock directory of rs, checked and resolved into buf. ED_GO_ON, or ED_BAD_USAGE with err. */
static EdStatus stock_dir(const RunSetup *rs, char *buf, size_t n, const char **sdir, EdError *err)
{
    *sdir = setup_resolve(rs->stock_arg, "stock", buf, n);
    if (!setup_is_data_dir(*sdir, "stock")) {
        char why[ED_ERR_MSG];
        ed_fail(err, "", 0, "%s", setup_not_found(rs->stock_arg, "stock", why, sizeof why));
        return ED_BAD_USAGE;
    }
    return ED_GO_ON;
}

/* rs->opt from the defaults, --dx/--nx, the stock's [effects], the line's wind (when a line
 * is loaded and has [weather]), then --effect and --no-effect. ED_GO_ON, or ED_FAILED with err. */
static EdStatus model_options(RunSetup *rs, const char *sdir, int with_line, EdError *err)
{
    sim_options_default(&rs->opt);
    rs->opt.dx_km = rs->dx_km;
    rs->opt.nx = rs->nx;
    char why[256];
    if (sim_options_stock_effects(&rs->opt, &rs->stock, why, sizeof why) < 0) {
        char f[ED_ERR_FILE];
        snprintf(f, sizeof f, "%.*s/unit.ini", (int)(sizeof f - 10), sdir);
        ed_fail(err, f, 0, "%s", why);
        return ED_FAILED;
    }
    /* a line with [weather] has wind: the wind effect is on unless switched off */
    if (with_line && rs->line.has_weather && rs->line.nheadings > 0) {
        EffectInst e;
        effect_parse("wind", "", &e, why, sizeof why);
        effects_enable(&rs->opt.effects, &e);
    }
    for (int i = 0; i < rs->neffect_args; i++) {
        EffectInst e;
        effect_parse_arg(rs->effect_args[i], &e, why, sizeof why);
        effects_enable(&rs->opt.effects, &e);
    }
    for (int i = 0; i < rs->nno_effect_args; i++)
        effects_disable(&rs->opt.effects, rs->no_effect_args[i]);
    return ED_GO_ON;
}

EdStatus setup_load_err(RunSetup *rs, EdError *err)
{
    char lbuf[ED_ERR_FILE], sbuf[ED_ERR_FILE];
    const char *ldir = setup_resolve(rs->line_arg, "lines", lbuf, sizeof lbuf), *sdir;
    if (!setup_is_data_dir(ldir, "lines")) {
        char why[ED_ERR_MSG];
        ed_fail(err, "", 0, "%s", setup_not_found(rs->line_arg, "lines", why, sizeof why));
        return ED_BAD_USAGE;
    }
    if (stock_dir(rs, sbuf, sizeof sbuf, &sdir, err) != ED_GO_ON)
        return ED_BAD_USAGE;
    if (line_load(&rs->line, ldir, err) < 0)
        return ED_FAILED;
    if (stock_load(&rs->stock, sdir, err) < 0) {
        line_free(&rs->line);
        return ED_FAILED;
    }
    /* a step too small for the train: as many mass points as the model can take, at most */
    double nx = floor(rs->stock.length_m / (rs->dx_km * 1000.0) + 0.5);
    if (!rs->nx_given && nx > 10000) {
        ed_fail(err, "", 0, "--dx %g: a step this small gives %.0f mass points along the %g m train (at most "
                "10000; give --nx or a longer step)", rs->dx_km, nx, rs->stock.length_m);
        setup_free(rs);
        return ED_BAD_USAGE;
    }
    if (model_options(rs, sdir, 1, err) != ED_GO_ON) {
        setup_free(rs);
        return ED_FAILED;
    }
    return ED_GO_ON;
}

EdStatus setup_load_stock(RunSetup *rs)
{
    EdError err;
    char sbuf[ED_ERR_FILE];
    const char *sdir;
    EdStatus rc = stock_dir(rs, sbuf, sizeof sbuf, &sdir, &err);
    if (rc == ED_GO_ON && stock_load(&rs->stock, sdir, &err) < 0)
        rc = ED_FAILED;
    if (rc == ED_GO_ON)
        rc = model_options(rs, sdir, 0, &err);
    if (rc == ED_BAD_USAGE)
        fprintf(stderr, "ecodrive: %s\n", err.msg);
    else if (rc != ED_GO_ON)
        setup_print_error(&err);
    return rc;
}

void setup_free(RunSetup *rs)
{
    line_free(&rs->line);
}

EdStatus setup_driver_model(const char *cmd, const char *model, DriverParams *p)
{
    char why[256];
    if (driver_parse(p, model, "", why, sizeof why) < 0) {
        fprintf(stderr, "ecodrive %s: --driver-model: %s\n", cmd, why);
        return ED_BAD_USAGE;
    }
    return ED_GO_ON;
}

int setup_find_station(const Line *l, const char *arg, int *out)
{
    char *end;
    long v = strtol(arg, &end, 10);
    if (*arg && !*end && v >= 0 && v < l->nstations) {
        *out = (int)v;
        return 0;
    }
    int found = -1, n = 0;
    size_t len = strlen(arg);
    for (int i = 0; i < l->nstations; i++) {
        if (strcasecmp(l->stations[i].name, arg) == 0) {
            *out = i;
            return 0;
        }
        if (len > 0 && strncasecmp(l->stations[i].name, arg, len) == 0) {
            found = i;
            n++;
        }
    }
    if (n == 1)
        *out = found;
    return n == 1 ? 0 : n == 0 ? -1 : -2;
}

EdStatus setup_part(const Line *l, const char *cmd, const char *from, const char *to, int *from_st, int *to_st)
{
    *from_st = 0;
    *to_st = l->nstations - 1;
    const char *arg[2] = {from, to}, *opt[2] = {"--from", "--to"};
    int *st[2] = {from_st, to_st};
    for (int k = 0; k < 2; k++) {
        if (!arg[k])
            continue;
        int r = setup_find_station(l, arg[k], st[k]);
        if (r == -1) {
            fprintf(stderr, "ecodrive %s: no station '%s' on %s\n", cmd, arg[k], l->id);
            return ED_BAD_USAGE;
        }
        if (r == -2) {
            fprintf(stderr, "ecodrive %s: %s '%s' is the start of more than one station's name on %s\n", cmd,
                    opt[k], arg[k], l->id);
            return ED_BAD_USAGE;
        }
    }
    /* the origin and the terminus are stops (line_load): only a --from or --to given can fail */
    const char *bad = NULL, *o = NULL, *name = NULL;
    if (!l->stations[*from_st].stop)
        bad = "is a timing point (stop = no), not a stop", o = "--from", name = from;
    else if (!l->stations[*to_st].stop)
        bad = "is a timing point (stop = no), not a stop", o = "--to", name = to;
    else if (*from_st >= *to_st)
        bad = "is not after --from in running order", o = "--to", name = to ? to : l->stations[*to_st].name;
    if (bad) {
        fprintf(stderr, "ecodrive %s: %s '%s' %s\n", cmd, o, name ? name : "", bad);
        return ED_BAD_USAGE;
    }
    return ED_GO_ON;
}
