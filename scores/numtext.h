/* numtext.h — numbers as printf's "%.Nf" writes them, without printf (issue 27: printf's
 * exact conversion was an eighth of `scores report`'s time on 10^5 runs, 22 numbers a run and
 * 10 a section).  The same bytes as snprintf(buf, n, "%.*f", prec, v) under the C locale's
 * decimal point for every double: rounded half to even on the exact binary value, as glibc
 * rounds; "-" for any negative value (also -0.0 and what rounds to zero); NAN, infinities and
 * magnitudes of 2^52 / 10^prec or more are left to snprintf.  Checked against snprintf in
 * tests/test_report.c. */
#ifndef ED_NUMTEXT_H
#define ED_NUMTEXT_H

/* v with prec (0 to 6) decimals into buf (at least 48 bytes), a '+' before a non-negative v
 * when plus; returns the length (buf is NUL-terminated). */
int num_fixed(char *buf, double v, int prec, int plus);

#endif
