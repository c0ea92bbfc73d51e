/* shared_map.c — one memory map of a store's file for all of a process's connections to it
 * (shared_map.h).  SQLite maps the file once per connection; where two connections read the
 * same file side by side (the report's workers, the hash's parts), each page was touched once
 * in each map, and on this kind of virtual machine the first touch of a page in a map is the
 * cost (~1.5 us: the hypervisor's page tables, not the file's page cache, which is shared).
 * This VFS is the default unix one with xFetch/xUnfetch answered from one MAP_SHARED,
 * read-only map per file (device and inode) made at the first fetch and dropped with the last
 * file that used it: the same pages, the same bytes (SQLite's own map is MAP_SHARED of the
 * same file too).  A fetch beyond the map (the file has grown since) gets NULL, and SQLite
 * reads the page with xRead, as it does beyond its own map's size. */
#include "shared_map.h"

#include <pthread.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

typedef struct SharedMap {
    struct SharedMap *next;
    dev_t             dev;
    ino_t             ino;
    unsigned char    *p;
    sqlite3_int64     len;
    int               files; /* the open files that may fetch from it */
} SharedMap;

typedef struct MapFile {
    sqlite3_file  base;
    sqlite3_file *real; /* the unix VFS's file, right after this struct */
    dev_t         dev;
    ino_t         ino;
    int           known; /* dev and ino read at open */
    int           tried; /* the map asked for (once a file: none means none) */
    const char   *name;  /* the file's name (SQLite keeps it until the file is closed) */
    SharedMap    *map;   /* fetched from: counted in map->files */
} MapFile;

static pthread_mutex_t maps_mu = PTHREAD_MUTEX_INITIALIZER;
static SharedMap *maps;
static sqlite3_vfs *unix_vfs;
static sqlite3_vfs map_vfs;

#define REAL(f) (((MapFile *)(f))->real)

static int mf_close(sqlite3_file *f)
{
    MapFile *m = (MapFile *)f;
    if (m->map) {
        pthread_mutex_lock(&maps_mu);
        if (--m->map->files == 0) {
            for (SharedMap **pp = &maps; *pp; pp = &(*pp)->next)
                if (*pp == m->map) {
                    *pp = m->map->next;
                    break;
                }
            munmap(m->map->p, (size_t)m->map->len);
            free(m->map);
        }
        pthread_mutex_unlock(&maps_mu);
        m->map = NULL;
    }
    return REAL(f)->pMethods->xClose(REAL(f));
}

/* everything but the map: the unix VFS's file */
#define TO_REAL(method, ...) REAL(f)->pMethods->method(REAL(f), __VA_ARGS__)
static int mf_read(sqlite3_file *f, void *b, int n, sqlite3_int64 off) { return TO_REAL(xRead, b, n, off); }
static int mf_write(sqlite3_file *f, const void *b, int n, sqlite3_int64 off) { return TO_REAL(xWrite, b, n, off); }
static int mf_truncate(sqlite3_file *f, sqlite3_int64 size) { return TO_REAL(xTruncate, size); }
static int mf_sync(sqlite3_file *f, int flags) { return TO_REAL(xSync, flags); }
static int mf_size(sqlite3_file *f, sqlite3_int64 *size) { return TO_REAL(xFileSize, size); }
static int mf_lock(sqlite3_file *f, int l) { return TO_REAL(xLock, l); }
static int mf_unlock(sqlite3_file *f, int l) { return TO_REAL(xUnlock, l); }
static int mf_reserved(sqlite3_file *f, int *out) { return TO_REAL(xCheckReservedLock, out); }
static int mf_control(sqlite3_file *f, int op, void *arg) { return TO_REAL(xFileControl, op, arg); }
static int mf_sector(sqlite3_file *f) { return REAL(f)->pMethods->xSectorSize(REAL(f)); }
static int mf_device(sqlite3_file *f) { return REAL(f)->pMethods->xDeviceCharacteristics(REAL(f)); }
static int mf_shm_map(sqlite3_file *f, int pg, int sz, int ext, void volatile **pp)
{
    return TO_REAL(xShmMap, pg, sz, ext, pp);
}
static int mf_shm_lock(sqlite3_file *f, int off, int n, int flags) { return TO_REAL(xShmLock, off, n, flags); }
static void mf_shm_barrier(sqlite3_file *f) { REAL(f)->pMethods->xShmBarrier(REAL(f)); }
static int mf_shm_unmap(sqlite3_file *f, int del) { return TO_REAL(xShmUnmap, del); }
#undef TO_REAL

/* The process's map of m's file, made when there is none (of the file's size now): the file
 * opened again read-only by its name (the unix VFS's descriptor is its own), and only when it
 * is the file SQLite opened (the same device and inode). */
static SharedMap *map_of(MapFile *m)
{
    SharedMap *s;
    pthread_mutex_lock(&maps_mu);
    for (s = maps; s; s = s->next)
        if (s->dev == m->dev && s->ino == m->ino)
            break;
    sqlite3_int64 len = 0;
    if (!s && mf_size(&m->base, &len) == SQLITE_OK && len > 0) {
        int fd = open(m->name, O_RDONLY | O_CLOEXEC);
        struct stat sb;
        void *p = MAP_FAILED;
        if (fd >= 0 && fstat(fd, &sb) == 0 && sb.st_dev == m->dev && sb.st_ino == m->ino)
            p = mmap(NULL, (size_t)len, PROT_READ, MAP_SHARED, fd, 0);
        if (fd >= 0)
            close(fd);
        if (p != MAP_FAILED && (s = calloc(1, sizeof *s)) == NULL)
            munmap(p, (size_t)len);
        if (s) {
            s->dev = m->dev;
            s->ino = m->ino;
            s->p = p;
            s->len = len;
            s->next = maps;
            maps = s;
        }
    }
    if (s)
        s->files++;
    pthread_mutex_unlock(&maps_mu);
    return s;
}

static int mf_fetch(sqlite3_file *f, sqlite3_int64 off, int n, void **pp)
{
    MapFile *m = (MapFile *)f;
    *pp = NULL;
    if (!m->tried && m->known) {
        m->tried = 1;
        m->map = map_of(m);
    }
    if (m->map && off + n <= m->map->len)
        *pp = m->map->p + off;
    return SQLITE_OK;
}

static int mf_unfetch(sqlite3_file *f, sqlite3_int64 off, void *p)
{
    (void)f;
    (void)off;
    (void)p;
    return SQLITE_OK;
}

static const sqlite3_io_methods mf_methods = {
    3, mf_close, mf_read, mf_write, mf_truncate, mf_sync, mf_size, mf_lock, mf_unlock, mf_reserved, mf_control,
    mf_sector, mf_device, mf_shm_map, mf_shm_lock, mf_shm_barrier, mf_shm_unmap, mf_fetch, mf_unfetch,
};

static int mv_open(sqlite3_vfs *v, sqlite3_filename name, sqlite3_file *f, int flags, int *out)
{
    (void)v;
    MapFile *m = (MapFile *)f;
    memset(m, 0, sizeof *m);
    m->real = (sqlite3_file *)(m + 1);
    int rc = unix_vfs->xOpen(unix_vfs, name, m->real, flags, out);
    if (rc != SQLITE_OK || !m->real->pMethods) {
        if (m->real->pMethods)
            m->real->pMethods->xClose(m->real);
        m->base.pMethods = NULL;
        return rc != SQLITE_OK ? rc : SQLITE_CANTOPEN;
    }
    m->base.pMethods = &mf_methods;
    struct stat sb;
    if ((flags & SQLITE_OPEN_MAIN_DB) && name && stat(name, &sb) == 0) {
        m->dev = sb.st_dev;
        m->ino = sb.st_ino;
        m->name = name;
        m->known = 1;
    }
    return SQLITE_OK;
}

#define U unix_vfs
static int mv_delete(sqlite3_vfs *v, const char *n, int sync) { (void)v; return U->xDelete(U, n, sync); }
static int mv_access(sqlite3_vfs *v, const char *n, int flags, int *out)
{
    (void)v;
    return U->xAccess(U, n, flags, out);
}
static int mv_full(sqlite3_vfs *v, const char *n, int len, char *out)
{
    (void)v;
    return U->xFullPathname(U, n, len, out);
}
static void *mv_dlopen(sqlite3_vfs *v, const char *n) { (void)v; return U->xDlOpen(U, n); }
static void mv_dlerror(sqlite3_vfs *v, int n, char *msg) { (void)v; U->xDlError(U, n, msg); }
static void (*mv_dlsym(sqlite3_vfs *v, void *h, const char *sym))(void)
{
    (void)v;
    return U->xDlSym(U, h, sym);
}
static void mv_dlclose(sqlite3_vfs *v, void *h) { (void)v; U->xDlClose(U, h); }
static int mv_random(sqlite3_vfs *v, int n, char *out) { (void)v; return U->xRandomness(U, n, out); }
static int mv_sleep(sqlite3_vfs *v, int us) { (void)v; return U->xSleep(U, us); }
static int mv_time(sqlite3_vfs *v, double *t) { (void)v; return U->xCurrentTime(U, t); }
static int mv_error(sqlite3_vfs *v, int n, char *msg) { (void)v; return U->xGetLastError(U, n, msg); }
static int mv_time64(sqlite3_vfs *v, sqlite3_int64 *t) { (void)v; return U->xCurrentTimeInt64(U, t); }
#undef U

static pthread_once_t once = PTHREAD_ONCE_INIT;
static int registered;

static void do_register(void)
{
    unix_vfs = sqlite3_vfs_find(NULL);
    if (!unix_vfs || unix_vfs->iVersion < 2)
        return;
    map_vfs = (sqlite3_vfs){2, (int)(sizeof(MapFile) + (size_t)unix_vfs->szOsFile), unix_vfs->mxPathname, NULL,
                            SHARED_MAP_VFS, NULL, mv_open, mv_delete, mv_access, mv_full, mv_dlopen, mv_dlerror,
                            mv_dlsym, mv_dlclose, mv_random, mv_sleep, mv_time, mv_error, mv_time64, NULL, NULL, NULL};
    registered = sqlite3_vfs_register(&map_vfs, 0) == SQLITE_OK;
}

const char *shared_map_vfs(void)
{
    pthread_once(&once, do_register);
    return registered ? SHARED_MAP_VFS : NULL;
}
