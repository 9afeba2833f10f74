/*
 * partition.c - the pipeline: validate, MAT, select, place, cells, result.
 *
 * mp_partition() runs the stages in order, times them, reports progress
 * and assembles the owned mp_result.  Any failure unwinds everything built
 * so far: the caller gets either a complete result or an error, never a
 * partial result.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cells.h"
#include "check.h"
#include "errors.h"
#include "follow.h"
#include "mat.h"
#include "medialpart.h"
#include "robot.h"
#include "schedule.h"
#include "select.h"

void mp_result_free(mp_result *r)
{
    if (!r) return;
    if (r->graph) {
        free(r->graph->v);
        free(r->graph->e);
        free(r->graph);
    }
    free(r->selection);
    free(r->alpha_curve);
    free(r->robots_by_region);
    free(r->sites);
    free(r->bases);
    if (r->cells)
        for (size_t k = 0; k < (size_t)r->robots; k++) mp__cell_clear(&r->cells[k]);
    free(r->cells);
    mp__schedule_clear(&r->schedule);
    free(r);
}

typedef struct run {
    const mp_ctx *ctx;
    mp_result *r;
    mp__layer *layer;
    mp__bindex *bi;
    mp__samples *s;
    mp__mat *mat;
    mp__layer *hull;      /* select_hull: the convex hull and its MAT */
    mp__bindex *hbi;
    mp__samples *hs;
    mp__mat *hmat;
    int64_t t;
} run;

static double lap(run *u)
{
    int64_t now = mp_now_ns();
    double ms = (double)(now - u->t) / 1e6;
    u->t = now;
    return ms;
}

static void report(const run *u, mp_stage stage, int gen, int gens, double best)
{
    if (!u->ctx || !u->ctx->progress) return;
    mp_progress p = {stage, gen, gens, best, u->r};
    u->ctx->progress(u->ctx->user, &p);
}

static void on_generation(void *user, int gen, int gens, double best)
{
    report(user, MP_STAGE_PLACE, gen, gens, best);
}

static int copy_graph(mp_result *r, mp__mat *m)
{
    mp_mat_graph *g = calloc(1, sizeof *g);
    if (!g) return MP_ENOMEM;
    r->graph = g;
    g->v = malloc(sizeof *g->v * (m->nv ? m->nv : 1));
    g->e = malloc(sizeof *g->e * (m->ne ? m->ne : 1));
    if (!g->v || !g->e) return MP_ENOMEM;
    for (size_t v = 0; v < m->nv; v++) mp__mat_degree(m, v);
    memcpy(g->v, m->v, sizeof *g->v * m->nv);
    memcpy(g->e, m->e, sizeof *g->e * m->ne);
    g->nv = m->nv;
    g->ne = m->ne;
    return MP_OK;
}

/* Index, samples and MAT of layer l. */
static int build_mat(const mp__layer *l, const mp_params *p, const mp_ctx *ctx, mp__bindex **bi, mp__samples **s,
                     mp__mat **m, mp_error *err)
{
    int rc;
    if (mp__bindex_build(l, bi) != MP_OK) return mp__seterr(err, MP_ENOMEM, "out of memory indexing the boundary");
    if ((rc = mp__samples_build(l, (size_t)p->samples, p->spacing, s, err)) != MP_OK) return rc;
    return mp__mat_build(l, *bi, *s, p->prune_angle, ctx, m, err);
}

/* The layer's thinness: its area over that of its largest inscribed disk. */
static void thinness(mp_result *r, const mp__mat *m)
{
    double rmax = 0;
    for (size_t v = 0; v < m->nv; v++) rmax = fmax(rmax, m->v[v].r);
    r->thinness = rmax > 0 ? r->area / (MP_PI * rmax * rmax) : HUGE_VAL;
    r->slender = r->thinness > MP_SLENDER_THINNESS;
}

/* Selection on m; fills the robot count, the selection (unless robots
 * are given), the alpha curve and the margin. */
static int select_robots(run *u, mp__mat *m, mp_pt centroid, const mp_params *p, mp_error *err)
{
    mp_result *r = u->r;
    mp__selection sel;
    int rc = mp__select(m, centroid, p->alpha, p->max_robots, 1, u->ctx, &sel, err);
    if (rc != MP_OK) return rc;
    r->alpha_curve = malloc(sizeof *r->alpha_curve * (sel.nall ? sel.nall : 1));
    if (!r->alpha_curve) {
        mp__selection_clear(&sel);
        return mp__seterr(err, MP_ENOMEM, "out of memory storing the selection");
    }
    r->nalpha = mp__select_curve(&sel, r->alpha_curve);
    if (p->robots > 0) {
        r->robots = p->robots;
        r->stop_reason = "robots_given";
        r->stop_margin = HUGE_VAL;
    } else {
        r->stop_margin = mp__select_margin(&sel, p->alpha);
        r->selection = sel.picks;
        sel.picks = NULL;
        r->nselection = sel.n;
        r->robots = sel.robots;
        r->capped = sel.capped;
        r->stop_reason = sel.stop == MP_STOP_ALPHA ? "alpha" : sel.stop == MP_STOP_CAP ? "max_robots" : "exhausted";
        r->stop_f = sel.next_f;
        r->stop_ratio = sel.next_ratio;
        double fit = p->robot.min_cell > 0 ? floor(r->area / p->robot.min_cell) : HUGE_VAL;
        if (fit < 1) fit = 1;
        if (r->robots > fit) { /* a layer too small for its robots: as many as have a cell worth printing */
            r->robots = (int)fit;
            r->capped = 1;
            r->stop_reason = "min_cell";
        }
    }
    mp__selection_clear(&sel);
    return MP_OK;
}

/* Stages up to the robot count. */
static int stage_mat_select(run *u, const mp_params *p, mp_error *err)
{
    mp_result *r = u->r;
    int rc;
    if ((rc = build_mat(u->layer, p, u->ctx, &u->bi, &u->s, &u->mat, err)) != MP_OK) return rc;
    thinness(r, u->mat);
    mp__mat *m = u->mat;
    mp_pt centroid = u->layer->centroid;
    if (p->select_hull) {
        if ((rc = mp__layer_hull(u->layer, &u->hull, err)) != MP_OK) return rc;
        if ((rc = build_mat(u->hull, p, u->ctx, &u->hbi, &u->hs, &u->hmat, err)) != MP_OK) return rc;
        m = u->hmat;
        centroid = u->hull->centroid;
    }
    r->samples = (p->select_hull ? u->hs : u->s)->n;
    r->mat_vertices = m->nv;
    r->mat_edges = m->ne;
    r->branch_points = m->branch_points;
    r->timing_ms.mat = lap(u);
    report(u, MP_STAGE_MAT, 0, 0, 0);
    if ((rc = select_robots(u, m, centroid, p, err)) != MP_OK) return rc;
    if (p->want_mat && copy_graph(r, m) != MP_OK) return mp__seterr(err, MP_ENOMEM, "out of memory copying the MAT");
    r->timing_ms.select = lap(u);
    report(u, MP_STAGE_SELECT, 0, 0, 0);
    return MP_OK;
}

/* The robots' cells as they were before mp__cells_build. */
static void unbuild_cells(mp_result *r)
{
    for (size_t k = 0; r->cells && k < (size_t)r->robots; k++) mp__cell_clear(&r->cells[k]);
    free(r->cells), free(r->sites), free(r->robots_by_region);
    r->cells = NULL, r->sites = NULL, r->robots_by_region = NULL;
    memset(&r->search, 0, sizeof r->search);
    r->pieces_moved = 0;
    r->balance_iterations = 0;
}

/* Each cell's reach, toolpath and time; the layer's time.  *worst gets
 * the cell farthest out of reach (its reach over the robots'), *far its
 * farthest vertex. */
static int measure_cells(mp_result *r, const mp_robot *rb, size_t *worst, mp_pt *far, mp_error *err)
{
    double top = -1;
    r->time_s = 0;
    for (size_t k = 0; k < (size_t)r->robots; k++) {
        mp_cell *c = &r->cells[k];
        int rc = mp__robot_cell(rb, c, err);
        if (rc != MP_OK) return rc;
        r->time_s = fmax(r->time_s, c->time_s);
        if (c->reach_mm > top) top = c->reach_mm, *worst = k;
    }
    const mp_cell *c = &r->cells[*worst];
    for (size_t q = 0; q < c->npolys + c->nislands; q++) {
        const mp_cell_poly *g = q < c->npolys ? &c->polys[q] : &c->islands[q - c->npolys].poly;
        for (size_t i = 0; i < g->nrings; i++)
            for (size_t v = 0; v < g->rings[i].n; v++)
                if (mp__len(g->rings[i].pts[v].x - c->from.x, g->rings[i].pts[v].y - c->from.y) >= c->reach_mm)
                    *far = g->rings[i].pts[v];
    }
    return MP_OK;
}

/* The robots reach can bring every cell within: the count asked for,
 * then (reach set, no bases) more while a cell is out of reach (the count
 * times the worst cell's reach over the robots', at least an eighth
 * more), for MP_REACH_ROUNDS rounds at most, up to
 * the cap (max_robots when above the count; else the count itself when
 * robots is given, or MP_MAX_ROBOTS).  Before any cells, at least the
 * layer's area over half a reach disk each (robots stand on the
 * boundary), which needs no placement and so no seed. */
static int reach_count(const mp_result *r, const mp_params *p, int *cap)
{
    int n = r->robots;
    *cap = p->max_robots > n ? p->max_robots : p->robots > 0 || p->max_robots > 0 ? n : MP_MAX_ROBOTS;
    if (p->robot.reach > 0 && !p->nbases) {
        double least = ceil(r->area / (MP_PI * p->robot.reach * p->robot.reach / 2) - 1e-9);
        if (least > n) n = least > *cap ? *cap : (int)least;
    }
    return n;
}

/* MP_EUNREACH when the layer's widest inscribed disk (the MAT's) is wider
 * than the reach: no robot standing on the boundary gets to its centre. */
static int too_deep(const mp__mat *m, const mp_params *p, mp_error *err)
{
    size_t deep = 0;
    for (size_t v = 1; v < m->nv; v++)
        if (m->v[v].r > m->v[deep].r) deep = v;
    if (p->robot.reach <= 0 || p->nbases || m->nv == 0 || m->v[deep].r <= p->robot.reach) return MP_OK;
    return mp__seterr(err, MP_EUNREACH,
                      "the point (%g, %g) is %.4g mm from the layer's boundary, beyond the robots' reach (%g mm) from "
                      "any site on it: give the robots more reach, or bases", m->v[deep].x, m->v[deep].y, m->v[deep].r,
                      p->robot.reach);
}

/* MP_BALANCE_TIME's clock with a clearance (cells.h): when each robot's
 * last task of the layer's schedule ends. */
static int scheduled_ends(void *user, mp_result *r, double *t, mp_error *err)
{
    run *u = user;
    const mp_robot *rb = &r->params.robot;
    if (rb->clearance <= 0 || r->robots < 2) return MP_OK;
    int rc = mp__schedule_build(r, rb, u->ctx, err);
    for (int k = 0; rc == MP_OK && k < r->robots; k++) {
        t[k] = 0;
        for (size_t i = 0; i < r->schedule.ntasks; i++)
            if (r->schedule.tasks[i].robot == r->cells[k].robot) t[k] = fmax(t[k], r->schedule.tasks[i].end_s);
    }
    mp__schedule_clear(&r->schedule);
    return rc;
}

/* Stages from the robot count to the cells, robots added for reach. */
static int stage_place_cells(run *u, const mp_params *p, mp_error *err)
{
    mp_result *r = u->r;
    int cap, n = reach_count(r, p, &cap), asked = r->robots, rc;
    if ((rc = too_deep(u->mat, p, err)) != MP_OK) return rc;
    for (int round = 0;; round++) {
        if ((rc = mp__cells_build(u->layer, u->bi, n, p, u->ctx, on_generation, scheduled_ends, u, r, err)) != MP_OK) return rc;
        r->robots_from_selection = asked;
        r->robots_for_reach = p->nbases ? 0 : n - asked;
        size_t worst = 0;
        mp_pt far = {0, 0};
        if ((rc = measure_cells(r, &p->robot, &worst, &far, err)) != MP_OK) return rc;
        double over = p->robot.reach > 0 ? r->cells[worst].reach_mm / p->robot.reach : 0;
        if (over <= 1) break;
        const mp_cell *c = &r->cells[worst];
        if (n >= cap || p->nbases || round + 1 >= MP_REACH_ROUNDS)
            return mp__seterr(err, MP_EUNREACH,
                              "robot %zu's cell reaches (%g, %g), %.4g mm from where it stands (%g, %g); the robots "
                              "reach %g mm, and %d robots (%s) cannot bring every cell within it", c->robot, far.x, far.y,
                              c->reach_mm, c->from.x, c->from.y, p->robot.reach, r->robots,
                              p->nbases ? "one per base" : n >= cap ? "the cap: robots, max_robots" : "after adding some");
        int next = (int)ceil(n * over), step = n / 8 > 1 ? n / 8 : 1;
        n = next < n + step ? n + step : next;
        n = n > cap ? cap : n;
        unbuild_cells(r);
    }
    double both = lap(u); /* cells.c timed the cells (balance and polygons) */
    r->timing_ms.place = both - r->timing_ms.cells;
    report(u, MP_STAGE_CELLS, 0, 0, 0);
    return MP_OK;
}

/* Cells (and their sites) in robot order: with bases, a robot's id is
 * its base's index; the result keeps a copy of the bases. */
static int robot_order(mp_result *r, const mp_params *p)
{
    if (!p->nbases) return 0;
    if (!(r->bases = malloc(sizeof *r->bases * p->nbases))) return -1;
    memcpy(r->bases, p->bases, sizeof *r->bases * p->nbases);
    r->params.bases = r->bases;
    return mp__result_order(r);
}

/* What a run built, freed. */
static void run_free(run *u)
{
    mp__mat_free(u->mat);
    mp__samples_free(u->s);
    mp__bindex_free(u->bi);
    mp__layer_free(u->layer);
    mp__mat_free(u->hmat);
    mp__samples_free(u->hs);
    mp__bindex_free(u->hbi);
    mp__layer_free(u->hull);
}

/* A run begun: *params checked (the defaults when NULL), its result
 * allocated.  MP_OK, or the code with err. */
static int run_begin(run *u, const mp_params **params, mp_params *defaults, const mp_ctx *ctx, mp_error *err)
{
    if (!*params) mp_params_init(defaults), *params = defaults;
    if (err) err->code = MP_OK, err->msg[0] = 0;
    int rc = mp_params_check(*params, err);
    if (rc != MP_OK) return rc;
    *u = (run){ctx, calloc(1, sizeof(mp_result)), NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, mp_now_ns()};
    return u->r ? MP_OK : mp__seterr(err, MP_ENOMEM, "out of memory");
}

int mp_count(const mp_layer_in *layer, const mp_params *params, const mp_ctx *ctx, int *robots, mp_error *err)
{
    mp_params defaults;
    run u;
    *robots = 0;
    int rc = run_begin(&u, &params, &defaults, ctx, err);
    if (rc != MP_OK) return rc;
    if ((rc = mp__layer_build(layer, &u.layer, err)) == MP_OK) {
        u.r->area = u.layer->area;
        rc = stage_mat_select(&u, params, err);
    }
    if (rc == MP_OK) *robots = u.r->robots;
    run_free(&u);
    mp_result_free(u.r);
    return rc;
}

int mp_partition(const mp_layer_in *layer, const mp_params *params, const mp_ctx *ctx, mp_result **out,
                 mp_error *err)
{
    mp_params defaults;
    run u;
    *out = NULL;
    int rc = run_begin(&u, &params, &defaults, ctx, err);
    if (rc != MP_OK) return rc;
    int64_t t0 = u.t;
    u.r->params = *params;
    u.r->params.bases = NULL; /* (the caller's: robot_order copies them) */
    u.r->carried = -1;
    u.r->carried_max = -1;
    if ((rc = mp__layer_build(layer, &u.layer, err)) != MP_OK) goto done;
    u.r->area = u.layer->area;
    u.r->rings = u.layer->nrings;
    u.r->vertices = u.layer->npts;
    u.r->z = layer->z;
    u.r->has_z = layer->has_z;
    u.r->timing_ms.validate = lap(&u);
    report(&u, MP_STAGE_VALIDATE, 0, 0, 0);
    if ((rc = stage_mat_select(&u, params, err)) != MP_OK) goto done;
    if ((rc = stage_place_cells(&u, params, err)) != MP_OK) goto done;
    if ((rc = mp__check_result(u.layer, params, u.r, err)) != MP_OK) goto done;
    if (robot_order(u.r, params)) {
        rc = mp__seterr(err, MP_ENOMEM, "out of memory ordering the robots");
        goto done;
    }
    lap(&u);
    if ((rc = mp__schedule_build(u.r, &params->robot, ctx, err)) != MP_OK) goto done; /* (time_s: its makespan) */
    u.r->timing_ms.schedule = lap(&u);
    u.r->timing_ms.total = (double)(mp_now_ns() - t0) / 1e6;
done:
    run_free(&u);
    if (rc != MP_OK) {
        mp_result_free(u.r);
        return rc;
    }
    *out = u.r;
    return MP_OK;
}
