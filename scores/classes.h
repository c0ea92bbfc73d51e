/* classes.h — named classes of trainees (issue 27): a trainer's own grouping of drivers, kept in
 * the store's table `classes (class, driver)`, made when the first class is (like `store_policy`
 * and `deleted_runs`: no part of the schema version, of `scores hash` or of a run's checksum, and
 * not copied by import — a class is the receiving desk's, not the laptop's).  A class and a
 * driver are names in their stored form (text_name_normalize).  `--class C` on leaderboard,
 * history, report and coach takes the drivers of C (classes_drivers); the report and its
 * class trend then count them alone. */
#ifndef ED_CLASSES_H
#define ED_CLASSES_H

#include "store.h"

#define STORE_CLASSES_TABLE "classes"

/* Add drivers[0..n-1] to class klass (made when new); *added: how many were not in it yet.
 * 0, or -1 with err (nothing added). */
int classes_add(Store *st, const char *klass, const char *const *drivers, int n, long *added, EdError *err);

/* Remove drivers[0..n-1] from klass, or (n == 0) the whole class; *removed: the members that went.
 * 0, or -1 with err. */
int classes_remove(Store *st, const char *klass, const char *const *drivers, int n, long *removed, EdError *err);

/* One member of a class, with the runs the store has of that driver. */
typedef struct StoreClassMember {
    char klass[STORE_DRIVER_MAX];
    char driver[STORE_DRIVER_MAX];
    long runs;
} StoreClassMember;

/* The members of klass (NULL: of every class), by class then driver, into *out (malloc'd).
 * No class table yet: none.  0, or -1 with err. */
int classes_list(Store *st, const char *klass, StoreClassMember **out, int *n, EdError *err);

/* The drivers of klass, sorted, into *drivers (malloc'd, *n of them; 0 when the class does not
 * exist).  0, or -1 with err. */
int classes_drivers(Store *st, const char *klass, char (**drivers)[STORE_DRIVER_MAX], int *n, EdError *err);

/* 1 when driver is one of drivers[0..n-1] (sorted, as classes_drivers gives them). */
int classes_has(char (*drivers)[STORE_DRIVER_MAX], int n, const char *driver);

/* A driver renamed (scores rename-driver): its memberships follow.  0, or -1 with err. */
int classes_rename(Store *st, const char *old_name, const char *new_name, EdError *err);
/* Every class of src into dst (a backup: `scores export --to`), inside the caller's
 * transactions: nothing when src has none.  0, or -1 (the store's error). */
int classes_copy(Store *src, Store *dst);

#endif
