/* dynlib.c — see dynlib.h. */
#include "dynlib.h"

#include <dlfcn.h>
#include <stdio.h>

static void load_now(DynLib *l)
{
    if (l->state == 0) {
        void *h = dlopen(l->soname, RTLD_NOW | RTLD_LOCAL);
        l->state = h ? 1 : -1;
        if (!h)
            snprintf(l->why, sizeof l->why, "cannot load %s (%s: install %s): %.160s", l->purpose, l->soname,
                     l->package, dlerror());
        for (int i = 0; h && i < l->n; i++)
            if (!(l->fns[i] = dlsym(h, l->names[i]))) {
                l->state = -1;
                snprintf(l->why, sizeof l->why, "%s has no %s (too old: install a newer %s)", l->soname, l->names[i],
                         l->package);
                break;
            }
    }
}

static void *load_thread(void *l)
{
    load_now(l);
    return NULL;
}

void dynlib_preload(DynLib *l)
{
    if (l->state == 0 && !l->loading)
        l->loading = pthread_create(&l->thread, NULL, load_thread, l) == 0;
}

void dynlib_wait(DynLib *l)
{
    if (l->loading) {
        pthread_join(l->thread, NULL);
        l->loading = 0;
    }
}

int dynlib_load(DynLib *l, char *why, size_t n)
{
    dynlib_wait(l);
    load_now(l);
    if (l->state < 0 && why && n)
        snprintf(why, n, "%s", l->why);
    return l->state > 0 ? 0 : -1;
}
