/* outfile.c — a file written whole or not at all, and only where a file may go (see outfile.h). */
#include "outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int refuse(OutFile *o, int e, const char *why)
{
    ed_strlcpy(o->why, why, sizeof o->why);
    errno = e;
    return -1;
}

/* 1 when dir (a directory path) is in a system file system no output belongs in. */
static int system_dir(const char *dir)
{
    char real[PATH_MAX];
    const char *d = realpath(dir, real) ? real : dir;
    static const char *const sys[] = {"/dev", "/proc", "/sys"};
    for (size_t i = 0; i < sizeof sys / sizeof *sys; i++) {
        size_t n = strlen(sys[i]);
        if (strncmp(d, sys[i], n) == 0 && (d[n] == '\0' || d[n] == '/'))
            return 1;
    }
    return 0;
}

int outfile_open_flags(OutFile *o, const char *path, int flags)
{
    memset(o, 0, sizeof *o);
    if (strcmp(path, "-") == 0 || strcmp(path, "/dev/stdout") == 0) {
        /* the standard output itself, whatever it is (a terminal, a pipe, a file the shell opened) */
        int fd = dup(1);
        o->fp = fd >= 0 ? fdopen(fd, "w") : NULL;
        if (!o->fp && fd >= 0)
            close(fd);
        ed_strlcpy(o->path, path, sizeof o->path);
        return o->fp ? 0 : refuse(o, errno, strerror(errno));
    }
    if (ed_strlcpy(o->path, path, sizeof o->path) >= sizeof o->path)
        return refuse(o, ENAMETOOLONG, "the path is too long");
    char dir[ED_ERR_FILE];
    ed_strlcpy(dir, path, sizeof dir);
    char *slash = strrchr(dir, '/');
    const char *base = slash ? slash + 1 : path;
    if (slash == dir)
        dir[1] = '\0';
    else if (slash)
        *slash = '\0';
    else
        ed_strlcpy(dir, ".", sizeof dir);
    if (!*base)
        return refuse(o, EISDIR, "names a directory, not a file");
    if (system_dir(dir))
        return refuse(o, EACCES, "is in /dev, /proc or /sys: no output is written there (/dev/stdout or - for "
                                 "the standard output)");
    struct stat sb;
    mode_t mode = 0666;
    int exists = lstat(path, &sb) == 0;
    if (exists && S_ISLNK(sb.st_mode)) {
        /* never followed: writing through a link replaces a file elsewhere; --force replaces the link */
        if (!(flags & OUTFILE_FORCE))
            return refuse(o, EEXIST, "is a symbolic link: not followed (--force replaces the link with the file)");
    } else if (exists && S_ISDIR(sb.st_mode)) {
        return refuse(o, EISDIR, "is a directory");
    } else if (exists && !S_ISREG(sb.st_mode)) {
        return refuse(o, EINVAL, "exists and is not a regular file (a FIFO, a device or a socket): not written "
                                 "(/dev/stdout or - for the standard output)");
    } else if (exists) {
        if ((sb.st_mode & 0222) == 0 && !(flags & OUTFILE_FORCE))
            return refuse(o, EACCES, "is read-only: not replaced (--force replaces it, keeping its mode)");
        mode = sb.st_mode & 07777;
    } else {
        mode_t um = umask(0);
        umask(um);
        mode = 0666 & ~um;
    }
    /* a new name in the target's directory, made with O_EXCL (mkstemp): nothing planted is followed */
    int w = slash ? snprintf(o->tmp, sizeof o->tmp, "%s/.%s.tmpXXXXXX", dir, base)
                  : snprintf(o->tmp, sizeof o->tmp, ".%s.tmpXXXXXX", base);
    if (w < 0 || (size_t)w >= sizeof o->tmp) {
        o->tmp[0] = '\0';
        return refuse(o, ENAMETOOLONG, "the path is too long");
    }
    int fd = mkstemp(o->tmp);
    if (fd < 0) {
        int e = errno;
        o->tmp[0] = '\0';
        return refuse(o, e, strerror(e));
    }
    if (fchmod(fd, mode) != 0 || !(o->fp = fdopen(fd, "w"))) {
        int e = errno;
        close(fd);
        unlink(o->tmp);
        o->tmp[0] = '\0';
        return refuse(o, e, strerror(e));
    }
    return 0;
}

int outfile_open(OutFile *o, const char *path)
{
    return outfile_open_flags(o, path, 0);
}

const char *outfile_error(const OutFile *o)
{
    return o->why[0] ? o->why : strerror(errno);
}

int outfile_close(OutFile *o)
{
    if (!o->fp)
        return -1;
    int bad = ferror(o->fp);
    bad |= fflush(o->fp) != 0;
    if (o->tmp[0])
        bad |= fsync(fileno(o->fp)) != 0;
    bad |= fclose(o->fp) != 0;
    o->fp = NULL;
    int e = errno;
    if (!o->tmp[0])
        return bad ? (errno = e ? e : EIO, -1) : 0;
    if (bad || rename(o->tmp, o->path) != 0) {
        e = errno ? errno : EIO;
        remove(o->tmp);
        errno = e;
        return -1;
    }
    return 0;
}

void outfile_abort(OutFile *o)
{
    if (o->fp)
        fclose(o->fp);
    o->fp = NULL;
    if (o->tmp[0])
        remove(o->tmp);
}
