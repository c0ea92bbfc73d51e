/* fixture.h — a cmocka fixture of one object: made (malloc, then open) before a test and given
 * it as *state, closed and freed after.  Include after <cmocka.h>. */
#ifndef ED_TEST_FIXTURE_H
#define ED_TEST_FIXTURE_H

#include <stdlib.h>

/* *st a new object of size bytes, open(it) having made it (failing the test as it must);
 * 0, or -1 out of memory: a setup's body */
static inline int fixture_new(void **st, size_t size, void (*open)(void *obj))
{
    void *obj = malloc(size);
    if (!obj)
        return -1;
    open(obj);
    *st = obj;
    return 0;
}

/* close(*st), then *st freed; 0: a teardown's body */
static inline int fixture_free(void **st, void (*close)(void *obj))
{
    close(*st);
    free(*st);
    return 0;
}

#endif
