/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * query.h - a POST /v1/parts request's query string and Content-Type as
 * the members of a partition_mesh request (server query).
 *
 * key=value pairs, percent-decoded ('+' a space), each value a number,
 * true/false/null or else a string (z: a comma-separated list of
 * numbers).  The slicing and placement members (layer_height, first_z,
 * z, axis, units, scale, rotate, center), id, publish and svg go at the
 * top; format= names the mesh's format and output= the answer's
 * ("format" of the request); everything else goes into params, where the
 * request reader (proto/request.h) checks it.  The Content-Type names
 * the mesh's format (model/stl, model/obj, model/off, model/3mf).
 */
#ifndef MP_SRV_QUERY_H
#define MP_SRV_QUERY_H

#include <jansson.h>
#include <stddef.h>

/* {"op": "partition_mesh", "params": {...}, ...} (new reference), or NULL
 * with why (n bytes) saying which pair is bad (or that memory ran out). */
json_t *mp_query_mesh_args(const char *query, const char *content_type, char *why, size_t n);

#endif
