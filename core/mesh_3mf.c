/*
 * mesh_3mf.c - 3MF models read as they inflate (mesh_3mf.h).
 *
 * The XML is read by a small pull tokenizer of its own (3MF's core schema
 * needs elements and attributes, no entities, no DTD): the bytes of the
 * tag under way stay in a window, everything before it is gone.  Objects
 * keep their vertices (as float, the precision of 3MF's writers and of
 * STL) and triangles; components and build items keep an object id and a
 * transform; the soup is made at the end, its size known beforehand.
 */
#include "mesh_3mf.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "array.h"
#include "errors.h"
#include "unzip.h"

#define MAX_ATTRS 32

typedef struct affine {
    double m[3][4]; /* x'_r = m[r][0] x + m[r][1] y + m[r][2] z + m[r][3] */
} affine;

typedef struct object {
    unsigned long id;
    int kind;               /* 0 nothing (yet), 1 a mesh, 2 components */
    size_t v0, nv, t0, nt;  /* its vertices and triangles in the reader's arrays */
    size_t c0, nc;          /* its components */
    size_t xv, xt;          /* vertices and triangles once expanded */
    int state;              /* counting: 0 not yet, 1 under way, 2 done */
} object;

typedef struct ref {         /* a component, or a build item */
    unsigned long id;
    affine t;
} ref;

typedef struct reader {
    const mp_mesh_limits *lim;
    size_t max_v, max_t, xml_max, xml_total;
    float *v;                /* 3 per vertex */
    size_t nv, capv;
    uint32_t *t;             /* 3 per triangle, the object's own indices */
    size_t nt, capt;
    object *o;
    size_t no, capo;
    ref *c, *items;
    size_t nc, capc, ni, capi;
    long cur;                /* the object being read, -1 none */
    int in_build, seen_model;
    double unit;
    char *buf;               /* the window: bytes not yet parsed */
    size_t n, cap;
} reader;

static int oom(mp_error *err)
{
    return mp__seterr(err, MP_ENOMEM, "out of memory reading the 3MF model");
}

/* --- attributes --- */

typedef struct attr {
    const char *name, *value; /* value NUL-terminated in the window */
    size_t nlen;
} attr;

static const char *get(const attr *a, size_t na, const char *name)
{
    size_t n = strlen(name);
    for (size_t k = 0; k < na; k++)
        if (a[k].nlen == n && !memcmp(a[k].name, name, n)) return a[k].value;
    return NULL;
}

static int number(const char *s, double *x)
{
    char *e;
    *x = strtod(s, &e);
    if (e == s) return -1;
    while (*e == ' ' || *e == '\t' || *e == '\r' || *e == '\n') e++;
    return *e || !isfinite(*x) ? -1 : 0;
}

static int index_of(const char *s, unsigned long *x)
{
    char *e;
    if (*s < '0' || *s > '9') return -1;
    *x = strtoul(s, &e, 10);
    while (*e == ' ' || *e == '\t') e++;
    return *e || *x > UINT32_MAX ? -1 : 0;
}

/* A 3MF transform: 12 numbers, the matrix's rows m00 m01 m02 ... m30 m31
 * m32 for row vectors (p' = [x y z 1] M), kept at float precision. */
static int transform(const char *s, affine *t)
{
    double f[12];
    for (int k = 0; k < 12; k++) {
        char *e;
        f[k] = strtod(s, &e);
        if (e == s || !isfinite(f[k])) return -1;
        f[k] = (float)f[k], s = e;
    }
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n') s++;
    if (*s) return -1;
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) t->m[r][c] = f[3 * c + r];
        t->m[r][3] = f[9 + r];
    }
    return 0;
}

static affine identity(void)
{
    affine a;
    memset(&a, 0, sizeof a);
    for (int r = 0; r < 3; r++) a.m[r][r] = 1;
    return a;
}

/* a after b: x -> a(b(x)). */
static affine compose(const affine *a, const affine *b)
{
    affine c;
    for (int r = 0; r < 3; r++) {
        for (int k = 0; k < 3; k++) c.m[r][k] = a->m[r][0] * b->m[0][k] + a->m[r][1] * b->m[1][k] + a->m[r][2] * b->m[2][k];
        c.m[r][3] = a->m[r][0] * b->m[0][3] + a->m[r][1] * b->m[1][3] + a->m[r][2] * b->m[2][3] + a->m[r][3];
    }
    return c;
}

/* --- elements --- */

static int unit_of(const char *u, double *mm)
{
    static const struct {
        const char *name;
        double mm;
    } units[] = {{"micron", 1e-3}, {"millimeter", 1}, {"centimeter", 10}, {"inch", 25.4}, {"foot", 304.8}, {"meter", 1000}};
    for (size_t k = 0; k < sizeof units / sizeof *units; k++)
        if (!strcmp(u, units[k].name)) return *mm = units[k].mm, 0;
    return -1;
}

static int on_object(reader *r, const attr *a, size_t na, mp_error *err)
{
    unsigned long id;
    const char *s = get(a, na, "id");
    if (!s || index_of(s, &id) || id == 0)
        return mp__seterr(err, MP_EMESH, "3mf: object %zu has no id (a positive integer)", r->no + 1);
    if (r->no >= r->max_t) return mp__seterr(err, MP_ETOOLARGE, "3mf: more than %zu objects", r->max_t);
    if (mp__array_room((void **)&r->o, &r->capo, r->no + 1, sizeof *r->o, 256)) return oom(err);
    r->o[r->no] = (object){id, 0, r->nv, 0, r->nt, 0, r->nc, 0, 0, 0, 0};
    r->cur = (long)r->no++;
    return MP_OK;
}

static int on_vertex(reader *r, const attr *a, size_t na, mp_error *err)
{
    object *o = &r->o[r->cur];
    double p[3];
    const char *x = get(a, na, "x"), *y = get(a, na, "y"), *z = get(a, na, "z");
    if (!x || !y || !z || number(x, &p[0]) || number(y, &p[1]) || number(z, &p[2]))
        return mp__seterr(err, MP_EMESH, "3mf: object %lu, vertex %zu: x, y and z must be finite numbers", o->id, o->nv);
    if (r->nv >= r->max_v)
        return mp__seterr(err, MP_ETOOLARGE, "3mf: more than %zu vertices (the limit)", r->max_v);
    if (mp__array_room((void **)&r->v, &r->capv, 3 * (r->nv + 1), sizeof *r->v, 256)) return oom(err);
    for (int k = 0; k < 3; k++) r->v[3 * r->nv + (size_t)k] = (float)p[k];
    r->nv++, o->nv++, o->kind = 1;
    return MP_OK;
}

static int on_triangle(reader *r, const attr *a, size_t na, mp_error *err)
{
    object *o = &r->o[r->cur];
    static const char *const names[3] = {"v1", "v2", "v3"};
    unsigned long v[3];
    for (int k = 0; k < 3; k++) {
        const char *s = get(a, na, names[k]);
        if (!s || index_of(s, &v[k]) || v[k] >= o->nv)
            return mp__seterr(err, MP_EMESH, "3mf: object %lu, triangle %zu: %s names no vertex of its %zu", o->id, o->nt,
                              names[k], o->nv);
    }
    if (r->nt >= r->max_t)
        return mp__seterr(err, MP_ETOOLARGE, "3mf: more than %zu triangles (the limit)", r->max_t);
    if (mp__array_room((void **)&r->t, &r->capt, 3 * (r->nt + 1), sizeof *r->t, 256)) return oom(err);
    for (int k = 0; k < 3; k++) r->t[3 * r->nt + (size_t)k] = (uint32_t)v[k];
    r->nt++, o->nt++, o->kind = 1;
    return MP_OK;
}

/* A component (of the object being read) or a build item. */
static int on_ref(reader *r, const attr *a, size_t na, int item, mp_error *err)
{
    const char *what = item ? "build item" : "component", *s = get(a, na, "objectid"), *m = get(a, na, "transform");
    size_t k = item ? r->ni : r->nc;
    ref f = {0, identity()};
    if (get(a, na, "p:path"))
        return mp__seterr(err, MP_EMESH, "3mf: %s %zu is in another model part (p:path: the production extension is not "
                          "read)", what, k + 1);
    if (!s || index_of(s, &f.id)) return mp__seterr(err, MP_EMESH, "3mf: %s %zu has no objectid", what, k + 1);
    if (m && transform(m, &f.t))
        return mp__seterr(err, MP_EMESH, "3mf: %s %zu: transform must be 12 finite numbers", what, k + 1);
    if (item) {
        if (r->ni >= r->max_t) return mp__seterr(err, MP_ETOOLARGE, "3mf: more than %zu build items", r->max_t);
        if (mp__array_room((void **)&r->items, &r->capi, r->ni + 1, sizeof *r->items, 256)) return oom(err);
        r->items[r->ni++] = f;
    } else {
        if (r->nc >= r->max_t) return mp__seterr(err, MP_ETOOLARGE, "3mf: more than %zu components", r->max_t);
        if (mp__array_room((void **)&r->c, &r->capc, r->nc + 1, sizeof *r->c, 256)) return oom(err);
        r->c[r->nc++] = f;
        r->o[r->cur].nc++, r->o[r->cur].kind = 2;
    }
    return MP_OK;
}

static int element(reader *r, const char *name, size_t len, const attr *a, size_t na, int close, mp_error *err)
{
#define IS(s) (len == sizeof s - 1 && !memcmp(name, s, len))
    if (memchr(name, ':', len)) return MP_OK; /* an extension's element */
    if (close) {
        if (IS("object")) r->cur = -1;
        else if (IS("build")) r->in_build = 0;
        return MP_OK;
    }
    if (IS("model")) {
        const char *u = get(a, na, "unit");
        r->seen_model = 1;
        if (u && unit_of(u, &r->unit)) return mp__seterr(err, MP_EMESH, "3mf: unit '%.40s' is not a 3MF unit", u);
        return MP_OK;
    }
    if (!r->seen_model) return mp__seterr(err, MP_EMESH, "3mf: the model part does not start with <model>");
    if (IS("object")) return on_object(r, a, na, err);
    if (IS("build")) r->in_build = 1;
    else if (IS("vertex") && r->cur >= 0) return on_vertex(r, a, na, err);
    else if (IS("triangle") && r->cur >= 0) return on_triangle(r, a, na, err);
    else if (IS("component") && r->cur >= 0) return on_ref(r, a, na, 0, err);
    else if (IS("item") && r->in_build) return on_ref(r, a, na, 1, err);
    return MP_OK;
#undef IS
}

/* --- the tokenizer --- */

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

/* The attributes of tag text p[0..n) (after its name), values
 * NUL-terminated in place.  -1 when malformed. */
static int attributes(char *p, size_t n, attr *a, size_t *na)
{
    size_t i = 0;
    *na = 0;
    for (;;) {
        while (i < n && is_space(p[i])) i++;
        if (i == n) return 0;
        size_t s = i;
        while (i < n && !is_space(p[i]) && p[i] != '=') i++;
        size_t nlen = i - s;
        while (i < n && is_space(p[i])) i++;
        if (!nlen || i == n || p[i] != '=') return -1;
        i++;
        while (i < n && is_space(p[i])) i++;
        if (i == n || (p[i] != '"' && p[i] != '\'')) return -1;
        char q = p[i++];
        size_t v = i;
        while (i < n && p[i] != q) i++;
        if (i == n) return -1;
        p[i++] = 0;
        if (*na < MAX_ATTRS) a[(*na)++] = (attr){p + s, p + v, nlen};
    }
}

/* One tag p[0..n) without its '<' and '>'. */
static int tag(reader *r, char *p, size_t n, mp_error *err)
{
    int close = n && p[0] == '/';
    if (close) p++, n--;
    int empty = !close && n && p[n - 1] == '/';
    if (empty) n--;
    size_t k = 0;
    while (k < n && !is_space(p[k])) k++;
    attr a[MAX_ATTRS] = {{0}};
    size_t na = 0;
    if (!k || (!close && attributes(p + k, n - k, a, &na)))
        return mp__seterr(err, MP_EMESH, "3mf: a malformed tag '<%.*s' after %zu bytes of the model", (int)(k < 40 ? k : 40), p,
                          r->xml_total);
    int rc = element(r, p, k, a, na, close, err);
    if (rc == MP_OK && empty && !close) rc = element(r, p, k, NULL, 0, 1, err);
    return rc;
}

/* The end of the construct starting at p[0] == '<' within p[0..n): the
 * index just past it, 0 when it is not all there yet. */
static size_t construct_end(const char *p, size_t n, int *kind)
{
    static const struct {
        const char *open, *close;
    } marks[] = {{"<!--", "-->"}, {"<![CDATA[", "]]>"}, {"<?", "?>"}};
    for (int m = 0; m < 3; m++) {
        size_t lo = strlen(marks[m].open), lc = strlen(marks[m].close);
        if (n < lo && !memcmp(p, marks[m].open, n)) return *kind = 1, 0; /* (can't tell yet) */
        if (n >= lo && !memcmp(p, marks[m].open, lo)) {
            *kind = 1;
            for (size_t i = lo; i + lc <= n; i++)
                if (!memcmp(p + i, marks[m].close, lc)) return i + lc;
            return 0;
        }
    }
    *kind = n > 1 && p[1] == '!' ? 2 : 0; /* a DOCTYPE or other declaration */
    char q = 0;
    for (size_t i = 1; i < n; i++) {
        if (q) q = p[i] == q ? 0 : q;
        else if (p[i] == '"' || p[i] == '\'') q = p[i];
        else if (p[i] == '>') return i + 1;
    }
    return 0;
}

/* Parses the window's complete constructs; keeps the rest. */
static int parse(reader *r, int last, mp_error *err)
{
    size_t i = 0;
    int rc = MP_OK;
    while (rc == MP_OK && i < r->n) {
        char *lt = memchr(r->buf + i, '<', r->n - i);
        if (!lt) {
            i = r->n;
            break;
        }
        i = (size_t)(lt - r->buf);
        int kind;
        size_t end = construct_end(lt, r->n - i, &kind);
        if (!end) break;
        if (kind == 2) return mp__seterr(err, MP_EMESH, "3mf: a DOCTYPE or declaration in the model (not read: entities)");
        if (kind == 0) rc = tag(r, lt + 1, end - 2, err);
        i += end;
    }
    if (rc != MP_OK) return rc;
    if (i) memmove(r->buf, r->buf + i, r->n - i), r->n -= i;
    if (r->n > MP_3MF_TAG_MAX)
        return mp__seterr(err, MP_EMESH, "3mf: a tag or comment longer than %u bytes after %zu bytes of the model",
                          MP_3MF_TAG_MAX, r->xml_total - r->n);
    if (last && r->n) return mp__seterr(err, MP_EMESH, "3mf: the model ends inside a tag (truncated?)");
    return MP_OK;
}

static int feed(void *user, const char *chunk, size_t n, mp_error *err)
{
    reader *r = user;
    int rc = mp__interrupted(r->lim ? r->lim->ctx : NULL, err);
    if (rc != MP_OK) return rc;
    if (n > r->xml_max - r->xml_total)
        return mp__seterr(err, MP_ETOOLARGE, "3mf: the model inflates past %zu bytes (%u a vertex or triangle allowed)",
                          r->xml_max, MP_3MF_XML_PER_ITEM);
    r->xml_total += n;
    if (mp__array_room((void **)&r->buf, &r->cap, r->n + n + 1, 1, 256)) return oom(err);
    memcpy(r->buf + r->n, chunk, n);
    r->n += n;
    r->buf[r->n] = 0;
    return parse(r, 0, err);
}

/* --- the soup: objects expanded by their components and the build --- */

static size_t sat_add(size_t a, size_t b)
{
    return a > SIZE_MAX / 4 - b ? SIZE_MAX / 4 : a + b;
}

static int by_id(const void *a, const void *b)
{
    unsigned long x = ((const object *)a)->id, y = ((const object *)b)->id;
    return x < y ? -1 : x > y;
}

/* The object called id (the objects sorted by id: sort_objects). */
static object *find(const reader *r, unsigned long id)
{
    object key;
    key.id = id;
    return bsearch(&key, r->o, r->no, sizeof *r->o, by_id);
}

/* The objects in id order, for find; two with one id are refused. */
static int sort_objects(reader *r, mp_error *err)
{
    if (r->no) qsort(r->o, r->no, sizeof *r->o, by_id);
    for (size_t k = 1; k < r->no; k++)
        if (r->o[k].id == r->o[k - 1].id) return mp__seterr(err, MP_EMESH, "3mf: two objects have id %lu", r->o[k].id);
    return MP_OK;
}

/* o's counts once expanded (memoised), checking nesting and cycles. */
static int count(reader *r, object *o, int depth, mp_error *err)
{
    if (o->state == 2) return MP_OK;
    if (o->state == 1) return mp__seterr(err, MP_EMESH, "3mf: object %lu contains itself (a cycle of components)", o->id);
    if (depth > MP_3MF_DEPTH)
        return mp__seterr(err, MP_EMESH, "3mf: components nest deeper than %d levels (object %lu)", MP_3MF_DEPTH, o->id);
    o->state = 1;
    o->xv = o->kind == 1 ? o->nv : 0, o->xt = o->kind == 1 ? o->nt : 0;
    for (size_t k = 0; o->kind == 2 && k < o->nc; k++) {
        object *sub = find(r, r->c[o->c0 + k].id);
        if (!sub) return mp__seterr(err, MP_EMESH, "3mf: object %lu's component names object %lu, which the model does not "
                                    "have", o->id, r->c[o->c0 + k].id);
        int rc = count(r, sub, depth + 1, err);
        if (rc != MP_OK) return rc;
        o->xv = sat_add(o->xv, sub->xv), o->xt = sat_add(o->xt, sub->xt);
    }
    o->state = 2;
    return MP_OK;
}

typedef struct soup_out {
    double *xyz;
    size_t *tri;
    size_t nv, nt, objects;
} soup_out;

static void emit(const reader *r, const object *o, const affine *t, soup_out *s)
{
    if (o->kind == 1) {
        size_t base = s->nv;
        for (size_t i = 0; i < o->nv; i++) {
            const float *p = r->v + 3 * (o->v0 + i);
            for (int q = 0; q < 3; q++)
                s->xyz[3 * s->nv + (size_t)q] = t->m[q][0] * p[0] + t->m[q][1] * p[1] + t->m[q][2] * p[2] + t->m[q][3];
            s->nv++;
        }
        for (size_t i = 0; i < 3 * o->nt; i++) s->tri[3 * s->nt + i] = base + r->t[3 * o->t0 + i];
        s->nt += o->nt, s->objects++;
        return;
    }
    for (size_t k = 0; o->kind == 2 && k < o->nc; k++) {
        const ref *c = &r->c[o->c0 + k];
        affine u = compose(t, &c->t);
        emit(r, find(r, c->id), &u, s);
    }
}

/* The build expanded into out: counted first, refused when over. */
static int expand(reader *r, soup_out *out, mp_error *err)
{
    size_t xv = 0, xt = 0;
    int rc = sort_objects(r, err);
    if (rc != MP_OK) return rc;
    for (size_t k = 0; k < r->ni; k++) {
        object *o = find(r, r->items[k].id);
        if (!o) return mp__seterr(err, MP_EMESH, "3mf: build item %zu names object %lu, which the model does not have", k + 1,
                                  r->items[k].id);
        if ((rc = count(r, o, 0, err)) != MP_OK) return rc;
        xv = sat_add(xv, o->xv), xt = sat_add(xt, o->xt);
    }
    if (xt > r->max_t)
        return mp__seterr(err, MP_ETOOLARGE, "3mf: the build places %s%zu triangles; the limit is %zu",
                          xt == SIZE_MAX / 4 ? "over " : "", xt, r->max_t);
    if (xv > r->max_v)
        return mp__seterr(err, MP_ETOOLARGE, "3mf: the build places %s%zu vertices; the limit is %zu",
                          xv == SIZE_MAX / 4 ? "over " : "", xv, r->max_v);
    out->xyz = malloc(sizeof *out->xyz * 3 * (xv ? xv : 1));
    out->tri = malloc(sizeof *out->tri * 3 * (xt ? xt : 1));
    if (!out->xyz || !out->tri) return oom(err);
    for (size_t k = 0; k < r->ni; k++) emit(r, find(r, r->items[k].id), &r->items[k].t, out);
    return MP_OK;
}

typedef struct text {
    char buf[MP_3MF_TAG_MAX + 1];
    size_t n;
} text;

static int collect(void *user, const char *chunk, size_t n, mp_error *err)
{
    text *t = user;
    if (n > MP_3MF_TAG_MAX - t->n)
        return mp__seterr(err, MP_EMESH, "3mf: _rels/.rels is longer than %u bytes", MP_3MF_TAG_MAX);
    memcpy(t->buf + t->n, chunk, n);
    t->n += n;
    t->buf[t->n] = 0;
    return MP_OK;
}

/* The value of attribute name in tag [p, end), into out. */
static int attr_in(const char *p, const char *end, const char *name, char *out, size_t cap)
{
    size_t n = strlen(name);
    for (const char *q = p; q + n + 2 < end; q++) {
        if (memcmp(q, name, n) || q[n] != '=' || (q[n + 1] != '"' && q[n + 1] != '\'') || !is_space(q[-1])) continue;
        const char *v = q + n + 2, *e = memchr(v, q[n + 1], (size_t)(end - v));
        if (!e || (size_t)(e - v) >= cap) return 0;
        memcpy(out, v, (size_t)(e - v));
        out[e - v] = 0;
        return 1;
    }
    return 0;
}

/* The root model part's name, from _rels/.rels (3D/3dmodel.model when it
 * names none). */
static int root_part(const void *data, size_t len, char *name, size_t cap, mp_error *err)
{
    snprintf(name, cap, "3D/3dmodel.model");
    mp__zip_entry e;
    int found = 0, rc = mp__zip_find(data, len, "_rels/.rels", &e, &found, err);
    if (rc != MP_OK || !found) return rc;
    text *t = malloc(sizeof *t);
    if (!t) return oom(err);
    t->n = 0, t->buf[0] = 0;
    rc = mp__zip_read(data, len, &e, MP_3MF_TAG_MAX, collect, t, err);
    for (const char *p = t->buf; rc == MP_OK && (p = strstr(p, "<Relationship")) != NULL; p++) {
        const char *end = strchr(p, '>');
        char type[512], target[512];
        if (!end) break;
        size_t lt;
        if (attr_in(p, end, "Type", type, sizeof type) && (lt = strlen(type)) >= 8 && !strcmp(type + lt - 8, "/3dmodel") &&
            attr_in(p, end, "Target", target, sizeof target)) {
            snprintf(name, cap, "%s", target);
            break;
        }
    }
    free(t);
    if (rc == MP_ETOOLARGE) rc = mp__seterr(err, MP_EMESH, "3mf: _rels/.rels is longer than %u bytes", MP_3MF_TAG_MAX);
    return rc;
}

static void reader_free(reader *r)
{
    free(r->v), free(r->t), free(r->o), free(r->c), free(r->items), free(r->buf);
}

int mp__mesh_3mf_read(const void *data, size_t len, const mp_mesh_limits *lim, double **xyz, size_t *nv, size_t **tri,
                      size_t *nt, double *mm_per_unit, size_t *objects, mp_error *err)
{
    *xyz = NULL, *tri = NULL, *nv = *nt = *objects = 0, *mm_per_unit = 1;
    reader r;
    memset(&r, 0, sizeof r);
    r.lim = lim, r.cur = -1, r.unit = 1;
    r.max_t = lim && lim->max_triangles ? lim->max_triangles : MP_MAX_MESH_TRIANGLES;
    r.max_v = lim && lim->max_vertices ? lim->max_vertices : r.max_t;
    r.xml_max = (size_t)MP_3MF_XML_PER_ITEM * (r.max_t + r.max_v) + (1u << 20);
    char name[512];
    mp__zip_entry e;
    int found = 0, rc = root_part(data, len, name, sizeof name, err);
    if (rc == MP_OK) rc = mp__zip_find(data, len, name, &e, &found, err);
    if (rc == MP_OK && !found) rc = mp__seterr(err, MP_EMESH, "3mf: the package has no model part %.200s", name);
    if (rc == MP_OK) rc = mp__zip_read(data, len, &e, r.xml_max, feed, &r, err);
    if (rc == MP_OK) rc = parse(&r, 1, err);
    if (rc == MP_OK && !r.seen_model) rc = mp__seterr(err, MP_EMESH, "3mf: %.200s holds no <model>", name);
    soup_out s = {0};
    if (rc == MP_OK) rc = expand(&r, &s, err);
    reader_free(&r);
    if (rc != MP_OK) {
        free(s.xyz), free(s.tri);
        return rc;
    }
    *xyz = s.xyz, *tri = s.tri, *nv = s.nv, *nt = s.nt, *objects = s.objects, *mm_per_unit = r.unit;
    return MP_OK;
}
