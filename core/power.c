/*
 * power.c - exact power cells of a region, clipped and kept connected
 * (power.h).
 *
 * Each power cell is first made in doubles, as the bounding box of the region
 * cut by one half-plane per other site (Sutherland-Hodgman, one plane at a
 * time), each edge remembering the line it lies on.  Its vertices are then
 * recomputed from those lines in a canonical way (the same two lines, in
 * the same order, for every cell that shares the vertex) and rounded to
 * the grid, so neighbouring cells share their corners exactly.  Clipper
 * intersects it with the region; the pieces are then settled (power.h).
 */
#include "power.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "array.h"
#include "errors.h"
#include "geom.h"

/* A vertex of a convex cell in the making: the edge that starts here lies
 * on line `src` (>= 0: the bisector with that site; -1 .. -4 the box). */
typedef struct cvx {
    double x, y;
    int src;
} cvx;

typedef struct piece {
    size_t cell, poly; /* polygon `poly` of the clip of power cell `cell` */
    size_t e0, e1;     /* its bisector edges in pw->be */
    double area;       /* mm^2 */
    int owner;         /* its final cell, -1 while unsettled */
} piece;

/* An edge of a piece on the bisector of its cell and site j. */
typedef struct bedge {
    size_t j, piece;
    size_t across;         /* the piece on the other side, SIZE_MAX: none */
    double ax, ay, bx, by; /* grid units */
} bedge;

struct mp__power {
    const mp__layer *l;
    double ox, oy, q;  /* grid point (X, Y) is (ox + q X, oy + q Y) mm */
    double tol;        /* grid units: how far rounding may move a point off its line */
    double box[4];     /* the box every cell starts from, local mm */
    void *region;
    size_t n;          /* cells of the last call */
    mp_geom_polys *clip, *merged; /* per cell; merged: when pieces moved */
    size_t *kept;      /* per cell: its kept piece, SIZE_MAX for none */
    int *site_in;
    double *area;
    piece *pc;
    size_t npc, pccap;
    bedge *be;
    size_t nbe, becap;
    cvx *cv[2];        /* scratch polygons */
    long long *cxy;    /* the convex cell on the grid */
    size_t cvcap;      /* points the three scratch arrays hold */
    size_t moved;
};

static int geom_err(int rc, const char *msg, mp_error *err)
{
    if (rc == MP_GEOM_ENOMEM) return mp__seterr(err, MP_ENOMEM, "out of memory clipping the cells");
    return mp__seterr(err, MP_EGEOM, "clipping the cells failed: %s", msg);
}

int mp__power_new(const mp__layer *l, size_t region, mp__power **out, mp_error *err)
{
    *out = NULL;
    mp__power *pw = calloc(1, sizeof *pw);
    if (!pw) return mp__seterr(err, MP_ENOMEM, "out of memory preparing the cells");
    pw->l = l;
    double b[4] = {HUGE_VAL, HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    size_t nr = 0, np = 0;
    for (size_t k = 0; k < l->nrings; k++) {
        if (l->ring_poly[k] != region) continue;
        nr++;
        for (size_t i = l->ring_off[k]; i < l->ring_off[k + 1]; i++, np++) {
            b[0] = fmin(b[0], l->pts[i].x), b[1] = fmin(b[1], l->pts[i].y);
            b[2] = fmax(b[2], l->pts[i].x), b[3] = fmax(b[3], l->pts[i].y);
        }
    }
    double half = fmax(b[2] - b[0], b[3] - b[1]) / 2;
    pw->ox = (b[0] + b[2]) / 2, pw->oy = (b[1] + b[3]) / 2;
    pw->q = exp2(ceil(log2(half / MP_POWER_GRID))); /* the box below: |X| <= 1.1 * 2^40 */
    pw->tol = MP_POWER_TOL * half / pw->q;
    double m = half * 0.1;
    pw->box[0] = b[0] - pw->ox - m, pw->box[1] = b[1] - pw->oy - m;
    pw->box[2] = b[2] - pw->ox + m, pw->box[3] = b[3] - pw->oy + m;
    long long *xy = malloc(sizeof *xy * 2 * (np ? np : 1));
    size_t *off = malloc(sizeof *off * (nr + 1));
    int rc = MP_OK;
    if (!xy || !off) {
        rc = mp__seterr(err, MP_ENOMEM, "out of memory preparing the cells");
        goto out;
    }
    off[0] = 0;
    for (size_t k = 0, r = 0, i = 0; k < l->nrings; k++) {
        if (l->ring_poly[k] != region) continue;
        for (size_t t = l->ring_off[k]; t < l->ring_off[k + 1]; t++, i++) {
            xy[2 * i] = llround((l->pts[t].x - pw->ox) / pw->q);
            xy[2 * i + 1] = llround((l->pts[t].y - pw->oy) / pw->q);
        }
        off[++r] = i;
    }
    char msg[200];
    int g = mp_geom_region_new(xy, off, nr, &pw->region, msg, sizeof msg);
    if (g != MP_GEOM_OK) rc = geom_err(g, msg, err);
out:
    free(xy), free(off);
    if (rc != MP_OK) {
        mp__power_free(pw);
        return rc;
    }
    *out = pw;
    return MP_OK;
}

static void clear_cells(mp__power *pw)
{
    for (size_t k = 0; k < pw->n; k++) {
        if (pw->clip) mp_geom_polys_free(&pw->clip[k]);
        if (pw->merged) mp_geom_polys_free(&pw->merged[k]);
    }
}

void mp__power_free(mp__power *pw)
{
    if (!pw) return;
    clear_cells(pw);
    mp_geom_region_free(pw->region);
    free(pw->clip), free(pw->merged), free(pw->kept), free(pw->site_in), free(pw->area);
    free(pw->pc), free(pw->be), free(pw->cv[0]), free(pw->cv[1]), free(pw->cxy);
    free(pw);
}

size_t mp__power_moved(const mp__power *pw)
{
    return pw->moved;
}

/* The line a.x = b of id src seen from cell k (local mm). */
typedef struct line {
    double ax, ay, b;
} line;

static line line_of(const mp__power *pw, const mp_pt *pt, const double *w, size_t lo, size_t hi)
{
    double px = pt[lo].x - pw->ox, py = pt[lo].y - pw->oy, qx = pt[hi].x - pw->ox, qy = pt[hi].y - pw->oy;
    double wl = w ? w[lo] : 0, wh = w ? w[hi] : 0;
    return (line){2 * (qx - px), 2 * (qy - py), qx * qx + qy * qy - px * px - py * py - wh + wl};
}

static line box_line(const mp__power *pw, int src)
{
    switch (src) {
    case -1: return (line){0, 1, pw->box[1]};
    case -2: return (line){1, 0, pw->box[2]};
    case -3: return (line){0, 1, pw->box[3]};
    default: return (line){1, 0, pw->box[0]};
    }
}

/* Where the lines src1 and src2 of cell k meet, computed alike in every
 * cell that has this corner: bisectors are taken between the two lowest
 * site ids of the corner's sites, then the lowest and the highest. */
static int corner(const mp__power *pw, const mp_pt *pt, const double *w, size_t k, int s1, int s2, double *x,
                  double *y)
{
    line a, b;
    if (s1 < 0 && s2 < 0) {
        a = box_line(pw, s1), b = box_line(pw, s2);
    } else if (s1 < 0 || s2 < 0) {
        size_t j = (size_t)(s1 < 0 ? s2 : s1);
        a = box_line(pw, s1 < 0 ? s1 : s2);
        b = line_of(pw, pt, w, k < j ? k : j, k < j ? j : k);
    } else {
        size_t t[3] = {k, (size_t)s1, (size_t)s2}, u;
        for (int i = 0; i < 2; i++)
            for (int m = 0; m < 2 - i; m++)
                if (t[m] > t[m + 1]) u = t[m], t[m] = t[m + 1], t[m + 1] = u;
        a = line_of(pw, pt, w, t[0], t[1]), b = line_of(pw, pt, w, t[0], t[2]);
    }
    double det = a.ax * b.ay - a.ay * b.ax;
    double scale = (fabs(a.ax) + fabs(a.ay)) * (fabs(b.ax) + fabs(b.ay));
    if (!(fabs(det) > 1e-12 * scale)) return -1;
    *x = (a.b * b.ay - b.b * a.ay) / det;
    *y = (a.ax * b.b - b.ax * a.b) / det;
    return 0;
}

/* Room for m points in both scratch polygons and the grid copy. */
static int room(mp__power *pw, size_t m)
{
    if (m <= pw->cvcap) return 0;
    size_t c = pw->cvcap ? pw->cvcap : 16;
    while (c < m) c *= 2;
    cvx *a = realloc(pw->cv[0], sizeof *a * c);
    if (!a) return -1;
    pw->cv[0] = a;
    cvx *b = realloc(pw->cv[1], sizeof *b * c);
    if (!b) return -1;
    pw->cv[1] = b;
    long long *xy = realloc(pw->cxy, sizeof *xy * 2 * c);
    if (!xy) return -1;
    pw->cxy = xy;
    pw->cvcap = c;
    return 0;
}

/* Power cell k in doubles: m vertices into pw->cv[0]; returns m (0 when
 * empty).  Each half-plane adds at most one vertex. */
static size_t convex_cell(mp__power *pw, const mp_pt *pt, const double *w, size_t n, size_t k)
{
    cvx *a = pw->cv[0], *o = pw->cv[1];
    const double *bx = pw->box;
    a[0] = (cvx){bx[0], bx[1], -1}, a[1] = (cvx){bx[2], bx[1], -2};
    a[2] = (cvx){bx[2], bx[3], -3}, a[3] = (cvx){bx[0], bx[3], -4};
    size_t m = 4;
    double px = pt[k].x - pw->ox, py = pt[k].y - pw->oy, wk = w ? w[k] : 0;
    for (size_t j = 0; j < n && m >= 3; j++) {
        if (j == k) continue;
        double qx = pt[j].x - pw->ox, qy = pt[j].y - pw->oy;
        double ax = 2 * (qx - px), ay = 2 * (qy - py);
        double b = qx * qx + qy * qy - px * px - py * py - (w ? w[j] : 0) + wk;
        size_t mo = 0;
        for (size_t i = 0; i < m; i++) {
            cvx c = a[i], d = a[(i + 1) % m];
            double sc = ax * c.x + ay * c.y - b, sd = ax * d.x + ay * d.y - b;
            if (sc <= 0) o[mo++] = c;
            if ((sc <= 0) != (sd <= 0)) {
                double t = sc / (sc - sd);
                o[mo++] = (cvx){c.x + t * (d.x - c.x), c.y + t * (d.y - c.y), sc <= 0 ? (int)j : c.src};
            }
        }
        cvx *t = a;
        a = o, o = t, m = mo;
    }
    if (a != pw->cv[0]) memcpy(pw->cv[0], a, sizeof *a * m);
    return m >= 3 ? m : 0;
}

/* Cell k's convex polygon on the grid into pw->cxy (its edges' lines in
 * pw->cv[0][i].src); returns its point count (0: empty). */
static size_t grid_cell(mp__power *pw, const mp_pt *pt, const double *w, size_t n, size_t k)
{
    size_t m = convex_cell(pw, pt, w, n, k), out = 0;
    cvx *c = pw->cv[0];
    long long *xy = pw->cxy;
    int last = m ? c[m - 1].src : 0;
    for (size_t i = 0; i < m; i++) {
        double x = c[i].x, y = c[i].y;
        int in = i ? c[i - 1].src : last, src = c[i].src;
        corner(pw, pt, w, k, in, src, &x, &y); /* (parallel lines: the clipped point stays) */
        long long X = llround(x / pw->q), Y = llround(y / pw->q);
        if (out > 0 && xy[2 * out - 2] == X && xy[2 * out - 1] == Y) {
            c[out - 1].src = src; /* a zero-length edge: the next one starts here */
            continue;
        }
        xy[2 * out] = X, xy[2 * out + 1] = Y;
        c[out++].src = src;
    }
    if (out > 1 && xy[0] == xy[2 * out - 2] && xy[1] == xy[2 * out - 1]) out--;
    return out >= 3 ? out : 0;
}

/* Distance (grid units) from (x, y) to segment ab, and whether it lies
 * within tol of the segment's line and span. */
static double seg_dist(double x, double y, double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay, L2 = dx * dx + dy * dy;
    double t = L2 > 0 ? ((x - ax) * dx + (y - ay) * dy) / L2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return mp__len(x - ax - t * dx, y - ay - t * dy);
}

#define TOL (pw->tol)

/* Records the edges of cell k's pieces that lie on its bisectors, and
 * each piece's area. */
static int pieces_of(mp__power *pw, size_t k, size_t m)
{
    const mp_geom_polys *g = &pw->clip[k];
    const long long *c = pw->cxy;
    const cvx *cv = pw->cv[0];
    for (size_t p = 0; p < g->npolys; p++) {
        if (mp__array_room((void **)&pw->pc, &pw->pccap, pw->npc + 1, sizeof *pw->pc, 16)) return -1;
        size_t id = pw->npc++, e0 = pw->nbe;
        double area = 0;
        for (size_t r = g->poly_off[p]; r < g->poly_off[p + 1]; r++) {
            size_t a = g->ring_off[r], b = g->ring_off[r + 1];
            for (size_t i = a; i < b; i++) {
                size_t t = i + 1 < b ? i + 1 : a;
                double ax = (double)g->xy[2 * i], ay = (double)g->xy[2 * i + 1];
                double bx = (double)g->xy[2 * t], by = (double)g->xy[2 * t + 1];
                area += ax * by - bx * ay;
                for (size_t e = 0; e < m; e++) {
                    if (cv[e].src < 0) continue;
                    size_t f = (e + 1) % m;
                    double ex = (double)c[2 * e], ey = (double)c[2 * e + 1], fx = (double)c[2 * f],
                           fy = (double)c[2 * f + 1];
                    if (seg_dist(ax, ay, ex, ey, fx, fy) > TOL || seg_dist(bx, by, ex, ey, fx, fy) > TOL) continue;
                    if (mp__array_room((void **)&pw->be, &pw->becap, pw->nbe + 1, sizeof *pw->be, 16)) return -1;
                    pw->be[pw->nbe++] = (bedge){(size_t)cv[e].src, id, SIZE_MAX, ax, ay, bx, by};
                    break;
                }
            }
        }
        pw->pc[id] = (piece){k, p, e0, pw->nbe, area / 2 * pw->q * pw->q, -1};
    }
    return 0;
}

/* Distance (grid units) from grid point (x, y) to polygon p of cell k's
 * clip. */
static double poly_dist(const mp_geom_polys *g, size_t p, double x, double y)
{
    double best = HUGE_VAL;
    for (size_t r = g->poly_off[p]; r < g->poly_off[p + 1]; r++)
        for (size_t i = g->ring_off[r], b = g->ring_off[r + 1]; i < b; i++) {
            size_t t = i + 1 < b ? i + 1 : g->ring_off[r];
            best = fmin(best, seg_dist(x, y, (double)g->xy[2 * i], (double)g->xy[2 * i + 1], (double)g->xy[2 * t],
                                       (double)g->xy[2 * t + 1]));
        }
    return best;
}

/* The piece each cell keeps: the one at its site, or the nearest to it
 * when a weight moved the border past the site; first[k] is its first
 * piece. */
static void keep_pieces(mp__power *pw, const mp_pt *pt, const size_t *first)
{
    for (size_t k = 0; k < pw->n; k++) {
        size_t a = first[k], b = first[k + 1], near = SIZE_MAX;
        double nd = HUGE_VAL;
        double sx = (pt[k].x - pw->ox) / pw->q, sy = (pt[k].y - pw->oy) / pw->q;
        for (size_t i = a; i < b; i++) {
            double d = poly_dist(&pw->clip[k], pw->pc[i].poly, sx, sy);
            if (d < nd) nd = d, near = i;
        }
        pw->kept[k] = near, pw->site_in[k] = near != SIZE_MAX && nd <= 2 * TOL;
        if (pw->kept[k] != SIZE_MAX) pw->pc[pw->kept[k]].owner = (int)k;
    }
}

/* The piece across every bisector edge (pw->be[e].across; SIZE_MAX when
 * none matches), by the edge's midpoint among the edges of the other
 * cell on the same bisector; efirst[k] is cell k's first edge.  Only the
 * edges of unsettled pieces unless all is set. */
static void link_pieces(mp__power *pw, const size_t *efirst, int all)
{
    for (size_t e = 0; e < pw->nbe; e++) {
        bedge *x = &pw->be[e];
        x->across = SIZE_MAX;
        if (!all && pw->pc[x->piece].owner >= 0) continue;
        size_t k = pw->pc[x->piece].cell;
        double mx = (x->ax + x->bx) / 2, my = (x->ay + x->by) / 2;
        for (size_t f = efirst[x->j]; f < efirst[x->j + 1]; f++) {
            const bedge *y = &pw->be[f];
            if (y->j == k && seg_dist(mx, my, y->ax, y->ay, y->bx, y->by) <= TOL) {
                x->across = y->piece;
                break;
            }
        }
    }
}

/* Every unsettled piece goes to the settled neighbour it shares the most
 * border with, in rounds, until none moves. */
static void settle(mp__power *pw, double *score)
{
    for (int changed = 1; changed;) {
        changed = 0;
        for (size_t i = 0; i < pw->npc; i++) {
            if (pw->pc[i].owner >= 0) continue;
            int best = -1;
            for (size_t e = pw->pc[i].e0; e < pw->pc[i].e1; e++) {
                size_t q = pw->be[e].across;
                int o = q == SIZE_MAX ? -1 : pw->pc[q].owner;
                if (o < 0) continue;
                score[o] = 0;
            }
            for (size_t e = pw->pc[i].e0; e < pw->pc[i].e1; e++) {
                const bedge *x = &pw->be[e];
                int o = x->across == SIZE_MAX ? -1 : pw->pc[x->across].owner;
                if (o < 0) continue;
                score[o] += mp__len(x->bx - x->ax, x->by - x->ay);
                if (best < 0 || score[o] > score[best] || (score[o] == score[best] && o < best)) best = o;
            }
            if (best >= 0) pw->pc[i].owner = best, changed = 1, pw->moved++;
        }
    }
    for (size_t i = 0; i < pw->npc; i++) /* no settled neighbour: stays (the cell is then not connected) */
        if (pw->pc[i].owner < 0) pw->pc[i].owner = (int)pw->pc[i].cell;
}

/* dA / dw (J[k * n + j]: cell k's area for site j's weight) of the
 * connected cells: a border between pieces of cells k and j, owned by
 * cells o and o', moves by dw / (2 |p_k - p_j|) as w_k or w_j moves, and
 * trades area between o and o' (nothing when o = o').  Each border is
 * seen from both sides: half each time. */
static void jacobian(const mp__power *pw, const mp_pt *pt, size_t n, double *J)
{
    memset(J, 0, sizeof *J * n * n);
    for (size_t e = 0; e < pw->nbe; e++) {
        const bedge *x = &pw->be[e];
        size_t k = pw->pc[x->piece].cell, j = x->j;
        size_t o = (size_t)pw->pc[x->piece].owner;
        size_t oq = x->across == SIZE_MAX ? j : (size_t)pw->pc[x->across].owner;
        if (o == oq) continue;
        double d = fmax(mp__len(pt[k].x - pt[j].x, pt[k].y - pt[j].y), 1e-12);
        double c = mp__len(x->bx - x->ax, x->by - x->ay) * pw->q / (4 * d);
        J[o * n + k] += c, J[oq * n + k] -= c;
        J[o * n + j] -= c, J[oq * n + j] += c;
    }
}

/* A view of polygon p of g as a polygon set of its own. */
static mp_geom_polys view(const mp_geom_polys *g, size_t p)
{
    return (mp_geom_polys){g->xy, g->ring_off + g->poly_off[p], g->poly_off[p + 1] - g->poly_off[p], NULL, 1};
}

/* The cells' areas, and the union of the pieces of every cell that got
 * some. */
static int merge(mp__power *pw, double *areas, mp_error *err)
{
    mp_geom_polys *v = malloc(sizeof *v * (pw->npc ? pw->npc : 1));
    if (!v) return mp__seterr(err, MP_ENOMEM, "out of memory clipping the cells");
    for (size_t k = 0; k < pw->n; k++) areas[k] = 0;
    for (size_t i = 0; i < pw->npc; i++) areas[pw->pc[i].owner] += pw->pc[i].area;
    int rc = MP_OK;
    for (size_t k = 0; k < pw->n && rc == MP_OK; k++) {
        size_t m = 0;
        for (size_t i = 0; i < pw->npc; i++)
            if (pw->pc[i].owner == (int)k) v[m++] = view(&pw->clip[pw->pc[i].cell], pw->pc[i].poly);
        if (m == 0 || (m == 1 && pw->kept[k] != SIZE_MAX)) continue; /* its kept piece alone */
        char msg[200];
        int g = mp_geom_union(v, m, &pw->merged[k], msg, sizeof msg);
        if (g != MP_GEOM_OK) rc = geom_err(g, msg, err);
    }
    free(v);
    return rc;
}

static int prepare(mp__power *pw, size_t n)
{
    clear_cells(pw);
    pw->n = 0, pw->npc = pw->nbe = 0, pw->moved = 0;
    free(pw->clip), free(pw->merged), free(pw->kept), free(pw->site_in), free(pw->area);
    pw->clip = calloc(n, sizeof *pw->clip);
    pw->merged = calloc(n, sizeof *pw->merged);
    pw->kept = malloc(sizeof *pw->kept * n);
    pw->site_in = calloc(n, sizeof *pw->site_in);
    pw->area = calloc(n, sizeof *pw->area);
    if (!pw->clip || !pw->merged || !pw->kept || !pw->site_in || !pw->area) return -1;
    pw->n = n;
    return 0;
}

int mp__power_cells(mp__power *pw, const mp_pt *pt, const double *w, size_t n, int connect, double *areas,
                    double *J, mp_error *err)
{
    size_t *first = malloc(sizeof *first * (n + 1)), *efirst = malloc(sizeof *efirst * (n + 1));
    double *score = malloc(sizeof *score * n);
    int rc = MP_OK;
    if (!first || !efirst || !score || prepare(pw, n)) goto nomem;
    for (size_t k = 0; k < n; k++) {
        first[k] = pw->npc, efirst[k] = pw->nbe;
        if (room(pw, n + 8)) goto nomem;
        size_t m = grid_cell(pw, pt, w, n, k);
        if (m == 0) continue;
        char msg[200];
        int g = mp_geom_region_clip(pw->region, pw->cxy, (size_t)m, &pw->clip[k], msg, sizeof msg);
        if (g != MP_GEOM_OK) {
            rc = geom_err(g, msg, err);
            goto out;
        }
        if (pieces_of(pw, k, m)) goto nomem;
    }
    first[n] = pw->npc, efirst[n] = pw->nbe;
    keep_pieces(pw, pt, first);
    if (!connect) /* every piece stays with its power cell */
        for (size_t i = 0; i < pw->npc; i++) pw->pc[i].owner = (int)pw->pc[i].cell;
    link_pieces(pw, efirst, J != NULL);
    settle(pw, score);
    if (J) jacobian(pw, pt, n, J);
    rc = merge(pw, areas, err);
    if (rc == MP_OK) memcpy(pw->area, areas, sizeof *areas * n);
    goto out;
nomem:
    rc = mp__seterr(err, MP_ENOMEM, "out of memory clipping the cells");
out:
    free(first), free(efirst), free(score);
    return rc;
}

/* Appends the polygons of g (or its polygon `only`, unless SIZE_MAX) to
 * c, in mm. */
static int put_polys(const mp__power *pw, const mp_geom_polys *g, size_t only, mp_cell *c)
{
    size_t p0 = only == SIZE_MAX ? 0 : only, p1 = only == SIZE_MAX ? g->npolys : only + 1;
    for (size_t p = p0; p < p1; p++) {
        mp_cell_poly *ps = realloc(c->polys, sizeof *ps * (c->npolys + 1));
        if (!ps) return -1;
        c->polys = ps;
        mp_cell_poly *cp = &ps[c->npolys++];
        size_t r0 = g->poly_off[p], nr = g->poly_off[p + 1] - r0;
        cp->nrings = 0;
        cp->rings = calloc(nr, sizeof *cp->rings);
        if (!cp->rings) return -1;
        cp->nrings = nr;
        for (size_t r = 0; r < nr; r++) {
            size_t a = g->ring_off[r0 + r], b = g->ring_off[r0 + r + 1];
            mp_cell_ring *ring = &cp->rings[r];
            ring->pts = malloc(sizeof *ring->pts * (b - a));
            if (!ring->pts) return -1;
            ring->n = b - a;
            for (size_t i = a; i < b; i++)
                ring->pts[i - a] = (mp_pt){pw->ox + pw->q * (double)g->xy[2 * i], pw->oy + pw->q * (double)g->xy[2 * i + 1]};
        }
    }
    return 0;
}

int mp__power_cell(const mp__power *pw, size_t k, mp_cell *c)
{
    c->polys = NULL, c->npolys = 0;
    int rc;
    if (pw->merged[k].npolys > 0 || pw->kept[k] == SIZE_MAX)
        rc = put_polys(pw, &pw->merged[k], SIZE_MAX, c);
    else
        rc = put_polys(pw, &pw->clip[k], pw->pc[pw->kept[k]].poly, c);
    c->connected = c->npolys == 1;
    c->site_inside = pw->site_in[k];
    c->area = pw->area[k];
    return rc ? MP_ENOMEM : MP_OK;
}
