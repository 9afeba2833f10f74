/*
 * cells.c - cell areas for the GA and exact final cells (cells.h).
 *
 * Fast areas.  With every site's own position as origin, the area of cell i
 * is the sum of 1/2 (p - s_i) x (q - s_i) over the boundary pieces [p, q]
 * whose nearest site is i, plus d_ij L_ij / 4 for each Voronoi edge (i, j),
 * where d_ij = |s_i - s_j| and L_ij is the length of the edge inside the
 * layer.  The nearest site along a boundary edge is the upper envelope of
 * the linear functions D_k(p) = p.s_k - |s_k|^2/2, walked from vertex to
 * vertex; every change of nearest site is a point where a Voronoi edge
 * crosses the boundary, entering the layer if it passes from the edge's
 * left site to its right site.  Coordinates are shifted to the centre of
 * the layer's box.
 */
#include "cells.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"
#include "geom.h"

/* Above this many sites, cells are clipped by Delaunay neighbours only. */
#define MP_CELLS_DELAUNAY_MIN 24

typedef struct vedge {
    mp_pt a, b;     /* the edge, site `left` on its left */
    size_t left, right;
    size_t first, count; /* its crossings in the cross[] array */
} vedge;

typedef struct crossing {
    size_t from, to; /* nearest site before and after, along the boundary */
    mp_pt x;
    double t;        /* position along its Voronoi edge, 0..1 */
} crossing;

struct mp__cellarea {
    const mp__layer *l;
    const mp__bindex *bi;
    size_t n, nmax;    /* boundary vertices, max sites */
    mp_pt c;           /* shift */
    mp_pt *p;          /* shifted boundary vertices */
    double *D;         /* n x nmax */
    size_t *near;      /* nearest site of each vertex */
    mp_pt *s;          /* shifted sites */
    double *sx, *sy, *sh; /* the same as arrays, and |s|^2 / 2 */
    mp_pt *poly[2];    /* cell clipping buffers */
    long *lab[2];
    size_t *order;     /* sites by x */
    size_t *rank;      /* position of each site in order */
    size_t *dpairs;    /* Delaunay edges of the sites (large n only) */
    size_t *nb_off, *nb; /* Voronoi neighbours of each site, from dpairs */
    int *pair;         /* nmax x nmax -> edge, -1 */
    vedge *e;
    size_t ne, ecap;
    crossing *x, *xs;  /* crossings and the same sorted by edge */
    size_t nx, xcap;
    size_t *cnt;
    mp_pt *ring_buf[2]; /* Sutherland-Hodgman buffers */
    size_t ring_cap;
};

void mp__cellarea_free(mp__cellarea *c)
{
    if (!c) return;
    free(c->p);
    free(c->D);
    free(c->near);
    free(c->s);
    free(c->sx);
    free(c->sy);
    free(c->sh);
    for (int k = 0; k < 2; k++) free(c->poly[k]), free(c->lab[k]), free(c->ring_buf[k]);
    free(c->order);
    free(c->rank);
    free(c->dpairs);
    free(c->nb_off);
    free(c->nb);
    free(c->pair);
    free(c->e);
    free(c->x);
    free(c->xs);
    free(c->cnt);
    free(c);
}

int mp__cellarea_create(const mp__layer *l, const mp__bindex *bi, size_t nmax, mp__cellarea **out)
{
    mp__cellarea *c = calloc(1, sizeof *c);
    *out = NULL;
    if (!c) return MP_ENOMEM;
    c->l = l;
    c->bi = bi;
    c->n = l->npts;
    c->nmax = nmax;
    c->c = (mp_pt){(l->bbox[0] + l->bbox[2]) / 2, (l->bbox[1] + l->bbox[3]) / 2};
    c->p = malloc(sizeof *c->p * c->n);
    c->D = malloc(sizeof *c->D * c->n * nmax);
    c->near = malloc(sizeof *c->near * c->n);
    c->s = malloc(sizeof *c->s * nmax);
    c->sx = malloc(sizeof *c->sx * nmax);
    c->sy = malloc(sizeof *c->sy * nmax);
    c->sh = malloc(sizeof *c->sh * nmax);
    for (int k = 0; k < 2; k++) {
        c->poly[k] = malloc(sizeof(mp_pt) * (nmax + 8));
        c->lab[k] = malloc(sizeof(long) * (nmax + 8));
    }
    c->order = malloc(sizeof *c->order * nmax);
    c->rank = malloc(sizeof *c->rank * nmax);
    c->dpairs = malloc(sizeof *c->dpairs * 2 * (3 * nmax + 8));
    c->nb_off = malloc(sizeof *c->nb_off * (nmax + 2));
    c->nb = malloc(sizeof *c->nb * 2 * (3 * nmax + 8));
    c->pair = malloc(sizeof *c->pair * nmax * nmax);
    c->ecap = nmax * (nmax + 8);
    c->e = malloc(sizeof *c->e * c->ecap);
    c->xcap = 4 * nmax + 16;
    c->x = malloc(sizeof *c->x * c->xcap);
    c->xs = malloc(sizeof *c->xs * c->xcap);
    c->cnt = malloc(sizeof *c->cnt * (c->ecap + 1));
    size_t maxring = 0;
    for (size_t k = 0; k < l->nrings; k++)
        if (l->ring_off[k + 1] - l->ring_off[k] > maxring) maxring = l->ring_off[k + 1] - l->ring_off[k];
    c->ring_cap = 2 * maxring + 2 * nmax + 8;
    c->ring_buf[0] = malloc(sizeof(mp_pt) * c->ring_cap);
    c->ring_buf[1] = malloc(sizeof(mp_pt) * c->ring_cap);
    if (!c->p || !c->D || !c->near || !c->s || !c->sx || !c->sy || !c->sh || !c->poly[0] || !c->poly[1] || !c->lab[0] || !c->lab[1] ||
        !c->order || !c->rank || !c->dpairs || !c->nb_off || !c->nb || !c->pair || !c->e || !c->x || !c->xs || !c->cnt || !c->ring_buf[0] ||
        !c->ring_buf[1]) {
        mp__cellarea_free(c);
        return MP_ENOMEM;
    }
    for (size_t i = 0; i < c->n; i++) c->p[i] = (mp_pt){l->pts[i].x - c->c.x, l->pts[i].y - c->c.y};
    for (size_t i = 0; i < nmax * nmax; i++) c->pair[i] = -1;
    *out = c;
    return MP_OK;
}

static double cross3(mp_pt o, mp_pt a, mp_pt b)
{
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

/* Records a change of nearest site at x; grows the array when needed. */
static int add_crossing(mp__cellarea *c, size_t from, size_t to, mp_pt x)
{
    if (c->nx == c->xcap) {
        size_t cap = 2 * c->xcap;
        crossing *a = realloc(c->x, sizeof *a * cap);
        if (!a) return -1;
        c->x = a;
        crossing *b = realloc(c->xs, sizeof *b * cap);
        if (!b) return -1;
        c->xs = b;
        c->xcap = cap;
    }
    c->x[c->nx++] = (crossing){from, to, x, 0};
    return 0;
}

/* Walks boundary edge a->b from site *cur, adding the boundary pieces to
 * the areas and recording each change of nearest site. */
static int walk_edge(mp__cellarea *c, size_t a, size_t b, size_t ns, size_t *cur, double *areas)
{
    const double *Da = c->D + a * c->nmax, *Db = c->D + b * c->nmax;
    mp_pt pa = c->p[a], pb = c->p[b], from = pa;
    double t = 0;
    for (;;) {
        size_t k = *cur, best = (size_t)-1;
        double sk = Db[k] - Da[k], bt = 2, bs = 0;
        for (size_t m = 0; m < ns; m++) {
            double sm = Db[m] - Da[m];
            if (m == k || sm <= sk) continue;
            double tm = (Da[k] - Da[m]) / (sm - sk);
            if (tm < t) tm = t;
            if (tm < bt || (tm == bt && sm > bs)) bt = tm, bs = sm, best = m;
        }
        mp_pt to = bt > 1 ? pb : (mp_pt){pa.x + bt * (pb.x - pa.x), pa.y + bt * (pb.y - pa.y)};
        areas[k] += 0.5 * cross3(c->s[k], from, to);
        if (bt > 1) return 0;
        if (add_crossing(c, k, best, to)) return -1;
        *cur = best;
        from = to;
        t = bt;
    }
}

/* Part one: nearest sites of the vertices and the boundary pieces. */
static int boundary_pieces(mp__cellarea *c, size_t ns, double *areas)
{
    double *restrict sx = c->sx, *restrict sy = c->sy, *restrict sh = c->sh;
    for (size_t k = 0; k < ns; k++)
        sx[k] = c->s[k].x, sy[k] = c->s[k].y, sh[k] = 0.5 * (c->s[k].x * c->s[k].x + c->s[k].y * c->s[k].y);
    size_t *restrict near = c->near;
    for (size_t i = 0; i < c->n; i++) {
        double *restrict Di = c->D + i * c->nmax, px = c->p[i].x, py = c->p[i].y;
        for (size_t k = 0; k < ns; k++) Di[k] = px * sx[k] + py * sy[k] - sh[k]; /* vectorises */
        size_t arg = 0;
        for (size_t k = 1; k < ns; k++)
            if (Di[k] > Di[arg]) arg = k;
        near[i] = arg;
    }
    const mp__layer *l = c->l;
    for (size_t r = 0; r < l->nrings; r++) {
        size_t a0 = l->ring_off[r], a1 = l->ring_off[r + 1], cur = c->near[a0], first = cur;
        for (size_t a = a0; a < a1; a++) {
            size_t b = a + 1 < a1 ? a + 1 : a0;
            const double *Da = c->D + a * c->nmax;
            if (Da[cur] == Da[c->near[a]] && c->near[b] == cur) {
                areas[cur] += 0.5 * cross3(c->s[cur], c->p[a], c->p[b]);
                continue;
            }
            if (walk_edge(c, a, b, ns, &cur, areas)) return -1;
        }
        if (cur != first && add_crossing(c, cur, first, c->p[a0])) return -1;
    }
    return 0;
}

/* Clips the labelled convex polygon in buffer `from` by the half-plane of
 * points nearer to site i than to site j; returns the new vertex count. */
static size_t clip_cell(mp__cellarea *c, int from, size_t m, size_t i, size_t j)
{
    mp_pt *P = c->poly[from], *Q = c->poly[!from];
    long *L = c->lab[from], *M = c->lab[!from];
    mp_pt w = {c->s[i].x - c->s[j].x, c->s[i].y - c->s[j].y};
    double h = 0.5 * (c->s[i].x * c->s[i].x + c->s[i].y * c->s[i].y - c->s[j].x * c->s[j].x -
                      c->s[j].y * c->s[j].y);
    size_t o = 0;
    for (size_t k = 0; k < m; k++) {
        mp_pt p = P[k], q = P[(k + 1) % m];
        double fp = p.x * w.x + p.y * w.y - h, fq = q.x * w.x + q.y * w.y - h;
        if (fp >= 0) Q[o] = p, M[o++] = L[k];
        if ((fp >= 0) != (fq >= 0)) {
            double t = fp / (fp - fq);
            Q[o] = (mp_pt){p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)};
            M[o++] = fp >= 0 ? (long)j : L[k];
        }
    }
    return o;
}

/* Orders the sites by x into c->order (insertion sort: the GA changes few
 * sites between calls, but any order would be correct). */
static void sort_by_x(mp__cellarea *c, size_t ns)
{
    for (size_t k = 0; k < ns; k++) {
        size_t j = k;
        while (j > 0 && c->s[c->order[j - 1]].x > c->s[k].x) c->order[j] = c->order[j - 1], j--;
        c->order[j] = k;
    }
    for (size_t k = 0; k < ns; k++) c->rank[c->order[k]] = k;
}

/* Squared distance from site i to the farthest vertex of its cell. */
static double cell_reach2(const mp__cellarea *c, int buf, size_t m, size_t i)
{
    double r2 = 0;
    for (size_t v = 0; v < m; v++) {
        double dx = c->poly[buf][v].x - c->s[i].x, dy = c->poly[buf][v].y - c->s[i].y;
        if (dx * dx + dy * dy > r2) r2 = dx * dx + dy * dy;
    }
    return r2;
}

/* Clip candidates of cell i: its Delaunay neighbours (c->nb), built once
 * per call from CGAL's triangulation of the sites.  Returns 0, or -1 when
 * the triangulation failed (the caller then scans in x order). */
static int delaunay_neighbours(mp__cellarea *c, size_t ns)
{
    double *xy = (double *)c->poly[1]; /* scratch: nmax + 8 points */
    size_t ne = 0;
    char msg[64];
    for (size_t k = 0; k < ns; k++) xy[2 * k] = c->s[k].x, xy[2 * k + 1] = c->s[k].y;
    if (mp_geom_delaunay_edges(xy, ns, c->dpairs, 3 * c->nmax + 8, &ne, msg, sizeof msg) != MP_GEOM_OK) return -1;
    memset(c->nb_off, 0, sizeof *c->nb_off * (ns + 1));
    for (size_t e = 0; e < ne; e++) c->nb_off[c->dpairs[2 * e] + 1]++, c->nb_off[c->dpairs[2 * e + 1] + 1]++;
    for (size_t k = 0; k < ns; k++) c->nb_off[k + 1] += c->nb_off[k];
    size_t *fill = c->rank; /* scratch */
    for (size_t k = 0; k < ns; k++) fill[k] = c->nb_off[k];
    for (size_t e = 0; e < ne; e++) {
        size_t a = c->dpairs[2 * e], b = c->dpairs[2 * e + 1];
        c->nb[fill[a]++] = b;
        c->nb[fill[b]++] = a;
    }
    return 0;
}

/* Records the labelled edges of cell i (its final polygon in buffer buf). */
static void store_edges(mp__cellarea *c, size_t i, int buf, size_t m)
{
    for (size_t v = 0; v < m; v++) {
        long j = c->lab[buf][v];
        if (j < 0) continue;
        int *slot = &c->pair[(i < (size_t)j ? i : (size_t)j) * c->nmax + (i < (size_t)j ? (size_t)j : i)];
        if (*slot >= 0) continue;
        *slot = (int)c->ne;
        c->e[c->ne++] = (vedge){c->poly[buf][v], c->poly[buf][(v + 1) % m], i, (size_t)j, 0, 0};
    }
}

/* Starts cell i as the layer's box, enlarged: the parts of the Voronoi
 * diagram outside it never meet the layer. */
static size_t start_cell(mp__cellarea *c)
{
    const double *bb = c->l->bbox;
    double m = 0.01 * (bb[2] - bb[0] + bb[3] - bb[1]) + 1e-9;
    double x0 = bb[0] - c->c.x - m, x1 = bb[2] - c->c.x + m, y0 = bb[1] - c->c.y - m, y1 = bb[3] - c->c.y + m;
    mp_pt *P = c->poly[0];
    P[0] = (mp_pt){x0, y0}, P[1] = (mp_pt){x1, y0}, P[2] = (mp_pt){x1, y1}, P[3] = (mp_pt){x0, y1};
    for (int k = 0; k < 4; k++) c->lab[0][k] = -1;
    return 4;
}

/* Part two: the Voronoi cells of the sites, as labelled edges.  Cell i is
 * the layer's box clipped by the bisectors with the other sites: with many
 * sites only its Delaunay neighbours; otherwise all sites, outwards from i
 * in x order, a direction stopping once |x_j - x_i| exceeds twice the
 * cell's reach (no farther site can cut the cell). */
static void voronoi_edges(mp__cellarea *c, size_t ns)
{
    c->ne = 0;
    if (ns > MP_CELLS_DELAUNAY_MIN && delaunay_neighbours(c, ns) == 0) {
        for (size_t i = 0; i < ns; i++) {
            size_t m = start_cell(c);
            int buf = 0;
            for (size_t k = c->nb_off[i]; k < c->nb_off[i + 1] && m > 0; k++) {
                m = clip_cell(c, buf, m, i, c->nb[k]);
                buf = !buf;
            }
            store_edges(c, i, buf, m);
        }
        return;
    }
    sort_by_x(c, ns);
    for (size_t i = 0; i < ns; i++) {
        size_t m = start_cell(c), lo = c->rank[i], hi = c->rank[i];
        int buf = 0, lo_open = lo > 0, hi_open = hi + 1 < ns;
        double reach2 = cell_reach2(c, buf, m, i);
        while ((lo_open || hi_open) && m > 0) {
            double dl = lo_open ? c->s[i].x - c->s[c->order[lo - 1]].x : HUGE_VAL;
            double dh = hi_open ? c->s[c->order[hi + 1]].x - c->s[i].x : HUGE_VAL;
            int left = dl <= dh;
            double dx = left ? dl : dh;
            if (dx * dx > 4 * reach2 * (1 + 1e-9)) break; /* both directions are past the reach */
            size_t j = left ? c->order[--lo] : c->order[++hi];
            if (left) lo_open = lo > 0;
            else hi_open = hi + 1 < ns;
            double ex = c->s[j].x - c->s[i].x, ey = c->s[j].y - c->s[i].y;
            if (ex * ex + ey * ey > 4 * reach2 * (1 + 1e-9)) continue;
            m = clip_cell(c, buf, m, i, j);
            buf = !buf;
            reach2 = cell_reach2(c, buf, m, i);
        }
        store_edges(c, i, buf, m);
    }
}

/* Length of edge e inside the layer, from its sorted crossings. */
static double inside_length(mp__cellarea *c, const vedge *e)
{
    crossing *x = c->xs + e->first;
    double len = sqrt((e->b.x - e->a.x) * (e->b.x - e->a.x) + (e->b.y - e->a.y) * (e->b.y - e->a.y));
    if (e->count == 0) {
        mp_pt mid = {(e->a.x + e->b.x) / 2 + c->c.x, (e->a.y + e->b.y) / 2 + c->c.y};
        return mp__bindex_inside(c->bi, mid) ? len : 0;
    }
    for (size_t k = 1; k < e->count; k++) { /* insertion sort by t */
        crossing v = x[k];
        size_t j = k;
        while (j > 0 && x[j - 1].t > v.t) x[j] = x[j - 1], j--;
        x[j] = v;
    }
    int in = x[0].from != e->left; /* the first crossing leaves the layer */
    double pos = 0, sum = 0;
    for (size_t k = 0; k < e->count; k++) {
        if (in) sum += x[k].t - pos;
        in = x[k].from == e->left;
        pos = x[k].t;
    }
    if (in) sum += 1 - pos;
    return sum * len;
}

/* Part three: the Voronoi edges' contributions.  Returns the number of
 * crossings that matched no edge. */
static size_t edge_pieces(mp__cellarea *c, double *areas)
{
    size_t orphans = 0;
    memset(c->cnt, 0, sizeof *c->cnt * (c->ne + 1));
    for (size_t k = 0; k < c->nx; k++) {
        crossing *x = &c->x[k];
        size_t i = x->from < x->to ? x->from : x->to, j = x->from ^ x->to ^ i;
        int id = c->pair[i * c->nmax + j];
        if (id < 0) {
            orphans++;
            x->from = (size_t)-1;
            continue;
        }
        vedge *e = &c->e[id];
        mp_pt u = {e->b.x - e->a.x, e->b.y - e->a.y};
        double uu = u.x * u.x + u.y * u.y;
        double t = uu > 0 ? ((x->x.x - e->a.x) * u.x + (x->x.y - e->a.y) * u.y) / uu : 0;
        x->t = t < 0 ? 0 : t > 1 ? 1 : t;
        x->to = (size_t)id; /* reuse: the edge of this crossing */
        c->cnt[id + 1]++;
    }
    for (size_t e = 0; e < c->ne; e++) {
        c->cnt[e + 1] += c->cnt[e];
        c->e[e].first = c->cnt[e];
        c->e[e].count = 0;
    }
    for (size_t k = 0; k < c->nx; k++) {
        if (c->x[k].from == (size_t)-1) continue;
        vedge *e = &c->e[c->x[k].to];
        c->xs[e->first + e->count++] = c->x[k];
    }
    for (size_t k = 0; k < c->ne; k++) {
        vedge *e = &c->e[k];
        double L = inside_length(c, e);
        double dx = c->s[e->left].x - c->s[e->right].x, dy = c->s[e->left].y - c->s[e->right].y;
        double d = sqrt(dx * dx + dy * dy);
        areas[e->left] += d * L / 4;
        areas[e->right] += d * L / 4;
        c->pair[(e->left < e->right ? e->left : e->right) * c->nmax +
                (e->left < e->right ? e->right : e->left)] = -1;
    }
    return orphans;
}

int mp__cellarea_eval(mp__cellarea *c, const mp_pt *sites, size_t n, double *areas)
{
    if (n <= 1) {
        if (n == 1) areas[0] = c->l->area;
        return 0;
    }
    for (size_t k = 0; k < n; k++) {
        c->s[k] = (mp_pt){sites[k].x - c->c.x, sites[k].y - c->c.y};
        areas[k] = 0;
    }
    c->nx = 0;
    int ok = boundary_pieces(c, n, areas) == 0;
    voronoi_edges(c, n);
    size_t orphans = edge_pieces(c, areas);
    double sum = 0;
    for (size_t k = 0; k < n; k++) sum += areas[k];
    if (ok && orphans == 0 && fabs(sum - c->l->area) <= 1e-7 * c->l->area) return 0;
    mp__cellarea_clip(c, sites, n, areas);
    return 1;
}

/* Signed area of ring r clipped to the cell of site i (Sutherland-Hodgman:
 * exact for a convex window, whatever the ring's shape). */
static double clip_ring_area(mp__cellarea *c, size_t r, size_t n, size_t i)
{
    const mp__layer *l = c->l;
    size_t m = l->ring_off[r + 1] - l->ring_off[r];
    mp_pt *P = c->ring_buf[0], *Q = c->ring_buf[1];
    memcpy(P, c->p + l->ring_off[r], sizeof *P * m);
    for (size_t j = 0; j < n && m > 0; j++) {
        if (j == i) continue;
        mp_pt w = {c->s[i].x - c->s[j].x, c->s[i].y - c->s[j].y};
        double h = 0.5 * (c->s[i].x * c->s[i].x + c->s[i].y * c->s[i].y - c->s[j].x * c->s[j].x -
                          c->s[j].y * c->s[j].y);
        size_t o = 0;
        for (size_t k = 0; k < m && o + 2 <= c->ring_cap; k++) {
            mp_pt p = P[k], q = P[(k + 1) % m];
            double fp = p.x * w.x + p.y * w.y - h, fq = q.x * w.x + q.y * w.y - h;
            if (fp >= 0) Q[o++] = p;
            if ((fp >= 0) != (fq >= 0)) {
                double t = fp / (fp - fq);
                Q[o++] = (mp_pt){p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)};
            }
        }
        mp_pt *T = P;
        P = Q, Q = T, m = o;
    }
    double a = 0;
    for (size_t k = 0; k < m; k++) a += P[k].x * P[(k + 1) % m].y - P[(k + 1) % m].x * P[k].y;
    return a / 2;
}

void mp__cellarea_clip(mp__cellarea *c, const mp_pt *sites, size_t n, double *areas)
{
    for (size_t k = 0; k < n; k++) c->s[k] = (mp_pt){sites[k].x - c->c.x, sites[k].y - c->c.y};
    for (size_t i = 0; i < n; i++) {
        areas[i] = 0;
        for (size_t r = 0; r < c->l->nrings; r++) areas[i] += clip_ring_area(c, r, n, i);
    }
}

void mp__cell_clear(mp_cell *c)
{
    if (!c) return;
    for (size_t p = 0; p < c->npolys; p++) {
        for (size_t r = 0; r < c->polys[p].nrings; r++) free(c->polys[p].rings[r].pts);
        free(c->polys[p].rings);
    }
    free(c->polys);
    c->polys = NULL;
    c->npolys = 0;
}

/* Converts a CGAL shape into the polygons of a cell. */
static int shape_to_cell(const mp_geom_shape *g, mp_cell *cell)
{
    cell->polys = calloc(g->npolys ? g->npolys : 1, sizeof *cell->polys);
    if (!cell->polys) return -1;
    cell->npolys = g->npolys;
    size_t ring = 0, pt = 0;
    for (size_t p = 0; p < g->npolys; p++) {
        mp_cell_poly *cp = &cell->polys[p];
        cp->rings = calloc(g->poly_nrings[p], sizeof *cp->rings);
        if (!cp->rings) return -1;
        cp->nrings = g->poly_nrings[p];
        for (size_t r = 0; r < cp->nrings; r++, ring++) {
            size_t n = g->ring_len[ring];
            cp->rings[r].pts = malloc(sizeof(mp_pt) * (n ? n : 1));
            if (!cp->rings[r].pts) return -1;
            cp->rings[r].n = n;
            for (size_t k = 0; k < n; k++, pt++) cp->rings[r].pts[k] = (mp_pt){g->xy[2 * pt], g->xy[2 * pt + 1]};
        }
    }
    cell->area = g->area;
    cell->connected = g->npolys == 1;
    return 0;
}

int mp__cells_exact(const mp__layer *l, const mp_pt *sites, size_t n, mp_cell *cells, mp_error *err)
{
    mp_geom_shape lay = {0}, *out = calloc(n, sizeof *out);
    double *sxy = calloc(2 * n + 1, sizeof *sxy), *lxy = malloc(sizeof *lxy * 2 * l->npts);
    size_t *pr = malloc(sizeof *pr * l->npolys);
    int rc = MP_OK;
    char msg[200] = "";
    if (!out || !sxy || !pr || !lxy) {
        rc = mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
        goto done;
    }
    memset(pr, 0, sizeof *pr * l->npolys);
    for (size_t k = 0; k < l->nrings; k++) pr[l->ring_poly[k]]++;
    for (size_t k = 0; k < l->npts; k++) lxy[2 * k] = l->pts[k].x, lxy[2 * k + 1] = l->pts[k].y;
    lay.xy = lxy;
    lay.npts = l->npts;
    size_t *rl = malloc(sizeof *rl * l->nrings);
    if (!rl) {
        rc = mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
        goto done;
    }
    for (size_t k = 0; k < l->nrings; k++) rl[k] = l->ring_off[k + 1] - l->ring_off[k];
    lay.ring_len = rl;
    lay.nrings = l->nrings;
    lay.poly_nrings = pr;
    lay.npolys = l->npolys;
    for (size_t k = 0; k < n; k++) sxy[2 * k] = sites[k].x, sxy[2 * k + 1] = sites[k].y;
    int g = mp_geom_cells(&lay, sxy, n, out, msg, sizeof msg);
    free(rl);
    if (g != MP_GEOM_OK) {
        rc = mp__seterr(err, g == MP_GEOM_ENOMEM ? MP_ENOMEM : MP_EGEOM, "clipping the cells failed: %s", msg);
        goto done;
    }
    for (size_t k = 0; k < n && rc == MP_OK; k++) {
        cells[k].robot = k;
        if (shape_to_cell(&out[k], &cells[k]))
            rc = mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
    }
    if (rc != MP_OK)
        for (size_t k = 0; k < n; k++) mp__cell_clear(&cells[k]);
done:
    if (out)
        for (size_t k = 0; k < n; k++) mp_geom_shape_free(&out[k]);
    free(out);
    free(sxy);
    free(lxy);
    free(pr);
    return rc;
}
