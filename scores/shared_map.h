/* shared_map.h — a VFS for SQLite (the default unix one) whose connections to one file share
 * one memory map of it in this process (shared_map.c): two connections reading the same
 * pages side by side touch each page once. */
#ifndef ED_SHARED_MAP_H
#define ED_SHARED_MAP_H

#define SHARED_MAP_VFS "ecodrive-shared-map"

/* The VFS's name for sqlite3_open_v2 (registered at the first call), or NULL (the default
 * VFS then: its own map per connection). */
const char *shared_map_vfs(void);

#endif
