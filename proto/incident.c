/*
 * incident.c - a failed layer saved for its bug report (incident.h).
 */
#define _DEFAULT_SOURCE /* mkstemps */
#include "incident.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "result.h"

static json_t *rings_json(const mp_polygon_in *poly)
{
    json_t *rings = json_array();
    for (size_t r = 0; r < poly->nrings; r++) {
        json_t *ring = json_array();
        for (size_t i = 0; i < poly->rings[r].n; i++)
            json_array_append_new(ring, json_pack("[f,f]", poly->rings[r].pts[i].x, poly->rings[r].pts[i].y));
        json_array_append_new(rings, ring);
    }
    return rings;
}

static json_t *feature(const mp_layer_in *in, const mp_params *p, const mp_error *err)
{
    json_t *polys = json_array();
    for (size_t k = 0; k < in->npolys; k++) json_array_append_new(polys, rings_json(&in->polys[k]));
    return json_pack("{s:s,s:{s:s,s:s,s:s,s:o,s:o},s:{s:s,s:o}}", "type", "Feature", "properties", "medialpart",
                     MP_VERSION, "code", mp_code_name(err->code), "message", err->msg, "params",
                     mp_proto_params_json(p), "z", in->has_z ? json_real(in->z) : json_null(), "geometry", "type",
                     "MultiPolygon", "coordinates", polys);
}

void mp_proto_incident(const mp_layer_in *in, const mp_params *p, mp_error *err)
{
    if (!err || err->code != MP_EINTERNAL) return;
    const char *dir = getenv("TMPDIR");
    char path[200];
    snprintf(path, sizeof path, "%s/medialpart-internal-XXXXXX.json", dir && *dir ? dir : "/tmp");
    json_t *doc = feature(in, p, err);
    char *text = doc ? json_dumps(doc, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
    json_decref(doc);
    int fd = text ? mkstemps(path, 5) : -1;
    size_t len = text ? strlen(text) : 0;
    int ok = fd >= 0 && write(fd, text, len) == (ssize_t)len;
    if (fd >= 0 && (close(fd) || !ok)) ok = 0, unlink(path);
    free(text);
    char note[240];
    snprintf(note, sizeof note, ok ? "; layer saved to %s (please send it)" : "; the layer could not be saved (%s)",
             ok ? path : "out of memory or no room in the temporary directory");
    size_t room = sizeof err->msg - 1, n = strlen(note), have = strlen(err->msg);
    if (have + n > room) have = room > n ? room - n : 0; /* the note wins: it names the file */
    snprintf(err->msg + have, sizeof err->msg - have, "%s", note);
}
