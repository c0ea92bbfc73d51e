/* desk_stats.h — the desk's arithmetic over a listing of runs (issue 27): runs fall into groups
 * as the leaderboard ranks them (line content × stock content × model options × policy), and
 * best, mean and trend are taken within one group only, never across: a private policy's 1000
 * points, a --dx 0.5 run or a part run is another group, shown with its label, not a "best". */
#ifndef ED_DESK_STATS_H
#define ED_DESK_STATS_H

#include "report.h"
#include "store.h"

typedef struct DeskGroup {
    char        label[16];     /* "g1", "g2", … in order of first appearance */
    char        line_id[STORE_NAME_MAX], line_hash[17], stock_id[STORE_NAME_MAX], stock_hash[17];
    char        policy_hash[17];
    const char *options;       /* the first run's text (not owned: the listing's) */
    int         runs, finished; /* finished = counted: finished and scored */
    double      best, mean;    /* NAN when no finished run */
    ReportTrend trend;         /* over the group's finished runs */
} DeskGroup;

/* Group v[0..n-1]: *out (malloc'd, *ng groups), group[i] the index of run i's group (group may be
 * NULL).  0, or -1 out of memory. */
int desk_groups(const RunRecord *v, int n, DeskGroup **out, int *ng, int *group);

/* 1 when r is in the group of key (line hash, stock hash, options text, policy hash). */
int desk_same_group(const RunRecord *r, const char *line_hash, const char *stock_hash, const char *options,
                    const char *policy_hash);

/* The group a history's trend line is of: with lb (the leaderboard's default group, --line) the
 * group equal to it when it has finished runs, else the group with most finished runs (the first
 * of equals); -1 when ng is 0. */
int desk_main_group(const DeskGroup *g, int ng, const StoreGroup *lb);

/* A driver's history in groups (scores history): g[0..ng-1] and of[i] (run i's group) as
 * desk_groups, main its trend line's group (desk_main_group, lb as there; -1 without runs) and
 * trend that group's trend (the trend of no runs when main is -1).  0, or -1 out of memory
 * (nothing to free); desk_history_free frees g and of. */
typedef struct DeskHistory {
    DeskGroup  *g;
    int         ng, *of, main;
    ReportTrend trend;
} DeskHistory;
int  desk_history(const RunRecord *v, int n, const StoreGroup *lb, DeskHistory *h);
void desk_history_free(DeskHistory *h);

/* The lines of a listing v[0..n-1] ordered by driver (scores desk): *lines (malloc'd, n of
 * them at most, pointing into v) each line id once in id order, *nl of them, and *ndrivers the
 * drivers.  0, or -1 out of memory (*lines NULL). */
int desk_lines(const RunRecord *v, int n, const char ***lines, int *nl, int *ndrivers);

/* The class's trend: the mean of the per-driver trends that exist (TREND_OK), over *ndrivers of them;
 * NAN when none. */
double desk_class_trend(const ReportTrend *per_driver, int n, int *ndrivers);

/* A report's statistics over runs added one at a time (the report streams): runs, finished
 * (counted: finished and scored), best, sum of scores, bonus and penalty totals, and the
 * finished runs' dates and scores for the trend.  start, add (0, or -1 out of memory), the
 * trend over what was added, free. */
typedef struct DeskStats {
    int     others;         /* runs of other groups: shown, not counted (issue 27) */
    int     runs, finished;
    double  best, sum, bonus, penalty;
    char  (*dates)[32];     /* the finished runs' dates and scores, for the trend */
    double *scores;
    int     cap;
} DeskStats;
void desk_stats_start(DeskStats *s);
/* What desk_stats_add takes of a run, so that stats over runs read elsewhere (a worker
 * thread's, scores/report_walk.c) add up here in the listing's order, the same sums. */
typedef struct DeskStatsValues {
    char   date[32];
    double score, bonus, penalty;
    int    counted;
} DeskStatsValues;
void desk_stats_values(const RunRecord *r, DeskStatsValues *v);
int  desk_stats_add_values(DeskStats *s, const DeskStatsValues *v);
int  desk_stats_add(DeskStats *s, const RunRecord *r);
void desk_stats_trend(const DeskStats *s, ReportTrend *tr);
void desk_stats_free(DeskStats *s);

#endif
