/*
 * request.c - request parsing (request.h).
 */
#include "request.h"
#include "members.h"
#include "part.h"
#include "jsonmem.h"
#include "jsonscan.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void mp_proto_request_free(mp_proto_request *r)
{
    if (!r) return;
    for (size_t k = 0; k < r->nlayers; k++) mp_proto_layer_free(r->layers[k]);
    free(r->layers);
    mp_proto_part_free(r->part);
    free(r->mesh);
    free(r->bases);
    free(r->warm);
    json_decref(r->slicing);
    free(r);
}

/* Reads an integer parameter in [lo, hi]. */
static int int_param(const json_t *v, const char *key, long long lo, long long hi, long long *out, mp_error *err)
{
    double d = json_number_value(v);
    if (!json_is_number(v) || d != floor(d) || d < (double)lo || d > (double)hi)
        return mp_error_set(err, MP_EPARAM, "params.%s: expected an integer in [%lld, %lld]", key, lo, hi);
    *out = (long long)d;
    return MP_OK;
}

/* Row k of MP_PARAMS from its JSON value v (null: a none); where names
 * it in errors ("params.alpha", "robot.walls"). */
static int param_value(size_t k, const char *where, const json_t *v, mp_params *p, mp_error *err)
{
    double d;
    int rc = mp_proto_param_read(mp_param_at(k), where, v, MP_EPARAM, &d, err);
    if (rc == MP_OK) mp_param_set(p, k, d);
    return rc;
}

/* The robot's fields (MP_PARAMS' robot.* rows), "reach, line, ...". */
static void robot_fields(char *buf, size_t n)
{
    size_t len = 0;
    buf[0] = 0;
    for (size_t k = 0; k < mp_param_count(); k++)
        if (!strncmp(mp_param_at(k)->name, "robot.", 6))
            len += (size_t)snprintf(buf + len, len < n ? n - len : 0, "%s%s", len ? ", " : "", mp_param_at(k)->name + 6);
}

/* robot: an object of the model's fields (MP_PARAMS' robot.* rows); those
 * absent keep their values. */
static int read_robot(const json_t *v, const char *where, mp_params *p, mp_error *err)
{
    const char *key;
    json_t *x;
    char fields[160], name[80];
    if (!json_is_object(v)) {
        robot_fields(fields, sizeof fields);
        return mp_error_set(err, MP_EPARAM, "%s: expected an object {%s}", where, fields);
    }
    json_object_foreach((json_t *)v, key, x) {
        snprintf(name, sizeof name, "robot.%.60s", key);
        int k = mp_param_index(name), rc;
        if (k < 0) {
            robot_fields(fields, sizeof fields);
            return mp_error_set(err, MP_EPARAM, "%s.%.60s: unknown field (%s)", where, key, fields);
        }
        snprintf(name, sizeof name, "%s.%.60s", where, key);
        if ((rc = param_value((size_t)k, name, x, p, err)) != MP_OK) return rc;
    }
    return MP_OK;
}

/* name: [[x, y], ...] or [{"x": x, "y": y}, ...], at most MP_MAX_ROBOTS,
 * into *pts (owned) and *n. */
static int read_points(const json_t *v, const char *name, mp_pt **pts, size_t *n, mp_error *err)
{
    size_t m = json_array_size(v);
    if (!json_is_array(v) || m > MP_MAX_ROBOTS)
        return mp_error_set(err, MP_EPARAM, "%s: expected an array of at most %d points [x, y]", name, MP_MAX_ROBOTS);
    free(*pts);
    *n = 0;
    if (!(*pts = calloc(m ? m : 1, sizeof **pts))) return mp_error_set(err, MP_ENOMEM, "out of memory reading %s", name);
    for (size_t k = 0; k < m; k++) {
        const json_t *b = json_array_get(v, k);
        const json_t *x = json_is_array(b) ? json_array_get(b, 0) : json_object_get(b, "x");
        const json_t *y = json_is_array(b) ? json_array_get(b, 1) : json_object_get(b, "y");
        if (!json_is_number(x) || !json_is_number(y) || (json_is_array(b) && json_array_size(b) != 2) ||
            !isfinite(json_number_value(x)) || !isfinite(json_number_value(y)))
            return mp_error_set(err, MP_EPARAM, "%s[%zu]: expected [x, y] or {\"x\": x, \"y\": y} in mm", name, k);
        (*pts)[k] = (mp_pt){json_number_value(x), json_number_value(y)};
    }
    *n = m;
    return MP_OK;
}

/* bases: the robots' bases (params.bases points at them). */
static int read_bases(const json_t *v, mp_proto_request *r, mp_error *err)
{
    int rc = read_points(v, "bases", &r->bases, &r->params.nbases, err);
    r->params.bases = rc == MP_OK && r->params.nbases ? r->bases : NULL;
    if (rc != MP_OK) r->params.nbases = 0;
    return rc;
}

/* The robot members (request or params): robot, bases, team, warm.  *done 0
 * when key is none of them. */
static int robot_member(const char *key, const json_t *v, mp_proto_request *r, int *done, mp_error *err)
{
    *done = 1;
    if (!strcmp(key, "robot")) return read_robot(v, "robot", &r->params, err);
    if (!strcmp(key, "bases")) return read_bases(v, r, err);
    if (!strcmp(key, "warm")) return read_points(v, "warm", &r->warm, &r->nwarm, err);
    if (!strcmp(key, "team")) {
        double team;
        int rc = mp_proto_member_value("team", v, MP_EPARAM, &team, err);
        if (rc > 0) r->team = (int)team;
        return rc < 0 ? MP_EPARAM : MP_OK;
    }
    *done = 0;
    return MP_OK;
}

/* A team caps every layer's robots (robot ids are the team's where the
 * layers are followed: medialpart part); robots given past it, or more
 * bases than it, are an error. */
static int apply_team(mp_proto_request *r, mp_error *err)
{
    if (r->team == 0) return MP_OK;
    if (r->params.robots > r->team)
        return mp_error_set(err, MP_EPARAM, "params.robots (%d) is more than the team (%d)", r->params.robots, r->team);
    if (r->params.nbases > (size_t)r->team)
        return mp_error_set(err, MP_EPARAM, "bases: %zu of them for a team of %d", r->params.nbases, r->team);
    if (r->params.max_robots == 0 || r->params.max_robots > r->team) r->params.max_robots = r->team;
    return MP_OK;
}

/* Applies the "params" object to r->params (unknown keys are errors). */
static int read_params(const json_t *params, const mp_proto_limits *lim, mp_proto_request *r, mp_error *err)
{
    const char *key;
    json_t *v;
    long long i = 0;
    int rc = MP_OK;
    if (!params) return MP_OK;
    if (!json_is_object(params)) return mp_error_set(err, MP_EREQUEST, "params: expected an object");
    json_object_foreach((json_t *)params, key, v) {
        mp_params *p = &r->params;
        int done;
        if ((rc = robot_member(key, v, r, &done, err)) != MP_OK) return rc;
        if (done) continue;
        int k = mp_param_index(key); /* (the table's dotted names too: "robot.reach") */
        char where[80];
        snprintf(where, sizeof where, "params.%.60s", key);
        if (k >= 0) {
            rc = param_value((size_t)k, where, v, p, err);
        } else if (!strcmp(key, "deadline_ms")) {
            long long hi = lim && lim->max_deadline_ms > 0 ? lim->max_deadline_ms : 86400000LL;
            if ((rc = int_param(v, key, 1, hi, &i, err)) == MP_OK) r->deadline_ms = i;
        } else {
            const mp_param_info *near = mp_param_near(mp_param_at(0), mp_param_count(), "", key);
            const char *name = near ? near->name : mp_param_distance(key, "deadline_ms") <= 2 ? "deadline_ms" : NULL;
            if (name) return mp_error_set(err, MP_EPARAM, "%s: unknown parameter (did you mean %s?)", where, name);
            return mp_error_set(err, MP_EPARAM, "%s: unknown parameter (medialpart --parameters lists them)", where);
        }
        if (rc != MP_OK) return rc;
    }
    return mp_params_check(&r->params, err);
}

/* Reads the layers of a partition request. */
static int read_layers(const json_t *doc, const mp_proto_limits *lim, mp_proto_request *r, mp_error *err)
{
    const json_t *one = json_object_get(doc, "layer"), *many = json_object_get(doc, "layers");
    if (!one == !many) return mp_error_set(err, MP_EREQUEST, "a partition request needs exactly one of \"layer\" and \"layers\"");
    size_t n = one ? 1 : json_array_size(many);
    if (many && (!json_is_array(many) || n == 0)) return mp_error_set(err, MP_EREQUEST, "layers: expected a non-empty array");
    if (lim && lim->max_layers && n > lim->max_layers)
        return mp_error_set(err, MP_ETOOLARGE, "layers: %zu layers; the limit is %zu per request", n, lim->max_layers);
    r->multi = many != NULL;
    r->layers = calloc(n, sizeof *r->layers);
    if (!r->layers) return mp_error_set(err, MP_ENOMEM, "out of memory reading the layers");
    for (size_t k = 0; k < n; k++) {
        char where[32];
        if (many) snprintf(where, sizeof where, "layers[%zu]", k);
        else snprintf(where, sizeof where, "layer");
        int rc = mp_proto_layer_from_json(one ? one : json_array_get(many, k), where, &r->layers[k], err);
        if (rc != MP_OK) return rc;
        r->nlayers++;
    }
    return MP_OK;
}

/* Writes the id of doc as compact JSON text into id (or "null"). */
static int read_id(const json_t *doc, char *id, mp_error *err)
{
    const json_t *v = json_object_get(doc, "id");
    snprintf(id, MP_PROTO_MAX_ID + 1, "null");
    if (!v || json_is_null(v)) return MP_OK;
    if (!json_is_string(v) && !json_is_integer(v) && !json_is_real(v))
        return mp_error_set(err, MP_EREQUEST, "id: expected a string or a number");
    char *text = json_dumps(v, JSON_ENCODE_ANY | JSON_COMPACT);
    if (!text) return mp_error_set(err, MP_ENOMEM, "out of memory");
    size_t len = strlen(text);
    if (len <= MP_PROTO_MAX_ID) memcpy(id, text, len + 1);
    free(text);
    if (len > MP_PROTO_MAX_ID) return mp_error_set(err, MP_EREQUEST, "id: longer than %d bytes", MP_PROTO_MAX_ID);
    return MP_OK;
}

/* "format": "result" (default) or "geojson". */
static int read_format(const json_t *doc, mp_proto_request *r, mp_error *err)
{
    const json_t *f = json_object_get(doc, "format");
    const char *name = f ? json_string_value(f) : "result";
    if (!name || (strcmp(name, "result") && strcmp(name, "geojson")))
        return mp_error_set(err, MP_EREQUEST, "format: expected \"result\" or \"geojson\"");
    r->geojson = !strcmp(name, "geojson");
    return MP_OK;
}

/* partition and partition_mesh: the members they share. */
static int read_partition(const json_t *doc, const mp_proto_limits *lim, mp_proto_request *r, mp_error *err)
{
    r->op = MP_OP_PARTITION;
    const json_t *pub = json_object_get(doc, "publish");
    if (pub && !json_is_boolean(pub)) return mp_error_set(err, MP_EREQUEST, "publish: expected true or false");
    r->publish = json_is_true(pub);
    const json_t *svg = json_object_get(doc, "svg");
    if (svg && !json_is_boolean(svg)) return mp_error_set(err, MP_EREQUEST, "svg: expected true or false");
    r->svg = json_is_true(svg);
    int rc = MP_OK, done;
    static const char *const top[] = {"robot", "bases", "team", "warm"};
    for (size_t k = 0; k < 4 && rc == MP_OK; k++)
        if (json_object_get(doc, top[k])) rc = robot_member(top[k], json_object_get(doc, top[k]), r, &done, err);
    if (rc == MP_OK) rc = read_params(json_object_get(doc, "params"), lim, r, err);
    if (rc == MP_OK) rc = apply_team(r, err);
    if (rc == MP_OK) rc = mp_params_check(&r->params, err);
    return rc == MP_OK ? read_format(doc, r, err) : rc;
}

/* doc's member name, if any, kept in the slicing members: 0, or -1 when
 * memory runs out. */
static int keep_member(mp_proto_request *r, const json_t *doc, const char *name)
{
    json_t *v = json_object_get(doc, name);
    return v && json_object_set(r->slicing, name, v) ? -1 : 0;
}

/* "gcode": true or 1 (false, 0: none), "gcode_frame": "cell" or "robot".
 * As the CLI's --gcode: with no layers asked (no z, no layer_height h)
 * the print's layers are robot.height apart; a layer over what the line
 * can print is refused. */
static int read_gcode(const json_t *doc, int sections, double h, mp_proto_request *r, mp_error *err)
{
    const json_t *g = json_object_get(doc, "gcode"), *f = json_object_get(doc, "gcode_frame");
    int ok = !g || json_is_boolean(g) || (json_is_integer(g) && (json_integer_value(g) == 0 || json_integer_value(g) == 1));
    if (!ok) return mp_error_set(err, MP_EREQUEST, "gcode: expected true or false (or 1, 0)");
    r->gcode = json_is_true(g) || (json_is_integer(g) && json_integer_value(g) == 1);
    const char *frame = f ? json_string_value(f) : "cell";
    if (!frame || (strcmp(frame, "cell") && strcmp(frame, "robot")))
        return mp_error_set(err, MP_EREQUEST, "gcode_frame: expected \"cell\" (the cell's coordinates) or \"robot\" (each "
                            "robot's base at 0, 0)");
    r->gcode_robot_frame = !strcmp(frame, "robot");
    if (!r->gcode) return MP_OK;
    if (!sections && h == 0 && json_object_set_new(r->slicing, "layer_height", json_real(r->params.robot.height)))
        return mp_error_set(err, MP_ENOMEM, "out of memory");
    double most = MP_PROTO_MAX_BEAD * r->params.robot.line, layer = !sections && h > 0 ? h : r->params.robot.height;
    if (layer > most)
        return mp_error_set(err, MP_EPARAM, "gcode: a %g mm layer is more than a %g mm line can print (at most %g x the "
                            "line, %g mm, as PrusaSlicer allows for its nozzle): a layer_height of %g or less, or a wider "
                            "robot.line", layer, r->params.robot.line, MP_PROTO_MAX_BEAD, most, most);
    return MP_OK;
}

/* partition_mesh: the mesh (taken) from mesh (the HTTP body, or the
 * mesh_base64 found in the raw text) or else doc's mesh_base64, kept with
 * the slicing members for mp_proto_request_slice. */
static int read_mesh(const json_t *doc, unsigned char *mesh, size_t len, mp_proto_request *r, mp_error *err)
{
    if (!mesh) {
        const json_t *b = json_object_get(doc, "mesh_base64");
        size_t bad;
        if (!json_is_string(b)) return mp_error_set(err, MP_EREQUEST, "partition_mesh needs \"mesh_base64\": the mesh file in base64");
        if (!(mesh = mp_proto_base64_decode(json_string_value(b), json_string_length(b), &len, &bad)))
            return bad == (size_t)-1 ? mp_error_set(err, MP_ENOMEM, "out of memory decoding the mesh")
                                     : mp_error_set(err, MP_EREQUEST, "mesh_base64: not base64 at character %zu", bad);
    }
    r->mesh = mesh, r->mesh_len = len;
    const json_t *fmt = json_object_get(doc, "mesh_format");
    const char *format = fmt ? json_string_value(fmt) : NULL;
    if (fmt && (!format || (strcmp(format, "stl") && strcmp(format, "obj") && strcmp(format, "off") && strcmp(format, "3mf"))))
        return mp_error_set(err, MP_EREQUEST, "mesh_format: expected \"stl\", \"obj\", \"off\" or \"3mf\"");
    double axis;
    if (mp_proto_member_read(doc, "axis", MP_EREQUEST, &axis, err) < 0) return MP_EREQUEST;
    mp_mesh_placement pl;
    char units[16];
    int rc = mp_proto_placement_read(doc, (int)axis, &pl, units, sizeof units, err); /* (checked now, applied when sliced) */
    if (rc != MP_OK) return rc;
    if (!(r->slicing = json_object())) return mp_error_set(err, MP_ENOMEM, "out of memory");
    static const char *const keep[] = {"mesh_format", "z", "rotate"};
    int bad = 0;
    for (size_t k = 0; k < sizeof keep / sizeof *keep; k++) bad |= keep_member(r, doc, keep[k]);
    for (size_t k = 0; k < mp_proto_member_count(); k++) /* and the members' (members.h); the team is the request's */
        if (strcmp(mp_proto_member_at(k)->name, "team")) bad |= keep_member(r, doc, mp_proto_member_at(k)->name);
    double h = 0;
    int sections = json_object_get(doc, "z") != NULL;
    if (sections || mp_proto_member_read(doc, "layer_height", MP_EPARAM, &h, err) <= 0) h = 0; /* (0: none asked) */
    else mp_proto_print_beads(&r->params, h);
    return bad ? mp_error_set(err, MP_ENOMEM, "out of memory") : read_gcode(doc, sections, h, r, err);
}

static int from_json(const json_t *doc, unsigned char *mesh, size_t mesh_len, int upload, const mp_proto_limits *lim,
                     mp_proto_request **out, char *id_out, mp_error *err);

/* Unknown members are errors, not ignored: {"layer": ..., "alpha": 0.5}
 * would otherwise run with alpha 0.2.  known: the op's members, space
 * separated, besides v, id and op. */
static int check_members(const json_t *doc, const char *op, const char *known, mp_error *err)
{
    const char *key;
    json_t *v;
    json_object_foreach((json_t *)doc, key, v) {
        size_t n = strlen(key);
        const char *p = known;
        int found = !strcmp(key, "v") || !strcmp(key, "id") || !strcmp(key, "op");
        while (!found && n && (p = strstr(p, key))) { /* (an empty key is no member: strstr would find it for ever) */
            found = (p == known || p[-1] == ' ') && (p[n] == ' ' || !p[n]);
            p += n;
        }
        static const char params[] = " alpha max_robots robots samples spacing population generations stall refine "
                                     "prune_angle seed mat select_on balance min_part_area deadline_ms ";
        char padded[72];
        snprintf(padded, sizeof padded, " %.60s ", key);
        if (!found)
            return mp_error_set(err, MP_EREQUEST, "%.60s: unknown member of a %s request (its members: v id op %s)%s", key,
                                op, known, strstr(params, padded) ? "; parameters go in \"params\"" : "");
    }
    return MP_OK;
}

#define PARTITION_MEMBERS "layer layers params publish format svg robot bases team warm"
#define MESH_MEMBERS "mesh_base64 mesh_format layer_height first_z z axis params publish format svg robot bases team " \
                     "units scale rotate center gcode gcode_frame"

int mp_proto_request_from_json(const json_t *doc, const mp_proto_limits *lim, mp_proto_request **out,
                               char *id_out, mp_error *err)
{
    return from_json(doc, NULL, 0, 0, lim, out, id_out, err);
}

int mp_proto_part_request(const json_t *args, unsigned char *mesh, size_t len, const mp_proto_limits *lim,
                          mp_proto_request **out, char *id_out, mp_error *err)
{
    if (!mesh && !(mesh = malloc(1))) return mp_error_set(err, MP_ENOMEM, "out of memory");
    return from_json(args, mesh, len, 1, lim, out, id_out, err);
}

/* doc as a request; mesh (taken, may be NULL): the mesh's bytes, of an
 * upload (the request may not have mesh_base64) or from mesh_base64 found
 * in the raw text. */
static int from_json(const json_t *doc, unsigned char *mesh, size_t mesh_len, int upload, const mp_proto_limits *lim,
                     mp_proto_request **out, char *id_out, mp_error *err)
{
    *out = NULL;
    snprintf(id_out, MP_PROTO_MAX_ID + 1, "null");
    mp_proto_request *r = json_is_object(doc) ? calloc(1, sizeof *r) : NULL;
    if (!r) {
        free(mesh);
        return json_is_object(doc) ? mp_error_set(err, MP_ENOMEM, "out of memory")
                                   : mp_error_set(err, MP_EREQUEST, "a request is a JSON object");
    }
    mp_params_init(&r->params);
    int rc = read_id(doc, r->id, err);
    if (rc == MP_OK) memcpy(id_out, r->id, sizeof r->id);
    const json_t *v = json_object_get(doc, "v"), *op = json_object_get(doc, "op");
    if (rc == MP_OK && v && (!json_is_integer(v) || json_integer_value(v) != MP_PROTO_VERSION))
        rc = mp_error_set(err, MP_EVERSION, "v: this daemon speaks version %d", MP_PROTO_VERSION);
    const char *name = json_is_string(op) ? json_string_value(op) : op ? NULL : upload ? "partition_mesh" : "partition";
    if (rc == MP_OK && !name) rc = mp_error_set(err, MP_EREQUEST, "op: expected a string");
    if (rc == MP_OK && upload && json_object_get(doc, "mesh_base64"))
        rc = mp_error_set(err, MP_EREQUEST, "mesh_base64: a mesh upload has its mesh as the body");
    if (rc == MP_OK) {
        if (upload && strcmp(name, "partition_mesh")) {
            rc = mp_error_set(err, MP_EOP, "a mesh upload is a partition_mesh request");
        } else if (!strcmp(name, "partition")) {
            rc = check_members(doc, name, PARTITION_MEMBERS, err);
            if (rc == MP_OK) rc = read_partition(doc, lim, r, err);
            if (rc == MP_OK) rc = read_layers(doc, lim, r, err);
        } else if (!strcmp(name, "partition_mesh")) {
            rc = check_members(doc, name, MESH_MEMBERS, err);
            if (rc == MP_OK) rc = read_partition(doc, lim, r, err);
            if (rc == MP_OK) rc = read_mesh(doc, mesh, mesh_len, r, err), mesh = NULL; /* r's now */
        } else if (!strcmp(name, "ping")) {
            r->op = MP_OP_PING;
            rc = check_members(doc, name, "", err);
        } else if (!strcmp(name, "stats")) {
            r->op = MP_OP_STATS;
            rc = check_members(doc, name, "", err);
        } else if (!strcmp(name, "cancel") && (rc = check_members(doc, name, "target", err)) != MP_OK) {
        } else if (!strcmp(name, "hello") && (rc = check_members(doc, name, "token", err)) != MP_OK) {
        } else if (!strcmp(name, "cancel")) {
            r->op = MP_OP_CANCEL;
            json_t *t = json_object_get(doc, "target");
            json_t *holder = t ? json_pack("{s:O}", "id", t) : NULL;
            if (!t) rc = mp_error_set(err, MP_EREQUEST, "cancel needs a \"target\": the id of the job to cancel");
            else if (!holder) rc = mp_error_set(err, MP_ENOMEM, "out of memory");
            else rc = read_id(holder, r->target, err);
            json_decref(holder);
        } else if (!strcmp(name, "hello")) {
            r->op = MP_OP_HELLO;
            const json_t *tok = json_object_get(doc, "token");
            if (!json_is_string(tok) || strlen(json_string_value(tok)) >= sizeof r->token)
                rc = mp_error_set(err, MP_EREQUEST, "hello needs a \"token\" string (under %zu bytes)", sizeof r->token);
            else
                snprintf(r->token, sizeof r->token, "%s", json_string_value(tok));
        } else {
            rc = mp_error_set(err, MP_EOP, "op \"%.40s\" is not known (partition, partition_mesh, ping, cancel, stats, hello)", name);
        }
    }
    free(mesh); /* not taken: another op, or an error before */
    if (rc != MP_OK) {
        mp_proto_request_free(r);
        return rc;
    }
    *out = r;
    return MP_OK;
}

int mp_proto_request_parse(const char *buf, size_t len, const mp_proto_limits *lim, mp_proto_request **out,
                           char *id_out, mp_error *err)
{
    json_error_t je;
    *out = NULL;
    snprintf(id_out, MP_PROTO_MAX_ID + 1, "null");
    mp_proto_scan sc;
    size_t cut = len, cut_len = 0;
    unsigned char *mesh = NULL;
    size_t mesh_len = 0, bad;
    int object = mp_proto_scan_member(buf, len, "mesh_base64", &sc) == 0;
    if (sc.longest > MP_PROTO_MAX_STRING)
        return mp_error_set(err, object ? MP_EREQUEST : MP_EJSON, "a token of %zu bytes at byte %zu; strings and numbers "
                            "are limited to %d bytes (mesh_base64 aside)", sc.longest, sc.longest_at, MP_PROTO_MAX_STRING);
    if (object) {
        if (sc.found && !(mesh = mp_proto_base64_decode(buf + sc.at, sc.len, &mesh_len, &bad)))
            return bad == (size_t)-1 ? mp_error_set(err, MP_ENOMEM, "out of memory decoding the mesh")
                                     : mp_error_set(err, MP_EREQUEST, "mesh_base64: not base64 at character %zu", bad);
        if (sc.found) cut = sc.at, cut_len = sc.len;
    }
    int oom, rc = MP_OK;
    json_t *doc = mp_proto_json_load(buf, len, cut, cut_len, JSON_REJECT_DUPLICATES, &je, &oom);
    if (oom)
        rc = mp_error_set(err, MP_ENOMEM, "out of memory reading the JSON");
    else if (!doc)
        rc = mp_error_set(err, MP_EJSON, "line %d column %d: %s", je.line, je.column, je.text);
    if (rc != MP_OK) {
        free(mesh);
        return rc;
    }
    rc = from_json(doc, mesh, mesh_len, 0, lim, out, id_out, err);
    json_decref(doc);
    return rc;
}
