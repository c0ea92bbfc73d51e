/* trace_rec.h — one record of the compact trace (STORE_TRACE_FORMAT, store.h) decoded in
 * line: trace_codec_get's arithmetic, for a loop over every record of a run (issue 27: the
 * report's sections decode 2·10^7 of them on 10^5 runs, a call each was a tenth of its work). */
#ifndef ED_TRACE_REC_H
#define ED_TRACE_REC_H

#include <stdint.h>

static inline uint32_t trace_rec_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static inline uint16_t trace_rec_u16(const unsigned char *p)
{
    return (uint16_t)(p[0] | p[1] << 8);
}

/* The record at p (STORE_TRACE_REC bytes): metres, tenths of a second, hundredths of km/h
 * and of a notch, little-endian. */
static inline void trace_rec_get(const unsigned char *p, double *km, double *time_s, double *speed_kmh, double *notch)
{
    *km = trace_rec_u32(p) / 1000.0;
    *time_s = trace_rec_u32(p + 4) / 10.0;
    *speed_kmh = trace_rec_u16(p + 8) / 100.0;
    *notch = (int16_t)trace_rec_u16(p + 10) / 100.0;
}

#endif
