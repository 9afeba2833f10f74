/*
 * result.c - result JSON writer (result.h).
 */
#include "result.h"
#include "jsonmem.h"
#include "members.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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

static json_t *poly_json(const mp_cell_poly *p)
{
    json_t *rings = json_array();
    for (size_t r = 0; r < p->nrings; r++) json_array_append_new(rings, ring_json(p->rings[r].pts, p->rings[r].n));
    return rings;
}

static json_t *cell_geometry(const mp_cell *c)
{
    json_t *polys = json_array();
    for (size_t p = 0; p < c->npolys; p++) json_array_append_new(polys, poly_json(&c->polys[p]));
    if (c->npolys == 1) {
        json_t *one = json_incref(json_array_get(polys, 0));
        json_decref(polys);
        return json_pack("{s:s,s:o}", "type", "Polygon", "coordinates", one);
    }
    return json_pack("{s:s,s:o}", "type", "MultiPolygon", "coordinates", polys);
}

/* A task's zone as GeoJSON (Polygon, MultiPolygon), or null (a whole
 * cell: no clearance). */
static json_t *task_geometry(const mp_task *t)
{
    if (!t->npolys) return json_null();
    mp_cell c = {0};
    c.polys = t->polys, c.npolys = t->npolys;
    return cell_geometry(&c);
}

/* The layer's schedule: its makespan, bound, method and tasks. */
static json_t *schedule_json(const mp_schedule *s)
{
    json_t *tasks = json_array();
    for (size_t k = 0; tasks && k < s->ntasks; k++) {
        const mp_task *t = &s->tasks[k];
        json_t *o = json_pack("{s:I,s:s,s:o,s:o,s:o,s:o,s:o}", "robot", (json_int_t)t->robot, "kind",
                              t->border ? "border" : "safe", "near", t->border ? json_integer((json_int_t)t->near)
                                                                               : json_null(),
                              "area", num(t->area), "start_s", num(t->start_s), "end_s", num(t->end_s), "geometry",
                              task_geometry(t));
        json_array_append_new(tasks, o);
    }
    return json_pack("{s:o,s:o,s:s,s:b,s:I,s:I,s:o}", "makespan_s", num(s->makespan_s), "lower_bound_s",
                     num(s->lower_bound_s), "method", s->method, "optimal", s->optimal, "conflicts",
                     (json_int_t)s->conflicts, "arm_crossings", (json_int_t)s->arm_crossings, "tasks", tasks);
}

/* The islands a cell's robot prints besides its cell. */
static json_t *islands_json(const mp_cell *c)
{
    json_t *a = json_array();
    for (size_t k = 0; k < c->nislands; k++) {
        const mp_island *is = &c->islands[k];
        json_array_append_new(a, json_pack("{s:I,s:o,s:{s:s,s:o}}", "part", (json_int_t)is->region, "area",
                                           num(is->area), "geometry", "type", "Polygon", "coordinates",
                                           poly_json(&is->poly)));
    }
    return a;
}

static const char *balance_name(int b)
{
    return b == MP_BALANCE_EXACT ? "exact" : b == MP_BALANCE_TIME ? "time" : "ga";
}

/* Row k of MP_PARAMS as JSON: null for a none (0), the word of a word. */
static json_t *param_json(const mp_params *p, size_t k)
{
    const mp_param_info *row = mp_param_at(k);
    double v = mp_param_get(p, k);
    char w[32];
    if (v == 0 && (row->bounds & MP_PARAM_NONE0)) return json_null();
    switch (row->type) {
    case MP_PARAM_REAL: return num(v);
    case MP_PARAM_FLAG: return json_boolean(v != 0);
    case MP_PARAM_WORD: mp_param_word_at(row, (int)v, w, sizeof w); return json_string(w);
    default: return json_integer((json_int_t)v);
    }
}

json_t *mp_proto_params_json(const mp_params *p)
{
    json_t *doc = json_object(), *robot = NULL;
    for (size_t k = 0; doc && k < mp_param_count(); k++) {
        const char *name = mp_param_at(k)->name;
        json_t *into = doc;
        if (!strncmp(name, "robot.", 6)) { /* the robot's rows: its object */
            if (!robot) json_object_set_new(doc, "robot", robot = json_object());
            into = robot, name += 6;
        }
        json_object_set_new(into, name, param_json(p, k));
    }
    if (doc && p->nbases && p->bases) {
        json_t *a = json_array();
        for (size_t k = 0; a && k < p->nbases; k++)
            json_array_append_new(a, json_pack("[o,o]", num(p->bases[k].x), num(p->bases[k].y)));
        json_object_set_new(doc, "bases", a);
    }
    return doc;
}

static json_t *by_part_json(const mp_result *r)
{
    json_t *a = json_array();
    for (size_t p = 0; p < r->nregions; p++) json_array_append_new(a, json_integer(r->robots_by_region[p]));
    return a;
}

static json_t *curve_json(const mp_result *r)
{
    json_t *a = json_array();
    for (size_t k = 0; k < r->nalpha; k++) {
        const mp_alpha_step *c = &r->alpha_curve[k];
        json_array_append_new(a, json_pack("{s:o,s:o,s:i,s:I}", "from", num(c->from), "to", num(c->to), "robots",
                                           c->robots, "selected", (json_int_t)c->selected));
    }
    return a;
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

/* doc, or NULL (doc released) when an allocation failed since the count
 * was `failures`: jansson's setters fail silently, leaving members out. */
static json_t *complete(json_t *doc, unsigned long failures)
{
    if (doc && mp_proto__json_failures() == failures) return doc;
    json_decref(doc);
    return NULL;
}

json_t *mp_proto_selection_json(const mp_result *r)
{
    unsigned long failures = mp_proto__json_failures();
    json_t *doc = json_pack("{s:i,s:b,s:o,s:o,s:o,s:o,s:o,s:b}", "robots", r->robots, "capped", r->capped, "selection",
                     selection_array(r), "selection_stop", stop_json(r), "stop_margin", num(r->stop_margin),
                     "alpha_curve", curve_json(r), "thinness", num(r->thinness), "slender", r->slender);
    return complete(doc, failures);
}

json_t *mp_proto_result_json(const mp_result *r, int flags)
{
    unsigned long failures = mp_proto__json_failures();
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
        json_array_append_new(cells, json_pack("{s:I,s:I,s:o,s:o,s:b,s:b,s:o,s:[o,o],s:o,s:o,s:o,s:o,s:o,s:o}",
                                               "robot", (json_int_t)c->robot, "part", (json_int_t)c->region, "area",
                                               num(c->area), "share", num(c->share), "connected", c->connected,
                                               "site_inside", c->site_inside, "weight", num(c->weight), "from",
                                               num(c->from.x), num(c->from.y), "reach_mm", num(c->reach_mm),
                                               "toolpath_mm", num(c->toolpath_mm), "travel_mm", num(c->travel_mm),
                                               "time_s", num(c->time_s), "geometry", cell_geometry(c), "islands",
                                               islands_json(c)));
    }
    json_t *doc = json_pack(
        "{s:s,s:o,s:{s:o,s:I,s:I,s:I,s:o},s:o,s:o,s:o,s:o,s:o,s:o,s:b,s:i,s:i,s:o,s:b,s:o,s:o,"
        "s:{s:o,s:o,s:o,s:o,s:o,s:o},s:{s:s,s:i,s:I},s:{s:i,s:I,s:o,s:o,s:s}}",
        "version", MP_VERSION, "params", mp_proto_params_json(&r->params), "layer", "area", num(r->area), "rings",
        (json_int_t)r->rings, "vertices", (json_int_t)r->vertices, "parts", (json_int_t)r->nregions, "z",
        r->has_z ? num(r->z) : json_null(), "mat", mat, "selection", selection_array(r), "selection_stop",
        stop_json(r), "stop_margin", num(r->stop_margin), "alpha_curve", curve_json(r), "thinness",
        num(r->thinness), "slender", r->slender, "robots", r->robots, "robots_from_selection",
        r->robots_from_selection, "robots_by_part", by_part_json(r), "capped", r->capped, "sites", sites, "cells",
        cells, "imbalance", "max_over_min", num(r->imbalance.max_over_min), "range_over_mean",
        num(r->imbalance.range_over_mean), "cv", num(r->imbalance.cv), "objective", num(r->imbalance.objective),
        "within_parts", num(r->imbalance.within_regions), "efficiency", num(r->imbalance.efficiency), "balance",
        "mode", balance_name(r->params.balance), "iterations", r->balance_iterations,
        "pieces_moved", (json_int_t)r->pieces_moved, "search",
        "generations", r->search.generations, "evaluations", (json_int_t)r->search.evaluations, "ga_objective",
        num(r->search.ga_objective), "objective", num(r->search.objective), "placement",
        r->search.placement ? r->search.placement : "ga");
    if (doc) json_object_set_new(doc, "time_s", num(r->time_s));
    if (doc) json_object_set_new(doc, "robots_for_reach", json_integer(r->robots_for_reach));
    if (doc && r->schedule.method) json_object_set_new(doc, "schedule", schedule_json(&r->schedule));
    if (doc && r->carried >= 0) json_object_set_new(doc, "carried", num(r->carried));
    if (doc && r->carried_max >= 0) json_object_set_new(doc, "carried_max", num(r->carried_max));
    if (doc && !(flags & MP_PROTO_NO_TIMING))
        json_object_set_new(doc, "timing_ms",
                            json_pack("{s:o,s:o,s:o,s:o,s:o,s:o,s:o}", "validate", num(r->timing_ms.validate), "mat",
                                      num(r->timing_ms.mat), "select", num(r->timing_ms.select), "place",
                                      num(r->timing_ms.place), "cells", num(r->timing_ms.cells), "schedule",
                                      num(r->timing_ms.schedule), "total", num(r->timing_ms.total)));
    return complete(doc, failures);
}

json_t *mp_proto_result_geojson(const mp_result *r)
{
    unsigned long failures = mp_proto__json_failures();
    json_t *features = json_array();
    for (int k = 0; k < r->robots; k++) {
        const mp_cell *c = &r->cells[k];
        json_array_append_new(features, json_pack("{s:s,s:o,s:{s:s,s:I,s:o,s:o,s:I,s:b,s:I}}", "type", "Feature",
                                                  "geometry", cell_geometry(c), "properties", "kind", "cell", "robot",
                                                  (json_int_t)c->robot, "area", num(c->area), "share", num(c->share),
                                                  "part", (json_int_t)c->region, "connected", c->connected, "islands",
                                                  (json_int_t)c->nislands));
        json_object_set_new(json_object_get(json_array_get(features, json_array_size(features) - 1), "properties"),
                            "time_s", num(c->time_s));
    }
    for (int k = 0; k < r->robots; k++)
        json_array_append_new(features, json_pack("{s:s,s:{s:s,s:[o,o]},s:{s:s,s:i}}", "type", "Feature", "geometry",
                                                  "type", "Point", "coordinates", num(r->sites[k].x),
                                                  num(r->sites[k].y), "properties", "kind", "site", "robot", (int)r->cells[k].robot));
    for (size_t k = 0; k < r->nselection; k++) {
        const mp_pick *v = &r->selection[k];
        json_array_append_new(features, json_pack("{s:s,s:{s:s,s:[o,o]},s:{s:s,s:I,s:o,s:i}}", "type", "Feature",
                                                  "geometry", "type", "Point", "coordinates", num(v->x), num(v->y),
                                                  "properties", "kind", "selected_vertex", "order", (json_int_t)k,
                                                  "radius", num(v->r), "degree", v->degree));
    }
    json_t *doc = json_pack("{s:s,s:o,s:{s:i,s:o}}", "type", "FeatureCollection", "features", features, "properties",
                            "robots", r->robots, "z", r->has_z ? num(r->z) : json_null());
    return complete(doc, failures);
}

char *mp_proto_dump(const json_t *j)
{
    unsigned long failures = mp_proto__json_failures();
    char *text = json_dumps(j, JSON_REAL_PRECISION(12) | JSON_PRESERVE_ORDER | JSON_COMPACT);
    if (text && mp_proto__json_failures() != failures) { /* jansson can drop a key and go on */
        free(text);
        return NULL;
    }
    return text;
}

/* --- reading a result back (clients that draw what a daemon computed) --- */

static double getnum(const json_t *o, const char *k)
{
    return json_number_value(json_object_get(o, k));
}

/* Fills one cell polygon from GeoJSON rings (closing point dropped). */
static int read_poly(const json_t *rings, mp_cell_poly *p)
{
    size_t n0 = json_array_size(rings);
    if (!(p->rings = calloc(n0 ? n0 : 1, sizeof *p->rings))) return -1;
    p->nrings = n0;
    for (size_t r = 0; r < p->nrings; r++) {
        const json_t *ring = json_array_get(rings, r);
        size_t n = json_array_size(ring);
        if (n > 1) n--; /* closed in GeoJSON */
        p->rings[r].pts = malloc(sizeof(mp_pt) * (n ? n : 1));
        if (!p->rings[r].pts) return -1;
        p->rings[r].n = n;
        for (size_t k = 0; k < n; k++) {
            const json_t *pt = json_array_get(ring, k);
            p->rings[r].pts[k] = (mp_pt){json_number_value(json_array_get(pt, 0)), json_number_value(json_array_get(pt, 1))};
        }
    }
    return 0;
}

/* A GeoJSON Polygon or MultiPolygon into *polys (owned) and *n; null:
 * none.  0, or -1 when memory runs out (what was read is kept for
 * freeing). */
static int read_geometry(const json_t *g, mp_cell_poly **polys, size_t *n)
{
    const json_t *coords = json_object_get(g, "coordinates");
    const char *type = json_string_value(json_object_get(g, "type"));
    int multi = type && !strcmp(type, "MultiPolygon");
    size_t np = !coords ? 0 : multi ? json_array_size(coords) : 1;
    *n = 0;
    if (!(*polys = calloc(np ? np : 1, sizeof **polys))) return -1;
    *n = np; /* (counts set once their arrays exist: freed as read) */
    for (size_t p = 0; p < np; p++)
        if (read_poly(multi ? json_array_get(coords, p) : coords, &(*polys)[p])) return -1;
    return 0;
}

static int read_cells(const json_t *cells, mp_result *r)
{
    for (int k = 0; k < r->robots; k++) {
        const json_t *c = json_array_get(cells, (size_t)k), *g = json_object_get(c, "geometry");
        mp_cell *cell = &r->cells[k];
        json_int_t id = json_integer_value(json_object_get(c, "robot"));
        cell->robot = id >= 0 && id < MP_MAX_ROBOTS ? (size_t)id : (size_t)k;
        cell->area = getnum(c, "area");
        cell->reach_mm = getnum(c, "reach_mm");
        cell->toolpath_mm = getnum(c, "toolpath_mm");
        cell->travel_mm = getnum(c, "travel_mm");
        cell->time_s = getnum(c, "time_s");
        const json_t *from = json_object_get(c, "from");
        cell->from = (mp_pt){json_number_value(json_array_get(from, 0)), json_number_value(json_array_get(from, 1))};
        cell->share = getnum(c, "share");
        cell->connected = json_is_true(json_object_get(c, "connected"));
        cell->site_inside = json_is_true(json_object_get(c, "site_inside"));
        cell->region = (size_t)json_integer_value(json_object_get(c, "part"));
        cell->weight = getnum(c, "weight");
        if (read_geometry(g, &cell->polys, &cell->npolys)) return -1;
        const json_t *islands = json_object_get(c, "islands");
        size_t ni = json_array_size(islands);
        if (!(cell->islands = calloc(ni ? ni : 1, sizeof *cell->islands))) return -1;
        cell->nislands = ni;
        for (size_t i = 0; i < cell->nislands; i++) {
            const json_t *is = json_array_get(islands, i);
            cell->islands[i].region = (size_t)json_integer_value(json_object_get(is, "part"));
            cell->islands[i].area = getnum(is, "area");
            if (read_poly(json_object_get(json_object_get(is, "geometry"), "coordinates"), &cell->islands[i].poly))
                return -1;
        }
    }
    return 0;
}

static int read_graph(const json_t *g, mp_result *r)
{
    const json_t *v = json_object_get(g, "vertices"), *e = json_object_get(g, "edges");
    if (!g) return 0;
    r->graph = calloc(1, sizeof *r->graph);
    if (!r->graph) return -1;
    r->graph->nv = json_array_size(v);
    r->graph->ne = json_array_size(e);
    r->graph->v = calloc(r->graph->nv ? r->graph->nv : 1, sizeof *r->graph->v);
    r->graph->e = calloc(r->graph->ne ? r->graph->ne : 1, sizeof *r->graph->e);
    if (!r->graph->v || !r->graph->e) return -1;
    for (size_t k = 0; k < r->graph->nv; k++) {
        const json_t *a = json_array_get(v, k);
        r->graph->v[k] = (mp_mat_vertex){json_number_value(json_array_get(a, 0)), json_number_value(json_array_get(a, 1)),
                                         json_number_value(json_array_get(a, 2)), (int)json_integer_value(json_array_get(a, 3))};
    }
    for (size_t k = 0; k < r->graph->ne; k++) {
        const json_t *a = json_array_get(e, k);
        size_t i = (size_t)json_integer_value(json_array_get(a, 0)), j = (size_t)json_integer_value(json_array_get(a, 1));
        r->graph->e[k][0] = i < r->graph->nv ? i : 0;
        r->graph->e[k][1] = j < r->graph->nv ? j : 0;
    }
    return 0;
}

/* The schedule's figures and its tasks' robots and times (not their
 * zones): what the picture and a planner read.  0, or -1 when memory runs
 * out. */
static int read_schedule(const json_t *j, mp_schedule *s)
{
    static const char *const methods[] = {"none", "list", "milp"};
    const json_t *tasks = json_object_get(j, "tasks");
    const char *m = json_string_value(json_object_get(j, "method"));
    if (!j || !m) return 0;
    for (size_t k = 0; k < 3; k++)
        if (!strcmp(m, methods[k])) s->method = methods[k];
    if (!s->method) s->method = "list";
    s->makespan_s = getnum(j, "makespan_s"), s->lower_bound_s = getnum(j, "lower_bound_s");
    s->optimal = json_is_true(json_object_get(j, "optimal"));
    s->conflicts = (size_t)json_integer_value(json_object_get(j, "conflicts"));
    s->arm_crossings = (size_t)json_integer_value(json_object_get(j, "arm_crossings"));
    size_t n = json_array_size(tasks);
    if (!(s->tasks = calloc(n ? n : 1, sizeof *s->tasks))) return -1;
    for (size_t k = 0; k < n; k++) {
        const json_t *t = json_array_get(tasks, k);
        mp_task *a = &s->tasks[s->ntasks++];
        a->robot = (size_t)json_integer_value(json_object_get(t, "robot"));
        a->border = !strcmp(json_string_value(json_object_get(t, "kind")) ? json_string_value(json_object_get(t, "kind")) : "", "border");
        a->near = (size_t)json_integer_value(json_object_get(t, "near"));
        a->area = getnum(t, "area"), a->start_s = getnum(t, "start_s"), a->end_s = getnum(t, "end_s");
        a->time_s = a->end_s - a->start_s;
        if (read_geometry(json_object_get(t, "geometry"), &a->polys, &a->npolys)) return -1;
    }
    return 0;
}

/* The result's params, row by row of MP_PARAMS (the robot's rows from
 * its object); rows absent keep their defaults.  MP_OK or MP_EJSON. */
static int read_params(const json_t *params, mp_params *p, mp_error *err)
{
    mp_params_init(p);
    for (size_t k = 0; k < mp_param_count(); k++) {
        const char *name = mp_param_at(k)->name;
        const json_t *v = !strncmp(name, "robot.", 6) ? json_object_get(json_object_get(params, "robot"), name + 6)
                                                      : json_object_get(params, name);
        char where[80];
        double d;
        snprintf(where, sizeof where, "params.%s", name);
        if (!v) continue;
        if (mp_proto_param_read(mp_param_at(k), where, v, MP_EJSON, &d, err) != MP_OK) return MP_EJSON;
        mp_param_set(p, k, d);
    }
    return MP_OK;
}

int mp_proto_result_from_json(const json_t *doc, mp_result **out, mp_error *err)
{
    *out = NULL;
    const json_t *sel = json_object_get(doc, "selection"), *sites = json_object_get(doc, "sites"),
                 *cells = json_object_get(doc, "cells"), *robots = json_object_get(doc, "robots");
    if (!json_is_integer(robots) || !json_is_array(sites) || !json_is_array(cells) ||
        json_array_size(sites) != (size_t)json_integer_value(robots) || json_array_size(cells) != json_array_size(sites))
        return mp_error_set(err, MP_EJSON, "not a medialpart result (robots, sites, cells)");
    mp_result *r = calloc(1, sizeof *r);
    if (!r) return mp_error_set(err, MP_ENOMEM, "out of memory");
    r->robots = (int)json_integer_value(robots);
    if (read_params(json_object_get(doc, "params"), &r->params, err) != MP_OK) {
        mp_result_free(r);
        return MP_EJSON;
    }
    r->area = getnum(json_object_get(doc, "layer"), "area");
    r->nselection = json_array_size(sel);
    r->selection = calloc(r->nselection ? r->nselection : 1, sizeof *r->selection);
    r->sites = calloc((size_t)r->robots + 1, sizeof *r->sites);
    r->cells = calloc((size_t)r->robots + 1, sizeof *r->cells);
    int bad = !r->selection || !r->sites || !r->cells;
    for (size_t k = 0; !bad && k < r->nselection; k++) {
        const json_t *p = json_array_get(sel, k);
        r->selection[k] = (mp_pick){getnum(p, "x"), getnum(p, "y"), getnum(p, "r"),
                                    (int)json_integer_value(json_object_get(p, "degree")), getnum(p, "f"), getnum(p, "ratio"), 0};
    }
    for (int k = 0; !bad && k < r->robots; k++) {
        const json_t *s = json_array_get(sites, (size_t)k);
        r->sites[k] = (mp_site){getnum(s, "x"), getnum(s, "y"), (size_t)json_integer_value(json_object_get(s, "ring")),
                                getnum(s, "s"), 0};
    }
    const json_t *curve = json_object_get(doc, "alpha_curve");
    r->nalpha = json_array_size(curve);
    r->alpha_curve = calloc(r->nalpha ? r->nalpha : 1, sizeof *r->alpha_curve);
    bad |= !r->alpha_curve;
    for (size_t k = 0; !bad && k < r->nalpha; k++) {
        const json_t *c = json_array_get(curve, k);
        r->alpha_curve[k] = (mp_alpha_step){getnum(c, "from"), getnum(c, "to"),
                                            (int)json_integer_value(json_object_get(c, "robots")),
                                            (size_t)json_integer_value(json_object_get(c, "selected"))};
    }
    const json_t *margin = json_object_get(doc, "stop_margin");
    r->stop_margin = json_is_number(margin) ? json_number_value(margin) : HUGE_VAL;
    r->thinness = getnum(doc, "thinness");
    r->slender = json_is_true(json_object_get(doc, "slender"));
    r->carried = json_is_number(json_object_get(doc, "carried")) ? getnum(doc, "carried") : -1;
    r->carried_max = json_is_number(json_object_get(doc, "carried_max")) ? getnum(doc, "carried_max") : -1;
    r->time_s = getnum(doc, "time_s");
    const json_t *bases = json_object_get(json_object_get(doc, "params"), "bases");
    if (json_array_size(bases) && json_array_size(bases) <= MP_MAX_ROBOTS) {
        r->params.nbases = json_array_size(bases);
        r->bases = calloc(r->params.nbases, sizeof *r->bases);
        bad |= !r->bases;
        for (size_t k = 0; !bad && k < r->params.nbases; k++) {
            const json_t *b = json_array_get(bases, k);
            r->bases[k] = (mp_pt){json_number_value(json_array_get(b, 0)), json_number_value(json_array_get(b, 1))};
        }
        r->params.bases = r->bases;
    }
    r->robots_for_reach = (int)json_integer_value(json_object_get(doc, "robots_for_reach"));
    bad |= read_schedule(json_object_get(doc, "schedule"), &r->schedule);
    const json_t *im = json_object_get(doc, "imbalance");
    r->imbalance.max_over_min = getnum(im, "max_over_min");
    r->imbalance.range_over_mean = getnum(im, "range_over_mean");
    r->imbalance.cv = getnum(im, "cv");
    r->imbalance.objective = getnum(im, "objective");
    r->imbalance.within_regions = getnum(im, "within_parts");
    r->imbalance.efficiency = getnum(im, "efficiency");
    const json_t *by_part = json_object_get(doc, "robots_by_part");
    r->robots_from_selection = (int)json_integer_value(json_object_get(doc, "robots_from_selection"));
    const json_t *balance = json_object_get(doc, "balance");
    r->balance_iterations = (int)json_integer_value(json_object_get(balance, "iterations"));
    r->nregions = json_array_size(by_part);
    r->robots_by_region = calloc(r->nregions ? r->nregions : 1, sizeof *r->robots_by_region);
    bad |= !r->robots_by_region;
    for (size_t q = 0; !bad && q < r->nregions; q++)
        r->robots_by_region[q] = (int)json_integer_value(json_array_get(by_part, q));
    if (bad || read_cells(cells, r) || read_graph(json_object_get(json_object_get(doc, "mat"), "graph"), r)) {
        mp_result_free(r);
        return mp_error_set(err, MP_ENOMEM, "out of memory reading the result");
    }
    *out = r;
    return MP_OK;
}
