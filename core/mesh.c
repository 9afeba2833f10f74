/*
 * mesh.c - meshes read (mesh.h): the format sniffed, STL, OBJ and OFF read
 * here and by CGAL, 3MF by mesh_3mf.c; placed (units, scale, rotation,
 * centring) and prepared for slicing (slicing.c cuts them).
 */
#include "mesh.h"
#include "mesh_private.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "geom.h"
#include "mesh_3mf.h"
#include "unzip.h"

#define MESH_SMALL (64u << 20) /* a file this small cannot need gigabytes */


/* The triangle count of a binary STL (little-endian, after the 80-byte
 * header; the caller checked that 84 bytes are there). */
static unsigned long stl_count(const unsigned char *u)
{
    return u[80] | (unsigned long)u[81] << 8 | (unsigned long)u[82] << 16 | (unsigned long)u[83] << 24;
}

static int starts(const char *p, size_t len, const char *word)
{
    size_t n = strlen(word);
    return len >= n && !memcmp(p, word, n);
}

/* A zip (local file header "PK\3\4") that holds 3D/3dmodel.model (its
 * name is in a local header, and in the central directory at the end). */
static int is_3mf(const void *data, size_t len)
{
    static const char name[] = "3D/3dmodel.model";
    const unsigned char *u = data;
    if (!mp__zip_is(data, len)) return 0;
    for (size_t i = 0; i + sizeof name - 1 <= len; i++)
        if (u[i] == '3' && !memcmp(u + i, name, sizeof name - 1)) return 1;
    return 0;
}

const char *mp_mesh_sniff(const void *data, size_t len)
{
    const char *p = data;
    size_t skip = 0;
    while (skip < len && (p[skip] == ' ' || p[skip] == '\t' || p[skip] == '\r' || p[skip] == '\n')) skip++;
    const char *q = p + skip;
    size_t n = len - skip;
    if (is_3mf(data, len)) return "3mf";
    if (len >= 84) { /* binary STL: an 80-byte header, a count, 50 bytes a triangle */
        const unsigned char *u = data;
        unsigned long count = stl_count(u);
        if (84 + 50 * (unsigned long long)count == len) return "stl";
    }
    if (starts(q, n, "solid") && (n == 5 || q[5] == ' ' || q[5] == '\n' || q[5] == '\r')) return "stl";
    for (size_t i = 0; i < len && i < 512; i++) /* binary, not JSON: a (truncated?) binary STL */
        if ((unsigned char)p[i] < 9 || ((unsigned char)p[i] > 13 && (unsigned char)p[i] < 32)) return "stl";
    if (starts(q, n, "OFF") || starts(q, n, "COFF") || starts(q, n, "NOFF")) return "off";
    if (starts(q, n, "<?xml") || starts(q, n, "<svg")) return "svg";
    if (n && (q[0] == '{' || q[0] == '[')) return NULL;
    /* OBJ: lines of "v x y z", "f ...", comments */
    for (size_t i = 0; i + 2 < n && i < 4096; i++)
        if ((i == 0 || q[i - 1] == '\n') && q[i] == 'v' && q[i + 1] == ' ') return "obj";
    return NULL;
}

/* --- OFF and OBJ, read here line by line: every count is checked against
 * the file before anything is reserved (CGAL's stream readers trust them:
 * a 320-byte OFF had them allocate 2 GB, found by fuzz_mesh) --- */

typedef struct soup {
    double *xyz;
    size_t nv, capv;
    size_t *tri;
    size_t nt, capt;
    size_t max_v, max_t; /* the budget (mp_mesh_limits) */
} soup;

/* The soup's growth past its budget: MP_ETOOLARGE, else MP_ENOMEM. */
static int grow_failed(const soup *s, mp_error *err)
{
    if (s->nt >= s->max_t) return mp__seterr(err, MP_ETOOLARGE, "more than %zu triangles (the limit)", s->max_t);
    if (s->nv >= s->max_v) return mp__seterr(err, MP_ETOOLARGE, "more than %zu vertices (the limit)", s->max_v);
    return mp__seterr(err, MP_ENOMEM, "out of memory reading the mesh");
}

/* Three numbers from text (OFF and OBJ vertices): 0, or -1 if fewer. */
static int read_xyz(const char *text, double v[3])
{
    const char *e = text;
    for (int k = 0; k < 3; k++) {
        char *f;
        v[k] = strtod(e, &f);
        if (f == e) return -1;
        e = f;
    }
    return 0;
}

static int add_vertex(soup *s, const double *p)
{
    if (s->nv >= s->max_v) return -1;
    if (s->nv == s->capv) {
        size_t cap = s->capv ? 2 * s->capv : 1024;
        double *x = realloc(s->xyz, sizeof *x * 3 * cap);
        if (!x) return -1;
        s->xyz = x, s->capv = cap;
    }
    memcpy(s->xyz + 3 * s->nv++, p, sizeof *p * 3);
    return 0;
}

static int add_triangle(soup *s, size_t a, size_t b, size_t c)
{
    if (s->nt >= s->max_t) return -1;
    if (s->nt == s->capt) {
        size_t cap = s->capt ? 2 * s->capt : 1024;
        size_t *t = realloc(s->tri, sizeof *t * 3 * cap);
        if (!t) return -1;
        s->tri = t, s->capt = cap;
    }
    s->tri[3 * s->nt] = a, s->tri[3 * s->nt + 1] = b, s->tri[3 * s->nt + 2] = c, s->nt++;
    return 0;
}

/* The next line of [*p, end) into buf (NUL-terminated, at most n - 1
 * bytes, the rest of a longer line skipped); 0 at the end. */
/* --- binary STL, read here: 50 bytes a triangle (a normal, three
 * corners, two attribute bytes), corners merged by exact position as
 * CGAL's reader does, through a hash table of vertex indices (a tenth of
 * the memory of CGAL's reader, which also copies the file twice) --- */

static float le_float(const unsigned char *b)
{
    uint32_t u = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static uint64_t hash_point(const double *p)
{
    uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (int k = 0; k < 3; k++) {
        uint64_t b;
        double v = p[k] == 0 ? 0 : p[k]; /* -0 and 0 are one position */
        memcpy(&b, &v, sizeof b);
        h = (h ^ b) * 0xff51afd7ed558ccdULL;
        h ^= h >> 33;
    }
    return h;
}

typedef struct vtable {
    uint32_t *slot; /* vertex index + 1; 0 = empty */
    size_t mask;
} vtable;

static int vtable_grow(vtable *t, const soup *s)
{
    size_t n = t->slot ? 2 * (t->mask + 1) : 1 << 16;
    uint32_t *slot = calloc(n, sizeof *slot);
    if (!slot) return -1;
    for (size_t i = 0; i < s->nv; i++) {
        size_t at = (size_t)hash_point(s->xyz + 3 * i) & (n - 1);
        while (slot[at]) at = (at + 1) & (n - 1);
        slot[at] = (uint32_t)i + 1;
    }
    free(t->slot);
    t->slot = slot, t->mask = n - 1;
    return 0;
}

/* The index of point p, added when new; (size_t)-1 when memory runs out. */
static size_t vertex_of(vtable *t, soup *s, const double *p)
{
    if ((s->nv + 1) * 2 > t->mask + 1 && vtable_grow(t, s)) return (size_t)-1;
    size_t at = (size_t)hash_point(p) & t->mask;
    for (; t->slot[at]; at = (at + 1) & t->mask) {
        const double *q = s->xyz + 3 * (t->slot[at] - 1);
        if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) return t->slot[at] - 1;
    }
    if (add_vertex(s, p)) return (size_t)-1;
    t->slot[at] = (uint32_t)s->nv;
    return s->nv - 1;
}

/* A binary STL whose size matches its count (checked by the caller). */
static int read_stl_binary(const unsigned char *u, size_t len, soup *s, mp_error *err)
{
    size_t nt = (len - 84) / 50;
    if (nt > s->max_t) return mp__seterr(err, MP_ETOOLARGE, "%zu triangles; the limit is %zu", nt, s->max_t);
    vtable t = {NULL, 0};
    s->tri = malloc(sizeof *s->tri * 3 * (nt ? nt : 1));
    s->capt = nt;
    int rc = s->tri && vtable_grow(&t, s) == 0 ? MP_OK : MP_ENOMEM;
    for (size_t k = 0; rc == MP_OK && k < nt; k++) {
        const unsigned char *f = u + 84 + 50 * k + 12;
        for (int c = 0; rc == MP_OK && c < 3; c++) {
            double p[3] = {le_float(f + 12 * c), le_float(f + 12 * c + 4), le_float(f + 12 * c + 8)};
            size_t v = vertex_of(&t, s, p);
            if (v == (size_t)-1) rc = s->nv >= s->max_v ? MP_ETOOLARGE : MP_ENOMEM;
            else s->tri[3 * k + (size_t)c] = v;
        }
    }
    free(t.slot);
    if (rc != MP_OK) return grow_failed(s, err);
    s->nt = nt;
    return MP_OK;
}

static int next_line(const char **p, const char *end, char *buf, size_t n, long *lineno)
{
    if (*p >= end) return 0;
    size_t k = 0;
    while (*p < end && **p != '\n') {
        if (k + 1 < n) buf[k++] = **p;
        (*p)++;
    }
    if (*p < end) (*p)++;
    buf[k] = 0;
    char *hash = strchr(buf, '#');
    if (hash) *hash = 0;
    (*lineno)++;
    return 1;
}

static int blank(const char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r') s++;
    return !*s;
}

/* A face of n vertex indices (0-based, checked) as a fan of triangles. */
static int add_face(soup *s, const size_t *ids, size_t n)
{
    for (size_t j = 2; j < n; j++)
        if (add_triangle(s, ids[0], ids[j - 1], ids[j])) return -1;
    return 0;
}

#define FACE_MAX 1024 /* vertices of one face */

static int read_off(const char *p, size_t len, soup *s, mp_error *err)
{
    const char *end = p + len;
    char line[4096];
    long no = 0;
    unsigned long long nv = 0, nf = 0;
    int stage = 0; /* 0 "OFF", 1 counts, 2 vertices, 3 faces */
    size_t ids[FACE_MAX];
    while (next_line(&p, end, line, sizeof line, &no)) {
        if (blank(line)) continue;
        char *q = line;
        if (stage == 0) {
            while (*q == ' ' || *q == '\t') q++;
            if (strncmp(q, "OFF", 3) && strncmp(q + 1, "OFF", 3) && strncmp(q + 2, "OFF", 3))
                return mp__seterr(err, MP_EMESH, "OFF: line %ld: expected the OFF keyword", no);
            q = strstr(q, "OFF") + 3;
            stage = 1;
            if (blank(q)) continue;
        }
        if (stage == 1) {
            char *e;
            nv = strtoull(q, &e, 10);
            nf = strtoull(e, &e, 10);
            if (e == q || nv > len / 6 || nf > len / 8)
                return mp__seterr(err, MP_EMESH, "OFF: line %ld: counts %llu vertices, %llu faces: not what %zu bytes "
                                                 "can hold", no, nv, nf, len);
            stage = nv ? 2 : 3;
            continue;
        }
        if (stage == 2) {
            double v[3];
            if (read_xyz(q, v)) return mp__seterr(err, MP_EMESH, "OFF: line %ld: a vertex needs x y z", no);
            if (add_vertex(s, v)) return grow_failed(s, err);
            if (s->nv == nv) stage = 3;
            continue;
        }
        char *e;
        unsigned long long n = strtoull(q, &e, 10);
        if (e == q || n < 3 || n > FACE_MAX)
            return mp__seterr(err, MP_EMESH, "OFF: line %ld: a face of %llu vertices (3 to %d)", no, n, FACE_MAX);
        for (size_t k = 0; k < n; k++) {
            char *f;
            unsigned long long id = strtoull(e, &f, 10);
            if (f == e || id >= nv)
                return mp__seterr(err, MP_EMESH, "OFF: line %ld: vertex index %llu of %llu vertices", no, id, nv);
            ids[k] = (size_t)id, e = f;
        }
        if (add_face(s, ids, n)) return grow_failed(s, err);
        if (--nf == 0) break;
    }
    if (stage < 3 || s->nv != nv) return mp__seterr(err, MP_EMESH, "OFF: the file ends before its %llu vertices", nv);
    return MP_OK;
}

static int read_obj(const char *p, size_t len, soup *s, mp_error *err)
{
    const char *end = p + len;
    char line[4096];
    long no = 0;
    size_t ids[FACE_MAX];
    while (next_line(&p, end, line, sizeof line, &no)) {
        char *q = line;
        while (*q == ' ' || *q == '\t') q++;
        if (q[0] == 'v' && (q[1] == ' ' || q[1] == '\t')) {
            double v[3];
            if (read_xyz(q + 1, v)) return mp__seterr(err, MP_EMESH, "OBJ: line %ld: a vertex needs x y z", no);
            if (add_vertex(s, v)) return grow_failed(s, err);
        } else if (q[0] == 'f' && (q[1] == ' ' || q[1] == '\t')) {
            size_t n = 0;
            char *e = q + 1;
            for (;;) {
                while (*e == ' ' || *e == '\t' || *e == '\r') e++;
                if (!*e) break;
                char *f;
                long long id = strtoll(e, &f, 10);
                if (f == e) return mp__seterr(err, MP_EMESH, "OBJ: line %ld: a face needs vertex numbers", no);
                if (id < 0) id += (long long)s->nv + 1; /* relative */
                if (id < 1 || (unsigned long long)id > s->nv || n == FACE_MAX)
                    return mp__seterr(err, MP_EMESH, "OBJ: line %ld: vertex %lld of %zu so far", no, id, s->nv);
                ids[n++] = (size_t)(id - 1);
                while (*f && *f != ' ' && *f != '\t' && *f != '\r') f++; /* "/texture/normal" */
                e = f;
            }
            if (n < 3) return mp__seterr(err, MP_EMESH, "OBJ: line %ld: a face of %zu vertices", no, n);
            if (add_face(s, ids, n)) return grow_failed(s, err);
        }
    }
    return MP_OK;
}

/* m's box from its soup. */
static void extent(mp_mesh *m)
{
    for (int a = 0; a < 3; a++) m->lo[a] = HUGE_VAL, m->hi[a] = -HUGE_VAL;
    for (size_t i = 0; i < m->nv; i++)
        for (int a = 0; a < 3; a++) m->lo[a] = fmin(m->lo[a], m->xyz[3 * i + a]), m->hi[a] = fmax(m->hi[a], m->xyz[3 * i + a]);
}

static const struct {
    const char *name;
    double mm;
} units[] = {{"mm", 1}, {"cm", 10}, {"m", 1000}, {"in", 25.4}, {"micron", 1e-3}, {"ft", 304.8}};

int mp_mesh_units(const char *name, double *mm)
{
    for (size_t k = 0; k < sizeof units / sizeof *units; k++)
        if (!strcmp(name, units[k].name)) return *mm = units[k].mm, 1;
    return 0;
}

const char *mp_mesh_units_name(double mm)
{
    for (size_t k = 0; k < sizeof units / sizeof *units; k++)
        if (units[k].mm == mm) return units[k].name;
    return "mm";
}

int mp_mesh_place(mp_mesh *m, const mp_mesh_placement *p, mp_error *err)
{
    if (m->slicer) return mp__seterr(err, MP_EINTERNAL, "the mesh is placed before it is prepared");
    double k = (p->units_mm > 0 ? p->units_mm : m->file_mm) * p->scale; /* (0: the file's units) */
    if (!(k > 0 && isfinite(k) && k <= 1e6))
        return mp__seterr(err, MP_EPARAM, "scale: units x scale must be in (0, 1e6] mm per unit, got %g", k);
    double R[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int a = 0; a < 3; a++) { /* about x, then y, then z: R = Rz Ry Rx */
        if (!isfinite(p->rotate[a])) return mp__seterr(err, MP_EPARAM, "rotate: not a finite angle");
        double t = p->rotate[a] * MP_PI / 180, c = cos(t), s = sin(t), A[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, B[3][3];
        int i = (a + 1) % 3, j = (a + 2) % 3;
        A[i][i] = c, A[i][j] = -s, A[j][i] = s, A[j][j] = c;
        for (int r = 0; r < 3; r++)
            for (int q = 0; q < 3; q++) B[r][q] = A[r][0] * R[0][q] + A[r][1] * R[1][q] + A[r][2] * R[2][q];
        memcpy(R, B, sizeof R);
    }
    for (size_t v = 0; v < m->nv; v++) {
        double *x = &m->xyz[3 * v], y[3];
        for (int r = 0; r < 3; r++) y[r] = k * (R[r][0] * x[0] + R[r][1] * x[1] + R[r][2] * x[2]);
        memcpy(x, y, sizeof y);
    }
    extent(m);
    if (p->center) { /* the plane's axes centred on 0, the build axis from 0 */
        double d[3];
        for (int a = 0; a < 3; a++) d[a] = a == p->axis ? -m->lo[a] : -(m->lo[a] + m->hi[a]) / 2;
        for (size_t v = 0; v < m->nv; v++)
            for (int a = 0; a < 3; a++) m->xyz[3 * v + a] += d[a];
        extent(m);
    }
    return MP_OK;
}

const char *mp_mesh_size_warning(const mp_mesh *m, char *buf, size_t n)
{
    double side = 0;
    for (int a = 0; a < 3; a++) side = fmax(side, m->hi[a] - m->lo[a]);
    if (side < MP_MESH_SMALL_PART)
        snprintf(buf, n, "the part is %.4g mm across: is it in inches? try --units in (or --scale)", side);
    else if (side > MP_MESH_LARGE_PART)
        snprintf(buf, n, "the part is %.4g m across: is it in micrometres, or in mm scaled up? try --scale", side / 1000);
    else return NULL;
    return buf;
}

int mp_mesh_read_soup(const void *data, size_t len, const char *format, mp_mesh **out, mp_error *err)
{
    return mp_mesh_read_soup_within(data, len, format, NULL, out, err);
}

int mp_mesh_read_soup_within(const void *data, size_t len, const char *format, const mp_mesh_limits *lim,
                             mp_mesh **out, mp_error *err)
{
    *out = NULL;
    size_t max_t = lim && lim->max_triangles ? lim->max_triangles : MP_MAX_MESH_TRIANGLES;
    size_t max_v = lim && lim->max_vertices ? lim->max_vertices : max_t;
    if (!format) format = mp_mesh_sniff(data, len);
    if (!format || !strcmp(format, "svg"))
        return mp__seterr(err, MP_EMESH, "not a mesh: expected STL (binary or ASCII), OBJ or OFF");
    if (strcmp(format, "stl") && strcmp(format, "obj") && strcmp(format, "off") && strcmp(format, "3mf"))
        return mp__seterr(err, MP_EPARAM, "format: expected stl, obj, off or 3mf, got '%s'", format);
    const unsigned char *u = data;
    if (!strcmp(format, "stl") && len >= 84 && !starts(data, len, "solid")) { /* binary: the size is known */
        unsigned long count = stl_count(u);
        if (84 + 50 * (unsigned long long)count != len)
            return mp__seterr(err, MP_EMESH, "binary STL: the header says %lu triangles (%llu bytes), the file has %zu "
                                             "bytes (truncated?)", count, 84 + 50 * (unsigned long long)count, len);
    } else if (!strcmp(format, "stl") && len < 84 && !starts(data, len, "solid")) {
        return mp__seterr(err, MP_EMESH, "binary STL: %zu bytes, less than its 84-byte header", len);
    }
    mp_mesh *m = calloc(1, sizeof *m);
    if (!m) return mp__seterr(err, MP_ENOMEM, "out of memory reading the mesh");
    m->file_mm = 1;
    char msg[256] = "";
    int g = MP_GEOM_OK, rc = MP_OK;
    int binary = !strcmp(format, "stl") && len >= 84 && (!starts(data, len, "solid") || 84 + 50 * (unsigned long long)stl_count(u) == len);
    if (!strcmp(format, "3mf")) {
        mp_mesh_limits l = {max_t, max_v, lim ? lim->ctx : NULL};
        rc = mp__mesh_3mf_read(data, len, &l, &m->xyz, &m->nv, &m->tri, &m->nt, &m->file_mm, &m->objects, err);
        if (rc != MP_OK) {
            mp_mesh_free(m);
            return rc;
        }
    } else if (!strcmp(format, "stl") && !binary) {
        g = mp_geom_mesh_read(data, len, format, &m->xyz, &m->nv, &m->tri, &m->nt, msg, sizeof msg);
    } else {
        soup sp = {0};
        sp.max_v = max_v, sp.max_t = max_t;
        rc = binary ? read_stl_binary(u, len, &sp, err) : !strcmp(format, "off") ? read_off(data, len, &sp, err)
                                                                                 : read_obj(data, len, &sp, err);
        m->xyz = sp.xyz, m->nv = sp.nv, m->tri = sp.tri, m->nt = sp.nt;
        if (rc != MP_OK) {
            mp_mesh_free(m);
            return rc;
        }
    }
    if (g == MP_GEOM_ENOMEM && len < MESH_SMALL) /* CGAL's readers reserve what a count says (fuzz_mesh) */
        rc = mp__seterr(err, MP_EMESH, "%s: a count in this %zu-byte file asks for more memory than there is "
                                       "(corrupt?)", format, len);
    else if (g == MP_GEOM_ENOMEM)
        rc = mp__seterr(err, MP_ENOMEM, "%s", msg);
    else if (g != MP_GEOM_OK) rc = mp__seterr(err, MP_EMESH, "%s: %s", format, msg);
    else if (rc == MP_OK && m->nt == 0) rc = mp__seterr(err, MP_EMESH, "%s: no triangles (an empty or truncated file?)", format);
    else if (m->nt > max_t)
        rc = mp__seterr(err, MP_ETOOLARGE, "%zu triangles; the limit is %zu", m->nt, max_t);
    for (size_t i = 0; rc == MP_OK && i < 3 * m->nv; i++)
        if (!isfinite(m->xyz[i])) rc = mp__seterr(err, MP_ENONFINITE, "vertex %zu is not finite", i / 3);
    if (rc == MP_OK) {
        extent(m);
        snprintf(m->format, sizeof m->format, "%s", format);
    }
    if (rc != MP_OK) {
        mp_mesh_free(m);
        return rc;
    }
    *out = m;
    return MP_OK;
}

int mp_mesh_prepare(mp_mesh *m, mp_error *err)
{
    if (m->slicer) return MP_OK;
    char msg[256] = "";
    int closed = 0, g = mp_geom_slicer_new(&m->xyz, m->nv, &m->tri, m->nt, &closed, &m->slicer, msg, sizeof msg);
    if (g == MP_GEOM_ENOMEM) return mp__seterr(err, MP_ENOMEM, "%s", msg);
    if (g != MP_GEOM_OK) return mp__seterr(err, MP_EMESH, "%s: %s", m->format, msg);
    m->open = !closed; /* (its cuts' gaps are closed as slicers close them: repair.h) */
    return MP_OK; /* the soup went to the slicer (freed there) */
}

int mp_mesh_read(const void *data, size_t len, const char *format, mp_mesh **out, mp_error *err)
{
    int rc = mp_mesh_read_soup(data, len, format, out, err);
    if (rc == MP_OK && (rc = mp_mesh_prepare(*out, err)) != MP_OK) {
        mp_mesh_free(*out);
        *out = NULL;
    }
    return rc;
}

void mp_mesh_free(mp_mesh *m)
{
    if (!m) return;
    mp_geom_slicer_free(m->slicer);
    free(m->xyz), free(m->tri), free(m);
}

double mp_mesh_file_units(const mp_mesh *m)
{
    return m->file_mm;
}

int mp_mesh_open(const mp_mesh *m)
{
    return m->open;
}

size_t mp_mesh_triangles(const mp_mesh *m)
{
    return m->nt;
}

void mp_mesh_range(const mp_mesh *m, int axis, double *lo, double *hi)
{
    *lo = m->lo[axis], *hi = m->hi[axis];
}
