/* cab_shown.c — what the cab's live advisory showed, kept for the run's record (issue 29:
 * coach judges adherence against it, not against the plan the run is judged by).  See
 * cab_note_shown in cab.h and STORE_ADVICE_FORMAT in scores/store.h. */
#include "cab.h"

#include <math.h>

void cab_note_shown(Cab *c)
{
    const CabAdvice *a = &c->adv;
    if (c->phase != CAB_DRIVING || (a->kind == CAB_ADV_NONE && c->shown.len == 0))
        return; /* a run without an advisory (no ghost) keeps no record of one */
    /* the band is the middle ± CAB_BAND_KMH (its lower edge held at 0): the middle from its top */
    double target = a->kind == CAB_ADV_NONE ? NAN : fmax(0, a->hi_kmh - CAB_BAND_KMH);
    trace_codec_advice_note(&c->shown, cab_km(c), c->sim.m.opt.dx_km, (int)a->kind, target, a->notch);
}
