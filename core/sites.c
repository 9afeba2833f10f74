/*
 * sites.c - where the robots' sites go (cells_private.h): the GA's faces
 * and cost check, sites from the bases, warm sites from the layer below,
 * or the genetic algorithm (place.h), region by region.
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
int mp__sites_bases_robots(job *j, mp_error *err)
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
void mp__sites_at_bases(job *j)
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
int mp__sites_warm(job *j)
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
int mp__sites_place(job *j, mp_error *err)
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

/* The placement samples and their faces: faces of about MP_CELLS_GA_SHARE
 * of the smallest cell (h = sqrt of that area; at most about
 * MP_CELLS_GA_FACES of them), boundary samples every h / MP_CELLS_GA_FINE
 * mm. */
int mp__sites_faces(job *j, mp_error *err)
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
int mp__sites_check_work(job *j, mp_error *err)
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
