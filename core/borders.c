/*
 * borders.c - the faces' borders as directed pieces (borders.h): Voronoi
 * ridges and the layer's rings cut where they cross.
 */
#include "borders.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "geom.h"
#include "validate.h"

/* A crossing of ridge r with boundary edge e at point x (t along the
 * ridge, u along the edge). */
typedef struct xing {
    size_t r, e;
    double t, u;
    mp_pt x;
} xing;

typedef struct vec {
    void *p;
    size_t n, cap, size;
} vec;

static void *vec_push(vec *v)
{
    if (v->n == v->cap) {
        size_t cap = v->cap ? 2 * v->cap : 256;
        void *p = realloc(v->p, cap * v->size);
        if (!p) return NULL;
        v->p = p;
        v->cap = cap;
    }
    return (char *)v->p + v->size * v->n++;
}

typedef struct builder {
    const mp__layer *l;
    const mp__bindex *bi;
    const mp__samples *s;
    const mp_pt *pts;   /* face points */
    const double *vxy;
    const size_t *vs;   /* the 3 points of each Voronoi vertex's circle */
    vec segs, xings;
    size_t *cand;       /* edges met along the current ridge */
    size_t ncand, candcap;
    int oom;
    double scale;       /* the layer's size, mm */
} builder;

static void note_edge(void *user, size_t edge, mp_pt a, mp_pt c)
{
    (void)a, (void)c;
    builder *b = user;
    if (b->ncand == b->candcap) {
        size_t cap = b->candcap ? 2 * b->candcap : 64, *p = realloc(b->cand, sizeof *p * cap);
        if (!p) {
            b->oom = 1;
            return;
        }
        b->cand = p;
        b->candcap = cap;
    }
    b->cand[b->ncand++] = edge;
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

static int cmp_t(const void *a, const void *b)
{
    const xing *x = a, *y = b;
    return x->t < y->t ? -1 : x->t > y->t;
}

/* An edge parameter this close to an end is that end: a ridge through a
 * boundary vertex (as when samples sit symmetrically about a corner) must
 * cross both edges there at the vertex itself, not neither edge nor two
 * points a rounding error apart. */
#define MEET_EPS 1e-9

static double snap_end(double u)
{
    return fabs(u) < MEET_EPS ? 0 : fabs(u - 1) < MEET_EPS ? 1 : u;
}

/* Where segment pq meets segment ac (proper or touching, not collinear):
 * 1 and *t, *u their parameters. */
static int meet(mp_pt p, mp_pt q, mp_pt a, mp_pt c, double *t, double *u)
{
    double rx = q.x - p.x, ry = q.y - p.y, sx = c.x - a.x, sy = c.y - a.y;
    double den = rx * sy - ry * sx;
    if (den == 0) return 0;
    double wx = a.x - p.x, wy = a.y - p.y;
    *t = (wx * sy - wy * sx) / den;
    *u = snap_end((wx * ry - wy * rx) / den);
    return *t >= 0 && *t <= 1 && *u >= 0 && *u <= 1;
}

static int add_seg(vec *v, mp_pt p, mp_pt q, size_t face, size_t other)
{
    if (p.x == q.x && p.y == q.y) return 0;
    mp__border *g = vec_push(v);
    if (!g) return -1;
    *g = (mp__border){p, q, face, other};
    return 0;
}

/* Which way along the bisector of ridge rd (+1: to the left of s[0] ->
 * s[1]) its Voronoi vertex v lies, from the vertex's third point k: the
 * circumcentre is on k's side when the angle at k is acute.  Exact enough
 * where the vertex's computed coordinates are not: a nearly collinear
 * triple puts its circumcentre 1e15 mm out, on either side by rounding.
 * The side of k is CGAL's exact orientation, the one the triangulation
 * was built on. */
static double far_side(const builder *b, const mp_geom_ridge *rd, size_t v)
{
    size_t k = b->vs[3 * v];
    for (int i = 0; i < 3; i++)
        if (b->vs[3 * v + i] != rd->s[0] && b->vs[3 * v + i] != rd->s[1]) k = b->vs[3 * v + i];
    mp_pt si = b->pts[rd->s[0]], sj = b->pts[rd->s[1]], sk = b->pts[k];
    double dot = (si.x - sk.x) * (sj.x - sk.x) + (si.y - sk.y) * (sj.y - sk.y); /* well conditioned: k is far */
    int left = mp_geom_orientation(&si.x, &sj.x, &sk.x) > 0; /* from one end or the other: sliver, not collinear */
    return left == (dot > 0) ? 1 : -1;
}

/* The ridge as a segment p -> q that holds all of it near the layer.  A
 * Voronoi vertex far away (the circumcentre of three nearly collinear
 * points can be 1e15 mm off) is replaced by a point on the ridge's line
 * (the bisector of its two points, well conditioned) a few box sizes out,
 * on the side far_side says, and a ray ends there; the vertices near the
 * layer keep their exact coordinates, which the ridges meeting there
 * share. */
static void ridge_ends(const builder *b, const mp_geom_ridge *rd, mp_pt *pp, mp_pt *qq)
{
    mp_pt si = b->pts[rd->s[0]], sj = b->pts[rd->s[1]];
    mp_pt m = {(si.x + sj.x) / 2, (si.y + sj.y) / 2}, d = {-(sj.y - si.y), sj.x - si.x};
    double len = mp__len(d.x, d.y);
    d = (mp_pt){d.x / len, d.y / len};
    const double *bb = b->l->bbox;
    mp_pt c = {(bb[0] + bb[2]) / 2, (bb[1] + bb[3]) / 2};
    double far = 3 * (mp__len(bb[2] - bb[0], bb[3] - bb[1]) + mp__len(m.x - c.x, m.y - c.y));
    mp_pt p = {b->vxy[2 * rd->v[0]], b->vxy[2 * rd->v[0] + 1]}, q = {HUGE_VAL, HUGE_VAL};
    double tq = -HUGE_VAL; /* a ray: outwards, along -d */
    if (rd->v[1] != MP_GEOM_RAY) q = (mp_pt){b->vxy[2 * rd->v[1]], b->vxy[2 * rd->v[1] + 1]};
    if (!(mp__len(p.x - c.x, p.y - c.y) <= far)) {
        double tp = far * far_side(b, rd, rd->v[0]);
        p = (mp_pt){m.x + tp * d.x, m.y + tp * d.y};
    }
    if (rd->v[1] == MP_GEOM_RAY || !(mp__len(q.x - c.x, q.y - c.y) <= far)) {
        tq = rd->v[1] == MP_GEOM_RAY ? -far : far * far_side(b, rd, rd->v[1]);
        q = (mp_pt){m.x + tq * d.x, m.y + tq * d.y};
    }
    *pp = p;
    *qq = q;
}

/* Cuts ridge r where it crosses the boundary: its inside pieces become
 * borders of faces i and j, its crossings go to b->xings. */
static int cut_ridge(builder *b, const mp_geom_ridge *rd, size_t r)
{
    mp_pt p, q;
    ridge_ends(b, rd, &p, &q);
    if (!isfinite(p.x) || !isfinite(p.y) || !isfinite(q.x) || !isfinite(q.y)) return 0;
    b->ncand = 0;
    mp__bindex_along(b->bi, p, q, note_edge, b);
    if (b->oom) return -1;
    mp__sort(b->cand, b->ncand, sizeof *b->cand, cmp_size);
    size_t first = b->xings.n;
    double eps = 1e-12 * b->scale;
    for (size_t k = 0; k < b->ncand; k++) {
        if (k && b->cand[k] == b->cand[k - 1]) continue;
        size_t e = b->cand[k];
        mp_pt a = b->l->pts[e], c = b->l->pts[mp__bindex_next(b->bi, e)];
        double t, u;
        if (!meet(p, q, a, c, &t, &u)) continue;
        xing *x = vec_push(&b->xings);
        if (!x) return -1;
        *x = (xing){r, e, t, u, {a.x + u * (c.x - a.x), a.y + u * (c.y - a.y)}};
        if (u == 0) x->x = a;
        if (u == 1) x->x = c;
        /* a Voronoi vertex on the boundary: one point for every piece */
        if (mp__len(x->x.x - p.x, x->x.y - p.y) <= eps) x->x = p, x->t = 0;
        if (mp__len(x->x.x - q.x, x->x.y - q.y) <= eps) x->x = q, x->t = 1;
    }
    size_t nx = b->xings.n - first, m = 0;
    xing *xs = nx ? (xing *)b->xings.p + first : NULL; /* (no crossing: maybe no vector yet) */
    mp__sort(xs, nx, sizeof *xs, cmp_t);
    for (size_t k = 0; k < nx; k++) /* one crossing where the ridge passes through a vertex */
        if (m == 0 || xs[k].x.x != xs[m - 1].x.x || xs[k].x.y != xs[m - 1].x.y) xs[m++] = xs[k];
    b->xings.n = first + m;
    mp_pt si = b->pts[rd->s[0]];
    for (size_t k = 0; k <= m; k++) { /* the pieces between crossings that are inside */
        mp_pt a = k == 0 ? p : xs[k - 1].x, c = k == m ? q : xs[k].x;
        mp_pt mid = {(a.x + c.x) / 2, (a.y + c.y) / 2};
        if ((a.x == c.x && a.y == c.y) || !mp__bindex_inside(b->bi, mid)) continue;
        int left = mp__orient(a, c, si) > 0; /* point i on the left of a -> c */
        size_t i = rd->s[0], j = rd->s[1];
        if (add_seg(&b->segs, left ? a : c, left ? c : a, i, j) || add_seg(&b->segs, left ? c : a, left ? a : c, j, i))
            return -1;
    }
    return 0;
}

static int cmp_along(const void *a, const void *b)
{
    const xing *x = a, *y = b;
    if (x->e != y->e) return x->e < y->e ? -1 : 1;
    return x->u < y->u ? -1 : x->u > y->u;
}

/* The point two consecutive crossings' ridges share (the owner of the
 * boundary between them); the nearer of the candidates to m if not one. */
static size_t owner_between(const builder *b, const mp_geom_ridge *rd, const xing *x, const xing *y, mp_pt m)
{
    const size_t *a = rd[x->r].s, *c = rd[y->r].s;
    size_t cand[4] = {a[0], a[1], c[0], c[1]}, common = MP__BORDER_NONE;
    int shared = 0;
    for (int i = 0; i < 2; i++)
        for (int k = 0; k < 2; k++)
            if (a[i] == c[k]) common = a[i], shared++;
    if (shared == 1) return common;
    size_t best = cand[0];
    double bd = DBL_MAX;
    for (int k = 0; k < 4; k++) {
        mp_pt p = b->pts[cand[k]];
        double d = mp__len(p.x - m.x, p.y - m.y);
        if (d < bd) bd = d, best = cand[k];
    }
    return best;
}

/* Cuts every ring at the crossings: the boundary between two crossings
 * goes to the face of the point the two ridges share. */
static int cut_rings(builder *b, const mp_geom_ridge *rd)
{
    const mp__layer *l = b->l;
    xing *xs = b->xings.p;
    size_t nx = b->xings.n, k = 0;
    mp__sort(xs, nx, sizeof *xs, cmp_along);
    for (size_t ring = 0; ring < l->nrings; ring++) {
        size_t r0 = l->ring_off[ring], r1 = l->ring_off[ring + 1], from = k;
        while (k < nx && xs[k].e < r1) k++;
        size_t m = k - from;
        if (m == 0) { /* no ridge crosses it: the whole ring is one face's */
            size_t o = b->s->ring_off[ring];
            for (size_t e = r0; e < r1; e++)
                if (add_seg(&b->segs, l->pts[e], l->pts[e + 1 < r1 ? e + 1 : r0], o, MP__BORDER_NONE)) return -1;
            continue;
        }
        for (size_t c = 0; c < m; c++) { /* from crossing x to the next one, y (cyclic) */
            const xing *x = &xs[from + c], *y = &xs[from + (c + 1) % m];
            int straight = y->e == x->e && (c + 1 < m || y->u > x->u); /* y follows x on the same edge */
            mp_pt mid = straight ? (mp_pt){(x->x.x + y->x.x) / 2, (x->x.y + y->x.y) / 2}
                                 : l->pts[mp__bindex_next(b->bi, x->e)];
            size_t own = owner_between(b, rd, x, y, mid);
            if (straight) {
                if (add_seg(&b->segs, x->x, y->x, own, MP__BORDER_NONE)) return -1;
                continue;
            }
            mp_pt at = x->x;
            for (size_t e = x->e, steps = 0; steps <= r1 - r0; steps++) { /* vertex by vertex to y's edge */
                size_t v = mp__bindex_next(b->bi, e);
                if (add_seg(&b->segs, at, l->pts[v], own, MP__BORDER_NONE)) return -1;
                at = l->pts[v];
                e = v;
                if (e == y->e) break;
            }
            if (add_seg(&b->segs, at, y->x, own, MP__BORDER_NONE)) return -1;
        }
    }
    return 0;
}

typedef struct vkey {
    double x;
    size_t i;
} vkey;

static int cmp_vkey(const void *a, const void *b)
{
    const vkey *p = a, *q = b;
    if (p->x != q->x) return p->x < q->x ? -1 : 1;
    return p->i < q->i ? -1 : p->i > q->i;
}

static size_t root_of(size_t *up, size_t i)
{
    while (up[i] != i) i = up[i] = up[up[i]];
    return i;
}

/* Voronoi vertices closer than tol become one (the lowest index's
 * coordinates): co-circular points give several circumcentres that
 * rounding puts 1e-15 apart, and the ridges between them must vanish
 * rather than be oriented at random. */
static int snap_vertices(double *vxy, size_t nv, double tol)
{
    vkey *k = malloc(sizeof *k * (nv ? nv : 1));
    size_t *up = malloc(sizeof *up * (nv ? nv : 1));
    if (!k || !up) {
        free(k), free(up);
        return -1;
    }
    for (size_t i = 0; i < nv; i++) k[i] = (vkey){vxy[2 * i], i}, up[i] = i;
    mp__sort(k, nv, sizeof *k, cmp_vkey);
    for (size_t a = 0; a < nv; a++)
        for (size_t c = a + 1; c < nv && k[c].x - k[a].x <= tol; c++) {
            size_t i = k[a].i, j = k[c].i;
            if (mp__len(vxy[2 * i] - vxy[2 * j], vxy[2 * i + 1] - vxy[2 * j + 1]) > tol) continue;
            size_t ri = root_of(up, i), rj = root_of(up, j);
            if (ri != rj) up[ri > rj ? ri : rj] = ri < rj ? ri : rj;
        }
    for (size_t i = 0; i < nv; i++) {
        size_t r = root_of(up, i);
        vxy[2 * i] = vxy[2 * r], vxy[2 * i + 1] = vxy[2 * r + 1];
    }
    free(k), free(up);
    return 0;
}

int mp__borders_cut(const mp__layer *l, const mp__bindex *bi, const mp__samples *s, const mp_pt *pts, size_t n,
                   mp__border **out, size_t *nout, mp_error *err)
{
    double *xy = malloc(sizeof *xy * 2 * n), *vxy = NULL;
    size_t *vs = NULL, nv = 0, nr = 0;
    mp_geom_ridge *rd = NULL;
    builder b = {l, bi, s, pts, NULL, NULL, {NULL, 0, 0, sizeof(mp__border)}, {NULL, 0, 0, sizeof(xing)}, NULL, 0, 0, 0, 0};
    char msg[200] = "";
    int rc = MP_ENOMEM;
    if (!xy) goto out;
    for (size_t i = 0; i < n; i++) xy[2 * i] = pts[i].x, xy[2 * i + 1] = pts[i].y;
    int g = mp_geom_voronoi(xy, n, &vxy, &vs, &nv, &rd, &nr, msg, sizeof msg);
    if (g != MP_GEOM_OK) {
        rc = mp__seterr(err, g == MP_GEOM_ENOMEM ? MP_ENOMEM : MP_EGEOM, "Voronoi diagram of %zu points failed: %s", n,
                        msg);
        goto out;
    }
    b.scale = mp__len(l->bbox[2] - l->bbox[0], l->bbox[3] - l->bbox[1]);
    if (snap_vertices(vxy, nv, 1e-12 * b.scale)) goto out;
    b.vxy = vxy, b.vs = vs;
    for (size_t r = 0; r < nr; r++)
        if (cut_ridge(&b, &rd[r], r)) goto out;
    if (cut_rings(&b, rd)) goto out;
    *out = b.segs.p, *nout = b.segs.n;
    b.segs.p = NULL;
    rc = MP_OK;
out:
    if (rc == MP_ENOMEM) mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    free(b.segs.p), free(b.xings.p), free(b.cand), free(xy), free(vxy), free(vs), free(rd);
    return rc;
}
