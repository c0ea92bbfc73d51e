/* tmpdir.c — see tmpdir.h. */
#include "tmpdir.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int tmpdir_make(char *dir, size_t n, const char *stem)
{
    const char *tmp = getenv("TMPDIR");
    if (!tmp || tmp[0] != '/' || (size_t)snprintf(dir, n, "%s/ecodrive-%s-XXXXXX", tmp, stem) >= n)
        if ((size_t)snprintf(dir, n, "/tmp/ecodrive-%s-XXXXXX", stem) >= n) {
            errno = ENAMETOOLONG;
            return -1;
        }
    return mkdtemp(dir) ? 0 : -1;
}

void tmpdir_remove(const char *dir)
{
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        char p[4096];
        while ((e = readdir(d)))
            if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0
                && (size_t)snprintf(p, sizeof p, "%s/%s", dir, e->d_name) < sizeof p)
                unlink(p);
        closedir(d);
    }
    rmdir(dir);
}
