/* spoof.c — look-alike driver names through ICU's spoof checker (spoof.h). */
#include "spoof.h"

#include "store_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unicode/uspoof.h>
#include <unicode/uversion.h>

#include "../src/dynlib.h"

/* ICU, loaded when a name is first checked (dynlib.h); its symbols carry the major version
 * (uspoof_open is uspoof_open_72), and so does the library's file name */
#define ICU_FUNCS(X)                                                                                               \
    X(uspoof_open) X(uspoof_close) X(uspoof_setChecks) X(uspoof_setRestrictionLevel) X(uspoof_getSkeletonUTF8)   \
    X(uspoof_checkUTF8) X(u_errorName)
DYNLIB_TABLE(icu, ICU_FUNCS, "libicui18n.so." DYNLIB_STR(U_ICU_VERSION_MAJOR_NUM),
             "libicu" DYNLIB_STR(U_ICU_VERSION_MAJOR_NUM), "ICU's spoof checker (look-alike names)");
#define ICU(f) DYNLIB_FN(icu, f)

typedef struct Known {
    char *name, *skel;
} Known;

struct NameSpoof {
    USpoofChecker *sc, *mixed;
    Known         *v;
    int            n, cap;
};

/* The skeleton of s, malloc'd, NULL on an error. */
static char *skeleton(const USpoofChecker *sc, const char *s)
{
    UErrorCode e = U_ZERO_ERROR;
    int32_t len = ICU(uspoof_getSkeletonUTF8)(sc, 0, s, -1, NULL, 0, &e);
    if (e != U_BUFFER_OVERFLOW_ERROR && U_FAILURE(e))
        return NULL;
    char *out = malloc((size_t)len + 1);
    if (!out)
        return NULL;
    e = U_ZERO_ERROR;
    ICU(uspoof_getSkeletonUTF8)(sc, 0, s, -1, out, len + 1, &e);
    if (U_FAILURE(e)) {
        free(out);
        return NULL;
    }
    return out;
}

int name_spoof_add(NameSpoof *ns, const char *name)
{
    for (int i = 0; i < ns->n; i++)
        if (strcmp(ns->v[i].name, name) == 0)
            return 0;
    Known *k = ed_grow(ns->v, ns->n, &ns->cap, 64, sizeof *ns->v);
    if (!k)
        return -1;
    ns->v = k;
    char *nm = strdup(name), *sk = skeleton(ns->sc, name);
    if (!nm || !sk) {
        free(nm);
        free(sk);
        return -1;
    }
    ns->v[ns->n].name = nm;
    ns->v[ns->n++].skel = sk;
    return 0;
}

int name_spoof_open(NameSpoof **out, Store *st, EdError *err)
{
    *out = NULL;
    char why[400];
    if (dynlib_load(&icu, why, sizeof why) < 0)
        return ed_fail(err, store_path(st), 0, "%s", why);
    NameSpoof *ns = calloc(1, sizeof *ns);
    UErrorCode e = U_ZERO_ERROR;
    if (!ns)
        return ed_fail(err, store_path(st), 0, "out of memory");
    ns->sc = ICU(uspoof_open)(&e);
    UErrorCode e2 = U_ZERO_ERROR;
    ns->mixed = ICU(uspoof_open)(&e2);
    if (U_FAILURE(e) || U_FAILURE(e2)) {
        name_spoof_close(ns);
        return ed_fail(err, store_path(st), 0, "ICU's spoof checker: %s", ICU(u_errorName)(U_FAILURE(e) ? e : e2));
    }
    e = U_ZERO_ERROR;
    ICU(uspoof_setRestrictionLevel)(ns->mixed, USPOOF_HIGHLY_RESTRICTIVE);
    ICU(uspoof_setChecks)(ns->mixed, USPOOF_RESTRICTION_LEVEL, &e);
    /* every distinct driver: a skip-scan over runs_driver */
    DbStmt *q;
    if (db_prepare(store_dbh(st),
                   "WITH RECURSIVE d(driver) AS (SELECT min(driver) FROM runs"
                   " UNION ALL SELECT (SELECT min(driver) FROM runs WHERE driver > d.driver) FROM d WHERE d.driver IS NOT NULL)"
                   " SELECT driver FROM d WHERE driver IS NOT NULL",
                   &q) != 0) {
        name_spoof_close(ns);
        return store_db_fail(st, err, "reading the drivers");
    }
    int rc;
    while ((rc = db_step(q)) == DB_ROW)
        if (db_column_text(q, 0) && name_spoof_add(ns, db_column_text(q, 0)) < 0)
            break;
    db_finalize(q);
    if (rc != DB_DONE) {
        name_spoof_close(ns);
        return ed_fail(err, store_path(st), 0, "reading the drivers' names");
    }
    *out = ns;
    return 0;
}

void name_spoof_close(NameSpoof *ns)
{
    if (!ns)
        return;
    for (int i = 0; i < ns->n; i++) {
        free(ns->v[i].name);
        free(ns->v[i].skel);
    }
    free(ns->v);
    if (ns->sc)
        ICU(uspoof_close)(ns->sc);
    if (ns->mixed)
        ICU(uspoof_close)(ns->mixed);
    free(ns);
}

int name_spoof_check(NameSpoof *ns, const char *name, char *existing, size_t n)
{
    for (int i = 0; i < ns->n; i++)
        if (strcmp(ns->v[i].name, name) == 0)
            return 0; /* a driver already */
    char *sk = skeleton(ns->sc, name);
    if (!sk)
        return -1;
    for (int i = 0; i < ns->n; i++)
        if (strcmp(ns->v[i].skel, sk) == 0) {
            ed_strlcpy(existing, ns->v[i].name, n);
            free(sk);
            return 1;
        }
    free(sk);
    UErrorCode e = U_ZERO_ERROR;
    int32_t r = ICU(uspoof_checkUTF8)(ns->mixed, name, -1, NULL, &e);
    if (U_FAILURE(e))
        return -1;
    if (r & USPOOF_RESTRICTION_LEVEL) {
        snprintf(existing, n, "it mixes scripts (as no one language writes a name)");
        return 2;
    }
    return 0;
}
