/*
 * regions.c - robots per region and the islands (cells_private.h): how
 * many robots each region (polygon) gets so that the largest robot's work
 * is least, which robot prints each region without robots (an island),
 * within reach.
 */
#include "cells.h"
#include "cells_private.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "balance.h"
#include "errors.h"
#include "faces.h"
#include "place.h"
#include "power.h"
#include "robot.h"

/* Areas and centroids of the regions. */
int mp__regions_measure(job *j)
{
    const mp__layer *l = j->l;
    size_t np = l->npolys;
    j->region_area = calloc(np, sizeof *j->region_area);
    j->region_mid = calloc(np, sizeof *j->region_mid);
    j->first_ring = calloc(np + 1, sizeof *j->first_ring);
    if (!j->region_area || !j->region_mid || !j->first_ring) return -1;
    double (*m)[2] = calloc(np, sizeof *m);
    if (!m) return -1;
    mp_pt o = l->pts[0];
    for (size_t k = 0; k < l->nrings; k++) {
        size_t p = l->ring_poly[k], a = l->ring_off[k], b = l->ring_off[k + 1];
        if (!l->ring_hole[k]) j->first_ring[p] = k;
        for (size_t i = a; i < b; i++) {
            mp_pt u = l->pts[i], v = l->pts[i + 1 < b ? i + 1 : a];
            double ux = u.x - o.x, uy = u.y - o.y, vx = v.x - o.x, vy = v.y - o.y, w = ux * vy - vx * uy;
            j->region_area[p] += w / 2;
            m[p][0] += (ux + vx) * w, m[p][1] += (uy + vy) * w;
        }
    }
    j->first_ring[np] = l->nrings;
    for (size_t p = 0; p < np; p++)
        j->region_mid[p] = (mp_pt){o.x + m[p][0] / (6 * j->region_area[p]), o.y + m[p][1] / (6 * j->region_area[p])};
    free(m);
    return 0;
}

typedef struct ranked {
    double area;
    size_t region;
} ranked;

static int by_area(const void *a, const void *b)
{
    const ranked *x = a, *y = b;
    return x->area > y->area ? -1 : x->area < y->area ? 1 : (x->region > y->region) - (x->region < y->region);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The makespan of a group: a region of area a and n robots that also print
 * islands il[0 .. n - 1] (mm^2 each; scratch of n doubles): its cells'
 * areas t_k = max(L - il_k, c) add up to a, c = MP_CELLS_MIN_CELL a / n,
 * and robot k's work is t_k + il_k.  Returns the largest work; *level
 * gets L. */
static double group_makespan(double a, size_t n, const double *il, double *scratch, double *level)
{
    double c = MP_CELLS_MIN_CELL * a / (double)n, sum = 0, L = a / (double)n + c;
    memcpy(scratch, il, sizeof *il * n);
    qsort(scratch, n, sizeof *scratch, cmp_double);
    for (size_t j = 0; j < n; j++) sum += scratch[j];
    for (size_t j = n; j >= 1; j--) { /* the j robots with the fewest islands have cells over c */
        L = (a - (double)(n - j) * c + sum) / (double)j;
        if (L - c >= scratch[j - 1]) break;
        sum -= scratch[j - 1];
    }
    double worst = L;
    for (size_t k = 0; k < n; k++) worst = fmax(worst, fmax(L - il[k], c) + il[k]);
    *level = L;
    return worst;
}

/* Where island area s would go in group g (robots il[0 .. n - 1]): the
 * robot with the fewest islands; returns the group's makespan then. */
static double try_island(double a, size_t n, double *il, double s, double *scratch, size_t *robot)
{
    size_t least = 0;
    for (size_t k = 1; k < n; k++)
        if (il[k] < il[least]) least = k;
    il[least] += s;
    double L, t = group_makespan(a, n, il, scratch, &L);
    il[least] -= s;
    *robot = least;
    return t;
}

/* The plan when the first m regions of order[] (largest first) get robots:
 * n[] robots per region (each next robot to the region whose robots carry
 * most), group[] for every other region the region whose robots print it
 * (largest first: the nearest group that takes it without raising the
 * makespan so far, else the one it raises least; within a group, the
 * robot with the fewest islands).  il (robots) and scratch (robots) are
 * scratch.  Returns the makespan, mm^2. */
static double plan_for(const job *j, const size_t *order, size_t np, size_t m, int robots, int *n, size_t *group,
                       size_t *first, double *il, double *scratch)
{
    const double *a = j->region_area;
    for (size_t q = 0; q < np; q++) n[order[q]] = q < m, group[order[q]] = order[q];
    for (int left = robots - (int)m; left > 0; left--) {
        size_t best = order[0];
        for (size_t q = 1; q < m; q++)
            if (a[order[q]] / n[order[q]] > a[best] / n[best]) best = order[q];
        n[best]++;
    }
    double top = 0;
    for (size_t q = 0, k = 0; q < m; q++) {
        first[order[q]] = k, k += (size_t)n[order[q]];
        top = fmax(top, a[order[q]] / n[order[q]]);
    }
    memset(il, 0, sizeof *il * (size_t)robots);
    for (size_t i = m; i < np; i++) {
        size_t p = order[i], near = SIZE_MAX, least = SIZE_MAX, rn = 0, rl = 0, r;
        double nd = HUGE_VAL, lt = HUGE_VAL, tn = 0;
        for (size_t q = 0; q < m; q++) {
            size_t g = order[q];
            double t = try_island(a[g], (size_t)n[g], il + first[g], a[p], scratch, &r);
            double d = mp__len(j->region_mid[g].x - j->region_mid[p].x, j->region_mid[g].y - j->region_mid[p].y);
            if (t <= top * (1 + 1e-9) && d < nd) nd = d, near = g, rn = r, tn = t;
            if (t < lt) lt = t, least = g, rl = r;
        }
        size_t g = near != SIZE_MAX ? near : least;
        group[p] = g;
        il[first[g] + (near != SIZE_MAX ? rn : rl)] += a[p];
        top = fmax(top, near != SIZE_MAX ? tn : lt);
    }
    return top;
}

/* Robots per region (cells.h), into r->robots_by_region and j->group; j->plan
 * gets the planned makespan.  The first m regions (largest first) get
 * robots, m chosen for the least makespan (ties: more regions with robots
 * of their own); regions under min_region_area always ride unless no region
 * reaches it.  Layers with very many regions try fewer values of m. */
int mp__regions_share(job *j, int robots)
{
    size_t np = j->l->npolys, eligible = 0;
    size_t *order = malloc(sizeof *order * np), *group = malloc(sizeof *group * np), *first = malloc(sizeof *first * np);
    int *n = malloc(sizeof *n * np);
    double *il = malloc(sizeof *il * (size_t)robots), *scratch = malloc(sizeof *scratch * (size_t)robots);
    ranked *rk = malloc(sizeof *rk * np);
    if (!order || !group || !first || !n || !il || !scratch || !rk) {
        free(order), free(group), free(first), free(n), free(il), free(scratch), free(rk);
        return -1;
    }
    for (size_t p = 0; p < np; p++) {
        rk[p] = (ranked){j->region_area[p], p};
        eligible += j->region_area[p] >= j->p->min_region_area * j->l->area;
    }
    qsort(rk, np, sizeof *rk, by_area);
    for (size_t p = 0; p < np; p++) order[p] = rk[p].region;
    free(rk);
    if (eligible == 0) eligible = np;
    size_t most = eligible < (size_t)robots ? eligible : (size_t)robots, best = 1;
    double bt = HUGE_VAL, budget = 4e7; /* plan_for costs about np * m (times a group's robots) */
    for (size_t m = 1; m <= most; m++) {
        if ((double)np * (double)most * (double)most > budget && m != most && m % (most / 16 + 1)) continue;
        double t = plan_for(j, order, np, m, robots, n, group, first, il, scratch);
        if (t <= bt * (1 + 1e-9)) bt = fmin(bt, t), best = m;
    }
    j->plan = plan_for(j, order, np, best, robots, j->r->robots_by_region, j->group, first, il, scratch);
    free(order), free(group), free(first), free(n), free(il), free(scratch);
    return robots;
}

/* Copies polygon p of the layer (its rings) into an island. */
static int island_of(const job *j, size_t p, mp_island *is)
{
    const mp__layer *l = j->l;
    size_t r0 = j->first_ring[p], r1 = j->first_ring[p + 1];
    is->region = p;
    is->area = j->region_area[p];
    is->poly.rings = calloc(r1 - r0, sizeof *is->poly.rings);
    if (!is->poly.rings) return -1;
    is->poly.nrings = r1 - r0; /* (zeroed: mp__cell_clear copes with rings not yet copied) */
    for (size_t k = r0; k < r1; k++) {
        mp_cell_ring *ring = &is->poly.rings[k - r0];
        ring->n = l->ring_off[k + 1] - l->ring_off[k];
        ring->pts = malloc(sizeof *ring->pts * ring->n);
        if (!ring->pts) return -1;
        memcpy(ring->pts, l->pts + l->ring_off[k], sizeof *ring->pts * ring->n);
    }
    return 0;
}

/* Where robot k (in region order) stands: its base, or its site. */
static mp_pt robot_at(const job *j, size_t k)
{
    return j->base_of ? j->p->bases[j->base_of[k]] : j->s->pts[j->site[k]];
}

/* The farthest vertex of region p from q. */
static double region_reach(const job *j, size_t p, mp_pt q)
{
    double d = 0;
    for (size_t r = j->first_ring[p]; r < j->first_ring[p + 1]; r++)
        for (size_t i = j->l->ring_off[r]; i < j->l->ring_off[r + 1]; i++)
            d = fmax(d, mp__len(j->l->pts[i].x - q.x, j->l->pts[i].y - q.y));
    return d;
}

/* An island (region p, area a) its group cannot reach: the robot of any
 * region that reaches all of it and keeps the makespan so far (the nearest
 * such), else the reaching one that raises it least; none reaching: the
 * group's choice k stands.  *g and *t get the robot's region and the
 * makespan then; returns its index within that region. */
static size_t reach_rider(const job *j, size_t p, double a, const size_t *k0, double *il, double *scratch, double top,
                          size_t *g, size_t k, double *t)
{
    size_t np = j->l->npolys, bg = SIZE_MAX, bk = 0, lg = SIZE_MAX, lk = 0;
    double bd = HUGE_VAL, bt = 0, lt = HUGE_VAL, L;
    for (size_t q = 0; q < np; q++)
        for (size_t kk = k0[q]; kk < k0[q + 1]; kk++) {
            mp_pt at = robot_at(j, kk);
            if (region_reach(j, p, at) > j->p->robot.reach) continue;
            il[kk] += a;
            double tt = group_makespan(j->region_area[q], k0[q + 1] - k0[q], il + k0[q], scratch, &L);
            il[kk] -= a;
            double d = mp__len(at.x - j->region_mid[p].x, at.y - j->region_mid[p].y);
            if (tt <= top * (1 + 1e-9) && d < bd) bd = d, bg = q, bk = kk - k0[q], bt = tt;
            if (tt < lt) lt = tt, lg = q, lk = kk - k0[q];
        }
    if (bg != SIZE_MAX) return *g = bg, *t = bt, bk;
    if (lg != SIZE_MAX) return *g = lg, *t = lt, lk;
    return k;
}

/* Each island to a robot of its group (the plan's), largest first: the
 * nearest robot whose taking it keeps the group within the makespan so
 * far, else the one that raises it least; then every robot's target, its
 * cell's area (group_makespan). */
int mp__regions_assign_islands(job *j)
{
    mp_result *r = j->r;
    size_t n = (size_t)r->robots, np = j->l->npolys, ni = 0;
    ranked *is = malloc(sizeof *is * np);
    size_t *k0 = malloc(sizeof *k0 * (np + 1));
    double *il = calloc(n, sizeof *il), *scratch = malloc(sizeof *scratch * n);
    j->target = malloc(sizeof *j->target * n);
    if (!is || !k0 || !il || !scratch || !j->target) {
        free(is), free(k0), free(il), free(scratch);
        return -1;
    }
    k0[0] = 0;
    for (size_t p = 0; p < np; p++) {
        k0[p + 1] = k0[p] + (size_t)r->robots_by_region[p];
        if (r->robots_by_region[p] == 0) is[ni++] = (ranked){j->region_area[p], p};
    }
    qsort(is, ni, sizeof *is, by_area);
    double top = j->plan, L;
    for (size_t i = 0; i < ni; i++) {
        size_t p = is[i].region, g = j->group[p], m = k0[g + 1] - k0[g], near = SIZE_MAX, least = 0;
        double nd = HUGE_VAL, lt = HUGE_VAL, tn = 0, *gl = il + k0[g];
        for (size_t k = 0; k < m; k++) {
            mp_pt q = j->s->pts[j->site[k0[g] + k]];
            double d = mp__len(q.x - j->region_mid[p].x, q.y - j->region_mid[p].y);
            gl[k] += is[i].area;
            double t = group_makespan(j->region_area[g], m, gl, scratch, &L);
            gl[k] -= is[i].area;
            if (t <= top * (1 + 1e-9) && d < nd) nd = d, near = k, tn = t;
            if (t < lt) lt = t, least = k;
        }
        size_t k = near != SIZE_MAX ? near : least;
        double t = near != SIZE_MAX ? tn : lt;
        if (j->p->robot.reach > 0 && region_reach(j, p, robot_at(j, k0[g] + k)) > j->p->robot.reach)
            k = reach_rider(j, p, is[i].area, k0, il, scratch, top, &g, k, &t);
        j->rider[p] = k0[g] + k;
        il[k0[g] + k] += is[i].area;
        top = fmax(top, t);
    }
    for (size_t p = 0; p < np; p++) {
        size_t m = k0[p + 1] - k0[p];
        if (m == 0) continue;
        group_makespan(j->region_area[p], m, il + k0[p], scratch, &L);
        double c = MP_CELLS_MIN_CELL * j->region_area[p] / (double)m, sum = 0;
        for (size_t k = k0[p]; k < k0[p + 1]; k++) sum += j->target[k] = fmax(L - il[k], c);
        for (size_t k = k0[p]; k < k0[p + 1]; k++) j->target[k] *= j->region_area[p] / sum; /* (rounding) */
        if (m >= 2 && j->p->seam_shift > 0) mp__regions_stagger(j, k0[p], m, j->region_area[p]);
    }
    free(is), free(k0), free(il), free(scratch);
    return 0;
}

/* The islands into the cells of their robots. */
int mp__regions_attach_islands(job *j)
{
    mp_result *r = j->r;
    for (size_t p = 0; p < j->l->npolys; p++) {
        if (r->robots_by_region[p] > 0) continue;
        mp_cell *c = &r->cells[j->rider[p]];
        mp_island *x = realloc(c->islands, sizeof *x * (c->nislands + 1));
        if (!x) return -1;
        c->islands = x;
        memset(&x[c->nislands], 0, sizeof *x);
        if (island_of(j, p, &x[c->nislands++])) return -1;
        c->area += j->region_area[p];
    }
    return 0;
}

/* seam_shift: the targets of a region's robots k0 .. k0 + m - 1 moved up
 * and down by the area a seam as long as the cell is wide (its area's
 * root) sweeps moving seam_shift mm, at most MP_CELLS_STAGGER_MAX of the
 * target (slender cells' seams are shorter than their width): alternately (+1, -1) for an even m;
 * for an odd m by sin(2 pi k / m), so that no two robots next to each
 * other in a ring of them move alike; the region's total kept. */
void mp__regions_stagger(job *j, size_t k0, size_t m, double area)
{
    double sum = 0;
    for (size_t k = k0; k < k0 + m; k++) {
        double d = fmin(j->p->seam_shift * sqrt(j->target[k]), MP_CELLS_STAGGER_MAX * j->target[k]), i = (double)(k - k0);
        double f = m % 2 ? sin(2 * MP_PI * i / (double)m) : (k - k0) % 2 ? -1 : 1;
        sum += j->target[k] = fmax(j->target[k] + f * d, j->target[k] / 2);
    }
    for (size_t k = k0; k < k0 + m; k++) j->target[k] *= area / sum;
}
