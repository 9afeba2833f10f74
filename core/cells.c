/*
 * cells.c - robots per part, sites and cells (cells.h).
 */
#include "cells.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "balance.h"
#include "error.h"
#include "faces.h"
#include "place.h"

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

/* What the stages share. */
typedef struct job {
    const mp__layer *l;
    const mp__bindex *bi;
    const mp_params *p;
    const mp_ctx *ctx;
    mp_result *r;
    double *part_area;  /* per polygon, mm^2 */
    mp_pt *part_mid;    /* area centroid per polygon */
    size_t *first_ring; /* per polygon: its rings are first_ring[p] .. first_ring[p + 1] */
    mp__samples *s;     /* placement samples */
    mp__faces *faces;
    size_t *site;       /* sample index per robot */
    int *owner;         /* per face */
    double *areas;      /* per robot: its cell (islands apart) */
    mp__cells_progress_fn cb;
    void *cb_user;
    int gens_done, gens_total;
} job;

/* Areas and centroids of the parts. */
static int measure_parts(job *j)
{
    const mp__layer *l = j->l;
    size_t np = l->npolys;
    j->part_area = calloc(np, sizeof *j->part_area);
    j->part_mid = calloc(np, sizeof *j->part_mid);
    j->first_ring = calloc(np + 1, sizeof *j->first_ring);
    if (!j->part_area || !j->part_mid || !j->first_ring) return -1;
    double (*m)[2] = calloc(np, sizeof *m);
    if (!m) return -1;
    mp_pt o = l->pts[0];
    for (size_t k = 0; k < l->nrings; k++) {
        size_t p = l->ring_poly[k], a = l->ring_off[k], b = l->ring_off[k + 1];
        if (!l->ring_hole[k]) j->first_ring[p] = k;
        for (size_t i = a; i < b; i++) {
            mp_pt u = l->pts[i], v = l->pts[i + 1 < b ? i + 1 : a];
            double ux = u.x - o.x, uy = u.y - o.y, vx = v.x - o.x, vy = v.y - o.y, w = ux * vy - vx * uy;
            j->part_area[p] += w / 2;
            m[p][0] += (ux + vx) * w, m[p][1] += (uy + vy) * w;
        }
    }
    j->first_ring[np] = l->nrings;
    for (size_t p = 0; p < np; p++)
        j->part_mid[p] = (mp_pt){o.x + m[p][0] / (6 * j->part_area[p]), o.y + m[p][1] / (6 * j->part_area[p])};
    free(m);
    return 0;
}

/* Robots per part (module comment); returns the total.  The parts that get
 * robots are those of at least min_part_area of the layer, or, when there
 * is none, the `robots` largest ones. */
static int share_robots(job *j, int robots)
{
    const mp__layer *l = j->l;
    size_t np = l->npolys, eligible = 0;
    int *n = j->r->robots_by_part;
    double want = 0;
    for (size_t p = 0; p < np; p++) {
        n[p] = 0;
        eligible += j->part_area[p] >= j->p->min_part_area * l->area;
    }
    size_t *order = malloc(sizeof *order * np);
    if (!order) return -1;
    for (size_t p = 0; p < np; p++) order[p] = p;
    if (eligible == 0) { /* every part is small: the largest ones get a robot each */
        size_t m = 0; /* a partial selection sort: only the first robots matter */
        eligible = (size_t)robots < np ? (size_t)robots : np;
        for (; m < eligible; m++) {
            size_t best = m;
            for (size_t q = m + 1; q < np; q++)
                if (j->part_area[order[q]] > j->part_area[order[best]]) best = q;
            size_t t = order[m];
            order[m] = order[best], order[best] = t;
        }
    } else {
        size_t m = 0;
        for (size_t p = 0; p < np; p++)
            if (j->part_area[p] >= j->p->min_part_area * l->area) order[m++] = p;
    }
    for (size_t k = 0; k < eligible; k++) want += j->part_area[order[k]];
    int used = 0;
    for (size_t k = 0; k < eligible; k++) {
        size_t p = order[k];
        n[p] = (int)floor((double)robots * j->part_area[p] / want);
        if (n[p] < 1) n[p] = 1;
        used += n[p];
    }
    while (used < robots) { /* the rest to the largest remainders (the first part on ties) */
        size_t best = np;
        double gap = -HUGE_VAL;
        for (size_t p = 0; p < np; p++) {
            if (n[p] == 0) continue;
            double g = (double)robots * j->part_area[p] / want - (double)n[p];
            if (g > gap) gap = g, best = p;
        }
        n[best]++;
        used++;
    }
    free(order);
    return used;
}

static void on_generation(void *user, int generation, int generations, double best)
{
    job *j = user;
    (void)generations;
    if (j->cb) j->cb(j->cb_user, j->gens_done + generation, j->gens_total, best);
}

/* The sample of part p's outer ring nearest to the part's centroid: the
 * site of a part with one robot. */
static size_t middle_sample(const job *j, size_t p)
{
    size_t r = j->first_ring[p], a = j->s->ring_off[r], b = j->s->ring_off[r + 1], best = a;
    double bd = HUGE_VAL;
    for (size_t i = a; i < b; i++) {
        mp_pt q = j->s->pts[i];
        double d = mp__len(q.x - j->part_mid[p].x, q.y - j->part_mid[p].y);
        if (d < bd) bd = d, best = i;
    }
    return best;
}

/* The warm start of part p (samples [lo, hi)): the nearest sample of the
 * layer to each of the warm result's sites, when it is in the part, at
 * most n, in the warm result's robot order.  Returns how many. */
static size_t warm_genes(const job *j, size_t lo, size_t hi, size_t n, size_t *genes)
{
    const mp_result *w = j->ctx ? j->ctx->warm : NULL;
    size_t m = 0;
    for (size_t k = 0; w && k < (size_t)w->robots && m < n; k++) {
        size_t best = 0;
        double bd = HUGE_VAL;
        for (size_t i = 0; i < j->s->n; i++) {
            double d = mp__len(j->s->pts[i].x - w->sites[k].x, j->s->pts[i].y - w->sites[k].y);
            if (d < bd) bd = d, best = i;
        }
        int seen = best < lo || best >= hi;
        for (size_t q = 0; q < m && !seen; q++) seen = genes[q] == best;
        if (!seen) genes[m++] = best;
    }
    return m;
}

/* Sites for every part: the GA where a part has two robots or more. */
static int place_all(job *j, mp_error *err)
{
    mp_result *r = j->r;
    size_t k = 0;
    for (size_t p = 0; p < j->l->npolys; p++) j->gens_total += r->robots_by_part[p] >= 2 ? j->p->generations : 0;
    r->search.ga_objective = r->search.objective = 0;
    for (size_t p = 0; p < j->l->npolys; p++) {
        int n = r->robots_by_part[p];
        size_t lo = j->s->ring_off[j->first_ring[p]], hi = j->s->ring_off[j->first_ring[p + 1]];
        if (n == 1) j->site[k++] = middle_sample(j, p);
        if (n < 2) continue;
        if ((size_t)n > hi - lo)
            return mp__seterr(err, MP_EPARAM, "part %zu needs %d robots and has %zu boundary samples: use more samples",
                              p, n, hi - lo);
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
    is->part = p;
    is->area = j->part_area[p];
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

/* Sites, cells and islands into the result. */
static int fill_result(job *j, const double *w, mp_error *err)
{
    mp_result *r = j->r;
    size_t n = (size_t)r->robots;
    r->sites = calloc(n, sizeof *r->sites);
    r->cells = calloc(n, sizeof *r->cells);
    if (!r->sites || !r->cells) goto nomem;
    for (size_t k = 0; k < n; k++) {
        size_t g = j->site[k], ring = j->s->ring[g];
        double at = j->s->s[g] - j->l->ring_s0[ring]; /* from the file's vertex 0 */
        if (at < 0) at += j->s->perim[ring];
        r->sites[k] = (mp_site){j->s->pts[g].x, j->s->pts[g].y, ring, at, g};
        mp_cell *c = &r->cells[k];
        if (mp__faces_cell(j->faces, j->owner, (int)k, c) != MP_OK) goto nomem;
        c->area = j->areas[k]; /* the same faces' areas the optimiser added up */
        c->robot = k;
        c->part = j->l->ring_poly[ring];
        c->weight = w ? w[k] : 0;
    }
    for (size_t p = 0; p < j->l->npolys; p++) { /* islands: to the robot whose site is nearest */
        if (r->robots_by_part[p] > 0) continue;
        size_t best = 0;
        double bd = HUGE_VAL;
        for (size_t k = 0; k < n; k++) {
            double d = mp__len(r->sites[k].x - j->part_mid[p].x, r->sites[k].y - j->part_mid[p].y);
            if (d < bd) bd = d, best = k;
        }
        mp_cell *c = &r->cells[best];
        mp_island *is = realloc(c->islands, sizeof *is * (c->nislands + 1));
        if (!is) goto nomem;
        c->islands = is;
        memset(&is[c->nislands], 0, sizeof *is);
        if (island_of(j, p, &is[c->nislands++])) goto nomem;
        c->area += j->part_area[p];
    }
    for (size_t k = 0; k < n; k++) r->cells[k].share = r->cells[k].area / j->l->area;
    return MP_OK;
nomem:
    return mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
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
    r->imbalance.range_over_mean = (hi - lo) / mean;
    r->imbalance.cv = sqrt(var) / mean;
    r->imbalance.objective = mp__imbalance_objective(a, n);
    r->imbalance.within_parts = 1;
    for (size_t p = 0; p < r->nparts; p++) { /* cells are listed part by part */
        double plo = HUGE_VAL, phi = 0;
        for (size_t k = 0; k < n; k++)
            if (r->cells[k].part == p) plo = fmin(plo, r->cells[k].area), phi = fmax(phi, r->cells[k].area);
        if (phi > 0) r->imbalance.within_parts = fmax(r->imbalance.within_parts, plo > 0 ? phi / plo : HUGE_VAL);
    }
    free(a);
    return 0;
}

/* The placement samples and their faces: faces of about `share` of the
 * smallest cell (h = sqrt of that area), boundary samples every h / fine
 * mm (fine sites for the GA, fine = 1 after it). */
static int make_faces(job *j, double share, double fine, double most, mp_error *err)
{
    mp__samples_free(j->s);
    mp__faces_free(j->faces);
    j->s = NULL, j->faces = NULL;
    double cell = HUGE_VAL; /* the smallest cell a part will have */
    for (size_t p = 0; p < j->l->npolys; p++)
        if (j->r->robots_by_part[p] > 0) cell = fmin(cell, j->part_area[p] / j->r->robots_by_part[p]);
    double h = sqrt(fmax(cell * share, j->l->area / most)), perim = 0;
    for (size_t k = 0; k < j->l->nrings; k++)
        for (size_t i = j->l->ring_off[k], b = j->l->ring_off[k + 1]; i < b; i++) {
            mp_pt u = j->l->pts[i], v = j->l->pts[i + 1 < b ? i + 1 : j->l->ring_off[k]];
            perim += mp__len(v.x - u.x, v.y - u.y);
        }
    size_t want = (size_t)ceil(perim / h * fine), least = (size_t)j->r->robots * MP_CELLS_MIN_SAMPLES_PER_ROBOT;
    if (want < least) want = least;
    if (want > MP_MAX_SAMPLES) want = MP_MAX_SAMPLES;
    int rc = mp__samples_build(j->l, want, 0, &j->s, err);
    if (rc != MP_OK) return rc;
    return mp__faces_build(j->l, j->bi, j->s, h * h, &j->faces, err);
}

/* Finer faces for the exact balance, the sites moved to the nearest of
 * the new samples along their ring. */
static int refine_faces(job *j, mp_error *err)
{
    const mp__samples *old = j->s;
    size_t n = (size_t)j->r->robots;
    double *at = malloc(sizeof *at * n);
    size_t *ring = malloc(sizeof *ring * n);
    if (!at || !ring) {
        free(at), free(ring);
        return mp__seterr(err, MP_ENOMEM, "out of memory refining the faces");
    }
    for (size_t k = 0; k < n; k++) at[k] = old->s[j->site[k]], ring[k] = old->ring[j->site[k]];
    j->s = NULL; /* kept for the sites until the new samples exist */
    mp__faces_free(j->faces);
    j->faces = NULL;
    int rc = make_faces(j, MP_CELLS_EXACT_SHARE, 1, MP_CELLS_EXACT_FACES, err);
    mp__samples_free((mp__samples *)old);
    if (rc == MP_OK) {
        free(j->owner);
        j->owner = malloc(sizeof *j->owner * mp__faces_count(j->faces));
        if (!j->owner) rc = mp__seterr(err, MP_ENOMEM, "out of memory refining the faces");
    }
    for (size_t k = 0; rc == MP_OK && k < n; k++) {
        size_t a = j->s->ring_off[ring[k]], m = j->s->ring_off[ring[k] + 1] - a;
        size_t i = (size_t)llround(at[k] / j->s->perim[ring[k]] * (double)m) % m;
        j->site[k] = a + i;
    }
    for (size_t k = 0; rc == MP_OK && k < n; k++) /* two sites on one sample: the next free one */
        for (size_t q = 0; q < k; q++)
            if (j->site[q] == j->site[k]) {
                size_t a = j->s->ring_off[ring[k]], m = j->s->ring_off[ring[k] + 1] - a;
                j->site[k] = a + (j->site[k] - a + 1) % m;
                q = (size_t)-1;
            }
    free(at), free(ring);
    return rc;
}

/* Newton on the weights of every part with two robots or more. */
static int balance_parts(job *j, double *w, int steps, double tol, mp_error *err)
{
    size_t k = 0, n = (size_t)j->r->robots;
    mp_pt *pt = malloc(sizeof *pt * n);
    double *a = malloc(sizeof *a * n);
    if (!pt || !a) {
        free(pt), free(a);
        return mp__seterr(err, MP_ENOMEM, "out of memory balancing the cells");
    }
    for (size_t i = 0; i < n; i++) pt[i] = j->s->pts[j->site[i]];
    for (size_t p = 0; p < j->l->npolys; p++) {
        size_t m = (size_t)j->r->robots_by_part[p];
        int rc = mp__interrupted(j->ctx, err);
        if (rc != MP_OK) {
            free(pt), free(a);
            return rc;
        }
        if (m >= 2) {
            int it = mp__balance(j->faces, p, j->site + k, pt + k, m, j->part_area[p] / (double)m, steps, tol, w + k,
                                 j->owner, a);
            if (it < 0) {
                free(pt), free(a);
                return mp__seterr(err, MP_ENOMEM, "out of memory balancing the cells");
            }
            j->r->balance_iterations += it;
        }
        k += m;
    }
    free(pt), free(a);
    return mp__interrupted(j->ctx, err);
}

/* The cost model: the placement's work is, per part with a GA, its faces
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
        if (j->r->robots_by_part[q] >= 2) work += (double)mp__faces_in_part(j->faces, q) * evals, faces += mp__faces_in_part(j->faces, q);
    if (work <= limit) return MP_OK;
    return mp__seterr(err, MP_ETOOLARGE,
                      "placing %d robots would take about %.2g face evaluations (%zu faces x %.0f evaluations; the "
                      "limit is %.3g, max_work): lower population or generations, turn refine off, or ask for "
                      "fewer robots",
                      j->r->robots, work, faces, evals, limit);
}

/* The cells of all the robots, part by part, into j->owner and j->areas. */
static int grow_all(job *j, const double *w)
{
    size_t nf = mp__faces_count(j->faces), k = 0;
    int *own = malloc(sizeof *own * nf);
    if (!own) return -1;
    for (size_t i = 0; i < nf; i++) j->owner[i] = -1;
    for (size_t p = 0; p < j->l->npolys; p++) {
        size_t m = (size_t)j->r->robots_by_part[p];
        if (m == 0) continue;
        mp__faces_grow(j->faces, p, j->site + k, w ? w + k : NULL, m, own, j->areas + k);
        for (size_t i = 0; i < nf; i++)
            if (own[i] >= 0) j->owner[i] = own[i] + (int)k;
        k += m;
    }
    free(own);
    return 0;
}

int mp__cells_build(const mp__layer *l, const mp__bindex *bi, int robots, const mp_params *p, const mp_ctx *ctx,
                    mp__cells_progress_fn cb, void *cb_user, mp_result *r, mp_error *err)
{
    job j = {l, bi, p, ctx, r, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, cb, cb_user, 0, 0};
    double *w = NULL;
    int rc = MP_ENOMEM;
    r->nparts = l->npolys;
    r->robots_by_part = calloc(l->npolys, sizeof *r->robots_by_part);
    if (!r->robots_by_part || measure_parts(&j)) goto nomem;
    r->robots_from_selection = robots;
    r->robots = share_robots(&j, robots);
    if (r->robots < 0) goto nomem;
    if (r->robots > MP_MAX_ROBOTS) {
        rc = mp__seterr(err, MP_ETOOLARGE, "%d parts need robots of their own (%d robots); the limit is %d",
                        r->robots, r->robots, MP_MAX_ROBOTS);
        goto out;
    }
    if ((rc = make_faces(&j, MP_CELLS_GA_SHARE, MP_CELLS_GA_FINE, MP_CELLS_GA_FACES, err)) != MP_OK) goto out;
    if ((rc = check_work(&j, err)) != MP_OK) goto out;
    j.site = malloc(sizeof *j.site * (size_t)r->robots);
    j.areas = malloc(sizeof *j.areas * (size_t)r->robots);
    j.owner = malloc(sizeof *j.owner * mp__faces_count(j.faces));
    if (!j.site || !j.areas || !j.owner) goto nomem;
    if ((rc = place_all(&j, err)) != MP_OK) goto out;
    if ((rc = mp__interrupted(ctx, err)) != MP_OK) goto out;
    int64_t t_cells = mp__now_ns();
    if (p->balance == MP_BALANCE_EXACT) {
        if (!(w = calloc((size_t)r->robots, sizeof *w))) goto nomem;
        if ((rc = refine_faces(&j, err)) != MP_OK) goto out;
        if ((rc = balance_parts(&j, w, MP_CELLS_EXACT_STEPS, MP_CELLS_EXACT_TOL, err)) != MP_OK) goto out;
    }
    if (grow_all(&j, w)) goto nomem;
    if ((rc = fill_result(&j, w, err)) == MP_OK && imbalance(r)) goto nomem;
    r->timing_ms.cells = (double)(mp__now_ns() - t_cells) / 1e6;
    goto out;
nomem:
    rc = mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
out:
    free(w);
    free(j.part_area), free(j.part_mid), free(j.first_ring), free(j.site), free(j.owner), free(j.areas);
    mp__faces_free(j.faces);
    mp__samples_free(j.s);
    return rc;
}
