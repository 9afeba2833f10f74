/* (internal header, not installed: the API is medialpart.h and mpclient.h)
 * events.h - the events the daemon streams back (proto event), version 1.
 *
 * Each event is one JSON object on one line: {"v": 1, "id": ..., "event":
 * ..., ...}, tagged with the request's id and, for multi-layer requests,
 * the layer index.  Per job the order is accepted, robots, progress*, then
 * exactly one terminal event: result or error.  Every function returns a
 * malloc'ed, newline-terminated string (the caller frees it) or NULL when
 * memory runs out.
 */
#ifndef MP_PROTO_EVENT_H
#define MP_PROTO_EVENT_H

#include <jansson.h>
#include <stddef.h>

#include "medialpart.h"

/* {"v":1,"id":<id>,"event":<name>[,"layer":n]} with body's members merged
 * in (body is stolen), as a line; NULL if a jansson allocation failed
 * since failures (mp_proto__json_failures()) was read, or memory runs out.
 * The builder of every event here and in part.h. */
char *mp_proto_event_make(const char *id, const char *name, long layer, json_t *body, unsigned long failures);

/* layer < 0 leaves the "layer" member out (single-layer requests). */
char *mp_proto_event_accepted(const char *id, long layer, size_t queue_position);
char *mp_proto_event_robots(const char *id, long layer, const mp_result *partial);
char *mp_proto_event_progress(const char *id, long layer, int generation, int generations, double best);
char *mp_proto_event_result(const char *id, long layer, const mp_result *r);
/* The same with the result already as JSON (a result object or GeoJSON;
 * stolen). */
char *mp_proto_event_result_doc(const char *id, long layer, json_t *result);
char *mp_proto_event_error(const char *id, long layer, int code, const char *message);
/* A robot's program piece (partition_mesh "gcode": true): {"event":
 * "gcode", "robot": id, "layer": n (absent for the file's head), "text":
 * the G-code}.  A robot's file is its pieces' texts in event order. */
char *mp_proto_event_gcode(const char *id, long layer, size_t robot, const char *text);
/* The HTTP error body {"error":{"code","message"}}, compact, no newline. */
char *mp_proto_error_body(int code, const char *message);
/* A reply with extra members given as a JSON object text (e.g. "{}"). */
char *mp_proto_event_reply(const char *id, const char *event, const char *members_json);

#endif
