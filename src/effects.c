#include "effects.h"

#include "csv.h"
#include "err.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

extern const EffectDef effect_curve, effect_tunnel, effect_wind, effect_mass, effect_traction,
    effect_davis, effect_starting, effect_adhesion, effect_aux, effect_derate, effect_lowadh, effect_localres, effect_fuelscale;

/* The registry: one line per effect. */
const EffectDef *const effect_registry[] = {
    &effect_curve, &effect_tunnel, &effect_wind, &effect_mass, &effect_traction,
    &effect_davis, &effect_starting, &effect_adhesion, &effect_aux, &effect_derate, &effect_lowadh,
    &effect_localres, &effect_fuelscale, NULL,
};

const EffectDef *effect_find(const char *name)
{
    for (int i = 0; effect_registry[i]; i++)
        if (strcmp(effect_registry[i]->name, name) == 0)
            return effect_registry[i];
    return NULL;
}

int effect_index(const EffectDef *def)
{
    for (int e = 0; effect_registry[e]; e++)
        if (effect_registry[e] == def)
            return e;
    return -1;
}

int effect_implausible(const EffectInst *e, const TrainParams *stock, char *why, size_t n)
{
    return e->def->implausible && e->def->implausible(e->p, stock, why, n);
}

char *effect_mask_names(unsigned mask, char *buf, size_t n)
{
    buf[0] = 0;
    for (int e = 0; effect_registry[e] && e < 32; e++)
        if (mask & (1u << e))
            snprintf(buf + strlen(buf), n - strlen(buf), "%s%s", buf[0] ? ", " : "", effect_registry[e]->name);
    return buf;
}

int effect_refuse(char *why, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, n, fmt, ap);
    va_end(ap);
    return 1;
}

int effect_on_stretch(double x_m, double from_km, double to_km)
{
    double km = x_m / 1000.0;
    return km >= from_km && km < to_km;
}

int effect_sizes_possible(const EffectDef *def, double lo, double hi)
{
    return !def->size.known || (hi >= def->size.min && lo <= def->size.max);
}

static int has_probes(const EffectDef *def)
{
    return def->nprobes > 0 && (def->probe || def->probe_nset > 0);
}

int effect_nprobes(const EffectDef *def)
{
    return has_probes(def) ? def->nprobes : 1;
}

void effect_probe(const EffectDef *def, int k, const TrainParams *tp, EffectInst *out)
{
    memset(out, 0, sizeof *out);
    out->def = def;
    for (int i = 0; i < def->nparams; i++)
        out->p[i] = def->params[i].def;
    if (def->inherit)
        def->inherit(out->p, tp);
    if (!has_probes(def))
        return;
    if (def->probe)
        def->probe(k, out->p, tp);
    else
        memcpy(out->p, def->probe_p[k], (size_t)def->probe_nset * sizeof out->p[0]);
}

void effect_at_size(const EffectDef *def, int k, const TrainParams *tp, double size, EffectInst *out)
{
    effect_probe(def, k, tp, out);
    for (int i = 0; i < def->nparams; i++)
        if (def->params[i].fit)
            out->p[i] = def->neutral[i] + size * (out->p[i] - def->neutral[i]);
}

int effect_param_index(const EffectDef *def, const char *key)
{
    for (int i = 0; i < def->nparams; i++)
        if (strcmp(def->params[i].key, key) == 0)
            return i;
    return -1;
}

static int set_param(const EffectDef *def, EffectInst *out, int i, const char *text, char *why, size_t n)
{
    const EffectParam *p = &def->params[i];
    if (p->names) {
        for (int k = 0; p->names[k]; k++)
            if (strcmp(p->names[k], text) == 0) {
                out->p[i] = k;
                return 0;
            }
        int len = snprintf(why, n, "%s: %s '%s' is not one of", def->name, p->key, text);
        for (int k = 0; p->names[k] && len > 0 && (size_t)len < n; k++)
            len += snprintf(why + len, n - (size_t)len, " %s", p->names[k]);
        return -1;
    }
    double v;
    if (csv_parse_double(text, &v) < 0) {
        snprintf(why, n, "%s: %s '%s' is not a number", def->name, p->key, text);
        return -1;
    }
    if (v < p->lo || v > p->hi) {
        snprintf(why, n, "%s: %s = %g is outside %g … %g %s", def->name, p->key, v, p->lo, p->hi, p->unit);
        return -1;
    }
    out->p[i] = v;
    return 0;
}

int effect_parse(const char *name, const char *value, EffectInst *out, char *why, size_t n)
{
    const EffectDef *def = effect_find(name);
    if (!def) {
        int len = snprintf(why, n, "unknown effect '%s' (known:", name);
        for (int i = 0; effect_registry[i] && len > 0 && (size_t)len < n; i++)
            len += snprintf(why + len, n - (size_t)len, " %s", effect_registry[i]->name);
        if (len > 0 && (size_t)len < n)
            snprintf(why + len, n - (size_t)len, ")");
        return -1;
    }
    memset(out, 0, sizeof *out);
    out->def = def;
    for (int i = 0; i < def->nparams; i++)
        out->p[i] = def->params[i].def;
    if (!value || !*value)
        return 0;
    char buf[256];
    if (ed_strlcpy(buf, value, sizeof buf) >= sizeof buf) {
        snprintf(why, n, "%s: parameters too long", name);
        return -1;
    }
    if (!strchr(buf, ':')) { /* a bare value sets the first parameter */
        if (def->nparams == 0) {
            snprintf(why, n, "%s takes no parameters", name);
            return -1;
        }
        return set_param(def, out, 0, buf, why, n);
    }
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ')
            tok++;
        char *colon = strchr(tok, ':');
        if (!colon) {
            snprintf(why, n, "%s: '%s' is not key:value", name, tok);
            return -1;
        }
        *colon = '\0';
        int i = effect_param_index(def, tok);
        if (i < 0) {
            int len = snprintf(why, n, "%s has no parameter '%s' (it has:", name, tok);
            for (int k = 0; k < def->nparams && len > 0 && (size_t)len < n; k++)
                len += snprintf(why + len, n - (size_t)len, " %s", def->params[k].key);
            if (len > 0 && (size_t)len < n)
                snprintf(why + len, n - (size_t)len, ")");
            return -1;
        }
        if (set_param(def, out, i, colon + 1, why, n) < 0)
            return -1;
    }
    return 0;
}

int effect_parse_arg(const char *arg, EffectInst *out, char *why, size_t n)
{
    char name[64];
    const char *eq = strchr(arg, '=');
    size_t k = eq ? (size_t)(eq - arg) : strlen(arg);
    if (k == 0 || k >= sizeof name) {
        snprintf(why, n, "bad effect '%s': expected NAME[=K:V,...]", arg);
        return -1;
    }
    memcpy(name, arg, k);
    name[k] = '\0';
    return effect_parse(name, eq ? eq + 1 : "", out, why, n);
}

int effects_enable(EffectSet *set, const EffectInst *inst)
{
    for (int i = 0; i < set->n; i++)
        if (set->e[i].def == inst->def) {
            set->e[i] = *inst;
            return 0;
        }
    if (set->n >= EFFECT_MAX)
        return -1;
    set->e[set->n++] = *inst;
    return 0;
}

void effects_disable(EffectSet *set, const char *name)
{
    for (int i = 0; i < set->n; i++)
        if (strcmp(set->e[i].def->name, name) == 0) {
            memmove(&set->e[i], &set->e[i + 1], (size_t)(set->n - i - 1) * sizeof set->e[0]);
            set->n--;
            return;
        }
}

const EffectInst *effects_get(const EffectSet *set, const char *name)
{
    for (int i = 0; i < set->n; i++)
        if (strcmp(set->e[i].def->name, name) == 0)
            return &set->e[i];
    return NULL;
}

void effect_format(const EffectInst *inst, char *buf, size_t n)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int i = 0; i < inst->def->nparams && len < n; i++) {
        const EffectParam *p = &inst->def->params[i];
        double v = inst->p[i];
        if (isnan(v))
            continue;
        int k;
        if (p->names)
            k = snprintf(buf + len, n - len, "%s%s:%s", len ? "," : "", p->key, p->names[(int)v]);
        else
            k = snprintf(buf + len, n - len, "%s%s:%.6g", len ? "," : "", p->key, v);
        if (k < 0)
            break;
        len += (size_t)k;
    }
}
