/* err.h — error records: every loader fills one instead of printing or exiting.
 *
 * The CLI prints an EdError as "FILE:LINE: message" ("FILE: message" for the file as a whole)
 * and exits 1.  Nothing below main() prints or exits.
 */
#ifndef ED_ERR_H
#define ED_ERR_H

#include <stddef.h>
#include <stdio.h>

#define ED_ERR_FILE 512
#define ED_ERR_MSG  512

typedef struct EdError {
    char file[ED_ERR_FILE]; /* path of the offending file, "" when none */
    int  line;              /* 1-based line number, 0 when not line-specific */
    char msg[ED_ERR_MSG];   /* what is wrong, one line, no trailing newline */
} EdError;

/* Fill err (if not NULL) with file, line and a printf-style message.
 * Always returns -1, so loaders can write `return ed_fail(err, ...)`. */
int ed_fail(EdError *err, const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Format err as "FILE:LINE: message" into buf (size n) — "FILE: message" when LINE is 0 (the
 * file as a whole), "message" when there is no file. Returns buf. */
const char *ed_format(const EdError *err, char *buf, size_t n);

/* snprintf for text that may be cut (every text it writes is bounded, and a cut message is still
 * a message): returns what snprintf returns. */
int ed_sfmt(char *buf, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Bounded string copy: always NUL-terminates, returns strlen(src). */
size_t ed_strlcpy(char *dst, const char *src, size_t n);

/* Join directory and file name into out (size n). Returns 0, or -1 if it does not fit. */
int ed_path(char *out, size_t n, const char *dir, const char *name);

/* The last name of directory dir (trailing slashes dropped), copied into buf (size n). */
const char *ed_dir_base(const char *dir, char *buf, size_t n);

/* A line's or stock's id: the last name of dir, copied into id (size n), which must be a name
 * (ed_text_check).  Returns 0, or -1 with err = "DIR: the directory's name is the KIND's id: why". */
int ed_dir_id(const char *dir, char *id, size_t n, const char *kind, EdError *err);

/* The candidate nearest word (edit distance, ASCII letters case-insensitive, a leading "--"
 * ignored) when it is near enough to be a slip — at most 2 edits, and fewer than
 * word's letters —, else NULL: the "did you mean" of an unknown id or option. */
const char *ed_did_you_mean(const char *word, const char *const *cand, int n);

/* free() each of the pointers given: a struct's owned arrays, listed once
 * (ED_FREE_ALL(l->a, l->b, l->c)). */
void ed_free_all(void *const *p, size_t n);

/* An owned array freed and emptied: its pointer NULL, its count n 0. */
#define ED_FREE_ARRAY(p, n) (free(p), (p) = NULL, (n) = 0)
#define ED_FREE_ALL(...) \
    ed_free_all((void *const[]){__VA_ARGS__}, sizeof((void *const[]){__VA_ARGS__}) / sizeof(void *))

/* mkdir -p: create dir and the parents it lacks (mode for each new one).  An existing
 * directory is success.  Returns 0, or -1 with errno set (ENAMETOOLONG when it does not fit). */
int ed_mkdir_p(const char *dir, unsigned mode);

/* Open path for reading, refusing anything but a regular file (a FIFO, a device such as
 * /dev/zero — also through a symbolic link —, a directory): such a file could never end.
 * Returns the stream, or NULL with err set to "PATH: cannot open: …" or "PATH: not a
 * regular file" (err may be NULL). */
FILE *ed_open_regular(const char *path, EdError *err);

/* Whether path names something at all (lstat: a dangling symbolic link exists too), so an
 * optional file is skipped only when it is truly absent and is read — or refused — otherwise. */
int ed_path_exists(const char *path);

/* Room for one more element after n in array v of *cap elements of size bytes: v itself
 * while n < *cap, else v grown (to first elements, then twice; *cap changed only then);
 * NULL when out of memory (v is then still valid, *cap as it was). */
void *ed_grow(void *v, int n, int *cap, int first, size_t size);

#endif
