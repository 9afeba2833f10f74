/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * part.h - whole parts on the wire: a mesh cut into the layers of one
 * request, and the per-layer bookkeeping of its summary (proto part).
 *
 * A partition_mesh request (TCP, mesh_base64) or POST /v1/parts (HTTP,
 * the mesh as the body) is read by mp_proto_part_request: the mesh is
 * read and sliced (core mesh.h) and every layer with polygons becomes one
 * of the request's layers; layers the plane misses, or whose cut does not
 * close, are rows already decided.  The daemon plans the part from its
 * rows (plan/plan.h) and sends each row's layer event, then the plan's
 * summary.
 *
 * Ownership: a part belongs to its request until the daemon takes it
 * (request->part = NULL); mp_proto_part_free releases it.
 */
#ifndef MP_PROTO_PART_H
#define MP_PROTO_PART_H

#include <jansson.h>
#include <stddef.h>

#include "medialpart.h"
#include "mesh.h"

/* One layer of the part. */
typedef struct mp_proto_row {
    double z, area;   /* mm, mm^2 (holes subtracted) */
    size_t regions, holes;
    int decided;      /* its outcome is known */
    int empty;        /* the plane misses the mesh */
    int code;         /* outcome; MP_OK with robots, or an error code */
    char msg[256];    /* the error's message */
    int robots;
    double max_over_min;
    double time_s;    /* its slowest robot's print time */
    double work_s;    /* its robots' print times added up */
    size_t gaps_closed, open_dropped; /* repaired as mesh.h says */
    int united;
    double area_before;
} mp_proto_row;

typedef struct mp_proto_part {
    char format[8];   /* "stl", "obj", "off" */
    size_t triangles;
    mp_proto_row *rows;
    size_t nrows, ndecided;
    size_t *job_row;  /* the row of each of the request's layers */
    json_t *placement; /* units, scale, rotate, center, bbox (and a size warning), owned */
} mp_proto_part;


/* The placement members of a mesh request (units, scale, rotate: degrees
 * about z or [x, y, z], center) into *pl and units (n bytes).  MP_OK or
 * MP_EREQUEST naming the member. */
int mp_proto_placement_read(const json_t *doc, int axis, mp_mesh_placement *pl, char *units, size_t n, mp_error *err);
/* summary's "placement": the members as applied and the box after them. */
json_t *mp_proto_placement_json(const mp_mesh_placement *pl, const char *units, const mp_mesh *m, const char *warning);

/* Decodes base64 text (RFC 4648, padding optional, no line breaks; as
 * JSON text may write it, "\/" is a '/') into a malloc'ed buffer; NULL
 * when it is not base64 (*bad = offset) or memory runs out (*bad =
 * (size_t)-1). */
unsigned char *mp_proto_base64_decode(const char *text, size_t n, size_t *len, size_t *bad);

/* The heights to cut a mesh spanning [lo, hi] at (malloc'ed, *n of them):
 * doc's "z" array, or every "layer_height" (default 1) from "first_z"
 * (default lo + layer_height / 2) below hi.  NULL with err on a bad
 * member or more than max heights (MP_ETOOLARGE). */
double *mp_proto_part_heights(const json_t *doc, double lo, double hi, size_t max, size_t *n, mp_error *err);

/* MP_EMESH "no layer: ..." for heights from doc that miss a mesh
 * spanning [lo, hi] along axis: the part's size and the layer height (or
 * the explicit heights) named. */
int mp_proto_no_layer(const json_t *doc, double lo, double hi, int axis, mp_error *err);

void mp_proto_part_free(mp_proto_part *p);

/* {"v":1,"id":..,"event":"layer","layer":i,"z":..,"area":..,"parts":..}
 * with "robots" and "result" (r, or result_json: a GeoJSON or result
 * object, stolen), or "empty": true, or "error": {"code","message"}; as a
 * line (malloc'ed) or NULL when memory runs out. */
char *mp_proto_event_layer(const char *id, size_t index, const mp_proto_row *row, json_t *result_json);

#endif
