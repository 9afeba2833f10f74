/*
 * cells.c - a layer's cells (cells.h): the regions' robots (regions.c)
 * and sites (sites.c), then the power cells balanced (exact areas, or
 * print times), the result filled and measured.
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
    if (!r->sites || !r->cells || mp__regions_assign_islands(j)) return mp__seterr(err, MP_ENOMEM, "out of memory building the cells");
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
    int rc = mp__regions_attach_islands(j) ? mp__seterr(err, MP_ENOMEM, "out of memory building the cells") : MP_OK;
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
    if (!r->robots_by_region || !j.group || !j.rider || mp__regions_measure(&j)) goto nomem;
    r->robots_from_selection = robots;
    if (robots < 1 || robots > MP_MAX_ROBOTS) {
        rc = mp__seterr(err, MP_ETOOLARGE, "the layer asks for %d robots; the limit is %d (max_robots caps it)",
                        robots, MP_MAX_ROBOTS);
        goto out;
    }
    j.moved = calloc(l->npolys, sizeof *j.moved);
    if (!j.moved) goto nomem;
    r->robots = p->nbases ? mp__sites_bases_robots(&j, err) : mp__regions_share(&j, robots);
    if (p->nbases && r->robots <= 0) {
        rc = err ? err->code : MP_ENOMEM;
        goto out;
    }
    if (r->robots < 0) goto nomem;
    rc = mp__sites_faces(&j, err);
    if (rc == MP_EGEOM && j.s) { /* the faces failed (faces.h): even sites, then the exact cells as ever */
        rc = MP_OK;
        if (err) err->code = MP_OK, err->msg[0] = 0;
    }
    if (rc != MP_OK) goto out;
    if (j.faces && (rc = mp__sites_check_work(&j, err)) != MP_OK) goto out;
    j.site = malloc(sizeof *j.site * (size_t)r->robots);
    j.areas = malloc(sizeof *j.areas * (size_t)r->robots);
    j.owner = malloc(sizeof *j.owner * (j.faces ? mp__faces_count(j.faces) : 1));
    if (!j.site || !j.areas || !j.owner) goto nomem;
    if (!(w = calloc((size_t)r->robots, sizeof *w))) goto nomem;
    if (!p->nbases && mp__sites_warm(&j)) { /* robots stay put when their cells balance as well (cells.h) */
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
    if (p->nbases) mp__sites_at_bases(&j);
    else if ((rc = mp__sites_place(&j, err)) != MP_OK) goto out;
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
