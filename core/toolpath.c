/*
 * toolpath.c - the moves that print one zone of a cell (toolpath.h).
 */
#include "toolpath.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "geom.h"
#include "validate.h"

typedef struct ring {
    mp_pt *p;
    size_t n;
} ring;

typedef struct rings {
    ring *r;
    size_t n, cap;
} rings;

struct mp__toolpath_cell {
    double spacing;       /* mm: the rows' spacing */
    int swap;             /* odd layer: x and y exchanged (rows along y) */
    rings walls, fill;    /* in the (swapped) frame */
};

static mp_pt sw(mp_pt p, int swap)
{
    return swap ? (mp_pt){p.y, p.x} : p;
}

static int push_ring(rings *rs, mp_pt *p, size_t n)
{
    if (rs->n == rs->cap) {
        size_t cap = rs->cap ? 2 * rs->cap : 8;
        ring *r = realloc(rs->r, sizeof *r * cap);
        if (!r) return -1;
        rs->r = r, rs->cap = cap;
    }
    rs->r[rs->n++] = (ring){p, n};
    return 0;
}

static void rings_free(rings *rs)
{
    for (size_t k = 0; k < rs->n; k++) free(rs->r[k].p);
    free(rs->r);
    memset(rs, 0, sizeof *rs);
}

/* Polygons (n of them, one set, nonzero rule) on the grid of q mm from o,
 * into *g (owned: free its three arrays).  0, or -1 when memory runs out. */
static int to_grid(const mp_cell_poly *polys, size_t n, mp_pt o, double q, mp_geom_polys *g)
{
    size_t np = 0, nr = 0;
    for (size_t p = 0; p < n; p++)
        for (size_t r = 0; r < polys[p].nrings; r++) np += polys[p].rings[r].n, nr++;
    *g = (mp_geom_polys){malloc(sizeof(long long) * 2 * (np ? np : 1)), malloc(sizeof(size_t) * (nr + 1)), nr,
                         malloc(sizeof(size_t) * 2), 1};
    if (!g->xy || !g->ring_off || !g->poly_off) return -1;
    size_t k = 0, ri = 0;
    g->ring_off[0] = 0, g->poly_off[0] = 0, g->poly_off[1] = nr;
    for (size_t p = 0; p < n; p++)
        for (size_t r = 0; r < polys[p].nrings; r++) {
            for (size_t i = 0; i < polys[p].rings[r].n; i++, k++) {
                g->xy[2 * k] = llround((polys[p].rings[r].pts[i].x - o.x) / q);
                g->xy[2 * k + 1] = llround((polys[p].rings[r].pts[i].y - o.y) / q);
            }
            g->ring_off[++ri] = k;
        }
    return 0;
}

static void grid_free(mp_geom_polys *g)
{
    free(g->xy), free(g->ring_off), free(g->poly_off);
}

static int geom_rc(int g, const char *msg, mp_error *err)
{
    if (g == MP_GEOM_OK) return MP_OK;
    return g == MP_GEOM_ENOMEM ? mp__seterr(err, MP_ENOMEM, "out of memory laying a toolpath")
                               : mp__seterr(err, MP_EGEOM, "offsetting a cell for its toolpath: %s", msg);
}

/* poly grown by `grow` mm into the layer (lay: every cell and island of
 * it; NULL or grow 0: none), then offset by mm (< 0: inwards) on a grid of
 * q mm, its rings appended to out in the (swapped) frame.  MP_OK,
 * MP_ENOMEM or MP_EGEOM. */
static int offset_into(const mp_cell_poly *poly, const mp_geom_polys *lay, double grow, double mm, double q, int swap,
                       rings *out, mp_error *err)
{
    if (poly->nrings == 0 || poly->rings[0].n == 0) return MP_OK;
    mp_pt o = poly->rings[0].pts[0];
    mp_geom_polys in, big, cut, res;
    memset(&big, 0, sizeof big), memset(&cut, 0, sizeof cut), memset(&res, 0, sizeof res);
    char msg[160] = "";
    int rc = to_grid(poly, 1, o, q, &in) ? mp__seterr(err, MP_ENOMEM, "out of memory laying a toolpath") : MP_OK;
    const mp_geom_polys *from = &in;
    if (rc == MP_OK && lay && grow > 0) { /* (the layer's grid is the cell's: lay is in mm from 0, shifted here) */
        mp_geom_polys l2 = *lay;
        long long *xy = malloc(sizeof *xy * 2 * (lay->ring_off[lay->nrings] + 1));
        if (!xy) rc = mp__seterr(err, MP_ENOMEM, "out of memory laying a toolpath");
        for (size_t i = 0; rc == MP_OK && i < lay->ring_off[lay->nrings]; i++)
            xy[2 * i] = lay->xy[2 * i] - llround(o.x / q), xy[2 * i + 1] = lay->xy[2 * i + 1] - llround(o.y / q);
        l2.xy = xy;
        if (rc == MP_OK) rc = geom_rc(mp_geom_offset(&in, grow / q, &big, msg, sizeof msg), msg, err);
        if (rc == MP_OK) rc = geom_rc(mp_geom_boolean(&big, &l2, MP_GEOM_AND, &cut, msg, sizeof msg), msg, err);
        free(xy);
        from = &cut;
    }
    if (rc == MP_OK) rc = geom_rc(mp_geom_offset(from, mm / q, &res, msg, sizeof msg), msg, err);
    for (size_t r = 0; rc == MP_OK && r < res.nrings; r++) {
        size_t a = res.ring_off[r], m = res.ring_off[r + 1] - a;
        mp_pt *p = m >= 2 ? malloc(sizeof *p * m) : NULL;
        if (m < 2) continue;
        if (!p || push_ring(out, p, m)) {
            free(p);
            rc = mp__seterr(err, MP_ENOMEM, "out of memory laying a toolpath");
            break;
        }
        for (size_t i = 0; i < m; i++)
            p[i] = sw((mp_pt){o.x + (double)res.xy[2 * (a + i)] * q, o.y + (double)res.xy[2 * (a + i) + 1] * q}, swap);
    }
    grid_free(&in);
    mp_geom_polys_free(&big), mp_geom_polys_free(&cut), mp_geom_polys_free(&res);
    return rc;
}

int mp__toolpath_layer(const mp_result *r, mp_geom_polys *out)
{
    size_t n = 0, k = 0;
    for (int c = 0; c < r->robots; c++) n += r->cells[c].npolys + r->cells[c].nislands;
    mp_cell_poly *all = malloc(sizeof *all * (n ? n : 1));
    if (!all) return -1;
    for (int c = 0; c < r->robots; c++) {
        for (size_t q = 0; q < r->cells[c].npolys; q++) all[k++] = r->cells[c].polys[q];
        for (size_t i = 0; i < r->cells[c].nislands; i++) all[k++] = r->cells[c].islands[i].poly;
    }
    int rc = to_grid(all, n, (mp_pt){0, 0}, r->params.robot.line * MP_TOOLPATH_GRID, out);
    free(all);
    if (rc) grid_free(out), memset(out, 0, sizeof *out);
    return rc;
}

void mp__toolpath_layer_free(mp_geom_polys *g)
{
    grid_free(g);
    memset(g, 0, sizeof *g);
}

double mp__toolpath_spacing(const mp_robot *rb)
{
    return fmax(rb->line - rb->height * (1 - MP_PI / 4), rb->line / 10);
}

double mp__toolpath_inset(const mp_robot *rb, int k)
{
    double s = mp__toolpath_spacing(rb);
    if (k < rb->walls) return rb->line / 2 + k * s;
    return rb->walls ? rb->line / 2 + (rb->walls - 0.5) * s : 0;
}

static int cell_poly(mp__toolpath_cell *tc, const mp_robot *rb, const mp_cell_poly *poly, const mp_geom_polys *lay,
                     mp_error *err)
{
    double q = rb->line * MP_TOOLPATH_GRID, g = rb->seam_overlap / 2;
    int rc = MP_OK;
    for (int k = 0; k < rb->walls && rc == MP_OK; k++)
        rc = offset_into(poly, lay, g, -mp__toolpath_inset(rb, k), q, tc->swap, &tc->walls, err);
    if (rc == MP_OK) rc = offset_into(poly, lay, g, -mp__toolpath_inset(rb, rb->walls), q, tc->swap, &tc->fill, err);
    return rc;
}

int mp__toolpath_cell_create(const mp_robot *rb, const mp_cell *c, int layer, const mp_geom_polys *lay,
                             mp__toolpath_cell **out, mp_error *err)
{
    mp__toolpath_cell *tc = calloc(1, sizeof *tc);
    *out = NULL;
    if (!tc) return mp__seterr(err, MP_ENOMEM, "out of memory laying a toolpath");
    tc->spacing = mp__toolpath_spacing(rb) / rb->infill, tc->swap = layer % 2 != 0;
    int rc = MP_OK;
    for (size_t p = 0; p < c->npolys && rc == MP_OK; p++) rc = cell_poly(tc, rb, &c->polys[p], lay, err);
    for (size_t i = 0; i < c->nislands && rc == MP_OK; i++) rc = cell_poly(tc, rb, &c->islands[i].poly, lay, err);
    if (rc != MP_OK) {
        mp__toolpath_cell_free(tc);
        return rc;
    }
    *out = tc;
    return MP_OK;
}

void mp__toolpath_cell_free(mp__toolpath_cell *tc)
{
    if (!tc) return;
    rings_free(&tc->walls), rings_free(&tc->fill);
    free(tc);
}

/* ---- moves ---- */

static int add_move(mp__toolpath *t, mp_pt to, int print, int swap)
{
    to = sw(to, swap);
    if (t->started && to.x == t->at.x && to.y == t->at.y) return 0;
    if (t->n == t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 64;
        mp__move *m = realloc(t->m, sizeof *m * cap);
        if (!m) return -1;
        t->m = m, t->cap = cap;
    }
    double d = t->started ? mp__len(to.x - t->at.x, to.y - t->at.y) : 0;
    if (print) t->print_mm += d;
    else t->travel_mm += d;
    t->m[t->n++] = (mp__move){to, print};
    t->at = to, t->started = 1;
    return 0;
}

void mp__toolpath_free(mp__toolpath *t)
{
    free(t->m);
    memset(t, 0, sizeof *t);
}

/* ---- the zone ---- */

/* 1 when p is inside zone z (even-odd over all its rings). */
static int inside(const rings *z, mp_pt p)
{
    int in = 0;
    for (size_t r = 0; r < z->n; r++)
        for (size_t i = 0, j = z->r[r].n - 1; i < z->r[r].n; j = i++) {
            mp_pt a = z->r[r].p[i], b = z->r[r].p[j];
            if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y)) in = !in;
        }
    return in;
}

static int by_double(const void *a, const void *b)
{
    double p = *(const double *)a, q = *(const double *)b;
    return (p > q) - (p < q);
}

/* Segment p -> q cut by zone z's edges: the parameters of its pieces'
 * ends into ts (0 and 1 included, sorted); returns how many. */
static size_t cuts(const rings *z, mp_pt p, mp_pt q, double *ts, size_t cap)
{
    size_t n = 0;
    ts[n++] = 0;
    double dx = q.x - p.x, dy = q.y - p.y;
    for (size_t r = 0; r < z->n; r++)
        for (size_t i = 0, j = z->r[r].n - 1; i < z->r[r].n && n + 1 < cap; j = i++) {
            mp_pt a = z->r[r].p[j], b = z->r[r].p[i];
            double ex = b.x - a.x, ey = b.y - a.y, den = dx * ey - dy * ex;
            if (den == 0) continue;
            double t = ((a.x - p.x) * ey - (a.y - p.y) * ex) / den, u = ((a.x - p.x) * dy - (a.y - p.y) * dx) / den;
            if (t > 0 && t < 1 && u >= 0 && u <= 1) ts[n++] = t;
        }
    ts[n++] = 1;
    qsort(ts, n, sizeof *ts, by_double);
    return n;
}

static mp_pt lerp(mp_pt p, mp_pt q, double t)
{
    return (mp_pt){p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t};
}

/* The wall loops' pieces inside z, each printed from its start. */
static int walls_in(const mp__toolpath_cell *tc, const rings *z, mp__toolpath *t, double *ts, size_t cap)
{
    for (size_t w = 0; w < tc->walls.n; w++) {
        const ring *l = &tc->walls.r[w];
        int on = 0; /* printing a piece */
        for (size_t i = 0; i < l->n; i++) {
            mp_pt p = l->p[i], q = l->p[(i + 1) % l->n];
            size_t n = cuts(z, p, q, ts, cap);
            for (size_t k = 0; k + 1 < n; k++) {
                if (ts[k + 1] - ts[k] <= 0) continue;
                int in = inside(z, lerp(p, q, (ts[k] + ts[k + 1]) / 2));
                if (in && !on && add_move(t, lerp(p, q, ts[k]), 0, tc->swap)) return -1;
                if (in && add_move(t, lerp(p, q, ts[k + 1]), 1, tc->swap)) return -1;
                on = in;
            }
        }
    }
    return 0;
}

typedef struct span {
    long row;
    double a, b; /* x from a to b */
} span;

/* The x's where ring set rs crosses the row y (half-open at vertices),
 * sorted, into xs; returns how many (even). */
static size_t crossings(const rings *rs, double y, double *xs, size_t cap)
{
    size_t n = 0;
    for (size_t r = 0; r < rs->n; r++)
        for (size_t i = 0, j = rs->r[r].n - 1; i < rs->r[r].n && n < cap; j = i++) {
            mp_pt a = rs->r[r].p[i], b = rs->r[r].p[j];
            if ((a.y > y) != (b.y > y)) xs[n++] = a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y);
        }
    qsort(xs, n, sizeof *xs, by_double);
    return n & ~(size_t)1;
}

static int push_span(span **sp, size_t *n, size_t *cap, span x)
{
    if (*n == *cap) {
        size_t c2 = *cap ? 2 * *cap : 64;
        span *s = realloc(*sp, sizeof *s * c2);
        if (!s) return -1;
        *sp = s, *cap = c2;
    }
    (*sp)[(*n)++] = x;
    return 0;
}

/* Row j's spans: the fill's intervals, cut by the zone's (z NULL: the
 * whole fill), appended. */
static int row_spans(const mp__toolpath_cell *tc, const rings *z, long j, span **sp, size_t *n, size_t *cap, double *xa,
                     double *xb, size_t xcap)
{
    double y = ((double)j + 0.5) * tc->spacing;
    size_t na = crossings(&tc->fill, y, xa, xcap), nb = z ? crossings(z, y, xb, xcap) : 2;
    if (!z) xb[0] = -HUGE_VAL, xb[1] = HUGE_VAL;
    for (size_t i = 0, k = 0; i < na && k < nb;) {
        double a = fmax(xa[i], xb[k]), b = fmin(xa[i + 1], xb[k + 1]);
        if (b - a > 1e-9 && push_span(sp, n, cap, (span){j, a, b})) return -1;
        if (xa[i + 1] < xb[k + 1]) i += 2;
        else k += 2;
    }
    return 0;
}

/* The rows' spans linked into zig-zags: from the lowest unused span, on to
 * an unused span of the next row that overlaps it, printing the link when
 * it is within two spacings. */
static int link_rows(const mp__toolpath_cell *tc, span *s, size_t n, mp__toolpath *t)
{
    char *used = calloc(n ? n : 1, 1);
    if (!used) return -1;
    for (size_t first = 0; first < n; first++) {
        if (used[first]) continue;
        size_t c = first;
        int rightward = 1;
        for (;;) {
            used[c] = 1;
            mp_pt a = {rightward ? s[c].a : s[c].b, ((double)s[c].row + 0.5) * tc->spacing};
            mp_pt b = {rightward ? s[c].b : s[c].a, a.y};
            int link = t->started && mp__len(a.x - sw(t->at, tc->swap).x, a.y - sw(t->at, tc->swap).y) <= 2 * tc->spacing;
            if (add_move(t, a, link && c != first, tc->swap) || add_move(t, b, 1, tc->swap)) {
                free(used);
                return -1;
            }
            size_t next = SIZE_MAX;
            for (size_t k = c + 1; k < n && s[k].row <= s[c].row + 1; k++)
                if (!used[k] && s[k].row == s[c].row + 1 && s[k].a < s[c].b && s[k].b > s[c].a) {
                    next = k;
                    if (rightward) continue; /* (going left next: the rightmost overlap) */
                    break;
                }
            if (next == SIZE_MAX) break;
            c = next, rightward = !rightward;
        }
    }
    free(used);
    return 0;
}

/* The rows inside zone z (NULL: all of the fill), linked. */
static int rows_in(const mp__toolpath_cell *tc, const rings *z, mp__toolpath *t)
{
    const rings *bound = z ? z : &tc->fill;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    size_t edges = 0;
    for (size_t r = 0; r < bound->n; r++)
        for (size_t i = 0; i < bound->r[r].n; i++) lo = fmin(lo, bound->r[r].p[i].y), hi = fmax(hi, bound->r[r].p[i].y);
    for (size_t r = 0; z && r < z->n; r++) edges += z->r[r].n;
    for (size_t r = 0; r < tc->fill.n; r++) edges += tc->fill.r[r].n;
    if (!(lo < hi) || tc->fill.n == 0) return 0;
    double *xa = malloc(sizeof *xa * (edges + 2)), *xb = malloc(sizeof *xb * (edges + 2));
    span *s = NULL;
    size_t n = 0, cap = 0;
    int rc = xa && xb ? 0 : -1;
    for (long j = (long)floor(lo / tc->spacing - 0.5); rc == 0 && ((double)j + 0.5) * tc->spacing < hi; j++)
        rc = row_spans(tc, z, j, &s, &n, &cap, xa, xb, edges + 2);
    if (rc == 0) rc = link_rows(tc, s, n, t);
    free(xa), free(xb), free(s);
    return rc;
}

int mp__toolpath_zone(const mp__toolpath_cell *tc, const mp_cell_poly *zone, size_t npolys, mp__toolpath *t, mp_error *err)
{
    rings z = {0};
    size_t edges = 0;
    int rc = 0;
    for (size_t p = 0; p < npolys && rc == 0; p++)
        for (size_t r = 0; r < zone[p].nrings && rc == 0; r++) {
            size_t n = zone[p].rings[r].n;
            mp_pt *q = n >= 3 ? malloc(sizeof *q * n) : NULL;
            if (n < 3) continue;
            if (!q || push_ring(&z, q, n)) {
                free(q);
                rc = -1;
                break;
            }
            for (size_t i = 0; i < n; i++) q[i] = sw(zone[p].rings[r].pts[i], tc->swap);
            edges += n;
        }
    double *ts = rc == 0 ? malloc(sizeof *ts * (edges + 2)) : NULL;
    if (rc == 0 && !ts) rc = -1;
    if (rc == 0) rc = walls_in(tc, &z, t, ts, edges + 2);
    if (rc == 0) rc = rows_in(tc, &z, t);
    free(ts);
    rings_free(&z);
    return rc ? mp__seterr(err, MP_ENOMEM, "out of memory laying a toolpath") : MP_OK;
}

int mp__toolpath_whole(const mp__toolpath_cell *tc, mp__toolpath *t, mp_error *err)
{
    int rc = 0;
    for (size_t w = 0; rc == 0 && w < tc->walls.n; w++) {
        const ring *l = &tc->walls.r[w];
        rc = add_move(t, l->p[0], 0, tc->swap);
        for (size_t i = 1; rc == 0 && i <= l->n; i++) rc = add_move(t, l->p[i % l->n], 1, tc->swap);
    }
    if (rc == 0) rc = rows_in(tc, NULL, t);
    return rc ? mp__seterr(err, MP_ENOMEM, "out of memory laying a toolpath") : MP_OK;
}
