/* outdir.c — a directory written whole or not at all (see outdir.h). */
#include "outdir.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* the directory that holds dir, and dir's last name */
static void split_dir(const char *dir, char *parent, size_t np, char *base, size_t nb)
{
    char tmp[ED_ERR_FILE];
    ed_strlcpy(base, ed_dir_base(dir, tmp, sizeof tmp), nb);
    ed_strlcpy(parent, dir, np);
    size_t k = strlen(parent);
    while (k > 1 && parent[k - 1] == '/')
        parent[--k] = '\0';
    char *slash = strrchr(parent, '/');
    if (!slash)
        ed_strlcpy(parent, ".", np);
    else if (slash == parent)
        parent[1] = '\0';
    else
        *slash = '\0';
}

int outdir_begin(OutDir *d, const char *dir, const char *tag, int flags, EdError *err)
{
    memset(d, 0, sizeof *d);
    ed_strlcpy(d->path, dir, sizeof d->path);
    split_dir(dir, d->parent, sizeof d->parent, d->base, sizeof d->base);
    if (ed_mkdir_p(d->parent, 0777) < 0)
        return ed_fail(err, d->parent, 0, "cannot create: %s", strerror(errno));
    char work[ED_ERR_FILE];
    if (snprintf(work, sizeof work, "%s/.%s.%sXXXXXX", d->parent, d->base, tag) >= (int)sizeof work)
        return ed_fail(err, dir, 0, "path too long");
    if (!mkdtemp(work))
        return ed_fail(err, d->parent, 0, "cannot create a directory: %s", strerror(errno));
    ed_strlcpy(d->work, work, sizeof d->work);
    /* mkdtemp makes it 0700: the mode of the directory it replaces, else the umask's */
    struct stat od;
    mode_t um = umask(0);
    umask(um);
    int keep = (flags & OUTDIR_KEEP_MODE) && lstat(dir, &od) == 0 && S_ISDIR(od.st_mode);
    chmod(d->work, keep ? (od.st_mode & 07777) : (0777 & ~um));
    return 0;
}

int outdir_commit(OutDir *d, int flags, void (*clean)(const char *dir), EdError *err)
{
    char old[2 * ED_ERR_FILE + 32] = "";
    int replace = (flags & OUTDIR_REPLACE) != 0;
    if (replace) {
        snprintf(old, sizeof old, "%s/.%s.old-%ld", d->parent, d->base, (long)getpid());
        if (rename(d->path, old) < 0)
            return ed_fail(err, d->path, 0, "cannot replace: %s", strerror(errno));
    }
    if (rename(d->work, d->path) < 0) {
        ed_fail(err, d->path, 0, "cannot write: %s", strerror(errno));
        if (replace)
            rename(old, d->path);
        return -1;
    }
    d->work[0] = '\0';
    if (replace && clean)
        clean(old);
    return 0;
}

void outdir_abort(OutDir *d, void (*clean)(const char *dir))
{
    if (d->work[0] && clean)
        clean(d->work);
    d->work[0] = '\0';
}

void outdir_remove_flat(const char *dir)
{
    DIR *dd = opendir(dir);
    struct dirent *de;
    while (dd && (de = readdir(dd))) {
        char f[ED_ERR_FILE];
        struct stat sb;
        if (strcmp(de->d_name, ".") && strcmp(de->d_name, "..") && ed_path(f, sizeof f, dir, de->d_name) == 0
            && lstat(f, &sb) == 0 && !S_ISDIR(sb.st_mode))
            unlink(f);
    }
    if (dd)
        closedir(dd);
    rmdir(dir);
}
