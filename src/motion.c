/* motion.c — the motion inside one engine step (motion.h). */
#include "motion.h"

/* The Hermite cubic on s = (t − t0)/T ∈ [0, 1]: position and speed. */
static void hermite(const MotionStep *m, double s, double *x, double *v)
{
    double T = m->t1_s - m->t0_s, d = m->x1_m - m->x0_m;
    double s2 = s * s, s3 = s2 * s;
    double h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    double p = m->x0_m + T * m->v0_ms * h10 + d * h01 + T * m->v1_ms * h11;
    double q = m->v0_ms * (3 * s2 - 4 * s + 1) + d / T * (6 * s - 6 * s2) + m->v1_ms * (3 * s2 - 2 * s);
    *x = p < m->x0_m ? m->x0_m : p > m->x1_m ? m->x1_m : p;
    *v = q > 0 ? q : 0;
}

void motion_at_time(const MotionStep *m, double t_s, double *x_m, double *v_ms)
{
    double T = m->t1_s - m->t0_s;
    if (!(T > 0)) {
        *x_m = t_s <= m->t0_s ? m->x0_m : m->x1_m;
        *v_ms = t_s <= m->t0_s ? m->v0_ms : m->v1_ms;
        return;
    }
    double s = (t_s - m->t0_s) / T;
    hermite(m, s < 0 ? 0 : s > 1 ? 1 : s, x_m, v_ms);
}

double motion_at_x(const MotionStep *m, double x_m, double *v_ms)
{
    double T = m->t1_s - m->t0_s;
    if (!(T > 0) || x_m <= m->x0_m) {
        *v_ms = m->v0_ms;
        return m->t0_s;
    }
    if (x_m >= m->x1_m) {
        *v_ms = m->v1_ms;
        return m->t1_s;
    }
    /* x(s) rises over the step (the speed stays positive inside it): bisection */
    double lo = 0, hi = 1, x, v;
    for (int it = 0; it < 50 && hi - lo > 1e-12; it++) {
        double mid = 0.5 * (lo + hi);
        hermite(m, mid, &x, &v);
        if (x < x_m)
            lo = mid;
        else
            hi = mid;
    }
    hermite(m, 0.5 * (lo + hi), &x, v_ms);
    return m->t0_s + 0.5 * (lo + hi) * T;
}
