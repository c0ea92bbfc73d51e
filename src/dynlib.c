/* dynlib.c — see dynlib.h. */
#include "dynlib.h"

#include <dlfcn.h>
#include <stdio.h>

int dynlib_load(DynLib *l, char *why, size_t n)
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
    if (l->state < 0 && why && n)
        snprintf(why, n, "%s", l->why);
    return l->state > 0 ? 0 : -1;
}
