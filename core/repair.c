/*
 * repair.c - gaps joined and crossings united (repair.h).
 */
#include "repair.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "geom.h"

/* A growing list of point indices. */
typedef struct chain {
    size_t *p, n, cap;
} chain;

static int push(chain *c, size_t i)
{
    if (c->n == c->cap) {
        size_t cap = c->cap ? 2 * c->cap : 64;
        size_t *q = realloc(c->p, sizeof *q * cap);
        if (!q) return -1;
        c->p = q, c->cap = cap;
    }
    c->p[c->n++] = i;
    return 0;
}

static double dist(const double *xy, size_t a, size_t b)
{
    return hypot(xy[2 * a] - xy[2 * b], xy[2 * a + 1] - xy[2 * b + 1]);
}

/* --- the ends of the open polylines in a grid of cells at least `close`
 * wide, so that a query looks at the 3 x 3 cells around a point; a used
 * polyline's ends are dropped from their cells as queries pass them --- */

typedef struct ends {
    double x0, y0, cell;
    size_t nx, ny;
    size_t *start;   /* cell c holds entries start[c] .. start[c] + count[c] - 1 */
    size_t *count;
    size_t *entry;   /* 2 k: polyline k's first point, 2 k + 1: its last */
} ends;

static void ends_free(ends *g)
{
    free(g->start), free(g->count), free(g->entry);
}

static size_t cell_of(const ends *g, double x, double y)
{
    double fx = (x - g->x0) / g->cell, fy = (y - g->y0) / g->cell;
    size_t cx = fx <= 0 ? 0 : fx >= (double)(g->nx - 1) ? g->nx - 1 : (size_t)fx;
    size_t cy = fy <= 0 ? 0 : fy >= (double)(g->ny - 1) ? g->ny - 1 : (size_t)fy;
    return cy * g->nx + cx;
}

static size_t end_point(const size_t *off, size_t e)
{
    return e % 2 ? off[e / 2 + 1] - 1 : off[e / 2];
}

static int joinable(const size_t *off, const int *open, size_t k)
{
    return open[k] && off[k + 1] - off[k] >= 2;
}

/* The grid of the joinable polylines' ends (about one cell per end). */
static int ends_build(ends *g, const double *xy, const size_t *off, const int *open, size_t nlines, double close)
{
    memset(g, 0, sizeof *g);
    double x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    size_t n = 0;
    g->x0 = g->y0 = HUGE_VAL;
    for (size_t k = 0; k < nlines; k++)
        for (int e = 0; joinable(off, open, k) && e < 2; e++, n++) {
            const double *p = xy + 2 * end_point(off, 2 * k + (size_t)e);
            g->x0 = fmin(g->x0, p[0]), g->y0 = fmin(g->y0, p[1]), x1 = fmax(x1, p[0]), y1 = fmax(y1, p[1]);
        }
    double w = n ? fmax(x1 - g->x0, y1 - g->y0) : 0;
    g->cell = fmax(close, w / (sqrt((double)n) + 1));
    if (!(g->cell > 0)) g->cell = 1;
    g->nx = n ? (size_t)((x1 - g->x0) / g->cell) + 1 : 1, g->ny = n ? (size_t)((y1 - g->y0) / g->cell) + 1 : 1;
    size_t nc = g->nx * g->ny;
    g->start = calloc(nc + 1, sizeof *g->start), g->count = calloc(nc, sizeof *g->count);
    g->entry = malloc(sizeof *g->entry * (n ? n : 1));
    if (!g->start || !g->count || !g->entry) return -1;
    for (size_t k = 0; k < nlines; k++)
        for (size_t e = 2 * k; joinable(off, open, k) && e < 2 * k + 2; e++)
            g->count[cell_of(g, xy[2 * end_point(off, e)], xy[2 * end_point(off, e) + 1])]++;
    for (size_t c = 0; c < nc; c++) g->start[c + 1] = g->start[c] + g->count[c], g->count[c] = 0;
    for (size_t k = 0; k < nlines; k++) /* (in polyline order within a cell) */
        for (size_t e = 2 * k; joinable(off, open, k) && e < 2 * k + 2; e++) {
            size_t c = cell_of(g, xy[2 * end_point(off, e)], xy[2 * end_point(off, e) + 1]);
            g->entry[g->start[c] + g->count[c]++] = e;
        }
    return 0;
}

/* 1 when the end (polyline k, its first point or not) at distance d
 * beats the best so far (best == nlines: none yet, bd = close) as a scan
 * of the polylines in order would have it: a first point qualifies at
 * exactly close, a last one only under it; at a tie a first point wins
 * over a last one, the latest first point, the earliest last point. */
static int beats(double d, size_t k, int first, double bd, size_t best, int best_first, size_t nlines)
{
    if (d != bd) return d < bd;
    if (best == nlines) return first;
    if (first != best_first) return first;
    return first ? k > best : k < best;
}

/* The unused open polyline whose one end is nearest to point `at`: its
 * index (nlines when none within close), *rev when it is its last point
 * (ties as beats() has them, but an end at distance 0 is taken at once). */
static size_t nearest_end(ends *g, const double *xy, const size_t *off, const char *used, size_t nlines, size_t at,
                          double close, int *rev)
{
    size_t best = nlines, cx = cell_of(g, xy[2 * at], xy[2 * at + 1]), cy = cx / g->nx;
    double bd = close;
    cx %= g->nx;
    for (size_t y = cy ? cy - 1 : 0; y <= cy + 1 && y < g->ny; y++)
        for (size_t x = cx ? cx - 1 : 0; x <= cx + 1 && x < g->nx; x++) {
            size_t c = y * g->nx + x, *e = g->entry + g->start[c];
            for (size_t i = 0; i < g->count[c];) {
                size_t k = e[i] / 2;
                if (used[k]) { /* dropped from the cell (its order does not matter: beats() decides) */
                    e[i] = e[--g->count[c]];
                    continue;
                }
                double d = dist(xy, at, end_point(off, e[i]));
                int first = e[i] % 2 == 0;
                if (beats(d, k, first, bd, best, !*rev, nlines)) {
                    bd = d, best = k, *rev = !first;
                    if (d == 0) return best; /* (nothing is nearer) */
                }
                i++;
            }
        }
    return best;
}

static double length(const double *xy, const chain *c)
{
    double l = 0;
    for (size_t i = 1; i < c->n; i++) l += dist(xy, c->p[i - 1], c->p[i]);
    return l;
}

/* Appends chain c as a loop of out (closing point dropped when repeated). */
static int emit(const double *xy, const chain *c, chain *pts, chain *offs)
{
    size_t n = c->n;
    if (n >= 2 && dist(xy, c->p[0], c->p[n - 1]) == 0) n--;
    for (size_t i = 0; i < n; i++)
        if (push(pts, c->p[i])) return -1;
    return push(offs, pts->n);
}

/* Polyline k grown into a chain as far as its ends join others, then
 * emitted when it closes; 0, -1 when memory runs out. */
static int grow_chain(ends *g, const double *xy, const size_t *off, char *used, size_t nlines, size_t k, double close,
                      chain *c, chain *pts, chain *offs, size_t *joined, size_t *dropped)
{
    int rc = 0;
    used[k] = 1, c->n = 0;
    for (size_t i = off[k]; rc == 0 && i < off[k + 1]; i++) rc = push(c, i);
    for (;;) {
        int rev = 0;
        size_t j = c->n ? nearest_end(g, xy, off, used, nlines, c->p[c->n - 1], close, &rev) : nlines;
        double self = c->n >= 3 ? dist(xy, c->p[0], c->p[c->n - 1]) : HUGE_VAL;
        if (rc || (j == nlines && self > close)) { /* no end near: it closes on its own chord, or not at all */
            if (rc == 0 && c->n >= 3 && self <= MP_REPAIR_CHORD * length(xy, c)) {
                rc = emit(xy, c, pts, offs);
                *joined += 1;
            } else {
                *dropped += rc == 0;
            }
            return rc;
        }
        if (j == nlines || self <= dist(xy, c->p[c->n - 1], rev ? off[j + 1] - 1 : off[j])) { /* it closes */
            *joined += 1;
            return emit(xy, c, pts, offs);
        }
        used[j] = 1, *joined += 1;
        for (size_t i = 0; rc == 0 && i < off[j + 1] - off[j]; i++) rc = push(c, rev ? off[j + 1] - 1 - i : off[j] + i);
    }
}

int mp__repair_join(const double *xy, const size_t *off, const int *open, size_t nlines, double close,
                    const mp_ctx *ctx, double **lxy, size_t **loff, size_t *nloops, size_t *joined, size_t *dropped,
                    mp_error *err)
{
    char *used = calloc(nlines ? nlines : 1, 1);
    chain c = {0}, pts = {0}, offs = {0};
    ends g;
    memset(&g, 0, sizeof g);
    int oom = !used || push(&offs, 0) || ends_build(&g, xy, off, open, nlines, close), rc = MP_OK;
    *joined = *dropped = 0, *lxy = NULL, *loff = NULL, *nloops = 0;
    for (size_t k = 0; !oom && rc == MP_OK && k < nlines; k++) {
        if (!open[k] || used[k]) continue;
        if (k % 256 == 0 && (rc = mp__interrupted(ctx, err)) != MP_OK) break;
        oom = grow_chain(&g, xy, off, used, nlines, k, close, &c, &pts, &offs, joined, dropped) != 0;
    }
    *lxy = !oom && rc == MP_OK ? malloc(sizeof **lxy * 2 * (pts.n ? pts.n : 1)) : NULL;
    if (*lxy)
        for (size_t i = 0; i < pts.n; i++) (*lxy)[2 * i] = xy[2 * pts.p[i]], (*lxy)[2 * i + 1] = xy[2 * pts.p[i] + 1];
    *loff = *lxy ? offs.p : NULL;
    *nloops = *lxy ? offs.n - 1 : 0;
    if (!*lxy) free(offs.p);
    free(used), free(c.p), free(pts.p);
    ends_free(&g);
    if (rc != MP_OK) return rc;
    return *lxy ? MP_OK : mp__seterr(err, MP_ENOMEM, "out of memory closing the layer's gaps");
}

int mp__repair_crossing(int code)
{
    return code == MP_ESELFX || code == MP_ECROSS || code == MP_EHOLEOUT || code == MP_EHOLES || code == MP_EOVERLAP;
}

static double signed_area(const mp_ring_in *r)
{
    double a = 0;
    for (size_t i = 0; i < r->n; i++) {
        const mp_pt *p = &r->pts[i], *q = &r->pts[(i + 1) % r->n];
        a += p->x * q->y - q->x * p->y;
    }
    return a / 2;
}

/* The layer on the union's grid: rings oriented by role. */
static int to_grid(const mp_layer_in *l, double x0, double y0, double q, mp_geom_polys *g)
{
    size_t nr = 0, np = 0;
    for (size_t p = 0; p < l->npolys; p++)
        for (size_t r = 0; r < l->polys[p].nrings; r++) nr++, np += l->polys[p].rings[r].n;
    memset(g, 0, sizeof *g);
    g->xy = malloc(sizeof *g->xy * 2 * (np ? np : 1));
    g->ring_off = malloc(sizeof *g->ring_off * (nr + 1));
    g->poly_off = malloc(sizeof *g->poly_off * 2);
    if (!g->xy || !g->ring_off || !g->poly_off) return -1;
    size_t k = 0, at = 0;
    g->ring_off[0] = 0;
    for (size_t p = 0; p < l->npolys; p++)
        for (size_t r = 0; r < l->polys[p].nrings; r++) {
            const mp_ring_in *ring = &l->polys[p].rings[r];
            int flip = (signed_area(ring) > 0) != (r == 0); /* outer CCW, holes CW */
            for (size_t i = 0; i < ring->n; i++) {
                const mp_pt *v = &ring->pts[flip ? ring->n - 1 - i : i];
                g->xy[2 * at] = llround((v->x - x0) / q), g->xy[2 * at + 1] = llround((v->y - y0) / q);
                at++;
            }
            g->ring_off[++k] = at;
        }
    g->nrings = nr, g->poly_off[0] = 0, g->poly_off[1] = nr, g->npolys = 1;
    return 0;
}

int mp__repair_unite(const mp_layer_in *layer, mp_pt **pts, mp_ring_in **rings, mp_polygon_in **polys,
                     mp_layer_in *out, mp_error *err)
{
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    for (size_t p = 0; p < layer->npolys; p++)
        for (size_t r = 0; r < layer->polys[p].nrings; r++)
            for (size_t i = 0; i < layer->polys[p].rings[r].n; i++) {
                mp_pt v = layer->polys[p].rings[r].pts[i];
                x0 = fmin(x0, v.x), y0 = fmin(y0, v.y), x1 = fmax(x1, v.x), y1 = fmax(y1, v.y);
            }
    double q = hypot(x1 - x0, y1 - y0) * ldexp(1, -36);
    mp_geom_polys in, in2, u;
    memset(&in, 0, sizeof in), memset(&in2, 0, sizeof in2), memset(&u, 0, sizeof u);
    *pts = NULL, *rings = NULL, *polys = NULL;
    char msg[200] = "";
    int rc = q > 0 && to_grid(layer, x0, y0, q, &in) == 0 ? mp_geom_union(&in, 1, &in2, msg, sizeof msg) : MP_GEOM_ENOMEM;
    free(in.xy), free(in.ring_off), free(in.poly_off);
    if (rc == MP_GEOM_OK) rc = mp_geom_offset(&in2, -MP_REPAIR_SEPARATE / ldexp(1, -36), &u, msg, sizeof msg);
    mp_geom_polys_free(&in2);
    if (rc != MP_GEOM_OK) {
        mp_geom_polys_free(&u);
        return rc == MP_GEOM_ENOMEM ? mp__seterr(err, MP_ENOMEM, "out of memory repairing a section")
                                    : mp__seterr(err, MP_EGEOM, "uniting a section's rings: %s", msg);
    }
    size_t n = u.ring_off[u.nrings];
    *pts = malloc(sizeof **pts * (n ? n : 1));
    *rings = malloc(sizeof **rings * (u.nrings ? u.nrings : 1));
    *polys = malloc(sizeof **polys * (u.npolys ? u.npolys : 1));
    if (!*pts || !*rings || !*polys) {
        mp_geom_polys_free(&u);
        free(*pts), free(*rings), free(*polys);
        *pts = NULL, *rings = NULL, *polys = NULL;
        return mp__seterr(err, MP_ENOMEM, "out of memory repairing a section");
    }
    for (size_t i = 0; i < n; i++) (*pts)[i] = (mp_pt){x0 + (double)u.xy[2 * i] * q, y0 + (double)u.xy[2 * i + 1] * q};
    for (size_t r = 0; r < u.nrings; r++) (*rings)[r] = (mp_ring_in){*pts + u.ring_off[r], u.ring_off[r + 1] - u.ring_off[r]};
    for (size_t p = 0; p < u.npolys; p++) (*polys)[p] = (mp_polygon_in){*rings + u.poly_off[p], u.poly_off[p + 1] - u.poly_off[p]};
    *out = *layer;
    out->polys = *polys, out->npolys = u.npolys;
    mp_geom_polys_free(&u);
    return MP_OK;
}
