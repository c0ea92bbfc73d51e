/* trace_codec.c — the compact trace (STORE_TRACE_FORMAT, store.h): a SimRowFn
 * that appends one 12-byte little-endian record per distance step, and the
 * decoder of record i.  Values are clamped to the fields' ranges; a trace that
 * cannot grow is dropped (t->failed), never the run. */
#include "store.h"
#include "trace_rec.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static void put_u32(unsigned char *p, uint32_t v)
{
    p[0] = v & 0xff; p[1] = (v >> 8) & 0xff; p[2] = (v >> 16) & 0xff; p[3] = (v >> 24) & 0xff;
}
static void put_u16(unsigned char *p, uint16_t v)
{
    p[0] = v & 0xff; p[1] = (v >> 8) & 0xff;
}

static double clampd(double v, double lo, double hi)
{
    return isnan(v) ? lo : v < lo ? lo : v > hi ? hi : v;
}

int trace_codec_row(void *ctx, const Sim *sim, const SimRow *row)
{
    (void)sim;
    RunTrace *t = ctx;
    if (t->failed)
        return 0;
    if (t->len + STORE_TRACE_REC > t->cap) {
        size_t cap = t->cap ? t->cap * 2 : 4096 * STORE_TRACE_REC;
        unsigned char *b = realloc(t->buf, cap);
        if (!b) {
            t->failed = 1;
            return 0;
        }
        t->buf = b;
        t->cap = cap;
    }
    unsigned char *p = t->buf + t->len;
    put_u32(p, (uint32_t)lround(clampd(row->km * 1000.0, 0, 4e9)));
    put_u32(p + 4, (uint32_t)lround(clampd(row->time_s * 10.0, 0, 4e9)));
    put_u16(p + 8, (uint16_t)lround(clampd(row->speed_kmh * 100.0, 0, 65535)));
    put_u16(p + 10, (uint16_t)(int16_t)lround(clampd(row->notch * 100.0, -32768, 32767)));
    t->len += STORE_TRACE_REC;
    return 0;
}

void trace_codec_free(RunTrace *t)
{
    if (!t)
        return;
    free(t->buf);
    memset(t, 0, sizeof *t);
}

int trace_codec_get(const unsigned char *buf, size_t len, size_t i, double *km, double *time_s,
                    double *speed_kmh, double *notch)
{
    if (!buf || i >= len / STORE_TRACE_REC)
        return -1;
    trace_rec_get(buf + i * STORE_TRACE_REC, km, time_s, speed_kmh, notch);
    return 0;
}

/* ---- what the cab's advisory showed (STORE_ADVICE_FORMAT) ---- */

void trace_codec_advice_note(RunAdvice *a, double km, double dx_km, int kind, double target_kmh, double notch)
{
    if (a->failed)
        return;
    if (a->len > 0 && kind == a->last_kind && fabs(notch - a->last_notch) < 0.005 &&
        km < a->last_km + dx_km - 0.0005)
        return; /* the same advice within the step recorded last */
    if (a->len + STORE_ADVICE_REC > a->cap) {
        size_t cap = a->cap ? a->cap * 2 : 1024 * STORE_ADVICE_REC;
        unsigned char *b = cap <= STORE_TRACE_MAX ? realloc(a->buf, cap) : NULL;
        if (!b) {
            a->failed = 1;
            return;
        }
        a->buf = b;
        a->cap = cap;
    }
    unsigned char *p = a->buf + a->len;
    put_u32(p, (uint32_t)lround(clampd(km * 1000.0, 0, 4e9)));
    put_u16(p + 4, isfinite(target_kmh) ? (uint16_t)lround(clampd(target_kmh * 100.0, 0, 65534)) : 0xffff);
    put_u16(p + 6, (uint16_t)(int16_t)lround(clampd(notch * 100.0, -32768, 32767)));
    p[8] = (unsigned char)(kind < 0 ? 0 : kind > 255 ? 255 : kind);
    a->len += STORE_ADVICE_REC;
    a->last_km = km;
    a->last_kind = kind;
    a->last_notch = notch;
}

void trace_codec_advice_free(RunAdvice *a)
{
    if (!a)
        return;
    free(a->buf);
    memset(a, 0, sizeof *a);
}

int trace_codec_advice_get(const unsigned char *buf, size_t len, size_t i, double *km, double *target_kmh, double *notch,
                     int *kind)
{
    if (!buf || i >= len / STORE_ADVICE_REC)
        return -1;
    const unsigned char *p = buf + i * STORE_ADVICE_REC;
    *km = trace_rec_u32(p) / 1000.0;
    uint16_t t = trace_rec_u16(p + 4);
    *target_kmh = t == 0xffff ? NAN : t / 100.0;
    *notch = (int16_t)trace_rec_u16(p + 6) / 100.0;
    *kind = p[8];
    return 0;
}
