/* cmd_scores_text.c — the report's text lines built in memory and written at once
 * (cmd_scores_text.h). */
#include "cmd_scores_text.h"
#include "../textcol.h"
#include "../../scores/numtext.h"

#include <string.h>

void ln_flush(Ln *l)
{
    if (l->n)
        fwrite(l->b, 1, l->n, l->fp);
    l->n = 0;
}

void ln_bytes(Ln *l, const char *s, size_t k)
{
    if (l->n + k > sizeof l->b) {
        ln_flush(l);
        if (k > sizeof l->b) {
            fwrite(s, 1, k, l->fp);
            return;
        }
    }
    memcpy(l->b + l->n, s, k);
    l->n += k;
}

void ln_str(Ln *l, const char *s)
{
    ln_bytes(l, s, strlen(s));
}

void ln_pad(Ln *l, int k)
{
    static const char sp[] = "                                ";
    while (k > 0) {
        int m = k < 32 ? k : 32;
        ln_bytes(l, sp, (size_t)m);
        k -= m;
    }
}

/* %-Ws and %Ws (bytes) */
void ln_left(Ln *l, const char *s, int w)
{
    size_t k = strlen(s);
    ln_bytes(l, s, k);
    ln_pad(l, w - (int)k);
}

void ln_right(Ln *l, const char *s, int w)
{
    size_t k = strlen(s);
    ln_pad(l, w - (int)k);
    ln_bytes(l, s, k);
}

/* %Wd */
void ln_int(Ln *l, long v, int w)
{
    char t[24], *p = t + sizeof t;
    unsigned long u = v < 0 ? 0UL - (unsigned long)v : (unsigned long)v;
    do
        *--p = (char)('0' + u % 10);
    while (u /= 10);
    if (v < 0)
        *--p = '-';
    size_t k = (size_t)(t + sizeof t - p);
    ln_pad(l, w - (int)k);
    ln_bytes(l, p, k);
}

/* %W.Pf */
void ln_fixed(Ln *l, double v, int prec, int w)
{
    char t[48];
    int k = num_fixed(t, v, prec, 0);
    ln_pad(l, w - k);
    ln_bytes(l, t, (size_t)k);
}

/* the display columns of s when it is printable ASCII (one a byte), else -1 */
static int ascii_cols(const char *s)
{
    const char *p = s;
    for (; *p; p++)
        if ((unsigned char)*p < 0x20 || (unsigned char)*p > 0x7e)
            return -1;
    return (int)(p - s);
}

/* put_col and put_rcol: s in w display columns */
void ln_col(Ln *l, const char *s, int w)
{
    int c = ascii_cols(s);
    if (c < 0) {
        ln_flush(l);
        ed_put_col(l->fp, s, w);
        return;
    }
    ln_bytes(l, s, (size_t)(c < w ? c : w < 0 ? 0 : w));
    ln_pad(l, w - c);
}

void ln_rcol(Ln *l, const char *s, int w)
{
    int c = ascii_cols(s);
    ln_pad(l, w - (c < 0 ? ed_text_cols(s) : c));
    ln_str(l, s);
}
