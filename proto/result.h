/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * result.h - the result JSON of one partitioned layer (proto result).
 *
 * The document layout is fixed and documented in README.md ("Result
 * JSON"); tools are built on its names.  Numbers are written with 12
 * significant digits, so the same result always gives the same text.
 */
#ifndef MP_PROTO_RESULT_H
#define MP_PROTO_RESULT_H

#include <jansson.h>

#include "medialpart.h"

/* Flags for mp_proto_result_json. */
#define MP_PROTO_NO_TIMING 1 /* leave out timing_ms (for comparisons) */

/* The result as a new JSON object (caller owns the reference), or NULL
 * when memory runs out. */
json_t *mp_proto_result_json(const mp_result *r, int flags);

/* The selection part alone ({"robots", "selection", ...}), for streaming
 * the robot count before the cells exist.  New reference or NULL. */
json_t *mp_proto_selection_json(const mp_result *r);

/* The result as a GeoJSON FeatureCollection (opens in GIS tools): one
 * Feature per cell (Polygon or MultiPolygon; properties kind "cell",
 * robot, area, share, part, connected, islands), one Point per site (kind
 * "site", robot), one Point per selected medial-axis vertex (kind
 * "selected_vertex", order, radius, degree); the collection's properties
 * hold robots and z.  New reference, or NULL when memory runs out. */
json_t *mp_proto_result_geojson(const mp_result *r);

/* Reads a result document back into an mp_result (the fields the SVG
 * writer uses: robots, selection, sites, cells, imbalance, area and the MAT
 * graph when present).  Caller frees with mp_result_free.  MP_OK,
 * MP_EJSON or MP_ENOMEM. */
int mp_proto_result_from_json(const json_t *doc, mp_result **out, mp_error *err);

/* The parameters as the result's "params" object, every row of
 * MP_PARAMS in its order (the robot's in "robot"; a none as null), then
 * the bases (new reference).  proto/request.c reads it back. */
json_t *mp_proto_params_json(const mp_params *p);

/* Serialises a JSON value with the project's number format; caller frees
 * the string with free(). */
char *mp_proto_dump(const json_t *j);

#endif
