/* outfmt.c — the output conventions (see outfmt.h). */
#include "outfmt.h"

#include "err.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* v printed with p significant digits as "%.*e" into e (in the current locale, as strtod reads
 * it); 1 when it reads back as v. */
static int reads_back(double v, int p, char *e, size_t n)
{
    snprintf(e, n, "%.*e", p - 1, v);
    return strtod(e, NULL) == v;
}

int outfmt_num(char *buf, size_t n, double v)
{
    if (isnan(v))
        return snprintf(buf, n, "nan");
    if (isinf(v))
        return snprintf(buf, n, v < 0 ? "-inf" : "inf");
    if (v == 0)
        return snprintf(buf, n, signbit(v) ? "-0" : "0");
    /* The fewest digits p that read back.  Reading back is monotone in p (the p+1-digit
     * rounding is at least as near to v as the p-digit one) while v's rounding interval is
     * symmetric; it is not at a power of two (the interval below is half the one above), so
     * there every p is tried in turn, as for a subnormal v.  Elsewhere: when 15 digits read back, they are the
     * shortest digits followed by zeros (a double's ulp is below the spacing of 15-digit
     * decimals: one of them at most lies within half an ulp of v), which are dropped below;
     * else 16, else 17 (which always read back).  One to three conversions a number. */
    char e[48];
    int m2, found = 0;
    if (fabs(frexp(v, &m2)) == 0.5 || fabs(v) < DBL_MIN) { /* DBL_MIN: a subnormal's ulp is coarser */
        for (int p = 1; p < 17 && !found; p++)
            found = reads_back(v, p, e, sizeof e);
    } else {
        found = reads_back(v, 15, e, sizeof e) || reads_back(v, 16, e, sizeof e);
    }
    if (!found)
        reads_back(v, 17, e, sizeof e);
    /* e is [-]d[<point>ddd]e±XX, the point as the locale writes it: take the digits and the
     * exponent, and write them with a '.' */
    char dig[20];
    int nd = 0, neg = e[0] == '-';
    const char *s = e + neg;
    for (; *s && *s != 'e'; s++)
        if (*s >= '0' && *s <= '9' && nd < 17)
            dig[nd++] = *s;
    int ex = *s == 'e' ? atoi(s + 1) : 0;
    while (nd > 1 && dig[nd - 1] == '0')
        nd--;
    char t[48];
    int k = 0;
    if (neg)
        t[k++] = '-';
    if (ex >= -5 && ex <= 16) {
        if (ex >= 0) {
            for (int i = 0; i <= ex; i++)
                t[k++] = i < nd ? dig[i] : '0';
            if (nd > ex + 1) {
                t[k++] = '.';
                for (int i = ex + 1; i < nd; i++)
                    t[k++] = dig[i];
            }
        } else {
            t[k++] = '0';
            t[k++] = '.';
            for (int i = 0; i < -ex - 1; i++)
                t[k++] = '0';
            for (int i = 0; i < nd; i++)
                t[k++] = dig[i];
        }
        t[k] = 0;
    } else {
        t[k++] = dig[0];
        if (nd > 1) {
            t[k++] = '.';
            for (int i = 1; i < nd; i++)
                t[k++] = dig[i];
        }
        snprintf(t + k, sizeof t - (size_t)k, "e%c%02d", ex < 0 ? '-' : '+', ex < 0 ? -ex : ex);
    }
    return snprintf(buf, n, "%s", t);
}

static char g_version[96] = "unknown";
static char g_started[24];

/* SOURCE_DATE_EPOCH as seconds, or -1 when it is unset or not a whole number ≥ 0 */
static long long source_date_epoch(void)
{
    const char *s = getenv("SOURCE_DATE_EPOCH");
    if (!s || !*s)
        return -1;
    char *end;
    errno = 0;
    long long t = strtoll(s, &end, 10);
    return *end || errno || t < 0 ? -1 : t;
}

void outfmt_utc(long long t_s, char out[24])
{
    time_t t = (time_t)t_s;
    struct tm tm;
    if (!gmtime_r(&t, &tm) || strftime(out, 24, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
        ed_strlcpy(out, "1970-01-01T00:00:00Z", 24);
}

void outfmt_utc_now(char out[24])
{
    long long t = source_date_epoch();
    outfmt_utc(t >= 0 ? t : (long long)time(NULL), out);
}

void outfmt_start(const char *version)
{
    if (version && *version)
        ed_strlcpy(g_version, version, sizeof g_version);
    outfmt_utc_now(g_started);
}

const char *outfmt_version(void)
{
    return g_version;
}

const char *outfmt_started_utc(void)
{
    if (!g_started[0])
        outfmt_utc_now(g_started);
    return g_started;
}

void outfmt_provenance(FILE *fp, const char *line_id, const char *stock_id, const char *what)
{
    if (line_id && *line_id)
        fprintf(fp, "# line = %s\n", line_id);
    if (stock_id && *stock_id)
        fprintf(fp, "# stock = %s\n", stock_id);
    fprintf(fp, "# written by ecodrive %s%s%s\n# started_utc = %s\n", g_version, what && *what ? ": " : "",
            what ? what : "", outfmt_started_utc());
}
