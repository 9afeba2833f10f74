/*
 * faces.c - the layer cut into faces, and the cells made of them (faces.h).
 *
 * Every Voronoi ridge of the face points (bisector of points i and j, a
 * segment or a ray) is cut where it crosses the boundary; its pieces
 * inside the layer are borders between faces i and j.  The boundary is cut
 * at the same points: between two crossings it belongs to the point the
 * two ridges share.  A face is then the directed pieces around it
 * (interior on the left), and a cell the pieces of its faces that do not
 * border another face of the same cell, linked end to end: the points are
 * computed once and shared, so linking compares coordinates exactly.
 */
#include "faces.h"

#include <float.h>
#include <stdint.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"
#include "geom.h"
#include "validate.h"

/* A directed piece of a face's border: ridge (other = the face across) or
 * boundary (other = NONE). */
typedef struct seg {
    mp_pt a, b;
    size_t face, other;
} seg;

#define NONE ((size_t)-1)

/* A crossing of ridge r with boundary edge e at point x (t along the
 * ridge, u along the edge). */
typedef struct xing {
    size_t r, e;
    double t, u;
    mp_pt x;
} xing;

typedef struct hentry {
    double key;
    size_t face;
    int cell;
} hentry;

struct mp__faces {
    const mp__layer *l;
    const mp__bindex *bi;
    const mp__samples *s;
    size_t n;           /* faces */
    mp_pt *pt;          /* point of each face: samples, then added points */
    mp_pt *mid;         /* area centroid of each face: where distances are measured */
    double *area;       /* mm^2 */
    size_t *adj_off, *adj;
    double *adj_len;    /* length of the shared border, mm */
    seg *seg;           /* sorted by face */
    size_t nseg, *seg_off;
    hentry *heap;       /* scratch for growing: heap, best offers, labels, stack */
    size_t heap_cap;
    double *best;       /* by position in pface: nearest power distance */
    int64_t *lab;       /* by position in pface: nearest site (64 bits like bd, for the vector loop) */
    int *flab;          /* by face: the same */
    double *offer;      /* by face: best offer of the heap */
    size_t *stack, *comp, *keep;
    double *keep_area, *carea;
    size_t npart;       /* parts (polygons of the layer) */
    size_t *pface;      /* faces part by part: those of part p are */
    size_t *pos;        /*   (face i is pface[pos[i]]) */
    size_t *poff;       /*   pface[poff[p] .. poff[p + 1]) */
    double *pmx, *pmy;  /* their centroids, in that order */
    double *pbox;       /* per part: bounding box of its samples and centroids */
    size_t *bucket, *bsite; /* nearest_grid's buckets and sites */
    size_t bucket_cap, bsite_cap;
};

void mp__faces_free(mp__faces *f)
{
    if (!f) return;
    free(f->pt), free(f->mid), free(f->area), free(f->adj_off), free(f->adj), free(f->adj_len);
    free(f->seg), free(f->seg_off);
    free(f->heap), free(f->best), free(f->offer), free(f->lab), free(f->flab);
    free(f->stack), free(f->comp), free(f->keep), free(f->keep_area), free(f->carea);
    free(f->pface), free(f->pos), free(f->poff), free(f->pmx), free(f->pmy), free(f->pbox), free(f->bucket), free(f->bsite);
    free(f);
}

size_t mp__faces_count(const mp__faces *f)
{
    return f->n;
}

size_t mp__faces_in_part(const mp__faces *f, size_t p)
{
    return f->poff[p + 1] - f->poff[p];
}

double mp__faces_area(const mp__faces *f, size_t i)
{
    return f->area[i];
}

/* qsort, but for fewer than two elements (where the array may be NULL,
 * which qsort does not allow). */
static void sort(void *p, size_t n, size_t size, int (*cmp)(const void *, const void *))
{
    if (n > 1) qsort(p, n, size, cmp);
}

/* --- cutting ridges and rings --- */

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
    seg *g = vec_push(v);
    if (!g) return -1;
    *g = (seg){p, q, face, other};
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
    sort(b->cand, b->ncand, sizeof *b->cand, cmp_size);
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
    sort(xs, nx, sizeof *xs, cmp_t);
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
    size_t cand[4] = {a[0], a[1], c[0], c[1]}, common = NONE;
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
    sort(xs, nx, sizeof *xs, cmp_along);
    for (size_t ring = 0; ring < l->nrings; ring++) {
        size_t r0 = l->ring_off[ring], r1 = l->ring_off[ring + 1], from = k;
        while (k < nx && xs[k].e < r1) k++;
        size_t m = k - from;
        if (m == 0) { /* no ridge crosses it: the whole ring is one face's */
            size_t o = b->s->ring_off[ring];
            for (size_t e = r0; e < r1; e++)
                if (add_seg(&b->segs, l->pts[e], l->pts[e + 1 < r1 ? e + 1 : r0], o, NONE)) return -1;
            continue;
        }
        for (size_t c = 0; c < m; c++) { /* from crossing x to the next one, y (cyclic) */
            const xing *x = &xs[from + c], *y = &xs[from + (c + 1) % m];
            int straight = y->e == x->e && (c + 1 < m || y->u > x->u); /* y follows x on the same edge */
            mp_pt mid = straight ? (mp_pt){(x->x.x + y->x.x) / 2, (x->x.y + y->x.y) / 2}
                                 : l->pts[mp__bindex_next(b->bi, x->e)];
            size_t own = owner_between(b, rd, x, y, mid);
            if (straight) {
                if (add_seg(&b->segs, x->x, y->x, own, NONE)) return -1;
                continue;
            }
            mp_pt at = x->x;
            for (size_t e = x->e, steps = 0; steps <= r1 - r0; steps++) { /* vertex by vertex to y's edge */
                size_t v = mp__bindex_next(b->bi, e);
                if (add_seg(&b->segs, at, l->pts[v], own, NONE)) return -1;
                at = l->pts[v];
                e = v;
                if (e == y->e) break;
            }
            if (add_seg(&b->segs, at, y->x, own, NONE)) return -1;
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
    sort(k, nv, sizeof *k, cmp_vkey);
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

/* The directed border pieces of the faces of points pts[0..n) (samples
 * first) into *out. */
static int cut_all(const mp__layer *l, const mp__bindex *bi, const mp__samples *s, const mp_pt *pts, size_t n,
                   vec *out, mp_error *err)
{
    double *xy = malloc(sizeof *xy * 2 * n), *vxy = NULL;
    size_t *vs = NULL, nv = 0, nr = 0;
    mp_geom_ridge *rd = NULL;
    builder b = {l, bi, s, pts, NULL, NULL, {NULL, 0, 0, sizeof(seg)}, {NULL, 0, 0, sizeof(xing)}, NULL, 0, 0, 0, 0};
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
    *out = b.segs;
    b.segs.p = NULL;
    rc = MP_OK;
out:
    if (rc == MP_ENOMEM) mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    free(b.segs.p), free(b.xings.p), free(b.cand), free(xy), free(vxy), free(vs), free(rd);
    return rc;
}

/* --- the face structure from the pieces --- */

static int cmp_seg(const void *a, const void *b)
{
    const seg *x = a, *y = b;
    if (x->face != y->face) return x->face < y->face ? -1 : 1;
    if (x->a.x != y->a.x) return x->a.x < y->a.x ? -1 : 1;
    if (x->a.y != y->a.y) return x->a.y < y->a.y ? -1 : 1;
    if (x->b.x != y->b.x) return x->b.x < y->b.x ? -1 : 1;
    return x->b.y < y->b.y ? -1 : x->b.y > y->b.y;
}

/* Sorts the pieces by face; computes the areas and the neighbours. */
static int index_pieces(mp__faces *f)
{
    seg *g = f->seg;
    size_t n = f->n, ns = f->nseg;
    sort(g, ns, sizeof *g, cmp_seg);
    free(f->seg_off), free(f->area), free(f->mid), free(f->adj_off), free(f->adj), free(f->adj_len);
    f->seg_off = calloc(n + 1, sizeof *f->seg_off);
    f->area = calloc(n ? n : 1, sizeof *f->area);
    f->mid = calloc(n ? n : 1, sizeof *f->mid);
    f->adj_off = calloc(n + 1, sizeof *f->adj_off);
    f->adj = NULL, f->adj_len = NULL;
    if (!f->seg_off || !f->area || !f->mid || !f->adj_off) return -1;
    mp_pt o = {(f->l->bbox[0] + f->l->bbox[2]) / 2, (f->l->bbox[1] + f->l->bbox[3]) / 2};
    for (size_t k = 0; k < ns; k++) {
        double ax = g[k].a.x - o.x, ay = g[k].a.y - o.y, bx = g[k].b.x - o.x, by = g[k].b.y - o.y, w = ax * by - bx * ay;
        size_t i = g[k].face;
        f->seg_off[i + 1]++;
        f->area[i] += w / 2;
        f->mid[i].x += (ax + bx) * w, f->mid[i].y += (ay + by) * w;
        if (g[k].other != NONE && g[k].other != i) f->adj_off[i + 1]++;
    }
    for (size_t i = 0; i < n; i++) /* the centroid; the face's point for a degenerate face */
        f->mid[i] = f->area[i] > 0 ? (mp_pt){o.x + f->mid[i].x / (6 * f->area[i]), o.y + f->mid[i].y / (6 * f->area[i])}
                                   : f->pt[i];
    for (size_t i = 0; i < n; i++) f->seg_off[i + 1] += f->seg_off[i], f->adj_off[i + 1] += f->adj_off[i];
    size_t na = f->adj_off[n], *fill = malloc(sizeof *fill * (n + 1));
    f->adj = malloc(sizeof *f->adj * (na + 1));
    f->adj_len = malloc(sizeof *f->adj_len * (na + 1));
    if (!fill || !f->adj || !f->adj_len) {
        free(fill);
        return -1;
    }
    memcpy(fill, f->adj_off, sizeof *fill * (n + 1));
    for (size_t k = 0; k < ns; k++)
        if (g[k].other != NONE && g[k].other != g[k].face) {
            f->adj[fill[g[k].face]] = g[k].other;
            f->adj_len[fill[g[k].face]++] = mp__len(g[k].b.x - g[k].a.x, g[k].b.y - g[k].a.y);
        }
    free(fill);
    size_t w = 0;
    for (size_t i = 0; i < n; i++) { /* merge repeated neighbours (a ridge in several pieces) */
        size_t a0 = f->adj_off[i], a1 = f->adj_off[i + 1], start = w;
        for (size_t k = a0; k < a1; k++) {
            size_t j = f->adj[k], t = start;
            while (t < w && f->adj[t] != j) t++;
            if (t < w) {
                f->adj_len[t] += f->adj_len[k];
            } else {
                f->adj[w] = j;
                f->adj_len[w++] = f->adj_len[k];
            }
        }
        f->adj_off[i] = start;
    }
    f->adj_off[n] = w;
    return 0;
}

/* --- linking pieces into rings --- */

static int cmp_start(const void *a, const void *b)
{
    const seg *x = *(const seg *const *)a, *y = *(const seg *const *)b;
    if (x->a.x != y->a.x) return x->a.x < y->a.x ? -1 : 1;
    return x->a.y < y->a.y ? -1 : x->a.y > y->a.y;
}

/* Index of the first of sorted[0..n) starting at p, or n. */
static size_t find_start(seg *const *sorted, size_t n, mp_pt p)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t m = (lo + hi) / 2;
        const seg *g = sorted[m];
        if (g->a.x < p.x || (g->a.x == p.x && g->a.y < p.y))
            lo = m + 1;
        else
            hi = m;
    }
    return lo < n && sorted[lo]->a.x == p.x && sorted[lo]->a.y == p.y ? lo : n;
}

/* Links the pieces g[0..n) into closed rings, turning as far left as
 * possible where several leave one point.  After the call g is sorted,
 * ring[k] is the ring of piece g[k] (-1: a dangling piece) and next[k] the
 * piece after it.  Returns the number of rings. */
static long link_rings(seg **g, size_t n, long *ring, size_t *next)
{
    sort(g, n, sizeof *g, cmp_start);
    long nr = 0;
    for (size_t k = 0; k < n; k++) ring[k] = -2, next[k] = n; /* unused */
    for (size_t s0 = 0; s0 < n; s0++) {
        if (ring[s0] != -2) continue;
        size_t cur = s0, len = 0;
        for (;;) {
            ring[cur] = nr;
            len++;
            mp_pt end = g[cur]->b, din = {end.x - g[cur]->a.x, end.y - g[cur]->a.y};
            size_t best = n;
            double bestang = -HUGE_VAL;
            for (size_t k = find_start(g, n, end); k < n && g[k]->a.x == end.x && g[k]->a.y == end.y; k++) {
                if (ring[k] != -2 && k != s0) continue;
                mp_pt d = {g[k]->b.x - end.x, g[k]->b.y - end.y};
                double ang = atan2(din.x * d.y - din.y * d.x, din.x * d.x + din.y * d.y);
                if (k == s0) ang = -10; /* closing (angles are within pi) is the last resort at a pinch */
                if (ang > bestang) bestang = ang, best = k;
            }
            next[cur] = best;
            if (best == n || best == s0) break;
            cur = best;
        }
        if (next[cur] != s0 || len < 2) { /* dangling: not a ring */
            for (size_t k = 0; k < n; k++)
                if (ring[k] == nr) ring[k] = -1;
            continue;
        }
        nr++;
    }
    return nr;
}

/* Signed area of the pieces of one ring (about o, to keep the sums well
 * conditioned far from the origin). */
static double pieces_area(seg *const *g, const long *ring, size_t n, long r, mp_pt o)
{
    double a = 0;
    for (size_t k = 0; k < n; k++)
        if (ring[k] == r) a += (g[k]->a.x - o.x) * (g[k]->b.y - o.y) - (g[k]->b.x - o.x) * (g[k]->a.y - o.y);
    return a / 2;
}

/* The twin of piece g (face g->other's piece the other way round). */
static seg *twin(mp__faces *f, const seg *g)
{
    if (g->other == NONE || g->other == g->face) return NULL;
    for (size_t k = f->seg_off[g->other]; k < f->seg_off[g->other + 1]; k++) {
        seg *t = &f->seg[k];
        if (t->other == g->face && t->a.x == g->b.x && t->a.y == g->b.y && t->b.x == g->a.x && t->b.y == g->a.y) return t;
    }
    return NULL;
}

/* Gives every piece of a face that is cut off from the face's main part
 * (the largest) to the face across its longest ridge.  A face that gives
 * or takes pieces is left alone for the rest of the pass (its pieces are
 * no longer where the index says).  Returns the number of pieces moved,
 * -1 when memory runs out. */
static long repair_pass(mp__faces *f)
{
    size_t most = 0;
    long changed = 0;
    for (size_t i = 0; i < f->n; i++)
        if (f->seg_off[i + 1] - f->seg_off[i] > most) most = f->seg_off[i + 1] - f->seg_off[i];
    seg **g = malloc(sizeof *g * (most + 1));
    long *ring = malloc(sizeof *ring * (most + 1));
    size_t *next = malloc(sizeof *next * (most + 1));
    double *ar = malloc(sizeof *ar * (most + 1));
    char *busy = calloc(f->n ? f->n : 1, 1);
    mp_pt o = {(f->l->bbox[0] + f->l->bbox[2]) / 2, (f->l->bbox[1] + f->l->bbox[3]) / 2};
    if (!g || !ring || !next || !ar || !busy) {
        free(g), free(ring), free(next), free(ar), free(busy);
        return -1;
    }
    for (size_t i = 0; i < f->n; i++) {
        if (busy[i]) continue;
        size_t n = f->seg_off[i + 1] - f->seg_off[i];
        for (size_t k = 0; k < n; k++) g[k] = &f->seg[f->seg_off[i] + k];
        long nr = link_rings(g, n, ring, next), main = -1, outer = 0;
        for (long r = 0; r < nr; r++) {
            ar[r] = pieces_area(g, ring, n, r, o);
            if (ar[r] > 0) outer++;
            if (ar[r] > 0 && (main < 0 || ar[r] > ar[main])) main = r;
        }
        if (outer <= 1) continue;
        for (long r = 0; r < nr; r++) {
            if (ar[r] <= 0 || r == main) continue;
            size_t to = NONE;
            double longest = 0;
            int clear_ = 1;
            for (size_t k = 0; k < n; k++) {
                if (ring[k] != r || g[k]->other == NONE || g[k]->other == i) continue;
                clear_ &= !busy[g[k]->other];
                double len = mp__len(g[k]->b.x - g[k]->a.x, g[k]->b.y - g[k]->a.y);
                if (len > longest) longest = len, to = g[k]->other;
            }
            if (to == NONE || !clear_) continue; /* nothing beside it, or next pass */
            for (size_t k = 0; k < n; k++) {
                if (ring[k] != r) continue;
                seg *t = twin(f, g[k]);
                if (t) t->other = to;
                if (g[k]->other != NONE) busy[g[k]->other] = 1;
                g[k]->face = to;
                changed++;
            }
            busy[i] = busy[to] = 1;
        }
    }
    free(g), free(ring), free(next), free(ar), free(busy);
    return changed;
}

/* Repair passes until every face is in one piece (or a few passes). */
static int repair(mp__faces *f)
{
    for (int pass = 0; pass < 8; pass++) {
        long moved = repair_pass(f);
        if (moved < 0 || (moved > 0 && index_pieces(f))) return -1;
        if (moved == 0) break;
    }
    return 0;
}

/* --- building --- */

/* A fixed offset in [-0.3, 0.3) for grid point (row, col), coordinate c
 * (a lattice would line up with straight borders, whose faces would then
 * change hands a whole row at once).  Keyed on the point's place in the
 * grid, not its coordinates: the same shape moved or scaled gets the same
 * faces. */
static double jitter(long row, long col, int c, unsigned salt)
{
    uint64_t z = (uint64_t)row * 0x9E3779B97F4A7C15u ^ (uint64_t)col * 0xBF58476D1CE4E5B9u ^ (uint64_t)c ^
                 (uint64_t)salt * 0xD6E8FEB86659FD93u;
    z ^= z >> 31, z *= 0x94D049BB133111EBu, z ^= z >> 29;
    return ((double)(z >> 11) / 9007199254740992.0 - 0.5) * 0.6;
}

/* Points of a jittered triangular grid of step h inside the layer, at least h / 2
 * from its boundary, appended to *pts: with the boundary samples they cut
 * the layer into faces of about h^2 (mm^2) each.  Returns how many were
 * added, -1 when memory runs out. */
static long grid_points(const mp__faces *f, double h, unsigned salt, mp_pt **pts, size_t *npts)
{
    const double *bb = f->l->bbox;
    size_t cap = *npts, n = *npts;
    long added = 0;
    double dy = h * sqrt(3) / 2;
    for (long row = 0;; row++) {
        double y = bb[1] + dy * ((double)row + 0.5);
        if (y >= bb[3]) break;
        for (long col = 0;; col++) {
            double x = bb[0] + h * ((double)col + ((row & 1) ? 0.5 : 0.25));
            if (x >= bb[2]) break;
            mp_pt p = {x + jitter(row, col, 0, salt) * h, y + jitter(row, col, 1, salt) * h};
            if (!mp__bindex_inside(f->bi, p) || mp__bindex_dist(f->bi, p) < h / 2) continue;
            if (n == cap) {
                cap = 2 * cap + 16;
                mp_pt *q = realloc(*pts, sizeof *q * cap);
                if (!q) return -1;
                *pts = q;
            }
            (*pts)[n++] = p;
            added++;
        }
    }
    *npts = n;
    return added;
}

/* The scratch arrays of mp__faces_grow. */
static int scratch(mp__faces *f)
{
    size_t n = f->n ? f->n : 1;
    f->heap_cap = 4 * (f->adj_off[f->n] + f->n) + 16;
    f->heap = malloc(sizeof *f->heap * f->heap_cap);
    f->best = malloc(sizeof *f->best * n), f->offer = malloc(sizeof *f->offer * n);
    f->lab = malloc(sizeof *f->lab * n), f->flab = malloc(sizeof *f->flab * n);
    f->stack = malloc(sizeof *f->stack * n), f->comp = malloc(sizeof *f->comp * n);
    f->keep = malloc(sizeof *f->keep * n), f->keep_area = malloc(sizeof *f->keep_area * n);
    f->carea = malloc(sizeof *f->carea * n);
    return !f->carea || !f->heap || !f->best || !f->offer || !f->lab || !f->flab || !f->stack || !f->comp || !f->keep ||
           !f->keep_area || f->n >= INT32_MAX;
}

/* The part of every face (spread from the boundary samples' faces over
 * the adjacency: faces never border across parts), and the faces listed
 * part by part. */
static int by_part(mp__faces *f)
{
    const mp__layer *l = f->l;
    size_t n = f->n, np = l->npolys, *part = malloc(sizeof *part * (n ? n : 1)), top = 0;
    f->npart = np;
    f->poff = calloc(np + 3, sizeof *f->poff); /* parts 0 .. np - 1 and np: none */
    f->pface = malloc(sizeof *f->pface * (n ? n : 1));
    f->pmx = malloc(sizeof *f->pmx * (n ? n : 1)), f->pmy = malloc(sizeof *f->pmy * (n ? n : 1));
    if (!part || !f->poff || !f->pface || !f->pmx || !f->pmy) {
        free(part);
        return -1;
    }
    for (size_t i = 0; i < n; i++) part[i] = i < f->s->n ? l->ring_poly[f->s->ring[i]] : np;
    for (size_t i = 0; i < f->s->n && i < n; i++) f->stack[top++] = i;
    while (top > 0) {
        size_t i = f->stack[--top];
        for (size_t a = f->adj_off[i]; a < f->adj_off[i + 1]; a++)
            if (part[f->adj[a]] == np) part[f->adj[a]] = part[i], f->stack[top++] = f->adj[a];
    }
    for (size_t i = 0; i < n; i++) f->poff[part[i] + 2]++; /* a face no sample reaches is in no part */
    for (size_t p = 0; p <= np; p++) f->poff[p + 2] += f->poff[p + 1];
    f->pos = malloc(sizeof *f->pos * (n ? n : 1));
    if (!f->pos) {
        free(part);
        return -1;
    }
    for (size_t i = 0; i < n; i++) f->pos[i] = f->poff[part[i] + 1], f->pface[f->poff[part[i] + 1]++] = i;
    for (size_t q = 0; q < n; q++) f->pmx[q] = f->mid[f->pface[q]].x, f->pmy[q] = f->mid[f->pface[q]].y;
    f->pbox = malloc(sizeof *f->pbox * 4 * (np + 1));
    if (!f->pbox) {
        free(part);
        return -1;
    }
    for (size_t p = 0; p <= np; p++)
        f->pbox[4 * p] = f->pbox[4 * p + 1] = HUGE_VAL, f->pbox[4 * p + 2] = f->pbox[4 * p + 3] = -HUGE_VAL;
    for (size_t i = 0; i < n; i++) {
        double *b = f->pbox + 4 * part[i];
        mp_pt m = f->mid[i], q = i < f->s->n ? f->s->pts[i] : m;
        b[0] = fmin(b[0], fmin(m.x, q.x)), b[1] = fmin(b[1], fmin(m.y, q.y));
        b[2] = fmax(b[2], fmax(m.x, q.x)), b[3] = fmax(b[3], fmax(m.y, q.y));
    }
    free(part);
    return 0;
}

/* Builds the faces of points pts[0..n) (taken over) into f. */
static int build_pass(mp__faces *f, mp_pt *pts, size_t n, mp_error *err)
{
    vec segs = {NULL, 0, 0, sizeof(seg)};
    free(f->pt);
    f->pt = pts;
    f->n = n;
    int rc = cut_all(f->l, f->bi, f->s, pts, n, &segs, err);
    if (rc != MP_OK) return rc;
    free(f->seg);
    f->seg = segs.p;
    f->nseg = segs.n;
    if (index_pieces(f)) return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    return MP_OK;
}

/* One try at the faces, the grid jittered by salt: MP_OK, MP_ENOMEM, or
 * MP_EGEOM when a face came out with no area (a construction that went
 * wrong on a degenerate configuration: *bad names the face). */
static int build_try(mp__faces *f, double grid_area, unsigned salt, size_t *bad, mp_error *err)
{
    const mp__samples *s = f->s;
    mp_pt *pts = malloc(sizeof *pts * (s->n ? s->n : 1));
    if (!pts) return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    memcpy(pts, s->pts, sizeof *pts * s->n);
    size_t n = s->n;
    if (grid_area > 0 && grid_points(f, sqrt(grid_area), salt, &pts, &n) < 0) {
        free(pts);
        return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    }
    int rc = build_pass(f, pts, n, err);
    if (rc != MP_OK) return rc;
    if (repair(f)) return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    for (size_t i = 0; i < f->n; i++)
        if (!(f->area[i] > 0)) {
            *bad = i;
            return MP_EGEOM;
        }
    return MP_OK;
}

int mp__faces_build(const mp__layer *l, const mp__bindex *bi, const mp__samples *s, double grid_area,
                    mp__faces **out, mp_error *err)
{
    *out = NULL;
    mp__faces *f = calloc(1, sizeof *f);
    if (!f) return mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    f->l = l, f->bi = bi, f->s = s;
    int rc = MP_EGEOM;
    size_t bad = 0;
    for (unsigned salt = 0; salt < MP_FACES_TRIES && rc == MP_EGEOM; salt++) rc = build_try(f, grid_area, salt, &bad, err);
    if (rc == MP_EGEOM)
        rc = mp__seterr(err, MP_EGEOM,
                        "the faces of the placement could not be built: face %zu at (%.6g, %.6g) has area %.3g "
                        "mm^2 after %d tries with other grids (a construction fault: please send the layer)",
                        bad, f->pt[bad].x, f->pt[bad].y, f->area[bad], MP_FACES_TRIES);
    if (rc == MP_OK && (scratch(f) || by_part(f))) rc = mp__seterr(err, MP_ENOMEM, "out of memory building the faces");
    if (rc != MP_OK) {
        mp__faces_free(f);
        return rc;
    }
    *out = f;
    return MP_OK;
}

/* --- growing cells --- */

static int below(const hentry *a, const hentry *b)
{
    if (a->key != b->key) return a->key < b->key;
    if (a->cell != b->cell) return a->cell < b->cell;
    return a->face < b->face;
}

static void hpush(hentry *h, size_t *n, hentry e)
{
    size_t i = (*n)++;
    while (i > 0 && below(&e, &h[(i - 1) / 2])) {
        h[i] = h[(i - 1) / 2];
        i = (i - 1) / 2;
    }
    h[i] = e;
}

static hentry hpop(hentry *h, size_t *n)
{
    hentry top = h[0], last = h[--*n];
    size_t i = 0;
    for (;;) {
        size_t l = 2 * i + 1, r = l + 1, m = i;
        const hentry *cur = &last;
        if (l < *n && below(&h[l], cur)) m = l, cur = &h[l];
        if (r < *n && below(&h[r], cur)) m = r;
        if (m == i) break;
        h[i] = h[m];
        i = m;
    }
    h[i] = last;
    return top;
}

/* Offers face j to cell k at its power distance, if that is the best
 * offer yet. */
static void push_power(mp__faces *f, size_t *nh, const size_t *site, const double *w, size_t j, int k,
                       const int *owner)
{
    if (owner[j] >= 0 || *nh >= f->heap_cap) return;
    mp_pt p = f->pt[site[k]];
    double dx = f->mid[j].x - p.x, dy = f->mid[j].y - p.y, key = dx * dx + dy * dy - (w ? w[k] : 0);
    if (key >= f->offer[j]) return;
    f->offer[j] = key;
    hpush(f->heap, nh, (hentry){key, j, k});
}

/* Site k at p with weight wk takes the points (x[q], y[q]) nearer to it
 * in power distance than bd[q]: branch-free, two points at a time with
 * the GCC/Clang vector extension where there is one. */
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
/* The loop below, built twice (AVX2 and plain SSE2) and chosen at load
 * time by the CPU (GCC's function multiversioning). */
#define MP_FACES_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define MP_FACES_CLONES
#endif

MP_FACES_CLONES
static void nearer(const double *restrict x, const double *restrict y, size_t n, mp_pt p, double wk, int64_t k,
                   double *restrict bd, int64_t *restrict lab)
{
    size_t q = 0;
#if defined(__GNUC__)
    typedef double v4d __attribute__((vector_size(32)));
    typedef int64_t v4i __attribute__((vector_size(32)));
    v4d px = {p.x, p.x, p.x, p.x}, py = {p.y, p.y, p.y, p.y}, w = {wk, wk, wk, wk};
    v4i kk = {k, k, k, k};
    for (; q + 4 <= n; q += 4) {
        v4d vx, vy, b;
        v4i l;
        memcpy(&vx, x + q, sizeof vx), memcpy(&vy, y + q, sizeof vy);
        memcpy(&b, bd + q, sizeof b), memcpy(&l, lab + q, sizeof l);
        v4d dx = vx - px, dy = vy - py, d = dx * dx + dy * dy - w;
        v4i closer = d < b;
        l = (l & ~closer) | (kk & closer);
        b = (v4d)(((v4i)d & closer) | ((v4i)b & ~closer));
        memcpy(bd + q, &b, sizeof b), memcpy(lab + q, &l, sizeof l);
    }
#endif
    for (; q < n; q++) {
        double dx = x[q] - p.x, dy = y[q] - p.y, d = dx * dx + dy * dy - wk;
        int64_t closer = -(int64_t)(d < bd[q]);
        lab[q] = (lab[q] & ~closer) | (k & closer);
        bd[q] = d < bd[q] ? d : bd[q];
    }
}

/* The bucket of coordinate v in a grid from lo with step c, g buckets. */
static size_t bucket_of(double v, double lo, double c, size_t g)
{
    double u = (v - lo) / c;
    return u <= 0 ? 0 : u >= (double)(g - 1) ? g - 1 : (size_t)u;
}

/* The same labels as nearer() over all sites, for many sites: the sites
 * in buckets of a grid over the part (about one per bucket), each face
 * looking at rings of buckets around its own until no site farther out
 * can be nearer; ties go to the lower site index, as in the scan.
 * Returns -1 (and does nothing) when memory runs out. */
static int nearest_grid(mp__faces *f, size_t part, const size_t *site, const double *w, size_t n)
{
    const double *bb = f->pbox + 4 * part;
    double c = sqrt((bb[2] - bb[0]) * (bb[3] - bb[1]) / (double)n);
    c = fmax(c, fmax(bb[2] - bb[0], bb[3] - bb[1]) / 1024); /* at most 1024 x 1024 buckets */
    if (!(c > 0)) return -1;
    size_t gx = (size_t)((bb[2] - bb[0]) / c) + 1, gy = (size_t)((bb[3] - bb[1]) / c) + 1, nb = gx * gy;
    if (nb + 1 > f->bucket_cap || n > f->bsite_cap) {
        size_t *a = realloc(f->bucket, sizeof *a * (nb + 1));
        if (a) f->bucket = a, f->bucket_cap = nb + 1;
        size_t *b = a ? realloc(f->bsite, sizeof *b * n) : NULL;
        if (b) f->bsite = b, f->bsite_cap = n;
        if (!a || !b) return -1;
    }
    size_t *start = f->bucket, *in = f->bsite, *cell = f->stack; /* stack: the sites' buckets, for now */
    double wmax = 0;
    memset(start, 0, sizeof *start * (nb + 1));
    for (size_t k = 0; k < n; k++) { /* counting sort of the sites by bucket */
        mp_pt p = f->pt[site[k]];
        size_t cx = bucket_of(p.x, bb[0], c, gx), cy = bucket_of(p.y, bb[1], c, gy);
        cell[k] = cy * gx + cx;
        start[cell[k] + 1]++;
        if (w && w[k] > wmax) wmax = w[k];
    }
    for (size_t b = 0; b < nb; b++) start[b + 1] += start[b];
    for (size_t k = 0; k < n; k++) in[start[cell[k]]++] = k; /* start[b] is now bucket b's end */
    for (size_t b = nb; b > 0; b--) start[b] = start[b - 1];
    start[0] = 0;
    for (size_t q = f->poff[part]; q < f->poff[part + 1]; q++) {
        double x = f->pmx[q], y = f->pmy[q], best = HUGE_VAL;
        size_t cx = bucket_of(x, bb[0], c, gx), cy = bucket_of(y, bb[1], c, gy), most = gx > gy ? gx : gy;
        int64_t lab = 0;
        for (size_t r = 0; r <= most; r++) { /* ring r: buckets at Chebyshev distance r */
            if (r > 0) { /* no site beyond: the nearest point outside rings 0 .. r - 1 is too far */
                double ux = x - bb[0], uy = y - bb[1], lo = (double)r - 1, hi = (double)r;
                double near = fmin(fmin(ux - ((double)cx - lo) * c, ((double)cx + hi) * c - ux),
                                   fmin(uy - ((double)cy - lo) * c, ((double)cy + hi) * c - uy));
                if (near > 0 && near * near - wmax > best) break;
            }
            size_t y0 = cy >= r ? cy - r : 0, y1 = cy + r < gy ? cy + r : gy - 1;
            size_t x0 = cx >= r ? cx - r : 0, x1 = cx + r < gx ? cx + r : gx - 1;
            for (size_t by = y0; by <= y1; by++) {
                int row = by + r == cy || by == cy + r; /* the ring's top or bottom: all of it */
                for (size_t bx = x0; bx <= x1; bx++) {
                    if (!row && bx + r != cx && bx != cx + r) continue; /* inside the ring: seen */
                    for (size_t e = start[by * gx + bx]; e < start[by * gx + bx + 1]; e++) {
                        size_t k = in[e];
                        mp_pt p = f->pt[site[k]];
                        double d = (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y) - (w ? w[k] : 0);
                        if (d < best || (d == best && (int64_t)k < lab)) best = d, lab = (int64_t)k;
                    }
                }
            }
        }
        f->best[q] = best, f->lab[q] = lab;
    }
    return 0;
}

/* Cells from the n sites of one part: every face of the part first goes
 * to the site nearest its centroid in power distance |mid - p_k|^2 - w_k
 * (a loop over the part's faces in order, which the compiler vectorises);
 * each cell keeps the largest connected piece of its faces; the faces
 * left (pieces cut off by the layer's shape) are taken, in order of power
 * distance, by a cell beside them (a heap). */
void mp__faces_grow(mp__faces *f, size_t part, const size_t *site, const double *w, size_t n, int *owner,
                    double *areas)
{
    size_t q0 = f->poff[part], q1 = f->poff[part + 1], nh = 0, *stack = f->stack, top = 0, left = q1 - q0, nc = 0;
    const size_t *pf = f->pface;
    const double *mx = f->pmx, *my = f->pmy;
    double *bd = f->best, *keep_area = f->keep_area;
    int64_t *lab = f->lab;
    size_t *comp = f->comp, *keep = f->keep;
    for (size_t i = 0; i < f->n; i++) owner[i] = -1;
    for (size_t k = 0; k < n; k++) areas[k] = 0, keep[k] = (size_t)-1, keep_area[k] = -1;
    if (n <= MP_FACES_SCAN || nearest_grid(f, part, site, w, n)) { /* every site against every face */
        for (size_t q = q0; q < q1; q++) bd[q] = HUGE_VAL;
        for (size_t k = 0; k < n; k++)
            nearer(mx + q0, my + q0, q1 - q0, f->pt[site[k]], w ? w[k] : 0, (int64_t)k, bd + q0, lab + q0);
    }
    for (size_t k = 0; k < n; k++) lab[f->pos[site[k]]] = (int64_t)k; /* a site's face is its own: no cell is empty */
    for (size_t q = q0; q < q1; q++) comp[pf[q]] = (size_t)-1, f->flab[pf[q]] = (int)lab[q];
    const int *fl = f->flab;
    const size_t *adj_off = f->adj_off, *adj = f->adj;
    for (size_t q = q0; q < q1; q++) { /* the connected pieces of each label */
        size_t i0 = pf[q];
        if (comp[i0] != (size_t)-1) continue;
        int k = fl[i0];
        double a = 0;
        comp[i0] = nc, stack[top++] = i0;
        while (top > 0) {
            size_t i = stack[--top], e1 = adj_off[i + 1];
            a += f->area[i];
            for (size_t e = adj_off[i]; e < e1; e++) {
                size_t j = adj[e];
                if (fl[j] == k && comp[j] == (size_t)-1) comp[j] = nc, stack[top++] = j;
            }
        }
        if (a > keep_area[k]) keep_area[k] = a, keep[k] = nc;
        f->carea[nc++] = a;
    }
    for (size_t k = 0; k < n; k++) { /* the piece at the site, unless it is much the smaller */
        size_t c = comp[site[k]];
        if (fl[site[k]] == (int)k && f->carea[c] >= MP_FACES_SITE_PIECE * keep_area[k]) keep[k] = c;
    }
    for (size_t q = q0; q < q1; q++) {
        size_t i = pf[q];
        if (comp[i] == keep[fl[i]]) owner[i] = fl[i], areas[fl[i]] += f->area[i], left--;
    }
    if (left == 0) return;
    for (size_t q = q0; q < q1; q++) f->offer[pf[q]] = HUGE_VAL; /* the cut-off pieces */
    for (size_t q = q0; q < q1; q++) {
        size_t i = pf[q];
        if (owner[i] >= 0)
            for (size_t a = f->adj_off[i]; a < f->adj_off[i + 1]; a++)
                push_power(f, &nh, site, w, f->adj[a], owner[i], owner);
    }
    while (nh > 0) {
        hentry e = hpop(f->heap, &nh);
        if (owner[e.face] >= 0) continue;
        owner[e.face] = e.cell;
        areas[e.cell] += f->area[e.face];
        for (size_t a = f->adj_off[e.face]; a < f->adj_off[e.face + 1]; a++)
            push_power(f, &nh, site, w, f->adj[a], e.cell, owner);
    }
}

void mp__faces_borders(const mp__faces *f, const int *owner, size_t n, double *len)
{
    memset(len, 0, sizeof *len * n * n);
    for (size_t i = 0; i < f->n; i++)
        for (size_t a = f->adj_off[i]; a < f->adj_off[i + 1]; a++) {
            int k = owner[i], m = owner[f->adj[a]];
            if (k >= 0 && m >= 0 && k != m) len[(size_t)k * n + (size_t)m] += f->adj_len[a];
        }
}
