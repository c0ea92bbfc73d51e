/* cmd_scores_text.h — the report's text lines built in memory and written at once (issue 27:
 * printf, fputc and fwrite field by field were a fifth of `scores report`'s time on 10^5 runs):
 * each ln_ call gives the same bytes as the printf format noted at it (cmd_scores_text.c).
 * An Ln starts as {fp, 0}; ln_flush writes what it holds (call it at the end of a line). */
#ifndef ED_CMD_SCORES_TEXT_H
#define ED_CMD_SCORES_TEXT_H

#include <stddef.h>
#include <stdio.h>

typedef struct Ln {
    FILE  *fp;
    size_t n;
    char   b[1024];
} Ln;

/* Write what l holds to its file. */
void ln_flush(Ln *l);
/* k bytes of s; s; k spaces. */
void ln_bytes(Ln *l, const char *s, size_t k);
void ln_str(Ln *l, const char *s);
void ln_pad(Ln *l, int k);
/* %-Ws and %Ws (w in bytes). */
void ln_left(Ln *l, const char *s, int w);
void ln_right(Ln *l, const char *s, int w);
/* %Wd */
void ln_int(Ln *l, long v, int w);
/* %W.Pf (num_fixed's digits) */
void ln_fixed(Ln *l, double v, int prec, int w);
/* ed_put_col and right-aligned: s in w display columns (UTF-8 counted, ed_put_col cuts at w). */
void ln_col(Ln *l, const char *s, int w);
void ln_rcol(Ln *l, const char *s, int w);

#endif
