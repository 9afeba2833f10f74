/*
 * bindex.c - uniform grid over the layer's bounding box (bindex.h).
 *
 * The grid has about one cell per edge; each cell lists the edges that pass
 * through it (compressed rows: cell_off / cell_seg).  Edge i runs from
 * pts[i] to the next point of its ring, nxt[i].
 */
#include "bindex.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct mp__bindex {
    const mp__layer *l;
    size_t *nxt;      /* index of the second endpoint of edge i */
    size_t *ring;     /* ring of edge i */
    size_t nseg;
    double x0, y0, h; /* grid origin and cell size, mm */
    int nx, ny;
    size_t *cell_off; /* nx*ny + 1 */
    size_t *cell_seg;
};

static mp_pt A(const mp__bindex *b, size_t i) { return b->l->pts[i]; }
static mp_pt B(const mp__bindex *b, size_t i) { return b->l->pts[b->nxt[i]]; }

static int col_of(const mp__bindex *b, double x)
{
    double c = floor((x - b->x0) / b->h);
    return !(c >= 0) ? 0 : c >= b->nx ? b->nx - 1 : (int)c; /* NaN -> 0 */
}

static int row_of(const mp__bindex *b, double y)
{
    double r = floor((y - b->y0) / b->h);
    return !(r >= 0) ? 0 : r >= b->ny ? b->ny - 1 : (int)r;
}

/* Does edge i pass through cell (cx, cy)?  Conservative (a margin of a
 * millionth of a cell), which only costs an extra test later. */
static int seg_in_cell(const mp__bindex *b, size_t i, int cx, int cy)
{
    mp_pt p = A(b, i), q = B(b, i);
    double e = b->h * 1e-6;
    double xs[2] = {b->x0 + cx * b->h - e, b->x0 + (cx + 1) * b->h + e};
    double ys[2] = {b->y0 + cy * b->h - e, b->y0 + (cy + 1) * b->h + e};
    int pos = 0, neg = 0;
    for (int k = 0; k < 4; k++) {
        double s = (q.x - p.x) * (ys[k >> 1] - p.y) - (q.y - p.y) * (xs[k & 1] - p.x);
        pos |= s >= 0;
        neg |= s <= 0;
    }
    return pos && neg;
}

/* Calls visit for each cell of edge i; pass 0 counts, pass 1 fills. */
static void place_seg(mp__bindex *b, size_t i, size_t *fill)
{
    mp_pt p = A(b, i), q = B(b, i);
    int c0 = col_of(b, fmin(p.x, q.x)), c1 = col_of(b, fmax(p.x, q.x));
    int r0 = row_of(b, fmin(p.y, q.y)), r1 = row_of(b, fmax(p.y, q.y));
    for (int r = r0; r <= r1; r++) {
        for (int c = c0; c <= c1; c++) {
            if ((c1 > c0 || r1 > r0) && !seg_in_cell(b, i, c, r)) continue;
            size_t cell = (size_t)r * b->nx + c;
            if (fill)
                b->cell_seg[fill[cell]++] = i;
            else
                b->cell_off[cell + 1]++;
        }
    }
}

int mp__bindex_build(const mp__layer *l, mp__bindex **out)
{
    mp__bindex *b = calloc(1, sizeof *b);
    *out = NULL;
    if (!b) return MP_ENOMEM;
    b->l = l;
    b->nseg = l->npts;
    b->nxt = malloc(sizeof *b->nxt * b->nseg);
    b->ring = malloc(sizeof *b->ring * b->nseg);
    if (!b->nxt || !b->ring) goto fail;
    for (size_t k = 0; k < l->nrings; k++)
        for (size_t i = l->ring_off[k]; i < l->ring_off[k + 1]; i++) {
            b->nxt[i] = i + 1 < l->ring_off[k + 1] ? i + 1 : l->ring_off[k];
            b->ring[i] = k;
        }
    double w = l->bbox[2] - l->bbox[0], hgt = l->bbox[3] - l->bbox[1];
    b->h = sqrt(fmax(w * hgt, 1e-300) / (double)b->nseg);
    b->h = fmax(b->h, fmax(w, hgt) / 1024.0);
    b->h = fmax(b->h, 1e-9 * fmax(w, hgt));
    b->x0 = l->bbox[0];
    b->y0 = l->bbox[1];
    b->nx = (int)fmin(1024, floor(w / b->h) + 1);
    b->ny = (int)fmin(1024, floor(hgt / b->h) + 1);
    size_t ncell = (size_t)b->nx * b->ny;
    b->cell_off = calloc(ncell + 1, sizeof *b->cell_off);
    size_t *fill = malloc(sizeof *fill * ncell);
    if (!b->cell_off || !fill) {
        free(fill);
        goto fail;
    }
    for (size_t i = 0; i < b->nseg; i++) place_seg(b, i, NULL);
    for (size_t c = 0; c < ncell; c++) b->cell_off[c + 1] += b->cell_off[c];
    b->cell_seg = malloc(sizeof *b->cell_seg * (b->cell_off[ncell] + 1));
    if (!b->cell_seg) {
        free(fill);
        goto fail;
    }
    for (size_t c = 0; c < ncell; c++) fill[c] = b->cell_off[c];
    for (size_t i = 0; i < b->nseg; i++) place_seg(b, i, fill);
    free(fill);
    *out = b;
    return MP_OK;
fail:
    mp__bindex_free(b);
    return MP_ENOMEM;
}

void mp__bindex_free(mp__bindex *b)
{
    if (!b) return;
    free(b->nxt);
    free(b->ring);
    free(b->cell_off);
    free(b->cell_seg);
    free(b);
}

static double seg_dist2(mp_pt p, mp_pt a, mp_pt q)
{
    double dx = q.x - a.x, dy = q.y - a.y, L = dx * dx + dy * dy;
    double t = L > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / L : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y;
    return ex * ex + ey * ey;
}

double mp__bindex_dist(const mp__bindex *b, mp_pt p)
{
    double best = DBL_MAX;
    int inside = p.x >= b->x0 && p.y >= b->y0 && p.x <= b->x0 + b->nx * b->h && p.y <= b->y0 + b->ny * b->h;
    if (!inside) {
        for (size_t i = 0; i < b->nseg; i++) best = fmin(best, seg_dist2(p, A(b, i), B(b, i)));
        return sqrt(best);
    }
    int cx = col_of(b, p.x), cy = row_of(b, p.y);
    int kmax = b->nx > b->ny ? b->nx : b->ny;
    for (int k = 0; k <= kmax; k++) {
        for (int r = cy - k; r <= cy + k; r++) {
            if (r < 0 || r >= b->ny) continue;
            int step = (r == cy - k || r == cy + k) ? 1 : 2 * k;
            for (int c = cx - k; c <= cx + k; c += step) {
                if (c < 0 || c >= b->nx) continue;
                size_t cell = (size_t)r * b->nx + c;
                for (size_t j = b->cell_off[cell]; j < b->cell_off[cell + 1]; j++) {
                    size_t i = b->cell_seg[j];
                    best = fmin(best, seg_dist2(p, A(b, i), B(b, i)));
                }
            }
        }
        double reach = k * b->h;
        if (best <= reach * reach) break;
    }
    return sqrt(best);
}

int mp__bindex_inside(const mp__bindex *b, mp_pt p)
{
    const mp__layer *l = b->l;
    if (p.x < l->bbox[0] || p.x > l->bbox[2] || p.y < l->bbox[1] || p.y > l->bbox[3]) return 0;
    int r = row_of(b, p.y), in = 0;
    for (int c = col_of(b, p.x); c < b->nx; c++) {
        size_t cell = (size_t)r * b->nx + c;
        for (size_t j = b->cell_off[cell]; j < b->cell_off[cell + 1]; j++) {
            size_t i = b->cell_seg[j];
            mp_pt a = A(b, i), q = B(b, i);
            if ((a.y > p.y) == (q.y > p.y)) continue;
            double x = a.x + (p.y - a.y) * (q.x - a.x) / (q.y - a.y);
            x = fmin(fmax(x, fmin(a.x, q.x)), fmax(a.x, q.x));
            /* Count each crossing once: in the cell that holds it. */
            if (x > p.x && col_of(b, x) == c) in = !in;
        }
    }
    return in;
}

static int touches(mp_pt a, mp_pt b, mp_pt c, mp_pt d)
{
    double d1 = mp__orient(c, d, a), d2 = mp__orient(c, d, b), d3 = mp__orient(a, b, c), d4 = mp__orient(a, b, d);
    if (((d1 > 0 && d2 > 0) || (d1 < 0 && d2 < 0)) || ((d3 > 0 && d4 > 0) || (d3 < 0 && d4 < 0))) return 0;
    if (d1 == 0 && d2 == 0) /* collinear: do the boxes overlap? */
        return fmax(fmin(a.x, b.x), fmin(c.x, d.x)) <= fmin(fmax(a.x, b.x), fmax(c.x, d.x)) &&
               fmax(fmin(a.y, b.y), fmin(c.y, d.y)) <= fmin(fmax(a.y, b.y), fmax(c.y, d.y));
    return 1;
}

int mp__bindex_hits(const mp__bindex *b, mp_pt p, mp_pt q)
{
    int c0 = col_of(b, fmin(p.x, q.x)), c1 = col_of(b, fmax(p.x, q.x));
    int r0 = row_of(b, fmin(p.y, q.y)), r1 = row_of(b, fmax(p.y, q.y));
    for (int r = r0; r <= r1; r++) {
        for (int c = c0; c <= c1; c++) {
            size_t cell = (size_t)r * b->nx + c;
            for (size_t j = b->cell_off[cell]; j < b->cell_off[cell + 1]; j++) {
                size_t i = b->cell_seg[j];
                if (touches(p, q, A(b, i), B(b, i))) return 1;
            }
        }
    }
    return 0;
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

size_t mp__bindex_entries(const mp__bindex *b)
{
    return b->cell_off[(size_t)b->nx * b->ny];
}

/* Nearest point to c on edges e0, e0+1, ... (n of them, cyclic in ring k);
 * returns its squared distance. */
static double run_near(const mp__bindex *b, size_t k, size_t e0, size_t n, mp_pt c, mp_pt *near)
{
    size_t off = b->l->ring_off[k], m = b->l->ring_off[k + 1] - off;
    double best = DBL_MAX;
    for (size_t j = 0; j < n; j++) {
        size_t i = off + (e0 - off + j) % m;
        mp_pt p = A(b, i), q = B(b, i);
        double dx = q.x - p.x, dy = q.y - p.y, L = dx * dx + dy * dy;
        double t = L > 0 ? ((c.x - p.x) * dx + (c.y - p.y) * dy) / L : 0;
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        mp_pt x = {p.x + t * dx, p.y + t * dy};
        if (t == 1) x = q;
        double d = (x.x - c.x) * (x.x - c.x) + (x.y - c.y) * (x.y - c.y);
        if (d < best) best = d, *near = x;
    }
    return best;
}

double mp__bindex_piece_near(const mp__bindex *b, const mp__piece *pc, mp_pt c, mp_pt *near)
{
    return sqrt(run_near(b, pc->ring, pc->e0, pc->n, c, near));
}

static int in_run(const mp__bindex *b, const mp__piece *pc, size_t x)
{
    size_t off = b->l->ring_off[pc->ring], m = b->l->ring_off[pc->ring + 1] - off;
    return b->ring[x] == pc->ring && (x - off + m - (pc->e0 - off)) % m < pc->n;
}

size_t mp__bindex_pieces(const mp__bindex *b, mp_pt c, double R, const size_t *at, size_t nat, mp__piece *out,
                         size_t cap, size_t *scratch)
{
    int c0 = col_of(b, c.x - R), c1 = col_of(b, c.x + R), r0 = row_of(b, c.y - R), r1 = row_of(b, c.y + R);
    size_t n = 0, u = 0, *e = scratch;
    for (int r = r0; r <= r1; r++)
        for (int k = c0; k <= c1; k++) {
            size_t cell = (size_t)r * b->nx + k;
            for (size_t j = b->cell_off[cell]; j < b->cell_off[cell + 1]; j++) e[n++] = b->cell_seg[j];
        }
    qsort(e, n, sizeof *e, cmp_size);
    double R2 = R * R;
    for (size_t i = 0; i < n; i++) { /* unique edges that meet the disk, ascending */
        if (u > 0 && e[u - 1] == e[i]) continue;
        mp_pt p = A(b, e[i]), q = B(b, e[i]);
        double dp = (p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y);
        double dq = (q.x - c.x) * (q.x - c.x) + (q.y - c.y) * (q.y - c.y);
        if (dp <= R2 || dq <= R2 || seg_dist2(c, p, q) <= R2) e[u++] = e[i];
    }
    /* A piece starts on an edge whose first point is outside the disk and
     * runs on through the following edges while they meet it.  Within a
     * ring, a run that starts at the ring's first edge from an inside point
     * continues the ring's last run. */
    size_t np = 0;
    for (size_t i = 0; i < u;) {
        size_t k = b->ring[e[i]], off = b->l->ring_off[k], m = b->l->ring_off[k + 1] - off, j = i, first = np;
        for (; j < u && b->ring[e[j]] == k; j++) {
            mp_pt p = A(b, e[j]);
            int out_pt = (p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y) > R2;
            if (j == i || out_pt || e[j] != e[j - 1] + 1) {
                if (np < cap) out[np] = (mp__piece){k, e[j], 0, {0, 0}, 0, 0};
                np++;
            }
            if (np - 1 < cap) out[np - 1].n++;
        }
        size_t last = np - 1;
        if (np > first + 1 && last < cap && out[first].e0 == off && out[last].e0 + out[last].n == off + m) {
            mp_pt p = A(b, off);
            if ((p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y) <= R2) { /* wraps: join */
                out[last].n += out[first].n;
                out[first] = out[last];
                np--;
            }
        }
        i = j;
    }
    for (size_t k = 0; k < np && k < cap; k++) {
        mp__piece *pc = &out[k];
        pc->d = sqrt(run_near(b, pc->ring, pc->e0, pc->n, c, &pc->near));
        for (size_t q = 0; q < nat && !pc->held; q++) pc->held = in_run(b, pc, at[q]);
    }
    return np;
}


/* Calls fn for the edges listed in grid cell (cx, cy), if there is one. */
static void visit(const mp__bindex *b, int cx, int cy, void (*fn)(void *user, size_t edge, mp_pt a, mp_pt c),
                  void *user)
{
    if (cx < 0 || cy < 0 || cx >= b->nx || cy >= b->ny) return;
    size_t cell = (size_t)cy * b->nx + cx;
    for (size_t j = b->cell_off[cell]; j < b->cell_off[cell + 1]; j++) {
        size_t i = b->cell_seg[j];
        fn(user, i, A(b, i), B(b, i));
    }
}

void mp__bindex_along(const mp__bindex *b, mp_pt p, mp_pt q, void (*fn)(void *user, size_t edge, mp_pt a, mp_pt c),
                      void *user)
{
    /* Clip pq to the grid's box (Liang-Barsky), then walk the cells it
     * passes through (Amanatides-Woo). */
    double x0 = b->x0, y0 = b->y0, x1 = b->x0 + b->nx * b->h, y1 = b->y0 + b->ny * b->h;
    double dx = q.x - p.x, dy = q.y - p.y, t0 = 0, t1 = 1;
    if (!isfinite(dx) || !isfinite(dy)) return; /* a Voronoi vertex at infinity: far from any edge */
    const double P[4] = {-dx, dx, -dy, dy}, Q[4] = {p.x - x0, x1 - p.x, p.y - y0, y1 - p.y};
    for (int k = 0; k < 4; k++) {
        if (P[k] == 0) {
            if (Q[k] < 0) return;
            continue;
        }
        double r = Q[k] / P[k];
        if (P[k] < 0 && r > t0) t0 = r;
        if (P[k] > 0 && r < t1) t1 = r;
    }
    if (t0 > t1) return;
    mp_pt a = {p.x + t0 * dx, p.y + t0 * dy};
    int cx = col_of(b, a.x), cy = row_of(b, a.y);
    int ex = col_of(b, p.x + t1 * dx), ey = row_of(b, p.y + t1 * dy);
    int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
    double tdx = dx != 0 ? b->h / fabs(dx) : HUGE_VAL, tdy = dy != 0 ? b->h / fabs(dy) : HUGE_VAL;
    double nxb = b->x0 + (cx + (dx > 0)) * b->h, nyb = b->y0 + (cy + (dy > 0)) * b->h;
    double tmx = dx != 0 ? (nxb - p.x) / dx : HUGE_VAL, tmy = dy != 0 ? (nyb - p.y) / dy : HUGE_VAL;
    double tie = 1e-9 * fmin(tdx, tdy); /* through a grid corner (or a hair from it): all four cells */
    for (int guard = 2 * (b->nx + b->ny) + 4; guard-- > 0;) {
        visit(b, cx, cy, fn, user);
        if (cx == ex && cy == ey) break;
        if (fabs(tmx - tmy) <= tie) {
            if (fmin(tmx, tmy) > t1) break;
            visit(b, cx + sx, cy, fn, user);
            visit(b, cx, cy + sy, fn, user);
            cx += sx, tmx += tdx, cy += sy, tmy += tdy;
        } else if (tmx < tmy) {
            if (tmx > t1) break;
            cx += sx, tmx += tdx;
        } else {
            if (tmy > t1) break;
            cy += sy, tmy += tdy;
        }
        if (cx < 0 || cy < 0 || cx >= b->nx || cy >= b->ny) break;
    }
}

size_t mp__bindex_ring_of(const mp__bindex *b, size_t edge)
{
    return b->ring[edge];
}

size_t mp__bindex_next(const mp__bindex *b, size_t edge)
{
    return b->nxt[edge];
}
