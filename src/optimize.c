/* optimize.c — dynamic programming over distance × speed with a time price per block.
 * See optimize.h for the method; the comments here say why, not what. */
#include "optimize.h"

#include "invariant.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define OPT_INF      1e30
#define OPT_BIG(v)   ((v) > 1e29)
#define NBRAKE       8           /* brake positions: max_position × k/NBRAKE, k = 1…NBRAKE */
#define NCTL         (STOCK_NOTCHES + 1 + NBRAKE)
#define DECEL_SAFETY 0.02        /* keep this far (m/s²) above the alarm */
#define LIMIT_EPS    (-0.2)      /* km/h: a step stays this far under the limit (the replayed script is a little off the grid speeds) */
#define MAX_BLOCKS   64
#define STOP_TOL_M   5.0         /* the plan stops this close to (short of) the station's km */
#define LAMBDA_MIN   1e-6        /* l/s */
#define LAMBDA_MAX   50.0
#define LAMBDA_START 0.05
#define EARLY_AIM_S  5.0          /* a block split at a point passed too early ends this far inside the tolerance */
/* A re-plan is bounded (the cab waits for it between frames): fewer λ trials per block and
 * Gauss–Seidel rounds; the lateness jumps with λ where the policy changes, and the last
 * trials only move it across such a jump by a second or two. */
#define REPLAN_ITERS  10
#define REPLAN_ROUNDS 1

/* One DP transition: an engine step from grid state (i, j) with control c. */
typedef struct Tr {
    float fuel_l, dt_s, w; /* w: interpolation weight towards speed index k+1 */
    int   k;               /* lower speed index at grid point i+1, or TR_STOP */
    int   c;               /* control index */
} Tr;
#define TR_STOP (-2)

typedef struct Row { double km, notch; } Row;

/* The engine's answer for one step from a grid speed with one control. */
typedef struct RawStep {
    float v_ms, d_m, dt_s, fuel_l; /* end speed, distance moved, time, fuel */
    int   status;                  /* SimStatus */
} RawStep;

typedef struct Ctx {
    const Line *line;
    const OptimizeOptions *oo;
    double ctl[NCTL];
    Sim    plan;        /* the plan driven so far: at a segment's start between segments */
    Sim    work;        /* scratch: DP previews and forward trials */
    Sim    aux;         /* scratch: the second step of a two-step stop */
    double hold_p;      /* the two-step stop's brake chosen at grid point iN - 2 (NAN: none) */
    double dx_m, dv_ms, alarm_ms2;
    int    J;           /* speed grid 0 … J */
    int    ngrid;       /* grid points 0 … ngrid-1 */
    int   *jmax;        /* highest allowed speed index per grid point */
    double *vmax_kmh;   /* sim_max_kmh per grid point */
    /* the segment in hand */
    int    i0, iN, st0, st1;
    Tr    *tr;    long ntr, captr;
    RawStep *raw;       /* J+1 × NCTL engine answers of the step in hand */
    long  *tr_at;       /* first transition of state (i, j): (i-i0)*(J+1)+j */
    double *V;          /* value at (i-i0)*(J+1)+j */
    double *lam;        /* λ per step i-i0 */
    double *ub;         /* highest feasible speed per grid point i-i0, in speed steps (not whole) */
    int     ub_ok;      /* ub computed for the segment in hand (it does not depend on λ) */
    long   capstate;
    /* rows: the plan's and the current trial's */
    Row   *rows;  int nrows, caprows;
    Row   *trial; int ntrial, captrial;
    /* blocks of the segment: end station per block and its λ */
    int    nblk, blk_end[MAX_BLOCKS];
    double blk_lam[MAX_BLOCKS];
    int    blk_mix[MAX_BLOCKS]; /* grid point from which the block's steps take blk_lo (-1: none) */
    double blk_lo[MAX_BLOCKS];
    double blk_aim[MAX_BLOCKS]; /* s: the block ends this much after its deadline (0, or negative
                                 * when split at a passing point it passed too early) */
    double dep_clock_s; /* actual departure from st0, clock */
    int    tb_i, tb_raw_step, tb_raw_j; /* the transitions' build in progress (build_more) */
    int    tr_ready;    /* solve_segment: the transitions of c->i0 … c->iN are built (a re-planner's) */
    int    replan;      /* optimize_replan: deadlines are the timetable's, from the state now */
    OptimizeReport *rep;
} Ctx;

void optimize_options_default(OptimizeOptions *o)
{
    memset(o, 0, sizeof *o);
    o->margin_pct = 0;
    o->dv_kmh = 1.0;
    o->time_tol_s = 1.0;
    o->early_tol_s = OPTIMIZE_EARLY_TOL_S;
    o->from_station = 0;
    o->to_station = -1;
}

void optimize_report_free(OptimizeReport *rep)
{
    if (rep)
        ED_FREE_ARRAY(rep->pts, rep->npts);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

int optimize_start_at(Sim *sim, int st)
{
    if (st < 0 || st >= sim->m.line->nstations - 1)
        return -1;
    return sim_place_at_station(sim, st);
}

/* ---- grid ---- */

static int grid_index(const Ctx *c, double x_m)
{
    if (x_m >= c->work.m.length_m - 1e-6)
        return c->ngrid - 1;
    int i = (int)floor(x_m / c->dx_m + 1e-6);
    return i < 0 ? 0 : i >= c->ngrid ? c->ngrid - 1 : i;
}

static double grid_x(const Ctx *c, int i)
{
    return i >= c->ngrid - 1 ? c->work.m.length_m : i * c->dx_m;
}

/* The first grid point at or past the station: a stop must lie inside the segment's last
 * step (a grid point rounded to the nearest could fall short of the station, and the stop
 * then lay beyond the last step: no stop transition, the stop missed). */
static int station_grid(const Ctx *c, int st)
{
    int i = (int)ceil(c->line->stations[st].km * 1000.0 / c->dx_m - 1e-6);
    return i < 0 ? 0 : i >= c->ngrid ? c->ngrid - 1 : i;
}

static double sched_s(const LineStation *st)
{
    return st->has_arrive ? st->arrive_s : st->depart_s;
}

static int grow(void **p, long *cap, long need, size_t size)
{
    if (need <= *cap)
        return 0;
    long nc = *cap ? *cap : 1024;
    while (nc < need)
        nc *= 2;
    void *q = realloc(*p, (size_t)nc * size);
    if (!q)
        return -1;
    *p = q;
    *cap = nc;
    return 0;
}

static int push_row(Row **rows, int *n, int *cap, double km, double notch)
{
    if (*n >= *cap) {
        int nc = *cap ? *cap * 2 : 256;
        Row *q = realloc(*rows, (size_t)nc * sizeof *q);
        if (!q)
            return -1;
        *rows = q;
        *cap = nc;
    }
    (*rows)[(*n)++] = (Row){km, notch};
    return 0;
}

int optimize_step_allowed(const Sim *sim, double alarm_ms2, double x0_m, double v0_ms, double x1_m, double v1_ms)
{
    /* the engine's one definition, not the limit of the step's end cell: a plan judged at
     * grid points entered a lower limit starting inside a step or at its end too fast */
    if (sim_step_excess_kmh(sim, x0_m, v0_ms, x1_m, v1_ms) > LIMIT_EPS)
        return 0;
    double d = x1_m - x0_m;
    if (d > 0 && (v1_ms * v1_ms - v0_ms * v0_ms) / (2.0 * d) < alarm_ms2 + DECEL_SAFETY)
        return 0;
    return 1;
}

static int step_allowed(const Ctx *c, double x0, double v0, double x1, double v1)
{
    return optimize_step_allowed(&c->work, c->alarm_ms2, x0, v0, x1, v1);
}

/* ---- the DP of one segment ---- */

/* A brake position held from the work sim's state for up to nsteps engine steps (1 or 2):
 * *pv gets the point where the train comes to rest (status SIM_STOPPED) or where it still
 * moves after the last step (SIM_MOVED), and the fuel and time summed.  A second step is
 * previewed on the aux sim, put at the first step's end.  *ok says whether every step
 * kept the limit and the deceleration alarm. */
static void brake_hold(Ctx *c, double p, int nsteps, SimPreview *pv, int *ok)
{
    const Sim *w = &c->work;
    double x0 = w->s.x_m, v0 = w->s.v_ms;
    sim_preview(w, -p, pv);
    *ok = step_allowed(c, x0, v0, pv->x_m, pv->status == SIM_STOPPED ? 0 : pv->v_ms);
    if (nsteps < 2 || pv->status != SIM_MOVED)
        return;
    SimPreview p2;
    sim_place_m(&c->aux, pv->x_m, pv->v_ms, 0);
    sim_preview(&c->aux, -p, &p2);
    *ok = *ok && step_allowed(c, pv->x_m, pv->v_ms, p2.x_m, p2.status == SIM_STOPPED ? 0 : p2.v_ms);
    p2.dt_s += pv->dt_s;
    p2.fuel_l += pv->fuel_l;
    *pv = p2;
}

/* The brake position (a negative notch, rounded to 1e-4 so the script replays it exactly)
 * that, held for nsteps steps, brings the work sim from its state to rest within
 * STOP_TOL_M short of x_stop, with pv the run to rest; NAN when none does (too fast, or it
 * stops short anyway).  nsteps = 2 is the stop of a station a little past a grid point:
 * from the grid point before, the stop is as continuous in the brake as an on-grid one
 * (one step from the grid point just short of the station would have to stop within a
 * few metres, from the few grid speeds the step before happens to land near). */
static double stop_brake(Ctx *c, double x_stop, int nsteps, SimPreview *pv)
{
    const Sim *w = &c->work;
    double pmax = w->m.stock->brake_max_position, lo = 0, hi = pmax;
    int ok;
    brake_hold(c, hi, nsteps, pv, &ok);
    if (pv->status != SIM_STOPPED || pv->x_m > x_stop)
        return NAN;
    for (int it = 0; it < 30; it++) {
        double mid = round(0.5 * (lo + hi) * 1e4) / 1e4;
        brake_hold(c, mid, nsteps, pv, &ok);
        if (pv->status != SIM_STOPPED || pv->x_m > x_stop)
            lo = mid;
        else if (pv->x_m < x_stop - STOP_TOL_M)
            hi = mid;
        else
            return !ok ? NAN : mid > 0 ? -mid : 0;
        if (hi - lo < 2e-4)
            break;
    }
    return NAN;
}

/* Does the segment's station lie less than half a step past grid point iN - 1 (off the
 * grid, or a terminus at the end of a short last step)?  Then the stop is planned over the
 * last two steps only: a brake held from grid point iN - 2 (the values at iN - 1 would rest
 * on the narrow band of grid speeds that stop within those few metres, and a plan landing
 * between them found no stop). */
static int two_step_stop(const Ctx *c)
{
    return c->iN - 2 >= c->i0 && c->line->stations[c->st1].km * 1000.0 - grid_x(c, c->iN - 1) < 0.5 * c->dx_m;
}

/* Does the engine see the same route over step i as over step s?  The engine reads the
 * route only through its cells (grade; curve, tunnel, heading when an effect looks at
 * them), over the train's length behind the head and the step ahead; on a stretch where
 * those cells repeat, a step from speed v gives the same result at every grid point, so
 * the engine's answers are reused there.  Steps near the line's ends are never shared. */
static int same_route(const Ctx *c, int s, int i)
{
    const Model *m = &c->work.m;
    int per = (int)lround(c->dx_m / m->cell_m);
    int back = (int)ceil(m->train_m / m->cell_m) + 2;
    int a0 = s * per - back, b0 = i * per - back, n = per + back + 2;
    if (a0 < 0 || b0 < 0 || a0 + n >= m->ncells || b0 + n >= m->ncells)
        return 0;
    for (int k = 0; k < n; k++) {
        const RouteCell *p = &m->cells[a0 + k], *q = &m->cells[b0 + k];
        if (fabsf(p->grade - q->grade) > 1e-7f)
            return 0;
        if (m->nhooks && (p->radius_m != q->radius_m || p->tunnel != q->tunnel || p->heading_deg != q->heading_deg))
            return 0;
    }
    return 1;
}

/* All engine transitions of the segment, once (they do not depend on λ): begun by build_begin,
 * built step by step by build_more (resumable: a re-planner prepares the next segment's in
 * slices, optimize_replanner_prepare), whole by build_transitions. */
static int build_begin(Ctx *c)
{
    int J1 = c->J + 1;
    long nstate = (long)(c->iN - c->i0 + 1) * J1;
    if (grow((void **)&c->tr_at, &c->capstate, nstate + 1, sizeof *c->tr_at) < 0)
        return -1;
    if (!c->raw && !(c->raw = malloc((size_t)J1 * NCTL * sizeof *c->raw)))
        return -1;
    c->ntr = 0;
    c->tb_i = c->i0;
    c->tb_raw_step = c->tb_raw_j = -1; /* the step whose engine answers are in raw, up to speed raw_j */
    return 0;
}

/* Build the steps from c->tb_i on, until the segment's end or the clock (now_s) passes
 * until_s (checked before each step).  Returns 1 when the segment is complete, 0 when the
 * time ran out first, -1 out of memory. */
static int build_more(Ctx *c, double until_s)
{
    int J1 = c->J + 1;
    long nstate = (long)(c->iN - c->i0 + 1) * J1;
    Sim *w = &c->work;
    const double x_stop = c->line->stations[c->st1].km * 1000.0;
    const int two_step = two_step_stop(c);
    for (; c->tb_i < c->iN; c->tb_i++) {
        if (isfinite(until_s) && now_s() > until_s)
            return 0;
        int i = c->tb_i;
        double x0 = grid_x(c, i);
        if (c->tb_raw_step < 0 || !same_route(c, c->tb_raw_step, i)) {
            c->tb_raw_step = i;
            c->tb_raw_j = -1;
        }
        for (int j = 0; j < J1; j++) {
            c->tr_at[(long)(i - c->i0) * J1 + j] = c->ntr;
            if (j > c->jmax[i])
                continue;
            if (grow((void **)&c->tr, &c->captr, c->ntr + NCTL, sizeof *c->tr) < 0)
                return -1;
            double v0 = j * c->dv_ms;
            RawStep *raw = c->raw + (long)j * NCTL;
            if (j > c->tb_raw_j) {
                sim_place_m(w, grid_x(c, c->tb_raw_step), v0, 0);
                for (int u = 0; u < NCTL; u++) {
                    if (v0 <= 0 && c->ctl[u] <= 0) {
                        raw[u].status = SIM_NO_MOTION;
                        continue;
                    }
                    SimPreview pv;
                    sim_preview(w, c->ctl[u], &pv);
                    c->rep->dp_transitions++;
                    raw[u] = (RawStep){(float)pv.v_ms, (float)(pv.x_m - w->s.x_m), (float)pv.dt_s,
                                       (float)pv.fuel_l, pv.status};
                }
                c->tb_raw_j = j;
            }
            for (int u = 0; u < NCTL; u++) {
                const RawStep *r = &raw[u];
                double x1 = x0 + r->d_m;
                Tr t = {r->fuel_l, r->dt_s, 0, 0, u};
                if (r->status == SIM_STOPPED) {
                    /* a stop counts only in the segment's last step, near the station */
                    if (i != c->iN - 1 || x1 > x_stop || x1 < x_stop - STOP_TOL_M || !step_allowed(c, x0, v0, x1, 0))
                        continue;
                    t.k = TR_STOP;
                } else if (r->status == SIM_MOVED) {
                    if (i + 1 == c->iN || (two_step && i + 2 == c->iN) || !step_allowed(c, x0, v0, grid_x(c, i + 1), r->v_ms))
                        continue;
                    double q = r->v_ms / c->dv_ms;
                    int k = (int)floor(q);
                    int km = c->jmax[i + 1];
                    if (k >= km) {
                        k = km;
                        q = km;
                    }
                    t.k = k;
                    t.w = (float)(q - k);
                } else {
                    continue;
                }
                c->tr[c->ntr++] = t;
            }
            if ((i == c->iN - 1 || (i == c->iN - 2 && two_step)) && v0 > 0) {
                sim_place_m(w, x0, v0, 0);
                SimPreview pv;
                double p = stop_brake(c, x_stop, c->iN - i, &pv);
                c->rep->dp_transitions++;
                if (!isnan(p) && (i == c->iN - 2 || step_allowed(c, x0, v0, pv.x_m, 0)))
                    c->tr[c->ntr++] = (Tr){(float)pv.fuel_l, (float)pv.dt_s, 0, TR_STOP, NCTL};
            }
        }
    }
    for (long q = (long)(c->iN - c->i0) * J1; q <= nstate; q++)
        c->tr_at[q] = c->ntr;
    return 1;
}

static int build_transitions(Ctx *c)
{
    if (build_begin(c) < 0 || build_more(c, INFINITY) < 0)
        return -1;
    c->rep->dp_states += (long)(c->iN - c->i0 + 1) * (c->J + 1);
    return 0;
}

/* The value at speed k + w (speed steps) at a grid point whose feasible speeds are
 * [0, ub].  Between the highest feasible grid speed and the next (infeasible) one the
 * value is the lower one's while the speed is under ub: judged by the grid speeds alone,
 * feasibility would lose up to a speed step at every grid point, and where a step gains
 * less than a speed step (small Δx, high speed) no state above the lowest boundary
 * ahead (a stop, a lower limit) could be reached at all: at Δx 10 m the plan never ran
 * faster than 53 km/h. */
static double interp(const double *Vn, int k, double w, double ub)
{
    double a = Vn[k];
    if (w < 1e-9)
        return a;
    if (OPT_BIG(a))
        return OPT_INF;
    double b = Vn[k + 1];
    if (OPT_BIG(b))
        return k + w <= ub ? a : OPT_INF;
    return a + w * (b - a);
}

/* The highest feasible speed (in speed steps, not whole) at grid point i, from its highest
 * feasible grid speed jt and the steps from jt + 1: for each control that is feasible from
 * jt, the speed between jt and jt + 1 whose step lands at the next point's boundary (the
 * landing speed taken as linear in the start speed).  Controls not allowed from jt + 1, and
 * the segment's last step (a stop), keep jt. */
static double feasible_top(Ctx *c, int i, const double *Vrow, double ub_next)
{
    int J1 = c->J + 1, jt = -1;
    for (int j = 0; j <= c->jmax[i]; j++)
        if (!OPT_BIG(Vrow[j]))
            jt = j;
    if (jt < 0 || jt >= c->jmax[i] || i == c->iN - 1)
        return jt;
    Sim *w = &c->work;
    double x0 = grid_x(c, i), v0 = (jt + 1) * c->dv_ms, x1 = grid_x(c, i + 1), best = jt;
    const double *Vn = c->V + (long)(i + 1 - c->i0) * J1;
    long base = (long)(i - c->i0) * J1 + jt;
    for (long e = c->tr_at[base]; e < c->tr_at[base + 1]; e++) {
        const Tr *t = &c->tr[e];
        if (t->k == TR_STOP || OPT_BIG(interp(Vn, t->k, t->w, ub_next)))
            continue;
        sim_place_m(w, x0, v0, 0);
        SimPreview pv;
        sim_preview(w, c->ctl[t->c], &pv);
        if (pv.status != SIM_MOVED || !step_allowed(c, x0, v0, x1, pv.v_ms))
            continue;
        double qa = t->k + t->w, qb = fmin(pv.v_ms / c->dv_ms, c->jmax[i + 1]);
        double f = qb > qa ? (ub_next - qa) / (qb - qa) : 1.0;
        f = f < 0 ? 0 : f > 1 ? 1 : f;
        if (jt + f > best)
            best = jt + f;
    }
    return best;
}

static void set_step_lambdas(Ctx *c)
{
    int b = 0;
    for (int i = c->i0; i < c->iN; i++) {
        while (b < c->nblk - 1 && i >= station_grid(c, c->blk_end[b]))
            b++;
        c->lam[i - c->i0] = c->blk_mix[b] >= 0 && i >= c->blk_mix[b] ? c->blk_lo[b] : c->blk_lam[b];
    }
}

static void backward(Ctx *c)
{
    int J1 = c->J + 1;
    double *V = c->V;
    long last = (long)(c->iN - c->i0) * J1;
    for (int j = 0; j < J1; j++)
        V[last + j] = OPT_INF;
    c->ub[c->iN - c->i0] = -1;
    for (int i = c->iN - 1; i >= c->i0; i--) {
        long base = (long)(i - c->i0) * J1;
        const double *Vn = V + base + J1;
        double lam = c->lam[i - c->i0], ub_next = c->ub[i + 1 - c->i0];
        for (int j = 0; j < J1; j++) {
            double best = OPT_INF;
            for (long e = c->tr_at[base + j]; e < c->tr_at[base + j + 1]; e++) {
                const Tr *t = &c->tr[e];
                double cost = t->fuel_l + lam * t->dt_s;
                if (t->k != TR_STOP) {
                    double vn = interp(Vn, t->k, t->w, ub_next);
                    if (OPT_BIG(vn))
                        continue;
                    cost += vn;
                }
                if (cost < best)
                    best = cost;
            }
            V[base + j] = best;
        }
        if (!c->ub_ok)
            c->ub[i - c->i0] = feasible_top(c, i, V + base, ub_next);
    }
    c->ub_ok = 1;
    c->rep->dp_passes++;
}

/* The value at grid point k1 (its row Vn) of a step landing there at v_ms (the grid speeds
 * interpolated, capped at the point's highest allowed speed). */
static double value_landing(const Ctx *c, const double *Vn, int k1, double v_ms)
{
    double q = v_ms / c->dv_ms;
    int k = (int)floor(q);
    if (k >= c->jmax[k1]) {
        k = c->jmax[k1];
        q = k;
    }
    return interp(Vn, k, q - k, c->ub[k1 - c->i0]);
}

/* The control at the work sim's state: the engine's step + the value at the next grid
 * point, over all controls.  Never fails: without a finite choice it takes the allowed
 * control that slows most, or the strongest brake. */
static double choose(Ctx *c)
{
    Sim *w = &c->work;
    int J1 = c->J + 1;
    double x0 = w->s.x_m, v0 = w->s.v_ms;
    double x1 = sim_next_grid_m(w, x0);
    int k1 = grid_index(c, x1);
    int i = grid_index(c, x0);
    double lam = c->lam[i < c->i0 ? 0 : i >= c->iN ? c->iN - c->i0 - 1 : i - c->i0];
    const double *Vn = k1 >= c->i0 && k1 <= c->iN ? c->V + (long)(k1 - c->i0) * J1 : NULL;
    const double x_stop = c->line->stations[c->st1].km * 1000.0;
    const int two_step = two_step_stop(c);
    double best = OPT_INF, best_u = NAN, slow_v = INFINITY, slow_u = NAN;
    for (int u = 0; u < NCTL; u++) {
        if (v0 <= 0 && c->ctl[u] <= 0)
            continue;
        SimPreview pv;
        sim_preview(w, c->ctl[u], &pv);
        double cost = pv.fuel_l + lam * pv.dt_s;
        if (pv.status == SIM_STOPPED) {
            if (k1 != c->iN || pv.x_m > x_stop || pv.x_m < x_stop - STOP_TOL_M || !step_allowed(c, x0, v0, pv.x_m, 0))
                continue;
        } else if (pv.status == SIM_MOVED) {
            if (!step_allowed(c, x0, v0, pv.x_m, pv.v_ms))
                continue;
            if (pv.v_ms < slow_v) {
                slow_v = pv.v_ms;
                slow_u = c->ctl[u];
            }
            if (!Vn || k1 == c->iN || (k1 == c->iN - 1 && two_step))
                continue;
            double vn = value_landing(c, Vn, k1, pv.v_ms);
            if (OPT_BIG(vn))
                continue;
            cost += vn;
        } else {
            continue;
        }
        if (cost < best) {
            best = cost;
            best_u = c->ctl[u];
        }
    }
    if (k1 == c->iN && v0 > 0) {
        SimPreview pv;
        double p = stop_brake(c, x_stop, 1, &pv);
        if (!isnan(p) && step_allowed(c, x0, v0, pv.x_m, 0) && pv.fuel_l + lam * pv.dt_s < best) {
            best = pv.fuel_l + lam * pv.dt_s;
            best_u = p;
        }
        if (isnan(best_u) && two_step && !isnan(c->hold_p))
            best_u = c->hold_p; /* the brake held since iN - 2 */
    } else if (k1 == c->iN - 1 && v0 > 0 && two_step) {
        SimPreview pv;
        double p = stop_brake(c, x_stop, 2, &pv);
        if (!isnan(p) && pv.fuel_l + lam * pv.dt_s < best) {
            best = pv.fuel_l + lam * pv.dt_s;
            best_u = p;
        }
        c->hold_p = best_u;
    }
    if (!isnan(best_u))
        return best_u;
    return !isnan(slow_u) ? slow_u : -c->work.m.stock->brake_max_position;
}

/* The control of a departure from a stop short of the station's km when that km is the
 * next grid point: held over that short step and the next (forward keeps it, see there),
 * so chosen on both, the second previewed on the aux sim; NAN when none is allowed or the
 * segment ends within them (then choose's). */
static double depart_choose(Ctx *c)
{
    Sim *w = &c->work, *a = &c->aux;
    int J1 = c->J + 1;
    double x0 = w->s.x_m, x1 = sim_next_grid_m(w, x0);
    int k2 = grid_index(c, sim_next_grid_m(w, x1));
    if (k2 <= c->i0 || k2 >= c->iN - 1)
        return NAN;
    double lam = c->lam[0], best = OPT_INF, best_u = NAN; /* the segment's first steps */
    const double *Vn = c->V + (long)(k2 - c->i0) * J1;
    for (int u = 0; u < NCTL; u++) {
        if (c->ctl[u] <= 0)
            continue;
        SimPreview p1, p2;
        sim_preview(w, c->ctl[u], &p1);
        if (p1.status != SIM_MOVED || !step_allowed(c, x0, 0, p1.x_m, p1.v_ms))
            continue;
        sim_copy(a, w);
        sim_step(a, c->ctl[u]);
        sim_preview(a, c->ctl[u], &p2);
        if (p2.status != SIM_MOVED || !step_allowed(c, a->s.x_m, a->s.v_ms, p2.x_m, p2.v_ms))
            continue;
        double vn = value_landing(c, Vn, k2, p2.v_ms);
        double cost = p1.fuel_l + p2.fuel_l + lam * (p1.dt_s + p2.dt_s) + vn;
        if (!OPT_BIG(vn) && cost < best) {
            best = cost;
            best_u = c->ctl[u];
        }
    }
    return best_u;
}

/* Drive the segment forward from the plan's state on the work sim with the current V.
 * The controls go to c->trial.  Returns 0 when the segment's end station was reached. */
static int forward(Ctx *c)
{
    Sim *w = &c->work;
    sim_copy(w, &c->plan);
    c->ntrial = 0;
    c->hold_p = NAN;
    long budget = 4L * (c->iN - c->i0 + 4);
    /* Leaving a stop short of the station's km when that km is the next grid point: the
     * script's row there is due at once while the train stands at the stop (script.c,
     * due_at_stop), so the replay would apply it from the stop.  The step after such a
     * departure keeps the departure's control (its row then merges), as depart_choose chose
     * it for both steps: the plan replays as planned (issue 16: a point planned on time,
     * replayed late or short of its stop).  When no control is allowed over both (a segment
     * ending within them) the steps are chosen one by one, as before. */
    const LineStation *s0 = &c->line->stations[c->st0];
    int keep = 0;
    double u_keep = 0;
    while (budget-- > 0) {
        double u = keep ? u_keep : NAN;
        int two = 0; /* u holds over this step and the next */
        if (isnan(u) && s0->stop && w->s.at_rest && w->s.next_station > c->st0
            && fabs(sim_next_grid_m(w, w->s.x_m) * 0.001 - s0->km) < 1e-6)
            two = !isnan(u = depart_choose(c));
        if (isnan(u))
            u = choose(c);
        if (push_row(&c->trial, &c->ntrial, &c->captrial, w->s.x_m / 1000.0, u) < 0)
            return -1;
        SimStatus st = sim_step(w, u);
        keep = two && fabs(w->s.x_m * 0.001 - s0->km) < 1e-6;
        u_keep = u;
        if (w->s.next_station > c->st1 || st == SIM_FINISHED)
            return 0;
        if (st == SIM_NO_MOTION || st == SIM_STALLED)
            return -1;
    }
    return -1;
}

/* Lateness (s) of station st in the last forward trial against its deadline. */
static double lateness(const Ctx *c, int st)
{
    const LineStation *s0 = &c->line->stations[c->st0], *s = &c->line->stations[st];
    /* a plan runs each part in its scheduled time from the actual departure; a re-plan from
     * a state between stations has the time left to the timetable's own deadline */
    double ref_s = c->replan ? c->dep_clock_s : s0->depart_s;
    double run = (sched_s(s) - ref_s) * (1.0 - c->oo->margin_pct / 100.0);
    const TimingResult *tr = &c->work.timing[st];
    if (!tr->reached)
        return INFINITY;
    return tr->actual_s - (c->dep_clock_s + run);
}

/* Lateness of block b's end against where it aims. */
static double block_lateness(const Ctx *c, int b)
{
    return lateness(c, c->blk_end[b]) - c->blk_aim[b];
}

/* The early tolerance at passing points, s (INFINITY: none). */
static double early_tol(const Ctx *c)
{
    double e = c->oo->early_tol_s;
    return e >= 0 && isfinite(e) ? e : INFINITY;
}

/* 1 when block b, aiming inside a passing point's early tolerance, ends f s (block_lateness)
 * after its aim anywhere inside that tolerance and not late: as good as its aim (the blocks'
 * times move each other, and λ may jump over the aim). */
static int block_in_window(const Ctx *c, int b, double f)
{
    double real = f + c->blk_aim[b];
    return c->blk_aim[b] < 0 && real <= c->work.m.opt.late_tolerance_s && real >= -(early_tol(c) - c->oo->time_tol_s);
}

static int evaluate(Ctx *c)
{
    set_step_lambdas(c);
    backward(c);
    return forward(c);
}

/* Find the block's λ: the smallest that makes the block end no later than its deadline
 * (within time_tol_s early).  The other blocks' λ stay fixed. */
static int solve_block(Ctx *c, int b)
{
    double lo = NAN, hi = NAN, flo = 0, fhi = 0, flo_raw = INFINITY;
    double lam = c->blk_lam[b];
    int side = 0; /* Illinois: which end was kept twice */
    if (c->blk_mix[b] >= 0) { /* still inside its window with the mix it had: keep it */
        double f = evaluate(c) < 0 ? INFINITY : block_lateness(c, b);
        if (block_in_window(c, b, f))
            return 0;
        c->blk_mix[b] = -1;
    }
    for (int it = 0, nit = c->replan ? REPLAN_ITERS : 40; it < nit; it++) {
        c->blk_lam[b] = lam;
        double f = evaluate(c) < 0 ? INFINITY : block_lateness(c, b);
        if (it == 0 && block_in_window(c, b, f))
            return 0;
        if (f > 0) {
            lo = lam;
            flo = f;
            flo_raw = f;
            if (side == -1)
                fhi *= 0.5;
            side = -1;
        } else {
            hi = lam;
            fhi = f;
            if (f >= -c->oo->time_tol_s)
                return 0;
            if (side == 1)
                flo *= 0.5;
            side = 1;
        }
        if (isnan(hi)) {
            if (lam >= LAMBDA_MAX)
                return 0; /* cannot be kept: the fastest plan */
            lam = fmin(lam * 4.0, LAMBDA_MAX);
        } else if (isnan(lo)) {
            if (lam <= LAMBDA_MIN)
                return 0;
            lam = fmax(lam / 4.0, LAMBDA_MIN);
        } else {
            if (hi / lo < 1.003) /* a jump: the policy changes by a grid step here */
                break;
            double a = log(lo), z = log(hi);
            double t = isfinite(flo) ? a + (z - a) * flo / (flo - fhi) : 0.5 * (a + z);
            double m = 0.02 * (z - a);
            if (t < a + m)
                t = a + m;
            if (t > z - m)
                t = z - m;
            lam = exp(t);
        }
    }
    c->blk_lam[b] = isnan(hi) ? LAMBDA_MAX : hi;
    /* a block aiming inside the early tolerance of a passing point, where λ jumps over its aim:
     * the cheaper (later) side is as good when it is not late there */
    if (!isnan(lo) && block_in_window(c, b, flo_raw)) {
        c->blk_lam[b] = lo;
        return evaluate(c);
    }
    /* neither side is (the two ends are two ways of driving, e.g. a long climb in notch 5 or
     * in 6, that cost the same at the jump's price): the block's steps before a grid point take
     * a dearer price than the jump's, the rest a cheaper one, the point found by bisection, so
     * that the time moves with it in smaller steps.  The prices are spread[k] apart from the
     * jump's ends; of those that land inside the tolerance, the least fuel is kept.  A re-plan
     * (bounded: the cab waits for it) tries one spread with fewer steps. */
    if (c->blk_aim[b] < 0 && !isnan(lo) && !isnan(hi)) {
        static const double spread_plan[] = {1.05, 1.2, 1.5}, spread_replan[] = {1.2};
        const double *spread = c->replan ? spread_replan : spread_plan;
        size_t nspread = c->replan ? 1 : sizeof spread_plan / sizeof spread_plan[0];
        int best_m = -1, nbis = c->replan ? REPLAN_ITERS : 12;
        double best_fuel = INFINITY, best_sp = 1;
        for (size_t k = 0; k < nspread; k++) {
            int a = b > 0 ? station_grid(c, c->blk_end[b - 1]) : c->i0, z = station_grid(c, c->blk_end[b]);
            c->blk_lo[b] = lo / spread[k];
            c->blk_lam[b] = hi * spread[k];
            for (int it = 0; it < nbis && z - a > 1; it++) {
                int m = a + (z - a) / 2;
                c->blk_mix[b] = m;
                double f = evaluate(c) < 0 ? INFINITY : block_lateness(c, b);
                if (block_in_window(c, b, f)) {
                    if (c->work.s.fuel_l < best_fuel) {
                        best_fuel = c->work.s.fuel_l;
                        best_m = m;
                        best_sp = spread[k];
                    }
                    break;
                }
                if (f > 0)
                    a = m;
                else
                    z = m;
            }
        }
        c->blk_mix[b] = best_m;
        c->blk_lo[b] = lo / best_sp;
        c->blk_lam[b] = best_m >= 0 ? hi * best_sp : hi;
    }
    return evaluate(c);
}

/* The grid points of the segment in hand from the plan's state: i0 (the state's step, not
 * before st0's point) to iN (st1's). */
static void segment_bounds(const Ctx *c, int *i0, int *iN)
{
    *i0 = grid_index(c, c->plan.s.x_m);
    if (station_grid(c, c->st0) > *i0)
        *i0 = station_grid(c, c->st0);
    *iN = station_grid(c, c->st1);
    if (*iN <= *i0)
        *iN = *i0 + 1;
}

static int solve_segment(Ctx *c)
{
    const Line *l = c->line;
    double dwell = sim_dwell_left_s(&c->plan);
    c->dep_clock_s = c->plan.origin_depart_s + c->plan.s.t_s + dwell;
    if (c->tr_ready) {
        c->tr_ready = 0; /* the transitions in hand, from c->i0 (at or before the state's step) */
    } else {
        segment_bounds(c, &c->i0, &c->iN);
        if (build_transitions(c) < 0)
            return -1;
    }
    long nstate = (long)(c->iN - c->i0 + 1) * (c->J + 1);
    double *V = realloc(c->V, (size_t)nstate * sizeof *V);
    if (!V)
        return -1;
    c->V = V;
    double *lam = realloc(c->lam, (size_t)(c->iN - c->i0 + 1) * sizeof *lam);
    if (!lam)
        return -1;
    c->lam = lam;
    double *ub = realloc(c->ub, (size_t)(c->iN - c->i0 + 1) * sizeof *ub);
    if (!ub)
        return -1;
    c->ub = ub;
    c->ub_ok = 0;
    double lam0 = c->nblk > 0 ? c->blk_lam[c->nblk - 1] : LAMBDA_START;
    c->nblk = 1;
    c->blk_end[0] = c->st1;
    c->blk_lam[0] = lam0;
    c->blk_aim[0] = 0;
    c->blk_mix[0] = -1;
    /* passed earlier than this before its time, a passing point costs points under the policy */
    const double early_s = early_tol(c);
    const double aim_s = -fmax(0.0, early_s - EARLY_AIM_S);
    /* late as the engine judges it (its late events, optimize_plan_fault): a timing point
     * passed a fraction of a second after its time is late too */
    const double late_s = c->work.m.opt.late_tolerance_s;
    for (int split = 0; split < MAX_BLOCKS; split++) {
        /* Gauss–Seidel over the blocks: each block's λ moves the others' times a little */
        for (int round = 0, nround = c->replan ? REPLAN_ROUNDS : 4; round < nround; round++) {
            for (int b = 0; b < c->nblk; b++)
                if (solve_block(c, b) < 0)
                    return -1;
            int ok = 1;
            for (int b = 0; b < c->nblk; b++) {
                double f = block_lateness(c, b);
                /* a re-plan's block at the end of its price range is as good as it gets (late
                 * at the fastest, early at the cheapest): more rounds would not move it */
                int stuck = c->replan && (f > 0 ? c->blk_lam[b] >= LAMBDA_MAX : c->blk_lam[b] <= LAMBDA_MIN);
                ok &= (f <= late_s && f >= -3.0 * c->oo->time_tol_s) || block_in_window(c, b, f) || stuck;
            }
            if (ok || c->nblk == 1)
                break;
        }
        /* a timing point inside a block passed late, or else one passed too early: split the
         * block there (a late one first; the early one's block aims inside the tolerance) */
        int worst = -1, early = -1;
        double wf = late_s, we = early_s;
        for (int st = c->st0 + 1; st < c->st1; st++) {
            double f = lateness(c, st);
            int is_end = 0;
            for (int b = 0; b < c->nblk; b++)
                is_end |= c->blk_end[b] == st;
            if (!is_end && f > wf) {
                wf = f;
                worst = st;
            }
            if (!is_end && !c->line->stations[st].stop && -f > we) {
                we = -f;
                early = st;
            }
        }
        double aim = 0;
        if (worst < 0 && early >= 0) {
            worst = early;
            aim = aim_s;
        }
        if (worst < 0 || c->nblk >= MAX_BLOCKS)
            break;
        int b = 0;
        while (c->blk_end[b] < worst)
            b++;
        memmove(&c->blk_end[b + 1], &c->blk_end[b], (size_t)(c->nblk - b) * sizeof c->blk_end[0]);
        memmove(&c->blk_lam[b + 1], &c->blk_lam[b], (size_t)(c->nblk - b) * sizeof c->blk_lam[0]);
        memmove(&c->blk_aim[b + 1], &c->blk_aim[b], (size_t)(c->nblk - b) * sizeof c->blk_aim[0]);
        memmove(&c->blk_mix[b + 1], &c->blk_mix[b], (size_t)(c->nblk - b) * sizeof c->blk_mix[0]);
        memmove(&c->blk_lo[b + 1], &c->blk_lo[b], (size_t)(c->nblk - b) * sizeof c->blk_lo[0]);
        c->blk_mix[b] = c->blk_mix[b + 1] = -1;
        c->blk_end[b] = worst;
        c->blk_aim[b] = aim;
        c->nblk++;
    }
    c->rep->blocks += c->nblk;
    /* the last evaluation is the accepted one: append its controls, keep its state */
    for (int k = 0; k < c->ntrial; k++) {
        Row r = c->trial[k];
        r.km = round(r.km * 1e4) / 1e4;
        if (c->nrows > 0 && k == 0 && l->stations[c->st0].stop)
            r.km = c->rows[c->nrows - 1].km; /* after a stop: same km = wait for rest */
        if (c->nrows > 0 && c->rows[c->nrows - 1].notch == r.notch)
            continue;
        if (push_row(&c->rows, &c->nrows, &c->caprows, r.km, r.notch) < 0)
            return -1;
    }
    sim_copy(&c->plan, &c->work);
    return 0;
}

/* ---- the drive of the finished plan ---- */

typedef struct DriveCtx {
    OptimizeReport *rep;
    int cap, oom;
} DriveCtx;

static int add_point(DriveCtx *d, OptimizePoint p)
{
    OptimizeReport *r = d->rep;
    if (r->npts >= d->cap) {
        int nc = d->cap ? d->cap * 2 : 1024;
        OptimizePoint *q = realloc(r->pts, (size_t)nc * sizeof *q);
        if (!q) {
            d->oom = 1;
            return -1;
        }
        r->pts = q;
        d->cap = nc;
    }
    r->pts[r->npts++] = p;
    return 0;
}

/* A point per step: the state at the step's end with the control used over it (the row is
 * the step's start; the last row, with no step, adds nothing). */
static int drive_row(void *ctx, const Sim *sim, const SimRow *row)
{
    DriveCtx *d = ctx;
    OptimizeReport *r = d->rep;
    const SimState *s = &sim->s;
    /* the limit over the whole step, as the DP judged it: the plan is checked, not trusted
     * (the row is the step's start, the state now its end) */
    double x0 = row->km * 1000.0, v0 = row->speed_kmh / 3.6;
    if (s->x_m > x0 + 1e-9) {
        double e = sim_step_excess_kmh(sim, x0, v0, s->x_m, s->v_ms);
        if (e > r->max_excess_kmh) {
            r->max_excess_kmh = e;
            r->max_excess_km = row->km;
        }
    }
    if (r->npts > 0) {
        const OptimizePoint *p = &r->pts[r->npts - 1];
        if (s->x_m * 0.001 <= p->km + 1e-9 && s->t_s <= p->time_s + 1e-9)
            return 0; /* no step */
        if (p->speed_kmh <= 0 && row->time_s > p->time_s + 1e-6) /* the dwell: at rest until it left */
            if (add_point(d, (OptimizePoint){p->km, row->time_s, 0, p->notch, row->fuel_l}) < 0)
                return -1;
    }
    return add_point(d, (OptimizePoint){s->x_m * 0.001, s->t_s, s->v_ms * 3.6, row->notch, s->fuel_l});
}

/* The figures of a drive that ended (at rest) at station last, the timing points first … last
 * its part; counts0: the engine's event counts where the drive started (NULL: none). */
static void part_figures(OptimizeReport *rep, const Sim *sim, int first, int last, const int *counts0)
{
    const Line *line = sim->m.line;
    rep->fuel_l = sim->s.fuel_l;
    rep->time_s = sim->s.t_s;
    const TimingResult *tl = &sim->timing[last];
    rep->finished = tl->reached && tl->stopped;
    rep->delay_s = tl->reached ? tl->delay_s : NAN;
    rep->worst_delay_s = -INFINITY;
    rep->worst_delay_station = rep->missed_station = -1;
    for (int k = first; k <= last; k++) {
        const TimingResult *t = &sim->timing[k];
        if (t->reached && t->delay_s > rep->worst_delay_s) {
            rep->worst_delay_s = t->delay_s;
            rep->worst_delay_station = k;
        }
        if (line->stations[k].stop && !(t->reached && t->stopped) && rep->missed_station < 0)
            rep->missed_station = k;
    }
#define SINCE(kind) (sim->counts[kind] - (counts0 ? counts0[kind] : 0))
    rep->late_events = SINCE(EV_LATE);
    rep->decel_events = SINCE(EV_DECEL);
    rep->overspeed_events = SINCE(EV_OVERSPEED);
    rep->missed_stops = SINCE(EV_MISSED_STOP);
#undef SINCE
}

static int drive_plan(const Line *line, const Stock *stock, const SimOptions *opt, const OptimizeOptions *oo,
                      const Script *sc, int last, OptimizeReport *rep, EdError *err)
{
    Sim sim;
    if (sim_init(&sim, line, stock, opt, err) < 0)
        return -1;
    optimize_start_at(&sim, oo->from_station);
    ScriptCtl sctl;
    Controller ctl = script_controller(&sctl, sc);
    DriveCtx d = {rep, 0, 0};
    free(rep->pts);
    rep->pts = NULL;
    rep->npts = 0;
    rep->max_excess_kmh = -INFINITY;
    rep->max_excess_km = NAN;
    add_point(&d, (OptimizePoint){sim.s.x_m * 0.001, sim.s.t_s, sim.s.v_ms * 3.6, 0, sim.s.fuel_l}); /* the start */
    sim_run(&sim, &ctl, drive_row, &d);
    if (d.oom) {
        sim_free(&sim);
        return ed_fail(err, "", 0, "out of memory");
    }
    /* the run ends at rest at the last station (for a part, the script holds the brake) */
    part_figures(rep, &sim, oo->from_station + 1, last, NULL);
    sim_free(&sim);
    return 0;
}

int optimize_plan_fault(const OptimizeReport *rep, const Line *line, const SimOptions *opt, char *why, size_t n)
{
    const LineStation *st = line->stations;
    int m = rep->missed_station, w = rep->worst_delay_station;
    if (m >= 0)
        snprintf(why, n, "misses the stop at %s (km %g)", st[m].name, st[m].km);
    else if (!rep->finished)
        snprintf(why, n, "does not come to rest at its last station");
    else if (rep->max_excess_kmh > opt->overspeed_tolerance_kmh + 1e-3 || rep->overspeed_events > 0)
        snprintf(why, n, "goes %.1f km/h over the limit at km %.3f", fmax(rep->max_excess_kmh, 0), rep->max_excess_km);
    else if (rep->late_events > 0 && w >= 0)
        snprintf(why, n, "is late at %s (km %g) by %.0f s", st[w].name, st[w].km, rep->worst_delay_s);
    else if (rep->late_events > 0)
        snprintf(why, n, "is late at %d timing points", rep->late_events);
    else if (rep->decel_events > 0)
        snprintf(why, n, "causes %d harsh-braking alarm%s", rep->decel_events, rep->decel_events > 1 ? "s" : "");
    else {
        if (n)
            why[0] = 0;
        return 0;
    }
    return 1;
}

/* ---- the API ---- */

static void ctx_free(Ctx *c)
{
    sim_free(&c->plan);
    sim_free(&c->work);
    sim_free(&c->aux);
    ED_FREE_ALL(c->jmax, c->vmax_kmh, c->tr, c->raw, c->tr_at, c->V, c->lam, c->ub, c->rows, c->trial);
}

/* The DP's context for line, stock, opt and *oo (kept by pointer): the three simulations,
 * the controls, the grids and each grid point's highest speed.  Returns 0, or -1 with err. */
static int ctx_open(Ctx *c, const Line *line, const Stock *stock, const SimOptions *opt, const OptimizeOptions *oo,
                    OptimizeReport *rep, EdError *err)
{
    memset(c, 0, sizeof *c);
    c->line = line;
    c->oo = oo;
    c->rep = rep;
    if (sim_init(&c->plan, line, stock, opt, err) < 0)
        return -1;
    if (sim_init(&c->work, line, stock, opt, err) < 0) {
        sim_free(&c->plan);
        return -1;
    }
    if (sim_init(&c->aux, line, stock, opt, err) < 0) {
        sim_free(&c->plan);
        sim_free(&c->work);
        return -1;
    }
    for (int n = 0; n <= STOCK_NOTCHES; n++)
        c->ctl[n] = n;
    for (int k = 1; k <= NBRAKE; k++)
        c->ctl[STOCK_NOTCHES + k] = -stock->brake_max_position * k / NBRAKE;
    c->dx_m = c->work.m.dx_m;
    c->dv_ms = oo->dv_kmh / 3.6;
    c->alarm_ms2 = opt->decel_alarm_ms2;
    c->J = (int)ceil(stock->max_speed_kmh / oo->dv_kmh - 1e-9);
    c->ngrid = (int)ceil(c->work.m.length_m / c->dx_m - 1e-9) + 1;
    c->jmax = malloc((size_t)c->ngrid * sizeof *c->jmax);
    c->vmax_kmh = malloc((size_t)c->ngrid * sizeof *c->vmax_kmh);
    if (!c->jmax || !c->vmax_kmh) {
        ctx_free(c);
        return ed_fail(err, "", 0, "out of memory");
    }
    for (int i = 0; i < c->ngrid; i++) {
        c->vmax_kmh[i] = sim_max_kmh(&c->work, grid_x(c, i) / 1000.0);
        int j = (int)floor(c->vmax_kmh[i] / oo->dv_kmh + 1e-9);
        c->jmax[i] = j < 0 ? 0 : j > c->J ? c->J : j;
    }
    return 0;
}

int optimize_plan(const Line *line, const Stock *stock, const SimOptions *opt, const OptimizeOptions *oo_in,
                  Script *out, OptimizeReport *rep_out, EdError *err)
{
    double t0 = now_s();
    OptimizeOptions oo = *oo_in;
    OptimizeReport rep_local, *rep = rep_out ? rep_out : &rep_local;
    memset(rep, 0, sizeof *rep);
    memset(out, 0, sizeof *out);
    int last = oo.to_station < 0 ? line->nstations - 1 : oo.to_station;
    if (!(oo.dv_kmh >= 0.05 && oo.dv_kmh <= 10))
        return ed_fail(err, "", 0, "speed grid %g km/h is outside 0.05 … 10 km/h", oo.dv_kmh);
    if (!(oo.margin_pct >= 0 && oo.margin_pct < 50))
        return ed_fail(err, "", 0, "margin %g %% is outside 0 … 50 %%", oo.margin_pct);
    if (oo.from_station < 0 || last >= line->nstations || oo.from_station >= last)
        return ed_fail(err, "", 0, "the part to optimise must run from a station to a later one");
    if (!line->stations[oo.from_station].stop || !line->stations[last].stop)
        return ed_fail(err, "", 0, "the part to optimise must start and end at scheduled stops");
    Ctx c;
    if (ctx_open(&c, line, stock, opt, &oo, rep, err) < 0)
        return -1;
    optimize_start_at(&c.plan, oo.from_station);
    for (int st = oo.from_station; st < last;) {
        int nx = st + 1;
        while (nx < last && !line->stations[nx].stop)
            nx++;
        c.st0 = st;
        c.st1 = nx;
        if (solve_segment(&c) < 0) {
            ctx_free(&c);
            optimize_report_free(rep);
            return ed_fail(err, "", 0, "out of memory, or the segment %s – %s cannot be driven",
                           line->stations[st].name, line->stations[nx].name);
        }
        rep->segments++;
        st = nx;
    }
    /* the script: the plan's rows */
    out->rows = malloc((size_t)(c.nrows > 0 ? c.nrows : 1) * sizeof *out->rows);
    if (!out->rows) {
        ctx_free(&c);
        return ed_fail(err, "", 0, "out of memory");
    }
    for (int k = 0; k < c.nrows; k++)
        out->rows[k] = (ScriptRow){c.rows[k].km, c.rows[k].notch};
    out->n = c.nrows;
    ed_strlcpy(out->line_id, line->id, sizeof out->line_id);
    ed_strlcpy(out->stock_id, stock->id, sizeof out->stock_id);
    ctx_free(&c);
    int rc = drive_plan(line, stock, opt, &oo, out, last, rep, err);
    rep->elapsed_s = now_s() - t0;
    if (rc == 0 && NEVER(!optimize_plan_sane(out, rep, stock)))
        rc = ed_fail(err, "", 0, "the plan goes back in km or time, or uses a notch out of range (a bug)");
    if (rc < 0) {
        script_free(out);
        optimize_report_free(rep);
    }
    if (!rep_out)
        optimize_report_free(rep);
    return rc;
}

int optimize_plan_sane(const Script *plan, const OptimizeReport *rep, const Stock *stock)
{
    for (int k = 0; plan && k < plan->n; k++) {
        const ScriptRow *r = &plan->rows[k];
        if (!(r->notch >= -stock->brake_max_position && r->notch <= STOCK_NOTCHES) || !isfinite(r->km)
            || (k > 0 && r->km < plan->rows[k - 1].km))
            return 0;
    }
    for (int k = 0; rep && k < rep->npts; k++) {
        const OptimizePoint *p = &rep->pts[k];
        if (!isfinite(p->km) || !isfinite(p->time_s)
            || (k > 0 && (p->km < rep->pts[k - 1].km || p->time_s < rep->pts[k - 1].time_s)))
            return 0;
    }
    return 1;
}

/* ---- the ghost ---- */

int optimize_ghost_at(const OptimizeReport *rep, double time_s, OptimizePoint *out)
{
    if (!rep || rep->npts == 0)
        return -1;
    const OptimizePoint *p = rep->pts;
    int n = rep->npts;
    if (time_s <= p[0].time_s) {
        *out = p[0];
        out->notch = n > 1 ? p[1].notch : p[0].notch;
        return 0;
    }
    if (time_s >= p[n - 1].time_s) {
        *out = p[n - 1];
        return 0;
    }
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (p[mid].time_s <= time_s)
            lo = mid;
        else
            hi = mid;
    }
    double span = p[hi].time_s - p[lo].time_s;
    double f = span > 0 ? (time_s - p[lo].time_s) / span : 0;
    out->time_s = time_s;
    out->km = p[lo].km + f * (p[hi].km - p[lo].km);
    out->speed_kmh = p[lo].speed_kmh + f * (p[hi].speed_kmh - p[lo].speed_kmh);
    out->fuel_l = p[lo].fuel_l + f * (p[hi].fuel_l - p[lo].fuel_l);
    out->notch = p[hi].notch;
    return 0;
}

double optimize_coast_from_km(const OptimizeReport *rep, double km)
{
    if (!rep)
        return NAN;
    for (int k = 1; k < rep->npts; k++) {
        const OptimizePoint *a = &rep->pts[k - 1], *b = &rep->pts[k];
        if (a->km + 1e-9 < km)
            continue;
        /* b's notch is the control over the step that starts at a */
        if (b->notch == 0 && k >= 1 && a->notch > 0)
            return a->km;
    }
    return NAN;
}

/* ---- re-planning from the train's state (the cab's DAS, issue 15) ---- */

/* A segment's transitions kept by a re-planner: built from grid point i0 (the first re-plan's,
 * or the previous stop's when prepared) to iN, the stop st1's; complete when tb_i == iN.
 * They depend on the grid and the stop only (not on λ, the clock or the state), so every
 * re-plan towards st1 from a step at or past i0 uses them: the DP rows before its own step
 * are valued too and never visited (the choice is the same, to the bit). */
typedef struct TrSet {
    int      st1, i0, iN; /* st1 < 0: none */
    int      tb_i, tb_raw_step, tb_raw_j;
    Tr      *tr;
    long     ntr, captr;
    long    *tr_at;
    long     capstate;
    RawStep *raw;
} TrSet;

struct OptimizeReplanner {
    Ctx             c;   /* kept between re-plans: the grids, the buffers, the last λ */
    OptimizeOptions oo;
    TrSet           set[2]; /* the segment in hand and the next one (prepared) */
    int             prep_st1; /* the stop of the segment optimize_replanner_prepare builds */
};

/* Lend set k's buffers to the re-planner's context (rp_lend) and take them back (rp_keep):
 * the context owns none between calls. */
static void rp_lend(OptimizeReplanner *rp, int k)
{
    Ctx *c = &rp->c;
    TrSet *t = &rp->set[k];
    c->st1 = t->st1;
    c->i0 = t->i0;
    c->iN = t->iN;
    c->tb_i = t->tb_i;
    c->tb_raw_step = t->tb_raw_step;
    c->tb_raw_j = t->tb_raw_j;
    c->tr = t->tr;
    c->ntr = t->ntr;
    c->captr = t->captr;
    c->tr_at = t->tr_at;
    c->capstate = t->capstate;
    c->raw = t->raw;
}

static void rp_keep(OptimizeReplanner *rp, int k)
{
    Ctx *c = &rp->c;
    TrSet *t = &rp->set[k];
    *t = (TrSet){c->st1, c->i0, c->iN, c->tb_i, c->tb_raw_step, c->tb_raw_j, c->tr, c->ntr, c->captr, c->tr_at, c->capstate, c->raw};
    c->tr = NULL;
    c->tr_at = NULL;
    c->raw = NULL;
    c->ntr = c->captr = c->capstate = 0;
}

OptimizeReplanner *optimize_replanner_new(const Line *line, const Stock *stock, const SimOptions *opt,
                                          const OptimizeOptions *oo, EdError *err)
{
    if (!(oo->dv_kmh >= 0.05 && oo->dv_kmh <= 10)) {
        ed_fail(err, "", 0, "speed grid %g km/h is outside 0.05 … 10 km/h", oo->dv_kmh);
        return NULL;
    }
    OptimizeReplanner *rp = calloc(1, sizeof *rp);
    if (!rp) {
        ed_fail(err, "", 0, "out of memory");
        return NULL;
    }
    rp->oo = *oo;
    if (ctx_open(&rp->c, line, stock, opt, &rp->oo, NULL, err) < 0) {
        free(rp);
        return NULL;
    }
    rp->c.replan = 1;
    rp->set[0].st1 = rp->set[1].st1 = rp->prep_st1 = -1;
    return rp;
}

void optimize_replanner_free(OptimizeReplanner *rp)
{
    if (!rp)
        return;
    ctx_free(&rp->c);
    for (int k = 0; k < 2; k++)
        ED_FREE_ALL(rp->set[k].tr, rp->set[k].tr_at, rp->set[k].raw);
    free(rp);
}

void optimize_replanner_forget(OptimizeReplanner *rp)
{
    rp->set[0].st1 = rp->set[1].st1 = rp->prep_st1 = -1;
}

int optimize_replanner_prepare(OptimizeReplanner *rp, const Sim *from, double budget_s)
{
    Ctx *c = &rp->c;
    const Line *l = c->line;
    if (from->s.finished || from->s.next_station >= l->nstations)
        return 1;
    int sa = line_next_stop(l, from->s.next_station);
    if (sa >= l->nstations - 1)
        return 1; /* the terminus next: nothing after it */
    int sb = line_next_stop(l, sa + 1);
    int i0 = station_grid(c, sa), iN = station_grid(c, sb);
    if (iN <= i0)
        iN = i0 + 1;
    int k = rp->set[0].st1 == sb ? 0 : rp->set[1].st1 == sb ? 1 : -1;
    if (k >= 0 && rp->set[k].i0 <= i0 && rp->set[k].iN == iN && rp->set[k].tb_i == iN)
        return 1; /* ready */
    OptimizeReport dummy = {0};
    c->rep = &dummy;
    if (k < 0 || rp->set[k].i0 > i0 || rp->set[k].iN != iN) {
        /* not the segment the train is in (which the re-plans on the move use) */
        int cur = line_next_stop(l, from->s.next_station);
        k = rp->set[0].st1 == cur ? 1 : 0;
        rp_lend(rp, k);
        c->st1 = sb;
        c->i0 = i0;
        c->iN = iN;
        if (build_begin(c) < 0) {
            c->st1 = -1;
            rp_keep(rp, k);
            return -1;
        }
    } else {
        rp_lend(rp, k);
    }
    rp->prep_st1 = sb;
    int done = build_more(c, now_s() + budget_s);
    if (done < 0)
        c->st1 = -1;
    rp_keep(rp, k);
    c->rep = NULL;
    return done;
}

int optimize_replan(OptimizeReplanner *rp, const Sim *from, OptimizeReport *rep, EdError *err)
{
    double t0 = now_s();
    Ctx *c = &rp->c;
    const Line *l = c->line;
    memset(rep, 0, sizeof *rep);
    int ns = from->s.next_station;
    if (from->s.finished || ns >= l->nstations)
        return ed_fail(err, "", 0, "the train is past its last station: nothing to plan");
    int st1 = line_next_stop(l, ns);
    c->rep = rep;
    c->st0 = ns - 1;
    c->st1 = st1;
    c->nrows = 0;
    sim_copy(&c->plan, from);
    /* the transitions: a set towards st1 from at or before the state's step (prepared, or an
     * earlier re-plan's), finished if need be; else built here, in the set not being prepared */
    int i0, iN;
    segment_bounds(c, &i0, &iN);
    int sk = -1;
    for (int q = 0; q < 2 && sk < 0; q++)
        if (rp->set[q].st1 == st1 && rp->set[q].iN == iN && rp->set[q].i0 <= i0 && iN - i0 >= 3)
            sk = q;
    int fresh = sk < 0;
    if (fresh)
        sk = rp->set[0].st1 == rp->prep_st1 && rp->prep_st1 >= 0 ? 1 : 0;
    rp_lend(rp, sk);
    c->st1 = st1; /* rp_lend set the set's */
    if (fresh) {
        c->i0 = i0;
        c->iN = iN;
    }
    int built = 0;
    if (fresh ? build_begin(c) == 0 && (built = build_more(c, INFINITY)) == 1
              : c->tb_i == c->iN || (built = build_more(c, INFINITY)) == 1) {
        if (built)
            rep->dp_states += (long)(c->iN - c->i0 + 1) * (c->J + 1);
        c->tr_ready = 1;
    } else {
        c->st1 = -1;
        rp_keep(rp, sk);
        return ed_fail(err, "", 0, "out of memory");
    }
    int solved = solve_segment(c);
    rp_keep(rp, sk);
    if (solved < 0)
        return ed_fail(err, "", 0, "out of memory, or no drive from km %.3f at %.1f km/h reaches %s", from->s.x_m / 1000.0,
                       from->s.v_ms * 3.6, l->stations[st1].name);
    rep->segments = 1;
    /* the points: the accepted trial's controls driven again from the state (the same steps) */
    Sim *a = &c->aux;
    sim_copy(a, from);
    DriveCtx d = {rep, 0, 0};
    rep->max_excess_kmh = -INFINITY;
    rep->max_excess_km = NAN;
    add_point(&d, (OptimizePoint){a->s.x_m * 0.001, a->s.t_s, a->s.v_ms * 3.6, a->s.notch, a->s.fuel_l});
    for (int k = 0; k < c->ntrial && !d.oom; k++) {
        sim_step(a, c->trial[k].notch);
        drive_row(&d, a, sim_row(a));
    }
    if (d.oom) {
        optimize_report_free(rep);
        return ed_fail(err, "", 0, "out of memory");
    }
    part_figures(rep, a, ns, st1, from->counts);
    rep->elapsed_s = now_s() - t0;
    return 0;
}
