/*
 * layer.c - GeoJSON layer reader (layer.h), on jansson.
 */
#include "layer.h"
#include "jsonmem.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct mp_proto_layer {
    mp_layer_in view;
    mp_polygon_in *polys;
    mp_ring_in *rings;
    mp_pt *pts;
};

#define fail mp_error_set
void mp_proto_layer_free(mp_proto_layer *l)
{
    if (!l) return;
    free(l->polys);
    free(l->rings);
    free(l->pts);
    free(l);
}

const mp_layer_in *mp_proto_layer_view(const mp_proto_layer *l)
{
    return &l->view;
}

/* Counts rings and positions of one polygon's coordinates, checking shape. */
static int count_polygon(const json_t *rings, const char *where, size_t *nr, size_t *np, mp_error *err)
{
    if (!json_is_array(rings) || json_array_size(rings) == 0)
        return fail(err, MP_EGEOJSON, "%s: expected a non-empty array of rings", where);
    for (size_t r = 0; r < json_array_size(rings); r++) {
        const json_t *ring = json_array_get(rings, r);
        if (!json_is_array(ring))
            return fail(err, MP_EGEOJSON, "%s[%zu]: expected an array of positions", where, r);
        *nr += 1;
        *np += json_array_size(ring);
        if (*np > MP_MAX_VERTICES)
            return fail(err, MP_ETOOLARGE, "%s: more than %d vertices in the layer", where, MP_MAX_VERTICES);
        if (*nr > MP_MAX_RINGS)
            return fail(err, MP_ETOOLARGE, "%s: more than %d rings in the layer", where, MP_MAX_RINGS);
    }
    return MP_OK;
}

/* Reads the rings of one polygon into l, from index *ri / *pi on. */
static int read_polygon(mp_proto_layer *l, const json_t *rings, const char *where, size_t *ri, size_t *pi,
                        mp_error *err)
{
    for (size_t r = 0; r < json_array_size(rings); r++) {
        const json_t *ring = json_array_get(rings, r);
        mp_ring_in *out = &l->rings[(*ri)++];
        out->pts = l->pts + *pi;
        out->n = json_array_size(ring);
        for (size_t k = 0; k < out->n; k++) {
            const json_t *pos = json_array_get(ring, k);
            const json_t *x = json_array_get(pos, 0), *y = json_array_get(pos, 1);
            if (!json_is_array(pos) || json_array_size(pos) < 2 || !json_is_number(x) || !json_is_number(y))
                return fail(err, MP_EGEOJSON, "%s[%zu][%zu]: expected a position [x, y] of numbers", where, r, k);
            l->pts[(*pi)++] = (mp_pt){json_number_value(x), json_number_value(y)};
        }
    }
    return MP_OK;
}

/* Finds the geometry and z in doc. */
static int locate(const json_t *doc, const char *where, const json_t **geom, const json_t **z, mp_error *err)
{
    if (!json_is_object(doc)) return fail(err, MP_EGEOJSON, "%s: expected a JSON object", where[0] ? where : "layer");
    const json_t *type = json_object_get(doc, "type");
    *z = json_object_get(doc, "z");
    if (json_is_string(type) && strcmp(json_string_value(type), "FeatureCollection") == 0) { /* QGIS, shapely */
        const json_t *fs = json_object_get(doc, "features");
        if (!json_is_array(fs) || json_array_size(fs) != 1)
            return fail(err, MP_EGEOJSON, "%s%sfeatures: a FeatureCollection layer needs exactly one Feature, got %zu "
                        "(merge them into one MultiPolygon)", where, where[0] ? "." : "", json_array_size(fs));
        doc = json_array_get(fs, 0);
        type = json_object_get(doc, "type");
        if (!json_is_object(doc) || !json_is_string(type) || strcmp(json_string_value(type), "Feature"))
            return fail(err, MP_EGEOJSON, "%s%sfeatures[0]: expected a GeoJSON Feature", where, where[0] ? "." : "");
    }
    if (json_is_string(type) && strcmp(json_string_value(type), "Feature") == 0) {
        *geom = json_object_get(doc, "geometry");
        const json_t *props = json_object_get(doc, "properties");
        if (!*z && json_is_object(props)) *z = json_object_get(props, "z");
    } else if (type && !json_object_get(doc, "geometry")) {
        *geom = doc;
    } else {
        *geom = json_object_get(doc, "geometry");
        if (!*geom) return fail(err, MP_EGEOJSON, "%s: no \"geometry\" member and no GeoJSON \"type\"", where[0] ? where : "layer");
    }
    if (*z && !json_is_null(*z) && !json_is_number(*z))
        return fail(err, MP_EGEOJSON, "%s.z: expected a number or null", where[0] ? where : "layer");
    return MP_OK;
}

int mp_proto_layer_from_json(const json_t *doc, const char *where, mp_proto_layer **out, mp_error *err)
{
    const json_t *geom = NULL, *z = NULL;
    char path[160];
    *out = NULL;
    int rc = locate(doc, where, &geom, &z, err);
    if (rc != MP_OK) return rc;
    /* the geometry's path, as a prefix: "" for a bare geometry at the top */
    if (geom == doc) snprintf(path, sizeof path, "%s%s", where, where[0] ? "." : "");
    else if (json_is_object(doc) && json_object_get(doc, "features"))
        snprintf(path, sizeof path, "%s%sfeatures[0].geometry.", where, where[0] ? "." : "");
    else snprintf(path, sizeof path, "%s%sgeometry.", where, where[0] ? "." : "");
    const json_t *type = json_object_get(geom, "type"), *coords = json_object_get(geom, "coordinates");
    if (!json_is_object(geom) || !json_is_string(type))
        return fail(err, MP_EGEOJSON, "%.*s: expected a GeoJSON geometry object with a \"type\"",
                    path[0] ? (int)strlen(path) - 1 : 5, path[0] ? path : "layer");
    int multi = strcmp(json_string_value(type), "MultiPolygon") == 0;
    if (!multi && strcmp(json_string_value(type), "Polygon") != 0)
        return fail(err, MP_EGEOJSON, "%stype: \"%.40s\" is not supported (Polygon or MultiPolygon)", path,
                    json_string_value(type));
    if (!json_is_array(coords) || json_array_size(coords) == 0)
        return fail(err, MP_EGEOJSON, "%scoordinates: expected a non-empty array", path);
    size_t npoly = multi ? json_array_size(coords) : 1, nr = 0, np = 0;
    char sub[200];
    for (size_t p = 0; p < npoly; p++) {
        if (multi) snprintf(sub, sizeof sub, "%scoordinates[%zu]", path, p);
        else snprintf(sub, sizeof sub, "%scoordinates", path);
        if ((rc = count_polygon(multi ? json_array_get(coords, p) : coords, sub, &nr, &np, err)) != MP_OK) return rc;
    }
    mp_proto_layer *l = calloc(1, sizeof *l);
    if (!l) return fail(err, MP_ENOMEM, "out of memory reading the layer");
    l->polys = calloc(npoly, sizeof *l->polys);
    l->rings = calloc(nr, sizeof *l->rings);
    l->pts = malloc(sizeof *l->pts * (np ? np : 1));
    if (!l->polys || !l->rings || !l->pts) {
        mp_proto_layer_free(l);
        return fail(err, MP_ENOMEM, "out of memory reading the layer");
    }
    size_t ri = 0, pi = 0;
    for (size_t p = 0; p < npoly; p++) {
        const json_t *rings = multi ? json_array_get(coords, p) : coords;
        if (multi) snprintf(sub, sizeof sub, "%scoordinates[%zu]", path, p);
        else snprintf(sub, sizeof sub, "%scoordinates", path);
        l->polys[p].rings = l->rings + ri;
        l->polys[p].nrings = json_array_size(rings);
        if ((rc = read_polygon(l, rings, sub, &ri, &pi, err)) != MP_OK) {
            mp_proto_layer_free(l);
            return rc;
        }
    }
    l->view.polys = l->polys;
    l->view.npolys = npoly;
    l->view.has_z = z && json_is_number(z);
    l->view.z = l->view.has_z ? json_number_value(z) : 0;
    *out = l;
    return MP_OK;
}

int mp_proto_layer_parse(const char *buf, size_t len, mp_proto_layer **out, mp_error *err)
{
    json_error_t je;
    *out = NULL;
    int oom;
    json_t *doc = mp_proto_json_load(buf, len, len, 0, JSON_REJECT_DUPLICATES | JSON_DECODE_INT_AS_REAL, &je, &oom);
    if (oom) return fail(err, MP_ENOMEM, "out of memory reading the JSON");
    if (!doc) return fail(err, MP_EJSON, "line %d column %d: %s", je.line, je.column, je.text);
    int rc = mp_proto_layer_from_json(doc, "", out, err);
    json_decref(doc);
    return rc;
}

size_t mp_proto_layer_bytes(const mp_proto_layer *l)
{
    size_t n = sizeof *l + sizeof *l->polys * l->view.npolys;
    for (size_t p = 0; p < l->view.npolys; p++) {
        n += sizeof *l->rings * l->view.polys[p].nrings;
        for (size_t r = 0; r < l->view.polys[p].nrings; r++) n += sizeof *l->pts * l->view.polys[p].rings[r].n;
    }
    return n;
}

int mp_proto_layer_copy(const mp_layer_in *in, mp_proto_layer **out)
{
    size_t nr = 0, np = 0;
    for (size_t p = 0; p < in->npolys; p++) {
        nr += in->polys[p].nrings;
        for (size_t r = 0; r < in->polys[p].nrings; r++) np += in->polys[p].rings[r].n;
    }
    mp_proto_layer *l = calloc(1, sizeof *l);
    *out = NULL;
    if (!l) return -1;
    l->polys = calloc(in->npolys ? in->npolys : 1, sizeof *l->polys);
    l->rings = calloc(nr ? nr : 1, sizeof *l->rings);
    l->pts = malloc(sizeof *l->pts * (np ? np : 1));
    if (!l->polys || !l->rings || !l->pts) {
        mp_proto_layer_free(l);
        return -1;
    }
    size_t ri = 0, pi = 0;
    for (size_t p = 0; p < in->npolys; p++) {
        l->polys[p].rings = l->rings + ri;
        l->polys[p].nrings = in->polys[p].nrings;
        for (size_t r = 0; r < in->polys[p].nrings; r++, ri++) {
            const mp_ring_in *g = &in->polys[p].rings[r];
            memcpy(l->pts + pi, g->pts, sizeof *g->pts * g->n);
            l->rings[ri] = (mp_ring_in){l->pts + pi, g->n};
            pi += g->n;
        }
    }
    l->view = (mp_layer_in){l->polys, in->npolys, in->z, in->has_z};
    *out = l;
    return 0;
}
