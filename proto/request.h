/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * request.h - the wire protocol's requests (proto request), version 1.
 *
 * One request is one JSON object: {"v": 1, "id": ..., "op": ..., ...}.
 * This module turns it into plain C (op, id, layers, core parameters) and
 * owns the error codes the protocol adds to the core's (MP_ERRORS); the
 * reference for client authors is proto/PROTOCOL.md.
 */
#ifndef MP_PROTO_REQUEST_H
#define MP_PROTO_REQUEST_H

#include <jansson.h>
#include <stddef.h>

#include "codes.h"
#include "layer.h"
#include "medialpart.h"

#define MP_PROTO_MAX_ID 128 /* bytes of a request id, as JSON text */

typedef enum mp_op { MP_OP_PARTITION, MP_OP_PING, MP_OP_CANCEL, MP_OP_STATS, MP_OP_HELLO } mp_op;

struct mp_proto_part;

/* Limits applied while reading a request. */
typedef struct mp_proto_limits {
    size_t max_layers;      /* layers per request */
    int64_t max_deadline_ms; /* cap on deadline_ms; 0 = none */
    size_t max_triangles;   /* triangles of a mesh request; 0 = MP_MAX_MESH_TRIANGLES */
} mp_proto_limits;

/* A parsed request.  Owned; free with mp_proto_request_free. */
typedef struct mp_proto_request {
    mp_op op;
    char id[MP_PROTO_MAX_ID + 1]; /* the id as JSON text ("\"job-17\"", "42" or "null") */
    mp_params params;
    int64_t deadline_ms;          /* 0 = none */
    int publish;                  /* "publish": true (Modbus bridge) */
    int multi;                    /* 1 if "layers" was given */
    mp_proto_layer **layers;
    size_t nlayers;
    char target[MP_PROTO_MAX_ID + 1]; /* cancel: the id to cancel, as JSON text */
    char token[256];              /* hello */
    int geojson;                  /* "format": "geojson": results as FeatureCollections */
    int svg;                      /* "svg": true: the result object gains "svg", the CLI's picture */
    int gcode;                    /* partition_mesh "gcode": true (or 1): every robot's program too */
    int gcode_robot_frame;        /* ... "gcode_frame": "robot" (each base at 0, 0), not "cell" */
    struct mp_proto_part *part;   /* partition_mesh (op is then MP_OP_PARTITION) once sliced: the mesh's layers (part.h) */
    /* partition_mesh as read, before mp_proto_request_slice: the mesh file
     * and the slicing members (mesh_format, axis, layer_height, first_z,
     * z), both owned; NULL once sliced. */
    unsigned char *mesh;
    size_t mesh_len;
    json_t *slicing;
    mp_pt *bases;                 /* "bases" (owned; params.bases points here) */
    int team;                     /* "team": robots of the cell, 0 = none (caps max_robots) */
    mp_pt *warm;                  /* "warm": a warm start, the layer below's sites (owned; plan.h) */
    size_t nwarm;
} mp_proto_request;

/* The longest JSON string a request may hold, mesh_base64 aside. */
#define MP_PROTO_MAX_STRING (64 << 10)

/* Parses one request from len bytes of JSON.  Returns MP_OK and *out, or
 * an error code with err filled and *id_out set to the request's id when
 * one could be read ("null" otherwise; id_out holds MP_PROTO_MAX_ID + 1).
 * A partition_mesh request's mesh_base64 is found in the raw text and
 * decoded there (jansson never lexes it: its long-string lexer is unsafe
 * when memory runs out, jansson #362); any other string over
 * MP_PROTO_MAX_STRING bytes is refused.  The mesh is not sliced here: the
 * request has r->mesh for mp_proto_request_slice (slice.h). */
int mp_proto_request_parse(const char *buf, size_t len, const mp_proto_limits *lim,
                           mp_proto_request **out, char *id_out, mp_error *err);

/* The same from a parsed object (borrowed). */
int mp_proto_request_from_json(const json_t *doc, const mp_proto_limits *lim, mp_proto_request **out,
                               char *id_out, mp_error *err);

void mp_proto_request_free(mp_proto_request *r);

/* Reads args - a partition_mesh request without its mesh_base64 (id,
 * params, publish, format, mesh_format, layer_height, first_z, z, axis) -
 * and the mesh bytes (malloc'ed, taken: the request's on success, freed
 * on failure) into a partition request with r->mesh set, to be sliced
 * (HTTP POST /v1/parts; over TCP mp_proto_request_parse does the same
 * from mesh_base64).  Codes and id_out as in mp_proto_request_from_json. */
int mp_proto_part_request(const json_t *args, unsigned char *mesh, size_t len, const mp_proto_limits *lim,
                          mp_proto_request **out, char *id_out, mp_error *err);

#endif
