/* railml.c — railML 3.x and 2.x infrastructure (a documented subset, railml.h) as a line directory. */
#include "railml.h"

#include <libxml/parser.h>
#include <libxml/tree.h>

#include "dynlib.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define RML_MAX_M        1.0e7 /* 10 000 km, the line loader's bound */
#define RML_MAX_GRADIENT 100.0 /* ‰, the line loader's bound */
#define RML_MIN_RADIUS   50.0  /* m, the line loader's bound */
#define RML_TOL_M        0.5   /* positions this close are the same place */
#define RML_MAX_ITEMS    1000000

/* libxml2, loaded when a railML file is first read (dynlib.h): the calls below read as its own */
#define XML_FUNCS(X)                                                                                               \
    X(xmlNewParserCtxt) X(xmlCtxtReadMemory) X(xmlCtxtGetLastError) X(xmlDocGetRootElement) X(xmlFreeDoc)         \
    X(xmlFreeParserCtxt) X(xmlGetLineNo) X(xmlGetProp) X(xmlFree)
DYNLIB_TABLE(xml_lib, XML_FUNCS, "libxml2.so.2", "libxml2", "libxml2 (railML)");
#define xmlNewParserCtxt DYNLIB_FN(xml_lib, xmlNewParserCtxt)
#define xmlCtxtReadMemory DYNLIB_FN(xml_lib, xmlCtxtReadMemory)
#define xmlCtxtGetLastError DYNLIB_FN(xml_lib, xmlCtxtGetLastError)
#define xmlDocGetRootElement DYNLIB_FN(xml_lib, xmlDocGetRootElement)
#define xmlFreeDoc DYNLIB_FN(xml_lib, xmlFreeDoc)
#define xmlFreeParserCtxt DYNLIB_FN(xml_lib, xmlFreeParserCtxt)
#define xmlGetLineNo DYNLIB_FN(xml_lib, xmlGetLineNo)
#define xmlGetProp DYNLIB_FN(xml_lib, xmlGetProp)
#undef xmlFree
#define xmlFree DYNLIB_FN(xml_lib, xmlFree) /* a variable: the library's free function */

typedef struct Ctx {
    const char *path;
    EdError    *err;
    double      L, origin_m; /* the netElement's length; the measure at its start */
    const char *net;         /* its id */
} Ctx;

typedef struct Item { double from_m, to_m, value; int line; char id[64]; } Item;

static int line_of(xmlNodePtr n)
{
    long l = n ? xmlGetLineNo(n) : 0;
    return l > 0 && l < 1000000000L ? (int)l : 0;
}

/* "FILE:LINE: ELEMENT ID: message" */
__attribute__((format(printf, 3, 4))) static int efail(Ctx *c, xmlNodePtr n, const char *fmt, ...)
{
    char msg[ED_ERR_MSG];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return ed_fail(c->err, c->path, line_of(n), "%s", msg);
}

static int is_el(xmlNodePtr n, const char *name)
{
    return n && n->type == XML_ELEMENT_NODE && strcmp((const char *)n->name, name) == 0;
}

static xmlNodePtr child(xmlNodePtr n, const char *name)
{
    for (xmlNodePtr c = n ? n->children : NULL; c; c = c->next)
        if (is_el(c, name))
            return c;
    return NULL;
}

static int count_children(xmlNodePtr n, const char *name)
{
    int k = 0;
    for (xmlNodePtr c = n ? n->children : NULL; c; c = c->next)
        k += is_el(c, name);
    return k;
}

/* the attribute's value into buf (cut to n); 1 when present */
/* src into dst (n bytes), a name too long cut at a character's boundary, never inside one
 * (a cut UTF-8 sequence would be refused as bad UTF-8 by the line loader; issue 28) */
static void name_copy(char *dst, const char *src, size_t n)
{
    size_t len = ed_strlcpy(dst, src, n);
    if (len < n)
        return;
    size_t k = n - 1;
    while (k > 0 && ((unsigned char)src[k] & 0xC0) == 0x80)
        k--;
    dst[k] = '\0';
}

static int attr(xmlNodePtr n, const char *name, char *buf, size_t nb)
{
    xmlChar *v = xmlGetProp(n, (const xmlChar *)name);
    if (!v)
        return 0;
    name_copy(buf, (const char *)v, nb); /* a long value cut at a character's boundary */
    xmlFree(v);
    return 1;
}

/* "gradientCurve g1" for messages */
static const char *who(xmlNodePtr n, char *buf, size_t nb)
{
    char id[64] = "";
    attr(n, "id", id, sizeof id);
    snprintf(buf, nb, "%s%s%s", (const char *)n->name, *id ? " " : "", id);
    return buf;
}

/* a number attribute: 1 present (in *v), 0 absent, -1 not a number (err) */
static int num_attr(Ctx *c, xmlNodePtr n, const char *name, double *v)
{
    char s[64], w[128];
    if (!attr(n, name, s, sizeof s))
        return 0;
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    while (*end == ' ')
        end++;
    /* xs:double's decimal form only: strtod would also read 0x1388 as 5000 (issue 28) */
    if (!*s || *end || !isfinite(*v) || s[strspn(s, "0123456789+-.eE \t\r\n")] != '\0')
        return efail(c, n, "%s: %s '%s' is not a number", who(n, w, sizeof w), name, s);
    return 1;
}

static int need_num(Ctx *c, xmlNodePtr n, const char *name, const char *what, double *v)
{
    char w[128];
    int r = num_attr(c, n, name, v);
    if (r == 0)
        return efail(c, n, "%s: no %s (%s, required here)", who(n, w, sizeof w), name, what);
    return r < 0 ? -1 : 0;
}

/* a position on the netElement, m from its start: intrinsic (0 … 1) or linear (a measure) */
static int check_pos(Ctx *c, xmlNodePtr n, const char *what, double *pos)
{
    char w[128];
    if (*pos < -RML_TOL_M || *pos > c->L + RML_TOL_M)
        return efail(c, n, "%s: %s %g m is outside the netElement (0 … %g m)", who(n, w, sizeof w), what, *pos, c->L);
    *pos = round(fmin(fmax(*pos, 0), c->L) * 1000.0) / 1000.0; /* to the mm */
    return 0;
}

static int on_net(Ctx *c, xmlNodePtr owner, xmlNodePtr n)
{
    char ref[128] = "", w[128];
    attr(n, "netElementRef", ref, sizeof ref);
    if (strcmp(ref, c->net) != 0)
        return efail(c, n, "%s: on netElement '%s', not the line's netElement '%s' (the subset is one netElement)",
                     who(owner, w, sizeof w), ref, c->net);
    return 0;
}

/* owner's one child element `name` (a linearLocation or spotLocation), or NULL with err */
static xmlNodePtr one_location(Ctx *c, xmlNodePtr owner, const char *name)
{
    char w[128];
    int n = count_children(owner, name);
    if (n != 1) {
        efail(c, owner, "%s: %d %ss (the subset places it by exactly one)", who(owner, w, sizeof w), n, name);
        return NULL;
    }
    return child(owner, name);
}

/* owner's one linearLocation as [from, to] m */
static int linear_loc(Ctx *c, xmlNodePtr owner, double *from, double *to)
{
    char w[128];
    xmlNodePtr ll = one_location(c, owner, "linearLocation");
    if (!ll)
        return -1;
    int na = count_children(ll, "associatedNetElement");
    if (na != 1)
        return efail(c, ll, "%s: linearLocation with %d associatedNetElements (the subset is one netElement)",
                     who(owner, w, sizeof w), na);
    xmlNodePtr a = child(ll, "associatedNetElement");
    if (on_net(c, owner, a) < 0)
        return -1;
    double ib, ie;
    int hb = num_attr(c, a, "intrinsicCoordBegin", &ib), he = num_attr(c, a, "intrinsicCoordEnd", &ie);
    if (hb < 0 || he < 0)
        return -1;
    if (hb && he) {
        if (!(ib >= 0 && ib <= 1 && ie >= 0 && ie <= 1))
            return efail(c, a, "%s: intrinsic coordinates %g … %g are outside 0 … 1", who(owner, w, sizeof w), ib, ie);
        *from = ib * c->L;
        *to = ie * c->L;
    } else {
        xmlNodePtr lb = child(a, "linearCoordinateBegin"), le = child(a, "linearCoordinateEnd");
        if (!lb || !le)
            return efail(c, a, "%s: associatedNetElement has neither intrinsicCoordBegin and intrinsicCoordEnd nor "
                               "linearCoordinateBegin and linearCoordinateEnd", who(owner, w, sizeof w));
        double mb, me;
        if (need_num(c, lb, "measure", "m", &mb) < 0 || need_num(c, le, "measure", "m", &me) < 0)
            return -1;
        *from = mb - c->origin_m;
        *to = me - c->origin_m;
    }
    if (check_pos(c, owner, "begin", from) < 0 || check_pos(c, owner, "end", to) < 0)
        return -1;
    if (*to - *from < RML_TOL_M)
        return efail(c, owner, "%s: begins at %g m and ends at %g m: a location against the netElement's direction, "
                               "or of no length, is outside the subset", who(owner, w, sizeof w), *from, *to);
    double len;
    int hl = num_attr(c, owner, "length", &len);
    if (hl < 0)
        return -1;
    if (hl && fabs(len - (*to - *from)) > 1.0)
        return efail(c, owner, "%s: length %g m, but its location spans %g m (%g … %g m)", who(owner, w, sizeof w),
                     len, *to - *from, *from, *to);
    return 0;
}

/* owner's one spotLocation, m */
static int spot_loc(Ctx *c, xmlNodePtr owner, double *pos)
{
    char w[128];
    xmlNodePtr s = one_location(c, owner, "spotLocation");
    if (!s)
        return -1;
    if (on_net(c, owner, s) < 0)
        return -1;
    double ic;
    int hi = num_attr(c, s, "intrinsicCoord", &ic);
    if (hi < 0)
        return -1;
    if (hi) {
        if (!(ic >= 0 && ic <= 1))
            return efail(c, s, "%s: intrinsicCoord %g is outside 0 … 1", who(owner, w, sizeof w), ic);
        *pos = ic * c->L;
    } else {
        xmlNodePtr lc = child(s, "linearCoordinate");
        if (!lc)
            return efail(c, s, "%s: spotLocation has neither intrinsicCoord nor a linearCoordinate",
                         who(owner, w, sizeof w));
        double m;
        if (need_num(c, lc, "measure", "m", &m) < 0)
            return -1;
        *pos = m - c->origin_m;
    }
    return check_pos(c, owner, "position", pos);
}

/* ---------------------------------------------------------------- collecting */

typedef struct Vec { Item *v; int n, cap; } Vec;

static Item *vec_push(Ctx *c, Vec *a, xmlNodePtr n)
{
    if (a->n == a->cap && a->cap >= RML_MAX_ITEMS) {
        efail(c, n, "more than %d %ss", RML_MAX_ITEMS, (const char *)n->name);
        return NULL;
    }
    Item *v = ed_grow(a->v, a->n, &a->cap, 16, sizeof *v);
    if (!v) {
        ed_fail(c->err, c->path, 0, "out of memory");
        return NULL;
    }
    a->v = v;
    Item *it = &a->v[a->n++];
    memset(it, 0, sizeof *it);
    it->line = line_of(n);
    attr(n, "id", it->id, sizeof it->id);
    return it;
}

static int by_from(const void *a, const void *b)
{
    const Item *x = a, *y = b;
    return x->from_m < y->from_m ? -1 : x->from_m > y->from_m ? 1 : x->line - y->line;
}

/* sorted; contiguous from 0 to L when cover, else apart */
static int check_spans(Ctx *c, Vec *a, const char *el, int cover)
{
    if (a->n > 1)
        qsort(a->v, (size_t)a->n, sizeof *a->v, by_from);
    for (int i = 0; i < a->n; i++) {
        const Item *it = &a->v[i];
        double prev = i ? a->v[i - 1].to_m : 0;
        if (i && it->from_m < prev - RML_TOL_M)
            return ed_fail(c->err, c->path, it->line, "%s %s: begins at %g m, inside %s %s (%g … %g m): overlaps are "
                           "outside the subset", el, it->id, it->from_m, el, a->v[i - 1].id, a->v[i - 1].from_m, prev);
        if (cover && it->from_m > prev + RML_TOL_M)
            return ed_fail(c->err, c->path, it->line, "%s %s: begins at %g m, but %s ends at %g m: the %ss must cover "
                           "the line from 0 to %g m without a gap", el, it->id, it->from_m,
                           i ? a->v[i - 1].id : "the line's start", prev, el, c->L);
    }
    if (cover && a->n && a->v[a->n - 1].to_m < c->L - RML_TOL_M)
        return ed_fail(c->err, c->path, a->v[a->n - 1].line, "%s %s: ends at %g m, before the netElement's end "
                       "(%g m): the %ss must cover the line from 0 to its end", el, a->v[a->n - 1].id,
                       a->v[a->n - 1].to_m, c->L, el);
    return 0;
}

/* every element `el` under infrastructure/PATH0/PATH1 */
typedef int (*ElFn)(Ctx *c, xmlNodePtr n, Vec *out);

static int each(Ctx *c, xmlNodePtr infra, const char *p0, const char *p1, const char *el, ElFn fn, Vec *out)
{
    for (xmlNodePtr a = infra->children; a; a = a->next) {
        if (!is_el(a, p0))
            continue;
        for (xmlNodePtr b = a->children; b; b = b->next) {
            if (!is_el(b, p1))
                continue;
            for (xmlNodePtr e = b->children; e; e = e->next)
                if (is_el(e, el) && fn(c, e, out) < 0)
                    return -1;
        }
    }
    return 0;
}

/* An item of value v over element n's linear location. */
static int push_linear(Ctx *c, xmlNodePtr n, Vec *out, double v)
{
    Item *it = vec_push(c, out, n);
    if (!it)
        return -1;
    it->value = v;
    return linear_loc(c, n, &it->from_m, &it->to_m);
}

static int gradient_fn(Ctx *c, xmlNodePtr n, Vec *out)
{
    char w[128], type[64] = "";
    if (!attr(n, "curveType", type, sizeof type))
        return efail(c, n, "%s: no curveType (required)", who(n, w, sizeof w));
    if (strcmp(type, "straight") != 0)
        return efail(c, n, "%s: curveType '%s' is outside the subset (straight, with a constant gradient; vertical "
                           "arcs are not read)", who(n, w, sizeof w), type);
    double g, dg;
    int hd = num_attr(c, n, "deltaGradient", &dg);
    if (need_num(c, n, "gradient", "‰", &g) < 0 || hd < 0)
        return -1;
    if (hd && dg != 0)
        return efail(c, n, "%s: deltaGradient %g ‰: a changing gradient is outside the subset", who(n, w, sizeof w), dg);
    if (fabs(g) > RML_MAX_GRADIENT)
        return efail(c, n, "%s: gradient %g ‰ is steeper than %g ‰", who(n, w, sizeof w), g, RML_MAX_GRADIENT);
    return push_linear(c, n, out, g);
}

static int speed_fn(Ctx *c, xmlNodePtr n, Vec *out)
{
    char w[128], tmp[16] = "";
    double v;
    if (need_num(c, n, "maxSpeed", "km/h", &v) < 0)
        return -1;
    if (!(v > 0 && v <= 500))
        return efail(c, n, "%s: maxSpeed %g km/h must be above 0 and at most 500 km/h",
                     who(n, w, sizeof w), v);
    if (child(n, "validForSpeedProfile"))
        return efail(c, child(n, "validForSpeedProfile"), "%s: validForSpeedProfile: speed profiles (limits for some "
                     "trains only) are outside the subset", who(n, w, sizeof w));
    if (attr(n, "isTemporary", tmp, sizeof tmp) && (strcmp(tmp, "true") == 0 || strcmp(tmp, "1") == 0))
        return efail(c, n, "%s: isTemporary: temporary restrictions are outside the subset (permanent limits only)",
                     who(n, w, sizeof w));
    return push_linear(c, n, out, v);
}

static int curve_fn(Ctx *c, xmlNodePtr n, Vec *out)
{
    char w[128], type[64] = "";
    if (!attr(n, "curveType", type, sizeof type))
        return efail(c, n, "%s: no curveType (required)", who(n, w, sizeof w));
    double r = 0;
    if (strcmp(type, "arc") == 0) {
        if (need_num(c, n, "radius", "m", &r) < 0)
            return -1;
        if (fabs(r) < RML_MIN_RADIUS)
            return efail(c, n, "%s: radius %g m is below %g m, not a running line (an arc's radius is not 0)",
                         who(n, w, sizeof w), r, RML_MIN_RADIUS);
    } else if (strcmp(type, "straight") != 0) {
        return efail(c, n, "%s: curveType '%s' is outside the subset (arc, straight; transition curves are not read)",
                     who(n, w, sizeof w), type);
    }
    return push_linear(c, n, out, fabs(r));
}

/* The length of an invisible or reordering character at s (UTF-8), 0 when none: a C1 control
 * (U+0080–U+009F), zero-width and directional marks (U+200B–U+200F), bidi embeddings and
 * overrides (U+202A–U+202E), isolates (U+2066–U+2069), the byte-order mark (U+FEFF). */
static size_t hidden_char(const unsigned char *s)
{
    if (s[0] == 0xC2 && s[1] >= 0x80 && s[1] <= 0x9F)
        return 2;
    if (s[0] == 0xE2 && s[1] == 0x80 && ((s[2] >= 0x8B && s[2] <= 0x8F) || (s[2] >= 0xAA && s[2] <= 0xAE)))
        return 3;
    if (s[0] == 0xE2 && s[1] == 0x81 && s[2] >= 0xA6 && s[2] <= 0xA9)
        return 3;
    if (s[0] == 0xEF && s[1] == 0xBB && s[2] == 0xBF)
        return 3;
    return 0;
}

/* a name for stations.csv: control characters, commas and quotes become blanks and ';', the
 * invisible and reordering characters (hidden_char) go (a name must read as it shows; issue 28),
 * cut at a character boundary */
static void clean_name(const char *in, char *out, size_t n)
{
    size_t k = 0;
    for (; *in && k + 1 < n; in++) {
        size_t h = hidden_char((const unsigned char *)in);
        if (h) {
            in += h - 1;
            continue;
        }
        unsigned char ch = (unsigned char)*in;
        out[k++] = ch < 0x20 || ch == 0x7f ? ' ' : ch == ',' ? ';' : ch == '"' ? '\'' : (char)ch;
    }
    out[k] = '\0';
    if (*in) /* cut: drop a partial UTF-8 sequence */
        while (k > 0 && ((unsigned char)out[k - 1] & 0xC0) == 0x80)
            out[--k] = '\0';
    if (k > 0 && ((unsigned char)out[k - 1] & 0xC0) == 0xC0 && *in)
        out[--k] = '\0';
    while (k > 0 && out[k - 1] == ' ')
        out[--k] = '\0';
}

typedef struct OpVec { RmlPoint *v; int n, cap; } OpVec;

/* A new zeroed point at the end of ops, read from element e (its line); NULL when ops cannot
 * grow (at most RML_MAX_ITEMS, or out of memory: ops as it was). */
static RmlPoint *ops_push(OpVec *ops, xmlNodePtr e)
{
    if (ops->n == ops->cap && (ops->cap ? 2 * ops->cap : 8) > RML_MAX_ITEMS)
        return NULL;
    RmlPoint *v = ed_grow(ops->v, ops->n, &ops->cap, 8, sizeof *v);
    if (!v)
        return NULL;
    ops->v = v;
    RmlPoint *p = &ops->v[ops->n++];
    memset(p, 0, sizeof *p);
    p->line = line_of(e);
    return p;
}

static int by_pos(const void *a, const void *b)
{
    const RmlPoint *x = a, *y = b;
    return x->pos_m < y->pos_m ? -1 : x->pos_m > y->pos_m ? 1 : x->line - y->line;
}

static int ops_collect(Ctx *c, xmlNodePtr infra, RmlInfra *r)
{
    OpVec ops = {NULL, 0, 0};
    char w[128];
    for (xmlNodePtr a = infra->children; a; a = a->next) {
        if (!is_el(a, "functionalInfrastructure"))
            continue;
        for (xmlNodePtr b = a->children; b; b = b->next) {
            if (!is_el(b, "operationalPoints"))
                continue;
            for (xmlNodePtr e = b->children; e; e = e->next) {
                if (!is_el(e, "operationalPoint"))
                    continue;
                RmlPoint *p = ops_push(&ops, e);
                if (!p) {
                    free(ops.v);
                    return ed_fail(c->err, c->path, line_of(e), "too many operational points, or out of memory");
                }
                char raw[LINE_NAME] = "";
                xmlNodePtr nm = child(e, "name");
                if (!nm || !attr(nm, "name", raw, sizeof raw) || !*raw)
                    attr(e, "id", raw, sizeof raw);
                clean_name(raw, p->name, sizeof p->name);
                if (!*p->name) {
                    free(ops.v);
                    return efail(c, e, "%s: no name (a <name name=…> or an id)", who(e, w, sizeof w));
                }
                if (spot_loc(c, e, &p->pos_m) < 0) {
                    free(ops.v);
                    return -1;
                }
            }
        }
    }
    r->stations = ops.v;
    r->nstations = ops.n;
    if (ops.n < 2)
        return ed_fail(c->err, c->path, line_of(infra), "%d operationalPoints (functionalInfrastructure/"
                       "operationalPoints/operationalPoint): the line needs its two ends at least", ops.n);
    qsort(ops.v, (size_t)ops.n, sizeof *ops.v, by_pos);
    for (int i = 1; i < ops.n; i++)
        if (ops.v[i].pos_m - ops.v[i - 1].pos_m < 1.0)
            return ed_fail(c->err, c->path, ops.v[i].line, "operationalPoint '%s' at %g m: at the place of '%s' "
                           "(%g m)", ops.v[i].name, ops.v[i].pos_m, ops.v[i - 1].name, ops.v[i - 1].pos_m);
    if (ops.v[0].pos_m > RML_TOL_M)
        return ed_fail(c->err, c->path, ops.v[0].line, "operationalPoint '%s': the first is at %g m; the subset needs "
                       "one at the netElement's start (0 m), where the line begins", ops.v[0].name, ops.v[0].pos_m);
    if (ops.v[ops.n - 1].pos_m < c->L - RML_TOL_M)
        return ed_fail(c->err, c->path, ops.v[ops.n - 1].line, "operationalPoint '%s': the last is at %g m; the subset "
                       "needs one at the netElement's end (%g m), where the line ends", ops.v[ops.n - 1].name,
                       ops.v[ops.n - 1].pos_m, c->L);
    ops.v[0].pos_m = 0;
    ops.v[ops.n - 1].pos_m = c->L;
    return 0;
}

static int to_spans(Ctx *c, Vec *a, RmlSpan **out, int *n)
{
    *n = 0;
    *out = NULL;
    if (!a->n)
        return 0;
    *out = malloc((size_t)a->n * sizeof **out);
    if (!*out)
        return ed_fail(c->err, c->path, 0, "out of memory");
    for (int i = 0; i < a->n; i++)
        (*out)[i] = (RmlSpan){a->v[i].from_m, a->v[i].to_m, a->v[i].value, a->v[i].line};
    *n = a->n;
    return 0;
}

/* ---------------------------------------------------------------- the file */

static int read_bounded(const char *path, char **buf, size_t *n, EdError *err)
{
    /* checked before it is read, without blocking: a FIFO or a device is refused at once */
    FILE *f = ed_open_regular(path, err);
    if (!f)
        return -1;
    struct stat sb;
    if (fstat(fileno(f), &sb) != 0) {
        fclose(f);
        return ed_fail(err, path, 0, "cannot open: %s", strerror(errno));
    }
    if (sb.st_size > RML_MAX_BYTES) {
        fclose(f);
        return ed_fail(err, path, 0, "%lld bytes: larger than %ld MiB, refused", (long long)sb.st_size,
                       RML_MAX_BYTES >> 20);
    }
    *buf = malloc((size_t)sb.st_size + 1);
    if (!*buf) {
        fclose(f);
        return ed_fail(err, path, 0, "out of memory");
    }
    *n = fread(*buf, 1, (size_t)sb.st_size, f);
    int bad = ferror(f) || *n != (size_t)sb.st_size;
    fclose(f);
    if (bad) {
        free(*buf);
        return ed_fail(err, path, 0, "cannot read");
    }
    return 0;
}

void rml_free(RmlInfra *r)
{
    if (r)
        ED_FREE_ALL(r->gradients, r->limits, r->curves, r->stations);
    if (r)
        memset(r, 0, sizeof *r);
}

static int read_doc2(RmlInfra *r, xmlNodePtr root, Ctx *c);

static int read_doc(RmlInfra *r, xmlDocPtr doc, int doctype_line, Ctx *c)
{
    char w[128];
    if (doc->intSubset || doc->extSubset)
        return ed_fail(c->err, c->path, doctype_line, "a DOCTYPE (document type declaration, with its entities) is "
                       "outside the subset: railML files have none");
    xmlNodePtr root = xmlDocGetRootElement(doc);
    if (!root)
        return ed_fail(c->err, c->path, 1, "no root element");
    const char *ns = root->ns && root->ns->href ? (const char *)root->ns->href : "";
    if (strcmp((const char *)root->name, "railml") == 0) { /* railML 2.x */
        attr(root, "version", r->version, sizeof r->version);
        if (strncmp(ns, "https://www.railml.org/schemas/20", 33) != 0 && strncmp(ns, "http://www.railml.org/schemas/20", 32))
            return efail(c, root, "namespace '%s' is not railML 2 (https://www.railml.org/schemas/2018 for 2.4)", ns);
        if (strncmp(r->version, "2.", 2) != 0)
            return efail(c, root, "version '%s': a railml root is railML 2.x (2.4)", r->version);
        return read_doc2(r, root, c);
    }
    if (strcmp((const char *)root->name, "railML") != 0)
        return efail(c, root, "the root element is '%s', not railML (3.x) or railml (2.x)", (const char *)root->name);
    attr(root, "version", r->version, sizeof r->version);
    if (strncmp(ns, "https://www.railml.org/schemas/3.", 33) != 0 && strncmp(ns, "http://www.railml.org/schemas/3.", 32))
        return efail(c, root, "namespace '%s' is not railML 3 (https://www.railml.org/schemas/3.x): railML 2 and "
                              "others are outside the subset", ns);
    if (*r->version && r->version[0] != '3')
        return efail(c, root, "version '%s': railML 3.x only", r->version);
    xmlNodePtr infra = child(root, "infrastructure");
    if (!infra)
        return efail(c, root, "no infrastructure element (railML/infrastructure): nothing to import");
    /* the one netElement */
    xmlNodePtr net = NULL;
    int nnet = 0;
    for (xmlNodePtr t = infra->children; t; t = t->next)
        if (is_el(t, "topology"))
            for (xmlNodePtr ns1 = t->children; ns1; ns1 = ns1->next)
                if (is_el(ns1, "netElements"))
                    for (xmlNodePtr e = ns1->children; e; e = e->next)
                        if (is_el(e, "netElement")) {
                            if (++nnet == 2)
                                return efail(c, e, "%s: a second netElement: the subset is one netElement (one "
                                                   "track, the line along it)", who(e, w, sizeof w));
                            net = e;
                        }
    if (!net)
        return efail(c, infra, "no netElement (infrastructure/topology/netElements/netElement): nothing to place the "
                               "line on");
    if (!attr(net, "id", r->net_id, sizeof r->net_id) || !*r->net_id)
        return efail(c, net, "netElement: no id (required)");
    c->net = r->net_id;
    r->net_line = line_of(net);
    if (need_num(c, net, "length", "m", &r->length_m) < 0)
        return -1;
    if (!(r->length_m >= 100 && r->length_m <= RML_MAX_M))
        return efail(c, net, "%s: length %g m is outside 100 m … %g km", who(net, w, sizeof w), r->length_m,
                     RML_MAX_M / 1000);
    c->L = r->length_m;
    c->origin_m = 0;
    /* the measure at intrinsic coordinate 0, when given */
    xmlNodePtr aps = child(net, "associatedPositioningSystem");
    for (xmlNodePtr ic = aps ? aps->children : NULL; ic; ic = ic->next) {
        double x;
        if (!is_el(ic, "intrinsicCoordinate") || num_attr(c, ic, "intrinsicCoord", &x) != 1 || x != 0)
            continue;
        xmlNodePtr lc = child(ic, "linearCoordinate");
        if (lc && need_num(c, lc, "measure", "m", &c->origin_m) < 0)
            return -1;
    }
    Vec g = {0}, v = {0}, h = {0};
    int rc = -1;
    if (each(c, infra, "geometry", "gradientCurves", "gradientCurve", gradient_fn, &g) < 0
        || check_spans(c, &g, "gradientCurve", 1) < 0)
        goto done;
    if (each(c, infra, "functionalInfrastructure", "speeds", "speedSection", speed_fn, &v) < 0)
        goto done;
    if (!v.n) {
        efail(c, infra, "no speedSection (infrastructure/functionalInfrastructure/speeds/speedSection): the line needs "
                        "its limits");
        goto done;
    }
    if (check_spans(c, &v, "speedSection", 1) < 0)
        goto done;
    if (each(c, infra, "geometry", "horizontalCurves", "horizontalCurve", curve_fn, &h) < 0
        || check_spans(c, &h, "horizontalCurve", 0) < 0)
        goto done;
    int k = 0; /* straights dropped */
    for (int i = 0; i < h.n; i++)
        if (h.v[i].value > 0)
            h.v[k++] = h.v[i];
    h.n = k;
    if (ops_collect(c, infra, r) < 0)
        goto done;
    if (to_spans(c, &g, &r->gradients, &r->ngradients) < 0 || to_spans(c, &v, &r->limits, &r->nlimits) < 0
        || to_spans(c, &h, &r->curves, &r->ncurves) < 0)
        goto done;
    rc = 0;
done:
    ED_FREE_ALL(g.v, v.v, h.v);
    return rc;
}

/* ---------------------------------------------------------------- railML 2.x */

/* A railML 2 "change" element (speedChange, gradientChange, radiusChange) at pos on the track:
 * in force from there to the next one.  Positions are `pos` (m along the track from its
 * trackBegin), less trackBegin's own pos. */
static int change_pos(Ctx *c, xmlNodePtr n, double *pos)
{
    if (need_num(c, n, "pos", "m along the track", pos) < 0)
        return -1;
    *pos -= c->origin_m;
    return check_pos(c, n, "pos", pos);
}

/* The changes `el` under track/trackElements/GROUP in force in the track's direction ("up"; a
 * change for "down" only is for the other direction and skipped), sorted, as spans to the next
 * change or the track's end.  The first at 0 when cover (else a gap), two at one place refused. */
static int changes(Ctx *c, xmlNodePtr track, const char *group, const char *el, const char *vattr, const char *what,
                   int cover, Vec *out)
{
    char w[128], dir[16];
    xmlNodePtr te = child(track, "trackElements"), g = child(te, group);
    for (xmlNodePtr e = g ? g->children : NULL; e; e = e->next) {
        if (!is_el(e, el))
            continue;
        if (attr(e, "dir", dir, sizeof dir) && strcmp(dir, "up") != 0 && strcmp(dir, "both") != 0) {
            if (strcmp(dir, "down") == 0)
                continue;
            return efail(c, e, "%s: dir '%s' (expected up, down or both)", who(e, w, sizeof w), dir);
        }
        Item *it = vec_push(c, out, e);
        if (!it || change_pos(c, e, &it->from_m) < 0 || need_num(c, e, vattr, what, &it->value) < 0)
            return -1;
    }
    if (out->n > 1)
        qsort(out->v, (size_t)out->n, sizeof *out->v, by_from);
    for (int i = 0; i < out->n; i++) {
        Item *it = &out->v[i];
        if (i && it->from_m - out->v[i - 1].from_m < RML_TOL_M)
            return ed_fail(c->err, c->path, it->line, "%s %s: at %g m, the place of %s %s: two %ss at one place",
                           el, it->id, it->from_m, el, out->v[i - 1].id, el);
        it->to_m = i + 1 < out->n ? out->v[i + 1].from_m : c->L;
    }
    if (cover && out->n && out->v[0].from_m > RML_TOL_M)
        return ed_fail(c->err, c->path, out->v[0].line, "%s %s: the first is at %g m; the subset needs one at the "
                       "track's begin (0 m), so the line's start has a value", el, out->v[0].id, out->v[0].from_m);
    if (out->n)
        out->v[0].from_m = cover ? 0 : out->v[0].from_m;
    return 0;
}

/* railML 2.x (2.4; 2.2 and 2.3 name these elements alike): the same subset as 3.x, on one track.
 *   infrastructure/tracks/track                          exactly one; trackTopology/trackBegin and
 *                                                        trackEnd @pos give its length
 *   track/trackElements/gradientChanges/gradientChange   @slope ‰ from @pos (none: level)
 *   track/trackElements/speedChanges/speedChange         @vMax km/h from @pos, dir up or both
 *   track/trackElements/radiusChanges/radiusChange       @radius m from @pos (0: straight), dir up or both
 *   infrastructure/operationControlPoints/ocp            @name (else @id), placed by a
 *                                                        track/trackTopology/crossSections/crossSection
 *                                                        @ocpRef @pos */
/* railML 2's one track: its id, and its length from trackBegin and trackEnd (c->L, c->origin_m);
 * NULL with the error set when it is not there or not usable. */
static xmlNodePtr doc2_track(RmlInfra *r, xmlNodePtr infra, Ctx *c)
{
    char w[128];
    xmlNodePtr tracks = child(infra, "tracks"), track = NULL;
    for (xmlNodePtr t = tracks ? tracks->children : NULL; t; t = t->next)
        if (is_el(t, "track")) {
            if (track)
                return efail(c, t, "%s: a second track: the subset is one track (the line along it)", who(t, w, sizeof w)),
                       NULL;
            track = t;
        }
    if (!track)
        return efail(c, infra, "no track (infrastructure/tracks/track): nothing to place the line on"), NULL;
    if (!attr(track, "id", r->net_id, sizeof r->net_id) || !*r->net_id)
        return efail(c, track, "track: no id (required)"), NULL;
    c->net = r->net_id;
    r->net_line = line_of(track);
    xmlNodePtr topo = child(track, "trackTopology");
    xmlNodePtr tb = child(topo, "trackBegin"), tend = child(topo, "trackEnd");
    if (!tb || !tend)
        return efail(c, topo ? topo : track, "%s: no trackTopology/trackBegin and trackEnd: the track's length is "
                     "unknown", who(track, w, sizeof w)), NULL;
    double b, e;
    if (need_num(c, tb, "pos", "m", &b) < 0 || need_num(c, tend, "pos", "m", &e) < 0)
        return NULL;
    r->length_m = e - b;
    if (!(r->length_m >= 100 && r->length_m <= RML_MAX_M))
        return efail(c, tend, "%s: length %g m (trackEnd pos − trackBegin pos) is outside 100 m … %g km",
                     who(track, w, sizeof w), r->length_m, RML_MAX_M / 1000), NULL;
    c->L = r->length_m;
    c->origin_m = b;
    return track;
}

/* The track's gradient, speed and radius changes into g, v and h, each checked (slopes, the
 * limits there and in range, radii of a running line); straights dropped, the side (the sign)
 * too. */
static int doc2_changes(xmlNodePtr track, Ctx *c, Vec *g, Vec *v, Vec *h)
{
    char w[128];
    if (changes(c, track, "gradientChanges", "gradientChange", "slope", "‰", 1, g) < 0)
        return -1;
    for (int i = 0; i < g->n; i++)
        if (fabs(g->v[i].value) > RML_MAX_GRADIENT)
            return ed_fail(c->err, c->path, g->v[i].line, "gradientChange %s: slope %g ‰ is steeper than %g ‰",
                           g->v[i].id, g->v[i].value, RML_MAX_GRADIENT);
    if (changes(c, track, "speedChanges", "speedChange", "vMax", "km/h", 1, v) < 0)
        return -1;
    if (!v->n)
        return efail(c, track, "%s: no speedChange (track/trackElements/speedChanges/speedChange): the line needs its "
                               "limits", who(track, w, sizeof w));
    for (int i = 0; i < v->n; i++)
        if (!(v->v[i].value > 0 && v->v[i].value <= 500))
            return ed_fail(c->err, c->path, v->v[i].line,
                           "speedChange %s: vMax %g km/h must be above 0 and at most 500 km/h", v->v[i].id,
                           v->v[i].value);
    if (changes(c, track, "radiusChanges", "radiusChange", "radius", "m, 0 straight", 0, h) < 0)
        return -1;
    int k = 0;
    for (int i = 0; i < h->n; i++) {
        if (h->v[i].value != 0 && fabs(h->v[i].value) < RML_MIN_RADIUS)
            return ed_fail(c->err, c->path, h->v[i].line, "radiusChange %s: radius %g m is below %g m, not a running "
                           "line (0 is straight)", h->v[i].id, h->v[i].value, RML_MIN_RADIUS);
        if (h->v[i].value != 0) {
            h->v[k] = h->v[i];
            h->v[k++].value = fabs(h->v[i].value);
        }
    }
    h->n = k;
    return 0;
}

/* The stations: each ocp placed by a crossSection of the track, by position, at least two, none
 * at another's place, one at each end (put exactly there); into r->stations. */
static int doc2_stations(RmlInfra *r, xmlNodePtr infra, xmlNodePtr track, Ctx *c)
{
    char w[128];
    OpVec ops = {NULL, 0, 0};
    int rc = -1;
    xmlNodePtr topo = child(track, "trackTopology");
    xmlNodePtr ocps = child(infra, "operationControlPoints"), css = child(topo, "crossSections");
    for (xmlNodePtr x = css ? css->children : NULL; x; x = x->next) {
        if (!is_el(x, "crossSection"))
            continue;
        char ref[128] = "";
        if (!attr(x, "ocpRef", ref, sizeof ref) || !*ref)
            continue; /* a cross section of something else */
        xmlNodePtr o = NULL;
        for (xmlNodePtr y = ocps ? ocps->children : NULL; y && !o; y = y->next) {
            char id[128] = "";
            if (is_el(y, "ocp") && attr(y, "id", id, sizeof id) && strcmp(id, ref) == 0)
                o = y;
        }
        if (!o) {
            efail(c, x, "%s: ocpRef '%s' is no ocp of infrastructure/operationControlPoints", who(x, w, sizeof w), ref);
            goto done;
        }
        RmlPoint *p = ops_push(&ops, x);
        if (!p) {
            ed_fail(c->err, c->path, line_of(x), "too many crossSections, or out of memory");
            goto done;
        }
        char raw[LINE_NAME] = "";
        if (!attr(o, "name", raw, sizeof raw) || !*raw)
            attr(o, "id", raw, sizeof raw);
        clean_name(raw, p->name, sizeof p->name);
        if (change_pos(c, x, &p->pos_m) < 0)
            goto done;
    }
    if (ops.n < 2) {
        ed_fail(c->err, c->path, line_of(track), "%d ocps placed on the track (trackTopology/crossSections/"
                "crossSection with an ocpRef): the line needs its two ends at least", ops.n);
        goto done;
    }
    qsort(ops.v, (size_t)ops.n, sizeof *ops.v, by_pos);
    for (int i = 1; i < ops.n; i++)
        if (ops.v[i].pos_m - ops.v[i - 1].pos_m < 1.0) {
            ed_fail(c->err, c->path, ops.v[i].line, "ocp '%s' at %g m: at the place of '%s' (%g m)", ops.v[i].name,
                    ops.v[i].pos_m, ops.v[i - 1].name, ops.v[i - 1].pos_m);
            goto done;
        }
    if (ops.v[0].pos_m > RML_TOL_M || ops.v[ops.n - 1].pos_m < c->L - RML_TOL_M) {
        const RmlPoint *q = ops.v[0].pos_m > RML_TOL_M ? &ops.v[0] : &ops.v[ops.n - 1];
        ed_fail(c->err, c->path, q->line, "ocp '%s' at %g m: the subset needs an ocp at each end of the track (0 and "
                "%g m), where the line begins and ends", q->name, q->pos_m, c->L);
        goto done;
    }
    ops.v[0].pos_m = 0;
    ops.v[ops.n - 1].pos_m = c->L;
    r->stations = ops.v;
    r->nstations = ops.n;
    ops.v = NULL;
    rc = 0;
done:
    free(ops.v);
    return rc;
}

/* railML 2.x, in phases: the track (doc2_track), its changes (doc2_changes), the stations
 * (doc2_stations), the spans. */
static int read_doc2(RmlInfra *r, xmlNodePtr root, Ctx *c)
{
    xmlNodePtr infra = child(root, "infrastructure");
    if (!infra)
        return efail(c, root, "no infrastructure element (railml/infrastructure): nothing to import");
    xmlNodePtr track = doc2_track(r, infra, c);
    if (!track)
        return -1;
    Vec g = {0}, v = {0}, h = {0};
    int bad = doc2_changes(track, c, &g, &v, &h) < 0 || doc2_stations(r, infra, track, c) < 0
              || to_spans(c, &g, &r->gradients, &r->ngradients) < 0 || to_spans(c, &v, &r->limits, &r->nlimits) < 0
              || to_spans(c, &h, &r->curves, &r->ncurves) < 0;
    ED_FREE_ALL(g.v, v.v, h.v);
    return bad ? -1 : 0;
}

/* the parser's first error (its last one is often a consequence) */
typedef struct FirstError { int seen, line; char msg[256]; } FirstError;

static void first_error(void *ud, xmlErrorPtr e)
{
    xmlParserCtxtPtr px = ud;
    FirstError *fe = px ? px->_private : NULL;
    if (!fe || fe->seen || !e || e->level < XML_ERR_ERROR)
        return;
    fe->seen = 1;
    fe->line = e->line;
    ed_strlcpy(fe->msg, e->message ? e->message : "not well-formed", sizeof fe->msg);
}

int rml_read(RmlInfra *r, const char *path, EdError *err)
{
    memset(r, 0, sizeof *r);
    char *buf = NULL;
    size_t n = 0;
    if (read_bounded(path, &buf, &n, err) < 0)
        return -1;
    if (n == 0) {
        free(buf);
        return ed_fail(err, path, 1, "empty file: not a railML file (XML)");
    }
    if (memchr(buf, '\0', n)) {
        free(buf);
        return ed_fail(err, path, 1, "NUL byte in text file (binary data?)");
    }
    char why[400];
    if (dynlib_load(&xml_lib, why, sizeof why) < 0) {
        free(buf);
        return ed_fail(err, path, 0, "%s", why);
    }
    xmlParserCtxtPtr px = xmlNewParserCtxt();
    if (!px) {
        free(buf);
        return ed_fail(err, path, 0, "out of memory");
    }
    /* no network, no entity substitution (no XML_PARSE_NOENT), no external DTD, no huge nodes */
    int opts = XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING;
    FirstError fe = {0, 0, ""};
    px->_private = &fe;
    px->sax->serror = first_error;
    xmlDocPtr doc = xmlCtxtReadMemory(px, buf, (int)n, path, NULL, opts);
    int doctype_line = 1; /* the line of "<!DOCTYPE", for the message */
    for (size_t i = 0; i + 9 <= n && memcmp(buf + i, "<!DOCTYPE", 9) != 0; i++)
        doctype_line += buf[i] == '\n';
    free(buf);
    if (!doc || fe.seen) {
        if (!fe.seen) {
            const xmlError *e = xmlCtxtGetLastError(px);
            fe.line = e ? e->line : 1;
            ed_strlcpy(fe.msg, e && e->message ? e->message : "not well-formed", sizeof fe.msg);
        }
        if (doc)
            xmlFreeDoc(doc);
        xmlFreeParserCtxt(px);
        size_t k = strlen(fe.msg);
        while (k && (fe.msg[k - 1] == '\n' || fe.msg[k - 1] == ' '))
            fe.msg[--k] = '\0';
        return ed_fail(err, path, fe.line > 0 ? fe.line : 1, "not well-formed XML: %s", fe.msg);
    }
    Ctx c = {path, err, 0, 0, ""};
    int rc = read_doc(r, doc, doctype_line, &c);
    xmlFreeDoc(doc);
    xmlFreeParserCtxt(px);
    if (rc < 0)
        rml_free(r);
    return rc;
}

/* ---------------------------------------------------------------- the import */

static int infra_line(const RmlInfra *r, const ImportOptions *io, Line *l, EdError *err)
{
    memset(l, 0, sizeof *l);
    double L = r->length_m;
    l->length_km = L / 1000.0;
    l->pk_direction = 1;
    char na[52], nb[52]; /* each end's name to 51 bytes, cut at a character's boundary (issue 28) */
    name_copy(na, r->stations[0].name, sizeof na);
    name_copy(nb, r->stations[r->nstations - 1].name, sizeof nb);
    snprintf(l->name, sizeof l->name, "%s – %s (railML)", na, nb);
    int ng = r->ngradients ? r->ngradients : 1;
    l->profile = malloc((size_t)(ng + 1) * sizeof *l->profile);
    l->limits = malloc((size_t)r->nlimits * sizeof *l->limits);
    l->stations = calloc((size_t)r->nstations, sizeof *l->stations);
    l->curves = r->ncurves ? malloc((size_t)r->ncurves * sizeof *l->curves) : NULL;
    if (!l->profile || !l->limits || !l->stations || (r->ncurves && !l->curves)) {
        line_free(l);
        return ed_fail(err, "", 0, "out of memory");
    }
    double a = 0;
    l->profile[0] = (LineProfilePt){0, 0};
    for (int i = 0; i < r->ngradients; i++) {
        double to = i + 1 < r->ngradients ? r->gradients[i + 1].from_m : L;
        a += r->gradients[i].value * (to - (i ? r->gradients[i].from_m : 0)) / 1000.0;
        l->profile[i + 1] = (LineProfilePt){to / 1000.0, a};
    }
    if (!r->ngradients)
        l->profile[1] = (LineProfilePt){l->length_km, 0};
    l->nprofile = ng + 1;
    for (int i = 0; i < r->nlimits; i++) /* contiguous: each from the one before's end (the first from 0) */
        l->limits[i] = (LineLimit){i ? r->limits[i].from_m / 1000.0 : 0, r->limits[i].value};
    l->nlimits = r->nlimits;
    for (int i = 0; i < r->ncurves; i++)
        l->curves[i] = (LineCurve){r->curves[i].from_m / 1000.0, r->curves[i].to_m / 1000.0, r->curves[i].value};
    l->ncurves = r->ncurves;
    for (int i = 0; i < r->nstations; i++) {
        import_stop_station(&l->stations[i], i, r->nstations, r->stations[i].pos_m / 1000.0, l->length_km, io->depart_s);
        name_copy(l->stations[i].name, r->stations[i].name, sizeof l->stations[i].name);
    }
    l->nstations = r->nstations;
    return 0;
}


static int rml_readme(void *ctx, const char *dir, const Line *l, const char *src, const ImportReport *rep,
                      EdError *err)
{
    const ImportCtx *c = ctx;
    const RmlInfra *r = c->data;
    char path[ED_ERR_FILE], a[16], b[16];
    if (ed_path(path, sizeof path, dir, "README.md") < 0)
        return ed_fail(err, dir, 0, "path too long");
    FILE *f = fopen(path, "w");
    if (!f)
        return ed_fail(err, path, 0, "cannot write: %s", strerror(errno));
    fprintf(f, "# %s — imported from railML\n\n", l->name);
    fprintf(f, "Made by `ecodrive import railml %s` (railML version %s), the subset of ecodrive's "
               "docs/lines.md.\n\n", src, *r->version ? r->version : "not given");
    fprintf(f, "## From the file\n\n");
    fprintf(f, "- %s `%s`, %.3f km: the line runs along it from 0 to its length.\n",
            r->version[0] == '2' ? "track" : "netElement", r->net_id, rep->length_km);
    fprintf(f, "- %d operational points as stations (`stations.csv`: their names and spot locations).\n",
            r->nstations);
    if (r->ngradients)
        fprintf(f, "- %d gradient curves (straight, ‰), integrated into the altitudes of `profile.csv` (%.1f … %.1f "
                   "m).\n", r->ngradients, rep->alt_min_m, rep->alt_max_m);
    else
        fprintf(f, "- No gradient curves: level track.\n");
    fprintf(f, "- %d speed sections, %g … %g km/h (`speed.csv`).\n", r->nlimits, rep->limit_min_kmh,
            rep->limit_max_kmh);
    if (r->ncurves)
        fprintf(f, "- %d horizontal curves of type arc (`curves.csv`; the side, the radius's sign, dropped; straights "
                   "and the gaps between curves are straight track).\n", r->ncurves);
    else
        fprintf(f, "- No arcs: straight track (no `curves.csv`).\n");
    fprintf(f, "\n## Added here (assumed)\n\n");
    line_format_time(c->io->depart_s, a, sizeof a);
    line_format_time(c->io->depart_s + rep->scheduled_s, b, sizeof b);
    fprintf(f, "- Altitude 0 m at km 0 (the subset reads no altitude).\n");
    fprintf(f, "- The timetable (the infrastructure has none): departure %s; each section's running time is the "
               "`flatout` driver's with `%s` (%s) plus %g %% recovery margin, rounded up to 15 s, as the shipped "
               "lines; %g s dwell at every intermediate stop; arrival %s. Every operational point is a scheduled "
               "stop.\n", a, c->st->id, c->st->name, c->io->margin_pct, c->io->dwell_s, b);
    fprintf(f, "- Kilometre posts = km from the netElement's start; no headings and no wind.\n");
    fprintf(f, "\nFlatout with `%s`: %.0f s with the engine's shortest dwells; on this timetable %.0f s, %.1f l.\n",
            c->st->id, rep->fastest_s, rep->flatout_time_s, rep->flatout_fuel_l);
    fprintf(f, "\n## Licence\n\nThe data is the file's and its author's terms apply. railML® is a registered "
               "trademark of railML.org. ecodrive reads the subset without the railML schemas (CC BY-NC-ND 4.0, "
               "distributed by railML.org only), which it neither ships nor uses: the file was checked against the "
               "subset, not validated against the schema.\n");
    int bad = ferror(f);
    if (fclose(f) != 0 || bad)
        return ed_fail(err, path, 0, "cannot write");
    return 0;
}

/* where a row of the line made from r came from: the element's line in the file */
static int rml_where(void *ctx, const char *file, int row, char *loc, size_t n)
{
    const ImportCtx *c = ctx;
    const RmlInfra *r = c->data;
    int line = 0;
    if (strcmp(file, "stations.csv") == 0 && row < r->nstations)
        line = r->stations[row].line;
    else if (strcmp(file, "profile.csv") == 0)
        line = r->ngradients ? r->gradients[row > 0 && row <= r->ngradients ? row - 1 : 0].line : r->net_line;
    else if (strcmp(file, "speed.csv") == 0 && row < r->nlimits)
        line = r->limits[row].line;
    else if (strcmp(file, "curves.csv") == 0 && row < r->ncurves)
        line = r->curves[row].line;
    else if (strcmp(file, "line.ini") == 0)
        line = r->net_line;
    if (line <= 0)
        return 0;
    snprintf(loc, n, "%s:%d", c->path, line);
    return 1;
}

/* import_file's reading: the infrastructure into c->data (rml_read zeroes it even when it fails:
 * the caller frees it), the line made from it */
static int rml_read_line(void *ctx, const char *path, const ImportOptions *io, Line *mem, ImportReport *rep,
                         EdError *err)
{
    RmlInfra *r = ((ImportCtx *)ctx)->data;
    if (rml_read(r, path, err) < 0 || infra_line(r, io, mem, err) < 0)
        return -1;
    char tmp[ED_ERR_FILE];
    ed_strlcpy(rep->id, ed_dir_base(path, tmp, sizeof tmp), sizeof rep->id);
    char *dot = strrchr(rep->id, '.');
    if (dot && dot != rep->id)
        *dot = '\0';
    rep->nstops = r->nstations;
    rep->ngradients = r->ngradients;
    rep->ncurve_sections = rep->ncurve_rows = r->ncurves;
    return 0;
}

static void rml_data_free(void *r) { rml_free(r); }

const ImportKind rml_importer = {"railml", rml_read_line, rml_readme, rml_where, sizeof(RmlInfra), rml_data_free};
