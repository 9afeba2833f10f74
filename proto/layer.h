/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * layer.h - reading a printing layer from GeoJSON (proto layer).
 *
 * Accepted documents: a bare GeoJSON geometry ({"type": "Polygon" or
 * "MultiPolygon", "coordinates": ...}), a Feature with such a geometry (z
 * from properties.z), or an object {"geometry": {...}, "z": ..., ...} as in
 * the corpus files.  Coordinates in mm; positions may carry a third value,
 * which is ignored.  Duplicate keys, NaN and Infinity are rejected; parse
 * errors name the line and column, shape errors the JSON path.
 */
#ifndef MP_PROTO_LAYER_H
#define MP_PROTO_LAYER_H

#include <jansson.h>
#include <stddef.h>

#include "medialpart.h"

typedef struct mp_proto_layer mp_proto_layer;

/* Parses len bytes of JSON.  Returns MP_OK and an owned layer (free with
 * mp_proto_layer_free), or MP_EJSON / MP_EGEOJSON / MP_ETOOLARGE /
 * MP_ENOMEM with err naming where. */
int mp_proto_layer_parse(const char *buf, size_t len, mp_proto_layer **out, mp_error *err);

/* The same from a parsed JSON value (borrowed); `where` prefixes paths in
 * messages (e.g. "layers[3]"), may be "". */
int mp_proto_layer_from_json(const json_t *doc, const char *where, mp_proto_layer **out, mp_error *err);

/* The layer as the core's input view; valid while the layer lives. */
const mp_layer_in *mp_proto_layer_view(const mp_proto_layer *l);

/* The bytes the layer holds (its points, rings and polygons): what a
 * queued layer costs the daemon's budget. */
size_t mp_proto_layer_bytes(const mp_proto_layer *l);

/* A deep copy of a core layer view (a mesh slice): 0, or -1 when memory
 * runs out. */
int mp_proto_layer_copy(const mp_layer_in *in, mp_proto_layer **out);

void mp_proto_layer_free(mp_proto_layer *l);

#endif
