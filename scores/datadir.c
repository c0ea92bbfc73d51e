/* datadir.c — the user's data directory (see datadir.h). */
#include "datadir.h"

#include <stdio.h>
#include <stdlib.h>

int ed_data_dir(char *buf, size_t n, const char *sub)
{
    const char *xdg = getenv("XDG_DATA_HOME"), *home = getenv("HOME");
    int w;
    if (xdg && xdg[0] == '/') /* the XDG spec: a relative path is invalid and ignored */
        w = snprintf(buf, n, "%s/ecodrive%s%s", xdg, sub ? "/" : "", sub ? sub : "");
    else if (home && *home)
        w = snprintf(buf, n, "%s/.local/share/ecodrive%s%s", home, sub ? "/" : "", sub ? sub : "");
    else
        return -1;
    return w < 0 || (size_t)w >= n ? -2 : 0;
}
