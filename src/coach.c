/* coach.c — what each habit of a run costs, by re-simulation.  See coach.h. */
#include "coach.h"

#include "driver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define KM_EPS 0.0005 /* half a metre: stored traces keep metres */

static const struct {
    const char *key, *words;
} habit_names[HABIT_COUNT] = {
    [HABIT_COAST_LATE] = {"coast_late", "coasting late"},
    [HABIT_COAST_EARLY] = {"coast_early", "coasting early"},
    [HABIT_NO_COAST] = {"no_coast", "never coasting"},
    [HABIT_BRAKE_LATE] = {"brake_late", "braking late and hard"},
    [HABIT_CRUISE_HIGH] = {"cruise_high", "cruising too close to the limit"},
    [HABIT_FULL_POWER] = {"full_power", "full power where the plan uses less"},
    [HABIT_POWER_AGAIN] = {"power_again", "a saw-tooth cruise (powering again)"},
    [HABIT_OVERSPEED] = {"overspeed", "running over the limit"},
    [HABIT_IDLING] = {"idling", "idling beyond the dwell"},
};

const char *coach_habit_key(HabitKind k) { return k >= 0 && k < HABIT_COUNT ? habit_names[k].key : "?"; }
const char *coach_habit_words(HabitKind k) { return k >= 0 && k < HABIT_COUNT ? habit_names[k].words : "?"; }

int coach_habit_parse(const char *s)
{
    for (int k = 0; k < HABIT_COUNT; k++)
        if (strcmp(s, habit_names[k].key) == 0)
            return k;
    return -1;
}

/* ---- the replay controller ---- */

typedef struct ReplayCtl {
    const CoachReplay *rp;
    int    di, si, pi, ps; /* cursors: driver's notch, driver's speed ahead, plan's notch, plan's speed */
    double last_traction; /* the last traction notch outside a zone (ZONE_HOLD) */
    int    si2;           /* cursor: driver's speed here */
} ReplayCtl;

/* The point of p at or last before km (the control of the step from there), moving *cur on. */
static int point_at(const DrivePt *p, int n, int *cur, double km)
{
    while (*cur + 1 < n && p[*cur + 1].km <= km + KM_EPS)
        (*cur)++;
    return *cur;
}

/* p's speed at km (m/s), linear between points. */
static double speed_at_ms(const DrivePt *p, int n, int *cur, double km)
{
    int i = point_at(p, n, cur, km);
    if (i + 1 >= n || p[i + 1].km - p[i].km < 1e-9)
        return p[i].speed_kmh / 3.6;
    double t = (km - p[i].km) / (p[i + 1].km - p[i].km);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return (p[i].speed_kmh + t * (p[i + 1].speed_kmh - p[i].speed_kmh)) / 3.6;
}

static const CoachZone *zone_at(const CoachReplay *rp, double km)
{
    for (int i = 0; i < rp->nzones; i++)
        if (km >= rp->zones[i].from_km - KM_EPS && km < rp->zones[i].to_km - KM_EPS)
            return &rp->zones[i];
    return NULL;
}

/* The least brake (bisection on previews) whose step ends at or under v_ms (or stops);
 * stop_m >= 0: whose step comes to rest at or before stop_m.  The full brake when none is. */
static double least_brake(const Sim *sim, double v_ms, double stop_m)
{
    double lo = 0, hi = sim_brake_position(sim, 1.0);
    SimPreview pv;
#define BRAKE_OK(pv) (stop_m >= 0 ? (pv).status == SIM_STOPPED && (pv).x_m <= stop_m + 1e-6 \
                                  : (pv).status != SIM_MOVED || (pv).v_ms <= v_ms)
    sim_preview(sim, -hi, &pv);
    if (!BRAKE_OK(pv))
        return -hi;
    for (int it = 0; it < 24; it++) {
        double mid = 0.5 * (lo + hi);
        sim_preview(sim, -mid, &pv);
        if (BRAKE_OK(pv))
            hi = mid;
        else
            lo = mid;
    }
#undef BRAKE_OK
    return -hi;
}

static double replay_decide(void *self, const Sim *sim)
{
    ReplayCtl *c = self;
    const CoachReplay *rp = c->rp;
    const SimState *s = &sim->s;
    const Model *m = &sim->m;
    const Line *l = m->line;
    double x = s->x_m, x1 = sim_next_grid_m(sim, x);
    double km = x / 1000.0, km1 = x1 / 1000.0;
    /* the next scheduled stop within this step: come to rest at it */
    for (int i = s->next_station; i < l->nstations && !s->at_rest; i++) {
        if (!l->stations[i].stop)
            continue;
        double xs = l->stations[i].km * 1000.0;
        if (xs <= x1 + 1e-6 && xs > x - m->opt.stop_tolerance_m)
            return least_brake(sim, 0, xs);
        break;
    }
    /* standing at a station: the driver's control where the driver left it */
    double km_look = km;
    if (s->at_rest && s->stopped_at >= 0 && l->stations[s->stopped_at].km > km_look)
        km_look = l->stations[s->stopped_at].km;
    double nb = rp->drv[point_at(rp->drv, rp->nd, &c->di, km_look)].notch;
    const CoachZone *z = zone_at(rp, km);
    int own = z && z->mode == ZONE_DRIVER;
    if (own)
        z = NULL;
    if (!z && nb > 0)
        c->last_traction = nb;
    /* the driver's stretch (another habit's) entered slower than the driver was there: the
     * driver's coast is one made at its speed, so power on to it */
    if (own && fabs(nb) < 0.25 && c->last_traction > 0 && !s->at_rest &&
        s->v_ms < speed_at_ms(rp->drv, rp->nd, &c->si2, km) - COACH_FAST_KMH / 3.6)
        nb = c->last_traction;
    double driver_nb = nb;
    int to_coast = 0; /* the zone makes the driver's power a coast */
    if (z && rp->np > 0 && (z->mode == ZONE_PLAN || z->mode == ZONE_PLAN_POWER || z->mode == ZONE_PLAN_COAST)) {
        double pn = rp->plan[point_at(rp->plan, rp->np, &c->pi, km_look)].notch;
        if (z->mode == ZONE_PLAN) {
            nb = pn;
            /* the plan does not power above its own speed: a train that came in faster (the
             * driver's harder start) coasts down to it, and is handed on at the plan's state */
            if (rp->plan_speed_cap && nb > 0 &&
                s->v_ms > speed_at_ms(rp->plan, rp->np, &c->ps, km) + COACH_FAST_KMH / 3.6)
                nb = 0;
        }
        else if (z->mode == ZONE_PLAN_POWER && nb > 0 && pn > 0 &&
                 s->v_ms >= speed_at_ms(rp->plan, rp->np, &c->ps, km) - COACH_SLOW_KMH / 3.6)
            nb = pn; /* the plan's notch, not where the train is well under the plan's speed */
        else if (z->mode == ZONE_PLAN_COAST && nb > 0 && fabs(pn) < 0.25)
            nb = 0;
        to_coast = driver_nb > 0 && nb <= 0;
    } else if (z && z->mode == ZONE_COAST && nb > 0) {
        nb = 0;
        to_coast = 1;
    } else if (z && z->mode == ZONE_HOLD && nb >= 0 && c->last_traction > 0)
        nb = c->last_traction;
    /* a coast the plan makes at its own speed: not where the train is well under it (it would
     * come to rest on a grade the plan climbs faster) */
    if (to_coast && rp->np > 0 && s->v_ms < speed_at_ms(rp->plan, rp->np, &c->ps, km) - COACH_SLOW_KMH / 3.6)
        nb = driver_nb;
    SimPreview pv;
    if (z && z->mode == ZONE_BRAKE_RATE && isfinite(rp->brake_rate_ms2)) {
        /* braking along curves at the given rate; the driver's power until they bind */
        double vc = driver_brake_curve_ms(sim, x1, rp->brake_rate_ms2);
        double n0 = nb > 0 ? nb : 0;
        sim_preview(sim, n0, &pv);
        if (pv.status == SIM_MOVED && pv.v_ms > vc + 0.02)
            return least_brake(sim, vc, -1);
        nb = s->at_rest && n0 <= 0 ? 1 : n0;
    } else if (nb < 0) {
        /* the driver braked here: keep to the driver's speed at the next point */
        double vt = speed_at_ms(rp->drv, rp->nd, &c->si, km1);
        sim_preview(sim, 0, &pv);
        if (pv.status == SIM_MOVED && pv.v_ms > vt + 0.02)
            return least_brake(sim, vt, -1);
        return s->at_rest ? 1 : 0; /* slower than the driver (or at rest short of where the
                                      driver was): coast on, or creep */
    }
    /* whole-run changes */
    double lim_ms = sim_max_kmh(sim, km) / 3.6;
    if (isfinite(rp->vt_cap) && nb > 0 && s->v_ms >= rp->vt_cap * lim_ms)
        nb = 0;
    if (rp->cap_limit && nb >= 0) {
        for (;;) {
            sim_preview(sim, nb, &pv);
            if (pv.status != SIM_MOVED || sim_step_excess_kmh(sim, x, s->v_ms, pv.x_m, pv.v_ms) <= 0)
                break;
            if (nb <= 0)
                return least_brake(sim, fmax(sim_max_kmh(sim, km1) / 3.6 - 0.3, 0), -1);
            nb = nb >= 1 ? floor(nb - 1e-9) : 0;
        }
    }
    return nb;
}

SimStatus coach_replay(Sim *sim, const CoachReplay *rp, SimRowFn row_fn, void *row_ctx)
{
    ReplayCtl ctl = {rp, 0, 0, 0, 0, 0, 0};
    Controller c = {.name = "replay", .decide = replay_decide, .self = &ctl};
    sim_reset(sim);
    return sim_run(sim, &c, row_fn, row_ctx);
}

/* ---- pricing ---- */

/* The replay's fuel and time; 0, or -1 when it did not get to the terminus (no price). */
static int replay_figures(Sim *sim, const CoachReplay *rp, double *fuel_l, double *time_s)
{
    SimStatus st = coach_replay(sim, rp, NULL, NULL);
    *fuel_l = sim->s.fuel_l;
    *time_s = sim->s.t_s;
    return st == SIM_FINISHED ? 0 : -1;
}

/* Where the plan coasts in [a, b): its first traction -> coast, moving, that it holds for at
 * least COACH_COAST_MIN_KM (or to a brake, or to b).  NAN when none.  A mixed-price block (the
 * optimizer's notch alternating a grid point at a time to hold a speed, coasting a step in
 * it) is the plan's cruise, not its coast: a slow saw-tooth replaced "up to the plan's coast
 * point" would get the plan's control only to the block's first coasting step, and keep its
 * own slow cruise over the rest of the plan's cruise. */
static double plan_coast_held_km(const DrivePt *p, int n, double a, double b)
{
    for (int i = 1; i < n && p[i].km < b - KM_EPS; i++) {
        if (p[i].km < a - KM_EPS || !(p[i - 1].notch >= 0.25 && fabs(p[i].notch) < 0.25 && p[i].speed_kmh > 0.05))
            continue;
        int j = i;
        while (j + 1 < n && fabs(p[j + 1].notch) < 0.25 && p[j + 1].km < b - KM_EPS &&
               p[j + 1].km - p[i].km < COACH_COAST_MIN_KM - KM_EPS)
            j++;
        if (j + 1 >= n || p[j + 1].notch <= -0.25 || p[j + 1].km >= b - KM_EPS ||
            p[j + 1].km - p[i].km >= COACH_COAST_MIN_KM - KM_EPS)
            return p[i].km;
    }
    return NAN;
}

/* Does the drive power again after coasting, moving, between km a and b? */
static int powers_again(const DrivePt *d, int n, double a, double b)
{
    for (int i = 1; i < n && d[i].km < b - KM_EPS; i++)
        if (d[i].km > a + KM_EPS && d[i - 1].notch > -0.25 && d[i - 1].notch < 0.25 && d[i].notch >= 0.25 &&
            d[i - 1].speed_kmh > 5.0)
            return 1;
    return 0;
}

/* The zones of habit k over the sections (into z, at most 2 a section) for the drive drv[nd];
 * *nsections the sections that have it.  Returns the count of zones.
 *
 * Where the driver's first coast in a section comes before the plan's (or where the plan does
 * not coast) and the driver powers again after it in the section, that first coast is the top
 * of a saw-tooth cruise, not a coast toward the stop: that stretch is power_again's (the plan's
 * control from the driver's coast point to the plan's, then coasting where the plan coasts),
 * not coast_early's.  Priced apart, the two were one behaviour split at the plan's coast point:
 * a slow cruise keeps the plan's coasts out of the power-again replay (a coast is not made far
 * under the plan's speed) and takes them in with the cruise replaced. */
static int habit_zones(HabitKind k, const DebriefSection *sec, const double *held, int nsec, const DrivePt *drv,
                       int nd, CoachZone *z, int *nsections)
{
    int nz = 0, ns = 0;
    for (int i = 0; i < nsec; i++) {
        const DebriefSection *s = &sec[i];
        if (!s->covered)
            continue;
        double dc = s->coast_km, pc = s->plan_coast_km, db = s->brake_km, pb = s->plan_brake_km, ph = held[i];
        /* the stretch a coast before the plan's would own: to the plan's held coast (not a
         * coasting step of its cruise), or where the plan does not coast, to the driver's
         * braking or the section's end */
        double early_to = NAN;
        if (isfinite(dc) && isfinite(ph) && ph - dc > COACH_MOVED_KM)
            early_to = ph;
        else if (isfinite(dc) && !isfinite(ph))
            early_to = isfinite(db) && db > dc ? db : s->km_to;
        int sawtooth = isfinite(early_to) && powers_again(drv, nd, dc, s->km_to);
        int n0 = nz;
        switch (k) {
        case HABIT_COAST_LATE:
            if (isfinite(dc) && isfinite(pc) && dc - pc > COACH_MOVED_KM)
                z[nz++] = (CoachZone){pc, dc, ZONE_PLAN};
            break;
        case HABIT_COAST_EARLY:
            if (isfinite(early_to) && !sawtooth)
                z[nz++] = (CoachZone){dc, early_to, ZONE_PLAN};
            break;
        case HABIT_NO_COAST:
            if (!isfinite(dc) && isfinite(pc))
                z[nz++] = (CoachZone){pc, isfinite(db) && db > pc ? db : s->km_to, ZONE_PLAN};
            break;
        case HABIT_POWER_AGAIN:
            if (sawtooth)
                z[nz++] = (CoachZone){dc, early_to, ZONE_PLAN};
            if (isfinite(dc))
                z[nz++] = (CoachZone){sawtooth ? early_to : isfinite(ph) && ph > dc ? ph : dc, s->km_to, ZONE_PLAN_COAST};
            break;
        case HABIT_BRAKE_LATE:
            if (isfinite(db) && isfinite(pb) && db - pb > COACH_MOVED_KM)
                z[nz++] = (CoachZone){s->km_from, s->km_to, ZONE_BRAKE_RATE};
            break;
        default:
            break;
        }
        for (int j = n0; j < nz; j++) /* empty zones dropped */
            if (!(z[j].to_km > z[j].from_km))
                z[j--] = z[--nz];
        ns += nz > n0;
    }
    *nsections = ns;
    return nz;
}

/* coach_run's working set: the run's sections with the plan's held coast, and the zone
 * buffers (one habit's; every priced habit's for the replay together). */
typedef struct CoachWork {
    Sim            *sim;
    const DrivePt  *drv;
    int             nd, nsec;
    DebriefSection *sec;
    double         *held;
    CoachZone      *z, *zt;
} CoachWork;

/* The measuring: the run's sections against the plan, the habits of the run and of the plan,
 * the plan's held coast per section (the zones take it, not a coasting step of its cruise),
 * the driver's fit and the run's and the plan's figures. */
static void coach_measure(CoachWork *w, double fuel_l, const DrivePt *plan, int np, double plan_fuel_l,
                          RunCoach *out)
{
    Sim *sim = w->sim;
    const Line *l = sim->m.line;
    const DrivePt *drv = w->drv;
    int nd = w->nd;
    DebriefSection *sec = w->sec;
    int nsec = w->nsec = debrief_sections(l, sim->m.opt.stop_tolerance_m, drv, nd, plan, np, sec);
    habits_measure(sim, drv, nd, sec, nsec, &out->h);
    for (int i = 0; i < nsec; i++)
        w->held[i] = sec[i].covered && isfinite(sec[i].plan_coast_km)
                         ? plan_coast_held_km(plan, np, sec[i].km_from, sec[i].km_to)
                         : sec[i].plan_coast_km;
    habits_measure(sim, plan, np, NULL, 0, &out->plan_h);
    out->fit_ok = habits_fit_driver(sim, &out->h, drv, nd, &out->fit) == 0;
    out->fuel_l = fuel_l;
    out->time_s = drv[nd - 1].time_s;
    out->plan_fuel_l = plan_fuel_l;
    out->plan_time_s = plan[np - 1].time_s;
    out->gap_l = fuel_l - plan_fuel_l;
}

/* One habit's price: whether the run has it, and the litres and seconds the replay with that
 * habit replaced by the plan's control saves against the replay as driven (f0, t0). */
static void price_habit(CoachWork *w, HabitKind k, const CoachReplay *base, double f0, double t0, RunCoach *out)
{
    Sim *sim = w->sim;
    const Line *l = sim->m.line;
    CoachZone *z = w->z;
    HabitPrice *hp = &out->price[k];
    CoachReplay rp = *base;
    switch (k) {
    case HABIT_COAST_LATE:
    case HABIT_COAST_EARLY:
    case HABIT_NO_COAST:
    case HABIT_POWER_AGAIN:
    case HABIT_BRAKE_LATE:
        rp.nzones = habit_zones(k, w->sec, w->held, w->nsec, w->drv, w->nd, z, &hp->sections);
        rp.zones = z;
        rp.brake_rate_ms2 = out->plan_h.brake_rate_ms2;
        hp->present = rp.nzones > 0 && (k != HABIT_BRAKE_LATE || isfinite(rp.brake_rate_ms2));
        break;
    case HABIT_CRUISE_HIGH:
        hp->present = isfinite(out->h.vt_share) && isfinite(out->plan_h.vt_share) &&
                      out->h.vt_share > out->plan_h.vt_share + COACH_VT_MARGIN;
        rp.vt_cap = out->plan_h.vt_share;
        break;
    case HABIT_FULL_POWER: {
        /* the plan's notch wherever both power, but where another habit gives the plan's
         * control (a km's control is replaced by one habit at most: the saw-tooth's power
         * phases are power_again's) */
        hp->present = out->h.share_full > out->plan_h.share_full + COACH_SHARE_MARGIN;
        static const HabitKind owners[] = {HABIT_COAST_LATE, HABIT_COAST_EARLY, HABIT_NO_COAST, HABIT_POWER_AGAIN};
        int nzf = 0, dummy;
        for (size_t i = 0; i < sizeof owners / sizeof owners[0]; i++) {
            int n0 = nzf, n1 = habit_zones(owners[i], w->sec, w->held, w->nsec, w->drv, w->nd, z + n0, &dummy);
            for (int j = n0; j < n0 + n1; j++)
                if (z[j].mode == ZONE_PLAN)
                    z[nzf++] = (CoachZone){z[j].from_km, z[j].to_km, ZONE_DRIVER};
        }
        z[nzf++] = (CoachZone){0, l->length_km + 1, ZONE_PLAN_POWER};
        rp.zones = z;
        rp.nzones = nzf;
        break;
    }
    case HABIT_OVERSPEED:
        hp->present = out->h.over_limit_s > 0;
        rp.cap_limit = 1;
        break;
    case HABIT_IDLING:
        hp->present = out->h.idle_extra_s > 0;
        if (hp->present) {
            const Stock *st = sim->m.stock;
            hp->litres = stock_fuel_lph(st, 0, 0) * st->engines * out->h.idle_extra_s / 3600.0;
            hp->seconds = out->h.idle_extra_s;
        }
        return;
    case HABIT_COUNT:
        break;
    }
    if (!hp->present)
        return;
    double fh, th;
    if (replay_figures(sim, &rp, &fh, &th) < 0) {
        hp->litres = hp->seconds = NAN; /* the replay did not finish: no price */
        return;
    }
    hp->litres = f0 - fh;
    hp->seconds = t0 - th;
}

/* The habits replaced together: every priced habit's zones (the first zone a km is in rules:
 * the coasting habits', then braking's, whose zone is its whole section), the plan's notch
 * wherever both power and no zone rules when full power is priced, the cruise cap and the
 * limit cap; idling's litres added. */
static void price_together(CoachWork *w, const CoachReplay *base, double f0, double t0, RunCoach *out)
{
    static const HabitKind zoned[] = {HABIT_COAST_LATE, HABIT_COAST_EARLY, HABIT_NO_COAST, HABIT_POWER_AGAIN,
                                      HABIT_BRAKE_LATE};
    CoachZone *zt = w->zt;
    CoachReplay all = *base;
    int nzt = 0, dummy;
    all.zones = zt;
    all.brake_rate_ms2 = out->plan_h.brake_rate_ms2;
    for (size_t i = 0; i < sizeof zoned / sizeof zoned[0]; i++) {
        const HabitPrice *hp = &out->price[zoned[i]];
        if (hp->present && isfinite(hp->litres))
            nzt += habit_zones(zoned[i], w->sec, w->held, w->nsec, w->drv, w->nd, zt + nzt, &dummy);
    }
    double idle_l = 0, idle_s = 0;
    for (int k = 0; k < HABIT_COUNT; k++) {
        const HabitPrice *hp = &out->price[k];
        if (!hp->present || !isfinite(hp->litres))
            continue;
        switch ((HabitKind)k) {
        case HABIT_CRUISE_HIGH:
            all.vt_cap = out->plan_h.vt_share;
            break;
        case HABIT_OVERSPEED:
            all.cap_limit = 1;
            break;
        case HABIT_IDLING:
            idle_l = hp->litres;
            idle_s = hp->seconds;
            break;
        default:
            break;
        }
    }
    if (out->price[HABIT_FULL_POWER].present && isfinite(out->price[HABIT_FULL_POWER].litres))
        zt[nzt++] = (CoachZone){0, w->sim->m.line->length_km + 1, ZONE_PLAN_POWER};
    all.nzones = nzt;
    double fa, ta;
    out->together_l = out->together_s = NAN;
    if (replay_figures(w->sim, &all, &fa, &ta) == 0) {
        out->together_l = f0 - fa + idle_l;
        out->together_s = t0 - ta + idle_s;
    }
}

/* The priced habits summed (explained), the worst of them (over 5 ml), and what the habits'
 * interaction leaves. */
static void coach_worst(RunCoach *out)
{
    double best = 0.005;
    for (int k = 0; k < HABIT_COUNT; k++) {
        if (!out->price[k].present || !isfinite(out->price[k].litres))
            continue;
        out->explained_l += out->price[k].litres;
        if (out->price[k].litres > best) {
            best = out->price[k].litres;
            out->worst = k;
        }
    }
    out->interaction_l = out->together_l - out->explained_l;
}

/* Phases: the measuring (coach_measure), the replay as driven, each habit's price
 * (price_habit), the habits together (price_together), the worst (coach_worst). */
int coach_run(Sim *sim, const DrivePt *drv, int nd, double fuel_l, const DrivePt *plan, int np, double plan_fuel_l,
              RunCoach *out, char *why, size_t whyn)
{
    memset(out, 0, sizeof *out);
    out->worst = -1;
    if (nd < 2 || np < 2) {
        snprintf(why, whyn, nd < 2 ? "the run has no drive to coach" : "no plan to coach against");
        return -1;
    }
    int nsec = sim->m.line->nstations - 1;
    CoachWork w = {sim, drv, nd, 0, NULL, NULL, NULL, NULL};
    w.sec = calloc((size_t)(nsec > 0 ? nsec : 1), sizeof *w.sec);
    /* one habit's zones (at most one a section), then every zoned habit's and full power's
     * for the replay with the habits replaced together */
    size_t zmax = 2 * (size_t)(nsec > 0 ? nsec : 1) * HABIT_COUNT + 1;
    w.z = calloc(zmax, sizeof *w.z);
    w.zt = calloc(zmax, sizeof *w.zt);
    w.held = calloc((size_t)(nsec > 0 ? nsec : 1), sizeof *w.held);
    int rc = -1;
    if (!w.sec || !w.z || !w.zt || !w.held) {
        snprintf(why, whyn, "out of memory");
    } else {
        coach_measure(&w, fuel_l, plan, np, plan_fuel_l, out);
        CoachReplay base = {drv, nd, plan, np, NULL, 0, NAN, 0, NAN, 1};
        double f0, t0;
        replay_figures(sim, &base, &f0, &t0);
        out->replay_fuel_l = f0;
        out->replay_time_s = t0;
        for (int k = 0; k < HABIT_COUNT; k++)
            price_habit(&w, (HabitKind)k, &base, f0, t0, out);
        price_together(&w, &base, f0, t0, out);
        coach_worst(out);
        rc = 0;
    }
    free(w.held);
    free(w.sec);
    free(w.z);
    free(w.zt);
    return rc;
}

/* ---- advice adherence ---- */

static int cue_at(const DrivePt *p, int i, CueKind k)
{
    if (i <= 0 || p[i].speed_kmh <= 0.05)
        return 0;
    double a = p[i - 1].notch, b = p[i].notch;
    switch (k) {
    case CUE_COAST:
        return a >= 0.25 && fabs(b) < 0.25;
    case CUE_BRAKE:
        return a > -0.25 && b <= -0.25;
    case CUE_POWER:
        return fabs(a) < 0.25 && b >= 0.25 && p[i - 1].speed_kmh > 5.0;
    default:
        return 0;
    }
}

/* The driver's time at km (first pass), linear between points. */
static double time_at(const DrivePt *p, int n, double km)
{
    int lo = 0, hi = n - 1;
    if (km <= p[0].km)
        return p[0].time_s;
    if (km >= p[n - 1].km)
        return p[n - 1].time_s;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (p[mid].km < km)
            lo = mid;
        else
            hi = mid;
    }
    double d = p[hi].km - p[lo].km;
    return d > 1e-9 ? p[lo].time_s + (km - p[lo].km) / d * (p[hi].time_s - p[lo].time_s) : p[hi].time_s;
}

int coach_adherence(Sim *sim, const DrivePt *drv, int nd, const DrivePt *plan, int np, Adherence *a)
{
    memset(a, 0, sizeof *a);
    for (int k = 0; k < CUE_COUNT; k++)
        a->response_s[k] = NAN;
    a->litres_off_band = a->seconds_off_band = a->in_band_share = NAN;
    if (nd < 2 || np < 2)
        return -1;
    CoachZone *z = malloc(sizeof *z * (size_t)nd);
    if (!z)
        return -1;
    int nz = 0, pc = 0;
    double moving = 0, in_band = 0, off_from = NAN;
    for (int i = 0; i + 1 < nd; i++) {
        double dk = drv[i + 1].km - drv[i].km;
        /* a step from or to rest (a start, a stop) is judged by neither: the band is a speed's */
        int mv = drv[i].speed_kmh > 0.05 && drv[i + 1].speed_kmh > 0.05;
        double vp = 3.6 * speed_at_ms(plan, np, &pc, drv[i].km);
        int in = fabs(drv[i].speed_kmh - vp) <= COACH_BAND_KMH;
        if (mv) {
            moving += dk;
            in_band += in ? dk : 0;
        }
        if (!mv)
            in = 1;
        if (mv && !in && isnan(off_from))
            off_from = drv[i].km;
        if ((in || i + 2 == nd) && isfinite(off_from)) {
            double to = in ? drv[i].km : drv[i + 1].km;
            if (to - off_from >= COACH_OFF_MIN_KM) {
                z[nz++] = (CoachZone){off_from, to, ZONE_PLAN};
                a->off_band_km += to - off_from;
            }
            off_from = NAN;
        }
    }
    a->in_band_share = moving > 0 ? in_band / moving : NAN;
    /* cues and the driver's answers */
    for (int k = 0; k < CUE_COUNT; k++) {
        double sum = 0;
        int answered = 0, j = 1;
        for (int i = 1; i < np; i++) {
            if (!cue_at(plan, i, (CueKind)k))
                continue;
            a->cues[k]++;
            double km = plan[i].km;
            while (j < nd && drv[j].km < km - COACH_CUE_BEFORE_KM)
                j++;
            int found = -1;
            for (int m = j; m < nd && drv[m].km <= km + COACH_CUE_AFTER_KM; m++)
                if (cue_at(drv, m, (CueKind)k)) {
                    found = m;
                    break;
                }
            if (found < 0) {
                a->cues_missed[k]++;
                continue;
            }
            sum += drv[found].time_s - time_at(drv, nd, km);
            answered++;
        }
        a->response_s[k] = answered ? sum / answered : NAN;
    }
    /* what leaving the band cost: the replay with the plan's control there */
    if (nz > 0) {
        CoachReplay base = {drv, nd, plan, np, NULL, 0, NAN, 0, NAN, 0};
        CoachReplay rp = {drv, nd, plan, np, z, nz, NAN, 0, NAN, 0};
        double f0, t0, f1, t1;
        if (replay_figures(sim, &base, &f0, &t0) == 0 && replay_figures(sim, &rp, &f1, &t1) == 0) {
            a->litres_off_band = f0 - f1;
            a->seconds_off_band = t0 - t1;
        }
    } else
        a->litres_off_band = a->seconds_off_band = 0;
    free(z);
    return 0;
}

void coach_worst_text(const RunCoach *c, char *buf, size_t n)
{
    if (c->worst < 0) {
        snprintf(buf, n, "%s", "");
        return;
    }
    const HabitPrice *p = &c->price[c->worst];
    snprintf(buf, n, "most costly habit: %s, %+.1f l (%+.0f s)", coach_habit_words((HabitKind)c->worst), p->litres,
             p->seconds);
}
