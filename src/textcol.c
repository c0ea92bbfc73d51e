#define _XOPEN_SOURCE 700 /* wcwidth */
#include "textcol.h"

#include <locale.h>
#include <string.h>
#include <wchar.h>

/* wcwidth in a UTF-8 locale, whatever the program's own locale is. */
static int cols_of(wchar_t wc)
{
    static locale_t utf8;
    if (wc < 0x80)
        return wc >= 0x20 && wc != 0x7f;
    if (!utf8)
        utf8 = newlocale(LC_CTYPE_MASK, "C.UTF-8", (locale_t)0);
    if (!utf8)
        return 1;
    locale_t old = uselocale(utf8);
    int w = wcwidth(wc);
    uselocale(old);
    return w < 0 ? 1 : w;
}

/* The next character of s: its length in bytes (1 for an invalid byte) and its width. */
static size_t next_char(const char *s, int *cols)
{
    const unsigned char *p = (const unsigned char *)s;
    int n = p[0] < 0x80 ? 1 : (p[0] & 0xe0) == 0xc0 ? 2 : (p[0] & 0xf0) == 0xe0 ? 3 : (p[0] & 0xf8) == 0xf0 ? 4 : 0;
    wchar_t wc = n == 1 ? p[0] : n == 2 ? p[0] & 0x1f : n == 3 ? p[0] & 0x0f : p[0] & 0x07;
    for (int i = 1; i < n; i++) {
        if ((p[i] & 0xc0) != 0x80) {
            n = 0;
            break;
        }
        wc = (wc << 6) | (p[i] & 0x3f);
    }
    if (n == 0) { /* not UTF-8: one byte, one column */
        *cols = 1;
        return 1;
    }
    *cols = cols_of(wc);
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
