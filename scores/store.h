/* store.h — the score store: every recorded run in one SQLite file, or in one
 * database on a PostgreSQL server (a path that is a postgresql:// or postgres://
 * URI; scores/db.h, the one SQL interface both back-ends sit under).
 *
 * One Store is one open connection (SQLite: WAL mode, foreign keys on, busy timeout
 * 10 s); pass it to every call, nothing is global.  Each run is written in one
 * transaction (BEGIN IMMEDIATE), so a crash leaves it whole or absent and several
 * processes can record into the same file at once.  All SQL is prepared with bound
 * parameters; no text from a run or from an imported file is ever executed.
 *
 * Where the store lives: `--db FILE`, else $ECODRIVE_DB, else
 * $XDG_DATA_HOME/ecodrive/scores.db, else ~/.local/share/ecodrive/scores.db
 * (store_default_path).  Schema: scores/schema.c, documented in the README.
 */
#ifndef ED_STORE_H
#define ED_STORE_H

#include "../src/err.h"
#include "../src/sim.h"

#include <stddef.h>

#define STORE_ID_LEN     32  /* hex digits of a run id (128 random bits) */
#define STORE_DRIVER_MAX 256 /* bytes of a driver name, UTF-8, NUL included */
#define STORE_NAME_MAX   128

typedef struct Store Store;
struct sqlite3;

/* How the run was driven (stored as the text of text_mode_name). */
typedef enum { MODE_CAB, MODE_SCRIPT, MODE_DRIVER_MODEL, MODE_REPLAY, MODE_OPTIMIZER } RunMode;

/* How the run ended: finished at the terminus, given up by the driver (the cab's
 * quit), stalled on a grade, or stopped short (the controller made no progress, e.g.
 * a script `0,0`).  Only finished runs are ranked. */
/* RUN_OVERRAN: reached the end of the line but passed the terminus (a stop) without stopping
 * (issue 27): the whole line was driven, so fuel is judged and the missed stop counted, but the
 * run is not finished and never ranked. */
typedef enum { RUN_FINISHED, RUN_ABORTED, RUN_STALLED, RUN_STOPPED_SHORT, RUN_OVERRAN } RunStatus;

/* One timing point (stations.csv row idx >= 1). Times are seconds after midnight;
 * NAN where not reached / not applicable. */
typedef struct RunTiming {
    int    idx;
    char   station[STORE_NAME_MAX];
    double km;
    int    stop;          /* 1 scheduled stop, 0 timing point passed */
    double scheduled_s;   /* arrive for stops, depart for passing points */
    double actual_s;
    double delay_s;       /* positive = late */
    int    reached, stopped;
    double stop_error_m;  /* positive = beyond the station's km */
} RunTiming;

typedef struct RunEvent {
    SimEventKind kind;
    int    station;       /* -1 none */
    double km, time_s, value, value2;   /* as SimEvent */
} RunEvent;

/* The score and every part of it (score.h computes them). Points; penalties are
 * positive numbers that are subtracted. */
typedef struct ScoreParts {
    double score;              /* base + fuel_bonus − the sum of the penalties */
    char   ref_kind[16];       /* "plan", "best-run", "coast-driver", "none" */
    double ref_fuel_l;         /* NAN when none */
    double fuel_bonus, fuel_penalty, late_penalty, early_penalty, overspeed_penalty;
    double braking_penalty, stop_penalty, missed_penalty, unreached_penalty;
    double unfinished_penalty; /* [finish]: a run that did not reach the terminus (NAN in a v2 run) */
    char   policy_hash[17];    /* FNV-1a 64 of the policy's canonical text (ScorePolicy.json) */
    /* not stored, set by score_run (NAN / 0 when read back): */
    double fuel_pct;           /* fuel over the reference, % (negative = under); NAN when not judged */
    int    fuel_capped;        /* 1 when the fuel penalty or bonus was cut at its maximum */
} ScoreParts;

/* Everything kept about one run.  timing, events and trace are owned by the
 * record (record_free); a record from store_get_run likewise. */
typedef struct RunRecord {
    char      id[STORE_ID_LEN + 1];
    char      driver[STORE_DRIVER_MAX];
    char      line_id[STORE_NAME_MAX], line_hash[17];
    char      stock_id[STORE_NAME_MAX], stock_hash[17];
    char      date[32];          /* ISO 8601 UTC with milliseconds */
    RunMode   mode;
    RunStatus status;
    double    time_s, distance_km, fuel_l, fuel_l_per_km, co2_kg, cost;
    double    delay_s;           /* at the terminus, NAN when not reached */
    int       on_time;           /* finished, every timing point reached within the policy's
                                    late tolerance, no missed stop (set by score_run) */
    int       overspeed_events, decel_events, late_events, missed_stops;
    double    overspeed_kmh_km;
    ScoreParts parts;            /* score NAN until scored */
    char      *options;          /* the model options, canonical JSON (record_options_json); owned,
                                    NULL when unknown */
    char      *policy;           /* the policy's values, canonical JSON (ScorePolicy.json); owned,
                                    NULL when unknown (a v2 run) or not read (lists) */
    RunTiming *timing;  int ntiming;
    RunEvent  *events;  int nevents;
    unsigned char *trace; size_t trace_len; /* STORE_TRACE_FORMAT records */
    unsigned char *advice; size_t advice_len; /* STORE_ADVICE_FORMAT records: what the cab's
                                                 advisory showed (v5); NULL when none */
} RunRecord;

/* ---- what the cab's live advisory showed (v5) ----
 * The cab records its advisory (the band's middle and the control it asks) each time the train
 * enters a distance step or the advice changes: one 9-byte little-endian record, u32 metres,
 * u16 the band's middle in 0.01 km/h (0xffff: no advice), i16 the control × 100, u8 its kind
 * (ui/cab.h's CabAdviceKind: 0 none, 1 the plan's or re-plan's, 2 brake to the stop, 3 hold,
 * 4 depart).  After a re-plan that is the re-plan's, not the plan the run is judged by; coach
 * judges adherence against it (docs/coach.md).  ~20 KB for 200 km at dx 0.1 km. */
#define STORE_ADVICE_FORMAT "mtnk9"
#define STORE_ADVICE_REC    9
typedef struct RunAdvice {
    unsigned char *buf;
    size_t len, cap;
    int    failed;            /* out of memory: dropped (the run is recorded without it) */
    double last_km;           /* the last record's, to record one a distance step */
    int    last_kind;
    double last_notch;
} RunAdvice;
/* Append what the advisory shows at km (target NAN: none); one record a dx_km step unless the
 * kind or control changed.  Never fails the run (a buffer that cannot grow is dropped). */
void trace_codec_advice_note(RunAdvice *a, double km, double dx_km, int kind, double target_kmh, double notch);
void trace_codec_advice_free(RunAdvice *a);
/* Decode record i.  Returns 0, or -1 out of range; *target_kmh NAN when no advice. */
int  trace_codec_advice_get(const unsigned char *buf, size_t len, size_t i, double *km, double *target_kmh, double *notch,
                      int *kind);

/* ---- the compact trace ----
 * Per distance step one 12-byte little-endian record: u32 km·1000 (m), u32 time
 * since departure ·10 (ds), u16 speed ·100 (km/h), i16 notch ·100.  ~24 KB for
 * 200 km at Δx = 0.1 km. */
#define STORE_TRACE_FORMAT "kmtsn12"
#define STORE_TRACE_REC    12
/* The largest trace a store accepts on import and in a pending file: 16 MiB,
 * 1.4 million steps (140 000 km at dx = 0.1 km). */
#define STORE_TRACE_MAX    (16 * 1024 * 1024)

typedef struct RunTrace {
    unsigned char *buf;
    size_t len, cap;
    int    failed;            /* out of memory: the trace is dropped, the run is not */
    const RunAdvice *advice;  /* what the cab's advisory showed along the run (NULL none): copied
                                 into the record (record_from_sim) */
} RunTrace;

/* A SimRowFn: append row to the RunTrace ctx (zero-initialise it first).
 * Always returns 0 (a trace that cannot grow is dropped, the run goes on). */
int  trace_codec_row(void *ctx, const Sim *sim, const SimRow *row);
void trace_codec_free(RunTrace *t);
/* Decode record i of a trace blob. Returns 0, or -1 when i is out of range. */
int  trace_codec_get(const unsigned char *buf, size_t len, size_t i, double *km, double *time_s,
                     double *speed_kmh, double *notch);

/* ---- records ---- */

/* The model options a run was made with, as one canonical JSON text (docs/formats.md `options`):
 * {"dx_km":0.1,"nx":1,"effects":{"curve":{"formula":"r8","scale":1},…}} — effects in the
 * registry's order, parameters in their definition's order, named choices as names,
 * numbers in the shortest form that reads back exactly.  nx is the number of mass
 * points the model used.  Returns a malloc'd string, NULL when out of memory. */
char *record_options_json(double dx_km, int nx, const EffectSet *effects);

/* (an options text's short key: hash_options, hash.h; the options of v2 runs, stored before
 * options were recorded: SCHEMA_OPTIONS_V2, schema.h) */

/* The shortest %.*g form of v that reads back exactly into buf (at least 32 bytes). */
void record_fmt_exact(char *buf, size_t n, double v);

/* Fill r from a finished (or stopped) simulation: a new random id, the date now,
 * the figures of report_totals, timing points, events, and trace (may be NULL; its
 * buffer is moved into r and t is emptied).  driver is copied (at most
 * STORE_DRIVER_MAX−1 bytes, must be valid UTF-8, not empty).  The score is
 * left NAN and on_time 0 (score_run fills both).
 * Returns 0, or -1 with err (bad driver name, out of memory) and r empty. */
int record_from_sim(RunRecord *r, const Sim *sim, const char *driver, RunMode mode,
                          RunStatus status, RunTrace *t, EdError *err);

/* A record of a part of the line (issue 15's practice: `drive --from F --to T`, the run put at
 * rest at station from at its departure, ending at stop to): only the part's timing points
 * (from+1 … to), the distance and time from from's km and departure, delay_s at to, and
 * `"part":{"from":F,"to":T}` (stations.csv rows, 0 = the origin) at the end of the options, so
 * that a part never ranks with whole-line runs nor with another part.  r is sim's record
 * (record_from_sim); the part's figures are report_totals_part's.  Returns 0, or -1 with
 * err (out of memory; r is left whole). */
int record_part(RunRecord *r, const Sim *sim, int from, int to, EdError *err);

/* The part a run's options name (record_part's `"part":{"from":F,"to":T}` at their end):
 * 1 with *from, *to; 0 (a whole-line run: *from 0, *to nstations - 1) when they name none or
 * it does not fit the line's nstations stations. */
int record_options_part(const char *options, int nstations, int *from, int *to);

/* The status a simulation ended in: finished, stalled, or (stopped short) aborted. */
RunStatus record_status_from_sim(const Sim *sim);

/* Free what a record owns; the record is zeroed. NULL is accepted. */
void record_free(RunRecord *r);

const char *text_mode_name(RunMode m);     /* "cab", "script", "driver-model", "replay", "optimizer" */
const char *text_status_name(RunStatus s); /* "finished", "aborted", "stalled", "stopped_short", "overran" */
int text_mode_parse(const char *s, RunMode *m);       /* 0 or -1 */
int text_status_parse(const char *s, RunStatus *st);  /* 0 or -1 */

/* The SimEventKind named s (sim_event_name). Returns 0 or -1. */
int text_event_parse(const char *s, SimEventKind *k);

/* 1 when s is well-formed UTF-8 with no character text_name_check refuses. */
int text_name_ok(const char *s);

/* Check s, a name or any text the store keeps: well-formed UTF-8 (no overlong form,
 * surrogate or code point above U+10FFFF) and none of the characters that show as
 * nothing or reorder what follows — C0/C1 controls and DEL, zero-width and other
 * invisible format characters (U+00AD, U+034F, U+061C, U+115F/U+1160, U+17B4/5,
 * U+180B–U+180F, U+200B–U+200F, U+2028–U+202E, U+2060–U+206F, U+3164, U+FE00–U+FE0F,
 * U+FEFF, U+FFA0, U+FFF9–U+FFFB, U+E0000–U+E0FFF), among them every bidi control.
 * Returns 0, or -1 with why = "U+202E (right-to-left override) at character 1". */
int text_name_check(const char *s, char *why, size_t whyn);

/* A driver name in its one stored form: checked (text_name_check), NFC
 * (libunistring), every space character (U+0020, U+00A0, U+2000–U+200A, …) made
 * U+0020, trimmed, runs of spaces folded to one.  So "Ana", " Ana" and "Ana "
 * are one driver, and NFC and NFD "Çelik" one.  Writes out[n] (n ≤ STORE_DRIVER_MAX);
 * returns 0, or -1 with why (a refused character, empty, too long). */
int text_name_normalize(const char *s, char *out, size_t n, char *why, size_t whyn);

/* Migrations of stored keys (rekey.c), best effort where a store is opened:
 * rekey_migrate_names gives every stored driver name its normal form
 * (text_name_normalize; pending_open_and_drain calls it); a name the check refuses is
 * kept as it is.  Once done, the store is marked (schema.h, SCHEMA_MARK_NAMES) and later
 * openings read the mark alone; rekey_unmark_names takes it away (a copy of another store's
 * rows: backup_copy_to), 0 or -1.  rekey_hashes moves the runs stored under a line's or a
 * stock's legacy hash (Line.legacy_hash: its raw bytes, what ecodrive stored
 * before content hashes) to its content hash (Line.hash); a command that loads a
 * line and opens the store calls it.  *renamed / *moved: runs changed.  Each writes
 * one transaction, only when a run changes.  Return 0, or -1 with err (nothing changed). */
int rekey_migrate_names(Store *st, long *renamed, EdError *err);
int rekey_unmark_names(Store *st);
int rekey_hashes(Store *st, unsigned long long line_hash, unsigned long long line_legacy,
                       unsigned long long stock_hash, unsigned long long stock_legacy, long *moved, EdError *err);

/* 32 hex digits from the system's random source into out[33]. Returns 0 or -1. */
int text_new_id(char out[STORE_ID_LEN + 1]);

/* 64-bit content hash as 16 lower-case hex digits. */
void text_hash_hex(unsigned long long h, char out[17]);

/* ---- the store ---- */

/* The default store path into buf (see the top of this file); creates the
 * directory of the XDG/home default when missing. Returns 0 or -1 with err. */
int store_default_path(char *buf, size_t n, EdError *err);

/* Open (creating when missing) and migrate the store at path: an SQLite file, or the
 * server a postgresql:// or postgres:// URI names (its database must exist; its tables are
 * made when missing; a server that cannot be reached is an error here).  Pending runs are
 * not drained here: pending_open_and_drain (pending.h) opens and drains.
 * Returns 0 with *out set, or -1 with err and *out NULL.  Close with store_close. */
int store_open(Store **out, const char *path, EdError *err);

/* store_open for a scratch store of the process's own, thrown away when used (pending.c's
 * checks): the same schema and checks, without the write-ahead log or syncs to the disk. */
int store_open_scratch(Store **out, const char *path, EdError *err);
/* Open the store at path read-only, for a command that only reads: never creates it, never
 * writes it or its journal, no migration (a store of an older schema is an error saying it
 * must be migrated); where SQLite cannot set up its WAL index (a full disk, read-only media)
 * and the write-ahead log is empty, the file is read as immutable.  No run can be added.
 * Returns 0 with *out set, or with err and *out NULL: -2 when the file reads but cannot be
 * used without writing (an older schema, a full log without its index), -1 on any other
 * failure (missing, not a store, damaged).  Close with store_close. */
int store_open_readonly(Store **out, const char *path, EdError *err);
void store_close(Store *st);   /* NULL accepted */

/* 1 when run `id` (full id) is in the store, 0 when not, -1 on error. */
int store_has_run(Store *st, const char *id);

/* The content hash of the store: FNV-1a 64 over a canonical dump of every row
 * of runs (by id), timing (by run_id, idx) and events (by run_id, seq), each
 * value with its type (NULL, integer, real as %.17g, text and blob with their
 * length), the schema version first.  Equal stores give equal hashes whatever
 * their page layout.  Returns 0 with out[17], or -1 with err. */
int store_content_hash(Store *st, char out[17], EdError *err);

/* (a run's checksum: hash_run_checksum, hash.h) */

/* The SQLite connection (for the tests and the plan cache); NULL for a store on a server. */
struct sqlite3 *store_db(Store *st);
/* 1 when path names a store on a PostgreSQL server (postgresql://… or postgres://…). */
int store_path_is_server(const char *path);
/* A server's URI without its password (user:PASSWORD@, password=…), as messages and pending
 * files name the store.  0, or -1 when it does not fit in n. */
int store_server_name(const char *uri, char *out, size_t n);
/* A server URI checked without connecting (db_uri_check: syntax, parameters and their
 * values, service=, the database named once); 0 for a file path.  0, or -1 with why. */
int store_uri_check(const char *uri, char *why, size_t n);
const char *store_path(const Store *st);

/* Write r (whole: run, timing points, events) in one transaction.
 * Returns 0, or -1 with err (duplicate id, I/O error, busy past the timeout);
 * on failure nothing of the run is stored. */
int store_add_run(Store *st, const RunRecord *r, EdError *err);

/* How long a writer of this process waits for an SQLite store's write lock now, ms: the
 * whole STORE_LOCK_WAIT_MS, or STORE_LOCK_AGAIN_MS after a wait ran out (a holder that
 * stopped) until a write gets the lock again (scores/store.c says the bound). */
#define STORE_LOCK_WAIT_MS  3000
#define STORE_LOCK_AGAIN_MS 200
int store_lock_wait_ms(void);

/* Read run `id` (full id, or a unique prefix of at least 6 hex digits) with its
 * timing points, events and trace.  Returns 1 found, 0 not found (or an ambiguous
 * prefix: err says which), -1 error with err. */
int store_get_run(Store *st, const char *id, RunRecord *r, EdError *err);

/* Best fuel (l) of an on-time finished run on this line hash and stock hash,
 * NAN when none. Returns 0 or -1 with err. */
int store_best_on_time_fuel(Store *st, const char *line_hash, const char *stock_hash, double *fuel_l,
                            EdError *err);

/* Counts of runs, timing rows and event rows (tests, import summary). */
int store_counts(Store *st, long *runs, long *timing, long *events, EdError *err);

/* Check the store: PRAGMA integrity_check, every run whole (its stored n_timing /
 * n_events match its rows, no rows without a run), and every run's checksum (its
 * row, timing points and events hashed again, hash_run_checksum) equal to the one
 * stored when it was written.  Returns 0 when sound, 1 with what is wrong in err
 * (the first bad runs named), -1 when it cannot be checked (err). */
int check_store(Store *st, EdError *err);

/* Every problem of the store, each given to fn (run id or NULL for the file, what: "file",
 * "rows", "orphan rows", "checksum", "date", "reference", "duplicate"; why: a sentence): the
 * file's integrity (SQLite), every run whole, its checksum, a plausible date
 * (check_date_plausible), with check_refs its plan reference against the plan for its line,
 * stock and options computed here from the line and stock on this machine (ref_check.h; a
 * run whose line is not here is counted in *unverified_refs), and runs whose recorded content
 * is another run's under a new id (a copy).  fn returns 0 to go on.  Returns 0 with
 * *nproblems (0: sound), or -1 with err when the store cannot be checked. */
typedef int (*StoreProblemFn)(void *ctx, const char *run, const char *what, const char *why);
typedef struct StoreCheckOpts {
    int    check_refs;  /* 1: plan each distinct line/stock/options and compare the references */
    long   now;         /* the time dates are judged against (0: now) */
} StoreCheckOpts;
int check_each(Store *st, const StoreCheckOpts *o, StoreProblemFn fn, void *ctx, long *nproblems,
                     long *unverified_refs, EdError *err);

/* A stored date a run may have: a time that exists, no more than STORE_CLOCK_AHEAD_S after now
 * and not before STORE_EPOCH_S.  0, or -1 with why ("… is 3 days in the future (…)"). */
#define STORE_CLOCK_AHEAD_S 300.0          /* 5 min */
#define STORE_EPOCH_S       1577836800.0   /* 2020-01-01T00:00:00Z */
int check_date_plausible(const char *date, long now, char *why, size_t n);

/* Merge the store at other_path into st.  other is opened read-only and untrusted:
 * integrity_check must pass, its schema must be exactly the current one
 * (schema_check), every value is checked (ids hex, names UTF-8, mode/status known,
 * counts matching the rows), and rows are copied with bound parameters in one
 * transaction — a bad file imports nothing.  Runs whose id is already present are
 * skipped (so importing twice adds nothing).  Returns 0 with *added and *skipped,
 * or -1 with err. */
int import_store(Store *st, const char *other_path, long *added, long *skipped, EdError *err);

/* import_store with options and every count (issue 27).  undelete: a run deleted here
 * (remembered in SCHEMA_DELETED_TABLE by desk_delete_run) is imported again (and forgotten as
 * deleted), else skipped and counted.  check_refs: a run scored against the plan must carry the
 * plan for its line, stock and options computed (or cached) here, when that line and stock are
 * on this machine (ref_check.h); else the file is refused naming the run.  A run whose recorded
 * content is another run's here (same driver and date, figures and trace) under a new id is
 * refused as a copy. */
typedef struct StoreImportOpts {
    int undelete, check_refs;
    int all_or_nothing;       /* 1: a run with a date that cannot be refuses the whole file; 0: that
                                 run is refused (named in res->refused), the sound ones imported */
    int new_driver;           /* 1: a new driver's name that looks like an existing driver's (UTS #39
                                 skeleton, spoof.h) or mixes scripts is taken; 0: refuses the file */
} StoreImportOpts;
#define STORE_IMPORT_NAMED 8
typedef struct StoreImportResult {
    long added, skipped;      /* new runs; runs already present */
    long deleted_skipped;     /* runs deleted here, not brought back */
    long undeleted;           /* of added: deleted here before (undelete) */
    long refs_checked;        /* plan references compared with the plan here */
    long refs_unchecked;      /* plan references whose line or stock is not here */
    long rejudged;            /* of added: re-judged under the store's policy (desk.h) */
    long nrefused;            /* runs refused alone (a date that cannot be: check_date_plausible) */
    char refused[STORE_IMPORT_NAMED][320]; /* the first of them: "run 2 (in file order, id …): date … is 3 days in the future (…)" */
} StoreImportResult;
int import_store_ex(Store *st, const char *other_path, const StoreImportOpts *o, StoreImportResult *res,
                    EdError *err);

/* Copy every run of src (its rows, timing points, events, past judgements, each value with its
 * type; and the store's policy and deleted runs) into dest, a new SQLite file or an empty store
 * on a server, in one snapshot and one transaction: `scores hash` equal on both sides (backup,
 * restore, depot <-> laptop).  A file is written under a temporary name and renamed when whole;
 * dest existing (a file) or holding runs (a server) is refused.  On failure nothing is left
 * behind.  0 with *runs, or -1 with err. */
int backup_copy_to(Store *src, const char *dest, long *runs, EdError *err);

/* The table a store remembers its deleted runs in (id, checksum, date deleted), created by the
 * first deletion, no part of the schema version nor of the content hash: SCHEMA_DELETED_TABLE
 * (schema.h). */

/* ---- queries ----
 * Lists of runs come back as RunRecord arrays without timing, events or trace
 * (ntiming/nevents still say how many are stored).  Free with record_free_all. */

/* What a leaderboard compares: runs on the same line content, stock content, model
 * options (canonical text) and policy (hash). */
typedef struct StoreGroup {
    const char *line_hash, *stock_hash, *options, *policy_hash;
} StoreGroup;

/* The leaderboard: the best finished run of each driver in group g (highest score,
 * then least fuel), best first.  Uses the runs_rank index, one seek per driver.
 * Returns 0 with *out (may be NULL when *n is 0), or -1 with err. */
int store_leaderboard(Store *st, const StoreGroup *g, RunRecord **out, int *n, EdError *err);

/* The runs on g's line and stock that g's leaderboard does not rank (*others: unfinished, or
 * in another group of options or policy) and, of them, the unfinished ones, counted on the
 * ranking index (issue 27: no run is read).  0, or -1 with err. */
int check_count_not_ranked(Store *st, const StoreGroup *g, long *others, long *unfinished, EdError *err);

/* The groups present on a line hash and stock hash: each options text and policy
 * hash with its counts of finished runs and of all runs, most finished runs first. */
typedef struct StoreGroupCount {
    char *options;            /* owned */
    char  policy_hash[17];
    long  finished, runs;
} StoreGroupCount;
int  store_groups(Store *st, const char *line_hash, const char *stock_hash, StoreGroupCount **out, int *n,
                  EdError *err);
void store_groups_free(StoreGroupCount *g, int n);

/* Runs filtered by driver, line hash and stock hash, and dates (NULL = any), in the
 * order they were driven (date), grouped by driver first when by_driver.  Only the
 * conditions given are in the SQL, so the indexes serve them: runs_driver (driver, date)
 * with --driver and a date range, runs_rank (line_hash, stock_hash, …) with a line.
 * (The date bounds: StoreDates below.) */
typedef struct StoreFilter {
    const char *driver, *line_hash, *stock_hash;
    int by_driver;
    int with_policy;          /* 1: read each run's policy text too */
    const char *klass;        /* the drivers of this class (classes.h) only; NULL: any */
} StoreFilter;
int store_list_runs(Store *st, const StoreFilter *f, RunRecord **out, int *n, EdError *err);

/* The date bounds of a listing (iso_date_bound's text; NULL = open): since <= date < until. */
typedef struct StoreDates {
    const char *since, *until;
} StoreDates;
/* store_list_runs within dates d (NULL: any date). */
int store_list_runs_dated(Store *st, const StoreFilter *f, const StoreDates *d, RunRecord **out, int *n,
                          EdError *err);

/* Call fn for every run that f and d select (driver, line hash, stock hash, date bounds: d
 * may be NULL; by_driver orders by driver first), in the order store_list_runs gives, one run in memory at a time
 * (read in full: timing points, events, trace), inside one read transaction (a
 * consistent snapshot while others write).  fn returns 0 to go on, else it stops the
 * walk and that value is returned.  Returns 0, fn's value, or -1 with err. */
typedef int (*StoreRunFn)(void *ctx, const RunRecord *r);
int store_each_run(Store *st, const StoreFilter *f, const StoreDates *d, StoreRunFn fn, void *ctx, EdError *err);

/* The same walk, pulled: store_walk_start lists the runs f and d select (store_list_runs'
 * order) inside one read transaction (a consistent snapshot), store_walk_next reads the next
 * one in full (timing points, events, trace) into r (free it with record_free): 1, 0
 * at the end, -1 with err; the three statements it reads with are prepared once for the whole
 * walk.  store_walk_end ends the transaction (call it once, also after an error). */
typedef struct StoreWalk StoreWalk;
int  store_walk_start(Store *st, const StoreFilter *f, const StoreDates *d, StoreWalk **w, EdError *err);
/* store_walk_start, each run's events only those of the kinds events_only has (bits
 * 1u << SimEventKind; nevents then how many of them; 0: every event). */
int  store_walk_start_kinds(Store *st, const StoreFilter *f, const StoreDates *d, unsigned events_only, StoreWalk **w,
                            EdError *err);
int  store_walk_count(const StoreWalk *w); /* how many runs the walk has */
int  store_walk_next(StoreWalk *w, RunRecord *r, EdError *err);
void store_walk_end(StoreWalk *w);
/* The walk of store_walk_start and n twins: each twin a walk of its own over the same runs on
 * its own read-only connection with the same snapshot (for n threads, one each; a twin's end
 * before its first walk's).  0, 1 when it cannot be (a server, a store busy or not writable
 * here, one driver or none, anything failing on the way: nothing open, use store_walk_start),
 * -1 out of memory (err). */
int  store_walk_start_twins(Store *st, const StoreFilter *f, const StoreDates *d, unsigned events_only, int n,
                            StoreWalk **w, StoreWalk **twins, EdError *err);
/* A twin's map of the file filled at once (from the thread that walks it; store.c's
 * store_populate says why). */
void store_walk_fill(StoreWalk *w);
/* Run i of the listing into r (as store_walk_next: 1, 0 past the end, -1 with err). */
int  store_walk_read_at(StoreWalk *w, int i, RunRecord *r, EdError *err);
/* A listing by driver: how many drivers, and where each one's runs begin (*starts). */
int  store_walk_drivers(const StoreWalk *w, const int **starts);
/* Driver k's runs: store_walk_read_at's i from *from to *to (a twin lists them here, in the
 * listing's order).  0 or -1 (err). */
int  store_walk_driver(StoreWalk *w, int k, int *from, int *to, EdError *err);

/* The ids of the runs store_list_runs_dated would list, in its order, into *ids (malloc'd,
 * n × 33 bytes): what a command that reads one full run at a time walks.  0 or -1 with err. */
int store_list_ids(Store *st, const StoreFilter *f, const StoreDates *d, char (**ids)[STORE_ID_LEN + 1], int *n,
                   EdError *err);

void record_free_all(RunRecord *r, int n);

/* Sum of a run's penalties (points). */
double record_penalties(const ScoreParts *p);

#endif
