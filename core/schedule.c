/*
 * schedule.c - a layer's zones and their times (schedule.h).
 */
#include "schedule.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cells.h"
#include "errors.h"
#include "geom.h"
#include "milp.h"
#include "toolpath.h"

typedef struct zone {
    mp_geom_polys g;  /* grid units */
    double x0, y0, x1, y1; /* its box, mm */
    double area;      /* mm^2 */
} zone;

static void zone_free(zone *z)
{
    mp_geom_polys_free(&z->g);
}

/* The box and area of z's polygons (rings signed: holes subtract). */
static void measure(zone *z)
{
    const double q = MP_SCHEDULE_GRID;
    z->x0 = z->y0 = HUGE_VAL, z->x1 = z->y1 = -HUGE_VAL, z->area = 0;
    for (size_t r = 0; r < z->g.nrings; r++) {
        double a = 0;
        for (size_t i = z->g.ring_off[r], e = z->g.ring_off[r + 1]; i < e; i++) {
            size_t j = i + 1 < e ? i + 1 : z->g.ring_off[r];
            double x = (double)z->g.xy[2 * i] * q, y = (double)z->g.xy[2 * i + 1] * q;
            a += x * ((double)z->g.xy[2 * j + 1] * q) - ((double)z->g.xy[2 * j] * q) * y;
            z->x0 = fmin(z->x0, x), z->y0 = fmin(z->y0, y), z->x1 = fmax(z->x1, x), z->y1 = fmax(z->y1, y);
        }
        z->area += a / 2;
    }
}

/* A cell (and its islands) on the grid.  0, or -1 when memory runs out. */
static int cell_zone(const mp_cell *c, zone *z)
{
    size_t np = 0, nr = 0;
    memset(z, 0, sizeof *z);
    for (size_t k = 0; k < c->npolys + c->nislands; k++) {
        const mp_cell_poly *p = k < c->npolys ? &c->polys[k] : &c->islands[k - c->npolys].poly;
        for (size_t r = 0; r < p->nrings; r++) np += p->rings[r].n, nr++;
    }
    z->g.xy = malloc(sizeof *z->g.xy * 2 * (np ? np : 1));
    z->g.ring_off = malloc(sizeof *z->g.ring_off * (nr + 1));
    z->g.poly_off = malloc(sizeof *z->g.poly_off * 2);
    if (!z->g.xy || !z->g.ring_off || !z->g.poly_off) return -1;
    size_t at = 0, ri = 0;
    z->g.ring_off[0] = 0;
    for (size_t k = 0; k < c->npolys + c->nislands; k++) {
        const mp_cell_poly *p = k < c->npolys ? &c->polys[k] : &c->islands[k - c->npolys].poly;
        for (size_t r = 0; r < p->nrings; r++) {
            for (size_t i = 0; i < p->rings[r].n; i++, at++) {
                z->g.xy[2 * at] = llround(p->rings[r].pts[i].x / MP_SCHEDULE_GRID);
                z->g.xy[2 * at + 1] = llround(p->rings[r].pts[i].y / MP_SCHEDULE_GRID);
            }
            z->g.ring_off[++ri] = at;
        }
    }
    z->g.nrings = nr, z->g.npolys = 1, z->g.poly_off[0] = 0, z->g.poly_off[1] = nr; /* (one set, nonzero rule) */
    measure(z);
    return 0;
}

static int apart(const zone *a, const zone *b, double c)
{
    return a->x1 + c < b->x0 || b->x1 + c < a->x0 || a->y1 + c < b->y0 || b->y1 + c < a->y0;
}

/* A zone's polygons in mm, as the task's (owned). */
static int task_polys(const zone *z, mp_task *t)
{
    const mp_geom_polys *g = &z->g;
    t->polys = calloc(g->npolys ? g->npolys : 1, sizeof *t->polys);
    if (!t->polys) return -1;
    t->npolys = g->npolys;
    for (size_t p = 0; p < g->npolys; p++) {
        mp_cell_poly *cp = &t->polys[p];
        size_t r0 = g->poly_off[p], r1 = g->poly_off[p + 1];
        if (!(cp->rings = calloc(r1 - r0 ? r1 - r0 : 1, sizeof *cp->rings))) return -1;
        cp->nrings = r1 - r0;
        for (size_t r = r0; r < r1; r++) {
            size_t a = g->ring_off[r], n = g->ring_off[r + 1] - a;
            mp_cell_ring *ring = &cp->rings[r - r0];
            if (!(ring->pts = malloc(sizeof *ring->pts * (n ? n : 1)))) return -1;
            ring->n = n;
            for (size_t i = 0; i < n; i++)
                ring->pts[i] = (mp_pt){(double)g->xy[2 * (a + i)] * MP_SCHEDULE_GRID, (double)g->xy[2 * (a + i) + 1] * MP_SCHEDULE_GRID};
        }
    }
    return 0;
}

void mp__schedule_clear(mp_schedule *s)
{
    for (size_t k = 0; s->tasks && k < s->ntasks; k++) {
        mp_cell c = {0};
        c.polys = s->tasks[k].polys, c.npolys = s->tasks[k].npolys;
        mp__cell_clear(&c);
    }
    free(s->tasks);
    memset(s, 0, sizeof *s);
}

/* The code of a failed geom call. */
static int geom_code(int g)
{
    return g == MP_GEOM_ENOMEM ? MP_ENOMEM : MP_EGEOM;
}

typedef struct sched {
    const mp_ctx *ctx;  /* cancel and deadline, checked as the loops go (may be NULL) */
    const mp_result *r;
    const mp_robot *rb;
    double c;         /* clearance, mm */
    double tile;      /* border zones are cut into squares this wide, mm */
    zone *cell, *grown; /* per cell; grown: by the clearance (when needed) */
    zone *fill;       /* per cell: inside its walls (the infill's region) */
    zone *tz;         /* each task's zone */
    size_t n, cap;
    unsigned char *conflict; /* n x n */
    size_t *adj_off, *adj; /* ... as lists (adjacency) */
    mp_schedule *s;
} sched;

static int grown(sched *w, zone *from, zone *to, mp_error *err)
{
    char msg[160];
    if (to->g.xy || !from->g.nrings) return MP_OK;
    int g = mp_geom_offset(&from->g, w->c / MP_SCHEDULE_GRID, &to->g, msg, sizeof msg);
    if (g != MP_GEOM_OK) return mp__seterr(err, geom_code(g), "the schedule's clearance around a zone: %s", msg);
    measure(to);
    return MP_OK;
}

/* Zone z's toolpath of cell k, in mm^2 of bead (length x line): its wall
 * band (z outside the cell's infill region) is all bead, its infill
 * region bead at the infill's density.  -1: no memory, -2: Clipper. */
static double bead(sched *w, const zone *z, size_t k)
{
    char msg[160];
    zone in = {0};
    if (!w->fill[k].g.nrings) return z->area; /* (a cell all walls) */
    int g = mp_geom_boolean(&z->g, &w->fill[k].g, MP_GEOM_AND, &in.g, msg, sizeof msg);
    if (g != MP_GEOM_OK) return g == MP_GEOM_ENOMEM ? -1 : -2;
    measure(&in);
    zone_free(&in);
    return (z->area - in.area) + in.area * w->rb->infill;
}

/* Task zone z (taken) of cell k: a border near cell j, or (j < 0) its
 * safe zone.  Its time_s holds its bead until cell_tasks shares the
 * cell's time out.  0, -1 (memory) or -2 (Clipper). */
static int add_task(sched *w, zone *z, size_t k, long j)
{
    if (w->n == w->cap) {
        size_t cap = w->cap ? 2 * w->cap : 16;
        mp_task *t = realloc(w->s->tasks, sizeof *t * cap);
        if (t) w->s->tasks = t;
        zone *q = t ? realloc(w->tz, sizeof *q * cap) : NULL;
        if (!q) return -1;
        w->tz = q, w->cap = cap;
    }
    double b = bead(w, z, k);
    if (b < 0) return (int)b;
    mp_task *t = &w->s->tasks[w->n];
    memset(t, 0, sizeof *t);
    t->robot = w->r->cells[k].robot, t->border = j >= 0, t->near = j >= 0 ? w->r->cells[j].robot : 0;
    t->area = z->area, t->time_s = b;
    w->tz[w->n] = *z, w->s->ntasks = ++w->n;
    memset(z, 0, sizeof *z);
    return task_polys(&w->tz[w->n - 1], t);
}

/* add_task's failure (-1: memory, -2: Clipper) as an error code. */
static int task_rc(int g, mp_error *err)
{
    if (g == 0) return MP_OK;
    return g == -1 ? mp__seterr(err, MP_ENOMEM, "out of memory scheduling") : mp__seterr(err, MP_EGEOM, "the schedule's toolpath shares");
}

/* A square of the tile grid, [x0, x0 + s] x [y0, y0 + s] mm. */
static void square(long long *xy, double x0, double y0, double s)
{
    long long a = llround(x0 / MP_SCHEDULE_GRID), b = llround(y0 / MP_SCHEDULE_GRID), d = llround(s / MP_SCHEDULE_GRID);
    long long v[8] = {a, b, a + d, b, a + d, b + d, a, b + d};
    memcpy(xy, v, sizeof v);
}

/* Border zone z (taken) of cell k near cell j, cut by the tile grid (so
 * that far ends of a seam can print at once): one task per square it
 * meets.  MP_OK or the error. */
static int add_tiles(sched *w, zone *z, size_t k, long j, double tiny, mp_error *err)
{
    double s = w->tile;
    long long sq[8];
    size_t ro[2] = {0, 4}, po[2] = {0, 1};
    mp_geom_polys box = {sq, ro, 1, po, 1};
    char msg[160];
    int rc = MP_OK;
    if (z->x1 - z->x0 <= s && z->y1 - z->y0 <= s) { /* (small: the zone whole) */
        rc = task_rc(add_task(w, z, k, j), err);
        zone_free(z);
        return rc;
    }
    for (double y = floor(z->y0 / s) * s; y < z->y1 && rc == MP_OK; y += s)
        for (double x = floor(z->x0 / s) * s; x < z->x1 && rc == MP_OK; x += s) {
            zone t = {0};
            square(sq, x, y, s);
            int g = mp_geom_boolean(&z->g, &box, MP_GEOM_AND, &t.g, msg, sizeof msg);
            if (g != MP_GEOM_OK) rc = mp__seterr(err, geom_code(g), "the schedule's border tiles: %s", msg);
            measure(&t);
            if (rc == MP_OK && t.area > tiny) rc = task_rc(add_task(w, &t, k, j), err);
            zone_free(&t);
        }
    zone_free(z);
    return rc;
}

/* Cell k's infill region: inside its walls (robot.h's model). */
static int fill_of(sched *w, size_t k, mp_error *err)
{
    char msg[160];
    int g = mp_geom_offset(&w->cell[k].g, -mp__toolpath_inset(w->rb, w->rb->walls) / MP_SCHEDULE_GRID, &w->fill[k].g, msg, sizeof msg);
    if (g != MP_GEOM_OK) return mp__seterr(err, geom_code(g), "the schedule's infill region of robot %zu: %s", w->r->cells[k].robot, msg);
    measure(&w->fill[k]);
    return MP_OK;
}

/* Cell k's print time shared among its tasks from `first` on, by bead. */
static void share_time(sched *w, size_t k, size_t first)
{
    double all = 0;
    for (size_t a = first; a < w->n; a++) all += w->s->tasks[a].time_s;
    for (size_t a = first; a < w->n; a++)
        w->s->tasks[a].time_s = all > 0 ? w->r->cells[k].time_s * w->s->tasks[a].time_s / all : 0;
}

/* Cell k's tasks: border zones near each neighbour in turn (cut into
 * tiles), then what is left, the safe zone; the cell's time shared by
 * their toolpath. */
static int cell_tasks(sched *w, size_t k, mp_error *err)
{
    size_t nc = (size_t)w->r->robots, first = w->n;
    zone rest = {0}, z;
    const mp_geom_polys *cur = &w->cell[k].g;
    double tiny = 1e-6 * w->cell[k].area;
    char msg[160];
    int rc = fill_of(w, k, err);
    for (size_t j = 0; j < nc && rc == MP_OK; j++) {
        if (j == k || apart(&w->cell[k], &w->cell[j], w->c)) continue;
        if ((rc = grown(w, &w->cell[j], &w->grown[j], err)) != MP_OK) break;
        zone left = {0};
        memset(&z, 0, sizeof z);
        int g = mp_geom_boolean(cur, &w->grown[j].g, MP_GEOM_AND, &z.g, msg, sizeof msg);
        if (g == MP_GEOM_OK) g = mp_geom_boolean(cur, &w->grown[j].g, MP_GEOM_MINUS, &left.g, msg, sizeof msg);
        if (g != MP_GEOM_OK) {
            zone_free(&z), zone_free(&left);
            rc = mp__seterr(err, geom_code(g), "the schedule's border zones of robot %zu: %s", w->r->cells[k].robot, msg);
            break;
        }
        measure(&z), measure(&left);
        if (z.area > tiny) rc = add_tiles(w, &z, k, (long)j, tiny, err);
        zone_free(&z), zone_free(&rest);
        rest = left, cur = &rest.g;
    }
    if (rc == MP_OK && cur == &w->cell[k].g) { /* (no neighbour near: the whole cell is safe) */
        char m2[160];
        int g = mp_geom_boolean(cur, &(mp_geom_polys){0}, MP_GEOM_MINUS, &rest.g, m2, sizeof m2);
        if (g != MP_GEOM_OK)
            rc = mp__seterr(err, geom_code(g), "the schedule's safe zone of robot %zu: %s", w->r->cells[k].robot, m2);
        measure(&rest);
    }
    if (rc == MP_OK && rest.area > tiny) rc = task_rc(add_task(w, &rest, k, -1), err);
    zone_free(&rest);
    if (rc == MP_OK) share_time(w, k, first);
    return rc;
}

/* The centre of zone z's area (its box's centre when degenerate). */
static mp_pt centre(const zone *z)
{
    const double q = MP_SCHEDULE_GRID;
    double a = 0, cx = 0, cy = 0;
    for (size_t r = 0; r < z->g.nrings; r++)
        for (size_t i = z->g.ring_off[r], e = z->g.ring_off[r + 1]; i < e; i++) {
            size_t j = i + 1 < e ? i + 1 : z->g.ring_off[r];
            double x0 = (double)z->g.xy[2 * i] * q, y0 = (double)z->g.xy[2 * i + 1] * q;
            double x1 = (double)z->g.xy[2 * j] * q, y1 = (double)z->g.xy[2 * j + 1] * q, c = x0 * y1 - x1 * y0;
            a += c, cx += (x0 + x1) * c, cy += (y0 + y1) * c;
        }
    if (fabs(a) < 1e-12) return (mp_pt){(z->x0 + z->x1) / 2, (z->y0 + z->y1) / 2};
    return (mp_pt){cx / (3 * a), cy / (3 * a)};
}

static double side(mp_pt a, mp_pt b, mp_pt c)
{
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/* 1 when segments pq and rs cross (a proper crossing: not at an end). */
static int cross(mp_pt p, mp_pt q, mp_pt r, mp_pt s)
{
    double d1 = side(p, q, r), d2 = side(p, q, s), d3 = side(r, s, p), d4 = side(r, s, q);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

/* Tasks whose straight arms (from the robot's base, or where it stands,
 * to the zone's centre) would cross conflict too: they never run at once. */
static int arms(sched *w)
{
    size_t n = w->n;
    mp_pt *ctr = malloc(sizeof *ctr * (n ? n : 1)), *from = malloc(sizeof *from * (n ? n : 1));
    if (!ctr || !from) {
        free(ctr), free(from);
        return -1;
    }
    for (size_t a = 0; a < n; a++) /* (once per task, not per pair) */
        ctr[a] = centre(&w->tz[a]), from[a] = w->r->cells[mp__cell_of(w->r, w->s->tasks[a].robot)].from;
    for (size_t a = 0; a < n; a++)
        for (size_t b = a + 1; b < n; b++) {
            const mp_task *ta = &w->s->tasks[a], *tb = &w->s->tasks[b];
            if (ta->robot == tb->robot || w->conflict[a * n + b]) continue;
            if (!cross(from[a], ctr[a], from[b], ctr[b])) continue;
            w->conflict[a * n + b] = w->conflict[b * n + a] = 1, w->s->arm_crossings++;
        }
    free(ctr), free(from);
    return 0;
}

/* Each task's conflicts as lists (adj[adj_off[a] .. adj_off[a + 1]), in
 * ascending order), for the list schedule's first fit.  0, or -1. */
static int adjacency(sched *w)
{
    size_t n = w->n, m = 0;
    for (size_t k = 0; k < n * n; k++) m += w->conflict[k];
    w->adj_off = malloc(sizeof *w->adj_off * (n + 1)), w->adj = malloc(sizeof *w->adj * (m ? m : 1));
    if (!w->adj_off || !w->adj) return -1;
    for (size_t a = 0, at = 0; a < n; a++) {
        w->adj_off[a] = at;
        for (size_t b = 0; b < n; b++)
            if (w->conflict[a * n + b]) w->adj[at++] = b;
        w->adj_off[a + 1] = at;
    }
    return 0;
}

/* The squared distance from p to segment ab. */
static double seg_d2(double px, double py, double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double ex = ax + t * dx - px, ey = ay + t * dy - py;
    return ex * ex + ey * ey;
}

/* 1 when zones a and b (disjoint: different robots' cells) are closer
 * than c, exactly: the least distance between their outlines (each
 * vertex of one to each edge of the other). */
static int closer(const zone *a, const zone *b, double c)
{
    double gx = fmax(0, fmax(a->x0 - b->x1, b->x0 - a->x1)), gy = fmax(0, fmax(a->y0 - b->y1, b->y0 - a->y1));
    if (gx * gx + gy * gy >= c * c) return 0; /* (their boxes are that far) */
    double c2 = (c / MP_SCHEDULE_GRID) * (c / MP_SCHEDULE_GRID);
    for (int pass = 0; pass < 2; pass++) {
        const mp_geom_polys *p = pass ? &b->g : &a->g, *q = pass ? &a->g : &b->g;
        for (size_t i = 0, np = p->ring_off[p->nrings]; i < np; i++) {
            double px = (double)p->xy[2 * i], py = (double)p->xy[2 * i + 1];
            for (size_t r = 0; r < q->nrings; r++)
                for (size_t j = q->ring_off[r], e = q->ring_off[r + 1]; j < e; j++) {
                    size_t k = j + 1 < e ? j + 1 : q->ring_off[r];
                    if (seg_d2(px, py, (double)q->xy[2 * j], (double)q->xy[2 * j + 1], (double)q->xy[2 * k],
                               (double)q->xy[2 * k + 1]) < c2)
                        return 1;
                }
        }
    }
    return 0; /* (two segments that do not cross are closest at an end of one) */
}

/* Which border tasks of different robots are closer than the clearance
 * (closer()), and which would cross arms (arms()). */
static int conflicts(sched *w, mp_error *err)
{
    size_t n = w->n;
    w->conflict = calloc(n > 0 ? n * n : 1, 1);
    int rc = w->conflict ? MP_OK : mp__seterr(err, MP_ENOMEM, "out of memory scheduling");
    for (size_t a = 0; rc == MP_OK && a < n && (rc = mp__interrupted(w->ctx, err)) == MP_OK; a++)
        for (size_t b = a + 1; b < n; b++) {
            const mp_task *ta = &w->s->tasks[a], *tb = &w->s->tasks[b];
            if (!ta->border || !tb->border || ta->robot == tb->robot || !closer(&w->tz[a], &w->tz[b], w->c)) continue;
            w->conflict[a * n + b] = w->conflict[b * n + a] = 1, w->s->conflicts++;
        }
    if (rc == MP_OK && (arms(w) || adjacency(w))) rc = mp__seterr(err, MP_ENOMEM, "out of memory scheduling");
    return rc;
}

/* The first start >= t0 at which task a (d s long) overlaps no scheduled
 * task it conflicts with.  (Each move skips only starts that overlap:
 * whatever the order of the conflicts, it ends at the least one.) */
static double first_fit(const sched *w, size_t a, double t0, const char *done)
{
    double t = t0, d = w->s->tasks[a].time_s;
    for (int moved = 1; moved;) {
        moved = 0;
        for (size_t i = w->adj_off[a]; i < w->adj_off[a + 1]; i++) {
            const mp_task *tb = &w->s->tasks[w->adj[i]];
            if (!done[w->adj[i]] || tb->end_s <= t || tb->start_s >= t + d) continue;
            t = tb->end_s, moved = 1;
        }
    }
    return t;
}

/* List scheduling: the robot free first takes its task that can start
 * soonest (ties: safe before border, then the longer, then the first). */
static int list_schedule(sched *w, mp_error *err)
{
    size_t nc = (size_t)w->r->robots;
    double *free_at = calloc(nc ? nc : 1, sizeof *free_at);
    char *done = calloc(w->n ? w->n : 1, 1);
    size_t *left_of = calloc(nc ? nc : 1, sizeof *left_of); /* per cell: its robot's tasks not yet placed */
    if (!free_at || !done || !left_of) {
        free(free_at), free(done), free(left_of);
        return mp__seterr(err, MP_ENOMEM, "out of memory scheduling");
    }
    for (size_t a = 0; a < w->n; a++) left_of[mp__cell_of(w->r, w->s->tasks[a].robot)]++;
    int rc = MP_OK;
    for (size_t left = w->n; left && (rc = mp__interrupted(w->ctx, err)) == MP_OK; left--) {
        size_t k = SIZE_MAX, best = SIZE_MAX;
        double t_best = HUGE_VAL;
        for (size_t c = 0; c < nc; c++) /* (the robot free first, with a task left) */
            if (left_of[c] && (k == SIZE_MAX || free_at[c] < free_at[k])) k = c;
        for (size_t a = 0; a < w->n; a++) {
            const mp_task *t = &w->s->tasks[a];
            if (done[a] || t->robot != w->r->cells[k].robot) continue;
            double at = first_fit(w, a, free_at[k], done); /* (safe zones too: crossing arms) */
            const mp_task *b = best == SIZE_MAX ? NULL : &w->s->tasks[best];
            if (!b || at < t_best || (at == t_best && (b->border > t->border || (b->border == t->border && t->time_s > b->time_s))))
                best = a, t_best = at;
        }
        mp_task *t = &w->s->tasks[best];
        t->start_s = t_best, t->end_s = t_best + t->time_s, done[best] = 1;
        free_at[k] = t->end_s, left_of[k]--;
    }
    free(free_at), free(done), free(left_of);
    return rc;
}

/* A lower bound: tasks that pairwise cannot overlap in time (one robot's,
 * or conflicting) run one after the other, so any such set's total is
 * one; the largest found greedily (from each task, the longest that fit
 * in turn).  Returns it, or -1 when memory runs out. */
static double clique_bound(const sched *w)
{
    size_t n = w->n, *in = malloc(sizeof *in * (n ? n : 1)), *order = malloc(sizeof *order * (n ? n : 1));
    double best = 0, *reach = malloc(sizeof *reach * (n ? n : 1)); /* per task: all it could run after or before */
    if (!in || !order || !reach) {
        free(in), free(order), free(reach);
        return -1;
    }
    for (size_t a = 0; a < n; a++) {
        reach[a] = 0;
        for (size_t c = 0; c < n; c++)
            if (c == a || w->s->tasks[c].robot == w->s->tasks[a].robot || w->conflict[a * n + c]) reach[a] += w->s->tasks[c].time_s;
    }
    for (size_t a = 0; a < n; a++) order[a] = a;
    for (size_t a = 1; a < n; a++) /* (longest first; insertion sort: n is small) */
        for (size_t b = a; b > 0 && w->s->tasks[order[b]].time_s > w->s->tasks[order[b - 1]].time_s; b--) {
            size_t t = order[b];
            order[b] = order[b - 1], order[b - 1] = t;
        }
    for (size_t seed = 0; seed < n; seed++) {
        if (reach[seed] <= best) continue; /* (its set cannot beat the best: the bound is the same without it) */
        size_t m = 0;
        double sum = 0;
        in[m++] = seed, sum = w->s->tasks[seed].time_s;
        for (size_t q = 0; q < n; q++) {
            size_t c = order[q];
            int fits = c != seed;
            for (size_t k = 0; fits && k < m; k++)
                fits = w->s->tasks[c].robot == w->s->tasks[in[k]].robot || w->conflict[c * n + in[k]];
            if (fits) in[m++] = c, sum += w->s->tasks[c].time_s;
        }
        best = fmax(best, sum);
    }
    free(in), free(order), free(reach);
    return best;
}

/* Small layers (MP_SCHEDULE_EXACT robots at most) solved exactly from
 * the list schedule (milp.h): the starts improved when it finds shorter,
 * the bound raised to the makespan when it proves it optimal. */
static int exact(sched *w, mp_error *err)
{
    size_t n = w->n, np = 0;
    double ub = 0;
    for (size_t a = 0; a < n; a++) ub = fmax(ub, w->s->tasks[a].end_s);
    if ((size_t)w->r->robots > MP_SCHEDULE_EXACT || n > MP_SCHEDULE_EXACT_TASKS || ub <= w->s->lower_bound_s * MP_SCHEDULE_CLOSE)
        return MP_OK; /* (the list schedule within 1 % of the bound: not worth the solver's time) */
    size_t (*pairs)[2] = malloc(sizeof *pairs * (n * n / 2 + 1));
    double *d = malloc(sizeof *d * (n ? n : 1)), *start = malloc(sizeof *start * (n ? n : 1)), got;
    int proven = 0, rc = pairs && d && start ? MP_OK : mp__seterr(err, MP_ENOMEM, "out of memory scheduling");
    for (size_t a = 0; rc == MP_OK && a < n; a++) {
        d[a] = w->s->tasks[a].time_s, start[a] = w->s->tasks[a].start_s;
        for (size_t b = a + 1; b < n; b++)
            if (w->s->tasks[a].robot == w->s->tasks[b].robot || w->conflict[a * n + b]) pairs[np][0] = a, pairs[np++][1] = b;
    }
    if (rc == MP_OK) rc = mp__milp_schedule(n, d, (const size_t(*)[2])pairs, np, ub, start, &got, &proven, err);
    for (size_t a = 0; rc == MP_OK && got < ub && a < n; a++)
        w->s->tasks[a].start_s = start[a], w->s->tasks[a].end_s = start[a] + d[a];
    if (rc == MP_OK) {
        w->s->method = "milp";
        if (proven) w->s->lower_bound_s = fmax(w->s->lower_bound_s, fmin(got, ub));
    }
    free(pairs), free(d), free(start);
    return rc;
}

static int by_robot_start(const void *a, const void *b)
{
    const mp_task *p = a, *q = b;
    if (p->robot != q->robot) return p->robot < q->robot ? -1 : 1;
    return (p->start_s > q->start_s) - (p->start_s < q->start_s);
}

/* No clearance: each cell one task, all at time 0. */
static int all_at_once(mp_result *r, mp_error *err)
{
    mp_schedule *s = &r->schedule;
    s->tasks = calloc((size_t)r->robots ? (size_t)r->robots : 1, sizeof *s->tasks);
    if (!s->tasks) return mp__seterr(err, MP_ENOMEM, "out of memory scheduling");
    for (size_t k = 0; k < (size_t)r->robots; k++) {
        mp_task *t = &s->tasks[s->ntasks++];
        const mp_cell *c = &r->cells[k];
        *t = (mp_task){c->robot, 0, 0, NULL, 0, c->area, c->time_s, 0, c->time_s};
    }
    s->method = "none";
    return MP_OK;
}

int mp__schedule_build(mp_result *r, const mp_robot *rb, const mp_ctx *ctx, mp_error *err)
{
    mp_schedule *s = &r->schedule;
    memset(s, 0, sizeof *s);
    sched w = {ctx, r, rb, rb->clearance, rb->clearance * MP_SCHEDULE_TILE, NULL, NULL, NULL, NULL, 0, 0, NULL, NULL, NULL, s};
    size_t nc = (size_t)r->robots;
    int rc = MP_OK;
    if (rb->clearance <= 0 || nc < 2) rc = all_at_once(r, err);
    else {
        w.cell = calloc(nc, sizeof *w.cell), w.grown = calloc(nc, sizeof *w.grown), w.fill = calloc(nc, sizeof *w.fill);
        rc = w.cell && w.grown && w.fill ? MP_OK : mp__seterr(err, MP_ENOMEM, "out of memory scheduling");
        for (size_t k = 0; rc == MP_OK && k < nc; k++)
            if (cell_zone(&r->cells[k], &w.cell[k])) rc = mp__seterr(err, MP_ENOMEM, "out of memory scheduling");
        for (size_t k = 0; rc == MP_OK && k < nc && (rc = mp__interrupted(ctx, err)) == MP_OK; k++)
            rc = cell_tasks(&w, k, err);
        if (rc == MP_OK) rc = conflicts(&w, err);
        if (rc == MP_OK) rc = list_schedule(&w, err);
        s->method = "list";
        if (rc == MP_OK && (s->lower_bound_s = clique_bound(&w)) < 0) rc = mp__seterr(err, MP_ENOMEM, "out of memory scheduling");
        if (rc == MP_OK) rc = exact(&w, err);
    }
    for (size_t k = 0; k < nc; k++) {
        if (w.cell) zone_free(&w.cell[k]);
        if (w.grown) zone_free(&w.grown[k]);
        if (w.fill) zone_free(&w.fill[k]);
    }
    for (size_t k = 0; k < w.n; k++) zone_free(&w.tz[k]);
    free(w.cell), free(w.grown), free(w.fill), free(w.tz), free(w.conflict), free(w.adj_off), free(w.adj);
    if (rc != MP_OK) {
        mp__schedule_clear(s);
        return rc;
    }
    qsort(s->tasks, s->ntasks, sizeof *s->tasks, by_robot_start);
    double *work = calloc(nc + 1, sizeof *work);
    if (!work) {
        mp__schedule_clear(s);
        return mp__seterr(err, MP_ENOMEM, "out of memory scheduling");
    }
    for (size_t k = 0; k < s->ntasks; k++) {
        s->makespan_s = fmax(s->makespan_s, s->tasks[k].end_s);
        for (size_t c = 0; c < nc; c++)
            if (r->cells[c].robot == s->tasks[k].robot) work[c] += s->tasks[k].time_s;
    }
    for (size_t c = 0; c < nc; c++) s->lower_bound_s = fmax(s->lower_bound_s, work[c]); /* (and the busiest robot) */
    free(work);
    s->optimal = s->makespan_s <= s->lower_bound_s * (1 + 1e-9);
    r->time_s = s->makespan_s;
    return MP_OK;
}
