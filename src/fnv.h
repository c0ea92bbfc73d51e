/* fnv.h — FNV-1a 64, the one hash of the tree: line and stock content hashes
 * (ed_hash_file), the policy hash, the score store's content hash.  Start from
 * ED_FNV_OFFSET and fold bytes in. */
#ifndef ED_FNV_H
#define ED_FNV_H

#include <stddef.h>
#include <stdint.h>

#define ED_FNV_OFFSET 0xcbf29ce484222325ULL
#define ED_FNV_PRIME  0x100000001b3ULL

static inline uint64_t ed_fnv1a(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        h = (h ^ b[i]) * ED_FNV_PRIME;
    return h;
}

#endif
