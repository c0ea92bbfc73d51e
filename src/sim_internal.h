/* sim_internal.h — the engine's own layout (sim.c alone): the parts of Model, SimState and
 * Sim that sim.h shows only as opaque storage (SimModelPriv, SimStatePriv, SimRowPriv).
 * Other rooms read the engine through sim.h and never see these. */
#ifndef ED_SIM_INTERNAL_H
#define ED_SIM_INTERNAL_H

#include "sim.h"

/* may_alias: the storage is declared as bytes in sim.h and used only through these types */
typedef struct __attribute__((may_alias)) ModelTables {
    /* traction.csv per notch and whole km/h: N = a + b·v_kmh in the km/h cell [k, k + 1),
     * te_split[k] when a row's speed lies inside the cell; the stock's alone (shared by copies) */
    struct TeCoef { double a, b; } *te;   /* (STOCK_NOTCHES + 1) × te_nk */
    int          te_nk;                   /* cells: up to the table's last speed, then constant */
    unsigned char te_split[512];
    double       te_k;                    /* traction share / m_eff: table N to m/s² */
    double       te_cap;                  /* traction cap over the share, in table N */
    /* fuel.csv in the form the step uses, per gear and traction notch, v in m/s (model_tune) */
    double       gear2_ms, gear1_ms; /* second gear from gear2_ms, first again below gear1_ms */
    double       gear2_kmh;          /* the shift speed, km/h */
    double       fuel_a[STOCK_GEARS][STOCK_NOTCHES + 1], fuel_b[STOCK_GEARS][STOCK_NOTCHES + 1]; /* l/s = a + b·v, whole unit, fuel share in */
    double      *grid_alt_m;        /* mean altitude of the mass points, head at grid point k (ngrid + 1) */
    long         ngrid;             /* the last grid point (the line's end) */
    double      *station_x_m;       /* each station's position, m, then INFINITY */
    double      *judge_x_m;         /* short of this a step past no crossing needs no station judged */
} ModelTables;

typedef struct __attribute__((may_alias)) StateCarry {
    double win_x_m, win_w;  /* harsh braking: start of the 100 m window and v² there */
    double win_end_m;       /* and its end (0: not known yet) */
    int    win_open;        /* a window is under way (a split step, Δx not the window) */
    double run_x0_m, run_x1_m, run_kmh; /* the run of equal train limit the head is in (overspeed) */
    int    run_id;
    /* the end of the last step, reused at the start of the next (sim.c): v², the force
     * (not gravity), the mean altitude, the next grid point and the altitude there */
    int    fsal_ok;
    double fsal_x, fsal_v, fsal_w, fsal_notch, fsal_a, fsal_eff, fsal_res, fsal_alt, fsal_next, fsal_alt_next;
    long   fsal_k;          /* grid index of fsal_next */
} StateCarry;

typedef struct __attribute__((may_alias)) RowSrc { /* the step's start */
    int stale, gear, has_delay; /* stale: 1 the row is to be filled, 2 the state's own row (sim_place) */
    double x0_m, v0_ms, t0_s, fuel0_l, rest0_s, delay_s, effort_N, resist_N; /* resist_N: no gravity */
} RowSrc;

_Static_assert(sizeof(ModelTables) <= SIM_MODEL_PRIV_BYTES && _Alignof(ModelTables) <= 16, "SIM_MODEL_PRIV_BYTES");
_Static_assert(sizeof(StateCarry) <= SIM_STATE_PRIV_BYTES && _Alignof(StateCarry) <= 16, "SIM_STATE_PRIV_BYTES");
_Static_assert(sizeof(RowSrc) <= SIM_ROW_PRIV_BYTES && _Alignof(RowSrc) <= 16, "SIM_ROW_PRIV_BYTES");

/* The private parts, const as their owner is. */
#define TAB(m) _Generic((m), const Model *: (const ModelTables *)(const void *)(m)->priv.opaque, \
                              Model *: (ModelTables *)(void *)(m)->priv.opaque)
#define CARRY(s) _Generic((s), const SimState *: (const StateCarry *)(const void *)(s)->priv.opaque, \
                                SimState *: (StateCarry *)(void *)(s)->priv.opaque)
#define ROWSRC(sim) _Generic((sim), const Sim *: (const RowSrc *)(const void *)(sim)->rowsrc.opaque, \
                                    Sim *: (RowSrc *)(void *)(sim)->rowsrc.opaque)

#endif
