/*
 * robot.c - a cell's reach, toolpath and print time (robot.h).
 */
#include "robot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"
#include "geom.h"
#include "validate.h"

/* The pieces printed so far: lengths and where the nozzle is. */
typedef struct cost {
    double print, travel;
    mp_pt at;
    int started;
} cost;

static void move_to(cost *c, mp_pt p)
{
    if (c->started) c->travel += mp__len(p.x - c->at.x, p.y - c->at.y);
    c->started = 1;
    c->at = p;
}

/* A polygon on the offset grid: (x - o.x) / q, (y - o.y) / q. */
typedef struct grid {
    mp_pt o;
    double q;
} grid;

static int to_grid(const mp_cell_poly *poly, const grid *g, mp_geom_polys *out)
{
    size_t n = 0;
    for (size_t r = 0; r < poly->nrings; r++) n += poly->rings[r].n;
    memset(out, 0, sizeof *out);
    out->xy = malloc(sizeof *out->xy * 2 * (n ? n : 1));
    out->ring_off = malloc(sizeof *out->ring_off * (poly->nrings + 1));
    out->poly_off = malloc(sizeof *out->poly_off * 2);
    if (!out->xy || !out->ring_off || !out->poly_off) return -1;
    size_t k = 0;
    out->ring_off[0] = 0;
    for (size_t r = 0; r < poly->nrings; r++) {
        for (size_t i = 0; i < poly->rings[r].n; i++, k++) {
            out->xy[2 * k] = llround((poly->rings[r].pts[i].x - g->o.x) / g->q);
            out->xy[2 * k + 1] = llround((poly->rings[r].pts[i].y - g->o.y) / g->q);
        }
        out->ring_off[r + 1] = k;
    }
    out->nrings = poly->nrings;
    out->poly_off[0] = 0, out->poly_off[1] = poly->nrings;
    out->npolys = 1;
    return 0;
}

static mp_pt at_mm(const mp_geom_polys *p, size_t i, const grid *g)
{
    return (mp_pt){g->o.x + (double)p->xy[2 * i] * g->q, g->o.y + (double)p->xy[2 * i + 1] * g->q};
}

static int offset(const mp_geom_polys *in, double mm, const grid *g, mp_geom_polys *out, mp_error *err)
{
    char msg[200] = "";
    int rc = mp_geom_offset(in, mm / g->q, out, msg, sizeof msg);
    if (rc == MP_GEOM_OK) return MP_OK;
    return rc == MP_GEOM_ENOMEM ? mp__seterr(err, MP_ENOMEM, "out of memory offsetting a cell")
                                : mp__seterr(err, MP_EGEOM, "offsetting a cell for its walls: %s", msg);
}

/* The walls: one loop per ring of each inward offset. */
static int walls(const mp_robot *rb, const mp_geom_polys *poly, const grid *g, cost *c, mp_error *err)
{
    for (int k = 0; k < rb->walls; k++) {
        mp_geom_polys o;
        int rc = offset(poly, -(k + 0.5) * rb->line, g, &o, err);
        if (rc != MP_OK) return rc;
        for (size_t r = 0; r < o.nrings; r++) {
            size_t a = o.ring_off[r], b = o.ring_off[r + 1];
            if (b - a < 2) continue;
            move_to(c, at_mm(&o, a, g));
            for (size_t i = a; i < b; i++) {
                mp_pt p = at_mm(&o, i, g), q = at_mm(&o, i + 1 < b ? i + 1 : a, g);
                c->print += mp__len(q.x - p.x, q.y - p.y);
            }
        }
        mp_geom_polys_free(&o);
    }
    return MP_OK;
}

typedef struct edge {
    double ylo, yhi, x0, dxdy; /* x at ylo, and its slope */
} edge;

static int by_ylo(const void *a, const void *b)
{
    const edge *p = a, *q = b;
    return (p->ylo > q->ylo) - (p->ylo < q->ylo);
}

static int by_x(const void *a, const void *b)
{
    double p = *(const double *)a, q = *(const double *)b;
    return (p > q) - (p < q);
}

/* The edges of o (not horizontal), sorted by their lower end. */
static edge *edges_of(const mp_geom_polys *o, const grid *g, size_t *n)
{
    edge *e = malloc(sizeof *e * (o->ring_off[o->nrings] + 1));
    *n = 0;
    for (size_t r = 0; e && r < o->nrings; r++)
        for (size_t i = o->ring_off[r], b = o->ring_off[r + 1]; i < b; i++) {
            mp_pt p = at_mm(o, i, g), q = at_mm(o, i + 1 < b ? i + 1 : o->ring_off[r], g);
            if (p.y == q.y) continue;
            if (p.y > q.y) {
                mp_pt t = p;
                p = q, q = t;
            }
            e[(*n)++] = (edge){p.y, q.y, p.x, (q.x - p.x) / (q.y - p.y)};
        }
    if (e && *n) qsort(e, *n, sizeof *e, by_ylo);
    return e;
}

/* The infill rows across o: a sweep over its edges, row by row. */
static int rows(const mp_robot *rb, const mp_geom_polys *o, const grid *g, cost *c)
{
    size_t ne, na = 0, next = 0;
    edge *e = edges_of(o, g, &ne);
    size_t *act = malloc(sizeof *act * (ne ? ne : 1));
    double *xs = malloc(sizeof *xs * (ne ? ne : 1));
    if (!e || !act || !xs) {
        free(e), free(act), free(xs);
        return -1;
    }
    double lo = HUGE_VAL, hi = -HUGE_VAL, s = rb->line / rb->infill;
    for (size_t k = 0; k < ne; k++) lo = fmin(lo, e[k].ylo), hi = fmax(hi, e[k].yhi);
    double want = ne ? ceil((hi - lo) / s - 0.5) : 0, n = fmin(want, MP_ROBOT_ROWS), step = n < want ? (hi - lo) / n : s;
    double weight = n < want ? want / n : 1, print = 0, travel = c->travel;
    for (size_t j = 0; j < (size_t)n; j++) {
        double y = lo + ((double)j + 0.5) * step;
        while (next < ne && e[next].ylo <= y) act[na++] = next++;
        size_t nx = 0, keep = 0;
        for (size_t a = 0; a < na; a++) {
            const edge *d = &e[act[a]];
            if (d->yhi <= y) continue;
            act[keep++] = act[a];
            xs[nx++] = d->x0 + (y - d->ylo) * d->dxdy;
        }
        na = keep;
        qsort(xs, nx, sizeof *xs, by_x);
        nx &= ~(size_t)1; /* (closed rings cross a row an even number of times) */
        for (size_t q = 0; q + 1 < nx; q += 2) {
            size_t i = j % 2 ? nx - 2 - q : q; /* odd rows right to left */
            mp_pt from = {j % 2 ? xs[i + 1] : xs[i], y}, to = {j % 2 ? xs[i] : xs[i + 1], y};
            move_to(c, from);
            print += to.x > from.x ? to.x - from.x : from.x - to.x;
            c->at = to;
        }
    }
    c->print += print * weight;
    c->travel = travel + (c->travel - travel) * weight;
    free(e), free(act), free(xs);
    return 0;
}

/* Walls and infill of one polygon, continuing c. */
static int poly_cost(const mp_robot *rb, const mp_cell_poly *poly, cost *c, mp_error *err)
{
    if (poly->nrings == 0 || poly->rings[0].n == 0) return MP_OK;
    grid g = {poly->rings[0].pts[0], rb->line * MP_ROBOT_GRID};
    mp_geom_polys in, fill;
    memset(&fill, 0, sizeof fill);
    int rc = to_grid(poly, &g, &in) ? mp__seterr(err, MP_ENOMEM, "out of memory measuring a toolpath") : MP_OK;
    if (rc == MP_OK) rc = walls(rb, &in, &g, c, err);
    if (rc == MP_OK) rc = offset(&in, -rb->walls * rb->line, &g, &fill, err);
    if (rc == MP_OK && rows(rb, &fill, &g, c)) rc = mp__seterr(err, MP_ENOMEM, "out of memory measuring a toolpath");
    free(in.xy), free(in.ring_off), free(in.poly_off); /* (ours: mp_geom_polys_free frees Clipper's) */
    mp_geom_polys_free(&fill);
    return rc;
}

static double far_from(const mp_cell_poly *poly, mp_pt o)
{
    double d = 0;
    for (size_t r = 0; r < poly->nrings; r++)
        for (size_t i = 0; i < poly->rings[r].n; i++)
            d = fmax(d, mp__len(poly->rings[r].pts[i].x - o.x, poly->rings[r].pts[i].y - o.y));
    return d;
}

int mp__robot_cell(const mp_robot *rb, mp_cell *c, mp_error *err)
{
    cost k = {0, 0, {0, 0}, 0};
    c->reach_mm = 0;
    int rc = MP_OK;
    for (size_t p = 0; p < c->npolys && rc == MP_OK; p++) {
        c->reach_mm = fmax(c->reach_mm, far_from(&c->polys[p], c->from));
        rc = poly_cost(rb, &c->polys[p], &k, err);
    }
    for (size_t i = 0; i < c->nislands && rc == MP_OK; i++) {
        c->reach_mm = fmax(c->reach_mm, far_from(&c->islands[i].poly, c->from));
        rc = poly_cost(rb, &c->islands[i].poly, &k, err);
    }
    c->toolpath_mm = k.print;
    c->travel_mm = k.travel;
    c->time_s = k.print / rb->speed + k.travel / rb->travel;
    return rc;
}
