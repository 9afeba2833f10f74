/*
 * result.c - result JSON writer (result.h).
 */
#include "result.h"

#include <math.h>
#include <stdlib.h>

/* A real, or null when it is not finite (JSON has no NaN/Infinity). */
static json_t *num(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *ring_json(const mp_pt *pts, size_t n)
{
    json_t *a = json_array();
    for (size_t k = 0; k <= n && a; k++) { /* closed, as GeoJSON wants */
        const mp_pt *p = &pts[k % n];
        json_array_append_new(a, json_pack("[oo]", num(p->x), num(p->y)));
    }
    return a;
}

static json_t *cell_geometry(const mp_cell *c)
{
    json_t *polys = json_array();
    for (size_t p = 0; p < c->npolys; p++) {
        json_t *rings = json_array();
        for (size_t r = 0; r < c->polys[p].nrings; r++)
            json_array_append_new(rings, ring_json(c->polys[p].rings[r].pts, c->polys[p].rings[r].n));
        json_array_append_new(polys, rings);
    }
    if (c->npolys == 1) {
        json_t *one = json_incref(json_array_get(polys, 0));
        json_decref(polys);
        return json_pack("{s:s,s:o}", "type", "Polygon", "coordinates", one);
    }
    return json_pack("{s:s,s:o}", "type", "MultiPolygon", "coordinates", polys);
}

static json_t *params_json(const mp_params *p)
{
    return json_pack("{s:o,s:o,s:o,s:i,s:o,s:i,s:i,s:i,s:b,s:o,s:I,s:b}", "alpha", num(p->alpha), "max_robots",
                     p->max_robots ? json_integer(p->max_robots) : json_null(), "robots",
                     p->robots ? json_integer(p->robots) : json_null(), "samples", p->samples, "spacing",
                     p->spacing > 0 ? num(p->spacing) : json_null(), "population", p->population, "generations",
                     p->generations, "stall", p->stall, "refine", p->refine, "prune_angle", num(p->prune_angle),
                     "seed", (json_int_t)p->seed, "mat", p->want_mat);
}

static json_t *graph_json(const mp_mat_graph *g)
{
    json_t *v = json_array(), *e = json_array();
    for (size_t i = 0; i < g->nv; i++)
        json_array_append_new(v, json_pack("[oooi]", num(g->v[i].x), num(g->v[i].y), num(g->v[i].r), g->v[i].degree));
    for (size_t i = 0; i < g->ne; i++)
        json_array_append_new(e, json_pack("[II]", (json_int_t)g->e[i][0], (json_int_t)g->e[i][1]));
    return json_pack("{s:o,s:o}", "vertices", v, "edges", e);
}

static json_t *selection_array(const mp_result *r)
{
    json_t *a = json_array();
    for (size_t k = 0; k < r->nselection; k++) {
        const mp_pick *p = &r->selection[k];
        json_array_append_new(a, json_pack("{s:o,s:o,s:o,s:i,s:o,s:o}", "x", num(p->x), "y", num(p->y), "r",
                                           num(p->r), "degree", p->degree, "f", num(p->f), "ratio", num(p->ratio)));
    }
    return a;
}

static json_t *stop_json(const mp_result *r)
{
    return json_pack("{s:s,s:o,s:o}", "reason", r->stop_reason ? r->stop_reason : "", "f", num(r->stop_f), "ratio",
                     num(r->stop_ratio));
}

json_t *mp_proto_selection_json(const mp_result *r)
{
    return json_pack("{s:i,s:b,s:o,s:o}", "robots", r->robots, "capped", r->capped, "selection",
                     selection_array(r), "selection_stop", stop_json(r));
}

json_t *mp_proto_result_json(const mp_result *r, int flags)
{
    json_t *mat = json_pack("{s:I,s:I,s:I,s:I}", "samples", (json_int_t)r->samples, "vertices",
                            (json_int_t)r->mat_vertices, "edges", (json_int_t)r->mat_edges, "branch_points",
                            (json_int_t)r->branch_points);
    if (mat && r->graph) json_object_set_new(mat, "graph", graph_json(r->graph));
    json_t *sites = json_array(), *cells = json_array();
    for (int k = 0; k < r->robots; k++) {
        const mp_site *s = &r->sites[k];
        const mp_cell *c = &r->cells[k];
        json_array_append_new(sites, json_pack("{s:o,s:o,s:I,s:o}", "x", num(s->x), "y", num(s->y), "ring",
                                               (json_int_t)s->ring, "s", num(s->s)));
        json_array_append_new(cells, json_pack("{s:I,s:o,s:o,s:b,s:o}", "robot", (json_int_t)c->robot, "area",
                                               num(c->area), "share", num(c->share), "connected", c->connected,
                                               "geometry", cell_geometry(c)));
    }
    json_t *doc = json_pack(
        "{s:s,s:o,s:{s:o,s:I,s:I,s:o},s:o,s:o,s:o,s:i,s:b,s:o,s:o,s:{s:o,s:o,s:o,s:o},s:{s:i,s:I,s:o}}", "version",
        MP_VERSION, "params", params_json(&r->params), "layer", "area", num(r->area), "rings", (json_int_t)r->rings,
        "vertices", (json_int_t)r->vertices, "z", r->has_z ? num(r->z) : json_null(), "mat", mat, "selection",
        selection_array(r), "selection_stop", stop_json(r), "robots", r->robots, "capped", r->capped, "sites", sites,
        "cells", cells, "imbalance", "max_over_min", num(r->imbalance.max_over_min), "range_over_mean",
        num(r->imbalance.range_over_mean), "cv", num(r->imbalance.cv), "objective", num(r->imbalance.objective),
        "search", "generations", r->search.generations, "evaluations", (json_int_t)r->search.evaluations,
        "ga_objective", num(r->search.ga_objective));
    if (doc && !(flags & MP_PROTO_NO_TIMING))
        json_object_set_new(doc, "timing_ms",
                            json_pack("{s:o,s:o,s:o,s:o,s:o,s:o}", "validate", num(r->timing_ms.validate), "mat",
                                      num(r->timing_ms.mat), "select", num(r->timing_ms.select), "place",
                                      num(r->timing_ms.place), "cells", num(r->timing_ms.cells), "total",
                                      num(r->timing_ms.total)));
    return doc;
}

char *mp_proto_dump(const json_t *j)
{
    return json_dumps(j, JSON_REAL_PRECISION(12) | JSON_PRESERVE_ORDER | JSON_COMPACT);
}
