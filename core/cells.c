/*
 * cells.c - robots per region, sites and cells (cells.h).
 */
#include "cells.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "balance.h"
#include "errors.h"
#include "faces.h"
#include "place.h"
#include "power.h"
#include "robot.h"

void mp__cell_clear(mp_cell *c)
{
    if (!c) return;
    for (size_t p = 0; p < c->npolys; p++) {
        for (size_t r = 0; r < c->polys[p].nrings; r++) free(c->polys[p].rings[r].pts);
        free(c->polys[p].rings);
    }
    free(c->polys);
    for (size_t i = 0; i < c->nislands; i++) {
        for (size_t r = 0; r < c->islands[i].poly.nrings; r++) free(c->islands[i].poly.rings[r].pts);
        free(c->islands[i].poly.rings);
    }
    free(c->islands);
    c->polys = NULL, c->islands = NULL;
    c->npolys = c->nislands = 0;
}

size_t mp__cell_of(const mp_result *r, size_t robot)
{
    for (size_t k = 0; k < (size_t)r->robots; k++)
        if (r->cells[k].robot == robot) return k;
    return 0;
}

/* What the stages share. */
typedef struct job {
    const mp__layer *l;
    const mp__bindex *bi;
    const mp_params *p;
    const mp_ctx *ctx;
    mp_result *r;
    double *region_area;  /* per polygon, mm^2 */
    mp_pt *region_mid;    /* area centroid per polygon */
    size_t *first_ring; /* per polygon: its rings are first_ring[p] .. first_ring[p + 1] */
    double plan;        /* the planned makespan: the largest robot's work, mm^2 */
    size_t *group;      /* per polygon: the region whose robots print it */
    size_t *rider;      /* per polygon without robots: the robot printing it */
    double *target;     /* per robot: its cell's area to balance to, mm^2 */
    mp__samples *s;     /* placement samples */
    mp__faces *faces;
    size_t *site;       /* sample index per robot */
    int *owner;         /* per face */
    double *areas;      /* per robot: its cell (islands apart) */
    mp__cells_progress_fn cb;
    mp__cells_time_fn clock; /* MP_BALANCE_TIME's times (NULL: the print times) */
    void *cb_user;
    int gens_done, gens_total;
    size_t *base_of;    /* params.bases: per robot, its base */
    mp_pt *base_at;     /* per base: the boundary point nearest to it */
    size_t *base_region;  /* per base: the region of that point */
    size_t *moved;      /* per region: pieces its power cells gave away */
} job;

/* Areas and centroids of the regions. */
static int measure_regions(job *j)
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
static int share_robots(job *j, int robots)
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

static void on_generation(void *user, int generation, int generations, double best)
{
    job *j = user;
    (void)generations;
    if (j->cb) j->cb(j->cb_user, j->gens_done + generation, j->gens_total, best);
}

/* The sample of region p's outer ring nearest to the region's centroid: the
 * site of a region with one robot. */
static size_t middle_sample(const job *j, size_t p)
{
    size_t r = j->first_ring[p], a = j->s->ring_off[r], b = j->s->ring_off[r + 1], best = a;
    double bd = HUGE_VAL;
    for (size_t i = a; i < b; i++) {
        mp_pt q = j->s->pts[i];
        double d = mp__len(q.x - j->region_mid[p].x, q.y - j->region_mid[p].y);
        if (d < bd) bd = d, best = i;
    }
    return best;
}

/* The warm start of region p (samples [lo, hi)): for each of the warm
 * result's sites whose nearest sample of the layer is in the region, the
 * nearest sample of the region no site took before it; at most n, in the
 * warm result's robot order.  Returns how many. */
static size_t warm_genes(const job *j, size_t lo, size_t hi, size_t n, size_t *genes)
{
    const mp_result *w = j->ctx ? j->ctx->warm : NULL;
    size_t m = 0;
    for (size_t k = 0; w && k < (size_t)w->robots && m < n; k++) {
        size_t best = 0, free_best = SIZE_MAX;
        double bd = HUGE_VAL, fd = HUGE_VAL;
        for (size_t i = 0; i < j->s->n; i++) {
            double d = mp__len(j->s->pts[i].x - w->sites[k].x, j->s->pts[i].y - w->sites[k].y);
            if (d < bd) bd = d, best = i;
            if (i < lo || i >= hi || d >= fd) continue;
            int taken = 0;
            for (size_t q = 0; q < m && !taken; q++) taken = genes[q] == i;
            if (!taken) fd = d, free_best = i;
        }
        if (best >= lo && best < hi && free_best != SIZE_MAX) genes[m++] = free_best;
    }
    return m;
}

/* n sites spread evenly along the outer ring of region p, into site[]. */
static void even_sites(const job *j, size_t p, size_t n, size_t *site)
{
    size_t r = j->first_ring[p], a = j->s->ring_off[r], len = j->s->ring_off[r + 1] - a;
    for (size_t i = 0; i < n; i++) site[i] = a + i * len / n;
}

/* params.bases: each base's nearest boundary point and its region; the
 * robots are the bases within reach of theirs (every base when reach is
 * 0), listed region by region; a region no base is nearest rides with the
 * robot whose base is nearest to its centroid.  Returns the robots, or
 * minus the code (MP_EUNREACH when no base reaches the layer, MP_ENOMEM)
 * with err. */
static int bases_robots(job *j, mp_error *err)
{
    const mp__layer *l = j->l;
    const mp_params *p = j->p;
    size_t nb = p->nbases, n = 0, best = 0;
    j->base_at = malloc(sizeof *j->base_at * nb);
    j->base_region = malloc(sizeof *j->base_region * nb);
    j->base_of = malloc(sizeof *j->base_of * nb);
    if (!j->base_at || !j->base_region || !j->base_of) return -mp__seterr(err, MP_ENOMEM, "out of memory placing the bases");
    double *d = malloc(sizeof *d * nb);
    if (!d) return -mp__seterr(err, MP_ENOMEM, "out of memory placing the bases");
    for (size_t b = 0; b < nb; b++) {
        d[b] = HUGE_VAL;
        for (size_t r = 0; r < l->nrings; r++)
            for (size_t i = l->ring_off[r], e = l->ring_off[r + 1]; i < e; i++) {
                mp_pt a = l->pts[i], c = l->pts[i + 1 < e ? i + 1 : l->ring_off[r]], q = mp__nearest_on_seg(p->bases[b], a, c);
                double dd = mp__len(q.x - p->bases[b].x, q.y - p->bases[b].y);
                if (dd < d[b]) d[b] = dd, j->base_at[b] = q, j->base_region[b] = l->ring_poly[r];
            }
        if (d[b] < d[best]) best = b;
    }
    for (size_t q = 0; q < l->npolys; q++)
        for (size_t b = 0; b < nb; b++)
            if (j->base_region[b] == q && (p->robot.reach == 0 || d[b] <= p->robot.reach))
                j->base_of[n++] = b, j->r->robots_by_region[q]++;
    double dbest = d[best];
    free(d);
    if (n == 0)
        return -mp__seterr(err, MP_EUNREACH, "no base reaches the layer: the nearest, base %zu at (%g, %g), is %.4g mm from "
                          "the layer's boundary at (%g, %g), and the robots reach %g mm", best, p->bases[best].x,
                          p->bases[best].y, dbest, j->base_at[best].x, j->base_at[best].y, p->robot.reach);
    for (size_t q = 0; q < l->npolys; q++) {
        j->group[q] = q;
        if (j->r->robots_by_region[q]) continue;
        double nd = HUGE_VAL;
        for (size_t k = 0; k < n; k++) {
            mp_pt b = p->bases[j->base_of[k]];
            double dd = mp__len(b.x - j->region_mid[q].x, b.y - j->region_mid[q].y);
            if (dd < nd) nd = dd, j->group[q] = j->base_region[j->base_of[k]];
        }
    }
    j->plan = 0;
    return (int)n;
}

/* params.bases: each robot's site, the sample of its region nearest to its
 * base's boundary point that no robot took before it. */
static void sites_at_bases(job *j)
{
    for (size_t k = 0; k < (size_t)j->r->robots; k++) {
        size_t b = j->base_of[k], r0 = j->first_ring[j->base_region[b]], r1 = j->first_ring[j->base_region[b] + 1];
        double bd = HUGE_VAL;
        j->site[k] = j->s->ring_off[r0];
        for (size_t i = j->s->ring_off[r0]; i < j->s->ring_off[r1]; i++) {
            int taken = 0;
            for (size_t q = 0; q < k && !taken; q++) taken = j->site[q] == i;
            double dd = mp__len(j->s->pts[i].x - j->base_at[b].x, j->s->pts[i].y - j->base_at[b].y);
            if (!taken && dd < bd) bd = dd, j->site[k] = i;
        }
    }
    j->r->search.placement = "bases";
}

static int cmp_size(const void *a, const void *b)
{
    size_t p = *(const size_t *)a, q = *(const size_t *)b;
    return (p > q) - (p < q);
}

/* The warm sites of a region (warm_genes), and when the region now has more
 * robots than found there, one more site at a time in the middle of the
 * longest run of samples between two sites (the region's samples taken as
 * one cycle).  1 when it has n sites so. */
static int warm_fill(const job *j, size_t lo, size_t hi, size_t n, size_t *genes)
{
    size_t m = warm_genes(j, lo, hi, n, genes), len = hi - lo;
    if (m == 0 || n > len) return 0;
    for (; m < n; m++) {
        size_t *sorted = malloc(sizeof *sorted * m), at = 0, run = 0;
        if (!sorted) return 0;
        memcpy(sorted, genes, sizeof *sorted * m);
        qsort(sorted, m, sizeof *sorted, cmp_size);
        for (size_t q = 0; q < m; q++) {
            size_t a = sorted[q], b = q + 1 < m ? sorted[q + 1] : sorted[0] + len, gap = b - a;
            if (gap > run) run = gap, at = a;
        }
        free(sorted);
        if (run < 2) return 0;
        genes[m] = lo + (at - lo + run / 2) % len;
    }
    return 1;
}

/* Robots that stay put: every region's sites from the warm start (the
 * layer below's sites, cells.h), when each region with two robots or more
 * finds at least one there (warm_fill adds the others); regions with one
 * robot get their middle sample as ever.  1 when every site came so. */
static int warm_sites(job *j)
{
    if (!j->ctx || !j->ctx->warm || !j->faces || j->p->balance == MP_BALANCE_GA) return 0;
    for (size_t p = 0, k = 0; p < j->l->npolys; p++) {
        size_t n = (size_t)j->r->robots_by_region[p];
        size_t lo = j->s->ring_off[j->first_ring[p]], hi = j->s->ring_off[j->first_ring[p + 1]];
        if (n == 1) j->site[k] = middle_sample(j, p);
        else if (n >= 2 && !warm_fill(j, lo, hi, n, j->site + k)) return 0;
        k += n;
    }
    return 1;
}

/* Sites for every region: the GA where a region has two robots or more (sites
 * spread evenly when there are no faces). */
static int place_all(job *j, mp_error *err)
{
    mp_result *r = j->r;
    size_t k = 0;
    r->search.placement = j->faces ? "ga" : "even";
    for (size_t p = 0; p < j->l->npolys; p++) j->gens_total += r->robots_by_region[p] >= 2 ? j->p->generations : 0;
    r->search.ga_objective = r->search.objective = 0;
    for (size_t p = 0; p < j->l->npolys; p++) {
        int n = r->robots_by_region[p];
        size_t lo = j->s->ring_off[j->first_ring[p]], hi = j->s->ring_off[j->first_ring[p + 1]];
        if (n == 1) j->site[k++] = middle_sample(j, p);
        if (n < 2) continue;
        if ((size_t)n > hi - lo)
            return mp__seterr(err, MP_EPARAM, "region %zu needs %d robots and has %zu boundary samples: use more samples",
                              p, n, hi - lo);
        size_t outer = j->s->ring_off[j->first_ring[p] + 1] - lo;
        if (!j->faces && (size_t)n > outer)
            return mp__seterr(err, MP_EPARAM, "region %zu needs %d robots and has %zu samples on its outer ring: use more "
                              "samples", p, n, outer);
        if (!j->faces) {
            even_sites(j, p, (size_t)n, j->site + k);
            k += (size_t)n;
            continue;
        }
        mp__placement pl;
        mp__warm warm = {j->site + k, warm_genes(j, lo, hi, (size_t)n, j->site + k)};
        int rc = mp__place(j->faces, j->s, p, lo, hi, (size_t)n, j->p, j->ctx, &warm, on_generation, j, &pl, err);
        if (rc != MP_OK) return rc;
        memcpy(j->site + k, pl.genes, sizeof *j->site * (size_t)n);
        k += (size_t)n;
        j->gens_done += j->p->generations;
        r->search.generations += pl.generations;
        r->search.evaluations += pl.evaluations;
        r->search.ga_objective += pl.ga_objective;
        r->search.objective += pl.objective;
        free(pl.genes);
    }
    return MP_OK;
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

/* The GA's faces as the balance's evaluator: a cheap first guess of the
 * weights. */
typedef struct faces_eval {
    mp__faces *f;
    size_t region, n;
    const size_t *site;
    const mp_pt *pt;
    int *owner;
    double *L;
} faces_eval;

static int eval_faces(void *user, const double *w, double *areas, double *J)
{
    faces_eval *e = user;
    mp__faces_grow(e->f, e->region, e->site, w, e->n, e->owner, areas);
    mp__faces_borders(e->f, e->owner, e->n, e->L);
    mp__balance_laplacian(e->L, e->pt, e->n, J);
    return 0;
}

/* The exact cells as the evaluator. */
typedef struct power_eval {
    mp__power *pw;
    const mp_pt *pt;
    size_t n;
    int connect;
    mp_error err;
} power_eval;

static int eval_power(void *user, const double *w, double *areas, double *J)
{
    power_eval *e = user;
    return mp__power_cells(e->pw, e->pt, w, e->n, e->connect, areas, J, &e->err) == MP_OK ? 0 : -1;
}

/* Newton on the plain power cells (smooth in the weights) towards
 * targets that are moved, round after round, by what the connected cells
 * still lack (a piece given away is asked for again): w, a get the
 * connected cells of the best round.  Returns the steps, -1 on failure. */
static int balance_raw(power_eval *pe, const mp_pt *pt, size_t m, const double *target, double *w, double *a,
                       double *best)
{
    double *t2 = malloc(sizeof *t2 * m), *ra = malloc(sizeof *ra * m), *bw = malloc(sizeof *bw * m);
    int steps = 0;
    if (!t2 || !ra || !bw) steps = -1;
    if (steps == 0) memcpy(t2, target, sizeof *t2 * m);
    *best = HUGE_VAL;
    int rounds = m <= 64 ? MP_CELLS_ROUNDS : 3; /* (each round is a whole Newton: dear with many robots) */
    for (int round = 0; steps >= 0 && round < rounds; round++) {
        pe->connect = 0;
        int it = mp__balance(eval_power, pe, pt, m, t2, MP_CELLS_EXACT_STEPS, MP_CELLS_EXACT_TOL / 4, w, ra);
        pe->connect = 1;
        if (it < 0 || eval_power(pe, w, a, NULL)) {
            steps = -1;
            break;
        }
        steps += it + 1;
        double e = mp__balance_spread(a, m, target), lo = HUGE_VAL;
        if (e < *best) *best = e, memcpy(bw, w, sizeof *bw * m);
        if (e <= MP_CELLS_EXACT_TOL) break;
        for (size_t k = 0; k < m; k++) t2[k] += MP_CELLS_ROUND_STEP * (target[k] - a[k]), lo = fmin(lo, t2[k]);
        if (!(lo > 0)) break; /* a cell would have to give more than it has */
    }
    if (steps >= 0 && *best < HUGE_VAL) {
        memcpy(w, bw, sizeof *w * m);
        if (eval_power(pe, w, a, NULL)) steps = -1;
    }
    free(t2), free(ra), free(bw);
    return steps;
}

/* Weights for the m >= 2 sites pt of region p (robots k0 ..), by Newton
 * (cells.h): on the faces for a first guess; on the plain power cells
 * (balance_raw); then on the connected cells themselves, whose areas jump
 * where a concavity cuts a cell in two.  When that stops short of the
 * tolerance, the connected cells from zero weights too, and the better of
 * the two (zero weights when neither leaves every cell some area). */
static int balance_region(job *j, mp__power *pw, size_t p, size_t k0, size_t m, const mp_pt *pt, double *w, double *a,
                        mp_error *err)
{
    const double *target = j->target + k0;
    faces_eval fe = {j->faces, p, m, j->site + k0, pt, j->owner, malloc(sizeof(double) * m * m)};
    double *w2 = calloc(m, sizeof *w2), *a2 = malloc(sizeof *a2 * m), e1 = HUGE_VAL;
    int it = !fe.L || !w2 || !a2 ? -1
             : j->faces        ? mp__balance(eval_faces, &fe, pt, m, target, MP_CELLS_FACE_STEPS, MP_CELLS_FACE_TOL, w, a)
                               : 0;
    free(fe.L);
    power_eval pe = {pw, pt, m, 0, {MP_OK, ""}};
    int raw = it < 0 ? 0 : balance_raw(&pe, pt, m, target, w, a, &e1);
    pe.connect = 1;
    int ex = 0, ex2 = 0;
    if (it >= 0 && raw >= 0 && e1 > MP_CELLS_EXACT_TOL) {
        ex = mp__balance(eval_power, &pe, pt, m, target, MP_CELLS_EXACT_STEPS, MP_CELLS_EXACT_TOL, w, a);
        e1 = ex < 0 ? HUGE_VAL : mp__balance_spread(a, m, target);
    }
    if (it >= 0 && raw >= 0 && ex >= 0 && e1 > MP_CELLS_EXACT_TOL) {
        ex2 = mp__balance(eval_power, &pe, pt, m, target, MP_CELLS_EXACT_STEPS, MP_CELLS_EXACT_TOL, w2, a2);
        double e2 = ex2 < 0 ? HUGE_VAL : mp__balance_spread(a2, m, target);
        if (e2 < e1) memcpy(w, w2, sizeof *w * m), e1 = e2;
        if (e1 == HUGE_VAL) memset(w, 0, sizeof *w * m);
    }
    free(w2), free(a2);
    if (it < 0 || raw < 0 || ex < 0 || ex2 < 0) {
        if (pe.err.code == MP_OK) return mp__seterr(err, MP_ENOMEM, "out of memory balancing the cells");
        if (err) *err = pe.err;
        return pe.err.code;
    }
    j->r->balance_iterations += it + raw + ex + ex2;
    return mp__interrupted(j->ctx, err);
}

/* Where the balance stopped short (a concavity cuts a cell whatever the
 * weights), the site of the cell furthest from its target slides along
 * its ring by 1, 2 or 4 samples either way and the region is balanced again;
 * the first slide that helps is kept, up to MP_CELLS_NUDGES balances in
 * all (2 above 64 robots).  a gets the areas of the weights w kept. */
static int nudge_sites(job *j, mp__power *pw, size_t p, size_t k0, size_t m, mp_pt *pt, double *w, double *a,
                       mp_error *err)
{
    const double *target = j->target + k0;
    double e = mp__balance_spread(a, m, target), *w2 = malloc(sizeof *w2 * m), *a2 = malloc(sizeof *a2 * m);
    int rc = w2 && a2 ? MP_OK : mp__seterr(err, MP_ENOMEM, "out of memory balancing the cells"), tries = 0;
    static const long step[] = {1, -1, 2, -2, 4, -4};
    int most = m <= 64 ? MP_CELLS_NUDGES : 2; /* (each try is a whole balance: dear with many robots) */
    while (rc == MP_OK && e > MP_CELLS_EXACT_TOL && tries < most) {
        size_t worst = 0;
        for (size_t k = 1; k < m; k++)
            if (fabs(a[k] / target[k] - 1) > fabs(a[worst] / target[worst] - 1)) worst = k;
        size_t g = j->site[k0 + worst], ring = j->s->ring[g], r0 = j->s->ring_off[ring];
        long len = (long)(j->s->ring_off[ring + 1] - r0);
        int kept = 0;
        for (size_t t = 0; t < sizeof step / sizeof *step && !kept && tries < most && rc == MP_OK; t++) {
            size_t to = r0 + (size_t)((((long)(g - r0) + step[t]) % len + len) % len), clash = 0;
            for (size_t k = 0; k < m; k++) clash |= j->site[k0 + k] == to;
            if (clash) continue;
            tries++;
            j->site[k0 + worst] = to, pt[worst] = j->s->pts[to];
            memcpy(w2, w, sizeof *w2 * m);
            rc = balance_region(j, pw, p, k0, m, pt, w2, a2, err);
            if (rc == MP_OK) rc = mp__power_cells(pw, pt, w2, m, 1, a2, NULL, err);
            double e2 = rc == MP_OK ? mp__balance_spread(a2, m, target) : HUGE_VAL;
            if (e2 < e) {
                e = e2, kept = 1;
                memcpy(w, w2, sizeof *w * m), memcpy(a, a2, sizeof *a * m);
            } else {
                j->site[k0 + worst] = g, pt[worst] = j->s->pts[g];
            }
        }
        if (!kept) break;
    }
    free(w2), free(a2);
    return rc;
}

/* The sites and exact cells of region p, robots k0 .. k0 + m - 1. */
static int cells_of_region(job *j, size_t p, size_t k0, size_t m, double *w, mp_error *err)
{
    mp_result *r = j->r;
    mp__power *pw = NULL;
    mp_pt *pt = malloc(sizeof *pt * m);
    double *a = malloc(sizeof *a * m);
    int rc = MP_OK;
    if (!pt || !a) goto nomem;
    if ((rc = mp__power_new(j->l, p, &pw, err)) != MP_OK) goto out;
    for (size_t k = 0; k < m; k++) pt[k] = j->s->pts[j->site[k0 + k]];
    int exact = j->p->balance != MP_BALANCE_GA && m >= 2;
    if (exact && (rc = balance_region(j, pw, p, k0, m, pt, w + k0, a, err)) != MP_OK) goto out;
    if (exact && (rc = nudge_sites(j, pw, p, k0, m, pt, w + k0, a, err)) != MP_OK) goto out;
    if ((rc = mp__power_cells(pw, pt, exact ? w + k0 : NULL, m, 1, a, NULL, err)) != MP_OK) goto out;
    for (size_t k = 0; k < m; k++) {
        size_t g = j->site[k0 + k], ring = j->s->ring[g];
        double at = j->s->s[g] - j->l->ring_s0[ring]; /* from the file's vertex 0 */
        if (at < 0) at += j->s->perim[ring];
        r->sites[k0 + k] = (mp_site){pt[k].x, pt[k].y, ring, at, g};
        mp_cell *c = &r->cells[k0 + k];
        if (mp__power_cell(pw, k, c) != MP_OK) goto nomem;
        c->robot = j->base_of ? j->base_of[k0 + k] : k0 + k;
        c->from = j->base_of ? j->p->bases[c->robot] : pt[k];
        c->region = p;
        c->weight = exact ? w[k0 + k] : 0;
        j->areas[k0 + k] = c->area;
    }
    j->moved[p] = mp__power_moved(pw);
    goto out;
nomem:
    rc = mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
out:
    mp__power_free(pw);
    free(pt), free(a);
    return rc;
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

/* seam_shift: the targets of a region's robots k0 .. k0 + m - 1 moved up
 * and down by the area a seam as long as the cell is wide (its area's
 * root) sweeps moving seam_shift mm, at most MP_CELLS_STAGGER_MAX of the
 * target (slender cells' seams are shorter than their width): alternately (+1, -1) for an even m;
 * for an odd m by sin(2 pi k / m), so that no two robots next to each
 * other in a ring of them move alike; the region's total kept. */
static void stagger(job *j, size_t k0, size_t m, double area)
{
    double sum = 0;
    for (size_t k = k0; k < k0 + m; k++) {
        double d = fmin(j->p->seam_shift * sqrt(j->target[k]), MP_CELLS_STAGGER_MAX * j->target[k]), i = (double)(k - k0);
        double f = m % 2 ? sin(2 * MP_PI * i / (double)m) : (k - k0) % 2 ? -1 : 1;
        sum += j->target[k] = fmax(j->target[k] + f * d, j->target[k] / 2);
    }
    for (size_t k = k0; k < k0 + m; k++) j->target[k] *= area / sum;
}

/* Each island to a robot of its group (the plan's), largest first: the
 * nearest robot whose taking it keeps the group within the makespan so
 * far, else the one that raises it least; then every robot's target, its
 * cell's area (group_makespan). */
static int assign_islands(job *j)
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
        if (m >= 2 && j->p->seam_shift > 0) stagger(j, k0[p], m, j->region_area[p]);
    }
    free(is), free(k0), free(il), free(scratch);
    return 0;
}

/* The islands into the cells of their robots. */
static int attach_islands(job *j)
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

/* The cells of region p built again (robots k0 .. k0 + m - 1, weights w
 * warm), their islands kept. */
static int rebuild_region(job *j, size_t p, size_t k0, size_t m, double *w, mp_error *err)
{
    for (size_t k = k0; k < k0 + m; k++) {
        mp_cell *c = &j->r->cells[k];
        mp_island *is = c->islands;
        size_t ni = c->nislands;
        c->islands = NULL, c->nislands = 0;
        mp__cell_clear(c);
        c->islands = is, c->nislands = ni;
    }
    int rc = cells_of_region(j, p, k0, m, w, err);
    for (size_t k = k0; k < k0 + m; k++)
        for (size_t i = 0; i < j->r->cells[k].nislands; i++) j->r->cells[k].area += j->r->cells[k].islands[i].area;
    return rc;
}

/* The robots' times for MP_BALANCE_TIME into t (j->clock's, or their
 * print times). */
static int robot_times(job *j, double *t, mp_error *err)
{
    mp_result *r = j->r;
    int rc = MP_OK;
    for (int k = 0; k < r->robots && rc == MP_OK; k++) {
        rc = mp__robot_cell(&j->p->robot, &r->cells[k], err);
        t[k] = r->cells[k].time_s;
    }
    return rc == MP_OK && j->clock ? j->clock(j->cb_user, r, t, err) : rc;
}

/* Every region's cells built again from the targets tg (copied in). */
static int rebuild_all(job *j, const double *tg, double *w, mp_error *err)
{
    int rc = MP_OK;
    memcpy(j->target, tg, sizeof *tg * (size_t)j->r->robots);
    for (size_t p = 0, k0 = 0; p < j->l->npolys && rc == MP_OK; k0 += (size_t)j->r->robots_by_region[p++])
        if (j->r->robots_by_region[p] > 0) rc = rebuild_region(j, p, k0, (size_t)j->r->robots_by_region[p], w, err);
    return rc;
}

/* MP_BALANCE_TIME: round after round, each robot's target area is scaled
 * by its region's mean time over its own (robot_times: the schedule's
 * ends, waits included, or the print times) and the region's cells
 * balanced again from the weights they have, until the times are within
 * MP_CELLS_TIME_TOL or MP_CELLS_TIME_ROUNDS rounds.  The round whose
 * slowest robot ends first is kept: built again from its targets and the
 * weights it was built from (w0: those of the first). */
static int balance_time(job *j, double *w, const double *w0, mp_error *err)
{
    mp_result *r = j->r;
    size_t n = (size_t)r->robots, sz = sizeof *w * n;
    double *t = malloc(sz), *bt = malloc(sz), *bw = malloc(sz), *cw = malloc(sz), t_best = HUGE_VAL;
    int rc = t && bt && bw && cw ? MP_OK : mp__seterr(err, MP_ENOMEM, "out of memory balancing the print times"), last = 1;
    if (rc == MP_OK) memcpy(cw, w0, sz);
    for (int round = 0; rc == MP_OK && round <= MP_CELLS_TIME_ROUNDS; round++) {
        if ((rc = robot_times(j, t, err)) != MP_OK) break;
        double span = 0;
        for (size_t k = 0; k < n; k++) span = fmax(span, t[k]);
        if ((last = span < t_best)) t_best = span, memcpy(bt, j->target, sz), memcpy(bw, cw, sz);
        int changed = 0;
        memcpy(cw, w, sz);
        for (size_t p = 0, k0 = 0; round < MP_CELLS_TIME_ROUNDS && p < j->l->npolys && rc == MP_OK; k0 += (size_t)r->robots_by_region[p++]) {
            size_t m = (size_t)r->robots_by_region[p];
            double lo = HUGE_VAL, hi = 0, mean = 0, sum = 0;
            for (size_t k = k0; k < k0 + m; k++) lo = fmin(lo, t[k]), hi = fmax(hi, t[k]), mean += t[k] / (double)m;
            if (m < 2 || !(lo > 0) || hi <= lo * (1 + MP_CELLS_TIME_TOL)) continue;
            for (size_t k = k0; k < k0 + m; k++) sum += j->target[k] *= sqrt(mean / t[k]); /* (damped) */
            for (size_t k = k0; k < k0 + m; k++) j->target[k] *= j->region_area[p] / sum;
            rc = rebuild_region(j, p, k0, m, w, err);
            changed = 1;
        }
        if (!changed) break;
    }
    if (rc == MP_OK && !last) memcpy(w, bw, sz), rc = rebuild_all(j, bt, w, err);
    for (int k = 0; rc == MP_OK && !last && k < r->robots; k++) rc = mp__robot_cell(&j->p->robot, &r->cells[k], err);
    free(t), free(bt), free(bw), free(cw);
    return rc;
}

/* Sites, cells and islands into the result. */
static int fill_result(job *j, double *w, mp_error *err)
{
    mp_result *r = j->r;
    size_t n = (size_t)r->robots;
    r->sites = calloc(n, sizeof *r->sites);
    r->cells = calloc(n, sizeof *r->cells);
    if (!r->sites || !r->cells || assign_islands(j)) return mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
    double *w0 = j->p->balance == MP_BALANCE_TIME ? malloc(sizeof *w0 * n) : NULL;
    if (j->p->balance == MP_BALANCE_TIME && !w0) return mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
    if (w0) memcpy(w0, w, sizeof *w0 * n);
    for (size_t p = 0, k = 0; p < j->l->npolys; p++) {
        size_t m = (size_t)r->robots_by_region[p];
        int rc = m ? cells_of_region(j, p, k, m, w, err) : MP_OK;
        if (rc != MP_OK) {
            free(w0);
            return rc;
        }
        k += m;
    }
    int rc = attach_islands(j) ? mp__seterr(err, MP_ENOMEM, "out of memory building the cells") : MP_OK;
    if (rc == MP_OK && w0) rc = balance_time(j, w, w0, err);
    free(w0);
    if (rc != MP_OK) return rc;
    for (size_t k = 0; k < n; k++) r->cells[k].share = r->cells[k].area / j->l->area;
    for (size_t p = 0; p < j->l->npolys; p++) r->pieces_moved += j->moved[p];
    return MP_OK;
}

/* What fill_result built, undone (the warm try that did not balance). */
static void unfill(job *j, double *w)
{
    mp_result *r = j->r;
    for (size_t k = 0; r->cells && k < (size_t)r->robots; k++) mp__cell_clear(&r->cells[k]);
    free(r->cells), free(r->sites), free(j->target);
    r->cells = NULL, r->sites = NULL, j->target = NULL;
    r->pieces_moved = 0;
    r->balance_iterations = 0;
    memset(j->moved, 0, sizeof *j->moved * j->l->npolys);
    memset(w, 0, sizeof *w * (size_t)r->robots);
}

/* The balance of the cells' areas: 0, or -1 when memory runs out. */
static int imbalance(mp_result *r)
{
    size_t n = (size_t)r->robots;
    double lo = HUGE_VAL, hi = 0, mean = 0, var = 0, *a = malloc(sizeof *a * n);
    if (!a) return -1;
    for (size_t k = 0; k < n; k++) {
        double b = r->cells[k].area;
        lo = fmin(lo, b);
        hi = fmax(hi, b);
        mean += b;
        a[k] = b;
    }
    mean /= (double)n;
    for (size_t k = 0; k < n; k++) var += (r->cells[k].area - mean) * (r->cells[k].area - mean);
    var /= (double)n;
    r->imbalance.max_over_min = lo > 0 ? hi / lo : HUGE_VAL;
    r->imbalance.efficiency = hi > 0 ? mean / hi : 0; /* (layer / N) over the largest robot's work */
    r->imbalance.range_over_mean = (hi - lo) / mean;
    r->imbalance.cv = sqrt(var) / mean;
    r->imbalance.objective = mp__imbalance_objective(a, n);
    r->imbalance.within_regions = 1;
    for (size_t p = 0; p < r->nregions; p++) { /* cells are listed region by region */
        double plo = HUGE_VAL, phi = 0;
        for (size_t k = 0; k < n; k++)
            if (r->cells[k].region == p) plo = fmin(plo, r->cells[k].area), phi = fmax(phi, r->cells[k].area);
        if (phi > 0) r->imbalance.within_regions = fmax(r->imbalance.within_regions, plo > 0 ? phi / plo : HUGE_VAL);
    }
    free(a);
    return 0;
}

/* The placement samples and their faces: faces of about MP_CELLS_GA_SHARE
 * of the smallest cell (h = sqrt of that area; at most about
 * MP_CELLS_GA_FACES of them), boundary samples every h / MP_CELLS_GA_FINE
 * mm. */
static int make_faces(job *j, mp_error *err)
{
    double cell = HUGE_VAL; /* the smallest cell a region will have */
    for (size_t p = 0; p < j->l->npolys; p++)
        if (j->r->robots_by_region[p] > 0) cell = fmin(cell, j->region_area[p] / j->r->robots_by_region[p]);
    double h = sqrt(fmax(cell * MP_CELLS_GA_SHARE, j->l->area / MP_CELLS_GA_FACES));
    size_t want = (size_t)ceil(mp__layer_perimeter(j->l) / h * MP_CELLS_GA_FINE);
    size_t least = (size_t)j->r->robots * MP_CELLS_MIN_SAMPLES_PER_ROBOT;
    if (want < least) want = least;
    if (want > MP_MAX_SAMPLES) want = MP_MAX_SAMPLES;
    int rc = mp__samples_build(j->l, want, 0, &j->s, err);
    if (rc != MP_OK) return rc;
    return mp__faces_build(j->l, j->bi, j->s, h * h, &j->faces, err);
}

/* The cost model: the placement's work is, per region with a GA, its faces
 * times the evaluations (population x (generations + 1), plus the
 * refinement's budget); past ctx->max_work (MP_DEFAULT_MAX_WORK when 0)
 * the job is refused before it starts, with the figures and what to change. */
static int check_work(job *j, mp_error *err)
{
    const mp_params *p = j->p;
    double evals = (double)p->population * (p->generations + 1) + (p->refine ? mp__place_refine_budget() : 0);
    double work = 0;
    size_t faces = 0;
    double limit = j->ctx && j->ctx->max_work > 0 ? j->ctx->max_work : MP_DEFAULT_MAX_WORK;
    for (size_t q = 0; q < j->l->npolys; q++)
        if (j->r->robots_by_region[q] >= 2) work += (double)mp__faces_in_region(j->faces, q) * evals, faces += mp__faces_in_region(j->faces, q);
    if (work <= limit) return MP_OK;
    return mp__seterr(err, MP_ETOOLARGE,
                      "placing %d robots would take about %.2g face evaluations (%zu faces x %.0f evaluations; the "
                      "limit is %.3g, max_work): lower population or generations, turn refine off, or ask for "
                      "fewer robots",
                      j->r->robots, work, faces, evals, limit);
}

int mp__cells_build(const mp__layer *l, const mp__bindex *bi, int robots, const mp_params *p, const mp_ctx *ctx,
                    mp__cells_progress_fn cb, mp__cells_time_fn clock, void *cb_user, mp_result *r, mp_error *err)
{
    job j = {l, bi, p, ctx, r, NULL, NULL, NULL, 0, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, cb, clock, cb_user, 0, 0,
             NULL, NULL, NULL, NULL};
    double *w = NULL;
    int rc = MP_ENOMEM;
    r->nregions = l->npolys;
    r->robots_by_region = calloc(l->npolys, sizeof *r->robots_by_region);
    j.group = malloc(sizeof *j.group * l->npolys);
    j.rider = malloc(sizeof *j.rider * l->npolys);
    if (!r->robots_by_region || !j.group || !j.rider || measure_regions(&j)) goto nomem;
    r->robots_from_selection = robots;
    if (robots < 1 || robots > MP_MAX_ROBOTS) {
        rc = mp__seterr(err, MP_ETOOLARGE, "the layer asks for %d robots; the limit is %d (max_robots caps it)",
                        robots, MP_MAX_ROBOTS);
        goto out;
    }
    j.moved = calloc(l->npolys, sizeof *j.moved);
    if (!j.moved) goto nomem;
    r->robots = p->nbases ? bases_robots(&j, err) : share_robots(&j, robots);
    if (p->nbases && r->robots <= 0) {
        rc = err ? err->code : MP_ENOMEM;
        goto out;
    }
    if (r->robots < 0) goto nomem;
    rc = make_faces(&j, err);
    if (rc == MP_EGEOM && j.s) { /* the faces failed (faces.h): even sites, then the exact cells as ever */
        rc = MP_OK;
        if (err) err->code = MP_OK, err->msg[0] = 0;
    }
    if (rc != MP_OK) goto out;
    if (j.faces && (rc = check_work(&j, err)) != MP_OK) goto out;
    j.site = malloc(sizeof *j.site * (size_t)r->robots);
    j.areas = malloc(sizeof *j.areas * (size_t)r->robots);
    j.owner = malloc(sizeof *j.owner * (j.faces ? mp__faces_count(j.faces) : 1));
    if (!j.site || !j.areas || !j.owner) goto nomem;
    if (!(w = calloc((size_t)r->robots, sizeof *w))) goto nomem;
    if (!p->nbases && warm_sites(&j)) { /* robots stay put when their cells balance as well (cells.h) */
        int64_t t_warm = mp_now_ns();
        if ((rc = fill_result(&j, w, err)) == MP_OK && imbalance(r)) goto nomem;
        if (rc == MP_OK && r->imbalance.within_regions <= 1 + MP_CELLS_WARM_TOL) {
            r->search.placement = "warm";
            r->timing_ms.cells = (double)(mp_now_ns() - t_warm) / 1e6;
            goto out;
        }
        if (rc != MP_OK && rc != MP_EGEOM) goto out;
        if (err) err->code = MP_OK, err->msg[0] = 0;
        unfill(&j, w);
    }
    if (p->nbases) sites_at_bases(&j);
    else if ((rc = place_all(&j, err)) != MP_OK) goto out;
    if ((rc = mp__interrupted(ctx, err)) != MP_OK) goto out;
    int64_t t_cells = mp_now_ns();
    if ((rc = fill_result(&j, w, err)) == MP_OK && imbalance(r)) goto nomem;
    r->timing_ms.cells = (double)(mp_now_ns() - t_cells) / 1e6;
    goto out;
nomem:
    rc = mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
out:
    free(w);
    free(j.region_area), free(j.region_mid), free(j.first_ring), free(j.site), free(j.owner), free(j.areas);
    free(j.group), free(j.rider), free(j.target), free(j.moved), free(j.base_of), free(j.base_at), free(j.base_region);
    mp__faces_free(j.faces);
    mp__samples_free(j.s);
    return rc;
}
