/*
 * events.c - event serialisation (events.h).
 */
#include "events.h"
#include "jsonmem.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "codes.h"
#include "result.h"

char *mp_proto_event_make(const char *id, const char *name, long layer, json_t *body, unsigned long failures)
{
    json_error_t je;
    json_t *idv = json_loads(id, JSON_DECODE_ANY, &je);
    json_t *e = json_pack("{s:i,s:o,s:s}", "v", MP_PROTO_VERSION, "id", idv ? idv : json_null(), "event", name);
    char *out = NULL;
    if (e && layer >= 0) json_object_set_new(e, "layer", json_integer(layer));
    if (e && body) json_object_update(e, body);
    char *text = e && mp_proto__json_failures() == failures ? mp_proto_dump(e) : NULL; /* never with a member missing */
    if (text) {
        size_t n = strlen(text);
        out = malloc(n + 2);
        if (out) memcpy(out, text, n), out[n] = '\n', out[n + 1] = 0;
    }
    free(text);
    json_decref(e);
    json_decref(body);
    return out;
}

char *mp_proto_event_gcode(const char *id, long layer, size_t robot, const char *text)
{
    unsigned long failures = mp_proto__json_failures();
    return mp_proto_event_make(id, "gcode", layer, json_pack("{s:I,s:s}", "robot", (json_int_t)robot, "text", text), failures);
}

char *mp_proto_event_accepted(const char *id, long layer, size_t queue_position)
{
    unsigned long failures = mp_proto__json_failures();
    return mp_proto_event_make(id, "accepted", layer, json_pack("{s:I}", "queue_position", (json_int_t)queue_position), failures);
}

char *mp_proto_event_robots(const char *id, long layer, const mp_result *partial)
{
    unsigned long failures = mp_proto__json_failures();
    json_t *b = mp_proto_selection_json(partial);
    if (b) {
        json_object_set_new(b, "z", partial->has_z ? json_real(partial->z) : json_null());
        json_object_set_new(b, "mat", json_pack("{s:I,s:I,s:I}", "vertices", (json_int_t)partial->mat_vertices, "edges",
                                                (json_int_t)partial->mat_edges, "branch_points",
                                                (json_int_t)partial->branch_points));
    }
    return mp_proto_event_make(id, "robots", layer, b, failures);
}

char *mp_proto_event_progress(const char *id, long layer, int generation, int generations, double best)
{
    unsigned long failures = mp_proto__json_failures();
    return mp_proto_event_make(id, "progress", layer,
                  json_pack("{s:i,s:i,s:o}", "generation", generation, "generations", generations, "best",
                            isfinite(best) ? json_real(best) : json_null()), failures);
}

char *mp_proto_event_result(const char *id, long layer, const mp_result *r)
{
    unsigned long failures = mp_proto__json_failures();
    json_t *res = mp_proto_result_json(r, 0);
    return res ? mp_proto_event_make(id, "result", layer, json_pack("{s:o}", "result", res), failures) : NULL;
}

char *mp_proto_event_result_doc(const char *id, long layer, json_t *result)
{
    unsigned long failures = mp_proto__json_failures();
    return mp_proto_event_make(id, "result", layer, json_pack("{s:o}", "result", result), failures);
}

char *mp_proto_event_error(const char *id, long layer, int code, const char *message)
{
    unsigned long failures = mp_proto__json_failures();
    return mp_proto_event_make(id, "error", layer, json_pack("{s:s,s:s}", "code", mp_proto_code_name(code), "message", message), failures);
}

char *mp_proto_error_body(int code, const char *message)
{
    json_t *doc = json_pack("{s:{s:s,s:s}}", "error", "code", mp_proto_code_name(code), "message", message);
    char *text = doc ? mp_proto_dump(doc) : NULL;
    json_decref(doc);
    return text;
}

char *mp_proto_event_reply(const char *id, const char *event, const char *members_json)
{
    unsigned long failures = mp_proto__json_failures();
    json_error_t je;
    json_t *b = json_loads(members_json ? members_json : "{}", 0, &je);
    return mp_proto_event_make(id, event, -1, b, failures);
}
