/*
 * check.c - the invariants of a result (check.h).
 */
#include "check.h"

#include <math.h>
#include <stdlib.h>

#include "errors.h"

#define BROKEN(...) mp__seterr(err, MP_EINTERNAL, "the result breaks its invariants: " __VA_ARGS__)

static double ring_area(const mp_cell_ring *g)
{
    double a = 0;
    for (size_t i = 0; i < g->n; i++) {
        mp_pt u = g->pts[i], v = g->pts[(i + 1) % g->n];
        a += (u.x - g->pts[0].x) * (v.y - g->pts[0].y) - (v.x - g->pts[0].x) * (u.y - g->pts[0].y);
    }
    return a / 2;
}

/* Signed area of a polygon: outer ring less its holes, whatever the
 * orientation of each. */
static double poly_area(const mp_cell_poly *p)
{
    double a = 0;
    for (size_t r = 0; r < p->nrings; r++) a += r == 0 ? fabs(ring_area(&p->rings[r])) : -fabs(ring_area(&p->rings[r]));
    return a;
}

static double seg_dist(mp_pt p, mp_pt a, mp_pt b)
{
    double dx = b.x - a.x, dy = b.y - a.y, L2 = dx * dx + dy * dy;
    double t = L2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / L2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return mp__len(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

/* Distance from p to polygon c (0 inside). */
static double poly_dist(const mp_cell_poly *c, mp_pt p)
{
    double best = HUGE_VAL;
    int inside = 0;
    for (size_t r = 0; r < c->nrings; r++) {
        const mp_cell_ring *g = &c->rings[r];
        for (size_t i = 0; i < g->n; i++) best = fmin(best, seg_dist(p, g->pts[i], g->pts[(i + 1) % g->n]));
        inside ^= mp__pt_in_ring(g->pts, g->n, p);
    }
    return inside ? 0 : best;
}

static int check_counts(const mp_params *p, const mp_result *r, mp_error *err)
{
    int want = (p->robots > 0 ? p->robots : r->robots_from_selection) + r->robots_for_reach, sum = 0;
    if ((!p->nbases && r->robots != want) || r->robots < 1) return BROKEN("%d robots where %d were asked for", r->robots, want);
    for (size_t q = 0; q < r->nregions; q++) sum += r->robots_by_region[q];
    if (sum != r->robots) return BROKEN("robots by region add up to %d, not %d", sum, r->robots);
    for (int k = 1; k < r->robots; k++)
        if (r->cells[k].region < r->cells[k - 1].region) return BROKEN("cell %d is listed out of region order", k);
    for (int k = 0; k < r->robots; k++)
        if (r->cells[k].region >= r->nregions || r->robots_by_region[r->cells[k].region] == 0)
            return BROKEN("cell %d is in region %zu, which has no robots", k, r->cells[k].region);
    return MP_OK;
}

int mp__check_result(const mp__layer *l, const mp_params *p, const mp_result *r, mp_error *err)
{
    int rc = check_counts(p, r, err);
    if (rc != MP_OK) return rc;
    double diag = mp__len(l->bbox[2] - l->bbox[0], l->bbox[3] - l->bbox[1]), dtol = MP_CHECK_LENGTH * diag;
    double atol = MP_CHECK_AREA * l->area + mp__layer_perimeter(l) * dtol, total = 0;
    int *seen = calloc(r->nregions ? r->nregions : 1, sizeof *seen);
    if (!seen) return mp__seterr(err, MP_ENOMEM, "out of memory checking the result");
    for (int k = 0; k < r->robots && rc == MP_OK; k++) {
        const mp_cell *c = &r->cells[k];
        double own = c->npolys == 1 ? poly_area(&c->polys[0]) : 0, work = own;
        if (c->npolys != 1 || !c->connected)
            rc = BROKEN("cell %d is %zu polygons, not one connected polygon", k, c->npolys);
        else if (!(own > 0))
            rc = BROKEN("cell %d is empty (area %.3g mm^2)", k, own);
        else if (c->site_inside && poly_dist(&c->polys[0], (mp_pt){r->sites[k].x, r->sites[k].y}) > dtol)
            rc = BROKEN("site %d at (%.6g, %.6g) is %.3g mm from its cell, which says it holds it", k, r->sites[k].x,
                        r->sites[k].y, poly_dist(&c->polys[0], (mp_pt){r->sites[k].x, r->sites[k].y}));
        for (size_t i = 0; i < c->nislands && rc == MP_OK; i++) {
            size_t q = c->islands[i].region;
            if (q >= r->nregions || r->robots_by_region[q] != 0 || seen[q]++)
                rc = BROKEN("island %zu of cell %d (region %zu) has robots or is printed twice", i, k, q);
            work += poly_area(&c->islands[i].poly);
        }
        if (rc == MP_OK && fabs(work - c->area) > atol)
            rc = BROKEN("cell %d says %.9g mm^2 of work, its polygons hold %.9g", k, c->area, work);
        total += work;
    }
    for (size_t q = 0; q < r->nregions && rc == MP_OK; q++)
        if (r->robots_by_region[q] == 0 && !seen[q]) rc = BROKEN("region %zu has no robot and no robot prints it", q);
    if (rc == MP_OK && fabs(total - l->area) > atol)
        rc = BROKEN("the cells and islands cover %.9g mm^2 of a %.9g mm^2 layer", total, l->area);
    free(seen);
    return rc;
}
