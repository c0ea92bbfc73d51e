/* dynlib.c — a shared library loaded when a command first needs it, not at every process
 * start: cairo (figures), ICU (look-alike names) and libxml2 (railML) each bring a dozen
 * libraries of their own, which a process that draws nothing, checks no name and reads no XML
 * (most commands: `scores leaderboard`, `run`, …) would map and relocate for nothing: 38 shared
 * objects at start, 12 without them; `ecodrive --version` 13.9 → 4.1 ms (docs/scores.md).
 *
 * A file that calls a library lists the functions (and data) it uses once, as an X-macro,
 * declares the table with DYNLIB_TABLE, loads it with dynlib_load before the first call and
 * calls through DYNLIB_FN (a symbol in one table per file: the indices are the file's) — usually behind a #define per name, so the calls read as the
 * library's own:
 *
 *     #define CAIRO_FUNCS(X) X(cairo_create) X(cairo_destroy) ...
 *     DYNLIB_TABLE(cairo_lib, CAIRO_FUNCS, "libcairo.so.2", "libcairo2", "cairo (figures)");
 *     #define cairo_create DYNLIB_FN(cairo_lib, cairo_create)
 *
 * Names are the library's real symbols after its headers' macros (ICU's uspoof_open is
 * uspoof_open_72), so the type and the looked-up name follow the headers the file was built
 * with.  Not thread-safe for one table: load it from one thread at a time (the URIs' check
 * loads libpq in a thread of its own, src/cli/uri_check.c, and the store is opened after it
 * ends).  The model's own room: it knows no library (the table is the caller's). */
#ifndef ED_DYNLIB_H
#define ED_DYNLIB_H

#include <stddef.h>

typedef struct DynLib {
    const char        *soname;  /* what dlopen is given: "libcairo.so.2" */
    const char        *package; /* the Debian package that has it, for the message */
    const char        *purpose; /* what it is for: "cairo (figures)" */
    const char *const *names;   /* the symbols, in the table's order */
    void             **fns;     /* their addresses, filled by dynlib_load */
    int                n;
    int                state;   /* 0 not tried, 1 loaded, -1 not there */
    char               why[320];
} DynLib;

/* Loads l (once; later calls answer from the first): 0, or -1 with why (n bytes) saying which
 * library or symbol is missing and which package to install. */
int dynlib_load(DynLib *l, char *why, size_t n);

#define DYNLIB_STR_(f) #f
#define DYNLIB_STR(f) DYNLIB_STR_(f)
/* the index of symbol f: f expanded first (ICU's names are macros), then pasted */
#define DYNLIB_PASTE_(f) DYNLIB_IDX_##f
#define DYNLIB_IDX(f) DYNLIB_PASTE_(f)
#define DYNLIB_IDX_(f) DYNLIB_IDX(f),
#define DYNLIB_NAME_(f) DYNLIB_STR(f),
/* the table tab of the symbols LIST names, from soname (package: its Debian package) */
#define DYNLIB_TABLE(tab, LIST, soname, package, purpose)                                                          \
    enum { LIST(DYNLIB_IDX_) tab##_count };                                                                        \
    static const char *const tab##_names[] = {LIST(DYNLIB_NAME_)};                                                 \
    static void *tab##_fns[tab##_count];                                                                           \
    static DynLib tab = {soname, package, purpose, tab##_names, tab##_fns, tab##_count, 0, ""}
/* the symbol f of tab, as the headers declare it (a function to call, or a variable) */
#define DYNLIB_FN(tab, f) (*(__typeof__(f) *)tab##_fns[DYNLIB_IDX(f)])

#endif
