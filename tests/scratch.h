/* scratch.h — a test's own scratch directory (tests/scratch.c, linked into every test).
 *
 * scratch_open makes /tmp/ecodrive-NAME-XXXXXX in dir (size n) and points
 * $XDG_DATA_HOME and $XDG_CACHE_HOME below it, so no test writes a pending run or a
 * cached plan into the user's $HOME.  scratch_remove deletes it with what it holds.
 * Both return 0, or -1.  scratch_setup / scratch_teardown are cmocka group fixtures
 * doing the same for scratch_dir. */
#ifndef ED_TEST_SCRATCH_H
#define ED_TEST_SCRATCH_H

#include <stddef.h>

extern char scratch_dir[64];

int scratch_open(const char *name, char *dir, size_t n);
int scratch_remove(const char *dir);
int scratch_setup(void **state);
int scratch_teardown(void **state);

/* ED_TEST_SANITIZED: 1 in the ASan + UBSan tree (gcc's -fsanitize=address defines
 * __SANITIZE_ADDRESS__; clang says so by __has_feature), else 0.  A test trims its heaviest
 * repeats there as under ECODRIVE_VALGRIND (the memory, not the statistics), every distinct case
 * kept: the release tree runs them whole. */
#if defined(__SANITIZE_ADDRESS__)
#define ED_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ED_TEST_SANITIZED 1
#endif
#endif
#ifndef ED_TEST_SANITIZED
#define ED_TEST_SANITIZED 0
#endif

#endif
