/* numtext.c — "%.Nf" without printf (numtext.h). */
#include "numtext.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>

static const double pow10_d[] = {1, 10, 100, 1000, 10000, 100000, 1000000};

int num_fixed(char *buf, double v, int prec, int plus)
{
    if (prec < 0 || prec > 6 || !isfinite(v))
        return snprintf(buf, 48, plus ? "%+.*f" : "%.*f", prec, v);
    double a = fabs(v), scale = pow10_d[prec];
    double x = a * scale;
    if (x >= 4503599627370496.0) /* 2^52: the integer part and its half no longer exact */
        return snprintf(buf, 48, plus ? "%+.*f" : "%.*f", prec, v);
    /* n = a·scale rounded half to even, the exact product's: fma's one rounding keeps the sign
     * of a·scale − (n0 + ½), and 0 only for a true tie */
    uint64_t n = (uint64_t)x;
    double d = fma(a, scale, -((double)n + 0.5));
    if (d > 0 || (d == 0 && (n & 1)))
        n++;
    char tmp[32];
    int k = 0;
    for (int i = 0; i < prec; i++) {
        tmp[k++] = (char)('0' + n % 10);
        n /= 10;
    }
    if (prec)
        tmp[k++] = '.';
    do {
        tmp[k++] = (char)('0' + n % 10);
        n /= 10;
    } while (n);
    char *p = buf;
    if (signbit(v))
        *p++ = '-';
    else if (plus)
        *p++ = '+';
    while (k)
        *p++ = tmp[--k];
    *p = '\0';
    return (int)(p - buf);
}
