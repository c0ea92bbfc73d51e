/* text.c — the store's small vocabulary: run modes and statuses by name, event
 * kinds by name, names checked (well-formed UTF-8, no control, zero-width or bidi
 * characters) and driver names normalised (NFC, spaces), random run ids, hashes as hex.  No I/O but the random source; nothing here
 * knows SQL, JSON or the Sim. */
#include "store_int.h"

#include "../src/textcol.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <uninorm.h>
#include <unistd.h>

static const char *const mode_names[] = {"cab", "script", "driver-model", "replay", "optimizer"};
static const char *const status_names[] = {"finished", "aborted", "stalled", "stopped_short", "overran"};

const char *text_mode_name(RunMode m)
{
    return (unsigned)m < sizeof mode_names / sizeof mode_names[0] ? mode_names[m] : "?";
}

const char *text_status_name(RunStatus s)
{
    return (unsigned)s < sizeof status_names / sizeof status_names[0] ? status_names[s] : "?";
}

int text_mode_parse(const char *s, RunMode *m)
{
    for (int i = 0; s && i < (int)(sizeof mode_names / sizeof mode_names[0]); i++)
        if (strcmp(s, mode_names[i]) == 0) {
            *m = (RunMode)i;
            return 0;
        }
    return -1;
}

int text_status_parse(const char *s, RunStatus *st)
{
    for (int i = 0; s && i < (int)(sizeof status_names / sizeof status_names[0]); i++)
        if (strcmp(s, status_names[i]) == 0) {
            *st = (RunStatus)i;
            return 0;
        }
    return -1;
}

/* The characters no stored text may hold: they show as nothing (zero-width,
 * fillers, variation selectors, tags) or reorder the text after them (bidi
 * controls), so one name could pose as another.  Sorted, inclusive ranges. */
static const struct {
    unsigned lo, hi;
    const char *what;
} refused[] = {
    {0x00, 0x1f, "a control character"},
    {0x7f, 0x9f, "a control character"},
    {0xad, 0xad, "soft hyphen"},
    {0x34f, 0x34f, "combining grapheme joiner"},
    {0x61c, 0x61c, "Arabic letter mark, a bidi control"},
    {0x115f, 0x1160, "Hangul filler"},
    {0x17b4, 0x17b5, "Khmer inherent vowel, invisible"},
    {0x180b, 0x180f, "Mongolian variation selector or vowel separator"},
    {0x200b, 0x200b, "zero-width space"},
    {0x200c, 0x200c, "zero-width non-joiner"},
    {0x200d, 0x200d, "zero-width joiner"},
    {0x200e, 0x200e, "left-to-right mark, a bidi control"},
    {0x200f, 0x200f, "right-to-left mark, a bidi control"},
    {0x2028, 0x2029, "line or paragraph separator"},
    {0x202a, 0x202a, "left-to-right embedding, a bidi control"},
    {0x202b, 0x202b, "right-to-left embedding, a bidi control"},
    {0x202c, 0x202c, "pop directional formatting, a bidi control"},
    {0x202d, 0x202d, "left-to-right override, a bidi control"},
    {0x202e, 0x202e, "right-to-left override, a bidi control"},
    {0x2060, 0x2060, "word joiner, zero-width"},
    {0x2061, 0x2064, "invisible operator"},
    {0x2065, 0x2065, "unassigned format character"},
    {0x2066, 0x2066, "left-to-right isolate, a bidi control"},
    {0x2067, 0x2067, "right-to-left isolate, a bidi control"},
    {0x2068, 0x2068, "first strong isolate, a bidi control"},
    {0x2069, 0x2069, "pop directional isolate, a bidi control"},
    {0x206a, 0x206f, "deprecated format character"},
    {0x3164, 0x3164, "Hangul filler"},
    {0xfe00, 0xfe0f, "variation selector"},
    {0xfeff, 0xfeff, "zero-width no-break space, a BOM"},
    {0xffa0, 0xffa0, "halfwidth Hangul filler"},
    {0xfff9, 0xfffb, "interlinear annotation character"},
    {0xe0000, 0xe0fff, "tag or variation selector"},
};

static const char *refused_what(unsigned cp)
{
    for (size_t i = 0; i < sizeof refused / sizeof refused[0]; i++)
        if (cp >= refused[i].lo && cp <= refused[i].hi)
            return refused[i].what;
    return NULL;
}

/* The character at p: its length (0 when not well-formed UTF-8: a bad lead or
 * continuation byte, an overlong form, a surrogate, beyond U+10FFFF). */
static int next_cp(const unsigned char *p, unsigned *cp)
{
    int n = ed_utf8_decode(p, cp);
    if (n == 0 || (n == 2 && *cp < 0x80) || (n == 3 && *cp < 0x800) || (n == 4 && *cp < 0x10000)
        || *cp > 0x10ffff || (*cp >= 0xd800 && *cp <= 0xdfff))
        return 0;
    return n;
}

int text_name_check(const char *s, char *why, size_t whyn)
{
    const unsigned char *p = (const unsigned char *)s;
    char dummy[1];
    if (!why || !whyn)
        why = dummy, whyn = sizeof dummy;
    if (!p)
        return snprintf(why, whyn, "no text"), -1;
    for (int k = 1; *p; k++) {
        unsigned cp;
        int n = next_cp(p, &cp);
        if (n == 0)
            return snprintf(why, whyn, "byte 0x%02x at character %d is not well-formed UTF-8", *p, k), -1;
        const char *what = refused_what(cp);
        if (what)
            return snprintf(why, whyn, "U+%04X (%s) at character %d is not allowed", cp, what, k), -1;
        p += n;
    }
    return 0;
}

int text_name_ok(const char *s)
{
    return text_name_check(s, NULL, 0) == 0;
}

/* Unicode's space separators (Zs) but U+0020 itself. */
static int is_space_cp(unsigned cp)
{
    return cp == 0xa0 || cp == 0x1680 || (cp >= 0x2000 && cp <= 0x200a) || cp == 0x202f || cp == 0x205f
           || cp == 0x3000;
}

int text_name_normalize(const char *s, char *out, size_t n, char *why, size_t whyn)
{
    char dummy[1];
    if (!why || !whyn)
        why = dummy, whyn = sizeof dummy;
    if (n)
        out[0] = '\0';
    if (text_name_check(s, why, whyn) < 0)
        return -1;
    size_t len = 0;
    uint8_t *nfc = u8_normalize(UNINORM_NFC, (const uint8_t *)s, strlen(s), NULL, &len);
    if (!nfc)
        return snprintf(why, whyn, "cannot normalise the name: %s", strerror(errno)), -1;
    /* spaces: every Zs to one U+0020, none leading or trailing, no two in a row */
    size_t o = 0, i = 0;
    int space = 0, too_long = 0;
    while (i < len) {
        unsigned cp;
        int k = next_cp(nfc + i, &cp);
        if (k == 0 || i + (size_t)k > len) { /* cannot happen after the check; be safe */
            free(nfc);
            return snprintf(why, whyn, "the name is not well-formed UTF-8 after normalising"), -1;
        }
        if (cp == 0x20 || is_space_cp(cp)) {
            space = o > 0;
            i += (size_t)k;
            continue;
        }
        if (o + (size_t)space + (size_t)k + 1 > n) {
            too_long = 1;
            break;
        }
        if (space)
            out[o++] = ' ';
        space = 0;
        memcpy(out + o, nfc + i, (size_t)k);
        o += (size_t)k;
        i += (size_t)k;
    }
    free(nfc);
    if (too_long) {
        out[0] = '\0';
        return snprintf(why, whyn, "the name is longer than %zu bytes", n ? n - 1 : 0), -1;
    }
    if (n)
        out[o] = '\0';
    if (o == 0)
        return snprintf(why, whyn, "the name is empty"), -1;
    return 0;
}

int text_new_id(char out[STORE_ID_LEN + 1])
{
    unsigned char b[16];
    if (getentropy(b, sizeof b) != 0)
        return -1;
    for (int i = 0; i < 16; i++)
        snprintf(out + 2 * i, 3, "%02x", b[i]);
    return 0;
}

void text_hash_hex(unsigned long long h, char out[17])
{
    snprintf(out, 17, "%016llx", h);
}

int text_is_hex(const char *s, size_t n_exact)
{
    size_t n = 0;
    for (; s[n]; n++)
        if (!((s[n] >= '0' && s[n] <= '9') || (s[n] >= 'a' && s[n] <= 'f')))
            return 0;
    return n_exact ? n == n_exact : 1;
}

int text_event_parse(const char *s, SimEventKind *k)
{
    for (int i = 0; s && i <= EV_STALL; i++)
        if (strcmp(s, sim_event_name((SimEventKind)i)) == 0) {
            *k = (SimEventKind)i;
            return 0;
        }
    return -1;
}
