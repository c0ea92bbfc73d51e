#define _XOPEN_SOURCE 700 /* wcwidth */
#include "textcol.h"

#include <locale.h>
#include <stdatomic.h>
#include <string.h>
#include <wchar.h>

/* wcwidth in a UTF-8 locale, whatever the program's own locale is.  The locale is made once,
 * by whichever thread needs it first (scores report's two workers may both: the one that loses
 * the exchange frees its copy). */
static int cols_of(wchar_t wc)
{
    static _Atomic(locale_t) made;
    if (wc < 0x80)
        return wc >= 0x20 && wc != 0x7f;
    locale_t utf8 = atomic_load(&made);
    if (!utf8) {
        locale_t mine = newlocale(LC_CTYPE_MASK, "C.UTF-8", (locale_t)0), none = (locale_t)0;
        if (mine && !atomic_compare_exchange_strong(&made, &none, mine))
            freelocale(mine); /* another thread's is there: none holds it */
        utf8 = atomic_load(&made);
    }
    if (!utf8)
        return 1;
    locale_t old = uselocale(utf8);
    int w = wcwidth(wc);
    uselocale(old);
    return w < 0 ? 1 : w;
}

int ed_utf8_decode(const unsigned char *p, unsigned *cp)
{
    int n = p[0] < 0x80 ? 1 : (p[0] & 0xe0) == 0xc0 ? 2 : (p[0] & 0xf0) == 0xe0 ? 3 : (p[0] & 0xf8) == 0xf0 ? 4 : 0;
    unsigned c = n == 1 ? p[0] : n == 2 ? p[0] & 0x1fu : n == 3 ? p[0] & 0x0fu : p[0] & 0x07u;
    for (int i = 1; i < n; i++) {
        if ((p[i] & 0xc0) != 0x80)
            return 0;
        c = (c << 6) | (p[i] & 0x3fu);
    }
    *cp = c;
    return n;
}

int ed_text_check(const char *s, char *why, size_t whyn)
{
    const unsigned char *p = (const unsigned char *)s;
    for (int k = 1; *p; k++) {
        unsigned cp;
        int n = ed_utf8_decode(p, &cp);
        if (n == 0 || (n == 2 && cp < 0x80) || (n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000)
            || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
            return snprintf(why, whyn, "byte 0x%02x at character %d is not well-formed UTF-8", *p, k), -1;
        if (cp < 0x20 || (cp >= 0x7f && cp < 0xa0))
            return snprintf(why, whyn, "control character U+%04X at character %d", cp, k), -1;
        p += n;
    }
    return 0;
}

/* The next character of s: its length in bytes (1 for an invalid byte) and its width. */
static size_t next_char(const char *s, int *cols)
{
    unsigned cp;
    int n = ed_utf8_decode((const unsigned char *)s, &cp);
    if (n == 0) { /* not UTF-8: one byte, one column */
        *cols = 1;
        return 1;
    }
    *cols = cols_of((wchar_t)cp);
    return (size_t)n;
}

int ed_text_cols(const char *s)
{
    int w = 0, c;
    while (*s) {
        s += next_char(s, &c);
        w += c;
    }
    return w;
}

void ed_put_col(FILE *fp, const char *s, int w)
{
    int cols = 0, c;
    while (*s) {
        size_t n = next_char(s, &c);
        if (cols + c > w)
            break;
        fwrite(s, 1, n, fp);
        s += n;
        cols += c;
    }
    for (; cols < w; cols++)
        fputc(' ', fp);
}
