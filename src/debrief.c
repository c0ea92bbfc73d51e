/* debrief.c — a drive against the plan, section by section.  See debrief.h. */
#include "debrief.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define KM_EPS   0.0005 /* half a metre: stored traces keep metres */
#define AT_REST  0.05   /* km/h */
#define NOTCH_EPS 0.25  /* |notch| below this is coasting */
#define MOVED_KM 0.1    /* a difference in where coasting or braking starts worth naming */

/* The boundary at km: the last point at or before it, then the points at rest within tol_km
 * past it (a train that came to rest a little on, and its dwell).  -1 when none. */
static int boundary(const DrivePt *p, int n, double km, double tol_km)
{
    int lo = 0, hi = n; /* first point beyond km + KM_EPS */
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (p[mid].km <= km + KM_EPS)
            lo = mid + 1;
        else
            hi = mid;
    }
    int i = lo - 1;
    if (i < 0)
        return -1;
    while (i + 1 < n && p[i + 1].speed_kmh <= AT_REST && p[i + 1].km <= km + tol_km + KM_EPS)
        i++;
    return i;
}

/* The arrival at km: the first point at rest within tol_km of it (a part's last stop: the plan
 * waits out the dwell there, the run ends on arrival), else the drive's last point. */
static int arrival(const DrivePt *p, int n, double km, double tol_km)
{
    for (int i = 0; i < n; i++)
        if (p[i].speed_kmh <= AT_REST && fabs(p[i].km - km) <= tol_km + KM_EPS && i > 0)
            return i;
    return n - 1;
}

/* Over the steps i0 … i1−1: the first traction → coast and the first brake while moving. */
static void transitions(const DrivePt *p, int i0, int i1, double *coast_km, double *brake_km)
{
    *coast_km = *brake_km = NAN;
    for (int i = i0 < 0 ? 0 : i0; i < i1; i++) {
        int moving = p[i].speed_kmh > AT_REST;
        if (isnan(*coast_km) && moving && fabs(p[i].notch) < NOTCH_EPS && i > 0 && p[i - 1].notch >= NOTCH_EPS)
            *coast_km = p[i].km;
        if (isnan(*brake_km) && moving && p[i].notch <= -NOTCH_EPS)
            *brake_km = p[i].km;
    }
}

/* Time and fuel between boundaries a and b of p, and the transitions in between. */
static void cut(const DrivePt *p, int a, int b, double *time_s, double *fuel_l, double *coast_km, double *brake_km)
{
    if (a < 0 || b < a) {
        *time_s = *fuel_l = *coast_km = *brake_km = NAN;
        return;
    }
    *time_s = p[b].time_s - p[a].time_s;
    *fuel_l = p[b].fuel_l - p[a].fuel_l;
    transitions(p, a, b, coast_km, brake_km);
}

int debrief_sections(const Line *l, double stop_tol_m, const DrivePt *drv, int nd, const DrivePt *plan, int np,
                     DebriefSection *out)
{
    return debrief_sections_part(l, 0, l->nstations - 1, stop_tol_m, drv, nd, plan, np, out);
}

int debrief_sections_part(const Line *l, int from, int to, double stop_tol_m, const DrivePt *drv, int nd,
                          const DrivePt *plan, int np, DebriefSection *out)
{
    int n = l->nstations - 1;
    if (n <= 0)
        return 0;
    double tol = stop_tol_m / 1000.0;
    double last_km = nd > 0 ? drv[nd - 1].km : -INFINITY;
    /* the first section from the drive's first point (at rest at from: a wait before leaving
     * is the section's too), so that the sections add up to the whole drive (issue 26) */
    int da = nd > 0 ? 0 : -1;
    int pa = np > 0 ? 0 : -1;
    for (int k = 0; k < n; k++) {
        DebriefSection *s = &out[k];
        memset(s, 0, sizeof *s);
        s->from = k;
        s->to = k + 1;
        s->km_from = l->stations[k].km;
        s->km_to = l->stations[k + 1].km;
        if (k < from || k >= to) { /* outside the part: not driven, nothing to compare */
            cut(drv, -1, -1, &s->time_s, &s->fuel_l, &s->coast_km, &s->brake_km);
            cut(plan, -1, -1, &s->plan_time_s, &s->plan_fuel_l, &s->plan_coast_km, &s->plan_brake_km);
            continue;
        }
        /* the end of the line (or a stop short of it within the tolerance) counts as reached */
        s->covered = last_km >= s->km_to - (k + 1 == to ? tol : 0) - KM_EPS;
        int db = nd > 0 ? boundary(drv, nd, s->km_to, tol) : -1;
        int pb = np > 0 ? boundary(plan, np, s->km_to, tol) : -1;
        if (k + 1 == to) { /* the terminus (the part's end): to the arrival there, no dwell after it */
            db = nd > 0 ? arrival(drv, nd, s->km_to, tol) : -1;
            pb = np > 0 ? arrival(plan, np, s->km_to, tol) : -1;
        }
        cut(drv, s->covered ? da : -1, db, &s->time_s, &s->fuel_l, &s->coast_km, &s->brake_km);
        cut(plan, pa, pb, &s->plan_time_s, &s->plan_fuel_l, &s->plan_coast_km, &s->plan_brake_km);
        da = db;
        pa = pb;
    }
    return n;
}

int debrief_worst(const DebriefSection *s, int n)
{
    int w = -1;
    double worst = 0.005;
    for (int k = 0; k < n; k++) {
        double d = s[k].fuel_l - s[k].plan_fuel_l;
        if (s[k].covered && isfinite(d) && d > worst) {
            worst = d;
            w = k;
        }
    }
    return w;
}

void debrief_why(const DebriefSection *s, int brief, char *buf, size_t n)
{
    buf[0] = 0;
    if (!s->covered || !isfinite(s->plan_time_s))
        return;
    double dc = s->coast_km - s->plan_coast_km, db = s->brake_km - s->plan_brake_km, dt = s->time_s - s->plan_time_s;
    if (isfinite(s->plan_coast_km) && isnan(s->coast_km))
        snprintf(buf, n, brief > 1 ? "no coast (km %.1f)" : brief ? "no coast (plan km %.1f)" : "no coasting (the plan coasts from km %.1f)",
                 s->plan_coast_km);
    else if (isfinite(dc) && fabs(dc) >= MOVED_KM)
        snprintf(buf, n, brief ? "coast %.1f km %s" : "coasting started %.1f km %s", fabs(dc), dc > 0 ? "late" : "early");
    else if (isfinite(db) && fabs(db) >= MOVED_KM)
        snprintf(buf, n, brief ? "brake %.1f km %s" : "braking started %.1f km %s", fabs(db), db > 0 ? "late" : "early");
    else if (isfinite(s->plan_brake_km) && isnan(s->brake_km) && isfinite(s->coast_km))
        snprintf(buf, n, brief > 1 ? "no brake (km %.1f)" : brief ? "no brake (plan km %.1f)" : "no braking (the plan brakes from km %.1f)",
                 s->plan_brake_km);
    else if (fabs(dt) >= 5)
        snprintf(buf, n, brief ? "%.0f s %s" : "%.0f s %s than the plan", fabs(dt), dt < 0 ? "faster" : "slower");
}

void debrief_loss_text(const Line *l, const DebriefSection *s, char *buf, size_t n)
{
    if (!s) {
        snprintf(buf, n, "no section used more fuel than the plan");
        return;
    }
    char why[128];
    debrief_why(s, 0, why, sizeof why);
    snprintf(buf, n, "%+.1f l between %s and %s%s%s", s->fuel_l - s->plan_fuel_l, l->stations[s->from].name,
             l->stations[s->to].name, why[0] ? ", " : "", why);
}

int debrief_from_rows(const SimRow *rows, int n, DrivePt **out)
{
    *out = malloc((size_t)(n > 0 ? n : 1) * sizeof **out);
    if (!*out)
        return -1;
    for (int i = 0; i < n; i++)
        (*out)[i] = (DrivePt){rows[i].km, rows[i].time_s, rows[i].speed_kmh, rows[i].notch, rows[i].fuel_l};
    return n;
}

int debrief_from_plan(const OptimizeReport *rep, DrivePt **out)
{
    int n = rep->npts;
    *out = malloc((size_t)(n > 0 ? n : 1) * sizeof **out);
    if (!*out)
        return -1;
    for (int j = 0; j < n; j++) {
        const OptimizePoint *p = &rep->pts[j];
        (*out)[j] = (DrivePt){p->km, p->time_s, p->speed_kmh, j + 1 < n ? rep->pts[j + 1].notch : 0, p->fuel_l};
    }
    return n;
}
